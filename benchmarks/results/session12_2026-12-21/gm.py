import os, csv, glob, math, random, collections
d = collections.defaultdict(dict)
for D in (os.path.join(os.path.dirname(os.path.abspath(__file__)), 'csv'),):
    for f in glob.glob(D + '/*-*.csv'):
        b, r = f.split('/')[-1][:-4].rsplit('-', 1)
        for row in csv.DictReader(open(f)):
            d[b][(row['layout'], row['curve'], row['robots'], int(r))] = float(row['robot_steps_per_s'])
logs = [math.log(d['ddbb031'][k] / d['b148'][k]) for k in d['b148'] if k in d['ddbb031']]
gm = math.exp(sum(logs) / len(logs))
rng = random.Random(1)
bs = sorted(math.exp(sum(rng.choice(logs) for _ in logs) / len(logs)) for _ in range(10000))
print(f"pairs {len(logs)}: geometric mean new/old {gm:.4f}, bootstrap 95% [{bs[250]:.4f}, {bs[9750]:.4f}], "
      f"new faster in {sum(l > 0 for l in logs)} of {len(logs)}")
