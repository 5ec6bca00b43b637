"""snapff: jerk-derivative (snap) feedforward for motion systems.

Model an axis (:class:`ModalPlant`, eq. 1 of Boerlage, Tousain and Steinbuch), plan its
setpoint (:func:`plan`), design PD feedback (:func:`pd_lowpass`) and feedforward
(:func:`snap_gain`, :func:`feedforward_signals`), and simulate the 2DOF loop
(:func:`simulate`) with the per-sample work done in the C core that a motion controller
embeds.

Importing snapff loads numpy and the core only; scipy, python-control and matplotlib are
imported by the functions that need them.
"""

__version__ = "0.1.0"

from . import _core
from .errors import (ConfigError, CoreError, InputError, MemoryLimitError, ModelError, SnapffError, SnapffWarning,
                     StabilityError)
from .memory import set_memory_limit
from .analysis import (SETTLING_BAND, ErrorSpectrum, error_spectrum, feedforward_frf, feedforward_inverse,
                       ideal_feedforward, residual_dynamics, residual_low_frequency, settling_time)
from .config import AxisConfig, load_axis, reference_axis
from .feedback import Controller, Margins, closed_loop_poles, loop_margins, pd_lowpass
from .feedforward import (FeedforwardSignals, SnapFeedforward, feedforward_signals, inverse_expansion,
                          predicted_open_loop_error, rigid_body_mass, snap_gain, zoh_position)
from .figures import diagram_numbers, draw_fig8
from .fit import FrfFit, fit_frf
from .frf import FRF, read_frf, write_frf
from .identify import Excitation, identify, multisine, simulate_measurement
from .measurement import Measurement, read_measurement, write_measurement
from .inversion import dominant_mode, plant_zeros, truncated_inverse_force, zpetc_force
from .plant import DiscretePlant, ModalPlant, Mode, as_discrete
from .setpoint import Profile, SampledProfile, Spectrum, SwitchedProfile, least_time, plan, plan_axes, plan_from, stop
from .simulate import Friction, SimulationResult, Summary, simulate, simulate_batch
from .trace import Trace, read_trace, write_trace
from .tuning import Tuner, TuningStep, tune, tune_from_trials
from . import compare, paper   # snapff compare and snapff reproduce, as modules: snapff.compare.compare(cfg)

_core.set_core_error(CoreError)

__all__ = [
    "SnapffError", "InputError", "ConfigError", "ModelError", "StabilityError", "CoreError", "MemoryLimitError",
    "set_memory_limit",
    "Mode", "ModalPlant", "DiscretePlant", "as_discrete",
    "Controller", "Margins", "pd_lowpass", "loop_margins", "closed_loop_poles",
    "simulate", "simulate_batch", "SimulationResult", "Summary", "Friction",
    "plan", "plan_axes", "plan_from", "stop", "least_time", "Profile", "SampledProfile", "Spectrum", "SwitchedProfile",
    "snap_gain", "inverse_expansion", "rigid_body_mass", "predicted_open_loop_error",
    "SnapFeedforward", "zoh_position", "feedforward_signals", "FeedforwardSignals",
    "FRF", "FrfFit", "SnapffWarning", "fit_frf", "read_frf", "write_frf",
    "Trace", "read_trace", "write_trace",
    "Measurement", "read_measurement", "write_measurement",
    "Excitation", "multisine", "simulate_measurement", "identify",
    "dominant_mode", "plant_zeros", "truncated_inverse_force", "zpetc_force",
    "feedforward_frf", "ideal_feedforward", "residual_dynamics", "residual_low_frequency", "feedforward_inverse",
    "settling_time", "error_spectrum", "ErrorSpectrum", "SETTLING_BAND",
    "Tuner", "TuningStep", "tune", "tune_from_trials",
    "AxisConfig", "load_axis", "reference_axis",
    "draw_fig8", "diagram_numbers",
]
