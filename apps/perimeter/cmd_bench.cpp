// SPDX-License-Identifier: MIT
// perimeter bench: throughput of the kinematic swarm (controller, neighbour
// search and curve evaluation included) for N = 10^2 .. 10^6, and with
// --model quadrotor of the Sec. 5.2 quadrotor pipeline (vehicle-steps of the
// 1 kHz loop per second) for N = 6 .. 1000.
#include <sys/resource.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <stdexcept>
#include <thread>
#include <vector>

#include "apps/perimeter/command.hpp"
#include "perimeter/core/error.hpp"
#include "perimeter/curve/expression_function.hpp"
#include "perimeter/io/team_layout.hpp"
#include "perimeter/sim/batch_kernel.hpp"
#include "perimeter/sim/quadrotor_swarm.hpp"
#include "perimeter/sim/swarm_engine.hpp"

namespace perimeter::cli {
namespace {

struct BenchOptions {
  std::string model = "kinematic";  // kinematic | quadrotor
  std::vector<std::size_t> sizes{100, 1000, 10000, 100000, 1000000};
  bool sizes_given = false;
  unsigned threads = 0;
  double seconds = 1.0;  // target measuring time per case
  double skin = 0.0;     // Verlet skin [m]; 0: the engine's choice (EngineOptions::skin)
  std::size_t chunk = 0; // robots per work unit; 0: the engine's default (EngineOptions::auto_chunk)
  std::string csv;
  bool quick = false;
  double rate = 50.0;  // [Hz] the control rate the real-time factor is for (the paper's 50 Hz commands)
  bool no_roofline = false;
  std::string simd = "auto";  // pass 2's vector target (sim::batch), or "off": the scalar loop
  std::vector<std::string> layouts{"on_curve", "cloud"};  // kinematic cases (make_case)
};

// The paper's curve (Sec. 5.3) scaled by s (curve::scale_curve, as
// `curve.scale` does) so that N robots fit on it; 10.2414 m long at s = 1.
constexpr double kPaperLength = 10.2414;

curve::Curve paper_expression() {
  return curve::Curve(curve::make_expression_function("0.3*x^4 - 0.03*x^2*y^2 + 0.3*y^4 - 1"),
                      curve::make_expression_function("-0.5*(x^2 + y^2) - 1"), 1.0);
}

struct Case {
  std::string layout;  // on_curve | cloud | lattice
  std::vector<sim::RobotSpec> robots;
  double scale = 1.0;
  curve::Curve preset() const { return curve::scale_curve(curve::make_paper_curve(), scale); }
  curve::Curve expression() const { return curve::scale_curve(paper_expression(), scale); }
};

// The scenario generators' layouts (io/team_layout.hpp, `team.generate`):
// on_curve: evenly spaced on Gamma, 1.35 m apart (2 r~ + eps = 1.32 < 1.35 <
// R = 1.4: two neighbours each); cloud: a tube of radius 1 m about Gamma with
// 0.61 m of curve per robot, bodies > 0.61 m apart, about six neighbours
// within R each; lattice: a horizontal square grid 1.35 m apart centred on
// the origin (four neighbours each, the diagonals at 1.91 m beyond R and
// beyond the lists), on the curve scaled as for on_curve.
Case make_case(const std::string& layout, std::size_t n) {
  Case c;
  c.layout = layout;
  const bool on = layout == "on_curve";
  c.scale = std::max(1.0, (layout == "cloud" ? 0.61 : 1.35) * static_cast<double>(n) / kPaperLength);
  std::vector<Vec3> pts;
  if (layout == "lattice") {
    io::GridLayout o;
    o.count = n;
    o.spacing = 1.35;
    pts = io::place_grid(o);
  } else if (on) {
    const curve::Curve gamma = c.preset();
    const curve::ArcLength loop = io::trace_longest_loop(gamma, nullptr);
    io::OnCurveLayout o;
    o.count = n;
    o.phase = 0.5;
    o.min_separation = 1.32;
    pts = io::place_on_curve(gamma, loop, o);
  } else {
    const curve::ArcLength loop = io::trace_longest_loop(c.preset(), nullptr);
    io::CloudLayout o;
    o.count = n;
    o.radius = 1.0;
    o.min_separation = 0.61;
    o.seed = 12345;
    pts = io::place_cloud(loop, o);
  }
  const control::RobotParams p{0.3, 1.4};
  c.robots.reserve(n);
  for (std::size_t i = 0; i < n; ++i) c.robots.push_back({static_cast<int>(i), pts[i], p});
  return c;
}

// The machine's memory bandwidth as the engine's threads can use it: the
// STREAM triad a = b + s c over three arrays of 2^24 doubles each (384 MiB,
// far above any cache), split across `threads` threads like the engine's
// chunks, best of five; 24 bytes per element (two reads, one write, as STREAM
// counts them). [bytes/s]
double triad_bandwidth(unsigned threads) {
  constexpr std::size_t n = std::size_t{1} << 24;
  std::vector<double> a(n), b(n, 1.0), c(n, 2.0);
  threads = std::max(1u, threads);
  auto part = [&](unsigned k, double s) {
    const std::size_t lo = n * k / threads, hi = n * (k + 1) / threads;
    for (std::size_t i = lo; i < hi; ++i) a[i] = b[i] + s * c[i];
  };
  double best = 0.0;
  for (int rep = 0; rep < 5; ++rep) {
    const auto t0 = std::chrono::steady_clock::now();
    std::vector<std::thread> pool;
    for (unsigned k = 1; k < threads; ++k) pool.emplace_back(part, k, 0.5 + rep);
    part(0, 0.5 + rep);
    for (auto& t : pool) t.join();
    const double dt = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    best = std::max(best, 24.0 * static_cast<double>(n) / dt);
  }
  if (a[n / 2] != b[n / 2] + 4.5 * c[n / 2]) throw std::logic_error("bench: triad check failed");  // keeps the loop
  return best;
}

long peak_rss_kib() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return u.ru_maxrss;
}

long current_rss_kib() {
  std::ifstream f("/proc/self/statm");
  long pages = 0, resident = 0;
  f >> pages >> resident;
  return resident * 4;  // 4 KiB pages
}

// The quadrotor pipeline (defaults of PipelineConfig: 1 kHz physics and
// eq. (9), 150 Hz mocap with 1 mm noise, 50 Hz control and radio), hummingbird
// preset, robots evenly spaced on the scaled curve and hovering there. One
// timed unit is a whole control period: compute_commands() (mocap, the
// decentralized controller on the neighbour grid, eq. (8), radio, metrics)
// and advance() (20 ticks of every vehicle). A vehicle-step is one vehicle
// through one 1 kHz tick, so vehicle-steps = N * ticks.
int bench_quadrotor(const BenchOptions& o, control::TeamParams team) {
  const std::vector<std::size_t> sizes =
      o.sizes_given ? o.sizes : std::vector<std::size_t>{6, 100, 1000, 4000};
  std::FILE* csv = nullptr;
  if (!o.csv.empty()) {
    csv = std::fopen(o.csv.c_str(), "w");
    if (!csv) throw InputError(o.csv + ": cannot write");
    std::fputs("model,vehicle,robots,threads,physics_rate,control_periods,vehicle_steps,vehicle_steps_per_s,"
               "ns_per_vehicle_step,real_time_factor\n",
               csv);
  }
  std::printf("%-9s %-11s %7s %7s %8s %16s %12s %12s\n", "model", "vehicle", "robots", "threads", "periods",
              "vehicle-steps/s", "ns/v-step", "x real time");
  const sim::VehicleConfig vehicle;  // hummingbird
  const sim::PipelineConfig pipeline;
  for (const std::size_t n : sizes) {
    const Case c = make_case("on_curve", n);
    sim::QuadrotorSwarmOptions qo;
    qo.threads = o.threads;
    sim::QuadrotorSwarm swarm(control::Controller(c.preset(), team), c.robots, vehicle, pipeline, qo);
    std::vector<metrics::RobotPair> touch;
    swarm.compute_commands(0.0, touch);  // warm up
    swarm.advance();
    const double dt = pipeline.control_dt();
    std::size_t periods = 0;
    const auto t0 = std::chrono::steady_clock::now();
    double elapsed = 0.0;
    while (elapsed < o.seconds || periods < 3) {
      touch.clear();
      swarm.compute_commands(dt * static_cast<double>(periods + 1), touch);
      swarm.advance();
      ++periods;
      elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    }
    const double vsteps = static_cast<double>(n) * static_cast<double>(periods) *
                          static_cast<double>(pipeline.ticks_per_control());
    const double rate = vsteps / elapsed;
    const double real_time = static_cast<double>(periods) * dt / elapsed;  // simulated s per wall s
    std::printf("%-9s %-11s %7zu %7u %8zu %16.4g %12.1f %12.4g\n", "quadrotor", vehicle.preset.c_str(), n,
                swarm.threads(), periods, rate, 1e9 / rate, real_time);
    std::fflush(stdout);
    if (csv) {
      std::fprintf(csv, "quadrotor,%s,%zu,%u,%lld,%zu,%.0f,%.6g,%.4g,%.4g\n", vehicle.preset.c_str(), n,
                   swarm.threads(), static_cast<long long>(pipeline.physics_rate), periods, vsteps, rate, 1e9 / rate,
                   real_time);
    }
  }
  if (csv) std::fclose(csv);
  return 0;
}

int bench(const BenchOptions& o) {
  control::TeamParams team;  // r~ = 0.6 would sit on Def. 2's boundary: use 0.61
  team.augmented_radius = 0.61;
  team.epsilon = 0.1;
  team.v_max = 0.2;
  if (o.model == "quadrotor") return bench_quadrotor(o, team);
  const bool vectorised = o.simd != "off";
  if (vectorised && !sim::batch::force_target(o.simd)) {
    std::string names;
    for (const std::string& t : sim::batch::available_targets()) names += " " + t;
    throw InputError("--simd: '" + o.simd + "' is not a vector target of this CPU; expected auto, off or one of:" + names);
  }
  const std::string simd = vectorised ? sim::batch::active_target() : std::string("off");
  if (vectorised) {
    std::printf("pass 2: vectorised across robots, %s (%zu doubles per vector)\n", simd.c_str(), sim::batch::lanes());
  } else {
    std::printf("pass 2: the scalar loop (--simd off)\n");
  }
  std::FILE* csv = nullptr;
  if (!o.csv.empty()) {
    csv = std::fopen(o.csv.c_str(), "w");
    if (!csv) throw InputError(o.csv + ": cannot write");
    std::fputs("layout,curve,robots,threads,steps,robot_steps_per_s,ns_per_robot_step,engine_bytes_per_robot,"
               "rss_bytes_per_robot,mean_list_length,list_rebuilds,real_time_factor,simd\n",
               csv);
  }
  // x real time: simulated seconds per wall-clock second when each step is
  // 1 / rate s (robot-steps/s over N rate): >= 1 keeps up with a team
  // commanded at `rate`.
  std::printf("%-9s %-10s %9s %7s %6s %14s %10s %12s %12s %8s %11s\n", "layout", "curve", "robots", "threads", "steps",
              "robot-steps/s", "ns/r-step", "B/robot(eng)", "B/robot(RSS)", "list", "x real time");
  struct Verdict {
    std::string layout, kind;
    std::size_t n;
    double factor;
    double rate = 0.0, bytes = 0.0, list = 0.0;
  };
  std::vector<Verdict> largest;  // per layout and curve: the largest N
  // The memory roof (docs/performance.md, "Against the machine"): the triad
  // bandwidth over the engine's bytes per robot at the largest N.
  unsigned threads_used = 1;
  for (const std::string& layout : o.layouts) {
    for (const std::size_t n : o.sizes) {
      const Case c = make_case(layout, n);
      for (const std::string kind : {"preset", "expression"}) {
        const long rss0 = current_rss_kib();
        sim::EngineOptions eo;
        eo.threads = o.threads;
        eo.skin = o.skin;
        eo.chunk = o.chunk;
        eo.vectorised = vectorised;
        sim::SwarmEngine eng(control::Controller(kind == "preset" ? c.preset() : c.expression(), team),
                             c.robots, eo);
        std::vector<metrics::RobotPair> touch;
        // Warm up (first list build), then time whole steps.
        eng.compute_commands(0.0, touch);
        eng.advance(0.02);
        std::size_t steps = 0;
        const auto t0 = std::chrono::steady_clock::now();
        double elapsed = 0.0;
        while (elapsed < o.seconds || steps < 3) {
          touch.clear();
          eng.compute_commands(0.02 * static_cast<double>(steps + 1), touch);
          eng.advance(0.02);
          ++steps;
          elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
        }
        const double rate = static_cast<double>(n) * static_cast<double>(steps) / elapsed;
        const double eng_b = static_cast<double>(eng.memory_bytes()) / static_cast<double>(n);
        // RSS growth over the case; memory the allocator kept from an
        // earlier case is reused, so growth is a lower bound (never < 0).
        const double rss_b =
            1024.0 * static_cast<double>(std::max(0L, current_rss_kib() - rss0)) / static_cast<double>(n);
        const double real_time = rate / (static_cast<double>(n) * o.rate);
        std::printf("%-9s %-10s %9zu %7u %6zu %14.4g %10.1f %12.0f %12.0f %8.1f %11.3g\n", layout.c_str(), kind.c_str(), n,
                    eng.threads(), steps, rate, 1e9 / rate, eng_b, rss_b, eng.mean_list_length(), real_time);
        std::fflush(stdout);
        if (csv) {
          std::fprintf(csv, "%s,%s,%zu,%u,%zu,%.6g,%.4g,%.1f,%.1f,%.2f,%zu,%.4g,%s\n", layout.c_str(), kind.c_str(), n,
                       eng.threads(), steps, rate, 1e9 / rate, eng_b, rss_b, eng.mean_list_length(),
                       eng.list_rebuilds(), real_time, simd.c_str());
        }
        auto it = std::find_if(largest.begin(), largest.end(),
                               [&](const Verdict& v) { return v.layout == layout && v.kind == kind; });
        const Verdict here{layout, kind, n, real_time, rate, eng_b, eng.mean_list_length()};
        if (it == largest.end()) largest.push_back(here);
        else if (n >= it->n) *it = here;
        threads_used = eng.threads();
      }
    }
  }
  if (!o.no_roofline && !largest.empty()) {
    // The roofline (docs/performance.md, "Against the machine"): the memory
    // roof is the triad bandwidth over the engine's bytes per robot; the
    // compute roof the vector unit's measured throughput over pass 2's
    // counted arithmetic per robot-step (sim::batch::kOpsPerRobot and
    // kOpsPerListEntry times the list length; pass 1, the rebuilds and the
    // compares and gathers are not counted, so the roof is optimistic). The
    // divider does divisions and square roots (one unit on current x86
    // cores); additions and multiplications run on other pipes beside it.
    const double bw = triad_bandwidth(threads_used);
    const sim::batch::Throughput tp = sim::batch::measure_throughput(0.15);
    const unsigned cores = std::max(1u, std::min(threads_used, std::thread::hardware_concurrency()));
    std::printf("\nroofline (%u threads): memory: triad bandwidth %.3g GB/s over the engine's bytes per robot (each\n"
                "byte of its state streamed at least once per step); compute: %s per core %.3g G add/mul, %.3g G div,\n"
                "%.3g G sqrt per s (lane operations) over pass 2's counted arithmetic (%g + %g per list entry add/mul,\n"
                "%g + %g div, %g + %g sqrt per robot-step), on %u cores:\n",
                threads_used, bw / 1e9, sim::batch::active_target().c_str(), tp.add_mul / 1e9, tp.div / 1e9,
                tp.sqrt / 1e9, sim::batch::kOpsPerRobot.add_mul, sim::batch::kOpsPerListEntry.add_mul,
                sim::batch::kOpsPerRobot.div, sim::batch::kOpsPerListEntry.div, sim::batch::kOpsPerRobot.sqrt,
                sim::batch::kOpsPerListEntry.sqrt, cores);
    std::printf("%-9s %-10s %9s %14s %12s %14s %14s %8s %9s\n", "layout", "curve", "robots", "robot-steps/s", "B/robot",
                "memory roof", "compute roof", "bound", "fraction");
    for (const Verdict& v : largest) {
      const double memory = bw / v.bytes;
      const auto& r = sim::batch::kOpsPerRobot;
      const auto& e = sim::batch::kOpsPerListEntry;
      const double am = r.add_mul + v.list * e.add_mul, dv = r.div + v.list * e.div, sq = r.sqrt + v.list * e.sqrt;
      const double seconds_per_step = std::max(am / tp.add_mul, dv / tp.div + sq / tp.sqrt);  // one core
      const double compute = static_cast<double>(cores) / seconds_per_step;
      const bool memory_bound = memory <= compute;
      const double bound = memory_bound ? memory : compute;
      std::printf("%-9s %-10s %9zu %14.4g %12.0f %14.4g %14.4g %8s %8.1f%%\n", v.layout.c_str(), v.kind.c_str(), v.n,
                  v.rate, v.bytes, memory, compute, memory_bound ? "memory" : "compute", 100.0 * v.rate / bound);
    }
    std::printf("\n");
  }
  for (const Verdict& v : largest) {
    if (v.factor >= 1.0) {
      std::printf("real time: %zu robots (%s, %s) at %g Hz: yes, %.3gx real time on this machine\n", v.n,
                  v.layout.c_str(), v.kind.c_str(), o.rate, v.factor);
    } else {
      std::printf("real time: %zu robots (%s, %s) at %g Hz: no, %.3gx real time on this machine (needs %.3gx the "
                  "throughput)\n",
                  v.n, v.layout.c_str(), v.kind.c_str(), o.rate, v.factor, 1.0 / v.factor);
    }
  }
  std::printf("peak RSS of this process: %.1f MB\n", static_cast<double>(peak_rss_kib()) / 1024.0);
  if (csv) std::fclose(csv);
  return 0;
}

void add_bench(CLI::App& app, Action& action) {
  auto o = std::make_shared<BenchOptions>();
  CLI::App* cmd = app.add_subcommand("bench", "Measure simulator throughput for N = 10^2 .. 10^6 robots");
  cmd->add_option("--model", o->model, "kinematic (default) or quadrotor (the Sec. 5.2 pipeline at 1 kHz)")
      ->check(CLI::IsMember({"kinematic", "quadrotor"}));
  cmd->add_option("--sizes", o->sizes,
                  "Team sizes (default: 100 1000 10000 100000 1000000; quadrotor: 6 100 1000 4000)");
  cmd->add_option("--threads,-j", o->threads, "Threads (default 0: all cores)");
  cmd->add_option("--skin", o->skin, "Kinematic engine's Verlet skin [m] (default: the engine's choice, 25% of the list radius's base, or 10% for a team below 16384 robots whose lists grow with it)")
      ->check(CLI::NonNegativeNumber);
  cmd->add_option("--chunk", o->chunk,
                  "Kinematic engine's robots per work unit (default 0: about 8 chunks, at least 256 robots each, below 16384 robots; 2048 above)");
  cmd->add_option("--seconds", o->seconds, "Measuring time per case [s] (default 1)")->check(CLI::PositiveNumber);
  cmd->add_option("--rate", o->rate,
                  "[Hz] control rate of the real-time factor (default 50, the paper's commands): simulated s per "
                  "wall s at one step per 1/rate s")
      ->check(CLI::Range(1e-3, 1e6));
  cmd->add_option("--csv", o->csv, "Also write the table as CSV to this file");
  cmd->add_flag("--no-roofline", o->no_roofline,
                "Skip the roofline: the memory-bandwidth probe (about 1 s, 384 MiB) and the vector unit's throughput probe");
  cmd->add_option("--simd", o->simd,
                  "Kinematic pass 2: auto (default: the widest vector unit of this CPU), off (the scalar loop) or a "
                  "target of this CPU (AVX3, AVX2, SSE4, SSSE3, SCALAR...; an unknown one lists them)");
  cmd->add_option("--layouts", o->layouts,
                  "Kinematic cases (default: on_curve cloud): on_curve, cloud, lattice (a square grid 1.35 m apart, "
                  "four neighbours each)")
      ->check(CLI::IsMember({"on_curve", "cloud", "lattice"}));
  cmd->footer(
      "\nCases: robots evenly spaced on the paper's curve scaled to fit N (on_curve, two\n"
      "neighbours each) and a dense cloud in a 1 m tube around it (cloud, ~6 neighbours each),\n"
      "and with --layouts lattice a horizontal square grid 1.35 m apart (four neighbours each),\n"
      "each with the built-in preset and with the same curve as expressions. Reports\n"
      "robot-steps/s, ns per robot-step, bytes per robot (engine's own count and RSS growth) and\n"
      "x real time (simulated s per wall s at one step per 1/--rate s), with a verdict for the largest N.\n"
      "--model quadrotor: hovering hummingbirds on the same curve through the whole Sec. 5.2\n"
      "pipeline (mocap, controller + eq. (8) at 50 Hz, radio, eq. (9) + rigid body at 1 kHz);\n"
      "reports vehicle-steps/s (one vehicle through one 1 kHz tick), ns per vehicle-step and\n"
      "simulated seconds per wall-clock second.");
  cmd->callback([o, cmd, &action] {
    o->sizes_given = cmd->count("--sizes") > 0;
    action = [o] { return bench(*o); };
  });
}

}  // namespace

PERIMETER_COMMAND("bench", add_bench);

}  // namespace perimeter::cli
