#!/usr/bin/python3
"""Regenerates the example sites of `perimeter fit` (docs/curve_tools.md).

Samples of closed 3D curves with survey noise (seeded, so the files are
reproducible): x, y, z in metres.
  star.csv    a five-pointed star-shaped site, rows in order, z varying
  lshape.csv  an L-shaped (non-convex) site with rounded corners, rows shuffled
  kidney.csv  a kidney-shaped (non-convex) site, rows in order, uneven spacing
  ushape.csv  a U-shaped building (not star-shaped: no point sees the whole
              outline), rows in order, z constant
"""
import math
import random
import sys
from pathlib import Path

OUT = Path(sys.argv[1]) if len(sys.argv) > 1 else Path(__file__).resolve().parent


def write(name, rows, header="star-shaped site"):
    with open(OUT / name, "w") as f:
        f.write(f"# {header}\n")
        f.write("x,y,z\n")
        for x, y, z in rows:
            f.write(f"{x:.4f},{y:.4f},{z:.4f}\n")


def star(rng):
    rows = []
    n = 60
    for i in range(n):
        t = 2 * math.pi * i / n
        r = 4.0 * (1 + 0.22 * math.cos(5 * t))
        x, y = 10.0 + r * math.cos(t), -3.0 + r * math.sin(t)
        z = 2.0 + 0.4 * math.sin(t) + 0.2 * math.cos(2 * t)
        rows.append((x + rng.gauss(0, 0.01), y + rng.gauss(0, 0.01), z + rng.gauss(0, 0.01)))
    return rows


def rounded(pts, rad=1.0):
    """The polygon `pts` (counter-clockwise) with every corner rounded by a
    quadratic Bezier curve of reach `rad`, straight parts every ~0.6 m."""
    path = []
    m = len(pts)
    for i in range(m):
        p0, p1, p2 = pts[i - 1], pts[i], pts[(i + 1) % m]
        d0 = ((p1[0] - p0[0]), (p1[1] - p0[1]))
        d1 = ((p2[0] - p1[0]), (p2[1] - p1[1]))
        l0, l1 = math.hypot(*d0), math.hypot(*d1)
        u0 = (d0[0] / l0, d0[1] / l0)
        u1 = (d1[0] / l1, d1[1] / l1)
        a = (p1[0] - rad * u0[0], p1[1] - rad * u0[1])
        b = (p1[0] + rad * u1[0], p1[1] + rad * u1[1])
        # quadratic Bezier through the corner: a smooth rounded corner
        for k in range(5):
            s = k / 4
            x = (1 - s) ** 2 * a[0] + 2 * (1 - s) * s * p1[0] + s * s * b[0]
            y = (1 - s) ** 2 * a[1] + 2 * (1 - s) * s * p1[1] + s * s * b[1]
            path.append((x, y))
        # the straight part to the next corner
        q = (p2[0] - rad * u1[0], p2[1] - rad * u1[1])
        length = math.hypot(q[0] - b[0], q[1] - b[1])
        steps = max(1, int(round(length / 0.6)))
        for k in range(1, steps):
            s = k / steps
            path.append((b[0] + s * (q[0] - b[0]), b[1] + s * (q[1] - b[1])))
    return path


def lshape(rng):
    # An L of arms 8 m and 4 m wide (outer 8 x 8 m), corners rounded with radius 1 m,
    # traced counter-clockwise at 0.5 m spacing.
    path = rounded([(0, 0), (8, 0), (8, 4), (4, 4), (4, 8), (0, 8)])
    rows = []
    for x, y in path:
        z = 3.0 + 0.05 * x - 0.03 * y
        rows.append((x + rng.gauss(0, 0.01), y + rng.gauss(0, 0.01), z + rng.gauss(0, 0.01)))
    rng.shuffle(rows)
    return rows


def ushape(rng):
    # A U-shaped building, 12 m wide and 10 m deep, arms 4 m wide around a
    # courtyard 4 m wide and 6 m deep, open to +y; corners rounded (1 m), 2.5 m up.
    path = rounded([(0, 0), (12, 0), (12, 10), (8, 10), (8, 4), (4, 4), (4, 10), (0, 10)])
    return [(30.0 + x + rng.gauss(0, 0.01), 5.0 + y + rng.gauss(0, 0.01), 2.5 + rng.gauss(0, 0.01)) for x, y in path]


def kidney(rng):
    rows = []
    t = 0.0
    while t < 2 * math.pi - 1e-9:
        r = 5.0 * (1 - 0.3 * math.cos(2 * t) + 0.12 * math.cos(3 * t)) + 0.8 * math.sin(t)
        # the kidney: an inward dent at t = pi / 2
        r -= 2.2 * math.exp(-((t - math.pi / 2) / 0.45) ** 2)
        x, y = -20.0 + r * math.cos(t), 15.0 + r * math.sin(t)
        z = 5.0 + 0.8 * math.cos(t - 0.5)
        rows.append((x + rng.gauss(0, 0.015), y + rng.gauss(0, 0.015), z + rng.gauss(0, 0.015)))
        t += 0.06 + 0.05 * (1 + math.sin(3 * t))  # uneven spacing
    return rows


if __name__ == "__main__":
    rng = random.Random(5)
    write("star.csv", star(rng), "star-shaped site: r = 4 (1 + 0.22 cos 5t) about (10, -3), rows in order, noise 1 cm")
    write("lshape.csv", lshape(rng), "L-shaped site (8 x 8 m, arms 4 m wide, rounded corners), rows SHUFFLED, noise 1 cm")
    write("kidney.csv", kidney(rng), "kidney-shaped site about (-20, 15), rows in order, uneven spacing, noise 1.5 cm")
    write("ushape.csv", ushape(rng), "U-shaped building (12 x 10 m, arms 4 m, courtyard 4 x 6 m open to +y), not star-shaped, "
          "rows in order, noise 1 cm")
