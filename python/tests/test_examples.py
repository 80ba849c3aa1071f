# SPDX-License-Identifier: MIT
"""examples/ run as a user runs them (Debian's python3, the build tree's
package) and print what they claim; each also asserts its own results."""
import os
import subprocess
import sys

import numpy as np

import perimeter
from conftest import SOURCE_DIR

EXAMPLES = SOURCE_DIR / "examples"


def run_example(name, *args):
    env = dict(os.environ)
    r = subprocess.run([sys.executable, str(EXAMPLES / name), *args], capture_output=True, text=True, env=env,
                       timeout=120)
    assert r.returncode == 0, r.stdout + r.stderr
    return r.stdout


def test_quickstart_reports_the_default_run():
    out = run_example("quickstart.py")
    res = perimeter.run(perimeter.load_scenario(None), log_every=10)
    assert f"default: 6 robots, {res.summary['steps']} steps" in out
    assert f"W {res.metrics['W'][0]:.6g} -> {res.metrics['W'][-1]:.6g}" in out
    assert "converged: True  collisions: 0" in out


def test_quickstart_takes_a_scenario_file():
    out = run_example("quickstart.py", str(SOURCE_DIR / "scenarios" / "crowded_8.yaml"))
    assert "crowded_8: 8 robots" in out and "converged: False" in out


def test_walkthrough_runs_every_cell():
    src = (EXAMPLES / "walkthrough.py").read_text()
    assert src.count("# %%") >= 8
    out = run_example("walkthrough.py")
    assert out.rstrip().endswith("walkthrough: ok")
    assert f"(0.5 * 0.05 * 9.81 = {0.5 * 0.05 * 9.81:.6f})" in out
    z = float(out.split("z(1 s) = ")[1].split(" m")[0])
    assert np.isclose(z, 0.5 * 0.05 * 9.81, atol=1e-6)
