// SPDX-License-Identifier: MIT
// The scenario's scalar fields, listed once (scenario_fields.hpp).
#include "perimeter/io/scenario_fields.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <stdexcept>

#include "perimeter/control/spacing.hpp"
#include "perimeter/core/error.hpp"
#include "perimeter/core/format.hpp"
#include "perimeter/io/scenario_sink.hpp"
#include "perimeter/sensing/registry.hpp"

namespace perimeter::io::scenario_fields {

namespace {

// --- the words of the choices -------------------------------------------------

const Choice kSaturation{
    [](const Scenario& sc) { return std::string(control::to_string(sc.team.saturation)); },
    [](Scenario& sc, const std::string& w) { return control::parse_saturation(w, sc.team.saturation); },
    [] { return std::string("clip, normalize or scaled"); }, "mode"};

const Choice kModel{
    [](const Scenario& sc) { return std::string(config::to_string(sc.model)); },
    [](Scenario& sc, const std::string& w) { return config::parse_model(w, sc.model); },
    [] { return std::string("kinematic or quadrotor"); }, "model"};

// A preset sets the airframe and the gains; the overrides are read after it.
bool set_preset(Scenario& sc, const std::string& w) {
  config::VehicleConfig& v = sc.vehicle;
  if (w == "hummingbird") {
    v.params = dynamics::QuadrotorParams::hummingbird();
    v.gains = dynamics::Se3ControllerParams::hummingbird();
  } else if (w == "crazyflie") {
    v.params = dynamics::QuadrotorParams::crazyflie();
    v.gains = dynamics::Se3ControllerParams::crazyflie();
  } else {
    return false;
  }
  v.preset = w;
  return true;
}

const Choice kPreset{[](const Scenario& sc) { return sc.vehicle.preset; }, set_preset,
                     [] { return std::string("hummingbird or crazyflie"); }, "preset"};

const Choice kLayout{
    [](const Scenario& sc) -> std::string {
      switch (sc.vehicle.params.layout) {
        case dynamics::RotorLayout::plus: return "plus";
        case dynamics::RotorLayout::x: return "x";
        default: break;
      }
      // YAML's vehicle.layout is plus or x: never write another geometry as one of them.
      throw InputError(sc.source + ": vehicle.layout: a custom rotor geometry (RotorLayout::custom, set from C++ or "
                       "Python) has no scenario form (expected plus or x)");
    },
    [](Scenario& sc, const std::string& w) {
      if (w == "plus") {
        sc.vehicle.params.layout = dynamics::RotorLayout::plus;
      } else if (w == "x") {
        sc.vehicle.params.layout = dynamics::RotorLayout::x;
      } else {
        return false;
      }
      return true;
    },
    [] { return std::string("plus or x"); }, "layout"};

const Choice kSensingModel{[](const Scenario& sc) { return sc.sensing.model; },
                           [](Scenario& sc, const std::string& w) {
                             if (!sensing::has_model(w)) return false;
                             sc.sensing.model = w;
                             return true;
                           },
                           [] { return sensing::model_names(); }, "model"};

const Choice kGoto{[](const Scenario&) { return std::string("sequential"); },
                   [](Scenario& sc, const std::string& w) {
                     if (w != "sequential") return false;
                     sc.flight.goto_mode = config::GotoMode::sequential;
                     return true;
                   },
                   [] { return std::string("sequential"); }, "mode"};

// --- where the values live ----------------------------------------------------

Ref real(double& v) { return Ref{.real = &v}; }
Ref maybe(std::optional<double>& v) { return Ref{.maybe = &v}; }
Ref i64(std::int64_t& v) { return Ref{.i64 = &v}; }
Ref u64(std::uint64_t& v) { return Ref{.u64 = &v}; }

control::SpacingParams spacing_of(const Scenario& sc) { return sc.spacing.resolve(sc.team.v_max); }

// --- the list -----------------------------------------------------------------
// Each section in the order scenario.yaml writes it; within it, the order the
// keys are read and written (vehicle.preset first: the overrides follow it).

const Field kTeam[] = {
    {.key = "augmented_radius", .kind = Kind::positive, .unit = "m",
     .doc = "r~, one value for the team (Def. 2): a robot's body plus a margin",
     .ref = [](Scenario& s) { return real(s.team.augmented_radius); }, .missing = "r~ [m], Def. 2"},
    {.key = "epsilon", .kind = Kind::positive, .unit = "m", .doc = "eps, margin of Defs 3-4",
     .ref = [](Scenario& s) { return real(s.team.epsilon); }, .shown = true},
};

const Field kTeamDefaults[] = {
    {.key = "radius", .kind = Kind::positive, .unit = "m", .doc = "r_i, body radius of every robot that gives none",
     .ref = [](Scenario& s) { return real(s.defaults.radius); }, .shown = true},
    {.key = "sensing_radius", .kind = Kind::positive, .unit = "m",
     .doc = "R_i, detection radius (Def. 1) of every robot that gives none",
     .ref = [](Scenario& s) { return real(s.defaults.sensing_radius); }, .shown = true},
};

const Field kControl[] = {
    {.key = "v_max", .kind = Kind::positive, .unit = "m/s", .doc = "velocity limit (Sec. 5.2)",
     .ref = [](Scenario& s) { return real(s.team.v_max); }, .shown = true},
    {.key = "saturation", .kind = Kind::choice, .doc = "how eq. (4)'s command is limited to v_max (docs/saturation.md)",
     .choice = &kSaturation, .shown = true},
    {.key = "priority_tolerance", .kind = Kind::non_negative, .unit = "m",
     .doc = "Def. 6's tie band: offsets this close are decided by id (docs/priority.md); 0: exact ties only",
     .ref = [](Scenario& s) { return real(s.team.priority_tolerance); }, .expected = "a finite length >= 0 [m]"},
};

const Field kSimulation[] = {
    {.key = "model", .kind = Kind::choice, .doc = "the bodies: eq. (1) kinematic, or the Sec. 5.2 quadrotor pipeline",
     .choice = &kModel, .shown = true},
    {.key = "dt", .kind = Kind::positive, .unit = "s",
     .doc = "control period (quadrotor: 1 / pipeline.control_rate)",
     .ref = [](Scenario& s) { return real(s.simulation.dt); }, .shown = true},
    {.key = "duration", .kind = Kind::positive, .unit = "s", .doc = "simulated time",
     .ref = [](Scenario& s) { return real(s.simulation.duration); }, .shown = true},
    {.key = "seed", .kind = Kind::seed, .doc = "generated teams, and the default of every other seed",
     .ref = [](Scenario& s) { return u64(s.seed); }, .shown = true},
    {.key = "convergence_tolerance", .kind = Kind::positive, .doc = "V_i below this counts as converged",
     .ref = [](Scenario& s) { return real(s.simulation.convergence_tolerance); }},
};

const Field kVehicle[] = {
    {.key = "preset", .kind = Kind::choice, .doc = "where the airframe's and the gains' defaults come from",
     .choice = &kPreset},
    {.key = "mass", .kind = Kind::positive, .unit = "kg", .doc = "m",
     .ref = [](Scenario& s) { return real(s.vehicle.params.mass); }},
    {.key = "arm", .kind = Kind::positive, .unit = "m", .doc = "centre of mass to rotor axis",
     .ref = [](Scenario& s) { return real(s.vehicle.params.d); }},
    {.key = "yaw_coefficient", .kind = Kind::positive, .unit = "m", .doc = "yaw moment per unit thrust, k_m / k_f",
     .ref = [](Scenario& s) { return real(s.vehicle.params.c); }},
    {.key = "tau_m", .kind = Kind::non_negative, .unit = "s", .doc = "rotor thrust time constant; 0: instant",
     .ref = [](Scenario& s) { return real(s.vehicle.params.tau_m); }},
    {.key = "f_max", .kind = Kind::positive, .unit = "N", .doc = "maximum thrust of one rotor (4 f_max > m g)",
     .ref = [](Scenario& s) { return real(s.vehicle.params.f_max); }},
    {.key = "drag", .kind = Kind::non_negative, .unit = "N s/m", .doc = "world-frame drag, F = -drag v",
     .ref = [](Scenario& s) { return real(s.vehicle.params.linear_drag); }},
    {.key = "layout", .kind = Kind::choice, .doc = "rotor arms along the body axes (plus) or between them (x)",
     .choice = &kLayout},
    {.key = "k_q", .kind = Kind::positive, .unit = "N/m", .doc = "eq. (9) position gain",
     .ref = [](Scenario& s) { return real(s.vehicle.gains.k_q); }},
    {.key = "k_v", .kind = Kind::positive, .unit = "N s/m", .doc = "eq. (9) velocity gain",
     .ref = [](Scenario& s) { return real(s.vehicle.gains.k_v); }},
    {.key = "k_R", .kind = Kind::positive, .unit = "N m", .doc = "eq. (9) attitude gain",
     .ref = [](Scenario& s) { return real(s.vehicle.gains.k_R); }},
    {.key = "k_Omega", .kind = Kind::positive, .unit = "N m s/rad", .doc = "eq. (9) angular-rate gain",
     .ref = [](Scenario& s) { return real(s.vehicle.gains.k_Omega); }},
};

const Field kPipeline[] = {
    {.key = "physics_rate", .kind = Kind::rate, .unit = "Hz", .doc = "rigid body and on-board SE(3) control, eq. (9)",
     .ref = [](Scenario& s) { return i64(s.pipeline.physics_rate); }},
    {.key = "mocap_rate", .kind = Kind::rate, .unit = "Hz", .doc = "motion capture",
     .ref = [](Scenario& s) { return i64(s.pipeline.mocap_rate); }},
    {.key = "mocap_noise", .kind = Kind::number, .unit = "m", .doc = "std dev of each measured coordinate",
     .ref = [](Scenario& s) { return real(s.pipeline.mocap_noise); }},
    {.key = "mocap_latency", .kind = Kind::number, .unit = "s", .doc = "a multiple of 1 / physics_rate",
     .ref = [](Scenario& s) { return real(s.pipeline.mocap_latency); }},
    {.key = "control_rate", .kind = Kind::rate, .unit = "Hz",
     .doc = "the decentralized controller and eq. (8); divides physics_rate; 1 / simulation.dt",
     .ref = [](Scenario& s) { return i64(s.pipeline.control_rate); }},
    {.key = "radio_rate", .kind = Kind::rate, .unit = "Hz", .doc = "command link; divides physics_rate",
     .ref = [](Scenario& s) { return i64(s.pipeline.radio_rate); }},
    {.key = "radio_latency", .kind = Kind::number, .unit = "s", .doc = "a multiple of 1 / physics_rate",
     .ref = [](Scenario& s) { return real(s.pipeline.radio_latency); }},
    {.key = "radio_loss", .kind = Kind::number, .doc = "probability that one radio message is lost, [0, 1)",
     .ref = [](Scenario& s) { return real(s.pipeline.radio_loss); }},
    {.key = "seed", .kind = Kind::seed, .doc = "mocap noise and radio loss (default: simulation.seed)",
     .ref = [](Scenario& s) { return u64(s.pipeline.seed); }},
    {.key = "acceleration_limit", .kind = Kind::positive, .unit = "m/s^2",
     .doc = "cap on |qddot_d| of eq. (8); none: eq. (8) as printed",
     .ref = [](Scenario& s) { return maybe(s.pipeline.acceleration_limit); }, .none_allowed = true},
    {.key = "velocity_filter", .kind = Kind::positive, .unit = "s",
     .doc = "time constant of the low-pass on the mocap velocity; none: the raw difference",
     .ref = [](Scenario& s) { return maybe(s.pipeline.velocity_filter); }, .none_allowed = true},
};

const Field kSensing[] = {
    {.key = "model", .kind = Kind::choice, .doc = "the measurement model (docs/sensing.md)", .choice = &kSensingModel},
    {.key = "noise", .kind = Kind::number, .unit = "m", .doc = "std dev of each coordinate of a reported position",
     .ref = [](Scenario& s) { return real(s.sensing.noise); }},
    {.key = "dropout", .kind = Kind::number, .doc = "probability that one detection is lost, [0, 1]",
     .ref = [](Scenario& s) { return real(s.sensing.dropout); }},
    {.key = "delay", .kind = Kind::number, .unit = "s", .doc = "age of a reported position, in whole control steps",
     .ref = [](Scenario& s) { return real(s.sensing.delay); }},
    {.key = "rate", .kind = Kind::number, .unit = "Hz", .doc = "detections refreshed at this rate; unset: every step",
     .ref = [](Scenario& s) { return maybe(s.sensing.rate); }},
    {.key = "seed", .kind = Kind::seed, .doc = "noise and dropout draws (default: simulation.seed)",
     .ref = [](Scenario& s) { return u64(s.sensing.seed); }},
};

const Field kSpacing[] = {
    {.key = "enabled", .kind = Kind::flag, .doc = "even spacing along Gamma (docs/spacing.md); false: the paper's controller",
     .ref = [](Scenario& s) { return Ref{.flag = &s.spacing.enabled}; }},
    {.key = "nominal_speed", .kind = Kind::number, .unit = "m/s",
     .doc = "v_c; default 0.75 v_max, lower near the capacity bound",
     .ref = [](Scenario& s) { return maybe(s.spacing.nominal_speed); },
     .resolved = [](const Scenario& s) { return spacing_of(s).nominal_speed; }},
    {.key = "gain", .kind = Kind::number, .unit = "1/s", .doc = "k of the spacing law (gain dt < 1)",
     .ref = [](Scenario& s) { return real(s.spacing.gain); },
     .resolved = [](const Scenario& s) { return spacing_of(s).gain; }},
    {.key = "min_speed", .kind = Kind::number, .unit = "m/s", .doc = "lower clamp; default v_c / 2",
     .ref = [](Scenario& s) { return maybe(s.spacing.min_speed); },
     .resolved = [](const Scenario& s) { return spacing_of(s).min_speed; }},
    {.key = "max_speed", .kind = Kind::number, .unit = "m/s", .doc = "upper clamp; default v_max",
     .ref = [](Scenario& s) { return maybe(s.spacing.max_speed); },
     .resolved = [](const Scenario& s) { return spacing_of(s).max_speed; }},
    {.key = "ring_timeout", .kind = Kind::number, .unit = "s", .doc = "a ring neighbour silent this long is dropped",
     .ref = [](Scenario& s) { return real(s.spacing.ring_timeout); },
     .resolved = [](const Scenario& s) { return spacing_of(s).ring_timeout; }},
    {.key = "compensation", .kind = Kind::number, .unit = "1/s", .doc = "k_c >= 0 of the speed compensation; 0: off",
     .ref = [](Scenario& s) { return real(s.spacing.compensation); },
     .resolved = [](const Scenario& s) { return spacing_of(s).compensation; }},
};

const Field kSurveillance[] = {
    {.key = "bins", .kind = Kind::count, .doc = "points of Gamma whose idle time is measured",
     .ref = [](Scenario& s) { return Ref{.size = &s.surveillance.bins}; }, .lo = 1,
     .hi = static_cast<long long>(config::SurveillanceConfig::kMaxBins)},
    {.key = "watch_distance", .kind = Kind::number, .unit = "m", .doc = "a point is watched within this; default r~",
     .ref = [](Scenario& s) { return maybe(s.surveillance.watch_distance); }},
    {.key = "from", .kind = Kind::number, .unit = "s", .doc = "idle times counted from this time; default: convergence",
     .ref = [](Scenario& s) { return maybe(s.surveillance.from); }},
};

const Field kFlight[] = {
    {.key = "ground", .kind = Kind::number, .unit = "m", .doc = "z of the floor (the pads)",
     .ref = [](Scenario& s) { return real(s.flight.ground); }},
    {.key = "takeoff_height", .kind = Kind::number, .unit = "m", .doc = "above the ground",
     .ref = [](Scenario& s) { return real(s.flight.takeoff_height); }},
    {.key = "takeoff_speed", .kind = Kind::number, .unit = "m/s", .doc = "climb",
     .ref = [](Scenario& s) { return real(s.flight.takeoff_speed); }},
    {.key = "land_speed", .kind = Kind::number, .unit = "m/s", .doc = "descent",
     .ref = [](Scenario& s) { return real(s.flight.land_speed); }},
    {.key = "goto_speed", .kind = Kind::number, .unit = "m/s", .doc = "transit to the start",
     .ref = [](Scenario& s) { return real(s.flight.goto_speed); }},
    {.key = "arrive_tolerance", .kind = Kind::number, .unit = "m", .doc = "at a target when this close",
     .ref = [](Scenario& s) { return real(s.flight.arrive_tolerance); }},
    {.key = "clearance", .kind = Kind::number, .unit = "m", .doc = "planned gap between bodies beyond r_i + r_j",
     .ref = [](Scenario& s) { return real(s.flight.clearance); }},
    {.key = "goto", .kind = Kind::choice, .doc = "how the robots reach their starts: one at a time, in id order",
     .choice = &kGoto},
};

const Field kGeofence[] = {
    {.key = "margin", .kind = Kind::number, .unit = "m", .doc = "a robot's centre stays this far inside every face",
     .ref = [](Scenario& s) { return real(s.flight.geofence.value().margin); }},
    {.key = "lookahead", .kind = Kind::number, .unit = "s", .doc = "about to leave: q + lookahead v outside the fence",
     .ref = [](Scenario& s) { return real(s.flight.geofence.value().lookahead); }},
};

const Field kFailsafe[] = {
    {.key = "pose_timeout", .kind = Kind::number, .unit = "s", .doc = "no own pose this long: hover, then land",
     .ref = [](Scenario& s) { return real(s.flight.failsafe.pose_timeout); }},
    {.key = "neighbour_timeout", .kind = Kind::number, .unit = "s", .doc = "a neighbour's pose this old: hover, then land",
     .ref = [](Scenario& s) { return real(s.flight.failsafe.neighbour_timeout); }},
    {.key = "operator_timeout", .kind = Kind::number, .unit = "s",
     .doc = "no operator heartbeat this long: hover, then land; 0: not required",
     .ref = [](Scenario& s) { return real(s.flight.failsafe.operator_timeout); }},
    {.key = "hover_time", .kind = Kind::number, .unit = "s", .doc = "a failsafe hover this long becomes a landing",
     .ref = [](Scenario& s) { return real(s.flight.failsafe.hover_time); }},
    {.key = "stop_hover_time", .kind = Kind::number, .unit = "s", .doc = "emergency stop: zero velocity, landing after this",
     .ref = [](Scenario& s) { return real(s.flight.failsafe.stop_hover_time); }},
    {.key = "future_stamp", .kind = Kind::number, .unit = "s", .doc = "a stamp this far ahead of the clock is refused",
     .ref = [](Scenario& s) { return real(s.flight.failsafe.future_stamp); }},
    {.key = "stale_stamp", .kind = Kind::number, .unit = "s", .doc = "a stamp this far behind it is refused",
     .ref = [](Scenario& s) { return real(s.flight.failsafe.stale_stamp); }},
};

const Section kSections[] = {
    {"team", kTeam, "the team's shared parameters (the robots: docs/scenario.md)"},
    {"team.defaults", kTeamDefaults, "each robot's parameters unless it gives its own"},
    {"control", kControl, "the controller (eq. (4), Defs 1-6)"},
    {"simulation", kSimulation, "the run"},
    {"vehicle", kVehicle, "the airframe and its eq. (9) gains (model quadrotor only)"},
    {"pipeline", kPipeline, "Sec. 5.2's rates, noise and link (model quadrotor only)"},
    {"sensing", kSensing, "what each robot detects of its neighbours (docs/sensing.md)"},
    {"spacing", kSpacing, "even spacing along Gamma (docs/spacing.md); also `box: [x_min, x_max, y_min, y_max]`"},
    {"surveillance", kSurveillance, "idle-time metrics (docs/run_folder.md)"},
    {"flight", kFlight, "flight operations (docs/flying.md); also `pads`, `geofence`, `failsafe`"},
    {"flight.geofence", kGeofence, "the fence; also `box: {min, max}` or `polygon` with `floor` and `ceiling` [m]"},
    {"flight.failsafe", kFailsafe, "failsafe timings of world time"},
};

std::string words(const Field& f) {
  switch (f.kind) {
    case Kind::number: return "number";
    case Kind::positive: return "number > 0";
    case Kind::non_negative: return "number >= 0";
    case Kind::rate: return "integer 1 to 1000000";
    case Kind::seed: return "integer >= 0";
    case Kind::count: return "integer " + std::to_string(f.lo) + " to " + std::to_string(f.hi);
    case Kind::flag: return "true or false";
    case Kind::choice: return f.choice->expected();
  }
  return "";
}

}  // namespace

std::span<const Section> sections() { return kSections; }

const Section& section(std::string_view name) {
  for (const Section& s : kSections) {
    if (s.name == name) return s;
  }
  throw std::logic_error("scenario_fields::section: no section '" + std::string(name) + "'");
}

std::vector<std::string> keys(const Section& s, std::initializer_list<const char*> extra) {
  std::vector<std::string> out;
  for (const Field& f : s.fields) out.emplace_back(f.key);
  for (const char* k : extra) out.emplace_back(k);
  return out;
}

void read_section(const YamlReader& rd, const YAML::Node& node, std::string_view name, Scenario& sc,
                  std::initializer_list<const char*> extra) {
  const Section& s = section(name);
  rd.expect_map(node, std::string(name), keys(s, extra));
  read(rd, node, s, sc);
}

void read(const YamlReader& rd, const YAML::Node& node, const Section& s, Scenario& sc) {
  for (const Field& f : s.fields) {
    const std::string field = std::string(s.name) + "." + std::string(f.key);
    const YAML::Node n = node[std::string(f.key)];
    if (!n) {
      if (!f.missing.empty()) rd.fail(node, field, "missing (" + std::string(f.missing) + ")");
      continue;
    }
    if (f.kind == Kind::choice) {
      const std::string w = rd.text(n, field);
      if (!f.choice->set(sc, w)) {
        rd.fail(n, field, "unknown " + std::string(f.choice->noun) + " '" + w + "' (expected " + f.choice->expected() + ")");
      }
      continue;
    }
    const Ref r = f.ref(sc);
    switch (f.kind) {
      case Kind::number:
      case Kind::positive:
      case Kind::non_negative: {
        // `none` plain or quoted (as a choice's words are: JSON and Python dicts quote it).
        if (f.none_allowed && n.IsScalar() && n.Scalar() == "none") {
          r.maybe->reset();
          break;
        }
        const double v = f.kind == Kind::positive ? rd.positive(n, field) : rd.number(n, field);
        if (f.kind == Kind::non_negative && v < 0.0) {
          rd.fail(n, field, "expected " + std::string(f.expected.empty() ? "a number >= 0" : f.expected) + ", got " + n.Scalar());
        }
        if (r.real) {
          *r.real = v;
        } else {
          *r.maybe = v;
        }
        break;
      }
      case Kind::rate: {
        const long long v = rd.integer(n, field);
        if (v <= 0 || v > 1'000'000) rd.fail(n, field, "expected an integer rate from 1 to 1000000 [Hz], got " + n.Scalar());
        *r.i64 = v;
        break;
      }
      case Kind::seed: {
        const long long v = rd.integer(n, field);
        if (v < 0) rd.fail(n, field, "expected an integer >= 0");
        *r.u64 = static_cast<std::uint64_t>(v);
        break;
      }
      case Kind::count: {
        const long long v = rd.integer(n, field);
        if (v < f.lo || v > f.hi) {
          rd.fail(n, field, "expected an integer from " + std::to_string(f.lo) + " to " + std::to_string(f.hi));
        }
        *r.size = static_cast<std::size_t>(v);
        break;
      }
      case Kind::flag: {
        const std::string v = n.IsScalar() && n.Tag() != "!" ? n.Scalar() : std::string();
        if (v != "true" && v != "false") rd.fail(n, field, "expected true or false");
        *r.flag = v == "true";
        break;
      }
      case Kind::choice: break;  // above
    }
  }
}

namespace {

// Does field f of `sc` hold what it holds in `d`? (minimal style)
bool same(const Field& f, const Scenario& sc, const Scenario& d) {
  if (f.kind == Kind::choice) return f.choice->get(sc) == f.choice->get(d);
  const Ref a = f.ref(const_cast<Scenario&>(sc));  // read only
  const Ref b = f.ref(const_cast<Scenario&>(d));
  if (a.real) return *a.real == *b.real;
  if (a.maybe) return *a.maybe == *b.maybe;
  if (a.i64) return *a.i64 == *b.i64;
  if (a.u64) return *a.u64 == *b.u64;
  if (a.size) return *a.size == *b.size;
  return *a.flag == *b.flag;
}

}  // namespace

bool written(const Section& s, const Scenario& sc, WriteStyle style, const Scenario& defaults) {
  return style == WriteStyle::full || std::any_of(s.fields.begin(), s.fields.end(), [&](const Field& f) {
           return f.shown || !f.missing.empty() || !same(f, sc, defaults);
         });
}

void write(ScenarioSink& out, const Section& s, const Scenario& sc, WriteStyle style, const Scenario& defaults) {
  for (const Field& f : s.fields) {
    if (style == WriteStyle::minimal && f.missing.empty() && !f.shown && same(f, sc, defaults)) continue;
    if (f.kind == Kind::choice) {
      const std::string w = f.choice->get(sc);
      out.key(f.key);
      out.text(w);
      continue;
    }
    const Ref r = f.ref(const_cast<Scenario&>(sc));  // read only
    if (style == WriteStyle::full && f.resolved) {
      out.key(f.key);
      out.real(f.resolved(sc));
      continue;
    }
    if (r.maybe) {
      if (!*r.maybe) {
        if (!f.none_allowed) continue;  // not given: the reader's default
        out.key(f.key);
        out.text("none");
        continue;
      }
      out.key(f.key);
      out.real(**r.maybe);
      continue;
    }
    out.key(f.key);
    if (r.real) {
      out.real(*r.real);
    } else if (r.i64) {
      out.integer(*r.i64);
    } else if (r.u64) {
      out.natural(*r.u64);
    } else if (r.size) {
      out.natural(*r.size);
    } else {
      out.flag(*r.flag);
    }
  }
}

Scenario defaults_for(const Scenario& sc) {
  Scenario d;
  d.source = sc.source;
  d.seed = sc.seed;
  d.pipeline.seed = sc.seed;  // read_pipeline, read_sensing: the seeds follow simulation.seed
  d.sensing.seed = sc.seed;
  // The airframe's defaults follow the preset (which itself stays at its
  // default, so that a preset given is written).
  (void)set_preset(d, sc.vehicle.preset);
  d.vehicle.preset = Scenario{}.vehicle.preset;
  if (sc.flight.geofence) d.flight.geofence = config::Geofence{};
  return d;
}

std::string markdown() {
  Scenario d = defaults_for(Scenario{});
  d.flight.geofence = config::Geofence{};  // for flight.geofence's defaults; no other section reads it
  std::string o;
  o += "<!-- Generated by `perimeter schema` from src/perimeter/io/scenario_fields.cpp: do not edit. -->\n";
  o += "# Scenario fields\n\n";
  o += "Every scalar field of a scenario file, with its unit, what the reader accepts and its default. "
       "The reader, the writer (a run folder's `scenario.yaml`, `perimeter fit`'s output, Python's "
       "`Scenario.to_dict()`) and this page are made from one list, so they cannot disagree. The curve, "
       "the robot list and its layouts, `spacing.box`, the geofence's shape, the pads and `failures` have "
       "a structure of their own: see docs/scenario.md.\n";
  for (const Section& s : kSections) {
    std::string doc(s.doc);
    doc[0] = static_cast<char>(std::toupper(static_cast<unsigned char>(doc[0])));
    o += "\n## `" + std::string(s.name) + "`\n\n" + doc + ".\n\n";
    o += "| key | unit | accepts | default | meaning |\n|---|---|---|---|---|\n";
    for (const Field& f : s.fields) {
      std::string def;
      if (!f.missing.empty()) {
        def = "required";
      } else if (f.kind == Kind::choice) {
        def = f.choice->get(d);
      } else {
        const Ref r = f.ref(d);
        if (r.real) def = format::shortest(*r.real);
        if (r.maybe) def = *r.maybe ? format::shortest(**r.maybe) : std::string("unset");
        if (r.i64) def = std::to_string(*r.i64);
        if (r.u64) def = s.name == "simulation" ? std::to_string(*r.u64) : "simulation.seed";
        if (r.size) def = std::to_string(*r.size);
        if (r.flag) def = *r.flag ? "true" : "false";
      }
      std::string accepts = words(f);
      if (f.none_allowed) accepts += ", or none";
      std::string doc;  // a '|' would end the table's cell
      for (const char ch : f.doc) doc += ch == '|' ? std::string("\\|") : std::string(1, ch);
      o += "| `" + std::string(f.key) + "` | " + std::string(f.unit) + " | " + accepts + " | " + def + " | " + doc + " |\n";
    }
  }
  return o;
}

}  // namespace perimeter::io::scenario_fields
