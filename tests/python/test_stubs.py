"""The type stubs name every public binding and every public member of every class (and nothing
that does not exist)."""
import ast
import inspect
import pathlib

import pytest

import fulcrum

STUBS = pathlib.Path(fulcrum.__file__).parent
MODULES = [m for m in ("haptics", "io", "kinematics", "skill", "task", "trajectory", "vision", "fem") if hasattr(fulcrum, m)]
ENUM_MEMBERS = {"name", "value"}  # every pybind11 enum has them


def stub_tree(name):
    return ast.parse((STUBS / f"{name}.pyi").read_text())


def body_names(body):
    names = set()
    for node in body:
        if isinstance(node, (ast.FunctionDef, ast.ClassDef)) and not node.name.startswith("_"):
            names.add(node.name)
        elif isinstance(node, ast.AnnAssign) and isinstance(node.target, ast.Name) and not node.target.id.startswith("_"):
            names.add(node.target.id)
    return names


def stub_classes(tree):
    return {node.name: node for node in tree.body if isinstance(node, ast.ClassDef)}


def public(obj):
    return {n for n in dir(obj) if not n.startswith("_")}


def members(cls, stub_class, classes):
    """A class's public members in the stub, with those of stub-only base classes (e.g. _Motion)."""
    names = body_names(stub_class.body)
    for base in stub_class.bases:
        if isinstance(base, ast.Name) and base.id in classes:
            names |= members(cls, classes[base.id], classes)
    return names


@pytest.mark.parametrize("name", MODULES)
def test_module_stubs_are_complete(name):
    module = getattr(fulcrum, name)
    tree = stub_tree(name)
    # Stub-only helpers (a private base class, aliases like Array) are not bindings.
    declared = {n for n in body_names(tree.body) if not n.startswith("_")}
    declared -= {"Array", "ArrayLike", "Facts", "Sample"}
    assert public(module) == declared
    classes = stub_classes(tree)
    for cls_name in sorted(public(module)):
        cls = getattr(module, cls_name)
        if not inspect.isclass(cls):
            continue
        runtime = public(cls)
        declared_members = members(cls, classes[cls_name], classes)
        if ENUM_MEMBERS <= runtime:
            runtime -= ENUM_MEMBERS
            declared_members -= ENUM_MEMBERS
        assert runtime == declared_members, cls_name


def test_top_level_stubs_are_complete():
    names = body_names(stub_tree("_fulcrum").body) | set(MODULES) | {"__version__"}
    assert set(fulcrum.__all__) == names
    classes = stub_classes(stub_tree("_fulcrum"))
    for cls_name in ("Report", "Status"):
        runtime = public(getattr(fulcrum, cls_name))
        assert runtime == body_names(classes[cls_name].body) | (ENUM_MEMBERS & runtime), cls_name
