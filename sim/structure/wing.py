"""The cantilever wing statically condensed to its six tip DOFs (paper III.B, eqs 25-30).

A uniform Euler-Bernoulli cantilever of semispan L, clamped at the root. Condensing to the tip (Guyan reduction) is
exact for static tip loads: the retained shapes are the cubic Hermite shapes N3 = 3 xi^2 - 2 xi^3, N4 = L (xi^3 - xi^2)
for bending and xi for torsion and extension (xi = y / L). Tip coordinates: beam (w, w') = (z_h, -phi_h), chord
(v, v') = (-x_h, zeta_h), torsion phi = -alpha_h, extension u = y_h (eqs 25-30).

    bending stiffness  EI / L^3 [[12, -6L], [-6L, 4L^2]],   consistent mass  m L / 420 [[156, -22L], [-22L, 4L^2]]
    torsion            GJ / L,                             I_theta L / 3
    extension          EA / L,                             m L / 3

Wing strip aerodynamics (quasi-steady, no pitch-rate or apparent-mass terms, no steady lift: gravity and trim lift
are not modelled): lift per span L' = q c a (phi - wdot / V) at the aerodynamic centre, a distance e ahead of the
elastic axis, so M' = e L' nose up; q = rho V^2 / 2, a Mach-corrected like the blades. Projected on the shapes this
gives constant aerodynamic stiffness and damping matrices on the tip DOFs.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from sim.parameters import WingParameters

BEAM_FROM_TIP = np.array([[0, 0, 1, 0, 0, 0], [0, 0, 0, 0, -1, 0]], dtype=float)
CHORD_FROM_TIP = np.array([[-1, 0, 0, 0, 0, 0], [0, 0, 0, 0, 0, 1]], dtype=float)
TORSION_FROM_TIP = np.array([[0, 0, 0, -1, 0, 0]], dtype=float)
AXIAL_FROM_TIP = np.array([[0, 1, 0, 0, 0, 0]], dtype=float)


def _bending_stiffness(bending_stiffness: float, length: float) -> np.ndarray:
    return bending_stiffness / length**3 * np.array([[12.0, -6.0 * length], [-6.0 * length, 4.0 * length**2]])


def _bending_mass(mass_per_length: float, length: float) -> np.ndarray:
    return mass_per_length * length / 420.0 * np.array([[156.0, -22.0 * length], [-22.0 * length, 4.0 * length**2]])


@dataclass(frozen=True, eq=False)
class CondensedWing:
    """Stiffness and mass of the wing structure on the tip DOFs (x_h, y_h, z_h, alpha_h, phi_h, zeta_h)."""

    stiffness: np.ndarray
    mass: np.ndarray
    parameters: WingParameters
    aerodynamic_stiffness_shape: np.ndarray  # -int proj^T twist dy (per unit q c a)
    aerodynamic_damping_shape: np.ndarray  # int proj^T plunge dy (per unit q c a / V)

    @classmethod
    def from_parameters(cls, wing: WingParameters) -> "CondensedWing":
        length = wing.semispan
        beam = wing.beam_bending_stiffness * wing.beam_stiffness_factor
        chord = wing.chord_bending_stiffness * wing.chord_stiffness_factor
        torsion = wing.torsional_stiffness * wing.torsion_stiffness_factor
        stiffness = (
            BEAM_FROM_TIP.T @ _bending_stiffness(beam, length) @ BEAM_FROM_TIP
            + CHORD_FROM_TIP.T @ _bending_stiffness(chord, length) @ CHORD_FROM_TIP
            + TORSION_FROM_TIP.T @ TORSION_FROM_TIP * (torsion / length)
            + AXIAL_FROM_TIP.T @ AXIAL_FROM_TIP * (wing.axial_stiffness / length)
        )
        mass = (
            BEAM_FROM_TIP.T @ _bending_mass(wing.mass_per_length, length) @ BEAM_FROM_TIP
            + CHORD_FROM_TIP.T @ _bending_mass(wing.mass_per_length, length) @ CHORD_FROM_TIP
            + TORSION_FROM_TIP.T @ TORSION_FROM_TIP * (wing.torsional_inertia_per_length * length / 3.0)
            + AXIAL_FROM_TIP.T @ AXIAL_FROM_TIP * (wing.mass_per_length * length / 3.0)
        )
        xi, weights = np.polynomial.legendre.leggauss(8)
        xi = 0.5 * (xi + 1.0)
        weights = 0.5 * weights * length
        plunge_shapes = np.stack([3 * xi**2 - 2 * xi**3, length * (xi**3 - xi**2)])  # (2, points) on (w, w')
        plunge = plunge_shapes.T @ BEAM_FROM_TIP  # w(y) = plunge @ q_tip
        twist = xi[:, None] * TORSION_FROM_TIP  # phi(y) = twist @ q_tip
        # L' = lift_factor (twist q - plunge qdot / V);  Q = int (plunge^T L' + twist^T e L') dy
        projection = plunge + wing.aerodynamic_centre_forward_of_elastic_axis * twist
        stiffness_shape = -np.einsum("p,pi,pj->ij", weights, projection, twist)
        damping_shape = np.einsum("p,pi,pj->ij", weights, projection, plunge)
        return cls(stiffness, mass, wing, stiffness_shape, damping_shape)

    def aerodynamic_matrices(
        self, flight_speed: float, density: float, compressibility_factor: float
    ) -> tuple[np.ndarray, np.ndarray]:
        """Aerodynamic stiffness and damping (K_a, C_a) on the tip DOFs: generalised force Q = -K_a q - C_a qdot."""
        wing = self.parameters
        if not wing.aerodynamics or flight_speed <= 0.0:
            return np.zeros((6, 6)), np.zeros((6, 6))
        lift_factor = 0.5 * density * flight_speed**2 * wing.chord * wing.lift_curve_slope * compressibility_factor
        stiffness = lift_factor * self.aerodynamic_stiffness_shape
        damping = lift_factor / flight_speed * self.aerodynamic_damping_shape
        return stiffness, damping


def rigid_body_mass_matrix(mass: float, offset: np.ndarray, inertia_about_centre: np.ndarray) -> np.ndarray:
    """Small-motion mass matrix of a rigid body on the tip DOFs (x_h, y_h, z_h, alpha_h, phi_h, zeta_h).

    The body's centre of mass is at ``offset`` (wing-tip axes) from the tip; rotations in inertial components are
    theta = (-phi_h, -alpha_h, zeta_h). M = [[m I, -m [r]x], [m [r]x, I_c - m [r]x [r]x]] in (u, theta).
    """
    r = np.asarray(offset, dtype=float)
    cross = np.array([[0.0, -r[2], r[1]], [r[2], 0.0, -r[0]], [-r[1], r[0], 0.0]])
    body = np.block(
        [[mass * np.eye(3), -mass * cross], [mass * cross, inertia_about_centre - mass * cross @ cross]]
    )
    rotation_map = np.zeros((6, 6))
    rotation_map[0, 0] = rotation_map[1, 1] = rotation_map[2, 2] = 1.0
    rotation_map[3, 4] = -1.0  # theta_x = -phi_h
    rotation_map[4, 3] = -1.0  # theta_y = -alpha_h
    rotation_map[5, 5] = 1.0  # theta_z = zeta_h
    return rotation_map.T @ body @ rotation_map


def modal_damping_matrix(mass: np.ndarray, stiffness: np.ndarray, loss_factor: float) -> tuple[np.ndarray, np.ndarray]:
    """Viscous damping giving each undamped mode the damping ratio g/2 (equivalent of structural damping g).

    C = M Phi diag(g omega) Phi^T M with mass-normalised modes Phi. Returns (C, omega).
    """
    from scipy.linalg import eigh

    omega_squared, modes = eigh(stiffness, mass)
    omega = np.sqrt(np.maximum(omega_squared, 0.0))
    damping = mass @ modes @ np.diag(loss_factor * omega) @ modes.T @ mass
    return damping, omega
