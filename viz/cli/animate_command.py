"""``whirl animate``: a recording that animates one Floquet mode (its periodic eigenvector over a few revolutions,
growth removed or shown), so that a user sees what "the chord mode" or "the 1/rev torsion divergence" moves."""

from __future__ import annotations

import time
from pathlib import Path

from sim.config import load_config
from sim.errors import WhirlflutterError
from sim.system.models import MODEL_NAMES, build_model
from viz.cli.outputs import OutputFiles

WHIRLFLUTTER_VERSION = "0.1.0"


def add_parser(commands) -> None:
    animate = commands.add_parser("animate", help="a recording that animates one Floquet mode")
    animate.add_argument("--mode", required=True, help="mode label, e.g. c, t, b, beta1, zeta1")
    animate.add_argument("--inflow", type=float, required=True, help="inflow ratio V/(Omega R)")
    animate.add_argument("--config", help="TOML file overriding the embedded baseline xv15-two-blade")
    animate.add_argument("--model", default="rigid", choices=MODEL_NAMES)
    animate.add_argument("--revs", type=float, default=4.0, help="revolutions to animate")
    animate.add_argument("--samples-per-rev", type=int, default=32, help="frames per revolution")
    animate.add_argument("--amplitude", type=float, default=0.01,
                         help="largest coordinate (translations per rotor radius, angles in rad)")
    animate.add_argument("--show-growth", action="store_true",
                         help="keep exp(Re(s) t) (default: removed, a steady animation of the shape)")
    animate.add_argument("--deflection-scale", type=float, default=20.0,
                         help="display factor of the wing and pylon deflections")
    animate.add_argument("--blade-deflection-scale", type=float, default=5.0,
                         help="display factor of the blade and teeter deflections")
    animate.add_argument("--out", default="whirl-out", help="output directory")
    animate.add_argument("--mcap", action="store_true", help="also write mode-LABEL.mcap")
    animate.add_argument("--force", action="store_true", help="overwrite existing files")
    animate.set_defaults(handler=run)


def run(arguments) -> int:
    from sim.workflows.mode_animation import animate_mode

    for option, value in (("--inflow", arguments.inflow), ("--revs", arguments.revs),
                          ("--amplitude", arguments.amplitude), ("--deflection-scale", arguments.deflection_scale),
                          ("--blade-deflection-scale", arguments.blade_deflection_scale)):
        if not value > 0:
            raise WhirlflutterError(f"{option} {value:g}: must be positive")
    if arguments.samples_per_rev < 4:
        raise WhirlflutterError(f"--samples-per-rev {arguments.samples_per_rev}: give at least 4")
    if not arguments.mode.replace("_", "").isalnum():
        raise WhirlflutterError(f"--mode {arguments.mode!r}: give a mode label such as c, t, b, beta1 or zeta1")
    loaded = load_config(arguments.config)
    model = build_model(loaded.parameters, arguments.model)
    out = Path(arguments.out)
    targets = {"rrd": out / f"mode-{arguments.mode}.rrd"}
    if arguments.mcap:
        targets["mcap"] = out / f"mode-{arguments.mode}.mcap"
    with OutputFiles(targets, force=arguments.force) as outputs:
        animation = animate_mode(model, arguments.mode, arguments.inflow, revolutions=arguments.revs,
                                 samples_per_revolution=arguments.samples_per_rev, amplitude=arguments.amplitude,
                                 growth_removed=not arguments.show_growth)
        from viz.mcap_recording import write_mcap
        from viz.mode_recording import mode_description, mode_recording_data
        from viz.rerun_recording import write_rrd

        metadata = (("model", model.name), ("inflow_ratio", f"{arguments.inflow:.6g}"), ("mode", arguments.mode),
                    ("growth", "shown" if arguments.show_growth else "removed"),
                    ("whirlflutter", WHIRLFLUTTER_VERSION))
        data = mode_recording_data(animation, deflection_scale=arguments.deflection_scale,
                                   blade_deflection_scale=arguments.blade_deflection_scale,
                                   config_toml=loaded.merged_toml, metadata=metadata,
                                   start_time_unix_nanoseconds=time.time_ns())
        outputs.stage_with("rrd", lambda path: write_rrd(data, path, force=True, scene_frames_per_revolution=None))
        if arguments.mcap:
            outputs.stage_with("mcap", lambda path: write_mcap(data, path, force=True,
                                                               scene_frames_per_revolution=None))
        written = outputs.commit()
    print(mode_description(animation))
    print("written: " + ", ".join(str(p) for p in written))
    return 0
