"""Elastic-blade residual with section offsets (mass centre e_g, tension centre e_A) and its steady blade loads.

Sources: Lagrange's equations of the model's own kinetic and strain energies (the residual must be their derivatives:
a consistency check independent of the implementation of the inertial loads), and the linear 15-DOF FE of
``sim.structure.beam_element`` (Hodges & Dowell 1974, NASA TN D-7818), a second, independent derivation of the same terms.
"""

import dataclasses
import math

import numpy as np
import pytest

from sim.config import load_config
from sim.structure.blade_fe_sampling import blade_beam
from sim.system.elastic_blade_model import ElasticBladeModel
from sim.solvers.linearization import jacobians
from sim.parameters import TorsionRestraint
from sim.system.operating_point import OperatingPoint
from sim.structure.rotating_beam import ModeKind

MASS_CENTRE_OFFSET = 0.04  # [m] forward of the elastic axis: 0.075 chord of the 21 in blade (I_c >= m e_g^2 holds)
TENSION_CENTRE_OFFSET = -0.03  # [m] aft


@pytest.fixture(scope="module")
def baseline():
    return load_config().parameters


def with_offsets(parameters, mass_centre: float, tension_centre: float):
    blade = dataclasses.replace(parameters.blade, mass_centre_forward_of_elastic_axis=mass_centre,
                                tension_centre_forward_of_elastic_axis=tension_centre)
    return dataclasses.replace(parameters, blade=blade)


def restrained(parameters, torsion_restraint: TorsionRestraint):
    """``parameters`` with the blade torsion held as ``torsion_restraint`` says (the control-system spring: the
    XV-15's 33,600 ft lb/rad of the baseline file)."""
    elastic = dataclasses.replace(parameters.elastic_blade, torsion_restraint=torsion_restraint)
    return dataclasses.replace(parameters, elastic_blade=elastic)


def _models_with_and_without_offsets(baseline, collective, torsion_restraint=TorsionRestraint.YOKE_FROM_ROOT):
    """The in-vacuo model with the test offsets and the model without them in the same blade modes."""
    baseline = restrained(baseline, torsion_restraint)
    parameters = with_offsets(baseline, MASS_CENTRE_OFFSET, TENSION_CENTRE_OFFSET)
    model = ElasticBladeModel(parameters, OperatingPoint(1.0, collective, 0.0), vacuum=True, blade_damping_ratio=0.0)
    plain = ElasticBladeModel(baseline, OperatingPoint(1.0, collective, 0.0), vacuum=True, blade_damping_ratio=0.0,
                              _basis=model.modal_basis)
    return model, plain


def _lagrange_mismatch(model, q, qd, qdd, coordinates, t0=0.01, h=1e-5, tau=1e-4):
    """residual - (d/dt dT/dqdot - dT/dq + dU/dq + C qdot) on ``coordinates``, by central differences of the
    model's mechanical_energy (T + U) and strain_energy (U)."""
    n = model.dimension
    eye = np.eye(n)

    def kinetic(t, q_, qd_):
        return model.mechanical_energy(t, q_, qd_) - model.strain_energy(q_)

    def momentum(t, q_, qd_):
        return np.array([(kinetic(t, q_, qd_ + h * eye[i]) - kinetic(t, q_, qd_ - h * eye[i])) / (2 * h)
                         for i in coordinates])

    def path(s):
        return q + qd * s + 0.5 * qdd * s * s, qd + qdd * s

    rate = (momentum(t0 + tau, *path(tau)) - momentum(t0 - tau, *path(-tau))) / (2 * tau)
    gradient = np.array([(kinetic(t0, q + h * eye[i], qd) - kinetic(t0, q - h * eye[i], qd)) / (2 * h)
                         for i in coordinates])
    strain = np.array([(model.strain_energy(q + h * eye[i]) - model.strain_energy(q - h * eye[i])) / (2 * h)
                       for i in coordinates])
    lagrange = rate - gradient + strain + (model.linear_damping @ qd)[coordinates]
    return model.residual(t0, q, qd, qdd)[coordinates] - lagrange, lagrange


@pytest.mark.parametrize("torsion_restraint", list(TorsionRestraint))
def test_offset_inertial_and_tension_centre_forces_follow_from_the_energies(baseline, torsion_restraint):
    """All coordinates (wing tip, azimuth, teeter with delta3, blade modes) at a random state: the residual with
    offsets equals Lagrange's equations of its energies, the mass centre at r_e + C d (d exact in the pitch) and the
    tension-centre energy U_A. The offset terms must matter: the same state without offsets differs by far more than
    the finite-difference error. With either torsion restraint (through the yoke, or the control-system spring at
    the pitch bearing with no torsion inboard)."""
    model, plain = _models_with_and_without_offsets(baseline, 0.5, torsion_restraint)
    n = model.dimension
    rng = np.random.default_rng(3)
    q, qd, qdd = rng.normal(size=n) * 0.05, rng.normal(size=n) * 0.5, rng.normal(size=n) * 5.0
    mismatch, lagrange = _lagrange_mismatch(model, q, qd, qdd, np.arange(n))
    offset_part = model.residual(0.01, q, qd, qdd) - plain.residual(0.01, q, qd, qdd)
    error = np.abs(mismatch).max()
    assert error < 2e-4 * np.abs(lagrange).max()
    assert error < 2e-3 * np.abs(offset_part).max()


@pytest.mark.parametrize("torsion_restraint", list(TorsionRestraint))
def test_offset_terms_at_large_blade_deflection(baseline, torsion_restraint):
    """Blade coordinates at a large deflection (tip flap/lag ~0.5 m, torsion ~0.1 rad): the slope terms of d (the
    chord row of eq 8's T_dc, second order in the slopes), the pitch terms and U_A exact in phi stay the derivatives
    of the energies, with either torsion restraint."""
    model, plain = _models_with_and_without_offsets(baseline, 0.8, torsion_restraint)
    n = model.dimension
    rng = np.random.default_rng(5)
    modes = model._shared.mode_indices.ravel()
    q, qd, qdd = np.zeros(n), np.zeros(n), np.zeros(n)
    q[modes] = rng.normal(size=modes.size) * 0.6
    qd[modes] = rng.normal(size=modes.size) * 10.0
    qdd[modes] = rng.normal(size=modes.size) * 300.0
    mismatch, lagrange = _lagrange_mismatch(model, q, qd, qdd, modes, t0=0.02)
    offset_part = (model.residual(0.02, q, qd, qdd) - plain.residual(0.02, q, qd, qdd))[modes]
    error = np.abs(mismatch).max()
    assert error < 2e-4 * np.abs(lagrange).max()
    assert error < 2e-3 * np.abs(offset_part).max()


@pytest.mark.parametrize("torsion_restraint", list(TorsionRestraint))
@pytest.mark.parametrize("collective_deg", [0.0, 30.0, 55.0])
def test_steady_blade_loads_equal_the_fe_loads(baseline, collective_deg, torsion_restraint):
    """Hub fixed, in vacuo, undeformed blades: the residual's modal forces are -Phi^T F of the FE's steady loads
    (propeller moment -Omega^2 (I_c - I_t) sin th cos th, centrifugal axial load: zero work on the bending modes),
    at collectives other than the one of the modes (the exact cos/sin 2 theta decomposition of the load); with
    either torsion restraint (the control-system spring: the propeller moment acts outboard of the bearing only)."""
    baseline = restrained(baseline, torsion_restraint)
    reference = ElasticBladeModel(baseline, OperatingPoint(1.0, math.radians(20.0), 0.0), vacuum=True)
    collective = math.radians(collective_deg)
    model = reference.with_collective(collective)
    n = model.dimension
    residual = model.residual(0.0, np.zeros(n), np.zeros(n), np.zeros(n))
    beam = blade_beam(baseline, collective)
    expected = -model.modal_basis.shapes.T @ beam.load
    for block in model._shared.mode_indices:
        assert np.allclose(residual[block], expected, rtol=1e-10, atol=1e-9 * np.abs(expected).max())
    if collective_deg:
        assert np.abs(expected).max() > 100.0  # the propeller moment is there [N m per modal unit]


def _untwisted(parameters):
    deck = parameters.blade.section_table
    table = dataclasses.replace(deck, twist=np.zeros_like(deck.twist))
    return dataclasses.replace(parameters, blade=dataclasses.replace(parameters.blade, section_table=table))


@pytest.mark.parametrize("torsion_restraint", list(TorsionRestraint))
@pytest.mark.parametrize("twisted", [False, True])
@pytest.mark.parametrize("collective_deg", [20.0, 45.0])
def test_linearised_residual_with_offsets_equals_the_linear_fe(baseline, twisted, collective_deg, torsion_restraint):
    """Two independent derivations of the same linear terms: the residual (offset mass in the position vector,
    U_A exact in phi, linearised numerically about the undeformed blade in vacuo, hub fixed) against the 15-DOF FE
    of ``sim.structure.beam_element`` (the Hodges & Dowell energies expanded by hand to second order), both projected on the
    same modes (whose axial rows the model drops: it has no axial DOF). Mass and gyroscopic matrices, stiffness and
    the steady loads (centrifugal offset load, tension-centre load, propeller moment), untwisted and with the deck's
    twist; with either torsion restraint (the control-system spring: no torsion inboard of the pitch bearing in
    both). (A first version kept the small axial components that the offset gives the FE modes in the modal
    stiffness: a mismatch of 4e-6 of K, found by this test.)"""
    parameters = with_offsets(restrained(baseline if twisted else _untwisted(baseline), torsion_restraint),
                              MASS_CENTRE_OFFSET, TENSION_CENTRE_OFFSET)
    reference = ElasticBladeModel(parameters, OperatingPoint(1.0, math.radians(20.0), 0.0), vacuum=True,
                                  blade_damping_ratio=0.0)
    collective = math.radians(collective_deg)
    model = reference.with_collective(collective)
    n = model.dimension
    mass, gyroscopic, stiffness, _ = jacobians(model, np.array([0.0]), np.zeros(n))
    mass, gyroscopic, stiffness = mass[0], gyroscopic[0], stiffness[0]
    beam = blade_beam(parameters, collective)
    shapes = model.modal_basis.shapes.copy()
    shapes[beam.field_dofs(ModeKind.AXIAL)] = 0.0
    block = np.ix_(model._shared.mode_indices[0], model._shared.mode_indices[0])
    fe_stiffness = shapes.T @ beam.stiffness @ shapes
    offset_stiffness = shapes.T @ (beam.mass_centre_offset_stiffness + beam.tension_centre_offset_stiffness) @ shapes
    assert np.abs(mass[block] - shapes.T @ beam.mass @ shapes).max() < 1e-10
    assert np.abs(gyroscopic[block] - shapes.T @ beam.coriolis @ shapes).max() < 1e-7
    stiffness_error = np.abs(stiffness[block] - fe_stiffness).max()
    assert stiffness_error < 1e-10 * np.abs(fe_stiffness).max()
    assert stiffness_error < 1e-8 * np.abs(offset_stiffness).max()
    residual = model.residual(0.0, np.zeros(n), np.zeros(n), np.zeros(n))[model._shared.mode_indices[0]]
    fe_load = shapes.T @ beam.load
    assert np.abs(residual + fe_load).max() < 1e-10 * np.abs(fe_load).max()
    offsets_load = shapes.T @ (beam.mass_centre_offset_load + beam.tension_centre_offset_load)
    assert np.abs(offsets_load).max() > 0.2 * np.abs(fe_load).max()  # the offsets' loads are a large part of it
