// SPDX-License-Identifier: MIT
// Oracles for `perimeter fit`: a known analytic curve is reproduced; every
// sample has a certified point of Gamma (alpha1 = 0 and z = Phi, evaluated on
// the expressions as written to the scenario) within the tolerance; alpha1
// has one critical point (the check's own finder), a minimum below 0; seeded
// random star-shaped sets fit and pass `perimeter check`; bad samples are refused.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "perimeter/analysis/check.hpp"
#include "perimeter/analysis/fit.hpp"
#include "perimeter/analysis/fourier_model.hpp"
#include "perimeter/core/error.hpp"
#include "perimeter/curve/expression_function.hpp"

namespace perimeter::analysis {
namespace {

std::vector<SitePoint> rows(const std::vector<Vec3>& v) {
  std::vector<SitePoint> out;
  for (std::size_t i = 0; i < v.size(); ++i) out.push_back({v[i], static_cast<int>(i) + 2});
  return out;
}

// The certificate: nearest[i] lies on Gamma of the written expressions and
// within distance[i] <= tolerance of sample i.
void expect_certified(const FitResult& f, const std::vector<SitePoint>& pts, double tol) {
  const auto a1 = curve::make_expression_function(f.alpha1);
  const auto ph = curve::make_expression_function(f.phi);
  ASSERT_EQ(f.nearest.size(), pts.size());
  for (std::size_t i = 0; i < pts.size(); ++i) {
    const Vec3& q = f.nearest[i];
    const curve::PlanarGrad g = a1->eval_grad(q.x(), q.y());
    EXPECT_LE(std::abs(g.value), 1e-9 * std::hypot(g.dx, g.dy)) << "sample " << i;  // alpha1 = 0 (eq. 3)
    EXPECT_NEAR(q.z(), ph->eval_grad(q.x(), q.y()).value, 1e-12) << "sample " << i;  // alpha2 = z - Phi = 0 (eq. 2)
    EXPECT_NEAR((q - pts[i].p).norm(), f.distance[i], 1e-12);
    EXPECT_LE(f.distance[i], tol) << "sample at line " << pts[i].line;
  }
}

io::Scenario scenario_of(const FitResult& f, const std::string& name) {
  const FitTeamParams tp;
  const FitTeam team = make_fit_team(f, tp, name);
  return io::parse_scenario(fit_scenario_yaml(f, tp, team, name, name), name);
}

// The only critical point of alpha1 (the check's finder) is the centre: a
// minimum with alpha1 < 0.
void expect_single_minimum(const FitResult& f, const std::vector<CriticalPoint>& cps) {
  ASSERT_EQ(cps.size(), 1u);
  EXPECT_EQ(cps[0].kind, "minimum");
  EXPECT_EQ(cps[0].effect, "repelling");
  EXPECT_LT(cps[0].alpha1, 0.0);
  EXPECT_LT((cps[0].p - f.centre).norm(), 1e-6 * f.scale);
}

// The angle grid (fourier_model.hpp) gives the bits std::cos / std::sin gave
// at theta_j = 2 pi j / kAngles: the blend order and W's minimum are the
// same numbers as when each angle called them, for every K the fit allows.
TEST(Fit, TheAngleGridIsTheDirectEvaluationBitForBit) {
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> U(-1.0, 1.0);
  const fit_detail::AngleGrid& g = fit_detail::angle_grid();
  for (const int K : {1, 2, 3, 4, 7, 24, 40}) {
    fit_detail::Fourier f;
    f.K = K;
    f.beta.resize(2 * K + 1);
    for (int i = 0; i <= 2 * K; ++i) f.beta[i] = U(rng);
    for (int j = 0; j < fit_detail::kAngles; ++j) {
      const double th = 2 * M_PI * j / fit_detail::kAngles;
      ASSERT_EQ(f.even_at(g, j), f.even(th)) << "K " << K << " j " << j;
      ASSERT_EQ(f.odd_at(g, j), f.odd(th)) << "K " << K << " j " << j;
    }
  }
}

TEST(Fit, ReproducesAnEllipseWithAKnownHeight) {
  // Given exact samples of the ellipse x = 1 + 3 cos t, y = -2 + 2 sin t,
  // z = 1 + 0.3 cos t + 0.2 sin 2t (t uniform, 90 rows in order)
  auto ell = [](double t) { return Vec3(1 + 3 * std::cos(t), -2 + 2 * std::sin(t), 1 + 0.3 * std::cos(t) + 0.2 * std::sin(2 * t)); };
  std::vector<Vec3> v;
  for (int i = 0; i < 90; ++i) v.push_back(ell(2 * M_PI * i / 90));
  const auto pts = rows(v);
  FitParams p;
  p.tolerance = 2e-4;
  // When fitted
  const FitResult f = fit_curve(pts, p, "ellipse");
  // Then every sample is within 2e-4 m, the centre is the ellipse's (by symmetry
  // of the polygon and its kernel), and points of the ellipse between the
  // samples lie on the fitted curve: |alpha1| / |grad alpha1| and |z - Phi|
  // (first-order distances, exact functions) below 1e-3 m.
  ASSERT_TRUE(f.within_tolerance) << f.max_distance;
  EXPECT_TRUE(f.ordered);
  expect_certified(f, pts, 2e-4);
  EXPECT_NEAR(f.centre.x(), 1.0, 1e-6);
  EXPECT_NEAR(f.centre.y(), -2.0, 1e-6);
  const auto a1 = curve::make_expression_function(f.alpha1);
  const auto ph = curve::make_expression_function(f.phi);
  for (int i = 0; i < 500; ++i) {
    const Vec3 q = ell(2 * M_PI * (i + 0.37) / 500);
    const curve::PlanarGrad g = a1->eval_grad(q.x(), q.y());
    EXPECT_LT(std::abs(g.value) / std::hypot(g.dx, g.dy), 1e-3) << i;
    EXPECT_LT(std::abs(ph->eval_grad(q.x(), q.y()).value - q.z()), 1e-3) << i;
  }
  // The ellipse's length, 2 pi sqrt((9 + 4)/2) (1 - ...) ~ 15.865 m in xy; in 3D a little more.
  EXPECT_GT(f.length, 15.86);
  EXPECT_LT(f.length, 16.6);
  const io::Scenario sc = scenario_of(f, "ellipse");
  expect_single_minimum(f, find_critical_points(sc.curve.alpha1(), find_region(sc)));
}

// Independent reference for the fit's distances (fit_distance.cpp starts
// each ray's Newton from a nearby root and minimises with Brent's method):
// the root of alpha1 on a ray by plain bisection from [0, 2^k L], and the
// distance of each sample to Gamma over 2^10 rays refined by golden
// section. The fit's distance is never larger than the reference's (it is
// the minimum over all rays) and within 1e-9 m of it; every point of the
// loop is the bisection root to 1e-12 of the scale.
double bisect_root(const curve::PlanarFunction& a1, const Vec2& c, double L, double th) {
  const Vec2 d(std::cos(th), std::sin(th));
  double lo = 0.0, hi = L;
  for (int i = 0; i < 200 && !(a1.eval_grad(c.x() + hi * d.x(), c.y() + hi * d.y()).value > 0); ++i) {
    lo = hi;
    hi *= 2.0;
  }
  for (int i = 0; i < 200 && hi - lo > 1e-16 * hi; ++i) {
    const double m = 0.5 * (lo + hi);
    (a1.eval_grad(c.x() + m * d.x(), c.y() + m * d.y()).value < 0 ? lo : hi) = m;
  }
  return 0.5 * (lo + hi);
}

void expect_distances_match_reference(const FitResult& f, const std::vector<SitePoint>& pts, const std::string& what) {
  const auto a1 = curve::make_expression_function(f.alpha1);
  const auto ph = curve::make_expression_function(f.phi);
  auto at = [&](double th) {
    const double r = bisect_root(*a1, f.centre, f.scale, th);
    const double x = f.centre.x() + r * std::cos(th), y = f.centre.y() + r * std::sin(th);
    return Vec3(x, y, ph->eval_grad(x, y).value);
  };
  const int n_loop = static_cast<int>(f.gamma.size());
  for (int j = 0; j < n_loop; j += 61)
    EXPECT_LE((f.gamma[static_cast<std::size_t>(j)] - at(2 * M_PI * j / n_loop)).norm(), 1e-12 * f.scale) << what << " ray " << j;
  constexpr int kRays = 1 << 10;
  std::vector<Vec3> coarse(kRays);
  for (int j = 0; j < kRays; ++j) coarse[static_cast<std::size_t>(j)] = at(2 * M_PI * j / kRays);
  const std::size_t stride = std::max<std::size_t>(1, pts.size() / 15);  // about 15 samples per fit
  for (std::size_t i = 0; i < pts.size(); i += stride) {
    auto dist = [&](double th) { return (at(th) - pts[i].p).norm(); };
    std::size_t best = 0;
    for (std::size_t j = 1; j < coarse.size(); ++j)
      if ((coarse[j] - pts[i].p).squaredNorm() < (coarse[best] - pts[i].p).squaredNorm()) best = j;
    // golden section over two rays either side of the nearest sampled one
    const double h = 2 * M_PI / kRays, g = 0.5 * (std::sqrt(5.0) - 1.0);
    double a = 2 * M_PI * static_cast<double>(best) / kRays - 2 * h, b = a + 4 * h;
    double x1 = b - g * (b - a), x2 = a + g * (b - a), f1 = dist(x1), f2 = dist(x2);
    for (int it = 0; it < 60; ++it) {
      if (f1 < f2) { b = x2; x2 = x1; f2 = f1; x1 = b - g * (b - a); f1 = dist(x1); }
      else { a = x1; x1 = x2; f1 = f2; x2 = a + g * (b - a); f2 = dist(x2); }
    }
    const double ref = std::min(dist(0.5 * (a + b)), (coarse[best] - pts[i].p).norm());
    EXPECT_LE(f.distance[i], ref + 1e-12 * (1.0 + f.scale)) << what << " sample " << i;
    EXPECT_NEAR(f.distance[i], ref, 1e-9) << what << " sample " << i;
  }
}

TEST(Fit, ExampleSitesFitWithinTheToleranceAndPassTheCheck) {
  for (const char* site : {"star", "lshape", "kidney"}) {
    const std::string path = std::string(PERIMETER_SOURCE_DIR) + "/examples/sites/" + site + ".csv";
    const auto pts = read_site_csv(path);
    FitParams p;  // tolerance 0.1 m
    const FitResult f = fit_curve(pts, p, path);
    ASSERT_TRUE(f.within_tolerance) << site << ": " << f.max_distance;
    expect_certified(f, pts, p.tolerance);
    expect_distances_match_reference(f, pts, site);
    EXPECT_EQ(f.ordered, std::string(site) != "lshape") << site;  // lshape.csv is shuffled
    const io::Scenario sc = scenario_of(f, site);
    CheckOptions co;
    co.pairs = 800;
    const CheckReport r = check_scenario(sc, co);
    expect_single_minimum(f, r.critical_points);
    for (const auto& fd : r.findings) EXPECT_NE(fd.status, Status::fail) << site << ": " << fd.name << ": " << fd.message;
  }
}

TEST(Fit, SeededRandomStarShapedSetsFitAndPassTheCheck) {
  // Property: r(t) = R0 (1 + sum_k (a_k cos kt + b_k sin kt)), k <= 4, with
  // sum |a_k| + |b_k| <= 0.35 (positive, smooth), any centre, z varying,
  // 1 cm noise, rows shuffled for odd seeds.
  for (std::uint64_t seed = 1; seed <= 5; ++seed) {
    std::mt19937_64 rng(seed);
    std::uniform_real_distribution<double> U(-1.0, 1.0);
    std::normal_distribution<double> noise(0.0, 0.01);
    const double R0 = 3.0 + 2.0 * (U(rng) + 1.0), cx = 50 * U(rng), cy = 50 * U(rng), z0 = 5 * U(rng);
    double a[5], b[5], total = 0;
    for (int k = 1; k <= 4; ++k) { a[k] = U(rng); b[k] = U(rng); total += std::abs(a[k]) + std::abs(b[k]); }
    const double amp = 0.35 * (0.5 + 0.5 * std::abs(U(rng))) / total;
    const double zc = U(rng), zs = U(rng);
    const int n = 30 + static_cast<int>(40 * (U(rng) + 1.0));
    std::vector<Vec3> v;
    for (int i = 0; i < n; ++i) {
      const double t = 2 * M_PI * (i + 0.3 * U(rng)) / n;
      double r = 1;
      for (int k = 1; k <= 4; ++k) r += amp * (a[k] * std::cos(k * t) + b[k] * std::sin(k * t));
      r *= R0;
      v.emplace_back(cx + r * std::cos(t) + noise(rng), cy + r * std::sin(t) + noise(rng),
                     z0 + 0.5 * zc * std::cos(t) + 0.5 * zs * std::sin(2 * t) + noise(rng));
    }
    if (seed % 2) std::shuffle(v.begin(), v.end(), rng);
    const auto pts = rows(v);
    FitParams p;
    p.tolerance = 0.08;
    const FitResult f = fit_curve(pts, p, "seed " + std::to_string(seed));
    ASSERT_TRUE(f.within_tolerance) << "seed " << seed << ": " << f.max_distance;
    expect_certified(f, pts, p.tolerance);
    expect_distances_match_reference(f, pts, "seed " + std::to_string(seed));
    const io::Scenario sc = scenario_of(f, "random");
    CheckOptions co;
    co.pairs = 500;
    const CheckReport r = check_scenario(sc, co);
    expect_single_minimum(f, r.critical_points);
    EXPECT_TRUE(r.ok()) << "seed " << seed << "\n" << report_text(r);
  }
}

// A U-shaped building (examples/sites/ushape.csv: 12 x 10 m, a courtyard
// 4 x 6 m open to +y; not star-shaped): the blob model, every sample
// certified within the tolerance, alpha1 < 0 inside (the arms, the base)
// and > 0 in the courtyard and far out, no attracting critical point (the
// check's finder), and the written scenario passes the check. The polar
// model refuses it.
TEST(Fit, AUShapedBuildingGetsTheBlobModelAndPassesTheCheck) {
  const std::string path = std::string(PERIMETER_SOURCE_DIR) + "/examples/sites/ushape.csv";
  const auto pts = read_site_csv(path);
  FitParams p;
  const FitResult f = fit_curve(pts, p, path);
  EXPECT_EQ(f.model, FitModel::blobs);
  ASSERT_TRUE(f.within_tolerance) << f.max_distance;
  EXPECT_GE(f.blobs, 3);
  expect_certified(f, pts, p.tolerance);
  const auto a1 = curve::make_expression_function(f.alpha1);
  auto alpha1 = [&](double x, double y) { return a1->eval_grad(30.0 + x, 5.0 + y).value; };  // the site's frame
  for (const auto& [x, y] : {std::pair{2.0, 7.0}, std::pair{10.0, 7.0}, std::pair{6.0, 2.0}, std::pair{1.5, 1.5}})
    EXPECT_LT(alpha1(x, y), 0.0) << x << ", " << y;  // the left arm, the right arm, the base, a corner
  for (const auto& [x, y] : {std::pair{6.0, 7.5}, std::pair{6.0, 12.0}, std::pair{-5.0, 5.0}, std::pair{60.0, -40.0}})
    EXPECT_GT(alpha1(x, y), 0.0) << x << ", " << y;  // the courtyard, its opening, beside, far out
  const io::Scenario sc = scenario_of(f, "ushape");
  CheckOptions co;
  co.pairs = 800;
  const CheckReport r = check_scenario(sc, co);
  EXPECT_FALSE(r.critical_points.empty());
  for (const CriticalPoint& cp : r.critical_points) {
    EXPECT_NE(cp.effect, "attracting") << cp.kind << " at " << cp.p.transpose();
    EXPECT_NE(cp.effect, "on Gamma") << cp.kind << " at " << cp.p.transpose();
  }
  EXPECT_TRUE(r.ok()) << report_text(r);
  FitParams polar;
  polar.model = FitModel::polar;
  try {
    (void)fit_curve(pts, polar, path);
    ADD_FAILURE() << "the polar model fitted a U";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("not star-shaped"), std::string::npos) << e.what();
  }
}

std::string thrown(const std::function<void()>& f) {
  try {
    f();
  } catch (const InputError& e) {
    return e.what();
  }
  return "(no error)";
}

// FitTeamParams holds the controller's own TeamParams and RobotParams: every
// field set reaches the scenario (and v_max the duration); the defaults write
// what `perimeter fit` always wrote.
TEST(Fit, GivenStartsAreWrittenExactlyAndCheckedAgainstAssumption1) {
  std::vector<Vec3> v;
  for (int i = 0; i < 40; ++i) v.emplace_back(5 * std::cos(2 * M_PI * i / 40), 5 * std::sin(2 * M_PI * i / 40), 1.0);
  const FitResult f = fit_curve(rows(v), FitParams{}, "circle");
  ASSERT_TRUE(f.within_tolerance);
  FitTeamParams tp;
  tp.starts = {Vec3(7.125, 0.0, 1.0), Vec3(-6.0, 0.1234567890123, 1.0), Vec3(0.0, 5.0, 2.5)};
  tp.starts_source = "starts.csv";
  const FitTeam team = make_fit_team(f, tp, "circle");
  ASSERT_TRUE(team.given);
  ASSERT_EQ(team.starts.size(), 3u);
  // The farthest start is 2.125 m from Gamma (the radius-5 circle at z = 1;
  // the others 1 and 1.5 m): ceil(4 * 2.125 / 0.2 + 30) = ceil(72.5) = 73 s.
  EXPECT_EQ(team.duration, 73.0);
  const io::Scenario sc = io::parse_scenario(fit_scenario_yaml(f, tp, team, "circle", "circle"), "circle");
  ASSERT_EQ(sc.robots.size(), 3u);
  for (std::size_t i = 0; i < 3; ++i) EXPECT_EQ(sc.robots[i].position, tp.starts[i]) << i;  // bit for bit

  FitTeamParams close = tp;
  close.starts[1] = Vec3(7.5, 0.5, 1.0);  // 0.625 m from start 0 < 2 r~ + eps = 1.3 m
  EXPECT_THROW(make_fit_team(f, close, "circle"), InputError);
  FitTeamParams disagree = tp;
  disagree.robots = 4;
  EXPECT_THROW(make_fit_team(f, disagree, "circle"), InputError);
  FitTeamParams many;
  for (int k = 0; k < 30; ++k) many.starts.emplace_back(8 * std::cos(2 * M_PI * k / 30), 8 * std::sin(2 * M_PI * k / 30), 1.0);
  EXPECT_THROW(make_fit_team(f, many, "circle"), InputError);  // 30 > floor(31.4 / 1.3) = 24
}

TEST(Fit, TheTeamParametersAreWrittenToTheScenario) {
  std::vector<Vec3> v;
  for (int i = 0; i < 40; ++i) v.emplace_back(5 * std::cos(2 * M_PI * i / 40), 5 * std::sin(2 * M_PI * i / 40), 1.0);
  const FitResult f = fit_curve(rows(v), FitParams{}, "circle");
  ASSERT_TRUE(f.within_tolerance);
  const FitTeamParams defaults;
  const std::string plain = fit_scenario_yaml(f, defaults, make_fit_team(f, defaults, "circle"), "circle", "circle");
  EXPECT_NE(plain.find("control:\n  v_max: 0.2\n  saturation: clip\nsimulation:"), std::string::npos) << plain;
  // The team's numbers in their shortest exact form (they read back bit for bit).
  EXPECT_NE(plain.find("  augmented_radius: 0.6\n  epsilon: 0.1\n  defaults: {radius: 0.25, sensing_radius: 1.4}\n"),
            std::string::npos)
      << plain;

  FitTeamParams tp;
  tp.team.augmented_radius = 0.5;
  tp.team.epsilon = 0.2;
  tp.team.v_max = 0.05;
  tp.team.saturation = control::Saturation::scaled;
  tp.team.priority_tolerance = 0.05;
  tp.robot = {0.2, 1.5};
  const FitTeam team = make_fit_team(f, tp, "circle");
  EXPECT_EQ(team.duration, 150.0);  // 4 (offset + 0.5) / v_max + 30
  const io::Scenario sc = io::parse_scenario(fit_scenario_yaml(f, tp, team, "circle", "circle"), "circle");
  EXPECT_EQ(sc.team.augmented_radius, 0.5);
  EXPECT_EQ(sc.team.epsilon, 0.2);
  EXPECT_EQ(sc.team.v_max, 0.05);
  EXPECT_EQ(sc.team.saturation, control::Saturation::scaled);
  EXPECT_EQ(sc.team.priority_tolerance, 0.05);
  EXPECT_EQ(sc.simulation.duration, 150.0);
  ASSERT_EQ(sc.robots.size(), team.starts.size());
  for (const auto& r : sc.robots) {
    EXPECT_EQ(r.params.radius, 0.2);
    EXPECT_EQ(r.params.sensing_radius, 1.5);
  }
}

TEST(Fit, BadSamplesAreRefusedWithTheLine) {
  EXPECT_NE(thrown([] { parse_site_csv("x,y,z\n1,2,3\n1,nan,3\n", "p.csv"); }).find("p.csv:3: field y: expected a finite number"),
            std::string::npos);
  EXPECT_NE(thrown([] { parse_site_csv("x,y,z\n1,2,3\n1,2\n", "p.csv"); }).find("p.csv:3: expected 3 fields"), std::string::npos);
  EXPECT_NE(thrown([] { parse_site_csv("1,2,3\n4,b,6\n", "p.csv"); }).find("p.csv:2: field y: expected a number, got 'b'"),
            std::string::npos);
  auto circle = [](int n, double arc) {
    std::vector<Vec3> v;
    for (int i = 0; i < n; ++i) {
      const double t = arc * i / n;
      v.emplace_back(3 * std::cos(t), 3 * std::sin(t), 0.0);
    }
    return v;
  };
  const FitParams p;
  EXPECT_NE(thrown([&] { fit_curve(rows(circle(5, 2 * M_PI)), p, "c"); }).find("at least 6"), std::string::npos);
  auto dup = circle(20, 2 * M_PI);
  dup.push_back(dup[4]);
  EXPECT_NE(thrown([&] { fit_curve(rows(dup), p, "c"); }).find("c:22: the same point as line 6"), std::string::npos);
  std::vector<Vec3> line;
  for (int i = 0; i < 10; ++i) line.emplace_back(i, 2 * i, 0);
  EXPECT_NE(thrown([&] { fit_curve(rows(line), p, "c"); }).find("lie on one line"), std::string::npos);
  // Half a circle: the closing chord is 6 m against 0.47 m spacing.
  EXPECT_NE(thrown([&] { fit_curve(rows(circle(20, M_PI)), p, "c"); }).find("do not close"), std::string::npos);
  // A C-shaped band (an annulus sector of 300 degrees): no point sees all of it.
  std::vector<Vec3> c;
  for (int i = 0; i <= 60; ++i) {
    const double t = (5.0 / 3.0) * M_PI * i / 60;
    c.emplace_back(5 * std::cos(t), 5 * std::sin(t), 0);
  }
  c.emplace_back(4 * std::cos(5.0 / 3.0 * M_PI), 4 * std::sin(5.0 / 3.0 * M_PI), 0);  // the ends, closed
  for (int i = 60; i >= 0; --i) {
    const double t = (5.0 / 3.0) * M_PI * i / 60;
    c.emplace_back(3 * std::cos(t), 3 * std::sin(t), 0);
  }
  c.emplace_back(4, 0, 0);
  FitParams polar = p;
  polar.model = FitModel::polar;
  EXPECT_NE(thrown([&] { fit_curve(rows(c), polar, "c"); }).find("not star-shaped"), std::string::npos);
  FitModel m = FitModel::polar;
  EXPECT_FALSE(parse_fit_model("spline", m));
  EXPECT_EQ(m, FitModel::polar);  // untouched
  for (const FitModel w : {FitModel::automatic, FitModel::polar, FitModel::blobs}) {
    EXPECT_TRUE(parse_fit_model(to_string(w), m));
    EXPECT_EQ(m, w);
  }
}

}  // namespace
}  // namespace perimeter::analysis
