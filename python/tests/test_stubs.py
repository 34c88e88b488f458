"""The shipped stubs (_georay.pyi, py.typed) name exactly what the native module has, classes'
members included, and every public function and class has a docstring (help() explains it)."""

import ast
import pathlib

import georay
from georay import _georay

STUB = pathlib.Path(georay.__file__).with_name("_georay.pyi")


def test_stubs_match_the_module():
    assert STUB.is_file() and STUB.with_name("py.typed").is_file(), "stubs ship in the wheel"
    tree = ast.parse(STUB.read_text())
    stubbed = {n.name: n for n in tree.body if isinstance(n, (ast.FunctionDef, ast.ClassDef))}
    public = {n for n in dir(_georay) if not n.startswith("_")}
    assert set(stubbed) == public
    for name, node in stubbed.items():
        obj = getattr(_georay, name)
        assert (obj.__doc__ or "").strip(), f"{name} has no docstring"
        if isinstance(node, ast.ClassDef):
            members = {m.name for m in node.body if isinstance(m, ast.FunctionDef) and not m.name.startswith("__")}
            missing = {m for m in members if not hasattr(obj, m)}
            assert not missing, f"{name}: stubbed but absent: {missing}"
            actual = {m for m in vars(obj) if not m.startswith("_")}
            assert actual <= members, f"{name}: not stubbed: {actual - members}"
