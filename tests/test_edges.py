"""Bad input at the edges: every one a SnapffError that names the argument, a bounded
allocation, and whole-or-nothing output files (regression tests of what a hostile user found)."""
import warnings

import numpy as np
import pytest

import snapff
from conftest import TS, reference_axis
from snapff.cli import main

AXIS_FILE = "examples/xy_table.toml"


@pytest.mark.parametrize("distance", ["0.08", None, np.array([0.08]), 0.08 + 0j, True])
def test_plan_refuses_what_is_not_a_real_number(distance):
    with pytest.raises(snapff.InputError, match="distance = .* (not a real number|complex)"):
        snapff.plan(distance, 0.5, 10.0, 2000.0, ts=TS)


def test_wrong_types_are_input_errors_naming_the_argument():
    axis = reference_axis()
    with pytest.raises(snapff.InputError, match="modes = None"):
        snapff.ModalPlant(10, None)
    with pytest.raises(snapff.InputError, match="freq_hz = .* complex"):
        snapff.Mode(600 + 1j, 0.02)
    with pytest.raises(snapff.InputError, match="profile = None is not a snapff.Profile"):
        snapff.feedforward_signals(None, axis)
    ctrl = snapff.pd_lowpass(axis, 80.0, TS)
    with pytest.raises(snapff.InputError, match="seed = 'x'"):
        snapff.simulate(axis, ctrl, np.zeros(10), noise_std=1e-9, seed="x")
    with pytest.raises(snapff.InputError, match="reference has complex values"):
        snapff.simulate(axis, ctrl, np.zeros(10) + 1j)
    with pytest.raises(snapff.InputError, match="reference = 'abc'"):
        snapff.simulate(axis, ctrl, "abc")


def test_messages_show_numbers_plainly():
    with pytest.raises(snapff.InputError) as exc:
        snapff.Mode(np.float64("nan"), 0.02)
    assert "np.float64" not in str(exc.value) and "freq_hz = nan" in str(exc.value)


def test_allocations_are_checked_before_they_are_made():
    prof = snapff.plan(0.08, 0.5, 10.0, 2000.0, 1e6, ts=TS)
    with pytest.raises(snapff.MemoryLimitError, match="need .* GiB, more than the memory limit"):
        prof.sample(post=10 ** 9)
    with pytest.raises(snapff.MemoryLimitError, match="n_fft = 1099511627776"):
        prof.spectrum(n_fft=2 ** 40)
    old = snapff.set_memory_limit("1M")
    try:
        with pytest.raises(snapff.MemoryLimitError, match="memory limit of 1 MiB"):
            snapff.feedforward_signals(prof, reference_axis(), "snap", post=100_000)
    finally:
        snapff.set_memory_limit(old)


def test_pd_lowpass_blames_what_the_user_gave():
    axis = reference_axis()
    with pytest.raises(snapff.InputError, match=r"the default low-pass, 5 x crossover_hz = 9500 Hz"):
        snapff.pd_lowpass(axis, 1900, TS)
    with pytest.warns(snapff.SnapffWarning, match="above the Nyquist"), \
            pytest.raises(snapff.InputError, match=r"crossover_hz = 80 is not below the Nyquist .*\(ts = 1000 s\)"):
        snapff.pd_lowpass(axis, 80, 1000.0)


def _axis_file(tmp_path, old, new, bom=False):
    text = open(AXIS_FILE, encoding="utf-8").read()
    assert old in text
    path = tmp_path / "axis.toml"
    path.write_bytes((b"\xef\xbb\xbf" if bom else b"") + text.replace(old, new).encode())
    return str(path)


@pytest.mark.parametrize("old, new, needle", [
    ("ts = 0.00025", "ts = 1e-9", "samples x 40 arrays need"),
    ("ts = 0.00025", "ts = 1000", "feedback.crossover_hz = 80 is not below the Nyquist"),
    ("post_samples = 2000", "post_samples = 200000000", "need .* GiB"),
    ("pre_samples = 200", "pre_samples = 1e11", "need .* GiB"),
    ("distance = 0.08", "distance = 1e6", "need .* GiB"),
    ("delay = 0", "delay = 1000000", "simulation.delay = 1000000 is out of range"),
    ("distance = 0.08", "distance = 0", "setpoint.distance = 0"),
])
def test_cli_refuses_absurd_axis_files_in_one_line(tmp_path, capsys, old, new, needle):
    assert main(["simulate", _axis_file(tmp_path, old, new)]) == 2
    err = [line for line in capsys.readouterr().err.strip().splitlines() if not line.startswith("snapff: note:")]
    assert len(err) == 1 and err[0].startswith("snapff: error:")
    assert __import__("re").search(needle, err[0]), err[0]


def test_axis_file_with_a_bom_loads(tmp_path):
    assert snapff.load_axis(_axis_file(tmp_path, "name =", "name =", bom=True)).plant.mass == 10.0


def test_cli_writes_all_outputs_or_none(tmp_path, capsys):
    csv = tmp_path / "a.csv"
    assert main(["simulate", AXIS_FILE, "--csv", str(csv), "--plot", str(tmp_path / "a.xyz")]) == 2
    assert "unknown plot format 'xyz'" in capsys.readouterr().err
    assert not csv.exists() and list(tmp_path.iterdir()) == []
    assert main(["simulate", AXIS_FILE, "--csv", str(tmp_path)]) == 2
    assert "it is a folder" in capsys.readouterr().err
    assert main(["plan", "--distance", "0.08", "--v-max", "0.5", "--a-max", "10", "--ts", "0.00025",
                 "--csv", str(tmp_path / "no" / "p.csv")]) == 2
    assert "does not exist" in capsys.readouterr().err


def test_cli_without_arguments_prints_usage(capsys):
    assert main([]) == 2
    assert capsys.readouterr().err.startswith("usage: snapff")


def test_suspicious_modes_are_warned_about():
    with pytest.warns(snapff.SnapffWarning, match="below 1 Hz"):
        snapff.ModalPlant(10.0, [snapff.Mode(1e-3, 0.02)])
    low = snapff.ModalPlant(10.0, [snapff.Mode(50.0, 0.02)])
    with pytest.warns(snapff.SnapffWarning, match="at or below the crossover 80 Hz"):
        snapff.pd_lowpass(low, 80.0, TS)
    with pytest.warns(snapff.SnapffWarning, match="above the Nyquist frequency 2000 Hz"):
        snapff.ModalPlant(10.0, [snapff.Mode(3000.0, 0.02)]).discretize(TS)


def test_cli_prints_warnings_as_one_note_line(capsys):
    assert main(["simulate", AXIS_FILE]) == 0
    err = capsys.readouterr().err.strip().splitlines()
    assert err == ["snapff: note: mode(s) at 2500 Hz lie above the Nyquist frequency 2000 Hz of ts = 0.00025 s: "
                   "the discretisation is exact, but a controller or a measurement at this rate cannot see them"]


def test_frf_reader_and_fit_edges(tmp_path):
    binary = tmp_path / "b.csv"
    binary.write_bytes(bytes(range(256)))
    with pytest.raises(snapff.InputError, match="not a text"):
        snapff.read_frf(binary)
    semi = tmp_path / "s.csv"
    semi.write_text("freq [Hz];real [m/N];imag [m/N]\n" + "".join(f"{i};1;0\n" for i in range(1, 10)))
    with pytest.raises(snapff.InputError, match="semicolon-separated; use commas"):
        snapff.read_frf(semi)
    bundled = "examples/xy_table_frf.csv"
    bom = tmp_path / "bom.csv"
    bom.write_bytes(b"\xef\xbb\xbf" + open(bundled, "rb").read())
    assert snapff.read_frf(bom).freq_hz.size == snapff.read_frf(bundled).freq_hz.size
    fit = snapff.fit_frf(bundled)                       # a path is read
    assert fit.mass == pytest.approx(10.0, rel=1e-3)
    with pytest.raises(snapff.InputError, match="band = 5 must be"):
        snapff.fit_frf(bundled, band=5)
    with pytest.raises(snapff.InputError, match="max_modes = -1 is out of range"):
        snapff.fit_frf(bundled, max_modes=-1)
    assert main(["frf-fit", str(binary)]) == 2


@pytest.mark.parametrize("method", ["modal", "lowfreq"])
def test_frf_fit_refuses_a_plant_without_rigid_body(method):
    f = np.geomspace(1, 1000, 200)
    s = 2j * np.pi * f
    frf = snapff.FRF(f, 1 / (10 * s * s + 20 * s + 1e5))     # a suspended mass: no double integrator
    with pytest.raises(snapff.SnapffError, match="does not look like a rigid body"):
        snapff.fit_frf(frf, method=method)


def test_plan_axes_refuses_an_axis_too_small_to_scale():
    """A distance so small beside the others that its scaled profile would be subnormal: a
    clear error naming it, no warning; an axis of 0 rests."""
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        with pytest.raises(snapff.InputError, match=r"distances\[1\] = 1e-320 m"):
            snapff.plan_axes([1.0, 1e-320], 0.5, 10.0, 2000.0, ts=2.5e-4)
        axes = snapff.plan_axes([1.0, 0.0], 0.5, 10.0, 2000.0, ts=2.5e-4)
    assert axes[1].final_position == 0.0 and axes[1].total_samples == axes[0].total_samples


def test_a_plant_whose_derived_coefficients_overflow_is_an_input_error():
    """The core refuses c A or c b that overflow (SF_E_NUMERIC); Python says so first."""
    blocks = np.array([[1.0, 2.5e-4, 0.0, 1.0, -1e300, -1e300, 1e10, 0.0]])
    with pytest.raises(snapff.InputError, match="c A or c b overflows"):
        snapff.DiscretePlant(blocks, 2.5e-4)


def test_frf_header_errors_name_the_header_line(tmp_path):
    """After comment lines the header is not line 1: the message names its real line."""
    path = tmp_path / "frf.csv"
    path.write_text("# measured 2026-12-15\n# axis x\nfreq [Hz],real [m/N],bogus [m/N]\n1,2,3\n")
    with pytest.raises(snapff.InputError, match=r"line 3: unknown column 'bogus \[m/N\]'"):
        snapff.read_frf(path)


def test_write_frf_is_whole_or_nothing(tmp_path, monkeypatch):
    frf = snapff.read_frf("examples/xy_table_frf.csv")
    target = tmp_path / "frf.csv"
    target.write_text("the old file\n")

    def full_disk(f, *args, **kwargs):
        f.write("freq [Hz],real")
        raise OSError(28, "No space left on device")

    monkeypatch.setattr(np, "savetxt", full_disk)
    with pytest.raises(snapff.InputError, match="cannot write: No space left on device"):
        snapff.write_frf(target, frf)
    assert target.read_text() == "the old file\n" and sorted(p.name for p in tmp_path.iterdir()) == ["frf.csv"]
