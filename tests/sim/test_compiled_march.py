"""The generalized-α march in compiled chunks against the Python stepper of the same scheme (two independent
implementations: the compiled one keeps an iteration matrix per azimuth step and has no line search, so only the
Newton path differs): equal trajectories to the Newton tolerance and visibly different ones when the compiled march
is given a loose tolerance, the same numbers twice, a Newton failure reported with its remedy, an interruption
that keeps the steps of the chunks done, and the runs that are not compiled say so."""

from __future__ import annotations

import math

import numpy as np
import pytest

from sim.config import load_config
from sim.errors import SimulationError
from sim.solvers.compiled_generalized_alpha import CompiledGeneralizedAlpha, CompiledProblem
from sim.solvers.generalized_alpha import GeneralizedAlpha
from sim.solvers.time_integration import NewtonOptions, StopReason, march
from sim.solvers.trim import trim_windmill
from sim.system.models import build_model
from sim.workflows.simulation import (
    EventType,
    InflowRamp,
    SimulationSettings,
    TipImpulse,
    reuse_scales,
    simulate,
)
from tests.sim.march_comparison import difference_over_response

STEPS_PER_REVOLUTION = 32
# the Newton tests stop at 1e-8 of |q| per step (NewtonOptions); the two Newton paths then differ by ~1e-9 of the
# response over a few hundred steps (measured, both models), far below this bound and far above rounding
NEWTON_AGREEMENT = 1e-6


@pytest.fixture(scope="module")
def rigid():
    return build_model(load_config().parameters, "rigid")


def _both_marches(model, perturbation, revolutions=4.0):
    settings = dict(revolutions=revolutions, steps_per_revolution=STEPS_PER_REVOLUTION)
    compiled = simulate(model, 1.0, perturbation, SimulationSettings(**settings))
    stepper = simulate(model, 1.0, perturbation, SimulationSettings(**settings, compiled_march=False))
    return compiled, stepper


def test_the_compiled_march_follows_the_python_stepper_to_the_newton_tolerance(rigid):
    compiled, stepper = _both_marches(rigid, TipImpulse("x_h", 800.0, 0.01))
    assert compiled.compiled_march and "compiled" in compiled.solver
    assert not stepper.compiled_march and "compiled" not in stepper.solver
    assert compiled.stop_reason is stepper.stop_reason is StopReason.COMPLETED
    assert np.array_equal(compiled.time, stepper.time)
    for name in ("displacement", "velocity", "acceleration"):
        assert difference_over_response(getattr(compiled, name), getattr(stepper, name),
                                         getattr(stepper, name)[0]) < NEWTON_AGREEMENT, name
    # the kept matrices serve most steps after the first revolution, with fewer Newton iterations than the stepper
    assert compiled.jacobian_reuse.reused > 2 * compiled.jacobian_reuse.computed
    assert compiled.counters.newton_iterations < stepper.counters.newton_iterations


def test_the_elastic_model_marched_compiled_follows_the_python_stepper(rigid):
    elastic = build_model(load_config().parameters, "elastic")
    compiled, stepper = _both_marches(elastic, TipImpulse("alpha_h", 300.0, 0.01), revolutions=2.0)
    assert "compiled" in compiled.solver
    for name in ("displacement", "velocity"):
        assert difference_over_response(getattr(compiled, name), getattr(stepper, name),
                                         getattr(stepper, name)[0]) < NEWTON_AGREEMENT, name


def _direct_marches(model, newton: NewtonOptions, steps: int = 3 * STEPS_PER_REVOLUTION, forcing=None,
                    passage_symmetry: bool = False, problems: list | None = None):
    """The compiled march of the trimmed model from a 2 cm wing-tip and 0.01 rad teeter offset (with the kept
    matrices carried over the blade passages where ``passage_symmetry``; the problem appended to ``problems``)."""
    trim = trim_windmill(model, 1.0)
    omega = model.parameters.rotor.rotational_speed
    step = 2.0 * math.pi / omega / STEPS_PER_REVOLUTION
    start = trim.displacement.copy()
    start[model.layout.index("x_h")] += 0.02
    start[model.layout.index("teeter")] += 0.01
    scale = reuse_scales(trim.model)
    problem = CompiledProblem(trim.model.evaluation, None if forcing is None else 0,
                              (lambda time: 0.0) if forcing is None else forcing, STEPS_PER_REVOLUTION, scale,
                              scale * omega, 0.05,
                              passage_symmetry=trim.model.blade_passage_symmetry() if passage_symmetry else None,
                              passages=trim.model.blade_count if passage_symmetry else 1)
    if problems is not None:
        problems.append(problem)
    compiled = march(trim.model, initial_time=0.0, initial_displacement=start,
                     initial_velocity=np.zeros(model.dimension), step=step, step_count=steps,
                     solver=CompiledGeneralizedAlpha(GeneralizedAlpha(0.9, newton=newton), problem))
    return compiled, start, trim, step


def test_a_loose_newton_tolerance_in_the_compiled_march_shows_in_the_comparison(rigid):
    """The agreement above measures Newton convergence: at relative tolerance 1e-3 the compiled march leaves the
    stepper's trajectory by more than the bound, at the default it stays within."""
    tight, start, trim, step = _direct_marches(rigid, NewtonOptions())
    loose, _, _, _ = _direct_marches(rigid, NewtonOptions(relative_tolerance=1e-3, absolute_tolerance=1e-6))
    stepper = march(trim.model, initial_time=0.0, initial_displacement=start,
                    initial_velocity=np.zeros(rigid.dimension), step=step, step_count=3 * STEPS_PER_REVOLUTION,
                    solver=GeneralizedAlpha(0.9))
    assert difference_over_response(tight.displacement, stepper.displacement, start) < NEWTON_AGREEMENT
    assert difference_over_response(loose.displacement, stepper.displacement, start) > NEWTON_AGREEMENT


def test_the_jacobians_one_blade_passage_later_are_the_kept_ones_carried_by_the_symmetry(rigid):
    """What carrying a kept matrix to the next blade passage rests on: the residual is equivariant,
    R(t + T/N, S q, S qdot, S qddot) = S R(t, q, qdot, qddot) (S the signed permutation of one passage), so its exact
    Jacobians at the carried state are S K S^T, S C S^T, S M S^T: at random states of the two-bladed teetering rotor
    (rigid and elastic blades) and of a three-bladed gimballed one (N = 3)."""
    gimballed = load_config(overrides={"rotor": {"blade_count": 3, "hub": "gimballed",
                                                 "gimbal_frequency_per_rev": 1.3}}).parameters
    generator = np.random.default_rng(11)
    for model in (rigid, build_model(load_config().parameters, "elastic"), build_model(gimballed, "rigid")):
        symmetry = model.blade_passage_symmetry()
        omega = model.parameters.rotor.rotational_speed
        passage = 2.0 * math.pi / omega / model.blade_count
        size = reuse_scales(model) * 0.02
        for time in (0.013, 0.071):
            q = size * generator.standard_normal(model.dimension)
            qd = omega * size * generator.standard_normal(model.dimension)
            qdd = omega**2 * size * generator.standard_normal(model.dimension)
            here = model.jacobians(time, q, qd, qdd)
            later = model.jacobians(time + passage, symmetry @ q, symmetry @ qd, symmetry @ qdd)
            for name, first, second in zip(("K", "C", "M"), here, later):
                np.testing.assert_allclose(second, symmetry @ first @ symmetry.T, rtol=0.0,
                                           atol=1e-11 * np.max(np.abs(first)),
                                           err_msg=f"{model.name}, {model.blade_count} blades, {name}")
            # the state itself, not carried, has other Jacobians there: the comparison can fail
            uncarried = model.jacobians(time + passage, q, qd, qdd)[0]
            assert np.max(np.abs(uncarried - symmetry @ here[0] @ symmetry.T)) > 1e-6 * np.max(np.abs(here[0]))


def test_the_kept_matrices_serve_the_next_blade_passage(rigid):
    """Near the trim every azimuth step of the first revolution evaluates its iteration matrix (P of them); with the
    two-bladed rotor's passage symmetry the second half-revolution takes the first half's, carried by S (P / 2). Over
    three revolutions the trajectory is the same to the Newton tolerance."""
    problems = []
    for symmetry in (False, True):
        _direct_marches(rigid, NewtonOptions(), steps=STEPS_PER_REVOLUTION, passage_symmetry=symmetry,
                        problems=problems)
    assert problems[0].tangent_reuse.computed == STEPS_PER_REVOLUTION
    assert problems[1].tangent_reuse.computed == STEPS_PER_REVOLUTION // 2
    own, start, _, _ = _direct_marches(rigid, NewtonOptions())
    carried, _, _, _ = _direct_marches(rigid, NewtonOptions(), passage_symmetry=True)
    assert "blade passages" in carried.solver and "blade passages" not in own.solver
    assert difference_over_response(carried.displacement, own.displacement, start) < NEWTON_AGREEMENT


def test_a_passage_symmetry_that_is_no_signed_permutation_of_whole_passages_is_refused(rigid):
    trim = trim_windmill(rigid, 1.0)
    scale = reuse_scales(trim.model)
    symmetry = trim.model.blade_passage_symmetry()
    for wrong, passages, message in ((0.5 * symmetry, 2, "signed permutation"), (symmetry, 3, "do not divide")):
        problem = CompiledProblem(trim.model.evaluation, None, lambda time: 0.0, STEPS_PER_REVOLUTION, scale,
                                  scale, 0.05, passage_symmetry=wrong, passages=passages)
        with pytest.raises(SimulationError, match=message):
            CompiledGeneralizedAlpha(GeneralizedAlpha(0.9), problem)


def test_the_compiled_march_gives_the_same_numbers_twice(rigid):
    first, _, _, _ = _direct_marches(rigid, NewtonOptions())
    second, _, _, _ = _direct_marches(rigid, NewtonOptions())
    assert np.array_equal(first.displacement, second.displacement)
    assert np.array_equal(first.acceleration, second.acceleration)


def test_a_step_that_does_not_converge_is_a_newton_failure_with_its_remedy(rigid):
    with pytest.raises(SimulationError, match="the first step failed.*no line search.*compiled_march=False"):
        _direct_marches(rigid, NewtonOptions(max_iterations=1))


def test_an_interruption_keeps_the_steps_of_the_chunks_marched(rigid):
    """A Ctrl-C while the forcing of the third chunk is prepared (Python, between compiled chunks) stops the march
    after the 64 steps of two chunks (32 steps each), equal to the first 64 steps of the uninterrupted run."""
    step = 2.0 * math.pi / rigid.parameters.rotor.rotational_speed / STEPS_PER_REVOLUTION

    def forcing(time):
        if time > 70 * step:
            raise KeyboardInterrupt
        return 0.0

    interrupted, start, trim, _ = _direct_marches(rigid, NewtonOptions(), forcing=forcing)
    whole, _, _, _ = _direct_marches(rigid, NewtonOptions(), forcing=lambda time: 0.0)
    assert interrupted.stop_reason is StopReason.INTERRUPTED
    assert len(interrupted.time) == 65
    assert np.array_equal(interrupted.displacement, whole.displacement[:65])


def test_a_ramp_is_marched_by_the_python_stepper_and_says_so(rigid):
    run = simulate(rigid, 1.0, InflowRamp(1.0, 1.02), SimulationSettings(0.5, STEPS_PER_REVOLUTION))
    assert not run.compiled_march and "compiled" not in run.solver
    notes = [event.text for event in run.events if event.kind is EventType.INFO]
    assert any("marched by the Python stepper, not compiled" in text for text in notes), notes


def test_the_march_programs_compiling_is_counted_apart_and_changes_no_number(rigid):
    """A march whose program is not yet in the process spends compile_seconds > 0 (compiled, or loaded from the disk
    cache) within march_seconds; the same run again uses the program kept in the process: compile_seconds exactly 0
    (nothing compiled) and the same numbers bit for bit, so the rate the command line prints is the march's."""
    from sim.solvers import compiled_generalized_alpha

    impulse, settings = TipImpulse("z_h", 2000.0, 0.02), SimulationSettings(1.0, STEPS_PER_REVOLUTION)
    compiled_generalized_alpha._chunk_program.cache_clear()
    first = simulate(rigid, 1.0, impulse, settings)
    again = simulate(rigid, 1.0, impulse, settings)
    assert first.compiled_march and again.compiled_march
    assert 0.0 < first.counters.compile_seconds < first.march_seconds
    assert again.counters.compile_seconds == 0.0
    np.testing.assert_array_equal(first.displacement, again.displacement)
