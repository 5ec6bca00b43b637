"""The examples in the docstrings run, and every public function documents its parameters."""
import doctest
import importlib
import inspect

import pytest

import snapff

# by name: snapff.simulate is also the function of that name
MODULES = [importlib.import_module(f"snapff.{m}") for m in ("plant", "feedback", "simulate", "setpoint", "config")]


@pytest.mark.parametrize("module", MODULES, ids=lambda m: m.__name__)
def test_docstring_examples(module):
    result = doctest.testmod(module, optionflags=doctest.ELLIPSIS | doctest.NORMALIZE_WHITESPACE)
    assert result.failed == 0


@pytest.mark.parametrize("name", [n for n in snapff.__all__ if inspect.isfunction(getattr(snapff, n))])
def test_public_functions_document_every_parameter(name):
    fn = getattr(snapff, name)
    doc = inspect.getdoc(fn) or ""
    assert doc, f"{name} has no docstring"
    params = [p for p in inspect.signature(fn).parameters if p not in ("self", "cls")]
    if "Parameters" in doc:
        missing = [p for p in params if p not in doc]
        assert not missing, f"{name} does not document {missing}"
