"""Options shared by the commands that analyse many points: where they run and the on-disk point cache.

``--workers N`` (a local process pool; default all cores), ``--dask-workers N`` (a Dask LocalCluster) or
``--scheduler ADDRESS`` (an existing Dask cluster); ``--cache DIR`` / ``--no-cache`` (default: the user cache
directory, ``sim.workflows.point_cache.default_cache_directory``). The numbers do not depend on any of these.
"""

from __future__ import annotations

import contextlib

from sim.errors import WhirlflutterError
from sim.workflows.execution import DaskExecutor, ProcessPoolExecutor, SerialExecutor, default_worker_count
from sim.workflows.point_cache import PointCache, default_cache_directory


def add_execution_arguments(parser) -> None:
    group = parser.add_argument_group("execution (the results do not depend on these)")
    group.add_argument("--workers", type=int, default=None,
                       help=f"local worker processes (default: all {default_worker_count()} cores; 1: in this process)")
    group.add_argument("--dask-workers", type=int, default=None, metavar="N",
                       help="run on a Dask LocalCluster of N worker processes instead")
    group.add_argument("--scheduler", default=None, metavar="ADDRESS",
                       help="run on the Dask cluster of this scheduler (e.g. tcp://10.0.0.5:8786) instead")
    group.add_argument("--cache", default=None, metavar="DIR",
                       help=f"point cache directory (default {default_cache_directory()}); an interrupted or repeated "
                            "run reuses every point computed before")
    group.add_argument("--no-cache", action="store_true", help="compute every point again and keep none")


def check_execution_arguments(arguments) -> None:
    chosen = [name for name, value in (("--workers", arguments.workers), ("--dask-workers", arguments.dask_workers),
                                       ("--scheduler", arguments.scheduler)) if value is not None]
    if len(chosen) > 1:
        raise WhirlflutterError(f"{' and '.join(chosen)}: choose one place to run")
    for name, value in (("--workers", arguments.workers), ("--dask-workers", arguments.dask_workers)):
        if value is not None and value < 1:
            raise WhirlflutterError(f"{name} {value}: give at least one worker")
    if arguments.no_cache and arguments.cache is not None:
        raise WhirlflutterError("--cache and --no-cache: choose one")


def point_cache(arguments) -> PointCache | None:
    if arguments.no_cache:
        return None
    return PointCache(arguments.cache if arguments.cache is not None else default_cache_directory())


@contextlib.contextmanager
def executor(arguments):
    """The executor the arguments ask for, closed at the end."""
    check_execution_arguments(arguments)
    if arguments.scheduler is not None:
        chosen = DaskExecutor(address=arguments.scheduler)
    elif arguments.dask_workers is not None:
        chosen = DaskExecutor(workers=arguments.dask_workers)
    else:
        workers = default_worker_count() if arguments.workers is None else arguments.workers
        chosen = SerialExecutor() if workers == 1 else ProcessPoolExecutor(workers)
    try:
        yield chosen
    finally:
        chosen.close()


def wing_element_count(arguments) -> int | None:
    """``--wing-elements N`` checked: a whole number >= 1, or None (the wing condensed to its tip)."""
    count = arguments.wing_elements
    if count is not None and count < 1:
        raise WhirlflutterError(f"--wing-elements {count}: the wing needs at least one element (omit the option for "
                                "the wing condensed to its tip)")
    return count
