// SPDX-License-Identifier: MIT
#pragma once

#include <stdexcept>
#include <string>

namespace perimeter {

/// Bad user input (scenario, positions file, CLI or API arguments). The
/// message is complete: it names the file, line or field and what was
/// expected. The CLI turns it into exit status 2.
class InputError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

}  // namespace perimeter
