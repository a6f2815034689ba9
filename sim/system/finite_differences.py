"""The one finite-difference rule for the Jacobians of a residual R(t, q, qdot, qddot), for models without exact ones.

K = dR/dq and C = dR/dqdot are central differences, column j of K = (R(q + h_j e_j) - R(q - h_j e_j)) / (2 h_j),
with h_j = 1e-6 max(|x_j|, s_j), s_j a characteristic size of the coordinate (the rotor radius for the models'
translations, Omega times that for their rates; 1 in SI units where no scale is given): truncation error
~ (h / curvature length)^2, rounding ~ eps / h ~ 2e-10 relative. The step is smaller than the eps^(1/3) that balances
the two for unit curvature because the elastic blade's moderate-deflection terms curve the residual strongly (with
eps^(1/3) steps its modal stiffness differs from the linear finite-element one by 6e-10 of K, with 1e-6 below 1e-10:
tests/sim/test_elastic_offsets.py). M = dR/dqddot is a one-sided difference with the perturbation of
``acceleration_perturbation``, exact up to rounding because R is linear in qddot. All 5 n + 1 states of every time go
to the residual in one batched call.
"""

from __future__ import annotations

import math

import numpy as np

#: Relative finite-difference step (module docstring).
DIFFERENCE_STEP_RELATIVE = 1e-6


def central_difference_points(values: np.ndarray, scales=1.0) -> tuple[np.ndarray, np.ndarray]:
    """x_j +- 1e-6 max(|x_j|, s_j): the perturbed values (their difference is the exact divisor)."""
    steps = DIFFERENCE_STEP_RELATIVE * np.maximum(np.abs(values), scales)
    return values + steps, values - steps


def acceleration_perturbation(acceleration_scale: float) -> float:
    """Perturbation of qddot for a finite-difference mass matrix: the power of two at or above max(1, scale).

    Because R is linear in qddot, the difference quotient has no truncation error, and its rounding error is
    eps |R| / da ~ eps |M qddot| / da: a perturbation at least as large as the acceleration (in SI units, with 1 as the
    floor) makes the mass matrix exact to a few eps relative. A power of two makes da and the division exact.
    """
    return 2.0 ** math.ceil(math.log2(max(1.0, acceleration_scale)))


def difference_jacobians(residual, times, displacement, velocity, acceleration, *, scales=1.0, rate_scales=1.0):
    """(K, C, M), each (T, n, n), at the (T,) ``times`` and states (T, n) by the rule of the module docstring, from one
    call ``residual(t, q, qdot, qddot)`` on T (5 n + 1) rows; also the number of rows evaluated. ``scales`` and
    ``rate_scales`` (n,) (or scalars): the coordinates' and their rates' characteristic sizes s_j."""
    times = np.atleast_1d(np.asarray(times, dtype=float))
    count = len(times)
    q0 = np.broadcast_to(np.asarray(displacement, dtype=float), (count, np.shape(displacement)[-1]))
    v0 = np.broadcast_to(np.asarray(velocity, dtype=float), q0.shape)
    a0 = np.broadcast_to(np.asarray(acceleration, dtype=float), q0.shape)
    n = q0.shape[1]
    blocks = 5 * n + 1
    q = np.repeat(q0[:, None], blocks, axis=1)
    v = np.repeat(v0[:, None], blocks, axis=1)
    a = np.repeat(a0[:, None], blocks, axis=1)
    plus_q, minus_q = central_difference_points(q0, scales)
    plus_v, minus_v = central_difference_points(v0, rate_scales)
    step_a = np.array([acceleration_perturbation(float(np.max(np.abs(row), initial=0.0))) for row in a0])
    diagonal = np.arange(n)
    q[:, 1 + diagonal, diagonal] = plus_q
    q[:, 1 + n + diagonal, diagonal] = minus_q
    v[:, 1 + 2 * n + diagonal, diagonal] = plus_v
    v[:, 1 + 3 * n + diagonal, diagonal] = minus_v
    a[:, 1 + 4 * n + diagonal, diagonal] += step_a[:, None]
    row_times = times[0] if count == 1 else np.repeat(times, blocks)  # one time: a scalar, as the solvers pass it
    values = np.asarray(residual(row_times, q.reshape(-1, n), v.reshape(-1, n), a.reshape(-1, n)),
                        dtype=float).reshape(count, blocks, n)
    stiffness = np.swapaxes((values[:, 1:1 + n] - values[:, 1 + n:1 + 2 * n]) / (plus_q - minus_q)[:, :, None], 1, 2)
    damping = np.swapaxes((values[:, 1 + 2 * n:1 + 3 * n] - values[:, 1 + 3 * n:1 + 4 * n])
                          / (plus_v - minus_v)[:, :, None], 1, 2)
    mass = np.swapaxes((values[:, 1 + 4 * n:] - values[:, :1]) / step_a[:, None, None], 1, 2)
    return stiffness, damping, mass, count * blocks
