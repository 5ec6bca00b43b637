"""Axis configuration files (TOML): the plant, sample time, feedback, setpoint, simulation.

The loader is strict: an unknown key, a missing one or a value out of range is a
:class:`ConfigError` that names the file, the key and the allowed range.
"""

from __future__ import annotations

import tomllib
from dataclasses import dataclass, field
from pathlib import Path

from .errors import ConfigError, InputError, check_int, check_real
from .plant import ModalPlant, Mode

__all__ = ["AxisConfig", "load_axis"]

# section -> key -> (required, kind, lower bound, bound open?, unit); kinds: real, int, str, modes
_POS, _NONNEG = (0, True), (0, False)
_SCHEMA = {
    "": {"name": (False, "str", None, ""), "ts": (True, "real", _POS, "s")},
    "plant": {"mass": (True, "real", _POS, "kg"), "modes": (False, "modes", None, "")},
    "feedback": {"crossover_hz": (True, "real", _POS, "Hz"), "lead_ratio": (False, "real", (1, True), ""),
                 "lowpass_hz": (False, "real", _POS, "Hz"), "lowpass_damping": (False, "real", _POS, ""),
                 "max_sensitivity_db": (False, "real", _POS, "dB")},
    "setpoint": {"distance": (True, "real", None, "m"), "v_max": (True, "real", _POS, "m/s"),
                 "a_max": (True, "real", _POS, "m/s^2"), "j_max": (True, "real", _POS, "m/s^3"),
                 "d_max": (False, "real", _POS, "m/s^4"), "pre_samples": (False, "int", (1, False), "samples"),
                 "post_samples": (False, "int", _NONNEG, "samples")},
    "feedforward": {"kind": (False, "str", None, ""), "snap_source": (False, "str", None, ""),
                    "snap_gain": (False, "real", None, "kg s^2")},
    "simulation": {"delay": (False, "int", _NONNEG, "samples"), "noise_std": (False, "real", _NONNEG, "m"),
                   "seed": (False, "int", _NONNEG, ""), "quantization": (False, "real", _NONNEG, "m"),
                   "force_limit": (False, "real", _POS, "N")},
}
_MODE_KEYS = ("freq_hz", "damping", "gain")
FEEDFORWARD_KINDS = ("none", "acceleration", "snap", "trunc", "zpetc")
SNAP_SOURCES = ("difference", "exact")


@dataclass(frozen=True)
class AxisConfig:
    """A loaded axis file; see ``examples/xy_table.toml`` for every key with its unit."""

    plant: ModalPlant
    ts: float
    feedback: dict
    setpoint: dict
    feedforward: str = "acceleration"
    simulation: dict = field(default_factory=dict)
    snap_source: str = "difference"
    snap_gain: float | None = None
    name: str = ""
    path: str = ""


def _err(path, key, msg):
    return ConfigError(f"{path}: {key}: {msg}" if key else f"{path}: {msg}")


def load_axis(path) -> AxisConfig:
    """Read and check an axis TOML file.

    Raises
    ------
    ConfigError
        Unreadable file, TOML syntax error, unknown or missing key, bad value.
    """
    p = Path(path)
    try:
        data = tomllib.loads(p.read_text(encoding="utf-8"))
    except FileNotFoundError:
        raise ConfigError(f"{p}: no such file") from None
    except (OSError, UnicodeDecodeError) as exc:
        raise ConfigError(f"{p}: cannot read: {exc}") from None
    except tomllib.TOMLDecodeError as exc:
        raise ConfigError(f"{p}: not valid TOML: {exc}") from None

    values: dict = {}
    for key, val in data.items():
        if isinstance(val, dict):
            if key not in _SCHEMA or key == "":
                raise _err(p, key, f"unknown section [{key}] (allowed: "
                           + ", ".join(s for s in _SCHEMA if s) + ")")
            continue
        if key not in _SCHEMA[""]:
            raise _err(p, key, "unknown key (allowed at top level: " + ", ".join(_SCHEMA[""]) + ")")
    for section, keys in _SCHEMA.items():
        table = data if section == "" else data.get(section, {})
        if section and section not in data and any(spec[0] for spec in keys.values()):
            raise _err(p, "", f"missing section [{section}]")
        out = {}
        for key, val in table.items():
            full = f"{section}.{key}" if section else key
            if section == "" and isinstance(val, dict):
                continue
            if key not in keys:
                raise _err(p, full, "unknown key (allowed: " + ", ".join(keys) + ")")
            out[key] = _value(p, full, keys[key], val)
        for key, (req, *_) in keys.items():
            if req and key not in out:
                raise _err(p, f"{section}.{key}" if section else key, "missing (required)")
        values[section] = out

    plant = ModalPlant(values["plant"]["mass"], values["plant"].get("modes", ()))
    ts = values[""]["ts"]
    kind = values["feedforward"].get("kind", "acceleration")
    if kind not in FEEDFORWARD_KINDS:
        raise _err(p, "feedforward.kind", f"{kind!r} is not one of {', '.join(FEEDFORWARD_KINDS)}")
    source = values["feedforward"].get("snap_source", "difference")
    if source not in SNAP_SOURCES:
        raise _err(p, "feedforward.snap_source", f"{source!r} is not one of {', '.join(SNAP_SOURCES)}")
    return AxisConfig(plant=plant, ts=ts, feedback=values["feedback"], setpoint=values["setpoint"],
                      feedforward=kind, simulation=values["simulation"],
                      name=values[""].get("name", p.stem), path=str(p), snap_source=source,
                      snap_gain=values["feedforward"].get("snap_gain"))


def _value(p, full, spec, val):
    _, kind, bound, unit = spec[0], spec[1], spec[2], spec[3] if len(spec) > 3 else ""
    lo, lo_open = bound if bound else (None, False)
    try:
        if kind == "real":
            if isinstance(val, bool) or not isinstance(val, (int, float)):
                raise InputError(f"{full} = {val!r} is not a number")
            return check_real(full, val, lo=lo, lo_open=lo_open, unit=unit, allow_inf=full == "simulation.force_limit")
        if kind == "int":
            return check_int(full, val, lo=lo, unit=unit)
        if kind == "str":
            if not isinstance(val, str):
                raise InputError(f"{full} = {val!r} is not a string")
            return val
        if kind == "modes":
            if not isinstance(val, list):
                raise InputError(f"{full} must be an array of tables {{freq_hz, damping, gain}}")
            modes = []
            for i, m in enumerate(val):
                where = f"{full}[{i}]"
                if not isinstance(m, dict):
                    raise InputError(f"{where} must be a table {{freq_hz, damping, gain}}")
                for k in m:
                    if k not in _MODE_KEYS:
                        raise InputError(f"{where}.{k}: unknown key (allowed: " + ", ".join(_MODE_KEYS) + ")")
                for k in _MODE_KEYS[:2]:
                    if k not in m:
                        raise InputError(f"{where}.{k}: missing (required)")
                try:
                    modes.append(Mode(m["freq_hz"], m["damping"], m.get("gain", 1.0)))
                except InputError as exc:
                    raise InputError(f"{where}.{exc}") from None
            return tuple(modes)
    except InputError as exc:
        raise ConfigError(f"{p}: {exc}") from None
    raise AssertionError(kind)  # pragma: no cover
