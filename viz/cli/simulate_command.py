"""``whirl simulate``: a what-if nonlinear time simulation from the windmill trim, written as simulation.npz and, on
request, Rerun (.rrd) and MCAP recordings (with a Foxglove layout for the MCAP topics).

The recordings are streamed while the simulation marches (``sim.workflows.simulation_blocks``): each block of samples goes
into the staged temporary files at once, so memory does not grow with the run and an interrupted run leaves valid
recordings of what it computed. They carry the Floquet prediction along the run (a sweep over a ramp's range, or
one analysis at a constant inflow ratio) and the damping identified from the response as it runs
(``sim.workflows.response_monitor``).
"""

from __future__ import annotations

import time
import tomllib
from pathlib import Path

from sim.config import load_config
from sim.errors import WhirlflutterError, deferred_interruptions
from sim.system.models import MODEL_NAMES, build_model
from viz.cli.console import EXIT_INTERRUPTED, report_caveats, step_progress_printer
from viz.cli.execution_options import wing_element_count
from viz.cli.outputs import OutputFiles

RAMP_SWEEP_POINTS = 13
"""Floquet analyses along a ramp's range for the prediction (critical values refined by root finding)."""
WHIRLFLUTTER_VERSION = "0.1.0"


def add_parser(commands) -> None:
    simulate = commands.add_parser("simulate", help="nonlinear time simulation from the windmill trim")
    simulate.add_argument("--config", help="TOML file overriding the embedded baseline xv15-two-blade")
    simulate.add_argument("--model", default="rigid", choices=MODEL_NAMES)
    simulate.add_argument("--wing-elements", type=int, default=None, metavar="N",
                       help="the wing in N finite elements instead of condensed to its tip (paper III.B)")
    simulate.add_argument("--inflow", type=float, help="inflow ratio V/(Omega R) (the start of a ramp otherwise)")
    simulate.add_argument("--perturb", default="mode:c",
                          help="mode:LABEL[:AMP] | impulse:DOF:IMPULSE:DURATION | chirp:DOF:AMP:F0:F1 | "
                               "ramp:START:STOP[:RAMP_REVS] (then held at STOP)")
    simulate.add_argument("--revs", type=float, default=20.0, help="revolutions to simulate")
    simulate.add_argument("--steps-per-rev", type=int, default=64)
    simulate.add_argument("--python-march", action="store_true",
                          help="march with the Python generalised-alpha stepper (backtracking line search, for strongly "
                               "nonlinear steps) instead of compiled chunks of steps")
    simulate.add_argument("--translation-limit", type=float, default=1.0, help="amplitude limit [m]")
    simulate.add_argument("--rotation-limit", type=float, default=0.5, help="amplitude limit [rad]")
    simulate.add_argument("--deflection-scale", type=float, default=20.0,
                          help="display factor of the wing and pylon deflections in the 3-D scene")
    simulate.add_argument("--blade-deflection-scale", type=float, default=1.0,
                          help="display factor of the blade and teeter deflections in the 3-D scene")
    simulate.add_argument("--out", default="whirl-out", help="output directory")
    simulate.add_argument("--rrd", action="store_true", help="write simulation.rrd (Rerun)")
    simulate.add_argument("--mcap", action="store_true",
                          help="write simulation.mcap (Foxglove) and simulation.foxglove-layout.json")
    simulate.add_argument("--force", action="store_true", help="overwrite existing files")
    simulate.add_argument("--change", action="append", default=[], metavar="REV:table.key=value",
                          help="what-if parameter change at a revolution, e.g. 10:wing.torsion_stiffness_factor=0.8")
    simulate.set_defaults(handler=run)


def parse_perturbation(text: str):
    """``--perturb`` text -> the perturbation of ``sim.workflows.simulation``."""
    from sim.workflows.simulation import InflowRamp, ModePerturbation, TipChirp, TipImpulse

    kind, _, rest = text.partition(":")
    fields = rest.split(":") if rest else []
    try:
        if kind == "mode" and len(fields) in (1, 2):
            return ModePerturbation(fields[0], float(fields[1]) if len(fields) == 2 else 0.01)
        if kind == "impulse" and len(fields) == 3:
            return TipImpulse(fields[0], float(fields[1]), float(fields[2]))
        if kind == "chirp" and len(fields) == 4:
            return TipChirp(fields[0], float(fields[1]), float(fields[2]), float(fields[3]))
        if kind == "ramp" and len(fields) in (2, 3):
            return InflowRamp(float(fields[0]), float(fields[1]), float(fields[2]) if len(fields) == 3 else None)
    except ValueError:
        pass
    raise WhirlflutterError(
        f"--perturb {text!r}: use mode:LABEL[:AMPLITUDE], impulse:DOF:IMPULSE:DURATION (N s or N m s, s), "
        "chirp:DOF:AMPLITUDE:START_PER_REV:END_PER_REV or ramp:START:STOP[:RAMP_REVOLUTIONS] (inflow ratios; "
        "held at STOP after RAMP_REVOLUTIONS)"
    )


def parse_change(text: str):
    """``REV:table.key=value`` -> ParameterChange (value parsed as TOML: 0.8, "12 ft", true)."""
    from sim.workflows.simulation import ParameterChange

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

    from sim.workflows.simulation import InflowRamp, ModePerturbation, SimulationSettings, changed_parameters, simulate

    loaded = load_config(arguments.config)
    perturbation = parse_perturbation(arguments.perturb)
    if arguments.inflow is None and not isinstance(perturbation, InflowRamp):
        raise WhirlflutterError("--inflow is required unless --perturb is a ramp")
    for option, value in (("--deflection-scale", arguments.deflection_scale),
                          ("--blade-deflection-scale", arguments.blade_deflection_scale)):
        if not value > 0:
            raise WhirlflutterError(f"{option} {value:g}: must be positive (1 = true scale)")
    settings = SimulationSettings(revolutions=arguments.revs, steps_per_revolution=arguments.steps_per_rev,
                                  translation_limit=arguments.translation_limit, rotation_limit=arguments.rotation_limit,
                                  compiled_march=not arguments.python_march)
    changes = tuple(parse_change(text) for text in arguments.change)
    for change in changes:  # a bad key or a change outside the run fails before anything is computed or written
        changed_parameters(loaded.merged_toml, change.overrides)
        if change.time_revolutions >= arguments.revs:
            raise WhirlflutterError(f"--change {change.description}: revolution {change.time_revolutions:g} is not "
                                    f"inside the run of --revs {arguments.revs:g}; it would never be applied")
    model = build_model(loaded.parameters, arguments.model, wing_element_count=wing_element_count(arguments))
    out = Path(arguments.out)
    targets = {"npz": out / "simulation.npz"}
    if arguments.rrd:
        targets["rrd"] = out / "simulation.rrd"
    if arguments.mcap:
        targets["mcap"] = out / "simulation.mcap"
        targets["layout"] = out / "simulation.foxglove-layout.json"
    inflow = arguments.inflow if arguments.inflow is not None else perturbation.start
    with OutputFiles(targets, force=arguments.force) as outputs:
        critical, prediction = None, None
        always = (perturbation.label,) if isinstance(perturbation, ModePerturbation) else ()
        if isinstance(perturbation, InflowRamp):
            from sim.workflows.onset_prediction import prediction_from_sweep
            from sim.workflows.sweep import floquet_sweep

            sweep = floquet_sweep(model, np.linspace(perturbation.start, perturbation.stop, RAMP_SWEEP_POINTS))
            critical = {c.label: c.inflow_ratio for c in sweep.critical if c.inflow_ratio is not None}
            prediction = prediction_from_sweep(model, sweep, always=always)
        elif arguments.rrd or arguments.mcap:
            from sim.workflows.onset_prediction import prediction_at

            prediction = prediction_at(model, inflow, always=always)
        recordings = None
        if arguments.rrd or arguments.mcap:
            recordings = _StreamedRecordings(outputs, arguments, prediction, settings, perturbation,
                                             loaded.merged_toml)
        start = time.perf_counter()
        try:
            result = simulate(model, inflow, perturbation, settings, changes=changes, config_toml=loaded.merged_toml,
                              progress=step_progress_printer("simulate"), critical_inflow_ratios=critical,
                              on_block=None if recordings is None else recordings.on_block)
        except BaseException:
            if recordings is not None:
                recordings.abandon()
            raise
        elapsed = time.perf_counter() - start
        from viz.simulation_files import write_simulation_npz

        outputs.stage_with("npz", lambda path: write_simulation_npz(result, path, force=True))
        if recordings is not None:
            recordings.close(result)
        written = outputs.commit()
    revolutions = result.revolution[-1]
    marched = "compiled" if result.compiled_march else "Python stepper"
    # the march's own rate, apart from its program's compiling or loading (the first time in a process for a
    # structure) and from the trim and start (the residual's first compiled use, the mode shape's Floquet analysis)
    compiling = result.counters.compile_seconds
    marching = result.march_seconds - compiling
    timing = (f"{elapsed:.2f} s (marching {marching:.2f} s: {revolutions / max(marching, 1e-9):.1f} rev/s, {marched}"
              + (f"; compiling or loading compiled code {compiling:.2f} s" if compiling >= 0.005 else "")
              + f"; trim and start {elapsed - result.march_seconds:.2f} s)")
    print(f"{model.name}-blade simulation: {revolutions:.2f} revolutions in {timing}, {result.counters.steps} steps; "
          f"stopped: {result.stop_message}")
    for event in result.events:
        print(f"  t = {event.time:8.4f} s  {event.kind.value:<22} {event.text}")
    report_caveats(result.trim.caveats)
    if not result.complete:
        print("INTERRUPTED: the files hold the run up to the interruption, marked complete = false")
    print("written: " + ", ".join(str(p) for p in written))
    return 0 if result.complete else EXIT_INTERRUPTED


class _StreamedRecordings:
    """The .rrd and .mcap of a running simulation, streamed into the staged temporary files: opened with the first
    block (which brings the trim), appended block by block with signals held back (``deferred_interruptions``), and
    closed with the run's final metadata."""

    def __init__(self, outputs: OutputFiles, arguments, prediction, settings, perturbation, config_toml: str) -> None:
        self._outputs = outputs
        self._config_toml = config_toml
        self._arguments = arguments
        self._prediction = prediction
        self._settings = settings
        self._perturbation = perturbation
        self._recorders = []
        self._blocks = None
        self._analysis = None
        self._start_time = time.time_ns()

    def _open(self, block) -> None:
        import numpy as np

        from sim.workflows.response_monitor import ResponseMonitor
        from sim.workflows.simulation import InflowRamp, TipChirp, TipImpulse
        from viz.mcap_recording import McapRecorder
        from viz.rerun_recording import RrdRecorder
        from viz.simulation_analysis import SimulationAnalysisSeries, analysis_specs, analysis_view_ranges
        from viz.simulation_recording import SimulationRecordingBlocks, seconds_per_revolution

        arguments, trim = self._arguments, block.trim
        metadata = (("model", trim.model.name), ("inflow_ratio", f"{block.inflow_ratio[0]:.6g}"),
                    ("perturbation", arguments.perturb), ("changes", "; ".join(arguments.change)),
                    ("whirlflutter", WHIRLFLUTTER_VERSION))
        step = 2.0 * np.pi / trim.model.parameters.rotor.rotational_speed / self._settings.steps_per_revolution
        monitor = ResponseMonitor(self._prediction, trim, step * self._settings.record_every,
                                  self._settings.translation_limit, self._settings.rotation_limit)
        self._analysis = SimulationAnalysisSeries(self._prediction, monitor, seconds_per_revolution(trim.model))
        self._blocks = SimulationRecordingBlocks(
            trim, excitation=isinstance(self._perturbation, (TipImpulse, TipChirp)),
            varying_inflow=isinstance(self._perturbation, InflowRamp), deflection_scale=arguments.deflection_scale,
            blade_deflection_scale=arguments.blade_deflection_scale, config_toml=self._config_toml,
            metadata=metadata, start_time_unix_nanoseconds=self._start_time,
            analysis_specs=analysis_specs(self._prediction), analysis_ranges=analysis_view_ranges(self._prediction))
        header = self._blocks.header
        if "rrd" in self._outputs.targets:
            self._recorders.append(RrdRecorder(self._outputs.temporary_path("rrd"), header, force=True))
        if "mcap" in self._outputs.targets:
            self._recorders.append(McapRecorder(self._outputs.temporary_path("mcap"), header, force=True))
            from viz.foxglove_layout import foxglove_layout_json

            self._outputs.stage_text("layout", foxglove_layout_json(header))

    def on_block(self, block) -> None:
        with deferred_interruptions():
            if self._blocks is None:
                self._open(block)
            recording_block = self._blocks.block(block, self._analysis.points(block))
            for recorder in self._recorders:
                recorder.append(recording_block)

    def close(self, result) -> None:
        final = (("stop_reason", result.stop_reason.value), ("complete", "true" if result.complete else "false"),
                 ("solver", result.solver))
        with deferred_interruptions():
            for recorder in self._recorders:
                recorder.close(final)

    def abandon(self) -> None:
        """Finish the recorders after a failure, so that none leaves a file of its own behind (the staged files
        are removed with the command's outputs)."""
        for recorder in self._recorders:
            try:
                recorder.close()
            except Exception as error:  # the command fails anyway; say why the recording could not be finished
                print(f"whirl: the partial recording {recorder.path} could not be finished: {error}")
