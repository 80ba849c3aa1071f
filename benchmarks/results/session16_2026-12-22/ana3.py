#!/usr/bin/python3
"""Tables of series3.sh's output: ana3.py DIR (run.csv, bench-{old,base,new}-R.txt).
Medians over the rounds; ratios are medians of the per-round ratios [min, max]."""
import csv, glob, re, statistics, sys

d = sys.argv[1]
med = statistics.median


def ratio(xs, ys):
    r = [y / x for x, y in zip(xs, ys)]
    return "%.2f [%.2f, %.2f]" % (med(r), min(r), max(r))


rows = list(csv.DictReader(open(d + "/run.csv")))
teams = list(dict.fromkeys(r["team"] for r in rows))
print("`perimeter run -j 2`, robot-steps/s\n\n| team | base | new | new / base |\n|---|---|---|---|")
for t in teams:
    by = {}
    for r in rows:
        if r["team"] == t:
            by.setdefault(r["round"], {})[r["binary"]] = float(r["robot_steps_per_s"])
    b = [v["base"] for v in by.values()]
    n = [v["new"] for v in by.values()]
    print("| %s | %.3g | %.3g | %s |" % (t, med(b), med(n), ratio(b, n)))

CASE = re.compile(r"^(on_curve|cloud)\s+(preset|expression)\s+(\d+)\s+(\d+)\s+(\d+)\s+([0-9.e+]+)\s+\S+\s+(\d+)")
ROOF = re.compile(r"^(on_curve|cloud)\s+(preset|expression)\s+(\d+)\s+([0-9.e+]+)\s+(\d+)\s+([0-9.e+]+)\s+([0-9.e+]+)\s+(\w+)\s+([0-9.]+)%")
RT = re.compile(r"^real time: (\d+) robots \((\w+), (\w+)\) at 50 Hz: (\w+), ([0-9.e+]+)x")
TRIAD = re.compile(r"triad bandwidth ([0-9.]+) GB/s")


def bench(path):
    rate, frac, rt, triad = {}, {}, {}, None
    for line in open(path):
        m = CASE.match(line)
        if m:
            rate[(m.group(1), m.group(2), int(m.group(3)))] = (float(m.group(6)), int(m.group(7)))
        m = ROOF.match(line)
        if m:
            frac[(m.group(1), m.group(2), int(m.group(3)))] = (float(m.group(9)), float(m.group(6)), m.group(8))
        m = RT.match(line)
        if m:
            rt[(m.group(2), m.group(3))] = float(m.group(5))
        m = TRIAD.search(line)
        if m:
            triad = float(m.group(1))
    return rate, frac, rt, triad


rounds = sorted({re.search(r"-(\d+)\.txt$", p).group(1) for p in glob.glob(d + "/bench-new-*.txt")})
B = {tag: [bench("%s/bench-%s-%s.txt" % (d, tag, r)) for r in rounds] for tag in ("old", "base", "new")}
print("\n`perimeter bench --sizes 1000 1000000 --seconds 2 -j 2`, robot-steps/s\n")
print("| case | old (9fa678e) | base (c589c66) | new | new / old | new / base | B/robot base, new |\n|---|---|---|---|---|---|---|")
for key in B["new"][0][0]:
    o = [x[0][key][0] for x in B["old"]]
    b = [x[0][key][0] for x in B["base"]]
    n = [x[0][key][0] for x in B["new"]]
    print("| %s %s %d | %.3g | %.3g | %.3g | %s | %s | %d, %d |" % (key + (med(o), med(b), med(n), ratio(o, n), ratio(b, n),
                                                               B["base"][0][0][key][1], B["new"][0][0][key][1])))
print("\nRoofline at N = 10^6 (the bound each binary measures in its own process; old has none)\n")
print("| case | base fraction | new fraction [min, max] | new memory roof | bound |\n|---|---|---|---|---|")
for key in B["new"][0][1]:
    b = [x[1][key][0] for x in B["base"]]
    n = [x[1][key][0] for x in B["new"]]
    roof = med([x[1][key][1] for x in B["new"]])
    print("| %s %s %d | %.1f %% | %.1f %% [%.1f, %.1f] | %.3g | %s |" % (key + (med(b), med(n), min(n), max(n), roof, B["new"][0][1][key][2])))
print("\ntriad GB/s per round: base %s, new %s" % ([x[3] for x in B["base"]], [x[3] for x in B["new"]]))
print("\nReal time at 50 Hz, 10^6 robots (x real time, median [min, max])\n")
print("| case | old | base | new |\n|---|---|---|---|")
for key in B["new"][0][2]:
    cols = []
    for tag in ("old", "base", "new"):
        v = [x[2][key] for x in B[tag] if key in x[2]]
        cols.append("%.2f [%.2f, %.2f]" % (med(v), min(v), max(v)) if v else "-")
    print("| %s %s | %s |" % (key + (" | ".join(cols),)))
