// SPDX-License-Identifier: MIT
// The vectorised pass 2 (batch_kernel.hpp) against the engine's scalar loop
// (the controller's compute_with, itself tested against the reference
// cases): the same bits on every vector target this CPU runs, for dense,
// sparse, symmetric (exact ties) and non-finite teams, every saturation and
// Def. 6's tie band.
#include "perimeter/sim/batch_kernel.hpp"

#include <gtest/gtest.h>

#include <bit>
#include <cmath>
#include <cstring>
#include <random>

#include "perimeter/curve/expression_function.hpp"
#include "perimeter/sim/swarm_engine.hpp"

namespace perimeter::sim {
namespace {

// Restores dispatch to the best target when a test ends.
struct TargetGuard {
  ~TargetGuard() { batch::force_target("auto"); }
};

// The bits of x; every NaN as one value: which NaN an invalid operation
// gives (its sign) differs between vector units (x86's default NaN is
// negative, Highway's scalar fallback makes a positive one), and a run stops
// at the first non-finite command anyway.
std::uint64_t bits(double x) { return std::isnan(x) ? 0x7FF8000000000000u : std::bit_cast<std::uint64_t>(x); }

// A dense heterogeneous cloud; `mirrored`: every robot also at (-x, -y, z)
// and at (y, x, z), so that the paper's curve (even in x and y, a = c) gives
// exact ties of |alpha1| and |alpha2| between robots of a group (Def. 6's
// ties, decided by id).
std::vector<RobotSpec> team_of(std::size_t n, std::uint64_t seed, bool mirrored, double spread) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> U(-spread, spread), Z(-3.5, -0.5), R(1.3, 2.0), r(0.12, 0.3);
  std::vector<RobotSpec> robots;
  const auto fits = [&](const Vec3& p) {
    for (const auto& o : robots) {
      if ((o.position - p).norm() <= 0.61) return false;
    }
    return true;
  };
  int id = 7;
  while (robots.size() < n) {
    const Vec3 p(U(rng), U(rng), Z(rng));
    const control::RobotParams params{r(rng), R(rng)};
    if (!mirrored) {
      if (fits(p)) robots.push_back(RobotSpec{id++, p, params});
      continue;
    }
    const Vec3 group[3] = {p, Vec3(-p.x(), -p.y(), p.z()), Vec3(p.y(), p.x(), p.z())};
    if ((group[0] - group[1]).norm() <= 0.61 || (group[0] - group[2]).norm() <= 0.61 ||
        (group[1] - group[2]).norm() <= 0.61 || !fits(group[0]) || !fits(group[1]) || !fits(group[2])) {
      continue;
    }
    for (const Vec3& g : group) robots.push_back(RobotSpec{id += 5, g, params});
  }
  return robots;
}

control::TeamParams params(control::Saturation mode, double tol) {
  control::TeamParams t;
  t.augmented_radius = 0.61;
  t.epsilon = 0.1;
  t.v_max = 0.25;
  t.saturation = mode;
  t.priority_tolerance = tol;
  return t;
}

// List rebuilds after the first, over every expect_same_bits (the cases
// move their robots far enough for the lists to be rebuilt).
std::size_t rebuilds_after_the_first = 0;

// Runs the scalar and the vectorised engine side by side for `steps` steps
// and expects the same bits in every command, figure and position.
void expect_same_bits(const control::Controller& c, const std::vector<RobotSpec>& robots, int steps,
                      const std::string& what) {
  EngineOptions scalar_opt, vector_opt;
  scalar_opt.threads = vector_opt.threads = 2;
  scalar_opt.chunk = vector_opt.chunk = 45;  // uneven chunks, not a multiple of any vector width
  scalar_opt.vectorised = false;
  SwarmEngine ref(c, robots, scalar_opt);
  SwarmEngine vec(c, robots, vector_opt);
  std::vector<metrics::RobotPair> t1, t2;
  std::size_t touching_seen = 0;
  for (int k = 0; k < steps; ++k) {
    t1.clear();
    t2.clear();
    const auto m1 = ref.compute_commands(0.02 * k, t1);
    const auto m2 = vec.compute_commands(0.02 * k, t2);
    ASSERT_FALSE(ref.last_pass_vectorised()) << what;  // the two paths really differ
    ASSERT_TRUE(vec.last_pass_vectorised()) << what;
    for (std::size_t i = 0; i < robots.size(); ++i) {
      const RobotCommand a = ref.command(i), b = vec.command(i);
      for (int d = 0; d < 3; ++d) ASSERT_EQ(bits(a.v[d]), bits(b.v[d])) << what << " step " << k << " robot " << i << " v[" << d << "]";
      ASSERT_EQ(bits(a.phi), bits(b.phi)) << what << " step " << k << " robot " << i;
      ASSERT_EQ(bits(a.lambda), bits(b.lambda)) << what << " step " << k << " robot " << i;
      ASSERT_EQ(bits(a.rho), bits(b.rho)) << what << " step " << k << " robot " << i;
      ASSERT_EQ(a.state, b.state) << what << " step " << k << " robot " << i;
    }
    ASSERT_EQ(bits(m1.W), bits(m2.W)) << what << " step " << k;
    ASSERT_EQ(bits(m1.max_V), bits(m2.max_V)) << what;
    ASSERT_EQ(bits(m1.sum_speed), bits(m2.sum_speed)) << what;
    ASSERT_EQ(bits(m1.min_distance), bits(m2.min_distance)) << what;
    ASSERT_EQ(bits(m1.min_clearance), bits(m2.min_clearance)) << what;
    ASSERT_EQ(t1, t2) << what;
    touching_seen += t1.size();
    ASSERT_EQ(ref.first_non_finite(), vec.first_non_finite()) << what;
    ref.advance(0.02);
    vec.advance(0.02);  // from the second step on, done in pass 2 (Chunk::next_q)
    ASSERT_EQ(vec.last_advance_fused(), k > 0) << what;
    // The same positions (eq. (1)) and the same rebuilds (the paths travelled).
    for (std::size_t i = 0; i < robots.size(); ++i) {
      for (int d = 0; d < 3; ++d) ASSERT_EQ(bits(ref.position(i)[d]), bits(vec.position(i)[d])) << what << " step " << k;
    }
    ASSERT_EQ(ref.list_rebuilds(), vec.list_rebuilds()) << what << " step " << k;
  }
  rebuilds_after_the_first += vec.list_rebuilds() - 1;
  if (what.find("one radius 0.35") != std::string::npos) {
    EXPECT_GT(touching_seen, 0u) << what;  // the case is exercised
  }
}

// Pass 1's bookkeeping (pass1_positions, pass1_store) on every target: the
// record's alpha1, alpha2 and tangent and the gradients are Curve::evaluate's
// bits, for batch sizes around the vector width, with zeros and overflow.
TEST(BatchKernel, Pass1GivesCurveEvaluateBits) {
  TargetGuard guard;
  const curve::Curve c = curve::scale_curve(curve::make_paper_curve(), 3.7);
  std::mt19937_64 rng(17);
  std::uniform_real_distribution<double> U(-9.0, 9.0);
  for (const std::string& target : batch::available_targets()) {
    ASSERT_TRUE(batch::force_target(target));
    for (const std::size_t n : {std::size_t{1}, std::size_t{7}, std::size_t{8}, std::size_t{9}, std::size_t{63}}) {
      struct alignas(64) Rec {
        double f[8];
      };
      std::vector<Rec> rec(n);
      std::vector<double> pos(3 * n), x(n), y(n), v1(n), d1x(n), d1y(n), vp(n), dpx(n), dpy(n), g(4 * n);
      for (std::size_t k = 0; k < n; ++k) {
        for (int a = 0; a < 3; ++a) pos[3 * k + a] = U(rng);
        if (k == 2) pos[3 * k] = pos[3 * k + 1] = 0.0;  // zero gradients: the tangent's zero signs
        if (k == 5) pos[3 * k] = 1e200;                  // overflow
        rec[k] = Rec{{-1, -1, -1, -1, -1, -1, -1, -1}};  // every field is written
      }
      batch::pass1_positions(pos.data(), n, x.data(), y.data());
      c.alpha1().eval_grad_batch(n, x.data(), y.data(), v1.data(), d1x.data(), d1y.data());
      c.phi().eval_grad_batch(n, x.data(), y.data(), vp.data(), dpx.data(), dpy.data());
      batch::pass1_store(pos.data(), rec.data()->f, g.data(), n, c.sigma(), v1.data(), d1x.data(), d1y.data(), vp.data(),
                         dpx.data(), dpy.data());
      for (std::size_t k = 0; k < n; ++k) {
        const Vec3 q(pos[3 * k], pos[3 * k + 1], pos[3 * k + 2]);
        ASSERT_EQ(bits(x[k]), bits(q.x()));
        ASSERT_EQ(bits(y[k]), bits(q.y()));
        const curve::CurveSample want = c.evaluate(q);
        const double got[8] = {rec[k].f[3], rec[k].f[4], rec[k].f[5], rec[k].f[6], rec[k].f[7],
                               g[4 * k], g[4 * k + 1], g[4 * k + 2]};
        const double ref[8] = {want.alpha1, want.alpha2, want.tangent.x(), want.tangent.y(), want.tangent.z(),
                               want.grad_alpha1.x(), want.grad_alpha1.y(), want.grad_alpha2.x()};
        for (int f = 0; f < 8; ++f) ASSERT_EQ(bits(got[f]), bits(ref[f])) << target << " n " << n << " robot " << k << " field " << f;
        ASSERT_EQ(bits(g[4 * k + 3]), bits(want.grad_alpha2.y()));
        for (int a = 0; a < 3; ++a) ASSERT_EQ(bits(rec[k].f[a]), bits(q[a]));  // the position is copied
      }
    }
  }
}

TEST(BatchKernel, TargetsAreListedAndCanBeForced) {
  TargetGuard guard;
  const auto targets = batch::available_targets();
  ASSERT_FALSE(targets.empty());
  EXPECT_EQ(batch::active_target(), targets.front());  // the best by default
  for (const std::string& t : targets) {
    ASSERT_TRUE(batch::force_target(t)) << t;
    EXPECT_EQ(batch::active_target(), t);
    EXPECT_GE(batch::lanes(), 1u);
  }
  EXPECT_FALSE(batch::force_target("no-such-unit"));
  EXPECT_EQ(batch::active_target(), targets.back());  // unchanged by the refusal
  ASSERT_TRUE(batch::force_target("auto"));
  EXPECT_EQ(batch::active_target(), targets.front());
  ASSERT_TRUE(batch::force_target(""));
  EXPECT_EQ(batch::active_target(), targets.front());
}

TEST(BatchKernel, EveryTargetGivesTheScalarBits) {
  TargetGuard guard;
  const control::Controller paper_clip(curve::make_paper_curve(), params(control::Saturation::clip, 0.0));
  for (const std::string& target : batch::available_targets()) {
    ASSERT_TRUE(batch::force_target(target));
    std::uint64_t seed = 11;
    for (const control::Saturation mode :
         {control::Saturation::clip, control::Saturation::normalize, control::Saturation::scaled}) {
      for (const double tol : {0.0, 0.4}) {
        const control::Controller c(curve::make_paper_curve(), params(mode, tol));
        const std::string what = target + " " + control::to_string(mode) + " tol " + std::to_string(tol);
        expect_same_bits(c, team_of(157, ++seed, false, 3.5), 60, what + " cloud");
        expect_same_bits(c, team_of(99, ++seed, true, 3.0), 60, what + " mirrored");
      }
    }
    // One body radius for the whole team (the kernel's own pair figures),
    // with bodies that touch (r = 0.35, robots 0.61 m apart) and without.
    for (const double radius : {0.35, 0.3}) {
      auto same = team_of(150, 40 + static_cast<std::uint64_t>(radius * 100), false, 3.2);
      for (auto& r : same) r.params.radius = radius;
      expect_same_bits(paper_clip, same, 60, target + " one radius " + std::to_string(radius));
      auto mirrored = team_of(99, 50, true, 3.0);
      for (auto& r : mirrored) r.params.radius = radius;
      expect_same_bits(paper_clip, mirrored, 60, target + " mirrored, one radius " + std::to_string(radius));
    }
    // A sparse team (few or no neighbours) and a curve of the expression compiler.
    expect_same_bits(paper_clip, team_of(40, 3, false, 12.0), 40, target + " sparse");
    const control::Controller expr(
        curve::Curve(curve::make_expression_function("x^2/4 + y^2/2 - 2 + 0.1*sin(x*y)"),
                     curve::make_expression_function("0.3*x - 2"), 1.0),
        params(control::Saturation::clip, 0.0));
    expect_same_bits(expr, team_of(131, 5, false, 3.5), 40, target + " expression");
  }
  EXPECT_GT(rebuilds_after_the_first, 20u);
}

// The advance fused into pass 2 whatever the caller does between the two
// phases: the positions in between are the snapshot's, a second
// compute_commands() without advance(), a dt other than the last one's and
// two advance() in a row all give the scalar engine's (classic advance)
// positions, commands and figures, bit for bit.
TEST(BatchKernel, FusedAdvanceHoldsForAnyCallPattern) {
  const control::Controller c(curve::make_paper_curve(), params(control::Saturation::clip, 0.0));
  const auto robots = team_of(120, 77, false, 3.2);
  EngineOptions scalar_opt, vector_opt;
  scalar_opt.chunk = vector_opt.chunk = 45;
  scalar_opt.vectorised = false;
  SwarmEngine ref(c, robots, scalar_opt), vec(c, robots, vector_opt);
  std::vector<metrics::RobotPair> t1, t2;
  const auto same_positions = [&](const std::string& when) {
    for (std::size_t i = 0; i < robots.size(); ++i) {
      for (int d = 0; d < 3; ++d) {
        ASSERT_EQ(bits(ref.position(i)[d]), bits(vec.position(i)[d])) << when << " robot " << i;
        ASSERT_EQ(bits(ref.values(i).position[d]), bits(vec.values(i).position[d])) << when;
      }
    }
    std::vector<Vec3> p1(robots.size()), p2(robots.size());
    ref.positions(p1);
    vec.positions(p2);
    ASSERT_EQ(p1, p2) << when;
  };
  const auto compute = [&](double t, const std::string& when) {
    t1.clear();
    t2.clear();
    const auto m1 = ref.compute_commands(t, t1), m2 = vec.compute_commands(t, t2);
    ASSERT_EQ(bits(m1.W), bits(m2.W)) << when;
    ASSERT_EQ(bits(m1.min_distance), bits(m2.min_distance)) << when;
    for (std::size_t i = 0; i < robots.size(); ++i) {
      for (int d = 0; d < 3; ++d) ASSERT_EQ(bits(ref.command(i).v[d]), bits(vec.command(i).v[d])) << when;
    }
    same_positions(when + ", after compute_commands");  // the snapshot's, not the fused advance's
  };
  double t = 0.0;
  int fused = 0;
  for (int k = 0; k < 120; ++k) {
    const std::string when = "step " + std::to_string(k);
    compute(t, when);
    if (k % 7 == 3) compute(t, when + " (again)");
    const double dt = k % 11 == 5 ? 0.03 : 0.02;
    ref.advance(dt);
    vec.advance(dt);
    ASSERT_FALSE(ref.last_advance_fused());
    fused += vec.last_advance_fused();
    same_positions(when + ", after advance");
    if (k % 13 == 8) {  // two in a row
      ref.advance(0.01);
      vec.advance(0.01);
      same_positions(when + ", after a second advance");
    }
    ASSERT_EQ(ref.list_rebuilds(), vec.list_rebuilds()) << when;
    t += dt;
  }
  EXPECT_GT(vec.list_rebuilds(), 2u);
  // Fused but at the first step, after a second compute_commands(), after a
  // change of dt and after two advances in a row.
  EXPECT_GT(fused, 80);
  EXPECT_LT(fused, 120);
}

// Robots whose curve values overflow: the first robot with a non-finite
// command is found on every target, the others' commands unchanged.
TEST(BatchKernel, NonFiniteRobotsAreFoundAsByTheScalarLoop) {
  TargetGuard guard;
  const control::Controller c(curve::make_paper_curve(), params(control::Saturation::clip, 0.0));
  auto robots = team_of(60, 21, false, 3.5);
  robots[17].position = Vec3(1e80, 2.0, -1.0);  // alpha1 = inf
  robots[41].position = Vec3(-3e79, 1e79, -1.0);
  for (const std::string& target : batch::available_targets()) {
    ASSERT_TRUE(batch::force_target(target));
    EngineOptions o;
    o.chunk = 16;
    SwarmEngine e(c, robots, o);
    std::vector<metrics::RobotPair> t;
    e.compute_commands(0.0, t);
    ASSERT_TRUE(e.first_non_finite().has_value()) << target;
    EXPECT_EQ(*e.first_non_finite(), 17u) << target;
    expect_same_bits(c, robots, 3, target + " overflow");
  }
}

}  // namespace
}  // namespace perimeter::sim
