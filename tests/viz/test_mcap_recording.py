"""MCAP recordings: round trip through the mcap reader with CRC validation, Foxglove schemas, streaming, safety.

Storage precision: signals, revolutions and ``sim_time`` are exact float64 protobuf doubles; log times are integer
nanoseconds; 3-D scene points are rounded to float32 (as in the .rrd) and stored as doubles.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from mcap.reader import make_reader
from mcap_protobuf.decoder import DecoderFactory

from tests.viz.conftest import START_TIME_UNIX_NANOSECONDS, synthetic_recording_data
from viz.errors import RecordingError
from viz.mcap_reader import read_mcap
from viz.mcap_recording import McapRecorder, write_mcap
from viz.recording_data import EventKind, RecordingData, TimeSignal, time_to_nanoseconds


def _decoded(path: Path, topic: str) -> list[tuple[int, int, object]]:
    """(log time, publish time, decoded message) of a topic, read independently with CRC validation."""
    with open(path, "rb") as stream:
        reader = make_reader(stream, validate_crcs=True, decoder_factories=[DecoderFactory()])
        return [(message.log_time, message.publish_time, decoded)
                for _, _, message, decoded in reader.iter_decoded_messages(topics=[topic])]


def _points(line: object) -> np.ndarray:
    return np.array([[point.x, point.y, point.z] for point in line.points])


def _assert_signals_equal(recorded_signals: tuple[TimeSignal, ...], written: tuple[TimeSignal, ...]) -> None:
    assert [(s.path, s.unit) for s in recorded_signals] == [(s.path, s.unit) for s in written]
    for read, expected in zip(recorded_signals, written, strict=True):
        assert np.array_equal(read.values, expected.values), read.path


def test_round_trip_is_exact_for_signals_config_metadata_and_events(
    tmp_path: Path, recording_data: RecordingData
) -> None:
    path = write_mcap(recording_data, tmp_path / "onset.mcap")
    recorded = read_mcap(path)
    assert recorded.application_id == "whirlflutter_synthetic"
    assert np.array_equal(recorded.time_nanoseconds, time_to_nanoseconds(recording_data.time))
    assert np.array_equal(recorded.revolution, recording_data.revolution)
    _assert_signals_equal(recorded.signals, recording_data.signals)
    assert recorded.config_toml == recording_data.config_toml
    assert recorded.metadata == recording_data.metadata
    assert recorded.deflection_scale == recording_data.scene.deflection_scale
    assert recorded.frame_convention == recording_data.scene.frame_convention
    assert [(e.kind, e.text) for e in recorded.events] == [(e.kind, e.text) for e in recording_data.events]


def test_independent_reader_sees_foxglove_schemas_state_fields_and_attachment(
    tmp_path: Path, recording_data: RecordingData
) -> None:
    path = write_mcap(recording_data, tmp_path / "onset.mcap")
    with open(path, "rb") as stream:
        reader = make_reader(stream, validate_crcs=True, decoder_factories=[DecoderFactory()])
        summary = reader.get_summary()
        topics = {channel.topic: summary.schemas[channel.schema_id].name for channel in summary.channels.values()}
        compressions = {chunk.compression for chunk in summary.chunk_indexes}
        (attachment,) = list(reader.iter_attachments())
        metadata = {record.name: record.metadata for record in reader.iter_metadata()}
        state_units = next(c.metadata for c in summary.channels.values() if c.topic == "/state")
    assert topics == {"/state": "whirlflutter.recording.State", "/scene": "foxglove.SceneUpdate",
                      "/tf": "foxglove.FrameTransform", "/events": "foxglove.Log"}
    assert compressions == {"zstd"}
    assert (attachment.name, attachment.media_type) == ("config.toml", "application/toml")
    assert attachment.data.decode("utf-8") == recording_data.config_toml
    assert list(metadata["run"].items()) == list(recording_data.metadata)
    assert state_units["wing_tip/x_h"] == "m" and state_units["flight/inflow_ratio"] == "1"
    states = _decoded(path, "/state")
    expected_times = (START_TIME_UNIX_NANOSECONDS + time_to_nanoseconds(recording_data.time)).tolist()
    assert [log_time for log_time, _, _ in states] == expected_times
    assert [publish_time for _, publish_time, _ in states] == expected_times
    assert np.array_equal([state.sim_time for _, _, state in states], recording_data.time)
    assert np.array_equal([state.wing_tip.z_h for _, _, state in states], recording_data.signals[2].values)
    assert np.array_equal([state.blade_2.tip_flap for _, _, state in states],
                          next(s for s in recording_data.signals if s.path == "blade_2/tip_flap").values)
    logs = _decoded(path, "/events")
    assert [(log.name, log.message) for _, _, log in logs] == [
        (event.kind.value, event.text) for event in recording_data.events]


def test_scene_and_hub_frame_are_float32_rounded_at_every_sample(
    tmp_path: Path, recording_data: RecordingData
) -> None:
    path = write_mcap(recording_data, tmp_path / "onset.mcap", scene_frames_per_revolution=None)
    scene = recording_data.scene
    updates = _decoded(path, "/scene")
    assert len(updates) == recording_data.sample_count
    for sample, (_, _, update) in enumerate(updates):
        entities = {entity.id: entity for entity in update.entities}
        assert set(entities) == {"wing", "wing_surface", "pylon", "nacelle", "hub", "hub_trail", "blade_1", "blade_2"}
        assert all(entity.frame_id == "world" for entity in entities.values())
        assert np.array_equal(_points(entities["wing"].lines[0]), scene.wing_line[sample].astype(np.float32))
        assert np.array_equal(_points(entities["pylon"].lines[0]), scene.pylon_line[sample].astype(np.float32))
        for blade in range(2):
            assert np.array_equal(_points(entities[f"blade_{blade + 1}"].lines[0]),
                                  scene.blade_lines[sample, blade].astype(np.float32))
    transforms = _decoded(path, "/tf")
    translation = np.array([[t.translation.x, t.translation.y, t.translation.z] for _, _, t in transforms])
    rotation = np.array([[t.rotation.x, t.rotation.y, t.rotation.z, t.rotation.w] for _, _, t in transforms])
    assert {(t.parent_frame_id, t.child_frame_id) for _, _, t in transforms} == {("world", "hub")}
    assert np.array_equal(translation, scene.hub.astype(np.float32))
    assert np.array_equal(rotation, scene.hub_orientation)


def test_scene_keeps_32_frames_per_revolution_by_default(tmp_path: Path) -> None:
    data = synthetic_recording_data(revolutions=2, samples_per_revolution=64)
    path = write_mcap(data, tmp_path / "onset.mcap")
    updates = _decoded(path, "/scene")
    assert [log_time for log_time, _, _ in updates] == (
        START_TIME_UNIX_NANOSECONDS + time_to_nanoseconds(data.time[::2])).tolist()
    assert read_mcap(path).time.size == 128


def test_same_data_gives_identical_bytes(tmp_path: Path, recording_data: RecordingData) -> None:
    first = write_mcap(recording_data, tmp_path / "first.mcap")
    second = write_mcap(recording_data, tmp_path / "second.mcap")
    assert first.read_bytes() == second.read_bytes()


def test_interrupted_stream_leaves_a_valid_file_with_the_samples_written(
    tmp_path: Path, recording_data: RecordingData
) -> None:
    path = tmp_path / "interrupted.mcap"
    blocks = recording_data.blocks(32)
    with pytest.raises(KeyboardInterrupt):
        with McapRecorder(path, recording_data.header) as recorder:
            recorder.append(blocks[0])
            recorder.append(blocks[1])
            raise KeyboardInterrupt
    assert sorted(p.name for p in tmp_path.iterdir()) == ["interrupted.mcap"]
    recorded = read_mcap(path)
    assert np.array_equal(recorded.time_nanoseconds, time_to_nanoseconds(recording_data.time[:64]))
    _assert_signals_equal(recorded.signals, recording_data.block(0, 64).signals)
    *written_events, interrupted = recorded.events
    assert [(e.kind, e.text) for e in written_events] == [(e.kind, e.text) for e in blocks[0].events + blocks[1].events]
    assert interrupted.kind is EventKind.INTERRUPTED
    assert "KeyboardInterrupt after 64 samples" in interrupted.text
    assert len(_decoded(path, "/state")) == 64


def test_existing_file_is_kept_unless_forced(tmp_path: Path, recording_data: RecordingData) -> None:
    path = tmp_path / "onset.mcap"
    path.write_bytes(b"precious")
    with pytest.raises(RecordingError, match=r"onset\.mcap already exists: .*force=True"):
        write_mcap(recording_data, path)
    assert path.read_bytes() == b"precious"
    assert [p.name for p in tmp_path.iterdir()] == ["onset.mcap"]
    write_mcap(recording_data, path, force=True)
    assert read_mcap(path).time.size == recording_data.sample_count
    assert [p.name for p in tmp_path.iterdir()] == ["onset.mcap"]


@pytest.mark.parametrize("damage", ["truncated", "foreign", "empty", "rrd"])
def test_truncated_or_foreign_file_raises_recording_error(
    tmp_path: Path, recording_data: RecordingData, damage: str
) -> None:
    original = write_mcap(recording_data, tmp_path / "onset.mcap").read_bytes()
    damaged = {
        "truncated": original[: len(original) // 2],
        "foreign": b"[flight]\ninflow_ratio = 0.8\n" * 20,
        "empty": b"",
        "rrd": b"RRF2" + bytes(200),
    }[damage]
    path = tmp_path / "damaged.mcap"
    path.write_bytes(damaged)
    with pytest.raises(RecordingError, match=r"damaged\.mcap is not a readable whirlflutter MCAP recording"):
        read_mcap(path)


def test_every_flipped_byte_is_detected(tmp_path: Path, recording_data: RecordingData) -> None:
    """Chunk CRCs, the data-section CRC and the summary CRC together cover every byte of the file."""
    original = write_mcap(recording_data, tmp_path / "onset.mcap").read_bytes()
    path = tmp_path / "flipped.mcap"
    for position in np.linspace(0, len(original) - 1, 80).astype(int):
        flipped = bytearray(original)
        flipped[position] ^= 0x5A
        path.write_bytes(bytes(flipped))
        with pytest.raises(RecordingError, match="not a readable whirlflutter MCAP recording"):
            read_mcap(path)
