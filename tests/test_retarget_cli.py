"""snapff simulate AXIS --retarget T:POSITION / --stop T: the servo error through the switch."""

import json
from pathlib import Path

import numpy as np
import pytest

from snapff.cli import main

ROOT = Path(__file__).resolve().parents[1]
AXIS = str(ROOT / "examples" / "xy_table.toml")
TS = 0.25e-3


def _json(capsys, *options):
    assert main(["simulate", AXIS, "--json", *options]) == 0
    return json.loads(capsys.readouterr().out)


def test_retarget_mid_cruise_json(capsys):
    plain = _json(capsys)
    out = _json(capsys, "--retarget", "0.1085:0.12")
    sw = out["switch"]
    assert sw["kind"] == "retarget" and sw["sample"] == 434 and sw["time"] == 434 * TS
    assert sw["requested_time"] == 0.1085 and sw["target"] == 0.12 and sw["running_move_samples"] == 868
    assert out["move_samples"] == 1188 and out["move_time"] == pytest.approx(1188 * TS, rel=1e-15)
    assert out["samples"] == 200 + 1188 + 1 + 2000       # the file's rest before and after
    # before the switch the run is the plain one's; the whole move's peak is the larger of the two
    assert sw["peak_servo_error_during_motion_before"] == plain["peak_servo_error_during_motion"]
    assert out["peak_servo_error_during_motion"] == max(sw["peak_servo_error_during_motion_before"],
                                                        sw["peak_servo_error_during_motion_after"])
    assert out["peak_servo_error_during_motion"] <= 1.5 * plain["peak_servo_error_during_motion"]
    assert "switch" not in plain and out["settling_time_after_acceleration"] is None


def test_stop_text(capsys):
    assert main(["simulate", AXIS, "--stop", "0.1085"]) == 0
    text = capsys.readouterr().out
    assert "order-4 move of 662 samples (165.50 ms)" in text
    assert ("stop (at rest at 0.05425 m) at 108.50 ms (sample 434): the move of 868 samples (217.00 ms) to 0.08 m "
            "becomes 662 samples (165.50 ms)") in text
    assert "before the switch 16.9 nm, from it on 16.9 nm" in text


@pytest.mark.parametrize("t, k", [("0.10862", 434), ("0.10863", 435), ("0.000125", 1), ("0.21687", 867)])
def test_t_is_rounded_to_the_nearest_sample(capsys, t, k):
    out = _json(capsys, "--stop", t)
    assert out["switch"]["sample"] == k and out["switch"]["time"] == k * TS


def test_plot_and_csv_through_the_switch(tmp_path, capsys):
    csv, png = tmp_path / "rt.csv", tmp_path / "rt.png"
    assert main(["simulate", AXIS, "--retarget", "0.15:0.03", "--csv", str(csv), "--plot", str(png)]) == 0
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    data = np.loadtxt(csv, delimiter=",", skiprows=1)
    t, ref = data[:, 0], data[:, 1]
    k = 600                                            # 0.15 s
    assert ref[-1] == pytest.approx(0.03, abs=1e-15)
    assert np.max(ref) > 0.06 and ref[200 + k] > ref[200 + k - 1]    # moving on at the switch, then back
    assert t[1] - t[0] == pytest.approx(TS, rel=1e-12)


@pytest.mark.parametrize("options, needle", [
    (["--retarget", "0.3:0.05"], "--retarget 0.3:0.05: T = 0.3 s is outside the move: it must round to one of its "
                                 "samples 1 .. 867, T from 0.000125 to below 0.216875 s"),
    (["--retarget", "0:0.05"], "--retarget 0:0.05: T = 0.0 s is outside the move"),
    (["--stop=-0.01"], "--stop -0.01: T = -0.01 s is outside the move"),
    (["--stop", "0.216875"], "--stop 0.216875: T = 0.216875 s is outside the move"),
    (["--stop", "1e308"], "--stop 1e308: T = 1e+308 s is outside the move"),
    (["--stop", "inf"], "--stop inf: T = 'inf' is not a finite number [s]"),
    (["--stop", "soon"], "--stop soon: T = 'soon' is not a finite number [s]"),
    (["--retarget", "0.1"], "--retarget 0.1: give T:POSITION, the time [s] from the start of the move and the new "
                            "target position [m]"),
    (["--retarget", "0.1:0.2:0.3"], "--retarget 0.1:0.2:0.3: give T:POSITION"),
    (["--retarget", "0.1:"], "--retarget 0.1:: POSITION = '' is not a finite number [m]"),
    (["--retarget", "x:0.05"], "--retarget x:0.05: T = 'x' is not a finite number [s]"),
    (["--retarget", "0.1:nan"], "--retarget 0.1:nan: POSITION = 'nan' is not a finite number [m]"),
    (["--retarget", "0.1:1e20"], "--retarget 0.1:1e20: move too long"),          # the planner's refusal
    (["--stop", "0.1", "--retarget", "0.1:0.05"], "argument --retarget: not allowed with argument --stop"),
])
def test_bad_values_exit_2_with_one_line(tmp_path, capsys, options, needle):
    csv, png = tmp_path / "never.csv", tmp_path / "never.png"
    assert main(["simulate", AXIS, *options, "--csv", str(csv), "--plot", str(png)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith("snapff simulate: error: ") and needle in err[0], err
    assert not csv.exists() and not png.exists()
