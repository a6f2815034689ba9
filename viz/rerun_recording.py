"""Flutter-onset recordings as Rerun .rrd files: streaming writer, one-shot writer and reader.

Layout (entity paths in ``viz.rerun_layout``):

- timelines ``sim_time`` (duration, integer ns) and ``revolution`` (sequence: completed revolutions, floor);
- ``/signals/<group>``: one multi-series ``Scalars`` entity per signal group (float64, exact), ``SeriesLines``
  names ``"<path> [<unit>]"`` and colours, static ``signal_paths`` and ``units`` components;
- ``/rotor_revolutions``: the exact cumulative revolutions [rev] as a scalar;
- ``/scene/airframe`` (wing, pylon) and ``/scene/blades`` (one strip per blade) ``LineStrips3D``, and
  ``/scene/hub_frame`` ``Transform3D`` with axes of the rotating hub frame; 3-D positions are float32 (Rerun's
  storage) and, by default, 32 frames per revolution (``scene_frames_per_revolution``);
- ``/events/<kind>`` ``TextLog``; ``/run/config_toml`` the run's config as ``TextDocument``; ``/run/scene_note``;
- recording properties: format, signal order, deflection scale, frame convention, metadata pairs and a SHA-256
  digest of all signal data (the .rrd format has no checksums; the reader checks the digest).

Everything is sent in bulk (``send_columns``), one call per entity and block. Files are reproducible in content
(``rerun rrd compare`` passes between two writes of the same data: fixed recording id, no log time) but not byte for
byte: rerun 0.41 stamps every chunk and store-info message with a fresh time-based id, which its API cannot fix.
"""

from __future__ import annotations

import hashlib
import os
import subprocess
import sys
import uuid
import warnings
from pathlib import Path

import numpy as np
import pyarrow as pa
import pyarrow.compute as pc
import rerun as rr
import rerun.blueprint as rrb
from rerun.chunk import Chunk, RrdReader

from viz import rerun_layout as layout
from viz.blueprint import default_blueprint
from viz.errors import RecordingError
from viz.output_file import PendingOutputFile
from viz.recorder_exit import FinishOnExit
from viz.recording_data import (
    DEFAULT_SCENE_FRAMES_PER_REVOLUTION,
    NANOSECONDS_PER_SECOND,
    EventKind,
    EventRecord,
    RecordedSignals,
    RecordingBlock,
    RecordingData,
    RecordingHeader,
    SignalSpec,
    TimeSignal,
    check_frames_per_revolution,
    scene_frame_indices,
    time_to_nanoseconds,
)

SERIES_COLOURS = (
    (31, 119, 180), (255, 127, 14), (44, 160, 44), (214, 39, 40), (148, 103, 189),
    (140, 86, 75), (227, 119, 194), (127, 127, 127), (188, 189, 34), (23, 190, 207),
)
"""Colours of the series within one time-series view (cycled)."""

WING_COLOUR = (70, 110, 170)
PYLON_COLOUR = (110, 110, 110)
BLADE_COLOURS = ((230, 120, 20), (40, 160, 70), (180, 60, 160), (200, 40, 40))
AIRFRAME_RADIUS_UI_POINTS = 4.0
BLADE_RADIUS_UI_POINTS = 3.0
HUB_AXIS_LENGTH_PER_BLADE_RADIUS = 0.4

WARNING_EVENT_KINDS = (EventKind.DAMPING_ZERO_CROSSING, EventKind.AMPLITUDE_LIMIT, EventKind.INTERRUPTED)
SCALARS_COMPONENT = "Scalars:scalars"
TEXT_LOG_COMPONENT = "TextLog:text"
STRIPS_COMPONENT = "LineStrips3D:strips"
TRANSLATION_COMPONENT = "Transform3D:translation"
QUATERNION_COMPONENT = "Transform3D:quaternion"
SCENE_DIGEST_ENTITIES = (
    (layout.AIRFRAME_ENTITY, STRIPS_COMPONENT),
    (layout.BLADES_ENTITY, STRIPS_COMPONENT),
    (layout.HUB_FRAME_ENTITY, TRANSLATION_COMPONENT),
    (layout.HUB_FRAME_ENTITY, QUATERNION_COMPONENT),
)
"""What the scene digest covers, in order: (entity, component)."""


class _SceneDigest:
    """SHA-256 over the stored 3-D scene: frame times and float32 positions, entity by entity."""

    def __init__(self) -> None:
        self._times = {part: hashlib.sha256() for part in SCENE_DIGEST_ENTITIES}
        self._values = {part: hashlib.sha256() for part in SCENE_DIGEST_ENTITIES}

    def update(self, part: tuple[str, str], time_nanoseconds: np.ndarray, values: np.ndarray) -> None:
        self._times[part].update(np.ascontiguousarray(time_nanoseconds, dtype="<i8").tobytes())
        self._values[part].update(np.ascontiguousarray(values, dtype="<f4").tobytes())

    def hexdigest(self) -> str:
        total = hashlib.sha256()
        for part in SCENE_DIGEST_ENTITIES:
            total.update("\0".join(part).encode())
            total.update(self._times[part].digest())
            total.update(self._values[part].digest())
        return total.hexdigest()


class _SignalDigest:
    """SHA-256 over the stored time axis, revolutions, signal values, config and metadata."""

    def __init__(
        self, signals: tuple[SignalSpec, ...], config_toml: str, metadata: tuple[tuple[str, str], ...]
    ) -> None:
        self._specs = signals
        self._config_toml = config_toml
        self._metadata = metadata
        self._time = hashlib.sha256()
        self._revolution = hashlib.sha256()
        self._signals = [hashlib.sha256() for _ in signals]

    def update(self, time_nanoseconds: np.ndarray, revolution: np.ndarray, signal_values: list[np.ndarray]) -> None:
        self._time.update(np.ascontiguousarray(time_nanoseconds, dtype="<i8").tobytes())
        self._revolution.update(np.ascontiguousarray(revolution, dtype="<f8").tobytes())
        for digest, values in zip(self._signals, signal_values, strict=True):
            digest.update(np.ascontiguousarray(values, dtype="<f8").tobytes())

    def hexdigest(self) -> str:
        total = hashlib.sha256(f"{layout.FORMAT_NAME}/{layout.FORMAT_VERSION}\0".encode())
        total.update(self._time.digest())
        total.update(self._revolution.digest())
        for spec, digest in zip(self._specs, self._signals, strict=True):
            total.update(f"{spec.path}\0{spec.unit}\0".encode())
            total.update(digest.digest())
        total.update(self._config_toml.encode())
        for key, value in self._metadata:
            total.update(f"{key}\0{value}\0".encode())
        return total.hexdigest()


def _recording_id(seed: str) -> str:
    return str(uuid.UUID(bytes=hashlib.sha256(seed.encode()).digest()[:16], version=5))


def recording_id_for_header(header: RecordingHeader) -> str:
    """Recording id derived from the static parts only (streaming: the samples are not known yet)."""
    return _recording_id(repr(header))


def recording_id_for_data(data: RecordingData) -> str:
    """Recording id derived from the whole content: same data, same id."""
    digest = _SignalDigest(data.header.signals, data.config_toml, data.metadata)
    digest.update(time_to_nanoseconds(data.time), data.revolution, [s.values for s in data.signals])
    return _recording_id(f"{data.header!r}\0{digest.hexdigest()}")


def _scene_note(header: RecordingHeader) -> str:
    return (
        "# Deformed geometry\n\n"
        f"**Elastic deflections are magnified by a factor {header.deflection_scale:g}** "
        "(rigid-body positions are true scale).\n\n"
        f"Frame convention: {header.frame_convention}\n\n"
        "Entities: `/scene/airframe` = wing elastic axis and pylon (wing tip to hub), `/scene/blades` = blade "
        "elastic axes (blade 1 first), `/scene/hub_frame` = rotating hub frame. Units: metres, seconds, radians; "
        "each signal's unit is in its series name.\n"
    )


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
        self._digest = _SignalDigest(header.signals, header.config_toml, header.metadata)
        self._scene_digest = _SceneDigest()
        self._last_time_nanoseconds: int | None = None
        self._last_time = 0.0
        self._last_revolution = 0.0
        self._last_scene_slot: int | None = None
        self._samples = 0
        self._scene_frames = 0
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
        stream.send_property(layout.FORMAT_PROPERTY, rr.AnyValues(
            format=layout.FORMAT_NAME,
            version=layout.FORMAT_VERSION,
            signal_paths=[spec.path for spec in header.signals],
            deflection_scale=header.deflection_scale,
            frame_convention=header.frame_convention,
        ))
        stream.send_property(layout.METADATA_PROPERTY, rr.AnyValues(
            keys=pa.array([key for key, _ in header.metadata], type=pa.string()),
            values=pa.array([value for _, value in header.metadata], type=pa.string()),
        ))
        stream.log(layout.CONFIG_ENTITY, rr.TextDocument(header.config_toml, media_type=rr.MediaType.TEXT),
                   static=True)
        stream.log(layout.SCENE_NOTE_ENTITY, rr.TextDocument(_scene_note(header), media_type=rr.MediaType.MARKDOWN),
                   static=True)
        for group, members in self._groups:
            specs = [header.signals[index] for index in members]
            stream.log(
                group.entity,
                rr.SeriesLines(
                    names=[f"{spec.path} [{spec.unit}]" for spec in specs],
                    colors=[SERIES_COLOURS[rank % len(SERIES_COLOURS)] for rank in range(len(specs))],
                ),
                rr.AnyValues(**{
                    layout.SIGNAL_PATHS_COMPONENT: [spec.path for spec in specs],
                    layout.UNITS_COMPONENT: [spec.unit for spec in specs],
                }),
                static=True,
            )
        stream.log(layout.REVOLUTION_ENTITY, rr.SeriesLines(names="rotor revolutions [rev]"),
                   rr.AnyValues(**{layout.UNITS_COMPONENT: ["rev"]}), static=True)
        stream.log(layout.AIRFRAME_ENTITY, rr.LineStrips3D.from_fields(
            colors=[WING_COLOUR, PYLON_COLOUR], labels=["wing", "pylon"],
            radii=[rr.Radius.ui_points(AIRFRAME_RADIUS_UI_POINTS)] * 2), static=True)
        blades = range(header.scene_shape.blade_count)
        stream.log(layout.BLADES_ENTITY, rr.LineStrips3D.from_fields(
            colors=[BLADE_COLOURS[blade % len(BLADE_COLOURS)] for blade in blades],
            labels=[f"blade {blade + 1}" for blade in blades],
            radii=[rr.Radius.ui_points(BLADE_RADIUS_UI_POINTS)] * len(blades)), static=True)

    def append(self, block: RecordingBlock) -> None:
        """Record the consecutive samples of ``block`` (bulk: one ``send_columns`` per entity)."""
        if self._closed:
            raise RecordingError(f"{self.path} is already finished: open a new RrdRecorder to record more")
        if not isinstance(block, RecordingBlock):
            raise RecordingError(f"append to {self.path} needs a RecordingBlock, got {type(block).__name__}")
        block.check_matches(self.header)
        block.check_follows(self._last_time_nanoseconds, self.path)
        time_nanoseconds = time_to_nanoseconds(block.time)
        if self._samples == 0:
            self._log_hub_axes(block)
        indexes = self._indexes(time_nanoseconds, block.revolution)
        stream = self._stream
        for group, members in self._groups:
            values = np.stack([block.signals[index].values for index in members], axis=1)
            stream.send_columns(group.entity, indexes=indexes, columns=rr.Scalars.columns(
                scalars=values.reshape(-1)).partition(np.full(block.sample_count, len(members))))
        stream.send_columns(layout.REVOLUTION_ENTITY, indexes=indexes,
                            columns=rr.Scalars.columns(scalars=block.revolution))
        scene_frames = self._log_scene(block, time_nanoseconds)
        self._log_events(block.events, block.time, block.revolution)
        self._digest.update(time_nanoseconds, block.revolution, [signal.values for signal in block.signals])
        self._samples += block.sample_count
        self._scene_frames += scene_frames
        self._events += len(block.events)
        self._last_time_nanoseconds = int(time_nanoseconds[-1])
        self._last_time = float(block.time[-1])
        self._last_revolution = float(block.revolution[-1])

    @staticmethod
    def _indexes(time_nanoseconds: np.ndarray, revolution: np.ndarray) -> list[rr.TimeColumn]:
        return [
            rr.TimeColumn(layout.SIM_TIME_TIMELINE, duration=time_nanoseconds.astype("timedelta64[ns]")),
            rr.TimeColumn(layout.REVOLUTION_TIMELINE, sequence=np.floor(revolution).astype(np.int64)),
        ]

    def _log_scene(self, block: RecordingBlock, time_nanoseconds: np.ndarray) -> int:
        """Send the block's scene frames (bulk); returns how many."""
        frames, self._last_scene_slot = scene_frame_indices(
            block.revolution, self.scene_frames_per_revolution, self._last_scene_slot)
        if frames.size == 0:
            return 0
        scene = block.scene
        indexes = self._indexes(time_nanoseconds[frames], block.revolution[frames])
        airframe = [strip for frame in frames for strip in (scene.wing_line[frame], scene.pylon_line[frame])]
        blade_count = scene.shape.blade_count
        self._stream.send_columns(layout.AIRFRAME_ENTITY, indexes=indexes, columns=rr.LineStrips3D.columns(
            strips=airframe).partition(np.full(frames.size, 2)))
        self._stream.send_columns(layout.BLADES_ENTITY, indexes=indexes, columns=rr.LineStrips3D.columns(
            strips=scene.blade_lines[frames].reshape(frames.size * blade_count, -1, 3)
        ).partition(np.full(frames.size, blade_count)))
        self._stream.send_columns(layout.HUB_FRAME_ENTITY, indexes=indexes, columns=rr.Transform3D.columns(
            translation=scene.hub[frames], quaternion=scene.hub_orientation[frames]))
        frame_times = time_to_nanoseconds(block.time[frames])
        for part, values in zip(SCENE_DIGEST_ENTITIES, (
            np.concatenate([scene.wing_line[frames], scene.pylon_line[frames]], axis=1),
            scene.blade_lines[frames], scene.hub[frames], scene.hub_orientation[frames],
        ), strict=True):
            self._scene_digest.update(part, frame_times, values)
        return int(frames.size)

    def _log_hub_axes(self, block: RecordingBlock) -> None:
        blade_radius = float(np.max(np.linalg.norm(block.scene.blade_lines[0] - block.scene.hub[0], axis=-1)))
        self._stream.log(layout.HUB_FRAME_ENTITY,
                         rr.TransformAxes3D(axis_length=HUB_AXIS_LENGTH_PER_BLADE_RADIUS * blade_radius), static=True)

    def _log_events(self, events: tuple[EventRecord, ...], time: np.ndarray, revolution: np.ndarray) -> None:
        for kind in EventKind:
            selected = [event for event in events if event.kind is kind]
            if not selected:
                continue
            times = np.array([event.time for event in selected])
            level = rr.TextLogLevel.WARN if kind in WARNING_EVENT_KINDS else rr.TextLogLevel.INFO
            self._stream.send_columns(
                layout.event_entity(kind),
                indexes=self._indexes(time_to_nanoseconds(times), np.interp(times, time, revolution)),
                columns=rr.TextLog.columns(text=[event.text for event in selected], level=[level] * len(selected)),
            )

    def close(self) -> Path:
        """Write the digest and the footer, and rename the file into place (idempotent)."""
        if self._closed:
            return self.path
        self._closed = True
        try:
            self._stream.send_property(layout.INTEGRITY_PROPERTY, rr.AnyValues(
                signal_sha256=self._digest.hexdigest(), scene_sha256=self._scene_digest.hexdigest(),
                sample_count=self._samples, scene_frame_count=self._scene_frames, event_count=self._events))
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


def _damaged(path: Path, what: str) -> RecordingError:
    return RecordingError(
        f"{path} is not a readable whirlflutter .rrd recording ({what}): the file is damaged, truncated or of "
        "another kind; regenerate it (whirl simulate ... --rrd, with the run's config) or choose the right file"
    )


_DECODE_PROBE = """
import sys
from rerun.chunk import RrdReader
reader = RrdReader(sys.argv[1])
for recording in reader.recordings():
    for _ in reader.store(store=recording).stream().to_chunks():
        pass
"""
"""Decodes every chunk of a recording; run in a child process (see :func:`_probe_decoding`)."""

DECODE_PROBE_TIMEOUT_SECONDS = 300.0


def _probe_decoding(path: Path) -> None:
    """Decode the file once in a child process before decoding it here.

    rerun 0.41 aborts the whole process on some damaged chunks (a panic "Type NONE not supported" in arrow-ipc,
    raised in a worker thread, which Python cannot catch). A child that dies instead tells us the file is damaged.
    """
    try:
        probe = subprocess.run([sys.executable, "-c", _DECODE_PROBE, str(path)], capture_output=True, text=True,
                               stdin=subprocess.DEVNULL, timeout=DECODE_PROBE_TIMEOUT_SECONDS, check=False)
    except subprocess.TimeoutExpired as error:
        raise _damaged(path, f"decoding did not finish within {DECODE_PROBE_TIMEOUT_SECONDS} s") from error
    if probe.returncode != 0:
        # the decoder's own message (a Python exception's last line, or the panic message), not its traceback
        lines = [line.strip() for line in probe.stderr.splitlines()
                 if line.strip() and not line.startswith((" ", "\t")) and not line.startswith("Traceback")
                 and not line.startswith("note: run with")]
        raise _damaged(path, f"the decoder failed (exit code {probe.returncode}): {lines[-1] if lines else 'no message'}")


def _load_chunks(path: Path) -> tuple[str, list[Chunk]]:
    _probe_decoding(path)
    try:
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always")
            reader = RrdReader(path)
            recordings = reader.recordings()
            if len(recordings) != 1:
                raise _damaged(path, f"it holds {len(recordings)} recordings, expected 1")
            store = reader.store(store=recordings[0])
            chunks = store.stream().filter(content=[
                f"{layout.SIGNALS_ROOT}/**", layout.REVOLUTION_ENTITY, f"{layout.EVENTS_ROOT}/**",
                layout.CONFIG_ENTITY, f"{layout.SCENE_ROOT}/**", f"{rr.RECORDING_PROPERTIES_PATH}/**",
            ]).to_chunks()
    except (RuntimeError, ValueError, OSError) as error:
        raise _damaged(path, str(error)) from error
    for warning in caught:
        raise _damaged(path, str(warning.message))
    return recordings[0].application_id, chunks


def _static_values(chunks: list[Chunk]) -> dict[str, dict[str, list[object]]]:
    """Per entity, per component: the value of the last static row."""
    values: dict[str, dict[str, list[object]]] = {}
    for chunk in chunks:
        if not chunk.is_static:
            continue
        batch = chunk.to_record_batch()
        entity = values.setdefault(chunk.entity_path, {})
        for name in batch.column_names:
            column = batch.column(name)
            if name != "rerun.controls.RowId" and len(column) > 0 and column[-1].is_valid:
                entity[name] = column[-1].as_py()
    return values


def _temporal_rows(
    chunks: list[Chunk], entity: str, component: str, values_per_row: int
) -> tuple[np.ndarray, list[object]]:
    """Sim time [ns] and the flattened values of ``entity``'s rows (``values_per_row`` each), sorted by time."""
    times: list[np.ndarray] = []
    rows: list[list[object]] = []
    for chunk in chunks:
        if chunk.is_static or chunk.entity_path != entity:
            continue
        batch = chunk.to_record_batch()
        if component not in batch.column_names or layout.SIM_TIME_TIMELINE not in batch.column_names:
            continue
        column = batch.column(component)
        if pc.any(pc.not_equal(pc.list_value_length(column), values_per_row)).as_py():
            raise ValueError(f"{entity} {component} has rows with other than {values_per_row} values")
        times.append(batch.column(layout.SIM_TIME_TIMELINE).cast(pa.int64()).to_numpy())
        flat = column.flatten()
        values = flat.to_numpy() if pa.types.is_floating(flat.type) else np.array(flat.to_pylist(), dtype=object)
        rows.append(values.reshape(-1, values_per_row))
    if not times:
        return np.zeros(0, dtype=np.int64), []
    time = np.concatenate(times)
    order = np.argsort(time, kind="stable")
    return time[order], np.concatenate(rows)[order]


def read_rrd_signals(path: str | os.PathLike[str]) -> RecordedSignals:
    """Read back time, signals, events, config TOML and metadata of a recording written by :class:`RrdRecorder`.

    Raises RecordingError for a missing, damaged (including a failed signal digest), foreign or unfinished file.
    """
    path = Path(path)
    if not path.is_file():
        raise RecordingError(f"{path} does not exist: give the path of a .rrd recording")
    application_id, chunks = _load_chunks(path)
    static = _static_values(chunks)
    format_record = static.get(layout.property_entity(layout.FORMAT_PROPERTY), {})
    if format_record.get("format") != [layout.FORMAT_NAME] or format_record.get("version") != [layout.FORMAT_VERSION]:
        raise _damaged(path, f"no {layout.FORMAT_NAME} v{layout.FORMAT_VERSION} format property")
    integrity = static.get(layout.property_entity(layout.INTEGRITY_PROPERTY))
    if integrity is None:
        raise _damaged(path, "no integrity property: the recording was never finished")
    metadata_record = static.get(layout.property_entity(layout.METADATA_PROPERTY), {})
    config = static.get(layout.CONFIG_ENTITY, {}).get("TextDocument:text")
    if config is None:
        raise _damaged(path, f"no config TOML at {layout.CONFIG_ENTITY}")
    try:
        samples, events_written = int(integrity["sample_count"][0]), int(integrity["event_count"][0])
        time_nanoseconds, revolution = _committed(
            *_temporal_rows(chunks, layout.REVOLUTION_ENTITY, SCALARS_COMPONENT, 1), samples)
        revolution = np.asarray(revolution, dtype=np.float64).reshape(-1)
        columns: dict[str, TimeSignal] = {}
        for entity, components in static.items():
            if not entity.startswith(layout.SIGNALS_ROOT + "/"):
                continue
            paths, units = components[layout.SIGNAL_PATHS_COMPONENT], components[layout.UNITS_COMPONENT]
            group_time, values = _committed(*_temporal_rows(chunks, entity, SCALARS_COMPONENT, len(paths)), samples)
            if not np.array_equal(group_time, time_nanoseconds):
                raise ValueError(f"{entity} has other samples than the time axis {layout.REVOLUTION_ENTITY}")
            values = np.asarray(values, dtype=np.float64).reshape(-1, len(paths))
            for column, (signal_path, unit) in enumerate(zip(paths, units, strict=True)):
                columns[signal_path] = TimeSignal(signal_path, unit, values[:, column])
        signals = tuple(columns[signal_path] for signal_path in format_record["signal_paths"])
        events = []
        for kind in EventKind:
            event_time, texts = _temporal_rows(chunks, layout.event_entity(kind), TEXT_LOG_COMPONENT, 1)
            events.extend(EventRecord(int(t) / NANOSECONDS_PER_SECOND, kind, str(text[0]))
                          for t, text in zip(event_time, texts, strict=True))
        recorded = RecordedSignals(
            application_id=application_id,
            time_nanoseconds=time_nanoseconds,
            time=time_nanoseconds / NANOSECONDS_PER_SECOND,
            revolution=revolution,
            signals=signals,
            events=tuple(sorted(events, key=lambda event: event.time))[:events_written],
            config_toml=config[0],
            metadata=tuple(zip(metadata_record.get("keys", []), metadata_record.get("values", []), strict=True)),
            deflection_scale=float(format_record["deflection_scale"][0]),
            frame_convention=format_record["frame_convention"][0],
        )
    except (ValueError, KeyError, TypeError, IndexError, RecordingError) as error:
        raise _damaged(path, f"{type(error).__name__}: {error}") from error
    _check_digests(path, recorded, chunks, integrity)
    return recorded


def _committed(time: np.ndarray, rows: object, count: int) -> tuple[np.ndarray, object]:
    """The first ``count`` rows: those of the blocks the recorder finished (an interrupted ``append`` may have sent
    part of one more block, which the digests do not cover)."""
    if time.size < count:
        raise ValueError(f"{time.size} rows where the recorder finished {count}")
    return time[:count], rows[:count]


def _scene_values(chunks: list[Chunk], entity: str, component: str) -> tuple[np.ndarray, np.ndarray]:
    """Frame times [ns] and float32 positions (one row per frame) of one scene component, time-sorted."""
    parts: list[tuple[np.ndarray, np.ndarray]] = []
    for chunk in chunks:
        if chunk.is_static or chunk.entity_path != entity:
            continue
        batch = chunk.to_record_batch()
        if component not in batch.column_names:
            continue
        column = batch.column(component)
        while pa.types.is_list(column.type) or pa.types.is_fixed_size_list(column.type):
            column = column.flatten()
        times = batch.column(layout.SIM_TIME_TIMELINE).cast(pa.int64()).to_numpy()
        parts.append((times, column.to_numpy().astype("<f4").reshape(times.size, -1)))
    if not parts:
        return np.zeros(0, dtype=np.int64), np.zeros((0, 0), dtype="<f4")
    times = np.concatenate([t for t, _ in parts])
    order = np.argsort(times, kind="stable")
    return times[order], np.concatenate([v for _, v in parts])[order]


def _check_digests(
    path: Path, recorded: RecordedSignals, chunks: list[Chunk], integrity: dict[str, list[object]]
) -> None:
    digest = _SignalDigest(tuple(signal.spec for signal in recorded.signals), recorded.config_toml, recorded.metadata)
    digest.update(recorded.time_nanoseconds, recorded.revolution, [signal.values for signal in recorded.signals])
    if [digest.hexdigest()] != integrity.get("signal_sha256") or [recorded.time.size] != integrity.get("sample_count"):
        raise _damaged(path, "the signal data do not match the recorded SHA-256 digest")
    scene_digest = _SceneDigest()
    try:
        frames = int(integrity["scene_frame_count"][0])
        for part in SCENE_DIGEST_ENTITIES:
            scene_digest.update(part, *_committed(*_scene_values(chunks, *part), frames))
    except (ValueError, TypeError, KeyError, pa.ArrowException) as error:
        raise _damaged(path, f"the 3-D scene cannot be decoded ({error})") from error
    if [scene_digest.hexdigest()] != integrity.get("scene_sha256"):
        raise _damaged(path, "the 3-D scene data do not match the recorded SHA-256 digest")
