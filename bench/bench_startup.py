"""Start-up time: `import snapff` and `snapff --help` in fresh interpreters, against
`import numpy` (what any numeric script pays) and `import scipy.signal` (what snapff would
pay if it loaded scipy at import). Medians of 7 fresh processes each."""

from __future__ import annotations

import os
import statistics
import subprocess
import sys
import time


def fresh(args, repeats=7):
    ts = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        subprocess.run(args, check=True, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        ts.append(time.perf_counter() - t0)
    return statistics.median(ts)


def main():
    py = sys.executable
    cli = os.path.join(os.path.dirname(py), "snapff")
    rows = [("python -c pass", [py, "-c", "pass"]),
            ("import numpy", [py, "-c", "import numpy"]),
            ("import scipy.signal", [py, "-c", "import scipy.signal"]),
            ("import snapff [python]", [py, "-c", "import snapff"]),
            ("snapff --help [python]", [cli, "--help"])]
    print("\nstart-up, fresh process each time (median of 7)")
    for label, args in rows:
        print(f"  {label:44s} {fresh(args) * 1e3:8.0f} ms")


if __name__ == "__main__":
    main()
