// SPDX-License-Identifier: MIT
#pragma once
// Fuzz targets (docs/fuzzing.md): one function per input surface, in the
// libFuzzer convention (bytes in, 0 out). A target returns normally for an
// input the reader accepts and for one it refuses with perimeter::InputError
// (exit 2 in the CLI); anything else is a finding: a sanitizer report, a
// crash, another exception (the driver aborts on it), or a broken invariant
// (the target aborts).
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

namespace perimeter::fuzz {

struct Target {
  const char* name;
  /// true when the input was accepted (the driver keeps accepted mutants in
  /// its corpus: a crude validity feedback in place of coverage).
  bool (*run)(const std::uint8_t* data, std::size_t size);
  /// Seed files: globs relative to the source tree (a trailing "/" : every
  /// file of that folder).
  std::vector<std::string> seeds;
  /// Tokens the mutator splices in.
  std::vector<std::string> dictionary;
};

const std::vector<Target>& targets();

/// Aborts with a message: a broken invariant in a target.
[[noreturn]] void invariant_failed(const char* target, const std::string& what);

}  // namespace perimeter::fuzz
