"""Parts shared by the blade models: the wing-tip motion, the condensed wing and its drawing, the blade's
aerodynamic stations and section data (one implementation, used by ``sim.system.rigid_blade_model`` and
``sim.system.elastic_blade_model``; the hub in ``sim.system.hubs``, the rotor frames and the pylon and hub bodies in
``sim.system.rotor_kinematics``)."""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import TYPE_CHECKING, NamedTuple

import numpy as np

from sim.system import jets
from sim.aerodynamics.quasi_steady import SectionAerodynamics
from sim.caveats import Caveat, CaveatKind
from sim.system.frames import wing_tip_rotation
from sim.parameters import COLLECTIVE_REFERENCE_RADIUS_FRACTION, SystemParameters
from sim.structure.wing import CondensedWing, modal_damping_matrix, rigid_body_mass_matrix

if TYPE_CHECKING:
    from sim.structure.wing_finite_elements import WingElementTerms


AERODYNAMIC_STATIONS = 12
"""Gauss-Legendre stations of the blade airloads between the root cut-out and the tip."""


@dataclass(frozen=True, eq=False)
class AerodynamicStations:
    """Radii r [m], quadrature weights dr [m] and twist(r) - twist(0.75 R) [rad] of the blade's aerodynamic stations
    (``AERODYNAMIC_STATIONS`` Gauss points from the root cut-out to the tip)."""

    radius: np.ndarray
    weight: np.ndarray
    twist: np.ndarray


def aerodynamic_stations(parameters: SystemParameters) -> AerodynamicStations:
    rotor = parameters.rotor
    radius = rotor.radius
    points, weights = np.polynomial.legendre.leggauss(AERODYNAMIC_STATIONS)
    start = rotor.root_cutout * radius
    station_radius = start + 0.5 * (points + 1.0) * (radius - start)
    table = parameters.blade.section_table
    twist = (table.interpolate("twist", station_radius / radius)
             - table.interpolate("twist", np.array([COLLECTIVE_REFERENCE_RADIUS_FRACTION]))[0])
    return AerodynamicStations(station_radius, 0.5 * weights * (radius - start), twist)


@dataclass(frozen=True)
class LayoutIndices:
    alpha_h: int
    phi_h: int
    zeta_h: int
    rotor_azimuth: int

    @classmethod
    def of(cls, layout) -> "LayoutIndices":
        return cls(layout.index("alpha_h"), layout.index("phi_h"), layout.index("zeta_h"), layout.index("rotor_azimuth"))


def rigid_body_rotation_forces(rotation_jet: np.ndarray, angular_partial: np.ndarray, body_inertia: np.ndarray) -> np.ndarray:
    """Generalised inertial forces of a rigid body's rotation: (d omega / d qdot_i) . (I alpha + omega x I omega).

    ``rotation_jet`` (3, B, 3, 3), ``angular_partial`` (B, n, 3), ``body_inertia`` (3, 3) in body axes.
    """
    xp = jets.namespace(rotation_jet, angular_partial)
    omega, alpha = jets.angular_velocity(rotation_jet)  # (B, 3)
    c0 = rotation_jet[0]
    inertia_world = jets.product(jets.product(c0, body_inertia), xp.swapaxes(c0, -1, -2))
    i_omega = jets.contract("bij,bj->bi", inertia_world, omega)
    moment = jets.contract("bij,bj->bi", inertia_world, alpha) + jets.cross(omega, i_omega)
    return jets.contract("bik,bk->bi", angular_partial, moment)


def section_aerodynamics(parameters: SystemParameters, theory: type[SectionAerodynamics]) -> SectionAerodynamics:
    """The blade section aerodynamics of ``parameters`` with the theory ``theory`` (a ``SectionAerodynamics``)."""
    return theory(
        density=parameters.air_density,
        chord=parameters.blade_chord,
        lift_curve_slope=parameters.blade.lift_curve_slope,
        drag_coefficient=parameters.blade.drag_coefficient,
        speed_of_sound=parameters.air.speed_of_sound,
        mach_correction=parameters.air.mach_correction,
        mach_limit=parameters.air.mach_limit,
    )


def mach_limit_caveat(parameters: SystemParameters, inflow_ratio: float, induced_velocity: float) -> Caveat | None:
    """A CLAMPED caveat where the blade sections outboard of some radius run faster than ``air.mach_limit``, so that
    their Prandtl-Glauert factor is held at the limit's: section speed U(r) = sqrt((Omega r)^2 + (V + v_i)^2)."""
    rotor = parameters.rotor
    limit_speed = parameters.air.mach_limit * parameters.air.speed_of_sound
    axial = parameters.flight_speed(inflow_ratio) + induced_velocity
    tip_speed = math.hypot(rotor.rotational_speed * rotor.radius, axial)
    if tip_speed <= limit_speed:
        return None
    inboard = math.sqrt(max(limit_speed**2 - axial**2, 0.0)) / rotor.rotational_speed
    return Caveat(
        CaveatKind.CLAMPED, "Mach correction",
        f"the section Mach number passes air.mach_limit = {parameters.air.mach_limit:g} outboard of "
        f"r/R = {inboard / rotor.radius:.3f} (tip Mach {tip_speed / parameters.air.speed_of_sound:.3f}); the "
        "Prandtl-Glauert factor is held at the limit's value there",
        inflow_ratio)


@dataclass(frozen=True, eq=False)
class WingParts:
    """The condensed wing, its modal structural damping (6, 6) and the lumped (wing + pylon + rotor) mass (6, 6)."""

    wing: CondensedWing
    damping: np.ndarray
    lumped_mass: np.ndarray
    mode_frequencies: np.ndarray


def wing_parts(parameters: SystemParameters, rotor_mass: float, rotor_polar_inertia: float) -> WingParts:
    """Wing structure and the modal damping of the wing modes with pylon and rotor (a rigid lump at the hub)."""
    wing = CondensedWing.from_parameters(parameters.wing)
    pylon = parameters.pylon
    lumped = wing.mass + rigid_body_mass_matrix(
        pylon.mass,
        np.array([-pylon.centre_of_mass_forward_of_elastic_axis, 0.0, 0.0]),
        np.diag([pylon.roll_inertia, pylon.pitch_inertia, pylon.yaw_inertia]),
    )
    lumped = lumped + rigid_body_mass_matrix(
        rotor_mass,
        np.array([-pylon.mast_height, 0.0, 0.0]),
        np.diag([rotor_polar_inertia, 0.5 * rotor_polar_inertia, 0.5 * rotor_polar_inertia]),
    )
    damping, frequencies = modal_damping_matrix(lumped, wing.stiffness, parameters.wing.structural_loss_factor)
    return WingParts(wing, damping, lumped, frequencies)


class LinearStructure(NamedTuple):
    """The linear part of the residual, K q + C qdot + M qddot - F, on the system coordinates: stiffness, damping and
    mass (n, n) [N/m, N s/m, kg and their angular forms] and the constant load F (n,)."""

    stiffness: np.ndarray
    damping: np.ndarray
    mass: np.ndarray
    load: np.ndarray


def wing_and_hub_structure(dimension: int, wing: WingParts, wing_elements: WingElementTerms | None,
                           hub_springs) -> LinearStructure:
    """The system's own structural linear terms on ``dimension`` coordinates, to which a blade model adds its
    blades': the condensed wing's structure and modal damping, its finite-element corrections, and the hub's springs
    and dampers (``sim.system.hubs.HubSprings``); no constant load. Independent of the operating point."""
    n = dimension
    stiffness, damping, mass = np.zeros((n, n)), np.zeros((n, n)), np.zeros((n, n))
    stiffness[:6, :6] = wing.wing.stiffness
    damping[:6, :6] = wing.damping
    mass[:6, :6] = wing.wing.mass
    if wing_elements is not None:
        wing_elements.add_structure(mass, damping, stiffness)
    stiffness += hub_springs.stiffness
    damping += hub_springs.damping
    return LinearStructure(stiffness, damping, mass, np.zeros(n))


def with_wing_airloads(structure: LinearStructure, parameters: SystemParameters, wing: WingParts,
                       wing_elements: WingElementTerms | None, aerodynamics, flight_speed: float,
                       vacuum: bool) -> LinearStructure:
    """``structure`` (copied) plus the wing's strip aerodynamics at ``flight_speed`` (none in vacuo; the section
    theory's compressibility factor) and their finite-element corrections."""
    aerodynamic_state = (0.0 if vacuum else flight_speed, parameters.air_density,
                         float(aerodynamics.compressibility_factor(np.array(flight_speed))))
    wing_aero_k, wing_aero_c = wing.wing.aerodynamic_matrices(*aerodynamic_state)
    stiffness, damping = structure.stiffness.copy(), structure.damping.copy()
    stiffness[:6, :6] += wing_aero_k
    damping[:6, :6] += wing_aero_c
    if wing_elements is not None:
        wing_elements.add_aerodynamics(damping, stiffness, *aerodynamic_state)
    return LinearStructure(stiffness, damping, structure.mass.copy(), structure.load.copy())


@dataclass(frozen=True, eq=False)
class WingTipMotion:
    """Jets of the wing-tip rotation (3, B, 3, 3), tip, hub and pylon centre (3, B, 3); world rotation axes of the
    tip rotation DOFs ``tip_axes`` (B, n, 3) (zero rows for the other DOFs)."""

    wing_rotation: np.ndarray
    tip: np.ndarray
    hub: np.ndarray
    pylon_centre: np.ndarray
    tip_axes: np.ndarray

    def partials(self, point: np.ndarray) -> np.ndarray:
        """dr/dq_i (B, n, ..., 3) of points (B, ..., 3) rigidly attached to the wing tip (tip DOFs only)."""
        xp = jets.namespace(point, self.tip_axes)
        batch, n = self.tip_axes.shape[:2]
        extra = point.ndim - 2
        lever = point - xp.expand_dims(self.tip[0], tuple(range(1, 1 + extra)))
        axes = xp.expand_dims(self.tip_axes, tuple(range(2, 2 + extra)))  # (B, n, ..., 3)
        moving = jets.cross(axes, lever[:, None])
        translation = np.zeros((n, 3))  # constant: the unit vectors of the three tip translations
        translation[0:3, 0:3] = np.eye(3)
        return moving + np.expand_dims(translation, (0,) + tuple(range(2, 2 + extra)))


def wing_tip_motion(mast_height, centre_of_mass_forward_of_elastic_axis, q_jet: np.ndarray,
                    index: LayoutIndices) -> WingTipMotion:
    """Wing-tip, hub and pylon kinematics from the coordinate jets ``q_jet`` (3, B, n); the hub lies ``mast_height``
    [m] and the pylon's centre of mass ``centre_of_mass_forward_of_elastic_axis`` [m] ahead of the wing elastic axis.

    Partial velocities are geometric: a point p downstream of a rotational joint of world axis a through the point o
    moves by dp/dtheta = a x (p - o); translations move every point by their unit vector.
    """
    batch, n = q_jet.shape[1:]
    wing_rotation = wing_tip_rotation(q_jet[..., index.alpha_h], q_jet[..., index.phi_h], q_jet[..., index.zeta_h])
    tip = q_jet[..., 0:3]
    xp = jets.namespace(q_jet, mast_height)
    hub = tip - mast_height * wing_rotation[..., :, 0]
    pylon_centre = tip - centre_of_mass_forward_of_elastic_axis * wing_rotation[..., :, 0]
    c_yaw = jets.rotation(2, q_jet[..., index.zeta_h])[0]
    c_yaw_pitch = c_yaw @ jets.rotation(1, -q_jet[..., index.alpha_h])[0]
    tip_axes = xp.zeros((batch, n, 3))
    tip_axes = jets.replaced(tip_axes, (slice(None), index.zeta_h), xp.array([0.0, 0.0, 1.0]))
    tip_axes = jets.replaced(tip_axes, (slice(None), index.alpha_h), -c_yaw[..., :, 1])
    tip_axes = jets.replaced(tip_axes, (slice(None), index.phi_h), -c_yaw_pitch[..., :, 0])
    return WingTipMotion(wing_rotation, tip, hub, pylon_centre, tip_axes)


def wing_line(parameters: SystemParameters, q: np.ndarray, index: LayoutIndices, wing_points: int) -> np.ndarray:
    """Points (T, wing_points, 3) of the deformed wing elastic axis, root to tip (cubic cantilever shapes)."""
    length = parameters.wing.semispan
    xi = np.linspace(0.0, 1.0, wing_points)
    n3, n4 = 3 * xi**2 - 2 * xi**3, length * (xi**3 - xi**2)
    x_h, y_h, z_h = q[:, 0], q[:, 1], q[:, 2]
    wing = np.zeros((q.shape[0], wing_points, 3))
    wing[..., 0] = n3 * x_h[:, None] - n4 * (q[:, index.zeta_h])[:, None]  # x = -v, v' = zeta_h
    wing[..., 1] = (xi - 1.0) * length + xi * y_h[:, None]
    wing[..., 2] = n3 * z_h[:, None] - n4 * (q[:, index.phi_h])[:, None]  # w' = -phi_h
    return wing


def wing_planform(parameters: SystemParameters, q: np.ndarray, index: LayoutIndices,
                  wing_points: int) -> tuple[np.ndarray, np.ndarray]:
    """Leading and trailing edges (T, wing_points, 3) of the deformed wing at the stations of :func:`wing_line`.

    The section at span fraction xi is pitched nose down by xi alpha_h (the linear torsion shape of the condensed
    wing, ``sim.structure.wing``) about the elastic axis, which lies a quarter chord plus the aerodynamic centre's offset aft
    of the leading edge (the quarter chord is the aerodynamic centre of strip theory).
    """
    wing = parameters.wing
    axis = wing_line(parameters, q, index, wing_points)
    elastic_axis_from_leading_edge = 0.25 * wing.chord + wing.aerodynamic_centre_forward_of_elastic_axis
    xi = np.linspace(0.0, 1.0, wing_points)
    pitch = xi[None, :] * q[:, index.alpha_h][:, None]
    forward = np.stack([-np.cos(pitch), np.zeros_like(pitch), -np.sin(pitch)], axis=-1)
    leading = axis + elastic_axis_from_leading_edge * forward
    trailing = axis - (wing.chord - elastic_axis_from_leading_edge) * forward
    return leading, trailing

