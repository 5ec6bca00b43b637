"""A measurement for identification: what a data logger records while the axis, in closed
loop, is excited at its plant input.

A CSV (the same rules as a trace, :mod:`snapff.trace`: UTF-8, ``#`` comments, a header of
columns with units, one line per sample, uniform time) with the columns

    time [s],excitation [N],force [N],position [m]

- ``time`` [s], [ms] or [us]: strictly increasing and uniform (every step within 1e-6 of the
  median; a gap or jitter is refused, naming the line);
- ``excitation`` [N]: the signal added at the plant input (``snapff excite`` writes one);
- ``force`` [N]: the total plant input, feedback plus excitation (plus any feedforward);
- ``position`` [m], [mm], [um] or [nm]: the measured position (as the controller sees it:
  with its noise and measurement delay).

Every value must be finite; at least 8 samples. :func:`write_measurement` writes SI to 17
digits, atomically, and :func:`read_measurement` reads it back bit for bit.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from .checks import show
from .errors import InputError
from .trace import _LENGTH, _TIME, _Schema, checked_record, read_table, write_table

__all__ = ["Measurement", "read_measurement", "write_measurement"]

MEASUREMENT = _Schema("a measurement",
                      {"time": _TIME, "excitation": {"n": 1.0}, "force": {"n": 1.0}, "position": _LENGTH},
                      {"time": "s", "excitation": "N", "force": "N", "position": "m"},
                      ("time", "excitation", "force", "position"), ("time", "excitation", "force", "position"),
                      "# snapff measurement: closed loop, excitation at the plant input, SI units")


@dataclass(frozen=True, eq=False)
class Measurement:
    """One closed-loop measurement, SI units; checked on construction as strictly as a file is read.

    Attributes
    ----------
    time : ndarray
        Sample instants [s], strictly increasing and uniform.
    excitation : ndarray
        The signal added at the plant input [N].
    force : ndarray
        The total plant input [N].
    position : ndarray
        The measured position [m].
    path : str
        The file it was read from; "" when built in Python.
    ts : float
        Sample time [s]: the record's span over its steps (every step within 1e-6 of it), as
        exact as the time column (a single step of ``k ts`` times is off by rounding).
    """

    time: np.ndarray
    excitation: np.ndarray
    force: np.ndarray
    position: np.ndarray
    path: str = ""
    ts: float = field(init=False)

    def __post_init__(self):
        arrays, _ = checked_record(self, MEASUREMENT)
        t = arrays["time"]
        ts = float((t[-1] - t[0]) / (t.size - 1))    # the span over the steps: one rounding, not a step's
        for name, a in arrays.items():
            object.__setattr__(self, name, a)
        object.__setattr__(self, "ts", ts)

    def __len__(self) -> int:
        return self.time.shape[0]


def read_measurement(path) -> Measurement:
    """Read a measurement CSV (see the module docstring), converted to SI.

    Parameters
    ----------
    path : str or os.PathLike
        The CSV file.

    Returns
    -------
    Measurement
        With ``path`` the file's name.

    Raises
    ------
    InputError
        As :func:`snapff.read_trace`: a bad or missing column or unit, a non-number, NaN,
        a gap or jitter (naming the line), fewer than 8 samples.
    """
    return read_table(path, MEASUREMENT, lambda p, a: Measurement(a["time"], a["excitation"], a["force"],
                                                                  a["position"], path=str(p)))


def write_measurement(path, measurement: Measurement) -> None:
    """Write a measurement as CSV in SI units, 17 digits, atomically (a failure leaves the
    target as it was; a link is followed, a FIFO or device written through).

    Parameters
    ----------
    path : str or os.PathLike
        The file to write (replaced if it exists).
    measurement : Measurement
        What to write; :func:`read_measurement` gives it back bit for bit.
    """
    if not isinstance(measurement, Measurement):
        raise InputError(f"measurement = {show(measurement)} is not a snapff.Measurement")
    write_table(path, MEASUREMENT, {k: getattr(measurement, k) for k in MEASUREMENT.order})
