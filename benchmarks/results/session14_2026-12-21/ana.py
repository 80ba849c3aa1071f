#!/usr/bin/python3
"""Medians and per-round ratios of the side-by-side series (run.sh): old =
9fa678e, base = cf06d28, and this session's binary; and the roofline table
of every run (fractions as bench prints them, plus the rate over the memory
roof at base's bytes per robot).

  ana.py [FOLDER [NAME]]   FOLDER (default csv) holds NAME-ROUND.csv/.out
                           for old, base and NAME (default final):
                           ana.py csv final > series.md, ana.py csv2 final2 > series2.md"""
import csv, glob, re, statistics as st, sys, os
FOLDER = sys.argv[1] if len(sys.argv) > 1 else "csv"
NEW = sys.argv[2] if len(sys.argv) > 2 else "final"
os.chdir(os.path.join(os.path.dirname(os.path.abspath(__file__)), FOLDER))
B = ["old", "base", NEW]
R = sorted({int(re.search(r"-(\d+)\.csv", f).group(1)) for f in glob.glob(f"{NEW}-*.csv")})
def rows(b, r):
    return {(w["layout"], w["curve"], w["robots"]): w for w in csv.DictReader(open(f"{b}-{r}.csv"))}
keys = list(rows(NEW, R[0]).keys())
print(f"rounds: {len(R)}\n")
print("| layout | curve | N | old | base | final | final/old | final/base | B/robot base, final |")
print("|---|---|---|---|---|---|---|---|---|")
for k in keys:
    med = {b: st.median(float(rows(b, r)[k]["robot_steps_per_s"]) for r in R) for b in B}
    rat = lambda a, b: [float(rows(a, r)[k]["robot_steps_per_s"]) / float(rows(b, r)[k]["robot_steps_per_s"]) for r in R]
    fo, fb = rat(NEW, "old"), rat(NEW, "base")
    bb = st.median(float(rows("base", r)[k]["engine_bytes_per_robot"]) for r in R)
    bf = st.median(float(rows(NEW, r)[k]["engine_bytes_per_robot"]) for r in R)
    print(f"| {k[0]} | {k[1]} | {k[2]} | {med['old']:.3g} | {med['base']:.3g} | {med[NEW]:.3g} | "
          f"{st.median(fo):.2f} [{min(fo):.2f}, {max(fo):.2f}] | {st.median(fb):.2f} [{min(fb):.2f}, {max(fb):.2f}] | {bb:.0f}, {bf:.0f} |")
# roofline lines
print("\nroofline at 10^6 (final; median over rounds [min, max]):\n")
print("| case | triad GB/s | B/robot | memory roof | compute roof | bound | fraction | rate / memory roof at base's B/robot |")
print("|---|---|---|---|---|---|---|---|")
fr = {}
for r in R:
    txt = open(f"{NEW}-{r}.out").read()
    triad = float(re.search(r"triad bandwidth ([\d.]+) GB/s", txt).group(1))
    base_rows = rows("base", r)
    for m in re.finditer(r"^(on_curve|cloud)\s+(preset|expression)\s+(\d+)\s+([\d.e+]+)\s+(\d+)\s+([\d.e+]+)\s+([\d.e+]+)\s+(\w+)\s+([\d.]+)%", txt, re.M):
        lay, cur, n, rate, bpr, mroof, croof, bound, frac = m.groups()
        bb = float(base_rows[(lay, cur, n)]["engine_bytes_per_robot"])
        fr.setdefault((lay, cur), []).append((triad, int(bpr), float(mroof), float(croof), bound, float(frac), float(rate) / (triad * 1e9 / bb) * 100))
for (lay, cur), v in fr.items():
    med = lambda i: st.median(x[i] for x in v)
    print(f"| {lay} {cur} | {med(0):.0f} | {med(1)} | {med(2):.3g} | {med(3):.3g} | {v[0][4]} | {med(5):.1f} % [{min(x[5] for x in v):.1f}, {max(x[5] for x in v):.1f}] | {med(6):.1f} % |")
print("\nreal time at 10^6, 50 Hz (final, median):")
for k in keys:
    if k[2] == "1000000":
        print(f"  {k[0]} {k[1]}: {st.median(float(rows(NEW, r)[k]['real_time_factor']) for r in R):.3f}x")
