"""``whirl compare``: two or more sweeps overlaid (paper Fig. 6), computed for several models of one configuration or
read from existing sweep.json files."""

from __future__ import annotations

import time
from pathlib import Path

from sim.config import load_config
from sim.errors import WhirlflutterError
from sim.system.models import MODEL_NAMES, build_model
from sim.workflows.sweep import floquet_sweep, parse_inflow_range
from viz.cli.console import EXIT_INTERRUPTED, note, progress_printer, report_caveats
from viz.cli.execution_options import add_execution_arguments, check_execution_arguments, executor, point_cache
from viz.cli.outputs import OutputFiles

ELASTIC_NOTE = (
    "the elastic-blade model is not validated against the paper: its baseline critical inflow ratios differ from the "
    "paper's (README, Status)"
)


def add_parser(commands) -> None:
    compare = commands.add_parser("compare", help="damping and frequency of several sweeps overlaid (paper Fig. 6)")
    compare.add_argument("--config", help="TOML file overriding the baseline (the same for every model)")
    compare.add_argument("--models", help="comma-separated models to sweep (default rigid,elastic)")
    compare.add_argument("--inflow", help="inflow ratios of every sweep, start:stop:step or a,b,c (default 0.05:1.6:0.01)")
    compare.add_argument("--sweeps", nargs="+", metavar="SWEEP_JSON", help="compare existing sweep.json files instead")
    compare.add_argument("--labels", help="comma-separated mode labels (default c,b,t,zeta1)")
    compare.add_argument("--out", default="whirl-out", help="output directory")
    compare.add_argument("--force", action="store_true", help="overwrite existing files")
    add_execution_arguments(compare)
    compare.set_defaults(handler=run)


def parse_models(text: str | None) -> list[str]:
    models = [m.strip() for m in (text or "rigid,elastic").split(",")]
    unknown = [m for m in models if m not in MODEL_NAMES]
    if unknown or not models:
        raise WhirlflutterError(f"--models: unknown model {', '.join(repr(m) for m in unknown)}; "
                                f"choose from: {', '.join(MODEL_NAMES)}")
    if len(set(models)) != len(models):
        raise WhirlflutterError(f"--models {text!r}: a model is given more than once")
    return models


def run(arguments) -> int:
    from viz.comparison_plots import plot_comparison_damping, plot_comparison_frequency
    from viz.figure_files import figure_png
    from viz.sweep_comparison import (DEFAULT_LABELS, available_labels, check_labels, compare_sweeps,
                                      comparison_table, comparison_to_json, parse_labels, read_sweep_file)
    from viz.sweep_files import sweep_to_json

    labels = parse_labels(arguments.labels) if arguments.labels is not None else DEFAULT_LABELS
    out = Path(arguments.out)
    targets = {"damping": out / "compare-damping.png", "frequency": out / "compare-frequency.png",
               "json": out / "compare.json"}
    start = time.perf_counter()
    if arguments.sweeps:
        given = [name for name in ("models", "inflow", "config") if getattr(arguments, name) is not None]
        if given:
            raise WhirlflutterError(f"--sweeps reads existing sweeps: do not give {', '.join('--' + g for g in given)}")
        outputs = OutputFiles(targets, force=arguments.force)
        with outputs:
            sweeps = [read_sweep_file(path) for path in arguments.sweeps]
            if any(s.model == "elastic" for s in sweeps):
                note(ELASTIC_NOTE)
            comparison = compare_sweeps(sweeps, labels, sources=[str(p) for p in arguments.sweeps])
            written = _stage_comparison(outputs, comparison, figure_png, plot_comparison_damping,
                                        plot_comparison_frequency, comparison_to_json)
    else:
        models = parse_models(arguments.models)
        loaded = load_config(arguments.config)
        ratios = parse_inflow_range(arguments.inflow or "0.05:1.6:0.01", option="--inflow")
        built = {name: build_model(loaded.parameters, name) for name in models}
        for name, model in built.items():  # an unknown label fails before anything is computed
            check_labels(labels, available_labels(model), f"the {name}-blade model")
        targets.update({f"sweep:{name}": out / name / "sweep.json" for name in models})
        if "elastic" in models:
            note(ELASTIC_NOTE)
        check_execution_arguments(arguments)
        with OutputFiles(targets, force=arguments.force) as outputs, executor(arguments) as pool:
            sweeps, interrupted = [], False
            for name in models:
                begin = time.perf_counter()
                try:
                    result = floquet_sweep(built[name], ratios, progress=progress_printer(f"{name} sweep", "lambda"),
                                           executor=pool, cache=point_cache(arguments))
                except KeyboardInterrupt:  # not one point computed
                    interrupted = True
                    break
                print(f"{name}-blade sweep: {len(result.inflow_ratio)} inflow ratios in "
                      f"{time.perf_counter() - begin:.1f} s" + ("" if result.complete else " (INTERRUPTED)"))
                report_caveats(result.caveats)
                sweeps.append(result)
                outputs.stage_text(f"sweep:{name}", sweep_to_json(result, loaded.merged_toml))
                if not result.complete:
                    interrupted = True
                    break
            if interrupted:
                written = outputs.commit()
                print("INTERRUPTED: compare outputs not written"
                      + (f"; computed sweeps (complete = false where cut): {', '.join(map(str, written))}"
                         if written else ""))
                return EXIT_INTERRUPTED
            comparison = compare_sweeps(sweeps, labels, names=models,
                                        sources=[str(out / name / "sweep.json") for name in models],
                                        allow_missing=True)
            written = _stage_comparison(outputs, comparison, figure_png, plot_comparison_damping,
                                        plot_comparison_frequency, comparison_to_json)
    elapsed = time.perf_counter() - start
    print(f"comparison of {', '.join(comparison.names)} (reference {comparison.reference}) in {elapsed:.1f} s")
    for line in comparison_table(comparison):
        print(line)
    print("written: " + ", ".join(str(path) for path in written))
    return 0


def _stage_comparison(outputs, comparison, figure_png, plot_damping, plot_frequency, to_json):
    outputs.stage_bytes("damping", figure_png(plot_damping(comparison)))
    outputs.stage_bytes("frequency", figure_png(plot_frequency(comparison)))
    outputs.stage_text("json", to_json(comparison))
    return outputs.commit()
