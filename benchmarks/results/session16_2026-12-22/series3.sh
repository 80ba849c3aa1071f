#!/bin/bash
# Session 16's side-by-side series, every binary in every round:
#   series3.sh OLD BASE NEW OUTDIR
# 1. `perimeter run -j 2` (BASE, NEW) on the numpy comparison's teams
#    (N = 1000) and on session 15's teams of 2000 .. 10^5, robot-steps/s from
#    summary.json;
# 2. `perimeter bench --sizes 1000 1000000 --seconds 2 -j 2` (OLD, BASE, NEW),
#    the roofline included. OLD = 9fa678e (the issue's "today"), BASE =
#    c589c66 (session 15's end), NEW = this session's.
set -euo pipefail
OLD=$1; BASE=$2; NEW=$3; OUT=$4
S15=$(cd "$(dirname "$0")/../session15_2026-12-21" && pwd)
mkdir -p "$OUT"
echo "round,team,binary,robot_steps_per_s" > "$OUT/run.csv"
for r in 1 2 3; do
  for sc in "$S15"/curve1000.yaml "$S15"/cloud1000.yaml "$S15"/teams/*.yaml; do
    for bin in "$BASE" "$NEW"; do
      tag=$([ "$bin" = "$BASE" ] && echo base || echo new)
      "$bin" run "$sc" --out "$OUT/tmp_$tag" -q --log-every 100000000 -j 2 >/dev/null 2>&1
      rate=$(/usr/bin/python3 -c "import json;print(json.load(open('$OUT/tmp_$tag/summary.json'))['robot_steps_per_second'])")
      echo "$r,$(basename "$sc" .yaml),$tag,$rate" >> "$OUT/run.csv"
    done
  done
  for pair in "old:$OLD" "base:$BASE" "new:$NEW"; do
    "${pair#*:}" bench --sizes 1000 1000000 --seconds 2 -j 2 > "$OUT/bench-${pair%%:*}-$r.txt" 2>&1
  done
done
rm -rf "$OUT"/tmp_*
