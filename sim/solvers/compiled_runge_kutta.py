"""The classical Runge–Kutta march of a compiled residual in compiled chunks: the four stages of every step, each
with its mass matrix and linear solve, run inside one XLA program per chunk of steps, so that Python is visited
once per chunk.

Scheme: exactly that of :mod:`sim.solvers.explicit_runge_kutta` (Kutta 1901), on the first-order form
q̈ = −M(t, q)⁻¹ F(t, q, q̇) of R(t, q, q̇, q̈) − f(t) e_k = 0 with F = R(t, q, q̇, 0) − f(t) e_k; the start (the
consistent q̈₀, the linearity check) is that module's stepper's. One difference, in the cost only: M = ∂R/∂q̈ comes
from one forward-mode derivative of the compiled residual in q̈ alone (n tangents; for the elastic model faster than
its n cotangents, measured 3.2 against 2.1 rev/s), where the Python stepper asks the model for all three Jacobians.
A stage whose mass matrix is singular or whose state is not finite ends the march with the Python stepper's
message.

The residual marched is the model's compiled pure function (``sim.system.model_evaluation``) with a generalised
force f on one coordinate k, its values at the stage times given by the caller.
"""

from __future__ import annotations

import functools
import math
import time
from dataclasses import dataclass
from typing import Callable

import numpy as np

from sim.errors import SimulationError
from sim.solvers.compiled_chunks import ChunkBuffer, validated_chunk_steps
from sim.solvers.explicit_runge_kutta import ClassicalRungeKutta4, RungeKutta4Stepper
from sim.solvers.time_integration import SecondOrderSystem, StepFailure, StopReason, WorkTally


@dataclass(frozen=True, eq=False)
class CompiledForcedResidual:
    """The compiled residual and its forcing: the model's ``ModelEvaluation`` (pure function, structure, data),
    k of the generalised force f(t) e_k (None: no force) and f(t) [N or N m] at a time [s]."""

    evaluation: object
    forcing_coordinate: int | None
    forcing: Callable[[float], float]


@dataclass(frozen=True)
class CompiledRungeKutta4:
    """Classical RK4 marched in compiled chunks of ``chunk_steps`` steps (module docstring); a
    :class:`sim.solvers.time_integration.TimeIntegrator`."""

    scheme: ClassicalRungeKutta4
    problem: CompiledForcedResidual
    chunk_steps: int = 32

    def __post_init__(self) -> None:
        validated_chunk_steps(self.chunk_steps)
        if self.scheme.mass_matrix_is_constant:
            raise SimulationError("the compiled RK4 march evaluates the mass matrix at every stage; march a constant "
                                  "mass matrix with ClassicalRungeKutta4(mass_matrix_is_constant=True) itself")

    @property
    def description(self) -> str:
        return (f"{self.scheme.description}; marched compiled (XLA) in chunks of {self.chunk_steps} steps, the mass "
                "matrix by automatic differentiation in the acceleration")

    def start(self, system: SecondOrderSystem, initial_time: float, initial_displacement: np.ndarray,
              initial_velocity: np.ndarray, step: float, tally: WorkTally) -> CompiledRungeKutta4Stepper:
        return CompiledRungeKutta4Stepper(self, system, initial_time, initial_displacement, initial_velocity, step,
                                          tally)


class CompiledRungeKutta4Stepper(RungeKutta4Stepper):
    """A :class:`sim.solvers.time_integration.Stepper` serving the steps of compiled chunks one by one."""

    def __init__(self, integrator: CompiledRungeKutta4, system, initial_time, initial_displacement,
                 initial_velocity, step, tally) -> None:
        super().__init__(integrator.scheme, system, initial_time, initial_displacement, initial_velocity, step, tally)
        problem = integrator.problem
        n = system.dimension
        self._problem = problem
        self._chunk_steps = int(integrator.chunk_steps)
        evaluation = problem.evaluation
        start, misses = time.perf_counter(), _chunk_program.cache_info().misses
        self._program = _chunk_program(evaluation.function, evaluation.structure, evaluation.packed.layout,
                                       evaluation.packed.classes, n, self._chunk_steps)
        if _chunk_program.cache_info().misses > misses:  # compiled or loaded now, not kept in the process already
            tally.compile_seconds += time.perf_counter() - start
        self._forcing_direction = np.zeros(n)
        if problem.forcing_coordinate is not None:
            self._forcing_direction[problem.forcing_coordinate] = 1.0
        self._buffer = ChunkBuffer(self._march_chunk)

    def advance(self) -> None:
        entry = self._buffer.next()
        tally = self._tally
        tally.residual_calls += 4
        tally.residual_evaluations += 4
        tally.mass_matrix_evaluations += 4
        tally.linear_solves += 4
        self.committed = entry

    def _march_chunk(self) -> None:
        index, _, displacement, velocity, acceleration = self.committed
        count = self._chunk_steps
        step = self._step
        indices = index + 1 + np.arange(count)
        ends = self._initial_time + indices * step
        starts = self._initial_time + (indices - 1) * step
        midpoints = starts + 0.5 * step
        if self._problem.forcing_coordinate is None:
            forces = np.zeros((count, 2))
        else:
            forcing = self._problem.forcing
            forces = np.array([[forcing(float(a)), forcing(float(b))] for a, b in zip(midpoints, ends)])
        carry = tuple(np.asarray(a, dtype=float) for a in (displacement, velocity, acceleration))
        outputs = self._program(self._problem.evaluation.packed.vector, np.array([float(step)]),
                                self._forcing_direction, carry, midpoints, ends, forces)
        _, (q, qd, qdd, singular, finite) = outputs
        q, qd, qdd, singular, finite = (np.asarray(a) for a in (q, qd, qdd, singular, finite))
        for k in range(count):
            if singular[k]:
                self._buffer.append(StepFailure(
                    StopReason.SINGULAR_MATRIX,
                    f"the mass matrix ∂R/∂q̈ is singular in RK4 step {int(indices[k])} near t={float(ends[k]):.9g} s; "
                    "check the model's inertia there"))
                return
            if not finite[k]:
                self._buffer.append(StepFailure(StopReason.NON_FINITE_STATE,
                                                self._instability_message(float(ends[k]), int(indices[k]))))
                return
            self._buffer.append((int(indices[k]), float(ends[k]), q[k], qd[k], qdd[k]))


@functools.lru_cache(maxsize=None)
def _chunk_program(residual, structure, layout, data_classes: tuple, dimension: int, chunk_steps: int):
    """The compiled RK4 march of ``chunk_steps`` steps: (data vector, (h,), forcing direction (n,), (q, q̇, q̈),
    stage midpoint times, end times, forces (chunk, 2) at the midpoint and the end) -> (carry, per-step q, q̇, q̈
    and whether a stage met a singular mass matrix or a non-finite state), built once per process and residual,
    structure, data layout and shape; its traced form and XLA code are kept on disk
    (``sim.system.compiled_residual``)."""
    import jax
    import jax.numpy as jnp
    import jax.scipy.linalg

    from sim.system.compiled_residual import compiled_program, residual_name, unpacked_data

    def chunk(vector, constants, forcing_direction, carry, midpoints, ends, forces):
        data = unpacked_data(layout, vector)
        step = constants[0]
        half = 0.5 * step
        zero = jnp.zeros(dimension)

        def acceleration(time, q, qd, force):
            def equations(qdd):
                return (residual(structure, data, time[None], q[None], qd[None], qdd[None])[0]
                        - force * forcing_direction)

            value = equations(zero)
            mass = jax.jacfwd(equations)(zero)
            factor, pivots = jax.scipy.linalg.lu_factor(mass)
            singular = jnp.any(jnp.diagonal(factor) == 0.0)
            return -jax.scipy.linalg.lu_solve((factor, pivots), value), singular

        def one_step(carry, inputs):
            q, qd, qdd = carry
            midpoint, end, force = inputs
            velocity_2 = qd + half * qdd
            acceleration_2, singular_2 = acceleration(midpoint, q + half * qd, velocity_2, force[0])
            velocity_3 = qd + half * acceleration_2
            acceleration_3, singular_3 = acceleration(midpoint, q + half * velocity_2, velocity_3, force[0])
            velocity_4 = qd + step * acceleration_3
            acceleration_4, singular_4 = acceleration(end, q + step * velocity_3, velocity_4, force[1])
            sixth = step / 6.0
            new_q = q + sixth * (qd + 2.0 * velocity_2 + 2.0 * velocity_3 + velocity_4)
            new_qd = qd + sixth * (qdd + 2.0 * acceleration_2 + 2.0 * acceleration_3 + acceleration_4)
            new_qdd, singular_5 = acceleration(end, new_q, new_qd, force[1])
            singular = singular_2 | singular_3 | singular_4 | singular_5
            finite = (jnp.all(jnp.isfinite(acceleration_2)) & jnp.all(jnp.isfinite(acceleration_3))
                      & jnp.all(jnp.isfinite(acceleration_4)) & jnp.all(jnp.isfinite(new_qdd)))
            return (new_q, new_qd, new_qdd), (new_q, new_qd, new_qdd, singular, finite)

        return jax.lax.scan(one_step, carry, (midpoints, ends, forces), length=chunk_steps)

    n = dimension
    vector_shape = jax.ShapeDtypeStruct((sum(math.prod(shape) for shape in layout[1]),), jnp.float64)
    state = jax.ShapeDtypeStruct((n,), jnp.float64)
    times = jax.ShapeDtypeStruct((chunk_steps,), jnp.float64)
    arguments = (vector_shape, jax.ShapeDtypeStruct((1,), jnp.float64), state, (state,) * 3, times, times,
                 jax.ShapeDtypeStruct((chunk_steps, 2), jnp.float64))
    identity = ("runge-kutta-4 chunk", residual.__module__, residual.__qualname__, repr(structure), str(layout[0]),
                layout[1], n, chunk_steps)
    return compiled_program(chunk, identity, arguments,
                            f"the RK4 time march of the {residual_name(residual, structure)} ({n} coordinates)",
                            structure, data_classes)
