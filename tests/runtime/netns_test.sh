#!/usr/bin/env bash
# SPDX-License-Identifier: MIT
# Multi-host on one machine: the world and each agent in its own network
# namespace (its own eth0 and its own loopback), all joined by a bridge that
# lives in one more namespace. Nothing is created in the caller's namespace:
# the veth pairs are made inside the bridge namespace, addresses are in a
# private test subnet that exists only there. Cyclone DDS runs over eth0 with
# unicast discovery to the peers' addresses (CYCLONEDDS_URI). The team must
# converge as `perimeter run` does, without collision.
# usage: netns_test.sh PERIMETER SOURCE_DIR DOMAIN [SECURITY]
#   SECURITY=secure: also with DDS Security (perimeter security init).
# Exit 77 (skipped) when network namespaces cannot be made (not root, no ip).
# Always cleans up (processes, namespaces, links), even on failure.
set -euo pipefail
PERIMETER=$1
SRC=$2
DOMAIN=$(( $3 + 16 * ($$ % 9) ))   # same per-run offset as runtime_test.sh
MODE=${4:-plain}
SCEN=$SRC/tests/runtime/fleet_scenario.yaml
CHECK="/usr/bin/python3 $SRC/tests/runtime/check_run.py"
P=pmt$$          # namespace prefix: unique to this run
SUBNET=10.213.0  # private: exists only inside this run's namespaces
IDS=(0 1 2 3 4 5)  # the robots of fleet_scenario.yaml
NS=("${P}w")       # world first, then one per agent
for id in "${IDS[@]}"; do NS+=("${P}a$id"); done
WORK=$(mktemp -d /tmp/perimeter-netns.XXXXXX)
PIDS=()

cleanup() {
  local rc=$?
  for p in "${PIDS[@]}"; do kill -TERM "$p" 2>/dev/null || true; done
  sleep 0.5
  for p in "${PIDS[@]}"; do kill -KILL "$p" 2>/dev/null || true; done
  # Anything else still running in our namespaces (there should be nothing).
  for ns in "${NS[@]}" "${P}br"; do
    if ip netns pids "$ns" >/dev/null 2>&1; then
      left=$(ip netns pids "$ns" 2>/dev/null || true)
      if [ -n "$left" ]; then
        echo "FAIL: processes left in $ns: $left"; kill -KILL $left 2>/dev/null || true; rc=1
      fi
    fi
  done
  for ns in "${NS[@]}" "${P}br"; do ip netns del "$ns" 2>/dev/null || true; done
  if ip netns list 2>/dev/null | grep -q "^$P"; then
    echo "FAIL: namespaces left: $(ip netns list | grep "^$P")"; rc=1
  fi
  if [ $rc -ne 0 ] && [ -d "$WORK" ]; then
    for f in "$WORK"/*.log; do [ -f "$f" ] && { echo "== $f"; tail -15 "$f"; }; done
  fi
  rm -rf "$WORK"
  exit $rc
}
trap cleanup EXIT INT TERM

if [ "$(id -u)" -ne 0 ] || ! command -v ip >/dev/null || ! ip netns add "${P}br" 2>/dev/null; then
  echo "skipped: cannot create network namespaces (needs root and iproute2)"
  exit 77
fi
ip -n "${P}br" link add br0 type bridge
ip -n "${P}br" link set br0 up
PEERS=""
for k in "${!NS[@]}"; do
  ns=${NS[$k]}
  ip netns add "$ns"
  # The pair is created in the bridge namespace, its far end moved straight into $ns.
  ip -n "${P}br" link add "p$k" type veth peer name eth0 netns "$ns"
  ip -n "${P}br" link set "p$k" master br0 up
  ip -n "$ns" addr add "$SUBNET.$((k + 1))/24" dev eth0
  ip -n "$ns" link set eth0 up
  ip -n "$ns" link set lo up
  PEERS+="<Peer address=\"$SUBNET.$((k + 1))\"/>"
done
# Each namespace sees only its own eth0 address (and its own 127.0.0.1).
addrs=$(ip -n "${NS[1]}" -4 -o addr show | awk '{print $4}' | sort | tr '\n' ' ')
[ "$addrs" = "$SUBNET.2/24 127.0.0.1/8 " ] || { echo "FAIL: namespace ${NS[1]} has addresses $addrs"; exit 1; }
export CYCLONEDDS_URI="<CycloneDDS><Domain Id=\"any\"><General><Interfaces><NetworkInterface name=\"eth0\"/></Interfaces><AllowMulticast>false</AllowMulticast></General><Discovery><ParticipantIndex>auto</ParticipantIndex><MaxAutoParticipantIndex>20</MaxAutoParticipantIndex><Peers>$PEERS</Peers></Discovery></Domain></CycloneDDS>"

SEC=()
if [ "$MODE" = secure ]; then
  "$PERIMETER" security init --scenario "$SCEN" --out "$WORK/sec" >/dev/null
  SEC=(--security "$WORK/sec")
fi
# Secure participants encrypt every pose: x4 as in security_test.sh (at x8 a
# loaded 2-core machine starves them into the own-pose watchdog's hover).
SPEED=8
if [ "$MODE" = secure ]; then SPEED=4; fi
COMMON=(--scenario "$SCEN" --domain "$DOMAIN" --speed "$SPEED" "${SEC[@]}")
for k in "${!IDS[@]}"; do
  ip netns exec "${NS[$((k + 1))]}" "$PERIMETER" agent "${COMMON[@]}" --id "${IDS[$k]}" --pose-timeout 0.5 \
    >"$WORK/agent_${IDS[$k]}.log" 2>&1 &
  PIDS+=($!)
done
# `ip netns exec` execs the program: $! is the world itself.
ip netns exec "${NS[0]}" "$PERIMETER" world "${COMMON[@]}" --out "$WORK/fleet" --pose-rate 50 --cmd-timeout 0.5 \
  --quiet >"$WORK/world.log" 2>&1 &
W=$!; PIDS+=("$W")
set +e; wait "$W"; st=$?; set -e
[ $st -eq 0 ] || { echo "FAIL: world exit $st"; exit 1; }
for p in "${PIDS[@]}"; do kill -TERM "$p" 2>/dev/null || true; done
for p in "${PIDS[@]}"; do wait "$p" 2>/dev/null || true; done
"$PERIMETER" run "$SCEN" --out "$WORK/ref" --quiet
$CHECK converge "$WORK/fleet" "$WORK/ref"
echo "ok: netns ($MODE): world + ${#IDS[@]} agents in ${#NS[@]} namespaces over a bridge"
