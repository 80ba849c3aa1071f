#!/usr/bin/env bash
# `perimeter plot`, `perimeter run --plot` and `perimeter export --mcap` as a
# user runs them. Oracles: figure files with their pixel size read from the
# PNG header; the numbers each figure drew (figures.json) equal the run's
# summary.json / metrics.csv; Gamma's points satisfy the paper's curve in
# closed form; emergency stops recounted by brute force over all pairs; the
# MCAP file read back by an independent reader (npm's @mcap/core).
# Usage: report_cli_test.sh PERIMETER_BINARY SOURCE_DIR
set -u
BIN=$1
SRC=$2
PY=/usr/bin/python3
WORK=$(mktemp -d)
trap 'rm -rf "$WORK"' EXIT
# shellcheck source=../cli/lib.sh
source "$(dirname "$0")/../cli/lib.sh"
# check NAME CMD...: the command must succeed.
check() { local name=$1; shift; if "$@" >"$WORK/out" 2>&1; then ok; else bad "$name: $(tail -5 "$WORK/out")"; fi; }

# ---- a six-robot run (the built-in default) and its figures ----
"$BIN" run --out "$WORK/six" --quiet || bad "run default"
check plot "$BIN" plot "$WORK/six"
for f in paths3d W min_distance sum_speed modulation; do
  [ -s "$WORK/six/$f.png" ] && ok || bad "missing $f.png"
done
check curve_csv test -s "$WORK/six/curve.csv"

# Pixel sizes from the PNG IHDR chunk, the figure data against the run.
check figure_data $PY - "$WORK/six" <<'PY'
import json, math, struct, sys
d = sys.argv[1]
def png_size(p):
    with open(p, "rb") as f:
        head = f.read(24)
    assert head[:8] == b"\x89PNG\r\n\x1a\n", p
    return struct.unpack(">II", head[16:24])
want = {"paths3d": (1800, 1200), "W": (1800, 1200), "min_distance": (1800, 1200), "sum_speed": (1800, 1200),
        "modulation": (1800, 2200)}
fig = json.load(open(d + "/figures.json"))
summ = json.load(open(d + "/summary.json"))
for name, size in want.items():
    got = png_size(f"{d}/{name}.png")
    assert got == size, (name, got, size)
    rec = fig["figures"][name]
    assert (rec["width_px"], rec["height_px"]) == size, (name, rec)
rows = [l.split(",") for l in open(d + "/metrics.csv").read().split("\n")[1:] if l]
W = fig["figures"]["W"]
# The W curve ends at summary.json's final_W, starts at initial_W, spans the run.
assert W["W_last"] == summ["final_W"], (W["W_last"], summ["final_W"])
assert W["W_first"] == summ["initial_W"], (W["W_first"], summ["initial_W"])
assert W["t_last"] == float(rows[-1][0]) and W["points"] == len(rows) and W["log"] is False
D = fig["figures"]["min_distance"]
assert D["min"] == summ["min_distance"], (D["min"], summ["min_distance"])
assert D["t_at_min"] == summ["min_distance_time"], (D["t_at_min"], summ["min_distance_time"])
# Lines: r_i + r_j = 0.6, 2 r~ = 1.2, 2 r~ + eps = 1.3 (default scenario).
assert abs(D["lines"]["r_i+r_j"] - 0.6) < 1e-15 and abs(D["lines"]["2r~"] - 1.2) < 1e-15
assert abs(D["lines"]["2r~+eps"] - 1.3) < 1e-12
S = fig["figures"]["sum_speed"]
assert abs(S["N_v_max"] - 6 * 0.2) < 1e-15 and S["last"] == float(rows[-1][4])
P = fig["figures"]["paths3d"]
traj = [l.split(",") for l in open(d + "/trajectory.csv").read().split("\n")[1:] if l]
first = {int(r[1]): [float(v) for v in r[2:5]] for r in traj if float(r[0]) == 0.0}
last_t = float(traj[-1][0])
last = {int(r[1]): [float(v) for v in r[2:5]] for r in traj if float(r[0]) == last_t}
assert P["robots"] == sorted(first), P["robots"]
for k, rid in enumerate(P["robots"]):
    assert P["starts"][k] == first[rid] and P["ends"][k] == last[rid], rid
# Gamma: every point on the paper's curve, r(theta) in closed form, z = Phi.
pts = [[float(v) for v in l.split(",")[1:]] for l in open(d + "/curve.csv").read().split("\n")[1:] if l]
assert len(pts) > 200 and P["curve_points"] == len(pts)
for x, y, z in pts:
    th = math.atan2(y, x); c, s = math.cos(th), math.sin(th)
    r = (0.3 * c**4 - 0.03 * c**2 * s**2 + 0.3 * s**4) ** -0.25
    assert abs(math.hypot(x, y) - r) < 1e-9, (x, y)
    assert abs(z - (-0.5 * (x * x + y * y) - 1.0)) < 1e-12
assert pts[0] == pts[-1]  # a closed loop
PY

# Other formats and the log axis.
check plot_formats "$BIN" plot "$WORK/six" --format svg,pdf --log -q
check pdf_svg $PY - "$WORK/six" <<'PY'
import json, sys
d = sys.argv[1]
for f in ["paths3d", "W", "min_distance", "sum_speed", "modulation"]:
    assert open(f"{d}/{f}.pdf", "rb").read(5) == b"%PDF-", f
    assert b"<svg" in open(f"{d}/{f}.svg", "rb").read(2000), f
fig = json.load(open(d + "/figures.json"))
assert fig["figures"]["W"]["log"] is True and fig["figures"]["W"]["files"] == ["W.svg", "W.pdf"]
# The first plot's .png files went with it: only what this plot drew is left.
import os
assert not [f for f in os.listdir(d) if f.endswith(".png")], os.listdir(d)
PY
# `plot --help` names exactly the figures plot writes.
"$BIN" plot --help >"$WORK/plot_help.txt"
check plot_help_names_the_figures $PY - "$WORK/six" "$WORK/plot_help.txt" <<'PY'
import json, re, sys
fig = json.load(open(sys.argv[1] + "/figures.json"))
text = " ".join(open(sys.argv[2]).read().split())
m = re.search(r"Writes into RUN_DIR: (.*?) \(\.png", text)
assert m, text
named = [n.strip() for n in re.split(r",| and ", m.group(1)) if n.strip()]
assert sorted(named) == sorted(fig["figures"]), (named, sorted(fig["figures"]))
PY

# ---- figure layout (issue 18): what each figure's record says of its drawn layout ----
# layout_record() measures the drawn figure with matplotlib's renderer: legends inside an axes' box,
# axis labels over tick labels, anything outside the figure.
check figure_layout $PY - "$WORK/six" <<'PY'
import json, sys
d = sys.argv[1]
fig = json.load(open(d + "/figures.json"))["figures"]
for name, rec in fig.items():
    lay = rec["layout"]
    assert lay["overlaps"] == [] and lay["clipped"] == [], (name, lay)
# Legends: every figure that has one has it off the data (no "legend" overlap above).
assert fig["min_distance"]["layout"]["legends"] == 1 and fig["sum_speed"]["layout"]["legends"] == 1
# 3D: equal aspect: the box's side over the axis' range is the same on x, y, z.
for name in ("paths3d", "idle3d"):
    lim, box = fig[name]["limits"], fig[name]["box_aspect"]
    scale = [b / (hi - lo) for b, (lo, hi) in zip(box, lim)]
    assert max(scale) / min(scale) < 1 + 1e-9, (name, scale)
# Six robots: a legend names them; the modulation figure's robot counts are whole numbers.
assert fig["paths3d"]["key"] == "legend" and fig["modulation"]["key"] == "legend"
assert fig["modulation"]["team_yticks"] and all(v == int(v) for v in fig["modulation"]["team_yticks"]), fig["modulation"]["team_yticks"]
# R_i (Def. 1) drawn in the min-distance figure: the default team's R = 1.4 m.
assert fig["min_distance"]["lines"]["R_i"] == 1.4, fig["min_distance"]["lines"]
PY
# More than 10 robots: a colour bar of robot ids instead of a legend.
cat >"$WORK/ring12.yaml" <<'YAML'
name: ring12
curve: {preset: paper, scale: 2}
team:
  augmented_radius: 0.6
  epsilon: 0.1
  defaults: {radius: 0.3, sensing_radius: 1.4}
  generate: {layout: ring, count: 12, radius: 5.0, center: [0, 0, -2]}
simulation: {duration: 4}
YAML
check run_ring12 "$BIN" run "$WORK/ring12.yaml" --out "$WORK/ring12" --quiet
check plot_ring12 "$BIN" plot "$WORK/ring12" -q
check ring12_key $PY - "$WORK/ring12" <<'PY'
import json, sys
fig = json.load(open(sys.argv[1] + "/figures.json"))["figures"]
assert fig["paths3d"]["key"] == "colorbar" and fig["modulation"]["key"] == "colorbar", (fig["paths3d"]["key"], fig["modulation"]["key"])
assert len(fig["paths3d"]["robots"]) == 12
for name, rec in fig.items():
    assert rec["layout"]["overlaps"] == [] and rec["layout"]["clipped"] == [], (name, rec["layout"])
PY

# ---- plot of a --trajectory none run: the metric figures, and which it cannot draw ----
check run_none "$BIN" run --out "$WORK/none6" --quiet --trajectory none
"$BIN" plot "$WORK/none6" >"$WORK/none_out" 2>"$WORK/none_err"
[ $? -eq 0 ] && ok || bad "plot of a --trajectory none run: exit $? ($(cat "$WORK/none_err"))"
grep -q "not drawn: paths3d, modulation: the run folder has no trajectory" "$WORK/none_err" && ok ||
  bad "plot none: '$(cat "$WORK/none_err")' does not say which figures it cannot draw"
check none_figures $PY - "$WORK/none6" <<'PY'
import json, os, sys
d = sys.argv[1]
fig = json.load(open(d + "/figures.json"))
summ = json.load(open(d + "/summary.json"))
assert sorted(fig["not_drawn"]) == ["modulation", "paths3d"], fig.get("not_drawn")
for name in ("W", "min_distance", "sum_speed", "idle", "idle3d"):
    assert os.path.getsize(f"{d}/{name}.png") > 0 and name in fig["figures"], name
assert not os.path.exists(d + "/paths3d.png") and not os.path.exists(d + "/modulation.png")
assert fig["figures"]["W"]["W_last"] == summ["final_W"] and fig["figures"]["W"]["W_first"] == summ["initial_W"]
assert fig["figures"]["min_distance"]["min"] == summ["min_distance"]
PY

# ---- plot of several runs: kinematic against quadrotor on one figure (the paper's Fig. 8) ----
sed 's/^  duration: 60$/  duration: 4/' "$SRC/scenarios/fig8_quadrotor.yaml" >"$WORK/quad4.yaml"
sed -e 's/^  duration: 60$/  duration: 4/' -e 's/^  model: quadrotor$/  model: kinematic/' -e 's/^name: fig8_quadrotor$/name: fig8_kinematic/' \
  -e '/^vehicle:/,$d' "$SRC/scenarios/fig8_quadrotor.yaml" >"$WORK/kin4.yaml"
check run_quad "$BIN" run "$WORK/quad4.yaml" --out "$WORK/quad" --quiet
check run_kin "$BIN" run "$WORK/kin4.yaml" --out "$WORK/kin" --quiet
check plot_overlay "$BIN" plot "$WORK/kin" "$WORK/quad" --out "$WORK/cmp" -q
check overlay_figures $PY - "$WORK/kin" "$WORK/quad" "$WORK/cmp" <<'PY'
import json, os, sys
kin, quad, out = sys.argv[1:4]
fig = json.load(open(out + "/figures.json"))
assert sorted(fig["figures"]) == ["compare_W", "compare_idle", "compare_min_distance", "compare_sum_speed"], sorted(fig["figures"])
assert [r["model"] for r in fig["runs"]] == ["kinematic", "quadrotor"], fig["runs"]
for name in fig["figures"]:
    assert os.path.getsize(f"{out}/{name}.png") > 0
    assert fig["figures"][name]["layout"]["overlaps"] == [], fig["figures"][name]["layout"]
for k, d in enumerate((kin, quad)):
    summ = json.load(open(d + "/summary.json"))
    rows = [l.split(",") for l in open(d + "/metrics.csv").read().split("\n")[1:] if l]
    W = fig["figures"]["compare_W"]["runs"][k]
    assert W["first"] == summ["initial_W"] and W["last"] == summ["final_W"], (k, W, summ["final_W"])
    D = fig["figures"]["compare_min_distance"]["runs"][k]
    assert D["min"] == summ["min_distance"] and D["t_at_min"] == summ["min_distance_time"], (k, D)
    S = fig["figures"]["compare_sum_speed"]["runs"][k]
    assert S["last"] == float(rows[-1][4]) and S["points"] == len(rows), (k, S)
    I = fig["figures"]["compare_idle"]["runs"][k]  # each run's idle figures, as its summary.json has them
    sv = summ["surveillance"]
    assert I["max_idle"] == sv["max_idle"] and I["ideal_idle"] == sv["ideal_idle"] and I["bins"] == sv["bins"], (k, I, sv)
# The two runs differ (the quadrotors do not fly the kinematic paths exactly).
assert fig["figures"]["compare_W"]["runs"][0]["last"] != fig["figures"]["compare_W"]["runs"][1]["last"]
assert fig["figures"]["compare_min_distance"]["lines"], "reference lines"
PY
# ---- quadrotor runs log attitude, thrust, command and tracking error (vehicle_state.csv) ----
check quad_vehicle_state $PY - "$WORK/quad" "$WORK/kin" <<'PY'
import json, math, os, sys
quad, kin = sys.argv[1:3]
assert not os.path.exists(kin + "/vehicle_state.csv"), "a kinematic run gained vehicle_state.csv"
rows = [l.split(",") for l in open(quad + "/vehicle_state.csv").read().split("\n") if l]
head = rows[0]
assert head == ["t", "id", "qx", "qy", "qz", "qw", "wx", "wy", "wz", "thrust", "f1", "f2", "f3", "f4",
                "vx_cmd", "vy_cmd", "vz_cmd", "velocity_error", "position_error", "tilt_deg"], head
traj = [l.split(",") for l in open(quad + "/trajectory.csv").read().split("\n")[1:] if l]
assert len(rows) - 1 == len(traj)
summ = json.load(open(quad + "/summary.json"))
max_tilt = {v["id"]: v["max_tilt_deg"] for v in summ["vehicles"]}
seen = {}
for r, tr in zip(rows[1:], traj):
    v = dict(zip(head, map(float, r)))
    assert r[0] == tr[0] and r[1] == tr[1]
    assert abs(math.hypot(v["qx"], v["qy"], v["qz"], v["qw"]) - 1) < 1e-12 and v["qw"] >= 0
    # tilt from the quaternion: R_33 = 1 - 2 (qx^2 + qy^2)
    assert abs(math.degrees(math.acos(max(-1, min(1, 1 - 2 * (v["qx"] ** 2 + v["qy"] ** 2))))) - v["tilt_deg"]) < 1e-6
    assert abs(v["thrust"] - (v["f1"] + v["f2"] + v["f3"] + v["f4"])) < 1e-12
    vt = [float(x) for x in tr[5:8]]
    assert abs(math.dist([v["vx_cmd"], v["vy_cmd"], v["vz_cmd"]], vt) - v["velocity_error"]) < 1e-12
    seen[int(v["id"])] = max(seen.get(int(v["id"]), 0), v["tilt_deg"])
for i, t in seen.items():
    assert 0 < t <= max_tilt[i] + 1e-9, (i, t, max_tilt[i])
PY
# The quadrotor run's own figures: vehicles draws vehicle_state.csv (every logged row: 201 frames < 1500).
check plot_quad "$BIN" plot "$WORK/quad" -q
check quad_vehicles_figure $PY - "$WORK/quad" <<'PY'
import json, os, sys
d = sys.argv[1]
fig = json.load(open(d + "/figures.json"))["figures"]
assert "vehicles" in fig and os.path.getsize(d + "/vehicles.png") > 0, sorted(fig)
rows = [l.split(",") for l in open(d + "/vehicle_state.csv").read().split("\n")[1:] if l]
want_tilt, want_err = {}, {}
for r in rows:
    i = r[1]
    want_tilt[i] = max(want_tilt.get(i, 0.0), float(r[19]))
    want_err[i] = max(want_err.get(i, 0.0), float(r[17]))
assert fig["vehicles"]["max_tilt_deg"] == want_tilt, (fig["vehicles"]["max_tilt_deg"], want_tilt)
assert fig["vehicles"]["max_velocity_error"] == want_err
assert fig["vehicles"]["layout"]["overlaps"] == [] and fig["vehicles"]["layout"]["clipped"] == []
PY
# bad input: several runs without --out, a folder that is not a run
expect_bad_early() {
  local name=$1 pattern=$2; shift 2
  "$BIN" "$@" >/dev/null 2>"$WORK/err"; local code=$?
  if [ $code -ne 2 ]; then bad "$name: exit $code, expected 2"; return; fi
  grep -Eq -- "$pattern" "$WORK/err" && ok || bad "$name: '$(cat "$WORK/err")' does not match /$pattern/"
}
expect_bad_early plot_several_no_out "give --out" plot "$WORK/kin" "$WORK/quad"
expect_bad_early plot_several_bad "nope: not a folder" plot "$WORK/kin" "$WORK/nope" --out "$WORK/cmp2"

# ---- emergency stops: a crowded team, recounted by brute force ----
"$BIN" run "$SRC/scenarios/crowded_8.yaml" --out "$WORK/crowd" --quiet --log-every 5 || bad "run crowded"
check plot_crowded "$BIN" plot "$WORK/crowd" -q
check emergency_count $PY - "$WORK/crowd" <<'PY'
import json, math, sys
from collections import defaultdict
d = sys.argv[1]
fig = json.load(open(d + "/figures.json"))["figures"]["modulation"]
# crowded_8: r~ = 0.6, eps = 0.1, R = 1.4 for every robot (README).
d1, R = 2 * 0.6 + 0.1, 1.4
frames = defaultdict(list)
for l in open(d + "/trajectory.csv").read().split("\n")[1:]:
    if l:
        f = l.split(",")
        frames[float(f[0])].append((int(f[1]), float(f[2]), float(f[3]), float(f[4])))
# Delta_ij as the controller rounds it: sqrt of the sum of squares of
# q_i - q_j in x, y, z order (the crowded team sits at Delta = 2 r~ + eps,
# where a more accurate math.dist would round differently).
def dist(a, b):
    dx, dy, dz = a[0] - b[0], a[1] - b[1], a[2] - b[2]
    return math.sqrt(dx * dx + dy * dy + dz * dz)
count = defaultdict(int)
for rows in frames.values():
    for i, xi, yi, zi in rows:
        if any(j != i and dist((xi, yi, zi), (xj, yj, zj)) < d1 and dist((xi, yi, zi), (xj, yj, zj)) <= R
               for j, xj, yj, zj in rows):
            count[i] += 1
got = {int(k): v for k, v in fig["emergency_frames"].items()}
want = {i: count[i] for i in got}
assert got == want, (got, want)
assert sum(got.values()) > 0, "the crowded team never stopped?"
PY

# ---- perimeter run --plot ----
if "$BIN" run --help | grep -q -- "--plot"; then
  check run_plot "$BIN" run --out "$WORK/rp" --quiet --plot
  for f in paths3d W min_distance sum_speed modulation; do
    [ -s "$WORK/rp/$f.png" ] && ok || bad "run --plot: missing $f.png"
  done
else
  bad "run has no --plot"
fi

# ---- bad input: exit 2 and a message naming the problem ----
expect_bad() {
  local name=$1 pattern=$2; shift 2
  "$BIN" "$@" >/dev/null 2>"$WORK/err"; local code=$?
  if [ $code -ne 2 ]; then bad "$name: exit $code, expected 2"; return; fi
  grep -Eq -- "$pattern" "$WORK/err" && ok || bad "$name: '$(cat "$WORK/err")' does not match /$pattern/"
}
expect_bad plot_missing "nope: not a folder" plot "$WORK/nope"
mkdir -p "$WORK/empty"
expect_bad plot_empty "empty: not a run folder: it has no scenario.yaml" plot "$WORK/empty"
expect_bad export_empty "empty: not a run folder" export "$WORK/empty" --mcap "$WORK/x.mcap"
expect_bad plot_format "format" plot "$WORK/six" --format gif
cp -r "$WORK/six" "$WORK/broken"
sed -i '3s/.*/0.04,1,abc,0,0,0,0,0,0,0,1,1,1/' "$WORK/broken/trajectory.csv"
expect_bad plot_bad_row "trajectory.csv:3: expected a number, got 'abc'" plot "$WORK/broken"
expect_bad export_no_file "mcap" export "$WORK/six"
expect_bad export_missing "nope: not a folder" export "$WORK/nope" --mcap "$WORK/x.mcap"
[ ! -e "$WORK/x.mcap" ] && [ ! -e "$WORK/x.mcap.partial" ] && ok || bad "a failed export left a file"

# ---- MCAP read back by an independent reader ----
NPM="$SRC/tools/npm"
if [ -d "$NPM/node_modules/@mcap/core" ] && command -v node >/dev/null; then
  check export_six "$BIN" export "$WORK/six" --mcap "$WORK/six.mcap" --stride 1
  check mcap_six node "$SRC/tests/mcap/read_mcap.mjs" "$WORK/six.mcap" "$WORK/six" "$NPM" 0.3 0.6 0.1 1.4
  check export_crowd "$BIN" export "$WORK/crowd" --mcap "$WORK/crowd.mcap" --stride 1 -q
  check mcap_crowd node "$SRC/tests/mcap/read_mcap.mjs" "$WORK/crowd.mcap" "$WORK/crowd" "$NPM" 0.3 0.6 0.1 1.4
  grep -q "emergency" "$WORK/out" && ok || bad "crowd: no state line"
  # A team above --per-robot-topics (8 robots, at most 4): no /tf or
  # /robot_<id>/... channels, every robot's modulation on /robots/state.
  check export_crowd_no_per_robot "$BIN" export "$WORK/crowd" --mcap "$WORK/crowd4.mcap" --stride 1 --per-robot-topics 4
  grep -q "/robots/state, /curve" "$WORK/out" && ! grep -q "/robot_<id>" "$WORK/out" && ok ||
    bad "export --per-robot-topics 4: '$(cat "$WORK/out")'"
  check mcap_crowd_no_per_robot env MCAP_PER_ROBOT=0 node "$SRC/tests/mcap/read_mcap.mjs" "$WORK/crowd4.mcap" "$WORK/crowd" "$NPM" 0.3 0.6 0.1 1.4
  # A quadrotor run (fig8_quadrotor.yaml for 4 s): poses with the vehicles' attitudes, oriented bodies,
  # thrusts and tracking errors per robot. Hummingbird: m g = 0.5 kg x 9.81 m/s^2.
  check export_quad "$BIN" export "$WORK/quad" --mcap "$WORK/quad.mcap" --stride 1
  grep -q "attitudes" "$WORK/out" && ok || bad "export quad: '$(cat "$WORK/out")' does not mention the attitudes"
  check mcap_quad node "$SRC/tests/mcap/read_mcap.mjs" "$WORK/quad.mcap" "$WORK/quad" "$NPM" 0.3 0.6 0.1 1.4 4.905
else
  bad "no node or tools/npm/node_modules/@mcap/core (scripts/setup.sh runs npm ci there)"
fi

finish "report CLI"
