// SPDX-License-Identifier: MIT
// Even spacing along Gamma (an addition beyond the paper, docs/spacing.md):
// each robot sets the speed of its own circulation term from its own phase
// (arc length along Gamma) and the phases its two ring neighbours broadcast.
// Nothing here knows the simulator or a middleware: a PhaseMessage is plain
// data, what a DDS topic will carry.
#pragma once

#include <cmath>
#include <cstddef>
#include <limits>
#include <span>

#include "perimeter/control/controller.hpp"
#include "perimeter/curve/arc_length.hpp"

namespace perimeter::control {

/// What one robot broadcasts: its phase along Gamma and when it measured it.
struct PhaseMessage {
  RobotId id = 0;
  double s = 0.0;      ///< [m] arc length along Gamma's loop, in [0, L)
  double stamp = 0.0;  ///< [s] time of the measurement
};

/// The spacing law's tuning (resolved from the scenario's `spacing:`).
struct SpacingParams {
  double nominal_speed = 0.15;  ///< v_c [m/s]: the speed along Gamma at even spacing
  double gain = 0.5;            ///< k [1/s]: rate at which a robot closes on its neighbours' midpoint
  double min_speed = 0.075;     ///< [m/s] > 0: the law's lower clamp (circulation never stops: Lemma 1)
  double max_speed = 0.2;       ///< [m/s] <= v_max: its upper clamp
  double ring_timeout = 1.0;    ///< [s] a neighbour's message older than this is dropped from the ring
  /// k_c [1/s] >= 0: rate of the speed compensation (compensation_step):
  /// the command is raised until the robot's own phase rate is its sigma_i,
  /// so that a team slowed by Def. 3 (L / N < R_i) still circulates at v_c;
  /// 0: off (the command is sigma_i, the robot moves at rho_i sigma_i).
  double compensation = 0.2;
};

/// arc length from `from` to `to` along the circulation on a loop of length
/// L, in [0, L) (both in [0, L)).
inline double cyclic_ahead(double from, double to, double L) noexcept {
  double d = to - from;
  if (d < 0.0) d += L;
  return d >= L ? d - L : d;
}

/// Robot i's ring: its predecessor and successor along the circulation
/// among the fresh messages of the other robots.
struct RingNeighbours {
  std::ptrdiff_t predecessor = -1;  ///< index into the messages; -1: none (no fresh message)
  std::ptrdiff_t successor = -1;
  double gap_behind = 0.0;  ///< [m] arc length from the predecessor to i
  double gap_ahead = 0.0;   ///< [m] arc length from i to the successor
  int fresh = 0;            ///< fresh messages of other robots heard
};

/// Where the sender of m is expected at `now`: its phase advanced by
/// `speed` (the team's nominal speed, at which every robot circulates at
/// even spacing) times the message's age, wrapped into [0, L). Without it
/// a phase one control period old biases both gaps by v dt and slows the
/// team to v_c / (1 + k dt) (docs/spacing.md).
inline double expected_phase(const PhaseMessage& m, double now, double speed, double L) noexcept {
  const double e = m.s + speed * (now - m.stamp);
  return e < L ? e : std::fmod(e, L);
}

/// The ring of robot `id` at phase s (loop length L) at time `now`: among
/// the messages of other robots with now - stamp <= timeout, at their
/// expected phases (expected_phase with `speed`), the successor is the next
/// in the cyclic order of (phase, id) after (s_i, id_i) and the predecessor
/// the previous (ids break exact ties, so every robot ranks the same way).
/// One other fresh robot is both, with gap_behind = L - gap_ahead. Linear in
/// the number of messages, allocation-free; `messages` may hold robot i's
/// own message (skipped by id).
inline RingNeighbours select_ring(RobotId id, double s, double L, double now, double timeout, double speed,
                                  std::span<const PhaseMessage> messages) noexcept {
  RingNeighbours r;
  double succ_s = 0.0, pred_s = 0.0;
  const auto before = [](double sa, RobotId ia, double sb, RobotId ib) { return sa < sb || (sa == sb && ia < ib); };
  // The four candidates and their expected phases.
  std::ptrdiff_t succ_after = -1, succ_wrap = -1, pred_before = -1, pred_wrap = -1;
  double sa = 0.0, sw = 0.0, pb = 0.0, pw = 0.0;
  RobotId ia = 0, iw = 0, ib = 0, ipw = 0;
  for (std::size_t k = 0; k < messages.size(); ++k) {
    const PhaseMessage& m = messages[k];
    if (m.id == id || !(now - m.stamp <= timeout)) continue;
    ++r.fresh;
    const auto kk = static_cast<std::ptrdiff_t>(k);
    const double e = expected_phase(m, now, speed, L);
    if (before(s, id, e, m.id)) {  // after i: a successor candidate; the largest wraps to a predecessor
      if (succ_after < 0 || before(e, m.id, sa, ia)) succ_after = kk, sa = e, ia = m.id;
      if (pred_wrap < 0 || before(pw, ipw, e, m.id)) pred_wrap = kk, pw = e, ipw = m.id;
    } else {  // before i: a predecessor candidate; the smallest wraps to a successor
      if (pred_before < 0 || before(pb, ib, e, m.id)) pred_before = kk, pb = e, ib = m.id;
      if (succ_wrap < 0 || before(e, m.id, sw, iw)) succ_wrap = kk, sw = e, iw = m.id;
    }
  }
  if (r.fresh == 0) return r;
  r.successor = succ_after >= 0 ? succ_after : succ_wrap;
  succ_s = succ_after >= 0 ? sa : sw;
  r.predecessor = pred_before >= 0 ? pred_before : pred_wrap;
  pred_s = pred_before >= 0 ? pb : pw;
  r.gap_ahead = cyclic_ahead(s, succ_s, L);
  r.gap_behind = r.fresh == 1 ? L - r.gap_ahead : cyclic_ahead(pred_s, s, L);
  return r;
}

/// The spacing law: robot i's speed along Gamma,
///   sigma_i = clamp(v_c + k (gap_ahead - gap_behind) / 2, min_speed, max_speed),
/// i.e. v_c plus k times its offset from the midpoint of its two ring
/// neighbours; v_c when it hears no one. At even spacing sigma_i = v_c.
/// Linearised (no clamp, neighbours' phases one control period old and
/// advanced by v_c dt (expected_phase), zero-order hold of period dt), a
/// ring mode e_i = x z^n e^{j theta i}
/// (theta = 2 pi m / N) obeys z^2 - (1 - a) z - a cos(theta) = 0 with
/// a = k dt; for small a, z ~ 1 - a (1 - cos theta): the slowest mode (m = 1)
/// decays at the rate k (1 - cos(2 pi / N)) [1/s] (docs/spacing.md).
inline double spacing_speed(const RingNeighbours& ring, const SpacingParams& p) noexcept {
  if (ring.fresh == 0) return p.nominal_speed;
  const double sigma = p.nominal_speed + p.gain * (0.5 * (ring.gap_ahead - ring.gap_behind));
  return sigma < p.min_speed ? p.min_speed : (sigma > p.max_speed ? p.max_speed : sigma);
}

/// The speed compensation (docs/spacing.md, "Near the capacity bound"):
/// robot i's factor c_i >= 1 on its target speed sigma_i, from its own
/// phase rate r_i = ds_i/dt over the last control period:
///   c_i <- clamp(c_i + k_c dt (sigma_i - r_i) / sigma_i, 1, max_speed / sigma_i),
/// so the command sent is c_i sigma_i. On Gamma eq. (4) gives r_i = rho_i
/// c_i sigma_i: c_i settles at 1 / rho_i when that is <= max_speed /
/// sigma_i (at 1 when no neighbour slows the robot), at the bound when it
/// is not. Def. 3 is untouched: rho_i, and with it the tangential command,
/// still vanishes at Delta_ij = 2 r~ + eps, and the command is at most
/// max_speed <= v_max. Only a robot close to Gamma integrates (`on_gamma`;
/// far off, r_i says nothing of the circulation): off it c_i is held.
inline double compensation_step(double c, double sigma, double rate, double dt, bool on_gamma,
                                const SpacingParams& p) noexcept {
  if (!(p.compensation > 0.0) || !(sigma > 0.0)) return 1.0;
  if (on_gamma && !std::isnan(rate)) c += p.compensation * dt * (sigma - rate) / sigma;
  const double hi = p.max_speed / sigma;
  return c < 1.0 ? 1.0 : (c > hi ? (hi > 1.0 ? hi : 1.0) : c);
}

/// kappa_i, the factor on robot i's command (Controller::compute's
/// speed_factor) that makes a free robot on Gamma move at `speed`: on Gamma
/// eq. (4) is u = rho_i t(q_i), so
///   clip:   v = sat(kappa u), kappa = speed / |t(q_i)| -> |v| = rho_i speed (<= v_max, not clipped);
///   scaled: v = kappa sat(u), kappa = speed / v_max   -> |v| = rho_i speed;
/// normalize keeps |v| = v_max whatever kappa, so spacing is refused there
/// (1 is returned). kappa > 0 only scales the command: its direction, and
/// every term eq. (5) sets to 0, stay the paper's. |t| = 0 (Assumption
/// 1(ii) violated): 1.
inline double speed_factor(double speed, double tangent_norm, const TeamParams& team) noexcept {
  switch (team.saturation) {
    case Saturation::scaled: return speed / team.v_max;
    case Saturation::normalize: return 1.0;
    case Saturation::clip:
    default: return tangent_norm > 0.0 ? speed / tangent_norm : 1.0;
  }
}

/// One robot's spacing state from one control step to the next (what
/// sim::SpacingRing keeps for each robot and runtime::AgentCore for its
/// own): its phase s_i and when it was measured, c_i, and the target sigma_i
/// of the last step.
struct SpacingTrack {
  double s = 0.0;       ///< [m] s_i
  double t = 0.0;       ///< [s] when s was measured
  double comp = 1.0;    ///< c_i >= 1 (compensation_step)
  double target = 0.0;  ///< [m/s] sigma_i (spacing_speed)
  bool first = true;    ///< no step yet
  /// [m/s] the speed commanded: c_i sigma_i (speed_factor's argument).
  double speed() const noexcept { return comp * target; }
};

/// [m] arc length searched each side of the last phase (ArcLength::project_near):
/// a robot near Gamma moves its phase by about v dt (< 1 cm) a step; this
/// follows 2.5 m/s of phase (a far robot's closest point moves faster than
/// the robot) at ~2 kPhaseWindow / h segments a robot.
inline constexpr double kPhaseWindow = 0.05;
/// [m] a robot this close to Gamma's loop integrates c_i; farther off it holds it.
inline constexpr double kCompensationBand = 0.1;

/// Robot i's phase at t from its own position q: over the whole loop at its
/// first step, then within kPhaseWindow of its last phase.
struct OwnPhase {
  double s = 0.0;     ///< [m] s_i
  double rate = 0.0;  ///< [m/s] r_i = ds_i/dt over the last period, the shorter way round; NaN at the first step
  bool near = false;  ///< within kCompensationBand of the loop, and not the first step
};
inline OwnPhase measure_phase(const curve::ArcLength& arc, const SpacingTrack& track, const Vec3& q,
                              double t) noexcept {
  const double L = arc.length();
  const double window = kPhaseWindow < 0.5 * L ? kPhaseWindow : 0.5 * L;
  const curve::ArcLength::Projection pr = track.first ? arc.project(q) : arc.project_near(q, track.s, window);
  OwnPhase p;
  p.s = pr.s;
  p.rate = track.first || !(t > track.t) ? std::numeric_limits<double>::quiet_NaN()
                                         : std::remainder(pr.s - track.s, L) / (t - track.t);
  p.near = !track.first && pr.distance <= kCompensationBand;
  return p;
}

/// The step once the ring at the new phase is known: c_i on the rate the
/// last command (c_i sigma_i of the last step) achieved against the last
/// target, then the new target sigma_i; the phase and time are kept.
inline void advance_track(SpacingTrack& track, const OwnPhase& phase, const RingNeighbours& ring, double t,
                          const SpacingParams& p) noexcept {
  track.comp = compensation_step(track.comp, track.target, phase.rate, t - track.t, phase.near, p);
  track.target = spacing_speed(ring, p);
  track.s = phase.s;
  track.t = t;
  track.first = false;
}

}  // namespace perimeter::control
