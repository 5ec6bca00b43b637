"""The exceptions and the warning of snapff. The checks that raise them are in ``checks``
(values) and ``memory`` (the memory budget)."""

from __future__ import annotations

__all__ = [
    "SnapffError",
    "InputError",
    "ConfigError",
    "ModelError",
    "StabilityError",
    "CoreError",
    "MemoryLimitError",
    "SnapffWarning",
]


class SnapffError(Exception):
    """Base of every error snapff raises on purpose."""


class InputError(SnapffError, ValueError):
    """A value given to a function is out of its allowed range or of the wrong shape."""


class ConfigError(InputError):
    """A configuration file has an unknown key, a missing key or a bad value."""


class ModelError(InputError):
    """A plant model cannot be used as asked (no rigid-body mode, unsupported structure)."""


class StabilityError(SnapffError, RuntimeError):
    """A designed or given feedback loop is not stable."""


class CoreError(SnapffError, RuntimeError):
    """The C core refused a call that the Python checks let through (a bug: please report)."""


class SnapffWarning(UserWarning):
    """Something snapff computed or accepted but does not trust: a noisy or narrow FRF band,
    a mode above the Nyquist frequency or below the crossover, an implausibly low mode."""


class MemoryLimitError(InputError):
    """A call would allocate more than the memory limit (:func:`set_memory_limit`)."""
