"""Measured traces of one point-to-point move: read/write CSV, as motion-controller scopes export them.

A trace is what a scope records while the axis makes one move: the position reference, the
measured servo error r - y_measured (what the controller saw, not the true error) and, when
recorded, the actuator force and the feedforward force that was applied. It is the input for
tuning the feedforward from measured servo errors.

A CSV (UTF-8, a BOM is fine, ``,`` between values) has a header line naming its columns with
their units in brackets, then one line per sample; lines starting with ``#`` are comments,
anywhere in the file, and blank lines are skipped:

    # snapff trace: one move, SI units
    time [s],reference [m],error [m],force [N],feedforward [N]
    0,0,0,0,0
    0.00025,1.0416666666666666e-13,-3.2e-15,0.0125,0.0125
    ...

Columns (names case-insensitive, spaces around names and units ignored; any order):

- ``time`` [s], [ms] or [us] -- required; strictly increasing and uniformly sampled: the
  sample time ts is the median step, and every step must be within 1e-6 (relative) of it,
  so a gap (a missing sample) or jitter is refused, naming the line;
- ``reference`` [m], [mm], [um] or [nm] -- required: the position reference r;
- ``error`` [m], [mm], [um] or [nm] -- required: the measured servo error r - y_measured;
- ``force`` [N] -- optional: the actuator force (control effort);
- ``feedforward`` [N] -- optional: the feedforward force that was applied.

(``µ`` may stand for ``u``.) Every value must be a finite number; a trace needs at least 8
samples. Everything is converted to SI. An unknown column or unit, a column given twice, a
missing required column, a non-number, NaN or inf, a time that does not increase or is not
uniform raise :class:`InputError` naming the file, the line, the column and what is allowed.

:func:`write_trace` writes SI units to full precision (17 digits), so reading the file back
gives the same arrays bit for bit; it writes a temporary file beside the target and moves it
into place, so a failed write leaves neither a partial file nor the temporary one.
"""

from __future__ import annotations

import math
import os
import re
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from ._csv import content_lines, head_line, native_table
from ._output import write_file
from .checks import as_real_array, check_finite, show
from .errors import InputError

__all__ = ["Trace", "read_trace", "write_trace", "MIN_SAMPLES", "JITTER"]

#: The fewest samples a trace may have.
MIN_SAMPLES = 8
#: The largest relative deviation of a time step from the sample time.
JITTER = 1e-6

@dataclass(frozen=True)
class _Schema:
    """The columns of one kind of sampled CSV (a trace, a measurement): each column's units with
    the divisor to SI (powers of ten, exact in binary, so a value in ms or nm is one correctly
    rounded division away from its SI value), which are required, their order when written."""

    what: str              # "a trace"
    units: dict            # column -> {unit: divisor}
    si: dict               # column -> its SI unit
    required: tuple
    order: tuple
    comment: str           # the first line write_* writes

    @property
    def allowed(self) -> str:
        return ", ".join(f"{k} [{'|'.join(u if u != 'n' else 'N' for u in self.units[k])}]" for k in self.order)

    @property
    def example(self) -> str:
        return ",".join(f"{k} [{self.si[k]}]" for k in self.required)


_LENGTH = {"m": 1.0, "mm": 1e3, "um": 1e6, "nm": 1e9}
_TIME = {"s": 1.0, "ms": 1e3, "us": 1e6}
TRACE = _Schema("a trace",
                {"time": _TIME, "reference": _LENGTH, "error": _LENGTH, "force": {"n": 1.0},
                 "feedforward": {"n": 1.0}},
                {"time": "s", "reference": "m", "error": "m", "force": "N", "feedforward": "N"},
                ("time", "reference", "error"), ("time", "reference", "error", "force", "feedforward"),
                "# snapff trace: one move, SI units")


def _seconds(x: float, ts: float) -> str:
    """A time [s] in the unit that suits the sample time ts (s, ms or us), to 10 digits."""
    unit, scale = ("s", 1.0) if ts >= 0.1 else ("ms", 1e3) if ts >= 1e-4 else ("us", 1e6)
    return f"{x * scale:.10g} {unit}"


def _time_problem(t: np.ndarray):
    """The first step of ``t`` (finite, 1-D, >= 2 samples) that breaks the sampling, as
    (index of the later sample, what is wrong), or None; and the sample time."""
    with np.errstate(over="ignore", invalid="ignore"):
        dt = np.diff(t)
    bad = np.flatnonzero(~(dt > 0))
    if bad.size:
        i = int(bad[0]) + 1
        return (i, "does not increase"), None
    ts = float(np.median(dt))
    if not math.isfinite(ts):
        i = int(np.flatnonzero(~np.isfinite(dt))[0]) + 1
        return (i, f"time step is too large to represent (time {float(t[i - 1])!r} s to {float(t[i])!r} s)"), None
    with np.errstate(over="ignore", invalid="ignore"):
        off = ~(np.abs(dt - ts) <= JITTER * ts)
    bad = np.flatnonzero(off)
    if bad.size:
        i = int(bad[0]) + 1
        return (i, f"time step {_seconds(float(dt[i - 1]), ts)}, the trace's sample time is {_seconds(ts, ts)} "
                   f"(a gap or jitter: every step must be within {JITTER:g} of it, relative)"), ts
    return None, ts


class _Owned(np.ndarray):
    """A column the reader made and gives away (a view of its table, nothing else refers to
    it): the Trace takes it as its own without the copy it makes of a caller's array."""


def _signal(name: str, value, n: int | None, schema: _Schema = TRACE) -> np.ndarray:
    unit = schema.si[name]
    if type(value) is _Owned:
        a = value.view(np.ndarray)
        if a.ndim == 1 and a.flags.c_contiguous and (n is None or a.shape[0] == n):
            a.setflags(write=False)
            return a
    a = as_real_array(name, value, unit)
    if a.ndim != 1:
        raise InputError(f"{name} must be 1-D (samples), got shape {a.shape}")
    if n is not None and a.shape[0] != n:
        raise InputError(f"{name} has {a.shape[0]} samples; expected {n} (the length of time)")
    with np.errstate(over="ignore"):                 # its sum of huge finite values may overflow
        check_finite(name, a, unit)
    a = np.array(a, dtype=np.float64, order="C")     # the trace's own copy, read-only: it stays valid
    a.setflags(write=False)
    return a


def checked_record(obj, schema: _Schema):
    """The columns of a record (a Trace, a Measurement) checked as strictly as a file is read:
    each the record's own read-only copy, finite, of one length, at least MIN_SAMPLES; the
    required ones present; ``path`` a str; the time strictly increasing and uniform. Returns
    (column -> array or None, the median step)."""
    t = _signal("time", obj.time, None, schema)
    n = t.shape[0]
    if n < MIN_SAMPLES:
        raise InputError(f"{schema.what} has {n} samples; at least {MIN_SAMPLES} are needed")
    arrays = {"time": t}
    for name in schema.order[1:]:
        value = getattr(obj, name)
        if value is None and name in schema.required:
            need = ", ".join(schema.required[:-1]) + " and " + schema.required[-1]
            raise InputError(f"{name} = None; {schema.what} needs {need}")
        arrays[name] = None if value is None else _signal(name, value, n, schema)
    if not isinstance(obj.path, str):
        raise InputError(f"path = {show(obj.path)} is not a str (\"\" when built in Python)")
    problem, ts = _time_problem(t)
    if problem is not None:
        i, what = problem
        if what == "does not increase":
            what = (f"time[{i}] = {float(t[i])!r} s does not increase: must be > "
                    f"time[{i - 1}] = {float(t[i - 1])!r} s")
        else:
            what = f"time[{i}]: {what}"
        raise InputError(what)
    return arrays, ts


@dataclass(frozen=True, eq=False)
class Trace:
    """One measured move, SI units; checked on construction as strictly as a file is read.

    Attributes
    ----------
    time : ndarray
        Sample instants [s], strictly increasing and uniform (every step within 1e-6 of ts).
    reference : ndarray
        Position reference r [m].
    error : ndarray
        Measured servo error r - y_measured [m], what the scope records.
    force : ndarray or None
        Actuator force (control effort) [N], when recorded.
    feedforward : ndarray or None
        Feedforward force that was applied [N], when recorded.
    path : str
        The file it was read from; "" when built in Python.
    ts : float
        Sample time [s]: the median step of ``time``, computed (not given), so that a trace
        read back from its file equals the written one in every array and in ts.

    The arrays are the trace's own read-only copies (at least 8 samples, one length, finite).
    """

    time: np.ndarray
    reference: np.ndarray
    error: np.ndarray
    force: np.ndarray | None = None
    feedforward: np.ndarray | None = None
    path: str = ""
    ts: float = field(init=False)

    def __post_init__(self):
        arrays, ts = checked_record(self, TRACE)
        for name, a in arrays.items():
            object.__setattr__(self, name, a)
        object.__setattr__(self, "ts", ts)

    def __len__(self) -> int:
        return self.time.shape[0]

    @classmethod
    def from_simulation(cls, result, feedforward=None) -> "Trace":
        """The trace a scope would record of a simulated move.

        The error is the MEASURED error (``result.measured_error``: r - m[k - delay], with the
        simulation's noise, quantisation and delay), the force the plant input
        (``result.control``); time is k ts from 0.

        Parameters
        ----------
        result : SimulationResult
            One run of :func:`snapff.simulate` (not a batch), with ``measured_error`` and
            ``control`` among its signals.
        feedforward : array_like, shape (N,), optional
            The feedforward column [N]; default ``result.feedforward``, the force that was
            applied.

        Returns
        -------
        Trace
        """
        from .simulate import SimulationResult

        if not isinstance(result, SimulationResult):
            raise InputError(f"result = {show(result)} is not a snapff.SimulationResult")
        if np.ndim(result.reference) != 1:
            raise InputError(f"result is a batch of {np.shape(result.reference)[0]} runs; a trace holds one "
                             "move: simulate that case alone")
        for name in ("measured_error", "control"):
            if getattr(result, name) is None:
                raise InputError(f"result has no {name}: it was not simulated (simulate with {name!r} in "
                                 "signals)")
        ff = result.feedforward if feedforward is None else feedforward
        n = result.reference.shape[0]
        trace = cls(np.arange(n) * result.ts, result.reference, result.measured_error, result.control, ff)
        if not abs(trace.ts - result.ts) <= JITTER * result.ts:   # a defect of arange, not of the input
            raise InputError(f"the trace's sample time {trace.ts!r} s differs from result.ts = {result.ts!r} s")
        return trace


def _header(line: str, lineno: int, p, schema: _Schema = TRACE):
    if "," not in line:
        for sep, what in ((";", "semicolon"), ("\t", "tab")):
            if sep in line:
                raise InputError(f"{p}: line {lineno}: the columns are {what}-separated; use commas "
                                 f"({schema.example})")
    cols = []
    for raw in line.split(","):
        text = raw.strip()
        name, bracket, unit = text.partition("[")
        name = name.strip().lower()
        if name not in schema.units:
            try:
                float(text)
                hint = ("; the first line that is not a comment must be the header, "
                        f"such as {schema.example}")
            except ValueError:
                hint = ""
            raise InputError(f"{p}: line {lineno}: unknown column {text!r} (allowed: {schema.allowed}){hint}")
        allowed = ", ".join(f"[{u if u != 'n' else 'N'}]" for u in schema.units[name])
        if not bracket:
            raise InputError(f"{p}: line {lineno}: column {text!r} needs its unit in brackets, one of {allowed}")
        u = unit.strip()
        if not u.endswith("]") or "[" in u or "]" in u[:-1]:
            raise InputError(f"{p}: line {lineno}: column {text!r}: the unit must be one of {allowed}, "
                             "in brackets and last")
        u = u[:-1].strip().lower().replace("\u00b5", "u").replace("\u03bc", "u")
        if u not in schema.units[name]:
            raise InputError(f"{p}: line {lineno}: column {text!r}: unknown unit [{unit.strip()[:-1].strip()}] "
                             f"for {name} (allowed: {allowed})")
        first = next((c[2] for c in cols if c[0] == name), None)
        if first is not None:
            raise InputError(f"{p}: line {lineno}: column {name} appears twice (as {first!r} and {text!r}); "
                             f"each of {schema.allowed} may appear once")
        cols.append((name, u, text))
    missing = [c for c in schema.required if c not in [k for k, _, _ in cols]]
    if missing:
        need = ", ".join(schema.required[:-1]) + " and " + schema.required[-1]
        raise InputError(f"{p}: line {lineno}: no column {' and no column '.join(missing)}; {schema.what} needs "
                         f"{need} (allowed: {schema.allowed})")
    return cols


def read_table(path, schema: _Schema, make):
    """Read a sampled CSV of ``schema``, converted to SI, and return ``make(path, arrays)``
    (arrays: column -> its values, owned; absent optional columns missing). The fast path reads
    every data line in compiled code (bindings/table.cpp); anything it does not take plainly is
    read line by line, which names every fault's line and column."""
    if not isinstance(path, (str, os.PathLike)):
        raise InputError(f"path = {show(path)} is not a file name")
    found = head_line(path)
    if found is not None:
        p = Path(path)
        cols = _header(found[1], found[0], p, schema)
        table = native_table(path, found[2], len(cols), "the " + schema.what.split(" ", 1)[1])
        if table is not None and _plain_table_ok(table):
            try:
                return make(p, _converted(p, cols, table, None, schema))
            except InputError:                      # the line-by-line reader names the line
                pass
    p, content = content_lines(path, schema.example)
    head_line_no, head = content[0]
    cols = _header(head, head_line_no, p, schema)
    t_col = [k for k, _, _ in cols].index("time")
    table = np.ascontiguousarray(_table_by_line(p, content, cols, t_col).T)
    return make(p, _converted(p, cols, table, [lineno for lineno, _ in content[1:]], schema))


def read_trace(path) -> Trace:
    """Read a trace CSV (see the module docstring for the format), converted to SI.

    Parameters
    ----------
    path : str or os.PathLike
        The CSV file.

    Returns
    -------
    Trace
        With ``path`` the file's name.

    Raises
    ------
    InputError
        The file cannot be read or is not UTF-8 (naming the line); a ``;``- or tab-separated
        file; an unknown column or unit, a column given twice, a missing required column; a
        line with too many or too few values; a non-number, NaN or inf (naming the line and
        the column); a time that does not increase, a gap or jitter (naming the line); fewer
        than 8 samples.
    """
    return read_table(path, TRACE, lambda p, a: Trace(a["time"], a["reference"], a["error"], a.get("force"),
                                                       a.get("feedforward"), path=str(p)))


def _plain_table_ok(table) -> bool:
    """What the line-by-line reader would take without a word (table: columns, rows): at least
    MIN_SAMPLES rows, all finite. (The time is checked once, by the Trace made of it.)"""
    return table.shape[1] >= MIN_SAMPLES and all(bool(np.isfinite(c).all()) for c in table)


def _converted(p, cols, table, lines, schema):
    """The columns of a table (columns, rows) read under the header ``cols``, in SI (each
    converted in place: the table is the caller's to give away); a time that does not increase
    once converted raises naming its line (``lines``: the data lines' numbers), or, without
    them (the fast path), is left to the object made of it to refuse."""
    arrays = {}
    for j, (key, unit, _) in enumerate(cols):
        a = table[j]
        scale = schema.units[key][unit]
        if scale != 1.0:
            np.divide(a, scale, out=a)               # the same as a / scale, bit for bit
        arrays[key] = a.view(_Owned)
    problem, _ = _time_problem(arrays["time"]) if lines is not None else (None, None)
    if problem is not None:
        i, what = problem
        if what == "does not increase":               # two times that differ only below the last bit of SI
            what = f"time does not increase once converted to s (line {lines[i - 1]} has the same time)"
        raise InputError(f"{p}: line {lines[i]}: {what}")
    return arrays


def _table_by_line(p, content, cols, t_col):
    """The data lines as a table, read one by one with float(); every fault raised with its
    line and column."""
    ncol = len(cols)
    values = []
    t_unit = cols[t_col][1]
    prev = None
    for lineno, ln in content[1:]:
        parts = ln.split(",")
        if len(parts) != ncol:
            raise InputError(f"{p}: line {lineno}: {len(parts)} values, expected {ncol} "
                             f"({', '.join(c[2] for c in cols)})")
        row = []
        for (key, unit, _), txt in zip(cols, parts):
            try:
                v = float(txt)
            except ValueError:
                raise InputError(f"{p}: line {lineno}: {key} = {txt.strip()!r} is not a number "
                                 "(every value must be a finite number)") from None
            if not math.isfinite(v):
                raise InputError(f"{p}: line {lineno}: {key} = {txt.strip()} is not finite "
                                 "(every value must be a finite number)")
            row.append(v)
        t = row[t_col]
        if prev is not None and not t > prev[0]:
            raise InputError(f"{p}: line {lineno}: time = {parts[t_col].strip()} {t_unit} does not increase: "
                             f"must be > {prev[1]} {t_unit} (line {prev[2]})")
        prev = (t, parts[t_col].strip(), lineno)
        values.append(row)
    if len(values) < MIN_SAMPLES:
        raise InputError(f"{p}: {len(values)} samples (data lines); at least {MIN_SAMPLES} are needed")
    return np.array(values, dtype=np.float64)


def write_trace(path, trace: Trace) -> None:
    """Write a trace as CSV in SI units, every value to full precision (17 digits), atomically.

    The first line is the comment ``# snapff trace: one move, SI units``, then the header
    (``time [s],reference [m],error [m]`` and ``force [N]``, ``feedforward [N]`` when the
    trace has them). The file is written beside the target under a temporary name and moved
    into place (``os.replace``): a failure leaves the target as it was and no temporary file.
    An existing target keeps its permissions; a symbolic link is followed to the file it
    points to; a FIFO or device (``/dev/stdout``) is written through, never replaced.

    Parameters
    ----------
    path : str or os.PathLike
        The file to write (replaced if it exists).
    trace : Trace
        The trace to write; :func:`read_trace` gives it back bit for bit.

    Raises
    ------
    InputError
        ``trace`` is not a Trace, or the file cannot be written (naming why).
    """
    if not isinstance(trace, Trace):
        raise InputError(f"trace = {show(trace)} is not a snapff.Trace")
    write_table(path, TRACE, {k: getattr(trace, k) for k in TRACE.order})


def write_table(path, schema: _Schema, arrays: dict) -> None:
    """Write the columns of ``schema`` that ``arrays`` holds (not None) in SI, 17 digits,
    atomically (``_output.write_file``)."""
    names = [k for k in schema.order if arrays.get(k) is not None]
    header = ",".join(f"{k} [{schema.si[k]}]" for k in names)
    data = np.column_stack([arrays[k] for k in names])

    def write(f):
        f.write(schema.comment + "\n")
        np.savetxt(f, data, delimiter=",", header=header, comments="", fmt="%.17g")

    write_file(path, write)
