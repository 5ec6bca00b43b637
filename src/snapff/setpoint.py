"""Setpoints for the simulator.

For now: a symmetric 7-phase jerk-limited (3rd-order) point-to-point move on the sample
grid, built as an acceleration sequence a[k] whose position is the ZOH double integral
(block I of Fig. 8). Its phases are the continuous time-optimal ones rounded up to whole
samples, then the jerk is scaled so that the endpoint is exact; it respects every bound
but is not guaranteed grid-optimal. The time-optimal 4th-order planner of the C core
replaces it (see the planner issue).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .errors import InputError, check_int, check_real
from .simulate import zoh_position

__all__ = ["Setpoint", "jerk_limited_move"]


@dataclass(frozen=True, eq=False)
class Setpoint:
    """Sampled setpoint: position [m], velocity [m/s], acceleration [m/s^2] per sample."""

    time: np.ndarray
    position: np.ndarray
    velocity: np.ndarray
    acceleration: np.ndarray
    ts: float
    move_start: int      # first sample of the motion (after the rest before it)
    move_samples: int    # samples from start of motion to standstill


def _continuous_phases(x, v, a, j):
    """Durations (Tj, Ta, Tv) [s] of the continuous time-optimal symmetric 3rd-order move."""
    def phases(vp):
        if vp * j < a * a:
            tj, ta = np.sqrt(vp / j), 0.0
        else:
            tj, ta = a / j, vp / a - a / j
        return tj, ta

    tj, ta = phases(v)
    if x >= v * (2 * tj + ta):
        return tj, ta, (x - v * (2 * tj + ta)) / v
    lo, hi = 0.0, v                       # peak velocity not reached: bisect on it
    for _ in range(200):
        mid = 0.5 * (lo + hi)
        tj, ta = phases(mid)
        if mid * (2 * tj + ta) > x:
            hi = mid
        else:
            lo = mid
    tj, ta = phases(lo)
    return tj, ta, 0.0


def jerk_limited_move(distance: float, v_max: float, a_max: float, j_max: float, ts: float, *,
                      pre: int = 100, post: int = 1000) -> Setpoint:
    """Rest-to-rest move of ``distance`` [m] within v_max, a_max, j_max, sampled at ``ts``.

    ``pre`` and ``post`` rest samples pad the move (differentiating feedforward filters
    and the settling after the move need them).
    """
    x = check_real("distance", distance, unit="m")
    if x == 0:
        raise InputError("distance = 0 is out of range: must be non-zero [m]")
    v = check_real("v_max", v_max, lo=0, lo_open=True, unit="m/s")
    a = check_real("a_max", a_max, lo=0, lo_open=True, unit="m/s^2")
    j = check_real("j_max", j_max, lo=0, lo_open=True, unit="m/s^3")
    ts = check_real("ts", ts, lo=0, lo_open=True, unit="s")
    pre = check_int("pre", pre, lo=1, unit="samples")
    post = check_int("post", post, lo=0, unit="samples")
    sign, x = np.sign(x), abs(x)
    tj, ta, tv = _continuous_phases(x, v, a, j)
    n = [max(1, int(np.ceil(t / ts - 1e-9))) if i == 0 else int(np.ceil(t / ts - 1e-9))
         for i, t in enumerate((tj, ta, tv))]
    for _ in range(100000):
        nj, na, nv = n
        jerk = np.concatenate([np.ones(nj), np.zeros(na), -np.ones(nj), np.zeros(nv),
                               -np.ones(nj), np.zeros(na), np.ones(nj)])
        acc_unit = np.concatenate([[0.0], np.cumsum(jerk) * ts])   # a[k], ends at 0
        pos_unit = zoh_position(acc_unit, ts)
        vel_unit = np.concatenate([[0.0], np.cumsum(acc_unit) * ts])[:-1]
        scale = x / (pos_unit[-1] + ts * vel_unit[-1] + ts * ts / 2 * acc_unit[-1])
        if scale <= j * (1 + 1e-12) and scale * acc_unit.max() <= a * (1 + 1e-12) and \
                scale * vel_unit.max() <= v * (1 + 1e-12):
            break
        # a bound is exceeded after rounding: lengthen the phase that limits it
        if scale * vel_unit.max() > v:
            n[2] += 1
        elif scale * acc_unit.max() > a:
            n[1] += 1
        else:
            n[2] += 1
    acc = np.concatenate([np.zeros(pre), sign * scale * acc_unit, np.zeros(post)])
    pos = zoh_position(acc, ts)
    vel = np.concatenate([[0.0], np.cumsum(acc) * ts])[:-1]
    time = np.arange(acc.size) * ts
    return Setpoint(time, pos, vel, acc, ts, pre, acc_unit.size)
