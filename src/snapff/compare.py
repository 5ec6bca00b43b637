"""Every feedforward on one axis and one move, side by side (``snapff compare``).

The variants are the feedforward kinds of :data:`snapff.feedforward.KINDS`, with snap
feedforward twice: through Fig. 8's backward differences ("snap") and with the planner's
exact snap ("snap_exact"). Each runs the axis file's whole job (plan, feedback, feedforward,
closed loop) and is summarised by the same numbers as ``snapff simulate``.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .analysis import SETTLING_BAND
from .config import MEMORY_ARRAYS, AxisConfig, AxisRun
from .checks import check_real, show
from .errors import InputError
from .plant import ModalPlant
from .simulate import Summary

__all__ = ["VARIANTS", "Comparison", "compare"]

#: Variant name -> (feedforward kind, snap source).
VARIANTS = {
    "none": ("none", "difference"),
    "acceleration": ("acceleration", "difference"),
    "snap": ("snap", "difference"),
    "snap_exact": ("snap", "exact"),
    "trunc": ("trunc", "difference"),
    "zpetc": ("zpetc", "difference"),
}

#: One colour per variant, the same in every plot.
COLORS = {"none": "0.45", "acceleration": "tab:blue", "snap": "tab:red", "snap_exact": "tab:orange",
          "trunc": "tab:green", "zpetc": "tab:purple"}

#: What each variant is, for tables and legends.
DESCRIPTIONS = {
    "none": "feedback only",
    "acceleration": "m a (eq. 3)",
    "snap": "m a + delta s, Fig. 8 differences",
    "snap_exact": "m a + delta s, planner's snap",
    "trunc": "truncated-mode inversion",
    "zpetc": "ZPETC of the discrete plant",
}


@dataclass(frozen=True, eq=False)
class Comparison:
    """The runs of :func:`compare`, by variant name (in :data:`VARIANTS` order).

    Attributes
    ----------
    config : AxisConfig
    runs : dict of str to AxisRun
    summaries : dict of str to Summary
    band : float
        Settling band [m].
    """

    config: AxisConfig
    runs: dict
    summaries: dict
    band: float

    def ratio_to_acceleration(self, name: str) -> float | None:
        """Peak servo error during motion with acceleration feedforward over this variant's
        (> 1: this variant's error is that many times smaller); None without the
        acceleration run.

        Parameters
        ----------
        name : str
            A variant of :attr:`runs`.
        """
        if "acceleration" not in self.summaries:
            return None
        return (self.summaries["acceleration"].peak_servo_error_during_motion
                / self.summaries[name].peak_servo_error_during_motion)

    @property
    def samples_after_move(self) -> int:
        """Samples recorded after the move: the window of the settling time (fewer than 4:
        no settling time is given, see :meth:`SimulationResult.summary`)."""
        record = self.runs[next(iter(self.runs))]
        return int(record.result.reference.size - record.signals.move.stop)

    def settling_text(self, name: str) -> str:
        """The settling time of a variant as the table shows it: milliseconds, "never" (still
        outside the band at the end of the run) or "no window" (fewer than 4 samples after
        the move).

        Parameters
        ----------
        name : str
            A variant of :attr:`runs`.
        """
        t = self.summaries[name].settling_time
        if t is not None:
            return f"{t * 1e3:.2f}"
        return "no window" if self.samples_after_move < 4 else "never"

    def as_dict(self) -> dict:
        """``{"axis": ..., "settling_band": ..., "samples_after_move": ..., "variants": {name:
        {summary keys..., "ratio_to_acceleration": ...}}}``, SI units, as ``snapff compare
        --json`` prints it."""
        return {"axis": self.config.name, "settling_band": self.band, "samples_after_move": self.samples_after_move,
                "variants": {name: {**s.as_dict(), "ratio_to_acceleration": self.ratio_to_acceleration(name)}
                             for name, s in self.summaries.items()}}

    def table(self) -> str:
        """One row per variant: peak in motion, RMS, open-loop peak, settling time, peak
        force and the ratio to acceleration feedforward."""
        n_after = self.samples_after_move
        after = n_after * self.config.ts
        no_window = n_after < 4
        head = (f"{'feedforward':14s} {'peak in motion':>14s} {'RMS':>9s} {'open loop':>10s} "
                f"{'settling':>9s} {'peak force':>10s} {'acc/this':>8s}")
        lines = [f"axis {self.config.name}: settling to {self.band * 1e9:g} nm after the move "
                 f"({after * 1e3:.0f} ms recorded)", head,
                 f"{'':14s} {'[nm]':>14s} {'[nm]':>9s} {'[nm]':>10s} {'[ms]':>9s} {'[N]':>10s} {'':>8s}"]
        for name, s in self.summaries.items():
            ol = "-" if s.peak_open_loop_error_during_motion is None else \
                f"{s.peak_open_loop_error_during_motion * 1e9:.1f}"
            settle = self.settling_text(name)
            ratio = self.ratio_to_acceleration(name)
            lines.append(f"{name:14s} {s.peak_servo_error_during_motion * 1e9:14.1f} {s.rms_servo_error * 1e9:9.1f} "
                         f"{ol:>10s} {settle:>9s} {s.peak_force:10.1f} "
                         f"{'-' if ratio is None else f'{ratio:.3g}x':>8s}")
        if no_window:
            lines.append(f"no window: {n_after} samples after the move, fewer than the 4 a settling time needs "
                         f"(raise post_samples in the axis file's [setpoint])")
        elif any(s.settling_time is None for s in self.summaries.values()):
            lines.append("never: still outside the band at the end of the run")
        return "\n".join(lines)

    def traces(self) -> tuple[list, str]:
        """(columns, CSV header): time, then each variant's reference, servo error,
        open-loop error and feedforward force."""
        runs = list(self.runs.items())
        cols = [runs[0][1].result.time]
        names = ["t [s]"]
        for name, run in runs:
            r = run.result
            cols += [r.reference, run.servo_error, run.open_loop_error, r.feedforward]
            names += [f"{name} reference [m]", f"{name} error [m]", f"{name} open_loop_error [m]",
                      f"{name} feedforward [N]"]
        return cols, ",".join(names)

    def plot(self):
        """Servo errors of every variant during the move (without feedback only's, a thousand
        times larger), and the settling after it: the largest |e| from each instant on,
        which crosses the band at the settling time. Returns the figure.
        """
        import matplotlib.pyplot as plt

        fig, (ax1, ax2) = plt.subplots(2, 1, figsize=(10, 8), gridspec_kw={"height_ratios": [3, 2]})
        first = next(iter(self.runs.values()))
        ts = self.config.ts
        end_ms = first.profile.total_samples * ts * 1e3
        for name, run in self.runs.items():
            r, sig = run.result, run.signals
            color = COLORS[name]
            width = 1.8 if name == "snap" else 1.0
            if name != "none":
                t = (np.arange(r.reference.size) - sig.move.start) * ts * 1e3
                ax1.plot(t, run.servo_error * 1e9, color=color, lw=width, label=name)
            tail = np.maximum.accumulate(np.abs(run.servo_error[sig.move.stop:])[::-1])[::-1]
            after = np.arange(tail.size) * ts * 1e3
            ax2.semilogy(after, np.maximum(tail, 1e-13) * 1e9, color=color, lw=width, label=name)
            settle = self.summaries[name].settling_time
            if settle is not None:
                ax2.plot(settle * 1e3, self.band * 1e9, "o", color=color, ms=5)
        ax1.set_xlim(-0.05 * end_ms, 1.25 * end_ms)
        ax1.axvspan(0, end_ms, color="0.93", zorder=0)
        ax1.set_xlabel("time from the start of the move [ms] (shaded: the move)")
        ax1.set_ylabel("servo error e [nm]")
        ax1.set_title(f"{self.config.name}: servo error by feedforward "
                      f"(feedback only: {self.summaries['none'].peak_servo_error_during_motion * 1e6:.0f} µm, "
                      "off this scale)" if "none" in self.summaries else
                      f"{self.config.name}: servo error by feedforward")
        ax1.legend(loc="lower center", fontsize=8)  # between the acceleration and the deceleration
        ax2.axhline(self.band * 1e9, color="k", ls=":", lw=1.0, label=f"band {self.band * 1e9:g} nm")
        ax2.set_xlim(0, 50)
        ax2.set_ylim(1e-3, None)
        ax2.set_xlabel("time after the end of the move [ms]")
        ax2.set_ylabel("max |e| from then on [nm]")
        ax2.set_title("settling: the dots mark the settling times")
        ax2.legend(loc="upper right", fontsize=8, ncol=4)
        for ax in (ax1, ax2):
            ax.grid(True, alpha=0.3)
        fig.tight_layout()
        return fig


def compare(config: AxisConfig, variants=None, *, band: float = SETTLING_BAND) -> Comparison:
    """Run the axis with each feedforward variant and summarise each run.

    Parameters
    ----------
    config : AxisConfig
        The axis (:func:`snapff.load_axis`).
    variants : sequence of str, optional
        Names of :data:`VARIANTS` (default all, in that order, but "snap_exact" for a
        3rd-order move, whose planner snap is zero, and "trunc" for a plant without modes).
    band : float
        Settling band [m], > 0.

    Returns
    -------
    Comparison
    """
    if not isinstance(config, AxisConfig):
        raise InputError(f"config = {show(config)} is not an AxisConfig (load one with snapff.load_axis)")
    band = check_real("band", band, lo=0, lo_open=True, unit="m")
    config.check_memory("snapff compare", MEMORY_ARRAYS["compare"])
    if variants is None:
        names = list(VARIANTS)
        if config.setpoint.d_max is None:
            names.remove("snap_exact")   # a 3rd-order move: the planner's snap is 0, "snap" covers it
        if isinstance(config.plant, ModalPlant) and not config.plant.modes:
            names.remove("trunc")        # no mode to invert
    else:
        names = list(variants)
    for name in names:
        if name not in VARIANTS:
            raise InputError(f"variants contains {name!r}; allowed: {', '.join(VARIANTS)}")
    if not names:
        raise InputError(f"variants is empty; name at least one of {', '.join(VARIANTS)}")
    runs: dict[str, AxisRun] = {}
    summaries: dict[str, Summary] = {}
    for name in names:
        kind, source = VARIANTS[name]
        runs[name] = config.run(kind, source)
        summaries[name] = runs[name].summary(band)
    return Comparison(config, runs, summaries, band)
