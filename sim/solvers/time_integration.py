"""Time marching of second-order residual systems: the contract, the result, and the shared machinery.

A mechanical system is given by one residual of its equations of motion,

    R(t, q, q̇, q̈) = 0,        R: ℝ × ℝⁿ × ℝⁿ × ℝⁿ → ℝⁿ,

and nothing else (the model is separate from the solver, as in scipy.integrate and diffrax). For a mechanical
system the residual is linear in the acceleration,

    R(t, q, q̇, q̈) = M(t, q) q̈ + F(t, q, q̇),

and the solvers exploit that in three places, each stated where it is used:

* the consistent initial acceleration is one linear solve, q̈₀ = −M(t₀, q₀)⁻¹ F(t₀, q₀, q̇₀)
  (:func:`consistent_acceleration`);
* the mass matrix is a finite difference in the acceleration with a large perturbation, exact up to rounding
  because R is linear in q̈ (:func:`mass_matrix_and_force`, :func:`finite_difference_jacobians`);
* the explicit Runge–Kutta solver marches the first-order form ẏ = (q̇, −M⁻¹F) (``sim.solvers.explicit_runge_kutta``).

Every solver is called through :func:`march` and returns a :class:`TimeHistory` with the same fields and the same
:class:`WorkCounters`; a solver is a frozen configuration object (``sim.solvers.generalized_alpha.GeneralizedAlpha``,
``sim.solvers.explicit_runge_kutta.ClassicalRungeKutta4``) that satisfies :class:`TimeIntegrator`.

Residual evaluations are batched: all the perturbed states of one finite-difference Jacobian go to the residual in
one call (shape ``(batch, n)``), because the physical residual is vectorised numpy whose per-call overhead dominates.
"""

from __future__ import annotations

import enum
import math
from collections.abc import Callable
from dataclasses import dataclass
from typing import Protocol, runtime_checkable

import numpy as np
import scipy.linalg

from sim.errors import SimulationError, interruption_name
from sim.system.finite_differences import acceleration_perturbation, difference_jacobians



@runtime_checkable
class SecondOrderSystem(Protocol):
    """The contract every marched model satisfies: ``R(t, q, q̇, q̈) = 0`` with n generalised coordinates.

    ``residual`` is batched: ``displacement``, ``velocity`` and ``acceleration`` have shape ``(n,)`` or
    ``(batch, n)``; ``time`` is a scalar or has shape ``(batch,)``; the result has the leading shape of the states,
    ``(n,)`` or ``(batch, n)``. The solvers call it with a scalar time and states of shape ``(n,)`` (one state) or
    ``(batch, n)`` (all perturbed states of a finite-difference Jacobian). It must not modify its arguments.
    Units are SI: q in m or rad, q̇ in m/s or rad/s, q̈ in m/s² or rad/s², R in N or N·m (or any consistent
    scaling of the rows).

    A system may in addition provide::

        def jacobians(self, time, displacement, velocity, acceleration) -> tuple[K, C, M]

    with K = ∂R/∂q, C = ∂R/∂q̇, M = ∂R/∂q̈, each of shape ``(n, n)`` at one state; the solvers then use it instead
    of finite differences (see :func:`evaluate_jacobians`).
    """

    dimension: int

    def residual(self, time, displacement, velocity, acceleration) -> np.ndarray:
        """The residual R(t, q, q̇, q̈), shape ``(n,)`` or ``(batch, n)``."""
        ...


class StopReason(enum.Enum):
    """Why a march ended."""

    COMPLETED = "completed"
    """All requested steps were taken."""
    STOP_CONDITION = "stop_condition"
    """The user's stop condition returned a message after a step."""
    INTERRUPTED = "interrupted"
    """KeyboardInterrupt during marching; the history ends at the last completed step."""
    NEWTON_FAILURE = "newton_failure"
    """The implicit step's Newton iteration did not converge, even with a fresh iteration matrix."""
    NON_FINITE_STATE = "non_finite_state"
    """The state or the residual became infinite or NaN (an explicit solver beyond its stability limit)."""
    SINGULAR_MATRIX = "singular_matrix"
    """The mass matrix (explicit solver) or the iteration matrix (implicit solver) became singular."""


@dataclass(frozen=True)
class WorkCounters:
    """The work a march did. A residual *call* may carry many states; a residual *evaluation* is one state.

    Steps are fixed (no step-size control), so no step is ever rejected: a step that cannot be completed ends the
    march (:attr:`TimeHistory.stop_reason`). ``line_search_reductions`` counts the halvings of Newton corrections
    by the backtracking line search of the implicit solver.
    """

    steps: int
    residual_calls: int
    residual_evaluations: int
    jacobian_evaluations: int
    mass_matrix_evaluations: int
    newton_iterations: int
    iteration_matrix_factorizations: int
    linear_solves: int
    line_search_reductions: int
    compile_seconds: float = 0.0
    """Wall time [s] the march spent compiling its program, or loading it from the disk cache (a compiled march, the
    first time in a process for its structure; 0 for a program already in the process or a Python stepper), and in a
    simulation (``sim.workflows.simulation``) the residual's compiling during the march: apart from the marching, so
    that a short first run is not taken for a slow integrator."""

    @property
    def residual_calls_per_step(self) -> float:
        """Residual calls (batched or not) per completed step, including the Jacobians' calls."""
        return self.residual_calls / self.steps if self.steps else math.nan

    @property
    def residual_evaluations_per_step(self) -> float:
        """Residual evaluations (states) per completed step, including those of finite-difference Jacobians."""
        return self.residual_evaluations / self.steps if self.steps else math.nan

    @property
    def newton_iterations_per_step(self) -> float:
        """Newton iterations per completed step (0 for an explicit solver)."""
        return self.newton_iterations / self.steps if self.steps else math.nan


class WorkTally:
    """The mutable counter one march owns and passes to its helpers; :meth:`freeze` gives :class:`WorkCounters`."""

    __slots__ = (
        "steps",
        "residual_calls",
        "residual_evaluations",
        "jacobian_evaluations",
        "mass_matrix_evaluations",
        "newton_iterations",
        "iteration_matrix_factorizations",
        "linear_solves",
        "line_search_reductions",
        "compile_seconds",
    )

    def __init__(self) -> None:
        for name in self.__slots__:
            setattr(self, name, 0)
        self.compile_seconds = 0.0

    def freeze(self) -> WorkCounters:
        """The counts so far, as an immutable record."""
        return WorkCounters(**{name: getattr(self, name) for name in self.__slots__})


@dataclass(frozen=True)
class MechanicalState:
    """One state of the system: time t [s], q, q̇ and the acceleration q̈ that satisfies R(t, q, q̇, q̈) = 0."""

    time: float
    displacement: np.ndarray
    velocity: np.ndarray
    acceleration: np.ndarray


@dataclass(frozen=True)
class TimeHistory:
    """The result of :func:`march`.

    Samples are taken at the initial state and after every ``record_every``-th step, so ``time[k] = t₀ + k ·
    record_every · step`` (uniform, as identification needs). ``final_state`` is the last completed step even when
    it is not on the sampling grid; marching can continue from it. Arrays are read-only.
    """

    time: np.ndarray
    """Sample times [s], shape (k,)."""
    displacement: np.ndarray
    """q at the sample times, shape (k, n)."""
    velocity: np.ndarray
    """q̇ at the sample times, shape (k, n)."""
    acceleration: np.ndarray
    """q̈ at the sample times, shape (k, n), satisfying the residual at (t, q, q̇)."""
    stop_reason: StopReason
    stop_message: str
    counters: WorkCounters
    solver: str
    """Description of the solver and its parameters."""
    step: float
    """Time step [s]."""
    record_every: int
    final_state: MechanicalState


@dataclass(frozen=True)
class NewtonOptions:
    """Convergence tests, iteration-matrix refresh rule and line search of a modified Newton iteration.

    The unknown of an implicit step is the acceleration q̈ₙ₊₁; displacement and velocity follow from it linearly,
    δq = c_q δq̈ and δq̇ = c_v δq̈ (c_q, c_v given by the scheme). Tolerances are stated in displacement units
    because the displacement is what a user reads:

    * weights  w_q,i = absolute_tolerance + relative_tolerance · |q_i|   [m or rad],
               w_v,i = absolute_tolerance / h + relative_tolerance · |q̇_i|   [m/s or rad/s]
      (a velocity error of absolute_tolerance / h moves q by absolute_tolerance in one step);
    * increment norm  ‖δ‖ = max( max_i |c_q δq̈_i| / w_q,i ,  max_i |c_v δq̈_i| / w_v,i );
    * residual norm   ‖R‖ = max_i |R_i| / r_i  with  r = |S| w_q / c_q, the residual that the iteration matrix S
      maps to a displacement correction of the size of the weights (|S| elementwise), so that both tests are on
      the same footing and neither depends on the units of the rows of R.

    Convergence: at an evaluated iterate x_k with the correction δ_k = −S⁻¹R(x_k), the step is converged when
    ‖δ_k‖ ≤ 1 and ‖R(x_k)‖ ≤ 1; δ_k is then applied (so the returned iterate is better than the verified one).
    Both tests are checked on an evaluated residual, not estimated from a contraction rate: rate estimates
    (θ/(1 − θ)‖δ_k‖, Hairer & Wanner, Solving ODEs II, §IV.8) from the first correction after the predictor were
    found optimistic by a factor 30 with a reused matrix, and would cost one iteration less only by trusting them.
    Newton errors accumulate over the steps like any local error: keep relative_tolerance well below the local
    truncation error (in a 4000-step nonlinear test, the elastic pendulum, the default 10⁻⁸ changed the
    trajectory by 10⁻⁴ of its discretisation error, 10⁻⁶ by 5 %).

    Refresh rule (modified Newton): S is kept across steps. With the contraction θ = ‖δ_k‖ / ‖δ_{k−1}‖ of two
    successive full corrections, S is re-evaluated at the current iterate when θ > ``refresh_contraction``, when
    the previous correction had to be shortened by the line search, when ``max_iterations`` iterations pass
    without convergence with an S from an earlier step, or when the line search finds no decrease with an S from
    an earlier step. Failure (a Newton failure of the step): ``max_iterations`` more iterations after an S was
    evaluated in this step, or no decrease of the residual along a correction computed with such an S down to the
    step length ``smallest_step_length``, or a non-finite correction.

    Line search (backtracking): a correction is accepted when the weighted root-mean-square residual
    ‖R/r‖_rms decreases; otherwise its length is halved (a globalisation of Newton's method for strongly
    nonlinear steps, e.g. hardening springs at large steps). A non-finite trial residual counts as no decrease.
    """

    relative_tolerance: float = 1e-8
    absolute_tolerance: float = 1e-12
    max_iterations: int = 25
    refresh_contraction: float = 0.1
    smallest_step_length: float = 2.0**-10

    def __post_init__(self) -> None:
        if not (0.0 < self.relative_tolerance < 1.0):
            raise SimulationError(
                f"NewtonOptions.relative_tolerance must lie in (0, 1), got {self.relative_tolerance}"
            )
        if not (self.absolute_tolerance > 0.0 and math.isfinite(self.absolute_tolerance)):
            raise SimulationError(
                f"NewtonOptions.absolute_tolerance must be positive [m or rad], got {self.absolute_tolerance}"
            )
        if self.max_iterations < 1:
            raise SimulationError(f"NewtonOptions.max_iterations must be at least 1, got {self.max_iterations}")
        if not (0.0 < self.refresh_contraction < 1.0):
            raise SimulationError(
                f"NewtonOptions.refresh_contraction must lie in (0, 1), got {self.refresh_contraction}"
            )
        if not (0.0 < self.smallest_step_length < 1.0):
            raise SimulationError(
                f"NewtonOptions.smallest_step_length must lie in (0, 1), got {self.smallest_step_length}"
            )


class StepFailure(Exception):
    """Raised by a :class:`Stepper` when a step cannot be completed; :func:`march` turns it into a stop reason."""

    def __init__(self, reason: StopReason, message: str) -> None:
        super().__init__(message)
        self.reason = reason
        self.message = message


class Stepper(Protocol):
    """A solver started on one system: it advances a committed state by one fixed step.

    ``committed`` is the tuple ``(step_index, time, displacement, velocity, acceleration)`` of the last completed
    step, replaced in one assignment at the end of a successful :meth:`advance` (so an interrupt never exposes a
    half-updated state). Its arrays are never modified afterwards.
    """

    committed: tuple[int, float, np.ndarray, np.ndarray, np.ndarray]

    def advance(self) -> None:
        """Take one step from ``committed``; raise :class:`StepFailure` if it cannot be taken."""
        ...


class TimeIntegrator(Protocol):
    """A solver configuration: a description and a way to start a :class:`Stepper` on a system."""

    @property
    def description(self) -> str:
        """Name of the scheme and its parameters."""
        ...

    def start(
        self,
        system: SecondOrderSystem,
        initial_time: float,
        initial_displacement: np.ndarray,
        initial_velocity: np.ndarray,
        step: float,
        tally: WorkTally,
    ) -> Stepper:
        """Compute the consistent initial acceleration (and whatever the scheme needs) and return a stepper."""
        ...


# ---------------------------------------------------------------------------------------------------------------
# Residual, Jacobians, mass matrix


def call_residual(
    system: SecondOrderSystem,
    time: float,
    displacement: np.ndarray,
    velocity: np.ndarray,
    acceleration: np.ndarray,
    tally: WorkTally,
) -> np.ndarray:
    """One residual call, counted (one call; as many evaluations as states in the batch)."""
    tally.residual_calls += 1
    tally.residual_evaluations += 1 if displacement.ndim == 1 else displacement.shape[0]
    return np.asarray(system.residual(time, displacement, velocity, acceleration), dtype=float)


def stacked(vector: np.ndarray, count: int) -> np.ndarray:
    """``count`` copies of ``vector`` as the rows of a new (count, n) array."""
    rows = np.empty((count, vector.shape[0]))
    rows[...] = vector
    return rows


@dataclass(frozen=True)
class Jacobians:
    """The partial derivatives of R at one state: K = ∂R/∂q, C = ∂R/∂q̇, M = ∂R/∂q̈, each (n, n)."""

    stiffness: np.ndarray
    damping: np.ndarray
    mass: np.ndarray


def finite_difference_jacobians(
    system: SecondOrderSystem,
    time: float,
    displacement: np.ndarray,
    velocity: np.ndarray,
    acceleration: np.ndarray,
    tally: WorkTally,
) -> Jacobians:
    """K, C, M of R at one state by the package's one finite-difference rule (``sim.system.finite_differences``: central
    differences with h_j = 1e-6 max(|x_j|, 1) for K and C, relative error ~ 2e-10, which keeps the modified Newton
    iteration on a linear system at two iterations per step even when the first increment is 10^8 times the
    tolerance; M one-sided, exact up to rounding because R is linear in qddot), in ONE batched residual call of
    5n + 1 states."""

    def residual(t, q, v, a):
        return call_residual(system, t, q, v, a, tally)

    stiffness, damping, mass, _ = difference_jacobians(residual, np.array([float(time)]), displacement, velocity,
                                                       acceleration)
    tally.jacobian_evaluations += 1
    return Jacobians(stiffness=stiffness[0], damping=damping[0], mass=mass[0])


def evaluate_jacobians(
    system: SecondOrderSystem,
    time: float,
    displacement: np.ndarray,
    velocity: np.ndarray,
    acceleration: np.ndarray,
    tally: WorkTally,
) -> Jacobians:
    """K, C, M from ``system.jacobians`` when the system provides it, else :func:`finite_difference_jacobians`."""
    provided = getattr(system, "jacobians", None)
    if provided is None:
        return finite_difference_jacobians(system, time, displacement, velocity, acceleration, tally)
    tally.jacobian_evaluations += 1
    stiffness, damping, mass = provided(time, displacement, velocity, acceleration)
    return Jacobians(
        stiffness=np.asarray(stiffness, dtype=float),
        damping=np.asarray(damping, dtype=float),
        mass=np.asarray(mass, dtype=float),
    )


def mass_matrix_and_force(
    system: SecondOrderSystem,
    time: float,
    displacement: np.ndarray,
    velocity: np.ndarray,
    acceleration_scale: float,
    tally: WorkTally,
) -> tuple[np.ndarray, np.ndarray]:
    """M(t, q) and F(t, q, q̇) = R(t, q, q̇, 0), using the linearity of R in q̈.

    With ``system.jacobians``: F from one single-state residual call and M from the Jacobians. Otherwise ONE batched
    call of n + 1 states (q̈ = 0 and q̈ = Δa e_j) gives F = R(…, 0) and M e_j = (R(…, Δa e_j) − F) / Δa, exact up to
    rounding; Δa is the power of two from :func:`acceleration_perturbation` with the expected |q̈| as scale.
    """
    n = displacement.shape[0]
    tally.mass_matrix_evaluations += 1
    provided = getattr(system, "jacobians", None)
    if provided is not None:
        zero = np.zeros(n)
        force = call_residual(system, time, displacement, velocity, zero, tally)
        _, _, mass = provided(time, displacement, velocity, zero)
        return np.asarray(mass, dtype=float), force
    step_a = acceleration_perturbation(acceleration_scale)
    q = stacked(displacement, n + 1)
    v = stacked(velocity, n + 1)
    a = np.zeros((n + 1, n))
    a[1 + np.arange(n), np.arange(n)] = step_a
    values = call_residual(system, time, q, v, a, tally)
    force = values[0]
    return ((values[1:] - force) / step_a).T, force


@dataclass(frozen=True)
class FactorizedMatrix:
    """An LU factorisation (scipy.linalg.lu_factor) of a square matrix; solves are backward stable."""

    lu: np.ndarray
    pivots: np.ndarray

    def solve(self, right_hand_side: np.ndarray) -> np.ndarray:
        """x with A x = b."""
        return scipy.linalg.lu_solve((self.lu, self.pivots), right_hand_side, check_finite=False)


def factorize(matrix: np.ndarray, what: str) -> FactorizedMatrix:
    """LU-factorise ``matrix``; raise :class:`StepFailure` (SINGULAR_MATRIX) when it is singular or not finite.

    Singular means a pivot of U below n · ε · max|U_ii| (or the matrix holds inf/NaN).
    """
    if not np.all(np.isfinite(matrix)):
        raise StepFailure(StopReason.SINGULAR_MATRIX, f"the {what} is not finite")
    lu, pivots = scipy.linalg.lu_factor(matrix, check_finite=False)
    pivot_magnitudes = np.abs(np.diag(lu))
    threshold = matrix.shape[0] * np.finfo(float).eps * max(float(pivot_magnitudes.max()), np.finfo(float).tiny)
    if pivot_magnitudes.min() <= threshold:
        raise StepFailure(
            StopReason.SINGULAR_MATRIX,
            f"the {what} is singular (smallest LU pivot {pivot_magnitudes.min():.3e}, "
            f"largest {pivot_magnitudes.max():.3e})",
        )
    return FactorizedMatrix(lu=lu, pivots=pivots)


def consistent_acceleration(
    system: SecondOrderSystem,
    time: float,
    displacement: np.ndarray,
    velocity: np.ndarray,
    tally: WorkTally,
    acceleration_scale: float = 1.0,
) -> np.ndarray:
    """q̈ with R(t, q, q̇, q̈) = 0, exploiting linearity in q̈: q̈ = −M(t, q)⁻¹ F(t, q, q̇).

    M and F come from :func:`mass_matrix_and_force` with the perturbation for ``acceleration_scale``; if the
    solved |q̈| exceeds it, M is evaluated once more with a perturbation above |q̈| (the rounding error ε|F|/Δa
    would otherwise reach ε |q̈| / Δa relative, 10⁻¹¹ for a stiff mode with |q̈| ~ 10⁵). Linearity is verified
    with one more residual evaluation at the large test acceleration a* = −¾ Δa (1, …, 1) (a point other than
    the difference points): row by row |R(t, q, q̇, a*) − F − M a*| must stay below 10⁻⁸ (|M| |a*| + |F|). The test is made at a large acceleration, not at the solution q̈, because at an
    equilibrium (a trim state) the residual there is pure rounding noise of the force terms. A residual that is not
    linear in q̈, a non-finite residual or a singular mass matrix raises :class:`~sim.errors.SimulationError`.
    """
    mass, force = mass_matrix_and_force(system, time, displacement, velocity, acceleration_scale, tally)
    if not np.all(np.isfinite(force)):
        raise SimulationError(
            f"the residual R(t, q, q̇, 0) at the initial state (t={time:.6g} s) is not finite: check the model "
            "and the initial displacement and velocity"
        )
    try:
        factors = factorize(mass, "mass matrix ∂R/∂q̈")
    except StepFailure as failure:
        raise SimulationError(
            f"cannot compute the acceleration at t={time:.6g} s: {failure.message}; every generalised coordinate "
            "needs inertia (condense massless coordinates out of the model)"
        ) from None
    acceleration = -factors.solve(force)
    tally.linear_solves += 1
    acceleration_magnitude = float(np.max(np.abs(acceleration), initial=0.0))
    if acceleration_perturbation(acceleration_magnitude) > acceleration_perturbation(acceleration_scale):
        mass, force = mass_matrix_and_force(system, time, displacement, velocity, acceleration_magnitude, tally)
        acceleration = -factorize(mass, "mass matrix ∂R/∂q̈").solve(force)
        tally.linear_solves += 1
    test_acceleration = np.full(
        displacement.shape[0], -0.75 * acceleration_perturbation(float(np.max(np.abs(acceleration), initial=0.0)))
    )
    test_residual = call_residual(system, time, displacement, velocity, test_acceleration, tally)
    deviation = np.abs(test_residual - force - mass @ test_acceleration)
    scale = np.abs(mass) @ np.abs(test_acceleration) + np.abs(force)
    if not np.all(deviation <= 1e-8 * scale):
        worst = float(np.max(deviation / np.maximum(scale, np.finfo(float).tiny)))
        raise SimulationError(
            f"the residual at t={time:.6g} s is not linear in the acceleration (relative deviation {worst:.3e} "
            "from M q̈ + F at a test acceleration): write it as R = M(t, q) q̈ + F(t, q, q̇)"
        )
    return acceleration


# ---------------------------------------------------------------------------------------------------------------
# The marching loop shared by all solvers


def _read_only(array: np.ndarray) -> np.ndarray:
    array.setflags(write=False)
    return array


def march(
    system: SecondOrderSystem,
    *,
    initial_time: float,
    initial_displacement: np.ndarray,
    initial_velocity: np.ndarray,
    step: float,
    step_count: int,
    solver: TimeIntegrator,
    stop_condition: Callable[[float, np.ndarray, np.ndarray], str | None] | None = None,
    progress: Callable[[int, int], None] | None = None,
    record_every: int = 1,
    sample_observer: Callable[[float, np.ndarray, np.ndarray, np.ndarray], None] | None = None,
) -> TimeHistory:
    """March ``system`` from (t₀, q₀, q̇₀) by ``step_count`` fixed steps of ``step`` seconds with ``solver``.

    Parameters
    ----------
    system: the residual R(t, q, q̇, q̈) (:class:`SecondOrderSystem`).
    initial_time: t₀ [s]. initial_displacement, initial_velocity: q₀, q̇₀, shape (n,), SI units.
    step: h [s] > 0; a rotor model typically uses h = 2π / (Ω · steps per revolution).
    step_count: number of steps ≥ 1.
    solver: a :class:`TimeIntegrator` (``GeneralizedAlpha(...)``, ``ClassicalRungeKutta4(...)``).
    stop_condition: called after each step as ``stop_condition(t, q, q̇)``; a returned string stops the march
        cleanly with :attr:`StopReason.STOP_CONDITION` and that string as message (e.g. "amplitude limit: wing tip
        0.5 m > 0.3 m"). It must not modify its arguments.
    progress: called as ``progress(step_index, step_count)`` after every ⌈step_count / 100⌉-th step and after the
        last one.
    record_every: sample every this many steps (the initial state is always sample 0).
    sample_observer: called as ``sample_observer(t, q, q̇, q̈)`` with every recorded sample as soon as it is
        recorded (streaming writers); it must not modify its arguments.

    A KeyboardInterrupt during marching returns the history up to the last completed step with
    :attr:`StopReason.INTERRUPTED`. A step failure (Newton, non-finite state, singular matrix) returns the history so
    far with the failure's reason and message, unless no step was completed: then
    :class:`~sim.errors.SimulationError` is raised. Invalid arguments and an impossible start raise it too.
    """
    n = int(system.dimension)
    displacement0 = np.array(initial_displacement, dtype=float)
    velocity0 = np.array(initial_velocity, dtype=float)
    if displacement0.shape != (n,) or velocity0.shape != (n,):
        raise SimulationError(
            f"initial displacement and velocity must have shape ({n},) (system.dimension), got "
            f"{displacement0.shape} and {velocity0.shape}"
        )
    if not (np.all(np.isfinite(displacement0)) and np.all(np.isfinite(velocity0))):
        raise SimulationError("initial displacement or velocity holds inf or NaN")
    step = float(step)
    if not (step > 0.0 and math.isfinite(step)):
        raise SimulationError(f"the step must be a positive number of seconds, got {step}")
    if int(step_count) != step_count or step_count < 1:
        raise SimulationError(f"step_count must be a positive integer, got {step_count}")
    if int(record_every) != record_every or record_every < 1:
        raise SimulationError(f"record_every must be a positive integer, got {record_every}")
    step_count = int(step_count)
    record_every = int(record_every)
    initial_time = float(initial_time)

    tally = WorkTally()
    stepper = solver.start(system, initial_time, displacement0, velocity0, step, tally)

    sample_capacity = step_count // record_every + 1
    times = np.empty(sample_capacity)
    displacements = np.empty((sample_capacity, n))
    velocities = np.empty((sample_capacity, n))
    accelerations = np.empty((sample_capacity, n))
    _, time, displacement, velocity, acceleration = stepper.committed
    times[0] = time
    displacements[0] = displacement
    velocities[0] = velocity
    accelerations[0] = acceleration
    samples_written = 1
    if sample_observer is not None:
        sample_observer(time, displacement, velocity, acceleration)
    progress_interval = max(1, math.ceil(step_count / 100))
    stop_reason = StopReason.COMPLETED
    stop_message = f"completed {step_count} steps"
    try:
        for step_index in range(1, step_count + 1):
            stepper.advance()
            _, time, displacement, velocity, acceleration = stepper.committed
            if step_index % record_every == 0:
                sample = step_index // record_every
                times[sample] = time
                displacements[sample] = displacement
                velocities[sample] = velocity
                accelerations[sample] = acceleration
                samples_written = sample + 1
                if sample_observer is not None:
                    sample_observer(time, displacement, velocity, acceleration)
            if stop_condition is not None:
                message = stop_condition(time, displacement, velocity)
                if message is not None:
                    stop_reason = StopReason.STOP_CONDITION
                    stop_message = str(message)
                    break
            if progress is not None and (step_index % progress_interval == 0 or step_index == step_count):
                progress(step_index, step_count)
    except KeyboardInterrupt as interruption:
        stop_reason = StopReason.INTERRUPTED
        stop_message = (f"interrupted by {interruption_name(interruption)} after {stepper.committed[0]} of "
                        f"{step_count} steps")
    except StepFailure as failure:
        if stepper.committed[0] == 0:
            raise SimulationError(f"the first step failed: {failure.message}") from None
        stop_reason = failure.reason
        stop_message = failure.message

    steps_completed, time, displacement, velocity, acceleration = stepper.committed
    tally.steps = steps_completed
    if samples_written < sample_capacity:
        times = times[:samples_written].copy()
        displacements = displacements[:samples_written].copy()
        velocities = velocities[:samples_written].copy()
        accelerations = accelerations[:samples_written].copy()
    return TimeHistory(
        time=_read_only(times),
        displacement=_read_only(displacements),
        velocity=_read_only(velocities),
        acceleration=_read_only(accelerations),
        stop_reason=stop_reason,
        stop_message=stop_message,
        counters=tally.freeze(),
        solver=solver.description,
        step=step,
        record_every=record_every,
        final_state=MechanicalState(
            time=time,
            displacement=_read_only(displacement.copy()),
            velocity=_read_only(velocity.copy()),
            acceleration=_read_only(acceleration.copy()),
        ),
    )
