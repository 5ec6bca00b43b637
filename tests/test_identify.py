"""Closed-loop identification: excitation, measurement files, FRF estimates and the sampled fit,
against the simulated machines' own discrete plants and eq. 10."""
import warnings

import numpy as np
import pytest

import snapff
from conftest import reference_axis
from snapff import FRF, InputError, fit_frf, identify, multisine, simulate_measurement
from snapff.measurement import Measurement, read_measurement, write_measurement

TS = 0.25e-3
PEAK = 20.0          # N: 20 % of the reference move's peak force (100 N)
NOISE = 1e-9         # m rms sensor noise


@pytest.fixture(scope="module")
def pd():
    return snapff.pd_lowpass(reference_axis(), 80.0, TS, lowpass_hz=400.0)


def machine(rng, pd):
    """3-5 modes of both signs, damping 0.005-0.05, one above Nyquist; stable under the PD."""
    while True:
        n = int(rng.integers(2, 5))
        freqs = np.sort(rng.uniform(250, 1800, n))
        if np.any(np.diff(freqs) / freqs[:-1] < 0.2):
            continue
        modes = [snapff.Mode(float(f), float(rng.uniform(0.005, 0.05)),
                             float(rng.choice([-1.0, 1.0]) * rng.uniform(0.3, 1.2))) for f in freqs]
        above = float(rng.uniform(2200, 3500))
        if np.min(np.abs(4000 - above - freqs)) < 60:       # its alias apart from the others
            continue
        modes.append(snapff.Mode(above, float(rng.uniform(0.005, 0.05)), float(rng.choice([-1.0, 1.0]))))
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", snapff.SnapffWarning)
            p = snapff.ModalPlant(float(rng.uniform(5, 20)), modes)
            margins = snapff.loop_margins(pd, p)
        if margins.stable and margins.sensitivity_peak_db < 10:
            return p


def quiet(fn, *args, **kwargs):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", snapff.SnapffWarning)
        return fn(*args, **kwargs)


@pytest.fixture(scope="module")
def excitation():
    return multisine(TS, period_s=1.0, periods=20, peak=PEAK, seed=1)


def test_multisine(excitation):
    e = excitation
    assert e.period == 4000 and e.signal.size == 80000
    assert np.max(np.abs(e.signal)) == pytest.approx(PEAK, rel=1e-12)
    assert e.crest_factor < 1.5                    # random phases alone: about 3
    spec = np.abs(np.fft.rfft(e.signal[:4000]))
    lines = np.flatnonzero(spec > 1e-9 * spec.max())
    assert np.array_equal(lines / 1.0, e.freq_hz)   # 1 Hz lines, every one in the band and nothing else
    assert e.freq_hz[0] == 1.0 and e.freq_hz[-1] <= 0.95 * 2000
    assert np.ptp(spec[lines]) < 1e-9 * spec.max()  # equal amplitudes
    assert np.array_equal(e.signal[:4000], e.signal[4000:8000])


def test_noise_free_periodic_frf_is_the_discrete_plants(pd, excitation):
    rng = np.random.default_rng(3)
    for plant, delay in ((reference_axis(), 0), (machine(rng, pd), 1), (machine(rng, pd), 3)):
        meas = quiet(simulate_measurement, plant, pd, excitation, delay=delay)
        frf = identify(meas, delay=delay)
        exact = quiet(FRF.from_discrete, plant.discretize(TS), frf.freq_hz, delay)
        assert (frf.ts, frf.delay) == (TS, delay)
        assert np.max(np.abs(frf.response / exact.response - 1)) < 1e-9
        # and it fits back to the machine's m and delta
        fit = quiet(fit_frf, frf)
        assert fit.mass == pytest.approx(plant.mass, rel=1e-6)
        assert fit.snap_gain == pytest.approx(snapff.snap_gain(plant), rel=1e-6)


def test_closed_loop_identification_is_accurate_and_honest(pd, excitation):
    """20 machines, multisine of 20 N peak for 20 s, 1 nm noise: m within 0.3 % and delta
    within 2 % (measured: 4e-6 and 7e-4 at worst over 40), and the stated sigma covers the
    error (within 2 sigma in >= 95 % of them; over 40 of this generator: 95 % and 100 %)."""
    rng = np.random.default_rng(11)
    inside_m = inside_d = 0
    n = 20
    for i in range(n):
        plant = machine(rng, pd)
        m, d = plant.mass, snapff.snap_gain(plant)
        meas = quiet(simulate_measurement, plant, pd, excitation, delay=i % 2, noise_std=NOISE, seed=i)
        fit = quiet(fit_frf, identify(meas, delay=i % 2))
        assert abs(fit.mass / m - 1) < 0.003, (i, plant)
        assert abs(fit.snap_gain / d - 1) < 0.02, (i, plant)
        inside_m += abs(fit.mass - m) < 2 * fit.mass_std
        inside_d += abs(fit.snap_gain - d) < 2 * fit.snap_gain_std
    assert inside_m >= 0.95 * n and inside_d >= 0.95 * n, (inside_m, inside_d)


def test_random_noise_excitation(pd):
    """Non-periodic excitation (uniform random noise, 20 N peak, 20 s): the local polynomial
    method; m within 0.5 % and delta within 3 %."""
    rng = np.random.default_rng(12)
    for i in range(5):
        plant = machine(rng, pd)
        e = rng.uniform(-PEAK, PEAK, 80000)
        meas = quiet(simulate_measurement, plant, pd, e, ts=TS, noise_std=NOISE, seed=i)
        frf = identify(meas)
        fit = quiet(fit_frf, frf)
        assert abs(fit.mass / plant.mass - 1) < 0.005, (i, plant)
        assert abs(fit.snap_gain / snapff.snap_gain(plant) - 1) < 0.03, (i, plant)


def test_lpm_beats_welch_h1_below_the_first_resonance(pd):
    """The same random-excitation data: below half the first resonance the local polynomial
    method's error is a small fraction of Welch H1's with Hann windows (its leakage on the
    rigid body's 1/f^2: measured 35x and 6.6x on these two machines)."""
    rng = np.random.default_rng(3)
    e = rng.standard_normal(80000)
    e *= PEAK / np.max(np.abs(e))
    for plant in (reference_axis(), machine(np.random.default_rng(5), pd)):
        meas = quiet(simulate_measurement, plant, pd, e, ts=TS, noise_std=NOISE, seed=5)
        errors = {}
        for method in ("lpm", "h1"):
            frf = identify(meas, method=method)
            exact = quiet(FRF.from_discrete, plant.discretize(TS), frf.freq_hz, 0)
            low = frf.freq_hz < 0.5 * min(m.freq_hz for m in plant.modes)
            errors[method] = np.sqrt(np.mean(np.abs(frf.response[low] / exact.response[low] - 1) ** 2))
        assert errors["h1"] > 3 * errors["lpm"], errors


def test_measurement_file_round_trip(tmp_path, pd, excitation):
    meas = quiet(simulate_measurement, reference_axis(), pd, excitation, noise_std=NOISE, seed=2)
    write_measurement(tmp_path / "m.csv", meas)
    back = read_measurement(tmp_path / "m.csv")
    for k in ("time", "excitation", "force", "position"):
        assert np.array_equal(getattr(back, k), getattr(meas, k)), k
    assert back.ts == meas.ts
    assert (tmp_path / "m.csv").read_text().splitlines()[1] == "time [s],excitation [N],force [N],position [m]"


def test_measurement_units(tmp_path):
    rows = "\n".join(f"{k * 0.25},{np.sin(k)},{np.sin(k) + 0.1},{k * 1e3}" for k in range(20))
    (tmp_path / "u.csv").write_text("time [ms],excitation [N],force [N],position [nm]\n" + rows + "\n")
    m = read_measurement(tmp_path / "u.csv")
    assert m.ts == pytest.approx(0.25e-3) and m.position[1] == pytest.approx(1e-6)


@pytest.mark.parametrize("text, needle", [
    ("time [s],excitation [N],force [N]\n", "no column position"),
    ("time [s],excitation [N],force [N],position [furlong]\n", "unknown unit"),
    ("time [s],excitation [N],force [N],position [m]\n" + "".join(
        f"{k * 0.001},{k},{k},{'nan' if k == 5 else k}\n" for k in range(20)), "line 7: position = nan is not finite"),
    ("time [s],excitation [N],force [N],position [m]\n" + "".join(
        f"{k * 0.001 + (0.0002 if k == 9 else 0)},{k},{k},{k}\n" for k in range(20)), "line 11: time step"),
])
def test_bad_measurement_files(tmp_path, text, needle):
    (tmp_path / "bad.csv").write_text(text)
    with pytest.raises(InputError, match=needle):
        read_measurement(tmp_path / "bad.csv")


def test_bad_measurements_are_refused(pd, excitation):
    plant = reference_axis()
    good = quiet(simulate_measurement, plant, pd, excitation, noise_std=NOISE, seed=1)
    t, e, u, y = good.time, good.excitation, good.force, good.position
    with pytest.raises(InputError, match=r"excitation \[N\] column is zero"):
        identify(Measurement(t, np.zeros_like(e), u, y))
    with pytest.raises(InputError, match="not the signal added at the plant input"):
        identify(Measurement(t, e, u - e, y))           # the force without the excitation in it
    with pytest.raises(InputError, match="does not repeat at least twice"):
        n = 6000                                        # one and a half periods
        identify(Measurement(t[:n], e[:n], u[:n], y[:n]), method="periodic")
    short = multisine(TS, period_s=1.0, periods=2, peak=PEAK, seed=1)
    m2 = quiet(simulate_measurement, plant, pd, short, noise_std=NOISE, seed=1)
    with pytest.raises(InputError, match="at least two clean periods"):
        identify(m2)                                    # the first period may be the loop's transient
    sat = quiet(simulate_measurement, plant, pd, excitation, noise_std=NOISE, seed=1, force_limit=15.0)
    with pytest.raises(InputError, match="the force saturates"):
        identify(sat)
    with pytest.raises(InputError, match="nan|not finite"):
        Measurement(t, e, u, np.where(np.arange(t.size) == 7, np.nan, y))


# --- the command line ---------------------------------------------------------------------------

def test_cli_excite_measure_identify(tmp_path, capsys, pd):
    """snapff excite writes a CSV a controller plays; measured (here: simulated) on a machine,
    snapff identify gives its m and delta, the FRF file and the plot."""
    import json

    from snapff.cli import main

    axis = reference_axis_file()
    assert main(["excite", axis, "--out", str(tmp_path / "exc.csv"), "--seconds", "10"]) == 0
    assert "10 periods of 1 s" in capsys.readouterr().out
    rows = np.loadtxt(tmp_path / "exc.csv", delimiter=",", skiprows=1)
    assert (tmp_path / "exc.csv").read_text().splitlines()[0] == "time [s],excitation [N]"
    assert rows.shape == (40000, 2) and np.max(np.abs(rows[:, 1])) <= 0.2 * 100.3
    machine = reference_axis().scaled(1.03, 0.95, 1.2)
    meas = quiet(simulate_measurement, machine, pd, rows[:, 1], ts=TS, noise_std=NOISE, seed=3)
    write_measurement(tmp_path / "meas.csv", meas)
    argv = ["identify", str(tmp_path / "meas.csv"), "--axis", axis, "--frf-out", str(tmp_path / "frf.csv"),
            "--plot", str(tmp_path / "id.png"), "--json"]
    assert main(argv) == 0
    out = json.loads(capsys.readouterr().out)
    assert set(out) >= {"mass", "snap_gain", "mass_std", "snap_gain_std", "modes", "band_hz"}
    assert out["mass"] == pytest.approx(machine.mass, rel=1e-4)
    assert out["snap_gain"] == pytest.approx(snapff.snap_gain(machine), rel=2e-3)
    assert [round(m["frequency_hz"]) for m in out["modes"]] == [570, 1045, 2375]
    assert set(out["modes"][0]) == {"frequency_hz", "damping", "gain"}
    back = snapff.read_frf(tmp_path / "frf.csv")
    assert back.ts == TS and back.std is not None and back.coherence is not None
    assert (tmp_path / "id.png").stat().st_size > 20000


def test_cli_identify_demo_and_refusals(tmp_path, capsys):
    from snapff.cli import main

    assert main(["identify", "--demo"]) == 0
    text = capsys.readouterr().out
    assert "the machine: mass 10.4 kg" in text and "mass      10.4" in text
    # bad input: one line, exit 2, nothing written
    (tmp_path / "bad.csv").write_text("time [s],excitation [N],force [N],position [m]\n" +
                                      "".join(f"{k * 0.001},0,{k},{k}\n" for k in range(50)))
    for argv, words in ((["identify"], "give a measurement CSV or --demo"),
                        (["identify", str(tmp_path / "bad.csv"), "--plot", str(tmp_path / "p.png")],
                         "excitation [N] column is zero"),
                        (["excite", "--out", str(tmp_path / "e.csv"), "--seconds", "-1"], "seconds = -1.0")):
        assert main(argv) == 2
        err = capsys.readouterr().err
        assert words in err and err.count("\n") == 1, err
    assert sorted(p.name for p in tmp_path.iterdir()) == ["bad.csv"]


def reference_axis_file():
    from snapff.config import reference_axis as axis_file
    return str(axis_file().path)


def test_a_fit_that_does_not_describe_the_data_says_so(pd, excitation):
    """The measurement delay given wrong (0 for 2): the fit's misfit is hundreds of times the
    lines' standard deviation, and the fit says so; given right, it does not."""
    meas = quiet(simulate_measurement, reference_axis(), pd, excitation, delay=2, noise_std=NOISE, seed=1)
    wrong = quiet(fit_frf, identify(meas, delay=0))
    assert any("does not describe the data" in n for n in wrong.notes)
    right = quiet(fit_frf, identify(meas, delay=2))
    assert not any("does not describe the data" in n for n in right.notes)
    assert right.mass == pytest.approx(10.0, rel=1e-5)


def test_cli_identify_checks_against_the_axis(tmp_path, capsys, pd, excitation):
    """With --axis: a time column in the wrong unit is refused (the sample time is not the
    axis's), a position column in the wrong unit gives a note (the mass is 1000x the model's);
    --band reaches --demo."""
    from snapff.cli import main

    axis = reference_axis_file()
    meas = quiet(simulate_measurement, reference_axis(), pd, excitation, noise_std=NOISE, seed=3)
    write_measurement(tmp_path / "m.csv", meas)
    text = (tmp_path / "m.csv").read_text().replace("time [s]", "time [ms]")
    (tmp_path / "ms.csv").write_text(text)
    assert main(["identify", str(tmp_path / "ms.csv"), "--axis", axis]) == 2
    assert "is not the axis file's ts = 0.00025 s" in capsys.readouterr().err
    (tmp_path / "mm.csv").write_text((tmp_path / "m.csv").read_text().replace("position [m]", "position [mm]"))
    assert main(["identify", str(tmp_path / "mm.csv"), "--axis", axis]) == 0
    assert "times the axis file's model" in capsys.readouterr().err
    assert main(["identify", "--demo", "--band", "5", "900", "--json"]) == 0
    import json
    assert json.loads(capsys.readouterr().out)["band_hz"] == [5.0, 900.0]
