// SPDX-License-Identifier: MIT
#pragma once

#include <cstddef>
#include <functional>
#include <optional>
#include <span>

#include "perimeter/config/run_config.hpp"
#include "perimeter/config/surveillance_config.hpp"
#include "perimeter/metrics/run_metrics.hpp"
#include "perimeter/metrics/surveillance.hpp"
#include "perimeter/sim/body_model.hpp"

namespace perimeter::sim {

/// What a run is (the scenario's `simulation:` section; config/run_config.hpp).
using config::SimulationConfig;

/// Receives every state of a run: k = 0 .. steps, with t = k dt, after the
/// commands of that state are computed.
class StepObserver {
 public:
  virtual ~StepObserver() = default;
  virtual void on_state(std::size_t k, double t, const SwarmView& view, const metrics::StepMetrics& m) = 0;
};

/// A StepObserver that calls `f` (the fleet world's recorder).
class FunctionObserver final : public StepObserver {
 public:
  using Fn = std::function<void(std::size_t k, double t, const SwarmView& view, const metrics::StepMetrics& m)>;
  explicit FunctionObserver(Fn f) : f_(std::move(f)) {}
  void on_state(std::size_t k, double t, const SwarmView& view, const metrics::StepMetrics& m) override {
    f_(k, t, view, m);
  }

 private:
  Fn f_;
};

/// The one run loop, for any body model: for k = 0 .. config.steps(),
/// t = k dt: bodies.compute_commands(t), the non-finite checks,
/// metrics::RunMetrics::record, the observer, then bodies.advance(dt)
/// (not after the last state). Throws perimeter::InputError when
/// bodies.check_config(config) refuses the config, or a command, state or
/// curve value becomes non-finite (bodies.not_finite_message: the robot,
/// its position and the time), or W / V_i overflows, so that no NaN reaches
/// any output.
///
/// The observer's view is bodies.view() only at steps 0, view_every,
/// 2 view_every, ... and the last (elsewhere its spans are empty), so a run
/// that logs rarely never materialises the team; view_every = 0: never (an
/// observer that writes no trajectory).
///
/// With `surveillance`, the positions (original order) of every
/// surveillance->params().every-th state and of the last are recorded into
/// it (converged: max V_i <= the tolerance), the observer's StepMetrics
/// carry its figures as of the last record, and the summary its summary.
/// Records every step or every other step, on a body model with a pool of
/// two threads or more, may run beside the engine (sim::RecordQueue; a run
/// of 896 steps or more times both ways over its first 448 steps and keeps
/// the faster): the observer's calls are then held until the records before
/// them are done, and it receives exactly the calls and values of the
/// records in line (with view_every = 1 the records stay in line).
metrics::RunSummary run(BodyModel& bodies, const SimulationConfig& config, StepObserver* observer = nullptr,
                        std::size_t view_every = 1, metrics::SurveillanceAccumulator* surveillance = nullptr);

/// The recording rule of run() (and of the fleet runtime's world, which
/// records with the same two calls): control step k of `steps` is recorded
/// when k is a multiple of w.params().every or the last step ...
bool surveillance_due(const metrics::SurveillanceAccumulator& w, std::size_t k, std::size_t steps) noexcept;
/// ... with the positions at t (original order; converged: m.max_V <=
/// tolerance), and m gets the accumulator's figures as of this record.
void record_surveillance(metrics::SurveillanceAccumulator& w, double t, std::span<const Vec3> positions,
                         double tolerance, metrics::StepMetrics& m, ThreadPool* pool = nullptr);

/// The surveillance accumulator for the controller's curve and team
/// (metrics/surveillance.hpp): Gamma's longest closed loop where
/// curve::locate_gamma finds it (curve::ArcLength::of_curve), the watch
/// distance config.watch_distance or r~, recorded every ceil(robots / 1024)
/// steps (every step up to 1024 robots). Empty when the curve has no closed
/// loop about the origin. Throws perimeter::InputError for a bad config.
std::optional<metrics::SurveillanceAccumulator> make_surveillance(const control::Controller& controller,
                                                                  std::size_t robots,
                                                                  const config::SurveillanceConfig& config);

}  // namespace perimeter::sim
