"""Frequency-domain analysis (Figs. 4, 7, 9) and the inversion baselines, against closed forms."""
import numpy as np
import pytest

import snapff
from conftest import TS, reference_axis

F = np.geomspace(1, 5000, 400)


def test_residual_dynamics_eq5_and_eq6():
    axis = reference_axis()
    s = 2j * np.pi * F
    # eq. 5 (with e = r - y): e_o / r'' = -sum k / (s^2 + 2 z w s + w^2), against 1 - P F from the FRF
    generic = (1 - axis.frf(F) * axis.mass * s**2) / s**2
    np.testing.assert_allclose(snapff.residual_dynamics(axis, F, "acceleration"), generic, rtol=1e-6)
    low = snapff.residual_low_frequency(axis, "acceleration")
    assert low["value"].real == pytest.approx(-5.348e-8, rel=1e-3)          # eq. 6
    assert low["db"] == pytest.approx(-145.4, abs=0.1)


def test_snap_residual_is_damping_limited():
    axis = reference_axis()
    r = np.abs(snapff.residual_dynamics(axis, F, "snap"))
    # much smaller than with acceleration feedforward at low frequency, and a +20 dB/decade slope
    acc = np.abs(snapff.residual_dynamics(axis, F, "acceleration"))
    assert np.all(r[F < 10] < 1e-3 * acc[F < 10])
    lo = snapff.residual_low_frequency(axis, "snap", 0.1)
    hi = snapff.residual_low_frequency(axis, "snap", 1.0)
    assert hi["db"] - lo["db"] == pytest.approx(20.0, abs=0.1)
    lo = hi
    assert lo["db"] == pytest.approx(lo["leading_value_db"], abs=0.1)
    assert lo["db"] == pytest.approx(-228.0, abs=0.5)
    # undamped modes: the s term vanishes and the s^2 term leads (+40 dB/decade)
    undamped = snapff.ModalPlant(10.0, [snapff.Mode(m.freq_hz, 0.0, m.gain) for m in axis.modes])
    a, b = (abs(snapff.residual_dynamics(undamped, [f], "snap")[0]) for f in (0.1, 1.0))
    assert 20 * np.log10(b / a) == pytest.approx(40.0, abs=0.1)


def test_ideal_feedforward_tends_to_delta_s2():
    axis = reference_axis()
    fs = np.array([1.0, 3.0, 10.0])
    s = 2j * np.pi * fs
    ratio = snapff.ideal_feedforward(axis, fs) / (snapff.snap_gain(axis) * s**2)
    np.testing.assert_allclose(ratio.real, 1.0, rtol=2e-3)


def test_truncated_inverse_low_frequency_is_the_dominant_mode_only():
    axis = reference_axis()
    dom = snapff.dominant_mode(axis)
    assert dom.freq_hz == 600
    fs = np.array([0.5, 1.0])
    s = 2j * np.pi * fs
    ftr = snapff.feedforward_frf(axis, fs, "trunc")
    extra = (ftr - axis.mass * s**2) / s**4
    np.testing.assert_allclose(extra.real, -axis.mass * dom.gain / dom.omega**2, rtol=1e-3)
    # Fig. 9: 1/F^trunc has the dominant mode's resonance; 1/F_snap none near it
    inv = np.abs(snapff.feedforward_inverse(axis, F, "trunc") * (2 * np.pi * F) ** 2 * axis.mass)
    assert inv[np.argmin(abs(F - 600))] > 5


def test_truncated_inverse_force_unit_dc_gain_and_its_ringing():
    axis = reference_axis()
    a = np.concatenate([np.zeros(10), np.full(20000, 3.0)])
    f = snapff.truncated_inverse_force(axis, a, TS)
    assert f[-1] == pytest.approx(10.0 * 3.0, rel=1e-9)      # H(0) = 1: f = m a
    # its poles are the truncated plant's anti-resonance, 600 / sqrt(2) Hz, lightly damped
    ring = f[10:400] - 30.0
    crossings = np.count_nonzero(np.diff(np.sign(ring)) != 0)
    assert crossings / 2 / (390 * TS) == pytest.approx(600 / np.sqrt(2), rel=0.05)


def test_zpetc_rigid_body_gain_error_closed_form():
    # rigid body: B- = z + 1, so ZPETC = P^-1 cos^2(w ts / 2) and e_o = (ts^2 / 4) r'' exactly
    rigid = snapff.ModalPlant(10.0, [])
    prof = snapff.plan(0.08, 0.5, 10.0, 2000.0, 1e6, ts=TS)
    sig = snapff.feedforward_signals(prof, rigid, "zpetc")
    y = rigid.discretize(TS).response(sig.force)
    e_o = sig.reference - y
    k = sig.move.start + 150                       # constant acceleration 10 m/s^2
    assert e_o[k] == pytest.approx(-TS**2 / 4 * 10.0, rel=1e-6)
    assert abs(e_o[-1]) < 1e-12                    # back to rest: no error


def test_zpetc_inverts_a_minimum_phase_plant_up_to_its_zero_gain():
    axis = reference_axis()
    zeros = snapff.plant_zeros(axis.discretize(TS))
    assert np.sum(np.abs(zeros) >= 1) >= 1         # the sampling zeros outside the unit circle
    a, b, c, _ = axis.discretize(TS).matrices()

    def h(z):
        return (c @ np.linalg.solve(z * np.eye(a.shape[0]) - a, b))[0, 0]
    # the pencil's eigenvalues are zeros of the transfer function
    for z in zeros:
        assert abs(h(z)) < 1e-6 * abs(h(z * 1.05))


def test_comparison_on_the_reference_axis():
    axis = reference_axis()
    ctrl = snapff.pd_lowpass(axis, 80.0, TS)
    prof = snapff.plan(0.08, 0.5, 10.0, 2000.0, 1e6, ts=TS)
    peak = {}
    for kind in ("acceleration", "snap", "trunc", "zpetc"):
        sig = snapff.feedforward_signals(prof, axis, kind)
        r = snapff.simulate(axis, ctrl, sig.reference, sig.force)
        peak[kind] = np.max(np.abs(r.open_loop_error[sig.move]))
    # section V: for low-frequency references snap feedforward beats the truncated inverse
    assert peak["snap"] < peak["trunc"] < peak["acceleration"]
    assert peak["zpetc"] < peak["acceleration"]
