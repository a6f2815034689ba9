"""Write time and file size of a flutter-onset recording, .rrd versus MCAP, in total and per revolution (not a
test: prints measured figures).

Case: 200 revolutions at 64 samples per revolution (12 800 samples), 30 signals, 2 blades x 11 points and 11 wing
points, the deterministic synthetic data of ``tests/viz/conftest.py``. Each format is written ``--repeats`` times
to a fresh file, in one block and streamed in blocks of 256 samples (as ``whirl simulate`` writes); the medians of
write time and read-back time are printed with the file size, for the default scene rate (32 frames per
revolution) and for the scene at every sample.

Run from the repository root: ``python bench/bench_recording.py``.
"""

from __future__ import annotations

import argparse
import statistics
import sys
import tempfile
import time
from dataclasses import dataclass
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from sim.workflows.simulation_blocks import DEFAULT_BLOCK_SAMPLES  # noqa: E402
from tests.viz.conftest import synthetic_recording_data  # noqa: E402
from viz.mcap_reader import read_mcap  # noqa: E402
from viz.mcap_recording import McapRecorder, write_mcap  # noqa: E402
from viz.recording_data import DEFAULT_SCENE_FRAMES_PER_REVOLUTION, RecordingData  # noqa: E402
from viz.rerun_reader import read_rrd_signals  # noqa: E402
from viz.rerun_recording import RrdRecorder, write_rrd  # noqa: E402

REVOLUTIONS = 200
SAMPLES_PER_REVOLUTION = 64
EXTRA_SIGNALS = 14
"""16 standard signals + 14 blade modal coordinates = 30 signals."""
STREAM_BLOCK_SAMPLES = DEFAULT_BLOCK_SAMPLES
"""The block size ``whirl simulate`` streams with (``sim.workflows.simulation_blocks``)."""


@dataclass(frozen=True)
class FormatMeasurement:
    format_name: str
    scene_frames_per_revolution: int | None
    streamed: bool
    median_write_seconds: float
    median_read_seconds: float
    file_size_bytes: int


def _streamed(recorder_class):
    def write(data: RecordingData, path: Path, *, scene_frames_per_revolution: int | None) -> None:
        with recorder_class(path, data.header, scene_frames_per_revolution=scene_frames_per_revolution) as recorder:
            for block in data.blocks(STREAM_BLOCK_SAMPLES):
                recorder.append(block)
    return write


def _measure(data: RecordingData, format_name: str, frames: int | None, streamed: bool, repeats: int,
             directory: Path) -> FormatMeasurement:
    writer, reader, suffix = {
        ("rrd", False): (write_rrd, read_rrd_signals, ".rrd"),
        ("mcap", False): (write_mcap, read_mcap, ".mcap"),
        ("rrd", True): (_streamed(RrdRecorder), read_rrd_signals, ".rrd"),
        ("mcap", True): (_streamed(McapRecorder), read_mcap, ".mcap"),
    }[format_name, streamed]
    write_seconds, read_seconds, size = [], [], 0
    for repeat in range(repeats):
        path = directory / f"onset_{format_name}_{frames}_{streamed}_{repeat}{suffix}"
        start = time.perf_counter()
        writer(data, path, scene_frames_per_revolution=frames)
        write_seconds.append(time.perf_counter() - start)
        size = path.stat().st_size
        start = time.perf_counter()
        recorded = reader(path)
        read_seconds.append(time.perf_counter() - start)
        if recorded.time.size != data.sample_count:
            raise SystemExit(f"{path}: read back {recorded.time.size} samples, wrote {data.sample_count}")
        path.unlink()
    return FormatMeasurement(format_name, frames, streamed, statistics.median(write_seconds),
                             statistics.median(read_seconds), size)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=5, help="writes per format and scene rate (median taken)")
    arguments = parser.parse_args()
    data = synthetic_recording_data(revolutions=REVOLUTIONS, samples_per_revolution=SAMPLES_PER_REVOLUTION,
                                    extra_signals=EXTRA_SIGNALS)
    shape = data.scene.shape
    print(f"case: {REVOLUTIONS} revolutions x {SAMPLES_PER_REVOLUTION} samples = {data.sample_count} samples, "
          f"{len(data.signals)} signals, {shape.blade_count} blades x {shape.blade_points} points, "
          f"{shape.wing_points} wing points; medians of {arguments.repeats} writes")
    print(f"{'format':<6} {'scene frames/rev':>16} {'written':>8} {'write [s]':>10} {'[ms/rev]':>9} "
          f"{'[us/sample]':>11} {'read [s]':>9} {'size [MB]':>10} {'[kB/rev]':>9}")
    with tempfile.TemporaryDirectory() as directory:
        for frames in (DEFAULT_SCENE_FRAMES_PER_REVOLUTION, None):
            for streamed in (False, True):
                for format_name in ("rrd", "mcap"):
                    result = _measure(data, format_name, frames, streamed, arguments.repeats, Path(directory))
                    label = str(frames) if frames is not None else f"all ({SAMPLES_PER_REVOLUTION})"
                    write = result.median_write_seconds
                    print(f"{result.format_name:<6} {label:>16} {'blocks' if streamed else 'whole':>8} "
                          f"{write:>10.3f} {1e3 * write / REVOLUTIONS:>9.2f} {1e6 * write / data.sample_count:>11.1f} "
                          f"{result.median_read_seconds:>9.3f} {result.file_size_bytes / 1e6:>10.2f} "
                          f"{result.file_size_bytes / 1e3 / REVOLUTIONS:>9.1f}")


if __name__ == "__main__":
    main()
