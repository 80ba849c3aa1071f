#!/usr/bin/python3
"""Side-by-side series of `perimeter bench` (pairs.sh): per case the median
of the per-round ratios new/old, the medians of both, and each binary's
roofline fraction and real-time factor at the largest N (from the .out
files). Usage: ana.py DIR (the folder with old-R.csv, new-R.csv, *.out)."""
import collections, csv, glob, math, os, random, re, statistics, sys

d = sys.argv[1] if len(sys.argv) > 1 else os.path.join(os.path.dirname(os.path.abspath(__file__)), "csv")
rate = collections.defaultdict(dict)
for f in glob.glob(os.path.join(d, "*-*.csv")):
    b, r = os.path.basename(f)[:-4].rsplit("-", 1)
    for row in csv.DictReader(open(f)):
        rate[b][(row["layout"], row["curve"], int(row["robots"]), int(r))] = float(row["robot_steps_per_s"])
cases = sorted({k[:3] for k in rate["old"]})
print("| layout | curve | N | old median | new median | new/old (median of rounds) | rounds |")
print("|---|---|---|---|---|---|---|")
logs = []
for c in cases:
    rounds = sorted({k[3] for k in rate["old"] if k[:3] == c and (c + (k[3],)) in rate["new"]})
    ratios = [rate["new"][c + (r,)] / rate["old"][c + (r,)] for r in rounds]
    logs += [math.log(x) for x in ratios]
    print(f"| {c[0]} | {c[1]} | {c[2]} | {statistics.median(rate['old'][c + (r,)] for r in rounds):.3g} | "
          f"{statistics.median(rate['new'][c + (r,)] for r in rounds):.3g} | {statistics.median(ratios):.2f} "
          f"[{min(ratios):.2f}, {max(ratios):.2f}] | {len(rounds)} |")
rng = random.Random(1)
bs = sorted(math.exp(sum(rng.choice(logs) for _ in logs) / len(logs)) for _ in range(10000))
print(f"\nall {len(logs)} pairs: geometric mean new/old {math.exp(sum(logs) / len(logs)):.3f}, "
      f"bootstrap 95% [{bs[250]:.3f}, {bs[9750]:.3f}]")
# The roofline rows of the new binary: fraction of the bound at the largest N.
frac = collections.defaultdict(list)
roofs = collections.defaultdict(list)
for f in glob.glob(os.path.join(d, "new-*.out")):
    for line in open(f):
        m = re.match(r"(on_curve|cloud)\s+(preset|expression)\s+(\d+)\s+([0-9.e+]+)\s+(\d+)\s+([0-9.e+]+)\s+([0-9.e+]+)\s+(memory|compute)\s+([0-9.]+)%", line)
        if m:
            frac[(m[1], m[2])].append(float(m[9]))
            roofs[(m[1], m[2])].append((float(m[6]), float(m[7]), m[8]))
print("\nnew binary, roofline at the largest N (median over rounds): memory roof, compute roof, bound, fraction")
for k in sorted(frac):
    mem = statistics.median(r[0] for r in roofs[k]); comp = statistics.median(r[1] for r in roofs[k])
    print(f"  {k[0]} {k[1]}: {mem:.3g} {comp:.3g} {roofs[k][0][2]} {statistics.median(frac[k]):.1f}% "
          f"[{min(frac[k]):.1f}, {max(frac[k]):.1f}]")
