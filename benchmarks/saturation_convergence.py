#!/usr/bin/env python3
# SPDX-License-Identifier: MIT
"""How often do random teams under capacity converge with each velocity limit
(control.saturation: clip, normalize, scaled; docs/saturation.md)? Seeded
random starts (team.generate layout random) on four curves, team sizes 30-85%
of the arc-length bound; `perimeter run` for 150 s each. Prints a Markdown
table (benchmarks/results/saturation_convergence.md).

usage: /usr/bin/python3 benchmarks/saturation_convergence.py build/perimeter [SEEDS] [WORKDIR]
"""
import collections
import itertools
import json
import math
import subprocess
import sys
import tempfile

# name: (curve, start disc radius, start height, floor(L / (2 r~ + eps)))
CURVES = {
    "ellipse 4x2": ('{alpha1: "x^2/16 + y^2/4 - 1", phi: "0"}', 5.0, 0.0, 14),
    "circle r=3": ('{alpha1: "x^2 + y^2 - 9", phi: "0"}', 4.0, 0.0, 14),
    "paper (Sec. 5.3)": ('{preset: paper}', 2.5, -2.0, 7),
    "squircle": ('{alpha1: "(x^4 + y^4 - 81)/50", phi: "0"}', 4.5, 0.0, 16),
}
MODES = ["clip", "normalize", "scaled"]


def wilson(k, n, z=1.96):
    if n == 0:
        return (0.0, 1.0)
    p = k / n
    d = 1 + z * z / n
    c = (p + z * z / (2 * n)) / d
    h = z * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n)) / d
    return (max(0.0, c - h), min(1.0, c + h))


def main():
    exe = sys.argv[1]
    seeds = int(sys.argv[2]) if len(sys.argv) > 2 else 16
    work = sys.argv[3] if len(sys.argv) > 3 else tempfile.mkdtemp(prefix="saturation_")
    res = collections.defaultdict(collections.Counter)
    for (name, (curve, rad, z, cap)), frac, seed, mode in itertools.product(
            CURVES.items(), [0.3, 0.5, 0.7, 0.85], range(1, seeds + 1), MODES):
        n = max(2, int(frac * cap))
        text = f"""curve: {curve}
team:
  augmented_radius: 0.6
  epsilon: 0.1
  defaults: {{radius: 0.3, sensing_radius: 1.4}}
  generate: {{layout: random, count: {n}, seed: {seed}, center: [0, 0, {z}], radius: {rad}, z_range: [{z - 1}, {z + 1}], min_separation: 1.35}}
control: {{v_max: 0.2, saturation: {mode}}}
simulation: {{duration: 150}}
"""
        stem = f"{work}/{abs(hash(name)) % 10000}_{n}_{seed}_{mode}"
        with open(stem + ".yaml", "w") as f:
            f.write(text)
        subprocess.run([exe, "run", stem + ".yaml", "--trajectory", "none", "--out", stem], check=True,
                       capture_output=True)
        with open(stem + "/summary.json") as f:
            s = json.load(f)
        for key in (name, "all"):
            c = res[(key, mode)]
            c["runs"] += 1
            c["converged"] += bool(s["converged"])
            c["deadlock"] += bool(s["deadlock"])
            c["collision"] += s["collisions"] > 0
    print("| curve | saturation | runs | converged (95% CI) | deadlock | collision |")
    print("|---|---|---|---|---|---|")
    for key in list(CURVES) + ["all"]:
        for mode in MODES:
            c = res[(key, mode)]
            lo, hi = wilson(c["converged"], c["runs"])
            print(f"| {key} | {mode} | {c['runs']} | {c['converged']} ({100 * c['converged'] / c['runs']:.0f}%, "
                  f"{100 * lo:.0f}-{100 * hi:.0f}%) | {c['deadlock']} | {c['collision']} |")


if __name__ == "__main__":
    main()
