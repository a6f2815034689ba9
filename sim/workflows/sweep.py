"""Stability versus inflow ratio (paper Figs. 4-5) and the critical inflow ratio of every mode.

``floquet_sweep`` analyses the trimmed system at each inflow ratio (``sim.solvers.stability.analyze_point``; the points are
independent, so they may come from an executor of ``sim.workflows.execution`` and from the on-disk ``sim.workflows.point_cache``), then
names the modes along the sweep by continuity (``sim.solvers.mode_naming``): the names are given by participation at the
lowest inflow ratio ``CONTINUATION_START`` (a sweep that starts higher is preceded by unreported points from there, so
a sweep or a one-point analysis names the modes as the sweep from low inflow does), and a step whose continuation is
ambiguous is taken again in halves (up to ``MAXIMUM_SUBDIVISIONS`` times). It collects one curve per named mode and
refines the first zero crossing of each mode's real part (the critical inflow ratio V_f / (Omega R), paper V) by
Brent's method, each trial point named by continuity from the bracket's lower end. A mode unstable at the first
inflow ratio is reported as unstable from the start. An interrupted sweep (Ctrl-C, SIGTERM) returns the points it
has, in order, marked incomplete.
"""

from __future__ import annotations

import hashlib
import math
import pickle
from dataclasses import dataclass
from typing import Callable

import numpy as np
from scipy.optimize import brentq

from sim.caveats import Caveat, CaveatKind
from sim.errors import ModeNotFoundError, WhirlflutterError
from sim.workflows.execution import Executor, SerialExecutor
from sim.solvers.floquet_point import FloquetPoint
from sim.solvers.linearization import DEFAULT_AZIMUTH_SAMPLES
from sim.solvers.mode_naming import NamedPoint, continue_names, name_first_point, with_ambiguity_caveat
from sim.workflows.point_cache import PointCache
from sim.solvers.stability import StabilityResult, analyze_point, critical_crossing, stability_result

CRITICAL_TOLERANCE = 1e-4  # on the inflow ratio
CONTINUATION_START = 0.05
"""Mode names come from the continuation from low inflow (module docstring)."""
CONTINUATION_STEP = 0.05
MAXIMUM_SUBDIVISIONS = 4
"""An ambiguous continuation step is halved up to this many times (a step of 0.01 down to 0.000625)."""
EXCLUDED_FROM_CRITICAL = ("rotor_azimuth",)  # neutral by construction (free rotor)


@dataclass(frozen=True)
class AnalysisSettings:
    """How each point is analysed: azimuth samples of the linearisation, Floquet tolerance, and the wing in
    ``wing_element_count`` finite elements (None: condensed to its tip, paper III.B)."""

    azimuth_samples: int = DEFAULT_AZIMUTH_SAMPLES
    floquet_tolerance: float = 1e-10
    wing_element_count: int | None = None


class PointTask:
    """The analysis of one inflow ratio of ``model`` with ``settings``: a picklable function for the executors."""

    def __init__(self, model, settings: AnalysisSettings) -> None:
        self.model = model
        self.settings = settings

    def __call__(self, inflow_ratio: float) -> FloquetPoint:
        return analyze_point(self.model, float(inflow_ratio), azimuth_samples=self.settings.azimuth_samples,
                             floquet_tolerance=self.settings.floquet_tolerance,
                             wing_element_count=self.settings.wing_element_count).point


def model_fingerprint(model) -> str:
    """What makes a model's analyses differ: its kind, the parameters it reads (``model.analysed_parameters``) and its
    options (``model.options``)."""
    digest = hashlib.sha256()
    digest.update(model.name.encode())
    digest.update(pickle.dumps(model.analysed_parameters, protocol=4))
    digest.update(repr(model.options).encode())
    return digest.hexdigest()


class PointSource:
    """Analysed points of one model: from the cache, else computed (by the executor for many points at once)."""

    def __init__(self, model, settings: AnalysisSettings, *, executor: Executor | None = None,
                 cache: PointCache | None = None, task: Callable[[float], FloquetPoint] | None = None) -> None:
        self.task = task if task is not None else PointTask(model, settings)
        self.executor = executor if executor is not None else SerialExecutor()
        self.cache = cache
        self.cache_key_parts = ((model_fingerprint(model) if cache is not None else ""),
                                (settings.azimuth_samples, settings.floquet_tolerance, settings.wing_element_count))
        self.computed = 0

    @classmethod
    def for_task(cls, task, cache: PointCache | None, cache_key_parts: tuple) -> PointSource:
        """A serial source of ``task``'s points with the cache keys of another source (inside a worker)."""
        source = cls.__new__(cls)
        source.task, source.executor, source.cache = task, SerialExecutor(), cache
        source.cache_key_parts, source.computed = cache_key_parts, 0
        return source

    def _key(self, ratio: float) -> str:
        return self.cache.key(self.cache_key_parts[0], ratio, self.cache_key_parts[1])

    def points(self, ratios, progress: Callable[[int, int, float], None] | None = None
               ) -> tuple[list[FloquetPoint], bool]:
        """(points of the first consecutive ratios done, complete): the cached ones at once, the others computed."""
        ratios = [float(r) for r in ratios]
        found: dict[int, FloquetPoint] = {}
        if self.cache is not None:
            for k, ratio in enumerate(ratios):
                cached = self.cache.get(self._key(ratio))
                if cached is not None:
                    found[k] = cached
        missing = [k for k in range(len(ratios)) if k not in found]
        results: list[FloquetPoint] = []
        complete = True
        computed = iter(self.executor.map(self.task, [ratios[k] for k in missing]))
        try:
            for k in range(len(ratios)):
                if k not in found:
                    point = next(computed)
                    self.computed += 1
                    if self.cache is not None:
                        self.cache.put(self._key(ratios[k]), point)
                    found[k] = point
                results.append(found[k])
                if progress is not None:
                    progress(k + 1, len(ratios), ratios[k])
        except KeyboardInterrupt:
            complete = False
        finally:
            close = getattr(computed, "close", None)
            if close is not None:
                close()
        return results, complete

    def point(self, ratio: float) -> FloquetPoint:
        points, complete = self.points([ratio])
        if not complete:
            raise KeyboardInterrupt
        return points[0]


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
    dominant_group: str | None = None
    """The label group the mode participates in most where it first is unstable: a name follows its mode
    continuously from low inflow, and a mode may have taken another group's character by then."""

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
    """Every point's caveats (trim, Floquet, naming) and the refinements that fell back (``sim.caveats``)."""
    points: tuple[NamedPoint, ...] = ()
    """The named points of the sweep (its grid), for continuing from them."""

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


def continuation_ratios(first: float, start: float = CONTINUATION_START) -> list[float]:
    """The unreported inflow ratios from ``start`` up to below ``first``, every ``CONTINUATION_STEP``."""
    ratios = []
    ratio = start
    while ratio < first - 0.5 * CONTINUATION_STEP:
        ratios.append(ratio)
        ratio = round(ratio + CONTINUATION_STEP, 12)
    return ratios


def continue_with_subdivision(previous: NamedPoint, point: FloquetPoint, source: PointSource | None,
                              depth: int = 0) -> NamedPoint:
    """``point`` named by continuity from ``previous``; an ambiguous step is taken again through its midpoint (not
    when ``source`` is None: an interrupted sweep computes no more points)."""
    continuation = continue_names(previous, point)
    if not continuation.wants_finer_step or depth >= MAXIMUM_SUBDIVISIONS or source is None:
        return with_ambiguity_caveat(continuation)
    middle = source.point(round(0.5 * (previous.inflow_ratio + point.inflow_ratio), 12))
    named_middle = continue_with_subdivision(previous, middle, source, depth + 1)
    named = continue_with_subdivision(named_middle, point, source, depth + 1)
    tracking = tuple(c for c in named_middle.caveats if c.quantity == "mode tracking")
    return NamedPoint(named.point, named.modes, tracking + named.caveats) if tracking else named


def name_along(points, source: PointSource | None, start: NamedPoint | None = None) -> list[NamedPoint]:
    """Names of consecutive points: continued from ``start`` (or given by participation at the first point)."""
    named = []
    previous = start
    for point in points:
        previous = name_first_point(point) if previous is None else continue_with_subdivision(previous, point, source)
        named.append(previous)
    return named


def floquet_sweep(
    model,
    inflow_ratios,
    *,
    progress: Callable[[int, int, float], None] | None = None,
    refine_critical: bool = True,
    settings: AnalysisSettings = AnalysisSettings(),
    wing_element_count: int | None = None,
    executor: Executor | None = None,
    cache: PointCache | None = None,
    start: NamedPoint | None = None,
    point_task: Callable[[float], FloquetPoint] | None = None,
    critical_tolerance: float = CRITICAL_TOLERANCE,
) -> SweepResult:
    """Analyse ``model`` at each inflow ratio (ascending) and find each mode's critical inflow ratio.

    ``wing_element_count`` N: the wing in N finite elements (None: condensed to its tip). ``executor`` computes the
    points (default: here, serially; the numbers do not depend on it), ``cache`` keeps them on disk. ``start``: a
    named point at a lower inflow ratio to continue the names from (a study continues them along its parameter);
    default: from ``CONTINUATION_START``. ``point_task`` replaces the analysis of a point (tests).
    ``critical_tolerance``: on the inflow ratio, of the refined critical values (the crossings are refined in
    parallel on the executor)."""
    if wing_element_count is not None:
        settings = AnalysisSettings(settings.azimuth_samples, settings.floquet_tolerance, wing_element_count)
    ratios = np.asarray(inflow_ratios, dtype=float)
    if ratios.ndim != 1 or len(ratios) == 0 or np.any(np.diff(ratios) <= 0):
        raise WhirlflutterError("inflow ratios of a sweep must be a non-empty ascending list")
    source = PointSource(model, settings, executor=executor, cache=cache, task=point_task)
    prefix = continuation_ratios(float(ratios[0]), CONTINUATION_START if start is None else start.inflow_ratio)
    if start is not None:
        prefix = [r for r in prefix if r > start.inflow_ratio]

    def grid_progress(done: int, count: int, value: float) -> None:
        if progress is not None and done > len(prefix):
            progress(done - len(prefix), len(ratios), value)

    points, complete = source.points([*prefix, *ratios], grid_progress)
    if len(points) <= len(prefix):
        raise KeyboardInterrupt
    named_all = name_along(points, source if complete else None, start)
    named = named_all[len(prefix):]
    done = ratios[: len(named)]
    curves = _curves(named)
    caveats = [c for p in named for c in p.point.caveats + p.caveats]
    crossings = []  # (curve, k, from_start) in the order of the curves
    for curve in curves:
        if curve.label in EXCLUDED_FROM_CRITICAL:
            continue
        crossings.append((curve, critical_crossing(curve.real_part_per_rev), bool(curve.real_part_per_rev[0] > 0.0)))
    brackets = [(curve.label, named[k - 1], named[k]) for curve, k, _ in crossings if k is not None]
    refinements: dict[str, tuple[float, bool, str]] = {}
    if refine_critical and complete and brackets:
        task = RefinementTask(source.task, critical_tolerance,
                              source.cache if source.executor.same_machine else None, source.cache_key_parts)
        try:
            for (label, _, _), outcome in zip(brackets, source.executor.map(task, brackets)):
                refinements[label] = outcome
        except KeyboardInterrupt:  # keep the grid values and what was computed
            complete = False
    critical = []
    for curve, k, from_start in crossings:
        if k is None:
            if from_start:
                critical.append(CriticalInflow(curve.label, None, float(curve.frequency_per_rev[0]),
                                               bool(curve.real_multiplier[0]), unstable_from_start=True,
                                               dominant_group=_dominant_group(named[0], curve.label)))
            else:
                critical.append(CriticalInflow(curve.label, None, None, False))
            continue
        value, refined = float(done[k]), False
        if curve.label in refinements:
            value, refined, reason = refinements[curve.label]
            if not refined:
                caveats.append(Caveat(CaveatKind.NOT_REFINED, f"critical inflow ratio of {curve.label}", reason,
                                      value))
        first = 0 if from_start else k
        critical.append(CriticalInflow(curve.label, value, float(curve.frequency_per_rev[first]),
                                       bool(curve.real_multiplier[first]), refined, from_start,
                                       _dominant_group(named[first], curve.label)))
    return SweepResult(
        model.name,
        done,
        np.array([p.point.collective for p in named]),
        curves,
        tuple(critical),
        complete,
        sum(p.point.residual_evaluations for p in named),
        tuple(caveats),
        tuple(named),
    )


def analyze_by_continuation(model, inflow_ratio: float, *, settings: AnalysisSettings = AnalysisSettings(),
                            cache: PointCache | None = None) -> StabilityResult:
    """The full stability analysis at one inflow ratio (trim, Floquet result, mode shapes) with its modes named as
    the sweep from low inflow names them."""
    source = PointSource(model, settings, cache=cache)
    named = name_along([source.point(r) for r in continuation_ratios(inflow_ratio)], source)
    analysis = analyze_point(model, float(inflow_ratio), azimuth_samples=settings.azimuth_samples,
                             floquet_tolerance=settings.floquet_tolerance,
                             wing_element_count=settings.wing_element_count)
    point = name_first_point(analysis.point) if not named else continue_with_subdivision(named[-1], analysis.point,
                                                                                         source)
    return stability_result(analysis, point)


def _dominant_group(point: NamedPoint, label: str) -> str | None:
    mode = next((m for m in point.modes if m.label == label), None)
    if mode is None:
        return None
    return point.point.group_labels[int(np.argmax(mode.participation))]


def critical_by_character(sweep: SweepResult, group: str) -> CriticalInflow | None:
    """The first instability of the sweep whose mode participates most in ``group`` there (the paper's "wing chord
    mode flutter" read as the mode with chord character at its boundary, whatever name it carries from low inflow);
    None if no unstable mode has that character."""
    entries = [c for c in sweep.critical if c.unstable and c.dominant_group == group]
    if not entries:
        return None
    return min(entries, key=lambda c: -math.inf if c.unstable_from_start else c.inflow_ratio)


def _curves(points: list[NamedPoint]) -> tuple[ModeCurve, ...]:
    labels: list[str] = []
    for point in points:
        for mode in point.modes:
            if mode.label not in labels:
                labels.append(mode.label)
    curves = []
    count = len(points)
    for label in labels:
        values = np.full((4, count), np.nan)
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
                    )
                    real[k] = mode.real_multiplier
        curves.append(ModeCurve(label, name, values[0], values[1], values[2], real, values[3]))
    return tuple(curves)


class RefinementTask:
    """Brent's method on Re(s)/Omega of one mode between two bracketing named points: a picklable function of
    (label, before, after) -> (critical inflow ratio, refined, why not) for the executors, each trial point analysed
    by ``point_task`` (through the point cache where one is given) and named by continuity from ``before``; the grid
    point ``after`` where the mode is not found inside the bracket or the bracket holds no sign change of one mode."""

    def __init__(self, point_task, tolerance: float, cache: PointCache | None, cache_key_parts: tuple) -> None:
        self.point_task = point_task
        self.tolerance = tolerance
        self.cache = cache
        self.cache_key_parts = cache_key_parts

    def __call__(self, bracket) -> tuple[float, bool, str]:
        label, before, after = bracket
        source = PointSource.for_task(self.point_task, self.cache, self.cache_key_parts)

        def real_part(ratio: float) -> float:
            if ratio == before.inflow_ratio:
                return before.mode(label).real_part_per_rev
            if ratio == after.inflow_ratio:
                return after.mode(label).real_part_per_rev
            named = continue_with_subdivision(before, source.point(ratio), source)
            return named.mode(label).real_part_per_rev

        try:
            return float(brentq(real_part, before.inflow_ratio, after.inflow_ratio, xtol=self.tolerance)), True, ""
        except (ValueError, ModeNotFoundError) as error:
            return float(after.inflow_ratio), False, (
                f"the refinement between inflow ratios {before.inflow_ratio:.6g} and {after.inflow_ratio:.6g} "
                f"failed ({error}); the first unstable grid point is reported")
