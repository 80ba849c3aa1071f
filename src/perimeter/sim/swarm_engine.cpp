// SPDX-License-Identifier: MIT
#include "perimeter/sim/swarm_engine.hpp"

#include "perimeter/core/error.hpp"
#include "perimeter/core/spatial_hash.hpp"
#include "perimeter/sim/batch_kernel.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <string>

namespace perimeter::sim {

namespace {

constexpr std::int64_t kCellBias = std::int64_t{1} << 20;  // 21 bits per axis
constexpr std::int64_t kCellMax = (std::int64_t{1} << 21) - 1;

// Cells of the robot layout: spatial::cell_coord (core/spatial_hash.hpp)
// clamped to 21 bits per axis, so any double (+-inf, NaN included) maps to a
// cell in [0, kCellMax]; far-away robots share boundary cells, which costs
// only time.
std::int64_t cell_coord(double v, double inv_h) noexcept {
  return spatial::cell_coord(v, inv_h, -kCellBias, kCellMax - kCellBias) + kCellBias;
}

std::uint64_t cell_key(std::int64_t ix, std::int64_t iy, std::int64_t iz) noexcept {
  return (static_cast<std::uint64_t>(iz) << 42) | (static_cast<std::uint64_t>(iy) << 21) |
         static_cast<std::uint64_t>(ix);
}

constexpr std::uint32_t kVisited = 0x80000000u;

// First index in [from, keys.size()) with keys[index] >= lo, given that the
// answer is at or after `from` (a cursor that only moves forward): a
// galloping search, steps of 1, 2, 4, ... from the cursor and then a binary
// search within the last step, so the cost is logarithmic in how far the
// cursor moves, not in the array's size, and the probes stay near the
// cursor in memory.
std::size_t advance_cursor(const std::vector<std::uint64_t>& keys, std::size_t from, std::uint64_t lo) noexcept {
  const std::size_t n = keys.size();
  if (from == n || keys[from] >= lo) return from;
  // Invariant: keys[from] < lo.
  std::size_t step = 1;
  for (;;) {
    const std::size_t probe = from + step;
    if (probe >= n || keys[probe] >= lo) {
      const auto b = keys.begin();
      return static_cast<std::size_t>(
          std::lower_bound(b + static_cast<std::ptrdiff_t>(from + 1), b + static_cast<std::ptrdiff_t>(std::min(probe, n)), lo) - b);
    }
    from = probe;
    step *= 2;
  }
}

}  // namespace

SwarmEngine::SwarmEngine(control::Controller controller, const std::vector<RobotSpec>& robots,
                         const EngineOptions& options)
    : controller_(std::move(controller)),
      chunk_(options.chunk > 0 ? options.chunk : EngineOptions::auto_chunk(robots.size())),
      vectorised_(options.vectorised) {
  const std::size_t n = robots.size();
  // Slots are 32-bit, and the kernel's list entries keep bit 31 for Def. 6
  // (batch::kLowerId); scenarios allow 10^7 robots.
  if (n >= batch::kLowerId) throw InputError("team: at most 2147483647 robots per engine, got " + std::to_string(n));
  // A team of one chunk runs on the caller (parallel_for would anyway):
  // no worker threads to start and stop (capacity and check build many
  // small engines).
  pool_ = std::make_unique<ThreadPool>(n <= chunk_ ? 1u : options.threads);
  if (options.full_outputs) full_.resize(n);
  sid_.resize(n);
  rec_.assign(n, Record{Vec3::Zero(), 0.0, 0.0, Vec3::Zero()});
  pos_.resize(n);
  v_.assign(n, Vec3::Zero());
  g_.assign(n, Grads{0.0, 0.0, 0.0, 0.0});
  mods_.assign(n, Mods{1.0, 1.0, 1.0});
  state_.assign(n, 0);
  orig_.resize(n);
  pidx_.resize(n);
  travelled_.assign(n, 0.0f);
  if (vectorised_) travelled_next_.assign(n, 0.0f);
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
    sid_[i] = robots[i].id;
    rec_[i].q = robots[i].position;
    pos_[i] = robots[i].position;
    orig_[i] = static_cast<std::uint32_t>(i);
    pidx_[i] = it->second;
    slot_of_[i] = static_cast<std::uint32_t>(i);
    base = std::max({base, p.sensing_radius, p.radius + r_max_});
  }
  base = std::max(base, 1e-6);
  base_radius_ = base;
  skin_ = options.skin > 0.0 ? options.skin : EngineOptions::kWideSkin * base;
  narrow_on_growth_ = options.skin <= 0.0 && n < EngineOptions::kCachedTeam;
  results_.resize(ThreadPool::chunk_count(n, chunk_));
  // As control::Controller forms them (compute_with).
  const control::TeamParams& tp = controller_.team();
  constants_.sigma = controller_.curve().sigma();
  constants_.d0 = 2.0 * tp.augmented_radius;
  constants_.d1 = constants_.d0 + tp.epsilon;
  constants_.d0_sq = constants_.d0 * constants_.d0;
  constants_.d1_sq = constants_.d1 * constants_.d1;
  constants_.tol = tp.priority_tolerance;
  constants_.v_max = tp.v_max;
  constants_.saturation = static_cast<int>(tp.saturation);
  constants_.one_radius = param_table_.empty() ? 0.0 : param_table_.front().radius;
  for (const control::RobotParams& p : param_table_) {
    if (p.radius != constants_.one_radius) constants_.one_radius = std::numeric_limits<double>::quiet_NaN();
  }
  chunk_lists_.resize(results_.size());
  if (vectorised_) {
    lane_entries_.resize(results_.size());
    lane_batches_.resize(results_.size());
  }
}

curve::CurveSample SwarmEngine::sample(std::size_t s) const noexcept {
  // The same vectors Curve::evaluate builds, hence the same tangent bits.
  curve::CurveSample cs;
  cs.alpha1 = rec_[s].a1;
  cs.alpha2 = rec_[s].a2;
  cs.grad_alpha1 = Vec3(g_[s].a1x, g_[s].a1y, 0.0);
  cs.grad_alpha2 = Vec3(g_[s].a2x, g_[s].a2y, controller_.curve().sigma());
  cs.tangent = rec_[s].t;  // grad alpha1 x grad alpha2, stored by pass 1 (pass1_store)
  return cs;
}

// Slots sorted by (cell key, original index): a function of the positions
// only, not of the previous order or the thread count. Between rebuilds few
// robots change cell, and the others keep their relative order: the movers
// are sorted alone and merged in (linear), the first build sorts everything.
void SwarmEngine::order_by_cell() {
  const std::size_t n = rec_.size();
  const double inv_h = 1.0 / list_radius();
  new_key_.resize(n);
  pool_->parallel_for(n, chunk_, [&](std::size_t, std::size_t b, std::size_t e) {
    for (std::size_t s = b; s < e; ++s) {
      const Vec3& p = pos_[s];
      new_key_[s] = cell_key(cell_coord(p.x(), inv_h), cell_coord(p.y(), inv_h), cell_coord(p.z(), inv_h));
    }
  });
  const bool first = key_.size() != n;
  moved_.clear();
  for (std::size_t s = 0; s < n; ++s) {
    if (first || new_key_[s] != key_[s]) moved_.push_back(Moved{new_key_[s], orig_[s], static_cast<std::uint32_t>(s)});
  }
  const auto less = [](const Moved& x, const Moved& y) { return x.key != y.key ? x.key < y.key : x.orig < y.orig; };
  std::sort(moved_.begin(), moved_.end(), less);
  // Merge the kept slots (already in (key, orig) order) with the movers.
  // new_to_old is nb_begin_'s storage (rewritten by the list build after
  // the permutation): no extra 4 bytes per robot.
  std::vector<std::uint32_t>& new_to_old = nb_begin_;
  new_to_old.resize(n);
  key_.resize(n);
  std::size_t s = 0, m = 0, out = 0;
  const auto kept = [&](std::size_t slot) { return !first && new_key_[slot] == key_[slot]; };
  // key_ still holds the old keys here (kept() reads them); it takes the new
  // ones, in the new order, after the merge.
  while (out < n) {
    while (s < n && !kept(s)) ++s;
    const bool take_kept =
        s < n && (m == moved_.size() || new_key_[s] < moved_[m].key ||
                  (new_key_[s] == moved_[m].key && orig_[s] < moved_[m].orig));
    new_to_old[out++] = take_kept ? static_cast<std::uint32_t>(s++) : moved_[m++].slot;
  }
  for (std::size_t k = 0; k < n; ++k) key_[k] = new_key_[new_to_old[k]];
  std::vector<std::uint64_t>().swap(new_key_);  // transient: rebuilds are rare
  if (first) {  // later rebuilds move few robots: do not keep n entries
    moved_.clear();
    moved_.shrink_to_fit();
  }
}

// Apply new_to_old (new slot k takes old slot new_to_old[k]) to the state
// that survives a step: positions, original indices, parameter indices, ids.
// Cycle by cycle, in place; commands, curve values and lists are all
// recomputed after a rebuild, so they need not move.
void SwarmEngine::permute_in_place() {
  const std::size_t n = rec_.size();
  std::vector<std::uint32_t>& new_to_old = nb_begin_;  // see order_by_cell()
  for (std::size_t start = 0; start < n; ++start) {
    if (new_to_old[start] & kVisited) continue;
    const Vec3 q0 = pos_[start];
    const std::uint32_t o0 = orig_[start], p0 = pidx_[start];
    const int id0 = sid_[start];
    std::size_t j = start;
    for (;;) {
      const std::size_t k = new_to_old[j];
      new_to_old[j] |= kVisited;
      if (k == start) {
        pos_[j] = q0;
        orig_[j] = o0;
        pidx_[j] = p0;
        sid_[j] = id0;
        break;
      }
      pos_[j] = pos_[k];
      orig_[j] = orig_[k];
      pidx_[j] = pidx_[k];
      sid_[j] = sid_[k];
      j = k;
    }
  }
  for (std::size_t s = 0; s < n; ++s) slot_of_[orig_[s]] = static_cast<std::uint32_t>(s);
}

void SwarmEngine::rebuild() {
  const std::size_t n = rec_.size();
  // 1. Spatial order.
  order_by_cell();
  permute_in_place();
  // 2. Occupied cells in key order, with their first slot.
  cell_key_.clear();
  cell_start_.clear();
  for (std::size_t s = 0; s < n; ++s) {
    if (cell_key_.empty() || cell_key_.back() != key_[s]) {
      cell_key_.push_back(key_[s]);
      cell_start_.push_back(static_cast<std::uint32_t>(s));
    }
  }
  cell_start_.push_back(static_cast<std::uint32_t>(n));
  // 3. Verlet lists, chunk by chunk: candidates in the 27 cells around the
  //    robot's cell (9 runs of 3 consecutive keys), kept within list_radius,
  //    sorted by original index. Slots run in key order, so each run's first
  //    cell only moves forward: one cursor per run.
  const double r2 = list_radius() * list_radius();
  const double narrow = base_radius_ * (1.0 + EngineOptions::kNarrowSkin);
  const double r2_narrow = narrow * narrow;
  chunk_pairs_.assign(2 * chunk_lists_.size(), 0);
  const std::size_t lanes = vectorised_ ? batch::lanes() : 0;
  nb_begin_.resize(n);
  nb_count_.resize(n);
  pool_->parallel_for(n, chunk_, [&](std::size_t c, std::size_t b, std::size_t e) {
    std::vector<std::uint32_t>& out = chunk_lists_[c];
    out.clear();
    // Candidates as (original index << 32 | slot): sorting the words sorts
    // by original index (unique), with no indirection in the compares.
    std::vector<std::uint64_t> cand;
    // cursor[row] is valid only when have[row]: a row outside the grid (a
    // robot in a boundary cell) is skipped and leaves its cursor unset, and
    // the next robot of the chunk must then start that row afresh.
    std::size_t cursor[9] = {};
    bool have[9] = {};
    // The slots of each row's (up to) three cells: consecutive keys, hence
    // one contiguous range of slots, the same for every robot of a cell.
    std::uint32_t run_begin[9] = {}, run_end[9] = {};
    for (std::size_t s = b; s < e; ++s) {
      const std::uint64_t key = key_[s];
      if (s == b || key != key_[s - 1]) {  // a new cell: its 9 runs
        const auto ix = static_cast<std::int64_t>(key & 0x1FFFFF);
        const auto iy = static_cast<std::int64_t>((key >> 21) & 0x1FFFFF);
        const auto iz = static_cast<std::int64_t>(key >> 42);
        int row = 0;
        for (std::int64_t dz = -1; dz <= 1; ++dz) {
          for (std::int64_t dy = -1; dy <= 1; ++dy, ++row) {
            const std::int64_t y = iy + dy, z = iz + dz;
            run_begin[row] = run_end[row] = 0;
            if (y < 0 || y > kCellMax || z < 0 || z > kCellMax) {
              have[row] = false;
              continue;
            }
            const std::uint64_t lo = cell_key(std::max<std::int64_t>(ix - 1, 0), y, z);
            const std::uint64_t hi = cell_key(std::min<std::int64_t>(ix + 1, kCellMax), y, z);
            std::size_t& cur = cursor[row];
            // lo is non-decreasing in the slot's key; restart the cursor when
            // it is not, after a skipped row, or at the chunk's first robot.
            if (!have[row] || (cur > 0 && cell_key_[cur - 1] >= lo)) {
              cur = static_cast<std::size_t>(std::lower_bound(cell_key_.begin(), cell_key_.end(), lo) - cell_key_.begin());
            } else {
              cur = advance_cursor(cell_key_, cur, lo);
            }
            have[row] = true;
            std::size_t last = cur;
            while (last < cell_key_.size() && cell_key_[last] <= hi) ++last;
            run_begin[row] = cell_start_[cur];  // cell_start_ has one entry past the last cell
            run_end[row] = cell_start_[last];
          }
        }
        std::size_t runs = 0;
        for (int r = 0; r < 9; ++r) runs += run_end[r] - run_begin[r];
        if (cand.size() < runs) cand.resize(runs);
      }
      // Every robot of the 9 runs is written; the count moves on for those
      // within list_radius (no branch on the distance: a coin flip here).
      const Vec3 q = pos_[s];
      std::size_t m = 0, m_narrow = 0;
      for (int row = 0; row < 9; ++row) {
        for (std::uint32_t j = run_begin[row]; j < run_end[row]; ++j) {
          cand[m] = (static_cast<std::uint64_t>(orig_[j]) << 32) | j;
          const double d2 = (q - pos_[j]).squaredNorm();
          m += static_cast<std::size_t>((d2 <= r2) & (j != s));
          m_narrow += static_cast<std::size_t>((d2 <= r2_narrow) & (j != s));
        }
      }
      chunk_pairs_[2 * c] += m;
      chunk_pairs_[2 * c + 1] += m_narrow;
      // A robot that has left the team is in no list and has none (`failures:` leave).
      if (failures_.any_gone()) {
        if (failures_.gone(orig_[s])) {
          m = 0;
        } else {
          m = static_cast<std::size_t>(
              std::remove_if(cand.begin(), cand.begin() + static_cast<std::ptrdiff_t>(m),
                             [&](std::uint64_t w) { return failures_.gone(static_cast<std::uint32_t>(w >> 32)); }) -
              cand.begin());
        }
      }
      // The order of eq. (5)'s products: increasing original index.
      const auto first = cand.begin(), stop = cand.begin() + static_cast<std::ptrdiff_t>(m);
      std::sort(first, stop);
      nb_begin_[s] = static_cast<std::uint32_t>(out.size());
      nb_count_[s] = static_cast<std::uint32_t>(m);
      for (auto it = first; it < stop; ++it) out.push_back(static_cast<std::uint32_t>(*it));
    }
    static_assert(sizeof(int) == sizeof(std::int32_t));
    if (vectorised_) {
      batch::lane_lists(b, e, lanes, out.data(), nb_begin_.data(), nb_count_.data(),
                        reinterpret_cast<const std::int32_t*>(sid_.data()), lane_entries_[c], lane_batches_[c]);
    }
  });
  lane_width_ = lanes;
  // The skin (EngineOptions::skin): a team in cache whose lists grow with
  // the wide skin takes the narrow one from the next rebuild on. These lists
  // hold every pair within the wider radius, so they stay valid until then
  // (the narrower skin only rebuilds sooner). Integer counts: the same
  // choice on any thread count.
  if (narrow_on_growth_) {
    std::uint64_t entries = 0, within_narrow = 0;
    for (std::size_t c = 0; c < chunk_lists_.size(); ++c) {
      entries += chunk_pairs_[2 * c];
      within_narrow += chunk_pairs_[2 * c + 1];
    }
    if (static_cast<double>(entries) > EngineOptions::kSkinGrowth * static_cast<double>(within_narrow)) {
      skin_ = EngineOptions::kNarrowSkin * base_radius_;
      narrow_on_growth_ = false;
    }
  }
  std::fill(travelled_.begin(), travelled_.end(), 0.0f);
  need_rebuild_ = false;
  ++rebuilds_;
}

metrics::StepMetrics SwarmEngine::compute_commands(double t, std::vector<metrics::RobotPair>& touching) {
  const std::size_t n = rec_.size();
  // Failures first: a robot that leaves at this step leaves every list now.
  if (failures_.active() && failures_.update(t) && failures_.any_gone()) need_rebuild_ = true;
  // The kernel's lane-major lists are for the target's width (a target
  // forced since the last rebuild: build them again; the order is a function
  // of the positions only, so the bits do not change).
  if (vectorised_ && lane_width_ != batch::lanes()) need_rebuild_ = true;
  // Called again without an advance(): the positions are still the
  // snapshot's (pos_ may hold a fused advance's).
  if (!advanced_) {
    for (std::size_t s = 0; s < n; ++s) pos_[s] = rec_[s].q;
    advanced_ = true;
  }
  if (need_rebuild_) rebuild();
  const curve::Curve& curve = controller_.curve();
  // Pass 1: what every neighbour derives about robot j (READING-NOTES.md).
  // Batches of PlanarFunction::kBatch robots, one virtual call per function
  // and batch; the values are Curve::evaluate's (the same expressions).
  pool_->parallel_for(n, chunk_, [&](std::size_t, std::size_t b, std::size_t e) {
    constexpr std::size_t kB = curve::PlanarFunction::kBatch;
    double x[kB], y[kB], v1[kB], d1x[kB], d1y[kB], vp[kB], dpx[kB], dpy[kB];
    const double sigma = curve.sigma();
    for (std::size_t s0 = b; s0 < e; s0 += kB) {
      const std::size_t m = std::min(kB, e - s0);
      double* rec = rec_[s0].q.data();
      const double* pos = pos_[s0].data();
      batch::pass1_positions(pos, m, x, y);
      curve.alpha1().eval_grad_batch(m, x, y, v1, d1x, d1y);
      curve.phi().eval_grad_batch(m, x, y, vp, dpx, dpy);
      // alpha2 = sigma z - Phi (eq. (2)), the gradients, the tangent (eq. (4)).
      batch::pass1_store(pos, rec, &g_[s0].a1x, m, sigma, v1, d1x, d1y, vp, dpx, dpy);
    }
  });
  // Even spacing: every robot's phase, the messages of the last step, its
  // ring and speed (serial, index order: the same bits on any thread count).
  if (ring_.active()) {
    ring_.update(
        t, [&](std::size_t i) -> const Vec3& { return rec_[slot_of_[i]].q; },
        [&](std::size_t i) { return !failures_.failed(i); });
  }
  // The sensing layer's record of this step (by original index).
  const bool sensing = sensor_.active();
  if (sensing) sensor_.record([&](std::size_t i) -> const Vec3& { return rec_[slot_of_[i]].q; });
  // Pass 2: every command from the same snapshot, and the metrics per chunk.
  // The exact loop is compiled for each of (spacing, failures) on or off, so
  // that the paper's run (both off) has no per-robot test of either and its
  // kappa_i is the constant 1 (the controller's paper branch, folded).
  const bool spacing = ring_.active(), failing = failures_.active();
  last_vectorised_ = !sensing && !spacing && !failing && vectorised_ && full_.empty();
  // From here on the positions are rec_'s (pos_ may take the next ones).
  advanced_ = false;
  fused_ = last_vectorised_ && dt_hint_ > 0.0;
  pool_->parallel_for(n, chunk_, [&](std::size_t c, std::size_t b, std::size_t e) {
    if (sensing) {  // through the sensing layer; the exact loop stays as it was
      sensed_chunk(c, b, e);
    } else if (spacing) {
      failing ? exact_chunk<true, true>(c, b, e) : exact_chunk<true, false>(c, b, e);
    } else if (failing) {
      exact_chunk<false, true>(c, b, e);
    } else if (last_vectorised_) {  // the paper's run
      batch_chunk(c, b, e);
    } else {
      exact_chunk<false, false>(c, b, e);
    }
  });
  metrics::TeamAccumulator m;
  std::size_t bad = SIZE_MAX;
  for (const ChunkResult& r : results_) {  // chunk order: the same bits on any thread count
    m.combine(r.team);
    bad = std::min(bad, r.first_bad);
    touching.insert(touching.end(), r.touching.begin(), r.touching.end());
  }
  first_bad_ = bad == SIZE_MAX ? std::nullopt : std::optional<std::size_t>(bad);
  if (!failures_.any_gone()) {
    if (!std::isfinite(m.min_distance) && n >= 2 && n <= metrics::kAllPairsFallbackMax) {
      pair_scratch_.resize(n);
      for (std::size_t s = 0; s < n; ++s) pair_scratch_[s] = rec_[s].q;
      metrics::add_all_pairs_if_none(m, pair_scratch_, [&](std::size_t s) { return param_table_[pidx_[s]].radius; });
    }
  } else if (!std::isfinite(m.min_distance) && n <= metrics::kAllPairsFallbackMax) {
    // The same fallback among the robots still in the team.
    for (std::size_t a = 0; a < n; ++a) {
      if (failures_.gone(orig_[a])) continue;
      for (std::size_t b = a + 1; b < n; ++b) {
        if (failures_.gone(orig_[b])) continue;
        m.add_pair((rec_[a].q - rec_[b].q).norm(), param_table_[pidx_[a]].radius, param_table_[pidx_[b]].radius);
      }
    }
  }
  return m.step(t);
}

// Pass 2 of one chunk, the exact path: every command from the snapshot of
// pass 1 and the chunk's share of the team figures. kSpacing: the robot's
// speed factor kappa_i from the spacing ring (docs/spacing.md), else 1 (the
// paper's command, bit for bit); kFailing: robots of `failures:` hold.
template <bool kSpacing, bool kFailing>
void SwarmEngine::exact_chunk(std::size_t c, std::size_t b, std::size_t e) {
  ChunkResult& r = results_[c];
  r.touching.clear();
  // The reductions live in a local, hence in registers (the stores to v_,
  // mods_ and state_ below could alias a ChunkResult field and would force
  // every partial sum through memory); the order of the additions is the
  // slot order.
  metrics::TeamAccumulator team;
  std::size_t first_bad = SIZE_MAX;
  control::ControlOutput out;
  // The controller's per-neighbour reports: their distances serve the
  // metrics below, so each pair's distance is computed once per robot.
  // Kept per chunk across steps (no allocation once the longest list fits);
  // moved into a local for the loop, so that its data pointer can stay in
  // a register (the stores to v_, mods_, state_ could alias r.reports).
  std::vector<control::NeighbourReport> reports = std::move(r.reports);
  const std::uint32_t* lists = chunk_lists_[c].data();
  for (std::size_t s = b; s < e; ++s) {
    const std::uint32_t* list = lists + nb_begin_[s];
    const std::size_t count = nb_count_[s];
    const control::RobotParams& p = param_table_[pidx_[s]];
    const curve::CurveSample own = sample(s);  // pass 1's values, not a second evaluation
    if (reports.size() < count) reports.resize(count);
    // kappa_i (docs/spacing.md); 1 without spacing: the paper's field, bit for bit.
    const double kappa =
        kSpacing ? control::speed_factor(ring_.speed(orig_[s]), own.tangent.norm(), controller_.team()) : 1.0;
    controller_.compute_with(
        rec_[s].q, own, sid_[s], p, count, [&](std::size_t k) -> const Vec3& { return rec_[list[k]].q; },
        [&](std::size_t k) {
          const std::uint32_t j = list[k];
          const Record& nb = rec_[j];
          return control::NeighbourSample{nb.q, nb.a1, nb.a2, nb.t, sid_[j]};
        },
        out, std::span<control::NeighbourReport>(reports.data(), count), kappa);
    double V = metrics::lyapunov_V(own.alpha1, own.alpha2);
    if (kFailing && failures_.failed(orig_[s])) {  // `failures:` the robot holds its position
      out.v = Vec3::Zero();
      out.speed = 0.0;
      if (failures_.gone(orig_[s])) V = 0.0;  // left: in no team figure
    }
    v_[s] = out.v;
    if (!full_.empty()) full_[orig_[s]] = out;  // EngineOptions::full_outputs
    mods_[s] = Mods{out.phi, out.lambda, out.rho};
    state_[s] = static_cast<std::uint8_t>(out.state);
    team.add_robot(V, out.speed);  // eq. (6); |v_s|
    if (!out.finite() || !rec_[s].q.allFinite()) first_bad = std::min<std::size_t>(first_bad, orig_[s]);
    // Pairs once (lists are symmetric: one radius for the whole team).
    for (std::size_t k = 0; k < count; ++k) {
      const std::uint32_t j = list[k];
      if (orig_[j] < orig_[s]) continue;
      // |q_s - q_j|, as the controller computed it
      team.add_pair(orig_[s], orig_[j], reports[k].distance, p.radius, param_table_[pidx_[j]].radius, r.touching);
    }
  }
  r.team = team;
  r.first_bad = first_bad;
  r.reports = std::move(reports);
}

// Pass 2 of one chunk through the vectorised kernel (the paper's run: no
// spacing, failures, sensing or full outputs), then the chunk's share of
// the team figures in slot order, as exact_chunk adds them.
void SwarmEngine::batch_chunk(std::size_t c, std::size_t b, std::size_t e) {
  ChunkResult& r = results_[c];
  r.touching.clear();
  const std::vector<std::uint32_t>& lists = chunk_lists_[c];
  // The kernel's per-robot results, read right below: scratch per thread,
  // not per chunk (a chunk's worth, kept across steps).
  thread_local BatchScratch scratch;
  BatchScratch& r_s = scratch;
  const bool one_radius = !std::isnan(constants_.one_radius);
  r_s.bad.resize(e - b);
  if (one_radius) {  // the kernel's own pair figures: no distance per list entry
    r_s.touch.resize(e - b);
  } else {
    r_s.distance.resize(lists.size() + 1);
  }
  static_assert(sizeof(Vec3) == 3 * sizeof(double) && sizeof(Mods) == 3 * sizeof(double) &&
                sizeof(Grads) == 4 * sizeof(double) && sizeof(control::RobotParams) == 2 * sizeof(double));
  static_assert(sizeof(int) == sizeof(std::int32_t));
  batch::Team team_in;
  team_in.rec = rec_.data()->q.data();
  team_in.g = &g_.data()->a1x;
  team_in.pidx = pidx_.data();
  team_in.params = &param_table_.data()->radius;
  team_in.nb_begin = nb_begin_.data();
  team_in.nb_count = nb_count_.data();
  team_in.one_kind = param_table_.size() == 1;
  batch::Chunk chunk;
  chunk.begin = b;
  chunk.end = e;
  chunk.list_size = lists.size();
  chunk.lane_entries = lane_entries_[c].data();
  chunk.lane_batches = lane_batches_[c].data();
  chunk.v = v_.data()->data();
  chunk.mods = &mods_.data()->phi;
  chunk.state = state_.data();
  chunk.bad = r_s.bad.data();
  chunk.distance = one_radius ? nullptr : r_s.distance.data();
  chunk.touch = r_s.touch.data();
  chunk.prefetch = rec_.size() >= EngineOptions::kCachedTeam;
  if (fused_) {  // advance(dt_hint_) in the same pass
    chunk.next_q = pos_.data()->data();
    chunk.travelled = travelled_.data();
    chunk.next_travelled = travelled_next_.data();
    chunk.travelled_max = &r.travelled;
    chunk.dt = dt_hint_;
  }
  batch::ChunkFigures fig;
  chunk.figures = &fig;
  batch::compute_chunk(team_in, constants_, chunk);

  // The kernel's sums are add_robot's, in slot order.
  metrics::TeamAccumulator team;
  team.W = fig.W;
  team.max_V = fig.max_V;
  team.sum_speed = fig.sum_speed;
  std::size_t first_bad = SIZE_MAX;
  if (fig.any_bad) {  // rare
    for (std::size_t s = b; s < e; ++s) {
      if (r_s.bad[s - b]) first_bad = std::min<std::size_t>(first_bad, orig_[s]);
    }
  }
  r.first_bad = first_bad;
  const double* dist = r_s.distance.data();
  constexpr double inf = std::numeric_limits<double>::infinity();
  if (one_radius) {
    // One body radius r: every pair is in both robots' lists with the same
    // Delta_ij bits (q_i - q_j = -(q_j - q_i) exactly), so the smallest
    // distance over the lists is the smallest over the pairs, and since
    // x -> (x - r) - r is non-decreasing in IEEE arithmetic the smallest
    // clearance is (min Delta - r) - r: exact_chunk's bits at the team level.
    const double r_one = constants_.one_radius;
    team.min_distance = fig.min_distance;
    team.min_clearance = fig.min_distance - r_one - r_one;
    if (fig.any_touch) {  // rare: the touching pairs in list order, each once
      for (std::size_t s = b; s < e; ++s) {
        if (!r_s.touch[s - b]) continue;
        const std::uint32_t i = orig_[s];
        const std::uint32_t* list = lists.data() + nb_begin_[s];
        for (std::size_t k = 0; k < nb_count_[s]; ++k) {
          const std::uint32_t j = list[k];
          // |q_s - q_j|: the kernel's Delta_ij, the same expression
          if (orig_[j] > i && (rec_[s].q - rec_[j].q).norm() - r_one - r_one <= 0.0) r.touching.emplace_back(i, orig_[j]);
        }
      }
    }
    r.team = team;
    return;
  }
  for (std::size_t s = b; s < e; ++s) {
    const std::uint32_t i = orig_[s];
    // Each pair once, from the robot with the lower original index (as
    // exact_chunk adds it: the same clearance bits), without a branch per
    // entry: which of the two comes first is a coin flip.
    const std::uint32_t* list = lists.data() + nb_begin_[s];
    const double* d = dist + nb_begin_[s];
    const std::size_t count = nb_count_[s];
    const double r_i = param_table_[pidx_[s]].radius;
    double min_d = team.min_distance, min_c = team.min_clearance;
    bool touch = false;
    for (std::size_t k = 0; k < count; ++k) {
      const std::uint32_t j = list[k];
      const bool first = orig_[j] > i;
      const double clearance = d[k] - r_i - param_table_[pidx_[j]].radius;
      min_d = std::min(min_d, control::select(first, d[k], inf));
      min_c = std::min(min_c, control::select(first, clearance, inf));
      touch |= first & (clearance <= 0.0);  // metrics::TeamAccumulator::add_pair's touching()
    }
    team.min_distance = min_d;
    team.min_clearance = min_c;
    if (touch) {  // rare: the touching pairs in list order
      for (std::size_t k = 0; k < count; ++k) {
        const std::uint32_t j = list[k];
        if (orig_[j] > i && d[k] - r_i - param_table_[pidx_[j]].radius <= 0.0) r.touching.emplace_back(i, orig_[j]);
      }
    }
  }
  r.team = team;
}

// Pass 2 of one chunk with an active sensing layer: the exact loop of
// compute_commands() with the controller handed what the layer detects
// (curve values at the reported positions) and the team's figures kept on
// the true distances. A copy of that loop rather than a branch inside it:
// sharing the loop took +1.5 % instructions per robot-step on the exact
// path (callgrind, swarm_1e4_cloud), whose locals then left registers.
void SwarmEngine::sensed_chunk(std::size_t c, std::size_t b, std::size_t e) {
  ChunkResult& r = results_[c];
  r.touching.clear();
  metrics::TeamAccumulator team;
  std::size_t first_bad = SIZE_MAX;
  control::ControlOutput out;
  const std::uint32_t* lists = chunk_lists_[c].data();
  for (std::size_t s = b; s < e; ++s) {
    const std::uint32_t* list = lists + nb_begin_[s];
    const std::size_t count = nb_count_[s];
    const std::uint32_t i = orig_[s];
    const control::RobotParams& p = param_table_[pidx_[s]];
    const curve::CurveSample own = sample(s);
    sensor_.detect(i, rec_[s].q, p.sensing_radius, count,
                   [&](std::size_t k) { return std::pair<std::uint32_t, const Vec3&>(orig_[list[k]], rec_[list[k]].q); });
    r.sensed.clear();
    for (const sensing::Detection& d : sensor_.detections(i)) {
      r.sensed.push_back(controller_.sample(d.position, sid_[slot_of_[d.index]]));
    }
    const double kappa = ring_.active()
                             ? control::speed_factor(ring_.speed(i), own.tangent.norm(), controller_.team())
                             : 1.0;  // docs/spacing.md
    controller_.compute(rec_[s].q, own, sid_[s], p, r.sensed, out, {}, kappa);
    double V = metrics::lyapunov_V(own.alpha1, own.alpha2);
    if (failures_.failed(i)) {  // `failures:` the robot holds its position
      out.v = Vec3::Zero();
      out.speed = 0.0;
      if (failures_.gone(i)) V = 0.0;
    }
    v_[s] = out.v;
    mods_[s] = Mods{out.phi, out.lambda, out.rho};
    state_[s] = static_cast<std::uint8_t>(out.state);
    team.add_robot(V, out.speed);  // eq. (6); |v_s|
    if (!out.finite() || !rec_[s].q.allFinite()) first_bad = std::min<std::size_t>(first_bad, i);
    for (std::size_t k = 0; k < count; ++k) {  // the true Delta_ij, the controller's expression
      const std::uint32_t j = list[k];
      if (orig_[j] < i) continue;
      team.add_pair(i, orig_[j], (rec_[s].q - rec_[j].q).norm(), p.radius, param_table_[pidx_[j]].radius, r.touching);
    }
  }
  r.team = team;
  r.first_bad = first_bad;
}

void SwarmEngine::advance(double dt) {
  const std::size_t n = rec_.size();
  last_fused_ = fused_ && !advanced_ && dt == dt_hint_;
  if (last_fused_) {  // pass 2 did it (batch::Chunk::next_q)
    travelled_.swap(travelled_next_);
  } else {
    // From the snapshot, or from pos_ when already advanced (twice in a row).
    const bool from_pos = advanced_;
    pool_->parallel_for(n, chunk_, [&](std::size_t c, std::size_t b, std::size_t e) {
      float mx = 0.0f;
      for (std::size_t s = b; s < e; ++s) {
        pos_[s] = (from_pos ? pos_[s] : rec_[s].q) + dt * v_[s];  // eq. (1), zero-order hold
        travelled_[s] += static_cast<float>(v_[s].norm() * dt);
        mx = std::max(mx, travelled_[s]);
      }
      results_[c].travelled = mx;
    });
  }
  advanced_ = true;
  fused_ = false;
  dt_hint_ = dt;
  float mx = 0.0f;
  for (const ChunkResult& r : results_) mx = std::max(mx, r.travelled);
  // Two robots closing in on each other: their distance shrinks by at most
  // twice the longest path. A 1% margin covers float rounding.
  if (2.0 * static_cast<double>(mx) >= 0.99 * skin_) need_rebuild_ = true;
}

RobotCommand SwarmEngine::command(std::size_t i) const noexcept {
  const std::size_t s = slot_of_[i];
  return RobotCommand{v_[s], rec_[s].a1, rec_[s].a2, mods_[s].phi, mods_[s].lambda, mods_[s].rho,
                      static_cast<control::ModulationState>(state_[s])};
}

SwarmView SwarmEngine::view() {
  const std::size_t n = size();
  view_robots_.resize(n);
  view_q_.resize(n);
  view_v_.resize(n);
  view_out_.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    view_robots_[i] = RobotSpec{id(i), position(i), params(i)};
    view_q_[i] = position(i);
    const RobotCommand c = command(i);
    view_v_[i] = c.v;
    control::ControlOutput& o = view_out_[i];
    o.v = c.v;
    o.alpha1 = c.alpha1;
    o.alpha2 = c.alpha2;
    o.phi = c.phi;
    o.lambda = c.lambda;
    o.rho = c.rho;
    o.state = c.state;
  }
  return SwarmView{view_robots_, view_q_, view_v_, view_out_};
}

double SwarmEngine::mean_list_length() const noexcept {
  std::size_t total = 0;
  for (const auto& l : chunk_lists_) total += l.size();
  return rec_.empty() ? 0.0 : static_cast<double>(total) / static_cast<double>(rec_.size());
}

std::size_t SwarmEngine::memory_bytes() const noexcept {
  std::size_t b = sid_.capacity() * sizeof(int) + param_table_.capacity() * sizeof(control::RobotParams);
  b += rec_.capacity() * sizeof(Record) + (pos_.capacity() + v_.capacity()) * sizeof(Vec3) + g_.capacity() * sizeof(Grads);
  b += pair_scratch_.capacity() * sizeof(Vec3);
  b += key_.capacity() * sizeof(std::uint64_t);
  b += moved_.capacity() * sizeof(Moved);
  b += mods_.capacity() * sizeof(Mods);
  b += state_.capacity() + (orig_.capacity() + pidx_.capacity() + slot_of_.capacity()) * sizeof(std::uint32_t);
  b += (travelled_.capacity() + travelled_next_.capacity()) * sizeof(float) + (nb_begin_.capacity() + nb_count_.capacity()) * sizeof(std::uint32_t);
  b += cell_key_.capacity() * sizeof(std::uint64_t) +
       cell_start_.capacity() * sizeof(std::uint32_t);
  for (const auto& l : chunk_lists_) b += l.capacity() * sizeof(std::uint32_t);
  for (const auto& l : lane_entries_) b += l.capacity() * sizeof(std::uint32_t);
  for (const auto& l : lane_batches_) b += l.capacity() * sizeof(std::uint32_t);
  for (const auto& r : results_) b += r.reports.capacity() * sizeof(control::NeighbourReport);
  b += full_.capacity() * sizeof(control::ControlOutput);
  return b;
}

}  // namespace perimeter::sim
