"""Any LTI plant split into decoupled modal blocks (no polynomials anywhere).

What the rest of the package needs from a python-control or scipy.signal system: its state
space (:func:`state_space`), the split of that state space into decoupled real blocks of
one or two states (:func:`decouple`), the rigid body taken out of a continuous plant
(:func:`split_rigid_body`), and the exact zero-order hold of a block (:func:`zoh`).

The blocks come from spectral projectors of ordered real Schur forms of A and A^T, so a
plant given as a 12th-order transfer function keeps its 500 nm flexible effect next to a
0.08 m rigid-body motion: expanding the modes into one polynomial would lose it.
"""

from __future__ import annotations

from sys import modules

import numpy as np

from .checks import as_real_array
from .errors import InputError, ModelError

__all__ = ["check_freqs", "state_space", "cluster_tol", "decouple", "second_order_numerator", "split_rigid_body",
           "pack_blocks", "zoh"]


def check_freqs(freq_hz) -> np.ndarray:
    """``freq_hz`` as a float array, every entry finite and > 0 [Hz], or :class:`InputError`.

    Parameters
    ----------
    freq_hz : array_like
        Frequencies [Hz], any shape.
    """
    f = as_real_array("freq_hz", freq_hz, "Hz")
    ok = np.isfinite(f) & (f > 0)
    if not np.all(ok):
        bad = float(f[~ok].ravel()[0])
        raise InputError(f"freq_hz contains {bad!r}: frequencies must be finite and > 0 [Hz]")
    return f


def state_space(sys):
    """(A, B, C, D, dt) of a SISO python-control or scipy.signal LTI, as float arrays.

    Parameters
    ----------
    sys : control.LTI or scipy.signal.lti / dlti
        The system; dt is 0.0 for a continuous one.

    Returns
    -------
    a : ndarray (n, n)
    b : ndarray (n,)
    c : ndarray (n,)
    d : ndarray (1, 1)
    dt : float

    Raises
    ------
    ModelError
        Not an LTI, not SISO, no states, a non-finite entry, or dt=True (unspecified).
    """
    # an object of a library not yet imported cannot be one of its systems: look, don't import
    sig = modules.get("scipy.signal")
    control = modules.get("control")
    if sig is not None and isinstance(sys, (sig.lti, sig.dlti)):
        ss = sys.to_ss()
        dt = getattr(sys, "dt", None) or 0.0
        a, b, c, d = ss.A, ss.B, ss.C, ss.D
    elif control is not None and isinstance(sys, control.LTI):
        if sys.ninputs != 1 or sys.noutputs != 1:
            raise ModelError(f"plant must be SISO (force in, position out); got {sys.ninputs} inputs "
                             f"and {sys.noutputs} outputs")
        if sys.dt is True:
            raise ModelError("plant is discrete with an unspecified sample time (dt=True); give dt")
        ss = control.ss(sys)
        dt = 0.0 if sys.dt is None else sys.dt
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


def cluster_tol(a: np.ndarray, origin: float = 0.0) -> float:
    """Eigenvalues of ``a`` closer than this are one cluster (a defective pair splits by ~sqrt(eps)).

    Parameters
    ----------
    a : ndarray (n, n)
        The state matrix.
    origin : float
        Where the rigid body's double pole sits: 0 (continuous) or 1 (discrete).
    """
    lam = np.linalg.eigvals(a)
    return 1e-6 * max(1.0, float(np.max(np.abs(lam - origin))), abs(origin))


def decouple(a, b, c, *, origin: float):
    """Split (a, b, c) into decoupled real blocks of size 1 or 2: a list of (ab, bb, cb).

    Eigenvalues are grouped into clusters: a complex pair with its conjugate, and eigenvalues
    closer than :func:`cluster_tol` together (the rigid body's defective double pole at
    ``origin``). For each cluster the right invariant subspace R (of A) and the left one L
    (of A^T) come from ordered real Schur forms; the block is ``(L^T R)^-1 L^T [A R, b]`` and
    ``c R``: exact, and the blocks are decoupled because L_j^T R_i = 0 for different clusters.

    Parameters
    ----------
    a, b, c : ndarray
        State space of a SISO system (b and c 1-D).
    origin : float
        0 for a continuous system, 1 for a discrete one.

    Raises
    ------
    ModelError
        More than two poles in one cluster (a repeated mode, a triple integrator), or
        clusters the Schur ordering cannot separate.
    """
    import scipy.linalg

    # Balance first (a diagonal similarity, exact in binary): realisations from transfer
    # functions are scaled over many decades, and the projectors below would inherit that.
    _, (scale, _) = scipy.linalg.matrix_balance(a, permute=False, separate=True)
    a = a * (1.0 / scale)[:, None] * scale[None, :]
    b = b / scale
    c = c * scale
    lam = np.linalg.eigvals(a)
    tol = cluster_tol(a, origin)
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


def second_order_numerator(ab, bb, cb):
    """(n1, n0) of a 2x2 block: its transfer function is (n1 s + n0) / det(sI - ab).

    Parameters
    ----------
    ab, bb, cb : ndarray
        The block as :func:`decouple` gives it: (2, 2), (2,) and (2,).
    """
    adj = np.array([[-ab[1, 1], ab[0, 1]], [ab[1, 0], -ab[0, 0]]])
    return float(cb @ bb), float(cb @ adj @ bb)


def split_rigid_body(a, b, c):
    """The rigid body of a continuous plant: ``P = 1/(m s^2) + v/s + G(s)``.

    Parameters
    ----------
    a, b, c : ndarray
        Continuous state space of the plant, force [N] to position [m] (b and c 1-D).

    Returns
    -------
    mass : float
        m [kg], > 0.
    velocity_term : float
        v [m/(N s)]: zero for eq. 1 (a rigid body has no 1/s term of its own).
    others : list of (ab, bb, cb)
        The decoupled blocks of G(s), each of one or two states.

    Raises
    ------
    ModelError
        No double integrator at s = 0, a single one, or a non-positive 1/m.
    """
    tol = cluster_tol(a)
    rigid, others = [], []
    for block in decouple(a, b, c, origin=0.0):
        ab = block[0]
        if np.all(np.abs(np.linalg.eigvals(ab)) <= tol):
            if ab.shape[0] != 2:
                raise ModelError("plant has a single integrator at s = 0, not a rigid-body double integrator")
            rigid.append(second_order_numerator(*block))
        else:
            others.append(block)
    if len(rigid) != 1:
        raise ModelError("plant has no double integrator at s = 0 (no rigid-body mode): "
                         f"found {2 * len(rigid)} poles there, eq. 1 needs exactly 2")
    n1, n0 = rigid[0]
    if not n0 > 0:
        raise ModelError(f"rigid-body gain 1/m = {n0!r} is not positive: the mass would be negative")
    return 1.0 / n0, n1, others


def zoh(a: np.ndarray, b: np.ndarray, ts: float):
    """Exact ZOH of x' = a x + b u over ``ts``: expm of the augmented matrix [[a, b], [0, 0]] ts.

    Parameters
    ----------
    a : ndarray (n, n)
    b : ndarray (n,)
    ts : float
        Sample time [s].

    Returns
    -------
    ad : ndarray (n, n)
    bd : ndarray (n,)
    """
    import scipy.linalg

    n = a.shape[0]
    m = np.zeros((n + 1, n + 1))
    m[:n, :n] = a * ts
    m[:n, n] = b * ts
    e = scipy.linalg.expm(m)
    return e[:n, :n], e[:n, n]


def pack_blocks(blocks, labels):
    """2x2 and 1x1 discrete blocks to the core's rows ``a11 a12 a21 a22 b1 b2 c1 c2``; real
    poles are paired into diagonal 2x2 blocks.

    Parameters
    ----------
    blocks : list of (ab, bb, cb)
        Discrete blocks of one or two states.
    labels : list of str
        What each block is.

    Returns
    -------
    rows : ndarray (n_rows, 8)
    labels : tuple of str
    """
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
    if not rows:
        raise InputError("a plant needs at least one block")
    return np.array(rows), tuple(lab)
