#!/usr/bin/env python3
# SPDX-License-Identifier: MIT
"""The README's "What the default run shows" block is what `perimeter run`
prints today: every line but the wall time and the folder name (which vary
from run to run) must match, so that the README cannot go stale.

    readme_default_run.py PERIMETER
"""
import pathlib
import re
import subprocess
import sys
import tempfile

ROOT = pathlib.Path(__file__).resolve().parents[2]
readme = (ROOT / "README.md").read_text()
m = re.search(r"## What the default run shows.*?```\n(.*?)```", readme, re.S)
if not m:
    sys.exit("readme_default_run: README.md has no 'What the default run shows' block")
shown = m.group(1).splitlines()

with tempfile.TemporaryDirectory() as tmp:
    r = subprocess.run([sys.argv[1], "run", "--out", tmp + "/run"], capture_output=True, text=True)
if r.returncode != 0:
    sys.exit(f"readme_default_run: perimeter run exited {r.returncode}: {r.stderr}")
printed = r.stdout.splitlines()


def stable(lines):
    return [l for l in lines if not l.lstrip().startswith(("wall time", "wrote "))]


if stable(shown) != stable(printed):
    print("README.md shows:\n  " + "\n  ".join(stable(shown)))
    print("perimeter run prints:\n  " + "\n  ".join(stable(printed)))
    sys.exit("readme_default_run: update the README's 'What the default run shows' block")
print(f"readme_default_run: {len(stable(shown))} lines of the README match `perimeter run`")
