"""Feedforward design (paper sections II-IV) and the discrete implementation of Fig. 8.

Everything of Fig. 8 lives here: block I (:func:`zoh_position`), the filter itself
(:class:`SnapFeedforward`, the C core's), its delays, and the sampled signals of every
feedforward kind (:func:`feedforward_signals`).

Sign convention: e = r - y. The acceleration feedforward F = m s^2 leaves the open-loop
error e_o = r - P F r ~= -(sum k_i / w_i^2) r'' at low frequency, and the snap gain that
cancels it is (eq. 10)

    delta = -m sum_i k_i / w_i^2        [kg s^2]

which is negative when the first mode is collocated (k_1 > 0). Some drives accept only a
non-negative snap gain; snapff reports the signed value and says so.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from . import _core
from .checks import check_choice, check_int, check_real, check_signal, show
from .errors import InputError, ModelError
from .memory import check_memory
from .inversion import truncated_inverse_force, zpetc_force
from .lti import split_rigid_body
from .plant import ModalPlant, continuous_state_space
from .setpoint import Profile, SwitchedProfile

__all__ = [
    "snap_gain", "rigid_body_mass", "inverse_expansion", "predicted_open_loop_error",
    "SnapFeedforward", "SIGN_NOTE", "KINDS", "SNAP_SOURCES", "FeedforwardSignals", "feedforward_signals",
    "zoh_position", "TS_RANGE", "ACC_MAX", "TERMS", "check_gains",
]

#: The feedforward kinds :func:`feedforward_signals` makes (and an axis file may name).
KINDS = ("none", "acceleration", "snap", "trunc", "zpetc")
#: Where the snap of Fig. 8 comes from: two backward differences of the acceleration, or the planner.
SNAP_SOURCES = ("difference", "exact")

#: The feedforward's terms and the units of their gains:
#: f = c_v v + c_c sgn(v) + m a + c_j j + delta s + c_0 (velocity, Coulomb, acceleration, jerk,
#: snap, offset), every one at the sample of the acceleration term, delay-matched to the
#: position reference as Fig. 8 matches the snap path.
TERMS = {"velocity": "N s/m", "coulomb": "N", "acceleration": "kg", "jerk": "kg s", "snap": "kg s^2",
         "offset": "N"}


def check_gains(gains, name: str = "gains") -> dict:
    """A dict of feedforward gains by term (:data:`TERMS`), each checked finite (the
    acceleration's, m, also >= 0); unknown terms are refused, naming them."""
    if not isinstance(gains, dict):
        raise InputError(f"{name} = {show(gains)} is not a dict of gains by term ({', '.join(TERMS)})")
    unknown = [k for k in gains if k not in TERMS]
    if unknown:
        raise InputError(f"{name}: unknown term(s) {', '.join(map(repr, unknown))}; the terms are {', '.join(TERMS)}")
    return {k: check_real(f"{name}[{k!r}]", v, lo=0 if k == "acceleration" else None, unit=TERMS[k])
            for k, v in gains.items()}


SIGN_NOTE = ("delta < 0 for a collocated first mode (k_1 > 0): f = m a + delta s; a drive that "
             "accepts only a non-negative snap gain cannot apply it with this sign convention")


def inverse_expansion(plant):
    """Low-frequency expansion of P^-1 = m s^2 + c3 s^3 + delta s^4 + ...: returns (m, delta, c3).

    From any continuous LTI with a double integrator at s = 0 (python-control / scipy), or a
    :class:`ModalPlant`. Computed from the modal blocks, without polynomials: with
    P = 1/(m s^2) + c/s + G(s) (G the other blocks), P^-1 = m s^2 - m^2 c s^3
    - m^2 (G(0) - m c^2) s^4 + ..., and G(0) is the sum of the blocks' static gains.

    Parameters
    ----------
    plant : ModalPlant or continuous LTI
        Force [N] to position [m], with a rigid-body double integrator.

    Returns
    -------
    mass : float
        m [kg].
    snap_gain : float
        delta [kg s^2].
    c3 : float
        The s^3 coefficient [kg s] (zero for eq. 1).

    Raises
    ------
    ModelError
        No rigid-body double integrator, a discrete plant, or a second pole at s = 0.
    """
    if isinstance(plant, ModalPlant):
        return plant.mass, plant.snap_gain, 0.0
    a, b, c, d = continuous_state_space(plant, "snap gain")
    if np.any(d != 0):
        raise ModelError(f"plant has direct feedthrough D = {d.ravel()[0]!r}; a motion plant is strictly proper")
    m, c1, others = split_rigid_body(a, b, c)   # P = 1/(m s^2) + c1/s + G
    g0 = sum(float(-cb @ np.linalg.solve(ab, bb)) for ab, bb, cb in others)   # G(0): the blocks' static gains
    return m, -m * m * (g0 - m * c1 * c1), -m * m * c1


def rigid_body_mass(plant) -> float:
    """m of P^-1 = m s^2 + ... [kg] (see :func:`inverse_expansion`).

    Parameters
    ----------
    plant : ModalPlant or continuous LTI
        Force [N] to position [m].
    """
    return inverse_expansion(plant)[0]


def snap_gain(plant) -> float:
    """The snap (jerk-derivative) feedforward gain delta [kg s^2], eq. 10.

    For a :class:`ModalPlant` ``delta = -m sum k_i / w_i^2``; for any continuous LTI with a
    rigid-body mode, the s^4 coefficient of P^-1 (:func:`inverse_expansion`).

    Parameters
    ----------
    plant : ModalPlant or continuous LTI
        Force [N] to position [m], with a rigid-body double integrator.

    Examples
    --------
    >>> import snapff
    >>> axis = snapff.ModalPlant(10, [snapff.Mode(600, 0.02, 1), snapff.Mode(1100, 0.02, -1),
    ...                               snapff.Mode(2500, 0.02, 1)])
    >>> f"{snapff.snap_gain(axis):.4g}"
    '-5.348e-07'
    """
    return inverse_expansion(plant)[1]


def feedforward_gains(plant, mass=None, snap_gain=None) -> tuple[float, float]:
    """(m [kg], delta [kg s^2]) of the feedforward: the plant's (its mass and eq. 10's delta)
    unless given. The one place every caller (the signals, the frequency responses, the axis
    file, the page, the tuner) resolves them, with one set of checks.

    Parameters
    ----------
    plant : ModalPlant or continuous LTI
        The model the gains are designed from.
    mass : float, optional
        m [kg] instead of the plant's, finite >= 0 (0: no acceleration feedforward).
    snap_gain : float, optional
        delta [kg s^2] instead of eq. 10's, finite, any sign.
    """
    m0, d0, _ = inverse_expansion(plant)
    m = m0 if mass is None else check_real("mass", mass, lo=0, unit="kg")
    delta = d0 if snap_gain is None else check_real("snap_gain", snap_gain, unit="kg s^2")
    return m, delta


def predicted_open_loop_error(plant, a_max: float) -> float:
    """Peak open-loop error during constant acceleration with acceleration feedforward
    (eq. 6): |delta| / m a_max [m]. The error itself is -(sum k/w^2) a: opposite to the
    acceleration for a collocated first mode.

    Parameters
    ----------
    plant : ModalPlant or continuous LTI
        Force [N] to position [m].
    a_max : float
        Acceleration [m/s^2], > 0.

    Examples
    --------
    >>> import snapff
    >>> axis = snapff.ModalPlant(10, [snapff.Mode(600, 0.02, 1), snapff.Mode(1100, 0.02, -1),
    ...                               snapff.Mode(2500, 0.02, 1)])
    >>> round(snapff.predicted_open_loop_error(axis, 10.0) * 1e9, 1)
    534.8
    """
    a_max = check_real("a_max", a_max, lo=0, lo_open=True, unit="m/s^2")
    m, delta, _ = inverse_expansion(plant)
    return abs(delta) / m * a_max


#: The sample times [s] the Fig. 8 filter accepts (the core's range: 1/ts^2, ts^2 and the
#: output scale stay finite and normal).
TS_RANGE = (_core.FF_TS_MIN, _core.FF_TS_MAX)
#: Accelerations [m/s^2] must be below this in magnitude (2^55): block I holds them exactly.
ACC_MAX = _core.FF_ACC_MAX
_INF, _NINF, _ACC_MIN = math.inf, -math.inf, -ACC_MAX


def _check_ts(ts) -> float:
    return check_real("ts", ts, lo=TS_RANGE[0], hi=TS_RANGE[1], unit="s")


def _bad_sample(name: str, value, unit: str, limit: float = _INF) -> InputError:
    """The InputError for a sample that failed the caller's range check (state unchanged)."""
    try:
        v, why = float(value), "is out of range"
    except OverflowError:   # an int beyond the floats
        v, why = (math.inf if value > 0 else -math.inf), "is out of range"
    else:
        if not math.isfinite(v):
            why = "is not finite"
    return InputError(f"{name} = {v!r} {why}: must be finite"
                      + (f" and |{name}| < {limit:g}" if limit < _INF else "")
                      + f" [{unit}]; the filter's state is unchanged")


class SnapFeedforward:
    """The discrete feedforward of Fig. 8, running in the C core, sample by sample.

    Acceleration setpoint in; out come the force ``K_acc a + K_djerk s`` and the position
    reference through the ZOH double integrator (block I), delayed to match. Block I is exact
    (integers in the core): the reference ends on the position the held accelerations reach
    however long the move, and a move whose accelerations sum to zero, followed by the same
    move negated, returns it to its start bit for bit.

    Parameters
    ----------
    mass : float
        K_acc = m_t [kg], >= 0.
    snap_gain : float
        K_djerk = delta [kg s^2] (any sign; see :data:`SIGN_NOTE`). 0: acceleration feedforward.
    ts : float
        Sample time [s], in :data:`TS_RANGE` (1e-8 .. 1e3 s).
    snap_source : {"difference", "exact"}
        "difference": snap from two causal backward differences of the acceleration, with
        the position and acceleration paths delayed one sample (Fig. 8). "exact": the
        planner's snap is passed in with each sample; no delay.
    measurement_delay : int
        Samples by which the measurement lags: the position reference is delayed by that
        much more than the force (the feedforward is advanced relative to the measurement).
    viscous, coulomb : float
        Friction feedforward [N s/m], [N] at the reference velocity: viscous v + coulomb
        sgn(v) (gains, any sign; :data:`TERMS` "velocity" and "coulomb").
    jerk_gain : float
        c_j [kg s]: c_j j, j the jerk of the force's sample (the central difference
        (a[k] - a[k-2]) / (2 ts) with the "difference" source; the planner's jerk, passed
        in, with "exact").
    offset : float
        c_0 [N], a constant force (gravity on a vertical axis), at rest too.
    coulomb_velocity : float
        Smoothing of sgn(v) [m/s], >= 0: 0 is the sign itself; otherwise v / coulomb_velocity
        clipped to [-1, 1], so the Coulomb force does not jump where the reference reverses.

    Notes
    -----
    One filter is one axis's state, sample after sample: a call from a second thread while
    one runs (``process`` releases the GIL) is refused with an InputError, never interleaved.
    Give each thread its own filter. It pickles with its state (mid-move too).
    """

    def __init__(self, mass: float, snap_gain: float, ts: float, *, snap_source: str = "difference",
                 measurement_delay: int = 0, viscous: float = 0.0, coulomb: float = 0.0,
                 jerk_gain: float = 0.0, offset: float = 0.0, coulomb_velocity: float = 0.0):
        self.mass = check_real("mass", mass, lo=0, unit="kg")
        self.snap_gain = check_real("snap_gain", snap_gain, unit="kg s^2")
        self.ts = _check_ts(ts)
        self.snap_source = check_choice("snap_source", snap_source, SNAP_SOURCES)
        self.measurement_delay = check_int("measurement_delay", measurement_delay, lo=0,
                                           hi=_core.MAX_DELAY, unit="samples")
        self.viscous = check_real("viscous", viscous, unit="N s/m")
        self.coulomb = check_real("coulomb", coulomb, unit="N")
        self.jerk_gain = check_real("jerk_gain", jerk_gain, unit="kg s")
        self.offset = check_real("offset", offset, unit="N")
        self.coulomb_velocity = check_real("coulomb_velocity", coulomb_velocity, lo=0, unit="m/s")
        if 0 < self.coulomb_velocity < 1e-300:
            raise InputError(f"coulomb_velocity = {self.coulomb_velocity!r} m/s must be 0 or at least 1e-300 m/s")
        self._ff = self._core_filter()

    def _core_filter(self):
        """The core's filter of these settings, at rest."""
        return _core.FF(self.mass, self.snap_gain, self.ts, SNAP_SOURCES.index(self.snap_source),
                        self.measurement_delay, self.viscous, self.coulomb, self.jerk_gain, self.offset,
                        self.coulomb_velocity)

    def __getstate__(self):
        """Pickled with the core's filter (its settings and its state, mid-move too)."""
        state = {k: v for k, v in self.__dict__.items() if k != "_ff"}
        state["_ff"] = self._ff.state()
        return state

    def __setstate__(self, state):
        state = dict(state)
        core = state.pop("_ff")
        self.__dict__.update(state)
        self._ff = self._core_filter()
        try:
            self._ff.set_state(core)
        except ValueError as exc:
            raise InputError(f"cannot unpickle the SnapFeedforward: {exc}") from None

    @property
    def lag(self) -> int:
        """Samples by which position reference and acceleration term are delayed (the
        differences'), not counting the measurement delay: the core's rule, read from it."""
        return self._ff.lag

    def reset(self):
        """Back to rest."""
        try:
            self._ff.reset()
        except _core.FilterBusy:
            raise _busy() from None

    def _needs_jerk(self, given: bool):
        if self.jerk_gain != 0 and self.snap_source == "exact" and not given:
            raise InputError("jerk_gain with snap_source='exact' needs the planner's jerk (jerk=...); the state is "
                             "unchanged")

    def step(self, acc: float, snap: float = 0.0, jerk: float | None = None):
        """One sample: returns (force [N], position reference [m], reference velocity [m/s]).

        Parameters
        ----------
        acc : float
            Acceleration setpoint [m/s^2], finite, ``|acc| <`` :data:`ACC_MAX`.
        snap : float
            The planner's snap [m/s^4], finite (used with ``snap_source="exact"`` only).
        jerk : float, optional
            The planner's jerk [m/s^3], finite (``snap_source="exact"`` with a jerk gain only).

        Raises
        ------
        InputError
            acc, snap or jerk not finite (or acc out of range), or no jerk where the jerk
            term needs it; the state is left as it was.
        """
        self._needs_jerk(jerk is not None)
        jerk = 0.0 if jerk is None else jerk
        # chained comparisons, False for NaN and the infinities (the core checks nothing)
        if _ACC_MIN < acc < ACC_MAX and _NINF < snap < _INF and _NINF < jerk < _INF:
            try:
                return self._ff.step(acc, snap, jerk)
            except _core.FilterBusy:
                raise _busy() from None
        if not _ACC_MIN < acc < ACC_MAX:
            raise _bad_sample("acc", acc, "m/s^2", ACC_MAX)
        if not _NINF < snap < _INF:
            raise _bad_sample("snap", snap, "m/s^4")
        raise _bad_sample("jerk", jerk, "m/s^3")

    def process(self, acc, snap=None, jerk=None):
        """A block: arrays (force, position, velocity), bit-identical to calls of :meth:`step`.

        Parameters
        ----------
        acc : array_like, shape (N,)
            Acceleration setpoint [m/s^2], finite, ``|acc| <`` :data:`ACC_MAX`.
        snap : array_like, shape (N,), optional
            The planner's snap [m/s^4] (``snap_source="exact"``); zero when omitted.
        jerk : array_like, shape (N,), optional
            The planner's jerk [m/s^3] (``snap_source="exact"`` with a jerk gain).

        Raises
        ------
        InputError
            A sample not finite (or acc out of range), or no jerk where the jerk term needs
            it; the state is left as it was.
        """
        self._needs_jerk(jerk is not None)
        a = check_signal("acc", acc, unit="m/s^2")
        if not (a.max() < ACC_MAX and a.min() > -ACC_MAX):
            i = int(np.argmax(np.abs(a) >= ACC_MAX))
            raise _bad_sample(f"acc[{i}]", a[i], "m/s^2", ACC_MAX)
        s = None if snap is None else check_signal("snap", snap, length=a.size, unit="m/s^4")
        j = None if jerk is None else check_signal("jerk", jerk, length=a.size, unit="m/s^3")
        out = [np.empty_like(a) for _ in range(3)]
        try:
            self._ff.process(a, s, *out, j)      # releases the GIL; the core's filter refuses other threads meanwhile
        except _core.FilterBusy:
            raise _busy() from None
        return tuple(out)


def _busy() -> InputError:
    return InputError("this SnapFeedforward is running in another thread: its state is one axis's, sample after "
                      "sample; give each thread its own (copy.deepcopy or a new one)")


def zoh_position(acceleration, ts: float) -> np.ndarray:
    """Position [m] from sampled acceleration [m/s^2] through the ZOH double integrator.

    ``I(z) = ts^2 (z + 1) / (2 (z - 1)^2)``, the paper's block I: exactly how a rigid body
    moves under a force m a[k] held over each sample, so it is the position reference that
    is consistent with acceleration feedforward. Starts at rest at 0; not delayed (the
    filter's own reference is this, delayed by its lag).

    Parameters
    ----------
    acceleration : array_like, shape (N,)
        Acceleration held over each sample [m/s^2].
    ts : float
        Sample time [s], in :data:`TS_RANGE`.
    """
    ts = _check_ts(ts)
    force, ref, _ = SnapFeedforward(0.0, 0.0, ts, snap_source="exact").process(acceleration)
    return ref


@dataclass(frozen=True, eq=False)
class FeedforwardSignals:
    """Reference and feedforward force for :func:`snapff.simulate`, sample-aligned.

    Attributes
    ----------
    time : ndarray
        k ts, k from -pre [s].
    acceleration : ndarray
        The planner's acceleration setpoint a[k] [m/s^2].
    reference : ndarray
        Position reference r[k] [m] (block I of the acceleration, delayed as the filter delays it).
    force : ndarray
        Feedforward force f[k] [N].
    kind : str
        One of :data:`KINDS`.
    move : slice
        The samples of the motion (from its first to its last sample, shifted by the lag).
    lag : int
        Samples by which the reference and the acceleration term are delayed (Fig. 8).
    cruise : slice
        The constant-velocity samples of the move (shifted by the lag; empty when the move
        never cruises; None when not known, as for a SwitchedProfile): from the end of the
        acceleration to the start of the deceleration.
    """

    time: np.ndarray
    acceleration: np.ndarray
    reference: np.ndarray
    force: np.ndarray
    kind: str
    move: slice
    lag: int = 0
    cruise: slice | None = None


def feedforward_signals(profile, plant, kind: str = "snap", *, pre: int = 200, post: int = 2000,
                        snap_source: str = "difference", measurement_delay: int = 0,
                        snap_gain: float | None = None, mass: float | None = None, viscous: float = 0.0,
                        coulomb: float = 0.0, gains: dict | None = None,
                        coulomb_velocity: float = 0.0) -> FeedforwardSignals:
    """Sampled reference and feedforward force of one kind, from a planned move.

    Parameters
    ----------
    profile : Profile or SwitchedProfile
        The move (:func:`snapff.plan`, or a running move retargeted or stopped:
        :meth:`Profile.retarget`); its sample time is the controller's.
    plant : ModalPlant or LTI
        The model the feedforward is designed from (m and delta from :func:`inverse_expansion`;
        the truncated inverse and ZPETC use the modes / the discrete plant).
    kind : {"none", "acceleration", "snap", "trunc", "zpetc"}
        none: f = 0. acceleration: f = m a (eq. 3). snap: f = m a + delta s (eq. 11) through the
        Fig. 8 filter. trunc: inverse of rigid body + dominant mode (section V). zpetc: zero
        phase error tracking control of the discrete plant, with preview.
    pre, post : int
        Rest samples before and after the move [samples].
    snap_source : {"difference", "exact"}
        For "snap": backward differences (Fig. 8, one sample of delay) or the planner's snap.
    measurement_delay : int
        Samples by which the feedforward is advanced relative to the measured position.
    snap_gain, mass : float, optional
        Override delta [kg s^2] and m [kg] (e.g. measured or tuned values).
    viscous, coulomb : float
        Friction feedforward [N s/m] and [N]: viscous v + coulomb sgn(v) at the reference
        velocity of the force's sample (the Fig. 8 filter's terms; kinds "acceleration" and
        "snap").
    gains : dict, optional
        The feedforward's terms by name (:data:`TERMS`: velocity, coulomb, acceleration, jerk,
        snap, offset), instead of ``mass``, ``snap_gain``, ``viscous`` and ``coulomb`` (not
        both): f = c_v v + c_c sgn(v) + m a + c_j j + delta s + c_0 through the one filter.
        A term left out is 0, except the acceleration (the model's m) and, for kind "snap",
        the snap (eq. 10's delta). Kinds "acceleration" (whose snap gain is 0) and "snap".
    coulomb_velocity : float
        Smoothing velocity of sgn(v) [m/s] (see :class:`SnapFeedforward`); 0: the sign.

    Returns
    -------
    FeedforwardSignals
    """
    check_choice("kind", kind, KINDS)
    viscous = check_real("viscous", viscous, unit="N s/m")
    coulomb = check_real("coulomb", coulomb, unit="N")
    jerk_gain = offset = 0.0
    if gains is not None:
        g = check_gains(gains)
        given = [n for n, v in (("mass", mass), ("snap_gain", snap_gain), ("viscous", viscous or None),
                                ("coulomb", coulomb or None)) if v is not None]
        if given:
            raise InputError(f"gains and {', '.join(given)} both given: the gains dict holds every term")
        if kind not in ("acceleration", "snap"):
            raise InputError(f"gains go with the kinds acceleration and snap, not {kind!r}")
        if kind == "acceleration" and g.get("snap", 0.0) != 0:
            raise InputError(f"gains['snap'] = {g['snap']!r} kg s^2 with kind 'acceleration', whose snap gain is 0: "
                             "use kind 'snap'")
        mass, snap_gain = g.get("acceleration"), g.get("snap")
        viscous, coulomb = g.get("velocity", 0.0), g.get("coulomb", 0.0)
        jerk_gain, offset = g.get("jerk", 0.0), g.get("offset", 0.0)
    if (viscous or coulomb) and kind not in ("acceleration", "snap"):
        raise InputError(f"viscous and coulomb feedforward go with the kinds acceleration and snap, not {kind!r}")
    check_choice("snap_source", snap_source, SNAP_SOURCES)
    if not isinstance(profile, (Profile, SwitchedProfile)):
        raise InputError(f"profile = {show(profile)} is not a snapff.Profile (make one with snapff.plan) "
                         f"or SwitchedProfile (Profile.retarget, Profile.stop_at)")
    pre = check_int("pre", pre, lo=0, unit="samples")
    post = check_int("post", post, lo=0, unit="samples")
    check_memory("the feedforward signals", pre + profile.total_samples + 1 + post, arrays=12)
    s = profile.sample(pre=pre, post=post)
    m, delta = feedforward_gains(plant, mass, snap_gain)
    ts = profile.ts
    if kind in ("none", "acceleration", "snap"):
        src = snap_source if kind == "snap" else "exact"
        ff = SnapFeedforward(m if kind != "none" else 0.0, delta if kind == "snap" else 0.0, ts,
                             snap_source=src, measurement_delay=measurement_delay, viscous=viscous, coulomb=coulomb,
                             jerk_gain=jerk_gain, offset=offset, coulomb_velocity=coulomb_velocity)
        exact = src == "exact"
        force, ref, _ = ff.process(s.acceleration, s.snap if exact else None,
                                   s.jerk if exact and jerk_gain != 0 else None)
        lag = ff.lag
    else:
        block_i = SnapFeedforward(0.0, 0.0, ts, snap_source="exact", measurement_delay=measurement_delay)
        _, ref, _ = block_i.process(s.acceleration)
        if kind == "trunc":
            force = truncated_inverse_force(plant, s.acceleration, ts, mass=m)
        else:
            force = zpetc_force(plant, zoh_position(s.acceleration, ts), ts)
        lag = 0
    if not np.isfinite(force).all():                  # absurd but finite gains: named, not inf
        k = int(np.flatnonzero(~np.isfinite(force))[0])
        raise InputError(f"mass = {show(m)} kg, snap_gain = {show(delta)} kg s^2 are out of range for this move: "
                         f"the feedforward force overflows (not finite from sample {k}); m a and delta s must be "
                         "finite numbers of newtons")
    start = s.move_start + lag
    cruise = None                                     # a switched move's: not one cruise
    if isinstance(profile, Profile):
        phases = profile.phase_samples
        accel = start + sum(phases[: len(phases) // 2])   # the middle phase is the cruise
        cruise = slice(accel, accel + phases[len(phases) // 2])
    return FeedforwardSignals(s.time, s.acceleration, ref, force, kind,
                              slice(start, start + profile.total_samples), lag, cruise)
