# SPDX-License-Identifier: MIT
"""Reading a run folder's trajectory.bin (``perimeter run --trajectory binary``)
with numpy alone.

This file needs nothing but numpy: copy it anywhere and
``from trajectory import read_trajectory``. Inside the package it is
``perimeter.read_trajectory``. Layout (docs/run_folder.md): a header
(magic ``PERIMTRJ``, version 1, header size H, robots N, frames F, frame
size 16 + 88 N, 11 field names of 16 bytes), N int32 ids, padding to H, then
F frames of ``t`` (f64), ``step`` (u64) and N x 11 f64, all little-endian.
"""

import os as _os

import numpy as _np

FIELDS = ("x", "y", "z", "vx", "vy", "vz", "alpha1", "alpha2", "phi", "lambda", "rho")
MAGIC = b"PERIMTRJ"
_UNFINISHED = 2**64 - 1


try:  # inside the package: perimeter.InputError (a ValueError), as the C++ reader raises
    from ._perimeter import InputError as _Base
except ImportError:  # standalone, numpy only
    _Base = ValueError


class TrajectoryFormatError(_Base):
    """A file that is not a whole trajectory.bin (the message names it)."""


class Trajectory:
    """A trajectory.bin mapped into memory (nothing is read until used).

    t (F,) [s], step (F,) uint64, ids (N,) int32, data (F, N, 11) float64
    (a read-only memmap), and views: positions / velocities (F, N, 3),
    alpha1, alpha2, phi, lambda_, rho (F, N). ``field(name)`` gives any
    column by its name of trajectory.csv.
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


def _header(path):
    """(header_size, robots, frames, frame_size, ids) after every check of
    the file's shape (the same checks as the C++ reader)."""
    with open(path, "rb") as f:
        head = f.read(224)
        if len(head) < 8 or head[:8] != MAGIC:
            raise TrajectoryFormatError(f"{path}: not a trajectory.bin file (expected the magic bytes PERIMTRJ at offset 0)")
        if len(head) < 224:
            raise TrajectoryFormatError(f"{path}: truncated header ({len(head)} bytes, expected 224 or more)")
        fixed = _np.frombuffer(head, dtype=_np.dtype(
            [("magic", "S8"), ("version", "<u4"), ("header_size", "<u4"), ("robots", "<u8"), ("frames", "<u8"),
             ("frame_size", "<u8"), ("field_count", "<u4"), ("field_name_size", "<u4")]), count=1)[0]
        version = int(fixed["version"])
        if version != 1:
            raise TrajectoryFormatError(f"{path}: format version {version}, expected 1")
        h, n, frames, fs = (int(fixed["header_size"]), int(fixed["robots"]), int(fixed["frames"]),
                            int(fixed["frame_size"]))
        if int(fixed["field_count"]) != 11 or int(fixed["field_name_size"]) != 16:
            raise TrajectoryFormatError(f"{path}: header: expected 11 fields of 16-byte names")
        names = tuple(head[48 + 16 * k:64 + 16 * k].rstrip(b"\0").decode("ascii", "replace") for k in range(11))
        if names != FIELDS:
            raise TrajectoryFormatError(f"{path}: header: fields {','.join(names)}, expected {','.join(FIELDS)}")
        if n < 1 or h != (224 + 4 * n + 7) // 8 * 8 or fs != 16 + 88 * n:
            raise TrajectoryFormatError(f"{path}: header: header_size {h}, frame_size {fs} do not fit {n} robots")
        if frames == _UNFINISHED:
            raise TrajectoryFormatError(f"{path}: unfinished file (the frame count was never written)")
        size = _os.fstat(f.fileno()).st_size
        if size != h + frames * fs:
            raise TrajectoryFormatError(
                f"{path}: {size} bytes, expected {h} + {frames} frames x {fs} bytes (truncated or damaged)")
        ids = _np.frombuffer(f.read(4 * n), dtype="<i4").copy()
    return h, n, frames, fs, ids


def frame_dtype(robots):
    """The numpy dtype of one frame of `robots` robots."""
    return _np.dtype([("t", "<f8"), ("step", "<u8"), ("data", "<f8", (robots, 11))])


def read_trajectory(path):
    """Opens DIR/trajectory.bin (or a run folder holding one) as a Trajectory.

    The data are memory-mapped: a 10^6-robot run is read only where indexed.
    Raises TrajectoryFormatError (a ValueError; in the package a
    perimeter.InputError) naming the file when it is
    not a whole trajectory.bin (wrong magic or version, truncated, unfinished).
    """
    path = _os.fspath(path)
    if _os.path.isdir(path):
        path = _os.path.join(path, "trajectory.bin")
    h, n, frames, _, ids = _header(path)
    if frames == 0:
        mm = _np.zeros(0, dtype=frame_dtype(n))
    else:
        mm = _np.memmap(path, dtype=frame_dtype(n), mode="r", offset=h, shape=(frames,))
    return Trajectory(path, mm["t"], mm["step"], ids, mm["data"])
