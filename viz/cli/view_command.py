"""``whirl view``: open a recording in the Rerun viewer, or render a headless screenshot of it."""

from __future__ import annotations

import os
from pathlib import Path

from viz.errors import RecordingError


def add_parser(commands) -> None:
    view = commands.add_parser("view", help="open a recording in the Rerun viewer (or --screenshot it headless)")
    view.add_argument("file")
    view.add_argument("--screenshot", metavar="PNG", help="render the recording headless into this PNG instead")
    view.add_argument("--time", type=float, default=None,
                      help="simulation time [s] of the screenshot (default: the end of the recording)")
    view.add_argument("--window-size", default="1600x900", help="screenshot size WIDTHxHEIGHT in pixels")
    view.add_argument("--force", action="store_true", help="overwrite an existing screenshot")
    view.set_defaults(handler=run)


def has_display() -> bool:
    """Whether a windowed viewer can open here (an X11 or Wayland display)."""
    return bool(os.environ.get("DISPLAY") or os.environ.get("WAYLAND_DISPLAY"))


def run(arguments) -> int:
    from viz.viewer import open_in_viewer, recording_end_time, screenshot

    if arguments.screenshot is None:
        if not has_display():
            raise RecordingError(
                f"no display to open the viewer on (DISPLAY and WAYLAND_DISPLAY are unset): run on a desktop, "
                f"forward X (ssh -X), or take a headless picture: whirl view {arguments.file} --screenshot view.png"
            )
        return open_in_viewer(arguments.file).wait()
    try:
        width, height = (int(v) for v in arguments.window_size.lower().split("x"))
    except ValueError:
        raise RecordingError(f"--window-size {arguments.window_size!r}: give WIDTHxHEIGHT, e.g. 1600x900") from None
    at = arguments.time if arguments.time is not None else recording_end_time(Path(arguments.file))
    written = screenshot(arguments.file, arguments.screenshot, window_size=(width, height), sim_time=at,
                         force=arguments.force)
    print(f"written: {written} (sim_time {at:.4g} s)")
    return 0
