"""Derived series of a recording: predictions and identified values, each at its own times.

A flutter-onset recording shows, beside the simulated signals, what the analyses say about them: the Floquet
prediction of each named mode along the run's inflow ratio (a continuous line), the damping identified from the
response in sliding windows (separate estimates, drawn as points, each at the centre of its window, so that it may
lie before the last sample recorded), the log envelope of the dominant channels, and marks at the predicted zero
crossings. Unlike signals they are not sampled at every time step, so each series carries its own times.

The first segment of a path names the view the series is drawn in (``damping/...``, ``frequency/...``,
``growth/...``); ``viz.rerun_layout.ANALYSIS_VIEWS`` lists them.
"""

from __future__ import annotations

import enum
from dataclasses import dataclass

import numpy as np

from viz.errors import RecordingError
from viz.recording_checks import check_signal_path, check_text, readonly_float_array


class SeriesStyle(enum.Enum):
    """How a derived series is drawn: a continuous line (a prediction) or separate markers (estimates)."""

    LINE = "line"
    POINTS = "points"


@dataclass(frozen=True)
class AnalysisSpec:
    """A derived series: ``path`` (e.g. ``"damping/predicted/c"``), SI ``unit``, legend ``label`` and ``style``."""

    path: str
    unit: str
    label: str
    style: SeriesStyle

    def __post_init__(self) -> None:
        check_signal_path(self.path, "analysis series")
        if "/" not in self.path:
            raise RecordingError(f"analysis series path {self.path!r} needs a view segment first, e.g. 'damping/...'")
        check_text(self.unit, f"unit of analysis series {self.path!r}", ascii_only=True)
        check_text(self.label, f"label of analysis series {self.path!r}", ascii_only=False)
        if not isinstance(self.style, SeriesStyle):
            raise RecordingError(f"style of analysis series {self.path!r} is {self.style!r}: give a SeriesStyle")

    @property
    def view(self) -> str:
        """The first path segment: the view the series is drawn in."""
        return self.path.split("/")[0]


@dataclass(frozen=True, eq=False)
class AnalysisPoints:
    """Values of the derived series ``path`` at ``time`` [s] (strictly increasing within the points)."""

    path: str
    time: np.ndarray
    values: np.ndarray

    def __post_init__(self) -> None:
        check_signal_path(self.path, "analysis series")
        time = readonly_float_array(self.time, f"analysis series {self.path!r} time", "(K,)", 1)
        values = readonly_float_array(self.values, f"analysis series {self.path!r} values", "(K,)", 1)
        if time.shape != values.shape:
            raise RecordingError(f"analysis series {self.path!r} has {time.size} times and {values.size} values: "
                                 "give one value per time")
        if time.size and (time[0] < 0.0 or np.any(np.diff(time) <= 0.0)):
            raise RecordingError(f"analysis series {self.path!r} times must be >= 0 and strictly increasing")
        object.__setattr__(self, "time", time)
        object.__setattr__(self, "values", values)

    @property
    def count(self) -> int:
        return int(self.time.size)


@dataclass(frozen=True, eq=False)
class AnalysisSeries:
    """A derived series as read back: its spec, ``time`` [s] (rounded to the nanosecond) and ``values``."""

    spec: AnalysisSpec
    time: np.ndarray
    values: np.ndarray


@dataclass(frozen=True)
class AnalysisViewRange:
    """The y range [``low``, ``high``] in which a view of derived series starts (the producer knows where the
    interesting values lie: the damping view centred on zero, where the modes cross)."""

    view: str
    low: float
    high: float

    def __post_init__(self) -> None:
        if not (np.isfinite(self.low) and np.isfinite(self.high) and self.low < self.high):
            raise RecordingError(f"view range of {self.view!r} is [{self.low}, {self.high}]: give finite low < high")


def check_analysis_specs(specs: object) -> tuple[AnalysisSpec, ...]:
    """``specs`` if it is a tuple of AnalysisSpec with distinct paths; RecordingError otherwise."""
    if not isinstance(specs, tuple) or not all(isinstance(spec, AnalysisSpec) for spec in specs):
        raise RecordingError("header analysis must be a tuple of AnalysisSpec")
    paths = [spec.path for spec in specs]
    for path in paths:
        if paths.count(path) > 1:
            raise RecordingError(f"analysis series {path!r} appears twice: declare each series once")
    return specs
