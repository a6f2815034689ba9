"""Sweep points per second: serially, on a local pool of 2 processes and on a Dask LocalCluster of 2 workers
(parallel efficiency = speed-up / workers), and the cache's effect on a repeated run.

Every run analyses the same rigid-blade (or elastic) baseline points cold, without the point cache (except the
repeated run), in this process; medians of ``--repeats`` runs. The numbers of every run are checked equal to the
serial ones (the bench stops if not).

    OPENBLAS_NUM_THREADS=1 python bench/bench_parallel.py [--model rigid|elastic] [--repeats 3] [--points 40]
"""

from __future__ import annotations

import argparse
import statistics
import tempfile
import time

import numpy as np

from sim.config import load_config
from sim.workflows.execution import DaskExecutor, ProcessPoolExecutor, SerialExecutor
from sim.system.models import build_model
from sim.workflows.point_cache import PointCache
from sim.workflows.sweep import floquet_sweep


def _timed(model, ratios, executor, cache=None):
    start = time.perf_counter()
    sweep = floquet_sweep(model, ratios, executor=executor, cache=cache, refine_critical=False)
    return time.perf_counter() - start, sweep


def _same(first, second) -> None:
    for a, b in zip(first.modes, second.modes):
        if not (a.label == b.label and np.array_equal(a.real_part_per_rev, b.real_part_per_rev, equal_nan=True)):
            raise SystemExit(f"the {a.label} curves differ between executors: the bench stops")


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("--model", default="rigid", choices=("rigid", "elastic"))
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--points", type=int, default=40)
    arguments = parser.parse_args()
    model = build_model(load_config().parameters, arguments.model)
    ratios = np.round(np.linspace(0.05, 1.6, arguments.points), 10)
    executors = {"serial": SerialExecutor(), "2 processes": ProcessPoolExecutor(2), "2 Dask workers": DaskExecutor(workers=2)}
    reference = None
    medians = {}
    try:
        for name, executor in executors.items():
            _timed(model, ratios[:4], executor)  # start the workers (not timed)
            times = []
            for _ in range(arguments.repeats):
                elapsed, sweep = _timed(model, ratios, executor)
                times.append(elapsed)
                if reference is None:
                    reference = sweep
                _same(reference, sweep)
            medians[name] = statistics.median(times)
    finally:
        for executor in executors.values():
            executor.close()
    serial = medians["serial"]
    print(f"{arguments.model}-blade baseline, {arguments.points} points, medians of {arguments.repeats}:")
    for name, median in medians.items():
        workers = 1 if name == "serial" else 2
        print(f"  {name:<15} {median:7.2f} s  {arguments.points / median:6.1f} points/s  speed-up "
              f"{serial / median:4.2f}  parallel efficiency {serial / median / workers:4.2f}")
    with tempfile.TemporaryDirectory() as directory:
        cache = PointCache(directory)
        first, _ = _timed(model, ratios, SerialExecutor(), cache)
        again, _ = _timed(model, ratios, SerialExecutor(), cache)
    print(f"  with the point cache: first run {first:.2f} s, repeated {again:.3f} s ({first / again:.0f} x)")


if __name__ == "__main__":
    main()
