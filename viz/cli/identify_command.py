"""``whirl identify``: modes of recorded channels, and, when the recording carries its configuration, the Floquet
prediction of the same condition compared with the identified poles.

The comparison is formed from two independent quantities: the Floquet mode (linearised periodic system at the
recorded condition, named by the continuation from low inflow as a sweep names it) and the identified pole of its
harmonic family (frequency matched modulo Omega), moved onto the Floquet mode's frequency branch before its damping
ratio is formed (``sim.workflows.crosscheck.comparison_row``). A record that does not hold one condition (an inflow ramp, a
what-if change after the start) is said to be so, and its rows are marked as no check.
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass
from pathlib import Path

from sim.errors import WhirlflutterError
from viz.cli.console import note, report_caveats, warn
from viz.cli.outputs import OutputFiles

METHODS = ("era", "control-era", "prony", "pencil", "moving-block")
COMPARED_LABELS = ("b", "c", "t", "zeta1", "beta1")
CONSTANT_INFLOW_TOLERANCE = 1e-9
"""Relative spread of the recorded inflow ratio below which the record holds one flight condition."""


def add_parser(commands) -> None:
    identify = commands.add_parser("identify", help="identify modes from a recording (.mcap or .rrd)")
    identify.add_argument("file")
    identify.add_argument("--method", default="era", choices=METHODS,
                          help="era (ours), control-era (python-control's, an independent implementation), prony, "
                               "pencil (matrix pencil) or moving-block (one channel)")
    identify.add_argument("--channels", help="comma-separated signal paths (default: the wing-tip DOFs)")
    identify.add_argument("--order", type=int, help="model order (default: from the singular values; "
                                                    "control-era needs it)")
    identify.add_argument("--config", help="compare with the Floquet analysis of this configuration instead of the "
                                           "one stored in the recording")
    identify.add_argument("--json", help="write the identified modes and the Floquet comparison to this file")
    identify.add_argument("--plot", action="store_true", help="write the stabilisation diagram and the fit as PNG "
                                                              "next to the recording")
    identify.add_argument("--force", action="store_true", help="overwrite existing files")
    identify.set_defaults(handler=run)


@dataclass(frozen=True)
class RecordedCondition:
    """The flight condition and system of a record: the inflow ratio at its start, the what-if changes applied at
    its start (part of its condition), and why the record does not hold one condition (empty when it does)."""

    model_name: str
    inflow_ratio: float
    changes_at_start: tuple
    mismatches: tuple[str, ...]

    @property
    def matches_one_condition(self) -> bool:
        return not self.mismatches


def recorded_condition(recorded) -> RecordedCondition | None:
    """The condition of a whirlflutter simulation recording, or None when it does not say (no model, inflow)."""
    from viz.cli.simulate_command import parse_change

    metadata = dict(recorded.metadata)
    if "model" not in metadata or "inflow_ratio" not in metadata:
        return None
    try:
        ratio = float(metadata["inflow_ratio"])
    except ValueError:
        return None
    mismatches = []
    paths = [s.path for s in recorded.signals]
    if "flight/inflow_ratio" in paths:
        inflow = recorded.signal("flight/inflow_ratio").values
        spread = float(inflow.max() - inflow.min())
        if spread > CONSTANT_INFLOW_TOLERANCE * max(abs(ratio), 1.0):
            mismatches.append(f"the inflow ratio varies from {inflow.min():.4g} to {inflow.max():.4g} (a ramp)")
    changes = tuple(parse_change(text) for text in metadata.get("changes", "").split("; ") if text.strip())
    at_start = tuple(c for c in changes if c.time_revolutions == 0.0)
    for change in changes:
        if change.time_revolutions > 0.0:
            mismatches.append(f"the system changes during the record ({change.description})")
    if not changes:
        for event in recorded.events:
            if event.kind.value == "parameter_change":
                mismatches.append(f"the system changes during the record at t = {event.time:.4g} s ({event.text})")
    return RecordedCondition(metadata["model"], ratio, at_start, tuple(mismatches))


def run(arguments) -> int:
    import numpy as np

    if arguments.method == "control-era" and arguments.order is None:
        raise WhirlflutterError("--method control-era needs --order (python-control's ERA does not choose one)")
    if arguments.order is not None and arguments.order < 1:
        raise WhirlflutterError(f"--order {arguments.order}: must be a positive integer")
    path = Path(arguments.file)
    if path.suffix == ".mcap":
        from viz.mcap_reader import read_mcap as reader
    elif path.suffix == ".rrd":
        from viz.rerun_reader import read_rrd_signals as reader
    else:
        raise WhirlflutterError(f"{path}: give a .mcap or .rrd recording")
    if not path.is_file():
        raise WhirlflutterError(f"{path}: no such file")
    targets = {}
    if arguments.json:
        targets["json"] = Path(arguments.json)
    if arguments.plot:
        stem = path.with_suffix("")
        targets["stabilisation"] = Path(f"{stem}-stabilisation.png")
        targets["fit"] = Path(f"{stem}-fit.png")
    with OutputFiles(targets, force=arguments.force, option="--json/--plot") as outputs:
        recorded = reader(path)
        available = [s.path for s in recorded.signals]
        channels = arguments.channels.split(",") if arguments.channels else [
            p for p in available if p.startswith("wing_tip/") and p != "wing_tip/y_h"]
        missing = [c for c in channels if c not in available]
        if missing:
            raise WhirlflutterError(f"--channels: {', '.join(missing)} not in {path}; available: "
                                    f"{', '.join(available)}")
        if len(recorded.time) < 8:
            raise WhirlflutterError(f"{path}: {len(recorded.time)} samples are too few to identify modes")
        data = np.stack([recorded.signal(c).values for c in channels], axis=1)
        data = data - data.mean(axis=0)
        dt = float(np.median(np.diff(recorded.time)))
        config = _floquet_config(recorded, arguments)
        omega = config.parameters.rotor.rotational_speed if config is not None else None
        result = _identify(arguments, data, dt)
        document = {"recording": str(path), "method": arguments.method, "channels": channels,
                    "sampling_interval": dt}
        if result is None:
            _report_moving_block(data, dt, channels, omega, document)
        else:
            _report_modes(result, arguments, path, channels, omega, document)
            document["comparison"], document["floquet_condition"] = _compare(result, recorded, config, arguments)
            if arguments.plot:
                _stage_plots(outputs, result, data, dt, channels, omega)
        if arguments.json:
            outputs.stage_text("json", json.dumps(document, indent=1, allow_nan=False))
        written = outputs.commit()
    if written:
        print("written: " + ", ".join(str(p) for p in written))
    return 0


def _floquet_config(recorded, arguments):
    from sim.config import load_config, load_config_text

    if arguments.config is not None:
        return load_config(arguments.config)
    if recorded.config_toml.strip():
        return load_config_text(recorded.config_toml, f"the configuration stored in {arguments.file}")
    return None


def _identify(arguments, data, dt):
    from ident.control_era import ControlEraParameters, control_era
    from ident.era import EraParameters, era
    from ident.matrix_pencil import MatrixPencilParameters, matrix_pencil
    from ident.prony import PronyParameters, prony

    if arguments.method == "era":
        return era(data, dt, EraParameters(order=arguments.order))
    if arguments.method == "control-era":
        return control_era(data, dt, ControlEraParameters(order=arguments.order))
    if arguments.method == "prony":
        return prony(data, dt, PronyParameters(order=arguments.order))
    if arguments.method == "pencil":
        return matrix_pencil(data, dt, MatrixPencilParameters(order=arguments.order))
    return None


def _report_moving_block(data, dt, channels, omega, document) -> None:
    from ident.moving_block import MovingBlockParameters, moving_block

    estimate = moving_block(data[:, 0], dt, MovingBlockParameters())
    per_rev = f"{estimate.angular_frequency / omega:.4f}/rev" if omega else ""
    print(f"moving block on {channels[0]}: frequency {estimate.frequency_hz:.4f} Hz {per_rev}, damping ratio "
          f"{estimate.damping_ratio:.5f} (R^2 {estimate.coefficient_of_determination:.4f})")
    document["moving_block"] = {"channel": channels[0], "frequency_hz": estimate.frequency_hz,
                                "frequency_per_rev": estimate.angular_frequency / omega if omega else None,
                                "damping_ratio": estimate.damping_ratio,
                                "coefficient_of_determination": estimate.coefficient_of_determination}


def _report_modes(result, arguments, path, channels, omega, document) -> None:
    print(f"{arguments.method} on {len(channels)} channel(s) of {path.name}: order {result.model_order}")
    print(f"{'f [Hz]':>9} {'f [/rev]':>9} {'zeta':>9} {'Re(s) [1/s]':>12} {'participation':>14}")
    modes = sorted(result.modes, key=lambda m: -m.participation)
    for mode in modes[:12]:
        per_rev = mode.angular_frequency / omega if omega else math.nan
        print(f"{mode.frequency_hz:9.4f} {per_rev:9.4f} {mode.damping_ratio:9.5f} {mode.real_part:12.4f} "
              f"{mode.participation:14.4f}")
    document["order"] = result.model_order
    document["identified_modes"] = [
        {"frequency_hz": m.frequency_hz, "frequency_per_rev": (m.angular_frequency / omega) if omega else None,
         "damping_ratio": m.damping_ratio, "real_part": m.real_part, "participation": m.participation}
        for m in modes]


def _compare(result, recorded, config, arguments):
    """Rows {label, floquet_damping_ratio, identified_damping_ratio, floquet_frequency_per_rev,
    identified_frequency_per_rev, agrees, note} and the Floquet condition, or ([], None) without a configuration."""
    from ident.periodic_identification import match_to_floquet
    from sim.workflows.crosscheck import comparison_row
    from sim.system.models import build_model
    from sim.workflows.simulation import changed_parameters
    from sim.workflows.sweep import analyze_by_continuation

    condition = recorded_condition(recorded)
    if config is None or condition is None:
        note("the recording holds no configuration and condition: no Floquet comparison")
        return [], None
    # --config names the whole system to compare with; otherwise the record's own system, with the what-if changes
    # made at its start (in the order given)
    applied_changes = () if arguments.config else condition.changes_at_start
    overrides: dict = {}
    for change in applied_changes:
        for table, values in change.overrides.items():
            overrides.setdefault(table, {}).update(values)
    parameters = changed_parameters(config.merged_toml, overrides) if overrides else config.parameters
    model = build_model(parameters, condition.model_name)
    analysis = analyze_by_continuation(model, condition.inflow_ratio)
    omega = parameters.rotor.rotational_speed
    source = f"--config {arguments.config}" if arguments.config else "the recording's configuration"
    applied = "".join(f"; {c.description}" for c in applied_changes)
    print(f"Floquet prediction at inflow ratio {condition.inflow_ratio:.4g} ({condition.model_name} model, "
          f"{source}{applied}), named as a sweep from low inflow names the modes, matched by frequency modulo Omega:")
    if condition.mismatches:
        warn(f"{arguments.file} does not hold one condition: {'; '.join(condition.mismatches)}. The comparison is "
             "against the condition at its start and is no check of the Floquet analysis")
    report_caveats(analysis.caveats)
    compared = [m for m in analysis.modes if m.label in COMPARED_LABELS or
                (m.real_part_per_rev > 0.0 and m.label != "rotor_azimuth")]
    print(f"{'mode':<8} {'f Floquet':>10} {'zeta Floquet':>13} {'f ident.':>9} {'zeta ident.':>12} {'d zeta':>9}  "
          "result")
    rows = []
    for mode in compared:
        comparison = match_to_floquet(result, [mode.exponent], omega)
        if comparison.matches:
            match = comparison.matches[0]
            row = comparison_row(condition.model_name, condition.inflow_ratio, mode, arguments.method,
                                 match.identified_mode.continuous_eigenvalue, omega,
                                 f"harmonic {match.harmonic_index}, {match.n_family_members} family member(s)")
        else:
            row = comparison_row(condition.model_name, condition.inflow_ratio, mode, arguments.method, None, omega,
                                 "no identified pole within 1 % of Omega of the mode's harmonic family")
        if row.identified_damping_ratio is None:
            verdict = "not identified"
            print(f"{mode.label:<8} {mode.frequency_per_rev:10.4f} {mode.damping_ratio:13.5f} {'-':>9} {'-':>12} "
                  f"{'-':>9}  {verdict}")
        else:
            verdict = ("no check (several conditions)" if condition.mismatches else
                       ("agrees" if row.agrees else "DIFFERS") if row.compared else "not compared (|zeta| >= 0.1)")
            print(f"{mode.label:<8} {mode.frequency_per_rev:10.4f} {mode.damping_ratio:13.5f} "
                  f"{row.identified_frequency_per_rev:9.4f} {row.identified_damping_ratio:12.5f} "
                  f"{row.damping_difference:9.5f}  {verdict}")
        rows.append({"label": mode.label, "floquet_damping_ratio": row.floquet_damping_ratio,
                     "identified_damping_ratio": row.identified_damping_ratio,
                     "floquet_frequency_per_rev": row.floquet_frequency_per_rev,
                     "identified_frequency_per_rev": row.identified_frequency_per_rev,
                     "floquet_real_part_per_rev": row.floquet_real_part_per_rev,
                     "identified_real_part_per_rev": row.identified_real_part_per_rev,
                     "agrees": (row.agrees if row.compared and not condition.mismatches else None),
                     "note": row.note})
    floquet_condition = {"model": condition.model_name, "inflow_ratio": condition.inflow_ratio,
                         "configuration": source,
                         "changes_applied": [c.description for c in applied_changes],
                         "matches_one_condition": condition.matches_one_condition,
                         "mismatches": list(condition.mismatches),
                         "caveats": [c.to_json() for c in analysis.caveats]}
    return rows, floquet_condition


def _stage_plots(outputs, result, data, dt, channels, omega) -> None:
    import numpy as np

    from ident.era import stabilisation_diagram
    from viz.figure_files import figure_png
    from viz.identification_plots import plot_fit, plot_stabilisation_diagram

    diagram = stabilisation_diagram(data, dt, orders=tuple(range(2, 41, 2)))
    outputs.stage_bytes("stabilisation", figure_png(plot_stabilisation_diagram(diagram, omega or 1.0)))
    times = np.arange(len(data)) * dt
    outputs.stage_bytes("fit", figure_png(plot_fit(times, data, result.reconstruct(times), channels)))
