#!/usr/bin/python3
# SPDX-License-Identifier: MIT
"""An independent, vectorised numpy implementation of the kinematic swarm
(eq. (1), eq. (4), Defs 1-6, eq. (5), Sec. 5.2's clip) on the paper's curve
(Sec. 5.3) scaled by s (`curve.scale`), with all-pairs distances: the kind
of implementation the issue compares against.

  numpy_swarm.py PERIMETER check       its commands equal `perimeter control`
                                       (1e-9 relative) on a dense cloud
  numpy_swarm.py PERIMETER bench [N..] robot-steps/s of numpy and of
                                       `perimeter run` on the same team, and
                                       the ratio (benchmarks/results/)

Uses Debian's /usr/bin/python3 with python3-numpy only.
"""
import csv, json, os, subprocess, sys, tempfile, time

import numpy as np

RT, EPS, VMAX, DT = 0.61, 0.1, 0.2, 0.02
A, B, C, D, E = 0.3, 0.03, 0.3, -0.5, 1.0


def curve(q, s):
    """alpha1, alpha2 and their gradients of s Gamma (paper curve), by hand:
    alpha1_s(q) = s alpha1(q / s), Phi_s(q) = s Phi(q / s) (`curve.scale`)."""
    x, y, z = q[:, 0] / s, q[:, 1] / s, q[:, 2]
    a1 = s * (A * x**4 - B * x**2 * y**2 + C * y**4 - 1)
    g1 = np.zeros_like(q)
    g1[:, 0] = 4 * A * x**3 - 2 * B * x * y**2
    g1[:, 1] = -2 * B * x**2 * y + 4 * C * y**3
    phi = s * (D * (x**2 + y**2) - E)
    a2 = z - phi
    g2 = np.empty_like(q)
    g2[:, 0] = -2 * D * x
    g2[:, 1] = -2 * D * y
    g2[:, 2] = 1.0
    return a1, a2, g1, g2


def proj(g, b):
    """f of eq. (4), row-wise."""
    gb = np.einsum("ij,ij->i", g, b)
    gg = np.einsum("ij,ij->i", g, g)
    k = np.where((gb < 0) & (gg > 0), gb / np.where(gg > 0, gg, 1.0), 0.0)
    return b - k[:, None] * g


def commands(q, R, s):
    """(u, phi, lambda, rho, v) for every robot: Defs 1-6, eq. (5), eq. (4)."""
    a1, a2, g1, g2 = curve(q, s)
    t = np.cross(g1, g2)
    d0, d1 = 2 * RT, 2 * RT + EPS
    diff = q[:, None, :] - q[None, :, :]            # q_i - q_j
    dist = np.sqrt(np.einsum("ijk,ijk->ij", diff, diff))
    n = len(q)
    det = (dist <= R[:, None]) & ~np.eye(n, dtype=bool)   # Def. 1
    d2 = dist * dist
    Rr = R[:, None]
    delta = np.where(dist >= d1, (d2 - d1 * d1) / (Rr * Rr - d1 * d1), 0.0)  # Def. 3
    star = np.where(dist > d1, 1.0, np.where(dist >= d0, (d2 - d0 * d0) / (d1 * d1 - d0 * d0), 0.0))  # Def. 4
    lam_ij = np.einsum("ijk,ik->ij", diff, t)        # Def. 5
    lam_ji = np.einsum("ijk,jk->ij", -diff, t)
    pp = np.abs(a1)[:, None] > np.abs(a1)[None, :]   # Def. 6
    pl = np.abs(a2)[:, None] > np.abs(a2)[None, :]
    pr = lam_ij < lam_ji
    ad = np.abs(delta)
    xi_p = np.prod(np.where(det & pp, ad, 1.0), axis=1)
    xi_l = np.prod(np.where(det & pl, ad, 1.0), axis=1)
    xi_r = np.prod(np.where(det & pr, ad, 1.0), axis=1)
    theta = np.prod(np.where(det, np.abs(star), 1.0), axis=1)
    ph, la, rh = xi_p * theta, xi_l * theta, xi_r    # eq. (5)
    G1, G2 = 2 * a1[:, None] * g1, 2 * a2[:, None] * g2
    u = -ph[:, None] * proj(G2, G1) - la[:, None] * proj(G1, G2) + rh[:, None] * t  # eq. (4)
    nu = np.linalg.norm(u, axis=1)
    v = np.where((nu > VMAX)[:, None], u * (VMAX / np.where(nu > 0, nu, 1.0))[:, None], u)  # Sec. 5.2 clip
    return u, ph, la, rh, v


def scenario(path, n, layout, scale, extra="", jitter=0.0):
    gen = "{layout: on_curve, count: %d, jitter: %r}" % (n, jitter) if layout == "on_curve" else \
        "{layout: cloud, count: %d, radius: 1.0, min_separation: 0.61, seed: 5}" % n
    with open(path, "w") as fh:
        fh.write("name: numpy_%s_%d\ncurve: {preset: paper, scale: %r}\n" % (layout, n, scale))
        fh.write("team: {augmented_radius: %r, epsilon: %r, generate: %s}\n" % (RT, EPS, gen))
        fh.write("control: {v_max: %r}\n%s" % (VMAX, extra))


def start_positions(binary, scen, work):
    out = os.path.join(work, "start")
    subprocess.run([binary, "run", scen, "--out", out, "-q", "--log-every", "100000000"], check=True,
                   stdout=subprocess.DEVNULL)
    rows = {}
    with open(os.path.join(out, "trajectory.csv")) as fh:
        for r in csv.DictReader(fh):
            if float(r["t"]) == 0.0:
                rows[int(r["id"])] = (float(r["x"]), float(r["y"]), float(r["z"]))
    ids = sorted(rows)
    return ids, np.array([rows[i] for i in ids])


def scale_for(n, layout):
    # Paper curve length 10.2414 m at scale 1; on_curve 1.35 m apart (two
    # neighbours within R = 1.4), cloud 0.61 n m of curve (~6 neighbours).
    return max(1.0, (1.35 if layout == "on_curve" else 0.61) * n / 10.2414)


def check(binary):
    with tempfile.TemporaryDirectory() as work:
        worst_all, modulated = 0.0, 0
        # Robots exactly on Gamma have |alpha1| ~ 1e-16: Def. 6's priorities
        # compare rounding noise there, so the on-curve case is jittered.
        for layout, n in (("cloud", 150), ("on_curve", 60)):
            scen = os.path.join(work, "s.yaml")
            scale = scale_for(n, layout) * (1.37 / 1.35 if layout == "on_curve" else 1.0)
            scenario(scen, n, layout, scale, "simulation: {duration: 0.02}\n", jitter=0.01)
            ids, q = start_positions(binary, scen, work)
            pos = os.path.join(work, "p.csv")
            with open(pos, "w") as fh:
                fh.write("id,x,y,z\n" + "".join("%d,%r,%r,%r\n" % (i, *p) for i, p in zip(ids, q)))
            out = subprocess.run([binary, "control", "--scenario", scen, "--positions", pos], capture_output=True,
                                 text=True, check=True)
            got = np.array([[float(v) for v in r[1:]] for r in list(csv.reader(out.stdout.splitlines()))[1:]])
            u, ph, la, rh, v = commands(q, np.full(len(q), 1.4), scale)
            ref = np.column_stack([u, ph, la, rh, v])
            worst = float(np.max(np.abs(got - ref) / np.maximum(1.0, np.abs(ref))))
            modulated += int(np.sum((ph < 1) | (rh < 1)))
            worst_all = max(worst_all, worst)
            print("%s N=%d: worst relative difference to perimeter control %.3g" % (layout, n, worst))
        ok = worst_all <= 1e-9 and modulated > 0
        print("numpy reference: %d passed, %d failed" % (int(ok), int(not ok)))
        return 0 if ok else 1


def bench(binary, sizes):
    lines = ["layout,robots,numpy_robot_steps_per_s,perimeter_robot_steps_per_s,ratio,perimeter_threads"]
    with tempfile.TemporaryDirectory() as work:
        for layout in ("on_curve", "cloud"):
            for n in sizes:
                s = scale_for(n, layout)
                scen = os.path.join(work, "s.yaml")
                scenario(scen, n, layout, s, "simulation: {duration: 0.02}\n")
                _, q = start_positions(binary, scen, work)
                R = np.full(n, 1.4)
                steps, t0 = 0, time.perf_counter()
                while True:
                    v = commands(q, R, s)[4]
                    q = q + DT * v  # eq. (1)
                    steps += 1
                    el = time.perf_counter() - t0
                    if el > 2.0 and steps >= 3:
                        break
                np_rate = n * steps / el
                # perimeter on the same team: enough steps for about a second.
                dur = max(0.1, round(DT * max(20, int(3e7 / n) // 1), 2))
                scenario(scen, n, layout, s, "simulation: {duration: %r}\n" % min(dur, 200.0))
                out = os.path.join(work, "run")
                subprocess.run([binary, "run", scen, "--out", out, "-q", "--log-every", "100000000"], check=True,
                               stdout=subprocess.DEVNULL)
                summ = json.load(open(os.path.join(out, "summary.json")))
                pr = summ["robot_steps_per_second"]
                lines.append("%s,%d,%.4g,%.4g,%.1f,%s" % (layout, n, np_rate, pr, pr / np_rate, os.cpu_count()))
                print(lines[-1], flush=True)
    return lines


if __name__ == "__main__":
    if len(sys.argv) < 3 or sys.argv[2] not in ("check", "bench"):
        print(__doc__)
        sys.exit(2)
    if sys.argv[2] == "check":
        sys.exit(check(sys.argv[1]))
    rows = bench(sys.argv[1], [int(a) for a in sys.argv[3:]] or [100, 1000, 3000])
    os.makedirs(os.path.join(os.path.dirname(__file__), "results"), exist_ok=True)
    with open(os.path.join(os.path.dirname(__file__), "results", "numpy_vs_perimeter.csv"), "w") as fh:
        fh.write("\n".join(rows) + "\n")
