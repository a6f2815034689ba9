"""Calibrate the same two unknowns as bench/calibrate_rigid_baseline.py on the elastic-blade analysis instead (the
second direction of the design's calibration protocol), so that the reproduction shows which conclusions depend on the
calibration.

Unknowns (not given by the paper; shared/reference/README.md): the pylon pitch inertia about its centre of mass and
the wing structural loss factor g. Targets (paper IV, elastic-blade analysis): wing torsion 1/rev divergence at
V/(Omega R) = 1.22 and wing chord instability at 1.38. Every other input stays as in sim/data/xv15-two-blade.toml.

Bounds come from data, not from the fit (shared/reference/README.md): NASA/TP-2004-212262's stick model treats the
XV-15 nacelle alone (1,583 lb) as a uniform 91.9 in beam, about 240 slug ft^2 about its centre, and the hub and drive
train add to it; a lighter wind-tunnel nacelle (the paper's baseline is Johnson's model, not the aircraft) may have
less: pitch inertia 150-650 slug ft^2 (650: a solid 12 ft nacelle, the first guess of the rigid calibration). The
rigid calibration's 86 slug ft^2 lies below this bound. Loss factor g 0.001-0.08 (0.08: CAMRAD II's upper wing QDAMP
read as a loss factor). ``--lowest-inertia`` moves the lower bound (30 shows what an unconstrained inertia would do).

Method: a scan of the bounded plane (log-spaced inertia), then Nelder-Mead on the summed squared misses from the best
scanned point, each evaluation an elastic sweep over 0.9:1.7:0.05 refined by Brent's method. Another mode unstable
below the targets (the paper's elastic baseline has none) adds the square of how far below 1.7 it goes unstable. A
target mode that stays stable counts as unstable at 1.9. Prints every evaluation and the closest values, which are
written into sim/data/xv15-two-blade-elastic-calibration.toml with this output as their source.

    OPENBLAS_NUM_THREADS=1 python bench/calibrate_elastic_baseline.py [--workers 2] [--evaluations 20] [--lowest-inertia 30]
"""

from __future__ import annotations

import argparse
import math
import time

import numpy as np
from scipy.optimize import minimize

from sim.config import load_config
from sim.workflows.execution import ProcessPoolExecutor, SerialExecutor
from sim.system.models import build_model
from sim.workflows.sweep import floquet_sweep

TARGETS = {"t": 1.22, "c": 1.38}
GRID = np.round(np.arange(0.9, 1.7001, 0.05), 10)
STABLE_AS = 1.9
PLAUSIBLE_INERTIA_BOUNDS = (150.0, 650.0)  # slug ft^2
LOSS_FACTOR_BOUNDS = (0.001, 0.08)
SCAN_INERTIA = (30.0, 50.0, 86.0, 150.0, 200.0, 260.0, 450.0, 650.0)  # those inside the bounds are scanned
SCAN_LOSS_FACTOR = (0.001, 0.005, 0.02, 0.05)


def evaluate(pitch_inertia: float, loss_factor: float, executor) -> tuple[float, dict, list]:
    overrides = {"pylon": {"pitch_inertia": f"{float(pitch_inertia)!r} slug*ft^2"},
                 "wing": {"structural_loss_factor": float(loss_factor)}}
    model = build_model(load_config(overrides=overrides).parameters, "elastic")
    sweep = floquet_sweep(model, GRID, executor=executor)
    found = {}
    for label in TARGETS:
        entry = sweep.critical_entry(label)
        found[label] = (GRID[0] if entry.unstable_from_start else
                        STABLE_AS if entry.inflow_ratio is None else entry.inflow_ratio)
    others = [(c.label, GRID[0] if c.unstable_from_start else c.inflow_ratio) for c in sweep.critical
              if c.unstable and c.label not in TARGETS]
    miss = sum((found[label] - target) ** 2 for label, target in TARGETS.items())
    miss += sum(max(0.0, min(TARGETS.values()) - ratio) ** 2 for _, ratio in others)
    return miss, found, others


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("--workers", type=int, default=1)
    parser.add_argument("--evaluations", type=int, default=20, help="Nelder-Mead evaluations after the scan")
    parser.add_argument("--lowest-inertia", type=float, default=PLAUSIBLE_INERTIA_BOUNDS[0],
                        help="lower bound of the pylon pitch inertia [slug ft^2]")
    arguments = parser.parse_args()
    inertia_bounds = (arguments.lowest_inertia, PLAUSIBLE_INERTIA_BOUNDS[1])
    executor = ProcessPoolExecutor(arguments.workers) if arguments.workers > 1 else SerialExecutor()
    history = []
    start_time = time.perf_counter()

    def run(pitch_inertia: float, loss_factor: float) -> float:
        miss, found, others = evaluate(pitch_inertia, loss_factor, executor)
        history.append((miss, pitch_inertia, loss_factor, found, others))
        print(f"{len(history):3d} {time.perf_counter() - start_time:6.0f} s  pitch_inertia {pitch_inertia:7.2f} "
              f"slug ft^2  g {loss_factor:.5f}  t {found['t']:.4f}  c {found['c']:.4f}  rms miss "
              f"{math.sqrt(miss / 2):.4f}" + (f"  other instabilities {others}" if others else ""), flush=True)
        return miss

    low = np.array([math.log(inertia_bounds[0]), LOSS_FACTOR_BOUNDS[0]])
    high = np.array([math.log(inertia_bounds[1]), LOSS_FACTOR_BOUNDS[1]])

    def objective(scaled):
        inside = np.clip(scaled, 0.0, 1.0)
        x = low + inside * (high - low)
        return run(math.exp(x[0]), float(x[1])) + 10.0 * float(np.sum((scaled - inside) ** 2))

    try:
        for inertia in (i for i in SCAN_INERTIA if inertia_bounds[0] <= i <= inertia_bounds[1]):
            for loss_factor in SCAN_LOSS_FACTOR:
                run(inertia, loss_factor)
        best = min(history, key=lambda item: item[0])
        start = (np.array([math.log(best[1]), best[2]]) - low) / (high - low)
        minimize(objective, start, method="Nelder-Mead",
                 options={"maxfev": arguments.evaluations, "xatol": 0.005, "fatol": 1e-7,
                          "initial_simplex": np.vstack([start, start + [0.08, 0.0], start + [0.0, 0.08]])})
    finally:
        executor.close()
    miss, inertia, loss_factor, found, others = min(history, key=lambda item: item[0])
    print(f'closest: [pylon] pitch_inertia = "{inertia:.2f} slug*ft^2", [wing] structural_loss_factor = '
          f"{loss_factor:.5f} -> t {found['t']:.4f} (paper 1.22), c {found['c']:.4f} (paper 1.38), rms miss "
          f"{math.sqrt(miss / 2):.4f}; other instabilities: {others or 'none'}")


if __name__ == "__main__":
    main()
