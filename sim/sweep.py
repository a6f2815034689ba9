"""Stability versus inflow ratio (paper Figs. 4-5) and the critical inflow ratio of every mode.

``floquet_sweep`` analyses the trimmed system at each inflow ratio (``sim.stability``), keeping labels continuous
from point to point, collects one curve per named mode, and refines the first zero crossing of each mode's real part
(the critical inflow ratio V_f / (Omega R), paper V) by Brent's method on the full analysis between the bracketing
points. An interrupted sweep (Ctrl-C) returns what it computed, marked incomplete.
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass
from typing import Callable

import numpy as np
from scipy.optimize import brentq

from sim.caveats import Caveat, CaveatKind
from sim.errors import ModeNotFoundError, WhirlflutterError
from sim.stability import StabilityResult, analyze_stability, critical_crossing

CRITICAL_TOLERANCE = 1e-4  # on the inflow ratio
CONTINUATION_START = 0.05
"""Mode names come from the continuation from low inflow: a sweep (or a one-point analysis) that starts higher is
preceded by unreported points from here up, every ``CONTINUATION_STEP``, so that its first point is named as the
sweep from ``CONTINUATION_START`` names it."""
CONTINUATION_STEP = 0.05
EXCLUDED_FROM_CRITICAL = ("rotor_azimuth",)  # neutral by construction (free rotor)


@dataclass(frozen=True, eq=False)
class ModeCurve:
    """One named mode along the sweep (arrays over the inflow ratios; NaN where the mode was not found)."""

    label: str
    name: str
    frequency_per_rev: np.ndarray
    real_part_per_rev: np.ndarray
    damping_ratio: np.ndarray
    real_multiplier: np.ndarray
    split_real_part_per_rev: np.ndarray  # the second real branch where the mode is split, NaN elsewhere


@dataclass(frozen=True)
class CriticalInflow:
    """Critical inflow ratio of a mode (None: stable over the sweep) and its kind of instability.

    ``refined``: the value is the root of the real part found by Brent's method to ``CRITICAL_TOLERANCE``; False
    where it is the grid point of the first unstable sample (refinement not asked for, interrupted, or the bracket
    did not hold one crossing of one mode: then the sweep carries a NOT_REFINED caveat saying why).
    ``unstable_from_start``: the mode is already unstable at the first inflow ratio of the sweep, so its boundary lies
    below the range (``inflow_ratio`` then holds the first crossing after a return to stability, or None);
    ``frequency_per_rev``/``real_multiplier`` are those at the first unstable point."""

    label: str
    inflow_ratio: float | None
    frequency_per_rev: float | None
    real_multiplier: bool
    refined: bool = False
    unstable_from_start: bool = False

    @property
    def unstable(self) -> bool:
        """Whether the mode is unstable anywhere in the sweep's range."""
        return self.inflow_ratio is not None or self.unstable_from_start

    @property
    def kind(self) -> str | None:
        """``"divergence"`` (real multiplier: the mode is locked to k/2 per rev and grows without oscillating in the
        rotating frame, e.g. the paper's 1/rev torsion divergence), ``"flutter"`` (a complex pair: oscillatory), or
        None where the mode is stable over the sweep."""
        if not self.unstable:
            return None
        return "divergence" if self.real_multiplier else "flutter"

    def describe(self) -> str:
        """``"flutter at 0.539/rev"``, ``"1/rev divergence"``, ``"stable"`` ..."""
        if not self.unstable:
            return "stable"
        if self.real_multiplier:
            return f"{self.frequency_per_rev:.3g}/rev divergence"
        return f"flutter at {self.frequency_per_rev:.3f}/rev"


@dataclass(frozen=True, eq=False)
class SweepResult:
    model: str
    inflow_ratio: np.ndarray
    collective: np.ndarray  # trim collective at 0.75 R [rad]
    modes: tuple[ModeCurve, ...]
    critical: tuple[CriticalInflow, ...]
    complete: bool
    residual_evaluations: int
    caveats: tuple[Caveat, ...] = ()
    """Every point's caveats (trim, Floquet) and the refinements that fell back (``sim.caveats``)."""

    def curve(self, label: str) -> ModeCurve:
        for curve in self.modes:
            if curve.label == label:
                return curve
        raise ModeNotFoundError(f"no mode {label!r} in the {self.model}-blade sweep; modes: "
                                f"{', '.join(c.label for c in self.modes)}")

    def critical_entry(self, label: str) -> CriticalInflow:
        for entry in self.critical:
            if entry.label == label:
                return entry
        raise ModeNotFoundError(f"no critical inflow ratio of mode {label!r} in the {self.model}-blade sweep; "
                                f"modes with one: {', '.join(c.label for c in self.critical)}")

    def critical_inflow_ratio(self, label: str) -> float | None:
        return self.critical_entry(label).inflow_ratio


def parse_number_range(text: str, *, option: str) -> np.ndarray:
    """``"start:stop:step"`` (stop included, positive step) or a comma-separated list -> finite numbers, in the order
    given (no repeats). ``option`` names the command-line option in the messages."""
    try:
        if ":" in text:
            start, stop, step = (float(v) for v in text.split(":"))
            if not step > 0 or stop < start:
                raise ValueError
            count = int(math.floor((stop - start) / step + 1e-9)) + 1
            values = start + step * np.arange(count)
        else:
            values = np.array([float(v) for v in text.split(",")])
    except ValueError:
        raise WhirlflutterError(
            f"{option} {text!r} is not 'start:stop:step' (positive step, stop >= start) or a list 'a,b,c'"
        ) from None
    if values.size == 0 or not np.all(np.isfinite(values)):
        raise WhirlflutterError(f"{option} {text!r}: every value must be a finite number")
    values = np.round(values, 12)
    if len(np.unique(values)) != len(values):
        raise WhirlflutterError(f"{option} {text!r}: a value is given more than once")
    return values


def parse_inflow_range(text: str, *, option: str = "--inflow") -> np.ndarray:
    """Inflow ratios from ``"start:stop:step"`` (stop included) or ``"a,b,c"``: positive, finite, ascending."""
    values = parse_number_range(text, option=option)
    if np.any(values <= 0.0):
        raise WhirlflutterError(f"{option} {text!r}: inflow ratios must be positive")
    if np.any(np.diff(values) <= 0.0):
        raise WhirlflutterError(f"{option} {text!r}: inflow ratios must be given in ascending order")
    return values


def floquet_sweep(
    model,
    inflow_ratios,
    *,
    progress: Callable[[int, int, float], None] | None = None,
    refine_critical: bool = True,
    analysis: Callable = analyze_stability,
    wing_element_count: int | None = None,
) -> SweepResult:
    """Analyse ``model`` at each inflow ratio (ascending) and find each mode's critical inflow ratio.

    ``wing_element_count`` N is passed to ``analysis``: the wing in N finite elements (None: condensed to its tip)."""
    if wing_element_count is not None:
        analysis = functools.partial(analysis, wing_element_count=wing_element_count)
    ratios = np.asarray(inflow_ratios, dtype=float)
    if ratios.ndim != 1 or len(ratios) == 0 or np.any(np.diff(ratios) <= 0):
        raise WhirlflutterError("inflow ratios of a sweep must be a non-empty ascending list")
    points: list[StabilityResult] = []
    complete = True
    previous = continuation_point(model, float(ratios[0]), analysis)
    try:
        for k, ratio in enumerate(ratios):
            collective = None if previous is None else previous.trim.collective
            result = analysis(model, float(ratio), initial_collective=collective, previous=previous)
            points.append(result)
            previous = result
            if progress is not None:
                progress(k + 1, len(ratios), float(ratio))
    except KeyboardInterrupt:
        complete = False
    if not points:
        raise KeyboardInterrupt
    done = ratios[: len(points)]
    curves = _curves(points)
    critical = []
    caveats = [c for p in points for c in p.caveats]
    evaluations = sum(p.residual_evaluations for p in points)
    for curve in curves:
        if curve.label in EXCLUDED_FROM_CRITICAL:
            continue
        k = critical_crossing(curve.real_part_per_rev)
        from_start = bool(curve.real_part_per_rev[0] > 0.0)
        if k is None:
            if from_start:
                critical.append(CriticalInflow(curve.label, None, float(curve.frequency_per_rev[0]),
                                               bool(curve.real_multiplier[0]), unstable_from_start=True))
            else:
                critical.append(CriticalInflow(curve.label, None, None, False))
            continue
        value, refined = float(done[k]), False
        if refine_critical and complete:
            try:
                value, refined, reason = _refine(model, curve.label, points[k - 1], points[k], analysis)
                if not refined:
                    caveats.append(Caveat(CaveatKind.NOT_REFINED, f"critical inflow ratio of {curve.label}",
                                          reason, value))
            except KeyboardInterrupt:  # keep the grid value and what was computed
                complete = False
        first = 0 if from_start else k
        critical.append(CriticalInflow(curve.label, value, float(curve.frequency_per_rev[first]),
                                       bool(curve.real_multiplier[first]), refined, from_start))
    return SweepResult(
        model.name,
        done,
        np.array([p.trim.collective for p in points]),
        curves,
        tuple(critical),
        complete,
        evaluations,
        tuple(caveats),
    )


def continuation_point(model, inflow_ratio: float, analysis: Callable = analyze_stability) -> StabilityResult | None:
    """The analysis at the last continuation point below ``inflow_ratio`` (from ``CONTINUATION_START`` in steps of
    ``CONTINUATION_STEP``), continued point by point so that its names follow the modes from low inflow; None when
    ``inflow_ratio`` is at the start. Pass it as ``previous`` to name the modes at ``inflow_ratio`` the same way."""
    previous = None
    ratio = CONTINUATION_START
    while ratio < inflow_ratio - 0.5 * CONTINUATION_STEP:
        previous = analysis(model, ratio, initial_collective=None if previous is None else previous.trim.collective,
                            previous=previous)
        ratio = round(ratio + CONTINUATION_STEP, 12)
    return previous


def analyze_by_continuation(model, inflow_ratio: float, analysis: Callable = analyze_stability) -> StabilityResult:
    """The stability analysis at one inflow ratio with its modes named as the continuation from low inflow names
    them (``continuation_point``), not by participation at that point alone."""
    previous = continuation_point(model, inflow_ratio, analysis)
    return analysis(model, inflow_ratio, initial_collective=None if previous is None else previous.trim.collective,
                    previous=previous)


def _curves(points: list[StabilityResult]) -> tuple[ModeCurve, ...]:
    labels: list[str] = []
    for point in points:
        for mode in point.modes:
            if mode.label not in labels:
                labels.append(mode.label)
    curves = []
    count = len(points)
    for label in labels:
        values = np.full((5, count), np.nan)
        real = np.zeros(count, dtype=bool)
        name = label
        for k, point in enumerate(points):
            for mode in point.modes:
                if mode.label == label:
                    name = mode.name
                    values[:, k] = (
                        mode.frequency_per_rev,
                        mode.real_part_per_rev,
                        mode.damping_ratio,
                        np.nan if mode.split_real_part_per_rev is None else mode.split_real_part_per_rev,
                        0.0,
                    )
                    real[k] = mode.real_multiplier
        curves.append(ModeCurve(label, name, values[0], values[1], values[2], real, values[3]))
    return tuple(curves)


def _refine(model, label: str, before: StabilityResult, after: StabilityResult, analysis) -> tuple[float, bool, str]:
    """(critical inflow ratio, refined, why not): Brent's method on Re(s)/Omega of ``label`` between the bracketing
    points; the grid point ``after`` where the mode is not found inside the bracket or the bracket holds no sign
    change of one mode (its identity changed)."""
    def real_part(ratio: float) -> float:
        if ratio == before.inflow_ratio:
            return before.mode(label).real_part_per_rev
        if ratio == after.inflow_ratio:
            return after.mode(label).real_part_per_rev
        result = analysis(model, ratio, initial_collective=before.trim.collective, previous=before)
        return result.mode(label).real_part_per_rev

    try:
        return float(brentq(real_part, before.inflow_ratio, after.inflow_ratio, xtol=CRITICAL_TOLERANCE)), True, ""
    except (ValueError, ModeNotFoundError) as error:
        return float(after.inflow_ratio), False, (
            f"the refinement between inflow ratios {before.inflow_ratio:.6g} and {after.inflow_ratio:.6g} failed "
            f"({error}); the first unstable grid point is reported")
