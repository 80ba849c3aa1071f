// SPDX-License-Identifier: MIT
#pragma once

// Pass 2 of the engine vectorised across robots (issue 19): each lane of a
// vector is one robot of a chunk; the lanes walk their Verlet lists together
// (a lane whose list is shorter is masked), and every case of Defs 1-6 and
// of the velocity limit is a vector select, so a dense crowd costs no
// mispredicted branch. Compiled for every x86 vector unit Highway knows
// (SSSE3, SSE4, AVX2, AVX-512) and dispatched at run time to the widest the
// CPU has. Only IEEE additions, multiplications, divisions and square roots
// (correctly rounded in every width, no fused multiply-add) in the scalar
// controller's order: every target gives the same bits (a NaN's sign
// aside: Highway's scalar fallback makes positive NaNs, x86 negative ones) as
// control::Controller::compute_with (tests: batch_kernel_test).

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

namespace perimeter::sim::batch {

/// The engine's snapshot, by slot (robots in cell order), as flat arrays.
struct Team {
  /// x, y, z, alpha1, alpha2, tx, ty, tz per slot (the tangent of eq. (4)
  /// as Curve::evaluate forms it), 8 doubles, 64-byte aligned.
  const double* rec = nullptr;
  const double* g = nullptr;              ///< d a1/dx, d a1/dy, -dPhi/dx, -dPhi/dy per slot
  const std::uint32_t* pidx = nullptr;    ///< parameter kind per slot
  const double* params = nullptr;         ///< radius, sensing radius per kind
  const std::uint32_t* nb_begin = nullptr;  ///< list start per slot (in its chunk's list array)
  const std::uint32_t* nb_count = nullptr;  ///< list length per slot
  /// Every robot has params[0]'s radii (R_i need not be looked up).
  bool one_kind = false;
};

/// A lane-major copy of a chunk's Verlet lists for the target's L lanes
/// (lane_lists): batch b of the chunk (slots begin + b L .. + L, lanes past
/// the chunk's end repeating its last slot) has kmax_b = its longest list,
/// and entry n of lane l at batches[2 b] + n L + l, so one list step of the
/// L lanes is one vector load, not a gather. An entry is the neighbour's
/// slot, with kLowerId set when the neighbour's id is lower than the lane's
/// own (Def. 6's tie break, fixed between rebuilds: no id gather); past a
/// lane's list, its own slot (masked). batches[2 b + 1] = kmax_b.
inline constexpr std::uint32_t kLowerId = 0x80000000u;
/// Appends chunk [begin, end)'s lane-major lists for `lanes` lanes to
/// `entries` and `batches` (both cleared first). lists + nb_begin[s] holds
/// slot s's nb_count[s] neighbours; ids by slot. Slots must be < 2^31.
void lane_lists(std::size_t begin, std::size_t end, std::size_t lanes, const std::uint32_t* lists,
                const std::uint32_t* nb_begin, const std::uint32_t* nb_count, const std::int32_t* ids,
                std::vector<std::uint32_t>& entries, std::vector<std::uint32_t>& batches);

/// The team's constants, computed as control::Controller computes them.
struct Constants {
  double sigma = 1.0;     ///< eq. (2)
  double d0 = 0.0;        ///< 2 r~
  double d1 = 0.0;        ///< 2 r~ + eps
  double d0_sq = 0.0;     ///< d0^2
  double d1_sq = 0.0;     ///< d1^2
  double tol = 0.0;       ///< Def. 6's tie band (TeamParams::priority_tolerance)
  double v_max = 0.0;     ///< Sec. 5.2
  int saturation = 0;     ///< control::Saturation as an integer
  /// The team's one body radius r when every robot has it (then the kernel
  /// also gives the chunk's smallest Delta_ij, ChunkFigures::min_distance,
  /// and whether each robot's body touches, Chunk::touch); NaN for a mixed team.
  double one_radius = 0.0;
};

/// A chunk's team figures, as metrics::TeamAccumulator adds them robot by
/// robot in slot order from its defaults: W = sum of V_i = alpha1^2 +
/// alpha2^2 (eq. (6)), max_V = std::max(max_V, V_i), sum_speed = sum of
/// |v_i|; min_distance = the smallest Delta_ij over the chunk's lists for a
/// one-radius team (+inf if none), +inf for mixed radii; whether any robot
/// is not finite (Chunk::bad) or touches (Chunk::touch, one radius).
struct ChunkFigures {
  double W = 0.0, max_V = 0.0, sum_speed = 0.0;
  double min_distance = 0.0;
  bool any_bad = false, any_touch = false;
};

/// One chunk: slots [begin, end) and where their results go.
struct Chunk {
  std::size_t begin = 0, end = 0;
  std::size_t list_size = 0;  ///< the length of the chunk's list array (distance's sink is entry list_size)
  const std::uint32_t* lane_entries = nullptr;  ///< lane_lists() of the chunk for lanes() lanes
  const std::uint32_t* lane_batches = nullptr;
  double* v = nullptr;          ///< x, y, z per slot: the command (engine array)
  double* mods = nullptr;       ///< phi, lambda, rho per slot (engine array)
  std::uint8_t* state = nullptr;  ///< control::ModulationState per slot (engine array)
  std::uint8_t* bad = nullptr;  ///< 1 where ControlOutput::finite() would be false (index slot - begin)
  double* distance = nullptr;   ///< Delta_ij per list entry, plus one entry at the end (a sink); null: not wanted
  std::uint8_t* touch = nullptr;   ///< one radius only: 1 where some Delta_ij - 2 r <= 0, per robot
  ChunkFigures* figures = nullptr;  ///< the chunk's team figures (required)
  /// The step's advance fused in (eq. (1), zero-order hold), as
  /// SwarmEngine::advance forms it: next_q = q + dt v (x, y, z per slot,
  /// engine array), next_travelled = travelled + float(|v| dt) (per slot),
  /// and *travelled_max = the chunk's largest next_travelled (std::max from
  /// 0, a NaN skipped). next_q null: not fused.
  double* next_q = nullptr;
  const float* travelled = nullptr;
  float* next_travelled = nullptr;
  float* travelled_max = nullptr;
  double dt = 0.0;
  /// Ask for the neighbours' records a few batches ahead (a team far above
  /// the cache; in cache the prefetches are only more instructions).
  bool prefetch = false;
};

/// Pass 2 of one chunk on the chosen target: the same bits as the scalar
/// loop of SwarmEngine (speed factor 1, no failures).
void compute_chunk(const Team& team, const Constants& k, const Chunk& chunk) noexcept;

/// Pass 1 around the curve's batch evaluation, for n consecutive robots
/// whose positions are `pos` (x, y, z per robot): x[k], y[k] their x and y ...
void pass1_positions(const double* pos, std::size_t n, double* x, double* y) noexcept;
/// ... then each record (Team::rec layout, from `rec`): the position, alpha1
/// = v1, alpha2 = sigma z - vp (eq. (2)) and tangent (eq. (4), as
/// Curve::evaluate forms it from grad alpha1 = (d1x, d1y, 0) and grad alpha2
/// = (-dpx, -dpy, sigma)), and g's four gradient components per robot (a1x,
/// a1y, a2x, a2y). The same bits on every target.
void pass1_store(const double* pos, double* rec, double* g, std::size_t n, double sigma, const double* v1,
                 const double* d1x, const double* d1y, const double* vp, const double* dpx,
                 const double* dpy) noexcept;

/// The vector targets compiled into this binary that this CPU supports, best
/// first, by Highway's names ("AVX3", "AVX2", "SSE4", "SSSE3", "SCALAR"...).
std::vector<std::string> available_targets();
/// The target compute_chunk() uses now.
std::string active_target();
/// Restricts dispatch to the target named (an entry of available_targets(),
/// case-insensitive), or to the best again for "" or "auto". Process-wide:
/// call before the engine runs. False (and nothing changed) for any other name.
bool force_target(const std::string& name);
/// Doubles per vector of the active target.
std::size_t lanes();

/// Floating-point operations per robot (one lane), by class: additions,
/// subtractions and multiplications; divisions; square roots.
struct OpCount {
  double add_mul = 0.0, div = 0.0, sqrt = 0.0;
};
/// compute_chunk's arithmetic, counted from its code (clip or normalize; no
/// tie band): per robot, outside the list loop (the own tangent, eq. (4)'s
/// two projections and field, |u|, the limit) ...
inline constexpr OpCount kOpsPerRobot{76.0, 3.0, 1.0};
/// ... and per list entry (Delta_ij, Defs 3-4, the neighbour's tangent,
/// Def. 5's Lambda_ij and Lambda_ji, Def. 6's gaps, eq. (5)'s products).
/// Compares, selects, absolute values and gathers are not counted.
inline constexpr OpCount kOpsPerListEntry{37.0, 2.0, 1.0};

/// The arithmetic throughput of one core on the active target: lane
/// operations per second of each class, measured alone on independent
/// chains held in registers (no memory traffic, no fused multiply-add),
/// each for about `seconds`.
struct Throughput {
  double add_mul = 0.0, div = 0.0, sqrt = 0.0;
};
Throughput measure_throughput(double seconds);
/// The probes' independent chains per class (12: latency 3-4 cycles times
/// 2-4 pipes on current x86 cores; 12 vectors plus two constants fit in
/// AVX2's 16 registers).
inline constexpr int kProbeChains = 12;

}  // namespace perimeter::sim::batch
