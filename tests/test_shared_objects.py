"""Objects shared between threads and processes: a SnapFeedforward refuses a second thread
while one runs it (never interleaves their samples); the objects a user keeps pickle."""
import copy
import pickle
import threading

import numpy as np
import pytest

import snapff

TS = 0.25e-3


def _acc(n=2_000_000):
    return np.sin(np.arange(n) * 1e-3)


def test_a_filter_running_in_one_thread_refuses_another():
    ff = snapff.SnapFeedforward(10.0, -5e-7, TS)
    acc = _acc()
    refused = {"worker": 0, "main": 0}
    started = threading.Event()

    def run():
        started.set()
        for _ in range(20):
            try:
                ff.process(acc)
            except snapff.InputError as exc:      # the main thread's step got in first
                assert "running in another thread" in str(exc)
                refused["worker"] += 1

    worker = threading.Thread(target=run)
    worker.start()
    started.wait()
    while worker.is_alive():
        try:
            ff.step(1.0)
        except snapff.InputError as exc:
            assert "running in another thread" in str(exc)
            refused["main"] += 1
    worker.join()
    assert refused["main"] > 0, refused


def test_one_filter_per_thread_gives_each_the_single_thread_result():
    acc = _acc(200_000)
    want = snapff.SnapFeedforward(10.0, -5e-7, TS).process(acc)[0]
    got = [None] * 8

    def run(i):
        got[i] = snapff.SnapFeedforward(10.0, -5e-7, TS).process(acc)[0]

    threads = [threading.Thread(target=run, args=(i,)) for i in range(8)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    assert all(np.array_equal(g, want) for g in got)


def test_a_filter_used_by_threads_in_turn_is_one_filter():
    acc = _acc(100_000)
    whole = snapff.SnapFeedforward(10.0, -5e-7, TS).process(acc)[0]
    ff = snapff.SnapFeedforward(10.0, -5e-7, TS)
    parts = []
    for chunk in np.array_split(acc, 4):              # one thread after the other
        t = threading.Thread(target=lambda c=chunk: parts.append(ff.process(c)[0]))
        t.start()
        t.join()
    assert np.array_equal(np.concatenate(parts), whole)


def test_a_filter_pickles_with_its_state_mid_move():
    acc = _acc(10_000)
    ff = snapff.SnapFeedforward(10.0, -5e-7, TS, measurement_delay=2)
    ff.process(acc[:5000])
    for clone in (pickle.loads(pickle.dumps(ff)), copy.deepcopy(ff)):
        assert np.array_equal(clone.process(acc[5000:])[0], copy.deepcopy(ff).process(acc[5000:])[0])
    rest = ff.process(acc[5000:])[0]
    assert np.array_equal(rest, snapff.SnapFeedforward(10.0, -5e-7, TS, measurement_delay=2).process(acc)[0][5000:])


def test_profiles_tuners_and_runs_pickle():
    cfg = snapff.load_axis("examples/xy_table.toml")
    prof = cfg.setpoint.profile(cfg.ts)
    back = pickle.loads(pickle.dumps(prof))
    assert type(back) is snapff.Profile and back.as_dict() == prof.as_dict()
    assert np.array_equal(back.sample().acceleration, prof.sample().acceleration)
    tuner = snapff.Tuner(cfg.plant, cfg.controller(), prof)
    e = snapff.simulate(cfg.plant, cfg.controller(), tuner.feedforward().reference,
                        tuner.feedforward().force).measured_error
    tuner.update(e)
    again = pickle.loads(pickle.dumps(tuner))
    assert again.mass == tuner.mass and len(again.history) == 1
    run = pickle.loads(pickle.dumps(cfg.run()))
    assert np.array_equal(run.result.error, cfg.run().result.error)
    with pytest.raises(snapff.InputError, match="cannot unpickle the Profile"):
        snapff.setpoint._restore_profile(snapff.Profile, b"short")
