"""Benchmark of the 15-DOF rotating-beam element: frequency convergence with element count, the XV-15 blade
frequencies versus collective, and timings.

1. Uniform rotating cantilever (nu = Omega sqrt(m L^4 / EI)): first three flap frequencies lambda = omega
   sqrt(m L^4 / EI) against the published table (Wright, Smith, Thresher & Wang 1982, Table 1; Hodges & Rutkowski
   1981, Table 1); relative error against a Richardson extrapolation (order 4) of the 64- and 128-element values,
   and the observed order log2(e_N / e_2N) (errors near 1e-8 reach the precision of that reference).
2. XV-15 blade (deck of sim/data, x1.5 for two blades, clamped at r = 0, 48 rad/s): first flap, lag and torsion
   frequencies per rev versus element count, at 0 and 70 deg collective.
3. XV-15 rotating frequencies versus collective at 0.75 R (0..70 deg; pitch outboard of the bearing at 0.11 R):
   the two lowest bending modes with their lag (in-plane) energy fractions, the modes classified lag / flap /
   torsion, and the lag table assumed by the rigid-blade model (sim/data/xv15-two-blade.toml) for comparison.
4. Timings: assembly and eigen-solution, median of several runs.

Run:  python bench/bench_beam_convergence.py [--runs 5] [--elements 40]
"""

from __future__ import annotations

import argparse
import dataclasses
import math
import statistics
import time

import numpy as np

from sim.structure.beam_element import ControlPitch, SpanwiseSectionProperties
from sim.config import load_config
from sim.structure.rotating_beam import (
    ModeKind,
    RootBoundary,
    assemble_rotating_beam,
    blade_control_pitch,
    blade_mesh,
    natural_modes,
    xv15_blade_mesh,
    xv15_frequencies_versus_collective,
    xv15_section_properties,
)

PUBLISHED = {  # Wright et al. 1982, Table 1 (four decimals)
    0: (3.5160, 22.0345, 61.6972),
    6: (7.3604, 26.8091, 66.6839),
    12: (13.1702, 37.6031, 79.6145),
}
UNIFORM_MESHES = (2, 4, 8, 16, 32)
XV15_MESHES = (5, 10, 20, 40, 80, 160)


def uniform_flap(nu: float, elements: int) -> np.ndarray:
    """First three nondimensional flap frequencies of a uniform cantilever (L = m = EI_flap = 1, EI_lag = 10)."""
    properties = SpanwiseSectionProperties.uniform(0.0, 1.0, 1.0, 1.0, 10.0, 1.0, 1.0e5, 1.0e-4, 0.0)
    model = assemble_rotating_beam(properties, ControlPitch(0.0), nu, blade_mesh(0.0, 1.0, elements),
                                   RootBoundary.CLAMPED)
    return natural_modes(model, 14).frequencies_of(ModeKind.FLAP)[:3]


def print_uniform_convergence() -> None:
    print("1. Uniform rotating cantilever, first three flap frequencies lambda (Hermite cubic, O(h^4) expected)")
    for nu, published in PUBLISHED.items():
        fine, finer = uniform_flap(nu, 64), uniform_flap(nu, 128)
        reference = finer + (finer - fine) / 15.0
        print(f"   nu = {nu}: published (Wright et al. 1982, Table 1) "
              + ", ".join(f"{v:.4f}" for v in published) + "; extrapolated "
              + ", ".join(f"{v:.6f}" for v in reference)
              + f"; max |extrapolated - published| {np.abs(reference - np.array(published)).max():.1e}")
        print("     N   lambda_1     lambda_2     lambda_3      rel. error 1..3                   order 1..3")
        previous = None
        for elements in UNIFORM_MESHES:
            values = uniform_flap(nu, elements)
            error = values / reference - 1.0
            order = "" if previous is None else "  ".join(f"{o:5.2f}" for o in np.log2(previous / error))
            print(f"   {elements:3d}  " + "  ".join(f"{v:11.6f}" for v in values) + "   "
                  + "  ".join(f"{e:9.2e}" for e in error) + "   " + order)
            previous = error


def xv15_first_frequencies(parameters, properties, collective: float, elements: int) -> tuple[float, float, float]:
    model = assemble_rotating_beam(properties, blade_control_pitch(parameters, collective),
                                   parameters.rotor.rotational_speed, xv15_blade_mesh(parameters, elements),
                                   RootBoundary.CLAMPED)
    modes = natural_modes(model, 8)
    per_rev = modes.frequency_per_rev
    return tuple(float(per_rev[modes.indices_of(kind)[0]]) for kind in (ModeKind.FLAP, ModeKind.LAG, ModeKind.TORSION))


def print_xv15_convergence(parameters) -> None:
    print("\n2. XV-15 blade, clamped at r = 0, 48 rad/s: first flap / lag / torsion [per rev] versus elements")
    print("   (reference/README, computed by others: flap ~1.52, lag ~1.78 at zero collective)")
    properties = xv15_section_properties(parameters)
    untwisted = dataclasses.replace(properties, pretwist=np.zeros_like(properties.pretwist))
    for label, blade, collective_deg in (("deck pretwist, collective 0 deg", properties, 0.0),
                                         ("deck pretwist, collective 70 deg", properties, 70.0),
                                         ("pretwist removed (uncoupled), 0 deg", untwisted, 0.0)):
        print(f"   {label}")
        print("     N    flap      lag       torsion    change from previous N (flap, lag, torsion)")
        previous = None
        for elements in XV15_MESHES:
            values = np.array(xv15_first_frequencies(parameters, blade, math.radians(collective_deg), elements))
            change = "" if previous is None else "  ".join(f"{c:9.1e}" for c in values / previous - 1.0)
            print(f"   {elements:4d}  " + "  ".join(f"{v:8.5f}" for v in values) + "   " + change)
            previous = values


def print_collective_table(parameters, elements: int) -> None:
    print(f"\n3. XV-15 rotating frequencies [per rev] versus collective at 0.75 R ({elements} elements)")
    print("   mode 1, mode 2: the two lowest bending modes (lag fraction = in-plane share of kinetic energy);")
    print("   lag / flap: the lowest mode whose dominant energy is lag / flap; rigid-model lag: assumed table of")
    print("   sim/data/xv15-two-blade.toml (rigid_blade.lag_table_frequency_per_rev)")
    collectives = np.arange(0.0, 70.1, 5.0)
    table = xv15_frequencies_versus_collective(parameters, np.radians(collectives), elements, mode_count=8)
    rigid = parameters.rigid_blade
    rigid_lag = np.interp(collectives, rigid.lag_table_collective_deg, rigid.lag_table_frequency_per_rev)
    print("   coll.   mode 1 (lag fr.)   mode 2 (lag fr.)   lag      flap     torsion   rigid-model lag")
    for row, collective in enumerate(collectives):
        modes = natural_modes(
            assemble_rotating_beam(
                xv15_section_properties(parameters),
                blade_control_pitch(parameters, math.radians(collective)),
                parameters.rotor.rotational_speed, xv15_blade_mesh(parameters, elements), RootBoundary.CLAMPED),
            2)
        first, second = modes.frequency_per_rev
        fractions = modes.energy_fractions[:, 1]
        print(f"   {collective:4.0f}   {first:7.4f} ({fractions[0]:.3f})   {second:7.4f} ({fractions[1]:.3f})   "
              f"{table.lag_frequency_per_rev[row]:7.4f}  {table.flap_frequency_per_rev[row]:7.4f}  "
              f"{table.torsion_frequency_per_rev[row]:7.4f}   {rigid_lag[row]:7.3f}")


def median_time(function, runs: int) -> tuple[float, float, float]:
    samples = []
    for _ in range(runs):
        start = time.perf_counter()
        function()
        samples.append(time.perf_counter() - start)
    return statistics.median(samples), min(samples), max(samples)


def print_timings(parameters, runs: int) -> None:
    print(f"\n4. Timings (median of {runs}, min-max), XV-15 blade, 8 lowest modes")
    properties = xv15_section_properties(parameters)
    pitch = blade_control_pitch(parameters, 0.3)
    omega = parameters.rotor.rotational_speed
    print("     N    DOFs   assembly [ms]           eigen-solution [ms]")
    for elements in (10, 20, 40, 80, 160):
        nodes = xv15_blade_mesh(parameters, elements)
        model = assemble_rotating_beam(properties, pitch, omega, nodes, RootBoundary.CLAMPED)
        assembly = median_time(lambda: assemble_rotating_beam(properties, pitch, omega, nodes, RootBoundary.CLAMPED),
                               runs)
        eigen = median_time(lambda: natural_modes(model, 8), runs)
        print(f"   {elements:4d}  {model.free_dofs.size:5d}   "
              f"{1e3 * assembly[0]:7.2f} ({1e3 * assembly[1]:.2f}-{1e3 * assembly[2]:.2f})   "
              f"{1e3 * eigen[0]:8.2f} ({1e3 * eigen[1]:.2f}-{1e3 * eigen[2]:.2f})")
    sweep = median_time(lambda: xv15_frequencies_versus_collective(parameters, np.radians(np.arange(0, 71, 5)), 40),
                        max(1, runs // 2))
    print(f"   collective table (15 collectives, 40 elements): {sweep[0]:.3f} s")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--runs", type=int, default=5)
    parser.add_argument("--elements", type=int, default=40, help="elements of the collective table")
    arguments = parser.parse_args()
    parameters = load_config().parameters
    print_uniform_convergence()
    print_xv15_convergence(parameters)
    print_collective_table(parameters, arguments.elements)
    print_timings(parameters, arguments.runs)


if __name__ == "__main__":
    main()
