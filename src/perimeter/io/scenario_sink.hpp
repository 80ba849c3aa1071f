// SPDX-License-Identifier: MIT
// Where a scenario is written to: the events of one writer
// (write_scenario, scenario_write.cpp) turned into YAML (scenario.yaml,
// `perimeter fit`'s output) or JSON (to_json: Python's Scenario.to_dict()).
// One writer, so that the forms cannot disagree on a key, an order or a
// value. Internal to io/.
#pragma once

#include <cstdint>
#include <string_view>

#include "perimeter/io/scenario.hpp"

namespace perimeter::io {

class ScenarioSink {
 public:
  virtual ~ScenarioSink() = default;
  virtual void key(std::string_view k) = 0;
  virtual void real(double v) = 0;
  virtual void integer(long long v) = 0;
  virtual void natural(std::uint64_t v) = 0;
  /// `quoted`: a double-quoted scalar in YAML (expressions).
  virtual void text(std::string_view v, bool quoted = false) = 0;
  virtual void flag(bool v) = 0;
  /// `flow`: {a: 1, b: 2} / [1, 2] on one line in YAML.
  virtual void begin_map(bool flow = false) = 0;
  virtual void end_map() = 0;
  virtual void begin_seq(bool flow = false) = 0;
  virtual void end_seq() = 0;
  /// team.robots (a line per robot in YAML, streamed for 10^6 robots);
  /// `style` minimal leaves out a radius or sensing_radius equal to
  /// team.defaults'.
  virtual void robots(const Scenario& sc, WriteStyle style) = 0;
};

/// The writer itself: the sections in their order, their scalar fields
/// from the field list (io/scenario_fields.hpp).
void write_scenario(ScenarioSink& out, const Scenario& sc, WriteStyle style);

}  // namespace perimeter::io
