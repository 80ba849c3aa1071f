// SPDX-License-Identifier: MIT
// The built-in default scenario, and the one writer of a resolved scenario
// (write_scenario) with its two forms: YAML (scenario.yaml, `perimeter
// fit`'s output), which parse_scenario() reads back to the same scenario,
// and JSON (Python's Scenario.to_dict()).
#include <yaml-cpp/yaml.h>

#include <nlohmann/json.hpp>  // ordered_json: the keys in the YAML's order

#include <algorithm>
#include <charconv>
#include <ostream>
#include <sstream>
#include <stdexcept>
#include <string>
#include <string_view>

#include "perimeter/core/error.hpp"
#include "perimeter/core/format.hpp"
#include "perimeter/io/json_text.hpp"
#include "perimeter/io/scenario.hpp"
#include "perimeter/io/scenario_fields.hpp"
#include "perimeter/io/scenario_internal.hpp"
#include "perimeter/io/scenario_sink.hpp"

namespace perimeter::io {

const std::string& default_scenario_yaml() {
  static const std::string text = R"(# Built-in default: the paper's curve (Sec. 5.3) with six robots.
# R = 1.4 m (the Fig. 8 value) keeps the modulation continuous (R > 2 r~ + eps).
name: default
curve:
  preset: paper
team:
  augmented_radius: 0.6
  epsilon: 0.1
  defaults: {radius: 0.3, sensing_radius: 1.4}
  generate: {layout: ring, count: 6, radius: 2.2, center: [0, 0, -1.0], phase: 0.3}
control:
  v_max: 0.2
  saturation: clip
simulation:
  model: kinematic
  dt: 0.02
  duration: 60
  seed: 1
)";
  return text;
}

void write_scenario(ScenarioSink& out, const Scenario& sc, WriteStyle style) {
  namespace fields = scenario_fields;
  const bool full = style == WriteStyle::full;
  const Scenario defaults = fields::defaults_for(sc);
  // A section of scalar fields: always in full style, in minimal style only
  // when one of them differs from the reader's default.
  auto section = [&](const char* name) {
    const fields::Section& s = fields::section(name);
    if (!fields::written(s, sc, style, defaults)) return;
    out.key(name);
    out.begin_map();
    fields::write(out, s, sc, style, defaults);
    out.end_map();
  };
  out.begin_map();
  out.key("name");
  out.text(sc.name);
  out.key("curve");
  out.begin_map();
  const CurveSpec& c = sc.curve_spec;
  if (!c.preset.empty()) {
    out.key("preset");
    out.text(c.preset);
    const curve::PaperCurveParams paper0;
    const std::pair<const char*, std::pair<double, double>> params[] = {
        {"a", {c.paper.a, paper0.a}}, {"b", {c.paper.b, paper0.b}}, {"c", {c.paper.c, paper0.c}},
        {"d", {c.paper.d, paper0.d}}, {"e", {c.paper.e, paper0.e}}};
    for (const auto& [key, v] : params) {
      if (!full && v.first == v.second) continue;
      out.key(key);
      out.real(v.first);
    }
  } else {
    out.key("alpha1");
    out.text(c.alpha1, true);
    out.key("phi");
    out.text(c.phi, true);
    if (full || c.sigma != 1.0) {
      out.key("sigma");
      out.real(c.sigma);
    }
  }
  if (c.scale != 1.0) {
    out.key("scale");
    out.real(c.scale);
  }
  out.end_map();
  out.key("team");
  out.begin_map();
  fields::write(out, fields::section("team"), sc, style, defaults);
  if (const auto& d = fields::section("team.defaults"); fields::written(d, sc, style, defaults)) {
    out.key("defaults");
    out.begin_map(true);
    fields::write(out, d, sc, style, defaults);
    out.end_map();
  }
  out.key("robots");
  out.robots(sc, style);
  out.end_map();
  section("control");
  section("simulation");
  if (sc.model == config::Model::quadrotor) {
    section("vehicle");
    section("pipeline");
  }
  if (!sc.sensing.is_default()) section("sensing");  // only then: default run folders keep their bytes
  if (!sc.spacing.is_default()) {  // only then (docs/spacing.md): run folders without it keep their bytes
    out.key("spacing");
    out.begin_map();
    fields::write(out, fields::section("spacing"), sc, style, defaults);  // full: every value used, resolved
    if (const auto& b = sc.spacing.box) {
      out.key("box");
      out.begin_seq(true);
      for (const double v : {b->x_min, b->x_max, b->y_min, b->y_max}) out.real(v);
      out.end_seq();
    }
    out.end_map();
  }
  if (!sc.failures.empty()) {
    out.key("failures");
    out.begin_seq();
    for (const config::RobotFailure& f : sc.failures) {
      out.begin_map(true);
      out.key("id");
      out.integer(f.id);
      out.key("at");
      out.real(f.at);
      out.key("mode");
      out.text(config::to_string(f.mode));
      out.end_map();
    }
    out.end_seq();
  }
  scenario_detail::write_flight(out, sc, style, defaults);
  if (!sc.surveillance.is_default()) section("surveillance");  // only then: default run folders keep their bytes
  out.end_map();
}

namespace {

// The robot list (a line per robot: 10^6 for a generated team) is written by
// write_yaml directly, in the emitter's own form (flow maps, numbers as
// %.17g): the same bytes, 20x faster. A placeholder holds its place.
constexpr std::string_view kRobotsMark = "perimeter-robot-list-placeholder";

class YamlSink final : public ScenarioSink {
 public:
  explicit YamlSink(WriteStyle style) : style_(style) { out_.SetDoublePrecision(17); }
  void key(std::string_view k) override { out_ << YAML::Key << std::string(k) << YAML::Value; }
  void real(double v) override {
    if (style_ == WriteStyle::full) {
      out_ << v;
    } else {
      out_ << format::shortest(v);  // a plain scalar: reads back as the same double
    }
  }
  void integer(long long v) override { out_ << v; }
  void natural(std::uint64_t v) override { out_ << v; }
  void text(std::string_view v, bool quoted) override {
    if (quoted) out_ << YAML::DoubleQuoted;
    out_ << std::string(v);
  }
  void flag(bool v) override { out_ << (v ? "true" : "false"); }
  void begin_map(bool flow) override {
    if (flow) out_ << YAML::Flow;
    out_ << YAML::BeginMap;
  }
  void end_map() override { out_ << YAML::EndMap; }
  void begin_seq(bool flow) override {
    if (flow) out_ << YAML::Flow;
    out_ << YAML::BeginSeq;
  }
  void end_seq() override { out_ << YAML::EndSeq; }
  void robots(const Scenario& sc, WriteStyle) override {
    if (sc.robots.empty()) {
      out_ << YAML::BeginSeq << YAML::EndSeq;
    } else {
      out_ << std::string(kRobotsMark);
    }
  }
  const char* text() const { return out_.c_str(); }

 private:
  YAML::Emitter out_;
  WriteStyle style_;
};

class JsonSink final : public ScenarioSink {
 public:
  void key(std::string_view k) override { key_ = std::string(k); }
  void real(double v) override { put(v); }
  void integer(long long v) override { put(v); }
  void natural(std::uint64_t v) override { put(v); }
  void text(std::string_view v, bool) override { put(std::string(v)); }
  void flag(bool v) override { put(v); }
  void begin_map(bool) override { stack_.push_back(put(nlohmann::ordered_json::object())); }
  void end_map() override { stack_.pop_back(); }
  void begin_seq(bool) override { stack_.push_back(put(nlohmann::ordered_json::array())); }
  void end_seq() override { stack_.pop_back(); }
  void robots(const Scenario& sc, WriteStyle style) override {
    nlohmann::ordered_json& list = *put(nlohmann::ordered_json::array());
    for (const config::RobotSpec& r : sc.robots) {
      nlohmann::ordered_json e = {{"id", r.id}, {"position", {r.position.x(), r.position.y(), r.position.z()}}};
      if (style == WriteStyle::full || r.params.radius != sc.defaults.radius) e["radius"] = r.params.radius;
      if (style == WriteStyle::full || r.params.sensing_radius != sc.defaults.sensing_radius) {
        e["sensing_radius"] = r.params.sensing_radius;
      }
      list.push_back(std::move(e));
    }
  }
  const nlohmann::ordered_json& result() const { return root_; }

 private:
  // The value into the open map (under the last key) or list; the first is the root.
  nlohmann::ordered_json* put(nlohmann::ordered_json v) {
    if (stack_.empty()) {
      root_ = std::move(v);
      return &root_;
    }
    nlohmann::ordered_json& top = *stack_.back();
    if (top.is_array()) {
      top.push_back(std::move(v));
      return &top.back();
    }
    nlohmann::ordered_json& slot = top[key_];
    slot = std::move(v);
    return &slot;
  }
  nlohmann::ordered_json root_;
  std::vector<nlohmann::ordered_json*> stack_;
  std::string key_;
};

}  // namespace

void write_yaml(std::ostream& os, const Scenario& sc, WriteStyle style) {
  YamlSink sink(style);
  write_scenario(sink, sc, style);
  const std::string text(sink.text());
  if (sc.robots.empty()) {
    os << text << "\n";
    return;
  }
  // The mark ends a line, or the text (minimal style: team the last section).
  const std::string mark = "\n  robots: " + std::string(kRobotsMark);
  const std::size_t at = text.find(mark);
  if (at == std::string::npos) throw std::logic_error("to_yaml: robot list placeholder not found");
  os.write(text.data(), static_cast<std::streamsize>(at));
  // Streamed a block at a time: 10^6 robots never sit in memory as text.
  const bool full = style == WriteStyle::full;
  std::string list;
  list.reserve(1 << 20);
  list += "\n  robots:\n";
  auto put = [&](double v) {
    if (full) {
      format::append_general(list, v, 17);  // as yaml-cpp's emitter with SetDoublePrecision(17): %.17g
    } else {
      format::append_shortest(list, v);
    }
  };
  for (const auto& r : sc.robots) {
    list += "    - {id: ";
    list += std::to_string(r.id);
    list += ", position: [";
    put(r.position.x());
    list += ", ";
    put(r.position.y());
    list += ", ";
    put(r.position.z());
    list += "]";
    if (full || r.params.radius != sc.defaults.radius) {
      list += ", radius: ";
      put(r.params.radius);
    }
    if (full || r.params.sensing_radius != sc.defaults.sensing_radius) {
      list += ", sensing_radius: ";
      put(r.params.sensing_radius);
    }
    list += "}\n";
    if (list.size() > (1 << 20) - 256) {
      os.write(list.data(), static_cast<std::streamsize>(list.size()));
      list.clear();
    }
  }
  os.write(list.data(), static_cast<std::streamsize>(list.size()));
  const std::size_t rest = at + mark.size() + 1;  // and its newline
  if (rest < text.size()) {
    os.write(text.data() + rest, static_cast<std::streamsize>(text.size() - rest));
    os << "\n";
  }
}

std::string to_yaml(const Scenario& sc, WriteStyle style) {
  std::ostringstream os;
  write_yaml(os, sc, style);
  return os.str();
}

std::string to_json(const Scenario& sc) {
  JsonSink sink;
  write_scenario(sink, sc, WriteStyle::full);
  return json_text(sink.result(), -1);
}

}  // namespace perimeter::io
