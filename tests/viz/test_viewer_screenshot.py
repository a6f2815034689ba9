"""The real Rerun viewer renders a recording headless (needs mesa's Vulkan software driver, lavapipe).

CI installs it with ``apt-get install -y mesa-vulkan-drivers``; without it the rendering test is skipped with that
reason, and the error for a missing driver is tested instead.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from PIL import Image

from tests.viz.conftest import synthetic_recording_data
from viz import viewer
from viz.errors import RecordingError
from viz.rerun_recording import write_rrd
from viz.rerun_scene import BLADE_COLOURS, WING_COLOUR

LAVAPIPE = viewer.find_lavapipe_manifest()
WINDOW_SIZE = (960, 540)


def _pixels_near(image: np.ndarray, colour: tuple[int, int, int], tolerance: int = 12) -> int:
    return int(np.sum(np.all(np.abs(image[:, :, :3].astype(int) - np.array(colour)) <= tolerance, axis=-1)))


@pytest.mark.skipif(LAVAPIPE is None, reason="mesa's Vulkan software driver (lavapipe ICD json under "
                    "/usr/share/vulkan/icd.d) is not installed: apt-get install -y mesa-vulkan-drivers")
def test_headless_screenshot_shows_the_rotor_and_the_plots(tmp_path: Path) -> None:
    recording = write_rrd(synthetic_recording_data(revolutions=4), tmp_path / "onset.rrd")
    png = viewer.screenshot(recording, tmp_path / "onset.png", window_size=WINDOW_SIZE, port=9931, sim_time=0.1)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["onset.png", "onset.rrd"]
    image = np.asarray(Image.open(png).convert("RGBA"))
    height, width = image.shape[:2]
    assert width * WINDOW_SIZE[1] == height * WINDOW_SIZE[0] and width >= WINDOW_SIZE[0]
    assert len(np.unique(image.reshape(-1, 4), axis=0)) > 200
    assert _pixels_near(image, BLADE_COLOURS[0]) > 50
    assert _pixels_near(image, BLADE_COLOURS[1]) > 50
    assert _pixels_near(image, WING_COLOUR) > 50
    with pytest.raises(RecordingError, match=r"onset\.png already exists"):
        viewer.screenshot(recording, png, window_size=WINDOW_SIZE, port=9932)


def test_missing_vulkan_driver_is_reported_with_the_package_to_install(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    recording = write_rrd(synthetic_recording_data(revolutions=1), tmp_path / "onset.rrd")
    monkeypatch.setattr(viewer, "VULKAN_ICD_DIRECTORIES", (tmp_path / "icd.d",))
    with pytest.raises(RecordingError, match="apt-get install -y mesa-vulkan-drivers"):
        viewer.screenshot(recording, tmp_path / "onset.png", port=9933)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["onset.rrd"]


def test_lavapipe_manifest_is_found_by_its_file_name(tmp_path: Path) -> None:
    assert viewer.find_lavapipe_manifest((tmp_path,)) is None
    (tmp_path / "radeon_icd.x86_64.json").write_text("{}")
    assert viewer.find_lavapipe_manifest((tmp_path,)) is None
    manifest = tmp_path / "lvp_icd.x86_64.json"
    manifest.write_text("{}")
    assert viewer.find_lavapipe_manifest((tmp_path / "missing", tmp_path)) == manifest


def test_viewer_refuses_files_it_cannot_open(tmp_path: Path) -> None:
    with pytest.raises(RecordingError, match=r"run\.rrd does not exist"):
        viewer.open_in_viewer(tmp_path / "run.rrd")
    text = tmp_path / "run.toml"
    text.write_text("model = 'rigid'\n")
    with pytest.raises(RecordingError, match=r"\.rrd or \.mcap"):
        viewer.screenshot(text, tmp_path / "run.png", port=9934)
