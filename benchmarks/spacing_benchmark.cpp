// SPDX-License-Identifier: MIT
// Issue 16's measurement of even spacing (docs/spacing.md): for each curve
// of a spec file and N = 2 .. n_max robots from seeded random starts, the
// team flies with and without `spacing:`, and after convergence (the last
// quarter of the run) we report the largest and smallest gap between
// consecutive robots along Gamma over L / N, the worst idle time of any
// point of Gamma (arc-length bins, a robot watching the bin its projection
// falls in while within `watch` m of Gamma) against L / (N v_c), collisions
// and convergence. Prints a markdown table. Not a test: no pass/fail.
//
// spacing_benchmark SPEC [--seeds S] [--duration D] [--model kinematic|quadrotor] [--failure] [--spacing "FIELD: V, ..."]
// SPEC: one curve per line, "name; curve mapping; cx; cy; disc radius; z; N,N,...".
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <limits>
#include <sstream>
#include <string>
#include <vector>

#include "perimeter/core/error.hpp"
#include "perimeter/curve/arc_length.hpp"
#include "perimeter/io/scenario.hpp"
#include "perimeter/io/scenario_run.hpp"
#include "perimeter/sim/body_registry.hpp"
#include "perimeter/sim/simulation.hpp"

namespace {

using namespace perimeter;

struct CurveSpec {
  std::string name, curve;
  double cx = 0.0, cy = 0.0, radius = 3.0, z = 0.0;  // the random starts: a disc about (cx, cy) at height z +- 0.5
  std::vector<int> teams;
};

constexpr int kBins = 400;
constexpr double kWatch = 0.2;  // [m] a robot watches its bin while this close to Gamma

class Measure : public sim::StepObserver {
 public:
  Measure(const curve::ArcLength& arc, double t_from, int skip_index)
      : arc_(arc), t_from_(t_from), skip_(skip_index), last_(kBins, -1.0), worst_idle_(kBins, 0.0) {}
  void on_state(std::size_t, double t, const sim::SwarmView& view, const metrics::StepMetrics&) override {
    if (t < t_from_ || view.positions.empty()) return;
    if (t0_ < 0) t0_ = t;
    t_last_ = t;
    s_.clear();
    const double L = arc_.length();
    for (std::size_t i = 0; i < view.positions.size(); ++i) {
      if (static_cast<int>(i) == skip_) continue;
      const curve::ArcLength::Projection p = arc_.project(view.positions[i]);
      s_.push_back(p.s);
      if (p.distance <= kWatch) {
        const int b = std::min(kBins - 1, static_cast<int>(p.s / L * kBins));
        const double since = last_[b] < 0 ? t - t0_ : t - last_[b];
        worst_idle_[b] = std::max(worst_idle_[b], since);
        last_[b] = t;
      }
    }
    std::sort(s_.begin(), s_.end());
    const double ideal = L / static_cast<double>(s_.size());
    for (std::size_t k = 0; k < s_.size(); ++k) {
      const double gap = k + 1 < s_.size() ? s_[k + 1] - s_[k] : s_.front() + L - s_[k];
      max_gap = std::max(max_gap, gap / ideal);
      min_gap = std::min(min_gap, gap / ideal);
    }
  }
  /// The longest wait of any bin, closing each bin's last interval at the end.
  double worst_idle() const {
    double w = 0.0;
    for (int b = 0; b < kBins; ++b) {
      const double open = last_[b] < 0 ? t_last_ - t0_ : t_last_ - last_[b];
      w = std::max({w, worst_idle_[b], open});
    }
    return w;
  }
  double max_gap = 0.0, min_gap = std::numeric_limits<double>::infinity();

 private:
  const curve::ArcLength& arc_;
  double t_from_;
  int skip_;
  double t0_ = -1.0, t_last_ = 0.0;
  std::vector<double> last_, worst_idle_, s_;
};

// --spacing "k: v, ...": more fields of the spacing section (e.g. "compensation: 0").
std::string g_spacing_fields;

std::string scenario_text(const CurveSpec& c, int n, int seed, double duration, const std::string& model, bool spacing,
                          bool failure) {
  std::ostringstream os;
  os.precision(17);
  os << "curve: " << c.curve << "\nteam:\n  augmented_radius: 0.6\n  epsilon: 0.1\n"
     << "  defaults: {radius: 0.3, sensing_radius: 1.4}\n"
     << "  generate: {layout: random, count: " << n << ", radius: " << c.radius << ", center: [" << c.cx << ", " << c.cy << ", " << c.z
     << "], seed: " << seed << ", z_range: [" << c.z - 0.5 << ", " << c.z + 0.5 << "]}\n"
     << "simulation: {model: " << model << ", duration: " << duration << ", seed: " << seed << "}\n"
     << (spacing ? "spacing: {enabled: true" + g_spacing_fields + "}\n" : "");
  if (failure) os << "failures: [{id: 0, at: " << duration * 0.375 << ", mode: leave}]\n";
  return os.str();
}

struct Row {
  int runs = 0, converged = 0, collisions = 0;
  double max_gap = 0.0, min_gap = std::numeric_limits<double>::infinity(), idle_ratio = 0.0, idle_ratio_vmax = 0.0;
};

}  // namespace

int main(int argc, char** argv) {
  try {
    if (argc < 2) {
      std::fprintf(stderr, "usage: spacing_benchmark SPEC [--seeds S] [--duration D] [--model M] [--failure] [--spacing \"FIELD: V, ...\"]\n");
      return 2;
    }
    int seeds = 3;
    double duration = 240.0;
    std::string model = "kinematic";
    bool failure = false;
    for (int a = 2; a < argc; ++a) {
      const std::string k = argv[a];
      if (k == "--seeds" && a + 1 < argc) seeds = std::stoi(argv[++a]);
      else if (k == "--duration" && a + 1 < argc) duration = std::stod(argv[++a]);
      else if (k == "--model" && a + 1 < argc) model = argv[++a];
      else if (k == "--failure") failure = true;
      else if (k == "--spacing" && a + 1 < argc) g_spacing_fields = std::string(", ") + argv[++a];
      else throw InputError(std::string("unknown argument '") + k + "'");
    }
    std::ifstream in(argv[1]);
    if (!in) throw InputError(std::string(argv[1]) + ": cannot read");
    std::vector<CurveSpec> curves;
    for (std::string line; std::getline(in, line);) {
      if (line.empty() || line[0] == '#') continue;
      std::vector<std::string> f;
      std::stringstream ss(line);
      for (std::string x; std::getline(ss, x, ';');) f.push_back(x);
      if (f.size() != 7) throw InputError(std::string(argv[1]) + ": expected 'name; curve; cx; cy; radius; z; N,N,...': " + line);
      CurveSpec c{f[0], f[1], std::stod(f[2]), std::stod(f[3]), std::stod(f[4]), std::stod(f[5]), {}};
      std::stringstream ns(f[6]);
      for (std::string x; std::getline(ns, x, ',');) c.teams.push_back(std::stoi(x));
      curves.push_back(c);
    }
    std::printf("| curve | L [m] | N | spacing | runs | converged | collisions | max gap / (L/N) | min gap / (L/N) | worst idle / (L/(N v_c)) | worst idle / (L/(N v_max)) |\n");
    std::printf("|---|---|---|---|---|---|---|---|---|---|---|\n");
    for (const CurveSpec& c : curves) {
      for (const int n : c.teams) {
        if (failure && n < 3) continue;
        for (const bool spacing : {false, true}) {
          Row row;
          double L = 0.0, v_c = 0.0;
          for (int seed = 1; seed <= seeds; ++seed) {
            const io::Scenario sc = io::parse_scenario(scenario_text(c, n, seed, duration, model, spacing, failure),
                                                       c.name + ".yaml");
            const curve::ArcLength arc = sc.spacing_arc ? *sc.spacing_arc : curve::ArcLength::of_curve(sc.curve);
            L = arc.length();
            v_c = sc.spacing.resolve(sc.team.v_max).nominal_speed;  // the default v_c also for the runs without
            const sim::BodySetup setup = io::body_setup(sc, 1);  // what `perimeter run` flies
            auto bodies = sim::make_body_model(control::Controller(sc.curve, sc.team), setup);
            int skip = -1;
            for (std::size_t i = 0; i < sc.robots.size() && failure; ++i) {
              if (sc.robots[i].id == 0) skip = static_cast<int>(i);
            }
            Measure m(arc, 0.75 * duration, skip);
            const metrics::RunSummary s = sim::run(*bodies, sc.simulation, &m, 1);
            const int alive = failure ? n - 1 : n;
            ++row.runs;
            row.converged += s.converged ? 1 : 0;
            row.collisions += static_cast<int>(s.collisions);
            row.max_gap = std::max(row.max_gap, m.max_gap);
            row.min_gap = std::min(row.min_gap, m.min_gap);
            row.idle_ratio = std::max(row.idle_ratio, m.worst_idle() / (L / (alive * v_c)));
            row.idle_ratio_vmax = std::max(row.idle_ratio_vmax, m.worst_idle() / (L / (alive * sc.team.v_max)));
          }
          std::printf("| %s | %.3f | %d%s | %s | %d | %d | %d | %.3f | %.3f | %.3f | %.3f |\n", c.name.c_str(), L, n,
                      failure ? " -> N-1" : "", spacing ? "on" : "off", row.runs, row.converged, row.collisions,
                      row.max_gap, row.min_gap, row.idle_ratio, row.idle_ratio_vmax);
          std::fflush(stdout);
        }
      }
    }
    return 0;
  } catch (const InputError& e) {
    std::fprintf(stderr, "error: %s\n", e.what());
    return 2;
  }
}
