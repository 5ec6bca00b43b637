"""The tuning bench in the browser (``snapff page``): one self-contained ``index.html``.

The page holds everything it needs inline, since a page opened from ``file:`` may not fetch
other files: snapff's C core compiled to WebAssembly (with the page's shim,
``web/snapff_page.c``) as base64, uPlot's script and style (bundled at build time from the npm
registry, its MIT license in the page's head), the page's own script, and the axis as JSON.
Nothing is fetched when it runs. The assets are built with the package (``web/build.sh``,
run by CMake) and installed in ``snapff/web/``; where the WebAssembly toolchain was missing
at build time, ``snapff/web/UNAVAILABLE`` says so and :func:`page_html` raises with it.
"""

from __future__ import annotations

import base64
import json
import re
from importlib import resources
from pathlib import Path

from . import __version__, _core, messages
from .config import RULES, AxisConfig
from .errors import InputError, SnapffError
from .plant import ModalPlant

__all__ = ["PageUnavailable", "page_html", "write_page", "assets_unavailable", "PAGE_KINDS", "PAGE_MAX_MODES"]

#: The feedforward kinds the page runs (an axis file's trunc or zpetc opens as snap).
PAGE_KINDS = ("none", "acceleration", "snap")
#: Most flexible modes the page's shim holds (web/page_limits.h, through the binding).
PAGE_MAX_MODES = _core.PAGE_MAX_MODES
#: Longest measurement delay [samples]: the core's SF_MAX_DELAY, as everywhere.
PAGE_MAX_DELAY = _core.MAX_DELAY

_ASSETS = ("snapff_page.wasm", "uPlot.iife.min.js", "uPlot.min.css", "uPlot.LICENSE", "uPlot.VERSION")


class PageUnavailable(SnapffError):
    """The page's assets (WebAssembly, uPlot) were not built with this installation."""


def _web():
    return resources.files("snapff").joinpath("web")


def assets_unavailable() -> str | None:
    """Why this installation cannot write the page, or None when it can.

    Returns
    -------
    str or None
        The reason (a tool that was missing when the package was built), or None.
    """
    web = _web()
    flag = web.joinpath("UNAVAILABLE")
    if flag.is_file():
        return ("this snapff was built without the page's WebAssembly: " + flag.read_text(encoding="utf-8").strip()
                + " (install it, e.g. scripts/ensure-system.sh, then reinstall snapff)")
    missing = [name for name in _ASSETS if not web.joinpath(name).is_file()]
    if missing:
        return (f"this snapff was built without the page's assets ({', '.join(missing)} missing from "
                f"{web}): reinstall snapff with clang for wasm32 and npm available (scripts/ensure-system.sh)")
    return None


def _axis_json(cfg: AxisConfig) -> dict:
    """The axis as the page's script reads it: the model, the fixed settings and the defaults
    of every input."""
    plant = cfg.plant
    if not isinstance(plant, ModalPlant):
        raise InputError("the page needs a modal plant (an axis file's [plant]); got "
                         f"{type(plant).__name__}")
    if len(plant.modes) > PAGE_MAX_MODES:
        raise InputError(f"plant.modes has {len(plant.modes)} modes; the page holds at most {PAGE_MAX_MODES}")
    if cfg.simulation.delay > PAGE_MAX_DELAY:
        raise InputError(f"simulation.delay = {cfg.simulation.delay} is out of range for the page: must be "
                         f"<= {PAGE_MAX_DELAY} [samples]")
    if cfg.feedback.integrator_hz is not None:
        raise InputError("the page designs the paper's PD: this axis file's feedback.integrator_hz (a PID) would "
                         "make its numbers differ from snapff simulate's (remove it for the page)")
    m, delta = cfg.feedforward_gains()
    fb, sp, ff, sim, mc = cfg.feedback, cfg.setpoint, cfg.feedforward, cfg.simulation, cfg.machine
    return {
        "name": cfg.name or "axis",
        "ts": cfg.ts,
        "plant": {"mass": plant.mass,
                  "modes": [{"freq_hz": md.freq_hz, "damping": md.damping, "gain": md.gain} for md in plant.modes]},
        "feedback": {"crossover_hz": fb.crossover_hz, "lead_ratio": fb.lead_ratio, "lowpass_hz": fb.lowpass_hz,
                     "lowpass_damping": fb.lowpass_damping, "max_sensitivity_db": fb.max_sensitivity_db},
        "setpoint": {"distance": sp.distance, "v_max": sp.v_max, "a_max": sp.a_max, "j_max": sp.j_max,
                     "d_max": sp.d_max, "pre_samples": sp.pre_samples, "post_samples": sp.post_samples},
        "feedforward": {"kind": ff.kind if ff.kind in PAGE_KINDS else "snap", "snap_source": ff.snap_source,
                        "mass": m, "snap_gain": delta, "viscous": ff.viscous, "coulomb": ff.coulomb,
                        "jerk_gain": ff.jerk_gain, "offset": ff.offset, "coulomb_velocity": ff.coulomb_velocity},
        "simulation": {"delay": sim.delay, "noise_std": sim.noise_std, "seed": sim.seed,
                       "quantization": sim.quantization, "force_limit": sim.force_limit},
        "machine": {"mass_scale": mc.mass_scale, "freq_scale": mc.freq_scale, "damping_scale": mc.damping_scale,
                    "coulomb": mc.coulomb, "viscous": mc.viscous, "stribeck": mc.stribeck,
                    "stribeck_velocity": mc.stribeck_velocity},
        "core": {"max_delay": _core.MAX_DELAY, "max_modes": PAGE_MAX_MODES},
        # the ranges load_axis checks and the words it refuses with: page.js checks by them
        "rules": {key: {**rule, "unit": rule.get("unit", ""), "allowed": messages.allowed(
            **{k: v for k, v in rule.items() if k != "unit"})} for key, rule in RULES.items()},
        "messages": messages.TEMPLATES,
    }


def _inline_json(data) -> str:
    # inside <script>: no "</" may appear, and no U+2028/2029 line separators
    text = json.dumps(data, allow_nan=True)
    return text.replace("<", "\\u003c").replace("\u2028", "\\u2028").replace("\u2029", "\\u2029")


def _inline_script(text: str) -> str:
    if "</script" in text.lower():
        raise PageUnavailable("a bundled script contains '</script' and cannot be inlined")
    return text


def page_html(cfg: AxisConfig) -> str:
    """The page of an axis: one HTML document with everything inline.

    Parameters
    ----------
    cfg : AxisConfig
        The axis (:func:`snapff.load_axis`); its [plant] is the model, its other sections the
        page's starting settings.

    Returns
    -------
    str
        The HTML text of ``index.html``.

    Raises
    ------
    PageUnavailable
        This installation was built without the page's WebAssembly or uPlot.
    InputError
        An axis the page cannot hold (more than 8 modes, a delay above 62 samples).
    """
    if not isinstance(cfg, AxisConfig):
        raise InputError(f"cfg = {cfg!r:.60} is not a snapff.AxisConfig (load one with snapff.load_axis)")
    reason = assets_unavailable()
    if reason:
        raise PageUnavailable(reason)
    web = _web()
    read = lambda name: web.joinpath(name).read_text(encoding="utf-8")  # noqa: E731
    wasm = base64.b64encode(web.joinpath("snapff_page.wasm").read_bytes()).decode("ascii")
    license_text = read("uPlot.LICENSE").replace("--", "- -").strip()
    parts = {
        "__AXIS_NAME__": _escape(cfg.name or "axis"),
        "__SNAPFF_VERSION__": __version__,
        "__UPLOT_VERSION__": read("uPlot.VERSION").strip(),
        "__UPLOT_LICENSE__": license_text,
        "/*__UPLOT_CSS__*/": read("uPlot.min.css"),
        "/*__PAGE_CSS__*/": read("page.css"),
        "__AXIS_JSON__": _inline_json(_axis_json(cfg)),
        "__WASM_BASE64__": wasm,
        "/*__UPLOT_JS__*/": _inline_script(read("uPlot.iife.min.js")),
        "/*__PAGE_JS__*/": _inline_script(read("page.js")),
    }
    template = read("page.html")
    missing = [key for key in parts if key not in template]
    if missing:
        raise PageUnavailable(f"the page template has no {', '.join(missing)}: the installation is inconsistent")
    # one pass over the template alone: nothing inserted is searched again
    return re.sub("|".join(re.escape(k) for k in parts), lambda m: parts[m.group()], template)


def _escape(text: str) -> str:
    return text.replace("&", "&amp;").replace("<", "&lt;").replace(">", "&gt;").replace('"', "&quot;")


def write_page(cfg: AxisConfig, folder) -> Path:
    """Write ``index.html`` of an axis into an existing folder.

    Parameters
    ----------
    cfg : AxisConfig
        The axis.
    folder : str or Path
        An existing folder.

    Returns
    -------
    Path
        The written ``index.html``.
    """
    path = Path(folder) / "index.html"
    path.write_text(page_html(cfg), encoding="utf-8")
    return path
