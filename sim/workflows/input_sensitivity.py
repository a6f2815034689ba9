"""How the assumed inputs move what the paper's statements are judged on: one input at a time, both analyses.

The paper does not publish the wing and pylon mass data, the structural damping or the blade section inertia; the
embedded baseline assumes them (two calibrated, ``sim/data/xv15-two-blade.toml``). For each such input, the
configuration is changed by ``value x factor`` alone and both blade models are swept over one inflow grid; every
``Measure`` of the baseline modes (the critical inflow ratio of a mode, the damping features the paper describes) is
taken from the perturbed sweep and from the unperturbed one on the same grid, so a change is the difference of two
sweeps computed the same way. A statement not reproduced is then explained by measurement: which assumed input moves
its quantity, by how much, and how far it would have to go to reach the paper's value.

The sweeps are parametric studies of one value each (``sim.workflows.parametric``), so they share the executor, the point
cache and the study tolerance; the value is set in SI units (the configuration key's SI unit).
"""

from __future__ import annotations

import enum
import math
from dataclasses import dataclass
from typing import Callable

import numpy as np

from sim.config import load_config_text, parameter_spec
from sim.errors import ModeNotFoundError, WhirlflutterError
from sim.workflows.execution import Executor
from sim.workflows.parametric import ParametricStudy, parametric_study
from sim.workflows.point_cache import PointCache
from sim.workflows.sweep import SweepResult
from sim.units import SI_UNIT_NAMES


@dataclass(frozen=True)
class AssumedInput:
    """An input the paper does not give: its configuration key, the factor it is changed by, the models it enters
    and where its value comes from."""

    key: str
    factor: float
    models: tuple[str, ...]
    source: str


ASSUMED_INPUTS = (
    AssumedInput("pylon.pitch_inertia", 1.2, ("rigid", "elastic"), "calibrated on the rigid baseline"),
    AssumedInput("wing.structural_loss_factor", 1.2, ("rigid", "elastic"), "calibrated on the rigid baseline"),
    AssumedInput("pylon.yaw_inertia", 1.2, ("rigid", "elastic"), "assumed: 12 ft nacelle"),
    AssumedInput("pylon.mass", 1.2, ("rigid", "elastic"), "assumed: XV-15 nacelle and hub"),
    AssumedInput("pylon.centre_of_mass_forward_of_elastic_axis", 1.2, ("rigid", "elastic"),
                 "assumed: nacelle c.g. ahead of the wing elastic axis"),
    AssumedInput("wing.mass_per_length", 1.2, ("rigid", "elastic"), "assumed: XV-15 wing structure"),
    AssumedInput("wing.torsional_inertia_per_length", 1.2, ("rigid", "elastic"),
                 "assumed: radius of gyration 0.25 chord"),
    AssumedInput("wing.aerodynamic_centre_forward_of_elastic_axis", 1.2, ("rigid", "elastic"),
                 "assumed: quarter chord 0.10 chord ahead of the elastic axis"),
    AssumedInput("elastic_blade.mass_radius_of_gyration", 1.2, ("elastic",),
                 "assumed: 0.25 chord (the deck gives no section inertia)"),
    AssumedInput("blade.structural_damping_ratio", 1.2, ("elastic",), "assumed: g ~ 0.01 of the XV-15 blade"),
)
"""The assumed inputs of the reproduction's sensitivity, each changed by +20 % (one scale for all, so their effects
compare; the rigid-blade lag table has its own study, Fig. 13)."""


class Measure(enum.Enum):
    """A quantity of one mode read from a sweep (``measure``): what the paper's statements are judged on."""

    BOUNDARY = "critical inflow ratio"
    """The first zero crossing of the mode's real part (None: stable over the sweep; -inf: unstable from its start)."""
    DECAY_FALL_ABOVE_1 = "fall of the decay rate above inflow ratio 1"
    """max - last of -Re(s)/Omega over inflow ratios >= 1 (> 0: the damping falls at high inflow)."""
    PEAK_DECAY_LOW_INFLOW = "peak decay rate over inflow ratios 0.1-0.4"
    MEAN_DECAY = "mean decay rate over inflow ratios 0.3-1.5"


@dataclass(frozen=True)
class JudgedQuantity:
    """A measure of one mode in one analysis that a statement is judged on; ``paper_value``: the paper's number for
    it, where the statement gives one."""

    model: str
    label: str
    measure: Measure
    paper_value: float | None = None

    def describe(self) -> str:
        return f"{self.model} {self.label} {self.measure.value}"


def measure(sweep: SweepResult, label: str, kind: Measure) -> float | None:
    """``kind`` of mode ``label`` in ``sweep``: None where the sweep has no such value (a stable mode's boundary, a
    window outside the sweep's range), NaN where the sweep has no mode of that name."""
    if kind is Measure.BOUNDARY:
        try:
            entry = sweep.critical_entry(label)
        except ModeNotFoundError:
            return math.nan
        if entry.unstable_from_start:
            return -math.inf
        return entry.inflow_ratio
    try:
        decay = -np.asarray(sweep.curve(label).real_part_per_rev, dtype=float)
    except ModeNotFoundError:
        return math.nan
    ratio = np.asarray(sweep.inflow_ratio, dtype=float)
    if kind is Measure.DECAY_FALL_ABOVE_1:
        window = ratio >= 1.0 - 1e-9
        return float(np.max(decay[window]) - decay[window][-1]) if np.count_nonzero(window) >= 2 else None
    if kind is Measure.PEAK_DECAY_LOW_INFLOW:
        window = (ratio >= 0.1 - 1e-9) & (ratio <= 0.4 + 1e-9)
        return float(np.max(decay[window])) if window.any() else None
    window = (ratio >= 0.3 - 1e-9) & (ratio <= 1.5 + 1e-9)
    return float(np.mean(decay[window])) if window.any() else None


def measured_text(value: float | None, kind: Measure) -> str:
    """A value of ``measure``: "stable" (a boundary outside the range; "-" for a damping feature without a value),
    "no such mode", "<start" (unstable from the start) or the number."""
    if value is None:
        return "stable" if kind is Measure.BOUNDARY else "-"
    if math.isnan(value):
        return "no such mode"
    return "<start" if value == -math.inf else f"{value:.4f}"


@dataclass(frozen=True)
class MeasuredChange:
    """One measure of one mode in one analysis, unperturbed and with one input changed."""

    input_key: str
    factor: float
    quantity: JudgedQuantity
    reference: float | None
    perturbed: float | None
    elsewhere: tuple[str, ...] = ()
    """Where a mode's boundary left the range (it became stable, or the mode is missing) while another mode of
    the same kind of instability is unstable in the perturbed sweep, those instabilities ("zeta1_2 divergence at
    1.2688"), and the mode-tracking caveats of that sweep: the instability may have changed its name, not gone."""

    @property
    def change(self) -> float | None:
        """perturbed - reference; None where either is missing or not finite (a mode that becomes stable or
        unstable in the range: see ``describe``)."""
        if self.reference is None or self.perturbed is None:
            return None
        if not (math.isfinite(self.reference) and math.isfinite(self.perturbed)):
            return None
        return self.perturbed - self.reference

    def factor_reaching(self, target: float) -> float | None:
        """The input factor that would bring the quantity to ``target`` if it changed linearly with the input (an
        extrapolation beyond the measured +-step: a pointer, not a prediction); None without a measured change."""
        change = self.change
        if change is None or abs(change) < 1e-9:
            return None
        return 1.0 + (self.factor - 1.0) * (target - self.reference) / change

    def describe(self) -> str:
        kind = self.quantity.measure
        change = self.change
        return (f"{self.input_key} x{self.factor:g}: {measured_text(self.reference, kind)} -> "
                f"{measured_text(self.perturbed, kind)}"
                + ("" if change is None else f" ({change:+.4f})")
                + (f" (unstable there instead: {'; '.join(self.elsewhere)})" if self.elsewhere else ""))


@dataclass(frozen=True, eq=False)
class InputSensitivity:
    """The sweeps of the sensitivity: the reference (no input changed) and one per input and model, all on
    ``inflow_ratio``; ``changes(quantity)`` gives every input's measured change of one quantity."""

    inflow_ratio: np.ndarray
    inputs: tuple[AssumedInput, ...]
    reference: ParametricStudy
    perturbed: tuple[ParametricStudy, ...]

    def reference_sweep(self, model: str) -> SweepResult:
        return _only_sweep(self.reference, model)

    def changes(self, quantity: JudgedQuantity) -> tuple[MeasuredChange, ...]:
        """Every input that enters ``quantity.model``, with the quantity before and after its change, in the order of
        ``inputs``."""
        reference_sweep = self.reference_sweep(quantity.model)
        reference = measure(reference_sweep, quantity.label, quantity.measure)
        found = []
        for assumed, study in zip(self.inputs, self.perturbed):
            if quantity.model not in assumed.models:
                continue
            sweep = _only_sweep(study, quantity.model)
            perturbed = measure(sweep, quantity.label, quantity.measure)
            elsewhere = ()
            if quantity.measure is Measure.BOUNDARY and reference is not None and (
                    perturbed is None or math.isnan(perturbed)):
                elsewhere = _instabilities_of_the_same_kind(reference_sweep, sweep, quantity.label)
            found.append(MeasuredChange(assumed.key, assumed.factor, quantity, reference, perturbed, elsewhere))
        return tuple(found)


def _instabilities_of_the_same_kind(reference: SweepResult, perturbed: SweepResult, label: str) -> tuple[str, ...]:
    """The other modes of ``perturbed`` unstable with the kind (flutter, divergence) ``label`` has in ``reference``,
    and ``perturbed``'s mode-tracking caveats, when there are such modes."""
    try:
        kind = reference.critical_entry(label).kind
    except ModeNotFoundError:
        return ()
    others = [f"{entry.label} {entry.kind} at " + ("the start" if entry.unstable_from_start else
                                                   f"{entry.inflow_ratio:.4f}")
              for entry in perturbed.critical if entry.label != label and entry.unstable and entry.kind == kind]
    if not others:
        return ()
    tracking = sorted({c.inflow_ratio for c in perturbed.caveats
                       if c.quantity == "mode tracking" and c.inflow_ratio is not None})
    if tracking:
        others.append("mode tracking ambiguous at inflow ratio " + ", ".join(f"{r:.4g}" for r in tracking))
    return tuple(others)


def _only_sweep(study: ParametricStudy, model: str) -> SweepResult:
    model_study = study.model(model)
    if model_study.failed:
        raise WhirlflutterError(f"the {model}-blade sensitivity sweep of {study.parameter} failed: "
                                + "; ".join(f.reason for f in model_study.failed))
    return model_study.sweeps[0]


def si_value(config_toml: str, key: str) -> float:
    """The value of configuration key ``table.key`` in SI units, as loaded."""
    table, _, name = key.partition(".")
    parameters = load_config_text(config_toml, "<sensitivity configuration>").parameters
    try:
        return float(getattr(getattr(parameters, table), name))
    except AttributeError:
        raise WhirlflutterError(f"sensitivity input {key!r}: no such configuration key") from None


def input_sensitivity(config_toml: str, inputs, inflow_ratios, *, executor: Executor | None = None,
                      cache: PointCache | None = None,
                      progress: Callable[[str], None] | None = None) -> InputSensitivity:
    """The sweeps of every input in ``inputs`` changed alone in ``config_toml`` (module docstring). Raises
    KeyboardInterrupt when interrupted (the points computed so far stay in the point cache)."""
    inputs = tuple(inputs)
    ratios = np.asarray(inflow_ratios, dtype=float)
    models = tuple(m for m in ("rigid", "elastic") if any(m in i.models for i in inputs))

    def study(key: str, value: float, model_names) -> ParametricStudy:
        kind = parameter_spec(key).kind
        result = parametric_study(config_toml, key, [value], ratios, model_names=model_names,
                                  unit=None if kind is None else SI_UNIT_NAMES[kind], executor=executor, cache=cache)
        if not result.complete:
            raise KeyboardInterrupt
        return result

    if progress is not None:
        progress("sensitivity: reference sweeps")
    first = inputs[0].key
    reference = study(first, si_value(config_toml, first), models)
    perturbed = []
    for number, assumed in enumerate(inputs, start=1):
        if progress is not None:
            progress(f"sensitivity {number}/{len(inputs)}: {assumed.key} x{assumed.factor:g}")
        perturbed.append(study(assumed.key, assumed.factor * si_value(config_toml, assumed.key), assumed.models))
    return InputSensitivity(ratios, inputs, reference, tuple(perturbed))
