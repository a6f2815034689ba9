"""The analyses of a simulation as derived recording series (``viz.recording_analysis``): what the Floquet theory
predicts along the run and what the response shows, side by side in the same views.

Series (``/analysis/<path>`` in .rrd, topics of the same name in MCAP), per predicted mode ``<label>``
(``sim.workflows.onset_prediction``):

- ``damping/floquet/<label>``: Re(s)/Omega [1/rev] at the run's inflow ratio lambda(t), a line;
- ``damping/identified/<label>``: Re(s)/Omega identified from the response (``sim.workflows.response_monitor``), points at
  their window centres;
- ``damping/critical/<label>``: a cross on zero where lambda(t) passes the mode's critical inflow ratio;
- ``frequency/floquet/<label>``, ``frequency/identified/<label>``: frequencies [1/rev];

and per dominant coordinate ``<channel>``: ``growth/<channel>``, ln(amplitude / amplitude limit) [-].
The predicted lines are sampled ``PREDICTION_SAMPLES_PER_REVOLUTION`` times a revolution.
"""

from __future__ import annotations

import numpy as np

from sim.workflows.onset_prediction import OnsetPrediction
from sim.workflows.response_monitor import MonitorUpdate, ResponseMonitor
from sim.workflows.simulation_blocks import SimulationBlock
from viz.recording_analysis import AnalysisPoints, AnalysisSpec, AnalysisViewRange, SeriesStyle

PREDICTION_SAMPLES_PER_REVOLUTION = 8
RATE_UNIT = "1/rev"


def analysis_specs(prediction: OnsetPrediction) -> tuple[AnalysisSpec, ...]:
    """The derived series of a run with this prediction (see the module docstring)."""
    specs = []
    for mode in prediction.modes:
        specs += [
            AnalysisSpec(f"damping/floquet/{mode.label}", RATE_UNIT, f"{mode.label} Floquet", SeriesStyle.LINE),
            AnalysisSpec(f"damping/identified/{mode.label}", RATE_UNIT, f"{mode.label} identified ({mode.channel})",
                         SeriesStyle.POINTS),
        ]
        if mode.critical_inflow_ratio is not None:
            specs.append(AnalysisSpec(f"damping/critical/{mode.label}", RATE_UNIT,
                                      f"{mode.label} critical, lambda {mode.critical_inflow_ratio:.4f}",
                                      SeriesStyle.POINTS))
    for mode in prediction.modes:
        specs += [
            AnalysisSpec(f"frequency/floquet/{mode.label}", RATE_UNIT, f"{mode.label} Floquet", SeriesStyle.LINE),
            AnalysisSpec(f"frequency/identified/{mode.label}", RATE_UNIT, f"{mode.label} identified",
                         SeriesStyle.POINTS),
        ]
    for channel in dict.fromkeys(mode.channel for mode in prediction.modes):
        specs.append(AnalysisSpec(f"growth/{channel}", "-", channel, SeriesStyle.LINE))
    return tuple(specs)


DAMPING_RANGE_BELOW = 1.3
DAMPING_RANGE_ABOVE = 2.6
"""The damping view's initial y range runs from -1.3 M to +2.6 M, M the largest |Re(s)/Omega| the predictions
reach at the end of the run or above zero (at least 0.01): zero, where the modes cross, in the lower half, a heavily
damped start (the torsion mode before its split) off the view rather than squeezing the crossing into a line, and
the upper left, empty before the crossings, left to the legend."""
FREQUENCY_RANGE_ABOVE = 1.7
"""The frequency view runs from 0 to 1.7 times the highest predicted frequency: the band above the modes holds the
legend (top right)."""
GROWTH_RANGE = (-12.0, 1.0)
"""ln(amplitude / limit) from -12 (6e-6 of the limit) to 1 (the limit at 0): the growth rises from the bottom left,
which the legend leaves to the start of the run."""


def analysis_view_ranges(prediction: OnsetPrediction) -> tuple[AnalysisViewRange, ...]:
    """The initial y ranges of the damping, frequency and growth views (see the constants above)."""
    reached = [0.01]
    for mode in prediction.modes:
        values = mode.real_part_per_rev[np.isfinite(mode.real_part_per_rev)]
        if values.size:
            reached += [abs(float(values[-1])), float(values.max())]
    scale = max(reached)
    frequencies = np.concatenate([mode.frequency_per_rev[np.isfinite(mode.frequency_per_rev)]
                                  for mode in prediction.modes] or [np.ones(1)])
    return (AnalysisViewRange("damping", -DAMPING_RANGE_BELOW * scale, DAMPING_RANGE_ABOVE * scale),
            AnalysisViewRange("frequency", 0.0, FREQUENCY_RANGE_ABOVE * max(float(frequencies.max()), 0.1)),
            AnalysisViewRange("growth", *GROWTH_RANGE))


class SimulationAnalysisSeries:
    """Turns the blocks of a running simulation into derived points: the prediction at the blocks' inflow ratios,
    the zero crossings, and the monitor's identified damping and growth."""

    def __init__(self, prediction: OnsetPrediction, monitor: ResponseMonitor, seconds_per_revolution: float) -> None:
        self.prediction = prediction
        self.monitor = monitor
        self._every = seconds_per_revolution / PREDICTION_SAMPLES_PER_REVOLUTION
        self._next_prediction_time = 0.0
        self._last_inflow: tuple[float, float] | None = None

    def points(self, block: SimulationBlock) -> tuple[AnalysisPoints, ...]:
        """The derived points that ``block`` completes."""
        points = list(self._prediction_points(block))
        points += self._critical_points(block)
        points += _monitor_points(self.monitor.push(block))
        return tuple(p for p in points if p.count)

    def _prediction_points(self, block: SimulationBlock) -> list[AnalysisPoints]:
        targets = np.arange(self._next_prediction_time, block.time[-1] + 1e-12, self._every)
        if targets.size == 0:
            return []
        self._next_prediction_time = float(targets[-1] + self._every)
        selected = np.unique(np.searchsorted(block.time, targets - 1e-12))
        selected = selected[selected < block.sample_count]
        time, inflow = block.time[selected], block.inflow_ratio[selected]
        points = []
        for mode in self.prediction.modes:
            points.append(AnalysisPoints(f"damping/floquet/{mode.label}", time, mode.real_part_at(inflow)))
            points.append(AnalysisPoints(f"frequency/floquet/{mode.label}", time, mode.frequency_at(inflow)))
        return points

    def _critical_points(self, block: SimulationBlock) -> list[AnalysisPoints]:
        time = block.time
        inflow = block.inflow_ratio
        if self._last_inflow is not None:
            time = np.concatenate([[self._last_inflow[0]], time])
            inflow = np.concatenate([[self._last_inflow[1]], inflow])
        self._last_inflow = (float(block.time[-1]), float(block.inflow_ratio[-1]))
        points = []
        for mode in self.prediction.modes:
            critical = mode.critical_inflow_ratio
            if critical is None or time.size < 2:
                continue
            crossing = np.flatnonzero((inflow[:-1] < critical) & (inflow[1:] >= critical))
            if crossing.size:
                k = int(crossing[0])
                fraction = (critical - inflow[k]) / (inflow[k + 1] - inflow[k])
                points.append(AnalysisPoints(f"damping/critical/{mode.label}",
                                             np.array([time[k] + fraction * (time[k + 1] - time[k])]), np.zeros(1)))
        return points


def _monitor_points(update: MonitorUpdate) -> list[AnalysisPoints]:
    points = []
    labels = dict.fromkeys(estimate.label for estimate in update.damping)
    for label in labels:
        estimates = [estimate for estimate in update.damping if estimate.label == label]
        time = np.array([estimate.time for estimate in estimates])
        points.append(AnalysisPoints(f"damping/identified/{label}", time,
                                     np.array([estimate.real_part_per_rev for estimate in estimates])))
        points.append(AnalysisPoints(f"frequency/identified/{label}", time,
                                     np.array([estimate.frequency_per_rev for estimate in estimates])))
    for channel in dict.fromkeys(sample.channel for sample in update.growth):
        samples = [sample for sample in update.growth if sample.channel == channel]
        points.append(AnalysisPoints(f"growth/{channel}", np.array([sample.time for sample in samples]),
                                     np.array([sample.log_amplitude_ratio for sample in samples])))
    return points
