"""Known-answer tests of the time integrators (generalized-α and classical RK4) on residual systems.

Every test asserts a closed form, a measured convergence order, an invariant, or agreement with an independent
solver (scipy's DOP853 at rtol 1e-12).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from sim.errors import SimulationError
from sim.solvers.explicit_runge_kutta import ClassicalRungeKutta4
from sim.solvers.generalized_alpha import GeneralizedAlpha
from sim.solvers.time_integration import (
    NewtonOptions,
    StopReason,
    WorkTally,
    finite_difference_jacobians,
    march,
)

# ---------------------------------------------------------------------------------------------------------------
# Batched test systems (residual accepts (n,) or (batch, n) states and a scalar or (batch,) time)


def _time_column(time, states: np.ndarray):
    """Time broadcastable against states of shape (n,) or (batch, n)."""
    time = np.asarray(time, dtype=float)
    return time[..., None] if time.ndim == 1 and states.ndim == 2 else time


@dataclass(frozen=True)
class LinearSystem:
    """M q̈ + C q̇ + K q = 0 with constant matrices."""

    mass: np.ndarray
    damping: np.ndarray
    stiffness: np.ndarray

    @property
    def dimension(self) -> int:
        return self.mass.shape[0]

    def residual(self, time, displacement, velocity, acceleration):
        return acceleration @ self.mass.T + velocity @ self.damping.T + displacement @ self.stiffness.T

    def energy(self, displacement, velocity):
        kinetic = 0.5 * np.einsum("ki,ij,kj->k", velocity, self.mass, velocity)
        potential = 0.5 * np.einsum("ki,ij,kj->k", displacement, self.stiffness, displacement)
        return kinetic + potential


@dataclass(frozen=True)
class LinearSystemWithJacobians(LinearSystem):
    """The same system, providing its exact Jacobians."""

    def jacobians(self, time, displacement, velocity, acceleration):
        return self.stiffness, self.damping, self.mass


@dataclass(frozen=True)
class Duffing:
    """q̈ + 2ζω q̇ + ω² q + ε q³ = f cos(Ω t): forced, damped, hardening (nonlinear, time-dependent)."""

    damping_ratio: float = 0.1
    natural_frequency: float = 1.0
    cubic: float = 5.0
    forcing: float = 0.5
    forcing_frequency: float = 1.2
    dimension: int = 1

    def acceleration(self, time, q, v):
        w = self.natural_frequency
        return (
            self.forcing * np.cos(self.forcing_frequency * time)
            - 2.0 * self.damping_ratio * w * v
            - w * w * q
            - self.cubic * q**3
        )

    def residual(self, time, displacement, velocity, acceleration):
        t = _time_column(time, displacement)
        return acceleration - self.acceleration(t, displacement, velocity)


@dataclass(frozen=True)
class Pendulum:
    """m L² θ̈ + m g L sin θ = 0, energy ½ m L² θ̇² − m g L cos θ."""

    mass: float = 2.0
    length: float = 1.5
    gravity: float = 9.81
    dimension: int = 1

    def residual(self, time, displacement, velocity, acceleration):
        inertia = self.mass * self.length**2
        return inertia * acceleration + self.mass * self.gravity * self.length * np.sin(displacement)

    def energy(self, angle, rate):
        return 0.5 * self.mass * self.length**2 * rate**2 - self.mass * self.gravity * self.length * np.cos(angle)


@dataclass(frozen=True)
class ElasticPendulum:
    """Spring pendulum in polar coordinates q = (r, θ): a mass matrix diag(m, m r²) that depends on q, Coriolis
    and centrifugal forces. R = (m r̈ − m r θ̇² + k (r − L₀) − m g cos θ,  m r² θ̈ + 2 m r ṙ θ̇ + m g r sin θ)."""

    mass: float = 1.0
    stiffness: float = 40.0
    rest_length: float = 1.0
    gravity: float = 9.81
    dimension: int = 2

    def residual(self, time, displacement, velocity, acceleration):
        m, g = self.mass, self.gravity
        r, theta = displacement[..., 0], displacement[..., 1]
        r_rate, theta_rate = velocity[..., 0], velocity[..., 1]
        radial = (
            m * acceleration[..., 0]
            - m * r * theta_rate**2
            + self.stiffness * (r - self.rest_length)
            - m * g * np.cos(theta)
        )
        angular = m * r * r * acceleration[..., 1] + 2.0 * m * r * r_rate * theta_rate + m * g * r * np.sin(theta)
        return np.stack([radial, angular], axis=-1)

    def first_order(self, time, y):
        r, theta, r_rate, theta_rate = y
        m, g = self.mass, self.gravity
        r_acc = r * theta_rate**2 - self.stiffness * (r - self.rest_length) / m + g * np.cos(theta)
        theta_acc = -(2.0 * r_rate * theta_rate + g * np.sin(theta)) / r
        return [r_rate, theta_rate, r_acc, theta_acc]

    def exact_jacobians(self, displacement, velocity, acceleration):
        m, g = self.mass, self.gravity
        r, theta = displacement
        r_rate, theta_rate = velocity
        stiffness = np.array(
            [
                [-m * theta_rate**2 + self.stiffness, m * g * np.sin(theta)],
                [2 * m * r * acceleration[1] + 2 * m * r_rate * theta_rate + m * g * np.sin(theta),
                 m * g * r * np.cos(theta)],
            ]
        )
        damping = np.array([[0.0, -2 * m * r * theta_rate], [2 * m * r * theta_rate, 2 * m * r * r_rate]])
        mass = np.diag([m, m * r * r])
        return stiffness, damping, mass


@dataclass(frozen=True)
class PeriodicSystem:
    """Damped Mathieu-type 2-DOF system with periodic mass and stiffness (period 2π/Ω):
    M(t) = [[1 + μ cos Ωt, c], [c, 1]], K(t) = [[δ + ε cos Ωt, −κ], [−κ, 2]], C = ζ I."""

    modulation_frequency: float = 1.0
    mass_modulation: float = 0.3
    mass_coupling: float = 0.1
    delta: float = 0.6
    epsilon: float = 0.4
    spring_coupling: float = 0.2
    damping: float = 0.05
    dimension: int = 2

    def matrices(self, time):
        phase = np.cos(self.modulation_frequency * np.asarray(time, dtype=float))
        ones = np.ones_like(phase)
        mass = np.array(
            [[ones + self.mass_modulation * phase, self.mass_coupling * ones], [self.mass_coupling * ones, ones]]
        )
        stiffness = np.array(
            [
                [self.delta + self.epsilon * phase, -self.spring_coupling * ones],
                [-self.spring_coupling * ones, 2.0 * ones],
            ]
        )
        return np.moveaxis(mass, (0, 1), (-2, -1)), np.moveaxis(stiffness, (0, 1), (-2, -1))

    def residual(self, time, displacement, velocity, acceleration):
        mass, stiffness = self.matrices(time)
        return (
            np.einsum("...ij,...j->...i", mass, acceleration)
            + self.damping * velocity
            + np.einsum("...ij,...j->...i", stiffness, displacement)
        )

    def first_order(self, time, y):
        mass, stiffness = self.matrices(time)
        q, v = y[:2], y[2:]
        return np.concatenate([v, np.linalg.solve(mass, -self.damping * v - stiffness @ q)])


@dataclass
class CallRecorder:
    """Wraps a system and records the batch size of every residual call (test instrument, mutable on purpose)."""

    inner: object
    batch_sizes: list = field(default_factory=list)

    @property
    def dimension(self) -> int:
        return self.inner.dimension

    def residual(self, time, displacement, velocity, acceleration):
        self.batch_sizes.append(1 if np.ndim(displacement) == 1 else displacement.shape[0])
        return self.inner.residual(time, displacement, velocity, acceleration)


@dataclass
class CallRecorderWithJacobians(CallRecorder):
    """A call recorder that passes on the wrapped system's exact Jacobians."""

    def jacobians(self, time, displacement, velocity, acceleration):
        return self.inner.jacobians(time, displacement, velocity, acceleration)


def _oscillator(natural_frequency: float, damping_ratio: float) -> LinearSystem:
    return LinearSystem(
        mass=np.array([[1.0]]),
        damping=np.array([[2.0 * damping_ratio * natural_frequency]]),
        stiffness=np.array([[natural_frequency**2]]),
    )


def _damped_oscillator_response(time, natural_frequency, damping_ratio, displacement0, velocity0):
    """Closed-form free response of q̈ + 2ζω q̇ + ω² q = 0 (ζ < 1): displacement, velocity, acceleration."""
    damped = natural_frequency * math.sqrt(1.0 - damping_ratio**2)
    sigma = damping_ratio * natural_frequency
    a, b = displacement0, (velocity0 + sigma * displacement0) / damped
    envelope = np.exp(-sigma * time)
    cosine, sine = np.cos(damped * time), np.sin(damped * time)
    q = envelope * (a * cosine + b * sine)
    v = -sigma * q + envelope * damped * (b * cosine - a * sine)
    acceleration = -2.0 * sigma * v - natural_frequency**2 * q
    return q, v, acceleration


def _observed_orders(errors) -> np.ndarray:
    errors = np.asarray(errors)
    return np.log2(errors[:-1] / errors[1:])


def _three_dof(frequencies) -> tuple[LinearSystem, np.ndarray]:
    """Undamped 3-DOF system with a full mass matrix and given natural frequencies; returns it and its modes Φ
    (mass-orthonormal: Φᵀ M Φ = I, Φᵀ K Φ = diag ω²)."""
    modes = np.array([[1.0, 0.4, -0.2], [0.3, 1.1, 0.5], [-0.1, 0.6, 0.9]])
    inverse = np.linalg.inv(modes)
    mass = inverse.T @ inverse
    stiffness = inverse.T @ np.diag(np.asarray(frequencies) ** 2) @ inverse
    return LinearSystem(mass=mass, damping=np.zeros((3, 3)), stiffness=stiffness), modes


# ---------------------------------------------------------------------------------------------------------------
# Convergence orders on the damped linear oscillator (closed form)

OSCILLATOR_FREQUENCY = 2.0
OSCILLATOR_DAMPING_RATIO = 0.05


@pytest.mark.parametrize("rho_infinity", [0.0, 0.5, 0.8, 1.0])
def test_generalized_alpha_is_second_order_on_damped_oscillator(rho_infinity):
    system = _oscillator(OSCILLATOR_FREQUENCY, OSCILLATOR_DAMPING_RATIO)
    solver = GeneralizedAlpha(spectral_radius_at_infinity=rho_infinity)
    duration = 10.0
    errors_q, errors_v, errors_a = [], [], []
    for step_count in (200, 400, 800, 1600):
        history = march(
            system, initial_time=0.0, initial_displacement=[1.0], initial_velocity=[0.5],
            step=duration / step_count, step_count=step_count, solver=solver,
        )
        q, v, a = _damped_oscillator_response(history.time, OSCILLATOR_FREQUENCY, OSCILLATOR_DAMPING_RATIO, 1.0, 0.5)
        errors_q.append(np.max(np.abs(history.displacement[:, 0] - q)))
        errors_v.append(np.max(np.abs(history.velocity[:, 0] - v)))
        errors_a.append(np.max(np.abs(history.acceleration[:, 0] - a)))
    for errors in (errors_q, errors_v, errors_a):
        orders = _observed_orders(errors)
        assert np.all(np.abs(orders - 2.0) < 0.06), orders


def test_runge_kutta_is_fourth_order_on_damped_oscillator():
    system = _oscillator(OSCILLATOR_FREQUENCY, OSCILLATOR_DAMPING_RATIO)
    duration = 10.0
    errors_q, errors_v = [], []
    for step_count in (100, 200, 400, 800):
        history = march(
            system, initial_time=0.0, initial_displacement=[1.0], initial_velocity=[0.5],
            step=duration / step_count, step_count=step_count, solver=ClassicalRungeKutta4(),
        )
        q, v, _ = _damped_oscillator_response(history.time, OSCILLATOR_FREQUENCY, OSCILLATOR_DAMPING_RATIO, 1.0, 0.5)
        errors_q.append(np.max(np.abs(history.displacement[:, 0] - q)))
        errors_v.append(np.max(np.abs(history.velocity[:, 0] - v)))
    for errors in (errors_q, errors_v):
        orders = _observed_orders(errors)
        assert np.all(np.abs(orders - 4.0) < 0.1), orders
    assert errors_q[-1] < 1e-7


@pytest.mark.parametrize("rho_infinity", [0.0, 0.5])
def test_arnold_bruls_start_restores_third_order_local_velocity_error(rho_infinity):
    """One step from t₀ (Arnold & Bruls 2007; Δ = α_m − α_f ≠ 0 for ρ∞ < 1).

    With a₀ = q̈(t₀ + Δh) + O(h²) the local error of q̇₁ is O(h³). With the classical a₀ = q̈₀ the error of a₀ is
    −Δh q⃛₀, which enters q̇₁ through h(1 − γ)a₀ + hγa₁ with a₁ ∋ −α_m/(1 − α_m) a₀: the local error is
    −Δ [(1 − γ) − γ α_m/(1 − α_m)] q⃛₀ h² + O(h³), with q⃛₀ = −ω² q̇₀ − 2ζω q̈₀ for the oscillator.
    """
    system = _oscillator(OSCILLATOR_FREQUENCY, OSCILLATOR_DAMPING_RATIO)
    displacement0, velocity0 = 1.0, 1.0
    steps = 0.1 / 2.0 ** np.arange(6)

    def one_step_velocity_errors(solver):
        errors = []
        for step in steps:
            history = march(
                system, initial_time=0.0, initial_displacement=[displacement0], initial_velocity=[velocity0],
                step=step, step_count=1, solver=solver,
            )
            _, v, _ = _damped_oscillator_response(
                step, OSCILLATOR_FREQUENCY, OSCILLATOR_DAMPING_RATIO, displacement0, velocity0
            )
            errors.append(history.velocity[1, 0] - v)
        return np.array(errors)

    shifted = one_step_velocity_errors(GeneralizedAlpha(spectral_radius_at_infinity=rho_infinity))
    assert np.all(np.abs(_observed_orders(np.abs(shifted))[-3:] - 3.0) < 0.1), _observed_orders(np.abs(shifted))

    classical_solver = GeneralizedAlpha(spectral_radius_at_infinity=rho_infinity, arnold_bruls_start=False)
    classical = one_step_velocity_errors(classical_solver)
    am, af, gamma = classical_solver.alpha_m, classical_solver.alpha_f, classical_solver.gamma
    omega, zeta = OSCILLATOR_FREQUENCY, OSCILLATOR_DAMPING_RATIO
    acceleration0 = -omega**2 * displacement0 - 2.0 * zeta * omega * velocity0
    jerk0 = -omega**2 * velocity0 - 2.0 * zeta * omega * acceleration0
    leading_coefficient = -(am - af) * ((1.0 - gamma) - gamma * am / (1.0 - am)) * jerk0
    scaled = classical / steps**2
    richardson = 2.0 * scaled[-1] - scaled[-2]
    assert abs(richardson / leading_coefficient - 1.0) < 2e-3, (richardson, leading_coefficient)


# ---------------------------------------------------------------------------------------------------------------
# Linear undamped 3-DOF system: energy conservation (ρ∞ = 1), dissipation (closed-form amplification)


def test_trapezoidal_rule_conserves_energy_of_undamped_linear_system():
    system, modes = _three_dof([1.0, 3.0, 300.0])
    history = march(
        system, initial_time=0.0, initial_displacement=modes @ [1.0, 0.5, 0.1],
        initial_velocity=modes @ [0.0, 1.0, 2.0],
        step=0.01, step_count=1000, solver=GeneralizedAlpha(spectral_radius_at_infinity=1.0),
    )
    assert history.stop_reason is StopReason.COMPLETED
    energy = system.energy(history.displacement, history.velocity)
    assert np.max(np.abs(energy / energy[0] - 1.0)) < 1e-12


def _closed_form_amplification_roots(rho_infinity: float, scaled_frequency: float, damping_ratio: float = 0.0):
    """Roots of the characteristic polynomial λ³ − 2A₁λ² + A₂λ − A₃ = 0 of the generalized-α amplification
    matrix for q̈ + 2ξω q̇ + ω² q = 0 with Ω = ωh (Chung & Hulbert 1993, §3), parameters from ρ∞ (their eq. for
    α_m, α_f, β, γ). The invariants follow from the recursion in (qₙ, h q̇ₙ, h² aₙ)."""
    am = (2.0 * rho_infinity - 1.0) / (rho_infinity + 1.0)
    af = rho_infinity / (rho_infinity + 1.0)
    gamma = 0.5 - am + af
    beta = 0.25 * (1.0 - am + af) ** 2
    big, xi = scaled_frequency, damping_ratio
    denominator = (1.0 - am) + 2.0 * xi * big * gamma * (1.0 - af) + big**2 * beta * (1.0 - af)
    a1 = (
        big**2 * (-3 * af * beta + af * gamma + af / 2 + 2 * beta - gamma - 0.5)
        + big * xi * (-6 * af * gamma + 2 * af + 4 * gamma - 2)
        - 3 * am
        + 2
    ) / (2.0 * denominator)
    a2 = (
        big**2 * (-3 * af * beta + 2 * af * gamma + beta - gamma + 0.5)
        + big * xi * (-6 * af * gamma + 4 * af + 2 * gamma - 2)
        - 3 * am
        + 1
    ) / denominator
    a3 = (big**2 * (-af * beta + af * gamma - af / 2) + big * xi * (-2 * af * gamma + 2 * af) - am) / denominator
    return np.roots([1.0, -2.0 * a1, a2, -a3])


def _principal_root_from_sequence(sequence: np.ndarray) -> complex:
    """Fit x_{k+2} = p x_{k+1} + s x_k by least squares; the root of λ² − pλ − s with positive imaginary part."""
    design = np.column_stack([sequence[1:-1], sequence[:-2]])
    (p, s), *_ = np.linalg.lstsq(design, sequence[2:], rcond=None)
    roots = np.roots([1.0, -p, -s])
    return roots[np.argmax(roots.imag)]


@pytest.mark.parametrize(("rho_infinity", "stiff_scaled_frequency"), [(0.0, 1.0), (0.5, 3.0), (0.8, 10.0)])
def test_generalized_alpha_damps_stiff_mode_by_closed_form_amplification(rho_infinity, stiff_scaled_frequency):
    """Measured per-step amplification (modulus and phase) of a stiff and a soft mode equals the principal root of
    Chung & Hulbert's characteristic polynomial; the soft mode is practically undamped."""
    step = 0.01
    soft_scaled_frequency = 0.03
    system, modes = _three_dof([soft_scaled_frequency / step, 0.3 / step, stiff_scaled_frequency / step])
    history = march(
        system, initial_time=0.0, initial_displacement=modes @ [1.0, 0.0, 1.0], initial_velocity=np.zeros(3),
        step=step, step_count=400, solver=GeneralizedAlpha(spectral_radius_at_infinity=rho_infinity),
    )
    modal = np.linalg.solve(modes, history.displacement.T)
    for mode, scaled_frequency, skip, window in (
        (2, stiff_scaled_frequency, 30, 60),
        (0, soft_scaled_frequency, 30, 370),
    ):
        closed_form = _closed_form_amplification_roots(rho_infinity, scaled_frequency)
        principal = closed_form[np.argmax(closed_form.imag)]
        measured = _principal_root_from_sequence(modal[mode, skip : skip + window])
        assert abs(abs(measured) - abs(principal)) < 1e-7 * abs(principal), (mode, measured, principal)
        assert abs(np.angle(measured) - np.angle(principal)) < 1e-6 * abs(np.angle(principal))
    stiff_root = _closed_form_amplification_roots(rho_infinity, stiff_scaled_frequency)
    assert np.max(np.abs(stiff_root)) < 0.95
    assert 1.0 - abs(_closed_form_amplification_roots(rho_infinity, soft_scaled_frequency)).max() < 1e-6


def test_closed_form_amplification_tends_to_rho_infinity():
    """The invariants used above reproduce Chung & Hulbert's design property: spectral radius → ρ∞ as Ω → ∞, and a
    double root 1 plus the spurious root −α_m/(1 − α_m) as Ω → 0."""
    for rho in (0.0, 0.3, 0.7, 1.0):
        assert abs(np.max(np.abs(_closed_form_amplification_roots(rho, 1e7))) - rho) < 1e-3
        am = (2.0 * rho - 1.0) / (rho + 1.0)
        roots = np.sort_complex(_closed_form_amplification_roots(rho, 0.0))
        expected = np.sort_complex(np.array([1.0, 1.0, -am / (1.0 - am)], dtype=complex))
        assert np.allclose(roots, expected, atol=1e-7)


# ---------------------------------------------------------------------------------------------------------------
# Nonlinear and time-varying systems against DOP853


def _reference_solution(first_order, initial_state, times):
    solution = solve_ivp(
        first_order, (times[0], times[-1]), initial_state, method="DOP853", rtol=1e-12, atol=1e-14, t_eval=times
    )
    assert solution.success
    return solution.y


def test_duffing_oscillator_matches_dop853_with_orders_two_and_four():
    system = Duffing()
    duration = 10.0
    coarse = 250
    times = np.linspace(0.0, duration, coarse + 1)
    reference = _reference_solution(
        lambda t, y: [y[1], system.acceleration(t, y[0], y[1])], [1.0, 0.0], times
    )
    for solver, step_counts, order in (
        (GeneralizedAlpha(spectral_radius_at_infinity=0.6), (250, 500, 1000, 2000), 2.0),
        (ClassicalRungeKutta4(), (250, 500, 1000), 4.0),
    ):
        errors = []
        for step_count in step_counts:
            history = march(
                system, initial_time=0.0, initial_displacement=[1.0], initial_velocity=[0.0],
                step=duration / step_count, step_count=step_count, solver=solver, record_every=step_count // coarse,
            )
            assert np.allclose(history.time, times, rtol=0, atol=1e-12)
            errors.append(
                max(
                    np.max(np.abs(history.displacement[:, 0] - reference[0])),
                    np.max(np.abs(history.velocity[:, 0] - reference[1])),
                )
            )
        orders = _observed_orders(errors)
        assert np.all(np.abs(orders - order) < 0.1), (solver.description, orders)


def test_elastic_pendulum_with_state_dependent_mass_matrix_matches_dop853():
    system = ElasticPendulum()
    duration = 4.0
    coarse = 200
    times = np.linspace(0.0, duration, coarse + 1)
    initial = [1.2, 0.0, 0.0, 2.0]
    reference = _reference_solution(system.first_order, initial, times)
    # The recorded q̈ satisfies the residual: to the Newton tolerance (generalized-α, rtol 1e-8 on displacements,
    # i.e. ~1e-8 / (γ′ ω h) on accelerations) or to rounding (RK4, q̈ = −M⁻¹F exactly).
    for solver, step_counts, order, residual_bound in (
        (GeneralizedAlpha(spectral_radius_at_infinity=0.9), (400, 800, 1600), 2.0, 1e-5),
        (ClassicalRungeKutta4(), (200, 400, 800), 4.0, 1e-14),
    ):
        errors = []
        for step_count in step_counts:
            history = march(
                system, initial_time=0.0, initial_displacement=initial[:2], initial_velocity=initial[2:],
                step=duration / step_count, step_count=step_count, solver=solver, record_every=step_count // coarse,
            )
            errors.append(np.max(np.abs(history.displacement - reference[:2].T)))
            residual = system.residual(history.time, history.displacement, history.velocity, history.acceleration)
            inertia = np.abs(history.acceleration) * np.column_stack([np.ones(len(history.time)),
                                                                       history.displacement[:, 0] ** 2])
            assert np.max(np.abs(residual) / inertia.max(axis=0)) < residual_bound, solver.description
        orders = _observed_orders(errors)
        assert np.all(np.abs(orders - order) < 0.15), (solver.description, orders)


def test_periodic_mathieu_system_matches_dop853():
    system = PeriodicSystem()
    period = 2.0 * math.pi / system.modulation_frequency
    duration = 5.0 * period
    coarse = 100
    times = np.linspace(0.0, duration, coarse + 1)
    initial = [0.1, -0.05, 0.0, 0.2]
    reference = _reference_solution(system.first_order, initial, times)
    for solver, step_counts, order in (
        (GeneralizedAlpha(spectral_radius_at_infinity=0.8), (400, 800, 1600), 2.0),
        (ClassicalRungeKutta4(), (200, 400, 800), 4.0),
    ):
        errors = []
        for step_count in step_counts:
            history = march(
                system, initial_time=0.0, initial_displacement=initial[:2], initial_velocity=initial[2:],
                step=duration / step_count, step_count=step_count, solver=solver, record_every=step_count // coarse,
            )
            errors.append(
                max(
                    np.max(np.abs(history.displacement - reference[:2].T)),
                    np.max(np.abs(history.velocity - reference[2:].T)),
                )
            )
        orders = _observed_orders(errors)
        assert np.all(np.abs(orders - order) < 0.1), (solver.description, orders)


def test_pendulum_energy_error_is_bounded_and_shrinks_with_step_order():
    """Large-amplitude pendulum (θ₀ = 2 rad) over 30 small-amplitude periods.

    Trapezoidal rule (ρ∞ = 1): symmetric, applied to a reversible system, so the energy error stays bounded (no
    secular drift: the last quarter of the run is no worse than the first) and scales as h².
    RK4: not symmetric; its energy error is a secular drift whose rate per unit time is O(h⁵) (on a linear
    oscillator |R(iωh)| = 1 − (ωh)⁶/144 + …, i.e. O(h⁵) per unit time), so halving h divides it by 32.
    """
    system = Pendulum()
    period_scale = 2.0 * math.pi * math.sqrt(system.length / system.gravity)
    duration = 30.0 * period_scale
    reference_energy = abs(system.energy(2.0, 0.0))
    for solver, step_counts, order, symmetric in (
        (GeneralizedAlpha(spectral_radius_at_infinity=1.0), (1500, 3000), 2.0, True),
        (ClassicalRungeKutta4(), (1500, 3000), 5.0, False),
    ):
        worst = []
        for step_count in step_counts:
            history = march(
                system, initial_time=0.0, initial_displacement=[2.0], initial_velocity=[0.0],
                step=duration / step_count, step_count=step_count, solver=solver,
            )
            energy = system.energy(history.displacement[:, 0], history.velocity[:, 0])
            error = np.abs(energy - energy[0]) / reference_energy
            worst.append(np.max(error))
            quarter = len(error) // 4
            growth = np.max(error[-quarter:]) / np.max(error[:quarter])
            if symmetric:
                assert growth < 1.05, growth
            else:
                assert growth > 3.0, growth
        assert abs(_observed_orders(worst)[0] - order) < 0.15, (solver.description, worst)


# ---------------------------------------------------------------------------------------------------------------
# Marching contract: stop condition, interruption, failures, recording, progress


def _unstable_oscillator() -> LinearSystem:
    return _oscillator(natural_frequency=3.0, damping_ratio=-0.05)


@pytest.mark.parametrize("solver", [GeneralizedAlpha(spectral_radius_at_infinity=0.8), ClassicalRungeKutta4()])
def test_stop_condition_stops_at_first_step_beyond_limit(solver):
    system = _unstable_oscillator()
    arguments = dict(initial_time=0.0, initial_displacement=[0.01], initial_velocity=[0.0], step=0.02, solver=solver)
    free = march(system, step_count=2000, **arguments)
    limit = 0.3
    first_beyond = int(np.argmax(np.abs(free.displacement[:, 0]) > limit))
    assert first_beyond > 100

    def amplitude_limit(time, displacement, velocity):
        return f"amplitude limit: {abs(displacement[0]):.3f} m > {limit} m" if abs(displacement[0]) > limit else None

    stopped = march(system, step_count=2000, stop_condition=amplitude_limit, **arguments)
    assert stopped.stop_reason is StopReason.STOP_CONDITION
    assert stopped.stop_message.startswith("amplitude limit:")
    assert stopped.counters.steps == first_beyond
    assert len(stopped.time) == first_beyond + 1
    np.testing.assert_array_equal(stopped.displacement, free.displacement[: first_beyond + 1])
    assert stopped.final_state.time == free.time[first_beyond]


@dataclass
class InterruptAfter:
    """A linear oscillator whose residual raises KeyboardInterrupt once time passes a threshold (test instrument)."""

    threshold_time: float
    inner: LinearSystem = field(default_factory=lambda: _oscillator(2.0, 0.1))

    @property
    def dimension(self) -> int:
        return 1

    def residual(self, time, displacement, velocity, acceleration):
        if np.max(time) > self.threshold_time:
            raise KeyboardInterrupt
        return self.inner.residual(time, displacement, velocity, acceleration)


@pytest.mark.parametrize("solver", [GeneralizedAlpha(spectral_radius_at_infinity=0.5), ClassicalRungeKutta4()])
def test_keyboard_interrupt_returns_history_of_completed_steps(solver):
    step = 0.01
    arguments = dict(initial_time=0.0, initial_displacement=[1.0], initial_velocity=[0.0], step=step, solver=solver)
    interrupted = march(InterruptAfter(threshold_time=50.5 * step), step_count=200, **arguments)
    assert interrupted.stop_reason is StopReason.INTERRUPTED
    assert interrupted.counters.steps == 50
    assert len(interrupted.time) == 51
    assert interrupted.final_state.time == pytest.approx(50 * step, abs=1e-15)
    reference = march(_oscillator(2.0, 0.1), step_count=50, **arguments)
    np.testing.assert_array_equal(interrupted.displacement, reference.displacement)


@dataclass(frozen=True)
class LosesEquilibrium:
    """q̈ + q = 0 until t_fail; afterwards R = q̈² + q² + 1 > 0, which has no root (Newton must fail)."""

    failure_time: float
    dimension: int = 1

    def residual(self, time, displacement, velocity, acceleration):
        linear = acceleration + displacement
        impossible = acceleration**2 + displacement**2 + 1.0
        return np.where(_time_column(time, displacement) >= self.failure_time, impossible, linear)


def test_newton_failure_returns_history_so_far_with_actionable_message():
    step = 0.01
    history = march(
        LosesEquilibrium(failure_time=30.5 * step), initial_time=0.0, initial_displacement=[1.0],
        initial_velocity=[0.0], step=step, step_count=100, solver=GeneralizedAlpha(spectral_radius_at_infinity=0.8),
    )
    assert history.stop_reason is StopReason.NEWTON_FAILURE
    assert history.counters.steps == 30
    assert "t=0.31" in history.stop_message and "Reduce the step" in history.stop_message
    np.testing.assert_allclose(history.displacement[:, 0], np.cos(history.time), atol=1e-4)


def test_newton_failure_in_first_step_raises():
    with pytest.raises(SimulationError, match="first step failed: Newton did not converge"):
        march(
            LosesEquilibrium(failure_time=0.005), initial_time=0.0, initial_displacement=[1.0],
            initial_velocity=[0.0], step=0.01, step_count=10, solver=GeneralizedAlpha(spectral_radius_at_infinity=0.8),
        )


@dataclass(frozen=True)
class SofteningSpring:
    """q̈ + κ arctan(q) = 0: the implicit step's equation x + κ arctan(q̂ + c_q x) = 0 is the classic case where
    Newton's method with full steps fails from a distant start (as for arctan(x) from |x₀| > 1.39)."""

    stiffness: float = 100.0
    dimension: int = 1

    def residual(self, time, displacement, velocity, acceleration):
        return acceleration + self.stiffness * np.arctan(displacement)


def test_line_search_converges_where_full_newton_steps_diverge():
    system = SofteningSpring()
    solver = GeneralizedAlpha(spectral_radius_at_infinity=1.0)
    history = march(
        system, initial_time=0.0, initial_displacement=[3.0], initial_velocity=[0.0], step=1.0, step_count=50,
        solver=solver,
    )
    assert history.stop_reason is StopReason.COMPLETED
    assert history.counters.line_search_reductions > 0

    # Full Newton steps on the first step's equation g(x) = x + κ arctan(q̂ + c_q x) (exact derivative, ρ∞ = 1:
    # c_q = h²/4, q̂ = q₀ + h²/4 q̈₀) are trapped in a 2-cycle (q ≈ 9.9, −50.0) and never converge.
    step = 1.0
    coefficient_q = solver.beta * step**2
    acceleration0 = -system.stiffness * np.arctan(3.0)
    base = 3.0 + step**2 * (0.5 - solver.beta) * acceleration0

    def equation(x):
        return x + system.stiffness * np.arctan(base + coefficient_q * x)

    unknown = acceleration0
    for _ in range(50):
        q = base + coefficient_q * unknown
        unknown -= equation(unknown) / (1.0 + system.stiffness * coefficient_q / (1.0 + q * q))
    assert abs(equation(unknown)) > 10.0
    assert abs(equation(history.acceleration[1, 0])) < 1e-6 * system.stiffness

    # Every recorded state satisfies the residual (the solver converged, not just stopped iterating), and the
    # first step's displacement follows from its acceleration by the update q₁ = q̂ + c_q q̈₁.
    residual = system.residual(history.time, history.displacement, history.velocity, history.acceleration)
    assert np.max(np.abs(residual)) < 1e-6 * system.stiffness
    assert history.displacement[1, 0] == pytest.approx(base + coefficient_q * history.acceleration[1, 0], abs=1e-12)


def test_runge_kutta_beyond_stability_limit_stops_with_non_finite_state():
    """ωh = 5 > 2√2: the state grows by |R(5i)| per step, R(z) = 1 + z + z²/2 + z³/6 + z⁴/24 the stability
    function of RK4, until it overflows; the march then stops cleanly with a message naming the limit."""
    frequency, step = 500.0, 0.01
    with np.errstate(over="ignore", invalid="ignore"):
        history = march(
            _oscillator(natural_frequency=frequency, damping_ratio=0.0), initial_time=0.0,
            initial_displacement=[1e-3], initial_velocity=[0.0], step=step, step_count=2000,
            solver=ClassicalRungeKutta4(),
        )
    assert history.stop_reason is StopReason.NON_FINITE_STATE
    assert "stable only for ω h < 2.83" in history.stop_message
    assert 100 < history.counters.steps < 2000
    z = 1j * frequency * step
    modulus = abs(1 + z + z**2 / 2 + z**3 / 6 + z**4 / 24)
    norm = np.hypot(frequency * history.displacement[:, 0], history.velocity[:, 0])
    np.testing.assert_allclose(norm[1:100] / norm[:99], modulus, rtol=1e-9)


def test_residual_nonlinear_in_acceleration_is_rejected_at_start():
    @dataclass(frozen=True)
    class CubicInAcceleration:
        dimension: int = 1

        def residual(self, time, displacement, velocity, acceleration):
            return acceleration + 0.1 * acceleration**3 + displacement

    with pytest.raises(SimulationError, match="not linear in the acceleration"):
        march(
            CubicInAcceleration(), initial_time=0.0, initial_displacement=[1.0], initial_velocity=[0.0],
            step=0.01, step_count=10, solver=ClassicalRungeKutta4(),
        )


def test_record_every_samples_the_full_history():
    system = Duffing()
    arguments = dict(initial_time=0.3, initial_displacement=[1.0], initial_velocity=[0.0], step=0.01, step_count=103)
    for solver in (GeneralizedAlpha(spectral_radius_at_infinity=0.7), ClassicalRungeKutta4()):
        full = march(system, solver=solver, **arguments)
        sampled = march(system, solver=solver, record_every=10, **arguments)
        np.testing.assert_array_equal(sampled.displacement, full.displacement[::10])
        np.testing.assert_array_equal(sampled.acceleration, full.acceleration[::10])
        np.testing.assert_allclose(sampled.time, 0.3 + 0.1 * np.arange(11), rtol=0, atol=1e-15)
        np.testing.assert_array_equal(sampled.final_state.displacement, full.displacement[-1])
        assert sampled.final_state.time == full.time[-1] == 0.3 + 103 * 0.01


def test_progress_is_reported_every_percent_and_at_the_end():
    calls = []
    march(
        Duffing(), initial_time=0.0, initial_displacement=[1.0], initial_velocity=[0.0], step=0.01, step_count=1234,
        solver=ClassicalRungeKutta4(), progress=lambda index, count: calls.append((index, count)),
    )
    indices = [index for index, _ in calls]
    assert indices == list(range(13, 1234, 13)) + [1234]
    assert all(count == 1234 for _, count in calls)


# ---------------------------------------------------------------------------------------------------------------
# Jacobians: one batched call, accuracy, provided Jacobians, counters


def test_finite_difference_jacobians_use_one_batched_call_and_match_analytic():
    system = CallRecorder(ElasticPendulum())
    q, v, a = np.array([1.3, 0.4]), np.array([-0.7, 1.9]), np.array([2.5, -3.0])
    tally = WorkTally()
    jacobians = finite_difference_jacobians(system, 0.0, q, v, a, tally)
    assert system.batch_sizes == [5 * 2 + 1]
    assert tally.residual_calls == 1 and tally.jacobian_evaluations == 1 and tally.residual_evaluations == 11
    stiffness, damping, mass = ElasticPendulum().exact_jacobians(q, v, a)
    np.testing.assert_allclose(jacobians.mass, mass, rtol=1e-14, atol=1e-14)
    np.testing.assert_allclose(jacobians.stiffness, stiffness, rtol=1e-9, atol=1e-9)
    np.testing.assert_allclose(jacobians.damping, damping, rtol=1e-9, atol=1e-9)


@pytest.mark.parametrize("solver", [GeneralizedAlpha(spectral_radius_at_infinity=0.6), ClassicalRungeKutta4()])
def test_counters_account_for_every_residual_call(solver):
    system = CallRecorder(ElasticPendulum())
    history = march(
        system, initial_time=0.0, initial_displacement=[1.2, 0.3], initial_velocity=[0.0, 1.0], step=0.01,
        step_count=300, solver=solver,
    )
    counters = history.counters
    n = 2
    assert counters.residual_calls == len(system.batch_sizes)
    assert counters.residual_evaluations == sum(system.batch_sizes)
    assert system.batch_sizes.count(5 * n + 1) == counters.jacobian_evaluations
    assert system.batch_sizes.count(n + 1) == counters.mass_matrix_evaluations
    assert set(system.batch_sizes) <= {1, n + 1, 5 * n + 1}
    if isinstance(solver, GeneralizedAlpha):
        assert system.batch_sizes.count(1) == counters.newton_iterations + 1
        assert counters.iteration_matrix_factorizations == counters.jacobian_evaluations
        assert counters.jacobian_evaluations < counters.steps / 3
    else:
        # start: |q̈₀| = 2.6 m/s² > 1 needs a second mass matrix with a larger perturbation; then 4 per step
        assert counters.mass_matrix_evaluations == 4 * counters.steps + 2
        assert counters.residual_calls_per_step == pytest.approx(4.0, abs=0.01)


@pytest.mark.parametrize("solver", [GeneralizedAlpha(spectral_radius_at_infinity=0.7), ClassicalRungeKutta4()])
def test_provided_jacobians_give_the_same_history_without_finite_differences(solver):
    system, modes = _three_dof([1.0, 3.0, 20.0])
    damped = LinearSystem(system.mass, 0.02 * system.stiffness, system.stiffness)
    with_jacobians = LinearSystemWithJacobians(damped.mass, damped.damping, damped.stiffness)
    arguments = dict(initial_time=0.0, initial_displacement=modes @ [1.0, 0.5, 0.1], initial_velocity=np.zeros(3),
                     step=0.01, step_count=300, solver=solver)
    finite_difference = march(damped, **arguments)
    recorder = CallRecorderWithJacobians(with_jacobians)
    provided = march(recorder, **arguments)
    assert set(recorder.batch_sizes) == {1}
    np.testing.assert_allclose(provided.displacement, finite_difference.displacement, rtol=0, atol=1e-12)


def test_constant_mass_option_matches_general_runge_kutta_with_single_state_calls():
    system, modes = _three_dof([1.0, 3.0, 20.0])
    recorder = CallRecorder(system)
    arguments = dict(initial_time=0.0, initial_displacement=modes @ [1.0, 0.5, 0.1], initial_velocity=np.zeros(3),
                     step=0.01, step_count=200)
    general = march(system, solver=ClassicalRungeKutta4(), **arguments)
    constant = march(recorder, solver=ClassicalRungeKutta4(mass_matrix_is_constant=True), **arguments)
    np.testing.assert_allclose(constant.displacement, general.displacement, rtol=0, atol=1e-13)
    assert recorder.batch_sizes[3:].count(1) == 4 * 200


def test_modified_newton_reuses_iteration_matrix_on_linear_system():
    """Constant coefficients: the first iteration matrix stays exact, so no refresh and two iterations per step."""
    system, modes = _three_dof([1.0, 3.0, 300.0])
    history = march(
        system, initial_time=0.0, initial_displacement=modes @ [1.0, 0.5, 0.01], initial_velocity=np.zeros(3),
        step=0.01, step_count=500, solver=GeneralizedAlpha(spectral_radius_at_infinity=0.5),
    )
    assert history.counters.iteration_matrix_factorizations == 1
    assert history.counters.newton_iterations == 2 * 500


def test_invalid_options_raise_simulation_error():
    with pytest.raises(SimulationError, match="spectral_radius_at_infinity"):
        GeneralizedAlpha(spectral_radius_at_infinity=1.5)
    with pytest.raises(SimulationError, match="relative_tolerance"):
        NewtonOptions(relative_tolerance=0.0)
    with pytest.raises(SimulationError, match="shape"):
        march(Duffing(), initial_time=0.0, initial_displacement=[1.0, 2.0], initial_velocity=[0.0], step=0.1,
              step_count=3, solver=ClassicalRungeKutta4())
