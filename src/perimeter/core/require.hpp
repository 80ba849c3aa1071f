// SPDX-License-Identifier: MIT
#pragma once

#include <sstream>
#include <string>
#include <string_view>
#include <type_traits>

#include "perimeter/core/error.hpp"
#include "perimeter/core/format.hpp"

namespace perimeter {

namespace require_detail {

// One part of a message: numbers through the one formatter (core/format.hpp,
// 17 significant digits as %.17g: the text a precision-17 stream gave),
// text as it is, anything else (an Eigen vector) through its stream operator.
template <class T>
void append_part(std::string& out, const T& v) {
  if constexpr (std::is_same_v<T, bool>) {
    out += v ? '1' : '0';  // as a stream prints it
  } else if constexpr (std::is_same_v<T, char>) {
    out += v;
  } else if constexpr (std::is_floating_point_v<T>) {
    format::append_general(out, static_cast<double>(v), 17);
  } else if constexpr (std::is_integral_v<T>) {
    out += std::to_string(v);
  } else if constexpr (std::is_convertible_v<const T&, std::string_view>) {
    out += std::string_view(v);
  } else {
    std::ostringstream os;
    os.precision(17);
    os << v;
    out += os.str();
  }
}

}  // namespace require_detail

/// `parts` in order as one message, numbers with 17 significant digits (a
/// double reads back as exactly the value that was given), e.g.
/// message("robot ", id, " at t = ", t, " s").
template <class... Parts>
std::string message(const Parts&... parts) {
  std::string out;
  (require_detail::append_part(out, parts), ...);
  return out;
}

/// Throws InputError with message(parts...), e.g.
/// input_error("team.epsilon: expected > 0, got ", e).
template <class... Parts>
[[noreturn]] void input_error(const Parts&... parts) {
  throw InputError(message(parts...));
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
