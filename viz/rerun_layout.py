"""Where each part of a flutter-onset recording lives in a .rrd file: timelines, entity paths, property names.

Shared by the writer and reader (``viz.rerun_recording``) and the default blueprint (``viz.blueprint``).
"""

from __future__ import annotations

import re
from dataclasses import dataclass

import rerun as rr

from viz.recording_data import EventKind, SignalSpec

FORMAT_NAME = "whirlflutter-flutter-onset"
FORMAT_VERSION = "2"

SIM_TIME_TIMELINE = "sim_time"
"""Duration timeline: simulation time, stored as integer nanoseconds."""

REVOLUTION_TIMELINE = "revolution"
"""Sequence timeline: number of completed rotor revolutions, floor(revolution); the exact value is a scalar."""

INFLOW_RATIO_TIMELINE = "inflow_ratio_x1e4"
"""Sequence timeline of a ramp: the inflow ratio in steps of 1e-4 (11800 = lambda 1.18)."""
INFLOW_RATIO_STEPS = 10_000

SIGNALS_ROOT = "/signals"
REVOLUTION_ENTITY = "/rotor_revolutions"
SCENE_ROOT = "/scene"
AIRFRAME_ENTITY = "/scene/airframe"
"""Two line strips per row: the wing elastic axis, then the pylon (wing tip to hub)."""
WING_SURFACE_ENTITY = "/scene/wing_surface"
"""Mesh3D of the deformed wing planform: vertices leading edge then trailing edge, root to tip."""
NACELLE_ENTITY = "/scene/nacelle"
"""Transform3D of the nacelle (origin at the wing tip, z along the shaft) and, below it, the nacelle body."""
NACELLE_BODY_ENTITY = "/scene/nacelle/body"
BLADES_ENTITY = "/scene/blades"
"""One line strip per blade per row, blade 1 first."""
HUB_FRAME_ENTITY = "/scene/hub_frame"
SPINNER_ENTITY = "/scene/hub_frame/spinner"
"""The spinner, an ellipsoid in the rotating hub frame (z along the shaft)."""
HUB_TRAIL_ENTITY = "/scene/hub_trail"
"""One line strip per row: the hub's path over the last ``viz.rerun_scene.TRAIL_REVOLUTIONS`` revolutions."""
EVENTS_ROOT = "/events"
RUN_ROOT = "/run"
CONFIG_ENTITY = "/run/config_toml"
SCENE_NOTE_ENTITY = "/run/scene_note"

FORMAT_PROPERTY = "whirlflutter_format"
METADATA_PROPERTY = "run_metadata"
INTEGRITY_PROPERTY = "integrity"

SIGNAL_PATHS_COMPONENT = "signal_paths"
UNITS_COMPONENT = "units"
"""Static components on each signal-group entity: the signal paths of its series, in order, and their units."""


@dataclass(frozen=True)
class SignalGroup:
    """Signals stored together as one multi-series ``Scalars`` entity and shown in one time-series view.

    One entity per group rather than per signal: every row of an entity carries a 16-byte row id and its time
    stamps, which for 30 single-signal entities would double the size of a recording.
    """

    key: str
    title: str
    short_title: str

    @property
    def entity(self) -> str:
        return f"{SIGNALS_ROOT}/{self.key}"


WING_TIP_TRANSLATIONS = SignalGroup("wing_tip_translations", "Wing tip translations", "Wing tip")
WING_TIP_ROTATIONS = SignalGroup("wing_tip_rotations", "Wing tip rotations", "Wing tip")
ROTOR_FLAP = SignalGroup("rotor_flap", "Rotor hub flap (teeter, gimbal tilt) and coning", "Hub flap, coning")
BLADE_ANGLES = SignalGroup("blade_angles", "Blade flap and lag angles", "Blade angles")
BLADE_DEFLECTIONS = SignalGroup("blade_deflections", "Blade tip deflections", "Blade tips")
BLADE_TORSION = SignalGroup("blade_torsion", "Blade tip torsion", "Blade torsion")
ROTOR_AZIMUTH = SignalGroup("rotor_azimuth", "Rotor azimuth", "Azimuth")
COLLECTIVE = SignalGroup("collective", "Collective pitch", "Collective")
INFLOW_RATIO = SignalGroup("inflow_ratio", "Inflow ratio", "Inflow ratio")
EXCITATION = SignalGroup("excitation", "Wing-tip excitation", "Excitation")
OTHER_SIGNALS = SignalGroup("other_signals", "Other signals", "Other")
SIGNAL_GROUPS = (
    WING_TIP_TRANSLATIONS, WING_TIP_ROTATIONS, ROTOR_FLAP, BLADE_ANGLES, BLADE_DEFLECTIONS, BLADE_TORSION,
    ROTOR_AZIMUTH, COLLECTIVE, INFLOW_RATIO, EXCITATION, OTHER_SIGNALS,
)
"""Every group holds one physical kind in one unit, so a view never mixes radians with a ratio, or an angle that
drifts (the free rotor's azimuth) with one that oscillates (teeter)."""

_BLADE_PATH = re.compile(r"blade_[0-9]+/")


def signal_group(spec: SignalSpec) -> SignalGroup:
    """The group of a signal (first matching rule wins).

    ``wing_tip/*`` in metres -> wing tip translations, otherwise wing tip rotations; ``rotor/teeter``, ``rotor/coning``,
    ``rotor/gimbal_*`` (a gimballed hub's tilt) -> rotor hub flap and coning; ``rotor/azimuth*`` -> rotor azimuth;
    ``rotor/collective`` -> collective; ``flight/inflow_ratio`` -> inflow ratio; ``excitation/*`` -> wing-tip
    excitation; ``blade_<n>/*`` whose name holds ``torsion`` -> blade tip torsion, other ``blade_<n>/*`` in metres ->
    blade tip deflections, in radians -> blade flap and lag angles (rigid blades); everything else -> other signals.
    """
    path, unit = spec.path, spec.unit
    if path.startswith("wing_tip/"):
        return WING_TIP_TRANSLATIONS if unit == "m" else WING_TIP_ROTATIONS
    if path in ("rotor/teeter", "rotor/coning") or path.startswith("rotor/gimbal_"):
        return ROTOR_FLAP
    if path.startswith("rotor/azimuth"):
        return ROTOR_AZIMUTH
    if path == "rotor/collective":
        return COLLECTIVE
    if path == "flight/inflow_ratio":
        return INFLOW_RATIO
    if path.startswith("excitation/"):
        return EXCITATION
    if _BLADE_PATH.match(path):
        if "torsion" in path.rsplit("/", 1)[-1]:
            return BLADE_TORSION
        if unit == "m":
            return BLADE_DEFLECTIONS
        if unit == "rad":
            return BLADE_ANGLES
    return OTHER_SIGNALS


def grouped_signals(signals: tuple[SignalSpec, ...]) -> tuple[tuple[SignalGroup, tuple[int, ...]], ...]:
    """The non-empty groups in ``SIGNAL_GROUPS`` order, each with the indices of its signals in ``signals``."""
    groups = [signal_group(spec) for spec in signals]
    return tuple(
        (group, tuple(index for index, member in enumerate(groups) if member == group))
        for group in SIGNAL_GROUPS if group in groups
    )


ANALYSIS_ROOT = "/analysis"


@dataclass(frozen=True)
class AnalysisView:
    """A view of derived series: those whose path starts with ``key`` (``viz.recording_analysis``)."""

    key: str
    title: str

    @property
    def entity(self) -> str:
        return f"{ANALYSIS_ROOT}/{self.key}"


DAMPING_VIEW = AnalysisView("damping", "Damping Re(s)/Omega")
FREQUENCY_VIEW = AnalysisView("frequency", "Frequency")
GROWTH_VIEW = AnalysisView("growth", "Growth ln(amplitude / limit)")
ANALYSIS_VIEWS = (DAMPING_VIEW, FREQUENCY_VIEW, GROWTH_VIEW)


def analysis_entity(path: str) -> str:
    """Entity of one derived series, e.g. ``/analysis/damping/floquet/c``."""
    return f"{ANALYSIS_ROOT}/{path}"


def event_entity(kind: EventKind) -> str:
    """Entity of the events of one kind, e.g. ``/events/damping_zero_crossing``: the viewer's log shows the kind."""
    return f"{EVENTS_ROOT}/{kind.value}"


def property_entity(property_name: str) -> str:
    """Entity under which rerun stores a recording property."""
    return f"{rr.RECORDING_PROPERTIES_PATH}/{property_name}"
