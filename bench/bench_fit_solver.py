"""fit_frf's own bounded Levenberg-Marquardt (snapff.fit._levenberg_marquardt) against
scipy.optimize.least_squares (trust-region reflective, the same variable-projection residual
and its exact Jacobian) inside the same fit: time of a whole fit and the m and delta found,
on the bundled measurement and on noisy FRFs of the reference axis. Medians of 5.

Run:  .venv/bin/python bench/bench_fit_solver.py
"""

from __future__ import annotations

import statistics
import time
import warnings
from pathlib import Path
from unittest import mock

import numpy as np

import snapff
from snapff import fit

ROOT = Path(__file__).resolve().parents[1]


def _jacobian_rows(model, st):
    """The projected residual's Jacobian (rows: real and imaginary parts), as fit._Modal.jacobian
    forms it before it takes J^T J."""
    dc = model.dcolumns(st)
    k = np.arange(dc.shape[0])
    col = 1 + k // 2
    V = dc * st.x[col][:, None]
    E = np.zeros((st.B.shape[0], k.size))
    E[col, k] = fit._dot_rows(dc, st.r)
    J = np.einsum("ik,in->kn", st.Gi @ (fit._dot_rows(st.B, V) - E), st.B.view(np.float64)).view(np.complex128) - V
    return J.view(np.float64).reshape(J.shape[0], -1).T      # (2 lines, params)


def scipy_lm(model, theta, lo, hi, max_iter=200, ftol=1e-12):
    import scipy.optimize

    x0 = np.clip(np.asarray(theta, float), lo, hi)
    lo_s, hi_s = np.where(lo == hi, lo - 1e-12, lo), np.where(lo == hi, hi + 1e-12, hi)
    res = scipy.optimize.least_squares(lambda th: model.solve(th).r.view(np.float64), x0,
                                       jac=lambda th: _jacobian_rows(model, model.solve(th)),
                                       bounds=(lo_s, hi_s), method="trf", ftol=ftol, xtol=1e-13, gtol=1e-15,
                                       max_nfev=max_iter)
    return model.solve(np.clip(res.x, lo, hi))


def run(frf, repeats=5):
    out = {}
    for name, solver in (("snapff LM", None), ("scipy trf", scipy_lm)):
        times, result = [], None
        for _ in range(repeats):
            ctx = mock.patch.object(fit, "_levenberg_marquardt", solver) if solver else mock.MagicMock()
            with ctx, warnings.catch_warnings():
                warnings.simplefilter("ignore", snapff.SnapffWarning)
                t0 = time.perf_counter()
                result = snapff.fit_frf(frf)
                times.append(time.perf_counter() - t0)
        out[name] = (statistics.median(times), result)
    return out


def main():
    axis = snapff.reference_axis().plant
    m_true, d_true = axis.mass, snapff.snap_gain(axis)
    cases = [("bundled measurement", snapff.read_frf(ROOT / "examples" / "xy_table_frf.csv"))]
    f = np.logspace(0, np.log10(2000), 400)
    for seed in (1, 2, 3):
        cases.append((f"reference axis, 1 % noise, seed {seed}", snapff.FRF.from_plant(axis, f).with_noise(0.01, seed)))
    print("\nfit_frf's solver: snapff's bounded LM against scipy.optimize.least_squares (trf), same residual and "
          "Jacobian\n  (error of m and delta against the reference axis; time of the whole fit, median of 5)")
    for label, frf in cases:
        res = run(frf)
        print(f"  {label}")
        for name, (t, r) in res.items():
            print(f"    {name:10s} {t * 1e3:8.1f} ms   m {r.mass / m_true - 1:+.2e}   delta {r.snap_gain / d_true - 1:+.2e}")


if __name__ == "__main__":
    main()
