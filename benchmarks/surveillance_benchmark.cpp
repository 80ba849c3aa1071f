// SPDX-License-Identifier: MIT
// Micro-benchmark of one surveillance record (metrics::SurveillanceAccumulator
// ::record): N robots circulating the paper's curve scaled as in the numpy
// comparison's on_curve team (1.35 m apart, 0.2 m/s, dt = 0.02 s), every robot
// on watch. Not a test: it reports robots recorded per second (items/s).
#include <benchmark/benchmark.h>

#include <vector>

#include "perimeter/curve/arc_length.hpp"
#include "perimeter/curve/curve.hpp"
#include "perimeter/metrics/surveillance.hpp"

namespace {

using perimeter::Vec3;
namespace curve = perimeter::curve;
namespace metrics = perimeter::metrics;

void BM_SurveillanceRecord(benchmark::State& state) {
  const auto n = static_cast<std::size_t>(state.range(0));
  const double scale = 1.35 * static_cast<double>(n) / 10.2414;  // numpy_swarm.py's scale_for
  const curve::ArcLength arc = curve::ArcLength::of_curve(curve::scale_curve(curve::make_paper_curve(), scale));
  metrics::SurveillanceParams p;
  p.watch_distance = 0.61;
  p.from = 0.0;
  metrics::SurveillanceAccumulator acc(arc, n, p);
  // 400 states of the team (precomputed), replayed with time going on.
  constexpr std::size_t kFrames = 400;
  constexpr double dt = 0.02, v = 0.2;
  std::vector<std::vector<Vec3>> frames(kFrames, std::vector<Vec3>(n));
  for (std::size_t k = 0; k < kFrames; ++k) {
    for (std::size_t i = 0; i < n; ++i) {
      const double s = arc.length() * static_cast<double>(i) / static_cast<double>(n) + v * dt * static_cast<double>(k);
      frames[k][i] = arc.point_at(s) + Vec3(0.0, 0.0, 0.01 * static_cast<double>(i % 7));
    }
  }
  std::size_t k = 0;
  for (auto _ : state) {
    acc.record(dt * static_cast<double>(k), frames[k % kFrames], true);
    ++k;
  }
  benchmark::DoNotOptimize(acc.step());
  state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations() * n));
  state.counters["segments"] = static_cast<double>(arc.segments());
  state.counters["mean_segment_m"] = arc.mean_segment();
}
BENCHMARK(BM_SurveillanceRecord)->Arg(1000)->Arg(100000);

}  // namespace

BENCHMARK_MAIN();
