"""The type stubs name every public function and class of the extension module and every
public member of Model and Controller (a kernel added to the table shows up here)."""

import ast
import os

import skyarm
from skyarm import _native

STUB = os.path.join(os.path.dirname(skyarm.__file__), "_native.pyi")


def stub_names():
    tree = ast.parse(open(STUB).read())
    top, members = set(), {}
    for node in tree.body:
        if isinstance(node, (ast.FunctionDef, ast.ClassDef)):
            top.add(node.name)
        if isinstance(node, ast.AnnAssign):
            top.add(node.target.id)
        if isinstance(node, ast.ClassDef):
            members[node.name] = {n.name for n in node.body if isinstance(n, ast.FunctionDef)} | {
                n.target.id for n in node.body if isinstance(n, ast.AnnAssign)
            }
    return top, members


def public(obj):
    return {n for n in dir(obj) if not n.startswith("_")}


def test_stubs_cover_the_module():
    top, members = stub_names()
    assert public(_native) <= top, public(_native) - top
    for cls in ("Model", "Controller"):
        assert public(getattr(_native, cls)) <= members[cls], public(getattr(_native, cls)) - members[cls]
