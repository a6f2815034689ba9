"""The reproduction report: the paper's figures redrawn from the computed results, and the table of its statements
with both analyses' values and a verdict (``sim.workflows.paper_statements``), for every configuration computed.

``report_files(results, statements, plan)`` returns every file of the report as bytes or text: ``report.md``,
``report.html`` (the figures embedded), ``report.json`` ({"statements": [{"id", "statement", "paper", "rigid",
"elastic", "verdict", "note", "configuration"}], "calibrations": [{"configuration", "description",
"reproduced": [ids], "not_reproduced": [ids], "critical_inflow_ratio": {...}}], "across_configurations": [{"id",
"paper", "configurations": {name: {"verdict", "rigid", "elastic"}}}], "reasons": [{"configuration", "id", "text",
"quantities": [{"model", "label", "measure", "reference", "factor_to_paper", "strongest": [{"input", "factor",
"reference", "perturbed", "change"}]}], "other_configurations": {name: verdict}}], "sensitivity": [{"configuration",
"input", "factor", "source", "changes": [{"model", "label", "measure", "reference", "perturbed", "change"}]}],
"caveats": [{"configuration", "sweep", "kind", "quantity", "inflow_ratio", "message"}]}) and
the figures as PNG (``figures/<configuration>-fig<N>.png``). In the JSON a boundary below the start of the range is
the string "unstable from the start", a stable mode's boundary null, a mode the sweep does not have "no such mode".

Every statement not reproduced (or whose number is missed) gets its measured reason (``sim.workflows.statement_reasons``), and every configuration the
table of its sensitivity to the assumed inputs: each judged quantity with each input changed by +20 % alone.
"""

from __future__ import annotations

import base64
import html
import json
import math

from sim.caveats import caveat_summary
from sim.workflows.input_sensitivity import InputSensitivity, MeasuredChange, measured_text
from sim.workflows.paper_statements import STATEMENTS, StatementResult, Verdict
from sim.workflows.statement_reasons import StatementReason, statement_reasons
from sim.workflows.reproduction import ConfigurationResults, ReproductionPlan
from viz.comparison_plots import plot_comparison_damping, plot_comparison_frequency
from viz.figure_files import figure_png
from viz.study_plots import plot_study
from viz.sweep_comparison import compare_sweeps
from viz.sweep_plots import plot_damping, plot_frequency

FIGURE_TITLES = {
    "4": "Frequency and damping versus inflow ratio, baseline, elastic-blade analysis",
    "5": "Frequency and damping versus inflow ratio, baseline, rigid-blade analysis",
    "6": "Wing chord mode damping, baseline, both analyses",
    "11": "nu_beta factor 1.5, elastic-blade analysis",
    "12": "nu_beta factor 1.5, rigid-blade analysis",
}


def _figures(results: ConfigurationResults, plan: ReproductionPlan) -> list[tuple[str, str, bytes]]:
    """(file name, caption, PNG) of every figure of one configuration, in the paper's order."""
    name = results.configuration.name
    rigid, elastic = results.baseline_sweep("rigid"), results.baseline_sweep("elastic")
    figures = [
        (f"{name}-fig4a.png", f"Fig. 4a {FIGURE_TITLES['4']} (frequency)",
         figure_png(plot_frequency(elastic, title="Fig. 4a: frequency, elastic-blade analysis"))),
        (f"{name}-fig4b.png", f"Fig. 4b {FIGURE_TITLES['4']} (damping)",
         figure_png(plot_damping(elastic, title="Fig. 4b: damping, elastic-blade analysis"))),
        (f"{name}-fig5a.png", f"Fig. 5a {FIGURE_TITLES['5']} (frequency)",
         figure_png(plot_frequency(rigid, title="Fig. 5a: frequency, rigid-blade analysis"))),
        (f"{name}-fig5b.png", f"Fig. 5b {FIGURE_TITLES['5']} (damping)",
         figure_png(plot_damping(rigid, title="Fig. 5b: damping, rigid-blade analysis"))),
    ]
    chord = compare_sweeps([rigid, elastic], ("c",), names=("rigid", "elastic"), allow_missing=True)
    figures.append((f"{name}-fig6.png", f"Fig. 6 {FIGURE_TITLES['6']}",
                    figure_png(plot_comparison_damping(chord, title="Fig. 6: wing chord mode damping"))))
    both = compare_sweeps([rigid, elastic], ("c", "b", "t", "zeta1", "beta1"), names=("rigid", "elastic"),
                          allow_missing=True)
    figures.append((f"{name}-fig4-5-frequency.png", "Figs. 4a and 5a overlaid (both analyses)",
                    figure_png(plot_comparison_frequency(both, title="Frequency, both analyses"))))
    for study, spec in zip(results.studies, plan.studies):
        figures.append((f"{name}-fig{spec.figure}.png", f"Fig. {spec.figure} Effect of {spec.title}",
                        figure_png(plot_study(study, title=f"Fig. {spec.figure}: effect of {spec.title}"))))
    flap_rigid, flap_elastic = results.flap_factor_sweep("rigid"), results.flap_factor_sweep("elastic")
    figures.append((f"{name}-fig11.png", f"Fig. 11 {FIGURE_TITLES['11']}",
                    figure_png(plot_damping(flap_elastic, title="Fig. 11b: damping, nu_beta 1.5, elastic"))))
    figures.append((f"{name}-fig11-frequency.png", "Fig. 11a (frequency)",
                    figure_png(plot_frequency(flap_elastic, title="Fig. 11a: frequency, nu_beta 1.5, elastic"))))
    figures.append((f"{name}-fig12.png", f"Fig. 12 {FIGURE_TITLES['12']}",
                    figure_png(plot_damping(flap_rigid, title="Fig. 12b: damping, nu_beta 1.5, rigid"))))
    figures.append((f"{name}-fig12-frequency.png", "Fig. 12a (frequency)",
                    figure_png(plot_frequency(flap_rigid, title="Fig. 12a: frequency, nu_beta 1.5, rigid"))))
    return figures


def _critical_summary(results: ConfigurationResults) -> dict:
    summary = {}
    for model in ("rigid", "elastic"):
        sweep = results.baseline_sweep(model)
        summary[model] = {c.label: c.inflow_ratio for c in sweep.critical if c.unstable}
    return summary


def verdicts_across_configurations(all_results, statements) -> list[dict]:
    """Per statement, its verdict and values in every configuration computed: [{"id", "statement", "paper",
    "configurations": {name: {"verdict", "rigid", "elastic"}}}]. Where the verdict changes from one configuration
    to another, the configurations measure what the statement depends on (the calibration of the unpublished data, the
    control-system restraint)."""
    rows: dict[str, dict] = {}
    for results, evaluated in zip(all_results, statements):
        for item in evaluated:
            row = rows.setdefault(item.identifier, {"id": item.identifier, "statement": item.statement,
                                                    "paper": item.paper, "configurations": {}})
            row["configurations"][results.configuration.name] = {"verdict": item.verdict.value, "rigid": item.rigid,
                                                                  "elastic": item.elastic}
    return list(rows.values())


def configuration_sweeps(results: ConfigurationResults) -> list[tuple[str, object]]:
    """(what it is, sweep) of every sweep a configuration's results hold: baseline, nu_beta factor, each study value
    and each sensitivity sweep, per model."""
    sweeps = [(f"{sweep.model}-blade baseline", sweep) for sweep in results.baseline]
    sweeps += [(f"{sweep.model}-blade nu_beta factor sweep", sweep) for sweep in results.flap_factor]
    for study in results.studies:
        for model_study in study.models:
            sweeps += [(f"{model_study.model}-blade study {study.parameter} = {value:g}", sweep)
                       for value, sweep in zip(study.values, model_study.sweeps) if sweep is not None]
    if results.sensitivity is not None:
        sensitivity = results.sensitivity
        for label, study in (("reference", sensitivity.reference), *[
                (f"{i.key} x{i.factor:g}", s) for i, s in zip(sensitivity.inputs, sensitivity.perturbed)]):
            sweeps += [(f"{m.model}-blade sensitivity {label}", m.sweeps[0]) for m in study.models
                       if m.sweeps and m.sweeps[0] is not None]
    return sweeps


def caveat_lines(results: ConfigurationResults) -> list[str]:
    """One line per sweep and kind of caveat (``sim.caveats.caveat_summary``): every shortfall behind the values."""
    return [f"{name}: {line}" for name, sweep in configuration_sweeps(results)
            for line in caveat_summary(sweep.caveats)]


def verdict_counts(all_results, statements) -> list[tuple[str, dict]]:
    """(configuration name, {verdict: number of statements}) per configuration, every verdict counted."""
    counts = []
    for results, evaluated in zip(all_results, statements):
        count = {verdict: 0 for verdict in Verdict}
        for item in evaluated:
            count[item.verdict] += 1
        counts.append((results.configuration.name, count))
    return counts


def report_files(all_results, statements, plan: ReproductionPlan, *, wall_time: float | None = None) -> dict:
    """{relative path: bytes or str} of the whole report (module docstring); ``statements[i]`` are those of
    ``all_results[i]``."""
    files: dict = {}
    markdown = ["# Reproduction of Singh & Chopra, elastic-blade whirl flutter of two-bladed proprotors", ""]
    markdown += ["Every value below is computed by `whirl reproduce` (nothing typed by hand): the baseline sweeps of "
                 f"Figs. 4-6 over inflow ratios {plan.baseline_inflow[0]:g}-{plan.baseline_inflow[-1]:g}, the "
                 f"studies of Figs. 7-10, 13, 14 over {plan.study_inflow[0]:g}-{plan.study_inflow[-1]:g} (the "
                 "paper's ranges are not in its text: the values studied are given with each statement), and the "
                 f"nu_beta factor {plan.flap_factor:g} sweeps of Figs. 11-12. Verdicts: within 5 % (the paper's numbers), "
                 "same trend (its claim holds, its number if any not within 5 %), not reproduced.", ""]
    if wall_time is not None:
        markdown += [f"Computed in {wall_time:.0f} s.", ""]
    calibrations = []
    html_sections = []
    reasons_json, sensitivity_json, caveats_json = [], [], []
    all_reasons = statement_reasons(all_results, statements)
    across = verdicts_across_configurations(all_results, statements)
    names = [results.configuration.name for results in all_results]
    if len(names) > 1:
        counts = verdict_counts(all_results, statements)
        markdown += ["## Verdict counts per configuration", "",
                     "| configuration | " + " | ".join(v.value for v in Verdict) + " |", "|---|" + "---|" * len(Verdict)]
        markdown += [f"| {name} | " + " | ".join(str(count[v]) for v in Verdict) + " |" for name, count in counts]
        markdown.append("")
        html_sections.append("<h2>Verdict counts per configuration</h2>" + _html_rows(
            ["configuration", *[v.value for v in Verdict]], [[name, *[count[v] for v in Verdict]]
                                                             for name, count in counts]))
        markdown += ["## Verdicts in every configuration", "",
                     "A verdict that changes between configurations depends on what they differ in.", "",
                     "| id | paper | " + " | ".join(names) + " |", "|---|---|" + "---|" * len(names)]
        for row in across:
            markdown.append(f"| {row['id']} | {row['paper']} | " + " | ".join(
                row["configurations"][name]["verdict"] if name in row["configurations"] else "-" for name in names)
                + " |")
        markdown.append("")
        html_sections.append("<h2>Verdicts in every configuration</h2>" + _html_rows(
            ["id", "paper", *names], [[row["id"], row["paper"], *[row["configurations"].get(name, {}).get(
                "verdict", "-") for name in names]] for row in across]))
    for results, evaluated, reasons in zip(all_results, statements, all_reasons):
        configuration = results.configuration
        markdown += [f"## {configuration.name}", "", configuration.description, ""]
        critical = _critical_summary(results)
        markdown += ["Baseline critical inflow ratios: " + "; ".join(
            f"{model}: " + ", ".join(f"{label} {_format(value)}" for label, value in values.items())
            for model, values in critical.items()), ""]
        markdown += ["| id | statement | paper | rigid | elastic | verdict | note |", "|---|---|---|---|---|---|---|"]
        for item in evaluated:
            markdown.append(f"| {item.identifier} | {item.statement} | {item.paper} | {item.rigid} | {item.elastic} | "
                            f"{item.verdict.value} | {item.note} |")
        markdown.append("")
        section = [f"<h2>{html.escape(configuration.name)}</h2>", f"<p>{html.escape(configuration.description)}</p>",
                   _html_table(evaluated)]
        if reasons:
            markdown += ["### Why not reproduced, or the paper's number missed (measured)", ""]
            markdown += [f"- **{reason.identifier}**: {reason.text()}" for reason in reasons]
            markdown.append("")
            section.append("<h3>Why not reproduced, or the paper's number missed (measured)</h3><ul>" + "".join(
                f"<li><b>{html.escape(r.identifier)}</b>: {html.escape(r.text())}</li>" for r in reasons) + "</ul>")
        reasons_json += [_reason_json(reason) for reason in reasons]
        if results.sensitivity is not None:
            header, rows = _sensitivity_rows(results.sensitivity)
            markdown += [f"### Sensitivity to the assumed inputs (each +20 % alone; inflow ratios "
                         f"{results.sensitivity.inflow_ratio[0]:g}-{results.sensitivity.inflow_ratio[-1]:g})", "",
                         "| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
            markdown += ["| " + " | ".join(row) + " |" for row in rows]
            markdown.append("")
            section.append("<h3>Sensitivity to the assumed inputs (each +20 % alone)</h3>" + _html_rows(header, rows))
            sensitivity_json += _sensitivity_json(configuration.name, results.sensitivity)
        caveats = caveat_lines(results)
        markdown += [f"### Caveats ({len(caveats)})", ""] + ([f"- {line}" for line in caveats] or [
            "No sweep of this configuration has a caveat (every iteration converged, every boundary refined)."]) + [""]
        section.append(f"<h3>Caveats ({len(caveats)})</h3><ul>" + "".join(
            f"<li>{html.escape(line)}</li>" for line in caveats) + "</ul>")
        caveats_json += [dict(caveat.to_json(), configuration=configuration.name, sweep=name)
                         for name, sweep in configuration_sweeps(results) for caveat in sweep.caveats]
        figures = _figures(results, plan)
        for file_name, caption, png in figures:
            files[f"figures/{file_name}"] = png
            markdown += [f"![{caption}](figures/{file_name})", ""]
            encoded = base64.b64encode(png).decode("ascii")
            section.append(f"<figure><img src=\"data:image/png;base64,{encoded}\" alt=\"{html.escape(caption)}\">"
                           f"<figcaption>{html.escape(caption)}</figcaption></figure>")
        html_sections.append("\n".join(section))
        calibrations.append({
            "configuration": configuration.name,
            "description": configuration.description,
            "reproduced": [s.identifier for s in evaluated if s.verdict is Verdict.WITHIN_5_PERCENT],
            "same_trend": [s.identifier for s in evaluated if s.verdict is Verdict.SAME_TREND],
            "not_reproduced": [s.identifier for s in evaluated if s.verdict is Verdict.NOT_REPRODUCED],
            "not_computed": [s.identifier for s in evaluated if s.verdict is Verdict.NOT_COMPUTED],
            "critical_inflow_ratio": critical,
        })
    files["report.md"] = "\n".join(markdown) + "\n"
    files["report.html"] = ("<!DOCTYPE html><html><head><meta charset=\"utf-8\"><title>whirlflutter reproduction"
                            "</title><style>body{font-family:sans-serif;max-width:1200px;margin:auto}"
                            "table{border-collapse:collapse}td,th{border:1px solid #999;padding:3px;font-size:13px}"
                            "img{max-width:900px}</style></head><body><h1>Reproduction of Singh &amp; Chopra</h1>"
                            + "\n".join(html_sections) + "</body></html>\n")
    document = {
        "statements": [dict(_statement_json(item), configuration=results.configuration.name)
                       for results, evaluated in zip(all_results, statements) for item in evaluated],
        "calibrations": calibrations,
        "across_configurations": across,
        "reasons": reasons_json,
        "sensitivity": sensitivity_json,
        "caveats": caveats_json,
        "wall_time_seconds": wall_time,
    }
    files["report.json"] = json.dumps(document, indent=1, allow_nan=False)
    return files


def _judged_quantities():
    """Every quantity a statement is judged on, once, in the order of the statements."""
    found = []
    for statement in STATEMENTS:
        for quantity in statement.quantities:
            plain = (quantity.model, quantity.label, quantity.measure)
            if plain not in [(q.model, q.label, q.measure) for q in found]:
                found.append(quantity)
    return found


def _sensitivity_rows(sensitivity: InputSensitivity) -> tuple[list[str], list[list[str]]]:
    """One row per judged quantity: its value without change, then its value with each input changed (``-``: the
    input does not enter that model)."""
    header = ["quantity", "reference", *[f"{i.key} x{i.factor:g}" for i in sensitivity.inputs]]
    rows = []
    for quantity in _judged_quantities():
        changes = {c.input_key: c for c in sensitivity.changes(quantity)}
        if not changes:
            continue
        reference = next(iter(changes.values())).reference
        row = [quantity.describe(), measured_text(reference, quantity.measure)]
        for assumed in sensitivity.inputs:
            change = changes.get(assumed.key)
            row.append("-" if change is None else measured_text(change.perturbed, quantity.measure) + (
                "" if change.change is None else f" ({change.change:+.4f})"))
        rows.append(row)
    return header, rows


def _json_number(value):
    if value is None:
        return None
    if math.isnan(value):
        return "no such mode"
    return "unstable from the start" if value == -math.inf else value


def _change_json(change: MeasuredChange) -> dict:
    return {"input": change.input_key, "factor": change.factor, "reference": _json_number(change.reference),
            "perturbed": _json_number(change.perturbed), "change": change.change}


def _reason_json(reason: StatementReason) -> dict:
    return {"configuration": reason.configuration, "id": reason.identifier, "text": reason.text(),
            "quantities": [{"model": q.quantity.model, "label": q.quantity.label, "measure": q.quantity.measure.value,
                            "reference": _json_number(q.reference), "factor_to_paper": q.factor_to_paper,
                            "strongest": [_change_json(c) for c in q.strongest]} for q in reason.quantities],
            "other_configurations": {name: verdict.value for name, verdict in reason.other_configurations}}


def _sensitivity_json(configuration: str, sensitivity: InputSensitivity) -> list[dict]:
    entries = []
    for assumed in sensitivity.inputs:
        changes = []
        for quantity in _judged_quantities():
            for change in sensitivity.changes(quantity):
                if change.input_key == assumed.key:
                    changes.append({"model": quantity.model, "label": quantity.label,
                                    "measure": quantity.measure.value, "reference": _json_number(change.reference),
                                    "perturbed": _json_number(change.perturbed), "change": change.change})
        entries.append({"configuration": configuration, "input": assumed.key, "factor": assumed.factor,
                        "source": assumed.source, "changes": changes})
    return entries


def _format(value) -> str:
    return "unstable from the start" if value is None else f"{value:.4f}"


def _statement_json(item: StatementResult) -> dict:
    return {"id": item.identifier, "statement": item.statement, "paper": item.paper, "rigid": item.rigid,
            "elastic": item.elastic, "verdict": item.verdict.value, "note": item.note}


def _html_table(evaluated) -> str:
    return _html_rows(["id", "statement", "paper", "rigid", "elastic", "verdict", "note"],
                      [[item.identifier, item.statement, item.paper, item.rigid, item.elastic, item.verdict.value,
                        item.note] for item in evaluated])


def _html_rows(header, rows) -> str:
    lines = ["<table><tr>" + "".join(f"<th>{html.escape(str(h))}</th>" for h in header) + "</tr>"]
    for cells in rows:
        lines.append("<tr>" + "".join(f"<td>{html.escape(str(c))}</td>" for c in cells) + "</tr>")
    lines.append("</table>")
    return "\n".join(lines)
