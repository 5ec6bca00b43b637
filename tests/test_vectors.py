"""The reference vectors the C tests read (vectors/*.txt) are exactly what
vectors/generate.py writes, and the extension's modal_blocks agrees with them."""
import subprocess
import sys
from pathlib import Path

import numpy as np

from snapff import _core

VECTORS = Path(__file__).resolve().parents[1] / "vectors"

SF_OK, SF_E_ARG, SF_E_LIMITS, SF_E_NUMERIC = 0, _core.E_ARG, _core.E_LIMITS, _core.E_NUMERIC   # status.h


def test_committed_vectors_are_current(tmp_path):
    subprocess.run([sys.executable, str(VECTORS / "generate.py"), str(tmp_path)], check=True,
                   timeout=600)
    fresh = sorted(p.name for p in tmp_path.iterdir())
    assert fresh == sorted(p.name for p in VECTORS.glob("*.txt"))
    for name in fresh:
        new, old = (tmp_path / name).read_text(), (VECTORS / name).read_text()
        if new == old:
            continue
        # scipy's expm is not the same to the last bit from one release to the next (1.17
        # moves some of mode_zoh.txt's entries by up to 3 ulp): the same rows, numbers within
        # 1e-15 relative; what the C tests read is the committed file, whose own tolerances
        # are 1e-13 and wider
        a, b = (np.loadtxt(t.splitlines()) for t in (new, old))
        assert a.shape == b.shape and [l for l in new.splitlines() if l.startswith("#")] == \
            [l for l in old.splitlines() if l.startswith("#")], f"vectors/{name} is stale: run python vectors/generate.py"
        both = np.isfinite(a) & np.isfinite(b)
        assert np.array_equal(np.isfinite(a), np.isfinite(b)) and np.array_equal(a[~both], b[~both])
        np.testing.assert_allclose(a[both], b[both], rtol=1e-15, atol=0,
                                   err_msg=f"vectors/{name} is stale: run python vectors/generate.py")


def test_modal_blocks_match_expm():
    # the C tests' measure: relative to max(|entry|, 0.01 of its natural size)
    rows = np.loadtxt(VECTORS / "mode_zoh.txt")
    mass = 4.0  # a power of two: k / mass gives back the file's gain exactly
    for ts in np.unique(rows[:, 3]):
        sel = rows[rows[:, 3] == ts]
        modes = np.column_stack([sel[:, 0], sel[:, 1], sel[:, 2] * mass])
        out = np.zeros((len(sel) + 1, 8))
        assert _core.modal_blocks(mass, modes, float(ts), out) == SF_OK
        assert out[0].tolist() == [1.0, ts, 0.0, 1.0, ts * ts / (2 * mass), ts / mass, 1.0, 0.0]
        w, g = sel[:, 0], np.abs(sel[:, 2])
        size = np.column_stack([np.ones_like(w), np.full_like(w, ts), w * w * ts, np.ones_like(w),
                                g * ts * ts / 2, g * ts])
        ref = sel[:, 4:]
        err = np.abs(out[1:, :6] - ref) / np.maximum(np.abs(ref), 1e-2 * size)
        assert err.max() <= 1e-13
        assert np.all(out[1:, 6] == 1.0) and np.all(out[1:, 7] == 0.0)


def test_modal_blocks_report_status_and_leave_out_alone():
    modes = np.array([[2 * np.pi * 600, 0.02, 1.0], [2 * np.pi * 1100, 0.02, -1.0]])
    out = np.full((3, 8), 7.0)
    bad = modes.copy()
    bad[1, 1] = 1.0                                       # not underdamped
    assert _core.modal_blocks(10.0, bad, 0.25e-3, out) == SF_E_LIMITS
    bad = modes.copy()
    bad[0, 2] = np.nan                                    # a non-finite gain
    assert _core.modal_blocks(10.0, bad, 0.25e-3, out) == SF_E_NUMERIC
    assert _core.modal_blocks(0.0, modes, 0.25e-3, out) == SF_E_LIMITS
    assert _core.modal_blocks(10.0, modes, -1.0, out) == SF_E_LIMITS
    assert _core.modal_blocks(10.0, modes, 0.25e-3, np.zeros((2, 8))) == SF_E_ARG
    assert np.all(out == 7.0)
    assert _core.modal_blocks(10.0, modes, 0.25e-3, out) == SF_OK
    assert _core.modal_blocks(10.0, np.zeros((0, 3)), 0.25e-3, out[:1]) == SF_OK
