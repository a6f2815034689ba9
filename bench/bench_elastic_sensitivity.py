"""Sensitivity of the elastic-blade critical inflow ratios to the assumed (non-public) inputs, one at a time.

    OPENBLAS_NUM_THREADS=1 python bench/bench_elastic_sensitivity.py [--quick] [--inflow 1.0:1.6:0.01] [--out FILE]

On the paper's baseline (Table 1, ``load_config().parameters``) the elastic-blade model predicts a wing chord
instability at lambda ~1.218 (paper's elastic analysis: 1.38) and a wing torsion 1/rev divergence at ~1.350 (paper:
1.22); the rigid-blade model, calibrated to the paper's rigid values, gives chord 1.180 and torsion 1.260. Several
inputs of the elastic model are assumptions (sim/data/xv15-two-blade.toml, the model's retained blade modes). This script changes each of them alone from the baseline and measures where the
two elastic critical values move (and the rigid ones, for the inputs the rigid model uses too), so that one can say
which assumptions could explain the differences from the paper and which cannot.

Every critical value comes from the package's own sweep (``sim.workflows.sweep.floquet_sweep``, as ``whirl sweep``): Floquet
analysis at each inflow ratio of the grid, labels kept continuous from point to point, the first zero crossing of each
mode's real part refined by Brent's method. Columns: the chord mode "c" and the wing torsion mode "t"; because near
1/rev at high inflow ratio the torsion, zeta1 and teeter labels can swap, also the first 1/rev divergence (real
multiplier) of any label, with its label. The lowest rotating in-vacuo blade lag and torsion frequencies (undeformed
blade, at the trim collective of lambda = 1.2 of that elastic sweep) say how far a change moved the blade itself.

Parameters are frozen dataclasses, varied with ``dataclasses.replace`` (the section data the deck does not give, such
as the mass radius of gyration k_m and the thickness-wise mass moment fraction I_t / I_c, are in ``elastic_blade``).
The rows are computed one after another in a fixed order: the results are deterministic (apart from the wall times).
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import math
import sys
import time
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Callable

import numpy as np

import sim
from sim.config import load_config
from sim.structure.blade_fe_sampling import blade_beam
from sim.system.elastic_blade_model import (
    DEFAULT_MODE_COUNT,
    DEFAULT_TORSION_MODE_COUNT,
    ElasticBladeModel,
)
from sim.system.models import build_model
from sim.parameters import SystemParameters
from sim.system.operating_point import OperatingPoint
from sim.structure.rotating_beam import ModeKind, natural_modes
from sim.workflows.sweep import SweepResult, floquet_sweep, parse_inflow_range

PAPER_ELASTIC_CHORD_CRITICAL = 1.38  # paper V, elastic-blade baseline: wing chord mode
PAPER_ELASTIC_TORSION_CRITICAL = 1.22  # paper V, elastic-blade baseline: wing torsion 1/rev divergence
CHORD_LABEL = "c"
TORSION_LABEL = "t"
FREQUENCY_REFERENCE_INFLOW_RATIO = 1.2  # blade frequencies at the trim collective of this inflow ratio
FREQUENCY_MODE_COUNT = 8


@dataclass(frozen=True)
class ElasticModelOptions:
    """Discretisation arguments of ``ElasticBladeModel`` (the defaults are what ``build_model`` uses)."""

    mode_count: int = DEFAULT_MODE_COUNT
    torsion_mode_count: int = DEFAULT_TORSION_MODE_COUNT

    @property
    def is_default(self) -> bool:
        return self == ElasticModelOptions()


@dataclass(frozen=True)
class Variation:
    """One input changed alone from the baseline.

    ``numeric_value`` and ``baseline_numeric_value`` measure the change in ``unit`` (for the per-unit sensitivities);
    ``change_parameters`` returns the changed parameters (identity when the change is a model option)."""

    input_name: str
    value_text: str
    unit: str
    numeric_value: float
    baseline_numeric_value: float
    change_parameters: Callable[[SystemParameters], SystemParameters]
    affects_rigid_model: bool
    elastic_model_options: ElasticModelOptions = field(default_factory=ElasticModelOptions)
    in_quick_set: bool = False


@dataclass(frozen=True)
class OtherInstability:
    """A mode other than chord and torsion that becomes unstable in the sweep."""

    label: str
    inflow_ratio: float
    frequency_per_rev: float
    real_multiplier: bool


@dataclass(frozen=True)
class CriticalValues:
    """Critical inflow ratios of one sweep (None: stable over the sweep)."""

    chord_critical_inflow_ratio: float | None
    torsion_critical_inflow_ratio: float | None
    torsion_real_multiplier: bool
    first_divergence_inflow_ratio: float | None
    first_divergence_label: str | None
    other_instabilities: tuple[OtherInstability, ...]
    complete: bool
    wall_time_seconds: float


@dataclass(frozen=True)
class BladeFrequencies:
    """Lowest rotating in-vacuo blade frequencies [per rev], undeformed blade at ``collective_deg``."""

    collective_deg: float
    lag_per_rev: float | None
    flap_per_rev: float | None
    torsion_per_rev: float | None


@dataclass(frozen=True)
class VariationResult:
    input_name: str
    value_text: str
    unit: str
    numeric_value: float
    baseline_numeric_value: float
    how_applied: str
    elastic: CriticalValues
    rigid: CriticalValues | None
    elastic_blade_frequencies: BladeFrequencies


@dataclass(frozen=True)
class Sensitivity:
    """Linear change of the elastic critical values per unit change of the input (from one row and the baseline),
    and the input value that would reach the paper's elastic value if the change stayed linear."""

    input_name: str
    value_text: str
    unit: str
    chord_per_unit: float | None
    torsion_per_unit: float | None
    input_for_paper_chord: float | None
    input_for_paper_torsion: float | None


@dataclass(frozen=True)
class SensitivityReport:
    inflow_ratios: str
    quick: bool
    sim_package: str
    paper_elastic_chord_critical: float
    paper_elastic_torsion_critical: float
    baseline: VariationResult
    variations: tuple[VariationResult, ...]
    sensitivities: tuple[Sensitivity, ...]


# ---------------------------------------------------------------------------------------------- the variations
def _with_blade(parameters: SystemParameters, **changes) -> SystemParameters:
    return replace(parameters, blade=replace(parameters.blade, **changes))


def _with_elastic_blade(parameters: SystemParameters, **changes) -> SystemParameters:
    return replace(parameters, elastic_blade=replace(parameters.elastic_blade, **changes))


def _with_section_table_scaled(parameters: SystemParameters, column: str, factor: float) -> SystemParameters:
    table = parameters.blade.section_table
    scaled_table = replace(table, **{column: getattr(table, column) * factor})
    return _with_blade(parameters, section_table=scaled_table)


def _unchanged(parameters: SystemParameters) -> SystemParameters:
    return parameters


def build_variations(baseline: SystemParameters) -> tuple[Variation, ...]:
    """The one-at-a-time changes, each with the reason for its values."""
    variations: list[Variation] = []
    chord = baseline.blade_chord  # 0.533 m (20.97 in, 1.5 x the 14 in XV-15 chord)

    # Section mass-centre offset e_g forward of the elastic axis: the deck gives none (baseline 0). Metal and composite
    # proprotor blades are balanced near the quarter chord, within a few per cent of the chord of the elastic axis;
    # -0.02 / +0.02 m are -+3.8 % chord, +0.04 m (7.5 % chord, a leading-edge balance weight) is a strong forward
    # offset, still below the radius of gyration k_m = 0.089 m (I_c >= m e_g^2). -0.01 m (1.9 % chord aft): where the
    # -0.02 m row, interpolated linearly, puts the torsion divergence at the paper's 1.22 (the effect is strong).
    for offset in (-0.02, -0.01, 0.02, 0.04):
        variations.append(Variation(
            "e_g mass centre fwd of EA", f"{offset:+.3f} m ({100 * offset / chord:+.1f} %c)", "m", offset, 0.0,
            lambda p, offset=offset: _with_blade(p, mass_centre_forward_of_elastic_axis=offset), False,
            in_quick_set=offset == 0.04))
    # Tension-centre offset e_A forward of the elastic axis: the deck gives none (baseline 0). The tension centre sits
    # on the spar (the blade's axial stiffness), typically a few per cent of the chord ahead of or behind the shear
    # centre: -+0.02 m (-+3.8 % chord).
    for offset in (-0.02, 0.02):
        variations.append(Variation(
            "e_A tension centre fwd of EA", f"{offset:+.3f} m ({100 * offset / chord:+.1f} %c)", "m", offset, 0.0,
            lambda p, offset=offset: _with_blade(p, tension_centre_forward_of_elastic_axis=offset), False,
            in_quick_set=offset == 0.02))
    # Mass radius of gyration k_m (I_c = m k_m^2): assumed 0.25 of the XV-15 chord; a solid aerofoil gives ~0.2-0.3
    # chord, a blade with a leading-edge weight and a trailing-edge box more: -+30 %. It sets the blade torsional
    # inertia and the propeller moment, so the blade torsion frequency.
    baseline_gyration = baseline.elastic_blade.mass_radius_of_gyration
    for factor in (0.7, 1.3):
        value = factor * baseline_gyration
        variations.append(Variation(
            "k_m mass radius of gyration", f"x{factor:.1f} ({value:.4f} m)", "m", value, baseline_gyration,
            lambda p, value=value: _with_elastic_blade(p, mass_radius_of_gyration=value), False,
            in_quick_set=factor == 1.3))
    # Thickness-wise mass moment I_t as a fraction of I_c: assumed 0 (thin section). For a section of thickness ratio
    # t/c it is ~(t/c)^2 x a shape factor: ~0.02-0.05 outboard (t/c 12-18 %), more at the thick root: 0.05 and 0.15.
    baseline_fraction = baseline.elastic_blade.thicknesswise_mass_moment_fraction
    for fraction in (0.05, 0.15):
        variations.append(Variation(
            "I_t / I_c fraction", f"{fraction:.2f}", "-", fraction, baseline_fraction,
            lambda p, fraction=fraction: _with_elastic_blade(p, thicknesswise_mass_moment_fraction=fraction), False,
            in_quick_set=fraction == 0.15))
    # Blade torsional stiffness GJ (deck column, x1.5 scaling of the two-bladed rotor): the deck value is not checked
    # against a measured torsion frequency, and the pitch-link / control-system flexibility (elastic_blade.
    # torsion_restraint, not in the baseline; bench/bench_control_stiffness.py) lowers the effective root torsion
    # stiffness: x0.7 (softer, control flexibility) and x1.5 (stiffer).
    for factor in (0.7, 1.5):
        variations.append(Variation(
            "GJ blade torsion stiffness", f"x{factor:.1f}", "factor", factor, 1.0,
            lambda p, factor=factor: _with_section_table_scaled(p, "torsional_stiffness", factor), False,
            in_quick_set=factor == 0.7))
    # Blade lag bending stiffness EI_lag (deck column): moves the blade lag frequency, which the rigid-blade model
    # takes from an assumed table; x0.8 and x1.2 move the lag frequency by roughly -10 % / +10 % (elastic part).
    for factor in (0.8, 1.2):
        variations.append(Variation(
            "EI_lag blade lag stiffness", f"x{factor:.1f}", "factor", factor, 1.0,
            lambda p, factor=factor: _with_section_table_scaled(p, "lag_bending_stiffness", factor), False,
            in_quick_set=factor == 0.8))
    # Blade structural damping ratio of every blade mode: assumed 0.005 (g ~ 0.01 in torsion); 0 (undamped, the
    # lower bound) and 0.01 (g ~ 0.02, a well-damped blade).
    baseline_damping = baseline.blade.structural_damping_ratio
    for ratio in (0.0, 0.01):
        variations.append(Variation(
            "blade structural damping", f"{ratio:.3f}", "-", ratio, baseline_damping,
            lambda p, ratio=ratio: _with_blade(p, structural_damping_ratio=ratio), False,
            in_quick_set=ratio == 0.0))
    # Retained blade modes (paper IV: five, three mainly flap-lag and two mainly torsion): fewer flap-lag modes, one
    # more flap-lag mode, and one more of each, to see whether the truncation matters.
    for modes, torsion_modes in ((4, 2), (6, 2), (7, 3)):
        variations.append(Variation(
            "blade modes (total/torsion)", f"{modes}/{torsion_modes}", "modes", float(modes),
            float(DEFAULT_MODE_COUNT), _unchanged, False,
            elastic_model_options=ElasticModelOptions(modes, torsion_modes),
            in_quick_set=(modes, torsion_modes) == (7, 3)))
    # Precone: 0 in Table 1, 2.5 deg on the full-scale XV-15 (the paper's precone study); both models use it.
    baseline_precone = baseline.rotor.precone_deg
    variations.append(Variation(
        "precone", "2.5 deg", "deg", 2.5, baseline_precone,
        lambda p: replace(p, rotor=replace(p.rotor, precone_deg=2.5)), True, in_quick_set=True))
    # Wing/pylon data calibrated on the rigid model (they move both models): the wing structural loss factor, 0.00458
    # calibrated against a first guess of 0.02, and the calibrated pylon pitch inertia -+20 %.
    baseline_loss = baseline.wing.structural_loss_factor
    variations.append(Variation(
        "wing structural loss factor", "0.020 (first guess)", "-", 0.02, baseline_loss,
        lambda p: replace(p, wing=replace(p.wing, structural_loss_factor=0.02)), True, in_quick_set=True))
    baseline_pitch_inertia = baseline.pylon.pitch_inertia
    for factor in (0.8, 1.2):
        variations.append(Variation(
            "pylon pitch inertia", f"x{factor:.1f}", "factor", factor, 1.0,
            lambda p, factor=factor: replace(p, pylon=replace(p.pylon, pitch_inertia=factor * baseline_pitch_inertia)),
            True, in_quick_set=factor == 1.2))
    return tuple(variations)


# ---------------------------------------------------------------------------------------------- measurements
def _critical_values(sweep: SweepResult, wall_time_seconds: float) -> CriticalValues:
    found = [entry for entry in sweep.critical if entry.inflow_ratio is not None]
    by_label = {entry.label: entry for entry in found}
    divergences = sorted((entry.inflow_ratio, entry.label) for entry in found if entry.real_multiplier)
    chord = by_label.get(CHORD_LABEL)
    torsion = by_label.get(TORSION_LABEL)
    return CriticalValues(
        chord_critical_inflow_ratio=None if chord is None else chord.inflow_ratio,
        torsion_critical_inflow_ratio=None if torsion is None else torsion.inflow_ratio,
        torsion_real_multiplier=torsion is not None and torsion.real_multiplier,
        first_divergence_inflow_ratio=divergences[0][0] if divergences else None,
        first_divergence_label=divergences[0][1] if divergences else None,
        other_instabilities=tuple(
            OtherInstability(entry.label, entry.inflow_ratio, entry.frequency_per_rev, entry.real_multiplier)
            for entry in sorted(found, key=lambda entry: entry.inflow_ratio)
            if entry.label not in (CHORD_LABEL, TORSION_LABEL)),
        complete=sweep.complete,
        wall_time_seconds=wall_time_seconds,
    )


def _timed_sweep(model, inflow_ratios: np.ndarray, model_name: str) -> tuple[SweepResult, CriticalValues]:
    start = time.perf_counter()
    sweep = floquet_sweep(model, inflow_ratios)
    return sweep, _critical_values(sweep, time.perf_counter() - start)


def _elastic_model(parameters: SystemParameters, options: ElasticModelOptions):
    if options.is_default:
        return build_model(parameters, "elastic")
    return ElasticBladeModel(parameters, OperatingPoint(inflow_ratio=0.0, collective=0.0),
                             mode_count=options.mode_count, torsion_mode_count=options.torsion_mode_count)


def _blade_frequencies(parameters: SystemParameters, sweep: SweepResult) -> BladeFrequencies:
    index = int(np.argmin(np.abs(sweep.inflow_ratio - FREQUENCY_REFERENCE_INFLOW_RATIO)))
    collective = float(sweep.collective[index])
    modes = natural_modes(blade_beam(parameters, collective), FREQUENCY_MODE_COUNT)

    def lowest(kind: ModeKind) -> float | None:
        per_rev = modes.frequency_per_rev[modes.indices_of(kind)]
        return float(per_rev[0]) if per_rev.size else None

    return BladeFrequencies(math.degrees(collective), lowest(ModeKind.LAG), lowest(ModeKind.FLAP),
                            lowest(ModeKind.TORSION))


def measure_variation(variation: Variation, baseline: SystemParameters, inflow_ratios: np.ndarray) -> VariationResult:
    parameters = variation.change_parameters(baseline)
    sweep, elastic = _timed_sweep(_elastic_model(parameters, variation.elastic_model_options), inflow_ratios,
                                  "elastic")
    frequencies = _blade_frequencies(parameters, sweep)
    rigid = None
    if variation.affects_rigid_model:
        _, rigid = _timed_sweep(build_model(parameters, "rigid"), inflow_ratios, "rigid")
    how_applied = "dataclasses.replace"
    if not variation.elastic_model_options.is_default:
        options = variation.elastic_model_options
        how_applied = (f"ElasticBladeModel(mode_count={options.mode_count}, "
                       f"torsion_mode_count={options.torsion_mode_count})")
    return VariationResult(variation.input_name, variation.value_text, variation.unit, variation.numeric_value,
                           variation.baseline_numeric_value, how_applied, elastic, rigid, frequencies)


def measure_baseline(baseline: SystemParameters, inflow_ratios: np.ndarray) -> VariationResult:
    sweep, elastic = _timed_sweep(build_model(baseline, "elastic"), inflow_ratios, "elastic")
    _, rigid = _timed_sweep(build_model(baseline, "rigid"), inflow_ratios, "rigid")
    return VariationResult("baseline", "-", "-", math.nan, math.nan, "load_config().parameters", elastic, rigid,
                           _blade_frequencies(baseline, sweep))


def _difference(value: float | None, reference: float | None) -> float | None:
    if value is None or reference is None:
        return None
    return value - reference


def sensitivity_of(result: VariationResult, baseline: VariationResult) -> Sensitivity:
    step = result.numeric_value - result.baseline_numeric_value
    chord_change = _difference(result.elastic.chord_critical_inflow_ratio, baseline.elastic.chord_critical_inflow_ratio)
    torsion_change = _difference(result.elastic.first_divergence_inflow_ratio,
                                 baseline.elastic.first_divergence_inflow_ratio)

    def per_unit(change: float | None) -> float | None:
        return None if change is None or step == 0.0 else change / step

    def input_reaching(target: float, reference: float | None, slope: float | None) -> float | None:
        if slope is None or reference is None or abs(slope) < 1e-12:
            return None
        return result.baseline_numeric_value + (target - reference) / slope

    chord_slope, torsion_slope = per_unit(chord_change), per_unit(torsion_change)
    return Sensitivity(
        result.input_name, result.value_text, result.unit, chord_slope, torsion_slope,
        input_reaching(PAPER_ELASTIC_CHORD_CRITICAL, baseline.elastic.chord_critical_inflow_ratio, chord_slope),
        input_reaching(PAPER_ELASTIC_TORSION_CRITICAL, baseline.elastic.first_divergence_inflow_ratio, torsion_slope),
    )


# ---------------------------------------------------------------------------------------------- output
def _ratio_text(value: float | None) -> str:
    return "stable" if value is None else f"{value:.4f}"


def _delta_text(value: float | None, reference: float | None) -> str:
    change = _difference(value, reference)
    return "" if change is None else f"{change:+.4f}"


def _optional_text(value: float | None, digits: int = 3) -> str:
    return "-" if value is None else f"{value:.{digits}g}"


def _signed_text(value: float | None) -> str:
    return "-" if value is None else f"{value:+.4g}"


def _torsion_text(values: CriticalValues) -> str:
    """The torsion critical value, with R when its multiplier is real (a 1/rev divergence)."""
    return _ratio_text(values.torsion_critical_inflow_ratio) + ("R" if values.torsion_real_multiplier else " ")


def _instability_text(instability: OtherInstability) -> str:
    kind = "real multiplier, " if instability.real_multiplier else ""
    return f"{instability.label} {instability.inflow_ratio:.4f} ({kind}{instability.frequency_per_rev:.3f}/rev)"


def print_table(report: SensitivityReport) -> None:
    base = report.baseline
    print(f"Elastic-blade sensitivity to assumed inputs, one at a time; inflow ratios {report.inflow_ratios}; "
          f"paper elastic: chord {PAPER_ELASTIC_CHORD_CRITICAL}, torsion {PAPER_ELASTIC_TORSION_CRITICAL}")
    print("c = wing chord mode; t = wing torsion mode ('R' real multiplier: 1/rev divergence); div = first 1/rev "
          "divergence of any label; rigid only where the input enters the rigid model; freq = lowest blade lag / "
          "torsion [per rev] at the lambda 1.2 trim collective")
    header = (f"{'input':<30}{'value':<22}{'el c':>8}{'d c':>9}{'el t':>9}{'d t':>9}{'div (label)':>16}"
              f"{'rig c':>9}{'d c':>9}{'rig t':>9}{'d t':>9}{'freq lag/tor':>14}{'time s':>9}")
    print(header)
    print("-" * len(header))
    for row in (base, *report.variations):
        elastic, rigid = row.elastic, row.rigid
        divergence = (f"{_ratio_text(elastic.first_divergence_inflow_ratio)} ({elastic.first_divergence_label})"
                      if elastic.first_divergence_inflow_ratio is not None else "none")
        torsion = _torsion_text(elastic)
        if rigid is None:
            rigid_text = f"{'':>9}{'':>9}{'':>9}{'':>9}"
        else:
            base_rigid = base.rigid
            rigid_text = (f"{_ratio_text(rigid.chord_critical_inflow_ratio):>9}"
                          f"{_delta_text(rigid.chord_critical_inflow_ratio, base_rigid.chord_critical_inflow_ratio):>9}"
                          f"{_torsion_text(rigid):>9}"
                          f"{_delta_text(rigid.torsion_critical_inflow_ratio, base_rigid.torsion_critical_inflow_ratio):>9}")
        frequencies = row.elastic_blade_frequencies
        frequency_text = f"{_optional_text(frequencies.lag_per_rev)}/{_optional_text(frequencies.torsion_per_rev)}"
        wall = elastic.wall_time_seconds + (0.0 if rigid is None else rigid.wall_time_seconds)
        print(f"{row.input_name:<30}{row.value_text:<22}"
              f"{_ratio_text(elastic.chord_critical_inflow_ratio):>8}"
              f"{_delta_text(elastic.chord_critical_inflow_ratio, base.elastic.chord_critical_inflow_ratio):>9}"
              f"{torsion:>9}"
              f"{_delta_text(elastic.torsion_critical_inflow_ratio, base.elastic.torsion_critical_inflow_ratio):>9}"
              f"{divergence:>16}{rigid_text}{frequency_text:>14}{wall:>9.1f}"
              + ("" if elastic.complete else "  INCOMPLETE"))
    for row in (base, *report.variations):
        for model_name, values in (("elastic", row.elastic), ("rigid", row.rigid)):
            if values is None or not values.other_instabilities:
                continue
            listed = ", ".join(_instability_text(other) for other in values.other_instabilities)
            print(f"  {row.input_name} {row.value_text}, {model_name}: other unstable modes: {listed}")
    print()
    print("Linear sensitivities of the elastic values (row against baseline; torsion = first 1/rev divergence) and the "
          "input value that would reach the paper's elastic value if linear")
    header = (f"{'input':<30}{'value':<22}{'unit':>8}{'dc/dx':>11}{'dt/dx':>11}"
              f"{'x for c=' + str(PAPER_ELASTIC_CHORD_CRITICAL):>14}{'x for t=' + str(PAPER_ELASTIC_TORSION_CRITICAL):>14}")
    print(header)
    print("-" * len(header))
    for entry in report.sensitivities:
        print(f"{entry.input_name:<30}{entry.value_text:<22}{entry.unit:>8}{_signed_text(entry.chord_per_unit):>11}"
              f"{_signed_text(entry.torsion_per_unit):>11}{_signed_text(entry.input_for_paper_chord):>14}"
              f"{_signed_text(entry.input_for_paper_torsion):>14}")


def _json_ready(value):
    if isinstance(value, float) and not math.isfinite(value):
        return None
    if isinstance(value, dict):
        return {key: _json_ready(item) for key, item in value.items()}
    if isinstance(value, (list, tuple)):
        return [_json_ready(item) for item in value]
    return value


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--inflow", default="1.0:1.6:0.01", help="inflow ratios of every sweep, start:stop:step")
    parser.add_argument("--quick", action="store_true", help="one value per input instead of two or three")
    parser.add_argument("--out", help="also write the results as JSON to this file")
    arguments = parser.parse_args()
    baseline_parameters = load_config().parameters
    inflow_ratios = parse_inflow_range(arguments.inflow)
    variations = [v for v in build_variations(baseline_parameters) if v.in_quick_set or not arguments.quick]
    start = time.perf_counter()
    print(f"baseline sweeps (elastic, rigid) over {arguments.inflow}", file=sys.stderr, flush=True)
    baseline = measure_baseline(baseline_parameters, inflow_ratios)
    results = []
    for number, variation in enumerate(variations, start=1):
        print(f"[{number}/{len(variations)}] {variation.input_name} = {variation.value_text} "
              f"({time.perf_counter() - start:.0f} s elapsed)", file=sys.stderr, flush=True)
        results.append(measure_variation(variation, baseline_parameters, inflow_ratios))
    report = SensitivityReport(
        arguments.inflow, arguments.quick, str(Path(sim.__file__).resolve().parent),
        PAPER_ELASTIC_CHORD_CRITICAL, PAPER_ELASTIC_TORSION_CRITICAL, baseline, tuple(results),
        tuple(sensitivity_of(result, baseline) for result in results),
    )
    print_table(report)
    print(f"total {time.perf_counter() - start:.0f} s", file=sys.stderr)
    if arguments.out:
        Path(arguments.out).write_text(json.dumps(_json_ready(dataclasses.asdict(report)), indent=2) + "\n",
                                       encoding="utf-8")
        print(f"written: {arguments.out}", file=sys.stderr)


if __name__ == "__main__":
    main()
