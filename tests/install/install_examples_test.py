#!/usr/bin/python3
# SPDX-License-Identifier: MIT
"""The installed package as a user meets it (issue 15, item 8).

Installs the build into a temporary prefix (`cmake --install BUILD --prefix
TMP`), configures and builds examples/cpp/ against it (its CMakeLists.txt has
nothing but find_package(perimeter)), runs each example and checks its output:

- 01_one_control_step: tests/reference/paper_0.expected.csv (an independent
  implementation of the paper) to 1e-9 relative, and the installed `perimeter
  control` on the same positions bit for bit;
- 02_simulate_a_team: the installed `perimeter run` on the default scenario,
  bit for bit (summary.json and metrics.csv); W falls, no collision;
- 03_custom_curve: alpha1, alpha2, their gradients, the tangent and eq. (4)
  derived by hand in this file, and Lemma 1 (dV/dt < 0 at every step, V does
  not grow while above the tolerance; the robot settles on Gamma and
  circulates at v_max).

Also: the headers and the package files are where they belong, and the
version file accepts 0.1 and refuses 0.2 and 1.0. Standard library only; no
network. Usage (tests/install/CMakeLists.txt):
  install_examples_test.py --build DIR --source DIR --cmake CMAKE --generator G
      [--make-program P] [--cxx CXX] [--build-type T] [--launcher L] [--keep]
"""
import argparse
import csv
import io
import json
import math
import os
import re
import shutil
import subprocess
import sys
import tempfile
import time

failures = []


def check(cond, what):
    if not cond:
        failures.append(what)
        print("FAIL:", what)
    return cond


def run(cmd, **kw):
    t0 = time.monotonic()
    p = subprocess.run(cmd, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True, **kw)
    dt = time.monotonic() - t0
    if p.returncode != 0:
        print(p.stdout)
        sys.exit(f"FAIL: exit {p.returncode}: {' '.join(cmd)}")
    print(f"ok ({dt:.1f} s): {' '.join(os.path.basename(c) if i == 0 else c for i, c in enumerate(cmd))}")
    return p.stdout


def close(got, ref, rel):
    return abs(got - ref) <= rel * max(1.0, abs(ref))


def control_rows(text):
    """id -> the nine numbers of a `perimeter control` CSV (comment lines skipped)."""
    rows = {}
    lines = [ln for ln in text.splitlines() if ln and not ln.startswith("#")]
    for r in csv.DictReader(io.StringIO("\n".join(lines))):
        rows[int(r["id"])] = [float(r[k]) for k in ("ux", "uy", "uz", "phi", "lambda", "rho", "vx", "vy", "vz")]
    return rows


def keyed(text):
    """'key v1 v2 ...' lines -> {key: [values]} (repeated keys: a list of lists)."""
    out = {}
    for ln in text.splitlines():
        parts = ln.split()
        if parts:
            out.setdefault(parts[0], []).append(parts[1:])
    return out


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--build", required=True)
    ap.add_argument("--source", required=True)
    ap.add_argument("--cmake", required=True)
    ap.add_argument("--generator", required=True)
    ap.add_argument("--make-program", default="")
    ap.add_argument("--cxx", default="")
    ap.add_argument("--build-type", default="Release")
    ap.add_argument("--launcher", default="")
    ap.add_argument("--keep", action="store_true", help="keep the temporary folder")
    a = ap.parse_args()
    t0 = time.monotonic()
    tmp = tempfile.mkdtemp(prefix="perimeter-install-")
    try:
        test(a, tmp)
    finally:
        if a.keep:
            print("kept", tmp)
        else:
            shutil.rmtree(tmp, ignore_errors=True)
    print(f"install_examples_test: {time.monotonic() - t0:.1f} s, {len(failures)} failure(s)")
    return 1 if failures else 0


def test(a, tmp):
    src = a.source
    prefix = os.path.join(tmp, "prefix")
    run([a.cmake, "--install", a.build, "--prefix", prefix])

    # ---- what was installed
    inc = os.path.join(prefix, "include", "perimeter")
    for h in ("core/types.hpp", "curve/curve.hpp", "control/controller.hpp", "sim/simulation.hpp",
              "io/scenario.hpp", "metrics/run_metrics.hpp", "testing/invariants.hpp"):
        check(os.path.isfile(os.path.join(inc, h)), f"installed include/perimeter/{h}")
    stray = [os.path.join(d, f) for d, _, fs in os.walk(inc) for f in fs
             if "_test" in f or not f.endswith((".hpp", ".h"))]
    check(not stray, f"only headers under include/perimeter (found {stray[:3]})")
    check(not os.path.exists(os.path.join(inc, "runtime")), "the DDS runtime is not part of the package")
    missing = []
    for d, _, fs in os.walk(inc):
        for f in fs:
            with open(os.path.join(d, f)) as h:
                for ln in h:
                    m = re.match(r'\s*#\s*include\s+"(perimeter/[^"]+)"', ln)
                    if m and not os.path.isfile(os.path.join(prefix, "include", m.group(1))):
                        missing.append(f"{f} -> {m.group(1)}")
    check(not missing, f"every header an installed header includes is installed ({missing[:3]})")
    configs = [os.path.join(d, f) for d, _, fs in os.walk(prefix) for f in fs if f == "perimeterConfig.cmake"]
    if not check(len(configs) == 1, f"one perimeterConfig.cmake in the prefix (found {configs})"):
        return
    cmake_dir = os.path.dirname(configs[0])
    for f in ("perimeterConfigVersion.cmake", "perimeterTargets.cmake"):
        check(os.path.isfile(os.path.join(cmake_dir, f)), f"{f} beside perimeterConfig.cmake")
    # The version file: 0.x accepts the same minor version only.
    probe = os.path.join(tmp, "version_probe.cmake")
    with open(probe, "w") as f:
        f.write('set(PACKAGE_FIND_VERSION "${V}")\n'
                'string(REPLACE "." ";" _v "${V}")\n'
                'list(GET _v 0 PACKAGE_FIND_VERSION_MAJOR)\nlist(GET _v 1 PACKAGE_FIND_VERSION_MINOR)\n'
                'set(PACKAGE_FIND_VERSION_PATCH 0)\nset(PACKAGE_FIND_VERSION_COUNT 2)\n'
                f'include("{cmake_dir}/perimeterConfigVersion.cmake")\n'
                'message("compatible=${PACKAGE_VERSION_COMPATIBLE}")\n')
    for v, want in (("0.1", "TRUE"), ("0.2", "FALSE"), ("1.0", "FALSE")):
        out = run([a.cmake, f"-DV={v}", "-P", probe])
        check(f"compatible={want}" in out, f"find_package(perimeter {v}): compatible={want} ({out.strip()})")

    # ---- examples/cpp against the installed package, in a folder of their own
    bdir = os.path.join(tmp, "examples")
    cfg = [a.cmake, "-S", os.path.join(src, "examples", "cpp"), "-B", bdir, "-G", a.generator,
           f"-DCMAKE_PREFIX_PATH={prefix}", "-DCMAKE_FIND_PACKAGE_NO_PACKAGE_REGISTRY=ON",
           "-DCMAKE_FIND_PACKAGE_NO_SYSTEM_PACKAGE_REGISTRY=ON"]
    if a.make_program:
        cfg.append(f"-DCMAKE_MAKE_PROGRAM={a.make_program}")
    if a.cxx:
        cfg.append(f"-DCMAKE_CXX_COMPILER={a.cxx}")
    if a.build_type:
        cfg.append(f"-DCMAKE_BUILD_TYPE={a.build_type}")
    if a.launcher:
        cfg.append(f"-DCMAKE_CXX_COMPILER_LAUNCHER={a.launcher}")
    out = run(cfg)
    with open(os.path.join(bdir, "CMakeCache.txt")) as f:
        found = [ln.split("=", 1)[1].strip() for ln in f if ln.startswith("perimeter_DIR:")]
    check(found and os.path.realpath(found[0]) == os.path.realpath(cmake_dir),
          f"find_package(perimeter) found the temporary prefix (perimeter_DIR = {found})")
    # ccache (when it is the launcher) sees paths relative to the temporary
    # folder, so that a second run of this test hits the cache.
    run([a.cmake, "--build", bdir, "--parallel", "2"], env=dict(os.environ, CCACHE_BASEDIR=tmp))

    def example(name, *args):
        return run([os.path.join(bdir, name), *args])

    bin_perimeter = os.path.join(prefix, "bin", "perimeter")
    ref = os.path.join(src, "tests", "reference")

    # ---- 01: one control step = the reference case paper_0, and `perimeter control`
    got = control_rows(example("01_one_control_step"))
    with open(os.path.join(ref, "paper_0.expected.csv")) as f:
        expected = control_rows(f.read())
    check(sorted(got) == sorted(expected), f"01: robots {sorted(got)} (expected {sorted(expected)})")
    worst = max((abs(g - e) / max(1.0, abs(e)) for i in expected if i in got
                 for g, e in zip(got[i], expected[i])), default=math.inf)
    check(worst <= 1e-9, f"01: agrees with tests/reference/paper_0.expected.csv to 1e-9 relative (worst {worst:.3g})")
    cli = control_rows(run([bin_perimeter, "control", "--scenario", os.path.join(ref, "paper_0.yaml"),
                            "--positions", os.path.join(ref, "paper_0.positions.csv")]))
    check(cli == got, "01: the same bits as the installed `perimeter control` on paper_0")
    check(got.get(3, [0] * 6)[5] < 1.0 and got.get(3, [0] * 6)[3] == 0.0,
          "01: robot 3 yields (rho < 1) and is emergency-stopped (phi = 0)")

    # ---- 02: the default scenario = the installed `perimeter run`
    out = keyed(example("02_simulate_a_team"))
    run_dir = os.path.join(tmp, "run")
    run([bin_perimeter, "run", "--quiet", "--trajectory", "none", "--log-every", "500", "--out", run_dir])
    with open(os.path.join(run_dir, "summary.json")) as f:
        summary = json.load(f)

    def one(key):
        return float(out[key][0][0]) if key in out else math.nan

    for key in ("initial_W", "final_W", "min_distance", "min_distance_time", "min_clearance", "converged_time"):
        check(one(key) == float(summary[key]), f"02: {key} {one(key)!r} = summary.json's {summary[key]!r}")
    for key in ("converged", "deadlock"):
        check(out.get(key, [[""]])[0][0] == str(summary[key]).lower(), f"02: {key} = summary.json's")
    check(out.get("collisions", [[""]])[0][0] == str(summary["collisions"]), "02: collisions = summary.json's")
    with open(os.path.join(run_dir, "metrics.csv")) as f:
        metrics = [(float(r["t"]), float(r["W"]), float(r["min_distance"])) for r in csv.DictReader(f)]
    printed = [(float(v[0]), float(v[2]), float(v[4])) for v in out.get("t", [])]
    check(len(printed) == 7 and printed == metrics,
          f"02: W every 10 s = metrics.csv of `perimeter run --log-every 500` ({len(printed)} rows)")
    Ws = [w for _, w, _ in printed]
    check(all(b < a for a, b in zip(Ws, Ws[1:])), f"02: W falls every 10 s (Theorem 1): {Ws}")
    check(out.get("converged") == [["true"]] and out.get("collisions") == [["0"]] and out.get("deadlock") == [["false"]],
          "02: the default team converges, without collision or deadlock")
    check(len(out.get("robot", [])) == 6, "02: six robots")

    # ---- 03: an expression curve, by hand
    out = keyed(example("03_custom_curve"))

    def vec(key):
        return [float(x) for x in out[key][0]] if key in out else [math.nan] * 3

    x, y, z = 1.0, 0.5, 0.2
    a1 = x * x / 4 + y * y - 1  # x^2/4 + y^2 - 1
    a2 = z - (0.5 * math.sin(x) + 0.2 * y)  # alpha2 = z - Phi
    g1 = [x / 2, 2 * y, 0.0]
    g2 = [-0.5 * math.cos(x), -0.2, 1.0]
    t = [g1[1] * g2[2] - g1[2] * g2[1], g1[2] * g2[0] - g1[0] * g2[2], g1[0] * g2[1] - g1[1] * g2[0]]
    check(close(float(out["alpha1"][0][0]), a1, 1e-15) and close(float(out["alpha2"][0][0]), a2, 1e-15),
          "03: alpha1 = -0.5, alpha2 = 0.1 - 0.5 sin 1")
    for key, want in (("grad_alpha1", g1), ("grad_alpha2", g2), ("tangent", t)):
        check(all(close(g, w, 1e-15) for g, w in zip(vec(key), want)), f"03: {key} = {want}")

    # eq. (4) with phi = lambda = rho = 1 and f of READING-NOTES.md.
    def dot(p, q):
        return sum(pi * qi for pi, qi in zip(p, q))

    def f(g, b):
        gb = dot(g, b)
        return b if gb >= 0 else [bi - gb / dot(g, g) * gi for bi, gi in zip(b, g)]

    b1 = [2 * a1 * c for c in g1]  # grad(alpha1^2)
    b2 = [2 * a2 * c for c in g2]  # grad(alpha2^2)
    u = [-p - q + r for p, q, r in zip(f(b2, b1), f(b1, b2), t)]
    n = math.sqrt(dot(u, u))
    v = [c * min(1.0, 0.2 / n) for c in u]  # clip to v_max = 0.2
    check(all(close(g, w, 1e-14) for g, w in zip(vec("u"), u)), f"03: u = eq. (4) by hand {u}")
    check(all(close(g, w, 1e-14) for g, w in zip(vec("v"), v)), f"03: v = u clipped to 0.2 m/s {v}")
    samples = [(float(s[0]), float(s[2]), float(s[4])) for s in out.get("t", [])]
    Vs = [s[1] for s in samples]
    check(len(samples) == 10, f"03: V every 10 s ({len(samples)} samples)")
    check(Vs and close(Vs[0], a1 * a1 + a2 * a2, 1e-15), "03: V(q0) = alpha1^2 + alpha2^2")
    rate = float(out["max_dV_dt"][0][0]) if "max_dV_dt" in out else math.inf
    check(rate < 0, f"03: dV/dt = grad V . u < 0 at every step (Lemma 1; testing::lyapunov_rate): max {rate:.3g}")
    check(out.get("increases_above_tolerance") == [["0"]],
          f"03: V never grows while above 1e-4 (Lemma 1): {out.get('increases_above_tolerance')}")
    late = float(out["max_V_after_60s"][0][0]) if "max_V_after_60s" in out else math.inf
    check(late < 1e-5, f"03: the robot stays on Gamma (V <= {late:.3g} < 1e-5 after 60 s)")
    check(samples and all(s[2] == 0.2 for s in samples[-3:]),
          "03: and circulates at v_max (Lemma 3: |t| > 0 on Gamma)")

if __name__ == "__main__":
    sys.exit(main())
