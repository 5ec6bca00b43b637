"""The memory budget: the most memory one snapff call may allocate for its arrays
(``set_memory_limit``, the environment variable ``SNAPFF_MEMORY_LIMIT``), checked before a
call allocates anything (``check_memory``)."""

from __future__ import annotations

import math
import os

from .checks import check_real
from .errors import InputError, MemoryLimitError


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
