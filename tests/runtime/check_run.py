#!/usr/bin/python3
# SPDX-License-Identifier: MIT
# Oracles on fleet-runtime run folders (tests/runtime/runtime_test.sh).
# Plain Debian python3, no packages.
import csv, json, math, re, sys


def load(run):
    rows = list(csv.DictReader(open(f"{run}/trajectory.csv")))
    summary = json.load(open(f"{run}/summary.json"))
    return rows, summary


def final_positions(rows):
    t_end = max(float(r["t"]) for r in rows)
    return {int(r["id"]): (float(r["x"]), float(r["y"]), float(r["z"]))
            for r in rows if float(r["t"]) == t_end}


def cyclic_order(pos):
    """Robot ids sorted by angle around the z axis, rotated to start at the smallest id."""
    ids = sorted(pos, key=lambda i: math.atan2(pos[i][1], pos[i][0]))
    k = ids.index(min(ids))
    return ids[k:] + ids[:k]


def paper_V(p):
    # The paper's preset (Sec. 5.3): alpha1 = 0.3x^4 - 0.03x^2y^2 + 0.3y^4 - 1,
    # alpha2 = z + 0.5(x^2 + y^2) + 1... with d = -0.5, e = 1: alpha2 = z - d(x^2+y^2) + e.
    x, y, z = p
    a1 = 0.3 * x**4 - 0.03 * x**2 * y**2 + 0.3 * y**4 - 1
    a2 = z + 0.5 * (x**2 + y**2) + 1.0
    return a1 * a1 + a2 * a2


def speeds(rows, rid, t0, t1):
    return [math.sqrt(float(r["vx"])**2 + float(r["vy"])**2 + float(r["vz"])**2)
            for r in rows if int(r["id"]) == rid and t0 <= float(r["t"]) <= t1]


def fail(msg):
    print("FAIL:", msg)
    sys.exit(1)


def converge(fleet, ref):
    rows, s = load(fleet)
    rrows, rs = load(ref)
    print(f"fleet: converged={s['converged']} final_W={s['final_W']:.3g} min_clearance={s['min_clearance']:.4f} "
          f"collisions={s['collisions']} latency p50={s['runtime']['latency_p50_ms']:.3f} ms "
          f"p99={s['runtime']['latency_p99_ms']:.3f} ms ({s['runtime']['latency_samples']} samples)")
    print(f"run:   converged={rs['converged']} final_W={rs['final_W']:.3g} min_clearance={rs['min_clearance']:.4f}")
    if s["collisions"] != 0 or s["min_clearance"] <= 0:
        fail("collision in the fleet run")
    if not s["converged"]:
        fail("fleet run did not converge")
    # sim::run's rule for the robots that did not converge, in the world's
    # summary too (metrics::list_non_converged): none here.
    if s.get("non_converged_count") != 0 or s.get("non_converged") != []:
        fail(f"converged, but non_converged_count = {s.get('non_converged_count')}, "
             f"non_converged = {s.get('non_converged')}")
    fp, rp = final_positions(rows), final_positions(rrows)
    # Same curve reached: every final V_i (recomputed here from the paper's
    # formulas, independently of the C++ curve code) within the tolerance.
    for i, p in fp.items():
        if paper_V(p) > 1e-4:
            fail(f"robot {i} final V = {paper_V(p)} not on the curve")
    modulation_states(fleet, rows, ref, 0.6 if s["runtime"].get("bodies") == "quadrotor" else 0.4)
    fo, ro = cyclic_order(fp), cyclic_order(rp)
    print("order around the curve: fleet", fo, "run", ro)
    if fo != ro:
        fail("the order around the curve differs from perimeter run")
    if s["runtime"]["latency_samples"] < 100 or not (0 < s["runtime"]["latency_p50_ms"] <= s["runtime"]["latency_p99_ms"]):
        fail("latency not measured")
    # Reported, not asserted: on a loaded machine a scheduling stall longer
    # than the command timeout stops a robot for a moment (safe by design).
    print(f"world watchdog stops: {s['runtime']['watchdog_stops']}")


def modulation_states(fleet, rows, ref, tolerance):
    """The world's modulation_state.csv holds, per trajectory row, the state
    the robot's agent reported (RobotStatus_.modulation_state): the same
    rows as trajectory.csv, only the three words, and per robot about as
    many yielding steps as perimeter run's controller decided on the same
    scenario (the agents' states lag the world's frames by up to a step;
    `tolerance` is the relative slack: quadrotor bodies under load drift
    further from perimeter run's timing, measured 20% apart)."""
    ms = list(csv.DictReader(open(f"{fleet}/modulation_state.csv")))
    if [(r["t"], r["id"]) for r in ms] != [(r["t"], r["id"]) for r in rows]:
        fail("modulation_state.csv rows are not trajectory.csv's (t, id)")
    if not {r["state"] for r in ms} <= {"free", "yielding", "emergency"}:
        fail(f"unknown states {sorted({r['state'] for r in ms})}")
    ref_ms = list(csv.DictReader(open(f"{ref}/modulation_state.csv")))
    def yielding(m):
        c = {}
        for r in m:
            c[r["id"]] = c.get(r["id"], 0) + (r["state"] != "free")
        return c
    got, want = yielding(ms), yielding(ref_ms)
    print("non-free steps per robot: fleet", got, "run", want)
    for i, w in want.items():
        if abs(got.get(i, 0) - w) > tolerance * w + 20:
            fail(f"robot {i}: {got.get(i, 0)} non-free steps in the fleet, {w} in perimeter run")


def events(run):
    return list(csv.DictReader(open(f"{run}/events.csv")))


def kill_restart(run, rid, t_kill, t_restart, timeout):
    rows, s = load(run)
    ev = events(run)
    print(f"kill/restart: collisions={s['collisions']} min_clearance={s['min_clearance']:.4f} "
          f"watchdog_stops={s['runtime']['watchdog_stops']}")
    stops = [float(e["t"]) for e in ev if e["event"] == "watchdog_stop" and int(e["id"]) == rid and float(e["t"]) >= t_kill]
    if not stops:
        fail(f"no watchdog_stop for robot {rid}")
    # The world watchdog trips between t_kill + timeout and t_kill + timeout + 0.2 s (slack: scheduling).
    if not (t_kill + timeout - 0.05 <= stops[0] <= t_kill + timeout + 0.3):
        fail(f"watchdog_stop at {stops[0]}, expected about {t_kill + timeout}")
    dead = speeds(rows, rid, stops[0] + 0.05, t_restart)
    if not dead or max(dead) != 0.0:
        fail(f"robot {rid} moved while its agent was dead (max speed {max(dead) if dead else None})")
    alive_again = speeds(rows, rid, t_restart + 1.5, t_restart + 4)
    if not alive_again or max(alive_again) < 0.05:
        fail(f"robot {rid} did not move again after the restart")
    others = [i for i in {int(r["id"]) for r in rows} if i != rid]
    if max(max(speeds(rows, i, stops[0] + 0.05, t_restart)) for i in others) < 0.05:
        fail("the other robots stopped too")
    if s["collisions"] != 0:
        fail("collision")
    # Other stops (a loaded machine stalling longer than the timeout) are
    # reported, not failed: they are safe by design.
    if s["runtime"]["watchdog_stops"] != 1:
        print(f"note: {s['runtime']['watchdog_stops']} watchdog stops in all")
    resumed = [float(e["t"]) for e in ev if e["event"] == "commands_resumed" and int(e["id"]) == rid]
    if not resumed or resumed[0] < t_restart:
        fail("no commands_resumed after the restart")
    print(f"robot {rid}: stopped at t = {stops[0]:.3f} s, resumed at t = {resumed[0]:.3f} s (restart at {t_restart} s)")


def blackout(run, rid, t0, t1, timeout):
    rows, s = load(run)
    ev = events(run)
    # (a loaded machine may stall every process for longer than the timeout
    # at other times, e.g. at start-up: only the events of the blackout count)
    hover = [float(e["t"]) for e in ev if e["event"] == "agent_hover" and int(e["id"]) == rid and float(e["t"]) >= t0]
    print(f"blackout: hover events {hover}, watchdog_stops={s['runtime']['watchdog_stops']}")
    if not hover or not (t0 + timeout - 0.05 <= hover[0] <= t0 + timeout + 0.4):
        fail(f"robot {rid}'s agent did not report hover about {t0 + timeout} s")
    still = speeds(rows, rid, hover[0] + 0.1, t1)
    if not still or max(still) != 0.0:
        fail(f"robot {rid} moved while hovering (max {max(still) if still else None})")
    # Its agent kept commanding (zero), so the world watchdog did not trip for it.
    if any(e["event"] == "watchdog_stop" and int(e["id"]) == rid and t0 <= float(e["t"]) <= t1 for e in ev):
        fail("the world watchdog tripped: the hovering agent stopped sending commands")
    back = speeds(rows, rid, t1 + 0.5, t1 + 3)
    if not back or max(back) < 0.05:
        fail(f"robot {rid} did not resume after the blackout")
    if s["collisions"] != 0:
        fail("collision")


def no_collision(run):
    rows, s = load(run)
    r = s["runtime"]
    print(f"faults: converged={s['converged']} final_W={s['final_W']:.3g} min_clearance={s['min_clearance']:.4f} "
          f"collisions={s['collisions']} cmd dropped={r['cmd_dropped_injected']} "
          f"latency p50={r['latency_p50_ms']:.2f} p99={r['latency_p99_ms']:.2f} ms")
    if s["collisions"] != 0 or s["min_clearance"] <= 0:
        fail("collision under injected faults")


def quadrotor(run):
    """The world flew rigid bodies: velocities are the vehicles' (not the
    commands: nonzero off the command grid, smooth), attitude tilted."""
    rows, s = load(run)
    r = s["runtime"]
    print(f"quadrotor: bodies={r.get('bodies')} physics_rate={r.get('physics_rate')} "
          f"max_tilt={r.get('max_tilt_deg', 0):.2f} deg")
    if r.get("bodies") != "quadrotor" or r.get("physics_rate") != 1000:
        fail("the world did not fly quadrotor bodies")
    # A rigid body tilts to accelerate: a few degrees, and far from flipping.
    if not (0.1 < r["max_tilt_deg"] < 30):
        fail(f"max tilt {r['max_tilt_deg']} deg: not a flying quadrotor")
    # Commands are clipped to v_max = 0.2: the vehicles track them with
    # overshoot (measured up to 0.31 m/s), but never run away (2 v_max).
    sp = [math.sqrt(float(x["vx"])**2 + float(x["vy"])**2 + float(x["vz"])**2) for x in rows]
    print(f"quadrotor: max true speed {max(sp):.3f} m/s (v_max 0.2)")
    if max(sp) > 0.2 * 2:
        fail(f"speed {max(sp)} far above v_max")
    # vehicle_state.csv, as `perimeter run` writes it for quadrotors: one row
    # per trajectory row (same t, id), unit quaternions with w >= 0, the tilt
    # their own (acos of R_33 from the quaternion), thrusts the sum of the
    # rotors', the command the one in force.
    vs = list(csv.DictReader(open(f"{run}/vehicle_state.csv")))
    if [(x["t"], x["id"]) for x in vs] != [(x["t"], x["id"]) for x in rows]:
        fail(f"vehicle_state.csv rows ({len(vs)}) do not match trajectory.csv's ({len(rows)})")
    worst_tilt = 0.0
    for x in vs:
        qx, qy, qz, qw = (float(x[k]) for k in ("qx", "qy", "qz", "qw"))
        if abs(qx * qx + qy * qy + qz * qz + qw * qw - 1) > 1e-9 or qw < 0:
            fail(f"vehicle_state.csv: not a unit quaternion with w >= 0: {x}")
        r33 = 1 - 2 * (qx * qx + qy * qy)
        tilt = math.degrees(math.acos(max(-1.0, min(1.0, r33))))
        if abs(tilt - float(x["tilt_deg"])) > 1e-6:
            fail(f"vehicle_state.csv: tilt {x['tilt_deg']} is not the quaternion's {tilt}")
        if abs(sum(float(x[k]) for k in ("f1", "f2", "f3", "f4")) - float(x["thrust"])) > 1e-9:
            fail(f"vehicle_state.csv: thrust is not the rotors' sum: {x}")
        worst_tilt = max(worst_tilt, tilt)
    if not (0.1 < worst_tilt <= r["max_tilt_deg"] + 1e-6):
        fail(f"vehicle_state.csv: max tilt {worst_tilt} deg against the summary's {r['max_tilt_deg']}")
    print(f"quadrotor: vehicle_state.csv {len(vs)} rows, max tilt {worst_tilt:.2f} deg")


def intruded(run, rid):
    """A fake pose of robot rid (stamp 1e6 s) was accepted: its agent hovered
    (its real poses now look older than the fake one) and the robot stood
    still to the end while the others kept moving."""
    rows, s = load(run)
    ev = events(run)
    hover = [float(e["t"]) for e in ev if e["event"] == "agent_hover" and int(e["id"]) == rid]
    t_end = max(float(r["t"]) for r in rows)
    tail = speeds(rows, rid, t_end - 1.0, t_end)
    others = [max(speeds(rows, i, t_end - 1.0, t_end)) for i in {int(r["id"]) for r in rows} if i != rid]
    print(f"intruded: robot {rid} hover events at {hover[:3]}, its speed over the last 1 s max {max(tail):.3g}, "
          f"others' max {min(others):.3g}..{max(others):.3g}")
    if not hover:
        fail(f"robot {rid}'s agent never hovered: the fake pose changed nothing")
    if max(tail) != 0.0:
        fail(f"robot {rid} still moved at the end")
    if min(others) < 0.05:
        fail("the other robots stopped too")


def not_intruded(run, rid):
    """The opposite of intruded(): robot rid still moved at the end."""
    rows, s = load(run)
    t_end = max(float(r["t"]) for r in rows)
    tail = speeds(rows, rid, t_end - 1.0, t_end)
    print(f"not intruded: robot {rid}'s speed over the last 1 s max {max(tail):.3g}, collisions {s['collisions']}")
    if max(tail) < 0.05:
        fail(f"robot {rid} stood still at the end, as an accepted fake pose would make it")
    if s["collisions"] != 0:
        fail("collision")


# ---- flight operations (docs/flying.md) ----
# The lab curve, independently of the C++ code: the paper's preset with
# e = -2.2, scaled by s = 1.3 (alpha_s(q) = s alpha(q / s), curve::scale_curve).
LAB_S, LAB_E = 1.3, -2.2


def lab_V(p):
    x, y, z = (c / LAB_S for c in p)
    a1 = LAB_S * (0.3 * x**4 - 0.03 * x**2 * y**2 + 0.3 * y**4 - 1)
    a2 = LAB_S * (z + 0.5 * (x**2 + y**2) + LAB_E)
    return a1 * a1 + a2 * a2


def by_time(rows):
    out = {}
    for r in rows:
        out.setdefault(float(r["t"]), {})[int(r["id"])] = r
    return out


def pos(r):
    return (float(r["x"]), float(r["y"]), float(r["z"]))


def state_events(run):
    """(t, id, state, reason) of every agent status change, from events.csv."""
    out = []
    for e in events(run):
        if e["event"].startswith("agent_") and ": " in e["detail"]:
            st, why = e["detail"].split(": ", 1)
            out.append((float(e["t"]), int(e["id"]), st, why))
    return out


def first(evs, rid, state, after=0.0, contains=""):
    for t, i, st, why in evs:
        if i == rid and st == state and t >= after and contains in why:
            return t, why
    return None


def ends_landed(rows, evs, ids):
    frames = by_time(rows)
    t_end = max(frames)
    for i in ids:
        z = float(frames[t_end][i]["z"])
        if z != 0.0:
            fail(f"robot {i} ends at z = {z}, not on the floor")
        last = [e for e in evs if e[1] == i]
        if not last or last[-1][2] != "idle":
            fail(f"robot {i}'s last state is {last[-1][2] if last else None}, not idle")


def flight(run, t_land):
    rows, s = load(run)
    evs = state_events(run)
    frames = by_time(rows)
    ids = sorted(frames[0.0])
    print(f"flight: collisions={s['collisions']} min_clearance={s['min_clearance']:.3f} "
          f"watchdog_stops={s['runtime']['watchdog_stops']} clock={s['runtime'].get('clock')} "
          f"offset={s['runtime'].get('stamp_offset')}")
    if s["collisions"] != 0 or s["min_clearance"] <= 0:
        fail("collision during the flight")
    for i in ids:
        if float(frames[0.0][i]["z"]) != 0.0:
            fail(f"robot {i} does not start on the floor")
        for st in ("takeoff", "hover", "goto_start", "at_start", "perimeter", "landing", "idle"):
            # The last robot to arrive may hand over in the same step (its
            # at_start then never shows in a status).
            if not first(evs, i, st) and not (st == "at_start" and i == ids[-1]):
                fail(f"robot {i} never was in state {st}")
    # One at a time: robot k's transit starts after robot k-1 reached its start.
    for a, b in zip(ids, ids[1:]):
        ta = (first(evs, a, "at_start") or first(evs, a, "perimeter"))[0]
        tb = first(evs, b, "goto_start", contains="flying to its start")[0]
        # (robot b goes when robot a is within 2 arrive_tolerance = 0.1 m of its start)
        pa = pos(frames[max(t for t in frames if t <= max(ta, tb) + 2.0)][a])
        pb = pos(frames[max(t for t in frames if t <= tb)][a])
        gap = math.dist(pa, pb)
        print(f"  robot {a} at its start at {ta:.2f} s, robot {b} leaves at {tb:.2f} s, robot {a} then {gap:.3f} m from it")
        if gap > 0.12:
            fail(f"robot {b} left while robot {a} was {gap:.3f} m from its start")
    # Converged before the land command: every V_i small (recomputed here).
    tl = max(t for t in frames if t <= t_land - 0.5)
    Vs = {i: lab_V(pos(frames[tl][i])) for i in ids}
    print(f"  V_i at t = {tl:.2f} s: " + ", ".join(f"{i}: {v:.2e}" for i, v in Vs.items()))
    if max(Vs.values()) > 1e-3:
        fail("the team did not converge before the land command")
    for i in ids:
        t_ld = first(evs, i, "landing", after=t_land - 0.1)
        t_idle = first(evs, i, "idle", after=t_land)
        if not t_ld or not t_idle:
            fail(f"robot {i} did not land on command")
        z0 = float(frames[max(t for t in frames if t <= t_ld[0])][i]["z"])
        # Stated: z / land_speed (0.4 m/s) plus the slow-down near the floor (< 0.5 s) plus latency.
        if t_idle[0] - t_ld[0] > z0 / 0.4 + 1.0:
            fail(f"robot {i} took {t_idle[0] - t_ld[0]:.2f} s to land from {z0:.2f} m")
    ends_landed(rows, evs, ids)


# [s] world time a loaded 2-core machine may add to a stated failsafe delay
# (an agent stalled for 0.6 s of wall time at --speed 5).
LOAD_SLACK = 3.0


def flight_failsafe(run, t_stop, sid, t_blackout, bid, pose_timeout):
    rows, s = load(run)
    evs = state_events(run)
    frames = by_time(rows)
    ids = sorted(frames[0.0])
    dt = 0.02
    print(f"failsafe: collisions={s['collisions']} min_clearance={s['min_clearance']:.3f}")
    if s["collisions"] != 0:
        fail("collision")
    # Emergency stop of robot sid: zero velocity from the first control instant
    # after the stop was seen, for stop_hover_time (1 s), then landing.
    es = first(evs, sid, "emergency_stop", after=t_stop - 0.05)
    if not es:
        fail(f"robot {sid} never reported emergency_stop")
    print(f"  robot {sid}: emergency_stop at {es[0]:.3f} s (operator at {t_stop} s)")
    if es[0] - t_stop > 0.25:
        fail(f"robot {sid} reported the stop {es[0] - t_stop:.3f} s after it was sent")
    still = [math.sqrt(sum(float(frames[t][sid][k])**2 for k in ("vx", "vy", "vz")))
             for t in frames if es[0] + dt + 0.02 <= t <= es[0] + 0.9]
    if not still or max(still) != 0.0:
        fail(f"robot {sid} moved after its stop (max {max(still) if still else None})")
    ld = first(evs, sid, "landing", after=es[0])
    # (stated 1 s; the upper slack covers a loaded machine stalling an agent:
    # once 2.7 s late at load average 12)
    if not ld or not (0.9 <= ld[0] - es[0] <= 1.0 + LOAD_SLACK):
        fail(f"robot {sid}'s landing after the stop at {ld}, expected 1 s later")
    # Robot bid's pose link killed: failsafe hover within pose_timeout (+ slack), landing 2 s later.
    fh = first(evs, bid, "failsafe_hover", after=t_blackout, contains="no own pose")
    if not fh:
        fail(f"robot {bid} never hovered for its lost pose")
    print(f"  robot {bid}: failsafe_hover at {fh[0]:.3f} s (link killed at {t_blackout} s): {fh[1]}")
    if not (t_blackout + pose_timeout - 0.05 <= fh[0] <= t_blackout + pose_timeout + 0.4):
        fail(f"robot {bid} hovered at {fh[0]}, expected about {t_blackout + pose_timeout}")
    ld1 = first(evs, bid, "landing", after=fh[0])
    print(f"  robot {sid}: landing {ld[0] - es[0]:.3f} s after its stop; robot {bid}: landing "
          f"{(ld1[0] - fh[0]) if ld1 else float('nan'):.3f} s after its hover")
    if not ld1 or not (1.9 <= ld1[0] - fh[0] <= 2.0 + LOAD_SLACK):
        fail(f"robot {bid}'s landing at {ld1}, expected hover_time = 2 s after the hover")
    # Geofence: at least one robot held for the fence and landed; no body
    # centre ever beyond the east wall.
    fenced = [i for i in ids if first(evs, i, "failsafe_hover", contains="geofence")]
    print(f"  geofence: robots {fenced} held for the fence")
    if not fenced:
        fail("no robot met the geofence")
    for i in fenced:
        gh = first(evs, i, "failsafe_hover", contains="geofence")
        gl = first(evs, i, "landing", after=gh[0])
        if not gl or not (1.9 <= gl[0] - gh[0] <= 2.0 + LOAD_SLACK):
            fail(f"robot {i}: landing at {gl} after its geofence hold at {gh[0]}")
    xmax = max(float(r["x"]) for r in rows)
    print(f"  max x = {xmax:.3f} m (wall at 1.9, margin 0.3)")
    if xmax > 1.9 - 0.3 + 0.05:
        fail(f"a robot went to x = {xmax}, beyond the fence's margin")
    ends_landed(rows, evs, ids)


def flight_stop(run, stop_txt, dt, status_txt):
    rows, s = load(run)
    # The injected future-stamped poses of robot 0: refused by every agent, counted.
    for line in open(status_txt).read().splitlines():
        if not line.startswith("robot "):
            continue
        fut = int(line.split(" future ")[1].split()[0])
        print(f"  {line.split(':')[0]}: {fut} future-stamped samples refused")
        if fut == 0:
            fail(f"{line.split(':')[0]} counted no refused future stamp: {line}")
    zs = [float(r["z"]) for r in rows if int(r["id"]) == 0]
    xs = [float(r["x"]) for r in rows if int(r["id"]) == 0]
    if min(zs) < 0.0 or max(abs(x - xs[0]) for x in xs) > 1e-9:
        fail("robot 0 moved sideways or below the floor: the fake pose reached its controller")
    evs = state_events(run)
    ids = sorted(by_time(rows)[0.0])
    text = open(stop_txt).read()
    reactions = {}
    for line in text.splitlines():
        if line.startswith("robot ") and "reaction" in line:
            rid = int(line.split()[1].rstrip(":"))
            reactions[rid] = float(line.split("reaction ")[1].split(" ms")[0]) / 1e3
    print(f"flight_stop: reactions [ms wall = ms world at x1]: " + ", ".join(f"{i}: {1e3 * r:.2f}" for i, r in sorted(reactions.items())))
    if sorted(reactions) != ids:
        fail(f"reactions for {sorted(reactions)}, expected every robot {ids}")
    if max(reactions.values()) > dt:
        fail(f"a reaction of {max(reactions.values())} s exceeds one control period ({dt} s)")
    for i in ids:
        if not first(evs, i, "emergency_stop"):
            fail(f"robot {i} never reported emergency_stop")
    ends_landed(rows, evs, ids)


# What an independent reader must see per profile (topic, upstream DDS type),
# for robot 0's vehicle (every robot has the same set under its name).
PROFILE_TOPICS = {
    "crazyswarm2": [
        ("rt/poses", "motion_capture_tracking_interfaces::msg::dds_::NamedPoseArray_"),
        ("rt/cf0/pose", "geometry_msgs::msg::dds_::PoseStamped_"),
        ("rt/cf0/cmd_velocity_world", "crazyflie_interfaces::msg::dds_::VelocityWorld_"),
        ("rq/cf0/takeoffRequest", "crazyflie_interfaces::srv::dds_::Takeoff_Request_"),
        ("rq/cf0/landRequest", "crazyflie_interfaces::srv::dds_::Land_Request_"),
        ("rq/cf0/notify_setpoints_stopRequest", "crazyflie_interfaces::srv::dds_::NotifySetpointsStop_Request_"),
        ("rr/cf0/takeoffReply", "crazyflie_interfaces::srv::dds_::Takeoff_Response_"),
        ("rr/cf0/landReply", "crazyflie_interfaces::srv::dds_::Land_Response_"),
    ],
    "px4": [
        ("rt/px4_0/fmu/out/vehicle_odometry", "px4_msgs::msg::dds_::VehicleOdometry_"),
        ("rt/px4_0/fmu/in/offboard_control_mode", "px4_msgs::msg::dds_::OffboardControlMode_"),
        ("rt/px4_0/fmu/in/trajectory_setpoint", "px4_msgs::msg::dds_::TrajectorySetpoint_"),
        ("rt/px4_0/fmu/in/vehicle_command", "px4_msgs::msg::dds_::VehicleCommand_"),
        ("rt/px4_0/fmu/out/vehicle_command_ack", "px4_msgs::msg::dds_::VehicleCommandAck_"),
        ("rt/px4_0/fmu/out/vehicle_status", "px4_msgs::msg::dds_::VehicleStatus_"),
    ],
    "mocap": [
        ("rt/mocap/poses", "geometry_msgs::msg::dds_::PoseArray_"),
        ("rt/perimeter/robot_0/cmd_vel", "geometry_msgs::msg::dds_::TwistStamped_"),
    ],
}

# The vehicle modes each stand-in must report for every robot (events.csv, event "vehicle").
PROFILE_VEHICLE = {
    "crazyswarm2": ["takeoff to z", "low-level setpoints", "land to z", "high-level landing done: motors off"],
    "px4": ["mode offboard", "armed", "mode land (NAV_LAND)", "landed: disarmed"],
    "mocap": [],
}


def profile(run, name, topics_txt, t_gust, t_ops, t_blackout, pose_timeout, ref, ref_t0):
    """runtime_profile_<name>: the combined flight of tests/runtime/runtime_test.sh;
    `ref`, `ref_t0`: `perimeter run` of the same scenario from its starts and
    from the fleet's state at the perimeter phase's start (phase_starts)."""
    rows, s = load(run)
    evs = state_events(run)
    frames = by_time(rows)
    ids = sorted(frames[0.0])
    print(f"profile {name}: {s['runtime'].get('profile')} collisions={s['collisions']} "
          f"min_clearance={s['min_clearance']:.3f} robots={ids}")
    if s["runtime"].get("profile") != name:
        fail(f"the world ran profile {s['runtime'].get('profile')}, not {name}")
    if len(ids) < 4 or s["collisions"] != 0 or s["min_clearance"] <= 0:
        fail("fewer than 4 robots, or a collision")
    # 1. The independent reader saw the upstream names and types.
    seen = set()
    for line in open(topics_txt).read().splitlines():
        parts = line.split()
        if len(parts) >= 2:
            seen.add((parts[0], parts[1]))
    for t in PROFILE_TOPICS[name]:
        if t not in seen:
            fail(f"the independent reader did not see {t[0]} as {t[1]} (saw {sorted(seen)})")
    print(f"  reader: {len(PROFILE_TOPICS[name])} upstream topics and types seen")
    # 2. Takeoff from the floor, to the starts, the perimeter, and convergence before the gust.
    for i in ids:
        if float(frames[0.0][i]["z"]) != 0.0:
            fail(f"robot {i} does not start on the floor")
        for st in ("takeoff", "hover", "goto_start", "perimeter"):
            if not first(evs, i, st):
                fail(f"robot {i} never was in state {st}")
    tc = max(t for t in frames if t <= t_gust - 0.5)
    Vs = {i: lab_V(pos(frames[tc][i])) for i in ids}
    print(f"  V_i at t = {tc:.2f} s: " + ", ".join(f"{i}: {v:.2e}" for i, v in Vs.items()))
    if max(Vs.values()) > 1e-3:
        fail("the team did not converge on the lab curve")
    versus_run(frames, evs, ref, ref_t0, tc)
    # 3. Geofence (robot 0 pushed out by the gust): hold at once, land after hover_time (2 s).
    gh = first(evs, 0, "failsafe_hover", after=t_gust, contains="geofence")
    if not gh:
        fail("robot 0 never held for the geofence")
    gl = first(evs, 0, "landing", after=gh[0])
    # How far beyond the fence's walls (box x -2..2, y -2.5..2) robot 0 ever was:
    # the gust keeps pushing until the world sees the hold, so a few cm at most.
    def outside(r):
        x, y = float(r["x"]), float(r["y"])
        return max(0.0, -2.0 - x, x - 2.0, -2.5 - y, y - 2.0)
    beyond = max(outside(r) for r in rows if int(r["id"]) == 0)
    calm = [float(e["t"]) for e in events(run) if e["event"] == "gust_end" and int(e["id"]) == 0]
    print(f"  robot 0: geofence hold at {gh[0]:.2f} s ({gh[1]}), landing {gl[0] - gh[0] if gl else float('nan'):.2f} s later, "
          f"gust ended at {calm[0] if calm else None}, at most {beyond:.3f} m beyond the fence walls")
    if not gl or not (1.9 <= gl[0] - gh[0] <= 2.0 + LOAD_SLACK):
        fail(f"robot 0's landing at {gl}, expected hover_time = 2 s after its hold")
    if not calm or calm[0] - gh[0] > LOAD_SLACK:
        fail("the world never saw robot 0's hold (the gust blew on)")
    # Held: beyond what the 0.8 m/s gust carried it until the world saw the
    # hold, it did not move out (its command is 0, then straight down).
    if beyond > 0.05 + 0.8 * max(0.0, calm[0] - gh[0]):
        fail(f"robot 0 went {beyond:.3f} m beyond the fence walls")
    # 4. Emergency stop of robot 2: at once, landing after stop_hover_time (1 s).
    es = first(evs, 2, "emergency_stop", after=t_ops - 0.05)
    ld = first(evs, 2, "landing", after=es[0]) if es else None
    print(f"  robot 2: emergency_stop at {es[0] if es else None}, landing {ld[0] - es[0] if ld else float('nan'):.2f} s later")
    if not es or es[0] - t_ops > 0.25:
        fail("robot 2 did not report the stop within 0.25 s")
    if not ld or not (0.9 <= ld[0] - es[0] <= 1.0 + LOAD_SLACK):
        fail(f"robot 2's landing at {ld}, expected 1 s after the stop")
    # 5. Robot 1 lands on command: landing at once, on the floor within z / land_speed + 1 s.
    l1 = first(evs, 1, "landing", after=t_ops - 0.05)
    i1 = first(evs, 1, "idle", after=t_ops)
    if not l1 or l1[0] - t_ops > 0.25 or not i1:
        fail(f"robot 1 did not land on command: landing {l1}, idle {i1}")
    z0 = float(frames[max(t for t in frames if t <= l1[0])][1]["z"])
    print(f"  robot 1: landing at {l1[0]:.2f} s from z = {z0:.2f} m, idle {i1[0] - l1[0]:.2f} s later")
    if i1[0] - l1[0] > z0 / 0.4 + 1.0 + LOAD_SLACK:
        fail("robot 1 took too long to land")
    # 6. Robot 3's link killed: hover after pose_timeout, landing after hover_time.
    fh = first(evs, 3, "failsafe_hover", after=t_blackout, contains="no own pose")
    ld3 = first(evs, 3, "landing", after=fh[0]) if fh else None
    print(f"  robot 3: failsafe_hover at {fh[0] if fh else None} (link killed at {t_blackout}), "
          f"landing {ld3[0] - fh[0] if ld3 else float('nan'):.2f} s later")
    if not fh or not (t_blackout + pose_timeout - 0.05 <= fh[0] <= t_blackout + pose_timeout + 0.4):
        fail("robot 3 did not hover for its lost link in time")
    if not ld3 or not (1.9 <= ld3[0] - fh[0] <= 2.0 + LOAD_SLACK):
        fail(f"robot 3's landing at {ld3}, expected 2 s after its hover")
    # 7. The stand-in vehicles went through their stack's modes.
    vev = [(int(e["id"]), e["detail"]) for e in events(run) if e["event"] == "vehicle"]
    for i in ids:
        for what in PROFILE_VEHICLE[name]:
            if not any(j == i and d.startswith(what) for j, d in vev):
                fail(f"vehicle {i} never reported '{what}' (stand-in events: {[d for j, d in vev if j == i]})")
    # 8. Bad input on robot 1's poses: counted by every agent, robot 1 flew on.
    for i in ids:
        log = open(f"{run}/logs/agent_{i}.log").read()
        line = [l for l in log.splitlines() if "refused samples:" in l]
        if not line:
            fail(f"agent {i} printed no refused-sample counts")
        counts = dict(zip(line[-1].split("refused samples: ")[1].split()[0:10:2],
                          map(int, line[-1].split("refused samples: ")[1].split()[1:10:2])))
        print(f"  agent {i}: refused {counts}")
        kinds = ["nan", "future", "stale", "malformed"] + (["unknown"] if name != "px4" else [])
        for k in kinds:
            if counts.get(k, 0) == 0:
                fail(f"agent {i} refused no {k} sample")
    if not first(evs, 1, "perimeter"):
        fail("robot 1 did not fly on after the bad samples")
    ends_landed(rows, evs, ids)


# `perimeter launch --profile P` against `perimeter run` of the same lab
# scenario (issue 17), over the perimeter phase of the combined flight (from
# the moment every robot is in state perimeter, t0, to just before the gust):
# - against `perimeter run` of the scenario itself, from its starts: the
#   fleet starts the phase where flight operations put it, each robot within
#   flight.arrive_tolerance (0.05 m) of its start, so distances may differ
#   by up to twice that; the time to converge (max V_i < 1e-3) within
#   VS_RUN_CONVERGE s;
# - against `perimeter run` from the fleet's own state at t0 (phase_starts):
#   the smallest distance within VS_T0_DISTANCE m, convergence within
#   VS_T0_CONVERGE s (the stand-in vehicles' response and the link's
#   latency are what remain).
# Measured on the 2-core VM, alone (docs/flying.md): from the starts 0.040 m
# and 0.8 s apart, from t0 0 m and 0.4 s apart, on the three profiles.
VS_RUN_DISTANCE, VS_RUN_CONVERGE = 0.1, 1.5
VS_T0_DISTANCE, VS_T0_CONVERGE = 0.01, 1.0


def phase_figures(frames, t0, t1):
    """Smallest pairwise distance and the first time (from t0) when every V_i < 1e-3, over [t0, t1]."""
    dmin, tconv = math.inf, None
    for t in sorted(frames):
        if t < t0 - 1e-9 or t > t1 + 1e-9:
            continue
        ps = [pos(r) for r in frames[t].values()]
        for a in range(len(ps)):
            for b in range(a + 1, len(ps)):
                dmin = min(dmin, math.dist(ps[a], ps[b]))
        if tconv is None and max(lab_V(p) for p in ps) < 1e-3:
            tconv = t - t0
    return dmin, tconv


def phase_start(frames, evs):
    """The first recorded frame at or after every robot entered state perimeter."""
    starts = [first(evs, i, "perimeter") for i in sorted(frames[0.0])]
    if not all(starts):
        fail("not every robot entered state perimeter")
    t0 = max(s[0] for s in starts)
    return min(t for t in frames if t >= t0 - 1e-9)


def phase_starts(run, scenario, out):
    """The scenario with the robots where the fleet was at the phase's start, and no flight: section."""
    frames = by_time(load(run)[0])
    t0 = phase_start(frames, state_events(run))
    text = open(scenario).read()
    robots = "".join(f"    - {{id: {i}, position: [{r['x']}, {r['y']}, {r['z']}]}}\n" for i, r in sorted(frames[t0].items()))
    text = re.sub(r"  robots:\n(    - .*\n)+", lambda m: "  robots:\n" + robots, text)
    text = re.sub(r"flight:\n(  .*\n)+", "", text)
    open(out, "w").write(text)


def versus_run(frames, evs, ref, ref_t0, t_end):
    t0 = phase_start(frames, evs)
    d, c = phase_figures(frames, t0, t_end)
    for label, folder, dtol, ctol in (("its starts", ref, VS_RUN_DISTANCE, VS_RUN_CONVERGE),
                                      ("the fleet's state at t0", ref_t0, VS_T0_DISTANCE, VS_T0_CONVERGE)):
        rd, rc = phase_figures(by_time(load(folder)[0]), 0.0, t_end - t0)
        print(f"  perimeter phase ({t_end - t0:.1f} s from t0 = {t0:.2f} s) against perimeter run from {label}: "
              f"smallest distance {d:.4f} m (run {rd:.4f} m), converged after {c} s (run {rc} s)")
        if c is None or rc is None:
            fail("the fleet or the run did not converge within the perimeter phase")
        if abs(d - rd) > dtol:
            fail(f"smallest distance {d:.4f} m, perimeter run's {rd:.4f} m: more than {dtol} m apart")
        if abs(c - rc) > ctol:
            fail(f"converged after {c:.2f} s, perimeter run after {rc:.2f} s: more than {ctol} s apart")


def gaps_over_time(run):
    """(t, gap_max_ratio, gap_min_ratio) rows of metrics.csv where measured."""
    out = []
    for r in csv.DictReader(open(f"{run}/metrics.csv")):
        if r["gap_max_ratio"] and r["gap_min_ratio"]:
            out.append((float(r["t"]), float(r["gap_max_ratio"]), float(r["gap_min_ratio"])))
    return out


def spacing(fleet, ref, tol_gap, tol_idle, tol_ref):
    """Even spacing over DDS (docs/spacing.md, "Fleet runtime"): the world's
    own surveillance figures (metrics::SurveillanceAccumulator on the true
    positions) show the uneven start evened out to L / N, the worst idle
    time since surveillance.from near L / (N v), and both as `perimeter run`
    of the same scenario measures them."""
    s = json.load(open(f"{fleet}/summary.json"))
    rs = json.load(open(f"{ref}/summary.json"))
    if s["collisions"] != 0:
        fail(f"{s['collisions']} collisions")
    w, rw = s.get("surveillance"), rs.get("surveillance")
    if not w or not rw:
        fail("no surveillance in summary.json (world or run)")
    g = gaps_over_time(fleet)
    if not g or g[0][1] < 1.15:
        fail(f"the start is not uneven in the world's metrics: {g[:1]}")
    print(f"fleet: gaps start {g[0][1]:.3f}/{g[0][2]:.3f}, end {w['gap_max_ratio']:.4f}/{w['gap_min_ratio']:.4f} of L/N; "
          f"max idle {w['max_idle']:.3f} s, ideal {w['ideal_idle']:.3f} s, mean speed {w['mean_speed']:.4f}")
    print(f"run:   gaps end {rw['gap_max_ratio']:.4f}/{rw['gap_min_ratio']:.4f}; max idle {rw['max_idle']:.3f} s, "
          f"ideal {rw['ideal_idle']:.3f} s, mean speed {rw['mean_speed']:.4f}")
    if not (w["gap_max_ratio"] <= 1 + tol_gap and w["gap_min_ratio"] >= 1 - tol_gap):
        fail(f"fleet gaps {w['gap_max_ratio']:.4f}/{w['gap_min_ratio']:.4f} not within {tol_gap} of L/N")
    if not (rw["gap_max_ratio"] <= 1 + tol_gap and rw["gap_min_ratio"] >= 1 - tol_gap):
        fail(f"run gaps {rw['gap_max_ratio']:.4f}/{rw['gap_min_ratio']:.4f} not within {tol_gap} of L/N")
    if abs(w["max_idle"] / w["ideal_idle"] - 1) > tol_idle:
        fail(f"fleet worst idle {w['max_idle']:.3f} s not within {tol_idle} of L/(N v) = {w['ideal_idle']:.3f} s")
    for k in ("max_idle", "mean_idle", "mean_speed"):
        if abs(w[k] / rw[k] - 1) > tol_ref:
            fail(f"fleet {k} {w[k]:.4f} vs run {rw[k]:.4f}: more than {tol_ref} apart")
    for k in ("gap_max_ratio", "gap_min_ratio"):
        if abs(w[k] - rw[k]) > tol_ref:
            fail(f"fleet {k} {w[k]:.4f} vs run {rw[k]:.4f}: more than {tol_ref} apart")


def spacing_kill(run, rid, t_kill, tol_gap):
    """One agent killed: its robot (world --on-watchdog land) leaves Gamma,
    its phase stops, and the three others re-space for N - 1 = 3: the
    world's gaps over the robots on watch (three, checked) within tol_gap of
    L / 3 at the end, after having been off by more (the hole it left)."""
    s = json.load(open(f"{run}/summary.json"))
    if s["collisions"] != 0:
        fail(f"{s['collisions']} collisions")
    rows = list(csv.DictReader(open(f"{run}/trajectory.csv")))
    z_kill = [float(r["z"]) for r in rows if int(r["id"]) == rid and abs(float(r["t"]) - t_kill) < 0.011]
    z_end = final_positions(rows)[rid][2]
    if not z_kill or z_end > z_kill[0] - 2.0:
        fail(f"robot {rid} did not leave Gamma (z {z_kill[:1]} at the kill, {z_end:.3f} at the end)")
    w = s["surveillance"]
    g = gaps_over_time(run)
    after = [x for x in g if t_kill + 4 <= x[0] <= t_kill + 8]
    worst = max(x[1] for x in after)
    print(f"killed {rid} at {t_kill}: gap max {worst:.3f} of L/3 after it left; end {w['gap_max_ratio']:.4f}/"
          f"{w['gap_min_ratio']:.4f}")
    if worst < 1 + 2 * tol_gap:
        fail(f"no hole after the kill (gap max {worst:.3f}): the test would not see a re-spacing")
    if not (w["gap_max_ratio"] <= 1 + tol_gap and w["gap_min_ratio"] >= 1 - tol_gap):
        fail(f"gaps {w['gap_max_ratio']:.4f}/{w['gap_min_ratio']:.4f} not within {tol_gap} of L/3 at the end")
    # The robot that left is the one off Gamma at the end, listed as in
    # `perimeter run`'s summary (metrics::list_non_converged), at its true
    # final position, still descending (the watchdog's landing at v_max, no
    # floor here): moving with V_i growing, "not_approaching".
    listed = {r["id"]: r for r in s.get("non_converged") or []}
    print(f"non_converged_count {s.get('non_converged_count')}: {sorted(listed)}")
    if s.get("converged") or s.get("non_converged_count") != 1 or list(listed) != [rid]:
        fail(f"expected robot {rid} alone not converged, got count {s.get('non_converged_count')}, ids {sorted(listed)}")
    nc = listed[rid]
    if abs(nc["position"][2] - z_end) > 1e-6 or nc["reason"] != "not_approaching" or not nc["V"] > nc["tail_V"] > 0:
        fail(f"robot {rid}'s non_converged entry {nc} is not its final state (z {z_end:.4f}, leaving Gamma)")


if __name__ == "__main__":
    cmd = sys.argv[1]
    if cmd == "spacing":
        spacing(sys.argv[2], sys.argv[3], float(sys.argv[4]), float(sys.argv[5]), float(sys.argv[6]))
        sys.exit(0)
    if cmd == "spacing_kill":
        spacing_kill(sys.argv[2], int(sys.argv[3]), float(sys.argv[4]), float(sys.argv[5]))
        sys.exit(0)
    if cmd == "converge":
        converge(sys.argv[2], sys.argv[3])
    elif cmd == "kill_restart":
        kill_restart(sys.argv[2], int(sys.argv[3]), float(sys.argv[4]), float(sys.argv[5]), float(sys.argv[6]))
    elif cmd == "blackout":
        blackout(sys.argv[2], int(sys.argv[3]), float(sys.argv[4]), float(sys.argv[5]), float(sys.argv[6]))
    elif cmd == "quadrotor":
        quadrotor(sys.argv[2])
    elif cmd == "not_intruded":
        not_intruded(sys.argv[2], int(sys.argv[3]))
    elif cmd == "intruded":
        intruded(sys.argv[2], int(sys.argv[3]))
    elif cmd == "no_collision":
        no_collision(sys.argv[2])
    elif cmd == "flight":
        flight(sys.argv[2], float(sys.argv[3]))
    elif cmd == "flight_failsafe":
        flight_failsafe(sys.argv[2], float(sys.argv[3]), int(sys.argv[4]), float(sys.argv[5]), int(sys.argv[6]), float(sys.argv[7]))
    elif cmd == "flight_stop":
        flight_stop(sys.argv[2], sys.argv[3], float(sys.argv[4]), sys.argv[5])
    elif cmd == "profile":
        profile(sys.argv[2], sys.argv[3], sys.argv[4], float(sys.argv[5]), float(sys.argv[6]), float(sys.argv[7]),
                float(sys.argv[8]), sys.argv[9], sys.argv[10])
    elif cmd == "phase_starts":
        phase_starts(sys.argv[2], sys.argv[3], sys.argv[4])
    else:
        fail(f"unknown check {cmd}")
    print("ok")
