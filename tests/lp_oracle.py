"""An independent oracle for the planner: the fewest samples of any profile whose snap is
constant over each sample, |s| <= d_max, and |j|, |a|, |v| within their bounds at every sample,
from a state (position, velocity, acceleration, jerk) to rest at a target. For a given count it
is a linear feasibility problem over the snap sequence; this solves it sparse (the states as
variables, scaled by their bounds, the snap as s / d_max) with scipy's HiGHS interior-point
method (the simplex failed numerically on it), and bisects on the count.

The issue's oracle holds the bounds at the samples only. The planner holds them between
samples too, where the acceleration and velocity (quadratic and cubic in time within a sample)
may pass them: ``between=M`` holds |a| and |v| at M - 1 evenly spaced instants within each
sample as well. That is still a relaxation of the planner's constraint (so still a lower bound
on its count), and a tighter one: on one phase-by-phase retarget the samples-only optimum (90)
passes a_max by 1.5-2 % between samples, and with M = 8 or 32 the fewest are 91."""
import numpy as np
import scipy.sparse as sp
from scipy.optimize import linprog


def _within_samples(n, x_start, sc, d_max, h, between):
    """The rows |a(t)|, |v(t)| <= 1 (scaled) at t = h m / between, m = 1 .. between - 1, within
    each of the n samples, over the variables of :func:`feasible` (A_ub, b_ub)."""
    rows, cols, vals, rhs = [], [], [], []
    r = 0
    for m in range(1, between):
        t = h * m / between
        phi = np.array([[1, t, t ** 2 / 2, t ** 3 / 6], [0, 1, t, t ** 2 / 2], [0, 0, 1, t]])
        b_t = np.array([t ** 4 / 24, t ** 3 / 6, t ** 2 / 2])
        for k in range(n):                            # within sample k, from the state at k
            for c in (1, 2):                          # the velocity, the acceleration
                const, coef = 0.0, {k: b_t[c] * d_max / sc[c]}
                for cc in range(c, 4):
                    if k == 0:
                        const += phi[c, cc] * x_start[cc] / sc[c]
                    else:
                        coef[n + 4 * (k - 1) + cc] = phi[c, cc] * sc[cc] / sc[c]
                for sign in (1.0, -1.0):
                    for col, v in coef.items():
                        rows.append(r); cols.append(col); vals.append(sign * v)
                    rhs.append(1.0 - sign * const)
                    r += 1
    return sp.csr_matrix((vals, (rows, cols)), shape=(r, 5 * n)), np.array(rhs)


def feasible(start, target, n, *, v_max, a_max, j_max, d_max, ts, between=0) -> bool:
    """Whether n samples of constant snap can take ``start`` = (p, v, a, j) to rest at ``target``
    within the bounds at every sample (and, with ``between`` = M > 1, at M - 1 instants within
    each sample)."""
    p0, v0, a0, j0 = (float(x) for x in start)
    sc = np.array([max(abs(target - p0), abs(p0), 1e-12), v_max, a_max, j_max])   # scales of p, v, a, j
    h = ts
    # one sample of constant snap s, exactly: x_k = A x_{k-1} + B s_{k-1}
    a_mat = np.array([[1, h, h ** 2 / 2, h ** 3 / 6], [0, 1, h, h ** 2 / 2], [0, 0, 1, h], [0, 0, 0, 1]])
    b_vec = np.array([h ** 4 / 24, h ** 3 / 6, h ** 2 / 2, h])
    nx = 5 * n                                        # snaps, then the states at samples 1..n
    rows, cols, vals, rhs = [], [], [], []
    x_start = np.array([p0, v0, a0, j0])
    for k in range(1, n + 1):
        for c in range(4):
            r = 4 * (k - 1) + c                       # the row, divided by the component's scale
            rows.append(r); cols.append(n + 4 * (k - 1) + c); vals.append(1.0)
            if k > 1:
                for cc in range(4):
                    if a_mat[c, cc] != 0:
                        rows.append(r); cols.append(n + 4 * (k - 2) + cc); vals.append(-a_mat[c, cc] * sc[cc] / sc[c])
                rhs.append(0.0)
            else:
                rhs.append(float(a_mat[c] @ x_start) / sc[c])
            rows.append(r); cols.append(k - 1); vals.append(-b_vec[c] * d_max / sc[c])
    a_eq = sp.csr_matrix((vals, (rows, cols)), shape=(4 * n, nx))
    lb = np.r_[np.full(n, -1.0), np.tile([-np.inf, -1.0, -1.0, -1.0], n)]
    ub = np.r_[np.full(n, 1.0), np.tile([np.inf, 1.0, 1.0, 1.0], n)]
    end = n + 4 * (n - 1) + np.arange(4)              # at rest at the target
    lb[end] = ub[end] = [target / sc[0], 0.0, 0.0, 0.0]
    a_ub, b_ub = _within_samples(n, x_start, sc, d_max, h, between) if between > 1 else (None, None)
    res = linprog(np.zeros(nx), A_ub=a_ub, b_ub=b_ub, A_eq=a_eq, b_eq=np.array(rhs),
                  bounds=np.column_stack([lb, ub]), method="highs-ipm")
    return res.status == 0


def fewest_samples(start, target, guess: int, **bounds) -> int:
    """The fewest samples (bisection on :func:`feasible`, from a count near ``guess``)."""
    lo, hi = max(guess // 2, 0), max(guess, 1)
    while not feasible(start, target, hi, **bounds):
        lo, hi = hi, 2 * hi
    while hi - lo > 1:
        mid = (lo + hi) // 2
        if feasible(start, target, mid, **bounds):
            hi = mid
        else:
            lo = mid
    return hi
