// SPDX-License-Identifier: MIT
// The scenario's scalar fields, listed once (issue 15, item 5): each
// section's keys, what each one holds, its unit and meaning, how it is
// checked when read and when it is written. The YAML reader (scenario.cpp,
// scenario_flight.cpp, scenario_team.cpp), the writer (scenario_write.cpp:
// scenario.yaml, `perimeter fit`'s output, Python's Scenario.to_dict()) and
// `perimeter schema` all walk this list, so that a key added here is read,
// written and documented together.
//
// What is not a scalar (the curve's preset or expressions, the robot list
// and its layouts, spacing.box, the geofence, the pads, failures) keeps its
// own reader and writer: each of those has a structure of its own.
#pragma once

#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "perimeter/io/scenario.hpp"
#include "perimeter/io/yaml_reader.hpp"

namespace perimeter::io {
class ScenarioSink;
}

namespace perimeter::io::scenario_fields {

/// How a value is checked when read.
enum class Kind : std::uint8_t {
  number,        ///< a finite number
  positive,      ///< a finite number > 0
  non_negative,  ///< a finite number >= 0
  rate,          ///< an integer number of hertz, 1 to 10^6
  seed,          ///< an integer >= 0
  count,         ///< an integer from Field::lo to Field::hi
  flag,          ///< true or false
  choice,        ///< one word of a list (Field::choice)
};

/// Where a field's value lives in a Scenario: exactly one member is set.
struct Ref {
  double* real = nullptr;
  std::optional<double>* maybe = nullptr;  ///< empty: not given (not written)
  std::int64_t* i64 = nullptr;
  std::uint64_t* u64 = nullptr;
  std::size_t* size = nullptr;
  bool* flag = nullptr;
};

/// A word from a list (a mode, a model, a preset).
struct Choice {
  std::string (*get)(const Scenario&);                 ///< throws InputError when the value has no word
  bool (*set)(Scenario&, const std::string& word);    ///< false: not a word of the list
  std::string (*expected)();                          ///< "clip, normalize or scaled"
  const char* noun;                                   ///< "mode": "unknown mode 'x' (expected ...)"
};

struct Field {
  std::string_view key;
  Kind kind;
  std::string_view unit;  ///< "m", "m/s", "Hz", "s", "" (a pure number)
  std::string_view doc;   ///< what it is (and its equation), one line
  Ref (*ref)(Scenario&) = nullptr;  ///< null for a choice
  const Choice* choice = nullptr;
  /// Set: WriteStyle::full writes the value the run uses (given or not);
  /// else the stored value (an empty optional: not written, or `none`).
  double (*resolved)(const Scenario&) = nullptr;
  bool none_allowed = false;  ///< `none` empties an optional (written as none)
  /// Written in every style, WriteStyle::minimal included: the knobs every
  /// scenario shows (r~, eps, v_max, the saturation, the run's length).
  bool shown = false;
  std::string_view missing;   ///< non-empty: required, and this says what it is
  long long lo = 0, hi = 0;   ///< Kind::count's bounds
  std::string_view expected;  ///< non-empty: Kind::non_negative's words ("a finite length >= 0 [m]")
};

struct Section {
  std::string_view name;  ///< "pipeline", "flight.failsafe"
  std::span<const Field> fields;
  std::string_view doc;
};

/// Every section with scalar fields, in the order scenario.yaml has them.
std::span<const Section> sections();
/// The section named `name` (a logic_error when there is none).
const Section& section(std::string_view name);

/// The section's keys, then `extra` (keys with their own readers): what
/// YamlReader::expect_map allows.
std::vector<std::string> keys(const Section& s, std::initializer_list<const char*> extra = {});

/// Reads every field of `s` that `node` (a map) has, in the list's order,
/// into `sc`; a required field missing is refused. Messages as every reader's:
/// "source:line:col: section.key: expected ..., got ...".
void read(const YamlReader& rd, const YAML::Node& node, const Section& s, Scenario& sc);

/// The whole reading of a section whose other keys (`extra`) have readers
/// of their own: YamlReader::expect_map with keys(section(name), extra),
/// then read().
void read_section(const YamlReader& rd, const YAML::Node& node, std::string_view name, Scenario& sc,
                  std::initializer_list<const char*> extra = {});

/// Writes the fields of `s` as key/value pairs into the open map of `out`.
/// WriteStyle::minimal writes only the fields that are required, shown, or
/// whose value differs from `defaults`' (the scenario the reader makes
/// without them).
void write(ScenarioSink& out, const Section& s, const Scenario& sc, WriteStyle style, const Scenario& defaults);

/// Whether `style` writes section `s` at all: full style always; minimal
/// style when a field of it is required or shown, or differs from
/// `defaults`.
bool written(const Section& s, const Scenario& sc, WriteStyle style, const Scenario& defaults);

/// The scenario the reader makes when a section gives no field: `sc` with
/// every listed field at its default, the dependent ones (pipeline.seed and
/// sensing.seed follow simulation.seed; the vehicle's parameters follow
/// vehicle.preset) resolved as the reader resolves them.
Scenario defaults_for(const Scenario& sc);

/// The field list as a Markdown table per section (`perimeter schema`,
/// docs/scenario_fields.md).
std::string markdown();

}  // namespace perimeter::io::scenario_fields
