// SPDX-License-Identifier: MIT
#include "perimeter/sim/quadrotor_swarm.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <sstream>

#include "perimeter/core/error.hpp"
#include "perimeter/metrics/team_metrics.hpp"

namespace perimeter::sim {

namespace {

// Latency in whole physics ticks (validate() checked it is a multiple).
std::int64_t delay_ticks(double latency, std::int64_t physics_rate) noexcept {
  return static_cast<std::int64_t>(std::llround(latency * static_cast<double>(physics_rate)));
}

}  // namespace

QuadrotorSwarm::QuadrotorSwarm(control::Controller controller, std::vector<RobotSpec> robots,
                               const VehicleConfig& vehicle, const PipelineConfig& pipeline)
    : QuadrotorSwarm(std::move(controller), std::move(robots), vehicle, pipeline, QuadrotorSwarmOptions{}) {}

QuadrotorSwarm::~QuadrotorSwarm() = default;
QuadrotorSwarm::QuadrotorSwarm(QuadrotorSwarm&&) noexcept = default;
QuadrotorSwarm& QuadrotorSwarm::operator=(QuadrotorSwarm&&) noexcept = default;

QuadrotorSwarm::QuadrotorSwarm(control::Controller controller, std::vector<RobotSpec> robots,
                               const VehicleConfig& vehicle, const PipelineConfig& pipeline,
                               const QuadrotorSwarmOptions& options)
    : controller_(std::move(controller)), options_(options), robots_(std::move(robots)), vehicle_(vehicle),
      pipeline_(pipeline), se3_(vehicle.params, vehicle.gains) {
  pipeline_.validate();
  options_.chunk = std::max<std::size_t>(1, options_.chunk);
  mocap_delay_ticks_ = delay_ticks(pipeline_.mocap_latency, pipeline_.physics_rate);
  radio_delay_ticks_ = delay_ticks(pipeline_.radio_latency, pipeline_.physics_rate);
  // In flight at once: samples taken within the latency, plus the one due now.
  cap_mocap_ = static_cast<std::size_t>(mocap_delay_ticks_ * pipeline_.mocap_rate / pipeline_.physics_rate + 2);
  cap_radio_ = static_cast<std::size_t>(radio_delay_ticks_ / (pipeline_.physics_rate / pipeline_.radio_rate) + 2);

  const std::size_t n = robots_.size();
  states_.resize(n);
  positions_.resize(n);
  velocities_.assign(n, Vec3::Zero());
  est_position_.resize(n);
  est_velocity_.assign(n, Vec3::Zero());
  last_sample_t_.assign(n, 0.0);
  has_sample_.assign(n, 0);
  mocap_rng_.resize(n);
  radio_rng_.resize(n);
  mocap_queue_.resize(n * cap_mocap_);
  mocap_head_.assign(n, 0);
  mocap_count_.assign(n, 0);
  radio_queue_.resize(n * cap_radio_);
  radio_head_.assign(n, 0);
  radio_count_.assign(n, 0);
  shaping_.resize(n);
  desired_.resize(n);
  onboard_.resize(n);
  outputs_.resize(n);
  samples_.resize(n);
  shared_.resize(n);
  max_err_.assign(n, 0.0);
  sum_err_sq_.assign(n, 0.0);
  min_cos_tilt_.assign(n, 1.0);
  sat_ticks_.assign(n, 0);
  double max_r = 0.0, max_R = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    const Vec3& q0 = robots_[i].position;
    states_[i] = dynamics::hover_state(vehicle_.params, q0);
    positions_[i] = q0;
    // Before the first sample arrives the robot knows where it was placed.
    est_position_[i] = q0;
    // Portable streams (core/random.hpp): noise and losses repeat bit for bit everywhere.
    mocap_rng_[i] = random::Stream::derive(pipeline_.seed, 2 * static_cast<std::uint64_t>(i));
    radio_rng_[i] = random::Stream::derive(pipeline_.seed, 2 * static_cast<std::uint64_t>(i) + 1);
    shaping_[i] = dynamics::make_command_shaping_state(q0);
    desired_[i].q_d = q0;  // hold the start until the first command
    onboard_[i] = desired_[i];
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

bool QuadrotorSwarm::mocap_samples_at(std::int64_t k) const noexcept {
  const std::int64_t P = pipeline_.physics_rate, M = pipeline_.mocap_rate;
  return k == 0 || (k * M) / P != ((k - 1) * M) / P;
}

bool QuadrotorSwarm::radio_sends_at(std::int64_t k) const noexcept {
  return k % (pipeline_.physics_rate / pipeline_.radio_rate) == 0;
}

void QuadrotorSwarm::sense_one(std::size_t i, std::int64_t k, bool sample_now, double t) noexcept {
  const double sd = pipeline_.mocap_noise;
  MocapSample* q = &mocap_queue_[i * cap_mocap_];
  if (sample_now) {
    Vec3 noise(0, 0, 0);
    if (sd > 0.0) noise = sd * mocap_rng_[i].normal3();  // N(0, sd^2) per axis
    if (mocap_count_[i] == cap_mocap_) {  // cannot happen with cap_mocap_; keep the newest
      mocap_head_[i] = (mocap_head_[i] + 1) % cap_mocap_;
      --mocap_count_[i];
    }
    q[(mocap_head_[i] + mocap_count_[i]) % cap_mocap_] =
        MocapSample{k + mocap_delay_ticks_, t, states_[i].position + noise};
    ++mocap_count_[i];
  }
  while (mocap_count_[i] > 0 && q[mocap_head_[i]].due <= k) {
    const MocapSample& s = q[mocap_head_[i]];
    if (has_sample_[i]) {
      // Finite difference of successive samples over their timestamps,
      // optionally low-passed (first order, exact for the sample interval).
      const double h = s.t - last_sample_t_[i];
      const Vec3 fd = (s.position - est_position_[i]) / h;
      if (pipeline_.velocity_filter) {
        est_velocity_[i] += (1.0 - std::exp(-h / *pipeline_.velocity_filter)) * (fd - est_velocity_[i]);
      } else {
        est_velocity_[i] = fd;
      }
    }
    est_position_[i] = s.position;
    last_sample_t_[i] = s.t;
    has_sample_[i] = 1;
    mocap_head_[i] = (mocap_head_[i] + 1) % cap_mocap_;
    --mocap_count_[i];
  }
}

void QuadrotorSwarm::command_one(std::size_t i, Scratch& scratch) noexcept {
  scratch.candidates.clear();
  grid_.candidates(i, scratch.candidates);
  scratch.neighbours.clear();
  const double R = robots_[i].params.sensing_radius;
  for (const std::uint32_t j : scratch.candidates) {
    if ((est_position_[i] - est_position_[j]).norm() <= R) scratch.neighbours.push_back(shared_[j]);  // Def. 1
  }
  controller_.compute(est_position_[i], samples_[i], robots_[i].id, robots_[i].params, scratch.neighbours,
                      outputs_[i]);
  desired_[i] = dynamics::shape_command(shaping_[i], outputs_[i].v, pipeline_.control_dt());  // eq. (8)
  if (pipeline_.acceleration_limit) {
    const double a = desired_[i].qddot_d.norm(), cap = *pipeline_.acceleration_limit;
    if (a > cap) desired_[i].qddot_d *= cap / a;
  }
}

void QuadrotorSwarm::radio_one(std::size_t i, std::int64_t k, bool send) noexcept {
  RadioMessage* q = &radio_queue_[i * cap_radio_];
  if (send) {
    const bool lost = pipeline_.radio_loss > 0.0 && radio_rng_[i].uniform() < pipeline_.radio_loss;
    if (!lost) {
      if (radio_count_[i] == cap_radio_) {
        radio_head_[i] = (radio_head_[i] + 1) % cap_radio_;
        --radio_count_[i];
      }
      q[(radio_head_[i] + radio_count_[i]) % cap_radio_] = RadioMessage{k + radio_delay_ticks_, desired_[i]};
      ++radio_count_[i];
    }
  }
  while (radio_count_[i] > 0 && q[radio_head_[i]].due <= k) {
    onboard_[i] = q[radio_head_[i]].desired;
    radio_head_[i] = (radio_head_[i] + 1) % cap_radio_;
    --radio_count_[i];
  }
}

void QuadrotorSwarm::actuate_one(std::size_t i) noexcept {
  // The on-board controller sees the mocap estimate of position and
  // velocity and the true attitude and rates (a perfect IMU).
  dynamics::QuadrotorState& st = states_[i];
  dynamics::QuadrotorState seen = st;
  seen.position = est_position_[i];
  seen.velocity = est_velocity_[i];
  dynamics::Se3Output out;
  se3_.compute(seen, onboard_[i], out);  // eq. (9)
  const dynamics::Vec4 cmd = se3_.rotor_commands(out, vehicle_.allocation);
  const dynamics::StepStatus status = dynamics::step(vehicle_.params, st, cmd, pipeline_.physics_dt());
  const double err = (outputs_[i].v - st.velocity).norm();
  max_err_[i] = std::max(max_err_[i], err);
  sum_err_sq_[i] += err * err;
  // Tilt = acos(b3 . e3), decreasing in R(2, 2): keep the smallest cosine, take acos once (tracking()).
  min_cos_tilt_[i] = std::min(min_cos_tilt_[i], st.R(2, 2));
  if (status.saturated()) {
    ++sat_ticks_[i];
  } else {
    const dynamics::Vec4 exact = dynamics::unmix(vehicle_.params, out.f, out.M);
    if (exact.minCoeff() < 0.0 || exact.maxCoeff() > vehicle_.params.f_max) ++sat_ticks_[i];
  }
}

void QuadrotorSwarm::update_true_state() noexcept {
  for (std::size_t i = 0; i < robots_.size(); ++i) {
    positions_[i] = states_[i].position;
    velocities_[i] = states_[i].velocity;
  }
}

metrics::StepMetrics QuadrotorSwarm::compute_commands(double t, std::vector<metrics::RobotPair>& touching) {
  const std::int64_t k = tick_;
  const bool sample_now = mocap_samples_at(k), send = radio_sends_at(k);
  const double tk = static_cast<double>(k) * pipeline_.physics_dt();
  // Sensing, then one frozen snapshot of the estimates for every robot (two phases).
  for_chunks([&](std::size_t, std::size_t b, std::size_t e) {
    for (std::size_t i = b; i < e; ++i) {
      sense_one(i, k, sample_now, tk);
      samples_[i] = controller_.curve().evaluate(est_position_[i]);
      shared_[i] = control::NeighbourSample{est_position_[i], samples_[i].alpha1, samples_[i].alpha2,
                                            samples_[i].tangent, robots_[i].id};
    }
  });
  grid_.build(est_position_, cell_size_);
  // Every command from the snapshot, eq. (8), then the radio.
  for_chunks([&](std::size_t c, std::size_t b, std::size_t e) {
    for (std::size_t i = b; i < e; ++i) {
      command_one(i, scratch_[c]);
      radio_one(i, k, send);
    }
  });

  // The team's figures from the TRUE state, serially in robot order (the
  // same sums on any thread count).
  const std::size_t n = robots_.size();
  metrics::TeamAccumulator m;
  truth_grid_.build(positions_, cell_size_);
  for (std::size_t i = 0; i < n; ++i) {
    const curve::CurveSample s = controller_.curve().evaluate(positions_[i]);
    m.add_robot(metrics::lyapunov_V(s.alpha1, s.alpha2), velocities_[i].norm());  // eq. (6)
    candidates_.clear();
    truth_grid_.candidates(i, candidates_);
    for (const std::uint32_t j : candidates_) {
      if (j <= i) continue;
      m.add_pair(static_cast<std::uint32_t>(i), j, (positions_[i] - positions_[j]).norm(), robots_[i].params.radius,
                 robots_[j].params.radius, touching);
    }
  }
  metrics::add_all_pairs_if_none(m, positions_, [&](std::size_t i) { return robots_[i].params.radius; });
  return m.step(t);
}

bool QuadrotorSwarm::advance() noexcept {
  const std::int64_t ticks = pipeline_.ticks_per_control();
  const std::int64_t k0 = tick_;
  const double h = pipeline_.physics_dt();
  // Each vehicle flies the whole control period on its own (tick 0 of the
  // period was sensed and radioed in compute_commands()).
  for_chunks([&](std::size_t, std::size_t b, std::size_t e) {
    for (std::size_t i = b; i < e; ++i) {
      for (std::int64_t s = 0; s < ticks; ++s) {
        const std::int64_t k = k0 + s;
        if (s > 0) {
          sense_one(i, k, mocap_samples_at(k), static_cast<double>(k) * h);
          radio_one(i, k, radio_sends_at(k));
        }
        actuate_one(i);
      }
    }
  });
  tick_ = k0 + ticks;
  tracked_ticks_ += ticks;
  update_true_state();
  for (const auto& st : states_) {
    if (!st.position.allFinite() || !st.velocity.allFinite() || !st.R.allFinite() || !st.Omega.allFinite()) {
      return false;
    }
  }
  return true;
}

void QuadrotorSwarm::advance(double) { (void)advance(); }

void QuadrotorSwarm::check_config(const config::SimulationConfig& config) const {
  const double control_dt = pipeline_.control_dt();
  if (!(std::abs(config.dt - control_dt) <= 1e-12 * control_dt)) {
    std::ostringstream os;
    os.precision(17);
    os << "simulation.dt: " << config.dt << " s is not the control period 1 / pipeline.control_rate = " << control_dt
       << " s";
    throw InputError(os.str());
  }
}

std::string QuadrotorSwarm::not_finite_message(std::size_t i, double t) const {
  const RobotSpec& r = robots_[i];
  const Vec3& q = positions_[i];
  std::ostringstream os;
  os.precision(17);
  os << "quadrotor: not finite at robot " << r.id << " (position " << q.x() << ", " << q.y() << ", " << q.z()
     << ") at t = " << t
     << " s: the vehicle diverged (check vehicle gains and pipeline rates) or the curve is undefined"
        " at its estimated position";
  return os.str();
}

std::optional<std::size_t> QuadrotorSwarm::first_non_finite() const noexcept {
  for (std::size_t i = 0; i < robots_.size(); ++i) {
    const auto& st = states_[i];
    if (!st.position.allFinite() || !st.velocity.allFinite() || !st.R.allFinite() || !st.Omega.allFinite() ||
        !outputs_[i].finite() || !est_position_[i].allFinite()) {
      return i;
    }
  }
  return std::nullopt;
}

std::vector<VehicleTracking> QuadrotorSwarm::tracking() const {
  std::vector<VehicleTracking> out(robots_.size());
  const double ticks = static_cast<double>(std::max<std::int64_t>(1, tracked_ticks_));
  for (std::size_t i = 0; i < robots_.size(); ++i) {
    out[i].id = robots_[i].id;
    out[i].max_velocity_error = max_err_[i];
    out[i].rms_velocity_error = tracked_ticks_ > 0 ? std::sqrt(sum_err_sq_[i] / ticks) : 0.0;
    out[i].max_tilt_deg = std::acos(std::clamp(min_cos_tilt_[i], -1.0, 1.0)) * (180.0 / std::numbers::pi);
    out[i].saturation_time = static_cast<double>(sat_ticks_[i]) * pipeline_.physics_dt();
  }
  return out;
}

}  // namespace perimeter::sim
