"""A Foxglove layout for the topics of a flutter-onset MCAP recording (``viz.mcap_recording``), written beside it
(``simulation.foxglove-layout.json``; Foxglove: Layouts > Import from file).

The same screen as the Rerun blueprint (``viz.blueprint``): the 3-D whirl picture (``/scene``, ``/tf``) and the
event log (``/events``) on the left; on the right plots of the wing tip translations, wing tip rotations and rotor
teeter that follow the playback over the last ``FOLLOW_REVOLUTIONS`` revolutions, the damping (Floquet lines and
identified points from the ``/analysis/damping/...`` topics), the growth and the frequencies. Plot paths are message
paths: ``/state.wing_tip.x_h``, ``/analysis/damping/floquet/c.value``.
"""

from __future__ import annotations

import json

from viz import rerun_layout
from viz.mcap_recording import EVENTS_TOPIC, SCENE_TOPIC, STATE_TOPIC, TRANSFORM_TOPIC, analysis_topic
from viz.recording_data import RecordingHeader

FOLLOW_REVOLUTIONS = 4.0
LAYOUT_VERSION = 1


def _plot(title: str, paths: list[tuple[str, str]], following_seconds: float | None) -> dict:
    config = {
        "title": title,
        "paths": [{"value": value, "label": label, "enabled": True, "timestampMethod": "receiveTime"}
                  for value, label in paths],
        "showLegend": True,
        "legendDisplay": "floating",
        "showPlotValuesInLegend": False,
        "isSynced": True,
        "xAxisVal": "timestamp",
    }
    if following_seconds is not None:
        config["followingViewWidth"] = following_seconds
    return config


def _split(first, second, direction: str, percentage: float) -> dict:
    return {"first": first, "second": second, "direction": direction, "splitPercentage": percentage}


def foxglove_layout(header: RecordingHeader) -> dict:
    """The layout (a JSON document as a dict) for a recording with this header."""
    follow = FOLLOW_REVOLUTIONS * header.seconds_per_revolution
    groups = dict(rerun_layout.grouped_signals(header.signals))
    panels: dict[str, dict] = {
        "3D!whirl": {
            "layers": {"grid": {"layerId": "foxglove.Grid", "visible": True, "frameLocked": True, "size": 20,
                                "divisions": 20, "position": [0, 0, 0]}},
            "topics": {SCENE_TOPIC: {"visible": True}, TRANSFORM_TOPIC: {"visible": True}},
            "followTf": "world",
            "scene": {"enableStats": False},
            "transforms": {},
        },
        "RosOut!events": {"topicToRender": EVENTS_TOPIC, "minLogLevel": 1, "searchTerms": [], "nameFilter": {}},
    }
    plot_ids = []
    for group in (rerun_layout.WING_TIP_TRANSLATIONS, rerun_layout.WING_TIP_ROTATIONS, rerun_layout.ROTOR_FLAP):
        if group not in groups:
            continue
        specs = [header.signals[index] for index in groups[group]]
        panel = f"Plot!{group.key}"
        panels[panel] = _plot(f"{group.title}, last {FOLLOW_REVOLUTIONS:g} rev", [
            (f"{STATE_TOPIC}.{spec.path.replace('/', '.')}", f"{spec.path} [{spec.unit}]") for spec in specs], follow)
        plot_ids.append(panel)
    for view in rerun_layout.ANALYSIS_VIEWS:
        specs = [spec for spec in header.analysis if spec.view == view.key]
        if not specs:
            continue
        panel = f"Plot!{view.key}"
        panels[panel] = _plot(view.title, [(f"{analysis_topic(spec.path)}.value", f"{spec.label} [{spec.unit}]")
                                           for spec in specs], None)
        plot_ids.append(panel)
    right = plot_ids[-1]
    for index in range(len(plot_ids) - 2, -1, -1):  # equal heights: each split gives its first panel 1/(rest)
        right = _split(plot_ids[index], right, "column", 100.0 / (len(plot_ids) - index))
    layout = _split(_split("3D!whirl", "RosOut!events", "column", 75.0), right, "row", 40.0)
    return {"configById": panels, "globalVariables": {}, "userNodes": {}, "playbackConfig": {"speed": 1.0},
            "layout": layout, "version": LAYOUT_VERSION}


def foxglove_layout_json(header: RecordingHeader) -> str:
    """:func:`foxglove_layout` as indented JSON text."""
    return json.dumps(foxglove_layout(header), indent=2) + "\n"
