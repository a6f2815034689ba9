"""``whirl sweep``: Floquet stability versus inflow ratio (paper Figs. 4-5) and the critical inflow ratios."""

from __future__ import annotations

import time
from pathlib import Path

from sim.config import load_config
from sim.system.models import MODEL_NAMES, build_model
from sim.workflows.sweep import SweepResult, floquet_sweep, parse_inflow_range
from viz.cli.console import EXIT_INTERRUPTED, progress_printer, report_caveats
from viz.cli.execution_options import (
    add_execution_arguments,
    check_execution_arguments,
    executor,
    point_cache,
    wing_element_count,
)
from viz.cli.outputs import OutputFiles


def add_parser(commands) -> None:
    sweep = commands.add_parser("sweep", help="Floquet stability versus inflow ratio and critical inflow ratios")
    sweep.add_argument("--config", help="TOML file overriding the embedded baseline xv15-two-blade")
    sweep.add_argument("--model", default="rigid", choices=MODEL_NAMES)
    sweep.add_argument("--wing-elements", type=int, default=None, metavar="N",
                       help="the wing in N finite elements instead of condensed to its tip (paper III.B)")
    sweep.add_argument("--inflow", default="0.05:1.6:0.01", help="start:stop:step (stop included) or a,b,c")
    sweep.add_argument("--out", default="whirl-out", help="output directory")
    sweep.add_argument("--force", action="store_true", help="overwrite existing files")
    add_execution_arguments(sweep)
    sweep.set_defaults(handler=run)


def critical_table(result: SweepResult) -> list[str]:
    """The printed table of critical inflow ratios: every mode, its kind (flutter / divergence) and frequency."""
    width = max([30] + [len(result.curve(entry.label).name) + 2 for entry in result.critical])
    lines = [f"{'mode':<14}{'name':<{width}}{'critical V/(Omega R)':>22}  kind"]
    start = float(result.inflow_ratio[0])
    for entry in result.critical:
        curve = result.curve(entry.label)
        if not entry.unstable:
            value, kind = "stable", ""
        elif entry.unstable_from_start:
            value = f"below {start:.4g} (UNSTABLE at start)"
            kind = entry.describe() + ("" if entry.inflow_ratio is None else
                                       f"; unstable again from {entry.inflow_ratio:.4f}")
        else:
            value = f"{entry.inflow_ratio:.4f}" + ("" if entry.refined else " (grid)")
            kind = entry.describe()
        if entry.unstable and entry.dominant_group not in (None, entry.label, entry.label.rpartition("_")[0]):
            kind += f"; there mostly {entry.dominant_group}"
        lines.append(f"{entry.label:<14}{curve.name:<{width}}{value:>22}  {kind}")
    return lines


def run(arguments) -> int:
    from viz.figure_files import figure_png
    from viz.sweep_files import sweep_to_csv, sweep_to_json
    from viz.sweep_plots import plot_damping, plot_frequency

    loaded = load_config(arguments.config)
    ratios = parse_inflow_range(arguments.inflow, option="--inflow")
    model = build_model(loaded.parameters, arguments.model, wing_element_count=wing_element_count(arguments))
    check_execution_arguments(arguments)
    out = Path(arguments.out)
    with OutputFiles({"json": out / "sweep.json", "csv": out / "sweep.csv", "frequency": out / "frequency.png",
                      "damping": out / "damping.png"}, force=arguments.force) as outputs, executor(arguments) as pool:
        start = time.perf_counter()
        result = floquet_sweep(model, ratios, progress=progress_printer(f"{model.name} sweep", "lambda"),
                               executor=pool, cache=point_cache(arguments))
        elapsed = time.perf_counter() - start
        outputs.stage_text("json", sweep_to_json(result, loaded.merged_toml))
        outputs.stage_text("csv", sweep_to_csv(result))
        outputs.stage_bytes("frequency", figure_png(plot_frequency(result)))
        outputs.stage_bytes("damping", figure_png(plot_damping(result)))
        written = outputs.commit()
    print(f"{model.name}-blade sweep of {loaded.parameters.name}: {len(result.inflow_ratio)} inflow ratios "
          f"{result.inflow_ratio[0]:.3g}..{result.inflow_ratio[-1]:.3g} in {elapsed:.2f} s"
          + ("" if result.complete else " (INTERRUPTED: partial results, marked complete = false)"))
    for line in critical_table(result):
        print(line)
    report_caveats(result.caveats)
    print("written: " + ", ".join(str(p) for p in written))
    return 0 if result.complete else EXIT_INTERRUPTED
