"""snapff reproduce: the paper's numbers in results.json, real figures, and a self-contained
report.html that Chromium renders offline with every image decoded."""
import json
import subprocess
import sys

import numpy as np
import pytest
from matplotlib.image import imread

from browser import console_errors, images_decoded, open_file, png_is_not_blank, screenshot
from snapff.cli import main
from snapff.paper import FIGURES


@pytest.fixture(scope="module")
def report(tmp_path_factory):
    out = tmp_path_factory.mktemp("report") / "results"
    assert main(["reproduce", "--out", str(out), "--quiet"]) == 0
    return out


def test_results_hold_the_papers_numbers(report):
    r = json.loads((report / "results.json").read_text())
    eq6 = r["eq6"]
    assert eq6["relative_difference"] < 0.01                                   # within 1 % of eq. 6
    assert eq6["predicted_open_loop_error"] == pytest.approx(-534.8e-9, rel=1e-3)
    assert r["feedback"]["sensitivity_peak_db"] == pytest.approx(5.47, abs=0.005)
    assert r["feedback"]["crossover_hz"] == pytest.approx(80.0, rel=1e-6)
    assert r["ratios"]["open_loop_acceleration_over_snap"] >= 30
    assert r["ratios"]["closed_loop_acceleration_over_snap"] >= 12
    v = r["variants"]
    assert v["snap"]["settling_time"] < v["acceleration"]["settling_time"]
    assert r["eq10_snap_gain"] == pytest.approx(-5.348e-7, rel=1e-3)
    # which of the paper's claims hold on the reference axis: a claim that flips fails here
    assert {c["figure"]: c["holds"] for c in r["claims"]} == {
        "eq. 6": True,        # 536.3 nm rounds to the paper's approximately 500 nm
        "eq. 5": False,       # the sign as printed
        "fig2": False,        # 80.00 Hz, but a 5.47 dB peak: not the paper's 6 dB
        "fig5": True,         # 12.9x >= SIGNIFICANT
        "fig6": True,         # 31.9x
        "footnote 1": True,
        "fig7": False,        # -228 dB at 1 Hz with damped modes, not -280 dB
        "fig9": True,
        "tuning": True,
        "identification": True,   # the machine's m and delta within 2 sigma of the measured ones
        "carry": True,            # friction terms within 1.5x of every move's own optimum (measured 1.10x)
    }
    carry = r["carry"]["sets"]
    assert max(m["ratio"] for m in carry["with friction terms"]["moves"]) <= 1.5
    assert min(m["tuned_peak_error"] for m in carry["the paper's two terms"]["moves"]) > 20 * max(
        m["optimum_peak_error"] for m in carry["with friction terms"]["moves"])
    ident = r["identification"]
    assert ident["mass"] == pytest.approx(ident["machine"]["mass"], rel=1e-4)
    assert ident["snap_gain"] == pytest.approx(ident["machine"]["snap_gain"], rel=2e-3)


def test_a_claim_is_judged_by_the_papers_number_as_it_rounds():
    from snapff.paper import PAPER, SIGNIFICANT, _near

    assert _near("open_loop_peak", 536.3e-9) and _near("open_loop_peak", 450e-9)
    assert not _near("open_loop_peak", 551e-9) and not _near("open_loop_peak", 449e-9)
    assert _near("sensitivity_peak_db", 5.5) and not _near("sensitivity_peak_db", 5.47)
    assert _near("crossover_hz", 80.4) and not _near("crossover_hz", 80.6)
    assert _near("residual_db", -276.0) and not _near("residual_db", -228.0)
    assert PAPER["open_loop_peak"]["value"] == 500e-9 and SIGNIFICANT == 10.0


@pytest.mark.parametrize("name", list(FIGURES))
def test_each_figure_is_a_real_plot(report, name):
    img = imread(report / f"{name}.png")
    h, w = img.shape[:2]
    assert w >= 1200 and h >= 600
    assert png_is_not_blank(report / f"{name}.png")
    assert np.std(img[..., :3]) > 0.05     # lines and text, not a near-empty canvas


def test_report_embeds_every_figure_and_needs_no_network(report):
    page = (report / "report.html").read_text()
    assert page.count('src="data:image/png;base64,') == len(FIGURES)
    for ref in ("http://", "https://", "<script", "<link"):
        assert ref not in page


def test_report_renders_offline_in_chromium(report, browser, tmp_path):
    open_file(browser, report / "report.html")
    assert images_decoded(browser) == []
    assert console_errors(browser) == []
    shot = tmp_path / "report.png"
    screenshot(browser, shot)
    assert png_is_not_blank(shot)


def test_reproduce_json_and_errors():
    proc = subprocess.run([sys.executable, "-m", "snapff.cli", "reproduce", "--json"], capture_output=True, text=True)
    assert proc.returncode == 0 and json.loads(proc.stdout)["axis"] == "xy_table"
    assert "Traceback" not in proc.stderr
    for argv in (["reproduce", "/no/such/axis.toml"], ["reproduce", "--out", "/no/such/folder/x"],
                 ["reproduce", "--settling-band", "0"]):
        proc = subprocess.run([sys.executable, "-m", "snapff.cli", *argv], capture_output=True, text=True)
        lines = [ln for ln in proc.stderr.splitlines() if "note:" not in ln]
        assert proc.returncode == 2 and len(lines) == 1 and "Traceback" not in proc.stderr, argv


@pytest.mark.parametrize("change, needle", [
    (("crossover_hz = 80.0", "crossover_hz = 80.0\nbogus = 1"), "unknown key"),
    (("[plant]", "[plant"), "TOML"),
    (("crossover_hz = 80.0", "crossover_hz = 3000.0"), "crossover"),
    (("crossover_hz = 80.0", "crossover_hz = 700.0"), "unstable closed loop"),
])
def test_reproduce_bad_axis_files_exit_2_and_leave_nothing(tmp_path, change, needle):
    text = open("examples/xy_table.toml").read()
    bad = tmp_path / "bad.toml"
    bad.write_text(text.replace(*change, 1))
    out = tmp_path / "never"
    proc = subprocess.run([sys.executable, "-m", "snapff.cli", "reproduce", str(bad), "--out", str(out)],
                          capture_output=True, text=True)
    lines = [ln for ln in proc.stderr.splitlines() if "note:" not in ln]
    assert proc.returncode == 2 and len(lines) == 1 and needle.lower() in lines[0].lower(), proc.stderr
    assert not out.exists() and not list(tmp_path.glob(".never.*"))


class _Terminal:
    """A stand-in for a terminal's stderr."""

    def __init__(self, tty):
        self.tty, self.text = tty, ""

    def isatty(self):
        return self.tty

    def write(self, s):
        self.text += s

    def flush(self):
        pass


@pytest.mark.parametrize("tty, quiet, shown", [(True, False, True), (True, True, False), (False, False, False)])
def test_progress_bar_only_on_a_terminal_and_not_quiet(monkeypatch, tty, quiet, shown):
    from snapff.cli import _Progress

    term = _Terminal(tty)
    monkeypatch.setattr(sys, "stderr", term)
    bar = _Progress("snapff reproduce", not quiet)
    for i in range(4):
        bar(i, 3, f"step {i}")
    assert bool(term.text) == shown
    if shown:
        assert "\r" in term.text and "3/3" in term.text and term.text.endswith("\n")
