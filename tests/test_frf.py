"""FRF files and the m / delta fits, against eq. 10 on the reference axis and random plants."""
import ast
import inspect
import warnings
from pathlib import Path

import numpy as np
import pytest

import snapff
import snapff.frf
from conftest import reference_axis
from snapff.cli import main
from snapff import SnapffWarning
from snapff.fit import fit_frf
from snapff.frf import FRF, read_frf, write_frf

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


# --- a seeded sweep of eq.-1 plants as an analyser measures them ---------------------------------

def random_measurement(rng):
    """An eq.-1 plant of 1-4 modes and the lines it is measured at.

    Lines from f_lo = 0.5-2 Hz up to Nyquist of 0.25 ms (2000 Hz) or lower (300-2000 Hz),
    linearly spaced (step f_lo, at most 2000 lines) or log-spaced (200-1500 lines). The first
    mode lies log-uniformly between 10 f_lo and the top of the band, each next one 1.3 + Exp(1)
    times higher (often above the band); dampings 0.005-0.1 (log-uniform); gains of either sign,
    0.1 <= |k| <= 0.95. Gains are drawn again where the terms of eq. 10 cancel to below 30 % of
    the sum of their magnitudes: a relative error of a nearly zero delta says nothing.
    """
    f_lo = rng.uniform(0.5, 2.0)
    f_hi = 2000.0 if rng.uniform() < 0.5 else rng.uniform(300, 2000)
    if rng.uniform() < 0.5:
        f = np.arange(f_lo, f_hi + 1e-9, f_lo)
        if f.size > 2000:
            f = np.linspace(f_lo, f_hi, 2000)
    else:
        f = np.geomspace(f_lo, f_hi, int(rng.integers(200, 1500)))
    freqs = [10 * f_lo * (f_hi / (10 * f_lo)) ** rng.uniform()]
    for _ in range(int(rng.integers(0, 4))):
        freqs.append(freqs[-1] * (1.3 + rng.exponential(1.0)))
    while True:
        modes = [snapff.Mode(fr, 0.005 * 20 ** rng.uniform(), rng.choice([-1.0, 1.0]) * rng.uniform(0.1, 0.95))
                 for fr in freqs]
        terms = np.array([m.gain / m.freq_hz ** 2 for m in modes])
        if abs(terms.sum()) >= 0.3 * np.abs(terms).sum():
            return snapff.ModalPlant(2.0 * 10 ** rng.uniform(0, 1.5), modes), f


N_SWEEP = 200


@pytest.fixture(scope="module")
def sweep():
    """(plant, lines, fit) of N_SWEEP random measurements with 1 % complex noise."""
    rng = np.random.default_rng(2024)
    out = []
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", SnapffWarning)
        for i in range(N_SWEEP):
            plant, f = random_measurement(rng)
            out.append((plant, f, fit_frf(FRF.from_plant(plant, f).with_noise(0.01, i))))
    return out


def test_sweep_delta_within_two_percent(sweep):
    low, high = [], []
    for plant, f, fit in sweep:
        err = fit.snap_gain / snapff.snap_gain(plant) - 1
        # first mode up to half the top of the band: within 2 %, modes above the band included
        (low if plant.modes[0].freq_hz <= f[-1] / 2 else high).append((err, fit.snap_gain_std / abs(fit.snap_gain)))
    assert len(low) > 0.7 * N_SWEEP
    assert max(abs(e) for e, _ in low) < 0.02
    # nearer the top, delta rests on the terms above the band and is uncertain by 1-6 %: what the
    # fit reports then holds (no gross failure)
    assert all(abs(e) < max(0.02, 4 * s) for e, s in high)


def test_sweep_uncertainty_is_calibrated(sweep):
    """mass_std and snap_gain_std: at least 95 % of the cases within 2 sigma.

    A calibrated 2 sigma covers 95.4 %, so this is a check at the edge, not with a margin: on
    2000 cases the fit covers 95-96 % for m and delta; 200 cases vary by about 1.5 % from seed
    to seed (other seeds than this one give 92.5-98.5 %).
    """
    zm = np.array([(fit.mass - plant.mass) / fit.mass_std for plant, _, fit in sweep])
    zd = np.array([(fit.snap_gain - snapff.snap_gain(plant)) / fit.snap_gain_std for plant, _, fit in sweep])
    assert np.mean(np.abs(zm) < 2) >= 0.95
    assert np.mean(np.abs(zd) < 2) >= 0.95
    # and not by inflating: about as many within 1 sigma as a normal distribution has (68 %)
    assert 0.6 < np.mean(np.abs(zm) < 1) < 0.8 and 0.6 < np.mean(np.abs(zd) < 1) < 0.8


def test_model_weights_remove_the_bias_of_the_relative_residual():
    """Weighting by 1/|P_measured| favours lines the noise made small and biases m by +2 sigma_rel^2
    (+2e-4 at 1 % noise, 0.5 sigma here); the fit weighs by its own |P| instead."""
    axis = reference_axis()
    errs = [fit_frf(FRF.from_plant(axis, F).with_noise(0.01, 100 + k)).mass / axis.mass - 1 for k in range(40)]
    # standard error of the mean: 4.2e-4 / sqrt(40) = 6.6e-5
    assert abs(np.mean(errs)) < 1.3e-4


# --- a low non-collocated first mode (the FRFs) --------------------------------------------

def low_noncollocated(f1):
    return snapff.ModalPlant(10.0, [snapff.Mode(f1, 0.02, -0.9), snapff.Mode(600, 0.02, 1.0),
                                    snapff.Mode(2500, 0.02, 1.0)])


@pytest.mark.parametrize("f1", [20.0, 35.0, 50.0, 80.0])
def test_low_noncollocated_first_mode(f1):
    """Past its anti-resonance (at 3.2 f1) P changes sign: the old mass guess over the lowest tenth
    of the lines was negative (-8.2 kg at 80 Hz) and the FRF was refused."""
    plant = low_noncollocated(f1)
    frf = FRF.from_plant(plant, F).with_noise(0.01, int(f1))
    fit = fit_frf(frf)
    assert fit.snap_gain == pytest.approx(snapff.snap_gain(plant), rel=0.02)
    assert fit.mass == pytest.approx(10.0, rel=0.005)
    # a band of lines below the mode, and the low-frequency fit, take it too
    assert fit_frf(frf, band=(1, 1000)).snap_gain == pytest.approx(snapff.snap_gain(plant), rel=0.02)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", SnapffWarning)
        low = fit_frf(frf, method="lowfreq")
        assert fit_frf(frf, band=(1, f1 / 2), method="lowfreq").mass == pytest.approx(10.0, rel=0.02)
    assert low.mass == pytest.approx(10.0, rel=0.02)
    if f1 / 5 < 8:   # fewer than 8 lines below a fifth of the mode: the lowest 8, and a note
        assert low.band_hz == (1.0, 8.0) and any("above the fifth" in n for n in low.notes)
    else:
        assert low.band_hz == (1.0, f1 / 5)


def test_low_noncollocated_first_mode_through_the_cli(tmp_path, capsys):
    import json

    path = tmp_path / "low.csv"
    write_frf(path, FRF.from_plant(low_noncollocated(50.0), F).with_noise(0.01, 3))
    assert main(["frf-fit", str(path), "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["snap_gain"] == pytest.approx(snapff.snap_gain(low_noncollocated(50.0)), rel=0.02)
    assert main(["frf-fit", str(path), "--method", "lowfreq"]) == 0
    assert main(["frf-fit", str(path), "--band", "1", "12", "--method", "lowfreq"]) == 0
    assert main(["frf-fit", str(path), "--band", "1", "1500"]) == 0


def test_lowfreq_says_what_it_needs():
    plant = snapff.ModalPlant(10.0, [snapff.Mode(12.0, 0.02, -0.5)])   # 5 lines below 6 Hz
    with pytest.raises(snapff.InputError, match="needs 8 lines below half the first resonance"):
        fit_frf(FRF.from_plant(plant, F), method="lowfreq")
    assert fit_frf(FRF.from_plant(plant, F)).snap_gain == pytest.approx(snapff.snap_gain(plant), rel=1e-4)


@pytest.mark.parametrize("method", ["modal", "lowfreq"])
def test_no_rigid_body_is_refused(method):
    flipped = FRF(F, -FRF.from_plant(reference_axis(), F).response)      # a sign error
    where = r"below 300.5 Hz \(half its first resonance\)" if method == "modal" else "in its band"   # lowfreq: 1 .. 100 Hz
    with pytest.raises(snapff.SnapffError, match=f"does not look like a rigid body {where}"):
        fit_frf(flipped, method=method)
    spring = FRF(F, 1e-6 / (1 - (F / 500.0) ** 2 + 0.04j * F / 500.0))   # a spring-mass: no double integrator
    with pytest.raises(snapff.SnapffError, match="rigid body"):
        fit_frf(spring, method=method)
    with pytest.raises(snapff.SnapffError, match="above half its first resonance"):
        fit_frf(FRF.from_plant(reference_axis(), F), band=(400, 2000), method=method)


# --- module hygiene ----------------------------------------------------------------------------------

@pytest.mark.parametrize("module", [snapff.frf, snapff.fit])
def test_frf_and_fit_do_not_import_scipy_at_module_level(module):
    tree = ast.parse(Path(module.__file__).read_text())
    top = [n for n in tree.body if isinstance(n, (ast.Import, ast.ImportFrom))]
    names = [a.name for n in top if isinstance(n, ast.Import) for a in n.names]
    names += [n.module or "" for n in top if isinstance(n, ast.ImportFrom)]
    assert not [n for n in names if n.split(".")[0] == "scipy"]


@pytest.mark.parametrize("fn", [read_frf, write_frf, fit_frf, FRF.from_plant, FRF.with_noise])
def test_public_functions_have_a_parameters_section(fn):
    doc = inspect.getdoc(fn) or ""
    assert "Parameters\n----------" in doc, fn.__qualname__
    params = [p for p in inspect.signature(fn).parameters if p not in ("self", "cls")]
    assert all(p in doc.split("Parameters")[1] for p in params), fn.__qualname__


# --- sampled FRFs: measured at the servo rate, fitted through the zero-order hold -----------------

TS = 0.25e-3
FS = np.arange(1.0, 2000.0, 1.0)   # below Nyquist (2 kHz)


def sampled_plant(rng):
    """3-5 modes of both signs, damping 0.005-0.05, one of them above Nyquist."""
    n = int(rng.integers(2, 5))
    freqs = np.sort(rng.uniform(200, 1800, n))
    while np.any(np.diff(freqs) / freqs[:-1] < 0.2):
        freqs = np.sort(rng.uniform(200, 1800, n))
    modes = [snapff.Mode(float(f), float(rng.uniform(0.005, 0.05)),
                         float(rng.choice([-1.0, 1.0]) * rng.uniform(0.3, 1.2))) for f in freqs]
    above = float(rng.uniform(2200, 3500))
    while np.min(np.abs(4000 - above - freqs)) < 100:       # its alias apart from the others
        above = float(rng.uniform(2200, 3500))
    modes.append(snapff.Mode(above, float(rng.uniform(0.005, 0.05)), float(rng.choice([-1.0, 1.0]))))
    return snapff.ModalPlant(float(rng.uniform(2, 30)), modes)


def test_sampled_frf_fits_back_to_m_and_delta():
    """A noise-free sampled FRF of a modal plant (the discrete plant's response, with a delay)
    fits back to its m and delta to 1e-6, a lightly damped mode above Nyquist included; the
    continuous fit of the same data is off by percents (the hold and the delay are not in it)."""
    rng = np.random.default_rng(12)
    for i in range(4):
        plant = sampled_plant(rng)
        delay = i % 3
        frf = FRF.from_discrete(plant.discretize(TS), FS, delay)
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", SnapffWarning)
            fit = fit_frf(frf)
            naive = fit_frf(FRF(frf.freq_hz, frf.response)) if i == 0 else None   # the slow one: once
        assert fit.mass == pytest.approx(plant.mass, rel=1e-6), plant
        assert fit.snap_gain == pytest.approx(snapff.snap_gain(plant), rel=1e-6), plant
        if naive is not None:
            assert abs(naive.snap_gain / snapff.snap_gain(plant) - 1) > 0.01, plant


def test_sampled_frf_with_noise_is_honest():
    """1 % noise on a sampled FRF of the reference axis: m and delta within 2 sigma of the truth
    in most seeds, and within 0.3 % / 2 %."""
    axis = reference_axis()
    frf = FRF.from_discrete(axis.discretize(TS), FS, 1)
    m, d = axis.mass, snapff.snap_gain(axis)
    inside = 0
    for seed in range(8):
        fit = fit_frf(frf.with_noise(0.01, seed))
        assert abs(fit.mass / m - 1) < 0.003 and abs(fit.snap_gain / d - 1) < 0.02, seed
        inside += abs(fit.mass - m) < 2 * fit.mass_std and abs(fit.snap_gain - d) < 2 * fit.snap_gain_std
    assert inside >= 6


def test_sampled_frf_csv_round_trip(tmp_path):
    axis = reference_axis()
    frf = FRF.from_discrete(axis.discretize(TS), FS, 2)
    frf = FRF(frf.freq_hz, frf.response, frf.ts, frf.delay, 0.01 * np.abs(frf.response), np.full(FS.size, 0.98))
    write_frf(tmp_path / "s.csv", frf)
    back = read_frf(tmp_path / "s.csv")
    assert (back.ts, back.delay) == (TS, 2)
    assert np.array_equal(back.response, frf.response) and np.array_equal(back.std, frf.std)
    assert np.array_equal(back.coherence, frf.coherence)
    text = (tmp_path / "s.csv").read_text()
    assert text.startswith("ts [s],0.00025\ndelay [samples],2\nfreq [Hz],real [m/N],imag [m/N],std [m/N],coherence [-]")


@pytest.mark.parametrize("head, needle", [
    ("ts [ms],0.25\n", "needs the unit [s]"),
    ("ts [s],-1\n", "ts = -1 is out of range"),
    ("ts [s],0.00025\ndelay [samples],1.5\n", "delay = 1.5 is out of range"),
    ("ts [s],0.001\n", "not below the Nyquist frequency 500 Hz"),
    ("delay [samples],1\n", "needs the sample time ts"),
])
def test_bad_sampled_frf_headers(tmp_path, head, needle):
    lines = "".join(f"{f},{-1 / (10 * (2 * np.pi * f) ** 2)},0\n" for f in range(1, 1001))
    path = tmp_path / "bad.csv"
    path.write_text(head + "freq [Hz],real [m/N],imag [m/N]\n" + lines)
    with pytest.raises(snapff.InputError, match=needle.replace("[", r"\[").replace("]", r"\]")):
        read_frf(path)


# --- Universal File Format, dataset 58 -----------------------------------------------------------

def _uff(path, frfs):
    """Write FRF datasets (numerator type, response array) with pyuff, the way a modal system does."""
    import pyuff

    sets = [pyuff.prepare_58(binary=0, func_type=4, rsp_node=1, rsp_dir=1, ref_node=1, ref_dir=1, ord_data_type=6,
                             abscissa_spacing=1, abscissa_min=float(F[0]), abscissa_inc=1.0, abscissa_spec_data_type=18,
                             ordinate_spec_data_type=num, orddenom_spec_data_type=13, data=h, x=F)
            for num, h in frfs]
    pyuff.UFF(str(path)).write_sets(sets, mode="overwrite")


def test_read_uff_receptance_mobility_accelerance(tmp_path):
    axis = reference_axis()
    p = axis.frf(F)
    jw = 2j * np.pi * F
    for num, h in ((8, p), (11, p * jw), (12, p * jw * jw)):
        _uff(tmp_path / "a.uff", [(num, h)])
        got = read_frf(tmp_path / "a.uff")
        np.testing.assert_allclose(got.response, p, rtol=1e-10)   # an ASCII UFF holds about 12 digits
        assert np.array_equal(got.freq_hz, F) and got.ts is None
    fit = fit_frf(read_frf(tmp_path / "a.uff"))
    assert fit.mass == pytest.approx(10.0, rel=1e-6)
    # a sampled FRF's ts and delay, which UFF does not hold, are given
    d = FRF.from_discrete(axis.discretize(TS), FS, 1)
    _uff(tmp_path / "s.unv", [(8, np.concatenate([d.response, [d.response[-1]]]))])
    s = read_frf(tmp_path / "s.unv", ts=None)
    assert s.ts is None
    with pytest.raises(snapff.InputError, match="not below the Nyquist"):
        read_frf(tmp_path / "s.unv", ts=TS, delay=1)        # F runs to 2000 Hz: the last line is at Nyquist


def test_read_uff_refusals(tmp_path):
    axis = reference_axis()
    p = axis.frf(F)
    _uff(tmp_path / "two.uff", [(8, p), (12, p * (2j * np.pi * F) ** 2)])
    with pytest.raises(snapff.InputError, match="2 FRF datasets; say which with dataset="):
        read_frf(tmp_path / "two.uff")
    np.testing.assert_allclose(read_frf(tmp_path / "two.uff", dataset=1).response, p, rtol=1e-10)
    _uff(tmp_path / "bad.uff", [(3, p)])
    with pytest.raises(snapff.InputError, match="response type 3 over 13"):
        read_frf(tmp_path / "bad.uff")
    (tmp_path / "junk.uff").write_text("    -1\n    58\nnot a dataset\n")
    with pytest.raises(snapff.InputError, match="junk.uff"):
        read_frf(tmp_path / "junk.uff")
    with pytest.raises(snapff.InputError, match="go with UFF files"):
        read_frf(Path(__file__).resolve().parents[1] / "examples" / "xy_table_frf.csv", ts=TS)
