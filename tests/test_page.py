"""snapff page: the page in headless Chromium (offline, from file:) against snapff in Python.

The page runs the same C core compiled to WebAssembly, so its numbers must be Python's to
1e-12 relative, with sensor noise too (the core's one generator) (in practice they are equal to the last bit or two: only libm's sin/cos/exp
differ between wasi-libc and glibc). The page shows rounded numbers and keeps each one's
full value in its ``data-value`` attribute, which is what is read here.
"""
import dataclasses
import json
import math
import subprocess
import sys
import warnings

import numpy as np

import pytest

import snapff
import snapff.page
from snapff import cli
from snapff.config import MachineSpec, load_axis
from snapff.page import assets_unavailable
from snapff.config import reference_axis

from browser import console_errors, open_file, png_is_not_blank, screenshot

REL = 1e-12
KINDS = ("none", "acceleration", "snap")
FIELDS = ("distance", "v_max", "a_max", "j_max", "d_max", "crossover_hz", "max_sensitivity_db", "ff_mass",
          "ff_snap_gain", "ff_viscous", "ff_coulomb", "ff_jerk_gain", "ff_offset", "mass_error", "freq_scale",
          "damping_scale", "coulomb", "viscous", "noise_nm")
# settings the page is driven to (field -> text typed), with the kind
CASES = [
    ({}, "snap"),
    ({"mass_error": "3", "freq_scale": "0.85", "damping_scale": "2"}, "snap"),
    ({"crossover_hz": "60", "d_max": "", "ff_snap_gain": "-4.9e-7", "ff_mass": "10.2"}, "acceleration"),
    ({"distance": "-0.02", "v_max": "0.3", "a_max": "15", "j_max": "5000", "d_max": "3e6", "freq_scale": "1.15"},
     "none"),
    # sensor noise: the page draws the samples snapff simulate draws (the core's generator)
    ({"distance": "0.08", "v_max": "0.5", "a_max": "10", "j_max": "2000", "d_max": "1e6", "freq_scale": "0.9",
      "noise_nm": "2"}, "snap"),
    # a machine with friction, and the feedforward's other terms (the jerk's exact source with kind acceleration)
    ({"coulomb": "3", "viscous": "20", "ff_viscous": "19", "ff_coulomb": "2.9", "noise_nm": "0"}, "snap"),
    ({"ff_jerk_gain": "1e-3", "ff_offset": "0.5"}, "acceleration"),
]

pytestmark = pytest.mark.skipif(assets_unavailable() is not None, reason=str(assets_unavailable()))


@pytest.fixture(scope="module")
def page(tmp_path_factory):
    out = tmp_path_factory.mktemp("page") / "page"
    assert cli.main(["page", "--out", str(out)]) == 0
    return out / "index.html"


def _open(browser, page):
    open_file(browser, page)
    browser.execute_async_script("""
      const done = arguments[arguments.length - 1];
      const t0 = Date.now();
      (function wait() {
        if (document.body.dataset.ready || document.body.dataset.internalError || Date.now() - t0 > 8000) done();
        else setTimeout(wait, 20);
      })();""")
    assert browser.execute_script("return document.body.dataset.internalError || ''") == ""
    assert browser.execute_script("return document.body.dataset.ready") == "1"


_SET = """
  const [values, kind] = arguments;
  for (const [id, text] of Object.entries(values)) {
    const el = document.getElementById(id);
    el.value = text;
    el.dispatchEvent(new Event('input', {bubbles: true}));
  }
  if (kind !== null) {
    const k = document.getElementById('kind');
    k.value = kind;
    k.dispatchEvent(new Event('change', {bubbles: true}));
  }
"""

_READ = """
  const num = (id) => document.getElementById(id).dataset.value;
  const rows = Array.from(document.querySelectorAll('#kinds-body tr'), (tr) =>
    Array.from(tr.querySelectorAll('td'), (td) => td.dataset.value));
  const msgs = {};
  for (const row of document.querySelectorAll('[data-field]')) {
    const m = row.querySelector('.msg');
    if (!m.hidden) msgs[row.dataset.field] = m.textContent;
  }
  return {samples: num('n-samples'), peak: num('n-peak'), settling: num('n-settling'), ratio: num('n-ratio'),
          delta: num('n-delta'), sens: num('n-sens'), rows, msgs,
          internal: document.body.dataset.internalError || ''};
"""


def _value(text):
    return None if text == "none" else float(text)


def _close(page_value, python_value, what):
    if python_value is None or page_value is None:
        assert page_value == python_value, what
    else:
        assert page_value == pytest.approx(python_value, rel=REL, abs=0), what


def _python_config(base, values, kind):
    """The axis file the page's settings mean, built in Python from the reference axis."""
    def num(key, default):
        text = values.get(key)
        return default if text is None else (None if text == "" else float(text))

    sp = dataclasses.replace(base.setpoint, distance=num("distance", base.setpoint.distance),
                             v_max=num("v_max", base.setpoint.v_max), a_max=num("a_max", base.setpoint.a_max),
                             j_max=num("j_max", base.setpoint.j_max), d_max=num("d_max", base.setpoint.d_max))
    fb = dataclasses.replace(base.feedback, crossover_hz=num("crossover_hz", base.feedback.crossover_hz))
    m, delta, _ = snapff.inverse_expansion(base.plant)
    ff = dataclasses.replace(base.feedforward, kind=kind, mass=num("ff_mass", m),
                             snap_gain=num("ff_snap_gain", delta), viscous=num("ff_viscous", 0.0),
                             coulomb=num("ff_coulomb", 0.0), jerk_gain=num("ff_jerk_gain", 0.0),
                             offset=num("ff_offset", 0.0))
    mc = MachineSpec(1 + num("mass_error", 0.0) / 100, num("freq_scale", 1.0), num("damping_scale", 1.0),
                     coulomb=num("coulomb", 0.0), viscous=num("viscous", 0.0))
    sim = dataclasses.replace(base.simulation, noise_std=num("noise_nm", base.simulation.noise_std * 1e9) * 1e-9)
    return dataclasses.replace(base, setpoint=sp, feedback=fb, feedforward=ff, machine=mc, simulation=sim)


def _margins_match(got, margins, what):
    """The page's loop_margins of the model's loop against Python's: both run the core's design
    library (design.h), so they agree to the last bits the two C libraries' exp, sin and cos
    leave (wasi-libc in the page, the system's libm under Python)."""
    assert got["crossoverHz"] == pytest.approx(margins.crossover_hz, rel=REL, abs=0), what
    assert got["pmHz"] == pytest.approx(margins.phase_margin_hz, rel=REL, abs=0), what
    assert got["pmDeg"] == pytest.approx(margins.phase_margin_deg, rel=REL, abs=0), what
    if math.isinf(margins.gain_margin_db):
        assert got["gmDb"] is None or math.isinf(got["gmDb"]), what
    else:
        assert got["gmDb"] == pytest.approx(margins.gain_margin_db, rel=REL, abs=0), what
        assert got["gmHz"] == pytest.approx(margins.gain_margin_hz, rel=REL, abs=0), what
    assert got["modelRho"] == pytest.approx(margins.spectral_radius, rel=REL, abs=0), what


def test_page_numbers_are_pythons(browser, page, tmp_path):
    """Drive the page through several settings; every number is Python's to 1e-12 relative."""
    _open(browser, page)
    base = reference_axis()
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", snapff.SnapffWarning)
        state = {}
        for values, kind in CASES:  # each case changes some fields; the others stay as they were
            state.update(values)
            browser.execute_script(_SET, values, kind)
            got = browser.execute_script(_READ)
            assert got["msgs"] == {} and got["internal"] == "", (values, got)
            cfg = _python_config(base, state, kind)
            runs = {k: cfg.run(k) for k in KINDS}
            sums = {k: r.summary() for k, r in runs.items()}
            assert int(got["samples"]) == runs[kind].profile.total_samples
            for i, k in enumerate(KINDS):
                peak, open_loop, settling, force = map(_value, got["rows"][i])
                s = sums[k]
                _close(peak, s.peak_servo_error_during_motion, (values, k, "peak"))
                _close(open_loop, s.peak_open_loop_error_during_motion, (values, k, "open loop"))
                _close(settling, s.settling_time, (values, k, "settling"))
                _close(force, s.peak_force, (values, k, "force"))
            _close(_value(got["peak"]), sums[kind].peak_servo_error_during_motion, "shown peak")
            _close(_value(got["settling"]), sums[kind].settling_time, "shown settling")
            ratio = sums["acceleration"].peak_servo_error_during_motion / sums["snap"].peak_servo_error_during_motion
            _close(_value(got["ratio"]), ratio, "ratio")
            assert _value(got["delta"]) == pytest.approx(snapff.snap_gain(cfg.plant), rel=REL, abs=0)
            ctrl = runs[kind].controller
            _close(_value(got["sens"]), ctrl.margins.sensitivity_peak_db, "sensitivity peak")
            design = browser.execute_script("return window.snapffPage.result()")
            _margins_match(design, ctrl.margins, values)
            machine = snapff.loop_margins(ctrl, cfg.machine.plant(cfg.plant), cfg.simulation.delay)
            assert design["machineRho"] == pytest.approx(machine.spectral_radius, rel=REL, abs=0), values
            assert design["gain"] == pytest.approx(ctrl.design["gain"], rel=REL, abs=0)
            assert design["sos"] == pytest.approx(list(ctrl._core_sos.ravel()), rel=REL, abs=1e-300)

    assert console_errors(browser) == []
    shot = screenshot(browser, tmp_path / "page.png")
    assert png_is_not_blank(shot)
    for plot in ("plot-error", "plot-force"):
        element = browser.find_element("id", plot)
        path = tmp_path / f"{plot}.png"
        element.screenshot(str(path))
        assert png_is_not_blank(path, min_std=0.02), plot


BAD = {  # field -> (typed, words the message must hold)
    "distance": ("0", "setpoint.distance = 0.0 is out of range"),
    "v_max": ("-1", "setpoint.v_max = -1.0 is out of range: must be finite and > 0 [m/s]"),
    "a_max": ("abc", "setpoint.a_max = 'abc' is not a number"),
    "j_max": ("", "setpoint.j_max is empty"),
    "d_max": ("-5", "setpoint.d_max = -5.0 is out of range"),
    "crossover_hz": ("150", "gives an unstable closed loop"),
    "max_sensitivity_db": ("0", "feedback.max_sensitivity_db = 0.0 is out of range"),
    "ff_mass": ("-2", "feedforward.mass = -2.0 is out of range: must be finite and >= 0 [kg]"),
    "ff_snap_gain": ("inf", "feedforward.snap_gain = inf is out of range: must be finite"),
    "mass_error": ("-100", "mass error = -100.0 % is out of range"),
    "freq_scale": ("0", "machine.freq_scale = 0.0 is out of range"),
    "damping_scale": ("60", "machine.damping_scale = 60.0 is out of range: the model's largest damping"),
    "noise_nm": ("-1", "simulation.noise_std = -1.0 is out of range"),
    "coulomb": ("-1", "machine.coulomb = -1.0 is out of range: must be finite and >= 0 [N]"),
    "viscous": ("x", "machine.viscous = 'x' is not a number"),
    "ff_viscous": ("inf", "feedforward.viscous = inf is out of range: must be finite"),
    "ff_coulomb": ("", "feedforward.coulomb is empty"),
    "ff_jerk_gain": ("nan", "feedforward.jerk_gain = nan is out of range: must be finite"),
    "ff_offset": ("-inf", "feedforward.offset = -inf is out of range: must be finite"),
}


def test_bad_input_round_trip_and_stability(browser, page, tmp_path):
    """Bad input in each field: its message beside it, the last good numbers kept, nothing on
    the console. The copied axis file reproduces the page's peak error under snapff simulate.
    The page's stability verdict and margins are Python's (the same design library) over a sweep."""
    assert set(BAD) == set(FIELDS)
    _open(browser, page)
    good = browser.execute_script(_READ)
    for field, (text, words) in BAD.items():
        before = browser.execute_script(f"return document.getElementById('{field}').value")
        browser.execute_script(_SET, {field: text}, None)
        got = browser.execute_script(_READ)
        assert list(got["msgs"]) == [field], (field, got["msgs"])
        assert words in got["msgs"][field], (field, got["msgs"][field])
        assert got["internal"] == ""
        assert (got["peak"], got["rows"]) == (good["peak"], good["rows"]), field  # the last good result stays
        assert browser.execute_script("return document.body.classList.contains('stale')")
        browser.execute_script(_SET, {field: before}, None)
        assert browser.execute_script(_READ)["msgs"] == {}
    # sensitivity above the axis file's 6 dB: refused with Python's message
    browser.execute_script(_SET, {"crossover_hz": "90"}, None)
    msg = browser.execute_script(_READ)["msgs"]["crossover_hz"]
    assert "sensitivity peak 6.00 dB" in msg and "exceeds max_sensitivity_db = 6 dB" in msg
    browser.execute_script(_SET, {"crossover_hz": "80"}, None)
    assert console_errors(browser) == []

    # the axis file round trip, on a machine unlike the model
    settings = {"mass_error": "-4", "freq_scale": "0.9", "damping_scale": "1.5", "crossover_hz": "70",
                "ff_snap_gain": "-5.1e-7", "d_max": "2e6"}
    for kind in KINDS:
        browser.execute_script(_SET, settings, kind)
        browser.find_element("id", "copy-toml").click()
        text = browser.execute_script("return document.getElementById('toml-text').value")
        shown = _value(browser.execute_script(_READ)["peak"])
        axis = tmp_path / f"copied_{kind}.toml"
        axis.write_text(text, encoding="utf-8")
        assert load_axis(axis).feedforward.kind == kind
        out = subprocess.run([sys.executable, "-m", "snapff.cli", "simulate", str(axis), "--json"],
                             capture_output=True, text=True, check=True)
        peak = json.loads(out.stdout)["peak_servo_error_during_motion"]
        assert shown == pytest.approx(peak, rel=REL, abs=0), kind
        browser.find_element("id", "toml-close").click()

    # stability and the sensitivity peak of the model's loop over a sweep of crossovers
    base = reference_axis()
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", snapff.SnapffWarning)
        for fc in (20, 45, 80, 100, 120, 135, 150, 250, 400, 600, 900):
            got = browser.execute_script("return window.snapffPage.designStage(arguments[0])", fc)
            try:
                ctrl = snapff.pd_lowpass(base.plant, fc, base.ts, lowpass_hz=base.feedback.lowpass_hz)
                assert got["stage"] == 0, fc
                assert got["sensDb"] == pytest.approx(ctrl.margins.sensitivity_peak_db, rel=REL, abs=0), fc
                _margins_match(got, ctrl.margins, fc)
            except snapff.StabilityError:
                assert got["stage"] == 7, fc
            except snapff.InputError:  # above Nyquist: refused before the design
                assert got["stage"] != 0, fc
    assert console_errors(browser) == []


def test_cli_page(tmp_path, capsys):
    out = tmp_path / "p"
    assert cli.main(["page", str(reference_axis().path), "--out", str(out)]) == 0
    html = (out / "index.html").read_text(encoding="utf-8")
    assert "uPlot" in html and "MIT License" in html and "xy_table" in html
    assert "http://" not in html.replace("https://github.com/leeoniya/uPlot", "")  # nothing to fetch
    assert "wrote" in capsys.readouterr().out
    # a file where the folder should be, a missing axis, too many modes: exit 2, one line
    (tmp_path / "f").write_text("x")
    for argv, words in ((["page", "--out", str(tmp_path / "f")], "it is a file"),
                        (["page", str(tmp_path / "none.toml"), "--out", str(tmp_path / "q")], "no such file")):
        assert cli.main(argv) == 2
        err = capsys.readouterr().err
        assert words in err and err.count("\n") == 1
    text = reference_axis().path
    body = open(text, encoding="utf-8").read()
    modes = ",\n".join(f"  {{ freq_hz = {600 + 100 * i}.0, damping = 0.02, gain = 1.0 }}" for i in range(9))
    start, stop = body.index("modes = ["), body.index("]", body.index("modes = ["))
    many = tmp_path / "many.toml"
    many.write_text(body[:start] + "modes = [\n" + modes + "\n" + body[stop:], encoding="utf-8")
    assert cli.main(["page", str(many), "--out", str(tmp_path / "m")]) == 2
    assert "plant.modes has 9 modes; the page holds at most 8" in capsys.readouterr().err
    assert not (tmp_path / "m").exists()


def test_cli_page_unavailable(tmp_path, capsys, monkeypatch):
    monkeypatch.setattr(snapff.page, "assets_unavailable", lambda: "built without clang for wasm32")
    assert cli.main(["page", "--out", str(tmp_path / "p")]) == 2
    assert "built without clang for wasm32" in capsys.readouterr().err
    assert not (tmp_path / "p").exists()


def test_machine_section(tmp_path):
    """[machine] and [feedforward] mass: the model designs, the machine is simulated."""
    body = open(reference_axis().path, encoding="utf-8").read()
    path = tmp_path / "m.toml"
    path.write_text(body + "\n[machine]\nmass_scale = 1.05\nfreq_scale = 0.85\ndamping_scale = 2.0\n",
                    encoding="utf-8")
    cfg = load_axis(path)
    assert cfg.machine == MachineSpec(1.05, 0.85, 2.0)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", snapff.SnapffWarning)
        run = cfg.run()
        machine = cfg.plant.scaled(1.05, 0.85, 2.0)
        sig = run.signals
        direct = snapff.simulate(machine, cfg.controller(), sig.reference, sig.force)
    assert (run.result.error == direct.error).all()
    for text, words in (("mass_scale = 0", "machine.mass_scale = 0 is out of range"),
                        ("damping_scale = 50.0", "machine.damping_scale = 50.0 is out of range"),
                        ("speed = 1", "machine.speed: unknown key")):
        path.write_text(body + f"\n[machine]\n{text}\n", encoding="utf-8")
        with pytest.raises(snapff.ConfigError, match=words.replace(".", r"\.")):
            load_axis(path)
    path.write_text(body.replace('snap_source = "difference"', 'snap_source = "difference"\nmass = 9.5'),
                    encoding="utf-8")
    cfg = load_axis(path)
    assert cfg.feedforward.mass == 9.5
    assert math.isclose(cfg.run("acceleration").signals.force.max(), 9.5 * 10.0, rel_tol=1e-12)


def test_page_with_a_measurement_delay_reports_the_tracking_error(browser, tmp_path):
    """With delay = 1 in the axis file the page's errors are r[k + 1] - y[k], as Python's."""
    text = open("examples/xy_table.toml").read().replace("delay = 0 ", "delay = 1 ").replace(
        "max_sensitivity_db = 6.0", "max_sensitivity_db = 8.0")
    axis = tmp_path / "delay1.toml"
    axis.write_text(text)
    assert cli.main(["page", str(axis), "--out", str(tmp_path / "page")]) == 0
    _open(browser, tmp_path / "page" / "index.html")
    got = browser.execute_script(_READ)
    cfg = load_axis(axis)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", snapff.SnapffWarning)
        for i, k in enumerate(KINDS):
            s = cfg.run(k).summary()
            peak, open_loop, settling, force = map(_value, got["rows"][i])
            _close(peak, s.peak_servo_error_during_motion, (k, "peak"))
            _close(open_loop, s.peak_open_loop_error_during_motion, (k, "open loop"))
            _close(settling, s.settling_time, (k, "settling"))
    assert 150e-9 < _value(got["rows"][1][0]) < 400e-9      # not the 125 um of the delayed reference


@pytest.mark.parametrize("values, field", [
    ({"ff_mass": "1e308"}, "ff_mass"),
    ({"ff_snap_gain": "1e308"}, "ff_snap_gain"),
    ({"ff_snap_gain": "-1e308"}, "ff_snap_gain"),
    ({"freq_scale": "1e-300"}, "freq_scale"),
    ({"freq_scale": "1e-160"}, "freq_scale"),
])
def test_the_page_never_shows_nan_or_infinity(browser, page, values, field):
    """Absurd but finite settings: refused beside their field, the last good numbers kept,
    never NaN, Infinity or a fresh-looking 'updated' result of them."""
    _open(browser, page)
    good = browser.execute_script(_READ)
    browser.execute_script(_SET, values, None)
    got = browser.execute_script(_READ)
    assert list(got["msgs"]) == [field], got["msgs"]
    assert "out of range" in got["msgs"][field]
    assert (got["peak"], got["rows"]) == (good["peak"], good["rows"])
    assert browser.execute_script("return document.body.classList.contains('stale')")
    status = browser.execute_script("return document.getElementById('status').textContent")
    assert status.startswith("input refused")
    shown = browser.execute_script("return document.querySelector('main, body').innerText")
    assert "NaN" not in shown and "Infinity" not in shown
    assert console_errors(browser) == []


def test_page_pole_on_clustered_modes_is_numpys(browser, tmp_path):
    """Three modes 0.2 Hz apart at zeta = 0.002: the page's largest closed-loop pole (the core's
    eigenvalues, design.h) is numpy's eigenvalue of the loop's state matrix to 1e-9, and
    Python's to 1e-12 (the same code)."""
    from conftest import CLUSTERED_MODES, closed_loop_matrix

    body = open(reference_axis().path, encoding="utf-8").read()
    modes = ",\n".join(f"  {{ freq_hz = {f!r}, damping = {z!r}, gain = {k!r} }}" for f, z, k in CLUSTERED_MODES)
    start, stop = body.index("modes = ["), body.index("]", body.index("modes = ["))
    axis = tmp_path / "clustered.toml"
    axis.write_text(body[:start] + "modes = [\n" + modes + "\n" + body[stop:], encoding="utf-8")
    assert cli.main(["page", str(axis), "--out", str(tmp_path / "p")]) == 0
    _open(browser, tmp_path / "p" / "index.html")
    cfg = load_axis(axis)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", snapff.SnapffWarning)
        for fc in (10.0, 20.0):
            got = browser.execute_script("return window.snapffPage.designStage(arguments[0])", fc)
            ctrl = snapff.pd_lowpass(cfg.plant, fc, cfg.ts, lowpass_hz=cfg.feedback.lowpass_hz,
                                     delay=cfg.simulation.delay)
            a = closed_loop_matrix(ctrl, cfg.plant.discretize(cfg.ts), cfg.simulation.delay)
            want = float(np.max(np.abs(np.linalg.eigvals(a))))
            assert got["stage"] == 0, fc
            assert abs(got["modelRho"] - want) < 1e-9, (fc, got["modelRho"], want)
            assert got["modelRho"] == pytest.approx(ctrl.margins.spectral_radius, rel=REL, abs=0), fc
    assert console_errors(browser) == []


def test_page_refuses_with_pythons_words(browser, page):
    """The page checks a field against the range load_axis checks (snapff.config.RULES) and
    refuses with the same template (snapff.messages): its message is Python's, word for word."""
    base = reference_axis()
    sp, ff, mc = base.setpoint, base.feedforward, base.machine

    def python_message(make):
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", snapff.SnapffWarning)
            with pytest.raises(snapff.SnapffError) as exc:
                make()
        return str(exc.value)

    cases = {
        ("distance", "0"): lambda: dataclasses.replace(sp, distance=0.0),
        ("v_max", "-1"): lambda: dataclasses.replace(sp, v_max=-1.0),
        ("d_max", "nan"): lambda: dataclasses.replace(sp, d_max=math.nan),
        ("max_sensitivity_db", "0"): lambda: dataclasses.replace(base.feedback, max_sensitivity_db=0.0),
        ("ff_mass", "-2"): lambda: dataclasses.replace(ff, mass=-2.0),
        ("ff_snap_gain", "-inf"): lambda: dataclasses.replace(ff, snap_gain=-math.inf),
        ("freq_scale", "0"): lambda: dataclasses.replace(mc, freq_scale=0.0),
        ("damping_scale", "60"): lambda: MachineSpec(1.0, 1.0, 60.0).plant(base.plant),
        ("crossover_hz", "150"): lambda: snapff.pd_lowpass(base.plant, 150.0, base.ts,
                                                           lowpass_hz=base.feedback.lowpass_hz,
                                                           delay=base.simulation.delay),
        ("crossover_hz", "90"): lambda: snapff.pd_lowpass(base.plant, 90.0, base.ts,
                                                          lowpass_hz=base.feedback.lowpass_hz,
                                                          delay=base.simulation.delay,
                                                          max_sensitivity_db=base.feedback.max_sensitivity_db),
    }
    _open(browser, page)
    for (field, typed), make in cases.items():
        before = browser.execute_script(f"return document.getElementById('{field}').value")
        browser.execute_script(_SET, {field: typed}, None)
        got = browser.execute_script(_READ)["msgs"]
        assert got == {field: python_message(make)}, (field, typed)
        browser.execute_script(_SET, {field: before}, None)
    # above Nyquist: pd_lowpass names its argument, the page the axis file's key
    browser.execute_script(_SET, {"crossover_hz": "2500"}, None)
    want = python_message(lambda: snapff.pd_lowpass(base.plant, 2500.0, base.ts))
    assert browser.execute_script(_READ)["msgs"] == {"crossover_hz": "feedback." + want}
    assert console_errors(browser) == []


def test_page_formats_numbers_as_python():
    """page.js's pyG is Python's format(x, '.{p}g') (node runs the page's own function)."""
    import shutil
    node = shutil.which("node")
    if node is None:
        pytest.skip("no node to run page.js's formatter")
    src = (snapff.page._web() / "page.js").read_text(encoding="utf-8")
    start = src.index("  function pyG(x, p) {")
    stop = src.index("\n  }\n", start) + 4
    values = [0.0, -0.0, 1.0, 2000.0, 1e6, 123456.0, 1234567.0, 0.0001, 0.00012345678, 1e-5, -3.5e-7,
              9.9999995, 999999.5, 1e21, 5e-324, 1.7976931348623157e308, math.inf, -math.inf, math.nan, 80.00000000000003]
    precisions = [1, 3, 6, 10, 17]
    xs = ", ".join(_js_number(v) for v in values)
    script = src[start:stop] + f"\nconsole.log(JSON.stringify({precisions}.flatMap((p) => [{xs}].map((x) => pyG(x, p)))));"
    out = subprocess.run([node, "-e", script], capture_output=True, text=True, check=True).stdout
    assert json.loads(out) == [format(v, f".{p}g") for p in precisions for v in values]


def _js_number(v):
    if math.isnan(v):
        return "NaN"
    if math.isinf(v):
        return "Infinity" if v > 0 else "-Infinity"
    return "-0" if v == 0 and math.copysign(1, v) < 0 else repr(v)


# ---- the stop / retarget control (issue 21) ----------------------------------------------------

_SWITCH = """
  const [kind, ms, target] = arguments;   // one update: the select's change reads the fields
  if (ms !== null) document.getElementById('switch_ms').value = ms;
  if (target !== null) document.getElementById('switch_target').value = target;
  const s = document.getElementById('switch');
  s.value = kind;
  s.dispatchEvent(new Event('change', {bubbles: true}));
  const info = document.getElementById('switch-info');
  return Object.assign({text: info.textContent}, info.dataset);
"""
_SIGNALS = "return window.snapffPage.signals()"

# red pixels (the switch marker's #b3261e) in each plot's canvas, per column: where the marker is drawn
_MARKER_COLUMNS = """
  return Array.from(document.querySelectorAll('.plot canvas'), (c) => {
    const g = c.getContext('2d'), d = g.getImageData(0, 0, c.width, c.height).data, cols = new Set();
    for (let i = 0; i < d.length; i += 4)
      if (Math.abs(d[i] - 179) < 12 && Math.abs(d[i + 1] - 38) < 12 && Math.abs(d[i + 2] - 30) < 12)
        cols.add((i / 4) % c.width);
    return cols.size;
  });
"""


def _switched_in_python(cfg, kind, switch, k, target):
    """What the page simulates for a stop or retarget at sample k of the axis file's move, built
    in Python: the move's samples up to k, then snapff.stop / snapff.plan_from from
    Profile.state(k) with the move's bounds, one record through the Fig. 8 filter
    (SnapFeedforward) and snapff.simulate on the machine."""
    sp, sim = cfg.setpoint, cfg.simulation
    prof = sp.profile(cfg.ts)
    bounds = (sp.v_max, sp.a_max, sp.j_max, sp.d_max)
    start = prof.state(k)
    new = (snapff.stop(start, *bounds, ts=cfg.ts) if switch == "stop"
           else snapff.plan_from(start, target, *bounds, ts=cfg.ts))
    motion = k + new.total_samples
    pre = sp.pre_samples
    n = pre + max(motion, prof.total_samples) + 1 + sp.post_samples
    a = prof.sample(pre=pre)
    b = new.sample(post=n - (pre + k) - new.total_samples - 1)
    acc, snap, pos = (np.concatenate([getattr(a, q)[:pre + k], getattr(b, q)]) for q in
                      ("acceleration", "snap", "position"))
    m, delta = cfg.feedforward_gains()
    src = cfg.feedforward.snap_source if kind == "snap" else "exact"
    ff = snapff.SnapFeedforward(m if kind != "none" else 0.0, delta if kind == "snap" else 0.0, cfg.ts,
                                snap_source=src, measurement_delay=sim.delay)
    force, ref, _ = ff.process(acc, snap if src == "exact" else None)
    res = snapff.simulate(cfg.machine.plant(cfg.plant), cfg.controller(), ref, force, **sim.options(),
                          friction=cfg.machine.friction())
    move = slice(pre + ff.lag, pre + ff.lag + motion)
    return dict(start=start, plan=new, motion=motion, n=n, position=pos, error=res.error,
                summary=res.summary(move, band=10e-9, advance=sim.delay))


def test_page_stop_and_retarget_are_pythons(browser, page, tmp_path):
    """The page's stop and retarget: the state at the switch, the new plan's samples and rest,
    the setpoint through the switch and every kind's servo error and peaks are what Python's
    snapff.stop / snapff.plan_from and snapff.simulate give for the same state (the same core:
    1e-12 relative; the setpoint and the errors sample by sample to 1e-12 of the move's
    distance, the scale their rounding has). A stop comes to rest before the move would, a
    retarget at its target, and a dashed marker is drawn at the switch on every plot. The table's
    numbers are also those of AxisConfig.run(profile=Profile.stop_at / retarget), the run of
    snapff simulate --stop / --retarget. At 4th order (the axis file's) and 3rd (no snap
    bound). Measured: equal to the bit."""
    _open(browser, page)
    for d_max in ("1e6", ""):
        _check_switches(browser, d_max)
    shot = screenshot(browser, tmp_path / "switch.png")   # the last: a stop at 180 ms, 3rd order
    assert png_is_not_blank(shot)
    # the copied axis file runs the move to its end, and names the option that switches as the page does
    browser.execute_script(_SWITCH, "retarget", "108.5", "0.02")
    browser.find_element("id", "copy-toml").click()
    text = browser.execute_script("return document.getElementById('toml-text').value")
    assert "`snapff simulate FILE --retarget 0.1085:0.02` switches at the same sample" in text
    assert console_errors(browser) == []


def _check_switches(browser, d_max):
    browser.execute_script(_SET, {"d_max": d_max}, None)
    base = reference_axis()
    cfg = dataclasses.replace(base, setpoint=dataclasses.replace(base.setpoint, d_max=float(d_max) if d_max else None))
    ts, dist = cfg.ts, cfg.setpoint.distance
    prof = cfg.setpoint.profile(ts)
    bounds = (cfg.setpoint.v_max, cfg.setpoint.a_max, cfg.setpoint.j_max, cfg.setpoint.d_max)
    total = prof.total_samples
    plain = {"text": browser.execute_script(_SWITCH, "none", None, None)["text"],
             "shown": browser.execute_script(_SIGNALS)}
    assert browser.execute_script(_MARKER_COLUMNS) == [0, 0, 0]     # no switch: no marker
    assert plain["text"].startswith(f"The move runs to its end: {total} samples")
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", snapff.SnapffWarning)
        # mid-cruise, in the acceleration, and in the deceleration, where the fastest stop is the
        # move's own rest (the same samples: own_rest)
        for switch, ms, target, own_rest in (("stop", "108.5", None, False), ("retarget", "108.5", "0.02", False),
                                             ("retarget", "40", "-0.01", False), ("stop", "60", None, False),
                                             ("stop", "180", None, True)):
            got = browser.execute_script(_SWITCH, switch, ms, target)
            shown = browser.execute_script(_SIGNALS)
            assert _read_messages(browser) == {}, (switch, ms)
            k = round(float(ms) * 1e-3 / ts)
            want = _switched_in_python(cfg, "snap", switch, k, None if target is None else float(target))
            case = (d_max, switch, ms, target)
            assert int(got["sample"]) == k and shown["switch"]["sample"] == k, case
            assert json.loads(got["start"]) == pytest.approx(list(want["start"]), rel=REL, abs=0), case
            assert int(got["samples"]) == want["plan"].total_samples, case
            assert float(got["target"]) == pytest.approx(want["plan"].target, rel=REL, abs=0), case
            assert int(got["motion"]) == shown["motionSamples"] == want["motion"], case
            assert int(browser.execute_script(_READ)["samples"]) == want["motion"], case
            # the setpoint through the switch, sample by sample; it differs from the move's after it
            pos = np.array(shown["setpoint"])
            assert pos.shape == (want["n"],), case
            np.testing.assert_allclose(pos, want["position"], rtol=0, atol=REL * abs(dist), err_msg=str(case))
            pre = shown["pre"]
            before = np.array(plain["shown"]["setpoint"])[:pre + k]
            assert (pos[:pre + k] == before).all(), case
            after = np.abs(pos[pre + k:pre + total] - np.array(plain["shown"]["setpoint"])[pre + k:pre + total]).max()
            assert (after < REL * dist) if own_rest else (after > 1e-4), case
            # at rest where the new plan ends: a stop before the move would, a retarget at its target
            rest = pos[pre + want["motion"]:]
            assert (rest == rest[0]).all(), case
            if switch == "stop":
                assert want["motion"] == total if own_rest else want["motion"] < total, case
                assert rest[0] == pytest.approx(want["plan"].target, rel=REL, abs=0), case
            else:
                assert rest[0] == pytest.approx(float(target), rel=0, abs=REL * abs(dist)), case
            # every kind's servo error through the switch, and the table's numbers
            rows = browser.execute_script(_READ)["rows"]
            for i, kind in enumerate(KINDS):
                w = want if kind == "snap" else _switched_in_python(
                    cfg, kind, switch, k, None if target is None else float(target))
                np.testing.assert_allclose(np.array(shown["error"][i]), w["error"], rtol=0, atol=REL * abs(dist),
                                           err_msg=str((case, kind)))
                peak, open_loop, settling, force = map(_value, rows[i])
                s = w["summary"]
                _close(peak, s.peak_servo_error_during_motion, (case, kind, "peak"))
                _close(open_loop, s.peak_open_loop_error_during_motion, (case, kind, "open loop"))
                _close(settling, s.settling_time, (case, kind, "settling"))
                _close(force, s.peak_force, (case, kind, "force"))
            # and what snapff simulate --stop / --retarget runs (the snap kind): the same numbers
            api = cfg.run("snap", profile=prof.stop_at(k, *bounds) if switch == "stop"
                          else prof.retarget(k, float(target), *bounds)).summary()
            peak, _, settling, _ = map(_value, rows[KINDS.index("snap")])
            _close(peak, api.peak_servo_error_during_motion, (case, "peak, AxisConfig.run"))
            _close(settling, api.settling_time, (case, "settling, AxisConfig.run"))
            # the marker: a dashed red line in each of the three plots
            assert all(n > 0 for n in browser.execute_script(_MARKER_COLUMNS)), case


def _read_messages(browser):
    return browser.execute_script(_READ)["msgs"]


def test_page_refuses_a_bad_stop_or_retarget(browser, page):
    """A switch time or target out of range, or one the planner refuses: a message beside its
    field naming it and its allowed range (or the core's refusal), the last good result kept."""
    _open(browser, page)
    browser.execute_script(_SWITCH, "retarget", "108.5", "0.02")
    good = browser.execute_script(_READ)
    assert good["msgs"] == {}
    cases = [
        ("retarget", {"switch_ms": "-1"}, "switch_ms",
         "retarget at = -1.0 is out of range: must be finite and >= 0.125 and < 216.875 [ms] (the time is rounded "
         "to the nearest sample of 0.25 ms; the switch is one inside the move, 1 .. 867)"),
        ("stop", {"switch_ms": "0.1"}, "switch_ms", "stop at = 0.1 is out of range: must be finite and >= 0.125"),
        ("stop", {"switch_ms": "216.9"}, "switch_ms", "stop at = 216.9 is out of range"),
        ("stop", {"switch_ms": "abc"}, "switch_ms", "stop at = 'abc' is not a number [ms]"),
        ("stop", {"switch_ms": ""}, "switch_ms", "stop at is empty: a number is needed [ms]"),
        ("stop", {"switch_ms": "300"}, "switch_ms", "stop at = 300.0 is out of range: must be finite and >= 0.125"),
        ("retarget", {"switch_ms": "inf"}, "switch_ms", "retarget at = inf is out of range: must be finite [ms]"),
        ("retarget", {"switch_target": "nan"}, "switch_target", "new target = nan is out of range: must be finite [m]"),
        ("retarget", {"switch_target": "1e12"}, "switch_target",
         "the planner refused the retarget to 1000000000000.0 m at sample 434: invalid argument"),
        ("retarget", {"switch_target": "40"}, "switch_target",
         "the move with the retarget and its rest takes"),
    ]
    for switch, values, field, words in cases:
        browser.execute_script(_SWITCH, switch, values.get("switch_ms"), values.get("switch_target"))
        got = browser.execute_script(_READ)
        assert list(got["msgs"]) == [field], (values, got["msgs"])
        assert words in got["msgs"][field], (values, got["msgs"][field])
        assert (got["samples"], got["peak"], got["rows"]) == (good["samples"], good["peak"], good["rows"]), values
        assert browser.execute_script("return document.body.classList.contains('stale')")
        assert got["internal"] == ""
        browser.execute_script(_SWITCH, "retarget", "108.5", "0.02")
        assert browser.execute_script(_READ)["msgs"] == {}
    # a stop ignores the target field, none both: neither is checked
    browser.execute_script(_SWITCH, "stop", None, "nan")
    assert _read_messages(browser) == {}
    browser.execute_script(_SWITCH, "none", "x", None)
    assert _read_messages(browser) == {}
    # typing in a field re-runs the page: the message comes and goes with the text
    browser.execute_script(_SWITCH, "stop", "108.5", None)
    browser.execute_script(_SET, {"switch_ms": "-5"}, None)
    assert list(_read_messages(browser)) == ["switch_ms"]
    browser.execute_script(_SET, {"switch_ms": "108.5"}, None)
    assert _read_messages(browser) == {}
    assert console_errors(browser) == []
