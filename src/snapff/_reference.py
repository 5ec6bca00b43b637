"""An extended-precision closed-loop simulation, as an independent oracle for tests and
benchmarks: the same discrete coefficients, np.longdouble arithmetic, a plain Python loop
over the plant blocks and the controller's state space. Slow (tens of microseconds per
sample); not part of the public API."""

import numpy as np


def longdouble_error(dplant, controller, reference, feedforward, friction=None):
    """Servo error r - y of the loop of :func:`snapff.simulate` (no sensor effects), with a
    :class:`snapff.Friction` at the plant input when given (from the plant's velocity, the
    rigid body's velocity, else the sum of its blocks' second states, with the core's discrete
    stick-slip law)."""
    L = np.longdouble
    blocks = np.asarray(dplant.blocks).astype(L)
    ac, bc, cc, dc = (np.asarray(x).astype(L) for x in controller.matrices())
    x1 = np.zeros(blocks.shape[0], dtype=L)
    x2 = np.zeros(blocks.shape[0], dtype=L)
    xc = np.zeros(ac.shape[0], dtype=L)
    r = np.asarray(reference).astype(L)
    f = np.asarray(feedforward).astype(L)
    out = np.empty(r.size, dtype=L)
    a11, a12, a21, a22, b1, b2, c1, c2 = blocks.T
    rigid = a11[0] == 1 and a21[0] == 0 and a22[0] == 1 and c1[0] == 1 and c2[0] == 0
    for k in range(r.size):
        e = r[k] - np.sum(c1 * x1 + c2 * x2)
        u = cc[0] @ xc + dc[0, 0] * e + f[k]
        xc = ac @ xc + bc[:, 0] * e
        if friction is not None:     # the discrete stick-slip law of the core (loop.h)
            fb = slice(0, 1) if rigid else slice(None)
            v = np.sum(x2[fb])
            viscous = L(friction.viscous) * v
            b = np.sum(b2[fb])
            w = np.sum(a21[fb] * x1[fb] + a22[fb] * x2[fb]) + b * (u - viscous)
            hold = L(friction.stribeck if friction.stribeck > 0 else friction.coulomb)
            if b > 0 and abs(w) <= b * hold:
                fc = w / b
            else:
                level = L(friction.coulomb)
                if friction.stribeck > 0:
                    level = level + (L(friction.stribeck) - L(friction.coulomb)) * np.exp(-(v / L(friction.stribeck_velocity)) ** 2)
                fc = np.sign(w) * level
            u = u - (fc + viscous)
        x1, x2 = a11 * x1 + a12 * x2 + b1 * u, a21 * x1 + a22 * x2 + b2 * u
        out[k] = e
    return out
