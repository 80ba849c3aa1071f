// SPDX-License-Identifier: MIT
#include "perimeter/sim/simulation.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <vector>

#include "perimeter/core/error.hpp"

namespace perimeter::sim {

namespace {

[[noreturn]] void throw_curve_not_finite(int id, const Vec3& q, double t) {
  std::ostringstream os;
  os.precision(17);
  os << "curve: not finite at robot " << id << " (position " << q.x() << ", " << q.y() << ", " << q.z()
     << ") at t = " << t
     << " s: alpha1, phi or their gradients are undefined there"
        " (e.g. log or sqrt of a negative number, or an overflow)";
  throw InputError(os.str());
}

}  // namespace

std::size_t SimulationConfig::steps() const noexcept {
  const double ratio = duration / dt;
  return static_cast<std::size_t>(std::ceil(ratio - 1e-9 * ratio));
}

metrics::RunSummary run_kinematic(KinematicSwarm& swarm, const SimulationConfig& config,
                                  StepObserver* observer) {
  const std::size_t steps = config.steps();
  metrics::RunMetrics run(swarm.size(), steps, swarm.controller().team().v_max,
                          config.convergence_tolerance);
  std::vector<metrics::RobotPair> touching;
  for (std::size_t k = 0;; ++k) {
    const double t = static_cast<double>(k) * config.dt;
    touching.clear();
    const metrics::StepMetrics m = swarm.compute_commands(t, touching);
    if (const auto bad = swarm.first_non_finite()) {
      throw_curve_not_finite(swarm.robots()[*bad].id, swarm.positions()[*bad], t);
    }
    run.record(k, m, touching);
    if (observer) observer->on_state(k, t, swarm.view(), m);
    if (k == steps) break;
    swarm.advance(config.dt);
  }
  return run.summary();
}

namespace {

// The engine's state in original order, materialised for an observer.
struct EngineView {
  std::vector<RobotSpec> robots;
  std::vector<Vec3> positions, velocities;
  std::vector<control::ControlOutput> outputs;

  SwarmView fill(const SwarmEngine& e) {
    const std::size_t n = e.size();
    robots.resize(n);
    positions.resize(n);
    velocities.resize(n);
    outputs.resize(n);
    for (std::size_t i = 0; i < n; ++i) {
      robots[i] = RobotSpec{e.id(i), e.position(i), e.params(i)};
      positions[i] = e.position(i);
      const RobotCommand c = e.command(i);
      velocities[i] = c.v;
      control::ControlOutput& o = outputs[i];
      o.v = c.v;
      o.alpha1 = c.alpha1;
      o.alpha2 = c.alpha2;
      o.phi = c.phi;
      o.lambda = c.lambda;
      o.rho = c.rho;
      o.state = c.state;
    }
    return SwarmView{robots, positions, velocities, outputs};
  }
};

}  // namespace

metrics::RunSummary run_engine(SwarmEngine& engine, const SimulationConfig& config, StepObserver* observer,
                               std::size_t view_every) {
  const std::size_t steps = config.steps();
  metrics::RunMetrics run(engine.size(), steps, engine.controller().team().v_max, config.convergence_tolerance);
  std::vector<metrics::RobotPair> touching;
  EngineView view;
  for (std::size_t k = 0;; ++k) {
    const double t = static_cast<double>(k) * config.dt;
    touching.clear();
    const metrics::StepMetrics m = engine.compute_commands(t, touching);
    if (const auto bad = engine.first_non_finite()) throw_curve_not_finite(engine.id(*bad), engine.position(*bad), t);
    run.record(k, m, touching);
    if (observer) {
      const bool wanted = view_every != 0 && (k % view_every == 0 || k == steps);
      observer->on_state(k, t, wanted ? view.fill(engine) : SwarmView{}, m);
    }
    if (k == steps) break;
    engine.advance(config.dt);
  }
  return run.summary();
}

metrics::RunSummary run_quadrotor(QuadrotorSwarm& swarm, const SimulationConfig& config,
                                  StepObserver* observer) {
  const double control_dt = swarm.pipeline().control_dt();
  if (!(std::abs(config.dt - control_dt) <= 1e-12 * control_dt)) {
    std::ostringstream os;
    os.precision(17);
    os << "simulation.dt: " << config.dt << " s is not the control period 1 / pipeline.control_rate = " << control_dt
       << " s";
    throw InputError(os.str());
  }
  const std::size_t steps = config.steps();
  metrics::RunMetrics run(swarm.size(), steps, swarm.controller().team().v_max, config.convergence_tolerance);
  std::vector<metrics::RobotPair> touching;
  for (std::size_t k = 0;; ++k) {
    const double t = static_cast<double>(k) * config.dt;
    touching.clear();
    const metrics::StepMetrics m = swarm.compute_commands(t, touching);
    if (const auto bad = swarm.first_non_finite()) {
      const RobotSpec& r = swarm.robots()[*bad];
      const Vec3& q = swarm.positions()[*bad];
      std::ostringstream os;
      os.precision(17);
      os << "quadrotor: not finite at robot " << r.id << " (position " << q.x() << ", " << q.y() << ", " << q.z()
         << ") at t = " << t
         << " s: the vehicle diverged (check vehicle gains and pipeline rates) or the curve is undefined"
            " at its estimated position";
      throw InputError(os.str());
    }
    run.record(k, m, touching);
    if (observer) observer->on_state(k, t, swarm.view(), m);
    if (k == steps) break;
    (void)swarm.advance();  // a non-finite state is reported at the next step
  }
  return run.summary();
}

}  // namespace perimeter::sim
