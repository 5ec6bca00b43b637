"""Write examples/xy_table_frf.csv: the reference axis as an FRF analyser would measure it.

1 Hz lines from 1 Hz to Nyquist (2 kHz at ts = 0.25 ms; the 2500 Hz mode is never seen),
with 1 % complex noise, seeded. Try:  snapff frf-fit examples/xy_table_frf.csv
"""
from pathlib import Path

import numpy as np

import snapff
from snapff.config import load_axis

here = Path(__file__).resolve().parent
axis = load_axis(here / "xy_table.toml").plant
frf = snapff.FRF.from_plant(axis, np.arange(1.0, 2001.0)).with_noise(0.01, seed=2024)
snapff.write_frf(here / "xy_table_frf.csv", frf)
print(f"wrote {here / 'xy_table_frf.csv'}: {frf.freq_hz.size} lines; eq. 10 delta = {snapff.snap_gain(axis):.6g} kg s^2")
