"""Closed-loop simulation of the 2DOF loop of the paper's Fig. 1 (per-sample loop in C).

Per sample k: y[k] plant output; m[k] = Q(y[k] + n[k]) measured (seeded noise, encoder
quantum); the controller sees e_m[k] = r[k] - m[k - delay]; u[k] = sat(C e_m + f[k]) is
held over the sample (ZOH). Reported: the true servo error e = r - y, the measured error,
u, y, and the open-loop error r - P f of the feedforward alone.

Only the signals asked for are computed and stored (``signals=``), into arrays the caller
may pass (``out=``): at ten million samples, five fresh arrays cost more than the loop.
"""

from __future__ import annotations

import math

from dataclasses import dataclass
from functools import cached_property

import numpy as np

from . import _core
from .analysis import SETTLING_BAND, settling_time
from .checks import as_real_array, check_finite, check_int, check_real, check_signal, show
from .errors import InputError
from .memory import check_memory
from .feedback import Controller
from .plant import DiscretePlant, _same_ts, as_discrete

__all__ = ["Friction", "simulate", "simulate_batch", "SimulationResult", "Summary", "SIGNALS"]

#: The signals a simulation can return, in the core's order.
SIGNALS = ("error", "measured_error", "control", "output", "open_loop_error")


@dataclass(frozen=True)
class Summary:
    """The numbers of one run (per case for a batch), SI units.

    Attributes
    ----------
    peak_servo_error : float
        max |e| over the run [m].
    peak_servo_error_during_motion : float
        max |e| over the move's samples [m].
    peak_open_loop_error_during_motion : float or None
        max |r - P f| over the move's samples [m] (eq. 4); None when not simulated.
    rms_servo_error : float
        sqrt(mean(e^2)) over the run [m].
    peak_force : float or None
        max |u| over the run [N]; None when not simulated.
    settling_time : float or None
        After the deceleration: from the move's end until |e| stays within the band to the
        end of the run [s] (footnote 1 of the paper). None: it does not settle within the
        run (or no move was given).
    settling_time_after_acceleration : float or None
        From the end of the acceleration until |e| stays within the band for the rest of the
        constant-velocity phase [s]. None: it does not settle before the deceleration (or
        the move has no constant-velocity phase of 4 samples or more, or none was given).
    settling_band : float
        The band [m] (default 10 nm).
    """

    peak_servo_error: float
    peak_servo_error_during_motion: float
    peak_open_loop_error_during_motion: float | None
    rms_servo_error: float
    peak_force: float | None
    settling_time: float | None = None
    settling_time_after_acceleration: float | None = None
    settling_band: float = SETTLING_BAND

    def as_dict(self) -> dict:
        """The fields as plain floats (lists for a batch), as the CLI's JSON prints them."""
        return {k: (None if v is None else np.asarray(v).tolist()) for k, v in self.__dict__.items()}


def _scalar(v):
    """A float for one run, an array (per case) for a batch."""
    return float(v) if np.ndim(v) == 0 else v


def _rows(x: np.ndarray):
    """The runs of a signal (N,) or (n_cases, N), each contiguous, as the core reads them."""
    return [np.ascontiguousarray(row, dtype=np.float64) for row in np.atleast_2d(x)]


def _per_run(x: np.ndarray, values: list):
    return values[0] if x.ndim == 1 else np.array(values)


def _peak(x, during=slice(None)):
    """max |x| over ``during`` (per run), the core's sf_peak_abs."""
    if x is None:
        return None
    part = x[..., during]
    if part.shape[-1] == 0:
        raise InputError("the peak of no samples: the window is empty")
    return _scalar(_per_run(part, [_core.peak_abs(row) for row in _rows(part)]))


@dataclass(frozen=True, eq=False)
class SimulationResult:
    """Signals of a closed-loop run; time on the last axis (shape (N,) or (n_cases, N)).

    Attributes
    ----------
    reference, feedforward : ndarray
        r [m] and f [N] as given.
    error : ndarray or None
        True servo error r - y [m].
    measured_error : ndarray or None
        r - m[k - delay], what the controller saw [m] (the same array as ``error`` when there
        are no sensor effects).
    control : ndarray or None
        Plant input u [N] (after saturation).
    output : ndarray or None
        Plant output y [m].
    open_loop_error : ndarray or None
        r - P f [m]: what the feedforward alone leaves (eq. 4).
    ts : float
        Sample time [s].
    time : ndarray
        Sample instants k ts [s] (made when first asked for).
    """

    reference: np.ndarray
    feedforward: np.ndarray
    error: np.ndarray | None
    measured_error: np.ndarray | None
    control: np.ndarray | None
    output: np.ndarray | None
    open_loop_error: np.ndarray | None
    ts: float

    @cached_property
    def time(self) -> np.ndarray:
        return np.arange(self.reference.shape[-1]) * self.ts

    def peak_error(self) -> float | np.ndarray:
        """max |e| over the run [m] (per case for a batch)."""
        return _peak(self.error)

    def peak_open_loop_error(self) -> float | np.ndarray:
        """max |r - P f| over the run [m] (per case for a batch)."""
        return _peak(self.open_loop_error)

    def aligned_errors(self, advance: int = 0) -> tuple:
        """(servo error, open-loop error) against the reference advanced by ``advance``
        samples [m]: r[k + advance] - y[k]. With a measurement delay d the loop's reference
        is delayed by d to match the delayed measurement (``feedforward_signals`` does so),
        so the plant's true tracking error is the one with ``advance = d``; 0 gives
        ``error`` and ``open_loop_error`` themselves. The last ``advance`` samples hold the
        final reference.

        Parameters
        ----------
        advance : int
            Samples, 0 <= advance < N.
        """
        n = self.reference.shape[-1]
        advance = check_int("advance", advance, lo=0, hi=n - 1, unit="samples")
        if advance == 0:
            return self.error, self.open_loop_error
        def advanced(x):          # design.h: sf_advance_errors, run by run
            if x is None:
                return None
            out = np.array(np.atleast_2d(x), dtype=np.float64, order="C")
            for r, row in zip(np.broadcast_to(np.atleast_2d(self.reference), out.shape), out):
                _core.advance_errors(np.ascontiguousarray(r, dtype=np.float64), advance, row)
            return out.reshape(x.shape)

        return advanced(self.error), advanced(self.open_loop_error)

    def summary(self, move: slice | None = None, *, cruise: slice | None = None,
                band: float = SETTLING_BAND, advance: int = 0) -> Summary:
        """Peak and RMS errors, the peak force, the motion-only peaks over ``move`` and the
        settling times (after the deceleration and, given ``cruise``, after the acceleration).

        Parameters
        ----------
        move : slice, optional
            The samples of the motion (``FeedforwardSignals.move``); default the whole run
            (and then no settling time).
        cruise : slice, optional
            The constant-velocity samples (``FeedforwardSignals.cruise``), for the settling
            after the acceleration.
        band : float
            Settling band [m], > 0.
        advance : int
            The measurement delay [samples]: errors against the reference advanced by it
            (:meth:`aligned_errors`), the plant's true tracking error.
        """
        if self.error is None:
            raise InputError("summary needs the servo error: simulate with 'error' in signals")
        band = check_real("band", band, lo=0, lo_open=True, unit="m")
        error, open_loop = self.aligned_errors(advance)
        during = slice(None) if move is None else move
        rows = np.atleast_2d(error)
        n = rows.shape[-1]

        def settling(window):   # a window of fewer than 4 samples has nothing to settle in
            if window is None or not (0 <= window.start and window.start + 4 <= window.stop <= n):
                return None
            t = [settling_time(row, self.ts, window.start, window.stop, band=band) for row in rows]
            return t[0] if error.ndim == 1 else t

        return Summary(
            peak_servo_error=_peak(error),
            peak_servo_error_during_motion=_peak(error, during),
            peak_open_loop_error_during_motion=_peak(open_loop, during),
            rms_servo_error=_scalar(_rms(error)),
            peak_force=_peak(self.control),
            settling_time=None if move is None else settling(slice(move.stop, n)),
            settling_time_after_acceleration=settling(cruise),
            settling_band=band,
        )

    def plot(self, ax=None, *, scale: float = 1e9, unit: str = "nm", time_origin: float = 0.0):
        """Servo error and open-loop error against time; returns the matplotlib axes.

        Parameters
        ----------
        ax : matplotlib Axes, optional
            Where to draw (a new figure when omitted).
        scale : float
            Factor from metres to the plotted unit.
        unit : str
            The plotted unit's name.
        time_origin : float
            The instant drawn as t = 0 [s] (say the start of the move: its pre samples' time).
        """
        import matplotlib.pyplot as plt

        if ax is None:
            _, ax = plt.subplots(figsize=(8, 4))
        for name, style, label in (("open_loop_error", "--", "open-loop error r - P f"),
                                   ("error", "-", "servo error e = r - y")):
            sig = getattr(self, name)
            if sig is None:
                continue
            for i, row in enumerate(np.atleast_2d(sig)):
                ax.plot(self.time - time_origin, row * scale, style, lw=0.8 if style == "--" else 1.2,
                        label=label if i == 0 else None)
        ax.set_xlabel("time [s]")
        ax.set_ylabel(f"error [{unit}]")
        ax.grid(True, alpha=0.3)
        ax.legend(loc="best")
        return ax


# -- checks ----------------------------------------------------------------------------

def _as_controller(controller, ts) -> Controller:
    if isinstance(controller, Controller):
        if ts is not None:
            _same_ts("controller", controller.ts, ts)
        return controller
    return Controller.from_control(controller, ts)


def _ts_of(plant, controller, ts):
    if ts is not None:
        return check_real("ts", ts, lo=0, lo_open=True, unit="s")
    if isinstance(controller, Controller):
        return controller.ts
    if isinstance(plant, DiscretePlant):
        return plant.ts
    dt = getattr(controller, "dt", None)
    if dt not in (None, True, 0):
        return float(dt)
    raise InputError("ts is needed (neither the plant nor the controller is discrete) [s]")


def _options(delay, noise_std, quantization, force_limit):
    if delay == 0 and noise_std == 0 and quantization is None and force_limit is None \
            and type(delay) is int and not isinstance(noise_std, bool):
        return 0, 0.0, 0.0, float("inf")
    delay = check_int("delay", delay, lo=0, hi=_core.MAX_DELAY, unit="samples")
    noise_std = check_real("noise_std", noise_std, lo=0, unit="m")
    quantum = check_real("quantization", 0.0 if quantization is None else quantization, lo=0, unit="m")
    lim = float("inf") if force_limit is None else check_real("force_limit", force_limit, lo=0, lo_open=True, unit="N")
    return delay, noise_std, quantum, lim


def _signal_names(signals) -> tuple:
    if signals is SIGNALS:
        return SIGNALS
    if isinstance(signals, str):
        names = (signals,)
    elif isinstance(signals, (list, tuple)):
        names = tuple(signals)
    else:
        raise InputError(f"signals = {show(signals)} is not a sequence of names (of {', '.join(SIGNALS)})")
    for name in names:
        if name not in SIGNALS:
            raise InputError(f"signals contains {name!r}; allowed: {', '.join(SIGNALS)}")
    if not names:
        raise InputError(f"signals is empty; name at least one of {', '.join(SIGNALS)}")
    return names


def _no_aliases(out, inputs):
    """Refuse caller's arrays that share memory with each other or with an input: the core
    would write two signals into one place (the last written wins, and the result would
    show it under both names) or overwrite the reference or force it reads."""
    given = [(f"out[{name!r}]", a) for name, a in out.items() if isinstance(a, np.ndarray)]
    for i, (label, a) in enumerate(given):
        for other, b in given[:i]:
            if np.shares_memory(a, b):
                raise InputError(f"{other} and {label} share memory (the same array, or overlapping views): "
                                 "each signal needs an array of its own")
        for other, b in (inputs or {}).items():
            if np.shares_memory(a, b):
                raise InputError(f"{label} shares memory with {other}: the run would overwrite its own input; "
                                 "give it an array of its own")


def _outputs(names, out, shape, inputs=None):
    """One array per wanted signal: the caller's (checked) or a new one; None for the rest.
    ``inputs`` (name: array) are what the run reads, which no output may overlap."""
    out = {} if out is None else out
    if not isinstance(out, dict):
        raise InputError(f"out = {show(out)} is not a dict of arrays by signal name")
    for name in out:
        if name not in names:
            raise InputError(f"out has an array for {name!r}, which is not among signals {names}")
    arrays = {}
    for name in SIGNALS:
        if name not in names:
            arrays[name] = None
            continue
        a = out.get(name)
        if a is None:
            arrays[name] = np.empty(shape)
            continue
        if not (isinstance(a, np.ndarray) and a.dtype == np.float64 and a.shape == shape
                and a.flags.c_contiguous and a.flags.writeable):
            raise InputError(f"out[{name!r}] must be a writeable C-contiguous float64 array of shape {shape}")
        arrays[name] = a
    _no_aliases({name: a for name, a in out.items() if a is not None}, inputs)   # checked arrays: quick
    return arrays


def _signals2d(name, value, n_cases, n, unit):
    a = as_real_array(name, value, unit)
    if a.ndim == 1:
        a = np.broadcast_to(a, (n_cases, a.shape[0]))
    if a.ndim != 2 or a.shape != (n_cases, n):
        raise InputError(f"{name} has shape {a.shape}; expected ({n_cases}, {n}) (cases, samples)")
    a = np.ascontiguousarray(a)
    check_finite(name, a, unit)
    return a


# -- the run ---------------------------------------------------------------------------

def _rms(e: np.ndarray):
    """sqrt(mean(e^2)) along the last axis (per run), the core's sf_rms: scaled by the peak
    where e^2 would overflow, so that no finite e gives inf."""
    return _per_run(e, [_core.rms(row) for row in _rows(e)])


def _seed(seed) -> int:
    """The core generator's seed: a whole number 0 .. 2^64 - 1, or None for a fresh one."""
    if seed is None:
        import secrets

        return secrets.randbits(64)
    if isinstance(seed, bool) or not isinstance(seed, (int, np.integer)) or not 0 <= int(seed) < 2 ** 64:
        raise InputError(f"seed = {show(seed)} is not a seed (a whole number 0 .. 2^64 - 1, or None)")
    return int(seed)


def _finite_run(arrays, r, f) -> None:
    """Raise if a signal of the run overflowed (inf or NaN from finite inputs): a loop that is
    unstable, or a reference or force so large that the loop's sums overflow. Results are
    finite numbers or an error, never infinities in a summary."""
    for name, a in arrays.items():
        # one pass without a temporary (checks.check_finite's test): the sum is finite only
        # if every term is, or it overflowed; only then is the array searched
        with np.errstate(over="ignore", invalid="ignore"):
            if a is None or math.isfinite(np.add.reduce(a, axis=None)):
                continue
        if not np.isfinite(a).all():
            k = int(np.flatnonzero(~np.isfinite(a.reshape(-1)))[0]) % a.shape[-1]
            raise InputError(f"the simulation overflows: {name} is not finite from sample {k} on (an unstable loop, "
                             f"or inputs too large: peak |reference| {show(float(np.max(np.abs(r))))} m, peak "
                             f"|feedforward| {show(float(np.max(np.abs(f))))} N)")


@dataclass(frozen=True)
class Friction:
    """A machine's friction, a force against its own velocity v at the plant input:

    ``F = sgn(v) (coulomb + (stribeck - coulomb) exp(-(v / stribeck_velocity)^2)) + viscous v``

    while it slides (the core's sf_friction: v the plant's velocity at each sample, F held
    over the sample with the actuator's force). It sticks as real friction does: where the
    force on the plant would not take it past rest within the sample (below the breakaway
    level, ``stribeck`` or else ``coulomb``), the friction stops it exactly at the next
    sample, instead of reversing its velocity every sample as a sampled sgn(v) would (a limit
    cycle of some 10 nm on the reference axis, driven by sensor noise alone). The simulated
    machine feels it; the feedforward's ``velocity`` and ``coulomb`` terms compensate it.

    Parameters
    ----------
    coulomb : float
        Coulomb level [N], >= 0.
    viscous : float
        Viscous coefficient [N s/m], >= 0.
    stribeck : float
        Breakaway level at v -> 0 [N], >= 0 (0: no Stribeck effect).
    stribeck_velocity : float, optional
        Stribeck velocity [m/s], > 0; needed with ``stribeck``.
    """

    coulomb: float = 0.0
    viscous: float = 0.0
    stribeck: float = 0.0
    stribeck_velocity: float | None = None

    def __post_init__(self):
        for name, unit in (("coulomb", "N"), ("viscous", "N s/m"), ("stribeck", "N")):
            object.__setattr__(self, name, check_real(name, getattr(self, name), lo=0, unit=unit))
        if self.stribeck > 0:
            if self.stribeck_velocity is None:
                raise InputError("stribeck_velocity is needed with stribeck > 0 [m/s]")
        if self.stribeck_velocity is not None:
            object.__setattr__(self, "stribeck_velocity", check_real("stribeck_velocity", self.stribeck_velocity,
                                                                     lo=0, lo_open=True, unit="m/s"))

    def force(self, v) -> np.ndarray:
        """F [N] at velocities v while the machine slides, as the core computes it (in numpy: for
        plots and checks; at rest the core's friction holds the machine with the force needed).

        Parameters
        ----------
        v : array_like
            Velocities [m/s].
        """
        v = np.asarray(v, dtype=float)
        level = np.full(v.shape, self.coulomb)
        if self.stribeck > 0:
            level = level + (self.stribeck - self.coulomb) * np.exp(-(v / self.stribeck_velocity) ** 2)
        return np.sign(v) * level + self.viscous * v

    def core(self) -> tuple:
        """The core's four numbers (coulomb, viscous, stribeck, stribeck_velocity)."""
        return (self.coulomb, self.viscous, self.stribeck, self.stribeck_velocity or 0.0)


def _friction_of(friction, blocks) -> tuple:
    if friction is None:
        return (0.0, 0.0, 0.0, 0.0)
    if not isinstance(friction, Friction):
        raise InputError(f"friction = {show(friction)} is not a snapff.Friction")
    if not np.all((blocks[..., 6] == 1) & (blocks[..., 7] == 0)):
        raise InputError("friction needs the plant's velocity: a ModalPlant (whose blocks' states are position "
                         "and velocity), not a plant decoupled from an LTI")
    return friction.core()


def _run(blocks, sos, r, f, options, seed, names, out, inputs=("reference", "feedforward"), friction=None):
    """Call the core: blocks (L, nb, 8), sos (L, ns, 5), r and f (L, N) (named ``inputs``)."""
    delay, noise_std, quantum, lim = options
    if blocks.shape[1] > _core.PLANT_MAX_BLOCKS:
        raise InputError(f"plant has {blocks.shape[1]} blocks; the core holds at most {_core.PLANT_MAX_BLOCKS} "
                         "(rigid body + modes, or pairs of real poles)")
    if sos.shape[1] > _core.SOS_MAX_SECTIONS:
        raise InputError(f"controller has {sos.shape[1]} sections; the core holds at most {_core.SOS_MAX_SECTIONS}")
    check_memory("the simulation's signals", r.size, arrays=len(names) + (noise_std > 0) - len(out or {}))
    noise = None
    if noise_std > 0:
        noise = np.empty(r.shape)
        _core.noise_fill(_seed(seed), noise_std, noise.reshape(-1))   # the page's generator too
    # without sensor effects the measured error is the true error, bit for bit: not computed twice
    ideal = delay == 0 and noise is None and quantum == 0
    share = ideal and "error" in names and "measured_error" in names and "measured_error" not in (out or {})
    arrays = _outputs(tuple(n for n in names if n != "measured_error") if share else names, out, r.shape,
                      dict(zip(inputs, (r, f))))
    _core.loop_run(blocks, sos, r, f, noise, delay, quantum, lim, *(arrays[k] for k in SIGNALS),
                   friction=_friction_of(friction, blocks))
    _finite_run(arrays, r, f)
    if share:
        arrays["measured_error"] = arrays["error"]
    return arrays


def simulate(plant, controller, reference, feedforward=None, *, ts: float | None = None, delay: int = 0,
             noise_std: float = 0.0, seed=None, quantization: float | None = None,
             force_limit: float | None = None, signals=SIGNALS, out: dict | None = None,
             friction: Friction | None = None) -> SimulationResult:
    """Simulate the closed loop of Fig. 1 for a sampled reference and feedforward.

    Parameters
    ----------
    plant : ModalPlant, DiscretePlant or LTI
        Force [N] to position [m]; continuous plants are discretised exactly (ZOH) at ``ts``
        (a ModalPlant once per sample time: it keeps its discretisation).
    controller : Controller or discrete LTI
        Feedback C(z), error [m] to force [N].
    reference : array_like, shape (N,)
        Position reference r[k] [m].
    feedforward : array_like, shape (N,), optional
        Feedforward force f[k] [N] (zero when omitted).
    ts : float, optional
        Sample time [s]; defaults to the controller's.
    delay : int
        Measurement delay [samples], 0 .. 62 (``snapff._core.MAX_DELAY``).
    noise_std : float
        Standard deviation of white sensor noise [m] (0 = none), drawn from ``seed``.
    seed : int, optional
        Seed of the noise, 0 .. 2^64 - 1, for a repeatable run (the core's generator,
        snapff/noise.h: the page draws the same samples from the same seed); None: a fresh one.
    quantization : float, optional
        Encoder resolution [m]; the measurement is rounded to whole quanta.
    force_limit : float, optional
        Actuator saturation |u| <= force_limit [N].
    signals : sequence of str
        The signals to compute (of :data:`SIGNALS`); the others are None in the result.
        Leaving out "open_loop_error" skips the open-loop plant altogether.
    out : dict, optional
        Arrays to write signals into, by name (float64, C-contiguous, shape (N,)); the
        result holds these very arrays.
    friction : Friction, optional
        The machine's friction at the plant input (a ModalPlant's); ``control`` stays the
        actuator's force.

    Returns
    -------
    SimulationResult
    """
    ts = _ts_of(plant, controller, ts)
    ctrl = _as_controller(controller, ts)
    dplant = as_discrete(plant, ctrl.ts)
    names = _signal_names(signals)
    r = check_signal("reference", reference, unit="m")
    f = np.zeros_like(r) if feedforward is None else check_signal("feedforward", feedforward, length=r.size, unit="N")
    options = _options(delay, noise_std, quantization, force_limit)
    given = {} if out is None else dict(out)
    rows = {k: v[None, :] if isinstance(v, np.ndarray) and v.ndim == 1 else v for k, v in given.items()}
    arrays = _run(dplant.blocks[None], ctrl._core_sos[None], r[None], f[None], options, seed, names, rows,
                  friction=friction)
    sig = [given[k] if k in given else None if arrays[k] is None else arrays[k][0] for k in SIGNALS]
    if arrays["measured_error"] is not None and arrays["measured_error"] is arrays["error"]:
        sig[1] = sig[0]  # the same array as the error (no sensor effects)
    return SimulationResult(r, f, *sig, ctrl.ts)


def simulate_batch(plant, controller, references, feedforwards=None, *, ts: float | None = None,
                   delay: int = 0, noise_std: float = 0.0, seed=None, quantization: float | None = None,
                   force_limit: float | None = None, signals=SIGNALS, out: dict | None = None,
                   friction: Friction | None = None) -> SimulationResult:
    """Many closed-loop runs in one call, vectorised across runs in the C core.

    The number of cases is the largest of: rows of references, rows of feedforwards, plant
    variants, controller variants; each of these must be 1 or that number. Every case is
    bit-identical to :func:`simulate` of it alone (without noise; with noise, case i gets
    row i of one seeded (n_cases, N) draw).

    Parameters
    ----------
    plant : plant or sequence of plants
        As in :func:`simulate`; a list or tuple gives one variant per case.
    controller : Controller or sequence of Controller
        As in :func:`simulate`; a list or tuple gives one variant per case.
    references : array_like, shape (n_cases, N) or (N,)
        Position references [m]; a 1-D array is used for every case.
    feedforwards : array_like, shape (n_cases, N) or (N,), optional
        Feedforward forces [N] (zero when omitted).
    ts, delay, noise_std, seed, quantization, force_limit
        As in :func:`simulate`, the same for every case.
    signals : sequence of str
        The signals to compute (of :data:`SIGNALS`); a tuning sweep that needs only the servo
        error passes ``("error",)``, which also skips the open-loop plant.
    out : dict, optional
        Arrays to write signals into, by name (float64, C-contiguous, shape (n_cases, N)).
    friction : Friction, optional
        The machines' friction (each case's, a ModalPlant's), as :func:`simulate`.

    Returns
    -------
    SimulationResult
        With arrays of shape (n_cases, N).
    """
    names = _signal_names(signals)
    plants = list(plant) if isinstance(plant, (list, tuple)) else [plant]
    ctrls_in = list(controller) if isinstance(controller, (list, tuple)) else [controller]
    if not plants or not ctrls_in:
        raise InputError("plant and controller sequences must not be empty")
    ts = _ts_of(plants[0], ctrls_in[0], ts)
    ctrls = [_as_controller(c, ts) for c in ctrls_in]
    dplants = [as_discrete(p, ts) for p in plants]
    r_in = as_real_array("references", references, "m")
    f_in = None if feedforwards is None else as_real_array("feedforwards", feedforwards, "N")
    n = r_in.shape[-1] if r_in.ndim else 0
    rows = [r_in.shape[0] if r_in.ndim == 2 else 1, len(dplants), len(ctrls)]
    if f_in is not None and f_in.ndim == 2:
        rows.append(f_in.shape[0])
    n_cases = max(rows)
    for what, k in zip(("references", "plant", "controller", "feedforwards"), rows):
        if k not in (1, n_cases):
            raise InputError(f"{what} has {k} cases; expected 1 or {n_cases}")
    if n < 1:
        raise InputError("references must have at least one sample")
    check_memory("the batch's references and feedforwards", n_cases * n, arrays=2)
    r = _signals2d("references", r_in, n_cases, n, "m")
    f = np.zeros((n_cases, n)) if f_in is None else _signals2d("feedforwards", f_in, n_cases, n, "N")
    options = _options(delay, noise_std, quantization, force_limit)
    nb = max(p.blocks.shape[0] for p in dplants)
    ns = max(c.sos.shape[0] for c in ctrls)
    blocks = np.zeros((n_cases, nb, 8))        # zero blocks add nothing
    sos = np.zeros((n_cases, ns, 5))
    sos[:, :, 0] = 1.0                         # pass-through sections
    for i in range(n_cases):
        pb = dplants[i % len(dplants)].blocks
        cs = ctrls[i % len(ctrls)]._core_sos
        blocks[i, :pb.shape[0]] = pb
        sos[i, :cs.shape[0]] = cs
    arrays = _run(blocks, sos, r, f, options, seed, names, out, ("references", "feedforwards"), friction=friction)
    return SimulationResult(r, f, *(arrays[k] for k in SIGNALS), ts)
