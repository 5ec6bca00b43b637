"""Tuning m and delta from measured servo errors (snapff.Tuner, snapff.tune), checked against
the optimum found independently: least squares on noise-free simulations of the machine."""
import numpy as np
import pytest

import snapff
from conftest import TS, reference_axis
from snapff.tuning import MACHINE_ERRORS, reference_machine

pytestmark = pytest.mark.filterwarnings("ignore:mode.s. at .* above the Nyquist:snapff.SnapffWarning")

MODEL = reference_axis()
CTRL = snapff.pd_lowpass(MODEL, 80.0, TS, lowpass_hz=400.0)
MOVE = snapff.plan(0.08, 0.5, 10.0, 2000.0, 1e6, ts=TS)
PRE, POST = 200, 2000


def terms():
    """Independent of the tuner: Fig. 8's two feedforward terms and the reference."""
    acc = MOVE.sample(pre=PRE, post=POST).acceleration
    f_m, ref, _ = snapff.SnapFeedforward(1.0, 0.0, TS).process(acc)
    f_d, _, _ = snapff.SnapFeedforward(0.0, 1.0, TS).process(acc)
    return ref, f_m, f_d


REF, F_M, F_D = terms()
MOTION = slice(PRE + 1, PRE + 1 + MOVE.total_samples)   # the move, delayed one sample as Fig. 8 delays it


def true_error(machine, m, d):
    return snapff.simulate(machine, CTRL, REF, m * F_M + d * F_D, signals=("error",)).error


def optimum(machine):
    """(m, delta) minimising sum e^2 of the move on the machine: e is affine in them."""
    c = true_error(machine, 0.0, 0.0)
    phi = np.column_stack([true_error(machine, 1.0, 0.0) - c, true_error(machine, 0.0, 1.0) - c])
    theta = -np.linalg.lstsq(phi, c, rcond=None)[0]
    return theta, np.max(np.abs((c + phi @ theta)[MOTION]))


def trial(tuner, machine, noise, seed):
    sig = tuner.feedforward()
    return snapff.simulate(machine, CTRL, sig.reference, sig.force, noise_std=noise, seed=seed).measured_error


def test_the_tuner_reaches_the_machines_optimum_in_three_trials():
    machine = reference_machine(MODEL)
    (m_opt, d_opt), peak_opt = optimum(machine)
    tuner = snapff.Tuner(MODEL, CTRL, MOVE)
    assert (tuner.mass, tuner.snap_gain) == (MODEL.mass, 0.0)
    for k in range(3):
        step = tuner.update(trial(tuner, machine, MACHINE_ERRORS["noise_std"], seed=k + 1))
    assert step.mass == pytest.approx(m_opt, rel=0.005)
    assert step.snap_gain == pytest.approx(d_opt, rel=0.02)
    peak = np.max(np.abs(true_error(machine, step.mass, step.snap_gain)[MOTION]))
    assert peak <= 1.10 * peak_opt
    # the optimum is not the machine's eq. 10 value: the doubled damping and the move's
    # high-frequency content move it by about 4 %
    assert 0.02 < abs(d_opt / snapff.snap_gain(machine) - 1) < 0.07
    assert step.noise_std > 0 and step.mass_std > 0 and step.snap_gain_std > 0


def test_with_ten_times_the_noise_it_is_unbiased_over_seeds():
    machine = reference_machine(MODEL)
    (m_opt, d_opt), _ = optimum(machine)
    z = []
    for seed in range(10):
        tuner = snapff.Tuner(MODEL, CTRL, MOVE)
        for k in range(6):
            step = tuner.update(trial(tuner, machine, 10 * MACHINE_ERRORS["noise_std"], seed=100 * seed + k))
        z.append([(step.mass - m_opt) / step.mass_std, (step.snap_gain - d_opt) / step.snap_gain_std])
        assert step.snap_gain == pytest.approx(d_opt, rel=0.05)
    z = np.array(z)
    assert np.all(np.abs(z) < 4)                       # each inside its stated uncertainty
    assert np.all(np.abs(z.mean(axis=0)) < 3 / np.sqrt(len(z)) + 0.5)   # no bias beyond the method's
    assert 0.3 < np.std(z[:, 1]) < 2.0                 # and the stated uncertainty is the spread


def test_one_shot_on_a_machine_equal_to_its_model_is_exact():
    (m_opt, d_opt), _ = optimum(MODEL)
    e = snapff.simulate(MODEL, CTRL, REF, MODEL.mass * F_M).measured_error
    step = snapff.tune(MODEL, CTRL, MOVE, e, mass=MODEL.mass, snap_gain=0.0)
    assert step.mass == pytest.approx(m_opt, rel=1e-6) and step.snap_gain == pytest.approx(d_opt, rel=1e-6)
    assert step.mass_std == 0.0 and step.snap_gain_std == 0.0      # no noise, no uncertainty


@pytest.mark.parametrize("machine", [
    MODEL.scaled(0.9, 1.2, 0.5),                                                     # lighter, stiffer
    snapff.ModalPlant(10.4, list(MODEL.modes) + [snapff.Mode(350, 0.05, 0.3)]),      # a mode the model lacks
    snapff.ModalPlant(10.0, [snapff.Mode(520, 0.03, 1.2), snapff.Mode(1300, 0.02, -0.7)]),  # other modes
], ids=["scaled", "extra-mode", "other-modes"])
def test_other_wrong_machines(machine):
    (m_opt, d_opt), peak_opt = optimum(machine)
    tuner = snapff.Tuner(MODEL, CTRL, MOVE)
    for k in range(5):
        step = tuner.update(trial(tuner, machine, 1e-9, seed=k + 1))
    assert step.mass == pytest.approx(m_opt, rel=0.005) and step.snap_gain == pytest.approx(d_opt, rel=0.02)
    assert np.max(np.abs(true_error(machine, step.mass, step.snap_gain)[MOTION])) <= 1.10 * peak_opt


def test_traces_that_do_not_belong_are_refused_with_nothing_updated():
    machine = reference_machine(MODEL)
    tuner = snapff.Tuner(MODEL, CTRL, MOVE)
    tuner.update(trial(tuner, machine, 1e-9, seed=1))
    before = (tuner.mass, tuner.snap_gain, len(tuner.history))
    good = trial(tuner, machine, 1e-9, seed=2)
    other = snapff.plan(0.05, 0.5, 10.0, 2000.0, 1e6, ts=TS)
    sig = snapff.feedforward_signals(other, MODEL, "acceleration", pre=PRE, post=tuner.samples - PRE - 1 - other.total_samples)
    wrong_move = snapff.simulate(machine, CTRL, sig.reference, sig.force, noise_std=1e-9, seed=3).measured_error
    nan = good.copy()
    nan[500] = np.nan
    for bad, needle in ((good[:-1], "samples"), (good[:PRE + 100], "samples"), (nan, "not finite"),
                        (wrong_move, "not a trace of this move")):
        with pytest.raises(snapff.InputError, match=needle):
            tuner.update(bad)
        assert (tuner.mass, tuner.snap_gain, len(tuner.history)) == before
    tuner.update(good)                                   # and it goes on from where it was
    assert len(tuner.history) == 2


def test_from_trials_alone_without_a_model():
    """Three trials far apart determine the machine's responses; the noise's bias in them
    (errors in variables) is removed, so over seeds the estimate centres on the optimum."""
    machine = reference_machine(MODEL)
    (m_opt, d_opt), _ = optimum(machine)
    points = [(10.0, 0.0), (10.5, -5e-7), (10.2, -9e-7)]
    z = []
    for seed in range(8):
        errors = [snapff.simulate(machine, CTRL, REF, m * F_M + d * F_D, noise_std=1e-8, seed=10 * seed + i).measured_error
                  for i, (m, d) in enumerate(points)]
        step = snapff.tune_from_trials(MOVE, errors, [p[0] for p in points], [p[1] for p in points], pre=PRE)
        assert step.mass == pytest.approx(m_opt, rel=0.005) and step.snap_gain == pytest.approx(d_opt, rel=0.02)
        z.append((step.snap_gain - d_opt) / step.snap_gain_std)
    assert abs(np.mean(z)) < 1.5 and np.max(np.abs(z)) < 5
    with pytest.raises(snapff.InputError, match="one line"):
        snapff.tune_from_trials(MOVE, errors, [10.0, 10.5, 11.0], [0.0, -5e-7, -1e-6], pre=PRE)
    with pytest.raises(snapff.InputError, match="n_trials >= 3"):
        snapff.tune_from_trials(MOVE, errors[:2], [10.0, 10.5], [0.0, -5e-7], pre=PRE)


def test_cli_tune_from_trace_files(tmp_path, capsys):
    """Trials recorded as trace files (with their feedforward column) tune like the Tuner."""
    import json

    from snapff.cli import main

    cfg = snapff.load_axis("examples/xy_table.toml")
    machine = reference_machine(cfg.plant)
    ctrl = cfg.controller()
    tuner = snapff.Tuner(cfg.plant, ctrl, cfg.setpoint.profile(cfg.ts))
    paths = []
    for k in range(3):
        sig = tuner.feedforward()
        res = snapff.simulate(machine, ctrl, sig.reference, sig.force, noise_std=1e-9, seed=k + 1)
        path = tmp_path / f"trial{k + 1}.csv"
        snapff.write_trace(path, snapff.Trace.from_simulation(res))
        paths.append(path)
        expect = tuner.update(res.measured_error)
    argv = ["tune", "examples/xy_table.toml", "--json"] + [a for p in paths for a in ("--trace", str(p))]
    assert main(argv) == 0
    out = json.loads(capsys.readouterr().out)
    for key in ("mass", "snap_gain", "mass_std", "snap_gain_std", "predicted_peak_error", "converged"):
        assert key in out
    assert out["mass"] == pytest.approx(expect.mass, rel=1e-12)
    assert out["snap_gain"] == pytest.approx(expect.snap_gain, rel=1e-9)


def test_cli_tune_refuses_traces_of_another_move(tmp_path, capsys):
    from snapff.cli import main

    cfg = snapff.load_axis("examples/xy_table.toml")
    other = snapff.plan(0.05, 0.5, 10.0, 2000.0, 1e6, ts=cfg.ts)
    n = cfg.setpoint.pre_samples + cfg.setpoint.profile(cfg.ts).total_samples + 1 + cfg.setpoint.post_samples
    sig = snapff.feedforward_signals(other, cfg.plant, "acceleration", pre=cfg.setpoint.pre_samples,
                                     post=n - cfg.setpoint.pre_samples - 1 - other.total_samples)
    res = snapff.simulate(cfg.plant, cfg.controller(), sig.reference, sig.force)
    path = tmp_path / "other.csv"
    snapff.write_trace(path, snapff.Trace.from_simulation(res))
    short = tmp_path / "short.csv"
    short.write_text("\n".join(path.read_text().splitlines()[:300]) + "\n")
    nan = tmp_path / "nan.csv"
    lines = path.read_text().splitlines()
    lines[400] = lines[400].replace(lines[400].split(",")[2], "nan", 1)
    nan.write_text("\n".join(lines) + "\n")
    for bad, needle in ((path, "not this axis file's move"), (short, "samples"), (nan, "line 401")):
        assert main(["tune", "examples/xy_table.toml", "--trace", str(bad)]) == 2
        err = [ln for ln in capsys.readouterr().err.splitlines() if "note:" not in ln]
        assert len(err) == 1 and needle in err[0], err


def test_a_trace_recorded_as_y_minus_r_is_refused():
    machine = reference_machine(MODEL)
    tuner = snapff.Tuner(MODEL, CTRL, MOVE)
    with pytest.raises(snapff.InputError, match="opposite sign to the model's eq. 10 value .*y - r"):
        tuner.update(-trial(tuner, machine, 1e-9, seed=1))   # the machine's delta of the other sign
    assert tuner.history == []
    # without that check (a machine unlike its model), the change between trials tells it
    tuner = snapff.Tuner(MODEL, CTRL, MOVE, check_sign=False)
    with pytest.warns(snapff.SnapffWarning, match="opposite sign to the model's eq. 10"):
        tuner.update(-trial(tuner, machine, 1e-9, seed=1))
    with pytest.raises(snapff.InputError, match="y - r"):
        tuner.update(-trial(tuner, machine, 1e-9, seed=2))
    assert len(tuner.history) == 1


def test_cli_tune_trace_without_feedforward_needs_the_values_it_ran_with(tmp_path, capsys):
    from snapff.cli import main

    cfg = snapff.load_axis("examples/xy_table.toml")
    tuner = snapff.Tuner(cfg.plant, cfg.controller(), cfg.setpoint.profile(cfg.ts))
    sig = tuner.feedforward()
    res = snapff.simulate(reference_machine(cfg.plant), cfg.controller(), sig.reference, sig.force,
                          noise_std=1e-9, seed=1)
    tr = snapff.Trace.from_simulation(res)
    bare = snapff.Trace(tr.time, tr.reference + 0.25, tr.error)     # no feedforward; an absolute position
    path = tmp_path / "bare.csv"
    snapff.write_trace(path, bare)
    assert main(["tune", "--trace", str(path)]) == 2
    assert "give --mass and --snap-gain" in capsys.readouterr().err
    assert main(["tune", "--trace", str(path), "--mass", "10", "--snap-gain", "0", "--json"]) == 0
    out = __import__("json").loads(capsys.readouterr().out)
    assert out["mass"] == pytest.approx(tuner.update(res.measured_error).mass, rel=1e-12)


def test_tuning_under_a_pid():
    """The tuner with a PID instead of the PD (integrator at 5 Hz): after 3 trials on the
    reference machine, m and delta as near the machine's optimum as under the PD."""
    import snapff
    from snapff.tuning import demo

    axis = snapff.reference_axis()
    prof = axis.setpoint.profile(axis.ts)
    out = {}
    for name, kw in (("pd", {}), ("pid", {"integrator_hz": 5.0})):
        ctrl = snapff.pd_lowpass(axis.plant, 80.0, axis.ts, lowpass_hz=400.0, **kw)
        run = demo(axis.plant, ctrl, prof, trials=3)
        m_opt, d_opt = run.optimum
        out[name] = (run.steps[-1].mass / m_opt - 1, run.steps[-1].snap_gain / d_opt - 1,
                     run.tuned_peak_errors[-1] / run.optimum_peak_error)
    for name, (dm, dd, peak) in out.items():
        assert abs(dm) < 1e-4 and abs(dd) < 0.01 and peak < 1.05, (name, out)
