# SPDX-License-Identifier: MIT
"""The type stubs match the module (every public name in both, methods of
every class in both) and help() shows a docstring for everything public."""
import ast
import inspect
import keyword
import pathlib
import pydoc

import perimeter
from perimeter import _perimeter

STUB = pathlib.Path(perimeter.__file__).parent / "_perimeter.pyi"


def stub_tree():
    return ast.parse(STUB.read_text())


def public(names):
    return {n for n in names if not n.startswith("_")}


def stub_top_level():
    names, classes = set(), {}
    for node in stub_tree().body:
        if isinstance(node, ast.ClassDef):
            names.add(node.name)
            members = set()
            for b in node.body:
                if isinstance(b, (ast.FunctionDef, ast.AsyncFunctionDef)):
                    members.add(b.name)
                elif isinstance(b, ast.AnnAssign) and isinstance(b.target, ast.Name):
                    members.add(b.target.id)
                elif isinstance(b, ast.Assign):
                    members.update(t.id for t in b.targets if isinstance(t, ast.Name))
            classes[node.name] = members
        elif isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef)):
            names.add(node.name)
        elif isinstance(node, ast.AnnAssign) and isinstance(node.target, ast.Name):
            names.add(node.target.id)
    return names, classes


def test_stub_is_installed_beside_the_extension():
    assert STUB.exists() and (STUB.parent / "py.typed").exists()
    assert pathlib.Path(_perimeter.__file__).parent == STUB.parent


def test_stub_names_equal_module_names():
    names, _ = stub_top_level()
    assert names == public(dir(_perimeter))


def test_stub_class_members_equal_module_members():
    _, classes = stub_top_level()
    for name, members in classes.items():
        cls = getattr(_perimeter, name)
        own = set()
        for k, v in vars(cls).items():
            if k.startswith("_") and k not in ("__init__",):
                continue
            own.add(k)
        if issubclass(cls, BaseException) or hasattr(cls, "__members__"):  # exceptions, enums
            continue
        own = {k for k in own if not keyword.iskeyword(k)}  # ControlOutput.lambda (alias of lambda_)
        assert public(members) == public(own), name


def test_help_shows_docstrings():
    for name in public(dir(_perimeter)):
        obj = getattr(_perimeter, name)
        if inspect.isclass(obj) or callable(obj):
            assert obj.__doc__ and obj.__doc__.strip(), name
    text = pydoc.render_doc(perimeter.Controller, renderer=pydoc.plaintext)
    assert "compute_team" in text and "perimeter control" in text
    text = pydoc.render_doc(perimeter.integrate, renderer=pydoc.plaintext)
    assert "duration" in text and "rotor commands" in text
    assert "load_scenario" in pydoc.render_doc(perimeter, renderer=pydoc.plaintext)


def test_package_exports_the_extension():
    for name in public(dir(_perimeter)):
        assert getattr(perimeter, name) is getattr(_perimeter, name)
    assert set(perimeter.__all__) >= public(dir(_perimeter))
