"""Setpoints: time-optimal point-to-point profiles on the sample grid (C core planner).

:func:`plan` gives the symmetric profile of order 4 (bounds on velocity, acceleration,
jerk and snap: 15 phases), 3 (``d_max`` omitted: 7 phases) or 2 (``j_max`` omitted too:
3 phases). Every phase lasts a whole number of samples, no bound is exceeded (to a
relative 1e-12, the rounding of decimal inputs), the endpoint is exact, and no other such
profile reaches the target in fewer samples. Samples are the closed-form polynomial of
their phase: no drift however long the move.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from . import _core
from .checks import as_real_array, check_int, check_real
from .errors import CoreError, InputError
from .memory import check_memory

__all__ = ["Profile", "SampledProfile", "Spectrum", "SwitchedProfile", "plan", "plan_axes"]


@dataclass(frozen=True, eq=False)
class SampledProfile:
    """A profile sampled at k = -pre .. total_samples + post (the last move sample is
    total_samples - 1; from total_samples on it rests at the target).

    Attributes
    ----------
    index : ndarray of int
        Sample index k relative to the start of the move.
    time : ndarray
        k ts [s] (negative before the move).
    position, velocity, acceleration, jerk, snap : ndarray
        [m], [m/s], [m/s^2], [m/s^3], [m/s^4].
    move_start : int
        Position of k = 0 in the arrays (= pre).
    ts : float
        Sample time [s].
    """

    index: np.ndarray
    time: np.ndarray
    position: np.ndarray
    velocity: np.ndarray
    acceleration: np.ndarray
    jerk: np.ndarray
    snap: np.ndarray
    move_start: int
    ts: float


@dataclass(frozen=True, eq=False)
class Spectrum:
    """Amplitude spectrum of a sampled profile (the paper's Fig. 3).

    Attributes
    ----------
    freq_hz : ndarray
        Frequencies above 0 up to Nyquist [Hz].
    position : ndarray
        |R(f)|, continuous-time Fourier transform of the position minus its final step,
        computed from the acceleration as |A(f)| / (2 pi f)^2 [m/Hz].
    acceleration : ndarray
        |A(f)| [m/s^2/Hz].
    """

    freq_hz: np.ndarray
    position: np.ndarray
    acceleration: np.ndarray

    def plot(self, ax=None, *, scaled: bool = True):
        """Position spectrum on log axes; returns the matplotlib axes.

        Parameters
        ----------
        ax : matplotlib Axes, optional
            Where to draw (a new figure when omitted).
        scaled : bool
            Scale to a peak of 1 (as the paper's Fig. 3).
        """
        import matplotlib.pyplot as plt

        if ax is None:
            _, ax = plt.subplots(figsize=(7, 4))
        y = self.position / self.position.max() if scaled else self.position
        ax.loglog(self.freq_hz, y)
        ax.set_xlabel("frequency [Hz]")
        ax.set_ylabel("reference spectrum" + (" (scaled)" if scaled else " [m/Hz]"))
        ax.grid(True, which="both", alpha=0.3)
        return ax


def _restore_profile(cls, state: bytes):
    """A Profile from Profile.__reduce__'s bytes."""
    try:
        return _core.plan_restore(cls, state)
    except ValueError as exc:
        raise InputError(f"cannot unpickle the Profile: {exc}") from None


class Profile(_core.PlanBase):
    """A planned move; create it with :func:`plan`. It holds the core's plan (inline: its
    base class, whose members are the read-only attributes below).

    Attributes (read-only)
    ----------------------
    order : int
        4, 3 or 2.
    total_samples : int
        Samples from the start of the move to standstill.
    total_time : float
        total_samples ts [s].
    phase_samples : tuple of int
        Length of each of the 15, 7 or 3 phases [samples].
    peak_velocity, peak_acceleration : float
        Peaks reached [m/s], [m/s^2].
    peak_jerk, peak_snap : float or None
        Peaks reached [m/s^3], [m/s^4]; None where that derivative is unbounded (lower order).
    final_position : float
        Closed-form position at the end of the last phase [m].
    distance, ts : float
        As planned.
    """

    __slots__ = ()

    def __init__(self, distance: float, v_max: float, a_max: float, j_max: float | None = None,
                 d_max: float | None = None, *, ts: float):
        super().__init__()
        self.compute(distance, v_max, a_max, j_max, d_max, ts=ts)

    @property
    def total_time(self) -> float:
        """total_samples ts [s]."""
        return self.total_samples * self.ts

    def __reduce__(self):
        """Pickled as the core's plan (its bytes): unpickled bit for bit, without planning again."""
        return _restore_profile, (type(self), _core.plan_state(self))

    def compute(self, distance: float, v_max: float, a_max: float, j_max: float | None = None,
                d_max: float | None = None, *, ts: float) -> None:
        """Plan again in place, without allocating: the hot-loop form of :func:`plan`.

        Parameters
        ----------
        distance, v_max, a_max, j_max, d_max, ts
            As in :func:`plan`. On error the profile is left as it was.
        """
        # (the binding's fast path has taken every call of floats that plans: check the values,
        # then plan their float values; a refusal of the core is explained)
        status = _plan_compute(self, *_as_floats(distance, v_max, a_max, j_max, d_max, ts))
        if status:
            _explain(status, distance, v_max, a_max, j_max, d_max, ts)

    # compute is replaced below by the binding's builtin with the same signature and docstring
    # (as snapff.plan is): Python floats and ints plan in place in one native call, with no Python frame;
    # this method is the path of every other call and of every refusal.

    def __repr__(self):
        if self.from_state:
            return (f"Profile(order={self.order}, start={self.start!r}, target={self.target!r}, "
                    f"total_samples={self.total_samples}, phase_samples={self.phase_samples})")
        return (f"Profile(order={self.order}, distance={self.distance!r}, total_samples={self.total_samples}, "
                f"phase_samples={self.phase_samples})")

    def state(self, k: int) -> tuple:
        """The state at sample k, (position, velocity, acceleration, jerk): a start for
        :func:`plan_from` or :func:`stop`.

        Parameters
        ----------
        k : int
            Sample index [samples]; k < 0 is before the move (rest at 0, or a plan's start
            state), k >= total_samples at rest at the end.
        """
        k = check_int("k", k, lo=-(2 ** 62), hi=2 ** 62, unit="samples")
        return _core.plan_eval(self, k)[:4]

    @property
    def outside(self) -> tuple:
        """The bounds the start was outside and the plan brings it back within: a tuple of
        "velocity", "acceleration", "jerk" (empty for a start within every bound)."""
        return tuple(name for bit, name in ((1, "velocity"), (2, "acceleration"), (4, "jerk"))
                     if self._outside & bit)

    def sample(self, pre: int = 0, post: int = 0) -> SampledProfile:
        """All signals at k = -pre .. total_samples + post (rest before and after the move).

        Differentiating feedforward filters need rest samples before the motion (without
        them the first jerk step is lost and the rigid body drifts away), and the settling is
        seen after it.

        Parameters
        ----------
        pre, post : int
            Rest samples before and after the move [samples], >= 0.
        """
        return _sampled(self, pre, post)

    def _sample_into(self, start: int, signals: list) -> None:
        """Samples k = start, start + 1, ... into the five arrays of ``signals`` (one length)."""
        _core.plan_sample_into(self, start, *signals)

    def retarget(self, k: int, target: float, v_max: float, a_max: float, j_max: float | None = None,
                 d_max: float | None = None) -> "SwitchedProfile":
        """This move up to sample k, then :func:`plan_from` its state to ``target``: what a
        controller streams when the target changes at sample k of the running move.

        Parameters
        ----------
        k : int
            The switch [samples]: samples 0 .. k - 1 are this move's, sample k is the new
            plan's first (the state of this move at k). 1 <= k <= total_samples - 1: a sample
            inside the move.
        target : float
            Where the new plan comes to rest [m] (absolute).
        v_max, a_max, j_max, d_max : float
            The new plan's bounds, as in :func:`plan` (the running move's own, or lowered ones);
            at least this move's order (a 4th-order move needs ``d_max``: the jerk continues).

        Returns
        -------
        SwitchedProfile

        Examples
        --------
        >>> import snapff
        >>> table1 = snapff.plan(0.08, 0.5, 10.0, 2000.0, 1e6, ts=0.25e-3)
        >>> table1.retarget(434, 0.12, 0.5, 10.0, 2000.0, 1e6).total_samples   # mid-cruise, further on
        1188
        >>> snapff.plan(0.12, 0.5, 10.0, 2000.0, 1e6, ts=0.25e-3).total_samples  # as if planned so
        1188
        """
        return _switch(self, k, target, v_max, a_max, j_max, d_max)

    def stop_at(self, k: int, v_max: float, a_max: float, j_max: float | None = None,
                d_max: float | None = None) -> "SwitchedProfile":
        """This move up to sample k, then :func:`stop` from its state (a feed hold).

        Parameters
        ----------
        k, v_max, a_max, j_max, d_max
            As in :meth:`retarget`.

        Returns
        -------
        SwitchedProfile
        """
        return _switch(self, k, None, v_max, a_max, j_max, d_max)

    def spectrum(self, *, n_fft: int | None = None) -> Spectrum:
        """Amplitude spectrum of the move (the paper's Fig. 3), from its acceleration.

        Parameters
        ----------
        n_fft : int, optional
            FFT length (default: 8x the move, a power of two); sets the frequency resolution.
        """
        n = self.total_samples + 1
        n_fft = 1 << int(np.ceil(np.log2(8 * n))) if n_fft is None else check_int("n_fft", n_fft, lo=n)
        check_memory(f"the spectrum with n_fft = {n_fft}", n_fft, arrays=4)
        a = self.sample().acceleration
        spec = np.fft.rfft(a, n_fft) * self.ts
        f = np.fft.rfftfreq(n_fft, self.ts)[1:]
        acc = np.abs(spec[1:])
        return Spectrum(f, acc / (2 * np.pi * f) ** 2, acc)

    def plot(self, *, pre: int = 0, post: int = 0):
        """Position, velocity, acceleration, jerk and snap against time; returns the figure.

        Parameters
        ----------
        pre, post : int
            Rest samples shown before and after the move [samples].
        """
        return _plot(self, pre, post, f"order {self.order}: {self.total_samples} samples, "
                                      f"{self.total_time * 1e3:.2f} ms")

    def as_dict(self) -> dict:
        """The plan's numbers, as the CLI's JSON prints them."""
        return {"order": self.order, "total_samples": self.total_samples, "total_time": self.total_time,
                "phase_samples": list(self.phase_samples), "peak_velocity": self.peak_velocity,
                "peak_acceleration": self.peak_acceleration, "peak_jerk": self.peak_jerk,
                "peak_snap": self.peak_snap, "final_position": self.final_position}


_compute = Profile.compute
Profile.compute = _core.compute_method(Profile, _compute)


def _plan(distance: float, v_max: float, a_max: float, j_max: float | None = None,
          d_max: float | None = None, *, ts: float) -> Profile:
    """Time-optimal rest-to-rest move on the sample grid.

    Parameters
    ----------
    distance : float
        Signed move [m], finite and nonzero.
    v_max, a_max : float
        Velocity [m/s] and acceleration [m/s^2] bounds, finite and > 0.
    j_max : float, optional
        Jerk bound [m/s^3]; omitted: a 2nd-order (acceleration-limited) profile.
    d_max : float, optional
        Snap bound [m/s^4]; omitted: a 3rd-order profile. Needs ``j_max``.
    ts : float
        Sample time [s].

    Returns
    -------
    Profile

    Raises
    ------
    InputError
        A bound or ts not finite and positive, a zero or infinite distance, d_max without
        j_max, a move of more than 2^52 samples, or a ts so large (or bounds so extreme)
        that the profile's derivatives leave double precision.

    Examples
    --------
    >>> import snapff
    >>> snapff.plan(0.08, 0.5, 10.0, 2000.0, 1e6, ts=0.25e-3).total_samples   # Table I
    868
    >>> snapff.plan(0.08, 0.5, 10.0, 2000.0, ts=0.25e-3).total_samples        # 3rd order
    860
    """
    # snapff.plan below is this function with a native fast path for Python numbers; this is
    # the path of every other call and of every refusal: check the values, then plan their
    # float values in one call that creates the Profile; a refusal of the core is explained.
    profile = _plan_new(Profile, *_as_floats(distance, v_max, a_max, j_max, d_max, ts))
    if profile.__class__ is int:
        _explain(profile, distance, v_max, a_max, j_max, d_max, ts)
    return profile


_INF = float("inf")
_MAX_SAMPLES = 2.0 ** 52  # SF_PLAN_MAX_SAMPLES
_plan_new = _core.plan_new
_plan_compute = _core.plan_compute

# snapff.plan: _plan as a builtin of the binding (same signature and docstring). A call with
# Python floats or ints (None for an omitted bound) and ts by keyword plans in one native
# call, with no Python frame; any other call, and any move the core refuses, runs _plan.
_plan.__name__ = _plan.__qualname__ = "plan"  # its TypeErrors name plan(), as the user called it
plan = _core.plan_function(Profile, _plan)


_FLOATS = (float, np.float64)
_LIMIT_FIELDS = (("distance", "m"), ("v_max", "m/s"), ("a_max", "m/s^2"), ("j_max", "m/s^3"),
                 ("d_max", "m/s^4"), ("ts", "s"))


def _as_floats(distance, v_max, a_max, j_max, d_max, ts):
    """The limits as the core takes them, each checked to be a real number (inf for an
    omitted bound); the core checks their ranges."""
    # (the common case, at once: floats, none NaN; a sixth of a 3rd-order stop's time from Python)
    if (type(distance) in _FLOATS and type(v_max) in _FLOATS and type(a_max) in _FLOATS and type(ts) in _FLOATS
            and (j_max is None or type(j_max) in _FLOATS) and (d_max is None or type(d_max) in _FLOATS)
            and distance == distance and v_max == v_max and a_max == a_max and ts == ts
            and j_max == j_max and d_max == d_max):
        return [float(distance), float(v_max), float(a_max), _INF if j_max is None else float(j_max),
                _INF if d_max is None else float(d_max), float(ts)]
    given = (distance, v_max, a_max, j_max, d_max, ts)
    values = [check_real(name, value, allow_inf=True, unit=unit) if value is not None else _INF
              for (name, unit), value in zip(_LIMIT_FIELDS, given)]
    for k in (0, 1, 2, 5):  # (j_max and d_max may be omitted)
        if given[k] is None:
            raise InputError(f"{_LIMIT_FIELDS[k][0]} = None is not a real number")
    return values


def _explain(status, distance, v_max, a_max, j_max, d_max, ts):
    """The core refused a plan: name the field, its value and the allowed range."""
    check_real("distance", distance, unit="m")
    if abs(float(distance)) < 2.2250738585072014e-308:  # zero or subnormal
        raise InputError(f"distance = {distance!r} is out of range: must be finite and nonzero, "
                         f"at least 2.2e-308 in magnitude [m]")
    for name, value, unit in (("v_max", v_max, "m/s"), ("a_max", a_max, "m/s^2"), ("j_max", j_max, "m/s^3"),
                              ("d_max", d_max, "m/s^4"), ("ts", ts, "s")):
        if value is not None:
            check_real(name, value, lo=0, lo_open=True, unit=unit)
    if d_max is not None and j_max is None:
        raise InputError(f"d_max = {d_max!r} needs j_max: a snap bound without a jerk bound")
    bounds = [b for b in (d_max, j_max, a_max, v_max) if b is not None]  # top derivative first
    if status == _core.E_ARG:  # once the values are fine: the move is too long
        # k levels of at most N samples have a product of at most (N/k)^k, and level k's
        # product must reach distance / (bound ts^k): so N >= k (distance / (bound ts^k))^(1/k)
        lx, lt = math.log10(abs(float(distance))), math.log10(float(ts))
        need = max(math.log10(k) + (lx - math.log10(float(b)) - k * lt) / k
                   for k, b in zip(range(len(bounds), 0, -1), bounds))
        raise InputError(f"move too long: it needs at least 1e{need:.1f} samples, more than the planner's "
                         f"cap of 2^52 = {_MAX_SAMPLES:.4g} (distance / (v_max ts) = "
                         f"{abs(float(distance)) / (float(v_max) * float(ts)):.6g})")
    if status == _core.E_LIMITS:  # with every value in range: the profile is not representable
        order = len(bounds)
        scale = math.log10(abs(float(distance))) - order * math.log10(float(ts))
        raise InputError(f"ts = {ts!r} is out of range for these bounds: the profile's derivatives "
                         f"(distance / ts^{order} ~ 1e{scale:.0f}) leave the range of double precision; "
                         f"ts must keep them between 1e-300 and 1e300 [s]")
    raise CoreError(f"the planner refused the move (status {status}) though every value is in range")


def _start_state(start):
    """(position, velocity, acceleration, jerk) from a tuple of 2 to 4 reals (the missing ones 0)."""
    if type(start) is tuple and len(start) == 4 and all(type(x) is float and math.isfinite(x) for x in start):
        return list(start)  # (Profile.state's, at once)
    try:
        values = list(start)
    except TypeError:
        raise InputError(f"start = {start!r} is not a state: give (position, velocity[, acceleration[, jerk]]) "
                         f"or Profile.state(k)") from None
    if not 2 <= len(values) <= 4:
        raise InputError(f"start has {len(values)} values; a state is (position, velocity[, acceleration[, jerk]])")
    names = (("start position", "m"), ("start velocity", "m/s"), ("start acceleration", "m/s^2"),
             ("start jerk", "m/s^3"))
    out = [check_real(name, v, unit=unit) for (name, unit), v in zip(names, values)]
    return out + [0.0] * (4 - len(out))


def _from_state(start, target, v_max, a_max, j_max, d_max, ts, stop):
    p, v, a, j = _start_state(start)
    if not stop:
        target = check_real("target", target, unit="m")
    limits = _as_floats(1.0, v_max, a_max, j_max, d_max, ts)[1:]
    result = _core.plan_from_new(Profile, p, v, a, j, 0.0 if stop else target, *limits, stop)
    if result.__class__ is not int:
        return result
    if result == _core.E_STATE:
        raise InputError(f"start = ({p!r}, {v!r}, {a!r}, {j!r}) cannot keep the bounds: whatever the top "
                         f"derivative does, a bound will be passed (v_max = {v_max!r}, a_max = {a_max!r}, "
                         f"j_max = {j_max!r}, d_max = {d_max!r})")
    # every value is a real number: the core's refusal is the bounds' or the length's, which
    # _explain names for the move itself (a stop: the distance of braking at a_max)
    span = 1.0
    if result == _core.E_ARG and float(a_max) > 0:
        span = abs(target - p) if not stop else v * v / (2 * float(a_max))
    _explain(result, span if span > 0 else 1.0, v_max, a_max, j_max, d_max, ts)


def plan_from(start, target: float, v_max: float, a_max: float, j_max: float | None = None,
              d_max: float | None = None, *, ts: float) -> Profile:
    """A move from any state to rest at ``target``: a retarget of a running move.

    The profile changes the velocity from the start's to a peak, cruises, and decelerates as
    :func:`plan` does; every phase a whole number of samples, the bounds held at every sample
    and between samples, the start exact and the end at ``target``. From a state of a running
    plan to its own target it is, where the search finds it, that plan's rest.

    Parameters
    ----------
    start : tuple
        (position [m], velocity [m/s], acceleration [m/s^2], jerk [m/s^3]), or
        :meth:`Profile.state`; at 3rd order the jerk is free (it may jump), at 2nd order the
        acceleration too. A start beyond a bound is brought back within it as fast as the
        other bounds allow (:attr:`Profile.outside` says which).
    target : float
        Where to come to rest [m] (absolute, as the start's position).
    v_max, a_max, j_max, d_max, ts
        As in :func:`plan`.

    Raises
    ------
    InputError
        A value out of range (as :func:`plan`), or a start from which the bounds cannot be
        kept (say an acceleration that will pass a_max whatever the snap does).

    Examples
    --------
    >>> import snapff
    >>> table1 = snapff.plan(0.08, 0.5, 10.0, 2000.0, 1e6, ts=0.25e-3)
    >>> snapff.plan_from(table1.state(300), 0.08, 0.5, 10.0, 2000.0, 1e6, ts=0.25e-3).total_samples
    568
    """
    return _from_state(start, target, v_max, a_max, j_max, d_max, ts, False)


def stop(start, v_max: float, a_max: float, j_max: float | None = None, d_max: float | None = None, *,
         ts: float) -> Profile:
    """The shortest stop found from any state: to rest wherever the bounds allow
    (:attr:`Profile.target` says where).

    Parameters
    ----------
    start : tuple
        (position [m], velocity [m/s], acceleration [m/s^2], jerk [m/s^3]), or
        :meth:`Profile.state`, as in :func:`plan_from`.
    v_max, a_max, j_max, d_max, ts
        As in :func:`plan`.

    Raises
    ------
    InputError
        As :func:`plan_from`.

    Examples
    --------
    >>> import snapff
    >>> table1 = snapff.plan(0.08, 0.5, 10.0, 2000.0, 1e6, ts=0.25e-3)
    >>> halt = snapff.stop(table1.state(434), 0.5, 10.0, 2000.0, 1e6, ts=0.25e-3)
    >>> halt.total_samples, round(halt.target, 6)
    (228, 0.05425)
    """
    return _from_state(start, None, v_max, a_max, j_max, d_max, ts, True)



def least_time(start, target: float | None, v_max: float, a_max: float, j_max: float) -> float:
    """The least time [s] of any jerk-limited move from ``start`` to rest at ``target``
    (``target=None``: a stop, to rest anywhere), in continuous time with the jerk free to jump.

    The duration a continuous-time, time-optimal generator such as Ruckig gives for the same
    state and bounds (|v| <= v_max, |a| <= a_max, |j| <= j_max); no plan of :func:`plan_from` or
    :func:`stop` from that state under those bounds, at 3rd or 4th order, is shorter. The start's
    jerk is not used.

    Parameters
    ----------
    start : tuple
        (position [m], velocity [m/s], acceleration [m/s^2][, jerk]), or :meth:`Profile.state`.
    target : float or None
        Where to come to rest [m]; None for a stop.
    v_max, a_max, j_max : float
        Bounds [m/s, m/s^2, m/s^3], finite and > 0.

    Raises
    ------
    InputError
        A value out of range, or a start outside the bounds or whose acceleration takes the
        velocity past v_max however fast it is brought to 0.

    Examples
    --------
    >>> import snapff
    >>> round(snapff.least_time((0.0, 0.0, 0.0), 2.0, 0.5, 4.0, 100.0), 12)  # D/V + V/A + A/J
    4.165
    """
    p, v, a, _ = _start_state(start)
    stop = target is None
    if not stop:
        target = check_real("target", target, unit="m")
    bounds = [check_real(name, value, lo=0, lo_open=True, unit=unit)
              for name, value, unit in (("v_max", v_max, "m/s"), ("a_max", a_max, "m/s^2"), ("j_max", j_max, "m/s^3"))]
    result = _core.plan_least_time(p, v, a, 0.0 if stop else target, *bounds, stop)
    if isinstance(result, float):
        return result
    raise InputError(f"start = ({p!r}, {v!r}, {a!r}) is outside the bounds or cannot keep them: |velocity| <= "
                     f"v_max = {bounds[0]!r}, |acceleration| <= a_max = {bounds[1]!r}, and braking the acceleration "
                     f"at j_max = {bounds[2]!r} must leave |velocity| <= v_max")


# -- sampling and plotting, shared by Profile and SwitchedProfile ----------------------------

def _sampled(profile, pre, post) -> SampledProfile:
    """``profile.sample(pre, post)``: the arrays filled by the profile's ``_sample_into``."""
    pre = check_int("pre", pre, lo=0, unit="samples")
    post = check_int("post", post, lo=0, unit="samples")
    n = pre + profile.total_samples + 1 + post
    check_memory(f"sampling the move with pre = {pre} and post = {post}", n, arrays=7)
    sig = [np.empty(n) for _ in range(5)]
    profile._sample_into(-pre, sig)
    index = np.arange(-pre, n - pre)
    return SampledProfile(index, index * profile.ts, *sig, move_start=pre, ts=profile.ts)


def _plot(profile, pre, post, title, switch=None):
    """Position .. snap against time (``profile.plot``); a dotted line at the time ``switch`` [s]."""
    import matplotlib.pyplot as plt

    s = profile.sample(pre, post)
    rows = [("position", "m", s.position), ("velocity", "m/s", s.velocity),
            ("acceleration", "m/s²", s.acceleration), ("jerk", "m/s³", s.jerk)]
    if profile.order == 4:
        rows.append(("snap", "m/s⁴", s.snap))
    top = {4: "snap", 3: "jerk", 2: "acceleration"}[profile.order]  # piecewise constant
    fig, axes = plt.subplots(len(rows), 1, sharex=True, figsize=(8, 1.8 * len(rows)))
    for ax, (name, unit, y) in zip(axes, rows):
        ax.plot(s.time, y, drawstyle="steps-post" if name == top else "default")
        if switch is not None:
            ax.axvline(switch, color="C3", ls=":", lw=1.2)
        ax.set_ylabel(f"{name}\n[{unit}]")
        ax.grid(True, alpha=0.3)
    axes[-1].set_xlabel("time [s]")
    axes[0].set_title(title)
    fig.tight_layout()
    return fig


# -- a running move switched to a new plan ----------------------------------------------------

@dataclass(frozen=True, eq=False)
class SwitchedProfile:
    """A running move up to sample ``switch``, then a plan from its state there: what a
    controller streams when it retargets or stops the move at that sample (the core's
    sf_sampler_retarget). Made by :meth:`Profile.retarget` and :meth:`Profile.stop_at`; it
    samples, plots and simulates as a :class:`Profile` does (:func:`snapff.feedforward_signals`
    takes it: the feedforward filter and the loop run on through the switch).

    Samples k < switch are the running move's, samples k >= switch the new plan's sample
    k - switch; its first is the running move's state at ``switch``, so position, velocity
    and acceleration continue, and the jerk too at 4th order (a 3rd-order plan's jerk may jump).

    Attributes
    ----------
    running : Profile or SwitchedProfile
        The move that was running.
    switch : int
        The sample of the switch [samples], 1 .. running.total_samples - 1.
    new : Profile
        The plan from the running move's state at ``switch`` (:func:`plan_from` or :func:`stop`).
    kind : str
        "retarget" or "stop".
    """

    running: "Profile | SwitchedProfile"
    switch: int
    new: Profile
    kind: str

    def __post_init__(self):
        # made by Profile.retarget / stop_at; built by hand, the parts must still meet
        if not (isinstance(self.running, (Profile, SwitchedProfile)) and isinstance(self.new, Profile)
                and self.new.from_state and self.kind in ("retarget", "stop")):
            raise InputError("a SwitchedProfile is a running Profile, a plan from its state (plan_from or stop) and "
                             "kind 'retarget' or 'stop': make it with Profile.retarget or Profile.stop_at")
        if self.new.order < self.running.order:
            need = "d_max (a snap bound)" if self.running.order == 4 else "j_max (a jerk bound)"
            what = "jerk" if self.running.order == 4 else "acceleration"
            raise InputError(f"the running move is of order {self.running.order}: its new plan needs {need} too "
                             f"(finite), else its {what} jumps at the switch")
        held = self.new.order        # the derivatives a plan of this order starts from: 2 to 4
        if self.new.start[:held] != self.running.state(self.switch)[:held]:
            raise InputError(f"the new plan starts at {self.new.start!r}, not at the running move's state at sample "
                             f"{self.switch!r}, {self.running.state(self.switch)!r}")

    @property
    def ts(self) -> float:
        """Sample time [s]."""
        return self.new.ts

    @property
    def order(self) -> int:
        """The new plan's order (4, 3 or 2)."""
        return self.new.order

    @property
    def total_samples(self) -> int:
        """Samples from the start of the running move to standstill: switch + new.total_samples."""
        return self.switch + self.new.total_samples

    @property
    def total_time(self) -> float:
        """total_samples ts [s]."""
        return self.total_samples * self.ts

    @property
    def switch_time(self) -> float:
        """switch ts [s] from the start of the running move."""
        return self.switch * self.ts

    @property
    def target(self) -> float:
        """Where the move comes to rest [m]."""
        return self.new.target

    def __repr__(self):
        return (f"SwitchedProfile(kind={self.kind!r}, switch={self.switch}, target={self.target!r}, "
                f"total_samples={self.total_samples})")

    def state(self, k: int) -> tuple:
        """The state at sample k, (position, velocity, acceleration, jerk), as :meth:`Profile.state`.

        Parameters
        ----------
        k : int
            Sample index from the start of the running move [samples].
        """
        k = check_int("k", k, lo=-(2 ** 62), hi=2 ** 62, unit="samples")
        return self.running.state(k) if k < self.switch else self.new.state(k - self.switch)

    sample = Profile.sample        # through _sample_into below: the running move, then the new plan

    @property
    def label(self) -> str:
        """What the switch does, for titles and legends: "retarget to 0.12 m", "stop (at 0.05425 m)"."""
        return f"retarget to {self.target:.6g} m" if self.kind == "retarget" else f"stop (at {self.target:.6g} m)"

    def _sample_into(self, start: int, signals: list) -> None:
        n = signals[0].size
        cut = min(max(self.switch - start, 0), n)      # samples before the switch
        if cut:
            self.running._sample_into(start, [a[:cut] for a in signals])
        if cut < n:
            self.new._sample_into(start + cut - self.switch, [a[cut:] for a in signals])

    spectrum = Profile.spectrum

    def plot(self, *, pre: int = 0, post: int = 0):
        """Position .. snap against time with a dotted line at the switch; returns the figure.

        Parameters
        ----------
        pre, post : int
            Rest samples shown before and after the move [samples].
        """
        return _plot(self, pre, post, f"{self.label} at {self.switch_time * 1e3:.2f} ms (sample {self.switch}): "
                                      f"{self.total_samples} samples, {self.total_time * 1e3:.2f} ms",
                     self.switch_time)

    retarget = Profile.retarget    # switched again: k counts from the start of this whole move
    stop_at = Profile.stop_at      # of this whole move, as retarget

    def as_dict(self) -> dict:
        """The switch and both plans' numbers, as the CLI's JSON prints them."""
        return {"kind": self.kind, "switch_sample": self.switch, "switch_time": self.switch_time,
                "target": self.target, "total_samples": self.total_samples, "total_time": self.total_time,
                "running": self.running.as_dict(), "new": self.new.as_dict()}


def _switch(running, k, target, v_max, a_max, j_max, d_max) -> SwitchedProfile:
    """``running`` up to sample k, then plan_from (target given) or stop from its state there."""
    last = running.total_samples - 1
    k = check_int("k", k, unit="samples")                     # a whole number, or the error
    if not 1 <= k <= last:
        raise InputError(f"k = {k} is out of range: the switch must be a sample inside the running move, "
                         f"1 .. {last} [samples] (times {running.ts:g} .. {last * running.ts:g} s; at 0 the move "
                         f"has not started, from {last + 1} on it rests at its end)")
    start = running.state(k)
    if target is None:
        new = stop(start, v_max, a_max, j_max, d_max, ts=running.ts)
    else:
        new = plan_from(start, target, v_max, a_max, j_max, d_max, ts=running.ts)
    return SwitchedProfile(running, k, new, "stop" if target is None else "retarget")

def _per_axis(name, value, n):
    if value is None:
        return [None] * n
    vals = as_real_array(name, value)
    vals = np.broadcast_to(vals, (n,)) if vals.ndim == 0 else vals
    if vals.shape != (n,):
        raise InputError(f"{name} has {vals.size} values; expected 1 or {n} (one per axis)")
    return [float(v) for v in vals]


def plan_axes(distances, v_max, a_max, j_max=None, d_max=None, *, ts: float) -> tuple:
    """Several axes on one straight line: every axis starts and stops together.

    Each axis moves ``distances[i] * lambda(t)`` with one shared profile lambda from 0 to 1,
    planned under the tightest of the axes' bounds taken along the line
    (``bound_i / |distance_i|``): the slowest axis sets the duration, the others are scaled
    copies within their own bounds. This is the time-optimal straight-line move.

    Parameters
    ----------
    distances : sequence of float
        Signed move of each axis [m]; zeros are allowed (that axis rests), not all of them.
    v_max, a_max, j_max, d_max : float or sequence of float
        Bounds as in :func:`plan`, one value for all axes or one per axis.
    ts : float
        Sample time [s].

    Returns
    -------
    tuple of Profile
        One per axis, all with the same ``total_samples`` and ``phase_samples``.
    """
    x = as_real_array("distances", distances, "m")
    if x.ndim != 1 or x.size == 0:
        raise InputError("distances must be a non-empty 1-D sequence of numbers [m]")
    if not np.all(np.isfinite(x)):
        i = int(np.flatnonzero(~np.isfinite(x))[0])
        raise InputError(f"distances[{i}] = {x[i]!r} is not finite [m]")
    moving = x != 0
    if not np.any(moving):
        raise InputError("distances are all zero: nothing to move [m]")
    n = x.size
    bounds = {name: _per_axis(name, val, n) for name, val in
              (("v_max", v_max), ("a_max", a_max), ("j_max", j_max), ("d_max", d_max))}

    def along(name):
        vals = bounds[name]
        if vals[0] is None:
            return None
        return min(float(vals[i]) / abs(float(x[i])) for i in range(n) if moving[i])  # inf for a tiny axis

    for name, vals in bounds.items():
        for i, v in enumerate(vals):
            if v is not None and not (v > 0 and np.isfinite(v)):
                raise InputError(f"{name}[{i}] = {v!r} is out of range: must be finite and > 0")
    path = plan(1.0, along("v_max"), along("a_max"), along("j_max"), along("d_max"), ts=ts)
    out = []
    for i, xi in enumerate(x):
        axis = _core.plan_scaled(Profile, path, float(xi))
        if axis.__class__ is int:
            raise InputError(f"distances[{i}] = {float(xi)!r} m is too small beside the others: its "
                             f"scaled profile leaves double precision (ratio {abs(xi) / np.max(np.abs(x)):.3g})")
        out.append(axis)
    return tuple(out)
