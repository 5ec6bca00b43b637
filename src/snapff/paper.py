"""The paper's example reproduced on the reference axis: every number it claims, next to
snapff's, and every figure (Figs. 2-9), as ``snapff reproduce`` writes them.

:func:`reproduce` runs the example once (the feedforward variants of
:func:`snapff.compare.compare`, a simulated "measured" machine, the frequency responses) and
returns a :class:`Reproduction`: ``numbers`` (what goes into results.json), ``claims`` (each
figure's claim from the paper beside snapff's number) and one matplotlib figure per paper
figure. The paper's own figures are not copied: each is drawn from snapff's results, in the
paper's line styles where its captions name them (thin, thick, dashed).
"""

from __future__ import annotations

import base64
import html
import io
import json
import warnings
from dataclasses import asdict, dataclass
from pathlib import Path

import numpy as np

from .analysis import (SETTLING_BAND, error_spectrum, feedforward_inverse, ideal_feedforward, plant_frf,
                       residual_dynamics, residual_low_frequency)
from .compare import Comparison, compare
from .config import MEMORY_ARRAYS, AxisConfig, reference_axis
from .errors import InputError, SnapffError, SnapffWarning
from ._output import OutputFolder, pyplot_agg
from .feedforward import SnapFeedforward, feedforward_signals, inverse_expansion, predicted_open_loop_error
from .identify import identify_demo
from .inversion import dominant_mode
from .simulate import simulate
from .tuning import MACHINE_ERRORS, carry_demo, other_moves
from .tuning import demo as tuning_demo

__all__ = ["reproduce", "Reproduction", "Claim", "MACHINE", "FIGURES", "PAPER", "SIGNIFICANT"]

#: The paper's own numbers, as it states them, and how closely a claim must come to them:
#: the rounding of the figure as printed (one significant figure of "approximately 500 nm"
#: and of "6 dB", two of "80 Hz" and of "-280 dB"). A claim about one of these holds when
#: snapff's number rounds to the paper's.
PAPER = {
    "open_loop_peak": {"value": 500e-9, "within": 50e-9, "unit": "m", "text": "approximately 500 nm (eq. 6)"},
    "crossover_hz": {"value": 80.0, "within": 0.5, "unit": "Hz", "text": "0 dB crossing at 80 Hz"},
    "sensitivity_peak_db": {"value": 6.0, "within": 0.5, "unit": "dB", "text": "6 dB S peak"},
    "residual_db": {"value": -280.0, "within": 5.0, "unit": "dB", "text": "-280 dB in low frequency regions"},
}

#: When the paper's practice of designing delta from a measured FRF (Fig. 4) holds on the
#: simulated machine: the machine's own m and eq. 10 delta lie within this many standard
#: deviations of what the measurement gives -- the uncertainty the tool states is the one that
#: covers the truth (2 sigma: 95 % for a calibrated estimate).
IDENTIFIED_WITHIN_SIGMA = 2.0

#: What "significantly" means where the paper says no number ("the servo error is reduced
#: significantly", "a significant improvement of low frequency tracking"): an order of
#: magnitude, the least change that an engineer reading a log-scale error plot (the paper's
#: Figs. 5 and 6) would not call a refinement.
SIGNIFICANT = 10.0


def _near(key: str, value: float) -> bool:
    """Whether ``value`` rounds to the paper's number ``PAPER[key]``."""
    p = PAPER[key]
    return abs(value - p["value"]) <= p["within"]

#: How the simulated "measured" machine of Fig. 2 differs from the model: every mode
#: frequency -15 %, damping doubled, and 1 nm RMS sensor noise. Its mass is the model's: the
#: paper's practice tunes the acceleration feedforward (the mass) first, and with PD feedback
#: alone a mass error shows as a constant error during the acceleration that hides the rest.
MACHINE = {"mass": 1.0, "freq": 0.85, "damping": 2.0, "noise_std": 1e-9, "seed": 7}

#: The figures, by file stem, with the paper's caption (shortened).
FIGURES = {
    "fig2": "Fig. 2. Servo error during the point-to-point move with acceleration feedforward and PD",
    "fig3": "Fig. 3. Spectrum of the reference (scaled) and frequency response of the plant",
    "fig4": "Fig. 4. Ideal additive feedforward F* and its approximation delta s^2",
    "identification": "Fig. 4 from the machine: its FRF measured in closed loop, m and delta fitted through "
                      "the zero-order hold",
    "fig5": "Fig. 5. Area A: reaching constant velocity",
    "fig6": "Fig. 6. Spectrum of the open-loop servo error, acceleration vs jerk-derivative feedforward",
    "fig7": "Fig. 7. Residual dynamics e_o / r'', delta and the low-frequency effect of F^trunc",
    "fig8": "Fig. 8. The discrete implementation of jerk-derivative feedforward, as snapff runs it",
    "fig9": "Fig. 9. Plant and inverses of the feedforward controllers",
    "tuning": "Section V. Tuning m and delta on the machine from its servo errors",
    "carry": "Beyond the paper: friction terms tuned beside m and delta, and gains that carry to other moves",
}

THIN, THICK = 0.9, 2.2          # the paper's "solid thin" and "solid thick"


@dataclass(frozen=True)
class Claim:
    """One statement of the paper beside snapff's number.

    Attributes
    ----------
    figure : str
        Where the paper makes it ("fig5", "eq. 6", ...).
    paper : str
        What the paper says.
    snapff : str
        What snapff finds, with its number.
    holds : bool
        Whether snapff's number supports the claim.
    """

    figure: str
    paper: str
    snapff: str
    holds: bool


@dataclass(frozen=True, eq=False)
class Reproduction:
    """What :func:`reproduce` found.

    Attributes
    ----------
    config : AxisConfig
    comparison : Comparison
        Every feedforward variant on the axis's move.
    numbers : dict
        Every number, SI units (results.json).
    claims : list of Claim
    figures : dict of str to matplotlib Figure
        By file stem (:data:`FIGURES`).
    """

    config: AxisConfig
    comparison: Comparison
    numbers: dict
    claims: list
    figures: dict

    def results(self) -> dict:
        """results.json: every number, and each claim with snapff's number."""
        return {**self.numbers, "claims": [asdict(c) for c in self.claims]}

    def write(self, folder, *, dpi: int = 150) -> list:
        """Write figN.png, results.json and report.html into ``folder`` (made if missing),
        whole or not at all: other files in it stay, and on failure the old ones stay as they
        were. Returns the paths written.

        Parameters
        ----------
        folder : str or Path
            The folder.
        dpi : int
            Resolution of the PNGs.
        """
        with OutputFolder(folder, field="folder") as out:
            names = self.write_files(out.tmp, dpi=dpi)
        return [Path(folder) / n for n in names]

    def write_files(self, folder: Path, *, dpi: int = 150) -> list:
        """Write the report's files into the existing (new, empty) ``folder`` directly;
        returns their names. :meth:`write` is the safe way to write them."""
        import matplotlib.pyplot as plt

        names, pngs = [], {}
        for name, fig in self.figures.items():
            buf = io.BytesIO()
            fig.savefig(buf, format="png", dpi=dpi)
            pngs[name] = buf.getvalue()
            (folder / f"{name}.png").write_bytes(pngs[name])
            names.append(f"{name}.png")
            plt.close(fig)
        (folder / "results.json").write_text(json.dumps(self.results(), indent=2) + "\n")
        (folder / "report.html").write_text(_html(self, pngs), encoding="utf-8")
        return names + ["results.json", "report.html"]


def _freqs(ts: float, n: int = 2000) -> np.ndarray:
    return np.logspace(0, np.log10(0.5 / ts), n)


def _area_a(run) -> tuple[float, float]:
    """Area A of Fig. 2 [s from the start of the move]: from the start of the last jerk
    phase of the acceleration to 25 ms into the constant velocity."""
    phases = run.profile.phase_samples
    mid = len(phases) // 2
    ts = run.config.ts
    end_acc = sum(phases[:mid]) * ts
    last_jerk = sum(phases[: max(mid - 3, 0)]) * ts if run.profile.order == 4 else sum(phases[: mid - 1]) * ts
    return last_jerk - 5e-3, end_acc + 25e-3


def _machine_run(cfg: AxisConfig, acc_run) -> np.ndarray:
    """The servo error [m] of the acceleration feedforward designed on the model, applied
    to the machine of :data:`MACHINE`."""
    machine = cfg.plant.scaled(MACHINE["mass"], MACHINE["freq"], MACHINE["damping"])
    opts = cfg.simulation.options()
    opts.update(noise_std=MACHINE["noise_std"], seed=MACHINE["seed"])
    sig = acc_run.signals
    with warnings.catch_warnings():  # its modes move, as a machine's do: the notes are the model's
        warnings.simplefilter("ignore", SnapffWarning)
        res = simulate(machine, acc_run.controller, sig.reference, sig.force, **opts)
    return res.aligned_errors(cfg.simulation.delay)[0]


def _machine_text() -> str:
    """The tuning demonstration's machine, in words (tuning.MACHINE_ERRORS)."""
    e = MACHINE_ERRORS
    return (f"mass x {e['mass']:g}, mode frequencies x {e['freq']:g}, damping x {e['damping']:g}, "
            f"{e['noise_std'] * 1e9:g} nm noise")


def reproduce(config: AxisConfig | None = None, *, band: float = SETTLING_BAND, progress=None) -> Reproduction:
    """Run the paper's example and draw its figures.

    Parameters
    ----------
    config : AxisConfig, optional
        The axis (default :func:`reference_axis`). Its move should be the paper's Table I
        for the claims to be the paper's.
    band : float
        Settling band [m] (default 10 nm).
    progress : callable, optional
        Called as ``progress(step, total, what)`` before each step.

    Returns
    -------
    Reproduction
    """
    pyplot_agg()
    cfg = reference_axis() if config is None else config
    cfg.check_memory("snapff reproduce", MEMORY_ARRAYS["reproduce"])
    cfg.check_tuning()                      # the report tunes m and delta on a simulated machine
    if not cfg.plant.modes:
        raise InputError(f"{cfg.name or 'the axis'}: plant.modes is empty; the paper's example needs at least "
                         "one flexible mode (its subject is what they leave)")
    steps = ["simulating every feedforward"] + [f"drawing {k}" for k in FIGURES]
    tell = progress or (lambda *_: None)
    tell(0, len(steps), steps[0])
    cmp = compare(cfg, band=band)
    measured = _machine_run(cfg, cmp.runs["acceleration"])
    numbers, claims = _numbers(cfg, cmp, measured)
    try:
        tuned = tuning_demo(cfg.plant, cmp.runs["acceleration"].controller, cmp.runs["acceleration"].profile,
                            pre=cfg.setpoint.pre_samples, post=cfg.setpoint.post_samples)
    except SnapffError as exc:   # not the user's trace: the demonstration's own simulated machine
        raise InputError(f"{cfg.name or 'the axis'}: the report's tuning demonstration (snapff's simulated machine, "
                         f"{_machine_text()}, tuned from the model) cannot run on this axis: the tuner refused "
                         f"its own simulated trial ({exc}); the axis's other results are unaffected") from None
    numbers["tuning"], claim = _tuning_numbers(tuned)
    claims.append(claim)
    ident = identify_demo(cfg)
    numbers["identification"], claim = _identification_numbers(ident)
    claims.append(claim)
    sp = cfg.setpoint
    moves = other_moves(sp.distance, sp.v_max, sp.a_max, sp.j_max, sp.d_max, ts=cfg.ts)
    try:
        carried = carry_demo(cfg.plant, cmp.runs["acceleration"].controller, moves, friction=cfg.machine.friction(),
                             pre=sp.pre_samples, post=sp.post_samples)
    except SnapffError as exc:   # the demonstration's own simulated machine, as above
        raise InputError(f"{cfg.name or 'the axis'}: the report's demonstration of gains that carry (snapff's "
                         f"simulated machine with friction, tuned from the model) cannot run on this axis: the tuner "
                         f"refused its own simulated trial ({exc}); the axis's other results are unaffected") from None
    numbers["carry"], claim = _carry_numbers(carried)
    claims.append(claim)
    extra = {"fig2": measured, "tuning": tuned, "identification": ident,   # what a figure needs beyond the comparison
             "carry": carried}
    draw = {"fig2": _fig2, "fig3": _fig3, "fig4": _fig4, "fig5": _fig5, "fig6": _fig6, "fig7": _fig7,
            "fig8": _fig8, "fig9": _fig9, "tuning": _tuning_figure, "identification": _identification_figure,
            "carry": _carry_figure}
    figures = {}
    for i, name in enumerate(FIGURES, start=1):
        tell(i, len(steps), steps[i])
        figures[name] = draw[name](cfg, cmp, numbers, extra.get(name))
    tell(len(steps), len(steps), "done")
    return Reproduction(cfg, cmp, numbers, claims, figures)


# -- the numbers ---------------------------------------------------------------------------

def _signed_peak(x: np.ndarray) -> float:
    return float(x[np.argmax(np.abs(x))])


def _numbers(cfg: AxisConfig, cmp: Comparison, mres) -> tuple[dict, list]:
    plant, ts = cfg.plant, cfg.ts
    acc, snap = cmp.runs["acceleration"], cmp.runs["snap"]
    s = cmp.summaries
    m, delta, _ = inverse_expansion(plant)
    a_max = cfg.setpoint.a_max
    eq6 = -plant.mass * plant.compliance * a_max          # eq. 6 with its sign: -(sum k_i / w_i^2) a
    eo = acc.open_loop_error[acc.signals.move]
    a_move = acc.signals.acceleration[acc.signals.move]
    k_peak = int(np.argmax(np.abs(eo)))
    margins = acc.controller.margins
    lf_acc = residual_low_frequency(plant, "acceleration", 1.0)
    lf_snap = residual_low_frequency(plant, "snap", 1.0)
    lf_trunc = residual_low_frequency(plant, "trunc", 1.0)
    ratio_ol = s["acceleration"].peak_open_loop_error_during_motion / s["snap"].peak_open_loop_error_during_motion
    ratio_cl = s["acceleration"].peak_servo_error_during_motion / s["snap"].peak_servo_error_during_motion
    numbers = {
        "axis": cfg.name,
        "plant": {"mass": plant.mass, "modes": [{"freq_hz": md.freq_hz, "damping": md.damping, "gain": md.gain}
                                                 for md in plant.modes]},
        "ts": ts,
        "move": {"order": acc.profile.order, "samples": acc.profile.total_samples,
                 "time": acc.profile.total_time, "phase_samples": list(acc.profile.phase_samples),
                 "distance": cfg.setpoint.distance, "v_max": cfg.setpoint.v_max, "a_max": a_max,
                 "j_max": cfg.setpoint.j_max, "d_max": cfg.setpoint.d_max},
        "feedback": margins.as_dict(),
        "eq6": {
            "predicted_open_loop_error": eq6,
            "predicted_magnitude": predicted_open_loop_error(plant, a_max),
            "simulated_peak_open_loop_error": _signed_peak(eo),
            "acceleration_at_that_sample": float(a_move[k_peak]),
            "relative_difference": abs(abs(_signed_peak(eo)) - abs(eq6)) / abs(eq6),
            "sign_note": ("e_o / r'' = -sum k_i / (s^2 + 2 zeta_i w_i s + w_i^2) with e = r - y: eq. 5 as printed "
                          "drops the minus; the open-loop error is opposite to the acceleration for a "
                          "collocated first mode (k_1 > 0)"),
        },
        "eq10_snap_gain": delta,
        "mass": m,
        "ratios": {"open_loop_acceleration_over_snap": ratio_ol, "closed_loop_acceleration_over_snap": ratio_cl},
        "variants": cmp.as_dict()["variants"],
        "settling_band": cmp.band,
        "samples_after_move": cmp.samples_after_move,
        "low_frequency_residual": {
            "freq_hz": 1.0,
            "acceleration_db": lf_acc["db"], "snap_db": lf_snap["db"], "trunc_db": lf_trunc["db"],
            "snap_leading_power": lf_snap.get("leading_power"),
            "paper_snap_db": -280.0,
            "why_different": ("with damped modes the residual after snap feedforward is -m G'(0) s, first "
                              "order in s (a +20 dB/decade slope set by the modal damping), so it has no "
                              "flat level; the paper's -280 dB flat level is not reachable with zeta = "
                              f"{plant.modes[0].damping:g}; undamped modes would leave the s^2 term"),
        },
        "trunc_mode_hz": dominant_mode(plant).freq_hz,
        "machine": {**MACHINE, "peak_servo_error_during_motion": float(np.max(np.abs(mres[acc.signals.move])))},
    }
    sa, ss = s["acceleration"], s["snap"]
    crossover, peak_db = margins.crossover_hz, margins.sensitivity_peak_db

    cruise = acc.signals.cruise
    cruise_samples = 0 if cruise is None else cruise.stop - cruise.start

    def ms(t, window_samples):  # a window of fewer than 4 samples gives no settling time
        if t is not None:
            return f"{t * 1e3:.2f} ms"
        return "no window (fewer than 4 samples)" if window_samples < 4 else "does not settle"

    settles = ss.settling_time is not None and (sa.settling_time is None or ss.settling_time < sa.settling_time)
    claims = [
        Claim("eq. 6", "maximum open-loop servo error during motion approximately 500 nm (a = 10 m/s^2)",
              f"simulated peak {_signed_peak(eo) * 1e9:.1f} nm, "
              f"{abs(_signed_peak(eo)) / PAPER['open_loop_peak']['value'] - 1:+.1%} from the paper's 500 nm; "
              f"eq. 6: {eq6 * 1e9:.1f} nm ({numbers['eq6']['relative_difference'] * 100:.2f} % from the simulation)",
              _near("open_loop_peak", abs(_signed_peak(eo)))),
        Claim("eq. 5", "e_o / r'' = +sum k_i / (s^2 + 2 zeta_i w_i s + w_i^2)",
              f"the sign is minus (e = r - y): at the peak e_o = {_signed_peak(eo) * 1e9:.1f} nm while "
              f"a = {a_move[k_peak]:.2f} m/s^2, opposite signs where sum k_i / w_i^2 > 0",
              bool(np.sign(_signed_peak(eo)) == np.sign(a_move[k_peak]) * np.sign(plant.compliance))),
        Claim("fig2", "PD feedback: 0 dB crossing at 80 Hz, 6 dB sensitivity peak",
              f"crossover {crossover:.2f} Hz, sensitivity peak {peak_db:.2f} dB ({peak_db - 6.0:+.2f} dB from the "
              "paper's 6 dB)",
              _near("crossover_hz", crossover) and _near("sensitivity_peak_db", peak_db)),
        Claim("fig5", "the servo error is reduced significantly (jerk-derivative vs acceleration feedforward)",
              f"peak servo error during motion {sa.peak_servo_error_during_motion * 1e9:.1f} nm -> "
              f"{ss.peak_servo_error_during_motion * 1e9:.1f} nm ({ratio_cl:.1f}x; significant: >= {SIGNIFICANT:g}x)",
              ratio_cl >= SIGNIFICANT),
        Claim("fig6", "jerk-derivative feedforward significantly improves low-frequency tracking",
              f"peak open-loop error {sa.peak_open_loop_error_during_motion * 1e9:.1f} nm -> "
              f"{ss.peak_open_loop_error_during_motion * 1e9:.1f} nm ({ratio_ol:.1f}x; significant: >= {SIGNIFICANT:g}x)",
              ratio_ol >= SIGNIFICANT),
        Claim("footnote 1", "residual errors in the jerk phases increase the settling time",
              f"settling to {cmp.band * 1e9:g} nm after the move: acceleration "
              f"{ms(sa.settling_time, cmp.samples_after_move)}, snap {ms(ss.settling_time, cmp.samples_after_move)}; "
              f"at constant velocity: acceleration {ms(sa.settling_time_after_acceleration, cruise_samples)}, "
              f"snap {ms(ss.settling_time_after_acceleration, cruise_samples)}",
              settles),
        Claim("fig7", "after jerk-derivative feedforward the residual dynamics are about -280 dB at low frequency",
              f"{lf_snap['db']:.0f} dB at 1 Hz, rising 20 dB/decade (damped modes: first order in s); "
              f"acceleration feedforward leaves {lf_acc['db']:.0f} dB (eq. 6), F^trunc {lf_trunc['db']:.0f} dB",
              _near("residual_db", lf_snap["db"])),
        Claim("fig9", "F^trunc compensates the inverted mode only; jerk-derivative feedforward all modes at "
              "low frequency",
              f"open-loop peak: F^trunc {s['trunc'].peak_open_loop_error_during_motion * 1e9:.1f} nm, snap "
              f"{ss.peak_open_loop_error_during_motion * 1e9:.1f} nm",
              ss.peak_open_loop_error_during_motion < s["trunc"].peak_open_loop_error_during_motion),
    ]
    return numbers, claims


def _tuning_numbers(run) -> tuple[dict, "Claim"]:
    m_opt, d_opt = run.optimum
    ran = [run.start] + [(st.mass, st.snap_gain) for st in run.steps[:-1]]
    trials = [{"trial": st.trial, "ran_with_mass": ran[i][0], "ran_with_snap_gain": ran[i][1],
               "peak_servo_error_during_motion": float(np.max(np.abs(run.errors[i][run.move]))),
               "next_mass": st.mass, "next_snap_gain": st.snap_gain, "next_mass_std": st.mass_std,
               "next_snap_gain_std": st.snap_gain_std, "converged": st.converged}
              for i, st in enumerate(run.steps)]
    third = run.steps[min(2, len(run.steps) - 1)]
    numbers = {"machine": {**MACHINE_ERRORS, "eq10_snap_gain": inverse_expansion(run.machine)[1]},
               "start": {"mass": run.start[0], "snap_gain": run.start[1]},
               "optimum": {"mass": m_opt, "snap_gain": d_opt}, "trials": trials}
    peak3, peak_opt = run.tuned_peak_errors[min(2, len(run.steps) - 1)], run.optimum_peak_error
    numbers["optimum"]["peak_servo_error_during_motion"] = peak_opt
    ok = peak3 <= 1.10 * peak_opt
    claim = Claim("tuning", "delta may be tuned online, monitoring the servo error, as the mass is tuned today",
                  f"on a machine with mass +5 %, modes -15 %, damping x2 and 1 nm noise, from the model's mass and "
                  f"delta = 0: after 3 trials m = {third.mass:.5f} kg ({third.mass / m_opt - 1:+.1e} from the "
                  f"machine's optimum), delta = {third.snap_gain:.4g} kg s^2 ({third.snap_gain / d_opt - 1:+.1e}), "
                  f"peak servo error {peak3 * 1e9:.1f} nm (optimum {peak_opt * 1e9:.1f} nm); the optimum delta is "
                  f"{d_opt / numbers['machine']['eq10_snap_gain'] - 1:+.1%} from the machine's eq. 10 value", ok)
    return numbers, claim


def _identification_numbers(ident) -> tuple[dict, "Claim"]:
    fit, frf = ident.fit, ident.frf
    numbers = ident.as_dict()
    m, d = numbers["machine"]["mass"], numbers["machine"]["snap_gain"]
    numbers["machine"]["scaled_from_model"] = "mass x1.04, modes x0.92, damping x1.5"
    k = IDENTIFIED_WITHIN_SIGMA
    ok = abs(fit.mass - m) <= k * fit.mass_std and abs(fit.snap_gain - d) <= k * fit.snap_gain_std
    claim = Claim("identification", "delta is designed from the measured FRF of the machine (Fig. 4)",
                  f"a {frf.freq_hz.size}-line multisine, {len(ident.measurement) * frf.ts:g} s in closed loop at "
                  f"1 nm noise, on a machine unlike the model: m = {fit.mass:.6g} +- {fit.mass_std:.2g} kg "
                  f"(the machine's {m:.6g}), delta = {fit.snap_gain:.5g} +- {fit.snap_gain_std:.2g} kg s^2 (its eq. 10 "
                  f"value {d:.5g}, the model's {numbers['model']['snap_gain']:.5g}); holds when both lie within "
                  f"{k:g} sigma", ok)
    return numbers, claim


#: A gain tuned on one move holds on another when the peak error there is within this
#: factor of that move's own optimum (of the same terms).
CARRIES_WITHIN = 1.5


def _carry_numbers(carried) -> tuple[dict, "Claim"]:
    numbers = {"friction": {"coulomb": carried.friction.coulomb, "viscous": carried.friction.viscous},
               "machine": {"mass": MACHINE_ERRORS["mass"], "freq": MACHINE_ERRORS["freq"],
                           "damping": MACHINE_ERRORS["damping"], "noise_std": 2e-9},
               "sets": {name: {"terms": list(carried.tuners[name].terms), "gains": carried.tuners[name].gains,
                               "moves": [{"move": r.move, "tuned_peak_error": r.tuned_peak,
                                          "optimum_peak_error": r.optimum_peak, "ratio": r.ratio} for r in rows]}
                        for name, rows in carried.rows.items()},
               "snap_gain": carried.delta_report()}
    names = list(carried.rows)
    two, fr = carried.rows[names[0]], carried.rows[names[-1]]
    worst = max(r.ratio for r in fr)
    against = [a.tuned_peak / b.optimum_peak for a, b in zip(two, fr)]
    ok = worst <= CARRIES_WITHIN
    claim = Claim("carry", "(beyond the paper, which assumes friction negligible or compensated otherwise) the "
                  "feedforward's gains, tuned on one move, hold on others",
                  f"on a machine with {carried.friction.coulomb:g} N Coulomb and {carried.friction.viscous:g} N s/m "
                  f"viscous friction, mass +5 %, modes -15 %, damping x2, 2 nm noise: velocity, Coulomb, m and delta "
                  f"tuned on the tuning move give within {worst:.2f}x of each of {len(fr)} moves' own optimum "
                  f"(holds within {CARRIES_WITHIN:g}x); the paper's two terms tuned on the same machine leave "
                  f"{min(against):.0f}-{max(against):.0f}x the friction terms' best", ok)
    return numbers, claim


def _carry_figure(cfg, cmp, numbers, carried):
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(11, 5.5))
    carried.plot(ax)
    fig.tight_layout()
    return fig


def _identification_figure(cfg, cmp, numbers, ident):
    import matplotlib.pyplot as plt

    return ident.plot(plt.figure(figsize=(10, 8)))


# -- the report ----------------------------------------------------------------------------

_CSS = """
body { font-family: sans-serif; max-width: 1100px; margin: 2em auto; padding: 0 1em; color: #222; }
h1 { font-size: 1.6em; } h2 { font-size: 1.2em; margin-top: 2em; border-bottom: 1px solid #ccc; }
table { border-collapse: collapse; margin: 1em 0; font-size: 0.92em; }
th, td { border: 1px solid #ccc; padding: 0.3em 0.6em; text-align: left; vertical-align: top; }
td.num { text-align: right; font-variant-numeric: tabular-nums; }
img { max-width: 100%; border: 1px solid #eee; }
.holds { color: #1a7f37; font-weight: bold; } .differs { color: #b35900; font-weight: bold; }
.claim { background: #f6f8fa; padding: 0.6em 1em; margin: 0.6em 0; }
.small { color: #666; font-size: 0.88em; }
"""


def _claim_html(c: Claim) -> str:
    mark = '<span class="holds">holds</span>' if c.holds else '<span class="differs">differs</span>'
    return (f'<div class="claim"><b>Paper ({html.escape(c.figure)}):</b> {html.escape(c.paper)}<br>'
            f'<b>snapff:</b> {html.escape(c.snapff)} &mdash; {mark}</div>')


def _html(rep: Reproduction, pngs: dict) -> str:
    n = rep.numbers
    by_figure: dict = {}
    for c in rep.claims:
        by_figure.setdefault(c.figure, []).append(c)
    rows = []
    for name, v in n["variants"].items():
        settle = (f"{v['settling_time'] * 1e3:.2f}" if v["settling_time"] is not None else
                  "no window" if n["samples_after_move"] < 4 else "does not settle")
        ratio = v["ratio_to_acceleration"]
        ol = v["peak_open_loop_error_during_motion"]
        rows.append(f"<tr><td>{html.escape(name)}</td><td class=num>{v['peak_servo_error_during_motion'] * 1e9:.1f}</td>"
                    f"<td class=num>{v['rms_servo_error'] * 1e9:.1f}</td>"
                    f"<td class=num>{'-' if ol is None else f'{ol * 1e9:.1f}'}</td><td class=num>{settle}</td>"
                    f"<td class=num>{v['peak_force']:.1f}</td>"
                    f"<td class=num>{'-' if ratio is None else f'{ratio:.3g}x'}</td></tr>")
    general = [c for key in ("eq. 6", "eq. 5", "footnote 1") for c in by_figure.get(key, [])]
    modes = ", ".join(f"{md['freq_hz']:g}" for md in n["plant"]["modes"])
    parts = [f"<!DOCTYPE html><html lang=en><head><meta charset=utf-8>"
             f"<title>snapff: the paper reproduced on {html.escape(n['axis'])}</title><style>{_CSS}</style></head><body>",
             f"<h1>Jerk derivative feedforward, reproduced</h1>",
             f"<p>Boerlage, Tousain and Steinbuch, <i>Jerk derivative feedforward control for motion systems</i>: "
             f"its example on the axis <b>{html.escape(n['axis'])}</b> (m = {n['plant']['mass']:g} kg, modes at "
             f"{modes} Hz, T<sub>s</sub> = {n['ts'] * 1e3:g} ms), "
             f"the Table I move ({n['move']['samples']} samples, order {n['move']['order']}). Every number below is "
             f"in results.json beside this page; every figure is drawn by snapff from its own results.</p>",
             "<h2>The paper's numbers</h2>", *(_claim_html(c) for c in general),
             f"<p>&delta; from eq. 10: {n['eq10_snap_gain']:.4g} kg s&sup2;. Settling band {n['settling_band'] * 1e9:g} nm.</p>",
             "<table><tr><th>feedforward</th><th>peak in motion [nm]</th><th>RMS [nm]</th><th>open-loop peak [nm]</th>"
             "<th>settling after the move [ms]</th><th>peak force [N]</th><th>acceleration / this</th></tr>",
             *rows, "</table>"]
    for name, caption in FIGURES.items():
        b64 = base64.b64encode(pngs[name]).decode("ascii")
        parts.append(f"<h2>{html.escape(caption)}</h2>")
        parts.extend(_claim_html(c) for c in by_figure.get(name, []))
        if name == "fig7":
            parts.append(f"<p class=small>Why it differs: {html.escape(n['low_frequency_residual']['why_different'])}.</p>")
        parts.append(f'<img src="data:image/png;base64,{b64}" alt="{html.escape(caption)}">')
    parts.append("<p class=small>Written by snapff reproduce. Self-contained: no network, figures embedded.</p>"
                 "</body></html>\n")
    return "\n".join(parts)


# -- the figures ---------------------------------------------------------------------------

def _finish(fig, ax, xlabel, ylabel, title, legend="lower left", log=False):
    """Labels, grid and legend of one of the figures; returns the figure."""
    ax.set_xlabel(xlabel)
    ax.set_ylabel(ylabel)
    ax.set_title(title)
    ax.grid(True, which="both" if log else "major", alpha=0.3)
    ax.legend(loc=legend, fontsize=9)
    fig.tight_layout()
    return fig


def _ms_axis(run):
    return (np.arange(run.servo_error.size) - run.signals.move.start) * run.config.ts * 1e3


def _fig2(cfg, cmp, numbers, machine):
    import matplotlib.pyplot as plt
    from matplotlib.patches import Rectangle

    acc = cmp.runs["acceleration"]
    mres = machine          # the "measured" machine's servo error
    t = _ms_axis(acc)
    fig, ax = plt.subplots(figsize=(10, 6))
    ax.plot(t, mres * 1e9, "k-", lw=THICK,
            label="\"measured\": a simulated machine that differs from the model "
                  "(modes -15 %, damping x2, 1 nm noise; mass tuned)")
    ax.plot(t, acc.servo_error * 1e9, "k-", lw=THIN, label="simulated: the model")
    a = acc.signals.acceleration
    scale = np.max(np.abs(acc.servo_error)) / np.max(np.abs(a))
    ax.plot(t, a * scale * 1e9, "k--", lw=THIN, label=f"acceleration of the reference, scaled ({scale * 1e9:.3g} nm per m/s²)")
    t0, t1 = (x * 1e3 for x in _area_a(acc))
    lim = 1.15 * max(np.max(np.abs(mres)), np.max(np.abs(acc.servo_error))) * 1e9
    ax.add_patch(Rectangle((t0, -lim * 0.95), t1 - t0, 1.9 * lim, fill=False, ls=":", lw=1.2))
    ax.text(t0 + 1, lim * 0.85, "A", fontsize=13, fontweight="bold", va="top")
    ax.set_xlim(-20, acc.profile.total_time * 1e3 + 60)
    ax.set_ylim(-lim, lim)
    ax.set_xlabel("time from the start of the move [ms]")
    ax.set_ylabel("servo error [nm]")
    ax.set_title("Fig. 2: servo error, acceleration feedforward and PD at "
                 f"{numbers['feedback']['crossover_hz']:.0f} Hz (Table I move)")
    ax.grid(True, alpha=0.3)
    ax.legend(loc="upper center", bbox_to_anchor=(0.5, -0.13), fontsize=9, frameon=False)
    fig.tight_layout()
    return fig


def _fig3(cfg, cmp, numbers, machine):
    import matplotlib.pyplot as plt

    run = cmp.runs["acceleration"]
    spec = run.profile.spectrum()
    f = _freqs(cfg.ts)
    p = np.abs(plant_frf(cfg.plant, f))
    keep = (spec.freq_hz >= f[0]) & (spec.freq_hz <= f[-1])
    ref = spec.position[keep]
    scale = p[0] / np.interp(f[0], spec.freq_hz[keep], ref)
    fig, ax = plt.subplots(figsize=(9, 5))
    ax.loglog(f, p, "k-", lw=THICK, label="plant |P(j2πf)| [m/N]")
    ax.loglog(spec.freq_hz[keep], ref * scale, "k-", lw=THIN,
              label=f"reference position spectrum |R(f)| [m/Hz], scaled x{scale:.3g}")
    for md in cfg.plant.modes:
        if md.freq_hz <= f[-1]:
            ax.axvline(md.freq_hz, color="0.6", lw=0.8, ls=":")
    ax.set_ylim(np.min(p) * 1e-4, np.max(p) * 10)   # the spectrum's notches go far below
    return _finish(fig, ax, "frequency [Hz]", "magnitude",
                   "Fig. 3: the reference's energy lies far below the plant's modes (dotted)", "upper right", log=True)


def _fig4(cfg, cmp, numbers, machine):
    import matplotlib.pyplot as plt

    f = _freqs(cfg.ts)
    s = 2j * np.pi * f
    fstar = ideal_feedforward(cfg.plant, f)
    delta = numbers["eq10_snap_gain"]
    approx = delta * s * s
    fig, (ax1, ax2) = plt.subplots(2, 1, sharex=True, figsize=(9, 6.5))
    ax1.loglog(f, np.abs(fstar), "k-", lw=THIN, label="F* = P⁻¹/s² − m (eq. 8)")
    ax1.loglog(f, np.abs(approx), "k--", lw=THICK, label=f"δ s², δ = {delta:.4g} kg s² (eq. 10)")
    ax1.set_ylabel("|F*| [kg]")
    ax1.legend(loc="upper left", fontsize=9)
    ax2.semilogx(f, np.degrees(np.unwrap(np.angle(fstar))), "k-", lw=THIN)
    ax2.semilogx(f, np.degrees(np.unwrap(np.angle(approx))), "k--", lw=THICK)
    ax2.set_ylabel("phase [deg]")
    ax2.set_yticks([-360, -270, -180, -90, 0, 90])
    ax2.set_xlabel("frequency [Hz]")
    ax1.set_title("Fig. 4: ideal additive feedforward and its low-frequency approximation")
    for ax in (ax1, ax2):
        ax.grid(True, which="both", alpha=0.3)
    fig.tight_layout()
    return fig


def _fig5(cfg, cmp, numbers, machine):
    import matplotlib.pyplot as plt

    acc, snap = cmp.runs["acceleration"], cmp.runs["snap"]
    t0, t1 = _area_a(acc)
    t = _ms_axis(acc)
    win = (t >= t0 * 1e3) & (t <= t1 * 1e3)
    eo = acc.open_loop_error
    scale = np.max(np.abs(acc.servo_error[win])) / np.max(np.abs(eo[win]))
    fig, ax = plt.subplots(figsize=(9, 5))
    ax.plot(t[win], eo[win] * scale * 1e9, "k--", lw=THIN, label=f"open-loop error, acceleration FF, scaled x{scale:.2f}")
    ax.plot(t[win], acc.servo_error[win] * 1e9, "k-", lw=THIN, label="servo error, acceleration feedforward")
    ts_ = _ms_axis(snap)
    win_s = (ts_ >= t0 * 1e3) & (ts_ <= t1 * 1e3)
    ax.plot(ts_[win_s], snap.servo_error[win_s] * 1e9, "k-", lw=THICK, label="servo error, jerk-derivative (snap) feedforward")
    end_acc = sum(acc.profile.phase_samples[: len(acc.profile.phase_samples) // 2]) * cfg.ts * 1e3
    ax.axvline(end_acc, color="0.5", lw=0.8, ls=":")
    ax.text(end_acc, ax.get_ylim()[1] * 0.92, " constant velocity", color="0.4", fontsize=8)
    r = numbers["ratios"]["closed_loop_acceleration_over_snap"]
    return _finish(fig, ax, "time from the start of the move [ms]", "servo error [nm]",
                   f"Fig. 5: area A, reaching constant velocity (peak servo error {r:.1f}x smaller with snap)",
                   "lower right")


def _fig6(cfg, cmp, numbers, machine):
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(9, 5))
    for name, lw, color, label in (("acceleration", THIN, "k", "acceleration feedforward"),
                                   ("snap", THICK, "tab:red", "jerk-derivative (snap) feedforward: far lower below "
                                    "200 Hz, at the price of more near the modes")):
        run = cmp.runs[name]
        sp = error_spectrum(run.open_loop_error[run.signals.move], cfg.ts)
        ax.loglog(sp.freq_hz, sp.amplitude, "-", color=color, lw=lw, label=label, alpha=0.85)
    ax.set_xlim(1, 0.5 / cfg.ts)
    ax.set_ylim(ax.get_ylim()[1] * 1e-6, None)
    return _finish(fig, ax, "frequency [Hz]", "|E_o(f)| [m/Hz]",
                   "Fig. 6: spectrum of the open-loop servo error during the move", "upper right", log=True)


def _fig7(cfg, cmp, numbers, machine):
    import matplotlib.pyplot as plt

    f = _freqs(cfg.ts)
    plant = cfg.plant
    fig, ax = plt.subplots(figsize=(9, 5.5))
    ax.loglog(f, np.abs(residual_dynamics(plant, f, "acceleration")), "k-", lw=THIN,
              label="residual dynamics e_o/r'' with acceleration feedforward (eq. 5)")
    ax.loglog(f, np.full(f.shape, abs(numbers["eq10_snap_gain"] / numbers["mass"])), "k--", lw=THICK,
              label="|δ| / m: its low-frequency level (eq. 6)")
    ax.loglog(f, np.abs(residual_dynamics(plant, f, "trunc")), "k:", lw=1.4,
              label=f"with F^trunc ({numbers['trunc_mode_hz']:.0f} Hz mode inverted): the others remain")
    ax.loglog(f, np.abs(residual_dynamics(plant, f, "snap")), "0.5", lw=THIN,
              label="with snap feedforward: damping-limited, +20 dB/decade")
    return _finish(fig, ax, "frequency [Hz]", "|e_o / r''| [s²]",
                   "Fig. 7: residual dynamics from the reference acceleration", "lower right", log=True)


def _fig8(cfg, cmp, numbers, machine):
    from .figures import draw_fig8

    ff = SnapFeedforward(numbers["mass"], numbers["eq10_snap_gain"], cfg.ts,
                         snap_source=cfg.feedforward.snap_source, measurement_delay=cfg.simulation.delay)
    return draw_fig8(ff).figure


def _tuning_figure(cfg, cmp, numbers, run):
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(10, 5.5))
    run.plot(ax)
    fig.tight_layout()
    return fig


def _fig9(cfg, cmp, numbers, machine):
    import matplotlib.pyplot as plt

    f = _freqs(cfg.ts)
    plant = cfg.plant
    fig, ax = plt.subplots(figsize=(9, 5.5))
    ax.loglog(f, np.abs(plant_frf(plant, f)), "k-", lw=THIN, label="plant P")
    ax.loglog(f, np.abs(feedforward_inverse(plant, f, "trunc")), "k--", lw=THIN,
              label=f"1 / F^trunc (mode inversion, {numbers['trunc_mode_hz']:.0f} Hz)")
    ax.loglog(f, np.abs(feedforward_inverse(plant, f, "snap")), "k-", lw=THICK,
              label="1 / (m s² + δ s⁴) (jerk-derivative feedforward)")
    return _finish(fig, ax, "frequency [Hz]", "magnitude [m/N]",
                   "Fig. 9: plant and the inverses of the feedforward controllers", log=True)
