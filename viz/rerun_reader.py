"""Reading back a flutter-onset .rrd recording written by ``viz.rerun_recording`` (re-analysis, tests).

The reader decodes the file once in a child process first (rerun 0.41 aborts the whole process on some damaged
chunks), then reads the signals, derived series, events, config and metadata, and recomputes the SHA-256 digests of
the signals, the scene and the derived series (``viz.recording_digest``): a damaged file is refused, never read as
wrong numbers.
"""

from __future__ import annotations

import os
import subprocess
import sys
import warnings
from pathlib import Path

import numpy as np
import pyarrow as pa
import pyarrow.compute as pc
import rerun as rr
from rerun.chunk import Chunk, RrdReader

from viz import rerun_layout as layout
from viz.errors import RecordingError
from viz.recording_analysis import AnalysisSeries, AnalysisSpec, SeriesStyle
from viz.recording_data import (
    NANOSECONDS_PER_SECOND,
    EventKind,
    EventRecord,
    RecordedSignals,
    TimeSignal,
)
from viz.recording_digest import (
    SCALARS_COMPONENT,
    SCENE_DIGEST_ENTITIES,
    AnalysisDigest,
    SceneDigest,
    SignalDigest,
)

TEXT_LOG_COMPONENT = "TextLog:text"


def _damaged(path: Path, what: str) -> RecordingError:
    return RecordingError(
        f"{path} is not a readable whirlflutter .rrd recording ({what}): the file is damaged, truncated or of "
        "another kind; regenerate it (whirl simulate ... --rrd, with the run's config) or choose the right file"
    )


_DECODE_PROBE = """
import sys
from viz.errors import RecordingError
from viz.rerun_reader import read_decoded_rrd_signals
try:
    read_decoded_rrd_signals(sys.argv[1])
except RecordingError:
    pass  # a damage the reader reports itself: the parent reads the file again and says what it is
"""
"""The whole read of a recording (decoding, record batches, columns, digests), run in a child process (see
:func:`_probe_decoding`): it survives only if the parent's identical read will."""

DECODE_PROBE_TIMEOUT_SECONDS = 300.0


def _probe_decoding(path: Path) -> None:
    """Read the file once in a child process before reading it here.

    rerun 0.41 aborts the whole process on some damaged chunks (a panic "Type NONE not supported" in arrow-ipc,
    raised in a worker thread, which Python cannot catch), while decoding them or while converting a decoded chunk to
    a record batch; the child does every step of the read, so a child that dies tells us the file is damaged before
    this process takes any of them.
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
        panics = [line for line in lines if "panicked" in line]
        message = (panics or lines or ["no message"])[-1]
        raise _damaged(path, f"the decoder failed (exit code {probe.returncode}): {message}")


def _load_chunks(path: Path) -> tuple[str, list[Chunk]]:
    try:
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always")
            reader = RrdReader(path)
            recordings = reader.recordings()
            if len(recordings) != 1:
                raise _damaged(path, f"it holds {len(recordings)} recordings, expected 1")
            store = reader.store(store=recordings[0])
            chunks = store.stream().filter(content=[
                f"{layout.SIGNALS_ROOT}/**", f"{layout.ANALYSIS_ROOT}/**", layout.REVOLUTION_ENTITY,
                f"{layout.EVENTS_ROOT}/**",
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
    _probe_decoding(path)
    return read_decoded_rrd_signals(path)


def read_decoded_rrd_signals(path: str | os.PathLike[str]) -> RecordedSignals:
    """:func:`read_rrd_signals` without the child-process probe: rerun may abort this process on a damaged file, so
    only a process that may die (the probe) calls it directly."""
    path = Path(path)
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
        analysis = _analysis_series(chunks, static, format_record, integrity)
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
            blade_deflection_scale=float(format_record["blade_deflection_scale"][0]),
            frame_convention=format_record["frame_convention"][0],
            start_time_unix_nanoseconds=int(format_record["start_time_unix_nanoseconds"][0]),
            analysis=analysis,
        )
    except (ValueError, KeyError, TypeError, IndexError, RecordingError) as error:
        raise _damaged(path, f"{type(error).__name__}: {error}") from error
    _check_digests(path, recorded, chunks, integrity)
    return recorded


def _analysis_series(chunks: list[Chunk], static, format_record, integrity) -> tuple[AnalysisSeries, ...]:
    """The derived series, in declaration order, each cut to the points the recorder finished."""
    series = []
    counts = integrity.get("analysis_counts", [])
    for path, count in zip(format_record.get("analysis_paths", []), counts, strict=True):
        entity = layout.analysis_entity(path)
        components = static.get(entity, {})
        style = SeriesStyle.POINTS if "SeriesPoints:markers" in components else SeriesStyle.LINE
        spec = AnalysisSpec(path, components[layout.UNITS_COMPONENT][0], components["label"][0], style)
        time, values = _committed(*_temporal_rows(chunks, entity, SCALARS_COMPONENT, 1), int(count))
        series.append(AnalysisSeries(spec, time / NANOSECONDS_PER_SECOND,
                                     np.asarray(values, dtype=np.float64).reshape(-1)))
    return tuple(series)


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
    digest = SignalDigest(tuple(signal.spec for signal in recorded.signals), recorded.config_toml)
    digest.update(recorded.time_nanoseconds, recorded.revolution, [signal.values for signal in recorded.signals])
    if ([digest.hexdigest(recorded.metadata)] != integrity.get("signal_sha256")
            or [recorded.time.size] != integrity.get("sample_count")):
        raise _damaged(path, "the signal data do not match the recorded SHA-256 digest")
    scene_digest = SceneDigest()
    try:
        frames = int(integrity["scene_frame_count"][0])
        for part in SCENE_DIGEST_ENTITIES:
            scene_digest.update(part, *_committed(*_scene_values(chunks, *part), frames))
    except (ValueError, TypeError, KeyError, pa.ArrowException) as error:
        raise _damaged(path, f"the 3-D scene cannot be decoded ({error})") from error
    if [scene_digest.hexdigest()] != integrity.get("scene_sha256"):
        raise _damaged(path, "the 3-D scene data do not match the recorded SHA-256 digest")
    analysis_digest = AnalysisDigest(tuple(series.spec for series in recorded.analysis))
    for series in recorded.analysis:
        analysis_digest.update(series.spec.path, np.rint(series.time * NANOSECONDS_PER_SECOND).astype(np.int64),
                               series.values)
    if [analysis_digest.hexdigest()] != integrity.get("analysis_sha256"):
        raise _damaged(path, "the derived series (prediction, identified damping) do not match their SHA-256 digest")
