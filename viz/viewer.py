"""Show a recording in the Rerun viewer shipped with the rerun-sdk wheel, or render a screenshot of it headless.

Headless rendering needs no GPU and no X server, but a Vulkan driver: on Debian/Ubuntu the software rasteriser
lavapipe from ``apt-get install -y mesa-vulkan-drivers``. Every viewer binds a gRPC port (9876 unless told), so
:func:`screenshot` takes its own ``port`` (a free one when not given) and parallel runs do not collide. The spawned
viewer is always stopped again, also when the screenshot fails.
"""

from __future__ import annotations

import os
import socket
import subprocess
import tempfile
import time
from pathlib import Path
from typing import IO

import rerun_cli
from rerun.experimental import ViewerClient

from viz import rerun_layout
from viz.errors import RecordingError
from viz.output_file import PendingOutputFile

VULKAN_ICD_DIRECTORIES = (
    Path("/usr/share/vulkan/icd.d"),
    Path("/etc/vulkan/icd.d"),
    Path("/usr/local/share/vulkan/icd.d"),
)
"""Where the Vulkan loader looks for driver manifests (ICD json files) on Linux."""

LAVAPIPE_MANIFEST_PATTERN = "lvp_icd*.json"
SCREENSHOT_TIMEOUT_SECONDS = 120.0
CONNECT_RETRY_SECONDS = 0.1
STOP_TIMEOUT_SECONDS = 10.0
VIEWABLE_SUFFIXES = (".rrd", ".mcap")


def rerun_executable() -> Path:
    """The ``rerun`` viewer/CLI binary of the installed rerun-sdk wheel (``RERUN_CLI_PATH`` overrides it)."""
    override = os.environ.get("RERUN_CLI_PATH")
    executable = Path(override) if override else Path(rerun_cli.__file__).with_name("rerun")
    if not executable.is_file():
        raise RecordingError(
            f"the rerun viewer binary {executable} is missing: reinstall rerun-sdk (pip install rerun-sdk==0.41.0)"
        )
    return executable


def find_lavapipe_manifest(directories: tuple[Path, ...] | None = None) -> Path | None:
    """The ICD manifest of mesa's Vulkan software driver (lavapipe) in ``directories`` (default
    ``VULKAN_ICD_DIRECTORIES``), or None if it is not installed."""
    for directory in directories if directories is not None else VULKAN_ICD_DIRECTORIES:
        manifests = sorted(directory.glob(LAVAPIPE_MANIFEST_PATTERN)) if directory.is_dir() else []
        if manifests:
            return manifests[0]
    return None


def _check_viewable(path: Path) -> None:
    if not path.is_file():
        raise RecordingError(f"{path} does not exist: give the path of a .rrd or .mcap recording")
    if path.suffix not in VIEWABLE_SUFFIXES:
        raise RecordingError(
            f"{path} is not a recording the viewer opens: give a {' or '.join(VIEWABLE_SUFFIXES)} file"
        )


def _free_port() -> int:
    with socket.socket(socket.AF_INET, socket.SOCK_STREAM) as probe:
        probe.bind(("127.0.0.1", 0))
        return int(probe.getsockname()[1])


def open_in_viewer(path: str | os.PathLike[str], *, port: int | None = None) -> subprocess.Popen[bytes]:
    """Start the Rerun viewer on ``path`` (.rrd, or .mcap which the viewer converts) and return its process."""
    path = Path(path)
    _check_viewable(path)
    command = [str(rerun_executable()), str(path)]
    if port is not None:
        command += ["--port", str(port)]
    try:
        return subprocess.Popen(command, stdin=subprocess.DEVNULL)
    except OSError as error:
        raise RecordingError(f"cannot start the rerun viewer for {path} ({error}): reinstall rerun-sdk") from error


def recording_end_time(path: Path) -> float:
    """The last sample time [s] of a whirlflutter recording (.rrd or .mcap)."""
    _check_viewable(path)
    if path.suffix == ".mcap":
        from viz.mcap_reader import read_mcap as reader
    else:
        from viz.rerun_reader import read_rrd_signals as reader
    recorded = reader(path)
    return float(recorded.time[-1]) if len(recorded.time) else 0.0


def screenshot(
    path_rrd: str | os.PathLike[str],
    png_path: str | os.PathLike[str],
    *,
    window_size: tuple[int, int] = (1600, 900),
    port: int | None = None,
    sim_time: float = 0.0,
    force: bool = False,
    timeout_seconds: float = SCREENSHOT_TIMEOUT_SECONDS,
) -> Path:
    """Render ``path_rrd`` with its default blueprint in the headless viewer at ``sim_time`` [s]; save a PNG.

    Starts ``rerun --headless --window-size WxH --port PORT``, opens the file through
    ``rerun.experimental.ViewerClient``, pauses the time cursor at ``sim_time`` and takes screenshots until two in a
    row are identical (the viewer loads chunks lazily; ``rerun --headless FILE --screenshot-to PNG`` sometimes
    captures views still loading). Raises RecordingError when mesa's Vulkan software driver is missing (names the
    package to install), when the viewer fails or times out, or when ``png_path`` exists and ``force`` is False.
    """
    path_rrd = Path(path_rrd)
    _check_viewable(path_rrd)
    width, height = window_size
    if width < 1 or height < 1:
        raise RecordingError(f"window_size {window_size} for the screenshot of {path_rrd}: give positive pixels")
    if find_lavapipe_manifest() is None:
        raise RecordingError(
            f"cannot render {path_rrd} headless: no Vulkan software driver (lavapipe, {LAVAPIPE_MANIFEST_PATTERN}) "
            f"in {', '.join(str(d) for d in VULKAN_ICD_DIRECTORIES)}; install it with "
            "'apt-get install -y mesa-vulkan-drivers'"
        )
    output = PendingOutputFile(png_path, force=force, suffix=".partial.png")
    port = port if port is not None else _free_port()
    deadline = time.monotonic() + timeout_seconds
    with tempfile.TemporaryFile() as viewer_log:
        process = subprocess.Popen(
            [str(rerun_executable()), "--headless", "--window-size", f"{width}x{height}", "--port", str(port)],
            stdin=subprocess.DEVNULL, stdout=subprocess.DEVNULL, stderr=viewer_log,
        )
        try:
            client = _connect(process, port, deadline, path_rrd, viewer_log)
            client.open(str(path_rrd.resolve()))
            client.set_time(rerun_layout.SIM_TIME_TIMELINE, duration=sim_time, play_state="paused")
            output.temporary.write_bytes(_stable_screenshot(client, deadline, path_rrd))
        except BaseException:
            output.discard()
            raise
        finally:
            _stop(process)
    return output.commit()


def _viewer_failure(path_rrd: Path, what: str, viewer_log: IO[bytes]) -> RecordingError:
    viewer_log.seek(0)
    last_lines = " | ".join(viewer_log.read().decode(errors="replace").strip().splitlines()[-3:])
    return RecordingError(
        f"the headless viewer could not screenshot {path_rrd}: {what}; check that the Vulkan driver works "
        f"(vulkaninfo) and the port is free. Viewer log: {last_lines}"
    )


def _connect(
    process: subprocess.Popen[bytes], port: int, deadline: float, path_rrd: Path, viewer_log: IO[bytes]
) -> ViewerClient:
    url = f"rerun+http://127.0.0.1:{port}/proxy"
    while True:
        if process.poll() is not None:
            raise _viewer_failure(path_rrd, f"the viewer exited with code {process.returncode}", viewer_log)
        try:
            client = ViewerClient(url)
            client.get_state()
            return client
        except Exception as error:
            # Any failure to reach a viewer that is still starting means the same: try again until the deadline.
            if time.monotonic() > deadline:
                raise _viewer_failure(path_rrd, f"no connection on port {port} ({error})", viewer_log) from error
            time.sleep(CONNECT_RETRY_SECONDS)


def _stable_screenshot(client: ViewerClient, deadline: float, path_rrd: Path) -> bytes:
    previous = client.take_screenshot()
    while time.monotonic() < deadline:
        current = client.take_screenshot()
        if current == previous:
            return current
        previous = current
    raise RecordingError(
        f"the headless viewer kept changing its picture of {path_rrd} until the timeout: raise timeout_seconds"
    )


def _stop(process: subprocess.Popen[bytes]) -> None:
    process.terminate()
    try:
        process.wait(timeout=STOP_TIMEOUT_SECONDS)
    except subprocess.TimeoutExpired:
        process.kill()
        process.wait()
