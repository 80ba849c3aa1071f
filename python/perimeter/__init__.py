# SPDX-License-Identifier: MIT
"""perimeter: teams of aerial robots that converge to and circulate along a
closed 3D curve (Pimenta et al. 2013), from Python -- the same C++ code as the
`perimeter` command line, with numpy arrays in and out.

Curves        make_paper_curve, make_expression_curve, Curve, make_expression_function
Controller    Controller, TeamParams, RobotParams, ControlOutput, control_step
Simulator     load_scenario, Scenario, run, RunResult, KinematicSwarm, run_kinematic
Vehicle       QuadrotorParams, QuadrotorState, hover_state, step, integrate, mix, unmix,
              Se3Controller, Se3ControllerParams, DesiredState, Se3Output
Run folders   run(scenario, out=DIR) writes one (as `perimeter run --out DIR`); read_trajectory
              reads trajectory.csv or trajectory.bin of a run folder (the C++ reader)
Errors        InputError (a ValueError): the CLI's `error: <message>` text

Quick start::

    import numpy as np, perimeter
    sc = perimeter.load_scenario({"team": {"augmented_radius": 0.6,
                                           "generate": {"layout": "ring", "count": 4, "radius": 2.2,
                                                        "center": [0, 0, -1]}},
                                  "simulation": {"duration": 5}})
    r = perimeter.run(sc)
    r.positions.shape          # (T, N, 3)
    r.summary["converged"]
"""

import math as _math
import json as _json
import os as _os

from ._perimeter import *  # noqa: F401,F403
from ._perimeter import __doc__ as _ext_doc  # noqa: F401
from . import _perimeter
from .trajectory import Trajectory, TrajectoryFormatError, read_trajectory  # noqa: F401

__all__ = [n for n in dir(_perimeter) if not n.startswith("_")] + [
    "load_scenario", "scenario_yaml", "read_trajectory", "Trajectory", "TrajectoryFormatError"]
__version__ = "0.1.0"


def _yaml_scalar(v, where):
    if v is None:
        return "null"
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, int):
        return str(v)
    if isinstance(v, float):
        if _math.isnan(v):
            return ".nan"
        if _math.isinf(v):
            return ".inf" if v > 0 else "-.inf"
        return repr(v)  # shortest round-trip form: the C++ side reads the same double
    if isinstance(v, str):
        return _json.dumps(v)  # a double-quoted YAML scalar
    try:  # numpy scalars
        import numpy as _np

        if isinstance(v, _np.generic):
            return _yaml_scalar(v.item(), where)
    except ImportError:  # pragma: no cover
        pass
    raise InputError(f"{where}: cannot write a {type(v).__name__} into a scenario")


def _yaml_lines(obj, indent, where, out):
    pad = "  " * indent
    if isinstance(obj, dict):
        for k, v in obj.items():
            key = str(k)
            sub = f"{where}.{key}" if where else key
            if isinstance(v, (dict, list, tuple)) and len(v) > 0 and not _is_flat(v):
                out.append(f"{pad}{_json.dumps(key) if not key.isidentifier() else key}:")
                _yaml_lines(v, indent + 1, sub, out)
            else:
                out.append(f"{pad}{key if key.isidentifier() else _json.dumps(key)}: {_yaml_flow(v, sub)}")
    else:
        for i, v in enumerate(obj):
            sub = f"{where}[{i}]"
            if isinstance(v, (dict, list, tuple)) and len(v) > 0 and not _is_flat(v):
                out.append(f"{pad}-")
                _yaml_lines(v, indent + 1, sub, out)
            else:
                out.append(f"{pad}- {_yaml_flow(v, sub)}")


def _is_flat(v):
    if hasattr(v, "tolist"):
        v = v.tolist()
    if isinstance(v, dict):
        return all(not isinstance(x, (dict, list, tuple)) for x in v.values())
    return all(not isinstance(x, (dict, list, tuple)) for x in v)


def _yaml_flow(v, where):
    if hasattr(v, "tolist") and not isinstance(v, (str, bytes)):
        v = v.tolist()  # numpy arrays and scalars
    if isinstance(v, dict):
        items = ", ".join(
            f"{k if str(k).isidentifier() else _json.dumps(str(k))}: {_yaml_flow(x, f'{where}.{k}')}"
            for k, x in v.items())
        return "{" + items + "}"
    if isinstance(v, (list, tuple)):
        return "[" + ", ".join(_yaml_flow(x, f"{where}[{i}]") for i, x in enumerate(v)) + "]"
    return _yaml_scalar(v, where)


def scenario_yaml(scenario: dict) -> str:
    """The YAML text of a scenario given as a dict (nested dicts, lists, numbers, strings,
    numpy arrays). Numbers are written in their shortest round-trip form, so the C++ loader
    reads exactly the values of the dict."""
    if not isinstance(scenario, dict):
        raise InputError(f"scenario: expected a dict, got {type(scenario).__name__}")
    lines = []
    _yaml_lines({k: (v.tolist() if hasattr(v, "tolist") else v) for k, v in scenario.items()}, 0, "", lines)
    return "\n".join(lines) + "\n"


def load_scenario(scenario=None, source=None):
    """A Scenario from a file path (str or os.PathLike), YAML text (a str holding a newline or
    starting with '{'), a dict (written as YAML, then read by the same C++ loader as files), an
    existing Scenario (returned as is), or None (the built-in default, as `perimeter run`).

    Raises InputError with the CLI's message (file, line, field and what was expected)."""
    if scenario is None:
        return parse_scenario(default_scenario_yaml(), "<default>")
    if isinstance(scenario, Scenario):
        return scenario
    if isinstance(scenario, dict):
        return parse_scenario(scenario_yaml(scenario), source or "<dict>")
    if isinstance(scenario, _os.PathLike):
        return load_scenario_file(_os.fspath(scenario))
    if isinstance(scenario, str):
        if "\n" in scenario or scenario.lstrip().startswith("{"):
            return parse_scenario(scenario, source or "<string>")
        return load_scenario_file(scenario)
    raise InputError(f"scenario: expected a path, YAML text or a dict, got {type(scenario).__name__}")
