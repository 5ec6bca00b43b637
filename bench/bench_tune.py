"""Tuner speed: one update on a 3000-sample trace of the Table I move (200 rest samples
before, 1931 after), with the paper's two terms and with all six (velocity, coulomb,
acceleration, jerk, snap, offset), on the reference axis's machine with friction, through the
API a user calls. Peers in the same run: one snapff.simulate of the trial (what a trial costs
to make) and numpy's least squares of the six regressors on the trace. Medians of 15 runs
(each update on a fresh copy of the tuner, copied outside the timing).

Run:  .venv/bin/python bench/bench_tune.py
"""

from __future__ import annotations

import copy
import statistics
import time
import warnings

import numpy as np

import snapff
from snapff.tuning import DEMO_FRICTION, reference_machine

RUNS = 15
SIX = ("velocity", "coulomb", "acceleration", "jerk", "snap", "offset")


def median_ms(fn, setup=lambda: None) -> float:
    times = []
    for _ in range(RUNS):
        arg = setup()
        t0 = time.perf_counter()
        fn(arg)
        times.append(time.perf_counter() - t0)
    return statistics.median(times) * 1e3


def main() -> None:
    warnings.simplefilter("ignore", snapff.SnapffWarning)
    cfg = snapff.reference_axis()
    ctrl, prof = cfg.controller(), cfg.setpoint.profile(cfg.ts)
    post = 3000 - 200 - prof.total_samples - 1
    machine = reference_machine(cfg.plant)
    rows = []
    for terms in (("acceleration", "snap"), SIX):
        kw = {} if len(terms) == 6 else dict(max_unexplained=float("inf"), check_sign=False)
        tuner = snapff.Tuner(cfg.plant, ctrl, prof, pre=200, post=post, terms=terms, **kw)
        sig = tuner.feedforward()
        e = snapff.simulate(machine, ctrl, sig.reference, sig.force, friction=DEMO_FRICTION, noise_std=2e-9,
                            seed=1).measured_error
        assert e.size == 3000
        t_up = median_ms(lambda t: t.update(e), lambda: copy.deepcopy(tuner))
        rows.append((terms, t_up))
    t_sim = median_ms(lambda _: snapff.simulate(machine, ctrl, sig.reference, sig.force, friction=DEMO_FRICTION,
                                                noise_std=2e-9, seed=1))
    basis = tuner._r.z
    t_ls = median_ms(lambda _: np.linalg.lstsq(basis, e, rcond=None))
    print(f"\ntuner: one update on a {e.size}-sample trace; medians of {RUNS}")
    for terms, t in rows:
        print(f"  update, {len(terms)} terms                         {t:8.2f} ms  (budget 5 ms; "
              f"{t / t_sim:.1f}x one simulate of the trial)")
    print(f"  simulate of the trial (the peer)            {t_sim:8.2f} ms")
    print(f"  numpy lstsq, 6 regressors on the trace      {t_ls:8.2f} ms")


if __name__ == "__main__":
    main()
