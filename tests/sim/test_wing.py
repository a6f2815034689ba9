"""Condensed cantilever wing: closed-form static deflections, the textbook one-element frequency, strip aerodynamics."""

import dataclasses

import numpy as np
import pytest
from scipy.linalg import eig, eigh

from sim.config import load_config
from sim.structure.wing import CondensedWing, modal_damping_matrix, rigid_body_mass_matrix


@pytest.fixture(scope="module")
def wing_parameters():
    return load_config().parameters.wing


def test_static_tip_deflections_match_beam_theory(wing_parameters):
    """Cantilever with a tip load: deflection F L^3 / 3EI, slope F L^2 / 2EI; tip torque: twist T L / GJ
    (e.g. Timoshenko & Gere, Mechanics of Materials, Table of beam deflections)."""
    wing = CondensedWing.from_parameters(wing_parameters)
    L = wing_parameters.semispan
    EIb, EIc, GJ = (wing_parameters.beam_bending_stiffness, wing_parameters.chord_bending_stiffness,
                    wing_parameters.torsional_stiffness)
    force = 1000.0
    # vertical tip force (+z): z_h = F L^3/3EI_b, slope w' = -phi_h = F L^2 / 2EI_b
    u = np.linalg.solve(wing.stiffness, [0, 0, force, 0, 0, 0])
    assert u[2] == pytest.approx(force * L**3 / (3 * EIb), rel=1e-12)
    assert -u[4] == pytest.approx(force * L**2 / (2 * EIb), rel=1e-12)
    # forward tip force (-x): v = -x_h = F L^3 / 3EI_c, v' = zeta_h = F L^2 / 2EI_c
    u = np.linalg.solve(wing.stiffness, [-force, 0, 0, 0, 0, 0])
    assert -u[0] == pytest.approx(force * L**3 / (3 * EIc), rel=1e-12)
    assert u[5] == pytest.approx(force * L**2 / (2 * EIc), rel=1e-12)
    # nose-up torque about +y: phi = -alpha_h = T L / GJ (generalised force on alpha_h is -T)
    u = np.linalg.solve(wing.stiffness, [0, 0, 0, -force, 0, 0])
    assert -u[3] == pytest.approx(force * L / GJ, rel=1e-12)


def test_one_element_cantilever_frequency_is_the_textbook_value(wing_parameters):
    """One cubic Hermite element with consistent mass: omega_1 = 3.533 sqrt(EI / m L^4) against the exact 3.516
    (Cook, Malkus & Plesha, Concepts and Applications of FEA, 3rd ed., sec. 13.2 example)."""
    wing = CondensedWing.from_parameters(wing_parameters)
    beam = [2, 4]
    values = eigh(wing.stiffness[np.ix_(beam, beam)], wing.mass[np.ix_(beam, beam)], eigvals_only=True)
    m, L, EI = wing_parameters.mass_per_length, wing_parameters.semispan, wing_parameters.beam_bending_stiffness
    assert np.sqrt(values[0]) / np.sqrt(EI / (m * L**4)) == pytest.approx(3.533, abs=5e-4)


def test_strip_aerodynamics_closed_form(wing_parameters):
    """Torsion: K = -q c a e int xi^2 dy = -q c a e L / 3; plunge damping at the tip:
    C = (q c a / V) int N3^2 dy = (13/35) L q c a / V."""
    wing = CondensedWing.from_parameters(wing_parameters)
    speed, density = 150.0, 1.2
    stiffness, damping = wing.aerodynamic_matrices(speed, density, 1.0)
    q = 0.5 * density * speed**2
    L, c, a = wing_parameters.semispan, wing_parameters.chord, wing_parameters.lift_curve_slope
    e = wing_parameters.aerodynamic_centre_forward_of_elastic_axis
    assert stiffness[3, 3] == pytest.approx(-q * c * a * e * L / 3, rel=1e-12)
    assert damping[2, 2] == pytest.approx(13 / 35 * L * q * c * a / speed, rel=1e-12)
    off = CondensedWing.from_parameters(dataclasses.replace(wing_parameters, aerodynamics=False))
    assert not np.any(off.aerodynamic_matrices(speed, density, 1.0)[0])


def test_modal_damping_gives_half_the_loss_factor_in_every_mode(wing_parameters):
    wing = CondensedWing.from_parameters(wing_parameters)
    mass = wing.mass + rigid_body_mass_matrix(500.0, np.array([-1.3, 0.0, 0.0]), np.diag([80.0, 900.0, 700.0]))
    damping, omega = modal_damping_matrix(mass, wing.stiffness, 0.02)
    n = 6
    A = np.block([[np.zeros((n, n)), np.eye(n)], [-np.linalg.solve(mass, wing.stiffness), -np.linalg.solve(mass, damping)]])
    s = eig(A, right=False)
    s = s[s.imag > 0]
    zeta = -s.real / np.abs(s)
    assert np.allclose(zeta, 0.01, atol=1e-12)
    assert np.allclose(np.sort(np.abs(s)), np.sort(omega), rtol=1e-10)


def test_rigid_body_mass_matrix_kinetic_energy():
    """T = 1/2 m |v_c|^2 + 1/2 w.I_c w for v_c = v_tip + w x r, w = (-phi', -alpha', zeta')."""
    rng = np.random.default_rng(3)
    r = np.array([-1.2, 0.3, 0.1])
    inertia = np.diag([50.0, 300.0, 250.0])
    M = rigid_body_mass_matrix(40.0, r, inertia)
    for _ in range(5):
        qd = rng.normal(size=6)
        w = np.array([-qd[4], -qd[3], qd[5]])
        vc = qd[:3] + np.cross(w, r)
        energy = 0.5 * 40.0 * vc @ vc + 0.5 * w @ inertia @ w
        assert 0.5 * qd @ M @ qd == pytest.approx(energy, rel=1e-12)
