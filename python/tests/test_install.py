# SPDX-License-Identifier: MIT
"""`cmake --install <build> --component python` (the README's command) puts
the package where Debian's /usr/bin/python3 looks for local packages, and the
installed copy imports and works. Installed under a temporary DESTDIR."""
import os
import pathlib
import subprocess

import pytest


def env(name):
    v = os.environ.get(name)
    if not v:
        pytest.skip(f"{name} not set (run through ctest)")
    return v


def test_install_dir_is_on_debians_sys_path():
    target = pathlib.Path(env("PERIMETER_PY_INSTALL_DIR"))
    out = subprocess.run(["/usr/bin/python3", "-c", "import site; print('\\n'.join(site.getsitepackages()))"],
                         capture_output=True, text=True, check=True).stdout.split()
    assert str(target) in out, (target, out)


def test_installed_package_imports_and_runs(tmp_path):
    target = pathlib.Path(env("PERIMETER_PY_INSTALL_DIR"))
    r = subprocess.run([env("PERIMETER_CMAKE"), "--install", env("PERIMETER_BUILD_DIR"), "--component", "python"],
                       env=dict(os.environ, DESTDIR=str(tmp_path)), capture_output=True, text=True)
    assert r.returncode == 0, r.stdout + r.stderr
    pkg = tmp_path / target.relative_to("/") / "perimeter"
    names = sorted(p.name for p in pkg.iterdir())
    assert "__init__.py" in names and "_perimeter.pyi" in names and "py.typed" in names
    assert any(n.startswith("_perimeter.") and n.endswith(".so") for n in names)
    code = ("import perimeter; print(perimeter.__file__); "
            "print(perimeter.make_paper_curve().alpha1([2.0, 0.0, 0.0]))")
    clean = {k: v for k, v in os.environ.items() if k != "PYTHONPATH"}
    r = subprocess.run(["/usr/bin/python3", "-c", code], env=dict(clean, PYTHONPATH=str(pkg.parent)),
                       capture_output=True, text=True, cwd=tmp_path)
    assert r.returncode == 0, r.stderr
    file, value = r.stdout.split()
    assert pathlib.Path(file).parent == pkg
    assert float(value) == 0.3 * 2.0**4 - 1  # alpha1 = a x^4 - 1 at (2, 0)
