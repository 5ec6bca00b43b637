"""Feedback design: PD with lead and a second-order low-pass, discretised, with margins.

``C(s) = K (1 + s/wz) / (1 + s/wp) * wl^2 / (s^2 + 2 zl wl s + wl^2)``, wz = wc/r, wp = wc r,
each factor Tustin-discretised into one second-order section, and K set so that the
discrete loop gain |C P| is exactly 1 at the crossover frequency.

The computations are the core's design library (``core/include/snapff/design.h``), the one
the page runs too: the design, the controller's frequency response, the margins and the
closed-loop poles (eigenvalues of the loop's state matrix). This module checks the inputs,
names what is wrong and wraps the results.
"""

from __future__ import annotations

import math
import warnings
from dataclasses import dataclass, field

import numpy as np

from . import _core, messages
from .checks import as_real_array, check_int, check_real
from .errors import CoreError, InputError, SnapffWarning, StabilityError
from .lti import state_space
from .plant import DiscretePlant, ModalPlant, as_discrete

__all__ = ["Controller", "Margins", "pd_lowpass", "loop_margins", "closed_loop_poles"]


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
        flat = np.ascontiguousarray(f, dtype=np.float64).ravel()
        h = np.empty(flat.size, dtype=complex)
        _core.sos_frf(self._core_sos, flat, self.ts, h.view(np.float64))
        return h.reshape(f.shape)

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


def pd_lowpass(plant, crossover_hz: float, ts: float | None = None, *, lead_ratio: float = 3.0,
               lowpass_hz: float | None = None, lowpass_damping: float = 0.5, delay: int = 0,
               max_sensitivity_db: float | None = None, integrator_hz: float | None = None) -> Controller:
    """PD feedback with lead and a second-order low-pass, tuned to a crossover frequency; with
    ``integrator_hz``, a PID: the integrator (s + wi) / s between them, which removes the
    steady error a constant force (friction, gravity) leaves under the PD.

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
    integrator_hz : float, optional
        The integrator's corner wi / 2 pi [Hz], 0 < f < crossover_hz (a fifth to a tenth of it
        is usual); default none, the paper's PD.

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
        raise InputError(messages.NYQUIST.format(name="crossover_hz", freq=fc, nyq=nyq, ts=ts))
    r = check_real("lead_ratio", lead_ratio, lo=1, lo_open=True)
    if lowpass_hz is None:
        fl = 5 * fc
        if not fl < nyq:
            raise InputError(messages.DEFAULT_LOWPASS.format(freq=fl, nyq=nyq, ts=ts))
    else:
        fl = check_real("lowpass_hz", lowpass_hz, lo=0, lo_open=True, unit="Hz")
        if not fl < nyq:
            raise InputError(messages.NYQUIST_LOWPASS.format(name="lowpass_hz", freq=fl, nyq=nyq, ts=ts))
    zl = check_real("lowpass_damping", lowpass_damping, lo=0, lo_open=True)
    delay = check_int("delay", delay, lo=0, hi=_core.MAX_DELAY, unit="samples")
    if max_sensitivity_db is not None:
        max_sensitivity_db = check_real("max_sensitivity_db", max_sensitivity_db, lo=0, lo_open=True, unit="dB")
    fi = 0.0 if integrator_hz is None else check_real("integrator_hz", integrator_hz, lo=0, hi=fc, lo_open=True,
                                                      hi_open=True, unit="Hz")
    if isinstance(plant, ModalPlant):
        low = [m.freq_hz for m in plant.modes if m.freq_hz <= fc]
        if low:
            warnings.warn(f"mode(s) at {', '.join(f'{f:g}' for f in low)} Hz lie at or below the crossover "
                          f"{fc:g} Hz: a PD on the rigid body assumes the modes well above the bandwidth",
                          SnapffWarning, stacklevel=2)
    _check_capacity(dplant)
    try:
        rows, k = _core.design_pd(dplant.blocks, ts, fc, r, fl, zl, delay, fi)
    except CoreError as exc:   # the plant's response at the crossover is zero or not finite
        raise StabilityError(f"no finite PD gain at crossover {fc:g} Hz: the plant's response there "
                             f"is zero or not finite ({exc})") from None
    sos = np.array([[b0, b1, b2, 1.0, a1, a2] for b0, b1, b2, a1, a2 in rows])
    design = dict(crossover_hz=fc, lead_ratio=r, lowpass_hz=fl, lowpass_damping=zl, delay=delay, gain=k,
                  integrator_hz=integrator_hz)
    ctrl = Controller(sos, ts, None, design)
    m = loop_margins(ctrl, dplant, delay)
    if not m.stable:
        raise StabilityError(messages.UNSTABLE.format(fc=fc, rho=m.spectral_radius))
    if max_sensitivity_db is not None and m.sensitivity_peak_db > max_sensitivity_db:
        raise StabilityError(messages.SENSITIVITY.format(db=m.sensitivity_peak_db, hz=m.sensitivity_peak_hz,
                                                         limit=max_sensitivity_db))
    return Controller(sos, ts, m, design)


def _check_capacity(dplant: DiscretePlant, controller: "Controller | None" = None) -> None:
    """The loop must be one the core simulates: at most its blocks and sections."""
    nb = dplant.blocks.shape[0]
    if nb > _core.PLANT_MAX_BLOCKS:
        raise InputError(f"the plant has {nb} blocks (rigid body and modes); the core's loop holds at most "
                         f"{_core.PLANT_MAX_BLOCKS} (SF_PLANT_MAX_BLOCKS)")
    if controller is not None and controller.sos.shape[0] > _core.SOS_MAX_SECTIONS:
        raise InputError(f"the controller has {controller.sos.shape[0]} sections; the core's loop holds at most "
                         f"{_core.SOS_MAX_SECTIONS} (SF_SOS_MAX_SECTIONS)")


def _loop(controller, plant, delay) -> tuple:
    """The checked loop of closed_loop_poles and loop_margins: (discrete plant, delay)."""
    if not isinstance(controller, Controller):
        raise InputError(f"controller = {controller!r:.60} is not a snapff.Controller")
    delay = check_int("delay", delay, lo=0, hi=_core.MAX_DELAY, unit="samples")
    dplant = as_discrete(plant, controller.ts)
    _check_capacity(dplant, controller)
    return dplant, delay


def closed_loop_poles(controller: Controller, plant, delay: int = 0) -> np.ndarray:
    """The closed-loop poles of the loop ``L = C P z^-delay``: the eigenvalues of its state
    matrix (plant, controller and a ``delay``-sample measurement line, r = 0), computed by the
    core (balancing, Hessenberg reduction, Francis QR; no characteristic polynomial).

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
    ndarray of complex, shape (2 n_blocks + 2 n_sections + delay,)
    """
    dplant, delay = _loop(controller, plant, delay)
    n = 2 * dplant.blocks.shape[0] + 2 * controller.sos.shape[0] + delay
    out = np.empty(n, dtype=complex)
    _core.loop_poles(dplant.blocks, controller._core_sos, delay, controller.ts, out.view(np.float64))
    return out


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
    dplant, delay = _loop(controller, plant, delay)
    return Margins(**_core.loop_margins(dplant.blocks, controller._core_sos, delay, controller.ts))
