"""The classical fourth-order Runge–Kutta method (fixed step) on the first-order form of R(t, q, q̇, q̈) = 0.

Because the residual of a mechanical system is linear in the acceleration, R = M(t, q) q̈ + F(t, q, q̇), the
acceleration is explicit, q̈ = f(t, q, q̇) = −M(t, q)⁻¹ F(t, q, q̇), and y = (q, q̇) obeys ẏ = (q̇, f(t, q, q̇)).
Each evaluation of f takes M and F from ONE batched residual call of n + 1 states (q̈ = 0 and q̈ = Δa e_j; exact up
to rounding, :func:`sim.solvers.time_integration.mass_matrix_and_force`), or from ``system.jacobians`` plus one residual
call, or, with ``mass_matrix_is_constant``, from a single-state call F = R(t, q, q̇, 0) and the mass matrix
factorised once at t₀. Linearity in q̈ is verified once, at the start.

Scheme (Kutta 1901; e.g. Hairer, Nørsett & Wanner, Solving Ordinary Differential Equations I, §II.1):

    k₁ = (q̇ₙ, f(tₙ, qₙ, q̇ₙ))                             (= the committed q̈ₙ, reused)
    k₂ = (q̇ₙ + h/2 k₁ᵥ, f(tₙ + h/2, qₙ + h/2 k₁_q, q̇ₙ + h/2 k₁ᵥ))
    k₃ = (q̇ₙ + h/2 k₂ᵥ, f(tₙ + h/2, qₙ + h/2 k₂_q, q̇ₙ + h/2 k₂ᵥ))
    k₄ = (q̇ₙ + h k₃ᵥ,  f(tₙ + h,  qₙ + h k₃_q,  q̇ₙ + h k₃ᵥ))
    yₙ₊₁ = yₙ + h/6 (k₁ + 2k₂ + 2k₃ + k₄),    q̈ₙ₊₁ = f(tₙ₊₁, qₙ₊₁, q̇ₙ₊₁)

Four evaluations of f per step (the last one is the next step's k₁). Fourth order; explicit, so stable only for
|λ h| up to about 2.8 on the imaginary axis: the stiffest mode (a blade mode at ω rad/s) needs h < 2.8/ω, i.e.
more than 2.2 ω/Ω steps per revolution. It is the independent cross-check of the implicit solver.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from sim.errors import SimulationError
from sim.solvers.time_integration import (
    FactorizedMatrix,
    SecondOrderSystem,
    StepFailure,
    StopReason,
    WorkTally,
    call_residual,
    consistent_acceleration,
    factorize,
    mass_matrix_and_force,
)

#: Imaginary-axis stability limit of classical RK4, |ω h| < 2√2.
STABILITY_LIMIT_IMAGINARY_AXIS = 2.0 * np.sqrt(2.0)


@dataclass(frozen=True)
class ClassicalRungeKutta4:
    """Classical RK4 configuration (see the module docstring for the scheme).

    mass_matrix_is_constant: M(t, q) does not change; factorise it once at t₀ and evaluate only F per stage
        (one single-state residual call instead of n + 1 states). Wrong results if M does vary.
    """

    mass_matrix_is_constant: bool = False

    @property
    def description(self) -> str:
        mass = "constant mass matrix" if self.mass_matrix_is_constant else "mass matrix at every stage"
        return f"classical Runge-Kutta 4 (fixed step, first-order form qdd = -M^-1 F), {mass}"

    def start(
        self,
        system: SecondOrderSystem,
        initial_time: float,
        initial_displacement: np.ndarray,
        initial_velocity: np.ndarray,
        step: float,
        tally: WorkTally,
    ) -> RungeKutta4Stepper:
        """Consistent (and linearity-checked) initial acceleration; a ready stepper."""
        return RungeKutta4Stepper(self, system, initial_time, initial_displacement, initial_velocity, step, tally)


class RungeKutta4Stepper:
    """Classical RK4 started on one system (a :class:`sim.solvers.time_integration.Stepper`)."""

    def __init__(
        self,
        scheme: ClassicalRungeKutta4,
        system: SecondOrderSystem,
        initial_time: float,
        initial_displacement: np.ndarray,
        initial_velocity: np.ndarray,
        step: float,
        tally: WorkTally,
    ) -> None:
        self._system = system
        self._tally = tally
        self._initial_time = initial_time
        self._step = step
        acceleration = consistent_acceleration(system, initial_time, initial_displacement, initial_velocity, tally)
        self._constant_mass: FactorizedMatrix | None = None
        if scheme.mass_matrix_is_constant:
            mass, _ = mass_matrix_and_force(
                system, initial_time, initial_displacement, initial_velocity, 1.0, tally
            )
            try:
                self._constant_mass = factorize(mass, "mass matrix ∂R/∂q̈")
            except StepFailure as failure:
                raise SimulationError(f"cannot start RK4: {failure.message}") from None
        self.committed = (0, initial_time, initial_displacement, initial_velocity, acceleration)

    def _acceleration(
        self, time: float, displacement: np.ndarray, velocity: np.ndarray, scale: float, step_index: int
    ) -> np.ndarray:
        """f(t, q, q̇) = −M(t, q)⁻¹ F(t, q, q̇)."""
        tally = self._tally
        if self._constant_mass is not None:
            force = call_residual(self._system, time, displacement, velocity, np.zeros_like(displacement), tally)
            acceleration = -self._constant_mass.solve(force)
        else:
            mass, force = mass_matrix_and_force(self._system, time, displacement, velocity, scale, tally)
            if not np.isfinite(force).all():
                raise StepFailure(StopReason.NON_FINITE_STATE, self._instability_message(time, step_index))
            try:
                acceleration = -np.linalg.solve(mass, force)
            except np.linalg.LinAlgError:
                raise StepFailure(
                    StopReason.SINGULAR_MATRIX,
                    f"the mass matrix ∂R/∂q̈ is singular in RK4 step {step_index} at t={time:.9g} s; check the "
                    "model's inertia there",
                ) from None
        tally.linear_solves += 1
        if not np.isfinite(acceleration).all():
            raise StepFailure(StopReason.NON_FINITE_STATE, self._instability_message(time, step_index))
        return acceleration

    def _instability_message(self, time: float, step_index: int) -> str:
        return (
            f"the state became inf/NaN in RK4 step {step_index} at t={time:.9g} s: RK4 is explicit and stable only "
            f"for ω h < {STABILITY_LIMIT_IMAGINARY_AXIS:.2f} for every mode (h = {self._step:.3g} s resolves "
            f"ω < {STABILITY_LIMIT_IMAGINARY_AXIS / self._step:.4g} rad/s); increase the steps per revolution or use "
            "GeneralizedAlpha"
        )

    def advance(self) -> None:
        """One RK4 step; the end-point acceleration is the next step's first stage."""
        index, time, displacement, velocity, acceleration = self.committed
        step = self._step
        half = 0.5 * step
        new_index = index + 1
        scale = float(np.max(np.abs(acceleration)))
        velocity_2 = velocity + half * acceleration
        acceleration_2 = self._acceleration(
            time + half, displacement + half * velocity, velocity_2, scale, new_index
        )
        velocity_3 = velocity + half * acceleration_2
        acceleration_3 = self._acceleration(
            time + half, displacement + half * velocity_2, velocity_3, scale, new_index
        )
        velocity_4 = velocity + step * acceleration_3
        new_time = self._initial_time + new_index * step
        acceleration_4 = self._acceleration(
            new_time, displacement + step * velocity_3, velocity_4, scale, new_index
        )
        sixth = step / 6.0
        new_displacement = displacement + sixth * (velocity + 2.0 * velocity_2 + 2.0 * velocity_3 + velocity_4)
        new_velocity = velocity + sixth * (acceleration + 2.0 * acceleration_2 + 2.0 * acceleration_3 + acceleration_4)
        new_acceleration = self._acceleration(new_time, new_displacement, new_velocity, scale, new_index)
        self.committed = (new_index, new_time, new_displacement, new_velocity, new_acceleration)
