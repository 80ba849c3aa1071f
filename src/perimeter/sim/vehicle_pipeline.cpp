// SPDX-License-Identifier: MIT
#include "perimeter/sim/vehicle_pipeline.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace perimeter::sim {

namespace {

// Latency in whole physics ticks (validate() checked it is a multiple).
std::int64_t delay_ticks(double latency, std::int64_t physics_rate) noexcept {
  return static_cast<std::int64_t>(std::llround(latency * static_cast<double>(physics_rate)));
}

}  // namespace

VehiclePipeline::VehiclePipeline(const VehicleConfig& vehicle, const PipelineConfig& pipeline)
    : vehicle_(vehicle), pipeline_(pipeline), se3_(vehicle.params, vehicle.gains) {
  pipeline_.validate();
  mocap_delay_ticks_ = delay_ticks(pipeline_.mocap_latency, pipeline_.physics_rate);
  radio_delay_ticks_ = delay_ticks(pipeline_.radio_latency, pipeline_.physics_rate);
  cap_mocap_ = static_cast<std::size_t>(mocap_delay_ticks_ * pipeline_.mocap_rate / pipeline_.physics_rate + 2);
  cap_radio_ = static_cast<std::size_t>(radio_delay_ticks_ / (pipeline_.physics_rate / pipeline_.radio_rate) + 2);
}

Vehicle::Vehicle(const VehiclePipeline& pipe, const Vec3& q0, std::uint64_t index)
    : state_(dynamics::hover_state(pipe.vehicle().params, q0)),
      est_position_(q0),
      // Portable streams (core/random.hpp): noise and losses repeat bit for bit everywhere.
      mocap_rng_(random::Stream::derive(pipe.config().seed, 2 * index)),
      radio_rng_(random::Stream::derive(pipe.config().seed, 2 * index + 1)),
      mocap_queue_(pipe.mocap_capacity()),
      radio_queue_(pipe.radio_capacity()),
      shaping_(dynamics::make_command_shaping_state(q0)) {
  desired_.q_d = q0;  // hold the start until the first command
  onboard_ = desired_;
}

void Vehicle::sense(const VehiclePipeline& pipe, std::int64_t k, bool sample_now, double t) noexcept {
  const PipelineConfig& p = pipe.config();
  const std::size_t cap = mocap_queue_.size();
  if (sample_now) {
    Vec3 noise(0, 0, 0);
    if (p.mocap_noise > 0.0) noise = p.mocap_noise * mocap_rng_.normal3();  // N(0, sd^2) per axis
    if (mocap_count_ == cap) {  // cannot happen with the pipeline's capacity; keep the newest
      mocap_head_ = (mocap_head_ + 1) % cap;
      --mocap_count_;
    }
    mocap_queue_[(mocap_head_ + mocap_count_) % cap] =
        MocapSample{k + pipe.mocap_delay_ticks(), t, state_.position + noise};
    ++mocap_count_;
  }
  while (mocap_count_ > 0 && mocap_queue_[mocap_head_].due <= k) {
    const MocapSample& s = mocap_queue_[mocap_head_];
    if (has_sample_) {
      // Finite difference of successive samples over their timestamps,
      // optionally low-passed (first order, exact for the sample interval).
      const double h = s.t - last_sample_t_;
      const Vec3 fd = (s.position - est_position_) / h;
      if (p.velocity_filter) {
        est_velocity_ += (1.0 - std::exp(-h / *p.velocity_filter)) * (fd - est_velocity_);
      } else {
        est_velocity_ = fd;
      }
    }
    est_position_ = s.position;
    last_sample_t_ = s.t;
    has_sample_ = true;
    mocap_head_ = (mocap_head_ + 1) % cap;
    --mocap_count_;
  }
}

void Vehicle::shape(const VehiclePipeline& pipe, const Vec3& v, double dt) noexcept {
  desired_ = dynamics::shape_command(shaping_, v, dt);  // eq. (8)
  if (const auto& limit = pipe.config().acceleration_limit) {
    const double a = desired_.qddot_d.norm(), cap = *limit;
    if (a > cap) desired_.qddot_d *= cap / a;
  }
}

void Vehicle::radio(const VehiclePipeline& pipe, std::int64_t k, bool send) noexcept {
  const PipelineConfig& p = pipe.config();
  const std::size_t cap = radio_queue_.size();
  if (send) {
    const bool lost = p.radio_loss > 0.0 && radio_rng_.uniform() < p.radio_loss;
    if (!lost) {
      if (radio_count_ == cap) {
        radio_head_ = (radio_head_ + 1) % cap;
        --radio_count_;
      }
      radio_queue_[(radio_head_ + radio_count_) % cap] = RadioMessage{k + pipe.radio_delay_ticks(), desired_};
      ++radio_count_;
    }
  }
  while (radio_count_ > 0 && radio_queue_[radio_head_].due <= k) {
    onboard_ = radio_queue_[radio_head_].desired;
    radio_head_ = (radio_head_ + 1) % cap;
    --radio_count_;
  }
}

void Vehicle::actuate(const VehiclePipeline& pipe, const Vec3& v_cmd) noexcept {
  const dynamics::QuadrotorParams& params = pipe.vehicle().params;
  // The on-board controller sees the mocap estimate of position and
  // velocity and the true attitude and rates (a perfect IMU).
  dynamics::QuadrotorState seen = state_;
  seen.position = est_position_;
  seen.velocity = est_velocity_;
  dynamics::Se3Output out;
  pipe.se3().compute(seen, onboard_, out);  // eq. (9)
  const dynamics::Vec4 cmd = pipe.se3().rotor_commands(out, pipe.vehicle().allocation);
  const dynamics::StepStatus status = dynamics::step(params, state_, cmd, pipe.config().physics_dt());
  const double err = (v_cmd - state_.velocity).norm();
  max_err_ = std::max(max_err_, err);
  sum_err_sq_ += err * err;
  // Tilt = acos(b3 . e3), decreasing in R(2, 2): keep the smallest cosine, take acos once (tracking()).
  min_cos_tilt_ = std::min(min_cos_tilt_, state_.R(2, 2));
  if (status.saturated()) {
    ++sat_ticks_;
  } else {
    const dynamics::Vec4 exact = dynamics::unmix(params, out.f, out.M);
    if (exact.minCoeff() < 0.0 || exact.maxCoeff() > params.f_max) ++sat_ticks_;
  }
}

bool Vehicle::finite() const noexcept {
  return state_.position.allFinite() && state_.velocity.allFinite() && state_.R.allFinite() &&
         state_.Omega.allFinite();
}

double Vehicle::max_tilt_deg() const noexcept {
  return std::acos(std::clamp(min_cos_tilt_, -1.0, 1.0)) * (180.0 / std::numbers::pi);
}

VehicleTracking Vehicle::tracking(const VehiclePipeline& pipe, int id, std::int64_t ticks) const {
  VehicleTracking out;
  out.id = id;
  out.max_velocity_error = max_err_;
  out.rms_velocity_error =
      ticks > 0 ? std::sqrt(sum_err_sq_ / static_cast<double>(std::max<std::int64_t>(1, ticks))) : 0.0;
  out.max_tilt_deg = max_tilt_deg();
  out.saturation_time = static_cast<double>(sat_ticks_) * pipe.config().physics_dt();
  return out;
}

VehicleSample Vehicle::sample(const Vec3& v_cmd) const noexcept {
  const dynamics::QuadrotorState& st = state_;
  VehicleSample s;
  Eigen::Quaterniond q(st.R);
  q.normalize();
  if (q.w() < 0.0) q.coeffs() = -q.coeffs();  // one of the two: w >= 0
  s.quaternion = {q.x(), q.y(), q.z(), q.w()};
  s.omega = st.Omega;
  for (int k = 0; k < 4; ++k) s.rotor_thrusts[static_cast<std::size_t>(k)] = st.rotor_thrusts[k];
  s.thrust = st.rotor_thrusts[0] + st.rotor_thrusts[1] + st.rotor_thrusts[2] + st.rotor_thrusts[3];
  s.v_cmd = v_cmd;
  s.velocity_error = (s.v_cmd - st.velocity).norm();
  s.position_error = (onboard_.q_d - st.position).norm();
  s.tilt_deg = std::acos(std::clamp(st.R(2, 2), -1.0, 1.0)) * (180.0 / std::numbers::pi);
  return s;
}

}  // namespace perimeter::sim
