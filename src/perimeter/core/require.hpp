// SPDX-License-Identifier: MIT
#pragma once

#include <sstream>

#include "perimeter/core/error.hpp"

namespace perimeter {

/// Throws InputError whose message is `parts` streamed in order, numbers
/// with 17 significant digits (a double reads back as exactly the value
/// that was given), e.g. input_error("team.epsilon: expected > 0, got ", e).
template <class... Parts>
[[noreturn]] void input_error(const Parts&... parts) {
  std::ostringstream os;
  os.precision(17);
  (os << ... << parts);
  throw InputError(os.str());
}

/// A checked precondition: unless `ok`, input_error(parts...), a message
/// that names the field and prints the offending values. Nothing is
/// formatted when `ok`.
///   require(dt > 0.0, "CommandShapingParams.dt must be finite and > 0 (got ", dt, ")");
template <class... Parts>
void require(bool ok, const Parts&... parts) {
  if (!ok) [[unlikely]] input_error(parts...);
}

}  // namespace perimeter
