"""``whirl study``: the critical inflow ratio of every mode while one parameter varies, for one or both analyses
(paper Figs. 7-10, 13, 14)."""

from __future__ import annotations

import time
from pathlib import Path

from sim.config import load_config
from sim.workflows.sweep import parse_inflow_range, parse_number_range
from viz.cli.compare_command import parse_models
from viz.cli.console import EXIT_INTERRUPTED, progress_printer, warn
from viz.cli.execution_options import add_execution_arguments, check_execution_arguments, executor, point_cache
from viz.cli.outputs import OutputFiles


def add_parser(commands) -> None:
    study = commands.add_parser("study", help="critical inflow ratios while one parameter varies (paper Figs. 7-14)")
    study.add_argument("--config", help="TOML file overriding the embedded baseline xv15-two-blade")
    study.add_argument("--models", default=None,
                       help="comma-separated analyses, overlaid in one study (default rigid; e.g. rigid,elastic)")
    study.add_argument("--model", default=None, help="one analysis (the same as --models MODEL)")
    study.add_argument("--parameter", required=True, help="table.key, e.g. wing.torsion_stiffness_factor")
    study.add_argument("--values", required=True,
                       help="start:stop:step (stop included) or a,b,c: any finite numbers, in --unit for a "
                            "dimensional key (a negative first value: --values=-1,0,1)")
    study.add_argument("--unit", help="unit of the values of a dimensional key, e.g. ft for pylon.mast_height")
    study.add_argument("--inflow", default="0.6:1.7:0.05", help="inflow ratios of each sweep")
    study.add_argument("--out", default="whirl-out", help="output directory")
    study.add_argument("--force", action="store_true", help="overwrite existing files")
    add_execution_arguments(study)
    study.set_defaults(handler=run)


def study_models(arguments) -> list[str]:
    from sim.errors import WhirlflutterError

    if arguments.model is not None and arguments.models is not None:
        raise WhirlflutterError("--model and --models: give one of them")
    return parse_models(arguments.models or arguments.model or "rigid")


def run(arguments) -> int:
    from sim.workflows.parametric import parameter_override, parametric_study
    from viz.figure_files import figure_png
    from viz.study_files import study_table, study_to_csv, study_to_json
    from viz.study_plots import plot_study

    loaded = load_config(arguments.config)
    models = study_models(arguments)
    values = parse_number_range(arguments.values, option="--values")
    ratios = parse_inflow_range(arguments.inflow, option="--inflow")
    parameter_override(arguments.parameter, float(values[0]), arguments.unit)  # a bad key or unit fails at once
    check_execution_arguments(arguments)
    out = Path(arguments.out)
    with OutputFiles({"json": out / "study.json", "csv": out / "study.csv", "figure": out / "study.png"},
                     force=arguments.force) as outputs, executor(arguments) as pool:
        start = time.perf_counter()
        study = parametric_study(loaded.merged_toml, arguments.parameter, values, ratios, model_names=models,
                                 unit=arguments.unit, executor=pool, cache=point_cache(arguments),
                                 progress=progress_printer("study", arguments.parameter, value_format=".4g"))
        elapsed = time.perf_counter() - start
        outputs.stage_text("json", study_to_json(study))
        outputs.stage_text("csv", study_to_csv(study))
        outputs.stage_bytes("figure", figure_png(plot_study(study)))
        written = outputs.commit()
    print(f"study of {study.parameter} ({', '.join(models)}-blade): {len(study.values)} values in {elapsed:.1f} s"
          + ("" if study.complete else " (INTERRUPTED: the values done, complete = false)"))
    for line in study_table(study):
        print(line)
    for model in study.models:
        for failure in model.failed:
            warn(f"{model.model}-blade sweep at {study.parameter} = {failure.value:g} failed: {failure.reason}")
        caveats = [c for sweep in model.sweeps if sweep is not None for c in sweep.caveats
                   if c.quantity == "mode tracking"]
        if caveats:
            warn(f"{model.model}-blade: mode tracking uncertain at {len(caveats)} point(s), e.g. "
                 f"{caveats[0].message}")
    print("written: " + ", ".join(str(p) for p in written))
    return 0 if study.complete else EXIT_INTERRUPTED
