"""The numbered examples run and print what they promise."""
import os
import re
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def run(name):
    env = {**os.environ, "MPLBACKEND": "Agg"}
    out = subprocess.run([sys.executable, str(ROOT / "examples" / name)], capture_output=True, text=True,
                         env=env, timeout=120)
    assert out.returncode == 0, out.stderr
    return out.stdout


def test_example_reference_axis():
    out = run("01_reference_axis.py")
    peaks = {m.group(1): float(m.group(2)) for m in re.finditer(r"(\w+) feedforward: open-loop peak\s+([\d.]+)", out)}
    assert peaks["acceleration"] / peaks["snap"] > 10
    assert "868 samples" in out


def test_example_frf_fit():
    out = run("02_frf_fit.py")
    diff = float(re.search(r"relative difference in delta: ([-+\d.e]+)", out).group(1))
    assert abs(diff) < 0.02
