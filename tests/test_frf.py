"""FRF files and the m / delta fits, against eq. 10 on the reference axis and random plants."""
import warnings

import numpy as np
import pytest

import snapff
from conftest import reference_axis
from snapff.frf import FRF, SnapffWarning, fit_frf, read_frf, write_frf

F = np.arange(1.0, 2001.0, 1.0)  # a measured FRF ends at Nyquist: 2 kHz at ts = 0.25 ms


def random_plant(rng):
    """1-3 separated modes in the band, sometimes one above it (unseen)."""
    n = rng.integers(1, 4)
    freqs = np.sort(rng.uniform(150, 1800, n))
    while np.any(np.diff(freqs) / freqs[:-1] < 0.25):
        freqs = np.sort(rng.uniform(150, 1800, n))
    modes = [snapff.Mode(f, rng.uniform(0.01, 0.05), rng.choice([-1.0, 1.0]) * rng.uniform(0.3, 1.5))
             for f in freqs]
    if rng.uniform() < 0.6:
        modes.append(snapff.Mode(rng.uniform(2300, 4000), 0.02, rng.choice([-1.0, 1.0])))
    return snapff.ModalPlant(rng.uniform(1, 30), modes)


def test_noise_free_reference_axis_includes_the_unseen_mode():
    axis = reference_axis()
    fit = fit_frf(FRF.from_plant(axis, F))
    assert fit.snap_gain == pytest.approx(snapff.snap_gain(axis), rel=1e-4)
    assert fit.mass == pytest.approx(10.0, rel=1e-6)
    # the 2500 Hz mode is never measured, yet its 8 % of delta is there
    without = snapff.snap_gain(snapff.ModalPlant(10.0, axis.modes[:2]))
    assert abs(without / snapff.snap_gain(axis) - 1) > 0.07
    assert fit.modes[-1][0] > 2000


def test_noise_free_random_plants():
    rng = np.random.default_rng(4)
    for _ in range(12):
        plant = random_plant(rng)
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", SnapffWarning)
            fit = fit_frf(FRF.from_plant(plant, F))
        assert fit.snap_gain == pytest.approx(snapff.snap_gain(plant), rel=1e-4), plant
        assert fit.mass == pytest.approx(plant.mass, rel=1e-6)


@pytest.mark.parametrize("seed", range(6))
def test_one_percent_noise_within_two_percent(seed):
    axis = reference_axis()
    fit = fit_frf(FRF.from_plant(axis, F).with_noise(0.01, seed))
    err = abs(fit.snap_gain / snapff.snap_gain(axis) - 1)
    assert err < 0.02            # measured: below 0.1 %
    assert err < 5 * fit.snap_gain_std / abs(fit.snap_gain)   # the reported uncertainty is honest


def test_one_percent_noise_random_plants():
    rng = np.random.default_rng(9)
    for i in range(6):
        plant = random_plant(rng)
        fit = fit_frf(FRF.from_plant(plant, F).with_noise(0.01, i))
        assert fit.snap_gain == pytest.approx(snapff.snap_gain(plant), rel=0.02)


def test_lowfreq_polynomial_noise_free_and_its_limits():
    axis = reference_axis()
    frf = FRF.from_plant(axis, F)
    fit = fit_frf(frf, method="lowfreq")
    assert fit.band_hz == (1.0, 100.0)
    assert fit.snap_gain == pytest.approx(snapff.snap_gain(axis), rel=1e-4)
    # the plain line m - delta w^2 (two parameters) is biased by the next terms of the series
    w = 2 * np.pi * F[F <= 300]
    y = np.real(-1 / (w**2 * frf.response[F <= 300]))
    line = np.polyfit(w**2, y, 1)
    assert abs(-line[0] / snapff.snap_gain(axis) - 1) > 0.01
    # with noise the rigid body hides delta below the first mode: it says so
    with pytest.warns(SnapffWarning, match="too narrow or too noisy"):
        fit_frf(frf.with_noise(0.01, 1), method="lowfreq")


def test_too_narrow_a_band_warns():
    with pytest.warns(SnapffWarning, match="uncertain"):
        fit_frf(FRF.from_plant(reference_axis(), F).with_noise(0.01, 2), band=(1, 60))


def test_csv_round_trip_both_forms(tmp_path):
    frf = FRF.from_plant(reference_axis(), F[::10])
    for form in ("reim", "magphase"):
        path = tmp_path / f"{form}.csv"
        write_frf(path, frf, form=form)
        back = read_frf(path)
        np.testing.assert_allclose(back.response, frf.response, rtol=1e-12)
        np.testing.assert_array_equal(back.freq_hz, frf.freq_hz)


@pytest.mark.parametrize("text, needle", [
    ("freq [Hz],real [m/N],imag [m/N]\n" + "\n".join(f"{i},1,0" for i in range(1, 5)), "at least 8"),
    ("freq [Hz],real [m/N],imag [m/N]\n" + "\n".join(f"{i},1,{'nan' if i == 5 else 0}" for i in range(1, 12)),
     "line 6: imag = nan"),
    ("freq [Hz],real [m/N],imag [m/N]\n" + "\n".join(f"{12 - i if i == 4 else i},1,0" for i in range(1, 12)),
     "line 6: freq = 5.0 does not increase"),
    ("freq [Hz],real [m/N],colour [m/N]\n1,1,0\n", "unknown column 'colour"),
    ("freq,real [m/N],imag [m/N]\n1,1,0\n", "needs a unit"),
    ("freq [Hz],real [m/N],phase [deg]\n1,1,0\n", "must be freq"),
    ("freq [Hz],real [m/N],imag [m/N]\n1,1\n", "line 2: 2 values"),
])
def test_bad_frf_files(tmp_path, text, needle):
    path = tmp_path / "bad.csv"
    path.write_text(text)
    with pytest.raises(snapff.InputError, match=needle):
        read_frf(path)
