"""Parametric studies on disk: ``study.json`` and ``study.csv``.

study.json: {"parameter", "unit", "values": [...], "inflow_ratio": [...],
             "models": {MODEL: {"critical_inflow_ratio": {LABEL: [number or null per value]},
                                "kind": {LABEL: ["flutter" | "divergence" | null per value]},
                                "unstable_from_start": {LABEL: [bool per value]},
                                "frequency_per_rev": {LABEL: [number or null per value]},
                                "failed": [{"value", "reason"}]}},
             "complete": bool}
A null critical inflow ratio with ``unstable_from_start`` true: the mode is unstable at the first inflow ratio of
the range (its boundary lies below it); null with false: stable over the range.
study.csv: one row per (value, model, mode): value, model, label, critical_inflow_ratio, kind, unstable_from_start,
frequency_per_rev.
"""

from __future__ import annotations

import csv
import io
import json
import math

from sim.workflows.parametric import ParametricStudy


def _number(value: float):
    return None if not math.isfinite(float(value)) else float(value)


def study_to_json(study: ParametricStudy) -> str:
    models = {}
    for model in study.models:
        models[model.model] = {
            "critical_inflow_ratio": {c.label: [_number(v) for v in c.critical_inflow_ratio] for c in model.curves},
            "kind": {c.label: list(c.kind) for c in model.curves},
            "unstable_from_start": {c.label: [bool(v) for v in c.unstable_from_start] for c in model.curves},
            "frequency_per_rev": {c.label: [_number(v) for v in c.frequency_per_rev] for c in model.curves},
            "failed": [{"value": f.value, "reason": f.reason} for f in model.failed],
        }
    document = {"parameter": study.parameter, "unit": study.unit, "values": [float(v) for v in study.values],
                "inflow_ratio": [float(r) for r in study.inflow_ratio], "models": models,
                "complete": study.complete}
    return json.dumps(document, indent=1, allow_nan=False)


def study_to_csv(study: ParametricStudy) -> str:
    buffer = io.StringIO()
    writer = csv.writer(buffer, lineterminator="\n")
    writer.writerow(["value", "model", "label", "critical_inflow_ratio", "kind", "unstable_from_start",
                     "frequency_per_rev"])
    for i, value in enumerate(study.values):
        for model in study.models:
            for curve in model.curves:
                critical = curve.critical_inflow_ratio[i]
                frequency = curve.frequency_per_rev[i]
                writer.writerow([f"{value:.8g}", model.model, curve.label,
                                 "" if not math.isfinite(critical) else f"{critical:.6f}", curve.kind[i] or "",
                                 str(bool(curve.unstable_from_start[i])).lower(),
                                 "" if not math.isfinite(frequency) else f"{frequency:.6f}"])
    return buffer.getvalue()


def study_table(study: ParametricStudy) -> list[str]:
    """Printed table: per model, one column per mode; 'stable', the critical inflow ratio (D: divergence), or
    '<start' where unstable from the start of the range."""
    lines = []
    for model in study.models:
        lines.append(f"{model.model}-blade analysis")
        lines.append(f"{'value':>10} " + " ".join(f"{c.label:>9}" for c in model.curves))
        for i, value in enumerate(study.values):
            cells = []
            for curve in model.curves:
                critical = curve.critical_inflow_ratio[i]
                if curve.unstable_from_start[i]:
                    cells.append("<start")
                elif math.isfinite(critical):
                    cells.append(f"{critical:.4f}" + ("D" if curve.kind[i] == "divergence" else ""))
                else:
                    cells.append("stable")
            lines.append(f"{value:10.4g} " + " ".join(f"{c:>9}" for c in cells))
        for failure in model.failed:
            lines.append(f"  value {failure.value:g} failed: {failure.reason}")
    return lines
