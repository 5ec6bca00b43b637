"""Closed-loop simulation of the 2DOF loop of the paper's Fig. 1 (per-sample loop in C).

Per sample k: y[k] plant output; m[k] = Q(y[k] + n[k]) measured (seeded noise, encoder
quantum); the controller sees e_m[k] = r[k] - m[k - delay]; u[k] = sat(C e_m + f[k]) is
held over the sample (ZOH). Reported: the true servo error e = r - y, the measured error,
u, y, and the open-loop error r - P f of the feedforward alone.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from . import _core
from .errors import InputError, check_int, check_real, check_signal
from .feedback import Controller
from .plant import DiscretePlant, as_discrete

__all__ = ["simulate", "simulate_batch", "SimulationResult", "zoh_position"]


@dataclass(frozen=True, eq=False)
class SimulationResult:
    """Signals of a closed-loop run; time on the last axis (shape (N,) or (n_cases, N)).

    Attributes
    ----------
    time : ndarray
        Sample instants k ts [s].
    reference, feedforward : ndarray
        r [m] and f [N] as given.
    error : ndarray
        True servo error r - y [m].
    measured_error : ndarray
        r - m[k - delay], what the controller saw [m] (equals ``error`` without sensor effects).
    control : ndarray
        Plant input u [N] (after saturation).
    output : ndarray
        Plant output y [m].
    open_loop_error : ndarray
        r - P f [m]: what the feedforward alone leaves (eq. 4).
    ts : float
        Sample time [s].
    """

    time: np.ndarray
    reference: np.ndarray
    feedforward: np.ndarray
    error: np.ndarray
    measured_error: np.ndarray
    control: np.ndarray
    output: np.ndarray
    open_loop_error: np.ndarray
    ts: float

    def peak_error(self) -> float | np.ndarray:
        """max |e| over the run [m] (per case for a batch)."""
        return np.max(np.abs(self.error), axis=-1)

    def peak_open_loop_error(self) -> float | np.ndarray:
        """max |r - P f| over the run [m] (per case for a batch)."""
        return np.max(np.abs(self.open_loop_error), axis=-1)

    def plot(self, ax=None, *, scale: float = 1e9, unit: str = "nm"):
        """Servo error and open-loop error against time; returns the matplotlib axes."""
        import matplotlib.pyplot as plt

        if ax is None:
            _, ax = plt.subplots(figsize=(8, 4))
        e = np.atleast_2d(self.error)
        eo = np.atleast_2d(self.open_loop_error)
        for i in range(e.shape[0]):
            ax.plot(self.time, eo[i] * scale, "--", lw=0.8, label="open-loop error r - P f" if i == 0 else None)
            ax.plot(self.time, e[i] * scale, lw=1.2, label="servo error e = r - y" if i == 0 else None)
        ax.set_xlabel("time [s]")
        ax.set_ylabel(f"error [{unit}]")
        ax.grid(True, alpha=0.3)
        ax.legend(loc="best")
        return ax


def zoh_position(acceleration, ts: float) -> np.ndarray:
    """Position [m] from sampled acceleration [m/s^2] through the ZOH double integrator.

    ``I(z) = ts^2 (z + 1) / (2 (z - 1)^2)``, the paper's block I: exactly how a rigid body
    moves under a force m a[k] held over each sample, so it is the position reference that
    is consistent with acceleration feedforward. Starts at rest at 0.
    """
    ts = check_real("ts", ts, lo=0, lo_open=True, unit="s")
    a = check_signal("acceleration", acceleration, unit="m/s^2")
    block = np.array([[1.0, ts, 0.0, 1.0, ts * ts / 2, ts, 1.0, 0.0]])
    r = np.empty_like(a)
    _core.plant_process(block, a, r)
    return r


def _as_controller(controller, ts) -> Controller:
    if isinstance(controller, Controller):
        if ts is not None and not np.isclose(controller.ts, ts, rtol=1e-12, atol=0):
            raise InputError(f"controller sample time {controller.ts!r} s differs from ts = {ts!r} s")
        return controller
    return Controller.from_control(controller, ts)


def _ts_of(plant, controller):
    if isinstance(controller, Controller):
        return controller.ts
    if isinstance(plant, DiscretePlant):
        return plant.ts
    dt = getattr(controller, "dt", None)
    if dt not in (None, True, 0):
        return float(dt)
    return None


def _options(delay, noise_std, quantization, force_limit):
    delay = check_int("delay", delay, lo=0, hi=_core.LOOP_MAX_DELAY, unit="samples")
    noise_std = check_real("noise_std", noise_std, lo=0, unit="m")
    quantum = check_real("quantization", 0.0 if quantization is None else quantization, lo=0, unit="m")
    lim = float("inf") if force_limit is None else check_real("force_limit", force_limit, lo=0, lo_open=True, unit="N")
    return delay, noise_std, quantum, lim


def _signals2d(name, value, n_cases, n, unit):
    try:
        a = np.ascontiguousarray(value, dtype=np.float64)
    except (TypeError, ValueError):
        raise InputError(f"{name} must be an array of numbers") from None
    if a.ndim == 1:
        a = np.broadcast_to(a, (n_cases, a.shape[0]))
    if a.ndim != 2 or a.shape != (n_cases, n):
        raise InputError(f"{name} has shape {a.shape}; expected ({n_cases}, {n}) (cases, samples)")
    if not np.all(np.isfinite(a)):
        i = np.argwhere(~np.isfinite(a))[0]
        raise InputError(f"{name}[{i[0]}, {i[1]}] = {a[tuple(i)]!r} is not finite [{unit}]")
    return np.ascontiguousarray(a)


SIGNALS = ("error", "measured_error", "control", "output", "open_loop_error")


def _run(plants, controllers, r, f, delay, noise_std, quantum, lim, seed, ts, signals=SIGNALS):
    lanes, n = r.shape
    nb = max(p.blocks.shape[0] for p in plants)
    ns = max(c.sos.shape[0] for c in controllers)
    if nb > _core.PLANT_MAX_BLOCKS:
        raise InputError(f"plant has {nb} blocks; the core holds at most {_core.PLANT_MAX_BLOCKS} "
                         "(rigid body + modes, or pairs of real poles)")
    if ns > _core.SOS_MAX_SECTIONS:
        raise InputError(f"controller has {ns} sections; the core holds at most {_core.SOS_MAX_SECTIONS}")
    blocks = np.zeros((lanes, nb, 8))
    sos = np.zeros((lanes, ns, 5))
    sos[:, :, 0] = 1.0  # pass-through padding sections
    for i in range(lanes):
        pb = plants[i % len(plants)].blocks
        cs = controllers[i % len(controllers)].sos
        blocks[i, :pb.shape[0]] = pb
        sos[i, :cs.shape[0]] = cs[:, [0, 1, 2, 4, 5]]
    noise = None
    if noise_std > 0:
        noise = noise_std * np.random.default_rng(seed).standard_normal((lanes, n))
    out = {name: np.empty((lanes, n)) if name in signals else None for name in SIGNALS}
    # without sensor effects the measured error is the true error, bit for bit: not stored twice
    ideal = delay == 0 and noise is None and quantum == 0
    if ideal and out["error"] is not None and out["measured_error"] is not None:
        _core.loop_run(blocks, sos, r, f, noise, delay, quantum, lim, out["error"], None, out["control"],
                       out["output"], out["open_loop_error"])
        out["measured_error"] = out["error"]
    else:
        _core.loop_run(blocks, sos, r, f, noise, delay, quantum, lim, *(out[k] for k in SIGNALS))
    time = np.arange(n) * ts
    return (time, *(out[k] for k in SIGNALS))


def simulate(plant, controller, reference, feedforward=None, *, ts: float | None = None, delay: int = 0,
             noise_std: float = 0.0, seed=None, quantization: float | None = None,
             force_limit: float | None = None) -> SimulationResult:
    """Simulate the closed loop of Fig. 1 for a sampled reference and feedforward.

    Parameters
    ----------
    plant : ModalPlant, DiscretePlant or LTI
        Force [N] to position [m]; continuous plants are discretised exactly (ZOH) at ``ts``.
    controller : Controller or discrete LTI
        Feedback C(z), error [m] to force [N].
    reference : array_like, shape (N,)
        Position reference r[k] [m].
    feedforward : array_like, shape (N,), optional
        Feedforward force f[k] [N] (zero when omitted).
    ts : float, optional
        Sample time [s]; defaults to the controller's.
    delay : int
        Measurement delay [samples], 0 .. 63.
    noise_std : float
        Standard deviation of white sensor noise [m] (0 = none), drawn from ``seed``.
    seed : int or numpy Generator seed, optional
        Seed of the noise, for a repeatable run.
    quantization : float, optional
        Encoder resolution [m]; the measurement is rounded to whole quanta.
    force_limit : float, optional
        Actuator saturation |u| <= force_limit [N].

    Returns
    -------
    SimulationResult
    """
    ts = _ts_of(plant, controller) if ts is None else check_real("ts", ts, lo=0, lo_open=True, unit="s")
    if ts is None:
        raise InputError("ts is needed (neither the plant nor the controller is discrete) [s]")
    ctrl = _as_controller(controller, ts)
    dplant = as_discrete(plant, ctrl.ts)
    r = check_signal("reference", reference, unit="m")
    f = np.zeros_like(r) if feedforward is None else check_signal("feedforward", feedforward, length=r.size, unit="N")
    opts = _options(delay, noise_std, quantization, force_limit)
    time, e, em, u, y, eo = _run([dplant], [ctrl], r[None, :], f[None, :], *opts, seed, ctrl.ts)
    return SimulationResult(time, r, f, e[0], em[0], u[0], y[0], eo[0], ctrl.ts)


def simulate_batch(plant, controller, references, feedforwards=None, *, ts: float | None = None,
                   delay: int = 0, noise_std: float = 0.0, seed=None, quantization: float | None = None,
                   force_limit: float | None = None, signals=SIGNALS) -> SimulationResult:
    """Many closed-loop runs in one call, vectorised across runs in the C core.

    ``plant`` and ``controller`` are each one object or a sequence of variants; references
    and feedforwards are (n_cases, N) arrays (a 1-D array is used for every case). The
    number of cases is the largest of: rows of references, rows of feedforwards, plant
    variants, controller variants; each of these must be 1 or that number. Every case is
    bit-identical to :func:`simulate` of it alone (without noise; with noise, case i gets
    row i of one seeded (n_cases, N) draw).

    ``signals`` names the outputs to compute (any of "error", "measured_error", "control",
    "output", "open_loop_error"); the others are None in the result. Leaving out
    "open_loop_error" skips the open-loop plant altogether, which a tuning sweep that only
    needs the servo error can use.

    Returns
    -------
    SimulationResult
        With arrays of shape (n_cases, N).
    """
    signals = tuple(signals)
    for name in signals:
        if name not in SIGNALS:
            raise InputError(f"signals contains {name!r}; allowed: {', '.join(SIGNALS)}")
    plants = list(plant) if isinstance(plant, (list, tuple)) else [plant]
    ctrls_in = list(controller) if isinstance(controller, (list, tuple)) else [controller]
    if not plants or not ctrls_in:
        raise InputError("plant and controller sequences must not be empty")
    if ts is None:
        ts = _ts_of(plants[0], ctrls_in[0])
        if ts is None:
            raise InputError("ts is needed (neither the plant nor the controller is discrete) [s]")
    ts = check_real("ts", ts, lo=0, lo_open=True, unit="s")
    ctrls = [_as_controller(c, ts) for c in ctrls_in]
    dplants = [as_discrete(p, ts) for p in plants]
    r_in = np.asarray(references, dtype=np.float64)
    f_in = None if feedforwards is None else np.asarray(feedforwards, dtype=np.float64)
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
    r = _signals2d("references", r_in, n_cases, n, "m")
    f = np.zeros((n_cases, n)) if f_in is None else _signals2d("feedforwards", f_in, n_cases, n, "N")
    opts = _options(delay, noise_std, quantization, force_limit)
    time, e, em, u, y, eo = _run(dplants, ctrls, r, f, *opts, seed, ts, signals)
    return SimulationResult(time, r, f, e, em, u, y, eo, ts)
