"""Flutter-onset recordings written by ``whirl simulate`` read back independently: the identified damping agrees
with Floquet where the system is stationary, the prediction and its zero crossings sit where the ramp reaches them,
the default blueprint (follow-the-cursor views, no empty panel), the evenly spaced 3-D frames, the MCAP times,
schemas and Foxglove layout, and a headless screenshot whose time-series views are drawn."""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pyarrow as pa
import pytest
from mcap.reader import make_reader
from mcap_protobuf.decoder import DecoderFactory
from PIL import Image
from rerun.chunk import RrdReader

from sim.config import load_config
from sim.workflows.crosscheck import DAMPING_TOLERANCE_ABSOLUTE, DAMPING_TOLERANCE_RELATIVE
from sim.system.models import build_model
from sim.workflows.sweep import analyze_by_continuation
from viz import viewer
from viz.cli import main
from viz.mcap_reader import read_mcap
from viz.recording_data import EventKind
from viz.rerun_reader import read_rrd_signals

RAMP = ("ramp:1.15:1.3:6", 14)
STATIONARY_INFLOW = 1.0
STEPS_PER_REVOLUTION = 32
LAVAPIPE = viewer.find_lavapipe_manifest()


def _simulate(out: Path, *arguments: str) -> Path:
    code = main(["simulate", *arguments, "--steps-per-rev", str(STEPS_PER_REVOLUTION), "--rotation-limit", "0.05",
                 "--translation-limit", "0.2", "--out", str(out), "--rrd", "--mcap"])
    assert code == 0
    return out


@pytest.fixture(scope="module")
def ramp_run(tmp_path_factory) -> Path:
    perturbation, revolutions = RAMP
    return _simulate(tmp_path_factory.mktemp("ramp"), "--perturb", perturbation, "--revs", str(revolutions))


@pytest.fixture(scope="module")
def stationary_run(tmp_path_factory) -> Path:
    return _simulate(tmp_path_factory.mktemp("stationary"), "--inflow", str(STATIONARY_INFLOW), "--perturb",
                     "mode:c:0.01", "--revs", "24")


@pytest.fixture(scope="module")
def period() -> float:
    return 2.0 * math.pi / load_config().parameters.rotor.rotational_speed


def test_identified_damping_agrees_with_floquet_at_a_constant_inflow_ratio(stationary_run: Path) -> None:
    """Chord mode c at lambda 1.0, started in the mode: every reliable window's damping ratio, formed from the
    recorded Re(s)/Omega and frequency, within 0.003 or 5 % of the Floquet value (the cross-check's tolerance), in
    both files; and its frequency within 1 %."""
    floquet = analyze_by_continuation(build_model(load_config().parameters, "rigid"), STATIONARY_INFLOW).mode("c")
    for recorded in (read_rrd_signals(stationary_run / "simulation.rrd"),
                     read_mcap(stationary_run / "simulation.mcap")):
        real = recorded.analysis_series("damping/identified/c").values
        frequency = recorded.analysis_series("frequency/identified/c").values
        assert real.size >= 20
        damping = -real / np.hypot(real, frequency)
        tolerance = max(DAMPING_TOLERANCE_ABSOLUTE, DAMPING_TOLERANCE_RELATIVE * abs(floquet.damping_ratio))
        assert np.max(np.abs(damping - floquet.damping_ratio)) <= tolerance, (damping, floquet.damping_ratio)
        assert np.allclose(frequency, floquet.frequency_per_rev, rtol=0.01)
        predicted = recorded.analysis_series("damping/floquet/c").values
        assert np.allclose(predicted, floquet.real_part_per_rev, rtol=1e-12)


def test_the_prediction_crosses_zero_where_the_ramp_reaches_the_critical_inflow_ratio(ramp_run: Path,
                                                                                      period: float) -> None:
    recorded = read_rrd_signals(ramp_run / "simulation.rrd")
    crossings = {event.text.split(" mode ")[1].split()[0]: event.time for event in recorded.events
                 if event.kind is EventKind.DAMPING_ZERO_CROSSING}
    assert set(crossings) == {"c", "t"}
    inflow = recorded.signal("flight/inflow_ratio").values
    for label, time in crossings.items():
        marker = recorded.analysis_series(f"damping/critical/{label}")
        assert marker.values.tolist() == [0.0]
        assert marker.time[0] == pytest.approx(time, abs=1e-6)
        predicted = recorded.analysis_series(f"damping/floquet/{label}")
        before, after = predicted.time < time - 0.3 * period, predicted.time > time + 0.3 * period
        assert np.all(predicted.values[before] < 0.0) and np.all(predicted.values[after] > 0.0)
        lam = float(np.interp(time, recorded.time, inflow))
        assert f"{lam:.4f}" in next(e.text for e in recorded.events if e.time == time)
    held = recorded.time > 6.0 * period
    assert np.all(inflow[held] == pytest.approx(1.3, abs=1e-12))
    growth = recorded.analysis_series("growth/alpha_h")
    assert growth.values[-1] > growth.values[growth.time.size // 2] + 1.0  # the divergence grows past the boundary


def _blueprint_views(path: Path) -> dict[str, dict]:
    reader = RrdReader(path)
    (blueprint,) = reader.blueprints()
    views: dict[str, dict] = {}
    for chunk in reader.store(store=blueprint).stream().to_chunks():
        batch = chunk.to_record_batch()
        for name in batch.column_names:
            if name in ("rerun.controls.RowId",) or name.startswith("log_") or name == "blueprint":
                continue
            values = batch.column(name).to_pylist()
            if values and values[-1] is not None:
                views.setdefault(chunk.entity_path, {})[name] = values[-1]
    return views


def test_the_default_blueprint_follows_the_cursor_and_has_no_empty_view(ramp_run: Path, period: float) -> None:
    path = ramp_run / "simulation.rrd"
    entries = _blueprint_views(path)
    views = {entry["ViewBlueprint:display_name"][0]: entry for entry in entries.values()
             if "ViewBlueprint:display_name" in entry}
    follow = [name for name in views if name.endswith("last 4 rev")]
    assert sorted(follow) == ["Hub flap, coning [rad], last 4 rev", "Wing tip [m], last 4 rev",
                              "Wing tip [rad], last 4 rev"]
    ranges = [entry["VisibleTimeRanges:ranges"] for path_, entry in entries.items()
              if "VisibleTimeRanges:ranges" in entry]
    assert len(ranges) == 3
    for timeline_ranges in ranges:
        by_timeline = {item["timeline"]: item["range"] for item in timeline_ranges}
        assert set(by_timeline) == {"sim_time", "revolution", "inflow_ratio_x1e4"}
        # cursor-relative boundaries: 4 revolutions before the cursor to 0.05 after it (ns), -4/+1 revolutions
        assert by_timeline["sim_time"]["start"] == pytest.approx(-4.0 * period * 1e9, abs=1.0)
        assert by_timeline["sim_time"]["end"] == pytest.approx(0.05 * period * 1e9, abs=1.0)
        assert by_timeline["revolution"] == {"start": -4, "end": 1}
    store = RrdReader(path).store()
    entities = {chunk.entity_path for chunk in store.stream().to_chunks() if not chunk.is_static}
    origins = [entry["ViewBlueprint:space_origin"][0] for entry in views.values()]
    for origin in origins:
        if origin.startswith("/run"):
            continue
        assert any(entity == origin or entity.startswith(origin + "/") for entity in entities), origin
    assert not any("excitation" in name.lower() for name in views)  # an unforced run has no all-zero panel
    assert "Damping Re(s)/Omega [1/rev]" in views and "Growth ln(amplitude / limit) [-]" in views


def test_the_inflow_ratio_is_a_timeline_of_a_ramp(ramp_run: Path) -> None:
    store = RrdReader(ramp_run / "simulation.rrd").store()
    chunks = [chunk.to_record_batch() for chunk in store.stream().filter(content="/signals/inflow_ratio").to_chunks()
              if not chunk.is_static]
    timeline = np.concatenate([batch.column("inflow_ratio_x1e4").cast(pa.int64()).to_numpy() for batch in chunks])
    values = np.concatenate([np.array(batch.column("Scalars:scalars").to_pylist()).reshape(-1) for batch in chunks])
    assert np.array_equal(timeline, np.rint(values * 1e4).astype(np.int64))
    assert timeline[0] == 11500 and timeline[-1] == 13000


def test_scene_frames_of_a_simulation_are_evenly_spaced_at_32_per_revolution(ramp_run: Path, period: float) -> None:
    store = RrdReader(ramp_run / "simulation.rrd").store()
    times = np.sort(np.concatenate([
        chunk.to_record_batch().column("sim_time").cast(pa.int64()).to_numpy()
        for chunk in store.stream().filter(content="/scene/blades").to_chunks() if not chunk.is_static]))
    spacing = np.diff(times) / 1e9
    assert np.allclose(spacing, period / 32, rtol=1e-6)
    assert times.size == RAMP[1] * 32 + 1


def test_mcap_has_real_start_times_schemas_and_a_layout_of_its_topics(ramp_run: Path) -> None:
    path = ramp_run / "simulation.mcap"
    recorded = read_mcap(path)
    assert recorded.start_time_unix_nanoseconds > 1_700_000_000 * 10**9  # a real date, not 1970
    with open(path, "rb") as stream:
        reader = make_reader(stream, validate_crcs=True, decoder_factories=[DecoderFactory()])
        summary = reader.get_summary()
        topics = {channel.topic: summary.schemas[channel.schema_id].name for channel in summary.channels.values()}
        empty = {channel.topic: DecoderFactory().decoder_for("protobuf", summary.schemas[channel.schema_id])(b"")
                 for channel in summary.channels.values()}
        first = {}
        for _, channel, message, decoded in reader.iter_decoded_messages():
            first.setdefault(channel.topic, (message.log_time, decoded))
    assert topics["/state"] == "whirlflutter.recording.State" and topics["/scene"] == "foxglove.SceneUpdate"
    assert topics["/analysis/damping/identified/t"] == "whirlflutter.recording.AnalysisValue"
    assert first["/state"][0] == recorded.start_time_unix_nanoseconds
    layout = json.loads((ramp_run / "simulation.foxglove-layout.json").read_text())
    paths = [item["value"] for panel in layout["configById"].values() for item in panel.get("paths", [])]
    assert len(paths) >= 20  # 8 signals in three follow plots, Floquet, identified and critical series of c and t
    for message_path in paths:
        topic, _, fields = message_path.partition(".")
        assert topic in topics, message_path
        value = empty[topic]  # the schema's message: every path names a field of it, messages or not
        for field in fields.split("."):
            value = getattr(value, field)
        assert isinstance(value, float), message_path
    assert layout["configById"]["3D!whirl"]["topics"] == {"/scene": {"visible": True}, "/tf": {"visible": True}}


def _series_pixels(image: np.ndarray, colour: tuple[int, int, int], tolerance: int = 25) -> int:
    return int(np.sum(np.all(np.abs(image[:, :, :3].astype(int) - np.array(colour)) <= tolerance, axis=-1)))


@pytest.mark.skipif(LAVAPIPE is None, reason="mesa's Vulkan software driver (lavapipe ICD json under "
                    "/usr/share/vulkan/icd.d) is not installed: apt-get install -y mesa-vulkan-drivers")
def test_a_headless_screenshot_at_the_end_shows_every_row_of_time_series(ramp_run: Path, tmp_path: Path,
                                                                         capsys) -> None:
    """``whirl view FILE --screenshot PNG`` at the end time: each of the three rows of views on the right has drawn
    series (pixels of the first series colours), not empty plots."""
    from viz.rerun_recording import SERIES_COLOURS

    png = tmp_path / "end.png"
    assert main(["view", str(ramp_run / "simulation.rrd"), "--screenshot", str(png), "--window-size",
                 "1600x900"]) == 0
    assert "written:" in capsys.readouterr().out
    image = np.asarray(Image.open(png).convert("RGB"))
    height, width = image.shape[:2]
    right = image[:, int(0.42 * width):]
    for row in range(3):
        band = right[int((0.06 + 0.3 * row) * height):int((0.06 + 0.3 * (row + 1)) * height)]
        drawn = sum(_series_pixels(band, colour) for colour in SERIES_COLOURS[:3])
        assert drawn > 300, (row, drawn)


def test_animate_records_the_floquet_mode_and_refuses_an_unknown_label(tmp_path: Path, capsys) -> None:
    from sim.workflows.mode_animation import animate_mode

    out = tmp_path / "modes"
    assert main(["animate", "--mode", "t", "--inflow", "1.3", "--revs", "2", "--samples-per-rev", "16",
                 "--out", str(out)]) == 0
    recorded = read_rrd_signals(out / "mode-t.rrd")
    expected = animate_mode(build_model(load_config().parameters, "rigid"), "t", 1.3, revolutions=2.0,
                            samples_per_revolution=16)
    assert np.array_equal(recorded.signal("wing_tip/alpha_h").values, expected.displacement[:, 3])
    (event,) = recorded.events
    assert event.text.startswith("mode t (wing torsion) at inflow ratio 1.3: 1.0000/rev")
    capsys.readouterr()
    assert main(["animate", "--mode", "q", "--inflow", "1.3", "--out", str(tmp_path / "bad")]) == 2
    stderr = capsys.readouterr().err
    assert "--mode 'q'" in stderr and "modes there:" in stderr and len(stderr.splitlines()) == 1
    assert not (tmp_path / "bad").exists()
