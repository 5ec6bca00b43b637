"""Analysis of the feedforward: settling time and error spectra of a run (the paper's
footnote 1 and Fig. 6), and frequency responses (Figs. 4, 7 and 9).

All responses are of the continuous plant at s = j 2 pi f. With e = r - y and a feedforward
F, the open-loop error is e_o = (1 - P F) r, so the residual dynamics from the reference
acceleration are e_o / r'' = (1 - P F) / s^2 (eq. 5 for F = m s^2, up to its sign).
"""

from __future__ import annotations

import numpy as np

from dataclasses import dataclass

from . import _core
from .checks import check_choice, check_int, check_real, check_signal
from .memory import check_memory
from .feedforward import feedforward_gains, inverse_expansion
from .inversion import truncated_inverse_frf
from .lti import check_freqs, decouple
from .plant import ModalPlant, continuous_state_space

__all__ = ["settling_time", "error_spectrum", "ErrorSpectrum", "SETTLING_BAND", "feedforward_frf",
           "ideal_feedforward", "residual_dynamics", "residual_low_frequency", "feedforward_inverse"]

#: The default settling band [m]: |e| within 10 nm.
SETTLING_BAND = 10e-9


def settling_time(error, ts: float, start: int, stop: int | None = None, *,
                  band: float = SETTLING_BAND) -> float | None:
    """Time from sample ``start`` until ``|error|`` stays within ``band`` up to ``stop`` [s].

    The paper's footnote 1: the settling time is the interval *after* the acceleration (or
    deceleration) after which the servo error stays within bounds. ``start`` is then the
    first sample after that phase, ``stop`` the end of the window that must be in the band
    (the start of the deceleration when settling at constant velocity, the end of the
    record after the move). The first sample k >= start from which every sample up to
    ``stop`` is within the band gives (k - start) ts; 0 when the error is in the band from
    ``start`` on.

    Parameters
    ----------
    error : array_like, shape (N,)
        Servo error [m], finite.
    ts : float
        Sample time [s].
    start : int
        First sample of the window [samples], 0 <= start < stop.
    stop : int, optional
        One past the window's last sample [samples], <= N (default N).
    band : float
        Half-width of the band [m], > 0.

    Returns
    -------
    float or None
        The settling time [s], or None when the error is still outside the band at the
        window's last sample: it does not settle there (no number is made up).

    Examples
    --------
    >>> import numpy as np
    >>> e = 100e-9 * np.exp(-np.arange(1000) * 1e-3 / 0.01)     # 100 nm, tau = 10 ms
    >>> round(settling_time(e, 1e-3, 0), 3)         # tau ln(10) = 23.0 ms; on the 1 ms grid
    0.024
    >>> settling_time(np.full(100, 20e-9), 1e-3, 0) is None
    True
    """
    e = check_signal("error", error, unit="m")
    ts = check_real("ts", ts, lo=0, lo_open=True, unit="s")
    band = check_real("band", band, lo=0, lo_open=True, unit="m")
    stop = e.size if stop is None else check_int("stop", stop, lo=1, hi=e.size, unit="samples")
    start = check_int("start", start, lo=0, hi=stop - 1, unit="samples")
    k = _core.settling_index(e, start, stop, band)     # design.h: sf_settling_index
    return None if k < 0 else (k - start) * ts


@dataclass(frozen=True, eq=False)
class ErrorSpectrum:
    """Amplitude spectrum of an error signal (the paper's Fig. 6).

    Attributes
    ----------
    freq_hz : ndarray
        Frequencies above 0 up to Nyquist [Hz].
    amplitude : ndarray
        |E(f)|: the continuous-time Fourier transform estimated as ts times the DFT [m/Hz].
    """

    freq_hz: np.ndarray
    amplitude: np.ndarray


def error_spectrum(error, ts: float, *, n_fft: int | None = None) -> ErrorSpectrum:
    """|E(f)| of a sampled error, as ts times its DFT (zero-padded to ``n_fft``).

    Parameters
    ----------
    error : array_like, shape (N,)
        The signal [m] (e.g. the open-loop error over the move), finite.
    ts : float
        Sample time [s].
    n_fft : int, optional
        FFT length, >= N (default: 8 N rounded up to a power of two).
    """
    e = check_signal("error", error, unit="m")
    ts = check_real("ts", ts, lo=0, lo_open=True, unit="s")
    n_fft = 1 << int(np.ceil(np.log2(8 * e.size))) if n_fft is None else \
        check_int("n_fft", n_fft, lo=e.size, hi=1 << 30)
    check_memory(f"the spectrum with n_fft = {n_fft}", n_fft, arrays=4)
    spec = np.abs(np.fft.rfft(e, n_fft)) * ts
    return ErrorSpectrum(np.fft.rfftfreq(n_fft, ts)[1:], spec[1:])


#: The feedforwards the frequency-domain analysis knows.
ANALYSIS_KINDS = ("acceleration", "snap", "trunc")


def plant_frf(plant, freq_hz) -> np.ndarray:
    """P(j 2 pi f) [m/N] of a continuous plant: a ModalPlant's exact modal sum, or any
    continuous LTI's C (sI - A)^-1 B + D block by block.

    Parameters
    ----------
    plant : ModalPlant or continuous LTI
        Force [N] to position [m].
    freq_hz : array_like
        Frequencies [Hz], > 0.
    """
    f = check_freqs(freq_hz)
    if isinstance(plant, ModalPlant):
        return plant.frf(f)
    a, b, c, d = continuous_state_space(plant, "the analysis")
    out = np.full(f.shape, complex(d[0, 0]))
    for ab, bb, cb in decouple(a, b, c, origin=0.0):
        eye = np.eye(ab.shape[0])
        s = 2j * np.pi * f.reshape(-1, 1, 1)
        x = np.linalg.solve(s * eye - ab, np.broadcast_to(bb.reshape(-1, 1), (f.size, ab.shape[0], 1)))
        out = out + (x[:, :, 0] @ cb).reshape(f.shape)
    return out


def feedforward_frf(plant, freq_hz, kind: str, *, snap_gain=None, mass=None):
    """F(j w) of a feedforward kind: "acceleration" m s^2, "snap" m s^2 + delta s^4, "trunc".

    Parameters
    ----------
    plant : ModalPlant or continuous LTI
        Force [N] to position [m].
    freq_hz : array_like
        Frequencies [Hz], > 0.
    kind : {"acceleration", "snap", "trunc"}
    snap_gain, mass : float, optional
        Override delta [kg s^2] and m [kg] (default: the plant's, eq. 10).
    """
    f = check_freqs(freq_hz)
    s = 2j * np.pi * f
    check_choice("kind", kind, ANALYSIS_KINDS)
    m, delta = feedforward_gains(plant, mass, snap_gain)
    if kind == "acceleration":
        return m * s * s
    if kind == "snap":
        return m * s * s + delta * s ** 4
    if kind == "trunc":
        return truncated_inverse_frf(plant, f, mass=m)
    raise AssertionError(kind)  # pragma: no cover - checked above


def ideal_feedforward(plant, freq_hz):
    """F* = P^-1 / s^2 - m (eq. 8) [kg]: the additive term that would cancel e_o exactly.
    At low frequency F* -> delta s^2 (eq. 9, Fig. 4).

    Parameters
    ----------
    plant : ModalPlant or continuous LTI
        Force [N] to position [m].
    freq_hz : array_like
        Frequencies [Hz], > 0.
    """
    f = check_freqs(freq_hz)
    s = 2j * np.pi * f
    m = inverse_expansion(plant)[0]
    return 1.0 / (plant_frf(plant, f) * s * s) - m


def residual_dynamics(plant, freq_hz, kind: str = "acceleration", **kwargs):
    """e_o / r'' = (1 - P F) / s^2 [s^2] for a feedforward kind (Fig. 7).

    Parameters
    ----------
    plant : ModalPlant or continuous LTI
        Force [N] to position [m].
    freq_hz : array_like
        Frequencies [Hz], > 0.
    kind : {"acceleration", "snap", "trunc"}
    **kwargs
        ``snap_gain`` and ``mass`` as in :func:`feedforward_frf`.
    """
    f = check_freqs(freq_hz)
    s = 2j * np.pi * f
    check_choice("kind", kind, ANALYSIS_KINDS)
    if kind == "acceleration" and isinstance(plant, ModalPlant):
        # written modally: -sum k / (s^2 + 2 z w s + w^2), no cancellation of 1 - P m s^2
        return -sum(md.gain / (s * s + 2 * md.damping * md.omega * s + md.omega ** 2) for md in plant.modes)
    if isinstance(plant, ModalPlant) and kind == "snap" and not kwargs:
        # 1 - P F with F = m s^2 + delta s^4, P = 1/(m s^2) + G: = -(m s^2 (G - G0) + delta s^4 G)
        m, delta = plant.mass, inverse_expansion(plant)[1]
        g = sum(md.gain / (m * (s * s + 2 * md.damping * md.omega * s + md.omega ** 2)) for md in plant.modes)
        return -(m * (g - plant.compliance) + delta * s * s * g)
    return (1 - plant_frf(plant, f) * feedforward_frf(plant, f, kind, **kwargs)) / (s * s)


def residual_low_frequency(plant, kind: str = "acceleration", freq_hz: float = 1.0) -> dict:
    """The low-frequency residual e_o / r'' of a kind at ``freq_hz``, and its leading term.

    Acceleration feedforward: the constant -sum k / w^2 (eq. 6). Snap feedforward on a
    ModalPlant: -m G'(0) s with G'(0) = -sum 2 z k / (m w^3): a slope of +20 dB/decade set by
    the modal damping (undamped modes would give the next, s^2, term).

    Parameters
    ----------
    plant : ModalPlant or continuous LTI
        Force [N] to position [m].
    kind : {"acceleration", "snap", "trunc"}
    freq_hz : float
        Where to evaluate [Hz].
    """
    freq_hz = check_real("freq_hz", freq_hz, lo=0, lo_open=True, unit="Hz")
    check_choice("kind", kind, ANALYSIS_KINDS)
    s = 2j * np.pi * freq_hz
    value = complex(residual_dynamics(plant, [freq_hz], kind)[0])
    out = {"freq_hz": float(freq_hz), "value": value, "db": float(20 * np.log10(abs(value)))}
    if isinstance(plant, ModalPlant):
        if kind == "acceleration":
            out["leading_term"] = -plant.mass * plant.compliance
            out["leading_power"] = 0
        elif kind == "snap":
            gp = -sum(2 * md.damping * md.gain / md.omega ** 3 for md in plant.modes)   # m G'(0)
            out["leading_term"] = -gp
            out["leading_power"] = 1
            out["leading_value_db"] = float(20 * np.log10(abs(gp * s)))
    return out


def feedforward_inverse(plant, freq_hz, kind: str, **kwargs):
    """1 / F(j w) [m/N]: the 'plant' each feedforward inverts exactly (Fig. 9).

    Parameters
    ----------
    plant : ModalPlant or continuous LTI
        Force [N] to position [m].
    freq_hz : array_like
        Frequencies [Hz], > 0.
    kind : {"acceleration", "snap", "trunc"}
    **kwargs
        ``snap_gain`` and ``mass`` as in :func:`feedforward_frf`.
    """
    return 1.0 / feedforward_frf(plant, freq_hz, kind, **kwargs)
