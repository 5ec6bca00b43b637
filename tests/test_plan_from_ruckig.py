"""snapff.plan_from and snapff.stop at 3rd order held to Ruckig, the independent oracle issue 21
names: Ruckig (pip package ``ruckig``, its Community Version) computes the continuous-time,
time-optimal jerk-limited trajectory from a state (position, velocity, acceleration) to a target
state. snapff's plan keeps every phase a whole number of samples, so it cannot be shorter (up to
the 1e-12 tolerance of the bounds) and the issue asks it to be within 4 samples longer.

The cases are fixed (seeded): states at random samples of random running 3rd-order plans,
retargeted to random targets within twice the move's distance, or stopped; and moves from rest.
Ruckig's conventions (its README): ``Trajectory.duration`` is the duration in seconds of the
continuous trajectory (``DurationDiscretization.Continuous``, the default); a move to a target
ends at rest there (target velocity and acceleration 0); a stop is Ruckig's velocity interface
(``ControlInterface.Velocity``) to velocity and acceleration 0, the position free, as
snapff.stop. Every start here is a state of a plan within the bounds, so Ruckig's handling of a
start beyond them does not come in. Its numerical range (limits below 1e9, durations below
7e3 s) holds for these bounds.

Measured on the committed planner over these 600 cases, (snapff - ruckig) / ts in samples:
retargets min 0.09, median 0.76, max 3.2; stops 0.001, 0.50, 1.9; from rest 0.002, 1.0, 2.4
(all: 0.001, 0.77, 3.2): every case within 4 samples. Cases beyond it would be marked xfail
(strict) in GAPS with their numbers, so that they turn green when the planner closes the gap.
Four were before the planner's starts under a lowered or held plateau, for a stop that lands
on the target, and for bang-bang arcs (with a hold at the acceleration bound) came:
retarget-83 (188 samples over, from a cruise just under the velocity bound) is 1.1 now,
retarget-84 (32, from the acceleration bound: Ruckig first lowers the acceleration, then holds
the bound) 1.2, retarget-117 (19, a target about a stopping distance ahead from a
deceleration) 2.0, retarget-181 (27) 1.3.
"""
import numpy as np
import pytest

import snapff
from ruckig_oracle import ruckig_duration as _ruckig_duration  # tests/ruckig_oracle.py

N_EACH = 200         # cases of each kind
WITHIN = 4.0         # samples over Ruckig's duration the issue allows
BELOW = 1e-3         # samples snapff may come under it: the roundings only (it cannot be shorter)


def _cases():
    """(id, kind, start, target, v_max, a_max, j_max, ts): kinds retarget, stop, rest."""
    rng = np.random.default_rng(21)
    out = []
    for i in range(3 * N_EACH):
        x = 10 ** rng.uniform(-3, -0.5) * rng.choice([-1.0, 1.0])
        v, a, j = 10 ** rng.uniform(-1.3, 0), 10 ** rng.uniform(0, 1.7), 10 ** rng.uniform(2, 4)
        ts = 10 ** rng.uniform(-4, -3)
        run = snapff.plan(x, v, a, j, ts=ts)
        start = run.state(int(rng.integers(0, run.total_samples)))
        kind = ("retarget", "stop", "rest")[i % 3]
        if kind == "rest":
            start = (0.0, 0.0, 0.0, 0.0)
        target = float(start[0] + x * rng.uniform(-2, 2))
        out.append((f"{kind}-{i // 3:02d}", kind, start, target, v, a, j, ts))
    return out


# measured on the committed planner: snapff's samples against Ruckig's duration in samples,
# states (position m, velocity m/s, acceleration m/s^2), bounds v, a, j, ts (none now)
GAPS: dict[str, str] = {}


def _snapff(kind, start, target, v_max, a_max, j_max, ts):
    if kind == "stop":
        return snapff.stop(start, v_max, a_max, j_max, ts=ts)
    return snapff.plan_from(start, target, v_max, a_max, j_max, ts=ts)


def _gap(case):
    _, kind, start, target, v_max, a_max, j_max, ts = case
    p = _snapff(kind, start, target, v_max, a_max, j_max, ts)
    assert p.order == 3 and p.from_state and (kind == "stop" or p.target == target)
    return (p.total_samples * ts - _ruckig_duration(kind, start, target, v_max, a_max, j_max)) / ts


CASES = _cases()


@pytest.mark.parametrize("case", [
    pytest.param(c, id=c[0], marks=[pytest.mark.xfail(strict=True, reason=GAPS[c[0]])] if c[0] in GAPS else [])
    for c in CASES])
def test_within_four_samples_of_ruckig(case):
    gap = _gap(case)
    assert -BELOW <= gap <= WITHIN, f"{gap:.3f} samples over Ruckig's time-optimal duration"


# Targets about a stopping distance ahead (the random cases above spread them over twice the
# move): a sweep of 4000 such retargets (states phase by phase or at random samples of random
# running plans, half the targets within 5 % of the move of where a stop comes to rest) had 68
# over 4 samples before the arcs template's newer starts (the holds' guides from the time
# scale where the bang-bang guide does not converge), 25 after them, by up to 63 samples. Three
# each of those came within: before 9.9, 15.0, 16.5 samples over, then 0.9, 2.0, 1.5 (now 0.9,
# 1.05, 0.5). The best plan's own shape at the bounds (shape_the_best in plan_from.c, at 3rd
# order too) brought the next four within: a ramp straight to v_max (or -v_max), a cruise and
# the stop, and a stop that holds a_max.
NEAR_THE_STOP = [
    pytest.param((-0.001908317506831214, -0.03032074456740337, -0.2408797979535521), -0.0037943611363421273,
                 (4.191170168537613, 0.24103909838953838, 373.3591024359508), id="near-stop-9.9-before"),
    pytest.param((-0.0001160822905879451, -0.015476205763044247, -1.0317470508696165), -0.0002418443971745679,
                 (1.0091027186653048, 1.041222283969712, 2700.911453110097), id="near-stop-15.0-before"),
    pytest.param((2.404030475020356e-05, 0.005783051842071557, 0.17262841319616584), 5.2805033855516155e-05,
                 (0.8959932525562097, 0.9181828196656636, 353.50214154216286), id="near-stop-16.5-before"),
    # the start's velocity reaches v_max just as full jerk brings its acceleration to 0
    # (Ruckig: that ramp of 55.9 samples, a cruise at v_max, the stop). 63.2 samples over
    # before (the plan swung the acceleration to -0.62 a_max and cruised at 0.82 v_max), 1.15
    # now: the ramp in 56 samples, its last at 0.86 j_max, under v_max by 9e-5 of it
    pytest.param((0.0004144477903150896, 0.028221072413216284, 0.8702533343282554), 0.004117898435690148,
                 (0.034315892286212575, 0.9967268640963932, 62.31945345416796), id="near-stop-ramp-to-v-max"),
    # moving away at 0.88 v_max: braking to the velocity bound the other way, a cruise there,
    # a stop that does not reach a_max (its acceleration a triangle). 98.9 samples over before
    # (the jerk at 0.14 j_max for 349 samples, a hold at a free acceleration), 0.9 now
    pytest.param((-0.0020693996416389247, -0.1260388239555127, -2.584920810329543), -0.013925258515380099,
                 (0.14352179329045825, 6.884131285551032, 191.64020458277264), id="near-stop-away-98.9-before"),
    # the quality bench's: a ramp to -v_max, a cruise there, a stop whose acceleration is a
    # triangle. 58 samples over (357) with the stop's hold taken as held at the velocity
    # bound (0.97 v_max, the acceleration 0.04 a_max: its solve failed), 0.3 now (299)
    pytest.param((-0.00031897666114363697, -0.013474369824856076, -0.11297682916313084), -0.000934842625633266,
                 (0.013902810670707758, 4.887018580398128, 15.133474186960843), id="near-stop-cruise-triangle-58-before"),
    # up to a_max, held, down to 0 exactly at the end, the target where that stop ends (Ruckig
    # 670.6 samples; an LP over the grid's jerks finds 671). 20.4 over before: the plan ended
    # 9 samples later with a small swing of the acceleration and back, as the shaped fit had
    # no row for the hold's level; 0.4 now (671), the stop's last two arcs as their net and
    # the hold's level a row of the fit with a switch sample after the hold
    pytest.param((-0.01671724434927767, -0.19096708966516812, 0.07811979328033614), -0.03252354106518726,
                 (0.4046241771944318, 1.5103773022247917, 34.84934256909177), id="near-stop-held-a-max-20.4-before"),
    # a_max held almost to the end, after an opposite sample first (Ruckig 117.1; the LP over the
    # grid's jerks 118): 4.9 over before, where the hold's level was a row of the fit only if
    # the variant's guess had it at the bound; now found in the guess solved too (0.9)
    pytest.param((-0.00019797989038545174, -0.013070876133520157, 0.15045612815562776), -0.0003881689217270366,
                 (0.03180371003344876, 0.45514926681833995, 604.4139210977746), id="near-stop-held-a-max-4.9-before"),
    # from 0.995 a_max, the target 7.8e-7 short of where the stop rests (Ruckig 194.1; an LP
    # over the grid's jerks 195): 11.9 over before, where the least time's first arc (0.03
    # samples) was followed by a level row at a_max that its empty hold only passed near; 0.9 now
    pytest.param((4.760276691392119e-05, 0.004266391127960159, 0.19503502299246442), 0.00020117655307266526,
                 (0.981538878737117, 0.19610576371978589, 18.251771860775367), id="near-stop-empty-hold-11.9-before"),
]


@pytest.mark.parametrize("start, target, bounds", NEAR_THE_STOP)
def test_near_the_stop_within_four_samples_of_ruckig(start, target, bounds):
    ts = 0.25e-3
    gap = _gap(("near", "retarget", start, target, *bounds, ts))
    assert -BELOW <= gap <= WITHIN, f"{gap:.3f} samples over Ruckig's time-optimal duration"


def test_the_oracle_itself():
    """Ruckig on a case with a closed form: from rest, 3rd order, every bound reached (jerk
    phases a/j, acceleration phases v/a - a/j, a cruise x/v - v/a): duration x/v + v/a + a/j."""
    x, v, a, j = 0.08, 0.5, 10.0, 2000.0
    assert _ruckig_duration("rest", (0.0, 0.0, 0.0, 0.0), x, v, a, j) == pytest.approx(
        x / v + v / a + a / j, rel=1e-12)
    # a stop from cruise: the deceleration of the same profile, v/a + a/j
    assert _ruckig_duration("stop", (0.0, v, 0.0, 0.0), 0.0, v, a, j) == pytest.approx(v / a + a / j, rel=1e-12)
