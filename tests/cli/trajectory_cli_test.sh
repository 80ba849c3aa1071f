#!/usr/bin/env bash
# `perimeter run --trajectory csv|binary|none` as a user runs it: the binary
# file decodes to the same doubles as the CSV of the same run; plot, export
# --mcap and view read a binary run and give what they give for the CSV run;
# `none` writes no trajectory and the same summary; bad values get exit 2.
# Usage: trajectory_cli_test.sh PERIMETER_BINARY SOURCE_DIR
set -u
BIN=$1
SRC=$2
PY=/usr/bin/python3
WORK=$(mktemp -d)
VIEW_PID=
trap '[ -n "$VIEW_PID" ] && kill "$VIEW_PID" 2>/dev/null; rm -rf "$WORK"' EXIT
# shellcheck source=lib.sh
source "$(dirname "$0")/lib.sh"

S=$SRC/scenarios/fig6_6.yaml
# ---- the same run three ways ----
expect 0 "wrote $WORK/csv/ \(trajectory.csv, metrics.csv, summary.json, scenario.yaml\)" run "$S" --out "$WORK/csv" --log-every 10
expect 0 "wrote $WORK/bin/ \(trajectory.bin, metrics.csv, summary.json, scenario.yaml\)" run "$S" --out "$WORK/bin" --log-every 10 --trajectory binary
expect 0 "wrote $WORK/none/ \(metrics.csv, summary.json, scenario.yaml\)" run "$S" --out "$WORK/none" --log-every 10 --trajectory none
[ ! -e "$WORK/bin/trajectory.csv" ] && [ -s "$WORK/bin/trajectory.bin" ] && ok || bad "binary run: wrong trajectory files"
[ ! -e "$WORK/none/trajectory.csv" ] && [ ! -e "$WORK/none/trajectory.bin" ] && ok || bad "none run wrote a trajectory"
ls "$WORK"/*/ | grep -q partial && bad "a .partial file was left" || ok
cmp -s "$WORK/csv/metrics.csv" "$WORK/bin/metrics.csv" && cmp -s "$WORK/csv/metrics.csv" "$WORK/none/metrics.csv" && ok || bad "metrics.csv differs"
cmp -s "$WORK/csv/scenario.yaml" "$WORK/none/scenario.yaml" && ok || bad "scenario.yaml differs"

# summary.json equal but the wall clock.
if $PY - "$WORK" <<'EOF'
import json, sys
w = sys.argv[1]
s = [json.load(open(f"{w}/{d}/summary.json")) for d in ("csv", "bin", "none")]
for j in s:
    j.pop("wall_seconds"); j.pop("robot_steps_per_second")
assert s[0] == s[1] == s[2], s
EOF
then ok; else bad "summary.json differs between csv, binary and none"; fi

# trajectory.bin decodes (numpy alone, the recipe of docs/run_folder.md) to
# trajectory.csv's doubles bit for bit, t and ids included.
if $PY - "$WORK" <<'EOF'
import csv, sys
import numpy as np
w = sys.argv[1]
rows = list(csv.reader(open(f"{w}/csv/trajectory.csv")))
a = np.array([[float(x) for x in r] for r in rows[1:]])
raw = open(f"{w}/bin/trajectory.bin", "rb").read()
assert raw[:8] == b"PERIMTRJ"
h = int(np.frombuffer(raw, "<u4", 1, 12)[0])
n, f = (int(x) for x in np.frombuffer(raw, "<u8", 2, 16))
ids = np.frombuffer(raw, "<i4", n, 224)
fr = np.frombuffer(raw, np.dtype([("t", "<f8"), ("step", "<u8"), ("data", "<f8", (n, 11))]), f, h)
a = a.reshape(f, n, 13)
assert (fr["t"].view("<u8") == a[:, 0, 0].view("<u8")).all()
assert (ids == a[0, :, 1]).all() and (a[:, :, 1] == ids).all()
assert (fr["data"].view("<u8") == np.ascontiguousarray(a[:, :, 2:]).view("<u8")).all()
assert list(fr["step"][:3]) == [0, 10, 20] and fr["step"][-1] == 3000, fr["step"]
EOF
then ok; else bad "trajectory.bin does not decode to trajectory.csv"; fi

# A binary run over an older CSV run in the same folder: the stale CSV goes.
cp -r "$WORK/csv" "$WORK/over"
expect 0 "" run "$S" --out "$WORK/over" --log-every 10 --trajectory binary -q
[ ! -e "$WORK/over/trajectory.csv" ] && cmp -s "$WORK/over/trajectory.bin" "$WORK/bin/trajectory.bin" && ok || bad "stale trajectory.csv kept"

# ---- readers: export --mcap and plot give the same for both ----
expect 0 "" export "$WORK/csv" --mcap "$WORK/csv.mcap"
expect 0 "" export "$WORK/bin" --mcap "$WORK/bin.mcap"
cmp -s "$WORK/csv.mcap" "$WORK/bin.mcap" && ok || bad "export --mcap of the binary run differs from the CSV run's"
if $PY -c 'import matplotlib' 2>/dev/null; then
  out_c=$("$BIN" plot "$WORK/csv" 2>&1) || bad "plot csv: $out_c"
  out_b=$("$BIN" plot "$WORK/bin" 2>&1) || bad "plot bin: $out_b"
  [ "${out_c//$WORK\/csv/D}" = "${out_b//$WORK\/bin/D}" ] && ok || bad "plot output differs: $out_c / $out_b"
  cmp -s "$WORK/csv/curve.csv" "$WORK/bin/curve.csv" && [ -s "$WORK/bin/paths3d.png" ] && ok || bad "plot of the binary run"
fi
expect 2 "none: no trajectory.csv nor trajectory.bin \(a run with \`--trajectory none\`" export "$WORK/none" --mcap "$WORK/none.mcap"
# plot draws the metric figures of a run without a trajectory and says which it cannot (issue 18)
expect 0 "not drawn: paths3d, modulation: the run folder has no trajectory" plot "$WORK/none" -q

# ---- view: the same scene and frames for both ----
fetch_view() {  # fetch_view DIR OUT: /api/scene.json and /api/frames.bin of `perimeter view DIR`
  "$BIN" view "$1" --no-open --port 0 --viewer-dir "$SRC/viewer" >"$2.log" 2>&1 &
  VIEW_PID=$!
  local url=
  for _ in $(seq 100); do
    url=$(grep -Eo 'http://127\.0\.0\.1:[0-9]+/' "$2.log" | head -1)
    [ -n "$url" ] && break
    sleep 0.1
  done
  if [ -n "$url" ]; then
    $PY -c 'import sys, urllib.request as u
for name in ("scene.json", "frames.bin"):
    open(sys.argv[2] + "." + name, "wb").write(u.urlopen(sys.argv[1] + "api/" + name, timeout=10).read())' "$url" "$2" \
      || bad "view $1: fetch failed"
  else
    bad "view $1: no URL printed"; cat "$2.log"
  fi
  kill "$VIEW_PID" 2>/dev/null; wait "$VIEW_PID" 2>/dev/null; VIEW_PID=
}
fetch_view "$WORK/csv" "$WORK/vc"
fetch_view "$WORK/bin" "$WORK/vb"
[ -s "$WORK/vb.frames.bin" ] && cmp -s "$WORK/vc.frames.bin" "$WORK/vb.frames.bin" && ok || bad "view frames differ"
# the scene holds summary.json, whose wall clock differs between the runs
$PY -c 'import json, sys
a, b = (json.load(open(p)) for p in sys.argv[1:])
for j in (a, b):
    j["summary"].pop("wall_seconds"); j["summary"].pop("robot_steps_per_second")
assert a == b' "$WORK/vc.scene.json" "$WORK/vb.scene.json" && ok || bad "view scene differs"
grep -q "6 robots, 301 of 301 logged steps" "$WORK/vb.log" && ok || { bad "view log"; cat "$WORK/vb.log"; }
expect 2 "no trajectory.csv nor trajectory.bin" view "$WORK/none" --no-open --port 0 --viewer-dir "$SRC/viewer"

# ---- damaged binary files and bad values ----
mkdir -p "$WORK/trunc" && cp "$WORK/bin/"{scenario.yaml,metrics.csv,summary.json} "$WORK/trunc/"
head -c -8 "$WORK/bin/trajectory.bin" >"$WORK/trunc/trajectory.bin"
expect 2 "trunc/trajectory.bin: [0-9]+ bytes, expected [0-9]+ \+ 301 frames x 544 bytes \(truncated or damaged\)" export "$WORK/trunc" --mcap "$WORK/t.mcap"
printf 'not binary at all' >"$WORK/trunc/trajectory.bin"
expect 2 "trunc/trajectory.bin: not a trajectory.bin file \(expected the magic bytes PERIMTRJ" view "$WORK/trunc" --no-open --port 0 --viewer-dir "$SRC/viewer"
expect 2 "error: --trajectory: expected csv, binary or none, got 'bin'" run "$S" --out "$WORK/x" --trajectory bin
expect 2 "error: --trajectory: expected csv, binary or none, got ''" run "$S" --out "$WORK/x" --trajectory ""
expect 2 "trajectory" run "$S" --out "$WORK/x" --trajectory
[ ! -e "$WORK/x" ] && ok || bad "a refused run created its folder"
expect 0 "--trajectory.*csv.*binary.*none" run --help

finish "trajectory_cli_test"
