"""The paper's figures, drawn from snapff's own objects (not copied pictures).

:func:`draw_fig8` draws Fig. 8, the discrete jerk-derivative feedforward, as the given
:class:`~snapff.SnapFeedforward` implements it: its gains, its snap source, the delays the
core applies (``lag``, read from the C core, and the measurement delay), block I as the
transfer function the core integrates, and friction feedforward when configured.
:func:`diagram_numbers` returns what the diagram shows, as numbers, so that a test or a
report can check the drawing against the filter.

matplotlib is imported by :func:`draw_fig8` only, when it is called.
"""

from __future__ import annotations

from .checks import show
from .errors import InputError
from .feedforward import SnapFeedforward

__all__ = ["diagram_numbers", "draw_fig8"]

# Layout of draw_fig8, in data units of an axes 16 wide and 8 high (1600 x 800 px at 100 dpi).
_W, _H = 16.0, 8.0
_Y_SNAP = 6.5
_X_TRUNK, _X_DELAY, _X_GAIN, _X_SUM, _X_SUM2, _X_END = 2.0, 6.95, 9.55, 12.2, 13.6, 15.85
_GREY, _GREY_BOX = "0.82", "0.90"


def _check_ff(ff) -> SnapFeedforward:
    if not isinstance(ff, SnapFeedforward):
        raise InputError(f"ff = {show(ff)} is not a snapff.SnapFeedforward")
    return ff


def diagram_numbers(ff) -> dict:
    """What :func:`draw_fig8` shows for a filter: gains, delays per path, transfer functions.

    Every transfer function is a pair ``(b, a)`` of coefficient tuples in powers of q^-1
    (``b[0] + b[1] q^-1 + ...``, as :func:`scipy.signal.lfilter` takes them), from the
    filter's input(s) to its outputs, delays included:

    - ``position``: a -> r, block I delayed by ``delays["position"]``;
    - ``force_acceleration``: a -> f (without friction): ``K_acc q^-lag`` plus, with
      ``snap_source="difference"``, ``K_djerk (1 - q^-1)^2 / ts^2``;
    - ``force_snap``: the planner's snap -> f, ``(K_djerk,)`` (``None`` for "difference",
      where the snap is no input);
    - ``velocity``: a -> the reference velocity of the friction terms.

    Parameters
    ----------
    ff : SnapFeedforward
        The filter. Its ``lag`` is read from the C core.

    Returns
    -------
    dict
        ``snap_source``, ``ts`` [s], ``K_acc`` [kg], ``K_djerk`` [kg s^2], ``lag`` and
        ``measurement_delay`` [samples]; ``delays``: samples per path ("acceleration",
        "snap", "position", "velocity"); ``delay_boxes``: the delay blocks drawn, as
        ``(path, n, role)`` with n > 0 (a path with no delay has no box); ``differences``:
        how many (1 - q^-1)/ts blocks are in series, and ``difference``: one of them, as
        ``(b, a)`` (``None`` when there are none); ``block_I`` and ``block_I_velocity``:
        the ZOH double integrator a -> p and its velocity a -> v, undelayed; the path
        transfer functions above; ``viscous`` [N s/m], ``coulomb`` [N], and ``friction``
        (whether a friction block is drawn).

    Examples
    --------
    >>> import snapff
    >>> from snapff.figures import diagram_numbers
    >>> n = diagram_numbers(snapff.SnapFeedforward(10.0, -5.348e-07, 0.25e-3, measurement_delay=2))
    >>> n["delays"]
    {'acceleration': 1, 'snap': 0, 'position': 3, 'velocity': 1}
    >>> n["delay_boxes"]
    [('acceleration', 1, 'differences'), ('position', 1, 'differences'), ('position', 2, 'measurement')]
    >>> n["block_I"]
    ((0.0, 3.125e-08, 3.125e-08), (1.0, -2.0, 1.0))
    """
    ff = _check_ff(ff)
    ts, m, delta = ff.ts, ff.mass, ff.snap_gain
    lag, d = int(ff.lag), int(ff.measurement_delay)
    difference = ff.snap_source == "difference"
    half_ts2 = ts * ts / 2
    # block I as the core integrates it: p[k+1] = p[k] + ts (v[k] + v[k+1]) / 2, v[k+1] = v[k] + ts a[k],
    # and the reference of sample k is p[k], taken before a[k] is integrated: one sample of delay
    block_i = ((0.0, half_ts2, half_ts2), (1.0, -2.0, 1.0))
    block_v = ((0.0, ts), (1.0, -1.0))
    force = [0.0] * (max(lag + 1, 3) if difference else lag + 1)
    force[lag] += m
    if difference:
        for i, c in enumerate((1.0, -2.0, 1.0)):
            force[i] += delta * c / (ts * ts)
    boxes = []
    if lag:
        boxes.append(("acceleration", lag, "differences"))
        boxes.append(("position", lag, "differences"))
    if d:
        boxes.append(("position", d, "measurement"))
    friction = ff.viscous != 0 or ff.coulomb != 0
    if friction and lag:
        boxes.append(("velocity", lag, "differences"))
    return {
        "snap_source": ff.snap_source,
        "ts": ts,
        "K_acc": m,
        "K_djerk": delta,
        "lag": lag,
        "measurement_delay": d,
        "delays": {"acceleration": lag, "snap": 0, "position": lag + d, "velocity": lag},
        "delay_boxes": boxes,
        "differences": 2 if difference else 0,
        "difference": ((1 / ts, -1 / ts), (1.0,)) if difference else None,
        "block_I": block_i,
        "block_I_velocity": block_v,
        "position": ((0.0,) * (lag + d) + block_i[0], block_i[1]),
        "force_acceleration": (tuple(force), (1.0,)),
        "force_snap": None if difference else ((delta,), (1.0,)),
        "velocity": ((0.0,) * lag + block_v[0], block_v[1]),
        "viscous": ff.viscous,
        "coulomb": ff.coulomb,
        "friction": friction,
    }


def _num(x: float) -> str:
    """A value as an engineer writes it: 4 significant digits, exponent when needed."""
    return f"{x:.4g}"


def _duration(t: float) -> str:
    """A time in the largest of s, ms, µs, ns that leaves at least 0.1 of it: 0.25 ms, 50 µs."""
    for scale, unit in ((1.0, "s"), (1e-3, "ms"), (1e-6, "µs"), (1e-9, "ns")):
        if t >= 0.1 * scale:
            return f"{t / scale:.4g} {unit}"
    return f"{t:.4g} s"


def _q(n: int) -> str:
    return rf"$q^{{-{n}}}$"


class _Canvas:
    """Boxes, arrows and junctions on an axes in data units; font sizes scaled to its width."""

    def __init__(self, ax, scale: float):
        self.ax, self.s = ax, scale
        self.lw = 1.6 * scale

    def fs(self, points: float) -> float:
        return points * self.s

    def text(self, x, y, s, size=13, **kw):
        kw.setdefault("ha", "center")
        kw.setdefault("va", "center")
        return self.ax.text(x, y, s, fontsize=self.fs(size), zorder=5, **kw)

    def box(self, x, y, w, h, label, *, face="white", size=15, caption=None, dashed=False):
        """A block centred on (x, y); returns its (left, right, bottom, top)."""
        from matplotlib.patches import Rectangle

        self.ax.add_patch(Rectangle((x - w / 2, y - h / 2), w, h, facecolor=face, edgecolor="black",
                                    lw=self.lw, ls="--" if dashed else "-", zorder=3))
        self.text(x, y, label, size=size, linespacing=1.5)
        if caption:
            self.text(x, y + h / 2 + 0.1, caption, size=11, va="bottom", style="italic")
        return x - w / 2, x + w / 2, y - h / 2, y + h / 2

    def line(self, *points, arrow=True):
        """A polyline through the points, with an arrowhead at the last one."""
        xs, ys = zip(*points)
        if len(points) > 2 or not arrow:
            self.ax.plot(xs[:-1] if arrow else xs, ys[:-1] if arrow else ys, color="black",
                         lw=self.lw, solid_capstyle="butt", solid_joinstyle="miter", zorder=2)
        if arrow:
            self.ax.annotate("", xy=points[-1], xytext=points[-2], zorder=4,
                             arrowprops=dict(arrowstyle="-|>", color="black", lw=self.lw,
                                             mutation_scale=18 * self.s, shrinkA=0, shrinkB=0))

    def dot(self, x, y):
        self.ax.plot([x], [y], "o", color="black", ms=6 * self.s, zorder=4)

    def junction(self, x, y, r, signs):
        """A summing junction; signs: (dx, dy, sign) placed at (x + dx, y + dy)."""
        from matplotlib.patches import Circle

        self.ax.add_patch(Circle((x, y), r, facecolor="white", edgecolor="black", lw=self.lw, zorder=3))
        self.ax.plot([x - 0.55 * r, x + 0.55 * r], [y, y], color="black", lw=self.lw, zorder=4)
        self.ax.plot([x, x], [y - 0.55 * r, y + 0.55 * r], color="black", lw=self.lw, zorder=4)
        for dx, dy, sign in signs:
            self.text(x + dx, y + dy, sign, size=14)


def draw_fig8(ff, ax=None):
    """Draw the block diagram of the paper's Fig. 8 as ``ff`` implements it.

    Acceleration setpoint a in; the force f = K_acc a + K_djerk s (+ friction) and the
    position reference r out. With ``snap_source="difference"`` the snap s comes from two
    causal differences (1 - q^-1)/T_s in series, and the acceleration and position paths
    carry the delay ``ff.lag`` (read from the C core) that matches theirs; with "exact" the
    planner's snap is a second input and nothing is delayed for it. The measurement delay,
    when nonzero, is a further delay box on the position path (dashed: not in the paper's
    figure, which neglects it). A path without delay has no delay box (a q^0 box would be a
    block that does nothing). The grey frame holds the blocks that jerk-derivative
    feedforward adds to acceleration feedforward; the delays it adds are grey too. Friction
    feedforward is drawn only when ``ff.viscous`` or ``ff.coulomb`` is nonzero. The labels
    are built from :func:`diagram_numbers`.

    The layout is made for an axes of about 16 x 8 inches (1600 x 800 px at 100 dpi, the
    figure made when ``ax`` is omitted); fonts scale with the width of a given axes.

    Parameters
    ----------
    ff : SnapFeedforward
        The filter to draw.
    ax : matplotlib Axes, optional
        Where to draw (its limits, aspect and frame are set; best 2:1). When omitted, a new
        16 x 8 inch :class:`matplotlib.figure.Figure` (not registered with pyplot) is made.

    Returns
    -------
    matplotlib Axes
        The axes drawn on; ``ax.figure`` is its figure (e.g. for ``savefig``).
    """
    nums = diagram_numbers(ff)
    if ax is None:
        from matplotlib.figure import Figure

        fig = Figure(figsize=(_W, _H), dpi=100)
        ax = fig.add_axes((0.0, 0.0, 1.0, 0.93))
    width_in = ax.get_position().width * ax.figure.get_figwidth()
    c = _Canvas(ax, min(1.0, width_in / _W))
    ax.set_xlim(0, _W)
    ax.set_ylim(0, _H)
    ax.set_aspect("equal", adjustable="box")
    ax.set_axis_off()

    exact = nums["snap_source"] == "exact"
    friction = nums["friction"]
    lag, d = nums["lag"], nums["measurement_delay"]
    # rows: snap (grey frame), acceleration, friction (when drawn), position
    y_acc, y_fric, y_pos = (4.75, 3.2, 1.55) if friction else (4.5, None, 2.3)
    r = 0.32

    # --- input and trunk -------------------------------------------------------------------
    c.text(0.15, y_acc + 0.3, "acceleration\nsetpoint a [m/s²]", size=13, ha="left", va="bottom")
    c.line((0.15, y_acc), (_X_TRUNK, y_acc), arrow=False)
    c.line((_X_TRUNK, y_acc if exact else _Y_SNAP), (_X_TRUNK, y_pos), arrow=False)
    c.dot(_X_TRUNK, y_acc)
    if friction:
        c.dot(_X_TRUNK, y_fric)

    # --- the added jerk-derivative path (grey frame) ---------------------------------------
    from matplotlib.patches import FancyBboxPatch

    if exact:
        c.text(0.15, _Y_SNAP + 0.3, "planner's snap\ns [m/s⁴]", size=13, ha="left", va="bottom")
        frame, x = (7.75, 11.35), 0.15
    else:
        frame, x = (3.05, 11.35), _X_TRUNK
    ax.add_patch(FancyBboxPatch((frame[0], _Y_SNAP - 0.75), frame[1] - frame[0], 1.5,
                                boxstyle="round,pad=0,rounding_size=0.15", facecolor=_GREY_BOX,
                                edgecolor="0.45", lw=c.lw, zorder=1))
    c.text(frame[0] + 0.12, _Y_SNAP + 0.85, "added by jerk-derivative feedforward",
           size=11, ha="left", va="bottom", style="italic", color="0.3")
    if not exact:
        for xc in (4.35, 6.85):
            left, right, _, _ = c.box(xc, _Y_SNAP, 1.9, 1.1, r"$\dfrac{1-q^{-1}}{T_s}$", size=16)
            c.line((x, _Y_SNAP), (left, _Y_SNAP))
            x = right
    left, right, _, _ = c.box(_X_GAIN, _Y_SNAP, 2.9, 1.1, r"$K_{\mathrm{djerk}} = \delta$" + "\n"
                              + f"{_num(nums['K_djerk'])} kg s²", size=14)
    c.line((x, _Y_SNAP), (left, _Y_SNAP))
    c.line((right, _Y_SNAP), (_X_SUM, _Y_SNAP), (_X_SUM, y_acc + r))

    # --- acceleration path ------------------------------------------------------------------
    x = _X_TRUNK
    if lag:
        left, right, _, _ = c.box(_X_DELAY, y_acc, 1.3, 0.85, _q(lag), face=_GREY)
        c.line((x, y_acc), (left, y_acc))
        x = right
    left, right, _, _ = c.box(_X_GAIN, y_acc, 2.9, 1.1, r"$K_{\mathrm{acc}} = m_t$" + "\n"
                              + f"{_num(nums['K_acc'])} kg", size=14)
    c.line((x, y_acc), (left, y_acc))
    c.line((right, y_acc), (_X_SUM - r, y_acc))
    c.junction(_X_SUM, y_acc, r, [(-r - 0.17, -r - 0.02, "+"), (-r - 0.1, r + 0.15, "+")])
    x_out = _X_SUM + r

    # --- friction, at the reference velocity of the acceleration term's sample ----------------
    if friction:
        terms = []
        if nums["viscous"]:
            terms.append(f"{_num(nums['viscous'])} N s/m · v")
        if nums["coulomb"]:
            terms.append(f"{_num(nums['coulomb'])} N · sgn(v)")
        left, right, _, _ = c.box(4.35, y_fric, 1.9, 1.0, r"$\dfrac{T_s\,q^{-1}}{1-q^{-1}}$", size=14,
                                  caption="block I's velocity v")
        c.line((_X_TRUNK, y_fric), (left, y_fric))
        x = right
        if lag:
            left, right, _, _ = c.box(_X_DELAY, y_fric, 1.3, 0.85, _q(lag), face=_GREY)
            c.line((x, y_fric), (left, y_fric))
            x = right
        left, right, _, _ = c.box(_X_GAIN + 0.2, y_fric, 3.1, 1.0, "friction\n" + " + ".join(terms), size=12)
        c.line((x, y_fric), (left, y_fric))
        c.line((x_out, y_acc), (_X_SUM2 - r, y_acc))
        c.junction(_X_SUM2, y_acc, r, [(-r - 0.17, r + 0.05, "+"), (r + 0.15, -r - 0.15, "+")])
        c.line((right, y_fric), (_X_SUM2, y_fric), (_X_SUM2, y_acc - r))
        x_out = _X_SUM2 + r
    c.line((x_out, y_acc), (_X_END, y_acc))
    c.text(_X_END, y_acc + 0.18, "force f [N]", size=13, ha="right", va="bottom")

    # --- position path: block I, then the delays ------------------------------------------
    block_i = r"$\dfrac{T_s^2\,q^{-1}\,(1+q^{-1})}{2\,(1-q^{-1})^2}$"
    left, right, _, _ = c.box(4.3, y_pos, 2.9, 1.15, block_i, size=15, caption="block I: ZOH double integrator")
    c.line((_X_TRUNK, y_pos), (left, y_pos))
    x = right
    if lag:
        left, right, _, _ = c.box(_X_DELAY, y_pos, 1.3, 0.85, _q(lag), face=_GREY)
        c.line((x, y_pos), (left, y_pos))
        x = right
    if d:
        left, right, _, _ = c.box(_X_GAIN, y_pos, 1.3, 0.85, _q(d), dashed=True, caption="measurement delay")
        c.line((x, y_pos), (left, y_pos))
        x = right
    c.line((x, y_pos), (_X_END, y_pos))
    c.text(_X_END, y_pos + 0.18, "position reference r [m]", size=13, ha="right", va="bottom")

    # --- notes and title --------------------------------------------------------------------
    line1 = [f"$T_s$ = {_duration(nums['ts'])}", "q: forward shift ($q^{-1}$: one sample delay)",
             "grey: the blocks jerk-derivative feedforward adds to acceleration feedforward"]
    if exact:
        line2 = ["no differences: the snap is the planner's, so no delay is matched"]
    else:
        paths = "acceleration, velocity and position" if friction else "acceleration and position"
        line2 = [f"grey {_q(lag)}: the delay of the two differences, matched on the {paths} paths"]
    line2.append(f"measurement delay: {d} sample{'s' * (d != 1)}" + (" (no box)" if d == 0 else ""))
    c.text(0.15, 0.62, "   ·   ".join(line1), size=12, ha="left", color="0.25")
    c.text(0.15, 0.22, "   ·   ".join(line2), size=12, ha="left", color="0.25")
    how = "snap from the planner" if exact else "snap from two backward differences of a"
    ax.set_title(f"Fig. 8 (as implemented): jerk-derivative feedforward, {how}",
                 fontsize=c.fs(17), pad=6 * c.s)
    return ax
