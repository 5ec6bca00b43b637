"""How short the plans from a state are (issue 21), against independent references:

- Table I's running plan: from each of its 869 samples to its own target, the plan's own
  remaining samples (what a controller gets when it replans without a change);
- random running 4th-order plans (bounds over decades around Table I's): the same, from
  random samples;
- random retargets of random running plans against the LP oracle of the tests
  (tests/lp_oracle.py, scipy's HiGHS: the fewest samples of any profile with constant snap
  per sample and the bounds at every sample), held to the issue's 1 % + 2 samples.

Every plan is also checked for its bounds at every sample. Seeded: the same cases every run.
Takes a few minutes (the LP). `python bench/bench_plan_from_quality.py [N_LP]`.
"""

from __future__ import annotations

import math
import pathlib
import sys

import numpy as np

import snapff

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parents[1] / "tests"))
from lp_oracle import fewest_samples  # noqa: E402  (the tests' oracle)

TS = 0.25e-3
TABLE1 = (0.5, 10.0, 2000.0, 1e6)


def random_bounds(rng):
    return 10 ** rng.uniform(-2, 1), 10 ** rng.uniform(-1, 2), 10 ** rng.uniform(1, 4), 10 ** rng.uniform(3, 7)


def worst_ratio(p, bounds):
    """The largest |derivative| / bound over every sample of p."""
    s = p.sample()
    return max(float(np.max(np.abs(sig))) / b for sig, b in zip((s.velocity, s.acceleration, s.jerk, s.snap), bounds))


def restarts(run, target, bounds, ks):
    """(longer, shorter, refused, differences, worst bound ratio) of plans from samples ks of
    run back to its target, against its remaining samples."""
    longer = shorter = refused = 0
    diffs, worst = [], 0.0
    for k in ks:
        try:
            p = snapff.plan_from(run.state(int(k)), target, *bounds, ts=TS)
        except snapff.SnapffError:
            refused += 1
            continue
        d = p.total_samples - (run.total_samples - int(k))
        longer += d > 0
        shorter += d < 0
        if d:
            diffs.append(d)
        worst = max(worst, worst_ratio(p, bounds))
    return longer, shorter, refused, diffs, worst


def main(n_lp: int = 200) -> None:
    rng = np.random.default_rng(2026)
    t1 = snapff.plan(0.08, *TABLE1, ts=TS)
    lo, sh, rf, _, w = restarts(t1, 0.08, TABLE1, range(t1.total_samples + 1))
    print(f"Table I, same target from each of its {t1.total_samples + 1} samples: "
          f"{t1.total_samples + 1 - lo - sh - rf} exact, {lo} longer, {sh} shorter, {rf} refused; "
          f"bounds to {w:.12f} of their value")

    lo = sh = rf = n = 0
    diffs, w = [], 0.0
    while n < 1000:
        bounds = random_bounds(rng)
        x = 10 ** rng.uniform(-6, 0) * rng.choice([-1, 1])
        run = snapff.plan(x, *bounds, ts=TS)
        if run.total_samples > 20000:
            continue
        r = restarts(run, x, bounds, rng.integers(0, run.total_samples + 1, 5))
        lo, sh, rf, diffs, w = lo + r[0], sh + r[1], rf + r[2], diffs + r[3], max(w, r[4])
        n += 5
    d = np.array(diffs) if diffs else np.zeros(1)
    print(f"random plans, same target from {n} random samples: {n - lo - sh - rf} exact, {lo} longer "
          f"(median {np.median(d[d > 0]) if lo else 0:.0f}, max {d.max():.0f} samples), {sh} shorter "
          f"(down to {d.min():.0f}), {rf} refused; bounds to {w:.12f}")

    over, rows = 0, []
    while len(rows) < n_lp:
        bounds = random_bounds(rng)
        x = 10 ** rng.uniform(-6, 0) * rng.choice([-1, 1])
        run = snapff.plan(x, *bounds, ts=TS)
        if not 20 <= run.total_samples <= 500:
            continue
        start = run.state(int(rng.integers(1, run.total_samples)))
        target = float(x * rng.uniform(-0.5, 1.5))
        p = snapff.plan_from(start, target, *bounds, ts=TS)
        lp = fewest_samples(start, target, p.total_samples, v_max=bounds[0], a_max=bounds[1],
                            j_max=bounds[2], d_max=bounds[3], ts=TS)
        rows.append((p.total_samples, lp))
        over += p.total_samples > math.floor(1.01 * lp) + 2
    extra = np.array([a - b for a, b in rows])
    ratio = np.array([a / b for a, b in rows])
    print(f"random retargets against the LP ({n_lp}): {over} over 1 % + 2 samples; samples over the LP "
          f"median {np.median(extra):.0f}, p90 {np.percentile(extra, 90):.0f}, max {extra.max()}; "
          f"ratio max {ratio.max():.3f}")


if __name__ == "__main__":
    main(int(sys.argv[1]) if len(sys.argv) > 1 else 200)
