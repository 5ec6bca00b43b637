"""FRF fit speed and accuracy on the bundled measurement (examples/xy_table_frf.csv).

The fit solves many small least-squares problems; threaded BLAS would start its threads for
each and stall when the other cores are busy. This bench times snapff.fit_frf with the
default OpenBLAS threads and with OPENBLAS_NUM_THREADS=1, each with the other cores idle and
with a busy loop on every other core, and prints the accuracy of m and delta against the
reference axis the file was made from (10 kg; 600 Hz/0.02/+1, 1100 Hz/0.02/-1,
2500 Hz/0.02/+1; the 2500 Hz mode lies above the measured 2 kHz). "cpu" is the process time
of one fit: the wall time less what other jobs on the machine take.

Run:  .venv/bin/python bench/bench_frf.py [--repeats N]
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
FRF_CSV = ROOT / "examples" / "xy_table_frf.csv"


def worker(repeats: int) -> None:
    """Time the fits in this process (its BLAS thread setting came with the environment)."""
    import warnings

    t0 = time.perf_counter()
    import snapff

    t_import = time.perf_counter() - t0
    frf = snapff.read_frf(FRF_CSV)
    out = {"import_s": t_import}
    for method in ("modal", "lowfreq"):
        times, cpu = [], []
        for _ in range(repeats):
            t0, c0 = time.perf_counter(), time.process_time()
            with warnings.catch_warnings():
                warnings.simplefilter("ignore", snapff.SnapffWarning)
                fit = snapff.fit_frf(frf, method=method)
            times.append(time.perf_counter() - t0)
            cpu.append(time.process_time() - c0)
        out[method] = {"median_s": statistics.median(times), "max_s": max(times), "cpu_s": statistics.median(cpu),
                       "mass": fit.mass,
                       "mass_std": fit.mass_std, "snap_gain": fit.snap_gain, "snap_gain_std": fit.snap_gain_std}
    print(json.dumps(out))


def run(threads: str | None, busy: bool, repeats: int) -> dict:
    env = dict(os.environ)
    env.pop("OPENBLAS_NUM_THREADS", None)
    if threads is not None:
        env["OPENBLAS_NUM_THREADS"] = threads
    loops = []
    if busy:  # one busy loop per other core
        loops = [subprocess.Popen([sys.executable, "-c", "while 1: pass"]) for _ in range(max(1, (os.cpu_count() or 2) - 1))]
    try:
        res = subprocess.run([sys.executable, __file__, "--worker", "--repeats", str(repeats)], env=env,
                             capture_output=True, text=True, check=True, timeout=600)
    finally:
        for p in loops:
            p.kill()
            p.wait()
    return json.loads(res.stdout.strip().splitlines()[-1])


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeats", type=int, default=15)
    ap.add_argument("--worker", action="store_true", help=argparse.SUPPRESS)
    args = ap.parse_args()
    if args.worker:
        worker(args.repeats)
        return

    import snapff

    axis = snapff.ModalPlant(10.0, [snapff.Mode(600, 0.02, 1.0), snapff.Mode(1100, 0.02, -1.0),
                                    snapff.Mode(2500, 0.02, 1.0)])
    delta_ref = snapff.snap_gain(axis)
    print(f"fit_frf on {FRF_CSV.relative_to(ROOT)} ({snapff.read_frf(FRF_CSV).freq_hz.size} lines), "
          f"median of {args.repeats}; {os.cpu_count()} cores")
    print(f"{'BLAS threads':<14}{'other cores':<13}{'modal [ms]':>11}{'max':>8}{'cpu':>8}{'lowfreq [ms]':>14}"
          f"{'import snapff [s]':>19}")
    last = None
    for threads in (None, "1"):
        for busy in (False, True):
            r = run(threads, busy, args.repeats)
            print(f"{'default' if threads is None else threads:<14}{'busy' if busy else 'idle':<13}"
                  f"{1e3 * r['modal']['median_s']:>11.1f}{1e3 * r['modal']['max_s']:>8.1f}{1e3 * r['modal']['cpu_s']:>8.1f}"
                  f"{1e3 * r['lowfreq']['median_s']:>14.2f}{r['import_s']:>19.2f}")
            last = r
    print(f"\naccuracy against the reference axis (m = 10 kg, eq. 10 delta = {delta_ref:.4g} kg s^2):")
    for method in ("modal", "lowfreq"):
        f = last[method]
        print(f"  {method:<8} m = {f['mass']:.5f} +- {f['mass_std']:.5f} kg ({f['mass'] / 10 - 1:+.2e}), "
              f"delta = {f['snap_gain']:.5g} +- {f['snap_gain_std']:.2g} kg s^2 ({f['snap_gain'] / delta_ref - 1:+.2e}, "
              f"{(f['snap_gain'] - delta_ref) / f['snap_gain_std']:+.1f} sigma)")


if __name__ == "__main__":
    main()
