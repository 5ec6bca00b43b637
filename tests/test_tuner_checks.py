"""The tuner checks its data before it believes it: traces of another scale, sign, time or
move are refused (or, for a time shift, moved back) with the likely cause named, and a
machine far from its model is told apart from a wrong trace (regression tests of what a
hostile user found)."""
import json
import warnings

import numpy as np
import pytest

import snapff
from snapff.cli import main
from snapff.tuning import reference_machine
from test_tuning import CTRL, MODEL, MOVE, optimum, trial, true_error

pytestmark = pytest.mark.filterwarnings("ignore:mode.s. at .* above the Nyquist:snapff.SnapffWarning")

MACHINE = reference_machine(MODEL)
D0 = snapff.inverse_expansion(MODEL)[1]


def tuner(**kw):
    return snapff.Tuner(MODEL, CTRL, MOVE, **kw)


@pytest.mark.parametrize("scale", [1e200, 1e300, 1e6, -1e6])
def test_an_error_beyond_any_servo_error_of_the_move_is_refused(scale):
    t = tuner()
    with pytest.raises(snapff.InputError, match="not in metres"):
        t.update(scale * trial(t, MACHINE, 1e-9, 1))
    with pytest.raises(snapff.InputError, match="not in metres"):
        snapff.tune(MODEL, CTRL, MOVE, scale * trial(t, MACHINE, 1e-9, 1))
    assert t.history == []


def test_an_error_of_zeros_is_refused():
    with pytest.raises(snapff.InputError, match="exactly 0 during the move"):
        tuner().update(np.zeros(tuner().samples))


@pytest.mark.parametrize("machine_d", [1.0, 0.0])
def test_a_sign_flipped_trace_on_its_own_is_refused(machine_d):
    t = tuner(snap_gain=machine_d * D0)
    with pytest.raises(snapff.InputError, match="y - r"):
        t.update(-trial(t, MACHINE, 1e-9, 1) if machine_d == 0 else -trial(tuner(), MACHINE, 1e-9, 1),
                 snap_gain=0.0 if machine_d else None)


@pytest.mark.parametrize("shift", [1, 2, 3, 5, -1, -3])
def test_a_shifted_trace_is_moved_back_and_tunes_as_the_aligned_one(shift):
    t = tuner()
    e = trial(t, MACHINE, 1e-9, 1)
    aligned = tuner().update(e)
    shifted = np.roll(e, shift)
    with pytest.warns(snapff.SnapffWarning, match=f"{abs(shift)} sample.s. {'late' if shift > 0 else 'early'}"):
        step = t.update(shifted)
    assert step.shift == shift
    assert step.mass == pytest.approx(aligned.mass, rel=1e-6)
    assert step.snap_gain == pytest.approx(aligned.snap_gain, rel=2e-3)
    assert step.predicted_peak_error == pytest.approx(aligned.predicted_peak_error, rel=0.05)


def test_an_aligned_trace_is_not_shifted():
    for machine in (MODEL, MACHINE, MODEL.scaled(1.3, 1.0, 1.0), MODEL.scaled(1.0, 0.85, 2.0)):
        t = tuner()
        with warnings.catch_warnings():
            warnings.filterwarnings("error", "the trace is", snapff.SnapffWarning)
            assert t.update(trial(t, machine, 1e-9, 1)).shift == 0


@pytest.mark.parametrize("factor", [2.0, 3.0, 0.3])
def test_a_feedforward_column_off_by_a_factor_is_refused(factor):
    t = tuner(snap_gain=D0)
    e = trial(t, MACHINE, 1e-9, 1)
    with pytest.raises(snapff.InputError, match="implies a machine of mass .* off by a factor"):
        t.update(e, mass=factor * MODEL.mass, snap_gain=factor * D0)
    assert t.history == []


def converge(t, machine, trials=6):
    for k in range(trials):
        step = t.update(trial(t, machine, 1e-9, k + 1))
    return step


@pytest.mark.parametrize("machine, start", [
    (MODEL.scaled(1.3, 1.0, 1.0), {}),                         # 30 % heavier than the model
    (MODEL.scaled(1.3, 0.85, 2.0), {}),
    (MACHINE, {"mass": 0.0}),                                  # the first trial without feedforward
    (MODEL.scaled(1.3, 1.0, 1.0), {"mass": 0.0}),
])
def test_a_machine_far_from_the_model_is_tuned_not_refused(machine, start):
    (m_opt, d_opt), _ = optimum(machine)
    step = converge(tuner(**start), machine)
    assert step.mass == pytest.approx(m_opt, rel=1e-3)
    assert step.snap_gain == pytest.approx(d_opt, rel=0.05)


def test_a_machine_beyond_the_tolerance_is_refused_with_the_way_on():
    heavy = MODEL.scaled(1.8, 1.0, 1.0)
    t = tuner()
    with pytest.raises(snapff.InputError, match=r"\+8\d% from the model's .*widen max_mass_offset"):
        t.update(trial(t, heavy, 1e-9, 1))
    (m_opt, _), _ = optimum(heavy)
    assert converge(tuner(max_mass_offset=1.0), heavy, 8).mass == pytest.approx(m_opt, rel=1e-3)
    nearer = snapff.Tuner(MODEL.scaled(1.7, 1.0, 1.0), CTRL, MOVE)      # or a model nearer the machine
    assert converge(nearer, heavy, 6).mass == pytest.approx(m_opt, rel=1e-3)


def test_a_trace_of_another_move_is_refused():
    other = snapff.Tuner(MODEL, CTRL, snapff.plan(0.05, 0.4, 8.0, 2000.0, 1e6, ts=MOVE.ts))
    e = trial(other, MACHINE, 1e-9, 1)
    e = np.resize(e, tuner().samples)
    with pytest.raises(snapff.InputError, match="not a trace of this move"):
        tuner().update(e)


@pytest.mark.parametrize("kw", [{"mass": -1.0}, {"mass": 1e300}, {"snap_gain": 1e300}, {"max_mass_offset": 0.0},
                                {"max_shift": -1}, {"check_sign": 1}])
def test_bad_tuner_options_are_refused(kw):
    with pytest.raises(snapff.InputError, match=next(iter(kw))):
        tuner(**kw)


def test_a_stated_mass_at_or_below_zero_or_absurd_is_refused():
    t = tuner()
    e = trial(t, MACHINE, 1e-9, 1)
    for m in (-1.0, 1e300, float("nan")):
        with pytest.raises(snapff.InputError, match="mass"):
            t.update(e, mass=m)


def _bad_json(text):
    def refuse(name):
        raise AssertionError(f"{name} in JSON")
    return json.loads(text, parse_constant=refuse)


def machine_trace():
    """A trace as a scope records it: the axis file's first trial on the reference machine."""
    cfg = snapff.load_axis("examples/xy_table.toml")
    sig = snapff.Tuner(cfg.plant, cfg.controller(), cfg.setpoint.profile(cfg.ts)).feedforward()
    res = snapff.simulate(reference_machine(cfg.plant), cfg.controller(), sig.reference, sig.force,
                          noise_std=1e-9, seed=1)
    return snapff.Trace.from_simulation(res)


def test_cli_tune_refuses_an_absurd_trace_and_prints_valid_json_otherwise(tmp_path, capsys):
    good = machine_trace()
    path = tmp_path / "t.csv"
    snapff.write_trace(path, good)
    assert main(["tune", "--trace", str(path), "--json"]) == 0
    _bad_json(capsys.readouterr().out)
    snapff.write_trace(path, snapff.Trace(good.time, good.reference, good.error * 0 + 1e300, good.force,
                                          good.feedforward))
    assert main(["tune", "--trace", str(path), "--json"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "not in metres" in err[0]
    snapff.write_trace(path, snapff.Trace(good.time, good.reference, good.error, good.force, 2 * good.feedforward))
    assert main(["tune", "--trace", str(path)]) == 2
    assert "off by a factor" in capsys.readouterr().err
    snapff.write_trace(path, snapff.Trace(good.time, good.reference, good.error, good.force, good.feedforward))
    assert main(["tune", "--trace", str(path), "--max-mass-offset", "0.01"]) == 2
    assert "at most +-1%" in capsys.readouterr().err


# -- tune_from_trials ---------------------------------------------------------------------

from test_tuning import F_D, F_M, REF   # noqa: E402


def trials(ms, ds, seed, noise=1e-9, machine=MACHINE):
    return np.array([snapff.simulate(machine, CTRL, REF, m * F_M + d * F_D, noise_std=noise,
                                     seed=1000 * seed + i).measured_error for i, (m, d) in enumerate(zip(ms, ds))])


@pytest.mark.parametrize("ms, ds", [([10, 10.5, 10], [0, 0, 1.5 * D0]),          # steps of the order of delta
                                    ([10, 10.2, 10], [D0, D0, 1.3 * D0]),        # smaller ones
                                    ([10, 10.5, 10, 10.3], [0, 0, 1.5 * D0, D0])])
def test_tune_from_trials_sigma_covers_the_error_over_seeds(ms, ds):
    (m_opt, d_opt), _ = optimum(MACHINE)
    z = []
    for seed in range(60):
        st = snapff.tune_from_trials(MOVE, trials(ms, ds, seed), ms, ds)
        z.append(((st.mass - m_opt) / st.mass_std, (st.snap_gain - d_opt) / st.snap_gain_std))
    z = np.array(z)
    assert np.all(np.std(z, axis=0) < 1.35), np.std(z, axis=0)       # not too small (60 seeds: +-10 %)
    assert np.all(np.std(z, axis=0) > 0.3), np.std(z, axis=0)        # nor needlessly large
    assert np.all(np.mean(np.abs(z) < 2, axis=0) >= 0.85)


def test_tune_from_trials_refuses_trials_that_cannot_determine_the_parameters():
    ms, ds = [10, 10.5, 10], [0, 0, 1.5 * D0]
    n = trials(ms, ds, 0).shape[1]
    with pytest.raises(snapff.InputError, match="differ between trials before the move"):
        snapff.tune_from_trials(MOVE, np.array([np.full(n, v) for v in (1e-6, 2e-6, -3e-6)]), ms, ds)
    with pytest.raises(snapff.InputError, match="do not determine"):            # constant, all the same
        snapff.tune_from_trials(MOVE, np.full((3, n), 1e-6), ms, ds)
    one = trials(ms, ds, 0)[0]
    with pytest.raises(snapff.InputError, match="do not determine"):            # three identical rows
        snapff.tune_from_trials(MOVE, np.stack([one, one, one]), ms, ds)
    tiny_m, tiny_d = [10, 10.001, 10], [D0, D0, 1.002 * D0]
    with pytest.raises(snapff.InputError, match="only .* times its noise"):     # steps drowned in the noise
        snapff.tune_from_trials(MOVE, trials(tiny_m, tiny_d, 0), tiny_m, tiny_d)
    with pytest.raises(snapff.InputError, match="errors are exactly 0"):
        snapff.tune_from_trials(MOVE, np.zeros((3, n)), ms, ds)
    with pytest.raises(snapff.InputError, match="one line"):
        snapff.tune_from_trials(MOVE, trials(ms, ds, 0), [10, 10, 10], [0, 0, 0])


def test_tune_from_trials_refuses_what_is_not_real():
    ms, ds = [10, 10.5, 10], [0, 0, 1.5 * D0]
    e = trials(ms, ds, 0)
    with pytest.raises(snapff.InputError, match="errors has complex values"):
        snapff.tune_from_trials(MOVE, e + 1e-12j, ms, ds)
    with pytest.raises(snapff.InputError, match="errors is an array of bools"):
        snapff.tune_from_trials(MOVE, e > 0, ms, ds)
    flipped = snapff.tune_from_trials(MOVE, -e, ms, ds)      # y - r: the same optimum of |e|^2
    assert flipped.mass == pytest.approx(snapff.tune_from_trials(MOVE, e, ms, ds).mass, rel=1e-12)
    st = snapff.tune_from_trials(MOVE, e * 1e290, ms, ds)                        # scaled: no overflow
    assert np.isfinite([st.mass, st.mass_std, st.snap_gain_std, st.predicted_peak_error]).all()


def test_tune_from_trials_checks_memory_before_it_allocates():
    e = np.broadcast_to(np.zeros(1), (4, 10 ** 9))   # a view: no memory of its own
    old = snapff.set_memory_limit(1 << 30)
    try:
        with pytest.raises(snapff.MemoryLimitError, match="tune_from_trials"):
            snapff.tune_from_trials(MOVE, e, [10, 10.5, 10, 10], [0, 0, D0, 0])
    finally:
        snapff.set_memory_limit(old)


@pytest.mark.parametrize("shift", [3, -2])
def test_cli_tune_moves_a_shifted_trace_back(tmp_path, capsys, shift):
    good = machine_trace()
    aligned, shifted = tmp_path / "a.csv", tmp_path / "s.csv"
    snapff.write_trace(aligned, good)
    late = (lambda v: np.r_[np.full(shift, v[0]), v[:-shift]]) if shift > 0 else (lambda v: np.r_[v[-shift:], np.full(-shift, v[-1])])
    snapff.write_trace(shifted, snapff.Trace(good.time, *(late(v) for v in
                                                          (good.reference, good.error, good.force, good.feedforward))))
    assert main(["tune", "--trace", str(aligned), "--json"]) == 0
    want = json.loads(capsys.readouterr().out)
    assert main(["tune", "--trace", str(shifted), "--json"]) == 0
    out = capsys.readouterr()
    got = json.loads(out.out)
    assert f"{abs(shift)} sample(s) {'late' if shift > 0 else 'early'}" in out.err
    assert out.err.count("snapff: note") == 1 + out.err.count("Nyquist")
    assert got["mass"] == pytest.approx(want["mass"], rel=1e-9)
    assert got["snap_gain"] == pytest.approx(want["snap_gain"], rel=1e-6)


def test_update_trace_matches_a_trace_to_the_move_as_the_cli_does():
    cfg = snapff.load_axis("examples/xy_table.toml")
    t = snapff.Tuner(cfg.plant, cfg.controller(), cfg.setpoint.profile(cfg.ts))
    good = machine_trace()
    step, (m, d, where) = t.update_trace(good)
    assert where == "from its feedforward column" and m == pytest.approx(cfg.plant.mass, rel=1e-9)
    bare = snapff.Trace(good.time, good.reference + 0.3, good.error)           # no column, an offset
    with pytest.raises(snapff.InputError, match="give mass and snap_gain"):
        snapff.Tuner(cfg.plant, cfg.controller(), cfg.setpoint.profile(cfg.ts)).update_trace(bare)
    other = snapff.Trace(good.time, 2 * good.reference, good.error)
    with pytest.raises(snapff.InputError, match="not a trace of this move"):
        t.update_trace(other, mass=10.0, snap_gain=0.0)
