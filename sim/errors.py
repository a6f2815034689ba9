"""Errors of the physical model: configuration, trim, simulation."""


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
