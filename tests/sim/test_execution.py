"""Sweep points and study values are independent: a local process pool and a real Dask LocalCluster of two workers
give exactly the serial numbers, and the on-disk point cache makes a repeated run compute nothing and an
interrupted one resume with what it had."""

import numpy as np
import pytest

from sim.config import load_config
from sim.workflows.execution import DaskExecutor, ProcessPoolExecutor
from sim.system.models import build_model
from sim.workflows.parametric import parametric_study
from sim.workflows.point_cache import PointCache
from sim.workflows.sweep import AnalysisSettings, PointTask, floquet_sweep

RATIOS = np.round(np.arange(1.1, 1.3001, 0.02), 10)


def _same(first, second):
    assert np.array_equal(first.inflow_ratio, second.inflow_ratio)
    assert [c.label for c in first.modes] == [c.label for c in second.modes]
    for a, b in zip(first.modes, second.modes):
        assert np.array_equal(a.real_part_per_rev, b.real_part_per_rev, equal_nan=True), a.label
        assert np.array_equal(a.frequency_per_rev, b.frequency_per_rev, equal_nan=True), a.label
    assert first.critical == second.critical


@pytest.fixture(scope="module")
def rigid():
    return build_model(load_config().parameters, "rigid")


@pytest.fixture(scope="module")
def serial(rigid):
    return floquet_sweep(rigid, RATIOS)


def test_a_process_pool_gives_the_serial_numbers(rigid, serial):
    pool = ProcessPoolExecutor(2)
    try:
        _same(floquet_sweep(rigid, RATIOS, executor=pool), serial)
    finally:
        pool.close()


def test_a_dask_local_cluster_gives_the_serial_numbers(rigid, serial):
    cluster = DaskExecutor(workers=2)
    try:
        _same(floquet_sweep(rigid, RATIOS, executor=cluster), serial)
        config = load_config().merged_toml
        values = [0.9, 1.0]
        grid = np.round(np.arange(1.1, 1.4001, 0.05), 10)
        distributed = parametric_study(config, "wing.torsion_stiffness_factor", values, grid, model_names=("rigid",),
                                       executor=cluster)
    finally:
        cluster.close()
    here = parametric_study(config, "wing.torsion_stiffness_factor", values, grid, model_names=("rigid",))
    for a, b in zip(distributed.model("rigid").curves, here.model("rigid").curves):
        assert a.label == b.label
        assert np.array_equal(a.critical_inflow_ratio, b.critical_inflow_ratio, equal_nan=True)
        assert a.kind == b.kind


def test_the_cache_makes_a_repeated_sweep_compute_nothing(rigid, serial, tmp_path):
    cache = PointCache(tmp_path / "cache")
    first = floquet_sweep(rigid, RATIOS, cache=cache)
    computed = cache.misses
    assert computed >= len(RATIOS) and cache.hits == 0
    calls = []
    task = PointTask(rigid, AnalysisSettings())

    def counted(ratio):
        calls.append(ratio)
        return task(ratio)

    again = floquet_sweep(rigid, RATIOS, cache=cache, point_task=counted)
    assert calls == [] and cache.hits == computed
    _same(first, again)
    _same(first, serial)


def test_an_interrupted_study_resumes_from_the_cache(tmp_path):
    """The first run stops after its first value (as on Ctrl-C); the second run computes only what is missing."""
    cache = PointCache(tmp_path / "cache")
    config = load_config().merged_toml
    grid = np.round(np.arange(1.1, 1.3001, 0.05), 10)
    values = [0.9, 1.0]
    progress_calls = []

    def stop_after_first(done, total, value):
        progress_calls.append(value)
        raise KeyboardInterrupt

    partial = parametric_study(config, "wing.torsion_stiffness_factor", values, grid, model_names=("rigid",),
                               cache=cache, progress=stop_after_first)
    assert not partial.complete and list(partial.values) == [0.9]
    misses_first = cache.misses
    complete = parametric_study(config, "wing.torsion_stiffness_factor", values, grid, model_names=("rigid",),
                                cache=cache)
    assert complete.complete and cache.hits >= misses_first
    fresh = parametric_study(config, "wing.torsion_stiffness_factor", values, grid, model_names=("rigid",))
    for a, b in zip(complete.model("rigid").curves, fresh.model("rigid").curves):
        assert np.array_equal(a.critical_inflow_ratio, b.critical_inflow_ratio, equal_nan=True)


def test_the_code_fingerprint_follows_the_code_that_computes_points_only(tmp_path):
    """A changed verdict rule (sim/workflows/paper_statements.py) leaves the cache valid, a changed trim
    (sim/solvers/trim.py) invalidates it; and the modules left out are not imported by the point computation (so
    they cannot change a point), checked in a fresh interpreter."""
    import shutil
    import subprocess
    import sys
    from pathlib import Path

    from sim.workflows.point_cache import READS_POINTS_ONLY, source_fingerprint

    root = Path(__file__).resolve().parents[2]
    for package in ("sim", "ident"):
        shutil.copytree(root / package, tmp_path / package)
    before = source_fingerprint(tmp_path)
    with open(tmp_path / "sim" / "workflows" / "paper_statements.py", "a", encoding="utf-8") as file:
        file.write("\n# a changed verdict rule\n")
    assert source_fingerprint(tmp_path) == before
    with open(tmp_path / "sim" / "solvers" / "trim.py", "a", encoding="utf-8") as file:
        file.write("\n# a changed trim\n")
    assert source_fingerprint(tmp_path) != before
    modules = [path.removesuffix(".py").replace("/", ".") for path in READS_POINTS_ONLY]
    probe = ("import sys, sim.workflows.sweep, sim.solvers.stability, sim.system.models, sim.system.rigid_blade_model, "
             "sim.system.elastic_blade_model, sim.workflows.parametric, sim.workflows.point_cache; "
             f"print([m for m in {modules!r} if m in sys.modules])")
    result = subprocess.run([sys.executable, "-c", probe], capture_output=True, text=True, timeout=120, check=True)
    assert result.stdout.strip() == "[]"
