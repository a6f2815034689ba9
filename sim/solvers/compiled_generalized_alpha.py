"""The generalized-α march of a compiled residual in compiled chunks: the steps, their Newton iterations and the
iteration matrices run inside one XLA program per chunk of steps, so that Python is visited once per chunk.

Scheme: exactly that of :mod:`sim.solvers.generalized_alpha` (Chung & Hulbert 1993, equilibrium at tₙ₊₁, the
Arnold & Brüls start, the predictor 2q̈ₙ − q̈ₙ₋₁, the increment and residual tests of
:class:`sim.solvers.time_integration.NewtonOptions`); the start (consistent q̈₀ and the auxiliary acceleration) is
computed by that module's stepper. Two things differ, both in the path of the Newton iteration only, never in what a
converged step satisfies:

* the iteration matrix. The equations of a rotor at a constant operating point are periodic in the azimuth, so the
  march keeps one S = M + γ′h C + β′h² K per azimuth step of the revolution (``periodic_steps``), evaluated exactly
  (automatic derivatives) where a step first needs it, and starts each step with the matrix of its own azimuth while
  the predicted state is within ``reuse_distance`` of the state it was evaluated at (translations in units of the
  rotor radius, angles in rad, rates per Ω). Where the rotor has N blade passages per revolution
  (``passage_symmetry`` S, a signed permutation with R(t + T/N, S q, S q̇, S q̈) = S R(t, q, q̇, q̈),
  ``sim.system.dofs.blade_passage_symmetry``), the matrix kept one passage earlier serves too: at the state S q_k it
  is exactly S S_k Sᵀ (the Jacobians of an equivariant residual), so a revolution evaluates about 1/N of its
  matrices. The Python stepper instead starts each step with the previous step's
  matrix, 2π/P away in azimuth, and on the rigid baseline re-evaluates it in nearly every step after four residual
  evaluations (measured: 5.6 Newton iterations per step at 64 steps per revolution; here 2-3). S is re-evaluated at
  the current iterate when the contraction of two successive corrections exceeds ``refresh_contraction``, as there;
* no line search. A step that does not converge with an S evaluated in it within ``max_iterations`` ends the march
  with :attr:`~sim.solvers.time_integration.StopReason.NEWTON_FAILURE` and says so; the Python stepper's
  backtracking (for strongly nonlinear steps) is the remedy (``SimulationSettings(compiled_march=False)``).

The residual marched is R(t, q, q̇, q̈) − f(t) e_k, the model's compiled pure function (``sim.system.model_evaluation``)
with a generalised force f on one coordinate k, its values at the step times given by the caller.
"""

from __future__ import annotations

import functools
import math
import time
from dataclasses import dataclass, field
from typing import Callable

import numpy as np

from sim.errors import SimulationError
from sim.solvers.compiled_chunks import ChunkBuffer, validated_chunk_steps
from sim.solvers.generalized_alpha import GeneralizedAlpha, GeneralizedAlphaStepper
from sim.solvers.time_integration import SecondOrderSystem, StepFailure, StopReason, WorkTally


class TangentReuse:
    """How often a compiled march evaluated an iteration matrix's Jacobians and how often it took one kept for the
    step's azimuth or carried from the same azimuth of the previous blade passage (mutable: the march adds to it)."""

    def __init__(self) -> None:
        self.computed = 0
        self.reused = 0


@dataclass(frozen=True, eq=False)
class CompiledProblem:
    """What the compiled march needs of the system beyond its residual's Python form.

    evaluation: the model's ``ModelEvaluation`` (pure residual function, structure, data, differentiation mode).
    forcing_coordinate: k of the generalised force f(t) e_k, or None. forcing: f(t) [N or N m] at a time [s].
    periodic_steps: P, the steps of one revolution (the azimuth period of the equations).
    displacement_scale, velocity_scale: (n,) the sizes of the reuse distance (rotor radius or 1 rad; times Ω).
    reuse_distance: the largest scaled distance at which an azimuth's kept matrix starts a step.
    passage_symmetry: S (n, n), the signed permutation of one of ``passages`` blade passages per revolution
        (module docstring), or None: only the matrix kept for the step's own azimuth is reused.
    passages: N, the blade passages per revolution (P a multiple of N).
    tangent_reuse: the counters the march adds to.
    """

    evaluation: object
    forcing_coordinate: int | None
    forcing: Callable[[float], float]
    periodic_steps: int
    displacement_scale: np.ndarray
    velocity_scale: np.ndarray
    reuse_distance: float
    passage_symmetry: np.ndarray | None = None
    passages: int = 1
    tangent_reuse: TangentReuse = field(default_factory=TangentReuse)

    def passage_map(self) -> tuple[np.ndarray, np.ndarray, int]:
        """(permutation, signs, steps of one passage): (S q)_j = signs_j q_permutation_j; steps 0 without a symmetry."""
        n = len(self.displacement_scale)
        if self.passage_symmetry is None:
            return np.arange(n), np.ones(n), 0
        symmetry = np.asarray(self.passage_symmetry, dtype=float)
        permutation = np.argmax(np.abs(symmetry), axis=1)
        signs = symmetry[np.arange(n), permutation]
        rebuilt = np.zeros((n, n))
        rebuilt[np.arange(n), permutation] = signs
        if (symmetry.shape != (n, n) or not np.array_equal(rebuilt, symmetry) or not np.all(np.abs(signs) == 1.0)
                or sorted(permutation) != list(range(n))):
            raise SimulationError("passage_symmetry must be a signed permutation of the coordinates (one +-1 in each "
                                  "row and column): sim.system.dofs.blade_passage_symmetry gives it")
        if self.passages < 2 or self.periodic_steps % self.passages:
            raise SimulationError(f"{self.periodic_steps} steps per revolution do not divide into {self.passages} "
                                  "blade passages: give a multiple of the blade count, or no passage_symmetry")
        return permutation, signs, self.periodic_steps // self.passages


@dataclass(frozen=True)
class CompiledGeneralizedAlpha:
    """Generalized-α marched in compiled chunks of ``chunk_steps`` steps (module docstring); a
    :class:`sim.solvers.time_integration.TimeIntegrator`."""

    scheme: GeneralizedAlpha
    problem: CompiledProblem
    chunk_steps: int = 32

    def __post_init__(self) -> None:
        validated_chunk_steps(self.chunk_steps)
        if int(self.problem.periodic_steps) != self.problem.periodic_steps or self.problem.periodic_steps < 1:
            raise SimulationError(f"periodic_steps is {self.problem.periodic_steps!r}: give the steps of one "
                                  "revolution, an integer >= 1")
        self.problem.passage_map()  # a symmetry that is not a signed permutation of whole passages fails here

    @property
    def description(self) -> str:
        passages = (f", carried over the {self.problem.passages} blade passages"
                    if self.problem.passage_symmetry is not None else "")
        return (f"{self.scheme.description}; marched compiled (XLA) in chunks of {self.chunk_steps} steps, one exact "
                f"iteration matrix per azimuth step ({self.problem.periodic_steps} per revolution{passages}), no line "
                "search")

    def start(self, system: SecondOrderSystem, initial_time: float, initial_displacement: np.ndarray,
              initial_velocity: np.ndarray, step: float, tally: WorkTally) -> CompiledGeneralizedAlphaStepper:
        if system.dimension != len(self.problem.displacement_scale):
            raise SimulationError(f"the compiled problem has {len(self.problem.displacement_scale)} coordinates, the "
                                  f"system {system.dimension}: build both from the same model")
        return CompiledGeneralizedAlphaStepper(self, system, initial_time, initial_displacement, initial_velocity,
                                               step, tally)


class CompiledGeneralizedAlphaStepper(GeneralizedAlphaStepper):
    """A :class:`sim.solvers.time_integration.Stepper` serving the steps of compiled chunks one by one."""

    def __init__(self, integrator: CompiledGeneralizedAlpha, system, initial_time, initial_displacement,
                 initial_velocity, step, tally) -> None:
        super().__init__(integrator.scheme, system, initial_time, initial_displacement, initial_velocity, step,
                         tally)
        problem = integrator.problem
        self._problem = problem
        self._chunk_steps = int(integrator.chunk_steps)
        n = system.dimension
        periods = _phase_capacity(int(problem.periodic_steps))
        options = self._options
        evaluation = problem.evaluation
        start, misses = time.perf_counter(), _chunk_program.cache_info().misses
        self._program = _chunk_program(evaluation.function, evaluation.structure, evaluation.packed.layout,
                                       evaluation.packed.classes, evaluation.reverse_mode, n, periods,
                                       self._chunk_steps)
        if _chunk_program.cache_info().misses > misses:  # compiled or loaded now, not kept in the process already
            tally.compile_seconds += time.perf_counter() - start
        values = dict(alpha_m=self._alpha_m, alpha_f=self._alpha_f, beta=self._beta, gamma=self._gamma,
                      step=float(step), displacement_coefficient=self._displacement_coefficient,
                      velocity_coefficient=self._velocity_coefficient,
                      new_acceleration_weight=self._new_acceleration_weight,
                      relative_tolerance=options.relative_tolerance, absolute_tolerance=options.absolute_tolerance,
                      max_iterations=options.max_iterations, refresh_contraction=options.refresh_contraction,
                      reuse_distance=float(problem.reuse_distance))
        permutation, signs, passage_steps = problem.passage_map()
        values.update(periodic_steps=int(problem.periodic_steps), passage_steps=passage_steps)
        self._constants = np.array([float(values[name]) for name in _CONSTANT_NAMES])
        self._scales = np.stack([np.asarray(problem.displacement_scale, dtype=float),
                                 np.asarray(problem.velocity_scale, dtype=float), signs])
        self._passage_permutation = permutation.astype(np.int64)
        self._forcing_direction = np.zeros(n)
        if problem.forcing_coordinate is not None:
            self._forcing_direction[problem.forcing_coordinate] = 1.0
        # the kept iteration matrices: S⁻¹, |S| and the state each was evaluated at, per azimuth step
        self._kept = (np.zeros((periods, n, n)), np.zeros((periods, n, n)), np.zeros((periods, n)),
                      np.zeros((periods, n)), np.zeros(periods, dtype=bool))
        self._buffer = ChunkBuffer(self._march_chunk)

    def _start_matrix(self, time, displacement, velocity, acceleration) -> None:
        """None: the compiled march evaluates its matrices itself, per azimuth step (a singular one makes the first
        step's correction non-finite, a Newton failure)."""
        return None

    def advance(self) -> None:
        entry = self._buffer.next()
        state, counts = entry
        tally = self._tally
        iterations, evaluations, tangents = counts
        tally.newton_iterations += iterations
        tally.residual_calls += evaluations
        tally.residual_evaluations += evaluations
        tally.jacobian_evaluations += tangents
        tally.iteration_matrix_factorizations += tangents
        tally.linear_solves += iterations + tangents
        self._problem.tangent_reuse.computed += tangents
        self._problem.tangent_reuse.reused += 1 - min(tangents, 1)
        self._state = state

    def _march_chunk(self) -> None:
        index, time, displacement, velocity, acceleration, pseudo_acceleration, previous_acceleration = self._state
        count = self._chunk_steps
        indices = index + 1 + np.arange(count)
        times = self._initial_time + indices * self._step
        forcing = self._problem.forcing
        forces = np.array([forcing(float(t)) for t in times]) if self._problem.forcing_coordinate is not None \
            else np.zeros(count)
        phases = (indices % self._problem.periodic_steps).astype(np.int64)
        carry = tuple(np.asarray(a, dtype=float) for a in (displacement, velocity, acceleration, pseudo_acceleration,
                                                          previous_acceleration)) + self._kept
        outputs = self._program(self._problem.evaluation.packed.vector, self._constants, self._scales,
                                self._passage_permutation, self._forcing_direction, carry, times, forces, phases)
        end_carry, (q, qd, qdd, pseudo, iterations, evaluations, tangents, failed, increment, residual) = outputs
        self._kept = tuple(end_carry[5:])
        q, qd, qdd, pseudo = (np.asarray(a) for a in (q, qd, qdd, pseudo))
        iterations, evaluations, tangents = (np.asarray(a).astype(int) for a in (iterations, evaluations, tangents))
        failed, increment, residual = np.asarray(failed), np.asarray(increment), np.asarray(residual)
        previous = acceleration
        for k in range(count):
            if failed[k]:
                finite = math.isfinite(increment[k]) and math.isfinite(residual[k])
                what = ("the Newton correction is inf/NaN" if not finite else
                        f"no convergence within {self._options.max_iterations} iterations with an iteration matrix "
                        "evaluated in this step (the compiled march has no line search; march with the Python "
                        "stepper, SimulationSettings(compiled_march=False), for strongly nonlinear steps)")
                self._buffer.append(StepFailure(StopReason.NEWTON_FAILURE, self._failure_message(
                    float(times[k]), int(indices[k]), what, float(increment[k]), float(residual[k]))))
                return
            state = (int(indices[k]), float(times[k]), q[k], qd[k], qdd[k], pseudo[k], previous)
            self._buffer.append((state, (int(iterations[k]), int(evaluations[k]), int(tangents[k]))))
            previous = qdd[k]


def _phase_capacity(periodic_steps: int) -> int:
    """Room for the kept matrices of this many azimuth steps: the next power of two, at least 128, so that runs at
    32, 64 and 128 steps per revolution share one compiled program (the larger carry costs nothing measurable: rigid
    baseline, 20 revolutions at 64 steps, 121-123 rev/s with room for 64 and for 128)."""
    return max(128, 1 << max(0, math.ceil(math.log2(periodic_steps))))


_CONSTANT_NAMES = ("alpha_m", "alpha_f", "beta", "gamma", "step", "displacement_coefficient", "velocity_coefficient",
                   "new_acceleration_weight", "relative_tolerance", "absolute_tolerance", "max_iterations",
                   "refresh_contraction", "reuse_distance", "periodic_steps", "passage_steps")
"""The scheme's numbers, passed to the chunk program at run time (one program serves every step size, tolerance,
forcing and blade-passage symmetry): compiling the elastic residual with its Jacobians in a loop takes tens of
seconds."""


@functools.lru_cache(maxsize=None)
def _chunk_program(residual, structure, layout, data_classes: tuple, reverse_mode: bool, dimension: int,
                   periodic_steps: int, chunk_steps: int):
    """The compiled march of ``chunk_steps`` steps: (data vector, constants, scales (3, n: the reuse distance's sizes
    and the passage signs), passage permutation (n,), forcing direction (n,), carry, times, forces, phases) ->
    (carry, per-step outputs), built once per process and residual, structure, data layout and shape; its traced form
    and XLA code are kept on disk (``sim.system.compiled_residual``)."""
    import jax
    import jax.numpy as jnp

    from sim.system.compiled_residual import compiled_program, residual_name, unpacked_data

    differentiate = jax.jacrev if reverse_mode else jax.jacfwd

    def chunk(vector, constants, scales, passage_permutation, forcing_direction, carry, times, forces, phases):
        data = unpacked_data(layout, vector)
        (alpha_m, alpha_f, beta, gamma, step, coefficient_q, coefficient_v, new_acceleration_weight,
         relative_tolerance, absolute_tolerance, max_iterations, refresh_contraction, reuse_distance, periodic_steps,
         passage_steps) = (constants[k] for k in range(len(_CONSTANT_NAMES)))
        max_iterations = max_iterations.astype(jnp.int32)
        periodic_steps, passage_steps = periodic_steps.astype(jnp.int64), passage_steps.astype(jnp.int64)
        scale_q, scale_v, passage_signs = scales[0], scales[1], scales[2]
        sign_products = passage_signs[:, None] * passage_signs[None, :]

        def permuted(matrix):
            return matrix[passage_permutation][:, passage_permutation]

        def equations(time, q, qd, qdd, force):
            return residual(structure, data, time[None], q[None], qd[None], qdd[None])[0] - force * forcing_direction

        def iteration_matrix(time, q, qd, qdd):
            stiffness, damping, mass = differentiate(
                lambda q_, qd_, qdd_: equations(time, q_, qd_, qdd_, 0.0), argnums=(0, 1, 2))(q, qd, qdd)
            matrix = mass + coefficient_v * damping + coefficient_q * stiffness
            return jnp.linalg.inv(matrix), jnp.abs(matrix)

        def norms(inverse, absolute, value, q, qd):
            correction = -(inverse @ value)
            weight_q = absolute_tolerance + relative_tolerance * jnp.abs(q)
            weight_v = absolute_tolerance / step + relative_tolerance * jnp.abs(qd)
            increment = jnp.maximum(jnp.max(jnp.abs(coefficient_q * correction) / weight_q),
                                    jnp.max(jnp.abs(coefficient_v * correction) / weight_v))
            residual_weight = (absolute @ weight_q) / coefficient_q
            return correction, increment, jnp.max(jnp.abs(value) / residual_weight)

        def one_step(carry, inputs):
            q, qd, qdd, pseudo, previous_qdd, kept_inverse, kept_absolute, kept_q, kept_qd, kept_valid = carry
            time, force, phase = inputs
            known_pseudo = (alpha_f * qdd - alpha_m * pseudo) / (1.0 - alpha_m)
            base_q = q + step * qd + step * step * ((0.5 - beta) * pseudo + beta * known_pseudo)
            base_qd = qd + step * ((1.0 - gamma) * pseudo + gamma * known_pseudo)
            unknown = 2.0 * qdd - previous_qdd
            trial_q, trial_qd = base_q + coefficient_q * unknown, base_qd + coefficient_v * unknown
            def distance(kept_displacement, kept_velocity):
                return jnp.maximum(jnp.max(jnp.abs(trial_q - kept_displacement) / scale_q),
                                   jnp.max(jnp.abs(trial_qd - kept_velocity) / scale_v))

            own = kept_valid[phase] & (distance(kept_q[phase], kept_qd[phase]) < reuse_distance)
            # the matrix kept one blade passage earlier, carried to this azimuth: exact at the state S q_k
            source = jnp.mod(phase - passage_steps, periodic_steps)
            image = ((passage_steps > 0) & kept_valid[source]
                     & (distance(passage_signs * kept_q[source][passage_permutation],
                                 passage_signs * kept_qd[source][passage_permutation]) < reuse_distance))
            reuse = own | image
            inverse, absolute = jax.lax.cond(
                own, lambda: (kept_inverse[phase], kept_absolute[phase]),
                lambda: jax.lax.cond(image, lambda: (sign_products * permuted(kept_inverse[source]),
                                                     permuted(kept_absolute[source])),  # S S_k^-1 S^T, |S S_k S^T|
                                     lambda: iteration_matrix(time, trial_q, trial_qd, unknown)))
            value = equations(time, trial_q, trial_qd, unknown, force)

            # Newton state: iterations, iterations left, x, R(x), S⁻¹, |S|, fresh, previous increment, done, failed,
            # matrices evaluated, residual evaluations, state of the last evaluated matrix, last norms
            def iterate(state):
                (iterations, left, x, value, inverse, absolute, fresh, previous_increment, _, _, tangents, evaluations,
                 tangent_q, tangent_qd, _, _) = state
                q_k, qd_k = base_q + coefficient_q * x, base_qd + coefficient_v * x
                correction, increment, residual_norm = norms(inverse, absolute, value, q_k, qd_k)
                left = left - 1
                finite = jnp.isfinite(increment) & jnp.isfinite(residual_norm)
                converged = finite & (increment <= 1.0) & (residual_norm <= 1.0)
                exhausted = (left == 0) & fresh & ~converged
                contraction = increment / previous_increment
                refresh = finite & ~converged & ~exhausted & ((left == 0) | (contraction > refresh_contraction))
                inverse, absolute = jax.lax.cond(refresh, lambda: iteration_matrix(time, q_k, qd_k, x),
                                                 lambda: (inverse, absolute))
                tangent_q = jnp.where(refresh, q_k, tangent_q)
                tangent_qd = jnp.where(refresh, qd_k, tangent_qd)
                left = jnp.where(refresh & (left == 0), max_iterations, left)
                correction, increment = jax.lax.cond(
                    refresh, lambda: norms(inverse, absolute, value, q_k, qd_k)[:2], lambda: (correction, increment))
                x = x + correction
                done = converged | ~finite | exhausted
                value = jax.lax.cond(done, lambda: value, lambda: equations(
                    time, base_q + coefficient_q * x, base_qd + coefficient_v * x, x, force))
                return (iterations + 1, left, x, value, inverse, absolute, fresh | refresh, increment, done,
                        ~converged & done, tangents + refresh.astype(jnp.int32),
                        evaluations + (~done).astype(jnp.int32), tangent_q, tangent_qd, increment, residual_norm)

            start = (jnp.int32(0), max_iterations, unknown, value, inverse, absolute, ~reuse, jnp.nan,
                     jnp.bool_(False), jnp.bool_(False), (~reuse).astype(jnp.int32), jnp.int32(1), trial_q, trial_qd,
                     jnp.nan, jnp.nan)
            (iterations, _, x, _, inverse, absolute, _, _, _, failed, tangents, evaluations, tangent_q, tangent_qd,
             increment, residual_norm) = jax.lax.while_loop(lambda state: ~state[8], iterate, start)
            evaluated = tangents > 0
            kept_inverse = kept_inverse.at[phase].set(jnp.where(evaluated, inverse, kept_inverse[phase]))
            kept_absolute = kept_absolute.at[phase].set(jnp.where(evaluated, absolute, kept_absolute[phase]))
            kept_q = kept_q.at[phase].set(jnp.where(evaluated, tangent_q, kept_q[phase]))
            kept_qd = kept_qd.at[phase].set(jnp.where(evaluated, tangent_qd, kept_qd[phase]))
            kept_valid = kept_valid.at[phase].set(kept_valid[phase] | evaluated)
            new_pseudo = known_pseudo + new_acceleration_weight * x
            new_q, new_qd = base_q + coefficient_q * x, base_qd + coefficient_v * x
            carry = (new_q, new_qd, x, new_pseudo, qdd, kept_inverse, kept_absolute, kept_q, kept_qd, kept_valid)
            return carry, (new_q, new_qd, x, new_pseudo, iterations, evaluations, tangents, failed, increment,
                           residual_norm)

        return jax.lax.scan(one_step, carry, (times, forces, phases), length=chunk_steps)

    n, periods = dimension, periodic_steps
    vector_shape = jax.ShapeDtypeStruct((sum(math.prod(shape) for shape in layout[1]),), jnp.float64)
    state = jax.ShapeDtypeStruct((n,), jnp.float64)
    arguments = (vector_shape, jax.ShapeDtypeStruct((len(_CONSTANT_NAMES),), jnp.float64),
                 jax.ShapeDtypeStruct((3, n), jnp.float64), jax.ShapeDtypeStruct((n,), jnp.int64), state,
                 (state,) * 5 + (jax.ShapeDtypeStruct((periods, n, n), jnp.float64),) * 2
                 + (jax.ShapeDtypeStruct((periods, n), jnp.float64),) * 2
                 + (jax.ShapeDtypeStruct((periods,), jnp.bool_),),
                 jax.ShapeDtypeStruct((chunk_steps,), jnp.float64), jax.ShapeDtypeStruct((chunk_steps,), jnp.float64),
                 jax.ShapeDtypeStruct((chunk_steps,), jnp.int64))
    identity = ("generalized-alpha chunk", residual.__module__, residual.__qualname__, repr(structure),
                str(layout[0]), layout[1], bool(reverse_mode), n, periods, chunk_steps)
    return compiled_program(chunk, identity, arguments,
                            f"the time march of the {residual_name(residual, structure)} ({n} coordinates)",
                            structure, data_classes)
