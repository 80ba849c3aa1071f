#!/bin/bash
# Session 15's side-by-side series (series1/, series2/): BASE and NEW
# alternate in every round; `perimeter run -j 2` on the numpy comparison's
# teams (N = 1000) and on the teams of 2000 .. 10^5 (SCEN_DIR, default
# teams/), then `bench --sizes 1000 1000000 --seconds 2 -j 2`.
# Tables: ana.py OUTDIR.
#   series.sh BASE NEW OUTDIR
HERE=$(cd "$(dirname "$0")" && pwd)
SCEN_DIR=${SCEN_DIR:-$HERE/teams}
TEAMS="$HERE/curve1000.yaml $HERE/cloud1000.yaml $(echo "$SCEN_DIR"/*.yaml)" \
  exec bash "$HERE/../../side_by_side.sh" "$3" "base=$1" "new=$2"
