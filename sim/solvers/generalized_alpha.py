"""The generalized-α method for R(t, q, q̇, q̈) = 0, with modified Newton iterations on the residual.

Scheme (Chung & Hulbert 1993, written as Arnold & Bruls 2007 do for nonlinear systems). The state after step n is
(tₙ, qₙ, q̇ₙ, q̈ₙ) plus an auxiliary acceleration-like vector aₙ; the step h advances it by

    R(tₙ₊₁, qₙ₊₁, q̇ₙ₊₁, q̈ₙ₊₁) = 0                                        (equilibrium at tₙ₊₁)
    (1 − α_m) aₙ₊₁ + α_m aₙ = (1 − α_f) q̈ₙ₊₁ + α_f q̈ₙ
    qₙ₊₁ = qₙ + h q̇ₙ + h² (½ − β) aₙ + h² β aₙ₊₁
    q̇ₙ₊₁ = q̇ₙ + h (1 − γ) aₙ + h γ aₙ₊₁

with the parameters of Chung & Hulbert (1993) for a user spectral radius at infinite frequency ρ∞ ∈ [0, 1]:

    α_m = (2ρ∞ − 1) / (ρ∞ + 1),   α_f = ρ∞ / (ρ∞ + 1),   γ = ½ − α_m + α_f,   β = ¼ (1 − α_m + α_f)².

For a linear system M q̈ + C q̇ + K q = f(t) with constant matrices, eliminating q̈ gives Chung & Hulbert's
recursion M a_{n+1−α_m} + C q̇_{n+1−α_f} + K q_{n+1−α_f} = (1 − α_f) f(tₙ₊₁) + α_f f(tₙ) (they evaluate f at
t_{n+1−α_f}; the free response is identical), with x_{n+1−α} = (1 − α) xₙ₊₁ + α xₙ and the same amplification
matrix: second-order accurate, unconditionally stable, high-frequency spectral radius ρ∞ with minimal
low-frequency dissipation. ρ∞ = 1 gives α_m = α_f = ½, β = ¼, γ = ½, aₙ = q̈ₙ: the trapezoidal rule (Newmark
1959 average acceleration), which conserves the energy of a linear undamped system exactly. ρ∞ = 0 annihilates the highest
frequencies in one step. Enforcing equilibrium at tₙ₊₁ (instead of at the α-points) keeps the recorded q̈ₙ the true
acceleration, second-order accurate, and evaluates time-periodic coefficients at the grid times.

Unknown and tangent. The Newton unknown is x = q̈ₙ₊₁. Then aₙ₊₁ = â + (1 − α_f)/(1 − α_m) x, qₙ₊₁ = q̂ + β′h² x,
q̇ₙ₊₁ = v̂ + γ′h x with β′ = β (1 − α_f)/(1 − α_m), γ′ = γ (1 − α_f)/(1 − α_m) and the known parts â, q̂, v̂, so the
consistent tangent (iteration matrix) is

    S = ∂R/∂q̈ + γ′h ∂R/∂q̇ + β′h² ∂R/∂q = M + γ′h C + β′h² K,

with K, C, M from ``system.jacobians`` or one batched finite-difference call
(:func:`sim.solvers.time_integration.evaluate_jacobians`). Iterations are modified Newton with a backtracking line
search: S is factorised once and kept across steps, and re-evaluated by the rule of
:class:`sim.solvers.time_integration.NewtonOptions`, whose tests (on the increment and on the residual, both in
displacement units) decide convergence. The predictor is the linear extrapolation x⁽⁰⁾ = 2q̈ₙ − q̈ₙ₋₁ (error
O(h²) on smooth motion against O(h) for q̈ₙ; about one Newton iteration less per step on a periodic system),
x⁽⁰⁾ = q̈₀ in the first step.

Start. q̈₀ is consistent, from R(t₀, q₀, q̇₀, q̈₀) = 0 solved with the mass matrix
(:func:`sim.solvers.time_integration.consistent_acceleration`). The auxiliary vector approximates the acceleration at a
shifted time, aₙ = q̈(tₙ + Δ h) + O(h²) with Δ = α_m − α_f (Arnold & Bruls 2007). The classical start a₀ = q̈₀ is
O(h) wrong when Δ ≠ 0 and makes the first steps' local error in q̇ O(h²) instead of O(h³) (the global order of q
and q̇ stays two: the disturbance decays like (−α_m / (1 − α_m))ⁿ). With ``arnold_bruls_start`` (default)
a₀ = 2 q̈₀ − q̈(t₀ + |Δ| h) = q̈(t₀ + Δ h) + O(h²) instead, with q̈(t₀ + |Δ| h) computed at the Taylor state
q₀ + |Δ|h q̇₀ + ½(|Δ|h)² q̈₀, q̇₀ + |Δ|h q̈₀; the model is evaluated only at t ≥ t₀.

References: J. Chung & G. M. Hulbert, "A time integration algorithm for structural dynamics with improved numerical
dissipation: the generalized-α method", J. Appl. Mech. 60 (1993) 371–375. M. Arnold & O. Brüls, "Convergence of the
generalized-α scheme for constrained mechanical systems", Multibody Syst. Dyn. 18 (2007) 185–202. N. M. Newmark,
"A method of computation for structural dynamics", J. Eng. Mech. Div. ASCE 85 (1959) 67–94. H. M. Hilber,
T. J. R. Hughes & R. L. Taylor, "Improved numerical dissipation for time integration algorithms in structural
dynamics", Earthquake Eng. Struct. Dyn. 5 (1977) 283–292 (ρ∞ = ½ gives α_m = 0, α_f = ⅓: the HHT-α method with
their α = −⅓).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
import scipy.linalg

from sim.errors import SimulationError
from sim.solvers.time_integration import (
    NewtonOptions,
    SecondOrderSystem,
    StepFailure,
    StopReason,
    WorkTally,
    call_residual,
    consistent_acceleration,
    evaluate_jacobians,
    factorize,
    mass_matrix_and_force,
)


@dataclass(frozen=True)
class GeneralizedAlpha:
    """Generalized-α solver configuration (see the module docstring for the scheme).

    spectral_radius_at_infinity: ρ∞ ∈ [0, 1]; 1 is the trapezoidal rule (no dissipation), smaller values damp
        the modes with ωh ≫ 1 (unresolved stiff blade modes) while keeping second order.
    newton: tolerances and iteration-matrix refresh rule.
    arnold_bruls_start: start the auxiliary acceleration at q̈(t₀ + (α_m − α_f) h) instead of q̈₀.
    """

    spectral_radius_at_infinity: float
    newton: NewtonOptions = field(default_factory=NewtonOptions)
    arnold_bruls_start: bool = True

    def __post_init__(self) -> None:
        rho = self.spectral_radius_at_infinity
        if not (0.0 <= rho <= 1.0):
            raise SimulationError(f"spectral_radius_at_infinity must lie in [0, 1], got {rho}")

    @property
    def alpha_m(self) -> float:
        """α_m = (2ρ∞ − 1)/(ρ∞ + 1) (Chung & Hulbert 1993)."""
        rho = self.spectral_radius_at_infinity
        return (2.0 * rho - 1.0) / (rho + 1.0)

    @property
    def alpha_f(self) -> float:
        """α_f = ρ∞/(ρ∞ + 1) (Chung & Hulbert 1993)."""
        rho = self.spectral_radius_at_infinity
        return rho / (rho + 1.0)

    @property
    def gamma(self) -> float:
        """γ = ½ − α_m + α_f (second order)."""
        return 0.5 - self.alpha_m + self.alpha_f

    @property
    def beta(self) -> float:
        """β = ¼ (1 − α_m + α_f)² (unconditional stability, maximal high-frequency dissipation)."""
        return 0.25 * (1.0 - self.alpha_m + self.alpha_f) ** 2

    @property
    def description(self) -> str:
        start = "Arnold-Bruls start" if self.arnold_bruls_start else "start a0 = qdd0"
        return (
            f"generalized-alpha (Chung & Hulbert 1993, equilibrium at t_n+1), "
            f"rho_inf={self.spectral_radius_at_infinity:g} (alpha_m={self.alpha_m:.6g}, "
            f"alpha_f={self.alpha_f:.6g}, beta={self.beta:.6g}, gamma={self.gamma:.6g}), {start}, "
            f"modified Newton (rtol={self.newton.relative_tolerance:g}, atol={self.newton.absolute_tolerance:g}, "
            f"refresh at contraction > {self.newton.refresh_contraction:g})"
        )

    def start(
        self,
        system: SecondOrderSystem,
        initial_time: float,
        initial_displacement: np.ndarray,
        initial_velocity: np.ndarray,
        step: float,
        tally: WorkTally,
    ) -> GeneralizedAlphaStepper:
        """Consistent initial acceleration, auxiliary acceleration, first iteration matrix; a ready stepper."""
        return GeneralizedAlphaStepper(self, system, initial_time, initial_displacement, initial_velocity, step, tally)


@dataclass(frozen=True)
class IterationMatrix:
    """S⁻¹ and |S| (elementwise) of the iteration matrix S = M + γ′h C + β′h² K.

    The Newton correction is δx = −S⁻¹ R, a matrix–vector product with the explicit inverse (computed once per
    refresh from the LU factors by LAPACK getri). Its rounding only changes the path of the iteration: the
    converged x is fixed by the residual tests, R(x) ≈ 0, not by the accuracy of the solve. |S| sets the residual
    weights.
    """

    inverse: np.ndarray
    absolute: np.ndarray


class GeneralizedAlphaStepper:
    """Generalized-α started on one system (a :class:`sim.solvers.time_integration.Stepper`)."""

    def __init__(
        self,
        scheme: GeneralizedAlpha,
        system: SecondOrderSystem,
        initial_time: float,
        initial_displacement: np.ndarray,
        initial_velocity: np.ndarray,
        step: float,
        tally: WorkTally,
    ) -> None:
        self._system = system
        self._tally = tally
        self._options = scheme.newton
        self._initial_time = initial_time
        self._step = step
        alpha_m, alpha_f, beta, gamma = scheme.alpha_m, scheme.alpha_f, scheme.beta, scheme.gamma
        self._alpha_m = alpha_m
        self._alpha_f = alpha_f
        self._beta = beta
        self._gamma = gamma
        self._new_acceleration_weight = (1.0 - alpha_f) / (1.0 - alpha_m)
        self._displacement_coefficient = beta * self._new_acceleration_weight * step * step
        self._velocity_coefficient = gamma * self._new_acceleration_weight * step

        acceleration = consistent_acceleration(system, initial_time, initial_displacement, initial_velocity, tally)
        shift = alpha_m - alpha_f
        if scheme.arnold_bruls_start and shift != 0.0:
            pseudo_acceleration = self._shifted_acceleration(
                initial_time, initial_displacement, initial_velocity, acceleration, abs(shift) * step
            )
        else:
            pseudo_acceleration = acceleration.copy()
        self._matrix = self._start_matrix(initial_time, initial_displacement, initial_velocity, acceleration)
        self._state = (
            0,
            initial_time,
            initial_displacement,
            initial_velocity,
            acceleration,
            pseudo_acceleration,
            acceleration,
        )

    @property
    def committed(self) -> tuple[int, float, np.ndarray, np.ndarray, np.ndarray]:
        """(step index, t, q, q̇, q̈) of the last completed step."""
        return self._state[:5]

    def _shifted_acceleration(
        self,
        time: float,
        displacement: np.ndarray,
        velocity: np.ndarray,
        acceleration: np.ndarray,
        lead: float,
    ) -> np.ndarray:
        """2 q̈₀ − q̈(t₀ + lead), q̈ at the second-order Taylor state (Arnold & Bruls 2007 starting value)."""
        ahead_displacement = displacement + lead * velocity + 0.5 * lead * lead * acceleration
        ahead_velocity = velocity + lead * acceleration
        scale = float(np.max(np.abs(acceleration), initial=0.0))
        mass, force = mass_matrix_and_force(
            self._system, time + lead, ahead_displacement, ahead_velocity, scale, self._tally
        )
        try:
            factors = factorize(mass, "mass matrix ∂R/∂q̈")
        except StepFailure as failure:
            raise SimulationError(
                f"cannot start generalized-alpha at t={time + lead:.6g} s: {failure.message}"
            ) from None
        self._tally.linear_solves += 1
        return 2.0 * acceleration + factors.solve(force)

    def _start_matrix(self, time: float, displacement: np.ndarray, velocity: np.ndarray,
                      acceleration: np.ndarray) -> IterationMatrix | None:
        """The iteration matrix the first step starts from: S at the initial state."""
        try:
            return self._iteration_matrix(time, displacement, velocity, acceleration)
        except StepFailure as failure:
            raise SimulationError(f"cannot start generalized-alpha: {failure.message}") from None

    def _iteration_matrix(
        self, time: float, displacement: np.ndarray, velocity: np.ndarray, acceleration: np.ndarray
    ) -> IterationMatrix:
        """S = M + γ′h C + β′h² K at the given state, factorised and inverted."""
        jacobians = evaluate_jacobians(self._system, time, displacement, velocity, acceleration, self._tally)
        matrix = (
            jacobians.mass
            + self._velocity_coefficient * jacobians.damping
            + self._displacement_coefficient * jacobians.stiffness
        )
        self._tally.iteration_matrix_factorizations += 1
        try:
            factors = factorize(matrix, "iteration matrix M + γ'h C + β'h² K")
        except StepFailure as failure:
            raise StepFailure(
                failure.reason,
                f"at t={time:.9g} s {failure.message}: check the model's Jacobians there (a coordinate without "
                "inertia, damping or stiffness, or NaN)",
            ) from None
        inverse, _ = scipy.linalg.lapack.dgetri(factors.lu, factors.pivots)
        return IterationMatrix(inverse=inverse, absolute=np.abs(matrix))

    def advance(self) -> None:
        """One generalized-α step: modified Newton on R(tₙ₊₁, q̂ + β′h² x, v̂ + γ′h x, x) = 0 for x = q̈ₙ₊₁."""
        index, time, displacement, velocity, acceleration, pseudo_acceleration, previous_acceleration = self._state
        step = self._step
        alpha_m, alpha_f, beta, gamma = self._alpha_m, self._alpha_f, self._beta, self._gamma
        new_time = self._initial_time + (index + 1) * step
        known_pseudo = (alpha_f * acceleration - alpha_m * pseudo_acceleration) / (1.0 - alpha_m)
        base_displacement = (
            displacement
            + step * velocity
            + (step * step) * ((0.5 - beta) * pseudo_acceleration + beta * known_pseudo)
        )
        base_velocity = velocity + step * ((1.0 - gamma) * pseudo_acceleration + gamma * known_pseudo)
        predictor = 2.0 * acceleration - previous_acceleration
        new_acceleration = self._solve(new_time, index + 1, base_displacement, base_velocity, predictor)
        new_pseudo = known_pseudo + self._new_acceleration_weight * new_acceleration
        self._state = (
            index + 1,
            new_time,
            base_displacement + self._displacement_coefficient * new_acceleration,
            base_velocity + self._velocity_coefficient * new_acceleration,
            new_acceleration,
            new_pseudo,
            acceleration,
        )

    def _evaluate(
        self, time: float, base_displacement: np.ndarray, base_velocity: np.ndarray, unknown: np.ndarray
    ) -> np.ndarray:
        """R(tₙ₊₁, q̂ + β′h² x, v̂ + γ′h x, x)."""
        return call_residual(
            self._system,
            time,
            base_displacement + self._displacement_coefficient * unknown,
            base_velocity + self._velocity_coefficient * unknown,
            unknown,
            self._tally,
        )

    def _correction(self, residual: np.ndarray, displacement: np.ndarray, velocity: np.ndarray):
        """δx = −S⁻¹ R, its weighted increment norm, and the residual weights r = |S| w_q / c_q."""
        options = self._options
        self._tally.linear_solves += 1
        correction = -(self._matrix.inverse @ residual)
        weight_q = options.absolute_tolerance + options.relative_tolerance * np.abs(displacement)
        weight_v = options.absolute_tolerance / self._step + options.relative_tolerance * np.abs(velocity)
        increment_norm = max(
            (np.abs(self._displacement_coefficient * correction) / weight_q).max(),
            (np.abs(self._velocity_coefficient * correction) / weight_v).max(),
        )
        residual_weight = (self._matrix.absolute @ weight_q) / self._displacement_coefficient
        return correction, float(increment_norm), residual_weight

    def _solve(
        self,
        time: float,
        step_index: int,
        base_displacement: np.ndarray,
        base_velocity: np.ndarray,
        predictor: np.ndarray,
    ) -> np.ndarray:
        """Modified Newton iteration with backtracking for x = q̈ₙ₊₁ (tests and rules of NewtonOptions)."""
        options = self._options
        tally = self._tally
        coefficient_q = self._displacement_coefficient
        coefficient_v = self._velocity_coefficient
        unknown = predictor
        residual = self._evaluate(time, base_displacement, base_velocity, unknown)
        fresh = False
        iterations_left = options.max_iterations
        previous_increment = math.nan
        damped = False
        while True:
            displacement = base_displacement + coefficient_q * unknown
            velocity = base_velocity + coefficient_v * unknown
            tally.newton_iterations += 1
            iterations_left -= 1
            correction, increment_norm, residual_weight = self._correction(residual, displacement, velocity)
            residual_norm = float((np.abs(residual) / residual_weight).max())
            contraction = increment_norm / previous_increment
            if not (math.isfinite(increment_norm) and math.isfinite(residual_norm)):
                raise StepFailure(
                    StopReason.NEWTON_FAILURE,
                    self._failure_message(time, step_index, "the Newton correction is inf/NaN", increment_norm,
                                          residual_norm),
                )
            if increment_norm <= 1.0 and residual_norm <= 1.0:
                return unknown + correction
            if iterations_left == 0 and fresh:
                raise StepFailure(
                    StopReason.NEWTON_FAILURE,
                    self._failure_message(
                        time, step_index, f"no convergence within {options.max_iterations} iterations",
                        increment_norm, residual_norm,
                    ),
                )
            if iterations_left == 0 or contraction > options.refresh_contraction or damped:
                self._matrix = self._iteration_matrix(time, displacement, velocity, unknown)
                fresh = True
                iterations_left = options.max_iterations if iterations_left == 0 else iterations_left
                correction, increment_norm, residual_weight = self._correction(residual, displacement, velocity)
            merit = _root_mean_square(residual / residual_weight)
            step_length = 1.0
            while True:
                trial = unknown + step_length * correction
                trial_residual = self._evaluate(time, base_displacement, base_velocity, trial)
                if _root_mean_square(trial_residual / residual_weight) < merit:
                    break
                if not fresh:
                    self._matrix = self._iteration_matrix(time, displacement, velocity, unknown)
                    fresh = True
                    correction, increment_norm, residual_weight = self._correction(residual, displacement, velocity)
                    merit = _root_mean_square(residual / residual_weight)
                    continue
                step_length *= 0.5
                tally.line_search_reductions += 1
                if step_length < options.smallest_step_length:
                    raise StepFailure(
                        StopReason.NEWTON_FAILURE,
                        self._failure_message(
                            time, step_index,
                            f"no decrease of the residual along the Newton direction down to step length "
                            f"{options.smallest_step_length:g} (with tolerances below the residual's rounding noise "
                            "this also happens: raise relative_tolerance)",
                            increment_norm, residual_norm,
                        ),
                    )
            damped = step_length < 1.0
            previous_increment = math.nan if damped else increment_norm
            unknown, residual = trial, trial_residual

    def _failure_message(
        self, time: float, step_index: int, what: str, increment_norm: float, residual_norm: float
    ) -> str:
        return (
            f"Newton did not converge at t={time:.9g} s (step {step_index}) with an iteration matrix evaluated in "
            f"this step: {what}; scaled increment {increment_norm:.3g}, scaled residual {residual_norm:.3g} "
            "(converged means both ≤ 1). Reduce the step (more steps per revolution), raise "
            "NewtonOptions.max_iterations for a strongly nonlinear start, check the residual for discontinuities or "
            "NaN, or stop the run earlier with a stop condition (e.g. an amplitude limit) if the motion left the "
            "model's range."
        )


def _root_mean_square(values: np.ndarray) -> float:
    """√(mean(v²)), inf/NaN mapped to inf (so a non-finite trial never counts as a decrease)."""
    value = float(np.sqrt(np.mean(values * values)))
    return value if math.isfinite(value) else math.inf
