import control
import numpy as np
import pytest
import scipy.signal

import snapff
from conftest import TS, reference_axis


def test_frf_matches_python_control():
    axis = reference_axis()
    f = np.geomspace(1, 1990, 500)
    ours = axis.frf(f)
    theirs = control.frequency_response(axis.to_control(), 2 * np.pi * f).complex.ravel()
    assert np.max(np.abs(ours - theirs) / np.abs(theirs)) < 1e-10


def test_mode_zoh_matches_scipy_cont2discrete():
    axis = reference_axis()
    d = axis.discretize(TS)
    assert d.labels[0] == "rigid body"
    for row, mode in zip(d.blocks[1:], axis.modes):
        w = mode.omega
        a = np.array([[0, 1], [-w * w, -2 * mode.damping * w]])
        b = np.array([[0], [mode.gain / axis.mass]])
        ad, bd, *_ = scipy.signal.cont2discrete((a, b, np.array([[1, 0]]), np.array([[0]])), TS, method="zoh")
        np.testing.assert_allclose(row[:4], ad.ravel(), rtol=1e-12, atol=1e-15)
        np.testing.assert_allclose(row[4:6], bd.ravel(), rtol=1e-11, atol=0)
    rb = d.blocks[0]
    np.testing.assert_array_equal(rb, [1, TS, 0, 1, TS * TS / 20, TS / 10, 1, 0])


def test_discrete_frf_matches_python_control():
    d = reference_axis().discretize(TS)
    f = np.geomspace(0.5, 1999, 400)
    theirs = control.frequency_response(d.to_control(), 2 * np.pi * f).complex.ravel()
    assert np.max(np.abs(d.frf(f) - theirs) / np.abs(theirs)) < 1e-9


def test_discrete_frf_tends_to_continuous_at_low_frequency():
    # ZOH adds half a sample of delay: P_d(f) ~ P(f) e^{-j w ts/2} at low frequency
    axis = reference_axis()
    f = np.array([1.0, 5.0, 10.0])
    ratio = axis.discretize(TS).frf(f) / (axis.frf(f) * np.exp(-1j * np.pi * f * TS))
    np.testing.assert_allclose(ratio, 1.0, rtol=1e-4)


def test_from_control_round_trip_state_space():
    axis = reference_axis()
    back = snapff.ModalPlant.from_control(axis.to_control())
    assert back.mass == pytest.approx(axis.mass, rel=1e-12)
    for m, b in zip(axis.modes, back.modes):
        assert b.freq_hz == pytest.approx(m.freq_hz, rel=1e-12)
        assert b.damping == pytest.approx(m.damping, rel=1e-9)
        assert b.gain == pytest.approx(m.gain, rel=1e-9)


def test_from_control_transfer_function_with_any_gains():
    s = control.tf("s")
    m, modes = 3.0, [(150.0, 0.05, 0.7), (420.0, 0.01, -1.3)]
    p = 1 / (m * s**2)
    for f, z, k in modes:
        w = 2 * np.pi * f
        p = p + k / (m * (s**2 + 2 * z * w * s + w**2))
    back = snapff.ModalPlant.from_control(p)
    assert back.mass == pytest.approx(m, rel=1e-8)
    for (f, z, k), b in zip(modes, back.modes):
        assert b.freq_hz == pytest.approx(f, rel=1e-9)
        assert b.damping == pytest.approx(z, rel=1e-6)
        assert b.gain == pytest.approx(k, rel=1e-6)


def test_from_control_rejects_plant_without_rigid_body():
    s = control.tf("s")
    with pytest.raises(snapff.ModelError, match="no double integrator"):
        snapff.ModalPlant.from_control(1 / (s**2 + 2 * s + 100))
    with pytest.raises(snapff.ModelError, match="real pole"):
        snapff.ModalPlant.from_control(1 / (10 * s**2) + 1 / (s + 5))
    with pytest.raises(snapff.ModelError, match="continuous"):
        snapff.ModalPlant.from_control(control.tf([1], [1, -2, 1], 0.001))


def test_as_discrete_of_lti_matches_modal_discretisation():
    axis = reference_axis()
    f = np.geomspace(1, 1990, 300)
    ref = axis.discretize(TS).frf(f)
    # (not from control.tf(...) of the axis: that expanded polynomial is itself wrong by
    # orders of magnitude at high frequency -- the reason snapff stays modal, docs/architecture.md)
    d = snapff.as_discrete(axis.to_control(), TS)
    assert np.max(np.abs(d.frf(f) - ref) / np.abs(ref)) < 1e-9
    d = snapff.as_discrete(axis.discretize(TS).to_control())  # discrete LTI, dt taken from it
    assert d.ts == TS
    assert np.max(np.abs(d.frf(f) - ref) / np.abs(ref)) < 1e-9


def test_as_discrete_pairs_real_poles():
    s = control.tf("s")
    p = 1 / (10 * s**2) + 1 / (s + 50) + 2 / (s + 300) + 1 / (s + 900)
    d = snapff.as_discrete(p, TS)
    assert d.blocks.shape[0] == 3  # rigid body + two blocks holding three real poles
    # closed-form ZOH of each term: rigid body ts^2 (z+1) / (2 m (z-1)^2), and
    # r / (s + p) -> r (1 - e^{-p ts}) / (p (z - e^{-p ts}))
    f = np.geomspace(1, 1900, 50)
    z = np.exp(2j * np.pi * f * TS)
    exact = TS**2 * (z + 1) / (2 * 10 * (z - 1) ** 2)
    for r, q in ((1, 50), (2, 300), (1, 900)):
        e = np.exp(-q * TS)
        exact = exact + r * (1 - e) / (q * (z - e))
    assert np.max(np.abs(d.frf(f) - exact) / np.abs(exact)) < 1e-9


@pytest.mark.parametrize("kwargs, field", [
    (dict(freq_hz=-5, damping=0.1), "freq_hz"),
    (dict(freq_hz=0, damping=0.1), "freq_hz"),
    (dict(freq_hz=float("nan"), damping=0.1), "freq_hz"),
    (dict(freq_hz=100, damping=1.0), "damping"),
    (dict(freq_hz=100, damping=-0.01), "damping"),
    (dict(freq_hz=100, damping=0.1, gain=float("inf")), "gain"),
])
def test_bad_mode_names_field(kwargs, field):
    with pytest.raises(snapff.InputError, match=field) as info:
        snapff.Mode(**kwargs)
    assert isinstance(info.value, ValueError) and isinstance(info.value, snapff.SnapffError)


@pytest.mark.parametrize("mass", [-1.0, 0.0, float("nan"), float("inf")])
def test_bad_mass(mass):
    with pytest.raises(snapff.InputError, match="mass"):
        snapff.ModalPlant(mass, [])


def test_bad_ts_and_frequencies():
    axis = reference_axis()
    for ts in (0.0, -1e-3, float("nan")):
        with pytest.raises(snapff.InputError, match="ts"):
            axis.discretize(ts)
    with pytest.raises(snapff.InputError, match="freq_hz"):
        axis.frf([10.0, 0.0])
    with pytest.raises(snapff.InputError, match="modes\\[0\\]"):
        snapff.ModalPlant(1.0, [(600, 0.02, 1)])
