"""Rigid-blade model: kinematics against finite differences, energy structure, in-vacuo frequencies in closed form."""

import math

import numpy as np
import pytest
from scipy.linalg import eig

from sim.config import load_config
from sim.solvers.linearization import jacobians
from sim.system.operating_point import OperatingPoint
from sim.system.rigid_blade_model import RigidBladeModel


def _model(overrides=None, vacuum=False, inflow=0.7, collective=0.6):
    parameters = load_config(overrides=overrides).parameters
    return RigidBladeModel(parameters, OperatingPoint(inflow, collective, 0.3), vacuum=vacuum)


def _state(model, seed=0, scale=0.2):
    rng = np.random.default_rng(seed)
    n = model.dimension
    return rng.normal(size=n) * scale, rng.normal(size=n), rng.normal(size=n) * 20.0


def test_jets_give_the_time_derivatives_of_positions():
    """Velocity and acceleration of blade points from the jets equal central differences of the position along
    q(t) = q + qd t + qdd t^2 / 2 (second-order accurate, h = 1e-4)."""
    model = _model()
    q, qd, qdd = _state(model)
    t0, h = 0.013, 1e-4

    def hinge_and_axis(t):
        tau = t - t0
        path = q + qd * tau + 0.5 * qdd * tau**2
        kin = model._kinematics(np.array([t]), path[None], np.zeros((1, model.dimension)), np.zeros((1, model.dimension)))
        return np.concatenate([kin.axis[0, 0].ravel(), kin.pylon_centre[0, 0]])

    kin = model._kinematics(np.array([t0]), q[None], qd[None], qdd[None])
    velocity = np.concatenate([kin.axis[1, 0].ravel(), kin.pylon_centre[1, 0]])
    acceleration = np.concatenate([kin.axis[2, 0].ravel(), kin.pylon_centre[2, 0]])
    fd_velocity = (hinge_and_axis(t0 + h) - hinge_and_axis(t0 - h)) / (2 * h)
    fd_acceleration = (hinge_and_axis(t0 + h) - 2 * hinge_and_axis(t0) + hinge_and_axis(t0 - h)) / h**2
    assert np.allclose(velocity, fd_velocity, atol=1e-6 * np.abs(velocity).max())
    assert np.allclose(acceleration, fd_acceleration, atol=1e-4 * np.abs(acceleration).max())


def test_geometric_partial_velocities_equal_finite_differences_of_positions():
    """dr/dq_i from joint axes (a x (p - o)) against central differences of the positions, every DOF."""
    model = _model(overrides={"rigid_blade": {"hinge_offset": "0.5 ft"}})
    q, _, _ = _state(model, seed=1)
    n = model.dimension
    zeros = np.zeros((1, n))
    kin = model._kinematics(np.array([0.02]), q[None], zeros, zeros)
    h = 1e-6
    for i in range(n):
        e = np.zeros(n)
        e[i] = h
        plus = model._kinematics(np.array([0.02]), (q + e)[None], zeros, zeros)
        minus = model._kinematics(np.array([0.02]), (q - e)[None], zeros, zeros)
        for name in ("hinge", "axis", "pylon_centre"):
            fd = (getattr(plus, name)[0, 0] - getattr(minus, name)[0, 0]) / (2 * h)
            analytic = getattr(kin, f"{name}_partial" if name != "pylon_centre" else "pylon_partial")[0, i]
            assert np.allclose(analytic, fd, atol=1e-8), (name, model.layout.names[i])


def test_mass_matrix_is_symmetric_positive_definite():
    """M = dR/dqddot = sum dm (dr/dq)^T (dr/dq) must be symmetric positive definite at any state (kinetic energy)."""
    model = _model(vacuum=True)
    q, _, _ = _state(model, seed=2, scale=0.05)
    mass, damping, stiffness, _ = jacobians(model, np.array([0.0, 0.01]), q)
    for m in mass:
        assert np.allclose(m, m.T, atol=1e-9 * np.abs(m).max())
        assert np.linalg.eigvalsh(0.5 * (m + m.T)).min() > 0


def _vacuum_rotor_frequencies(overrides, collective):
    """In-vacuo rotating frequencies (per rev) of the rotor with the wing clamped (wing rows/columns removed)."""
    base = {"wing": {"beam_stiffness_factor": 1.0}}
    base.update(overrides or {})
    model = RigidBladeModel(load_config(overrides=base).parameters, OperatingPoint(0.0, collective), vacuum=True)
    n = model.dimension
    keep = [i for i, name in enumerate(model.layout.names) if name in ("teeter", "coning", "lag_1", "lag_2")]
    mass, damping, stiffness, _ = jacobians(model, np.array([0.0]), np.zeros(n))
    m, c, k = (x[0][np.ix_(keep, keep)] for x in (mass, damping, stiffness))
    size = len(keep)
    a = np.block([[np.zeros((size, size)), np.eye(size)], [-np.linalg.solve(m, k), -np.linalg.solve(m, c)]])
    s = eig(a, right=False)
    omega = model.parameters.rotor.rotational_speed
    return np.sort(np.abs(s[s.imag >= 0])) / omega, model


def test_in_vacuo_rotor_frequencies_match_the_hinge_spring_closed_forms():
    """Rigid blade on hinges at the centre: coning nu^2 = 1 + K/(I Omega^2) = 1.52^2; teeter nu^2 = 1 + K_T/(N_b I
    Omega^2) = (f nu_beta)^2 (paper eq 39); lag nu^2 = K_zeta/(I Omega^2) = table value (no damping)."""
    zero_damping = {"rigid_blade": {"lag_damping_ratio": 0.0}}
    frequencies, model = _vacuum_rotor_frequencies({**zero_damping, "rotor": {"teeter_frequency_factor": 1.5}},
                                                   math.radians(35.0))
    nu_lag = np.interp(35.0, model.parameters.rigid_blade.lag_table_collective_deg,
                       model.parameters.rigid_blade.lag_table_frequency_per_rev)
    expected = np.sort([1.5 * 1.0, 1.52, nu_lag, nu_lag])
    assert np.allclose(frequencies, expected, rtol=1e-6)


def test_trim_state_is_steady_in_the_rotating_frame():
    """Axial flight, wing undeformed: the windmill trim found at psi = 0 is an equilibrium at every azimuth
    (rotor rows of R vanish), and the rotor torque is zero."""
    from sim.solvers.trim import trim_windmill

    model = _model()
    trim = trim_windmill(model, 0.9)
    n = model.dimension
    rows = list(model.trim_coordinates) + [model.layout.index("rotor_azimuth")]
    times = np.linspace(0.0, 2 * math.pi / 48.0, 7)
    residual = trim.model.residual(times, np.repeat(trim.displacement[None], 7, 0), np.zeros((7, n)), np.zeros((7, n)))
    scale = trim.model.parameters.rotor.rotational_speed**2 * trim.model.blade_flap_inertia_about_hinge
    assert np.max(np.abs(residual[:, rows])) < 1e-8 * scale
    assert abs(trim.torque) < 1e-8 * scale


@pytest.mark.parametrize("overrides", [None, {"rotor": {"blade_count": 3, "hub": "hingeless"}},
                                       {"rotor": {"blade_count": 3, "hub": "gimballed",
                                                  "gimbal_frequency_per_rev": 1.2}}])
def test_blade_passage_symmetry_of_the_residual_and_of_the_linearisation(overrides):
    """Axial flight: after one blade passage T/N_b the system is the same with the blades renumbered (and the teeter
    sign flipped, the gimbal's tilt unchanged): R(t + T/N_b, S q, S qd, S qdd) = S R(t, q, qd, qdd). The
    linearisation that fills the revolution by this symmetry equals the one computed at every azimuth."""
    from sim.solvers.linearization import linearize
    from sim.solvers.trim import trim_windmill

    model = _model(overrides=overrides)
    symmetry = model.blade_passage_symmetry()
    q, qd, qdd = _state(model, seed=4, scale=0.05)
    period = 2 * math.pi / model.parameters.rotor.rotational_speed
    t = 0.011
    before = model.residual(t, q, qd, qdd)
    after = model.residual(t + period / model.blade_count, symmetry @ q, symmetry @ qd, symmetry @ qdd)
    assert np.allclose(after, symmetry @ before, rtol=0, atol=1e-12 * np.abs(before).max())
    trim = trim_windmill(model, 1.1)
    filled = linearize(trim.model, trim.displacement, azimuth_samples=12)
    mass, damping, stiffness, _ = jacobians(trim.model, filled.times, trim.displacement)
    assert np.allclose(filled.stiffness, stiffness, atol=1e-9 * np.abs(stiffness).max())
    assert np.allclose(filled.damping, damping, atol=1e-9 * np.abs(damping).max())
    assert np.allclose(filled.mass, mass, atol=1e-12 * np.abs(mass).max())
