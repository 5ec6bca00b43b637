"""Axis files (TOML): the plant, sample time, feedback, setpoint, feedforward and simulation.

Each section is a frozen dataclass that owns its defaults and checks its values, so that the
file, Python callers and the CLI agree on both. The loader is strict: an unknown key, a
missing one or a value out of range is a :class:`ConfigError` that names the file, the key
(with its section) and the allowed range. :meth:`AxisConfig.run` is the whole job: plan the
move, design the feedback, make the feedforward and simulate the loop.
"""

from __future__ import annotations

import dataclasses
import math
import warnings
import tomllib
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from . import _core, messages
from .analysis import SETTLING_BAND
from .checks import check_choice, check_int, check_real, show
from .errors import ConfigError, InputError, SnapffWarning
from .memory import check_memory
from .feedback import Controller, loop_margins, pd_lowpass
from .feedforward import (KINDS, SIGN_NOTE, SNAP_SOURCES, FeedforwardSignals, SnapFeedforward, feedforward_gains,
                          feedforward_signals, predicted_open_loop_error)
from .plant import ModalPlant, Mode
from .setpoint import Profile, SwitchedProfile, plan
from .simulate import Friction, SimulationResult, Summary, simulate

__all__ = ["AxisConfig", "FeedbackSpec", "SetpointSpec", "FeedforwardSpec", "SimulationSpec", "MachineSpec",
           "AxisRun", "load_axis", "reference_axis"]


#: The range of every real-valued key of an axis file (the arguments of check_real), by
#: "section.key": what load_axis checks, and what the page checks the same fields against.
RULES = {
    "ts": dict(lo=0, lo_open=True, unit="s"),
    "feedback.crossover_hz": dict(lo=0, lo_open=True, unit="Hz"),
    "feedback.lead_ratio": dict(lo=1, lo_open=True),
    "feedback.lowpass_hz": dict(lo=0, lo_open=True, unit="Hz"),
    "feedback.lowpass_damping": dict(lo=0, lo_open=True),
    "feedback.max_sensitivity_db": dict(lo=0, lo_open=True, unit="dB"),
    "feedback.integrator_hz": dict(lo=0, lo_open=True, unit="Hz"),
    "setpoint.distance": dict(nonzero=True, unit="m"),
    "setpoint.v_max": dict(lo=0, lo_open=True, unit="m/s"),
    "setpoint.a_max": dict(lo=0, lo_open=True, unit="m/s^2"),
    "setpoint.j_max": dict(lo=0, lo_open=True, unit="m/s^3"),
    "setpoint.d_max": dict(lo=0, lo_open=True, unit="m/s^4"),
    "feedforward.snap_gain": dict(unit="kg s^2"),
    "feedforward.mass": dict(lo=0, unit="kg"),
    "simulation.noise_std": dict(lo=0, unit="m"),
    "simulation.quantization": dict(lo=0, unit="m"),
    "simulation.force_limit": dict(lo=0, lo_open=True, unit="N", allow_inf=True),
    "feedforward.viscous": dict(unit="N s/m"),
    "feedforward.coulomb": dict(unit="N"),
    "feedforward.jerk_gain": dict(unit="kg s"),
    "feedforward.offset": dict(unit="N"),
    "feedforward.coulomb_velocity": dict(lo=0, unit="m/s"),
    "machine.coulomb": dict(lo=0, unit="N"),
    "machine.viscous": dict(lo=0, unit="N s/m"),
    "machine.stribeck": dict(lo=0, unit="N"),
    "machine.stribeck_velocity": dict(lo=0, lo_open=True, unit="m/s"),
    "machine.mass_scale": dict(lo=0, lo_open=True),
    "machine.freq_scale": dict(lo=0, lo_open=True),
    "machine.damping_scale": dict(lo=0, lo_open=True),
}


def _real(obj, name, section):
    """Check field ``name`` of a spec in place (frozen: through object.__setattr__), against
    its range in :data:`RULES`."""
    value = getattr(obj, name)
    if value is None:
        return
    label = f"{section}.{name}" if section else name
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise InputError(f"{label} = {value!r} is not a number")
    object.__setattr__(obj, name, check_real(label, value, **RULES[label]))


def _int(obj, name, section, **kw):
    value = getattr(obj, name)
    if value is not None:
        object.__setattr__(obj, name, check_int(f"{section}.{name}", value, **kw))


def _in_section(section, names, fn, *args, **kwargs):
    """Call fn; an InputError about one of ``names`` is re-raised naming its section's key."""
    try:
        return fn(*args, **kwargs)
    except InputError as exc:
        text = str(exc)
        if any(text.startswith(f"{name} = ") for name in names):
            raise type(exc)(f"{section}.{text}") from None
        raise


def _choice(obj, name, section, allowed):
    check_choice(f"{section}.{name}", getattr(obj, name), allowed)


@dataclass(frozen=True)
class FeedbackSpec:
    """[feedback]: the PD with lead and low-pass of :func:`snapff.pd_lowpass`.

    Parameters
    ----------
    crossover_hz : float
        0 dB crossover [Hz], > 0.
    lead_ratio : float
        Lead zero at crossover / ratio, pole at crossover * ratio (> 1).
    lowpass_hz : float, optional
        Low-pass corner [Hz] (default 5 x crossover).
    lowpass_damping : float
        Low-pass damping, > 0.
    max_sensitivity_db : float, optional
        Refuse a design whose sensitivity peak exceeds this [dB].
    integrator_hz : float, optional
        A PID: the integrator's corner [Hz], below the crossover (default none: the PD).
    """

    crossover_hz: float
    lead_ratio: float = 3.0
    lowpass_hz: float | None = None
    lowpass_damping: float = 0.5
    max_sensitivity_db: float | None = None
    integrator_hz: float | None = None

    def __post_init__(self):
        _real(self, "crossover_hz", "feedback")
        _real(self, "lead_ratio", "feedback")
        _real(self, "lowpass_hz", "feedback")
        _real(self, "lowpass_damping", "feedback")
        _real(self, "max_sensitivity_db", "feedback")
        _real(self, "integrator_hz", "feedback")
        if self.integrator_hz is not None and not self.integrator_hz < self.crossover_hz:
            raise InputError(f"feedback.integrator_hz = {self.integrator_hz!r} is out of range: must be below "
                             f"feedback.crossover_hz = {self.crossover_hz!r} [Hz]")

    def controller(self, plant, ts: float, delay: int = 0) -> Controller:
        """The designed controller for ``plant`` at sample time ``ts``.

        Parameters
        ----------
        plant : ModalPlant or LTI
            The axis.
        ts : float
            Sample time [s].
        delay : int
            Measurement delay [samples], included in the margins.
        """
        return _in_section("feedback", _keys(FeedbackSpec), pd_lowpass, plant, self.crossover_hz, ts,
                           lead_ratio=self.lead_ratio, lowpass_hz=self.lowpass_hz,
                           lowpass_damping=self.lowpass_damping, delay=delay,
                           max_sensitivity_db=self.max_sensitivity_db, integrator_hz=self.integrator_hz)


@dataclass(frozen=True)
class SetpointSpec:
    """[setpoint]: the point-to-point move of :func:`snapff.plan`, with rest around it.

    Parameters
    ----------
    distance : float
        Signed move [m], nonzero.
    v_max, a_max, j_max : float
        Bounds [m/s], [m/s^2], [m/s^3], > 0.
    d_max : float, optional
        Snap bound [m/s^4] (omitted: a 3rd-order profile).
    pre_samples, post_samples : int
        Rest before (>= 1, for the differences of Fig. 8) and after the move [samples].
    """

    distance: float
    v_max: float
    a_max: float
    j_max: float
    d_max: float | None = None
    pre_samples: int = 100
    post_samples: int = 1000

    def __post_init__(self):
        _real(self, "distance", "setpoint")
        for name in ("v_max", "a_max", "j_max", "d_max"):
            _real(self, name, "setpoint")
        _int(self, "pre_samples", "setpoint", lo=1, unit="samples")
        _int(self, "post_samples", "setpoint", lo=0, unit="samples")

    def profile(self, ts: float) -> Profile:
        """The planned move at sample time ``ts`` [s].

        Parameters
        ----------
        ts : float
            Sample time [s].
        """
        return _in_section("setpoint", _keys(SetpointSpec), plan, self.distance, self.v_max, self.a_max,
                           self.j_max, self.d_max, ts=ts)


@dataclass(frozen=True)
class FeedforwardSpec:
    """[feedforward]: which feedforward, and where its snap comes from.

    Parameters
    ----------
    kind : str
        One of ``snapff.feedforward.KINDS``.
    snap_source : str
        "difference" (Fig. 8's backward differences) or "exact" (the planner's snap).
    snap_gain : float, optional
        delta [kg s^2] to use instead of eq. 10's (e.g. a tuned or measured value).
    mass : float, optional
        m [kg] of the feedforward, instead of the plant's (e.g. a tuned or measured value), >= 0.
    viscous, coulomb : float
        Friction feedforward [N s/m], [N]: viscous v + coulomb sgn(v) at the reference
        velocity (the terms "velocity" and "coulomb"). These and the two below are terms of the
        Fig. 8 filter: the kinds acceleration and snap carry them, the others (none, trunc,
        zpetc, which ``snapff compare`` runs beside them) do not.
    jerk_gain : float
        c_j [kg s] of the jerk term c_j j.
    offset : float
        c_0 [N], a constant force (gravity on a vertical axis).
    coulomb_velocity : float
        Smoothing velocity of sgn(v) [m/s], >= 0 (0: the sign itself).
    """

    kind: str = "acceleration"
    snap_source: str = "difference"
    snap_gain: float | None = None
    mass: float | None = None
    viscous: float = 0.0
    coulomb: float = 0.0
    jerk_gain: float = 0.0
    offset: float = 0.0
    coulomb_velocity: float = 0.0

    def __post_init__(self):
        _choice(self, "kind", "feedforward", KINDS)
        _choice(self, "snap_source", "feedforward", SNAP_SOURCES)
        for name in ("snap_gain", "mass", "viscous", "coulomb", "jerk_gain", "offset", "coulomb_velocity"):
            _real(self, name, "feedforward")

    def gains(self, plant) -> dict:
        """The terms of this feedforward by name (snapff.feedforward.TERMS), with the plant's m
        and eq. 10's delta where [feedforward] does not give them (delta 0 for kind
        acceleration); {} for the kinds without them (none, trunc, zpetc)."""
        if self.kind not in ("acceleration", "snap"):
            return {}
        m, delta = feedforward_gains(plant, self.mass, self.snap_gain)
        return {"velocity": self.viscous, "coulomb": self.coulomb, "acceleration": m, "jerk": self.jerk_gain,
                "snap": delta if self.kind == "snap" else 0.0, "offset": self.offset}


@dataclass(frozen=True)
class SimulationSpec:
    """[simulation]: sensor and actuator effects of :func:`snapff.simulate`.

    Parameters
    ----------
    delay : int
        Measurement delay [samples].
    noise_std : float
        White sensor noise [m], >= 0.
    seed : int, optional
        Seed of the noise.
    quantization : float, optional
        Encoder resolution [m].
    force_limit : float, optional
        Actuator saturation [N] (inf: none).
    """

    delay: int = 0
    noise_std: float = 0.0
    seed: int | None = None
    quantization: float | None = None
    force_limit: float | None = None

    def __post_init__(self):
        _int(self, "delay", "simulation", lo=0, hi=_core.MAX_DELAY, unit="samples")
        _real(self, "noise_std", "simulation")
        _int(self, "seed", "simulation", lo=0)
        _real(self, "quantization", "simulation")
        _real(self, "force_limit", "simulation")

    def options(self) -> dict:
        """The keyword arguments of :func:`snapff.simulate`."""
        return dataclasses.asdict(self)


@dataclass(frozen=True)
class MachineSpec:
    """[machine]: the machine simulated, when it differs from the model of [plant].

    The feedback and the feedforward are designed on [plant] (the model); the loop is
    simulated on the model with its mass, every mode frequency and every damping scaled
    (:meth:`ModalPlant.scaled`): "what if the machine is 3 % heavier, its modes 15 % lower".
    The defaults, all 1, simulate the model itself.

    Parameters
    ----------
    mass_scale, freq_scale, damping_scale : float
        Factors on m, on each mode frequency and on each damping, > 0 (every scaled damping
        must stay below 1).
    coulomb, viscous, stribeck, stribeck_velocity : float
        The machine's friction (:class:`snapff.Friction`): [N], [N s/m], [N], [m/s]; none by
        default. The feedforward's [feedforward] viscous and coulomb compensate it.
    """

    mass_scale: float = 1.0
    freq_scale: float = 1.0
    damping_scale: float = 1.0
    coulomb: float = 0.0
    viscous: float = 0.0
    stribeck: float = 0.0
    stribeck_velocity: float | None = None

    def __post_init__(self):
        for name in ("mass_scale", "freq_scale", "damping_scale", "coulomb", "viscous", "stribeck",
                     "stribeck_velocity"):
            _real(self, name, "machine")
        if self.stribeck > 0 and self.stribeck_velocity is None:
            raise InputError("machine.stribeck needs machine.stribeck_velocity [m/s]")

    def friction(self):
        """The machine's :class:`snapff.Friction`, or None when it has none."""
        if not (self.coulomb or self.viscous or self.stribeck):
            return None
        return Friction(self.coulomb, self.viscous, self.stribeck, self.stribeck_velocity)

    def plant(self, model: ModalPlant) -> ModalPlant:
        """The machine of ``model``: the model itself when every factor is 1.

        Parameters
        ----------
        model : ModalPlant
            The model of [plant].
        """
        if self.mass_scale == 1 and self.freq_scale == 1 and self.damping_scale == 1:
            return model
        worst = max((m.damping for m in model.modes), default=0.0) * self.damping_scale
        if not worst < 1:
            raise InputError(messages.DAMPING_SCALE.format(name="machine.damping_scale", value=show(self.damping_scale),
                                                           worst=worst, unit=""))
        return model.scaled(self.mass_scale, self.freq_scale, self.damping_scale)


@dataclass(frozen=True, eq=False)
class AxisRun:
    """One simulated move of an axis file: what went in and what came out.

    Attributes
    ----------
    config : AxisConfig
    profile : Profile or SwitchedProfile
    controller : Controller
    signals : FeedforwardSignals
    result : SimulationResult
    """

    config: "AxisConfig"
    profile: "Profile | SwitchedProfile"
    controller: Controller
    signals: FeedforwardSignals
    result: SimulationResult

    def summary(self, band: float = SETTLING_BAND) -> Summary:
        """:meth:`SimulationResult.summary` over the move's samples, with its settling times.

        Parameters
        ----------
        band : float
            Settling band [m], > 0 (default 10 nm).
        """
        return self.result.summary(self.signals.move, cruise=self.signals.cruise, band=band,
                                   advance=self.config.simulation.delay)

    def switch_peaks(self) -> tuple[float, float]:
        """(before, after): the peak servo error during motion [m] before the switch of a
        retargeted or stopped move (:class:`SwitchedProfile`) and from the switch to the end
        of its motion, over :attr:`servo_error` (the windows of ``signals.move`` split at the
        switch's sample, shifted by the filter's lag as the move is)."""
        if not isinstance(self.profile, SwitchedProfile):
            raise InputError("switch_peaks needs a run of a switched move (AxisConfig.run(profile=...retarget(...)))")
        move = self.signals.move
        at = move.start + self.profile.switch
        error = self.servo_error
        return float(np.max(np.abs(error[move.start:at]))), float(np.max(np.abs(error[at:move.stop])))

    @property
    def servo_error(self) -> np.ndarray:
        """The plant's tracking error r[k + delay] - y[k] [m] (the loop's reference is delayed
        by the measurement delay to match the measurement)."""
        return self.result.aligned_errors(self.config.simulation.delay)[0]

    @property
    def open_loop_error(self) -> np.ndarray:
        """The open-loop error of the feedforward alone, aligned as :attr:`servo_error` [m]."""
        return self.result.aligned_errors(self.config.simulation.delay)[1]


#: Arrays of 8 bytes per sample of the move each job holds at its peak, with some margin:
#: measured with tracemalloc on a 1.6e5-sample move (simulate 28, compare 96, the tuning demo
#: 45, reproduce 273 with its figures). The jobs check them before they start.
MEMORY_ARRAYS = {"simulate": 40, "compare": 120, "tune": 60, "reproduce": 320}


@dataclass(frozen=True)
class AxisConfig:
    """A loaded axis file; see ``examples/xy_table.toml`` for every key with its unit.

    Parameters
    ----------
    plant : ModalPlant
    ts : float
        Sample time [s].
    feedback : FeedbackSpec
    setpoint : SetpointSpec
    feedforward : FeedforwardSpec
    simulation : SimulationSpec
    machine : MachineSpec
        The machine simulated, when it differs from the model ``plant`` (which the feedback
        and the feedforward are designed on).
    name : str
    path : str
        The file it came from ("" when built in Python).
    """

    plant: ModalPlant
    ts: float
    feedback: FeedbackSpec
    setpoint: SetpointSpec
    feedforward: FeedforwardSpec = FeedforwardSpec()
    simulation: SimulationSpec = SimulationSpec()
    machine: MachineSpec = MachineSpec()
    name: str = ""
    path: str = ""

    def __post_init__(self):
        _real(self, "ts", "")
        if isinstance(self.plant, ModalPlant):
            self.machine.plant(self.plant)  # a scaled damping of 1 or more: refused here, not at run()

    def check_memory(self, what: str, arrays: int, profile=None) -> Profile:
        """Raise MemoryLimitError, naming the figure, if a job that holds ``arrays`` arrays of
        8 bytes per sample of this file's move, or of ``profile`` (with the file's rest samples),
        would exceed the memory limit; before the job allocates anything. Returns the move's
        profile.

        Parameters
        ----------
        what : str
            The job, for the message ("snapff compare").
        arrays : int
            Arrays per sample the job holds at its peak (measured: docs/reliability.md).
        profile : Profile or SwitchedProfile, optional
            The move instead of the file's (checked by the job that takes it).
        """
        prof = self.setpoint.profile(self.ts) if profile is None else profile
        n = prof.total_samples + 1 + self.setpoint.pre_samples + self.setpoint.post_samples
        check_memory(f"{what} on the move of {self.name or 'this axis'}", n, arrays=arrays)
        return prof

    def check_tuning(self) -> None:
        """Refuse, naming the axis file's key, a move the tuner cannot take: it measures the
        sensor noise on the rest before the move, at least 16 samples (``Tuner``'s ``pre``)."""
        if self.setpoint.pre_samples < 16:
            raise ConfigError(f"setpoint.pre_samples = {self.setpoint.pre_samples} is out of range for tuning: must "
                              "be >= 16 [samples] (the tuner measures the sensor noise on the rest before the move)")

    def feedforward_gains(self) -> tuple[float, float]:
        """(m [kg], delta [kg s^2]): [feedforward]'s mass and snap_gain where given, else the
        [plant]'s design (its mass, eq. 10's delta)."""
        return feedforward_gains(self.plant, self.feedforward.mass, self.feedforward.snap_gain)

    def design(self) -> dict:
        """What ``snapff design`` prints: the feedforward's gains and the delays of its Fig. 8
        paths, the feedback's margins, and eq. 6's open-loop peak error with acceleration
        feedforward on [plant]."""
        ctrl = self.controller()
        m, delta = self.feedforward_gains()
        ff, d = self.feedforward, self.simulation.delay
        lag = SnapFeedforward(m, delta, self.ts, snap_source=ff.snap_source, measurement_delay=d).lag
        mg = ctrl.margins
        return {
            "axis": self.name,
            "mass": m,
            "snap_gain": delta,
            "open_loop_peak_error_predicted": predicted_open_loop_error(self.plant, self.setpoint.a_max),
            "crossover_hz": mg.crossover_hz,
            "sensitivity_peak_db": mg.sensitivity_peak_db,
            "phase_margin_deg": mg.phase_margin_deg,
            "gain_margin_db": mg.gain_margin_db if math.isfinite(mg.gain_margin_db) else None,
            "modulus_margin": mg.modulus_margin,
            "snap_source": ff.snap_source,
            "delays_samples": {"snap_path": 0, "acceleration_path": lag, "position_path": lag + d, "measurement": d},
            "feedforward_terms": self.feedforward.gains(self.plant),
            "sign_convention": ("e = r - y; f = mass * a + snap_gain * snap (+ viscous v + coulomb sgn(v) + jerk_gain j "
                                "+ offset); ") + SIGN_NOTE,
        }

    def controller(self) -> Controller:
        """The [feedback] design on this plant, with the simulation's measurement delay."""
        return self.feedback.controller(self.plant, self.ts, self.simulation.delay)

    def run(self, kind: str | None = None, snap_source: str | None = None, *,
            profile: "Profile | SwitchedProfile | None" = None) -> AxisRun:
        """Plan, design, make the feedforward and simulate: the job of ``snapff simulate``.

        Parameters
        ----------
        kind : str, optional
            The feedforward kind to use instead of the file's (of ``KINDS``).
        snap_source : str, optional
            The snap source to use instead of the file's ("difference" or "exact").
        profile : Profile or SwitchedProfile, optional
            The move to run instead of [setpoint]'s, at the file's ts: say the file's move
            retargeted (``cfg.setpoint.profile(cfg.ts).retarget(k, target, ...)``).
        """
        ff = self.feedforward
        if kind is not None:
            ff = dataclasses.replace(ff, kind=kind)
        if snap_source is not None:
            ff = dataclasses.replace(ff, snap_source=snap_source)
        if profile is not None:
            if not isinstance(profile, (Profile, SwitchedProfile)):
                raise InputError(f"profile = {show(profile)} is not a snapff.Profile or SwitchedProfile")
            if profile.ts != self.ts:
                raise InputError(f"profile has ts = {profile.ts!r} s; the axis file's is {self.ts!r} s")
        prof = self.check_memory("simulating", MEMORY_ARRAYS["simulate"], profile)
        ctrl = self.controller()
        gains = ff.gains(self.plant)
        terms = dict(gains=gains, coulomb_velocity=ff.coulomb_velocity) if gains else \
            dict(snap_gain=ff.snap_gain, mass=ff.mass)
        sig = feedforward_signals(prof, self.plant, ff.kind, pre=self.setpoint.pre_samples,
                                  post=self.setpoint.post_samples, snap_source=ff.snap_source,
                                  measurement_delay=self.simulation.delay, **terms)
        machine = self.machine.plant(self.plant)
        res = simulate(machine, ctrl, sig.reference, sig.force, **self.simulation.options(),
                       friction=self.machine.friction())
        if machine is not self.plant:
            # the design is stable on the model (pd_lowpass checks): on a machine unlike it, say so
            rho = loop_margins(ctrl, machine, self.simulation.delay).spectral_radius
            if not rho < 1:
                warnings.warn(f"the [machine] loop is unstable: the feedback designed on the model has a closed-loop "
                              f"pole at |z| = {rho:.6g} >= 1 on the machine, so its errors grow without bound "
                              "(the model's margins are not the machine's)", SnapffWarning, stacklevel=2)
        return AxisRun(self, prof, ctrl, sig, res)


_SECTIONS = {"feedback": FeedbackSpec, "setpoint": SetpointSpec, "feedforward": FeedforwardSpec,
             "simulation": SimulationSpec, "machine": MachineSpec}
_MODE_KEYS = ("freq_hz", "damping", "gain")


def _keys(cls) -> tuple:
    return tuple(f.name for f in dataclasses.fields(cls))


def _required(cls) -> tuple:
    return tuple(f.name for f in dataclasses.fields(cls)
                 if f.default is dataclasses.MISSING and f.default_factory is dataclasses.MISSING)


def _table(path, section, table, allowed, required=()):
    for key in table:
        if key not in allowed:
            raise ConfigError(f"{path}: {section}.{key}: unknown key (allowed: {', '.join(allowed)})")
    for key in required:
        if key not in table:
            raise ConfigError(f"{path}: {section}.{key}: missing (required)")


def _modes(path, value):
    where = "plant.modes"
    if not isinstance(value, list):
        raise ConfigError(f"{path}: {where} must be an array of tables {{freq_hz, damping, gain}}")
    modes = []
    for i, m in enumerate(value):
        if not isinstance(m, dict):
            raise ConfigError(f"{path}: {where}[{i}] must be a table {{freq_hz, damping, gain}}")
        _table(path, f"{where}[{i}]", m, _MODE_KEYS, _MODE_KEYS[:2])
        try:
            modes.append(Mode(m["freq_hz"], m["damping"], m.get("gain", 1.0)))
        except InputError as exc:
            raise ConfigError(f"{path}: {where}[{i}].{exc}") from None
    return tuple(modes)


def load_axis(path) -> AxisConfig:
    """Read and check an axis TOML file.

    Parameters
    ----------
    path : str or Path
        The file.

    Raises
    ------
    ConfigError
        Unreadable file, TOML syntax error, unknown or missing key, bad value.
    """
    p = Path(path)
    try:
        data = tomllib.loads(p.read_text(encoding="utf-8-sig"))  # a BOM, as some editors write, is fine
    except FileNotFoundError:
        raise ConfigError(f"{p}: no such file") from None
    except (OSError, UnicodeDecodeError) as exc:
        raise ConfigError(f"{p}: cannot read: {exc}") from None
    except tomllib.TOMLDecodeError as exc:
        raise ConfigError(f"{p}: not valid TOML: {exc}") from None

    top = {k: v for k, v in data.items() if not isinstance(v, dict)}
    sections = {k: v for k, v in data.items() if isinstance(v, dict)}
    for key in top:
        if key not in ("name", "ts"):
            raise ConfigError(f"{p}: {key}: unknown key (allowed at top level: name, ts)")
    for key in sections:
        if key != "plant" and key not in _SECTIONS:
            raise ConfigError(f"{p}: {key}: unknown section [{key}] (allowed: plant, "
                              + ", ".join(_SECTIONS) + ")")
    for key in ("plant", "feedback", "setpoint"):
        if key not in sections:
            raise ConfigError(f"{p}: missing section [{key}]")
    if "ts" not in top:
        raise ConfigError(f"{p}: ts: missing (required)")
    name = top.get("name", p.stem)
    if not isinstance(name, str):
        raise ConfigError(f"{p}: name = {name!r} is not a string")
    try:
        plant_table = sections["plant"]
        _table(p, "plant", plant_table, ("mass", "modes"), ("mass",))
        modes = _modes(p, plant_table.get("modes", []))
        mass = plant_table["mass"]
        if isinstance(mass, bool) or not isinstance(mass, (int, float)):
            raise InputError(f"plant.mass = {mass!r} is not a number")
        try:
            plant = ModalPlant(mass, modes)
        except InputError as exc:
            raise InputError(f"plant.{exc}") from None
        specs = {}
        for key, cls in _SECTIONS.items():
            table = sections.get(key, {})
            _table(p, key, table, _keys(cls), _required(cls))
            specs[key] = cls(**table)
        return AxisConfig(plant=plant, ts=top["ts"], name=name, path=str(p), **specs)
    except InputError as exc:
        if isinstance(exc, ConfigError):
            raise
        raise ConfigError(f"{p}: {exc}") from None


def reference_axis() -> AxisConfig:
    """The reference axis every example uses: the axis file shipped with snapff
    (``reference_axis.toml`` in the package, ``examples/xy_table.toml`` in the source tree)."""
    from importlib import resources

    return load_axis(resources.files("snapff").joinpath("reference_axis.toml"))
