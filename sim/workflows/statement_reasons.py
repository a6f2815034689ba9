"""The measured reason of every statement of the paper that a configuration does not reproduce, and of every one
whose trend holds while the paper's number is missed (``needs_reason``).

A reason is made of three measurements, none typed by hand:

- what differs: the part of the claim that fails, with the computed values (the statement's note);
- the sensitivity of the statement's quantities (``PaperStatement.quantities``: a mode's boundary or damping feature
  in one analysis) to the assumed inputs, one at a time (``sim.workflows.input_sensitivity``): the inputs that move it most, by
  how much, and, where the paper gives the number, the change of the strongest input that would reach it if the
  quantity changed linearly (an extrapolation, said as such); or that no assumed input moves it beyond the resolution;
- the verdicts of the same statement in the other configurations computed (another calibration of the unknowns,
  the control-system restraint): a statement reproduced there depends on what the configurations differ in.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from sim.workflows.input_sensitivity import InputSensitivity, JudgedQuantity, MeasuredChange, Measure, measured_text
from sim.workflows.paper_statements import StatementResult, Verdict, within
from sim.workflows.parametric import STUDY_CRITICAL_TOLERANCE

RESOLUTION = {
    Measure.BOUNDARY: 2.0 * STUDY_CRITICAL_TOLERANCE,  # two refinement tolerances of the boundaries compared
    Measure.DECAY_FALL_ABOVE_1: 1e-4,
    Measure.PEAK_DECAY_LOW_INFLOW: 1e-4,
    Measure.MEAN_DECAY: 1e-4,
}
"""The smallest change of each measure counted as a change (decay rates -Re(s)/Omega per rev)."""
STRONGEST_COUNT = 2
"""How many inputs a reason names per quantity."""


@dataclass(frozen=True)
class QuantityReason:
    """One quantity of a statement: its value without change, the inputs that move it most (a mode that becomes
    stable or unstable first, then by the size of the change), and the factor of the strongest that would reach the
    paper's value if linear (None: no paper number, or no measured change)."""

    quantity: JudgedQuantity
    reference: float | None
    strongest: tuple[MeasuredChange, ...]
    factor_to_paper: float | None

    @property
    def moved(self) -> bool:
        return bool(self.strongest)

    def text(self) -> str:
        quantity = self.quantity
        head = f"{quantity.describe()} {measured_text(self.reference, quantity.measure)}"
        if not self.strongest:
            return (f"{head}: moved by no assumed input (each +20 %) by more than "
                    f"{RESOLUTION[quantity.measure]:g}")
        text = f"{head}: " + "; ".join(change.describe() for change in self.strongest)
        if quantity.paper_value is not None and within(self.reference, quantity.paper_value):
            text += f"; within 5 % of the paper's {quantity.paper_value:g}"
        elif quantity.paper_value is not None and self.factor_to_paper is not None:
            key = self.strongest[0].input_key
            if self.factor_to_paper > 0:
                text += (f"; the paper's {quantity.paper_value:g} would take {key} x{self.factor_to_paper:.2f} if the "
                         "change were linear (an extrapolation)")
            else:
                text += (f"; the paper's {quantity.paper_value:g} lies the other way: no positive {key} reaches it "
                         "linearly")
        return text


@dataclass(frozen=True)
class StatementReason:
    """Why ``configuration`` does not reproduce statement ``identifier`` (module docstring)."""

    identifier: str
    configuration: str
    verdict: Verdict
    what_differs: str
    quantities: tuple[QuantityReason, ...]
    sensitivity_computed: bool
    other_configurations: tuple[tuple[str, Verdict], ...]

    def text(self) -> str:
        parts = [self.what_differs] if self.what_differs else []
        if not self.sensitivity_computed:
            parts.append("no sensitivity to the assumed inputs computed in this plan")
        elif self.quantities:
            parts.append("sensitivity: " + " | ".join(q.text() for q in self.quantities))
        if self.other_configurations:
            parts.append("other configurations: " + ", ".join(
                f"{verdict.value} in {name}" for name, verdict in self.other_configurations))
        return ". ".join(parts)


def quantity_reason(sensitivity: InputSensitivity, quantity: JudgedQuantity) -> QuantityReason:
    """The measured effect of every assumed input on ``quantity`` (``QuantityReason``)."""
    changes = sensitivity.changes(quantity)
    reference = changes[0].reference if changes else None
    resolution = RESOLUTION[quantity.measure]

    def status(value):  # stable / unstable from the start / no such mode / a number
        if value is None or math.isnan(value) or value == -math.inf:
            return repr(value)
        return "number"

    def status_changed(change: MeasuredChange) -> bool:
        return status(change.reference) != status(change.perturbed)

    moved = [c for c in changes if status_changed(c) or (c.change is not None and abs(c.change) > resolution)]
    moved.sort(key=lambda c: (not status_changed(c), -abs(c.change or 0.0)))
    strongest = tuple(moved[:STRONGEST_COUNT])
    factor = None
    if quantity.paper_value is not None and strongest and strongest[0].change is not None:
        factor = strongest[0].factor_reaching(quantity.paper_value)
    return QuantityReason(quantity, reference, strongest, factor)


def needs_reason(item: StatementResult) -> bool:
    """Not reproduced, or the same trend where the statement gives numbers (so they are not within 5 %)."""
    return item.verdict is Verdict.NOT_REPRODUCED or (
        item.verdict is Verdict.SAME_TREND and any(q.paper_value is not None for q in item.quantities))


def statement_reasons(all_results, all_statements) -> tuple[tuple[StatementReason, ...], ...]:
    """Per configuration (``all_results[i]`` with its evaluated ``all_statements[i]``), the reason of every statement
    that ``needs_reason``."""
    verdicts = {}
    for results, evaluated in zip(all_results, all_statements):
        for item in evaluated:
            verdicts.setdefault(item.identifier, []).append((results.configuration.name, item.verdict))
    reasons = []
    for results, evaluated in zip(all_results, all_statements):
        name = results.configuration.name
        found = []
        for item in evaluated:
            if not needs_reason(item):
                continue
            found.append(_reason(item, name, results.sensitivity,
                                 tuple((other, v) for other, v in verdicts[item.identifier] if other != name)))
        reasons.append(tuple(found))
    return tuple(reasons)


def _reason(item: StatementResult, configuration: str, sensitivity: InputSensitivity | None,
            others: tuple[tuple[str, Verdict], ...]) -> StatementReason:
    quantities = () if sensitivity is None else tuple(quantity_reason(sensitivity, q) for q in item.quantities)
    differs = f"computed: rigid {item.rigid}; elastic {item.elastic}" + (f" ({item.note})" if item.note else "")
    return StatementReason(item.identifier, configuration, item.verdict, differs, quantities, sensitivity is not None, others)
