"""What the Floquet analysis predicts along a run: Re(s)/Omega, frequency and damping ratio of the named modes at
the run's inflow ratio lambda(t), and each mode's critical inflow ratio.

A ramp's prediction comes from a sweep over the ramp's range (``sim.workflows.sweep.floquet_sweep``: modes named by
continuation from low inflow, critical values refined by root finding) and is interpolated linearly in lambda
between the sweep's points; a run at one inflow ratio has one analysis (``sim.workflows.sweep.analyze_by_continuation``), so
its prediction is constant. Shown are the modes that matter for the onset: those whose Re(s)/Omega rises above
``SHOWN_REAL_PART_PER_REV`` somewhere in the run (the unstable and the nearly unstable ones) and any mode asked for
(e.g. the one a run was started in). Each mode is measured on its dominant coordinate
(``sim.solvers.mode_labels.dominant_coordinate``).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from sim.errors import ModeNotFoundError
from sim.solvers.mode_labels import dominant_coordinate
from sim.workflows.sweep import EXCLUDED_FROM_CRITICAL, SweepResult, analyze_by_continuation
from sim.solvers.stability import StabilityResult

SHOWN_REAL_PART_PER_REV = -0.02
"""Modes whose Re(s)/Omega exceeds this somewhere in the run are shown (the blade modes near -0.1 and the well
damped wing modes are not: they would crowd the damping view and its legend, and set its scale)."""
NEVER_SHOWN = (*EXCLUDED_FROM_CRITICAL, "rotor_speed", "wing_axial")
"""Neutral or non-oscillating rotor modes (nothing to measure or to cross), and the wing's extension (11.6/rev on
the baseline, stiff and uncoupled from the whirl: it would set the scale of the frequency view)."""


@dataclass(frozen=True, eq=False)
class PredictedMode:
    """One named mode along the inflow ratios ``inflow_ratio`` (ascending; one value for a one-point analysis):
    Re(s)/Omega and frequency [per rev], damping ratio [-], its critical inflow ratio in the range (None: stable)
    and kind (``"flutter"``/``"divergence"``), and the coordinate ``channel`` (name, index) that shows it."""

    label: str
    name: str
    inflow_ratio: np.ndarray
    real_part_per_rev: np.ndarray
    frequency_per_rev: np.ndarray
    damping_ratio: np.ndarray
    critical_inflow_ratio: float | None
    instability_kind: str | None
    channel: str
    channel_index: int

    def _interpolate(self, values: np.ndarray, inflow_ratio) -> np.ndarray:
        inflow = np.asarray(inflow_ratio, dtype=float)
        finite = np.isfinite(values)
        if np.count_nonzero(finite) == 1 or self.inflow_ratio.size == 1:
            return np.full(inflow.shape, float(values[finite][0]))
        return np.interp(inflow, self.inflow_ratio[finite], values[finite])

    def real_part_at(self, inflow_ratio) -> np.ndarray:
        """Re(s)/Omega [per rev] at the inflow ratios given (linear in lambda between analysed points)."""
        return self._interpolate(self.real_part_per_rev, inflow_ratio)

    def frequency_at(self, inflow_ratio) -> np.ndarray:
        """Frequency [per rev] at the inflow ratios given."""
        return self._interpolate(self.frequency_per_rev, inflow_ratio)

    def damping_ratio_at(self, inflow_ratio) -> np.ndarray:
        """Damping ratio -Re(s)/|s| [-] at the inflow ratios given."""
        return self._interpolate(self.damping_ratio, inflow_ratio)


@dataclass(frozen=True, eq=False)
class OnsetPrediction:
    """The predicted modes of one model along a run; ``rotational_speed`` Omega [rad/s]."""

    model_name: str
    rotational_speed: float
    modes: tuple[PredictedMode, ...]

    def mode(self, label: str) -> PredictedMode:
        for mode in self.modes:
            if mode.label == label:
                return mode
        raise ModeNotFoundError(f"no predicted mode {label!r}; predicted: {', '.join(m.label for m in self.modes)}")


def _shown(label: str, real_part: np.ndarray, always: tuple[str, ...]) -> bool:
    if label in NEVER_SHOWN:
        return False
    return label in always or bool(np.nanmax(real_part) > SHOWN_REAL_PART_PER_REV)


def prediction_from_sweep(model, sweep: SweepResult, *, always: tuple[str, ...] = ()) -> OnsetPrediction:
    """The prediction along a ramp from a sweep over its inflow ratios (see the module docstring)."""
    modes = []
    for curve in sweep.modes:
        if not _shown(curve.label, curve.real_part_per_rev, always):
            continue
        critical = next((entry for entry in sweep.critical if entry.label == curve.label), None)
        channel = dominant_coordinate(model, curve.label)
        modes.append(PredictedMode(
            label=curve.label, name=curve.name, inflow_ratio=np.array(sweep.inflow_ratio, dtype=float),
            real_part_per_rev=np.array(curve.real_part_per_rev), frequency_per_rev=np.array(curve.frequency_per_rev),
            damping_ratio=np.array(curve.damping_ratio),
            critical_inflow_ratio=None if critical is None else critical.inflow_ratio,
            instability_kind=None if critical is None else critical.kind,
            channel=model.layout.names[channel], channel_index=channel,
        ))
    return OnsetPrediction(model.name, model.parameters.rotor.rotational_speed, tuple(modes))


def prediction_from_analysis(model, analysis: StabilityResult, *, always: tuple[str, ...] = ()) -> OnsetPrediction:
    """The (constant) prediction of a run at the one inflow ratio of ``analysis``."""
    modes = []
    for mode in analysis.modes:
        if not _shown(mode.label, np.array([mode.real_part_per_rev]), always):
            continue
        channel = dominant_coordinate(model, mode.label)
        unstable = mode.real_part_per_rev > 0.0
        modes.append(PredictedMode(
            label=mode.label, name=mode.name, inflow_ratio=np.array([analysis.inflow_ratio]),
            real_part_per_rev=np.array([mode.real_part_per_rev]), frequency_per_rev=np.array([mode.frequency_per_rev]),
            damping_ratio=np.array([mode.damping_ratio]), critical_inflow_ratio=None,
            instability_kind=("divergence" if mode.real_multiplier else "flutter") if unstable else None,
            channel=model.layout.names[channel], channel_index=channel,
        ))
    return OnsetPrediction(model.name, model.parameters.rotor.rotational_speed, tuple(modes))


def prediction_at(model, inflow_ratio: float, *, always: tuple[str, ...] = ()) -> OnsetPrediction:
    """The prediction of a run at one inflow ratio, its modes named by continuation from low inflow."""
    return prediction_from_analysis(model, analyze_by_continuation(model, float(inflow_ratio)), always=always)
