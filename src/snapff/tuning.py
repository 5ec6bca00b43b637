"""Tuning the mass and delta on the machine from measured servo errors (the paper's
section V: "delta may be tuned to cancel residual servo errors during jerk phase").

The feedforward of Fig. 8 is f = m a_d + delta s_d, with a_d the (delayed) acceleration
setpoint and s_d its snap by backward differences; the position reference does not depend
on (m, delta). The loop is linear, so the servo error of one move is affine in (m, delta):

    e(m, delta) = e(m_k, delta_k) + (m - m_k) phi_m + (delta - delta_k) phi_delta,

with phi the machine's error response to a unit of each feedforward term (-S P a_d and
-S P s_d). The tuner wants the (m, delta) that minimise the error energy sum e^2 of the
move on the machine, whose phi it does not know.

**Instrumental variables.** The model's responses Z = [z_m, z_delta] (the same regressors,
computed on the model) serve as instruments: each update solves Z^T e(m, delta) = 0 for
the parameters,

    theta_{k+1} = theta_k - M^-1 Z^T e_k,     M = Z^T Phi (2 x 2),

where e_k is the measured error of trial k. Z is computed, not measured, so it is
independent of the sensor noise: E[Z^T n] = 0 and the update is unbiased under noise (the
noise enters only through Z^T n, a projection on two directions). M starts as Z^T Z (the
model) and is re-estimated from the trials themselves: Z^T (e_j - e_0) = M (theta_j -
theta_0), a 2 x 2 fit of noise-reduced projections, which makes the fixed point the
machine's and not the model's. Its solution, Z^T e = 0, is the machine's least-squares
optimum up to the part of the residual error that Z and Phi weight differently; on the
reference axis with modes 15 % low and damping doubled that is 2e-7 in m and 8e-4 in delta.
A move that excites the modes hard (a 3rd-order profile: snap impulses) leaves a large
residual, and delta can then land some 10 % from the energy optimum, along a direction in
which the error hardly changes (energy +4 %, the same peak, on that machine).

The uncertainty of a step is that of Z^T n: cov = M^-1 C M^-T, with C from the noise's
autocovariance, estimated on the rest samples before the move (where the measured error is
the filtered sensor noise alone). Steps are bounded (a trust region on each parameter).

**A trace is checked before it is believed** (``Tuner._examine``). The model's error at
other values, c + Z beta, fitted to the trace, says what machine the trace shows: its mass
(the model's plus the offset beta implies at the stated values) and its delta. A trace is
refused, with the likely cause named, when that machine cannot be (a negative mass: an error
recorded as y - r), is further from the model than ``max_mass_offset`` (a feedforward column
or the error off by a factor, other units; or a machine that far, for which the tolerance is
widened), has delta of the other sign than eq. 10 while its mass agrees (y - r), peaks above
100 times the move's error with no feedforward (not metres), or leaves much of itself
unexplained (another move). A time shift between trace and move (a scope's trigger offset)
is found by moving the trace sample by sample against the model's errors and its response
to a heavier machine (which looks like a delay otherwise), and moved back with a warning.
Nothing is updated by a refused trace.
"""

from __future__ import annotations

import math
import threading
import warnings
from dataclasses import dataclass, field

import numpy as np

from .checks import as_real_array, check_int, check_real, check_signal, show
from .errors import InputError, SnapffWarning
from .memory import check_memory
from .feedback import Controller
from .feedforward import TERMS, FeedforwardSignals, SnapFeedforward, check_gains, feedforward_signals, inverse_expansion
from .plant import ModalPlant
from .setpoint import Profile
from .simulate import Friction, simulate

__all__ = ["Tuner", "TuningStep", "tune", "tune_from_trials", "demo", "TuningDemo", "reference_machine", "MACHINE_ERRORS",
           "carry", "carry_demo", "CarryDemo", "CarryRow", "move_optimum", "other_moves", "DEMO_FRICTION", "FRICTION_TERMS"]

#: The simulated machine to tune against: the model with its mass +5 %, every mode
#: frequency -15 %, damping doubled, and 1 nm RMS sensor noise.
MACHINE_ERRORS = {"mass": 1.05, "freq": 0.85, "damping": 2.0, "noise_std": 1e-9}


def reference_machine(model: ModalPlant) -> ModalPlant:
    """The machine of :data:`MACHINE_ERRORS` for a model (its noise is the simulation's).

    Parameters
    ----------
    model : ModalPlant
        The model the machine differs from.
    """
    if not isinstance(model, ModalPlant):
        raise InputError(f"model = {show(model)} is not a snapff.ModalPlant")
    e = MACHINE_ERRORS
    return model.scaled(e["mass"], e["freq"], e["damping"])


@dataclass(frozen=True)
class TuningStep:
    """The result of one update (or of a one-shot estimate).

    Attributes
    ----------
    mass, snap_gain : float
        The new m [kg] and delta [kg s^2].
    mass_std, snap_gain_std : float
        Their standard deviations from the sensor noise alone [kg], [kg s^2] (0 without
        noise). A model unlike the machine adds a bias that they do not cover: one shot
        (:func:`tune`) lands a few % from the machine's optimum in delta; the iteration
        removes it up to the small gap between Z^T e = 0 and the least-squares optimum.
    predicted_peak_error : float
        Peak servo error during the move predicted at the new values [m] (the measured
        error moved along the model's regressors).
    converged : bool
        The step was within twice its uncertainty, or within ``rtol`` of the values.
    trial : int
        Which trial this step used (1 for the first).
    measured_peak_error : float
        Peak measured error during the move of that trial [m].
    fit : float
        Share of that trial's error energy during the move that the model's regressors
        explain (1: all of it).
    noise_std : float
        RMS of the measured error before the move [m]: the sensor noise through the loop.
    limited : bool
        The step was cut to the trust region.
    shift : int
        Samples the trace was late (positive) or early against the move, estimated from the
        trace and corrected before the update (a scope's trigger offset; 0: none).
    gains, gains_std : dict
        The new gain of every tuned term by name (``snapff.feedforward.TERMS``: velocity
        [N s/m], coulomb [N], acceleration [kg], jerk [kg s], snap [kg s^2], offset [N]) and
        its standard deviation from the noise. ``mass`` and ``snap_gain`` are the
        acceleration's and the snap's (tuned, or the values held).
    """

    mass: float
    snap_gain: float
    mass_std: float
    snap_gain_std: float
    predicted_peak_error: float
    converged: bool
    trial: int = 1
    measured_peak_error: float = 0.0
    fit: float = 1.0
    noise_std: float = 0.0
    limited: bool = False
    shift: int = 0
    gains: dict = field(default_factory=dict)
    gains_std: dict = field(default_factory=dict)

    def as_dict(self) -> dict:
        """The fields as plain numbers, as ``snapff tune --json`` prints them."""
        return {k: (bool(v) if isinstance(v, (bool, np.bool_)) else dict(v) if isinstance(v, dict) else v)
                for k, v in self.__dict__.items()}


@dataclass(eq=False)
class _Regressors:
    """What the tuner knows of the move: the feedforward's terms, the reference, and the
    model's responses to each (its instruments)."""

    terms: tuple
    phi: np.ndarray          # (N, n): the force per unit gain of each tuned term
    a_d: np.ndarray          # the force per unit m and per unit delta (Fig. 8's two terms)
    s_d: np.ndarray
    held: np.ndarray         # the force of the terms held at their values
    reference: np.ndarray
    z: np.ndarray            # (N, n): the model's error per unit gain of each tuned term
    c: np.ndarray            # the model's error with the held terms only
    move: slice
    scale: np.ndarray        # typical size of each gain, for the trust region and the fit
    time: np.ndarray
    acceleration: np.ndarray
    lag: int


def _snap_scale(m0: float, d0: float, ts: float) -> float:
    """Typical size of delta: eq. 10's value of the model, or m ts^2 where it is 0."""
    return abs(d0) if d0 != 0 else m0 * ts * ts


def _term_scales(m0: float, d0: float, ts: float, phi: dict, move: slice) -> dict:
    """Typical size of each gain: m and |delta| of the model (as ever), and for the other
    terms the gain whose peak force during the move is the acceleration term's at m."""
    peak_acc = float(np.max(np.abs(phi["acceleration"][move])))
    out = {"acceleration": m0, "snap": _snap_scale(m0, d0, ts)}
    for t in TERMS:
        if t not in out:
            top = float(np.max(np.abs(phi[t][move])))
            out[t] = m0 * peak_acc / top if top > 0 else 1.0
    return out


def _filter(g, ts, delay, coulomb_velocity) -> SnapFeedforward:
    """The core's Fig. 8 filter with the gains g (every term of TERMS by name)."""
    return SnapFeedforward(g["acceleration"], g["snap"], ts, measurement_delay=delay, viscous=g["velocity"],
                           coulomb=g["coulomb"], jerk_gain=g["jerk"], offset=g["offset"],
                           coulomb_velocity=coulomb_velocity)


def _regressors(plant, controller, profile, pre, post, delay, terms=("acceleration", "snap"), held=None,
                coulomb_velocity=0.0) -> _Regressors:
    """(The Tuner has checked that profile is a Profile.)"""
    pre = check_int("pre", pre, lo=16, unit="samples")
    post = check_int("post", post, lo=0, unit="samples")
    s = profile.sample(pre=pre, post=post)
    ts = profile.ts

    def unit(term):
        g = {"acceleration": 0.0, "snap": 0.0, "velocity": 0.0, "coulomb": 0.0, "jerk": 0.0, "offset": 0.0}
        g[term] = 1.0
        ff = _filter(g, ts, delay, coulomb_velocity)
        return ff.process(s.acceleration)[:2], ff.lag

    (a_d, ref), lag = unit("acceleration")
    phi = {"acceleration": a_d}
    for t in TERMS:
        if t != "acceleration":
            phi[t] = unit(t)[0][0]
    held = held or {}
    f_held = np.zeros_like(ref)
    for t, g in held.items():
        if g != 0:
            f_held = f_held + g * phi[t]
    opts = {"delay": delay, "signals": ("error",)}
    c = simulate(plant, controller, ref, f_held, ts=ts, **opts).error
    zero = np.zeros_like(ref)
    z = np.column_stack([simulate(plant, controller, zero, phi[t], ts=ts, **opts).error for t in terms])
    m0, d0, _ = inverse_expansion(plant)
    start = s.move_start + lag
    move = slice(start, start + profile.total_samples)
    scales = _term_scales(m0, d0, ts, phi, move)
    return _Regressors(tuple(terms), np.column_stack([phi[t] for t in terms]), a_d, phi["snap"], f_held, ref, z, c,
                       move, np.array([scales[t] for t in terms]), s.time, s.acceleration, lag)


def _check_terms(terms) -> tuple:
    """The tuned terms as a tuple of TERMS' names, each once."""
    if isinstance(terms, str) or not isinstance(terms, (tuple, list)) or not terms:
        raise InputError(f"terms = {show(terms)} must be a non-empty tuple of terms from {', '.join(TERMS)}")
    bad = [t for t in terms if t not in TERMS]
    if bad:
        raise InputError(f"terms: unknown term(s) {', '.join(map(repr, bad))}; the terms are {', '.join(TERMS)}")
    if len(set(terms)) != len(terms):
        raise InputError(f"terms = {show(terms)} names a term twice")
    return tuple(terms)


def _identifiable(r: _Regressors) -> None:
    """Refuse, naming them, terms this move cannot tell apart: a tuned term whose response
    during the move is zero, or a set whose responses are collinear (the smallest singular
    value of the unit-normed responses below 1e-6 of the largest: no noise level separates
    them)."""
    x = r.z[r.move]
    norms = np.linalg.norm(x, axis=0)
    zero = [t for t, n in zip(r.terms, norms) if not n > 0]
    if zero:
        raise InputError(f"term(s) {', '.join(zero)}: zero on this move (no such feedforward acts during it): "
                         "nothing to tune; leave them out of terms")
    if len(r.terms) < 2:
        return
    _, sv, vt = np.linalg.svd(x / norms, full_matrices=False)
    if sv[-1] < 1e-6 * sv[0]:
        weak = vt[-1]
        names = [t for t, w in zip(r.terms, weak) if abs(w) > 0.2 * np.max(np.abs(weak))]
        raise InputError(f"terms {', '.join(names)} cannot be told apart on this move (their responses are "
                         f"collinear: singular values {sv[-1] / sv[0]:.2g} of the largest): tune them on a move "
                         "that separates them, or hold one")


def _noise_rms(error: np.ndarray, pre: int) -> float:
    """RMS of the error over the first ``pre`` samples (rest before the move: the noise), its
    mean removed."""
    rest = error[:pre] - np.mean(error[:pre])
    return float(np.sqrt(np.mean(rest ** 2)))


def _unexplained(x: np.ndarray, basis: np.ndarray) -> float:
    """The energy of ``x`` (relative to its peak squared) that the columns of ``basis`` leave
    unexplained (least squares)."""
    x = x / np.max(np.abs(x))
    coef, *_ = np.linalg.lstsq(basis, x, rcond=None)
    resid = x - basis @ coef
    return float(resid @ resid)


def _unexplained_q(x: np.ndarray, q: np.ndarray) -> float:
    """:func:`_unexplained` with the basis given by its orthonormal factor ``q`` (its QR's Q):
    the residual formed explicitly, so that a small one keeps its digits."""
    x = x / np.max(np.abs(x))
    resid = x - q @ (q.T @ x)
    return float(resid @ resid)


def _shift_text(k: int) -> str:
    """'3 sample(s) late' (k > 0) or early: how a trace stands against its move."""
    return f"{abs(k)} sample(s) {'late' if k > 0 else 'early'}"


def _moved(e: np.ndarray, k: int) -> np.ndarray:
    """``e`` moved ``k`` samples earlier (k > 0: a trace that came k samples late), the ends
    held at their first and last values (the rest before and after the move)."""
    if k == 0:
        return e
    if k > 0:
        return np.concatenate([e[k:], np.full(k, e[-1])])
    return np.concatenate([np.full(-k, e[0]), e[:k]])


def _acov(rows: np.ndarray, lags: int) -> np.ndarray:
    """The noise's autocovariance r(0..lags), averaged over rows (each its mean removed),
    biased and with a Bartlett taper: a non-negative spectrum."""
    rest = rows - rows.mean(axis=1, keepdims=True)
    n = rest.shape[1]
    lags = min(lags, n - 1)
    sums = np.mean([np.correlate(r, r, "full")[n - 1: n + lags] for r in rest], axis=0)
    return sums / n * (1 - np.arange(lags + 1) / (lags + 1))


def _colored(u: np.ndarray, v: np.ndarray, acov: np.ndarray) -> np.ndarray:
    """sum over samples t, s of r(t - s) u_t v_s^T, for u (N, p), v (N, q) and r = acov:
    u^T (R v), R the banded Toeplitz matrix of r, applied to v as a convolution."""
    if acov.size == 1:
        return acov[0] * (u.T @ v)
    kernel = np.r_[acov[:0:-1], acov]                 # r(L) .. r(1), r(0), r(1) .. r(L)
    if v.shape[0] < kernel.size:                      # shorter than the band: the sum itself
        out = acov[0] * (u.T @ v)
        for k in range(1, min(acov.size, v.shape[0])):
            out += acov[k] * (u[:-k].T @ v[k:] + u[k:].T @ v[:-k])
        return out
    rv = np.column_stack([np.convolve(v[:, j], kernel, "same") for j in range(v.shape[1])])
    return u.T @ rv


def _noise_cov(error: np.ndarray, pre: int, z: np.ndarray) -> tuple[np.ndarray, float]:
    """cov(Z^T n) [2 x 2] for a stationary noise whose autocovariance is estimated on the
    first ``pre`` samples (rest before the move), and the noise's RMS there."""
    rms = _noise_rms(error, pre)
    if rms == 0.0:
        return np.zeros((z.shape[1], z.shape[1])), 0.0
    return _colored(z, z, _acov(error[None, :pre], min(32, pre // 4))), rms


class Tuner:
    """Iterative tuning of the feedforward's gains over trials of one move (instrumental
    variables): m and delta by default, or any set of the terms of
    ``snapff.feedforward.TERMS`` (velocity, coulomb, acceleration, jerk, snap, offset).

    Parameters
    ----------
    plant : ModalPlant or LTI
        The model (its responses are the instruments; it need not be right).
    controller : Controller
        The feedback running on the machine.
    profile : Profile
        The move every trial repeats.
    mass : float, optional
        Starting m [kg] (default the model's).
    snap_gain : float
        Starting delta [kg s^2] (0: acceleration feedforward).
    pre, post : int
        Rest samples before (>= 16: the noise is measured there) and after the move.
    delay : int
        Measurement delay of the loop [samples].
    max_step : float
        Trust region: no step moves m by more than ``max_step`` times the model's mass, or
        delta by more than 8 ``max_step`` times the model's eq. 10 value (default: 25 % of
        the mass, twice delta).
    rtol : float
        Converged when both steps are within twice their uncertainty or within ``rtol``
        (relative) of the values.
    max_unexplained : float
        A trial whose error during the move leaves more than this share of its energy
        unexplained by the model's error and regressors (beyond its noise) is not of this
        move: refused. Traces of this move on machines far from the model (mass +60 %,
        modes -15 %, damping doubled) leave 0.004 or less; another move 0.5. ``math.inf``:
        no such check (what :func:`carry_demo` runs the paper's two terms with on a machine
        with friction, to show what they would do there).
    max_mass_offset : float
        How far the machine's mass may be from the model's, as a share of it, before a trial
        is refused (default 50 %). Each trial's error, at the (m, delta) it ran with, shows
        the machine's mass (the model's error plus its regressors at the offset that explains
        the trace); an offset beyond this is more often a wrong trace (a feedforward column
        or mass off by a factor, an error recorded as y - r or in other units) than a machine
        that far from its model. If the machine is that far, widen this, or give the model
        a mass nearer the machine's.
    max_shift : int
        Largest time shift between trace and move that is looked for [samples]. The shift
        that explains the trace best is estimated (the trace moved sample by sample against
        the model's errors); when it explains it clearly better than none (half the
        energy unexplained, or less), the trace is moved by it, with a warning, and the step says so.
    check_sign : bool
        Refuse a trial whose error shows the machine's delta with the opposite sign to the
        model's eq. 10 value (the sign of an error recorded as y - r) while its mass agrees
        with the model's (within 15 %). Set False for a machine whose dominant mode is not
        the model's.
    terms : tuple of str
        The terms tuned (default the paper's two, acceleration and snap). The error is affine
        in every gain while the machine is linear; a machine's Coulomb friction makes it
        only nearly so (where it sticks), and the update's matrix, learnt from the trials,
        follows it. A term zero on this move, or terms whose responses on it are collinear,
        are refused at once, by name.
    gains : dict, optional
        Starting values by term, and the values of the terms not tuned, which are held
        (default: the model's m, ``snap_gain`` for the snap, 0 for the others). Not with
        ``mass``.
    coulomb_velocity : float
        Smoothing velocity of the Coulomb term's sgn(v) [m/s] (``SnapFeedforward``).

    Examples
    --------
    >>> import snapff
    >>> model = snapff.ModalPlant(10.0, [snapff.Mode(600, 0.02, 1.0)])
    >>> ctrl = snapff.pd_lowpass(model, 80.0, 0.25e-3, lowpass_hz=400.0)
    >>> move = snapff.plan(0.08, 0.5, 10.0, 2000.0, 1e6, ts=0.25e-3)
    >>> tuner = snapff.Tuner(model, ctrl, move)
    >>> sig = tuner.feedforward()
    >>> e = snapff.simulate(model, ctrl, sig.reference, sig.force).measured_error
    >>> step = tuner.update(e)                 # on a machine equal to the model:
    >>> round(step.mass, 3), step.snap_gain < 0   # the error-energy optimum of this move
    (10.0, True)
    """

    def __init__(self, plant, controller, profile, mass: float | None = None, snap_gain: float = 0.0, *,
                 pre: int = 200, post: int = 2000, delay: int = 0, max_step: float = 0.25,
                 rtol: float = 1e-3, max_unexplained: float = 0.05, max_mass_offset: float = 0.5,
                 max_shift: int = 10, check_sign: bool = True, terms=("acceleration", "snap"),
                 gains: dict | None = None, coulomb_velocity: float = 0.0):
        if not isinstance(controller, Controller):
            raise InputError(f"controller = {show(controller)} is not a snapff.Controller (see snapff.pd_lowpass)")
        self.plant, self.controller, self.profile = plant, controller, profile
        self.delay = check_int("delay", delay, lo=0, unit="samples")
        self.terms = _check_terms(terms)
        given = {} if gains is None else check_gains(gains)
        if mass is not None and "acceleration" in given:
            raise InputError("mass and gains['acceleration'] both given: give one")
        if snap_gain != 0.0 and "snap" in given:
            raise InputError("snap_gain and gains['snap'] both given: give one")
        self.coulomb_velocity = check_real("coulomb_velocity", coulomb_velocity, lo=0, unit="m/s")
        m0, d0, _ = inverse_expansion(plant)
        if not isinstance(profile, Profile):
            raise InputError(f"profile = {show(profile)} is not a snapff.Profile (make one with snapff.plan)")
        scale_d = _snap_scale(m0, d0, profile.ts)
        start = {t: 0.0 for t in TERMS}
        start["acceleration"] = m0 if mass is None else check_real("mass", mass, lo=0, hi=1e6 * m0, unit="kg")
        start["snap"] = check_real("snap_gain", snap_gain, lo=-1e6 * scale_d, hi=1e6 * scale_d, unit="kg s^2")
        start.update(given)
        held = {t: g for t, g in start.items() if t not in self.terms}
        self._r = _regressors(plant, controller, profile, pre, post, self.delay, self.terms, held,
                              self.coulomb_velocity)
        _identifiable(self._r)
        self.pre = pre
        self._held = held
        self._theta = self._in_range(np.array([start[t] for t in self.terms]))
        self._ia = self.terms.index("acceleration") if "acceleration" in self.terms else None
        self._isnap = self.terms.index("snap") if "snap" in self.terms else None
        self.max_step = check_real("max_step", max_step, lo=0, lo_open=True)
        self.rtol = check_real("rtol", rtol, lo=0, lo_open=True)
        self.max_unexplained = (math.inf if max_unexplained == math.inf else
                                check_real("max_unexplained", max_unexplained, lo=0, lo_open=True, hi=1))
        self.max_mass_offset = check_real("max_mass_offset", max_mass_offset, lo=0, lo_open=True, hi=1e6)
        self.max_shift = check_int("max_shift", max_shift, lo=0, hi=max(0, pre // 2), unit="samples")
        if not isinstance(check_sign, bool):
            raise InputError(f"check_sign = {show(check_sign)} is not True or False")
        self.check_sign = check_sign
        self.history: list[TuningStep] = []
        self._busy = threading.Lock()   # one update at a time: the trials are one sequence
        self._trials: list[tuple[np.ndarray, np.ndarray]] = []   # (theta, Z^T e) per trial
        self._zi = self._instruments()
        self._m0 = self._zi.T @ self._zi                         # M of the model
        self._d0 = float(d0)                                      # eq. 10's delta of the model
        self._scale_m = m0

    @property
    def mass(self) -> float:
        """The current m [kg] (tuned, or held)."""
        return float(self._theta[self._ia]) if self._ia is not None else float(self._held["acceleration"])

    @property
    def snap_gain(self) -> float:
        """The current delta [kg s^2] (tuned, or held)."""
        return float(self._theta[self._isnap]) if self._isnap is not None else float(self._held["snap"])

    @property
    def gains(self) -> dict:
        """The current gain of every term by name, the tuned and the held."""
        out = dict(self._held)
        out.update({t: float(v) for t, v in zip(self.terms, self._theta)})
        return {t: out[t] for t in TERMS}

    def _instruments(self) -> np.ndarray:
        """The model's responses the update projects the error on: over the whole trial (the
        move and its settling); with a Coulomb term tuned, over the move alone. A machine that
        needs Coulomb compensation sticks when it comes to rest, and its settling then depends
        on the gains discontinuously (when it sticks, where): no gain of the feedforward,
        which acts during the move, is fitted to it. (Measured on the reference axis under a
        PID: weighing the settling too left the Coulomb gain 0.5 % from the move's optimum.)"""
        r = self._r
        if "coulomb" not in self.terms:
            return r.z
        zi = np.zeros_like(r.z)
        zi[r.move] = r.z[r.move]
        return zi

    def _limits(self) -> np.ndarray:
        """The trust region per tuned term, in units of its scale over max_step: the mass's
        1, delta's 8 (it is known less well), every other term's 1."""
        return self.max_step * np.array([8.0 if t == "snap" else 1.0 for t in self.terms])

    def __getstate__(self):
        return {k: v for k, v in self.__dict__.items() if k != "_busy"}

    def __setstate__(self, state):
        self.__dict__.update(state)
        self._busy = threading.Lock()

    @property
    def samples(self) -> int:
        """Samples of each trial's error trace."""
        return self._r.reference.size

    def feedforward(self, profile=None) -> FeedforwardSignals:
        """The reference and force at the current gains (Fig. 8 with every term): on the
        tuning move, the next trial; on another ``profile``, the tuned feedforward of that
        move (the same filter, the same rest samples and delay).

        Parameters
        ----------
        profile : Profile, optional
            Another move (default the tuning move).
        """
        r = self._r
        if profile is None:
            force = self._force(self._theta)
            return FeedforwardSignals(r.time, r.acceleration, r.reference, force, "snap", r.move, r.lag)
        return feedforward_signals(profile, self.plant, "snap", pre=self.pre, post=self._post,
                                   measurement_delay=self.delay, gains=self.gains,
                                   coulomb_velocity=self.coulomb_velocity)

    def _force(self, theta: np.ndarray) -> np.ndarray:
        """The feedforward force at the tuned gains ``theta`` (the held terms' with it): the
        core's Fig. 8 filter run on the move, what feedforward_signals gives."""
        g = dict(self._held)
        g.update({t: float(v) for t, v in zip(self.terms, theta)})
        return _filter(g, self.profile.ts, self.delay, self.coulomb_velocity).process(self._r.acceleration)[0]

    @property
    def _post(self) -> int:
        return self._r.reference.size - self.pre - self.profile.total_samples - 1

    def parameters_of(self, feedforward) -> tuple[float, float, float]:
        """(m, delta, worst misfit [N]) of a recorded feedforward force: the least-squares
        fit of it as m a_d + delta s_d of this move (Fig. 8's two terms).

        Parameters
        ----------
        feedforward : array_like, shape (samples,)
            The feedforward force a trial ran with [N].
        """
        f = check_signal("feedforward", feedforward, length=self.samples, unit="N")
        basis = np.column_stack([self._r.a_d, self._r.s_d])
        coef = np.linalg.lstsq(basis, f, rcond=None)[0]
        return float(coef[0]), float(coef[1]), float(np.max(np.abs(f - basis @ coef)))

    def update_trace(self, trace, *, mass: float | None = None, snap_gain: float | None = None):
        """Take a recorded trial (a :class:`~snapff.Trace`, as a scope exported it) and update:
        :meth:`update` on its error, after checking that it is a trace of this move.

        Its sample time must be the move's; its reference, up to a constant offset (an
        absolute position), the move's, perhaps a few samples late or early (a scope's trigger
        offset: every column is then moved back, with a warning). The (m, delta) it ran with
        are fitted to its feedforward column (Fig. 8's two terms, to 1e-6 of its peak), or are
        ``mass`` and ``snap_gain`` for a trace without one.

        Parameters
        ----------
        trace : Trace
            The trial.
        mass, snap_gain : float, optional
            The m [kg] and delta [kg s^2] it ran with; only for a trace without a feedforward
            column, and then both.

        Returns
        -------
        (TuningStep, (m, delta, where))
            The step, and the values the trial ran with and where they came from.
        """
        from .trace import Trace

        if not isinstance(trace, Trace):
            raise InputError(f"trace = {show(trace)} is not a snapff.Trace")
        ts = self.profile.ts
        if abs(trace.ts - ts) > 1e-9 * ts:
            raise InputError(f"sample time {trace.ts * 1e3:g} ms, the move's is {ts * 1e3:g} ms")
        ref = self._r.reference
        if trace.reference.size != ref.size:
            raise InputError(f"{trace.reference.size} samples; the move with its rest samples has {ref.size}")

        def misfit(shift):
            moved = _moved(trace.reference, shift)
            off = np.abs((moved - moved[0]) - ref)
            return float(np.max(off)), int(np.argmax(off))

        fits = {k: misfit(k) for k in range(-self.max_shift, self.max_shift + 1)}
        shift = min(fits, key=lambda k: (fits[k][0], abs(k)))
        worst = fits[shift][0] if fits[shift][0] < fits[0][0] else fits[0][0]
        if worst > 1e-9 * abs(self.profile.distance) + 1e-12:
            raise InputError(f"not a trace of this move: its reference differs by {fits[0][0]:.3g} m at "
                             f"t = {trace.time[fits[0][1]]:.6g} s")
        if worst < fits[0][0] and shift != 0:
            warnings.warn(f"{trace.path or 'the trace'}: {_shift_text(shift)} against the move (a trigger offset?): "
                          "every column moved back", SnapffWarning, stacklevel=2)
            trace = type(trace)(trace.time, *(None if v is None else _moved(v, shift)
                                              for v in (trace.reference, trace.error, trace.force, trace.feedforward)),
                                path=trace.path)
        two = self.terms == ("acceleration", "snap")
        gains = None
        if trace.feedforward is not None:
            if mass is not None or snap_gain is not None:
                raise InputError("the trace records its feedforward: mass and snap_gain are for traces without one")
            f = check_signal("feedforward", trace.feedforward, length=self.samples, unit="N")
            coef = np.linalg.lstsq(self._r.phi, f - self._r.held, rcond=None)[0]
            off = float(np.max(np.abs(f - (self._r.held + self._r.phi @ coef))))   # the fit's residual
            if off > 1e-6 * max(float(np.max(np.abs(trace.feedforward))), 1e-300):
                what = "m a + delta s" if two else " + ".join(self.terms) + " (and the held terms)"
                raise InputError(f"its feedforward is not {what} of this move (off by {off:.3g} N at best)")
            gains = {t: float(v) for t, v in zip(self.terms, coef)}
            mass, snap_gain = gains.get("acceleration", self.mass), gains.get("snap", self.snap_gain)
            where = "from its feedforward column"
        elif mass is None or snap_gain is None or not two:
            raise InputError("the trace has no feedforward column: give mass and snap_gain, the values it ran with"
                             + ("" if two else " (with terms other than the paper's two: record the feedforward)"))
        else:
            where = "as given"
        step = self.update(trace.error, gains=gains) if gains is not None and not two else \
            self.update(trace.error, mass=mass, snap_gain=snap_gain)
        return step, (mass, snap_gain, where)

    def _check(self, error) -> np.ndarray:
        return check_signal("error", error, length=self.samples, unit="m")

    def _explain(self, e: np.ndarray, theta: np.ndarray) -> tuple[np.ndarray, float, float]:
        """What the model makes of the error ``e`` of a trial run at ``theta`` = (m, delta):
        the model's error at other values, c + Z beta, fitted to it over the move. Returns
        (the machine-minus-model offset theta - beta in units of the model's (m, delta), the
        energy left unexplained, e's energy), both energies relative to e's peak squared (so
        that no value of e can overflow them)."""
        r, mv = self._r, self._r.move
        x = e[mv]
        peak = float(np.max(np.abs(x)))
        zs = r.z[mv] * r.scale / peak                     # per unit of the scaled parameters
        target = (x - r.c[mv]) / peak
        beta, *_ = np.linalg.lstsq(zs, target, rcond=None)
        resid = target - zs @ beta
        return theta / r.scale - beta, float(resid @ resid), float(np.sum((x / peak) ** 2))

    def _examine(self, e: np.ndarray, theta: np.ndarray) -> tuple[np.ndarray, int, float, float]:
        """Check a trial's error before it is believed; returns (the error, moved by the shift
        found, the shift [samples], the share of its energy the model explains, the offset of
        the machine's mass from the model's as a share of it). Raises InputError naming the
        likely cause for a trace that is not of this move, not in metres, recorded with the
        other sign, or from values other than those stated."""
        r, mv = self._r, self._r.move
        peak = float(np.max(np.abs(e[mv])))
        without = float(np.max(np.abs(r.c[mv])))         # the model's peak error with no feedforward
        if peak == 0.0:
            raise InputError("error is exactly 0 during the move: not a measured servo error")
        if peak > 100 * without:
            raise InputError(f"error: its peak during the move, {peak:.3g} m, is {peak / without:.3g} times the model's "
                             f"error with no feedforward at all ({without:.3g} m): not in metres, not a servo error "
                             "(r - y), or a loop that is unstable")
        # the time shift: the trace moved sample by sample against the model's errors. A
        # machine heavier or lighter than the model also looks like a delay (its loop is slower
        # or faster), so the search also fits the error's change with the machine's mass
        n_noise = (mv.stop - mv.start) * _noise_rms(e, self.pre) ** 2
        basis = np.column_stack([r.c[mv], r.z[mv]] + self._mass_response(theta))
        basis /= np.linalg.norm(basis, axis=0)
        q = np.linalg.qr(basis)[0]                         # one factorisation for every shift
        left = {k: _unexplained_q(_moved(e, k)[mv], q) for k in range(-self.max_shift, self.max_shift + 1)}
        best = min(left, key=left.get)
        shift = best if left[0] > 2 * left[best] else 0
        e = _moved(e, shift)
        offset, unexplained, energy = self._explain(e, theta)
        peak = float(np.max(np.abs(e[mv])))
        noise = n_noise / peak ** 2                       # the noise's energy over the move, relative
        share = (unexplained - noise) / energy
        # a trial near the optimum is mostly what the model cannot explain (the machine's own
        # residual dynamics), so a large share alone says nothing: it must also be more than
        # a modest change of the feedforward makes, and clearly above the noise
        floor = 0.2 * self._typical_energy() / peak ** 2
        if share > self.max_unexplained and unexplained > max(4 * noise, floor):
            raise InputError(f"error: {share:.1%} of its energy during the move is not explained by this move's "
                             f"model (at most {self.max_unexplained:.1%}): not a trace of this move, or a machine with forces "
                             f"the terms tuned ({', '.join(self.terms)}) cannot represent (friction: add the terms "
                             "velocity and coulomb)")
        dm = float(offset[self._ia]) if self._ia is not None else 0.0
        dd = float(offset[self._isnap]) if self._isnap is not None else 0.0
        m_model, d_model = self._scale_m, self._d0
        machine = m_model * (1 + dm)
        if self._ia is not None and machine <= 0:
            raise InputError(f"error: at m = {theta[self._ia]:.6g} kg it implies a machine of mass {machine:.3g} kg (the model's "
                             f"is {m_model:.6g} kg), which no machine has: recorded as y - r? snapff's servo error is "
                             "e = r - y")
        if abs(dm) > self.max_mass_offset:
            raise InputError(f"error: at m = {theta[self._ia]:.6g} kg it implies a machine of mass {machine:.3g} kg, "
                             f"{dm:+.0%} from the model's {m_model:.6g} kg (at most +-{self.max_mass_offset:.0%}): "
                             "a wrong trace (the mass or feedforward column it ran with off by a factor, the error "
                             "in other units or of the other sign) or a machine that far from its model (then "
                             "widen max_mass_offset / --max-mass-offset, or give the model a mass nearer the machine's)")
        if self.check_sign and self._isnap is not None and d_model != 0 and abs(dm) < 0.15:
            machine_d = d_model + dd * abs(d_model)
            if machine_d * d_model < 0 and abs(machine_d) > 0.5 * abs(d_model):
                raise InputError(f"error: at delta = {theta[self._isnap]:.4g} kg s^2 it implies a machine delta of {machine_d:.3g} "
                                 f"kg s^2, the opposite sign to the model's eq. 10 value {d_model:.4g}: recorded as "
                                 "y - r? snapff's servo error is e = r - y (check_sign=False for a machine whose "
                                 "dominant mode is unlike the model's)")
        if shift:
            warnings.warn(f"the trace is {_shift_text(shift)} against the move (a trigger offset?): moved back before "
                          "the update", SnapffWarning, stacklevel=3)
        return e, shift, 1.0 - max(share, 0.0), dm

    def _mass_response(self, theta: np.ndarray) -> list:
        """[the change of the model's error at ``theta`` when its mass is 1 % more], for a
        ModalPlant model ([] for another: no search then sees a machine's mass)."""
        if not isinstance(self.plant, ModalPlant):
            return []
        r = self._r
        f = self._force(theta)
        opts = {"ts": self.profile.ts, "delay": self.delay, "signals": ("error",)}
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", SnapffWarning)
            heavier = simulate(self.plant.scaled(1.01), self.controller, r.reference, f, **opts).error
        return [(heavier - (r.c + r.z @ theta))[r.move]]

    def _typical_energy(self) -> float:
        """The error energy during the move of a modest change of the feedforward: 1 % of
        the mass and 25 % of delta [m^2 samples]."""
        r, mv = self._r, self._r.move
        share = np.array([0.25 if t == "snap" else 0.01 for t in r.terms])
        return float(np.sum((r.z[mv] * (share * r.scale)) ** 2))

    def _scaled_m(self) -> np.ndarray:
        """M = Z^T Phi in scaled parameters, from the model and the trials so far."""
        sc = self._r.scale
        m_model = self._m0 * sc                       # columns scaled: d(theta / scale)
        if len(self._trials) < 2:
            return m_model
        if "coulomb" in self.terms:
            # the machine's Coulomb friction (where it sticks) makes the error only nearly
            # affine in the gains: relinearise about the latest trial, from the trials nearest
            # it in the sequence (one more than there are terms), not from the first (far off)
            recent = self._trials[-(sc.size + 1):]
            th0, y0 = recent[-1]
            others = recent[:-1]
        else:
            th0, y0 = self._trials[0]
            others = self._trials[1:]
        d = np.column_stack([(th - th0) / sc for th, _ in others])
        y = np.column_stack([yk - y0 for _, yk in others])
        resid = y - m_model @ d
        lam = 1e-6 * float(np.trace(d @ d.T)) + 1e-300
        return m_model + resid @ d.T @ np.linalg.inv(d @ d.T + lam * np.eye(sc.size))

    def update(self, error, *, mass: float | None = None, snap_gain: float | None = None,
               gains: dict | None = None) -> TuningStep:
        """Take the measured servo error of the trial run with :meth:`feedforward` and move
        (m, delta) towards the machine's optimum.

        Parameters
        ----------
        error : array_like, shape (samples,)
            The measured servo error of that trial [m] (what the controller saw), finite.
        mass, snap_gain : float, optional
            The m [kg] and delta [kg s^2] the trial actually ran with, when not the tuner's
            current values (a recorded trace).
        gains : dict, optional
            The tuned terms' gains the trial ran with, by term (instead of mass and snap_gain).

        Returns
        -------
        TuningStep
            The new values; the tuner's ``gains`` (``mass``, ``snap_gain``) are set to them.

        Raises
        ------
        InputError
            The trace has another length or is not finite; or it is not believable as a trace
            of this move run at the stated values: more than ``max_unexplained`` of it left
            unexplained, a machine mass more than ``max_mass_offset`` from the model's (or
            negative), delta of the other sign (``check_sign``), a peak beyond any servo error
            of the move. The message names the likely cause. Nothing is updated.

        Warns
        -----
        SnapffWarning
            The trace was shifted against the move (and moved back: ``step.shift``), or the new
            delta has the opposite sign to the model's eq. 10 value.
        """
        if not self._busy.acquire(blocking=False):
            raise InputError("this Tuner is updating in another thread: its trials are one sequence, one after the "
                             "other")
        try:
            return self._update(error, mass, snap_gain, gains)
        finally:
            self._busy.release()

    def _ran_with(self, mass, snap_gain, gains) -> np.ndarray:
        """The tuned gains a trial ran with: the current ones, or those stated."""
        theta = self._theta.copy()
        if gains is not None:
            if mass is not None or snap_gain is not None:
                raise InputError("gains and mass / snap_gain both given: give the gains")
            g = check_gains(gains)
            other = [t for t in g if t not in self.terms]
            if other:
                raise InputError(f"gains: {', '.join(other)} not tuned here (terms {', '.join(self.terms)})")
            for t, v in g.items():
                theta[self.terms.index(t)] = v
        for name, v, i, unit in (("mass", mass, self._ia, "kg"), ("snap_gain", snap_gain, self._isnap, "kg s^2")):
            if v is None:
                continue
            if i is None:
                raise InputError(f"{name} given, but its term is not tuned here (terms {', '.join(self.terms)})")
            theta[i] = check_real(name, v, lo=0 if name == "mass" else -1e6 * self._r.scale[i],
                                  hi=1e6 * self._r.scale[i], unit=unit)
        return self._in_range(theta)

    def _in_range(self, theta: np.ndarray) -> np.ndarray:
        """theta, each gain within a million times its typical size (else InputError)."""
        for t, v, hi in zip(self.terms, theta, 1e6 * self._r.scale):
            if not abs(v) <= hi:
                raise InputError(f"gains[{t!r}] = {v!r} {TERMS[t]} is out of range: must be within +-{hi:.3g}")
        return theta

    def _update(self, error, mass, snap_gain, gains) -> TuningStep:
        e = self._check(error)
        theta = self._ran_with(mass, snap_gain, gains)
        e, shift, fit, dm = self._examine(e, theta)
        cov_zn, noise = _noise_cov(e, self.pre, self._zi)
        zt_e = self._zi.T @ e
        if self._trials:
            # the change of the error since the first trial against what the model predicts for
            # the change of (m, delta): opposite means a trace of y - r (or another sign convention)
            th0, y0 = self._trials[0]
            d = (theta - th0) / self._r.scale
            if np.any(d):
                seen, expected = zt_e - y0, (self._m0 * self._r.scale) @ d
                if float(seen @ expected) < 0:
                    raise InputError("error: it changed opposite to what the model predicts for the change of "
                                     "(m, delta) since the first trial: recorded as y - r? snapff's servo error "
                                     "is e = r - y")
        trials = self._trials + [(theta, zt_e)]
        saved, self._trials = self._trials, trials
        try:
            m_scaled = self._scaled_m()
        finally:
            self._trials = saved
        sc = self._r.scale
        try:
            step_scaled = -np.linalg.solve(m_scaled, zt_e)
        except np.linalg.LinAlgError:
            raise InputError(f"the trials do not determine ({', '.join(self.terms)}): the regressors are "
                             "singular") from None
        limit = self._limits()
        biggest = float(np.max(np.abs(step_scaled) / limit))
        limited = biggest > 1.0
        if limited:
            step_scaled = step_scaled / biggest
        step = step_scaled * sc
        minv = np.linalg.inv(m_scaled)
        cov = (minv @ cov_zn @ minv.T) * np.outer(sc, sc)
        std = np.sqrt(np.maximum(np.diag(cov), 0.0))
        weak = [t for t, sd, scale in zip(self.terms, std, sc) if sd > scale]
        if weak:    # the noise alone would move them by more than their typical size: not data
            raise InputError(f"the trial cannot determine {', '.join(weak)}: the sensor noise alone leaves "
                             + ", ".join(f"{t} +-{sd:.3g} {TERMS[t]} (its typical size {scale:.3g})"
                                         for t, sd, scale in zip(self.terms, std, sc) if t in weak)
                             + "; hold them (leave them out of terms), or a move that excites them more, or less "
                               "noise; nothing updated")
        new = theta + step
        mv = self._r.move
        predicted = e + self._r.z @ step
        if not (np.all(np.isfinite(new)) and np.all(np.isfinite(std)) and np.all(np.isfinite(predicted[mv]))):
            raise InputError("error: the update is not finite (an error far larger than this move makes?)")
        ia, isnap = self._ia, self._isnap
        if ia is not None and new[ia] <= 0:
            raise InputError(f"the step would make the mass {new[ia]:.4g} kg, which no machine has: not a trace of "
                             "this move at the stated values?")
        if isnap is not None and self._d0 != 0 and new[isnap] * self._d0 < 0 and abs(dm) < 0.15:
            # (far off in m, delta moves a lot)
            warnings.warn(f"the new delta {new[isnap]:.4g} kg s^2 has the opposite sign to the model's eq. 10 value "
                          f"{self._d0:.4g}: an error recorded as y - r, or a machine whose dominant mode is unlike "
                          "the model's", SnapffWarning, stacklevel=2)
        # relative to the value; a term whose value may be 0 (friction, offset, jerk) also
        # relative to its scale
        floor = np.array([0.0 if t in ("acceleration", "snap") else 1.0 for t in self.terms]) * sc
        converged = bool(np.all((np.abs(step) <= 2 * std) | (np.abs(step) <= self.rtol * np.maximum(np.abs(new), floor))))
        held = self._held
        out = TuningStep(float(new[ia]) if ia is not None else float(held["acceleration"]),
                         float(new[isnap]) if isnap is not None else float(held["snap"]),
                         float(std[ia]) if ia is not None else 0.0, float(std[isnap]) if isnap is not None else 0.0,
                         float(np.max(np.abs(predicted[mv]))), converged and not limited, len(self._trials) + 1,
                         float(np.max(np.abs(e[mv]))), fit, noise, limited, shift,
                         {t: float(v) for t, v in zip(self.terms, new)},
                         {t: float(v) for t, v in zip(self.terms, std)})
        self._trials = trials
        self._theta = new
        self.history.append(out)
        return out


def tune(plant, controller, profile, error, *, mass: float | None = None, snap_gain: float = 0.0,
         pre: int = 200, post: int = 2000, delay: int = 0) -> TuningStep:
    """One-shot estimate of (m, delta) from one measured trace: the least-squares fit of the
    error on the model's regressors, from the (m, delta) that produced it.

    Parameters
    ----------
    plant : ModalPlant or LTI
        The model.
    controller : Controller
        The feedback that ran.
    profile : Profile
        The move of the trace.
    error : array_like
        Its measured servo error [m], pre + total_samples + 1 + post samples.
    mass, snap_gain : float
        The m [kg] and delta [kg s^2] the trace was run with (default the model's m, 0).
    pre, post : int
        Rest samples before and after the move in the trace.
    delay : int
        Measurement delay [samples].

    Returns
    -------
    TuningStep
    """
    tuner = Tuner(plant, controller, profile, mass, snap_gain, pre=pre, post=post, delay=delay, max_step=1e12)
    return tuner.update(error)


def tune_from_trials(profile, errors, masses, snap_gains, *, pre: int = 200) -> TuningStep:
    """(m, delta) from trials alone, without a model: for when the model is poor.

    Each sample of the error is affine in (m, delta), so trials at three or more values
    that are not on one line determine, sample by sample, the error with no feedforward c
    and its response to each parameter Phi (least squares over the trials). The optimum
    minimises |c + Phi theta|^2. The noise in Phi would bias that (errors in variables:
    E[Phi^T Phi] holds the noise's variance); it is removed with the noise variance
    measured before the move, so the estimate is consistent. Trials far apart (a step of
    the order of delta itself) keep the noise small beside the signal.

    The standard deviations are those of the estimate to first order in the noise, with
    the noise's autocovariance (measured before the move, averaged over the trials): the
    noise of c and of Phi both, through the optimum's condition Phi^T (c + Phi theta) = 0.
    Over seeds they cover the error of the estimate (tests/test_tuner_checks.py).

    Parameters
    ----------
    profile : Profile
        The move the trials ran.
    errors : array_like, shape (n_trials, samples)
        Measured servo error of each trial [m], real and finite.
    masses, snap_gains : array_like, shape (n_trials,)
        The m [kg] and delta [kg s^2] each trial ran with.
    pre : int
        Rest samples before the move in each trace (>= 16: the noise is measured there).

    Returns
    -------
    TuningStep
        ``trial`` is the number of trials used; ``fit`` the share of the trials' energy the
        affine model explains; ``converged`` is False (no iteration).

    Raises
    ------
    InputError
        Errors that are not real numbers, not finite, too short, or that cannot determine
        (m, delta): trials whose (m, delta) lie on one line, or whose errors do not change
        with (m, delta) clearly beyond the noise (identical or constant rows, steps too
        small for the noise), or differ before the move, where the feedforward is zero.
        A result of m <= 0.
    MemoryLimitError
        The trials would need more memory than the limit.
    """
    if not isinstance(profile, Profile):
        raise InputError(f"profile = {show(profile)} is not a snapff.Profile (make one with snapff.plan)")
    if isinstance(errors, np.ndarray):               # before anything is made of it
        check_memory("tune_from_trials", errors.size, arrays=8)
    e = as_real_array("errors", errors, "m")
    if not isinstance(errors, np.ndarray):           # a list: its array is made, the work not yet
        check_memory("tune_from_trials", e.size, arrays=8)
    if e.ndim != 2 or e.shape[0] < 3:
        raise InputError(f"errors must be (n_trials >= 3, samples); got shape {e.shape}")
    if e.shape[1] < profile.total_samples + 1 + 16:
        raise InputError(f"errors have {e.shape[1]} samples; the move needs {profile.total_samples + 1} and at "
                         "least 16 rest samples before it")
    if not np.all(np.isfinite(e)):
        k = int(np.argwhere(~np.isfinite(e))[0][0])
        raise InputError(f"errors[{k}] is not finite")
    k_trials, n = e.shape
    pre = check_int("pre", pre, lo=16, hi=n - profile.total_samples - 1, unit="samples")
    m = np.array([check_real(f"masses[{i}]", v, lo=0, unit="kg") for i, v in enumerate(np.ravel(masses))])
    d = np.array([check_real(f"snap_gains[{i}]", v, unit="kg s^2") for i, v in enumerate(np.ravel(snap_gains))])
    if m.size != k_trials or d.size != k_trials:
        raise InputError(f"masses and snap_gains need one value per trial ({k_trials})")
    peak = float(np.max(np.abs(e)))
    if peak == 0.0:
        raise InputError("errors are exactly 0: not measured servo errors")
    e = e / peak                                   # in units of the largest error: no overflow below
    sc = np.array([max(np.max(np.abs(m)), 1e-300), max(np.max(np.abs(d)), 1e-300)])
    x = np.column_stack([np.ones(k_trials), m / sc[0], d / sc[1]])
    if np.linalg.matrix_rank(x) < 3:
        raise InputError("the trials' (m, delta) lie on one line: they do not determine both responses")
    q = np.linalg.inv(x.T @ x)
    coef = q @ x.T @ e                             # (3, samples): c, and Phi in scaled parameters
    c, phi = coef[0], coef[1:].T
    resid = e - x @ coef
    fit = float(1 - np.sum(resid ** 2) / np.sum(e ** 2))
    acov = _acov(e[:, :pre], min(100, pre // 2))
    var = float(acov[0])
    # before the move the feedforward is zero: the trials' errors there differ by their noise only
    spread = float(np.max(np.abs(phi[:pre])))
    if spread > 8 * np.sqrt(var * float(np.max(np.diag(q)[1:]))) and spread > 1e-9:
        raise InputError("errors differ between trials before the move, where the feedforward is zero and they "
                         "can differ by their noise only: offsets, or not the same move in every row")
    a = phi.T @ phi - n * var * q[1:, 1:]
    b = phi.T @ c - n * var * q[1:, 0]
    noise_in_phi = n * var * q[1:, 1:]
    # how far the responses stand above their own noise in the weakest direction
    evals = np.linalg.eigvals(np.linalg.solve(noise_in_phi, phi.T @ phi)).real if var > 0 else None
    if not np.all(np.isfinite(a)) or abs(np.linalg.det(a)) <= 1e-12 * max(float(np.max(np.abs(a))), 1e-300) ** 2:
        raise InputError("the trials do not determine (m, delta): their errors do not change with them")
    if evals is not None and float(np.min(evals)) < 4.0:
        raise InputError(f"the trials do not determine (m, delta): in the direction their errors change least, "
                         f"the change is only {np.sqrt(max(float(np.min(evals)), 0.0)):.2g} times its noise (at least "
                         "2 is needed): larger steps of m and delta between trials, or more trials")
    theta_s = -np.linalg.solve(a, b)
    # first order in the noise: d theta = -A^-1 dg, dg = sum_t (e*_t J + phi_t x*^T) dbeta_t,
    # dbeta_t the noise of (c_t, phi_t): cov(dbeta_t, dbeta_s) = r(t - s) Q
    xs = np.r_[1.0, theta_s]
    e_star = c + phi @ theta_s
    qj = q[1:, :]                                  # J Q: the rows of Q for Phi
    s_pp = _colored(phi, phi, acov)
    s_ep = _colored(e_star[:, None], phi, acov)    # (1, 2)
    s_ee = float(_colored(e_star[:, None], e_star[:, None], acov)[0, 0])
    middle = (float(xs @ q @ xs) * s_pp + s_ee * q[1:, 1:] + np.outer(qj @ xs, s_ep[0]) + np.outer(s_ep[0], qj @ xs))
    ainv = np.linalg.inv(a)
    cov = (ainv @ middle @ ainv.T) * np.outer(sc, sc)
    std = np.sqrt(np.maximum(np.diag(cov), 0.0))
    theta = theta_s * sc
    if not (np.all(np.isfinite(theta)) and np.all(np.isfinite(std))):
        raise InputError("the trials do not determine (m, delta): the estimate is not finite")
    if theta[0] <= 0:
        raise InputError(f"the trials give m = {theta[0]:.4g} kg, which no machine has: not trials of this move, "
                         "or errors recorded as y - r?")
    move_start = pre + 1
    mv = slice(move_start, move_start + profile.total_samples)
    return TuningStep(float(theta[0]), float(theta[1]), float(std[0]), float(std[1]),
                      float(np.max(np.abs(e_star[mv]))) * peak, False, k_trials,
                      float(np.max(np.abs(e[-1][mv]))) * peak, fit, float(np.sqrt(var)) * peak, False)


@dataclass(frozen=True, eq=False)
class TuningDemo:
    """Trials on a simulated machine (:func:`demo`).

    Attributes
    ----------
    steps : list of TuningStep
        One per trial.
    errors : list of ndarray
        The true servo error of each trial [m] (the first at the starting values).
    time : ndarray
        Time from the start of the move [s].
    optimum : tuple of float
        The machine's (m, delta) minimising the error energy (least squares, noise-free).
    optimum_peak_error : float
        The peak servo error during the move at that optimum [m].
    tuned_peak_errors : list of float
        The peak servo error during the move, without noise, at each step's new values [m].
    machine : ModalPlant
    move : slice
        The move's samples in the errors.
    start : tuple of float
        The (m, delta) of the first trial.
    """

    steps: list
    errors: list
    time: np.ndarray
    optimum: tuple
    optimum_peak_error: float
    tuned_peak_errors: list
    machine: ModalPlant
    move: slice
    start: tuple

    def table(self) -> str:
        """One line per trial: the values it ran with, its peak error, the new values."""
        m_opt, d_opt = self.optimum
        lines = [f"{'trial':>5s} {'m [kg]':>10s} {'delta [kg s^2]':>15s} {'peak |e| [nm]':>14s}  "
                 f"{'-> m':>10s} {'-> delta':>12s} {'predicted [nm]':>14s}"]
        for i, st in enumerate(self.steps):
            run_m, run_d = self.start if i == 0 else (self.steps[i - 1].mass, self.steps[i - 1].snap_gain)
            lines.append(f"{st.trial:5d} {run_m:10.5f} {run_d:15.5g} {np.max(np.abs(self.errors[i][self.move])) * 1e9:14.1f}  "
                         f"{st.mass:10.5f} {st.snap_gain:12.5g} {st.predicted_peak_error * 1e9:14.1f}")
        lines.append(f"machine's optimum (least squares, noise-free): m = {m_opt:.5f} kg, delta = {d_opt:.5g} kg s^2, "
                     f"peak |e| {self.optimum_peak_error * 1e9:.1f} nm; at the last values "
                     f"{self.tuned_peak_errors[-1] * 1e9:.1f} nm without noise")
        return "\n".join(lines)

    def plot(self, ax=None):
        """The servo error of each trial; returns the axes.

        Parameters
        ----------
        ax : matplotlib Axes, optional
        """
        import matplotlib.pyplot as plt

        if ax is None:
            _, ax = plt.subplots(figsize=(10, 5))
        t = self.time * 1e3
        for i, e in enumerate(self.errors):
            ax.plot(t, e * 1e9, lw=2.0 if i == len(self.errors) - 1 else 1.0,
                    label=f"trial {i + 1}: peak {np.max(np.abs(e[self.move])) * 1e9:.1f} nm")
        end = (self.move.stop - self.move.start) * (self.time[1] - self.time[0]) * 1e3
        ax.set_xlim(-10, end + 60)
        lim = np.max(np.abs(self.errors[min(1, len(self.errors) - 1)])) * 1e9 * 1.3
        ax.set_ylim(-lim, lim)
        ax.set_xlabel("time from the start of the move [ms]")
        ax.set_ylabel("servo error [nm]")
        ax.set_title("tuning m and delta on a machine unlike its model (trial 1 is off this scale)")
        ax.grid(True, alpha=0.3)
        ax.legend(loc="upper right", fontsize=8)
        return ax


def demo(plant, controller, profile, *, machine=None, noise_std: float = MACHINE_ERRORS["noise_std"],
         trials: int = 5, seed: int = 1, pre: int = 200, post: int = 2000, delay: int = 0) -> TuningDemo:
    """Tune against a simulated machine: run a trial, measure, update, ``trials`` times.

    Parameters
    ----------
    plant : ModalPlant
        The model.
    controller : Controller
    profile : Profile
    machine : ModalPlant, optional
        The machine (default :func:`reference_machine` of the model).
    noise_std : float
        Sensor noise [m] RMS.
    trials : int
        Number of trials, >= 1.
    seed : int
        Seed of the first trial's noise (each trial its own).
    pre, post : int
        Rest samples before and after the move.
    delay : int
        Measurement delay of the loop [samples].
    """
    trials = check_int("trials", trials, lo=1, hi=1000)
    machine = reference_machine(plant) if machine is None else machine
    tuner = Tuner(plant, controller, profile, pre=pre, post=post, delay=delay)
    start = (tuner.mass, tuner.snap_gain)
    errors = []
    with warnings.catch_warnings():   # the machine's modes move (above Nyquist, say): notes on the model
        warnings.simplefilter("ignore", SnapffWarning)
        for k in range(trials):
            sig = tuner.feedforward()
            res = simulate(machine, controller, sig.reference, sig.force, noise_std=noise_std, seed=seed + k,
                           delay=delay)
            errors.append(res.aligned_errors(delay)[0])
            tuner.update(res.measured_error)
        r = tuner._r
        opts = {"signals": ("error",), "delay": delay}

        def true_error(ref, force):
            return simulate(machine, controller, ref, force, **opts).aligned_errors(delay)[0]

        c = true_error(r.reference, 0 * r.a_d)
        phi = np.column_stack([true_error(0 * r.reference, f) for f in (r.a_d, r.s_d)])   # per unit m, delta
    opt = -np.linalg.lstsq(phi, c, rcond=None)[0]

    def peak(theta):   # the error is affine in (m, delta): no simulation needed
        return float(np.max(np.abs((c + phi @ theta)[r.move])))

    tuned = [peak(np.array([st.mass, st.snap_gain])) for st in tuner.history]
    return TuningDemo(list(tuner.history), errors, (np.arange(c.size) - r.move.start) * profile.ts,
                      (float(opt[0]), float(opt[1])), peak(opt), tuned, machine, r.move, start)


# ---- gains that carry to other moves ---------------------------------------------------

#: The friction of the demo's machine when the axis file gives none: 3 N Coulomb, 20 N s/m.
DEMO_FRICTION = Friction(coulomb=3.0, viscous=20.0)
#: The terms that compensate a machine's friction beside the paper's two.
FRICTION_TERMS = ("velocity", "coulomb", "acceleration", "snap")


def other_moves(distance: float, v_max: float, a_max: float, j_max=None, d_max=None, *, ts: float) -> dict:
    """The moves a tuned gain must carry to, by name: the tuning move itself, one a quarter as
    long, one 2.5 times as long, the move reversed, one at other bounds (v, a, j and snap 0.6,
    0.5, 0.5, 0.5 times), and the 3rd-order move (no snap bound). Profiles.

    Parameters
    ----------
    distance, v_max, a_max, j_max, d_max : float
        The tuning move's bounds (as :func:`snapff.plan` takes them).
    ts : float
        Sample time [s].
    """
    from .setpoint import plan

    def scaled(x, k):
        return None if x is None else x * k

    return {
        "tuning move": plan(distance, v_max, a_max, j_max, d_max, ts=ts),
        "shorter (x0.25)": plan(0.25 * distance, v_max, a_max, j_max, d_max, ts=ts),
        "longer (x2.5)": plan(2.5 * distance, v_max, a_max, j_max, d_max, ts=ts),
        "reversed": plan(-distance, v_max, a_max, j_max, d_max, ts=ts),
        "other bounds": plan(distance, 0.6 * v_max, 0.5 * a_max, scaled(j_max, 0.5), scaled(d_max, 0.5), ts=ts),
        "3rd order": plan(distance, v_max, a_max, j_max, None, ts=ts),
    }


def _machine_error(plant, controller, machine, profile, gains, *, friction, pre, post, delay, coulomb_velocity):
    """The noise-free servo error during the move on the machine at these gains, and the move."""
    sig = feedforward_signals(profile, plant, "snap", pre=pre, post=post, measurement_delay=delay, gains=gains,
                              coulomb_velocity=coulomb_velocity)
    res = simulate(machine, controller, sig.reference, sig.force, delay=delay, friction=friction)
    return res.aligned_errors(delay)[0][sig.move]


def move_optimum(plant, controller, machine, profile, terms, gains, *, friction=None, pre: int = 200,
                 post: int = 2000, delay: int = 0, coulomb_velocity: float = 0.0) -> tuple[dict, float]:
    """The machine's own least-squares optimum of the tuned ``terms`` for one move: the gains
    minimising the noise-free error energy during the move, found on the simulated machine
    by scipy's trust-region least squares (its finite differences, at most 200 evaluations),
    from ``gains`` (which also give the held terms). Independent of the tuner. Returns (the
    gains of every term, the peak error during the move at them [m])."""
    from scipy.optimize import least_squares

    gains = check_gains(gains)
    m0, d0, _ = inverse_expansion(plant)
    sc = np.array([max(abs(gains.get(t, 0.0)), {"acceleration": m0, "snap": abs(d0) or m0 * profile.ts ** 2}.get(t, 1.0))
                   for t in terms])
    opts = dict(friction=friction, pre=pre, post=post, delay=delay, coulomb_velocity=coulomb_velocity)

    def g_of(x):
        out = dict(gains)
        out.update({t: float(v) for t, v in zip(terms, x * sc)})
        return out

    def residual(x):
        return _machine_error(plant, controller, machine, profile, g_of(x), **opts) * 1e9

    x0 = np.array([gains.get(t, 0.0) for t in terms]) / sc
    sol = least_squares(residual, x0, diff_step=1e-4, xtol=1e-12, ftol=1e-12, gtol=1e-12, max_nfev=200)
    best = g_of(sol.x)
    return best, float(np.max(np.abs(residual(sol.x)))) * 1e-9


@dataclass(frozen=True)
class CarryRow:
    """One move run at gains tuned on another, beside that move's own optimum.

    Attributes
    ----------
    move : str
    terms : tuple of str
        The terms tuned.
    tuned_peak, optimum_peak : float
        Peak servo error during the move [m]: at the tuned gains, at the move's own optimum
        of the same terms (:func:`move_optimum`).
    optimum : dict
        The move's own optimal gains.
    """

    move: str
    terms: tuple
    tuned_peak: float
    optimum_peak: float
    optimum: dict

    @property
    def ratio(self) -> float:
        """tuned_peak / optimum_peak."""
        return self.tuned_peak / self.optimum_peak


def carry(tuner, machine, profiles: dict, *, friction=None) -> list:
    """The tuner's current gains run on each of ``profiles`` (name -> Profile) on the
    machine, beside each move's own optimum of the tuner's terms: a list of CarryRow."""
    if not isinstance(tuner, Tuner):
        raise InputError(f"tuner = {show(tuner)} is not a snapff.Tuner")
    opts = dict(friction=friction, pre=tuner.pre, post=tuner._post, delay=tuner.delay,
                coulomb_velocity=tuner.coulomb_velocity)
    rows = []
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", SnapffWarning)
        for name, prof in profiles.items():
            tuned = _machine_error(tuner.plant, tuner.controller, machine, prof, tuner.gains, **opts)
            best, peak = move_optimum(tuner.plant, tuner.controller, machine, prof, tuner.terms, tuner.gains, **opts)
            rows.append(CarryRow(name, tuner.terms, float(np.max(np.abs(tuned))), peak, best))
    return rows


@dataclass(frozen=True, eq=False)
class CarryDemo:
    """Gains tuned on one move of a machine with friction, run on other moves (:func:`carry_demo`).

    Attributes
    ----------
    rows : dict
        The CarryRow lists by term set name ("the paper's two terms", "with friction terms").
    tuners : dict
        The tuners after their trials, by the same names.
    friction : Friction
        The machine's.
    eq10 : dict
        Eq. 10's delta of the model and of the machine (its friction aside) [kg s^2].
    """

    rows: dict
    tuners: dict
    friction: Friction
    eq10: dict = field(default_factory=dict)

    def delta_report(self) -> dict:
        """The friction terms' tuned delta beside the tuning move's own optimum and eq. 10's
        (model, machine): on a machine with friction delta is set as much by the friction
        residual as by the modes."""
        name = list(self.rows)[-1]
        d = self.tuners[name].gains["snap"]
        opt = self.rows[name][0].optimum["snap"]
        return {"snap_gain": d, "optimum": opt, "from_optimum": d / opt - 1,
                **{f"from_eq10_{k}": d / v - 1 for k, v in self.eq10.items()}}

    def table(self) -> str:
        """Per move: the peak error at the tuned gains and at the move's own optimum, per term set."""
        names = list(self.rows)
        f = self.friction
        lines = [f"gains tuned on the tuning move of a machine with friction ({f.coulomb:g} N Coulomb, "
                 f"{f.viscous:g} N s/m viscous), run on other moves; peak |e| during each move [nm], at the tuned "
                 "gains / at that move's own optimum of the same terms:",
                 f"{'move':18s}" + "".join(f"{n:>34s}" for n in names) + f"{names[0] + ' / best':>36s}"]
        best = names[-1]
        for i, row in enumerate(self.rows[names[0]]):
            cells = []
            for n in names:
                r = self.rows[n][i]
                cells.append(f"{r.tuned_peak * 1e9:10.1f} / {r.optimum_peak * 1e9:8.1f} ({r.ratio:5.2f}x)")
            # the paper's two terms against the best the friction terms reach on this move
            cells.append(f"{self.rows[names[0]][i].tuned_peak / self.rows[best][i].optimum_peak:8.1f}x")
            lines.append(f"{row.move:18s}" + "".join(f"{c:>34s}" for c in cells[:-1]) + f"{cells[-1]:>36s}")
        for n in names:
            g = self.tuners[n].gains
            lines.append(f"{n}: " + ", ".join(f"{t} {g[t]:.6g} {TERMS[t]}" for t in self.tuners[n].terms))
        if self.eq10:
            r = self.delta_report()
            lines.append(f"delta with friction terms {r['snap_gain']:.5g} kg s^2: {r['from_optimum']:+.2%} from the "
                         f"tuning move's optimum ({r['optimum']:.5g}), {r['from_eq10_model']:+.1%} from the model's "
                         f"eq. 10 value, {r['from_eq10_machine']:+.1%} from the machine's (the friction residual "
                         "sets it as much as the modes)")
        return "\n".join(lines)

    def plot(self, ax=None):
        """Per move, the peak error at each term set's tuned gains and at the friction terms'
        own optimum of that move, on a log scale; returns the axes.

        Parameters
        ----------
        ax : matplotlib Axes, optional
        """
        import matplotlib.pyplot as plt

        if ax is None:
            _, ax = plt.subplots(figsize=(10, 5))
        names = list(self.rows)
        best = self.rows[names[-1]]
        x = np.arange(len(best))
        bars = [(f"{n}, tuned on the tuning move", [r.tuned_peak for r in self.rows[n]]) for n in names]
        bars.append((f"{names[-1]}, each move's own optimum", [r.optimum_peak for r in best]))
        width = 0.8 / len(bars)
        for i, (label, peaks) in enumerate(bars):
            ax.bar(x + (i - (len(bars) - 1) / 2) * width, np.array(peaks) * 1e9, width, label=label)
        ax.set_xticks(x, [r.move for r in best])
        ax.set_yscale("log")
        ax.set_ylim(top=max(max(p) for _, p in bars) * 1e9 * 12)    # room for the legend above the bars
        ax.set_ylabel("peak servo error during the move [nm]")
        f = self.friction
        ax.set_title(f"gains tuned on one move, run on others: a machine with {f.coulomb:g} N Coulomb and "
                     f"{f.viscous:g} N s/m viscous friction")
        ax.grid(True, axis="y", alpha=0.3, which="both")
        ax.legend(loc="upper right", fontsize=8)
        return ax


def carry_demo(plant, controller, moves: dict, *, machine=None, friction=None, noise_std: float = 2e-9,
               trials: int = 8, seed: int = 1, pre: int = 200, post: int = 2000, delay: int = 0) -> CarryDemo:
    """Tune on the first of ``moves`` on a simulated machine with friction, once with the
    paper's two terms and once with :data:`FRICTION_TERMS`, ``trials`` trials each, then run
    both on every move beside its own optimum (:func:`carry`).

    The two-term tuner is run with its trace checks relaxed (``max_unexplained=math.inf``,
    ``check_sign=False``): on such a machine they refuse its traces, rightly, for the friction
    its terms cannot represent, and the demo shows what its gains would then do.

    Parameters
    ----------
    plant : ModalPlant
        The model.
    controller : Controller
    moves : dict
        Name -> Profile (:func:`other_moves`); the first is the tuning move.
    machine : ModalPlant, optional
        Default :func:`reference_machine` of the model.
    friction : Friction, optional
        The machine's (default :data:`DEMO_FRICTION`).
    noise_std, trials, seed, pre, post, delay
        As :func:`demo`.
    """
    trials = check_int("trials", trials, lo=1, hi=1000)
    machine = reference_machine(plant) if machine is None else machine
    friction = DEMO_FRICTION if friction is None else friction
    if not isinstance(friction, Friction):
        raise InputError(f"friction = {show(friction)} is not a snapff.Friction")
    profile = next(iter(moves.values()))
    sets = {"the paper's two terms": dict(terms=("acceleration", "snap"), max_unexplained=math.inf, check_sign=False),
            "with friction terms": dict(terms=FRICTION_TERMS)}
    rows, tuners = {}, {}
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", SnapffWarning)
        for name, kw in sets.items():
            tuner = Tuner(plant, controller, profile, pre=pre, post=post, delay=delay, **kw)
            for k in range(trials):
                sig = tuner.feedforward()
                res = simulate(machine, controller, sig.reference, sig.force, noise_std=noise_std, seed=seed + k,
                               delay=delay, friction=friction)
                tuner.update(res.measured_error)
            tuners[name] = tuner
            rows[name] = carry(tuner, machine, moves, friction=friction)
    eq10 = {"model": float(inverse_expansion(plant)[1]), "machine": float(inverse_expansion(machine)[1])}
    return CarryDemo(rows, tuners, friction, eq10)
