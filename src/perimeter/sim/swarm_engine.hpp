// SPDX-License-Identifier: MIT
#pragma once

#include <cstdint>
#include <memory>
#include <optional>
#include <span>
#include <vector>

#include "perimeter/control/controller.hpp"
#include "perimeter/core/thread_pool.hpp"
#include "perimeter/core/types.hpp"
#include "perimeter/metrics/team_metrics.hpp"
#include "perimeter/sim/batch_kernel.hpp"
#include "perimeter/sim/body_model.hpp"
#include "perimeter/sensing/sensor.hpp"
#include "perimeter/sim/spacing_ring.hpp"
#include "perimeter/sim/swarm_view.hpp"

namespace perimeter::sim {

/// What a robot was commanded at one step (for logging, original order).
struct RobotCommand {
  Vec3 v{0, 0, 0};      ///< limited command [m/s]
  double alpha1 = 0.0;  ///< alpha1(q_i)
  double alpha2 = 0.0;  ///< alpha2(q_i)
  double phi = 1.0;     ///< eq. (5)
  double lambda = 1.0;
  double rho = 1.0;
  control::ModulationState state = control::ModulationState::free;
};

struct EngineOptions {
  unsigned threads = 0;     ///< worker threads; 0: one per hardware thread
  /// Verlet skin [m]. 0: chosen by the engine (a function of the team's
  /// positions only; the commands do not depend on it): kWideSkin of the
  /// base radius max_i max(R_i, r_i + max_j r_j); a team below 16384 robots
  /// (in cache, where a rebuild is cheap) whose lists at that skin hold
  /// more than kSkinGrowth times the pairs within kNarrowSkin goes to
  /// kNarrowSkin from the next rebuild on (measured: docs/performance.md).
  double skin = 0.0;
  static constexpr double kWideSkin = 0.25, kNarrowSkin = 0.1, kSkinGrowth = 1.05;
  static constexpr std::size_t kCachedTeam = 8 * 2048;
  /// Robots per work unit: fixed for a team, so results do not depend on
  /// `threads`. 0: auto_chunk(N), a function of the team's size only.
  std::size_t chunk = 0;
  /// Keep every robot's full control::ControlOutput (u, the xi's, theta,
  /// |Theta_i|: output()), sizeof(ControlOutput) more bytes per robot; off: the commands
  /// only (command()).
  bool full_outputs = false;
  /// Pass 2 of the paper's run (no spacing, failures, sensing or full
  /// outputs) through the vectorised kernel (batch_kernel.hpp: the same
  /// bits on every vector target); false: the scalar loop (the kernel's
  /// reference in the tests).
  bool vectorised = true;

  /// 2048 robots from N = 16384 on; smaller teams are cut into about 8
  /// chunks (multiples of 64, at least 256: below that a chunk's fixed cost
  /// shows), so that both cores have work (measured: docs/performance.md).
  static std::size_t auto_chunk(std::size_t n) noexcept {
    if (n >= kCachedTeam) return 2048;
    const std::size_t c = ((n + 7) / 8 + 63) / 64 * 64;
    return c < 256 ? 256 : c;
  }
};

/// The kinematic swarm of eq. (1) for large teams: the same commands, bit for
/// bit, as handing each robot every other robot in index order (the
/// controller ignores those beyond R_i), at a cost linear in N.
///
/// How: robots are stored in spatial (cell) order, rebuilt when they have
/// moved; each robot keeps a Verlet list of the robots within
/// list_radius = max_i max(R_i, r_i + max_j r_j) + skin, sorted by original
/// index (the order of the products of eq. (5)); the list is rebuilt before
/// any robot can have travelled skin / 2. The curve is evaluated once per
/// robot per step (alpha1, alpha2 and the four non-constant gradient
/// components kept; the tangent and the robot's own sample rebuilt from them
/// exactly as Curve::evaluate forms them) and shared with the neighbours.
/// Rebuilds are incremental: only robots whose cell changed are re-sorted
/// and merged into the kept order. Work is split into chunks
/// of a fixed size run on a thread pool; every reduction is per chunk,
/// combined in chunk order, so any thread count gives the same bytes.
class SwarmEngine final : public BodyModel {
 public:
  SwarmEngine(control::Controller controller, const std::vector<RobotSpec>& robots,
              const EngineOptions& options = {});

  /// Phase 1: every command from the current snapshot; the team's metrics
  /// at this state; appends the pairs (original indices, i < j) whose bodies
  /// touch.
  metrics::StepMetrics compute_commands(double t, std::vector<metrics::RobotPair>& touching) override;

  /// Phase 2: q <- q + dt v (zero-order hold).
  void advance(double dt) override;

  /// The sensing layer (sensing/sensor.hpp) for control period dt; a
  /// default config keeps exact detection (the fast path, the same bytes).
  /// The range test is on the true current positions, which the Verlet
  /// lists cover; delayed, noisy or held reports are values, not searches.
  /// Throws perimeter::InputError for an invalid config.
  void set_sensing(const config::SensingConfig& config, double dt) { sensor_ = sensing::Sensor(config, dt, size()); }

  /// Even spacing (docs/spacing.md): each robot's speed factor kappa_i
  /// (control::speed_factor) from the ring's speed; the ring's ids are
  /// the team's, in original order. An inactive ring: the paper's field.
  void set_spacing(SpacingRing ring) { ring_ = std::move(ring); }
  /// Robots that fail mid-run (`failures:`): from its failure step a
  /// robot's command is 0; `leave`: it is then no longer in any neighbour
  /// list nor in the team's figures (its V_i, speed and pairs).
  void set_failures(FailureSchedule failures) { failures_ = std::move(failures); }
  const SpacingRing& spacing() const noexcept { return ring_; }

  std::size_t size() const noexcept override { return rec_.size(); }
  const control::Controller& controller() const noexcept override { return controller_; }
  unsigned threads() const noexcept { return pool_->size(); }
  ThreadPool* pool() noexcept override { return pool_.get(); }
  void positions(std::span<Vec3> out) const noexcept override {
    for (std::size_t s = 0; s < rec_.size(); ++s) {  // slot order: sequential reads
      if (orig_[s] < out.size()) out[orig_[s]] = at(s);
    }
  }

  /// Robot `i` (original index): its id and parameters.
  int id(std::size_t i) const noexcept { return sid_[slot_of_[i]]; }
  const control::RobotParams& params(std::size_t i) const noexcept { return param_table_[pidx_[slot_of_[i]]]; }
  const Vec3& position(std::size_t i) const noexcept { return at(slot_of_[i]); }
  const Vec3& velocity(std::size_t i) const noexcept { return v_[slot_of_[i]]; }
  RobotCommand command(std::size_t i) const noexcept;
  /// Robot `i`'s full output of the last compute_commands(); only with
  /// EngineOptions::full_outputs.
  const control::ControlOutput& output(std::size_t i) const noexcept { return full_[i]; }

  /// First robot (original index) whose command or curve values were not
  /// finite at the last compute_commands().
  std::optional<std::size_t> first_non_finite() const noexcept override { return first_bad_; }
  std::string not_finite_message(std::size_t i, double t) const override {
    return curve_not_finite_message(id(i), position(i), t);
  }
  RobotValues values(std::size_t i) const noexcept override {
    const std::size_t s = slot_of_[i];
    return RobotValues{sid_[s], at(s), rec_[s].a1, rec_[s].a2};
  }
  /// The state in original order, materialised into buffers the engine
  /// keeps (allocated at the first call): outputs carry v, alpha1, alpha2,
  /// phi, lambda, rho and the state (not u); velocities are the commands v.
  /// (Not counted in memory_bytes().)
  SwarmView view() override;

  /// Bytes held by the engine (state, lists, scratch).
  std::size_t memory_bytes() const noexcept;
  std::size_t list_rebuilds() const noexcept { return rebuilds_; }
  /// Whether the last compute_commands() ran pass 2 through the vectorised
  /// kernel (batch_kernel.hpp) rather than the scalar loop.
  bool last_pass_vectorised() const noexcept { return last_vectorised_; }
  /// Whether the last advance() took the positions pass 2 had already
  /// formed (the paper's run, the same dt as the advance before) rather
  /// than a pass of its own.
  bool last_advance_fused() const noexcept { return last_fused_; }
  double list_radius() const noexcept { return base_radius_ + skin_; }
  /// Average list length at the last rebuild.
  double mean_list_length() const noexcept;

 private:
  struct Mods {
    double phi, lambda, rho;
  };
  /// One robot's position and what every neighbour derives about it (pass
  /// 1): alpha1, alpha2 and the tangent t (eq. (4)), side by side in one
  /// cache line, so that a neighbour is one 64-byte load (batch_kernel).
  struct alignas(64) Record {
    Vec3 q;
    double a1, a2;
    Vec3 t;
  };
  static_assert(sizeof(Record) == 8 * sizeof(double) && sizeof(Vec3) == 3 * sizeof(double),
                "batch::Team::rec: x, y, z, alpha1, alpha2, tx, ty, tz");
  /// The non-constant components of grad alpha1 = (a1x, a1y, 0) and
  /// grad alpha2 = (a2x, a2y, sigma), eq. (2).
  struct Grads {
    double a1x, a1y, a2x, a2y;
  };
  /// batch_chunk's scratch, one per thread: the kernel's per-robot results.
  struct BatchScratch {
    std::vector<double> distance;      // Delta_ij per list entry (teams of several radii)
    std::vector<std::uint8_t> bad;     // not finite, per robot
    std::vector<std::uint8_t> touch;   // one radius: a body touches
  };
  struct ChunkResult {
    metrics::TeamAccumulator team;  // pass 2's figures of the chunk
    std::size_t first_bad = SIZE_MAX;
    std::vector<metrics::RobotPair> touching;
    float travelled = 0.0f;  // advance(): the longest path since the rebuild in the chunk
    std::vector<control::NeighbourReport> reports;  // pass 2's scratch, kept across steps
    std::vector<control::NeighbourSample> sensed;    // sensing's scratch: the detections as samples
  };

  void rebuild();
  /// Slot s's position now: pos_ once advanced, else the snapshot's.
  const Vec3& at(std::size_t s) const noexcept { return advanced_ ? pos_[s] : rec_[s].q; }
  /// Pass 2 of chunk c (slots b..e) through the active sensing layer.
  template <bool kSpacing, bool kFailing>
  void exact_chunk(std::size_t c, std::size_t b, std::size_t e);
  void sensed_chunk(std::size_t c, std::size_t b, std::size_t e);
  /// Pass 2 of chunk c through batch::compute_chunk (the paper's run).
  void batch_chunk(std::size_t c, std::size_t b, std::size_t e);
  void order_by_cell();
  void permute_in_place();
  curve::CurveSample sample(std::size_t s) const noexcept;

  control::Controller controller_;
  std::unique_ptr<ThreadPool> pool_;
  std::size_t chunk_;
  bool vectorised_;
  bool last_vectorised_ = false;
  double skin_;
  double base_radius_ = 0.0;   // max_i max(R_i, r_i + max_j r_j); the list radius is base_radius_ + skin_
  bool narrow_on_growth_ = false;  // EngineOptions::skin: may still go to kNarrowSkin
  std::vector<std::uint64_t> chunk_pairs_;  // per chunk at a rebuild: list entries, entries within the narrow skin
  std::vector<int> sid_;  // id by slot (permuted with the robots: no random access in pass 2)
  std::vector<control::RobotParams> param_table_;
  // Per slot (spatial order):
  std::vector<Record> rec_;  // position and what a neighbour derives from it (pass 1)
  // The positions a step starts from (pass 1 copies them into rec_), and
  // the next step's once advanced: the paper's run writes them in pass 2
  // (batch::Chunk::next_q) with the dt of the last advance(), and advance()
  // with the same dt only takes them (no pass of its own over the team).
  std::vector<Vec3> pos_;
  bool advanced_ = true;   // pos_ holds the positions now (else rec_'s q do)
  bool fused_ = false;     // the last compute_commands() wrote pos_ = q + dt_hint_ v
  bool last_fused_ = false;  // last_advance_fused()
  double dt_hint_ = 0.0;   // dt of the last advance() (0: none yet)
  std::vector<Vec3> v_;
  std::vector<Grads> g_;
  std::vector<Vec3> pair_scratch_;  // the all-pairs fallback's positions (small teams only)
  std::vector<std::uint64_t> key_;  // cell key at the last rebuild (sorted, with orig_ as tie-break)
  std::vector<Mods> mods_;
  std::vector<std::uint8_t> state_;
  std::vector<std::uint32_t> orig_, pidx_;
  std::vector<float> travelled_;
  std::vector<float> travelled_next_;  // a fused advance's travelled_ (taken by advance())
  // Verlet lists: slot s's list is chunk_lists_[s / chunk_][nb_begin_[s] ..
  // + nb_count_[s]] (slots, sorted by original index).
  std::vector<std::uint32_t> nb_begin_, nb_count_;
  // By original index:
  std::vector<std::uint32_t> slot_of_;
  // Rebuild scratch, kept to avoid reallocation.
  std::vector<std::uint64_t> new_key_;  // rebuild scratch, released after each rebuild
  struct Moved {
    std::uint64_t key;
    std::uint32_t orig, slot;
  };
  std::vector<Moved> moved_;
  std::vector<std::uint64_t> cell_key_;
  std::vector<std::uint32_t> cell_start_;
  std::vector<std::vector<std::uint32_t>> chunk_lists_;
  // The kernel's lane-major copy of each chunk's lists (batch::lane_lists),
  // for lane_width_ lanes; built at rebuilds when vectorised_.
  std::vector<std::vector<std::uint32_t>> lane_entries_, lane_batches_;
  std::size_t lane_width_ = 0;
  std::vector<ChunkResult> results_;
  std::vector<control::ControlOutput> full_;  // by original index (EngineOptions::full_outputs)
  bool need_rebuild_ = true;
  std::size_t rebuilds_ = 0;
  std::optional<std::size_t> first_bad_;
  // view()'s buffers, by original index.
  std::vector<RobotSpec> view_robots_;
  std::vector<Vec3> view_q_, view_v_;
  std::vector<control::ControlOutput> view_out_;
  double r_max_ = 0.0;
  batch::Constants constants_;  // the controller's constants for batch_chunk
  sensing::Sensor sensor_;  // inactive by default: exact detection
  SpacingRing ring_;         // inactive by default: the paper's field
  FailureSchedule failures_;  // inactive by default: no failure
};

}  // namespace perimeter::sim
