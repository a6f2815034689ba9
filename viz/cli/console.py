"""What the command line says: the argument parser's one-line errors, progress on stderr, warnings and notes.

Results go to stdout; progress, warnings and notes go to stderr, so that a command's output can be piped.
"""

from __future__ import annotations

import argparse
import contextlib
import logging
import sys
import time
from typing import Callable, TextIO

EXIT_INTERRUPTED = 130
"""Exit code of a run stopped by Ctrl-C (128 + SIGINT); the command line turns it into 143 after a SIGTERM."""


class ArgumentParser(argparse.ArgumentParser):
    """argparse with exit code 2 and one line for a bad command line."""

    def error(self, message):
        self.exit(2, f"whirl: error: {message}\n")


def warn(text: str) -> None:
    """A warning line on stderr: something the user must know to read the result right (a fallback, a clamp ...)."""
    sys.stderr.write(f"whirl: warning: {text}\n")
    sys.stderr.flush()


def note(text: str) -> None:
    sys.stderr.write(f"whirl: note: {text}\n")
    sys.stderr.flush()


@contextlib.contextmanager
def compile_notes(stream: TextIO | None = None):
    """Show the announcements of slow compilations (``sim.system.compiled_residual.COMPILE_LOG``: the first use of a
    residual or time march on a machine, seconds to a minute of silence otherwise) as notes while the body runs, on
    a terminal only (like the progress lines: a log file or a pipe keeps the command's own output)."""
    stream = sys.stderr if stream is None else stream
    if not stream.isatty():
        yield
        return
    logger = logging.getLogger("whirlflutter.compile")
    handler = logging.StreamHandler(stream)
    handler.setFormatter(logging.Formatter("whirl: note: %(message)s"))
    previous_level = logger.level
    logger.addHandler(handler)
    logger.setLevel(logging.INFO)
    try:
        yield
    finally:
        logger.removeHandler(handler)
        logger.setLevel(previous_level)


def progress_printer(label: str, quantity: str, *, stream: TextIO | None = None, value_format: str = ".3f"
                     ) -> Callable[[int, int, float], None]:
    """``progress(done, total, value)`` printing ``label: done/total (quantity = value, elapsed)`` on stderr: every
    call on a terminal (one updating line), every tenth of the run otherwise. ``quantity`` names the value: the
    inflow ratio of a sweep point, the parameter of a study."""
    stream = sys.stderr if stream is None else stream
    start = time.perf_counter()

    def progress(done: int, total: int, value: float) -> None:
        terminal = stream.isatty()
        if terminal or done == total or done % max(1, total // 10) == 0:
            elapsed = time.perf_counter() - start
            end = "" if terminal and done < total else "\n"
            start_of_line = "\r" if terminal else ""
            stream.write(f"{start_of_line}{label}: {done}/{total} ({quantity} = {value:{value_format}}, "
                         f"{elapsed:.1f} s){end}")
            stream.flush()

    return progress


def step_progress_printer(label: str, *, stream: TextIO | None = None) -> Callable[[int, int], None]:
    """``progress(step, total)`` of a time march on stderr (about every tenth of the run)."""
    stream = sys.stderr if stream is None else stream
    start = time.perf_counter()

    def progress(step: int, total: int) -> None:
        if step == total or step % max(1, total // 10) < max(1, total // 100):
            elapsed = time.perf_counter() - start
            terminal = stream.isatty()
            end = "" if terminal and step < total else "\n"
            stream.write(f"{chr(13) if terminal else ''}{label}: step {step}/{total} ({elapsed:.1f} s){end}")
            stream.flush()

    return progress


def report_caveats(caveats) -> None:
    """One warning line per kind of caveat of a result (``sim.caveats``): how often, where, and what it means."""
    from sim.caveats import caveat_summary

    for line in caveat_summary(caveats):
        warn(line)
