"""The words snapff refuses a value with, one template each: Python's checks fill them, and
the page's script fills the same templates (``snapff page`` hands them over), so that the
CLI, the API and the page say the same thing.

Templates are ``str.format`` strings whose fields are names alone or with one of the format
specs ``g``, ``.Ng`` or ``.Nf`` (the ones page.js implements). A ``value`` field takes the
value as :func:`snapff.checks.show` writes it, ``unit`` one of :func:`unit_text`.
"""

from __future__ import annotations

#: A number outside its range: ``allowed`` as :func:`allowed` writes it.
OUT_OF_RANGE = "{name} = {value} is out of range: must be {allowed}{unit}"
#: Text where a number is needed (the page's fields; Python refuses the type instead).
NOT_A_NUMBER = "{name} = '{text}' is not a number{unit}"
#: An empty field that needs a number.
EMPTY = "{name} is empty: a number is needed{unit}"
#: A crossover at or above Nyquist.
NYQUIST = ("{name} = {freq:g} is not below the Nyquist frequency 0.5 / ts = {nyq:g} Hz (ts = {ts:g} s): "
           "lower the crossover or the sample time")
#: A low-pass at or above Nyquist.
NYQUIST_LOWPASS = "{name} = {freq:g} is not below the Nyquist frequency 0.5 / ts = {nyq:g} Hz (ts = {ts:g} s)"
#: The default low-pass (5 x crossover) at or above Nyquist.
DEFAULT_LOWPASS = ("the default low-pass, 5 x crossover_hz = {freq:g} Hz, is not below the Nyquist frequency "
                   "{nyq:g} Hz (ts = {ts:g} s): give lowpass_hz below it, or lower the crossover")
#: A PD design whose closed loop is unstable.
UNSTABLE = ("PD design at crossover {fc:g} Hz gives an unstable closed loop (largest pole |z| = {rho:.6g} >= 1); "
            "lower the crossover or move the low-pass up")
#: A PD design above the sensitivity bound.
SENSITIVITY = "sensitivity peak {db:.2f} dB at {hz:.1f} Hz exceeds max_sensitivity_db = {limit:g} dB"
#: A machine whose scaled damping reaches 1.
DAMPING_SCALE = ("{name} = {value} is out of range: the model's largest damping times it, {worst:g}, "
                 "must stay below 1{unit}")
#: A machine whose scaled mode frequency makes a static compliance k / w^2 that is not finite.
MODE_COMPLIANCE = ("{name} = {value} is out of range: the machine's mode at {freq:g} Hz has a static "
                   "compliance k / w^2 that is not a finite number{unit}")
#: The page's mass error [%] (the machine's mass is m (1 + error / 100)).
MASS_ERROR = ("mass error = {value} % is out of range: must be finite and > -100 % (the machine's mass "
              "m (1 + error / 100) must stay > 0)")
#: Results that overflow (absurd but finite settings).
OVERFLOW = "{name} = {value} is out of range: the results overflow (they would not be finite numbers){unit}"

#: Every template by name, as the page receives them.
TEMPLATES = {name: value for name, value in globals().items() if name.isupper() and isinstance(value, str)}


def unit_text(unit: str) -> str:
    """`` [unit]`` after a message, or nothing for a dimensionless value."""
    return f" [{unit}]" if unit else ""


def allowed(*, lo=None, hi=None, lo_open=False, hi_open=False, allow_inf=False, nonzero=False) -> str:
    """What a range allows, as the messages say it: ``finite and > 0``, ``a number and >= 0``."""
    parts = ["a number" if allow_inf else "finite"]
    if nonzero:
        parts.append("nonzero")
    if lo is not None:
        parts.append(f"{'>' if lo_open else '>='} {lo:g}")
    if hi is not None:
        parts.append(f"{'<' if hi_open else '<='} {hi:g}")
    return " and ".join(parts)
