#!/bin/bash
# Session 15's side-by-side series: BASE and NEW alternate in every round.
#   series.sh BASE NEW OUTDIR
# 1. `perimeter run -j 2` on the numpy comparison's teams (N = 1000) and on
#    numpy_swarm.py-style teams of 2000 .. 10^5 (SCEN_DIR), robot-steps/s
#    from summary.json;
# 2. `perimeter bench --sizes 1000 1000000 --seconds 2 -j 2` (the engine).
set -euo pipefail
BASE=$1; NEW=$2; OUT=$3
HERE=$(cd "$(dirname "$0")" && pwd)
SCEN_DIR=${SCEN_DIR:-$HERE/teams}
mkdir -p "$OUT"
echo "round,team,binary,robot_steps_per_s" > "$OUT/run.csv"
for r in 1 2 3; do
  for sc in "$HERE"/curve1000.yaml "$HERE"/cloud1000.yaml "$SCEN_DIR"/*.yaml; do
    for bin in "$BASE" "$NEW"; do
      tag=$([ "$bin" = "$BASE" ] && echo base || echo new)
      "$bin" run "$sc" --out "$OUT/tmp_$tag" -q --log-every 100000000 -j 2 >/dev/null 2>&1
      rate=$(/usr/bin/python3 -c "import json;print(json.load(open('$OUT/tmp_$tag/summary.json'))['robot_steps_per_second'])")
      echo "$r,$(basename "$sc" .yaml),$tag,$rate" >> "$OUT/run.csv"
    done
  done
  for bin in "$BASE" "$NEW"; do
    tag=$([ "$bin" = "$BASE" ] && echo base || echo new)
    "$bin" bench --sizes 1000 1000000 --seconds 2 -j 2 > "$OUT/bench-$tag-$r.txt" 2>&1
  done
done
rm -rf "$OUT"/tmp_*
