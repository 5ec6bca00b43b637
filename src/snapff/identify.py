"""From the machine's own data to an FRF: the excitation, a simulated measurement, and the
estimate of the plant from a closed-loop measurement.

The measurement is closed loop: the feedback runs, an excitation e is added at the plant
input, and the logger records e, the plant's input u and the measured position y. Feedback
makes u depend on the noise on y, so y / u alone (the direct method) is biased where the loop
is active. The excitation is known and independent of the noise: it is the instrument, and
the plant is P = (y/e) / (u/e), the indirect method, unbiased by the feedback and the sensor
noise.

- **Periodic excitation** (``multisine``, what ``snapff excite`` writes): every period is the
  same, so the spectra of each period are averaged, Y and U at each excited line, and
  P = mean(Y) / mean(U). The leading periods the loop's transient still shows in are found
  and dropped. No window, no leakage: each line is exactly one DFT bin of a period. Each
  line's standard deviation comes from the spread over the periods; its coherence is
  |mean Y|^2 / mean |Y|^2.
- **Non-periodic excitation** (random noise, a sweep from another tool): the local
  polynomial method (Pintelon and Schoukens, System Identification, 2nd ed., ch. 7): the DFT
  of the whole record, and around each line a window of ``2 n + 1`` bins where Y and U are
  each G(k + r) E(k + r) + T(k + r), the response G and the transient (leakage) T each a
  polynomial of degree 2 in r; the least squares gives G at the centre bin and, from its
  residual, the noise level. The transient term takes the leakage a window would smear: the
  estimate is leakage-free. Plain Welch H1 (Hann windows, S_ye / S_ue) is there as the
  baseline (``method="h1"``).

The FRF knows its sample time and the measurement delay: it is the plant seen through the
zero-order hold and the delay, which :func:`snapff.fit_frf` fits through.
"""

from __future__ import annotations

import math
import warnings
from dataclasses import dataclass

import numpy as np

from .checks import as_real_array, check_choice, check_int, check_real, check_signal, show
from .errors import InputError, SnapffWarning
from .feedforward import inverse_expansion
from .frf import FRF
from .measurement import Measurement
from .memory import check_memory

__all__ = ["Excitation", "multisine", "simulate_measurement", "identify", "Identification", "axis_excitation",
           "identify_axis", "identify_demo"]


@dataclass(frozen=True, eq=False)
class Excitation:
    """A periodic excitation, played at the servo rate.

    Attributes
    ----------
    signal : ndarray
        The force [N], a whole number of periods.
    ts : float
        Sample time [s].
    period : int
        Samples per period.
    freq_hz : ndarray
        The excited lines [Hz] (multiples of 1 / (period ts)).
    """

    signal: np.ndarray
    ts: float
    period: int
    freq_hz: np.ndarray

    def __post_init__(self):
        object.__setattr__(self, "signal", check_signal("signal", self.signal, unit="N"))
        object.__setattr__(self, "ts", check_real("ts", self.ts, lo=0, lo_open=True, unit="s"))
        period = check_int("period", self.period, lo=16, unit="samples")
        if self.signal.size % period or self.signal.size // period < 2:
            raise InputError(f"signal has {self.signal.size} samples: not a whole number (>= 2) of periods of "
                             f"{period} samples")
        object.__setattr__(self, "period", period)
        f = as_real_array("freq_hz", self.freq_hz, "Hz")
        if f.ndim != 1 or f.size < 1 or not np.all(np.isfinite(f)) or np.any(f <= 0):
            raise InputError(f"freq_hz must be the excited lines, finite and > 0 [Hz]; got {show(self.freq_hz)}")
        object.__setattr__(self, "freq_hz", f)

    @property
    def time(self) -> np.ndarray:
        """Sample instants k ts [s]."""
        return np.arange(self.signal.size) * self.ts

    @property
    def crest_factor(self) -> float:
        """peak / rms."""
        return float(np.max(np.abs(self.signal)) / np.sqrt(np.mean(self.signal ** 2)))


def multisine(ts: float, *, period_s: float = 1.0, periods: int = 10, band=None, rms: float | None = None,
              peak: float | None = None, seed: int = 0, iterations: int = 200) -> Excitation:
    """A random-phase multisine with its crest factor minimised: equal amplitudes on every line
    of the band, the phases from ``seed`` and then improved by iterative clipping (the time
    signal clipped, its phases kept, the amplitudes restored: the crest factor falls from about
    3 to about 1.5).

    Parameters
    ----------
    ts : float
        Sample time [s].
    period_s : float
        Length of one period [s]: the lines are its multiples of 1 / period_s (rounded to whole
        samples).
    periods : int
        Periods, >= 2 (the first may be lost to the loop's transient).
    band : (float, float), optional
        Lines from .. to [Hz]; default the first line to 0.95 of Nyquist.
    rms, peak : float, optional
        The amplitude [N], one of them (default peak = 1 N).
    seed : int
        The phases' seed.
    iterations : int
        Clipping iterations.
    """
    ts = check_real("ts", ts, lo=0, lo_open=True, unit="s")
    n = int(round(check_real("period_s", period_s, lo=0, lo_open=True, unit="s") / ts))
    if n < 16:
        raise InputError(f"period_s = {period_s!r} s is {n} samples at ts = {ts!r} s; at least 16 are needed")
    periods = check_int("periods", periods, lo=2, hi=1_000_000)
    check_memory(f"a multisine of {periods} periods of {n} samples", n * periods, arrays=2)
    df = 1.0 / (n * ts)
    nyq = 0.5 / ts
    if band is not None and (not isinstance(band, (tuple, list, np.ndarray)) or len(band) != 2):
        raise InputError(f"band = {show(band)} must be (lo, hi) [Hz]")
    lo, hi = (df, 0.95 * nyq) if band is None else (
        check_real("band lo", band[0], lo=0, lo_open=True, unit="Hz"),
        check_real("band hi", band[1], lo=0, lo_open=True, unit="Hz"))
    if not lo < hi:
        raise InputError(f"band = ({lo:g}, {hi:g}) Hz is empty: lo must be below hi")
    if not hi < nyq:
        raise InputError(f"band hi = {hi:g} Hz is not below the Nyquist frequency {nyq:g} Hz (ts = {ts:g} s)")
    k = np.arange(max(1, math.ceil(lo / df - 1e-9)), min(n // 2 - (n % 2 == 0), math.floor(hi / df + 1e-9)) + 1)
    if k.size < 1:
        raise InputError(f"band {lo:g} .. {hi:g} Hz holds no line of a {n * ts:g} s period (lines every {df:g} Hz)")
    if rms is not None and peak is not None:
        raise InputError("give rms or peak, not both")
    rng = np.random.default_rng(check_int("seed", seed, lo=0))
    phase = rng.uniform(0, 2 * np.pi, k.size)
    spec = np.zeros(n // 2 + 1, complex)

    def signal(ph):
        spec[k] = np.exp(1j * ph)
        return np.fft.irfft(spec, n)

    x = signal(phase)
    best, best_cf = x, np.max(np.abs(x)) / np.sqrt(np.mean(x * x))
    for _ in range(check_int("iterations", iterations, lo=0, hi=100_000)):
        clipped = np.clip(x, -0.85 * np.max(np.abs(x)), 0.85 * np.max(np.abs(x)))
        phase = np.angle(np.fft.rfft(clipped)[k])
        x = signal(phase)
        cf = np.max(np.abs(x)) / np.sqrt(np.mean(x * x))
        if cf < best_cf:
            best, best_cf = x, cf
    if rms is not None:
        scale = check_real("rms", rms, lo=0, lo_open=True, unit="N") / np.sqrt(np.mean(best * best))
    else:
        scale = (1.0 if peak is None else check_real("peak", peak, lo=0, lo_open=True, unit="N")) / np.max(np.abs(best))
    one = best * scale
    return Excitation(np.tile(one, periods), ts, n, k * df)


def simulate_measurement(plant, controller, excitation, *, ts: float | None = None, delay: int = 0,
                         noise_std: float = 0.0, seed=None, quantization=None, force_limit=None) -> Measurement:
    """The measurement a logger would record on a simulated machine in closed loop: the
    excitation added at the plant input (the reference at rest), the plant input and the
    measured position (with the simulator's sensor noise, quantisation and delay).

    Parameters
    ----------
    plant : ModalPlant, DiscretePlant or LTI
        The machine.
    controller : Controller
        Its feedback.
    excitation : Excitation or array_like
        The force added at the plant input [N].
    ts : float, optional
        Sample time [s] (the excitation's, or the controller's).
    delay, noise_std, seed, quantization, force_limit
        As :func:`snapff.simulate`.
    """
    from .feedback import Controller
    from .simulate import simulate

    if not isinstance(controller, Controller):
        raise InputError(f"controller = {show(controller)} is not a snapff.Controller")
    e = excitation.signal if isinstance(excitation, Excitation) else check_signal("excitation", excitation, unit="N")
    ts = controller.ts if ts is None else ts
    res = simulate(plant, controller, np.zeros(e.size), e, ts=ts, delay=delay, noise_std=noise_std, seed=seed,
                   quantization=quantization, force_limit=force_limit, signals=("measured_error", "control"))
    return Measurement(np.arange(e.size) * ts, e, res.control, -res.measured_error)


def _period(e: np.ndarray) -> int | None:
    """The excitation's period [samples] if it repeats (to 1e-9 of its peak) at least twice."""
    n = e.size
    peak = float(np.max(np.abs(e)))
    if not peak > 0:
        return None
    spec = np.fft.rfft(e - e.mean(), 2 * n)
    lags = np.arange(n // 2 + 1)
    acf = np.fft.irfft(spec * np.conj(spec))[:n // 2 + 1] / (n - lags)    # per overlapping sample
    for p in np.flatnonzero(acf[8:] > 0.9 * acf[0]) + 8:
        p = int(p)
        if n // p >= 2 and np.max(np.abs(e[p:] - e[:-p])) <= 1e-9 * peak:
            return p
    return None


def identify(measurement: Measurement, *, delay: int = 0, band=None, method: str = "auto",
             window: int = 10) -> FRF:
    """The plant's sampled FRF from a closed-loop measurement (the module docstring's methods).

    Parameters
    ----------
    measurement : Measurement
        The record: excitation, plant input, measured position.
    delay : int
        The measurement delay [samples] the position lags by (the axis file's
        ``simulation.delay``); the FRF carries it, and the fit takes it out.
    band : (float, float), optional
        Keep the lines in this band [Hz]; default every excited line.
    method : {"auto", "periodic", "lpm", "h1"}
        "auto": "periodic" when the excitation repeats at least twice, else "lpm".
    window : int
        The local polynomial method's half window n: 2 n + 1 bins around each line (its
        estimates every 2 n + 1 bins, each from its own bins).

    Returns
    -------
    FRF
        Sampled (``ts``, ``delay``), with each line's ``std`` and ``coherence``.

    Raises
    ------
    InputError
        No excitation (zero), an excitation the force does not contain (it was not added at
        the plant input), a periodic excitation of fewer than two clean periods, too few lines.
    """
    if not isinstance(measurement, Measurement):
        raise InputError(f"measurement = {show(measurement)} is not a snapff.Measurement")
    check_choice("method", method, ("auto", "periodic", "lpm", "h1"))
    delay = check_int("delay", delay, lo=0, hi=62, unit="samples")
    e, u, y, ts = measurement.excitation, measurement.force, measurement.position, measurement.ts
    check_memory(f"the spectra of a measurement of {e.size} samples", e.size, arrays=12)
    e_peak = float(np.max(np.abs(e)))
    where = f"{measurement.path}: " if measurement.path else ""
    if not e_peak > 0:
        raise InputError(f"{where}the excitation [N] column is zero: nothing excites the plant (was it recorded?)")
    # the force holds the excitation: u - e is the feedback's part, which must not be e itself
    # nor contain it with another gain (then e was not added at the plant input)
    g = float(np.dot(u, e) / np.dot(e, e))
    if not 0.05 < g < 20:
        raise InputError(f"the force column holds the excitation with a gain of {g:.3g}: the excitation "
                         "is not the signal added at the plant input (or force and excitation are swapped)")
    # a saturated force: the actuator's limit held over several samples (a loop at its limit
    # is not linear; the FRF would be wrong, not noisy)
    u_peak = float(np.max(np.abs(u)))
    at = np.abs(u) >= u_peak * (1 - 1e-12)
    flat = at[:-2] & at[1:-1] & at[2:]                # three samples in a row at the peak: a clipped top
    if flat.any():
        k = int(np.flatnonzero(flat)[0])
        raise InputError(f"the force saturates: it stays at its largest value {u_peak:g} N from sample {k} "
                         f"(time {measurement.time[k]:g} s) on (an actuator limit): the loop is not linear there; "
                         "lower the excitation")
    period = _period(e) if method in ("auto", "periodic") else None
    if method == "periodic" and period is None:
        raise InputError("method='periodic': the excitation does not repeat at least twice in the record")
    if period is not None and method != "h1":
        f, p, std, coh = _periodic(e, u, y, ts, period)
    elif method == "h1":
        f, p, std, coh = _h1(e, u, y, ts)
    else:
        f, p, std, coh = _lpm(e, u, y, ts, check_int("window", window, lo=2, hi=1000))
    if band is not None:
        if not isinstance(band, (tuple, list, np.ndarray)) or len(band) != 2:
            raise InputError(f"band = {show(band)} must be (lo, hi) [Hz]")
        lo = check_real("band lo", band[0], lo=0, unit="Hz")
        hi = check_real("band hi", band[1], lo=lo, lo_open=True, unit="Hz")
        keep = (f >= lo) & (f <= hi)
        if np.count_nonzero(keep) < 8:
            raise InputError(f"{where}band {lo:g} .. {hi:g} Hz holds {np.count_nonzero(keep)} of the measurement's "
                             f"{f.size} excited lines ({f[0]:g} .. {f[-1]:g} Hz); at least 8 are needed")
        f, p, std, coh = f[keep], p[keep], std[keep], coh[keep]
    if f.size < 8:
        raise InputError(f"{where}the measurement gives {f.size} excited lines; at least 8 are needed (a longer "
                         "period, a wider band)")
    return FRF(f, p, ts, delay, std, np.clip(coh, 0.0, 1.0))


def _periodic(e, u, y, ts, period):
    """Average over the periods; the leading ones the transient is still in dropped."""
    m = e.size // period
    if m < 3:
        raise InputError(f"the measurement holds {m} periods of {period} samples: at least 3 are needed (the "
                         "first may hold the loop's transient; at least two clean periods to average and to "
                         "see the noise by)")
    E = np.fft.rfft(e[:m * period].reshape(m, period), axis=1)
    lines = np.flatnonzero(np.abs(E[-1]) > 1e-6 * np.max(np.abs(E[-1])))
    lines = lines[(lines > 0) & (lines < period / 2)]
    U = np.fft.rfft(u[:m * period].reshape(m, period), axis=1)[:, lines]
    Y = np.fft.rfft(y[:m * period].reshape(m, period), axis=1)[:, lines]
    # the transient: a leading period whose spectra differ from the last half's mean by more
    # than the spread among the last half (4 sigma on the average over the lines)
    late = slice(m // 2, m)
    spread = np.mean(np.abs(Y[late] - Y[late].mean(axis=0)) ** 2) + 1e-300
    first = 0
    while first < m - 2 and np.mean(np.abs(Y[first] - Y[late].mean(axis=0)) ** 2) > 16 * spread:
        first += 1
    Y, U = Y[first:], U[first:]
    k = Y.shape[0]
    if k < 2:
        raise InputError(f"the measurement holds {m} periods of {period} samples and {first} of them are the "
                         "loop's transient: at least two clean periods are needed (measure longer)")
    ym, um = Y.mean(axis=0), U.mean(axis=0)
    p = ym / um
    # the variance of the ratio, to first order, from the spread over the periods
    dy, du = Y - ym, U - um
    vy = np.sum(np.abs(dy) ** 2, axis=0) / (k - 1) / k
    vu = np.sum(np.abs(du) ** 2, axis=0) / (k - 1) / k
    cyu = np.sum(dy * np.conj(du), axis=0) / (k - 1) / k
    var = np.abs(p) ** 2 * (vy / np.abs(ym) ** 2 + vu / np.abs(um) ** 2 - 2 * np.real(cyu / (ym * np.conj(um))))
    coh = np.abs(ym) ** 2 / np.mean(np.abs(Y) ** 2, axis=0)
    return lines / (period * ts), p, np.sqrt(np.maximum(var, 0.0)), coh


#: The degree of the local polynomial of the response G (the transient's is 2): 4 keeps the
#: bias at a resonance of damping 0.005 below 1e-6 of the response where degree 2 leaves 3e-4
#: (n = 10 at 0.05 Hz bins).
_G_DEGREE = 4


def _lpm(e, u, y, ts, n):
    """The local polynomial method on the whole record's DFT, one estimate every 2 n + 1 bins."""
    N = e.size
    E, U, Y = (np.fft.rfft(x) for x in (e, u, y))
    w = 2 * n + 1
    centres = np.arange(n + 1, E.size - n - 1, w)
    r = np.arange(-n, n + 1)
    idx = centres[:, None] + r[None, :]                     # (lines, w)
    Ew = E[idx]
    # regressors per line: G as a polynomial of degree _G_DEGREE in r times E, T of degree 2
    rs = r / n                                               # scaled: a well-conditioned basis
    K = np.stack([rs ** j * Ew for j in range(_G_DEGREE + 1)] + [rs ** j + 0j * Ew for j in range(3)], axis=2)
    rhs = np.stack([Y[idx], U[idx]], axis=2)                 # (L, w, 2)
    Q, R = np.linalg.qr(K)
    coef = np.linalg.solve(R, np.einsum("lwi,lwj->lij", np.conj(Q), rhs))   # (L, 6, 2)
    res = rhs - np.einsum("lwi,lij->lwj", K, coef)
    dof = w - K.shape[2]
    C = np.einsum("lwi,lwj->lij", res, np.conj(res)) / dof   # noise covariance of (Y, U) per bin (L, 2, 2)
    Ri = np.linalg.inv(R)
    s00 = np.sum(np.abs(Ri[:, 0, :]) ** 2, axis=1)          # [(K^H K)^-1]_00
    gy, gu = coef[:, 0, 0], coef[:, 0, 1]
    p = gy / gu
    var = s00 * (C[:, 0, 0].real / np.abs(gu) ** 2 + np.abs(p) ** 2 * C[:, 1, 1].real / np.abs(gu) ** 2
                 - 2 * np.real(np.conj(p) * C[:, 0, 1] / np.abs(gu) ** 2))
    power = np.sum(np.abs(Y[idx]) ** 2, axis=1)
    coh = 1 - np.maximum(C[:, 0, 0].real, 0) * w / np.maximum(power, 1e-300)
    keep = np.abs(E[centres]) > 1e-6 * np.max(np.abs(E))
    f = centres / (N * ts)
    return f[keep], p[keep], np.sqrt(np.maximum(var[keep], 0.0)), coh[keep]


def _h1(e, u, y, ts, nperseg=None):
    """Welch's H1 with Hann windows and half overlap: S_ye / S_ue (the baseline)."""
    from scipy import signal

    nperseg = nperseg or min(e.size // 4, int(round(1.0 / ts)))
    f, s_ye = signal.csd(e, y, fs=1 / ts, window="hann", nperseg=nperseg)
    _, s_ue = signal.csd(e, u, fs=1 / ts, window="hann", nperseg=nperseg)
    _, s_ee = signal.welch(e, fs=1 / ts, window="hann", nperseg=nperseg)
    _, s_yy = signal.welch(y, fs=1 / ts, window="hann", nperseg=nperseg)
    keep = (f > 0) & (f < 0.5 / ts) & (s_ee > 1e-12 * np.max(s_ee))
    p = s_ye[keep] / s_ue[keep]
    coh = np.abs(s_ye[keep]) ** 2 / (s_ee[keep] * s_yy[keep])
    segments = max(1, 2 * e.size // nperseg - 1)
    std = np.abs(p) * np.sqrt(np.maximum(1 - coh, 0) / np.maximum(coh, 1e-300) / segments)
    return f[keep], p, std, coh


# --- an axis file's identification: what `snapff excite` and `snapff identify` run ----------------

#: The excitation's default peak: this share of the axis's peak force (its force limit, or the
#: peak force of its move).
EXCITATION_SHARE = 0.2


def axis_excitation(cfg, *, seconds: float = 20.0, rms: float | None = None, band=None, seed: int = 0) -> Excitation:
    """The multisine for an axis file: at its sample time, periods of 1 s (shorter for a record
    under 3 s, which needs three), lines over ``band`` (default 1 Hz to 0.95 Nyquist), the peak
    20 % of the axis's peak force -- its ``simulation.force_limit``, else the peak force of its
    move -- unless ``rms`` is given (then its peak must stay within the force limit).

    Parameters
    ----------
    cfg : AxisConfig
        The axis file.
    seconds : float
        The record's length [s], >= 3 periods.
    rms : float, optional
        The excitation's rms [N].
    band : (float, float), optional
        Lines from .. to [Hz].
    seed : int
        The multisine's phases.
    """
    seconds = check_real("seconds", seconds, lo=0, lo_open=True, unit="s")
    period = min(1.0, seconds / 3)
    periods = int(seconds / period + 1e-9)
    limit = cfg.simulation.force_limit
    if rms is None:
        with warnings.catch_warnings():      # the model's notes (a mode above Nyquist) are not the excitation's
            warnings.simplefilter("ignore")
            top = limit if limit is not None and math.isfinite(limit) else cfg.run().summary().peak_force
        exc = multisine(cfg.ts, period_s=period, periods=periods, band=band, peak=EXCITATION_SHARE * top, seed=seed)
    else:
        exc = multisine(cfg.ts, period_s=period, periods=periods, band=band, rms=rms, seed=seed)
        peak = float(np.max(np.abs(exc.signal)))
        if limit is not None and not peak < limit:
            raise InputError(f"rms = {rms!r} N gives a peak of {peak:.4g} N, not below the axis's "
                             f"simulation.force_limit = {limit!r} N: lower it")
    return exc


@dataclass(frozen=True, eq=False)
class Identification:
    """The path machine -> measurement -> FRF -> model of one axis.

    Attributes
    ----------
    frf : FRF
        The measured sampled FRF.
    fit : FrfFit
        m, delta and the modes fitted to it.
    measurement : Measurement or None
        The record it came from (the demo's simulated one, or the file read).
    machine : ModalPlant or None
        The demo's simulated machine (the truth), None for a real measurement.
    model : ModalPlant or None
        The axis file's model, for comparison.
    """

    frf: FRF
    fit: object
    measurement: Measurement | None = None
    machine: object = None
    model: object = None

    def as_dict(self) -> dict:
        """The JSON of ``snapff identify``: mass, snap_gain, their std, the modes, the band, the
        fit's quality (and, in the demo, the machine's own values)."""
        out = {
            "mass": self.fit.mass, "snap_gain": self.fit.snap_gain,
            "mass_std": self.fit.mass_std, "snap_gain_std": self.fit.snap_gain_std,
            "modes": [{"frequency_hz": f, "damping": z, "gain": k} for f, z, k in self.fit.modes],
            "band_hz": list(self.fit.band_hz), "lines": int(self.frf.freq_hz.size),
            "ts": self.frf.ts, "delay": self.frf.delay,
            "rms_relative_error": self.fit.rms_relative_error, "notes": list(self.fit.notes),
        }
        for name in ("model", "machine"):
            plant = getattr(self, name)
            if plant is not None:
                m, d, _ = inverse_expansion(plant)
                out[name] = {"mass": m, "snap_gain": d}
        return out

    def plot(self, fig=None):
        """The measured FRF with its 2-sigma band, the fit, and the coherence: magnitude, phase
        (the measurement delay included, as measured) and coherence over frequency. Returns
        the figure."""
        import matplotlib.pyplot as plt

        if fig is None:
            fig = plt.figure(figsize=(10, 8))
        ax_m, ax_p, ax_c = fig.subplots(3, 1, sharex=True, gridspec_kw={"height_ratios": [3, 2, 1.2]})
        f, p = self.frf.freq_hz, self.frf.response
        if self.frf.std is not None:
            lo = np.maximum(np.abs(p) - 2 * self.frf.std, np.abs(p) * 1e-3)
            ax_m.fill_between(f, lo, np.abs(p) + 2 * self.frf.std, color="tab:blue", alpha=0.25, lw=0,
                              label="measured, 2 sigma")
        ax_m.loglog(f, np.abs(p), color="tab:blue", lw=0.8, label="measured")
        if self.model is not None:
            from .plant import ModalPlant
            if isinstance(self.model, ModalPlant):
                pm = FRF.from_discrete(self.model.discretize(self.frf.ts), f, self.frf.delay).response
                ax_m.loglog(f, np.abs(pm), color="0.5", lw=0.8, ls=":", label="the model")
        ff, pf = np.asarray(self.fit.freq_hz), np.asarray(self.fit.fitted)
        if ff.size:
            ax_m.loglog(ff, np.abs(pf), color="tab:red", lw=1.0, ls="--", label="fit")
            ax_p.semilogx(ff, np.degrees(np.angle(pf)), color="tab:red", lw=1.0, ls="--")
        ax_p.semilogx(f, np.degrees(np.angle(p)), color="tab:blue", lw=0.8)
        ax_p.set_yticks([-180, -90, 0, 90, 180])
        if self.frf.coherence is not None:
            ax_c.semilogx(f, self.frf.coherence, color="tab:green", lw=0.8)
        ax_m.set_ylabel("|P| [m/N]")
        ax_p.set_ylabel("phase [deg]")
        ax_c.set_ylabel("coherence")
        ax_c.set_ylim(0, 1.05)
        ax_c.set_xlabel("frequency [Hz]")
        fit = self.fit
        title = (f"m = {fit.mass:.5g} +- {fit.mass_std:.2g} kg, delta = {fit.snap_gain:.4g} +- "
                 f"{fit.snap_gain_std:.2g} kg s^2 (ts = {self.frf.ts:g} s, delay {self.frf.delay})")
        if self.machine is not None:
            m, d, _ = inverse_expansion(self.machine)
            title += f"\nthe simulated machine: m = {m:.5g} kg, delta = {d:.4g} kg s^2"
        ax_m.set_title(title, fontsize=10)
        ax_m.legend(loc="lower left", fontsize=9)
        for ax in (ax_m, ax_p, ax_c):
            ax.grid(True, which="both", alpha=0.3)
        fig.tight_layout()
        return fig


def identify_axis(measurement: Measurement, cfg=None, *, band=None, method: str = "auto") -> Identification:
    """identify + fit_frf for a measurement of an axis (its ``simulation.delay`` the measurement
    delay; without an axis file, none).

    Parameters
    ----------
    measurement : Measurement
        The record.
    cfg : AxisConfig, optional
        The axis file: its delay, and its model for comparison.
    band : (float, float), optional
        The lines to use [Hz].
    method : str
        As :func:`identify`.
    """
    from .fit import fit_frf

    if cfg is not None and not isinstance(measurement, Measurement):
        raise InputError(f"measurement = {show(measurement)} is not a snapff.Measurement")
    if cfg is not None and not abs(measurement.ts / cfg.ts - 1) <= 1e-6:
        raise InputError(f"{measurement.path or 'the measurement'}: its sample time {measurement.ts:.6g} s is not the "
                         f"axis file's ts = {cfg.ts:g} s (the time column's unit, or another axis?)")
    delay = 0 if cfg is None else cfg.simulation.delay
    frf = identify(measurement, delay=delay, band=band, method=method)
    fit = fit_frf(frf)
    if cfg is not None:
        ratio = fit.mass / inverse_expansion(cfg.plant)[0]
        if not 0.5 <= ratio <= 2.0:
            warnings.warn(f"the measured mass {fit.mass:.4g} kg is {ratio:.3g} times the axis file's model: are the "
                          "position and force columns in their units (m, N), and is it this axis?", SnapffWarning,
                          stacklevel=2)
    return Identification(frf, fit, measurement, None, None if cfg is None else cfg.plant)


#: The demo's machine, as the axis file's [machine] scales its model when it has none.
DEMO_MACHINE = {"mass": 1.04, "freq": 0.92, "damping": 1.5}


def identify_demo(cfg, *, seconds: float = 20.0, seed: int = 1, band=None) -> Identification:
    """The whole path on a simulated machine unlike the model: the axis file's [machine] (or,
    when it has none, the model with 4 % more mass, its modes 8 % lower and 1.5 times as
    damped), measured in closed loop under the axis's feedback with the axis's sensor noise
    (1 nm when it has none) and delay, excited by ``axis_excitation``; then identify and fit.

    Parameters
    ----------
    cfg : AxisConfig
        The axis file.
    seconds : float
        The record's length [s].
    seed : int
        The sensor noise's seed.
    band : (float, float), optional
        The lines to use [Hz].
    """
    mc = cfg.machine
    if (mc.mass_scale, mc.freq_scale, mc.damping_scale) == (1.0, 1.0, 1.0):
        machine = cfg.plant.scaled(DEMO_MACHINE["mass"], DEMO_MACHINE["freq"], DEMO_MACHINE["damping"])
    else:
        machine = mc.plant(cfg.plant)
    exc = axis_excitation(cfg, seconds=seconds)
    sim = cfg.simulation
    noise = sim.noise_std if sim.noise_std > 0 else 1e-9
    meas = simulate_measurement(machine, cfg.controller(), exc, delay=sim.delay, noise_std=noise, seed=seed,
                                quantization=sim.quantization)
    result = identify_axis(meas, cfg, band=band)
    return Identification(result.frf, result.fit, meas, machine, cfg.plant)
