"""Control-system (pitch-link) flexibility of the elastic blade: blade torsion frequency and elastic-baseline critical
inflow ratios versus the control-system stiffness K_c.

    OPENBLAS_NUM_THREADS=1 python bench/bench_control_stiffness.py [--inflow 0.9:1.6:0.01]
        [--stiffness yoke,67200,33600,16800]

Each row is the baseline configuration with one change of ``[elastic_blade]``, made through the configuration
(``load_config(overrides=...)``, as a user file would): "yoke" is the baseline, torsion_restraint = "yoke_from_root"
(the elastic torsion clamped at the rotor centre, the yoke inboard of the 0.11 R pitch bearing twisting with the deck
GJ); a number is torsion_restraint = "control_system_at_pitch_bearing" with control_system_stiffness = K_c [ft lb/rad]
(the yoke does not pitch, the blade is held at the bearing by the spring). 33,600 ft lb/rad is the XV-15's 22,400 per
blade (NASA/TP-2004-212262 p. 13) x 1.5 (property_scale); 67,200 and 16,800 bracket it by a factor of two.

Columns: the lowest in-vacuo rotating blade torsion frequency [per rev] (undeformed blade, ``natural_modes`` of
``blade_beam``, the model's 10 elements) at 0 and 50 deg collective; from the package's sweep of the elastic model
(``sim.workflows.sweep.floquet_sweep``, as ``whirl sweep --model elastic``: trim, Floquet, continuous labels, Brent-refined
zero crossings) the wing chord mode "c" and wing torsion mode "t" critical inflow ratios ("R": real multiplier,
1/rev divergence) and every other mode that becomes unstable in the sweep. Also printed: the effective root torsion
spring of the yoke in the baseline, (int_root^bearing dx / GJ)^-1, which K_c replaces, and, for comparison, the figures
an earlier, independent implementation of the same physics reported (two or three decimals).
"""

from __future__ import annotations

import argparse
import math
import time
from dataclasses import dataclass

import numpy as np

from sim.config import load_config
from sim.structure.blade_fe_sampling import blade_beam
from sim.system.models import build_model
from sim.parameters import SystemParameters
from sim.structure.rotating_beam import ModeKind, natural_modes, pitch_bearing_radius, xv15_section_properties
from sim.workflows.sweep import floquet_sweep, parse_inflow_range
from sim.units import FOOT, POUND_FORCE

FOOT_POUND_PER_RADIAN = POUND_FORCE * FOOT  # [N m/rad]
FREQUENCY_COLLECTIVES_DEG = (0.0, 50.0)
FREQUENCY_MODE_COUNT = 8
YOKE = "yoke"
# an earlier implementation (spring at the 0.11 R bearing, inboard torsion removed, FE + modes + residual; same sweep):
# K_c -> (torsion frequency at 0 / 50 deg, c, t, other)
EARLIER_IMPLEMENTATION = {
    None: ((5.75, 5.65), 1.217, 1.350, "-"),
    67200.0: ((5.39, 5.28), 1.210, 1.283, "b 1.475"),
    33600.0: ((4.94, 4.81), 1.226, 1.213, "b 1.331"),
    16800.0: ((4.19, 4.04), 1.230, 1.114, "b 1.171"),
}


@dataclass(frozen=True)
class Instability:
    label: str
    inflow_ratio: float
    frequency_per_rev: float
    real_multiplier: bool


@dataclass(frozen=True)
class ControlStiffnessRow:
    """Measured figures of one torsion restraint (``stiffness_ft_lb_per_rad`` None: the yoke from the root)."""

    stiffness_ft_lb_per_rad: float | None
    torsion_frequency_per_rev: tuple[float, ...]  # at FREQUENCY_COLLECTIVES_DEG
    instabilities: tuple[Instability, ...]  # every mode unstable in the sweep, by inflow ratio
    sweep_complete: bool
    wall_time_seconds: float

    def critical(self, label: str) -> Instability | None:
        return next((entry for entry in self.instabilities if entry.label == label), None)


def parameters_for(stiffness_text: str) -> SystemParameters:
    """The baseline with the torsion restraint of ``stiffness_text`` ("yoke" or K_c in ft lb/rad)."""
    if stiffness_text == YOKE:
        overrides = {"elastic_blade": {"torsion_restraint": "yoke_from_root"}}
    else:
        overrides = {"elastic_blade": {"torsion_restraint": "control_system_at_pitch_bearing",
                                       "control_system_stiffness": f"{float(stiffness_text)!r} ft*lb/rad"}}
    return load_config(overrides=overrides).parameters


def torsion_frequency_per_rev(parameters: SystemParameters, collective_deg: float) -> float:
    modes = natural_modes(blade_beam(parameters, math.radians(collective_deg)), FREQUENCY_MODE_COUNT)
    return float(modes.frequency_per_rev[modes.indices_of(ModeKind.TORSION)[0]])


def yoke_root_spring(parameters: SystemParameters) -> float:
    """(int dx / GJ)^-1 from the blade root to the pitch bearing [N m/rad], exact for the piecewise linear GJ."""
    section = xv15_section_properties(parameters)
    bearing = pitch_bearing_radius(parameters)
    edges = np.unique(np.concatenate([[section.radius[0]], section.radius[section.radius < bearing], [bearing]]))
    flexibility = 0.0
    for start, end in zip(edges[:-1], edges[1:]):
        low, high = section.interpolate("torsional_stiffness", np.array([start, end]))
        flexibility += (end - start) * (math.log(high / low) / (high - low) if high != low else 1.0 / low)
    return 1.0 / flexibility


def measure(stiffness_text: str, inflow_ratios: np.ndarray) -> ControlStiffnessRow:
    parameters = parameters_for(stiffness_text)
    frequencies = tuple(torsion_frequency_per_rev(parameters, c) for c in FREQUENCY_COLLECTIVES_DEG)
    start = time.perf_counter()
    sweep = floquet_sweep(build_model(parameters, "elastic"), inflow_ratios, model_name="elastic")
    wall = time.perf_counter() - start
    found = sorted((entry for entry in sweep.critical if entry.inflow_ratio is not None),
                   key=lambda entry: entry.inflow_ratio)
    instabilities = tuple(Instability(e.label, e.inflow_ratio, e.frequency_per_rev, e.real_multiplier) for e in found)
    stiffness = None if stiffness_text == YOKE else float(stiffness_text)
    return ControlStiffnessRow(stiffness, frequencies, instabilities, sweep.complete, wall)


def _critical_text(entry: Instability | None) -> str:
    if entry is None:
        return "stable"
    return f"{entry.inflow_ratio:.4f}" + ("R" if entry.real_multiplier else " ")


def _stiffness_text(stiffness: float | None) -> str:
    return "yoke (baseline)" if stiffness is None else f"{stiffness:,.0f}"


def _others_text(row: ControlStiffnessRow) -> str:
    others = [f"{e.label} {e.inflow_ratio:.4f}{' (real multiplier)' if e.real_multiplier else ''} "
              f"at {e.frequency_per_rev:.3f}/rev" for e in row.instabilities if e.label not in ("c", "t")]
    return ", ".join(others) or "-"


def print_table(rows: list[ControlStiffnessRow], inflow_text: str, yoke_spring: float) -> None:
    print(f"Elastic blade: control-system stiffness K_c at the pitch bearing; elastic baseline sweeps over "
          f"{inflow_text}")
    print(f"baseline (yoke from the root): effective root torsion spring of the yoke (int dx/GJ)^-1 = "
          f"{yoke_spring / FOOT_POUND_PER_RADIAN:,.0f} ft lb/rad")
    collectives = " / ".join(f"{c:.0f}" for c in FREQUENCY_COLLECTIVES_DEG)
    header = (f"{'K_c [ft lb/rad]':<18}{'blade T1 [/rev] at ' + collectives + ' deg':>30}{'c':>10}{'t':>10}"
              f"{'sweep s':>9}  other unstable modes")
    print(header)
    print("-" * len(header))
    for row in rows:
        frequencies = " / ".join(f"{f:.3f}" for f in row.torsion_frequency_per_rev)
        critical = f"{_critical_text(row.critical('c')):>10}{_critical_text(row.critical('t')):>10}"
        print(f"{_stiffness_text(row.stiffness_ft_lb_per_rad):<18}{frequencies:>30}{critical}"
              f"{row.wall_time_seconds:>9.1f}  {_others_text(row)}" + ("" if row.sweep_complete else "  INCOMPLETE"))
    print("c = wing chord mode, t = wing torsion mode ('R': real multiplier, 1/rev divergence); critical inflow "
          "ratios V/(Omega R) of the first zero crossing of each mode's real part")
    print("\nreported by an earlier implementation of the same physics (same sweep):")
    for row in rows:
        if row.stiffness_ft_lb_per_rad not in EARLIER_IMPLEMENTATION:
            continue
        frequencies, chord, torsion, other = EARLIER_IMPLEMENTATION[row.stiffness_ft_lb_per_rad]
        frequency_text = " / ".join(f"{f:.2f}" for f in frequencies)
        print(f"{_stiffness_text(row.stiffness_ft_lb_per_rad):<18}{frequency_text:>30}{chord:>10.3f}{torsion:>10.3f}"
              f"{'':>9}  {other}")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--inflow", default="0.9:1.6:0.01", help="inflow ratios of every sweep, start:stop:step")
    parser.add_argument("--stiffness", default="yoke,67200,33600,16800",
                        help="comma-separated rows: 'yoke' (baseline) or K_c in ft lb/rad")
    arguments = parser.parse_args()
    inflow_ratios = parse_inflow_range(arguments.inflow)
    rows = [measure(text.strip(), inflow_ratios) for text in arguments.stiffness.split(",")]
    print_table(rows, arguments.inflow, yoke_root_spring(load_config().parameters))


if __name__ == "__main__":
    main()
