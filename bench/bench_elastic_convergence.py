"""Convergence of the elastic-blade model with the number of blade finite elements and of retained blade modes.

    python bench/bench_elastic_convergence.py [--inflow 1.0:1.6:0.05]

For each discretisation: the rotating in-vacuo blade frequencies at the baseline rotor speed (first flap, lag and
torsion, per rev, at zero collective and at the collective of the windmill trim at lambda = 1.2) and the critical
inflow ratios of the wing chord and torsion / zeta1 modes from a Floquet sweep over ``--inflow`` (critical values
refined). Elements: 4 to 24 at 5 modes; modes: 3 to 8 at 10 elements, with the modes about the deflected trim shape
(default) and about the undeformed blade (the defaults are 10 elements and 5 modes, 2 of them torsion; 3 modes have
2 torsion modes and 1 flap-lag mode, 4 have 2 and 2).
"""

from __future__ import annotations

import argparse
import math
import time

import numpy as np

from sim.config import load_config
from sim.system.elastic_blade_model import ElasticBladeModel
from sim.system.operating_point import OperatingPoint
from sim.structure.rotating_beam import ModeKind, natural_modes
from sim.structure.blade_fe_sampling import blade_beam
from sim.workflows.sweep import floquet_sweep, parse_inflow_range
from sim.solvers.trim import trim_windmill


def _first_frequencies(parameters, collective: float, element_count: int) -> str:
    modes = natural_modes(blade_beam(parameters, collective, element_count), 8)
    values = []
    for kind in (ModeKind.FLAP, ModeKind.LAG, ModeKind.TORSION):
        per_rev = modes.frequency_per_rev[modes.indices_of(kind)]
        values.append(f"{per_rev[0]:.4f}" if per_rev.size else "  -   ")
    return " ".join(values)


def _critical(model, ratios) -> str:
    """Chord-mode critical inflow ratio and the first 1/rev divergence (real multiplier), whatever its label: near
    1/rev the wing torsion, zeta1 and teeter modes mix and a sweep started at high lambda may name it differently."""
    result = floquet_sweep(model, ratios)
    found = [c for c in result.critical if c.inflow_ratio is not None]
    chord = [c.inflow_ratio for c in found if c.label == "c"]
    divergence = sorted((c.inflow_ratio, c.label) for c in found if c.real_multiplier)
    text = f"chord {chord[0]:.4f}" if chord else "chord stable"
    if divergence:
        text += f", 1/rev divergence {divergence[0][0]:.4f} ({divergence[0][1]})"
    return text


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("--inflow", default="1.0:1.6:0.05")
    args = parser.parse_args()
    parameters = load_config().parameters
    ratios = parse_inflow_range(args.inflow)
    trim = trim_windmill(ElasticBladeModel(parameters, OperatingPoint(0.0, 0.0)), 1.2)
    high = trim.collective
    print(f"blade frequencies [per rev] flap lag torsion at 0 deg | at {math.degrees(high):.1f} deg (trim, lambda 1.2);"
          f" critical inflow ratios over {args.inflow}")
    for elements in (4, 6, 10, 16, 24):
        start = time.perf_counter()
        model = ElasticBladeModel(parameters, OperatingPoint(0.0, 0.0), element_count=elements)
        text = _critical(model, ratios)
        print(f"  {elements:2d} elements, 5 modes: {_first_frequencies(parameters, 0.0, elements)} | "
              f"{_first_frequencies(parameters, high, elements)} | {text}  ({time.perf_counter() - start:.1f} s)")
    for about_trim in (True, False):
        for modes in (3, 4, 5, 6, 8):
            start = time.perf_counter()
            model = ElasticBladeModel(parameters, OperatingPoint(0.0, 0.0), mode_count=modes,
                                      modes_about_trim_deflection=about_trim)
            basis = "about the deflected trim" if about_trim else "about the undeformed blade"
            print(f"  10 elements, {modes} modes {basis}: {_critical(model, ratios)}  "
                  f"({time.perf_counter() - start:.1f} s)")


if __name__ == "__main__":
    main()
