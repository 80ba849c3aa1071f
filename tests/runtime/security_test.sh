#!/usr/bin/env bash
# SPDX-License-Identifier: MIT
# DDS Security of the fleet runtime (docs/runtime.md, "Security"):
#   secure    `perimeter security init` + launch --security: the fleet converges as
#             `perimeter run` does, while an intruder with another CA's credentials
#             publishing a fake pose of robot 0 matches no reader, and an insecure
#             outsider sees none of the fleet's topics;
#   insecure  the control: the same intruder without security on a fleet without
#             security is matched and changes robot 0's behaviour (so `secure` can fail);
#   fail_closed  missing, tampered, foreign, mismatched, expired files and a domain
#             the governance does not allow: exit 2 naming the file, no participant.
# usage: security_test.sh PERIMETER SOURCE_DIR CASE DOMAIN DDS_INJECT [DDS_TOPICS]
# Every process this script starts is killed on exit, even on failure.
set -euo pipefail
PERIMETER=$1
SRC=$2
CASE=$3
DOMAIN=$(( $4 + 16 * ($$ % 9) ))   # same per-run offset as runtime_test.sh
INJECT=$5
SCEN=$SRC/tests/runtime/fleet_scenario.yaml
CHECK="/usr/bin/python3 $SRC/tests/runtime/check_run.py"
WORK=$(mktemp -d /tmp/perimeter-security-$CASE.XXXXXX)
PIDS=()
cleanup() {
  local rc=$?
  for p in "${PIDS[@]}"; do kill -TERM "$p" 2>/dev/null || true; done
  sleep 0.5
  for p in "${PIDS[@]}"; do kill -KILL "$p" 2>/dev/null || true; done
  if pgrep -f -- "--domain $DOMAIN( |$)" >/dev/null 2>&1; then
    echo "FAIL: processes of domain $DOMAIN survived:"; pgrep -af -- "--domain $DOMAIN( |$)" || true
    pkill -KILL -f -- "--domain $DOMAIN( |$)" || true
    rc=1
  fi
  if [ $rc -ne 0 ] && [ -d "$WORK" ]; then
    for f in "$WORK"/*/logs/*.log; do [ -f "$f" ] && { echo "== $f"; tail -20 "$f"; }; done
  fi
  rm -rf "$WORK"
  exit $rc
}
trap cleanup EXIT INT TERM
export CYCLONEDDS_URI='<CycloneDDS><Domain Id="any"><General><Interfaces><NetworkInterface address="127.0.0.1"/></Interfaces><AllowMulticast>false</AllowMulticast></General><Discovery><ParticipantIndex>auto</ParticipantIndex><MaxAutoParticipantIndex>60</MaxAutoParticipantIndex><Peers><Peer address="127.0.0.1"/></Peers></Discovery></Domain></CycloneDDS>'
fail() { echo "FAIL: $*"; exit 1; }

# The fleet's credentials, and another CA's (an outsider with well-formed files).
"$PERIMETER" security init --scenario "$SCEN" --out "$WORK/sec" >/dev/null
"$PERIMETER" security init --scenario "$SCEN" --out "$WORK/other" >/dev/null

case $CASE in
secure)
  DDS_TOPICS=$6
  # 1. 50 s of world time at x4 (runtime_converge runs x8: the handshakes
  # and encryption cost CPU, and a stall of s wall seconds ages data by 4 s
  # of world time) with authentication, access control and encryption.
  # (A SIGSEGV of Cyclone 0.10.2, see below, is retried once.)
  for attempt in 1 2; do
    rm -rf "$WORK/fleet"
    "$PERIMETER" launch "$SCEN" --out "$WORK/fleet" --domain "$DOMAIN" --security "$WORK/sec" \
      --speed 4 --pose-rate 50 --cmd-timeout 0.5 --pose-timeout 0.5 &
    L=$!; PIDS+=("$L")
    set +e; wait "$L"; st=$?; set -e
    [ $st -eq 0 ] && break
    [ $st -eq 139 ] && [ $attempt -eq 1 ] && { echo "KNOWN DEFECT (Cyclone DDS 0.10.2): SIGSEGV in a secure process (attempt 1)"; continue; }
    fail "secure launch exit $st"
  done
  "$PERIMETER" run "$SCEN" --out "$WORK/ref" --quiet
  $CHECK converge "$WORK/fleet" "$WORK/ref"
  # 2. An intruder holding another CA's *world* credentials (its own
  # permissions CA lets it publish every pose: well-formed, not of this
  # fleet) publishes fake poses of robot 0 during a short secure run: its
  # writer matches no reader and robot 0 keeps moving (without security the
  # same intruder freezes it: case insecure); an insecure outsider
  # discovers none of the fleet's topics. Debian's Cyclone 0.10.2 may crash
  # a secure process (SIGSEGV) that refuses such participants
  # (docs/runtime.md, "Limits"): such an attempt is reported as KNOWN
  # DEFECT and retried once; two crashes fail the test.
  for attempt in 1 2; do
    rm -rf "$WORK/fleet2"
    "$INJECT" "$DOMAIN" 60 0 0.0 "$WORK/other" world >"$WORK/inject.out" 2>"$WORK/inject.err" &
    IPID=$!; PIDS+=("$IPID")
    "$DDS_TOPICS" "$DOMAIN" 3 >"$WORK/outsider.txt" 2>&1 &
    TPID=$!; PIDS+=("$TPID")
    "$PERIMETER" launch "$SCEN" --out "$WORK/fleet2" --domain "$DOMAIN" --security "$WORK/sec" --duration 16 \
      --speed 4 --pose-rate 50 --cmd-timeout 0.5 --pose-timeout 0.5 --quiet >"$WORK/launch2.log" 2>&1 &
    L=$!; PIDS+=("$L")
    set +e; wait "$L"; st=$?; set -e
    kill -TERM "$IPID"
    wait "$IPID" || fail "the intruder did not run: $(cat "$WORK/inject.err")"
    wait "$TPID" || true
    [ $st -eq 0 ] && break
    grep -v "fsm: Begin handshake\|dq.builtin" "$WORK/launch2.log" | tail -5
    if [ $st -eq 139 ] || grep -q "died of signal 11" "$WORK/launch2.log"; then
      echo "KNOWN DEFECT (Cyclone DDS 0.10.2): a secure process died of SIGSEGV refusing the intruder (attempt $attempt)"
      [ $attempt -eq 1 ] && continue
    fi
    fail "secure launch with an intruder: exit $st"
  done
  echo "intruder with another CA's credentials: $(cat "$WORK/inject.out")"
  [ "$(cat "$WORK/inject.out")" = "matched 0" ] || fail "the intruder's fake pose writer matched a reader"
  $CHECK not_intruded "$WORK/fleet2" 0
  grep -q "^rt/" "$WORK/outsider.txt" && fail "an insecure outsider sees the fleet's topics: $(grep '^rt/' "$WORK/outsider.txt")"
  echo "insecure outsider: $(grep -c '^rt/' "$WORK/outsider.txt" || true) fleet topics discovered"
  # A robot of the fleet may publish only its own topics: robot 1's
  # credentials cannot make a writer of robot 0's pose (nor of its commands).
  set +e; "$INJECT" "$DOMAIN" 0.1 0 0.0 "$WORK/sec" robot_1 >/dev/null 2>"$WORK/inject1.err"; st=$?; set -e
  [ $st -eq 1 ] && grep -q "Not Allowed By Security" "$WORK/inject1.err" ||
    fail "robot 1's credentials could write robot 0's pose (exit $st: $(cat "$WORK/inject1.err"))"
  echo "robot 1's credentials on robot 0's pose: $(cat "$WORK/inject1.err")"
  ;;
insecure)
  # The control: no security anywhere. The intruder's pose of robot 0
  # (stamp 10^6 s, at (0, 0, -1)) is matched by every pose reader of
  # robot 0 and accepted: robot 0's agent believes it, then (its real
  # poses now look old) hovers for the rest of the run.
  "$PERIMETER" launch "$SCEN" --out "$WORK/fleet" --domain "$DOMAIN" --duration 40 \
    --speed 8 --pose-rate 50 --cmd-timeout 0.5 --pose-timeout 0.5 &
  L=$!; PIDS+=("$L")
  sleep 2
  "$INJECT" "$DOMAIN" 1.5 0 0.0 >"$WORK/inject.out"
  wait "$L"
  echo "intruder without security: $(cat "$WORK/inject.out")"
  n=$(sed -n 's/^matched //p' "$WORK/inject.out")
  [ "${n:-0}" -ge 6 ] || fail "the intruder matched ${n:-0} readers, expected every agent's"
  $CHECK intruded "$WORK/fleet" 0
  ;;
fail_closed)
  expect2() {  # expect2 WHAT PATTERN CMD...: exit 2 and stderr matching PATTERN
    local what=$1 pat=$2; shift 2
    set +e; "$@" >"$WORK/out" 2>"$WORK/err"; local st=$?; set -e
    [ $st -eq 2 ] || fail "$what: exit $st, expected 2: $(cat "$WORK/err")"
    grep -q -- "$pat" "$WORK/err" || fail "$what: message '$(cat "$WORK/err")' does not match '$pat'"
    echo "ok: $what: $(grep -m1 -- "$pat" "$WORK/err")"
  }
  agent() { "$PERIMETER" agent --scenario "$SCEN" --domain "$DOMAIN" --loopback "$@"; }
  # Sanity: the untouched folder passes the same check.
  "$PERIMETER" security check "$WORK/sec" --identity robot_1 >/dev/null
  # Tampered: robot 1's permissions edited to publish robot 0's commands.
  cp -r "$WORK/sec" "$WORK/t1"
  sed -i 's#rt/perimeter/robot_1/cmd_vel#rt/perimeter/robot_0/cmd_vel#' "$WORK/t1/robot_1/permissions.p7s"
  grep -q "robot_0/cmd_vel" "$WORK/t1/robot_1/permissions.p7s" || fail "tampering did not happen"
  expect2 "tampered permissions" "t1/robot_1/permissions.p7s: bad signature" agent --id 1 --security "$WORK/t1"
  expect2 "launch, tampered permissions" "robot_1/permissions.p7s: bad signature" \
    "$PERIMETER" launch "$SCEN" --out "$WORK/never" --domain "$DOMAIN" --security "$WORK/t1"
  [ ! -e "$WORK/never" ] || fail "launch created its run folder before checking the security files"
  # Tampered governance (encryption switched off).
  cp -r "$WORK/sec" "$WORK/t2"
  sed -i 's#<data_protection_kind>ENCRYPT#<data_protection_kind>NONE#' "$WORK/t2/governance.p7s"
  expect2 "tampered governance" "t2/governance.p7s: bad signature" agent --id 0 --security "$WORK/t2"
  # Missing key.
  cp -r "$WORK/sec" "$WORK/t3"; rm "$WORK/t3/world/key.pem"
  expect2 "missing key" "t3/world/key.pem: missing" \
    "$PERIMETER" world --scenario "$SCEN" --domain "$DOMAIN" --loopback --security "$WORK/t3"
  # Another CA's certificate, and a key that is not the certificate's.
  cp -r "$WORK/sec" "$WORK/t4"; cp "$WORK/other/robot_2/cert.pem" "$WORK/t4/robot_2/cert.pem"
  cp "$WORK/sec/robot_4/key.pem" "$WORK/t4/robot_3/key.pem"
  expect2 "foreign certificate" "t4/robot_2/cert.pem: certificate not valid against identity_ca.pem" \
    agent --id 2 --security "$WORK/t4"
  expect2 "mismatched key" "t4/robot_3/key.pem: does not match the certificate" agent --id 3 --security "$WORK/t4"
  # Permissions signed by the right CA but expired; a certificate expired
  # (issued by the right CA, validity in the past).
  cp -r "$WORK/sec" "$WORK/t5"
  sed -i 's#<not_after>[^<]*</not_after>#<not_after>2020-01-01T00:00:00</not_after>#' "$WORK/t5/robot_4/permissions.xml"
  openssl smime -sign -text -in "$WORK/t5/robot_4/permissions.xml" -out "$WORK/t5/robot_4/permissions.p7s" \
    -signer "$WORK/t5/permissions_ca.pem" -inkey "$WORK/t5/ca/permissions_ca.key"
  expect2 "expired permissions" "t5/robot_4/permissions.p7s: expired" agent --id 4 --security "$WORK/t5"
  /usr/bin/python3 - "$WORK/t5" <<'EOF'
import datetime, sys
from cryptography import x509
from cryptography.hazmat.primitives import hashes, serialization
d = sys.argv[1]
ca = x509.load_pem_x509_certificate(open(f"{d}/identity_ca.pem", "rb").read())
ca_key = serialization.load_pem_private_key(open(f"{d}/ca/identity_ca.key", "rb").read(), None)
key = serialization.load_pem_private_key(open(f"{d}/robot_5/key.pem", "rb").read(), None)
old = x509.load_pem_x509_certificate(open(f"{d}/robot_5/cert.pem", "rb").read())
now = datetime.datetime.now(datetime.timezone.utc)
cert = (x509.CertificateBuilder().subject_name(old.subject).issuer_name(ca.subject).public_key(key.public_key())
        .serial_number(x509.random_serial_number()).not_valid_before(now - datetime.timedelta(days=10))
        .not_valid_after(now - datetime.timedelta(days=1)).sign(ca_key, hashes.SHA256()))
open(f"{d}/robot_5/cert.pem", "wb").write(cert.public_bytes(serialization.Encoding.PEM))
EOF
  expect2 "expired certificate" "t5/robot_5/cert.pem: certificate not valid against identity_ca.pem: certificate has expired" \
    agent --id 5 --security "$WORK/t5"
  # Files that all verify, but DDS itself refuses (the governance allows
  # only domain D, the agent joins D + 1): an error, never an insecure participant.
  "$PERIMETER" security init --scenario "$SCEN" --out "$WORK/t6" --domains "$DOMAIN:$DOMAIN" >/dev/null
  "$PERIMETER" security check "$WORK/t6" --identity robot_0 >/dev/null
  expect2 "domain not allowed by DDS" "DDS refused to create the secure participant" \
    "$PERIMETER" agent --scenario "$SCEN" --domain $((DOMAIN + 1)) --loopback --id 0 --security "$WORK/t6"
  # Bad use of init.
  expect2 "init over existing CAs" "already holds a security folder" \
    "$PERIMETER" security init --scenario "$SCEN" --out "$WORK/sec"
  expect2 "init --domains" "expected MIN:MAX" "$PERIMETER" security init --scenario "$SCEN" --out "$WORK/t7" --domains 5
  expect2 "no such folder" "no such security folder" agent --id 0 --security "$WORK/nowhere"
  ;;
*) echo "unknown case $CASE"; exit 2 ;;
esac
echo "ok: $CASE"
