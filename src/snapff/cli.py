"""The ``snapff`` command line: a thin layer over the public functions.

Bad input exits with code 2 and one line on stderr; output files are written whole or
not at all.
"""

from __future__ import annotations

import argparse
import contextlib
import json
import math
import os
import sys
import warnings
from pathlib import Path

import numpy as np

from . import __version__
from .analysis import SETTLING_BAND
from .config import MEMORY_ARRAYS, load_axis
from .errors import SnapffError, SnapffWarning
from .feedforward import KINDS, SIGN_NOTE, TERMS
from .fit import fit_frf
from .frf import read_frf
from ._output import OutputFolder, OutputSet, pyplot_agg
from .setpoint import SwitchedProfile, plan

__all__ = ["main"]


class _UsageError(SnapffError):
    """A command line argparse refused; ``prog`` is the (sub)command it belongs to."""

    def __init__(self, message: str, prog: str = "snapff"):
        super().__init__(message)
        self.prog = prog


class _Parser(argparse.ArgumentParser):
    def error(self, message):  # one line, exit 2, no usage dump
        raise _UsageError(message, self.prog)


class _Outputs(OutputSet):
    """The files one command writes (``--csv``, ``--plot``): checked before any work is done
    and committed together once all are written (``_output``'s rules: a failure leaves
    none of them, a link is followed, a FIFO or device is written through)."""

    def __init__(self, csv: str | None = None, plot: str | None = None):
        super().__init__()
        for field, path in (("--csv", csv), ("--plot", plot)):
            if path is not None:
                self.declare(path, field=field)
        if plot is not None:
            pyplot_agg()
            from matplotlib.figure import Figure

            fmt = Path(plot).suffix[1:].lower()
            formats = Figure().canvas.get_supported_filetypes()
            if fmt not in formats:
                raise _UsageError(f"cannot write {plot}: unknown plot format {fmt or '(no suffix)'!r} "
                                  f"(allowed: {', '.join(sorted(formats))})")

    def csv(self, path: str, columns, header: str) -> None:
        self.write(path, lambda f: np.savetxt(f, np.column_stack(columns), delimiter=",", header=header,
                                              comments="", fmt="%.17g"))

    def figure(self, path: str, fig, dpi: int) -> None:
        import matplotlib.pyplot as plt

        try:
            self.write(path, lambda f: fig.savefig(f, dpi=dpi, format=Path(path).suffix[1:].lower()), text=False)
        finally:
            plt.close(fig)


def _band(args) -> float:
    band = SETTLING_BAND if args.settling_band is None else args.settling_band
    if not (0 < band < float("inf")):
        raise _UsageError(f"--settling-band = {band!r} is out of range: must be finite and > 0 [m]")
    return band


def _settling_text(t, recorded_s) -> str:
    return f"{t * 1e3:.2f} ms" if t is not None else f"not within the {recorded_s * 1e3:.0f} ms recorded"


def _switch_number(option: str, text: str, field: str, value: str, unit: str) -> float:
    """One number of --retarget / --stop, finite, or the option's one-line error."""
    try:
        x = float(value)
    except ValueError:
        x = None
    if x is None or not np.isfinite(x):
        raise _UsageError(f"{option} {text}: {field} = {value!r} is not a finite number [{unit}]", "snapff simulate")
    return x


def _switched(args, cfg):
    """(the axis file's move retargeted (--retarget T:POSITION) or stopped (--stop T) at the
    sample nearest T, T), or (None, None) without either option."""
    option, text = ("--retarget", args.retarget) if args.retarget is not None else ("--stop", args.stop)
    if text is None:
        return None, None
    if option == "--retarget":
        parts = text.split(":")
        if len(parts) != 2:
            raise _UsageError(f"--retarget {text}: give T:POSITION, the time [s] from the start of the move and the "
                              "new target position [m], e.g. 0.1:0.05", "snapff simulate")
        t, target = (_switch_number(option, text, f, v, u) for f, v, u in zip(("T", "POSITION"), parts, ("s", "m")))
    else:
        t, target = _switch_number(option, text, "T", text, "s"), None
    sp, ts = cfg.setpoint, cfg.ts
    prof = sp.profile(ts)
    nearest, last = t / ts + 0.5, prof.total_samples - 1      # the nearest sample is floor(nearest): halves up
    if not 1 <= nearest < last + 1:
        raise _UsageError(f"{option} {text}: T = {t!r} s is outside the move: it must round to one of its samples "
                          f"1 .. {last}, T from {0.5 * ts:g} to below {(last + 0.5) * ts:g} s (T is rounded to the "
                          f"nearest sample of ts = {ts:g} s)", "snapff simulate")
    k = math.floor(nearest)
    try:
        if target is None:
            return prof.stop_at(k, sp.v_max, sp.a_max, sp.j_max, sp.d_max), t
        return prof.retarget(k, target, sp.v_max, sp.a_max, sp.j_max, sp.d_max), t
    except SnapffError as exc:      # the planner's refusal, with the option it came from
        raise _UsageError(f"{option} {text}: {exc}", "snapff simulate") from None


def _switch_text(run) -> str:
    """The summary's line on a retarget or stop: when, where to, and what the move became."""
    sw = run.profile
    old = sw.running
    where = f"retarget to {sw.target:.6g} m" if sw.kind == "retarget" else f"stop (at rest at {sw.target:.6g} m)"
    return (f"  {where} at {sw.switch_time * 1e3:.2f} ms (sample {sw.switch}): the move of {old.total_samples} "
            f"samples ({old.total_time * 1e3:.2f} ms) to {old.target:.6g} m becomes {sw.total_samples} samples "
            f"({sw.total_time * 1e3:.2f} ms)")


def _simulate(args) -> int:
    outputs = _Outputs(args.csv, args.plot)
    cfg = load_axis(args.axis)
    switch, requested_time = _switched(args, cfg)
    run = cfg.run(args.feedforward, profile=switch)
    res, prof, ctrl = run.result, run.profile, run.controller
    kind = run.signals.kind
    summary = {"axis": cfg.name, "samples": int(res.reference.size), "ts": cfg.ts,
               "feedforward": kind, "move_time": prof.total_time,
               "move_samples": prof.total_samples, "profile_order": prof.order,
               **run.summary(_band(args)).as_dict(), "controller": ctrl.margins.as_dict()}
    switched = prof.kind if isinstance(prof, SwitchedProfile) else None
    if switched:
        before, after = run.switch_peaks()
        summary["switch"] = {"kind": switched, "requested_time": requested_time,
                             "time": prof.switch_time, "sample": prof.switch, "target": prof.target,
                             "running_move_samples": prof.running.total_samples,
                             "peak_servo_error_during_motion_before": before,
                             "peak_servo_error_during_motion_after": after}
    with outputs:
        _simulate_files(args, outputs, cfg, run)
    if args.json:
        print(_json(summary))
    else:
        c = summary["controller"]
        print(f"axis {cfg.name}: {summary['samples']} samples at ts = {cfg.ts * 1e3:g} ms, "
              f"order-{prof.order} move of {prof.total_samples} samples ({prof.total_time * 1e3:.2f} ms), "
              f"{kind} feedforward")
        if switched:
            print(_switch_text(run))
        print(f"  feedback: crossover {c['crossover_hz']:.2f} Hz, sensitivity peak {c['sensitivity_peak_db']:.2f} dB, "
              f"phase margin {c['phase_margin_deg']:.1f} deg, gain margin {c['gain_margin_db']:.1f} dB")
        print(f"  peak open-loop error during motion {summary['peak_open_loop_error_during_motion'] * 1e9:.1f} nm")
        print(f"  peak servo error during motion     {summary['peak_servo_error_during_motion'] * 1e9:.1f} nm")
        if switched:
            sw = summary["switch"]
            print(f"    before the switch {sw['peak_servo_error_during_motion_before'] * 1e9:.1f} nm, "
                  f"from it on {sw['peak_servo_error_during_motion_after'] * 1e9:.1f} nm")
        print(f"  peak force {summary['peak_force']:.1f} N")
        recorded = (res.reference.size - run.signals.move.stop) * cfg.ts
        print(f"  settling to {summary['settling_band'] * 1e9:g} nm after the move: "
              f"{_settling_text(summary['settling_time'], recorded)}")
    return 0


def _compare(args) -> int:
    from .compare import compare

    band = _band(args)
    out = OutputFolder(args.out) if args.out is not None else contextlib.nullcontext()
    with out:
        cmp = compare(load_axis(args.axis), band=band)
        if args.out is not None:
            plt = pyplot_agg()

            cols, header = cmp.traces()
            np.savetxt(out.path("traces.csv"), np.column_stack(cols), delimiter=",", header=header,
                       comments="", fmt="%.17g")
            fig = cmp.plot()
            fig.savefig(out.path("compare.png"), dpi=120)
            plt.close(fig)
    if args.json:
        print(_json(cmp.as_dict()))
    else:
        print(cmp.table())
        if args.out is not None:
            print(f"wrote {args.out}/traces.csv and {args.out}/compare.png")
    return 0


class _Progress:
    """A one-line progress bar on stderr, for commands that take more than a second; off
    when stderr is not a terminal, or with --quiet."""

    def __init__(self, label: str, enabled: bool):
        self.label = label
        self.enabled = enabled and sys.stderr.isatty()

    def __call__(self, step: int, total: int, what: str) -> None:
        if not self.enabled:
            return
        width = 24
        done = width * step // max(total, 1)
        end = "\n" if step >= total else ""
        sys.stderr.write(f"\r{self.label} [{'#' * done}{'.' * (width - done)}] {step}/{total} {what:<34s}{end}")
        sys.stderr.flush()


def _reproduce(args) -> int:
    from .paper import reproduce

    out = OutputFolder(args.out) if args.out is not None else contextlib.nullcontext()
    band = _band(args)
    with out:
        cfg = _axis(args)
        rep = reproduce(cfg, band=band, progress=_Progress("snapff reproduce", not args.quiet))
        if args.out is not None:
            rep.write_files(out.tmp)
    if args.json:
        print(_json(rep.results()))
        return 0
    width = max(len(c.figure) for c in rep.claims)
    print(f"the paper's example on {cfg.name}:")
    for c in rep.claims:
        print(f"  {c.figure:<{width}s}  {'holds  ' if c.holds else 'differs'}  {c.snapff}")
    if args.out is not None:
        print(f"report: {Path(args.out) / 'report.html'} (figures fig2.png .. fig9.png, tuning.png, identification.png and carry.png, numbers in "
              "results.json)")
    return 0


def _tune(args) -> int:
    from .tuning import Tuner, _check_terms, carry_demo, demo, other_moves

    if args.demo == bool(args.trace):
        raise _UsageError("give --trace FILE (one or more) or --demo", "snapff tune")
    if args.trace and (args.plot or args.trials is not None):
        raise _UsageError("--plot and --trials go with --demo", "snapff tune")
    if args.demo and (args.mass is not None or args.snap_gain is not None or args.terms):
        raise _UsageError("--mass, --snap-gain and --terms go with --trace", "snapff tune")
    terms = ("acceleration", "snap")
    if args.terms:
        try:    # the Tuner's own check, with the option's name
            terms = _check_terms(tuple(t.strip() for t in args.terms.split(",")))
        except SnapffError as exc:
            raise _UsageError(f"--terms {args.terms!r}: {exc}", "snapff tune") from None
    cfg = _axis(args)
    cfg.check_tuning()
    trials = 5 if args.trials is None else args.trials
    cfg.check_memory("snapff tune", MEMORY_ARRAYS["tune"] + 5 * max(0, trials - 5))   # 5 arrays a trial
    plot = _Outputs(plot=args.plot) if args.plot else contextlib.nullcontext()
    ctrl, prof = cfg.controller(), cfg.setpoint.profile(cfg.ts)
    pre, post, delay = cfg.setpoint.pre_samples, cfg.setpoint.post_samples, cfg.simulation.delay
    with plot:
        if args.demo:
            run = demo(cfg.plant, ctrl, prof, pre=pre, post=post, delay=delay,
                       trials=trials)
            step = run.steps[-1]
            if args.plot:
                import matplotlib.pyplot as plt

                fig, ax = plt.subplots(figsize=(10, 5))
                run.plot(ax)
                fig.tight_layout()
                plot.figure(args.plot, fig, 120)
            report = run.table()
            sp = cfg.setpoint
            moves = other_moves(sp.distance, sp.v_max, sp.a_max, sp.j_max, sp.d_max, ts=cfg.ts)
            carried = carry_demo(cfg.plant, ctrl, moves, friction=cfg.machine.friction(), pre=pre, post=post,
                                 delay=delay, trials=max(trials, 8))
            report += "\n\n" + carried.table()
        else:
            held = {k: v for k, v in cfg.feedforward.gains(cfg.plant).items() if k not in ("acceleration", "snap")}
            tuner = Tuner(cfg.plant, ctrl, prof, pre=pre, post=post, delay=delay,
                          max_mass_offset=args.max_mass_offset, check_sign=not args.no_sign_check, terms=terms,
                          gains=held or None, coulomb_velocity=cfg.feedforward.coulomb_velocity)
            lines = []
            for path in args.trace:
                step, ran = _tune_trace(tuner, path, args)
                lines.append(f"{path}: ran with m = {ran[0]:.6g} kg, delta = {ran[1]:.6g} kg s^2 ({ran[2]}); "
                             f"peak measured error {step.measured_peak_error * 1e9:.1f} nm")
            report = "\n".join(lines)
    out = {"axis": cfg.name, **step.as_dict()}
    if args.demo:
        out["carry"] = {name: [{"move": r.move, "tuned_peak_error": r.tuned_peak, "optimum_peak_error": r.optimum_peak,
                                "ratio": r.ratio, "optimum": r.optimum} for r in rows]
                        for name, rows in carried.rows.items()}
    if args.json:
        print(_json(out))
        return 0
    print(report)
    print(f"mass      {step.mass:.6g} +- {step.mass_std:.2g} kg (+- from the sensor noise alone)")
    print(f"snap_gain {step.snap_gain:.6g} +- {step.snap_gain_std:.2g} kg s^2")
    for t in step.gains:
        if t not in ("acceleration", "snap"):
            print(f"{t:9s} {step.gains[t]:.6g} +- {step.gains_std[t]:.2g} {TERMS[t]}")
    print(f"predicted peak servo error during the move: {step.predicted_peak_error * 1e9:.1f} nm"
          f"{'; converged' if step.converged else ''}")
    return 0


def _tune_trace(tuner, path, args):
    """One recorded trial into the tuner (Tuner.update_trace: checked against the axis file's
    move); returns the step and (m, delta, where from)."""
    from .trace import read_trace

    tr = read_trace(path)
    try:
        return tuner.update_trace(tr, mass=args.mass, snap_gain=args.snap_gain)
    except SnapffError as exc:
        text = str(exc).replace("mass and snap_gain", "--mass and --snap-gain").replace(
            "a trace of this move", "this axis file's move")
        raise _UsageError(f"{path}: {text}") from None


def _page(args) -> int:
    from .page import PageUnavailable, page_html

    cfg = load_axis(args.axis) if args.axis else None
    if cfg is None:
        from .config import reference_axis
        cfg = reference_axis()
    try:
        html = page_html(cfg)        # before the folder: a refusal leaves nothing behind
    except PageUnavailable as exc:
        raise _UsageError(str(exc), "snapff page") from None
    with OutputFolder(args.out) as out:
        out.path("index.html").write_text(html, encoding="utf-8")
    print(f"wrote {Path(args.out) / 'index.html'} ({len(html.encode()) / 1024:.0f} kB; {cfg.name}): open it in a "
          "browser, from the file system (no server, no network)")
    return 0


def _simulate_files(args, outputs, cfg, run) -> None:
    res, ctrl = run.result, run.controller
    if args.csv:
        outputs.csv(args.csv, [res.time, res.reference, res.feedforward, res.error, res.measured_error, res.control,
                              res.output, res.open_loop_error],
                   "t [s],reference [m],feedforward [N],error [m],measured_error [m],control [N],"
                   "output [m],open_loop_error [m]")
    if args.plot:
        plt = pyplot_agg()

        sig = run.signals                     # time from the start of the move (the CSV's t is the run's)
        fig, ax = plt.subplots(figsize=(9, 4.5))
        res.plot(ax, time_origin=-sig.time[0])
        ax.set_xlabel("time from the start of the move [s]")
        ax2 = ax.twinx()
        ax2.plot(sig.time, sig.acceleration, color="0.6", lw=0.8)
        ax2.set_ylabel("reference acceleration [m/s²]", color="0.4")
        title = f"{cfg.name}: {sig.kind} feedforward, PD at {ctrl.margins.crossover_hz:.0f} Hz"
        sw = run.profile
        if isinstance(sw, SwitchedProfile):   # the planner's first sample of the new plan
            ax.axvline(sw.switch_time, color="C3", ls=":", lw=1.5, label=f"{sw.label} at {sw.switch_time * 1e3:.2f} ms")
            ax.legend(loc="best")
            title += f"; {sw.label} at {sw.switch_time * 1e3:.2f} ms"
        ax.set_title(title)
        fig.tight_layout()
        outputs.figure(args.plot, fig, 120)


def _plan(args) -> int:
    outputs = _Outputs(args.csv, args.plot)
    prof = plan(args.distance, args.v_max, args.a_max, args.j_max, args.d_max, ts=args.ts)
    with outputs:
        if args.csv:
            s = prof.sample(pre=args.pre, post=args.post)
            outputs.csv(args.csv, [s.time, s.position, s.velocity, s.acceleration, s.jerk, s.snap],
                        "t [s],pos [m],vel [m/s],acc [m/s^2],jerk [m/s^3],snap [m/s^4]")
        if args.plot:
            outputs.figure(args.plot, prof.plot(pre=args.pre, post=args.post), 110)
    d = prof.as_dict()
    if args.json:
        print(_json(d))
    else:
        print(f"order {d['order']}: {d['total_samples']} samples = {d['total_time'] * 1e3:.3f} ms; "
              f"phases {d['phase_samples']}")
        peaks = [f"v {d['peak_velocity']:.6g} m/s", f"a {d['peak_acceleration']:.6g} m/s^2"]
        if d["peak_jerk"] is not None:
            peaks.append(f"j {d['peak_jerk']:.6g} m/s^3")
        if d["peak_snap"] is not None:
            peaks.append(f"d {d['peak_snap']:.6g} m/s^4")
        print("peaks: " + ", ".join(peaks) + f"; final position {d['final_position']!r} m")
    return 0


def _design(args) -> int:
    cfg = load_axis(args.axis)
    out = cfg.design()
    if args.json:
        print(_json(out))
        return 0
    gm = "none" if out["gain_margin_db"] is None else f"{out['gain_margin_db']:.1f} dB"
    print(f"axis {cfg.name}: mass {out['mass']:.6g} kg, snap gain {out['snap_gain']:.6g} kg s^2 "
          f"(predicted open-loop peak with acceleration feedforward {out['open_loop_peak_error_predicted'] * 1e9:.1f} nm "
          f"at {cfg.setpoint.a_max:g} m/s^2)")
    print(f"  feedback: crossover {out['crossover_hz']:.2f} Hz, sensitivity peak {out['sensitivity_peak_db']:.2f} dB, "
          f"phase margin {out['phase_margin_deg']:.1f} deg, gain margin {gm}")
    dl = out["delays_samples"]
    print(f"  Fig. 8 delays [samples]: position {dl['position_path']}, acceleration {dl['acceleration_path']}, "
          f"snap {dl['snap_path']} (snap from {out['snap_source']}; measurement delay {dl['measurement']})")
    other = {t: g for t, g in out["feedforward_terms"].items() if t not in ("acceleration", "snap") and g}
    if other:
        print("  other feedforward terms (at the acceleration's sample): "
              + ", ".join(f"{t} {g:.6g} {TERMS[t]}" for t, g in other.items()))
    if out["snap_gain"] < 0:
        print("  note: " + SIGN_NOTE)
    return 0


def _frf_fit(args) -> int:
    frf = read_frf(args.frf)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", SnapffWarning)  # reported as notes below
        fit = fit_frf(frf, None if args.band is None else tuple(args.band), method=args.method)
    out = fit.as_dict()
    out["sign_convention"] = "P^-1 = mass s^2 + snap_gain s^4 + ...; snap_gain < 0 for a collocated first mode"
    if args.json:
        print(_json(out))
    else:
        print(f"{args.frf}: mass {fit.mass:.6g} +- {fit.mass_std:.2g} kg, snap gain {fit.snap_gain:.6g} +- "
              f"{fit.snap_gain_std:.2g} kg s^2 ({fit.method} fit, {fit.band_hz[0]:g} .. {fit.band_hz[1]:g} Hz, "
              f"rms relative misfit {fit.rms_relative_error:.2g})")
        for fr, z, k in fit.modes:
            print(f"  mode {fr:9.2f} Hz  damping {z:.4f}  gain {k:+.4f}")
        for note in fit.notes:
            print("  note: " + note)
    return 0


def _excite(args) -> int:
    from .identify import axis_excitation

    cfg = _axis(args)
    exc = axis_excitation(cfg, seconds=args.seconds, rms=args.rms, band=None if args.band is None else tuple(args.band))
    with _Outputs(csv=args.out) as out:
        out.csv(args.out, [exc.time, exc.signal], "time [s],excitation [N]")
    print(f"wrote {args.out}: {exc.signal.size} samples at ts = {exc.ts:g} s, {exc.signal.size // exc.period} periods of "
          f"{exc.period * exc.ts:g} s, {exc.freq_hz.size} lines {exc.freq_hz[0]:g} .. {exc.freq_hz[-1]:g} Hz, peak "
          f"{np.max(np.abs(exc.signal)):.4g} N, rms {np.sqrt(np.mean(exc.signal ** 2)):.4g} N (crest factor "
          f"{exc.crest_factor:.2f}); add it at the plant input and record time, excitation, force and position")
    return 0


def _identify(args) -> int:
    from .frf import frf_text
    from .identify import identify_axis, identify_demo
    from .measurement import read_measurement

    if args.demo == bool(args.measurement):
        raise _UsageError("give a measurement CSV or --demo", "snapff identify")
    declared = {k: v for k, v in (("--frf-out", args.frf_out), ("--plot", args.plot)) if v}
    outputs = _Outputs(plot=args.plot)
    if args.frf_out:
        outputs.declare(args.frf_out, field="--frf-out")
    cfg = load_axis(args.axis) if args.axis else None
    band = None if args.band is None else tuple(args.band)
    with outputs:
        if args.demo:
            if cfg is None:
                from .config import reference_axis
                cfg = reference_axis()
            result = identify_demo(cfg, band=band)
        else:
            result = identify_axis(read_measurement(args.measurement), cfg, band=band)
        if args.frf_out:
            text = frf_text(result.frf)
            outputs.write(args.frf_out, lambda f: f.write(text))
        if args.plot:
            import matplotlib.pyplot as plt

            outputs.figure(args.plot, result.plot(plt.figure(figsize=(10, 8))), 120)
    out = result.as_dict()
    if args.json:
        print(_json(out))
        return 0
    fit, frf = result.fit, result.frf
    src = "the simulated machine (--demo)" if args.demo else args.measurement
    print(f"{src}: {frf.freq_hz.size} lines {fit.band_hz[0]:g} .. {fit.band_hz[1]:g} Hz, ts = {frf.ts:g} s, "
          f"delay {frf.delay}")
    print(f"mass      {fit.mass:.6g} +- {fit.mass_std:.2g} kg")
    print(f"snap_gain {fit.snap_gain:.6g} +- {fit.snap_gain_std:.2g} kg s^2")
    for name in ("machine", "model"):
        if name in out:
            print(f"  the {name}: mass {out[name]['mass']:.6g} kg, snap_gain {out[name]['snap_gain']:.6g} kg s^2")
    for fr, z, k in fit.modes:
        print(f"  mode {fr:9.2f} Hz  damping {z:.4f}  gain {k:+.4f}")
    print(f"rms relative misfit {fit.rms_relative_error:.2g}")
    for note in fit.notes:
        print("  note: " + note)
    for field, path in declared.items():
        print(f"wrote {path} ({field})")
    return 0


def _band_option(p) -> None:
    p.add_argument("--settling-band", type=float, metavar="M", help=f"settling band [m] (default {SETTLING_BAND:g})")


def _axis_argument(p) -> None:
    p.add_argument("axis", nargs="?", help="axis file (default: the reference axis shipped with snapff)")


def _axis(args):
    """The axis file named, or the packaged reference axis."""
    if args.axis:
        return load_axis(args.axis)
    from .config import reference_axis
    return reference_axis()


def _build_parser() -> argparse.ArgumentParser:
    p = _Parser(prog="snapff", description="Jerk-derivative (snap) feedforward toolkit for motion systems.")
    p.add_argument("--version", action="version", version=f"snapff {__version__}")
    sub = p.add_subparsers(dest="command", required=True, parser_class=_Parser)
    s = sub.add_parser("simulate", help="closed-loop simulation of an axis file (TOML)")
    s.add_argument("axis", help="axis file, e.g. examples/xy_table.toml")
    s.add_argument("--json", action="store_true", help="print the summary as one JSON object")
    s.add_argument("--csv", metavar="FILE", help="write the signals (with units in the header)")
    s.add_argument("--plot", metavar="FILE", help="write a plot of the servo error (PNG, SVG, PDF)")
    s.add_argument("--feedforward", choices=KINDS, help="feedforward kind instead of the file's")
    sw = s.add_mutually_exclusive_group()
    sw.add_argument("--retarget", metavar="T:POSITION",
                    help="at time T [s] of the move (rounded to the nearest sample) plan from its state there to "
                         "rest at POSITION [m], within the file's bounds")
    sw.add_argument("--stop", metavar="T", help="at time T [s] of the move (rounded to the nearest sample) stop as "
                                                "fast as the file's bounds allow")
    _band_option(s)
    s.set_defaults(run=_simulate)

    c = sub.add_parser("compare", help="every feedforward on the axis file's move, in one table")
    c.add_argument("axis", help="axis file, e.g. examples/xy_table.toml")
    c.add_argument("--json", action="store_true", help="print the comparison as one JSON object")
    c.add_argument("--out", metavar="DIR", help="write traces.csv and compare.png into DIR")
    _band_option(c)
    c.set_defaults(run=_compare)
    rp = sub.add_parser("reproduce", help="the paper's example: every figure, results.json and report.html")
    _axis_argument(rp)
    rp.add_argument("--out", metavar="DIR", help="write fig2.png .. fig9.png, tuning.png, identification.png, results.json, report.html into DIR")
    rp.add_argument("--json", action="store_true", help="print results.json to stdout")
    rp.add_argument("--quiet", action="store_true", help="no progress bar")
    _band_option(rp)
    rp.set_defaults(run=_reproduce)
    t = sub.add_parser("tune", help="mass and snap gain from measured servo errors (trace CSVs), or --demo")
    _axis_argument(t)
    t.add_argument("--trace", action="append", metavar="FILE",
                   help="a measured move (CSV: time [s], reference [m], error [m], optional feedforward [N]); "
                        "several: the trials in order")
    t.add_argument("--demo", action="store_true", help="tune against a simulated machine unlike the model")
    t.add_argument("--mass", type=float, help="with --trace, for traces without a feedforward column: m [kg] "
                   "they ran with")
    t.add_argument("--snap-gain", type=float, help="likewise delta [kg s^2] (0 for acceleration feedforward)")
    t.add_argument("--max-mass-offset", type=float, default=0.5, metavar="SHARE",
                   help="with --trace: how far the machine's mass may be from the model's before a trace is "
                        "refused as wrong (default 0.5: 50 %%)")
    t.add_argument("--no-sign-check", action="store_true",
                   help="with --trace: accept a machine delta of the other sign than eq. 10's (a machine whose "
                        "dominant mode is unlike the model's)")
    t.add_argument("--terms", metavar="T1,T2,...",
                   help="with --trace: the feedforward terms to tune, of velocity, coulomb, acceleration, jerk, snap, "
                        "offset (default acceleration,snap; others need the traces' feedforward column); the axis "
                        "file's [feedforward] gives the terms held")
    t.add_argument("--trials", type=int, help="trials of --demo (default 5)")
    t.add_argument("--plot", metavar="FILE", help="with --demo: the servo error of each trial")
    t.add_argument("--json", action="store_true", help="print one JSON object")
    t.set_defaults(run=_tune)
    pg = sub.add_parser("page", help="the tuning bench in the browser: one self-contained index.html")
    pg.add_argument("axis", nargs="?", help="axis file (default: the reference axis shipped with snapff)")
    pg.add_argument("--out", metavar="DIR", required=True, help="write index.html into DIR")
    pg.set_defaults(run=_page)
    d = sub.add_parser("design", help="feedback and feedforward design of an axis file (TOML)")
    d.add_argument("axis", help="axis file, e.g. examples/xy_table.toml")
    d.add_argument("--json", action="store_true", help="print one JSON object")
    d.set_defaults(run=_design)
    r = sub.add_parser("frf-fit", help="mass and snap gain from a measured FRF (CSV)")
    r.add_argument("frf", help="CSV: freq [Hz] and real/imag [m/N] or mag [m/N]/phase [deg]")
    r.add_argument("--band", type=float, nargs=2, metavar=("LO", "HI"), help="frequency band [Hz]")
    r.add_argument("--method", choices=("modal", "lowfreq"), default="modal", help="fit (default modal)")
    r.add_argument("--json", action="store_true", help="print one JSON object")
    r.set_defaults(run=_frf_fit)
    x = sub.add_parser("excite", help="a multisine excitation for an axis (CSV: time, excitation) to measure its FRF")
    _axis_argument(x)
    x.add_argument("--out", metavar="FILE", required=True, help="write the excitation CSV")
    x.add_argument("--seconds", type=float, default=20.0, help="record length [s] (default 20)")
    x.add_argument("--rms", type=float, help="rms [N] (default: a peak of 20 %% of simulation.force_limit, or of "
                   "the peak force of the axis's move)")
    x.add_argument("--band", type=float, nargs=2, metavar=("F1", "F2"), help="lines from F1 to F2 [Hz]")
    x.set_defaults(run=_excite)
    i = sub.add_parser("identify", help="m, delta and the modes from a closed-loop measurement (CSV), or --demo")
    i.add_argument("measurement", nargs="?", help="CSV: time, excitation [N], force [N], position [m]")
    i.add_argument("--axis", metavar="AXIS", help="axis file: its measurement delay and model (default: none)")
    i.add_argument("--demo", action="store_true", help="measure a simulated machine unlike the (reference) axis")
    i.add_argument("--band", type=float, nargs=2, metavar=("F1", "F2"), help="use the lines from F1 to F2 [Hz]")
    i.add_argument("--frf-out", metavar="FILE", help="write the measured FRF (CSV with ts, std, coherence)")
    i.add_argument("--plot", metavar="FILE", help="write the FRF, its uncertainty, the fit and the coherence")
    i.add_argument("--json", action="store_true", help="print one JSON object")
    i.set_defaults(run=_identify)
    q = sub.add_parser("plan", help="time-optimal point-to-point profile on the sample grid")
    q.add_argument("--distance", type=float, required=True, help="signed move [m]")
    q.add_argument("--v-max", type=float, required=True, help="velocity bound [m/s]")
    q.add_argument("--a-max", type=float, required=True, help="acceleration bound [m/s^2]")
    q.add_argument("--j-max", type=float, help="jerk bound [m/s^3]; omitted: 2nd order")
    q.add_argument("--d-max", type=float, help="snap bound [m/s^4]; omitted: 3rd order")
    q.add_argument("--ts", type=float, required=True, help="sample time [s]")
    q.add_argument("--json", action="store_true", help="print one JSON object")
    q.add_argument("--csv", metavar="FILE", help="write the sampled profile (units in the header)")
    q.add_argument("--plot", metavar="FILE", help="write a plot of the profile")
    q.add_argument("--pre", type=int, default=0, help="rest samples before the move in --csv/--plot")
    q.add_argument("--post", type=int, default=0, help="rest samples after the move in --csv/--plot")
    q.set_defaults(run=_plan)
    return p


def _json(obj) -> str:
    """The command's JSON; valid JSON always: a result that is not a finite number is an
    error here, never NaN or Infinity in the output."""
    try:
        return json.dumps(obj, indent=2, allow_nan=False)
    except ValueError:
        bad = [k for k, v in (obj.items() if isinstance(obj, dict) else ())
               if isinstance(v, float) and not np.isfinite(v)]
        raise SnapffError(f"a result is not a finite number ({', '.join(bad) or 'in a nested value'}): "
                          "not printed") from None


class _Notes:
    """Warnings during a command, each shown once, on stderr, after the command succeeded
    (on an error only the error's line is printed)."""

    def __init__(self):
        self.lines: list[str] = []

    def __call__(self, message, category, *_args, **_kwargs):
        kind = "note" if issubclass(category, SnapffWarning) else category.__name__
        line = f"snapff: {kind}: {message}"
        if line not in self.lines:
            self.lines.append(line)

    def show(self) -> None:
        for line in self.lines:
            print(line, file=sys.stderr)


def main(argv=None) -> int:
    """The command: exit code 0, or 2 with one line on stderr for bad input, or 128 + the
    signal's number (one line) when SIGINT or SIGTERM interrupted it (the console script
    ``snapff_cli.main`` installs the handler for SIGTERM before snapff is imported)."""
    parser = _build_parser()
    argv = sys.argv[1:] if argv is None else list(argv)
    if not argv:
        parser.print_usage(sys.stderr)
        return 2
    notes = _Notes()
    try:
        args = parser.parse_args(argv)
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", RuntimeWarning)  # numpy's notes; what matters is raised
            warnings.simplefilter("always", SnapffWarning)
            warnings.showwarning = notes
            rc = args.run(args)
        notes.show()
        return rc
    except SnapffError as exc:
        print(f"{getattr(exc, 'prog', 'snapff')}: error: {exc}", file=sys.stderr)
        return 2
    except MemoryError:
        print("snapff: error: out of memory (lower the sample count, or raise SNAPFF_MEMORY_LIMIT only "
              "if the machine has the memory)", file=sys.stderr)
        return 2
    except BrokenPipeError:  # pragma: no cover - the reader went away
        return 1
    except OSError as exc:  # a file that cannot be read or written
        where = f" {exc.filename}" if exc.filename else ""
        print(f"snapff: error: cannot use{where}: {exc.strerror or exc}", file=sys.stderr)
        return 2
    except KeyboardInterrupt as exc:   # Ctrl-C, or SIGTERM through snapff_cli's handler
        from snapff_cli import interrupted
        return interrupted(exc)


if __name__ == "__main__":  # pragma: no cover
    from snapff_cli import main as _entry
    sys.exit(_entry())
