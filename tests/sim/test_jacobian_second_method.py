"""The linearisation's Jacobians (``sim.solvers.linearization.jacobians``: the rigid-blade model's exact ones, automatic
differentiation of the compiled residual; the elastic-blade model's by the one finite-difference rule,
``sim.system.finite_differences``: M one-sided, C and K central with steps 1e-6 x coordinate scale) against second,
independent methods, for both blade models at the lambda = 0.8 windmill trim and in vacuum:

- M against the Hessian of the kinetic energy with respect to qdot (Lagrange: R = d/dt dT/dqdot - dT/dq + ..., so
  dR/dqddot = d2T/dqdot2; Meirovitch, Methods of Analytical Dynamics, 1970, Lagrange's equations), T from ``mechanical_energy``;
- K and C against Richardson-extrapolated central differences of the residual with another step family (1e-3 x
  scale, halved twice); the residual is not complex-safe (arctan2, interpolation of the lag table), so no complex step;
- the structure of C in vacuum: symmetric part = explicit structural damping + dM/dt, skew part gyroscopic.

Matrix differences are measured row by row in scaled coordinates (rows and columns times the coordinate scale: the
rotor radius for translations, 1 for angles and modal coordinates), relative to the largest entry of the row, so that
rows in N and N m, and columns in m and rad, are compared alike.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from sim.config import load_config
from sim.system.finite_differences import DIFFERENCE_STEP_RELATIVE
from sim.solvers.linearization import jacobians, model_scales
from sim.system.models import build_model
from sim.solvers.trim import trim_windmill

MODELS = ("rigid", "elastic")
INFLOW_RATIO = 0.8
EPSILON = np.finfo(float).eps


@pytest.fixture(scope="module")
def parameters():
    return load_config().parameters


@pytest.fixture(scope="module")
def trims(parameters):
    return {name: trim_windmill(build_model(parameters, name), INFLOW_RATIO) for name in MODELS}


def _vacuum(parameters, trim):
    """The same system at the trim's operating point without airloads (rotor and wing)."""
    return type(trim.model)(parameters, trim.model.operating_point, vacuum=True)


def _times(model):
    period = 2.0 * math.pi / model.parameters.rotor.rotational_speed
    return (0.0, 0.37 * period)  # blade 1 up, and a generic azimuth


def _scaled(matrix, scales):
    """A_ij s_i s_j: the matrix in scaled coordinates (entries in energy units, J)."""
    return matrix * scales[:, None] * scales[None, :]


def _excess(approximation, reference, scales, relative, absolute):
    """max_ij |A - B|_ij / (relative max_k |B_ik| + absolute) in scaled coordinates: < 1 when A equals B to
    ``relative`` of the largest entry of each row plus ``absolute`` [J] (the round-off floor)."""
    a, b = _scaled(approximation, scales), _scaled(reference, scales)
    rows = np.abs(b).max(axis=1, keepdims=True)
    return float(np.max(np.abs(a - b) / (relative * rows + absolute)))


def _round_off(model, time, displacement, step_fraction):
    """Round-off floor [J] of a central difference with steps ``step_fraction`` x scale: eps x (internal generalised
    forces x scale) / step_fraction, the internal forces (centrifugal, of the spinning rotor) ~ the kinetic energy E
    over the scale; 10 eps E / step_fraction."""
    energy = float(model.mechanical_energy(time, displacement, np.zeros(model.dimension)))
    return 10.0 * EPSILON * energy / step_fraction


def _central_differences(model, time, displacement, which, steps):
    """(dR/dq or dR/dqdot)[i, j] by central differences with the steps ``steps`` (one per coordinate), qdot = qddot = 0."""
    n = model.dimension
    q = np.repeat(np.asarray(displacement, dtype=float)[None], 2 * n, axis=0)
    qd = np.zeros((2 * n, n))
    target = q if which == "displacement" else qd
    target[:n] += np.diag(steps)
    target[n:] -= np.diag(steps)
    residual = model.residual(np.full(2 * n, time), q, qd, np.zeros((2 * n, n)))
    return ((residual[:n] - residual[n:]) / (2.0 * steps[:, None])).T


def _kinetic_energy_hessian(model, time, displacement, step):
    """d2E/dqdot_i dqdot_j by the four-point central formula (exact for E quadratic in qdot, up to round-off)."""
    n = model.dimension
    eye = np.eye(n) * step
    signs = ((1.0, 1.0), (1.0, -1.0), (-1.0, 1.0), (-1.0, -1.0))
    velocity = np.array([si * eye[i] + sj * eye[j] for i in range(n) for j in range(n) for si, sj in signs])
    q = np.repeat(np.asarray(displacement, dtype=float)[None], len(velocity), axis=0)
    energy = model.mechanical_energy(np.full(len(velocity), time), q, velocity).reshape(n, n, 4)
    return (energy[..., 0] - energy[..., 1] - energy[..., 2] + energy[..., 3]) / (4.0 * step * step)


@pytest.mark.parametrize("name", MODELS)
def test_mass_matrix_is_the_hessian_of_the_kinetic_energy(parameters, trims, name):
    """In vacuum the residual's qddot terms are inertial only, R = d/dt dT/dqdot - dT/dq + K_s q + C_s qdot, and
    dR/dqddot = d2T/dqdot2 (Meirovitch, Methods of Analytical Dynamics, Lagrange's equations: T = T2 + T1 + T0 for a rheonomic system,
    the spinning rotor; M = d2T2/dqdot2 symmetric positive definite). ``mechanical_energy`` is T plus the strain
    energy 1/2 q^T K q, whose qdot-Hessian is zero. At the trimmed state q* (elastic: blade modal deflections; rigid:
    coning) and two azimuths: T is quadratic in qdot, so the four-point second difference with the step h = 1 (m/s,
    rad/s, modal rate) is exact but for round-off, ~ eps E / h^2 per evaluation with E the energy of the spinning
    rotor (~6e5 J): bound 64 eps E / h^2 (about 1e-8; measured <= 6e-10 against entries up to 1.8e3). M is symmetric
    to 1e-12 of its largest entry and positive definite (air adds the blade sections' apparent mass to dR/dqddot, which
    is not part of T; hence the vacuum)."""
    trim = trims[name]
    model = _vacuum(parameters, trim)
    step = 1.0
    for time in _times(model):
        mass = jacobians(model, np.array([time]), trim.displacement)[0][0]
        hessian = _kinetic_energy_hessian(model, time, trim.displacement, step)
        energy = float(model.mechanical_energy(time, trim.displacement, np.zeros(model.dimension)))
        assert np.max(np.abs(mass - hessian)) < 64.0 * EPSILON * energy / step**2
        assert np.max(np.abs(mass - mass.T)) < 1e-12 * np.abs(mass).max()
        assert np.linalg.eigvalsh(0.5 * (mass + mass.T)).min() > 0.0


@pytest.mark.parametrize("name", MODELS)
def test_mass_matrix_is_exact_because_the_residual_is_linear_in_the_acceleration(parameters, trims, name):
    """M = dR/dqddot (exact for the rigid model, a one-sided difference for the elastic one, correct because R is
    linear in qddot: inertia, apparent mass). Checked with air at the windmill trim: central differences with the steps 1 and 1/4 (x Omega^2 x
    coordinate scale) give the same matrix as ``jacobians`` to round-off (row-scaled 1e-9; a quadratic qddot term
    would show as a difference between the step sizes)."""
    trim = trims[name]
    model = trim.model
    n = model.dimension
    scales = model_scales(model)
    omega = model.parameters.rotor.rotational_speed
    for time in _times(model):
        mass = jacobians(model, np.array([time]), trim.displacement)[0][0]
        for factor in (1.0, 0.25):
            steps = factor * omega**2 * scales
            q = np.repeat(trim.displacement[None], 2 * n, axis=0)
            qdd = np.zeros((2 * n, n))
            qdd[:n] += np.diag(steps)
            qdd[n:] -= np.diag(steps)
            residual = model.residual(np.full(2 * n, time), q, np.zeros((2 * n, n)), qdd)
            central = ((residual[:n] - residual[n:]) / (2.0 * steps[:, None])).T
            floor = _round_off(model, time, trim.displacement, factor * omega**2)
            assert _excess(mass, central, scales, 1e-9, floor) < 1.0


@pytest.mark.parametrize("vacuum", [False, True], ids=["air", "vacuum"])
@pytest.mark.parametrize("name", MODELS)
def test_stiffness_and_damping_against_richardson_extrapolation(parameters, trims, name, vacuum):
    """K = dR/dq and C = dR/dqdot at the windmill trim (with air, and the same state in vacuum), two azimuths, against
    central differences D(h) with steps h = 1e-3 x scale (x Omega for rates), h/2 and h/4. Differences are bounded by
    a relative part (of the largest entry of the row, scaled coordinates) plus the round-off floor 10 eps E / step
    (E the kinetic energy of the spinning rotor, ~6e5 J; internal generalised forces ~ E / scale; this floor governs
    entries that vanish physically, e.g. the rotor-azimuth row of K in vacuum):
    - where R is not polynomial in the coordinate (K; C with air), the truncation error of a central difference is
      c h^2 + O(h^4): the differences D(h) - D(h/2) and D(h/2) - D(h/4) are in the ratio 4 (within [3.9, 4.1],
      measured 4.00); Richardson extrapolation (4 D(h/2) - D(h)) / 3 removes the h^2 term, its O(h^4) remainder is
      the difference between the extrapolations from (h, h/2) and (h/2, h/4): below 1e-8 (measured <= 3e-11);
    - in vacuum R is quadratic in qdot (Lagrange's equations of a kinetic energy quadratic in qdot; Meirovitch),
      so a central difference in qdot is exact at any step: D(h) = D(h/4) to round-off (relative 1e-9);
    - ``jacobians``: exact (rigid) or central differences with steps s = 1e-6 x scale (elastic): truncation error
      (s / (h/4))^2 = 1.6e-5 times that of D(h/4) (~8e-8, so ~1e-12); its round-off is the floor with the step
      1e-6; bound 1e-7 relative against the extrapolation from (h/2, h/4) (measured <= 6.3e-9)."""
    trim = trims[name]
    model = _vacuum(parameters, trim) if vacuum else trim.model
    scales = model_scales(model)
    omega = model.parameters.rotor.rotational_speed
    fraction = 1e-3
    for time in _times(model):
        _, damping, stiffness, _ = jacobians(model, np.array([time]), trim.displacement)
        package_floor = _round_off(model, time, trim.displacement, DIFFERENCE_STEP_RELATIVE)
        floor = _round_off(model, time, trim.displacement, fraction / 4.0)
        for which, package, base in (("displacement", stiffness[0], fraction * scales),
                                     ("velocity", damping[0], fraction * scales * omega)):
            d = [_central_differences(model, time, trim.displacement, which, base / 2**k) for k in range(3)]
            if vacuum and which == "velocity":
                assert _excess(d[0], d[2], scales, 1e-9, floor) < 1.0
                reference = d[2]
            else:
                ratio = np.abs(_scaled(d[0] - d[1], scales)).max() / np.abs(_scaled(d[1] - d[2], scales)).max()
                assert 3.9 < ratio < 4.1, (which, ratio)
                coarse = (4.0 * d[1] - d[0]) / 3.0
                reference = (4.0 * d[2] - d[1]) / 3.0
                assert _excess(coarse, reference, scales, 1e-8, floor) < 1.0, which
            assert _excess(package, reference, scales, 1e-7, package_floor) < 1.0, which


@pytest.mark.parametrize("name", MODELS)
def test_vacuum_damping_is_structural_plus_mass_rate_plus_gyroscopic(parameters, trims, name):
    """Vacuum, qdot = 0: with T = 1/2 qdot^T M(q, t) qdot + f(q, t)^T qdot + T0(q, t) (Meirovitch, Methods of
    Analytical Dynamics, Lagrange's equations), d/dt dT/dqdot - dT/dq gives
        C = dR/dqdot = C_s + dM/dt + G,   G = df/dq - (df/dq)^T  (gyroscopic, skew-symmetric),
    so the symmetric part of C - C_s is dM/dt, not zero: the mass matrix of the two-bladed rotor on the wing varies
    at 2/rev around the revolution (here |dM/dt| reaches ~70 % of the largest damping entry, so "C - C_s is skew" alone
    would be false). C_s is the model's explicit structural damping (``linear_damping``: wing modal damping, blade lag
    or modal damping, hub springs' dampers; in vacuum no aerodynamic damping). dM/dt from the package's M at t +- dt,
    Richardson-extrapolated over dt = 1e-5 s and 5e-6 s (remainder O(dt^4), ~1e-11 of M' at 2/rev; round-off
    eps |M| / dt ~ 1e-7 absolute): 1/2 (C + C^T) - C_s = dM/dt to 1e-7 of the largest entry of C (measured <= 5e-10)."""
    trim = trims[name]
    model = _vacuum(parameters, trim)
    q = trim.displacement
    time = _times(model)[1]
    _, damping, _, _ = jacobians(model, np.array([time]), q)
    damping = damping[0]

    def mass_rate(dt):
        masses = jacobians(model, np.array([time + dt, time - dt]), q)[0]
        return (masses[0] - masses[1]) / (2.0 * dt)

    rate = (4.0 * mass_rate(0.5e-5) - mass_rate(1e-5)) / 3.0
    symmetric = 0.5 * (damping + damping.T) - model.linear_damping
    scale = np.abs(damping).max()
    assert np.max(np.abs(symmetric - rate)) < 1e-7 * scale
    assert np.abs(rate).max() > 0.1 * scale  # the time-varying inertia is a large part of C
    gyroscopic = 0.5 * (damping - damping.T)
    assert np.abs(gyroscopic).max() > 0.1 * scale  # Coriolis coupling of the spinning rotor
