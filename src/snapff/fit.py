"""Fitting m and delta (and the modes) to a measured FRF: ``fit_frf``.

Two fits of P^-1 = m s^2 + delta s^4 + ... are offered. Both need the rigid body to show: below
half the first resonance (the first peak of |P| w^2) Re(-1/(w^2 P)) must be positive, else
the FRF is refused (a sign or unit error; no double integrator).

- ``method="modal"`` (default): the whole measured band. P is fitted as the rigid body, every
  resonance in the band, one pseudo-mode above the band that stands for the modes the
  measurement never reaches, and a constant compliance for those far above (a residual
  flexibility, as modal analysts use). The linear parameters (1/m and each term's compliance)
  are solved exactly for each trial of the nonlinear ones (frequencies and dampings) --
  variable projection, with its exact Jacobian in a bounded Levenberg-Marquardt -- on the
  relative error (P_fit - P)/|P_fit|; delta = -m^2 (sum of the compliances). The structure:
  the visible resonances first, then more modes where the residual peaks, each kept only if it
  lowers the cost by 25 noise variances. The weights come from the fit, not from the noisy
  data, so the fit is unbiased; mass_std and snap_gain_std are linearised over all parameters
  and come out calibrated (95-96 % of random cases within 2 sigma). Where modes above the
  band carry much of delta (the first mode near the top of the band or above it) delta is
  uncertain by percents, and the reported sigma is then somewhat optimistic.
- ``method="lowfreq"``: Re{-1/(w^2 P)} = m - delta w^2 + c2 w^4 + c3 w^6 (a scaled cubic in w^2)
  on a band well below the first resonance: by default up to a fifth of it (at most 100 Hz),
  where the cubic is exact to 1e-4, which needs 8 lines there; with fewer, the lowest 8 lines
  if they stay below half the first resonance (with a note: the next terms of the series then
  bias delta), else an InputError. The line m - delta w^2 alone is only the start of a series
  whose radius is the first anti-resonance: a plain two-parameter fit is biased by the next
  terms, so they are fitted too. Below the first mode P is dominated by the rigid body, so with
  noise this method is much less precise than the modal one.

Nothing here calls threaded BLAS on arrays over the lines (module notes below), and scipy is
not needed. The bounded Levenberg-Marquardt is our own, not scipy.optimize.least_squares,
because it is measurably better here: on the same residual and Jacobian both find the same m
and delta (to the digits shown) and ours takes 1.4-1.8x less time for a whole fit
(bench/bench_fit_solver.py: 58 vs 103 ms on the bundled measurement), without importing scipy.
"""

from __future__ import annotations

import math
import warnings
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from . import _core
from .checks import check_choice, check_int, check_real, show
from .errors import InputError, SnapffError, SnapffWarning
from .frf import FRF, read_frf

__all__ = ["FrfFit", "fit_frf"]


@dataclass(frozen=True, eq=False)
class FrfFit:
    """What :func:`fit_frf` found.

    Attributes
    ----------
    mass, snap_gain : float
        m [kg] and delta [kg s^2] (delta < 0 for a collocated first mode).
    mass_std, snap_gain_std : float
        Their standard uncertainties from the fit (linearised over all parameters, the noise
        level taken from the residual).
    band_hz : tuple of float
        The frequencies used (lo, hi) [Hz].
    method : str
        "modal" or "lowfreq".
    modes : tuple of (freq_hz, damping, gain)
        Modes of the modal fit by frequency (gain k_i as in eq. 1); the last is the pseudo-mode
        above the band, which stands for the modes there (the constant compliance of those far
        above is not listed; a note names it where it matters).
    rms_relative_error : float
        rms of |P_fit / P - 1| over the band.
    notes : tuple of str
        What the caller should know (also issued as SnapffWarning where a warning is due).
    freq_hz, fitted : ndarray
        The lines of the band and the fitted model's response there [m/N] (modal fit; the
        low-frequency fit leaves them empty).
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
    freq_hz: np.ndarray = field(default_factory=lambda: np.empty(0))
    fitted: np.ndarray = field(default_factory=lambda: np.empty(0, complex))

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
        if not isinstance(band, (tuple, list, np.ndarray)) or len(band) != 2:
            raise InputError(f"band = {show(band)} must be (lo, hi) [Hz]")
        lo = check_real("band lo", band[0], lo=0, lo_open=True, unit="Hz")
        hi = check_real("band hi", band[1], lo=lo, lo_open=True, unit="Hz")
    sel = (f >= lo) & (f <= hi)
    if np.count_nonzero(sel) < 8:
        raise InputError(f"band {lo:g} .. {hi:g} Hz holds {np.count_nonzero(sel)} points of the FRF; "
                         "at least 8 are needed")
    return sel, (lo, hi)


# --- small dense linear algebra without threaded BLAS -------------------------------------------
# The fit solves a few hundred least-squares problems of 2N rows (N lines) and p <= 20 columns.
# Every product that runs over the N lines is an np.einsum sum (numpy's own loops): handed to
# OpenBLAS, such products start its threads and stall for milliseconds each when the other
# cores are busy. Only p x p matrices go to LAPACK, far below any size at which it uses
# threads. Complex arrays are kept as rows (k, N): their float view (k, 2N) interleaves real and
# imaginary parts, so a row dot product is Re(conj(a) b), the real least-squares product.

def _dot_rows(a, b):
    """Re(a_i^H b_j) for complex rows a (i, N) and b (j, N) -> (i, j); b may be one row (N,)."""
    if b.ndim == 1:
        return np.einsum("in,n->i", a.view(np.float64), b.view(np.float64))
    return np.einsum("in,jn->ij", a.view(np.float64), b.view(np.float64))


def _pinv_sym(g, rcond=1e-13):
    """Pseudo-inverse of a symmetric positive semi-definite matrix, scaled to a unit diagonal first."""
    d = np.sqrt(np.maximum(np.diag(g), 0.0))
    s = np.divide(1.0, d, out=np.zeros_like(d), where=d > 0)
    ev, v = np.linalg.eigh(g * s[:, None] * s[None, :])
    keep = ev > rcond * max(ev[-1], 0.0)
    return ((v[:, keep] / ev[keep]) @ v[:, keep].T) * s[:, None] * s[None, :]


# --- resonances and the rigid body ----------------------------------------------------------------

def _peaks(y, h):
    """Peaks of y that rise at least h above the lowest point since the previous peak and then
    fall at least h (h/2 at the end of the data): hysteresis, so noise below h makes none. h is
    one number, or one per point (the one at the peak counts). Returns (index, rise) pairs,
    lowest index first."""
    out = []
    vals = y.tolist()
    hs = np.broadcast_to(np.asarray(h, dtype=float), y.shape).tolist()
    lo, i_max, rising = vals[0], 0, True
    for i, v in enumerate(vals):
        if rising:
            if v < lo:
                lo = v
            elif v > lo + hs[i]:
                rising, i_max = False, i
        elif v > vals[i_max]:
            i_max = i
        elif v < vals[i_max] - hs[i_max]:
            out.append((i_max, vals[i_max] - lo))
            rising, lo = True, v
    if not rising and vals[-1] < vals[i_max] - hs[i_max] / 2:   # a peak near the end, not a rise to it
        out.append((i_max, vals[i_max] - lo))
    return out


def _resonances(f, p, std=None):
    """Resonances: peaks of log(|P| w^2) -- flat for a rigid body, a peak at each mode, collocated
    or not -- that stand out of the noise: by 10 sigma of log |P|, each line's own (std / |P|
    / sqrt 2) when the FRF has its std, else one sigma for all estimated from the scatter.
    Returns (frequency, rise) pairs, lowest first."""
    y = np.log(np.abs(p) * (2 * np.pi * f) ** 2)
    if std is not None:
        noise = std / np.abs(p) / math.sqrt(2)
    else:
        dy = np.diff(y)
        noise = 1.4826 * float(np.median(np.abs(dy - np.median(dy)))) / math.sqrt(2)
    return [(float(f[i]), rise) for i, rise in _peaks(y, np.maximum(math.log(1.25), 10 * noise))]


def _first_resonance(f, p):
    res = _resonances(f, p)
    return res[0][0] if res else None


def _check_rigid_body(f, p):
    """Raise unless Re(-1/(w^2 P)), the mass a rigid body shows, is positive below half the first
    resonance (in the whole band if there is none)."""
    f_res = _first_resonance(f, p)
    below = f < 0.5 * f_res if f_res is not None else np.ones(f.size, bool)
    if not below.any():
        raise SnapffError(f"the band starts at {f[0]:g} Hz, above half its first resonance ({f_res:g} Hz): "
                          "no line shows the rigid body below the modes")
    m_low = float(np.median(np.real(-1.0 / ((2 * np.pi * f[below]) ** 2 * p[below]))))
    if not m_low > 0:
        where = f"below {0.5 * f_res:g} Hz (half its first resonance)" if f_res is not None else "in its band"
        raise SnapffError(f"the FRF does not look like a rigid body {where}: Re(-1/(w^2 P)) = {m_low:.3g} kg; "
                          "no double integrator to fit (is it position [m] per force [N], with its sign?)")
    return f_res


# --- the modal fit --------------------------------------------------------------------------------

_ZETA_GRID = np.array([0.003, 0.01, 0.03, 0.1, 0.3])

class _Modal:
    """The weighted linear least squares of the modal model for given poles (variable projection).

    Columns, in compliance form so that m and delta depend on the linear coefficients alone:
    the rigid body -1/w^2 (coefficient 1/m); wi^2/(wi^2 - w^2 + 2j zi wi w) per pole, the
    pseudo-mode last (coefficient: the mode's compliance k_i/(m wi^2)); with ``const``, a
    constant (the compliance of modes far above the band). delta = -m^2 (sum of compliances).
    Residual: (P - P_fit) * weight, weight ~ 1/|P| (relative errors).
    """

    #: columns per pole: one (its compliance) here; a sampled FRF's two (_SampledModal)
    q = 1
    #: the dampings a new pole is tried at, and the largest a pole may have
    zeta_grid = _ZETA_GRID
    zeta_max = 0.5

    def __init__(self, w, p, weight, const=False):
        self.w, self.w2, self.p = w, w * w, p
        self.const = const
        self.set_weight(weight)

    def compliance_index(self, n_poles):
        """The coefficients in x whose sum is the compliance of everything but the rigid body
        (delta = -m^2 times it): each pole's, and the constant's."""
        idx = [1 + self.q * i for i in range(n_poles)]
        if self.const:
            idx.append(1 + self.q * n_poles)
        return np.array(idx, dtype=int)

    def modes(self, st, m, c_std=None):
        """(freq_hz, damping, gain k) of each pole, from its parameters and coefficients."""
        c = st.x[1:1 + st.om.size]
        return tuple((float(o / (2 * np.pi)), float(z), float(ci * o * o * m)) for o, z, ci in zip(st.om, st.ze, c))

    def rigid(self):
        """The rigid body's column for 1/m, unweighted."""
        return -1.0 / self.w2

    def constant(self):
        """The constant compliance's column, unweighted."""
        return np.ones(self.w.size)

    def columns(self, om, ze):
        """The modes' columns (k, N) for poles (om, ze), unweighted."""
        d = om[:, None] ** 2 - self.w2[None, :] + 2j * (ze * om)[:, None] * self.w[None, :]
        return om[:, None] ** 2 / d

    def set_weight(self, weight):
        self.weight = weight
        self.b = (self.p * weight).astype(np.complex128)
        self.first = (self.rigid() * weight).astype(np.complex128)[None, :]
        self.last = ((self.constant() * weight).astype(np.complex128)[None, :] if self.const
                     else np.empty((0, self.w.size), complex))

    def solve(self, theta, refine=False):
        om, ze = np.exp(theta[0::2]), theta[1::2]
        B = np.concatenate([self.first, self.columns(om, ze) * self.weight[None, :], self.last])
        Bf = B.view(np.float64)
        Gi = _pinv_sym(_dot_rows(B, B))
        x = Gi @ _dot_rows(B, self.b)
        r = self.b - np.einsum("in,i->n", Bf, x).view(np.complex128)
        if refine:                              # one refinement step: as accurate as a QR
            x = x + Gi @ _dot_rows(B, r)
            r = self.b - np.einsum("in,i->n", Bf, x).view(np.complex128)
        rv = r.view(np.float64)
        return _State(theta, om, ze, B, Gi, x, r, float(np.einsum("n,n->", rv, rv)))

    def dcolumns(self, st):
        """d column / d theta, rows (log w1, z1, log w2, z2, ...), each moving column 1 + i // 2."""
        om, ze = st.om[:, None], st.ze[:, None]
        d = om ** 2 - self.w2[None, :] + 2j * (ze * om) * self.w[None, :]
        wq = self.weight[None, :] / (d * d)
        out = np.empty((2 * st.om.size, 1, self.w.size), np.complex128)
        out[0::2, 0] = 2 * om ** 2 * (1j * ze * om * self.w[None, :] - self.w2[None, :]) * wq
        out[1::2, 0] = -2j * om ** 3 * self.w[None, :] * wq
        return out

    def _moved(self, st):
        """The derivatives (2k, q, N) of the weighted columns, the columns each moves (2k, q),
        and V: d(B x)/d theta_k (2k, N)."""
        dc = self.dcolumns(st)
        k = np.arange(dc.shape[0])
        cols = 1 + self.q * (k // 2)[:, None] + np.arange(self.q)[None, :]
        return dc, cols, np.einsum("kqn,kq->kn", dc, st.x[cols])

    def jacobian(self, st):
        """Gauss-Newton matrix J^T J and gradient J^T r of the projected residual (Golub-Pereyra)."""
        dc, cols, V = self._moved(st)
        k = np.arange(dc.shape[0])
        E = np.zeros((st.B.shape[0], k.size))
        for j in range(self.q):
            E[cols[:, j], k] = _dot_rows(dc[:, j], st.r)
        J = np.einsum("ik,in->kn", st.Gi @ (_dot_rows(st.B, V) - E), st.B.view(np.float64)).view(np.complex128) - V
        return _dot_rows(J, J), _dot_rows(J, st.r)


class _SampledModal(_Modal):
    """The modal model of a sampled FRF (measured at the servo rate, a measurement delay d).

    The rigid body is the exact zero-order hold of 1/(m s^2) (the core's sf_plant_rigid_block,
    the simulator's), times z^-d. Each mode is a discrete pole pair p, p* (parameters: the
    frequency and damping that give it below Nyquist, w ts < pi) with a free strictly proper
    numerator: the zero-order hold of a mode of any frequency -- below Nyquist, or above it
    and aliased onto these poles -- is exactly of this form, so a mode above Nyquist is
    fitted as what it is. Its two columns are z^-1 D(1) / D(z) and z^-1 (1 - z^-1) / D(z),
    D = (1 - p z^-1)(1 - p* z^-1): the first carries the term's static gain, which the hold
    keeps, so its coefficient is the mode's compliance k_i / (m w_i^2) whatever its true
    frequency, and delta = -m^2 (sum of the compliances) as for continuous data. The
    constant compliance of well-damped modes far up is c z^-1 (a held force moves a stiff
    mode within the sample). Which frequency a pole pair stands for (below Nyquist, or one
    of its aliases above) is read from its numerator only for the report (``modes``).
    """

    q = 2
    # a mode above Nyquist has the poles of its alias with the damping scaled by w / w_alias:
    # 0.05 at 3.5 kHz is 0.35 at its 500 Hz alias (ts = 0.25 ms)
    zeta_grid = np.array([0.003, 0.01, 0.03, 0.1, 0.3, 0.6])
    zeta_max = 0.95

    def __init__(self, w, p, weight, ts, delay, const=False):
        self.ts = ts
        self.zi = np.exp(-1j * w * ts)                 # z^-1 at each line
        self.shift = self.zi ** delay
        super().__init__(w, p, weight, const)

    def rigid(self):
        out = np.empty((1, 8))
        st = _core.modal_blocks(1.0, np.empty((0, 3)), self.ts, out)
        if st != 0:
            raise SnapffError(f"the rigid body's zero-order hold failed at ts = {self.ts!r} s (status {st})")
        h = np.empty(self.w.size, np.complex128)
        _core.block_frfs(out, self.w / (2 * np.pi), self.ts, h.view(np.float64).reshape(1, -1))
        return h * self.shift

    def constant(self):
        return self.zi * self.shift

    def _poles(self, om, ze):
        """a = Re p, b = |p|^2 of the pole pair of each (om, ze), and their derivatives in
        (log om, ze)."""
        sd = np.sqrt(1 - ze * ze)
        r = np.exp(-ze * om * self.ts)
        phi = om * sd * self.ts
        a, b = r * np.cos(phi), r * r
        # d r and d phi by log om and by ze
        r_u, phi_u = -ze * om * self.ts * r, phi
        r_z, phi_z = -om * self.ts * r, -om * self.ts * ze / sd
        a_u = np.cos(phi) * r_u - r * np.sin(phi) * phi_u
        a_z = np.cos(phi) * r_z - r * np.sin(phi) * phi_z
        return a, b, (a_u, 2 * r * r_u), (a_z, 2 * r * r_z)

    def _cols(self, a, b):
        zi = self.zi[None, :]
        den = 1 - 2 * a[:, None] * zi + b[:, None] * zi * zi
        num_a, num_b = (1 - 2 * a + b)[:, None] * zi, zi * (1 - zi)
        return den, num_a, num_b

    def columns(self, om, ze):
        a, b, _, _ = self._poles(om, ze)
        den, num_a, num_b = self._cols(a, b)
        out = np.empty((om.size, 2, self.w.size), np.complex128)
        out[:, 0] = num_a / den
        out[:, 1] = num_b / den
        return (out * self.shift[None, None, :]).reshape(2 * om.size, self.w.size)

    def dcolumns(self, st):
        a, b, d_u, d_z = self._poles(st.om, st.ze)
        den, num_a, num_b = self._cols(a, b)
        zi = self.zi[None, :]
        # d/da and d/db of A = dc zi / den (dc = 1 - 2a + b) and of B = zi (1 - zi) / den
        dden_a, dden_b = -2 * zi, zi * zi
        A_a = (-2 * zi) / den - num_a * dden_a / (den * den)
        A_b = zi / den - num_a * dden_b / (den * den)
        B_a = -num_b * dden_a / (den * den)
        B_b = -num_b * dden_b / (den * den)
        out = np.empty((2 * st.om.size, 2, self.w.size), np.complex128)
        for row, (da, db) in ((0, d_u), (1, d_z)):
            out[row::2, 0] = A_a * da[:, None] + A_b * db[:, None]
            out[row::2, 1] = B_a * da[:, None] + B_b * db[:, None]
        return out * (self.shift * self.weight)[None, None, :]

    def modes(self, st, m, c_std=None):
        """Each pole pair as the continuous mode whose zero-order hold it is: of the frequencies
        with these discrete poles (below Nyquist, and the aliases w_s - w, w_s + w, 2 w_s - w
        above), the one whose hold's numerator is nearest the fitted one."""
        out = []
        w_s = 2 * math.pi / self.ts
        for i, (om, ze) in enumerate(zip(st.om, st.ze)):
            alpha, beta = st.x[1 + 2 * i], st.x[2 + 2 * i]
            a, b, _, _ = self._poles(np.array([om]), np.array([ze]))
            dc = 1 - 2 * a[0] + b[0]
            n1, n2 = alpha * dc + beta, -beta                 # numerator n1 z^-1 + n2 z^-2
            sigma, wd = ze * om, om * math.sqrt(1 - ze * ze)
            best = None
            for cand in (wd, w_s - wd, w_s + wd, 2 * w_s - wd):
                wn = math.hypot(cand, sigma)
                blk = np.empty((2, 8))
                if _core.modal_blocks(1.0, np.array([[wn, sigma / wn, wn * wn]]), self.ts, blk) != 0:
                    continue
                a11, a12, a21, a22, b1, b2 = blk[1, :6]
                ratio = (a12 * b2 - a22 * b1) / b1          # the hold's n2 / n1
                miss = abs(n2 - ratio * n1) / max(abs(n1), abs(n2), 1e-300)
                if best is None or miss < best[0]:
                    best = (miss, wn, sigma / wn)
            wn, zn = best[1], best[2]
            out.append((float(wn / (2 * np.pi)), float(zn), float(alpha * wn * wn * m), abs(alpha)))
        # a pole pair whose compliance is not told from zero (within 3 sigma of it, or a
        # negligible share on noise-free data) is the fit's spare term, not a mode
        total = sum(c for *_, c in out)
        sig = np.zeros(len(out)) if c_std is None else c_std
        return tuple(sorted((f, z, k) for (f, z, k, c), s in zip(out, sig) if c > max(3 * s, 1e-9 * total)))


@dataclass
class _State:
    theta: np.ndarray
    om: np.ndarray
    ze: np.ndarray
    B: np.ndarray
    Gi: np.ndarray
    x: np.ndarray
    r: np.ndarray
    cost: float


def _levenberg_marquardt(model, theta, lo, hi, max_iter=200, ftol=1e-12):
    """Minimise the projected cost over theta in [lo, hi]: bounds by projection, parameters held
    at a bound the gradient pushes against, Nielsen's damping update."""
    st = model.solve(np.clip(np.asarray(theta, float), lo, hi))
    H, g = model.jacobian(st)
    lam, nu = 1e-3, 2.0
    for _ in range(max_iter):
        free = ~(((st.theta <= lo) & (g > 0)) | ((st.theta >= hi) & (g < 0)))
        if not free.any():
            break
        Hf = H[np.ix_(free, free)]
        dg = np.maximum(np.diag(Hf), 1e-30 * max(1.0, float(np.max(np.diag(Hf)))))
        step = np.zeros_like(st.theta)
        try:
            step[free] = -np.linalg.solve(Hf + lam * np.diag(dg), g[free])
        except np.linalg.LinAlgError:
            lam, nu = lam * nu, nu * 2
            continue
        s = np.clip(st.theta + step, lo, hi) - st.theta
        if not np.any(s):
            break
        trial = model.solve(st.theta + s)
        gain = st.cost - trial.cost
        if gain > 0:
            pred = -(2 * s @ g + s @ H @ s)
            rho = gain / pred if pred > 0 else 0.0
            st = trial
            H, g = model.jacobian(st)
            lam *= max(1 / 3, 1 - (2 * rho - 1) ** 3)
            nu = 2.0
            if gain <= ftol * st.cost or np.max(np.abs(s)) < 1e-13:
                break
        else:
            lam, nu = lam * nu, nu * 2
            if lam > 1e16:
                break
    return st


_NEAR_PEAK = np.exp(np.linspace(math.log(0.94), math.log(1.06), 11))
_NEAR_RESIDUAL = np.exp(np.linspace(math.log(0.77), math.log(1.3), 15))
# a mode is kept if it lowers the cost by this many noise variances: for its three parameters by
# chance once in 60 000 (chi-square tail); real modes of a few percent of the rigid body pass
_KEEP = 25.0
_PSEUDO_TOP = 3.0
_REWEIGHT = 2


def _best_atom(model, st, w_cands, grid):
    """The pole (w, z) near the candidates whose columns, added with the others held, lower the
    cost most: r's projection onto them, off the present columns."""
    om = np.concatenate([wc * grid for wc in w_cands])
    zg = model.zeta_grid
    om, ze = np.repeat(om, zg.size), np.tile(zg, om.size)
    q = model.q
    A = (model.columns(om, ze) * model.weight[None, :]).reshape(om.size, q, -1)
    ar = np.stack([_dot_rows(A[:, j], st.r) for j in range(q)], axis=1)                       # (K, q)
    Af = A.view(np.float64)
    G = np.einsum("kin,kjn->kij", Af, Af)                                                       # (K, q, q)
    rough = np.einsum("ki,ki->k", ar, np.linalg.solve(G + 1e-300 * np.eye(q), ar[:, :, None])[:, :, 0])
    top = np.argsort(rough)[-16:]               # projected only where it can matter
    Ba = np.stack([_dot_rows(st.B, A[top, j]) for j in range(q)], axis=2)                     # (p, 16, q)
    Gp = G[top] - np.einsum("pki,pr,rkj->kij", Ba, st.Gi, Ba)
    Gp = Gp + 1e-12 * np.einsum("kii->k", G[top])[:, None, None] * np.eye(q)
    score = np.einsum("ki,ki->k", ar[top], np.linalg.solve(Gp, ar[top][:, :, None])[:, :, 0])
    k = top[int(np.argmax(score))]
    return om[k], ze[k]


def _residual_peaks(f, d, n, spread=1.3):
    """Up to n frequencies where d peaks, at least a factor spread apart."""
    d = d.copy()
    out = []
    for _ in range(n):
        i = int(np.argmax(d))
        if not d[i] > 0:
            break
        out.append(2 * np.pi * f[i])
        d[(f > f[i] / spread) & (f < f[i] * spread)] = 0
    return out


def _with_mode(theta, lo, hi, om, ze, w_nyq=None, zeta_max=0.5):
    """theta and its bounds with a mode (om, ze) in front: its frequency free within a factor
    1.3 (sampled: below Nyquist, where every pole pair is parametrised)."""
    w_lo, w_hi = om / 1.3, om * 1.3
    if w_nyq is not None:
        w_hi = min(w_hi, 0.9999 * w_nyq)
        om = min(om, w_hi)
    return (np.concatenate([[math.log(om), ze], theta]), np.concatenate([[math.log(w_lo), 1e-4], lo]),
            np.concatenate([[math.log(w_hi), zeta_max], hi]))


def _fit_modal(f, p, max_modes, ts=None, delay=0, std=None):
    """Structure and parameters of the modal fit; returns the model and its final state. With
    ``ts`` the FRF is sampled: the model is the zero-order hold's (_SampledModal). With each
    line's ``std`` (a measured FRF), the residual is weighted by 1 / std, the statistical
    weight, and kept so; without it, by 1 / |P| (relative errors), refined from the fit."""
    weight = 1.0 / np.abs(p) if std is None else 1.0 / std
    w = 2 * np.pi * f
    whi = w[-1]
    n_res = 2 * f.size
    if ts is None:
        w_nyq = None
        model = _Modal(w, p, weight)
        # the pseudo-mode above the band: while the structure is searched it alone stands for
        # everything above the band (far up: a constant)
        theta = np.array([math.log(whi * 1.5), 0.02])
        lo = np.array([math.log(whi * 1.02), 0.0])
        hi = np.array([math.log(whi * 50), 0.5])
        pseudo_top = math.log(whi * _PSEUDO_TOP)
    else:
        # sampled: every pole pair is parametrised below Nyquist (a mode above it has the poles
        # of its alias there); the pseudo-mode is a pole pair in the top half of the band,
        # for the aliases and the hold's shape of what lies above
        w_nyq = math.pi / ts
        model = _SampledModal(w, p, weight, ts, delay)
        theta = np.array([math.log(w_nyq * 0.9), 0.1])
        lo = np.array([math.log(w_nyq * 0.3), 1e-4])
        hi = np.array([math.log(w_nyq * 0.9999), model.zeta_max])
        pseudo_top = hi[0]
    room = max(0, (n_res - 16) // 3)                     # keep the fit well overdetermined
    # the visible resonances, most prominent first, each placed where its column lowers the cost
    # most with the others held; then all of them together
    st = model.solve(theta)
    for fr, _ in sorted(_resonances(f, p, std), key=lambda x: -x[1])[:min(max_modes, room)]:
        om, ze = _best_atom(model, st, [2 * np.pi * fr], _NEAR_PEAK)
        theta, lo, hi = _with_mode(theta, lo, hi, om, ze, w_nyq, model.zeta_max)
        st = model.solve(theta)
    st = _levenberg_marquardt(model, st.theta, lo, hi)
    # then modes where the residual (relative to the rigid body) peaks, while they pay
    while st.om.size - 1 < min(max_modes, room):
        dof = n_res - (st.theta.size + st.x.size)
        if st.cost / dof < 1e-16:                        # exact data: nothing left to model
            break
        cands = _residual_peaks(f, np.abs(st.r) / model.weight * w * w, 3)
        om, ze = _best_atom(model, st, cands, _NEAR_RESIDUAL)
        t_theta, t_lo, t_hi = _with_mode(st.theta, lo, hi, om, ze, w_nyq, model.zeta_max)
        trial = _levenberg_marquardt(model, t_theta, t_lo, t_hi)
        if not st.cost - trial.cost > _KEEP * trial.cost / (n_res - (trial.theta.size + trial.x.size)):
            break
        st, lo, hi = trial, t_lo, t_hi
    # final structure above the band: the pseudo-mode within a few times the top of the band (it
    # carries the nearest modes there), and a constant for the compliance of those further up. A
    # pseudo-mode far up and a constant would be one degenerate pair; the pseudo-mode alone
    # cannot carry two modes above the band (it then biases delta by several sigma). The
    # constant joins only now: searched with it, noise would rather be fitted as modes.
    model.const = True
    hi = hi.copy()
    hi[-2] = pseudo_top
    model.set_weight(model.weight)
    st = _levenberg_marquardt(model, np.minimum(st.theta, hi), lo, hi)
    for _ in range(_REWEIGHT if std is None else 0):
        # weights from the fit, not from the data: 1/|P_measured| correlates with the noise
        # (a line that the noise made small weighs more) and biases m by twice the relative
        # noise variance: +2.1e-4 on the reference axis at 1 % noise, half its sigma
        model.set_weight(model.weight / np.abs(model.b - st.r))
        st = _levenberg_marquardt(model, st.theta, lo, hi)
    order = np.argsort(st.theta[0::2])                       # modes by frequency
    return model, model.solve(st.theta[np.stack([2 * order, 2 * order + 1], axis=1).ravel()], refine=True)


def _modal_covariance(model, st):
    """Covariance of the linear coefficients (1/m, compliances), linearised over all parameters.

    The nonlinear parameters count as free even where they ended on a bound: a bound is not
    information, and holding such a parameter fixed (a pseudo-mode at the end of its range,
    a damping at zero) hides its share of the uncertainty. s^2 = cost / (2N - parameters).
    """
    dc, _, V = model._moved(st)
    J = np.concatenate([V, st.B])
    dof = max(1, 2 * model.w.size - J.shape[0])
    cov = st.cost / dof * _pinv_sym(_dot_rows(J, J))
    n = dc.shape[0]
    return cov[n:, n:]


def fit_frf(frf: FRF, band=None, *, method: str = "modal", max_modes: int = 8) -> FrfFit:
    """Mass and snap gain from a measured FRF (see the module docstring for the methods).

    Parameters
    ----------
    frf : FRF or path
        The measured response, force [N] to position [m], or the CSV file to read it from
        (:func:`read_frf`).
    band : (float, float), optional
        Frequencies to use [Hz]; default: the whole FRF (modal) or an automatic low band
        (lowfreq: up to a fifth of the first resonance, at most 100 Hz, at least 8 lines).
    method : {"modal", "lowfreq"}
        The fit (module docstring).
    max_modes : int
        Most resonances the modal fit takes from the band (the pseudo-mode not counted).

    Returns
    -------
    FrfFit
        A SnapffWarning is issued when the relative uncertainty of delta exceeds 5 %.

    Raises
    ------
    SnapffError
        The band shows no rigid body: Re(-1/(w^2 P)) is not positive below half the first
        resonance (a sign or unit error), or no line lies there.
    InputError
        A bad ``band``, ``method`` or ``max_modes``; fewer than 8 lines in the band; for
        ``lowfreq`` without ``band``, fewer than 8 lines below half the first resonance.
    """
    check_choice("method", method, ("modal", "lowfreq"))
    max_modes = check_int("max_modes", max_modes, lo=0)
    if isinstance(frf, (str, Path)):
        frf = read_frf(frf)
    elif not isinstance(frf, FRF):
        raise InputError(f"frf = {show(frf)} is not a snapff.FRF or the path of an FRF file")
    notes = []
    if method == "lowfreq" and band is None:
        band = _lowfreq_band(frf, notes)
    sel, bhz = _band(frf, band)
    f, p = frf.freq_hz[sel], frf.response[sel]
    std = None if frf.std is None or not np.all(frf.std[sel] > 0) else frf.std[sel]
    _check_rigid_body(f, p)
    if method == "lowfreq":
        return _checked(_fit_lowfreq(f, p, bhz), notes)

    model, st = _fit_modal(f, p, max_modes, frf.ts, frf.delay, std)
    g = float(st.x[0])
    if not g > 0:
        raise SnapffError(f"the modal fit finds no rigid body in the band (1/m = {g:.3g} 1/kg)")
    m = 1.0 / g
    idx = model.compliance_index(st.om.size)           # compliances: modes, pseudo-mode, constant
    c = st.x[idx]
    delta = -float(np.sum(c)) * m * m
    cov = _modal_covariance(model, st)
    grad_m = np.zeros(st.x.size)
    grad_m[0] = -m * m
    grad_d = np.zeros(st.x.size)
    grad_d[idx] = -m * m
    grad_d[0] = 2 * float(np.sum(c)) * m ** 3
    m_std = math.sqrt(max(float(grad_m @ cov @ grad_m), 0.0))
    d_std = math.sqrt(max(float(grad_d @ cov @ grad_d), 0.0))
    modes = model.modes(st, m, np.sqrt(np.maximum(np.diag(cov)[idx[:st.om.size]], 0.0)))
    c0, c0_std = float(c[-1]), math.sqrt(max(float(cov[idx[-1], idx[-1]]), 0.0))
    if abs(c0) > 2 * c0_std and abs(c0 * m * m) > 0.01 * abs(delta):
        notes.append(f"modes far above the band add a constant compliance {c0:.3g} m/N "
                     f"({-c0 * m * m / delta:.0%} of delta)")
    if st.om.size == 1:
        notes.append("no resonance in the band: delta rests on the terms above the band alone")
    p_fit = (model.b - st.r) / model.weight
    rms = float(np.sqrt(np.mean(np.abs(p_fit / p - 1) ** 2)))
    if std is not None:
        chi2 = float(np.mean(np.abs(p - p_fit) ** 2 / std ** 2))
        if chi2 > 4 and rms > 1e-9:       # (noise-free data: std and misfit are both rounding)
            notes.append(f"the fit does not describe the data: its misfit is {math.sqrt(chi2):.3g} times the lines' "
                         "standard deviation (a mode the fit lacks, a nonlinearity, a wrong delay)")
    return _checked(FrfFit(m, delta, m_std, d_std, bhz, "modal", modes, rms, freq_hz=f, fitted=p_fit), notes)


def _lowfreq_band(frf, notes):
    """Up to a fifth of the first resonance (at most 100 Hz), where the cubic is exact to 1e-4;
    if that holds fewer than 8 lines, the lowest 8 as long as they stay below half of it."""
    f = frf.freq_hz
    f_res = _first_resonance(f, frf.response)
    top = min(100.0, f_res / 5) if f_res is not None else float(f[-1])
    if np.count_nonzero(f <= top) < 8:
        top = float(f[7])
        if f_res is not None and not top < 0.5 * f_res:
            raise InputError(f"the lowfreq fit needs 8 lines below half the first resonance ({f_res:g} Hz) and "
                             f"the FRF has {np.count_nonzero(f < 0.5 * f_res)}: use method='modal', "
                             "or measure from lower frequencies")
        notes.append(f"the band reaches {top / f_res:.2f} of the first resonance ({f_res:g} Hz), above the "
                     "fifth where the cubic is exact: the next terms of the series bias delta")
    return float(f[0]), top


def _fit_lowfreq(f, p, bhz):
    w = 2 * np.pi * f
    y = np.real(-1.0 / (w * w * p))
    wref = w[-1]
    x = (w / wref) ** 2
    # the noise on y is about m times the relative noise of P: equal weights
    X = np.stack([np.ones_like(x), -x, x * x, x ** 3])
    Gi = _pinv_sym(np.einsum("in,jn->ij", X, X), rcond=1e-15)
    coef = Gi @ np.einsum("in,n->i", X, y)
    coef = coef + Gi @ np.einsum("in,n->i", X, y - np.einsum("in,i->n", X, coef))
    resid = y - np.einsum("in,i->n", X, coef)
    cov = float(np.einsum("n,n->", resid, resid)) / max(1, x.size - 4) * Gi
    m, delta = float(coef[0]), float(coef[1] / wref ** 2)
    if not m > 0:
        raise SnapffError(f"the low-frequency fit finds no rigid body in the band (m = {m:.3g} kg)")
    return FrfFit(m, delta, math.sqrt(max(cov[0, 0], 0.0)), math.sqrt(max(cov[1, 1], 0.0)) / wref ** 2, bhz,
                  "lowfreq", rms_relative_error=float(np.sqrt(np.mean((resid / m) ** 2))))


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
                  fit.modes, fit.rms_relative_error, tuple(notes), fit.freq_hz, fit.fitted)
