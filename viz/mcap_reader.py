"""Reading back a flutter-onset MCAP recording written by ``viz.mcap_recording`` (re-analysis, tests).

Every CRC is validated (chunks, data section, summary section), so a damaged byte is reported, never read as a wrong
number. Times come back as simulation times: log time less the run's start.
"""

from __future__ import annotations

import os
import struct
import zlib
from pathlib import Path

import numpy as np
from mcap.opcode import Opcode
from mcap.records import Attachment, Channel, Message, Metadata, Schema
from mcap.stream_reader import StreamReader
from mcap_protobuf.decoder import DecoderFactory

from viz.errors import RecordingError
from viz.mcap_recording import (
    ANALYSIS_TOPIC_ROOT,
    CONFIG_ATTACHMENT,
    EVENTS_TOPIC,
    FORMAT_METADATA,
    FORMAT_NAME,
    FORMAT_VERSION,
    RUN_METADATA,
    STATE_TOPIC,
)
from viz.mcap_state_message import REVOLUTION_FIELD, VALUE_FIELD, read_signal_field
from viz.recording_analysis import AnalysisSeries, AnalysisSpec, SeriesStyle
from viz.recording_data import (
    NANOSECONDS_PER_SECOND,
    EventKind,
    EventRecord,
    RecordedSignals,
    TimeSignal,
)

MCAP0_MAGIC = b"\x89MCAP0\r\n"
FOOTER_RECORD_BYTES = 29
"""Footer record: opcode (1), length (8), summary start (8), summary offset start (8), summary CRC (4)."""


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
    event_messages: list[tuple[int, object]] = []
    analysis_messages: dict[str, list[tuple[int, float]]] = {}
    factory = DecoderFactory()
    with open(path, "rb") as stream:
        for record in StreamReader(stream, validate_crcs=True).records:
            if isinstance(record, Schema):
                schemas[record.id] = record
            elif isinstance(record, Channel):
                channels[record.id] = record
                if record.topic in (STATE_TOPIC, EVENTS_TOPIC) or record.topic.startswith(ANALYSIS_TOPIC_ROOT + "/"):
                    decoders[record.id] = factory.decoder_for(record.message_encoding, schemas[record.schema_id])
            elif isinstance(record, Message) and record.channel_id in decoders:
                decoded = decoders[record.channel_id](record.data)
                topic = channels[record.channel_id].topic
                if topic == STATE_TOPIC:
                    state_messages.append((record.log_time, decoded))
                elif topic == EVENTS_TOPIC:
                    event_messages.append((record.log_time, decoded))
                else:
                    analysis_messages.setdefault(topic, []).append((record.log_time, getattr(decoded, VALUE_FIELD)))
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
    start = int(format_record["start_time_unix_nanoseconds"])
    time = np.array([log_time for log_time, _ in state_messages], dtype=np.int64) - start
    events = [EventRecord((log_time - start) / NANOSECONDS_PER_SECOND, EventKind(decoded.name), decoded.message)
              for log_time, decoded in event_messages]
    analysis = []
    by_topic = {channel.topic: channel for channel in channels.values()}
    for analysis_path in filter(None, format_record.get("analysis_paths", "").split("\n")):
        topic = f"{ANALYSIS_TOPIC_ROOT}/{analysis_path}"
        metadata = by_topic[topic].metadata
        points = sorted(analysis_messages.get(topic, []))
        analysis.append(AnalysisSeries(
            AnalysisSpec(analysis_path, metadata["unit"], metadata["label"], SeriesStyle(metadata["style"])),
            np.array([log_time - start for log_time, _ in points], dtype=np.int64) / NANOSECONDS_PER_SECOND,
            np.array([value for _, value in points], dtype=np.float64)))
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
        blade_deflection_scale=float(format_record["blade_deflection_scale"]),
        frame_convention=format_record["frame_convention"],
        start_time_unix_nanoseconds=start,
        analysis=tuple(analysis),
    )
