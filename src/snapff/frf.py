"""Measured frequency responses: read/write CSV, and fit m and delta from them.

A CSV has a header line naming its columns with units, then one line per frequency:

    freq [Hz],real [m/N],imag [m/N]          or        freq [Hz],mag [m/N],phase [deg]

(``mag [dB]`` and ``phase [rad]`` are accepted too; lines starting with ``#`` are comments).

Two fits of P^-1 = m s^2 + delta s^4 + ... are offered:

- ``method="modal"`` (default): the whole measured band. P is fitted as rigid body plus every
  visible resonance plus one pseudo-mode above the band that stands for the modes the
  measurement never reaches (their low-frequency compliance, a residual flexibility as
  modal analysts use). The linear parameters (1/m and the residues) are solved exactly for
  each trial of the nonlinear ones (frequencies and dampings) -- variable projection -- on
  the relative error |P_fit/P - 1|. delta = -m^2 sum(residue_i / w_i^2).
- ``method="lowfreq"``: Re{-1/(w^2 P)} = m - delta w^2 + c2 w^4 + c3 w^6 (a scaled cubic in w^2)
  on a band well below the first resonance. The line m - delta w^2 alone is only the start of
  a series whose radius is the first anti-resonance: a plain two-parameter fit is biased by
  the next terms, so they are fitted too. Below the first mode P is dominated by the rigid
  body, so with noise this method is much less precise than the modal one.
"""

from __future__ import annotations

import math
import warnings
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import scipy.optimize
import scipy.signal

from .errors import InputError, SnapffError, SnapffWarning, check_real

__all__ = ["FRF", "FrfFit", "read_frf", "write_frf", "fit_frf", "SnapffWarning"]


@dataclass(frozen=True, eq=False)
class FRF:
    """A frequency response: ``freq_hz`` (strictly increasing, > 0) and complex ``response`` [m/N]."""

    freq_hz: np.ndarray
    response: np.ndarray

    def __post_init__(self):
        f = np.asarray(self.freq_hz, dtype=np.float64)
        p = np.asarray(self.response, dtype=np.complex128)
        if f.ndim != 1 or p.shape != f.shape:
            raise InputError(f"freq_hz and response must be 1-D of one length; got {f.shape} and {p.shape}")
        if f.size < 8:
            raise InputError(f"FRF has {f.size} points; at least 8 are needed")
        if not np.all(np.isfinite(f)) or not np.all(np.isfinite(p)):
            raise InputError("FRF contains NaN or infinite values")
        if np.any(f <= 0):
            raise InputError(f"freq_hz must be > 0 [Hz]; got {f[f <= 0][0]!r}")
        if np.any(np.diff(f) <= 0):
            i = int(np.flatnonzero(np.diff(f) <= 0)[0])
            raise InputError(f"freq_hz must increase strictly; freq_hz[{i + 1}] = {f[i + 1]!r} after {f[i]!r}")
        object.__setattr__(self, "freq_hz", f)
        object.__setattr__(self, "response", p)

    @classmethod
    def from_plant(cls, plant, freq_hz) -> "FRF":
        """The exact response of a model at ``freq_hz``.

        Parameters
        ----------
        plant : ModalPlant, DiscretePlant or anything with ``.frf(freq_hz)``
            The model.
        freq_hz : array_like
            Frequencies [Hz], strictly increasing, > 0.
        """
        f = np.asarray(freq_hz, dtype=np.float64)
        return cls(f, plant.frf(f))

    def with_noise(self, relative: float, seed=None) -> "FRF":
        """A copy with complex noise: P (1 + relative (n1 + j n2)), n1, n2 standard normal.

        Parameters
        ----------
        relative : float
            Relative noise level (0.01: 1 %).
        seed : int, optional
            Seed of the noise.
        """
        rng = np.random.default_rng(seed)
        n = rng.standard_normal(self.freq_hz.size) + 1j * rng.standard_normal(self.freq_hz.size)
        return FRF(self.freq_hz, self.response * (1 + relative * n))


_COLUMNS = {"freq": ("freq", "frequency", "f"), "real": ("real", "re"), "imag": ("imag", "im"),
            "mag": ("mag", "magnitude", "abs"), "phase": ("phase", "angle", "arg")}
_UNITS = {"freq": ("hz",), "real": ("m/n",), "imag": ("m/n",), "mag": ("m/n", "db"), "phase": ("deg", "rad")}


def _parse_header(line: str, path):
    cols = []
    for raw in line.split(","):
        text = raw.strip()
        name, _, unit = text.partition("[")
        name = name.strip().lower()
        unit = unit.rstrip("]").strip().lower() if unit else ""
        key = next((k for k, names in _COLUMNS.items() if name in names), None)
        if key is None:
            raise InputError(f"{path}: line 1: unknown column {text!r} (allowed: freq [Hz], real [m/N], "
                             "imag [m/N], mag [m/N] or [dB], phase [deg] or [rad])")
        if unit not in _UNITS[key]:
            raise InputError(f"{path}: line 1: column {text!r} needs a unit in brackets, one of "
                             + ", ".join(f"[{u}]" for u in _UNITS[key]))
        cols.append((key, unit))
    keys = [k for k, _ in cols]
    if len(set(keys)) != len(keys):
        raise InputError(f"{path}: line 1: a column appears twice")
    if sorted(keys) not in (sorted(["freq", "real", "imag"]), sorted(["freq", "mag", "phase"])):
        raise InputError(f"{path}: line 1: columns {keys} must be freq + real + imag, or freq + mag + phase")
    return cols


def read_frf(path) -> FRF:
    """Read an FRF CSV (see the module docstring for the format).

    Parameters
    ----------
    path : str or Path
        The CSV file.

    Raises
    ------
    InputError
        Unknown or unit-less columns, a non-numeric or NaN value (naming the line), too few
        points, frequencies not strictly increasing.
    """
    p = Path(path)
    try:
        lines = p.read_text(encoding="utf-8").splitlines()
    except OSError as exc:
        raise InputError(f"{p}: cannot read: {exc.strerror or exc}") from None
    content = [(i + 1, ln) for i, ln in enumerate(lines) if ln.strip() and not ln.lstrip().startswith("#")]
    if not content:
        raise InputError(f"{p}: empty file")
    _, head = content[0]
    cols = _parse_header(head, p)
    rows = []
    prev_f = -math.inf
    for lineno, ln in content[1:]:
        parts = [x.strip() for x in ln.split(",")]
        if len(parts) != len(cols):
            raise InputError(f"{p}: line {lineno}: {len(parts)} values, expected {len(cols)}")
        vals = {}
        for (key, unit), txt in zip(cols, parts):
            try:
                v = float(txt)
            except ValueError:
                raise InputError(f"{p}: line {lineno}: {key} = {txt!r} is not a number") from None
            if not math.isfinite(v):
                raise InputError(f"{p}: line {lineno}: {key} = {txt} is not finite")
            vals[key] = (v, unit)
        f, _ = vals["freq"]
        if f <= 0:
            raise InputError(f"{p}: line {lineno}: freq = {f!r} must be > 0 [Hz]")
        if f <= prev_f:
            raise InputError(f"{p}: line {lineno}: freq = {f!r} does not increase (previous {prev_f!r})")
        prev_f = f
        if "real" in vals:
            z = complex(vals["real"][0], vals["imag"][0])
        else:
            mag, mu = vals["mag"]
            ph, pu = vals["phase"]
            mag = 10 ** (mag / 20) if mu == "db" else mag
            if mu != "db" and mag < 0:
                raise InputError(f"{p}: line {lineno}: mag = {mag!r} must be >= 0 [m/N]")
            z = mag * np.exp(1j * (np.radians(ph) if pu == "deg" else ph))
        rows.append((f, z))
    if len(rows) < 8:
        raise InputError(f"{p}: {len(rows)} data lines; at least 8 are needed")
    f = np.array([r[0] for r in rows])
    return FRF(f, np.array([r[1] for r in rows]))


def write_frf(path, frf: FRF, *, form: str = "reim") -> None:
    """Write ``frf`` as CSV.

    Parameters
    ----------
    path : str or Path
        The file to write.
    frf : FRF
        The response.
    form : {"reim", "magphase"}
        Columns real, imag [m/N], or mag [m/N], phase [deg].
    """
    if form == "reim":
        data = np.column_stack([frf.freq_hz, frf.response.real, frf.response.imag])
        header = "freq [Hz],real [m/N],imag [m/N]"
    elif form == "magphase":
        data = np.column_stack([frf.freq_hz, np.abs(frf.response), np.degrees(np.angle(frf.response))])
        header = "freq [Hz],mag [m/N],phase [deg]"
    else:
        raise InputError(f"form = {form!r} is not one of 'reim', 'magphase'")
    np.savetxt(path, data, delimiter=",", header=header, comments="", fmt="%.17g")


@dataclass(frozen=True)
class FrfFit:
    """What :func:`fit_frf` found.

    Attributes
    ----------
    mass, snap_gain : float
        m [kg] and delta [kg s^2] (delta < 0 for a collocated first mode).
    mass_std, snap_gain_std : float
        Their standard uncertainties from the fit (linearised, residual-based).
    band_hz : tuple of float
        The frequencies used (lo, hi) [Hz].
    method : str
        "modal" or "lowfreq".
    modes : tuple of (freq_hz, damping, gain)
        Modes of the modal fit (gain k_i = m r_i as in eq. 1); the last is the pseudo-mode
        above the band.
    rms_relative_error : float
        rms of |P_fit / P - 1| over the band.
    notes : tuple of str
        What the caller should know (also issued as SnapffWarning where a warning is due).
    """

    mass: float
    snap_gain: float
    mass_std: float
    snap_gain_std: float
    band_hz: tuple
    method: str
    modes: tuple = ()
    rms_relative_error: float = 0.0
    notes: tuple = field(default_factory=tuple)

    def as_dict(self) -> dict:
        """The fit as plain numbers and lists, as the CLI's JSON prints them."""
        return {"mass": self.mass, "snap_gain": self.snap_gain, "mass_std": self.mass_std,
                "snap_gain_std": self.snap_gain_std, "band_hz": list(self.band_hz), "method": self.method,
                "modes": [list(m) for m in self.modes], "rms_relative_error": self.rms_relative_error,
                "notes": list(self.notes)}


def _band(frf: FRF, band):
    f = frf.freq_hz
    if band is None:
        lo, hi = float(f[0]), float(f[-1])
    else:
        if len(band) != 2:
            raise InputError(f"band = {band!r} must be (lo, hi) [Hz]")
        lo = check_real("band lo", band[0], lo=0, lo_open=True, unit="Hz")
        hi = check_real("band hi", band[1], lo=lo, lo_open=True, unit="Hz")
    sel = (f >= lo) & (f <= hi)
    if np.count_nonzero(sel) < 8:
        raise InputError(f"band {lo:g} .. {hi:g} Hz holds {np.count_nonzero(sel)} points of the FRF; "
                         "at least 8 are needed")
    return sel, (lo, hi)


def _find_resonances(f, p, m0, max_modes):
    """Resonances: peaks of |P| w^2 m (flat for a rigid body, a peak at each mode)."""
    d = np.log(np.abs(p) * (2 * np.pi * f) ** 2 * m0)
    # smooth a little against noise (a 5-point median keeps the sharp peaks' position)
    if d.size >= 9:
        d = scipy.signal.medfilt(d, 5)
    peaks, props = scipy.signal.find_peaks(d, prominence=np.log(2.0))
    order = np.argsort(props["prominences"])[::-1][:max_modes]
    return np.sort(f[peaks[order]]) if peaks.size else np.array([])


def _modal_basis(w, poles):
    """Columns: rigid body -1/w^2, then 1/(wi^2 - w^2 + 2 j zi wi w) per (wi, zi)."""
    cols = [-1.0 / w ** 2]
    for wi, zi in poles:
        cols.append(1.0 / (wi * wi - w * w + 2j * zi * wi * w))
    return np.stack(cols, axis=1)


def _solve_linear(phi, p, weight):
    a = phi * weight[:, None]
    b = p * weight
    A = np.vstack([a.real, a.imag])
    B = np.concatenate([b.real, b.imag])
    coef, *_ = np.linalg.lstsq(A, B, rcond=None)
    return coef


def _delta_from(coef, poles):
    g = coef[0]
    m = 1.0 / g
    compliance = sum(r / (wi * wi) for r, (wi, _) in zip(coef[1:], poles))
    return m, -m * m * compliance


def fit_frf(frf: FRF, band=None, *, method: str = "modal", max_modes: int = 8) -> FrfFit:
    """Mass and snap gain from a measured FRF (see the module docstring for the methods).

    Parameters
    ----------
    frf : FRF
        The measured response, force [N] to position [m] (read it with :func:`read_frf`).
    band : (float, float), optional
        Frequencies to use [Hz]; default: the whole FRF (modal) or an automatic low band
        (lowfreq: up to a fifth of the first resonance, at most 100 Hz).
    method : {"modal", "lowfreq"}
    max_modes : int
        Most resonances the modal fit takes from the band.

    Returns
    -------
    FrfFit
        A SnapffWarning is issued when the relative uncertainty of delta exceeds 5 %.
    """
    if method not in ("modal", "lowfreq"):
        raise InputError(f"method = {method!r} is not one of 'modal', 'lowfreq'")
    f_all, p_all = frf.freq_hz, frf.response
    w_all = 2 * np.pi * f_all
    # rigid mass guess from the lowest tenth of the data
    low = slice(0, max(8, f_all.size // 10))
    m0 = float(np.median(np.real(-1.0 / (w_all[low] ** 2 * p_all[low]))))
    if not m0 > 0:
        raise SnapffError("the FRF does not look like a rigid body at its low end "
                          f"(Re(-1/(w^2 P)) = {m0:.3g} kg): no double integrator to fit")
    notes = []
    if method == "lowfreq":
        if band is None:
            res = _find_resonances(f_all, p_all, m0, 1)
            top = min(100.0, res[0] / 5 if res.size else f_all[-1])
            band = (float(f_all[0]), float(max(top, f_all[min(7, f_all.size - 1)])))
        sel, bhz = _band(frf, band)
        f, p = f_all[sel], p_all[sel]
        w = 2 * np.pi * f
        y = np.real(-1.0 / (w * w * p))
        wref = w[-1]
        x = (w / wref) ** 2
        # weights: the noise on y grows like |1/(w^2 P)| ~ m; relative noise -> equal weights
        X = np.stack([np.ones_like(x), -x, x * x, x ** 3], axis=1)
        coef, res_ss, *_ = np.linalg.lstsq(X, y, rcond=None)
        dof = max(1, x.size - 4)
        resid = y - X @ coef
        s2 = float(resid @ resid) / dof
        cov = s2 * np.linalg.inv(X.T @ X)
        m, delta = coef[0], coef[1] / wref ** 2
        m_std, d_std = math.sqrt(cov[0, 0]), math.sqrt(cov[1, 1]) / wref ** 2
        fit = FrfFit(float(m), float(delta), float(m_std), float(d_std), bhz, "lowfreq",
                     rms_relative_error=float(np.sqrt(np.mean((resid / m) ** 2))))
        return _checked(fit, notes)

    sel, bhz = _band(frf, band)
    f, p = f_all[sel], p_all[sel]
    w = 2 * np.pi * f
    weight = 1.0 / np.abs(p)
    whi = w[-1]

    def poles_of(theta):
        return [(math.exp(theta[2 * i]), theta[2 * i + 1]) for i in range(len(theta) // 2)]

    def residual(theta):
        poles = poles_of(theta)
        phi = _modal_basis(w, poles)
        coef = _solve_linear(phi, p, weight)
        r = (phi @ coef - p) * weight
        return np.concatenate([r.real, r.imag])

    def fit(freqs_hz):
        """Modes near freqs_hz (nonlinear: log w and damping each) plus the pseudo-mode."""
        theta0, lo, hi = [], [], []
        for fr in freqs_hz:
            theta0 += [math.log(2 * np.pi * fr), 0.02]
            lo += [math.log(2 * np.pi * fr * 0.8), 1e-5]
            hi += [math.log(2 * np.pi * fr * 1.25), 0.5]
        theta0 += [math.log(whi * 1.5), 0.02]
        lo += [math.log(whi * 1.02), 0.0]
        hi += [math.log(whi * 50), 0.5]
        theta0 = np.clip(theta0, lo, hi)
        sol = scipy.optimize.least_squares(residual, theta0, bounds=(lo, hi), x_scale="jac",
                                           xtol=1e-14, ftol=1e-14, gtol=1e-14, max_nfev=3000)
        return sol, float(sol.fun @ sol.fun)

    # structure: the visible resonances, then more modes where the residual still peaks, each
    # kept only if it lowers the cost far more than three more parameters could by chance
    freqs = list(_find_resonances(f, p, m0, max_modes))
    sol, cost = fit(freqs)
    n_eff = 2 * f.size
    while len(freqs) < max_modes:
        r = sol.fun[: f.size] + 1j * sol.fun[f.size:]
        mag = np.abs(r)
        if mag.size >= 9:
            mag = scipy.signal.medfilt(mag, 5)
        cand = float(f[int(np.argmax(mag))])
        if any(abs(cand / fr - 1) < 0.02 for fr in freqs):
            break
        trial_freqs = sorted(freqs + [cand])
        trial, trial_cost = fit(trial_freqs)
        if not trial_cost < cost * (1 - 30 * 3 / n_eff):
            break
        freqs, sol, cost = trial_freqs, trial, trial_cost
    res = np.array(freqs)
    poles = poles_of(sol.x)
    phi = _modal_basis(w, poles)
    coef = _solve_linear(phi, p, weight)
    m, delta = _delta_from(coef, poles)

    # uncertainty: linearise over all parameters (nonlinear and linear together)
    full0 = np.concatenate([sol.x, coef])
    nth = sol.x.size

    def full_residual(z):
        ps = poles_of(z[:nth])
        r = (_modal_basis(w, ps) @ z[nth:] - p) * weight
        return np.concatenate([r.real, r.imag])

    def md(z):
        return np.array(_delta_from(z[nth:], poles_of(z[:nth])))

    J = _jacobian(full_residual, full0)
    r0 = full_residual(full0)
    dof = max(1, r0.size - full0.size)
    s2 = float(r0 @ r0) / dof
    G = _jacobian(md, full0)
    try:
        cov = s2 * np.linalg.pinv(J.T @ J)
        cmd = G @ cov @ G.T
        m_std, d_std = math.sqrt(max(cmd[0, 0], 0.0)), math.sqrt(max(cmd[1, 1], 0.0))
    except np.linalg.LinAlgError:
        m_std = d_std = float("inf")
    modes = tuple((wi / (2 * np.pi), zi, r * m) for (wi, zi), r in zip(poles, coef[1:]))
    if not res.size:
        notes.append("no resonance in the band: delta rests on the term above the band alone")
    fit = FrfFit(float(m), float(delta), float(m_std), float(d_std), bhz, "modal", modes,
                 float(np.sqrt(np.mean(np.abs(r0[: r0.size // 2] + 1j * r0[r0.size // 2:]) ** 2))))
    return _checked(fit, notes)


def _jacobian(fun, z, rel=1e-7):
    f0 = fun(z)
    J = np.empty((f0.size, z.size))
    for i in range(z.size):
        h = rel * max(abs(z[i]), 1e-300) if z[i] != 0 else 1e-12
        zp, zm = z.copy(), z.copy()
        zp[i] += h
        zm[i] -= h
        J[:, i] = (fun(zp) - fun(zm)) / (2 * h)
    return J


def _checked(fit: FrfFit, notes: list) -> FrfFit:
    if fit.snap_gain < 0:
        notes.append("delta < 0 (collocated first mode); a drive that accepts only a non-negative "
                     "snap gain cannot apply it")
    rel = fit.snap_gain_std / abs(fit.snap_gain) if fit.snap_gain else math.inf
    if not rel <= 0.05:
        msg = (f"delta = {fit.snap_gain:.4g} kg s^2 is uncertain by {rel:.0%} (1 sigma): the band "
               f"{fit.band_hz[0]:g} .. {fit.band_hz[1]:g} Hz is too narrow or too noisy to determine it")
        notes.append(msg)
        warnings.warn(msg, SnapffWarning, stacklevel=3)
    return FrfFit(fit.mass, fit.snap_gain, fit.mass_std, fit.snap_gain_std, fit.band_hz, fit.method,
                  fit.modes, fit.rms_relative_error, tuple(notes))
