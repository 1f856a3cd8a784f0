"""Every public name of the extension is in the stub, and the other way round, each with the
stub's docstring at run time (the build copies it from _uwbkit.pyi)."""
import ast
import os

import uwbkit
from uwbkit import _uwbkit

STUB = os.path.join(os.path.dirname(uwbkit.__file__), "_uwbkit.pyi")


def stub_tree():
    return ast.parse(open(STUB).read())


def test_stub_and_module_name_the_same_things():
    tree = stub_tree()
    stub = {n.name for n in tree.body if isinstance(n, (ast.FunctionDef, ast.ClassDef))}
    stub |= {n.target.id for n in tree.body if isinstance(n, ast.AnnAssign)}
    module = {n for n in dir(_uwbkit) if not n.startswith("_")}
    assert module == stub, (module - stub, stub - module)
    assert set(uwbkit.__all__ if hasattr(uwbkit, "__all__") else module) >= module


def test_every_name_and_member_has_the_stub_docstring():
    for node in stub_tree().body:
        if not isinstance(node, (ast.FunctionDef, ast.ClassDef)):
            continue
        obj = getattr(_uwbkit, node.name)
        first = ast.get_docstring(node).splitlines()[0]
        assert first in (obj.__doc__ or ""), node.name
        if isinstance(node, ast.ClassDef):
            for sub in node.body:
                if isinstance(sub, ast.FunctionDef):
                    member = getattr(obj, sub.name)
                    text = ast.get_docstring(sub).splitlines()[0]
                    assert text in (member.__doc__ or ""), f"{node.name}.{sub.name}"
