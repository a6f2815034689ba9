"""Calibrate the two least-known baseline inputs on the rigid-blade analysis only (design.md calibration protocol).

Unknowns calibrated: the pylon pitch inertia about its centre of mass (it sets the wing torsion frequency with the
pylon) and the wing structural loss factor g (it shifts every wing mode's damping, the chord mode's most), neither of
which the paper gives. Targets (paper IV, rigid-blade analysis, Fig. 5/6):
wing torsion 1/rev divergence at V/(Omega R) = 1.26 and wing chord instability at 1.18.
Every other value of the baseline stays as documented in sim/data/xv15-two-blade.toml; elastic-blade results and
parametric trends are predictions.

    python bench/calibrate_rigid_baseline.py            # prints the calibrated values to write into the TOML

Method: Broyden iterations on (log pitch inertia, loss factor) with the critical inflow ratios from coarse sweeps
refined by Brent's method.
"""

from __future__ import annotations

import math
import sys

import numpy as np

from sim.config import load_config
from sim.system.models import build_model
from sim.workflows.sweep import floquet_sweep
from sim.units import SLUG, FOOT

TARGETS = {"t": 1.26, "c": 1.18}
GRID = np.round(np.arange(0.80, 1.75001, 0.05), 10)
SLUG_FT2 = SLUG * FOOT**2


def critical(pitch_inertia_slug_ft2: float, loss_factor: float) -> np.ndarray:
    overrides = {
        "pylon": {"pitch_inertia": f"{float(pitch_inertia_slug_ft2)!r} slug*ft^2"},
        "wing": {"structural_loss_factor": float(loss_factor)},
    }
    model = build_model(load_config(overrides=overrides).parameters, "rigid")
    result = floquet_sweep(model, GRID)
    values = []
    for label in TARGETS:
        value = result.critical_inflow_ratio(label)
        values.append(np.nan if value is None else value)
    return np.array(values)


def main() -> int:
    start = (float(sys.argv[1]), float(sys.argv[2])) if len(sys.argv) == 3 else (80.0, 0.01)
    x = np.array([math.log(start[0]), start[1]])

    def unknowns(x):
        return math.exp(x[0]), x[1]

    target = np.array(list(TARGETS.values()))
    f = critical(*unknowns(x)) - target
    print(f"start  pitch {math.exp(x[0]):8.2f}  g {x[1]:.4f}  error {f}")
    jacobian = np.zeros((2, 2))
    for j, dx_j in enumerate((0.05, 0.002)):
        dx = np.zeros(2)
        dx[j] = dx_j
        jacobian[:, j] = (critical(*unknowns(x + dx)) - target - f) / dx_j
    for iteration in range(12):
        if not np.all(np.isfinite(f)) or not np.all(np.isfinite(jacobian)):
            print("a critical inflow ratio is missing in the grid: move the start point", file=sys.stderr)
            return 1
        step = np.linalg.solve(jacobian, -f)
        step = np.clip(step, [-0.5, -0.01], [0.5, 0.01])
        x_new = x + step
        x_new[1] = max(x_new[1], 0.0)
        step = x_new - x
        f_new = critical(*unknowns(x_new)) - target
        print(f"iter {iteration} pitch {math.exp(x_new[0]):8.2f}  g {x_new[1]:.4f}  error {f_new}")
        if np.all(np.isfinite(f_new)):
            jacobian += np.outer((f_new - f) - jacobian @ step, step) / (step @ step)
            x, f = x_new, f_new
        else:
            x = x + 0.5 * step
            f = critical(*unknowns(x)) - target
        if np.max(np.abs(f)) < 2e-3:
            break
    print(f'[pylon] pitch_inertia = "{math.exp(x[0]):.2f} slug*ft^2"')
    print(f"[wing] structural_loss_factor = {x[1]:.5f}")
    print(f"critical inflow ratios t, c: {f + target} (targets {target})")
    return 0


if __name__ == "__main__":
    sys.exit(main())
