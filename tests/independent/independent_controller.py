#!/usr/bin/env python3
"""An independent, plain-Python implementation of eq. (4), Defs 1-6 and
eq. (5) with hand-derived gradients, on a curve with tanh, atan2, sqrt and
exp and a negative sigma, for random tight heterogeneous teams. Compares
`perimeter control` with it to 1e-9 relative (|got - ref| / max(1, |ref|)).
Usage: independent_controller.py PERIMETER_BINARY"""
import csv, math, os, random, subprocess, sys, tempfile

# alpha1 = x^2/4 + y^2 - 1 + 0.1 tanh(x y); phi = atan2(y, x+3) + sqrt(x^2+1) - exp(-y^2); sigma = -1.5
ALPHA1 = "x^2/4 + y^2 - 1 + 0.1*tanh(x*y)"
PHI = "atan2(y, x+3) + sqrt(x^2+1) - exp(-y^2)"
SIGMA, RT, EPS, VMAX = -1.5, 0.61, 0.1, 0.25


def alpha1(x, y):
    t = math.tanh(x * y)
    s = 1 - t * t
    return x * x / 4 + y * y - 1 + 0.1 * t, x / 2 + 0.1 * s * y, 2 * y + 0.1 * s * x


def phi(x, y):
    r2 = (x + 3) ** 2 + y * y
    v = math.atan2(y, x + 3) + math.sqrt(x * x + 1) - math.exp(-y * y)
    return v, -y / r2 + x / math.sqrt(x * x + 1), (x + 3) / r2 + 2 * y * math.exp(-y * y)


def dot(a, b):
    return sum(i * j for i, j in zip(a, b))


def sample(q):
    a, ax, ay = alpha1(q[0], q[1])
    p, px, py = phi(q[0], q[1])
    g1, g2 = (ax, ay, 0.0), (-px, -py, SIGMA)
    t = (g1[1] * g2[2] - g1[2] * g2[1], g1[2] * g2[0] - g1[0] * g2[2], g1[0] * g2[1] - g1[1] * g2[0])
    return a, SIGMA * q[2] - p, g1, g2, t


def f(g, b):  # the projection of eq. (4)
    gb = dot(g, b)
    if gb >= 0:
        return b
    gg = dot(g, g)
    return tuple(bi - gb / gg * gi for bi, gi in zip(b, g))


def control(Q, R):
    d0 = 2 * RT
    d1 = d0 + EPS
    rows = []
    for i in range(len(Q)):
        a1, a2, g1, g2, t = sample(Q[i])
        xp = xl = xr = th = 1.0
        for j in range(len(Q)):
            D = math.dist(Q[i], Q[j])
            if j == i or D > R[i]:
                continue
            b1, b2, _, _, tj = sample(Q[j])
            delta = (D * D - d1 * d1) / (R[i] ** 2 - d1 * d1) if D >= d1 else 0.0
            star = 1.0 if D > d1 else ((D * D - d0 * d0) / (d1 * d1 - d0 * d0) if D >= d0 else 0.0)
            diff = tuple(a - b for a, b in zip(Q[i], Q[j]))
            if abs(a1) > abs(b1):
                xp *= abs(delta)
            if abs(a2) > abs(b2):
                xl *= abs(delta)
            if dot(diff, t) < dot(tuple(-d for d in diff), tj):
                xr *= abs(delta)
            th *= abs(star)
        p, l, r = xp * th, xl * th, xr
        G1, G2 = tuple(2 * a1 * g for g in g1), tuple(2 * a2 * g for g in g2)
        u = tuple(-p * a - l * b + r * c for a, b, c in zip(f(G2, G1), f(G1, G2), t))
        n = math.sqrt(dot(u, u))
        v = u if n <= VMAX else tuple(c * VMAX / n for c in u)
        rows.append(u + (p, l, r) + v)
    return rows


def case(binary, seed, work):
    rng = random.Random(seed)
    Q, r, R = [], [], []
    while len(Q) < 12:
        q = (rng.uniform(-2.2, 2.2), rng.uniform(-1.6, 1.6), rng.uniform(-0.8, 0.8))
        ri = rng.uniform(0.15, 0.3)
        if all(math.dist(q, o) > ri + ro + 0.02 for o, ro in zip(Q, r)):
            Q.append(q), r.append(ri), R.append(rng.uniform(1.2, 2.0))
    scen, pos = os.path.join(work, "s.yaml"), os.path.join(work, "p.csv")
    with open(scen, "w") as fh:
        fh.write('curve:\n  alpha1: "%s"\n  phi: "%s"\n  sigma: %r\n' % (ALPHA1, PHI, SIGMA))
        fh.write("team:\n  augmented_radius: %r\n  epsilon: %r\n  robots:\n" % (RT, EPS))
        for i, q in enumerate(Q):
            fh.write("    - {id: %d, position: [%r, %r, %r], radius: %r, sensing_radius: %r}\n" % (i, *q, r[i], R[i]))
        fh.write("control: {v_max: %r}\n" % VMAX)
    with open(pos, "w") as fh:
        fh.write("id,x,y,z\n" + "".join("%d,%r,%r,%r\n" % (i, *q) for i, q in enumerate(Q)))
    out = subprocess.run([binary, "control", "--scenario", scen, "--positions", pos], capture_output=True, text=True)
    assert out.returncode == 0, out.stderr
    got = list(csv.reader(out.stdout.splitlines()))[1:]
    ref = control(Q, R)
    worst = max(abs(float(a) - b) / max(1.0, abs(b)) for g, e in zip(got, ref) for a, b in zip(g[1:], e))
    modulated = sum(1 for e in ref if e[3] < 1 or e[5] < 1)
    return worst, modulated, len(got) == len(ref)


if __name__ == "__main__":
    failed = 0
    with tempfile.TemporaryDirectory() as work:
        for seed in range(1, 9):
            worst, mod, same_rows = case(sys.argv[1], seed, work)
            ok = same_rows and worst <= 1e-9 and mod > 0
            failed += not ok
            print("seed %d: worst relative difference %.3g, %d modulated robots: %s"
                  % (seed, worst, mod, "ok" if ok else "FAIL"))
    print("independent: %d passed, %d failed" % (8 - failed, failed))
    sys.exit(1 if failed else 0)
