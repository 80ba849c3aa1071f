#!/usr/bin/env bash
# CLI tests: the `perimeter` binary as a user runs it. Each bad input must
# give exit status 2 and a message that names the problem; good runs write
# whole run folders. Usage: cli_test.sh PERIMETER_BINARY SOURCE_DIR
set -u
BIN=$1
SRC=$2
WORK=$(mktemp -d)
trap 'rm -rf "$WORK"' EXIT
# shellcheck source=lib.sh
source "$(dirname "$0")/lib.sh"

# --version: the project's version (CMakeLists.txt project()), exit 0.
version=$(sed -n 's/^project(perimeter VERSION \([0-9.]*\).*/\1/p' "$2/CMakeLists.txt")
expect 0 "^perimeter $version\$" --version
# launch's forwarded numbers are checked before any process starts (built with the runtime only).
if "$BIN" --help 2>/dev/null | grep -q "^  launch "; then
  expect 2 "--cmd-timeout: expected a number > 0, got 'abc'" launch "$2/scenarios/fig6_2.yaml" --cmd-timeout abc
  expect 2 "--pose-rate: expected a number > 0, got '0'" launch "$2/scenarios/fig6_2.yaml" --pose-rate 0
fi

# A valid scenario to mutate: two robots on the paper's curve.
base() {
  cat <<'YAML'
curve:
  preset: paper
team:
  augmented_radius: 0.6
  epsilon: 0.1
  defaults: {radius: 0.3, sensing_radius: 1.4}
  robots:
    - {id: 0, position: [2.2, 0.0, -1.0]}
    - {id: 1, position: [-2.2, 0.0, -1.0]}
control:
  v_max: 0.2
simulation:
  dt: 0.02
  duration: 1
YAML
}

# expect_bad NAME PATTERN ARGS... : exit 2, stderr matches PATTERN (grep -E), no NaN.
expect_bad() {
  local name=$1 pattern=$2
  shift 2
  local out err code
  out=$("$BIN" "$@" 2>"$WORK/err") ; code=$?
  err=$(cat "$WORK/err")
  if [ "$code" -ne 2 ]; then bad "$name: exit $code, expected 2 (stderr: $err)"; return; fi
  if ! grep -Eq -- "$pattern" <<<"$err"; then bad "$name: message '$err' does not match /$pattern/"; return; fi
  if grep -qi 'nan' <<<"$out"; then bad "$name: NaN in output"; return; fi
  ok
}

# scenario NAME SED_EXPR: writes $WORK/NAME.yaml from base() edited by sed.
scenario() { base | sed -E "$2" >"$WORK/$1.yaml"; echo "$WORK/$1.yaml"; }
run_bad() { local name=$1 expr=$2 pattern=$3; expect_bad "$name" "$pattern" run "$(scenario "$name" "$expr")" --out "$WORK/out_$name"; }

# ---- scenario files ----
expect_bad missing_file "nope.yaml: cannot open" run "$WORK/nope.yaml"
expect_bad folder "is a folder" run "$WORK"
printf 'curve: [preset: paper\n' >"$WORK/syntax.yaml"
expect_bad yaml_syntax "syntax.yaml:[0-9]+:[0-9]+: not valid YAML" run "$WORK/syntax.yaml"
: >"$WORK/empty.yaml"
expect_bad empty "empty scenario" run "$WORK/empty.yaml"
run_bad unknown_top 's/^control:/controls:/' "unknown key 'controls'"
run_bad unknown_team_key 's/  epsilon: 0.1/  epsilon: 0.1\n  colour: red/' "team.colour: unknown key"
run_bad unknown_robot_key 's/id: 1,/id: 1, speed: 3,/' "team.robots\[1\].speed: unknown key"
run_bad wrong_type 's/augmented_radius: 0.6/augmented_radius: big/' ":4:[0-9]+: team.augmented_radius: expected a number, got 'big'"
run_bad quoted_number 's/augmented_radius: 0.6/augmented_radius: "0.6"/' "team.augmented_radius: expected a number, got the quoted string"
run_bad list_for_number 's/epsilon: 0.1/epsilon: [0.1]/' "team.epsilon: expected a number, got a list"
run_bad nan 's/epsilon: 0.1/epsilon: .nan/' "team.epsilon: expected a finite number"
run_bad inf 's/v_max: 0.2/v_max: .inf/' "control.v_max: expected a finite number"
run_bad nan_position 's/\[2.2, 0.0, -1.0\]/[2.2, .nan, -1.0]/' "team.robots\[0\].position\[1\]: expected a finite number"
run_bad short_position 's/\[2.2, 0.0, -1.0\]/[2.2, 0.0]/' "team.robots\[0\].position: expected a list of 3 numbers"
run_bad negative_radius 's/radius: 0.3,/radius: -0.3,/' "team.defaults.radius: expected a number > 0"
run_bad zero_sensing 's/id: 1,/id: 1, sensing_radius: 0,/' "team.robots\[1\].sensing_radius: expected a number > 0"
run_bad zero_eps 's/epsilon: 0.1/epsilon: 0/' "team.epsilon: expected a number > 0"
run_bad negative_eps 's/epsilon: 0.1/epsilon: -0.1/' "team.epsilon: expected a number > 0"
run_bad def2 's/augmented_radius: 0.6/augmented_radius: 0.5/' "augmented_radius: r~ = 0.5 must exceed r_i \+ max_j r_j = 0.6.*Def. 2"
run_bad def2_hetero 's/id: 1,/id: 1, radius: 0.35,/' "must exceed r_i \+ max_j r_j = 0.65"
run_bad duplicate_id 's/id: 1,/id: 0,/' "duplicate id 0"
run_bad overlap 's/\[-2.2, 0.0, -1.0\]/[2.5, 0.2, -1.0]/' "robot 0 \(line 8\) and robot 1 \(line 9\) overlap"
run_bad dt_zero 's/dt: 0.02/dt: 0/' "simulation.dt: expected a number > 0"
run_bad duration_negative 's/duration: 1/duration: -5/' "simulation.duration: expected a number > 0"
run_bad too_many_steps 's/dt: 0.02/dt: 1e-9/' "simulation: duration / dt = .* steps; expected at most"
run_bad unknown_model 's/dt: 0.02/dt: 0.02\n  model: boat/' "simulation.model: unknown model 'boat'"
run_bad unknown_preset 's/preset: paper/preset: circle/' "curve.preset: unknown preset 'circle'"
run_bad unknown_saturation 's/v_max: 0.2/v_max: 0.2\n  saturation: soft/' "control.saturation: unknown mode 'soft'"
run_bad missing_team 's/^team:/teams:/' "unknown key 'teams'"
run_bad no_robots 's/^  robots:/  robots: []\n  unused:/; /- \{id/d' "team.unused: unknown key|no robots"
run_bad preset_and_expr 's/preset: paper/preset: paper\n  alpha1: "x^2 + y^2 - 4"/' "either 'preset' or the expressions"
expr_curve() { sed -E "s/  preset: paper/  alpha1: \"$1\"\n  phi: \"$2\"\n  sigma: $3/"; }
exp_bad() { local name=$1 a=$2 p=$3 s=$4 pattern=$5; base | expr_curve "$a" "$p" "$s" >"$WORK/$name.yaml"; expect_bad "$name" "$pattern" run "$WORK/$name.yaml" --out "$WORK/out_$name"; }
exp_bad expr_syntax "x^2 + * y" "0" 1 "curve.alpha1: invalid expression at column 7"
exp_bad expr_unknown_fn "x^2 + y^2 - 4" "foo(x)" 1 "curve.phi: invalid expression at column 1: .*foo"
exp_bad expr_unknown_name "x^2 + y^2 - 4 + k" "0" 1 "curve.alpha1: invalid expression at column 17: .*k"
exp_bad expr_z "x^2 + y^2 - 4 + 0.1*z" "0" 1 "curve.alpha1: .*column 21.*z"
exp_bad expr_arity "x^2 + y^2 - 4" "atan2(x)" 1 "curve.phi: .*atan2"
exp_bad sigma_zero "x^2 + y^2 - 4" "0" 0 "curve.sigma: must not be 0"
exp_bad undefined_at_start "x^2 + y^2 - 9" "log(x)" 1 "not finite at the start of robot 1"
run_bad gen_random_impossible 's/^  robots:/  generate: {layout: random, count: 500, radius: 1.0}\n  robots:/' "team.generate.count: 500 robots at separation >= 1.3000013 m cannot fit in a disc of radius 1 m: at most 5 \(Groemer's packing bound\)"
# Within the packing bound (5) but not placeable (a pentagon of side 1.3 needs radius 1.106 > 1): the sampler gives up.
run_bad gen_random_unplaceable 's/^  robots:/  generate: {layout: random, count: 5, radius: 1.0}\n  robots:/' "team.generate: could not place 5 robots"
run_bad gen_count_zero 's/^  robots:/  generate: {layout: ring, count: 0, radius: 3}\n  robots:/' "team.generate.count: expected an integer from 1"
run_bad gen_unknown_layout 's/^  robots:/  generate: {layout: spiral, count: 3}\n  robots:/' "team.generate.layout: unknown layout 'spiral'"
run_bad gen_wrong_key 's/^  robots:/  generate: {layout: ring, count: 3, radius: 4, spacing: 1}\n  robots:/' "team.generate.spacing: not used by layout 'ring'"

# A curve that becomes undefined mid-run: exit 2, and no run folder presented as whole.
base | expr_curve "x^2 + y^2 - 4.84" "sqrt(x + 2.1)" 1 | sed -E 's/duration: 1/duration: 120/; s/\[-2.2, 0.0, -1.0\]/[0.0, 2.2, -1.0]/' >"$WORK/midrun.yaml"
expect_bad undefined_mid_run "not finite at robot" run "$WORK/midrun.yaml" --out "$WORK/out_midrun"
if ls "$WORK/out_midrun" 2>/dev/null | grep -q .; then bad "undefined_mid_run: left files: $(ls "$WORK/out_midrun")"; else ok; fi

# ---- positions files for `perimeter control` ----
base >"$WORK/good.yaml"
pos() { printf "$1" >"$WORK/$2.csv"; echo "$WORK/$2.csv"; }
ctl_bad() { expect_bad "$1" "$3" control --scenario "$WORK/good.yaml" --positions "$(pos "$2" "$1")"; }
ctl_bad pos_header 'id,x,y\n0,1,2\n' "pos_header.csv:1: expected the header 'id,x,y,z'"
ctl_bad pos_fields 'id,x,y,z\n0,2.2,0,-1\n1,-2.2,0\n' "pos_fields.csv:3: expected 4 fields"
ctl_bad pos_number 'id,x,y,z\n0,2.2,abc,-1\n1,-2.2,0,-1\n' "pos_number.csv:2: field y: expected a number, got 'abc'"
ctl_bad pos_nan 'id,x,y,z\n0,2.2,0,nan\n1,-2.2,0,-1\n' "pos_nan.csv:2: field z: expected a finite number"
ctl_bad pos_unknown_id 'id,x,y,z\n0,2.2,0,-1\n7,-2.2,0,-1\n' "pos_unknown_id.csv:3: field id: robot 7 is not in the scenario"
ctl_bad pos_bad_id 'id,x,y,z\n0.5,2.2,0,-1\n1,-2.2,0,-1\n' "pos_bad_id.csv:2: field id: expected an integer"
ctl_bad pos_missing 'id,x,y,z\n0,2.2,0,-1\n' "robot 1 of the scenario has no row"
ctl_bad pos_twice 'id,x,y,z\n0,2.2,0,-1\n0,-2.2,0,-1\n' "pos_twice.csv:3: field id: robot 0 given twice"
ctl_bad pos_overlap 'id,x,y,z\n0,2.2,0,-1\n1,2.3,0,-1\n' "robot 0 .*and robot 1 .*overlap"
ctl_bad pos_empty '' "empty file"
expect_bad ctl_missing_positions "positions.*required|--positions" control --scenario "$WORK/good.yaml"

# ---- command line ----
expect_bad unknown_option "unknown|extras|not expected" run --frobnicate
expect_bad log_every_zero "log-every" run "$WORK/good.yaml" --log-every 0
expect_bad no_subcommand "subcommand" 

# ---- good runs ----
"$BIN" --help >"$WORK/help" 2>&1 && grep -q "perimeter run" "$WORK/help" && ok || bad "--help"
"$BIN" run --help >"$WORK/help" 2>&1 && grep -q -- "--log-every" "$WORK/help" && ok || bad "run --help"
(cd "$WORK" && "$BIN" run >"$WORK/default.out" 2>&1)
code=$?
dir=$(sed -n 's/^wrote \([^ ]*\)\/ .*/\1/p' "$WORK/default.out")
if [ "$code" -eq 0 ] && [ -f "$WORK/$dir/summary.json" ] && grep -q '"converged": true' "$WORK/$dir/summary.json" \
   && grep -q "converged      yes" "$WORK/default.out"; then ok; else bad "default run: $(cat "$WORK/default.out")"; fi
for f in trajectory.csv metrics.csv summary.json scenario.yaml; do
  [ -s "$WORK/$dir/$f" ] && ok || bad "default run lacks $f"
done
# --log-every 100 on 3000 steps: rows at steps 0, 100, ..., 3000 -> 31 rows x 6 robots.
"$BIN" run --out "$WORK/le" --log-every 100 -q
rows=$(($(wc -l <"$WORK/le/trajectory.csv") - 1))
[ "$rows" -eq 186 ] && ok || bad "log-every: $rows rows"
mrows=$(($(wc -l <"$WORK/le/metrics.csv") - 1))
[ "$mrows" -eq 31 ] && ok || bad "log-every metrics: $mrows rows"
tail -1 "$WORK/le/metrics.csv" | grep -q '^60,' && ok || bad "log-every: last row is not t = 60"
# The resolved scenario repeats the run exactly.
"$BIN" run "$WORK/le/scenario.yaml" --out "$WORK/le2" --log-every 100 -q
cmp -s "$WORK/le/trajectory.csv" "$WORK/le2/trajectory.csv" && ok || bad "resolved scenario does not repeat the run"
if grep -qi nan "$WORK/le/trajectory.csv" "$WORK/le/metrics.csv" "$WORK/le/summary.json"; then bad "NaN in run files"; else ok; fi
# The reference cases through the CLI (full comparison is in reference_test).
"$BIN" control --scenario "$SRC/tests/reference/paper_0.yaml" --positions "$SRC/tests/reference/paper_0.positions.csv" >"$WORK/ctl.csv" \
  && head -1 "$WORK/ctl.csv" | grep -q '^id,ux,uy,uz,phi,lambda,rho,vx,vy,vz$' && [ "$(wc -l <"$WORK/ctl.csv")" -eq 11 ] && ok || bad "control output"
# The crowded team is reported as a deadlock.
"$BIN" run "$SRC/scenarios/crowded_8.yaml" --out "$WORK/crowded" >"$WORK/crowded.out" 2>&1
grep -q "deadlock       YES" "$WORK/crowded.out" && grep -q '"deadlock": true' "$WORK/crowded/summary.json" && ok || bad "crowded_8 not reported as deadlock"

# ---- quadrotor model: vehicle and pipeline sections ----
quad() { base | sed -E 's/  duration: 1/  duration: 1\n  model: quadrotor/'; printf 'vehicle:\n  preset: hummingbird\npipeline:\n  physics_rate: 1000\n'; }
quad_bad() { local name=$1 expr=$2 pattern=$3; quad | sed -E "$expr" >"$WORK/$name.yaml"; expect_bad "$name" "$pattern" run "$WORK/$name.yaml" --out "$WORK/out_$name"; }
quad_bad quad_unknown_pipeline_key 's/  physics_rate: 1000/  physics_rate: 1000\n  colour: red/' "pipeline.colour: unknown key"
quad_bad quad_unknown_vehicle_key 's/  preset: hummingbird/  preset: hummingbird\n  wings: 2/' "vehicle.wings: unknown key"
quad_bad quad_preset 's/preset: hummingbird/preset: boeing/' "vehicle.preset: unknown preset 'boeing'"
quad_bad quad_layout 's/  preset: hummingbird/  preset: hummingbird\n  layout: h/' "vehicle.layout: unknown layout 'h'"
quad_bad quad_mass 's/  preset: hummingbird/  preset: hummingbird\n  mass: -0.5/' "vehicle.mass: expected a number > 0"
quad_bad quad_gain_type 's/  preset: hummingbird/  preset: hummingbird\n  k_R: strong/' "vehicle.k_R: expected a number, got 'strong'"
quad_bad quad_tau_nan 's/  preset: hummingbird/  preset: hummingbird\n  tau_m: .nan/' "vehicle.tau_m: expected a finite number"
quad_bad quad_f_max 's/  preset: hummingbird/  preset: hummingbird\n  f_max: 1/' "vehicle.f_max: 4 f_max = 4 N cannot lift"
quad_bad quad_rate_zero 's/  physics_rate: 1000/  physics_rate: 1000\n  radio_rate: 0/' "pipeline.radio_rate: expected an integer rate from 1"
quad_bad quad_rate_type 's/  physics_rate: 1000/  physics_rate: 1000\n  mocap_rate: fast/' "pipeline.mocap_rate: expected an integer, got 'fast'"
quad_bad quad_rate_divisor '/  dt: 0.02/d; s/  physics_rate: 1000/  physics_rate: 1000\n  control_rate: 30/' ":[0-9]+:[0-9]+: pipeline.control_rate: expected an integer divisor of pipeline.physics_rate"
quad_bad quad_radio_divisor 's/  physics_rate: 1000/  physics_rate: 1000\n  radio_rate: 300/' "pipeline.radio_rate: expected an integer divisor"
quad_bad quad_mocap_fast 's/  physics_rate: 1000/  physics_rate: 1000\n  mocap_rate: 5000/' "pipeline.mocap_rate: expected at most pipeline.physics_rate"
quad_bad quad_dt_disagrees 's/  physics_rate: 1000/  physics_rate: 1000\n  control_rate: 100/' "pipeline.control_rate: 100 Hz disagrees with simulation.dt"
quad_bad quad_dt_not_rate 's/dt: 0.02/dt: 0.03/' "simulation.dt: with model quadrotor the control period must be 1 / \(an integer"
quad_bad quad_noise_negative 's/  physics_rate: 1000/  physics_rate: 1000\n  mocap_noise: -0.001/' "pipeline.mocap_noise: expected a number >= 0"
quad_bad quad_noise_inf 's/  physics_rate: 1000/  physics_rate: 1000\n  mocap_noise: .inf/' "pipeline.mocap_noise: expected a finite number"
quad_bad quad_latency 's/  physics_rate: 1000/  physics_rate: 1000\n  mocap_latency: 0.0005/' "pipeline.mocap_latency: expected a multiple of the physics period"
quad_bad quad_loss 's/  physics_rate: 1000/  physics_rate: 1000\n  radio_loss: 1.5/' "pipeline.radio_loss: expected a probability in \[0, 1\)"
quad_bad quad_filter 's/  physics_rate: 1000/  physics_rate: 1000\n  velocity_filter: 0/' "pipeline.velocity_filter: expected a number > 0"
quad_bad quad_seed 's/  physics_rate: 1000/  physics_rate: 1000\n  seed: -1/' "pipeline.seed: expected an integer >= 0"
quad_bad quad_section_type 's/^pipeline:/pipeline: 5/; /physics_rate/d' "pipeline: expected a mapping"
quad_bad vehicle_with_kinematic 's/  model: quadrotor/  model: kinematic/' "vehicle: only used with simulation.model: quadrotor"
quad_bad pipeline_with_kinematic 's/  model: quadrotor/  model: kinematic/; /^vehicle:/d; /preset: hummingbird/d' "pipeline: only used with simulation.model: quadrotor"
# A good quadrotor run writes a whole folder with the tracking figures.
quad >"$WORK/quad.yaml"
"$BIN" run "$WORK/quad.yaml" --out "$WORK/quad" >"$WORK/quad.out" 2>&1
if [ $? -eq 0 ] && grep -q '"vehicles"' "$WORK/quad/summary.json" && grep -q '"max_tilt_deg"' "$WORK/quad/summary.json" \
   && grep -q "tracking " "$WORK/quad.out"; then ok; else bad "quadrotor run: $(cat "$WORK/quad.out")"; fi
"$BIN" run "$WORK/quad/scenario.yaml" --out "$WORK/quad2" -q
cmp -s "$WORK/quad/trajectory.csv" "$WORK/quad2/trajectory.csv" && ok || bad "quadrotor: resolved scenario does not repeat the run"

# Large teams (issue 18): a run folder expected above --max-output (1 GB by
# default) is refused before anything is written, naming what fits.
expect 2 "would write about 2.2 GB \(1001 logged steps x 10000 robots\), more than --max-output 1G; choose --log-every 5 \(about 434 MB\), --trajectory none" \
  run "$SRC/scenarios/swarm_1e4_on_curve.yaml" --out "$WORK/big"
[ ! -e "$WORK/big" ] && ok || bad "a refused run made its folder"
expect 2 "choose --trajectory binary \(about 1.0 GB\)" run "$SRC/scenarios/swarm_1e4_on_curve.yaml" --max-output 1.1G --out "$WORK/big"
expect 2 "--max-output '12Q': expected a size in bytes" run --max-output 12Q --out "$WORK/big"
# The default run writes 4.0 MB (estimated 4.1): under 5M it runs, under 4M it is refused.
expect 0 "wrote" run --max-output 5M --out "$WORK/est"
expect 2 "would write about 4.1 MB \(3001 logged steps x 6 robots\), more than --max-output 4M; choose --trajectory binary \(about 2.2 MB\)" run --max-output 4M --out "$WORK/est2"
# A team from a positions file (CSV with ids, NumPy .npy): the robots where the file puts them.
printf 'id,x,y,z\n4,2.6,0,-0.5\n9,-2.6,0,-0.5\n' >"$WORK/team.csv"
printf 'curve: {preset: paper}\nteam:\n  augmented_radius: 0.61\n  generate: {layout: file, path: team.csv}\nsimulation: {duration: 0.1}\n' >"$WORK/team.yaml"
expect 0 "wrote" run "$WORK/team.yaml" --out "$WORK/team"
[ "$(sed -n 2,3p "$WORK/team/trajectory.csv" | cut -d, -f2-5 | tr '\n' ' ')" = "4,2.6,0,-0.5 9,-2.6,0,-0.5 " ] && ok || bad "team file: $(head -3 "$WORK/team/trajectory.csv")"
printf 'x,y,z\n2.6,0,-inf\n' >"$WORK/team.csv"
expect 2 "team.generate.path: .*team.csv:2: column z: expected a finite number, got '-inf'" run "$WORK/team.yaml" --out "$WORK/team2"

# Lab scenarios (docs/flying.md): every file of examples/lab/ passes `check`
# (the paper's assumptions; its flight: section was checked on loading).
for f in "$SRC"/examples/lab/*.yaml; do
  expect 0 "every guarantee holds" check "$f"
done
# A flight plan whose transit passes a hovering robot is refused, naming both.
sed 's/  pads: .*/  pads: [[-1.5, -1.9], [0.5, -1.9], [-0.5, -1.9], [1.5, -1.9]]/' "$SRC/examples/lab/lab_paper4.yaml" >"$WORK/lab_bad.yaml"
expect 2 "flight: robot 0's transit to its start passes .* from robot 2 \\(over its pad\\)" check "$WORK/lab_bad.yaml"

# The spacing example: check's only caveat is the section; the run spaces the
# team evenly (gaps 1.00 x L/n, worst idle within 1% of L/(N v_c)).
expect 3 "1 caveat\(s\)" check "$SRC/examples/spacing/paper4_spaced.yaml"
expect 0 "spacing        gaps 1.00 to 1.00 x L/n" run "$SRC/examples/spacing/paper4_spaced.yaml" --out "$WORK/spaced" --trajectory none
# check names what its certificate does not cover: even spacing, robot failures.
printf 'curve: {preset: paper}\nteam:\n  augmented_radius: 0.61\n  generate: {layout: ring, count: 4, radius: 2.2, center: [0, 0, -1.0]}\nspacing: {enabled: true}\nfailures: [{id: 1, at: 10}]\n' >"$WORK/spacing_check.yaml"
expect 3 "\[warn\] spacing: even spacing is on" check "$WORK/spacing_check.yaml"
expect 3 "\[warn\] failures: 1 robot failure\(s\) in the scenario \(1 stopping in place\)" check "$WORK/spacing_check.yaml"

# The default scenario's one warning (r~ on Def. 2's boundary, README) is
# printed on stderr; --hide-warning FIELD keeps it out of the printout but in
# summary.json.
"$BIN" run --out "$WORK/warn" -q 2>"$WORK/warn.err" >/dev/null
grep -q "^warning: <default scenario>: team.augmented_radius: r~ = 0.6 = r_i + max_j r_j" "$WORK/warn.err" && ok || bad "default warning: $(cat "$WORK/warn.err")"
"$BIN" run --out "$WORK/nowarn" -q --hide-warning team.augmented_radius 2>"$WORK/nowarn.err" >/dev/null
[ ! -s "$WORK/nowarn.err" ] && ok || bad "--hide-warning: $(cat "$WORK/nowarn.err")"
grep -q '"team.augmented_radius: r~ = 0.6' "$WORK/nowarn/summary.json" && ok || bad "--hide-warning dropped the warning from summary.json"
# A prefix of another field hides nothing (whole field names only)
"$BIN" run --out "$WORK/nowarn2" -q --hide-warning team.aug 2>"$WORK/nowarn2.err" >/dev/null
grep -q "team.augmented_radius" "$WORK/nowarn2.err" && ok || bad "--hide-warning team.aug hid team.augmented_radius"

# Issue 18: one robot stuck at the centre of a circle (grad alpha1 = 0: the
# field vanishes) while two circulate: not a deadlock, and the run names it.
printf 'curve: {alpha1: "x^2 + y^2 - 4", phi: "-1"}\nteam:\n  augmented_radius: 0.6\n  robots:\n    - {id: 7, position: [0, 0, -1]}\n    - {id: 3, position: [2, 0, -1]}\n    - {id: 5, position: [-2, 0, -1]}\nsimulation: {duration: 20}\n' >"$WORK/stuck.yaml"
expect 0 "deadlock       no" run "$WORK/stuck.yaml" --out "$WORK/stuck" --trajectory none
expect 0 "not converged  1 robot \(V_i > 0.0001 at the end\)" run "$WORK/stuck.yaml" --out "$WORK/stuck" --trajectory none
expect 0 "    robot 7 at \(0, 0, -1\), V_i = 16, \|v\| = 0 m/s: stopped off Gamma with no neighbour in the way" run "$WORK/stuck.yaml" --out "$WORK/stuck" --trajectory none
/usr/bin/python3 - "$WORK/stuck/summary.json" <<'PY' && ok || bad "stuck: summary.json non_converged"
import json, sys
s = json.load(open(sys.argv[1]))
assert s["deadlock"] is False and s["converged"] is False, s
assert s["non_converged_count"] == 1, s
r = s["non_converged"][0]
assert (r["id"], r["reason"], r["V"], r["tail_V"], r["speed"], r["position"]) == (7, "critical_point", 16.0, 16.0, 0.0, [0.0, 0.0, -1.0]), r
PY

# ---- bench: the real-time factor (issue 19): simulated s per wall s at one step per 1/rate s ----
expect 0 "real time: 200 robots \(cloud, expression\) at 50 Hz: (yes|no), " bench --sizes 100 200 --seconds 0.05 -j 1 --no-roofline --csv "$WORK/bench.csv"
expect 0 "real time: 100 robots \(on_curve, preset\) at 1000 Hz: (yes|no), " bench --sizes 100 --seconds 0.05 -j 1 --rate 1000 --no-roofline
expect 0 "roofline \(1 threads\): memory: triad bandwidth [0-9.]+ GB/s" bench --sizes 100 --seconds 0.05 -j 1
expect 2 "rate" bench --sizes 100 --rate 0
# ---- bench: pass 2's vector target (issue 19): --simd auto|off|<target> ----
expect 0 "pass 2: the scalar loop \(--simd off\)" bench --sizes 100 --seconds 0.05 -j 1 --no-roofline --simd off
expect 2 "--simd: 'no-such-unit' is not a vector target of this CPU; expected auto, off or one of: " bench --sizes 100 --simd no-such-unit
# The roofline table: the bound is the smaller roof and the fraction the rate over it.
"$BIN" bench --sizes 100 --seconds 0.05 -j 1 --simd SCALAR --csv "$WORK/bench_emu.csv" > "$WORK/roof.txt" 2>&1
/usr/bin/python3 - "$WORK/roof.txt" "$WORK/bench_emu.csv" <<'PY' && ok || bad "bench: roofline table"
import csv, re, sys
text = open(sys.argv[1]).read()
assert "pass 2: vectorised across robots, SCALAR (" in text, text
m = re.search(r"compute: SCALAR per core ([0-9.e+]+) G add/mul, ([0-9.e+]+) G div,\s+([0-9.e+]+) G sqrt", text)
assert m and all(float(g) > 0 for g in m.groups()), text
rows = [l.split() for l in text.splitlines() if re.match(r"(on_curve|cloud)\s+\S+\s+100\s+[0-9.e+]+\s+[0-9]+\s+[0-9.e+]+\s+[0-9.e+]+\s+(memory|compute)\s", l)]
assert len(rows) == 4, text
for r in rows:
    rate, mem, comp, bound, frac = float(r[3]), float(r[5]), float(r[6]), r[7], float(r[8].rstrip("%"))
    assert bound == ("memory" if mem <= comp else "compute"), r
    assert abs(frac - 100 * rate / min(mem, comp)) <= 0.06 + 1e-3 * frac, r
assert all(row["simd"] == "SCALAR" for row in csv.DictReader(open(sys.argv[2])))
PY
/usr/bin/python3 - "$WORK/bench.csv" <<'PY' && ok || bad "bench.csv: real_time_factor"
import csv, sys
rows = list(csv.DictReader(open(sys.argv[1])))
assert len(rows) == 8, len(rows)  # 2 layouts x 2 sizes x 2 curves
for r in rows:
    want = float(r["robot_steps_per_s"]) / (int(r["robots"]) * 50.0)
    assert abs(float(r["real_time_factor"]) - want) <= 1e-3 * want, (r, want)
PY

# ---- bench --layouts: the square lattice (issue 19's dense case): 10 x 10 robots 1.35 m apart,
# so 2 (9 x 10) pairs and 3.6 list entries per robot (R = 1.4 and the lists' 1.75 m hold no diagonal),
# measured over the shortest run (3 steps: the robots leave the grid for the curve) ----
expect 0 "real time: 100 robots \(lattice, expression\) at 50 Hz: (yes|no), " bench --layouts lattice --sizes 100 --seconds 1e-6 -j 1 --no-roofline --csv "$WORK/bench_lattice.csv"
/usr/bin/python3 - "$WORK/bench_lattice.csv" <<'PY' && ok || bad "bench --layouts lattice: the grid's lists"
import csv, sys
rows = list(csv.DictReader(open(sys.argv[1])))
assert [r["layout"] for r in rows] == ["lattice", "lattice"] and all(r["steps"] == "3" for r in rows), rows
assert all(abs(float(r["mean_list_length"]) - 3.6) < 1e-9 for r in rows), rows
PY
expect 2 "--layouts: foo not in" bench --layouts foo
"$BIN" bench --sizes 100 --seconds 0.05 -j 1 --no-roofline > "$WORK/bench_default.txt" 2>&1
if grep -q '^lattice' "$WORK/bench_default.txt"; then bad "bench: the lattice is not a default case"; else ok; fi

finish cli
