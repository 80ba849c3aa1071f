#!/usr/bin/python3
"""compare_runs.py OLD NEW [--large]: every shipped scenario's run folder from
two binaries; prints, per file, 'same' or what differs. metrics.csv: which
columns differ and the largest relative difference; summary.json: which keys
(wall-clock fields ignored)."""
import csv, json, pathlib, subprocess, sys, tempfile

ROOT = pathlib.Path(__file__).resolve().parents[3]
sys.path.insert(0, str(ROOT / "tests" / "integration"))
import run_digests as rd  # noqa: E402


def walk(a, b, p=""):
    if isinstance(a, dict) and isinstance(b, dict):
        for k in sorted(set(a) | set(b)):
            if k in rd.WALL_FIELDS:
                continue
            yield from walk(a.get(k), b.get(k), p + "." + k)
    elif a != b:
        yield p


def main():
    old, new = sys.argv[1], sys.argv[2]
    large = "--large" in sys.argv
    with tempfile.TemporaryDirectory() as tmp:
        w = pathlib.Path(tmp)
        for name, scen in rd.cases(large):
            outs = []
            for tag, binary in (("old", old), ("new", new)):
                d = w / tag
                d.mkdir(exist_ok=True)
                rd.run_folder(binary, name, scen, 2, d)  # writes d / NAME-j2
                outs.append(d / f"{name}-j2")
            for f in sorted(outs[0].iterdir()):
                g = outs[1] / f.name
                if f.read_bytes() == g.read_bytes():
                    continue
                if f.name == "summary.json":
                    keys = list(walk(json.loads(f.read_text()), json.loads(g.read_text())))
                    print(f"{name}/{f.name}: keys {keys if keys else 'only wall-clock fields'}")
                elif f.name == "metrics.csv":
                    ra, rb = list(csv.reader(open(f))), list(csv.reader(open(g)))
                    cols, worst = set(), 0.0
                    for x, y in zip(ra[1:], rb[1:]):
                        for h, u, v in zip(ra[0], x, y):
                            if u != v:
                                cols.add(h)
                                fu, fv = float(u), float(v)
                                worst = max(worst, abs(fu - fv) / max(abs(fu), 1e-300))
                    print(f"{name}/{f.name}: columns {sorted(cols)}, rows {len(ra)} vs {len(rb)}, largest relative difference {worst:.3g}")
                else:
                    print(f"{name}/{f.name}: DIFFERS")
            print(f"{name}: compared", flush=True)


if __name__ == "__main__":
    main()
