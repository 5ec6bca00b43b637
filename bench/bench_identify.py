"""Closed-loop identification speed: 20 s of a simulated measurement at 4 kHz (80 000 samples)
on the reference axis's machine of `snapff identify --demo`, through the API a user calls.

Rows: snapff.identify (periodic multisine: averaging over the periods), snapff.fit_frf of the
sampled FRF it gives (through the zero-order hold), the two together; snapff.identify on
random-noise data (the local polynomial method) and Welch H1 with Hann windows on the same
data (scipy.signal.csd, the peer), as medians of 7 runs and their ratio. The measured
accuracy is printed beside them.

Run:  .venv/bin/python bench/bench_identify.py
"""

from __future__ import annotations

import statistics
import time
import warnings

import numpy as np

import snapff
from snapff.identify import DEMO_MACHINE, axis_excitation

RUNS = 7


def median_ms(fn) -> float:
    times = []
    for _ in range(RUNS):
        t0 = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t0)
    return statistics.median(times) * 1e3


def main() -> None:
    warnings.simplefilter("ignore", snapff.SnapffWarning)
    cfg = snapff.reference_axis()
    machine = cfg.plant.scaled(DEMO_MACHINE["mass"], DEMO_MACHINE["freq"], DEMO_MACHINE["damping"])
    ctrl = cfg.controller()
    exc = axis_excitation(cfg, seconds=20.0)
    meas = snapff.simulate_measurement(machine, ctrl, exc, noise_std=1e-9, seed=1)
    frf = snapff.identify(meas)
    fit = snapff.fit_frf(frf)
    m, d, _ = snapff.inverse_expansion(machine)
    rng = np.random.default_rng(3)
    noise = rng.uniform(-20.0, 20.0, meas.time.size)
    rmeas = snapff.simulate_measurement(machine, ctrl, noise, ts=cfg.ts, noise_std=1e-9, seed=1)

    t_id = median_ms(lambda: snapff.identify(meas))
    t_fit = median_ms(lambda: snapff.fit_frf(frf))
    t_both = median_ms(lambda: snapff.fit_frf(snapff.identify(meas)))
    t_lpm = median_ms(lambda: snapff.identify(rmeas, method="lpm"))
    t_h1 = median_ms(lambda: snapff.identify(rmeas, method="h1"))
    print(f"\nclosed-loop identification, {meas.time.size} samples (20 s at {1 / cfg.ts:g} Hz), "
          f"{frf.freq_hz.size} lines; medians of {RUNS}")
    print(f"  identify, periodic multisine            {t_id:8.1f} ms")
    print(f"  fit_frf of the sampled FRF              {t_fit:8.1f} ms")
    print(f"  identify + fit_frf                      {t_both:8.1f} ms  (budget 500 ms)")
    print(f"  identify, random noise: LPM             {t_lpm:8.1f} ms  ({t_lpm / t_h1:.2f}x Welch H1's time)")
    print(f"  Welch H1, Hann (scipy.signal.csd)       {t_h1:8.1f} ms")
    print(f"  accuracy: m {fit.mass / m - 1:+.1e} (sigma {fit.mass_std / m:.1e}), "
          f"delta {fit.snap_gain / d - 1:+.1e} (sigma {fit.snap_gain_std / abs(d):.1e}) of the machine's own")


if __name__ == "__main__":
    main()
