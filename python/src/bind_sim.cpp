// SPDX-License-Identifier: MIT
// sim/ and io/: scenarios, the kinematic swarm (eq. (1)), the run loop with an
// observer that collects numpy arrays, and `perimeter control` for a team.
#include <chrono>
#include <limits>
#include <optional>
#include <type_traits>

#include "bind_control.hpp"
#include "perimeter/io/output_estimate.hpp"
#include "perimeter/io/positions_csv.hpp"
#include "perimeter/io/run_folder.hpp"
#include "perimeter/io/scenario.hpp"
#include "perimeter/io/scenario_run.hpp"
#include "perimeter/sim/swarm_engine.hpp"
#include "perimeter/sim/simulation.hpp"

namespace perimeter::python {
namespace {

using sim::RobotSpec;

/// Python's KinematicSwarm (eq. (1)): the production engine (sim::SwarmEngine,
/// the CLI's, the same bits on any thread count), with the robots as given
/// and every robot's full ControlOutput kept for `outputs`.
struct KinematicSwarm {
  std::vector<RobotSpec> robots;
  sim::SwarmEngine engine;

  KinematicSwarm(control::Controller controller, std::vector<RobotSpec> r)
      : robots(std::move(r)), engine(std::move(controller), robots, options()) {}
  static sim::EngineOptions options() {
    sim::EngineOptions o;
    o.full_outputs = true;
    return o;
  }
};

// The observer interface is being generalised (StepObserver::on_state takes
// the swarm or a SwarmView, depending on the version of sim/): the
// collector takes whatever on_state's third parameter is and reads it
// through the accessors below, which accept either form.
template <class>
struct third_parameter;
template <class C, class R, class A0, class A1, class A2, class A3>
struct third_parameter<R (C::*)(A0, A1, A2, A3)> {
  using type = A2;
};
using ObservedSwarm = typename third_parameter<decltype(&sim::StepObserver::on_state)>::type;

template <class V>
auto observed_positions(const V& v) {
  if constexpr (requires { v.positions.size(); }) return v.positions; else return v.positions();
}
template <class V>
auto observed_outputs(const V& v) {
  if constexpr (requires { v.outputs.size(); }) return v.outputs; else return v.outputs();
}
template <class V>
Vec3 observed_velocity(const V& v, std::size_t i) {
  if constexpr (requires { v.velocities.size(); }) {
    return v.velocities[i];  // the true velocity (kinematic: the command v)
  } else {
    return observed_outputs(v)[i].v;  // kinematic: qdot = v (eq. (1))
  }
}

/// Everything a run produces, as flat buffers: rows of the logged steps
/// (0, K, 2K, ..., and the last), as trajectory.csv and metrics.csv hold.
struct RunBuffers {
  std::size_t robots = 0;
  std::vector<double> t;
  std::vector<double> positions, velocities;                  // T * N * 3
  std::vector<double> alpha1, alpha2, phi, lambda, rho;       // T * N
  std::vector<double> W, max_V, min_distance, min_clearance, sum_speed;  // T
};

class ArrayCollector final : public sim::StepObserver {
 public:
  ArrayCollector(RunBuffers& b, std::size_t robots, std::size_t steps, std::size_t log_every)
      : b_(b), steps_(steps), every_(log_every) {
    b_.robots = robots;
    const std::size_t rows = steps / log_every + 2;
    b_.t.reserve(rows);
    b_.positions.reserve(rows * robots * 3);
    b_.velocities.reserve(rows * robots * 3);
  }

  void on_state(std::size_t k, double t, ObservedSwarm view, const metrics::StepMetrics& m) override {
    if (k % every_ != 0 && k != steps_) return;
    const auto pos = observed_positions(view);
    const auto out = observed_outputs(view);
    b_.t.push_back(t);
    for (std::size_t i = 0; i < b_.robots; ++i) {
      const Vec3 vel = observed_velocity(view, i);
      for (int c = 0; c < 3; ++c) {
        b_.positions.push_back(pos[i][c]);
        b_.velocities.push_back(vel[c]);
      }
      b_.alpha1.push_back(out[i].alpha1);
      b_.alpha2.push_back(out[i].alpha2);
      b_.phi.push_back(out[i].phi);
      b_.lambda.push_back(out[i].lambda);
      b_.rho.push_back(out[i].rho);
    }
    b_.W.push_back(m.W);
    b_.max_V.push_back(m.max_V);
    b_.min_distance.push_back(m.min_distance);
    b_.min_clearance.push_back(m.min_clearance);
    b_.sum_speed.push_back(m.sum_speed);
  }

 private:
  RunBuffers& b_;
  std::size_t steps_;
  std::size_t every_;
};

py::array_t<double> to_array(const std::vector<double>& v, std::vector<py::ssize_t> shape) {
  py::array_t<double> a(shape);
  std::copy(v.begin(), v.end(), a.mutable_data());
  return a;
}

/// What Python's RunResult holds.
struct RunResult {
  py::array_t<int> ids;
  py::dict trajectory;
  py::dict metrics;
  py::dict summary;
};

RunResult make_result(const RunBuffers& b, std::span<const RobotSpec> robots, py::dict summary) {
  const auto T = static_cast<py::ssize_t>(b.t.size());
  const auto N = static_cast<py::ssize_t>(b.robots);
  RunResult r;
  r.ids = py::array_t<int>(N);
  for (py::ssize_t i = 0; i < N; ++i) r.ids.mutable_data()[i] = robots[static_cast<std::size_t>(i)].id;
  r.trajectory["t"] = to_array(b.t, {T});
  r.trajectory["positions"] = to_array(b.positions, {T, N, 3});
  r.trajectory["velocities"] = to_array(b.velocities, {T, N, 3});
  r.trajectory["alpha1"] = to_array(b.alpha1, {T, N});
  r.trajectory["alpha2"] = to_array(b.alpha2, {T, N});
  r.trajectory["phi"] = to_array(b.phi, {T, N});
  r.trajectory["lambda"] = to_array(b.lambda, {T, N});
  r.trajectory["rho"] = to_array(b.rho, {T, N});
  r.metrics["t"] = to_array(b.t, {T});
  r.metrics["W"] = to_array(b.W, {T});
  r.metrics["max_V"] = to_array(b.max_V, {T});
  r.metrics["min_distance"] = to_array(b.min_distance, {T});
  r.metrics["min_clearance"] = to_array(b.min_clearance, {T});
  r.metrics["sum_speed"] = to_array(b.sum_speed, {T});
  r.summary = std::move(summary);
  return r;
}

// summary.json's form (io::run_summary_json, its one definition) as a dict.
py::dict summary_dict(const metrics::RunSummary& s, std::span<const RobotSpec> robots, double dt, double wall) {
  return py::module_::import("json").attr("loads")(io::run_summary_json(s, robots, dt, wall));
}

std::size_t check_log_every(long long log_every) {
  if (log_every < 1) throw InputError("log_every: expected an integer >= 1, got " + std::to_string(log_every));
  return static_cast<std::size_t>(log_every);
}

/// sim::run with the collector; the GIL is released while it runs.
std::pair<metrics::RunSummary, double> run_collect(sim::SwarmEngine& engine, const sim::SimulationConfig& config,
                                                   std::size_t log_every, RunBuffers& b) {
  ArrayCollector collector(b, engine.size(), config.steps(), log_every);
  py::gil_scoped_release nogil;
  const auto t0 = std::chrono::steady_clock::now();
  // The collector reads the view at the logged steps only.
  metrics::RunSummary s = sim::run(engine, config, &collector, log_every);
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return {std::move(s), wall};
}

/// Hands every state to the collector and, when Python asked for a run
/// folder, to `perimeter run`'s own writer (io::RunWriter).
class FanOut final : public sim::StepObserver {
 public:
  FanOut(sim::StepObserver& a, sim::StepObserver* b) : a_(a), b_(b) {}
  void on_state(std::size_t k, double t, const sim::SwarmView& view, const metrics::StepMetrics& m) override {
    a_.on_state(k, t, view, m);
    if (b_) b_->on_state(k, t, view, m);
  }

 private:
  sim::StepObserver& a_;
  sim::StepObserver* b_;
};

RunResult run_scenario(const io::Scenario& sc, const Integer& log_every, const py::object& out,
                       const py::object& trajectory, const Integer& threads_in, const py::object& max_output) {
  const std::size_t every = check_log_every(as_integer(log_every, "log_every"));
  const io::TrajectoryFormat format = io::parse_trajectory_format(as_text(trajectory, "trajectory"), "trajectory");
  const long long threads = as_integer(threads_in, "threads");
  if (threads < 0 || threads > 4096) {
    throw InputError("threads: expected an integer in [0, 4096] (0: all cores), got " + std::to_string(threads));
  }
  std::optional<io::RunWriter> writer;  // `perimeter run --out DIR --trajectory FORMAT --log-every K`'s files
  if (!out.is_none()) {
    // The CLI's --max-output (default 1G): a str as the CLI takes it, a number of bytes, or None (no limit).
    double limit = std::numeric_limits<double>::infinity();
    std::string limit_text = "None";
    if (py::isinstance<py::str>(max_output)) {
      limit_text = py::cast<std::string>(max_output);
      try {
        limit = io::parse_byte_size(limit_text, "max_output");
      } catch (const InputError&) {
        throw InputError("max_output: expected a size such as '500M' or '2G' (K, M, G, T: decimal), a number of "
                         "bytes, or None (no limit), got '" + limit_text + "'");
      }
      limit_text = "'" + limit_text + "'";
    } else if (!max_output.is_none()) {
      limit = as_real(max_output, "max_output", false);
      if (!(limit >= 0.0)) throw InputError("max_output: expected a size >= 0, got " + std::string(py::str(max_output)));
      limit_text = std::string(py::str(max_output));
    }
    io::OutputOptionSpelling spelling;
    spelling.binary = "trajectory='binary'";
    spelling.log_every = "log_every=";
    spelling.none = "trajectory='none'";
    spelling.limit = "max_output";
    spelling.no_limit = "None";
    io::check_output_limit("perimeter.run", sc.source, sc.robots.size(), sc.simulation.steps(), every, format, limit,
                           "= " + limit_text, spelling, sc.model == config::Model::quadrotor);
    const std::string dir = py::str(py::module_::import("os").attr("fspath")(out));
    writer.emplace(dir, sc, every, format);
  }
  RunBuffers b;
  ArrayCollector collector(b, sc.robots.size(), sc.simulation.steps(), every);
  FanOut observers(collector, writer ? &*writer : nullptr);
  io::ScenarioRun r;
  {
    py::gil_scoped_release nogil;
    // The CLI's run (io/scenario_run.hpp): the scenario's body model, the one run loop.
    r = io::run_scenario(sc, &observers, every, static_cast<unsigned>(threads));
    if (writer) writer->commit(r.summary, r.wall_seconds, r.tracking);
  }
  // summary.json's content, as `perimeter run` writes it.
  py::dict summary = py::module_::import("json").attr("loads")(io::summary_json(sc, r.summary, r.wall_seconds, r.tracking));
  return make_result(b, sc.robots, std::move(summary));
}

py::array_t<double> positions_of(std::span<const Vec3> p) {
  py::array_t<double> a({static_cast<py::ssize_t>(p.size()), py::ssize_t{3}});
  double* d = a.mutable_data();
  for (std::size_t i = 0; i < p.size(); ++i) {
    for (int c = 0; c < 3; ++c) d[3 * i + c] = p[i][c];
  }
  return a;
}

py::array_t<double> spec_positions(const std::vector<RobotSpec>& robots) {
  std::vector<Vec3> p(robots.size());
  for (std::size_t i = 0; i < robots.size(); ++i) p[i] = robots[i].position;
  return positions_of(p);
}

std::vector<RobotSpec> robots_at(const io::Scenario& sc, const py::object& positions) {
  if (py::isinstance<py::str>(positions) || py::hasattr(positions, "__fspath__")) {
    const std::string path = py::str(py::module_::import("os").attr("fspath")(positions));
    return io::read_positions_csv(path, sc);
  }
  const Points p = as_point_list(ArrayLike{positions}, "positions");
  require_finite(p, "positions");
  if (p.n != sc.robots.size()) {
    throw InputError("positions: expected one row per robot of the scenario (" + std::to_string(sc.robots.size()) +
                     "), got " + std::to_string(p.n));
  }
  std::vector<RobotSpec> robots = sc.robots;
  std::vector<int> lines(robots.size(), 0);
  for (std::size_t i = 0; i < robots.size(); ++i) robots[i].position = p.at(i);
  io::check_no_overlap(robots, "positions", lines);
  return robots;
}

}  // namespace

void bind_sim(py::module_& m) {
  py::class_<RobotSpec> robot_spec(m, "RobotSpec", "One robot of a team: an id, where it starts, its own parameters.");
  robot_spec
      .def(py::init([](const Integer& id_in, const ArrayLike& position, const control::RobotParams& params) {
             const long long id = as_integer(id_in, "id");
             if (id < 0 || id > std::numeric_limits<int>::max()) {
               throw InputError("id: expected an integer in [0, 2^31 - 1], got " + std::to_string(id));
             }
             return RobotSpec{static_cast<int>(id), as_vec3(position, "position"), params};
           }),
           py::arg("id"), py::arg("position"), py::arg("params") = control::RobotParams{})
      .def_readwrite("id", &RobotSpec::id)
      .def_readwrite("params", &RobotSpec::params);
  def_view(robot_spec, "position", &RobotSpec::position, "q_i(0) [m] (3,)");
  robot_spec.def("__repr__", [](const RobotSpec& r) {
        auto f = [](double x) { return py::repr(py::float_(x)).cast<std::string>(); };
        return "RobotSpec(id=" + std::to_string(r.id) + ", position=[" + f(r.position.x()) + ", " +
               f(r.position.y()) + ", " + f(r.position.z()) + "], radius=" + f(r.params.radius) +
               ", sensing_radius=" + f(r.params.sensing_radius) + ")";
      });

  py::class_<sim::SimulationConfig> config_class(m, "SimulationConfig",
                                                 "What a run is (the scenario's `simulation:` section).");
  config_class
      .def(py::init([](const Real& dt, const Real& duration, const Real& tol) {
             return sim::SimulationConfig{as_real(dt, "dt", true), as_real(duration, "duration", true),
                                          as_real(tol, "convergence_tolerance", true)};
           }),
           py::arg("dt") = real(0.02), py::arg("duration") = real(60.0), py::arg("convergence_tolerance") = real(1e-4));
  def_real(config_class, "dt", &sim::SimulationConfig::dt, "control period [s]");
  def_real(config_class, "duration", &sim::SimulationConfig::duration, "[s]");
  def_real(config_class, "convergence_tolerance", &sim::SimulationConfig::convergence_tolerance,
           "`converged`: every V_i <= this at the end");
  config_class.def("steps", &sim::SimulationConfig::steps, "duration / dt rounded up.");

  py::class_<metrics::StepMetrics>(m, "StepMetrics", "The team's figures at one step (Sec. 4, Fig. 8).")
      .def_readonly("t", &metrics::StepMetrics::t, "[s]")
      .def_readonly("W", &metrics::StepMetrics::W, "eq. (6): sum of V_i")
      .def_readonly("max_V", &metrics::StepMetrics::max_V)
      .def_readonly("min_distance", &metrics::StepMetrics::min_distance, "min Delta_ij [m] (inf: none measured)")
      .def_readonly("min_clearance", &metrics::StepMetrics::min_clearance, "min Delta_ij - r_i - r_j [m]")
      .def_readonly("sum_speed", &metrics::StepMetrics::sum_speed, "sum of |v_i| [m/s]");

  py::class_<io::Scenario>(m, "Scenario",
                           "A resolved scenario (defaults applied, generators expanded, validated). Build one with\n"
                           "load_scenario() (path, YAML text or dict), load_scenario_file() or parse_scenario().")
      .def_readonly("source", &io::Scenario::source, "file name used in messages")
      .def_readonly("name", &io::Scenario::name)
      .def_readonly("curve", &io::Scenario::curve)
      .def_readonly("team", &io::Scenario::team)
      .def_readonly("defaults", &io::Scenario::defaults)
      .def_readonly("robots", &io::Scenario::robots)
      .def_property_readonly(
          "model", [](const io::Scenario& sc) { return std::string(config::to_string(sc.model)); },
          "simulation.model: 'kinematic' or 'quadrotor'")
      .def_readonly("simulation", &io::Scenario::simulation)
      .def_readonly("seed", &io::Scenario::seed)
      .def_readonly("warnings", &io::Scenario::warnings, "guarantees of the paper this scenario voids")
      .def_readonly("notes", &io::Scenario::notes,
                    "defaults the reader chose from the scenario itself, in words (e.g. spacing.nominal_speed "
                    "lowered near the capacity bound)")
      .def_property_readonly(
          "ids",
          [](const io::Scenario& sc) {
            py::array_t<int> a(static_cast<py::ssize_t>(sc.robots.size()));
            for (std::size_t i = 0; i < sc.robots.size(); ++i) a.mutable_data()[i] = sc.robots[i].id;
            return a;
          },
          "robot ids (N,), in the scenario's order")
      .def_property_readonly("positions", [](const io::Scenario& sc) { return spec_positions(sc.robots); },
                             "start positions (N, 3) [m]")
      .def(
          "to_yaml",
          [](const io::Scenario& sc, const std::string& style) {
            if (style != "full" && style != "minimal") {
              throw py::value_error("style: expected 'full' or 'minimal', got '" + style + "'");
            }
            return io::to_yaml(sc, style == "full" ? io::WriteStyle::full : io::WriteStyle::minimal);
          },
          py::arg("style") = "full",
          "The resolved scenario as YAML. style='full' (default): every value the run uses, as `perimeter run`\n"
          "writes scenario.yaml; 'minimal': only what differs from the reader's defaults, shortest numbers\n"
          "(as `perimeter fit` writes). Both read back to the same scenario.")
      .def(
          "to_dict",
          [](const io::Scenario& sc) { return py::module_::import("json").attr("loads")(io::to_json(sc)); },
          "The resolved scenario as a dict: the keys, nesting and values of to_yaml() (one field list,\n"
          "docs/scenario_fields.md). load_scenario(sc.to_dict()) gives the same scenario back.")
      .def("controller", [](const io::Scenario& sc) { return control::Controller(sc.curve, sc.team); },
           "A Controller for this scenario's curve and team.")
      .def("__repr__", [](const io::Scenario& sc) {
        return "<Scenario '" + sc.name + "': " + std::to_string(sc.robots.size()) + " robots, " + std::string(config::to_string(sc.model)) + ", " +
               std::to_string(sc.simulation.steps()) + " steps>";
      });

  m.def("load_scenario_file", &io::load_scenario_file, py::arg("path"),
        "Reads, validates and resolves a scenario file. Raises InputError naming file, line and field.");
  m.def("parse_scenario", &io::parse_scenario, py::arg("yaml_text"), py::arg("source") = "<string>",
        "The same from YAML text; `source` names it in messages.");
  m.def("default_scenario_yaml", &io::default_scenario_yaml, "The built-in default scenario (six robots).");

  m.def(
      "read_positions_csv",
      [](const std::string& path, const io::Scenario& sc) { return io::read_positions_csv(path, sc); },
      py::arg("path"), py::arg("scenario"),
      "Reads a positions file (header id,x,y,z) into the scenario's robots, in the scenario's order.");

  m.def(
      "control_step",
      [](const io::Scenario& sc, const py::object& positions) {
        const std::vector<RobotSpec> robots = robots_at(sc, positions);
        const control::Controller controller(sc.curve, sc.team);
        std::vector<double> flat(3 * robots.size());
        std::vector<control::RobotParams> params(robots.size());
        std::vector<int> ids(robots.size());
        for (std::size_t i = 0; i < robots.size(); ++i) {
          for (int c = 0; c < 3; ++c) flat[3 * i + c] = robots[i].position[c];
          params[i] = robots[i].params;
          ids[i] = robots[i].id;
        }
        return team_commands(controller, Points{flat.data(), robots.size(), false}, params, ids);
      },
      py::arg("scenario"), py::arg("positions"),
      "`perimeter control --scenario S --positions P`: every robot's step for the given positions, a\n"
      "positions CSV path (header id,x,y,z, any order) or an (N, 3) array in the scenario's order.\n"
      "Returns a dict of arrays in the scenario's order: id, u, phi, lambda, rho, v (as the CLI's CSV)\n"
      "and xi_phi, xi_lambda, xi_rho, theta, alpha1, alpha2, detected, state.");

  py::class_<KinematicSwarm>(m, "KinematicSwarm",
                             "N kinematic robots, eq. (1), under the decentralized controller with a zero-order\n"
                             "hold: q_{k+1} = q_k + dt v_k. Step it with compute_commands(t) then advance(dt).")
      .def(py::init([](control::Controller c, std::vector<RobotSpec> robots) {
             return std::make_unique<KinematicSwarm>(std::move(c), std::move(robots));
           }),
           py::arg("controller"), py::arg("robots"))
      .def(py::init([](const io::Scenario& sc) {
             if (sc.model != config::Model::kinematic) {
               throw InputError(sc.source + ": simulation.model: '" + std::string(config::to_string(sc.model)) +
                                "': KinematicSwarm is eq. (1) only; use perimeter.run(scenario) to fly this scenario "
                                "as `perimeter run` does, or KinematicSwarm(scenario.controller(), scenario.robots) "
                                "to fly its team kinematically");
             }
             auto swarm = std::make_unique<KinematicSwarm>(control::Controller(sc.curve, sc.team), sc.robots);
             swarm->engine.set_sensing(sc.sensing, sc.simulation.dt);  // the scenario's sensing layer
             return swarm;
           }),
           py::arg("scenario"),
           "The scenario's team at its start positions (a kinematic scenario: InputError for another model).")
      .def(
          "compute_commands",
          [](KinematicSwarm& s, const Real& t_in) {
            const double t = as_real(t_in, "t", true);
            std::vector<metrics::RobotPair> touching;
            metrics::StepMetrics mm;
            {
              py::gil_scoped_release nogil;
              mm = s.engine.compute_commands(t, touching);
            }
            return py::make_tuple(mm, touching);
          },
          py::arg("t"),
          "Phase 1: every robot's command from the current snapshot. Returns (StepMetrics, touching pairs\n"
          "of robot indices).")
      .def(
          "advance",
          [](KinematicSwarm& s, const Real& dt_in) {
            const double dt = as_real(dt_in, "dt");
            if (!std::isfinite(dt) || !(dt > 0.0)) throw InputError("dt: expected a finite number > 0");
            s.engine.advance(dt);
          },
          py::arg("dt"), "Phase 2: q <- q + dt v with v from the last compute_commands().")
      .def("size", [](const KinematicSwarm& s) { return s.engine.size(); })
      .def("__len__", [](const KinematicSwarm& s) { return s.engine.size(); })
      .def_property_readonly("robots", [](const KinematicSwarm& s) { return s.robots; })
      .def_property_readonly(
          "positions",
          [](const KinematicSwarm& s) {
            std::vector<Vec3> q(s.engine.size());
            for (std::size_t i = 0; i < q.size(); ++i) q[i] = s.engine.position(i);
            return positions_of(q);
          },
          "current positions (N, 3) [m]")
      .def_property_readonly(
          "velocities",
          [](const KinematicSwarm& s) {
            std::vector<Vec3> v(s.engine.size());
            for (std::size_t i = 0; i < v.size(); ++i) v[i] = s.engine.output(i).v;
            return positions_of(v);
          },
          "commands v (N, 3) of the last compute_commands() [m/s] (eq. (1): qdot = v)")
      .def_property_readonly(
          "outputs",
          [](const KinematicSwarm& s) {
            py::list l;
            for (std::size_t i = 0; i < s.engine.size(); ++i) l.append(ControlStep{s.engine.output(i), {}});
            return l;
          },
          "ControlOutput of every robot at the last compute_commands()")
      .def("first_non_finite", [](const KinematicSwarm& s) { return s.engine.first_non_finite(); },
           "First robot index whose curve values or command are not finite, or None.")
      .def("memory_bytes", [](const KinematicSwarm& s) { return s.engine.memory_bytes(); })
      .def_property_readonly("controller", [](const KinematicSwarm& s) { return s.engine.controller(); });

  py::class_<RunResult>(m, "RunResult",
                        "A run as arrays. trajectory: t (T,), positions and velocities (T, N, 3), alpha1, alpha2,\n"
                        "phi, lambda, rho (T, N) -- the rows of trajectory.csv; metrics: t, W, max_V, min_distance,\n"
                        "min_clearance, sum_speed (T,) -- metrics.csv (inf where no pair was measured);\n"
                        "summary: summary.json as a dict; ids (N,).")
      .def_readonly("ids", &RunResult::ids)
      .def_readonly("trajectory", &RunResult::trajectory)
      .def_readonly("metrics", &RunResult::metrics)
      .def_readonly("summary", &RunResult::summary)
      .def_property_readonly("t", [](const RunResult& r) { return r.trajectory["t"]; })
      .def_property_readonly("positions", [](const RunResult& r) { return r.trajectory["positions"]; })
      .def_property_readonly("velocities", [](const RunResult& r) { return r.trajectory["velocities"]; })
      .def_property_readonly("alpha1", [](const RunResult& r) { return r.trajectory["alpha1"]; })
      .def_property_readonly("alpha2", [](const RunResult& r) { return r.trajectory["alpha2"]; })
      .def_property_readonly("phi", [](const RunResult& r) { return r.trajectory["phi"]; })
      .def_property_readonly("lambda_", [](const RunResult& r) { return r.trajectory["lambda"]; })
      .def_property_readonly("rho", [](const RunResult& r) { return r.trajectory["rho"]; })
      .def("__repr__", [](const RunResult& r) {
        return "<RunResult: " + std::to_string(py::len(r.trajectory["t"])) + " logged steps of " +
               std::to_string(py::len(r.ids)) + " robots>";
      });

  m.def("run", &run_scenario, py::arg("scenario"), py::arg("log_every") = integer(1), py::arg("out") = py::none(),
        py::arg("trajectory") = "csv", py::arg("threads") = integer(0), py::arg("max_output") = "1G",
        "Runs a Scenario exactly as `perimeter run` does (any simulation.model: kinematic, or quadrotor\n"
        "through the Sec. 5.2 pipeline; the same numbers bit for bit) and returns a RunResult: trajectory\n"
        "rows at steps 0, K, 2K, ... and the last, K = log_every; the summary always uses every step.\n"
        "out: a folder to write the run folder into, as `perimeter run --out DIR --log-every K\n"
        "--trajectory FORMAT` (trajectory: 'csv', 'binary' or 'none'), so that `perimeter plot`, `view`\n"
        "and `export` read it. max_output: as the CLI's --max-output (default '1G'; a size such as '500M',\n"
        "a number of bytes, or None: no limit): a run folder expected to be larger is refused before the\n"
        "run starts (InputError naming what fits). threads: 0 = all cores (the results do not depend on it).");
  m.def(
      "run_kinematic",
      [](KinematicSwarm& swarm, const sim::SimulationConfig& config, const Integer& log_every) {
        const std::size_t every = check_log_every(as_integer(log_every, "log_every"));
        if (!std::isfinite(config.dt) || !(config.dt > 0.0)) throw InputError("config.dt: expected a finite number > 0");
        RunBuffers b;
        const auto [s, wall] = run_collect(swarm.engine, config, every, b);
        return make_result(b, swarm.robots, summary_dict(s, swarm.robots, config.dt, wall));
      },
      py::arg("swarm"), py::arg("config"), py::arg("log_every") = integer(1),
      "Runs `swarm` from its current state for config.steps() steps (the C++ run loop) and returns a\n"
      "RunResult. Raises InputError when a value becomes non-finite.");
}

}  // namespace perimeter::python
