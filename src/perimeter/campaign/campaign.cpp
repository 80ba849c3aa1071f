// SPDX-License-Identifier: MIT
// A campaign's evaluation: each generated scenario checked and run, failing
// runs reduced to small reproducers, the whole on a thread pool (same bytes on
// any thread count).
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
#include "perimeter/sim/swarm_engine.hpp"

namespace perimeter::campaign {

using namespace detail;  // numbers, Rng, families

// ---------------------------------------------------------------- evaluation

std::string run_failure(const io::Scenario& sc, metrics::RunSummary* out) {
  sim::EngineOptions eo;
  eo.threads = 1;  // one scenario per thread: the campaign runs scenarios side by side
  sim::SwarmEngine engine(control::Controller(sc.curve, sc.team), sc.robots, eo);
  const metrics::RunSummary s = sim::run(engine, sc.simulation, nullptr, 0);
  if (out) *out = s;
  if (s.collisions > 0) return "collision";
  if (!s.converged) return "no_convergence";
  return "";
}

namespace {

io::Scenario subset(const io::Scenario& sc, const std::vector<std::size_t>& keep) {
  io::Scenario out = sc;
  out.robots.clear();
  out.robot_lines.clear();
  for (const std::size_t k : keep) {
    out.robots.push_back(sc.robots[k]);  // ids kept: ties are broken by id
    out.robot_lines.push_back(0);
  }
  return out;
}

std::vector<std::size_t> reduce(const io::Scenario& sc, const std::string& failure, const metrics::RunSummary& s,
                                int budget) {
  std::vector<std::size_t> cur(sc.robots.size());
  for (std::size_t k = 0; k < cur.size(); ++k) cur[k] = k;
  int runs = 0;
  auto still_fails = [&](const std::vector<std::size_t>& keep) {
    if (runs >= budget) return false;
    ++runs;
    try {
      return run_failure(subset(sc, keep)) == failure;
    } catch (const InputError&) {
      return false;
    }
  };
  std::vector<std::size_t> involved;
  if (failure == "collision" && !s.collision_pairs.empty()) {
    const auto [a, b] = s.collision_pairs.front();
    const std::vector<std::size_t> pair{a, b};
    if (cur.size() > 2 && still_fails(pair)) return pair;
    std::set<std::size_t> all;
    for (const auto& [i, j] : s.collision_pairs) { all.insert(i); all.insert(j); }
    involved.assign(all.begin(), all.end());
    if (involved.size() > 2 && involved.size() < cur.size() && still_fails(involved)) cur = involved;
  }
  // Greedy: drop robots one at a time, those not involved in a collision first.
  std::vector<std::size_t> order;
  for (auto it = cur.rbegin(); it != cur.rend(); ++it)
    if (!std::binary_search(involved.begin(), involved.end(), *it)) order.push_back(*it);
  for (auto it = cur.rbegin(); it != cur.rend(); ++it)
    if (std::binary_search(involved.begin(), involved.end(), *it)) order.push_back(*it);
  const std::size_t floor_size = failure == "collision" ? 2 : 1;
  for (const std::size_t k : order) {
    if (cur.size() <= floor_size || runs >= budget) break;
    std::vector<std::size_t> keep;
    for (const std::size_t x : cur)
      if (x != k) keep.push_back(x);
    if (still_fails(keep)) cur = keep;
  }
  return cur;
}

}  // namespace

io::Scenario minimize(const io::Scenario& sc, const std::string& failure, const metrics::RunSummary& run, int budget) {
  return subset(sc, reduce(sc, failure, run, budget));
}

namespace {

std::string one_line(std::string s) {
  for (char& ch : s)
    if (ch == '\n' || ch == '\r' || ch == ',' || ch == '"') ch = ch == ',' ? ';' : ' ';
  return s;
}

}  // namespace

Row evaluate(const CampaignSpec& spec, const Generated& g, Reproducer* repro) {
  Row row;
  row.gen = g;
  const std::string source = "campaign-" + fmt_index(g.index) + ".yaml";
  io::Scenario sc;
  try {
    sc = io::parse_scenario(g.yaml, source);
  } catch (const InputError& e) {
    row.verdict = "error";
    row.error = one_line(e.what());
    return row;
  }
  row.robots = sc.robots.size();
  auto t0 = std::chrono::steady_clock::now();
  try {
    analysis::CheckOptions opt;
    opt.pairs = spec.check_pairs;
    opt.seed = sc.seed;
    const analysis::CheckReport rep = analysis::check_scenario(sc, opt);
    row.capacity_bound = rep.capacity_bound;
    row.convergence_bound = rep.capacity.bound;
    switch (rep.verdict()) {  // docs/check.md: holds (exit 0), holds with caveats (3), fails (1)
      case analysis::Verdict::holds: row.verdict = "holds"; break;
      case analysis::Verdict::caveats: row.verdict = "caveats"; break;
      case analysis::Verdict::fails: row.verdict = "fails"; break;
    }
    for (const auto& f : rep.findings) {
      if (f.status == analysis::Status::fail) row.fails += (row.fails.empty() ? "" : ";") + f.id();
      if (f.status == analysis::Status::fail && row.first_fail.empty()) row.first_fail = f.id();
      if (f.status == analysis::Status::warn && row.first_caveat.empty()) row.first_caveat = f.id();
    }
  } catch (const std::exception& e) {  // InputError, or anything check throws: this row's error, not the campaign's
    row.verdict = "error";
    row.error = one_line(std::string("check: ") + e.what());
  }
  auto t1 = std::chrono::steady_clock::now();
  row.check_seconds = std::chrono::duration<double>(t1 - t0).count();
  metrics::RunSummary s;
  try {
    row.failure = run_failure(sc, &s);
    row.collisions = s.collisions;
    row.min_clearance = s.min_clearance;
    row.min_distance = s.min_distance;
    row.converged = s.converged;
    row.deadlock = s.deadlock;
    row.convergence_time = s.converged_time ? *s.converged_time : -1.0;
    row.final_W = s.final_W;
  } catch (const std::exception& e) {  // e.g. a curve undefined where a robot flies (InputError)
    row.error = one_line(std::string("run: ") + e.what());
    row.failure.clear();
    row.sim_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t1).count();
    return row;
  }
  auto t2 = std::chrono::steady_clock::now();
  row.sim_seconds = std::chrono::duration<double>(t2 - t1).count();
  if (!row.accepted() || row.failure.empty()) {
    row.failure.clear();
    return row;
  }
  io::Scenario small = minimize(sc, row.failure, s, spec.reduce_runs);
  row.reduce_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t2).count();
  row.reproducer = "reproducers/" + fmt_index(g.index) + ".yaml";
  row.reproducer_robots = small.robots.size();
  if (repro) {
    repro->scenario = std::move(small);
    repro->scenario.name = "campaign-" + fmt_index(g.index) + "-reproducer";
    repro->failure = row.failure;
  }
  return row;
}

Result run_campaign(const CampaignSpec& spec, const RunOptions& opt) {
  Result res;
  res.spec = spec;
  const std::size_t n = opt.scenarios ? opt.scenarios : spec.scenarios;
  res.spec.scenarios = n;
  unsigned threads = opt.threads ? opt.threads : std::max(1u, std::thread::hardware_concurrency());
  threads = static_cast<unsigned>(std::min<std::size_t>(threads, std::max<std::size_t>(1, n)));
  res.threads = threads;
  res.planned = n;
  res.rows.resize(n);
  res.reproducers.resize(n);
  std::vector<char> finished(n, 0);
  std::size_t prefix = 0, last_checkpoint = 0;
  std::atomic<std::size_t> next{0};
  std::size_t done = 0;
  std::mutex mu;
  const auto t0 = std::chrono::steady_clock::now();
  auto work = [&] {
    for (;;) {
      const std::size_t i = next.fetch_add(1);
      if (i >= n) return;
      Row row;
      Reproducer rp;
      try {
        const Generated g = generate(res.spec, i);
        row = evaluate(res.spec, g, &rp);
      } catch (const std::exception& e) {  // InputError from the generator, or anything unexpected: a row, not a crash
        row = Row{};
        row.gen.index = i;
        row.verdict = "error";
        row.error = one_line(e.what());
      }
      std::lock_guard<std::mutex> lock(mu);
      res.rows[i] = std::move(row);
      res.reproducers[i] = std::move(rp);
      finished[i] = 1;
      while (prefix < n && finished[prefix]) ++prefix;
      ++done;
      if (opt.progress) opt.progress(done, n);
      if (opt.checkpoint && opt.checkpoint_every && prefix < n && prefix >= last_checkpoint + opt.checkpoint_every) {
        last_checkpoint = prefix;
        Result part;
        part.spec = res.spec;
        part.planned = n;
        part.threads = threads;
        part.rows.assign(res.rows.begin(), res.rows.begin() + static_cast<std::ptrdiff_t>(prefix));
        part.reproducers.assign(res.reproducers.begin(), res.reproducers.begin() + static_cast<std::ptrdiff_t>(prefix));
        part.wall_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
        opt.checkpoint(part);
      }
    }
  };
  std::vector<std::thread> pool;
  for (unsigned t = 1; t < threads; ++t) pool.emplace_back(work);
  work();
  for (auto& t : pool) t.join();
  res.wall_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return res;
}

}  // namespace perimeter::campaign
