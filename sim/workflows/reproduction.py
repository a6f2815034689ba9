"""The computations behind the paper's results section (Singh & Chopra, IV and V), for one or several configurations.

For each configuration (the embedded baseline calibrated on the rigid-blade analysis, the same unknowns calibrated
on the elastic-blade analysis, the control-system flexibility variant ...), ``reproduce`` computes with both blade
models:

- the baseline sweeps of Figs. 4-6 (frequency and damping versus inflow ratio; the chord damping overlay);
- the parametric studies of Figs. 7-10, 13 and 14 (critical inflow ratios against EI_b, EI_c, GJ, nu_beta,
  nu_zeta and precone), both analyses overlaid;
- the sweeps at nu_beta factor 1.5 of Figs. 11-12;
- the sensitivity of the baseline modes to each assumed input (``sim.workflows.input_sensitivity``), the measured part of the
  reason given for every statement not reproduced.

The paper's figures are not in its text, so the ranges of its studies are not known: ``ReproductionPlan`` holds the
ranges used here. What the paper states is evaluated from these results by ``sim.workflows.paper_statements``.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Callable

import numpy as np

from sim.config import load_config_text
from sim.errors import WhirlflutterError
from sim.workflows.execution import Executor
from sim.workflows.input_sensitivity import ASSUMED_INPUTS, AssumedInput, InputSensitivity, input_sensitivity
from sim.system.models import build_model
from sim.workflows.parametric import ParametricStudy, parametric_study
from sim.workflows.point_cache import PointCache
from sim.workflows.sweep import SweepResult, floquet_sweep

MODELS = ("rigid", "elastic")


@dataclass(frozen=True)
class StudySpec:
    """One parametric study of the paper: its figure, the configuration key and the values studied (in ``unit``)."""

    figure: str
    parameter: str
    values: tuple[float, ...]
    unit: str | None = None
    title: str = ""


@dataclass(frozen=True)
class ReproductionPlan:
    """What is computed: inflow ratios of the baseline sweeps and of the studies, the studies, the nu_beta factor
    of Figs. 11-12, and the assumed inputs of the sensitivity with its inflow ratios (no inputs: no sensitivity).
    ``full`` is the paper's set; ``quick`` a coarse one for a first look (and the tests)."""

    baseline_inflow: tuple[float, ...]
    study_inflow: tuple[float, ...]
    studies: tuple[StudySpec, ...]
    flap_factor_inflow: tuple[float, ...]
    flap_factor: float = 1.5
    sensitivity_inputs: tuple[AssumedInput, ...] = ()
    sensitivity_inflow: tuple[float, ...] = ()

    @classmethod
    def full(cls) -> ReproductionPlan:
        return cls(
            baseline_inflow=tuple(np.round(np.arange(0.05, 1.6001, 0.01), 10)),
            study_inflow=tuple(np.round(np.arange(0.6, 1.7001, 0.05), 10)),
            studies=(
                StudySpec("7", "wing.beam_stiffness_factor", (0.6, 0.8, 1.0, 1.1, 1.2, 1.4),
                          title="wing beamwise bending stiffness EI_b factor"),
                StudySpec("8", "wing.chord_stiffness_factor", (0.6, 0.8, 1.0, 1.2, 1.4),
                          title="wing chordwise bending stiffness EI_c factor"),
                StudySpec("9", "wing.torsion_stiffness_factor", (0.5, 0.6, 0.7, 0.8, 1.0, 1.2),
                          title="wing torsional stiffness GJ factor"),
                StudySpec("10", "rotor.teeter_frequency_factor", (1.0, 1.2, 1.4, 1.6, 1.8, 2.0, 2.2),
                          title="flap frequency nu_beta factor (eq 39 teeter spring)"),
                StudySpec("13", "rotor.lag_frequency_factor", (1.0, 1.3, 1.6, 1.9, 2.2),
                          title="lag frequency nu_zeta factor"),
                StudySpec("14", "rotor.precone_deg", (0.0, 1.0, 2.0, 2.5, 3.0), title="precone [deg]"),
            ),
            flap_factor_inflow=tuple(np.round(np.arange(0.05, 1.6001, 0.05), 10)),
            sensitivity_inputs=ASSUMED_INPUTS,
            sensitivity_inflow=tuple(np.round(np.arange(0.05, 1.7001, 0.05), 10)),
        )

    @classmethod
    def quick(cls) -> ReproductionPlan:
        full = cls.full()
        return cls(
            baseline_inflow=tuple(np.round(np.arange(0.05, 1.6001, 0.05), 10)),
            study_inflow=tuple(np.round(np.arange(0.8, 1.7001, 0.1), 10)),
            studies=tuple(StudySpec(s.figure, s.parameter, _three_values(s.values), s.unit, s.title)
                          for s in full.studies),
            flap_factor_inflow=tuple(np.round(np.arange(0.05, 1.6001, 0.1), 10)),
            sensitivity_inputs=full.sensitivity_inputs[:2],
            sensitivity_inflow=tuple(np.round(np.arange(0.1, 1.7001, 0.1), 10)),
        )


def _three_values(values: tuple[float, ...]) -> tuple[float, ...]:
    """The first, a middle and the last of a study's values, distinct: the baseline 1.0 when it lies inside."""
    inner = values[1:-1]
    middle = 1.0 if 1.0 in inner else inner[len(inner) // 2]
    return values[0], middle, values[-1]


@dataclass(frozen=True)
class Configuration:
    """A configuration the reproduction is computed for: its name, what it is, and its merged TOML."""

    name: str
    description: str
    config_toml: str


@dataclass(frozen=True, eq=False)
class ConfigurationResults:
    """Everything computed for one configuration: per model the baseline sweep and the nu_beta 1.5 sweep, the
    studies (both models in each) and the sensitivity to the assumed inputs (None when the plan has none)."""

    configuration: Configuration
    baseline: tuple[SweepResult, ...]
    flap_factor: tuple[SweepResult, ...]  # at the plan's nu_beta factor
    studies: tuple[ParametricStudy, ...]
    sensitivity: InputSensitivity | None = None

    def baseline_sweep(self, model: str) -> SweepResult:
        return _of_model(self.baseline, model)

    def flap_factor_sweep(self, model: str) -> SweepResult:
        return _of_model(self.flap_factor, model)

    def study(self, parameter: str) -> ParametricStudy:
        for study in self.studies:
            if study.parameter == parameter:
                return study
        raise WhirlflutterError(f"no study of {parameter} in the reproduction of {self.configuration.name}")


def reproduce(configurations, plan: ReproductionPlan, *, executor: Executor | None = None,
              cache: PointCache | None = None,
              progress: Callable[[str], None] | None = None) -> tuple[ConfigurationResults, ...]:
    """Compute ``plan`` for every configuration (module docstring); ``progress(text)`` is told each step."""
    results = []
    for configuration in configurations:
        def say(text: str) -> None:
            if progress is not None:
                progress(f"{configuration.name}: {text}")

        baseline, flap = [], []
        parameters = load_config_text(configuration.config_toml, f"<{configuration.name}>").parameters
        flap_parameters = load_config_text(
            configuration.config_toml, f"<{configuration.name}>",
            overrides={"rotor": {"teeter_frequency_factor": plan.flap_factor}}).parameters
        for name in MODELS:
            say(f"{name}-blade baseline sweep")
            baseline.append(_complete(floquet_sweep(build_model(parameters, name), plan.baseline_inflow,
                                                    executor=executor, cache=cache)))
            say(f"{name}-blade sweep at nu_beta factor {plan.flap_factor:g}")
            flap.append(_complete(floquet_sweep(build_model(flap_parameters, name), plan.flap_factor_inflow,
                                                executor=executor, cache=cache)))
        studies = []
        for spec in plan.studies:
            say(f"study of {spec.parameter} (Fig. {spec.figure})")
            study = parametric_study(configuration.config_toml, spec.parameter, spec.values, plan.study_inflow,
                                     model_names=MODELS, unit=spec.unit, executor=executor, cache=cache)
            if not study.complete:
                raise KeyboardInterrupt
            studies.append(study)
        sensitivity = None
        if plan.sensitivity_inputs:
            sensitivity = input_sensitivity(configuration.config_toml, plan.sensitivity_inputs,
                                            plan.sensitivity_inflow, executor=executor, cache=cache, progress=say)
        results.append(ConfigurationResults(configuration, tuple(baseline), tuple(flap), tuple(studies),
                                            sensitivity))
    return tuple(results)


def _of_model(sweeps, model: str) -> SweepResult:
    for sweep in sweeps:
        if sweep.model == model:
            return sweep
    raise WhirlflutterError(f"no {model}-blade sweep in the reproduction")


def _complete(sweep: SweepResult) -> SweepResult:
    if not sweep.complete:
        raise KeyboardInterrupt
    return sweep
