"""Properties of the core's per-sample objects, on random inputs (hypothesis): a block call
equals the same samples one step at a time, bit for bit, and reset gives back the output of
a fresh object, bit for bit."""
import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

import snapff
from snapff.simulate import SIGNALS

TS = 0.25e-3
signal = st.lists(st.floats(-1e3, 1e3, allow_nan=False), min_size=1, max_size=200).map(np.array)


@settings(max_examples=60, deadline=None)
@given(acc=signal, mass=st.floats(0, 1e3), snap_gain=st.floats(-1e-3, 1e-3),
       source=st.sampled_from(snapff.feedforward.SNAP_SOURCES), delay=st.integers(0, 8),
       viscous=st.floats(0, 100), coulomb=st.floats(0, 10))
def test_feedforward_step_equals_process_and_reset_restarts(acc, mass, snap_gain, source, delay, viscous, coulomb):
    snap = np.cumsum(acc) * 1e3
    ff = snapff.SnapFeedforward(mass, snap_gain, TS, snap_source=source, measurement_delay=delay,
                                viscous=viscous, coulomb=coulomb)
    block = ff.process(acc, snap)
    ff.reset()
    steps = np.array([ff.step(a, s) for a, s in zip(acc, snap)]).T
    ff.reset()
    again = ff.process(acc, snap)
    fresh = snapff.SnapFeedforward(mass, snap_gain, TS, snap_source=source, measurement_delay=delay,
                                   viscous=viscous, coulomb=coulomb).process(acc, snap)
    for b, s, a, f in zip(block, steps, again, fresh):
        np.testing.assert_array_equal(b, s)
        np.testing.assert_array_equal(b, a)
        np.testing.assert_array_equal(b, f)


@st.composite
def stable_sections(draw):
    """1..4 sections with poles inside the unit circle (so no test overflows to inf)."""
    rows = []
    for _ in range(draw(st.integers(1, 4))):
        radius, angle = draw(st.floats(0, 0.99)), draw(st.floats(0, np.pi))
        b = [draw(st.floats(-10, 10)) for _ in range(3)]
        rows.append(b + [-2 * radius * np.cos(angle), radius * radius])
    return np.array(rows)


@settings(max_examples=60, deadline=None)
@given(sos=stable_sections(), x=signal)
def test_sos_process_is_scipys_sosfilt(sos, x):
    """The core's section cascade (rows b0 b1 b2 a1 a2) against scipy's sosfilt; its step,
    block and batch forms are held bit-identical by the C tests (test_core)."""
    import scipy.signal

    y = np.empty_like(x)
    snapff._core.sos_process(sos, x, y)
    ref = scipy.signal.sosfilt(np.column_stack([sos[:, :3], np.ones(len(sos)), sos[:, 3:]]), x)
    scale = max(1.0, float(np.max(np.abs(ref))))
    np.testing.assert_allclose(y, ref, rtol=0, atol=1e-12 * scale)


def _reference_loop():
    axis = snapff.ModalPlant(10.0, [snapff.Mode(600, 0.02, 1.0), snapff.Mode(1100, 0.02, -1.0),
                                    snapff.Mode(2500, 0.02, 1.0)])
    return axis, snapff.pd_lowpass(axis, 80.0, TS)


AXIS, CTRL = _reference_loop()


@settings(max_examples=40, deadline=None)
@given(n=st.integers(1, 300), seed=st.integers(0, 2 ** 32 - 1), delay=st.integers(0, 5),
       quantum=st.sampled_from([0.0, 1e-9, 1e-7]), limit=st.sampled_from([np.inf, 50.0, 5.0]))
def test_simulate_equals_the_batch_and_itself(n, seed, delay, quantum, limit):
    """One loop through simulate and the same loop as a lane of simulate_batch, bit for bit,
    and twice the same (the core's step and block forms: test_core)."""
    rng = np.random.default_rng(seed)
    r = np.cumsum(rng.standard_normal(n)) * 1e-4
    f = rng.standard_normal(n) * 10
    opts = {"delay": delay, "quantization": quantum or None, "force_limit": None if np.isinf(limit) else limit}
    one = snapff.simulate(AXIS, CTRL, r, f, **opts)
    again = snapff.simulate(AXIS, CTRL, r, f, **opts)
    batch = snapff.simulate_batch(AXIS, CTRL, np.stack([r, r]), np.stack([f, -f]), **opts)
    for name in SIGNALS:
        np.testing.assert_array_equal(getattr(one, name), getattr(again, name))
        np.testing.assert_array_equal(getattr(one, name), getattr(batch, name)[0])
