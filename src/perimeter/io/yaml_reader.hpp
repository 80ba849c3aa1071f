// SPDX-License-Identifier: MIT
// Strict reading of the project's YAML inputs (scenarios, campaigns): every
// refusal is a perimeter::InputError "source:line:col: field: what was
// expected, what was found". One reader for every file format, so that the
// formats refuse the same mistakes with the same words.
#pragma once

#include <yaml-cpp/yaml.h>

#include <string>
#include <vector>

#include "perimeter/core/types.hpp"

namespace perimeter::io {

/// Parses YAML text; a syntax error, or nesting deeper than yaml-cpp's guard,
/// is an InputError "source:line:col: not valid YAML: ...".
YAML::Node load_yaml(const std::string& text, const std::string& source);

class YamlReader {
 public:
  explicit YamlReader(std::string source) : source_(std::move(source)) {}

  /// Throws InputError "where(node)field: what".
  [[noreturn]] void fail(const YAML::Node& node, const std::string& field, const std::string& what) const;
  /// "source:line:col: " (or "source: " for a node without a mark).
  std::string where(const YAML::Node& node) const;
  int line(const YAML::Node& node) const { return node.Mark().line + 1; }
  const std::string& source() const { return source_; }

  /// A mapping whose keys are all in `allowed`, none given twice
  /// (`field` "" is the top level).
  void expect_map(const YAML::Node& node, const std::string& field, const std::vector<std::string>& allowed) const;

  /// A finite number (a quoted string is refused).
  double number(const YAML::Node& node, const std::string& field) const;
  /// A finite number > 0.
  double positive(const YAML::Node& node, const std::string& field) const;
  /// An integer that fits a long long (a quoted string is refused).
  long long integer(const YAML::Node& node, const std::string& field) const;
  /// A scalar, as text.
  std::string text(const YAML::Node& node, const std::string& field) const;
  /// [x, y, z]: three finite numbers.
  Vec3 vec3(const YAML::Node& node, const std::string& field) const;

  /// "field.key" ("key" at the top level).
  static std::string join(const std::string& field, const std::string& key) {
    return field.empty() ? key : field + "." + key;
  }
  /// What a node is, for messages: "a list", "a mapping", "nothing (null)" or 'its text'.
  static std::string kind(const YAML::Node& node);

 private:
  std::string source_;
};

}  // namespace perimeter::io
