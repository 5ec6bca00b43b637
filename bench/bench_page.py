"""Update latency of `snapff page` in headless Chromium (offline, from file:): the Table I move on
the reference axis, one input changed at a time, as a user would (the input event).

Two times per change, medians and 90th percentiles over the changes:
- "to the result drawn": from the input event until the plan, the design, the three
  closed-loop simulations (none, acceleration, snap), the numbers and both plots are done
  (the handler's own time; uPlot draws synchronously);
- "to the next frame": from the input event until the next animation frame's callback after
  it, which is when the browser paints it (the frame clock adds up to one frame, 16.7 ms).
Changes of the crossover redesign the feedback (its 40000-point sensitivity peak); the
machine's and the move's keep the design.
"""

from __future__ import annotations

import os
import statistics
import sys
import tempfile
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent.parent / "tests"))

from browser import find_chromium, open_file, start_chromium  # noqa: E402

from snapff import cli  # noqa: E402

BUDGET_MS = 30.0
ROUNDS = 15

_CHANGE = """
const [id, value] = arguments;
const done = arguments[arguments.length - 1];
const el = document.getElementById(id);
const t0 = performance.now();
el.value = value;
el.dispatchEvent(new Event('input', {bubbles: true}));
const t1 = performance.now();
requestAnimationFrame(() => done([t1 - t0, performance.now() - t0, document.body.dataset.internalError || '',
                                  document.body.classList.contains('stale')]));
"""

# field -> the values it alternates between (each change is one real redesign or rerun)
CHANGES = {
    "crossover_hz": ["70", "80"],
    "mass_error": ["3", "0"],
    "freq_scale": ["0.85", "1"],
    "damping_scale": ["2", "1"],
    "d_max": ["5e5", "1e6"],
    "noise_nm": ["1", "0"],
}


def main():
    paths, reason = find_chromium()
    if paths is None:
        print(f"\nsnapff page latency: skipped ({reason})")
        return
    os.environ.setdefault("SE_OFFLINE", "true")
    with tempfile.TemporaryDirectory() as tmp:
        out = Path(tmp) / "page"
        if cli.main(["page", "--out", str(out)]) != 0:
            print("\nsnapff page latency: skipped (the page could not be written; see above)")
            return
        driver = start_chromium(*paths)
        try:
            open_file(driver, out / "index.html")
            driver.set_script_timeout(30)
            driver.execute_async_script("""
              const done = arguments[arguments.length - 1];
              (function wait() { if (document.body.dataset.ready) done(); else setTimeout(wait, 20); })();""")
            for field, values in CHANGES.items():  # warm the JIT
                for v in values:
                    driver.execute_async_script(_CHANGE, field, v)
            drawn, frame = {}, {}
            for _ in range(ROUNDS):
                for field, values in CHANGES.items():
                    for v in values:
                        t_draw, t_frame, err, stale = driver.execute_async_script(_CHANGE, field, v)
                        if err or stale:
                            raise SystemExit(f"the page refused {field} = {v}: {err or 'stale'}")
                        drawn.setdefault(field, []).append(t_draw)
                        frame.setdefault(field, []).append(t_frame)
        finally:
            driver.quit()

    def p90(xs):
        return sorted(xs)[int(0.9 * (len(xs) - 1))]

    print(f"\nsnapff page: update latency in headless Chromium, Table I move (3069 samples, 3 simulations "
          f"per change), {ROUNDS * 2} changes per field")
    print(f"  {'change':16s} {'to the result drawn [ms]':>26s} {'to the next frame [ms]':>24s}")
    print(f"  {'':16s} {'median':>12s} {'p90':>12s} {'median':>12s} {'p90':>10s}")
    for field in CHANGES:
        print(f"  {field:16s} {statistics.median(drawn[field]):12.2f} {p90(drawn[field]):12.2f} "
              f"{statistics.median(frame[field]):12.2f} {p90(frame[field]):10.2f}")
    every = [t for ts in drawn.values() for t in ts]
    frames = [t for ts in frame.values() for t in ts]
    worst = max(statistics.median(ts) for ts in drawn.values())
    worst_frame = max(statistics.median(ts) for ts in frame.values())
    print(f"  {'all':16s} {statistics.median(every):12.2f} {p90(every):12.2f} "
          f"{statistics.median(frames):12.2f} {p90(frames):10.2f}")
    verdict = "within" if worst_frame <= BUDGET_MS else "OVER"
    print(f"  slowest field's median: {worst:.2f} ms to the result drawn, {worst_frame:.2f} ms to the next frame: "
          f"{verdict} the {BUDGET_MS:.0f} ms budget")


if __name__ == "__main__":
    main()
