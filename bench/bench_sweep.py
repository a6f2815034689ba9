"""Benchmark: the baseline sweep (156 inflow ratios, 0.05:1.6:0.01) of either blade model and one Floquet analysis.

    python bench/bench_sweep.py [--model rigid|elastic] [--repeats 3] [--profile 20]

Prints the median wall time of the whole sweep (trim + linearisation + Floquet + labels at every point, critical
inflow ratios refined), the time split of one analysis point, and the Floquet solve against integrating the 2n
columns one by one with scipy's solve_ivp (DOP853) at equal accuracy on the same A(psi), in the same process.
Single core: run with OMP_NUM_THREADS=1 OPENBLAS_NUM_THREADS=1 for a one-core figure. ``--profile N`` also prints
the N functions with the largest cumulative time in one more (profiled, slower) sweep: where the time goes.
"""

from __future__ import annotations

import argparse
import cProfile
import pstats
import statistics
import time

import numpy as np
from scipy.integrate import solve_ivp

from ident.floquet import floquet
from ident.periodic_matrix import PeriodicMatrix
from sim.config import load_config
from sim.solvers.linearization import linearize
from sim.system.models import build_model
from sim.solvers.stability import analyze_stability
from sim.workflows.sweep import floquet_sweep, parse_inflow_range
from sim.solvers.trim import trim_windmill


def _median_time(function, repeats: int) -> tuple[float, object]:
    times, value = [], None
    for _ in range(repeats):
        start = time.perf_counter()
        value = function()
        times.append(time.perf_counter() - start)
    return statistics.median(times), value


def _columns_with_solve_ivp(periodic: PeriodicMatrix, period: float, rtol: float) -> np.ndarray:
    n = periodic.dimension
    columns = []
    for j in range(n):
        start = np.zeros(n)
        start[j] = 1.0
        solution = solve_ivp(lambda t, x: periodic(t) @ x, (0.0, period), start, method="DOP853", rtol=rtol,
                             atol=rtol * 1e-2)
        columns.append(solution.y[:, -1])
    return np.stack(columns, axis=1)


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("--model", choices=("rigid", "elastic"), default="rigid")
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--profile", type=int, default=0, metavar="N")
    args = parser.parse_args()
    model = build_model(load_config().parameters, args.model)
    ratios = parse_inflow_range("0.05:1.6:0.01")
    sweep_time, result = _median_time(lambda: floquet_sweep(model, ratios), args.repeats)
    print(f"{args.model} baseline sweep, {len(ratios)} points: median {sweep_time:.2f} s over {args.repeats} runs "
          f"({1000 * sweep_time / len(ratios):.1f} ms per point incl. critical refinement), "
          f"{result.residual_evaluations} residual evaluations")
    for entry in result.critical:
        print(f"  critical {entry.label:<12} {entry.inflow_ratio}")
    if args.profile:
        profile = cProfile.Profile()
        profile.runcall(floquet_sweep, model, ratios)
        pstats.Stats(profile).sort_stats("cumulative").print_stats(args.profile)

    # one point, split by stage
    ratio = 1.2
    trim_time, trim = _median_time(lambda: trim_windmill(model, ratio), 5)
    lin_time, system = _median_time(lambda: linearize(trim.model, trim.displacement), 5)
    periodic = PeriodicMatrix.from_samples(system.state_matrices, system.period)
    floquet_time, fl = _median_time(lambda: floquet(periodic, system.period, tolerance=1e-10), 5)
    total_time, _ = _median_time(lambda: analyze_stability(model, ratio), 5)
    print(f"one analysis point at lambda = {ratio}: total {1000 * total_time:.1f} ms = trim {1000 * trim_time:.1f} ms"
          f" + linearisation {1000 * lin_time:.1f} ms + Floquet {1000 * floquet_time:.1f} ms + labelling/rest "
          f"{1000 * (total_time - trim_time - lin_time - floquet_time):.1f} ms")

    # Floquet versus the column-by-column reference at equal accuracy
    tight = _columns_with_solve_ivp(periodic, system.period, 1e-13)
    reference = np.sort_complex(np.linalg.eigvals(tight))
    ours = np.sort_complex(fl.multipliers)
    our_error = np.max(np.abs(ours - reference)) / max(1.0, np.max(np.abs(reference)))
    for rtol in (1e-8, 1e-9, 1e-10, 1e-11):
        column_time, monodromy = _median_time(lambda: _columns_with_solve_ivp(periodic, system.period, rtol), 3)
        error = np.max(np.abs(np.sort_complex(np.linalg.eigvals(monodromy)) - reference)) / max(1.0, np.max(np.abs(reference)))
        print(f"  solve_ivp column by column rtol {rtol:.0e}: {1000 * column_time:8.1f} ms, multiplier error {error:.1e}")
        if error <= max(our_error, 1e-12) * 1.5:
            break
    print(f"  ident.floquet (n = {periodic.dimension}): {1000 * floquet_time:.2f} ms, multiplier error {our_error:.1e}, "
          f"{fl.steps} steps; ratio solve_ivp / floquet = {column_time / floquet_time:.0f}")


if __name__ == "__main__":
    main()
