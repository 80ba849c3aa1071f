# SPDX-License-Identifier: MIT
"""perimeter.read_trajectory (python/perimeter/trajectory.py over the C++
run-folder reader): trajectory.bin of `perimeter run --trajectory binary`
holds the same doubles, bit for bit, as trajectory.csv of the same run;
damaged files are errors naming the file, with the CLI's messages; the
arrays returned are Python's own and writable."""
import csv
import shutil

import numpy as np
import pytest

import perimeter
from conftest import SCENARIO_DIR


def run_both(cli, tmp_path, log_every):
    sc = SCENARIO_DIR / "fig6_6.yaml"
    for fmt in ("csv", "binary"):
        r = cli("run", sc, "--out", tmp_path / fmt, "--quiet", "--log-every", log_every, "--trajectory", fmt)
        assert r.returncode == 0, r.stderr
    return tmp_path / "csv" / "trajectory.csv", tmp_path / "binary" / "trajectory.bin"


def read_csv(path):
    rows = list(csv.reader(path.open()))
    assert rows[0] == ["t", "id", *perimeter.trajectory.FIELDS]
    return np.array([[float(x) for x in r] for r in rows[1:]])  # shortest round-trip text: exact doubles


def bits(a):
    return np.ascontiguousarray(a, dtype=np.float64).view(np.uint64)


@pytest.mark.parametrize("log_every", [1, 7])
def test_binary_equals_csv_of_the_same_run_bit_for_bit(cli, tmp_path, log_every):
    # Given the same scenario run with --trajectory csv and --trajectory binary
    csv_path, bin_path = run_both(cli, tmp_path, log_every)
    assert not (tmp_path / "binary" / "trajectory.csv").exists()
    a = read_csv(csv_path)
    tr = perimeter.read_trajectory(bin_path)
    n = len(tr.ids)
    a = a.reshape(-1, n, a.shape[1])
    T = a.shape[0]
    # 3000 steps of fig6_6: frames at steps 0, K, 2K, ... and the last (3000)
    expected_steps = sorted(set(range(0, 3001, log_every)) | {3000})
    assert T == len(expected_steps)
    assert tr.positions.shape == (T, n, 3) and tr.velocities.shape == (T, n, 3) and tr.phi.shape == (T, n)
    # Then every value has the same bits (signs of zeros included)
    np.testing.assert_array_equal(bits(tr.t), bits(a[:, 0, 0]))
    np.testing.assert_array_equal(np.broadcast_to(tr.ids, (T, n)), a[:, :, 1])
    np.testing.assert_array_equal(bits(tr.data), bits(a[:, :, 2:]))
    np.testing.assert_array_equal(bits(tr.lambda_), bits(a[:, :, 2 + 9]))
    # step is the simulation step index: t = step dt (dt = 0.02)
    np.testing.assert_array_equal(tr.step, expected_steps)
    np.testing.assert_allclose(tr.t, tr.step * 0.02, rtol=1e-12)
    # A run folder works as the path, and so does the numpy recipe of docs/run_folder.md
    assert len(perimeter.read_trajectory(bin_path.parent)) == T
    raw = np.fromfile(bin_path, dtype=np.uint8, count=48)
    h = int(raw[12:16].view("<u4")[0])
    N, F = (int(x) for x in raw[16:32].view("<u8"))
    mm = np.memmap(bin_path, mode="r", offset=h, shape=(F,),
                   dtype=[("t", "<f8"), ("step", "<u8"), ("data", "<f8", (N, 11))])
    np.testing.assert_array_equal(bits(mm["data"][:, :, 0:3]), bits(a[:, :, 2:5]))


def test_damaged_files_are_errors_naming_the_file(cli, tmp_path):
    _, bin_path = run_both(cli, tmp_path, 100)
    good = bin_path.read_bytes()
    bad = tmp_path / "bad.bin"
    bad.write_bytes(good[:-1])
    with pytest.raises(perimeter.InputError, match=r"bad\.bin: .* bytes, expected .* \(truncated or damaged\)"):
        perimeter.read_trajectory(bad)
    bad.write_bytes(b"t,id,x,y,z\n")
    with pytest.raises(ValueError, match=r"bad\.bin: not a trajectory\.bin file \(expected the magic bytes PERIMTRJ"):
        perimeter.read_trajectory(bad)
    bad.write_bytes(good[:24] + b"\xff" * 8 + good[32:])
    with pytest.raises(perimeter.TrajectoryFormatError, match="unfinished file"):
        perimeter.read_trajectory(bad)
    bad.write_bytes(good[:8] + b"\x02" + good[9:])
    with pytest.raises(ValueError, match="format version 2, expected 1"):
        perimeter.read_trajectory(bad)


def test_arrays_are_writable_copies_and_errors_are_the_clis(cli, tmp_path):
    # Given a binary run folder read twice
    _, bin_path = run_both(cli, tmp_path, 500)
    tr = perimeter.read_trajectory(bin_path)
    again = perimeter.read_trajectory(bin_path.parent)
    # Then every array is writable and owns its memory (no map of the file)
    for a in (tr.t, tr.step, tr.ids, tr.data):
        assert a.flags.writeable and a.flags.owndata
    assert tr.ids.dtype == np.int32 and tr.step.dtype == np.uint64 and tr.data.dtype == np.float64
    tr.positions[0, 0, 0] += 1.0  # a view of data: writes through
    assert tr.data[0, 0, 0] == again.data[0, 0, 0] + 1.0
    # A non-finite value (never written by a run) is the C++ reader's error, as the CLI's
    raw = bytearray(bin_path.read_bytes())
    h = int(np.frombuffer(raw[12:16], "<u4")[0])
    raw[h + 16:h + 24] = np.array([np.nan]).tobytes()  # frame 0, robot 0, x
    bad = tmp_path / "nan.bin"
    bad.write_bytes(bytes(raw))
    with pytest.raises(perimeter.TrajectoryFormatError, match=r"nan\.bin: frame 0: a value is not finite"):
        perimeter.read_trajectory(bad)
    run_dir = tmp_path / "nanrun"
    shutil.copytree(bin_path.parent, run_dir)
    shutil.copy(bad, run_dir / "trajectory.bin")
    r = cli("export", run_dir, "--mcap", tmp_path / "x.mcap")
    assert r.returncode == 2 and "frame 0: a value is not finite" in r.stderr


def read_side(path, names):
    rows = list(csv.DictReader(path.open()))
    return rows, np.array([[float(r[k]) for k in names] for r in rows])


@pytest.mark.parametrize("fmt", ["csv", "binary"])
def test_modulation_and_vehicle_state_are_merged_from_the_folder(cli, tmp_path, fmt):
    # Given a quadrotor run (fig8_quadrotor.yaml, 2 s) in either trajectory format
    out = tmp_path / fmt
    sc = tmp_path / "quad2.yaml"
    text = (SCENARIO_DIR / "fig8_quadrotor.yaml").read_text()
    assert "  duration: 60\n" in text
    sc.write_text(text.replace("  duration: 60\n", "  duration: 2\n"))
    r = cli("run", sc, "--out", out, "--quiet", "--log-every", "5", "--trajectory", fmt)
    assert r.returncode == 0, r.stderr
    tr = perimeter.read_trajectory(out)
    T, n = len(tr.t), len(tr.ids)
    # Then vehicles holds vehicle_state.csv row by row, bit for bit, in VEHICLE_FIELDS' order
    assert perimeter.trajectory.VEHICLE_FIELDS[:4] == ("qx", "qy", "qz", "qw")
    rows, vs = read_side(out / "vehicle_state.csv", perimeter.trajectory.VEHICLE_FIELDS)
    assert tr.vehicles.shape == (T, n, 18) and len(rows) == T * n
    np.testing.assert_array_equal(bits(tr.vehicles), bits(vs.reshape(T, n, 18)))
    assert [int(r["id"]) for r in rows[:n]] == list(tr.ids)
    np.testing.assert_array_equal(tr.vehicle("tilt_deg"), vs.reshape(T, n, 18)[:, :, 17])
    # and states holds modulation_state.csv's (names in STATES)
    mrows = list(csv.DictReader((out / "modulation_state.csv").open()))
    names = perimeter.trajectory.STATES
    expect = np.array([names.index(r["state"]) for r in mrows], dtype=np.uint8).reshape(T, n)
    np.testing.assert_array_equal(tr.states, expect)
    assert tr.states.dtype == np.uint8
    # A trajectory file read by its path has neither; a kinematic run no vehicles
    f = out / ("trajectory.bin" if fmt == "binary" else "trajectory.csv")
    alone = perimeter.read_trajectory(f)
    assert alone.states is None and alone.vehicles is None
    with pytest.raises(ValueError, match="no vehicle_state.csv"):
        alone.vehicle("qw")
    kin = tmp_path / "kin"
    assert cli("run", SCENARIO_DIR / "fig6_6.yaml", "--out", kin, "--quiet", "--log-every", "50").returncode == 0
    k = perimeter.read_trajectory(kin)
    assert k.vehicles is None and k.states.shape == (len(k.t), len(k.ids))
