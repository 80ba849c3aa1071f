#!/usr/bin/env bash
# Issue 14's reproducers as a user runs them: each gives exit 2 with a
# message naming the field (and the numbers), or runs correctly; none
# crashes, hangs, writes outside its folder or presents an overflow as a
# result. Limits: docs/limits.md. Usage: robustness_cli_test.sh PERIMETER_BINARY SOURCE_DIR
set -u
BIN=$(cd "$(dirname "$1")" && pwd)/$(basename "$1")  # absolute: some cases run in another folder
SRC=$2
WORK=$(mktemp -d)
trap 'rm -rf "$WORK"' EXIT
# shellcheck source=lib.sh
source "$(dirname "$0")/lib.sh"

# timed SECONDS CODE PATTERN ARGS...: as expect(), within SECONDS (a refusal
# that comes after minutes of work is the bug).
timed() {
  local secs=$1
  shift
  local t0=$SECONDS
  expect "$@"
  if [ $((SECONDS - t0)) -gt "$secs" ]; then bad "$*: took $((SECONDS - t0)) s, expected at most $secs s"; fi
}

team() {
  cat <<'YAML'
team:
  augmented_radius: 0.6
  defaults: {radius: 0.3, sensing_radius: 1.4}
YAML
}

# ---- 1. robots far out (boundary cells of the engine's grid): ran into a segfault ----
{ echo "curve: {preset: paper}"; team; cat <<'YAML'
  robots:
    - {id: 0, position: [0, 0, -1e7]}
    - {id: 1, position: [2.2, 0, -1]}
simulation: {dt: 0.02, duration: 0.1}
YAML
} >"$WORK/far.yaml"
expect 0 "perimeter run: far \(2 robots" run "$WORK/far.yaml" --out "$WORK/far"
{ echo "curve: {preset: paper}"; team; cat <<'YAML'
  robots:
    - {id: 0, position: [0, 3e6, -1]}
    - {id: 1, position: [0, -3e6, 2e6]}
    - {id: 2, position: [2.2, 0, -1]}
    - {id: 3, position: [-2.2, 0, -1]}
simulation: {dt: 0.02, duration: 0.1}
YAML
} >"$WORK/far_yz.yaml"
expect 0 "perimeter run: far_yz \(4 robots" run "$WORK/far_yz.yaml" --out "$WORK/far_yz"
# A huge dt throws the robots ~2.5e7 m in one step.
{ echo "curve: {preset: paper}"; team; cat <<'YAML'
  robots:
    - {id: 0, position: [2.2, 0, -1]}
    - {id: 1, position: [-2.2, 0, -1]}
    - {id: 2, position: [0, 2.2, -1]}
simulation: {dt: 1e8, duration: 3e8}
YAML
} >"$WORK/huge_dt.yaml"
expect 0 "perimeter run: huge_dt \(3 robots, kinematic, 3 steps of 1e\+08 s\)" run "$WORK/huge_dt.yaml" --out "$WORK/huge_dt"

# ---- 2. overflow is an error naming what overflowed, never a result ----
{ printf 'curve: {alpha1: "x", phi: "1e154"}\n'; team; cat <<'YAML'
  robots:
    - {id: 0, position: [2.2, 0, -1]}
    - {id: 1, position: [-2.2, 0, -1]}
    - {id: 2, position: [0, 2.2, -1]}
simulation: {dt: 0.02, duration: 1}
YAML
} >"$WORK/overflow.yaml"
expect 2 "overflow.yaml: curve: W = sum of V_i \(eq. 6\) overflows at the start of robot 1" run "$WORK/overflow.yaml" --out "$WORK/ov" -q
[ ! -e "$WORK/ov/summary.json" ] && ok || bad "overflow: a summary.json was written"
sed 's/phi: "1e154"/phi: "1e200"/' "$WORK/overflow.yaml" >"$WORK/overflow_v.yaml"
expect 2 "curve: V = alpha1\^2 \+ alpha2\^2 \(Lemma 1\) overflows at the start of robot 0" run "$WORK/overflow_v.yaml" --out "$WORK/ov2" -q

# ... and during the run: one step of dt = 1e160 s at v_max = 0.2 m/s takes
# robot 0 from x = 10 to about -2e159, where V = alpha1^2 + alpha2^2 = x^2 +
# z^2 ~ 4e318 overflows (the commands and positions stay finite).
{ printf 'curve: {alpha1: "x", phi: "0"}\n'; team; cat <<'YAML'
  robots:
    - {id: 0, position: [10, 0, 0]}
simulation: {dt: 1e160, duration: 2e160}
YAML
} >"$WORK/overflow_run.yaml"
expect 2 "curve: V = alpha1\^2 \+ alpha2\^2 \(Lemma 1\) overflows at robot 0 \(position -?[0-9.e+]+, [-0-9.e+]+, [-0-9.e+]+\) at t = 1e\+160 s" run "$WORK/overflow_run.yaml" --out "$WORK/ovr"
[ ! -e "$WORK/ovr/summary.json" ] && ok || bad "overflow during the run: a summary.json was written"

# ---- 3. sigma so small that Gamma lies at z = inf ----
{ printf 'curve: {alpha1: "x^2 + y^2 - 4", phi: "1", sigma: 1e-300}\n'; team; cat <<'YAML'
  robots:
    - {id: 0, position: [2.2, 0, -1]}
YAML
} >"$WORK/sigma.yaml"
expect 2 "sigma.yaml:1:[0-9]+: curve.sigma: \|sigma\| = 1e-300 is outside \[1e-06, 1000000\]" run "$WORK/sigma.yaml" --out "$WORK/sg" -q
sed 's/sigma: 1e-300/sigma: 1e300/' "$WORK/sigma.yaml" >"$WORK/sigma_big.yaml"
expect 2 "curve.sigma: \|sigma\| = 1e\+300 is outside" run "$WORK/sigma_big.yaml" --out "$WORK/sg2" -q
sed 's/sigma: 1e-300/scale: 1e-300/' "$WORK/sigma.yaml" >"$WORK/scale.yaml"
expect 2 "curve.scale: expected a number from 1e-06 to 1000000, got 1e-300" run "$WORK/scale.yaml" --out "$WORK/sc" -q

# ---- 4. limits checked up front, against the right numbers ----
# The quadrotor's dt is 1 / control_rate = 1e-6 s: 1e12 steps, not the
# default dt's 5e7.
{ echo "curve: {preset: paper}"; team; cat <<'YAML'
  robots:
    - {id: 0, position: [2.2, 0, -1]}
simulation: {model: quadrotor, duration: 1e6}
pipeline: {physics_rate: 1000000, control_rate: 1000000, radio_rate: 1000000}
YAML
} >"$WORK/quad_steps.yaml"
timed 10 2 "simulation: duration / dt = 1000000 s / 1e-06 s = 1e\+12 steps; expected at most 100000000" run "$WORK/quad_steps.yaml" --out "$WORK/qs" -q
# 20000 s at 50 Hz is 10^6 steps, but 2e10 ticks of the 1 MHz physics.
sed 's/duration: 1e6/duration: 20000/; s/^pipeline: .*/pipeline: {physics_rate: 1000000}/' "$WORK/quad_steps.yaml" >"$WORK/quad_ticks.yaml"
timed 10 2 "simulation: duration \* pipeline.physics_rate = 20000 s \* 1000000 Hz = 20000000000 physics ticks; expected at most 10000000000" run "$WORK/quad_ticks.yaml" --out "$WORK/qt" -q
# Eight blocks of 10^7: refused from the counts, before any is expanded.
{ echo "curve: {preset: paper}"; team; echo "  generate:"
  for k in 0 1 2 3 4 5 6 7; do echo "    - {layout: ring, count: 10000000, radius: 1e7, center: [0, 0, $k]}"; done
} >"$WORK/eight.yaml"
timed 10 2 "eight.yaml:[0-9]+:[0-9]+: team: 10000000 \+ 10000000 \+ 10000000 \+ 10000000 \+ 10000000 \+ 10000000 \+ 10000000 \+ 10000000 = 80000000 robots; expected at most 10000000" run "$WORK/eight.yaml" --out "$WORK/e8" -q
{ echo "curve: {preset: paper}"; team; cat <<'YAML'
  robots:
    - {id: 0, position: [2.2, 0, -1]}
  generate: {layout: ring, count: 10000000, radius: 1e7}
YAML
} >"$WORK/listed.yaml"
timed 10 2 "team: 1 listed \+ 10000000 = 10000001 robots; expected at most 10000000" run "$WORK/listed.yaml" --out "$WORK/l" -q
# An impossible random placement: refused at once with the packing bound.
# Hand value (Groemer): 2 pi 10^2 / (sqrt(3) 1.3^2) + pi 10 / 1.3 + 1 = 214.67 + 24.17 + 1 = 239.8.
{ echo "curve: {preset: paper}"; team; cat <<'YAML'
  generate: {layout: random, count: 1000000, radius: 10, min_separation: 1.3, center: [0, 0, -1]}
YAML
} >"$WORK/random.yaml"
timed 5 2 "team.generate.count: 1000000 robots at separation >= 1.3 m cannot fit in a disc of radius 10 m: at most 239 \(Groemer's packing bound\)" run "$WORK/random.yaml" --out "$WORK/r" -q
# ... and in 3D (volume): 6 (10 + 0.65)^2 (2 + 1.3) / 1.3^3 = 2245.77 / 2.197 = 1022.2.
sed 's/center: \[0, 0, -1\]/z_range: [-2, 0]/' "$WORK/random.yaml" >"$WORK/random3.yaml"
timed 5 2 "cannot fit in a disc of radius 10 m and height 2 m: at most 1022 \(volume bound\)" run "$WORK/random3.yaml" --out "$WORK/r3" -q
# Below the bound the sampler still runs (random sequential placement fills
# about half of the bound: 100 of 239 fit).
sed 's/count: 1000000/count: 100/' "$WORK/random.yaml" >"$WORK/random_ok.yaml"
expect 0 "perimeter run: random_ok \(100 robots" run "$WORK/random_ok.yaml" --out "$WORK/rok"

# ---- 5. names that would leave runs/ ----
mkdir -p "$WORK/cwd/a/b"
for args in 'escape|"../../escaped/x"|name: must not contain a path separator' \
            'dotdot|".."|name: must not contain .\.\.. or be .\..' \
            'nul|"a\0b"|name: must not contain control characters \(found byte 0x00\)' \
            'newline|"a\nb"|name: must not contain control characters \(found byte 0x0a\)' \
            'backslash|"a\\b"|name: must not contain a path separator'; do
  IFS='|' read -r label name pattern <<<"$args"
  { printf 'name: %s\ncurve: {preset: paper}\n' "$name"; team; printf '  robots:\n    - {id: 0, position: [2.2, 0, -1]}\nsimulation: {duration: 0.1}\n'; } >"$WORK/$label.yaml"
  out=$(cd "$WORK/cwd/a/b" && "$BIN" run "$WORK/$label.yaml" -q 2>&1); code=$?
  if [ "$code" -eq 2 ] && grep -Eq -- "$label.yaml:1:[0-9]+: $pattern" <<<"$out"; then ok; else bad "name $label: exit $code: $out"; fi
done
[ ! -e "$WORK/cwd/escaped" ] && [ ! -e "$WORK/cwd/a/b/runs" ] && ok || bad "a bad name left a folder: $(find "$WORK/cwd")"
# A name of raw bytes that are not UTF-8 (found by the scenario fuzz target:
# the run finished, then summary.json could not be written): refused first.
{ printf 'name: a\xffb\ncurve: {preset: paper}\n'; team; printf '  robots:\n    - {id: 0, position: [2.2, 0, -1]}\nsimulation: {duration: 0.1}\n'; } >"$WORK/utf8.yaml"
expect 2 "utf8.yaml:1:[0-9]+: name: is not valid UTF-8 \(byte 0xff at offset 1\)" run "$WORK/utf8.yaml" -q --out "$WORK/u8"
# A file whose path is not UTF-8 (the name given): the JSON reports name it
# with U+FFFD for the bytes, and are valid JSON.
P8="$WORK/path$(printf '\xff').yaml"
{ printf 'name: path8\ncurve: {preset: paper}\n'; team; printf '  robots:\n    - {id: 0, position: [2.2, 0, -1]}\nsimulation: {duration: 0.1}\n'; } >"$P8"
out=$("$BIN" check --json "$P8" 2>/dev/null); code=$?
if [ "$code" -le 1 ] && /usr/bin/python3 -c 'import json,sys; j=json.loads(sys.stdin.read()); assert "\ufffd" in j["scenario"], j["scenario"]' <<<"$out"; then ok; else bad "check --json on a non-UTF-8 path: exit $code"; fi

# ---- 6. damaged trajectories: exit 2, no undefined cast ----
{ echo "curve: {preset: paper}"; team; cat <<'YAML'
  robots:
    - {id: 0, position: [2.2, 0, -1]}
    - {id: 1, position: [-2.2, 0, -1]}
simulation: {duration: 0.2}
YAML
} >"$WORK/small.yaml"
expect 0 "wrote" run "$WORK/small.yaml" --out "$WORK/csv"
expect 0 "wrote" run "$WORK/small.yaml" --out "$WORK/bin" --trajectory binary
traj_bad() {  # traj_bad LABEL AWK_PROGRAM PATTERN: trajectory.csv edited by awk, then export
  local label=$1 prog=$2 pattern=$3
  cp -r "$WORK/csv" "$WORK/t_$label"
  awk -F, -v OFS=, "$prog" "$WORK/csv/trajectory.csv" >"$WORK/t_$label/trajectory.csv"
  expect 2 "$pattern" export "$WORK/t_$label" --mcap "$WORK/t_$label.mcap"
}
traj_bad id_huge 'NR == 3 { $2 = "1e300" } { print }' "trajectory.csv:3: id: expected an integer from 0 to 2147483647, got '1e300'"
traj_bad id_half 'NR == 3 { $2 = "0.5" } { print }' "trajectory.csv:3: id: expected an integer from 0 to 2147483647, got '0.5'"
traj_bad id_negative 'NR == 2 { $2 = "-1" } { print }' "trajectory.csv:2: id: expected an integer"
traj_bad x_huge 'NR == 4 { $3 = "1e308" } { print }' "trajectory.csv:4: x = 1e\+308 m, expected \|x\| <= 1e12 m"
traj_bad z_huge 'NR == 2 { $5 = "-1e308" } { print }' "trajectory.csv:2: z = -1e\+308 m, expected \|z\| <= 1e12 m"
# trajectory.bin: frame 0's x of robot 0 (the doubles start after the header, t and step).
cp -r "$WORK/bin" "$WORK/b_huge"
/usr/bin/python3 - "$WORK/b_huge/trajectory.bin" <<'EOF'
import struct, sys
p = sys.argv[1]
b = bytearray(open(p, "rb").read())
header = struct.unpack_from("<I", b, 12)[0]
struct.pack_into("<d", b, header + 16, 1e308)
open(p, "wb").write(b)
EOF
expect 2 "trajectory.bin: frame 0, robot 0: x = 1e\+308 m, expected \|x\| <= 1e12 m" export "$WORK/b_huge" --mcap "$WORK/b_huge.mcap"

# ---- 7. deep YAML nesting: a message, not a crash ----
/usr/bin/python3 -c 'import sys; n = 100000; sys.stdout.write("curve: " + "[" * n + "]" * n + "\n")' >"$WORK/deep.yaml"
timed 10 2 "deep.yaml:[0-9]+:[0-9]+: not valid YAML: nesting too deep" run "$WORK/deep.yaml" -q
/usr/bin/python3 -c 'import sys; n = 100000; sys.stdout.write("curve: " + "{a: " * n + "1" + "}" * n + "\n")' >"$WORK/deep_map.yaml"
timed 10 2 "not valid YAML: nesting too deep" run "$WORK/deep_map.yaml" -q

finish robustness_cli
