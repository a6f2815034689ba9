"""Elastic-blade model: in-vacuo rotating blade frequencies against the full rotating-beam FE, the 1/rev teeter mode,
windmill trim, stability labels and wing modes against the rigid model."""

import dataclasses
import math

import numpy as np
import pytest

from sim.config import load_config
from sim.structure.blade_fe_sampling import blade_beam, sample_fields
from sim.system.elastic_blade_model import ElasticBladeModel
from sim.solvers.linearization import jacobians
from sim.system.models import MODEL_NAMES, build_model
from sim.parameters import TorsionRestraint
from sim.system.operating_point import OperatingPoint
from sim.structure.rotating_beam import natural_modes
from sim.solvers.stability import analyze_stability
from sim.solvers.trim import trim_windmill


@pytest.fixture(scope="module")
def parameters():
    return load_config().parameters


def restrained(parameters, torsion_restraint: TorsionRestraint):
    """``parameters`` with the blade torsion held as ``torsion_restraint`` says (the control-system spring: the
    XV-15's 33,600 ft lb/rad of the baseline file)."""
    elastic = dataclasses.replace(parameters.elastic_blade, torsion_restraint=torsion_restraint)
    return dataclasses.replace(parameters, elastic_blade=elastic)


def _vacuum_matrices(parameters, collective):
    model = ElasticBladeModel(parameters, OperatingPoint(1.0, collective, 0.0), vacuum=True, blade_damping_ratio=0.0)
    mass, damping, stiffness, _ = jacobians(model, np.array([0.0]), np.zeros(model.dimension))
    return model, mass[0], damping[0], stiffness[0]


@pytest.mark.parametrize("collective_deg", [0.0, 30.0])
def test_in_vacuo_blade_frequencies_equal_the_rotating_beam_fe_with_softening(parameters, collective_deg):
    """Hub fixed (wing, azimuth and teeter rows removed), no damping: the blade modal coordinates of the linearised
    residual, whose softening comes from the position vector, give the frequencies of the full FE
    (K_elastic + K_tension + K_softening + K_propeller) to 1e-3 for the first three modes."""
    collective = math.radians(collective_deg)
    model, mass, damping, stiffness = _vacuum_matrices(parameters, collective)
    block = list(model._shared.mode_indices[0])
    values = np.linalg.eigvals(np.linalg.solve(mass[np.ix_(block, block)], stiffness[np.ix_(block, block)]))
    frequencies = np.sort(np.sqrt(values.real))
    reference = natural_modes(blade_beam(parameters, collective), 3).frequency
    assert np.allclose(frequencies[:3], reference, rtol=1e-3)
    assert np.abs(damping[np.ix_(block, block)]).max() < 1e-9 * np.abs(stiffness[np.ix_(block, block)]).max()
    # the mass points integrate the FE mass matrix exactly: modal mass = identity
    basis, shared = model.modal_basis, model._shared
    modal_mass = (basis.point_lag.T * shared.point_mass) @ basis.point_lag
    modal_mass += (basis.point_flap.T * shared.point_mass) @ basis.point_flap + basis.torsion_mass
    assert np.allclose(modal_mass, np.eye(model.mode_count), atol=1e-10)


def test_teeter_mode_without_spring_is_one_per_rev_in_vacuo(parameters):
    """Eq 39 with f = 1, nu = 1: no teeter spring; the teeter (with the elastic modes of both blades, wing clamped,
    rotor azimuth held) has a mode at exactly 1/rev, dominated by the teeter coordinate."""
    assert parameters.rotor.teeter_frequency_per_rev == 1.0 and parameters.rotor.teeter_frequency_factor == 1.0
    model, mass, _, stiffness = _vacuum_matrices(parameters, math.radians(20.0))
    teeter = model.layout.index("teeter")
    rotor = [teeter] + list(model._shared.mode_indices.ravel())
    values, vectors = np.linalg.eig(np.linalg.solve(mass[np.ix_(rotor, rotor)], stiffness[np.ix_(rotor, rotor)]))
    per_rev = np.sqrt(values.real) / parameters.rotor.rotational_speed
    teeter_share = np.abs(vectors[0]) ** 2 * model.blade_flap_inertia_about_hinge
    teeter_share = teeter_share / (teeter_share + np.sum(np.abs(vectors[1:]) ** 2, axis=0))
    teeter_mode = int(np.argmax(teeter_share))
    assert abs(per_rev[teeter_mode] - 1.0) < 1e-3


def test_modes_are_kept_and_the_modal_stiffness_follows_the_collective(parameters):
    """build_model(.., "elastic"); at another collective the model keeps its modes (same coordinates) and its modal
    structural stiffness is Phi^T (K_elastic + K_propeller) Phi of the FE assembled at that collective: the
    cos/sin 2 theta decomposition of BladeModalBasis.stiffness_at is exact (sim.structure.beam_element: EI_vv, EI_ww, EI_vw and
    the propeller moment are linear in cos 2 theta_1, sin 2 theta_1)."""
    assert "elastic" in MODEL_NAMES
    model = build_model(parameters, "elastic")
    assert isinstance(model, ElasticBladeModel)
    assert model.dimension == 8 + 2 * 5
    basis = model.modal_basis
    for collective_deg in (10.0, 37.0, 61.5):
        collective = math.radians(collective_deg)
        moved = model.with_collective(collective)
        assert moved.modal_basis is basis
        beam = blade_beam(parameters, collective)
        expected = basis.shapes.T @ (beam.elastic_stiffness + beam.propeller_moment_stiffness) @ basis.shapes
        block = moved.linear_stiffness[np.ix_(moved._shared.mode_indices[0], moved._shared.mode_indices[0])]
        assert np.allclose(block, expected, rtol=1e-12, atol=1e-9 * np.abs(expected).max())


def test_with_parameters_keeps_every_constructor_choice(parameters):
    """A what-if change of parameters keeps the model's construction: in vacuo, mode, torsion-mode and element counts,
    modes about the trim deflection and a blade damping ratio given to the constructor, whose modal damping
    2 zeta omega_k of every blade mode is then that of the given ratio, not the configuration's; a model built without
    one follows the new blade.structural_damping_ratio."""
    other = dataclasses.replace(parameters, wing=dataclasses.replace(parameters.wing, structural_loss_factor=0.01),
                                blade=dataclasses.replace(parameters.blade, structural_damping_ratio=0.02))
    model = ElasticBladeModel(parameters, OperatingPoint(1.0, 0.5, 0.0), vacuum=True, mode_count=6,
                              torsion_mode_count=1, element_count=12, blade_damping_ratio=0.0,
                              modes_about_trim_deflection=False)
    changed = model.with_parameters(other)
    assert changed.vacuum and changed.mode_count == 6 and not changed.modes_about_trim_deflection
    assert changed._shared.torsion_mode_count == 1 and changed._shared.element_count == 12
    assert changed.blade_damping_ratio == 0.0
    for block in changed._shared.mode_indices:
        assert np.all(changed.linear_damping[np.ix_(block, block)] == 0.0)
    following = ElasticBladeModel(parameters, OperatingPoint(1.0, 0.5, 0.0)).with_parameters(other)
    assert following.blade_damping_ratio == 0.02
    block = following._shared.mode_indices[0]
    expected = np.diag(2.0 * 0.02 * following.modal_basis.frequency)
    assert np.array_equal(following.linear_damping[np.ix_(block, block)], expected)
    assert following.with_collective(0.6).blade_damping_ratio == 0.02
    assert changed.with_collective(0.6).blade_damping_ratio == 0.0


@pytest.mark.parametrize("torsion_restraint", list(TorsionRestraint))
def test_partial_velocities_give_the_generalised_forces_of_virtual_work(parameters, torsion_restraint):
    """The residual in vacuo equals d/dt dT/dqdot - dT/dq + dU/dq + C qdot (Lagrange's equations) of the kinetic
    energy T (mechanical_energy minus strain_energy) and the strain energy U, by finite differences at one state of
    moderate deflection: checks every partial velocity (with the foreshortening of the blade points) and the
    nonlinear bending-torsion forces at once; with the torsion held through the yoke and by the control-system
    spring at the pitch bearing (no torsion inboard, the spring's energy in U)."""
    parameters = restrained(parameters, torsion_restraint)
    model = ElasticBladeModel(parameters, OperatingPoint(1.0, 0.5, 0.0), vacuum=True, blade_damping_ratio=0.0)
    n = model.dimension
    rng = np.random.default_rng(3)
    q, qd, qdd = rng.normal(size=n) * 0.05, rng.normal(size=n) * 0.5, rng.normal(size=n) * 5.0
    t0, h = 0.01, 1e-5
    stiffness, damping = model.linear_stiffness, model.linear_damping

    def kinetic(t, q_, qd_):
        return model.mechanical_energy(t, q_, qd_) - model.strain_energy(q_)

    def momentum(t, q_, qd_):
        out = np.zeros(n)
        for i in range(n):
            e = np.zeros(n)
            e[i] = h
            out[i] = (kinetic(t, q_, qd_ + e) - kinetic(t, q_, qd_ - e)) / (2 * h)
        return out

    tau = 1e-4
    path = lambda s: (q + qd * s + 0.5 * qdd * s * s, qd + qdd * s)  # noqa: E731
    rate = (momentum(t0 + tau, *path(tau)) - momentum(t0 - tau, *path(-tau))) / (2 * tau)
    gradient = np.array([
        (kinetic(t0, q + h * np.eye(n)[i], qd) - kinetic(t0, q - h * np.eye(n)[i], qd)) / (2 * h) for i in range(n)
    ])
    strain_gradient = np.array([
        (model.strain_energy(q + h * np.eye(n)[i]) - model.strain_energy(q - h * np.eye(n)[i])) / (2 * h) for i in range(n)
    ])
    residual = model.residual(t0, q, qd, qdd) - strain_gradient - damping @ qd
    lagrange = rate - gradient
    assert np.allclose(residual, lagrange, atol=2e-4 * np.abs(lagrange).max())


@pytest.fixture(scope="module")
def trims(parameters):
    model = build_model(parameters, "elastic")
    rigid = build_model(parameters, "rigid")
    return {inflow: (trim_windmill(model, inflow), trim_windmill(rigid, inflow)) for inflow in (0.5, 1.0, 1.3)}


@pytest.mark.parametrize("inflow", [0.5, 1.0, 1.3])
def test_windmill_trim_converges_with_zero_torque(trims, inflow):
    """Windmill (autorotation) trim: torque zero; the same airfoil and rotor give the same thrust and the same pitch
    at 0.75 R as the rigid model: the elastic model's collective plus its elastic torsion there (nose down, ~1 deg:
    the propeller moment turns the chord towards the rotor plane) equals the rigid collective to 0.15 deg."""
    elastic, rigid = trims[inflow]
    model = elastic.model
    assert abs(elastic.torque) < 1e-6 * abs(elastic.thrust) * model.parameters.rotor.radius
    assert elastic.residual_norm < 1e-6 * abs(elastic.thrust)
    sampled = sample_fields(model.modal_basis.beam, np.array([0.75 * model.parameters.rotor.radius]))
    torsion = float(sampled["torsion"][0] @ model.blade_deflection(elastic.displacement))
    assert math.radians(-2.0) < torsion < math.radians(-0.5)
    assert abs(elastic.collective + torsion - rigid.collective) < math.radians(0.15)
    # the thrust only to a few tenths of a percent: the elastic twist is not uniform (about -1.1 deg at 0.75 R,
    # -1.6 deg at the tip) and the bent blade's sections are tilted by the slopes (eq 8, second order)
    assert elastic.thrust == pytest.approx(rigid.thrust, rel=5e-3)
    assert abs(elastic.model.modal_collective - elastic.collective) <= math.radians(0.5)  # modes about this trim


def test_stability_labels_and_wing_modes_against_the_rigid_model(parameters):
    """analyze_stability at lambda = 1: b, c, t and zeta1 found with finite damping; the wing-mode frequencies
    within 10 % of the rigid-blade model's (same wing, pylon and nearly the same rotor inertia)."""
    elastic = analyze_stability(build_model(parameters, "elastic"), 1.0)
    rigid = analyze_stability(build_model(parameters, "rigid"), 1.0)
    for label in ("b", "c", "t", "zeta1"):
        mode = elastic.mode(label)
        assert math.isfinite(mode.damping_ratio) and math.isfinite(mode.frequency_per_rev)
    for label in ("b", "c", "t"):
        assert elastic.mode(label).frequency_per_rev == pytest.approx(rigid.mode(label).frequency_per_rev, rel=0.10)


@pytest.mark.parametrize("torsion_restraint", list(TorsionRestraint))
def test_moderate_deflection_terms_follow_from_the_energies(parameters, torsion_restraint):
    """Lagrange's equations (as above) on the blade coordinates alone, at a state of large blade deflection (tip
    flap, lag ~0.3-0.5 m, torsion ~0.1 rad): the foreshortening inertial loads (position (x + u, v, w) with u = -1/2
    int (v'^2 + w'^2), Hodges & Dowell 1974 eq 13) and the bending-torsion coupling U_b(theta_1 + phi) - U_b(theta_1)
    must be the derivatives of the kinetic and strain energies, to finite-difference accuracy, and they must matter
    (be far above that accuracy) at this state; with either torsion restraint."""
    parameters = restrained(parameters, torsion_restraint)
    model = ElasticBladeModel(parameters, OperatingPoint(1.0, 0.8, 0.0), vacuum=True, blade_damping_ratio=0.0)
    n = model.dimension
    rng = np.random.default_rng(5)
    modes = model._shared.mode_indices.ravel()
    q, qd, qdd = np.zeros(n), np.zeros(n), np.zeros(n)
    q[modes] = rng.normal(size=modes.size) * 0.6
    qd[modes] = rng.normal(size=modes.size) * 10.0
    qdd[modes] = rng.normal(size=modes.size) * 300.0
    t0, h, tau = 0.02, 1e-5, 1e-4
    eye = np.eye(n)

    def kinetic(t, q_, qd_):
        return model.mechanical_energy(t, q_, qd_) - model.strain_energy(q_)

    def momentum(t, q_, qd_):
        return np.array([(kinetic(t, q_, qd_ + h * eye[i]) - kinetic(t, q_, qd_ - h * eye[i])) / (2 * h) for i in modes])

    path = lambda s: (q + qd * s + 0.5 * qdd * s * s, qd + qdd * s)  # noqa: E731
    rate = (momentum(t0 + tau, *path(tau)) - momentum(t0 - tau, *path(-tau))) / (2 * tau)
    gradient = np.array([(kinetic(t0, q + h * eye[i], qd) - kinetic(t0, q - h * eye[i], qd)) / (2 * h) for i in modes])
    strain = np.array([(model.strain_energy(q + h * eye[i]) - model.strain_energy(q - h * eye[i])) / (2 * h) for i in modes])
    lagrange = rate - gradient + strain
    residual = model.residual(t0, q, qd, qdd)[modes]
    # size of the nonlinear terms at this state
    kin = model._kinematics(np.array([t0]), q[None], qd[None], qdd[None])
    frame_t = np.swapaxes(kin.frame[0], -1, -2)
    _, _, foreshortening = model._foreshortening_inertial_loads(kin, frame_t @ kin.frame[2], 2.0 * frame_t @ kin.frame[1])
    _, coupling = model._nonlinear_strain_energy(kin.eta[0])
    error = np.abs(residual - lagrange).max()
    assert error < 1e-3 * np.abs(foreshortening).max()
    assert error < 1e-3 * np.abs(coupling).max()


def test_tangent_stiffness_of_the_coupling_is_the_hessian_of_its_energy(parameters):
    """The tangent stiffness used for the modes about the deflected trim (central differences of the exact gradient)
    equals the Hessian of DeltaU from second differences of the energy alone (two independent computations)."""
    from sim.structure.blade_strain_energy import bending_torsion_coupling, coupling_tangent_stiffness

    model = ElasticBladeModel(parameters, OperatingPoint(1.2, math.radians(55.0), 0.0))
    basis, quadrature = model.modal_basis, model._shared.quadrature
    beam = basis.beam
    rng = np.random.default_rng(11)
    deflection = basis.shapes @ rng.normal(size=basis.shapes.shape[1]) * 0.3  # a deflection in the modal space
    hessian = coupling_tangent_stiffness(beam, quadrature, basis.coupling_pitch, deflection, basis.collective)
    sampled = sample_fields(beam, quadrature.coupling_radius)

    def energy(x):
        return bending_torsion_coupling(x, sampled["lag_curvature"], sampled["flap_curvature"], sampled["torsion"],
                                        basis.coupling_pitch, quadrature)[0]

    directions = basis.shapes  # compare in the modal directions: d^T H d by energy differences
    step = 1e-3
    for i in range(directions.shape[1]):
        for j in range(directions.shape[1]):
            a, b = directions[:, i] * step, directions[:, j] * step
            second = (energy(deflection + a + b) - energy(deflection + a - b) - energy(deflection - a + b)
                      + energy(deflection - a - b)) / (4.0 * step * step)
            expected = directions[:, i] @ hessian @ directions[:, j]
            assert second == pytest.approx(expected, rel=1e-4, abs=1e-6 * np.abs(np.diag(hessian)).max())


def test_modes_about_the_deflected_trim(parameters):
    """DeltaU is cubic in the deflections, so its tangent stiffness vanishes at zero deflection and the modes about
    an undeflected blade are the undeformed modes; about the windmill trim deflection (lambda = 1.2) they differ, are
    mass-orthonormal, and the trim repeated in them is again an equilibrium with zero rotor torque."""
    from sim.structure.blade_modal_basis import BladeModalBasis
    from sim.structure.blade_strain_energy import coupling_tangent_stiffness

    trim = trim_windmill(build_model(parameters, "elastic"), 1.2)
    deflected = trim.model.modal_basis
    assert deflected.about_deflection
    shared = trim.model._shared
    undeformed = BladeModalBasis.build(parameters, deflected.collective, 5, 2, shared.element_count, shared.quadrature)
    zero = coupling_tangent_stiffness(undeformed.beam, shared.quadrature, undeformed.coupling_pitch,
                                       np.zeros(undeformed.beam.dof_count), undeformed.collective)
    assert np.all(zero == 0.0)
    mass = deflected.beam.mass
    assert np.allclose(deflected.shapes.T @ mass @ deflected.shapes, np.eye(5), atol=1e-9)
    mac = np.abs(np.sum(deflected.shapes * (mass @ undeformed.shapes), axis=0))
    assert np.min(mac) < 1.0 - 1e-3  # the deflection changes the modes
    assert abs(trim.torque) < 1e-6 * abs(trim.thrust) * parameters.rotor.radius
    zeros = np.zeros_like(trim.displacement)
    rows = trim.model.residual(0.0, trim.displacement, zeros, zeros)[list(trim.model.trim_coordinates)]
    assert np.max(np.abs(rows)) < 1e-6 * np.max(np.abs(trim.model.residual(0.0, zeros, zeros, zeros)))


def test_airload_partial_velocities_include_the_foreshortening_of_the_stations(parameters):
    """Virtual work of forces at the aerodynamic stations: ``_generalize`` (partial velocities in closed form, with
    -c (G eta)_k of the foreshortened elastic axis) equals sum f . dr_s/dq_i with the station positions differentiated
    numerically, at a large deflection where the foreshortening term is far above the difference error."""
    model = ElasticBladeModel(parameters, OperatingPoint(1.0, 0.8, 0.0))
    basis, shared = model.modal_basis, model._shared
    n = model.dimension
    rng = np.random.default_rng(8)
    q = rng.normal(size=n) * 0.05
    q[shared.mode_indices.ravel()] = rng.normal(size=shared.mode_indices.size) * 0.6
    zeros = np.zeros((1, n))

    def stations(state):
        kin = model._kinematics(np.array([0.03]), state[None], zeros, zeros)
        return kin, model._positions(kin, shared.station_radius, basis.station_lag, basis.station_flap,
                                     basis.station_foreshortening)[0]

    kin, points = stations(q)
    forces = rng.normal(size=points.shape) * 100.0
    closed_form = model._generalize(kin, points, forces, basis.station_lag, basis.station_flap,
                                    basis.station_foreshortening)[0]
    without = model._generalize(kin, points, forces, basis.station_lag, basis.station_flap)[0]
    h = 1e-6
    numerical = np.array([np.sum(forces * (stations(q + h * e)[1] - stations(q - h * e)[1])) / (2 * h)
                          for e in np.eye(n)])
    error = np.abs(closed_form - numerical).max()
    assert error < 1e-6 * np.abs(numerical).max()
    assert error < 1e-3 * np.abs(closed_form - without).max()


def test_pitching_moment_works_through_the_rotation_of_the_deformed_section(parameters):
    """A couple M about the deformed section axis e_x' does the virtual work M e_x' . dTheta, dTheta the rotation
    of the section frame (the rows of T_dc, paper eq 8, with the pitch theta_1 + phi) per modal coordinate, here
    extracted numerically from the frame, dTheta = 1/2 sum_i e_i x de_i. The model uses M (phi_k + w' v'_k) (the
    rotation about e_x' of eq 8's lag-then-flap sequence, first order in the slopes): equal to second order in the
    slopes at a state with slopes ~0.02-0.05, and the slope term matters at that order."""
    model = ElasticBladeModel(parameters, OperatingPoint(1.0, 0.8, 0.0))
    basis = model.modal_basis
    k_count = model.mode_count
    rng = np.random.default_rng(4)
    eta = rng.normal(size=k_count) * 0.05
    pitch0 = 0.8 + model._shared.station_twist

    def frame(coordinates):
        v1, w1 = basis.station_lag_slope @ coordinates, basis.station_flap_slope @ coordinates
        theta = pitch0 + basis.station_torsion @ coordinates
        c, s = np.cos(theta), np.sin(theta)
        axis = np.stack([1.0 - 0.5 * (v1**2 + w1**2), v1, w1], axis=-1)
        chord = np.stack([-v1 * c - w1 * s, c * (1.0 - 0.5 * v1**2) - v1 * w1 * s, s * (1.0 - 0.5 * w1**2)], axis=-1)
        normal = np.stack([v1 * s - w1 * c, -s * (1.0 - 0.5 * v1**2) - v1 * w1 * c, c * (1.0 - 0.5 * w1**2)], axis=-1)
        return np.stack([axis, chord, normal], axis=1)  # (S, 3 rows, 3)

    current = frame(eta)
    slopes = np.abs(np.concatenate([basis.station_lag_slope @ eta, basis.station_flap_slope @ eta])).max()
    assert 0.01 < slopes < 0.1
    h = 1e-6
    slope_term_effect = 0.0
    for k in range(k_count):
        step = np.zeros(k_count)
        step[k] = h
        change = (frame(eta + step) - frame(eta - step)) / (2 * h)
        rotation = 0.5 * np.sum(np.cross(current, change), axis=1)  # (S, 3)
        numerical = np.einsum("si,si->s", rotation, current[:, 0])
        v1, w1 = basis.station_lag_slope @ eta, basis.station_flap_slope @ eta
        model_work = basis.station_torsion[:, k] + w1 * basis.station_lag_slope[:, k]
        scale = np.abs(basis.station_torsion[:, k]).max() + np.abs(basis.station_lag_slope[:, k]).max() \
            + np.abs(basis.station_flap_slope[:, k]).max()
        assert np.abs(numerical - model_work).max() < 2.0 * slopes**2 * scale
        slope_term_effect = max(slope_term_effect, np.abs(w1 * basis.station_lag_slope[:, k]).max() / scale)
    assert slope_term_effect > 10.0 * slopes**2


def test_blade_passage_symmetry_of_the_elastic_residual(parameters):
    """Axial flight with airloads: after one blade passage T/N_b the system is the same with the blades' modal
    coordinates renumbered and the teeter sign flipped, R(t + T/N_b, S q, S qd, S qdd) = S R(t, q, qd, qdd), at a
    random state of moderate deflection; S is a signed permutation with S^N_b = I."""
    model = ElasticBladeModel(parameters, OperatingPoint(1.1, 0.6, 0.0))
    symmetry = model.blade_passage_symmetry()
    n = model.dimension
    np.testing.assert_array_equal(np.linalg.matrix_power(symmetry, model.blade_count), np.eye(n))
    np.testing.assert_array_equal(np.abs(symmetry).sum(axis=0), np.ones(n))
    rng = np.random.default_rng(11)
    q, qd, qdd = rng.normal(size=n) * 0.02, rng.normal(size=n) * 0.2, rng.normal(size=n) * 2.0
    period = 2 * math.pi / parameters.rotor.rotational_speed
    before = model.residual(0.013, q, qd, qdd)
    after = model.residual(0.013 + period / model.blade_count, symmetry @ q, symmetry @ qd, symmetry @ qdd)
    assert np.allclose(after, symmetry @ before, rtol=0, atol=1e-11 * np.abs(before).max())
