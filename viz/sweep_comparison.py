"""Two or more stability sweeps side by side (paper Fig. 6: the rigid- and elastic-blade analyses of one system).

The pure data step of ``whirl compare``; plotting is in ``viz.comparison_plots``.

``compare_sweeps(sweeps, labels, names=...)`` checks that every chosen mode label is in every sweep, takes each
sweep's critical inflow ratio V_f/(Omega R) of each label exactly as the sweep found it (``SweepResult.critical``,
refined by root-finding in ``sim.workflows.sweep``), and the differences against the first sweep (the reference):
``difference = value(sweep) - value(reference)``, None where either is stable over its range. Sweeps on different
inflow grids are aligned on the inflow ratios they share (``common_inflow_ratio``, matched to 1e-9), where the
largest difference of the real part of the exponent, |Re(s_i) - Re(s_ref)|/Omega, is also given per label.

``read_sweep_file(path)`` reads a ``sweep.json`` written by ``viz.sweep_files.sweep_to_json`` back into a
``SweepResult`` (no recomputation); ``comparison_to_json`` and ``comparison_table`` give compare.json and the
printed table.
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass
from pathlib import Path
from typing import Sequence

import numpy as np

from sim.caveats import Caveat, CaveatKind
from sim.errors import WhirlflutterError
from sim.solvers.mode_labels import LABEL_NAMES, label_groups
from sim.workflows.sweep import CriticalInflow, ModeCurve, SweepResult

ALIGNMENT_TOLERANCE = 1e-9
"""Two inflow ratios of different sweeps are the same point when they differ by less than this."""
DEFAULT_LABELS = ("c", "b", "t", "zeta1")
"""The paper's Fig. 6 is the chord mode c; the beam, torsion and differential lag modes are the ones it discusses."""


class SweepComparisonError(WhirlflutterError):
    """Sweeps cannot be compared as asked (a sweep file missing or malformed, a mode label not in a sweep ...)."""


@dataclass(frozen=True)
class ComparedCritical:
    """One mode label across the compared sweeps.

    ``entries[i]``: the critical inflow ratio of sweep i (``CriticalInflow.inflow_ratio`` None: stable over that
    sweep's range), or None where the sweep reports no critical value for the label (``rotor_azimuth``, neutral by
    construction). ``differences[i]``: value(i) - value(reference), None unless both are numbers (0.0 for the
    reference itself). ``max_real_part_difference[i]``: max over the common inflow ratios of |Re(s_i) - Re(s_ref)|
    per rev (None without common finite points).
    """

    label: str
    name: str
    entries: tuple[CriticalInflow | None, ...]
    differences: tuple[float | None, ...]
    max_real_part_difference: tuple[float | None, ...]

    @property
    def values(self) -> tuple[float | None, ...]:
        return tuple(None if e is None else e.inflow_ratio for e in self.entries)


@dataclass(frozen=True, eq=False)
class SweepComparison:
    """Sweeps named ``names`` (the first is the reference) compared on the mode ``labels``."""

    names: tuple[str, ...]
    sweeps: tuple[SweepResult, ...]
    sources: tuple[str | None, ...]
    labels: tuple[str, ...]
    critical: tuple[ComparedCritical, ...]
    common_inflow_ratio: np.ndarray

    @property
    def reference(self) -> str:
        return self.names[0]

    def sweep(self, name: str) -> SweepResult:
        return self.sweeps[self.names.index(name)]

    def row(self, label: str) -> ComparedCritical:
        for row in self.critical:
            if row.label == label:
                return row
        raise KeyError(f"no label {label!r} in the comparison; labels: {', '.join(self.labels)}")

    def curve(self, name: str, label: str) -> ModeCurve:
        return self.sweep(name).curve(label)


def available_labels(model) -> tuple[str, ...]:
    """Mode labels a model's sweep can have: its named label groups and the neutral rotor azimuth mode; a model with
    more modes than groups names the others after a group, numbered from 2 (``eta1_2``: ``sim.solvers.mode_naming``), which
    ``check_labels`` accepts too. A sweep need not find every one of them."""
    named = tuple(g.label for g in label_groups(model) if g.label in LABEL_NAMES)
    return named + tuple(label for label in ("rotor_azimuth",) if label not in named)


def parse_labels(text: str) -> tuple[str, ...]:
    """``"c,b,t"`` -> ("c", "b", "t"); empty entries and repeats are errors."""
    labels = tuple(part.strip() for part in text.split(","))
    if not labels or any(not label for label in labels):
        raise SweepComparisonError(f"--labels {text!r}: give comma-separated mode labels, e.g. c,b,t,zeta1")
    repeated = sorted({label for label in labels if labels.count(label) > 1})
    if repeated:
        raise SweepComparisonError(f"--labels {text!r}: {', '.join(repeated)} given more than once")
    return labels


def check_labels(labels: Sequence[str], available: Sequence[str], where: str) -> None:
    """Every label must be available in ``where`` (a model or a sweep file, named in the message)."""
    def known(label: str) -> bool:
        base, _, number = label.rpartition("_")
        return label in available or (base in available and number.isdigit() and int(number) >= 2)

    unknown = [label for label in labels if not known(label)]
    if unknown:
        raise SweepComparisonError(
            f"mode label{'s' if len(unknown) > 1 else ''} {', '.join(unknown)} not in {where}; "
            f"available: {', '.join(available)}"
        )


def unique_names(models: Sequence[str], sources: Sequence[str | Path | None]) -> tuple[str, ...]:
    """The model names, made unique where two sweeps share a model: ``model:parent-directory``, then ``#k``."""
    models = list(models)
    names = [f"{model}:{Path(source).resolve().parent.name}" if models.count(model) > 1 and source is not None
             else model for model, source in zip(models, sources)]
    return tuple(f"{name}#{k + 1}" if names.count(name) > 1 else name for k, name in enumerate(names))


def compare_sweeps(
    sweeps: Sequence[SweepResult],
    labels: Sequence[str] = DEFAULT_LABELS,
    *,
    names: Sequence[str] | None = None,
    sources: Sequence[str | None] | None = None,
    allow_missing: bool = False,
) -> SweepComparison:
    """Critical inflow ratios of ``labels`` in each sweep, their differences from the first sweep, and the
    alignment of the sweeps on their common inflow ratios (see the module docstring).

    A label that is not in a sweep is an error, unless ``allow_missing`` (labels already checked against the model,
    ``available_labels``, but not found at any inflow ratio): its curve is then NaN and it has no critical value."""
    sweeps = tuple(sweeps)
    if not sweeps:
        raise SweepComparisonError("no sweeps to compare")
    sources = tuple(sources) if sources is not None else (None,) * len(sweeps)
    names = tuple(names) if names is not None else unique_names([s.model for s in sweeps], sources)
    if len(names) != len(sweeps) or len(sources) != len(sweeps):
        raise SweepComparisonError("give one name and one source per sweep")
    if len(set(names)) != len(names):
        raise SweepComparisonError(f"sweep names must be unique, got {', '.join(names)}")
    labels = tuple(labels)
    if not labels:
        raise SweepComparisonError("no mode labels to compare")
    if allow_missing:
        sweeps = tuple(_with_missing_curves(sweep, labels) for sweep in sweeps)
    for name, source, sweep in zip(names, sources, sweeps):
        check_labels(labels, [c.label for c in sweep.modes], f"the {name} sweep" + (f" ({source})" if source else ""))
    common, indices = _common_inflow_ratios(sweeps)
    rows = []
    for label in labels:
        entries = tuple(_critical_entry(sweep, label) for sweep in sweeps)
        values = [None if e is None else e.inflow_ratio for e in entries]
        differences = tuple(
            None if values[0] is None or value is None else float(value - values[0]) for value in values
        )
        reference = sweeps[0].curve(label).real_part_per_rev[indices[0]]
        largest = []
        for sweep, index in zip(sweeps, indices):
            gap = np.abs(sweep.curve(label).real_part_per_rev[index] - reference)
            gap = gap[np.isfinite(gap)]
            largest.append(float(gap.max()) if len(gap) else None)
        name = next((c.name for c in sweeps[0].modes if c.label == label), LABEL_NAMES.get(label, label))
        rows.append(ComparedCritical(label, name, entries, differences, tuple(largest)))
    return SweepComparison(names, sweeps, sources, labels, tuple(rows), common)


def _with_missing_curves(sweep: SweepResult, labels: Sequence[str]) -> SweepResult:
    present = {c.label for c in sweep.modes}
    missing = [label for label in labels if label not in present]
    if not missing:
        return sweep
    nan = np.full(len(sweep.inflow_ratio), np.nan)
    extra = tuple(ModeCurve(label, LABEL_NAMES.get(label, label), nan, nan, nan, np.zeros(len(nan), dtype=bool), nan)
                  for label in missing)
    return SweepResult(sweep.model, sweep.inflow_ratio, sweep.collective, sweep.modes + extra, sweep.critical,
                       sweep.complete, sweep.residual_evaluations)


def _critical_entry(sweep: SweepResult, label: str) -> CriticalInflow | None:
    return next((entry for entry in sweep.critical if entry.label == label), None)


def _common_inflow_ratios(sweeps: Sequence[SweepResult]) -> tuple[np.ndarray, list[np.ndarray]]:
    """Inflow ratios present in every sweep and, per sweep, the indices of those points."""
    common = np.asarray(sweeps[0].inflow_ratio, dtype=float)
    for sweep in sweeps[1:]:
        ratios = np.asarray(sweep.inflow_ratio, dtype=float)
        keep = np.array([np.any(np.abs(ratios - value) < ALIGNMENT_TOLERANCE) for value in common], dtype=bool)
        common = common[keep] if len(common) else common
    indices = []
    for sweep in sweeps:
        ratios = np.asarray(sweep.inflow_ratio, dtype=float)
        indices.append(np.array([int(np.argmin(np.abs(ratios - value))) for value in common], dtype=int))
    return common, indices


# ---------------------------------------------------------------------------------------------------- sweep.json
def read_sweep_file(path: str | Path) -> SweepResult:
    """A ``sweep.json`` (``viz.sweep_files`` format) as a ``SweepResult``; errors name the file and the problem."""
    path = Path(path)
    if not path.is_file():
        raise SweepComparisonError(f"--sweeps {path}: no such file" + (" (a directory)" if path.is_dir() else ""))
    try:
        text = path.read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError) as error:
        raise SweepComparisonError(f"--sweeps {path}: cannot read it ({error})") from None
    return sweep_from_json(text, str(path))


def sweep_from_json(text: str, source: str = "sweep.json") -> SweepResult:
    """Parse the text of a sweep.json (see ``viz.sweep_files``); null numbers become NaN."""
    try:
        document = json.loads(text)
    except json.JSONDecodeError as error:
        raise SweepComparisonError(f"{source}: not a sweep file: invalid JSON ({error})") from None
    problem = _Problem(source)
    if not isinstance(document, dict):
        raise problem("the top level is not an object")
    model = problem.field(document, "model", str)
    ratios = problem.numbers(document, "inflow_ratio")
    count = len(ratios)
    if count == 0 or np.any(~np.isfinite(ratios)) or np.any(np.diff(ratios) <= 0):
        raise problem("inflow_ratio must be a non-empty ascending list of numbers")
    collective = np.radians(problem.numbers(document, "collective_deg", count))
    complete = problem.field(document, "complete", bool)
    modes = []
    for k, entry in enumerate(problem.field(document, "modes", list)):
        where = f"modes[{k}]"
        if not isinstance(entry, dict):
            raise problem(f"{where} is not an object")
        label = problem.field(entry, "label", str, where)
        flags = problem.field(entry, "real_multiplier", list, where)
        if len(flags) != count or not all(isinstance(v, bool) for v in flags):
            raise problem(f"{where}.real_multiplier must be {count} true/false values")
        modes.append(ModeCurve(
            label,
            problem.field(entry, "name", str, where),
            problem.numbers(entry, "frequency_per_rev", count, where),
            problem.numbers(entry, "real_part_per_rev", count, where),
            problem.numbers(entry, "damping_ratio", count, where),
            np.array(flags, dtype=bool),
            problem.numbers(entry, "split_real_part_per_rev", count, where),
        ))
    critical = []
    for k, entry in enumerate(problem.field(document, "critical", list)):
        where = f"critical[{k}]"
        if not isinstance(entry, dict):
            raise problem(f"{where} is not an object")
        value = problem.optional_number(entry, "inflow_ratio", where)
        critical.append(CriticalInflow(
            problem.field(entry, "label", str, where),
            value,
            problem.optional_number(entry, "frequency_per_rev", where),
            bool(problem.field(entry, "real_multiplier", bool, where)),
            bool(problem.field(entry, "refined", bool, where)),
            bool(problem.field(entry, "unstable_from_start", bool, where)),
            entry.get("dominant_group") if isinstance(entry.get("dominant_group"), str) else None,
        ))
    caveats = []
    for k, entry in enumerate(problem.field(document, "caveats", list)):
        where = f"caveats[{k}]"
        if not isinstance(entry, dict):
            raise problem(f"{where} is not an object")
        kind = problem.field(entry, "kind", str, where)
        try:
            kind = CaveatKind(kind)
        except ValueError:
            raise problem(f"{where}.kind {kind!r} is not one of {', '.join(k.value for k in CaveatKind)}") from None
        caveats.append(Caveat(kind, problem.field(entry, "quantity", str, where),
                              problem.field(entry, "message", str, where),
                              problem.optional_number(entry, "inflow_ratio", where)))
    return SweepResult(model, ratios, collective, tuple(modes), tuple(critical), complete, 0, tuple(caveats))


class _Problem:
    """Field access on a parsed sweep.json whose errors say which file and which field."""

    def __init__(self, source: str) -> None:
        self.source = source

    def __call__(self, text: str) -> SweepComparisonError:
        return SweepComparisonError(f"{self.source}: not a valid sweep file: {text}")

    def field(self, document: dict, key: str, kind: type, where: str = ""):
        name = f"{where}.{key}" if where else key
        if key not in document:
            raise self(f"missing {name}")
        value = document[key]
        if not isinstance(value, kind) or (kind is not bool and isinstance(value, bool)):
            raise self(f"{name} must be {_KIND_NAMES[kind]}")
        return value

    def numbers(self, document: dict, key: str, count: int | None = None, where: str = "") -> np.ndarray:
        name = f"{where}.{key}" if where else key
        values = self.field(document, key, list, where)
        if any(v is not None and (isinstance(v, bool) or not isinstance(v, (int, float))) for v in values):
            raise self(f"{name} must be a list of numbers (null for none)")
        if count is not None and len(values) != count:
            raise self(f"{name} has {len(values)} values for {count} inflow ratios")
        return np.array([math.nan if v is None else float(v) for v in values], dtype=float)

    def optional_number(self, document: dict, key: str, where: str) -> float | None:
        if key not in document:
            raise self(f"missing {where}.{key}")
        value = document[key]
        if value is None:
            return None
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            raise self(f"{where}.{key} must be a number or null")
        return float(value)


_KIND_NAMES = {str: "a string", bool: "true or false", list: "a list", dict: "an object"}


# ---------------------------------------------------------------------------------------------------- outputs
def _clean(values) -> list:
    return [None if not math.isfinite(v) else v for v in np.asarray(values, dtype=float).tolist()]


def comparison_to_json(comparison: SweepComparison) -> str:
    """compare.json: per sweep its critical inflow ratios per label and the curves; the differences per label.

    {"reference": name, "labels": [...], "common_inflow_ratio": [...],
     "sweeps": [{"name", "model", "source", "complete", "inflow_ratio": [first, last, count],
                 "critical": {label: {"inflow_ratio", "frequency_per_rev", "real_multiplier"} or null},
                 "curves": {label: {"inflow_ratio", "frequency_per_rev", "real_part_per_rev", "damping_ratio",
                                    "real_multiplier", "split_real_part_per_rev"}}}],
     "differences": {label: {name: value(name) - value(reference) or null}},
     "max_real_part_difference": {label: {name: value or null}}}
    Real parts are Re(s)/Omega (positive = unstable); NaN is null.
    """
    sweeps = []
    for k, (name, source, sweep) in enumerate(zip(comparison.names, comparison.sources, comparison.sweeps)):
        critical = {}
        curves = {}
        for row in comparison.critical:
            entry = row.entries[k]
            critical[row.label] = None if entry is None else {
                "inflow_ratio": entry.inflow_ratio,
                "frequency_per_rev": entry.frequency_per_rev,
                "real_multiplier": entry.real_multiplier,
            }
            curve = sweep.curve(row.label)
            curves[row.label] = {
                "inflow_ratio": _clean(sweep.inflow_ratio),
                "frequency_per_rev": _clean(curve.frequency_per_rev),
                "real_part_per_rev": _clean(curve.real_part_per_rev),
                "damping_ratio": _clean(curve.damping_ratio),
                "real_multiplier": [bool(v) for v in curve.real_multiplier],
                "split_real_part_per_rev": _clean(curve.split_real_part_per_rev),
            }
        sweeps.append({
            "name": name,
            "model": sweep.model,
            "source": source,
            "complete": sweep.complete,
            "inflow_ratio": [float(sweep.inflow_ratio[0]), float(sweep.inflow_ratio[-1]), len(sweep.inflow_ratio)],
            "critical": critical,
            "curves": curves,
        })
    document = {
        "reference": comparison.reference,
        "labels": list(comparison.labels),
        "common_inflow_ratio": _clean(comparison.common_inflow_ratio),
        "sweeps": sweeps,
        "differences": {row.label: dict(zip(comparison.names, row.differences)) for row in comparison.critical},
        "max_real_part_difference": {
            row.label: dict(zip(comparison.names, row.max_real_part_difference)) for row in comparison.critical
        },
    }
    return json.dumps(document, indent=1, allow_nan=False)


def _value_text(entry: CriticalInflow | None) -> str:
    if entry is None:
        return "n/a"
    if entry.inflow_ratio is None:
        return "stable"
    return f"{entry.inflow_ratio:.4f}" + ("*" if entry.real_multiplier else "")


def comparison_table(comparison: SweepComparison) -> list[str]:
    """The printed table: critical inflow ratio per label (rows) and sweep (columns), then each sweep minus the
    reference, then (two or more sweeps) the largest |d Re(s)/Omega| on the common inflow ratios."""
    others = comparison.names[1:]
    width = max(10, *(len(n) + 2 for n in comparison.names))
    difference_names = [f"{n}-{comparison.reference}" for n in others]
    difference_width = max([10] + [len(n) + 2 for n in difference_names])
    header = f"{'mode':<7}{'name':<28}" + "".join(f"{n:>{width}}" for n in comparison.names)
    header += "".join(f"{n:>{difference_width}}" for n in difference_names)
    if others:
        header += "".join(f"{'max|dRe| ' + n:>{max(14, len(n) + 11)}}" for n in others)
    lines = [header]
    for row in comparison.critical:
        line = f"{row.label:<7}{row.name[:27]:<28}" + "".join(f"{_value_text(e):>{width}}" for e in row.entries)
        line += "".join(f"{'-' if d is None else format(d, '+.4f'):>{difference_width}}" for d in row.differences[1:])
        if others:
            line += "".join(f"{'-' if g is None else format(g, '.4f'):>{max(14, len(n) + 11)}}"
                            for n, g in zip(others, row.max_real_part_difference[1:]))
        lines.append(line)
    notes = []
    for name, sweep in zip(comparison.names, comparison.sweeps):
        notes.append(f"{name}: {len(sweep.inflow_ratio)} inflow ratios {sweep.inflow_ratio[0]:.4g}.."
                     f"{sweep.inflow_ratio[-1]:.4g}" + ("" if sweep.complete else " (INTERRUPTED: partial sweep)"))
    lines.append("critical V/(Omega R); stable: no crossing in the sweep's range; * real multiplier (1/rev divergence)")
    if others:
        lines.append(f"max|dRe|: largest |Re(s)/Omega - reference| on the {len(comparison.common_inflow_ratio)} "
                     "common inflow ratios")
    lines.extend(notes)
    return lines
