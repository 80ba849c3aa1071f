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
    """

    def __init__(self, path, t, step, ids, data):
        self.path, self.t, self.step, self.ids, self.data = path, t, step, ids, data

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
        file, t, step, ids, data = _perimeter._read_trajectory(path)
    except TrajectoryFormatError:
        raise
    except _Base as e:
        raise TrajectoryFormatError(str(e)) from None
    return Trajectory(file, t, step, ids, data)
