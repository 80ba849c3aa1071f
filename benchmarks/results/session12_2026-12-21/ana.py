import os, csv, glob, statistics as st, sys, collections
d = collections.defaultdict(dict)  # (bin) -> {(case, round): rate}
for f in glob.glob(os.path.join(os.path.dirname(os.path.abspath(__file__)), 'csv', '*-*.csv')):
    b, r = f.split('/')[-1][:-4].rsplit('-', 1)
    for row in csv.DictReader(open(f)):
        d[b][(row['layout'], row['curve'], row['robots'], int(r))] = float(row['robot_steps_per_s'])
bins = sys.argv[1:] or ['b148', 'ddbb031', 'new']
cases = sorted({k[:3] for b in d for k in d[b]})
rounds = sorted({k[3] for b in d for k in d[b]})
print('| layout | curve | N | ' + ' | '.join(f'{b} median' for b in bins) + ' | ' + ' | '.join(f'{b}/{bins[0]} per round: median (min-max)' for b in bins[1:]) + ' |')
print('|' + '---|' * (3 + 2 * len(bins) - 1))
for c in cases:
    meds = [st.median([d[b][c + (r,)] for r in rounds if c + (r,) in d[b]]) for b in bins]
    ratios = []
    for b in bins[1:]:
        rs = [d[b][c + (r,)] / d[bins[0]][c + (r,)] for r in rounds if c + (r,) in d[b] and c + (r,) in d[bins[0]]]
        ratios.append(f'{st.median(rs):.3f} ({min(rs):.2f}-{max(rs):.2f})' if rs else '-')
    print(f'| {c[0]} | {c[1]} | {c[2]} | ' + ' | '.join(f'{m:.3g}' for m in meds) + ' | ' + ' | '.join(ratios) + ' |')
