// SPDX-License-Identifier: MIT
// Even spacing along Gamma (docs/spacing.md): the law and its ring
// (control/spacing.hpp) against brute-force and hand-derived oracles, then
// whole runs (kinematic and quadrotor) from seeded random starts, and robots
// that fail mid-run (`failures:`).
#include <gtest/gtest.h>

#include <algorithm>
#include <bit>
#include <cstdint>
#include <cmath>
#include <complex>
#include <limits>
#include <numbers>
#include <sstream>
#include <string>
#include <vector>

#include "perimeter/control/spacing.hpp"
#include "perimeter/core/error.hpp"
#include "perimeter/core/random.hpp"
#include "perimeter/curve/arc_length.hpp"
#include "perimeter/io/scenario.hpp"
#include "perimeter/io/scenario_run.hpp"
#include "perimeter/sim/body_registry.hpp"
#include "perimeter/sim/simulation.hpp"
#include "perimeter/sim/spacing_ring.hpp"
#include "perimeter/sim/swarm_engine.hpp"

namespace perimeter {
namespace {

using control::PhaseMessage;
using control::RingNeighbours;
using control::SpacingParams;

constexpr double kPi = std::numbers::pi;

// ---- the law on phases alone ----

// Oracle for select_ring: the fresh others sorted by (s, id); i's successor
// is the first after (s_i, id_i) in that order (wrapping), its predecessor
// the last before it (wrapping).
RingNeighbours brute_ring(int id, double s, double L, double now, double timeout, double speed,
                          const std::vector<PhaseMessage>& m_in) {
  std::vector<PhaseMessage> m = m_in;  // at the expected phases
  for (PhaseMessage& x : m) x.s = control::expected_phase(x, now, speed, L);
  std::vector<std::size_t> fresh;
  for (std::size_t k = 0; k < m.size(); ++k) {
    if (m[k].id != id && now - m[k].stamp <= timeout) fresh.push_back(k);
  }
  RingNeighbours r;
  r.fresh = static_cast<int>(fresh.size());
  if (fresh.empty()) return r;
  const auto key_less = [&](std::size_t a, std::size_t b) {
    return m[a].s < m[b].s || (m[a].s == m[b].s && m[a].id < m[b].id);
  };
  std::sort(fresh.begin(), fresh.end(), key_less);
  const auto after_i = [&](std::size_t k) { return s < m[k].s || (s == m[k].s && id < m[k].id); };
  std::size_t first_after = fresh.size();
  for (std::size_t p = 0; p < fresh.size(); ++p) {
    if (after_i(fresh[p])) {
      first_after = p;
      break;
    }
  }
  const std::size_t succ = first_after < fresh.size() ? fresh[first_after] : fresh.front();
  const std::size_t pred = first_after > 0 ? fresh[first_after - 1] : fresh.back();
  r.successor = static_cast<std::ptrdiff_t>(succ);
  r.predecessor = static_cast<std::ptrdiff_t>(pred);
  r.gap_ahead = control::cyclic_ahead(s, m[succ].s, L);
  r.gap_behind = fresh.size() == 1 ? L - r.gap_ahead : control::cyclic_ahead(m[pred].s, s, L);
  return r;
}

// Given random message sets (some stale, some with equal phases), when each
// robot selects its ring, then it is the brute-force ring, and the ring is
// consistent: i's successor has i as its predecessor.
TEST(SpacingLaw, RingMatchesSortedOrderOnRandomSets) {
  random::Stream rng(20261220);
  const double L = 10.0, now = 5.0, timeout = 1.0;
  for (int trial = 0; trial < 2000; ++trial) {
    const int n = 1 + static_cast<int>(rng.uniform() * 9);
    std::vector<PhaseMessage> m(static_cast<std::size_t>(n));
    for (int k = 0; k < n; ++k) {
      const double s = rng.uniform() < 0.2 ? 2.5 : L * rng.uniform();  // exact ties of s are frequent
      const double age = rng.uniform() < 0.25 ? 1.5 : 0.02;            // a quarter stale
      m[static_cast<std::size_t>(k)] = PhaseMessage{3 * k + 1, s, now - age};
    }
    for (int k = 0; k < n; ++k) {
      const PhaseMessage& own = m[static_cast<std::size_t>(k)];
      const double speed = trial % 2 == 0 ? 0.0 : 0.15;
      const RingNeighbours got = control::select_ring(own.id, own.s, L, now, timeout, speed, m);
      const RingNeighbours want = brute_ring(own.id, own.s, L, now, timeout, speed, m);
      ASSERT_EQ(got.fresh, want.fresh);
      ASSERT_EQ(got.successor, want.successor);
      ASSERT_EQ(got.predecessor, want.predecessor);
      ASSERT_EQ(got.gap_ahead, want.gap_ahead);
      ASSERT_EQ(got.gap_behind, want.gap_behind);
      if (got.fresh >= 2 && now - own.stamp <= timeout && speed == 0.0) {  // i is fresh itself: the ring is mutual
        const PhaseMessage& succ = m[static_cast<std::size_t>(got.successor)];
        const RingNeighbours back = control::select_ring(succ.id, succ.s, L, now, timeout, speed, m);
        EXPECT_EQ(m[static_cast<std::size_t>(back.predecessor)].id, own.id);
      }
    }
  }
}

// Given random message sets of 1 to 300 robots (stale ones, exact phase
// ties, phases wrapped past L by the expected advance), when every ring is
// taken from the sorted index (sim::RingIndex, O(log n) a robot: what
// SpacingRing uses), then it is control::select_ring's ring bit for bit, for
// the robots that sent and for a receiver that never sent (own = -1).
TEST(SpacingLaw, SortedRingIndexIsSelectRingBitForBit) {
  random::Stream rng(20261221);
  const double L = 7.5, timeout = 1.0;
  sim::RingIndex index;
  for (int trial = 0; trial < 400; ++trial) {
    const std::size_t n = 1 + rng.below(trial % 4 == 0 ? 300 : 12);
    const double now = 3.0 + rng.uniform();
    std::vector<PhaseMessage> m(n);
    for (std::size_t k = 0; k < n; ++k) {
      const double u = rng.uniform();
      const double s = u < 0.2 ? 2.5 : (u < 0.3 ? L - 1e-3 : L * rng.uniform());  // ties; near the wrap
      const double age = rng.uniform() < 0.25 ? 1.0 + rng.uniform() : 0.02 * rng.below(3);
      m[k] = PhaseMessage{static_cast<int>(5 * k + 2), s, now - age};
    }
    const double speed = trial % 3 == 0 ? 0.0 : 0.15;
    index.build(m, now, timeout, speed, L);
    auto same = [](const RingNeighbours& a, const RingNeighbours& b) {
      return a.fresh == b.fresh && a.successor == b.successor && a.predecessor == b.predecessor &&
             std::bit_cast<std::uint64_t>(a.gap_ahead) == std::bit_cast<std::uint64_t>(b.gap_ahead) &&
             std::bit_cast<std::uint64_t>(a.gap_behind) == std::bit_cast<std::uint64_t>(b.gap_behind);
    };
    for (std::size_t k = 0; k < n; ++k) {
      // The receiver's own phase now: its message's, or a fresh one (a tie with some message's, at times)
      const double s = rng.uniform() < 0.5 ? m[k].s : (rng.uniform() < 0.2 ? 2.5 : L * rng.uniform());
      const RingNeighbours want = control::select_ring(m[k].id, s, L, now, timeout, speed, m);
      const RingNeighbours got = index.select(m[k].id, s, static_cast<std::ptrdiff_t>(k));
      ASSERT_TRUE(same(got, want)) << "trial " << trial << " robot " << k;
    }
    const double s = L * rng.uniform();  // a robot that has not sent yet
    ASSERT_TRUE(same(index.select(999999, s, -1), control::select_ring(999999, s, L, now, timeout, speed, m)));
  }
}

// Given N robots at s_i = i L / N (all fresh), then every speed is v_c (up to
// the rounding of the gaps): even spacing is a fixed point of the law.
TEST(SpacingLaw, EvenSpacingIsAFixedPoint) {
  SpacingParams p;
  for (int n = 2; n <= 12; ++n) {
    const double L = 10.2414;
    std::vector<PhaseMessage> m;
    for (int i = 0; i < n; ++i) m.push_back(PhaseMessage{i, L * i / n, 0.0});
    for (int i = 0; i < n; ++i) {
      const RingNeighbours r = control::select_ring(i, L * i / n, L, 0.0, 1.0, p.nominal_speed, m);
      EXPECT_NEAR(r.gap_ahead, L / n, 1e-12);
      EXPECT_NEAR(r.gap_behind, L / n, 1e-12);
      EXPECT_NEAR(control::spacing_speed(r, p), p.nominal_speed, 1e-12) << "n = " << n << ", i = " << i;
    }
  }
  // Alone: the nominal speed.
  EXPECT_EQ(control::spacing_speed(RingNeighbours{}, p), p.nominal_speed);
}

// The linearised rate (spacing_speed's comment): robots that move exactly at
// their law speed (s_i <- s_i + dt sigma_i, the neighbours' phases one step
// old), started in ring mode m = 1, keep the mode's shape and shrink its
// amplitude each step by the dominant root of z^2 - (1 - a) z - a cos(theta) = 0,
// a = k dt, theta = 2 pi / N. Derivation: sigma_i = v_c + (k/2)(s_{i+1}(n-1)
// + s_{i-1}(n-1) - 2 s_i(n)), and s_i = x_n e^{j theta i} gives
// x_{n+1} = x_n + a (cos(theta) x_{n-1} - x_n).
TEST(SpacingLaw, PerturbationDecaysAtTheDerivedRate) {
  SpacingParams p;
  p.gain = 0.5;
  const double dt = 0.02, L = 12.0, amp = 0.05;
  for (const int n : {2, 3, 6, 10}) {
    const double theta = 2.0 * kPi / n, a = p.gain * dt;
    // Dominant root of z^2 - (1 - a) z - a cos(theta).
    const double b = 1.0 - a, c = -a * std::cos(theta);
    const double z = 0.5 * (b + std::sqrt(b * b - 4.0 * c));
    std::vector<double> s(static_cast<std::size_t>(n));
    for (int i = 0; i < n; ++i) s[static_cast<std::size_t>(i)] = L * i / n + amp * std::cos(theta * i);
    std::vector<PhaseMessage> heard;  // the previous step's broadcasts
    const auto mode_amplitude = [&](const std::vector<double>& ph, double t) {
      // Offsets from the ideal positions after removing the common drift v_c t.
      double re = 0.0;
      for (int i = 0; i < n; ++i) {
        double e = ph[static_cast<std::size_t>(i)] - (L * i / n + p.nominal_speed * t);
        e -= L * std::round(e / L);
        re += e * std::cos(theta * i);
      }
      return re * 2.0 / n / (n == 2 ? 2.0 : 1.0);
    };
    const int steps = 600;
    double amp_100 = 0.0, amp_600 = 0.0;  // later the amplitude nears the phases' rounding
    for (int k = 0; k <= steps; ++k) {
      const double t = k * dt;
      std::vector<double> speed(static_cast<std::size_t>(n), p.nominal_speed);
      for (int i = 0; i < n; ++i) {
        const RingNeighbours r =
            control::select_ring(i, s[static_cast<std::size_t>(i)], L, t, 1.0, p.nominal_speed, heard);
        speed[static_cast<std::size_t>(i)] = control::spacing_speed(r, p);
        EXPECT_GT(speed[static_cast<std::size_t>(i)], p.min_speed);  // the linear regime: no clamp
        EXPECT_LT(speed[static_cast<std::size_t>(i)], p.max_speed);
      }
      if (k == 100) amp_100 = mode_amplitude(s, t);
      if (k == 600) amp_600 = mode_amplitude(s, t);
      heard.clear();
      for (int i = 0; i < n; ++i) heard.push_back(PhaseMessage{i, s[static_cast<std::size_t>(i)], t});
      for (int i = 0; i < n; ++i) {
        double& si = s[static_cast<std::size_t>(i)];
        si += dt * speed[static_cast<std::size_t>(i)];
        if (si >= L) si -= L;
      }
    }
    const double measured = std::pow(amp_600 / amp_100, 1.0 / 500.0);
    EXPECT_NEAR(measured, z, 1e-9) << "n = " << n;
    // And the continuous-time rate k (1 - cos(2 pi / N)) it approximates to
    // O(k dt) (here 0.01: within 3%; the delay makes modes with cos(theta) < 0 a little faster).
    EXPECT_NEAR(-std::log(measured) / dt, p.gain * (1.0 - std::cos(theta)), 0.03 * p.gain * (1.0 - std::cos(theta)))
        << "n = " << n;
  }
}

// ---- whole runs ----

const char* kPaperCurve = "{preset: paper}";
const char* kEllipse = "{alpha1: \"x^2/9 + y^2/4 - 1\", phi: \"0.2*x\"}";  // the 6 x 4 m ellipse, tilted
const char* kCircle = "{alpha1: \"x^2 + y^2 - 9\", phi: \"0\"}";

std::string random_team(const char* curve, int n, int seed, double radius, double z, double duration,
                        const std::string& extra, const std::string& model = "kinematic") {
  std::ostringstream os;
  os << "curve: " << curve << "\nteam:\n  augmented_radius: 0.6\n  epsilon: 0.1\n"
     << "  defaults: {radius: 0.3, sensing_radius: 1.4}\n"
     << "  generate: {layout: random, count: " << n << ", radius: " << radius << ", center: [0, 0, " << z
     << "], seed: " << seed << ", z_range: [" << z - 0.5 << ", " << z + 0.5 << "]}\n"
     << "simulation: {model: " << model << ", duration: " << duration << "}\n"
     << "spacing: {enabled: true}\n"
     << extra;
  return os.str();
}

// Gaps between consecutive robots along the loop (true positions), as
// fractions of L / n_alive.
struct Gaps {
  double max_ratio = 0.0, min_ratio = 0.0;
};

Gaps gaps_of(const curve::ArcLength& arc, std::span<const Vec3> q, const std::vector<bool>& skip) {
  std::vector<double> s;
  for (std::size_t i = 0; i < q.size(); ++i) {
    if (!skip.empty() && skip[i]) continue;
    s.push_back(arc.project(q[i]).s);
  }
  std::sort(s.begin(), s.end());
  const double L = arc.length(), ideal = L / static_cast<double>(s.size());
  Gaps g{0.0, std::numeric_limits<double>::infinity()};
  for (std::size_t k = 0; k < s.size(); ++k) {
    const double gap = k + 1 < s.size() ? s[k + 1] - s[k] : s.front() + L - s[k];
    g.max_ratio = std::max(g.max_ratio, gap / ideal);
    g.min_ratio = std::min(g.min_ratio, gap / ideal);
  }
  return g;
}

// Records the worst gap ratios over the states from t_from on.
class GapObserver : public sim::StepObserver {
 public:
  GapObserver(const curve::ArcLength& arc, double t_from, std::vector<bool> skip)
      : arc_(arc), t_from_(t_from), skip_(std::move(skip)) {}
  void on_state(std::size_t, double t, const sim::SwarmView& view, const metrics::StepMetrics&) override {
    if (t < t_from_ || view.positions.empty()) return;
    const Gaps g = gaps_of(arc_, view.positions, skip_);
    worst.max_ratio = std::max(worst.max_ratio, g.max_ratio);
    worst.min_ratio = std::min(worst.min_ratio, g.min_ratio);
    ++states;
  }
  Gaps worst{0.0, std::numeric_limits<double>::infinity()};
  int states = 0;

 private:
  const curve::ArcLength& arc_;
  double t_from_;
  std::vector<bool> skip_;
};

struct RunResult {
  metrics::RunSummary summary;
  Gaps gaps;
};

RunResult run_spaced(const io::Scenario& sc, double t_from, std::vector<bool> skip = {}, unsigned threads = 1) {
  const sim::BodySetup setup = io::body_setup(sc, threads);  // what `perimeter run` flies
  auto bodies = sim::make_body_model(control::Controller(sc.curve, sc.team), setup);
  const curve::ArcLength& arc = *sc.spacing_arc;
  GapObserver obs(arc, t_from, std::move(skip));
  RunResult r;
  r.summary = sim::run(*bodies, sc.simulation, &obs, 25);
  r.gaps = obs.worst;
  EXPECT_GT(obs.states, 0);
  return r;
}

// Given robots on a circle of radius 3 (L = 6 pi, free: 3.14 m apart > R),
// displaced along it in ring mode m = 1 by 5 cm, when the kinematic engine
// flies them with spacing, then the mode decays at the law's linearised
// rate k (1 - cos(2 pi / N)) (the kinematic robots move at sigma_i along
// Gamma: v = kappa t with kappa = sigma / |t|, not clipped).
TEST(SpacingRun, CircleModeDecaysAtTheLinearisedRate) {
  const int n = 6;
  const double R0 = 3.0, amp = 0.05;
  std::ostringstream os;
  os.precision(17);
  os << "curve: " << kCircle << "\nteam:\n  augmented_radius: 0.6\n  epsilon: 0.1\n  robots:\n";
  for (int i = 0; i < n; ++i) {
    // Clockwise or not, the mode is a displacement along the loop: angle offset amp / R0.
    const double a = 2.0 * kPi * i / n + amp / R0 * std::cos(2.0 * kPi * i / n);
    os << "    - {id: " << i << ", position: [" << R0 * std::cos(a) << ", " << R0 * std::sin(a) << ", 0]}\n";
  }
  os << "simulation: {duration: 30}\nspacing: {enabled: true, gain: 0.5}\n";
  const io::Scenario sc = io::parse_scenario(os.str(), "circle.yaml");
  const curve::ArcLength& arc = *sc.spacing_arc;
  // The spread of the gaps (max - min) of a pure mode m = 1 is proportional to its amplitude.
  class Spread : public sim::StepObserver {
   public:
    explicit Spread(const curve::ArcLength& a) : arc(a) {}
    void on_state(std::size_t, double t, const sim::SwarmView& view, const metrics::StepMetrics&) override {
      if (view.positions.empty()) return;
      const Gaps g = gaps_of(arc, view.positions, {});
      const double spread = (g.max_ratio - g.min_ratio) * arc.length() / 6.0;
      if (std::abs(t - 5.0) < 1e-9) at5 = spread;
      if (std::abs(t - 15.0) < 1e-9) at15 = spread;
    }
    const curve::ArcLength& arc;
    double at5 = 0.0, at15 = 0.0;
  } obs(arc);
  sim::BodySetup setup;
  setup.robots = sc.robots;
  setup.spacing = sc.spacing.resolve(sc.team.v_max);
  setup.spacing_arc = sc.spacing_arc;
  auto bodies = sim::make_body_model(control::Controller(sc.curve, sc.team), setup);
  (void)sim::run(*bodies, sc.simulation, &obs, 50);
  ASSERT_GT(obs.at15, 0.0);
  const double rate = std::log(obs.at5 / obs.at15) / 10.0;
  const double want = 0.5 * (1.0 - std::cos(2.0 * kPi / n));  // 0.25 /s
  EXPECT_NEAR(rate, want, 0.05 * want) << "spread at 5 s " << obs.at5 << ", at 15 s " << obs.at15;
}

struct CurveCase {
  const char* name;
  const char* curve;
  double radius, z;  // the random starts: a disc about the curve
  int n;
};

class SpacingFromRandomStarts : public ::testing::TestWithParam<std::tuple<int, int>> {};

// Given seeded random starts (3 seeds) on the paper's curve (4 robots) and
// the ellipse (6 robots), when the kinematic team flies 150 s with
// spacing, then it converges (every V_i <= 1e-4 at the end), no bodies
// touch, and over the last 30 s every gap is within 5% of L / N.
TEST_P(SpacingFromRandomStarts, ReachEvenSpacing) {
  const CurveCase cases[] = {{"paper", kPaperCurve, 3.0, -1.0, 4}, {"ellipse", kEllipse, 4.0, 0.5, 6}};
  const auto [which, seed] = GetParam();
  const CurveCase& c = cases[which];
  const io::Scenario sc = io::parse_scenario(random_team(c.curve, c.n, seed, c.radius, c.z, 150, ""), "spaced.yaml");
  const RunResult r = run_spaced(sc, 120.0);
  EXPECT_TRUE(r.summary.converged) << c.name << " seed " << seed << ": final max V " << r.summary.final_max_V;
  EXPECT_EQ(r.summary.collisions, 0u);
  EXPECT_LE(r.gaps.max_ratio, 1.05) << c.name << " seed " << seed;
  EXPECT_GE(r.gaps.min_ratio, 0.95) << c.name << " seed " << seed;
}

INSTANTIATE_TEST_SUITE_P(PaperAndEllipse, SpacingFromRandomStarts,
                         ::testing::Combine(::testing::Values(0, 1), ::testing::Values(1, 2, 3)));

// Given 23 robots on a circle of radius 5.02 m (L / N = 1.371 m < R = 1.4 m:
// each detects the robot ahead at the chord d = 2 a sin(pi / 23) = 1.368 m,
// and Def. 3 slows it to delta = (d^2 - 1.3^2) / (1.4^2 - 1.3^2) = 0.673),
// started along the circle with gaps +-20 % off even, when spacing is on
// without a nominal speed, then the reader lowers v_c below 0.75 v_max to
// 0.9 delta max_speed (a note says why), and the team reaches it: the
// phase rate of every robot over the last 60 s is within 3 % of v_c, the
// gaps within 3 % of L / N, the worst idle time of the run's surveillance
// (from 200 s, once re-spaced) within 5 % of L / (N v_c); it converges,
// with no collision. With v_c given at the old default 0.15 (above delta
// max_speed = 0.135) the team falls short of it.
TEST(SpacingRun, NearTheCapacityBoundTheDefaultSpeedIsOneTheTeamReaches) {
  const int n = 23;
  const double a = 5.02, d = 2 * a * std::sin(kPi / n);
  const double delta = (d * d - 1.3 * 1.3) / (1.4 * 1.4 - 1.3 * 1.3);  // Def. 3
  auto scenario = [&](const std::string& extra) {
    std::ostringstream os;
    os.precision(17);
    os << "curve: {alpha1: \"x^2 + y^2 - " << a * a << "\", phi: \"0\"}\nteam:\n  augmented_radius: 0.6\n  epsilon: 0.1\n"
       << "  defaults: {radius: 0.3, sensing_radius: 1.4}\n  robots:\n";
    double th = 0.0;
    for (int i = 0; i < n; ++i) {
      os << "    - {id: " << i << ", position: [" << a * std::cos(th) << ", " << a * std::sin(th) << ", 0]}\n";
      // gaps alternately 1.2 and 0.8 times even (the last one closes the loop), all > 2 r~ + eps
      th += 2 * kPi / n * (i % 2 == 0 ? 1.1 : 0.9);
    }
    os << "simulation: {duration: 300}\nsurveillance: {from: 200}\nspacing: {enabled: true" << extra << "}\n";
    return io::parse_scenario(os.str(), "dense.yaml");
  };
  const io::Scenario sc = scenario("");
  const double vc = sc.spacing.resolve(sc.team.v_max).nominal_speed;
  EXPECT_NEAR(vc, 0.9 * delta * 0.2, 2e-3 * vc);
  ASSERT_EQ(sc.notes.size(), 1u);
  EXPECT_NE(sc.notes[0].find("spacing.nominal_speed"), std::string::npos) << sc.notes[0];
  // Written resolved: the run folder's scenario.yaml reads back the same v_c, with no note.
  const io::Scenario back = io::parse_scenario(io::to_yaml(sc), "back.yaml");
  EXPECT_EQ(back.spacing.resolve(back.team.v_max).nominal_speed, vc);
  EXPECT_TRUE(back.notes.empty());

  const curve::ArcLength& arc = *sc.spacing_arc;
  class PhaseRate : public sim::StepObserver {
   public:
    explicit PhaseRate(const curve::ArcLength& a) : arc(a) {}
    void on_state(std::size_t, double t, const sim::SwarmView& view, const metrics::StepMetrics&) override {
      if (view.positions.empty() || t < 240.0) return;
      std::vector<double> s;
      for (const Vec3& q : view.positions) s.push_back(arc.project(q).s);
      if (!last.empty()) {
        for (std::size_t i = 0; i < s.size(); ++i) travelled[i] += arc.ahead(last[i], s[i]);
        span += t - t_last;
      } else {
        travelled.assign(s.size(), 0.0);
      }
      last = s;
      t_last = t;
    }
    const curve::ArcLength& arc;
    std::vector<double> last, travelled;
    double t_last = 0.0, span = 0.0;
  } rate(arc);
  const io::ScenarioRun r = io::run_scenario(sc, &rate, 5, 1);
  EXPECT_TRUE(r.summary.converged) << r.summary.final_max_V;
  EXPECT_EQ(r.summary.collisions, 0u);
  ASSERT_GT(rate.span, 50.0);
  for (std::size_t i = 0; i < rate.travelled.size(); ++i) EXPECT_NEAR(rate.travelled[i] / rate.span, vc, 0.03 * vc) << "robot " << i;
  ASSERT_TRUE(r.summary.surveillance && r.summary.surveillance->max_idle && r.summary.surveillance->gap_max_ratio);
  const double ideal = arc.length() / (n * vc);
  EXPECT_LE(*r.summary.surveillance->max_idle, 1.05 * ideal);
  EXPECT_LE(*r.summary.surveillance->gap_max_ratio, 1.03);
  EXPECT_GE(*r.summary.surveillance->gap_min_ratio, 0.97);

  // The old default (given): Def. 3 caps the team near delta max_speed < 0.15.
  const io::Scenario fast = scenario(", nominal_speed: 0.15");
  EXPECT_TRUE(fast.notes.empty());
  const io::ScenarioRun rf = io::run_scenario(fast, nullptr, 50, 1);
  ASSERT_TRUE(rf.summary.surveillance && rf.summary.surveillance->mean_speed);
  EXPECT_LT(*rf.summary.surveillance->mean_speed, 0.95 * 0.15);
}

// Given six hummingbirds through the Sec. 5.2 pipeline (1 mm motion-capture
// noise) from random starts on the paper's curve... with four robots, then
// the quadrotor team also converges without collision and spaces evenly.
TEST(SpacingRun, QuadrotorTeamSpacesEvenly) {
  const io::Scenario sc =
      io::parse_scenario(random_team(kPaperCurve, 4, 2, 3.0, -1.0, 150, "", "quadrotor"), "quad_spaced.yaml");
  const RunResult r = run_spaced(sc, 120.0);
  EXPECT_EQ(r.summary.collisions, 0u);
  EXPECT_LT(r.summary.final_max_V, 1e-2);  // motion-capture noise keeps V_i above the kinematic tolerance
  EXPECT_LE(r.gaps.max_ratio, 1.05);
  EXPECT_GE(r.gaps.min_ratio, 0.95);
}

// Given five robots on the ellipse, when robot 2 leaves the team at
// t = 60 s, then after ring_timeout its ring neighbours drop it, and by the
// end the four others are within 5% of L / 4, with no collision.
TEST(SpacingFailure, TheOthersRespaceForNMinusOne) {
  const io::Scenario sc = io::parse_scenario(
      random_team(kEllipse, 5, 1, 4.0, 0.5, 220, "failures: [{id: 2, at: 60, mode: leave}]\n"), "leave.yaml");
  ASSERT_EQ(sc.failures.size(), 1u);
  std::vector<bool> skip(sc.robots.size(), false);
  std::size_t gone = 0;
  for (std::size_t i = 0; i < sc.robots.size(); ++i) {
    if (sc.robots[i].id == 2) gone = i;
  }
  skip[gone] = true;
  const RunResult r = run_spaced(sc, 190.0, skip);
  EXPECT_EQ(r.summary.collisions, 0u);
  EXPECT_TRUE(r.summary.converged);
  EXPECT_LE(r.gaps.max_ratio, 1.05);
  EXPECT_GE(r.gaps.min_ratio, 0.95);
}

// The ring's degradation step by step on the engine: a robot that stops
// broadcasting stays in its neighbours' rings until its last message is
// older than ring_timeout, then is replaced by the next fresh phase.
TEST(SpacingFailure, RingDropsASilentRobotAfterTheTimeout) {
  const io::Scenario sc = io::parse_scenario(
      random_team(kEllipse, 4, 1, 4.0, 0.5, 1, "failures: [{id: 1, at: 0.5, mode: stop}]\n"), "stop.yaml");
  const control::Controller ctl(sc.curve, sc.team);
  sim::SwarmEngine e(ctl, sc.robots);
  e.set_spacing(sim::SpacingRing(sc.spacing.resolve(sc.team.v_max), *sc.spacing_arc,
                                 {sc.robots[0].id, sc.robots[1].id, sc.robots[2].id, sc.robots[3].id}));
  e.set_failures(sim::FailureSchedule(std::vector<int>{sc.robots[0].id, sc.robots[1].id, sc.robots[2].id,
                                                       sc.robots[3].id},
                                      sc.failures));
  std::size_t failed = 0;
  for (std::size_t i = 0; i < 4; ++i) {
    if (sc.robots[i].id == 1) failed = i;
  }
  const double dt = 0.02;
  ASSERT_EQ(sc.spacing.ring_timeout, 1.0);  // 50 steps: stale from step 24 + 50 + 1 on
  std::vector<metrics::RobotPair> touching;
  const Vec3 q_fail_start = e.position(failed);
  Vec3 q_at_failure{};
  for (int k = 0; k <= 100; ++k) {  // 2 s
    const double t = k * dt;
    (void)e.compute_commands(t, touching);
    if (k == 25) q_at_failure = e.position(failed);
    int hearing_failed = 0;
    for (std::size_t i = 0; i < 4; ++i) {
      if (i == failed) continue;
      const control::RingNeighbours& r = e.spacing().ring(i);
      if (k == 0) {
        EXPECT_EQ(r.fresh, 0);  // nothing heard yet
        continue;
      }
      // Last message of the failed robot: stamp 24 dt (the step before 0.5 s).
      if (k != 74) EXPECT_EQ(r.fresh, k < 74 ? 3 : 2) << "t = " << t;
      hearing_failed += (r.successor == static_cast<std::ptrdiff_t>(failed)) +
                        (r.predecessor == static_cast<std::ptrdiff_t>(failed));
    }
    if (k > 74) EXPECT_EQ(hearing_failed, 0) << "t = " << t;
    if (k > 0 && k < 74) EXPECT_EQ(hearing_failed, 2) << "t = " << t;  // its two ring neighbours
    if (k >= 25) EXPECT_EQ(e.command(failed).v, Vec3::Zero());
    e.advance(dt);
  }
  EXPECT_NE(q_fail_start, q_at_failure);               // it flew until 0.5 s
  EXPECT_EQ(e.position(failed), q_at_failure);         // then held its position
}

// Given a robot that stops on Gamma (mode stop: it holds its position and
// is still sensed), then the others never touch it: Def. 6 gives it
// priority, so the robot behind it yields (rho -> 0 at 2 r~ + eps).
TEST(SpacingFailure, AStoppedRobotIsAnObstacleNotACollision) {
  const io::Scenario sc = io::parse_scenario(
      random_team(kPaperCurve, 4, 3, 3.0, -1.0, 120, "failures: [{id: 0, at: 50}]\n"), "stop.yaml");
  const RunResult r = run_spaced(sc, 0.0);
  EXPECT_EQ(r.summary.collisions, 0u);
  EXPECT_GE(r.summary.min_distance, 2.0 * 0.6);  // never inside 2 r~ (Def. 4's emergency band ends there)
}

// Same seed, same bits on one and two threads (chunks of 2 robots: the
// engine's thread pool does run), with spacing and a failure.
TEST(SpacingRun, SameBitsOnOneAndTwoThreads) {
  const io::Scenario sc = io::parse_scenario(
      random_team(kEllipse, 6, 2, 4.0, 0.5, 8, "failures: [{id: 3, at: 4, mode: leave}]\n"), "det.yaml");
  std::vector<std::vector<Vec3>> finals;
  for (const unsigned threads : {1u, 2u}) {
    sim::EngineOptions o;
    o.threads = threads;
    o.chunk = 2;
    sim::SwarmEngine e(control::Controller(sc.curve, sc.team), sc.robots, o);
    std::vector<int> ids;
    for (const auto& r : sc.robots) ids.push_back(r.id);
    e.set_spacing(sim::SpacingRing(sc.spacing.resolve(sc.team.v_max), *sc.spacing_arc, ids));
    e.set_failures(sim::FailureSchedule(ids, sc.failures));
    (void)sim::run(e, sc.simulation);
    std::vector<Vec3> q;
    for (std::size_t i = 0; i < e.size(); ++i) q.push_back(e.position(i));
    finals.push_back(q);
  }
  for (std::size_t i = 0; i < finals[0].size(); ++i) {
    for (int c = 0; c < 3; ++c) EXPECT_EQ(finals[0][i][c], finals[1][i][c]);
  }
}

// ---- the scenario sections ----

TEST(SpacingScenario, BadValuesNameTheField) {
  const std::string base = random_team(kEllipse, 3, 1, 4.0, 0.5, 10, "");
  const auto error_of = [&](const std::string& spacing) {
    std::string y = base;
    y.replace(y.find("spacing: {enabled: true}"), 24, spacing);
    try {
      (void)io::parse_scenario(y, "s.yaml");
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_NE(error_of("spacing: {enabled: yes please}").find("spacing.enabled: expected true or false"),
            std::string::npos);
  EXPECT_NE(error_of("spacing: {enabled: true, nominal_speed: 0.3}").find("spacing.nominal_speed"), std::string::npos);
  EXPECT_NE(error_of("spacing: {enabled: true, max_speed: 0.25}").find("spacing.max_speed"), std::string::npos);
  EXPECT_NE(error_of("spacing: {enabled: true, min_speed: 0}").find("spacing.min_speed"), std::string::npos);
  EXPECT_NE(error_of("spacing: {enabled: true, gain: 60}").find("spacing.gain"), std::string::npos);
  EXPECT_NE(error_of("spacing: {enabled: true, gain: -1}").find("spacing.gain"), std::string::npos);
  EXPECT_NE(error_of("spacing: {enabled: true, ring_timeout: 0.02}").find("spacing.ring_timeout"), std::string::npos);
  EXPECT_NE(error_of("spacing: {enabled: true, box: [0, 1, 0, 1]}").find("spacing.box"), std::string::npos);
  EXPECT_NE(error_of("spacing: {enabled: true, speed: 1}").find("unknown key 'speed'"), std::string::npos);
  EXPECT_NE(error_of("control: {saturation: normalize}\nspacing: {enabled: true}").find("spacing.enabled: control.saturation normalize"),
            std::string::npos);
  EXPECT_NE(error_of("spacing: {enabled: true}\nfailures: [{id: 7, at: 1}]").find("failures[0].id: no robot"),
            std::string::npos);
  EXPECT_NE(error_of("spacing: {enabled: true}\nfailures: [{id: 0, at: -1}]").find("failures[0].at"), std::string::npos);
  EXPECT_NE(error_of("spacing: {enabled: true}\nfailures: [{id: 0, at: 1, mode: crash}]").find("failures[0].mode"),
            std::string::npos);
}

// The run folder's scenario.yaml: a default (or absent) section writes
// nothing, so existing run folders keep their bytes; a given one writes
// every resolved value and reads back to the same section.
TEST(SpacingScenario, WrittenOnlyWhenNotDefaultAndReadBack) {
  std::string off = random_team(kEllipse, 3, 1, 4.0, 0.5, 10, "");
  std::string none = off;
  off.replace(off.find("spacing: {enabled: true}"), 24, "spacing: {enabled: false, gain: 0.5}");
  none.replace(none.find("spacing: {enabled: true}"), 24, "");
  EXPECT_EQ(io::to_yaml(io::parse_scenario(off, "a.yaml")), io::to_yaml(io::parse_scenario(none, "a.yaml")));
  const io::Scenario on = io::parse_scenario(
      random_team(kEllipse, 3, 1, 4.0, 0.5, 10, "failures: [{id: 1, at: 2.5, mode: leave}]\n"), "b.yaml");
  const std::string text = io::to_yaml(on);
  EXPECT_NE(text.find("spacing:"), std::string::npos);
  const io::Scenario back = io::parse_scenario(text, "b.yaml");
  EXPECT_EQ(io::to_yaml(back), text);
  const control::SpacingParams p = back.spacing.resolve(back.team.v_max);
  EXPECT_TRUE(back.spacing.enabled);
  EXPECT_EQ(p.nominal_speed, 0.75 * 0.2);
  EXPECT_EQ(p.min_speed, 0.5 * 0.75 * 0.2);
  ASSERT_EQ(back.failures.size(), 1u);
  EXPECT_EQ(back.failures[0].mode, config::FailureMode::leave);
  EXPECT_EQ(back.failures[0].at, 2.5);
}

}  // namespace
}  // namespace perimeter
