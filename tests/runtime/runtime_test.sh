#!/usr/bin/env bash
# SPDX-License-Identifier: MIT
# The fleet runtime as a user runs it: `perimeter launch` starts a world and
# one agent process per robot over Cyclone DDS on the loopback interface.
# usage: runtime_test.sh PERIMETER SOURCE_DIR CASE DOMAIN
# Every process this script starts is killed on exit, even on failure.
set -euo pipefail
PERIMETER=$1
SRC=$2
CASE=$3
# The domain: the case's own (CTest passes a distinct one per case), shifted by
# a per-run offset so that two test runs on one machine (several build
# folders) do not talk to each other (security_test.sh and netns_test.sh use
# the same formula over domains 71..86): 71..214 (16 domains a run, 9 offsets).
DOMAIN=$(( $4 + 16 * ($$ % 9) ))
# The profile cases (runtime_profile_*) use domains 215..232 instead: CTest
# passes 215..217, shifted by 3 * (pid % 6).
case $CASE in profile_*) DOMAIN=$(( $4 + 3 * ($$ % 6) )) ;; esac
# The spacing cases (runtime_spacing*) use domains 50..65: CTest passes 50
# to 53, shifted by 4 * (pid % 4).
case $CASE in spacing*) DOMAIN=$(( $4 + 4 * ($$ % 4) )) ;; esac
SCEN=$SRC/tests/runtime/fleet_scenario.yaml
CHECK="/usr/bin/python3 $SRC/tests/runtime/check_run.py"
WORK=$(mktemp -d /tmp/perimeter-runtime-$CASE.XXXXXX)
PIDS=()
cleanup() {
  local rc=$?
  for p in "${PIDS[@]}"; do kill -TERM "$p" 2>/dev/null || true; done
  sleep 0.5
  for p in "${PIDS[@]}"; do kill -KILL "$p" 2>/dev/null || true; done
  # No process of this test may survive it: agents and world carry our domain.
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
# Loopback only: unicast discovery on 127.0.0.1 (our --loopback config, which
# `launch` passes to every child); CYCLONEDDS_URI for anything else.
export CYCLONEDDS_URI='<CycloneDDS><Domain Id="any"><General><Interfaces><NetworkInterface address="127.0.0.1"/></Interfaces><AllowMulticast>false</AllowMulticast></General><Discovery><ParticipantIndex>auto</ParticipantIndex><MaxAutoParticipantIndex>60</MaxAutoParticipantIndex><Peers><Peer address="127.0.0.1"/></Peers></Discovery></Domain></CycloneDDS>'

launch() {  # launch OUT ARGS...: runs in the background, waits, returns its status
  local out=$1; shift
  "$PERIMETER" launch "$SCEN" --out "$out" --domain "$DOMAIN" "$@" &
  local pid=$!
  PIDS+=("$pid")
  wait "$pid"
}

case $CASE in
converge)
  # World + 6 agents, 50 s of world time at x8: converge with no
  # collision, and agree with `perimeter run` (same curve, same order).
  launch "$WORK/fleet" --speed 8 --pose-rate 50 --cmd-timeout 0.5 --pose-timeout 0.5
  "$PERIMETER" run "$SCEN" --out "$WORK/ref" --quiet
  $CHECK converge "$WORK/fleet" "$WORK/ref"
  for f in trajectory.csv metrics.csv summary.json scenario.yaml events.csv; do
    [ -s "$WORK/fleet/$f" ] || { echo "FAIL: $f missing"; exit 1; }
  done
  # The whole folder is what `perimeter run` writes: the same columns.
  [ "$(head -1 "$WORK/fleet/trajectory.csv")" = "$(head -1 "$WORK/ref/trajectory.csv")" ] || { echo "FAIL: header"; exit 1; }
  [ "$(head -1 "$WORK/fleet/metrics.csv")" = "$(head -1 "$WORK/ref/metrics.csv")" ] || { echo "FAIL: header"; exit 1; }
  ;;
spacing)
  # Even spacing over DDS (docs/spacing.md, "Fleet runtime"): four agents on
  # the paper's curve from uneven gaps (0.2 .. 0.3 L) reach L / 4 within 2%,
  # the worst idle time from t = 30 s is within 2% of L / (N v), and gaps,
  # idle and speed agree with `perimeter run` of the same scenario within
  # 0.02 (relative for idle and speed, absolute for the gap ratios).
  SCEN=$SRC/tests/runtime/fleet_spacing4.yaml
  launch "$WORK/fleet" --speed 10 --pose-rate 50 --cmd-timeout 0.5 --pose-timeout 0.5
  "$PERIMETER" run "$SCEN" --out "$WORK/ref" --quiet
  $CHECK spacing "$WORK/fleet" "$WORK/ref" 0.02 0.02 0.02
  ;;
spacing_quadrotor)
  # The same four robots as quadrotors (the world flies the Sec. 5.2 bodies,
  # each agent spaces its robot from its motion-capture pose): the same
  # figures, against `perimeter run` of the quadrotor scenario.
  SCEN=$SRC/tests/runtime/fleet_spacing4_quadrotor.yaml
  launch "$WORK/fleet" --speed 10 --pose-rate 50 --cmd-timeout 0.5 --pose-timeout 0.5
  "$PERIMETER" run "$SCEN" --out "$WORK/ref" --quiet
  $CHECK spacing "$WORK/fleet" "$WORK/ref" 0.02 0.02 0.02
  ;;
spacing_faults)
  # The phase topic lossy and late (--fault phase: 30 % lost, 50-150 ms
  # late, reordered): each agent drops messages older than the newest it
  # holds and advances the rest by v_c times their age, so the team still
  # reaches the same figures as `perimeter run` (exact communication).
  SCEN=$SRC/tests/runtime/fleet_spacing4.yaml
  launch "$WORK/fleet" --speed 10 --pose-rate 50 --cmd-timeout 0.5 --pose-timeout 0.5 --fault-seed 5 \
    --fault phase:loss=0.3,delay=0.05,jitter=0.1
  "$PERIMETER" run "$SCEN" --out "$WORK/ref" --quiet
  $CHECK spacing "$WORK/fleet" "$WORK/ref" 0.02 0.02 0.02
  for a in 0 1 2 3; do
    grep -Eq "agent $a: spacing: .*, [1-9][0-9]* dropped by --fault phase" "$WORK/fleet/logs/agent_$a.log" ||
      { echo "FAIL: agent $a dropped no phase message"; cat "$WORK/fleet/logs/agent_$a.log"; exit 1; }
  done
  ;;
spacing_kill)
  # Agent 3 killed (SIGKILL) at t = 30 s: the world watchdog lands its robot
  # (--on-watchdog land), its phase stops, the three others re-space for
  # N - 1: gaps within 2% of L / 3 at the end.
  SCEN=$SRC/tests/runtime/fleet_spacing4.yaml
  launch "$WORK/fleet" --speed 10 --pose-rate 50 --duration 70 --cmd-timeout 0.5 --pose-timeout 0.5 \
    --on-watchdog land --kill 3@30
  $CHECK spacing_kill "$WORK/fleet" 3 30 0.02
  ;;
kill_restart)
  # Agent 2 killed (SIGKILL) at t = 6 s, restarted at t = 12 s: the world
  # watchdog stops robot 2, the others go on (avoiding it), it rejoins.
  launch "$WORK/fleet" --speed 5 --pose-rate 50 --duration 20 --cmd-timeout 0.5 --pose-timeout 0.5 \
    --kill 2@6 --restart 2@12
  $CHECK kill_restart "$WORK/fleet" 2 6 12 0.5
  ;;
blackout)
  # Motion capture loses robot 4 from t = 5 to 9 s: its agent's own-pose
  # watchdog commands zero (hover), the world watchdog does not trip.
  launch "$WORK/fleet" --speed 5 --pose-rate 50 --duration 14 --cmd-timeout 0.5 --pose-timeout 0.5 \
    --blackout 4@5:9
  $CHECK blackout "$WORK/fleet" 4 5 9 0.5
  ;;
faults)
  # Loss, delay and jitter injected in our transport layer (seeded) on
  # every topic, inside the envelope of docs/runtime.md: no collision.
  launch "$WORK/fleet" --speed 5 --pose-rate 50 --duration 20 --cmd-timeout 0.5 --pose-timeout 0.5 --fault-seed 3 \
    --fault pose:loss=0.2,delay=0.02,jitter=0.02 --fault cmd:loss=0.2,delay=0.02,jitter=0.02 \
    --fault status:loss=0.2
  $CHECK no_collision "$WORK/fleet"
  ;;
signals)
  # Clean shutdown: SIGTERM to a running launch stops every child; an agent
  # alone exits 0 on SIGINT.
  "$PERIMETER" launch "$SCEN" --out "$WORK/fleet" --domain "$DOMAIN" --speed 1 --quiet &
  L=$!; PIDS+=("$L")
  sleep 3
  kill -TERM "$L"
  set +e; wait "$L"; st=$?; set -e
  [ "$st" -ne 0 ] || { echo "FAIL: an interrupted launch must not exit 0"; exit 1; }
  [ ! -f "$WORK/fleet/summary.json" ] || { echo "FAIL: an interrupted run wrote summary.json"; exit 1; }
  sleep 0.5
  if pgrep -f -- "--domain $DOMAIN( |$)" >/dev/null; then echo "FAIL: children survived SIGTERM"; exit 1; fi
  "$PERIMETER" agent --scenario "$SCEN" --id 0 --domain "$DOMAIN" --loopback 2>"$WORK/agent.err" &
  A=$!; PIDS+=("$A")
  sleep 1
  kill -INT "$A"
  set +e; wait "$A"; st=$?; set -e
  [ "$st" -eq 0 ] || { echo "FAIL: agent exit $st on SIGINT"; cat "$WORK/agent.err"; exit 1; }
  grep -q "agent 0: waiting: waiting for its own pose" "$WORK/agent.err" || { echo "FAIL: no waiting status"; exit 1; }
  grep -q "agent 0: stopped" "$WORK/agent.err" || { echo "FAIL: no clean stop"; exit 1; }
  # Bad input: exit 2 with the field named.
  set +e
  "$PERIMETER" agent --scenario "$SCEN" --id 42 --domain "$DOMAIN" 2>"$WORK/e1"; s1=$?
  "$PERIMETER" world --scenario "$SCEN" --domain "$DOMAIN" --fault cmd:loss=2 2>"$WORK/e2"; s2=$?
  "$PERIMETER" launch "$SCEN" --out "$WORK/x" --domain "$DOMAIN" --kill 9@1 2>"$WORK/e3"; s3=$?
  "$PERIMETER" world --scenario "$SCEN" --domain "$DOMAIN" --blackout 1@5:2 2>"$WORK/e4"; s4=$?
  set -e
  [ $s1 -eq 2 ] && grep -q "robot 42 is not in scenario" "$WORK/e1" || { echo "FAIL: --id 42: $s1"; cat "$WORK/e1"; exit 1; }
  [ $s2 -eq 2 ] && grep -q "loss: expected a probability" "$WORK/e2" || { echo "FAIL: --fault: $s2"; exit 1; }
  [ $s3 -eq 2 ] && grep -q "robot 9 is not in the scenario" "$WORK/e3" || { echo "FAIL: --kill: $s3"; cat "$WORK/e3"; exit 1; }
  [ $s4 -eq 2 ] && grep -q "T0 < T1" "$WORK/e4" || { echo "FAIL: --blackout: $s4"; exit 1; }
  ;;
quadrotor)
  # Quadrotor bodies in the world (simulation.model: quadrotor): cmd_vel ->
  # eq. (8) -> SE(3) at 1 kHz -> rigid body, mocap at 150 Hz with noise,
  # poses with the true attitude. Six vehicles converge without collision,
  # in the order `perimeter run` gives on the same scenario. Under the mocap
  # profile (the pipeline's motion capture as the lab's PoseArray, every
  # vehicle's measured pose and attitude): quadrotor bodies under a profile;
  # the default profile's quadrotors are runtime_spacing_quadrotor's.
  QSCEN=$SRC/tests/runtime/fleet_quadrotor.yaml
  "$PERIMETER" launch "$QSCEN" --out "$WORK/fleet" --domain "$DOMAIN" --speed 5 --cmd-timeout 0.5 --pose-timeout 0.5 --profile mocap &
  L=$!; PIDS+=("$L")
  wait "$L"
  "$PERIMETER" run "$QSCEN" --out "$WORK/ref" --quiet
  $CHECK converge "$WORK/fleet" "$WORK/ref"
  $CHECK quadrotor "$WORK/fleet"
  /usr/bin/python3 -c 'import json,sys; p=json.load(open(sys.argv[1]))["runtime"]["profile"]; sys.exit(p != "mocap")' "$WORK/fleet/summary.json" ||
    { echo "FAIL: the quadrotor fleet did not run under the mocap profile"; exit 1; }
  ;;
topics)
  # What a ROS 2 system sees: an independent discovery reader (dds_topics,
  # Cyclone's built-in DCPSPublication topic, no project code) lists the
  # writers of a world and one agent: ROS 2 names and types, our QoS.
  DDS_TOPICS=$5
  "$PERIMETER" world --scenario "$SCEN" --domain "$DOMAIN" --loopback --quiet &
  PIDS+=($!)
  "$PERIMETER" agent --scenario "$SCEN" --id 3 --domain "$DOMAIN" --loopback 2>/dev/null &
  PIDS+=($!)
  "$DDS_TOPICS" "$DOMAIN" 3 | grep '^rt/' | sort > "$WORK/topics.txt"
  cat "$WORK/topics.txt"
  {
    for i in 0 1 2 3 4 5; do
      echo "rt/perimeter/robot_$i/pose geometry_msgs::msg::dds_::PoseStamped_ best_effort volatile"
    done
    echo "rt/perimeter/robot_3/cmd_vel geometry_msgs::msg::dds_::TwistStamped_ reliable volatile"
    echo "rt/perimeter/robot_3/status perimeter_msgs::msg::dds_::RobotStatus_ reliable transient_local"
  } | sort > "$WORK/expected.txt"
  diff "$WORK/expected.txt" "$WORK/topics.txt" || { echo "FAIL: topics/types differ from the ROS 2 names"; exit 1; }
  ;;
flight)
  # Flight operations (docs/flying.md) on a lab scenario: four robots stand
  # on their pads (z = 0), take off to 1 m, fly one at a time to their
  # starts, converge on the lifted paper curve, and land on command.
  # Poses stamped with a foreign clock (+1000 s, 2 ms jitter): the agents
  # must not care.
  LAB=$SRC/examples/lab/lab_paper4.yaml
  "$PERIMETER" launch "$LAB" --out "$WORK/fleet" --domain "$DOMAIN" --speed 5 --pose-rate 50 --cmd-timeout 0.5 \
    --pose-timeout 0.5 --duration 48 --op takeoff@0.5 --op start@3.5 --op land@42 \
    --stamp-offset 1000 --stamp-jitter 0.002 &
  L=$!; PIDS+=("$L")
  wait "$L"
  $CHECK flight "$WORK/fleet" 42
  ;;
flight_failsafe)
  # The safe states (docs/flying.md): the geofence (east wall at x = 1.9 m
  # cuts the curve: robot 0, which starts nearest, meets it about 3 s after
  # the handover at ~19 s: hold, then land), an emergency stop of robot 2
  # (launch's operator at t = 26 s) and robot 3's motion capture killed
  # from t = 28 s (pose link lost: hover, then an open-loop landing; the
  # others lose a neighbour 1 s later: hover, then land). Robots 2 and 3
  # circulate away from the east wall (clockwise) until then.
  # Every robot must end on the floor, idle, within the stated times.
  FSCEN=$SRC/tests/runtime/flight_fence4.yaml
  "$PERIMETER" launch "$FSCEN" --out "$WORK/fleet" --domain "$DOMAIN" --speed 5 --pose-rate 50 --cmd-timeout 0.5 \
    --pose-timeout 0.5 --duration 45 --op takeoff@0.5 --op start@3.5 --op stop:2@26 --blackout 3@28:60 &
  L=$!; PIDS+=("$L")
  wait "$L"
  $CHECK flight_failsafe "$WORK/fleet" 26 2 28 3 0.5
  ;;
flight_stop)
  # `perimeter fleet` as an operator runs it, in real time (--speed 1: one
  # control period is 20 ms of wall time): takeoff, then an emergency stop
  # of the whole fleet; each robot's reaction (issue -> its next command,
  # measured by the agent on the system clock) must be within one control
  # period, and every robot must end on the floor.
  LAB=$SRC/examples/lab/lab_paper4.yaml
  "$PERIMETER" launch "$LAB" --out "$WORK/fleet" --domain "$DOMAIN" --speed 1 --pose-rate 50 --duration 9 --quiet &
  L=$!; PIDS+=("$L")
  "$PERIMETER" fleet takeoff --scenario "$LAB" --domain "$DOMAIN" --wait 5 > "$WORK/takeoff.txt"
  cat "$WORK/takeoff.txt"
  # Bad input on the wire: an outsider (plain C, Cyclone + the IDL) publishes
  # robot 0's pose at (0.5, 0, -1) stamped 10^6 s for 0.5 s: every agent
  # refuses it as a future stamp (counted), robot 0 is not moved by it.
  "$5" "$DOMAIN" 0.5 0 0.5 > "$WORK/inject.txt"
  "$PERIMETER" fleet status --scenario "$LAB" --domain "$DOMAIN" > "$WORK/status.txt"
  cat "$WORK/inject.txt" "$WORK/status.txt"
  sleep 0.5
  "$PERIMETER" fleet stop --scenario "$LAB" --domain "$DOMAIN" > "$WORK/stop.txt"
  cat "$WORK/stop.txt"
  wait "$L"
  $CHECK flight_stop "$WORK/fleet" "$WORK/stop.txt" 0.02 "$WORK/status.txt"
  set +e
  "$PERIMETER" fleet jump --domain "$DOMAIN" 2>"$WORK/e1"; s1=$?
  "$PERIMETER" launch "$LAB" --out "$WORK/x" --domain "$DOMAIN" --op fly@2 2>"$WORK/e2"; s2=$?
  set -e
  [ $s1 -eq 2 ] && grep -q "unknown command 'jump'" "$WORK/e1" || { echo "FAIL: fleet jump: $s1"; cat "$WORK/e1"; exit 1; }
  [ $s2 -eq 2 ] && grep -q "unknown command 'fly'" "$WORK/e2" || { echo "FAIL: --op fly: $s2"; cat "$WORK/e2"; exit 1; }
  ;;
profile_*)
  # A vehicle stack's profile end to end (docs/flying.md, "Profiles"): the
  # world stands in for the stack's vehicles and bridges, every agent speaks
  # the stack's topics and types. One combined flight of four robots
  # (tests/runtime/flight_profile4.yaml): takeoff from the floor, one at a
  # time to the starts, convergence on the lifted paper curve; bad samples
  # of robot 1 on the wire at 10-12.8 s (NaN, future, stale, malformed; mocap
  # and crazyswarm2's /poses also unknown): counted, robot 1 flies on; at 37 s a gust pushes robot 0
  # out to the geofence (hold, land); at 40 s an emergency stop of robot 2
  # and robot 1 lands on command; at 44 s robot 3's pose link is killed
  # (hover, land). An independent reader (dds_topics: Cyclone's
  # DCPSPublication, no project code) lists the topics with their types.
  PROFILE=${CASE#profile_}
  DDS_TOPICS=$5
  PSCEN=$SRC/tests/runtime/flight_profile4.yaml
  # The poses are best effort: an agent that takes its samples late sees only
  # the newest, so a bad sample is counted only when the agent takes it before
  # the next pose tick. Malformed arrays reached agents 2 and 3 4 times in 20
  # ticks, and agent 0 not once under the CI's load (2026-12-21): their window
  # is 1.2 s (60 ticks).
  BAD=(--bad-pose nan:1@10:10.4 --bad-pose future:1@10.4:10.8 --bad-pose stale:1@10.8:11.2 --bad-pose malformed:1@11.2:12.4)
  [ "$PROFILE" = px4 ] || BAD+=(--bad-pose unknown:1@12.4:12.8)
  "$PERIMETER" launch "$PSCEN" --out "$WORK/fleet" --domain "$DOMAIN" --profile "$PROFILE" --speed 5 --pose-rate 50 \
    --cmd-timeout 0.5 --pose-timeout 0.5 --duration 53 --op takeoff@0.5 --op start@3.5 --gust 0@37:45:0.8 \
    --op stop:2@40 --op land:1@40 --blackout 3@44:60 "${BAD[@]}" &
  L=$!; PIDS+=("$L")
  sleep 2
  "$DDS_TOPICS" "$DOMAIN" 2 | grep -E '^r[tqr]/' | sort -u > "$WORK/topics.txt" || true
  wait "$L"
  # The same scenario through `perimeter run`, from its starts and from the
  # fleet's state when the perimeter phase began (check_run.py versus_run).
  "$PERIMETER" run "$PSCEN" --out "$WORK/ref" --quiet --hide-warning team.augmented_radius >/dev/null
  $CHECK phase_starts "$WORK/fleet" "$PSCEN" "$WORK/from_t0.yaml" >/dev/null
  "$PERIMETER" run "$WORK/from_t0.yaml" --out "$WORK/ref_t0" --quiet --hide-warning team.augmented_radius >/dev/null
  $CHECK profile "$WORK/fleet" "$PROFILE" "$WORK/topics.txt" 37 40 44 0.5 "$WORK/ref" "$WORK/ref_t0"
  if [ "$PROFILE" = crazyswarm2 ]; then
    # The server's replies are read: every agent's takeoff, notify_setpoints_stop
    # and land requests answered (rr/<name>/...Reply, the request header echoed).
    for a in 0 1 2 3; do
      grep -Eq "vehicle commands sent \(3 answered, 0 unanswered after 1 s\)" "$WORK/fleet/logs/agent_$a.log" ||
        { echo "FAIL: agent $a: not every service request answered"; cat "$WORK/fleet/logs/agent_$a.log"; exit 1; }
    done
    grep -qF "rr/cf0/takeoffReply crazyflie_interfaces::srv::dds_::Takeoff_Response_" "$WORK/topics.txt" ||
      { echo "FAIL: the reader did not see rr/cf0/takeoffReply"; cat "$WORK/topics.txt"; exit 1; }
  fi
  if [ "$PROFILE" = px4 ]; then
    # The vehicles' answers are read: every agent saw its vehicle armed in
    # offboard (VehicleStatus), its commands acknowledged (VehicleCommandAck).
    for a in 0 1 2 3; do
      grep -q "\[px4: armed, offboard\]" "$WORK/fleet/logs/agent_$a.log" ||
        { echo "FAIL: agent $a never saw its vehicle armed in offboard"; cat "$WORK/fleet/logs/agent_$a.log"; exit 1; }
      grep -Eq "vehicle commands sent \([1-9][0-9]* acknowledged, [0-9]+ refused, [0-9]+ sent again\)" "$WORK/fleet/logs/agent_$a.log" ||
        { echo "FAIL: agent $a: no acknowledged command"; cat "$WORK/fleet/logs/agent_$a.log"; exit 1; }
    done
    # PX4 1.18 / main (--px4-msgs): the versioned topics (vehicle_status_v4 with
    # 1.18's fields, vehicle_command_ack_v1) on the wire, read by every agent.
    "$PERIMETER" launch "$PSCEN" --out "$WORK/v118" --domain "$DOMAIN" --profile px4 --px4-msgs 1.18 --speed 5 \
      --pose-rate 50 --duration 25 --op takeoff@0.5 &
    L=$!; PIDS+=("$L")
    sleep 1.5
    "$DDS_TOPICS" "$DOMAIN" 2 | grep -E '^r[tqr]/' | sort -u > "$WORK/topics118.txt" || true
    wait "$L"
    for t in "rt/px4_0/fmu/out/vehicle_status_v4 px4_msgs::msg::dds_::VehicleStatus_" \
             "rt/px4_0/fmu/out/vehicle_command_ack_v1 px4_msgs::msg::dds_::VehicleCommandAck_"; do
      grep -qF "$t" "$WORK/topics118.txt" || { echo "FAIL: --px4-msgs 1.18: the reader did not see $t"; cat "$WORK/topics118.txt"; exit 1; }
    done
    if grep -q "fmu/out/vehicle_status " "$WORK/topics118.txt"; then echo "FAIL: --px4-msgs 1.18 also wrote 1.15's vehicle_status"; exit 1; fi
    for a in 0 1 2 3; do
      grep -q "\[px4: armed, offboard\]" "$WORK/v118/logs/agent_$a.log" ||
        { echo "FAIL: --px4-msgs 1.18: agent $a never saw its vehicle armed in offboard"; cat "$WORK/v118/logs/agent_$a.log"; exit 1; }
    done
    echo "ok: --px4-msgs 1.18: vehicle_status_v4 and vehicle_command_ack_v1 seen by the reader, every agent armed in offboard"
  fi
  if [ "$PROFILE" = mocap ]; then
    # Bad options: exit 2 with the field named, before any DDS.
    set +e
    "$PERIMETER" world --scenario "$SCEN" --domain "$DOMAIN" --profile px4 2>"$WORK/e1"; s1=$?
    "$PERIMETER" launch "$PSCEN" --out "$WORK/x" --domain "$DOMAIN" --profile crazyswarm2 --vehicle-name '9cf{id}' 2>"$WORK/e2"; s2=$?
    "$PERIMETER" world --scenario "$PSCEN" --domain "$DOMAIN" --profile px4 --bad-pose unknown:0@1:2 2>"$WORK/e3"; s3=$?
    "$PERIMETER" launch "$PSCEN" --out "$WORK/x" --domain "$DOMAIN" --gust 0@5:2:1 2>"$WORK/e4"; s4=$?
    "$PERIMETER" launch "$PSCEN" --out "$WORK/x" --domain "$DOMAIN" --bad-pose nan:7@1:2 --profile px4 2>"$WORK/e5"; s5=$?
    set -e
    [ $s1 -eq 2 ] && grep -q "has no flight: section" "$WORK/e1" || { echo "FAIL: px4 without flight: $s1"; cat "$WORK/e1"; exit 1; }
    [ $s2 -eq 2 ] && grep -q -- "--vehicle-name '9cf{id}'" "$WORK/e2" || { echo "FAIL: --vehicle-name: $s2"; cat "$WORK/e2"; exit 1; }
    [ $s3 -eq 2 ] && grep -q -- "--bad-pose unknown: not possible" "$WORK/e3" || { echo "FAIL: --bad-pose: $s3"; cat "$WORK/e3"; exit 1; }
    [ $s4 -eq 2 ] && grep -q -- "--gust '0@5:2:1'" "$WORK/e4" || { echo "FAIL: --gust: $s4"; cat "$WORK/e4"; exit 1; }
    [ $s5 -eq 2 ] && grep -q -- "--bad-pose: robot 7 is not in the scenario" "$WORK/e5" || { echo "FAIL: --bad-pose 7: $s5"; cat "$WORK/e5"; exit 1; }
  fi
  ;;
*) echo "unknown case $CASE"; exit 2 ;;
esac
echo "ok: $CASE"
