"""Measured frequency responses: the FRF type, and its CSV files.

A CSV has a header line naming its columns with units, then one line per frequency:

    freq [Hz],real [m/N],imag [m/N]          or        freq [Hz],mag [m/N],phase [deg]

(``mag [dB]`` and ``phase [rad]`` are accepted too; lines starting with ``#`` are comments).
Fitting m and delta to an FRF is ``fit.py``'s (``fit_frf``).
"""


from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ._csv import content_lines
from ._output import write_file
from .checks import as_real_array, show
from .errors import InputError

__all__ = ["FRF", "read_frf", "write_frf"]


@dataclass(frozen=True, eq=False)
class FRF:
    """A frequency response: ``freq_hz`` (strictly increasing, > 0) and complex ``response`` [m/N]."""

    freq_hz: np.ndarray
    response: np.ndarray

    def __post_init__(self):
        f = as_real_array("freq_hz", self.freq_hz, "Hz")
        if self.response is None or isinstance(self.response, (str, bytes)):
            raise InputError(f"response = {show(self.response)} is not an array of complex numbers [m/N]")
        try:
            p = np.asarray(self.response, dtype=np.complex128)
        except (TypeError, ValueError, OverflowError):
            raise InputError(f"response = {show(self.response)} is not an array of complex numbers [m/N]") from None
        if f.ndim != 1 or p.shape != f.shape:
            raise InputError(f"freq_hz and response must be 1-D of one length; got {f.shape} and {p.shape}")
        if f.size < 8:
            raise InputError(f"FRF has {f.size} points; at least 8 are needed")
        if not np.all(np.isfinite(f)) or not np.all(np.isfinite(p)):
            raise InputError("FRF contains NaN or infinite values")
        if np.any(f <= 0):
            raise InputError(f"freq_hz must be > 0 [Hz]; got {f[f <= 0][0]!r}")
        if np.any(np.diff(f) <= 0):
            i = int(np.flatnonzero(np.diff(f) <= 0)[0])
            raise InputError(f"freq_hz must increase strictly; freq_hz[{i + 1}] = {f[i + 1]!r} after {f[i]!r}")
        object.__setattr__(self, "freq_hz", f)
        object.__setattr__(self, "response", p)

    @classmethod
    def from_plant(cls, plant, freq_hz) -> "FRF":
        """The exact response of a model at given frequencies.

        Parameters
        ----------
        plant : ModalPlant or DiscretePlant
            Anything with ``.frf(freq_hz)`` returning the complex response [m/N].
        freq_hz : array_like
            Frequencies [Hz], strictly increasing and > 0.
        """
        f = np.asarray(freq_hz, dtype=np.float64)
        return cls(f, plant.frf(f))

    def with_noise(self, relative: float, seed=None) -> "FRF":
        """A copy with complex noise: P (1 + relative (n1 + j n2)), n1, n2 standard normal.

        Parameters
        ----------
        relative : float
            Standard deviation of the real and of the imaginary part of the noise, relative to
            |P| (0.01: 1 %).
        seed : int or numpy.random.Generator, optional
            Seed of the noise (``numpy.random.default_rng(seed)``).
        """
        rng = np.random.default_rng(seed)
        n = rng.standard_normal(self.freq_hz.size) + 1j * rng.standard_normal(self.freq_hz.size)
        return FRF(self.freq_hz, self.response * (1 + relative * n))


_COLUMNS = {"freq": ("freq", "frequency", "f"), "real": ("real", "re"), "imag": ("imag", "im"),
            "mag": ("mag", "magnitude", "abs"), "phase": ("phase", "angle", "arg")}
_UNITS = {"freq": ("hz",), "real": ("m/n",), "imag": ("m/n",), "mag": ("m/n", "db"), "phase": ("deg", "rad")}


def _parse_header(line: str, path, lineno: int = 1):
    if ";" in line and "," not in line:
        raise InputError(f"{path}: line {lineno}: the columns are semicolon-separated; use commas "
                         "(freq [Hz],real [m/N],imag [m/N])")
    cols = []
    for raw in line.split(","):
        text = raw.strip()
        name, _, unit = text.partition("[")
        name = name.strip().lower()
        unit = unit.rstrip("]").strip().lower() if unit else ""
        key = next((k for k, names in _COLUMNS.items() if name in names), None)
        if key is None:
            raise InputError(f"{path}: line {lineno}: unknown column {text!r} (allowed: freq [Hz], real [m/N], "
                             "imag [m/N], mag [m/N] or [dB], phase [deg] or [rad])")
        if unit not in _UNITS[key]:
            raise InputError(f"{path}: line {lineno}: column {text!r} needs a unit in brackets, one of "
                             + ", ".join(f"[{u}]" for u in _UNITS[key]))
        cols.append((key, unit))
    keys = [k for k, _ in cols]
    if len(set(keys)) != len(keys):
        raise InputError(f"{path}: line {lineno}: a column appears twice")
    if sorted(keys) not in (sorted(["freq", "real", "imag"]), sorted(["freq", "mag", "phase"])):
        raise InputError(f"{path}: line {lineno}: columns {keys} must be freq + real + imag, or freq + mag + phase")
    return cols


def read_frf(path) -> FRF:
    """Read an FRF CSV (see the module docstring for the format).

    Parameters
    ----------
    path : str or os.PathLike
        The CSV file.

    Returns
    -------
    FRF

    Raises
    ------
    InputError
        Unknown or unit-less columns, a non-numeric or NaN value (naming the line), too few
        points, frequencies not strictly increasing.
    """
    p, content = content_lines(path, "freq [Hz],real [m/N],imag [m/N]")
    head_line, head = content[0]
    cols = _parse_header(head, p, head_line)
    rows = []
    prev_f = -math.inf
    for lineno, ln in content[1:]:
        parts = [x.strip() for x in ln.split(",")]
        if len(parts) != len(cols):
            raise InputError(f"{p}: line {lineno}: {len(parts)} values, expected {len(cols)}")
        vals = {}
        for (key, unit), txt in zip(cols, parts):
            try:
                v = float(txt)
            except ValueError:
                raise InputError(f"{p}: line {lineno}: {key} = {txt!r} is not a number") from None
            if not math.isfinite(v):
                raise InputError(f"{p}: line {lineno}: {key} = {txt} is not finite")
            vals[key] = (v, unit)
        f, _ = vals["freq"]
        if f <= 0:
            raise InputError(f"{p}: line {lineno}: freq = {f!r} must be > 0 [Hz]")
        if f <= prev_f:
            raise InputError(f"{p}: line {lineno}: freq = {f!r} does not increase (previous {prev_f!r})")
        prev_f = f
        if "real" in vals:
            z = complex(vals["real"][0], vals["imag"][0])
        else:
            mag, mu = vals["mag"]
            ph, pu = vals["phase"]
            try:
                mag = 10 ** (mag / 20) if mu == "db" else mag
            except OverflowError:
                raise InputError(f"{p}: line {lineno}: mag = {mag!r} dB is out of range (above 6000 dB)") from None
            if mu != "db" and mag < 0:
                raise InputError(f"{p}: line {lineno}: mag = {mag!r} must be >= 0 [m/N]")
            z = mag * np.exp(1j * (np.radians(ph) if pu == "deg" else ph))
        rows.append((f, z))
    if len(rows) < 8:
        raise InputError(f"{p}: {len(rows)} data lines; at least 8 are needed")
    f = np.array([r[0] for r in rows])
    return FRF(f, np.array([r[1] for r in rows]))


def write_frf(path, frf: FRF, *, form: str = "reim") -> None:
    """Write an FRF as CSV, every value to full precision (17 digits).

    Parameters
    ----------
    path : str or os.PathLike
        The file to write (replaced if it exists), atomically: a failure leaves no file. A
        symbolic link is followed; a FIFO or device is written through, never replaced.
    frf : FRF
        The response to write.
    form : {"reim", "magphase"}
        Columns real, imag [m/N], or mag [m/N], phase [deg].
    """
    if form == "reim":
        data = np.column_stack([frf.freq_hz, frf.response.real, frf.response.imag])
        header = "freq [Hz],real [m/N],imag [m/N]"
    elif form == "magphase":
        data = np.column_stack([frf.freq_hz, np.abs(frf.response), np.degrees(np.angle(frf.response))])
        header = "freq [Hz],mag [m/N],phase [deg]"
    else:
        raise InputError(f"form = {form!r} is not one of 'reim', 'magphase'")
    write_file(path, lambda f: np.savetxt(f, data, delimiter=",", header=header, comments="", fmt="%.17g"))
