"""Where independent analyses run: in this process, in a local process pool, or on a Dask distributed cluster.

Sweep points and study values are independent (``sim.solvers.stability.analyze_point`` starts cold), so they are mapped over
an executor; every executor returns the results in the order of the inputs, lazily, so that a caller keeps the
consecutive results it has when interrupted. The numbers are the same whichever executor computed them: each task
is the same pure function of its inputs.

- ``SerialExecutor``: here, one after the other.
- ``ProcessPoolExecutor``: ``workers`` processes of this machine (``concurrent.futures``; spawned, so each worker
  imports the package afresh and shares no state with the caller).
- ``DaskExecutor``: a ``distributed.Client`` (a scheduler address, or a ``LocalCluster`` of ``workers`` processes);
  the task object is sent to the workers once and the inputs are mapped over it.
"""

from __future__ import annotations

import concurrent.futures
import multiprocessing
import os
from typing import Callable, Iterable, Iterator, Protocol, TypeVar

from sim.errors import WhirlflutterError

Item = TypeVar("Item")
Result = TypeVar("Result")


class Executor(Protocol):
    """Maps a picklable function over inputs; results in input order, as they become available."""

    description: str
    same_machine: bool
    """Whether the workers see this machine's files (the point cache)."""

    def map(self, function: Callable[[Item], Result], items: Iterable[Item]) -> Iterator[Result]:
        ...

    def close(self) -> None:
        ...


class SerialExecutor:
    description = "serial"
    same_machine = True

    def map(self, function, items):
        for item in items:
            yield function(item)

    def close(self) -> None:
        pass


class ProcessPoolExecutor:
    """A pool of ``workers`` local processes (spawned), started at the first map of two or more items (a single
    item runs here: a refinement point is not worth a process start) and kept until ``close``."""

    def __init__(self, workers: int) -> None:
        if workers < 1:
            raise WhirlflutterError(f"--workers {workers}: give at least one worker process")
        self.workers = workers
        self.description = f"{workers} local processes"
        self.same_machine = True
        self._pool = None

    def map(self, function, items):
        items = list(items)
        if len(items) < 2:
            yield from (function(item) for item in items)
            return
        if self._pool is None:
            self._pool = concurrent.futures.ProcessPoolExecutor(
                max_workers=self.workers, mp_context=multiprocessing.get_context("spawn"),
                initializer=_single_threaded_numerics)
        futures = [self._pool.submit(function, item) for item in items]
        try:
            for future in futures:
                yield future.result()
        finally:
            for future in futures:
                future.cancel()

    def close(self) -> None:
        if self._pool is not None:
            self._pool.shutdown(wait=True, cancel_futures=True)
            self._pool = None


class DaskExecutor:
    """Tasks on a Dask distributed cluster: the scheduler at ``address``, or a LocalCluster of ``workers``
    single-threaded processes started (and stopped by ``close``) here."""

    def __init__(self, *, address: str | None = None, workers: int | None = None) -> None:
        try:
            from distributed import Client, LocalCluster
        except ImportError:
            raise WhirlflutterError("Dask distributed is not installed: pip install -c constraints.txt -e '.[dask]'") \
                from None
        self._cluster = None
        self.same_machine = address is None  # a LocalCluster's workers see this machine's files
        try:
            if address is not None:
                self._client = Client(address, timeout="20s")
                self.description = f"Dask scheduler {address}"
            else:
                if workers is None or workers < 1:
                    raise WhirlflutterError(f"--dask-workers {workers}: give at least one worker")
                self._cluster = LocalCluster(n_workers=workers, threads_per_worker=1, processes=True,
                                             dashboard_address=None)
                self._client = Client(self._cluster)
                self.description = f"Dask LocalCluster of {workers} workers"
        except OSError as error:
            raise WhirlflutterError(f"cannot reach the Dask scheduler {address}: {error}") from None

    def map(self, function, items):
        items = list(items)
        if not items:
            return
        # a key of its own for every map: scattered with the default content hash, an equal function of an earlier
        # map shares its key, and releasing that map's data cancels this one's tasks ("lost dependencies")
        remote = self._client.scatter(function, broadcast=True, hash=False)
        futures = self._client.map(_call, [remote] * len(items), items, pure=False)
        try:
            for future in futures:
                yield future.result()
        finally:
            self._client.cancel(futures)

    def close(self) -> None:
        self._client.close()
        if self._cluster is not None:
            self._cluster.close()


def _call(function, item):
    return function(item)


def _single_threaded_numerics() -> None:
    """Worker processes share the cores: one BLAS thread each (small matrices gain nothing from more)."""
    for name in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
        os.environ.setdefault(name, "1")


def default_worker_count() -> int:
    """All cores of this machine that this process may use."""
    try:
        return max(1, len(os.sched_getaffinity(0)))
    except AttributeError:
        return max(1, os.cpu_count() or 1)
