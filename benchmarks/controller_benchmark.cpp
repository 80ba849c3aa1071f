// SPDX-License-Identifier: MIT
// Micro-benchmarks of the per-robot step: curve evaluation (preset vs
// expression) and one controller call with k neighbours. Not a test: it
// reports throughput (items/s).
#include <benchmark/benchmark.h>

#include <random>
#include <vector>

#include "perimeter/control/controller.hpp"
#include "perimeter/curve/expression_function.hpp"

namespace {

using perimeter::Vec3;
namespace curve = perimeter::curve;
namespace control = perimeter::control;

curve::Curve paper_as_expressions() {
  return curve::Curve(curve::make_expression_function("0.3*x^4 - 0.03*x^2*y^2 + 0.3*y^4 - 1"),
                      curve::make_expression_function("-0.5*(x^2 + y^2) - 1"), 1.0);
}

std::vector<Vec3> points(std::size_t n) {
  std::mt19937_64 rng(1);
  std::uniform_real_distribution<double> U(-2, 2);
  std::vector<Vec3> p(n);
  for (auto& v : p) v = Vec3(U(rng), U(rng), U(rng) - 2);
  return p;
}

void curve_eval(benchmark::State& state, const curve::Curve& c) {
  const auto p = points(1024);
  std::size_t k = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(c.evaluate(p[k++ & 1023]));
  }
  state.SetItemsProcessed(state.iterations());
}

void BM_CurvePreset(benchmark::State& s) { curve_eval(s, curve::make_paper_curve()); }
void BM_CurveExpression(benchmark::State& s) { curve_eval(s, paper_as_expressions()); }
BENCHMARK(BM_CurvePreset);
BENCHMARK(BM_CurveExpression);

// One robot's command from precomputed neighbour samples (the simulator's
// path), with k neighbours all inside R (every branch of Defs 3-6 runs).
void BM_ControllerStep(benchmark::State& state) {
  control::TeamParams team;
  team.augmented_radius = 0.61;
  const control::Controller c(curve::make_paper_curve(), team);
  const auto k = static_cast<std::size_t>(state.range(0));
  std::mt19937_64 rng(2);
  std::uniform_real_distribution<double> U(-0.8, 0.8);
  const Vec3 q(1.4, 0.1, -2.0);
  std::vector<control::NeighbourSample> nb;
  for (std::size_t j = 0; j < k; ++j) nb.push_back(c.sample(q + Vec3(U(rng), U(rng), U(rng)), static_cast<int>(j) + 1));
  const curve::CurveSample own = c.curve().evaluate(q);
  control::ControlOutput out;
  for (auto _ : state) {
    c.compute(q, own, 0, control::RobotParams{0.3, 1.4}, nb, out);
    benchmark::DoNotOptimize(out);
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_ControllerStep)->Arg(0)->Arg(4)->Arg(16);

}  // namespace

BENCHMARK_MAIN();
