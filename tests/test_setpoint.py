"""Planner: the paper's sample counts, bounds, endpoint, whole-sample phases, grid optimality
against an independent brute force, the continuous optimum where it falls on the grid, and
Ruckig's continuous-time optimum as a lower bound."""
import functools
import json
import math
import time

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import snapff
from snapff.cli import main

TS = 0.25e-3
TOL = 1 + 1e-12  # bounds hold to the rounding of decimal inputs


@pytest.mark.parametrize("d_max, expected", [(1e6, 868), (1e7, 861), (1e8, 861), (1e10, 861), (None, 860)])
def test_paper_case_sample_counts(d_max, expected):
    assert snapff.plan(0.08, 0.5, 10.0, 2000.0, d_max, ts=TS).total_samples == expected


def test_paper_case_phases_and_peaks():
    p = snapff.plan(0.08, 0.5, 10.0, 2000.0, 1e6, ts=TS)
    assert p.phase_samples == (8, 12, 8, 172, 8, 12, 8, 412, 8, 12, 8, 172, 8, 12, 8)
    assert (p.peak_velocity, p.peak_acceleration, p.peak_jerk, p.peak_snap) == pytest.approx(
        (0.5, 10.0, 2000.0, 1e6), rel=1e-14)
    three = snapff.plan(0.08, 0.5, 10.0, 2000.0, ts=TS)
    assert three.phase_samples == (20, 180, 20, 420, 20, 180, 20)   # 0.045/0.00025 = 180, not 181
    assert three.peak_snap is None and three.order == 3


# -- an independent brute force over whole-sample phase lengths --------------------------

PATTERNS = {  # sign of the top derivative per phase, and which length each phase has
    4: ([1, 0, -1, 0, -1, 0, 1, 0, -1, 0, 1, 0, 1, 0, -1], [0, 1, 0, 2, 0, 1, 0, 3, 0, 1, 0, 2, 0, 1, 0]),
    3: ([1, 0, -1, 0, -1, 0, 1], [0, 1, 0, 2, 0, 1, 0]),
    2: ([1, 0, -1], [0, 1, 0]),
}
WEIGHTS = {4: (8, 4, 2, 1), 3: (4, 2, 1), 2: (2, 1)}
NMAX = 72


@functools.lru_cache(maxsize=None)
def unit_table(order):
    """All phase-length sets with at most NMAX samples, and for each the distance and the
    peaks of a unit top derivative at ts = 1, by integrating the phases exactly."""
    w = WEIGHTS[order]
    grids = np.meshgrid(*[np.arange(0, NMAX // wi + 1) for wi in w], indexing="ij")
    n = np.stack([g.ravel() for g in grids], axis=1)
    n = n[(n[:, 0] >= 1) & (n @ np.array(w) <= NMAX)]
    sign, which = PATTERNS[order]
    state = np.zeros((n.shape[0], 4))  # p, v, a, j
    peaks = np.zeros((n.shape[0], 3))  # v, a, j
    for sgn, lvl in zip(sign, which):
        tau = n[:, lvl].astype(float)
        p, v, a, j = state.T
        if order == 4:
            s = sgn
            p, v, a, j = (p + tau * (v + tau * (a / 2 + tau * (j / 6 + tau * s / 24))),
                          v + tau * (a + tau * (j / 2 + tau * s / 6)), a + tau * (j + tau * s / 2), j + tau * s)
        elif order == 3:
            j = np.full_like(p, sgn)
            p, v, a = p + tau * (v + tau * (a / 2 + tau * j / 6)), v + tau * (a + tau * j / 2), a + tau * j
        else:
            a = np.full_like(p, sgn)
            p, v = p + tau * (v + tau * a / 2), v + tau * a
        state = np.stack([p, v, a, j], axis=1)
        peaks = np.maximum(peaks, np.abs(state[:, 1:4]))
    return n @ np.array(w), state[:, 0], peaks


def brute_force(order, x, v, a, j, d, ts):
    total, dist, peaks = unit_table(order)
    bounds = [v, a, j, d][:order]
    amp = np.full(total.shape, np.inf)
    for m in range(order - 1):  # velocity, acceleration, jerk peaks scale with ts^(order-1-m)
        amp = np.minimum(amp, bounds[m] / (peaks[:, m] * ts ** (order - 1 - m)))
    amp = np.minimum(amp, bounds[order - 1])
    ok = amp * dist * ts ** order >= abs(x) * (1 - 1e-12)
    return int(total[ok].min()) if np.any(ok) else None


@st.composite
def small_case(draw):
    ts = 10 ** draw(st.floats(-5, -2))
    x = draw(st.sampled_from([-1, 1])) * 10 ** draw(st.floats(-7, 1))
    # bounds set from continuous phase durations of a few samples, so the optimum is small
    v = abs(x) / (ts * draw(st.floats(2, 30)))
    a = v / (ts * draw(st.floats(0.3, 12)))
    j = a / (ts * draw(st.floats(0.2, 6)))
    d = j / (ts * draw(st.floats(0.2, 4)))
    return x, v, a, j, d, ts


@st.composite
def low_snap_case(draw):
    """A snap bound far below j / ts: the snap phase could last 40 .. 400 samples."""
    x, v, a, j, d, ts = draw(small_case())
    return x, v, a, j, j / (ts * draw(st.floats(40, 400))), ts


@settings(max_examples=100, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(low_snap_case())
def test_low_snap_bound_grid_optimal_against_brute_force(case):
    x, v, a, j, d, ts = case
    p = snapff.plan(x, v, a, j, d, ts=ts)
    bf = brute_force(4, x, v, a, j, d, ts)
    if p.total_samples <= NMAX:
        assert p.total_samples == bf
    else:                      # then no profile of at most NMAX samples may exist either
        assert bf is None


@settings(max_examples=150, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(small_case(), st.sampled_from([2, 3, 4]))
def test_grid_optimal_against_brute_force(case, order):
    x, v, a, j, d, ts = case
    p = snapff.plan(x, v, a, j if order >= 3 else None, d if order == 4 else None, ts=ts)
    bf = brute_force(order, x, v, a, j, d, ts)
    assert bf is not None and p.total_samples <= NMAX
    assert p.total_samples == bf


@st.composite
def wide_case(draw):
    return (draw(st.sampled_from([-1, 1])) * 10 ** draw(st.floats(-7, 1)),  # 1e-7 .. 10 m
            10 ** draw(st.floats(-3, 1)), 10 ** draw(st.floats(-1, 3)), 10 ** draw(st.floats(0, 5)),
            10 ** draw(st.floats(2, 9)), 10 ** draw(st.floats(-5, -2)))      # Ts 1e-5 .. 1e-2


@settings(max_examples=300, deadline=None)
@given(wide_case(), st.sampled_from([2, 3, 4]))
def test_bounds_endpoint_whole_samples(case, order):
    x, v, a, j, d, ts = case
    p = snapff.plan(x, v, a, j if order >= 3 else None, d if order == 4 else None, ts=ts)
    assert len(p.phase_samples) == {2: 3, 3: 7, 4: 15}[order]
    assert all(isinstance(n, int) and n >= 0 for n in p.phase_samples)
    assert sum(p.phase_samples) == p.total_samples
    assert abs(p.final_position - x) <= 1e-12 * abs(x)
    assert p.peak_velocity <= v * TOL and p.peak_acceleration <= a * TOL
    if order >= 3:
        assert p.peak_jerk <= j * TOL
    if order == 4:
        assert p.peak_snap <= d * TOL
    if p.total_samples <= 100_000:
        s = p.sample(pre=2, post=2)
        assert np.max(np.abs(s.velocity)) <= v * TOL * (1 + 1e-9)
        assert np.max(np.abs(s.acceleration)) <= a * TOL * (1 + 1e-9)
        if order >= 3:
            assert np.max(np.abs(s.jerk)) <= j * TOL * (1 + 1e-9)
        assert s.position[-1] == x and s.position[0] == 0
        assert np.all(np.sign(x) * np.diff(s.position) >= -1e-15 * abs(x))  # monotone


@settings(max_examples=100, deadline=None)
@given(st.integers(1, 40), st.integers(0, 300), st.integers(0, 900), st.floats(-5, -2), st.floats(-3, 1))
def test_third_order_equals_continuous_optimum_on_the_grid(nj, na, nv, log_ts, log_j):
    # bounds whose continuous time-optimal phases are nj, na, nv whole samples
    ts, j = 10 ** log_ts, 10 ** log_j
    a = j * nj * ts
    v = a * (nj + na) * ts
    x = v * (2 * nj + na + nv) * ts
    p = snapff.plan(x, v, a, j, ts=ts)
    assert p.total_samples == 4 * nj + 2 * na + nv
    assert p.phase_samples[:4] == (nj, na, nj, nv)


def test_never_faster_than_ruckig_continuous_optimum():
    ruckig = pytest.importorskip("ruckig")
    otg = ruckig.Ruckig(1)
    rng = np.random.default_rng(5)
    for _ in range(300):
        x, v, a, j = 10 ** rng.uniform(-6, 0), 10 ** rng.uniform(-2, 0), 10 ** rng.uniform(0, 2), 10 ** rng.uniform(2, 4)
        ts = 10 ** rng.uniform(-4.5, -3)
        inp = ruckig.InputParameter(1)
        inp.current_position, inp.target_position = [0.0], [x]
        inp.max_velocity, inp.max_acceleration, inp.max_jerk = [v], [a], [j]
        traj = ruckig.Trajectory(1)
        otg.calculate(inp, traj)
        n = snapff.plan(x, v, a, j, ts=ts).total_samples
        assert n * ts >= traj.duration * (1 - 1e-9)
        assert n * ts <= traj.duration + 6 * ts     # rounding to the grid costs a few samples


def test_sampler_is_closed_form_and_rests_outside():
    p = snapff.plan(0.08, 0.5, 10.0, 2000.0, 1e6, ts=TS)
    s = p.sample(pre=5, post=5)
    assert len(s.position) == 5 + 868 + 1 + 5 and s.move_start == 5 and s.index[5] == 0
    assert np.all(s.position[:6] == 0) and np.all(s.position[-6:] == 0.08)
    # derivative consistency: the sampled position differences match the velocity integral
    np.testing.assert_allclose(np.diff(s.position) / TS, 0.5 * (s.velocity[1:] + s.velocity[:-1]), atol=2e-4)
    # the peak acceleration phase holds exactly a_max at its samples
    assert np.max(s.acceleration) == pytest.approx(10.0, rel=1e-14)


def test_spectrum_falls_off_with_the_profile_order():
    p4 = snapff.plan(0.08, 0.5, 10.0, 2000.0, 1e6, ts=TS).spectrum()
    p3 = snapff.plan(0.08, 0.5, 10.0, 2000.0, ts=TS).spectrum()
    lo = (p4.freq_hz > 0.5) & (p4.freq_hz < 2)
    np.testing.assert_allclose(p4.position[lo], p3.position[lo], rtol=0.05)   # same low-frequency content
    hi = (p4.freq_hz > 1000) & (p4.freq_hz < 2000)
    assert np.max(p4.position[hi]) < 0.1 * np.max(p3.position[hi])   # one more order of roll-off
    # far below 1 / (move time) |R(f)| is that of the step: x / (2 pi f)
    fine = snapff.plan(0.08, 0.5, 10.0, 2000.0, 1e6, ts=TS).spectrum(n_fft=1 << 17)
    assert fine.position[2] == pytest.approx(0.08 / (2 * np.pi * fine.freq_hz[2]), rel=1e-3)


def test_plan_axes_straight_line_within_each_bound():
    axes = snapff.plan_axes([0.08, -0.03, 0.0], [0.5, 0.1, 0.5], 10.0, 2000.0, [1e6, 1e6, 1e5], ts=TS)
    assert len({a.total_samples for a in axes}) == 1 and len({a.phase_samples for a in axes}) == 1
    for a, vmax in zip(axes[:2], (0.5, 0.1)):
        assert a.peak_velocity <= vmax * TOL and a.peak_acceleration <= 10 * TOL and a.peak_jerk <= 2000 * TOL
    s0, s1, s2 = (a.sample() for a in axes)
    np.testing.assert_allclose(s1.position, -0.375 * s0.position, rtol=1e-12, atol=1e-18)  # a straight line
    assert np.all(s2.position == 0)
    # equal bounds: the longer axis alone sets the duration
    same = snapff.plan_axes([0.08, 0.02], 0.5, 10.0, 2000.0, 1e6, ts=TS)
    assert same[0].total_samples == snapff.plan(0.08, 0.5, 10.0, 2000.0, 1e6, ts=TS).total_samples


@pytest.mark.parametrize("args, field", [
    ((0.08, 0.0, 10.0), "v_max"), ((0.08, float("nan"), 10.0), "v_max"), ((0.08, 0.5, -1.0), "a_max"),
    ((0.08, 0.5, 10.0, 0.0), "j_max"), ((0.08, 0.5, 10.0, 2000.0, -5.0), "d_max"),
    ((float("inf"), 0.5, 10.0), "distance"), ((0.0, 0.5, 10.0), "distance"),
    ((0.08, 0.5, 10.0, None, 1e6), "needs j_max"),
])
def test_bad_plan_input(args, field):
    with pytest.raises(snapff.InputError, match=field):
        snapff.plan(*args, ts=TS)
    with pytest.raises(snapff.InputError, match="ts"):
        snapff.plan(0.08, 0.5, 10.0, ts=0.0)


def test_failed_compute_leaves_profile_unchanged():
    p = snapff.plan(0.08, 0.5, 10.0, 2000.0, 1e6, ts=TS)
    with pytest.raises(snapff.InputError):
        p.compute(0.08, 0.5, 10.0, -1.0, ts=TS)
    assert p.total_samples == 868 and p.order == 4


def test_cli_plan_json_and_csv(tmp_path, capsys):
    csv = tmp_path / "p.csv"
    assert main(["plan", "--distance", "0.08", "--v-max", "0.5", "--a-max", "10", "--j-max", "2000",
                 "--d-max", "1e6", "--ts", "0.00025", "--json", "--csv", str(csv)]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["total_samples"] == 868 and out["total_time"] == pytest.approx(0.217)
    assert set(out) >= {"total_samples", "total_time", "phase_samples", "peak_velocity", "peak_acceleration",
                        "peak_jerk", "peak_snap", "final_position"}
    assert out["final_position"] == 0.08
    lines = csv.read_text().splitlines()
    assert lines[0] == "t [s],pos [m],vel [m/s],acc [m/s^2],jerk [m/s^3],snap [m/s^4]"
    assert len(lines) == 1 + 869
    assert main(["plan", "--distance", "0.08", "--v-max", "0.5", "--a-max", "10", "--ts", "0.00025",
                 "--json"]) == 0
    assert json.loads(capsys.readouterr().out)["peak_jerk"] is None


@pytest.mark.parametrize("argv", [
    ["--v-max", "-0.5"], ["--ts", "0"], ["--distance", "inf"], ["--a-max", "nan"], ["--v-max", "fast"]])
def test_cli_plan_bad_input_exit_2(argv, capsys, tmp_path):
    base = {"--distance": "0.08", "--v-max": "0.5", "--a-max": "10", "--ts": "0.00025"}
    base.update(dict(zip(argv[::2], argv[1::2])))
    args = ["plan"] + [t for kv in base.items() for t in kv] + ["--csv", str(tmp_path / "x.csv")]
    assert main(args) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith("snapff")
    assert not (tmp_path / "x.csv").exists()


# -- every call returns within a bound: the inputs that hung or went wrong ---------------

@pytest.mark.parametrize("extra", [
    ["--a-max", "1e20", "--j-max", "2000"],                    # hung for ten minutes (3rd order)
    ["--a-max", "1e16", "--j-max", "2000"],                    # 3rd order hung from 1e16
    ["--a-max", "1e20", "--j-max", "2000", "--d-max", "1e6"],  # 4th order from 1e20
    ["--a-max", "1e300", "--j-max", "2000", "--d-max", "1e6"],
])
def test_cli_plan_huge_bound_returns_a_plan_quickly(extra, capsys):
    t0 = time.perf_counter()
    assert main(["plan", "--distance", "0.5", "--v-max", "0.5", "--ts", "0.00025", "--json"] + extra) == 0
    assert time.perf_counter() - t0 < 5   # the CLI's start included; the planner takes microseconds
    out = json.loads(capsys.readouterr().out)
    assert abs(out["final_position"] - 0.5) <= 4e-12 * 0.5
    assert out["peak_velocity"] <= 0.5 * TOL and out["peak_jerk"] <= 2000 * TOL


def test_cli_plan_tiny_bound_says_how_many_samples(capsys):
    t0 = time.perf_counter()
    assert main(["plan", "--distance", "0.5", "--v-max", "0.5", "--a-max", "1e-300", "--j-max", "2000",
                 "--ts", "0.00025"]) == 2
    assert time.perf_counter() - t0 < 5
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "samples" in err[0] and "2^52" in err[0] and "1e153.8 samples" in err[0]


@pytest.mark.parametrize("args, kwargs, match", [
    ((0.08, 0.5, 1e-40), {"ts": 2.5e-4}, r"needs at least 1e2\d\.\d samples, more than the planner's cap of 2\^52"),
    ((0.08, 0.5, 10.0, 2000.0, 1e-300), {"ts": 2.5e-4}, r"cap of 2\^52"),
    ((0.5, 0.5, 1.0), {"ts": 1e195}, r"ts = 1e\+195 is out of range"),             # ended at twice the distance
    ((0.5, 0.5, 1.0, 2000.0, 1e6), {"ts": 1e100}, r"ts = 1e\+100 is out of range"),  # snap underflowed
])
def test_extreme_plans_refused_quickly_naming_the_cause(args, kwargs, match):
    t0 = time.perf_counter()
    with pytest.raises(snapff.InputError, match=match):
        snapff.plan(*args, **kwargs)
    assert time.perf_counter() - t0 < 1


@settings(max_examples=200, deadline=None)
@given(st.floats(-12, 12), st.floats(-30, 30), st.floats(-30, 30), st.floats(-30, 30), st.floats(-30, 30),
       st.floats(-9, 0), st.sampled_from([2, 3, 4]))
def test_wide_range_plan_holds_or_is_refused(lx, lv, la, lj, ld, lt, order):
    x, ts = 10.0 ** lx, 10.0 ** lt
    v, a, j, d = 10.0 ** lv, 10.0 ** la, 10.0 ** lj, 10.0 ** ld
    try:
        p = snapff.plan(x, v, a, j if order >= 3 else None, d if order == 4 else None, ts=ts)
    except snapff.InputError as e:
        assert "samples" in str(e) or "ts =" in str(e)
        return
    assert abs(p.final_position - x) <= 4e-12 * x and p.total_samples <= 2 ** 52
    assert p.peak_velocity <= v * (1 + 4e-12) and p.peak_acceleration <= a * (1 + 4e-12)


# -- grid optimality where brute force cannot go: exact arithmetic -----------------------

def _levels(p):
    ph = p.phase_samples
    n = [ph[i] for i in {4: (0, 1, 3, 7), 3: (0, 1, 3), 2: (0, 1)}[p.order]]
    q = []
    for ni in n:
        q.append(ni + sum(q))
    return q


def _exact_best_tail(S, Y, C):
    """Fewest u + w with u >= max(S, 1), w >= S + u, w >= C, u w >= Y (Y a Fraction), exactly:
    the cost falls to the crossing of u + ceil(Y/u) with the rest or to its turning point."""
    ulo = max(S, 1)
    cost = lambda u: u + max(S + u, C, math.ceil(Y / u))
    r = math.isqrt(math.ceil(Y))
    lo, hi = ulo, max(ulo, r + 2)
    while lo < hi:   # crossing: smallest u with u max(S + u, C) >= Y
        m = (lo + hi) // 2
        lo, hi = (lo, m) if m * max(S + m, C) >= Y else (m + 1, hi)
    cands = {ulo} | set(range(max(ulo, lo - 2), lo + 3)) | set(range(max(ulo, r - 2), r + 3))
    return min(cost(u) for u in cands)


@pytest.mark.parametrize("seed", range(12))
def test_grid_optimal_at_scale_exact(seed):
    """Plans of 1e6 .. 1e15 samples: feasible in exact rational arithmetic (to 1e-14 of the
    tolerance), and no shorter move among the neighbours and along the directions where many
    phase sets are nearly as short (q1 + q2 split evenly; in 4th order q2 + q3 too), each with
    its exact best tail (a shorter one must hold with a margin of 1e-14)."""
    from fractions import Fraction as F
    rng = np.random.default_rng(seed)
    order = 3 + seed % 2
    g = 6 + 9 * seed / 11                          # 10^6 .. 10^15 samples
    h, x = 10 ** rng.uniform(-6, -3), 10 ** rng.uniform(-3, 1)
    r = 10 ** rng.uniform(0, g, 4)
    v = x / (h * r[3]); a = v / (h * r[2]); j = a / (h * r[1]); d = j / (h * r[0])
    p = snapff.plan(x, v, a, j, d if order == 4 else None, ts=h)
    q, N = _levels(p), p.total_samples
    assert sum(q) == N
    b = [d, j, a, v][4 - order:]
    tol = 1 - F(1e-12)
    Y = [F(x) / (F(b[i]) * F(h) ** (order - i)) * tol for i in range(order)]
    prod = 1
    for i in range(order - 1, -1, -1):
        prod *= q[i]
        assert prod >= Y[i] * (1 - F(1, 10 ** 14))
    Ym = [y * (1 + F(1, 10 ** 14)) for y in Y]
    Cm = math.ceil(Ym[-1])
    probes = []
    s12 = q[0] + q[1]
    for s in range(s12 - 60, s12 + 61):
        for q1 in (s // 2, (s + 1) // 2, s // 2 - 1):
            if q1 >= 1:
                probes.append([q1, s - q1] if order == 4 else [q1])
    for dq in range(-6, 7):
        probes.append([q[0] + dq] + ([q[1]] if order == 4 else []))
        if order == 4:
            probes.append([q[0], q[1] + dq])
    if order == 4:
        s23 = q[1] + q[2]
        for s in range(s23 - 60, s23 + 61):
            for e in (0, 1, 2):
                probes.append([q[0], (s - q[0] - e) // 2])
    for pr in probes:
        if pr[0] < 1 or (order == 4 and pr[1] < pr[0]):
            continue
        Yt, prod = Ym[order - 2], 1
        for i in range(order - 3, -1, -1):
            prod *= pr[i]
            Yt = max(Yt, Ym[i] / prod)
        assert sum(pr) + _exact_best_tail(sum(pr), Yt, Cm) >= N, (pr, q)


# snapff.plan is a builtin with a native fast path for Python floats and ints; every other call and
# every refusal runs setpoint._plan. Both must give the same profile or the same error.
def _outcome(fn, args, kwargs):
    try:
        p = fn(*args, **kwargs)
    except Exception as e:  # noqa: BLE001 -- the error itself is compared
        return type(e), str(e)
    return type(p), (p.order, p.ts, p.distance, p.total_samples, p.phase_samples, p.peak_velocity,
                     p.peak_acceleration, p.peak_jerk, p.peak_snap, p.final_position)


_IN_RANGE = st.floats(1e-3, 1e4)  # plannable moves: the fast path's success
class _Float(float):
    """A float subclass defined in Python: not the fast path's."""


_ANY = st.one_of(st.floats(allow_nan=True, allow_infinity=True), st.integers(-3, 10 ** 6), st.none(),
                 st.just("1.0"), _IN_RANGE.map(np.float64), _IN_RANGE.map(np.float32), st.integers(1, 99).map(np.int64),
                 st.booleans(), _IN_RANGE.map(_Float), st.just(10 ** 400), st.just(-(10 ** 400)),
                 st.just(10 ** 5000))  # more digits than str() of an int gives: the message says "about 10^5000"


@st.composite
def plan_call(draw):
    """Arguments for plan: mostly the fast path's form (3 to 5 Python floats, None for an
    omitted bound, ts by keyword), else any value or form."""
    n = draw(st.integers(3, 5) if draw(st.integers(0, 9)) else st.sampled_from([2, 6]))
    args = [draw(_ANY) if draw(st.integers(0, 9)) == 0 else
            None if i >= 3 and draw(st.integers(0, 5)) == 0 else draw(_IN_RANGE) for i in range(n)]
    ts = draw(_ANY) if draw(st.integers(0, 9)) == 0 else draw(st.floats(1e-5, 1e-2))
    how = draw(st.sampled_from(["ts"] * 6 + ["keyword-order", "positional-ts", "no-ts"]))
    kwargs = {"ts": ts}
    if how == "keyword-order" and len(args) >= 4:  # j_max by keyword: not the fast path's form
        kwargs["j_max"] = args.pop(3)
        args = args[:3]
    elif how == "positional-ts":
        args, kwargs = args + [ts], {}
    elif how == "no-ts":
        kwargs = {}
    return args, kwargs


@settings(max_examples=400, deadline=None)
@given(plan_call())
def test_plan_fast_path_equals_checked_path(call):
    from snapff.setpoint import _plan

    args, kwargs = call
    assert _outcome(snapff.plan, args, kwargs) == _outcome(_plan, args, kwargs)


@settings(max_examples=300, deadline=None)
@given(plan_call())
def test_compute_fast_path_equals_checked_path(call):
    from snapff.setpoint import _compute

    args, kwargs = call

    def in_place(method):
        def run(*a, **k):
            p = snapff.plan(0.08, 0.5, 10.0, 2000.0, 1e6, ts=TS)  # a refusal leaves this plan
            method(p, *a, **k)
            return p
        return run

    assert _outcome(in_place(snapff.Profile.compute), args, kwargs) == _outcome(in_place(_compute), args, kwargs)


def test_plan_fast_path_holds_no_references():
    import gc
    import sys

    from snapff.setpoint import Profile, _plan

    calls = [((0.08, 0.5, 10.0, 2000.0, 1e6), {"ts": TS}), ((0.08, 0.5, 10.0), {"ts": TS}),
             ((0.08, 0.5, 10.0, None, None), {"ts": TS}), ((0.08, 0.5, 10), {"ts": TS}),
             ((np.float64(0.08), 0.5, 10.0), {"ts": TS}), ((np.int64(8), 0.5, 10.0), {"ts": TS}),  # slow path
             ((0.08, 0.5, 10 ** 400), {"ts": TS}),                                   # int overflow: slow path
             ((0.0, 0.5, 10.0), {"ts": TS}), ((0.08, 0.5, 10.0), {})]                   # refusals
    prof = snapff.plan(0.08, 0.5, 10.0, ts=TS)

    def run_all():
        for args, kwargs in calls:
            for fn in (snapff.plan, prof.compute):
                try:
                    fn(*args, **kwargs)
                except (snapff.InputError, TypeError):
                    pass

    for _ in range(3):  # warm up
        run_all()
    gc.collect()
    counts = lambda: (sys.getrefcount(Profile), sys.getrefcount(_plan), sys.getrefcount(prof),  # noqa: E731
                      sys.getrefcount(TS), len(gc.get_objects()))
    before = counts()
    for _ in range(2000):
        run_all()
    gc.collect()
    after = counts()
    assert after[:4] == before[:4]
    assert abs(after[4] - before[4]) < 50


def test_plan_is_documented_like_a_function():
    import inspect

    from snapff import _core
    from snapff.setpoint import _compute, _plan

    assert snapff.plan.__module__ == "snapff.setpoint" and snapff.plan.__name__ == "plan"
    assert inspect.signature(snapff.plan) == inspect.signature(_plan).replace(
        parameters=[p.replace(annotation=inspect.Parameter.empty) for p in inspect.signature(_plan).parameters.values()],
        return_annotation=inspect.Signature.empty)
    assert inspect.getdoc(snapff.plan) == inspect.getdoc(_plan)
    assert inspect.getdoc(snapff.Profile.compute) == inspect.getdoc(_compute)
    assert list(inspect.signature(snapff.Profile.compute).parameters) == list(inspect.signature(_compute).parameters)
    assert snapff.Profile.compute.__qualname__ == "Profile.compute"
    with pytest.raises(TypeError, match=r"^plan\(\) missing 1 required keyword-only argument: 'ts'"):
        snapff.plan(0.08, 0.5, 10.0)
    with pytest.raises(TypeError, match=r"^Profile\.compute\(\) missing 1 required keyword-only argument: 'ts'"):
        snapff.plan(0.08, 0.5, 10.0, ts=TS).compute(0.08, 0.5, 10.0)
    with pytest.raises(TypeError):
        _core.plan_compute(object(), 0.08, 0.5, 10.0, 2000.0, 1e6, TS)


def test_plan_builtins_survive_reload_and_docstrings_stripped():
    """Made again (importlib.reload), the builtins of every generation keep working; under
    python -OO (no docstrings) snapff imports and plans."""
    import subprocess
    import sys

    code = ("import importlib, pickle, snapff, snapff.setpoint as sp\n"
            "old = snapff.plan\n"
            "importlib.reload(sp)\n"
            "p = sp.plan(0.08, 0.5, 10.0, 2000.0, 1e6, ts=0.25e-3)\n"
            "q = old(0.08, 0.5, 10.0, 2000.0, 1e6, ts=0.25e-3)\n"
            "p.compute(0.08, 0.5, 10.0, 2000.0, ts=0.25e-3)\n"
            "assert isinstance(p, sp.Profile) and p.total_samples == 860 and q.total_samples == 868\n"
            "assert pickle.loads(pickle.dumps(sp.Profile.compute)) is sp.Profile.compute\n"
            "print('ok')\n")
    for flags in ([], ["-OO"]):
        out = subprocess.run([sys.executable, *flags, "-X", "dev", "-c", code], capture_output=True, text=True)
        assert out.returncode == 0 and out.stdout.strip() == "ok", (flags, out.stderr[-2000:])
