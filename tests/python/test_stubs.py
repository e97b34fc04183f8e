"""The type stubs name every public binding (and nothing that does not exist)."""
import ast
import pathlib

import fulcrum
from fulcrum import io, kinematics, trajectory

STUBS = pathlib.Path(fulcrum.__file__).parent


def stub_names(path):
    tree = ast.parse(path.read_text())
    names = set()
    for node in tree.body:
        if isinstance(node, (ast.FunctionDef, ast.ClassDef)) and not node.name.startswith("_"):
            names.add(node.name)
        elif isinstance(node, ast.AnnAssign) and isinstance(node.target, ast.Name):
            names.add(node.target.id)
    return names


def public(module):
    return {n for n in dir(module) if not n.startswith("_")}


def test_kinematics_stubs_are_complete():
    assert public(kinematics) == stub_names(STUBS / "kinematics.pyi")


def test_io_stubs_are_complete():
    assert public(io) == stub_names(STUBS / "io.pyi")


def test_trajectory_stubs_are_complete():
    assert public(trajectory) == stub_names(STUBS / "trajectory.pyi")


def test_top_level_stubs_are_complete():
    names = stub_names(STUBS / "_fulcrum.pyi") | {"io", "kinematics", "trajectory"}
    assert set(fulcrum.__all__) == names


def test_docstrings():
    for module in (kinematics, io, trajectory):
        for n in public(module):
            assert getattr(module, n).__doc__, f"{module.__name__}.{n} has no docstring"
