// SPDX-License-Identifier: MIT
// A campaign's scenario index -> one generated scenario (curve family,
// team, starts), a function of (seed, index) only.
#include "perimeter/campaign/campaign.hpp"
#include "perimeter/campaign/campaign_internal.hpp"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <atomic>
#include <charconv>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <mutex>
#include <numbers>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>
#include <thread>

#include "perimeter/analysis/check.hpp"
#include "perimeter/core/error.hpp"
#include "perimeter/core/random.hpp"
#include "perimeter/io/yaml_reader.hpp"
#include "perimeter/sim/simulation.hpp"

namespace perimeter::campaign {

using namespace detail;  // numbers, Rng, families

// ---------------------------------------------------------------- generation

namespace {

// Polar radius of Gamma in direction theta: the root of alpha1 along the ray
// (every family is star-shaped about the origin, alpha1 < 0 there).
double polar_radius(const curve::Curve& c, double theta) {
  const double cx = std::cos(theta), sy = std::sin(theta);
  auto f = [&](double s) { return c.alpha1().eval_grad(s * cx, s * sy).value; };
  double lo = 0.0, hi = 1.0;
  for (int k = 0; k < 40 && !(f(hi) > 0.0); ++k) { lo = hi; hi *= 2.0; }
  if (!(f(hi) > 0.0)) throw InputError("campaign: the curve does not close around the origin in direction " + num(theta));
  for (int k = 0; k < 100 && hi - lo > 1e-13 * hi; ++k) {
    const double m = 0.5 * (lo + hi);
    (f(m) > 0.0 ? hi : lo) = m;
  }
  return 0.5 * (lo + hi);
}

Vec3 on_curve(const curve::Curve& c, double x, double y) {
  return {x, y, c.phi().eval_grad(x, y).value / c.sigma()};  // eq. (2): alpha2 = 0
}

struct CurveText {
  std::string yaml;  ///< the `curve:` mapping, one line
  std::string params;
  bool symmetric = true;
};

CurveText curve_text(const Family& fam, Rng& rng) {
  std::map<std::string, double> v;
  const FamilyDef* def = find_family(fam.kind);
  CurveText out;
  for (const auto& p : def->params) {  // fixed order: the family's parameter list
    const Range& r = fam.params.at(p.name);
    v[p.name] = p.integer ? static_cast<double>(rng.draw_int(r)) : rng.draw(r);
    out.params += (out.params.empty() ? "" : ";") + std::string(p.name) + "=" + num(v[p.name]);
  }
  auto expr = [&](const std::string& a1, const std::string& phi) {
    out.yaml = "{alpha1: \"" + a1 + "\", phi: \"" + phi + "\", sigma: 1}";
  };
  if (fam.kind == "paper") {
    out.yaml = "{preset: paper, a: " + num(v["a"]) + ", b: " + num(v["b"]) + ", c: " + num(v["c"]) + ", d: " + num(v["d"]) +
               ", e: " + num(v["e"]) + ", scale: " + num(v["scale"]) + "}";
  } else if (fam.kind == "ellipse" || fam.kind == "tilted") {
    const double a = v["a"], b = v["b"], m = round6(std::sqrt(a * b) / 2.0);
    std::string phi = num(v["z"]);
    if (fam.kind == "tilted") {
      phi += " + " + num(v["tilt_x"]) + "*x + " + num(v["tilt_y"]) + "*y";
      out.symmetric = v["tilt_x"] == 0.0 && v["tilt_y"] == 0.0;
    }
    expr("(x^2/" + num(a * a) + " + y^2/" + num(b * b) + " - 1)*" + num(m), phi);
  } else if (fam.kind == "superellipse") {
    const double a = v["a"], b = v["b"], m = round6(std::sqrt(a * b) / 4.0);
    expr("(x^4/" + num(round6(a * a * a * a)) + " + y^4/" + num(round6(b * b * b * b)) + " - 1)*" + num(m), num(v["z"]));
  } else if (fam.kind == "cassini") {
    // ((x^2+y^2)^2 - 2c^2(x^2-y^2) - (a^4 - c^4))/k with a^2 = c^2 + w^2: the
    // waist at x = 0 is 2 w wide; k = 2.5 c^3 keeps |grad alpha1| of order 1.
    const double c = v["c"], w = v["waist"];
    const double c2 = round6(c * c), a2 = c2 + round6(w * w);
    const double a4c4 = round6(a2 * a2 - c2 * c2), k = round6(2.5 * c * c * c);
    expr("((x^2 + y^2)^2 - " + num(round6(2 * c2)) + "*(x^2 - y^2) - " + num(a4c4) + ")/" + num(k), num(v["z"]));
  } else if (fam.kind == "star") {
    const double R = v["R"], e = v["amplitude"];
    const int k = static_cast<int>(v["k"]);
    out.symmetric = k % 2 == 0;
    expr("(x^2 + y^2 - (" + num(R) + "*(1 + " + num(e) + "*cos(" + std::to_string(k) + "*atan2(y, x))))^2)/" + num(round6(2 * R)),
         num(v["z"]));
  }
  return out;
}

}  // namespace

Generated generate(const CampaignSpec& spec, std::size_t index) {
  Generated g;
  g.index = index;
  g.seed = random::splitmix64(random::splitmix64(spec.seed) ^ (0xD1B54A32D192ED03ULL * (index + 1)));
  Rng rng(g.seed);
  // Draws in a fixed order, whatever the values.
  const Family& fam = spec.families[rng.pick(spec.families)];
  const StartKind& start = spec.starts[rng.pick(spec.starts)];
  const std::string saturation = spec.saturation[static_cast<std::size_t>(rng.uniform() * static_cast<double>(spec.saturation.size())) % spec.saturation.size()];
  const double r = rng.draw(spec.radius);
  const double aug = std::max(rng.draw(spec.augmented_factor) * 2.0 * r, 2.0 * r);
  const double raug = std::max(round6(aug), 2.0 * r);  // Def. 2: r~ >= r_i + max_j r_j
  const double eps = rng.draw(spec.epsilon);
  const double d1 = 2.0 * raug + eps;
  const double R = round6(rng.draw(spec.sensing_factor) * d1);
  const double v_max = rng.draw(spec.v_max);
  const double dt = rng.draw(spec.dt);
  const double duration = rng.draw(spec.duration);
  g.size_fraction = rng.draw(spec.size_fraction);
  const double band = rng.draw(start.band), z_band = rng.draw(start.z_band), ring_scale = rng.draw(start.scale);
  const double phase = rng.uniform();
  const CurveText ct = curve_text(fam, rng);
  g.family = fam.kind;
  g.params = ct.params;
  g.start = start.kind;
  g.symmetric = ct.symmetric;
  g.saturation = saturation;
  g.v_max = v_max;
  g.dt = dt;
  g.duration = duration;
  g.radius = r;
  g.augmented_radius = raug;
  g.epsilon = eps;
  g.sensing_radius = R;
  const std::uint64_t sim_seed = g.seed >> 33;

  auto scenario_yaml = [&](const std::vector<Vec3>& q) {
    std::ostringstream y;
    y << "# perimeter campaign " << spec.name << ", scenario " << index << " (family " << fam.kind << ": " << ct.params
      << "; start " << start.kind << ")\n";
    y << "name: campaign-" << fmt_index(index) << "\n";
    y << "curve: " << ct.yaml << "\n";
    y << "team:\n  augmented_radius: " << num(raug) << "\n  epsilon: " << num(eps) << "\n  defaults: {radius: " << num(r)
      << ", sensing_radius: " << num(R) << "}\n  robots:\n";
    for (std::size_t i = 0; i < q.size(); ++i)
      y << "    - {id: " << i << ", position: [" << num(q[i].x()) << ", " << num(q[i].y()) << ", " << num(q[i].z()) << "]}\n";
    y << "control: {v_max: " << num(v_max) << ", saturation: " << saturation << "}\n";
    y << "simulation: {model: kinematic, dt: " << num(dt) << ", duration: " << num(duration) << ", seed: " << sim_seed << "}\n";
    return y.str();
  };

  // The curve as the reader builds it (a probe team far from the origin: only
  // the curve is used).
  const io::Scenario probe = io::parse_scenario(scenario_yaml({Vec3(100, 100, 0)}), "campaign-" + fmt_index(index) + ".yaml");
  const curve::Curve& c = probe.curve;
  // Gamma traced in polar form, lifted to 3D: length and capacity.
  constexpr int kTrace = 1024;
  std::vector<Vec3> loop(kTrace);
  std::vector<double> arc(kTrace + 1, 0.0);
  for (int j = 0; j < kTrace; ++j) {
    const double th = 2.0 * std::numbers::pi * j / kTrace;
    const double s = polar_radius(c, th);
    loop[j] = on_curve(c, s * std::cos(th), s * std::sin(th));
  }
  for (int j = 0; j < kTrace; ++j) arc[j + 1] = arc[j] + (loop[(j + 1) % kTrace] - loop[j]).norm();
  const double L = arc[kTrace];
  g.capacity_probe = static_cast<int>(std::floor(L / d1));
  int n = static_cast<int>(std::lround(g.size_fraction * g.capacity_probe));
  n = std::clamp(n, spec.min_robots, spec.max_robots);
  if (start.kind == "mirrored") n = std::max(2, n - n % 2);
  g.planned = n;

  auto band_point = [&]() {
    const double th = 2.0 * std::numbers::pi * rng.uniform();
    const double s = polar_radius(c, th) * (1.0 + band * (2.0 * rng.uniform() - 1.0));
    Vec3 q = on_curve(c, s * std::cos(th), s * std::sin(th));
    q.z() += z_band * (2.0 * rng.uniform() - 1.0);
    return q;
  };
  const double sep = 1.02 * d1;  // Assumption 1 with a margin, as analysis::random_starts
  auto far_from = [](const std::vector<Vec3>& pts, const Vec3& q, double d) {
    for (const auto& p : pts)
      if ((p - q).norm() <= d) return false;
    return true;
  };

  std::vector<Vec3> q;
  for (; n >= (start.kind == "mirrored" ? 2 : 1); n -= (start.kind == "mirrored" ? 2 : 1)) {
    q.clear();
    bool placed = false;
    if (start.kind == "ring") {
      // Evenly by arc length along Gamma, from a random phase, then scaled radially.
      for (int i = 0; i < n; ++i) {
        const double target = L * (phase + static_cast<double>(i) / n);
        const double t = std::fmod(target, L);
        const auto it = std::upper_bound(arc.begin(), arc.end(), t);
        const int j = std::clamp(static_cast<int>(it - arc.begin()) - 1, 0, kTrace - 1);
        const double w = (t - arc[j]) / std::max(1e-300, arc[j + 1] - arc[j]);
        const Vec3 p = loop[j] + w * (loop[(j + 1) % kTrace] - loop[j]);
        const double th = std::atan2(p.y(), p.x());
        const double s = polar_radius(c, th) * ring_scale;
        q.push_back(on_curve(c, s * std::cos(th), s * std::sin(th)));
      }
      placed = true;
      for (std::size_t i = 0; i < q.size() && placed; ++i)  // bodies must not overlap (the reader refuses it)
        for (std::size_t j = i + 1; j < q.size() && placed; ++j) placed = (q[i] - q[j]).norm() > 2.0 * r * 1.001;
    } else {
      for (int attempt = 0; attempt < 5 && !placed; ++attempt) {
        q.clear();
        int tries = 0;
        while (static_cast<int>(q.size()) < n && tries < 400 * n) {
          ++tries;
          const Vec3 p = band_point();
          if (!far_from(q, p, sep)) continue;
          if (start.kind == "mirrored") {
            const Vec3 m(-p.x(), -p.y(), p.z());  // the half turn about the vertical axis through the centre
            if ((p - m).norm() <= sep || !far_from(q, m, sep)) continue;
            q.push_back(p);
            q.push_back(m);
          } else {
            q.push_back(p);
          }
        }
        placed = static_cast<int>(q.size()) == n;
      }
    }
    if (placed) break;
  }
  if (q.empty()) throw InputError("campaign scenario " + std::to_string(index) + ": no start could be placed");
  g.yaml = scenario_yaml(q);
  return g;
}

}  // namespace perimeter::campaign
