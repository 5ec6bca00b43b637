"""The ``snapff`` command line: a thin layer over the public functions.

Bad input exits with code 2 and one line on stderr; output files are written whole or
not at all.
"""

from __future__ import annotations

import argparse
import json
import os
import sys
import tempfile
from pathlib import Path

import numpy as np

from .errors import SnapffError

__all__ = ["main"]


class _UsageError(SnapffError):
    pass


class _Parser(argparse.ArgumentParser):
    def error(self, message):  # one line, exit 2, no usage dump
        raise _UsageError(f"{self.prog}: {message}")


def _atomic_write(path: str, write) -> None:
    """Write through a temporary file in the same folder, then rename: no partial files."""
    target = Path(path)
    if target.parent and not target.parent.exists():
        raise _UsageError(f"cannot write {path}: folder {target.parent} does not exist")
    fd, tmp = tempfile.mkstemp(dir=target.parent or ".", prefix=f".{target.name}.", suffix=target.suffix)
    os.close(fd)
    try:
        write(tmp)
        umask = os.umask(0)
        os.umask(umask)
        os.chmod(tmp, 0o666 & ~umask)  # mkstemp makes 0600; a written file should not be private
        os.replace(tmp, target)
    except BaseException:
        if os.path.exists(tmp):
            os.unlink(tmp)
        raise


def _simulate(args) -> int:
    from .config import load_axis
    from .feedback import pd_lowpass
    from .setpoint import plan
    from .simulate import simulate, zoh_position

    cfg = load_axis(args.axis)
    fb = cfg.feedback
    ctrl = pd_lowpass(cfg.plant, fb["crossover_hz"], cfg.ts, lead_ratio=fb.get("lead_ratio", 3.0),
                      lowpass_hz=fb.get("lowpass_hz"), lowpass_damping=fb.get("lowpass_damping", 0.5),
                      delay=cfg.simulation.get("delay", 0), max_sensitivity_db=fb.get("max_sensitivity_db"))
    sp = cfg.setpoint
    prof = plan(sp["distance"], sp["v_max"], sp["a_max"], sp["j_max"], sp.get("d_max"), ts=cfg.ts)
    move = prof.sample(pre=sp.get("pre_samples", 100), post=sp.get("post_samples", 1000))
    # position reference through the ZOH double integrator of the acceleration (block I of
    # Fig. 8): the reference the plant can follow exactly under m a held over each sample
    reference = zoh_position(move.acceleration, cfg.ts)
    ff = cfg.plant.mass * move.acceleration if cfg.feedforward == "acceleration" else None
    sim = cfg.simulation
    res = simulate(cfg.plant, ctrl, reference, ff, delay=sim.get("delay", 0),
                   noise_std=sim.get("noise_std", 0.0), seed=sim.get("seed"),
                   quantization=sim.get("quantization"), force_limit=sim.get("force_limit"))
    motion = slice(move.move_start, move.move_start + prof.total_samples)
    summary = {
        "axis": cfg.name,
        "samples": int(res.time.size),
        "ts": cfg.ts,
        "feedforward": cfg.feedforward,
        "move_time": prof.total_time,
        "move_samples": prof.total_samples,
        "profile_order": prof.order,
        "peak_servo_error": float(np.max(np.abs(res.error))),
        "peak_servo_error_during_motion": float(np.max(np.abs(res.error[motion]))),
        "peak_open_loop_error_during_motion": float(np.max(np.abs(res.open_loop_error[motion]))),
        "rms_servo_error": float(np.sqrt(np.mean(res.error ** 2))),
        "peak_force": float(np.max(np.abs(res.control))),
        "controller": ctrl.margins.as_dict(),
    }
    if args.csv:
        cols = np.column_stack([res.time, res.reference, res.feedforward, res.error, res.measured_error,
                                res.control, res.output, res.open_loop_error])
        header = ("t [s],reference [m],feedforward [N],error [m],measured_error [m],control [N],"
                  "output [m],open_loop_error [m]")
        _atomic_write(args.csv, lambda p: np.savetxt(p, cols, delimiter=",", header=header, comments="",
                                                     fmt="%.17g"))
    if args.plot:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt

        fig, ax = plt.subplots(figsize=(9, 4.5))
        res.plot(ax)
        ax2 = ax.twinx()
        ax2.plot(res.time, move.acceleration, color="0.6", lw=0.8)
        ax2.set_ylabel("reference acceleration [m/s²]", color="0.4")
        ax.set_title(f"{cfg.name}: {cfg.feedforward} feedforward, PD at {ctrl.margins.crossover_hz:.0f} Hz")
        fig.tight_layout()
        _atomic_write(args.plot, lambda p: fig.savefig(p, dpi=120, format=Path(args.plot).suffix[1:] or "png"))
        plt.close(fig)
    if args.json:
        print(json.dumps(summary, indent=2))
    else:
        c = summary["controller"]
        print(f"axis {cfg.name}: {summary['samples']} samples at ts = {cfg.ts * 1e3:g} ms, "
              f"order-{prof.order} move of {prof.total_samples} samples ({prof.total_time * 1e3:.2f} ms), "
              f"{cfg.feedforward} feedforward")
        print(f"  feedback: crossover {c['crossover_hz']:.2f} Hz, sensitivity peak {c['sensitivity_peak_db']:.2f} dB, "
              f"phase margin {c['phase_margin_deg']:.1f} deg, gain margin {c['gain_margin_db']:.1f} dB")
        print(f"  peak open-loop error during motion {summary['peak_open_loop_error_during_motion'] * 1e9:.1f} nm")
        print(f"  peak servo error during motion     {summary['peak_servo_error_during_motion'] * 1e9:.1f} nm")
        print(f"  peak force {summary['peak_force']:.1f} N")
    return 0


def _plan(args) -> int:
    from .setpoint import plan

    prof = plan(args.distance, args.v_max, args.a_max, args.j_max, args.d_max, ts=args.ts)
    if args.csv:
        s = prof.sample(pre=args.pre, post=args.post)
        cols = np.column_stack([s.time, s.position, s.velocity, s.acceleration, s.jerk, s.snap])
        header = "t [s],pos [m],vel [m/s],acc [m/s^2],jerk [m/s^3],snap [m/s^4]"
        _atomic_write(args.csv, lambda p: np.savetxt(p, cols, delimiter=",", header=header, comments="",
                                                     fmt="%.17g"))
    if args.plot:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt

        fig = prof.plot(pre=args.pre, post=args.post)
        _atomic_write(args.plot, lambda p: fig.savefig(p, dpi=110, format=Path(args.plot).suffix[1:] or "png"))
        plt.close(fig)
    d = prof.as_dict()
    if args.json:
        print(json.dumps(d, indent=2))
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


def _build_parser() -> argparse.ArgumentParser:
    p = _Parser(prog="snapff", description="Jerk-derivative (snap) feedforward toolkit for motion systems.")
    sub = p.add_subparsers(dest="command", required=True, parser_class=_Parser)
    s = sub.add_parser("simulate", help="closed-loop simulation of an axis file (TOML)")
    s.add_argument("axis", help="axis file, e.g. examples/xy_table.toml")
    s.add_argument("--json", action="store_true", help="print the summary as one JSON object")
    s.add_argument("--csv", metavar="FILE", help="write the signals (with units in the header)")
    s.add_argument("--plot", metavar="FILE", help="write a plot of the servo error (PNG, SVG, PDF)")
    s.set_defaults(run=_simulate)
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


def main(argv=None) -> int:
    try:
        args = _build_parser().parse_args(argv)
        return args.run(args)
    except SnapffError as exc:
        print(f"snapff: error: {exc}".replace("snapff: error: snapff", "snapff"), file=sys.stderr)
        return 2
    except BrokenPipeError:  # pragma: no cover
        return 1


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
