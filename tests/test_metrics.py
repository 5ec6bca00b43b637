"""Settling time, error spectra and the comparison of every feedforward (snapff compare)."""
import json
import math

import numpy as np
import pytest

import snapff
from snapff.cli import main
from snapff.compare import VARIANTS, compare

AXIS = "examples/xy_table.toml"


def settling_by_definition(e, ts, start, stop, band):
    """Independent: walk back from the window's end while the error is in the band."""
    k = stop
    while k > start and abs(e[k - 1]) <= band:
        k -= 1
    if k == stop:
        return None            # the last sample is outside: never settles in the window
    return (k - start) * ts


def test_settling_time_of_a_decaying_exponential_is_tau_ln_ratio():
    """e = A exp(-t / tau): |e| <= b from t = tau ln(A / b) on; on the grid, the first sample
    at or after it."""
    ts, tau, amp, band = 1e-4, 3e-3, 500e-9, 10e-9
    t = np.arange(4000) * ts
    e = amp * np.exp(-t / tau)
    exact = tau * math.log(amp / band)
    assert snapff.settling_time(e, ts, 0, band=band) == pytest.approx(math.ceil(exact / ts) * ts, abs=1e-15)


@pytest.mark.parametrize("seed", range(20))
def test_settling_time_matches_the_definition_on_random_decays(seed):
    rng = np.random.default_rng(seed)
    n = int(rng.integers(50, 2000))
    ts = 10 ** rng.uniform(-6, -2)
    t = np.arange(n) * ts
    e = rng.uniform(1e-8, 1e-5) * np.exp(-t / (rng.uniform(0.05, 0.6) * n * ts)) * np.cos(rng.uniform(0, 0.5) * np.arange(n))
    band = 10 ** rng.uniform(-9, -6)
    start = int(rng.integers(0, n // 2))
    stop = int(rng.integers(start + 1, n + 1))
    assert snapff.settling_time(e, ts, start, stop, band=band) == settling_by_definition(e, ts, start, stop, band)


def test_never_settling_is_none_not_a_number():
    e = np.r_[np.zeros(50), 20e-9, np.zeros(49)]
    assert snapff.settling_time(e, 1e-3, 0) == pytest.approx(0.051)
    assert snapff.settling_time(e, 1e-3, 0, stop=51) is None          # out of band at the window's end
    assert snapff.settling_time(np.zeros(10), 1e-3, 3) == 0.0
    with pytest.raises(snapff.InputError, match="band"):
        snapff.settling_time(e, 1e-3, 0, band=0.0)
    with pytest.raises(snapff.InputError, match="start"):
        snapff.settling_time(e, 1e-3, 100)


def test_error_spectrum_of_a_pulse_is_its_fourier_transform():
    """A rectangular pulse of width T, height h: |E(f)| = h T |sinc(f T)|."""
    ts, n, h = 1e-4, 200, 3e-9
    e = np.r_[np.full(n, h), np.zeros(3 * n)]
    sp = snapff.error_spectrum(e, ts, n_fft=1 << 14)
    width = n * ts
    low = sp.freq_hz < 0.3 / width
    np.testing.assert_allclose(sp.amplitude[low], h * width * np.abs(np.sinc(sp.freq_hz[low] * width)), rtol=2e-3)


def test_summary_settles_faster_with_snap_than_with_acceleration():
    cfg = snapff.load_axis(AXIS)
    acc, snap = cfg.run("acceleration").summary(), cfg.run("snap").summary()
    assert snap.settling_time < acc.settling_time
    assert snap.settling_time_after_acceleration < acc.settling_time_after_acceleration
    # the settling is from the end of the move on, by the definition
    run = cfg.run("acceleration")
    expect = settling_by_definition(run.result.error, cfg.ts, run.signals.move.stop, run.result.error.size, 10e-9)
    assert acc.settling_time == expect


def test_compare_every_variant_and_the_papers_ratios():
    cmp = compare(snapff.load_axis(AXIS))
    assert list(cmp.summaries) == list(VARIANTS)
    d = cmp.as_dict()
    acc, snap = d["variants"]["acceleration"], d["variants"]["snap"]
    assert acc["peak_open_loop_error_during_motion"] / snap["peak_open_loop_error_during_motion"] >= 30
    assert acc["peak_servo_error_during_motion"] / snap["peak_servo_error_during_motion"] >= 12
    assert snap["ratio_to_acceleration"] == pytest.approx(
        acc["peak_servo_error_during_motion"] / snap["peak_servo_error_during_motion"])
    # each variant is exactly what `snapff simulate --feedforward` gives for its kind
    for name, (kind, source) in VARIANTS.items():
        alone = snapff.load_axis(AXIS).run(kind, source).summary()
        assert d["variants"][name]["peak_servo_error_during_motion"] == alone.peak_servo_error_during_motion


def test_cli_compare_json_and_out(tmp_path, capsys):
    out = tmp_path / "cmp"
    assert main(["compare", AXIS, "--json", "--out", str(out)]) == 0
    d = json.loads(capsys.readouterr().out)
    assert d["axis"] == "xy_table" and set(d["variants"]) == set(VARIANTS)
    for v in d["variants"].values():
        for key in ("peak_servo_error_during_motion", "rms_servo_error", "peak_open_loop_error_during_motion",
                    "settling_time", "peak_force"):
            assert key in v
    header = (out / "traces.csv").read_text().splitlines()[0].split(",")
    assert header[0] == "t [s]" and "snap error [m]" in header and len(header) == 1 + 4 * len(VARIANTS)
    assert (out / "compare.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert not list(tmp_path.glob(".cmp.*"))   # no temporary folder left


def test_cli_simulate_feedforward_override(capsys):
    assert main(["simulate", AXIS, "--json", "--feedforward", "acceleration"]) == 0
    d = json.loads(capsys.readouterr().out)
    assert d["feedforward"] == "acceleration"
    assert d["peak_open_loop_error_during_motion"] == pytest.approx(536.3e-9, rel=1e-3)
    assert d["settling_time"] is not None and d["settling_band"] == 10e-9


def test_cli_compare_failure_leaves_no_output(tmp_path, capsys):
    bad = tmp_path / "bad.toml"
    bad.write_text(open(AXIS).read().replace("crossover_hz = 80.0", "crossover_hz = 3000.0"))
    out = tmp_path / "never"
    assert main(["compare", str(bad), "--out", str(out)]) == 2
    err = [line for line in capsys.readouterr().err.strip().splitlines() if "note:" not in line]
    assert len(err) == 1 and err[0].startswith("snapff: error: ") and "crossover" in err[0]
    assert not out.exists() and not list(tmp_path.glob(".never.*"))
    assert main(["compare", AXIS, "--settling-band", "-1"]) == 2
    assert "--settling-band = -1.0" in capsys.readouterr().err


def test_with_a_measurement_delay_the_summary_is_the_plants_tracking_error(tmp_path):
    """The loop's reference is delayed by the measurement delay to match the measurement;
    the servo error reported is r[k + d] - y[k], not the 125 um the delayed r would show."""
    text = open(AXIS).read().replace("delay = 0 ", "delay = 1 ").replace("max_sensitivity_db = 6.0", "max_sensitivity_db = 8.0")
    path = tmp_path / "delay1.toml"
    path.write_text(text)
    cfg = snapff.load_axis(path)
    assert cfg.simulation.delay == 1
    run = cfg.run("acceleration")
    s = run.summary()
    y, r = run.result.output, run.result.reference
    independent = np.max(np.abs((r[1:] - y[:-1])[run.signals.move]))
    assert s.peak_servo_error_during_motion == pytest.approx(independent, rel=1e-12)
    assert 150e-9 < s.peak_servo_error_during_motion < 400e-9
    cmp = compare(cfg)
    assert cmp.ratio_to_acceleration("snap") > 8


def test_compare_leaves_out_what_does_not_apply(tmp_path):
    third = tmp_path / "third.toml"
    third.write_text("\n".join(ln for ln in open(AXIS).read().splitlines() if not ln.startswith("d_max")))
    assert "snap_exact" not in compare(snapff.load_axis(third)).summaries
    rigid = tmp_path / "rigid.toml"
    text = open(AXIS).read()
    start, end = text.index("modes = ["), text.index("]", text.index("modes = [")) + 1
    rigid.write_text(text[:start] + "modes = []" + text[end:])
    names = list(compare(snapff.load_axis(rigid)).summaries)
    assert "trunc" not in names and "snap" in names
    assert main(["reproduce", str(rigid), "--quiet"]) == 2


@pytest.mark.parametrize("post, word", [(2, "no window"), (20, "never")])
def test_compare_table_tells_no_window_from_never(tmp_path, post, word):
    """With fewer than 4 samples after the move there is no settling time to give ("no
    window"); 20 samples (5 ms) are too few for acceleration feedforward to settle to 10 nm
    ("never"); the table's legend says which."""
    path = tmp_path / "short.toml"
    path.write_text(open(AXIS).read().replace("post_samples = 2000", f"post_samples = {post}"))
    cmp = compare(snapff.load_axis(path))
    assert cmp.summaries["acceleration"].settling_time is None
    rows = {line.split()[0]: line for line in cmp.table().splitlines()}
    assert word in rows["acceleration"]
    other = "never" if word == "no window" else "no window"
    assert other not in cmp.table()
    assert cmp.table().splitlines()[-1].startswith(f"{word}:")


def test_report_says_no_window_for_a_run_that_ends_with_the_move(tmp_path):
    from snapff.paper import _html, reproduce

    path = tmp_path / "short.toml"
    path.write_text(open(AXIS).read().replace("post_samples = 2000", "post_samples = 2"))
    rep = reproduce(snapff.load_axis(path))
    assert rep.numbers["samples_after_move"] < 4
    claim = next(c for c in rep.claims if c.figure == "footnote 1")
    assert "acceleration no window" in claim.snapff and "does not settle" not in claim.snapff
    page = _html(rep, {name: b"" for name in rep.figures})
    assert "no window" in page and "does not settle" not in page
