// SPDX-License-Identifier: MIT
#include "perimeter/curve/expression_function.hpp"

namespace perimeter::curve {

std::shared_ptr<const PlanarFunction> make_expression_function(std::string_view source) {
  return std::make_shared<const ExpressionFunction>(Expression::compile(source));
}

}  // namespace perimeter::curve
