"""python/aerograsp/_core.pyi describes the extension module: the same public names, and the
same public members of each class (a stub that lies or lags behind fails here)."""
import ast
from pathlib import Path

import aerograsp
from aerograsp import _core

STUB = Path(aerograsp.__file__).with_name("_core.pyi")
# Members that Python itself gives every exception; the stub need not repeat them.
EXCEPTION_MEMBERS = set(dir(Exception))


def stub_tree():
    return ast.parse(STUB.read_text())


def class_members(node, classes):
    names = set()
    for base in node.bases:
        if isinstance(base, ast.Name) and base.id in classes:
            names |= class_members(classes[base.id], classes)
    for item in node.body:
        if isinstance(item, (ast.FunctionDef, ast.AsyncFunctionDef)):
            names.add(item.name)
        elif isinstance(item, ast.AnnAssign) and isinstance(item.target, ast.Name):
            names.add(item.target.id)
    return {n for n in names if not n.startswith("_")}


def test_stub_is_installed_with_py_typed():
    assert STUB.is_file()
    assert STUB.with_name("py.typed").is_file()


def test_stub_and_module_have_the_same_public_names():
    tree = stub_tree()
    stub_names = set()
    for node in tree.body:
        if isinstance(node, (ast.ClassDef, ast.FunctionDef)):
            stub_names.add(node.name)
        elif isinstance(node, ast.AnnAssign) and isinstance(node.target, ast.Name):
            stub_names.add(node.target.id)
    stub_names = {n for n in stub_names if not n.startswith("_")}
    stub_names -= {"ArrayLike", "FloatArray"}  # type aliases of the stub itself
    module_names = {n for n in dir(_core) if not n.startswith("_")}
    assert stub_names - module_names == set(), "in _core.pyi but not in the module"
    assert module_names - stub_names == set(), "in the module but not in _core.pyi"


def test_stub_classes_have_the_module_members():
    tree = stub_tree()
    classes = {node.name: node for node in tree.body if isinstance(node, ast.ClassDef)}
    for name, node in classes.items():
        runtime = getattr(_core, name)
        stub_members = class_members(node, classes)
        runtime_members = {m for m in dir(runtime) if not m.startswith("_")}
        if issubclass(runtime, BaseException):
            runtime_members -= EXCEPTION_MEMBERS
            # attributes set on instances (field) are not class members
            stub_members = {m for m in stub_members if hasattr(runtime, m)}
        assert stub_members - runtime_members == set(), f"{name}: in _core.pyi only"
        assert runtime_members - stub_members == set(), f"{name}: missing from _core.pyi"


def test_stub_function_parameters_match_the_bindings():
    tree = stub_tree()
    for node in tree.body:
        if not isinstance(node, ast.FunctionDef) or node.name.startswith("_"):
            continue
        doc = getattr(_core, node.name).__doc__ or ""
        params = [a.arg for a in node.args.args]
        signature = doc.splitlines()[0] if doc else ""
        for p in params:
            assert f"{p}:" in signature, f"{node.name}: parameter {p!r} not in {signature!r}"
