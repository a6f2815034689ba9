"""A Floquet mode's motion (``sim.workflows.mode_animation``) as a recording: the same signals, 3-D whirl picture and layout
as a simulation's (``viz.simulation_recording``, ``viz.blueprint``), at one inflow ratio, with an event that says
which mode it is (frequency, Re(s)/Omega, damping, whether the growth is shown)."""

from __future__ import annotations

import numpy as np

from sim.workflows.mode_animation import ModeAnimation
from viz.recording_data import EventKind, EventRecord, RecordingData
from viz.simulation_recording import (
    APPLICATION_ID,
    scene_series,
    seconds_per_revolution,
    signals_of,
)


def mode_description(animation: ModeAnimation) -> str:
    mode = animation.mode
    kind = ("real multiplier (divergence when unstable)" if mode.real_multiplier
            else "complex pair (flutter when unstable)")
    return (f"mode {mode.label} ({mode.name}) at inflow ratio {animation.analysis.inflow_ratio:.4g}: "
            f"{mode.frequency_per_rev:.4f}/rev, Re(s)/Omega {mode.real_part_per_rev:+.5f}, damping ratio "
            f"{mode.damping_ratio:.4f}, {kind}; growth {'removed' if animation.growth_removed else 'shown'}, largest "
            f"coordinate {animation.amplitude:g} (translations per rotor radius, angles in rad)")


def mode_recording_data(animation: ModeAnimation, *, deflection_scale: float, blade_deflection_scale: float,
                        config_toml: str, metadata: tuple[tuple[str, str], ...],
                        start_time_unix_nanoseconds: int) -> RecordingData:
    """The recording of one mode's motion (``config_toml``: the configuration the model was built from)."""
    trim = animation.analysis.trim
    model = trim.model
    count = animation.time.size
    return RecordingData(
        application_id=APPLICATION_ID,
        time=animation.time,
        revolution=animation.time / seconds_per_revolution(model),
        signals=signals_of(model, animation.time, animation.displacement, np.full(count, trim.collective),
                           np.full(count, animation.analysis.inflow_ratio), np.zeros(count), excitation=False),
        scene=scene_series(trim, animation.time, animation.displacement, deflection_scale=deflection_scale,
                           blade_deflection_scale=blade_deflection_scale),
        events=(EventRecord(0.0, EventKind.INFO, mode_description(animation)),),
        config_toml=config_toml,
        metadata=metadata,
        start_time_unix_nanoseconds=start_time_unix_nanoseconds,
        seconds_per_revolution=seconds_per_revolution(model),
    )
