// SPDX-License-Identifier: MIT
#include "perimeter/sim/simulation.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <tuple>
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

// W (eq. 6) and V_i (Lemma 1) are sums of squares: alpha1 or alpha2 beyond
// ~1.3e154 at a robot overflows them to inf even though every command is
// finite. Such a run is refused like a NaN, naming the robot whose V_i
// overflowed (or, if every V_i is finite, the sum W).
template <class AlphaOf>
void check_metrics_finite(const metrics::StepMetrics& m, std::size_t n, AlphaOf alpha_of, double t) {
  if (std::isfinite(m.W) && std::isfinite(m.max_V)) return;
  std::ostringstream os;
  os.precision(17);
  for (std::size_t i = 0; i < n; ++i) {
    const auto [id, q, a1, a2] = alpha_of(i);
    const double V = a1 * a1 + a2 * a2;
    if (!std::isfinite(V)) {
      os << "curve: V = alpha1^2 + alpha2^2 (Lemma 1) overflows at robot " << id << " (position " << q.x() << ", "
         << q.y() << ", " << q.z() << ") at t = " << t << " s: alpha1 = " << a1 << ", alpha2 = " << a2
         << " (|alpha| must stay below ~1.3e154 where the robots fly; scale the curve's expressions down)";
      throw InputError(os.str());
    }
  }
  os << "curve: W = sum of V_i (eq. 6) overflows at t = " << t << " s (W = " << m.W << ", max V_i = " << m.max_V
     << "): the curve's values are too large where the robots fly; scale its expressions down";
  throw InputError(os.str());
}

}  // namespace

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
    check_metrics_finite(m, swarm.size(), [&](std::size_t i) {
      return std::tuple(swarm.robots()[i].id, swarm.positions()[i], swarm.outputs()[i].alpha1, swarm.outputs()[i].alpha2);
    }, t);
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
    check_metrics_finite(m, engine.size(), [&](std::size_t i) {
      const RobotCommand c = engine.command(i);
      return std::tuple(engine.id(i), engine.position(i), c.alpha1, c.alpha2);
    }, t);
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
    check_metrics_finite(m, swarm.size(), [&](std::size_t i) {
      return std::tuple(swarm.robots()[i].id, swarm.positions()[i], swarm.outputs()[i].alpha1, swarm.outputs()[i].alpha2);
    }, t);
    run.record(k, m, touching);
    if (observer) observer->on_state(k, t, swarm.view(), m);
    if (k == steps) break;
    (void)swarm.advance();  // a non-finite state is reported at the next step
  }
  return run.summary();
}

}  // namespace perimeter::sim
