#!/usr/bin/env bash
# The scenario's `sensing:` section through the CLI (docs/sensing.md): bad
# values exit 2 naming the file, line and field; a default scenario writes no
# sensing section; a sensing run writes it back, reads back to the same run,
# gives the same bytes on 1 and 2 threads, and `run` and `check` say that the
# guarantees assume exact detection. Usage: sensing_cli_test.sh PERIMETER_BINARY
set -u
BIN=$1
WORK=$(mktemp -d)
trap 'rm -rf "$WORK"' EXIT
# shellcheck source=lib.sh
source "$(dirname "$0")/lib.sh"

base() {
  cat <<'YAML'
curve: {preset: paper}
team:
  augmented_radius: 0.6
  defaults: {radius: 0.3, sensing_radius: 1.4}
  generate: {layout: ring, count: 8, radius: 2.2, center: [0, 0, -1.0], phase: 0.3}
simulation: {dt: 0.02, duration: 2}
YAML
}

# ---- bad values: exit 2, file:line:col and the field named ----
bad_case() {  # NAME SENSING_LINE PATTERN
  { base; echo "$2"; } >"$WORK/$1.yaml"
  expect 2 "$WORK/$1.yaml:7:[0-9]+: $3" run "$WORK/$1.yaml" --out "$WORK/$1" -q
}
bad_case noise_negative "sensing: {noise: -0.1}" "sensing.noise: expected a finite std dev >= 0"
# .nan: the message quotes it, so expect()'s no-NaN rule does not apply.
{ base; echo "sensing: {noise: .nan}"; } >"$WORK/noise_nan.yaml"
out=$("$BIN" run "$WORK/noise_nan.yaml" --out "$WORK/noise_nan" -q 2>&1); c=$?
if [ "$c" -eq 2 ] && grep -Eq "noise_nan.yaml:7:[0-9]+: sensing.noise: expected a finite number" <<<"$out"; then ok; else bad "noise .nan: exit $c: $out"; fi
bad_case noise_text "sensing: {noise: '0.1'}" "sensing.noise: expected a number"
bad_case dropout_big "sensing: {dropout: 1.5}" "sensing.dropout: expected a probability from 0 to 1"
bad_case dropout_negative "sensing: {dropout: -0.5}" "sensing.dropout: expected a probability from 0 to 1"
bad_case delay_negative "sensing: {delay: -0.02}" "sensing.delay: expected a finite delay >= 0"
bad_case delay_inf "sensing: {delay: .inf}" "sensing.delay: expected a finite number"
bad_case delay_long "sensing: {delay: 1000}" "sensing.delay: expected at most 10000 control periods"
bad_case rate_zero "sensing: {rate: 0}" "sensing.rate: expected a rate > 0"
bad_case rate_negative "sensing: {rate: -25}" "sensing.rate: expected a rate > 0"
bad_case seed_negative "sensing: {seed: -1}" "sensing.seed: expected an integer >= 0"
bad_case seed_float "sensing: {seed: 1.5}" "sensing.seed: expected an integer"
bad_case model_unknown "sensing: {model: lidar}" "sensing.model: unknown model 'lidar' \(expected gaussian\)"
bad_case unknown_key "sensing: {noise: 0.1, latency: 0.1}" "sensing.*latency"
bad_case not_a_map "sensing: 0.1" "sensing"

# ---- a default scenario: no sensing section written, no warning ----
{ base; } >"$WORK/plain.yaml"
expect 0 "perimeter run: plain" run "$WORK/plain.yaml" --out "$WORK/plain"
if grep -q "sensing:" "$WORK/plain/scenario.yaml"; then bad "default scenario.yaml has a sensing section"; else ok; fi
{ base; echo "sensing: {seed: 7}"; } >"$WORK/seed_only.yaml"
"$BIN" run "$WORK/seed_only.yaml" --out "$WORK/seed_only" -q 2>"$WORK/seed_only.err"
if cmp -s "$WORK/plain/trajectory.csv" "$WORK/seed_only/trajectory.csv" && ! grep -q "sensing:" "$WORK/seed_only/scenario.yaml" \
   && ! grep -q "exact detection" "$WORK/seed_only.err"; then ok; else bad "sensing: {seed} alone changed the run"; fi

# ---- a sensing run ----
{ base; echo "sensing: {noise: 0.02, dropout: 0.1, delay: 0.04, rate: 25, seed: 3}"; } >"$WORK/noisy.yaml"
expect 0 "sensing: noise 0.02 m, dropout 0.1, delay 0.04 s, rate 25 Hz, model gaussian, seed 3: the paper's guarantees .* assume exact detection" \
  run "$WORK/noisy.yaml" --out "$WORK/n1" --threads 1
"$BIN" run "$WORK/noisy.yaml" --out "$WORK/n2" --threads 2 -q 2>/dev/null
for f in trajectory.csv metrics.csv scenario.yaml; do
  if cmp -s "$WORK/n1/$f" "$WORK/n2/$f"; then ok; else bad "$f differs between 1 and 2 threads"; fi
done
if cmp -s "$WORK/n1/trajectory.csv" "$WORK/plain/trajectory.csv"; then bad "sensing changed nothing"; else ok; fi
if grep -A7 "^sensing:" "$WORK/n1/scenario.yaml" | grep -q "rate: 25"; then ok; else bad "scenario.yaml lacks the sensing section"; fi
# The written scenario reads back to the same run.
"$BIN" run "$WORK/n1/scenario.yaml" --out "$WORK/n3" -q 2>/dev/null
for f in trajectory.csv scenario.yaml; do
  if cmp -s "$WORK/n1/$f" "$WORK/n3/$f"; then ok; else bad "$f differs after reading scenario.yaml back"; fi
done
# check: the certificate assumes exact sensing.
# (this short 8-robot scenario fails other checks: only the caveat is looked at here)
"$BIN" check "$WORK/noisy.yaml" >"$WORK/noisy_check.txt" 2>&1
if grep -q "\[warn\] sensing: this certificate assumes exact sensing .*(noise 0.02 m, dropout 0.1, delay 0.04 s, rate 25 Hz" "$WORK/noisy_check.txt"; then ok; else bad "check has no sensing caveat"; cat "$WORK/noisy_check.txt"; fi
"$BIN" check "$WORK/plain.yaml" >"$WORK/plain_check.txt" 2>&1
if grep -q "assumes exact sensing" "$WORK/plain_check.txt"; then bad "check warns about sensing for a default scenario"; else ok; fi

# ---- the quadrotor model: the layer on top of the mocap estimates ----
cat >"$WORK/quad.yaml" <<'YAML'
curve: {preset: paper}
team:
  augmented_radius: 0.6
  defaults: {radius: 0.3, sensing_radius: 1.4}
  generate: {layout: ring, count: 4, radius: 2.2, center: [0, 0, -1.0], phase: 0.3}
simulation: {model: quadrotor, dt: 0.02, duration: 0.4}
sensing: {dropout: 1, delay: 0.06}
YAML
expect 0 "perimeter run: quad \(4 robots, quadrotor" run "$WORK/quad.yaml" --out "$WORK/quad1" --threads 1
"$BIN" run "$WORK/quad.yaml" --out "$WORK/quad2" --threads 2 -q 2>/dev/null
if cmp -s "$WORK/quad1/trajectory.csv" "$WORK/quad2/trajectory.csv"; then ok; else bad "quadrotor sensing run differs between 1 and 2 threads"; fi

finish sensing_cli_test
