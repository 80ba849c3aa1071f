// SPDX-License-Identifier: MIT
// Vehicle-steps per second of the 1 kHz inner loop: Se3Controller::compute +
// unmix + step() for one vehicle (hovering after a small offset, so every
// branch of the normal path runs).
#include <benchmark/benchmark.h>

#include "perimeter/dynamics/quadrotor.hpp"
#include "perimeter/dynamics/se3_controller.hpp"

namespace {

using namespace perimeter::dynamics;  // NOLINT: benchmark translation unit

void run(benchmark::State& bench, const QuadrotorParams& p, const Se3ControllerParams& k) {
  const Se3Controller ctrl(p, k);
  QuadrotorState s = hover_state(p, perimeter::Vec3(0.05, -0.05, 0.02));
  s.Omega = perimeter::Vec3(0.1, -0.2, 0.05);
  const DesiredState d;
  Se3Output out;
  for (auto _ : bench) {
    ctrl.compute(s, d, out);
    step(p, s, ctrl.rotor_commands(out), 1e-3);
    benchmark::DoNotOptimize(s);
  }
  bench.SetItemsProcessed(bench.iterations());
}

void BM_ControllerAndStep_Hummingbird(benchmark::State& bench) {
  run(bench, QuadrotorParams::hummingbird(), Se3ControllerParams::hummingbird());
}
void BM_ControllerAndStep_Crazyflie(benchmark::State& bench) {
  run(bench, QuadrotorParams::crazyflie(), Se3ControllerParams::crazyflie());
}

void BM_StepOnly(benchmark::State& bench) {
  const QuadrotorParams p = QuadrotorParams::hummingbird();
  QuadrotorState s = hover_state(p, perimeter::Vec3::Zero());
  s.Omega = perimeter::Vec3(0.1, -0.2, 0.05);
  const Vec4 cmd = Vec4::Constant(p.hover_thrust());
  for (auto _ : bench) {
    step(p, s, cmd, 1e-3);
    benchmark::DoNotOptimize(s);
  }
  bench.SetItemsProcessed(bench.iterations());
}

BENCHMARK(BM_ControllerAndStep_Hummingbird);
BENCHMARK(BM_ControllerAndStep_Crazyflie);
BENCHMARK(BM_StepOnly);

}  // namespace

BENCHMARK_MAIN();
