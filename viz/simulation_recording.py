"""A simulation as recording input: named signals, the deformed scene and the event log, for a whole result or
block by block while it runs (``sim.workflows.simulation_blocks``).

Signals (SI, radians): ``wing_tip/<dof>`` (x_h, y_h, z_h [m], alpha_h, phi_h, zeta_h [rad]), ``rotor/<hub
coordinate>`` (``rotor/teeter``; ``rotor/gimbal_cosine``, ``rotor/gimbal_sine``), ``rotor/coning`` (rigid model),
``rotor/azimuth_perturbation``, the model's blade signals (rigid: ``blade_<m>/flap_angle`` and ``lag_angle``
[rad]; elastic: tip flap and lag deflections [m] and elastic torsion [rad]), ``rotor/collective``,
``flight/inflow_ratio`` and, for a forced run only, ``excitation/force`` (the generalised force of a tip impulse or
chirp; an unforced run has none, rather than a line at zero). The scene draws
the wing, pylon, hub and blades with the perturbation from trim magnified, the wing-tip coordinates by
``deflection_scale`` and the rotor's (hub, coning, blade coordinates) by ``blade_deflection_scale``; the rotor
azimuth is not scaled.
"""

from __future__ import annotations

import numpy as np
from scipy.spatial.transform import Rotation

from sim.system.dofs import DofKind
from sim.workflows.simulation import EventType, SimulationResult
from sim.workflows.simulation_blocks import SimulationBlock
from sim.solvers.trim import TrimResult
from viz import rerun_layout
from viz.recording_analysis import AnalysisPoints, AnalysisSpec, AnalysisViewRange
from viz.recording_data import (
    EventKind,
    EventRecord,
    ParameterTimeline,
    RecordingBlock,
    RecordingData,
    RecordingHeader,
    SceneSeries,
    TimeSignal,
)

APPLICATION_ID = "whirlflutter"
FRAME_CONVENTION = (
    "inertial frame at the undeformed wing tip on the elastic axis: x aft (free stream direction), y outboard along "
    "the right wing, z up; the rotor shaft points forward (-x); units m"
)
INFLOW_RATIO_SIGNAL = "flight/inflow_ratio"
_EVENT_KINDS = {
    EventType.TRIM_CONVERGED: EventKind.TRIM_CONVERGED,
    EventType.DAMPING_ZERO_CROSSING: EventKind.DAMPING_ZERO_CROSSING,
    EventType.AMPLITUDE_LIMIT: EventKind.AMPLITUDE_LIMIT,
    EventType.PARAMETER_CHANGE: EventKind.PARAMETER_CHANGE,
    EventType.INTERRUPTED: EventKind.INTERRUPTED,
    EventType.INFO: EventKind.INFO,
}
_WING_KINDS = (DofKind.WING_TIP,)
_UNSCALED_KINDS = (DofKind.ROTOR_AZIMUTH,)


def signals_of(model, time: np.ndarray, displacement: np.ndarray, collective: np.ndarray, inflow_ratio: np.ndarray,
               forcing: np.ndarray, *, excitation: bool) -> tuple[TimeSignal, ...]:
    """The named signals of samples at ``time`` [s] (see the module docstring); ``excitation``: include
    ``excitation/force``."""
    layout = model.layout
    q = displacement
    signals = [TimeSignal(f"wing_tip/{d.name}", d.unit, q[:, i]) for i, d in enumerate(layout.dofs[:6])]
    names = layout.names
    for dof in model.hub.coordinates():  # rotor/teeter, rotor/gimbal_cosine and rotor/gimbal_sine
        signals.append(TimeSignal(f"rotor/{dof.name}", dof.unit, q[:, layout.index(dof.name)]))
    if "coning" in names:
        signals.append(TimeSignal("rotor/coning", "rad", q[:, layout.index("coning")]))
    signals.append(TimeSignal("rotor/azimuth_perturbation", "rad", q[:, layout.index("rotor_azimuth")]))
    for path, unit, values in model.blade_tip_signals(time, q):
        signals.append(TimeSignal(path, unit, values))
    signals.append(TimeSignal("rotor/collective", "rad", collective))
    signals.append(TimeSignal(INFLOW_RATIO_SIGNAL, "-", inflow_ratio))
    if excitation:
        signals.append(TimeSignal("excitation/force", "N or N*m", forcing))
    return tuple(signals)


def simulation_signals(result: SimulationResult) -> tuple[TimeSignal, ...]:
    """The named signals of a whole result (``excitation/force`` only if the run was forced)."""
    return signals_of(result.trim.model, result.time, result.displacement, result.collective, result.inflow_ratio,
                      result.forcing, excitation=bool(np.any(result.forcing != 0.0)))


def display_scales(model, deflection_scale: float, blade_deflection_scale: float) -> np.ndarray:
    """Per coordinate, the display factor of its perturbation: wing-tip coordinates ``deflection_scale``, the rotor
    azimuth 1, every rotor and blade coordinate ``blade_deflection_scale``."""
    return np.array([deflection_scale if dof.kind in _WING_KINDS else 1.0 if dof.kind in _UNSCALED_KINDS
                     else blade_deflection_scale for dof in model.layout.dofs])


def scene_series(trim: TrimResult, time: np.ndarray, displacement: np.ndarray, *, deflection_scale: float,
                 blade_deflection_scale: float) -> SceneSeries:
    """The deformed geometry of samples with the display factors applied to the perturbation from trim."""
    model = trim.model
    scales = display_scales(model, deflection_scale, blade_deflection_scale)
    visible = trim.displacement + scales * (displacement - trim.displacement)
    geometry = model.scene(time, visible)
    return SceneSeries(
        wing_line=geometry.wing_line,
        wing_leading_edge=geometry.wing_leading_edge,
        wing_trailing_edge=geometry.wing_trailing_edge,
        pylon_line=geometry.pylon_line,
        hub=geometry.hub,
        hub_orientation=Rotation.from_matrix(geometry.hub_frame).as_quat(),
        blade_lines=geometry.blade_lines,
        deflection_scale=float(deflection_scale),
        blade_deflection_scale=float(blade_deflection_scale),
        frame_convention=FRAME_CONVENTION,
    )


def event_records(events) -> tuple[EventRecord, ...]:
    return tuple(EventRecord(float(e.time), _EVENT_KINDS[e.kind], e.text) for e in events)


def _parameter_timeline(varying_inflow: bool) -> ParameterTimeline | None:
    if not varying_inflow:
        return None
    return ParameterTimeline(rerun_layout.INFLOW_RATIO_TIMELINE, INFLOW_RATIO_SIGNAL, rerun_layout.INFLOW_RATIO_STEPS)


def seconds_per_revolution(model) -> float:
    return float(2.0 * np.pi / model.parameters.rotor.rotational_speed)


class SimulationRecordingBlocks:
    """Recording header and blocks of a running simulation (for the streaming recorders).

    excitation: the run is forced (record ``excitation/force``); varying_inflow: a ramp (add the inflow-ratio
    timeline); analysis_specs: the derived series the blocks will carry.
    """

    def __init__(self, trim: TrimResult, *, excitation: bool, varying_inflow: bool, deflection_scale: float,
                 blade_deflection_scale: float, config_toml: str, metadata: tuple[tuple[str, str], ...],
                 start_time_unix_nanoseconds: int, analysis_specs: tuple[AnalysisSpec, ...] = (),
                 analysis_ranges: tuple[AnalysisViewRange, ...] = ()) -> None:
        self.trim = trim
        self.excitation = excitation
        self.deflection_scale = float(deflection_scale)
        self.blade_deflection_scale = float(blade_deflection_scale)
        model = trim.model
        zeros = np.zeros((1, model.dimension))
        specs = tuple(signal.spec for signal in signals_of(model, np.zeros(1), zeros, np.zeros(1), np.zeros(1),
                                                           np.zeros(1), excitation=excitation))
        scene = scene_series(trim, np.zeros(1), trim.displacement[None], deflection_scale=self.deflection_scale,
                             blade_deflection_scale=self.blade_deflection_scale)
        self.header = RecordingHeader(
            application_id=APPLICATION_ID, signals=specs, scene_shape=scene.shape,
            deflection_scale=self.deflection_scale, blade_deflection_scale=self.blade_deflection_scale,
            frame_convention=FRAME_CONVENTION, config_toml=config_toml, metadata=metadata,
            start_time_unix_nanoseconds=start_time_unix_nanoseconds,
            seconds_per_revolution=seconds_per_revolution(model), analysis=analysis_specs,
            parameter_timeline=_parameter_timeline(varying_inflow), analysis_ranges=analysis_ranges,
        )

    def block(self, block: SimulationBlock, analysis: tuple[AnalysisPoints, ...] = ()) -> RecordingBlock:
        model = self.trim.model
        omega = model.parameters.rotor.rotational_speed
        return RecordingBlock(
            time=block.time,
            revolution=block.time * omega / (2.0 * np.pi),
            signals=signals_of(model, block.time, block.displacement, block.collective, block.inflow_ratio,
                               block.forcing, excitation=self.excitation),
            scene=scene_series(self.trim, block.time, block.displacement, deflection_scale=self.deflection_scale,
                               blade_deflection_scale=self.blade_deflection_scale),
            events=event_records(block.events),
            analysis=analysis,
        )


def recording_data(result: SimulationResult, *, deflection_scale: float, blade_deflection_scale: float,
                   metadata: tuple[tuple[str, str], ...], start_time_unix_nanoseconds: int) -> RecordingData:
    """RecordingData of a whole simulation (see the module docstring for the display factors)."""
    return RecordingData(
        application_id=APPLICATION_ID,
        time=result.time,
        revolution=result.revolution,
        signals=simulation_signals(result),
        scene=scene_series(result.trim, result.time, result.displacement, deflection_scale=deflection_scale,
                           blade_deflection_scale=blade_deflection_scale),
        events=event_records(result.events),
        config_toml=result.config_toml,
        metadata=metadata,
        start_time_unix_nanoseconds=start_time_unix_nanoseconds,
        seconds_per_revolution=seconds_per_revolution(result.trim.model),
        parameter_timeline=_parameter_timeline(bool(np.ptp(result.inflow_ratio) > 0.0)),
    )
