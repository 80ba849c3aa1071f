// SPDX-License-Identifier: MIT
// perimeter campaign CAMPAIGN.yaml [--out DIR] [--scenarios N] [--threads T] [--seed S] [--quiet]
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <ctime>
#include <filesystem>

#include "apps/perimeter/command.hpp"
#include "perimeter/campaign/campaign.hpp"

namespace perimeter::cli {
namespace {

struct CampaignCliOptions {
  std::string file;
  std::string out_dir;
  std::size_t scenarios = 0;
  unsigned threads = 0;
  long long seed = -1;
  bool quiet = false;
  bool scenario_files = false;
};

// A bar on a terminal; a line about every 10% otherwise.
class Progress {
 public:
  Progress(bool quiet) : quiet_(quiet), tty_(isatty(STDERR_FILENO) != 0), t0_(std::chrono::steady_clock::now()) {}
  void operator()(std::size_t done, std::size_t total) {
    if (quiet_) return;
    const double el = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0_).count();
    const double rate = el > 0 ? static_cast<double>(done) / el : 0.0;
    const double left = rate > 0 ? static_cast<double>(total - done) / rate : 0.0;
    if (tty_) {
      constexpr int kWidth = 30;
      const int fill = static_cast<int>(kWidth * done / total);
      std::fprintf(stderr, "\r[%s%s] %zu/%zu  %.1f scenarios/s  %.0f s left ", std::string(static_cast<std::size_t>(fill), '#').c_str(),
                   std::string(static_cast<std::size_t>(kWidth - fill), '.').c_str(), done, total, rate, left);
      if (done == total) std::fprintf(stderr, "\n");
    } else {
      const std::size_t decile = done * 10 / total;
      if (decile > last_ || done == total) {
        last_ = decile;
        std::fprintf(stderr, "campaign: %zu/%zu scenarios (%zu%%), %.1f scenarios/s, %.0f s left\n", done, total,
                     done * 100 / total, rate, left);
      }
    }
    std::fflush(stderr);
  }

 private:
  bool quiet_, tty_;
  std::chrono::steady_clock::time_point t0_;
  std::size_t last_ = 0;
};

std::filesystem::path default_out_dir(const std::string& name) {
  const std::time_t now = std::time(nullptr);
  char stamp[32];
  std::strftime(stamp, sizeof stamp, "%Y%m%d-%H%M%S", std::localtime(&now));
  std::filesystem::path base = std::filesystem::path("campaigns-out") / (name + "-" + stamp);
  std::filesystem::path p = base;
  for (int k = 2; std::filesystem::exists(p); ++k) p = base.string() + "-" + std::to_string(k);
  return p;
}

int campaign(const CampaignCliOptions& o) {
  campaign::CampaignSpec spec = campaign::load_campaign_file(o.file);
  if (o.seed >= 0) spec.seed = static_cast<std::uint64_t>(o.seed);
  if (o.scenarios > 0) spec.scenarios = o.scenarios;
  const std::filesystem::path dir = o.out_dir.empty() ? default_out_dir(spec.name) : std::filesystem::path(o.out_dir);
  campaign::RunOptions ro;
  ro.threads = o.threads;
  Progress bar(o.quiet);
  ro.progress = [&bar](std::size_t done, std::size_t total) { bar(done, total); };
  // Checkpoints: a long campaign that is stopped still leaves a consistent
  // folder for the scenarios finished so far (summary.json "complete": false).
  ro.checkpoint_every = std::max<std::size_t>(100, spec.scenarios / 10);
  ro.checkpoint = [&dir](const campaign::Result& part) {
    try {
      campaign::write_outputs(part, dir);
    } catch (const std::exception& e) {  // a checkpoint is a convenience: the campaign goes on
      std::fprintf(stderr, "\nwarning: checkpoint not written: %s\n", e.what());
    }
  };
  if (!o.quiet)
    std::fprintf(stderr, "perimeter campaign: %s, %zu scenarios, seed %llu\n", o.file.c_str(), spec.scenarios,
                 static_cast<unsigned long long>(spec.seed));
  const campaign::Result r = campaign::run_campaign(spec, ro);
  campaign::write_outputs(r, dir, o.scenario_files);
  if (!o.quiet) {
    std::fputs(campaign::summary_text(r).c_str(), stdout);
    std::printf("  wall time %.2f s on %u threads: %.2f scenarios/s\n", r.wall_seconds, r.threads,
                r.wall_seconds > 0 ? static_cast<double>(r.rows.size()) / r.wall_seconds : 0.0);
    std::printf("wrote %s/ (campaign.csv, summary.json, summary.txt, timing.csv, timing.json, reproducers/)\n",
                dir.string().c_str());
  }
  return 0;
}

void add_campaign(CLI::App& app, Action& action) {
  auto o = std::make_shared<CampaignCliOptions>();
  CLI::App* cmd = app.add_subcommand("campaign", "Monte-Carlo scenarios from a campaign file: check against run");
  cmd->add_option("campaign", o->file, "Campaign file (YAML, docs/campaign.md)")->required();
  cmd->add_option("--out,-o", o->out_dir, "Output folder (default: campaigns-out/<name>-<date>-<time>)");
  cmd->add_option("--scenarios,-n", o->scenarios, "Number of scenarios (default: the file's)")->check(CLI::Range(1, 10000000));
  cmd->add_option("--threads,-j", o->threads, "Worker threads (default 0: all cores; the outputs are the same bytes on any count)");
  cmd->add_option("--seed", o->seed, "Campaign seed (default: the file's)")->check(CLI::NonNegativeNumber);
  cmd->add_flag("--scenario-files", o->scenario_files, "Also write every generated scenario to DIR/scenarios/NNNNN.yaml");
  cmd->add_flag("--quiet,-q", o->quiet, "No progress and no summary on the terminal");
  cmd->footer(
      "\nWrites DIR/campaign.csv (one row per scenario), DIR/summary.json and DIR/summary.txt (rates with\n"
      "95% Wilson intervals), DIR/reproducers/NNNNN.yaml (a reduced scenario of every scenario that check\n"
      "accepted and that collided or did not converge; `perimeter run` and `check` read them) and\n"
      "DIR/timing.csv, timing.json (wall times: the only outputs that differ between runs).\n"
      "Exit status: 0 the campaign ran (read the summary), 2 bad input.");
  cmd->callback([o, &action] { action = [o] { return campaign(*o); }; });
}

}  // namespace

PERIMETER_COMMAND("campaign", add_campaign);

}  // namespace perimeter::cli
