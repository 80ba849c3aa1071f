"""Counts of a campaign.csv's accepted scenarios (verdict != fails), by saturation and start kind."""
import csv, sys, collections
f = lambda r, k: r[k] in ('true', 'True', '1')
for path in sys.argv[1:]:
    rows = list(csv.DictReader(open(path)))
    acc = [r for r in rows if r['verdict'] != 'fails']
    def line(name, rs):
        if not rs: return
        print(f"  {name:28s} accepted {len(rs):4d}  collided {sum(int(r['collisions'] or 0) > 0 for r in rs)}  "
              f"converged {sum(f(r, 'converged') for r in rs)}  deadlocked {sum(f(r, 'deadlock') for r in rs)}  "
              f"min clearance {min(float(r['min_clearance']) for r in rs):.3f} m")
    print(f"{path}: {len(rows)} scenarios, {len(acc)} accepted by check")
    line('all', acc)
    for key in ('saturation', 'start'):
        for v in sorted({r[key] for r in acc}):
            line(f'{key}={v}', [r for r in acc if r[key] == v])
    line('symmetric', [r for r in acc if f(r, 'symmetric')])
    print(f"  refused by check: {sum(r['verdict'] == 'fails' for r in rows)}")
