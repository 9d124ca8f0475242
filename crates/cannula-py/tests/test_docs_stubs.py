"""The README's and docs/python.md's examples run as written; the type stubs and docstrings
cover the whole public API."""

import ast
import doctest
import os
import re
from pathlib import Path

import pytest

import cannula
from conftest import REPO

DOCS = [REPO / "crates" / "cannula-py" / "README.md", REPO / "docs" / "python.md"]


def python_blocks(path):
    return re.findall(r"```python\n(.*?)```", path.read_text(encoding="utf-8"), flags=re.S)


@pytest.mark.parametrize("path", DOCS, ids=lambda p: p.name)
def test_examples_run_as_written(path, monkeypatch, capsys):
    blocks = python_blocks(path)
    assert blocks, f"{path} has no python example"
    monkeypatch.chdir(REPO)  # the examples name files relative to the repository
    namespace = {"__name__": "__doc_example__"}  # the blocks of a page run one after another
    for code in blocks:
        exec(compile(code, str(path), "exec"), namespace)
    out = capsys.readouterr().out
    if path.name == "README.md":
        assert "E = 2.52 mm" in out


def test_package_docstring_example():
    failures, tried = doctest.testmod(cannula, verbose=False)
    assert tried > 0 and failures == 0


def stub_api():
    """{name: set of member names} for the classes of the stub, and the function names."""
    tree = ast.parse((Path(cannula.__file__).parent / "__init__.pyi").read_text(encoding="utf-8"))
    classes, functions = {}, set()
    for node in tree.body:
        if isinstance(node, ast.ClassDef):
            members = set()
            for item in node.body:
                if isinstance(item, ast.FunctionDef):
                    members.add(item.name)
                elif isinstance(item, ast.AnnAssign):
                    members.add(item.target.id)
            classes[node.name] = members
        elif isinstance(node, ast.FunctionDef):
            functions.add(node.name)
    return classes, functions


def test_stubs_and_py_typed_are_installed():
    here = Path(cannula.__file__).parent
    assert (here / "py.typed").is_file() and (here / "__init__.pyi").is_file()


def test_stubs_match_the_module():
    classes, functions = stub_api()
    public = {n for n in cannula.__all__ if n != "__version__"}
    assert public == set(classes) | functions
    for name, members in classes.items():
        cls = getattr(cannula, name)
        runtime = {m for m in dir(cls) if not m.startswith("_")}
        if not issubclass(cls, Exception):
            assert runtime == {m for m in members if not m.startswith("_")}, name
        else:
            assert not runtime - {"args", "with_traceback", "add_note"}


def test_everything_public_has_a_docstring():
    for name in cannula.__all__:
        obj = getattr(cannula, name)
        if name == "__version__":
            continue
        assert obj.__doc__ and len(obj.__doc__) > 20, name
        if isinstance(obj, type) and not issubclass(obj, Exception):
            for m in dir(obj):
                if not m.startswith("_"):
                    assert getattr(obj, m).__doc__, f"{name}.{m}"
    assert cannula.Robot.solve.__text_signature__ is not None
    assert "extension" in cannula.Tube.__text_signature__ or "length" in cannula.Tube.__text_signature__
