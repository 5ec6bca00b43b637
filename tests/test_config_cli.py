import json
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

import snapff
from snapff.cli import main
from snapff.config import load_axis

ROOT = Path(__file__).resolve().parents[1]
AXIS = ROOT / "examples" / "xy_table.toml"


def test_reference_axis_file_is_the_design_axis():
    cfg = load_axis(AXIS)
    assert cfg.plant.mass == 10.0
    assert [(m.freq_hz, m.damping, m.gain) for m in cfg.plant.modes] == [
        (600.0, 0.02, 1.0), (1100.0, 0.02, -1.0), (2500.0, 0.02, 1.0)]
    assert cfg.ts == 0.25e-3
    assert cfg.feedback.crossover_hz == 80.0
    assert cfg.setpoint.distance == 0.08


def _write(tmp_path, text):
    p = tmp_path / "axis.toml"
    p.write_text(AXIS.read_text().replace(*text) if isinstance(text, tuple) else text)
    return p


@pytest.mark.parametrize("change, needle", [
    (("mass = 10.0", "mas = 10.0"), "plant.mas: unknown key"),
    (('snap_source = "difference"', 'snap_source = "guess"'), "feedforward.snap_source"),
    (("mass = 10.0", "mass = -10.0"), "plant.mass = -10.0 is out of range"),
    (("damping = 0.02, gain = -1.0", "damping = 1.5, gain = -1.0"), r"plant.modes\[1\].damping = 1.5"),
    (("freq_hz = 600.0", "freq_hz = 0.0"), r"plant.modes\[0\].freq_hz = 0.0"),
    (("ts = 0.00025", "ts = -0.00025"), "ts = -0.00025 is out of range"),
    (("[feedforward]", "[feedforwrd]"), "unknown section"),
    (('kind = "snap"', 'kind = "magic"'), "feedforward.kind"),
    (("crossover_hz = 80.0", "crossover_hz = nan"), "feedback.crossover_hz = nan"),
    (("delay = 0", "delay = 0.5"), "simulation.delay"),
])
def test_config_errors_name_the_key(tmp_path, change, needle):
    with pytest.raises(snapff.ConfigError, match=needle):
        load_axis(_write(tmp_path, change))


def test_cli_simulate_json(capsys):
    assert main(["simulate", str(AXIS), "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["controller"]["sensitivity_peak_db"] <= 6.0
    assert out["controller"]["crossover_hz"] == pytest.approx(80.0, rel=1e-9)
    # the bundled axis runs snap feedforward: ~17 nm where acceleration feedforward leaves 536 nm
    assert out["feedforward"] == "snap" and out["profile_order"] == 4 and out["move_samples"] == 868
    assert 10e-9 < out["peak_open_loop_error_during_motion"] < 20e-9
    assert 0 < out["peak_servo_error_during_motion"] < 20e-9


def test_cli_csv_has_units_and_plot_is_png(tmp_path, capsys):
    csv, png = tmp_path / "sim.csv", tmp_path / "sim.png"
    assert main(["simulate", str(AXIS), "--csv", str(csv), "--plot", str(png)]) == 0
    header = csv.read_text().splitlines()[0]
    assert header.startswith("t [s],reference [m],feedforward [N],error [m]")
    data = np.loadtxt(csv, delimiter=",", skiprows=1)
    assert data.shape[1] == 8 and data.shape[0] > 1000
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert csv.stat().st_mode & 0o044  # readable by others, like any file the user writes


def test_cli_bad_input_exit_2_one_line(tmp_path):
    bad = _write(tmp_path, ("mass = 10.0", "mass = -1.0"))
    out_csv = tmp_path / "never.csv"
    proc = subprocess.run([sys.executable, "-m", "snapff.cli", "simulate", str(bad), "--csv", str(out_csv)],
                          capture_output=True, text=True, env={**os.environ, "PYTHONWARNINGS": "ignore"})
    assert proc.returncode == 2
    lines = proc.stderr.strip().splitlines()
    assert len(lines) == 1 and "plant.mass = -1.0" in lines[0] and "Traceback" not in proc.stderr
    assert not out_csv.exists()
    assert not list(tmp_path.glob(".never*"))


def test_cli_usage_errors_exit_2(capsys):
    assert main(["simulate"]) == 2
    assert main(["frobnicate"]) == 2
    assert main(["simulate", "/no/such/file.toml"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert all(line.startswith("snapff") for line in err) and len(err) == 3


def test_cli_design_json(capsys):
    assert main(["design", str(AXIS), "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    for key in ("mass", "snap_gain", "open_loop_peak_error_predicted", "crossover_hz", "sensitivity_peak_db",
                "phase_margin_deg", "gain_margin_db", "delays_samples", "sign_convention"):
        assert key in out
    assert out["mass"] == 10.0
    assert out["snap_gain"] == pytest.approx(-5.348e-7, rel=1e-3)
    assert out["open_loop_peak_error_predicted"] == pytest.approx(535e-9, rel=1e-3)
    assert out["delays_samples"] == {"snap_path": 0, "acceleration_path": 1, "position_path": 1, "measurement": 0}
    assert "non-negative" in out["sign_convention"]


def test_cli_frf_fit_json_on_the_bundled_measurement(capsys):
    frf = ROOT / "examples" / "xy_table_frf.csv"
    assert main(["frf-fit", str(frf), "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["snap_gain"] == pytest.approx(-5.348e-7, rel=0.02)
    assert out["mass"] == pytest.approx(10.0, rel=0.01)
    assert out["band_hz"] == [1.0, 2000.0] and out["snap_gain_std"] > 0
    assert main(["frf-fit", str(frf), "--band", "1", "80", "--method", "lowfreq", "--json"]) == 0
    low = json.loads(capsys.readouterr().out)
    assert low["band_hz"] == [1.0, 80.0] and any("too narrow or too noisy" in n for n in low["notes"])


def test_cli_frf_fit_bad_file_exit_2(tmp_path, capsys):
    bad = tmp_path / "bad.csv"
    bad.write_text("freq [Hz],real [m/N],imag [m/N]\n" + "\n".join(f"{i},1,{'x' if i == 3 else 0}" for i in range(1, 12)))
    assert main(["frf-fit", str(bad)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "line 4" in err[0]


@pytest.mark.parametrize("kind", ["none", "acceleration", "snap", "trunc", "zpetc"])
def test_cli_simulate_every_feedforward_kind(tmp_path, capsys, kind):
    cfg = _write(tmp_path, ('kind = "snap"', f'kind = "{kind}"'))
    assert main(["simulate", str(cfg), "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["feedforward"] == kind
    if kind == "snap":
        assert out["peak_open_loop_error_during_motion"] < 20e-9
    if kind == "acceleration":  # eq. 6 predicts 535 nm
        assert 5.2e-7 < out["peak_open_loop_error_during_motion"] < 5.5e-7


def test_sections_own_their_defaults_and_name_their_section():
    sp = snapff.config.SetpointSpec(0.08, 0.5, 10.0, 2000.0)
    assert (sp.d_max, sp.pre_samples, sp.post_samples) == (None, 100, 1000)
    fb = snapff.config.FeedbackSpec(80.0)
    assert (fb.lead_ratio, fb.lowpass_hz, fb.lowpass_damping) == (3.0, None, 0.5)
    assert snapff.config.SimulationSpec().options() == {"delay": 0, "noise_std": 0.0, "seed": None,
                                                       "quantization": None, "force_limit": None}
    with pytest.raises(snapff.InputError, match=r"setpoint\.distance = 0"):
        snapff.config.SetpointSpec(0, 0.5, 10.0, 2000.0)
    with pytest.raises(snapff.InputError, match=r"feedforward\.kind = 'magic' is not one of none, acceleration"):
        snapff.config.FeedforwardSpec(kind="magic")


def test_axis_run_is_what_the_cli_prints(capsys):
    run = load_axis(AXIS).run()
    assert main(["simulate", str(AXIS), "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    for key, value in run.summary().as_dict().items():
        assert out[key] == value
    # the summary is the plain definition over the move's samples
    e, move = run.result.error, run.signals.move
    assert out["peak_servo_error_during_motion"] == float(np.max(np.abs(e[move])))
    # (the core sums the squares in order, numpy pairwise: the last bit may differ)
    assert out["rms_servo_error"] == pytest.approx(float(np.sqrt(np.mean(e ** 2))), rel=1e-14)
    assert run.config.run("acceleration").summary().peak_open_loop_error_during_motion > 500e-9


def test_cli_version(capsys):
    with pytest.raises(SystemExit) as exc:
        main(["--version"])
    assert exc.value.code == 0
    assert capsys.readouterr().out.strip() == f"snapff {snapff.__version__}"
