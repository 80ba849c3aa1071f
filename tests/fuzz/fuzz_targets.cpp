// SPDX-License-Identifier: MIT
// The fuzz targets (docs/fuzzing.md). Each reads one input surface the way
// the CLI does and checks what must hold whenever the reader accepts.
#include "fuzz_targets.hpp"

#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>
#include <string_view>

#include "perimeter/analysis/fit.hpp"
#include "perimeter/core/error.hpp"
#include "perimeter/curve/expression.hpp"
#include "perimeter/io/positions_csv.hpp"
#include "perimeter/io/team_file.hpp"
#include "perimeter/io/scenario.hpp"
#include "perimeter/io/trajectory_bin.hpp"
#include "perimeter/io/run_folder.hpp"
#include "perimeter/sim/reference_swarm.hpp"
#include "perimeter/view/run_scene.hpp"

namespace perimeter::fuzz {

void invariant_failed(const char* target, const std::string& what) {
  std::fprintf(stderr, "fuzz %s: invariant broken: %s\n", target, what.c_str());
  std::abort();
}

namespace {

std::string text_of(const std::uint8_t* data, std::size_t size) {
  return std::string(reinterpret_cast<const char*>(data), size);
}

// ------------------------------------------------------------- expression

bool expression(const std::uint8_t* data, std::size_t size) {
  const std::string src = text_of(data, size);
  try {
    const curve::Expression e = curve::Expression::compile(src);
    // Evaluation is noexcept and must not misbehave anywhere (sanitizers
    // watch): ordinary points, overflow, underflow, inf and NaN.
    const double pts[][2] = {{0, 0},     {1, -2},        {-3.5, 2.25},  {1e154, 1e154}, {-1e308, 3},
                             {1e-320, 0}, {HUGE_VAL, -HUGE_VAL}, {std::nan(""), 1}};
    double sink = 0.0;
    for (const auto& p : pts) {
      const double v = e.value(p[0], p[1]);
      const auto g = e.eval_grad(p[0], p[1]);
      const auto h = e.eval_hessian(p[0], p[1]);
      sink += v + g.value + h.value;
      // The three evaluations run the same tape: the same value.
      if (std::isfinite(v) && (v != g.value || v != h.value)) {
        invariant_failed("expression", "value " + std::to_string(v) + " != eval_grad " + std::to_string(g.value) +
                                           " or eval_hessian " + std::to_string(h.value));
      }
    }
    (void)sink;
    // Compiling is deterministic and its own source compiles again.
    const curve::Expression again = curve::Expression::compile(e.source());
    if (again.tape_size() != e.tape_size()) invariant_failed("expression", "recompiling changed the tape size");
    return true;
  } catch (const InputError&) {
    return false;
  }
}

// --------------------------------------------------------------- scenario

// Inputs with a run of 5 or more digits are skipped: a count of 10^4..10^7
// robots (or a random layout of that many) is legal and makes one execution
// take seconds to minutes, which is a resource limit (docs/limits.md, tested
// in tests/cli), not something a fuzzer should spend its time on.
bool has_long_digit_run(std::string_view s) {
  int run = 0;
  for (const char c : s) {
    run = (c >= '0' && c <= '9') ? run + 1 : 0;
    if (run >= 5) return true;
  }
  return false;
}

void check_scenario(const io::Scenario& sc, const char* what) {
  if (sc.robots.empty() || sc.robots.size() > 10'000'000) invariant_failed("scenario", std::string(what) + ": team size");
  for (const auto& r : sc.robots) {
    if (!r.position.allFinite()) invariant_failed("scenario", std::string(what) + ": a non-finite position");
    if (!(r.params.radius > 0) || !(r.params.sensing_radius > 0)) invariant_failed("scenario", "radius <= 0");
  }
  if (!(sc.simulation.dt > 0) || !(sc.simulation.duration > 0) || sc.simulation.steps() > 100'000'000) {
    invariant_failed("scenario", std::string(what) + ": dt, duration or steps out of range");
  }
  if (sc.name.empty() || sc.name.find('/') != std::string::npos || sc.name.find("..") != std::string::npos) {
    invariant_failed("scenario", std::string(what) + ": name '" + sc.name + "' escapes runs/");
  }
}

bool scenario(const std::uint8_t* data, std::size_t size) {
  const std::string text = text_of(data, size);
  if (has_long_digit_run(text)) return false;
  io::Scenario sc;
  try {
    sc = io::parse_scenario(text, "fuzz.yaml");
  } catch (const InputError& e) {
    if (std::getenv("PERIMETER_FUZZ_VERBOSE")) std::fprintf(stderr, "refused: %s\n", e.what());
    return false;
  }
  check_scenario(sc, "parsed");
  // What `run` writes into the run folder reads back (`perimeter view`,
  // `plot` and `export` read it): accepted, with the same team.
  const std::string yaml = io::to_yaml(sc);
  try {
    const io::Scenario back = io::parse_scenario(yaml, "fuzz-written.yaml");
    check_scenario(back, "written and read back");
    if (back.robots.size() != sc.robots.size()) invariant_failed("scenario", "read back with another team size");
    const auto& a = sc.sensing;
    const auto& b = back.sensing;
    if (a.is_default() != b.is_default() ||
        (!a.is_default() && (a.model != b.model || a.noise != b.noise || a.dropout != b.dropout ||
                             a.delay != b.delay || a.rate != b.rate || a.seed != b.seed))) {
      invariant_failed("scenario", "the sensing section read back differs");
    }
    // Every other section survives the trip (present or absent alike), and
    // the written text is a fixed point: writing what was read back gives the
    // same bytes, so no field drifts from one run folder to the next.
    if (sc.spacing.is_default() != back.spacing.is_default() ||
        sc.surveillance.is_default() != back.surveillance.is_default() ||
        sc.flight.enabled != back.flight.enabled || sc.failures.size() != back.failures.size()) {
      invariant_failed("scenario", "a spacing, surveillance, flight or failures section read back differs");
    }
    if (io::to_yaml(back) != yaml) invariant_failed("scenario", "the scenario.yaml written is not a fixed point");
  } catch (const InputError& e) {
    invariant_failed("scenario", std::string("the scenario.yaml written for it is refused: ") + e.what());
  }
  // The other forms of the one writer (io/scenario_fields.hpp): the minimal
  // YAML (`perimeter fit`, `schema --style minimal`) and the JSON (Python's
  // to_dict()) read back to the same resolved scenario.
  for (const bool minimal : {true, false}) {
    const std::string text = minimal ? io::to_yaml(sc, io::WriteStyle::minimal) : io::to_json(sc);
    try {
      if (io::to_yaml(io::parse_scenario(text, "fuzz-form.yaml")) != yaml) {
        invariant_failed("scenario", minimal ? "the minimal YAML reads back to another scenario"
                                             : "the JSON form reads back to another scenario");
      }
    } catch (const InputError& e) {
      invariant_failed("scenario", std::string(minimal ? "the minimal YAML" : "the JSON form") + " is refused: " + e.what());
    }
  }
  return true;
}

// ---------------------------------------------------------- positions CSV

// `perimeter control --scenario tests/reference/paper_0.yaml --positions P`:
// the positions read, then one control step for every robot.
bool positions_csv(const std::uint8_t* data, std::size_t size) {
  static const io::Scenario sc = io::load_scenario_file(PERIMETER_SOURCE_DIR "/tests/reference/paper_0.yaml");
  std::vector<sim::RobotSpec> robots;
  try {
    robots = io::parse_positions_csv(text_of(data, size), "fuzz.csv", sc);
  } catch (const InputError&) {
    return false;
  }
  if (robots.size() != sc.robots.size()) invariant_failed("positions_csv", "not one position per robot");
  for (const auto& r : robots) {
    if (!r.position.allFinite()) invariant_failed("positions_csv", "a non-finite position");
  }
  const control::Controller controller(sc.curve, sc.team);
  sim::ReferenceSwarm swarm(controller, robots);
  std::vector<metrics::RobotPair> touching;
  (void)swarm.compute_commands(0.0, touching);
  return true;
}

// ------------------------------------------------------------- team files

// `team.generate: {layout: file, path: P}` (io/team_file.hpp): a CSV or a
// NumPy .npy of positions. Accepted: at least one robot, at most the limit,
// every value finite, every optional column one value per robot.
bool team_file(const std::uint8_t* data, std::size_t size, const char* source) {
  constexpr std::size_t kLimit = 5000;
  io::TeamFile f;
  try {
    f = io::parse_team_file(std::string(reinterpret_cast<const char*>(data), size), source, kLimit);
  } catch (const InputError&) {
    return false;
  }
  const std::size_t n = f.positions.size();
  if (n == 0 || n > kLimit) invariant_failed(source, "accepted " + std::to_string(n) + " robots");
  for (const Vec3& p : f.positions) {
    if (!p.allFinite()) invariant_failed(source, "a non-finite position");
  }
  for (const auto* col : {&f.radius, &f.sensing_radius}) {
    if (!col->empty() && col->size() != n) invariant_failed(source, "a column of another length");
    for (const double r : *col) {
      if (!(r > 0.0) || !std::isfinite(r)) invariant_failed(source, "a radius that is not finite and > 0");
    }
  }
  if (!f.ids.empty() && f.ids.size() != n) invariant_failed(source, "an id column of another length");
  for (const long long id : f.ids) {
    if (id < 0 || id > 2'000'000'000) invariant_failed(source, "an id out of range");
  }
  return true;
}
bool team_csv(const std::uint8_t* data, std::size_t size) { return team_file(data, size, "fuzz.csv"); }
bool team_npy(const std::uint8_t* data, std::size_t size) { return team_file(data, size, "fuzz.npy"); }

// -------------------------------------------------------------- sites CSV

// `perimeter fit SITES`: the samples read (sites_csv), and the fit itself
// (fit: ~100 times slower per execution, hence a target of its own).
bool read_sites(const std::uint8_t* data, std::size_t size, std::vector<analysis::SitePoint>& pts) {
  try {
    pts = analysis::parse_site_csv(text_of(data, size), "fuzz.csv");
  } catch (const InputError&) {
    return false;
  }
  for (const auto& p : pts) {
    if (!p.p.allFinite()) invariant_failed("sites_csv", "a non-finite sample");
  }
  return true;
}

bool sites_csv(const std::uint8_t* data, std::size_t size) {
  std::vector<analysis::SitePoint> pts;
  return read_sites(data, size, pts);
}

// The fit's automatic search tries K = 1, 2, ... harmonics until every
// sample is within tolerance (up to 24): on a mutant that never fits it
// builds and measures all 24 models (~0.2 s). The target caps the search at
// kFuzzMaxHarmonics, so that one execution costs milliseconds and 10^6 of
// them fit in a long run: every stage of the fit (reader, ordering,
// polygon, kernel, model, least squares, distances, the gamma trace) runs
// on every accepted input; only the larger models are left to the fit
// tests (analysis/fit_test.cpp, tests/cli/fit_cli_test.sh).
constexpr int kFuzzMaxHarmonics = 4;

bool fit(const std::uint8_t* data, std::size_t size) {
  std::vector<analysis::SitePoint> pts;
  if (!read_sites(data, size, pts) || pts.size() > 200) return false;
  try {
    analysis::FitParams params;
    params.max_harmonics = kFuzzMaxHarmonics;
    // The blob model on every fourth input (by size), its two widest widths
    // only (milliseconds; the finer ones are the fit tests'); the polar
    // model alone on the others (no blob fallback: it would cost seconds).
    params.model = size % 4 == 0 ? analysis::FitModel::blobs : analysis::FitModel::polar;
    params.blob_widths = 2;
    const analysis::FitResult r = analysis::fit_curve(pts, params, "fuzz.csv");
    if (!(r.length > 0) || !std::isfinite(r.length)) invariant_failed("fit", "a fitted curve of length " + std::to_string(r.length));
    return true;
  } catch (const InputError&) {
    return false;
  }
}

// ---------------------------------------------------- trajectory readers

// The readers take a path: the input goes to a private file first.
std::filesystem::path scratch_file(const char* name) {
  // Removed at exit (a static's destructor; a crash leaves it for the
  // artifact's sake).
  struct Dir {
    std::filesystem::path path;
    ~Dir() {
      std::error_code ec;
      std::filesystem::remove_all(path, ec);
    }
  };
  static const Dir dir{[] {
    // Memory-backed when there is one: an execution writes the file once.
    const char* base = std::getenv("TMPDIR");
    std::error_code ec;
    const char* fallback = std::filesystem::is_directory("/dev/shm", ec) ? "/dev/shm" : "/tmp";
    std::filesystem::path d = std::filesystem::path(base && *base ? base : fallback) /
                              ("perimeter-fuzz-" + std::to_string(::getpid()));
    std::filesystem::create_directories(d);
    return d;
  }()};
  return dir.path / name;
}

void write_file(const std::filesystem::path& p, const std::uint8_t* data, std::size_t size) {
  std::ofstream out(p, std::ios::binary | std::ios::trunc);
  out.write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
  if (!out) invariant_failed("trajectory", "cannot write the scratch file " + p.string());
}

void check_rows(std::span<const io::TrajectoryRow> rows, const char* target) {
  for (const auto& r : rows) {
    if (!r.q.allFinite() || !r.v.allFinite()) invariant_failed(target, "a non-finite row was accepted");
  }
}

// Every reader of the file: the run folder's io::for_each_frame (plot,
// export; with a frame filter, as view reads), io::count_frames,
// for_each_kept_frame (export --stride), view::read_trajectory (view).
bool read_all(const std::filesystem::path& p, const char* target) {
  bool any = false;
  try {
    std::size_t seen = 0;
    const std::size_t frames = io::for_each_frame(p, [&](double t, std::span<const io::TrajectoryRow> rows) {
      if (!std::isfinite(t)) invariant_failed(target, "a non-finite t was accepted");
      check_rows(rows, target);
      ++seen;
      return true;
    });
    if (frames != seen) invariant_failed(target, "frame count differs from the frames handed out");
    if (io::count_frames(p) != frames) invariant_failed(target, "count_frames differs from for_each_frame");
    io::FrameOptions odd;
    odd.wanted = [](std::size_t k) { return k % 2 == 1; };
    std::size_t handed = 0;
    const std::size_t again = io::for_each_frame(p, [&](double, std::span<const io::TrajectoryRow> rows) {
      check_rows(rows, target);
      ++handed;
      return true;
    }, odd);
    if (again != frames || handed != frames / 2) invariant_failed(target, "the frame filter handed out other frames");
    (void)io::for_each_kept_frame(p, 3, [&](double, std::span<const io::TrajectoryRow> rows) {
      check_rows(rows, target);
    });
    any = true;
  } catch (const InputError&) {
  }
  try {
    view::FramesParams fp;
    fp.max_robot_frames = 64;
    const view::RunFrames fr = view::read_trajectory(p, fp);
    (void)view::frames_binary(fr);
    any = true;
  } catch (const InputError&) {
  }
  return any;
}

bool trajectory_csv(const std::uint8_t* data, std::size_t size) {
  const auto p = scratch_file("trajectory.csv");
  write_file(p, data, size);
  return read_all(p, "trajectory_csv");
}

bool trajectory_bin(const std::uint8_t* data, std::size_t size) {
  const auto p = scratch_file("trajectory.bin");
  write_file(p, data, size);
  bool ok = false;
  try {
    io::TrajectoryBinReader reader(p);
    io::TrajectoryFrame f;
    std::size_t n = 0;
    while (reader.next(f)) {
      if (f.values.size() != reader.robots() * io::kTrajectoryFields) invariant_failed("trajectory_bin", "frame size");
      ++n;
    }
    if (n != reader.frames()) invariant_failed("trajectory_bin", "frame count");
    ok = true;
  } catch (const InputError&) {
  }
  return read_all(p, "trajectory_bin") || ok;
}

}  // namespace

const std::vector<Target>& targets() {
  static const std::vector<Target> t = {
      {"expression", expression, {"tests/fuzz/seeds/expression/"},
       {"x", "y", "pi", "^", "^2", "*", "/", "+", "-", "(", ")", ",", "sin(", "cos(", "tan(", "exp(", "log(", "sqrt(",
        "tanh(", "atan2(", "pow(", "1e154", "1e308", "-1e-320", "0.5", "((((", "))))", "x^y^x", "nan", "inf"}},
      {"scenario", scenario, {"scenarios/", "tests/reference/*.yaml", "tests/fuzz/seeds/scenario/"},
       {"\n", ": ", "- ", "{", "}", "[", "]", ", ", "1e308", "-1e7", "1e-300", "0", "-1", "nan", ".inf", "null", "~",
        "\"", "'", "&a ", "*a", "!!str ", "name: ", "curve: ", "team: ", "generate: ", "robots: ", "simulation: ",
        "pipeline: ", "vehicle: ", "control: ", "sensing: ", "noise: ", "dropout: ", "delay: ", "rate: ", "preset: paper", "alpha1: ", "phi: ", "sigma: ", "scale: ",
        "layout: random", "layout: ring", "layout: grid", "layout: on_curve", "layout: cloud", "count: ",
        "radius: ", "z_range: ", "min_separation: ", "dt: ", "duration: ", "model: quadrotor", "control_rate: ",
        "physics_rate: ", "augmented_radius: ", "sensing_radius: ", "position: ", "id: ", "../", "\\0"}},
      {"positions_csv", positions_csv, {"tests/reference/paper_0.positions.csv"},
       {"id,x,y,z\n", "\n", ",", "1e308", "-1e308", "1e154", "nan", "inf", "0", "5", "-0", "2147483648", "1e-320",
        "\r\n", " "}},
      {"sites_csv", sites_csv, {"examples/sites/*.csv"},
       {"x,y,z\n", "\n", ",", "# ", "1e308", "-1e308", "nan", "inf", "0", "1e-300", "\r\n"}},
      {"fit", fit, {"examples/sites/*.csv"},
       {"\n", ",", "1e308", "-1e308", "1e-300", "0", "0.001", "10", "-3"}},
      {"trajectory_csv", trajectory_csv, {"tests/fuzz/seeds/trajectory_csv/"},
       {"\n", ",", "1e308", "-1e308", "1e300", "0.5", "nan", "inf", "-1", "2147483648", "0", "0.02"}},
      {"trajectory_bin", trajectory_bin, {"tests/fuzz/seeds/trajectory_bin/"}, {}},
      {"team_csv", team_csv, {"tests/fuzz/seeds/team_csv/"},
       {"x,y,z\n", "id,", "radius,", "sensing_radius,", "\n", ",", "1e308", "-1e308", "nan", "inf", "0", "-1",
        "2147483648", "1e-320", "\r\n", " "}},
      {"team_npy", team_npy, {"tests/fuzz/seeds/team_npy/"},
       {"'<f8'", "'<f4'", "'>f8'", "True", "False", "(2, 3)", "(0, 3)", "(3,)", "(99999999999, 3)", "\x93NUMPY"}},
  };
  return t;
}

}  // namespace perimeter::fuzz
