"""Parametric studies (paper V, Figs. 7-10, 13, 14): the critical inflow ratio of each mode as one parameter varies.

Each value of the parameter is one configuration override (same keys as the TOML file, e.g.
``wing.torsion_stiffness_factor``) on the loaded configuration; at each value a Floquet sweep over ``inflow_ratios``
finds every mode's critical inflow ratio V_f / (Omega R) (``sim.sweep``). An interrupted study keeps the values done.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Callable

import numpy as np

from sim.config import load_config_text, parameter_spec
from sim.errors import ConfigError, WhirlflutterError
from sim.models import build_model
from sim.sweep import floquet_sweep
from sim.units import SI_UNIT_NAMES

STUDY_LABELS = ("b", "c", "t", "zeta1", "beta1")


@dataclass(frozen=True, eq=False)
class ParametricStudy:
    """Critical inflow ratios (values x labels; NaN: stable over the sweep) against the parameter values.

    ``values`` are in ``unit`` (None for a pure number), as given."""

    parameter: str
    values: np.ndarray
    labels: tuple[str, ...]
    critical_inflow_ratio: np.ndarray
    model: str
    complete: bool
    unit: str | None = None

    def critical(self, label: str) -> np.ndarray:
        return self.critical_inflow_ratio[:, self.labels.index(label)]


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
    model_name: str,
    unit: str | None = None,
    labels=STUDY_LABELS,
    progress: Callable[[int, int, float], None] | None = None,
) -> ParametricStudy:
    """Critical inflow ratios of ``labels`` for each value of ``parameter`` ("table.key", in ``unit`` where it is
    dimensional) applied to ``config_toml``."""
    values = np.asarray(values, dtype=float)
    for value in values:  # every value loads before the first sweep: a bad one fails at once
        load_config_text(config_toml, "<study configuration>", overrides=parameter_override(parameter, value, unit))
    results = np.full((len(values), len(labels)), np.nan)
    done = 0
    complete = True
    try:
        for i, value in enumerate(values):
            parameters = load_config_text(config_toml, "<study configuration>",
                                          overrides=parameter_override(parameter, value, unit)).parameters
            sweep = floquet_sweep(build_model(parameters, model_name), inflow_ratios)
            if not sweep.complete:
                raise KeyboardInterrupt
            for j, label in enumerate(labels):
                ratio = sweep.critical_inflow_ratio(label)
                results[i, j] = math.nan if ratio is None else ratio
            done = i + 1
            if progress is not None:
                progress(done, len(values), float(value))
    except KeyboardInterrupt:
        complete = False
    if done == 0:
        raise KeyboardInterrupt
    return ParametricStudy(parameter, values[:done], tuple(labels), results[:done], model_name, complete, unit)
