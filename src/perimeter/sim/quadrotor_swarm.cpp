// SPDX-License-Identifier: MIT
#include "perimeter/sim/quadrotor_swarm.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "perimeter/core/error.hpp"
#include "perimeter/core/require.hpp"
#include "perimeter/metrics/team_metrics.hpp"

namespace perimeter::sim {

QuadrotorSwarm::QuadrotorSwarm(control::Controller controller, std::vector<RobotSpec> robots,
                               const VehicleConfig& vehicle, const PipelineConfig& pipeline)
    : QuadrotorSwarm(std::move(controller), std::move(robots), vehicle, pipeline, QuadrotorSwarmOptions{}) {}

QuadrotorSwarm::~QuadrotorSwarm() = default;
QuadrotorSwarm::QuadrotorSwarm(QuadrotorSwarm&&) noexcept = default;
QuadrotorSwarm& QuadrotorSwarm::operator=(QuadrotorSwarm&&) noexcept = default;

QuadrotorSwarm::QuadrotorSwarm(control::Controller controller, std::vector<RobotSpec> robots,
                               const VehicleConfig& vehicle, const PipelineConfig& pipeline,
                               const QuadrotorSwarmOptions& options)
    : controller_(std::move(controller)), options_(options), robots_(std::move(robots)), pipe_(vehicle, pipeline) {
  options_.chunk = std::max<std::size_t>(1, options_.chunk);
  const std::size_t n = robots_.size();
  vehicles_.reserve(n);
  positions_.resize(n);
  velocities_.assign(n, Vec3::Zero());
  est_position_.resize(n);
  est_velocity_.assign(n, Vec3::Zero());
  outputs_.resize(n);
  vehicle_samples_.resize(n);
  samples_.resize(n);
  shared_.resize(n);
  double max_r = 0.0, max_R = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    const Vec3& q0 = robots_[i].position;
    vehicles_.emplace_back(pipe_, q0, i);  // hovering at q0; mocap stream 2 i, radio stream 2 i + 1
    positions_[i] = q0;
    est_position_[i] = vehicles_[i].estimated_position();  // q0 until the first sample arrives
    max_r = std::max(max_r, robots_[i].params.radius);
    max_R = std::max(max_R, robots_[i].params.sensing_radius);
  }
  cell_size_ = std::max({max_R, 2.0 * max_r, 1e-6});
  candidates_.reserve(n);
  // Scratch per chunk, sized for the worst case so the loop never allocates.
  scratch_.resize(ThreadPool::chunk_count(n, options_.chunk));
  for (Scratch& sc : scratch_) {
    sc.candidates.reserve(n);
    sc.neighbours.reserve(n);
  }
  if (options_.threads != 1 && n > options_.chunk) {
    pool_ = std::make_unique<ThreadPool>(options_.threads);
    if (pool_->size() == 1) pool_.reset();
  }
}

void QuadrotorSwarm::for_chunks(const ThreadPool::ChunkFn& fn) {
  const std::size_t n = robots_.size();
  if (pool_) {
    pool_->parallel_for(n, options_.chunk, fn);
    return;
  }
  for (std::size_t c = 0, b = 0; b < n; ++c, b += options_.chunk) fn(c, b, std::min(n, b + options_.chunk));
}

void QuadrotorSwarm::command_one(std::size_t i, Scratch& scratch) noexcept {
  scratch.candidates.clear();
  grid_.candidates(i, scratch.candidates);
  if (failures_.any_gone()) {  // `failures:` leave: no longer sensed
    std::erase_if(scratch.candidates, [&](std::uint32_t j) { return failures_.gone(j); });
  }
  scratch.neighbours.clear();
  const double R = robots_[i].params.sensing_radius;
  if (sensor_.active()) {  // the sensing layer on top of the estimates: range on the estimates, then its model
    const auto ii = static_cast<std::uint32_t>(i);
    sensor_.detect(ii, est_position_[i], R, scratch.candidates.size(), [&](std::size_t k) {
      return std::pair<std::uint32_t, const Vec3&>(scratch.candidates[k], est_position_[scratch.candidates[k]]);
    });
    for (const sensing::Detection& d : sensor_.detections(ii)) {
      scratch.neighbours.push_back(controller_.sample(d.position, robots_[d.index].id));
    }
  } else {
    for (const std::uint32_t j : scratch.candidates) {
      if ((est_position_[i] - est_position_[j]).norm() <= R) scratch.neighbours.push_back(shared_[j]);  // Def. 1
    }
  }
  // kappa_i (docs/spacing.md); 1 without spacing: the paper's field, bit for bit.
  const double kappa =
      ring_.active() ? control::speed_factor(ring_.speed(i), samples_[i].tangent.norm(), controller_.team()) : 1.0;
  controller_.compute(est_position_[i], samples_[i], robots_[i].id, robots_[i].params, scratch.neighbours,
                      outputs_[i], {}, kappa);
  if (failures_.failed(i)) {  // `failures:` the vehicle hovers where it is (eq. (8) with v = 0)
    outputs_[i].v = Vec3::Zero();
    outputs_[i].speed = 0.0;
  }
  vehicles_[i].shape(pipe_, outputs_[i].v, pipe_.config().control_dt());  // eq. (8), |qddot_d| capped
}

void QuadrotorSwarm::update_true_state() noexcept {
  for (std::size_t i = 0; i < robots_.size(); ++i) {
    const dynamics::QuadrotorState& st = vehicles_[i].state();
    positions_[i] = st.position;
    velocities_[i] = st.velocity;
    est_position_[i] = vehicles_[i].estimated_position();
    est_velocity_[i] = vehicles_[i].estimated_velocity();
  }
}

metrics::StepMetrics QuadrotorSwarm::compute_commands(double t, std::vector<metrics::RobotPair>& touching) {
  const std::int64_t k = tick_;
  const bool sample_now = pipe_.mocap_samples_at(k), send = pipe_.radio_sends_at(k);
  const double tk = pipe_.tick_time(k);
  // Sensing, then one frozen snapshot of the estimates for every robot (two phases).
  for_chunks([&](std::size_t, std::size_t b, std::size_t e) {
    for (std::size_t i = b; i < e; ++i) {
      vehicles_[i].sense(pipe_, k, sample_now, tk);  // motion capture
      est_position_[i] = vehicles_[i].estimated_position();
      est_velocity_[i] = vehicles_[i].estimated_velocity();
      samples_[i] = controller_.curve().evaluate(est_position_[i]);
      shared_[i] = control::NeighbourSample{est_position_[i], samples_[i].alpha1, samples_[i].alpha2,
                                            samples_[i].tangent, robots_[i].id};
    }
  });
  grid_.build(est_position_, cell_size_);
  if (failures_.active()) (void)failures_.update(t);
  if (ring_.active()) {  // own estimate, the last step's messages (serial: thread-count independent)
    ring_.update(
        t, [&](std::size_t i) -> const Vec3& { return est_position_[i]; },
        [&](std::size_t i) { return !failures_.failed(i); });
  }
  if (sensor_.active()) sensor_.record([&](std::size_t j) -> const Vec3& { return est_position_[j]; });
  // Every command from the snapshot, eq. (8), then the radio.
  for_chunks([&](std::size_t c, std::size_t b, std::size_t e) {
    for (std::size_t i = b; i < e; ++i) {
      command_one(i, scratch_[c]);
      vehicles_[i].radio(pipe_, k, send);
    }
  });

  // The team's figures from the TRUE state, serially in robot order (the
  // same sums on any thread count).
  const std::size_t n = robots_.size();
  metrics::TeamAccumulator m;
  truth_grid_.build(positions_, cell_size_);
  const bool gone = failures_.any_gone();
  for (std::size_t i = 0; i < n; ++i) {
    if (gone && failures_.gone(i)) continue;  // `failures:` leave: in no team figure
    const curve::CurveSample s = controller_.curve().evaluate(positions_[i]);
    m.add_robot(metrics::lyapunov_V(s.alpha1, s.alpha2), velocities_[i].norm());  // eq. (6)
    candidates_.clear();
    truth_grid_.candidates(i, candidates_);
    for (const std::uint32_t j : candidates_) {
      if (j <= i || (gone && failures_.gone(j))) continue;
      m.add_pair(static_cast<std::uint32_t>(i), j, (positions_[i] - positions_[j]).norm(), robots_[i].params.radius,
                 robots_[j].params.radius, touching);
    }
  }
  if (!gone) {
    metrics::add_all_pairs_if_none(m, positions_, [&](std::size_t i) { return robots_[i].params.radius; });
  } else if (!std::isfinite(m.min_distance) && n <= metrics::kAllPairsFallbackMax) {
    for (std::size_t a = 0; a < n; ++a) {  // the same fallback among the robots still in the team
      if (failures_.gone(a)) continue;
      for (std::size_t b = a + 1; b < n; ++b) {
        if (!failures_.gone(b)) m.add_pair((positions_[a] - positions_[b]).norm(), robots_[a].params.radius,
                                           robots_[b].params.radius);
      }
    }
  }
  return m.step(t);
}

bool QuadrotorSwarm::advance() noexcept {
  const std::int64_t ticks = pipe_.config().ticks_per_control();
  const std::int64_t k0 = tick_;
  // Each vehicle flies the whole control period on its own (tick 0 of the
  // period was sensed and radioed in compute_commands()).
  for_chunks([&](std::size_t, std::size_t b, std::size_t e) {
    for (std::size_t i = b; i < e; ++i) {
      for (std::int64_t s = 0; s < ticks; ++s) {
        const std::int64_t k = k0 + s;
        if (s > 0) {
          vehicles_[i].sense(pipe_, k, pipe_.mocap_samples_at(k), pipe_.tick_time(k));
          vehicles_[i].radio(pipe_, k, pipe_.radio_sends_at(k));
        }
        vehicles_[i].actuate(pipe_, outputs_[i].v);  // eq. (9), allocation, one rigid-body step
      }
    }
  });
  tick_ = k0 + ticks;
  tracked_ticks_ += ticks;
  update_true_state();
  for (const Vehicle& v : vehicles_) {
    if (!v.finite()) return false;
  }
  return true;
}

void QuadrotorSwarm::advance(double) { (void)advance(); }

VehicleSample QuadrotorSwarm::sample(std::size_t i) const noexcept { return vehicles_[i].sample(outputs_[i].v); }

SwarmView QuadrotorSwarm::view() noexcept {
  for (std::size_t i = 0; i < robots_.size(); ++i) vehicle_samples_[i] = sample(i);
  return SwarmView{robots_, positions_, velocities_, outputs_, vehicle_samples_};
}

void QuadrotorSwarm::check_config(const config::SimulationConfig& config) const {
  const double control_dt = pipe_.config().control_dt();
  if (!(std::abs(config.dt - control_dt) <= 1e-12 * control_dt)) {
    input_error("simulation.dt: ", config.dt, " s is not the control period 1 / pipeline.control_rate = ", control_dt, " s");
  }
}

std::string QuadrotorSwarm::not_finite_message(std::size_t i, double t) const {
  const RobotSpec& r = robots_[i];
  const Vec3& q = positions_[i];
  return message("quadrotor: not finite at robot ", r.id, " (position ", q.x(), ", ", q.y(), ", ", q.z(), ") at t = ", t,
                 " s: the vehicle diverged (check vehicle gains and pipeline rates) or the curve is undefined at its "
                 "estimated position");
}

std::optional<std::size_t> QuadrotorSwarm::first_non_finite() const noexcept {
  for (std::size_t i = 0; i < robots_.size(); ++i) {
    if (!vehicles_[i].finite() || !outputs_[i].finite() || !est_position_[i].allFinite()) {
      return i;
    }
  }
  return std::nullopt;
}

std::vector<VehicleTracking> QuadrotorSwarm::tracking() const {
  std::vector<VehicleTracking> out(robots_.size());
  for (std::size_t i = 0; i < robots_.size(); ++i) out[i] = vehicles_[i].tracking(pipe_, robots_[i].id, tracked_ticks_);
  return out;
}

}  // namespace perimeter::sim
