"""``whirl crosscheck``: the loop Floquet -> nonlinear simulation -> identification at several inflow ratios."""

from __future__ import annotations

import csv
import io
import json
import time
from pathlib import Path

from sim.config import load_config
from sim.system.models import MODEL_NAMES, build_model
from sim.workflows.sweep import parse_inflow_range
from viz.cli.console import EXIT_INTERRUPTED, progress_printer
from viz.cli.outputs import OutputFiles

ROW_KEYS = ("model", "inflow_ratio", "label", "method", "floquet_damping_ratio", "identified_damping_ratio",
            "floquet_frequency_per_rev", "identified_frequency_per_rev", "floquet_real_part_per_rev",
            "identified_real_part_per_rev", "note")


def add_parser(commands) -> None:
    check = commands.add_parser("crosscheck", help="Floquet damping against identification of time simulations")
    check.add_argument("--config", help="TOML file overriding the embedded baseline xv15-two-blade")
    check.add_argument("--model", default="rigid", choices=MODEL_NAMES)
    check.add_argument("--inflow", default="0.4,0.6,0.8,0.9,1.0,1.1,1.15,1.2,1.25", help="list a,b,c or start:stop:step")
    check.add_argument("--revs", type=float, default=32.0, help="revolutions simulated per inflow ratio")
    check.add_argument("--out", default="whirl-out", help="output directory")
    check.add_argument("--force", action="store_true", help="overwrite existing files")
    check.set_defaults(handler=run)


def crosscheck_records(result) -> list[dict]:
    records = []
    for row in result.rows:
        record = {key: getattr(row, key) for key in ROW_KEYS}
        record["agrees"] = row.agrees if row.compared else None
        records.append(record)
    return records


def run(arguments) -> int:
    import numpy as np

    from sim.workflows.crosscheck import crosscheck
    from sim.workflows.sweep import floquet_sweep
    from viz.figure_files import figure_png
    from viz.identification_plots import plot_crosscheck

    loaded = load_config(arguments.config)
    ratios = parse_inflow_range(arguments.inflow, option="--inflow")
    model = build_model(loaded.parameters, arguments.model)
    out = Path(arguments.out)
    with OutputFiles({"json": out / "crosscheck.json", "csv": out / "crosscheck.csv",
                      "figure": out / "crosscheck.png"}, force=arguments.force) as outputs:
        start = time.perf_counter()
        result = crosscheck(model, ratios, revolutions=arguments.revs,
                            progress=progress_printer("crosscheck", "lambda"))
        if not result.rows:
            raise KeyboardInterrupt  # interrupted before the first inflow ratio was done: nothing to write
        done = sorted({row.inflow_ratio for row in result.rows})
        sweep = floquet_sweep(model, np.round(np.arange(max(0.05, done[0] - 0.1), done[-1] + 0.1001, 0.02), 10),
                              refine_critical=False) if result.complete else None
        elapsed = time.perf_counter() - start
        records = crosscheck_records(result)
        buffer = io.StringIO()
        writer = csv.DictWriter(buffer, fieldnames=list(ROW_KEYS) + ["agrees"], lineterminator="\n")
        writer.writeheader()
        writer.writerows(records)
        outputs.stage_text("json", json.dumps({"model": model.name, "complete": result.complete,
                                               "revolutions": result.revolutions,
                                               "steps_per_revolution": result.steps_per_revolution,
                                               "rows": records}, indent=1))
        outputs.stage_text("csv", buffer.getvalue())
        if sweep is not None:
            outputs.stage_bytes("figure", figure_png(plot_crosscheck(sweep, result.rows)))
        written = outputs.commit()
    print(f"{model.name}-blade cross-check at {len(done)} inflow ratios in {elapsed:.1f} s"
          + ("" if result.complete else " (INTERRUPTED: the rows of the inflow ratios done, complete = false; "
                                        "no figure)"))
    print(f"{'lambda':>7} {'mode':<6} {'method':<17} {'zeta Floquet':>13} {'zeta ident.':>12} {'f Floquet':>10} "
          f"{'f ident.':>9}  result")
    for row in result.rows:
        if row.identified_damping_ratio is None:
            print(f"{row.inflow_ratio:7.3f} {row.label:<6} {row.method:<17} {row.floquet_damping_ratio:13.5f} "
                  f"{'-':>12} {row.floquet_frequency_per_rev:10.4f} {'-':>9}  not identified: {row.note}")
            continue
        verdict = ("agrees" if row.agrees else "DIFFERS") if row.compared else "not compared (|zeta| >= 0.1)"
        print(f"{row.inflow_ratio:7.3f} {row.label:<6} {row.method:<17} {row.floquet_damping_ratio:13.5f} "
              f"{row.identified_damping_ratio:12.5f} {row.floquet_frequency_per_rev:10.4f} "
              f"{row.identified_frequency_per_rev:9.4f}  {verdict}")
    print("written: " + ", ".join(str(p) for p in written))
    return 0 if result.complete else EXIT_INTERRUPTED
