"""Never silently wrong: inputs that numpy would quietly turn into numbers, and outputs that
would overwrite their own inputs (regression tests of what a hostile user found)."""
import numpy as np
import pytest

import snapff
from conftest import TS, bang_bang_acceleration


@pytest.mark.parametrize("bad, what", [
    (np.ones(20, dtype=bool), "bools"),
    (np.arange(20).astype("datetime64[D]"), "dates"),
    (np.arange(20).astype("timedelta64[s]"), "time spans"),
    (np.array([0.0] * 20, dtype=object), "Python objects"),
    (np.zeros(20, dtype=[("x", float)]), "records"),
    ([True] * 20, "bools"),
])
def test_arrays_that_are_not_numbers_are_refused_as_signals(axis, controller, bad, what):
    with pytest.raises(snapff.InputError, match=f"reference is an array of {what}"):
        snapff.simulate(axis, controller, bad)
    r = np.zeros(20)
    with pytest.raises(snapff.InputError, match=f"feedforward is an array of {what}"):
        snapff.simulate(axis, controller, r, bad)


def test_integer_signals_are_still_numbers(axis, controller):
    a = snapff.simulate(axis, controller, np.arange(20), np.arange(20, dtype=np.int32))
    b = snapff.simulate(axis, controller, np.arange(20.0), np.arange(20.0))
    assert np.array_equal(a.error, b.error)


def _move():
    acc = bang_bang_acceleration(n_pre=10, n_acc=50, n_post=50)
    return snapff.zoh_position(acc, TS), 10.0 * acc


def test_one_array_for_two_signals_is_refused(axis, controller):
    r, f = _move()
    e = np.empty_like(r)
    with pytest.raises(snapff.InputError, match=r"out\['error'\] and out\['control'\] share memory"):
        snapff.simulate(axis, controller, r, f, out={"error": e, "control": e})
    whole = np.empty(2 * r.size)
    with pytest.raises(snapff.InputError, match="share memory"):   # overlapping views of one buffer
        snapff.simulate(axis, controller, r, f, out={"error": whole[:r.size], "control": whole[r.size - 1:-1]})


def test_an_output_over_an_input_is_refused(axis, controller):
    r, f = _move()
    with pytest.raises(snapff.InputError, match=r"out\['error'\] shares memory with reference"):
        snapff.simulate(axis, controller, r, f, out={"error": r})
    with pytest.raises(snapff.InputError, match=r"out\['control'\] shares memory with feedforward"):
        snapff.simulate(axis, controller, r, f, out={"control": f})
    rs, fs = np.stack([r, r]), np.stack([f, f])
    with pytest.raises(snapff.InputError, match="shares memory with references"):
        snapff.simulate_batch(axis, controller, rs, fs, out={"error": rs})


def test_separate_output_arrays_are_filled(axis, controller):
    r, f = _move()
    whole = np.empty(2 * r.size)
    e, u = whole[:r.size], whole[r.size:]
    res = snapff.simulate(axis, controller, r, f, out={"error": e, "control": u})
    ref = snapff.simulate(axis, controller, r, f)
    assert np.array_equal(e, ref.error) and np.array_equal(u, ref.control)
    assert res.error is e
