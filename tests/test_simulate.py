import control
import numpy as np
import pytest

import snapff
from conftest import TS, bang_bang_acceleration, reference_axis


def _python_control_loop(plant, ctrl):
    """Closed loop from [r, f] to e = r - y, built and simulated by python-control."""
    p = plant.discretize(TS).to_control()
    c = control.ss(ctrl.to_control())
    s = control.feedback(control.ss([], [], [], [[1.0]], dt=TS), p * c)   # S = 1/(1+PC)
    return s, -(s * p)                                                  # e = S r - S P f


def test_simulate_matches_python_control_forced_response():
    plant = snapff.ModalPlant(10.0, [snapff.Mode(600, 0.02, 1.0)])  # small loop: pc is accurate
    ctrl = snapff.pd_lowpass(plant, 80.0, TS)
    rng = np.random.default_rng(3)
    a = bang_bang_acceleration(n_pre=50, n_acc=300, n_post=300)
    r = snapff.zoh_position(a, TS)
    f = 10.0 * a + 0.5 * rng.standard_normal(a.size)   # imperfect feedforward: a real error
    ours = snapff.simulate(plant, ctrl, r, f)
    s_r, s_f = _python_control_loop(plant, ctrl)
    t = np.arange(a.size) * TS
    e = control.forced_response(s_r, t, r).outputs + control.forced_response(s_f, t, f).outputs
    peak = np.max(np.abs(e))
    assert abs(np.max(np.abs(ours.error)) - peak) <= 1e-9 * peak
    assert np.max(np.abs(ours.error - e)) <= 1e-9 * peak


def test_rigid_body_acceleration_feedforward_has_no_servo_error():
    plant = snapff.ModalPlant(10.0, [])
    ctrl = snapff.pd_lowpass(reference_axis(), 80.0, TS)
    a = bang_bang_acceleration()
    r = snapff.zoh_position(a, TS)
    res = snapff.simulate(plant, ctrl, r, 10.0 * a)
    assert r[-1] > 0.01
    assert np.max(np.abs(res.error)) < 1e-12
    assert np.max(np.abs(res.open_loop_error)) < 1e-12


def long_double_open_loop_error(plant, r, f):
    """r - P f with the plant's ZOH blocks run in long double (numpy's, 64-bit significand
    on x86): an independent reference."""
    b = np.asarray(plant.discretize(TS).blocks, dtype=np.longdouble)
    x1, x2 = np.zeros(b.shape[0], np.longdouble), np.zeros(b.shape[0], np.longdouble)
    y = np.zeros(r.size, np.longdouble)
    for k, u in enumerate(np.asarray(f, np.longdouble)):
        y[k] = np.sum(b[:, 6] * x1 + b[:, 7] * x2)
        x1, x2 = b[:, 0] * x1 + b[:, 1] * x2 + b[:, 4] * u, b[:, 2] * x1 + b[:, 3] * x2 + b[:, 5] * u
    return np.asarray(r, np.longdouble) - y


def test_open_loop_error_is_r_minus_plant_response(axis, controller):
    a = bang_bang_acceleration()
    r = snapff.zoh_position(a, TS)
    res = snapff.simulate(axis, controller, r, 10.0 * a)
    ref = long_double_open_loop_error(axis, r, 10.0 * a)
    # the rigid body's part from the second difference of r: no cancellation against the
    # 0.08 m position (r - y in doubles is 1.2e-15 off here)
    assert float(np.max(np.abs(res.open_loop_error - ref))) < 1e-17
    y = axis.discretize(TS).response(10.0 * a)
    np.testing.assert_allclose(res.open_loop_error, r - y, rtol=0, atol=2e-15)
    # eq. 6: during constant acceleration the open-loop error is -sum(k/w^2) a (about 535 nm)
    pred = -sum(m.gain / m.omega**2 for m in axis.modes) * 10.0
    mid = 100 + 395  # end of the +a phase: the modes have rung out (7 time constants)
    assert res.open_loop_error[mid] == pytest.approx(pred, rel=2e-3)


def test_batch_equals_single_runs_bit_for_bit(axis, controller):
    a = bang_bang_acceleration(n_acc=200, n_post=200)
    rs = np.stack([snapff.zoh_position(a * s, TS) for s in (1.0, -0.5, 2.0)])
    fs = np.stack([10.0 * a * s for s in (1.0, -0.5, 2.0)])
    other = snapff.pd_lowpass(axis, 60.0, TS)
    variants = [axis, snapff.ModalPlant(10.0, axis.modes[:1]), axis]
    ctrls = [controller, other, controller]
    batch = snapff.simulate_batch(variants, ctrls, rs, fs, delay=1, quantization=1e-9)
    assert batch.error.shape == (3, a.size)
    for i in range(3):
        one = snapff.simulate(variants[i], ctrls[i], rs[i], fs[i], delay=1, quantization=1e-9)
        for name in ("error", "measured_error", "control", "output", "open_loop_error"):
            np.testing.assert_array_equal(getattr(batch, name)[i], getattr(one, name))


def test_batch_many_lanes_broadcasts(axis, controller):
    a = bang_bang_acceleration(n_acc=100, n_post=50)
    r = snapff.zoh_position(a, TS)
    many = snapff.simulate_batch(axis, controller, np.stack([r] * 19), 10.0 * a)
    one = snapff.simulate(axis, controller, r, 10.0 * a)
    for i in range(19):
        np.testing.assert_array_equal(many.error[i], one.error)


def test_lti_plant_simulates_like_the_modal_plant(axis, controller):
    a = bang_bang_acceleration()
    r = snapff.zoh_position(a, TS)
    ref = snapff.simulate(axis, controller, r, 10.0 * a)
    peak = np.max(np.abs(ref.error))
    for lti in (axis.to_control(), axis.discretize(TS).to_control()):
        res = snapff.simulate(lti, controller, r, 10.0 * a)
        assert np.max(np.abs(res.error - ref.error)) < 1e-9 * peak


def test_noise_is_seeded_and_quantisation_rounds(axis, controller):
    r = np.zeros(500)
    one = snapff.simulate(axis, controller, r, noise_std=1e-8, seed=7, quantization=5e-9)
    two = snapff.simulate(axis, controller, r, noise_std=1e-8, seed=7, quantization=5e-9)
    three = snapff.simulate(axis, controller, r, noise_std=1e-8, seed=8, quantization=5e-9)
    np.testing.assert_array_equal(one.error, two.error)
    assert np.any(one.error != three.error)
    q = one.measured_error / 5e-9            # r = 0: measured error is minus the measurement
    np.testing.assert_allclose(q, np.round(q), atol=1e-6)
    assert np.std(one.measured_error) > 0


def test_delay_shifts_the_measurement(axis, controller):
    r = np.full(50, 1e-6)
    d0 = snapff.simulate(axis, controller, r)
    d3 = snapff.simulate(axis, controller, r, delay=3)
    # the first force equals C's feedthrough times the error in both runs
    assert d3.control[0] == d0.control[0]
    # with a delay, the controller sees the initial (zero) position for 3 more samples
    np.testing.assert_array_equal(d3.measured_error[:4], np.full(4, 1e-6))


def test_force_limit_is_respected(axis, controller):
    a = bang_bang_acceleration()
    r = snapff.zoh_position(a, TS)
    res = snapff.simulate(axis, controller, r, 10.0 * a, force_limit=60.0)
    assert np.max(np.abs(res.control)) <= 60.0
    assert np.max(np.abs(res.control)) == 60.0   # it did saturate (the move needs 100 N)


@pytest.mark.parametrize("kwargs, field", [
    (dict(feedforward=np.zeros(7)), "feedforward"),
    (dict(delay=64), "delay"),
    (dict(delay=1.5), "delay"),
    (dict(noise_std=-1.0), "noise_std"),
    (dict(quantization=float("nan")), "quantization"),
    (dict(force_limit=0.0), "force_limit"),
    (dict(ts=0.0), "ts"),
])
def test_bad_simulation_input_names_field(axis, controller, kwargs, field):
    r = np.zeros(10)
    with pytest.raises(snapff.InputError, match=field):
        snapff.simulate(axis, controller, r, **kwargs)


def test_bad_reference(axis, controller):
    with pytest.raises(snapff.InputError, match=r"reference\[2\]"):
        snapff.simulate(axis, controller, [0.0, 0.0, float("nan")])
    with pytest.raises(snapff.InputError, match="reference"):
        snapff.simulate(axis, controller, np.zeros((2, 3)))
    with pytest.raises(snapff.InputError, match="references has 2 cases"):
        snapff.simulate_batch([axis] * 3, controller, np.zeros((2, 5)))


def test_batch_signal_selection(axis, controller):
    a = bang_bang_acceleration(n_acc=100, n_post=50)
    r = snapff.zoh_position(a, TS)
    full = snapff.simulate_batch(axis, controller, np.stack([r, -r]), 10.0 * a)
    only = snapff.simulate_batch(axis, controller, np.stack([r, -r]), 10.0 * a, signals=("error",))
    np.testing.assert_array_equal(only.error, full.error)
    assert only.open_loop_error is None and only.control is None
    with pytest.raises(snapff.InputError, match="signals"):
        snapff.simulate_batch(axis, controller, r, signals=("eror",))


def test_simulate_against_extended_precision(axis, controller):
    # the reference axis in long double arithmetic, same coefficients: an independent oracle
    from snapff._reference import longdouble_error

    prof = snapff.plan(0.08, 0.5, 10.0, 2000.0, 1e6, ts=TS)
    sig = snapff.feedforward_signals(prof, axis, "acceleration", pre=50, post=100)
    res = snapff.simulate(axis, controller, sig.reference, sig.force)
    ref = longdouble_error(axis.discretize(TS), controller, sig.reference, sig.force)
    peak = float(np.max(np.abs(ref)))
    assert float(np.max(np.abs(res.error - ref))) <= 1e-9 * peak    # measured: ~2e-10


def test_core_refusals_are_core_errors():
    # bypassing the Python checks, the core still refuses (and says so as a CoreError)
    from snapff import _core

    blocks = np.zeros((1, 1, 8))
    blocks[0, 0, :4] = [1, TS, 0, 1]
    blocks[0, 0, 4] = np.nan
    sos = np.array([[[1.0, 0, 0, 0, 0]]])
    r = np.zeros((1, 4))
    with pytest.raises(snapff.CoreError, match="non-finite"):
        _core.loop_run(blocks, sos, r, r, None, 0, 0.0, 1.0, None, None, None, None, None)


def test_only_the_signals_asked_for_and_into_the_callers_arrays(axis, controller):
    a = bang_bang_acceleration()
    r = snapff.zoh_position(a, TS)
    full = snapff.simulate(axis, controller, r, 10.0 * a)
    err = np.full(r.size, np.nan)
    part = snapff.simulate(axis, controller, r, 10.0 * a, signals=("error",), out={"error": err})
    assert part.error is err
    np.testing.assert_array_equal(err, full.error)
    assert part.control is None and part.open_loop_error is None and part.measured_error is None
    with pytest.raises(snapff.InputError, match="signals contains 'force'"):
        snapff.simulate(axis, controller, r, signals=("force",))
    with pytest.raises(snapff.InputError, match=r"out\['error'\] must be"):
        snapff.simulate(axis, controller, r, signals=("error",), out={"error": np.empty(3)})
    batch_out = np.empty((2, r.size))
    batch = snapff.simulate_batch(axis, controller, np.stack([r, r]), signals=("error",), out={"error": batch_out})
    assert batch.error is batch_out


def test_a_modal_plant_is_discretised_once_per_sample_time(axis):
    assert axis.discretize(TS) is axis.discretize(TS)
    assert axis.discretize(TS / 2) is not axis.discretize(TS)


def test_a_long_move_keeps_its_open_loop_error():
    """500 m over 1000 s (4e6 samples): the rigid body's open-loop error stays what it is on a
    short move (r - y in doubles drifted to -44.5 nm here; the reference's Fig. 6 ratio of
    31.9x fell to 8.8x)."""
    prof = snapff.plan(500.0, 0.5, 10.0, 2000.0, 1e6, ts=TS)
    rigid = snapff.ModalPlant(10.0, [])
    ctrl = snapff.pd_lowpass(reference_axis(), 80.0, TS, lowpass_hz=400.0)
    sig = snapff.feedforward_signals(prof, rigid, "acceleration", pre=100, post=100)
    res = snapff.simulate(rigid, ctrl, sig.reference, sig.force, signals=("open_loop_error",))
    assert sig.reference.size > 4_000_000
    assert float(np.max(np.abs(res.open_loop_error))) < 1e-12 * 500.0     # exactly 0 up to rounding
    axis = reference_axis()
    peaks = {}
    for kind in ("acceleration", "snap"):
        sig = snapff.feedforward_signals(prof, axis, kind, pre=100, post=100)
        res = snapff.simulate(axis, ctrl, sig.reference, sig.force, signals=("error", "open_loop_error"))
        peaks[kind] = res.summary(move=sig.move).peak_open_loop_error_during_motion
    short = snapff.plan(0.08, 0.5, 10.0, 2000.0, 1e6, ts=TS)
    sig = snapff.feedforward_signals(short, axis, "snap", pre=100, post=100)
    want = snapff.simulate(axis, ctrl, sig.reference, sig.force).summary(move=sig.move)
    assert peaks["snap"] == pytest.approx(want.peak_open_loop_error_during_motion, rel=1e-6)
    assert peaks["acceleration"] / peaks["snap"] > 30


def test_the_noise_is_the_cores_seeded_generator(axis, controller):
    """simulate's noise is the core's generator (snapff/noise.h, the page's too): the same
    seed draws the same samples; white and of the asked standard deviation."""
    r = np.zeros(200_000)
    a = snapff.simulate(axis, controller, r, noise_std=1e-9, seed=42, signals=("measured_error", "error"))
    b = snapff.simulate(axis, controller, r, noise_std=1e-9, seed=42, signals=("measured_error", "error"))
    assert np.array_equal(a.measured_error, b.measured_error)
    n = a.error - a.measured_error                          # the noise itself (no delay, no quantum)
    want = np.empty(r.size)
    snapff._core.noise_fill(42, 1e-9, want)
    np.testing.assert_allclose(n, want, rtol=0, atol=1e-24)
    assert np.std(want) == pytest.approx(1e-9, rel=0.01)
    assert abs(np.corrcoef(want[:-1], want[1:])[0, 1]) < 0.01
    for bad in (-1, 2 ** 64, 1.5, True, "7"):
        with pytest.raises(snapff.InputError, match="seed = .* is not a seed"):
            snapff.simulate(axis, controller, r[:10], noise_std=1e-9, seed=bad)


def test_friction_in_the_loop():
    """3 N of Coulomb friction on the reference axis: at constant velocity the PD holds it with
    a steady error F / K (3.6 um), the same in long-double arithmetic (an independent loop);
    step-by-step, block and batch runs are the same bits; the filter's friction terms
    compensate it; a plant whose states are not position and velocity is refused."""
    import snapff
    from snapff._reference import longdouble_error

    cfg = snapff.reference_axis()
    ctrl = cfg.controller()
    prof = cfg.setpoint.profile(cfg.ts)
    sig = snapff.feedforward_signals(prof, cfg.plant, "snap", pre=100, post=400)
    fr = snapff.Friction(coulomb=3.0, viscous=20.0)
    res = snapff.simulate(cfg.plant, ctrl, sig.reference, sig.force, friction=fr)
    cruise = sig.cruise
    v = cfg.setpoint.v_max
    steady = res.error[cruise][-1]
    assert steady == pytest.approx((3.0 + 20.0 * v) / ctrl.design["gain"], rel=1e-3)   # 13.1 N / K
    oracle = longdouble_error(cfg.plant.discretize(cfg.ts), ctrl, sig.reference, sig.force, fr)
    assert np.max(np.abs(res.error - oracle.astype(float))) < 1e-9 * np.max(np.abs(res.error))
    batch = snapff.simulate_batch(cfg.plant, ctrl, np.stack([sig.reference] * 3), np.stack([sig.force] * 3),
                                  friction=fr)
    assert all(np.array_equal(batch.error[i], res.error) for i in range(3))
    none = snapff.simulate(cfg.plant, ctrl, sig.reference, sig.force)
    assert np.array_equal(snapff.simulate(cfg.plant, ctrl, sig.reference, sig.force, friction=snapff.Friction()).error,
                          none.error)                      # zero friction: today's loop, bit for bit
    comp = snapff.feedforward_signals(prof, cfg.plant, "snap", pre=100, post=400)
    ff = snapff.SnapFeedforward(cfg.plant.mass, snapff.snap_gain(cfg.plant), cfg.ts, viscous=20.0, coulomb=3.0)
    acc = prof.sample(pre=100, post=400).acceleration
    force, ref, _ = ff.process(acc)
    with_ff = snapff.simulate(cfg.plant, ctrl, ref, force, friction=fr)
    assert np.max(np.abs(with_ff.error[sig.move])) < 0.1 * np.max(np.abs(res.error[sig.move]))
    assert comp is not None
    lti = snapff.as_discrete(cfg.plant.to_control(), cfg.ts)
    with pytest.raises(snapff.InputError, match="friction needs the plant's velocity"):
        snapff.simulate(lti, ctrl, sig.reference, sig.force, friction=fr)
    with pytest.raises(snapff.InputError, match="stribeck_velocity is needed"):
        snapff.Friction(coulomb=1.0, stribeck=2.0)


def test_friction_from_the_axis_file(tmp_path, capsys):
    """[machine] coulomb / viscous give the simulated machine friction; [feedforward] viscous /
    coulomb compensate it; the page takes such an axis (its numbers: tests/test_page.py)."""
    import snapff
    from snapff.cli import main
    from snapff.config import load_axis, reference_axis as axis_file

    body = open(axis_file().path, encoding="utf-8").read()
    machine = "\n[machine]\ncoulomb = 3.0\nviscous = 20.0\n"
    (tmp_path / "f.toml").write_text(body + machine, encoding="utf-8")
    comp = body.replace("[feedforward]", "[feedforward]\nviscous = 20.0\ncoulomb = 3.0\n#", 1) + machine
    (tmp_path / "c.toml").write_text(comp, encoding="utf-8")
    cfg = load_axis(tmp_path / "f.toml")
    peak = cfg.run().summary().peak_servo_error_during_motion
    k = cfg.controller().design["gain"]
    assert peak == pytest.approx((3.0 + 20.0 * cfg.setpoint.v_max) / k, rel=0.02)       # 15.5 um
    compensated = load_axis(tmp_path / "c.toml").run().summary().peak_servo_error_during_motion
    assert compensated < 0.02 * peak
    assert main(["simulate", str(tmp_path / "f.toml"), "--json"]) == 0
    assert "peak_servo_error_during_motion" in capsys.readouterr().out
    assert main(["page", str(tmp_path / "f.toml"), "--out", str(tmp_path / "p")]) in (0, 2)
    err = capsys.readouterr().err                  # the page simulates friction now (tests/test_page.py)
    assert "friction" not in err
    (tmp_path / "s.toml").write_text(body + "\n[machine]\nstribeck = 4.0\n", encoding="utf-8")
    with pytest.raises(snapff.InputError, match="machine.stribeck needs machine.stribeck_velocity"):
        load_axis(tmp_path / "s.toml")
