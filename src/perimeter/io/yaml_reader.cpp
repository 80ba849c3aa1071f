// SPDX-License-Identifier: MIT
#include "perimeter/io/yaml_reader.hpp"

#include <yaml-cpp/depthguard.h>

#include <algorithm>
#include <cmath>
#include <set>
#include <sstream>

#include "perimeter/core/error.hpp"

namespace perimeter::io {

YAML::Node load_yaml(const std::string& text, const std::string& source) {
  try {
    return YAML::Load(text);
  } catch (const YAML::DeepRecursion& e) {
    // yaml-cpp's own guard (its parser recurses per level): its message is
    // only "bad file".
    std::ostringstream os;
    os << source << ":" << (e.mark.line + 1) << ":" << (e.mark.column + 1)
       << ": not valid YAML: nesting too deep (lists or mappings more than " << e.depth()
       << " levels deep; a scenario needs at most 5)";
    throw InputError(os.str());
  } catch (const YAML::ParserException& e) {
    std::ostringstream os;
    os << source << ":" << (e.mark.line + 1) << ":" << (e.mark.column + 1) << ": not valid YAML: " << e.msg;
    throw InputError(os.str());
  }
}

void YamlReader::fail(const YAML::Node& node, const std::string& field, const std::string& what) const {
  std::ostringstream os;
  os << where(node) << field << ": " << what;
  throw InputError(os.str());
}

std::string YamlReader::where(const YAML::Node& node) const {
  std::ostringstream os;
  os << source_;
  const YAML::Mark m = node.Mark();
  if (m.line >= 0) os << ":" << (m.line + 1) << ":" << (m.column + 1);
  os << ": ";
  return os.str();
}

void YamlReader::expect_map(const YAML::Node& node, const std::string& field,
                            const std::vector<std::string>& allowed) const {
  if (!node.IsMap()) {
    fail(node, field.empty() ? "(top level)" : field, "expected a mapping (key: value lines), got " + kind(node));
  }
  std::set<std::string> seen;
  for (auto it = node.begin(); it != node.end(); ++it) {
    const YAML::Node key = it->first;
    if (!key.IsScalar()) fail(key, field, "expected keys to be names");
    const std::string& k = key.Scalar();
    if (std::find(allowed.begin(), allowed.end(), k) == allowed.end()) {
      std::string list;
      for (const auto& a : allowed) list += (list.empty() ? "" : ", ") + a;
      fail(key, join(field, k), "unknown key '" + k + "' (expected one of: " + list + ")");
    }
    if (!seen.insert(k).second) fail(key, join(field, k), "key given twice");
  }
}

std::string YamlReader::kind(const YAML::Node& node) {
  if (node.IsNull()) return "nothing (null)";
  if (node.IsSequence()) return "a list";
  if (node.IsMap()) return "a mapping";
  return "'" + node.Scalar() + "'";
}

double YamlReader::number(const YAML::Node& node, const std::string& field) const {
  if (!node.IsScalar()) fail(node, field, "expected a number, got " + kind(node));
  if (node.Tag() == "!") fail(node, field, "expected a number, got the quoted string '" + node.Scalar() + "'");
  double v = 0.0;
  try {
    v = node.as<double>();
  } catch (const YAML::Exception&) {
    fail(node, field, "expected a number, got '" + node.Scalar() + "'");
  }
  if (!std::isfinite(v)) fail(node, field, "expected a finite number, got '" + node.Scalar() + "'");
  return v;
}

double YamlReader::positive(const YAML::Node& node, const std::string& field) const {
  const double v = number(node, field);
  if (!(v > 0.0)) fail(node, field, "expected a number > 0, got " + node.Scalar());
  return v;
}

long long YamlReader::integer(const YAML::Node& node, const std::string& field) const {
  if (!node.IsScalar()) fail(node, field, "expected an integer, got " + kind(node));
  if (node.Tag() == "!") fail(node, field, "expected an integer, got the quoted string '" + node.Scalar() + "'");
  long long v = 0;
  try {
    v = node.as<long long>();
  } catch (const YAML::Exception&) {
    fail(node, field, "expected an integer, got '" + node.Scalar() + "'");
  }
  return v;
}

std::string YamlReader::text(const YAML::Node& node, const std::string& field) const {
  if (!node.IsScalar()) fail(node, field, "expected a text value, got " + kind(node));
  return node.Scalar();
}

Vec3 YamlReader::vec3(const YAML::Node& node, const std::string& field) const {
  if (!node.IsSequence() || node.size() != 3) {
    fail(node, field, "expected a list of 3 numbers [x, y, z], got " + kind(node) +
                          (node.IsSequence() ? " of " + std::to_string(node.size()) + " items" : ""));
  }
  return Vec3(number(node[0], field + "[0]"), number(node[1], field + "[1]"), number(node[2], field + "[2]"));
}

}  // namespace perimeter::io
