#!/usr/bin/env bash
# The surveillance metrics through the CLI (docs/run_folder.md,
# "Surveillance"): bad `surveillance:` values exit 2 naming the file, line and
# field; a default scenario writes no surveillance section; every run writes
# summary.json's "surveillance" object and metrics.csv's appended columns,
# finite (kinematic and quadrotor); a non-default section is written back and
# reads back to the same run. Usage: surveillance_cli_test.sh PERIMETER_BINARY
set -u
BIN=$1
WORK=$(mktemp -d)
trap 'rm -rf "$WORK"' EXIT
# shellcheck source=lib.sh
source "$(dirname "$0")/lib.sh"
ROOT="$(cd "$(dirname "$0")/../.." && pwd)"

base() {
  cat <<'YAML'
curve: {preset: paper}
team:
  augmented_radius: 0.6
  defaults: {radius: 0.3, sensing_radius: 1.4}
  generate: {layout: on_curve, count: 4}
simulation: {dt: 0.02, duration: 30}
YAML
}

# ---- bad values: exit 2, file:line:col and the field named ----
bad_case() {  # NAME SECTION_LINE PATTERN
  { base; echo "$2"; } >"$WORK/$1.yaml"
  expect 2 "$WORK/$1.yaml:7:[0-9]+: $3" run "$WORK/$1.yaml" --out "$WORK/$1" -q
}
bad_case bins_zero "surveillance: {bins: 0}" "surveillance.bins: expected an integer from 1 to 10000000"
bad_case bins_float "surveillance: {bins: 2.5}" "surveillance.bins: expected an integer"
bad_case watch_zero "surveillance: {watch_distance: 0}" "surveillance.watch_distance: expected a finite distance > 0"
bad_case watch_text "surveillance: {watch_distance: 'far'}" "surveillance.watch_distance: expected a number"
bad_case from_negative "surveillance: {from: -1}" "surveillance.from: expected a finite time >= 0"
bad_case unknown_key "surveillance: {bins: 10, period: 3}" "surveillance.*period"
bad_case not_a_map "surveillance: 10" "surveillance"

# json_check FILE PYTHON_EXPR: the expression over j (summary.json) holds
json_check() {
  if python3 - "$1" "$2" <<'PY'
import json, math, sys
j = json.load(open(sys.argv[1]))
w = j["surveillance"]
ok = eval("(" + sys.argv[2] + ")")
sys.exit(0 if ok else 1)
PY
  then ok; else bad "$1: not ($2)"; fi
}

# ---- a default run: the figures, finite; no section written back ----
base >"$WORK/plain.yaml"
expect 0 "idle time +max [0-9.]+ s, mean [0-9.]+ s from t = [0-9.]+ s \(even spacing: [0-9.]+ s\)" run "$WORK/plain.yaml" --out "$WORK/plain"
if grep -q "surveillance" "$WORK/plain/scenario.yaml"; then bad "default scenario.yaml has a surveillance section"; else ok; fi
# four robots started evenly spaced on the curve stay evenly spaced: gaps
# within 10% of L / 4 and the worst idle within 10% of L / (4 v)
json_check "$WORK/plain/summary.json" \
  "w['bins'] == 200 and w['watch_distance'] == 0.6 and w['open_bins'] == 0 and all(math.isfinite(w[k]) for k in
   ('max_idle', 'mean_idle', 'ideal_idle', 'mean_speed', 'gap_max_ratio', 'gap_min_ratio', 'max_open_idle'))
   and abs(w['length'] - 10.2414) < 1e-3 and 0.9 < w['gap_min_ratio'] <= 1 <= w['gap_max_ratio'] < 1.1
   and abs(w['max_idle'] / w['ideal_idle'] - 1) < 0.1 and len(w['bin_max_idle']) == 200"
# metrics.csv: the three columns appended, numbers in every row once a robot is on watch
if python3 - "$WORK/plain/metrics.csv" <<'PY'
import csv, math, sys
rows = list(csv.DictReader(open(sys.argv[1])))
assert list(rows[0].keys())[-3:] == ["max_idle", "gap_max_ratio", "gap_min_ratio"], rows[0].keys()
assert all(math.isfinite(float(r["max_idle"])) for r in rows)
assert all(math.isfinite(float(r["gap_max_ratio"])) and float(r["gap_min_ratio"]) <= 1 <= float(r["gap_max_ratio"]) for r in rows[1:])
PY
then ok; else bad "metrics.csv surveillance columns"; fi

# ---- perimeter plot: the idle figures, drawing summary.json's values ----
expect 0 "idle\.png.*idle3d\.png" plot "$WORK/plain"
if python3 - "$WORK/plain" <<'PY'
import json, os, sys
d = sys.argv[1]
f = json.load(open(os.path.join(d, "figures.json")))["figures"]
w = json.load(open(os.path.join(d, "summary.json")))["surveillance"]
assert f["idle"]["bins"] == 200 and f["idle3d"]["bins"] == 200 and f["idle"]["open"] == 0
assert f["idle"]["max_idle"] == w["max_idle"] and f["idle"]["ideal_idle"] == w["ideal_idle"]
assert abs(f["idle3d"]["max_idle"] - w["max_idle"]) < 1e-9
assert all(os.path.getsize(os.path.join(d, n + ".png")) > 10000 for n in ("idle", "idle3d", "paths3d"))
PY
then ok; else bad "plot: idle figures"; fi

# ---- a section: written back, the same run from the written scenario ----
{ base; echo "surveillance: {bins: 50, watch_distance: 0.3, from: 5}"; } >"$WORK/custom.yaml"
expect 0 "idle time +max" run "$WORK/custom.yaml" --out "$WORK/custom"
if grep -q "surveillance:" "$WORK/custom/scenario.yaml"; then ok; else bad "custom scenario.yaml lost its surveillance section"; fi
json_check "$WORK/custom/summary.json" "w['bins'] == 50 and w['watch_distance'] == 0.3 and w['from'] == 5"
expect 0 ".*" run "$WORK/custom/scenario.yaml" --out "$WORK/again" -q
if cmp -s "$WORK/custom/metrics.csv" "$WORK/again/metrics.csv"; then ok; else bad "the written scenario.yaml gives another run"; fi

# ---- a shipped quadrotor scenario, shortened: the same fields, finite ----
sed 's/duration: *[0-9.]*/duration: 4/' "$ROOT/scenarios/fig6_6_quadrotor.yaml" >"$WORK/quad.yaml"
echo "surveillance: {from: 0}" >>"$WORK/quad.yaml"
expect 0 ".*" run "$WORK/quad.yaml" --out "$WORK/quad" -q
json_check "$WORK/quad/summary.json" "j['model'] == 'quadrotor' and w['from'] == 0 and math.isfinite(w['max_open_idle']) and (
   w['gap_max_ratio'] is None or math.isfinite(w['gap_max_ratio']))"

finish surveillance_cli_test
