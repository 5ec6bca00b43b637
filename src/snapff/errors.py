"""Exceptions of snapff, and the checks that raise them.

Every check names the field, the value it got and the range it allows, so that a message
read on its own says what to fix: ``mass = -1.0 is out of range: must be finite and > 0 [kg]``.
"""

from __future__ import annotations

import math

import numpy as np

__all__ = [
    "SnapffError",
    "InputError",
    "ConfigError",
    "ModelError",
    "StabilityError",
    "CoreError",
]


class SnapffError(Exception):
    """Base of every error snapff raises on purpose."""


class InputError(SnapffError, ValueError):
    """A value given to a function is out of its allowed range or of the wrong shape."""


class ConfigError(InputError):
    """A configuration file has an unknown key, a missing key or a bad value."""


class ModelError(InputError):
    """A plant model cannot be used as asked (no rigid-body mode, unsupported structure)."""


class StabilityError(SnapffError, RuntimeError):
    """A designed or given feedback loop is not stable."""


class CoreError(SnapffError, RuntimeError):
    """The C core refused a call that the Python checks let through (a bug: please report)."""


def _unit(unit: str) -> str:
    return f" [{unit}]" if unit else ""


def check_real(name: str, value, *, lo=None, hi=None, lo_open=False, hi_open=False,
               unit: str = "", allow_inf: bool = False) -> float:
    """Return ``value`` as a float, or raise :class:`InputError` naming ``name``.

    ``lo``/``hi`` bound the value (closed unless ``lo_open``/``hi_open``).
    """
    try:
        v = float(value)
    except (TypeError, ValueError):
        raise InputError(f"{name} = {value!r} is not a number") from None
    if isinstance(value, bool):
        raise InputError(f"{name} = {value!r} is not a number")
    rng = []
    if lo is not None:
        rng.append(f"{'>' if lo_open else '>='} {lo:g}")
    if hi is not None:
        rng.append(f"{'<' if hi_open else '<='} {hi:g}")
    allowed = "must be " + ("a number" if allow_inf else "finite") + (
        " and " + " and ".join(rng) if rng else "")
    bad = math.isnan(v) or (math.isinf(v) and not allow_inf)
    if lo is not None and (v < lo or (lo_open and v == lo)):
        bad = True
    if hi is not None and (v > hi or (hi_open and v == hi)):
        bad = True
    if bad:
        raise InputError(f"{name} = {value!r} is out of range: {allowed}{_unit(unit)}")
    return v


def check_int(name: str, value, *, lo=None, hi=None, unit: str = "") -> int:
    """Return ``value`` as an int (whole numbers only), or raise :class:`InputError`."""
    if isinstance(value, bool) or not isinstance(value, (int, np.integer)):
        if isinstance(value, (float, np.floating)) and float(value).is_integer():
            value = int(value)
        else:
            raise InputError(f"{name} = {value!r} must be a whole number{_unit(unit)}")
    v = int(value)
    if (lo is not None and v < lo) or (hi is not None and v > hi):
        rng = " and ".join(s for s in (f">= {lo}" if lo is not None else "",
                                       f"<= {hi}" if hi is not None else "") if s)
        raise InputError(f"{name} = {v} is out of range: must be {rng}{_unit(unit)}")
    return v


def check_signal(name: str, value, *, length: int | None = None, unit: str = "") -> np.ndarray:
    """Return a 1-D finite float64 array, or raise :class:`InputError` naming ``name``."""
    try:
        a = np.ascontiguousarray(value, dtype=np.float64)
    except (TypeError, ValueError):
        raise InputError(f"{name} must be an array of numbers") from None
    if a.ndim != 1:
        raise InputError(f"{name} must be 1-D (samples), got shape {a.shape}")
    if length is not None and a.shape[0] != length:
        raise InputError(f"{name} has {a.shape[0]} samples; expected {length} "
                         f"(the length of the reference)")
    if a.shape[0] == 0:
        raise InputError(f"{name} is empty; expected at least one sample")
    check_finite(name, a, unit)
    return a


def check_finite(name: str, a: np.ndarray, unit: str = "") -> None:
    """Raise :class:`InputError` naming the first non-finite entry of the float array ``a``.

    One pass without a temporary: a sum is finite only if every term is (an inf or NaN
    makes it inf or NaN); only when it is not (or it overflowed) is the array searched.
    """
    if math.isfinite(np.add.reduce(a, axis=None)):
        return
    bad = ~np.isfinite(a)
    if bad.any():
        i = tuple(int(j) for j in np.argwhere(bad)[0])
        where = ", ".join(map(str, i))
        raise InputError(f"{name}[{where}] = {float(a[i])!r} is not finite{_unit(unit)}")
