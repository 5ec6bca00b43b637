"""Fuzzing the readers of user files: snapff.read_frf (FRF CSV), snapff.read_trace (trace CSV),
snapff.read_measurement (measurement CSV) and snapff.load_axis (axis TOML). Whatever the file holds, a reader returns its result or
raises a SnapffError; any other exception is a bug.

With hypothesis, not atheris: hypothesis is already a test dependency, runs inside pytest
with a fixed budget and a fixed seed (the same examples in CI every time), shrinks a failure
to a minimal file and can write near-valid files (a CSV header with real column names, TOML
with the axis file's sections and keys), which reach the readers' checks far more often than
mutated bytes do; the readers are pure Python over float(), str.split and tomllib, where
atheris's coverage guidance has little to find that structure does not. (atheris ships wheels
for some Python versions only, 35 MB, and needs clang's libFuzzer to build elsewhere.)

Examples per test: SNAPFF_FUZZ_EXAMPLES (default 150; `make fuzz` runs 5000).

What the fuzzing found (frf-non-utf8, frf-db-overflow, axis-huge-int) is fixed; each has a
regression test below (test_finding_*).
"""

from __future__ import annotations

import dataclasses
import math
import os
import string
import tempfile
import tomllib
from pathlib import Path
from unittest import mock

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import snapff

ROOT = Path(__file__).resolve().parents[1]
EXAMPLE_TOML = (ROOT / "examples" / "xy_table.toml").read_bytes()
EXAMPLE_CSV = (ROOT / "examples" / "xy_table_frf.csv").read_bytes()
EXAMPLES = int(os.environ.get("SNAPFF_FUZZ_EXAMPLES", "150"))

fuzz = settings(max_examples=EXAMPLES, deadline=None, derandomize=True,
                suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large,
                                       HealthCheck.function_scoped_fixture])

def check_reader(reader, path: Path, name: str):
    """Call the reader: its result, or a SnapffError; anything else fails the test."""
    try:
        return reader(path)
    except snapff.SnapffError:
        return None
    except Exception as exc:  # noqa: BLE001 - the point of the test
        raise AssertionError(f"{name} raised {type(exc).__name__}: {exc}\n"
                             f"file: {path.read_bytes()[:400]!r}") from exc


def mutate(data: bytes, edits) -> bytes:
    """Apply (position, kind, byte) edits: replace, insert or delete one byte."""
    b = bytearray(data)
    for pos, kind, value in edits:
        if not b:
            b.append(value)
            continue
        i = pos % len(b)
        if kind == 0:
            b[i] = value
        elif kind == 1:
            b.insert(i, value)
        else:
            del b[i]
    return bytes(b)


edits = st.lists(st.tuples(st.integers(0, 1 << 20), st.integers(0, 2), st.integers(0, 255)),
                 min_size=1, max_size=12)

# ---- FRF CSV ---------------------------------------------------------------------------

names = st.sampled_from(["freq", "frequency", "f", "real", "re", "imag", "im", "mag", "magnitude",
                         "abs", "phase", "angle", "arg", "Freq", "REAL", "x", ""])
units = st.sampled_from(["[Hz]", "[m/N]", "[dB]", "[deg]", "[rad]", "[hz]", "[M/n]", "", "[",
                         "[]", "[m]", "[Hz"])
number_text = st.one_of(
    st.floats(allow_nan=True, allow_infinity=True).map(repr),
    st.floats(min_value=1e-3, max_value=1e5).map(repr),
    st.integers(-10**30, 10**30).map(str),
    st.sampled_from(["nan", "inf", "-inf", "1e309", "-1e309", "1e5000", "0x10", "1_000", " ",
                     "", "1e-400", "+", "-", ".", "٣", "1,5"]),
    st.text(alphabet=string.printable, max_size=6),
)


@st.composite
def csv_files(draw):
    cols = draw(st.lists(st.tuples(names, units), min_size=1, max_size=4))
    if draw(st.booleans()):  # mostly a valid column set
        cols = [("freq", "[Hz]")] + draw(st.sampled_from([[("real", "[m/N]"), ("imag", "[m/N]")],
                                                          [("mag", "[m/N]"), ("phase", "[deg]")],
                                                          [("mag", "[dB]"), ("phase", "[rad]")]]))
    lines = [",".join(f"{n} {u}".strip() for n, u in cols)]
    n_rows = draw(st.integers(0, 14))
    freq = 0.0
    for _ in range(n_rows):
        if draw(st.integers(0, 9)) == 0:
            lines.append(draw(st.sampled_from(["", "# comment", "   ", "#"])))
            continue
        freq += draw(st.floats(min_value=-1.0, max_value=1e4, allow_nan=False))
        row = [repr(freq)] + [draw(number_text) for _ in range(len(cols) - 1)]
        if draw(st.integers(0, 9)) == 0:
            row = row[:-1] if draw(st.booleans()) else row + ["1"]
        lines.append(",".join(row))
    sep = draw(st.sampled_from(["\n", "\r\n", "\r"]))
    return sep.join(lines).encode("utf-8")


@fuzz
@given(data=csv_files())
def test_read_frf_near_valid(tmp_path, data):
    p = tmp_path / "f.csv"
    p.write_bytes(data)
    result = check_reader(snapff.read_frf, p, "read_frf")
    if result is not None:
        assert result.freq_hz.size >= 8 and (result.freq_hz > 0).all()
        assert all(math.isfinite(abs(z)) for z in result.response)


@fuzz
@given(e=edits)
def test_read_frf_mutated_example(tmp_path, e):
    p = tmp_path / "f.csv"
    p.write_bytes(mutate(EXAMPLE_CSV, e))
    check_reader(snapff.read_frf, p, "read_frf")


def _sampled_frf_csv() -> bytes:
    """A sampled FRF as snapff identify writes it: ts and delay lines, std and coherence columns."""
    import numpy as np

    plant = snapff.ModalPlant(10.0, [snapff.Mode(600, 0.02, 1.0)])
    f = np.arange(1.0, 40.0) * 40
    frf = snapff.FRF.from_discrete(plant.discretize(0.25e-3), f, 1)
    frf = snapff.FRF(frf.freq_hz, frf.response, frf.ts, frf.delay, 0.01 * np.abs(frf.response), np.full(f.size, 0.9))
    return snapff.frf.frf_text(frf).encode("utf-8")


SAMPLED_CSV = _sampled_frf_csv()


@fuzz
@given(e=edits)
def test_read_frf_mutated_sampled(tmp_path, e):
    p = tmp_path / "f.csv"
    p.write_bytes(mutate(SAMPLED_CSV, e))
    result = check_reader(snapff.read_frf, p, "read_frf")
    if result is not None and result.ts is not None:
        assert result.freq_hz[-1] < 0.5 / result.ts and 0 <= result.delay <= 62


# ---- trace CSV -------------------------------------------------------------------------

def _example_traces() -> list:
    """Two example trace files, cut from a real simulation of the reference axis (64 samples of
    the move, with sensor noise): as write_trace writes it (SI, 17 digits), and as a scope
    might (a BOM, comments, CRLF, ms / um / nm, columns in another order)."""
    cfg = snapff.load_axis(ROOT / "examples" / "xy_table.toml")
    cfg = dataclasses.replace(cfg, simulation=dataclasses.replace(cfg.simulation, noise_std=1e-9, seed=3))
    full = snapff.Trace.from_simulation(cfg.run("acceleration").result)
    cut = slice(300, 364)
    trace = snapff.Trace(full.time[cut], full.reference[cut], full.error[cut], full.force[cut],
                         full.feedforward[cut])
    with tempfile.TemporaryDirectory() as d:
        p = Path(d) / "t.csv"
        snapff.write_trace(p, trace)
        si = p.read_bytes()
    lines = ["# scope export", "Error [nm], time [ms],reference [um],force [N]"]
    for k in range(len(trace)):
        lines.append(f"{float(trace.error[k]) * 1e9!r},{float(trace.time[k]) * 1e3!r},"
                     f"{float(trace.reference[k]) * 1e6!r},{float(trace.force[k])!r}")
        if k == 20:
            lines.append("# trigger")
    scope = ("\ufeff" + "\r\n".join(lines) + "\r\n").encode("utf-8")
    return [si, scope]


EXAMPLE_TRACES = _example_traces()

trace_names = st.sampled_from(["time", "reference", "error", "force", "feedforward", "TIME", " Error ", "t",
                               "ref", "position", "excitation", ""])
trace_units = st.sampled_from(["[s]", "[ms]", "[us]", "[µs]", "[m]", "[mm]", "[um]", "[nm]", "[N]", "[n]",
                               "[kN]", "[MS]", "", "[", "[]", "[s", "[s]]", "[m] x"])
TRACE_SETS = [
    [("time", "[s]"), ("reference", "[m]"), ("error", "[m]")],
    [("time", "[ms]"), ("reference", "[mm]"), ("error", "[nm]"), ("force", "[N]")],
    [("error", "[um]"), ("time", "[us]"), ("feedforward", "[N]"), ("reference", "[nm]"), ("force", "[N]")],
]
TIME_SCALE = {"[s]": 1.0, "[ms]": 1e3, "[us]": 1e6, "[µs]": 1e6, "[MS]": 1e3}


MEASUREMENT_SETS = [
    [("time", "[s]"), ("excitation", "[N]"), ("force", "[N]"), ("position", "[m]")],
    [("position", "[nm]"), ("time", "[ms]"), ("force", "[N]"), ("excitation", "[N]")],
]


@st.composite
def trace_files(draw, sets=TRACE_SETS):
    """Half the files are clean (a valid column set, finite values, uniform time) but for at most
    one defect; the others mix real and wrong column names and units with any values."""
    clean = draw(st.booleans())
    if clean:
        cols = list(draw(st.sampled_from(sets)))
        defect = draw(st.sampled_from([None] * 6 + ["jitter", "small jitter", "gap", "back", "same", "count",
                                                      "value", "column"]))
        if defect == "column":
            cols.append(draw(st.tuples(trace_names, trace_units)))
        n_rows = draw(st.integers(6, 24))
    else:
        cols = draw(st.lists(st.tuples(trace_names, trace_units), min_size=1, max_size=6))
        if draw(st.integers(0, 3)):  # mostly a valid column set
            cols = list(draw(st.sampled_from(sets)))
            if draw(st.integers(0, 9)) == 0:
                cols.append(draw(st.tuples(trace_names, trace_units)))
        defect = None
        n_rows = draw(st.integers(0, 20))
    lines = [",".join(f"{n} {u}".strip() for n, u in cols)]
    if draw(st.integers(0, 9)) == 0:
        lines.insert(0, "# snapff trace: one move, SI units")
    t_at = next((i for i, (n, _) in enumerate(cols) if n.strip().lower() == "time"), 0)
    ts = draw(st.sampled_from([0.25e-3, 1e-4, 1.0, 3e-7])) * TIME_SCALE.get(cols[t_at][1], 1.0)
    t = draw(st.sampled_from([0.0, -1.0, 1e3, 12.345]))
    at = draw(st.integers(0, max(n_rows - 1, 0)))
    steps = {"jitter": 1 + 1e-5, "small jitter": 1 + 1e-7, "gap": 2.0, "same": 0.0, "back": -1.0}
    for k in range(n_rows):
        if draw(st.integers(0, 9)) == 0:
            lines.append(draw(st.sampled_from(["", "# comment", "   ", "#", " # indented"])))
        if clean:
            t += ts * (steps.get(defect, 1.0) if k == at else 1.0)
        else:   # mostly one sample; sometimes jitter, a gap, a step back
            t += ts * draw(st.sampled_from([1.0] * 15 + list(steps.values())))
        row = []
        for i in range(len(cols)):
            if i == t_at:
                row.append(repr(t))
            elif clean and not (defect == "value" and k == at):
                row.append(repr(draw(st.floats(allow_nan=False, allow_infinity=False))))
            elif draw(st.integers(0, 5)):
                row.append(repr(draw(st.floats(allow_nan=False, allow_infinity=False))))
            else:
                row.append(draw(number_text))
        if (defect == "count" and k == at) or (not clean and draw(st.integers(0, 14)) == 0):
            row = row[:-1] if draw(st.booleans()) else row + ["1"]
        lines.append(",".join(row))
    sep = draw(st.sampled_from(["\n", "\r\n", "\r"]))
    text = sep.join(lines)
    if draw(st.integers(0, 9)) == 0:
        text = "\ufeff" + text
    if not clean and draw(st.integers(0, 19)) == 0:
        text = text.replace(",", ";")
    return text.encode("utf-8")


def check_trace(result):
    """A trace the reader returned holds what it promises."""
    if result is None:
        return
    assert isinstance(result, snapff.Trace)
    n = len(result)
    assert n >= 8 and result.ts > 0 and math.isfinite(result.ts)
    for a in (result.time, result.reference, result.error, result.force, result.feedforward):
        assert a is None or (a.shape == (n,) and all(math.isfinite(x) for x in a))
    steps = [b - a for a, b in zip(result.time[:-1], result.time[1:])]
    assert all(abs(d - result.ts) <= 1e-6 * result.ts for d in steps)


def same_both_ways(path: Path):
    """read_trace with the compiled table reader (bindings/table.cpp, through
    trace.native_table) and without it (line by line with float()) give the same trace, bit
    for bit, or the same error."""
    def outcome():
        try:
            r = snapff.read_trace(path)
        except snapff.SnapffError as exc:
            return str(exc)
        return [None if getattr(r, k) is None else getattr(r, k).tobytes()
                for k in ("time", "reference", "error", "force", "feedforward")]

    fast = outcome()
    with mock.patch.object(snapff.trace, "native_table", lambda *args: None):
        slow = outcome()
    assert fast == slow, path.read_bytes()[:400]


@fuzz
@given(data=trace_files())
def test_read_trace_near_valid(tmp_path, data):
    p = tmp_path / "t.csv"
    p.write_bytes(data)
    check_trace(check_reader(snapff.read_trace, p, "read_trace"))
    same_both_ways(p)


@fuzz
@given(which=st.sampled_from(range(len(EXAMPLE_TRACES))), e=edits)
def test_read_trace_mutated_example(tmp_path, which, e):
    p = tmp_path / "t.csv"
    p.write_bytes(mutate(EXAMPLE_TRACES[which], e))
    check_trace(check_reader(snapff.read_trace, p, "read_trace"))
    same_both_ways(p)


def check_measurement(result):
    """A measurement the reader returned holds what it promises."""
    if result is None:
        return
    assert isinstance(result, snapff.Measurement)
    n = len(result)
    assert n >= 8 and result.ts > 0 and math.isfinite(result.ts)
    for a in (result.time, result.excitation, result.force, result.position):
        assert a.shape == (n,) and all(math.isfinite(x) for x in a)
    steps = [b - a for a, b in zip(result.time[:-1], result.time[1:])]
    assert all(abs(d - result.ts) <= 2e-6 * result.ts for d in steps)


@fuzz
@given(data=trace_files(MEASUREMENT_SETS))
def test_read_measurement_near_valid(tmp_path, data):
    p = tmp_path / "m.csv"
    p.write_bytes(data)
    check_measurement(check_reader(snapff.read_measurement, p, "read_measurement"))


def _example_uff() -> bytes:
    """An FRF as a modal system exports it: dataset 58, ASCII, written by pyuff."""
    import numpy as np
    import pyuff

    f = np.arange(1.0, 200.0)
    h = snapff.ModalPlant(10.0, [snapff.Mode(60, 0.02, 1.0)]).frf(f)
    with tempfile.TemporaryDirectory() as tmp:
        path = os.path.join(tmp, "e.uff")
        pyuff.UFF(path).write_sets([pyuff.prepare_58(
            binary=0, func_type=4, rsp_node=1, rsp_dir=1, ref_node=1, ref_dir=1, ord_data_type=6, abscissa_spacing=1,
            abscissa_min=1.0, abscissa_inc=1.0, ordinate_spec_data_type=8, orddenom_spec_data_type=13, data=h, x=f)],
            mode="overwrite")
        return Path(path).read_bytes()


EXAMPLE_UFF = _example_uff()


@fuzz
@given(e=edits)
def test_read_frf_mutated_uff(tmp_path, e):
    """A UFF file, mutated: read_frf (through pyuff) gives an FRF or a SnapffError, nothing else
    (3000 random mutations by hand found one: a dataset whose frequencies and values differ in
    number, now refused)."""
    p = tmp_path / "f.uff"
    p.write_bytes(mutate(EXAMPLE_UFF, e))
    check_reader(snapff.read_frf, p, "read_frf")


# ---- axis TOML -------------------------------------------------------------------------

def toml_value(v) -> str:
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, int):
        return str(v)
    if isinstance(v, float):
        return "nan" if math.isnan(v) else ("inf" if v > 0 else "-inf") if math.isinf(v) else repr(v)
    if isinstance(v, str):
        return '"' + v.replace("\\", "\\\\").replace('"', '\\"') + '"'
    if isinstance(v, list):
        return "[" + ", ".join(toml_value(x) for x in v) + "]"
    if isinstance(v, dict):
        return "{ " + ", ".join(f"{k} = {toml_value(x)}" for k, x in v.items()) + " }"
    raise TypeError(v)


scalars = st.one_of(
    st.floats(allow_nan=True, allow_infinity=True),
    st.floats(min_value=1e-6, max_value=1e4),
    st.integers(-2**63, 2**63 - 1),
    st.integers(-10, 10**4),
    st.integers(-10**400, 10**400),
    st.booleans(),
    st.text(alphabet=string.ascii_letters + " _-", max_size=8),
)
values = st.one_of(scalars, st.lists(scalars, max_size=3))

SECTIONS = {
    "plant": ["mass", "modes"],
    "feedback": ["crossover_hz", "lead_ratio", "lowpass_hz", "lowpass_damping", "max_sensitivity_db"],
    "setpoint": ["distance", "v_max", "a_max", "j_max", "d_max", "pre_samples", "post_samples"],
    "feedforward": ["kind", "snap_source", "snap_gain"],
    "simulation": ["delay", "noise_std", "seed", "quantization", "force_limit"],
}
CHOICES = {"kind": ["acceleration", "snap", "none", "exact", ""],
           "snap_source": ["difference", "exact", "x"]}


@st.composite
def modes(draw):
    out = []
    for _ in range(draw(st.integers(0, 3))):
        if draw(st.integers(0, 9)) == 0:
            out.append(draw(scalars))
            continue
        m = {k: draw(scalars) for k in ("freq_hz", "damping", "gain") if draw(st.integers(0, 5))}
        if draw(st.integers(0, 9)) == 0:
            m["extra"] = 1
        out.append(m)
    return out


@st.composite
def axis_files(draw):
    lines = []
    if draw(st.integers(0, 9)):
        lines.append(f"name = {toml_value(draw(st.one_of(st.text(max_size=5), scalars)))}")
    if draw(st.integers(0, 9)):
        lines.append(f"ts = {toml_value(draw(scalars))}")
    if draw(st.integers(0, 19)) == 0:
        lines.append("unknown = 1")
    for section, keys in SECTIONS.items():
        if draw(st.integers(0, 14)) == 0:
            continue
        lines.append(f"[{section}]")
        for key in keys:
            if draw(st.integers(0, 3)) == 0:
                continue
            if key == "modes":
                v = draw(st.one_of(modes(), scalars))
            elif key in CHOICES:
                v = draw(st.one_of(st.sampled_from(CHOICES[key]), scalars))
            else:
                v = draw(values)
            lines.append(f"{key} = {toml_value(v)}")
        if draw(st.integers(0, 19)) == 0:
            lines.append("typo_key = 2")
    return ("\n".join(lines) + "\n").encode("utf-8")


EXAMPLE_AXIS = tomllib.loads(EXAMPLE_TOML.decode("utf-8"))


def toml_file(doc: dict) -> bytes:
    lines = [f"{k} = {toml_value(v)}" for k, v in doc.items() if not isinstance(v, dict)]
    for k, v in doc.items():
        if isinstance(v, dict):
            lines.append(f"[{k}]")
            lines += [f"{kk} = {toml_value(vv)}" for kk, vv in v.items()]
    return ("\n".join(lines) + "\n").encode("utf-8")


@st.composite
def axis_edits(draw):
    """The example axis with one to three values replaced (or removed): past the key checks,
    into the values' own."""
    doc = {k: dict(v) if isinstance(v, dict) else v for k, v in EXAMPLE_AXIS.items()}
    for _ in range(draw(st.integers(1, 3))):
        section = draw(st.sampled_from([None] + list(SECTIONS)))
        table = doc if section is None else doc.setdefault(section, {})
        keys = ["name", "ts"] if section is None else SECTIONS[section]
        key = draw(st.sampled_from(keys))
        if draw(st.integers(0, 9)) == 0:
            table.pop(key, None)
        elif key == "modes":
            table[key] = draw(st.one_of(modes(), scalars))
        elif key in CHOICES:
            table[key] = draw(st.one_of(st.sampled_from(CHOICES[key]), scalars))
        else:
            table[key] = draw(values)
    return toml_file(doc)


def check_axis_file(tmp_path: Path, data: bytes):
    """load_axis on the bytes: an AxisConfig with a positive ts, or a SnapffError."""
    p = tmp_path / "a.toml"
    p.write_bytes(data)
    result = check_reader(snapff.load_axis, p, "load_axis")
    if result is not None:
        assert isinstance(result, snapff.AxisConfig) and result.ts > 0


@fuzz
@given(data=axis_edits())
def test_load_axis_example_edited(tmp_path, data):
    check_axis_file(tmp_path, data)


@fuzz
@given(data=axis_files())
def test_load_axis_near_valid(tmp_path, data):
    check_axis_file(tmp_path, data)


@fuzz
@given(e=edits)
def test_load_axis_mutated_example(tmp_path, e):
    check_axis_file(tmp_path, mutate(EXAMPLE_TOML, e))


# every reader, by name, with a file name of its kind
READERS = [("read_frf", "f.csv"), ("read_trace", "t.csv"), ("read_measurement", "m.csv"), ("load_axis", "a.toml")]


@pytest.mark.parametrize("name, filename", READERS)
@fuzz
@given(data=st.binary(max_size=2000))
def test_any_bytes(tmp_path, name, filename, data):
    p = tmp_path / filename
    p.write_bytes(data)
    check_reader(getattr(snapff, name), p, name)


@pytest.mark.parametrize("name, filename", READERS)
@fuzz
@given(text=st.text(max_size=1000))
def test_any_text(tmp_path, name, filename, text):
    p = tmp_path / filename
    p.write_bytes(text.encode("utf-8", "surrogatepass"))
    check_reader(getattr(snapff, name), p, name)


def test_examples_still_load():
    """The unmutated examples are read (the mutation tests start from valid files)."""
    assert snapff.read_frf(ROOT / "examples" / "xy_table_frf.csv").freq_hz.size >= 8
    assert snapff.load_axis(ROOT / "examples" / "xy_table.toml").ts == 0.00025


def test_example_traces_are_read(tmp_path):
    """Both example traces are valid and hold the same move (the mutation tests start from them)."""
    traces = []
    for i, data in enumerate(EXAMPLE_TRACES):
        p = tmp_path / f"t{i}.csv"
        p.write_bytes(data)
        traces.append(snapff.read_trace(p))
        check_trace(traces[-1])
    si, scope = traces
    assert len(si) == len(scope) == 64 and si.feedforward is not None and scope.feedforward is None
    for k in ("time", "reference", "error", "force"):
        a, b = getattr(si, k), getattr(scope, k)
        assert all(abs(x - y) <= 1e-15 * abs(x) for x, y in zip(a, b)), k


# ---- the findings' reproducers (fixed: regression tests) ------------------------------------

def test_finding_frf_non_utf8(tmp_path):
    p = tmp_path / "f.csv"
    p.write_bytes(b"\x80")
    with pytest.raises(snapff.SnapffError):
        snapff.read_frf(p)


def test_finding_frf_db_overflow(tmp_path):
    p = tmp_path / "f.csv"
    rows = "".join(f"{k},6166.0,0.0\n" for k in range(1, 9))
    p.write_text("freq [Hz],mag [dB],phase [rad]\n" + rows)
    with pytest.raises(snapff.SnapffError):
        snapff.read_frf(p)


def test_finding_axis_huge_int(tmp_path):
    p = tmp_path / "a.toml"
    p.write_bytes(EXAMPLE_TOML.replace(b"ts = 0.00025", b"ts = 1" + b"0" * 400))
    with pytest.raises(snapff.SnapffError):
        snapff.load_axis(p)
