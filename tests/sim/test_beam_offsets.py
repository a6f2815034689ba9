"""Mass-centre and tension-centre offsets in the linear 15-DOF rotating-beam element (``sim.structure.beam_element``).

Energies (module docstring of ``sim.structure.beam_element``; Hodges & Dowell 1974, NASA TN D-7818): the section mass m at the
mass centre, chordwise offset e_g from the elastic axis,
    X = x + u - e_g (cos th v' + sin th w'),  Y = v + e_g cos th,  Z = w + e_g sin th,   th = th1 + phi,
    T_kin = 1/2 int m [(X_t - Omega Y)^2 + (Y_t + Omega X)^2 + Z_t^2] + 1/2 int (I_theta - m e_g^2) phi_t^2
            + 1/2 int Omega^2 [(I_c - m e_g^2) cos^2 th + I_t sin^2 th],
and the tension-centre offset e_A, U_A = -int T e_A (v'' cos th + w'' sin th), added to the strain energy
    U = 1/2 int [EA u'^2 + EI_vv v''^2 + 2 EI_vw v'' w'' + EI_ww w''^2 + GJ phi'^2 + T (v'^2 + w'^2)].

Known answers: the exact coupled bending-torsion frequencies of the Goland wing (uniform cantilever, characteristic
determinant of the coupled ODEs), the closed-form kinetic energy of rigid motions of the offset section, an
independent second-order expansion of these energies (``Taylor2`` below, automatic: no hand expansion) that the
element must equal, a ``scipy.integrate.solve_bvp`` solution of the hand-derived Euler-Lagrange equations for the
static deflection with the fourth-order convergence of the elements, and a Rayleigh-Ritz solution (Legendre
polynomials, the same energies through ``Taylor2``) for the rotating frequencies, with and without the gyroscopic
terms.
"""

import math

import numpy as np
import pytest
from scipy.integrate import quad, solve_bvp
from scipy.linalg import eigh
from scipy.optimize import brentq

from sim.structure.beam_element import (
    ControlPitch,
    SpanwiseSectionProperties,
    gauss_legendre_on_interval,
    rotating_beam_element_matrices,
    shape_functions,
)
from sim.structure.rotating_beam import (
    ModeKind,
    NodalField,
    RootBoundary,
    assemble_rotating_beam,
    blade_mesh,
    natural_modes,
    static_deflection,
)

OFFSET_FIELDS = ("mass_centre_offset_stiffness", "tension_centre_offset_stiffness", "mass_centre_offset_load",
                 "tension_centre_offset_load")


class Taylor2:
    """A function of the variables z to second order at z = 0, at each of P points: c + L z + 1/2 z^T Q z.

    c (P,), L (P, n), Q (P, n, n). Products and cos/sin keep the terms up to second order exactly (chain rule), so
    an energy written with these objects yields its exact value, gradient and Hessian at z = 0.
    """

    __array_ufunc__ = None  # numpy arrays defer to the reflected operators below

    def __init__(self, c, linear, quadratic):
        self.c, self.L, self.Q = c, linear, quadratic

    @classmethod
    def variable(cls, rows):
        """The linear function rows @ z at each point (rows: (P, n))."""
        points, n = rows.shape
        return cls(np.zeros(points), rows, np.zeros((points, n, n)))

    def _lift(self, other):
        if isinstance(other, Taylor2):
            return other
        other = np.broadcast_to(np.asarray(other, float), self.c.shape)
        return Taylor2(other, np.zeros_like(self.L), np.zeros_like(self.Q))

    def __add__(self, other):
        other = self._lift(other)
        return Taylor2(self.c + other.c, self.L + other.L, self.Q + other.Q)

    __radd__ = __add__

    def __neg__(self):
        return Taylor2(-self.c, -self.L, -self.Q)

    def __sub__(self, other):
        return self + (-self._lift(other))

    def __rsub__(self, other):
        return self._lift(other) - self

    def __mul__(self, other):
        if not isinstance(other, Taylor2):
            factor = np.asarray(other, float)
            return Taylor2(self.c * factor, self.L * factor[..., None], self.Q * factor[..., None, None])
        outer = np.einsum("pi,pj->pij", self.L, other.L)
        return Taylor2(self.c * other.c,
                       self.c[:, None] * other.L + other.c[:, None] * self.L,
                       self.c[:, None, None] * other.Q + other.c[:, None, None] * self.Q + outer
                       + np.swapaxes(outer, 1, 2))

    __rmul__ = __mul__

    def _compose(self, value, first, second):
        outer = np.einsum("pi,pj->pij", self.L, self.L)
        return Taylor2(value, first[:, None] * self.L, first[:, None, None] * self.Q + second[:, None, None] * outer)

    def cos(self):
        return self._compose(np.cos(self.c), -np.sin(self.c), -np.cos(self.c))

    def sin(self):
        return self._compose(np.sin(self.c), np.cos(self.c), -np.sin(self.c))


def lagrangian_matrices(fields, x, weight, section, pitch, tension, rotational_speed):
    """M, G, K, F of M q_tt + G q_t + K q = F from the Lagrangian T_kin - U - U_A (module docstring), expanded
    automatically (``Taylor2``) in z = [q, q_t] about the undeformed blade.

    ``fields``: rows (P, n) of u, u', v, v', v'', w, w', w'', phi, phi' in the coefficients q (the velocities use the
    same rows); ``section``: m, EA, EI_flap, EI_lag, GJ, I_c, I_t, e_g, e_A at the points; ``pitch`` th1; ``tension``
    T. With L = c + g z + 1/2 z^T H z: M = H_pp, G = H_pq - H_qp, K = -H_qq, F = g_q.
    """
    n = fields["u"].shape[1]
    zero = np.zeros_like(fields["u"])

    def position(name):
        return Taylor2.variable(np.hstack([fields[name], zero]))

    def velocity(name):
        return Taylor2.variable(np.hstack([zero, fields[name]]))

    u, v, w, phi = (position(k) for k in ("u", "v", "w", "phi"))
    dv, dw, ddv, ddw, du, dphi = (position(k) for k in ("v'", "w'", "v''", "w''", "u'", "phi'"))
    u_t, v_t, w_t, phi_t, dv_t, dw_t = (velocity(k) for k in ("u", "v", "w", "phi", "v'", "w'"))
    m, e_g, e_a = section["m"], section["e_g"], section["e_A"]
    theta = phi + pitch
    cos, sin = theta.cos(), theta.sin()
    omega = rotational_speed
    big_x = x + u - e_g * (cos * dv + sin * dw)
    big_y = v + e_g * (cos * (1.0 - 0.5 * dv * dv) - sin * dv * dw)  # eq 8's d_y, second order in the slopes
    # time derivatives of X, Y, Z by the chain rule (th_t = phi_t)
    x_t = u_t - e_g * (cos * dv_t + sin * dw_t + (cos * dw - sin * dv) * phi_t)
    y_t = v_t - e_g * (sin * phi_t + cos * dv * dv_t + sin * (dv_t * dw + dv * dw_t))  # to second order
    z_t = w_t + e_g * cos * phi_t
    c1, s1 = np.cos(pitch), np.sin(pitch)
    kinetic = (0.5 * m * ((x_t - omega * big_y) * (x_t - omega * big_y) + (y_t + omega * big_x) * (y_t + omega * big_x)
                          + z_t * z_t)
               + 0.5 * (section["I_c"] + section["I_t"] - m * e_g**2) * phi_t * phi_t
               + 0.5 * omega**2 * ((section["I_c"] - m * e_g**2) * cos * cos + section["I_t"] * sin * sin))
    ei_vv = section["EI_lag"] * c1**2 + section["EI_flap"] * s1**2
    ei_ww = section["EI_flap"] * c1**2 + section["EI_lag"] * s1**2
    ei_vw = (section["EI_lag"] - section["EI_flap"]) * s1 * c1
    strain = 0.5 * (section["EA"] * du * du + ei_vv * ddv * ddv + 2.0 * ei_vw * ddv * ddw + ei_ww * ddw * ddw
                    + section["GJ"] * dphi * dphi + tension * (dv * dv + dw * dw))
    tension_offset = -tension * e_a * (ddv * cos + ddw * sin)
    lagrangian = kinetic - strain - tension_offset
    hessian = np.einsum("p,pij->ij", weight, lagrangian.Q)
    gradient = np.einsum("p,pi->i", weight, lagrangian.L)
    h_qq, h_qp, h_pq, h_pp = hessian[:n, :n], hessian[:n, n:], hessian[n:, :n], hessian[n:, n:]
    return h_pp, h_pq - h_qp, -h_qq, gradient[:n]


def tension_at(x, mass, rotational_speed, tip):
    """T(x) = Omega^2 int_x^R m r dr by adaptive quadrature (``mass`` a callable)."""
    return np.array([rotational_speed**2 * quad(lambda r: mass(r) * r, a, tip, epsabs=0.0, epsrel=1e-13)[0]
                     for a in np.atleast_1d(x)])


def section_at(properties, x):
    names = {"m": "mass_per_length", "EA": "axial_stiffness", "EI_flap": "flap_bending_stiffness",
             "EI_lag": "lag_bending_stiffness", "GJ": "torsional_stiffness", "I_c": "chordwise_mass_moment",
             "I_t": "thicknesswise_mass_moment", "e_g": "mass_centre_offset", "e_A": "tension_centre_offset"}
    return {key: properties.interpolate(name, x) for key, name in names.items()}


def offset_beam(root=0.3, tip=2.3, pitch=0.0, mass_centre=0.05, tension_centre=0.03, torsion=2.0e3,
                chordwise=0.01, thicknesswise=0.001):
    """The uniform test beam of the rotating cases (SI): m = 3 kg/m, EI_flap = 5e4, EI_lag = 5e5 N m^2, EA = 1e8 N."""
    return SpanwiseSectionProperties.uniform(root, tip, 3.0, 5.0e4, 5.0e5, torsion, 1.0e8, chordwise, thicknesswise,
                                             pretwist=pitch, mass_centre_offset=mass_centre,
                                             tension_centre_offset=tension_centre)


ROTATING_SPEED = 90.0  # [rad/s], about 2.8 sqrt(EI_flap / (m L^4)) for the test beam


# ---------------------------------------------------------------- invariants and the exact energy of one element


def nonuniform_twisted_section():
    """Three stations with every property varying, pretwist, both offsets (I_c >= m e_g^2 everywhere)."""
    return SpanwiseSectionProperties(
        radius=np.array([0.4, 1.1, 1.9]),
        mass_per_length=np.array([4.0, 3.0, 2.5]),
        flap_bending_stiffness=np.array([6e4, 4e4, 3e4]),
        lag_bending_stiffness=np.array([5e5, 4e5, 2e5]),
        torsional_stiffness=np.array([3e3, 2e3, 1.5e3]),
        axial_stiffness=np.array([2e8, 1.5e8, 1e8]),
        chordwise_mass_moment=np.array([0.02, 0.015, 0.012]),
        thicknesswise_mass_moment=np.array([0.002, 0.001, 0.001]),
        pretwist=np.array([0.3, 0.1, -0.15]),
        mass_centre_offset=np.array([0.04, -0.02, 0.05]),
        tension_centre_offset=np.array([-0.03, 0.02, 0.06]),
    )


def test_element_equals_the_second_order_expansion_of_the_energies():
    """The element matrices (M, G, K = all stiffness parts, F = all loads) equal the Hessian and gradient of the
    Lagrangian T_kin - U - U_A of the module docstring, expanded automatically (``Taylor2``) in the element DOFs,
    for a nonuniform, twisted section with both offsets and a pitch bearing inside the element (10-point Gauss on each
    smooth part, T by adaptive quadrature): the FE holds every term of the expansion exactly and counts none twice
    (the m e_g^2 parts of the propeller moment included)."""
    properties = nonuniform_twisted_section()
    control = ControlPitch(0.25, pitch_bearing_radius=1.4)
    start, length, omega = 0.7, 0.9, 70.0
    edges = np.array([0.7, 1.1, 1.4, 1.6])
    x, weight = (a.ravel() for a in gauss_legendre_on_interval(edges[:-1], edges[1:], 10))
    shapes = shape_functions((x - start) / length, length)
    blocks = {
        "u": (shapes.axial, 0), "u'": (shapes.axial_slope, 0), "v": (shapes.bending, 4),
        "v'": (shapes.bending_slope, 4),
        "v''": (shapes.bending_curvature, 4), "w": (shapes.bending, 8), "w'": (shapes.bending_slope, 8),
        "w''": (shapes.bending_curvature, 8), "phi": (shapes.torsion, 12), "phi'": (shapes.torsion_slope, 12),
    }
    fields = {}
    for name, (block, first) in blocks.items():
        rows = np.zeros((x.size, 15))
        rows[:, first:first + block.shape[1]] = block
        fields[name] = rows
    mass = lambda r: np.interp(r, properties.radius, properties.mass_per_length)
    tension = tension_at(x, mass, omega, properties.tip_radius)
    pitch = properties.interpolate("pretwist", x) + control.at(x)
    expected = lagrangian_matrices(fields, x, weight, section_at(properties, x), pitch, tension, omega)
    element = rotating_beam_element_matrices(start, length, properties, control, omega)
    for name, got, want in zip(("mass", "coriolis", "stiffness", "load"),
                               (element.mass[0], element.coriolis[0], element.stiffness[0], element.load[0]),
                               expected):
        scale = np.abs(want).max()
        assert np.abs(got - want).max() <= 1e-11 * scale, name
    assert np.abs(expected[2][12:, 4:12]).max() > 0.0  # the torsion-bending offset couplings are present


def test_zero_offsets_give_exactly_zero_offset_terms_and_unchanged_matrices():
    """Without offsets the new matrices and loads are exactly zero and mass, Coriolis and the other parts are the
    same numbers (bit for bit) as with the offset fields removed from the computation: the offset terms of the
    module docstring all carry e_g or e_A as a factor."""
    plain = offset_beam(pitch=0.3, mass_centre=0.0, tension_centre=0.0)
    element = rotating_beam_element_matrices(np.array([0.3, 1.3]), np.array([1.0, 1.0]), plain, ControlPitch(0.1),
                                             ROTATING_SPEED)
    for name in OFFSET_FIELDS:
        assert not np.any(getattr(element, name)), name
    offset = offset_beam(pitch=0.3, mass_centre=0.0, tension_centre=0.02)
    with_tension_offset = rotating_beam_element_matrices(np.array([0.3, 1.3]), np.array([1.0, 1.0]), offset,
                                                         ControlPitch(0.1), ROTATING_SPEED)
    for name in ("elastic_stiffness", "tension_stiffness", "centrifugal_softening_stiffness",
                 "propeller_moment_stiffness", "mass", "coriolis", "centrifugal_axial_load", "propeller_moment_load",
                 "mass_centre_offset_stiffness", "mass_centre_offset_load"):
        np.testing.assert_array_equal(getattr(with_tension_offset, name), getattr(element, name), err_msg=name)


def test_mass_is_symmetric_coriolis_skew_and_offset_stiffness_symmetric():
    """Structure of the quadratic forms: M = H_pp and K = -H_qq are Hessians (symmetric), G = H_pq - H_qp is skew;
    the offset stiffness parts are symmetric on their own (they come from U_g and U_A)."""
    element = rotating_beam_element_matrices(np.array([0.4, 0.9, 1.4]), np.array([0.5, 0.5, 0.5]),
                                             nonuniform_twisted_section(), ControlPitch(0.2, 0.6), 80.0)
    for name in ("mass", "mass_centre_offset_stiffness", "tension_centre_offset_stiffness", "stiffness"):
        matrix = getattr(element, name)
        np.testing.assert_allclose(matrix, np.swapaxes(matrix, 1, 2), rtol=0, atol=1e-13 * np.abs(matrix).max(),
                                   err_msg=name)
    np.testing.assert_array_equal(element.coriolis, -np.swapaxes(element.coriolis, 1, 2))
    assert np.abs(element.mass_centre_offset_stiffness).max() > 0.0
    assert np.abs(element.tension_centre_offset_stiffness).max() > 0.0


def test_mass_matrix_gives_the_kinetic_energy_of_rigid_motions_of_the_offset_section():
    """Rigid motions of the whole (unconstrained) blade, unit rates, against the closed-form kinetic energy of the
    offset section (mass centre at (x, e_g cos th1, e_g sin th1)):
    - pitch phi_t = 1: q^T M q = int I_theta dx (I_theta = I_c + I_t about the elastic axis);
    - heave w_t = 1 with pitch: the static-moment coupling q_w^T M q_phi = int m e_g cos th1 dx, and for lag
      v_t = 1: q_v^T M q_phi = -int m e_g sin th1 dx (velocity of the mass centre phi_t e_x x r_cg);
    - yaw about the shaft (v = x, unit rate): the mass centre moves at (-e_g cos th1, x, 0), so
      q^T M q = int m (x^2 + e_g^2 cos^2 th1) dx, and about the y axis (w = -x): int m (x^2 + e_g^2 sin^2 th1) dx."""
    properties = nonuniform_twisted_section()
    control = ControlPitch(0.2, 0.9)
    nodes = blade_mesh(0.4, 1.9, 12, (0.9, 1.1))
    model = assemble_rotating_beam(properties, control, 0.0, nodes, RootBoundary.CLAMPED)
    value = lambda name, r: np.interp(r, properties.radius, getattr(properties, name))
    pitch = lambda r: value("pretwist", r) + control.at(r)
    breaks = [0.9, 1.1]

    def integral(f):
        return quad(f, 0.4, 1.9, points=breaks, epsabs=0.0, epsrel=1e-13, limit=200)[0]

    def field(kind):
        q = np.zeros(model.dof_count)
        q[model.field_dofs(kind)] = 1.0
        if kind in (ModeKind.LAG, ModeKind.FLAP):
            slope = NodalField.LAG_SLOPE if kind is ModeKind.LAG else NodalField.FLAP_SLOPE
            q[[model.node_dof(n, slope) for n in range(nodes.size)]] = 0.0
        return q

    pitch_rate, heave, lag = field(ModeKind.TORSION), field(ModeKind.FLAP), field(ModeKind.LAG)
    m, e = (lambda r: value("mass_per_length", r)), (lambda r: value("mass_centre_offset", r))
    inertia = integral(lambda r: value("chordwise_mass_moment", r) + value("thicknesswise_mass_moment", r))
    assert pitch_rate @ model.mass @ pitch_rate == pytest.approx(inertia, rel=1e-12)
    assert heave @ model.mass @ pitch_rate == pytest.approx(integral(lambda r: m(r) * e(r) * math.cos(pitch(r))),
                                                            rel=1e-12)
    assert lag @ model.mass @ pitch_rate == pytest.approx(-integral(lambda r: m(r) * e(r) * math.sin(pitch(r))),
                                                          rel=1e-12)

    def rotation(values, slopes):
        q = np.zeros(model.dof_count)
        q[[model.node_dof(n, values) for n in range(nodes.size)]] = nodes
        q[[model.node_dof(n, slopes) for n in range(nodes.size)]] = 1.0
        return q

    yaw = rotation(NodalField.LAG, NodalField.LAG_SLOPE)
    assert yaw @ model.mass @ yaw == pytest.approx(
        integral(lambda r: m(r) * (r**2 + (e(r) * math.cos(pitch(r)))**2)), rel=1e-11)
    tilt = -rotation(NodalField.FLAP, NodalField.FLAP_SLOPE)
    assert tilt @ model.mass @ tilt == pytest.approx(
        integral(lambda r: m(r) * (r**2 + (e(r) * math.sin(pitch(r)))**2)), rel=1e-11)


# ---------------------------------------------------------------- Goland wing (non-rotating bending-torsion)

# Goland, "The flutter of a uniform cantilever wing", J. Appl. Mech. 12 (1945); the data as used by Banerjee,
# Int. J. Numer. Meth. Eng. 28 (1989) 1283-1298: L = 20 ft, EI = 23.65e6 lb ft^2, GJ = 2.39e6 lb ft^2,
# m = 0.746 slug/ft, I_alpha = 1.943 slug ft^2/ft about the elastic axis (33 % chord), centre of gravity at 43 % chord,
# 0.1 of the 6 ft chord aft of the elastic axis; in SI as below.
GOLAND_LENGTH, GOLAND_EI, GOLAND_GJ = 6.096, 9.77e6, 0.987e6
GOLAND_MASS, GOLAND_INERTIA, GOLAND_CG_AFT = 35.71, 8.64, 0.1829


def goland_exact_frequencies(count):
    """Exact clamped-free frequencies [rad/s] of the coupled equations (harmonic, amplitude w, phi)
        EI w'''' - omega^2 m (w + e phi) = 0,   GJ phi'' + omega^2 (m e w + I_alpha phi) = 0,
    e = e_g cos th (th = 0), by the characteristic determinant: w = A exp(lambda x), phi = B exp(lambda x) with
    (EI lambda^4 - omega^2 m)(GJ lambda^2 + omega^2 I_alpha) + omega^4 m^2 e^2 = 0 (a cubic in lambda^2, six
    lambda), B/A = -omega^2 m e / (GJ lambda^2 + omega^2 I_alpha); boundary conditions w = w' = phi = 0 at the
    root, w'' = w''' = phi' = 0 at the tip; roots of the 6x6 determinant by brentq. The sign of e does not matter."""
    L, ei, gj, m, inertia, e = (GOLAND_LENGTH, GOLAND_EI, GOLAND_GJ, GOLAND_MASS, GOLAND_INERTIA, GOLAND_CG_AFT)

    def determinant(omega):
        squares = np.roots([ei * gj, ei * omega**2 * inertia, -gj * omega**2 * m,
                            omega**4 * (m**2 * e**2 - m * inertia)]).astype(complex)
        lam = np.concatenate([np.sqrt(squares), -np.sqrt(squares)])
        ratio = -omega**2 * m * e / (gj * lam**2 + omega**2 * inertia)
        grow = np.exp(lam * L)
        value = np.linalg.det(np.array([np.ones(6), lam, ratio, lam**2 * grow, lam**3 * grow, ratio * lam * grow]))
        return value.real  # the roots come in +-lambda and conjugate pairs: the determinant is real

    grid = np.linspace(5.0, 400.0, 800)
    values = [determinant(o) for o in grid]
    roots = [brentq(determinant, a, b, xtol=1e-12, rtol=1e-15)
             for a, b, fa, fb in zip(grid[:-1], grid[1:], values[:-1], values[1:]) if fa * fb < 0.0]
    return np.array(roots[:count])


def goland_frequencies(elements, count=3):
    # chordwise offset with th = 0: couples the flap w (out of the chord plane) with phi; lag and axial stiff
    properties = SpanwiseSectionProperties.uniform(0.0, GOLAND_LENGTH, GOLAND_MASS, GOLAND_EI, 100.0 * GOLAND_EI,
                                                   GOLAND_GJ, 1.0e10, GOLAND_INERTIA, 0.0,
                                                   mass_centre_offset=-GOLAND_CG_AFT)
    model = assemble_rotating_beam(properties, ControlPitch(0.0), 0.0, blade_mesh(0.0, GOLAND_LENGTH, elements),
                                   RootBoundary.CLAMPED)
    modes = natural_modes(model, count)
    assert set(modes.kinds) <= {ModeKind.FLAP, ModeKind.TORSION}
    return modes.frequency


def test_goland_wing_coupled_bending_torsion_frequencies_are_exact():
    """Goland wing (data above): the FE with 64 elements gives the exact coupled frequencies 48.152, 95.705,
    243.73 rad/s to 1e-7, converging at fourth order; both lie below the uncoupled bounds of Rayleigh's principle
    (the lowest coupled frequency is below 3.516 sqrt(EI / (m L^4)) = 49.49 rad/s and (pi/2) sqrt(GJ/I_alpha)/L =
    87.1 rad/s of the first uncoupled bending and torsion modes, the pair being pushed apart by the coupling).

    The values 49.6, 97.0 and 248.9 rad/s often quoted as Banerjee's table for this wing are not those of this data
    set: the first exceeds the bound 49.49 rad/s, which no inertial coupling can do; with L = 6.0 m instead of 6.096 m
    the exact values would be 49.65, 97.35, 248.65 rad/s, so the table values are not asserted here."""
    exact = goland_exact_frequencies(3)
    np.testing.assert_allclose(exact, [48.15199, 95.70459, 243.7322], rtol=2e-7)
    bending_bound = 3.5160152 * math.sqrt(GOLAND_EI / (GOLAND_MASS * GOLAND_LENGTH**4))
    torsion_bound = 0.5 * math.pi * math.sqrt(GOLAND_GJ / GOLAND_INERTIA) / GOLAND_LENGTH
    assert exact[0] < min(bending_bound, torsion_bound) and exact[1] > torsion_bound
    fine = goland_frequencies(64)
    np.testing.assert_allclose(fine, exact, rtol=1e-7)
    errors = [np.abs(goland_frequencies(n) / exact - 1.0) for n in (8, 16)]
    orders = np.log2(errors[0] / errors[1])
    assert np.all((orders > 3.8) & (orders < 4.3)), orders


# ---------------------------------------------------------------- rotating, pitched: static deflection (BVP)


def bvp_static_deflection(properties, collective, rotational_speed, radius):
    """Independent static solution of the linear equations, from the Euler-Lagrange equations of the potential
    Pi = U + U_A - T_kin (static, uniform beam, constant th1 = collective, c = cos th1, s = sin th1,
    P = Omega^2 (I_c - I_t), T = m Omega^2 (R^2 - x^2)/2, derived by hand from the module docstring's energies):
        Pi = 1/2 EA u'^2 + 1/2 (EI_vv v''^2 + 2 EI_vw v'' w'' + EI_ww w''^2) + 1/2 GJ phi'^2 + 1/2 T (v'^2 + w'^2)
             - 1/2 Omega^2 m (u^2 + v^2) - Omega^2 m x u + 1/2 P cos 2th1 phi^2 + P s c phi
             + Omega^2 m e_g [u (c v' + s w') - e_g (c v' + s w')^2 / 2 + s v phi - x phi (s v' - c w')
                              + e_g (c^2 v'^2 / 2 + s c v' w')]
             - Omega^2 m e_g [c v - x (c v' + s w')] - T e_A [c v'' + s w'' + phi (c w'' - s v'')].
    For f = v, w with M_f = dPi/df'' and Q_f = M_f' - dPi/df':  M_f' = Q_f + dPi/df', Q_f' = -dPi/df;
    N = EA u', N' = dPi/du; tau = GJ phi', tau' = dPi/dphi. Root clamped (u = v = v' = w = w' = phi = 0), tip free
    (N = M_v = Q_v = M_w = Q_w = tau = 0). Solved by scipy.integrate.solve_bvp; returns u, v, w, phi at ``radius``.
    """
    root, tip = properties.radius[0], properties.tip_radius
    m, ea = properties.mass_per_length[0], properties.axial_stiffness[0]
    gj, e = properties.torsional_stiffness[0], properties.mass_centre_offset[0]
    e_a = properties.tension_centre_offset[0]
    flap, lag = properties.flap_bending_stiffness[0], properties.lag_bending_stiffness[0]
    c, s = math.cos(collective), math.sin(collective)
    stiffness = np.array([[lag * c * c + flap * s * s, (lag - flap) * s * c],
                          [(lag - flap) * s * c, flap * c * c + lag * s * s]])
    compliance = np.linalg.inv(stiffness)
    o2 = rotational_speed**2
    propeller = o2 * (properties.chordwise_mass_moment[0] - properties.thicknesswise_mass_moment[0])

    def rhs(x, y):
        u, n, v, dv, mv, qv, w, dw, mw, qw, phi, tau = y
        tension = 0.5 * m * o2 * (tip**2 - x**2)
        ta = tension * e_a
        ddv, ddw = compliance @ np.array([mv + ta * (c - s * phi), mw + ta * (s + c * phi)])
        slope = c * dv + s * dw
        pi_u = -o2 * m * u - o2 * m * x + o2 * m * e * slope
        pi_v = -o2 * m * v + o2 * m * e * s * phi - o2 * m * e * c
        pi_dv = tension * dv + o2 * m * e * c * u - o2 * m * e**2 * c * slope - o2 * m * e * x * s * phi \
            + o2 * m * e * x * c + o2 * m * e**2 * (c * c * dv + s * c * dw)
        pi_dw = tension * dw + o2 * m * e * s * u - o2 * m * e**2 * s * slope + o2 * m * e * x * c * phi \
            + o2 * m * e * x * s + o2 * m * e**2 * s * c * dv
        pi_phi = propeller * math.cos(2 * collective) * phi + propeller * s * c + o2 * m * e * s * v \
            - o2 * m * e * x * (s * dv - c * dw) - ta * (c * ddw - s * ddv)
        return np.array([n / ea, pi_u, dv, ddv, qv + pi_dv, -pi_v, dw, ddw, qw + pi_dw, np.zeros_like(x),
                         tau / gj, pi_phi])

    def boundary(y0, y1):
        return np.concatenate([y0[[0, 2, 3, 6, 7, 10]], y1[[1, 4, 5, 8, 9, 11]]])

    # solved for z = y / scale, the scale of each state from a first, coarse solution (the states span 1e-5 ... 1e5)
    ends = np.array([0, 2, 3, 6, 7, 10, 1, 4, 5, 8, 9, 11])

    def solve(scale, guess, tolerance):
        solution = solve_bvp(lambda x, z: rhs(x, scale[:, None] * z) / scale[:, None],
                             lambda a, b: boundary(scale * a, scale * b) / scale[ends],
                             mesh, guess, tol=tolerance, max_nodes=100000)
        assert solution.success, solution.message
        return lambda at: scale[:, None] * solution.sol(at)

    mesh = np.linspace(root, tip, 401)
    coarse = solve(np.ones(12), np.zeros((12, mesh.size)), 1e-6)(mesh)
    scale = np.maximum(np.abs(coarse).max(axis=1), 1e-300)
    solution_at = solve(scale, coarse / scale[:, None], 1e-11)(radius)
    return {name: solution_at[index] for name, index in (("u", 0), ("v", 2), ("w", 6), ("phi", 10))}


def fe_static(properties, collective, rotational_speed, elements):
    model = assemble_rotating_beam(properties, ControlPitch(collective), rotational_speed,
                                   blade_mesh(properties.radius[0], properties.tip_radius, elements),
                                   RootBoundary.CLAMPED)
    q = static_deflection(model, model.load)
    fields = {"u": NodalField.AXIAL, "v": NodalField.LAG, "w": NodalField.FLAP, "phi": NodalField.TORSION}
    return model, {name: model.node_values(q, f) for name, f in fields.items()}


def test_static_deflection_under_the_offset_loads_matches_the_boundary_value_problem():
    """Rotating (Omega = 90 rad/s), pitched (th1 = 20 deg) uniform beam with e_g = 5 cm and e_A = 3 cm, the steady
    loads (centrifugal, propeller moment, mass-centre and tension-centre offset loads): the FE (64 elements) nodal
    u, v, w, phi equal the solve_bvp solution of the hand-derived Euler-Lagrange equations to 1e-8 of their maxima;
    the offset terms matter (the deflection without them differs by more than 10 %)."""
    properties, collective = offset_beam(), math.radians(20.0)
    model, fe = fe_static(properties, collective, ROTATING_SPEED, 64)
    bvp = bvp_static_deflection(properties, collective, ROTATING_SPEED, model.node_radius)
    for name in ("u", "v", "w", "phi"):
        scale = np.abs(bvp[name]).max()
        assert np.abs(fe[name] - bvp[name]).max() <= 1e-8 * scale, name
    plain = offset_beam(mass_centre=0.0, tension_centre=0.0)
    _, without = fe_static(plain, collective, ROTATING_SPEED, 64)
    for name in ("v", "w", "phi"):
        assert np.abs(without[name] - fe[name]).max() > 0.1 * np.abs(fe[name]).max(), name


def test_static_deflection_converges_at_fourth_order_in_the_element_count():
    """Tip v, w, phi of the case above for 4, 8 and 16 elements against the solve_bvp solution: the error falls
    as h^4 (Hermite-cubic bending, quadratic torsion: energy-norm errors O(h^4) in the coupled problem)."""
    properties, collective = offset_beam(), math.radians(20.0)
    exact = bvp_static_deflection(properties, collective, ROTATING_SPEED, np.array([properties.tip_radius]))
    errors = []
    for elements in (4, 8, 16):
        _, fe = fe_static(properties, collective, ROTATING_SPEED, elements)
        errors.append([abs(fe[name][-1] / exact[name][0] - 1.0) for name in ("v", "w", "phi")])
    orders = np.log2(np.array(errors[:-1]) / np.array(errors[1:]))
    assert np.all((orders > 3.7) & (orders < 4.5)), orders


# ---------------------------------------------------------------- rotating frequencies: Rayleigh-Ritz


def ritz_matrices(properties, collective, rotational_speed, functions=14, points=60):
    """Rayleigh-Ritz M, G, K of the clamped uniform beam from the same energies (``lagrangian_matrices``): fields
    as sums of xi P_k (u, phi) and xi^2 P_k (v, w), P_k the Legendre polynomials in 2 xi - 1, k < ``functions``,
    xi = (x - root)/L; Gauss-Legendre with ``points`` points (exact for these polynomial integrands)."""
    root, tip = properties.radius[0], properties.tip_radius
    length = tip - root
    nodes, weights = np.polynomial.legendre.leggauss(points)
    xi = 0.5 * (nodes + 1.0)
    x, weight = root + length * xi, 0.5 * length * weights

    def basis(power):
        values, slopes, curvatures = [], [], []
        for k in range(functions):
            p = np.polynomial.Polynomial(np.polynomial.legendre.leg2poly(np.eye(functions)[k]))
            f = p(np.polynomial.Polynomial([-1.0, 2.0])) * np.polynomial.Polynomial([0.0, 1.0])**power
            values.append(f(xi))
            slopes.append(f.deriv(1)(xi) / length)
            curvatures.append(f.deriv(2)(xi) / length**2)
        return np.array(values).T, np.array(slopes).T, np.array(curvatures).T

    axial, bending, torsion = basis(1), basis(2), basis(1)
    n = functions
    fields = {}
    for name, (block, derivative, first) in {
        "u": (axial, 0, 0), "u'": (axial, 1, 0), "v": (bending, 0, n), "v'": (bending, 1, n), "v''": (bending, 2, n),
        "w": (bending, 0, 2 * n), "w'": (bending, 1, 2 * n), "w''": (bending, 2, 2 * n), "phi": (torsion, 0, 3 * n),
        "phi'": (torsion, 1, 3 * n),
    }.items():
        rows = np.zeros((x.size, 4 * n))
        rows[:, first:first + n] = block[derivative]
        fields[name] = rows
    tension = 0.5 * properties.mass_per_length[0] * rotational_speed**2 * (tip**2 - x**2)
    pitch = np.full(x.size, collective)
    mass, gyroscopic, stiffness, _ = lagrangian_matrices(fields, x, weight, section_at(properties, x), pitch,
                                                        tension, rotational_speed)
    return mass, gyroscopic, stiffness


def gyroscopic_frequencies(mass, gyroscopic, stiffness, count):
    """Lowest ``count`` frequencies omega of det(-omega^2 M + i omega G + K) = 0, ascending: with z = [q, q_t] the
    equations are B z_t = S z, B = diag(K, M) positive definite, S = [[0, K], [-K, -G]] skew (K symmetric, G skew),
    so s = i omega with the Hermitian problem -i S z = omega B z (scipy eigh: real omega to backward-stable accuracy
    beside the stiff axial modes)."""
    size = mass.shape[0]
    zero = np.zeros((size, size))
    skew = np.block([[zero, stiffness], [-stiffness, -gyroscopic]])
    values = eigh(-1j * skew, np.block([[stiffness, zero], [zero, mass]]), eigvals_only=True)
    return np.sort(values[values > 0.0])[:count]


def test_rotating_frequencies_with_offsets_agree_with_rayleigh_ritz():
    """Rotating (Omega = 90 rad/s), pitched (20 deg) uniform beam with e_g = 5 cm and e_A = 3 cm: the six lowest
    frequencies of K x = omega^2 M x (as ``natural_modes``) and of the gyroscopic problem M s^2 + G s + K = 0 agree
    with a Rayleigh-Ritz solution of the same energies (14 Legendre functions per field, converged to 1e-10: 16
    functions change no frequency by more than that) to 1e-6, the FE discretisation error with 64 elements (O(h^4);
    largest for the sixth mode, the third torsion mode, 5e-7; the lowest four agree to 1e-7); the offsets shift the
    frequencies (by more than 0.1 % for some mode)."""
    properties, collective = offset_beam(), math.radians(20.0)
    model = assemble_rotating_beam(properties, ControlPitch(collective), ROTATING_SPEED,
                                   blade_mesh(properties.radius[0], properties.tip_radius, 64), RootBoundary.CLAMPED)
    fe = natural_modes(model, 6).frequency
    ritz_mass, ritz_gyroscopic, ritz_stiffness = ritz_matrices(properties, collective, ROTATING_SPEED)
    ritz = np.sqrt(eigh(ritz_stiffness, ritz_mass, eigvals_only=True)[:6])
    np.testing.assert_allclose(fe, ritz, rtol=1e-6)
    np.testing.assert_allclose(fe[:4], ritz[:4], rtol=1e-7)
    fe_gyro = gyroscopic_frequencies(model.reduced(model.mass), model.reduced(model.coriolis),
                                     model.reduced(model.stiffness), 6)
    ritz_gyro = gyroscopic_frequencies(ritz_mass, ritz_gyroscopic, ritz_stiffness, 6)
    np.testing.assert_allclose(fe_gyro, ritz_gyro, rtol=1e-6)
    np.testing.assert_allclose(fe_gyro[:4], ritz_gyro[:4], rtol=1e-7)
    plain = offset_beam(mass_centre=0.0, tension_centre=0.0)
    plain_model = assemble_rotating_beam(plain, ControlPitch(collective), ROTATING_SPEED, model.node_radius,
                                         RootBoundary.CLAMPED)
    assert np.max(np.abs(natural_modes(plain_model, 6).frequency / fe - 1.0)) > 1e-3
