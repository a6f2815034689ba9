"""``whirl study``: the critical inflow ratio of every mode while one parameter varies (paper Figs. 7-10, 13, 14)."""

from __future__ import annotations

import csv
import io
import json
import math
import time
from pathlib import Path

from sim.config import load_config
from sim.models import MODEL_NAMES
from sim.sweep import parse_inflow_range, parse_number_range
from viz.cli.console import EXIT_INTERRUPTED, progress_printer
from viz.cli.outputs import OutputFiles


def add_parser(commands) -> None:
    study = commands.add_parser("study", help="critical inflow ratios while one parameter varies (paper Figs. 7-14)")
    study.add_argument("--config", help="TOML file overriding the embedded baseline xv15-two-blade")
    study.add_argument("--model", default="rigid", choices=MODEL_NAMES)
    study.add_argument("--parameter", required=True, help="table.key, e.g. wing.torsion_stiffness_factor")
    study.add_argument("--values", required=True,
                       help="start:stop:step (stop included) or a,b,c: any finite numbers, in --unit for a "
                            "dimensional key (a negative first value: --values=-1,0,1)")
    study.add_argument("--unit", help="unit of the values of a dimensional key, e.g. ft for pylon.mast_height")
    study.add_argument("--inflow", default="0.6:1.7:0.05", help="inflow ratios of each sweep")
    study.add_argument("--out", default="whirl-out", help="output directory")
    study.add_argument("--force", action="store_true", help="overwrite existing files")
    study.set_defaults(handler=run)


def run(arguments) -> int:
    from sim.parametric import parameter_override, parametric_study
    from viz.figure_files import figure_png
    from viz.sweep_plots import plot_study

    loaded = load_config(arguments.config)
    values = parse_number_range(arguments.values, option="--values")
    ratios = parse_inflow_range(arguments.inflow, option="--inflow")
    parameter_override(arguments.parameter, float(values[0]), arguments.unit)  # a bad key or unit fails at once
    out = Path(arguments.out)
    with OutputFiles({"json": out / "study.json", "csv": out / "study.csv", "figure": out / "study.png"},
                     force=arguments.force) as outputs:
        start = time.perf_counter()
        study = parametric_study(loaded.merged_toml, arguments.parameter, values, ratios, model_name=arguments.model,
                                 unit=arguments.unit,
                                 progress=progress_printer("study", arguments.parameter, value_format=".4g"))
        elapsed = time.perf_counter() - start
        rows = [{"value": float(v), **{label: (None if math.isnan(study.critical_inflow_ratio[i, j]) else
                                               float(study.critical_inflow_ratio[i, j]))
                                       for j, label in enumerate(study.labels)}} for i, v in enumerate(study.values)]
        buffer = io.StringIO()
        writer = csv.DictWriter(buffer, fieldnames=["value", *study.labels], lineterminator="\n")
        writer.writeheader()
        writer.writerows(rows)
        outputs.stage_text("json", json.dumps({"parameter": study.parameter, "unit": study.unit,
                                               "model": study.model, "complete": study.complete,
                                               "critical_inflow_ratio": rows}, indent=1))
        outputs.stage_text("csv", buffer.getvalue())
        outputs.stage_bytes("figure", figure_png(plot_study(study)))
        written = outputs.commit()
    print(f"{arguments.model}-blade study of {study.parameter}: {len(study.values)} values in {elapsed:.1f} s"
          + ("" if study.complete else " (INTERRUPTED: the values done, complete = false)"))
    print(f"{'value':>10} " + " ".join(f"{label:>8}" for label in study.labels))
    for row in rows:
        print(f"{row['value']:10.4g} " + " ".join(f"{'stable' if row[l] is None else format(row[l], '.4f'):>8}"
                                                for l in study.labels))
    print("written: " + ", ".join(str(p) for p in written))
    return 0 if study.complete else EXIT_INTERRUPTED
