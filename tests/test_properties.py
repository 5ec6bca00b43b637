"""Properties of the core's per-sample objects, on random inputs (hypothesis): a block call
equals the same samples one step at a time, bit for bit, and reset gives back the output of
a fresh object, bit for bit."""
import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

import snapff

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
