"""Errors of the physical model (configuration, trim, simulation) and the clean stop on SIGINT/SIGTERM."""

import contextlib
import signal
import threading


class WhirlflutterError(Exception):
    """Base class of the errors of ``sim``; the CLI turns it into one line on stderr and exit code 2."""


class ConfigError(WhirlflutterError):
    """A configuration value is missing, unknown, of the wrong type or not physical.

    The message names the key and the file.
    """


class ModeNotFoundError(WhirlflutterError, KeyError):
    """A mode label asked for is not among a result's modes; the message lists the labels there are."""

    def __str__(self) -> str:  # KeyError would print the message in quotes
        return str(self.args[0]) if self.args else ""


class TrimError(WhirlflutterError):
    """The windmill trim did not converge."""


class SimulationError(WhirlflutterError):
    """A time simulation cannot start or cannot continue."""


class BeamModelError(WhirlflutterError):
    """A beam element or blade structural model cannot be built from the given data."""


class TerminationRequested(KeyboardInterrupt):
    """A termination request (SIGTERM) turned into the same clean stop as Ctrl-C (KeyboardInterrupt).

    Long computations catch KeyboardInterrupt and return what they computed, marked incomplete; this subclass tells
    them (and the command line, which exits with 128 + the signal number) which signal stopped them.
    """


def interruption_name(interruption: KeyboardInterrupt) -> str:
    """``"SIGTERM"`` for a termination request, ``"SIGINT"`` (Ctrl-C) otherwise."""
    return "SIGTERM" if isinstance(interruption, TerminationRequested) else "SIGINT"



_DEFERRED_SIGNALS = (signal.SIGINT, signal.SIGTERM)


@contextlib.contextmanager
def deferred_interruptions():
    """Hold SIGINT and SIGTERM back while the body runs (a block handed to a streaming writer: it reaches the file
    whole or not at all, and the hand-over is recorded exactly when it happened); a signal that came meanwhile is
    raised again, to the handler that was in place, when the body ends.

    The handlers themselves are swapped for the body, not the thread's signal mask: a process with other threads
    (XLA's thread pool) has a blocked signal delivered to one of them, and CPython then runs the Python handler in
    the main thread anyway. Python runs signal handlers in the main thread only, so elsewhere the body cannot be
    interrupted and runs as it is. Nested uses hand a held signal outwards, to the outermost body's end.
    """
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    received: list[int] = []

    def hold(number, frame) -> None:
        received.append(number)

    previous = {}
    for number in _DEFERRED_SIGNALS:
        handler = signal.getsignal(number)
        if handler is not None:  # None: a handler installed outside Python, which cannot be restored from here
            previous[number] = signal.signal(number, hold)
    try:
        yield
    finally:
        for number, handler in previous.items():
            signal.signal(number, handler)
        if received:
            signal.raise_signal(received[0])
