"""Rerun .rrd recordings: round trip through ``rerun.chunk.RrdReader``, ``rerun rrd verify``, streaming, safety.

Storage precision: signals, revolutions and events are exact (float64 / text); time is stored as integer
nanoseconds; 3-D scene positions are float32 (Rerun's storage of positions), so they are compared to float32.
"""

from __future__ import annotations

import subprocess
from pathlib import Path

import numpy as np
import pyarrow as pa
import pytest
from rerun.chunk import RrdReader

from tests.viz.conftest import DEFLECTION_SCALE, synthetic_recording_data
from viz.errors import RecordingError
from viz.recording_data import EventKind, RecordingData, TimeSignal, time_to_nanoseconds
from viz.rerun_reader import read_rrd_signals
from viz.rerun_recording import RrdRecorder, write_rrd
from viz.viewer import rerun_executable


def _rerun(*arguments: str) -> subprocess.CompletedProcess[str]:
    return subprocess.run([str(rerun_executable()), *arguments], capture_output=True, text=True, timeout=120,
                          stdin=subprocess.DEVNULL, check=False)


def _chunks(path: Path, entity: str) -> list[pa.RecordBatch]:
    store = RrdReader(path).store()
    return [chunk.to_record_batch() for chunk in store.stream().filter(content=entity).to_chunks()
            if not chunk.is_static]


def _strips(path: Path, entity: str) -> tuple[np.ndarray, list[list[np.ndarray]]]:
    """Sim time [ns] and, per row, the strips (points, 3) of a LineStrips3D entity, read independently."""
    batches = _chunks(path, entity)
    time = np.concatenate([batch.column("sim_time").cast(pa.int64()).to_numpy() for batch in batches])
    rows = [row for batch in batches for row in batch.column("LineStrips3D:strips").to_pylist()]
    return time, [[np.array(strip, dtype=np.float32) for strip in row] for row in rows]


def _assert_signals_equal(recorded_signals: tuple[TimeSignal, ...], written: tuple[TimeSignal, ...]) -> None:
    assert [(s.path, s.unit) for s in recorded_signals] == [(s.path, s.unit) for s in written]
    for read, expected in zip(recorded_signals, written, strict=True):
        assert read.values.dtype == np.float64
        assert np.array_equal(read.values, expected.values), read.path


def test_round_trip_is_exact_for_signals_config_metadata_and_events(
    tmp_path: Path, recording_data: RecordingData
) -> None:
    path = write_rrd(recording_data, tmp_path / "onset.rrd")
    recorded = read_rrd_signals(path)
    assert recorded.application_id == "whirlflutter_synthetic"
    assert np.array_equal(recorded.time_nanoseconds, time_to_nanoseconds(recording_data.time))
    assert np.max(np.abs(recorded.time - recording_data.time)) <= 0.5e-9
    assert np.array_equal(recorded.revolution, recording_data.revolution)
    _assert_signals_equal(recorded.signals, recording_data.signals)
    assert recorded.config_toml == recording_data.config_toml
    assert recorded.metadata == recording_data.metadata
    assert recorded.deflection_scale == DEFLECTION_SCALE
    assert recorded.frame_convention == recording_data.scene.frame_convention
    assert [(e.kind, e.text) for e in recorded.events] == [(e.kind, e.text) for e in recording_data.events]
    assert [e.time for e in recorded.events] == [
        round(e.time * 1e9) / 1e9 for e in recording_data.events]


def test_rrd_verify_passes_and_rejects_a_truncated_copy(tmp_path: Path, recording_data: RecordingData) -> None:
    path = write_rrd(recording_data, tmp_path / "onset.rrd")
    verified = _rerun("rrd", "verify", str(path))
    assert verified.returncode == 0, verified.stderr
    assert "1 file verified without error" in verified.stdout + verified.stderr
    truncated = tmp_path / "truncated.rrd"
    truncated.write_bytes(path.read_bytes()[:-100])
    assert _rerun("rrd", "verify", str(truncated)).returncode != 0


def test_scene_is_stored_as_float32_line_strips_at_every_sample(tmp_path: Path, recording_data: RecordingData) -> None:
    path = write_rrd(recording_data, tmp_path / "onset.rrd", scene_frames_per_revolution=None)
    scene = recording_data.scene
    time, blades = _strips(path, "/scene/blades")
    assert np.array_equal(time, time_to_nanoseconds(recording_data.time))
    assert np.array_equal(np.array(blades), scene.blade_lines.astype(np.float32))
    _, airframe = _strips(path, "/scene/airframe")
    assert np.array_equal(np.array([wing for wing, _ in airframe]), scene.wing_line.astype(np.float32))
    assert np.array_equal(np.array([pylon for _, pylon in airframe]), scene.pylon_line.astype(np.float32))
    transform = _chunks(path, "/scene/hub_frame")[0]
    translation = np.array(transform.column("Transform3D:translation").to_pylist(), dtype=np.float32)
    assert np.array_equal(translation.reshape(-1, 3), scene.hub.astype(np.float32))
    quaternion = np.array(transform.column("Transform3D:quaternion").to_pylist(), dtype=np.float32)
    assert np.array_equal(quaternion.reshape(-1, 4), scene.hub_orientation.astype(np.float32))


def test_scene_keeps_32_frames_per_revolution_by_default(tmp_path: Path) -> None:
    data = synthetic_recording_data(revolutions=2, samples_per_revolution=64)
    path = write_rrd(data, tmp_path / "onset.rrd")
    time, blades = _strips(path, "/scene/blades")
    assert np.array_equal(time, time_to_nanoseconds(data.time[::2]))
    assert np.array_equal(np.array(blades), data.scene.blade_lines[::2].astype(np.float32))
    assert read_rrd_signals(path).time.size == 128


def test_signal_views_and_deflection_scale_are_in_the_default_blueprint(
    tmp_path: Path, recording_data: RecordingData
) -> None:
    path = write_rrd(recording_data, tmp_path / "onset.rrd")
    reader = RrdReader(path)
    (blueprint,) = reader.blueprints()
    names, origins = set(), set()
    for chunk in reader.store(store=blueprint).stream().to_chunks():
        batch = chunk.to_record_batch()
        if "ViewBlueprint:display_name" in batch.column_names:
            names.update(name for row in batch.column("ViewBlueprint:display_name").to_pylist() for name in row)
            origins.update(origin for row in batch.column("ViewBlueprint:space_origin").to_pylist() for origin in row)
    assert names == {
        "Whirl: wing and pylon deflections x10, blades x2",
        "Wing tip [m], last 4 rev", "Wing tip [rad], last 4 rev", "Hub flap, coning [rad], last 4 rev",
        "Wing tip translations [m]", "Wing tip rotations [rad]", "Rotor hub flap (teeter, gimbal tilt) and coning [rad]",
        "Blade tip deflections [m]", "Blade tip torsion [rad]", "Rotor azimuth [rad]", "Collective pitch [rad]",
        "Inflow ratio [1]", "Events", "Config TOML", "Scene note",
    }
    assert {"/signals/wing_tip_translations", "/signals/blade_deflections", "/scene", "/events"} <= origins


def test_same_data_gives_the_same_recording_and_other_data_another(
    tmp_path: Path, recording_data: RecordingData
) -> None:
    first = write_rrd(recording_data, tmp_path / "first.rrd")
    second = write_rrd(recording_data, tmp_path / "second.rrd")
    compared = _rerun("rrd", "compare", str(first), str(second))
    assert compared.returncode == 0, compared.stderr
    assert RrdReader(first).recordings()[0].recording_id == RrdReader(second).recordings()[0].recording_id
    other_data = synthetic_recording_data(revolutions=3, samples_per_revolution=31)
    other = write_rrd(other_data, tmp_path / "other.rrd")
    assert _rerun("rrd", "compare", str(first), str(other)).returncode != 0
    assert RrdReader(other).recordings()[0].recording_id != RrdReader(first).recordings()[0].recording_id


def test_interrupted_stream_leaves_a_valid_file_with_the_samples_written(
    tmp_path: Path, recording_data: RecordingData
) -> None:
    path = tmp_path / "interrupted.rrd"
    blocks = recording_data.blocks(32)
    with pytest.raises(KeyboardInterrupt):
        with RrdRecorder(path, recording_data.header) as recorder:
            recorder.append(blocks[0])
            recorder.append(blocks[1])
            raise KeyboardInterrupt
    assert sorted(p.name for p in tmp_path.iterdir()) == ["interrupted.rrd"]
    assert _rerun("rrd", "verify", str(path)).returncode == 0
    recorded = read_rrd_signals(path)
    assert np.array_equal(recorded.time_nanoseconds, time_to_nanoseconds(recording_data.time[:64]))
    _assert_signals_equal(recorded.signals, recording_data.block(0, 64).signals)
    *written_events, interrupted = recorded.events
    assert [(e.kind, e.text) for e in written_events] == [(e.kind, e.text) for e in blocks[0].events + blocks[1].events]
    assert interrupted.kind is EventKind.INTERRUPTED
    assert interrupted.time == round(recording_data.time[63] * 1e9) / 1e9
    assert "KeyboardInterrupt after 64 samples" in interrupted.text


def test_interrupt_inside_append_keeps_exactly_the_finished_blocks(
    tmp_path: Path, recording_data: RecordingData, monkeypatch: pytest.MonkeyPatch
) -> None:
    """Ctrl-C while a block is half sent: the reader returns the blocks the recorder finished, digests intact."""
    path = tmp_path / "interrupted.rrd"
    blocks = recording_data.blocks(32)
    with pytest.raises(KeyboardInterrupt):
        with RrdRecorder(path, recording_data.header) as recorder:
            recorder.append(blocks[0])

            def interrupted_scene(block: object, first: bool) -> int:
                raise KeyboardInterrupt

            monkeypatch.setattr(recorder._scene, "log_block", interrupted_scene)
            recorder.append(blocks[1])
    assert _rerun("rrd", "verify", str(path)).returncode == 0
    recorded = read_rrd_signals(path)
    assert np.array_equal(recorded.time_nanoseconds, time_to_nanoseconds(recording_data.time[:32]))
    _assert_signals_equal(recorded.signals, blocks[0].signals)
    assert [e.kind for e in recorded.events] == [*(e.kind for e in blocks[0].events), EventKind.INTERRUPTED]


def test_out_of_order_block_raises_and_keeps_the_earlier_samples(
    tmp_path: Path, recording_data: RecordingData
) -> None:
    path = tmp_path / "onset.rrd"
    blocks = recording_data.blocks(48)
    with pytest.raises(RecordingError, match="not after the last recorded sample"):
        with RrdRecorder(path, recording_data.header) as recorder:
            recorder.append(blocks[0])
            recorder.append(blocks[0])
    assert read_rrd_signals(path).time.size == 48


def test_existing_file_is_kept_unless_forced(tmp_path: Path, recording_data: RecordingData) -> None:
    path = tmp_path / "onset.rrd"
    path.write_bytes(b"precious")
    with pytest.raises(RecordingError, match=r"onset\.rrd already exists: .*force=True"):
        write_rrd(recording_data, path)
    assert path.read_bytes() == b"precious"
    assert [p.name for p in tmp_path.iterdir()] == ["onset.rrd"]
    write_rrd(recording_data, path, force=True)
    assert read_rrd_signals(path).time.size == recording_data.sample_count
    assert [p.name for p in tmp_path.iterdir()] == ["onset.rrd"]


def test_missing_directory_is_reported(tmp_path: Path, recording_data: RecordingData) -> None:
    with pytest.raises(RecordingError, match="does not exist: create it first"):
        write_rrd(recording_data, tmp_path / "no" / "onset.rrd")


@pytest.mark.parametrize("damage", ["truncated", "foreign", "empty", "zeroed"])
def test_damaged_or_foreign_file_raises_recording_error(
    tmp_path: Path, recording_data: RecordingData, damage: str
) -> None:
    original = write_rrd(recording_data, tmp_path / "onset.rrd").read_bytes()
    damaged = {
        "truncated": original[: len(original) // 2],
        "foreign": b"[flight]\ninflow_ratio = 0.8\n" * 20,
        "empty": b"",
        "zeroed": original[: len(original) // 2] + bytes(300) + original[len(original) // 2 + 300:],
    }[damage]
    path = tmp_path / "damaged.rrd"
    path.write_bytes(damaged)
    with pytest.raises(RecordingError, match=r"damaged\.rrd is not a readable whirlflutter \.rrd recording"):
        read_rrd_signals(path)


def test_flipped_bytes_never_give_wrong_signals(tmp_path: Path, recording_data: RecordingData) -> None:
    """The .rrd has no checksums; the reader's SHA-256 digests must catch what the decoder does not, and a chunk
    that would abort rerun's decoder (a panic in a worker thread) is caught by the reader's child-process probe."""
    original = write_rrd(recording_data, tmp_path / "onset.rrd").read_bytes()
    path = tmp_path / "flipped.rrd"
    refused = 0
    for position in np.linspace(0, len(original) - 1, 10).astype(int):
        flipped = bytearray(original)
        flipped[position] ^= 0x5A
        path.write_bytes(bytes(flipped))
        try:
            recorded = read_rrd_signals(path)
        except RecordingError:
            refused += 1
            continue
        _assert_signals_equal(recorded.signals, recording_data.signals)
        assert recorded.config_toml == recording_data.config_toml
        assert recorded.metadata == recording_data.metadata
    assert refused >= 3


def test_reading_a_missing_file_says_so(tmp_path: Path) -> None:
    with pytest.raises(RecordingError, match=r"missing\.rrd does not exist"):
        read_rrd_signals(tmp_path / "missing.rrd")
