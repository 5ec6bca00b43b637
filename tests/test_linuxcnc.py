"""snapff as a LinuxCNC HAL component (linuxcnc/): built with LinuxCNC's own rules, loaded
by halrun (the uspace build, POSIX non-realtime here, as root with RTAPI_UID an unprivileged
uid), fed the Table I move and a random move by streamer, recorded by sampler; its outputs
equal snapff.SnapFeedforward.process to the 6 decimals halsampler prints. (Bit for bit:
linuxcnc/test_snapff_hal.c, a C test of the same function.)"""
import os
import shutil
import subprocess
from pathlib import Path

import numpy as np
import pytest

import snapff

ROOT = Path(__file__).resolve().parents[1]
TS = 0.25e-3
pytestmark = pytest.mark.skipif(
    shutil.which("halrun") is None or shutil.which("halcompile") is None,
    reason="LinuxCNC (linuxcnc-uspace, linuxcnc-uspace-dev) is not installed: scripts/ensure-system.sh installs it")


@pytest.fixture(scope="module")
def component():
    """make linuxcnc: snapff.so, installed where loadrt finds it."""
    if os.geteuid() != 0:
        pytest.skip("installing the HAL component needs root (make linuxcnc)")
    proc = subprocess.run(["make", "-s", "linuxcnc"], cwd=ROOT, capture_output=True, text=True, timeout=300)
    assert proc.returncode == 0, proc.stdout + proc.stderr
    return True


@pytest.fixture
def hal_dir():
    """A folder the HAL programs can write in: halrun runs them as the unprivileged RTAPI_UID,
    for which pytest's own tmp_path (under a root-only folder) is closed."""
    import tempfile

    d = Path(tempfile.mkdtemp(prefix="snapff-hal-"))
    d.chmod(0o777)
    yield d
    shutil.rmtree(d, ignore_errors=True)


def halrun(tmp_path, script):
    """Run a HAL script with halrun; returns its output (stdout and stderr)."""
    home = tmp_path / "home"
    home.mkdir(exist_ok=True)
    home.chmod(0o777)
    (tmp_path / "run.hal").write_text(script)
    env = dict(os.environ, RTAPI_UID=str(65534), HOME=str(home))
    proc = subprocess.run(["halrun", "-f", str(tmp_path / "run.hal")], cwd=tmp_path, env=env, capture_output=True,
                          text=True, timeout=120)
    return proc.stdout + proc.stderr


STREAM = """loadrt threads name1=servo period1={period}
loadrt snapff count=1
loadrt streamer depth={depth} cfg=fff
loadrt sampler depth={depth} cfg=fffbs
addf streamer.0 servo
addf snapff.0.update servo
addf sampler.0 servo
net acc streamer.0.pin.0 => snapff.0.acc-cmd
net pos streamer.0.pin.1 => snapff.0.pos-cmd
net idx streamer.0.pin.2 => sampler.0.pin.0
net ffo snapff.0.ff => sampler.0.pin.1
net posd snapff.0.pos-cmd-delayed => sampler.0.pin.2
net err snapff.0.error => sampler.0.pin.3
net stat snapff.0.status => sampler.0.pin.4
setp snapff.0.mass {mass!r}
setp snapff.0.snap-gain {delta!r}
loadusr -w halstreamer {data}
start
loadusr -w halsampler -n {n} {out}
stop
"""


def stream(tmp_path, profile, mass, delta, pre=20, post=200):
    s = profile.sample(pre=pre, post=post)
    data = tmp_path / "in.txt"
    data.write_text("".join("%.17g %.17g %d\n" % (a, p, k + 1)
                            for k, (a, p) in enumerate(zip(s.acceleration, s.position))))
    n = s.acceleration.size
    out = tmp_path / "out.txt"
    log = halrun(tmp_path, STREAM.format(period=int(round(profile.ts * 1e9)), depth=2 * n + 64, mass=mass,
                                         delta=delta, data=data, n=n + 50, out=out))
    rows = [l.split() for l in out.read_text().splitlines() if l.strip()]
    by_index = {}
    for r in rows:                 # each input sample once (the streamer holds the last one after)
        k = int(float(r[0]))
        if 1 <= k <= n and k not in by_index:
            by_index[k] = r
    assert sorted(by_index) == list(range(1, n + 1)), (log, len(rows))
    return s, [by_index[k] for k in range(1, n + 1)], log


@pytest.mark.parametrize("move", ["table1", "random"])
def test_component_equals_the_python_filter(component, hal_dir, move):
    tmp_path = hal_dir
    if move == "table1":
        prof, mass, delta = snapff.plan(0.08, 0.5, 10.0, 2000.0, 1e6, ts=TS), 10.0, -5.348065e-7
    else:
        rng = np.random.default_rng(7)
        prof = snapff.plan(float(rng.uniform(-0.2, 0.2)), float(rng.uniform(0.1, 1)), float(rng.uniform(2, 20)),
                           float(rng.uniform(500, 5000)), float(rng.uniform(1e5, 3e6)), ts=TS)
        mass, delta = float(rng.uniform(5, 50)), float(rng.uniform(-2e-6, 0))
    s, rows, log = stream(tmp_path, prof, mass, delta)
    force = snapff.SnapFeedforward(mass, delta, TS).process(s.acceleration)[0]
    delayed = np.r_[0.0, s.position[:-1]]          # the filter's lag: one period (difference source)
    assert [r[1] for r in rows] == ["%f" % f for f in force]
    assert [r[2] for r in rows] == ["%f" % p for p in delayed]
    assert {(r[3], r[4]) for r in rows} == {("0", "0")}      # no error, status SF_OK


def test_bad_gains_give_zero_and_a_message(component, hal_dir):
    tmp_path = hal_dir
    prof = snapff.plan(0.08, 0.5, 10.0, 2000.0, 1e6, ts=TS)
    s, rows, log = stream(tmp_path, prof, -1.0, -5.348065e-7)
    assert all(r[1] == "0.000000" for r in rows)               # 0 feedforward, never NaN
    assert all(float(r[3]) == 1 for r in rows)                 # error
    assert all(int(float(r[4])) != 0 for r in rows)            # the core's status
    assert [r[2] for r in rows] == ["%f" % p for p in s.position]    # the command passed on
    assert "gains refused by the core" in log, log


def test_simulated_loop_in_hal_equals_snapff_simulate(component, hal_dir):
    """examples/linuxcnc/simulated_loop.hal: LinuxCNC's pid (Pgain Kp, Dgain Kd, the rest 0,
    error-previous-target off), snapff_plant (the reference axis) and snapff on one thread. Its
    servo error is snapff.simulate's with the equivalent controller C(z) = Kp + Kd (1 - z^-1) / ts
    to halsampler's digits (6 decimals of a nm): peak 19.0 nm (the paper's PD with its low-pass
    gives 16.9 nm; LinuxCNC's pid has none)."""
    import runpy
    import warnings

    for name in ("simulated_loop.hal", "make_move.py"):
        shutil.copy(ROOT / "examples" / "linuxcnc" / name, hal_dir / name)
    cwd = os.getcwd()
    os.chdir(hal_dir)
    try:
        runpy.run_path(str(hal_dir / "make_move.py"))
    finally:
        os.chdir(cwd)
    log = halrun(hal_dir, (hal_dir / "simulated_loop.hal").read_text())
    hal = (hal_dir / "simulated_loop.hal").read_text()
    kp = float(next(l.split()[2] for l in hal.splitlines() if l.startswith("setp pid.x.Pgain")))
    kd = float(next(l.split()[2] for l in hal.splitlines() if l.startswith("setp pid.x.Dgain")))
    move = np.loadtxt(hal_dir / "move.txt")
    rows = {}
    for r in np.loadtxt(hal_dir / "loop.txt"):
        rows.setdefault(int(r[0]), r)
    n = move.shape[0]
    assert sorted(k for k in rows if 1 <= k <= n) == list(range(1, n + 1)), log
    got = np.array([rows[k][1] for k in range(1, n + 1)])
    ff = snapff.SnapFeedforward(10.0, -5.348065e-7, TS).process(move[:, 0])[0]
    ctrl = snapff.Controller(np.array([[kp + kd / TS, -kd / TS, 0.0, 1.0, 0.0, 0.0]]), TS)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", snapff.SnapffWarning)
        want = snapff.simulate(snapff.reference_axis().plant, ctrl, np.r_[0.0, move[:-1, 1]], ff).error * 1e9
    np.testing.assert_allclose(got, want, rtol=0, atol=2e-6)
    assert np.max(np.abs(got)) == pytest.approx(19.0, abs=0.05)
