"""Damping of one mode over time: moving-block analysis (``ident.moving_block``) in sliding windows.

A record whose system changes slowly (a flight-test point sequence, an inflow ramp through a flutter boundary) has
a damping that changes too. Each window of duration ``window_duration`` is analysed on its own, at the analysis
frequency given for its centre, and its estimate is placed at the window centre (the estimate averages the window,
so it is the damping at the centre for a damping that varies linearly). Windows start every ``hop`` seconds.

Reliability: a window whose ln F(tau) curve is not a straight line (residual rms above
``maximum_residual_rms``) holds more than one mode near the analysis frequency, or forced response, or the mode at
the noise floor; its estimate is marked unreliable (Bousman & Winkler 1981 read the same from the curve's shape).
So is a window whose damped frequency (from the phase slope) lies more than ``maximum_frequency_offset`` (relative)
from the analysis frequency: the block coefficient then follows another, stronger mode within the main lobe.

:class:`SlidingMovingBlock` takes the record piece by piece (streaming) and keeps only the last window of samples,
so memory does not grow with the record; :func:`sliding_moving_block` analyses a whole record the same way.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Callable

import numpy as np

from ident.errors import IdentificationError
from ident.moving_block import BlockWindow, MovingBlockParameters, moving_block
from ident.signal_checks import check_positive_finite, check_sampling_interval


@dataclass(frozen=True)
class SlidingWindowParameters:
    """Settings of the sliding analysis: ``window_duration`` [s] of each analysed window (the moving block inside
    it is half of it, the classic choice), ``hop`` [s] between window starts, the block ``window`` and the
    ``maximum_residual_rms`` of ln F and the ``maximum_frequency_offset`` (relative) of the damped frequency from the
    analysis frequency for a reliable estimate."""

    window_duration: float
    hop: float
    window: BlockWindow = BlockWindow.HANN
    maximum_residual_rms: float = 0.03
    maximum_frequency_offset: float = 0.05

    def __post_init__(self) -> None:
        check_positive_finite(self.window_duration, "window_duration")
        check_positive_finite(self.hop, "hop")
        check_positive_finite(self.maximum_residual_rms, "maximum_residual_rms")
        check_positive_finite(self.maximum_frequency_offset, "maximum_frequency_offset")


@dataclass(frozen=True)
class WindowDampingEstimate:
    """One window: ``centre_time`` [s], damped ``angular_frequency`` [rad/s], ``decay_rate`` sigma [1/s, negative =
    growing], ``damping_ratio`` sigma / |s|, ``residual_rms`` of the ln F line and whether it is ``reliable``."""

    centre_time: float
    angular_frequency: float
    decay_rate: float
    damping_ratio: float
    residual_rms: float
    reliable: bool

    @property
    def real_part(self) -> float:
        """Re(s) = -decay_rate [1/s]."""
        return -self.decay_rate


class SlidingMovingBlock:
    """Streaming sliding-window moving-block analysis of one channel sampled every ``sampling_interval`` s from
    ``start_time``; ``analysis_frequency(centre_time)`` gives omega [rad/s] for each window."""

    def __init__(self, sampling_interval: float, parameters: SlidingWindowParameters,
                 analysis_frequency: Callable[[float], float], start_time: float = 0.0) -> None:
        self.sampling_interval = check_sampling_interval(sampling_interval)
        self.parameters = parameters
        self._frequency = analysis_frequency
        self._window_samples = int(round(parameters.window_duration / self.sampling_interval))
        self._hop_samples = max(1, int(round(parameters.hop / self.sampling_interval)))
        if self._window_samples < 8:
            raise IdentificationError(
                f"window_duration {parameters.window_duration:.6g} s holds {self._window_samples} samples of "
                f"{self.sampling_interval:.6g} s: give a window of at least 8 samples")
        self._start_time = float(start_time)
        self._buffer = np.zeros(0)
        self._buffer_first_index = 0
        self._next_window_start = 0

    def push(self, values) -> tuple[WindowDampingEstimate, ...]:
        """Append consecutive samples; returns the estimates of the windows they complete."""
        self._buffer = np.concatenate([self._buffer, np.asarray(values, dtype=float).reshape(-1)])
        estimates = []
        while self._next_window_start + self._window_samples <= self._buffer_first_index + self._buffer.size:
            offset = self._next_window_start - self._buffer_first_index
            segment = self._buffer[offset:offset + self._window_samples]
            centre = self._start_time + (self._next_window_start + 0.5 * (self._window_samples - 1)) \
                * self.sampling_interval
            estimate = self._estimate(segment, centre)
            if estimate is not None:
                estimates.append(estimate)
            self._next_window_start += self._hop_samples
        keep_from = self._next_window_start - self._buffer_first_index
        if keep_from > 0:
            self._buffer = self._buffer[keep_from:]
            self._buffer_first_index += keep_from
        return tuple(estimates)

    def _estimate(self, segment: np.ndarray, centre_time: float) -> WindowDampingEstimate | None:
        omega = float(self._frequency(centre_time))
        try:
            result = moving_block(segment - segment.mean(), self.sampling_interval, MovingBlockParameters(
                angular_frequency=omega, window=self.parameters.window))
        except IdentificationError:  # a window too short for the frequency, or a vanishing amplitude: no estimate
            return None
        return WindowDampingEstimate(
            centre_time=centre_time,
            angular_frequency=result.angular_frequency,
            decay_rate=result.decay_rate,
            damping_ratio=result.damping_ratio,
            residual_rms=result.residual_rms,
            reliable=bool(result.residual_rms <= self.parameters.maximum_residual_rms
                          and abs(result.angular_frequency - omega) <= self.parameters.maximum_frequency_offset * omega
                          and math.isfinite(result.decay_rate)),
        )


def sliding_moving_block(signal, sampling_interval: float, parameters: SlidingWindowParameters,
                         analysis_frequency: Callable[[float], float] | float) -> tuple[WindowDampingEstimate, ...]:
    """The estimates of every window of a whole record ``signal`` (n_samples,) starting at t = 0;
    ``analysis_frequency`` is omega [rad/s] or a function of the window centre time."""
    frequency = analysis_frequency if callable(analysis_frequency) else (lambda _: float(analysis_frequency))
    return SlidingMovingBlock(sampling_interval, parameters, frequency).push(signal)
