// SPDX-License-Identifier: MIT
// 02: simulate a team. Load a scenario (a YAML file, or the built-in
// default: the paper's curve with six robots), run the kinematic model of
// eq. (1) on the simulator `perimeter run` uses, watch W of eq. (6) on the
// way, and print what the run amounts to (summary.json's figures). Links
// perimeter::io (the scenario reader) and perimeter::sim.
//
//   02_simulate_a_team [SCENARIO.yaml]
//
// The figures are, bit for bit, those of `perimeter run` on the same
// scenario (summary.json, and metrics.csv's W at the printed times): the
// same engine, the same controller, one process.
#include <cstdio>
#include <exception>
#include <vector>

#include "perimeter/core/error.hpp"
#include "perimeter/io/scenario.hpp"
#include "perimeter/sim/simulation.hpp"
#include "perimeter/sim/swarm_engine.hpp"

namespace {

// Called at every state k = 0 .. steps (t = k dt) once its commands are
// computed: print W every 10 s of simulated time.
class PrintW : public perimeter::sim::StepObserver {
 public:
  explicit PrintW(std::size_t every) : every_(every) {}
  void on_state(std::size_t k, double t, const perimeter::sim::SwarmView&,
                const perimeter::metrics::StepMetrics& m) override {
    if (k % every_ == 0) std::printf("t %.17g W %.17g min_distance %.17g\n", t, m.W, m.min_distance);
  }

 private:
  std::size_t every_;
};

}  // namespace

int main(int argc, char** argv) {
  namespace io = perimeter::io;
  namespace sim = perimeter::sim;
  try {
    // Validated and resolved: defaults applied, generators expanded. Bad input
    // throws perimeter::InputError naming the file, line and field.
    const io::Scenario sc = argc > 1 ? io::load_scenario_file(argv[1])
                                     : io::parse_scenario(io::default_scenario_yaml(), "<default>");
    for (const auto& w : sc.warnings) std::printf("warning: %s\n", w.c_str());
    std::printf("scenario %s: %zu robots, %zu steps of %g s\n", sc.name.c_str(), sc.robots.size(),
                sc.simulation.steps(), sc.simulation.dt);

    // The robots of eq. (1), q_{k+1} = q_k + dt v_k, every command from one
    // snapshot, one controller per robot (the same control::Controller as in
    // example 01). Any thread count gives the same bytes.
    sim::SwarmEngine engine(perimeter::control::Controller(sc.curve, sc.team), sc.robots);
    const std::size_t every = static_cast<std::size_t>(10.0 / sc.simulation.dt + 0.5);
    PrintW observer(every > 0 ? every : 1);
    const perimeter::metrics::RunSummary s = sim::run(engine, sc.simulation, &observer, 0);

    std::printf("initial_W %.17g\n", s.initial_W);
    std::printf("final_W %.17g\n", s.final_W);
    std::printf("converged %s\n", s.converged ? "true" : "false");
    std::printf("converged_time %.17g\n", s.converged_time ? *s.converged_time : -1.0);
    std::printf("min_distance %.17g\n", s.min_distance);
    std::printf("min_distance_time %.17g\n", s.min_distance_time);
    std::printf("min_clearance %.17g\n", s.min_clearance);
    std::printf("collisions %zu\n", s.collisions);
    std::printf("deadlock %s\n", s.deadlock ? "true" : "false");
    for (std::size_t i = 0; i < engine.size(); ++i) {
      const perimeter::Vec3& q = engine.position(i);
      std::printf("robot %d final %.17g %.17g %.17g\n", engine.id(i), q.x(), q.y(), q.z());
    }
  } catch (const perimeter::InputError& e) {
    std::fprintf(stderr, "error: %s\n", e.what());
    return 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "error: %s\n", e.what());
    return 1;
  }
  return 0;
}
