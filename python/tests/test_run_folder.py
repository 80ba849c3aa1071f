# SPDX-License-Identifier: MIT
"""Run folders from Python: perimeter.run(..., out=DIR) writes the folder
`perimeter run --out DIR` writes (the same bytes but the wall clock), for
kinematic and quadrotor scenarios, in either trajectory format; the CLI's
plot and export read it; read_trajectory reads trajectory.csv and
trajectory.bin to the same doubles; what is not a run folder is an error
saying so and what is missing."""
import json
import shutil

import numpy as np
import pytest

import perimeter
from conftest import SCENARIO_DIR, cli_error_message

WALL = ("wall_seconds", "robot_steps_per_second", "vehicle_steps_per_second")
FILES = ("metrics.csv", "scenario.yaml", "modulation_state.csv")


def bits(a):
    return np.ascontiguousarray(a, dtype=np.float64).view(np.uint64)


def summary_without_wall(path):
    return {k: v for k, v in json.loads(path.read_text()).items() if k not in WALL}


@pytest.mark.parametrize("name, fmt, log_every", [("fig8_quadrotor.yaml", "csv", 10),
                                                  ("fig6_6.yaml", "binary", 7)])
def test_out_writes_the_clis_run_folder(name, fmt, log_every, cli, tmp_path):
    # Given a shipped scenario run by the CLI and by perimeter.run(out=...)
    path = SCENARIO_DIR / name
    r = cli("run", path, "--out", tmp_path / "cli", "--quiet", "--log-every", log_every, "--trajectory", fmt)
    assert r.returncode == 0, r.stderr
    sc = perimeter.load_scenario(path)
    res = perimeter.run(sc, log_every=log_every, out=tmp_path / "py", trajectory=fmt)
    # Then the two folders hold the same files, byte for byte (summary.json: but the wall clock)
    traj = "trajectory.bin" if fmt == "binary" else "trajectory.csv"
    names = sorted(p.name for p in (tmp_path / "cli").iterdir())
    assert names == sorted(p.name for p in (tmp_path / "py").iterdir())
    assert traj in names and "summary.json" in names
    for f in FILES + (traj,):
        assert (tmp_path / "py" / f).read_bytes() == (tmp_path / "cli" / f).read_bytes(), f
    assert summary_without_wall(tmp_path / "py" / "summary.json") == summary_without_wall(tmp_path / "cli" / "summary.json")
    # And the returned arrays are the folder's numbers, bit for bit
    tr = perimeter.read_trajectory(tmp_path / "cli")
    np.testing.assert_array_equal(bits(res.t), bits(tr.t))
    np.testing.assert_array_equal(res.ids, tr.ids)
    np.testing.assert_array_equal(bits(res.positions), bits(tr.positions))
    np.testing.assert_array_equal(bits(res.velocities), bits(tr.velocities))
    for key, attr in [("alpha1", "alpha1"), ("alpha2", "alpha2"), ("phi", "phi"), ("lambda", "lambda_"), ("rho", "rho")]:
        np.testing.assert_array_equal(bits(res.trajectory[key]), bits(getattr(tr, attr)), key)
    assert res.summary["model"] == sc.model
    if sc.model == "quadrotor":  # the per-vehicle tracking figures, as the CLI's summary.json
        assert len(res.summary["vehicles"]) == len(sc.robots)


def test_cli_plots_and_exports_a_folder_written_from_python(cli, tmp_path):
    # Given a quadrotor run written from Python, and the same run by the CLI
    path = SCENARIO_DIR / "fig8_quadrotor.yaml"
    sc = perimeter.load_scenario(path)
    res = perimeter.run(sc, log_every=25, out=tmp_path / "py")
    assert cli("run", path, "--out", tmp_path / "cli", "--quiet", "--log-every", 25).returncode == 0
    # When the CLI plots and exports it
    r = cli("plot", tmp_path / "py", "--format", "svg", "--quiet")
    assert r.returncode == 0, r.stderr
    # Then the figures drew this run: its frames and where each robot ended
    fig = json.loads((tmp_path / "py" / "figures.json").read_text())
    assert fig["robots"] == len(sc.robots) and fig["frames"] == len(res.t)
    np.testing.assert_array_equal(np.array(fig["figures"]["paths3d"]["ends"]), res.positions[-1])
    for f in ("paths3d.svg", "W.svg", "min_distance.svg", "sum_speed.svg", "modulation.svg"):
        assert (tmp_path / "py" / f).stat().st_size > 0, f
    # And its MCAP file is the CLI run's, byte for byte
    for d in ("py", "cli"):
        r = cli("export", tmp_path / d, "--mcap", tmp_path / f"{d}.mcap")
        assert r.returncode == 0, r.stderr
    assert (tmp_path / "py.mcap").read_bytes() == (tmp_path / "cli.mcap").read_bytes()


def test_trajectory_none_and_bad_arguments(tmp_path):
    sc = perimeter.load_scenario(SCENARIO_DIR / "fig6_2.yaml")
    res = perimeter.run(sc, log_every=100, out=tmp_path / "none", trajectory="none")
    assert sorted(p.name for p in (tmp_path / "none").iterdir()) == ["metrics.csv", "scenario.yaml", "summary.json"]
    assert res.positions.shape == (len(res.t), 2, 3)  # the arrays are still returned
    with pytest.raises(perimeter.TrajectoryFormatError,
                       match=r"none: no trajectory.csv nor trajectory.bin \(a run with `--trajectory none`"):
        perimeter.read_trajectory(tmp_path / "none")
    with pytest.raises(perimeter.InputError, match="trajectory: expected csv, binary or none"):
        perimeter.run(sc, out=tmp_path / "x", trajectory="parquet")
    assert not (tmp_path / "x").exists() or not any((tmp_path / "x").iterdir())


def test_read_trajectory_reads_csv_and_bin_to_the_same_doubles(cli, tmp_path):
    # Given one run written in both formats
    path = SCENARIO_DIR / "fig6_6.yaml"
    for fmt in ("csv", "binary"):
        assert cli("run", path, "--out", tmp_path / fmt, "--quiet", "--log-every", 50,
                   "--trajectory", fmt).returncode == 0
    a = perimeter.read_trajectory(tmp_path / "csv")
    b = perimeter.read_trajectory(tmp_path / "binary")
    # Then the folders read to the same arrays, bit for bit, steps included
    assert a.path.endswith("trajectory.csv") and b.path.endswith("trajectory.bin")
    np.testing.assert_array_equal(bits(a.data), bits(b.data))
    np.testing.assert_array_equal(bits(a.t), bits(b.t))
    np.testing.assert_array_equal(a.ids, b.ids)
    assert a.step.dtype == np.uint64 and list(a.step) == list(b.step) == list(range(0, 3001, 50))
    assert a.data.flags.writeable and a.positions.shape == (61, 6, 3)
    # The file itself also reads; outside a run folder there is no dt to count steps in
    alone = tmp_path / "alone"
    alone.mkdir()
    shutil.copy(tmp_path / "csv" / "trajectory.csv", alone / "t.csv")
    c = perimeter.read_trajectory(alone / "t.csv")
    assert c.step is None
    np.testing.assert_array_equal(bits(c.data), bits(b.data))


def test_not_a_run_folder_says_so_and_what_is_missing(tmp_path):
    with pytest.raises(perimeter.TrajectoryFormatError,
                       match=r"nowhere: not a run folder: no such file or folder"):
        perimeter.read_trajectory(tmp_path / "nowhere")
    with pytest.raises(ValueError, match=r"not a run folder: it has no scenario.yaml"):
        perimeter.read_trajectory(tmp_path)
    (tmp_path / "trajectory.csv").write_text("t,id,x,y,z,vx,vy,vz,alpha1,alpha2,phi,lambda\n")
    with pytest.raises(perimeter.TrajectoryFormatError, match=r"trajectory.csv:1: header: missing column 'rho'"):
        perimeter.read_trajectory(tmp_path / "trajectory.csv")


def test_out_respects_the_clis_output_limit(cli, tmp_path):
    # Given fig6_2 (2 robots, 3001 logged steps: about 1.2 MB of CSV) and a limit of 1 MB
    sc = perimeter.load_scenario(SCENARIO_DIR / "fig6_2.yaml")
    r = cli("run", SCENARIO_DIR / "fig6_2.yaml", "--out", tmp_path / "cli", "--max-output", "1M")
    assert r.returncode == 2
    cli_msg = cli_error_message(r.stderr)
    # When Python writes the same run folder under the same limit
    with pytest.raises(perimeter.InputError) as e:
        perimeter.run(sc, out=tmp_path / "py", max_output="1M")
    # Then it is refused before anything is written, with the CLI's figures in Python's spelling
    expect = (cli_msg.replace("perimeter run:", "perimeter.run:").replace("--max-output 1M", "max_output = '1M'")
              .replace("--trajectory binary", "trajectory='binary'").replace("--log-every ", "log_every=")
              .replace("--trajectory none", "trajectory='none'").replace("raise --max-output (none:", "raise max_output (None:"))
    assert str(e.value) == expect
    assert "trajectory='binary' (about" in expect and "log_every=2 (about" in expect
    assert not (tmp_path / "py").exists()
    # The default is the CLI's 1G; a number of bytes and None (no limit) work too
    with pytest.raises(perimeter.InputError, match=r"more than max_output = 1000000\.0; choose"):
        perimeter.run(sc, out=tmp_path / "py", max_output=1e6)
    with pytest.raises(perimeter.InputError, match=r"^max_output: expected a size such as '500M' or '2G' .*got 'lots'$"):
        perimeter.run(sc, out=tmp_path / "py", max_output="lots")
    res = perimeter.run(sc, out=tmp_path / "py", max_output=None, log_every=100)
    assert (tmp_path / "py" / "summary.json").exists() and res.summary["converged"]
    assert perimeter.run(sc, out=tmp_path / "bin", max_output="1M", trajectory="binary").summary["converged"]
