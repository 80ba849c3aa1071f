// SPDX-License-Identifier: MIT
#include "perimeter/sim/swarm_engine.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>

namespace perimeter::sim {

namespace {

constexpr std::int64_t kCellBias = std::int64_t{1} << 20;  // 21 bits per axis
constexpr std::int64_t kCellMax = (std::int64_t{1} << 21) - 1;
constexpr std::size_t kAllPairsFallbackMax = 4096;

// Clamping is monotone, so robots within one cell side of each other stay
// in adjacent (or equal) cells even far out: correctness never depends on
// the range, only speed does.
std::int64_t cell_coord(double v, double inv_h) noexcept {
  const double c = std::floor(v * inv_h);
  const double lo = -static_cast<double>(kCellBias), hi = static_cast<double>(kCellMax - kCellBias);
  return static_cast<std::int64_t>(std::clamp(c, lo, hi)) + kCellBias;
}

std::uint64_t cell_key(std::int64_t ix, std::int64_t iy, std::int64_t iz) noexcept {
  return (static_cast<std::uint64_t>(iz) << 42) | (static_cast<std::uint64_t>(iy) << 21) |
         static_cast<std::uint64_t>(ix);
}

template <class T>
void apply_permutation(std::vector<T>& a, const std::vector<std::uint32_t>& new_to_old, std::vector<T>& scratch) {
  scratch.resize(a.size());
  for (std::size_t s = 0; s < a.size(); ++s) scratch[s] = a[new_to_old[s]];
  a.swap(scratch);
}

}  // namespace

SwarmEngine::SwarmEngine(control::Controller controller, const std::vector<RobotSpec>& robots,
                         const EngineOptions& options)
    : controller_(std::move(controller)),
      pool_(std::make_unique<ThreadPool>(options.threads)),
      chunk_(std::max<std::size_t>(1, options.chunk)) {
  const std::size_t n = robots.size();
  ids_.resize(n);
  q_.resize(n);
  v_.assign(n, Vec3::Zero());
  t_.assign(n, Vec3::Zero());
  a1_.assign(n, 0.0);
  a2_.assign(n, 0.0);
  mods_.assign(n, Mods{1.0, 1.0, 1.0});
  state_.assign(n, 0);
  orig_.resize(n);
  pidx_.resize(n);
  travelled_.assign(n, 0.0f);
  slot_of_.resize(n);
  // Parameters are shared through a small table (most teams have few kinds).
  std::map<std::pair<double, double>, std::uint32_t> kinds;
  double base = 0.0;
  for (const auto& r : robots) r_max_ = std::max(r_max_, r.params.radius);
  for (std::size_t i = 0; i < n; ++i) {
    const auto& p = robots[i].params;
    const auto key = std::make_pair(p.radius, p.sensing_radius);
    auto it = kinds.find(key);
    if (it == kinds.end()) {
      it = kinds.emplace(key, static_cast<std::uint32_t>(param_table_.size())).first;
      param_table_.push_back(p);
    }
    ids_[i] = robots[i].id;
    q_[i] = robots[i].position;
    orig_[i] = static_cast<std::uint32_t>(i);
    pidx_[i] = it->second;
    slot_of_[i] = static_cast<std::uint32_t>(i);
    base = std::max({base, p.sensing_radius, p.radius + r_max_});
  }
  base = std::max(base, 1e-6);
  skin_ = options.skin > 0.0 ? options.skin : 0.1 * base;
  list_radius_ = base + skin_;
  results_.resize(ThreadPool::chunk_count(n, chunk_));
  chunk_lists_.resize(results_.size());
}

void SwarmEngine::permute(const std::vector<std::uint32_t>& new_to_old) {
  {
    std::vector<Vec3> s3;
    apply_permutation(q_, new_to_old, s3);
    apply_permutation(v_, new_to_old, s3);
    apply_permutation(t_, new_to_old, s3);
  }
  {
    std::vector<double> sd;
    apply_permutation(a1_, new_to_old, sd);
    apply_permutation(a2_, new_to_old, sd);
  }
  {
    std::vector<Mods> sm;
    apply_permutation(mods_, new_to_old, sm);
  }
  {
    std::vector<std::uint8_t> s8;
    apply_permutation(state_, new_to_old, s8);
  }
  {
    std::vector<std::uint32_t> s32;
    apply_permutation(orig_, new_to_old, s32);
    apply_permutation(pidx_, new_to_old, s32);
  }
  for (std::size_t s = 0; s < orig_.size(); ++s) slot_of_[orig_[s]] = static_cast<std::uint32_t>(s);
}

void SwarmEngine::rebuild() {
  const std::size_t n = q_.size();
  const double inv_h = 1.0 / list_radius_;
  // 1. Spatial order: sort by (cell key, original index): a function of the
  //    state only, not of the previous order or the thread count.
  sort_.resize(n);
  for (std::size_t s = 0; s < n; ++s) {
    const Vec3& p = q_[s];
    sort_[s] = {cell_key(cell_coord(p.x(), inv_h), cell_coord(p.y(), inv_h), cell_coord(p.z(), inv_h)),
                orig_[s]};
  }
  std::sort(sort_.begin(), sort_.end());
  {
    std::vector<std::uint32_t> new_to_old(n);
    for (std::size_t s = 0; s < n; ++s) new_to_old[s] = slot_of_[sort_[s].second];
    permute(new_to_old);
  }
  // 2. Occupied cells in key order, with their first slot.
  cell_key_.clear();
  cell_start_.clear();
  for (std::size_t s = 0; s < n; ++s) {
    if (cell_key_.empty() || cell_key_.back() != sort_[s].first) {
      cell_key_.push_back(sort_[s].first);
      cell_start_.push_back(static_cast<std::uint32_t>(s));
    }
  }
  cell_start_.push_back(static_cast<std::uint32_t>(n));
  // 3. Verlet lists, chunk by chunk: candidates in the 27 cells around the
  //    robot's cell (9 runs of 3 consecutive keys), kept within list_radius,
  //    sorted by original index.
  const double r2 = list_radius_ * list_radius_;
  nb_begin_.resize(n);
  nb_count_.resize(n);
  pool_->parallel_for(n, chunk_, [&](std::size_t c, std::size_t b, std::size_t e) {
    std::vector<std::uint32_t>& out = chunk_lists_[c];
    out.clear();
    std::vector<std::uint32_t> cand;
    for (std::size_t s = b; s < e; ++s) {
      const std::uint64_t key = sort_[s].first;
      const auto ix = static_cast<std::int64_t>(key & 0x1FFFFF);
      const auto iy = static_cast<std::int64_t>((key >> 21) & 0x1FFFFF);
      const auto iz = static_cast<std::int64_t>(key >> 42);
      cand.clear();
      for (std::int64_t dz = -1; dz <= 1; ++dz) {
        for (std::int64_t dy = -1; dy <= 1; ++dy) {
          const std::int64_t y = iy + dy, z = iz + dz;
          if (y < 0 || y > kCellMax || z < 0 || z > kCellMax) continue;
          const std::uint64_t lo = cell_key(std::max<std::int64_t>(ix - 1, 0), y, z);
          const std::uint64_t hi = cell_key(std::min<std::int64_t>(ix + 1, kCellMax), y, z);
          auto it = std::lower_bound(cell_key_.begin(), cell_key_.end(), lo);
          for (; it != cell_key_.end() && *it <= hi; ++it) {
            const auto ci = static_cast<std::size_t>(it - cell_key_.begin());
            for (std::uint32_t j = cell_start_[ci]; j < cell_start_[ci + 1]; ++j) {
              if (j != s && (q_[s] - q_[j]).squaredNorm() <= r2) cand.push_back(j);
            }
          }
        }
      }
      // The order of eq. (5)'s products: increasing original index.
      std::sort(cand.begin(), cand.end(), [&](std::uint32_t a, std::uint32_t bb) { return orig_[a] < orig_[bb]; });
      nb_begin_[s] = static_cast<std::uint32_t>(out.size());
      nb_count_[s] = static_cast<std::uint32_t>(cand.size());
      out.insert(out.end(), cand.begin(), cand.end());
    }
  });
  std::fill(travelled_.begin(), travelled_.end(), 0.0f);
  need_rebuild_ = false;
  ++rebuilds_;
}

metrics::StepMetrics SwarmEngine::compute_commands(double t, std::vector<metrics::RobotPair>& touching) {
  const std::size_t n = q_.size();
  if (need_rebuild_) rebuild();
  const curve::Curve& curve = controller_.curve();
  // Pass 1: what every neighbour derives about robot j (READING-NOTES.md).
  pool_->parallel_for(n, chunk_, [&](std::size_t, std::size_t b, std::size_t e) {
    for (std::size_t s = b; s < e; ++s) {
      const curve::CurveSample cs = curve.evaluate(q_[s]);
      a1_[s] = cs.alpha1;
      a2_[s] = cs.alpha2;
      t_[s] = cs.tangent;
    }
  });
  // Pass 2: every command from the same snapshot, and the metrics per chunk.
  constexpr double kInf = std::numeric_limits<double>::infinity();
  pool_->parallel_for(n, chunk_, [&](std::size_t c, std::size_t b, std::size_t e) {
    ChunkResult& r = results_[c];
    r.W = r.max_V = r.sum_speed = 0.0;
    r.min_distance = r.min_clearance = kInf;
    r.first_bad = SIZE_MAX;
    r.touching.clear();
    control::ControlOutput out;
    const std::uint32_t* lists = chunk_lists_[c].data();
    for (std::size_t s = b; s < e; ++s) {
      const std::uint32_t* list = lists + nb_begin_[s];
      const std::size_t count = nb_count_[s];
      const control::RobotParams& p = param_table_[pidx_[s]];
      const curve::CurveSample own = curve.evaluate(q_[s]);
      controller_.compute_with(
          q_[s], own, p, count, [&](std::size_t k) -> const Vec3& { return q_[list[k]]; },
          [&](std::size_t k) {
            const std::uint32_t j = list[k];
            return control::NeighbourSample{q_[j], a1_[j], a2_[j], t_[j]};
          },
          out);
      v_[s] = out.v;
      mods_[s] = Mods{out.phi, out.lambda, out.rho};
      state_[s] = static_cast<std::uint8_t>(out.state);
      const double V = own.alpha1 * own.alpha1 + own.alpha2 * own.alpha2;  // Lemma 1
      r.W += V;                                                            // eq. (6)
      r.max_V = std::max(r.max_V, V);
      r.sum_speed += out.v.norm();
      if (!out.finite() || !q_[s].allFinite()) r.first_bad = std::min<std::size_t>(r.first_bad, orig_[s]);
      // Pairs once (lists are symmetric: one radius for the whole team).
      for (std::size_t k = 0; k < count; ++k) {
        const std::uint32_t j = list[k];
        if (orig_[j] < orig_[s]) continue;
        const double dist = (q_[s] - q_[j]).norm();
        r.min_distance = std::min(r.min_distance, dist);
        const double clearance = dist - p.radius - param_table_[pidx_[j]].radius;
        r.min_clearance = std::min(r.min_clearance, clearance);
        if (clearance <= 0.0) r.touching.emplace_back(orig_[s], orig_[j]);
      }
    }
  });
  metrics::StepMetrics m;
  m.t = t;
  std::size_t bad = SIZE_MAX;
  for (const ChunkResult& r : results_) {  // chunk order: the same bits on any thread count
    m.W += r.W;
    m.max_V = std::max(m.max_V, r.max_V);
    m.sum_speed += r.sum_speed;
    m.min_distance = std::min(m.min_distance, r.min_distance);
    m.min_clearance = std::min(m.min_clearance, r.min_clearance);
    bad = std::min(bad, r.first_bad);
    touching.insert(touching.end(), r.touching.begin(), r.touching.end());
  }
  first_bad_ = bad == SIZE_MAX ? std::nullopt : std::optional<std::size_t>(bad);
  if (!std::isfinite(m.min_distance) && n >= 2 && n <= kAllPairsFallbackMax) {
    for (std::size_t i = 0; i < n; ++i) {
      for (std::size_t j = i + 1; j < n; ++j) {
        const double dist = (q_[i] - q_[j]).norm();
        m.min_distance = std::min(m.min_distance, dist);
        m.min_clearance =
            std::min(m.min_clearance, dist - param_table_[pidx_[i]].radius - param_table_[pidx_[j]].radius);
      }
    }
  }
  return m;
}

void SwarmEngine::advance(double dt) {
  const std::size_t n = q_.size();
  std::vector<float> chunk_max(results_.size(), 0.0f);
  pool_->parallel_for(n, chunk_, [&](std::size_t c, std::size_t b, std::size_t e) {
    float mx = 0.0f;
    for (std::size_t s = b; s < e; ++s) {
      q_[s] += dt * v_[s];  // eq. (1), zero-order hold
      travelled_[s] += static_cast<float>(v_[s].norm() * dt);
      mx = std::max(mx, travelled_[s]);
    }
    chunk_max[c] = mx;
  });
  const float mx = *std::max_element(chunk_max.begin(), chunk_max.end());
  // Two robots closing in on each other: their distance shrinks by at most
  // twice the longest path. A 1% margin covers float rounding.
  if (2.0 * static_cast<double>(mx) >= 0.99 * skin_) need_rebuild_ = true;
}

RobotCommand SwarmEngine::command(std::size_t i) const noexcept {
  const std::size_t s = slot_of_[i];
  return RobotCommand{v_[s], a1_[s], a2_[s], mods_[s].phi, mods_[s].lambda, mods_[s].rho,
                      static_cast<control::ModulationState>(state_[s])};
}

double SwarmEngine::mean_list_length() const noexcept {
  std::size_t total = 0;
  for (const auto& l : chunk_lists_) total += l.size();
  return q_.empty() ? 0.0 : static_cast<double>(total) / static_cast<double>(q_.size());
}

std::size_t SwarmEngine::memory_bytes() const noexcept {
  std::size_t b = ids_.capacity() * sizeof(int) + param_table_.capacity() * sizeof(control::RobotParams);
  b += (q_.capacity() + v_.capacity() + t_.capacity()) * sizeof(Vec3);
  b += (a1_.capacity() + a2_.capacity()) * sizeof(double) + mods_.capacity() * sizeof(Mods);
  b += state_.capacity() + (orig_.capacity() + pidx_.capacity() + slot_of_.capacity()) * sizeof(std::uint32_t);
  b += travelled_.capacity() * sizeof(float) + (nb_begin_.capacity() + nb_count_.capacity()) * sizeof(std::uint32_t);
  b += sort_.capacity() * sizeof(sort_[0]) + cell_key_.capacity() * sizeof(std::uint64_t) +
       cell_start_.capacity() * sizeof(std::uint32_t);
  for (const auto& l : chunk_lists_) b += l.capacity() * sizeof(std::uint32_t);
  return b;
}

}  // namespace perimeter::sim
