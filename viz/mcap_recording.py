"""Flutter-onset recordings as MCAP files (zstd, Foxglove protobuf schemas): the streaming writer and the writer.

Channels (all protobuf; log time = publish time = the run's wall-clock start plus the simulation time, in ns, so
viewers show the real date of the run while ``sim_time`` fields keep the simulation time; the same data and start
give the same bytes):

- ``/state`` ``whirlflutter.recording.State`` (``viz.mcap_state_message``): one message per sample with
  ``sim_time`` [s], ``revolution`` [rev] and every signal as a nested double field (``/state.wing_tip.x_h``);
  channel metadata maps each signal path to its unit;
- ``/scene`` ``foxglove.SceneUpdate`` and ``/tf`` ``foxglove.FrameTransform`` ``world`` -> ``hub``: the 3-D whirl
  picture (``viz.mcap_scene``), by default 32 frames per revolution;
- ``/analysis/<path>`` ``whirlflutter.recording.AnalysisValue`` (``sim_time``, ``value``) per derived series
  (prediction, identified damping, growth; ``viz.recording_analysis``), channel metadata ``unit``, ``label`` and
  ``style``; an identified point is written when its window is complete, with the log time of its window centre;
- ``/events`` ``foxglove.Log``: ``name`` = event kind, ``message`` = text.

Attachment ``config.toml`` (the run's config); metadata records ``run`` (the metadata pairs, in order) and
``whirlflutter_format`` (format, version, application id, display factors, frame convention, signal order, start
time, derived series). ``viz.foxglove_layout`` writes a Foxglove layout for these topics; ``viz.mcap_reader`` reads
the files back.

Speed: the messages of a block are encoded in bulk by numpy (``viz.protobuf_batch``) and handed to the mcap writer.
"""

from __future__ import annotations

import os
from pathlib import Path
from typing import BinaryIO

import mcap
import numpy as np
from foxglove_schemas_protobuf.FrameTransform_pb2 import FrameTransform
from foxglove_schemas_protobuf.Log_pb2 import Log
from foxglove_schemas_protobuf.SceneUpdate_pb2 import SceneUpdate
from google.protobuf.timestamp_pb2 import Timestamp
from mcap.writer import CompressionType, Writer
from mcap_protobuf.schema import build_file_descriptor_set

from viz.errors import RecordingError
from viz.mcap_scene import FoxgloveSceneEncoder
from viz.mcap_state_message import (
    ANALYSIS_FULL_NAME,
    REVOLUTION_FIELD,
    SIM_TIME_FIELD,
    STATE_FULL_NAME,
    StateMessageEncoder,
    analysis_file_descriptor_set,
    encode_analysis_values,
)
from viz.output_file import PendingOutputFile
from viz.recorder_exit import FinishOnExit
from viz.recording_data import (
    DEFAULT_SCENE_FRAMES_PER_REVOLUTION,
    NANOSECONDS_PER_SECOND,
    EventKind,
    EventRecord,
    RecordingBlock,
    RecordingData,
    RecordingHeader,
    check_final_metadata,
    check_frames_per_revolution,
    scene_frame_indices,
    time_to_nanoseconds,
)

FORMAT_NAME = "whirlflutter-flutter-onset"
FORMAT_VERSION = "2"
LIBRARY = f"whirlflutter {FORMAT_NAME} v{FORMAT_VERSION}; mcap-python {mcap.__version__}"

STATE_TOPIC = "/state"
SCENE_TOPIC = "/scene"
TRANSFORM_TOPIC = "/tf"
EVENTS_TOPIC = "/events"
ANALYSIS_TOPIC_ROOT = "/analysis"
CONFIG_ATTACHMENT = "config.toml"
CONFIG_MEDIA_TYPE = "application/toml"
RUN_METADATA = "run"
FORMAT_METADATA = "whirlflutter_format"

CHUNK_SIZE_BYTES = 4 * 1024 * 1024

LOG_LEVELS = {
    EventKind.TRIM_CONVERGED: Log.Level.INFO,
    EventKind.DAMPING_ZERO_CROSSING: Log.Level.WARNING,
    EventKind.AMPLITUDE_LIMIT: Log.Level.WARNING,
    EventKind.PARAMETER_CHANGE: Log.Level.INFO,
    EventKind.INTERRUPTED: Log.Level.ERROR,
    EventKind.INFO: Log.Level.INFO,
}


def analysis_topic(path: str) -> str:
    """Topic of a derived series, e.g. ``/analysis/damping/identified/c``."""
    return f"{ANALYSIS_TOPIC_ROOT}/{path}"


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
        self._scene = FoxgloveSceneEncoder(header)
        self._start = header.start_time_unix_nanoseconds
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
        if self.header.analysis:
            schema = writer.register_schema(ANALYSIS_FULL_NAME, "protobuf", analysis_file_descriptor_set())
            for spec in self.header.analysis:
                channels[analysis_topic(spec.path)] = writer.register_channel(
                    analysis_topic(spec.path), "protobuf", schema,
                    {"unit": spec.unit, "label": spec.label, "style": spec.style.value})
        return channels

    def _write_static_parts(self) -> None:
        header = self.header
        timeline = header.parameter_timeline
        self._writer.add_attachment(create_time=self._start, log_time=self._start, name=CONFIG_ATTACHMENT,
                                    media_type=CONFIG_MEDIA_TYPE, data=header.config_toml.encode("utf-8"))
        self._writer.add_metadata(FORMAT_METADATA, {
            "format": FORMAT_NAME,
            "version": FORMAT_VERSION,
            "application_id": header.application_id,
            "deflection_scale": repr(header.deflection_scale),
            "blade_deflection_scale": repr(header.blade_deflection_scale),
            "frame_convention": header.frame_convention,
            "signal_paths": "\n".join(spec.path for spec in header.signals),
            "analysis_paths": "\n".join(spec.path for spec in header.analysis),
            "blade_count": str(header.scene_shape.blade_count),
            "start_time_unix_nanoseconds": str(header.start_time_unix_nanoseconds),
            "seconds_per_revolution": repr(header.seconds_per_revolution),
            "parameter_timeline": "" if timeline is None else timeline.signal_path,
        })

    def _record_interruption(self, event: EventRecord) -> None:
        self._write_event(event)

    def append(self, block: RecordingBlock) -> None:
        """Record the consecutive samples of ``block``: states, scene frames and events in log-time order, then the
        derived points that the block completed."""
        if self._closed:
            raise RecordingError(f"{self.path} is already finished: open a new McapRecorder to record more")
        if not isinstance(block, RecordingBlock):
            raise RecordingError(f"append to {self.path} needs a RecordingBlock, got {type(block).__name__}")
        block.check_matches(self.header)
        block.check_follows(self._last_time_nanoseconds, self.path)
        time_nanoseconds = time_to_nanoseconds(block.time)
        log_times = (self._start + time_nanoseconds).tolist()
        values = np.stack([signal.values for signal in block.signals], axis=1)
        states = self._state.encode_batch(block.time, block.revolution, values)
        frames, self._last_scene_slot = scene_frame_indices(
            block.revolution, self.scene_frames_per_revolution, self._last_scene_slot)
        scene_messages = dict(zip(frames.tolist(), self._scene.encode(
            block.scene, block.revolution, frames, np.asarray(log_times, dtype=np.int64)[frames])))
        events = sorted(block.events, key=lambda event: event.time)
        event_times = time_to_nanoseconds(np.array([event.time for event in events]))
        next_event = 0
        state_channel = self._channels[STATE_TOPIC]
        scene_channel = self._channels[SCENE_TOPIC]
        transform_channel = self._channels[TRANSFORM_TOPIC]
        add = self._writer.add_message
        for sample, log_time in enumerate(log_times):
            while next_event < len(events) and self._start + event_times[next_event] <= log_time:
                self._write_event(events[next_event])
                next_event += 1
            add(channel_id=state_channel, log_time=log_time, data=states[sample].tobytes(), publish_time=log_time)
            scene = scene_messages.get(sample)
            if scene is not None:
                add(channel_id=transform_channel, log_time=log_time, data=scene[1], publish_time=log_time)
                add(channel_id=scene_channel, log_time=log_time, data=scene[0], publish_time=log_time)
        for event in events[next_event:]:
            self._write_event(event)
        for points in block.analysis:
            channel = self._channels[analysis_topic(points.path)]
            encoded = encode_analysis_values(points.time, points.values)
            for row, log_time in enumerate((self._start + time_to_nanoseconds(points.time)).tolist()):
                add(channel_id=channel, log_time=log_time, data=encoded[row].tobytes(), publish_time=log_time)
        self._samples += block.sample_count
        self._last_time_nanoseconds = int(time_nanoseconds[-1])
        self._last_time = float(block.time[-1])

    def _write_event(self, event: EventRecord) -> None:
        log_time = self._start + int(time_to_nanoseconds(np.array([event.time]))[0])
        seconds, nanos = divmod(log_time, NANOSECONDS_PER_SECOND)
        self._writer.add_message(channel_id=self._channels[EVENTS_TOPIC], log_time=log_time, publish_time=log_time,
                                 data=Log(timestamp=Timestamp(seconds=seconds, nanos=nanos),
                                          level=LOG_LEVELS[event.kind], message=event.text,
                                          name=event.kind.value).SerializeToString(deterministic=True))

    def close(self, final_metadata: tuple[tuple[str, str], ...] = ()) -> Path:
        """Write the run metadata (the header's pairs and ``final_metadata``, those known only at the end), the
        summary (indexes, statistics, CRCs), and rename the file into place (idempotent)."""
        if self._closed:
            return self.path
        self._closed = True
        try:
            self._writer.add_metadata(RUN_METADATA, dict(check_final_metadata(self.header.metadata, final_metadata)))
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
