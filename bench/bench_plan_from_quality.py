"""How short the plans from a state are (issue 21), against independent references:

- Table I's running plan: from each of its 869 samples to its own target, the plan's own
  remaining samples (what a controller gets when it replans without a change);
- random running 4th-order plans (bounds over decades around Table I's): the same, from
  random samples;
- random retargets of random running plans against the LP oracle of the tests
  (tests/lp_oracle.py, scipy's HiGHS: the fewest samples of any profile with constant snap
  per sample and the bounds at every sample), held to the issue's 1 % + 2 samples;
- the same with the state drawn phase by phase (each of a plan's phases as often: the jerk
  and acceleration plateaus, the cruise and the transitions between), half of the targets
  within 5 % of the move of where a stop from there comes to rest, a quarter within 20 % of
  the running target, a quarter anywhere within twice the move;
- where a plan is over 1 % + 2 samples of that LP (which holds the bounds at the samples
  only), the LP with |a| and |v| held at 7 instants within each sample too, as the planner
  holds them: still a lower bound on the plan's samples, and a tighter one;
- from a cruise (a = j = 0), targets within 3 cruise samples of the stop's rest point;
- 3rd-order retargets against Ruckig (continuous-time, time-optimal), half of the targets near
  the stop's rest point, held to the issue's 4 samples.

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
from ruckig_oracle import ruckig_duration  # noqa: E402  (the tests' 3rd-order oracle)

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

    rows = []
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
        rows.append((p.total_samples, lp, (start, target, bounds)))
    report("random retargets against the LP", rows)
    report("states phase by phase, targets near the stop, the running target, anywhere, against the LP",
           lp_rows(phase_uniform(rng, n_lp)))
    report("from a cruise, targets within 3 cruise samples of the stop, against the LP",
           lp_rows(cruise_edges(rng, n_lp // 4)))
    third_order_near_the_stop(rng, 20 * n_lp)


def third_order_near_the_stop(rng, n):
    """3rd-order retargets against Ruckig: states phase by phase (60 %) or at random samples of
    random running plans, half the targets within 5 % of the move of where a stop from there
    comes to rest, a quarter near the running target, a quarter anywhere within twice the move;
    snapff's samples over Ruckig's continuous-time duration (tests/test_plan_from_ruckig.py's
    convention)."""
    over = []
    while len(over) < n:
        v, a, j = 10 ** rng.uniform(-2, 1), 10 ** rng.uniform(-1, 2), 10 ** rng.uniform(1, 4)
        x = 10 ** rng.uniform(-5, 0) * rng.choice([-1, 1])
        run = snapff.plan(x, v, a, j, ts=TS)
        if not 2 <= run.total_samples <= 1500:
            continue
        phases = run.phase_samples
        if rng.uniform() < 0.6:
            ph = int(rng.integers(0, len(phases)))
            if phases[ph] == 0:
                continue
            k = sum(phases[:ph]) + int(rng.integers(0, phases[ph]))
        else:
            k = int(rng.integers(1, run.total_samples))
        if k == 0:
            continue
        start = run.state(k)
        c = rng.uniform()
        target = float(snapff.stop(start, v, a, j, ts=TS).final_position + rng.uniform(-0.05, 0.05) * abs(x)
                       if c < 0.5 else x * (rng.uniform(0.8, 1.2) if c < 0.75 else rng.uniform(-2, 2)))
        try:
            duration = ruckig_duration("retarget", start, target, v, a, j)
        except RuntimeError:
            continue
        over.append(snapff.plan_from(start, target, v, a, j, ts=TS).total_samples - duration / TS)
    d = np.array(over)
    print(f"3rd order, targets near the stop (half), the running target, anywhere, against Ruckig ({n}): "
          f"{int(np.sum(d > 4))} over 4 samples; samples over Ruckig median {np.median(d):.2f}, "
          f"p99 {np.percentile(d, 99):.2f}, max {d.max():.2f}")


def lp_rows(cases):
    """(plan's samples, LP's) for (start, target, bounds) cases"""
    rows = []
    for start, target, bounds in cases:
        p = snapff.plan_from(start, target, *bounds, ts=TS)
        lp = fewest_samples(start, target, p.total_samples, v_max=bounds[0], a_max=bounds[1],
                            j_max=bounds[2], d_max=bounds[3], ts=TS)
        rows.append((p.total_samples, lp, (start, target, bounds)))
    return rows


def over_the_lp(samples, lp):
    return samples > math.floor(1.01 * lp) + 2


def report(name, rows):
    """rows: (plan's samples, LP's, case); where a plan is over 1 % + 2 of the LP, the LP
    with the bounds within the samples too (which the planner holds) for it"""
    extra = np.array([a - b for a, b, _ in rows])
    over = [(a, b, case) for a, b, case in rows if over_the_lp(a, b)]
    print(f"{name} ({len(rows)}): {len(over)} over 1 % + 2 samples; samples over the LP median "
          f"{np.median(extra):.0f}, p90 {np.percentile(extra, 90):.0f}, max {extra.max()}; "
          f"ratio max {max(a / b for a, b, _ in rows):.3f}")
    for a, b, (start, target, bounds) in over:
        within = fewest_samples(start, target, a, v_max=bounds[0], a_max=bounds[1], j_max=bounds[2],
                                d_max=bounds[3], ts=TS, between=8)
        print(f"  over: {a} samples, the LP {b}; with the bounds within the samples too {within} "
              f"({'over' if over_the_lp(a, within) else 'within'} 1 % + 2 of that)")


def phase_uniform(rng, n):
    """States drawn phase by phase on random running plans, targets near the stop's rest
    point (half), near the running target (a quarter), anywhere (a quarter)."""
    cases = []
    while len(cases) < n:
        bounds = random_bounds(rng)
        x = 10 ** rng.uniform(-5, 0) * rng.choice([-1, 1])
        run = snapff.plan(x, *bounds, ts=TS)
        if run.total_samples > 1500:
            continue
        phases = run.phase_samples
        ph = int(rng.integers(0, len(phases)))
        if phases[ph] == 0:
            continue
        k = sum(phases[:ph]) + int(rng.integers(0, phases[ph]))
        if k == 0:
            continue
        start = run.state(k)
        kind = len(cases) % 4
        if kind >= 2:
            target = snapff.stop(start, *bounds, ts=TS).final_position + rng.uniform(-0.05, 0.05) * abs(x)
        else:
            target = x * (rng.uniform(0.8, 1.2) if kind == 0 else rng.uniform(-2, 2))
        if snapff.plan_from(start, float(target), *bounds, ts=TS).total_samples <= 1500:
            cases.append((start, float(target), bounds))
    return cases


def cruise_edges(rng, n):
    """From a cruise sample of random running plans, targets within 3 cruise samples of where
    a stop from there comes to rest."""
    cases = []
    while len(cases) < n:
        bounds = random_bounds(rng)
        x = 10 ** rng.uniform(-4, 0) * rng.choice([-1, 1])
        run = snapff.plan(x, *bounds, ts=TS)
        phases = run.phase_samples
        if len(phases) != 15 or phases[7] < 3 or run.total_samples > 1500:
            continue
        k = sum(phases[:7]) + int(rng.integers(0, phases[7]))
        start = run.state(k)
        rest = snapff.stop(start, *bounds, ts=TS).final_position
        cases.append((start, float(rest + rng.uniform(-3, 3) * start[1] * TS), bounds))
    return cases


if __name__ == "__main__":
    main(int(sys.argv[1]) if len(sys.argv) > 1 else 200)
