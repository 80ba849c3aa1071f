#!/bin/bash
# usage: ab.sh A B ROUNDS SIZES...
a=$1; b=$2; rounds=$3; shift 3
for r in $(seq 1 $rounds); do
  if [ $((r % 2)) = 1 ]; then order="$a $b"; else order="$b $a"; fi
  for x in $order; do
    ./perimeter-$x bench --sizes "$@" --seconds 1 -j 2 --no-roofline --csv ab-$x-$r.csv > /dev/null 2>&1
  done
done
python3 - "$a" "$b" "$rounds" <<'PY'
import csv,sys,math,statistics as st
a,b,R=sys.argv[1],sys.argv[2],int(sys.argv[3])
def rows(x,r):
    return {(w['layout'],w['curve'],w['robots']):float(w['robot_steps_per_s']) for w in csv.DictReader(open(f'ab-{x}-{r}.csv'))}
keys=rows(a,1).keys()
for k in keys:
    ra=[rows(a,r)[k] for r in range(1,R+1)]; rb=[rows(b,r)[k] for r in range(1,R+1)]
    ratios=[y/x for x,y in zip(ra,rb)]
    print(f"{k[0]:9}{k[1]:11}{k[2]:>8}  {a} {st.median(ra):.3e}  {b} {st.median(rb):.3e}  {b}/{a} {st.median(ratios):.3f} [{min(ratios):.3f},{max(ratios):.3f}]")
PY
