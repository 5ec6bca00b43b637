"""snapff.plan_from and snapff.stop: moves from any state, held to the LP oracle of the tests
(tests/lp_oracle.py, scipy's HiGHS) on fixed retargets of Table I, and to the plan's own rest
from its samples; bounds at every sample; the start exact; refusals named."""
import math

import numpy as np
import pytest

import snapff
from lp_oracle import fewest_samples

TS = 0.25e-3
B = (0.5, 10.0, 2000.0, 1e6)
KW = dict(v_max=0.5, a_max=10.0, j_max=2000.0, d_max=1e6, ts=TS)


@pytest.fixture(scope="module")
def table1():
    return snapff.plan(0.08, *B, ts=TS)


def _holds(p, start, bounds):
    s = p.sample()
    assert (s.position[0], s.velocity[0], s.acceleration[0], s.jerk[0]) == tuple(start)
    for sig, b in zip((s.velocity, s.acceleration, s.jerk, s.snap), bounds):
        assert np.max(np.abs(sig)) <= b * (1 + 1e-12)
    assert abs(p.final_position - p.target) <= 1e-12 * max(abs(p.distance), 1e-3)


def _restart(x, bounds, ts, k):
    """The running plan of x under bounds, and the same target from its sample k (its start and
    bounds held): the running plan's samples left from k, and the plan."""
    run = snapff.plan(x, *bounds, ts=ts)
    p = snapff.plan_from(run.state(k), x, *bounds, ts=ts)
    _holds(p, run.state(k), bounds)
    return run.total_samples - k, p


@pytest.mark.parametrize("k", [0, 1, 100, 300, 434, 700, 860])
def test_same_target_gives_the_remaining_samples(table1, k):
    p = snapff.plan_from(table1.state(k), 0.08, *B, ts=TS)
    assert p.total_samples == table1.total_samples - k
    _holds(p, table1.state(k), B)


# measured against the LP: 623 / 623, 594 / 594, 428 / 428, 271 / 271, 218 / 218 samples
@pytest.mark.parametrize("k, target", [(434, 0.03), (434, 0.1), (200, 0.05), (700, 0.09), (50, 0.0)])
def test_retarget_within_the_lp_optimum(table1, k, target):
    start = table1.state(k)
    p = snapff.plan_from(start, target, *B, ts=TS)
    n = fewest_samples(start, target, p.total_samples, **KW)
    assert n <= p.total_samples <= math.floor(1.01 * n) + 2
    _holds(p, start, B)


def test_retarget_behind_during_the_acceleration(table1):
    # in the acceleration's plateau at a_max: node 2 opened around the plateau (a slight
    # change of the acceleration over it) takes up the fraction of a sample; the LP's 287
    start = table1.state(100)
    p = snapff.plan_from(start, 0.02, *B, ts=TS)
    assert p.total_samples == 287
    _holds(p, start, B)


def test_stop(table1):
    h = snapff.stop(table1.state(434), *B, ts=TS)
    assert h.total_samples == 228 and h.from_state            # the plan's own deceleration
    assert h.target == pytest.approx(0.05425, abs=1e-12)
    _holds(h, table1.state(434), B)


def test_third_and_second_order():
    t3 = snapff.plan(0.08, 0.5, 10.0, 2000.0, ts=TS)
    p = snapff.plan_from(t3.state(200), 0.01, 0.5, 10.0, 2000.0, ts=TS)
    assert p.order == 3 and p.target == 0.01
    _holds(p, t3.state(200)[:3] + (p.sample().jerk[0],), (0.5, 10.0, 2000.0))
    t2 = snapff.plan(0.08, 0.5, 10.0, ts=TS)
    h = snapff.stop(t2.state(300), 0.5, 10.0, ts=TS)
    assert h.order == 2 and h.total_samples == 200              # 0.5 m/s at 10 m/s^2: 50 ms


@pytest.mark.parametrize("j_max, d_max", [(None, None), (2000.0, None), (2000.0, 1e6)])
def test_long_moves_from_rest_are_the_rest_to_rest_plan(j_max, d_max):
    # 8e11 samples: a long cruise multiplies any rounding of the fit by its length
    p = snapff.plan_from((0.0, 0.0, 0.0, 0.0), 1e8, 0.5, 10.0, j_max, d_max, ts=TS)
    assert p.total_samples == snapff.plan(1e8, 0.5, 10.0, j_max, d_max, ts=TS).total_samples
    assert abs(p.final_position - 1e8) <= 1e-15 * 1e8


def _samples_beyond(p, i, bound):
    """The sample from which derivative i (1 velocity, 2 acceleration, 3 jerk) of plan p is
    within its bound for good."""
    x = np.asarray(getattr(p.sample(0, 0), ("velocity", "acceleration", "jerk")[i - 1]))
    beyond = np.flatnonzero(np.abs(x) > bound * (1 + 1e-9))
    return int(beyond[-1]) + 1 if beyond.size else 0


@pytest.mark.parametrize("kind", ["retarget", "stop"])
def test_a_start_beyond_a_lowered_bound_is_brought_back_as_fast_as_the_others_allow(kind):
    # issue 21: "a start outside the new bounds is brought back inside as fast as the other
    # bounds allow". Plans used the relaxation as extra acceleration: from 1.9 a_max (j = 0)
    # the retarget held it beyond a_max for 2363 of its 6040 samples, the stop for 1775 of
    # 1777. The least time back (the jerk to -j_max at -d_max, then held) is 0.44 samples;
    # the planner's deadline is 1.25 times that plus 4 samples (plan_from.c: BACK_SLACK), so
    # back by sample 5. Now 4 and 2; the plans are longer (7586, 2586), as they must be.
    start = (-0.017203507455178645, -0.07906569884847689, 0.28306205105728816, 0.0)
    bounds = (0.1141583872861797, 0.14800171880046673, 25431.437829676983, 32497785.49405903)
    ts = 0.00020659974117732973
    p = snapff.plan_from(start, 0.0012087043010903208, *bounds, ts=ts) if kind == "retarget" else snapff.stop(start, *bounds, ts=ts)
    assert p.outside == ("acceleration",)
    assert _samples_beyond(p, 2, bounds[1]) <= 5


def _held_once_back(p, bounds):
    """The rule for a start beyond a bound (as core/fuzz/fuzz_plan.c's invariant, at every
    sample): each derivative within its bound, except one the start was beyond until the first
    sample at which it is within, those above it the start was beyond are back, and none above
    drives it outward. The first sample that breaks it, or None."""
    s = p.sample(0, 0)
    d = np.stack([np.asarray(s.velocity), np.asarray(s.acceleration), np.asarray(s.jerk)])
    b = np.asarray(bounds[:3])[:, None]
    outside = [name in p.outside for name in ("velocity", "acceleration", "jerk")]
    inside = np.abs(d) <= b * (1 + 1e-9)
    reached = [not o for o in outside]
    for k in range(d.shape[1]):
        for i in (2, 1, 0):
            if reached[i]:
                continue
            ok = inside[i, k] and d[i, k] != 0
            for j in range(i + 1, 3):
                ok = ok and reached[j] and d[j, k] * d[i, k] <= 0
            reached[i] = ok
        for i in range(3):
            if reached[i] and not inside[i, k]:
                return k
    return None


@pytest.mark.parametrize("start, target, bounds", [
    # the velocity crossed 0 twice in the first phase while the acceleration and the jerk were
    # still beyond theirs, and then went on to 3 v_max as the acceleration above it forced: a
    # plan the rule allows, which a check that took every crossing of 0 as the velocity's
    # return refused (SF_E_STATE)
    ((0.0, 0.030426688581439647, -7.9180997434551861, 653.22279757477497), -0.0012322037815254902,
     (0.025195995825605142, 5.3067046856181648, 57.458638666610675, 18823.712403189245)),
    ((0.0, -0.32703981174546765, 162.76062928517618, -4226.9156148652582), 0.0018777585526545493,
     (0.30251775521538621, 92.710013621613243, 3620.8042619524881, 40051.203882535599)),
], ids=["velocity-through-0-twice", "velocity-through-0-twice-back"])
def test_a_start_beyond_its_bounds_held_from_the_sample_it_is_back(start, target, bounds):
    p = snapff.plan_from(start, target, *bounds, ts=1e-3)
    assert _held_once_back(p, bounds) is None
    assert abs(p.final_position - target) <= 1e-12 * max(abs(target), 1e-3)


def test_a_start_whose_acceleration_must_pass_its_bound_again_is_refused():
    # 1.9 a_max with the jerk at -1.2 j_max: however fast the snap brings the jerk back, the
    # acceleration comes within a_max and then passes -a_max (to about -1.84 a_max). The plan
    # the check once took (735 samples) did so at sample 12, after the acceleration was back
    with pytest.raises(snapff.SnapffError):
        snapff.plan_from((0.0, 0.006805311575030888, 0.13276058780824235, -23.235306540240735), 0.0089648011400471125,
                         0.018175606558598695, 0.070405991384610289, 19.166819866554064, 1027.3602679747282, ts=1e-3)


def test_a_jerk_beyond_its_lowered_bound_is_brought_back_as_fast_as_the_snap_allows():
    # 4.4 j_max (the acceleration and velocity within theirs): back in 1.18 samples at -d_max;
    # the stop kept it beyond for 17 samples, now 5 (the deadline 1.25 x 1.18 + 4)
    start = (-4.215694298412606e-05, -0.003199878710964831, -0.02758427526606383, 14.38122154574848)
    bounds = (0.5843199845096838, 0.3410521427574028, 3.2695808284289813, 51431.05810199166)
    p = snapff.stop(start, *bounds, ts=0.00018267390057973677)
    assert p.outside == ("jerk",)
    assert _samples_beyond(p, 3, bounds[2]) <= 5


def test_a_move_too_long_is_named_so():
    with pytest.raises(snapff.InputError, match="move too long"):
        snapff.plan_from((0.0, 0.0), 1e20, 0.5, 10.0, ts=TS)


def test_outside_and_refusals():
    p = snapff.plan_from((0.0, 0.7), 0.1, *B, ts=TS)
    assert p.outside == ("velocity",) and abs(p.final_position - 0.1) < 1e-12
    with pytest.raises(snapff.InputError, match="cannot keep the bounds"):
        snapff.plan_from((0.0, 0.0, 9.9, 2000.0), 0.1, *B, ts=TS)
    with pytest.raises(snapff.InputError, match="start velocity"):
        snapff.stop((0.0, float("nan")), *B, ts=TS)
    with pytest.raises(snapff.InputError, match="target"):
        snapff.plan_from((0.0, 0.0), float("inf"), *B, ts=TS)
    with pytest.raises(snapff.InputError, match="v_max"):
        snapff.plan_from((0.0, 0.0), 0.1, -1.0, 10.0, ts=TS)
    with pytest.raises(snapff.InputError, match="a state"):
        snapff.stop(3.0, *B, ts=TS)


def _random_move(rng):
    """Random bounds over decades around Table I's, (v_max, a_max, j_max, d_max), and a
    distance of 1 um to 1 m either way."""
    bounds = 10 ** rng.uniform(-2, 1), 10 ** rng.uniform(-1, 2), 10 ** rng.uniform(1, 4), 10 ** rng.uniform(3, 7)
    return bounds, 10 ** rng.uniform(-6, 0) * rng.choice([-1, 1])


def _random_retargets(count, seed=21):
    """Seeded retargets of random running plans (bounds over decades around Table I's, plans
    of 20-300 samples): (start, target, bounds)."""
    rng = np.random.default_rng(seed)
    cases = []
    while len(cases) < count:
        bounds, x = _random_move(rng)
        t = snapff.plan(x, *bounds, ts=TS)
        if not 20 <= t.total_samples <= 300:
            continue
        k = int(rng.integers(1, t.total_samples))
        cases.append((t.state(k), float(x * rng.uniform(-0.5, 1.5)), bounds))
    return cases


def _within_the_lp_optimum(start, target, bounds, ts=TS):
    """The plan from start to target, held to 1 % + 2 samples of the LP's fewest and to its
    bounds; (the LP's count, the plan's)."""
    p = snapff.plan_from(start, target, *bounds, ts=ts)
    n = fewest_samples(start, target, p.total_samples, **dict(zip(("v_max", "a_max", "j_max", "d_max"), bounds)), ts=ts)
    assert n <= p.total_samples <= math.floor(1.01 * n) + 2
    _holds(p, start, bounds)
    return n, p.total_samples


# measured (seed 21, the first eight): 48 / 48, 115 / 115, 122 / 122, 101 / 101, 39 / 39, 164 / 164,
# 28 / 27, 57 / 56 samples (planner / LP). A wider sweep (200 cases, bench/bench_plan_from_quality.py)
# has none over 1 % + 2: docs/online-planning.md
@pytest.mark.parametrize("case", range(8))
def test_random_retargets_within_the_lp_optimum(case):
    _within_the_lp_optimum(*_random_retargets(8)[case])


# Short moves where only the snap bound is reached: the LP's optimum is bang-bang, each arc at
# +-d_max with a fractional sample at its switches. Before the arcs at the bound with a switch
# sample each (BANG in plan_from.c) the planner took 49 and 82 samples (LP 46 and 79).
@pytest.mark.parametrize("start, target, bounds, lp", [
    ((2.4394465141192497e-08, 4.262399423046776e-05, 0.052368329517376945, 28.694975078014764), 1.0797941225069618e-06,
     (0.3113663540428524, 0.8611968475100296, 61.89276908692311, 24066.50908263204), 46),
    ((6.919661217751387e-06, 0.0007282959045634785, -0.0005440796149388111, -2.176318459755148), 1.280094549193655e-05,
     (0.5113307296296193, 1.453354789322091, 2099.9233680476223, 4406.387369733056), 79),
], ids=["four-arcs", "four-arcs-reversing"])
def test_bang_bang_retargets_within_the_lp_optimum(start, target, bounds, lp):
    assert _within_the_lp_optimum(start, target, bounds)[0] == lp


def test_from_an_acceleration_plateau_the_turn_at_the_bounds_is_the_lp_optimum():
    # A start at 99.7 % of a_max, j = 0: the acceleration held as it is, then moved to the other
    # plateau in one transition. 86 samples before the merged template from an empty node 2,
    # 65 with it; the turn at the bounds (its transitions' arcs at +-d_max with a switch sample
    # each, plan_from.c: turn_at_the_bounds) takes the LP's 60.
    start, target = (8.704675523360674e-06, 0.0017172609313388623, 0.1696060179100111, 0.0), 2.473345566500877e-05
    bounds = (0.4324122901677804, 0.1700466329308185, 3752.1990046225305, 262910.3604177087)
    assert _within_the_lp_optimum(start, target, bounds) == (60, 60)


def test_from_the_acceleration_bound_the_turn_to_the_opposite_bound():
    # A start at 99.87 % of a_max, j = 0, a short way to go: the LP's optimum (113 samples)
    # holds the plateau, turns to -a_max in one transition, holds that and returns. The search
    # from the rounded guide found no such plan (its fractional switch takes up less than a
    # sample, so both plateaus' whole lengths must be right at once): 118 samples, over 1 % + 2.
    # The turn from the plateau (plan_from.c: turn_from_plateau) takes the transitions' whole
    # lengths first and solves the plateaus: 114.
    start, target = (3.350516652504241e-05, 0.00408327170923069, 0.24936010438050013, 0.0), 0.0001142194979555351
    bounds = (0.03590600214915777, 0.24969517585956005, 279.70771284281597, 77344.56767931982)
    lp, samples = _within_the_lp_optimum(start, target, bounds)
    assert lp == 113 and samples <= 114


def test_at_the_stopping_distance_the_turn_needs_its_transitions_at_the_bounds():
    # A start at 99.5 % of a_max, j = 0, the target about at the stopping distance: with the
    # transitions' whole lengths (16 samples to turn, where the bounds allow 14.96) the turn
    # would need 1.0034 a_max; the search's plan overshot and came back in 147 samples (LP 137,
    # 1 % + 2 allows 140). At the bounds (each arc's whole samples at +-d_max, a switch sample
    # after each): 137, the LP's.
    start, target = (0.003174675020843723, 0.2188753298752845, 7.547425168113258, 0.0), 0.0072185107210666144
    bounds = (8.256157508119152, 7.586909408770094, 6145.883227224632, 4840589.284077202)
    assert _within_the_lp_optimum(start, target, bounds) == (137, 137)


# From a cruise (a = j = 0) to a target just past the stopping distance: the nest has no
# amplitude left for the position there (the cruise's level is the start's), and its search went
# past the target and back. The stop at the bounds after the cruise (plan_from.c:
# cruise_at_the_bounds) takes the LP's count, or one more. Before it, from Table I's cruise (sample
# 406), every target but those a whole cruise sample apart took about 150 samples more (402-412).
# (0.375 mm is 3 whole cruise samples past: the control, which the nest always had). 0.1 mm
# takes the LP's 255 since MANY lays a least time's profile that starts on a level (the cruise
# at v_max: its hold's switch sample, no rows at the start); 256 before.
@pytest.mark.parametrize("beyond, lp, samples", [(0.025e-3, 255, 255), (0.1e-3, 255, 255), (0.15e-3, 256, 256),
                                                 (0.375e-3, 257, 257)])
def test_from_table1s_cruise_just_past_its_stop(table1, beyond, lp, samples):
    start = table1.state(406)
    assert start[1:] == (0.5, 0.0, 0.0)
    # its stop comes to rest at 0.05075; 0.054 is 26 cruise samples on (0.125 mm each)
    assert snapff.stop(start, *B, ts=TS).final_position == pytest.approx(0.05075, abs=1e-12)
    assert _within_the_lp_optimum(start, 0.054 + beyond, B) == (lp, samples)


# Cases the newer templates take (before them the plans were over 1 % + 2 samples, or far
# over; the LP's count and the plan's):
# - from a cruise, the stop at the bounds after it (plan_from.c: cruise_at_the_bounds);
# - early in a move (the jerk at its bound, the acceleration and velocity small), a target a
#   few % of the way past or short of where a stop from there comes to rest (the stops: 178,
#   132 and 90 samples; the targets 3.4 % and 2.0 % past, 5.3 % short): the stop's own shape
#   with its switches moved (near_the_stop), where the nest's search made a stop and a second
#   move of it;
# - the stop's shape solved: its arcs' and holds' continuous lengths that end at the target
#   with each hold at its bound (shaped_solve), where the stop's own holds leave the grid too
#   far off;
# - the best plan's own shape, solved the same way (shape_the_best).
# Six of them (cruise-no-jerk-plateau, solved-jerk-0.6, solved-acceleration-0.78,
# shaped-best-merged, arcs-hold-guide-unheld-stalls-long, arcs-plateau-at-its-level) came 1 to 3
# samples over the LP until the snap-limited least time's own profile was laid on the grid
# first (least_on_the_grid at a 4th-order move): now at it.
@pytest.mark.parametrize("start, target, bounds, lp, samples", [
    # 206 cruise samples ahead, d_max so high that each arc is a sixth of a sample: 1019 before
    pytest.param((0.0056020318838881835, 0.03703822733149212, 0.0, 0.0), 0.009347984264317745,
                 (0.03704177952905427, 0.5900897074062521, 16.488223425100628, 395493.07335327304), 603, 603,
                 id="cruise-long-short-arcs"),
    # 1.7 cruise samples ahead, no jerk plateau: 157 before (1 % + 2 allows 155)
    pytest.param((0.003120318969082925, 0.03846309977297904, 0.0, 0.0), 0.0038559445824586226,
                 (0.038501581121803345, 1.0593160497626433, 6086.1165239436605, 3621705.6784789967), 152, 152,
                 id="cruise-no-jerk-plateau"),
    # near the stop: 212, 152, 128 before (181 and 134 before the arcs with two holds)
    pytest.param((-3.3843110837105025e-05, -0.008599370223892466, -1.460197141735767, -124.27209716900146),
                 -0.0006644400451497524,
                 (3.3041047768302403, 15.11544129568408, 124.45770562855958, 62170.62557754314), 180, 180,
                 id="stop-past-3.4%"),
    pytest.param((-5.209136760508456e-06, -0.0016419611074123771, -0.3453571332933782, -36.35338245193454),
                 -8.556338914449569e-05,
                 (0.02362549940403987, 15.877107424199318, 36.59942207470774, 37150.70879583003), 133, 133,
                 id="stop-past-2.0%"),
    pytest.param((9.872519732631926e-07, 0.00041559977264754024, 0.1166476177640203, 16.371595475651972),
                 1.2490448751463458e-05,
                 (1.001210617750772, 36.48851325493044, 16.604851682145352, 118599.86733689849), 88, 88,
                 id="stop-short-5.3%"),
    # solved: 528 and 367 before (1 % + 2 allows 490 and 345); the first 490, then 485 with the
    # best's own shape's level row
    pytest.param((-0.008700125834973899, -0.07754488089802387, 0.09243994257736746, 18.037061966315548),
                 -0.01254609697934465,
                 (0.07793389757780421, 11.934057638251224, 30.548740908539667, 1767.5476953518191), 484, 484,
                 id="solved-jerk-0.6"),
    pytest.param((0.0017103627781273078, 0.23291475236208992, 19.30995928714682, 154.017621432876),
                 0.02187547452365261,
                 (3.1102557679196807, 24.908098264877644, 1118.467593075366, 123960.24199425719), 340, 340,
                 id="solved-acceleration-0.78"),
    # the best plan's own shape at the bound (shape_the_best): its arcs at d_max with fractional
    # switches where the merged template's and the nest's ran the snap at 0.91-0.96 d_max: 164,
    # 182 and 178 before (1 % + 2 allows 163, 177 and 177)
    pytest.param((-0.00023107234988242563, -0.0037508482049506044, 0.3887866903292577, 3.7115674494439883),
                 -0.00026332134246673244,
                 (1.0592910305479324, 9.240500945003836, 27.940975354509618, 7771.868093213028), 160, 160,
                 id="shaped-best-merged"),
    pytest.param((-0.007882415244070943, -0.03190908271881389, 2.2776916313065, 89.32124044339213),
                 -0.008214407594062105,
                 (0.06098174967439912, 5.183877728932303, 89.87890412639268, 298281.4070621421), 174, 175,
                 id="shaped-best-near-the-stop"),
    pytest.param((-0.00041016738738281963, -0.004355607211768424, 0.3449985910311623, 0.0),
                 -0.0004497119763062007,
                 (4.3849301151510325, 0.4945664133258993, 13.983650392815417, 39535.50385243137), 174, 174,
                 id="shaped-best-from-a-plateau"),  # (175 before the shape's level row)
    # the best's shape where the best is in SHAPED form already (near_the_stop's, laid with its
    # own holds), and x_{L-1} moved the other way first (three arcs with one of the first's
    # opposite sign before them, four with the first's sign turned): 78 and 48 before
    pytest.param((6.426956345606908e-06, 0.0032808600488058223, 1.1167200166122413, 190.08000282761554),
                 9.166190355011444e-05,
                 (0.4189180221235303, 24.049528666440924, 190.1878908911404, 2915710.2259799126), 77, 77,
                 id="shaped-best-of-a-shaped-best"),
    pytest.param((-1.4260589981723565e-05, -0.008559495088149056, -1.5077275751602006, 1507.7275751602006),
                 -2.088811875567608e-05,
                 (4.786720608390711, 16.085343751283464, 1524.726586693904, 3420931.0108870994), 47, 47,
                 id="shaped-best-the-other-way-first"),
    # the best's phases with its switch samples of small amplitude (under a quarter of a
    # sample's worth) taken as holds: the best's five arcs are four there, the LP's shape: 184
    # before
    pytest.param((-0.00010255061520602543, -0.006168227713499206, -0.0027537755333900127, 22.0302042671202),
                 -0.00019829162276352441,
                 (6.083194695076564, 0.35794385280768565, 22.09571594133627, 235212.2132056982), 183, 183,
                 id="shaped-best-small-switches-as-holds"),
    # five arcs, the first one's switch sample fixed: searched with the fixed switch its own
    # counts were laid with (shaped_search once searched them with the last lowered bounds'
    # value): 331 before, 326 after; now 325, the least time's profile laid with every level a
    # row (MANY) after SHAPED's roundings
    pytest.param((1.0670332736860735e-05, 0.0018088912432896126, 0.2047178407373702, 10.566082102573946),
                 0.0001723468395044929,
                 (0.09601565391742069, 0.21969469417153686, 11.628839718317655, 4545.8705772553885), 325, 325,
                 id="shaped-best-five-arcs"),
    # the arcs template with two holds, x_{L-1} at its bound one way and then the other (the
    # LP's optimum: three arcs below d_max with the jerk held at -j_max, then +j_max): 307, 106
    # and 309 before
    pytest.param((0.0016431316507725096, 0.29770804024163033, 36.158312544220266, 2208.14122407452),
                 0.042243444657480075,
                 (4.459166353811768, 50.71585364072782, 2211.330750365912, 523629.72880977165), 284, 284,
                 id="arcs-two-holds"),
    pytest.param((-2.3845032695537798e-05, -0.0023842637550134534, -0.0014193454241572326, 5.67738169662892),
                 -5.5525844373388735e-05,
                 (1.279658694456737, 11.608810768764123, 28.64135991762353, 12194.645082060837), 95, 95,
                 id="arcs-two-holds-short"),
    pytest.param((-0.00011080272953722394, -0.01286816254846741, -0.7701376023108684, 40.36757293029941),
                 -0.0009627807569391279,
                 (0.22597231805612508, 40.44171726951663, 47.94833900430751, 10229.13547355306), 263, 263,
                 id="arcs-two-holds-decelerating"),  # (264 before the shape's level row)
    # the arcs with a hold where the bang-bang guide without one does not converge: the holds'
    # guides from the time scale (the jerk held at -j_max, then two arcs; held at +j_max, then
    # near -j_max; from a start at constant acceleration, held at +j_max): 42, 553 and 125
    # before
    pytest.param((-0.0005078584084977449, -0.017090261627268732, 5.235095190250193, -182.88542149345642),
                 -0.00054090569830538,
                 (0.18642068016756352, 21.1789424221376, 921.3504921559348, 787757.1658050796), 35, 35,
                 id="arcs-hold-guide-unheld-stalls"),
    pytest.param((0.0121974222080607, 0.050004487531944336, -1.4001099359798699, -7.116187730520305),
                 0.013259513861996738,
                 (1.2254161217263837, 3.5057198073512845, 21.410291617309525, 7492.927761375287), 360, 360,
                 id="arcs-hold-guide-unheld-stalls-long"),
    pytest.param((0.0038807272505478585, 0.04955236217869878, -4.663751734465767, 0.0), 0.004197027160983208,
                 (8.919657044423161, 60.477265033343045, 254.6253440223372, 99230.77809347), 105, 105,
                 id="arcs-hold-guide-unheld-stalls-from-a-plateau"),
    # the arcs with two holds, x_{L-1} at its bound through each a row of the fit (a switch
    # sample of free amplitude before each hold its column: the arcs' amplitudes may then come
    # under d_max where the guide's at d_max pass another bound): the jerk held at +j_max, then
    # at -j_max; and a short one the best's own shape takes further: 141 and 25 before
    pytest.param((-8.51923434496666e-05, -0.026887391602743983, -5.622614377861753, -297.8868544562518),
                 -0.0010837858011618037,
                 (2.5698689795179264, 39.439076420562074, 598.9757435400264, 1373827.4762168133), 127, 128,
                 id="arcs-two-holds-at-their-levels"),
    pytest.param((-1.531599715190041e-05, -0.0018431082402489178, 0.836368445154971, 371.7193089577649),
                 -1.824526817477109e-05,
                 (3.4482014028483525, 58.146715750137915, 379.870555077461, 1295854.1996675837), 21, 21,
                 id="arcs-two-holds-at-their-levels-short"),
    # the arcs with a plateau of the acceleration at its bound (its level and the jerk's 0 rows
    # of the fit), two arcs before it and three after: 161 before
    pytest.param((-0.00013553853744315846, -0.016061403841770648, -0.9371956079067848, 58.72766211426328),
                 -0.00040135733182356545,
                 (0.2123280016728729, 0.9617186106278566, 2945.515673346058, 80739.8918487325), 150, 150,
                 id="arcs-plateau-at-its-level"),
    # the arcs' bang-bang guide, where it passes a_max as the jerk passes 0, split there by
    # the acceleration held at its bound (three arcs before it, two after), the hold's level
    # two rows of the fit: 833, 94 and 234 before (the nest's search from a start already
    # near the bound)
    pytest.param((-0.020023277298843192, -0.17885097348399337, 0.36566472693502683, 36.11503475901502),
                 -0.03353597561691582,
                 (0.2666672622053624, 1.479477738907239, 199.1981845013969, 1785.6275702684281), 660, 660,
                 id="arcs-guide-split-at-a-max"),
    pytest.param((-0.0002534293737238535, -0.002755209640673713, 0.1916667576120844, 0.0), -0.0002755236021534812,
                 (0.874812918357911, 0.19180882365098104, 5571.478195435008, 24601.14992453249), 73, 73,
                 id="arcs-guide-split-at-a-max-short"),
    pytest.param((0.005780004284918297, 0.20088398199445853, -1.0654816260779023, -710.3210840519354),
                 0.011126192932781208,
                 (0.8743655088099902, 4.791650964225144, 1107.0699132266823, 246938.0182182324), 209, 209,
                 id="arcs-guide-split-at-a-max-back"),
    # .. where the start touches the bound in the first arc and the guide passes it in a later
    # one: each such arc split in turn (304 before)
    pytest.param((9.823252328679293e-05, 0.00911534850641876, 0.4392939039237956, 0.0),
                 0.0005464579790173406,
                 (0.03061149453937814, 0.43977155776983906, 830.2752204306603, 4426.854901194131), 241, 241,
                 id="arcs-guide-split-at-a-max-later-arc"),
    # the arcs with two holds (the jerk at +j_max, then at -j_max) away from the stopping
    # distance too: 448 before (the search found nothing; the stop-then-move fallback)
    pytest.param((0.010326092448699347, 0.04826489495792885, -2.230890224977139, 36.50784704813553),
                 0.010682864444848708,
                 (6.811720390997189, 27.254650196018005, 52.36614981362012, 10915.028024898744), 307, 307,
                 id="arcs-two-holds-away-from-the-stop"),
    # from a cruise, the stop's own shape solved (near_the_stop) to 1e-7 of its rows: the
    # Levenberg-Marquardt stalls at 1e-8 on rounding; held to 1e-9 these took 860 and 1610
    pytest.param((0.11570266461496644, 0.3123932895442901, 0.0, 0.0), 0.14526261159258766,
                 (0.3124573986648766, 1.7856140014150033, 125.20359205143355, 5905042.754440056), 801, 810,
                 id="cruise-solved-to-1e-7"),
    pytest.param((0.19415145214738397, 0.7754426446226022, 0.0, 0.0), 0.34281087335187466,
                 (0.7758639094169143, 55.748496865224276, 21.105368460530325, 553674.9451993954), 1583, 1583,
                 id="cruise-solved-to-1e-7-long"),
    # the snap-limited least time's profile with 6 arcs (more than SHAPED holds), laid on the
    # grid with every arc's switch sample and every plateau's level free (MANY): at the LP's
    # count where the searches planned 120, 196, 168 and 193. The first: the jerk at +-j_max
    # four times; the others: the acceleration at +-a_max twice
    pytest.param((0.0004833317384404836, 0.1318177468474046, 18.181758185848913, 0.0), 0.00088665726676294388,
                 (0.31948454584802716, 18.274807512902271, 7385.6540604509455, 8556307.1876413599), 118, 118,
                 id="many-four-jerk-plateaus"),
    pytest.param((3.2223860979394043e-07, 0.00027017523937017439, 0.16533584402254517, 53.211536007255916),
                 0.00012820730510565605,
                 (0.25991261140457839, 0.26172893254955043, 146.95064534430841, 15708.883361156744), 192, 192,
                 id="many-two-acceleration-plateaus"),
    pytest.param((-1.7912574484116806e-06, -0.0005524818264685948, -0.10380326955042188, -2.6918189834793367),
                 -4.0569150615433493e-05,
                 (0.011399832481974839, 0.10641447064781646, 56.296541561584149, 2715.916882463554), 162, 162,
                 id="many-two-acceleration-plateaus-6-over"),
    pytest.param((-6.755691565928915e-06, -0.0028145651885800142, -0.73878890356458748, -44.106800212811194),
                 -0.00039053629784918832,
                 (0.34437511316809699, 0.77252201880984361, 1798.1237279201691, 29693.932975927859), 187, 187,
                 id="many-two-acceleration-plateaus-short-first-arc"),
    # .. where MANY's roundings pass only the snap's bound (an arc's switch sample over d_max):
    # that arc a sample longer and a hold beside it a sample shorter (many_repair), 102 and 55
    # before
    pytest.param((-0.0002159636702333857, -0.00015515111121989212, 0.13734688534219958, -61.043060152088707),
                 -0.0001840796802262433,
                 (0.2266247188592215, 0.32127615274605581, 62.052495028234027, 207320.6742560179), 101, 101,
                 id="many-repaired-switch-over-d-max"),
    pytest.param((-1.1164822232317231e-07, -8.8580407793591249e-05, -0.044290203896795631, 0.0),
                 -1.9335098057933871e-06,
                 (0.1550000488308047, 9.3201587871926179, 12.777850614923453, 28008.096804393143), 54, 54,
                 id="many-repaired-short"),
])
def test_newer_templates_within_the_lp_optimum(start, target, bounds, lp, samples):
    assert _within_the_lp_optimum(start, target, bounds) == (lp, samples)


# MANY's roundings repaired in steps (many_repair): a switch sample over d_max, an arc's own or a
# hold's (which starts the arc after it), that arc a sample longer and a hold beside it a
# sample shorter, on from the least over while none holds. One arc's step alone planned 115,
# 112 and 129 (bench_plan's mix, its sample times)
@pytest.mark.parametrize("start, target, bounds, ts, lp", [
    pytest.param((-0.00013867218330317044, -0.05082523220977308, -12.428122598075815, -1520.6519780271574),
                 0.017698363838767283, (4.415002299541999, 45.713331499830474, 1526.7257890352266, 2633346.411082371),
                 0.0007783705546892265, 114, id="a-hold-switch-over-then-an-arc"),
    pytest.param((-0.00015466056249670423, -0.0616550509732602, -12.320842174215656, 0.0), 0.0003620436059393632,
                 (0.0815222173492754, 12.648259295822625, 17373.987967151726, 72273730.68590647),
                 0.00021294154679150554, 109, id="repaired-three-shorter"),
    pytest.param((-0.000198151628880539, -0.03197766419262095, -2.6138713563061406, 0.0), 0.00275127205475552,
                 (0.1514982529236489, 2.6420415964891926, 640.219562141178, 622820.0389334746),
                 0.000764614527496559, 127, id="repaired-two-shorter"),
    # the snap's bound far above the jerk's (a full swing of the jerk in under a tenth of a
    # sample): a level's switch sample and the next arc's are one transition of two samples,
    # the hold half a sample shorter (shaped_counts); 69 and 40 before
    pytest.param((6.788729546693324e-05, 0.00934278587787912, 0.14330420324111137, -139.21108177831877),
                 0.00013026384870023708, (0.3274188840071027, 40.30467751822102, 143.99660968684873, 38857112.85592755),
                 0.000411760906992478, 68, id="a-jerk-swing-in-a-fraction-of-a-sample"),
    pytest.param((-0.0002910699319203784, -0.0007567215649505716, 0.7441821641034608, -370.8042785754558),
                 -0.0005957051832910442, (1.2681330051826754, 92.34402111598577, 409.5656219370584, 12525086.027632445),
                 0.0008027762429952928, 39, id="a-jerk-swing-in-a-fraction-of-a-sample-short"),
    # four arcs at d_max and no hold: the last arc's switch sample passed d_max at the lower
    # bound; that arc a sample longer (a sample more) holds; 30 and 41 before
    pytest.param((2.511902141625594e-06, 0.003504948915962159, 3.302159840754437, 1576.2925519048965),
                 -0.00020796772907866358, (0.7158090652381154, 4.174661177941673, 77569.56370785112, 2079306.112385192),
                 0.0008379560854395683, 28, id="arcs-alone-the-last-a-sample-longer"),
    pytest.param((-2.3869825265222717e-06, -0.004088163979656845, -4.971665675179807, -3274.9723369489393),
                 0.0006278180040569263, (1.2077429448089667, 8.506087957077627, 44271.31070182862, 2183331.7041237624),
                 0.0007590393389111123, 39, id="arcs-alone-a-sample-longer-two-shorter"),
])
def test_many_repaired_in_steps_at_the_lp_optimum(start, target, bounds, ts, lp):
    assert _within_the_lp_optimum(start, target, bounds, ts) == (lp, lp)


@pytest.mark.parametrize("start, target, bounds, ts, samples", [
    # A retarget from a cruise (the snap's bound a little above the jerk's: a swing in 1.5
    # samples): with its levels' early ends MANY's roundings take one hold a sample short and
    # none holds; without them (shaped_best's second pass) one holds at the lower bound, 2259
    # samples, where the searches took 2260 (and 1.6 ms).
    pytest.param((0.08166263056088277, 0.12594907866488247, 0.0, 0.0), 0.01579960812538267,
                 (0.12599142242732703, 2.125530806145121, 817.997413230707, 3625119.17482705),
                 0.00029899845494075827, 2259, id="many-without-the-early-ends"),
    # A retarget from a cruise at v_max with a cruise of 1297 samples after it: MANY's rounding
    # at the lower bound meets the end to 4.7e-14 of v_max before its refinement, whose steps
    # (at the solve's rounding, the structure's zeros at the cruise not in its linear model)
    # took it to 1.4e-12, past the plan's tolerance of 1e-12; the searches then took 1358
    # samples (1.2 ms). With the least miss of the steps kept the rounding holds: 1357, the
    # lower bound and the LP's fewest (tests/lp_oracle.py, at the samples and between them).
    pytest.param((0.420770667405863, 0.10645218660417051, 0.0, 0.0), 0.3910491182522338,
                 (0.10645366631165863, 97.88453146624443, 84897.5615691951, 20309159.994607553),
                 0.00021299023850475705, 1357, id="many-keeps-its-least-miss"),
])
def test_many_rounding_at_the_lower_bound(start, target, bounds, ts, samples):
    p = snapff.plan_from(start, target, *bounds, ts=ts)
    _holds(p, start, bounds)
    assert p.total_samples == samples


def test_the_lp_at_the_samples_only_passes_a_bound_between_them():
    """A phase-by-phase retarget (the quality bench's one over 1 % + 2 of the samples-only LP):
    the LP's 90 samples pass a_max by 1.5-2 % between samples, which the planner may not. With
    |a| and |v| held at 7 instants within each sample too the fewest are 91 (32 instants: 91),
    and the plan's 93 are within 1 % + 2 of those."""
    start = (0.0003554957531458063, 0.04004378487033856, -0.14592329743214782, -1167.386379457182)
    target = 0.0006526639053915878
    bounds = (6.611334912787108, 2.6359453488694107, 7030.088282271604, 6577254.202565275)
    kw = dict(zip(("v_max", "a_max", "j_max", "d_max"), bounds), ts=TS)
    p = snapff.plan_from(start, target, *bounds, ts=TS)
    _holds(p, start, bounds)
    assert fewest_samples(start, target, p.total_samples, **kw) == 90
    between = fewest_samples(start, target, p.total_samples, between=8, **kw)
    assert between == 91
    assert p.total_samples == 93 <= math.floor(1.01 * between) + 2


# -- the running plan's own rest, from random samples of random running plans ------------------

def _random_restarts(count, seed=2026):
    """(run, k, bounds): random samples of random running 4th-order plans (as the bench's)."""
    rng = np.random.default_rng(seed)
    out = []
    while len(out) < count:
        bounds, x = _random_move(rng)
        run = snapff.plan(x, *bounds, ts=TS)
        if run.total_samples <= 3000:
            out.append((run, int(rng.integers(1, run.total_samples)), bounds))
    return out


def test_a_restart_to_the_same_target_is_the_running_plans_rest():
    # issue 21: the same target from a sample of a running plan gives its remaining samples, or
    # fewer: the snap-limited least time's own profile laid on the grid comes first, and where
    # it reaches the lower bound no plan is shorter (the running rest included). Measured on 200
    # (seed 2026): 153 the rest's samples, 47 fewer (by up to 66: the symmetric rest-to-rest plan
    # is not always the shortest from its own samples), none more; 152 and 48 before plans held
    # 32 phases and a MANY plan that steps its snap at a cruise of under 2 samples was no longer
    # taken before the searches (steps_at_a_cruise), 154 and 46 before MANY's roundings were
    # repaired in steps and by a sample more, 178 and 22 before the profiles
    # were laid with every level a row too (MANY), all 200 the rest's before that profile came
    # first. The cases below are the kinds that once missed.
    longer, fewer = [], 0
    for run, k, bounds in _random_restarts(200):
        p = snapff.plan_from(run.state(k), run.distance, *bounds, ts=TS)
        if p.total_samples > run.total_samples - k:
            longer.append((run.distance, bounds, k, p.total_samples - (run.total_samples - k)))
        fewer += p.total_samples < run.total_samples - k
    assert longer == [] and fewer == 47


@pytest.mark.parametrize("x, bounds, ts, k", [
    (-0.001308042885573441, (0.05456098496622555, 99.84111000548165, 66883.82771034887, 3300903.105892568),
     0.0006480532172127375, 47),
    (0.0004555122685447512, (0.5494677141175003, 10.07012782544204, 1444.748758629971, 16776.657478853125),
     0.0001798358794136961, 314),
], ids=["3-samples-to-go", "26-samples-to-go"])
def test_a_restart_near_the_end_is_not_refused(x, bounds, ts, k):
    # the rest run from the sampled start ends 5.6e-18 m from the target (at 1.3e-3 m), where
    # the excursion (1.9e-6 m) and 4 ulp of the positions allowed 3.0e-18: refused
    # (SF_E_LIMITS) until the end held to 16 ulp of them, as the searches do (2 of 160,000
    # random restarts)
    left, p = _restart(x, bounds, ts, k)
    assert p.total_samples == left


@pytest.mark.parametrize("x, bounds, ts, k", [
    (0.0004955818348561316, (0.7803366208538298, 1.825155911312819, 2371.8526345935784, 439839.6950011564),
     0.0004887691288088406, 69),
    (-0.0683331512181497, (3.3159362532870063, 6.247064691834626, 50425.60106795703, 1025104.9083502812),
     0.00023156913467753336, 917),
], ids=["9-of-78-to-go", "9-of-926-to-go"])
def test_a_restart_in_the_last_samples_is_the_rest(x, bounds, ts, k):
    # the running plan is not recognised there (rest_of_running: the way to go is 1/99 and
    # 1/90,000 of the move); the least time's profile on the grid held 1 and 2 samples over
    # the lower bound, which the rest is at, and was taken without the searches (CLOSE_ENOUGH)
    # until that needed a lower bound of 32 samples (CLOSE_ENOUGH_FROM): 5 of bench_plan's
    # 80,000 4th-order restarts came out longer than the rest
    left, p = _restart(x, bounds, ts, k)
    assert p.total_samples == left == 9


def test_a_restart_whose_rest_ends_near_the_tolerance_is_the_rest():
    # the running plan's distance was recognised to SF_PLAN_TOLERANCE of itself, and the rest
    # from sample 1669 of 2004 (a sixth of the move) then ended 1.07 times its own tolerance
    # from the target: refused as the rest, and the searches planned 378 samples. The distance
    # is now scaled to the sample's way to go (refine_running)
    bounds = (0.36046668815680771, 23.671643395066976, 9098.0532332329349, 10321.438523829331)
    ts, x, k = 0.00016511699280114401, 0.081781293951159739, 1669
    left, p = _restart(x, bounds, ts, k)
    assert left + k == 2004 and p.total_samples == left == 335


@pytest.mark.parametrize("x, bounds, ts, k, searched", [
    (-0.043365215320273418, (0.09249128531521203, 8.8038118419431779, 204.21045750000729, 912962.3333363483),
     0.00019960179704917708, 210, 2368),
    (0.16419526753052385, (0.87241094366115157, 5.1025675054952924, 369.10879849938499, 37724.822655365024),
     0.00027079075911780077, 1344, 78),
    (-0.0010978230668178257, (1.7267015879342293, 13.510391261826264, 48363.143777313497, 322706.30989589007),
     0.00085195096986054135, 6, 34),
], ids=["in-the-acceleration", "near-the-end", "at-the-sixth-sample"])
def test_restarts_that_only_the_bisection_on_the_scaled_miss_finds(x, bounds, ts, k, searched):
    # the secant from every guess settled among plans of other lengths, and no scan came near:
    # the search's plan (`searched` samples) until the bisection on the sign of the scaled
    # acceleration's miss over the start's half of the distances (28 longer and 21 shorter of
    # 80,000 random 4th-order restarts before it, 9 and 3 after). From the sixth sample the
    # search's 34 is shorter than the rest (38), and the snap-limited least time's profile on
    # the grid now ends there at the lower bound, before the search for the running plan
    left, p = _restart(x, bounds, ts, k)
    if searched < left:
        assert p.total_samples == searched
    else:
        assert p.total_samples == left != searched


@pytest.mark.parametrize("x, bounds, ts, k, searched", [
    (-0.0081968894240208676, (0.20787630790429615, 6.2100466573147708, 552.23445992388997, 614947.77773010067),
     0.00049906198987124159, 82, 92),
    (-0.0095327173989448368, (0.26075262397678489, 7.3011899521484249, 23141.819695277205, 68807.14023677785),
     0.0006170452784922297, 33, 125),
    (-0.1184804264779311, (1.0965745750410116, 83.816081253411085, 2154.42482361061, 1942534.0848245539),
     0.00090147134397481786, 47, 130),
], ids=["cruise-of-one-sample", "early", "four-samples"])
def test_restarts_the_bisection_ends_at_another_set_of_lengths(x, bounds, ts, k, searched):
    # short moves whose plans alternate between a sample of cruise and none as the distance
    # grows: the scaled misses of the two kinds interleave, and the bisection's sign change was
    # between plans of other lengths than the start's. The scan around the secant's least
    # miss (0.022, 0.028 and 0.022 of the bounds here) finds the start's; it was taken only
    # under 0.01, so the search planned `searched` samples. From the early one's sample the
    # least time's profile (more arcs than SHAPED holds: MANY) now ends on the grid at the lower
    # bound, 119 samples, before the search for the running plan
    fewer = {-0.0095327173989448368: 4}.get(x, 0)
    left, p = _restart(x, bounds, ts, k)
    assert p.total_samples == left - fewer < searched


def test_a_restart_two_samples_before_a_long_cruise():
    # acceleration 2e-12 m/s^2 there: the guess from the first arc's way (R + 0.75 v^2 / a,
    # 3.7e11 m) is a plan sf_plan_compute refuses, which ended the search for the running plan
    # before the other guesses and the bisection (10000003 samples, the search's, where the rest
    # takes 10000002)
    run = snapff.plan(10.0, 1.0, 1.0, 1.0, 1.0, ts=1e-6)
    k = sum(run.phase_samples[:7]) - 2
    p = snapff.plan_from(run.state(k), 10.0, 1.0, 1.0, 1.0, 1.0, ts=1e-6)
    assert p.total_samples == run.total_samples - k == 10000002


def test_a_3rd_order_restart_takes_the_fewest_samples():
    # at 3rd order the same target gives the least time's own profile where that reaches the
    # lower bound: as many samples as the running plan's rest, or fewer where the rest is not
    # the fewest from there (the whole move's rounding to the grid, spent in part); never more
    rng = np.random.default_rng(7)
    shorter = 0
    for _ in range(300):
        (v, a, j, _), x = _random_move(rng)
        run = snapff.plan(x, v, a, j, None, ts=TS)
        k = int(rng.integers(1, run.total_samples))
        start = run.state(k)
        p = snapff.plan_from(start, x, v, a, j, ts=TS)
        fewest = math.ceil(snapff.least_time(start, x, v, a, j) / TS * (1 - 1e-9) - 1e-6)
        assert fewest <= p.total_samples <= run.total_samples - k
        shorter += p.total_samples < run.total_samples - k
        s = p.sample()   # (at 3rd order the start's jerk is free)
        assert (s.position[0], s.velocity[0], s.acceleration[0]) == tuple(start)[:3]
        for sig, b in zip((s.velocity, s.acceleration, s.jerk), (v, a, j)):
            assert np.max(np.abs(sig)) <= b * (1 + 1e-12)
        assert abs(p.final_position - x) <= 1e-12 * abs(x)
    assert shorter > 0   # measured: 4 of 300 (seed 7)


@pytest.mark.parametrize("x, bounds, k", [
    # in the acceleration, before a cruise of 163 samples: the search alone took 1273 samples
    (-0.009500971746546833, (0.06705675890616425, 7.672296464558558, 1651.1342526931182, 2082.1755876137036), 156),
    # in an acceleration plateau of 934 samples: the search alone stopped and moved again (2448)
    (0.0222600835551527, (1.8220199198692042, 0.31590182455459653, 417.2174232973331, 2793.403482219222), 731),
    # where the secant settles among plans of 424-426 samples (the running one has 428): 169
    (0.001834374253907142, (0.1743651384576379, 3.028324720278174, 9915.596614579687, 7265.710818752809), 319),
    # the bisection's sample a neighbour of the start's, in a plan of the start's lengths: 119 (105)
    (0.0003217195827322788, (6.148028545307692, 3.5607756496638605, 49.275959112275004, 3421.751171116356), 229),
    # the secant's plans 7-9 % off in distance (other lengths) from the running one's (300 samples):
    # the search's 65 samples where the rest is 59
    (0.00048430764477993383, (0.6782563264959245, 28.317329521429006, 49.59497857255182, 10815.772374337468), 241),
    # the first plan that came near 8 % off in distance from the running one's (175 samples): the
    # search's 137 where the rest is 149 (now 137: the least time's profile on the grid, at the
    # lower bound)
    (0.00013158240887044777, (0.11336352549388623, 47.72109744884176, 575.3333084475029, 18992.308147746913), 26),
    # a long plan (889 samples), its set of lengths 0.22 % of D wide, 0.14 % from the first plan
    # that came near: the scan's steps of 0.5 % passed over it (522 where the rest is 521)
    (0.024084328837118273, (6.821051256999661, 85.98200702350009, 70.60986458670597, 5530268.577938182), 368),
    # a short snap-limited plan (189 samples), its set of lengths 0.16 % of D wide between two of
    # 1 %, 1.05 % from the first plan that came near: the scan's steps of 0.5 % passed over it, and
    # the search found 120 where the rest is 123 (shorter, but not the running plan; now 120, the
    # least time's profile on the grid)
    (-0.00019698355942177214, (0.04918929708439987, 0.5827855047253793, 2244.078894949063, 28238.561385415724), 66),
], ids=["before-a-cruise", "in-a-plateau", "among-other-lengths", "a-neighbour-sample", "secant-8-percent-off",
        "first-near-8-percent-off", "a-narrow-set-of-lengths", "a-narrower-set-of-lengths"])
def test_restarts_that_the_search_alone_made_much_longer(x, bounds, k):
    # (the three the least time's profile ends at the lower bound, by move; in the plateau's, its
    # 6 arcs laid as MANY)
    fewer = {0.00013158240887044777: 12, -0.00019698355942177214: 3, 0.0222600835551527: 2}.get(x, 0)
    left, p = _restart(x, bounds, TS, k)
    assert p.total_samples == left - fewer


def test_the_limits_as_floats_numpy_floats_and_ints_plan_alike_and_nan_is_named():
    # the limits' check takes floats and numpy floats at once (setpoint._as_floats), ints and
    # others through check_real: the same plan, and a NaN names its field
    start = snapff.plan(0.08, *B, ts=TS).state(300)
    as_float = snapff.plan_from(start, 0.05, *B, ts=TS)
    as_numpy = snapff.plan_from(start, 0.05, *(np.float64(b) for b in B), ts=np.float64(TS))
    as_int = snapff.plan_from(start, 0.05, 0.5, 10, 2000, 1000000, ts=TS)
    assert as_float.total_samples == as_numpy.total_samples == as_int.total_samples
    assert np.array_equal(as_float.sample().position, as_numpy.sample().position)
    assert np.array_equal(as_float.sample().position, as_int.sample().position)
    for i, name in enumerate(("v_max", "a_max", "j_max", "d_max")):
        bad = list(B)
        bad[i] = float("nan")
        with pytest.raises(snapff.SnapffError, match=name):
            snapff.plan_from(start, 0.05, *bad, ts=TS)
        with pytest.raises(snapff.SnapffError, match=name):
            snapff.stop(start, *bad, ts=TS)
    with pytest.raises(snapff.SnapffError, match="ts"):
        snapff.stop(start, *B, ts=float("nan"))
