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
    assert cfg.feedback["crossover_hz"] == 80.0
    assert cfg.setpoint["distance"] == 0.08


def _write(tmp_path, text):
    p = tmp_path / "axis.toml"
    p.write_text(AXIS.read_text().replace(*text) if isinstance(text, tuple) else text)
    return p


@pytest.mark.parametrize("change, needle", [
    (("mass = 10.0", "mas = 10.0"), "plant.mas: unknown key"),
    (("mass = 10.0", "mass = -10.0"), "plant.mass = -10.0 is out of range"),
    (("damping = 0.02, gain = -1.0", "damping = 1.5, gain = -1.0"), r"plant.modes\[1\].damping = 1.5"),
    (("freq_hz = 600.0", "freq_hz = 0.0"), r"plant.modes\[0\].freq_hz = 0.0"),
    (("ts = 0.00025", "ts = -0.00025"), "ts = -0.00025 is out of range"),
    (("[feedforward]", "[feedforwrd]"), "unknown section"),
    (('kind = "acceleration"', 'kind = "magic"'), "feedforward.kind"),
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
    # acceleration feedforward on the reference axis: eq. 6 predicts 535 nm open loop
    assert 5.2e-7 < out["peak_open_loop_error_during_motion"] < 5.8e-7
    assert 0 < out["peak_servo_error_during_motion"] < out["peak_open_loop_error_during_motion"]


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
