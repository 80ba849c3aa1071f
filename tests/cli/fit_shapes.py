#!/usr/bin/python3
"""Seeded outlines that are not star-shaped, for `perimeter fit` (fit_cli_test.sh):
a U, an E, a T and a C (an annulus sector with rounded ends), random sizes,
rotation, position and tilt, corners rounded (examples/sites/make_sites.py's
rounded()), 1 cm noise, rows in order.
Usage: fit_shapes.py SEED OUT.csv  (prints the kind)"""
import math
import random
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[2] / "examples" / "sites"))
from make_sites import rounded  # noqa: E402


def outline(kind, rng):
    if kind == "U":
        W, H, a = rng.uniform(10, 16), rng.uniform(8, 14), rng.uniform(3, 4.5)
        base = rng.uniform(3, H - 3)
        return rounded([(0, 0), (W, 0), (W, H), (W - a, H), (W - a, base), (a, base), (a, H), (0, H)], rng.uniform(0.6, 1.2))
    if kind == "E":
        W, t, s = rng.uniform(9, 12), rng.uniform(3, 4), rng.uniform(2.5, 4)
        return rounded([(0, 0), (W, 0), (W, t), (t, t), (t, t + s), (0.8 * W, t + s), (0.8 * W, 2 * t + s), (t, 2 * t + s),
                        (t, 2 * t + 2 * s), (W, 2 * t + 2 * s), (W, 3 * t + 2 * s), (0, 3 * t + 2 * s)], rng.uniform(0.6, 1.0))
    if kind == "T":
        W, t, H, s = rng.uniform(11, 16), rng.uniform(3, 4.5), rng.uniform(10, 14), rng.uniform(3, 4.5)
        c = W / 2
        return rounded([(c - s / 2, 0), (c + s / 2, 0), (c + s / 2, H - t), (W, H - t), (W, H), (0, H), (0, H - t),
                        (c - s / 2, H - t)], rng.uniform(0.6, 1.2))
    # C: an annulus sector, its two ends rounded by half circles
    r0, w, span = rng.uniform(4, 6), rng.uniform(3, 4), rng.uniform(1.2, 1.6) * math.pi
    rm = r0 + w / 2
    pts = [((r0 + w) * math.cos(span * i / 60), (r0 + w) * math.sin(span * i / 60)) for i in range(61)]
    for k in range(1, 12):  # the far end: a half circle about the middle of the band
        a = span + math.pi * k / 12
        pts.append((rm * math.cos(span) + w / 2 * math.cos(a), rm * math.sin(span) + w / 2 * math.sin(a)))
    pts += [(r0 * math.cos(span * i / 60), r0 * math.sin(span * i / 60)) for i in range(60, -1, -1)]
    for k in range(1, 12):  # the near end
        a = math.pi + math.pi * k / 12
        pts.append((rm + w / 2 * math.cos(a), w / 2 * math.sin(a)))
    return pts


def main(seed, out):
    rng = random.Random(seed)
    kind = "UETC"[seed % 4]
    path = outline(kind, rng)
    th, ox, oy, z0 = rng.uniform(0, 2 * math.pi), rng.uniform(-50, 50), rng.uniform(-50, 50), rng.uniform(1, 4)
    tilt = rng.choice([0.0, 0.03])
    with open(out, "w") as f:
        f.write(f"# {kind}, seed {seed}\nx,y,z\n")
        for x, y in path:
            X, Y = ox + x * math.cos(th) - y * math.sin(th), oy + x * math.sin(th) + y * math.cos(th)
            f.write(f"{X + rng.gauss(0, 0.01):.4f},{Y + rng.gauss(0, 0.01):.4f},{z0 + tilt * x + rng.gauss(0, 0.01):.4f}\n")
    print(kind)


if __name__ == "__main__":
    main(int(sys.argv[1]), sys.argv[2])
