"""A running simulation handed out in consecutive blocks of samples, so that its recordings are written while it
marches (constant memory in the writers, and an interrupted run leaves files with what it computed).

``simulate(..., on_block=callback)`` calls ``callback(block)`` with every ``block_samples`` new samples and once
more at the end with the rest. The last sample marched so far is always held back until the next block or the end,
so the final block is never empty and carries the run's final event (amplitude limit, interruption) with the
sample it belongs to. Each event is delivered with the first block whose last sample reaches its time.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Callable

import numpy as np

from sim.errors import deferred_interruptions

DEFAULT_BLOCK_SAMPLES = 256
"""Samples per block: eight revolutions at 32 steps per revolution. Each block becomes one chunk per entity in a
.rrd; blocks of 64 samples made the file 40 % larger and its writing 3.6 times slower (bench/bench_recording.py)."""


@dataclass(frozen=True, eq=False)
class SimulationBlock:
    """Consecutive samples of a running simulation.

    time (k,) [s]; displacement, velocity, acceleration (k, n) absolute (the perturbation is displacement minus
    ``trim.displacement``); inflow_ratio (k,) [-], collective (k,) [rad] and forcing (k,) [N or N m] per sample;
    events: the run's events (``sim.workflows.simulation.SimulationEvent``) delivered with this block; final: the last block
    of the run; trim: the windmill trim the run started from (its model gives names, geometry and scales).
    """

    time: np.ndarray
    displacement: np.ndarray
    velocity: np.ndarray
    acceleration: np.ndarray
    inflow_ratio: np.ndarray
    collective: np.ndarray
    forcing: np.ndarray
    events: tuple
    final: bool
    trim: object

    @property
    def sample_count(self) -> int:
        return int(self.time.shape[0])


class BlockStream:
    """Collects the samples of a march and hands out :class:`SimulationBlock` s (see the module docstring).

    ``condition(time)`` gives (inflow ratio, collective, forcing) at a sample; ``events`` are those known before
    the march (sorted by time); :meth:`finish` adds the final ones.
    """

    def __init__(self, on_block: Callable[[SimulationBlock], None], block_samples: int, trim, events,
                 condition: Callable[[float], tuple[float, float, float]]) -> None:
        if int(block_samples) != block_samples or block_samples < 1:
            raise ValueError(f"block_samples is {block_samples!r}: give an integer >= 1")
        self._on_block = on_block
        self._block_samples = int(block_samples)
        self._trim = trim
        self._pending_events = sorted(events, key=lambda event: event.time)
        self._condition = condition
        self._buffer: list[tuple[float, np.ndarray, np.ndarray, np.ndarray]] = []
        self._samples_handed_out = 0

    @property
    def samples_added(self) -> int:
        """Samples received so far: those handed out in blocks and those buffered."""
        return self._samples_handed_out + len(self._buffer)

    def add(self, time: float, displacement: np.ndarray, velocity: np.ndarray, acceleration: np.ndarray) -> None:
        """One marched sample (copied). A full buffer is handed out as a block; an interruption while the block is
        prepared leaves its samples in the buffer (the final block carries them)."""
        self._buffer.append((float(time), np.array(displacement), np.array(velocity), np.array(acceleration)))
        if len(self._buffer) > self._block_samples:
            self._deliver(len(self._buffer) - 1, final=False)

    def finish(self, final_events) -> None:
        """Hand out the samples held back with every remaining event up to the last sample (an event expected
        later, e.g. a predicted crossing after the run stopped, is not delivered)."""
        last = self._buffer[-1][0] if self._buffer else -np.inf
        self._pending_events = sorted([event for event in [*self._pending_events, *final_events]
                                       if event.time <= last + 1e-12], key=lambda event: event.time)
        if self._buffer:
            self._deliver(len(self._buffer), final=True)

    def _deliver(self, count: int, *, final: bool) -> None:
        """Hand the first ``count`` buffered samples out as one block, exactly once.

        The block is built first without touching the stream's state, so an interruption while it is built (the
        conditions of every sample) loses nothing: its samples stay buffered. Taking them from the buffer and the
        callback then run with SIGINT/SIGTERM held back (``sim.errors.deferred_interruptions``): a signal that came
        meanwhile stops the run after the block was handed out, never between the two.
        """
        samples = self._buffer[:count]
        time = np.array([sample[0] for sample in samples])
        conditions = np.array([self._condition(t) for t in time])
        if final:
            events, remaining = tuple(self._pending_events), []
        else:
            events = tuple(event for event in self._pending_events if event.time <= time[-1])
            remaining = [event for event in self._pending_events if event.time > time[-1]]
        block = SimulationBlock(
            time=time,
            displacement=np.stack([sample[1] for sample in samples]),
            velocity=np.stack([sample[2] for sample in samples]),
            acceleration=np.stack([sample[3] for sample in samples]),
            inflow_ratio=conditions[:, 0],
            collective=conditions[:, 1],
            forcing=conditions[:, 2],
            events=events,
            final=final,
            trim=self._trim,
        )
        with deferred_interruptions():
            self._buffer = self._buffer[count:]
            self._samples_handed_out += count
            self._pending_events = remaining
            self._on_block(block)
