# SPDX-License-Identifier: MIT
"""Bad input raises perimeter.InputError (a ValueError) whose message is the
CLI's `error: <message>` text, for the same file."""
import numpy as np
import pytest

import perimeter
from conftest import REFERENCE_DIR, cli_error_message

GOOD = """curve:
  preset: paper
team:
  augmented_radius: 0.6
  robots:
    - {id: 0, position: [2.6, 0, -0.5]}
    - {id: 1, position: [-2.6, 0, -0.5]}
simulation:
  duration: 1
"""

BAD = {
    "wrong_type": GOOD.replace("augmented_radius: 0.6", "augmented_radius: big"),
    "quoted_number": GOOD.replace("augmented_radius: 0.6", 'augmented_radius: "0.6"'),
    "unknown_key": GOOD.replace("  preset: paper", "  preset: paper\n  colour: red"),
    "bad_expression": GOOD.replace("  preset: paper", '  alpha1: "x^2 + * y"\n  phi: "0"'),
    "uses_z": GOOD.replace("  preset: paper", '  alpha1: "x^2 + z"\n  phi: "0"'),
    "negative_epsilon": GOOD.replace("augmented_radius: 0.6", "augmented_radius: 0.6\n  epsilon: -1"),
    "duplicate_id": GOOD.replace("{id: 1,", "{id: 0,"),
    "overlap": GOOD.replace("[-2.6, 0, -0.5]", "[2.7, 0, -0.5]"),
    "nan": GOOD.replace("duration: 1", "duration: .nan"),
    "unknown_preset": GOOD.replace("preset: paper", "preset: circle"),
    "not_yaml": "curve: [1, 2\n",
    "sigma_zero": GOOD.replace("  preset: paper", '  alpha1: "x^2 + y^2 - 4"\n  phi: "0"\n  sigma: 0'),
}


@pytest.mark.parametrize("case", sorted(BAD))
def test_scenario_errors_match_cli(case, tmp_path, cli):
    # Given a bad scenario file
    path = tmp_path / f"{case}.yaml"
    path.write_text(BAD[case])
    # When the CLI and the binding read it
    r = cli("run", path, "--out", tmp_path / "out", "--quiet")
    assert r.returncode == 2, (r.returncode, r.stderr)
    with pytest.raises(perimeter.InputError) as e:
        perimeter.load_scenario(str(path))
    # Then the exception's message is the CLI's, character for character
    assert str(e.value) == cli_error_message(r.stderr)
    assert isinstance(e.value, ValueError)
    assert str(path) in str(e.value)  # names the file


@pytest.mark.parametrize("case", ["wrong_type", "unknown_key", "bad_expression"])
def test_yaml_text_errors_name_the_source(case):
    with pytest.raises(perimeter.InputError) as e:
        perimeter.parse_scenario(BAD[case], "mine.yaml")
    assert str(e.value).startswith("mine.yaml:")


def test_good_file_loads(tmp_path):
    path = tmp_path / "good.yaml"
    path.write_text(GOOD)
    sc = perimeter.load_scenario(path)  # os.PathLike
    assert list(sc.ids) == [0, 1] and sc.simulation.steps() == 50


POSITIONS_BAD = {
    "header": "id,x,y\n0,2.6,0\n1,-2.6,0\n",
    "missing": "id,x,y,z\n0,2.6,0,-0.5\n",
    "unknown_id": "id,x,y,z\n0,2.6,0,-0.5\n7,-2.6,0,-0.5\n",
    "not_number": "id,x,y,z\n0,2.6,0,-0.5\n1,abc,0,-0.5\n",
    "overlap": "id,x,y,z\n0,2.6,0,-0.5\n1,2.61,0,-0.5\n",
}


@pytest.mark.parametrize("case", sorted(POSITIONS_BAD))
def test_positions_errors_match_cli(case, tmp_path, cli):
    sc_path = tmp_path / "s.yaml"
    sc_path.write_text(GOOD)
    pos = tmp_path / f"{case}.csv"
    pos.write_text(POSITIONS_BAD[case])
    r = cli("control", "--scenario", sc_path, "--positions", pos)
    assert r.returncode == 2, r.stderr
    sc = perimeter.load_scenario(str(sc_path))
    with pytest.raises(perimeter.InputError) as e:
        perimeter.control_step(sc, str(pos))
    assert str(e.value) == cli_error_message(r.stderr)


def test_undefined_curve_mid_run_matches_cli(tmp_path, cli):
    # sqrt(x + 1.5) is undefined once a robot on the ellipse crosses x = -1.5: the run stops with exit 2
    text = GOOD.replace("  preset: paper", '  alpha1: "x^2/4 + y^2 - 1"\n  phi: "sqrt(x + 1.5)"').replace(
        "[-2.6, 0, -0.5]", "[0, 1.8, -0.5]").replace("duration: 1", "duration: 60")
    path = tmp_path / "undefined.yaml"
    path.write_text(text)
    r = cli("run", path, "--out", tmp_path / "out", "--quiet")
    sc = perimeter.load_scenario(str(path))
    if r.returncode == 0:
        pytest.fail("expected the run to stop: " + r.stdout)
    assert r.returncode == 2
    with pytest.raises(perimeter.InputError) as e:
        perimeter.run(sc)
    assert str(e.value) == cli_error_message(r.stderr)


def test_kinematic_swarm_refuses_a_quadrotor_scenario():
    quad = perimeter.load_scenario(GOOD + "  model: quadrotor\n")
    assert quad.model == "quadrotor"
    with pytest.raises(perimeter.InputError, match="simulation.model: 'quadrotor': KinematicSwarm is eq. \\(1\\) only"):
        perimeter.KinematicSwarm(quad)
    with pytest.raises(ValueError, match=r"use perimeter.run\(scenario\) to fly this scenario"):
        perimeter.KinematicSwarm(quad)
    # perimeter.run flies it through the Sec. 5.2 pipeline (test_sim.py: bit for bit the CLI's run)
    assert perimeter.run(quad, log_every=50).summary["model"] == "quadrotor"
    # The team itself can still be flown kinematically, on request.
    swarm = perimeter.KinematicSwarm(quad.controller(), quad.robots)
    assert swarm.size() == 2


def test_api_argument_errors():
    with pytest.raises(perimeter.InputError, match="log_every: expected an integer >= 1, got 0"):
        perimeter.run(perimeter.load_scenario(GOOD), log_every=0)
    with pytest.raises(perimeter.InputError, match="scenario: expected a path, YAML text or a dict"):
        perimeter.load_scenario(3.5)
    with pytest.raises(perimeter.InputError, match=r"positions: expected one row per robot of the scenario \(2\), got 1"):
        perimeter.control_step(perimeter.load_scenario(GOOD), np.zeros((1, 3)))
    with pytest.raises(perimeter.InputError, match="dt: expected a finite number > 0"):
        perimeter.step(perimeter.QuadrotorParams(), perimeter.QuadrotorState(), np.zeros(4), -1.0)
    with pytest.raises(perimeter.InputError, match="mass"):
        p = perimeter.QuadrotorParams()
        p.mass = -1
        p.validate()
