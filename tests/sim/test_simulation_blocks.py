"""A simulation handed out in blocks while it marches (the streaming recordings' input), ramps that dwell, the
prediction along a run and the animation of a Floquet mode: exact partition of the history, events once each,
the final event with the final block, the dwell's inflow ratio and crossing time, the mode's own multiplier."""

from __future__ import annotations

import math

import numpy as np
import pytest

from sim.config import load_config
from sim.workflows.mode_animation import animate_mode, periodic_interpolation
from sim.system.models import build_model
from sim.workflows.onset_prediction import SHOWN_REAL_PART_PER_REV, prediction_from_sweep
from sim.workflows.simulation import EventType, InflowRamp, SimulationSettings, TipImpulse, simulate
from sim.workflows.sweep import floquet_sweep


@pytest.fixture(scope="module")
def model():
    return build_model(load_config().parameters, "rigid")


def _collect(blocks):
    return lambda block: blocks.append(block)


def test_blocks_partition_the_history_and_deliver_every_event_once(model):
    blocks = []
    run = simulate(model, 1.0, TipImpulse("x_h", 800.0, 0.01), SimulationSettings(3.0, 32),
                   on_block=_collect(blocks), block_samples=20)
    assert [block.sample_count for block in blocks] == [20, 20, 20, 20, 17]
    assert [block.final for block in blocks] == [False] * 4 + [True]
    assert np.array_equal(np.concatenate([block.time for block in blocks]), run.time)
    for name in ("displacement", "velocity", "acceleration", "inflow_ratio", "collective", "forcing"):
        assert np.array_equal(np.concatenate([getattr(block, name) for block in blocks]), getattr(run, name)), name
    delivered = [event for block in blocks for event in block.events]
    assert delivered == list(run.events)
    for index, block in enumerate(blocks):
        lower = blocks[index - 1].time[-1] if index else -math.inf
        assert all(lower < event.time <= block.time[-1] or (index == 0 and event.time == 0.0)
                   for event in block.events)


def _stream_of(blocks, condition, block_samples=4):
    from sim.workflows.simulation_blocks import BlockStream

    return BlockStream(_collect(blocks), block_samples, trim=None, events=[], condition=condition)


def _add_samples(stream, times):
    for t in times:
        stream.add(t, np.full(2, t), np.zeros(2), np.zeros(2))


def test_an_interruption_while_a_block_is_built_loses_no_sample():
    """A signal that stops the run while a block's conditions are computed leaves the block's samples buffered:
    the final block carries them, and every sample is handed out exactly once."""
    interrupted = []

    def condition(time):
        if time == 2.0 and not interrupted:
            interrupted.append(time)
            raise KeyboardInterrupt
        return 1.0, 0.0, 0.0

    blocks = []
    stream = _stream_of(blocks, condition)
    _add_samples(stream, [0.0, 1.0, 2.0, 3.0])
    with pytest.raises(KeyboardInterrupt):
        _add_samples(stream, [4.0])  # the fifth sample completes the block [0 .. 3], which is then built
    assert interrupted == [2.0] and blocks == []
    _add_samples(stream, [5.0, 6.0])
    stream.finish([])
    assert np.array_equal(np.concatenate([block.time for block in blocks]), np.arange(7.0))
    assert [block.final for block in blocks][-1] and all(not block.final for block in blocks[:-1])


def _with_termination_handler(body):
    """Run ``body`` with SIGTERM raising TerminationRequested (as the command line does) and a second thread alive
    (as XLA's thread pool is): the kernel may deliver a process signal to any thread that does not block it."""
    import signal
    import threading

    from sim.errors import TerminationRequested

    def handle(number, frame):
        raise TerminationRequested()

    release = threading.Event()
    other_thread = threading.Thread(target=release.wait, daemon=True)
    other_thread.start()
    previous = signal.signal(signal.SIGTERM, handle)
    try:
        return body()
    finally:
        signal.signal(signal.SIGTERM, previous)
        release.set()
        other_thread.join()


def test_a_signal_during_the_hand_over_stops_the_run_after_the_block_is_handed_out():
    """SIGTERM sent while the callback writes a block is held back until the callback returns: the block is
    written whole and counted as handed out (no sample twice, none lost)."""
    import os
    import signal

    from sim.errors import TerminationRequested
    from sim.workflows.simulation_blocks import BlockStream

    written = []

    def writer(block):
        if not written:
            os.kill(os.getpid(), signal.SIGTERM)  # arrives in the middle of the write
            for _ in range(1000):  # bytecodes at which a handler not held back would run
                pass
        written.append(block.time.copy())

    stream = BlockStream(writer, 3, trim=None, events=[], condition=lambda time: (1.0, 0.0, 0.0))

    def body():
        with pytest.raises(TerminationRequested):
            _add_samples(stream, [0.0, 1.0, 2.0, 3.0, 4.0])

    _with_termination_handler(body)
    assert [list(times) for times in written] == [[0.0, 1.0, 2.0]] and stream.samples_added == 4
    stream.finish([])
    assert np.array_equal(np.concatenate(written), np.arange(4.0))


def test_a_signal_held_in_nested_bodies_reaches_the_handler_after_the_outermost():
    import os
    import signal

    from sim.errors import TerminationRequested, deferred_interruptions

    steps = []

    def body():
        with pytest.raises(TerminationRequested):
            with deferred_interruptions():
                with deferred_interruptions():
                    os.kill(os.getpid(), signal.SIGTERM)
                    steps.append("inner")
                steps.append("outer")
            steps.append("after")  # not reached: the signal is raised when the outer body ends

    _with_termination_handler(body)
    assert steps == ["inner", "outer"]


def test_the_final_block_carries_the_amplitude_limit(model):
    blocks = []
    settings = SimulationSettings(3.0, 32, translation_limit=1e-4)
    run = simulate(model, 1.0, TipImpulse("x_h", 800.0, 0.01), settings, on_block=_collect(blocks), block_samples=8)
    assert run.stop_reason.value == "stop_condition" and len(run.time) < 3 * 32
    assert blocks[-1].final and blocks[-1].sample_count >= 1
    assert [event.kind for event in blocks[-1].events][-1] is EventType.AMPLITUDE_LIMIT
    assert blocks[-1].events[-1].time == run.time[-1]


def test_a_ramp_that_dwells_holds_its_end_and_places_the_crossing_on_the_ramp(model):
    """ramp 1.0 -> 1.1 over 1 of 2 revolutions: lambda = 1.1 from revolution 1 on; a critical ratio 1.075 is reached
    at 3/4 of the ramp, 0.75 revolution."""
    run = simulate(model, 1.0, InflowRamp(1.0, 1.1, 1.0), SimulationSettings(2.0, 32),
                   critical_inflow_ratios={"c": 1.075})
    period = 2.0 * math.pi / model.parameters.rotor.rotational_speed
    held = run.time >= period * (1.0 - 1e-9)
    assert np.all(run.inflow_ratio[held] == pytest.approx(1.1, abs=1e-12))
    assert run.inflow_ratio[16] == pytest.approx(1.05, abs=1e-12)
    (crossing,) = [event for event in run.events if event.kind is EventType.DAMPING_ZERO_CROSSING]
    assert crossing.time == pytest.approx(0.75 * period, rel=1e-12)


def test_the_prediction_interpolates_the_sweep_and_shows_the_modes_near_zero(model):
    sweep = floquet_sweep(model, np.linspace(1.1, 1.3, 5), refine_critical=False)
    prediction = prediction_from_sweep(model, sweep, always=("beta1",))
    labels = [mode.label for mode in prediction.modes]
    assert set(labels) == {"c", "t", "beta1"}
    for curve in sweep.modes:
        if curve.label in labels:
            mode = prediction.mode(curve.label)
            assert np.allclose(mode.real_part_at(sweep.inflow_ratio), curve.real_part_per_rev)
            halfway = 0.5 * (sweep.inflow_ratio[1] + sweep.inflow_ratio[2])
            assert mode.real_part_at(halfway) == pytest.approx(0.5 * np.sum(curve.real_part_per_rev[1:3]))
        else:
            assert np.nanmax(curve.real_part_per_rev) <= SHOWN_REAL_PART_PER_REV or curve.label in (
                "rotor_azimuth", "rotor_speed", "wing_axial")
    assert [prediction.mode(label).channel for label in ("c", "t", "beta1")] == ["x_h", "alpha_h", "teeter"]


def test_periodic_interpolation_is_exact_for_a_trigonometric_polynomial():
    period = 0.3
    samples = np.arange(16) * period / 16
    signal = lambda t: 1.0 + np.cos(2 * math.pi * t / period) - 0.5 * np.sin(2 * math.pi * 7 * t / period + 0.2)
    time = np.linspace(0.0, 2.5 * period, 41)
    assert np.allclose(periodic_interpolation(signal(samples), period, time).real, signal(time), atol=1e-12)


def test_an_animated_divergence_grows_by_its_multiplier_each_revolution(model):
    """The 1/rev torsion divergence at lambda 1.3 has a real multiplier Lambda: with growth shown, the motion one
    revolution later is Lambda times the motion now; with growth removed, it repeats (times the sign of Lambda)."""
    shown = animate_mode(model, "t", 1.3, revolutions=2.0, samples_per_revolution=16, growth_removed=False)
    multiplier = shown.mode.multiplier
    assert shown.mode.real_multiplier and abs(multiplier.imag) < 1e-9
    now, later = shown.perturbation[:17], shown.perturbation[16:33]
    assert np.allclose(later, multiplier.real * now, rtol=0, atol=1e-9 * np.max(np.abs(now)))
    removed = animate_mode(model, "t", 1.3, revolutions=2.0, samples_per_revolution=16)
    now, later = removed.perturbation[:17], removed.perturbation[16:33]
    assert np.allclose(later, np.sign(multiplier.real) * now, rtol=0, atol=1e-9 * np.max(np.abs(now)))
    scaled = np.max(np.abs(removed.perturbation[:17] / np.where(
        np.array([d.unit for d in model.layout.dofs]) == "m", model.parameters.rotor.radius, 1.0)))
    assert scaled == pytest.approx(0.01, rel=1e-12)
