"""The paper's example on the reference axis: acceleration vs snap feedforward.

Run:  .venv/bin/python examples/01_reference_axis.py
"""
import numpy as np

import snapff

TS = 0.25e-3
axis = snapff.ModalPlant(10.0, [snapff.Mode(600, 0.02, +1), snapff.Mode(1100, 0.02, -1),
                                snapff.Mode(2500, 0.02, +1)])           # eq. 1, SI units
ctrl = snapff.pd_lowpass(axis, crossover_hz=80.0, ts=TS, lowpass_hz=400.0)
move = snapff.plan(0.08, 0.5, 10.0, 2000.0, 1e6, ts=TS)                # Table I, snap bound 1e6

print(f"snap gain (eq. 10): {snapff.snap_gain(axis):.4g} kg s^2; "
      f"eq. 6 predicts {snapff.predicted_open_loop_error(axis, 10.0) * 1e9:.0f} nm with acceleration feedforward")
print(f"feedback: sensitivity peak {ctrl.margins.sensitivity_peak_db:.2f} dB; move: {move.total_samples} samples")
for kind in ("acceleration", "snap", "trunc", "zpetc"):
    sig = snapff.feedforward_signals(move, axis, kind)      # reference (block I) and force, aligned
    res = snapff.simulate(axis, ctrl, sig.reference, sig.force)
    print(f"{kind:>12s} feedforward: open-loop peak {np.max(np.abs(res.open_loop_error[sig.move])) * 1e9:6.1f} nm, "
          f"servo-error peak {np.max(np.abs(res.error[sig.move])) * 1e9:6.1f} nm")
