"""The checks of values: each names the field, the value it got and the range it allows, so
that a message read on its own says what to fix:
``mass = -1.0 is out of range: must be finite and > 0 [kg]``. They raise InputError."""

from __future__ import annotations

import math

import numpy as np

from . import messages
from .errors import InputError


_unit = messages.unit_text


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
               unit: str = "", allow_inf: bool = False, nonzero: bool = False) -> float:
    """Return ``value`` as a float, or raise :class:`InputError` naming ``name``.

    Only real numbers are taken (not strings, bools, complex numbers or arrays);
    ``lo``/``hi`` bound the value (closed unless ``lo_open``/``hi_open``), ``nonzero`` refuses
    0. The message is :data:`snapff.messages.OUT_OF_RANGE`, the page's too.
    """
    t = type(value)
    if ((t is float or t is np.float64) and lo is None and hi is None and not nonzero
            and (math.isfinite(value) or (allow_inf and value == value))):
        return float(value)  # (the common case, at once: a plan from a state checks 11 values)
    if isinstance(value, (bool, np.bool_)) or not isinstance(value, _REAL):
        why = ("a complex number; a real one is needed" if isinstance(value, (complex, np.complexfloating))
               else "not a real number")
        raise InputError(f"{name} = {show(value)} is {why}{_unit(unit)}")
    try:
        v = float(value)
    except OverflowError:
        v = math.inf if value > 0 else -math.inf
    if not in_range(v, lo=lo, hi=hi, lo_open=lo_open, hi_open=hi_open, allow_inf=allow_inf, nonzero=nonzero):
        raise InputError(messages.OUT_OF_RANGE.format(
            name=name, value=show(value), unit=_unit(unit),
            allowed=messages.allowed(lo=lo, hi=hi, lo_open=lo_open, hi_open=hi_open, allow_inf=allow_inf,
                                     nonzero=nonzero)))
    return v


def in_range(v: float, *, lo=None, hi=None, lo_open=False, hi_open=False, allow_inf=False,
             nonzero=False) -> bool:
    """Whether the float ``v`` is within the range :func:`check_real` takes (page.js applies the
    same rule to the same bounds)."""
    if math.isnan(v) or (math.isinf(v) and not allow_inf) or (nonzero and v == 0):
        return False
    if lo is not None and (v < lo or (lo_open and v == lo)):
        return False
    if hi is not None and (v > hi or (hi_open and v == hi)):
        return False
    return True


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
