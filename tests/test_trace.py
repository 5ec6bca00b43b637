"""Trace files of one measured move: round trips from a real simulation, units, every refusal
(naming the line and the column), and atomic writing."""
import dataclasses
import os
import stat
from decimal import Decimal
from pathlib import Path

import numpy as np
import pytest
from hypothesis import HealthCheck, assume, given, settings
from hypothesis import strategies as st

import snapff
import snapff.trace
from snapff import InputError, Trace, read_trace, write_trace

ROOT = Path(__file__).resolve().parents[1]
FIELDS = ("time", "reference", "error", "force", "feedforward")


@pytest.fixture(scope="module")
def noisy_run():
    """The reference axis with acceleration feedforward, with sensor noise and an encoder quantum:
    the measured error is not the true one."""
    cfg = snapff.load_axis(ROOT / "examples" / "xy_table.toml")
    sim = dataclasses.replace(cfg.simulation, noise_std=2e-9, seed=7, quantization=1e-9)
    return dataclasses.replace(cfg, simulation=sim).run("acceleration")


@pytest.fixture(scope="module")
def trace(noisy_run):
    return Trace.from_simulation(noisy_run.result)


def bits(a):
    return np.ascontiguousarray(a).view(np.int64)


def assert_same(a: Trace, b: Trace):
    for k in FIELDS:
        x, y = getattr(a, k), getattr(b, k)
        assert (x is None) == (y is None), k
        if x is not None:
            assert x.shape == y.shape and np.array_equal(bits(x), bits(y)), k
    assert a.ts == b.ts


def si_rows(n=16, ts=0.25e-3):
    """A small valid trace, SI, as text lines (the header first)."""
    k = np.arange(n)
    rows = ["time [s],reference [m],error [m]"]
    rows += [f"{float(t)!r},{1e-3 * float(i)!r},{1e-9 * float(np.sin(i))!r}" for i, t in zip(k, k * ts)]
    return rows


def write(tmp_path, lines, name="t.csv"):
    p = tmp_path / name
    p.write_text("\n".join(lines) + "\n", encoding="utf-8")
    return p


# ---- from a simulation, and back from its file -----------------------------------------------

def test_from_simulation_records_what_a_scope_sees(noisy_run, trace):
    res = noisy_run.result
    assert not np.array_equal(res.measured_error, res.error)          # noise and quantum
    assert np.array_equal(trace.error, res.measured_error)            # the MEASURED error
    assert np.array_equal(trace.reference, res.reference)
    assert np.array_equal(trace.force, res.control)
    assert np.array_equal(trace.feedforward, res.feedforward)
    assert np.array_equal(trace.time, res.time)
    assert trace.ts == pytest.approx(res.ts, rel=1e-14)
    assert trace.ts == float(np.median(np.diff(trace.time)))
    assert len(trace) == res.reference.size and trace.path == ""
    assert not trace.error.flags.writeable                            # a frozen trace stays valid
    assert not np.shares_memory(trace.error, res.measured_error)


def test_round_trip_is_exact(tmp_path, noisy_run, trace):
    p = tmp_path / "move.csv"
    write_trace(p, trace)
    lines = p.read_text(encoding="utf-8").splitlines()
    assert lines[0] == "# snapff trace: one move, SI units"
    assert lines[1] == "time [s],reference [m],error [m],force [N],feedforward [N]"
    assert len(lines) == 2 + len(trace)
    back = read_trace(p)
    assert_same(trace, back)
    assert back.path == str(p)
    # and once more: the file read back writes the same bytes
    q = tmp_path / "again.csv"
    write_trace(q, back)
    assert q.read_bytes() == p.read_bytes()


def test_round_trip_of_awkward_values(tmp_path):
    rng = np.random.default_rng(3)
    n = 40
    t = 1234.5 + np.arange(n) * 1e-4                    # not from 0, not a round step
    err = rng.standard_normal(n) * 10.0 ** rng.integers(-320, 300, n)   # subnormal to huge
    err[:4] = [0.0, -0.0, 5e-324, -1.7976931348623157e308]
    ref = np.cumsum(rng.standard_normal(n))
    tr = Trace(t, ref, err)
    write_trace(tmp_path / "a.csv", tr)
    back = read_trace(tmp_path / "a.csv")
    assert_same(tr, back)
    assert back.force is None and back.feedforward is None
    assert (tmp_path / "a.csv").read_text().splitlines()[1] == "time [s],reference [m],error [m]"
    assert np.signbit(back.error[1])


finite = st.floats(allow_nan=False, allow_infinity=False)


@settings(max_examples=100, deadline=None, derandomize=True,
          suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(n=st.integers(8, 40), t0=finite, ts=st.floats(1e-300, 1e300), data=st.data(),
       optional=st.sampled_from([(False, False), (True, False), (False, True), (True, True)]))
def test_round_trip_of_any_values(tmp_path, n, t0, ts, data, optional):
    t = t0 + np.arange(n) * ts
    columns = [data.draw(st.lists(finite, min_size=n, max_size=n)) for _ in range(4)]
    try:
        tr = Trace(t, columns[0], columns[1], columns[2] if optional[0] else None,
                   columns[3] if optional[1] else None)
    except InputError:                      # t0 + k ts not uniform to 1e-6 (t0 far larger than ts)
        assume(False)
    write_trace(tmp_path / "h.csv", tr)
    assert_same(tr, read_trace(tmp_path / "h.csv"))


def test_optional_columns_one_without_the_other(tmp_path, trace):
    only_ff = dataclasses.replace(trace, force=None)
    write_trace(tmp_path / "ff.csv", only_ff)
    back = read_trace(tmp_path / "ff.csv")
    assert back.force is None
    assert_same(only_ff, back)
    assert (tmp_path / "ff.csv").read_text().splitlines()[1] == "time [s],reference [m],error [m],feedforward [N]"


def test_from_simulation_feedforward_argument(noisy_run):
    res = noisy_run.result
    other = np.linspace(0.0, 1.0, res.reference.size)
    assert np.array_equal(Trace.from_simulation(res, feedforward=other).feedforward, other)
    with pytest.raises(InputError, match=r"feedforward has 3 samples; expected 3069"):
        Trace.from_simulation(res, feedforward=[1.0, 2.0, 3.0])


def test_from_simulation_needs_the_measured_error_and_the_control(axis, controller):
    r = np.linspace(0, 1e-3, 100)
    for missing in ("measured_error", "control"):
        signals = [s for s in ("error", "measured_error", "control") if s != missing]
        res = snapff.simulate(axis, controller, r, signals=signals)
        with pytest.raises(InputError, match=f"result has no {missing}: it was not simulated"):
            Trace.from_simulation(res)
    batch = snapff.simulate_batch(axis, controller, np.stack([r, r]))
    with pytest.raises(InputError, match="batch of 2 runs"):
        Trace.from_simulation(batch)
    with pytest.raises(InputError, match="not a snapff.SimulationResult"):
        Trace.from_simulation({"reference": r})


# ---- units ------------------------------------------------------------------------------------

def scaled(text: str, power: int) -> str:
    """The decimal number ``text`` times 10**power, exactly (as a scope writes it in ms or nm)."""
    return str(Decimal(text).scaleb(power))


def test_units_ms_nm_um_mm_give_the_si_arrays(tmp_path, trace):
    si = tmp_path / "si.csv"
    write_trace(si, trace)
    lines = si.read_text().splitlines()
    for t_unit, t_pow, x_unit, x_pow in (("ms", 3, "nm", 9), ("us", 6, "um", 6), ("s", 0, "mm", 3)):
        out = ["# exported by a scope", f"  Time [ {t_unit.upper()} ] ,REFERENCE[{x_unit}],error  [{x_unit}]  ,"
               "force [n],Feedforward [N]"]
        for ln in lines[2:]:
            v = ln.split(",")
            out.append(",".join([scaled(v[0], t_pow), scaled(v[1], x_pow), scaled(v[2], x_pow), v[3], v[4]]))
        back = read_trace(write(tmp_path, out, f"{t_unit}_{x_unit}.csv"))
        for k in FIELDS:
            a, b = getattr(back, k), getattr(trace, k)
            assert np.all(np.abs(a - b) <= 1e-15 * np.abs(b)), (t_unit, x_unit, k)
        assert back.ts == pytest.approx(trace.ts, rel=1e-15)


def test_micro_sign_columns_in_any_order_bom_and_comments(tmp_path):
    rows = ["\ufeff# a BOM, then a comment", "", "error [µm], time [μs],reference [m]"]
    for k in range(10):
        rows += [f"{k * 0.5},{k * 250},{k * 1e-3}"] + (["# a comment between samples", "   "] if k == 4 else [])
    tr = read_trace(write(tmp_path, rows))
    assert np.allclose(tr.time, np.arange(10) * 250e-6, rtol=1e-15, atol=0)
    assert np.allclose(tr.error, np.arange(10) * 0.5e-6, rtol=1e-15, atol=0)
    assert tr.ts == pytest.approx(250e-6, rel=1e-15)


# ---- refusals: each names the file, the line and the column -----------------------------------

def with_row(rows, index, row):
    """The rows with data row ``index`` (0-based) replaced; its file line is index + 2."""
    out = list(rows)
    out[1 + index] = row
    return out


ROWS = si_rows()


@pytest.mark.parametrize("lines, needle", [
    (with_row(ROWS, 5, "0.00125,0.005,nan"), r"line 7: error = nan is not finite"),
    (with_row(ROWS, 5, "0.00125,inf,0"), r"line 7: reference = inf is not finite"),
    (with_row(ROWS, 9, "0.00225,0.009,-1e400"), r"line 11: error = -1e400 is not finite"),
    (with_row(ROWS, 3, "0.00075,abc,0"), r"line 5: reference = 'abc' is not a number"),
    (with_row(ROWS, 3, "0.00075,,0"), r"line 5: reference = '' is not a number"),
    (with_row(ROWS, 3, "0.00075,1,0,7"), r"line 5: 4 values, expected 3 \(time \[s\], reference \[m\], error \[m\]\)"),
    (with_row(ROWS, 3, "0.00075,1"), r"line 5: 2 values, expected 3"),
    (with_row(ROWS, 6, "0.00125,0,0"), r"line 8: time = 0.00125 s does not increase: must be > 0.00125 s \(line 7\)"),
    # a missing sample: a gap
    (ROWS[:8] + ROWS[9:], r"line 9: time step 0.5 ms, the trace's sample time is 0.25 ms \(a gap or jitter"),
    # one sample 2e-6 late (the step 1.4e-5 too long, the next as much too short)
    (with_row(ROWS, 7, f"{7 * 0.25e-3 * (1 + 2e-6)!r},0,0"),
     r"line 9: time step 0.2500035 ms, the trace's sample time is 0.25 ms \(a gap or jitter: every step "
     r"must be within 1e-06 of it"),
    (["time [s],reference [m],error [furlong]"] + ROWS[1:],
     r"line 1: column 'error \[furlong\]': unknown unit \[furlong\] for error "
     r"\(allowed: \[m\], \[mm\], \[um\], \[nm\]\)"),
    (["time [min],reference [m],error [m]"] + ROWS[1:], r"line 1: column 'time \[min\]': unknown unit \[min\] "
                                                        r"for time \(allowed: \[s\], \[ms\], \[us\]\)"),
    (["time [s],reference [m],error [m],force [kN]"] + [r + ",0" for r in ROWS[1:]],
     r"unknown unit \[kN\] for force \(allowed: \[N\]\)"),
    (["time [s],reference,error [m]"] + ROWS[1:], r"line 1: column 'reference' needs its unit in brackets, "
                                                  r"one of \[m\], \[mm\], \[um\], \[nm\]"),
    (["time [s],reference [m] x,error [m]"] + ROWS[1:], r"column 'reference \[m\] x': the unit must be one of"),
    (["time [s],reference [m],position [m]"] + ROWS[1:],
     r"line 1: unknown column 'position \[m\]' \(allowed: time \[s\|ms\|us\], reference \[m\|mm\|um\|nm\], "
     r"error \[m\|mm\|um\|nm\], force \[N\], feedforward \[N\]\)"),
    (["time [s],reference [m]"] + [r.rsplit(",", 1)[0] for r in ROWS[1:]],
     r"line 1: no column error; a trace needs time, reference and error \(allowed: time \[s\|ms\|us\]"),
    (["reference [m]"] + [r.split(",")[1] for r in ROWS[1:]], r"line 1: no column time and no column error"),
    (["time [s],reference [m],error [m],Error [nm]"] + [r + ",0" for r in ROWS[1:]],
     r"line 1: column error appears twice \(as 'error \[m\]' and 'Error \[nm\]'\)"),
    (ROWS[1:], r"line 1: unknown column '0.0' .*the first line that is not a comment must be the header"),
    (["# only a comment", ROWS[0]] + ROWS[1:8], r"7 samples \(data lines\); at least 8 are needed"),
    (["# only a comment", ""], r"empty file: no header line \(time \[s\],reference \[m\],error \[m\]\)"),
    ([r.replace(",", ";") for r in ROWS], r"line 1: the columns are semicolon-separated; use commas "
                                          r"\(time \[s\],reference \[m\],error \[m\]\)"),
    ([r.replace(",", "\t") for r in ROWS], r"line 1: the columns are tab-separated; use commas"),
])
def test_bad_trace_files(tmp_path, lines, needle):
    p = write(tmp_path, lines)
    with pytest.raises(InputError, match=needle) as info:
        read_trace(p)
    assert str(info.value).startswith(f"{p}: ")


def test_line_numbers_count_comments_blank_lines_and_any_line_end(tmp_path):
    rows = list(ROWS)
    rows[6] = "0.00125,0.005,NaN"
    text = "# scope export\r\n\r\n" + "\r\n".join(rows[:4]) + "\r\n# marker\r\n" + "\r".join(rows[4:])
    p = tmp_path / "t.csv"
    p.write_bytes(text.encode())
    # header on line 3, data rows 0..2 on lines 4..6, the marker on 7, data row 3 on 8 ... row 5 on 10
    with pytest.raises(InputError, match=r"line 10: error = NaN is not finite"):
        read_trace(p)
    # a form feed or a line separator ends no line (str.splitlines would count one more)
    rows = list(ROWS)
    rows[2] += "\x0c"
    rows[3] += "\u2028"
    rows[6] = "0.00125,0.005,NaN"
    p.write_bytes(("\n".join(rows) + "\n").encode())
    with pytest.raises(InputError, match=r"line 7: error = NaN is not finite"):
        read_trace(p)


def test_header_after_comments_is_named_by_its_line(tmp_path):
    p = write(tmp_path, ["# exported", "# by a scope", "time [s],ref [m],error [m]"] + ROWS[1:])
    with pytest.raises(InputError, match=r"line 3: unknown column 'ref \[m\]'"):
        read_trace(p)


def test_not_utf8_names_the_line(tmp_path):
    p = tmp_path / "t.csv"
    data = ("\n".join(ROWS) + "\n").encode()
    at = data.index(b"\n0.0015,") + 5                # inside data row 6, line 8
    p.write_bytes(data[:at] + b"\xb5" + data[at:])   # a Latin-1 micro sign
    with pytest.raises(InputError, match=rf"{p}: line 8: not a text \(UTF-8\) file: byte {at} \(0xb5\)"):
        read_trace(p)


def test_cannot_read(tmp_path):
    with pytest.raises(InputError, match="cannot read"):
        read_trace(tmp_path / "missing.csv")
    with pytest.raises(InputError, match="cannot read"):
        read_trace(tmp_path)
    with pytest.raises(InputError, match="not a file name"):
        read_trace("a\0b.csv")
    with pytest.raises(InputError, match="not a file name"):
        read_trace(42)


def test_repeated_times_are_refused_on_their_line(tmp_path):
    p = write(tmp_path, ["time [us],reference [m],error [m]"] + [f"{k // 2},0,0" for k in range(20)])
    with pytest.raises(InputError, match=r"line 3: time = 0 us does not increase: must be > 0 us \(line 2\)"):
        read_trace(p)


# ---- a Trace built in Python is checked as strictly -----------------------------------------

def good(n=16, ts=1e-3):
    t = np.arange(n) * ts
    return t, np.sin(t), 1e-9 * np.cos(t)


@pytest.mark.parametrize("change, needle", [
    (dict(reference=np.zeros(15)), r"reference has 15 samples; expected 16 \(the length of time\)"),
    (dict(error=np.zeros((16, 1))), r"error must be 1-D \(samples\), got shape \(16, 1\)"),
    (dict(force=np.r_[np.zeros(5), np.nan, np.zeros(10)]), r"force\[5\] = nan is not finite \[N\]"),
    (dict(feedforward="0"), r"feedforward = '0' is not an array of numbers \[N\]"),
    (dict(error=None), r"error = None; a trace needs time, reference and error"),
    (dict(time=np.arange(7.0), reference=np.zeros(7), error=np.zeros(7)), r"7 samples; at least 8"),
    (dict(time=np.r_[np.arange(8.0), 9.0, 10.0] * 1e-3, reference=np.zeros(10), error=np.zeros(10)),
     r"time\[8\]: time step 2 ms, the trace's sample time is 1 ms \(a gap or jitter"),
    (dict(time=np.r_[0.0, 1, 2, 2, 3, 4, 5, 6, 7], reference=np.zeros(9), error=np.zeros(9)),
     r"time\[3\] = 2.0 s does not increase: must be > time\[2\] = 2.0 s"),
    (dict(time=np.r_[-1e308, np.linspace(1e308, 1.7e308, 7)], reference=np.zeros(8), error=np.zeros(8)),
     r"time\[1\]: time step inf s"),
    (dict(path=None), r"path = None is not a str"),
])
def test_bad_traces_in_python(change, needle):
    t, r, e = good()
    kw = dict(time=t, reference=r, error=e)
    kw.update(change)
    with pytest.raises(InputError, match=needle):
        Trace(**kw)


def test_trace_in_python_is_its_own_copy():
    t, r, e = good()
    tr = Trace(t.tolist(), r, e, force=np.zeros(16))
    assert tr.time.dtype == np.float64 and tr.ts == pytest.approx(1e-3, rel=1e-12)
    r[:] = 99.0                                      # the caller's array changes; the trace does not
    assert tr.reference[1] == np.sin(1e-3)
    with pytest.raises(ValueError):
        tr.error[0] = 1.0
    with pytest.raises(dataclasses.FrozenInstanceError):
        tr.ts = 2.0
    with pytest.raises(TypeError):
        Trace(t, r, e, ts=1e-3)                      # ts is the median step, never given
    # replace re-checks, and computes ts again
    assert dataclasses.replace(tr, time=t * 2).ts == pytest.approx(2e-3, rel=1e-12)
    with pytest.raises(InputError, match="error has 3 samples"):
        dataclasses.replace(tr, error=[1.0, 2.0, 3.0])


# ---- writing: whole or not at all ----------------------------------------------------------------

def small_trace():
    return Trace(*good())


def leftovers(folder):
    return sorted(x.name for x in folder.iterdir())


def test_a_failing_write_leaves_no_file_and_no_temporary(tmp_path, monkeypatch):
    def full_disk(f, data, **kw):
        f.write("0,0,0\n1e-3,0,0\n")                # some of it is written, then the disk is full
        raise OSError(28, "No space left on device")

    monkeypatch.setattr(snapff.trace.np, "savetxt", full_disk)
    with pytest.raises(InputError, match=r"t.csv: cannot write: No space left on device"):
        write_trace(tmp_path / "t.csv", small_trace())
    assert leftovers(tmp_path) == []


def test_a_failing_write_leaves_the_old_file(tmp_path, monkeypatch):
    p = tmp_path / "t.csv"
    write_trace(p, small_trace())
    before = p.read_bytes()

    def interrupted(f, data, **kw):
        f.write("0,0,0\n")
        raise KeyboardInterrupt

    monkeypatch.setattr(snapff.trace.np, "savetxt", interrupted)
    with pytest.raises(KeyboardInterrupt):
        write_trace(p, small_trace())
    assert p.read_bytes() == before
    assert leftovers(tmp_path) == ["t.csv"]


def test_cannot_write(tmp_path):
    with pytest.raises(InputError, match=r"cannot write: folder .*no does not exist"):
        write_trace(tmp_path / "no" / "t.csv", small_trace())
    with pytest.raises(InputError, match=r"cannot write: it is a folder"):
        write_trace(tmp_path, small_trace())
    with pytest.raises(InputError, match=r"trace = .* is not a snapff.Trace"):
        write_trace(tmp_path / "t.csv", good())
    with pytest.raises(InputError, match="not a file name"):
        write_trace(3.5, small_trace())
    assert leftovers(tmp_path) == []


def test_permissions_and_links(tmp_path):
    umask = os.umask(0o022)
    try:
        p = tmp_path / "new.csv"
        write_trace(p, small_trace())
        assert stat.S_IMODE(p.stat().st_mode) == 0o644        # not the 0600 of a temporary file
        p.chmod(0o600)
        write_trace(p, small_trace())
        assert stat.S_IMODE(p.stat().st_mode) == 0o600        # an existing file keeps its mode
    finally:
        os.umask(umask)
    link = tmp_path / "link.csv"
    link.symlink_to("new.csv")
    write_trace(link, dataclasses.replace(small_trace(), force=np.ones(16)))
    assert link.is_symlink() and read_trace(link).force is not None
    assert read_trace(tmp_path / "new.csv").force is not None
    assert leftovers(tmp_path) == ["link.csv", "new.csv"]


# -- the compiled fast path (bindings/table.cpp) --------------------------------------

from unittest import mock  # noqa: E402

import snapff.trace  # noqa: E402


@pytest.mark.parametrize("token", ["+1e-9", "+-1e-9", "1.", ".5e-9", "-.5e-9", "1E+05", "1.e-9", "inf", "nan",
                                   "-inf", "1e400", "1e-400", "4.9e-324", "0x10", " 2e-9 ", "\t2e-9\t", "1_0",
                                   "\uff11", "1e", "1e+", ".", "-", "+", "", "1,5", "1 2", "--1", "0e0", "-0"])
def test_the_fast_reader_reads_what_float_reads(tmp_path, token):
    lines = ["time [s],reference [m],error [m]"] + [f"{k * 1e-3!r},0,{1e-9 * k!r}" for k in range(20)]
    lines[5] = f"0.004,0,{token}"
    path = tmp_path / "t.csv"
    path.write_text("\n".join(lines) + "\n", encoding="utf-8")

    def outcome():
        try:
            tr = snapff.read_trace(path)
        except snapff.SnapffError as exc:
            return str(exc)
        return [a.tobytes() for a in (tr.time, tr.reference, tr.error)]

    fast = outcome()
    with mock.patch.object(snapff.trace, "native_table", lambda *args: None):
        slow = outcome()
    assert fast == slow


def test_a_long_trace_is_read_in_about_twice_its_data(tmp_path):
    import tracemalloc

    n = 200_000
    t = np.arange(n) * 2.5e-4
    path = tmp_path / "long.csv"
    snapff.write_trace(path, snapff.Trace(t, np.sin(t), 1e-9 * np.cos(t)))
    with mock.patch.object(snapff.trace, "_table_by_line", side_effect=AssertionError("the slow path")):
        tracemalloc.start()
        tr = snapff.read_trace(path)
        peak = tracemalloc.get_traced_memory()[1]
        tracemalloc.stop()
    assert len(tr) == n and tr.time[-1] == t[-1]
    assert peak <= 3 * (3 * n * 8)            # the three columns, once; plus the checks' temporaries
