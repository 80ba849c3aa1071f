# SPDX-License-Identifier: MIT
"""Shared fixtures. The tests run on the BUILD TREE's package (ctest sets
PYTHONPATH=<build>/python and PERIMETER_PY_BUILD_DIR); an installed copy
elsewhere would make the first assertion below fail."""
import os
import pathlib
import subprocess

import pytest

import perimeter

SOURCE_DIR = pathlib.Path(os.environ.get("PERIMETER_SOURCE_DIR", pathlib.Path(__file__).resolve().parents[2]))
REFERENCE_DIR = SOURCE_DIR / "tests" / "reference"
SCENARIO_DIR = SOURCE_DIR / "scenarios"

_build = os.environ.get("PERIMETER_PY_BUILD_DIR")
if _build:
    assert pathlib.Path(perimeter.__file__).resolve().parent == pathlib.Path(_build).resolve(), (
        f"perimeter imported from {perimeter.__file__}, not from the build tree {_build}")


def cli_path():
    p = os.environ.get("PERIMETER_CLI")
    if not p:
        pytest.skip("PERIMETER_CLI not set (run through ctest)")
    return p


@pytest.fixture
def cli():
    """Runs `perimeter ARGS...` and returns the CompletedProcess (text)."""
    exe = cli_path()

    def run(*args, check=False):
        return subprocess.run([exe, *map(str, args)], capture_output=True, text=True, check=check)

    return run


def cli_error_message(stderr: str) -> str:
    """The message of the CLI's `error: <message>` (which may span lines)."""
    i = stderr.index("error: ")
    return stderr[i + len("error: "):].rstrip("\n")
