"""m and delta from a measured FRF (the bundled one has 1 % noise and ends at 2 kHz, so the
2500 Hz mode is never seen), against eq. 10 of the model it was made from.

Run:  .venv/bin/python examples/02_frf_fit.py
"""
from pathlib import Path

import snapff

here = Path(__file__).resolve().parent
frf = snapff.read_frf(here / "xy_table_frf.csv")
fit = snapff.fit_frf(frf)
model = snapff.ModalPlant(10.0, [snapff.Mode(600, 0.02, +1), snapff.Mode(1100, 0.02, -1),
                                 snapff.Mode(2500, 0.02, +1)])
print(f"FRF fit: m = {fit.mass:.4f} +- {fit.mass_std:.4f} kg, delta = {fit.snap_gain:.5g} +- {fit.snap_gain_std:.2g} kg s^2")
print(f"eq. 10 : m = {model.mass:.4f} kg,            delta = {snapff.snap_gain(model):.5g} kg s^2")
print(f"relative difference in delta: {fit.snap_gain / snapff.snap_gain(model) - 1:+.2e}")
for f_hz, zeta, k in fit.modes:
    print(f"  mode {f_hz:8.2f} Hz, damping {zeta:.4f}, gain {k:+.3f}")
