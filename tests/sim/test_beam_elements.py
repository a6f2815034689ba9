"""The 15-DOF rotating-beam element (paper eq 19) and the cantilevered rotating blade built from it.

Known answers: textbook element matrices, exact static solutions (cubic deflections are exact in Hermite elements),
the exact Euler-Bernoulli cantilever frequencies, the published rotating-beam table (Wright, Smith, Thresher & Wang
1982, Table 1; the same values in Hodges & Rutkowski 1981, Table 1), Southwell's lag shift, the O(h^4) convergence of
Hermite-cubic frequencies, and an independent solution by shooting on the beam ODEs (``shooting_frequency`` below:
adaptive Runge-Kutta on the coupled flap-lag equations, root-finding on the tip boundary determinant) for hub
offsets, the nonuniform XV-15 blade and its collective-dependent flap-lag coupling.
"""

import dataclasses
import math

import numpy as np
import pytest
from scipy.integrate import quad, solve_ivp
from scipy.optimize import brentq

from sim.structure.beam_element import (
    BeamModelError,
    ControlPitch,
    SpanwiseSectionProperties,
    centrifugal_tension,
    gauss_legendre_on_interval,
    rotating_beam_element_matrices,
    shape_functions,
)
from sim.config import load_config
from sim.structure.rotating_beam import (
    ModeKind,
    NodalField,
    RootBoundary,
    assemble_rotating_beam,
    blade_mesh,
    natural_modes,
    static_deflection,
    xv15_blade_mesh,
    xv15_frequencies_versus_collective,
    xv15_section_properties,
)

# a uniform test beam: length, mass per length, flap bending stiffness (SI); omega_ref = sqrt(EI / (m L^4))
LENGTH, MASS, FLAP_EI = 2.0, 3.0, 5.0e4
REFERENCE_FREQUENCY = math.sqrt(FLAP_EI / (MASS * LENGTH**4))

# Wright, Smith, Thresher & Wang, "Vibration modes of centrifugally stiffened beams", J. Appl. Mech. 49 (1982),
# Table 1 (uniform cantilever, no hub offset; also Hodges & Rutkowski, AIAA J. 19(11) 1981, Table 1):
# nu = Omega sqrt(m L^4 / EI) -> first three lambda = omega sqrt(m L^4 / EI), published to four decimals.
PUBLISHED_ROTATING_CANTILEVER = {
    0: (3.5160, 22.0345, 61.6972),
    1: (3.6816, 22.1810, 61.8418),
    2: (4.1373, 22.6149, 62.2732),
    3: (4.7973, 23.3203, 62.9850),
    4: (5.5850, 24.2733, 63.9668),
    5: (6.4495, 25.4461, 65.2050),
    6: (7.3604, 26.8091, 66.6839),
    8: (9.2568, 29.9954, 70.2930),
    10: (11.2023, 33.6404, 74.6493),
    12: (13.1702, 37.6031, 79.6145),
}


def uniform_beam(root=0.0, lag_ratio=10.0, pitch=0.0, torsion=1.0e4, chordwise=0.01, thicknesswise=0.0,
                 axial=1.0e9):
    return SpanwiseSectionProperties.uniform(root, root + LENGTH, MASS, FLAP_EI, lag_ratio * FLAP_EI, torsion, axial,
                                             chordwise, thicknesswise, pretwist=pitch)


def uniform_model(nu, elements, root=0.0, boundary=RootBoundary.CLAMPED, **beam):
    properties = uniform_beam(root=root, **beam)
    return assemble_rotating_beam(properties, ControlPitch(0.0), nu * REFERENCE_FREQUENCY,
                                  blade_mesh(root, root + LENGTH, elements), boundary)


def nondimensional(modes, kind, count=3):
    return modes.frequencies_of(kind)[:count] / REFERENCE_FREQUENCY


def shooting_frequency(properties, collective, pitch_bearing_radius, rotational_speed, guess, bracket=0.005):
    """Independent clamped-free frequency [rad/s] of a rotating blade near ``guess``, from the beam ODEs.

    Coupled flap-lag Euler-Bernoulli equations with d = (v, w): M = D(x) d'', M' = Q + T d', Q' = m (omega^2 d +
    Omega^2 (v, 0)), T' = -Omega^2 m x with T(tip) = 0 (T(root) by scipy quad), D the bending stiffness tensor
    R diag(EI_lag, EI_flap) R^T turned by theta1 = pretwist + collective outboard of the pitch bearing. Four shots
    from the clamped root (unit M or Q), DOP853 between the stations; omega^2 is the root of the 4x4 tip
    determinant det[M(R); Q(R)] (brentq within guess^2 (1 +- bracket)).
    """
    stations = properties.radius
    edges = np.unique(np.concatenate([stations, [pitch_bearing_radius]]))
    edges = edges[(edges >= stations[0]) & (edges <= stations[-1])]
    mass = lambda x: np.interp(x, stations, properties.mass_per_length)
    root_tension = rotational_speed**2 * quad(lambda x: mass(x) * x, stations[0], stations[-1],
                                              points=stations[1:-1], limit=400, epsabs=0.0, epsrel=1e-13)[0]

    def tip_determinant(frequency_squared):
        def segment_rhs(pitched):
            def rhs(x, y):
                theta = np.interp(x, stations, properties.pretwist) + (collective if pitched else 0.0)
                c, s = math.cos(theta), math.sin(theta)
                lag = np.interp(x, stations, properties.lag_bending_stiffness)
                flap = np.interp(x, stations, properties.flap_bending_stiffness)
                compliance = np.array([[c * c / lag + s * s / flap, s * c * (1 / lag - 1 / flap)],
                                       [s * c * (1 / lag - 1 / flap), s * s / lag + c * c / flap]])
                shots = y[:-1].reshape(4, 4, 2)  # shot, (d, d', M, Q), (v, w)
                d, slope, moment, shear = shots[:, 0], shots[:, 1], shots[:, 2], shots[:, 3]
                m = mass(x)
                tension = y[-1]
                rates = np.stack([slope, moment @ compliance.T, shear + tension * slope,
                                  m * (frequency_squared * d + rotational_speed**2 * d * np.array([1.0, 0.0]))],
                                 axis=1)
                return np.concatenate([rates.ravel(), [-rotational_speed**2 * m * x]])
            return rhs

        shots = np.zeros((4, 4, 2))
        shots[[0, 1, 2, 3], [2, 2, 3, 3], [0, 1, 0, 1]] = 1.0
        y = np.concatenate([shots.ravel(), [root_tension]])
        for a, b in zip(edges[:-1], edges[1:]):
            y = solve_ivp(segment_rhs(a >= pitch_bearing_radius), (a, b), y, method="DOP853",
                          rtol=1e-12, atol=1e-13).y[:, -1]
        tip = y[:-1].reshape(4, 4, 2)
        return np.linalg.det(np.concatenate([tip[:, 2], tip[:, 3]], axis=1))

    low, high = guess**2 * (1 - bracket), guess**2 * (1 + bracket)
    return math.sqrt(brentq(tip_determinant, low, high, xtol=1e-13 * guess**2, rtol=1e-14))


# ---------------------------------------------------------------- element: shapes, quadrature, matrices, statics


def test_shape_functions_interpolate_nodal_values_and_reproduce_polynomials():
    """Lagrange shapes are 1 at their node and 0 at the others; Hermite shapes take the end values and slopes;
    interpolating a polynomial of the element's degree reproduces it and its derivatives exactly."""
    length = 0.7
    axial_nodes, torsion_nodes = np.array([0, 1 / 3, 2 / 3, 1]), np.array([0, 0.5, 1])
    assert shape_functions(axial_nodes, length).axial == pytest.approx(np.eye(4), abs=1e-14)
    assert shape_functions(torsion_nodes, length).torsion == pytest.approx(np.eye(3), abs=1e-14)
    ends = shape_functions(np.array([0.0, 1.0]), length)
    assert ends.bending == pytest.approx(np.array([[1, 0, 0, 0], [0, 0, 1, 0]]), abs=1e-14)
    assert ends.bending_slope == pytest.approx(np.array([[0, 1, 0, 0], [0, 0, 0, 1]]), abs=1e-14)

    xi = np.linspace(0.0, 1.0, 9)
    x = length * xi
    shapes = shape_functions(xi, length)
    cubic = lambda s: 2 - s + 3 * s**2 - 5 * s**3
    dcubic = lambda s: -1 + 6 * s - 15 * s**2
    ddcubic = lambda s: 6 - 30 * s
    hermite_values = np.array([cubic(0), dcubic(0), cubic(length), dcubic(length)])
    assert shapes.bending @ hermite_values == pytest.approx(cubic(x), rel=1e-13)
    assert shapes.bending_slope @ hermite_values == pytest.approx(dcubic(x), rel=1e-13)
    assert shapes.bending_curvature @ hermite_values == pytest.approx(ddcubic(x), rel=1e-12)
    assert shapes.axial @ cubic(length * axial_nodes) == pytest.approx(cubic(x), rel=1e-13)
    assert shapes.axial_slope @ cubic(length * axial_nodes) == pytest.approx(dcubic(x), rel=1e-12)
    quadratic = lambda s: 1 + 4 * s - 7 * s**2
    assert shapes.torsion @ quadratic(length * torsion_nodes) == pytest.approx(quadratic(x), rel=1e-13)
    assert shapes.torsion_slope @ quadratic(length * torsion_nodes) == pytest.approx(4 - 14 * x, rel=1e-12)


def test_gauss_legendre_is_exact_to_degree_2n_minus_1():
    """int_a^b x^k dx = (b^(k+1) - a^(k+1)) / (k + 1), exact for k <= 2n - 1 and not for k = 2n."""
    a, b, n = 0.3, 1.9, 3
    points, weights = gauss_legendre_on_interval(a, b, n)
    exact = lambda k: (b ** (k + 1) - a ** (k + 1)) / (k + 1)
    for k in range(2 * n):
        assert np.sum(weights * points**k) == pytest.approx(exact(k), rel=1e-14)
    assert abs(np.sum(weights * points ** (2 * n)) / exact(2 * n) - 1) > 1e-4


def test_uniform_element_matrices_are_the_textbook_matrices():
    """Non-rotating uniform element: Hermite bending K = EI/l^3 [12 6l -12 6l; ...], consistent mass
    m l/420 [156 22l 54 -13l; ...] (Przemieniecki, Theory of Matrix Structural Analysis, 1968, ch. 5 and 11);
    quadratic torsion GJ/(3l) [7 -8 1; -8 16 -8; 1 -8 7], I l/30 [4 2 -1; 2 16 2; -1 2 4]; cubic axial (nodes at
    thirds) EA/(40 l) [148 -189 54 -13; ...], m l/1680 [128 99 -36 19; ...] (exact polynomial integrals)."""
    l, EA, EI_flap, EI_lag, GJ, m, I = 1.7, 3.0e7, 5.0e4, 4.0e5, 7.0e3, 11.0, 0.013
    properties = SpanwiseSectionProperties.uniform(0.5, 0.5 + l, m, EI_flap, EI_lag, GJ, EA, I, 0.0)
    element = rotating_beam_element_matrices(0.5, l, properties, ControlPitch(0.0), 0.0)
    K, M = element.stiffness[0], element.mass[0]
    bending = np.array([[12, 6 * l, -12, 6 * l], [6 * l, 4 * l * l, -6 * l, 2 * l * l],
                        [-12, -6 * l, 12, -6 * l], [6 * l, 2 * l * l, -6 * l, 4 * l * l]]) / l**3
    bending_mass = np.array([[156, 22 * l, 54, -13 * l], [22 * l, 4 * l * l, 13 * l, -3 * l * l],
                             [54, 13 * l, 156, -22 * l], [-13 * l, -3 * l * l, -22 * l, 4 * l * l]]) * l / 420
    axial = np.array([[148, -189, 54, -13], [-189, 432, -297, 54], [54, -297, 432, -189], [-13, 54, -189, 148]])
    axial_mass = np.array([[128, 99, -36, 19], [99, 648, -81, -36], [-36, -81, 648, 99], [19, -36, 99, 128]])
    torsion = np.array([[7, -8, 1], [-8, 16, -8], [1, -8, 7]])
    torsion_mass = np.array([[4, 2, -1], [2, 16, 2], [-1, 2, 4]])
    expected_K = np.zeros((15, 15))
    expected_M = np.zeros((15, 15))
    expected_K[:4, :4], expected_M[:4, :4] = EA / (40 * l) * axial, m * l / 1680 * axial_mass
    expected_K[4:8, 4:8], expected_M[4:8, 4:8] = EI_lag * bending, m * bending_mass
    expected_K[8:12, 8:12], expected_M[8:12, 8:12] = EI_flap * bending, m * bending_mass
    expected_K[12:, 12:], expected_M[12:, 12:] = GJ / (3 * l) * torsion, I * l / 30 * torsion_mass
    for block in (slice(0, 4), slice(4, 8), slice(8, 12), slice(12, 15)):
        scale_K, scale_M = np.abs(expected_K[block, block]).max(), np.abs(expected_M[block, block]).max()
        assert np.abs(K[block, block] - expected_K[block, block]).max() < 1e-13 * scale_K
        assert np.abs(M[block, block] - expected_M[block, block]).max() < 1e-13 * scale_M
    assert np.abs(K - expected_K).max() < 1e-13 * np.abs(expected_K).max()
    assert np.abs(M - expected_M).max() < 1e-13 * np.abs(expected_M).max()


def tip_load(model, field, value):
    load = np.zeros(model.dof_count)
    load[model.node_dof(-1, field)] = value
    return load


def test_static_tip_loads_give_the_exact_cantilever_solutions():
    """Tip force F: w = F L^3 / 3EI, w' = F L^2 / 2EI; tip moment: w' = M L / EI; tip torque T: phi = T L / GJ;
    axial tip force: u = F L / EA (Timoshenko & Gere). Cubic, linear solutions: exact in these elements."""
    GJ, EA = 2.5e4, 4.0e8
    model = assemble_rotating_beam(uniform_beam(torsion=GJ, axial=EA), ControlPitch(0.0), 0.0,
                                   blade_mesh(0.0, LENGTH, 3), RootBoundary.CLAMPED)
    L, F = LENGTH, 150.0
    tip = lambda q, field: q[model.node_dof(-1, field)]
    q = static_deflection(model, tip_load(model, NodalField.FLAP, F))
    assert tip(q, NodalField.FLAP) == pytest.approx(F * L**3 / (3 * FLAP_EI), rel=1e-10)
    assert tip(q, NodalField.FLAP_SLOPE) == pytest.approx(F * L**2 / (2 * FLAP_EI), rel=1e-10)
    q = static_deflection(model, tip_load(model, NodalField.FLAP_SLOPE, F))
    assert tip(q, NodalField.FLAP_SLOPE) == pytest.approx(F * L / FLAP_EI, rel=1e-10)
    q = static_deflection(model, tip_load(model, NodalField.LAG, F))
    assert tip(q, NodalField.LAG) == pytest.approx(F * L**3 / (3 * 10 * FLAP_EI), rel=1e-10)
    q = static_deflection(model, tip_load(model, NodalField.TORSION, F))
    assert tip(q, NodalField.TORSION) == pytest.approx(F * L / GJ, rel=1e-10)
    q = static_deflection(model, tip_load(model, NodalField.AXIAL, F))
    assert tip(q, NodalField.AXIAL) == pytest.approx(F * L / EA, rel=1e-10)


@pytest.mark.parametrize("pitch_deg", [20.0, 45.0, 75.0])
def test_pitched_beam_bends_about_its_rotated_principal_axes(pitch_deg):
    """Pitch theta turns the principal axes (eta along the chord at theta from the lag axis towards flap, eq 13).
    A tip force F_z splits into F sin(theta) along eta and F cos(theta) along zeta, each bending with its own
    stiffness; back in (v, w):
        w = F L^3/3 (sin^2/EI_lag + cos^2/EI_flap),  v = F L^3/3 sin cos (1/EI_lag - 1/EI_flap)
    and a tip force F_y: v = F L^3/3 (cos^2/EI_lag + sin^2/EI_flap), w the same coupling term. Exact (cubic)."""
    theta = math.radians(pitch_deg)
    lag_ratio = 8.0
    lag_EI = lag_ratio * FLAP_EI
    model = assemble_rotating_beam(uniform_beam(lag_ratio=lag_ratio), ControlPitch(theta), 0.0,
                                   blade_mesh(0.0, LENGTH, 2), RootBoundary.CLAMPED)
    F, L = 80.0, LENGTH
    c, s = math.cos(theta), math.sin(theta)
    coupling = F * L**3 / 3 * s * c * (1 / lag_EI - 1 / FLAP_EI)
    q = static_deflection(model, tip_load(model, NodalField.FLAP, F))
    assert q[model.node_dof(-1, NodalField.FLAP)] == pytest.approx(F * L**3 / 3 * (s * s / lag_EI + c * c / FLAP_EI),
                                                                  rel=1e-10)
    assert q[model.node_dof(-1, NodalField.LAG)] == pytest.approx(coupling, rel=1e-10)
    q = static_deflection(model, tip_load(model, NodalField.LAG, F))
    assert q[model.node_dof(-1, NodalField.LAG)] == pytest.approx(F * L**3 / 3 * (c * c / lag_EI + s * s / FLAP_EI),
                                                                 rel=1e-10)
    assert q[model.node_dof(-1, NodalField.FLAP)] == pytest.approx(coupling, rel=1e-10)


def test_twisted_beam_tip_deflection_converges_to_the_unit_load_integral_at_fourth_order():
    """Linear pretwist 40 deg -> -5 deg: by the unit-load method the tip deflection under a tip force F_z is
    F int (L - x)^2 C(x) dx, C = R diag(1/EI_lag, 1/EI_flap) R^T (scipy quad). The FE solution is not exact here
    (the exact deflection is not cubic) and must converge at O(h^4)."""
    start, end = math.radians(40.0), math.radians(-5.0)
    lag_EI = 8 * FLAP_EI
    properties = dataclasses.replace(uniform_beam(lag_ratio=8.0), pretwist=np.array([start, end]))
    theta = lambda x: start + (end - start) * x / LENGTH
    flap_exact = quad(lambda x: (LENGTH - x) ** 2 * (math.sin(theta(x)) ** 2 / lag_EI
                                                     + math.cos(theta(x)) ** 2 / FLAP_EI), 0, LENGTH,
                      epsabs=1e-30, epsrel=1e-13)[0]
    lag_exact = quad(lambda x: (LENGTH - x) ** 2 * math.sin(theta(x)) * math.cos(theta(x))
                     * (1 / lag_EI - 1 / FLAP_EI), 0, LENGTH, epsabs=1e-30, epsrel=1e-13)[0]
    errors = []
    for elements in (4, 8, 16):
        model = assemble_rotating_beam(properties, ControlPitch(0.0), 0.0, blade_mesh(0.0, LENGTH, elements),
                                       RootBoundary.CLAMPED)
        q = static_deflection(model, tip_load(model, NodalField.FLAP, 1.0))
        errors.append([q[model.node_dof(-1, NodalField.FLAP)] / flap_exact - 1,
                       q[model.node_dof(-1, NodalField.LAG)] / lag_exact - 1])
    errors = np.abs(np.array(errors))
    orders = np.log2(errors[:-1] / errors[1:])
    assert np.all((orders > 3.9) & (orders < 4.1)), orders
    assert errors[-1].max() < 1e-6


def test_centrifugal_tension_is_exact():
    """Uniform blade: T(x) = m Omega^2 (R^2 - x^2) / 2. Piecewise linear m: agrees with scipy quad of Omega^2 m r."""
    omega = 30.0
    properties = uniform_beam(root=0.4)
    x = np.linspace(0.4, 0.4 + LENGTH, 7)
    R = 0.4 + LENGTH
    assert centrifugal_tension(properties, x, omega) == pytest.approx(MASS * omega**2 * (R**2 - x**2) / 2,
                                                                      rel=1e-13, abs=1e-9)
    table = xv15_section_properties(load_config().parameters)
    mass = lambda r: np.interp(r, table.radius, table.mass_per_length)
    for radius in (0.0, 0.37, 1.6, 3.5):
        expected = omega**2 * quad(lambda r: mass(r) * r, radius, table.tip_radius, points=table.radius,
                                   limit=200, epsabs=0.0, epsrel=1e-13)[0]
        assert centrifugal_tension(table, np.array([radius]), omega)[0] == pytest.approx(expected, rel=1e-11)


def test_centrifugal_stretch_matches_the_closed_forms():
    """Axial equilibrium under the centrifugal load, root at r0, free tip:
    without softening EA u'' = -m Omega^2 x: u = (m Omega^2 / EA)(R^2 (x - r0)/2 - (x^3 - r0^3)/6), a cubic, exact
    in the element, and EA u' = T(x); with the softening term EA u'' + m Omega^2 u = -m Omega^2 x:
    u = A cos kx + B sin kx - x, k^2 = m Omega^2 / EA, u(r0) = 0, u'(R) = 0."""
    omega, r0 = 40.0, 0.3
    R = r0 + LENGTH
    axial = MASS * omega**2 * LENGTH**2 / 0.25  # k L = 0.5: the softening is a visible 2 % effect
    properties = uniform_beam(root=r0, axial=axial)
    model = assemble_rotating_beam(properties, ControlPitch(0.0), omega, blade_mesh(r0, R, 4), RootBoundary.CLAMPED)
    x = model.node_radius
    stretched = static_deflection(model, model.centrifugal_axial_load, model.elastic_stiffness)
    expected = MASS * omega**2 / axial * (R**2 * (x - r0) / 2 - (x**3 - r0**3) / 6)
    assert model.node_values(stretched, NodalField.AXIAL) == pytest.approx(expected, rel=1e-12, abs=1e-15)
    # the slope of the FE field inside an element: EA u' = T
    inner = np.linspace(x[1], x[2], 5)[1:-1]
    xi = (inner - x[1]) / (x[2] - x[1])
    shapes = shape_functions(xi, x[2] - x[1])
    element_u = stretched[model.element_dofs[1, :4]]
    assert axial * shapes.axial_slope @ element_u == pytest.approx(centrifugal_tension(properties, inner, omega),
                                                                   rel=1e-11)
    k = math.sqrt(MASS * omega**2 / axial)
    A, B = np.linalg.solve([[math.cos(k * r0), math.sin(k * r0)], [-k * math.sin(k * R), k * math.cos(k * R)]],
                           [r0, 1.0])
    softened = model.node_values(static_deflection(model, model.centrifugal_axial_load, model.elastic_stiffness
                                                   + model.centrifugal_softening_stiffness), NodalField.AXIAL)
    expected = A * np.cos(k * x) + B * np.sin(k * x) - x
    assert softened == pytest.approx(expected, rel=1e-10, abs=1e-15)
    assert softened[-1] / model.node_values(stretched, NodalField.AXIAL)[-1] > 1.01


def test_coriolis_matrix_gives_the_coriolis_force_of_a_radial_velocity():
    """G is skew; a uniform radial velocity a gives the lag Coriolis force -2 Omega a per unit mass: on the blade
    the resultant is -2 Omega a m L and its moment about the rotor axis -2 Omega a m (R^2 - r0^2)/2."""
    omega, r0, a = 25.0, 0.5, 0.8
    model = uniform_model(omega / REFERENCE_FREQUENCY, 4, root=r0)
    G = model.coriolis
    assert np.abs(G + G.T).max() == 0.0
    velocity = np.zeros(model.dof_count)
    velocity[model.field_dofs(ModeKind.AXIAL)] = a
    force = -(G @ velocity)  # M q_tt = -G q_t - K q + F
    translation = model.node_values(force, NodalField.LAG).sum()
    assert translation == pytest.approx(-2 * omega * a * MASS * LENGTH, rel=1e-13)
    rotation = np.zeros(model.dof_count)
    rotation[[model.node_dof(n, NodalField.LAG) for n in range(model.node_radius.size)]] = model.node_radius
    rotation[[model.node_dof(n, NodalField.LAG_SLOPE) for n in range(model.node_radius.size)]] = 1.0
    R = r0 + LENGTH
    assert rotation @ force == pytest.approx(-2 * omega * a * MASS * (R**2 - r0**2) / 2, rel=1e-13)


# ---------------------------------------------------------------- rotating cantilever frequencies


def test_nonrotating_cantilever_frequencies_are_the_exact_euler_bernoulli_values():
    """Roots of cos(bL) cosh(bL) = -1 give lambda = (bL)^2 = 3.5160, 22.0345, 61.6972."""
    exact = [brentq(lambda b: math.cos(b) * math.cosh(b) + 1, lo, hi, xtol=1e-15) ** 2
             for lo, hi in ((1.5, 2.5), (4.0, 5.0), (7.5, 8.2))]
    assert exact == pytest.approx([3.5160, 22.0345, 61.6972], abs=5e-5)
    modes = natural_modes(uniform_model(0.0, 48), 12)
    computed = nondimensional(modes, ModeKind.FLAP)
    assert computed == pytest.approx([3.5160, 22.0345, 61.6972], rel=1e-4)
    assert computed == pytest.approx(exact, rel=1e-6)  # O(h^4): 48 elements, third mode 5e-7 high


@pytest.mark.parametrize("nu", sorted(PUBLISHED_ROTATING_CANTILEVER))
def test_rotating_cantilever_flap_frequencies_match_the_published_table(nu):
    """Wright et al. 1982, Table 1 (Hodges & Rutkowski 1981, Table 1): first three flap frequencies of a uniform
    rotating cantilever, to the table's four decimals (|error| < 1e-4: rounding 5e-5 plus the FE error of 48
    elements, at most 3e-5 in the third mode)."""
    modes = natural_modes(uniform_model(nu, 48), 14)
    assert nondimensional(modes, ModeKind.FLAP) == pytest.approx(PUBLISHED_ROTATING_CANTILEVER[nu], abs=1e-4)


@pytest.mark.parametrize("nu", [1, 4, 8, 12])
def test_lag_frequencies_are_the_flap_frequencies_shifted_by_omega_squared(nu):
    """Equal flap and lag stiffness (any pitch): the lag equation has the extra -m Omega^2 v term, so
    omega_lag^2 = omega_flap^2 - Omega^2 with the same mode shapes (Southwell); with the table:
    lambda_lag = sqrt(lambda_flap^2 - nu^2)."""
    modes = natural_modes(uniform_model(nu, 48, lag_ratio=1.0, pitch=0.4), 18)
    flap, lag = nondimensional(modes, ModeKind.FLAP), nondimensional(modes, ModeKind.LAG)
    assert lag**2 == pytest.approx(flap**2 - nu**2, rel=1e-9)
    published = np.array(PUBLISHED_ROTATING_CANTILEVER[nu])
    assert lag == pytest.approx(np.sqrt(published**2 - nu**2), abs=2e-4)


def test_frequency_error_converges_at_fourth_order():
    """Hermite cubic elements: eigenvalue error O(h^{2(p+1-m)}) = O(h^4) (Strang & Fix 1973, ch. 6); measured on
    the first three flap frequencies at nu = 6 against the shooting solution, meshes of 6, 12 and 24 elements."""
    nu = 6.0
    omega = nu * REFERENCE_FREQUENCY
    exact = np.array([shooting_frequency(uniform_beam(), 0.0, 0.0, omega, g * REFERENCE_FREQUENCY)
                      for g in PUBLISHED_ROTATING_CANTILEVER[6]])
    errors = np.array([natural_modes(uniform_model(nu, n), 14).frequencies_of(ModeKind.FLAP)[:3] / exact - 1
                       for n in (6, 12, 24)])
    assert np.all(errors > 0)  # Rayleigh-Ritz: upper bounds
    orders = np.log2(errors[:-1] / errors[1:])
    assert np.all(orders[-1] > 3.9) and np.all(orders < 4.1), orders
    assert orders[0] == pytest.approx(4.0, abs=0.15)


def test_hub_offset_frequencies_agree_with_the_shooting_solution():
    """Root at r0 = L (hub offset ratio 1) raises the tension: FE (40 elements) and shooting agree to the O(h^4)
    error, below 2e-6 for the first three flap and first two lag modes."""
    nu, root = 4.0, LENGTH
    modes = natural_modes(uniform_model(nu, 40, root=root, lag_ratio=3.0), 16)
    omega = nu * REFERENCE_FREQUENCY
    properties = uniform_beam(root=root, lag_ratio=3.0)
    for kind, count in ((ModeKind.FLAP, 3), (ModeKind.LAG, 2)):
        for computed in modes.frequencies_of(kind)[:count]:
            assert computed == pytest.approx(shooting_frequency(properties, 0.0, 0.0, omega, computed), rel=2e-6)


def test_hinged_root_has_the_rigid_flap_mode_at_one_per_rev_and_the_rigid_lag_mode_at_zero():
    """Hinges at the rotation axis: w = a x satisfies -(T w')' = m Omega^2 w (omega = Omega, flap 1/rev) and v = a x
    satisfies -(T v')' - m Omega^2 v = 0 (omega = 0), for any mass distribution. The rigid vectors are exact FE
    vectors, so K x = Omega^2 M x and K x = 0 hold to rounding; the eigen-solver returns them."""
    omega = 48.0
    table = xv15_section_properties(load_config().parameters)
    model = assemble_rotating_beam(table, ControlPitch(0.3, 0.4), omega, blade_mesh(0.0, table.tip_radius, 20, (0.4,)),
                                   RootBoundary.HINGED)
    for value_field, slope_field, eigenvalue in ((NodalField.FLAP, NodalField.FLAP_SLOPE, omega**2),
                                                 (NodalField.LAG, NodalField.LAG_SLOPE, 0.0)):
        rigid = np.zeros(model.dof_count)
        nodes = range(model.node_radius.size)
        rigid[[model.node_dof(n, value_field) for n in nodes]] = model.node_radius
        rigid[[model.node_dof(n, slope_field) for n in nodes]] = 1.0
        residual = model.reduced(model.stiffness @ rigid - eigenvalue * (model.mass @ rigid))
        assert np.abs(residual).max() < 1e-12 * np.abs(model.stiffness).max()
    modes = natural_modes(model, 3)
    assert modes.kinds[:2] == (ModeKind.LAG, ModeKind.FLAP)
    assert abs(modes.frequency_squared[0]) < 1e-8 * omega**2
    assert modes.frequency_per_rev[1] == pytest.approx(1.0, rel=1e-9)


def test_full_pitch_exchanges_the_flap_and_lag_stiffnesses():
    """theta = 90 deg: the chord stands normal to the rotor plane, so flap bends with EI_lag and lag with EI_flap:
    omega_flap(EI_flap, EI_lag, 90 deg) = omega_flap(EI_lag as flap stiffness, 0 deg) and the lag frequencies are
    those of the 0-deg blade with EI_flap in the lag plane, each lag omega^2 = omega_flap(EI_flap)^2 - Omega^2."""
    nu = 5.0
    pitched = natural_modes(uniform_model(nu, 16, lag_ratio=4.0, pitch=math.pi / 2), 16)
    plain = natural_modes(uniform_model(nu, 16, lag_ratio=1.0), 16)
    flap_plain = nondimensional(plain, ModeKind.FLAP)
    assert nondimensional(pitched, ModeKind.LAG) ** 2 == pytest.approx(flap_plain**2 - nu**2, rel=1e-9)
    stiff_flap = SpanwiseSectionProperties.uniform(0.0, LENGTH, MASS, 4 * FLAP_EI, 4 * FLAP_EI, 1e4, 1e9, 0.01, 0.0)
    stiff = natural_modes(assemble_rotating_beam(stiff_flap, ControlPitch(0.0), nu * REFERENCE_FREQUENCY,
                                                 blade_mesh(0.0, LENGTH, 16), RootBoundary.CLAMPED), 16)
    assert nondimensional(pitched, ModeKind.FLAP, 2) == pytest.approx(nondimensional(stiff, ModeKind.FLAP, 2),
                                                                      rel=1e-9)


@pytest.mark.parametrize("pitch_deg", [0.0, 30.0, 60.0])
def test_torsion_frequencies_include_the_propeller_moment(pitch_deg):
    """Uniform clamped-free torsion: omega_k^2 = GJ ((2k - 1) pi / 2L)^2 / I_theta
    + Omega^2 (I_c - I_t) cos(2 theta) / I_theta (propeller moment, Hodges & Dowell 1974); quadratic elements
    converge at O(h^4): 40 elements are within 2e-6 for the first three modes."""
    GJ, chordwise, thicknesswise, omega = 1.0e4, 0.008, 0.002, 300.0
    theta = math.radians(pitch_deg)
    properties = SpanwiseSectionProperties.uniform(0.0, LENGTH, MASS, 1e6, 1e7, GJ, 1e10, chordwise, thicknesswise)
    model = assemble_rotating_beam(properties, ControlPitch(theta), omega, blade_mesh(0.0, LENGTH, 40),
                                   RootBoundary.CLAMPED)
    computed = natural_modes(model, 12).frequencies_of(ModeKind.TORSION)[:3]
    k = np.arange(1, 4)
    inertia = chordwise + thicknesswise
    exact = np.sqrt(GJ * ((2 * k - 1) * math.pi / (2 * LENGTH)) ** 2 / inertia
                    + omega**2 * (chordwise - thicknesswise) * math.cos(2 * theta) / inertia)
    assert computed == pytest.approx(exact, rel=2e-6)


def test_steady_propeller_moment_turns_the_chord_towards_the_rotor_plane():
    """Uniform blade, pitch theta, tip free: phi'' GJ = K_p phi - f, f = -Omega^2 (I_c - I_t) sin theta cos theta,
    K_p = Omega^2 (I_c - I_t) cos 2 theta: phi = (f / K_p)(1 - cosh(a (L - x)) / cosh(a L)), a^2 = K_p / GJ."""
    GJ, chordwise, omega, theta = 2.0e3, 0.01, 100.0, math.radians(30.0)
    properties = SpanwiseSectionProperties.uniform(0.0, LENGTH, MASS, 1e6, 1e7, GJ, 1e10, chordwise, 0.0)
    model = assemble_rotating_beam(properties, ControlPitch(theta), omega, blade_mesh(0.0, LENGTH, 16),
                                   RootBoundary.CLAMPED)
    twist = model.node_values(static_deflection(model, model.propeller_moment_load), NodalField.TORSION)
    moment = -omega**2 * chordwise * math.sin(theta) * math.cos(theta)
    stiffness = omega**2 * chordwise * math.cos(2 * theta)
    a = math.sqrt(stiffness / GJ)
    x = model.node_radius
    expected = moment / stiffness * (1 - np.cosh(a * (LENGTH - x)) / math.cosh(a * LENGTH))
    assert twist == pytest.approx(expected, rel=1e-7, abs=1e-14)
    assert twist[-1] < 0.0  # nose down, towards flat


def test_modes_of_the_uniform_untwisted_beam_are_pure():
    """Without pitch or offsets, flap, lag, torsion and axial motions decouple: every mode has one energy fraction
    equal to one; with pitch 45 deg and EI_lag != EI_flap the bending modes are mixtures of lag and flap."""
    modes = natural_modes(uniform_model(3.0, 10, axial=1e6), 12)
    assert np.sort(modes.energy_fractions, axis=1)[:, -1] == pytest.approx(np.ones(12), abs=1e-10)
    assert set(modes.kinds) == set(ModeKind)
    mixed = natural_modes(uniform_model(3.0, 10, pitch=math.pi / 4), 2)
    assert np.all(mixed.energy_fractions[:, 1:3] > 0.05)
    assert mixed.energy_fractions.sum(axis=1) == pytest.approx([1.0, 1.0], rel=1e-14)


# ---------------------------------------------------------------- the XV-15 blade


@pytest.fixture(scope="module")
def parameters():
    return load_config().parameters


def test_untwisted_xv15_blade_agrees_with_the_shooting_solution(parameters):
    """Nonuniform blade (deck m, EI_flap, EI_lag, piecewise linear), pretwist removed so flap and lag decouple,
    clamped at r = 0, 48 rad/s: FE with a node at every other deck station (100 elements) and shooting agree to
    the O(h^4) error (measured 6e-8 flap, 6e-7 lag; asserted 2e-6)."""
    table = xv15_section_properties(parameters)
    untwisted = dataclasses.replace(table, pretwist=np.zeros_like(table.pretwist))
    omega = parameters.rotor.rotational_speed
    model = assemble_rotating_beam(untwisted, ControlPitch(0.0), omega, blade_mesh(0.0, table.tip_radius, 100),
                                   RootBoundary.CLAMPED)
    modes = natural_modes(model, 4)
    for kind in (ModeKind.FLAP, ModeKind.LAG):
        computed = modes.frequencies_of(kind)[0]
        assert computed == pytest.approx(shooting_frequency(untwisted, 0.0, 0.0, omega, computed), rel=2e-6)


@pytest.mark.parametrize("collective_deg", [0.0, 30.0, 70.0])
def test_twisted_xv15_blade_flap_lag_coupling_agrees_with_the_shooting_solution(parameters, collective_deg):
    """Deck pretwist plus collective outboard of the pitch bearing (0.11 R): the structural flap-lag coupling of
    eq 13 in the first two bending modes, FE (80 elements, node at the bearing) against the coupled shooting
    solution; the FE error at this mesh (kinks of the deck between nodes) is below 2e-5."""
    omega = parameters.rotor.rotational_speed
    table = xv15_section_properties(parameters)
    bearing = parameters.elastic_blade.pitch_bearing_radius_fraction * parameters.rotor.radius
    collective = math.radians(collective_deg)
    model = assemble_rotating_beam(table, ControlPitch(collective, bearing), omega,
                                   xv15_blade_mesh(parameters, 80), RootBoundary.CLAMPED)
    for computed in natural_modes(model, 2).frequency:
        assert computed == pytest.approx(shooting_frequency(table, collective, bearing, omega, computed), rel=2e-5)


def test_xv15_cantilever_frequencies_at_zero_collective(parameters):
    """reference/README (computed by others, not measured, two decimals): cantilevered flap ~1.52/rev, lag
    ~1.78/rev at 458 rpm. Found here, converged to four significant digits (40 and 80 elements agree to 1e-4):
    with the deck pretwist (flap-lag coupled through eq 13) flap 1.481, lag 1.779/rev; with the pretwist removed
    (uncoupled bending) 1.517 and 1.772/rev. The lag frequency agrees with 1.78 to its two decimals; the coupled
    flap frequency is 2.6 % below 1.52, the uncoupled one rounds to 1.52: the reference value most likely ignored
    the twist coupling (or used root conditions not in the deck). Nothing is tuned.
    """
    tables = [xv15_frequencies_versus_collective(parameters, np.array([0.0]), n) for n in (40, 80)]
    for attribute in ("flap_frequency_per_rev", "lag_frequency_per_rev"):
        assert getattr(tables[0], attribute) == pytest.approx(getattr(tables[1], attribute), rel=1e-4)
    coupled = tables[1]
    assert round(float(coupled.lag_frequency_per_rev[0]), 2) == 1.78
    assert float(coupled.flap_frequency_per_rev[0]) == pytest.approx(1.481, abs=5e-4)
    table = xv15_section_properties(parameters)
    untwisted = dataclasses.replace(table, pretwist=np.zeros_like(table.pretwist))
    model = assemble_rotating_beam(untwisted, ControlPitch(0.0), parameters.rotor.rotational_speed,
                                   xv15_blade_mesh(parameters, 80), RootBoundary.CLAMPED)
    modes = natural_modes(model, 3)
    assert round(float(modes.frequency_per_rev[modes.indices_of(ModeKind.FLAP)[0]]), 2) == 1.52


def test_xv15_in_plane_mode_softens_as_collective_turns_the_principal_axes(parameters):
    """Collective turns the principal axes outboard of the non-pitching yoke (reference/README): the lower bending
    mode falls monotonically with collective while becoming in-plane (lag energy fraction from 0.23 at 0 deg to
    > 0.99 at 70 deg); the mode classified lag (dominant in-plane energy) falls from 1.78/rev at 0 deg to
    ~1.15/rev at 70 deg. The upper mode rises (the two veer near 12 deg, where the lag label changes mode)."""
    collectives = np.radians(np.arange(0.0, 71.0, 10.0))
    table = xv15_frequencies_versus_collective(parameters, collectives, 40, mode_count=2)
    lower, upper = table.mode_frequency_per_rev[:, 0], table.mode_frequency_per_rev[:, 1]
    assert np.all(np.diff(lower) < 0.0)
    assert np.all(np.diff(upper) > 0.0)
    assert table.mode_kinds[0] == (ModeKind.FLAP, ModeKind.LAG)
    assert table.mode_kinds[-1] == (ModeKind.LAG, ModeKind.FLAP)
    assert table.lag_energy_fraction_of_lag_mode[-1] > 0.99
    assert table.lag_frequency_per_rev[-1] < 0.7 * table.lag_frequency_per_rev[0]
    assert np.all(np.diff(table.lag_frequency_per_rev[2:]) < 0.0)


# ---------------------------------------------------------------- errors


def test_invalid_inputs_raise_actionable_errors():
    properties = uniform_beam()
    with pytest.raises(BeamModelError, match="section properties are given from"):
        assemble_rotating_beam(uniform_beam(root=0.5), ControlPitch(0.0), 10.0, blade_mesh(0.2, 0.5 + LENGTH, 4),
                               RootBoundary.CLAMPED)
    with pytest.raises(BeamModelError, match="must be the tip"):
        assemble_rotating_beam(properties, ControlPitch(0.0), 10.0, blade_mesh(0.0, 0.9 * LENGTH, 4),
                               RootBoundary.CLAMPED)
    with pytest.raises(BeamModelError, match="'lag_bending_stiffness' has 3 values"):
        dataclasses.replace(properties, lag_bending_stiffness=np.ones(3))
    with pytest.raises(BeamModelError, match="strictly increasing"):
        dataclasses.replace(properties, radius=np.array([1.0, 1.0]))
    with pytest.raises(BeamModelError, match="singular"):
        model = uniform_model(0.0, 3, boundary=RootBoundary.HINGED)
        static_deflection(model, tip_load(model, NodalField.FLAP, 1.0))
    with pytest.raises(BeamModelError, match="non-rotating"):
        natural_modes(uniform_model(0.0, 3), 2).frequency_per_rev
