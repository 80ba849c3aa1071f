#!/usr/bin/python3
"""Tables of series.sh's output: ana.py DIR (run.csv, bench-{base,new}-R.txt)."""
import csv, glob, re, statistics, sys

d = sys.argv[1]
rows = list(csv.DictReader(open(d + "/run.csv")))
teams = list(dict.fromkeys(r["team"] for r in rows))
print("| team | base | new | new / base [min, max] |\n|---|---|---|---|")
for t in teams:
    by = {}
    for r in rows:
        if r["team"] == t:
            by.setdefault(r["round"], {})[r["binary"]] = float(r["robot_steps_per_s"])
    base = [v["base"] for v in by.values()]
    new = [v["new"] for v in by.values()]
    ratios = [v["new"] / v["base"] for v in by.values()]
    print("| %s | %.3g | %.3g | %.2f [%.2f, %.2f] |" % (t, statistics.median(base), statistics.median(new),
                                                       statistics.median(ratios), min(ratios), max(ratios)))

def bench(path):
    out = {}
    for line in open(path):
        m = re.match(r"^(on_curve|cloud)\s+(preset|expression)\s+(\d+)\s+(\d+)\s+(\d+)\s+([0-9.e+]+)\s", line)
        if m:
            out[(m.group(1), m.group(2), int(m.group(3)))] = float(m.group(6))
    return out

print("\n| engine (`bench -j 2`) | base | new | new / base [min, max] |\n|---|---|---|---|")
rounds = sorted({re.search(r"-(\d+)\.txt$", p).group(1) for p in glob.glob(d + "/bench-base-*.txt")})
b = {r: bench("%s/bench-base-%s.txt" % (d, r)) for r in rounds}
n = {r: bench("%s/bench-new-%s.txt" % (d, r)) for r in rounds}
for key in b[rounds[0]]:
    base = [b[r][key] for r in rounds]
    new = [n[r][key] for r in rounds]
    ratios = [n[r][key] / b[r][key] for r in rounds]
    print("| %s %s %d | %.3g | %.3g | %.2f [%.2f, %.2f] |" % (key + (statistics.median(base), statistics.median(new),
                                                             statistics.median(ratios), min(ratios), max(ratios))))
