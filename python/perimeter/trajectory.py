# SPDX-License-Identifier: MIT
"""Reading a run folder's trajectory.bin (``perimeter run --trajectory binary``).

``perimeter.read_trajectory`` calls the C++ reader of the run-folder module
(``src/perimeter/io/run_folder.hpp``: ``io::TrajectoryBinReader``, the one
that ``perimeter plot``, ``export`` and ``view`` use) through the extension
module, so that Python checks a file exactly as the CLI does. Layout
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
    """A file that is not a whole trajectory.bin (the message names it)."""


class Trajectory:
    """A trajectory.bin read into memory.

    t (F,) [s], step (F,) uint64, ids (N,) int32, data (F, N, 11) float64
    (writable arrays that Python owns), and views of data: positions /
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
    """Reads DIR/trajectory.bin (or a run folder holding one) as a Trajectory.

    Raises TrajectoryFormatError (a perimeter.InputError, a ValueError)
    naming the file when it is not a whole trajectory.bin (wrong magic or
    version, truncated, unfinished, a non-finite value): the C++ reader's
    message, the CLI's text.
    """
    path = _os.fspath(path)
    if _os.path.isdir(path):
        path = _os.path.join(path, _perimeter._run_folder.TRAJECTORY_BIN)
    try:
        t, step, ids, data = _perimeter._read_trajectory_bin(path)
    except TrajectoryFormatError:
        raise
    except _Base as e:
        raise TrajectoryFormatError(str(e)) from None
    return Trajectory(path, t, step, ids, data)
