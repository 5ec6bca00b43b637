import control
import numpy as np
import pytest

import snapff
from conftest import TS, reference_axis


def test_crossover_exact_and_sensitivity_bound(controller, axis):
    d = axis.discretize(TS)
    assert abs(controller.frf(80.0) * d.frf(80.0)) == pytest.approx(1.0, abs=1e-12)
    m = controller.margins
    assert m.stable
    assert m.crossover_hz == pytest.approx(80.0, rel=1e-9)
    assert m.sensitivity_peak_db <= 6.0


def test_margins_match_python_control(controller, axis):
    loop = control.ss(controller.to_control()) * axis.discretize(TS).to_control()
    m = controller.margins
    with pytest.warns(UserWarning):  # python-control falls back to its FRD method here
        _, pm, *_ = control.stability_margins(loop)
    assert m.phase_margin_deg == pytest.approx(pm, rel=1e-6)
    # Gain margin and sensitivity peak against a brute-force dense grid of python-control's
    # frequency response (its stability_margins interpolates too coarsely near resonances):
    # 400000 points, evaluated where they matter, around each phase crossing and each local
    # peak of |S| on every 20th point (the whole grid gives the same three numbers, bit for
    # bit, in 16 s instead of 1).
    f = np.linspace(1, 1999.99, 400000)
    coarse = np.arange(0, f.size, 20)
    lc = control.frequency_response(loop, 2 * np.pi * f[coarse]).complex.ravel()
    sc = 1 / np.abs(1 + lc)
    near = np.flatnonzero(np.diff(np.sign(lc.imag)) != 0)
    peaks = np.flatnonzero((sc[1:-1] >= sc[:-2]) & (sc[1:-1] >= sc[2:])) + 1
    k = np.unique(np.concatenate([np.arange(max(0, (c - 2) * 20), min(f.size, (c + 3) * 20 + 1))
                                  for c in np.concatenate([near, peaks])]))
    lf = control.frequency_response(loop, 2 * np.pi * f[k]).complex.ravel()
    # crossings between neighbours on the dense grid only
    i = np.flatnonzero((np.diff(k) == 1) & (np.diff(np.sign(lf.imag)) != 0) & (lf.real[:-1] < 0))
    t = lf.imag[i] / (lf.imag[i] - lf.imag[i + 1])
    mag = np.abs(lf[i] + t * (lf[i + 1] - lf[i]))
    gm = -20 * np.log10(mag[mag < 1].max())  # the smallest margin
    assert m.gain_margin_db == pytest.approx(gm, abs=1e-4)
    s = 1 / np.abs(1 + lf)
    assert m.sensitivity_peak_db == pytest.approx(20 * np.log10(s.max()), abs=1e-6)
    assert m.modulus_margin == pytest.approx(1 / s.max(), rel=1e-6)


def test_stability_matches_closed_loop_poles(controller, axis):
    loop = control.ss(controller.to_control()) * axis.discretize(TS).to_control()
    poles = control.feedback(loop, 1).poles()
    assert controller.margins.spectral_radius == pytest.approx(np.max(np.abs(poles)), rel=1e-8)


def test_controller_to_control_matches_frf(controller):
    f = np.geomspace(1, 1999, 100)
    theirs = control.frequency_response(controller.to_control(), 2 * np.pi * f).complex.ravel()
    np.testing.assert_allclose(controller.frf(f), theirs, rtol=1e-10)


def test_controller_from_control_round_trip(controller):
    back = snapff.Controller.from_control(controller.to_control())
    f = np.geomspace(1, 1999, 100)
    # zeros/poles round trip: the low-pass's double zero at z = -1 splits slightly
    np.testing.assert_allclose(back.frf(f), controller.frf(f), rtol=1e-5)


def test_unstable_design_is_an_error():
    with pytest.raises(snapff.StabilityError, match="unstable"):
        snapff.pd_lowpass(reference_axis(), 80.0, TS, delay=12)


def test_sensitivity_bound_enforced():
    with pytest.raises(snapff.StabilityError, match="sensitivity peak"):
        snapff.pd_lowpass(reference_axis(), 80.0, TS, max_sensitivity_db=3.0)


@pytest.mark.parametrize("kwargs, field", [
    (dict(crossover_hz=-80), "crossover_hz"),
    (dict(crossover_hz=3000), "crossover_hz"),
    (dict(crossover_hz=80, lead_ratio=0.5), "lead_ratio"),
    (dict(crossover_hz=80, lowpass_hz=2500), "lowpass_hz"),
    (dict(crossover_hz=80, lowpass_damping=0), "lowpass_damping"),
    (dict(crossover_hz=80, delay=-1), "delay"),
])
def test_bad_design_input_names_field(kwargs, field):
    with pytest.raises(snapff.InputError, match=field):
        snapff.pd_lowpass(reference_axis(), ts=TS, **kwargs)


def test_closed_loop_poles_are_numpys_eigenvalues_on_clustered_modes():
    """The core's poles (balancing, Hessenberg, Francis QR) against numpy's eigenvalues of the
    same loop assembled independently, for clustered lightly damped modes, with delays."""
    from conftest import CLUSTERED_MODES, closed_loop_matrix

    plant = snapff.ModalPlant(10.0, [snapff.Mode(*m) for m in CLUSTERED_MODES])
    rigid = snapff.ModalPlant(10.0, [])
    for fc, delay in ((60.0, 0), (80.0, 1), (100.0, 3), (40.0, 12), (80.0, 62)):
        ctrl = snapff.pd_lowpass(rigid, fc, TS, lowpass_hz=400.0)   # stable or not on the modes
        want = np.linalg.eigvals(closed_loop_matrix(ctrl, plant.discretize(TS), delay))
        got = snapff.closed_loop_poles(ctrl, plant, delay)
        assert got.shape == want.shape
        assert snapff.loop_margins(ctrl, plant, delay).spectral_radius == pytest.approx(
            np.max(np.abs(want)), rel=0, abs=1e-9), (fc, delay)
        # every pole of the plant's modes (|z| near 1) matches one of numpy's
        for z in want[np.abs(want) > 0.5]:
            assert np.min(np.abs(got - z)) < 1e-9, (fc, delay, z)


def test_closed_loop_poles_on_random_loops():
    """Random modal plants and designs: the core's spectral radius is numpy's to 1e-12."""
    from conftest import closed_loop_matrix

    rng = np.random.default_rng(7)
    for _ in range(40):
        modes = [snapff.Mode(float(rng.uniform(300, 1900)), float(rng.uniform(0.001, 0.2)),
                             float(rng.choice([-1, 1]) * rng.uniform(0.1, 1))) for _ in range(rng.integers(0, 6))]
        plant = snapff.ModalPlant(float(rng.uniform(1, 50)), modes)
        delay = int(rng.integers(0, 4))
        ctrl = snapff.Controller(snapff.pd_lowpass(snapff.ModalPlant(plant.mass, []), 50.0, TS,
                                                   lowpass_hz=300.0).sos, TS)
        want = np.max(np.abs(np.linalg.eigvals(closed_loop_matrix(ctrl, plant.discretize(TS), delay))))
        assert snapff.loop_margins(ctrl, plant, delay).spectral_radius == pytest.approx(want, rel=1e-12)


def test_margins_refuse_a_loop_larger_than_the_core_holds():
    plant = snapff.ModalPlant(10.0, [snapff.Mode(600 + 10 * i, 0.02, 1.0) for i in range(40)])
    ctrl = snapff.pd_lowpass(snapff.ModalPlant(10.0, []), 80.0, TS)
    with pytest.raises(snapff.InputError, match="holds at most 32"):
        snapff.loop_margins(ctrl, plant)


def test_pid_margins_stability_and_static_error():
    """The PID (integrator_hz): |L| = 1 at the crossover, margins as python-control finds them,
    the closed-loop poles numpy's eigenvalues; a constant force (3 N of friction) leaves the
    PD a steady error F / K and the PID none."""
    from conftest import closed_loop_matrix

    axis = reference_axis()
    pid = snapff.pd_lowpass(axis, 80.0, TS, lowpass_hz=400.0, integrator_hz=10.0)
    pd = snapff.pd_lowpass(axis, 80.0, TS, lowpass_hz=400.0)
    assert pid.sos.shape == (3, 6) and pd.sos.shape == (2, 6)
    assert abs(pid.frf(80.0) * axis.discretize(TS).frf(80.0)) == pytest.approx(1.0, abs=1e-12)
    m = pid.margins
    assert m.stable and m.crossover_hz == pytest.approx(80.0, rel=1e-9)
    assert m.phase_margin_deg < pd.margins.phase_margin_deg          # the integrator costs phase
    loop = control.ss(pid.to_control()) * axis.discretize(TS).to_control()
    with pytest.warns(UserWarning):
        _, pm, *_ = control.stability_margins(loop)
    assert m.phase_margin_deg == pytest.approx(pm, rel=1e-6)
    rho = np.max(np.abs(np.linalg.eigvals(closed_loop_matrix(pid, axis.discretize(TS), 0))))
    assert m.spectral_radius == pytest.approx(rho, rel=1e-12)
    n = 8000
    errors = {}
    for name, ctrl in (("pd", pd), ("pid", pid)):
        res = snapff.simulate(axis, ctrl, np.zeros(n), np.full(n, 3.0), ts=TS)
        errors[name] = res.error[-1]
    k = pd.design["gain"]
    assert errors["pd"] == pytest.approx(-3.0 / k, rel=1e-3)     # e = r - y = -F / K: 3.6 um for 3 N
    assert abs(errors["pid"]) < 1e-6 * abs(errors["pd"])
    with pytest.raises(snapff.InputError, match="integrator_hz = 80.0 is out of range"):
        snapff.pd_lowpass(axis, 80.0, TS, integrator_hz=80.0)


def test_pid_from_the_axis_file(tmp_path):
    from snapff.config import load_axis, reference_axis as axis_file

    body = open(axis_file().path, encoding="utf-8").read()
    path = tmp_path / "pid.toml"
    path.write_text(body.replace("[feedback]", "[feedback]\nintegrator_hz = 5.0\n#", 1), encoding="utf-8")
    cfg = load_axis(path)
    assert cfg.feedback.integrator_hz == 5.0 and cfg.controller().sos.shape[0] == 3
    run = cfg.run()
    assert run.summary().peak_servo_error_during_motion < 30e-9      # snap feedforward under the PID too
    bad = tmp_path / "bad.toml"
    bad.write_text(body.replace("[feedback]", "[feedback]\nintegrator_hz = 100.0\n#", 1), encoding="utf-8")
    with pytest.raises(snapff.InputError, match="feedback.integrator_hz = 100.0 is out of range: must be below"):
        load_axis(bad)
