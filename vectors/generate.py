#!/usr/bin/env python3
"""Reference vectors for the C tests, computed with numpy and scipy only -- nothing of
snapff's own code -- and written as whitespace-separated text with '#' comment headers.

    python vectors/generate.py [OUTDIR]        (default: the folder of this script)

mode_zoh.txt      exact ZOH of a flexible mode x'' + 2 zeta w x' + w^2 x = g u:
                  scipy.linalg.expm of the augmented matrix [[A ts, b ts], [0, 0]]
rigid_zoh.txt     exact ZOH of the rigid body x'' = u / m, the same way
plan_phases.txt   the phase structure of the symmetric profiles, from their definition
plan_optimal.txt  the fewest samples of small moves: a brute force over whole-sample
                  phase lengths, each candidate integrated sample by sample

tests/test_vectors.py regenerates them and checks that the committed files are identical.
"""
import math
import os
import platform
import sys
from pathlib import Path

# scipy's expm multiplies through OpenBLAS, whose kernel (with FMA or without) depends on
# the CPU; its generic x86-64 kernel makes the files the same on every x86-64 machine.
if platform.machine().lower() in ("x86_64", "amd64"):
    os.environ["OPENBLAS_CORETYPE"] = "Prescott"

import numpy as np  # noqa: E402
import scipy.linalg  # noqa: E402

HERE = Path(__file__).resolve().parent


def fmt(v):
    """Integers as integers; reals as the shortest text that reads back as the same double
    (C's strtod too), 'inf' for +inf."""
    if isinstance(v, (int, np.integer)):
        return str(int(v))
    return repr(float(v))


def write(path, header, rows):
    lines = ["# " + h if h else "#" for h in header]
    lines += [" ".join(fmt(v) for v in row) for row in rows]
    path.write_text("\n".join(lines) + "\n")


def zoh(a, b, ts):
    """expm of [[a ts, b ts], [0, 0]]: (A_d, b_d) of the exact zero-order hold."""
    n = a.shape[0]
    m = np.zeros((n + 1, n + 1))
    m[:n, :n] = a * ts
    m[:n, n] = b * ts
    e = scipy.linalg.expm(m)
    return e[:n, :n], e[:n, n]


# ---- ZOH of a mode and of the rigid body ---------------------------------------------

DAMPINGS = [0.0, 1e-6, 1e-3, 0.02, 0.1, 0.3, 0.5, 0.7, 0.9, 0.99, 0.999]
SAMPLE_TIMES = [0.25e-3, 1e-4, 1e-3]            # [s]
GAINS = [0.1, -0.1, 0.0371, -2.5]               # k / m [1/kg]


def mode_cases():
    """(omega, damping, gain_per_mass, ts): omega ts on a log grid over [1e-8, 3] for every
    damping, then named cases."""
    cases = []
    wts = np.logspace(-8.0, math.log10(3.0), 41)
    for i, x in enumerate(wts):
        for j, z in enumerate(DAMPINGS):
            ts = SAMPLE_TIMES[(i + j) % len(SAMPLE_TIMES)]
            cases.append((float(x) / ts, z, GAINS[(i + 2 * j) % len(GAINS)], ts))
    two_pi = 2.0 * math.pi
    for f_hz, g in [(600.0, 0.1), (1100.0, -0.1), (2500.0, 0.1)]:   # the reference axis
        cases.append((two_pi * f_hz, 0.02, g, 0.25e-3))
    cases.append((two_pi * 1e-3, 0.02, 0.1, 0.25e-3))               # a 1 mHz mode at 4 kHz
    cases.append((two_pi * 1e-3, 0.999, 0.1, 0.25e-3))
    return cases


def mode_rows():
    rows = []
    for w, z, g, ts in mode_cases():
        a = np.array([[0.0, 1.0], [-w * w, -2.0 * z * w]])
        b = np.array([0.0, g])
        ad, bd = zoh(a, b, ts)
        rows.append([w, z, g, ts, ad[0, 0], ad[0, 1], ad[1, 0], ad[1, 1], bd[0], bd[1]])
    return rows


def rigid_rows():
    rows = []
    for m in [10.0, 0.5, 1234.5, 3e-3]:
        for ts in SAMPLE_TIMES:
            a = np.array([[0.0, 1.0], [0.0, 0.0]])
            b = np.array([0.0, 1.0 / m])
            ad, bd = zoh(a, b, ts)
            rows.append([m, ts, ad[0, 0], ad[0, 1], ad[1, 0], ad[1, 1], bd[0], bd[1]])
    return rows


# ---- plans ---------------------------------------------------------------------------

def phase_table(order):
    """(sign of the top derivative, level of the phase's length) for every phase.

    A profile of order L is a pulse of level L. A pulse of level m > 1 is a pulse of level
    m - 1, a hold of n_m samples (top derivative zero), and the negated pulse of level
    m - 1; a pulse of level 1 is n_1 samples of the top derivative at +-A. Levels are
    numbered from 0 here: level 0 is n_1 (snap in 4th order), the last one the cruise."""
    def pulse(m, sign):
        if m == 1:
            return [(sign, 0)]
        return pulse(m - 1, sign) + [(0, m - 1)] + pulse(m - 1, -sign)
    return pulse(order, 1)


def candidates(order, n_max):
    """Every vector of phase lengths per level (n_1 >= 1, the others >= 0) whose move
    takes at most n_max samples, and its sample count."""
    table = phase_table(order)
    weight = [sum(1 for _, lev in table if lev == k) for k in range(order)]
    out = []

    def rec(prefix, used):
        k = len(prefix)
        if k == order:
            out.append(prefix)
            return
        lo = 1 if k == 0 else 0
        for n in range(lo, (n_max - used) // weight[k] + 1):
            rec(prefix + [n], used + n * weight[k])
    rec([], 0)
    c = np.array(out, dtype=np.int64)
    return c, c @ np.array(weight, dtype=np.int64)


def unit_profiles(order, n_max, h):
    """For every candidate: the distance and the peak velocity, acceleration and jerk at
    the sample instants of the profile whose top derivative is +-1, integrated exactly
    (its polynomial) over every sample."""
    table = phase_table(order)
    c, total = candidates(order, n_max)
    signs = np.array([s for s, _ in table], dtype=float)
    lengths = c[:, [lev for _, lev in table]]                 # (M, phases)
    ends = np.cumsum(lengths, axis=1)
    m = len(c)
    p, v, a, j, s = (np.zeros(m) for _ in range(5))
    pk_v, pk_a, pk_j = np.zeros(m), np.zeros(m), np.zeros(m)
    for k in range(n_max):
        active = k < total
        phase = np.minimum((ends <= k).sum(axis=1), len(table) - 1)
        top = signs[phase]
        if order == 4:
            s = top
        elif order == 3:
            j = top
        else:
            a = top
        p1 = p + h * (v + h * (a / 2 + h * (j / 6 + h * s / 24)))
        v1 = v + h * (a + h * (j / 2 + h * s / 6))
        a1 = a + h * (j + h * s / 2) if order >= 3 else a
        j1 = j + h * s if order == 4 else j
        p, v = np.where(active, p1, p), np.where(active, v1, v)
        a, j = np.where(active, a1, a), np.where(active, j1, j)
        pk_v = np.where(active, np.maximum(pk_v, np.abs(v)), pk_v)
        pk_a = np.where(active, np.maximum(pk_a, np.abs(a)), pk_a)
        pk_j = np.where(active, np.maximum(pk_j, np.abs(j)), pk_j)
    peaks = [pk_v, pk_a, pk_j, np.ones(m)][:order]
    if order >= 3:
        peaks[order - 1] = np.ones(m)   # the top derivative is exactly +-1
    return total, p, peaks


def fewest_samples(profiles, x, bounds):
    """The smallest sample count of a candidate that reaches x within the bounds, with the
    amplitude as large as they allow; None if no candidate does."""
    total, dist, peaks = profiles
    amp = np.full(len(total), np.inf)
    for pk, bound in zip(peaks, bounds):
        amp = np.minimum(amp, bound / pk)
    ok = amp * dist >= x * (1 - 1e-12)
    return int(total[ok].min()) if ok.any() else None


class Lcg:
    """The C tests' generator: deterministic on every platform."""

    def __init__(self, seed):
        self.state = seed

    def uniform(self, lo, hi):
        self.state = (self.state * 1664525 + 1013904223) % 2**32
        return lo + (hi - lo) * (self.state >> 8) / 16777216.0


H = 1e-3            # sample time of the plan cases [s]
N_MAX = 112         # the brute force looks at every move of up to this many samples


def plan_rows():
    """Random small moves (bounds that are all reached or nearly), each in 2nd, 3rd and
    4th order, then 4th-order moves with a long snap phase (j / (d h) of 33 .. 100
    samples, the planner's convex search over it); moves longer than N_MAX are skipped."""
    profiles = {order: unit_profiles(order, N_MAX, H) for order in (2, 3, 4)}
    rows = []
    rng = Lcg(2024)
    for snap_lo, snap_hi, orders, n_cases in [(0.3, 4.0, (2, 3, 4), 200), (33.0, 100.0, (4,), 100)]:
        done = 0
        while done < n_cases:
            x = 10 ** rng.uniform(-7, -4)
            v = x / (H * rng.uniform(3, 25))
            a = v / (H * rng.uniform(0.5, 10))
            j = a / (H * rng.uniform(0.3, 6))
            d = j / (H * rng.uniform(snap_lo, snap_hi))
            found = []
            for order in orders:
                bounds = [v, a, j, d][:order]
                n = fewest_samples(profiles[order], x, bounds)
                if n is None:
                    break
                found.append([order, x, v, a, j if order >= 3 else math.inf,
                              d if order == 4 else math.inf, H, n])
            if len(found) == len(orders):
                rows += found
                done += 1
    return rows


# ---- files ---------------------------------------------------------------------------

def main(outdir):
    outdir = Path(outdir)
    outdir.mkdir(parents=True, exist_ok=True)
    generated = "Generated by vectors/generate.py; do not edit."
    write(outdir / "mode_zoh.txt", [
        "Exact ZOH of a flexible mode  x'' + 2 zeta w x' + w^2 x = g u,  states (x, x'), c = [1 0]:",
        "A = [[0, 1], [-w^2, -2 zeta w]], b = [0, g];  [[Ad, bd], [0, 1]] = scipy.linalg.expm([[A ts, b ts], [0, 0]]).",
        "omega ts on a log grid over [1e-8, 3] for each damping in [0, 0.999]; then the reference",
        "axis's modes (600, 1100, 2500 Hz, zeta 0.02, 4 kHz) and a 1 mHz mode at 4 kHz.",
        generated,
        "",
        "omega[rad/s] damping gain_per_mass[1/kg] ts[s] a11 a12 a21 a22 b1 b2",
    ], mode_rows())
    write(outdir / "rigid_zoh.txt", [
        "Exact ZOH of the rigid body  x'' = u / m,  states (x, x'), c = [1 0]:",
        "A = [[0, 1], [0, 0]], b = [0, 1/m];  [[Ad, bd], [0, 1]] = scipy.linalg.expm([[A ts, b ts], [0, 0]]).",
        generated,
        "",
        "mass[kg] ts[s] a11 a12 a21 a22 b1 b2",
    ], rigid_rows())
    phase_rows = [[order, i, sign, level]
                  for order in (2, 3, 4) for i, (sign, level) in enumerate(phase_table(order))]
    write(outdir / "plan_phases.txt", [
        "Phases of the symmetric rest-to-rest profiles of order 2, 3 and 4 (3, 7 and 15 phases).",
        "A profile of order L is a pulse of level L; a pulse of level m > 1 is a pulse of level",
        "m - 1, a hold of n_m samples (top derivative zero) and the negated pulse of level m - 1;",
        "a pulse of level 1 is n_1 samples of the top derivative at +A or -A.",
        "sign: of the top derivative in the phase (+1, 0, -1); level: 0 for n_1 (the top",
        "derivative's pulse) .. L-1 for the cruise, so the phase lasts n_(level+1) samples.",
        generated,
        "",
        "order phase sign level",
    ], phase_rows)
    write(outdir / "plan_optimal.txt", [
        "Fewest samples of a rest-to-rest move within the bounds, by brute force: every vector",
        "of whole-sample phase lengths of up to %d samples in all, its profile (top derivative" % N_MAX,
        "+-1, phases as in plan_phases.txt) integrated exactly sample by sample, its peaks taken",
        "at the sample instants, the amplitude the largest the bounds allow; feasible if it",
        "reaches the distance to a relative 1e-12. Orders below 4 have j_max and/or d_max inf.",
        generated,
        "",
        "order distance[m] v_max[m/s] a_max[m/s^2] j_max[m/s^3] d_max[m/s^4] ts[s] fewest_samples",
    ], plan_rows())


if __name__ == "__main__":
    main(sys.argv[1] if len(sys.argv) > 1 else HERE)
