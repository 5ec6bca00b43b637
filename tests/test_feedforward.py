"""Snap gain three ways, the Fig. 8 filter against the C core and its claims on the
reference axis, feedforward signal generators."""
import re

import control
import numpy as np
import pytest

import snapff
from conftest import TS, reference_axis


def random_modal(rng):
    n = rng.integers(1, 5)
    freqs = np.sort(rng.uniform(150, 3000, n))
    return snapff.ModalPlant(rng.uniform(0.5, 50), [
        snapff.Mode(f, rng.uniform(0.005, 0.1), rng.choice([-1.0, 1.0]) * rng.uniform(0.2, 2)) for f in freqs])


def test_snap_gain_eq10_reference_axis():
    axis = reference_axis()
    # eq. 10 with its products, written out, against the simplified sum
    w = [m.omega for m in axis.modes]
    k = [m.gain for m in axis.modes]
    num = sum(k[i] * np.prod([w[j] ** 2 for j in range(3) if j != i]) for i in range(3))
    eq10 = -axis.mass * num / np.prod(np.square(w))
    assert snapff.snap_gain(axis) == pytest.approx(eq10, rel=1e-14)
    assert snapff.snap_gain(axis) == pytest.approx(-5.35e-7, rel=1e-3)
    assert snapff.predicted_open_loop_error(axis, 10.0) == pytest.approx(535e-9, rel=1e-3)


def test_lti_expansion_agrees_with_eq10():
    rng = np.random.default_rng(1)
    for plant in [reference_axis()] + [random_modal(rng) for _ in range(30)]:
        m, delta, c3 = snapff.inverse_expansion(plant.to_control())
        assert m == pytest.approx(plant.mass, rel=1e-9)
        assert delta == pytest.approx(snapff.snap_gain(plant), rel=1e-9)
        assert abs(c3) < 1e-9 * abs(delta) * plant.modes[0].omega


def test_lti_expansion_matches_a_numerical_inverse():
    # independent: P^-1(jw) / (jw)^2 - m at low frequency tends to delta (jw)^2 (eq. 9)
    axis = reference_axis()
    f = np.array([2.0, 4.0])
    s = 2j * np.pi * f
    fstar = 1 / (axis.frf(f) * s**2) - axis.mass
    est = fstar / s**2
    assert est.real == pytest.approx([snapff.snap_gain(axis)] * 2, rel=1e-4)


def test_expansion_rejects_plants_without_rigid_body():
    s = control.tf("s")
    with pytest.raises(snapff.ModelError, match="rigid-body"):
        snapff.snap_gain(1 / (s**2 + 10 * s + 1e4))
    with pytest.raises(snapff.ModelError, match="single integrator"):
        snapff.snap_gain(1 / (s * (s + 10)))
    with pytest.raises(snapff.ModelError, match="continuous"):
        snapff.snap_gain(control.tf([1], [1, -2, 1], TS))


def test_python_wrapper_is_the_c_filter_bit_for_bit():
    s = snapff.plan(0.08, 0.5, 10.0, 2000.0, 1e6, ts=TS).sample(pre=20, post=20)
    for src in ("difference", "exact"):
        ff = snapff.SnapFeedforward(10.0, -5.35e-7, TS, snap_source=src, measurement_delay=2, viscous=5, coulomb=1)
        block = ff.process(s.acceleration, s.snap)
        ff.reset()
        steps = np.array([ff.step(a, j) for a, j in zip(s.acceleration, s.snap)]).T
        for x, y in zip(block, steps):
            np.testing.assert_array_equal(x, y)


def test_rigid_body_zero_servo_error_with_snap_path_delays():
    rigid = snapff.ModalPlant(10.0, [])
    ctrl = snapff.pd_lowpass(reference_axis(), 80.0, TS)
    prof = snapff.plan(0.08, 0.5, 10.0, 2000.0, 1e6, ts=TS)
    for kind, src in (("acceleration", "exact"), ("snap", "difference"), ("snap", "exact")):
        sig = snapff.feedforward_signals(prof, rigid, kind, snap_source=src)   # delta = 0 for a rigid body
        res = snapff.simulate(rigid, ctrl, sig.reference, sig.force)
        assert np.max(np.abs(res.error)) < 1e-12


@pytest.fixture(scope="module")
def ratios():
    axis = reference_axis()
    ctrl = snapff.pd_lowpass(axis, 80.0, TS)
    out = {}
    for order, d_max in ((4, 1e6), (3, None)):
        prof = snapff.plan(0.08, 0.5, 10.0, 2000.0, d_max, ts=TS)
        for kind, src in (("acceleration", "exact"), ("snap", "difference"), ("snap", "exact")):
            sig = snapff.feedforward_signals(prof, axis, kind, snap_source=src)
            r = snapff.simulate(axis, ctrl, sig.reference, sig.force)
            out[order, kind, src] = (np.max(np.abs(r.open_loop_error[sig.move])), np.max(np.abs(r.error[sig.move])))
    return out


def test_snap_feedforward_beats_acceleration_feedforward_4th_order(ratios):
    acc = ratios[4, "acceleration", "exact"]
    snap = ratios[4, "snap", "difference"]
    assert acc[0] == pytest.approx(536e-9, rel=0.01)      # eq. 6
    assert acc[0] / snap[0] >= 10                          # measured: 31.9
    assert acc[1] / snap[1] >= 8                           # measured: 12.9


def test_difference_beats_exact_snap_and_works_in_3rd_order(ratios):
    # the exact snap acts half a sample early against the held acceleration
    assert ratios[4, "snap", "difference"][0] < ratios[4, "snap", "exact"][0]
    acc3 = ratios[3, "acceleration", "exact"]
    assert acc3[0] / ratios[3, "snap", "difference"][0] >= 5   # measured: 7.6
    assert ratios[3, "snap", "exact"] == acc3                  # 3rd order: the exact snap is zero


def test_measurement_delay_advances_the_feedforward():
    axis = reference_axis()
    ctrl = snapff.pd_lowpass(axis, 80.0, TS, delay=2)
    prof = snapff.plan(0.08, 0.5, 10.0, 2000.0, 1e6, ts=TS)
    with_comp = snapff.feedforward_signals(prof, axis, "snap", measurement_delay=2)
    without = snapff.feedforward_signals(prof, axis, "snap")
    a = snapff.simulate(axis, ctrl, with_comp.reference, with_comp.force, delay=2)
    b = snapff.simulate(axis, ctrl, without.reference, without.force, delay=2)
    assert np.max(np.abs(a.measured_error)) * 20 < np.max(np.abs(b.measured_error))


@pytest.mark.parametrize("kwargs, field", [
    (dict(mass=-1.0), "mass"), (dict(snap_gain=float("nan")), "snap_gain"), (dict(ts=0.0), "ts"),
    (dict(snap_source="exactly"), "snap_source"), (dict(measurement_delay=99), "measurement_delay"),
    (dict(viscous=float("inf")), "viscous"), (dict(jerk_gain=float("nan")), "jerk_gain"),
    (dict(offset=float("-inf")), "offset"), (dict(coulomb_velocity=-1.0), "coulomb_velocity"),
])
def test_bad_feedforward_input(kwargs, field):
    args = dict(mass=10.0, snap_gain=-5e-7, ts=TS)
    args.update(kwargs)
    with pytest.raises(snapff.InputError, match=field):
        snapff.SnapFeedforward(args.pop("mass"), args.pop("snap_gain"), args.pop("ts"), **args)


@pytest.mark.parametrize("ts", [1e-300, 1e195, 1e-9, 2e3, float("inf"), float("nan")])
def test_feedforward_ts_out_of_the_cores_range(ts):
    # 1/ts^2 (or ts^2) would overflow: refused before the core, naming ts, value and range
    lo, hi = snapff.feedforward.TS_RANGE
    for make in (lambda: snapff.SnapFeedforward(10.0, -5e-7, ts), lambda: snapff.zoh_position([1.0, 0.0], ts)):
        with pytest.raises(snapff.InputError, match=re.escape(f"ts = {ts!r} is out of range: must be finite and "
                                                              f">= {lo:g} and <= {hi:g} [s]")):
            make()
    for ok in (lo, hi):
        out = snapff.SnapFeedforward(10.0, -5e-7, ok).process(np.array([1.0, 3.0, 0.0]))
        assert all(np.all(np.isfinite(x)) for x in out)


@pytest.mark.parametrize("args, name", [
    ((float("nan"), 0.0), "acc"), ((float("inf"), 0.0), "acc"), ((-float("inf"), 0.0), "acc"),
    ((1e300, 0.0), "acc"), ((1.0, float("nan")), "snap"), ((1.0, float("-inf")), "snap"),
])
def test_step_refuses_non_finite_samples_and_keeps_its_state(args, name):
    s = snapff.plan(0.08, 0.5, 10.0, 2000.0, 1e6, ts=TS).sample(pre=5, post=5)
    for src in ("difference", "exact"):
        ff = snapff.SnapFeedforward(10.0, -5.35e-7, TS, snap_source=src, measurement_delay=1, viscous=5)
        clean = snapff.SnapFeedforward(10.0, -5.35e-7, TS, snap_source=src, measurement_delay=1, viscous=5)
        half = s.acceleration.size // 2
        for a, j in zip(s.acceleration[:half], s.snap[:half]):
            ff.step(a, j)
            clean.step(a, j)
        with pytest.raises(snapff.InputError, match=rf"^{name} = .* (is not finite|is out of range).*unchanged"):
            ff.step(*args)
        # the refused sample left no trace: the rest of the move is bit for bit the clean filter's
        rest = [ff.step(a, j) for a, j in zip(s.acceleration[half:], s.snap[half:])]
        assert rest == [clean.step(a, j) for a, j in zip(s.acceleration[half:], s.snap[half:])]
        assert np.isfinite(rest).all()


def test_process_refuses_what_step_refuses():
    ff = snapff.SnapFeedforward(10.0, -5e-7, TS)
    with pytest.raises(snapff.InputError, match=r"acc\[2\] = 1e\+300 is out of range"):
        ff.process(np.array([0.0, 1.0, 1e300]))
    with pytest.raises(snapff.InputError, match=r"acc\[1\] = nan is not finite"):
        ff.process(np.array([0.0, np.nan]))
    with pytest.raises(snapff.InputError, match=r"snap\[0\] = inf is not finite"):
        ff.process(np.array([0.0, 1.0]), np.array([np.inf, 0.0]))
    np.testing.assert_array_equal(ff.process(np.array([1.0, 0.0]))[1], [0.0, 0.0])   # still at rest


def test_block_i_does_not_drift():
    # 2e6 samples at 1 MHz: the reference ends on the plan (it was 3.6e-11 m off before block I
    # was exact), and the same move back returns it to 0, bit for bit (3rd order: its sampled
    # acceleration sums to exactly zero; see core/tests/test_ff_long.c for 4th-order plans)
    prof = snapff.plan(1.0, 0.5, 10.0, 2000.0, ts=1e-6)
    a = prof.sample(pre=1, post=100).acceleration
    there_and_back = np.concatenate([a, -a])
    r = snapff.zoh_position(there_and_back, 1e-6)
    assert abs(r[a.size - 1] - 1.0) <= 1e-15
    assert r[-1] == 0.0


def test_block_i_is_the_rigid_body_under_held_acceleration():
    # p[k] = ts^2 sum_{j<k} (k - j - 1/2) a[j], in exact rational arithmetic: a few ulp, plus
    # the truncation of accelerations below 2^-18 m/s^2 to the core's q = 2^-70 m/s^2, which
    # moves the position by less than 2^-71 (k ts)^2 (feedforward.h)
    from fractions import Fraction
    rng = np.random.default_rng(7)
    a = rng.standard_normal(300) * 10.0 ** rng.integers(-6, 3, 300)
    r = snapff.zoh_position(a, TS)
    ts = Fraction(TS)
    for k in (1, 17, 150, 299):
        exact = ts * ts * sum((Fraction(2 * (k - j) - 1, 2)) * Fraction(a[j]) for j in range(k))
        assert abs(Fraction(r[k]) - exact) <= abs(exact) * Fraction(1, 2 ** 50) + (k * ts) ** 2 / 2 ** 71


def test_every_term_against_its_definition():
    """f = c_v v + c_c sgn(v) + m a + c_j j + delta s + c_0, each term at the acceleration's
    sample: against the two-term filter plus the terms computed here from the filter's own
    reference velocity and the planner's jerk (exact source: the planner's jerk itself;
    difference: the central difference about the delayed sample, within ts d_max of it)."""
    axis = reference_axis()
    prof = snapff.plan(0.08, 0.5, 10.0, 2000.0, 1e6, ts=TS)
    m, d = snapff.feedforward.feedforward_gains(axis)
    gains = {"velocity": 20.0, "coulomb": 3.0, "acceleration": m, "jerk": 2e-3, "snap": d, "offset": -9.81}
    s = prof.sample(pre=200, post=2000)
    for src in ("difference", "exact"):
        two = snapff.feedforward_signals(prof, axis, "snap", snap_source=src)
        six = snapff.feedforward_signals(prof, axis, "snap", snap_source=src, gains=gains)
        assert np.array_equal(two.reference, six.reference)
        ff = snapff.SnapFeedforward(m, d, TS, snap_source=src)
        v = ff.process(s.acceleration, s.snap if src == "exact" else None)[2]
        lag = two.lag
        jerk = s.jerk if src == "exact" else np.r_[np.zeros(lag), s.jerk[:-lag]]
        if src == "difference":
            central = (s.acceleration - np.r_[0.0, 0.0, s.acceleration[:-2]]) / (2 * TS)
            assert np.max(np.abs(central - jerk)) <= TS * 1e6      # planner's jerk at k - 1
            jerk = central
        want = two.force + 20.0 * v + 3.0 * np.sign(v) + 2e-3 * jerk - 9.81
        np.testing.assert_allclose(six.force, want, rtol=0, atol=1e-12 * np.max(np.abs(want)))
        assert six.force[0] == -9.81 and six.force[-1] == -9.81      # at rest: the offset alone
    # the paper's two terms as a gains dict: bit for bit today's
    both = snapff.feedforward_signals(prof, axis, "snap", gains={"acceleration": m, "snap": d})
    assert np.array_equal(both.force, snapff.feedforward_signals(prof, axis, "snap").force)


def test_coulomb_smoothing_is_the_clipped_ratio():
    ff = snapff.SnapFeedforward(0.0, 0.0, TS, snap_source="exact", coulomb=2.0, coulomb_velocity=0.01)
    acc = np.r_[np.full(400, 5.0), np.full(800, -5.0), np.zeros(10)]
    f, _, v = ff.process(acc)
    np.testing.assert_allclose(f, 2.0 * np.clip(v / 0.01, -1, 1), rtol=0, atol=1e-15)
    assert np.any(np.abs(f) < 1.99) and np.max(np.abs(f)) == 2.0   # smoothed near v = 0, full beyond


@pytest.mark.parametrize("kwargs, match", [
    (dict(gains={"mass": 10.0}), "unknown term.*'mass'"),
    (dict(gains={"acceleration": -1.0}), r"gains\['acceleration'\]"),
    (dict(gains={"jerk": float("nan")}), r"gains\['jerk'\]"),
    (dict(gains={"acceleration": 10.0}, mass=10.0), "gains and mass both given"),
    (dict(gains={"snap": -5e-7}, kind="acceleration"), "kind 'acceleration'"),
    (dict(gains={"offset": 1.0}, kind="trunc"), "kinds acceleration and snap"),
    (dict(gains=[1, 2]), "not a dict"),
])
def test_bad_gains(kwargs, match):
    prof = snapff.plan(0.08, 0.5, 10.0, 2000.0, 1e6, ts=TS)
    kind = kwargs.pop("kind", "snap")
    with pytest.raises(snapff.InputError, match=match):
        snapff.feedforward_signals(prof, reference_axis(), kind, **kwargs)


def test_exact_jerk_term_needs_the_jerk():
    ff = snapff.SnapFeedforward(10.0, 0.0, TS, snap_source="exact", jerk_gain=1e-3)
    before = ff.__getstate__()["_ff"]
    with pytest.raises(snapff.InputError, match="jerk"):
        ff.process(np.ones(5))
    with pytest.raises(snapff.InputError, match="jerk"):
        ff.step(1.0)
    assert ff.__getstate__()["_ff"] == before
    f, _, _ = ff.process(np.ones(5), jerk=np.full(5, 100.0))
    np.testing.assert_array_equal(f, 10.0 + 0.1)
