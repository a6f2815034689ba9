"""Static condensation of the wing to its six tip DOFs (paper III.B) against the uncondensed wing
(``sim.structure.wing_finite_elements``) and against the exact solution of the continuous cantilever carrying the pylon and rotor.

The "independent estimate" is the exact frequency equation of a uniform Euler-Bernoulli cantilever (and torsion and
extension rods) with a rigid body at its free end, derived here from the boundary terms of the weak form:

    int (EI w'' dw'' - omega^2 m w dw) dy = [EI w'' dw' - EI w''' dw]_L + int (EI w'''' - omega^2 m w) dw dy,

so with the field solutions that satisfy the clamp (w = A (cosh - cos) beta y + B (sinh - sin) beta y,
beta^4 = omega^2 m / EI; phi = C sin(gamma y), gamma^2 = omega^2 I_theta / GJ; u = D sin(k y), k^2 = omega^2 m / EA)
the tip conditions are F(c) - omega^2 M_body q_tip(c) = 0, F the generalised tip forces
(-EI w''', EI w'') on (w, w'), GJ phi' on phi, EA u' on u, mapped to the tip DOFs by the sign maps of ``sim.structure.wing``.
det = 0 is solved by brentq. Without offsets this splits into the classical equations (Blevins, Formulas for Natural
Frequency and Mode Shape, ch. 8 (beam with end mass) and ch. 12 (torsion with end inertia); Laura, Pombo & Susemihl,
J. Sound Vib. 37 (1974) 161 for the end mass with rotary inertia).
"""

import dataclasses

import numpy as np
import pytest
from scipy.linalg import eigh
from scipy.optimize import brentq

from sim.config import load_config
from sim.solvers.linearization import linearize
from sim.system.models import build_model
from sim.system.operating_point import OperatingPoint
from sim.system.rigid_blade_model import RigidBladeProperties
from sim.solvers.stability import analyze_stability
from sim.workflows.sweep import floquet_sweep
from sim.structure.wing import AXIAL_FROM_TIP, BEAM_FROM_TIP, CHORD_FROM_TIP, TORSION_FROM_TIP, CondensedWing
from sim.structure.wing_finite_elements import (
    FiniteElementWing,
    condensed_wing_matrices,
    finite_element_wing_matrices,
    wing_dof_indices,
)


@pytest.fixture(scope="module")
def parameters():
    return load_config().parameters


@pytest.fixture(scope="module")
def rigid(parameters):
    return build_model(parameters, "rigid")


# ------------------------------------------------------------------------------------------------- helpers
def fe_frequencies(matrices, count):
    """Lowest ``count`` natural frequencies [rad/s] of the FE wing with the tip body, from the flexibility form
    M phi = mu K phi, mu = 1 / omega^2: its largest eigenvalues, the low modes, come out to full relative precision
    (the extension stiffness EA / h makes K's range too wide for the low end of K phi = omega^2 M phi at large N)."""
    mu = eigh(matrices.lumped_mass, matrices.structural_stiffness, eigvals_only=True)[::-1]
    return 1.0 / np.sqrt(mu[:count])


def tip_body(model):
    """The pylon + rotor rigid body on the tip DOFs (the model's lump minus the condensed wing's own mass)."""
    return model.wing_structure[0] - CondensedWing.from_parameters(model.parameters.wing).mass


def _bending_tip_values(beta, length):
    """(w, w', w'', w''') at y = L of A (cosh - cos) beta y + B (sinh - sin) beta y, columns (A, B) / cosh(beta L)."""
    x = beta * length
    ch, sh, c, s = np.cosh(x), np.sinh(x), np.cos(x), np.sin(x)
    return np.array([[ch - c, sh - s],
                     [beta * (sh + s), beta * (ch - c)],
                     [beta**2 * (ch + c), beta**2 * (sh + s)],
                     [beta**3 * (sh - s), beta**3 * (ch + c)]]) / ch


def exact_frequency_matrix(omega, wing, body):
    """D(omega) c = 0 for c = (A_b, B_b, A_c, B_c, C_torsion, D_axial): tip equations on (x, y, z, alpha, phi, zeta)."""
    length, m = wing.semispan, wing.mass_per_length
    q = np.zeros((6, 6))
    force = np.zeros((6, 6))
    bending = ((wing.beam_bending_stiffness * wing.beam_stiffness_factor, BEAM_FROM_TIP),
               (wing.chord_bending_stiffness * wing.chord_stiffness_factor, CHORD_FROM_TIP))
    for k, (stiffness, sign) in enumerate(bending):
        tip = _bending_tip_values((omega**2 * m / stiffness) ** 0.25, length)
        q[:, 2 * k : 2 * k + 2] = sign.T @ tip[0:2]
        force[:, 2 * k : 2 * k + 2] = sign.T @ np.stack([-stiffness * tip[3], stiffness * tip[2]])
    rods = ((wing.torsional_stiffness * wing.torsion_stiffness_factor, wing.torsional_inertia_per_length, TORSION_FROM_TIP),
            (wing.axial_stiffness, m, AXIAL_FROM_TIP))
    for column, (stiffness, inertia, sign) in zip((4, 5), rods):
        gamma = omega * np.sqrt(inertia / stiffness)
        q[:, column] = sign[0] * np.sin(gamma * length)
        force[:, column] = sign[0] * stiffness * gamma * np.cos(gamma * length)
    return force - omega**2 * body @ q


def exact_frequencies(wing, body, omega_max, count, grid=6000):
    """The lowest ``count`` roots of det D(omega) (sign changes on a grid, then brentq); D has no poles."""
    def determinant(omega):
        return np.linalg.det(exact_frequency_matrix(omega, wing, body))

    omegas = np.linspace(1e-4 * omega_max, omega_max, grid)
    values = np.array([determinant(w) for w in omegas])
    roots = [brentq(determinant, a, b, xtol=1e-13, rtol=1e-15)
             for a, b, fa, fb in zip(omegas[:-1], omegas[1:], values[:-1], values[1:]) if fa * fb < 0.0]
    assert len(roots) >= count
    return np.array(roots[:count])


def bending_roots(mass_ratio, inertia_ratio, count):
    """lambda = beta L of a cantilever with an end mass M and rotary inertia J (mu = M / mL, j = J / mL^3):
    det [[(ch + c) - lambda^3 j (sh + s), (sh + s) - lambda^3 j (ch - c)],
         [(sh - s) + lambda mu (ch - c),  (ch + c) + lambda mu (sh - s)]] = 0
    (moment EI w'' = omega^2 J w', shear EI w''' = -omega^2 M w at the tip; mu = j = 0: 1 + cos cosh = 0)."""
    def determinant(lam):
        ch, sh, c, s = np.cosh(lam), np.sinh(lam), np.cos(lam), np.sin(lam)
        return ((ch + c) - lam**3 * inertia_ratio * (sh + s)) * ((ch + c) + lam * mass_ratio * (sh - s)) - (
            (sh + s) - lam**3 * inertia_ratio * (ch - c)) * ((sh - s) + lam * mass_ratio * (ch - c))

    grid = np.linspace(1e-3, 12.0, 20000)
    values = determinant(grid)
    roots = [brentq(determinant, a, b, xtol=1e-14) for a, b, fa, fb in
             zip(grid[:-1], grid[1:], values[:-1], values[1:]) if fa * fb < 0.0]
    return np.array(roots[:count])


def rod_root(inertia_ratio):
    """First root x = gamma L of x tan x = 1 / inertia_ratio (rod with end inertia, inertia_ratio = J / (I L)):
    G J phi'(L) = omega^2 J phi(L), phi = sin(gamma y); written x sin x - cos x / ratio = 0 (no poles)."""
    return brentq(lambda x: x * np.sin(x) - np.cos(x) / inertia_ratio, 1e-9, 0.5 * np.pi, xtol=1e-15)


def held_tip_frequencies(wing):
    """First frequencies [rad/s] of the bare wing with its tip held (the internal frequencies of the condensation):
    clamped-clamped beam and chord 22.373 sqrt(EI / m L^4) (Blevins, Table 8-1), torsion pi sqrt(GJ / I) / L."""
    m, length = wing.mass_per_length, wing.semispan
    return np.array([22.373 * np.sqrt(wing.beam_bending_stiffness * wing.beam_stiffness_factor / (m * length**4)),
                     22.373 * np.sqrt(wing.chord_bending_stiffness * wing.chord_stiffness_factor / (m * length**4)),
                     np.pi / length * np.sqrt(wing.torsional_stiffness * wing.torsion_stiffness_factor
                                              / wing.torsional_inertia_per_length)])


def observed_order(errors):
    """log2 of successive error ratios at N, 2N, 4N ..."""
    errors = np.asarray(errors, dtype=float)
    return np.log2(errors[:-1] / errors[1:])


# ------------------------------------------------------------------------------------------------- invariants
def test_one_element_is_the_condensed_wing_bit_for_bit(parameters, rigid):
    """Invariant (Guyan, AIAA J. 3 (1965) 380: condensation to the tip is exact for one element, whose shapes are
    the static tip-load shapes): with N = 1 the FE wing, its lump, modal damping and strip aerodynamics, and the
    whole augmented linear system are the condensed ones, exactly."""
    condensed = CondensedWing.from_parameters(parameters.wing)
    single = FiniteElementWing.from_parameters(parameters.wing, 1)
    for name in ("stiffness", "mass", "aerodynamic_stiffness_shape", "aerodynamic_damping_shape"):
        assert np.array_equal(getattr(single, name), getattr(condensed, name)), name
    model = rigid.with_operating_point(OperatingPoint(inflow_ratio=1.2, collective=0.6))
    cond, one = condensed_wing_matrices(model), finite_element_wing_matrices(model, 1)
    for name in ("mass", "damping", "stiffness", "lumped_mass", "structural_stiffness"):
        assert np.array_equal(getattr(one, name), getattr(cond, name)), name
    system = linearize(model, np.zeros(model.dimension), azimuth_samples=4)
    one_element = model.with_wing_elements(1).with_operating_point(model.operating_point)
    assert one_element.dimension == model.dimension
    for name in ("linear_stiffness", "linear_damping"):
        assert np.array_equal(getattr(one_element, name), getattr(model, name)), name
    same = linearize(one_element, np.zeros(model.dimension), azimuth_samples=4)
    for name in ("mass", "damping", "stiffness", "state_matrices", "trim_displacement"):
        assert np.array_equal(getattr(same, name), getattr(system, name)), name
    a, b = analyze_stability(rigid, 1.2), analyze_stability(rigid, 1.2, wing_element_count=1)
    assert [m.label for m in a.modes] == [m.label for m in b.modes]
    assert all(x.exponent == y.exponent for x, y in zip(a.modes, b.modes))


@pytest.mark.parametrize("name", ["rigid", "elastic"])
def test_the_wing_in_elements_through_the_residual_is_the_augmented_linear_system(parameters, name):
    """The wing in N = 3 elements enters the residual's linear terms; its linearisation must be the augmented system
    of the condensed model's linearisation (module docstring of ``sim.structure.wing_finite_elements``, assembled here
    independently): M_aug = E M E^T + P^T (M_fe - E_t M_cond E_t^T) P, the same for C and K, with the FE and condensed
    wing terms of ``finite_element_wing_matrices`` / ``condensed_wing_matrices``. At lambda 1.2 (wing aerodynamics on),
    two azimuths (0 and half a revolution): equal to 1e-9 of each row's largest entry (rigid: exact Jacobians, rounding; elastic: the
    finite-difference rule, exact on linear terms up to its rounding ~1e-10). Also fails where it should: with the
    correction left out, the difference is of the order of the wing stiffness."""
    count = 3
    model = build_model(parameters, name)  # elastic: the blade modes of the model's collective, kept in both
    condensed = model.with_operating_point(OperatingPoint(inflow_ratio=1.2, collective=0.6))
    uncondensed = model.with_wing_elements(count).with_operating_point(condensed.operating_point)
    n, size = condensed.dimension, uncondensed.dimension
    assert size == n + 6 * (count - 1)
    base = linearize(condensed, np.zeros(n), azimuth_samples=2)
    augmented_model = linearize(uncondensed, np.zeros(size), azimuth_samples=2)
    cond, full = condensed_wing_matrices(condensed), finite_element_wing_matrices(condensed, count)
    wing = wing_dof_indices(size, count)
    for which in ("mass", "damping", "stiffness"):
        correction = getattr(full, which).copy()
        correction[:6, :6] -= getattr(cond, which)
        expected = np.zeros((2, size, size))
        expected[:, :n, :n] = getattr(base, which)
        expected[:, wing[:, None], wing[None, :]] += correction
        actual = getattr(augmented_model, which)
        scale = np.max(np.abs(expected), axis=2, keepdims=True)
        assert np.max(np.abs(actual - expected) / scale) < 1e-9, which
        if which == "stiffness":
            without = expected.copy()
            without[:, wing[:, None], wing[None, :]] -= correction
            assert np.max(np.abs(actual - without) / scale) > 1e-3


@pytest.mark.parametrize("name", ["rigid", "elastic"])
def test_the_removed_condensed_terms_are_the_models_wing_terms(parameters, name):
    """Invariant: what the wing in elements removes from the tip block is exactly what the model adds
    there (structure, modal damping g, strip aerodynamics at its flight speed), so nothing is removed twice or left."""
    model = build_model(parameters, name).with_operating_point(OperatingPoint(inflow_ratio=1.2, collective=0.6))
    cond = condensed_wing_matrices(model)
    assert np.array_equal(model.linear_stiffness[:6, :6], cond.stiffness)
    assert np.array_equal(model.linear_damping[:6, :6], cond.damping)
    mass = model.linear_mass
    assert np.array_equal(mass[:6, :6], cond.mass)


def test_the_uncondensed_wing_keeps_half_the_loss_factor_in_its_low_modes(rigid):
    """Structural damping of the uncondensed wing: every mode of the FE wing with pylon and rotor has zeta = g / 2,
    as in ``wing_parts`` (C = M Phi diag(g omega) Phi^T M; Bathe, Finite Element Procedures, sec. 9.3.3)."""
    full = finite_element_wing_matrices(rigid, 4)  # rigid is at lambda = 0: no wing aerodynamics
    omega_squared, modes = eigh(full.structural_stiffness, full.lumped_mass)
    modal = modes.T @ full.damping @ modes
    g = rigid.parameters.wing.structural_loss_factor
    assert np.allclose(np.diag(modal)[:6] / (2.0 * np.sqrt(omega_squared[:6])), g / 2.0, rtol=1e-8)
    assert np.max(np.abs(modal - np.diag(np.diag(modal)))) < 1e-8 * np.max(np.abs(modal))


def test_exact_frequency_equations_give_the_tabulated_values(parameters):
    """Known answers of the independent estimate: bare cantilever beta L = 1.87510, 4.69409 (Blevins, Table 8-1),
    end mass M = m L: 1.24792 (Blevins ch. 8; Laura et al. 1974), free-end rod (2k - 1) pi / 2; the general
    determinant without offsets has the roots of the classical equations."""
    assert bending_roots(0.0, 0.0, 2) == pytest.approx([1.87510407, 4.69409113], abs=1e-8)
    assert bending_roots(1.0, 0.0, 1)[0] == pytest.approx(1.24792, abs=1e-5)
    wing = parameters.wing
    length, m, ei = wing.semispan, wing.mass_per_length, wing.beam_bending_stiffness
    bare = exact_frequencies(wing, np.zeros((6, 6)), 2000.0, 3)
    assert bare[0] / np.sqrt(ei / (m * length**4)) == pytest.approx(bending_roots(0.0, 0.0, 1)[0] ** 2, rel=1e-12)
    chord_scale = np.sqrt(wing.chord_bending_stiffness / (m * length**4))
    assert bare[1] / chord_scale == pytest.approx(bending_roots(0.0, 0.0, 1)[0] ** 2, rel=1e-12)
    torsion_scale = np.sqrt(wing.torsional_stiffness / wing.torsional_inertia_per_length) / length
    assert bare[2] / torsion_scale == pytest.approx(0.5 * np.pi, rel=1e-12)


# --------------------------------------------------------------------------- frequencies with pylon and rotor
def _uncoupled(parameters):
    """Pylon c.g. and hub on the elastic axis (no offsets): beam, chord, torsion and extension decouple."""
    pylon = dataclasses.replace(parameters.pylon, mast_height=0.0, centre_of_mass_forward_of_elastic_axis=0.0)
    return dataclasses.replace(parameters, pylon=pylon)


def test_uncoupled_frequencies_converge_to_the_exact_cantilever_with_tip_body(parameters):
    """Offsets set to zero: FE beam and chord bending (cubic Hermite, consistent mass) converge to the exact
    end-mass/rotary-inertia roots at order 4, torsion (linear elements) at order 2, from above (Rayleigh-Ritz;
    Strang & Fix, An Analysis of the Finite Element Method, sec. 6.3: eigenvalue error O(h^(2(p + 1 - m)))).

    Measured (baseline without offsets: exact 0.34534, 0.55616, 1.18968 /rev): relative error of the condensed wing
    (N = 1) beam 1.09e-5, chord 9.8e-6, torsion 8.2e-5; N = 4: 7.9e-8, 7.2e-8, 6.3e-6; N = 16: 3.2e-10, 2.9e-10,
    4.0e-7; observed orders N = 4 -> 8 -> 16: 3.97, 4.00 (beam and chord), 1.99, 2.00 (torsion). The condensed error
    is bounded as in the coupled test below, 10 (omega / omega_i)^4.
    """
    params = _uncoupled(parameters)
    model = build_model(params, "rigid")
    wing, pylon = params.wing, params.pylon
    props = RigidBladeProperties.from_parameters(params)
    nb = params.rotor.blade_count
    rotor_mass, polar = nb * props.blade_mass, nb * props.blade_second_moment + props.hub_polar_inertia
    tip_mass = pylon.mass + rotor_mass
    m, length = wing.mass_per_length, wing.semispan
    # the lump is the wing plus these end inertias: roll (shaft axis) for the beam slope, yaw for the chord slope
    body = tip_body(model)
    assert np.allclose(body, np.diag([tip_mass] * 3 + [pylon.pitch_inertia + 0.5 * polar, pylon.roll_inertia + polar,
                                                       pylon.yaw_inertia + 0.5 * polar]), rtol=1e-12, atol=1e-9)
    exact = {}
    for label, ei, inertia in (("b", wing.beam_bending_stiffness, pylon.roll_inertia + polar),
                               ("c", wing.chord_bending_stiffness, pylon.yaw_inertia + 0.5 * polar)):
        lam = bending_roots(tip_mass / (m * length), inertia / (m * length**3), 1)[0]
        exact[label] = lam**2 * np.sqrt(ei / (m * length**4))
    torsion_inertia = pylon.pitch_inertia + 0.5 * polar
    x = rod_root(torsion_inertia / (wing.torsional_inertia_per_length * length))
    exact["t"] = x / length * np.sqrt(wing.torsional_stiffness / wing.torsional_inertia_per_length)
    # the general determinant (used for the coupled case below) has the same roots here
    general = exact_frequencies(wing, body, 1.2 * max(exact.values()), 3)
    assert np.sort(general) == pytest.approx(np.sort(list(exact.values())), rel=1e-11)

    counts = (1, 2, 4, 8, 16)
    errors = {label: [] for label in exact}
    for count in counts:
        frequencies = fe_frequencies(finite_element_wing_matrices(model, count), 8)
        for label, value in exact.items():
            nearest = frequencies[np.argmin(np.abs(frequencies - value))]
            errors[label].append(nearest / value - 1.0)
    for label in exact:
        assert np.all(np.array(errors[label]) > 0.0) and np.all(np.diff(errors[label]) < 0.0), label
    assert observed_order(errors["b"][2:]) == pytest.approx([4.0, 4.0], abs=0.05)
    assert observed_order(errors["c"][2:]) == pytest.approx([4.0, 4.0], abs=0.05)
    assert observed_order(errors["t"][2:]) == pytest.approx([2.0, 2.0], abs=0.05)
    bound = 10.0 * (np.array([exact["b"], exact["c"], exact["t"]]) / held_tip_frequencies(wing)) ** 4
    assert np.all(np.array([errors["b"][0], errors["c"][0], errors["t"][0]]) < bound)


def test_coupled_frequencies_with_pylon_and_rotor_against_the_exact_solution(parameters, rigid):
    """The baseline tip body (pylon c.g. 1.75 ft and hub 4.28 ft ahead of the elastic axis: beam-torsion and
    chord-extension coupling at the tip): the FE wing converges to the roots of the general tip-body determinant.

    The condensed wing is the Rayleigh-Ritz estimate with the static tip-load shapes (Guyan): the missing inertia
    deflection of the wing is of relative size (omega / omega_i)^2, omega_i its first frequency with the tip held
    (clamped-clamped beam 22.373 sqrt(EI / m L^4), clamped-clamped torsion pi sqrt(GJ / I) / L), and the Rayleigh
    quotient's error is second order in it: tolerance 10 (omega / omega_i)^4. Measured: condensed error b 8.3e-6,
    c 8.9e-6, t 1.34e-4 (frequencies 0.3303, 0.5443, 1.0769 /rev), second beam (roll) 3.7e-3; N = 16: < 3e-7.
    """
    wing = parameters.wing
    exact = exact_frequencies(wing, tip_body(rigid), 3.0 * parameters.rotor.rotational_speed * 1.2, 3)
    errors = np.array([fe_frequencies(finite_element_wing_matrices(rigid, n), 3) / exact - 1.0 for n in (1, 2, 4, 16)])
    assert np.all(errors > 0.0) and np.all(np.diff(errors, axis=0) < 0.0)
    assert np.all(errors[0] < 10.0 * (exact / held_tip_frequencies(wing)) ** 4)
    assert np.all(errors[-1] < 3e-7)


# ------------------------------------------------------------------------------------------- stability
def _critical(model, label, low, high, element_count, xtol=1e-6):
    before = analyze_stability(model, low, wing_element_count=element_count)

    def real_part(ratio):
        result = analyze_stability(model, ratio, previous=before, wing_element_count=element_count)
        return result.mode(label).real_part_per_rev

    return brentq(real_part, low, high, xtol=xtol)


def test_uncondensed_wing_moves_the_rigid_baseline_critical_inflow_ratios_slightly(rigid):
    """Paper III.B (after its Refs. 21-22): condensing the wing "produces no appreciable change in the stability
    characteristics". Rigid-blade baseline, critical inflow ratios to 1e-6 (brentq on the mode's real part):

        N        chord c     torsion t
        cond.    1.180055    1.260002
        2        1.175435    1.261886
        4        1.174241    1.262553
        8        1.173956    (slow test)

    so the uncondensed wing lowers the chord critical inflow ratio by 0.0058 (N = 4; 0.0061 at N = 8, converging
    like h^2) and raises the torsion one by 0.0026: bounds 0.008 and 0.004, and the signs.
    """
    condensed_c = _critical(rigid, "c", 1.15, 1.21, None)
    condensed_t = _critical(rigid, "t", 1.23, 1.29, None)
    assert condensed_c == pytest.approx(1.18, abs=0.005) and condensed_t == pytest.approx(1.26, abs=0.005)
    delta_c = _critical(rigid, "c", 1.15, 1.21, 4) - condensed_c
    delta_t = _critical(rigid, "t", 1.23, 1.29, 4) - condensed_t
    assert -0.008 < delta_c < -0.004
    assert 0.001 < delta_t < 0.004


def test_sweep_option_finds_the_uncondensed_critical_inflow_ratios(rigid):
    """The ``wing_element_count`` option of ``floquet_sweep``: N = 2 on a coarse grid, refined by the sweep's own
    Brent search (tolerance 1e-4), gives the N = 2 critical values above (1.175435, 1.261886) and the mode shapes
    carry the internal coordinates."""
    sweep = floquet_sweep(rigid, [1.15, 1.20, 1.25, 1.30], wing_element_count=2)
    assert sweep.critical_inflow_ratio("c") == pytest.approx(1.175435, abs=2e-4)
    assert sweep.critical_inflow_ratio("t") == pytest.approx(1.261886, abs=2e-4)
    point = analyze_stability(rigid, 1.2, wing_element_count=2)
    assert point.modes[0].shape.shape[1] == rigid.dimension + 6
    assert "wing_higher" in point.group_labels and all(m.label != "wing_higher" for m in point.modes)


@pytest.mark.slow
def test_eight_elements_converge_the_chord_critical_inflow_ratio(rigid):
    """N = 8 (about 2 min: the stiff higher wing modes make the Floquet integration long): chord 1.173956,
    0.0003 below N = 4 (error ratio N = 2/4/8 about 4, second order)."""
    assert _critical(rigid, "c", 1.15, 1.21, 8, xtol=1e-5) == pytest.approx(1.173956, abs=5e-5)


def test_uncondensed_wing_on_the_elastic_blade_model(parameters):
    """Elastic-blade model: chord critical inflow ratio condensed 1.19955, N = 2 1.19309, N = 4 1.19145 (measured
    with the model of this commit; it is being refined elsewhere, so only the shift is asserted): the uncondensed wing
    lowers it by 0.0081 (N = 4), as on the rigid-blade model (0.0058); bound 0.004 to 0.012."""
    model = build_model(parameters, "elastic")
    condensed = _critical(model, "c", 1.15, 1.25, None, xtol=1e-5)
    delta = _critical(model, "c", 1.15, 1.25, 4, xtol=1e-5) - condensed
    assert -0.012 < delta < -0.004
