"""The input contract of a flutter-onset recording, owned by ``viz`` (the CLI converts simulation results into it).

A recording holds, per time sample, a set of named scalar signals (the six wing-tip DOFs, teeter, blade tip motions,
collective, inflow ratio, azimuth ...) and the deformed geometry as 3-D polylines, plus the static parts of the run:
the configuration TOML (so the run can be re-analysed), metadata pairs and the events of the run.

Conventions:
- SI units; every signal carries its unit string (``"m"``, ``"rad"``, ``"1"`` for nondimensional quantities).
- Signal paths are ASCII, ``/``-separated identifiers (``"wing_tip/x_h"``, ``"blade_1/tip_flap"``): they are used
  unchanged as Rerun entity paths (under ``/signals``) and as nested protobuf field names in MCAP (``/state``).
- Time is in seconds and is stored by both formats as integer nanoseconds (Rerun duration timeline, MCAP log time):
  samples must stay strictly increasing after rounding to the nanosecond, see :func:`time_to_nanoseconds`.
- Scene points are in metres in the world frame described by ``frame_convention``; elastic deflections are already
  multiplied by ``deflection_scale`` for visibility, and every recording states that factor.

- Wing and pylon (airframe) deflections and blade deflections have separate display factors (``deflection_scale``,
  ``blade_deflection_scale``): a wing tip moves millimetres where a blade tip moves centimetres, and one factor
  large enough for the wing bends elastic blades beyond recognition.
- ``start_time_unix_nanoseconds`` is the wall-clock time of the run's start (UTC); MCAP log times are that plus the
  simulation time, so viewers show real dates, while both formats keep the simulation time itself.

Derived series (predictions, identified damping, envelopes) have their own times: ``viz.recording_analysis``.

Streaming writers take the static parts once (:class:`RecordingHeader`) and then consecutive
:class:`RecordingBlock` s; :class:`RecordingData` is a whole run and splits itself into both.
"""

from __future__ import annotations

import enum
import math
import re
import tomllib
from dataclasses import dataclass, field

import numpy as np

from viz.errors import RecordingError
from viz.recording_analysis import (
    AnalysisPoints,
    AnalysisSeries,
    AnalysisSpec,
    AnalysisViewRange,
    check_analysis_specs,
)
from viz.recording_checks import (
    NANOSECONDS_PER_SECOND,
    SIGNAL_PATH_PATTERN,
    check_text,
    readonly_float_array,
    time_to_nanoseconds,
)

RESERVED_SIGNAL_ROOTS = ("sim_time", "revolution")
"""First path segments that the recordings use for their own time axes and so refuse for signals."""

APPLICATION_ID_PATTERN = re.compile(r"[A-Za-z0-9_.\-]+")

DEFAULT_SCENE_FRAMES_PER_REVOLUTION = 32
"""3-D scene frames per rotor revolution that the writers keep by default (signals keep every sample)."""

UNIT_QUATERNION_TOLERANCE = 1e-6


class EventKind(enum.Enum):
    """What happened at an :class:`EventRecord`."""

    TRIM_CONVERGED = "trim_converged"
    DAMPING_ZERO_CROSSING = "damping_zero_crossing"
    AMPLITUDE_LIMIT = "amplitude_limit"
    PARAMETER_CHANGE = "parameter_change"
    INTERRUPTED = "interrupted"
    INFO = "info"


SCENE_SLOT_TOLERANCE = 1e-6
"""A sample this close (in slots) before a slot boundary counts as on it: revolutions computed from time carry
rounding errors of either sign, and a sample meant for k/32 rev that lands at k/32 - 1e-15 must not fall into
the previous slot (which drops its frame and leaves the gaps uneven)."""


def scene_frame_indices(
    revolution: np.ndarray, frames_per_revolution: int | None, previous_slot: int | None
) -> tuple[np.ndarray, int | None]:
    """Which samples get a 3-D scene frame: the first sample in each ``1 / frames_per_revolution`` of a revolution.

    Slot k holds the samples with k <= revolution * frames_per_revolution + ``SCENE_SLOT_TOLERANCE`` < k + 1, so a
    run sampled at a multiple of the frame rate keeps exactly every (samples per slot)-th sample, evenly spaced,
    whatever the rounding of its revolution values. The 3-D scene is display data and the largest part of a
    recording; 32 frames per revolution (11.25 degrees of azimuth) replay smoothly while the signals keep every
    sample. ``None`` keeps every sample. ``previous_slot`` is the slot of the last frame of the previous block
    (``None`` before the first block); returns the indices and the slot to pass with the next block. A rotor at
    rest (constant revolution) gets a single frame.
    """
    count = int(np.asarray(revolution).shape[0])
    if frames_per_revolution is None:
        return np.arange(count), previous_slot
    slots = np.floor(np.asarray(revolution) * frames_per_revolution + SCENE_SLOT_TOLERANCE).astype(np.int64)
    keep = np.empty(count, dtype=bool)
    keep[0] = previous_slot is None or slots[0] != previous_slot
    keep[1:] = slots[1:] != slots[:-1]
    return np.flatnonzero(keep), int(slots[-1])


def check_frames_per_revolution(frames_per_revolution: object, path: object) -> int | None:
    """Validate the ``scene_frames_per_revolution`` argument of the writers."""
    if frames_per_revolution is None:
        return None
    if (isinstance(frames_per_revolution, bool) or not isinstance(frames_per_revolution, int)
            or frames_per_revolution < 1):
        raise RecordingError(
            f"scene_frames_per_revolution for {path} is {frames_per_revolution!r}: give an integer >= 1, "
            "or None to record the scene at every sample"
        )
    return frames_per_revolution


def _check_time_axis(time: np.ndarray, name: str) -> None:
    if time.size == 0:
        raise RecordingError(f"{name} is empty: give at least one time sample")
    if time[0] < 0.0:
        raise RecordingError(f"{name} starts at {time[0]} s: MCAP log times are unsigned, start at t >= 0")
    steps = np.diff(time_to_nanoseconds(time))
    if np.any(steps <= 0):
        index = int(np.argmax(steps <= 0))
        raise RecordingError(
            f"{name} is not strictly increasing at the nanosecond between samples {index} and {index + 1} "
            f"({time[index]!r} s, {time[index + 1]!r} s): give strictly increasing times at least 1 ns apart"
        )


def _check_revolution_axis(revolution: np.ndarray, time: np.ndarray, name: str) -> None:
    if revolution.shape != time.shape:
        raise RecordingError(f"{name} has {revolution.shape} samples but time has {time.shape}: give one per sample")
    if np.any(np.diff(revolution) < 0.0):
        index = int(np.argmax(np.diff(revolution) < 0.0))
        raise RecordingError(f"{name} decreases after sample {index}: give the cumulative rotor revolutions")


@dataclass(frozen=True)
class SignalSpec:
    """The name and unit of one recorded signal, e.g. ``SignalSpec("wing_tip/x_h", "m")``."""

    path: str
    unit: str

    def __post_init__(self) -> None:
        if not isinstance(self.path, str) or SIGNAL_PATH_PATTERN.fullmatch(self.path) is None:
            raise RecordingError(
                f"signal path {self.path!r} is not valid: use '/'-separated ASCII identifiers such as 'wing_tip/x_h'"
            )
        if self.path.split("/")[0] in RESERVED_SIGNAL_ROOTS:
            raise RecordingError(
                f"signal path {self.path!r} starts with a reserved name {RESERVED_SIGNAL_ROOTS}: rename the signal"
            )
        check_text(self.unit, f"unit of signal {self.path!r}", ascii_only=True)


@dataclass(frozen=True, eq=False)
class TimeSignal:
    """One scalar signal over the recorded samples: ``values[i]`` [``unit``] at ``time[i]``."""

    path: str
    unit: str
    values: np.ndarray

    def __post_init__(self) -> None:
        SignalSpec(self.path, self.unit)
        object.__setattr__(
            self, "values", readonly_float_array(self.values, f"signal {self.path!r} values", "(T,)", 1)
        )

    @property
    def spec(self) -> SignalSpec:
        return SignalSpec(self.path, self.unit)


@dataclass(frozen=True)
class SceneShape:
    """Point counts of the scene polylines; fixed for a whole recording."""

    wing_points: int
    blade_count: int
    blade_points: int

    def __post_init__(self) -> None:
        for name in ("wing_points", "blade_points"):
            if getattr(self, name) < 2:
                raise RecordingError(f"scene {name} is {getattr(self, name)}: a polyline needs at least 2 points")
        if self.blade_count < 1:
            raise RecordingError(f"scene blade_count is {self.blade_count}: give at least one blade")


def check_start_time(value: object) -> int:
    """The wall-clock start of a run: integer nanoseconds since 1970-01-01 UTC, >= 0."""
    if isinstance(value, bool) or not isinstance(value, int) or value < 0:
        raise RecordingError(f"start_time_unix_nanoseconds is {value!r}: give the run's start as integer "
                             "nanoseconds since 1970-01-01 UTC (time.time_ns())")
    return value


def check_display_factor(value: object, name: str) -> float:
    """A display magnification factor: finite and > 0 (1.0 = true scale)."""
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value) or value <= 0:
        raise RecordingError(f"{name} is {value!r}: give a finite factor > 0 (1.0 = true scale)")
    return float(value)


@dataclass(frozen=True)
class ParameterTimeline:
    """A second timeline made from a signal that rises through the run, e.g. the inflow ratio of a ramp.

    Rerun timelines are integers: sample i is at ``round(signal_i * steps_per_unit)`` on the sequence timeline
    ``name`` (the inflow ratio in steps of 1e-4: 11800 = lambda 1.18). Selecting it in the viewer's time panel puts
    the parameter on the x axis of every time-series view (the predicted and identified damping then read as the
    paper's damping-versus-inflow figures).
    """

    name: str
    signal_path: str
    steps_per_unit: int

    def __post_init__(self) -> None:
        if not isinstance(self.name, str) or SIGNAL_PATH_PATTERN.fullmatch(self.name) is None or "/" in self.name:
            raise RecordingError(f"parameter timeline name {self.name!r}: give one ASCII identifier")
        if self.name in RESERVED_SIGNAL_ROOTS:
            raise RecordingError(f"parameter timeline name {self.name!r} is reserved: choose another")
        if isinstance(self.steps_per_unit, bool) or not isinstance(self.steps_per_unit, int) or self.steps_per_unit < 1:
            raise RecordingError(f"parameter timeline steps_per_unit {self.steps_per_unit!r}: give an integer >= 1")

    def sequence(self, values: np.ndarray) -> np.ndarray:
        """Timeline positions (int64) of the signal ``values``."""
        return np.rint(np.asarray(values, dtype=np.float64) * self.steps_per_unit).astype(np.int64)


@dataclass(frozen=True, eq=False)
class SceneSeries:
    """Deformed geometry per time sample, in metres, world frame.

    wing_line: (T, k_w, 3) wing elastic-axis points, root to tip.
    wing_leading_edge, wing_trailing_edge: (T, k_w, 3) the wing planform's edges at the same stations (the
    section pitched by the wing torsion), drawn as the wing surface.
    pylon_line: (T, 2, 3) wing tip to hub.
    hub: (T, 3) hub centre.
    hub_orientation: (T, 4) unit quaternion (x, y, z, w) of the rotating hub frame relative to the world frame.
    blade_lines: (T, n_blades, k_b, 3) blade elastic-axis points, root to tip.
    deflection_scale: the wing and pylon deflections (so also the hub's motion) in the points above are already
    multiplied by this factor [-].
    blade_deflection_scale: the same for the blade and hub-flap (teeter, coning) deflections [-].
    frame_convention: text that defines the world frame axes (stated in every recording).
    """

    wing_line: np.ndarray
    wing_leading_edge: np.ndarray
    wing_trailing_edge: np.ndarray
    pylon_line: np.ndarray
    hub: np.ndarray
    hub_orientation: np.ndarray
    blade_lines: np.ndarray
    deflection_scale: float
    blade_deflection_scale: float
    frame_convention: str

    def __post_init__(self) -> None:
        wing = readonly_float_array(self.wing_line, "scene wing_line", "(T, k_w, 3)", 3)
        leading = readonly_float_array(self.wing_leading_edge, "scene wing_leading_edge", "(T, k_w, 3)", 3)
        trailing = readonly_float_array(self.wing_trailing_edge, "scene wing_trailing_edge", "(T, k_w, 3)", 3)
        pylon = readonly_float_array(self.pylon_line, "scene pylon_line", "(T, 2, 3)", 3)
        hub = readonly_float_array(self.hub, "scene hub", "(T, 3)", 2)
        orientation = readonly_float_array(self.hub_orientation, "scene hub_orientation", "(T, 4)", 2)
        blades = readonly_float_array(self.blade_lines, "scene blade_lines", "(T, n_blades, k_b, 3)", 4)
        samples = wing.shape[0]
        expected = {
            "wing_line": (wing, (samples, wing.shape[1], 3)),
            "wing_leading_edge": (leading, (samples, wing.shape[1], 3)),
            "wing_trailing_edge": (trailing, (samples, wing.shape[1], 3)),
            "pylon_line": (pylon, (samples, 2, 3)),
            "hub": (hub, (samples, 3)),
            "hub_orientation": (orientation, (samples, 4)),
            "blade_lines": (blades, (samples, blades.shape[1], blades.shape[2], 3)),
        }
        for name, (array, shape) in expected.items():
            if array.shape != shape:
                raise RecordingError(f"scene {name} has shape {array.shape}, expected {shape} (T={samples})")
        norms = np.linalg.norm(orientation, axis=1)
        if np.any(np.abs(norms - 1.0) > UNIT_QUATERNION_TOLERANCE):
            index = int(np.argmax(np.abs(norms - 1.0)))
            raise RecordingError(f"scene hub_orientation[{index}] has norm {norms[index]}: give unit quaternions")
        for name in ("deflection_scale", "blade_deflection_scale"):
            object.__setattr__(self, name, check_display_factor(getattr(self, name), f"scene {name}"))
        check_text(self.frame_convention, "scene frame_convention", ascii_only=False)
        SceneShape(wing.shape[1], blades.shape[1], blades.shape[2])
        for name, array in (("wing_line", wing), ("wing_leading_edge", leading), ("wing_trailing_edge", trailing),
                            ("pylon_line", pylon), ("hub", hub), ("hub_orientation", orientation),
                            ("blade_lines", blades)):
            object.__setattr__(self, name, array)

    @property
    def sample_count(self) -> int:
        return int(self.wing_line.shape[0])

    @property
    def shape(self) -> SceneShape:
        return SceneShape(self.wing_line.shape[1], self.blade_lines.shape[1], self.blade_lines.shape[2])

    def select(self, start: int, stop: int) -> SceneSeries:
        """The samples ``start:stop``."""
        return SceneSeries(
            wing_line=self.wing_line[start:stop],
            wing_leading_edge=self.wing_leading_edge[start:stop],
            wing_trailing_edge=self.wing_trailing_edge[start:stop],
            pylon_line=self.pylon_line[start:stop],
            hub=self.hub[start:stop],
            hub_orientation=self.hub_orientation[start:stop],
            blade_lines=self.blade_lines[start:stop],
            deflection_scale=self.deflection_scale,
            blade_deflection_scale=self.blade_deflection_scale,
            frame_convention=self.frame_convention,
        )


@dataclass(frozen=True)
class EventRecord:
    """Something that happened during the run at ``time`` [s]."""

    time: float
    kind: EventKind
    text: str

    def __post_init__(self) -> None:
        if isinstance(self.time, bool) or not isinstance(self.time, (int, float)) or not math.isfinite(self.time):
            raise RecordingError(f"event time {self.time!r} is not a finite number of seconds")
        if not isinstance(self.kind, EventKind):
            raise RecordingError(
                f"event kind {self.kind!r} is not an EventKind: use one of {[k.name for k in EventKind]}"
            )
        if not isinstance(self.text, str):
            raise RecordingError(f"event text {self.text!r} is not a string")
        object.__setattr__(self, "time", float(self.time))


def _check_metadata(metadata: object) -> tuple[tuple[str, str], ...]:
    if not isinstance(metadata, tuple):
        raise RecordingError(f"metadata is a {type(metadata).__name__}: give a tuple of (key, value) string pairs")
    keys: set[str] = set()
    for pair in metadata:
        if not (isinstance(pair, tuple) and len(pair) == 2 and all(isinstance(item, str) for item in pair)):
            raise RecordingError(f"metadata entry {pair!r} is not a (key, value) pair of strings")
        key = check_text(pair[0], "metadata key", ascii_only=True)
        if key in keys:
            raise RecordingError(f"metadata key {key!r} appears twice: give each key once")
        keys.add(key)
    return metadata


def check_final_metadata(metadata: tuple[tuple[str, str], ...],
                         final_metadata: tuple[tuple[str, str], ...]) -> tuple[tuple[str, str], ...]:
    """The header's metadata followed by the pairs known only when a recorder closes; keys must stay unique."""
    return _check_metadata(tuple(metadata) + tuple(final_metadata))


def _check_config_toml(config_toml: object) -> str:
    if not isinstance(config_toml, str):
        raise RecordingError(f"config_toml is a {type(config_toml).__name__}: give the run's configuration TOML text")
    try:
        tomllib.loads(config_toml)
    except tomllib.TOMLDecodeError as error:
        raise RecordingError(
            f"config_toml is not valid TOML ({error}): give the text of the run's config file"
        ) from error
    return config_toml


def _check_signal_specs(specs: tuple[SignalSpec, ...]) -> None:
    if not specs:
        raise RecordingError("no signals: give at least one TimeSignal")
    paths = [spec.path for spec in specs]
    seen: set[str] = set()
    for path in paths:
        if path in seen:
            raise RecordingError(f"signal path {path!r} appears twice: give each signal once")
        seen.add(path)
    for path in paths:
        for other in paths:
            if other.startswith(path + "/"):
                raise RecordingError(
                    f"signal path {path!r} is a prefix of {other!r}: a path cannot be both a signal and a group"
                )


@dataclass(frozen=True)
class RecordingHeader:
    """The static parts of a recording, written once when a streaming recorder opens."""

    application_id: str
    signals: tuple[SignalSpec, ...]
    scene_shape: SceneShape
    deflection_scale: float
    blade_deflection_scale: float
    frame_convention: str
    config_toml: str
    metadata: tuple[tuple[str, str], ...]
    start_time_unix_nanoseconds: int
    seconds_per_revolution: float
    analysis: tuple[AnalysisSpec, ...] = ()
    parameter_timeline: ParameterTimeline | None = None
    analysis_ranges: tuple[AnalysisViewRange, ...] = ()

    def __post_init__(self) -> None:
        if not isinstance(self.application_id, str) or APPLICATION_ID_PATTERN.fullmatch(self.application_id) is None:
            raise RecordingError(
                f"application_id {self.application_id!r} is not valid: use ASCII letters, digits, '_', '.', '-'"
            )
        if not isinstance(self.signals, tuple) or not all(isinstance(s, SignalSpec) for s in self.signals):
            raise RecordingError("header signals must be a tuple of SignalSpec")
        _check_signal_specs(self.signals)
        if not isinstance(self.scene_shape, SceneShape):
            raise RecordingError("header scene_shape must be a SceneShape")
        for name in ("deflection_scale", "blade_deflection_scale"):
            if not isinstance(getattr(self, name), float):
                raise RecordingError(f"header {name} is {getattr(self, name)!r}: give a finite float > 0")
            check_display_factor(getattr(self, name), f"header {name}")
        check_start_time(self.start_time_unix_nanoseconds)
        check_display_factor(self.seconds_per_revolution, "header seconds_per_revolution")
        check_analysis_specs(self.analysis)
        if not isinstance(self.analysis_ranges, tuple) or not all(
                isinstance(view_range, AnalysisViewRange) for view_range in self.analysis_ranges):
            raise RecordingError("header analysis_ranges must be a tuple of AnalysisViewRange")
        if self.parameter_timeline is not None:
            if not isinstance(self.parameter_timeline, ParameterTimeline):
                raise RecordingError("header parameter_timeline must be a ParameterTimeline or None")
            if self.parameter_timeline.signal_path not in [spec.path for spec in self.signals]:
                raise RecordingError(
                    f"parameter timeline {self.parameter_timeline.name!r} follows the signal "
                    f"{self.parameter_timeline.signal_path!r}, which the recording does not have")
        check_text(self.frame_convention, "header frame_convention", ascii_only=False)
        _check_config_toml(self.config_toml)
        _check_metadata(self.metadata)


@dataclass(frozen=True, eq=False)
class RecordingBlock:
    """Consecutive time samples appended to a streaming recorder.

    time: (T,) [s]; revolution: (T,) cumulative rotor revolutions [rev]; signals in the header's order;
    events: those after the previous block's last sample and at or before this block's last sample
    (``time[-1]``); the recorders check the lower bound. analysis: points of the header's derived series that became
    known with this block, at times up to ``time[-1]`` (they may lie before the block: an estimate is placed at the
    centre of the window it was computed from).
    """

    time: np.ndarray
    revolution: np.ndarray
    signals: tuple[TimeSignal, ...]
    scene: SceneSeries
    events: tuple[EventRecord, ...] = ()
    analysis: tuple[AnalysisPoints, ...] = ()

    def __post_init__(self) -> None:
        time = readonly_float_array(self.time, "block time", "(T,)", 1)
        _check_time_axis(time, "block time")
        revolution = readonly_float_array(self.revolution, "block revolution", "(T,)", 1)
        _check_revolution_axis(revolution, time, "block revolution")
        if not isinstance(self.signals, tuple) or not all(isinstance(s, TimeSignal) for s in self.signals):
            raise RecordingError("block signals must be a tuple of TimeSignal")
        for signal in self.signals:
            if signal.values.shape != time.shape:
                raise RecordingError(
                    f"signal {signal.path!r} has {signal.values.shape[0]} samples but time has {time.shape[0]}: "
                    "give one value per time sample"
                )
        if not isinstance(self.scene, SceneSeries):
            raise RecordingError("block scene must be a SceneSeries")
        if self.scene.sample_count != time.shape[0]:
            raise RecordingError(
                f"scene has {self.scene.sample_count} samples but time has {time.shape[0]}: give one per sample"
            )
        if not isinstance(self.events, tuple) or not all(isinstance(e, EventRecord) for e in self.events):
            raise RecordingError("block events must be a tuple of EventRecord")
        for event in self.events:
            if event.time > time[-1]:
                raise RecordingError(
                    f"event {event.kind.value} at {event.time} s is after the block's last sample ({time[-1]} s): "
                    "append each event with the first block that reaches its time"
                )
        if not isinstance(self.analysis, tuple) or not all(isinstance(a, AnalysisPoints) for a in self.analysis):
            raise RecordingError("block analysis must be a tuple of AnalysisPoints")
        for points in self.analysis:
            if points.count and points.time[-1] > time[-1] + 0.5 / NANOSECONDS_PER_SECOND:
                raise RecordingError(
                    f"analysis series {points.path!r} has a point at {points.time[-1]} s, after the block's last "
                    f"sample ({time[-1]} s): append each point with the first block that reaches its time")
        object.__setattr__(self, "time", time)
        object.__setattr__(self, "revolution", revolution)

    @property
    def sample_count(self) -> int:
        return int(self.time.shape[0])

    def check_follows(self, previous_last_time_nanoseconds: int | None, path: object) -> None:
        """Raise RecordingError unless this block (samples and events) comes after the last sample recorded so far
        (``None``: nothing recorded yet) in the recording ``path``."""
        first = int(time_to_nanoseconds(self.time[:1])[0])
        if previous_last_time_nanoseconds is not None and first <= previous_last_time_nanoseconds:
            raise RecordingError(
                f"block for {path} starts at {self.time[0]} s, not after the last recorded sample "
                f"({previous_last_time_nanoseconds / NANOSECONDS_PER_SECOND} s): "
                "append consecutive blocks in time order"
            )
        lower = previous_last_time_nanoseconds if previous_last_time_nanoseconds is not None else first - 1
        for event in self.events:
            if int(time_to_nanoseconds(np.array([event.time]))[0]) <= lower:
                raise RecordingError(
                    f"event {event.kind.value} at {event.time} s for {path} is not after the last recorded sample: "
                    "append each event with the first block that reaches its time"
                )

    def check_matches(self, header: RecordingHeader) -> None:
        """Raise RecordingError unless this block has the header's signals, scene shape and scene convention."""
        specs = tuple(signal.spec for signal in self.signals)
        if specs != header.signals:
            raise RecordingError(
                f"block signals {[f'{s.path} [{s.unit}]' for s in specs]} differ from the recording's "
                f"{[f'{s.path} [{s.unit}]' for s in header.signals]}: give the same signals, in the same order"
            )
        if self.scene.shape != header.scene_shape:
            raise RecordingError(
                f"block scene shape {self.scene.shape} differs from the recording's {header.scene_shape}"
            )
        if (self.scene.deflection_scale, self.scene.blade_deflection_scale, self.scene.frame_convention) != (
            header.deflection_scale, header.blade_deflection_scale, header.frame_convention
        ):
            raise RecordingError(
                "block scene deflection scales/frame_convention differ from the recording's: keep them for the whole "
                "run"
            )
        declared = {spec.path for spec in header.analysis}
        for points in self.analysis:
            if points.path not in declared:
                raise RecordingError(
                    f"block analysis series {points.path!r} is not declared in the recording's header "
                    f"({sorted(declared)}): declare every derived series when the recorder opens")


@dataclass(frozen=True, eq=False)
class RecordingData:
    """A whole recorded run: the input of ``write_rrd`` and ``write_mcap``.

    time: (T,) [s], strictly increasing, t >= 0; revolution: (T,) cumulative rotor revolutions [rev];
    config_toml: the run's configuration file text; metadata: (key, value) pairs such as model, inflow ratio,
    package versions; start_time_unix_nanoseconds: the run's wall-clock start; seconds_per_revolution: the rotor's
    period [s] (the viewer's follow-the-cursor views span a few of them); analysis_specs and analysis: the
    derived series and their points over the whole run (``viz.recording_analysis``); parameter_timeline: a second
    timeline from a signal (see :class:`ParameterTimeline`), or None.
    """

    application_id: str
    time: np.ndarray
    revolution: np.ndarray
    signals: tuple[TimeSignal, ...]
    scene: SceneSeries
    events: tuple[EventRecord, ...]
    config_toml: str
    metadata: tuple[tuple[str, str], ...]
    start_time_unix_nanoseconds: int
    seconds_per_revolution: float
    analysis_specs: tuple[AnalysisSpec, ...] = ()
    analysis: tuple[AnalysisPoints, ...] = ()
    parameter_timeline: ParameterTimeline | None = None
    header: RecordingHeader = field(init=False, repr=False)

    def __post_init__(self) -> None:
        block = RecordingBlock(self.time, self.revolution, self.signals, self.scene)
        if not isinstance(self.events, tuple) or not all(isinstance(e, EventRecord) for e in self.events):
            raise RecordingError("events must be a tuple of EventRecord")
        header = RecordingHeader(
            application_id=self.application_id,
            signals=tuple(signal.spec for signal in self.signals),
            scene_shape=self.scene.shape,
            deflection_scale=self.scene.deflection_scale,
            blade_deflection_scale=self.scene.blade_deflection_scale,
            frame_convention=self.scene.frame_convention,
            config_toml=self.config_toml,
            metadata=self.metadata,
            start_time_unix_nanoseconds=self.start_time_unix_nanoseconds,
            seconds_per_revolution=self.seconds_per_revolution,
            analysis=self.analysis_specs,
            parameter_timeline=self.parameter_timeline,
        )
        if not isinstance(self.analysis, tuple) or not all(isinstance(a, AnalysisPoints) for a in self.analysis):
            raise RecordingError("analysis must be a tuple of AnalysisPoints")
        for event in self.events:
            if not block.time[0] <= event.time <= block.time[-1]:
                raise RecordingError(
                    f"event {event.kind.value} at {event.time} s is outside the recorded time "
                    f"({block.time[0]} s to {block.time[-1]} s): record only events within it"
                )
        object.__setattr__(self, "time", block.time)
        object.__setattr__(self, "revolution", block.revolution)
        object.__setattr__(self, "header", header)

    @property
    def sample_count(self) -> int:
        return int(self.time.shape[0])

    def block(self, start: int, stop: int) -> RecordingBlock:
        """Samples ``start:stop`` with the events in ``(time[start - 1], time[stop - 1]]`` (first block: from 0)."""
        if not 0 <= start < stop <= self.sample_count:
            raise RecordingError(f"block {start}:{stop} is outside the {self.sample_count} samples of the recording")
        end = self.time[stop - 1]
        events = tuple(
            event for event in self.events
            if event.time <= end and (start == 0 or event.time > self.time[start - 1])
        )
        analysis = []
        for points in self.analysis:
            after_previous = points.time > self.time[start - 1] if start > 0 else np.ones(points.count, dtype=bool)
            last_block = stop == self.sample_count
            selected = after_previous & ((points.time <= end) | last_block)
            if np.any(selected):
                analysis.append(AnalysisPoints(points.path, points.time[selected], points.values[selected]))
        return RecordingBlock(
            time=self.time[start:stop],
            revolution=self.revolution[start:stop],
            signals=tuple(TimeSignal(s.path, s.unit, s.values[start:stop]) for s in self.signals),
            scene=self.scene.select(start, stop),
            events=events,
            analysis=tuple(analysis),
        )

    def blocks(self, samples_per_block: int) -> tuple[RecordingBlock, ...]:
        """The whole run as consecutive blocks of at most ``samples_per_block`` samples."""
        if samples_per_block < 1:
            raise RecordingError(f"samples_per_block is {samples_per_block}: give at least 1")
        return tuple(
            self.block(start, min(start + samples_per_block, self.sample_count))
            for start in range(0, self.sample_count, samples_per_block)
        )


@dataclass(frozen=True, eq=False)
class RecordedSignals:
    """What the readers give back for re-analysis (the scene is left out).

    time_nanoseconds: (T,) int64 simulation time as stored (see :func:`time_to_nanoseconds`; an MCAP log time less
    the run's start); time: (T,) [s] the same, as float; revolution: (T,) [rev] and signal values exactly as written
    (both formats store them as float64); events sorted by time, their times rounded to the nanosecond; config_toml
    and metadata exactly as written; the derived series (``analysis``), the display factors and the run's
    wall-clock start.
    """

    application_id: str
    time_nanoseconds: np.ndarray
    time: np.ndarray
    revolution: np.ndarray
    signals: tuple[TimeSignal, ...]
    events: tuple[EventRecord, ...]
    config_toml: str
    metadata: tuple[tuple[str, str], ...]
    deflection_scale: float
    blade_deflection_scale: float
    frame_convention: str
    start_time_unix_nanoseconds: int
    analysis: tuple[AnalysisSeries, ...] = ()

    def analysis_series(self, path: str) -> AnalysisSeries:
        """The derived series with this path; RecordingError if there is none."""
        for series in self.analysis:
            if series.spec.path == path:
                return series
        raise RecordingError(f"no analysis series {path!r} in the recording: choose one of "
                             f"{[series.spec.path for series in self.analysis]}")

    def signal(self, path: str) -> TimeSignal:
        """The signal with this path; RecordingError if there is none."""
        for signal in self.signals:
            if signal.path == path:
                return signal
        raise RecordingError(f"no signal {path!r} in the recording: choose one of {[s.path for s in self.signals]}")
