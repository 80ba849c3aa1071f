// SPDX-License-Identifier: MIT
#include "perimeter/metrics/surveillance.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <string>

#include "perimeter/core/error.hpp"
#include "perimeter/core/format.hpp"

namespace perimeter::metrics {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

}  // namespace

SurveillanceAccumulator::SurveillanceAccumulator(curve::ArcLength arc, std::size_t robots,
                                                 const SurveillanceParams& params)
    : arc_(std::move(arc)), params_(params) {
  if (params.bins < 1 || params.bins > 10'000'000)
    throw InputError("surveillance.bins: expected an integer from 1 to 10000000, got " + std::to_string(params.bins));
  if (!std::isfinite(params.watch_distance) || !(params.watch_distance > 0.0))
    throw InputError("surveillance.watch_distance: expected a finite distance > 0 [m], got " +
                     format::shortest(params.watch_distance));
  if (params.from && !std::isfinite(*params.from))
    throw InputError("surveillance.from: expected a finite time [s], got " + format::shortest(*params.from));
  const std::size_t B = params.bins;
  bin_ = arc_.length() / static_cast<double>(B);
  still_ = 1e-3 * std::min(bin_, params.watch_distance);
  robots_.assign(robots, Robot{});
  phase_.assign(robots, Phase{});
  last_any_.assign(B, 0.0);
  visited_any_.assign(B, 0);
  last_w_.assign(B, 0.0);
  visited_w_.assign(B, 0);
  max_gap_.assign(B, 0.0);
  sum_gap_.assign(B, 0.0);
  n_gap_.assign(B, 0);
  step_min_.assign(B, kInf);
  step_max_.assign(B, -kInf);
  touched_mark_.assign(B, 0);
  touched_.reserve(B);
  order_.resize(robots);
  std::iota(order_.begin(), order_.end(), std::size_t{0});
}

inline void SurveillanceAccumulator::visit(std::size_t b, double time) noexcept {
  if (!touched_mark_[b]) {
    touched_mark_[b] = 1;
    touched_.push_back(b);  // capacity B: never reallocates
  }
  step_min_[b] = std::min(step_min_[b], time);
  step_max_[b] = std::max(step_max_[b], time);
}

// Every centre c_b passed going from s0 by delta (|delta| <= L / 2) between
// t0 and t1: forward, the centres in (s0, s0 + delta]; backward, those in
// [s0 + delta, s0). Centre j (unwrapped) sits at (j + 1/2) bin.
inline void SurveillanceAccumulator::sweep(double s0, double delta, double t0, double t1) noexcept {
  const auto B = static_cast<long long>(params_.bins);
  const double u = s0 / bin_ - 0.5;  // s0 in centre units
  auto wrap_bin = [B](long long j) { return static_cast<std::size_t>(((j % B) + B) % B); };
  if (delta > 0.0) {
    const double end = u + delta / bin_;
    for (long long j = static_cast<long long>(std::floor(u)) + 1, n = 0; static_cast<double>(j) <= end && n <= B;
         ++j, ++n) {
      const double f = std::clamp((static_cast<double>(j) - u) / (delta / bin_), 0.0, 1.0);
      visit(wrap_bin(j), t0 + f * (t1 - t0));
    }
  } else {
    const double end = u + delta / bin_;
    for (long long j = static_cast<long long>(std::ceil(u)) - 1, n = 0; static_cast<double>(j) >= end && n <= B;
         --j, ++n) {
      const double f = std::clamp((u - static_cast<double>(j)) / (-delta / bin_), 0.0, 1.0);
      visit(wrap_bin(j), t0 + f * (t1 - t0));
    }
  }
}

void SurveillanceAccumulator::start_window(double t) noexcept {
  counting_ = true;
  window_start_ = t;
  window_fresh_ = true;
  std::fill(visited_w_.begin(), visited_w_.end(), 0);
  std::fill(max_gap_.begin(), max_gap_.end(), 0.0);
  std::fill(sum_gap_.begin(), sum_gap_.end(), 0.0);
  std::fill(n_gap_.begin(), n_gap_.end(), 0);
  sum_ds_ = sum_dt_ = 0.0;
  worst_max_.reset();
  worst_min_.reset();
}

void SurveillanceAccumulator::record(double t, std::span<const Vec3> positions, bool converged, ThreadPool* pool) noexcept {
  const double L = arc_.length();
  const double dw = params_.watch_distance;
  const bool counts = params_.from ? t >= *params_.from : converged;
  if (counts && !counting_) start_window(t);
  if (!counts) counting_ = false;
  const bool sweeps_count = counting_ && !window_fresh_;
  const double t0 = last_t_;
  if (!started_) first_t_ = t;
  const std::size_t n = std::min(positions.size(), robots_.size());
  // 1. Each robot's projection onto Gamma: a function of its own state and
  //    position only, hence the same bits on any thread count.
  const auto project = [&](std::size_t i) {
    Robot& r = robots_[i];
    Phase& ph = phase_[i];
    ph.moves_on_watch = false;
    const Vec3& q = positions[i];
    if (!q.allFinite()) {
      r.valid = r.on_watch = false;
      ph.key = kInf;
      return;
    }
    const bool was_on = r.valid && r.on_watch;
    const double prev_s = r.s;
    const double step_len = r.valid ? (q - r.q).norm() : kInf;
    curve::ArcLength::Projection p;
    if (was_on) {
      // Within d_w of Gamma the phase moves by about |dq| / (1 - d kappa):
      // search 4 |dq| about the last phase (at least its segment), and the
      // whole curve when the closest point found is at the end of the arc
      // searched (the phase jumped: near the centre of curvature, or another
      // part of Gamma close by).
      p = arc_.project_near(q, r.s, 4.0 * step_len, r.segment);
      if (p.at_window_edge) p = arc_.project(q);
    } else if (r.valid && r.d - (r.moved + step_len) > dw) {
      // Still off watch: the distance to Gamma is 1-Lipschitz in q.
      r.moved += step_len;
      r.q = q;
      ph.key = kInf;
      return;
    } else {
      p = arc_.project(q);
    }
    r.q = q;
    r.s = p.s;
    r.d = p.distance;
    r.segment = p.segment;
    r.moved = 0.0;
    r.valid = true;
    r.on_watch = p.distance <= dw;
    ph.moves_on_watch = r.on_watch && was_on;
    ph.prev_s = prev_s;
    ph.key = r.on_watch ? r.s : kInf;
  };
  if (pool != nullptr && pool->size() > 1 && n >= 2 * kProjectChunk) {
    pool->parallel_for(n, kProjectChunk, [&](std::size_t, std::size_t b, std::size_t e) {
      for (std::size_t i = b; i < e; ++i) project(i);
    });
  } else {
    for (std::size_t i = 0; i < n; ++i) project(i);
  }
  // 2. The visits and the phase travelled, robot by robot in index order.
  for (std::size_t i = 0; i < n; ++i) {
    const Phase& r = phase_[i];
    if (!r.moves_on_watch) continue;
    // The shorter way round, in [-L/2, L/2]: remainder(x, L) is x itself
    // for |x| <= L/2 (the nearest multiple of L is 0, a tie goes to the even 0).
    const double diff = r.key - r.prev_s;  // key = s on watch
    double delta = std::abs(diff) <= 0.5 * L ? diff : std::remainder(diff, L);
    if (!std::isfinite(delta)) delta = 0.0;
    if (std::abs(delta) < still_) {
      const auto b = std::min(static_cast<std::size_t>(r.key / bin_), params_.bins - 1);
      visit(b, t);
    } else {
      sweep(r.prev_s, delta, t0, t);
    }
    if (sweeps_count && t > t0) {
      sum_ds_ += delta;
      sum_dt_ += t - t0;
    }
  }

  // This record's visits, earliest and latest per bin (order-independent).
  for (const std::size_t b : touched_) {
    const double first = step_min_[b], last = step_max_[b];
    if (sweeps_count) {
      if (visited_w_[b]) {
        const double gap = first - last_w_[b];
        if (gap > 0.0) {
          max_gap_[b] = std::max(max_gap_[b], gap);
          sum_gap_[b] += gap;
          ++n_gap_[b];
        }
        last_w_[b] = std::max(last_w_[b], last);
      } else {
        visited_w_[b] = 1;
        last_w_[b] = last;
      }
    }
    last_any_[b] = visited_any_[b] ? std::max(last_any_[b], last) : last;
    visited_any_[b] = 1;
    step_min_[b] = kInf;
    step_max_[b] = -kInf;
    touched_mark_[b] = 0;
  }
  touched_.clear();
  window_fresh_ = false;

  // Gaps between consecutive robots on watch along Gamma.
  auto key = [&](std::size_t i) { return phase_[i].key; };
  auto less = [&](std::size_t a, std::size_t b) {
    const double ka = key(a), kb = key(b);
    return ka < kb || (ka == kb && a < b);
  };
  // Insertion sort from the last order: the robots keep their order along
  // Gamma from one record to the next but for a few swaps, so this is linear.
  // The first record of a team listed in no particular order (a random
  // cloud) would make it quadratic (10^4 robots: 10^8 moves): past a budget
  // of moves, std::sort finishes. `less` is a strict total order (the phase,
  // then the index), so both give the one sorted permutation: the same bytes.
  const std::size_t budget = 8 * order_.size() + 64;
  std::size_t moves = 0;
  for (std::size_t k = 1; k < order_.size() && moves <= budget; ++k) {
    const std::size_t v = order_[k];
    std::size_t j = k;
    while (j > 0 && less(v, order_[j - 1])) {
      order_[j] = order_[j - 1];
      --j;
      ++moves;
    }
    order_[j] = v;
  }
  if (moves > budget) std::sort(order_.begin(), order_.end(), less);
  on_watch_ = 0;
  while (on_watch_ < order_.size() && key(order_[on_watch_]) < kInf) ++on_watch_;
  gap_max_.reset();
  gap_min_.reset();
  if (on_watch_ > 0) {
    double gmax = 0.0, gmin = kInf;
    for (std::size_t k = 0; k < on_watch_; ++k) {
      const double a = phase_[order_[k]].key;  // on watch: key = s
      const double b = phase_[order_[k + 1 < on_watch_ ? k + 1 : 0]].key;  // the next one round Gamma
      const double g = on_watch_ == 1 ? L : arc_.ahead(a, b);
      gmax = std::max(gmax, g);
      gmin = std::min(gmin, g);
    }
    const double fair = L / static_cast<double>(on_watch_);
    gap_max_ = gmax / fair;
    gap_min_ = gmin / fair;
    if (counting_) {
      worst_max_ = worst_max_ ? std::max(*worst_max_, *gap_max_) : *gap_max_;
      worst_min_ = worst_min_ ? std::min(*worst_min_, *gap_min_) : *gap_min_;
    }
  }
  last_t_ = t;
  started_ = true;
}

SurveillanceStep SurveillanceAccumulator::step() const noexcept {
  SurveillanceStep s;
  double m = 0.0;
  for (std::size_t b = 0; b < params_.bins; ++b) m = std::max(m, last_t_ - (visited_any_[b] ? last_any_[b] : first_t_));
  s.max_idle = m;
  s.gap_max_ratio = gap_max_;
  s.gap_min_ratio = gap_min_;
  s.on_watch = on_watch_;
  return s;
}

SurveillanceSummary SurveillanceAccumulator::summary() const {
  SurveillanceSummary s;
  const std::size_t B = params_.bins;
  s.bins = B;
  s.every = params_.every;
  s.watch_distance = params_.watch_distance;
  s.length = arc_.length();
  s.to = last_t_;
  s.gap_max_ratio = gap_max_;
  s.gap_min_ratio = gap_min_;
  s.bin_max_idle.assign(B, std::nullopt);
  s.bin_mean_idle.assign(B, std::nullopt);
  if (!counting_) {
    s.open_bins = B;
    return s;
  }
  s.from = window_start_;
  double max_idle = -kInf, sum_mean = 0.0, max_open = 0.0;
  std::size_t with = 0;
  for (std::size_t b = 0; b < B; ++b) {
    max_open = std::max(max_open, last_t_ - (visited_w_[b] ? last_w_[b] : window_start_));
    if (n_gap_[b] == 0) {
      ++s.open_bins;
      continue;
    }
    const double mean = sum_gap_[b] / static_cast<double>(n_gap_[b]);
    s.bin_max_idle[b] = max_gap_[b];
    s.bin_mean_idle[b] = mean;
    max_idle = std::max(max_idle, max_gap_[b]);
    sum_mean += mean;
    ++with;
  }
  if (with > 0) {
    s.max_idle = max_idle;
    s.mean_idle = sum_mean / static_cast<double>(with);
  }
  s.max_open_idle = max_open;
  if (sum_dt_ > 0.0) {
    const double v = sum_ds_ / sum_dt_;
    s.mean_speed = v;
    if (v > 0.0 && !robots_.empty()) s.ideal_idle = s.length / (static_cast<double>(robots_.size()) * v);
  }
  s.worst_gap_max_ratio = worst_max_;
  s.worst_gap_min_ratio = worst_min_;
  return s;
}

}  // namespace perimeter::metrics
