"""Measured frequency responses: the FRF type, and its CSV files.

A CSV has a header line naming its columns with units, then one line per frequency:

    freq [Hz],real [m/N],imag [m/N]          or        freq [Hz],mag [m/N],phase [deg]

(``mag [dB]`` and ``phase [rad]`` are accepted too; lines starting with ``#`` are comments).
Two more columns are optional: ``std [m/N]``, the standard deviation of each line's
response, and ``coherence [-]`` (0 .. 1). A sampled FRF -- one measured at a servo rate,
the plant seen through the zero-order hold and the measurement delay -- says so in lines
before the header:

    ts [s],0.00025
    delay [samples],1

Fitting m and delta to an FRF is ``fit.py``'s (``fit_frf``); for a sampled one it fits through
the hold and the delay.
"""


from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ._csv import content_lines
from ._output import write_file
from . import _core
from .checks import as_real_array, check_int, check_real, show
from .errors import InputError

__all__ = ["FRF", "read_frf", "write_frf"]


@dataclass(frozen=True, eq=False)
class FRF:
    """A frequency response: ``freq_hz`` (strictly increasing, > 0) and complex ``response`` [m/N].

    Attributes
    ----------
    freq_hz : ndarray
        Frequencies [Hz].
    response : ndarray of complex
        P at each frequency [m/N].
    ts : float or None
        The sample time [s] of a sampled FRF (measured at a servo rate: the plant through the
        zero-order hold); every frequency is then below Nyquist, 0.5 / ts. None: continuous.
    delay : int
        The measurement delay [samples] the response includes (a sampled FRF only).
    std : ndarray or None
        Standard deviation of each line's response [m/N] (of the complex value: the real and
        imaginary parts each have std / sqrt(2)).
    coherence : ndarray or None
        Each line's coherence, 0 .. 1.
    """

    freq_hz: np.ndarray
    response: np.ndarray
    ts: float | None = None
    delay: int = 0
    std: np.ndarray | None = None
    coherence: np.ndarray | None = None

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
        if self.ts is not None:
            ts = check_real("ts", self.ts, lo=0, lo_open=True, unit="s")
            if not f[-1] < 0.5 / ts:
                raise InputError(f"freq_hz reaches {f[-1]!r} Hz, not below the Nyquist frequency 0.5 / ts = "
                                 f"{0.5 / ts:g} Hz of a sampled FRF (ts = {ts:g} s)")
            object.__setattr__(self, "ts", ts)
        delay = check_int("delay", self.delay, lo=0, hi=_core.MAX_DELAY, unit="samples")
        if delay and self.ts is None:
            raise InputError(f"delay = {delay} needs the sample time ts of a sampled FRF")
        object.__setattr__(self, "delay", delay)
        for name, lo, hi in (("std", 0.0, None), ("coherence", 0.0, 1.0)):
            value = getattr(self, name)
            if value is None:
                continue
            a = as_real_array(name, value)
            if a.shape != f.shape:
                raise InputError(f"{name} must have one value per frequency: shape {f.shape}, got {a.shape}")
            bad = ~(np.isfinite(a) & (a >= lo) & (a <= (math.inf if hi is None else hi)))
            if bad.any():
                i = int(np.flatnonzero(bad)[0])
                rng = f">= {lo:g}" + ("" if hi is None else f" and <= {hi:g}")
                raise InputError(f"{name}[{i}] = {show(float(a[i]))} is out of range: must be finite and {rng}")
            object.__setattr__(self, name, a)

    @property
    def sampled(self) -> bool:
        """Whether this is a sampled FRF (measured at a servo rate; ``ts`` known)."""
        return self.ts is not None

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

    @classmethod
    def from_discrete(cls, plant, freq_hz, delay: int = 0) -> "FRF":
        """The exact sampled response of a discrete plant, a measurement delay included:
        P(z) z^-delay at z = e^{j 2 pi f ts}.

        Parameters
        ----------
        plant : DiscretePlant
            The plant as sampled (``ModalPlant.discretize(ts)``).
        freq_hz : array_like
            Frequencies [Hz], strictly increasing, > 0 and below Nyquist.
        delay : int
            Measurement delay [samples].
        """
        f = np.asarray(freq_hz, dtype=np.float64)
        delay = check_int("delay", delay, lo=0, hi=_core.MAX_DELAY, unit="samples")
        shift = np.exp(-2j * np.pi * f * plant.ts * delay)
        return cls(f, plant.frf(f) * shift, ts=plant.ts, delay=delay)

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
        return FRF(self.freq_hz, self.response * (1 + relative * n), self.ts, self.delay,
                   None if self.std is None else np.hypot(self.std, relative * math.sqrt(2) * np.abs(self.response)))


_COLUMNS = {"freq": ("freq", "frequency", "f"), "real": ("real", "re"), "imag": ("imag", "im"),
            "mag": ("mag", "magnitude", "abs"), "phase": ("phase", "angle", "arg"),
            "std": ("std", "sigma"), "coherence": ("coherence", "coh")}
_UNITS = {"freq": ("hz",), "real": ("m/n",), "imag": ("m/n",), "mag": ("m/n", "db"), "phase": ("deg", "rad"),
          "std": ("m/n",), "coherence": ("-", "")}
#: The lines before the header of a sampled FRF: name -> (unit, check)
_META = {"ts": "s", "delay": "samples"}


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
                             "imag [m/N], mag [m/N] or [dB], phase [deg] or [rad], std [m/N], coherence [-])")
        if unit not in _UNITS[key]:
            raise InputError(f"{path}: line {lineno}: column {text!r} needs a unit in brackets, one of "
                             + ", ".join(f"[{u}]" for u in _UNITS[key]))
        cols.append((key, unit))
    keys = [k for k, _ in cols]
    if len(set(keys)) != len(keys):
        raise InputError(f"{path}: line {lineno}: a column appears twice")
    base = sorted(k for k in keys if k not in ("std", "coherence"))
    if base not in (sorted(["freq", "real", "imag"]), sorted(["freq", "mag", "phase"])):
        raise InputError(f"{path}: line {lineno}: columns {keys} must be freq + real + imag, or freq + mag + phase "
                         "(and std, coherence if given)")
    return cols


def read_frf(path, *, dataset: int | None = None, ts: float | None = None, delay: int = 0) -> FRF:
    """Read an FRF: a CSV (see the module docstring for the format), or a Universal File
    Format file's dataset 58 (the FRF a modal-analysis system exports; ``.uff`` / ``.unv``, or
    any file that starts as one), read through pyuff.

    A UFF FRF may be a receptance (displacement / force), a mobility (velocity / force) or an
    accelerance (acceleration / force), as its dataset says (record 9's specific data type 8,
    11 or 12 over record 10's 13); it is turned into the receptance P [m/N] snapff fits
    (mobility / (j w), accelerance / -(w^2)). The file's units must be SI (no dataset 164, or
    one that says SI); the abscissa is frequency [Hz].

    Parameters
    ----------
    path : str or os.PathLike
        The file.
    dataset : int, optional
        Which of a UFF file's FRF datasets (0-based, in file order); needed when it has more
        than one.
    ts, delay : optional
        For a UFF file (which does not say so itself): the sample time [s] and measurement
        delay [samples] of a sampled FRF. A CSV says them in its header lines.

    Returns
    -------
    FRF

    Raises
    ------
    InputError
        Unknown or unit-less columns, a non-numeric or NaN value (naming the line), too few
        points, frequencies not strictly increasing; for UFF: no FRF dataset, several and no
        ``dataset``, a response type that is not displacement, velocity or acceleration per
        force, units that are not SI.
    """
    if _is_uff(path):
        return _read_uff(path, dataset, ts, delay)
    if dataset is not None or ts is not None or delay:
        raise InputError(f"{path}: dataset, ts and delay go with UFF files; a CSV gives ts and delay in its "
                         "header lines")
    p, content = content_lines(path, "freq [Hz],real [m/N],imag [m/N]")
    meta = {}
    while content and content[0][1].split(",")[0].partition("[")[0].strip().lower() in _META:
        lineno, ln = content.pop(0)
        meta.update(_parse_meta(ln, p, lineno, meta))
    if not content:
        raise InputError(f"{p}: no header line after the ts / delay lines (freq [Hz],real [m/N],imag [m/N])")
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
        for key in ("std", "coherence"):
            if key in vals:
                v = vals[key][0]
                if not (v >= 0 and (key == "std" or v <= 1)):
                    raise InputError(f"{p}: line {lineno}: {key} = {v!r} must be "
                                     + (">= 0 [m/N]" if key == "std" else "within 0 .. 1"))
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
        rows.append((f, z, vals.get("std", (0.0,))[0], vals.get("coherence", (0.0,))[0]))
    if len(rows) < 8:
        raise InputError(f"{p}: {len(rows)} data lines; at least 8 are needed")
    f = np.array([r[0] for r in rows])
    keys = {k for k, _ in cols}
    ts = meta.get("ts")
    if ts is not None and not f[-1] < 0.5 / ts:
        raise InputError(f"{p}: freq reaches {f[-1]!r} Hz, not below the Nyquist frequency {0.5 / ts:g} Hz "
                         f"of its ts = {ts!r} s")
    return FRF(f, np.array([r[1] for r in rows]), ts, meta.get("delay", 0),
               np.array([r[2] for r in rows]) if "std" in keys else None,
               np.array([r[3] for r in rows]) if "coherence" in keys else None)


def _is_uff(path) -> bool:
    """A UFF file: its name says so, or its first line that is not blank is -1."""
    if str(path).lower().endswith((".uff", ".unv")):
        return True
    try:
        with open(path, "rb") as f:
            head = f.read(256)
    except OSError:
        return False
    first = next((ln.strip() for ln in head.splitlines() if ln.strip()), b"")
    return first == b"-1"


#: UFF specific data types of a response (record 9) and what turns it into displacement.
_UFF_RESPONSE = {8: ("displacement", 0), 11: ("velocity", 1), 12: ("acceleration", 2)}


def _read_uff(path, dataset, ts, delay) -> FRF:
    try:
        import pyuff
    except ImportError:  # pragma: no cover - a dependency of snapff
        raise InputError(f"{path}: reading UFF files needs pyuff (pip install pyuff)") from None
    try:
        sets = pyuff.UFF(str(path)).read_sets()
    except Exception as exc:   # noqa: BLE001 - whatever pyuff makes of a bad file, one message
        raise InputError(f"{path}: not a readable Universal File Format file ({type(exc).__name__}: "
                         f"{str(exc)[:120]})") from None
    sets = [sets] if isinstance(sets, dict) else list(sets)
    for u in sets:
        if u.get("type") == 164 and u.get("units_code", 1) != 1:
            raise InputError(f"{path}: its units (dataset 164, units code {u.get('units_code')}) are not SI; "
                             "export the FRF in SI units (m, N, s)")
    frfs = [u for u in sets if u.get("type") == 58 and u.get("func_type") == 4]
    if not frfs:
        raise InputError(f"{path}: no FRF in it (a dataset 58 of function type 4); "
                         f"it holds datasets {sorted({u.get('type') for u in sets})}")
    if dataset is None:
        if len(frfs) > 1:
            raise InputError(f"{path}: {len(frfs)} FRF datasets; say which with dataset= (0 .. {len(frfs) - 1})")
        dataset = 0
    dataset = check_int("dataset", dataset, lo=0, hi=len(frfs) - 1)
    u = frfs[dataset]
    num, den = u.get("ordinate_spec_data_type"), u.get("orddenom_spec_data_type")
    if num not in _UFF_RESPONSE or den != 13:
        raise InputError(f"{path}: dataset {dataset} is response type {num} over {den}; snapff reads displacement "
                         "(8), velocity (11) or acceleration (12) over excitation force (13)")
    try:
        f = np.asarray(u["x"], dtype=np.float64).ravel()
        h = np.asarray(u["data"], dtype=np.complex128).ravel()
    except (KeyError, TypeError, ValueError):
        raise InputError(f"{path}: dataset {dataset} has no readable frequency and response data") from None
    if f.shape != h.shape:
        raise InputError(f"{path}: dataset {dataset} has {f.size} frequencies and {h.size} response values")
    keep = f > 0                      # a line at 0 Hz carries no receptance of a double integrator
    f, h = f[keep], h[keep]
    jw = 2j * np.pi * f
    p = h / jw ** _UFF_RESPONSE[num][1]
    return FRF(f, p, ts, delay)


def _parse_meta(line: str, path, lineno: int, seen: dict) -> dict:
    """One ``ts [s],VALUE`` or ``delay [samples],VALUE`` line before the header."""
    parts = [x.strip() for x in line.split(",")]
    name, _, unit = parts[0].partition("[")
    name, unit = name.strip().lower(), unit.rstrip("]").strip().lower()
    if unit != _META[name]:
        raise InputError(f"{path}: line {lineno}: {parts[0]!r} needs the unit [{_META[name]}]: "
                         f"'{name} [{_META[name]}],VALUE'")
    if len(parts) != 2 or name in seen:
        raise InputError(f"{path}: line {lineno}: expected one '{name} [{_META[name]}],VALUE' line")
    try:
        v = float(parts[1])
    except ValueError:
        raise InputError(f"{path}: line {lineno}: {name} = {parts[1]!r} is not a number") from None
    if name == "ts":
        if not (math.isfinite(v) and v > 0):
            raise InputError(f"{path}: line {lineno}: ts = {parts[1]} is out of range: must be finite and > 0 [s]")
        return {"ts": v}
    if not (v.is_integer() and 0 <= v <= _core.MAX_DELAY):
        raise InputError(f"{path}: line {lineno}: delay = {parts[1]} is out of range: must be a whole number "
                         f"0 .. {_core.MAX_DELAY} [samples]")
    return {"delay": int(v)}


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
    if not isinstance(frf, FRF):
        raise InputError(f"frf = {show(frf)} is not a snapff.FRF")
    if form not in ("reim", "magphase"):
        raise InputError(f"form = {form!r} is not one of 'reim', 'magphase'")
    write_file(path, lambda f: _write_csv(f, frf, form))


def frf_text(frf: FRF, *, form: str = "reim") -> str:
    """The CSV text :func:`write_frf` writes."""
    import io

    buf = io.StringIO()
    _write_csv(buf, frf, form)
    return buf.getvalue()


def _write_csv(f, frf: FRF, form: str) -> None:
    if form == "reim":
        cols = [frf.freq_hz, frf.response.real, frf.response.imag]
        header = "freq [Hz],real [m/N],imag [m/N]"
    elif form == "magphase":
        cols = [frf.freq_hz, np.abs(frf.response), np.degrees(np.angle(frf.response))]
        header = "freq [Hz],mag [m/N],phase [deg]"
    else:
        raise InputError(f"form = {form!r} is not one of 'reim', 'magphase'")
    if frf.std is not None:
        cols.append(frf.std)
        header += ",std [m/N]"
    if frf.coherence is not None:
        cols.append(frf.coherence)
        header += ",coherence [-]"
    if frf.ts is not None:
        header = f"ts [s],{frf.ts!r}\ndelay [samples],{frf.delay}\n" + header
    np.savetxt(f, np.column_stack(cols), delimiter=",", header=header, comments="", fmt="%.17g")
