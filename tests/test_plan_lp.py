"""The planner's grid optimum against an independent oracle, a linear program over the snap
sequence (tests/lp_oracle.py, scipy's HiGHS): the fewest samples for Table I, and from samples
of a running Table I plan the plan's own remaining samples exactly (measured: 868; from samples
100, 300, 500, 700 the remaining 768, 568, 368, 168)."""
import pytest

import snapff
from lp_oracle import fewest_samples

TS = 0.25e-3
BOUNDS = dict(v_max=0.5, a_max=10.0, j_max=2000.0, d_max=1e6, ts=TS)


def test_table1_is_the_lp_optimum():
    plan = snapff.plan(0.08, 0.5, 10.0, 2000.0, 1e6, ts=TS)
    assert plan.total_samples == 868
    assert fewest_samples((0.0, 0.0, 0.0, 0.0), 0.08, 868, **BOUNDS) == 868


@pytest.mark.parametrize("k", [300, 700])
def test_from_a_running_plan_the_remaining_samples_are_the_lp_optimum(k):
    plan = snapff.plan(0.08, 0.5, 10.0, 2000.0, 1e6, ts=TS)
    s = plan.sample(pre=0, post=0)
    start = (s.position[k], s.velocity[k], s.acceleration[k], s.jerk[k])
    assert fewest_samples(start, 0.08, plan.total_samples - k, **BOUNDS) == plan.total_samples - k
