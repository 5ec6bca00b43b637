"""Plant models: the paper's eq. 1 (rigid body plus modes) and its exact discretisation.

The plant is kept modal everywhere: a continuous :class:`ModalPlant`, and a
:class:`DiscretePlant` that is a sum of decoupled 2x2 blocks, each discretised exactly
with a zero-order hold. Adding the modes into one high-order polynomial would lose the
500 nm flexible effect under the rounding of a 0.08 m rigid-body motion (DESIGN.md).

Any python-control LTI plant (state space or transfer function, continuous or discrete)
is brought to the same block form by :func:`as_discrete` for simulation.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
import scipy.linalg

from .errors import InputError, ModelError, check_real

__all__ = ["Mode", "ModalPlant", "DiscretePlant", "as_discrete"]


def _check_freqs(freq_hz) -> np.ndarray:
    f = np.asarray(freq_hz, dtype=np.float64)
    if not np.all(np.isfinite(f)) or np.any(f <= 0):
        bad = f[~(np.isfinite(f) & (f > 0))].ravel()[0]
        raise InputError(f"freq_hz contains {bad!r}: frequencies must be finite and > 0 [Hz]")
    return f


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

    def __post_init__(self):
        object.__setattr__(self, "mass", check_real("mass", self.mass, lo=0, lo_open=True, unit="kg"))
        modes = tuple(self.modes)
        for i, m in enumerate(modes):
            if not isinstance(m, Mode):
                raise InputError(f"modes[{i}] = {m!r} is not a snapff.Mode")
        object.__setattr__(self, "modes", modes)

    # -- frequency domain ------------------------------------------------------------
    def frf(self, freq_hz) -> np.ndarray:
        """Exact modal sum P(j 2 pi f) [m/N] at frequencies ``freq_hz`` (> 0), any shape."""
        f = _check_freqs(freq_hz)
        s = 2j * np.pi * f
        p = 1.0 / (self.mass * s * s)
        for m in self.modes:
            w = m.omega
            p = p + m.gain / (self.mass * (s * s + 2 * m.damping * w * s + w * w))
        return p

    # -- conversions -----------------------------------------------------------------
    def discretize(self, ts: float) -> "DiscretePlant":
        """Exact ZOH discretisation at sample time ``ts`` [s], one 2x2 block per mode.

        The rigid body is ``A = [1 ts; 0 1]``, ``b = [ts^2/2m, ts/m]`` in closed form; each
        mode is discretised on its own (matrix exponential of its 3x3 augmented matrix).
        """
        ts = check_real("ts", ts, lo=0, lo_open=True, unit="s")
        rows = [[1.0, ts, 0.0, 1.0, ts * ts / (2 * self.mass), ts / self.mass, 1.0, 0.0]]
        labels = ["rigid body"]
        for m in self.modes:
            w = m.omega
            a = np.array([[0.0, 1.0], [-w * w, -2 * m.damping * w]])
            b = np.array([0.0, m.gain / self.mass])
            ad, bd = _zoh(a, b, ts)
            rows.append([ad[0, 0], ad[0, 1], ad[1, 0], ad[1, 1], bd[0], bd[1], 1.0, 0.0])
            labels.append(f"mode {m.freq_hz:g} Hz")
        return DiscretePlant(np.array(rows), ts, tuple(labels))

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

        Raises
        ------
        ModelError
            No double integrator at s = 0, a real pole (overdamped mode), a repeated mode,
            a discrete-time system, or a numerator eq. 1 cannot hold.
        """
        a, b, c, d, dt = _state_space(sys)
        if dt:
            raise ModelError("from_control needs a continuous-time plant (dt = 0); "
                             f"got a discrete one with dt = {dt}")
        if np.any(d != 0):
            raise ModelError(f"plant has direct feedthrough D = {d.ravel()[0]!r}; eq. 1 is strictly proper")
        blocks = _decouple(a, b, c, origin=0.0)
        rigid, modes = [], []
        for ab, bb, cb in blocks:
            lam = np.linalg.eigvals(ab)
            if ab.shape[0] == 1:
                raise ModelError(f"plant has a real pole at s = {lam[0].real:.6g} rad/s (an overdamped "
                                 "mode, or damping to the world); eq. 1 has only the rigid body and "
                                 "underdamped modes. Simulate the LTI directly instead.")
            n1 = float(cb @ bb)
            adj = np.array([[-ab[1, 1], ab[0, 1]], [ab[1, 0], -ab[0, 0]]])
            n0 = float(cb @ adj @ bb)
            if np.all(np.abs(lam) <= _cluster_tol(a)):
                rigid.append((n1, n0))
                continue
            if np.all(lam.imag == 0):
                raise ModelError(f"plant has a pair of real poles at s = {lam.real[0]:.6g}, {lam.real[1]:.6g} "
                                 "rad/s; eq. 1 has only underdamped modes")
            w = float(np.sqrt(np.linalg.det(ab)))
            zeta = float(-np.trace(ab) / (2 * w))
            modes.append((w, zeta, n1, n0))
        if len(rigid) != 1:
            raise ModelError("plant has no double integrator at s = 0 (no rigid-body mode): "
                             f"found {2 * len(rigid)} poles there, eq. 1 needs exactly 2")
        n1, n0 = rigid[0]
        w_ref = min([m[0] for m in modes], default=1.0)
        if not n0 > 0:
            raise ModelError(f"rigid-body gain 1/m = {n0!r} is not positive: the mass would be negative")
        if abs(n1) * w_ref > rtol * abs(n0):
            raise ModelError(f"the rigid-body block has a 1/s term {n1:.3g} (relative {abs(n1) * w_ref / n0:.2g} "
                             f"> rtol = {rtol:g}): a velocity-type mode, not eq. 1")
        mass = 1.0 / n0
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
        blocks = np.ascontiguousarray(self.blocks, dtype=np.float64)
        if blocks.ndim != 2 or blocks.shape[1] != 8 or blocks.shape[0] < 1:
            raise InputError(f"blocks must have shape (n_blocks >= 1, 8); got {blocks.shape}")
        if not np.all(np.isfinite(blocks)):
            raise InputError("blocks contain a non-finite coefficient")
        blocks.setflags(write=False)
        object.__setattr__(self, "blocks", blocks)
        object.__setattr__(self, "ts", check_real("ts", self.ts, lo=0, lo_open=True, unit="s"))

    @property
    def n_states(self) -> int:
        return 2 * self.blocks.shape[0]

    def frf(self, freq_hz) -> np.ndarray:
        """Frequency response P(e^{j w ts}) [m/N] at ``freq_hz`` (> 0), summed block by block."""
        f = _check_freqs(freq_hz)
        zm1 = np.expm1(2j * np.pi * f * self.ts)  # z - 1, accurate at low frequency
        h = np.zeros(f.shape, dtype=complex)
        for a11, a12, a21, a22, b1, b2, c1, c2 in self.blocks:
            d11 = zm1 + (1.0 - a11)
            d22 = zm1 + (1.0 - a22)
            det = d11 * d22 - a12 * a21
            h = h + (c1 * (d22 * b1 + a12 * b2) + c2 * (a21 * b1 + d11 * b2)) / det
        return h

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
        """Open-loop position [m] for a sampled force [N] from rest (computed in the C core)."""
        from . import _core
        from .errors import check_signal

        u = check_signal("force", force, unit="N")
        y = np.empty_like(u)
        _core.plant_process(self.blocks, u, y)
        return y


# -- helpers ---------------------------------------------------------------------------

def _zoh(a: np.ndarray, b: np.ndarray, ts: float):
    """Exact ZOH of x' = a x + b u: expm of the augmented matrix [[a, b], [0, 0]] ts."""
    n = a.shape[0]
    m = np.zeros((n + 1, n + 1))
    m[:n, :n] = a * ts
    m[:n, n] = b * ts
    e = scipy.linalg.expm(m)
    return e[:n, :n], e[:n, n]


def _state_space(sys):
    """(A, B, C, D, dt) of a python-control or scipy.signal LTI (SISO), as float arrays."""
    try:
        import control
    except ImportError:  # pragma: no cover - control is a dependency
        control = None
    import scipy.signal as sig

    if isinstance(sys, (sig.lti, sig.dlti)):
        ss = sys.to_ss()
        dt = getattr(sys, "dt", None) or 0.0
        a, b, c, d = ss.A, ss.B, ss.C, ss.D
    elif control is not None and isinstance(sys, control.LTI):
        if sys.ninputs != 1 or sys.noutputs != 1:
            raise ModelError(f"plant must be SISO (force in, position out); got {sys.ninputs} inputs "
                             f"and {sys.noutputs} outputs")
        ss = control.ss(sys)
        dt = sys.dt if sys.dt not in (None, True) else (0.0 if sys.dt is None else True)
        if dt is True:
            raise ModelError("plant is discrete with an unspecified sample time (dt=True); give dt")
        a, b, c, d = ss.A, ss.B, ss.C, ss.D
    else:
        raise ModelError(f"plant of type {type(sys).__name__} is not a snapff ModalPlant, DiscretePlant, "
                         "python-control LTI or scipy.signal LTI")
    a, b, c, d = (np.atleast_2d(np.asarray(x, dtype=np.float64)) for x in (a, b, c, d))
    for name, x in (("A", a), ("B", b), ("C", c), ("D", d)):
        if not np.all(np.isfinite(x)):
            raise ModelError(f"plant matrix {name} has a non-finite entry")
    if a.shape[0] == 0:
        raise ModelError("plant has no states (a static gain cannot be a motion plant)")
    return a, b.reshape(-1, 1)[:, 0], c.reshape(1, -1)[0], d, float(dt)


def _cluster_tol(a: np.ndarray) -> float:
    """Eigenvalues closer than this are one cluster (a defective pair splits by ~sqrt(eps))."""
    lam = np.linalg.eigvals(a)
    return 1e-6 * max(1.0, float(np.max(np.abs(lam))))


def _decouple(a, b, c, *, origin: float):
    """Split (a, b, c) into decoupled real blocks of size 1 or 2.

    Eigenvalues are grouped into clusters: a complex pair with its conjugate, and
    eigenvalues closer than :func:`_cluster_tol` together (the rigid body's defective
    double pole at ``origin``: 0 for continuous, 1 for discrete). For each cluster the
    right invariant subspace R (of A) and the left one L (of A^T) come from ordered real
    Schur forms; the block is ``(L^T R)^-1 L^T [A R, b]`` and ``c R``: exact, and the blocks
    are decoupled because L_j^T R_i = 0 for different clusters.
    """
    # Balance first (a diagonal similarity, exact in binary): realisations from transfer
    # functions are scaled over many decades, and the projectors below would inherit that.
    _, (scale, _) = scipy.linalg.matrix_balance(a, permute=False, separate=True)
    a = a * (1.0 / scale)[:, None] * scale[None, :]
    b = b / scale
    c = c * scale
    lam = np.linalg.eigvals(a)
    tol = 1e-6 * max(1.0, float(np.max(np.abs(lam - origin))), abs(origin))
    n = lam.size
    cluster = -np.ones(n, dtype=int)
    k = 0
    for i in range(n):
        if cluster[i] >= 0:
            continue
        members = [i]
        cluster[i] = k
        j = 0
        while j < len(members):
            li = lam[members[j]]
            for q in range(n):
                if cluster[q] < 0 and (abs(lam[q] - li) <= tol or abs(lam[q] - np.conj(li)) <= tol):
                    cluster[q] = k
                    members.append(q)
            j += 1
        k += 1
    blocks = []
    for cl in range(k):
        sel = lam[cluster == cl]
        size = sel.size
        if size > 2:
            raise ModelError(f"plant has {size} poles together near {sel[0]:.6g} (a repeated mode or a "
                             "higher-order integrator); snapff keeps blocks of at most 2 states")
        others = lam[cluster != cl]
        spread = float(np.max(np.abs(sel[:, None] - sel[None, :])))
        gap = float(np.min(np.abs(others[:, None] - sel[None, :]))) if others.size else np.inf
        rad = min(max(10 * tol, 2 * spread), 0.5 * gap)

        def pick(re, im, sel=sel, rad=rad):
            return bool(np.min(np.abs(re + 1j * im - sel)) <= rad)

        _, zr, sd = scipy.linalg.schur(a, output="real", sort=pick)
        _, zl, sd2 = scipy.linalg.schur(a.T, output="real", sort=pick)
        if sd != size or sd2 != size:
            raise ModelError("could not separate the plant's poles into modes (clustered poles); "
                             "give the plant in modal form")
        r = zr[:, :size]
        l_ = zl[:, :size]
        g = l_.T @ r
        ab = np.linalg.solve(g, l_.T @ a @ r)
        bb = np.linalg.solve(g, l_.T @ b)
        cb = c @ r
        blocks.append((ab, bb, cb))
    return blocks


def _pack(blocks, labels):
    """2x2 and 1x1 discrete blocks to rows for the core; real poles are paired."""
    rows, lab, single = [], [], []
    for (ab, bb, cb), name in zip(blocks, labels):
        if ab.shape[0] == 2:
            rows.append([ab[0, 0], ab[0, 1], ab[1, 0], ab[1, 1], bb[0], bb[1], cb[0], cb[1]])
            lab.append(name)
        else:
            single.append((ab[0, 0], bb[0], cb[0], name))
    for i in range(0, len(single), 2):
        p = single[i]
        q = single[i + 1] if i + 1 < len(single) else (0.0, 0.0, 0.0, "")
        rows.append([p[0], 0.0, 0.0, q[0], p[1], q[1], p[2], q[2]])
        lab.append(" + ".join(x for x in (p[3], q[3]) if x))
    return np.array(rows), tuple(lab)


def as_discrete(plant, ts: float | None = None) -> DiscretePlant:
    """Any supported plant as a :class:`DiscretePlant` at sample time ``ts`` [s].

    ``plant`` is a :class:`ModalPlant`, a :class:`DiscretePlant`, or a python-control /
    scipy.signal LTI (continuous: decoupled into modal blocks, each discretised exactly by
    ZOH; discrete: decoupled as it is, and its dt must equal ``ts`` when both are given).
    """
    if isinstance(plant, ModalPlant):
        if ts is None:
            raise InputError("ts is needed to discretise a continuous plant [s]")
        return plant.discretize(ts)
    if isinstance(plant, DiscretePlant):
        if ts is not None and not np.isclose(plant.ts, ts, rtol=1e-12, atol=0):
            raise InputError(f"plant sample time {plant.ts!r} s differs from ts = {ts!r} s")
        return plant
    a, b, c, d, dt = _state_space(plant)
    if np.any(d != 0):
        raise ModelError(f"plant has direct feedthrough D = {d.ravel()[0]!r}; it must be strictly "
                         "proper (force cannot move the position within the same sample)")
    if dt:
        if ts is not None and not np.isclose(dt, ts, rtol=1e-12, atol=0):
            raise InputError(f"plant sample time dt = {dt!r} s differs from ts = {ts!r} s")
        ts = dt
        blocks = _decouple(a, b, c, origin=1.0)
        labels = [f"poles {np.linalg.eigvals(ab)[0]:.4g}" for ab, _, _ in blocks]
        rows, lab = _pack(blocks, labels)
        return DiscretePlant(rows, ts, lab)
    if ts is None:
        raise InputError("ts is needed to discretise a continuous plant [s]")
    ts = check_real("ts", ts, lo=0, lo_open=True, unit="s")
    out, labels = [], []
    for ab, bb, cb in _decouple(a, b, c, origin=0.0):
        ad, bd = _zoh(ab, bb, ts)
        out.append((ad, bd, cb))
        labels.append(f"poles {np.linalg.eigvals(ab)[0]:.4g}")
    rows, lab = _pack(out, labels)
    return DiscretePlant(rows, ts, lab)
