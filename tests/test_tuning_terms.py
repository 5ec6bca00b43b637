"""The tuner over any set of feedforward terms (velocity, coulomb, acceleration, jerk, snap,
offset) on a machine with friction, checked against the machine's own least-squares optimum
found independently here (scipy's least_squares on noise-free simulations); gains that carry
to other moves; refusals of sets a move cannot identify."""
import warnings

import numpy as np
import pytest
from scipy.optimize import least_squares

import snapff
from conftest import TS, reference_axis
from snapff.tuning import FRICTION_TERMS, other_moves, reference_machine

pytestmark = pytest.mark.filterwarnings("ignore:mode.s. at .* above the Nyquist:snapff.SnapffWarning")

MODEL = reference_axis()
MOVE = snapff.plan(0.08, 0.5, 10.0, 2000.0, 1e6, ts=TS)
PRE, POST = 200, 2000
FRICTION = snapff.Friction(coulomb=3.0, viscous=20.0)
MACHINE = reference_machine(MODEL)           # mass +5 %, modes -15 %, damping doubled


def _unit_forces(profile):
    """Each term's force per unit gain, from the filter directly (not through the tuner)."""
    s = profile.sample(pre=PRE, post=POST)
    cols = {}
    for t, kw in (("velocity", dict(viscous=1.0)), ("coulomb", dict(coulomb=1.0)), ("acceleration", {}),
                  ("snap", {})):
        m, d = (1.0, 0.0) if t == "acceleration" else (0.0, 1.0) if t == "snap" else (0.0, 0.0)
        cols[t] = snapff.SnapFeedforward(m, d, TS, **kw).process(s.acceleration)[0]
    ref = snapff.SnapFeedforward(0.0, 0.0, TS).process(s.acceleration)[1]
    return ref, np.column_stack([cols[t] for t in FRICTION_TERMS]), slice(PRE + 1, PRE + 1 + profile.total_samples)


def machine_optimum(ctrl, profile=MOVE):
    """The gains of FRICTION_TERMS minimising the noise-free error energy during the move."""
    ref, phi, motion = _unit_forces(profile)
    scale = np.array([20.0, 3.0, 10.0, 5e-7])

    def err(x):
        return snapff.simulate(MACHINE, ctrl, ref, phi @ (x * scale), friction=FRICTION).error[motion]

    sol = least_squares(lambda x: err(x) * 1e9, np.array([1.0, 1.0, 1.05, 1.5]), diff_step=1e-4, xtol=1e-12,
                        ftol=1e-12, gtol=1e-12)
    return sol.x * scale, err


def run_trials(tuner, ctrl, n, seed=10):
    for k in range(n):
        sig = tuner.feedforward()
        res = snapff.simulate(MACHINE, ctrl, sig.reference, sig.force, friction=FRICTION, noise_std=2e-9, seed=seed + k)
        step = tuner.update(res.measured_error)
    return step


@pytest.mark.parametrize("integrator_hz", [None, 5.0])
def test_friction_terms_reach_the_machines_optimum(integrator_hz):
    """Within 8 trials from the model's m and all else 0: m within 0.5 %, the friction gains
    within 1 % of the optimum, energy within 2 %, peak within 10 % (measured after 8 trials,
    PD: m 1e-6, friction 3e-4, delta 0.1-0.3 %, energy 1.003, peak 0.98; PID at 5 Hz: friction
    1e-5, delta 0.4 %, energy 1.003)."""
    ctrl = snapff.pd_lowpass(MODEL, 80.0, TS, lowpass_hz=400.0, integrator_hz=integrator_hz)
    opt, err = machine_optimum(ctrl)
    tuner = snapff.Tuner(MODEL, ctrl, MOVE, terms=FRICTION_TERMS)
    assert tuner.gains["acceleration"] == 10.0 and tuner.gains["velocity"] == 0.0
    step = run_trials(tuner, ctrl, 8)
    got = np.array([step.gains[t] for t in FRICTION_TERMS])
    rel = (got - opt) / opt
    assert abs(rel[2]) < 0.005 and np.all(np.abs(rel[:2]) < 0.01), rel
    assert np.sum(err(got / np.array([20.0, 3.0, 10.0, 5e-7])) ** 2) <= 1.02 * np.sum(
        err(opt / np.array([20.0, 3.0, 10.0, 5e-7])) ** 2)
    assert np.max(np.abs(err(got / np.array([20.0, 3.0, 10.0, 5e-7])))) <= 1.1 * np.max(
        np.abs(err(opt / np.array([20.0, 3.0, 10.0, 5e-7]))))
    assert step.mass == step.gains["acceleration"] and step.snap_gain == step.gains["snap"]
    assert set(step.gains_std) == set(FRICTION_TERMS) and all(v > 0 for v in step.gains_std.values())
    # delta is set by the friction residual as much as by the modes: far from eq. 10's value
    d10 = snapff.feedforward.inverse_expansion(MODEL)[1]
    assert abs(rel[3]) < 0.02 and abs(step.snap_gain / d10 - 1) > 0.3


@pytest.mark.parametrize("integrator_hz", [None, 5.0])
def test_tuned_gains_carry_to_other_moves(integrator_hz):
    """Tuned on Table I, run on five other moves: within 1.5x of each move's own optimum with
    the friction terms (measured 0.90-1.10x, PID 0.92-1.09x); the paper's two terms are far
    worse (79-439x the friction terms' best, PID 34-158x)."""
    ctrl = snapff.pd_lowpass(MODEL, 80.0, TS, lowpass_hz=400.0, integrator_hz=integrator_hz)
    moves = other_moves(0.08, 0.5, 10.0, 2000.0, 1e6, ts=TS)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", snapff.SnapffWarning)
        demo = snapff.tuning.carry_demo(MODEL, ctrl, moves, friction=FRICTION)
    assert len(demo.rows["with friction terms"]) == 6
    for fr_row, two_row in zip(demo.rows["with friction terms"], demo.rows["the paper's two terms"]):
        assert fr_row.ratio < 1.5, fr_row
        assert two_row.tuned_peak > 20 * fr_row.optimum_peak, two_row
    # the optimum the rows compare with is independent of the tuner: this test's own on one move
    opt, err = machine_optimum(ctrl, moves["3rd order"])
    row = demo.rows["with friction terms"][-1]
    assert row.optimum_peak == pytest.approx(np.max(np.abs(err(opt / np.array([20.0, 3.0, 10.0, 5e-7])))), rel=0.02)
    d = demo.delta_report()
    assert abs(d["from_optimum"]) < 0.02 and d["from_eq10_model"] > 0.3     # measured +0.5 %, +55 %


def test_without_friction_two_terms_are_unchanged():
    """terms=("acceleration", "snap") is the two-term tuner: the same steps as ever (the
    existing suite's figures), and as a gains dict the same force."""
    ctrl = snapff.pd_lowpass(MODEL, 80.0, TS, lowpass_hz=400.0)
    a = snapff.Tuner(MODEL, ctrl, MOVE)
    b = snapff.Tuner(MODEL, ctrl, MOVE, terms=("acceleration", "snap"), gains={"acceleration": 10.0})
    np.testing.assert_array_equal(a.feedforward().force, b.feedforward().force)
    for k in range(3):
        sig = a.feedforward()
        e = snapff.simulate(MACHINE, ctrl, sig.reference, sig.force, noise_std=1e-9, seed=k).measured_error
        sa, sb = a.update(e), b.update(e)
        assert (sa.mass, sa.snap_gain) == (sb.mass, sb.snap_gain) == (sa.gains["acceleration"], sa.gains["snap"])


def test_feedforward_on_another_profile_uses_the_tuned_gains():
    ctrl = snapff.pd_lowpass(MODEL, 80.0, TS, lowpass_hz=400.0)
    tuner = snapff.Tuner(MODEL, ctrl, MOVE, terms=FRICTION_TERMS, gains={"velocity": 20.0, "coulomb": 3.0})
    other = snapff.plan(-0.02, 0.5, 10.0, 2000.0, 1e6, ts=TS)
    sig = tuner.feedforward(other)
    want = snapff.feedforward_signals(other, MODEL, "snap", gains=tuner.gains)
    np.testing.assert_array_equal(sig.force, want.force)
    np.testing.assert_array_equal(tuner.feedforward().force, snapff.feedforward_signals(
        MOVE, MODEL, "snap", gains=tuner.gains).force)


@pytest.mark.parametrize("terms, match", [
    (("acceleration", "mass"), "unknown term"),
    (("acceleration", "acceleration"), "twice"),
    ((), "non-empty"),
    ("snap", "non-empty tuple"),
])
def test_bad_sets_are_refused_by_name(terms, match):
    ctrl = snapff.pd_lowpass(MODEL, 80.0, TS, lowpass_hz=400.0)
    with pytest.raises(snapff.InputError, match=match):
        snapff.Tuner(MODEL, ctrl, MOVE, terms=terms)


def test_zero_or_collinear_responses_are_named():
    """The check every Tuner runs on its move's responses: a zero one is named, collinear
    ones are named together; nothing is built. (On rest-to-rest moves all six terms are
    separable: the smallest singular value of their unit-normed responses is 0.04-0.05 of the
    largest on Table I, a move that never cruises, a 3rd- and a 2nd-order move.)"""
    from types import SimpleNamespace
    from snapff.tuning import _identifiable

    x = np.sin(np.arange(3000) / 50.0)
    y = np.cos(np.arange(3000) / 7.0)
    mv = slice(0, 3000)
    with pytest.raises(snapff.InputError, match="term.s. jerk: zero on this move"):
        _identifiable(SimpleNamespace(terms=("acceleration", "jerk"), z=np.column_stack([x, 0 * x]), move=mv))
    with pytest.raises(snapff.InputError, match="terms velocity, coulomb cannot be told apart"):
        _identifiable(SimpleNamespace(terms=("velocity", "coulomb", "snap"), z=np.column_stack([x, -3 * x, y]),
                                      move=mv))
    _identifiable(SimpleNamespace(terms=("velocity", "snap"), z=np.column_stack([x, y]), move=mv))
    ctrl = snapff.pd_lowpass(MODEL, 80.0, TS, lowpass_hz=400.0)
    six = ("velocity", "coulomb", "acceleration", "jerk", "snap", "offset")
    assert snapff.Tuner(MODEL, ctrl, snapff.plan(0.005, 0.5, 10.0, 2000.0, 1e6, ts=TS), terms=six).terms == six


def test_cli_tunes_the_terms_from_traces(tmp_path, capsys):
    """snapff tune --trace ... --terms: the traces' feedforward columns give the gains each ran
    with; the result is the Python tuner's, number for number."""
    import json

    from snapff.cli import main

    cfg = snapff.reference_axis()
    ctrl, prof, sp = cfg.controller(), cfg.setpoint.profile(cfg.ts), cfg.setpoint
    tuner = snapff.Tuner(cfg.plant, ctrl, prof, pre=sp.pre_samples, post=sp.post_samples, terms=FRICTION_TERMS)
    paths = []
    for k in range(3):
        sig = tuner.feedforward()
        res = snapff.simulate(MACHINE, ctrl, sig.reference, sig.force, friction=FRICTION, noise_std=2e-9, seed=k)
        paths += ["--trace", str(tmp_path / f"t{k}.csv")]
        snapff.write_trace(paths[-1], snapff.Trace(sig.time, sig.reference, res.measured_error, None, sig.force))
        step = tuner.update(res.measured_error)
    assert main(["tune", *paths, "--terms", ",".join(FRICTION_TERMS), "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    for t in FRICTION_TERMS:
        assert out["gains"][t] == pytest.approx(step.gains[t], rel=1e-9)
    assert main(["tune", *paths[:2], "--terms", "velocity,mass"]) == 2
    assert "unknown term(s) 'mass'" in capsys.readouterr().err


def test_a_term_the_noise_hides_is_refused_not_returned():
    """With 3 um of sensor noise delta's noise-limited sigma exceeds its size (eq. 10's
    value): the update says which terms the trial cannot determine and leaves every gain."""
    ctrl = snapff.pd_lowpass(MODEL, 80.0, TS, lowpass_hz=400.0)
    tuner = snapff.Tuner(MODEL, ctrl, MOVE, terms=FRICTION_TERMS)
    before = tuner.gains
    sig = tuner.feedforward()
    res = snapff.simulate(MACHINE, ctrl, sig.reference, sig.force, friction=FRICTION, noise_std=3e-6, seed=3)
    with pytest.raises(snapff.InputError, match=r"cannot determine snap: the sensor noise alone leaves snap \+-"):
        tuner.update(res.measured_error)
    assert tuner.gains == before and tuner.history == []
