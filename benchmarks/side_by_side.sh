#!/bin/bash
# Binaries measured side by side, every binary in every round (this VM's
# speed drifts by up to 3x between days: compare only figures from one
# series; docs/performance.md).
#   side_by_side.sh OUTDIR TAG=BINARY [TAG=BINARY ...]
# Per round:
# 1. `perimeter run -j 2` on every scenario of $TEAMS (default: the numpy
#    comparison's teams of N = 1000 and the teams of 2000 .. 10^5 in
#    results/session15_2026-12-21/), robot-steps/s from summary.json, for
#    the tags in $RUN_TAGS (default: every tag);
# 2. `perimeter bench $BENCH_ARGS` (default: --sizes 1000 1000000 --seconds 2
#    -j 2, the roofline included) for every tag.
# $ROUNDS rounds (default 3). Tables: side_by_side.py OUTDIR.
set -euo pipefail
OUT=$1; shift
HERE=$(cd "$(dirname "$0")" && pwd)
S15=$HERE/results/session15_2026-12-21
TEAMS=${TEAMS:-"$S15/curve1000.yaml $S15/cloud1000.yaml $(echo "$S15"/teams/*.yaml)"}
BENCH_ARGS=${BENCH_ARGS:-"--sizes 1000 1000000 --seconds 2 -j 2"}
ROUNDS=${ROUNDS:-3}
TAGS=(); declare -A BIN
for pair in "$@"; do TAGS+=("${pair%%=*}"); BIN[${pair%%=*}]=${pair#*=}; done
RUN_TAGS=${RUN_TAGS:-${TAGS[*]}}
mkdir -p "$OUT"
echo "round,team,binary,robot_steps_per_s" > "$OUT/run.csv"
for r in $(seq 1 "$ROUNDS"); do
  for sc in $TEAMS; do
    for tag in $RUN_TAGS; do
      "${BIN[$tag]}" run "$sc" --out "$OUT/tmp_$tag" -q --log-every 100000000 -j 2 >/dev/null 2>&1
      rate=$(/usr/bin/python3 -c "import json;print(json.load(open('$OUT/tmp_$tag/summary.json'))['robot_steps_per_second'])")
      echo "$r,$(basename "$sc" .yaml),$tag,$rate" >> "$OUT/run.csv"
    done
  done
  for tag in "${TAGS[@]}"; do
    # shellcheck disable=SC2086
    "${BIN[$tag]}" bench $BENCH_ARGS > "$OUT/bench-$tag-$r.txt" 2>&1
  done
done
rm -rf "$OUT"/tmp_*
