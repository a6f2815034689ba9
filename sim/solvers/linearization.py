"""Linearisation of the residual about the trim state: periodic M(psi), C(psi), K(psi) and A(psi).

    M = dR/dqddot,  C = dR/dqdot,  K = dR/dq   at (t_k, q*, 0, 0), t_k = k T / N over one revolution T = 2 pi / Omega,

from the Jacobians of the same residual the time integrator marches (no second, hand-linearised copy of the
equations): exact ones where the residual is compiled (automatic differentiation, ``sim.system.compiled_residual``), else
the one finite-difference rule of ``sim.system.finite_differences``. The first-order system x = (q - q*, qdot),

    x' = A(t) x,   A = [[0, I], [-M^-1 K, -M^-1 C]],

is sampled at the N azimuths and represented by its trigonometric interpolant (``ident.PeriodicMatrix``); for a
two-bladed rotor in axial flight the coefficients are trigonometric polynomials of low degree in psi, so a modest N
represents them exactly (checked by ``interpolation_error``).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

DEFAULT_AZIMUTH_SAMPLES = 16


@dataclass(frozen=True, eq=False)
class PeriodicLinearSystem:
    """Periodic second-order matrices at ``times`` (one revolution) and the first-order A(t) samples."""

    times: np.ndarray
    period: float
    mass: np.ndarray  # (N, n, n)
    damping: np.ndarray
    stiffness: np.ndarray
    state_matrices: np.ndarray  # (N, 2n, 2n)
    trim_displacement: np.ndarray
    residual_evaluations: int
    passages: int = 1
    """Blade passages whose symmetry filled the samples (``usable_passages``): M(t + T/N) = S M(t) S^T, the same for
    C, K and, with diag(S, S), for A."""
    passage_symmetry: np.ndarray | None = None
    """S (n, n), the model's ``blade_passage_symmetry``, where ``passages`` > 1."""

    @property
    def state_passage_symmetry(self) -> np.ndarray | None:
        """diag(S, S) (2n, 2n): A(t + T/N) = diag(S, S) A(t) diag(S, S)^T; None where ``passages`` is 1."""
        if self.passage_symmetry is None:
            return None
        return np.kron(np.eye(2), self.passage_symmetry)


def linearize(model, trim_displacement: np.ndarray, *, azimuth_samples: int = DEFAULT_AZIMUTH_SAMPLES,
              period_fraction: float = 1.0) -> PeriodicLinearSystem:
    """Sample M, C, K and A over ``period_fraction`` of a revolution (1: the full revolution) at ``azimuth_samples``."""
    omega = model.parameters.rotor.rotational_speed
    period = period_fraction * 2.0 * math.pi / omega
    times = np.arange(azimuth_samples) * period / azimuth_samples
    passages = usable_passages(model, trim_displacement, azimuth_samples, period_fraction)
    per_passage = azimuth_samples // passages
    mass, damping, stiffness, count = jacobians(model, times[:per_passage], trim_displacement)
    symmetry = None
    if passages > 1:
        # M(t + j T/N_b) = S^j M(t) S^-j (blade-passage symmetry, S orthogonal), the same for C and K
        symmetry = model.blade_passage_symmetry()
        power = np.eye(model.dimension)
        blocks = [(mass, damping, stiffness)]
        for _ in range(1, passages):
            power = symmetry @ power
            blocks.append(tuple(power @ x @ power.T for x in (mass, damping, stiffness)))
        mass, damping, stiffness = (np.concatenate([b[i] for b in blocks]) for i in range(3))
    n = model.dimension
    state = np.zeros((azimuth_samples, 2 * n, 2 * n))
    state[:, :n, n:] = np.eye(n)
    state[:, n:, :n] = -np.linalg.solve(mass, stiffness)
    state[:, n:, n:] = -np.linalg.solve(mass, damping)
    return PeriodicLinearSystem(times, period, mass, damping, stiffness, state, np.asarray(trim_displacement), count,
                                passages, symmetry)


def usable_passages(model, trim_displacement, azimuth_samples: int, period_fraction: float) -> int:
    """Blade passages per revolution whose symmetry may fill the samples: N_b when the samples divide evenly and the
    trim state is itself symmetric (S q* = q*, S the model's ``blade_passage_symmetry``); 1 otherwise."""
    blades = model.blade_count
    if period_fraction != 1.0 or blades < 2 or azimuth_samples % blades:
        return 1
    q = np.asarray(trim_displacement, dtype=float)
    if np.max(np.abs(model.blade_passage_symmetry() @ q - q)) > 1e-9 * max(1.0, np.max(np.abs(q))):
        return 1
    return blades


def jacobians(model, times: np.ndarray, displacement: np.ndarray, velocity=None, acceleration=None):
    """dR/dqddot, dR/dqdot, dR/dq at each time (arrays (N, n, n)) from the model's ``jacobians`` (exact for a
    compiled residual, else the one finite-difference rule of ``sim.system.finite_differences``), and the number of states
    evaluated."""
    n = model.dimension
    times = np.atleast_1d(np.asarray(times, dtype=float))
    count = len(times)
    q = np.broadcast_to(np.asarray(displacement, dtype=float), (count, n))
    qd = np.zeros((count, n)) if velocity is None else np.broadcast_to(np.asarray(velocity, dtype=float), (count, n))
    qdd = (np.zeros((count, n)) if acceleration is None
           else np.broadcast_to(np.asarray(acceleration, dtype=float), (count, n)))
    stiffness, damping, mass = model.jacobians(times, q, qd, qdd)
    return mass, damping, stiffness, count * model.residual_evaluations_per_jacobian


def model_scales(model) -> np.ndarray:
    """A characteristic size of each coordinate: the rotor radius for translations [m], 1 for angles [rad]."""
    radius = model.parameters.rotor.radius
    return np.array([radius if dof.unit == "m" else 1.0 for dof in model.layout.dofs])


class LinearizedSystem:
    """The linearised periodic system as a marchable residual (same contract as the models):

        R_lin(t, q, qdot, qddot) = M(t) qddot + C(t) qdot + K(t) (q - q*) + R(t, q*, 0, 0)

    with M, C, K the trigonometric interpolants of the sampled Jacobians; the last term keeps the steady loads of the
    trim state (e.g. the steady rotor thrust on the wing), so that R_lin and R agree to first order about q*.
    Used to compare a small-amplitude nonlinear response with the linear one and as a speed reference.
    """

    def __init__(self, model, trim_displacement: np.ndarray, *, azimuth_samples: int = DEFAULT_AZIMUTH_SAMPLES):
        from ident.periodic_matrix import PeriodicMatrix

        system = linearize(model, trim_displacement, azimuth_samples=azimuth_samples)
        n = model.dimension
        self.dimension = n
        self.trim_displacement = np.asarray(trim_displacement, dtype=float)
        base = model.residual(system.times, np.repeat(self.trim_displacement[None], azimuth_samples, 0),
                              np.zeros((azimuth_samples, n)), np.zeros((azimuth_samples, n)))
        stacked = np.concatenate([system.mass, system.damping, system.stiffness, base[:, :, None]], axis=2)
        # PeriodicMatrix interpolates square matrices: the (n, 3n + 1) block sits in the first n rows of a square one
        square = np.zeros((azimuth_samples, 3 * n + 1, 3 * n + 1))
        square[:, :n, :] = stacked
        self._matrices = PeriodicMatrix.from_samples(square, system.period)
        self.system = system

    def residual(self, time, displacement, velocity, acceleration):
        n = self.dimension
        times = np.atleast_1d(np.asarray(time, dtype=float))
        unique = np.unique(times)
        matrices = self._matrices.evaluate(unique)[:, :n, :]  # (u, n, 3n + 1)
        index = np.searchsorted(unique, times)
        q = np.atleast_2d(displacement) - self.trim_displacement
        qd, qdd = np.atleast_2d(velocity), np.atleast_2d(acceleration)
        batch = q.shape[0]
        chosen = matrices[index if len(index) == batch else np.zeros(batch, dtype=int)]
        stacked = np.concatenate([qdd, qd, q, np.ones((batch, 1))], axis=1)
        result = np.einsum("bij,bj->bi", chosen, stacked)
        return result[0] if np.ndim(displacement) == 1 else result
