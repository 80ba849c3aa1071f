// SPDX-License-Identifier: MIT
#include "perimeter/sim/simulation.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <deque>
#include <optional>
#include <vector>

#include "perimeter/core/error.hpp"
#include "perimeter/core/require.hpp"
#include "perimeter/metrics/team_metrics.hpp"
#include "perimeter/sim/record_queue.hpp"

namespace perimeter::sim {

namespace {

// W (eq. 6) and V_i (Lemma 1) are sums of squares: alpha1 or alpha2 beyond
// ~1.3e154 at a robot overflows them to inf even though every command is
// finite. Such a run is refused like a NaN, naming the robot whose V_i
// overflowed (or, if every V_i is finite, the sum W).
void check_metrics_finite(const metrics::StepMetrics& m, const BodyModel& bodies, double t) {
  if (std::isfinite(m.W) && std::isfinite(m.max_V)) return;
  for (std::size_t i = 0; i < bodies.size(); ++i) {
    const RobotValues r = bodies.values(i);
    const double V = r.alpha1 * r.alpha1 + r.alpha2 * r.alpha2;
    if (!std::isfinite(V)) {
      const Vec3& q = r.position;
      input_error("curve: V = alpha1^2 + alpha2^2 (Lemma 1) overflows at robot ", r.id, " (position ", q.x(), ", ", q.y(),
                  ", ", q.z(), ") at t = ", t, " s: alpha1 = ", r.alpha1, ", alpha2 = ", r.alpha2,
                  " (|alpha| must stay below ~1.3e154 where the robots fly; scale the curve's expressions down)");
    }
  }
  input_error("curve: W = sum of V_i (eq. 6) overflows at t = ", t, " s (W = ", m.W, ", max V_i = ", m.max_V,
              "): the curve's values are too large where the robots fly; scale its expressions down");
}

// Which robots did not converge at the end, and why
// (metrics::list_non_converged). tail_V: each V_i at the start of the
// deadlock window.
std::size_t list_non_converged(BodyModel& bodies, const std::vector<double>& tail_V, double tolerance,
                               std::vector<metrics::NonConvergedRobot>& out) {
  const SwarmView v = bodies.view();
  return metrics::list_non_converged(
      bodies.size(),
      [&](std::size_t i) {
        const RobotValues r = bodies.values(i);
        return metrics::RobotEnd{r.id, metrics::lyapunov_V(r.alpha1, r.alpha2), v.velocities[i].norm(), r.position,
                                 v.outputs[i].state != control::ModulationState::free};
      },
      tail_V, tolerance, bodies.controller().team().v_max, out, metrics::RunSummary::kMaxListedNonConverged);
}

// A record's figures into the StepMetrics of its state.
void carry_surveillance(metrics::StepMetrics& m, const metrics::SurveillanceStep& s) noexcept {
  m.max_idle = s.max_idle;
  m.gap_max_ratio = s.gap_max_ratio;
  m.gap_min_ratio = s.gap_min_ratio;
}

}  // namespace

metrics::RunSummary run(BodyModel& bodies, const SimulationConfig& config, StepObserver* observer,
                        std::size_t view_every, metrics::SurveillanceAccumulator* surveillance) {
  bodies.check_config(config);
  const std::size_t steps = config.steps();
  metrics::RunMetrics run(bodies.size(), steps, bodies.controller().team().v_max, config.convergence_tolerance);
  std::vector<metrics::RobotPair> touching;
  std::vector<double> tail_V;  // V_i at the start of the deadlock window, for non_converged
  std::size_t non_converged_count = 0;
  std::vector<metrics::NonConvergedRobot> non_converged;

  // With a pool of two or more threads and a record every step or every
  // other step (teams up to 2048 robots, make_surveillance), the records
  // can run beside the engine (sim::RecordQueue): they read a copy of the
  // positions, and the engine's loops run on the other threads meanwhile.
  // The observer calls made meanwhile are held, in order, until the records
  // before them are done (a recorded state's StepMetrics carry that
  // record's figures), so the observer sees the same calls with the same
  // values as with the records in line. A state whose view the observer
  // wants waits for every record; an observer that wants every state's
  // view would wait for each one: nothing to overlap, no queue.
  //
  // Which way is faster depends on whether the engine's own loops gain from
  // the second core at this size, and that varies by machine and, on this
  // project's VMs, by the hour (docs/performance.md, "Session 15"): at
  // N = 1000 beside was 1.0-1.6x in line, at 2000 0.76-1.3x. Both ways give
  // the same bytes, so a run long enough measures: after a warm-up block,
  // blocks of kTrialBlock steps alternate in line and beside, 3 each, and
  // the faster way runs the rest. Shorter runs record beside with a record
  // every step, in line otherwise.
  ThreadPool* const pool = bodies.pool();
  std::optional<RecordQueue> queue;
  if (surveillance && pool && pool->size() > 1 && surveillance->params().every <= 2 && !(observer && view_every == 1))
    queue.emplace(*surveillance, *pool, bodies.size());
  std::vector<Vec3> positions(surveillance ? bodies.size() : 0);
  constexpr std::size_t kTrialBlock = 64, kTrialBlocks = 7;  // block 0: warm-up
  const bool trials = queue && steps >= 2 * kTrialBlock * kTrialBlocks;
  bool beside = queue && (trials || surveillance->params().every == 1);  // this step's way
  bool chosen = !trials;
  double time_beside = 0.0, time_in_line = 0.0;
  auto block_start = std::chrono::steady_clock::now();
  struct Held {
    std::size_t k;
    double t;
    metrics::StepMetrics m;
    std::uint64_t needs;  // records 0 .. needs - 1 done before this call
    std::optional<std::uint64_t> record;  // the state's own record
  };
  std::deque<Held> held;
  const auto release = [&](bool all) {  // the held calls whose records are done (all: wait for every record)
    if (!queue) return;
    if (all) queue->wait_done(queue->pushed());
    const std::uint64_t done = queue->done();
    while (!held.empty() && held.front().needs <= done) {
      Held& h = held.front();
      if (h.record) carry_surveillance(h.m, queue->step_after(*h.record));
      observer->on_state(h.k, h.t, SwarmView{}, h.m);
      held.pop_front();
    }
  };

  for (std::size_t k = 0;; ++k) {
    const double t = static_cast<double>(k) * config.dt;
    if (!chosen && k % kTrialBlock == 0 && k > 0) {
      if (beside) release(true);  // the block's records are part of its time
      const auto now = std::chrono::steady_clock::now();
      if (k > kTrialBlock) (beside ? time_beside : time_in_line) += std::chrono::duration<double>(now - block_start).count();
      if (k / kTrialBlock == kTrialBlocks) {
        chosen = true;
        beside = time_beside < time_in_line;
      } else {
        beside = !beside;
      }
      block_start = now;
    }
    touching.clear();
    metrics::StepMetrics m = bodies.compute_commands(t, touching);
    if (const auto bad = bodies.first_non_finite()) throw InputError(bodies.not_finite_message(*bad, t));
    check_metrics_finite(m, bodies, t);
    run.record(k, m, touching);
    if (k == run.tail_start()) {
      tail_V.resize(bodies.size());
      for (std::size_t i = 0; i < tail_V.size(); ++i) {
        const RobotValues r = bodies.values(i);
        tail_V[i] = metrics::lyapunov_V(r.alpha1, r.alpha2);
      }
    }
    if (k == steps && !(m.max_V <= config.convergence_tolerance)) {
      non_converged_count = list_non_converged(bodies, tail_V, config.convergence_tolerance, non_converged);
    }
    const bool wanted = observer && view_every != 0 && (k % view_every == 0 || k == steps);
    release(false);
    std::optional<std::uint64_t> recorded;  // this state's record, when queued
    if (surveillance && surveillance_due(*surveillance, k, steps)) {
      if (beside) {
        std::vector<Vec3>& slot = queue->next_slot();
        release(false);  // before the slot's last figures are overwritten
        bodies.positions(slot);
        recorded = queue->push(t, m.max_V <= config.convergence_tolerance);
      } else {
        bodies.positions(positions);
        record_surveillance(*surveillance, t, positions, config.convergence_tolerance, m, pool);
      }
    }
    if (observer) {
      if (beside && !wanted && (recorded || !held.empty())) {
        held.push_back(Held{k, t, m, recorded ? *recorded + 1 : queue->pushed(), recorded});
      } else {
        release(true);
        if (recorded) carry_surveillance(m, queue->step_after(*recorded));
        observer->on_state(k, t, wanted ? bodies.view() : SwarmView{}, m);
      }
    }
    if (k == steps) break;
    bodies.advance(config.dt);
  }
  if (queue) queue->wait_done(queue->pushed());
  release(true);
  metrics::RunSummary summary = run.summary();
  summary.non_converged_count = non_converged_count;
  summary.non_converged = std::move(non_converged);
  if (surveillance) summary.surveillance = surveillance->summary();
  return summary;
}

bool surveillance_due(const metrics::SurveillanceAccumulator& w, std::size_t k, std::size_t steps) noexcept {
  return k % w.params().every == 0 || k == steps;
}

void record_surveillance(metrics::SurveillanceAccumulator& w, double t, std::span<const Vec3> positions,
                         double tolerance, metrics::StepMetrics& m, ThreadPool* pool) {
  w.record(t, positions, m.max_V <= tolerance, pool);
  carry_surveillance(m, w.step());
}

std::optional<metrics::SurveillanceAccumulator> make_surveillance(const control::Controller& controller,
                                                                  std::size_t robots,
                                                                  const config::SurveillanceConfig& config) {
  config.validate();
  std::optional<curve::ArcLength> arc;
  try {
    arc.emplace(curve::ArcLength::of_curve(controller.curve()));
  } catch (const InputError&) {
    return std::nullopt;  // no closed loop of Gamma found: no surveillance figures
  }
  metrics::SurveillanceParams p;
  p.bins = config.bins;
  p.watch_distance = config.watch_distance_or(controller.team().augmented_radius);
  p.from = config.from;
  // Large teams are recorded every ceil(N / 1024) steps (the visits between
  // two records are interpolated): the serial projection costs about as
  // much as a thousand robots' steps.
  p.every = std::max<std::size_t>(1, (robots + 1023) / 1024);
  return metrics::SurveillanceAccumulator(std::move(*arc), robots, p);
}

}  // namespace perimeter::sim
