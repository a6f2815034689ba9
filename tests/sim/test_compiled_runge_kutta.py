"""Classical RK4 marched in compiled chunks (``sim.solvers.compiled_runge_kutta``) against the Python RK4 stepper of
the same scheme: the same arithmetic in another order (XLA, the mass matrix by automatic differentiation in q̈ alone
instead of the model's full Jacobians), so the trajectories agree to rounding amplified by the march, and a march
with one step fewer per revolution shows how far a real difference lies; a forced run, an unstable step that reports
the explicit scheme's limit, and an interruption that keeps the chunks marched."""

from __future__ import annotations

import math

import numpy as np
import pytest

from sim.config import load_config
from sim.solvers.compiled_runge_kutta import CompiledForcedResidual, CompiledRungeKutta4
from sim.solvers.explicit_runge_kutta import ClassicalRungeKutta4
from sim.solvers.time_integration import StopReason, march
from sim.solvers.trim import trim_windmill
from sim.system.models import build_model
from sim.workflows.simulation import Integrator, SimulationSettings, TipImpulse, simulate
from tests.sim.march_comparison import difference_over_response

STEPS_PER_REVOLUTION = 64
# rounding (1e-16) amplified over a few hundred steps of a lightly damped system: measured 1e-15 .. 3e-15 of the
# response (both models); a discretisation change (63 instead of 64 steps per revolution, compared at equal times by
# interpolation) is ~1e-4
ROUNDING_AGREEMENT = 1e-11


@pytest.fixture(scope="module")
def rigid():
    return build_model(load_config().parameters, "rigid")


def _both(model, perturbation, revolutions):
    runs = [simulate(model, 1.0, perturbation,
                     SimulationSettings(revolutions, STEPS_PER_REVOLUTION, integrator=Integrator.RUNGE_KUTTA_4,
                                        compiled_march=compiled)) for compiled in (True, False)]
    return runs


@pytest.mark.parametrize("name, revolutions", [("rigid", 3.0), ("elastic", 0.5)])
def test_the_compiled_rk4_follows_the_python_rk4_to_rounding(name, revolutions):
    """A forced run (the tip impulse is a generalised force over the first 0.01 s) of both models: equal times,
    displacements, velocities and accelerations to 1e-11 of the response."""
    model = build_model(load_config().parameters, name)
    compiled, python = _both(model, TipImpulse("x_h", 800.0, 0.01), revolutions)
    assert compiled.compiled_march and "compiled" in compiled.solver
    assert not python.compiled_march and "compiled" not in python.solver
    assert compiled.stop_reason is python.stop_reason is StopReason.COMPLETED
    assert np.array_equal(compiled.time, python.time)
    for field in ("displacement", "velocity", "acceleration"):
        assert difference_over_response(getattr(compiled, field), getattr(python, field),
                                         getattr(python, field)[0]) < ROUNDING_AGREEMENT, field
    assert compiled.counters.mass_matrix_evaluations == python.counters.mass_matrix_evaluations


def test_the_comparison_sees_a_change_of_the_step(rigid):
    """The agreement above can fail: the same run at 63 steps per revolution, interpolated to the 64-step times,
    differs by far more than the bound (the RK4 error, ~h^4)."""
    impulse = TipImpulse("x_h", 800.0, 0.01)
    fine = simulate(rigid, 1.0, impulse, SimulationSettings(2.0, 64, integrator=Integrator.RUNGE_KUTTA_4))
    coarse = simulate(rigid, 1.0, impulse, SimulationSettings(2.0, 63, integrator=Integrator.RUNGE_KUTTA_4))
    times = fine.time[fine.time <= coarse.time[-1]]
    column = rigid.layout.index("x_h")
    resampled = np.interp(times, coarse.time, coarse.displacement[:, column])
    reference = fine.displacement[: len(times), column]
    assert (np.max(np.abs(resampled - reference)) / np.max(np.abs(reference - reference[0]))) > 1e3 * ROUNDING_AGREEMENT


def _direct(model, steps_per_revolution, step_count, forcing=lambda time: 0.0):
    trim = trim_windmill(model, 1.0)
    step = 2.0 * math.pi / model.parameters.rotor.rotational_speed / steps_per_revolution
    start = trim.displacement.copy()
    start[model.layout.index("x_h")] += 0.02
    solver = CompiledRungeKutta4(ClassicalRungeKutta4(), CompiledForcedResidual(trim.model.evaluation, 0, forcing))
    return march(trim.model, initial_time=0.0, initial_displacement=start, initial_velocity=np.zeros(model.dimension),
                 step=step, step_count=step_count, solver=solver)


def test_too_coarse_a_step_stops_with_the_explicit_schemes_limit(rigid):
    """At 8 steps per revolution the stiffest rigid-baseline mode is outside RK4's stability region: the state grows
    to inf/NaN and the march stops with the step limit in its message, not with garbage."""
    history = _direct(rigid, 8, 400)
    assert history.stop_reason is StopReason.NON_FINITE_STATE
    assert "stable only for ω h <" in history.stop_message
    assert np.all(np.isfinite(history.displacement))


def test_an_interruption_keeps_the_steps_of_the_chunks_marched(rigid):
    """A Ctrl-C while the forcing of the third chunk is prepared stops the march after two chunks of 32 steps,
    equal to the first 64 steps of the uninterrupted run."""
    step = 2.0 * math.pi / rigid.parameters.rotor.rotational_speed / STEPS_PER_REVOLUTION

    def forcing(time):
        if time > 70 * step:
            raise KeyboardInterrupt
        return 0.0

    interrupted = _direct(rigid, STEPS_PER_REVOLUTION, 128, forcing)
    whole = _direct(rigid, STEPS_PER_REVOLUTION, 128)
    assert interrupted.stop_reason is StopReason.INTERRUPTED
    assert len(interrupted.time) == 65
    assert np.array_equal(interrupted.displacement, whole.displacement[:65])
