"""The recording input contract: validation with clear errors, block splitting and scene frame selection."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from tests.viz.conftest import synthetic_recording_data
from viz.errors import RecordingError
from viz.recording_data import (
    EventKind,
    EventRecord,
    RecordingData,
    SceneSeries,
    SignalSpec,
    TimeSignal,
    scene_frame_indices,
    time_to_nanoseconds,
)


def _with(data: RecordingData, **changes: object) -> RecordingData:
    fields = {field.name: getattr(data, field.name) for field in dataclasses.fields(data) if field.init}
    fields.update(changes)
    return RecordingData(**fields)


def test_signal_with_wrong_length_is_named_in_the_error(recording_data: RecordingData) -> None:
    signals = (*recording_data.signals[:-1], TimeSignal("blade_2/tip_torsion", "rad", np.zeros(5)))
    with pytest.raises(RecordingError, match=r"'blade_2/tip_torsion' has 5 samples but time has 96"):
        _with(recording_data, signals=signals)


@pytest.mark.parametrize(
    ("path", "message"),
    [
        ("wing tip/x_h", "not valid"),
        ("wing_tip//x_h", "not valid"),
        ("wing_tip/x_h/", "not valid"),
        ("flügel/x", "not valid"),
        ("sim_time/x", "reserved"),
        ("revolution", "reserved"),
    ],
)
def test_invalid_signal_paths_are_refused(path: str, message: str) -> None:
    with pytest.raises(RecordingError, match=message):
        SignalSpec(path, "m")


def test_a_path_cannot_be_both_a_signal_and_a_group(recording_data: RecordingData) -> None:
    signals = (*recording_data.signals, TimeSignal("rotor", "rad", np.zeros(recording_data.sample_count)))
    with pytest.raises(RecordingError, match=r"'rotor' is a prefix of 'rotor/teeter'"):
        _with(recording_data, signals=signals)


def test_duplicate_signal_is_refused(recording_data: RecordingData) -> None:
    with pytest.raises(RecordingError, match=r"'wing_tip/x_h' appears twice"):
        _with(recording_data, signals=(*recording_data.signals, recording_data.signals[0]))


def test_non_finite_value_is_located(recording_data: RecordingData) -> None:
    values = recording_data.signals[0].values.copy()
    values[17] = np.nan
    with pytest.raises(RecordingError, match=r"'wing_tip/x_h' values is not finite at index \(17,\)"):
        TimeSignal("wing_tip/x_h", "m", values)


def test_time_must_increase_by_at_least_a_nanosecond(recording_data: RecordingData) -> None:
    time = recording_data.time.copy()
    time[10] = time[9] + 4e-10
    with pytest.raises(RecordingError, match="between samples 9 and 10"):
        _with(recording_data, time=time)
    backwards = recording_data.time.copy()
    backwards[[3, 4]] = backwards[[4, 3]]
    with pytest.raises(RecordingError, match="between samples 3 and 4"):
        _with(recording_data, time=backwards)


def test_negative_time_and_decreasing_revolution_are_refused(recording_data: RecordingData) -> None:
    with pytest.raises(RecordingError, match="start at t >= 0"):
        _with(recording_data, time=recording_data.time - 1.0)
    revolution = recording_data.revolution.copy()
    revolution[50] = 0.0
    with pytest.raises(RecordingError, match="decreases after sample 49"):
        _with(recording_data, revolution=revolution)


def test_invalid_config_toml_is_refused(recording_data: RecordingData) -> None:
    with pytest.raises(RecordingError, match="config_toml is not valid TOML"):
        _with(recording_data, config_toml="model = \n")


def test_metadata_must_be_unique_string_pairs(recording_data: RecordingData) -> None:
    with pytest.raises(RecordingError, match="'model' appears twice"):
        _with(recording_data, metadata=(("model", "a"), ("model", "b")))
    with pytest.raises(RecordingError, match="not a \\(key, value\\) pair"):
        _with(recording_data, metadata=(("model", 3),))
    with pytest.raises(RecordingError, match="tuple of \\(key, value\\)"):
        _with(recording_data, metadata={"model": "rigid"})


def test_events_after_the_last_sample_are_refused(recording_data: RecordingData) -> None:
    late = EventRecord(float(recording_data.time[-1]) + 1.0, EventKind.INFO, "too late")
    with pytest.raises(RecordingError, match="outside the recorded time"):
        _with(recording_data, events=(late,))
    with pytest.raises(RecordingError, match="not an EventKind"):
        EventRecord(0.0, "info", "text")


def test_scene_checks_shapes_and_unit_quaternions(recording_data: RecordingData) -> None:
    scene = recording_data.scene
    fields = {field.name: getattr(scene, field.name) for field in dataclasses.fields(scene)}
    with pytest.raises(RecordingError, match=r"pylon_line has shape \(96, 3, 3\), expected \(96, 2, 3\)"):
        SceneSeries(**{**fields, "pylon_line": np.zeros((96, 3, 3))})
    with pytest.raises(RecordingError, match="hub_orientation\\[0\\] has norm 2.0"):
        SceneSeries(**{**fields, "hub_orientation": np.tile([0.0, 0.0, 0.0, 2.0], (96, 1))})
    with pytest.raises(RecordingError, match="deflection_scale is 0"):
        SceneSeries(**{**fields, "deflection_scale": 0})


def test_arrays_are_copied_and_read_only() -> None:
    values = np.arange(4.0)
    signal = TimeSignal("rotor/teeter", "rad", values)
    values[0] = 99.0
    assert signal.values[0] == 0.0
    with pytest.raises(ValueError):
        signal.values[1] = 5.0


def test_blocks_partition_samples_and_events_exactly_once(recording_data: RecordingData) -> None:
    blocks = recording_data.blocks(40)
    assert [block.sample_count for block in blocks] == [40, 40, 16]
    assert np.array_equal(np.concatenate([block.time for block in blocks]), recording_data.time)
    for index, signal in enumerate(recording_data.signals):
        joined = np.concatenate([block.signals[index].values for block in blocks])
        assert np.array_equal(joined, signal.values)
    assert tuple(event for block in blocks for event in block.events) == recording_data.events
    assert np.array_equal(np.concatenate([block.scene.blade_lines for block in blocks]),
                          recording_data.scene.blade_lines)


def test_events_go_with_the_first_block_that_reaches_their_time(recording_data: RecordingData) -> None:
    time = recording_data.time
    at_block_end = EventRecord(float(time[39]), EventKind.INFO, "at the last sample of block 0")
    between = EventRecord(float(0.5 * (time[39] + time[40])), EventKind.INFO, "between blocks 0 and 1")
    data = _with(recording_data, events=(at_block_end, between))
    first, second, _ = data.blocks(40)
    assert first.events == (at_block_end,)
    assert second.events == (between,)
    first.check_follows(None, "run.rrd")
    second.check_follows(int(time_to_nanoseconds(time[39:40])[0]), "run.rrd")
    with pytest.raises(RecordingError, match="not after the last recorded sample"):
        first.check_follows(int(time_to_nanoseconds(time[39:40])[0]), "run.rrd")
    with pytest.raises(RecordingError, match="after the block's last sample"):
        dataclasses.replace(first, events=(between,))


def test_time_to_nanoseconds_rounds_to_nearest() -> None:
    assert time_to_nanoseconds(np.array([0.0, 1.5e-9, 2.4e-9, 1.0, 12.345678901])).tolist() == [
        0, 2, 2, 1_000_000_000, 12_345_678_901]


def test_scene_frames_are_the_first_sample_of_each_slot_across_blocks() -> None:
    revolution = np.arange(200) / 64.0
    whole, _ = scene_frame_indices(revolution, 32, None)
    assert whole.tolist() == list(range(0, 200, 2))
    pieces, slot = [], None
    for start in range(0, 200, 33):
        indices, slot = scene_frame_indices(revolution[start:start + 33], 32, slot)
        pieces.extend((indices + start).tolist())
    assert pieces == whole.tolist()
    every, _ = scene_frame_indices(revolution, None, None)
    assert every.tolist() == list(range(200))
    at_rest, _ = scene_frame_indices(np.zeros(10), 32, None)
    assert at_rest.tolist() == [0]


def test_synthetic_data_is_deterministic() -> None:
    first, second = synthetic_recording_data(), synthetic_recording_data()
    assert all(np.array_equal(a.values, b.values) for a, b in zip(first.signals, second.signals, strict=True))
    assert np.array_equal(first.scene.blade_lines, second.scene.blade_lines)


@pytest.mark.parametrize("samples_per_revolution", [32, 64, 96])
def test_scene_frames_are_evenly_spaced_when_revolutions_are_not_exact_multiples(samples_per_revolution) -> None:
    """Revolutions computed from time as a simulation does (t = k h, rev = t Omega / 2 pi) and jittered by 1e-12
    land on either side of the slot boundaries k/32; every slot still gets exactly one frame, evenly spaced."""
    omega = 40.0
    step = 2.0 * np.pi / omega / samples_per_revolution
    revolution = np.arange(10 * samples_per_revolution + 1) * step * omega / (2.0 * np.pi)
    jitter = 1e-12 * np.where(np.arange(revolution.size) % 3 == 0, -1.0, 1.0)
    for values in (revolution, revolution + jitter):
        frames, _ = scene_frame_indices(values, 32, None)
        assert np.array_equal(np.diff(frames), np.full(frames.size - 1, samples_per_revolution // 32))
        assert frames.size == 10 * 32 + 1
