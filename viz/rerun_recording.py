"""Flutter-onset recordings as Rerun .rrd files: the streaming writer and the one-shot writer.

Layout (entity paths in ``viz.rerun_layout``):

- timelines ``sim_time`` (duration, integer ns), ``revolution`` (sequence: completed revolutions, floor) and, for a
  ramp, the parameter timeline ``inflow_ratio_x1e4`` (``viz.recording_data.ParameterTimeline``);
- ``/signals/<group>``: one multi-series ``Scalars`` entity per signal group (float64, exact), ``SeriesLines``
  names ``"<path> [<unit>]"`` and colours, static ``signal_paths`` and ``units`` components;
- ``/analysis/<path>``: one ``Scalars`` entity per derived series (prediction lines, identified points, growth),
  with ``SeriesLines`` or ``SeriesPoints`` styles and static ``label``/``unit`` components;
- ``/rotor_revolutions``: the exact cumulative revolutions [rev] as a scalar;
- ``/scene/...``: the 3-D whirl picture (``viz.rerun_scene``), by default 32 frames per revolution;
- ``/events/<kind>`` ``TextLog``; ``/run/config_toml`` the run's config as ``TextDocument``; ``/run/scene_note``;
- recording properties: format, signal order, display factors, start time, frame convention, metadata pairs and
  SHA-256 digests of the signals, the scene and the derived series (the .rrd format has no checksums; the reader,
  ``viz.rerun_reader``, checks them).

Everything is sent in bulk (``send_columns``), one call per entity and block, straight to the file: memory does not
grow with the run except for the parameter timeline's (time, value) pairs (16 bytes per sample), kept to place
derived points that lie before the current block. Files are reproducible in content (``rerun rrd compare`` passes
between two writes of the same data: fixed recording id, no log time) but not byte for byte: rerun 0.41 stamps
every chunk and store-info message with a fresh time-based id, which its API cannot fix.
"""

from __future__ import annotations

import hashlib
import os
import uuid
from pathlib import Path

import numpy as np
import pyarrow as pa
import rerun as rr
import rerun.blueprint as rrb

from viz import rerun_layout as layout
from viz.blueprint import default_blueprint
from viz.errors import RecordingError
from viz.output_file import PendingOutputFile
from viz.recorder_exit import FinishOnExit
from viz.recording_analysis import SeriesStyle
from viz.recording_data import (
    DEFAULT_SCENE_FRAMES_PER_REVOLUTION,
    EventKind,
    EventRecord,
    RecordingBlock,
    RecordingData,
    RecordingHeader,
    check_final_metadata,
    check_frames_per_revolution,
    time_to_nanoseconds,
)
from viz.recording_digest import AnalysisDigest, SignalDigest
from viz.rerun_scene import RerunSceneWriter

SERIES_COLOURS = (
    (31, 119, 180), (255, 127, 14), (44, 160, 44), (214, 39, 40), (148, 103, 189),
    (140, 86, 75), (227, 119, 194), (127, 127, 127), (188, 189, 34), (23, 190, 207),
)
"""Colours of the series within one time-series view (cycled)."""
ANALYSIS_POINT_SIZE_UI_POINTS = 3.0
CRITICAL_POINT_SIZE_UI_POINTS = 9.0

WARNING_EVENT_KINDS = (EventKind.DAMPING_ZERO_CROSSING, EventKind.AMPLITUDE_LIMIT, EventKind.INTERRUPTED)


def _recording_id(seed: str) -> str:
    return str(uuid.UUID(bytes=hashlib.sha256(seed.encode()).digest()[:16], version=5))


def recording_id_for_header(header: RecordingHeader) -> str:
    """Recording id derived from the static parts only (streaming: the samples are not known yet)."""
    return _recording_id(repr(header))


def recording_id_for_data(data: RecordingData) -> str:
    """Recording id derived from the whole content: same data, same id."""
    digest = SignalDigest(data.header.signals, data.config_toml)
    digest.update(time_to_nanoseconds(data.time), data.revolution, [s.values for s in data.signals])
    return _recording_id(f"{data.header!r}\0{digest.hexdigest(data.metadata)}")


def _scene_note(header: RecordingHeader) -> str:
    return (
        "# Whirl picture\n\n"
        f"**Wing and pylon deflections are magnified by {header.deflection_scale:g}, blade and teeter deflections "
        f"by {header.blade_deflection_scale:g}** (rigid-body positions and the rotor azimuth are true scale). "
        "The red line is the hub's path over the last revolutions: the whirl orbit.\n\n"
        f"Frame convention: {header.frame_convention}\n\n"
        "Entities: `/scene/airframe` = wing elastic axis and pylon (wing tip to hub), `/scene/wing_surface` = the "
        "deformed wing planform, `/scene/nacelle` = nacelle (a drawing with the XV-15's proportions), "
        "`/scene/blades` = blade elastic axes (blade 1 first), `/scene/hub_frame` = rotating hub frame with the "
        "spinner, `/scene/hub_trail` = hub orbit. Units: metres, seconds, radians; each signal's unit is in its "
        "series name.\n"
    )


def _colour(rank: int) -> tuple[int, int, int]:
    return SERIES_COLOURS[rank % len(SERIES_COLOURS)]


class RrdRecorder(FinishOnExit):
    """Stream a recording to ``path`` (.rrd) block by block; a context manager.

    Opening writes the static parts (blueprint, config, metadata, styles). :meth:`append` adds consecutive samples.
    Leaving the ``with`` block finishes the file (footer) and renames it into place; if the body raised (also
    KeyboardInterrupt), an ``interrupted`` event is logged, the samples so far are kept in a valid file under
    ``path``, and the exception propagates.

    scene_frames_per_revolution: 3-D scene frames kept per rotor revolution (``None``: every sample), see
    ``viz.recording_data.scene_frame_indices``.
    """

    def __init__(
        self,
        path: str | os.PathLike[str],
        header: RecordingHeader,
        *,
        force: bool = False,
        blueprint: rrb.BlueprintLike | None = None,
        recording_id: str | None = None,
        scene_frames_per_revolution: int | None = DEFAULT_SCENE_FRAMES_PER_REVOLUTION,
    ) -> None:
        if not isinstance(header, RecordingHeader):
            raise RecordingError(f"RrdRecorder for {path} needs a RecordingHeader, got {type(header).__name__}")
        self.header = header
        self.recording_id = recording_id if recording_id is not None else recording_id_for_header(header)
        self.scene_frames_per_revolution = check_frames_per_revolution(scene_frames_per_revolution, path)
        self._groups = layout.grouped_signals(header.signals)
        self._digest = SignalDigest(header.signals, header.config_toml)
        self._analysis_digest = AnalysisDigest(header.analysis)
        self._analysis_last = {spec.path: -1 for spec in header.analysis}
        self._analysis_counts = {spec.path: 0 for spec in header.analysis}
        timeline = header.parameter_timeline
        self._parameter_index = (None if timeline is None else
                                 [spec.path for spec in header.signals].index(timeline.signal_path))
        self._parameter_times = np.zeros(0, dtype=np.int64)
        self._parameter_values = np.zeros(0)
        self._last_time_nanoseconds: int | None = None
        self._last_time = 0.0
        self._last_revolution = 0.0
        self._samples = 0
        self._events = 0
        self._closed = False
        self._output = PendingOutputFile(path, force=force)
        try:
            self._stream = rr.RecordingStream(header.application_id, recording_id=self.recording_id,
                                              send_properties=False)
            self._stream.set_log_time_enabled(False)
            self._stream.set_log_tick_enabled(False)
            self._stream.save(self._output.temporary,
                              default_blueprint=blueprint if blueprint is not None else default_blueprint(header))
            self._scene = RerunSceneWriter(self._stream, header, self.scene_frames_per_revolution,
                                           self._frame_indexes)
            self._log_static_parts()
        except BaseException:
            self._output.discard()
            raise

    @property
    def path(self) -> Path:
        return self._output.target

    @property
    def sample_count(self) -> int:
        return self._samples

    def _record_interruption(self, event: EventRecord) -> None:
        self._log_events((event,), np.array([self._last_time]), np.array([self._last_revolution]))
        self._events += 1

    def _log_static_parts(self) -> None:
        header, stream = self.header, self._stream
        stream.send_recording_name(header.application_id)
        timeline = header.parameter_timeline
        stream.send_property(layout.FORMAT_PROPERTY, rr.AnyValues(
            format=layout.FORMAT_NAME,
            version=layout.FORMAT_VERSION,
            signal_paths=[spec.path for spec in header.signals],
            deflection_scale=header.deflection_scale,
            blade_deflection_scale=header.blade_deflection_scale,
            frame_convention=header.frame_convention,
            start_time_unix_nanoseconds=header.start_time_unix_nanoseconds,
            seconds_per_revolution=header.seconds_per_revolution,
            analysis_paths=[spec.path for spec in header.analysis],
            parameter_timeline=[] if timeline is None else [timeline.name, timeline.signal_path,
                                                            str(timeline.steps_per_unit)],
        ))
        self._send_metadata(header.metadata)
        stream.log(layout.CONFIG_ENTITY, rr.TextDocument(header.config_toml, media_type=rr.MediaType.TEXT),
                   static=True)
        stream.log(layout.SCENE_NOTE_ENTITY, rr.TextDocument(_scene_note(header), media_type=rr.MediaType.MARKDOWN),
                   static=True)
        for group, members in self._groups:
            specs = [header.signals[index] for index in members]
            stream.log(
                group.entity,
                rr.SeriesLines(names=[f"{spec.path} [{spec.unit}]" for spec in specs],
                               colors=[_colour(rank) for rank in range(len(specs))]),
                rr.AnyValues(**{
                    layout.SIGNAL_PATHS_COMPONENT: [spec.path for spec in specs],
                    layout.UNITS_COMPONENT: [spec.unit for spec in specs],
                }),
                static=True,
            )
        self._log_analysis_styles()
        stream.log(layout.REVOLUTION_ENTITY, rr.SeriesLines(names="rotor revolutions [rev]"),
                   rr.AnyValues(**{layout.UNITS_COMPONENT: ["rev"]}), static=True)
        self._scene.log_static()

    def _send_metadata(self, metadata: tuple[tuple[str, str], ...]) -> None:
        self._stream.send_property(layout.METADATA_PROPERTY, rr.AnyValues(
            keys=pa.array([key for key, _ in metadata], type=pa.string()),
            values=pa.array([value for _, value in metadata], type=pa.string()),
        ))

    def _log_analysis_styles(self) -> None:
        """One colour per mode (or channel) in every analysis view, so a mode's line, points and cross match."""
        keys = []
        for spec in self.header.analysis:
            key = spec.path.split("/")[-1]
            if key not in keys:
                keys.append(key)
        for spec in self.header.analysis:
            colour = _colour(keys.index(spec.path.split("/")[-1]))
            name = f"{spec.label} [{spec.unit}]"
            if spec.style is SeriesStyle.LINE:
                style = rr.SeriesLines(names=name, colors=colour)
            else:
                critical = spec.path.split("/")[1] == "critical"
                style = rr.SeriesPoints(
                    names=name, colors=colour, markers="cross" if critical else "circle",
                    marker_sizes=CRITICAL_POINT_SIZE_UI_POINTS if critical else ANALYSIS_POINT_SIZE_UI_POINTS)
            self._stream.log(layout.analysis_entity(spec.path), style, rr.AnyValues(**{
                layout.UNITS_COMPONENT: [spec.unit], "label": [spec.label]}), static=True)

    def _parameter_at(self, time_nanoseconds: np.ndarray) -> np.ndarray:
        return np.interp(time_nanoseconds, self._parameter_times, self._parameter_values)

    def _indexes(self, time_nanoseconds: np.ndarray, revolution: np.ndarray,
                 parameter: np.ndarray | None) -> list[rr.TimeColumn]:
        columns = [
            rr.TimeColumn(layout.SIM_TIME_TIMELINE, duration=time_nanoseconds.astype("timedelta64[ns]")),
            rr.TimeColumn(layout.REVOLUTION_TIMELINE, sequence=np.floor(revolution).astype(np.int64)),
        ]
        if parameter is not None and self.header.parameter_timeline is not None:
            columns.append(rr.TimeColumn(self.header.parameter_timeline.name,
                                         sequence=self.header.parameter_timeline.sequence(parameter)))
        return columns

    def _frame_indexes(self, time_nanoseconds: np.ndarray, revolution: np.ndarray, frames: np.ndarray):
        parameter = None if self._parameter_index is None else self._block_parameter[frames]
        return self._indexes(time_nanoseconds, revolution, parameter)

    def append(self, block: RecordingBlock) -> None:
        """Record the consecutive samples of ``block`` (bulk: one ``send_columns`` per entity)."""
        if self._closed:
            raise RecordingError(f"{self.path} is already finished: open a new RrdRecorder to record more")
        if not isinstance(block, RecordingBlock):
            raise RecordingError(f"append to {self.path} needs a RecordingBlock, got {type(block).__name__}")
        block.check_matches(self.header)
        block.check_follows(self._last_time_nanoseconds, self.path)
        for points in block.analysis:
            if points.count and int(time_to_nanoseconds(points.time[:1])[0]) <= self._analysis_last[points.path]:
                raise RecordingError(f"analysis series {points.path!r} for {self.path}: points must come after the "
                                     "series' earlier points; append them in time order")
        time_nanoseconds = time_to_nanoseconds(block.time)
        self._block_parameter = (None if self._parameter_index is None
                                 else block.signals[self._parameter_index].values)
        if self._block_parameter is not None:
            self._parameter_times = np.concatenate([self._parameter_times, time_nanoseconds])
            self._parameter_values = np.concatenate([self._parameter_values, self._block_parameter])
        indexes = self._indexes(time_nanoseconds, block.revolution, self._block_parameter)
        stream = self._stream
        for group, members in self._groups:
            values = np.stack([block.signals[index].values for index in members], axis=1)
            stream.send_columns(group.entity, indexes=indexes, columns=rr.Scalars.columns(
                scalars=values.reshape(-1)).partition(np.full(block.sample_count, len(members))))
        stream.send_columns(layout.REVOLUTION_ENTITY, indexes=indexes,
                            columns=rr.Scalars.columns(scalars=block.revolution))
        self._scene.log_block(block, first=self._samples == 0)
        self._log_analysis(block)
        self._log_events(block.events, block.time, block.revolution)
        self._digest.update(time_nanoseconds, block.revolution, [signal.values for signal in block.signals])
        self._samples += block.sample_count
        self._events += len(block.events)
        self._last_time_nanoseconds = int(time_nanoseconds[-1])
        self._last_time = float(block.time[-1])
        self._last_revolution = float(block.revolution[-1])

    def _revolution_at(self, time: np.ndarray) -> np.ndarray:
        return time / self.header.seconds_per_revolution

    def _log_analysis(self, block: RecordingBlock) -> None:
        for points in block.analysis:
            if not points.count:
                continue
            time_nanoseconds = time_to_nanoseconds(points.time)
            parameter = None if self._parameter_index is None else self._parameter_at(time_nanoseconds)
            self._stream.send_columns(
                layout.analysis_entity(points.path),
                indexes=self._indexes(time_nanoseconds, self._revolution_at(points.time), parameter),
                columns=rr.Scalars.columns(scalars=points.values))
            self._analysis_digest.update(points.path, time_nanoseconds, points.values)
            self._analysis_last[points.path] = int(time_nanoseconds[-1])
            self._analysis_counts[points.path] += points.count

    def _log_events(self, events: tuple[EventRecord, ...], time: np.ndarray, revolution: np.ndarray) -> None:
        for kind in EventKind:
            selected = [event for event in events if event.kind is kind]
            if not selected:
                continue
            times = np.array([event.time for event in selected])
            nanoseconds = time_to_nanoseconds(times)
            parameter = None if self._parameter_index is None or not self._parameter_times.size \
                else self._parameter_at(nanoseconds)
            level = rr.TextLogLevel.WARN if kind in WARNING_EVENT_KINDS else rr.TextLogLevel.INFO
            self._stream.send_columns(
                layout.event_entity(kind),
                indexes=self._indexes(nanoseconds, np.interp(times, time, revolution), parameter),
                columns=rr.TextLog.columns(text=[event.text for event in selected], level=[level] * len(selected)),
            )

    def close(self, final_metadata: tuple[tuple[str, str], ...] = ()) -> Path:
        """Write the digests and the footer, and rename the file into place (idempotent). ``final_metadata``:
        pairs known only at the end of the run (how it stopped), added to the header's."""
        if self._closed:
            return self.path
        self._closed = True
        metadata = check_final_metadata(self.header.metadata, final_metadata)
        try:
            if final_metadata:
                self._send_metadata(metadata)
            self._stream.send_property(layout.INTEGRITY_PROPERTY, rr.AnyValues(
                signal_sha256=self._digest.hexdigest(metadata), scene_sha256=self._scene.digest.hexdigest(),
                analysis_sha256=self._analysis_digest.hexdigest(),
                analysis_counts=[self._analysis_counts[spec.path] for spec in self.header.analysis],
                sample_count=self._samples, scene_frame_count=self._scene.frame_count, event_count=self._events))
            self._stream.flush()
            self._stream.disconnect()
        except BaseException:
            self._output.discard()
            raise
        return self._output.commit()


def write_rrd(
    data: RecordingData,
    path: str | os.PathLike[str],
    *,
    force: bool = False,
    blueprint: rrb.BlueprintLike | None = None,
    scene_frames_per_revolution: int | None = DEFAULT_SCENE_FRAMES_PER_REVOLUTION,
) -> Path:
    """Write a whole run as one .rrd (bulk), recording id derived from its content; returns the path."""
    if not isinstance(data, RecordingData):
        raise RecordingError(f"write_rrd to {path} needs RecordingData, got {type(data).__name__}")
    with RrdRecorder(path, data.header, force=force, blueprint=blueprint, recording_id=recording_id_for_data(data),
                     scene_frames_per_revolution=scene_frames_per_revolution) as recorder:
        recorder.append(data.block(0, data.sample_count))
    return recorder.path
