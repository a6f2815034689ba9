"""The wing without static condensation: the uniform cantilever of ``sim.structure.wing`` in N Euler-Bernoulli elements.

Paper III.B (eqs 25-30) models the wing with the blade's beam element at zero rotational speed and condenses it to
the six tip DOFs for the Floquet analysis, noting (paper III.B, citing its Refs. 21-22) that the condensation "produces
no appreciable change in the stability characteristics". This module keeps the internal DOFs so that the claim can be
checked: the same uniform wing (``sim.parameters.WingParameters``), the same strip aerodynamics and the same modal
structural damping as ``sim.structure.wing.CondensedWing`` / ``sim.system.system_parts.wing_parts``, discretised with N >= 1 equal
elements of length h = L / N. With N = 1 every matrix is the condensed one, bit for bit.

Coordinates. Nodes y_k = k h, k = 0 (root, clamped) ... N (tip). Every free node carries six coordinates ordered and
signed like the tip DOFs (x, y, z, alpha, phi, zeta): beam (w, w') = (z, -phi), chord (v, v') = (-x, zeta), torsion
phi = -alpha, extension u = y (``sim.structure.wing.BEAM_FROM_TIP`` ... ``AXIAL_FROM_TIP``). The wing DOF vector is the tip node
(the model's x_h ... zeta_h) first, then the internal nodes k = 1 ... N - 1 from root to tip, six coordinates each.

Element matrices (Przemieniecki, Theory of Matrix Structural Analysis, ch. 5 and 11; Cook, Malkus & Plesha,
Concepts and Applications of FEA, 3rd ed., secs. 2.4, 13.2), on (w_a, w'_a, w_b, w'_b), (phi_a, phi_b), (u_a, u_b):

    bending   K_e = EI / h^3 [[ 12,   6h,  -12,   6h ],      M_e = m h / 420 [[156,   22h,  54,  -13h ],
                              [ 6h,  4h^2, -6h,  2h^2],                       [22h,  4h^2,  13h, -3h^2],
                              [-12,  -6h,   12,  -6h ],                       [54,   13h,  156, -22h ],
                              [ 6h,  2h^2, -6h,  4h^2]]                       [-13h, -3h^2, -22h, 4h^2]]
              (cubic Hermite shapes N1 = 1 - 3 xi^2 + 2 xi^3, N2 = h (xi - 2 xi^2 + xi^3), N3 = 3 xi^2 - 2 xi^3,
              N4 = h (xi^3 - xi^2), xi = (y - y_a) / h), for beam (EI_b, m) and chord (EI_c, m) bending;
    torsion   K_e = GJ / h [[1, -1], [-1, 1]],   M_e = I_theta h / 6 [[2, 1], [1, 2]]   (linear shapes 1 - xi, xi);
    extension K_e = EA / h [[1, -1], [-1, 1]],   M_e = m h / 6 [[2, 1], [1, 2]].

The stiffness factors of the parametric studies multiply EI_b, EI_c and GJ as in ``CondensedWing``. With N = 1 and
the root clamped, the tip-node blocks are the condensed matrices of ``sim.structure.wing`` (whose shapes are N3, N4 and xi).

Strip aerodynamics, as ``CondensedWing`` (quasi-steady, lift L' = q c a (phi - wdot / V) at the aerodynamic centre a
distance e ahead of the elastic axis, M' = e L'), projected on the element shapes with the same 8-point Gauss rule per
element (exact: the integrands are polynomials of degree <= 6):

    K_a = -q c a  sum_e int (W + e T)^T T dy,      C_a = (q c a / V) sum_e int (W + e T)^T W dy,

W(y), T(y) the rows giving w(y) and phi(y) from the wing DOFs.

Structural damping. ``wing_parts`` gives every in-vacuo mode of the wing carrying the rigid pylon and rotor (the
"lumped" mass) the damping ratio g / 2: C_s = M Phi diag(g omega) Phi^T M (``sim.structure.wing.modal_damping_matrix``). The
uncondensed wing uses the same definition on its own modes: M = the FE wing mass plus the same rigid pylon + rotor
body on the tip DOFs, K = the FE wing stiffness, and all 6N modes receive g / 2 (the higher modes too: a loss factor
is a property of the material, not of a mode). With N = 1 these are the condensed M and K, so C_s is the condensed
one; as N grows, the low modes (those the condensed model has) keep the damping ratio g / 2 exactly.

The wing in the residual (``WingElementTerms``). The wing enters the equations of motion linearly, and the rotor
and pylon act on it only through the tip DOFs. So a model with ``wing_element_count`` N appends the internal nodes'
coordinates to its own (``sim.system.dofs.with_wing_nodes``) and adds to its linear terms, on the wing DOFs (tip and
internal), the FE matrices minus the condensed ones it has on its tip block:

    M += P^T (M_fe - E_t M_cond E_t^T) P   (the same for C and K; M_cond, C_cond, K_cond: structure, modal damping,
                                            strip aerodynamics at the model's flight speed)

(P picks the wing DOFs, E_t embeds the tip block). With N = 1 the correction is exactly zero. Trim, linearisation and
the time march then all see the same wing. The trim leaves the wing undeformed (paper III.A), internal nodes
included. The wing label groups are rebuilt from the modes of the FE wing with pylon and rotor, so that internal
motion counts in b, c, t ... (each wing label names the mode with the largest share of kinetic energy in its tip
DOF, as in ``sim.solvers.mode_labels``); the 6 (N - 1) other wing modes form one more group, ``wing_higher``, which takes
part in the participation fractions (a Floquet mode of a higher wing mode is then not named b, c or t for want of
anything else) but names no mode.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.linalg import eigh
from scipy.optimize import linear_sum_assignment

from sim.errors import WhirlflutterError
from sim.solvers.mode_labels import _WING_DOF_LABEL, LABEL_NAMES, LabelGroup
from sim.parameters import WingParameters
from sim.aerodynamics.quasi_steady import SectionAerodynamics
from sim.system.system_parts import section_aerodynamics
from sim.structure.wing import (
    AXIAL_FROM_TIP,
    BEAM_FROM_TIP,
    CHORD_FROM_TIP,
    TORSION_FROM_TIP,
    CondensedWing,
    modal_damping_matrix,
)

NODE_DOFS = 6
HIGHER_WING_MODES = "wing_higher"  # label group of the wing modes beyond the six of the condensed wing (names no mode)
GAUSS_POINTS = 8  # per element, as CondensedWing


def _bending_element_stiffness(bending_stiffness: float, h: float) -> np.ndarray:
    return bending_stiffness / h**3 * np.array(
        [[12.0, 6.0 * h, -12.0, 6.0 * h],
         [6.0 * h, 4.0 * h**2, -6.0 * h, 2.0 * h**2],
         [-12.0, -6.0 * h, 12.0, -6.0 * h],
         [6.0 * h, 2.0 * h**2, -6.0 * h, 4.0 * h**2]]
    )


def _bending_element_mass(mass_per_length: float, h: float) -> np.ndarray:
    return mass_per_length * h / 420.0 * np.array(
        [[156.0, 22.0 * h, 54.0, -13.0 * h],
         [22.0 * h, 4.0 * h**2, 13.0 * h, -3.0 * h**2],
         [54.0, 13.0 * h, 156.0, -22.0 * h],
         [-13.0 * h, -3.0 * h**2, -22.0 * h, 4.0 * h**2]]
    )


def _bar_element(coefficient: float, h: float, stiffness: bool) -> np.ndarray:
    if stiffness:
        return coefficient / h * np.array([[1.0, -1.0], [-1.0, 1.0]])
    return coefficient * h / 6.0 * np.array([[2.0, 1.0], [1.0, 2.0]])


def node_block(node: int, element_count: int) -> int | None:
    """First wing-DOF index of node ``node`` (0 root ... N tip): the tip node is 0, internal node k is 6 k; root None."""
    if node == 0:
        return None
    return 0 if node == element_count else NODE_DOFS * node


@dataclass(frozen=True, eq=False)
class FiniteElementWing:
    """Stiffness and consistent mass of the wing in ``element_count`` elements on the wing DOFs (tip node first)."""

    element_count: int
    stiffness: np.ndarray  # (6N, 6N)
    mass: np.ndarray
    parameters: WingParameters
    aerodynamic_stiffness_shape: np.ndarray  # as CondensedWing: per unit q c a
    aerodynamic_damping_shape: np.ndarray  # per unit q c a / V

    @property
    def dimension(self) -> int:
        return NODE_DOFS * self.element_count

    @property
    def internal_count(self) -> int:
        return self.dimension - NODE_DOFS

    def node_positions(self) -> np.ndarray:
        """Spanwise position y [m] of every wing-DOF node, root 0 to tip L (nodes 1 ... N)."""
        return self.parameters.semispan * np.arange(1, self.element_count + 1) / self.element_count

    @classmethod
    def from_parameters(cls, wing: WingParameters, element_count: int) -> "FiniteElementWing":
        if isinstance(element_count, bool) or not isinstance(element_count, (int, np.integer)) or element_count < 1:
            raise WhirlflutterError(f"the wing needs a whole number of elements >= 1, got {element_count!r}")
        count = int(element_count)
        n = NODE_DOFS * count
        h = wing.semispan / count
        beam = wing.beam_bending_stiffness * wing.beam_stiffness_factor
        chord = wing.chord_bending_stiffness * wing.chord_stiffness_factor
        torsion = wing.torsional_stiffness * wing.torsion_stiffness_factor
        fields = (  # (sign map, element stiffness, element mass)
            (BEAM_FROM_TIP, _bending_element_stiffness(beam, h), _bending_element_mass(wing.mass_per_length, h)),
            (CHORD_FROM_TIP, _bending_element_stiffness(chord, h), _bending_element_mass(wing.mass_per_length, h)),
            (TORSION_FROM_TIP, _bar_element(torsion, h, True), _bar_element(wing.torsional_inertia_per_length, h, False)),
            (AXIAL_FROM_TIP, _bar_element(wing.axial_stiffness, h, True), _bar_element(wing.mass_per_length, h, False)),
        )
        stiffness = np.zeros((n, n))
        mass = np.zeros((n, n))
        xi, weights = np.polynomial.legendre.leggauss(GAUSS_POINTS)
        xi = 0.5 * (xi + 1.0)
        weights = 0.5 * weights * h
        aero_stiffness = np.zeros((n, n))
        aero_damping = np.zeros((n, n))
        e = wing.aerodynamic_centre_forward_of_elastic_axis
        hermite = np.stack([1 - 3 * xi**2 + 2 * xi**3, h * (xi - 2 * xi**2 + xi**3), 3 * xi**2 - 2 * xi**3,
                            h * (xi**3 - xi**2)])  # (4, points) on (w_a, w'_a, w_b, w'_b)
        linear = np.stack([1.0 - xi, xi])  # (2, points) on (phi_a, phi_b)
        for element in range(count):
            gathers = [_gather(sign, element, count) for sign, _, _ in fields]  # field element DOFs from wing DOFs
            for gather, (_, k_e, m_e) in zip(gathers, fields):
                stiffness += gather.T @ k_e @ gather
                mass += gather.T @ m_e @ gather
            plunge = hermite.T @ gathers[0]  # w(y) = plunge @ q  (points, n)
            twist = linear.T @ gathers[2]  # phi(y) = twist @ q
            projection = plunge + e * twist
            aero_stiffness -= np.einsum("p,pi,pj->ij", weights, projection, twist)
            aero_damping += np.einsum("p,pi,pj->ij", weights, projection, plunge)
        return cls(count, stiffness, mass, wing, aero_stiffness, aero_damping)

    def aerodynamic_matrices(
        self, flight_speed: float, density: float, compressibility_factor: float
    ) -> tuple[np.ndarray, np.ndarray]:
        """(K_a, C_a) on the wing DOFs, Q = -K_a q - C_a qdot (``CondensedWing.aerodynamic_matrices``)."""
        wing = self.parameters
        if not wing.aerodynamics or flight_speed <= 0.0:
            return np.zeros((self.dimension,) * 2), np.zeros((self.dimension,) * 2)
        lift_factor = 0.5 * density * flight_speed**2 * wing.chord * wing.lift_curve_slope * compressibility_factor
        return lift_factor * self.aerodynamic_stiffness_shape, lift_factor / flight_speed * self.aerodynamic_damping_shape

    def static_recovery(self, tip_displacement: np.ndarray) -> np.ndarray:
        """Internal coordinates of the structure loaded at the tip only: q_i = -K_ii^-1 K_it q_t (Guyan)."""
        if self.internal_count == 0:
            return np.zeros(0)
        k_ii = self.stiffness[NODE_DOFS:, NODE_DOFS:]
        k_it = self.stiffness[NODE_DOFS:, :NODE_DOFS]
        return -np.linalg.solve(k_ii, k_it @ np.asarray(tip_displacement, dtype=float))


def _gather(sign: np.ndarray, element: int, count: int) -> np.ndarray:
    """(field DOFs of both element nodes, wing DOFs): the element's (w_a, w'_a, w_b, w'_b) or (phi_a, phi_b) ..."""
    per_node = sign.shape[0]
    gather = np.zeros((2 * per_node, NODE_DOFS * count))
    for side, node in enumerate((element, element + 1)):
        start = node_block(node, count)
        if start is not None:
            gather[side * per_node : (side + 1) * per_node, start : start + NODE_DOFS] = sign
    return gather


# ---------------------------------------------------------------------------------------------- the coupled model
@dataclass(frozen=True, eq=False)
class WingMatrices:
    """Everything a model puts on the wing DOFs (structure, modal damping, strip aerodynamics), and the rigid
    pylon + rotor body on the tip DOFs that sets the modal damping: on 6 tip DOFs (condensed) or 6N wing DOFs."""

    mass: np.ndarray
    damping: np.ndarray
    stiffness: np.ndarray
    lumped_mass: np.ndarray  # wing + pylon + rotor lump (in-vacuo wing modes)
    structural_stiffness: np.ndarray


def _aerodynamic_state(model) -> tuple[float, float, float]:
    parameters = model.parameters
    speed = 0.0 if model.vacuum else float(model.flight_speed)
    compressibility = float(section_aerodynamics(parameters, SectionAerodynamics).compressibility_factor(np.array(speed)))
    return speed, parameters.air_density, compressibility


def condensed_wing_matrices(model) -> WingMatrices:
    """The condensed wing terms of ``model``'s linear matrices (what RigidBladeModel / ElasticBladeModel add on the
    tip block: ``wing_parts`` structure and modal damping plus the strip aerodynamics at the model's flight speed)."""
    wing = CondensedWing.from_parameters(model.parameters.wing)
    lumped, stiffness = model.wing_structure
    damping, _ = modal_damping_matrix(lumped, stiffness, model.parameters.wing.structural_loss_factor)
    aero_k, aero_c = wing.aerodynamic_matrices(*_aerodynamic_state(model))
    return WingMatrices(wing.mass, damping + aero_c, wing.stiffness + aero_k, lumped, wing.stiffness)


def finite_element_wing_matrices(model, element_count: int) -> WingMatrices:
    """The same terms with the wing in ``element_count`` elements (on the 6N wing DOFs, tip node first)."""
    wing = FiniteElementWing.from_parameters(model.parameters.wing, element_count)
    condensed = CondensedWing.from_parameters(model.parameters.wing)
    # the condensed lump (wing + pylon + rotor) plus what the elements change: lump + (M_fe - M_cond), exactly the
    # lump for N = 1 (M_fe - M_cond = 0 bit for bit)
    lumped = wing.mass.copy()
    lumped[:NODE_DOFS, :NODE_DOFS] -= condensed.mass
    lumped[:NODE_DOFS, :NODE_DOFS] += model.wing_structure[0]
    damping, _ = modal_damping_matrix(lumped, wing.stiffness, model.parameters.wing.structural_loss_factor)
    aero_k, aero_c = wing.aerodynamic_matrices(*_aerodynamic_state(model))
    return WingMatrices(wing.mass, damping + aero_c, wing.stiffness + aero_k, lumped, wing.stiffness)


def wing_dof_indices(model_dimension: int, element_count: int) -> np.ndarray:
    """Indices of the wing DOFs (tip node, then internal nodes) in a model's coordinates whose last
    6 (N - 1) are the internal wing nodes (``sim.system.dofs.with_wing_nodes``) and ``model_dimension`` in all."""
    internal = NODE_DOFS * (element_count - 1)
    return np.concatenate([np.arange(NODE_DOFS), model_dimension - internal + np.arange(internal)])


@dataclass(frozen=True, eq=False)
class WingElementTerms:
    """What the wing in N elements changes in a model's linear matrices (module docstring): on the wing DOFs
    (``wing_dofs``: the tip, then the internal nodes), the FE structure, lump-based modal damping and strip
    aerodynamics minus the condensed ones the model has on its tip block. Added to the residual's linear terms, so
    that trim, linearisation and time march all see the same wing; with N = 1 every correction is exactly zero."""

    element_count: int
    wing_dofs: np.ndarray
    mass: np.ndarray  # (6N, 6N)
    damping: np.ndarray  # structural (modal) damping
    stiffness: np.ndarray  # structural stiffness
    finite_element_wing: FiniteElementWing
    condensed_wing: CondensedWing

    @classmethod
    def build(cls, parameters, condensed_lumped_mass: np.ndarray, model_dimension: int,
              element_count: int) -> "WingElementTerms":
        """``condensed_lumped_mass`` (6, 6): wing + pylon + rotor as a rigid lump at the hub (``wing_parts``)."""
        fe = FiniteElementWing.from_parameters(parameters.wing, element_count)
        condensed = CondensedWing.from_parameters(parameters.wing)
        loss = parameters.wing.structural_loss_factor
        lumped = fe.mass.copy()
        lumped[:NODE_DOFS, :NODE_DOFS] -= condensed.mass
        lumped[:NODE_DOFS, :NODE_DOFS] += condensed_lumped_mass
        fe_damping, _ = modal_damping_matrix(lumped, fe.stiffness, loss)
        condensed_damping, _ = modal_damping_matrix(condensed_lumped_mass, condensed.stiffness, loss)
        return cls(int(element_count), wing_dof_indices(model_dimension, element_count),
                   _less_tip_block(fe.mass, condensed.mass), _less_tip_block(fe_damping, condensed_damping),
                   _less_tip_block(fe.stiffness, condensed.stiffness), fe, condensed)

    def aerodynamic(self, flight_speed: float, density: float, compressibility_factor: float):
        """(K_a, C_a) corrections of the strip aerodynamics at ``flight_speed``."""
        fe_k, fe_c = self.finite_element_wing.aerodynamic_matrices(flight_speed, density, compressibility_factor)
        cond_k, cond_c = self.condensed_wing.aerodynamic_matrices(flight_speed, density, compressibility_factor)
        return _less_tip_block(fe_k, cond_k), _less_tip_block(fe_c, cond_c)

    def add_structure(self, mass: np.ndarray, damping: np.ndarray, stiffness: np.ndarray) -> None:
        """Add the structural corrections to a model's (n, n) matrices (in place)."""
        block = np.ix_(self.wing_dofs, self.wing_dofs)
        mass[block] += self.mass
        damping[block] += self.damping
        stiffness[block] += self.stiffness

    def add_aerodynamics(self, damping: np.ndarray, stiffness: np.ndarray, flight_speed: float, density: float,
                         compressibility_factor: float) -> None:
        """Add the aerodynamic corrections at ``flight_speed`` to a model's (n, n) matrices (in place)."""
        aero_k, aero_c = self.aerodynamic(flight_speed, density, compressibility_factor)
        block = np.ix_(self.wing_dofs, self.wing_dofs)
        damping[block] += aero_c
        stiffness[block] += aero_k


def _less_tip_block(finite_element: np.ndarray, condensed: np.ndarray) -> np.ndarray:
    correction = finite_element.copy()
    correction[:NODE_DOFS, :NODE_DOFS] -= condensed
    return correction


def uncondensed_label_groups(model, groups: tuple[LabelGroup, ...], element_count: int) -> tuple[LabelGroup, ...]:
    """The label groups of a model whose wing is in ``element_count`` elements (its last 6 (N - 1) coordinates the
    internal wing nodes): ``groups`` (``sim.solvers.mode_labels``' groups of its layout) with the wing groups rebuilt from the
    modes of the FE wing with pylon and rotor (weights omega^2 (M phi_k)(M phi_k)^T on all wing DOFs); the tip DOF j
    names the mode with the largest share of kinetic energy (diagonal estimate) in j."""
    size = model.dimension
    wing_dofs = wing_dof_indices(size, element_count)
    full = finite_element_wing_matrices(model, element_count)
    eigenvalues, modes = eigh(full.structural_stiffness, full.lumped_mass)
    energy = np.abs(modes) ** 2 * np.diag(full.lumped_mass)[:, None]  # (wing dof, mode)
    fractions = energy / energy.sum(axis=0)
    rows, columns = linear_sum_assignment(-fractions[:NODE_DOFS])  # tip dof -> mode
    omega = model.parameters.rotor.rotational_speed
    projection = full.lumped_mass @ modes
    names = [d.name for d in model.layout.dofs[:NODE_DOFS]]
    wing_groups = {}
    for dof_index, mode_index in zip(rows, columns):
        label = _WING_DOF_LABEL[names[dof_index]]
        weight = np.zeros((size, size))
        vector = projection[:, mode_index]
        weight[wing_dofs[:, None], wing_dofs[None, :]] = omega**2 * np.outer(vector, vector)
        wing_groups[label] = LabelGroup(label, LABEL_NAMES[label], weight,
                                        float(np.sqrt(max(eigenvalues[mode_index], 0.0))))
    result = []
    for group in groups:
        result.append(wing_groups.pop(group.label) if group.label in wing_groups else group)
    higher = np.setdiff1d(np.arange(modes.shape[1]), columns)
    if len(higher):
        # the 6 (N - 1) wing modes the condensed wing does not have: their energy counts, so that a Floquet mode made
        # of them is not taken for b, c, t ... by the normalisation; the group names no mode (sim.solvers.stability)
        vectors = projection[:, higher]
        weight = np.zeros((size, size))
        weight[wing_dofs[:, None], wing_dofs[None, :]] = omega**2 * vectors @ vectors.T
        result.append(LabelGroup(HIGHER_WING_MODES, "higher wing modes (uncondensed wing)", weight))
    return tuple(result)
