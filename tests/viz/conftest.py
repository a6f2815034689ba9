"""Deterministic synthetic flutter-onset data for the recording tests and the recording benchmark.

A whirling hub (growing whirl at the wing tip, sigma > 0: a flutter onset), a teetering, flapping two-bladed rotor
turning at constant speed, and a bending wing. Every value is an analytic function of time, so the data are the
same on every run and every machine.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from viz.recording_data import EventKind, EventRecord, RecordingData, SceneSeries, TimeSignal

ROTOR_SPEED = 40.0
"""Rotor speed Omega [rad/s]."""
ROTOR_RADIUS = 3.8
"""[m]"""
WING_SEMISPAN = 5.0
"""[m]"""
PYLON_LENGTH = 1.4
"""Wing tip to hub along the shaft [m]."""
WHIRL_FREQUENCY = 0.45 * ROTOR_SPEED
"""Whirl (wing-tip) mode frequency [rad/s]."""
WHIRL_GROWTH_RATE = 0.05
"""Whirl amplitude growth rate sigma [1/s] (flutter onset)."""
WHIRL_AMPLITUDE = 0.01
"""Initial wing tip whirl amplitude [m]."""
DEFLECTION_SCALE = 10.0
BLADE_DEFLECTION_SCALE = 2.0
WING_CHORD = 1.6
"""[m]"""
START_TIME_UNIX_NANOSECONDS = 1_797_501_600_000_000_000
"""2026-12-17T10:00:00Z: the run's wall-clock start."""
FRAME_CONVENTION = (
    "world frame: origin at the wing root on the elastic axis; x forward along the rotor shaft (upstream), "
    "y outboard along the wing span, z up; right-handed"
)
CONFIG_TOML = (
    '# synthetic flutter onset (λ ramp)\n'
    'model = "rigid"\n'
    '[flight]\n'
    'inflow_ratio_start = 0.7\n'
    'inflow_ratio_end = 0.9\n'
    '[rotor]\n'
    'speed = "40 rad/s"\n'
)
METADATA = (
    ("model", "rigid"),
    ("inflow ratio", "0.7 -> 0.9"),
    ("whirlflutter", "0.1.0"),
    ("generator", "tests/viz/conftest.py synthetic_recording_data"),
)


def _signal_values(time: np.ndarray, extra_signals: int) -> list[TimeSignal]:
    azimuth = ROTOR_SPEED * time
    envelope = WHIRL_AMPLITUDE * np.exp(WHIRL_GROWTH_RATE * time)
    whirl = WHIRL_FREQUENCY * time
    inflow = 0.7 + 0.2 * time / max(float(time[-1]), 1e-9)
    teeter = 0.02 * np.sin(azimuth + 0.3) + 0.5 * envelope * np.cos(whirl)
    signals = [
        TimeSignal("wing_tip/x_h", "m", 0.2 * envelope * np.sin(2.0 * whirl)),
        TimeSignal("wing_tip/y_h", "m", envelope * np.sin(whirl)),
        TimeSignal("wing_tip/z_h", "m", envelope * np.cos(whirl)),
        TimeSignal("wing_tip/alpha_h", "rad", 0.8 * envelope * np.sin(whirl + 0.4)),
        TimeSignal("wing_tip/phi_h", "rad", 0.5 * envelope * np.cos(whirl + 0.2)),
        TimeSignal("wing_tip/zeta_h", "rad", 0.3 * envelope * np.sin(whirl - 0.1)),
        TimeSignal("rotor/teeter", "rad", teeter),
        TimeSignal("rotor/azimuth", "rad", azimuth),
        TimeSignal("rotor/collective", "rad", 0.45 + 0.1 * (inflow - 0.7)),
        TimeSignal("flight/inflow_ratio", "1", inflow),
    ]
    for blade in range(2):
        sign = 1.0 if blade == 0 else -1.0
        phase = azimuth + blade * math.pi
        signals += [
            TimeSignal(f"blade_{blade + 1}/tip_flap", "m", ROTOR_RADIUS * sign * teeter + 0.01 * np.cos(phase)),
            TimeSignal(f"blade_{blade + 1}/tip_lag", "m", 0.004 * np.sin(phase) + 0.2 * envelope * np.sin(whirl)),
            TimeSignal(f"blade_{blade + 1}/tip_torsion", "rad", 0.002 * np.cos(2.0 * phase)),
        ]
    for index in range(extra_signals):
        blade, mode = divmod(index, max(1, (extra_signals + 1) // 2))
        signals.append(TimeSignal(
            f"blade_{blade + 1}/modal_coordinate_{mode + 1}", "1",
            1e-3 * np.sin((mode + 2) * azimuth + blade * math.pi) * np.exp(-0.1 * mode * time),
        ))
    return signals


def _scene(time: np.ndarray, signals: list[TimeSignal], wing_points: int, blade_points: int) -> SceneSeries:
    values = {signal.path: signal.values for signal in signals}
    samples = time.size
    span = np.linspace(0.0, 1.0, wing_points)
    bending = span**2
    wing = np.zeros((samples, wing_points, 3))
    wing[:, :, 0] = DEFLECTION_SCALE * values["wing_tip/x_h"][:, None] * bending
    wing[:, :, 1] = WING_SEMISPAN * span + DEFLECTION_SCALE * values["wing_tip/y_h"][:, None] * bending
    wing[:, :, 2] = DEFLECTION_SCALE * values["wing_tip/z_h"][:, None] * bending
    pitch_along_span = DEFLECTION_SCALE * values["wing_tip/alpha_h"][:, None] * span
    forward = np.stack([-np.cos(pitch_along_span), np.zeros_like(pitch_along_span), -np.sin(pitch_along_span)],
                       axis=-1)
    leading = wing + 0.35 * WING_CHORD * forward
    trailing = wing - 0.65 * WING_CHORD * forward
    tip = wing[:, -1, :]
    pitch = DEFLECTION_SCALE * values["wing_tip/alpha_h"]
    yaw = DEFLECTION_SCALE * values["wing_tip/zeta_h"]
    shaft = np.stack([np.cos(pitch) * np.cos(yaw), np.sin(yaw), -np.sin(pitch)], axis=1)
    hub = tip + PYLON_LENGTH * shaft
    pylon = np.stack([tip, hub], axis=1)
    azimuth = values["rotor/azimuth"]
    orientation = np.stack(
        [np.sin(azimuth / 2.0), np.zeros(samples), np.zeros(samples), np.cos(azimuth / 2.0)], axis=1
    )
    radius = np.linspace(0.1, 1.0, blade_points) * ROTOR_RADIUS
    blades = np.zeros((samples, 2, blade_points, 3))
    for blade in range(2):
        phase = azimuth + blade * math.pi
        radial = np.stack([np.zeros(samples), np.cos(phase), np.sin(phase)], axis=1)
        flap = BLADE_DEFLECTION_SCALE * values[f"blade_{blade + 1}/tip_flap"][:, None] * (radius / ROTOR_RADIUS) ** 2
        blades[:, blade] = (
            hub[:, None, :]
            + radius[None, :, None] * radial[:, None, :]
            + flap[:, :, None] * np.array([1.0, 0.0, 0.0])
        )
    return SceneSeries(
        wing_line=wing,
        wing_leading_edge=leading,
        wing_trailing_edge=trailing,
        pylon_line=pylon,
        hub=hub,
        hub_orientation=orientation,
        blade_lines=blades,
        deflection_scale=DEFLECTION_SCALE,
        blade_deflection_scale=BLADE_DEFLECTION_SCALE,
        frame_convention=FRAME_CONVENTION,
    )


def synthetic_recording_data(
    revolutions: int = 3,
    samples_per_revolution: int = 32,
    wing_points: int = 11,
    blade_points: int = 11,
    extra_signals: int = 0,
) -> RecordingData:
    """A deterministic flutter-onset run of ``revolutions`` rotor revolutions (16 + ``extra_signals`` signals)."""
    samples = revolutions * samples_per_revolution
    revolution = np.arange(samples) / samples_per_revolution
    time = revolution * 2.0 * math.pi / ROTOR_SPEED
    signals = _signal_values(time, extra_signals)
    end = float(time[-1])
    events = (
        EventRecord(0.0, EventKind.TRIM_CONVERGED, "windmill trim converged: collective 0.45 rad, 6 Newton steps"),
        EventRecord(0.25 * end, EventKind.PARAMETER_CHANGE, "inflow ratio ramp started"),
        EventRecord(0.5 * end, EventKind.DAMPING_ZERO_CROSSING, "whirl mode damping crosses zero at λ = 0.8"),
        EventRecord(0.9 * end, EventKind.AMPLITUDE_LIMIT, "wing tip amplitude above 0.05 m"),
    )
    return RecordingData(
        application_id="whirlflutter_synthetic",
        time=time,
        revolution=revolution,
        signals=tuple(signals),
        scene=_scene(time, signals, wing_points, blade_points),
        events=events,
        config_toml=CONFIG_TOML,
        metadata=METADATA,
        start_time_unix_nanoseconds=START_TIME_UNIX_NANOSECONDS,
        seconds_per_revolution=2.0 * math.pi / ROTOR_SPEED,
    )


@pytest.fixture
def recording_data() -> RecordingData:
    """Three revolutions at 32 samples per revolution, 16 signals, 2 blades x 11 points, 11 wing points."""
    return synthetic_recording_data()
