#!/usr/bin/env bash
# `perimeter check` and `perimeter capacity` as a user runs them: exit 0 when
# every guarantee holds, 3 when it holds with caveats, 1 when one does not
# (named, with a counter-example), 2 for bad input.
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
# crowded_8: at the convergence bound (a predicted deadlock), and its own run deadlocks.
expect 1 "\[FAIL\] team_size: the team of 8 is at or above the convergence bound" check "$SRC/scenarios/crowded_8.yaml"
expect 1 "\[FAIL\] team: .*deadlock" check "$SRC/scenarios/crowded_8.yaml"
expect 1 "verdict: fails, exit 1" check --strict "$SRC/scenarios/crowded_8.yaml"
expect 1 "\[FAIL\] sensing_radius: 6 robot\(s\) with R_i <= 2r~ \+ eps = 1.3" check "$SRC/scenarios/fig6_6.yaml"
expect 1 "\[FAIL\] components: alpha1 = 0 has 2 component\(s\)" check "$A/two_components.yaml"
expect 1 "\[FAIL\] critical_points: .*\(2.87[0-9]*, 0\) local minimum of alpha1" check "$A/attracting.yaml"
expect 1 "\[FAIL\] separation: 1 pair\(s\) start within 2r~ \+ eps = 1.3 m; closest: robots 0 at \(2.2, 0, -1\) and 1 at \(2.2, 1, -1\)" check "$A/close_starts.yaml"
expect 1 "\[FAIL\] pairs: .*\(i\) the integral curve" check "$A/channel.yaml"
expect 1 "\[FAIL\] self_distance: Gamma passes 0.4 m from itself" check "$A/neck.yaml"
expect 0 "verdict: holds, exit 0" check "$A/ellipse_tilted.yaml"
# Issue 13's reproducer: the 0.498 m waist.
expect 1 "\[FAIL\] self_distance: Gamma passes 0.498[0-9]* m from itself between \(0, -0.249, 1\) and \(0, 0.249, 1\)" check "$A/peanut_waist.yaml"
# Holds with a caveat (slow circulation): exit 3, --strict exit 1.
expect 3 "\[warn\] circulation_speed: .*min 0.2667 m/s" check "$A/slow_ellipse.yaml"
expect 1 "verdict: holds_with_caveats" check --strict "$A/slow_ellipse.yaml"
expect 0 "pair\(s\) tied .* examined in both orders" check "$A/ties.yaml"
# Issue 14: a constant alpha1 is one finding; sigma = 1e-300 prints no nan.
sed 's/alpha1: "x^2\/9 + y^2\/4 - 1"/alpha1: "1"/' "$A/ellipse_tilted.yaml" >"$WORK/const.yaml"
expect 1 "alpha1 is constant on the region" check "$WORK/const.yaml"
"$BIN" check --json "$WORK/const.yaml" >"$WORK/const.json"
if [ "$(wc -c <"$WORK/const.json")" -lt 40000 ]; then ok; else bad "constant alpha1: JSON of $(wc -c <"$WORK/const.json") bytes"; fi
sed 's/sigma: 1$/sigma: 1e-300/' "$A/ellipse_tilted.yaml" >"$WORK/sigma.yaml"
"$BIN" check "$WORK/sigma.yaml" >"$WORK/sigma.txt" 2>&1; code=$?
# (refused at load, exit 2, or failed by check, exit 1: never a NaN or a cast of one)
if { [ $code -eq 1 ] || [ $code -eq 2 ]; } && ! grep -qiE "nan|inf |-2147483648" "$WORK/sigma.txt"; then ok; else bad "sigma 1e-300: exit $code, $(grep -iE 'nan|inf ' "$WORK/sigma.txt" | head -2)"; fi

# alpha1 depending on z is refused by the expression grammar: bad input.
sed 's/alpha1: "x^2\/9 + y^2\/4 - 1"/alpha1: "x^2\/9 + y^2\/4 + z - 1"/' "$A/ellipse_tilted.yaml" >"$WORK/z.yaml"
expect 2 "alpha1" check "$WORK/z.yaml"
expect 2 "cannot open" check "$WORK/nope.yaml"

# JSON: parses, and says what the text says.
"$BIN" check --json "$SRC/scenarios/fig6_6_r14.yaml" >"$WORK/ok.json"
if /usr/bin/python3 -c 'import json,sys; j=json.load(open(sys.argv[1])); assert j["ok"] is True and j["capacity_bound"] == 7 and all(f["status"]=="pass" for f in j["findings"]), j' "$WORK/ok.json"; then ok; else bad "check --json on the paper scenario"; fi
# checks[]: stable ids, status pass|caveat|fail, counter-examples as data; verdict.
"$BIN" check --json "$SRC/scenarios/crowded_8.yaml" >"$WORK/crowd.json"
if /usr/bin/python3 - "$WORK/crowd.json" <<'PY'; then ok; else bad "check --json checks[] on crowded_8"; fi
import json, sys
j = json.load(open(sys.argv[1]))
assert j["verdict"] == "fails" and j["exit_code"] == 1 and j["ok"] is False, j["verdict"]
c = {e["id"]: e for e in j["checks"]}
assert c["capacity.team_size"]["status"] == "fail"
t = c["theorem1.team"]
assert t["status"] == "fail" and len(t["counter_example"]["ids"]) == 2 and t["counter_example"]["time"] > 0, t
assert all(e["status"] in ("pass", "caveat", "fail") for e in j["checks"])
assert len(j["checks"]) == len(j["findings"])
assert j["capacity"]["bound"] == 7 and j["capacity_bound"] == 7
PY
"$BIN" check --json "$A/slow_ellipse.yaml" >"$WORK/slow.json"; code=$?
if [ $code -eq 3 ] && /usr/bin/python3 -c 'import json,sys; j=json.load(open(sys.argv[1])); assert j["verdict"] == "holds_with_caveats" and j["ok"] is True and j["warnings"] == 1; assert [e["id"] for e in j["checks"] if e["status"] == "caveat"] == ["parameters.circulation_speed"]' "$WORK/slow.json"; then ok; else bad "check --json, caveats"; fi
"$BIN" check --json "$A/two_components.yaml" >"$WORK/two.json"
if /usr/bin/python3 -c 'import json,sys; j=json.load(open(sys.argv[1])); assert j["ok"] is False and len(j["gamma"]["components"]) == 2, j["gamma"]' "$WORK/two.json"; then ok; else bad "check --json on two components"; fi

# capacity: six robots on the paper curve converge in every run.
"$BIN" capacity --json --runs 2 --min 6 --max 6 "$SRC/scenarios/fig6_6_r14.yaml" >"$WORK/cap.json"
if /usr/bin/python3 -c 'import json,sys; j=json.load(open(sys.argv[1])); r=j["rows"][0]; assert j["arc_bound"] == 7 and r["n"] == 6 and r["converged"] == 2 and r["collisions"] == 0, j' "$WORK/cap.json"; then ok; else bad "capacity --json, 6 robots"; fi
expect 2 "runs" capacity --runs 0 "$SRC/scenarios/fig6_6_r14.yaml"
# capacity and check agree on crowded_8: the bound 7, and 8 deadlock.
expect 0 "a team of 7 or more|7 or more robots are predicted not to converge" capacity --runs 1 --min 8 --max 8 "$SRC/scenarios/crowded_8.yaml"

finish analysis_cli_test
