"""Two model-inversion feedforwards to compare snap feedforward with (paper section V).

- Truncated-mode inversion F^trunc: the inverse of the rigid body plus the dominant mode,
  P_trunc = 1/(m s^2) + k/(m (s^2 + 2 z w s + w^2)), so
  F^trunc r = m H(s) a,  H(s) = (s^2 + 2 z w s + w^2) / ((1 + k) s^2 + 2 z w s + w^2):
  a biquad on the acceleration (order 4 overall, like m s^2 + delta s^4), Tustin-discretised
  with prewarping at its poles, run through the C core's second-order sections. At low
  frequency it gives m s^2 - m k / w^2 s^4: only this mode's part of delta.
- ZPETC (Tomizuka 1987) of the discrete plant: P(z) = K z^-d B+(z) B-(z) / A(z), B- holding the
  zeros on or outside the unit circle (the ZOH double integrator's z = -1 among them); the
  zero-phase inverse is F = z^d A(z) B-(1/z) / (K B+(z) B-(1)^2). On the unit circle that is
  P^-1 |B-(e^jw)|^2 / B-(1)^2 -- the exact inverse with the unstable zeros' gain squared and
  their phase removed. It is applied with full preview (the setpoint is known ahead) in the
  frequency domain, to the second difference of the reference (compact: zero at rest).
"""

from __future__ import annotations

import numpy as np

from . import _core
from .checks import check_real, check_signal, show
from .errors import InputError, ModelError
from .memory import check_memory
from .lti import check_freqs
from .plant import DiscretePlant, ModalPlant, as_discrete

__all__ = ["dominant_mode", "truncated_inverse_force", "truncated_inverse_frf", "plant_zeros", "zpetc_force"]


def dominant_mode(plant: ModalPlant):
    """The mode with the largest low-frequency contribution |k| / w^2 (the one F^trunc inverts).

    Parameters
    ----------
    plant : ModalPlant
        With at least one mode.
    """
    if not isinstance(plant, ModalPlant) or not plant.modes:
        raise ModelError("truncated inversion needs a ModalPlant with at least one mode")
    return max(plant.modes, key=lambda m: abs(m.gain) / m.omega ** 2)


def _trunc_parts(plant, mass=None):
    mode = dominant_mode(plant)
    m = plant.mass if mass is None else mass
    if not 1 + mode.gain > 0:
        raise ModelError(f"the dominant mode at {mode.freq_hz:g} Hz has gain {mode.gain:g}: 1 + k <= 0 makes "
                         "the truncated plant's inverse improper or unstable; use ZPETC")
    return m, mode


def truncated_inverse_frf(plant, freq_hz, mass=None):
    """F^trunc(j w) [N/m] at ``freq_hz``.

    Parameters
    ----------
    plant : ModalPlant
        The model; F^trunc inverts its rigid body and :func:`dominant_mode`.
    freq_hz : array_like
        Frequencies [Hz].
    mass : float, optional
        The rigid-body mass to use [kg] (default the plant's).
    """
    m, md = _trunc_parts(plant, mass)
    s = 2j * np.pi * check_freqs(freq_hz)
    w, z, k = md.omega, md.damping, md.gain
    return m * s * s * (s * s + 2 * z * w * s + w * w) / ((1 + k) * s * s + 2 * z * w * s + w * w)


def truncated_inverse_force(plant, acceleration, ts: float, mass=None) -> np.ndarray:
    """Force [N] of F^trunc for a sampled acceleration setpoint (C core biquad).

    Parameters
    ----------
    plant : ModalPlant
        The model.
    acceleration : array_like, shape (N,)
        Acceleration setpoint [m/s^2].
    ts : float
        Sample time [s].
    mass : float, optional
        The rigid-body mass to use [kg] (default the plant's).
    """
    m, md = _trunc_parts(plant, mass)
    ts = check_real("ts", ts, lo=0, lo_open=True, unit="s")
    a = check_signal("acceleration", acceleration, unit="m/s^2")
    w, z, k = md.omega, md.damping, md.gain
    wp = w / np.sqrt(1 + k)                           # poles of H: prewarp there
    c = wp / np.tan(wp * ts / 2)                      # s = c (z - 1) / (z + 1)
    num = np.array([c * c + 2 * z * w * c + w * w, 2 * (w * w - c * c), c * c - 2 * z * w * c + w * w])
    den = np.array([(1 + k) * c * c + 2 * z * w * c + w * w, 2 * (w * w - (1 + k) * c * c),
                    (1 + k) * c * c - 2 * z * w * c + w * w])
    sos = np.array([[*(m * num / den[0]), den[1] / den[0], den[2] / den[0]]])
    out = np.empty_like(a)
    _core.sos_process(sos, a, out)
    return out


def plant_zeros(dplant) -> np.ndarray:
    """Finite zeros of a discrete plant (block form), from the Rosenbrock pencil
    [[A - z I, B], [C, 0]] by a generalised eigenvalue problem (no polynomials).

    Parameters
    ----------
    dplant : DiscretePlant
        The discrete plant.
    """
    import scipy.linalg

    if not isinstance(dplant, DiscretePlant):
        raise InputError(f"dplant = {show(dplant)} is not a snapff.DiscretePlant (see snapff.as_discrete)")
    a, b, c, d = dplant.matrices()
    n = a.shape[0]
    M = np.block([[a, b], [c, d]])
    N = np.zeros_like(M)
    N[:n, :n] = np.eye(n)
    lam = scipy.linalg.eigvals(M, N)
    return lam[np.isfinite(lam) & (np.abs(lam) < 1e8)]


def zpetc_force(plant, reference, ts: float | None = None, *, unit_circle_tol: float = 1e-6) -> np.ndarray:
    """ZPETC feedforward force [N] for a sampled position reference (at rest at both ends).

    Parameters
    ----------
    plant : ModalPlant, DiscretePlant or LTI
        The model, discretised at ``ts``.
    reference : array_like, shape (N,)
        Position reference [m].
    ts : float, optional
        Sample time [s] (a discrete plant's when omitted).
    unit_circle_tol : float
        Zeros with |z| >= 1 - unit_circle_tol count as unstable (B-).
    """
    dplant = as_discrete(plant, ts)
    r = check_signal("reference", reference, unit="m")
    unit_circle_tol = check_real("unit_circle_tol", unit_circle_tol, lo=0, hi=1)
    check_memory("the ZPETC spectra", 2 * r.size + 64, arrays=8)
    zeros = plant_zeros(dplant)
    bad = zeros[np.abs(zeros) >= 1 - unit_circle_tol]       # B-: on or outside the unit circle
    n = r.size
    n_fft = 1 << int(np.ceil(np.log2(2 * n + 64)))
    d2 = np.zeros(n_fft)
    d2[:n] = np.diff(np.concatenate([[0.0, 0.0], r]), 2)     # from rest: r = 0 before the first sample
    # the rest after the move continues: r stays at r[-1]; its second difference is zero there
    freqs = np.fft.rfftfreq(n_fft, dplant.ts)
    zk = np.exp(2j * np.pi * freqs * dplant.ts)
    h = np.empty(freqs.size, dtype=complex)
    p = dplant.frf(freqs[1:])
    gain = np.ones(freqs.size - 1)
    for zb in bad:
        gain = gain * np.abs(zk[1:] - zb) ** 2 / np.abs(1 - zb) ** 2
    h[1:] = gain / (p * (1 - 1 / zk[1:]) ** 2)
    h[0] = h[1].real
    f = np.fft.irfft(np.fft.rfft(d2) * h, n_fft)[:n]
    return f
