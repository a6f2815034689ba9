"""Benchmark: where one Floquet point's time goes, and the floor of each part on this machine.

    python bench/bench_point_floor.py [--model rigid|elastic] [--inflow 1.2] [--repeats 41]

Run single-threaded (the script sets OPENBLAS_NUM_THREADS=1 and XLA's single-thread flags before importing NumPy
and JAX). Prints medians of ``--repeats`` calls, after one unmeasured one:
  1. the point (``sim.solvers.stability.analyze_point``) and its parts: trim, linearisation (the Jacobians at the
     azimuth samples of one blade passage), labels, the Floquet solve (monodromy and periodic eigenvectors);
  2. the compiled residual per call at batches of 1 to 256 states, next to a trivial compiled function of the same
     arguments (the dispatch cost): a call of a few states costs what one costs, so a batch over inflow ratios would
     make the trim's calls nearly free;
  3. the exact Jacobians per state at batches of 1 and 8 (state by state in one compiled loop: a batch shares the
     call's fixed cost, the states' work adds up);
  4. the Floquet solve against the matrix products it needs: its steps, and the time of as many batched
     (2n x 2n) products as the sixth-order Magnus steps' exponentials take, at the measured single-thread rate.
"""

from __future__ import annotations

import argparse
import os

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")
os.environ.setdefault("OMP_NUM_THREADS", "1")
os.environ.setdefault("XLA_FLAGS", "--xla_cpu_multi_thread_eigen=false intra_op_parallelism_threads=1")

import numpy as np  # noqa: E402
from bench_floquet import median_time  # noqa: E402  (bench/ is the script's directory: one timing rule)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--model", default="rigid", choices=("rigid", "elastic"))
    parser.add_argument("--inflow", type=float, default=1.2)
    parser.add_argument("--repeats", type=int, default=41)
    arguments = parser.parse_args()
    import jax

    from ident.floquet import floquet
    from ident.periodic_matrix import PeriodicMatrix
    from sim.config import load_config
    from sim.solvers.linearization import linearize
    from sim.solvers.mode_labels import label_groups
    from sim.solvers.stability import analyze_point
    from sim.solvers.trim import trim_windmill
    from sim.system.models import build_model

    repeats = arguments.repeats
    model = build_model(load_config().parameters, arguments.model)
    inflow = arguments.inflow
    trim = trim_windmill(model, inflow)
    system = linearize(trim.model, trim.displacement)
    groups = label_groups(trim.model)
    n = system.mass.shape[1]
    weight = sum(np.diag(group.weight) for group in groups)
    harmonic_weights = np.concatenate([weight / np.max(weight), np.zeros(n)])

    def solve():
        periodic = PeriodicMatrix.from_samples(system.state_matrices, system.period)
        return floquet(periodic, system.period, tolerance=1e-10, harmonic_weights=harmonic_weights,
                       passage_symmetry=system.state_passage_symmetry, passages=system.passages)

    print(f"{arguments.model}-blade model, {n} coordinates, lambda = {inflow:g}, medians of {repeats}, one thread; "
          f"load average {os.getloadavg()[0]:.2f}")
    parts = {
        "whole point (analyze_point)": lambda: analyze_point(model, inflow),
        "trim": lambda: trim_windmill(model, inflow),
        f"linearisation ({len(system.times) // system.passages} azimuth samples computed)":
            lambda: linearize(trim.model, trim.displacement),
        "labels": lambda: label_groups(trim.model),
        "Floquet solve": solve,
    }
    print("1. the point and its parts [ms]")
    for name, function in parts.items():
        print(f"   {name:<52}{1e3 * median_time(function, repeats):9.2f}")

    point_model = trim.model
    q = trim.displacement
    print("2. compiled residual per call [us] (and per state)")
    packed = point_model.evaluation.packed
    trivial = jax.jit(lambda vector, t, q, qd, qdd: vector[: q.shape[1]] * t[:, None] + q + qd + qdd)
    for batch in (1, 8, 16, 64, 128, 256):
        states = np.repeat(q[None], batch, axis=0)
        zeros = np.zeros_like(states)
        times = np.linspace(0.0, 0.05, batch)
        seconds = median_time(lambda: point_model.residual(times, states, zeros, zeros), repeats)
        dispatch = median_time(lambda: np.asarray(trivial(packed.vector, times, states, zeros, zeros)), repeats)
        print(f"   batch {batch:>4}: {1e6 * seconds:9.1f} ({1e6 * seconds / batch:7.1f} per state); a trivial "
              f"compiled function of the same arguments {1e6 * dispatch:7.1f}")
    print("3. exact Jacobians (K, C, M) per call [ms] (and per state)")
    for batch in (1, 8):
        states = np.repeat(q[None], batch, axis=0)
        zeros = np.zeros_like(states)
        times = np.linspace(0.0, 0.05, batch)
        seconds = median_time(lambda: point_model.jacobians(times, states, zeros, zeros), repeats)
        print(f"   batch {batch:>4}: {1e3 * seconds:9.2f} ({1e3 * seconds / batch:7.3f} per state)")
    result = solve()
    size = 2 * n
    steps = result.matrix_evaluations // 3  # three Gauss nodes per sixth-order Magnus step
    left, right = np.random.default_rng(0).standard_normal((2, steps, size, size))
    product = median_time(lambda: left @ right, repeats)
    rate = steps * 2 * size**3 / product
    solve_seconds = median_time(solve, repeats)
    print(f"4. Floquet solve {1e3 * solve_seconds:.2f} ms: {steps} Magnus steps, {result.matrix_evaluations} "
          f"evaluations of A(psi), integrated passages {result.integrated_passages}; one batched {size} x {size} "
          f"product per step takes {1e3 * product:.3f} ms ({rate / 1e9:.1f} GFlop/s): the solve costs "
          f"{solve_seconds / product:.1f} such products per step (exponential by scaling and squaring, the Magnus "
          f"commutators, the ordered products)")


if __name__ == "__main__":
    main()
