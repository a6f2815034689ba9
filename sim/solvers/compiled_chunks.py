"""What the compiled marches share: their steps come from XLA programs of a chunk of steps each, and are handed to
the march (``sim.solvers.time_integration.march``) one by one."""

from __future__ import annotations

from collections import deque
from typing import Callable

from sim.errors import SimulationError
from sim.solvers.time_integration import StepFailure


def validated_chunk_steps(chunk_steps) -> int:
    """``chunk_steps`` as the steps of one compiled chunk: an integer >= 1."""
    if int(chunk_steps) != chunk_steps or chunk_steps < 1:
        raise SimulationError(f"chunk_steps is {chunk_steps!r}: give an integer >= 1")
    return int(chunk_steps)


class ChunkBuffer:
    """The marched steps of compiled chunks, served in order: ``march_chunk`` appends a chunk's steps (and, where a
    step failed, its ``StepFailure`` after the steps before it); ``next`` gives the next step, marching a chunk when
    none is left, and raises a failure (which stays, so that the march meets it again if it asks once more)."""

    def __init__(self, march_chunk: Callable[[], None]) -> None:
        self._entries: deque = deque()
        self._march_chunk = march_chunk

    def append(self, entry) -> None:
        self._entries.append(entry)

    def next(self):
        if not self._entries:
            self._march_chunk()
        entry = self._entries.popleft()
        if isinstance(entry, StepFailure):
            self._entries.appendleft(entry)
            raise entry
        return entry
