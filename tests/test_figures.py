"""Fig. 8 drawn from the filter: the diagram's numbers are the filter's, its transfer functions
reproduce the filter's outputs, and the figure renders cleanly."""
import itertools

import matplotlib

matplotlib.use("Agg")
import matplotlib.image  # noqa: E402
import numpy as np
import pytest
from matplotlib.backends.backend_agg import FigureCanvasAgg
from scipy.signal import lfilter

import snapff
from snapff.figures import diagram_numbers, draw_fig8
from conftest import TS, reference_axis

DELTA = snapff.snap_gain(reference_axis())
CONFIGS = [dict(snap_source=src, measurement_delay=d) for src, d in itertools.product(("difference", "exact"), (0, 3))]
CONFIGS += [dict(snap_source="difference", measurement_delay=2, viscous=12.5, coulomb=3.0),
            dict(snap_source="exact", viscous=4.0)]


def make(**kw):
    return snapff.SnapFeedforward(10.0, DELTA, TS, **kw)


def filtered(tf, x):
    """lfilter of a drawn transfer function, in extended precision where the platform has it
    (the core's block I is exact; a double-precision double integrator drifts by ~1e-12)."""
    b, a = (np.asarray(c, dtype=np.longdouble) for c in tf)
    return lfilter(b, a, np.asarray(x, dtype=np.longdouble)).astype(float)


def assert_close(got, want, rel=1e-12):
    scale = np.max(np.abs(want))
    assert scale > 0
    np.testing.assert_allclose(got, want, rtol=0, atol=rel * scale)


@pytest.mark.parametrize("kw", CONFIGS, ids=str)
def test_numbers_are_the_filters(kw):
    ff = make(**kw)
    n = diagram_numbers(ff)
    assert n["K_acc"] == ff.mass == 10.0
    assert n["K_djerk"] == ff.snap_gain == DELTA
    assert n["ts"] == ff.ts and n["snap_source"] == ff.snap_source
    assert n["lag"] == ff.lag == (1 if ff.snap_source == "difference" else 0)
    assert n["measurement_delay"] == ff.measurement_delay
    assert n["delays"] == {"acceleration": ff.lag, "snap": 0, "velocity": ff.lag,
                           "position": ff.lag + ff.measurement_delay}
    # every delay box drawn has n > 0, and the boxes of a path add up to its delay
    for path, total in n["delays"].items():
        boxes = [k for p, k, _ in n["delay_boxes"] if p == path]
        assert all(k > 0 for k in boxes)
        if path != "velocity" or n["friction"]:
            assert sum(boxes) == total
    assert n["differences"] == (2 if ff.snap_source == "difference" else 0)
    assert n["friction"] == bool(ff.viscous or ff.coulomb)
    assert (n["viscous"], n["coulomb"]) == (ff.viscous, ff.coulomb)
    ts2 = TS * TS
    assert n["block_I"] == ((0.0, ts2 / 2, ts2 / 2), (1.0, -2.0, 1.0))


@pytest.mark.parametrize("kw", CONFIGS, ids=str)
def test_drawn_transfer_functions_reproduce_the_filter(kw):
    rng = np.random.default_rng(8)
    acc = rng.normal(0.0, 10.0, 1500)
    snap = rng.normal(0.0, 1e6, acc.size)
    ff = make(**kw)
    n = diagram_numbers(ff)
    exact = ff.snap_source == "exact"
    force, pos, vel = ff.process(acc, snap if exact else None)
    # position: block I and the delays of the position path
    assert_close(pos, filtered(n["position"], acc))
    # step by step gives the same samples
    ff.reset()
    steps = np.array([ff.step(a, s if exact else 0.0) for a, s in zip(acc, snap)])
    np.testing.assert_array_equal(steps[:, 1], pos)
    # force: acceleration (and difference) path, the planner's snap, friction at the delayed velocity
    want_v = filtered(n["velocity"], acc)
    assert_close(vel, want_v)
    want_f = filtered(n["force_acceleration"], acc)
    if exact:
        want_f = want_f + filtered(n["force_snap"], snap)
    else:
        assert n["force_snap"] is None
    want_f = want_f + n["viscous"] * vel + n["coulomb"] * np.sign(vel)
    assert_close(force, want_f)


def test_block_i_alone_is_the_filters_undelayed_position():
    """Block I itself (no delay): the exact-snap filter's reference, and zoh_position."""
    rng = np.random.default_rng(3)
    acc = rng.uniform(-20.0, 20.0, 2000)
    ff = make(snap_source="exact")
    n = diagram_numbers(ff)
    assert n["position"] == n["block_I"]
    _, pos, vel = ff.process(acc)
    assert_close(pos, filtered(n["block_I"], acc))
    assert_close(vel, filtered(n["block_I_velocity"], acc))
    np.testing.assert_array_equal(snapff.zoh_position(acc, TS), pos)
    # not the same filter without block I's one sample of delay
    b, a = n["block_I"]
    assert np.max(np.abs(filtered((b[1:], a), acc) - pos)) > 1e-6 * np.max(np.abs(pos))


def _texts(ax):
    """Every text of the drawing with its extent in pixels, after an Agg draw."""
    fig = ax.figure
    FigureCanvasAgg(fig).draw()
    renderer = fig.canvas.get_renderer()
    texts = [t for t in ax.texts if t.get_text()] + [ax.title]
    return fig, renderer, [(t.get_text(), t.get_window_extent(renderer)) for t in texts]


@pytest.mark.parametrize("kw", CONFIGS, ids=str)
def test_figure_renders_with_the_numbers_and_no_overlapping_text(kw, tmp_path):
    ff = make(**kw)
    n = diagram_numbers(ff)
    ax = draw_fig8(ff)
    fig, renderer, boxes = _texts(ax)
    labels = [s for s, _ in boxes]
    assert ax.title.get_text().startswith("Fig. 8 (as implemented): ")
    joined = "\n".join(labels)
    assert "10 kg" in joined and "-5.348e-07 kg s²" in joined
    assert "force f [N]" in labels and "position reference r [m]" in labels
    assert "$T_s$ = 0.25 ms" in joined
    delays = sorted(k for p, k, _ in n["delay_boxes"])
    assert sorted(int(s[5:-2]) for s in labels if s.startswith("$q^{-")) == delays
    assert sum(r"\dfrac{1-q^{-1}}{T_s}" in s for s in labels) == n["differences"]
    assert any("friction" in s for s in labels) == n["friction"]
    # every text inside the figure, none overlapping another
    frame = fig.bbox
    for s, b in boxes:
        assert frame.x0 <= b.x0 and b.x1 <= frame.x1 and frame.y0 <= b.y0 and b.y1 <= frame.y1, s
    for (s1, b1), (s2, b2) in itertools.combinations(boxes, 2):
        assert not b1.overlaps(b2), (s1, s2)
    path = tmp_path / "fig8.png"
    fig.savefig(path, dpi=100)
    img = matplotlib.image.imread(path)
    assert img.shape[:2] == (800, 1600)
    assert np.var(img[..., :3]) > 0


def test_draws_into_a_given_axes():
    from matplotlib.figure import Figure

    fig = Figure(figsize=(8, 4))
    ax = fig.add_subplot()
    assert draw_fig8(make(), ax=ax) is ax
    canvas = FigureCanvasAgg(fig)
    canvas.draw()
    assert np.var(np.asarray(canvas.buffer_rgba())[..., :3]) > 0


def test_not_a_filter():
    with pytest.raises(snapff.InputError, match="not a snapff.SnapFeedforward"):
        diagram_numbers("fig8")
    with pytest.raises(snapff.InputError):
        draw_fig8(None)
