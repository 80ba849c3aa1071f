// SPDX-License-Identifier: MIT
// The fleet world's bodies as the one run loop steps them (issue 15, item 1:
// one run loop for the CLI, Python, capacity, campaign and the world).
//
// The world (runtime/world.cpp) keeps what only it has: the wall clock, the
// network, the fault lines, the stand-in vehicles and the quadrotor
// pipeline. sim::run keeps what every run shares: the metrics of eq. (6)
// and the summary (metrics::RunMetrics), the non-finite checks, the idle
// times along Gamma, the non-converged robots and the observer that writes
// the run folder. A control step of the world is `ticks_per_step` pose
// ticks j: compute_commands() is tick j = k m (wait for its wall-clock time,
// then the team's figures at that state), advance() flies tick k m and
// waits for and flies the m - 1 ticks after it, exactly the order of the
// world's own loop before (so its run folders kept their figures).
#pragma once

#include <cstddef>
#include <functional>
#include <set>
#include <span>
#include <vector>

#include "perimeter/control/controller.hpp"
#include "perimeter/io/scenario.hpp"
#include "perimeter/metrics/team_metrics.hpp"
#include "perimeter/sim/body_model.hpp"

namespace perimeter::runtime {

class WorldBodies final : public sim::BodyModel {
 public:
  struct Hooks {
    /// Pose tick j: wait until its wall-clock time while serving the network,
    /// then the world's watchdog. May throw (an interrupted world).
    std::function<void(std::size_t j)> wait;
    /// Pose tick j: publish the poses and fly one pose period, the contacts
    /// of every physics tick added to the `touched` set.
    std::function<void(std::size_t j)> fly;
    /// Robot i's modulation as its agent last reported it (phi, lambda, rho, state).
    std::function<control::ControlOutput(std::size_t i)> reported;
  };

  /// `q`, `vel` and `touched` are the world's, read at every control step:
  /// true positions, true velocities, pairs (i < j) touching since the last
  /// control step (cleared here when handed to the run loop).
  WorldBodies(const io::Scenario& sc, std::size_t ticks_per_step, const std::vector<Vec3>& q,
              const std::vector<Vec3>& vel, std::set<metrics::RobotPair>& touched, Hooks hooks);

  std::size_t size() const noexcept override { return q_.size(); }
  const control::Controller& controller() const noexcept override { return controller_; }
  metrics::StepMetrics compute_commands(double t, std::vector<metrics::RobotPair>& touching) override;
  std::optional<std::size_t> first_non_finite() const noexcept override;
  std::string not_finite_message(std::size_t i, double t) const override;
  sim::RobotValues values(std::size_t i) const noexcept override;
  sim::SwarmView view() override;
  void advance(double dt) override;

 private:
  const io::Scenario& sc_;
  control::Controller controller_;
  std::size_t m_;
  std::size_t k_ = 0;  // the control step of the last compute_commands()
  const std::vector<Vec3>& q_;
  const std::vector<Vec3>& vel_;
  std::set<metrics::RobotPair>& touched_;
  Hooks hooks_;
  // At the last control step (the view's q and velocities are the world's
  // own: sim::run reads the view before advance() moves them).
  std::vector<control::ControlOutput> outputs_;
};

}  // namespace perimeter::runtime
