"""Every public function and class of snapff, called with arbitrary arguments (also of the
wrong type), either returns or raises a SnapffError: never a TypeError, AttributeError,
numpy error or traceback from deep inside (hypothesis). Derandomised, so CI sees the same
examples every run; run with --hypothesis-seed=random (and derandomize off) to explore."""
import inspect
import warnings

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import snapff
from conftest import TS, reference_axis

AXIS = reference_axis()
CTRL = snapff.pd_lowpass(AXIS, 80.0, TS)
PROFILE = snapff.plan(0.08, 0.5, 10.0, 2000.0, 1e6, ts=TS)
FRF = snapff.FRF.from_plant(AXIS, np.geomspace(1, 1900, 60))

numbers = st.one_of(st.floats(allow_nan=True, allow_infinity=True), st.integers(-10 ** 30, 10 ** 30),
                    st.sampled_from([0, 1, -1, 0.08, 2.5e-4, 1e-300, 1e300, 80.0, 0.02, 10.0]))
anything = st.one_of(
    st.none(), st.booleans(), numbers, st.complex_numbers(max_magnitude=1e6), st.text(max_size=8),
    st.lists(numbers, max_size=6), st.builds(np.array, st.lists(st.floats(-1e3, 1e3), min_size=1, max_size=50)),
    st.sampled_from([AXIS, CTRL, PROFILE, FRF, AXIS.discretize(TS), snapff.Mode(600, 0.02), (1.0, 2.0), {}, "snap",
                     "acceleration", "difference", np.zeros((2, 2)), np.array([np.nan])]),
)

SKIP = {"write_frf", "set_memory_limit", "load_axis", "read_frf", "read_measurement", "write_measurement"}   # files / global state: tested on their own


def _public():
    for name in snapff.__all__:
        obj = getattr(snapff, name)
        if name in SKIP or (inspect.isclass(obj) and issubclass(obj, BaseException)):
            continue
        if callable(obj):
            yield name, obj


@pytest.mark.parametrize("name, fn", list(_public()), ids=[n for n, _ in _public()])
@settings(max_examples=40, deadline=None, suppress_health_check=list(HealthCheck), derandomize=True)
@given(data=st.data())
def test_arbitrary_arguments_give_a_result_or_a_snapff_error(name, fn, data):
    try:
        sig = inspect.signature(fn)
    except (TypeError, ValueError):
        pytest.skip(f"{name} has no signature")
    args, kwargs = [], {}
    for p in sig.parameters.values():
        if p.kind in (p.VAR_POSITIONAL, p.VAR_KEYWORD):
            continue
        required = p.default is p.empty
        if not required and not data.draw(st.booleans(), label=f"give {p.name}"):
            continue
        value = data.draw(anything, label=p.name)
        if p.kind == p.KEYWORD_ONLY or not required:
            kwargs[p.name] = value
        else:
            args.append(value)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        try:
            fn(*args, **kwargs)
        except snapff.SnapffError:
            pass
