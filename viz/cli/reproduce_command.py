"""``whirl reproduce``: the paper's results section recomputed (Figs. 4-14) and its statements checked against both
analyses, for the configurations whose unpublished data were calibrated differently; report.md, report.html (the
figures embedded), report.json and the figures."""

from __future__ import annotations

import sys
import time
from importlib import resources
from pathlib import Path

from sim.config import load_config, load_config_text
from sim.errors import WhirlflutterError
from viz.cli.console import EXIT_INTERRUPTED
from viz.cli.execution_options import add_execution_arguments, check_execution_arguments, executor, point_cache
from viz.cli.outputs import OutputFiles

CONFIGURATIONS = ("baseline", "elastic-calibration", "control-system")
"""The configurations ``--configurations`` may name (see ``configuration``)."""


def add_parser(commands) -> None:
    reproduce = commands.add_parser("reproduce", help="the paper's results recomputed, its statements checked")
    reproduce.add_argument("--out", default="whirl-reproduction", help="output directory")
    reproduce.add_argument("--configurations", default=",".join(CONFIGURATIONS),
                           help=f"comma-separated, from {', '.join(CONFIGURATIONS)}")
    reproduce.add_argument("--quick", action="store_true",
                           help="coarse grids and three values per study (a first look, minutes instead of ~20)")
    reproduce.add_argument("--force", action="store_true", help="overwrite existing files")
    add_execution_arguments(reproduce)
    reproduce.set_defaults(handler=run)


def configuration(name: str):
    """The configurations compared: the embedded baseline (its unpublished wing/pylon data calibrated once on the
    rigid-blade analysis), the same unknowns calibrated on the elastic-blade analysis (a second embedded
    configuration), and the baseline with the control-system (pitch-link) flexibility of the XV-15 at the pitch
    bearing instead of the yoke's torsion."""
    from sim.workflows.reproduction import Configuration

    if name == "baseline":
        loaded = load_config()
        return Configuration(name, "The embedded baseline xv15-two-blade (paper Table 1); the unpublished wing and "
                                   "pylon data calibrated once on the rigid-blade analysis (torsion 1.26, chord 1.18): "
                                   "every elastic-blade value is a prediction.", loaded.merged_toml)
    if name == "elastic-calibration":
        loaded = load_config(resources.files("sim") / "data" / "variants" / "elastic-calibration.toml")
        return Configuration(name, "The same two unknowns (pylon pitch inertia, wing loss factor) calibrated on the "
                                   "elastic-blade analysis instead (targets torsion 1.22, chord 1.38; "
                                   "sim/data/variants/elastic-calibration.toml gives the values and how close they "
                                   "come): every rigid-blade value is then the prediction.", loaded.merged_toml)
    if name == "control-system":
        loaded = load_config_text(
            '[elastic_blade]\ntorsion_restraint = "control_system_at_pitch_bearing"\n', "<control-system variant>")
        return Configuration(name, "The baseline with the blade torsion held by the control system at the pitch "
                                   "bearing (33,600 ft lb/rad, NASA/TP-2004-212262 x 1.5) instead of through the "
                                   "yoke from the root (elastic-blade analysis only; the rigid blade has no "
                                   "torsion).", loaded.merged_toml)
    raise WhirlflutterError(f"--configurations: unknown configuration {name!r}; choose from "
                            f"{', '.join(CONFIGURATIONS)}")


def run(arguments) -> int:
    from sim.workflows.paper_statements import evaluate_statements
    from sim.workflows.reproduction import ReproductionPlan, reproduce
    from sim.workflows.statement_reasons import statement_reasons
    from viz.reproduction_report import caveat_lines, report_files

    names = [n.strip() for n in arguments.configurations.split(",") if n.strip()]
    if not names or len(set(names)) != len(names):
        raise WhirlflutterError(f"--configurations {arguments.configurations!r}: give distinct names from "
                                f"{', '.join(CONFIGURATIONS)}")
    configurations = [configuration(name) for name in names]
    plan = ReproductionPlan.quick() if arguments.quick else ReproductionPlan.full()
    check_execution_arguments(arguments)
    out = Path(arguments.out)
    figure_names = [f"figures/{c.name}-fig{n}.png" for c in configurations
                    for n in ("4a", "4b", "5a", "5b", "6", "4-5-frequency", "11", "11-frequency", "12",
                              "12-frequency", *[s.figure for s in plan.studies])]
    targets = {name: out / name for name in ("report.md", "report.html", "report.json", *figure_names)}
    start = time.perf_counter()

    def say(text: str) -> None:
        sys.stderr.write(f"reproduce: {text} ({time.perf_counter() - start:.0f} s)\n")
        sys.stderr.flush()

    with OutputFiles(targets, force=arguments.force) as outputs, executor(arguments) as pool:
        try:
            results = reproduce(configurations, plan, executor=pool, cache=point_cache(arguments), progress=say)
        except KeyboardInterrupt:
            print("INTERRUPTED: no report written; every point computed so far is in the point cache, so "
                  "the same command resumes where it stopped")
            return EXIT_INTERRUPTED
        statements = [evaluate_statements(r) for r in results]
        wall = time.perf_counter() - start
        for name, content in report_files(results, statements, plan, wall_time=wall).items():
            if isinstance(content, bytes):
                outputs.stage_bytes(name, content)
            else:
                outputs.stage_text(name, content)
        written = outputs.commit()
    for configuration_results, evaluated in zip(results, statements):
        print(f"{configuration_results.configuration.name}:")
        print(f"  {'id':<20} {'verdict':<16} {'rigid':<28} {'elastic':<28} paper")
        for item in evaluated:
            print(f"  {item.identifier:<20} {item.verdict.value:<16} {item.rigid[:28]:<28} {item.elastic[:28]:<28} "
                  f"{item.paper}")
    for configuration_results, reasons in zip(results, statement_reasons(results, statements)):
        caveats = caveat_lines(configuration_results)
        if caveats:
            print(f"WARNING: {configuration_results.configuration.name}: {len(caveats)} caveats behind the values "
                  f"(listed in report.md), e.g. {caveats[0]}")
        if reasons:
            print(f"{configuration_results.configuration.name}: measured reasons in report.md for "
                  + ", ".join(f"{r.identifier} ({r.verdict.value})" for r in reasons))
    print(f"reproduction in {wall:.0f} s; written: {out / 'report.md'}, report.html, report.json and "
          f"{len(written) - 3} figures")
    return 0
