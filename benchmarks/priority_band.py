#!/usr/bin/env python3
# SPDX-License-Identifier: MIT
"""Does Def. 6's tie band (control.priority_tolerance) matter when robots see
noisy positions? Half-turn-symmetric teams (exact ties in the noise-free model)
flown through the quadrotor pipeline (Sec. 5.2) with 1 mm and 10 mm motion
capture noise, for several bands; prints a Markdown table
(benchmarks/results/priority_band_quadrotor.md, docs/priority.md).

usage: /usr/bin/python3 benchmarks/priority_band.py build/perimeter [WORKDIR]
"""
import collections
import itertools
import json
import math
import subprocess
import sys
import tempfile

CURVES = {  # alpha1 and Phi even in (x, y): symmetric under a half turn
    "peanut": ('{alpha1: "((x^2 + y^2)^2 - 8*(x^2 - y^2) - 0.5)/20", phi: "1"}', 3.5, 2.0),
    "circle": ('{alpha1: "x^2 + y^2 - 9", phi: "0"}', 2.0, 0.5),
    "ellipse": ('{alpha1: "x^2/16 + y^2/4 - 1", phi: "-0.1*(x^2 + y^2)"}', 5.0, 1.0),
}


def main():
    exe = sys.argv[1]
    work = sys.argv[2] if len(sys.argv) > 2 else tempfile.mkdtemp(prefix="priority_band_")
    agg = collections.defaultdict(lambda: [0, 0, math.inf, 0])
    for (name, (curve, ring, z)), n, noise, seed, tol in itertools.product(
            CURVES.items(), [2, 4], [0.001, 0.01], [1, 2, 3], [0.0, 0.05, 0.2]):
        robots = "\n".join(
            f"    - {{id: {k}, position: [{ring * math.cos(2 * math.pi * k / n):.17g}, "
            f"{ring * math.sin(2 * math.pi * k / n):.17g}, {z}]}}" for k in range(n))
        text = f"""curve: {curve}
team:
  augmented_radius: 0.6
  epsilon: 0.1
  defaults: {{radius: 0.3, sensing_radius: 1.4}}
  robots:
{robots}
control: {{v_max: 0.2, priority_tolerance: {tol}}}
simulation: {{model: quadrotor, duration: 90, seed: {seed}}}
vehicle: {{preset: hummingbird}}
pipeline: {{mocap_noise: {noise}}}
"""
        stem = f"{work}/{name}_{n}_{noise}_{seed}_{tol}"
        with open(stem + ".yaml", "w") as f:
            f.write(text)
        subprocess.run([exe, "run", stem + ".yaml", "--trajectory", "none", "--out", stem], check=True,
                       capture_output=True)
        with open(stem + "/summary.json") as f:
            s = json.load(f)
        a = agg[(name, n, noise, tol)]
        a[0] += 1
        a[1] += s["collisions"] > 0
        a[2] = min(a[2], s["min_distance"])
        a[3] += bool(s["converged"])
    print("| curve | N | mocap noise [m] | priority_tolerance [m] | runs | runs with a collision "
          "| min distance [m] | converged |")
    print("|---|---|---|---|---|---|---|---|")
    for k, v in sorted(agg.items()):
        print(f"| {k[0]} | {k[1]} | {k[2]} | {k[3]} | {v[0]} | {v[1]} | {v[2]:.3f} | {v[3]} |")


if __name__ == "__main__":
    main()
