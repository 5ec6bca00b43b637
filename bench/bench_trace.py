"""read_trace of a 1e7-row trace (time, reference, error; 17 digits, as write_trace writes):
seconds and peak memory, against numpy's own reader (np.loadtxt) on the same file. Each
reader in a fresh process (its peak RSS is its own); medians of 3."""

from __future__ import annotations

import os
import statistics
import subprocess
import sys
import tempfile

ROWS = int(float(os.environ.get("SNAPFF_BENCH_TRACE_ROWS", "1e7")))

READ = {
    "snapff.read_trace": ("import snapff", "tr = snapff.read_trace(PATH)"),
    "np.loadtxt": ("import numpy as np", "a = np.loadtxt(PATH, delimiter=',', skiprows=2)"),
}

# peak RSS from /proc (VmHWM: this process's own; getrusage's maxrss can carry the parent's)
PROBE = """
import time
def hwm():
    return next(int(l.split()[1]) * 1024 for l in open("/proc/self/status") if l.startswith("VmHWM"))
{imports}
PATH = {path!r}
base = hwm()
t0 = time.perf_counter()
{read}
t = time.perf_counter() - t0
print(t, hwm() - base)
"""


def main():
    import numpy as np
    import snapff

    with tempfile.TemporaryDirectory() as d:
        path = os.path.join(d, "trace.csv")
        t = np.arange(ROWS) * 2.5e-4
        snapff.write_trace(path, snapff.Trace(t, 0.04 * (1 - np.cos(t)), 1e-9 * np.sin(7 * t)))
        data = 3 * ROWS * 8
        print(f"\nread_trace: {ROWS:.0e} rows x 3 columns ({os.path.getsize(path) / 1e6:.0f} MB of text, "
              f"{data / 1e6:.0f} MB of data); median of 3 fresh processes")
        print(f"  {'reader':20s} {'seconds':>8s} {'peak RSS beyond import':>24s} {'x data':>7s}")
        times = {}
        for label, (imports, read) in READ.items():
            probe = PROBE.format(imports=imports, path=path, read=read)
            runs = [subprocess.run([sys.executable, "-c", probe], capture_output=True, text=True,
                                   check=True).stdout.split() for _ in range(3)]
            sec = statistics.median(float(r[0]) for r in runs)
            rss = statistics.median(int(r[1]) for r in runs)
            times[label] = sec
            print(f"  {label:20s} {sec:8.2f} {rss / 1e6:21.0f} MB {rss / data:7.2f}")
        print(f"  read_trace is {times['np.loadtxt'] / times['snapff.read_trace']:.1f}x faster than np.loadtxt")


if __name__ == "__main__":
    main()
