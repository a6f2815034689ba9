"""Parametric studies (paper V, Figs. 7-10, 13, 14): the critical inflow ratio of every mode as one parameter varies,
for one or several analyses (the rigid- and elastic-blade models) of one configuration.

Each value of the parameter is one configuration override (same keys as the TOML file, e.g.
``wing.torsion_stiffness_factor``; a dimensional key takes its unit) on the loaded configuration; at each value and
for each model a Floquet sweep over ``inflow_ratios`` finds every mode's critical inflow ratio V_f / (Omega R)
(``sim.workflows.sweep``). The paper's factors work for both analyses with the paper's recipes: the wing stiffness factors
(EI_b, EI_c, GJ: Figs. 7-9), the flap frequency factor ``rotor.teeter_frequency_factor`` (eq 39 teeter spring,
Fig. 10), the lag frequency factor ``rotor.lag_frequency_factor`` (rigid: the lag table times the factor; elastic:
the blade bending stiffnesses times its square, Fig. 13), the precone ``rotor.precone_deg`` (Fig. 14).

Names mean the same at every value: each value's sweep names its modes at the lowest inflow ratio
(``CONTINUATION_START``, next to vacuum, where a wing mode is the coupled mode with that wing mode's participation and
in-vacuo frequency, ``sim.solvers.mode_naming``) and carries them along the inflow ratio by continuity. Along the parameter,
the names at that lowest inflow ratio are checked against the continuation from the previous value: where a veering
along the parameter hands a character from one mode to another, the study says so (a caveat of the value). Every mode unstable anywhere in a sweep is
reported, whatever its name, with its kind (flutter or divergence); a value whose sweep fails is reported as failed
with its reason. An interrupted study keeps the values done for every model.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace
from typing import Callable

import numpy as np

from sim.config import load_config_text, parameter_spec
from sim.errors import ConfigError, WhirlflutterError
from sim.workflows.execution import Executor
from sim.caveats import Caveat, CaveatKind
from sim.solvers.mode_naming import NamedPoint, continue_names, name_first_point
from sim.system.models import build_model
from sim.workflows.point_cache import PointCache
from sim.workflows.sweep import CONTINUATION_START, AnalysisSettings, PointSource, SweepResult, floquet_sweep
from sim.units import SI_UNIT_NAMES

MAIN_LABELS = ("b", "c", "t", "zeta1", "beta1")
"""Modes every study reports, unstable or not (the paper's figures); any other mode is reported where unstable."""
STUDY_CRITICAL_TOLERANCE = 1e-3
"""Tolerance on the inflow ratio of a study's refined critical values: a tenth of the paper figures' resolution."""


@dataclass(frozen=True)
class StudyFailure:
    """A parameter value whose sweep could not be computed, and why."""

    value: float
    reason: str


@dataclass(frozen=True, eq=False)
class StudyCurve:
    """One mode across the parameter values (arrays over ``ParametricStudy.values``): its critical inflow ratio
    (NaN: no crossing in the range), whether it is unstable from the start of the range, the kind of the instability
    (``"flutter"``, ``"divergence"`` or None) and its frequency per rev there."""

    label: str
    name: str
    critical_inflow_ratio: np.ndarray
    unstable_from_start: np.ndarray
    kind: tuple[str | None, ...]
    frequency_per_rev: np.ndarray

    @property
    def unstable_anywhere(self) -> bool:
        return bool(np.any(np.isfinite(self.critical_inflow_ratio)) or np.any(self.unstable_from_start))


@dataclass(frozen=True, eq=False)
class ModelStudy:
    """The study of one model: a curve per mode, the values that failed, and the sweep of each value (None where
    it failed)."""

    model: str
    curves: tuple[StudyCurve, ...]
    failed: tuple[StudyFailure, ...]
    sweeps: tuple[SweepResult | None, ...]

    def curve(self, label: str) -> StudyCurve:
        for curve in self.curves:
            if curve.label == label:
                return curve
        raise WhirlflutterError(f"no mode {label!r} in the {self.model}-blade study; modes: "
                                f"{', '.join(c.label for c in self.curves)}")


@dataclass(frozen=True, eq=False)
class ParametricStudy:
    """Critical inflow ratios of every model against the parameter ``values`` (in ``unit``, None for a number)."""

    parameter: str
    unit: str | None
    values: np.ndarray
    inflow_ratio: np.ndarray
    models: tuple[ModelStudy, ...]
    complete: bool

    def model(self, name: str) -> ModelStudy:
        for study in self.models:
            if study.model == name:
                return study
        raise WhirlflutterError(f"no {name}-blade model in the study of {self.parameter}; models: "
                                f"{', '.join(m.model for m in self.models)}")


def parameter_override(parameter: str, value: float, unit: str | None) -> dict:
    """The configuration override setting ``parameter`` ("table.key") to ``value`` in ``unit``: a dimensional key
    needs its unit (the value is written ``"<value> <unit>"`` and converted by the loader), a pure number none."""
    table, _, key = parameter.partition(".")
    if not table or not key:
        raise WhirlflutterError(f"parameter {parameter!r}: give it as table.key, e.g. wing.torsion_stiffness_factor")
    kind = parameter_spec(parameter).kind
    if kind is None:
        if unit is not None:
            raise ConfigError(f"{parameter} is a pure number: give its values without a unit (not {unit!r})")
        return {table: {key: float(value)}}
    if unit is None:
        raise ConfigError(f"{parameter} is a {kind.replace('_', ' ')}: give the unit of its values, e.g. "
                          f"--unit {SI_UNIT_NAMES[kind]!r}")
    return {table: {key: f"{float(value)!r} {unit}"}}


def parametric_study(
    config_toml: str,
    parameter: str,
    values,
    inflow_ratios,
    *,
    model_names,
    unit: str | None = None,
    settings: AnalysisSettings = AnalysisSettings(),
    executor: Executor | None = None,
    cache: PointCache | None = None,
    progress: Callable[[int, int, float], None] | None = None,
) -> ParametricStudy:
    """The study of ``parameter`` over ``values`` for every model in ``model_names`` (module docstring)."""
    values = np.asarray(values, dtype=float)
    model_names = tuple(model_names)
    ratios = np.asarray(inflow_ratios, dtype=float)

    def model_at(name: str, value: float):
        overrides = parameter_override(parameter, value, unit)
        return build_model(load_config_text(config_toml, "<study configuration>", overrides=overrides).parameters,
                           name)

    for value in values:  # every value loads before the first sweep: a bad one fails at once
        load_config_text(config_toml, "<study configuration>", overrides=parameter_override(parameter, value, unit))
    sweeps: dict[str, list] = {name: [] for name in model_names}
    failures: dict[str, list] = {name: [] for name in model_names}
    previous_start: dict[str, NamedPoint | None] = {name: None for name in model_names}
    done = 0
    complete = True
    try:
        for i, value in enumerate(values):
            for name in model_names:
                try:
                    model = model_at(name, float(value))
                    sweep = floquet_sweep(model, ratios, settings=settings, executor=executor, cache=cache,
                                          critical_tolerance=STUDY_CRITICAL_TOLERANCE)
                except WhirlflutterError as error:
                    sweeps[name].append(None)
                    failures[name].append(StudyFailure(float(value), str(error)))
                    previous_start[name] = None
                    continue
                if not sweep.complete:
                    raise KeyboardInterrupt
                source = PointSource(model, settings, cache=cache)
                start = name_first_point(source.point(CONTINUATION_START))
                if previous_start[name] is not None:
                    sweep = _with_parameter_caveat(sweep, previous_start[name], start, parameter, float(value))
                previous_start[name] = start
                sweeps[name].append(sweep)
            done = i + 1
            if progress is not None:
                progress(done, len(values), float(value))
    except KeyboardInterrupt:
        complete = False
        for name in model_names:
            del sweeps[name][done:]
    if done == 0:
        raise KeyboardInterrupt
    studies = tuple(ModelStudy(name, _study_curves(sweeps[name]), tuple(failures[name]), tuple(sweeps[name]))
                    for name in model_names)
    return ParametricStudy(parameter, unit, values[:done], ratios, studies, complete)


def _with_parameter_caveat(sweep: SweepResult, previous: NamedPoint, start: NamedPoint, parameter: str,
                           value: float) -> SweepResult:
    """The sweep with a caveat where the names at the lowest inflow ratio differ from the continuation of the
    previous value's names across the parameter step (a veering along the parameter)."""
    continued = continue_names(previous, start.point).named
    moved = [m.label for m in start.modes
             if m.label != "rotor_azimuth" and any(c.label == m.label and c.primary != m.primary
                                                   for c in continued.modes)]
    if not moved:
        return sweep
    caveat = Caveat(CaveatKind.NOT_CONVERGED, "mode tracking",
                    f"at {parameter} = {value:g} the modes named {', '.join(moved)} at inflow ratio "
                    f"{start.inflow_ratio:g} (by participation and in-vacuo frequency) are not those the previous "
                    "value's names continue to: a veering along the parameter handed their character to other modes",
                    start.inflow_ratio)
    return replace(sweep, caveats=sweep.caveats + (caveat,))


def _study_curves(sweeps) -> tuple[StudyCurve, ...]:
    labels: list[str] = []
    names: dict[str, str] = {}
    for sweep in sweeps:
        if sweep is None:
            continue
        for entry in sweep.critical:
            if entry.label not in labels and (entry.label in MAIN_LABELS or entry.unstable):
                labels.append(entry.label)
        for curve in sweep.modes:
            names.setdefault(curve.label, curve.name)
    ordered = [label for label in MAIN_LABELS if label in labels] + [l for l in labels if l not in MAIN_LABELS]
    curves = []
    count = len(sweeps)
    for label in ordered:
        critical = np.full(count, np.nan)
        from_start = np.zeros(count, dtype=bool)
        frequency = np.full(count, np.nan)
        kinds: list[str | None] = [None] * count
        for i, sweep in enumerate(sweeps):
            if sweep is None:
                continue
            entry = next((e for e in sweep.critical if e.label == label), None)
            if entry is None:
                continue
            critical[i] = math.nan if entry.inflow_ratio is None else entry.inflow_ratio
            from_start[i] = entry.unstable_from_start
            frequency[i] = math.nan if entry.frequency_per_rev is None else entry.frequency_per_rev
            kinds[i] = entry.kind
        curves.append(StudyCurve(label, names.get(label, label), critical, from_start, tuple(kinds), frequency))
    return tuple(curves)
