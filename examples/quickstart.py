# SPDX-License-Identifier: MIT
"""perimeter from Python in a few lines: load a scenario, run it, read arrays.

    PYTHONPATH=build/python /usr/bin/python3 examples/quickstart.py [SCENARIO]

(or without PYTHONPATH once installed: see the README)."""
import sys

import numpy as np

import perimeter

scenario = perimeter.load_scenario(sys.argv[1] if len(sys.argv) > 1 else None)  # None: the built-in six robots
result = perimeter.run(scenario, log_every=10)

print(f"{scenario.name}: {len(scenario.robots)} robots, {scenario.simulation.steps()} steps")
print("trajectory", result.positions.shape, "(logged steps, robots, xyz)")
W = result.metrics["W"]
print(f"W {W[0]:.6g} -> {W[-1]:.6g}")
print("converged:", result.summary["converged"], " collisions:", result.summary["collisions"])

# The same controller, one robot: its command from its position and its neighbours.
controller = scenario.controller()
q = result.positions[0]  # every robot at t = 0
out = controller.compute(q[0], scenario.robots[0].params, q[1:])
print("robot 0 at t = 0: v =", np.array2string(out.v, precision=6), "phi =", out.phi, "state =", out.state.name)
assert np.array_equal(out.v, result.velocities[0, 0])  # the simulator applied exactly this command
