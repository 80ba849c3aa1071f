# SPDX-License-Identifier: MIT
"""Reading a run folder's trajectory: trajectory.csv (``perimeter run``'s
default) or trajectory.bin (``--trajectory binary``).

``perimeter.read_trajectory`` calls the C++ reader of the run-folder module
(``src/perimeter/io/run_folder.hpp``: ``io::for_each_frame`` for
trajectory.csv, ``io::TrajectoryBinReader`` for trajectory.bin, the ones
that ``perimeter plot``, ``export`` and ``view`` use) through the extension
module, so that Python checks a file exactly as the CLI does. trajectory.bin's layout
(docs/run_folder.md): a header (magic ``PERIMTRJ``, version 1, header size
H, robots N, frames F, frame size 16 + 88 N, 11 field names of 16 bytes), N
int32 ids, padding to H, then F frames of ``t`` (f64), ``step`` (u64) and
N x 11 f64, all little-endian.
"""

import os as _os

import numpy as _np

from . import _perimeter
from ._perimeter import InputError as _Base

FIELDS = tuple(_perimeter._run_folder.TRAJECTORY_FIELDS)
#: vehicle_state.csv's columns after t and id (Trajectory.vehicles' last axis).
VEHICLE_FIELDS = tuple(_perimeter._run_folder.VEHICLE_FIELDS)
#: Trajectory.states' values: control::ModulationState (Defs 4-6).
STATES = ("free", "yielding", "emergency")
MAGIC = b"PERIMTRJ"


class TrajectoryFormatError(_Base):
    """A folder that is not a run folder, or a file that is not a whole
    trajectory.csv / trajectory.bin (the message names it and what is missing)."""


class Trajectory:
    """A run's trajectory (trajectory.csv or trajectory.bin) read into memory.

    path: the file read; t (F,) [s], step (F,) uint64 (the step index, t =
    step dt; for trajectory.csv outside a run folder, None: no dt to count
    in), ids (N,) int32, data (F, N, 11) float64 (writable arrays that
    Python owns; the same doubles from either format), and views of data: positions /
    velocities (F, N, 3), alpha1, alpha2, phi, lambda_, rho (F, N).
    ``field(name)`` gives any column by its name of trajectory.csv.

    Read from a run folder, the files beside the trajectory are merged row
    by row: states (F, N) uint8, the controller's modulation state of each
    robot at each frame (modulation_state.csv: 0 free, 1 yielding, 2
    emergency, see STATES), and for quadrotor runs vehicles (F, N, 18),
    vehicle_state.csv's columns (VEHICLE_FIELDS: attitude quaternion qx qy
    qz qw, body rates, thrusts, the command in force, tracking errors,
    tilt); ``vehicle(name)`` gives one of them (F, N). None when the folder
    has no such file (older folders, kinematic runs, a file read by its path).
    """

    def __init__(self, path, t, step, ids, data, states=None, vehicles=None):
        self.path, self.t, self.step, self.ids, self.data = path, t, step, ids, data
        self.states, self.vehicles = states, vehicles

    def vehicle(self, name):
        if self.vehicles is None:
            raise ValueError(f"{self.path}: no vehicle_state.csv beside it (a quadrotor run writes one)")
        return self.vehicles[:, :, VEHICLE_FIELDS.index(name)]

    @property
    def positions(self):
        return self.data[:, :, 0:3]

    @property
    def velocities(self):
        return self.data[:, :, 3:6]

    def field(self, name):
        return self.data[:, :, FIELDS.index(name)]

    alpha1 = property(lambda self: self.field("alpha1"))
    alpha2 = property(lambda self: self.field("alpha2"))
    phi = property(lambda self: self.field("phi"))
    lambda_ = property(lambda self: self.field("lambda"))
    rho = property(lambda self: self.field("rho"))

    def __len__(self):
        return len(self.t)

    def __repr__(self):
        return f"Trajectory({self.path!r}, frames={len(self.t)}, robots={len(self.ids)})"


def frame_dtype(robots):
    """The numpy dtype of one frame of `robots` robots (for np.memmap of the file)."""
    return _np.dtype([("t", "<f8"), ("step", "<u8"), ("data", "<f8", (robots, len(FIELDS)))])


def read_trajectory(path):
    """Reads a run folder's trajectory (trajectory.bin if it has one, else
    trajectory.csv, as `perimeter plot` does), or a trajectory file given by
    its path (.bin: trajectory.bin's format, anything else: trajectory.csv's),
    as a Trajectory.

    Raises TrajectoryFormatError (a perimeter.InputError, a ValueError)
    naming the path: "not a run folder" and what is missing (no such
    folder, no scenario.yaml, no trajectory file: a `--trajectory none`
    run), or a file that is not a whole trajectory (wrong magic or version,
    truncated, unfinished, a malformed row, a non-finite value): the C++
    reader's message, the CLI's text.
    """
    path = _os.fspath(path)
    try:
        file, t, step, ids, data, states, vehicles = _perimeter._read_trajectory(path)
    except TrajectoryFormatError:
        raise
    except _Base as e:
        raise TrajectoryFormatError(str(e)) from None
    return Trajectory(file, t, step, ids, data, states, vehicles)
