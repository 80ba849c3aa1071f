#!/usr/bin/env bash
# `perimeter fit` as a user runs it: the example sites are fitted within the
# tolerance, the written scenarios pass `perimeter check` (exit 0) and
# `perimeter run` converges without collision; bad input gets exit 2 and a
# message naming the file and line.
# Usage: fit_cli_test.sh PERIMETER_BINARY SOURCE_DIR
set -u
BIN=$1
SRC=$2
WORK=$(mktemp -d)
trap 'rm -rf "$WORK"' EXIT
# shellcheck source=lib.sh
source "$(dirname "$0")/lib.sh"


S=$SRC/examples/sites
for site in star lshape kidney ushape; do
  expect 0 "within the tolerance 0.1 m" fit "$S/$site.csv" -o "$WORK/$site.yaml"
  [ -f "$WORK/$site.yaml" ] && ok || bad "$site: no scenario written"
  # JSON: every sample within the tolerance, computed from the fitted curve.
  "$BIN" fit --json --no-check "$S/$site.csv" -o "$WORK/$site-j.yaml" >"$WORK/$site.json"
  if /usr/bin/python3 -c 'import json,sys; j=json.load(open(sys.argv[1])); assert j["within_tolerance"] and j["max_distance"] <= 0.1 and 0 < j["rms_distance"] <= j["max_distance"]; assert (j["model"], j["harmonics"] >= 1) == ("polar", True) if sys.argv[2] != "ushape" else (j["model"] == "blobs" and j["blobs"] >= 3), j' "$WORK/$site.json" "$site"; then ok; else bad "$site: fit --json"; fi
  expect 0 "result: every guarantee holds" check "$WORK/$site.yaml"
  "$BIN" run "$WORK/$site.yaml" --out "$WORK/run-$site" --quiet --log-every 50 >/dev/null 2>&1 || bad "$site: run failed"
  if /usr/bin/python3 -c 'import json,sys; j=json.load(open(sys.argv[1])); assert j["converged"] is True and j["collisions"] == 0 and j["deadlock"] is False, j' "$WORK/run-$site/summary.json"; then ok; else bad "$site: run did not converge without collision"; fi
done
# Seeded outlines that are not star-shaped (tests/cli/fit_shapes.py: a U, an
# E, a T and a C, random sizes, rotation, position, tilt): fitted within the
# tolerance (the blob model, or polar where it serves), `perimeter check`
# passes, and what check certifies holds in the simulator: the run converges
# without collision.
for seed in 0 1 2 3; do
  kind=$(/usr/bin/python3 "$SRC/tests/cli/fit_shapes.py" "$seed" "$WORK/shape$seed.csv")
  expect 0 "check +every guarantee holds" fit "$WORK/shape$seed.csv" -o "$WORK/shape$seed.yaml"
  "$BIN" run "$WORK/shape$seed.yaml" --out "$WORK/run-shape$seed" --quiet --log-every 100 >/dev/null 2>&1 || bad "shape $seed ($kind): run failed"
  if /usr/bin/python3 -c 'import json,sys; j=json.load(open(sys.argv[1])); assert j["converged"] is True and j["collisions"] == 0 and j["deadlock"] is False, j' "$WORK/run-shape$seed/summary.json"; then ok; else bad "shape $seed ($kind): run did not converge without collision"; fi
done
# lshape.csv is shuffled: reported as such.
expect 0 "rows not in order: ordered by a nearest-neighbour tour" fit "$S/lshape.csv" -o "$WORK/l2.yaml" --no-check
# A smaller team on request.
expect 0 "3 robot\(s\)" fit "$S/star.csv" -o "$WORK/s3.yaml" --robots 3 --no-check
grep -c "position:" "$WORK/s3.yaml" | grep -qx 3 && ok || bad "--robots 3: not 3 robots in the file"

# The team's parameters on request (issue 18): written into the scenario as given.
expect 0 "wrote" fit "$S/star.csv" -o "$WORK/tp.yaml" --no-check --augmented-radius 0.5 --epsilon 0.05 \
  --radius 0.2 --sensing-radius 1.3 --v-max 0.3 --saturation scaled
for want in "augmented_radius: 0.5" "epsilon: 0.05" "defaults: {radius: 0.2, sensing_radius: 1.3}" "v_max: 0.3" \
  "saturation: scaled"; do
  grep -qF "$want" "$WORK/tp.yaml" && ok || bad "team parameters: '$want' not in the written scenario"
done
expect 0 "result: every guarantee holds" check "$WORK/tp.yaml"
# The team's starts from a file: written exactly (shortest round-trip form),
# the duration from the farthest start; they must be Assumption 1 (i) apart.
printf 'x,y,z\n4.123456789012,0.5,1.25\n-4,0.5,1.25\n0.1,4.5,1.5\n' >"$WORK/starts.csv"
expect 0 "3 robot\(s\) at the starts of .*starts.csv" fit "$S/star.csv" -o "$WORK/st.yaml" --starts "$WORK/starts.csv"
grep -qF "position: [4.123456789012, 0.5, 1.25]" "$WORK/st.yaml" && ok || bad "--starts: the first start not written exactly"
[ "$(grep -c "position:" "$WORK/st.yaml")" = 3 ] && ok || bad "--starts: not 3 robots in the file"
"$BIN" run "$WORK/st.yaml" --out "$WORK/run-st" --quiet --log-every 50 >/dev/null 2>&1 || bad "--starts: run failed"
if /usr/bin/python3 -c 'import json,sys; j=json.load(open(sys.argv[1])); assert j["converged"] is True and j["collisions"] == 0, j' "$WORK/run-st/summary.json"; then ok; else bad "--starts: the run did not converge without collision"; fi
printf 'x,y,z\n4,0,1\n4.5,0,1\n' >"$WORK/close.csv"
expect 2 "close.csv: starts 0 and 1 are 0.5 m apart \(Assumption 1 \(i\) needs more than 2 r~ \+ eps = 1.3 m\)" \
  fit "$S/star.csv" -o "$WORK/x.yaml" --starts "$WORK/close.csv"
expect 2 "starts.csv: --robots 4 but the starts file has 3 positions" fit "$S/star.csv" -o "$WORK/x.yaml" \
  --starts "$WORK/starts.csv" --robots 4
/usr/bin/python3 -c 'import math; print("x,y,z"); [print("%.6f,%.6f,1" % (6 * math.cos(k / 40 * 2 * math.pi), 6 * math.sin(k / 40 * 2 * math.pi))) for k in range(40)]' >"$WORK/many.csv"
expect 2 "many.csv: 40 starts, but at most floor\(L / \(2 r~ \+ eps\)\) = [0-9]+ robots fit on Gamma" \
  fit "$S/star.csv" -o "$WORK/x.yaml" --starts "$WORK/many.csv"
expect 2 "cannot open" fit "$S/star.csv" -o "$WORK/x.yaml" --starts "$WORK/none.csv"
out=$("$BIN" fit "$S/star.csv" -o "$WORK/x.yaml" --v-max nan 2>&1); c=$?
[ "$c" -eq 2 ] && grep -q -- "--v-max: expected a number > 0, got 'nan'" <<<"$out" && ok || bad "--v-max nan: exit $c: $out"
expect 2 "--augmented-radius: expected a number > 0, got '0'" fit "$S/star.csv" -o "$WORK/x.yaml" --augmented-radius 0
expect 2 "--tolerance: expected a number > 0, got 'inf'" fit "$S/star.csv" -o "$WORK/x.yaml" --tolerance inf
expect 2 "--saturation: expected clip, scaled or normalize, got 'soft'" fit "$S/star.csv" -o "$WORK/x.yaml" --saturation soft
# The defaults in their shortest exact form (0.6, not 0.59999999999999998).
grep -qF "augmented_radius: 0.6" "$WORK/s3.yaml" && grep -qF "sensing_radius: 1.4}" "$WORK/s3.yaml" && ok || bad "defaults not in shortest form"


# Bad input: exit 2, the file and line named.
expect 2 "cannot open" fit "$WORK/nope.csv" -o "$WORK/x.yaml"
# --name is a folder name under runs/: refused before any fitting, naming the option.
expect 2 "--name: must not contain a path separator" fit "$S/star.csv" -o "$WORK/x.yaml" --name "../escaped"
expect 2 "--name: must not contain '..'" fit "$S/star.csv" -o "$WORK/x.yaml" --name ".."
printf 'x,y,z\n0,0,0\n1,abc,0\n' >"$WORK/bad.csv"
expect 2 "bad.csv:3: field y: expected a number, got 'abc'" fit "$WORK/bad.csv" -o "$WORK/x.yaml"
# (the message quotes the field, so it is checked by hand rather than by expect's NaN guard)
printf 'x,y,z\n0,0,0\n1,nan,0\n' >"$WORK/nf.csv"
out=$("$BIN" fit "$WORK/nf.csv" -o "$WORK/x.yaml" 2>&1); c=$?
[ "$c" -eq 2 ] && grep -q "nf.csv:3: field y: expected a finite number, got 'nan'" <<<"$out" && ok || bad "NaN field: exit $c: $out"
printf 'x,y,z\n0,0,0\n1,1,inf\n' >"$WORK/inf.csv"
expect 2 "inf.csv:3: field z: expected a finite number" fit "$WORK/inf.csv" -o "$WORK/x.yaml"
printf 'x,y,z\n0,0,0\n1,2\n' >"$WORK/short.csv"
expect 2 "short.csv:3: expected 3 fields" fit "$WORK/short.csv" -o "$WORK/x.yaml"
printf 'x,y,z\n0,0,0\n1,0,0\n1,1,0\n0,1,0\n' >"$WORK/few.csv"
expect 2 "4 sample\(s\); at least 6" fit "$WORK/few.csv" -o "$WORK/x.yaml"
/usr/bin/python3 - "$WORK" <<'EOF'
import math, sys
w = sys.argv[1]
def save(name, pts):
    with open(f"{w}/{name}", "w") as f:
        f.write("x,y,z\n")
        for p in pts:
            f.write("%.6f,%.6f,%.6f\n" % p)
circle = [(3 * math.cos(2 * math.pi * i / 30), 3 * math.sin(2 * math.pi * i / 30), 1.0) for i in range(30)]
save("dup.csv", circle[:10] + [circle[3]] + circle[10:])
save("line.csv", [(i, 2 * i, 0.0) for i in range(10)])
save("open.csv", [(3 * math.cos(math.pi * i / 20), 3 * math.sin(math.pi * i / 20), 0.0) for i in range(21)])
c = [(5 * math.cos(t), 5 * math.sin(t), 0.0) for t in [5 / 3 * math.pi * i / 60 for i in range(61)]]
c += [(4 * math.cos(5 / 3 * math.pi), 4 * math.sin(5 / 3 * math.pi), 0.0)]
c += [(3 * math.cos(t), 3 * math.sin(t), 0.0) for t in [5 / 3 * math.pi * i / 60 for i in range(60, -1, -1)]]
c += [(4.0, 0.0, 0.0)]
save("cshape.csv", c)
# A U whose walls are 0.1 m thick: no Gaussian width the fit may use fits inside them.
u = [(0, 0), (10, 0), (10, 10), (9.9, 10), (9.9, 0.1), (0.1, 0.1), (0.1, 10), (0, 10)]
save("thinu.csv", [(u[k][0] + (u[(k + 1) % 8][0] - u[k][0]) * j / 10, u[k][1] + (u[(k + 1) % 8][1] - u[k][1]) * j / 10, 0.0)
                   for k in range(8) for j in range(10)])
EOF
expect 2 "dup.csv:12: the same point as line 5" fit "$WORK/dup.csv" -o "$WORK/x.yaml"
expect 2 "line.csv: the 10 samples lie on one line" fit "$WORK/line.csv" -o "$WORK/x.yaml"
expect 2 "open.csv: the samples do not close: lines [0-9]+ and [0-9]+ are neighbours" fit "$WORK/open.csv" -o "$WORK/x.yaml"
expect 2 "cshape.csv: the samples are not star-shaped" fit "$WORK/cshape.csv" -o "$WORK/x.yaml" --model polar
expect 2 "--model" fit "$WORK/cshape.csv" -o "$WORK/x.yaml" --model spline
expect 2 "thinu.csv: the samples are not star-shaped, and no sum of Gaussians" fit "$WORK/thinu.csv" -o "$WORK/x.yaml"
expect 2 "tolerance" fit "$S/star.csv" --tolerance -1 -o "$WORK/x.yaml"
[ -e "$WORK/x.yaml" ] && bad "a scenario was written for bad input" || ok
# Not within the tolerance with too few harmonics: exit 1, nothing written.
expect 1 "NOT within the tolerance" fit "$S/star.csv" --harmonics 2 --tolerance 0.01 -o "$WORK/k2.yaml"
[ -e "$WORK/k2.yaml" ] && bad "a scenario was written for a fit outside the tolerance" || ok

finish fit_cli_test
