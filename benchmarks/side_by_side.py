#!/usr/bin/python3
"""Tables of side_by_side.sh's output: side_by_side.py OUTDIR [TAG ...].

OUTDIR holds run.csv and bench-TAG-ROUND.txt. The tags (default: those of
the bench files, in the order given or alphabetical) are compared with the
last one: medians over the rounds, and the median [min, max] of the
per-round ratios last / other."""
import csv, glob, os, re, statistics, sys

med = statistics.median
CASE = re.compile(r"^(on_curve|cloud)\s+(preset|expression)\s+(\d+)\s+(\d+)\s+(\d+)\s+([0-9.e+]+)\s+\S+\s+(\d+)")
ROOF = re.compile(r"^(on_curve|cloud)\s+(preset|expression)\s+(\d+)\s+([0-9.e+]+)\s+(\d+)\s+([0-9.e+]+)\s+([0-9.e+]+)\s+(\w+)\s+([0-9.]+)%")
RT = re.compile(r"^real time: (\d+) robots \((\w+), (\w+)\) at 50 Hz: (\w+), ([0-9.e+]+)x")
TRIAD = re.compile(r"triad bandwidth ([0-9.]+) GB/s")


def ratio(xs, ys):
    r = [y / x for x, y in zip(xs, ys)]
    return "%.2f [%.2f, %.2f]" % (med(r), min(r), max(r))


def bench(path):
    """Rates (and B/robot), roofline fractions, real-time factors, triad GB/s."""
    rate, frac, rt, triad = {}, {}, {}, None
    for line in open(path):
        if m := CASE.match(line):
            rate[(m.group(1), m.group(2), int(m.group(3)))] = (float(m.group(6)), int(m.group(7)))
        if m := ROOF.match(line):
            frac[(m.group(1), m.group(2), int(m.group(3)))] = (float(m.group(9)), float(m.group(6)), m.group(8))
        if m := RT.match(line):
            rt[(m.group(2), m.group(3))] = float(m.group(5))
        if m := TRIAD.search(line):
            triad = float(m.group(1))
    return rate, frac, rt, triad


def main():
    d = sys.argv[1]
    files = glob.glob(os.path.join(d, "bench-*-*.txt"))
    found = sorted({re.match(r"bench-(.+)-\d+\.txt$", os.path.basename(p)).group(1) for p in files})
    tags = sys.argv[2:] or found
    last = tags[-1]
    rows = list(csv.DictReader(open(os.path.join(d, "run.csv"))))
    run_tags = [t for t in tags if any(r["binary"] == t for r in rows)]
    if rows and len(run_tags) >= 1:
        print("`perimeter run -j 2`, robot-steps/s\n")
        print("| team | " + " | ".join(run_tags) + " | " +
              " | ".join("%s / %s" % (run_tags[-1], t) for t in run_tags[:-1]) + " |")
        print("|---" * (2 * len(run_tags)) + "|")
        for team in dict.fromkeys(r["team"] for r in rows):
            by = {}
            for r in rows:
                if r["team"] == team:
                    by.setdefault(r["round"], {})[r["binary"]] = float(r["robot_steps_per_s"])
            col = {t: [v[t] for v in by.values()] for t in run_tags}
            print("| %s | " % team + " | ".join("%.3g" % med(col[t]) for t in run_tags) + " | " +
                  " | ".join(ratio(col[t], col[run_tags[-1]]) for t in run_tags[:-1]) + " |")
    rounds = sorted({re.search(r"-(\d+)\.txt$", p).group(1) for p in files}, key=int)
    B = {t: [bench(os.path.join(d, "bench-%s-%s.txt" % (t, r))) for r in rounds] for t in tags}
    print("\n`perimeter bench`, robot-steps/s (B/robot of each tag's first round)\n")
    print("| case | " + " | ".join(tags) + " | " + " | ".join("%s / %s" % (last, t) for t in tags[:-1]) + " | B/robot |")
    print("|---" * (2 * len(tags) + 1) + "|")
    for key in B[last][0][0]:
        col = {t: [x[0][key][0] for x in B[t]] for t in tags}
        print("| %s %s %d | " % key + " | ".join("%.3g" % med(col[t]) for t in tags) + " | " +
              " | ".join(ratio(col[t], col[last]) for t in tags[:-1]) + " | " +
              ", ".join(str(B[t][0][0][key][1]) for t in tags) + " |")
    with_roof = [t for t in tags if B[t][0][1]]
    if with_roof:
        print("\nRoofline (the bound each binary measures in its own process): fraction, median [min, max]\n")
        print("| case | " + " | ".join(with_roof) + " | memory roof (%s) | bound |" % last)
        print("|---" * (len(with_roof) + 3) + "|")
        for key in B[last][0][1]:
            cells = []
            for t in with_roof:
                v = [x[1][key][0] for x in B[t] if key in x[1]]
                cells.append("%.1f %% [%.1f, %.1f]" % (med(v), min(v), max(v)) if v else "-")
            roof = med([x[1][key][1] for x in B[last]])
            print("| %s %s %d | " % key + " | ".join(cells) + " | %.3g | %s |" % (roof, B[last][0][1][key][2]))
    print("\ntriad GB/s per round: " + "; ".join("%s %s" % (t, [x[3] for x in B[t]]) for t in tags))
    print("\nReal time at 50 Hz for the largest N (x real time, median [min, max])\n")
    print("| case | " + " | ".join(tags) + " |\n" + "|---" * (len(tags) + 1) + "|")
    for key in B[last][0][2]:
        cells = []
        for t in tags:
            v = [x[2][key] for x in B[t] if key in x[2]]
            cells.append("%.2f [%.2f, %.2f]" % (med(v), min(v), max(v)) if v else "-")
        print("| %s %s | " % key + " | ".join(cells) + " |")


if __name__ == "__main__":
    main()
