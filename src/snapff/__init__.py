"""snapff: jerk-derivative (snap) feedforward for motion systems.

Model an axis (:class:`ModalPlant`, eq. 1 of Boerlage, Tousain and Steinbuch), plan its
setpoint (:func:`plan`), design PD feedback (:func:`pd_lowpass`) and simulate the 2DOF loop
(:func:`simulate`) with the per-sample work done in the C core that a motion controller
embeds.
"""

from .errors import (ConfigError, CoreError, InputError, ModelError, SnapffError,
                     StabilityError)
from .analysis import (feedforward_frf, feedforward_inverse, ideal_feedforward, residual_dynamics,
                       residual_low_frequency)
from .feedback import Controller, Margins, loop_margins, pd_lowpass
from .frf import FRF, FrfFit, SnapffWarning, fit_frf, read_frf, write_frf
from .inversion import dominant_mode, plant_zeros, truncated_inverse_force, zpetc_force
from .feedforward import (FeedforwardSignals, SnapFeedforward, feedforward_signals, inverse_expansion, predicted_open_loop_error, rigid_body_mass,
                          snap_gain)
from .plant import DiscretePlant, ModalPlant, Mode, as_discrete
from . import _core
from .setpoint import Profile, SampledProfile, Spectrum, plan, plan_axes
from .simulate import SimulationResult, simulate, simulate_batch, zoh_position

_core._set_errors(InputError, CoreError)

__version__ = "0.1.0"

__all__ = [
    "SnapffError", "InputError", "ConfigError", "ModelError", "StabilityError", "CoreError",
    "Mode", "ModalPlant", "DiscretePlant", "as_discrete",
    "Controller", "Margins", "pd_lowpass", "loop_margins",
    "simulate", "simulate_batch", "SimulationResult", "zoh_position",
    "plan", "plan_axes", "Profile", "SampledProfile", "Spectrum",
    "snap_gain", "inverse_expansion", "rigid_body_mass", "predicted_open_loop_error", "SnapFeedforward",
    "feedforward_signals", "FeedforwardSignals",
    "FRF", "FrfFit", "SnapffWarning", "fit_frf", "read_frf", "write_frf",
    "dominant_mode", "plant_zeros", "truncated_inverse_force", "zpetc_force",
    "feedforward_frf", "ideal_feedforward", "residual_dynamics", "residual_low_frequency", "feedforward_inverse",
]
