"""The examples in the docstrings run, and every public function documents its parameters."""
import doctest
import importlib
import inspect
import pkgutil
import types

import pytest

import snapff

MODULES = [importlib.import_module(f"snapff.{m.name}") for m in pkgutil.iter_modules(snapff.__path__)
           if not m.name.startswith("_")]


def test_every_module_is_collected():
    names = {m.__name__.split(".")[-1] for m in MODULES}
    assert {"plant", "lti", "feedforward", "simulate", "setpoint", "config", "cli", "frf"} <= names


@pytest.mark.parametrize("module", MODULES, ids=lambda m: m.__name__)
def test_docstring_examples(module):
    result = doctest.testmod(module, optionflags=doctest.ELLIPSIS | doctest.NORMALIZE_WHITESPACE)
    assert result.failed == 0


def _public_callables():
    """Every public function of the package, and every public method of its public classes."""
    for name in snapff.__all__:
        obj = getattr(snapff, name)
        if inspect.isfunction(obj) or inspect.isbuiltin(obj):  # snapff.plan is a builtin
            yield name, obj
        elif inspect.isclass(obj) and obj.__module__.startswith("snapff"):
            for attr, member in vars(obj).items():
                if attr.startswith("_") or not (inspect.isfunction(member) or isinstance(member, classmethod)
                                                or isinstance(member, types.MethodDescriptorType)):  # Profile.compute
                    continue
                yield f"{name}.{attr}", getattr(obj, attr)


@pytest.mark.parametrize("name, fn", list(_public_callables()), ids=lambda x: x if isinstance(x, str) else "")
def test_public_functions_document_every_parameter(name, fn):
    doc = inspect.getdoc(fn) or ""
    assert doc, f"{name} has no docstring"
    params = [p for p in inspect.signature(fn).parameters if p not in ("self", "cls")]
    if not params:
        return
    assert "Parameters\n----------" in doc, f"{name} has parameters {params} but no Parameters section"
    section = doc.split("Parameters\n----------", 1)[1]
    missing = [p for p in params if p not in section]
    assert not missing, f"{name} does not document {missing}"


def test_the_python_version_is_one_in_readme_pyproject_and_code():
    """pyproject.toml, the README and the code agree on the oldest Python: 3.11 (tomllib)."""
    import re
    import sys
    import tomllib
    from pathlib import Path

    root = Path(__file__).resolve().parents[1]
    wanted = tomllib.loads((root / "pyproject.toml").read_text())["project"]["requires-python"]
    assert wanted == ">=3.11"
    assert "Python ≥ 3.11" in (root / "README.md").read_text(encoding="utf-8")
    assert sys.version_info >= (3, 11)
    uses = [p.name for p in (root / "src" / "snapff").glob("*.py") if re.search(r"^import tomllib", p.read_text(), re.M)]
    assert uses == ["config.py"]       # the 3.11 module the requirement is for
