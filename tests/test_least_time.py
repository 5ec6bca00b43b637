"""snapff.least_time (the core's sf_plan_least_time, core/src/least_time.c) against Ruckig: the continuous-time least time
of a jerk-limited move from a state to rest at a target, or of a stop, is the duration of
Ruckig's time-optimal trajectory from the same state under the same bounds. The planner from
a state (sf_plan_from, sf_plan_stop) ends its search at a plan of that many samples, rounded
up: a least time over Ruckig's would cut the search short of the optimum, one under it would
only cost speed, so both sides are held tight.

Seeded states: random states in the bounds (a fifth of them at the velocity bound, a fifth at
the acceleration bound), and states at random samples of random running plans; targets from
1e-9 m to 3 m either way; a fifth of the calls stops. Scales within the planner's use (v_max
0.05..5 m/s, a_max 1..100 m/s^2, j_max 1e2..1e5 m/s^3), where Ruckig's own tolerances hold:
far outside them (targets of 1e-12 m at v_max 1e-4 m/s) Ruckig returns durations that its own
profile cannot have, so those are left to the C tests' closed forms."""
import math

import numpy as np
import pytest

import snapff
from snapff import _core

from ruckig_oracle import ruckig_duration  # tests/ruckig_oracle.py

REL = 1e-9  # measured: worst 6e-15 over 16,000 such calls


def least(start, target, v, a, j, stop):
    return snapff.least_time(start, None if stop else target, v, a, j)


def random_states(rng, n):
    """(start, target, v, a, j, stop) at random in the bounds, braking the acceleration at
    once within v_max"""
    out = []
    while len(out) < n:
        v, a, j = 10 ** rng.uniform(-1.3, 0.7), 10 ** rng.uniform(0, 2), 10 ** rng.uniform(2, 5)
        v0, a0 = v * rng.uniform(-1, 1), a * rng.uniform(-1, 1)
        if rng.uniform() < 0.2:
            v0 = v * rng.choice([-1, 1]) * (1 - 10 ** rng.uniform(-12, -1))
            a0 = 0.0 if rng.uniform() < 0.5 else a0
        if rng.uniform() < 0.2:
            a0 = a * rng.choice([-1, 1])
        if abs(v0 + a0 * abs(a0) / (2 * j)) > v:
            continue
        d = rng.choice([-1, 1]) * 10 ** rng.uniform(-9, 0.5)
        out.append(((0.0, v0, a0), d, v, a, j, rng.uniform() < 0.2))
    return out


def running_states(rng, n):
    """(start, target, v, a, j, stop) at random samples of random running 3rd-order plans"""
    out = []
    while len(out) < n:
        v, a, j = 10 ** rng.uniform(-1.3, 0.7), 10 ** rng.uniform(0, 2), 10 ** rng.uniform(2, 5)
        move = rng.choice([-1, 1]) * 10 ** rng.uniform(-4, 0)
        plan = snapff.plan(move, v, a, j, ts=0.25e-3)
        k = int(rng.integers(0, plan.total_samples + 1))
        p, v0, a0, _ = plan.state(k)
        target = p + move * rng.uniform(-2, 2)
        out.append(((p, v0, a0), target, v, a, j, rng.uniform() < 0.2))
    return out


@pytest.mark.parametrize("states", [random_states, running_states])
def test_least_time_is_ruckigs(states):
    rng = np.random.default_rng(2112)
    worst, n = 0.0, 0
    for start, target, v, a, j, stop in states(rng, 1500):
        try:
            want = ruckig_duration("stop" if stop else "retarget", start, target, v, a, j)
        except RuntimeError:
            continue
        got = least(start, target, v, a, j, stop)
        n += 1
        err = abs(got - want) / max(want, 1e-300)
        worst = max(worst, err)
        assert err <= REL or (want == 0 and got == 0), (start, target, v, a, j, stop, got, want)
    assert n >= 1400, n


def test_least_time_refuses():
    # beyond v_max, and braking the acceleration at once passes v_max: SF_E_STATE; a bound
    # that is not finite: SF_E_LIMITS (the core's), InputError naming the value (Python's)
    assert _core.plan_least_time(0, 1.5, 0, 1, 1, 1, 1, False) == _core.E_STATE
    assert _core.plan_least_time(0, 0.9, 1, 0, 1, 1, 1, True) == _core.E_STATE
    assert _core.plan_least_time(0, 0, 0, 1, 1, 1, math.inf, False) == _core.E_LIMITS
    with pytest.raises(snapff.InputError, match=r"start = \(0.0, 1.5, 0.0\) is outside the bounds"):
        snapff.least_time((0.0, 1.5, 0.0), 1.0, 1.0, 1.0, 1.0)
    with pytest.raises(snapff.InputError, match=r"j_max = inf is out of range"):
        snapff.least_time((0.0, 0.0, 0.0), 1.0, 1.0, 1.0, math.inf)
    with pytest.raises(snapff.InputError, match=r"target = 'x' is not a real number"):
        snapff.least_time((0.0, 0.0, 0.0), "x", 1.0, 1.0, 1.0)


def test_least_time_bounds_the_plans():
    # Table I's running plan (3rd order): from each 10th sample, the plan to its own target (its
    # rest) takes no less than the least time, and at most 3 samples more (the grid's). Where
    # the least time is within a sample of the fastest stop's (the plan's last phases) it has
    # a kink, and the states' rounding moves it by more than their own: from sample 800 it is
    # 60.000007 samples where the rest takes 60. There the stop's time is the bound.
    ts = 0.25e-3
    table1 = snapff.plan(0.08, 0.5, 10.0, 2000.0, ts=ts)
    for k in range(0, table1.total_samples, 10):
        t = snapff.least_time(table1.state(k), 0.08, 0.5, 10.0, 2000.0)
        t_stop = snapff.least_time(table1.state(k), None, 0.5, 10.0, 2000.0)
        bound = t_stop if t - t_stop <= ts else t
        rest = snapff.plan_from(table1.state(k), 0.08, 0.5, 10.0, 2000.0, ts=ts).total_samples
        assert bound <= rest * ts * (1 + 1e-12) and rest <= math.ceil(t / ts) + 3, (k, t, t_stop, rest)
