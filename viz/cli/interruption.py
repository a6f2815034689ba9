"""SIGINT and SIGTERM stop a command cleanly: the computation returns what it computed, the command writes it
marked incomplete, and exits with 128 + the signal number (130 for Ctrl-C, 143 for a termination request).

Ctrl-C raises KeyboardInterrupt; SIGTERM raises ``sim.errors.TerminationRequested`` (a KeyboardInterrupt), so every
computation that keeps its partial result on Ctrl-C does the same on SIGTERM. The monitor remembers which signal
came, so a command that returns normally after keeping a partial result still exits non-zero.
"""

from __future__ import annotations

import signal
import threading

from sim.errors import TerminationRequested


class InterruptionMonitor:
    """Context manager installing the SIGINT/SIGTERM handlers (main thread only) and restoring the previous ones."""

    def __init__(self) -> None:
        self.signal_number: int | None = None
        self._previous: dict[int, object] = {}

    @property
    def interrupted(self) -> bool:
        return self.signal_number is not None

    @property
    def exit_code(self) -> int | None:
        return None if self.signal_number is None else 128 + self.signal_number

    @property
    def signal_name(self) -> str:
        return "" if self.signal_number is None else signal.Signals(self.signal_number).name

    def _handle(self, signal_number, frame) -> None:
        self.signal_number = signal_number
        if signal_number == signal.SIGTERM:
            raise TerminationRequested()
        raise KeyboardInterrupt()

    def __enter__(self) -> InterruptionMonitor:
        if threading.current_thread() is threading.main_thread():
            for number in (signal.SIGINT, signal.SIGTERM):
                self._previous[number] = signal.signal(number, self._handle)
        return self

    def __exit__(self, exc_type, exc, traceback) -> bool:
        for number, handler in self._previous.items():
            signal.signal(number, handler)
        self._previous.clear()
        if isinstance(exc, KeyboardInterrupt) and self.signal_number is None:
            self.signal_number = signal.SIGTERM if isinstance(exc, TerminationRequested) else signal.SIGINT
        return False

