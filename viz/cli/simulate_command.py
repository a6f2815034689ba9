"""``whirl simulate``: a what-if nonlinear time simulation from the windmill trim, written as simulation.npz and, on
request, Rerun (.rrd) and MCAP recordings."""

from __future__ import annotations

import time
import tomllib
from pathlib import Path

from sim.config import load_config
from sim.errors import WhirlflutterError
from sim.models import MODEL_NAMES, build_model
from viz.cli.console import EXIT_INTERRUPTED, report_caveats, step_progress_printer
from viz.cli.outputs import OutputFiles


def add_parser(commands) -> None:
    simulate = commands.add_parser("simulate", help="nonlinear time simulation from the windmill trim")
    simulate.add_argument("--config", help="TOML file overriding the embedded baseline xv15-two-blade")
    simulate.add_argument("--model", default="rigid", choices=MODEL_NAMES)
    simulate.add_argument("--inflow", type=float, help="inflow ratio V/(Omega R) (the start of a ramp otherwise)")
    simulate.add_argument("--perturb", default="mode:c",
                          help="mode:LABEL[:AMP] | impulse:DOF:IMPULSE:DURATION | chirp:DOF:AMP:F0:F1 | ramp:START:STOP")
    simulate.add_argument("--revs", type=float, default=20.0, help="revolutions to simulate")
    simulate.add_argument("--steps-per-rev", type=int, default=64)
    simulate.add_argument("--translation-limit", type=float, default=1.0, help="amplitude limit [m]")
    simulate.add_argument("--rotation-limit", type=float, default=0.5, help="amplitude limit [rad]")
    simulate.add_argument("--deflection-scale", type=float, default=20.0, help="scale of deflections in the 3-D scene")
    simulate.add_argument("--out", default="whirl-out", help="output directory")
    simulate.add_argument("--rrd", action="store_true", help="write simulation.rrd (Rerun)")
    simulate.add_argument("--mcap", action="store_true", help="write simulation.mcap (Foxglove)")
    simulate.add_argument("--force", action="store_true", help="overwrite existing files")
    simulate.add_argument("--change", action="append", default=[], metavar="REV:table.key=value",
                          help="what-if parameter change at a revolution, e.g. 10:wing.torsion_stiffness_factor=0.8")
    simulate.set_defaults(handler=run)


def parse_perturbation(text: str):
    """``--perturb`` text -> the perturbation of ``sim.simulation``."""
    from sim.simulation import InflowRamp, ModePerturbation, TipChirp, TipImpulse

    kind, _, rest = text.partition(":")
    fields = rest.split(":") if rest else []
    try:
        if kind == "mode" and len(fields) in (1, 2):
            return ModePerturbation(fields[0], float(fields[1]) if len(fields) == 2 else 0.01)
        if kind == "impulse" and len(fields) == 3:
            return TipImpulse(fields[0], float(fields[1]), float(fields[2]))
        if kind == "chirp" and len(fields) == 4:
            return TipChirp(fields[0], float(fields[1]), float(fields[2]), float(fields[3]))
        if kind == "ramp" and len(fields) == 2:
            return InflowRamp(float(fields[0]), float(fields[1]))
    except ValueError:
        pass
    raise WhirlflutterError(
        f"--perturb {text!r}: use mode:LABEL[:AMPLITUDE], impulse:DOF:IMPULSE:DURATION (N s or N m s, s), "
        "chirp:DOF:AMPLITUDE:START_PER_REV:END_PER_REV or ramp:START:STOP (inflow ratios)"
    )


def parse_change(text: str):
    """``REV:table.key=value`` -> ParameterChange (value parsed as TOML: 0.8, "12 ft", true)."""
    from sim.simulation import ParameterChange

    when, _, assignment = text.partition(":")
    key, _, value = assignment.partition("=")
    table, _, name = key.strip().partition(".")
    try:
        revolutions = float(when)
        parsed = tomllib.loads(f"value = {value.strip()}")["value"]
    except (ValueError, tomllib.TOMLDecodeError):
        revolutions, parsed = None, None
    if revolutions is None or not revolutions >= 0 or not table or not name:
        raise WhirlflutterError(
            f"--change {text!r}: use REV:table.key=value, e.g. 10:wing.torsion_stiffness_factor=0.8 or "
            '5:pylon.mass="60 slug" (a TOML value, units in quotes)'
        )
    return ParameterChange(revolutions, {table: {name: parsed}},
                           f"what-if at revolution {revolutions:g}: {key.strip()} = {value.strip()}")


def run(arguments) -> int:
    import numpy as np

    from sim.simulation import InflowRamp, SimulationSettings, changed_parameters, simulate

    loaded = load_config(arguments.config)
    perturbation = parse_perturbation(arguments.perturb)
    if arguments.inflow is None and not isinstance(perturbation, InflowRamp):
        raise WhirlflutterError("--inflow is required unless --perturb is a ramp")
    if arguments.deflection_scale <= 0:
        raise WhirlflutterError(f"--deflection-scale {arguments.deflection_scale:g}: must be positive")
    settings = SimulationSettings(revolutions=arguments.revs, steps_per_revolution=arguments.steps_per_rev,
                                  translation_limit=arguments.translation_limit, rotation_limit=arguments.rotation_limit)
    changes = tuple(parse_change(text) for text in arguments.change)
    for change in changes:  # a bad key or a change outside the run fails before anything is computed or written
        changed_parameters(loaded.merged_toml, change.overrides)
        if change.time_revolutions >= arguments.revs:
            raise WhirlflutterError(f"--change {change.description}: revolution {change.time_revolutions:g} is not "
                                    f"inside the run of --revs {arguments.revs:g}; it would never be applied")
    model = build_model(loaded.parameters, arguments.model)
    out = Path(arguments.out)
    targets = {"npz": out / "simulation.npz"}
    if arguments.rrd:
        targets["rrd"] = out / "simulation.rrd"
    if arguments.mcap:
        targets["mcap"] = out / "simulation.mcap"
    with OutputFiles(targets, force=arguments.force) as outputs:
        critical = None
        if isinstance(perturbation, InflowRamp):
            from sim.sweep import floquet_sweep

            sweep = floquet_sweep(model, np.linspace(perturbation.start, perturbation.stop, 9))
            critical = {c.label: c.inflow_ratio for c in sweep.critical if c.inflow_ratio is not None}
        start = time.perf_counter()
        result = simulate(model, arguments.inflow if arguments.inflow is not None else perturbation.start, perturbation,
                          settings, changes=changes, config_toml=loaded.merged_toml,
                          progress=step_progress_printer("simulate"), critical_inflow_ratios=critical)
        elapsed = time.perf_counter() - start
        _stage_recordings(outputs, result, arguments)
        written = outputs.commit()
    revolutions = result.revolution[-1]
    print(f"{model.name}-blade simulation: {revolutions:.2f} revolutions in {elapsed:.2f} s "
          f"({revolutions / elapsed:.1f} rev/s), {result.counters.steps} steps; stopped: {result.stop_message}")
    for event in result.events:
        print(f"  t = {event.time:8.4f} s  {event.kind.value:<22} {event.text}")
    report_caveats(result.trim.caveats)
    if not result.complete:
        print("INTERRUPTED: the files hold the run up to the interruption, marked complete = false")
    print("written: " + ", ".join(str(p) for p in written))
    return 0 if result.complete else EXIT_INTERRUPTED


def _stage_recordings(outputs: OutputFiles, result, arguments) -> None:
    from viz.simulation_files import write_simulation_npz

    outputs.stage_with("npz", lambda path: write_simulation_npz(result, path, force=True))
    if "rrd" not in outputs.targets and "mcap" not in outputs.targets:
        return
    from viz.mcap_recording import write_mcap
    from viz.rerun_recording import write_rrd
    from viz.simulation_recording import recording_data

    metadata = (("model", result.model_name), ("inflow_ratio", f"{result.inflow_ratio[0]:.6g}"),
                ("perturbation", arguments.perturb), ("stop_reason", result.stop_reason.value),
                ("complete", "true" if result.complete else "false"),
                ("changes", "; ".join(arguments.change)), ("solver", result.solver), ("whirlflutter", "0.1.0"))
    data = recording_data(result, deflection_scale=arguments.deflection_scale, metadata=metadata)
    if "rrd" in outputs.targets:
        outputs.stage_with("rrd", lambda path: write_rrd(data, path, force=True))
    if "mcap" in outputs.targets:
        outputs.stage_with("mcap", lambda path: write_mcap(data, path, force=True))
