"""Plant models: the paper's eq. 1 (rigid body plus modes) and its exact discretisation.

The plant is kept modal everywhere: a continuous :class:`ModalPlant`, and a
:class:`DiscretePlant` that is a sum of decoupled 2x2 blocks, each discretised exactly
with a zero-order hold. Adding the modes into one high-order polynomial would lose the
500 nm flexible effect under the rounding of a 0.08 m rigid-body motion
(docs/architecture.md, "The plant stays modal").

Any python-control LTI plant (state space or transfer function, continuous or discrete)
is brought to the same block form by :func:`as_discrete` for simulation (the
decomposition itself is :mod:`snapff.lti`).
"""

from __future__ import annotations

import math
import warnings
from dataclasses import dataclass, field

import numpy as np

from . import _core
from .checks import as_real_array, check_real, check_signal, show
from .errors import CoreError, InputError, ModelError, SnapffWarning
from .lti import check_freqs, decouple, pack_blocks, second_order_numerator, split_rigid_body, state_space, zoh

__all__ = ["Mode", "ModalPlant", "DiscretePlant", "as_discrete"]


@dataclass(frozen=True)
class Mode:
    """One flexible mode of eq. 1: ``gain / (m (s^2 + 2 damping w s + w^2))``, w = 2 pi freq_hz.

    Parameters
    ----------
    freq_hz : float
        Natural frequency [Hz], finite and > 0.
    damping : float
        Relative damping, 0 <= damping < 1 (an underdamped mode).
    gain : float
        Modal gain k (any finite real; the paper's k = +1 is a collocated mode,
        k = -1 shows as a resonance before its anti-resonance).
    """

    freq_hz: float
    damping: float
    gain: float = 1.0

    def __post_init__(self):
        object.__setattr__(self, "freq_hz", check_real("freq_hz", self.freq_hz, lo=0, lo_open=True, unit="Hz"))
        object.__setattr__(self, "damping", check_real("damping", self.damping, lo=0, hi=1, hi_open=True))
        object.__setattr__(self, "gain", check_real("gain", self.gain))

    @property
    def omega(self) -> float:
        """Natural frequency [rad/s]."""
        return 2 * np.pi * self.freq_hz


@dataclass(frozen=True)
class ModalPlant:
    """Rigid body plus flexible modes, the paper's eq. 1, force [N] to position [m].

    ``P(s) = 1/(m s^2) + sum_i k_i / (m (s^2 + 2 zeta_i w_i s + w_i^2))``

    Parameters
    ----------
    mass : float
        Total mass m_t [kg], finite and > 0.
    modes : sequence of Mode
        The flexible modes (may be empty: a pure rigid body).

    Examples
    --------
    >>> import snapff
    >>> axis = snapff.ModalPlant(10.0, [snapff.Mode(600, 0.02, 1), snapff.Mode(1100, 0.02, -1)])
    >>> p = axis.frf(1.0)                      # at 1 Hz the rigid body 1/(m w^2) dominates
    >>> round(float(abs(p) * 10 * (2 * 3.141592653589793) ** 2), 4)
    1.0
    """

    mass: float
    modes: tuple = field(default_factory=tuple)
    # discretisations already made, by sample time: a plant is simulated again and again
    _discrete: dict = field(default_factory=dict, init=False, repr=False, compare=False)

    def __post_init__(self):
        object.__setattr__(self, "mass", check_real("mass", self.mass, lo=0, lo_open=True, unit="kg"))
        if isinstance(self.modes, Mode):
            raise InputError("modes must be a sequence of snapff.Mode (a list, even of one)")
        try:
            modes = tuple(self.modes)
        except TypeError:
            raise InputError(f"modes = {show(self.modes)} is not a sequence of snapff.Mode") from None
        for i, m in enumerate(modes):
            if not isinstance(m, Mode):
                raise InputError(f"modes[{i}] = {show(m)} is not a snapff.Mode")
        object.__setattr__(self, "modes", modes)
        # eq. 10 and everything after it use k / w^2 and m^2 sum k / (m w^2): absurd but finite
        # values that overflow them are refused here, naming the field, not met as inf later
        total = 0.0
        for i, m in enumerate(modes):
            w2 = m.omega * m.omega
            each = m.gain / w2 if w2 > 0 else math.inf
            if not (math.isfinite(w2) and w2 > 0 and math.isfinite(each)):
                raise InputError(f"modes[{i}].freq_hz = {show(m.freq_hz)} is out of range: its static "
                                 f"compliance k / w^2 = {show(m.gain)} / {show(w2)} is not a finite number")
            total += each
        if not (math.isfinite(total) and math.isfinite(self.mass * total) and math.isfinite(total / self.mass)):
            raise InputError(f"mass = {show(self.mass)} with these modes is out of range: the static compliance "
                             "sum k / (m w^2) and eq. 10's delta = -m sum k / w^2 are not finite numbers")
        for m in modes:
            if m.freq_hz < 1.0:
                warnings.warn(f"the mode at {m.freq_hz:g} Hz is below 1 Hz, far below a motion system's "
                              "resonances: is it given in Hz (not kHz or rad/s)?", SnapffWarning, stacklevel=3)

    def scaled(self, mass: float = 1.0, freq: float = 1.0, damping: float = 1.0) -> "ModalPlant":
        """The same plant with its mass, every mode frequency and every damping scaled: a
        machine that differs from its model (the modal gains stay).

        Parameters
        ----------
        mass, freq, damping : float
            Factors on m [kg], on each f_i [Hz] and on each zeta_i, > 0 (the damping stays
            below 1).

        Examples
        --------
        >>> import snapff
        >>> model = snapff.ModalPlant(10.0, [snapff.Mode(600, 0.02, 1.0)])
        >>> model.scaled(mass=1.05, freq=0.85, damping=2.0)
        ModalPlant(mass=10.5, modes=(Mode(freq_hz=510.0, damping=0.04, gain=1.0),))
        """
        mass = check_real("mass", mass, lo=0, lo_open=True)
        freq = check_real("freq", freq, lo=0, lo_open=True)
        damping = check_real("damping", damping, lo=0, lo_open=True)
        return ModalPlant(self.mass * mass, [Mode(m.freq_hz * freq, m.damping * damping, m.gain) for m in self.modes])

    @property
    def compliance(self) -> float:
        """Static compliance of the modes, G(0) = sum k_i / (m w_i^2) [m/N].

        The low-frequency flexibility that acceleration feedforward leaves: the open-loop
        error is -m G(0) a (eq. 6 with its sign), and eq. 10's snap gain is -m^2 G(0).
        """
        return self.snap_gain / -(self.mass * self.mass)

    @property
    def snap_gain(self) -> float:
        """Eq. 10, delta = -m sum k_i / w_i^2 [kg s^2]: the snap feedforward gain of this model
        (computed by the core's design library, as the page computes it)."""
        return _core.snap_gain(self.mass, np.array([m.freq_hz for m in self.modes], dtype=float),
                               np.array([m.gain for m in self.modes], dtype=float))

    # -- frequency domain ------------------------------------------------------------
    def frf(self, freq_hz) -> np.ndarray:
        """Exact modal sum P(j 2 pi f) [m/N] at frequencies ``freq_hz``.

        Parameters
        ----------
        freq_hz : array_like
            Frequencies [Hz], finite and > 0, any shape.
        """
        f = check_freqs(freq_hz)
        s = 2j * np.pi * f
        p = 1.0 / (self.mass * s * s)
        for m in self.modes:
            w = m.omega
            p = p + m.gain / (self.mass * (s * s + 2 * m.damping * w * s + w * w))
        return p

    # -- conversions -----------------------------------------------------------------
    def discretize(self, ts: float) -> "DiscretePlant":
        """Exact ZOH discretisation at sample time ``ts`` [s], one 2x2 block per mode.

        The rigid body is ``A = [1 ts; 0 1]``, ``b = [ts^2/2m, ts/m]``; each mode is
        discretised on its own, in closed form by the core (no matrix exponential). The
        result is kept: discretising the same plant at the same ``ts`` again returns the same
        object.

        Parameters
        ----------
        ts : float
            Sample time [s], finite and > 0.
        """
        cached = self._discrete.get(ts) if type(ts) is float else None
        if cached is not None:
            return cached
        ts = check_real("ts", ts, lo=0, lo_open=True, unit="s")
        modes = np.array([(m.omega, m.damping, m.gain) for m in self.modes]).reshape(-1, 3)
        rows = np.empty((modes.shape[0] + 1, 8))
        status = _core.modal_blocks(self.mass, modes, ts, rows)   # closed-form ZOH, in the core
        if status:
            raise CoreError(f"the core could not discretise the plant at ts = {ts!r} s (status {status})")
        labels = ["rigid body"] + [f"mode {m.freq_hz:g} Hz" for m in self.modes]
        above = [m.freq_hz for m in self.modes if m.freq_hz >= 0.5 / ts]
        if above:
            warnings.warn(f"mode(s) at {', '.join(f'{f:g}' for f in above)} Hz lie above the Nyquist frequency "
                          f"{0.5 / ts:g} Hz of ts = {ts:g} s: the discretisation is exact, but a controller "
                          "or a measurement at this rate cannot see them", SnapffWarning, stacklevel=2)
        out = DiscretePlant(rows, ts, tuple(labels))
        if len(self._discrete) >= 8:  # a sweep over ts should not grow without bound
            self._discrete.pop(next(iter(self._discrete)))
        self._discrete[ts] = out
        return out

    def to_control(self):
        """python-control ``StateSpace`` in modal form; states: position, velocity, then
        (deflection, deflection rate) per mode [m, m/s]."""
        import control

        n = 2 + 2 * len(self.modes)
        a = np.zeros((n, n))
        b = np.zeros((n, 1))
        c = np.zeros((1, n))
        a[0, 1] = 1.0
        b[1, 0] = 1.0 / self.mass
        c[0, 0] = 1.0
        for i, m in enumerate(self.modes):
            j = 2 + 2 * i
            w = m.omega
            a[j, j + 1] = 1.0
            a[j + 1, j] = -w * w
            a[j + 1, j + 1] = -2 * m.damping * w
            b[j + 1, 0] = m.gain / self.mass
            c[0, j] = 1.0
        return control.ss(a, b, c, np.zeros((1, 1)))

    @classmethod
    def from_control(cls, sys, *, rtol: float = 1e-4) -> "ModalPlant":
        """Modal decomposition of a continuous SISO LTI plant with a double integrator at s = 0.

        Each block of the decomposition must be the rigid body ``1/(m s^2)`` or a mode
        ``c / (s^2 + 2 zeta w s + w^2)`` with a constant numerator (eq. 1); ``rtol`` is how
        large, relative, a velocity term in a numerator may be before the plant is rejected.

        Parameters
        ----------
        sys : control.LTI or scipy.signal.lti
            Continuous SISO plant, force [N] to position [m].
        rtol : float
            Largest relative velocity term a numerator may have.

        Raises
        ------
        ModelError
            No double integrator at s = 0, a real pole (overdamped mode), a repeated mode,
            a discrete-time system, or a numerator eq. 1 cannot hold.
        """
        a, b, c, d, dt = state_space(sys)
        if dt:
            raise ModelError("from_control needs a continuous-time plant (dt = 0); "
                             f"got a discrete one with dt = {dt}")
        if np.any(d != 0):
            raise ModelError(f"plant has direct feedthrough D = {d.ravel()[0]!r}; eq. 1 is strictly proper")
        mass, v, others = split_rigid_body(a, b, c)
        modes = []
        for ab, bb, cb in others:
            lam = np.linalg.eigvals(ab)
            if ab.shape[0] == 1:
                raise ModelError(f"plant has a real pole at s = {lam[0].real:.6g} rad/s (an overdamped "
                                 "mode, or damping to the world); eq. 1 has only the rigid body and "
                                 "underdamped modes. Simulate the LTI directly instead.")
            if np.all(lam.imag == 0):
                raise ModelError(f"plant has a pair of real poles at s = {lam.real[0]:.6g}, {lam.real[1]:.6g} "
                                 "rad/s; eq. 1 has only underdamped modes")
            w = float(np.sqrt(np.linalg.det(ab)))
            zeta = float(-np.trace(ab) / (2 * w))
            modes.append((w, zeta, *second_order_numerator(ab, bb, cb)))
        w_ref = min([m[0] for m in modes], default=1.0)
        if abs(v) * w_ref > rtol / mass:
            raise ModelError(f"the rigid-body block has a 1/s term {v:.3g} (relative {abs(v) * w_ref * mass:.2g} "
                             f"> rtol = {rtol:g}): a velocity-type mode, not eq. 1")
        out = []
        for w, zeta, n1, n0 in sorted(modes):
            if abs(n1) * w > rtol * abs(n0):
                raise ModelError(f"the mode at {w / 2 / np.pi:.6g} Hz has a numerator with an s term "
                                 f"(relative {abs(n1) * w / max(abs(n0), 1e-300):.2g} > rtol = {rtol:g}); "
                                 "eq. 1 needs a constant modal gain. Simulate the LTI directly instead.")
            if not 0 <= zeta < 1:
                raise ModelError(f"the mode at {w / 2 / np.pi:.6g} Hz has damping {zeta:.6g}; "
                                 "allowed 0 <= damping < 1")
            out.append(Mode(w / (2 * np.pi), zeta, n0 * mass))
        return cls(mass, out)


@dataclass(frozen=True, eq=False)
class DiscretePlant:
    """A discrete plant as a sum of decoupled 2x2 blocks (what the C core simulates).

    Attributes
    ----------
    blocks : ndarray, shape (n_blocks, 8)
        Rows ``a11 a12 a21 a22 b1 b2 c1 c2``: ``x+ = A x + b u``, output ``c x``.
    ts : float
        Sample time [s].
    labels : tuple of str
        What each block is (``"rigid body"``, ``"mode 600 Hz"``, ...).
    """

    blocks: np.ndarray
    ts: float
    labels: tuple = ()

    def __post_init__(self):
        blocks = np.ascontiguousarray(as_real_array("blocks", self.blocks))
        if blocks.ndim != 2 or blocks.shape[1] != 8 or blocks.shape[0] < 1:
            raise InputError(f"blocks must have shape (n_blocks >= 1, 8); got {blocks.shape}")
        if not np.all(np.isfinite(blocks)):
            raise InputError("blocks contain a non-finite coefficient")
        a11, a12, a21, a22, b1, b2, c1, c2 = blocks.T
        with np.errstate(over="ignore", invalid="ignore"):  # the core's derived coefficients
            derived = np.column_stack([c1 * a11 + c2 * a21, c1 * a12 + c2 * a22, c1 * b1 + c2 * b2])
            cb = np.sum(derived[:, 2])
        if not (np.all(np.isfinite(derived)) and np.isfinite(cb)):
            bad = np.flatnonzero(~np.all(np.isfinite(derived), axis=1))
            where = f"block {int(bad[0])}" if bad.size else "their sum"
            raise InputError(f"blocks: c A or c b overflows a double ({where}); scale the plant's units")
        blocks.setflags(write=False)
        object.__setattr__(self, "blocks", blocks)
        object.__setattr__(self, "ts", check_real("ts", self.ts, lo=0, lo_open=True, unit="s"))

    @property
    def n_states(self) -> int:
        return 2 * self.blocks.shape[0]

    def frf(self, freq_hz) -> np.ndarray:
        """Frequency response P(e^{j w ts}) [m/N], summed block by block (in the core, with
        z - 1 formed as expm1(j w ts): accurate at low frequency).

        Parameters
        ----------
        freq_hz : array_like
            Frequencies [Hz], finite and > 0, any shape.
        """
        f = check_freqs(freq_hz)
        flat = np.ascontiguousarray(f, dtype=np.float64).ravel()
        h = np.empty(flat.size, dtype=complex)
        _core.plant_frf(self.blocks, flat, self.ts, h.view(np.float64))   # design.h: sf_plant_frf
        return h.reshape(f.shape)

    def matrices(self):
        """Block-diagonal ``(A, B, C, D)`` of the whole plant."""
        nb = self.blocks.shape[0]
        a = np.zeros((2 * nb, 2 * nb))
        b = np.zeros((2 * nb, 1))
        c = np.zeros((1, 2 * nb))
        for i, (a11, a12, a21, a22, b1, b2, c1, c2) in enumerate(self.blocks):
            j = 2 * i
            a[j:j + 2, j:j + 2] = [[a11, a12], [a21, a22]]
            b[j:j + 2, 0] = [b1, b2]
            c[0, j:j + 2] = [c1, c2]
        return a, b, c, np.zeros((1, 1))

    def to_control(self):
        """python-control discrete ``StateSpace`` (block diagonal), ``dt = ts``."""
        import control

        return control.ss(*self.matrices(), dt=self.ts)

    def response(self, force) -> np.ndarray:
        """Open-loop position [m] for a sampled force [N] from rest (computed in the C core).

        Parameters
        ----------
        force : array_like, shape (N,)
            Force held over each sample [N].
        """
        u = check_signal("force", force, unit="N")
        y = np.empty_like(u)
        _core.plant_process(self.blocks, u, y)
        return y


def continuous_state_space(plant, what: str):
    """(A, B, C, D) of a continuous LTI plant, or ModelError saying that ``what`` ("the
    analysis", "snap gain") needs the continuous plant (not a DiscretePlant, not a discrete LTI)."""
    if isinstance(plant, DiscretePlant):
        raise ModelError(f"{what} needs the continuous plant (a ModalPlant or continuous LTI), not a DiscretePlant")
    a, b, c, d, dt = state_space(plant)
    if dt:
        raise ModelError(f"{what} needs a continuous-time plant; got a discrete one (dt = {dt})")
    return a, b, c, d


def _same_ts(what: str, have: float, ts: float) -> None:
    if abs(have - ts) > 1e-12 * abs(ts):
        raise InputError(f"{what} sample time {have!r} s differs from ts = {ts!r} s")


def as_discrete(plant, ts: float | None = None) -> DiscretePlant:
    """Any supported plant as a :class:`DiscretePlant` at sample time ``ts`` [s].

    Parameters
    ----------
    plant : ModalPlant, DiscretePlant, python-control or scipy.signal LTI
        Continuous plants are decoupled into modal blocks, each discretised exactly by ZOH;
        discrete ones are decoupled as they are.
    ts : float, optional
        Sample time [s]; needed for a continuous plant, and must equal a discrete plant's.
    """
    if isinstance(plant, ModalPlant):
        if ts is None:
            raise InputError("ts is needed to discretise a continuous plant [s]")
        return plant.discretize(ts)
    if isinstance(plant, DiscretePlant):
        if ts is not None:
            _same_ts("plant", plant.ts, check_real("ts", ts, lo=0, lo_open=True, unit="s"))
        return plant
    a, b, c, d, dt = state_space(plant)
    if np.any(d != 0):
        raise ModelError(f"plant has direct feedthrough D = {d.ravel()[0]!r}; it must be strictly "
                         "proper (force cannot move the position within the same sample)")
    if dt:
        if ts is not None:
            _same_ts("plant", dt, check_real("ts", ts, lo=0, lo_open=True, unit="s"))
        blocks = decouple(a, b, c, origin=1.0)
    else:
        if ts is None:
            raise InputError("ts is needed to discretise a continuous plant [s]")
        dt = check_real("ts", ts, lo=0, lo_open=True, unit="s")
        blocks = [(*zoh(ab, bb, dt), cb) for ab, bb, cb in decouple(a, b, c, origin=0.0)]
    labels = [f"poles {np.linalg.eigvals(ab)[0]:.4g}" for ab, _, _ in blocks]
    rows, lab = pack_blocks(blocks, labels)
    return DiscretePlant(rows, dt, lab)
