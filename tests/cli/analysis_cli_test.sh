#!/usr/bin/env bash
# `perimeter check` and `perimeter capacity` as a user runs them: exit 0 when
# every guarantee holds, 1 when one does not (named), 2 for bad input.
# Usage: analysis_cli_test.sh PERIMETER_BINARY SOURCE_DIR
set -u
BIN=$1
SRC=$2
WORK=$(mktemp -d)
trap 'rm -rf "$WORK"' EXIT
# shellcheck source=lib.sh
source "$(dirname "$0")/lib.sh"


A=$SRC/tests/analysis
expect 0 "result: every guarantee holds" check "$SRC/scenarios/fig6_6_r14.yaml"
expect 0 "\[warn\] team_size: the team of 8 exceeds the estimate" check "$SRC/scenarios/crowded_8.yaml"
expect 1 "team of 8 exceeds" check --strict "$SRC/scenarios/crowded_8.yaml"
expect 1 "\[FAIL\] sensing_radius: 6 robot\(s\) with R_i <= 2r~ \+ eps = 1.3" check "$SRC/scenarios/fig6_6.yaml"
expect 1 "\[FAIL\] components: alpha1 = 0 has 2 component\(s\)" check "$A/two_components.yaml"
expect 1 "\[FAIL\] critical_points: .*\(2.87[0-9]*, 0\) local minimum of alpha1" check "$A/attracting.yaml"
expect 1 "\[FAIL\] separation: 1 pair\(s\) start within 2r~ \+ eps = 1.3 m; closest: robots 0 at \(2.2, 0, -1\) and 1 at \(2.2, 1, -1\)" check "$A/close_starts.yaml"
expect 1 "\[FAIL\] pairs: .*\(i\) the integral curve" check "$A/channel.yaml"
expect 0 "result: every guarantee holds" check "$A/neck.yaml"
expect 0 "result: every guarantee holds" check "$A/ellipse_tilted.yaml"

# alpha1 depending on z is refused by the expression grammar: bad input.
sed 's/alpha1: "x^2\/9 + y^2\/4 - 1"/alpha1: "x^2\/9 + y^2\/4 + z - 1"/' "$A/ellipse_tilted.yaml" >"$WORK/z.yaml"
expect 2 "alpha1" check "$WORK/z.yaml"
expect 2 "cannot open" check "$WORK/nope.yaml"

# JSON: parses, and says what the text says.
"$BIN" check --json "$SRC/scenarios/fig6_6_r14.yaml" >"$WORK/ok.json"
if /usr/bin/python3 -c 'import json,sys; j=json.load(open(sys.argv[1])); assert j["ok"] is True and j["capacity_bound"] == 7 and all(f["status"]=="pass" for f in j["findings"]), j' "$WORK/ok.json"; then ok; else bad "check --json on the paper scenario"; fi
"$BIN" check --json "$A/two_components.yaml" >"$WORK/two.json"
if /usr/bin/python3 -c 'import json,sys; j=json.load(open(sys.argv[1])); assert j["ok"] is False and len(j["gamma"]["components"]) == 2, j["gamma"]' "$WORK/two.json"; then ok; else bad "check --json on two components"; fi

# capacity: six robots on the paper curve converge in every run.
"$BIN" capacity --json --runs 2 --min 6 --max 6 "$SRC/scenarios/fig6_6_r14.yaml" >"$WORK/cap.json"
if /usr/bin/python3 -c 'import json,sys; j=json.load(open(sys.argv[1])); r=j["rows"][0]; assert j["arc_bound"] == 7 and r["n"] == 6 and r["converged"] == 2 and r["collisions"] == 0, j' "$WORK/cap.json"; then ok; else bad "capacity --json, 6 robots"; fi
expect 2 "runs" capacity --runs 0 "$SRC/scenarios/fig6_6_r14.yaml"

finish analysis_cli_test
