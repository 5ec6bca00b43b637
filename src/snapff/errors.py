"""Exceptions of snapff, and the checks that raise them.

Every check names the field, the value it got and the range it allows, so that a message
read on its own says what to fix: ``mass = -1.0 is out of range: must be finite and > 0 [kg]``.
"""

from __future__ import annotations

import math
import os

import numpy as np

__all__ = [
    "SnapffError",
    "InputError",
    "ConfigError",
    "ModelError",
    "StabilityError",
    "CoreError",
    "MemoryLimitError",
    "SnapffWarning",
    "set_memory_limit",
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


class SnapffWarning(UserWarning):
    """Something snapff computed or accepted but does not trust: a noisy or narrow FRF band,
    a mode above the Nyquist frequency or below the crossover, an implausibly low mode."""


class MemoryLimitError(InputError):
    """A call would allocate more than the memory limit (:func:`set_memory_limit`)."""


def _unit(unit: str) -> str:
    return f" [{unit}]" if unit else ""


def show(value) -> str:
    """A value as an error message shows it: numbers plainly (no numpy reprs), arrays by
    their shape, anything else by a short repr."""
    if isinstance(value, (bool, np.bool_)):
        return repr(bool(value))
    if isinstance(value, (int, np.integer)):
        v = int(value)
        if v.bit_length() > 10_000:  # str() refuses ints of more than 4300 digits
            return f"an int of about 10^{v.bit_length() * 0.30103:.0f}"
        return str(v)
    if isinstance(value, (float, np.floating)):
        return repr(float(value))
    if isinstance(value, np.ndarray):
        return f"an array of shape {value.shape}"
    text = repr(value)
    return text if len(text) <= 60 else text[:57] + "..."


_REAL = (int, float, np.integer, np.floating)


def check_real(name: str, value, *, lo=None, hi=None, lo_open=False, hi_open=False,
               unit: str = "", allow_inf: bool = False) -> float:
    """Return ``value`` as a float, or raise :class:`InputError` naming ``name``.

    Only real numbers are taken (not strings, bools, complex numbers or arrays);
    ``lo``/``hi`` bound the value (closed unless ``lo_open``/``hi_open``).
    """
    if isinstance(value, (bool, np.bool_)) or not isinstance(value, _REAL):
        why = ("a complex number; a real one is needed" if isinstance(value, (complex, np.complexfloating))
               else "not a real number")
        raise InputError(f"{name} = {show(value)} is {why}{_unit(unit)}")
    try:
        v = float(value)
    except OverflowError:
        v = math.inf if value > 0 else -math.inf
    bad = math.isnan(v) or (math.isinf(v) and not allow_inf)
    if lo is not None and (v < lo or (lo_open and v == lo)):
        bad = True
    if hi is not None and (v > hi or (hi_open and v == hi)):
        bad = True
    if bad:
        rng = []
        if lo is not None:
            rng.append(f"{'>' if lo_open else '>='} {lo:g}")
        if hi is not None:
            rng.append(f"{'<' if hi_open else '<='} {hi:g}")
        allowed = "must be " + ("a number" if allow_inf else "finite") + (
            " and " + " and ".join(rng) if rng else "")
        raise InputError(f"{name} = {show(value)} is out of range: {allowed}{_unit(unit)}")
    return v


def check_int(name: str, value, *, lo=None, hi=None, unit: str = "") -> int:
    """Return ``value`` as an int (whole numbers only), or raise :class:`InputError`."""
    if isinstance(value, (bool, np.bool_)) or not isinstance(value, (int, np.integer)):
        if isinstance(value, (float, np.floating)) and math.isfinite(value) and float(value).is_integer():
            value = int(value)
        else:
            raise InputError(f"{name} = {show(value)} must be a whole number{_unit(unit)}")
    v = int(value)
    if (lo is not None and v < lo) or (hi is not None and v > hi):
        rng = " and ".join(s for s in (f">= {lo}" if lo is not None else "",
                                       f"<= {hi}" if hi is not None else "") if s)
        raise InputError(f"{name} = {v} is out of range: must be {rng}{_unit(unit)}")
    return v


def _parse_bytes(text: str, name: str = "SNAPFF_MEMORY_LIMIT") -> int:
    given = str(text)
    text = given.strip().upper().rstrip("B")
    scale = {"K": 2 ** 10, "M": 2 ** 20, "G": 2 ** 30, "T": 2 ** 40}.get(text[-1:], 1)
    number = text[:-1] if text[-1:] in "KMGT" and text[-1:] else text
    try:
        value = float(number) * scale
    except ValueError:
        raise InputError(f"{name} = {given!r} is not a size (e.g. 8G, 512M, 1e9)") from None
    if not (value > 0 and math.isfinite(value)):
        raise InputError(f"{name} = {given!r} is out of range: must be a finite size > 0 (e.g. 8G, 512M, 1e9)")
    return int(value)


#: The limit [bytes]; None until first needed, then read from SNAPFF_MEMORY_LIMIT (default
#: 4G), so that a bad value is an error of the call that needs it, not of ``import snapff``.
_memory_limit = [None]


def _limit() -> int:
    if _memory_limit[0] is None:
        _memory_limit[0] = _parse_bytes(os.environ.get("SNAPFF_MEMORY_LIMIT", "4G"))
    return _memory_limit[0]


def set_memory_limit(nbytes) -> int:
    """Set the most memory one snapff call may allocate for its arrays; returns the old limit.

    The default is 4 GiB, or the environment variable ``SNAPFF_MEMORY_LIMIT`` (``8G``,
    ``512M``, ``1e9``). A call that would need more raises :class:`MemoryLimitError` before
    it allocates anything.

    Parameters
    ----------
    nbytes : int or str
        The limit [bytes], or a size such as ``"16G"``.
    """
    new = _parse_bytes(nbytes, "nbytes") if isinstance(nbytes, str) else int(
        check_real("nbytes", nbytes, lo=0, lo_open=True, hi=2.0 ** 62, unit="bytes"))
    try:
        old = _limit()
    except InputError:                 # a bad SNAPFF_MEMORY_LIMIT: replaced by this one
        old = new
    _memory_limit[0] = new
    return old


def _size(n: float) -> str:
    for unit, scale in (("TiB", 2.0 ** 40), ("GiB", 2.0 ** 30), ("MiB", 2.0 ** 20), ("KiB", 2.0 ** 10)):
        if n >= scale:
            return f"{n / scale:.3g} {unit}"
    return f"{n:.0f} bytes"


def check_memory(what: str, samples: float, arrays: int = 1, itemsize: int = 8) -> None:
    """Raise :class:`MemoryLimitError` if ``arrays`` arrays of ``samples`` values would exceed
    the memory limit; says how much they need.

    Parameters
    ----------
    what : str
        What is being made, for the message ("the simulation's signals").
    samples : int or float
        Values per array.
    arrays : int
        How many such arrays.
    itemsize : int
        Bytes per value.
    """
    need = float(samples) * arrays * itemsize
    limit = _limit()
    if need > limit:
        raise MemoryLimitError(
            f"{what}: {float(samples):.6g} samples x {arrays} arrays need {_size(need)}, more than the memory "
            f"limit of {_size(limit)} (raise it with snapff.set_memory_limit or SNAPFF_MEMORY_LIMIT)")


def check_choice(name: str, value, allowed) -> str:
    """Return ``value`` if it is one of the strings ``allowed``, else raise :class:`InputError`."""
    if not isinstance(value, str) or value not in allowed:
        raise InputError(f"{name} = {show(value)} is not one of {', '.join(allowed)}")
    return value


#: What an array of each refused dtype kind holds, for the message of :func:`as_real_array`.
_NOT_NUMBERS = {"b": "bools (True/False)", "M": "dates (datetime64)", "m": "time spans (timedelta64)",
                "O": "Python objects (dtype object)", "U": "strings", "S": "bytes", "V": "records (a structured dtype)"}


def as_real_array(name: str, value, unit: str = "") -> np.ndarray:
    """``value`` as a float64 array of any shape, or :class:`InputError` naming ``name``.

    Only arrays of real numbers are taken: floats and integers. Refused: strings, complex
    numbers, None, ragged or non-numeric sequences, and arrays of bools, dates
    (datetime64, timedelta64) or Python objects (dtype object), which numpy would convert to
    floats without a word (True to 1.0, a date to its day count).
    """
    if isinstance(value, np.ndarray) and value.dtype == np.float64:   # the hot path: as it is
        return value
    if value is None or isinstance(value, (str, bytes)):
        raise InputError(f"{name} = {show(value)} is not an array of numbers{_unit(unit)}")
    try:
        raw = value if isinstance(value, np.ndarray) else np.asarray(value)
    except (TypeError, ValueError, OverflowError):
        raise InputError(f"{name} = {show(value)} is not an array of numbers{_unit(unit)}") from None
    kind = raw.dtype.kind
    if kind == "c":
        raise InputError(f"{name} has complex values; real ones are needed{_unit(unit)}")
    if kind not in "fiu":
        what = _NOT_NUMBERS.get(kind, f"values of dtype {raw.dtype}")
        raise InputError(f"{name} is an array of {what}, not of numbers{_unit(unit)}: give floats or ints")
    return raw.astype(np.float64, copy=False)


def check_signal(name: str, value, *, length: int | None = None, unit: str = "") -> np.ndarray:
    """Return a 1-D finite float64 array, or raise :class:`InputError` naming ``name``."""
    a = np.ascontiguousarray(as_real_array(name, value, unit))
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
    with np.errstate(over="ignore", invalid="ignore"):   # a sum of huge finite values may overflow
        if math.isfinite(np.add.reduce(a, axis=None)):
            return
    bad = ~np.isfinite(a)
    if bad.any():
        i = tuple(int(j) for j in np.argwhere(bad)[0])
        where = ", ".join(map(str, i))
        raise InputError(f"{name}[{where}] = {float(a[i])!r} is not finite{_unit(unit)}")
