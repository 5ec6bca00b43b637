"""The ``snapff`` command's entry point, apart from the package so that it runs first.

Importing snapff (numpy, scipy, the core) takes a good part of a second. A Ctrl-C or a
SIGTERM in that time must end the command as any other interruption does: one line on
stderr, exit code 128 + the signal's number, no traceback, nothing left behind. So the
handlers are installed here, before ``snapff.cli`` is imported; the command itself
(``snapff.cli.main``) turns the exception they raise into that line, after its output
files and folders have cleaned up (they are context managers).
"""

import signal
import sys

#: The signal that interrupted the command, once one has.
received = None


class Interrupted(KeyboardInterrupt):
    """SIGINT or SIGTERM arrived; ``signum`` says which."""

    def __init__(self, signum: int):
        super().__init__(signum)
        self.signum = signum


def _raise(signum, _frame):
    global received
    if signum != signal.SIGALRM:
        received = signum
    elif received is None:            # not ours (only _unraisable arms the timer)
        return
    raise Interrupted(received)


def _unraisable(info) -> None:
    """An interruption raised where Python cannot raise it (a weakref callback of the import
    machinery, a __del__): not printed, but raised again 5 ms later, in the code that runs
    then (SIGALRM, whose handler is _raise), so that the command still stops."""
    if isinstance(info.exc_value, Interrupted):
        signal.setitimer(signal.ITIMER_REAL, 0.005)
        return
    _default_unraisable(info)


_default_unraisable = sys.unraisablehook


def interrupted(exc: KeyboardInterrupt) -> int:
    """Report the interruption ``exc`` in one line on stderr; its exit code (128 + signal)."""
    signum = getattr(exc, "signum", signal.SIGINT)
    print(f"snapff: interrupted ({signal.Signals(signum).name})", file=sys.stderr)
    return 128 + signum


def main() -> int:
    for s in (signal.SIGINT, signal.SIGTERM, signal.SIGALRM):
        signal.signal(s, _raise)
    sys.unraisablehook = _unraisable
    try:
        from snapff.cli import main as command
        rc = command()
        signal.setitimer(signal.ITIMER_REAL, 0)                                      # no re-raise pending
        for s in (signal.SIGINT, signal.SIGTERM, signal.SIGALRM):    # too late: ignored (a mask on this
            signal.signal(s, signal.SIG_IGN)                      # thread would not hold them: BLAS threads)
    except BaseException:
        # the interruption itself, before the command could catch it, or what it became on the
        # way (an extension module's import turns it into an ImportError)
        if received is None:
            raise
        return interrupted(Interrupted(received))
    if received is not None and rc == 0:      # caught and dropped by something on the way: not a success
        return interrupted(Interrupted(received))
    return rc
