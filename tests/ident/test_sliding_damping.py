"""Sliding-window moving-block damping: known answers on synthetic signals (decaying, growing, a damping that changes
linearly in time, two modes), streaming equals the whole-record analysis, and the reliability flags."""

from __future__ import annotations

import math

import numpy as np
import pytest

from ident.errors import IdentificationError
from ident.sliding_damping import SlidingMovingBlock, SlidingWindowParameters, sliding_moving_block

DT = 0.005
OMEGA = 2.0 * math.pi * 1.7


def _mode(time: np.ndarray, decay_rate: float, omega: float = OMEGA) -> np.ndarray:
    return np.exp(-decay_rate * time) * np.cos(omega * time + 0.3)


@pytest.mark.parametrize("decay_rate", [0.4, 0.05, -0.3])
def test_constant_damping_is_found_in_every_window(decay_rate: float) -> None:
    time = np.arange(4000) * DT
    estimates = sliding_moving_block(_mode(time, decay_rate), DT, SlidingWindowParameters(6.0, 1.0), OMEGA)
    assert len(estimates) == 15
    expected_ratio = decay_rate / math.hypot(decay_rate, OMEGA)
    for estimate in estimates:
        assert estimate.reliable
        assert estimate.decay_rate == pytest.approx(decay_rate, abs=2e-3)
        assert estimate.angular_frequency == pytest.approx(OMEGA, rel=1e-3)
        assert estimate.damping_ratio == pytest.approx(expected_ratio, abs=2e-4)
    assert [e.centre_time for e in estimates] == pytest.approx([3.0 - 0.5 * DT + k for k in range(15)])


def test_a_damping_that_changes_linearly_is_the_centre_value() -> None:
    """sigma(t) = 0.2 - 0.05 t (a ramp through a flutter boundary at t = 4 s): amplitude exp(-(0.2 t - 0.025 t^2))."""
    time = np.arange(2400) * DT
    signal = np.exp(-(0.2 * time - 0.025 * time**2)) * np.cos(OMEGA * time)
    estimates = sliding_moving_block(signal, DT, SlidingWindowParameters(4.0, 0.5), OMEGA)
    for estimate in estimates:
        assert estimate.decay_rate == pytest.approx(0.2 - 0.05 * estimate.centre_time, abs=3e-3)
    signs = np.sign([estimate.decay_rate for estimate in estimates])
    assert signs[0] == 1 and signs[-1] == -1


def test_streaming_in_pieces_gives_the_whole_record_estimates() -> None:
    time = np.arange(3000) * DT
    signal = _mode(time, 0.1) + 0.3 * _mode(time, 0.6, 2.0 * OMEGA)
    parameters = SlidingWindowParameters(5.0, 0.75)
    whole = sliding_moving_block(signal, DT, parameters, OMEGA)
    streaming = SlidingMovingBlock(DT, parameters, lambda _: OMEGA)
    pieces = [estimate for start in range(0, time.size, 137) for estimate in streaming.push(signal[start:start + 137])]
    assert pieces == list(whole)


def test_a_window_dominated_by_another_mode_is_unreliable() -> None:
    """Analysed at 1.7 Hz, but a mode 100 times stronger at 1.95 Hz (within the Hann main lobe of a 3 s block)."""
    time = np.arange(2400) * DT
    signal = 0.01 * _mode(time, 0.1) + _mode(time, 0.1, 2.0 * math.pi * 1.95)
    estimates = sliding_moving_block(signal, DT, SlidingWindowParameters(6.0, 1.0), OMEGA)
    assert estimates and not any(estimate.reliable for estimate in estimates)


def test_a_window_shorter_than_eight_samples_is_refused() -> None:
    with pytest.raises(IdentificationError, match="at least 8 samples"):
        SlidingMovingBlock(DT, SlidingWindowParameters(0.02, 0.01), lambda _: OMEGA)
