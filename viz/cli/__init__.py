"""The ``whirl`` command line: the one place that wires ``sim``, ``ident`` and ``viz`` together.

One module per command (``*_command.py``: its arguments and its run); shared here: the parser, the error rule and
the interruption rule. Errors of the packages become one line on stderr and exit code 2, with nothing written (every
command declares its files first, ``viz.cli.outputs``). SIGINT and SIGTERM stop a long run cleanly: what was computed
is written, marked incomplete, and the exit code is 130 (SIGINT) or 143 (SIGTERM) (``viz.cli.interruption``).
"""

from __future__ import annotations

import sys

from ident.errors import IdentificationError
from sim.errors import WhirlflutterError
from viz.cli import (
    animate_command,
    compare_command,
    crosscheck_command,
    identify_command,
    reproduce_command,
    simulate_command,
    study_command,
    sweep_command,
    view_command,
)
from viz.cli.console import EXIT_INTERRUPTED, ArgumentParser, compile_notes, note
from viz.cli.interruption import InterruptionMonitor

COMMANDS = (sweep_command, simulate_command, crosscheck_command, identify_command, study_command, compare_command,
            view_command, animate_command, reproduce_command)
ELASTIC_NOTE = compare_command.ELASTIC_NOTE


def build_parser() -> ArgumentParser:
    parser = ArgumentParser(prog="whirl", description="Whirl-flutter analysis of two-bladed proprotors on flexible wings.")
    commands = parser.add_subparsers(dest="command", required=True, parser_class=ArgumentParser)
    for command in COMMANDS:
        command.add_parser(commands)
    return parser


def main(argv=None) -> int:
    parser = build_parser()
    arguments = parser.parse_args(argv)
    with InterruptionMonitor() as monitor, compile_notes():
        try:
            if getattr(arguments, "model", None) == "elastic":
                note(ELASTIC_NOTE)
            code = arguments.handler(arguments)
        except (WhirlflutterError, IdentificationError) as error:
            sys.stderr.write(f"whirl: error: {_one_line(error)}\n")
            return 2
        except KeyboardInterrupt:
            code = EXIT_INTERRUPTED
            sys.stderr.write("whirl: interrupted before any result was complete: nothing written\n")
    if monitor.interrupted:
        sys.stderr.write(f"whirl: stopped by {monitor.signal_name}\n")
        return monitor.exit_code
    return code


def _one_line(error: Exception) -> str:
    return " ".join(str(error).split())


if __name__ == "__main__":
    sys.exit(main())
