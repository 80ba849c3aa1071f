#!/usr/bin/env python3
# SPDX-License-Identifier: MIT
"""The run folder of every shipped scenario, byte for byte (issue 15).

Runs `perimeter run` on the built-in default scenario and on every file in
scenarios/ with 1 and 2 threads, and compares the SHA-256 of each file of
the run folder with tests/integration/run_digests.txt, recorded before the
simulation core was refactored. A refactor that changes one bit of one
trajectory, metric, summary or written scenario fails here.

modulation_state.csv (each robot's ModulationState, issue 15 item 4) is a
file the run folder gained after the recording: its digests were added from
the commit that introduced it, every older entry unchanged.

summary.json is hashed without its three wall-clock fields (wall_seconds,
robot_steps_per_second, vehicle_steps_per_second): they are the only
figures of a run that are not a function of its inputs.

Large teams run with `--log-every 50` (and no trajectory file for 10^6
robots) so that the folder stays small; the 10^6-robot scenario runs only
with --large (about 30 s per thread count).

    run_digests.py PERIMETER [--record] [--large] [--only NAME]
"""
import argparse
import hashlib
import json
import pathlib
import subprocess
import sys
import tempfile

ROOT = pathlib.Path(__file__).resolve().parents[2]
DIGESTS = ROOT / "tests" / "integration" / "run_digests.txt"
WALL_FIELDS = ("wall_seconds", "robot_steps_per_second", "vehicle_steps_per_second")

# name -> extra `perimeter run` arguments; "default" is the built-in scenario.
EXTRA = {
    "swarm_1e4_cloud": ["--log-every", "50", "--trajectory", "binary"],
    "swarm_1e4_on_curve": ["--log-every", "50", "--trajectory", "binary"],
    "swarm_1e6_on_curve": ["--log-every", "50", "--trajectory", "none"],
}
LARGE = {"swarm_1e6_on_curve"}


def cases(large):
    out = [("default", None)]
    for path in sorted((ROOT / "scenarios").glob("*.yaml")):
        if path.stem in LARGE and not large:
            continue
        out.append((path.stem, path))
    return out


def digest(path):
    data = path.read_bytes()
    if path.name == "summary.json":
        j = json.loads(data)
        for k in WALL_FIELDS:
            j.pop(k, None)
        data = json.dumps(j, sort_keys=True, separators=(",", ":")).encode()
    return hashlib.sha256(data).hexdigest()


def run_folder(perimeter, name, scenario, threads, work):
    out = work / f"{name}-j{threads}"
    cmd = [perimeter, "run"] + ([str(scenario)] if scenario else [])
    cmd += ["--out", str(out), "--quiet", "--threads", str(threads)] + EXTRA.get(name, [])
    r = subprocess.run(cmd, capture_output=True, text=True)
    if r.returncode != 0:
        sys.exit(f"run_digests: {' '.join(cmd)} exited {r.returncode}:\n{r.stdout}{r.stderr}")
    return {f.name: digest(f) for f in sorted(out.iterdir()) if f.is_file()}


def read_recorded():
    rec = {}
    if DIGESTS.exists():
        for line in DIGESTS.read_text().splitlines():
            if line.strip() and not line.startswith("#"):
                name, fname, h = line.split()
                rec[(name, fname)] = h
    return rec


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("perimeter")
    ap.add_argument("--record", action="store_true", help="write run_digests.txt from this binary")
    ap.add_argument("--large", action="store_true", help="also the 10^6-robot scenario")
    ap.add_argument("--only", help="one scenario (its file stem, or default)")
    a = ap.parse_args()

    recorded = read_recorded()
    got = {}
    failures = []
    with tempfile.TemporaryDirectory(prefix="perimeter-digests-") as tmp:
        work = pathlib.Path(tmp)
        for name, scenario in cases(a.large):
            if a.only and name != a.only:
                continue
            by_threads = [run_folder(a.perimeter, name, scenario, j, work) for j in (1, 2)]
            if by_threads[0] != by_threads[1]:
                failures.append(f"{name}: the run folder differs between 1 and 2 threads")
            for fname, h in by_threads[0].items():
                got[(name, fname)] = h
                want = recorded.get((name, fname))
                if not a.record and want != h:
                    failures.append(f"{name}/{fname}: sha256 {h}, recorded {want}")
            print(f"run_digests: {name}: {len(by_threads[0])} files", flush=True)
    if a.record:
        merged = dict(recorded)
        merged.update(got)
        lines = ["# scenario file sha256 (tests/integration/run_digests.py --record)"]
        lines += [f"{n} {f} {h}" for (n, f), h in sorted(merged.items())]
        DIGESTS.write_text("\n".join(lines) + "\n")
        print(f"run_digests: recorded {len(got)} digests in {DIGESTS}")
    if failures:
        print("\n".join(failures))
        sys.exit(1)
    if not a.record:
        print(f"run_digests: {len(got)} files match the recorded digests, on 1 and 2 threads")


if __name__ == "__main__":
    main()
