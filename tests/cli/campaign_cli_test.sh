#!/usr/bin/env bash
# `perimeter campaign` as a user runs it: the smoke campaign runs and writes
# its folder, the same bytes on 1 and 2 threads, reproducers that `run` and
# `check` read back, and bad campaign files get exit 2 naming file, line, field.
# Usage: campaign_cli_test.sh PERIMETER_BINARY SOURCE_DIR
set -u
BIN=$1
SRC=$2
WORK=$(mktemp -d)
trap 'rm -rf "$WORK"' EXIT
# shellcheck source=lib.sh
source "$(dirname "$0")/lib.sh"

expect 0 "Monte-Carlo" campaign --help
expect 0 "collisions among accepted .*95% CI" campaign "$SRC/campaigns/smoke.yaml" -n 6 -j 1 --out "$WORK/a"
expect 0 "wrote $WORK/b/" campaign "$SRC/campaigns/smoke.yaml" -n 6 -j 2 --out "$WORK/b"
for f in campaign.csv summary.json summary.txt; do
  if cmp -s "$WORK/a/$f" "$WORK/b/$f"; then ok; else bad "$f differs between 1 and 2 threads"; fi
done
rows=$(($(wc -l <"$WORK/a/campaign.csv") - 1))
if [ "$rows" -eq 6 ]; then ok; else bad "campaign.csv has $rows rows, expected 6"; fi
if /usr/bin/python3 -c 'import json,sys; j=json.load(open(sys.argv[1])); assert j["scenarios"] == 6 and sum(j["verdicts"].values()) + j["errors"] == 6, j' "$WORK/a/summary.json"; then ok; else bad "summary.json"; fi
# --seed gives another campaign.
"$BIN" campaign "$SRC/campaigns/smoke.yaml" -n 6 --seed 99 -q --out "$WORK/c"
if cmp -s "$WORK/a/campaign.csv" "$WORK/c/campaign.csv"; then bad "--seed 99 gave the same table"; else ok; fi

# --scenario-files: each generated scenario is a file `run` and `check` read.
expect 0 "wrote $WORK/s/" campaign "$SRC/campaigns/smoke.yaml" -n 3 --scenario-files --out "$WORK/s" -j 2 --seed 5
n=$(ls "$WORK"/s/scenarios/*.yaml | wc -l)
if [ "$n" -eq 3 ]; then ok; else bad "--scenario-files wrote $n files, expected 3"; fi
expect 0 "converged " run "$WORK/s/scenarios/00001.yaml" --out "$WORK/r" --trajectory none
"$BIN" check "$WORK/s/scenarios/00001.yaml" >/dev/null 2>&1; c=$?
if [ "$c" -ne 2 ] && [ "$c" -le 3 ]; then ok; else bad "check on a generated scenario: exit $c"; fi
# Every row that check accepted and that failed names a reproducer file that
# `perimeter run` runs to the same failure (none, when check accepts no failure).
/usr/bin/python3 - "$WORK/a" >"$WORK/repros.txt" <<'PY' || bad "campaign.csv: reproducer column"
import csv, os, sys
d = sys.argv[1]
for r in csv.DictReader(open(os.path.join(d, "campaign.csv"))):
    acc = r["verdict"] in ("holds", "caveats")
    failed = r["collisions"] not in ("", "0") or r["converged"] == "0"
    assert bool(r["reproducer"]) == (acc and failed), r
    if r["reproducer"]:
        assert os.path.exists(os.path.join(d, r["reproducer"])), r
        print(os.path.join(d, r["reproducer"]), r["failure"])
PY
while read -r f kind; do
  if [ "$kind" = collision ]; then expect 0 "collisions: [1-9]" run "$f" --out "$WORK/rr" --trajectory none
  else expect 0 "converged      no" run "$f" --out "$WORK/rr" --trajectory none; fi
done <"$WORK/repros.txt"

# Bad campaign files: exit 2, file:line:col, field.
printf 'families: [{kind: ellipse}]\nteem: 1\n' >"$WORK/k.yaml"
expect 2 "k.yaml:2:1: teem: unknown key 'teem'" campaign "$WORK/k.yaml" --out "$WORK/x"
printf 'families:\n  - {kind: ellipse, a: [6, 3]}\n' >"$WORK/r.yaml"
expect 2 "r.yaml:2:[0-9]+: families\[0\].a: impossible range \[6, 3\]" campaign "$WORK/r.yaml" --out "$WORK/x"
printf 'families: [{kind: ellipse}]\ncontrol: {v_max: fast}\n' >"$WORK/t.yaml"
expect 2 "t.yaml:2:[0-9]+: control.v_max: expected a number, got 'fast'" campaign "$WORK/t.yaml" --out "$WORK/x"
printf 'families: [{kind: cassini, waist: [-1, 0.5]}]\n' >"$WORK/w.yaml"
expect 2 "w.yaml:1:[0-9]+: families\[0\].waist: expected values > 0" campaign "$WORK/w.yaml" --out "$WORK/x"
expect 2 "cannot read" campaign "$WORK/none.yaml"
if [ -e "$WORK/x" ]; then bad "a refused campaign wrote its folder"; else ok; fi

finish campaign_cli_test
