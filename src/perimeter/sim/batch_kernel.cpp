// SPDX-License-Identifier: MIT
// Pass 2 across robots (batch_kernel.hpp). This file is compiled once per
// vector target by Highway's foreach_target.h (it includes itself); the
// part under HWY_ONCE is compiled once and holds the dispatch.
#include "perimeter/sim/batch_kernel.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <chrono>

#undef HWY_TARGET_INCLUDE
#define HWY_TARGET_INCLUDE "perimeter/sim/batch_kernel.cpp"
#include "hwy/foreach_target.h"  // IWYU pragma: keep
#include "hwy/highway.h"

HWY_BEFORE_NAMESPACE();
namespace perimeter::sim::batch {
namespace HWY_NAMESPACE {
namespace hn = hwy::HWY_NAMESPACE;

using D = hn::ScalableTag<double>;
using DI = hn::RebindToSigned<D>;          // int64 lanes, as many as D
using D32 = hn::Rebind<std::int32_t, D>;   // int32 lanes, as many as D
using VD = hn::Vec<D>;
using VI = hn::Vec<DI>;
using V32 = hn::Vec<D32>;
using MD = hn::Mask<D>;

// a . b for 3-vectors in Eigen's order for Vector3d::dot and squaredNorm
// (the SSE2 reduction: (a0 b0 + a1 b1) + a2 b2), hence the same bits as
// the scalar controller.
HWY_INLINE VD Dot3(VD ax, VD ay, VD az, VD bx, VD by, VD bz) {
  return hn::Add(hn::Add(hn::Mul(ax, bx), hn::Mul(ay, by)), hn::Mul(az, bz));
}

// control::yields (Def. 6 with the total order of docs/priority.md):
// gap > band || (!(gap < -band) && other_id < self_id).
HWY_INLINE MD Yields(VD own, VD other, VD band, MD other_lower) {
  const VD gap = hn::Sub(own, other);
  return hn::Or(hn::Gt(gap, band), hn::AndNot(hn::Lt(gap, hn::Neg(band)), other_lower));
}

// control::project_f (eq. (4)): b when g.b >= 0 or g = 0, else b with its
// component along g removed, b - ((g.b) / (g.g)) g.
HWY_INLINE void ProjectF(VD gx, VD gy, VD gz, VD& bx, VD& by, VD& bz) {
  const D d;
  const VD gb = Dot3(gx, gy, gz, bx, by, bz);
  const VD gg = Dot3(gx, gy, gz, gx, gy, gz);
  const MD keep = hn::Or(hn::Ge(gb, hn::Zero(d)), hn::Not(hn::Gt(gg, hn::Zero(d))));
  const VD s = hn::Div(gb, gg);
  bx = hn::IfThenElse(keep, bx, hn::Sub(bx, hn::Mul(s, gx)));
  by = hn::IfThenElse(keep, by, hn::Sub(by, hn::Mul(s, gy)));
  bz = hn::IfThenElse(keep, bz, hn::Sub(bz, hn::Mul(s, gz)));
}

// eq. (4), one component: -phi f_{a2}(grad a1^2) - lambda f_{a1}(grad a2^2)
// + rho t in control::vector_field's order.
HWY_INLINE VD Field(VD phi, VD lambda, VD rho, VD f1, VD f2, VD t) {
  return hn::Add(hn::Sub(hn::Mul(hn::Neg(phi), f1), hn::Mul(lambda, f2)), hn::Mul(rho, t));
}

HWY_INLINE VD Gather(const double* base, VI index) { return hn::GatherIndex(D(), base, index); }

// The records (SwarmEngine::Record: x, y, z, alpha1, alpha2, tx, ty, tz;
// 8 doubles, 64-byte aligned) of the slots idx[0..L), one field per vector.
// With 8 lanes (AVX-512): 8 aligned loads and an 8 x 8 transpose in
// registers (24 shuffles), much cheaper than 8 gathers; else gathers.
#if HWY_TARGET == HWY_AVX3 || HWY_TARGET == HWY_AVX3_DL
// The 8 x 8 transpose of doubles: out[f][l] = in[l][f] (its own inverse).
HWY_INLINE void Transpose8(const __m512d in[8], __m512d out[8]) {
  __m512d t[8];
  for (int l = 0; l < 4; ++l) {
    t[2 * l] = _mm512_unpacklo_pd(in[2 * l], in[2 * l + 1]);      // fields 0 2 4 6 of rows 2l, 2l+1
    t[2 * l + 1] = _mm512_unpackhi_pd(in[2 * l], in[2 * l + 1]);  // fields 1 3 5 7
  }
  const __m512i blocks_lo = _mm512_set_epi64(13, 12, 5, 4, 9, 8, 1, 0);
  const __m512i blocks_hi = _mm512_set_epi64(15, 14, 7, 6, 11, 10, 3, 2);
  __m512d u[8];
  for (int h = 0; h < 2; ++h) {  // rows 0-3, then 4-7
    u[4 * h + 0] = _mm512_permutex2var_pd(t[4 * h + 0], blocks_lo, t[4 * h + 2]);  // fields 0 | 4
    u[4 * h + 1] = _mm512_permutex2var_pd(t[4 * h + 0], blocks_hi, t[4 * h + 2]);  // fields 2 | 6
    u[4 * h + 2] = _mm512_permutex2var_pd(t[4 * h + 1], blocks_lo, t[4 * h + 3]);  // fields 1 | 5
    u[4 * h + 3] = _mm512_permutex2var_pd(t[4 * h + 1], blocks_hi, t[4 * h + 3]);  // fields 3 | 7
  }
  const __m512i halves_lo = _mm512_set_epi64(11, 10, 9, 8, 3, 2, 1, 0);
  const __m512i halves_hi = _mm512_set_epi64(15, 14, 13, 12, 7, 6, 5, 4);
  out[0] = _mm512_permutex2var_pd(u[0], halves_lo, u[4]);
  out[4] = _mm512_permutex2var_pd(u[0], halves_hi, u[4]);
  out[2] = _mm512_permutex2var_pd(u[1], halves_lo, u[5]);
  out[6] = _mm512_permutex2var_pd(u[1], halves_hi, u[5]);
  out[1] = _mm512_permutex2var_pd(u[2], halves_lo, u[6]);
  out[5] = _mm512_permutex2var_pd(u[2], halves_hi, u[6]);
  out[3] = _mm512_permutex2var_pd(u[3], halves_lo, u[7]);
  out[7] = _mm512_permutex2var_pd(u[3], halves_hi, u[7]);
}
#endif

HWY_INLINE void LoadRecords(const double* rec, const std::int32_t* idx, VD f[8]) {
#if HWY_TARGET == HWY_AVX3 || HWY_TARGET == HWY_AVX3_DL
  __m512d r[8], c[8];
  for (int l = 0; l < 8; ++l) r[l] = _mm512_load_pd(rec + 8 * static_cast<std::ptrdiff_t>(idx[l]));
  Transpose8(r, c);
  for (int k = 0; k < 8; ++k) f[k].raw = c[k];
#else
  const D d;
  const hn::Rebind<std::int32_t, D> d32;
  const VI index = hn::ShiftLeft<3>(hn::PromoteTo(DI(), hn::LoadU(d32, idx)));
  for (int k = 0; k < 8; ++k) f[k] = hn::GatherIndex(d, rec + k, index);
#endif
}

// Pass 1's bookkeeping around the curve's batch evaluation (Pass1Positions
// before it, Pass1Store after), for n consecutive robots. Pass1Store's
// scalar loop is the reference (and its tail, and every target but AVX-512).
void Pass1Positions(const double* pos, std::size_t n, double* x, double* y) {
  const D d;
  const std::size_t L = hn::Lanes(d);
  std::size_t k = 0;
  for (; k + L <= n; k += L) {
    VD px, py, pz;
    hn::LoadInterleaved3(d, pos + 3 * k, px, py, pz);
    hn::StoreU(px, d, x + k);
    hn::StoreU(py, d, y + k);
  }
  for (; k < n; ++k) {
    x[k] = pos[3 * k];
    y[k] = pos[3 * k + 1];
  }
}

// rec's position (from pos), alpha1, alpha2 (eq. (2)) and tangent t = (a1x,
// a1y, 0) x (a2x, a2y, sigma) (Eigen's cross, term by term), g's four
// gradient components.
void Pass1Store(const double* pos, double* rec, double* g, std::size_t n, double sigma, const double* v1,
                const double* d1x, const double* d1y, const double* vp, const double* dpx, const double* dpy) {
  std::size_t k = 0;
#if HWY_TARGET == HWY_AVX3 || HWY_TARGET == HWY_AVX3_DL
  const __m512d s = _mm512_set1_pd(sigma), zero = _mm512_setzero_pd(), sign = _mm512_set1_pd(-0.0);
  const D d;
  for (; k + 8 <= n; k += 8) {
    __m512d r[8], c[8];
    VD px, py, pz;
    hn::LoadInterleaved3(d, pos + 3 * k, px, py, pz);
    c[0] = px.raw;
    c[1] = py.raw;
    c[2] = pz.raw;
    const __m512d a1x = _mm512_loadu_pd(d1x + k), a1y = _mm512_loadu_pd(d1y + k);
    const __m512d a2x = _mm512_xor_pd(_mm512_loadu_pd(dpx + k), sign);  // -dPhi/dx
    const __m512d a2y = _mm512_xor_pd(_mm512_loadu_pd(dpy + k), sign);
    c[3] = _mm512_loadu_pd(v1 + k);
    c[4] = _mm512_sub_pd(_mm512_mul_pd(s, c[2]), _mm512_loadu_pd(vp + k));  // sigma z - Phi
    c[5] = _mm512_sub_pd(_mm512_mul_pd(a1y, s), _mm512_mul_pd(zero, a2y));
    c[6] = _mm512_sub_pd(_mm512_mul_pd(zero, a2x), _mm512_mul_pd(a1x, s));
    c[7] = _mm512_sub_pd(_mm512_mul_pd(a1x, a2y), _mm512_mul_pd(a1y, a2x));
    Transpose8(c, r);
    for (int l = 0; l < 8; ++l) _mm512_store_pd(rec + 8 * (k + l), r[l]);
    hn::StoreInterleaved4(VD{a1x}, VD{a1y}, VD{a2x}, VD{a2y}, d, g + 4 * k);
  }
#endif
  for (; k < n; ++k) {
    double* r = rec + 8 * k;
    const double a1x = d1x[k], a1y = d1y[k], a2x = -dpx[k], a2y = -dpy[k];
    r[0] = pos[3 * k];
    r[1] = pos[3 * k + 1];
    r[2] = pos[3 * k + 2];
    r[3] = v1[k];
    r[4] = sigma * r[2] - vp[k];  // eq. (2)
    r[5] = a1y * sigma - 0.0 * a2y;  // eq. (4), third term
    r[6] = 0.0 * a2x - a1x * sigma;
    r[7] = a1x * a2y - a1y * a2x;
    g[4 * k] = a1x;
    g[4 * k + 1] = a1y;
    g[4 * k + 2] = a2x;
    g[4 * k + 3] = a2y;
  }
}

HWY_INLINE V32 Gather32(const std::uint32_t* base, V32 index) {
  return hn::GatherIndex(D32(), reinterpret_cast<const std::int32_t*>(base), index);
}

void ComputeChunk(const Team& t, const Constants& k, const Chunk& c) {
  const D d;
  const DI di;
  const D32 d32;
  const hn::Rebind<std::uint8_t, D> du8;
  const std::size_t L = hn::Lanes(d);
  constexpr std::size_t kMax = HWY_MAX_BYTES / sizeof(double);
  HWY_ALIGN double out_v[3][kMax], out_m[3][kMax], out_state[kMax], out_bad[kMax];
  HWY_ALIGN double out_touch[kMax];
  HWY_ALIGN std::int32_t lane_slot[kMax], lane_j[kMax];

  const VD zero = hn::Zero(d), one = hn::Set(d, 1.0), two = hn::Set(d, 2.0);
  const VD sigma = hn::Set(d, k.sigma);
  const VD d0 = hn::Set(d, k.d0), d1 = hn::Set(d, k.d1);
  const VD d0_sq = hn::Set(d, k.d0_sq), d1_sq = hn::Set(d, k.d1_sq);
  const VD star_den = hn::Set(d, k.d1_sq - k.d0_sq);  // Def. 4 denominator
  const VD tol = hn::Set(d, k.tol), half = hn::Set(d, 0.5), v_max = hn::Set(d, k.v_max);
  const bool banded = k.tol > 0.0;
  const bool one_radius = !std::isnan(k.one_radius);
  const VD radius = hn::Set(d, one_radius ? k.one_radius : 0.0), inf = hn::Inf(d);
  // The list position of lanes past their list: the distance array's sink.
  const VI sink = hn::Set(di, static_cast<std::int64_t>(c.list_size));
  // The fused advance (Chunk::next_q): dt, and the chunk's longest path so far per lane.
  const hn::Rebind<float, D> df;
  const VD dt = hn::Set(d, c.dt);
  auto travelled_max = hn::Zero(df);
  float tail_max = 0.0f;
  // The team's figures (ChunkFigures): sums in slot order, the rest per lane.
  double W = 0.0, max_V = 0.0, sum_speed = 0.0;
  VD chunk_min = inf;
  MD any_bad = hn::Not(hn::Eq(one, one)), any_touch = any_bad;
  HWY_ALIGN double lane_V[kMax], lane_speed[kMax];

  for (std::size_t s0 = c.begin; s0 < c.end; s0 += L) {
    const std::size_t valid = std::min(L, c.end - s0);
    // Lanes past the chunk's end repeat its last robot (computed, not stored).
    const V32 slot32 = hn::Min(hn::Add(hn::Set(d32, static_cast<std::int32_t>(s0)), hn::Iota(d32, 0)),
                               hn::Set(d32, static_cast<std::int32_t>(c.end - 1)));
    const VI slot = hn::PromoteTo(di, slot32);
    hn::Store(slot32, d32, lane_slot);
    VD own[8];  // x, y, z, alpha1, alpha2, tx, ty, tz (the record)
    LoadRecords(t.rec, lane_slot, own);
    const VD qx = own[0], qy = own[1], qz = own[2], a1 = own[3], a2 = own[4], tx = own[5], ty = own[6], tz = own[7];
    VD g1x, g1y, g2x, g2y;
    V32 kind32, begin32, count32;
    if (valid == L) {  // consecutive slots: plain and de-interleaving loads
      hn::LoadInterleaved4(d, t.g + 4 * s0, g1x, g1y, g2x, g2y);
      kind32 = hn::LoadU(d32, reinterpret_cast<const std::int32_t*>(t.pidx + s0));
      begin32 = hn::LoadU(d32, reinterpret_cast<const std::int32_t*>(t.nb_begin + s0));
      count32 = hn::LoadU(d32, reinterpret_cast<const std::int32_t*>(t.nb_count + s0));
    } else {  // the chunk's tail: gathers with the last slot repeated
      const VI slot4 = hn::ShiftLeft<2>(slot);
      g1x = Gather(t.g, slot4);
      g1y = Gather(t.g + 1, slot4);
      g2x = Gather(t.g + 2, slot4);
      g2y = Gather(t.g + 3, slot4);
      kind32 = Gather32(t.pidx, slot32);
      begin32 = Gather32(t.nb_begin, slot32);
      count32 = Gather32(t.nb_count, slot32);
    }
    const VD R = t.one_kind ? hn::Set(d, t.params[1])
                            : Gather(t.params + 1, hn::ShiftLeft<1>(hn::PromoteTo(di, kind32)));  // R_i (Def. 1)
    const VI begin = hn::PromoteTo(di, begin32);
    const VI count = hn::PromoteTo(di, count32);

    const VD abs_a1 = hn::Abs(a1), abs_a2 = hn::Abs(a2);
    const VD own_t = banded ? hn::Sqrt(Dot3(tx, ty, tz, tx, ty, tz)) : zero;
    const VD delta_den = hn::Sub(hn::Mul(R, R), d1_sq);  // Def. 3 denominator

    const std::size_t batch = (s0 - c.begin) / L;
    const std::uint32_t* entries = c.lane_entries + c.lane_batches[2 * batch];
    const auto kmax = static_cast<std::int64_t>(c.lane_batches[2 * batch + 1]);
    // The neighbours' records of the batch kAhead on, asked for now: in a
    // team far above the cache a neighbour not next in cell order is a
    // miss, and its slot is known from the lane-major list (measured at
    // 10^6 robots, 2 threads: +8 % on the curve, +20 % in the cloud; 2 to 8
    // batches ahead within noise of each other; in cache, N = 10^3, 5 %
    // slower in the cloud: Chunk::prefetch; docs/performance.md).
    constexpr std::size_t kAhead = 4;
    if (c.prefetch && s0 + kAhead * L < c.end) {
      const std::uint32_t* ahead = c.lane_entries + c.lane_batches[2 * (batch + kAhead)];
      const std::size_t entries_ahead = L * c.lane_batches[2 * (batch + kAhead) + 1];
      for (std::size_t i = 0; i < entries_ahead; ++i) __builtin_prefetch(t.rec + 8 * (ahead[i] & ~kLowerId));
    }

    VD xi_phi = one, xi_lambda = one, xi_rho = one, theta = one;
    VD min_dist = inf;
    MD touch = hn::Not(hn::Eq(one, one));  // none
    for (std::int64_t n = 0; n < kmax; ++n) {
      const VI kv = hn::Set(di, n);
      const auto active_i = hn::Lt(kv, count);
      const MD active = hn::RebindMask(d, active_i);
      // The L lanes' entries n (lane_lists): slot, kLowerId bit.
      const V32 e32 = hn::LoadU(d32, reinterpret_cast<const std::int32_t*>(entries) + n * static_cast<std::int64_t>(L));
      const V32 j32 = hn::And(e32, hn::Set(d32, 0x7FFFFFFF));
      hn::Store(j32, d32, lane_j);
      VD nb[8];  // the neighbours' records
      LoadRecords(t.rec, lane_j, nb);
      const VD dx = hn::Sub(qx, nb[0]);  // q_i - q_j
      const VD dy = hn::Sub(qy, nb[1]);
      const VD dz = hn::Sub(qz, nb[2]);
      const VD dist = hn::Sqrt(Dot3(dx, dy, dz, dx, dy, dz));  // Delta_ij
      const MD in = hn::And(active, hn::Le(dist, R));           // Def. 1: j in Theta_i
      const VD dist_sq = hn::Mul(dist, dist);
      // Def. 3 (0 where Delta < d1 or R_i <= d1).
      const VD delta = hn::IfThenElseZero(hn::And(hn::Ge(dist, d1), hn::Gt(delta_den, zero)),
                                          hn::Div(hn::Sub(dist_sq, d1_sq), delta_den));
      // Def. 4: 1 beyond d1, 0 inside d0, the ramp between.
      const VD delta_star =
          hn::IfThenElse(hn::Gt(dist, d1), one, hn::IfThenElseZero(hn::Ge(dist, d0), hn::Div(hn::Sub(dist_sq, d0_sq), star_den)));
      // Def. 6 (READING-NOTES.md): j in Xi^i means j has priority over i.
      const MD lower = hn::RebindMask(d, hn::Lt(hn::PromoteTo(di, e32), hn::Zero(di)));  // id_j < id_i
      const MD p_phi = Yields(abs_a1, hn::Abs(nb[3]), zero, lower);
      const MD p_lambda = Yields(abs_a2, hn::Abs(nb[4]), zero, lower);
      const VD tjx = nb[5], tjy = nb[6], tjz = nb[7];
      const VD lambda_ij = Dot3(dx, dy, dz, tx, ty, tz);                              // Def. 5: Lambda_ij
      const VD lambda_ji = Dot3(hn::Neg(dx), hn::Neg(dy), hn::Neg(dz), tjx, tjy, tjz);  // Lambda_ji
      const VD band = banded ? hn::Mul(tol, hn::Mul(half, hn::Add(own_t, hn::Sqrt(Dot3(tjx, tjy, tjz, tjx, tjy, tjz)))))
                             : zero;
      const MD p_rho = Yields(lambda_ji, lambda_ij, band, lower);
      // eq. (5)'s products over Theta_i; a factor 1 leaves a product's bits.
      const VD abs_delta = hn::Abs(delta);
      xi_phi = hn::Mul(xi_phi, hn::IfThenElse(hn::And(in, p_phi), abs_delta, one));
      xi_lambda = hn::Mul(xi_lambda, hn::IfThenElse(hn::And(in, p_lambda), abs_delta, one));
      xi_rho = hn::Mul(xi_rho, hn::IfThenElse(hn::And(in, p_rho), abs_delta, one));
      theta = hn::Mul(theta, hn::IfThenElse(in, hn::Abs(delta_star), one));
      // Delta_ij for the team's figures; lanes past their list write the sink.
      if (c.distance) hn::ScatterIndex(dist, d, c.distance, hn::IfThenElse(active_i, hn::Add(begin, kv), sink));
      if (one_radius) {  // std::min(min, Delta) and TeamAccumulator::add_pair's touching()
        const VD candidate = hn::IfThenElse(active, dist, inf);
        min_dist = hn::IfThenElse(hn::Lt(candidate, min_dist), candidate, min_dist);
        touch = hn::Or(touch, hn::And(active, hn::Le(hn::Sub(hn::Sub(dist, radius), radius), zero)));
      }
    }

    const VD phi = hn::Mul(xi_phi, theta);     // eq. (5)
    const VD lambda = hn::Mul(xi_lambda, theta);  // eq. (5)
    const VD rho = xi_rho;                     // eq. (5)
    // eq. (4): u = -phi f_{a2}(grad a1^2) - lambda f_{a1}(grad a2^2) + rho t.
    const VD two_a1 = hn::Mul(two, a1), two_a2 = hn::Mul(two, a2);
    VD p1x = hn::Mul(two_a1, g1x), p1y = hn::Mul(two_a1, g1y), p1z = hn::Mul(two_a1, zero);  // grad(alpha1^2)
    VD p2x = hn::Mul(two_a2, g2x), p2y = hn::Mul(two_a2, g2y), p2z = hn::Mul(two_a2, sigma);  // grad(alpha2^2)
    const VD b1x = p1x, b1y = p1y, b1z = p1z;
    ProjectF(p2x, p2y, p2z, p1x, p1y, p1z);  // f_{a2}(grad a1^2)
    ProjectF(b1x, b1y, b1z, p2x, p2y, p2z);  // f_{a1}(grad a2^2)
    const VD ux = Field(phi, lambda, rho, p1x, p2x, tx), uy = Field(phi, lambda, rho, p1y, p2y, ty);
    const VD uz = Field(phi, lambda, rho, p1z, p2z, tz);
    const VD u_norm = hn::Sqrt(Dot3(ux, uy, uz, ux, uy, uz));
    // The velocity limit (Sec. 5.2; control::limit_velocity, limited_speed).
    VD vx, vy, vz, speed;
    if (k.saturation == 1 || k.saturation == 2) {
      // normalize: m = |u|; scaled: m = max(|u|, |u_free|), u_free eq. (4)
      // with phi = lambda = rho = 1. v = v_max u / m (0 when m = 0), |v| =
      // v_max n / m (v_max when n = m): for normalize the same values as
      // limit_velocity's own branch (n = m).
      VD m = u_norm;
      if (k.saturation == 2) {
        const VD fx = Field(one, one, one, p1x, p2x, tx), fy = Field(one, one, one, p1y, p2y, ty);
        const VD fz = Field(one, one, one, p1z, p2z, tz);
        const VD free_norm = hn::Sqrt(Dot3(fx, fy, fz, fx, fy, fz));
        m = hn::IfThenElse(hn::Gt(u_norm, free_norm), u_norm, free_norm);
      }
      const MD pos = hn::Gt(m, zero);
      const VD f = hn::Div(v_max, m);
      vx = hn::IfThenElseZero(pos, hn::Mul(ux, f));
      vy = hn::IfThenElseZero(pos, hn::Mul(uy, f));
      vz = hn::IfThenElseZero(pos, hn::Mul(uz, f));
      speed = hn::IfThenElseZero(pos, hn::IfThenElse(hn::Eq(u_norm, m), v_max, hn::Mul(u_norm, f)));
    } else {  // clip
      const MD over = hn::Gt(u_norm, v_max);
      const VD f = hn::Div(v_max, u_norm);
      vx = hn::IfThenElse(over, hn::Mul(ux, f), ux);
      vy = hn::IfThenElse(over, hn::Mul(uy, f), uy);
      vz = hn::IfThenElse(over, hn::Mul(uz, f), uz);
      speed = hn::IfThenElse(over, v_max, u_norm);
    }
    // The modulation state: emergency (2) dominates yielding (1), else free (0).
    const MD yielding = hn::Or(hn::Or(hn::Lt(xi_phi, one), hn::Lt(xi_lambda, one)), hn::Lt(xi_rho, one));
    const VD state = hn::IfThenElse(hn::Lt(theta, one), two, hn::IfThenElseZero(yielding, one));
    // ControlOutput::finite() and the position (the engine's first_bad).
    MD fin = hn::And(hn::And(hn::IsFinite(ux), hn::IsFinite(uy)), hn::IsFinite(uz));
    fin = hn::And(fin, hn::And(hn::And(hn::IsFinite(vx), hn::IsFinite(vy)), hn::IsFinite(vz)));
    fin = hn::And(fin, hn::And(hn::And(hn::IsFinite(phi), hn::IsFinite(lambda)), hn::IsFinite(rho)));
    fin = hn::And(fin, hn::And(hn::And(hn::IsFinite(speed), hn::IsFinite(a1)), hn::IsFinite(a2)));
    fin = hn::And(fin, hn::And(hn::And(hn::IsFinite(qx), hn::IsFinite(qy)), hn::IsFinite(qz)));
    const VD bad = hn::IfThenZeroElse(fin, one);
    const VD touched = hn::IfThenElseZero(touch, one);
    // Lanes past the chunk's end repeat its last robot: the same flags and
    // distances, so every lane joins these; V and |v| only the valid ones.
    any_bad = hn::Or(any_bad, hn::Not(fin));
    any_touch = hn::Or(any_touch, touch);
    chunk_min = hn::IfThenElse(hn::Lt(min_dist, chunk_min), min_dist, chunk_min);  // std::min(min, d)
    hn::Store(hn::Add(hn::Mul(a1, a1), hn::Mul(a2, a2)), d, lane_V);  // metrics::lyapunov_V (eq. (6))
    hn::Store(speed, d, lane_speed);
    for (std::size_t l = 0; l < valid; ++l) {  // TeamAccumulator::add_robot
      W += lane_V[l];
      max_V = std::max(max_V, lane_V[l]);
      sum_speed += lane_speed[l];
    }

    const std::size_t off = s0 - c.begin;
    if (valid == L) {
      if (c.next_q != nullptr) {  // SwarmEngine::advance's q + dt v and travelled, lane by lane
        hn::StoreInterleaved3(hn::Add(qx, hn::Mul(dt, vx)), hn::Add(qy, hn::Mul(dt, vy)), hn::Add(qz, hn::Mul(dt, vz)), d,
                              c.next_q + 3 * s0);
        const auto path = hn::DemoteTo(df, hn::Mul(hn::Sqrt(Dot3(vx, vy, vz, vx, vy, vz)), dt));  // float(|v| dt)
        const auto tr = hn::Add(hn::LoadU(df, c.travelled + s0), path);
        hn::StoreU(tr, df, c.next_travelled + s0);
        travelled_max = hn::IfThenElse(hn::Lt(travelled_max, tr), tr, travelled_max);  // std::max(max, tr)
      }
      hn::StoreInterleaved3(vx, vy, vz, d, c.v + 3 * s0);
      hn::StoreInterleaved3(phi, lambda, rho, d, c.mods + 3 * s0);
      // 0, 1 or 2 as bytes: doubles to int32 to uint8 lanes.
      hn::StoreU(hn::DemoteTo(du8, hn::DemoteTo(d32, state)), du8, c.state + s0);
      hn::StoreU(hn::DemoteTo(du8, hn::DemoteTo(d32, bad)), du8, c.bad + off);
      if (one_radius) hn::StoreU(hn::DemoteTo(du8, hn::DemoteTo(d32, touched)), du8, c.touch + off);
      continue;
    }
    hn::Store(vx, d, out_v[0]);
    hn::Store(vy, d, out_v[1]);
    hn::Store(vz, d, out_v[2]);
    hn::Store(phi, d, out_m[0]);
    hn::Store(lambda, d, out_m[1]);
    hn::Store(rho, d, out_m[2]);
    hn::Store(state, d, out_state);
    hn::Store(bad, d, out_bad);
    hn::Store(touched, d, out_touch);
    for (std::size_t l = 0; l < valid; ++l) {
      if (one_radius) c.touch[off + l] = static_cast<std::uint8_t>(out_touch[l]);
      for (int a = 0; a < 3; ++a) {
        c.v[3 * (s0 + l) + a] = out_v[a][l];
        c.mods[3 * (s0 + l) + a] = out_m[a][l];
      }
      c.state[s0 + l] = static_cast<std::uint8_t>(out_state[l]);
      c.bad[off + l] = static_cast<std::uint8_t>(out_bad[l]);
      if (c.next_q != nullptr) {  // as above, one robot
        const std::size_t s = s0 + l;
        const double vx_l = out_v[0][l], vy_l = out_v[1][l], vz_l = out_v[2][l];
        for (int a = 0; a < 3; ++a) c.next_q[3 * s + a] = t.rec[8 * s + a] + c.dt * out_v[a][l];
        c.next_travelled[s] = c.travelled[s] + static_cast<float>(std::sqrt((vx_l * vx_l + vy_l * vy_l) + vz_l * vz_l) * c.dt);
        tail_max = std::max(tail_max, c.next_travelled[s]);
      }
    }
  }
  ChunkFigures& f = *c.figures;
  f.W = W;
  f.max_V = max_V;
  f.sum_speed = sum_speed;
  HWY_ALIGN double lanes_min[kMax];
  hn::Store(chunk_min, d, lanes_min);
  f.min_distance = lanes_min[0];
  for (std::size_t l = 1; l < L; ++l) f.min_distance = std::min(f.min_distance, lanes_min[l]);
  f.any_bad = !hn::AllFalse(d, any_bad);
  f.any_touch = !hn::AllFalse(d, any_touch);
  if (c.next_q != nullptr) {
    HWY_ALIGN float lanes_max[kMax];
    hn::Store(travelled_max, df, lanes_max);
    float m = tail_max;
    for (std::size_t l = 0; l < L; ++l) m = std::max(m, lanes_max[l]);
    *c.travelled_max = m;
  }
}

std::size_t LanesOfTarget() { return hn::Lanes(D()); }

// Throughput probes (measure_throughput): kProbeChains independent
// dependency chains, enough to fill every pipeline of the operation's
// class; the result is returned so that the loop is kept.
constexpr int kChains = kProbeChains;

// kChains chains from start + 1e-3 i, each iteration x <- step(x).
template <class Step>
double RunChains(std::int64_t iterations, double start, const Step& step) {
  const D d;
  VD acc[kChains];
  for (int i = 0; i < kChains; ++i) acc[i] = hn::Set(d, start + 1e-3 * i);
  for (std::int64_t it = 0; it < iterations; ++it) {
    for (int i = 0; i < kChains; ++i) acc[i] = step(acc[i]);
  }
  VD sum = acc[0];
  for (int i = 1; i < kChains; ++i) sum = hn::Add(sum, acc[i]);
  return hn::GetLane(sum);
}

double ProbeAddMul(std::int64_t iterations) {  // 2 operations per step
  const VD m = hn::Set(D(), 0.999999), a = hn::Set(D(), 1e-3);
  return RunChains(iterations, 1.0, [&](VD x) { return hn::Add(hn::Mul(x, m), a); });
}

double ProbeDiv(std::int64_t iterations) {  // stays near 1.4
  const VD c = hn::Set(D(), 2.0);
  return RunChains(iterations, 1.5, [&](VD x) { return hn::Div(c, x); });
}

double ProbeSqrt(std::int64_t iterations) {  // tends to 3.7
  const VD k = hn::Set(D(), 3.7);
  return RunChains(iterations, 2.0, [&](VD x) { return hn::Sqrt(hn::Mul(x, k)); });
}

}  // namespace HWY_NAMESPACE
}  // namespace perimeter::sim::batch
HWY_AFTER_NAMESPACE();

#if HWY_ONCE
namespace perimeter::sim::batch {

HWY_EXPORT(ComputeChunk);
HWY_EXPORT(LanesOfTarget);
HWY_EXPORT(Pass1Positions);
HWY_EXPORT(Pass1Store);
HWY_EXPORT(ProbeAddMul);
HWY_EXPORT(ProbeDiv);
HWY_EXPORT(ProbeSqrt);

void compute_chunk(const Team& team, const Constants& k, const Chunk& chunk) noexcept {
  HWY_DYNAMIC_DISPATCH(ComputeChunk)(team, k, chunk);
}

std::size_t lanes() { return HWY_DYNAMIC_DISPATCH(LanesOfTarget)(); }

void lane_lists(std::size_t begin, std::size_t end, std::size_t lanes, const std::uint32_t* lists,
                const std::uint32_t* nb_begin, const std::uint32_t* nb_count, const std::int32_t* ids,
                std::vector<std::uint32_t>& entries, std::vector<std::uint32_t>& batches) {
  entries.clear();
  batches.clear();
  if (begin >= end || lanes == 0) return;
  for (std::size_t s0 = begin; s0 < end; s0 += lanes) {
    std::uint32_t kmax = 0;
    for (std::size_t l = 0; l < lanes; ++l) kmax = std::max(kmax, nb_count[std::min(s0 + l, end - 1)]);
    batches.push_back(static_cast<std::uint32_t>(entries.size()));
    batches.push_back(kmax);
    for (std::uint32_t n = 0; n < kmax; ++n) {
      for (std::size_t l = 0; l < lanes; ++l) {
        const std::size_t s = std::min(s0 + l, end - 1);  // as the kernel's lanes past the end
        if (n < nb_count[s]) {
          const std::uint32_t j = lists[nb_begin[s] + n];
          entries.push_back(j | (ids[j] < ids[s] ? kLowerId : 0u));
        } else {
          entries.push_back(static_cast<std::uint32_t>(s));
        }
      }
    }
  }
}

void pass1_positions(const double* pos, std::size_t n, double* x, double* y) noexcept {
  HWY_DYNAMIC_DISPATCH(Pass1Positions)(pos, n, x, y);
}

void pass1_store(const double* pos, double* rec, double* g, std::size_t n, double sigma, const double* v1,
                 const double* d1x, const double* d1y, const double* vp, const double* dpx,
                 const double* dpy) noexcept {
  HWY_DYNAMIC_DISPATCH(Pass1Store)(pos, rec, g, n, sigma, v1, d1x, d1y, vp, dpx, dpy);
}

namespace {

// Lane operations per second of one probe: doubles the iterations until
// one run takes `seconds`, and keeps the best rate of three such runs.
template <class Probe>
double rate_of(Probe probe, double ops_per_iteration, double seconds) {
  std::int64_t iterations = 1024;
  double best = 0.0;
  volatile double sink = 0.0;
  for (int run = 0; run < 3;) {
    const auto t0 = std::chrono::steady_clock::now();
    sink = sink + probe(iterations);
    const double dt = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    if (dt < seconds / 3.0 && run == 0) {
      iterations *= 2;
      continue;
    }
    best = std::max(best, ops_per_iteration * static_cast<double>(iterations) / dt);
    ++run;
  }
  return best;
}

std::string upper(std::string s) {
  for (char& ch : s) ch = static_cast<char>(std::toupper(static_cast<unsigned char>(ch)));
  return s;
}

// The forced target's bit (0: none, the best one is used).
std::int64_t& forced() {
  static std::int64_t bit = 0;
  return bit;
}

}  // namespace

std::vector<std::string> available_targets() {
  const std::int64_t mock = forced();
  hwy::SetSupportedTargetsForTest(0);
  std::vector<std::string> names;
  for (const std::int64_t target : hwy::SupportedAndGeneratedTargets()) names.emplace_back(hwy::TargetName(target));
  hwy::SetSupportedTargetsForTest(mock);
  return names;
}

std::string active_target() {
  for (const std::int64_t target : hwy::SupportedAndGeneratedTargets()) return hwy::TargetName(target);
  return "none";
}

Throughput measure_throughput(double seconds) {
  const double per = static_cast<double>(kProbeChains) * static_cast<double>(lanes());
  Throughput t;
  t.add_mul = rate_of([](std::int64_t n) { return HWY_DYNAMIC_DISPATCH(ProbeAddMul)(n); }, 2.0 * per, seconds);
  t.div = rate_of([](std::int64_t n) { return HWY_DYNAMIC_DISPATCH(ProbeDiv)(n); }, per, seconds);
  t.sqrt = rate_of([](std::int64_t n) { return HWY_DYNAMIC_DISPATCH(ProbeSqrt)(n); }, per, seconds);
  return t;
}

bool force_target(const std::string& name) {
  const std::string want = upper(name);
  if (want.empty() || want == "AUTO") {
    forced() = 0;
    hwy::SetSupportedTargetsForTest(0);
    return true;
  }
  hwy::SetSupportedTargetsForTest(0);
  for (const std::int64_t target : hwy::SupportedAndGeneratedTargets()) {
    if (upper(hwy::TargetName(target)) == want) {
      forced() = target;
      hwy::SetSupportedTargetsForTest(target);
      return true;
    }
  }
  hwy::SetSupportedTargetsForTest(forced());
  return false;
}

}  // namespace perimeter::sim::batch
#endif  // HWY_ONCE
