# SPDX-License-Identifier: MIT
"""The simulator from Python: run() equals `perimeter run`'s run folder bit
for bit (trajectory.csv, metrics.csv, summary.json; kinematic and quadrotor
scenarios), manual stepping with
compute_commands / advance equals run(), dict scenarios equal their YAML."""
import csv
import json

import numpy as np
import pytest

import perimeter
from conftest import SCENARIO_DIR

SCENARIOS = ["fig6_6.yaml", "fig6_4_r14.yaml", "crowded_8.yaml"]
# The quadrotor pipeline (Sec. 5.2) once: 1 s of the 2 cores' budget per run
CASES = [(n, k) for n in SCENARIOS for k in (1, 7)] + [("fig8_quadrotor.yaml", 7)]


def read_run_folder(d, n):
    rows = list(csv.reader((d / "trajectory.csv").open()))
    assert rows[0] == ["t", "id", "x", "y", "z", "vx", "vy", "vz", "alpha1", "alpha2", "phi", "lambda", "rho"]
    a = np.array([[float(x) for x in r] for r in rows[1:]])  # shortest round-trip text: exact doubles
    a = a.reshape(-1, n, a.shape[1])
    m = list(csv.reader((d / "metrics.csv").open()))
    # The paper's figures, then the surveillance columns appended by issue 16.
    assert m[0] == ["t", "W", "min_distance", "min_clearance", "sum_speed", "max_idle", "gap_max_ratio", "gap_min_ratio"]
    mm = np.array([[float(x) if x != "" else np.inf for x in r[:5]] for r in m[1:]])
    return a, mm, json.loads((d / "summary.json").read_text())


@pytest.mark.parametrize("name, log_every", CASES)
def test_run_equals_cli_run_folder_bit_for_bit(name, log_every, tmp_path, cli):
    # Given a shipped scenario, run by the CLI and by the binding
    path = SCENARIO_DIR / name
    r = cli("run", path, "--out", tmp_path / "run", "--quiet", "--log-every", log_every)
    assert r.returncode == 0, r.stderr
    sc = perimeter.load_scenario(str(path))
    res = perimeter.run(sc, log_every=log_every)
    n = len(sc.robots)
    traj, metrics, summary = read_run_folder(tmp_path / "run", n)
    # Then every logged number is the same double
    T = traj.shape[0]
    assert res.positions.shape == (T, n, 3) and res.alpha1.shape == (T, n)
    np.testing.assert_array_equal(res.t, traj[:, 0, 0])
    np.testing.assert_array_equal(np.broadcast_to(res.ids, (T, n)), traj[:, :, 1])
    np.testing.assert_array_equal(res.positions, traj[:, :, 2:5])
    np.testing.assert_array_equal(res.velocities, traj[:, :, 5:8])
    for k, key in enumerate(["alpha1", "alpha2", "phi", "lambda", "rho"]):
        np.testing.assert_array_equal(res.trajectory[key], traj[:, :, 8 + k])
    np.testing.assert_array_equal(res.lambda_, res.trajectory["lambda"])
    np.testing.assert_array_equal(res.metrics["t"], metrics[:, 0])
    # The binding runs `perimeter run`'s engine (sim::SwarmEngine): the team
    # sums (W, sum of speeds, summed in the engine's order) too are the same doubles.
    for k, key in enumerate(["W", "min_distance", "min_clearance", "sum_speed"]):
        np.testing.assert_array_equal(res.metrics[key], metrics[:, 1 + k])
    # And the summary is summary.json's content (but the wall clock)
    for key, value in res.summary.items():
        if key in ("wall_seconds", "robot_steps_per_second", "vehicle_steps_per_second"):
            continue
        assert value == summary[key], key
    # The logged steps: 0, K, 2K, ... and the last
    steps = sc.simulation.steps()
    expected_k = sorted(set(range(0, steps + 1, log_every)) | {steps})
    np.testing.assert_array_equal(res.t, np.array(expected_k) * sc.simulation.dt)


def test_manual_stepping_equals_run():
    # Given the six-robot paper team
    sc = perimeter.load_scenario(str(SCENARIO_DIR / "fig6_6_r14.yaml"))
    res = perimeter.run(sc)
    swarm = perimeter.KinematicSwarm(sc)
    dt = sc.simulation.dt
    # When stepped by hand: commands from a frozen snapshot, then everybody moves
    for k in range(sc.simulation.steps() + 1):
        m, touching = swarm.compute_commands(k * dt)
        # Then each state is the run's, bit for bit
        np.testing.assert_array_equal(swarm.positions, res.positions[k])
        np.testing.assert_array_equal(swarm.velocities, res.velocities[k])
        assert m.W == res.metrics["W"][k] and m.sum_speed == res.metrics["sum_speed"][k]
        assert touching == []
        if k < 3:
            outs = swarm.outputs
            assert [o.phi for o in outs] == list(res.phi[k])
        swarm.advance(dt)
    # Zero-order hold, eq. (1): q_{k+1} = q_k + dt v_k exactly
    np.testing.assert_array_equal(res.positions[1:], res.positions[:-1] + dt * res.velocities[:-1])


def test_run_kinematic_on_a_swarm_equals_run():
    sc = perimeter.load_scenario(str(SCENARIO_DIR / "fig6_4.yaml"))
    a = perimeter.run(sc, log_every=10)
    swarm = perimeter.KinematicSwarm(sc.controller(), sc.robots)
    b = perimeter.run_kinematic(swarm, sc.simulation, log_every=10)
    np.testing.assert_array_equal(a.positions, b.positions)
    for key in ("converged", "final_W", "min_distance", "collisions", "deadlock", "steps"):
        assert a.summary[key] == b.summary[key]
    assert b.summary["converged"] is True and b.summary["collisions"] == 0


def test_crowded_team_deadlocks_and_paper_team_converges():
    crowded = perimeter.run(perimeter.load_scenario(str(SCENARIO_DIR / "crowded_8.yaml")), log_every=100)
    assert crowded.summary["deadlock"] is True and crowded.summary["converged"] is False
    six = perimeter.run(perimeter.load_scenario(None), log_every=100)  # the built-in default
    assert six.summary["converged"] is True and six.summary["collisions"] == 0
    assert six.metrics["W"][-1] < 1e-4 < six.metrics["W"][0]


def test_dict_scenario_equals_its_yaml_file():
    d = {
        "name": "from_dict",
        "curve": {"alpha1": "x^2/4 + y^2 - 1", "phi": "0.5*sin(x) + 0.2*y", "sigma": 1},
        "team": {
            "augmented_radius": 0.6,
            "epsilon": 0.1,
            "defaults": {"radius": 0.3, "sensing_radius": 1.4},
            "robots": [{"id": 0, "position": np.array([2.6, 0.1, -0.5])},
                       {"id": 1, "position": [-2.6, 0.0, -0.5], "radius": 0.25, "sensing_radius": 1.5}],
            "generate": {"layout": "ring", "count": 3, "radius": 4.0, "center": [0, 0, -1], "first_id": 10},
        },
        "control": {"v_max": 0.2, "saturation": "clip"},
        "simulation": {"dt": 0.02, "duration": 2.0},
    }
    sc = perimeter.load_scenario(d)
    assert sc.name == "from_dict" and list(sc.ids) == [0, 1, 10, 11, 12]
    assert sc.robots[0].position[1] == 0.1 and sc.robots[1].params.radius == 0.25
    # The resolved YAML reads back to the same run, bit for bit
    again = perimeter.load_scenario(sc.to_yaml())
    np.testing.assert_array_equal(perimeter.run(sc).positions, perimeter.run(again).positions)
    # Errors in a dict name the field as for a file
    bad = dict(d, team=dict(d["team"], augmented_radius="big"))
    with pytest.raises(perimeter.InputError, match=r"^<dict>:\d+:\d+: team.augmented_radius: expected a number"):
        perimeter.load_scenario(bad)


@pytest.mark.parametrize("name", ["fig6_6.yaml", "fig8_quadrotor.yaml", "crowded_8.yaml", "../examples/lab/lab_ellipse5.yaml",
                                  "../examples/spacing/paper4_spaced.yaml"])
def test_to_dict_and_both_yaml_styles_read_back_to_the_same_scenario(name):
    # Given a shipped scenario (kinematic, quadrotor, flight, spacing)
    sc = perimeter.load_scenario(str(SCENARIO_DIR / name))
    full = sc.to_yaml()
    # When it is written as a dict (one field list: the YAML's keys and values) or minimal YAML
    d = sc.to_dict()
    assert d["team"]["augmented_radius"] == sc.team.augmented_radius
    assert d["simulation"]["model"] == sc.model
    assert len(d["team"]["robots"]) == len(sc.robots)
    minimal = sc.to_yaml(style="minimal")
    # Then every form reads back to the same resolved scenario
    assert perimeter.load_scenario(d).to_yaml() == full
    assert perimeter.load_scenario(minimal).to_yaml() == full
    assert len(minimal) < len(full)
    # A changed value in the dict is read as such (the full form holds resolved values:
    # spacing.max_speed = v_max, so a lower v_max alone would be refused)
    d["simulation"]["duration"] = 1.5
    assert perimeter.load_scenario(d).simulation.duration == 1.5


def test_to_yaml_style_is_checked():
    with pytest.raises(ValueError, match="style: expected 'full' or 'minimal', got 'short'"):
        perimeter.load_scenario(None).to_yaml(style="short")
