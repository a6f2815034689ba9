"""Flutter-onset recordings as MCAP files (zstd, Foxglove protobuf schemas): streaming writer, writer and reader.

Channels (all protobuf, log time = publish time = simulation time in ns, so files are byte-for-byte reproducible):

- ``/state`` ``whirlflutter.recording.State`` (``viz.mcap_state_message``): one message per sample with
  ``sim_time`` [s], ``revolution`` [rev] and every signal as a nested double field (``/state.wing_tip.x_h``);
  channel metadata maps each signal path to its unit.
- ``/scene`` ``foxglove.SceneUpdate``: entities ``wing``, ``pylon``, ``blade_<n>`` (``LinePrimitive`` line strips)
  and ``hub`` (sphere) in frame ``world``; points are rounded to float32 like the .rrd (display data; the rounding
  also lets zstd compress them).
- ``/tf`` ``foxglove.FrameTransform`` ``world`` -> ``hub`` (hub position, rotating hub frame orientation).
- ``/events`` ``foxglove.Log``: ``name`` = event kind, ``message`` = text.

Attachment ``config.toml`` (the run's config); metadata records ``run`` (the metadata pairs, in order) and
``whirlflutter_format`` (format, version, application id, deflection scale, frame convention, signal order).
"""

from __future__ import annotations

import os
import struct
import zlib
from pathlib import Path
from typing import BinaryIO

import mcap
import numpy as np
from foxglove_schemas_protobuf.Color_pb2 import Color
from foxglove_schemas_protobuf.FrameTransform_pb2 import FrameTransform
from foxglove_schemas_protobuf.LinePrimitive_pb2 import LinePrimitive
from foxglove_schemas_protobuf.Log_pb2 import Log
from foxglove_schemas_protobuf.Point3_pb2 import Point3
from foxglove_schemas_protobuf.Pose_pb2 import Pose
from foxglove_schemas_protobuf.Quaternion_pb2 import Quaternion
from foxglove_schemas_protobuf.SceneEntity_pb2 import SceneEntity
from foxglove_schemas_protobuf.SceneUpdate_pb2 import SceneUpdate
from foxglove_schemas_protobuf.SpherePrimitive_pb2 import SpherePrimitive
from foxglove_schemas_protobuf.Vector3_pb2 import Vector3
from google.protobuf.timestamp_pb2 import Timestamp
from mcap.opcode import Opcode
from mcap.records import Attachment, Channel, Message, Metadata, Schema
from mcap.stream_reader import StreamReader
from mcap.writer import CompressionType, Writer
from mcap_protobuf.decoder import DecoderFactory
from mcap_protobuf.schema import build_file_descriptor_set

from viz.errors import RecordingError
from viz.mcap_state_message import (
    REVOLUTION_FIELD,
    SIM_TIME_FIELD,
    STATE_FULL_NAME,
    StateMessageEncoder,
    read_signal_field,
)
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
    TimeSignal,
    check_frames_per_revolution,
    scene_frame_indices,
    time_to_nanoseconds,
)

FORMAT_NAME = "whirlflutter-flutter-onset"
FORMAT_VERSION = "1"
LIBRARY = f"whirlflutter {FORMAT_NAME} v{FORMAT_VERSION}; mcap-python {mcap.__version__}"

STATE_TOPIC = "/state"
SCENE_TOPIC = "/scene"
TRANSFORM_TOPIC = "/tf"
EVENTS_TOPIC = "/events"
CONFIG_ATTACHMENT = "config.toml"
CONFIG_MEDIA_TYPE = "application/toml"
RUN_METADATA = "run"
FORMAT_METADATA = "whirlflutter_format"
WORLD_FRAME = "world"
HUB_FRAME = "hub"

CHUNK_SIZE_BYTES = 4 * 1024 * 1024
MCAP0_MAGIC = b"\x89MCAP0\r\n"
FOOTER_RECORD_BYTES = 29
"""Footer record: opcode (1), length (8), summary start (8), summary offset start (8), summary CRC (4)."""

LINE_THICKNESS_PIXELS = {"wing": 4.0, "pylon": 4.0, "blade": 3.0}
HUB_DIAMETER_PER_BLADE_RADIUS = 0.08
WING_COLOUR = (70, 110, 170)
PYLON_COLOUR = (110, 110, 110)
HUB_COLOUR = (30, 30, 30)
BLADE_COLOURS = ((230, 120, 20), (40, 160, 70), (180, 60, 160), (200, 40, 40))

LOG_LEVELS = {
    EventKind.TRIM_CONVERGED: Log.Level.INFO,
    EventKind.DAMPING_ZERO_CROSSING: Log.Level.WARNING,
    EventKind.AMPLITUDE_LIMIT: Log.Level.WARNING,
    EventKind.PARAMETER_CHANGE: Log.Level.INFO,
    EventKind.INTERRUPTED: Log.Level.ERROR,
    EventKind.INFO: Log.Level.INFO,
}


def _colour(rgb: tuple[int, int, int]) -> Color:
    return Color(r=rgb[0] / 255.0, g=rgb[1] / 255.0, b=rgb[2] / 255.0, a=1.0)


def _timestamp(nanoseconds: int) -> Timestamp:
    seconds, remainder = divmod(int(nanoseconds), NANOSECONDS_PER_SECOND)
    return Timestamp(seconds=seconds, nanos=remainder)


def _line(points: np.ndarray, thickness: float, rgb: tuple[int, int, int]) -> LinePrimitive:
    return LinePrimitive(
        type=LinePrimitive.Type.LINE_STRIP,
        pose=Pose(orientation=Quaternion(w=1.0)),
        thickness=thickness,
        scale_invariant=True,
        points=[Point3(x=x, y=y, z=z) for x, y, z in points.tolist()],
        color=_colour(rgb),
    )


class McapRecorder(FinishOnExit):
    """Stream a recording to ``path`` (.mcap) block by block; a context manager.

    Opening writes the header, schemas, channels, the config attachment and the metadata records. :meth:`append`
    adds consecutive samples. Leaving the ``with`` block writes the summary and renames the file into place; if
    the body raised (also KeyboardInterrupt), an ``interrupted`` event is logged, the samples so far are kept in a
    valid file under ``path``, and the exception propagates.

    scene_frames_per_revolution: ``/scene`` and ``/tf`` messages kept per rotor revolution (``None``: every
    sample), see ``viz.recording_data.scene_frame_indices``; ``/state`` keeps every sample.
    """

    def __init__(
        self,
        path: str | os.PathLike[str],
        header: RecordingHeader,
        *,
        force: bool = False,
        scene_frames_per_revolution: int | None = DEFAULT_SCENE_FRAMES_PER_REVOLUTION,
    ) -> None:
        if not isinstance(header, RecordingHeader):
            raise RecordingError(f"McapRecorder for {path} needs a RecordingHeader, got {type(header).__name__}")
        self.header = header
        self.scene_frames_per_revolution = check_frames_per_revolution(scene_frames_per_revolution, path)
        self._last_scene_slot: int | None = None
        self._output = PendingOutputFile(path, force=force)
        self._state = StateMessageEncoder(header.signals)
        self._samples = 0
        self._last_time_nanoseconds: int | None = None
        self._last_time = 0.0
        self._closed = False
        self._file: BinaryIO = open(self._output.temporary, "wb")
        try:
            self._writer = Writer(self._file, chunk_size=CHUNK_SIZE_BYTES, compression=CompressionType.ZSTD,
                                  enable_crcs=True, enable_data_crcs=True)
            self._writer.start(profile="", library=LIBRARY)
            self._channels = self._register_channels()
            self._write_static_parts()
        except BaseException:
            self._file.close()
            self._output.discard()
            raise

    @property
    def path(self) -> Path:
        return self._output.target

    @property
    def sample_count(self) -> int:
        return self._samples

    def _register_channels(self) -> dict[str, int]:
        writer = self._writer
        state_schema = writer.register_schema(STATE_FULL_NAME, "protobuf", self._state.file_descriptor_set)
        channels = {
            STATE_TOPIC: writer.register_channel(
                STATE_TOPIC, "protobuf", state_schema,
                {SIM_TIME_FIELD: "s", REVOLUTION_FIELD: "rev", **{s.path: s.unit for s in self.header.signals}},
            ),
        }
        for topic, message_class in ((SCENE_TOPIC, SceneUpdate), (TRANSFORM_TOPIC, FrameTransform),
                                     (EVENTS_TOPIC, Log)):
            schema = writer.register_schema(message_class.DESCRIPTOR.full_name, "protobuf",
                                            build_file_descriptor_set(message_class).SerializeToString())
            channels[topic] = writer.register_channel(topic, "protobuf", schema, {})
        return channels

    def _write_static_parts(self) -> None:
        header = self.header
        self._writer.add_attachment(create_time=0, log_time=0, name=CONFIG_ATTACHMENT,
                                    media_type=CONFIG_MEDIA_TYPE, data=header.config_toml.encode("utf-8"))
        self._writer.add_metadata(RUN_METADATA, dict(header.metadata))
        self._writer.add_metadata(FORMAT_METADATA, {
            "format": FORMAT_NAME,
            "version": FORMAT_VERSION,
            "application_id": header.application_id,
            "deflection_scale": repr(header.deflection_scale),
            "frame_convention": header.frame_convention,
            "signal_paths": "\n".join(spec.path for spec in header.signals),
            "blade_count": str(header.scene_shape.blade_count),
        })

    def _record_interruption(self, event: EventRecord) -> None:
        self._write_event(event)

    def append(self, block: RecordingBlock) -> None:
        """Record the consecutive samples of ``block``, in log-time order across channels."""
        if self._closed:
            raise RecordingError(f"{self.path} is already finished: open a new McapRecorder to record more")
        if not isinstance(block, RecordingBlock):
            raise RecordingError(f"append to {self.path} needs a RecordingBlock, got {type(block).__name__}")
        block.check_matches(self.header)
        block.check_follows(self._last_time_nanoseconds, self.path)
        time_nanoseconds = time_to_nanoseconds(block.time)
        scene = block.scene
        wing = scene.wing_line.astype(np.float32).astype(np.float64)
        pylon = scene.pylon_line.astype(np.float32).astype(np.float64)
        blades = scene.blade_lines.astype(np.float32).astype(np.float64)
        hub = scene.hub.astype(np.float32).astype(np.float64)
        hub_diameter = HUB_DIAMETER_PER_BLADE_RADIUS * float(
            np.max(np.linalg.norm(scene.blade_lines[0] - scene.hub[0], axis=-1)))
        values = np.stack([signal.values for signal in block.signals], axis=1).tolist()
        frames, self._last_scene_slot = scene_frame_indices(
            block.revolution, self.scene_frames_per_revolution, self._last_scene_slot)
        scene_frames = set(frames.tolist())
        events = sorted(block.events, key=lambda event: event.time)
        event_times = time_to_nanoseconds(np.array([event.time for event in events]))
        next_event = 0
        for sample, log_time in enumerate(time_nanoseconds.tolist()):
            while next_event < len(events) and event_times[next_event] <= log_time:
                self._write_event(events[next_event])
                next_event += 1
            self._add(STATE_TOPIC, log_time, self._state.encode(
                float(block.time[sample]), float(block.revolution[sample]), values[sample]))
            if sample not in scene_frames:
                continue
            stamp = _timestamp(log_time)
            self._add(TRANSFORM_TOPIC, log_time, FrameTransform(
                timestamp=stamp, parent_frame_id=WORLD_FRAME, child_frame_id=HUB_FRAME,
                translation=Vector3(x=hub[sample, 0], y=hub[sample, 1], z=hub[sample, 2]),
                rotation=Quaternion(x=scene.hub_orientation[sample, 0], y=scene.hub_orientation[sample, 1],
                                    z=scene.hub_orientation[sample, 2], w=scene.hub_orientation[sample, 3]),
            ).SerializeToString(deterministic=True))
            entities = [
                SceneEntity(timestamp=stamp, frame_id=WORLD_FRAME, id="wing",
                            lines=[_line(wing[sample], LINE_THICKNESS_PIXELS["wing"], WING_COLOUR)]),
                SceneEntity(timestamp=stamp, frame_id=WORLD_FRAME, id="pylon",
                            lines=[_line(pylon[sample], LINE_THICKNESS_PIXELS["pylon"], PYLON_COLOUR)]),
                SceneEntity(timestamp=stamp, frame_id=WORLD_FRAME, id="hub", spheres=[SpherePrimitive(
                    pose=Pose(position=Vector3(x=hub[sample, 0], y=hub[sample, 1], z=hub[sample, 2]),
                              orientation=Quaternion(w=1.0)),
                    size=Vector3(x=hub_diameter, y=hub_diameter, z=hub_diameter), color=_colour(HUB_COLOUR))]),
            ]
            for blade in range(scene.shape.blade_count):
                entities.append(SceneEntity(
                    timestamp=stamp, frame_id=WORLD_FRAME, id=f"blade_{blade + 1}",
                    lines=[_line(blades[sample, blade], LINE_THICKNESS_PIXELS["blade"],
                                 BLADE_COLOURS[blade % len(BLADE_COLOURS)])]))
            self._add(SCENE_TOPIC, log_time, SceneUpdate(entities=entities).SerializeToString(deterministic=True))
        for event in events[next_event:]:
            self._write_event(event)
        self._samples += block.sample_count
        self._last_time_nanoseconds = int(time_nanoseconds[-1])
        self._last_time = float(block.time[-1])

    def _add(self, topic: str, log_time: int, data: bytes) -> None:
        self._writer.add_message(channel_id=self._channels[topic], log_time=log_time, data=data,
                                 publish_time=log_time)

    def _write_event(self, event: EventRecord) -> None:
        log_time = int(time_to_nanoseconds(np.array([event.time]))[0])
        self._add(EVENTS_TOPIC, log_time, Log(
            timestamp=_timestamp(log_time), level=LOG_LEVELS[event.kind], message=event.text, name=event.kind.value,
        ).SerializeToString(deterministic=True))

    def close(self) -> Path:
        """Write the summary (indexes, statistics, CRCs) and rename the file into place (idempotent)."""
        if self._closed:
            return self.path
        self._closed = True
        try:
            self._writer.finish()
            self._file.close()
        except BaseException:
            self._file.close()
            self._output.discard()
            raise
        return self._output.commit()


def write_mcap(
    data: RecordingData,
    path: str | os.PathLike[str],
    *,
    force: bool = False,
    scene_frames_per_revolution: int | None = DEFAULT_SCENE_FRAMES_PER_REVOLUTION,
) -> Path:
    """Write a whole run as one MCAP file; returns the path."""
    if not isinstance(data, RecordingData):
        raise RecordingError(f"write_mcap to {path} needs RecordingData, got {type(data).__name__}")
    with McapRecorder(path, data.header, force=force,
                      scene_frames_per_revolution=scene_frames_per_revolution) as recorder:
        recorder.append(data.block(0, data.sample_count))
    return recorder.path


def _damaged(path: Path, what: str) -> RecordingError:
    return RecordingError(
        f"{path} is not a readable whirlflutter MCAP recording ({what}): the file is damaged, truncated or of "
        "another kind; regenerate it (whirl simulate ... --mcap, with the run's config) or choose the right file"
    )


def read_mcap(path: str | os.PathLike[str]) -> RecordedSignals:
    """Read back time, signals, events, config TOML and metadata, validating every CRC.

    One sequential pass (``StreamReader(validate_crcs=True)``) checks each chunk's CRC and the data-section CRC
    (which also covers the metadata records); the summary-section CRC of the footer is checked too, so any
    damaged byte is reported. Raises RecordingError for a missing, damaged, truncated (no summary) or foreign file.
    """
    path = Path(path)
    if not path.is_file():
        raise RecordingError(f"{path} does not exist: give the path of a .mcap recording")
    try:
        _check_summary_crc(path)
        return _read_recorded_signals(path)
    except RecordingError:
        raise
    except Exception as error:
        # A damaged file fails wherever its bytes stop making sense: in the record parser, the zstd decompressor,
        # the CRC checks, the protobuf decoder or in our own field look-ups. Each of them means the same to a user.
        raise _damaged(path, f"{type(error).__name__}: {error}") from error


def _check_summary_crc(path: Path) -> None:
    """Check the footer's CRC-32 of the summary section (the mcap reader does not)."""
    size = path.stat().st_size
    if size < len(MCAP0_MAGIC) + FOOTER_RECORD_BYTES:
        raise _damaged(path, f"{size} bytes is too short for an MCAP file")
    with open(path, "rb") as stream:
        stream.seek(size - len(MCAP0_MAGIC) - FOOTER_RECORD_BYTES)
        footer = stream.read(FOOTER_RECORD_BYTES)
        magic = stream.read(len(MCAP0_MAGIC))
        opcode, length, summary_start, _, summary_crc = struct.unpack("<BQQQI", footer)
        if magic != MCAP0_MAGIC or opcode != Opcode.FOOTER or length != FOOTER_RECORD_BYTES - 9:
            raise _damaged(path, "no MCAP footer at the end: the recording was never finished or is truncated")
        if summary_start == 0:
            raise _damaged(path, "no summary section: the recording was never finished")
        if summary_crc == 0:
            return
        stream.seek(summary_start)
        covered = stream.read(size - len(MCAP0_MAGIC) - 4 - summary_start)
    if zlib.crc32(covered) != summary_crc:
        raise _damaged(path, "the summary section does not match its CRC")


def _read_recorded_signals(path: Path) -> RecordedSignals:
    schemas: dict[int, Schema] = {}
    channels: dict[int, Channel] = {}
    decoders: dict[int, object] = {}
    records: dict[str, dict[str, str]] = {}
    attachments: dict[str, Attachment] = {}
    state_messages: list[tuple[int, object]] = []
    events: list[EventRecord] = []
    factory = DecoderFactory()
    with open(path, "rb") as stream:
        for record in StreamReader(stream, validate_crcs=True).records:
            if isinstance(record, Schema):
                schemas[record.id] = record
            elif isinstance(record, Channel):
                channels[record.id] = record
                if record.topic in (STATE_TOPIC, EVENTS_TOPIC):
                    decoders[record.id] = factory.decoder_for(record.message_encoding, schemas[record.schema_id])
            elif isinstance(record, Message) and record.channel_id in decoders:
                decoded = decoders[record.channel_id](record.data)
                if channels[record.channel_id].topic == STATE_TOPIC:
                    state_messages.append((record.log_time, decoded))
                else:
                    events.append(EventRecord(record.log_time / NANOSECONDS_PER_SECOND, EventKind(decoded.name),
                                              decoded.message))
            elif isinstance(record, Metadata):
                records[record.name] = dict(record.metadata)
            elif isinstance(record, Attachment):
                attachments[record.name] = record
    format_record = records.get(FORMAT_METADATA, {})
    if format_record.get("format") != FORMAT_NAME or format_record.get("version") != FORMAT_VERSION:
        raise _damaged(path, f"no {FORMAT_NAME} v{FORMAT_VERSION} format metadata")
    state_channels = [channel for channel in channels.values() if channel.topic == STATE_TOPIC]
    if len(state_channels) != 1 or CONFIG_ATTACHMENT not in attachments:
        raise _damaged(path, f"expected one {STATE_TOPIC} channel and a {CONFIG_ATTACHMENT} attachment")
    units = state_channels[0].metadata
    signal_paths = format_record["signal_paths"].split("\n")
    missing_units = [signal_path for signal_path in signal_paths if signal_path not in units]
    if missing_units:
        raise _damaged(path, f"no unit in the {STATE_TOPIC} channel metadata for {missing_units}")
    time = np.array([log_time for log_time, _ in state_messages], dtype=np.int64)
    return RecordedSignals(
        application_id=format_record["application_id"],
        time_nanoseconds=time,
        time=time / NANOSECONDS_PER_SECOND,
        revolution=np.array([getattr(message, REVOLUTION_FIELD) for _, message in state_messages], dtype=np.float64),
        signals=tuple(
            TimeSignal(signal_path, units[signal_path], np.array(
                [read_signal_field(message, signal_path) for _, message in state_messages], dtype=np.float64))
            for signal_path in signal_paths
        ),
        events=tuple(sorted(events, key=lambda event: event.time)),
        config_toml=attachments[CONFIG_ATTACHMENT].data.decode("utf-8"),
        metadata=tuple(records.get(RUN_METADATA, {}).items()),
        deflection_scale=float(format_record["deflection_scale"]),
        frame_convention=format_record["frame_convention"],
    )
