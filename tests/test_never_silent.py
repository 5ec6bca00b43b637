"""Never silently wrong: inputs that numpy would quietly turn into numbers, and outputs that
would overwrite their own inputs (regression tests of what a hostile user found)."""
import numpy as np
import pytest

import snapff
from conftest import TS, bang_bang_acceleration


@pytest.mark.parametrize("bad, what", [
    (np.ones(20, dtype=bool), "bools"),
    (np.arange(20).astype("datetime64[D]"), "dates"),
    (np.arange(20).astype("timedelta64[s]"), "time spans"),
    (np.array([0.0] * 20, dtype=object), "Python objects"),
    (np.zeros(20, dtype=[("x", float)]), "records"),
    ([True] * 20, "bools"),
])
def test_arrays_that_are_not_numbers_are_refused_as_signals(axis, controller, bad, what):
    with pytest.raises(snapff.InputError, match=f"reference is an array of {what}"):
        snapff.simulate(axis, controller, bad)
    r = np.zeros(20)
    with pytest.raises(snapff.InputError, match=f"feedforward is an array of {what}"):
        snapff.simulate(axis, controller, r, bad)


def test_integer_signals_are_still_numbers(axis, controller):
    a = snapff.simulate(axis, controller, np.arange(20), np.arange(20, dtype=np.int32))
    b = snapff.simulate(axis, controller, np.arange(20.0), np.arange(20.0))
    assert np.array_equal(a.error, b.error)


def _move():
    acc = bang_bang_acceleration(n_pre=10, n_acc=50, n_post=50)
    return snapff.zoh_position(acc, TS), 10.0 * acc


def test_one_array_for_two_signals_is_refused(axis, controller):
    r, f = _move()
    e = np.empty_like(r)
    with pytest.raises(snapff.InputError, match=r"out\['error'\] and out\['control'\] share memory"):
        snapff.simulate(axis, controller, r, f, out={"error": e, "control": e})
    whole = np.empty(2 * r.size)
    with pytest.raises(snapff.InputError, match="share memory"):   # overlapping views of one buffer
        snapff.simulate(axis, controller, r, f, out={"error": whole[:r.size], "control": whole[r.size - 1:-1]})


def test_an_output_over_an_input_is_refused(axis, controller):
    r, f = _move()
    with pytest.raises(snapff.InputError, match=r"out\['error'\] shares memory with reference"):
        snapff.simulate(axis, controller, r, f, out={"error": r})
    with pytest.raises(snapff.InputError, match=r"out\['control'\] shares memory with feedforward"):
        snapff.simulate(axis, controller, r, f, out={"control": f})
    rs, fs = np.stack([r, r]), np.stack([f, f])
    with pytest.raises(snapff.InputError, match="shares memory with references"):
        snapff.simulate_batch(axis, controller, rs, fs, out={"error": rs})


def test_separate_output_arrays_are_filled(axis, controller):
    r, f = _move()
    whole = np.empty(2 * r.size)
    e, u = whole[:r.size], whole[r.size:]
    res = snapff.simulate(axis, controller, r, f, out={"error": e, "control": u})
    ref = snapff.simulate(axis, controller, r, f)
    assert np.array_equal(e, ref.error) and np.array_equal(u, ref.control)
    assert res.error is e


# -- memory for the whole command -------------------------------------------------------

import tracemalloc  # noqa: E402

from snapff.cli import main  # noqa: E402


@pytest.fixture
def long_axis(tmp_path):
    """The reference axis with a 200 m move: 1.6e6 samples."""
    text = open("examples/xy_table.toml").read().replace("distance = 0.08", "distance = 200.0")
    path = tmp_path / "long.toml"
    path.write_text(text)
    return path


@pytest.mark.parametrize("command", [["simulate"], ["compare"], ["reproduce", "--quiet"], ["tune", "--demo"]])
def test_a_command_is_refused_with_its_memory_before_it_starts(long_axis, command, capsys):
    # (the commands' lazy imports, matplotlib's among them, are not their work's memory: made
    # before the count, so that the case passes alone as in the suite)
    import snapff.paper  # noqa: F401
    from snapff._output import pyplot_agg
    pyplot_agg()
    old = snapff.set_memory_limit("200M")
    try:
        tracemalloc.start()
        rc = main([command[0], str(long_axis)] + command[1:])
        peak = tracemalloc.get_traced_memory()[1]
        tracemalloc.stop()
    finally:
        snapff.set_memory_limit(old)
    err = capsys.readouterr().err.strip().splitlines()
    assert rc == 2 and len(err) == 1, err
    assert "samples x" in err[0] and "more than the memory limit of 200 MiB" in err[0]
    assert peak < 20e6                       # refused before the work, not at the limit


def test_a_bad_memory_limit_is_an_error_of_the_call_not_of_import():
    import subprocess
    import sys

    env = {"SNAPFF_MEMORY_LIMIT": "lots", "PATH": "/usr/bin:/bin"}
    ok = subprocess.run([sys.executable, "-c", "import snapff; print('imported')"], capture_output=True, text=True,
                        env=env)
    assert ok.returncode == 0 and "imported" in ok.stdout, ok.stderr
    bad = subprocess.run([sys.executable, "-m", "snapff.cli", "simulate", "examples/xy_table.toml"],
                         capture_output=True, text=True, env=env)
    assert bad.returncode == 2 and "Traceback" not in bad.stderr
    assert bad.stderr.strip().splitlines()[-1] == \
        "snapff: error: SNAPFF_MEMORY_LIMIT = 'lots' is not a size (e.g. 8G, 512M, 1e9)"
    for text in ("inf", "nan", "-1G", "0"):
        with pytest.raises(snapff.InputError, match="SNAPFF_MEMORY_LIMIT|nbytes"):
            snapff.memory._parse_bytes(text)


# -- absurd but finite ---------------------------------------------------------------------

@pytest.mark.parametrize("freq", [6e-298, 1e-200])
def test_a_mode_whose_compliance_overflows_is_refused_naming_it(freq):
    with pytest.raises(snapff.InputError, match=r"modes\[1\].freq_hz = .* is out of range"):
        snapff.ModalPlant(10.0, [snapff.Mode(600, 0.02, 1.0), snapff.Mode(freq, 0.02, 1.0)])


def test_the_reference_axis_scaled_by_1e_minus_300_is_refused():
    with pytest.raises(snapff.InputError, match="freq_hz = .* is out of range"):
        snapff.ModalPlant(10.0, [snapff.Mode(600, 0.02, 1.0)]).scaled(freq=1e-300)


@pytest.mark.parametrize("extra, field", [("mass = 1e300", "rms_servo_error"), ("snap_gain = 1e308", "snap_gain")])
def test_absurd_feedforward_gains_give_finite_results_or_a_named_refusal(tmp_path, capsys, extra, field):
    import json

    text = open("examples/xy_table.toml").read().replace('snap_source = "difference"',
                                                          'snap_source = "difference"\n' + extra)
    path = tmp_path / "a.toml"
    path.write_text(text)
    rc = main(["simulate", str(path), "--json"])
    out = capsys.readouterr()
    if rc == 0:
        values = json.loads(out.out, parse_constant=lambda c: pytest.fail(f"{c} in the JSON"))
        assert np.isfinite(values[field])
    else:
        assert rc == 2 and field in out.err and "out of range" in out.err


def test_a_simulation_that_overflows_is_an_error_not_infinities(axis, controller):
    r = np.zeros(400)
    f = np.full(400, 1e307)
    with pytest.raises(snapff.InputError, match="the simulation overflows: .* not finite from sample"):
        snapff.simulate(snapff.ModalPlant(1e-300, []), controller, r, f)
    res = snapff.simulate(axis, controller, r, np.full(400, 1e200))
    assert np.isfinite(res.summary().rms_servo_error)


def test_simulate_says_when_the_machine_loop_is_unstable(tmp_path, capsys):
    text = open("examples/xy_table.toml").read()
    unstable = tmp_path / "unstable.toml"
    unstable.write_text(text + "\n[machine]\nmass_scale = 0.1\n")
    assert main(["simulate", str(unstable)]) == 0
    err = capsys.readouterr().err
    assert err.count("the [machine] loop is unstable") == 1 and "|z| = 1.12" in err
    stable = tmp_path / "stable.toml"
    stable.write_text(text + "\n[machine]\nmass_scale = 0.9\n")
    assert main(["simulate", str(stable)]) == 0
    assert "unstable" not in capsys.readouterr().err


def test_too_short_a_rest_for_tuning_is_blamed_on_the_axis_files_key(tmp_path, capsys):
    path = tmp_path / "pre1.toml"
    path.write_text(open("examples/xy_table.toml").read().replace("pre_samples = 200 ", "pre_samples = 1 "))
    for cmd in (["tune", str(path), "--demo"], ["reproduce", str(path), "--quiet"]):
        assert main(cmd) == 2
        err = capsys.readouterr().err.strip().splitlines()
        assert len(err) == 1 and "setpoint.pre_samples = 1 is out of range for tuning: must be >= 16" in err[0], err


def test_reproduce_says_when_its_own_tuning_demonstration_is_refused(monkeypatch):
    import snapff.paper

    def refuse(*args, **kwargs):
        raise snapff.InputError("error: 9% of its energy during the move is not explained: not a trace of this move")

    monkeypatch.setattr(snapff.paper, "tuning_demo", refuse)
    with pytest.raises(snapff.InputError, match="the report's tuning demonstration .* cannot run on this axis: the "
                                                "tuner refused its own simulated trial"):
        snapff.paper.reproduce(progress=None)
