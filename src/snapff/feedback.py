"""Feedback design: PD with lead and a second-order low-pass, discretised, with margins.

``C(s) = K (1 + s/wz) / (1 + s/wp) * wl^2 / (s^2 + 2 zl wl s + wl^2)``, wz = wc/r, wp = wc r,
each factor Tustin-discretised into one second-order section, and K set so that the
discrete loop gain |C P| is exactly 1 at the crossover frequency.
"""

from __future__ import annotations

import math
import warnings
from dataclasses import dataclass, field

import numpy as np

from . import _core
from .checks import as_real_array, check_int, check_real
from .errors import InputError, SnapffWarning, StabilityError
from .lti import state_space
from .plant import DiscretePlant, ModalPlant, as_discrete

__all__ = ["Controller", "Margins", "pd_lowpass", "loop_margins"]


def _check_sos(sos) -> np.ndarray:
    s = np.array(as_real_array("sos", sos), copy=True)
    if s.ndim != 2 or s.shape[1] != 6 or s.shape[0] < 1:
        raise InputError(f"sos must have shape (n_sections >= 1, 6) with rows b0 b1 b2 1 a1 a2; got {s.shape}")
    if not np.all(np.isfinite(s)):
        raise InputError("sos has a non-finite coefficient")
    if np.any(s[:, 3] == 0):
        raise InputError("sos has a section with a0 = 0")
    s[:, :3] /= s[:, 3:4]
    s[:, 4:] /= s[:, 3:4]
    s[:, 3] = 1.0
    s.setflags(write=False)
    return s


@dataclass(frozen=True)
class Margins:
    """Robustness of a discrete loop L = C P (z^-d).

    Attributes
    ----------
    crossover_hz : float
        First frequency where |L| = 1 [Hz].
    sensitivity_peak_db : float
        max |S|, S = 1/(1 + L) [dB]; ``sensitivity_peak_hz`` where it is.
    modulus_margin : float
        1 / max |S| (distance of L from -1).
    gain_margin_db : float
        Smallest -20 log10 |L| where the phase crosses -180 deg with |L| < 1 (inf if none).
    phase_margin_deg : float
        Smallest 180 + angle(L) at the |L| = 1 crossings [deg].
    stable : bool
        All closed-loop poles strictly inside the unit circle.
    spectral_radius : float
        Largest |closed-loop pole|.
    """

    crossover_hz: float
    sensitivity_peak_db: float
    sensitivity_peak_hz: float
    modulus_margin: float
    gain_margin_db: float
    gain_margin_hz: float
    phase_margin_deg: float
    phase_margin_hz: float
    stable: bool
    spectral_radius: float

    def as_dict(self) -> dict:
        """The margins as plain floats (``stable`` a bool), as the CLI's JSON prints them; an
        infinite margin (no crossing) is None (JSON null: JSON has no infinity)."""
        return {k: (bool(v) if k == "stable" else (float(v) if math.isfinite(v) else None))
                for k, v in self.__dict__.items()}


@dataclass(frozen=True, eq=False)
class Controller:
    """A discrete feedback controller as second-order sections, error [m] to force [N].

    Attributes
    ----------
    sos : ndarray, shape (n_sections, 6)
        Rows ``b0 b1 b2 1 a1 a2`` (scipy.signal layout), the gain folded in.
    ts : float
        Sample time [s].
    margins : Margins or None
        Filled in by :func:`pd_lowpass` for the plant it was designed on.
    design : dict
        The design parameters, for the record.
    """

    sos: np.ndarray
    ts: float
    margins: Margins | None = None
    design: dict = field(default_factory=dict)
    # the rows as the core takes them (b0 b1 b2 a1 a2), made once
    _core_sos: np.ndarray = field(init=False, repr=False, compare=False)

    def __post_init__(self):
        sos = _check_sos(self.sos)
        core = np.ascontiguousarray(sos[:, [0, 1, 2, 4, 5]])
        core.setflags(write=False)
        object.__setattr__(self, "sos", sos)
        object.__setattr__(self, "_core_sos", core)
        object.__setattr__(self, "ts", check_real("ts", self.ts, lo=0, lo_open=True, unit="s"))

    def frf(self, freq_hz) -> np.ndarray:
        """C(e^{j w ts}) [N/m] at ``freq_hz``.

        Parameters
        ----------
        freq_hz : array_like
            Frequencies [Hz], any shape.
        """
        f = as_real_array("freq_hz", freq_hz, "Hz")
        zi = np.exp(-2j * np.pi * f * self.ts)
        h = np.ones(f.shape, dtype=complex)
        for b0, b1, b2, _, a1, a2 in self.sos:
            h = h * (b0 + b1 * zi + b2 * zi * zi) / (1 + a1 * zi + a2 * zi * zi)
        return h

    def matrices(self):
        """State space (A, B, C, D) of the cascade (transposed direct form II per section)."""
        n = 2 * self.sos.shape[0]
        a = np.zeros((n, n))
        b = np.zeros((n, 1))
        c = np.zeros((1, n))
        d = np.zeros((1, 1))
        # input of section i = output of section i-1 = c_prev x + d_prev u
        cin = np.zeros((1, n))
        din = 1.0
        for i, (b0, b1, b2, _, a1, a2) in enumerate(self.sos):
            j = 2 * i
            # x+ = [[-a1, 1], [-a2, 0]] x + [b1 - a1 b0, b2 - a2 b0] v ; y = x1 + b0 v
            a[j:j + 2, :] += np.outer([b1 - a1 * b0, b2 - a2 * b0], cin[0])
            a[j:j + 2, j:j + 2] += [[-a1, 1.0], [-a2, 0.0]]
            b[j:j + 2, 0] = np.array([b1 - a1 * b0, b2 - a2 * b0]) * din
            cout = b0 * cin
            cout[0, j] += 1.0
            cin, din = cout, b0 * din
        c[:] = cin
        d[0, 0] = din
        return a, b, c, d

    def to_control(self):
        """python-control discrete ``TransferFunction`` (the product of the sections), dt = ts."""
        import control

        tf = control.tf([1.0], [1.0], self.ts)
        for b0, b1, b2, _, a1, a2 in self.sos:
            tf = tf * control.tf([b0, b1, b2], [1.0, a1, a2], self.ts)
        return tf

    @classmethod
    def from_control(cls, sys, ts: float | None = None) -> "Controller":
        """A controller from a discrete python-control or scipy LTI (zeros/poles to sections).

        Parameters
        ----------
        sys : control.LTI or scipy.signal.dlti
            Discrete controller, error [m] to force [N].
        ts : float, optional
            Expected sample time [s]; must equal the system's dt when given.
        """
        import scipy.signal as sig

        a, b, c, d, dt = state_space(sys)
        if not dt:
            raise InputError("controller must be discrete (dt > 0); discretise it first, e.g. "
                             "control.sample_system(C, ts, 'tustin')")
        if ts is not None and abs(dt - ts) > 1e-12 * abs(ts):
            raise InputError(f"controller sample time dt = {dt!r} s differs from ts = {ts!r} s")
        z, p, k = sig.ss2zpk(a, b.reshape(-1, 1), c.reshape(1, -1), d)
        sos = sig.zpk2sos(z, p, k, pairing="nearest" if len(z) == len(p) else "keep_odd")
        return cls(sos, dt)

    def with_margins(self, plant, delay: int = 0) -> "Controller":
        """A copy with ``margins`` computed on ``plant``.

        Parameters
        ----------
        plant : ModalPlant, DiscretePlant or LTI
            The plant the loop is closed around.
        delay : int
            Measurement delay [samples].
        """
        return Controller(self.sos, self.ts, loop_margins(self, plant, delay), dict(self.design))


def _tustin_first(b1s, b0s, a1s, a0s, ts):
    """(b1 s + b0)/(a1 s + a0) -> z-domain [b0 b1 0 1 a1 0] by s = (2/ts)(z-1)/(z+1)."""
    k = 2.0 / ts
    nb0, nb1 = b1s * k + b0s, -b1s * k + b0s
    na0, na1 = a1s * k + a0s, -a1s * k + a0s
    return [nb0 / na0, nb1 / na0, 0.0, 1.0, na1 / na0, 0.0]


def _tustin_second(b, a, ts):
    """(b2 s^2 + b1 s + b0)/(a2 s^2 + a1 s + a0) by Tustin, as one section row."""
    k = 2.0 / ts
    def disc(c2, c1, c0):
        return (c2 * k * k + c1 * k + c0, 2 * c0 - 2 * c2 * k * k, c2 * k * k - c1 * k + c0)
    nb = disc(*b)
    na = disc(*a)
    return [nb[0] / na[0], nb[1] / na[0], nb[2] / na[0], 1.0, na[1] / na[0], na[2] / na[0]]


def pd_lowpass(plant, crossover_hz: float, ts: float | None = None, *, lead_ratio: float = 3.0,
               lowpass_hz: float | None = None, lowpass_damping: float = 0.5, delay: int = 0,
               max_sensitivity_db: float | None = None) -> Controller:
    """PD feedback with lead and a second-order low-pass, tuned to a crossover frequency.

    Parameters
    ----------
    plant : ModalPlant, DiscretePlant or LTI
        The axis, force [N] to position [m].
    crossover_hz : float
        Desired 0 dB crossover of the loop gain [Hz]; |L| = 1 there exactly.
    ts : float, optional
        Sample time [s] (taken from a discrete plant when omitted).
    lead_ratio : float
        Lead zero at crossover/lead_ratio, pole at crossover*lead_ratio (> 1).
    lowpass_hz : float, optional
        Low-pass corner [Hz], default 5 x crossover; must stay below Nyquist.
    lowpass_damping : float
        Low-pass damping, > 0.
    delay : int
        Measurement delay [samples] included in the loop for the margins.
    max_sensitivity_db : float, optional
        If given, a design whose sensitivity peak exceeds it raises ``StabilityError``.

    Returns
    -------
    Controller
        With ``margins`` of the loop on ``plant``.

    Raises
    ------
    StabilityError
        The closed loop is unstable (or exceeds ``max_sensitivity_db``).

    Examples
    --------
    >>> import snapff
    >>> axis = snapff.ModalPlant(10.0, [snapff.Mode(600, 0.02, 1)])
    >>> c = snapff.pd_lowpass(axis, 80.0, 0.25e-3)
    >>> round(c.margins.crossover_hz, 6), c.margins.stable
    (80.0, True)
    """
    dplant = as_discrete(plant, ts)
    ts = dplant.ts
    nyq = 0.5 / ts
    fc = check_real("crossover_hz", crossover_hz, lo=0, lo_open=True, unit="Hz")
    if not fc < nyq:
        raise InputError(f"crossover_hz = {fc:g} is not below the Nyquist frequency 0.5 / ts = {nyq:g} Hz "
                         f"(ts = {ts:g} s): lower the crossover or the sample time")
    r = check_real("lead_ratio", lead_ratio, lo=1, lo_open=True)
    if lowpass_hz is None:
        fl = 5 * fc
        if not fl < nyq:
            raise InputError(f"the default low-pass, 5 x crossover_hz = {fl:g} Hz, is not below the Nyquist "
                             f"frequency {nyq:g} Hz (ts = {ts:g} s): give lowpass_hz below it, or lower the crossover")
    else:
        fl = check_real("lowpass_hz", lowpass_hz, lo=0, lo_open=True, unit="Hz")
        if not fl < nyq:
            raise InputError(f"lowpass_hz = {fl:g} is not below the Nyquist frequency 0.5 / ts = {nyq:g} Hz "
                             f"(ts = {ts:g} s)")
    zl = check_real("lowpass_damping", lowpass_damping, lo=0, lo_open=True)
    delay = check_int("delay", delay, lo=0, hi=_core.MAX_DELAY, unit="samples")
    if max_sensitivity_db is not None:
        max_sensitivity_db = check_real("max_sensitivity_db", max_sensitivity_db, lo=0, lo_open=True, unit="dB")
    if isinstance(plant, ModalPlant):
        low = [m.freq_hz for m in plant.modes if m.freq_hz <= fc]
        if low:
            warnings.warn(f"mode(s) at {', '.join(f'{f:g}' for f in low)} Hz lie at or below the crossover "
                          f"{fc:g} Hz: a PD on the rigid body assumes the modes well above the bandwidth",
                          SnapffWarning, stacklevel=2)
    wc, wl = 2 * np.pi * fc, 2 * np.pi * fl
    wz, wp = wc / r, wc * r
    lead = _tustin_first(1 / wz, 1.0, 1 / wp, 1.0, ts)
    low = _tustin_second((0.0, 0.0, wl * wl), (1.0, 2 * zl * wl, wl * wl), ts)
    unit = Controller(np.array([lead, low]), ts)
    l0 = unit.frf(fc) * dplant.frf(fc) * np.exp(-2j * np.pi * fc * ts * delay)
    k = 1.0 / abs(l0)
    sos = np.array([lead, low])
    sos[0, :3] *= k
    design = dict(crossover_hz=fc, lead_ratio=r, lowpass_hz=fl, lowpass_damping=zl, delay=delay, gain=k)
    ctrl = Controller(sos, ts, None, design)
    m = loop_margins(ctrl, dplant, delay)
    if not m.stable:
        raise StabilityError(f"PD design at crossover {fc:g} Hz gives an unstable closed loop "
                             f"(largest pole |z| = {m.spectral_radius:.6g} >= 1); lower the crossover "
                             "or move the low-pass up")
    if max_sensitivity_db is not None and m.sensitivity_peak_db > max_sensitivity_db:
        raise StabilityError(f"sensitivity peak {m.sensitivity_peak_db:.2f} dB at {m.sensitivity_peak_hz:.1f} Hz "
                             f"exceeds max_sensitivity_db = {max_sensitivity_db:g} dB")
    return Controller(sos, ts, m, design)


def _closed_loop_poles(ctrl: Controller, dplant: DiscretePlant, delay: int) -> np.ndarray:
    """Poles of the loop with r = 0: plant, controller and a ``delay``-sample measurement line."""
    ap, bp, cp, _ = dplant.matrices()
    ac, bc, cc, dc = ctrl.matrices()
    npl, nc = ap.shape[0], ac.shape[0]
    n = npl + nc + delay
    a = np.zeros((n, n))
    a[:npl, :npl] = ap
    a[npl:npl + nc, npl:npl + nc] = ac
    meas = np.zeros((1, n))            # the measurement the controller sees, as a row
    if delay == 0:
        meas[0, :npl] = cp[0]
    else:
        a[npl + nc, :npl] = cp[0]      # w1+ = y, w2+ = w1, ..., the controller sees w_d
        for i in range(1, delay):
            a[npl + nc + i, npl + nc + i - 1] = 1.0
        meas[0, n - 1] = 1.0
    u_row = np.zeros((1, n))           # u = C_c x_c + D_c e_m with e_m = -meas
    u_row[0, npl:npl + nc] = cc[0]
    u_row -= dc[0, 0] * meas
    a[:npl, :] += bp @ u_row
    a[npl:npl + nc, :] -= bc @ meas
    return np.linalg.eigvals(a)


def loop_margins(controller: Controller, plant, delay: int = 0) -> Margins:
    """Margins and stability of the discrete loop ``L = C P z^-delay`` (see :class:`Margins`).

    Parameters
    ----------
    controller : Controller
        Feedback C(z).
    plant : ModalPlant, DiscretePlant or LTI
        The plant, discretised at the controller's sample time.
    delay : int
        Measurement delay [samples].

    Returns
    -------
    Margins
    """
    import scipy.optimize

    if not isinstance(controller, Controller):
        raise InputError(f"controller = {controller!r:.60} is not a snapff.Controller")
    delay = check_int("delay", delay, lo=0, hi=_core.MAX_DELAY, unit="samples")
    dplant = as_discrete(plant, controller.ts)
    ts = controller.ts
    nyq = 0.5 / ts

    def loop(f):
        f = np.asarray(f, dtype=np.float64)
        return controller.frf(f) * dplant.frf(f) * np.exp(-2j * np.pi * f * ts * delay)

    f = np.geomspace(nyq * 1e-5, nyq * (1 - 1e-9), 40000)
    lg = loop(f)
    mag = np.abs(lg)

    def refine(fun, i):
        return scipy.optimize.brentq(lambda x: fun(np.exp(x)), np.log(f[i]), np.log(f[i + 1]), xtol=1e-14, rtol=1e-15)

    cross = np.flatnonzero(np.diff(np.sign(mag - 1.0)) != 0)
    fcs = [float(np.exp(refine(lambda x: abs(loop(x)) - 1.0, i))) for i in cross]
    pms = [(float(np.degrees(np.angle(-loop(x)))), x) for x in fcs]
    if pms:
        pm, pm_f = min(pms, key=lambda t: t[0])
    else:
        pm, pm_f = float("inf"), float("nan")
    im = lg.imag
    phase_x = np.flatnonzero((np.diff(np.sign(im)) != 0) & (lg.real[:-1] < 0))
    gms = []
    for i in phase_x:
        x = float(np.exp(refine(lambda y: loop(y).imag, i)))
        lx = loop(x)
        if lx.real < 0 and abs(lx) < 1:
            gms.append((-20 * np.log10(abs(lx)), x))
    gm, gm_f = min(gms) if gms else (float("inf"), float("nan"))
    s = 1.0 / np.abs(1.0 + lg)
    i = int(np.argmax(s))
    lo, hi = f[max(i - 1, 0)], f[min(i + 1, f.size - 1)]
    res = scipy.optimize.minimize_scalar(lambda x: -1.0 / abs(1.0 + loop(x)), bounds=(lo, hi), method="bounded",
                                         options={"xatol": 1e-9 * hi})
    s_peak, s_f = (-res.fun, res.x) if -res.fun > s[i] else (s[i], f[i])
    poles = _closed_loop_poles(controller, dplant, delay)
    rho = float(np.max(np.abs(poles)))
    return Margins(
        crossover_hz=fcs[0] if fcs else float("nan"),
        sensitivity_peak_db=float(20 * np.log10(s_peak)),
        sensitivity_peak_hz=float(s_f),
        modulus_margin=float(1.0 / s_peak),
        gain_margin_db=float(gm),
        gain_margin_hz=float(gm_f),
        phase_margin_deg=float(pm),
        phase_margin_hz=float(pm_f),
        stable=bool(rho < 1.0),
        spectral_radius=rho,
    )
