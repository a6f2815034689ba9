"""The system residual, assembled once for every blade model: the virtual-work sum of the proprotor/pylon/wing system
with the blades as a component behind ``BladeComponent``.

    R(t, q, qdot, qddot) = Q_blades,inertia + Q_pylon + Q_hub - Q_aero + K q + C qdot + M qddot - F + dU_blades/dq

The system owns, for every blade model:
- the coordinates' jets (value, rate, acceleration, ``sim.system.jets``) and the wing-tip motion
  (``sim.system.system_parts.wing_tip_motion``);
- the rotor azimuth and the hub rotating frames (``sim.system.rotor_kinematics.rotor_frames``), the hub's root flap
  beta_p + beta_G(m) and its partials dbeta_G(m)/dq (the hub's ``RootFlap`` component, ``sim.system.hubs``), and the
  pitch-flap coupling k_beta beta_G (paper eq 36);
- the rigid bodies it carries, pylon and hub (``pylon_and_hub_inertial_forces``), and the generalised forces of load
  resultants carried by the blade roots (``SystemKinematics.resultant_forces``);
- the linear structure K, C, M, F (wing, wing finite elements, hub springs and the blade model's linear terms, put
  together by the model: ``LinearStructure``);
- the air (flight speed V along +x, the frozen induced velocity along the shaft) and the section aerodynamic theory
  (``sim.aerodynamics.section_kinematics.AerodynamicTheory``), fed by one section-kinematics type for every blade
  (``aerodynamic_forces``);
- the rotor thrust and torque (``system_rotor_loads``) and the mechanical energy (``system_energy``).

A blade component (rigid hinged blades, ``sim.system.rigid_blades``; elastic blades in modes,
``sim.system.elastic_blades``) gives its own kinematics from the system's, the inertial virtual work of its mass, the
motion of its aerodynamic stations (``BladeStations``), the virtual work of forces and couples at those stations,
its nonlinear strain forces and its energies. It is a frozen dataclass of what its code branches on (part of the
residual's hashable structure); its numbers are a NamedTuple, the field ``blades`` of ``SystemResidualData``.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, NamedTuple, Protocol

import numpy as np

from sim.aerodynamics.section_kinematics import AerodynamicTheory, SectionKinematics
from sim.system import jets
from sim.system.hubs import RootFlap
from sim.system.rotor_kinematics import (
    RotorFrames,
    pylon_and_hub_inertial_forces,
    resultant_generalized_forces,
    rotor_frames,
    station_air_motion,
    with_precone,
)
from sim.system.system_parts import LayoutIndices, LinearStructure, WingTipMotion, wing_tip_motion


class SystemKinematics(NamedTuple):
    """The system's kinematics at a batch of states, what a blade component builds on: the coordinate jets
    ``q_jet`` (3, B, n), the wing tip (``motion``), the hub rotating frames (``frames``), the jets (3, B, N_b) of the
    hub's root flap precone + beta_G(m) (``root_flap``) and of its pitch-flap coupling k_beta beta_G(m)
    (``pitch_flap``), the partials dbeta_G(m)/dq (B, N_b, n) (``flap_partial``), k_beta (``pitch_flap_coupling``), the
    collective at 0.75 R [rad] and the layout's indices."""

    q_jet: Any
    motion: WingTipMotion
    frames: RotorFrames
    root_flap: Any
    pitch_flap: Any
    flap_partial: Any
    pitch_flap_coupling: Any
    collective: Any
    layout_indices: LayoutIndices

    def resultant_forces(self, force, hub_moment):
        """Generalised forces (B, n) on the system's coordinates (wing tip, rotor azimuth, hub) of per-blade
        resultants carried by the blade roots: ``force`` (B, N_b, 3), its moment about the rotor centre
        ``hub_moment`` (B, N_b, 3), inertial components (``resultant_generalized_forces``)."""
        return resultant_generalized_forces(self.motion, self.frames, self.layout_indices, self.flap_partial, force,
                                            hub_moment)


@dataclass(frozen=True, eq=False)
class BladeStations:
    """The blade component's aerodynamic stations, what the system's aerodynamics reads: the jets of the frame the
    stations are resolved in (3, B, N_b, 3, 3), their inertial position, velocity and acceleration (B, N_b, S, 3),
    the chord (towards the leading edge) and normal axes of each section in that frame's components (B, N_b, S, 3), the
    section's inertial pitch rate, its pitch rate and acceleration relative to the blade frame, the aerodynamic
    centre ahead of the section's reference axis [m] (B, N_b, S), and the quadrature weights dr [m] (S,)."""

    frame: Any
    position: Any
    velocity: Any
    acceleration: Any
    chord_axis: Any
    normal_axis: Any
    pitch_rate: Any
    pitch_rate_relative_to_blade: Any
    pitch_acceleration_relative_to_blade: Any
    aerodynamic_centre_forward_of_axis: Any
    weight: Any


class BladeComponent(Protocol):
    """The blades of the rotor as a component of the system residual (module docstring). ``data`` is the blade
    component's NamedTuple of numbers, ``blades`` what its ``kinematics`` returned; arrays are batched (B leading)
    NumPy or JAX arrays, forces generalised on the n system coordinates."""

    label: str
    """What the blades are, in messages (``rigid blades``)."""

    def kinematics(self, data, system: SystemKinematics):
        """The blades' kinematics from the system's (their frames, own coordinates' jets, partial velocities); it
        keeps ``system`` as its field ``system``."""

    def inertial_forces(self, data, blades):
        """(B, n): sum over the blade mass of (dr/dq_i) . rddot dm (and the blades' own linear inertia where the
        model keeps it in M)."""

    def stations(self, data, blades) -> BladeStations:
        """The motion of the aerodynamic stations (``BladeStations``)."""

    def station_forces(self, data, blades, stations: BladeStations, force, couple):
        """(B, n): the virtual work of forces ``force`` (B, N_b, S, 3) at the stations (inertial components, already
        times the weights) and, unless None, of couples ``couple`` (B, N_b, S) about the section axes."""

    def strain_forces(self, data, blades):
        """(B, n): the gradient of the blades' strain energy beyond the linear K q - F (zero where it is linear)."""

    def kinetic_energy(self, data, blades):
        """(B,): the kinetic energy of the blade mass (not of what M holds)."""

    def strain_energy(self, data, blades):
        """(B,): the blades' strain energy beyond the linear q^T K q / 2 - F q."""


@dataclass(frozen=True)
class SystemResidualStructure:
    """What the system residual is specialised on (hashable: one compiled program per structure and batch size):
    the layout's wing-tip and azimuth indices, the blade count, the blade component and the hub's root flap
    (``sim.system.hubs.RootFlap``). Whether airloads act is data (``SystemResidualData.airload_factor``), so that a
    system in vacuo shares the compiled code of the same system in the air."""

    layout_indices: LayoutIndices
    blade_count: int
    blades: BladeComponent
    root_flap: RootFlap

    @property
    def label(self) -> str:
        """The system in messages: its blades."""
        return self.blades.label


class SystemResidualData(NamedTuple):
    """Every number the system residual reads, SI (a pytree: the compiled residual takes it as an argument, so that
    another operating point or parameter set reuses the compiled code)."""

    rotational_speed: float
    precone: float
    mast_height: float
    pylon_centre_of_mass_forward: float
    pylon_mass: float
    pylon_inertia: np.ndarray  # (3, 3) wing-tip axes
    hub_inertia: np.ndarray  # (3, 3) hub axes
    flap_map: np.ndarray  # (N_b, n) the hub's constant root flap map G (``sim.system.hubs.ConstantRootFlap``)
    pitch_flap_coupling: float  # k_beta (paper eq 36)
    flight_speed: float
    induced_velocity: float
    collective: float
    aerodynamics: AerodynamicTheory
    airload_factor: float  # 1 in the air, 0 in vacuo (the blade airloads times this; no airloads at all in vacuo)
    linear_stiffness: np.ndarray
    linear_damping: np.ndarray
    linear_mass: np.ndarray
    linear_load: np.ndarray
    blades: Any  # the blade component's NamedTuple


def system_residual_data(parameters, operating_point, flap_map: np.ndarray, aerodynamics: AerodynamicTheory,
                         linear: LinearStructure, blades, *, vacuum: bool) -> SystemResidualData:
    """The system's numbers from ``parameters`` (``sim.parameters.SystemParameters``) at ``operating_point``, the
    hub's constant root flap map G (``sim.system.hubs.Hub.root_flap_map``), the section theory, the linear structure
    (without wing airloads in vacuo) and the blade component's data; ``vacuum``: no blade airloads."""
    rotor, pylon = parameters.rotor, parameters.pylon
    hub_polar = rotor.hub_polar_inertia
    return SystemResidualData(
        rotational_speed=rotor.rotational_speed,
        precone=rotor.precone,
        mast_height=pylon.mast_height,
        pylon_centre_of_mass_forward=pylon.centre_of_mass_forward_of_elastic_axis,
        pylon_mass=pylon.mass,
        pylon_inertia=np.diag([pylon.roll_inertia, pylon.pitch_inertia, pylon.yaw_inertia]),
        hub_inertia=np.diag([0.5 * hub_polar, 0.5 * hub_polar, hub_polar]),
        flap_map=flap_map,
        pitch_flap_coupling=rotor.pitch_flap_coupling,
        flight_speed=parameters.flight_speed(operating_point.inflow_ratio),
        induced_velocity=operating_point.induced_velocity,
        collective=operating_point.collective,
        aerodynamics=aerodynamics,
        airload_factor=0.0 if vacuum else 1.0,
        linear_stiffness=linear.stiffness,
        linear_damping=linear.damping,
        linear_mass=linear.mass,
        linear_load=linear.load,
        blades=blades,
    )


def system_kinematics(structure: SystemResidualStructure, data: SystemResidualData, t, q, qd, qdd) -> SystemKinematics:
    """The system's kinematics (``SystemKinematics``) at (B,) times and (B, n) states."""
    xp = jets.namespace(t, q, qd, qdd)
    index = structure.layout_indices
    q_jet = xp.stack([q, qd, qdd])  # (3, B, n)
    motion = wing_tip_motion(data.mast_height, data.pylon_centre_of_mass_forward, q_jet, index)
    frames = rotor_frames(motion, q_jet, t, data.rotational_speed, structure.blade_count, index)
    flap = structure.root_flap.motion(data.flap_map, q_jet, frames.azimuth)
    return SystemKinematics(q_jet, motion, frames, with_precone(flap.angle, data.precone),
                            data.pitch_flap_coupling * flap.angle, flap.partial, data.pitch_flap_coupling,
                            data.collective, index)


def blade_kinematics(structure: SystemResidualStructure, data: SystemResidualData, t, q, qd, qdd):
    """The blade component's kinematics (which hold the system's) at (B,) times and (B, n) states."""
    return structure.blades.kinematics(data.blades, system_kinematics(structure, data, t, q, qd, qdd))


def system_residual(structure: SystemResidualStructure, data: SystemResidualData, t, q, qd, qdd):
    """R (B, n) of the module docstring at (B,) times and (B, n) states; NumPy or JAX arrays."""
    component = structure.blades
    blades = blade_kinematics(structure, data, t, q, qd, qdd)
    system = blades.system
    result = component.inertial_forces(data.blades, blades) + pylon_and_hub_inertial_forces(
        system.motion, system.frames, structure.layout_indices.rotor_azimuth, data.pylon_mass, data.pylon_inertia,
        data.hub_inertia)
    # in vacuo the factor is 0 and the (finite) airloads vanish exactly: R is that of a residual without them
    result = result - data.airload_factor * aerodynamic_forces(structure, data, blades)[0]
    result = (result + q @ data.linear_stiffness.T + qd @ data.linear_damping.T + qdd @ data.linear_mass.T
              - data.linear_load)
    return result + component.strain_forces(data.blades, blades)


def aerodynamic_forces(structure: SystemResidualStructure, data: SystemResidualData, blades):
    """Generalised airloads (B, n) and the resultant rotor airload (B, 3) in inertial components: the stations'
    motion relative to the air (``station_air_motion``), resolved on the section's chord and normal axes, given to the
    section theory; its forces turned to inertial components and its couples handed back to the blade component
    for their virtual work."""
    xp = jets.namespace(blades.system.q_jet)
    stations = structure.blades.stations(data.blades, blades)
    air = station_air_motion(stations.frame, stations.velocity, stations.acceleration, blades.system.frames,
                             data.flight_speed, data.induced_velocity)
    chord, normal = stations.chord_axis, stations.normal_axis
    loads = data.aerodynamics.section_loads(SectionKinematics(
        chordwise_air_velocity=xp.sum(chord * air.relative_velocity, axis=-1),
        normal_air_velocity=xp.sum(normal * air.relative_velocity, axis=-1),
        normal_acceleration=xp.sum(normal * air.acceleration, axis=-1),
        normal_acceleration_relative_to_air=xp.sum(normal * air.acceleration_relative_to_air, axis=-1),
        pitch_rate=stations.pitch_rate,
        pitch_rate_relative_to_blade=stations.pitch_rate_relative_to_blade,
        pitch_acceleration_relative_to_blade=stations.pitch_acceleration_relative_to_blade,
        aerodynamic_centre_forward_of_axis=stations.aerodynamic_centre_forward_of_axis,
    ))
    force_in_frame = loads.chordwise_force[..., None] * chord + loads.normal_force[..., None] * normal
    force = jets.einsum("bmij,bmkj->bmki", stations.frame[0], force_in_frame) * stations.weight[:, None]
    couple = None if loads.pitching_moment is None else loads.pitching_moment * stations.weight
    generalized = structure.blades.station_forces(data.blades, blades, stations, force, couple)
    return generalized, force.sum(axis=(1, 2))


@dataclass(frozen=True)
class RotorLoads:
    """Rotor thrust along the shaft [N] (forward positive) and aerodynamic torque [N m] in the direction of
    rotation (positive drives the rotor)."""

    thrust: float
    torque: float


def system_rotor_loads(structure: SystemResidualStructure, data: SystemResidualData, t, q, qd, qdd):
    """(B, 2): the rotor thrust along the shaft [N] and the aerodynamic torque on the rotor azimuth [N m] (positive
    drives the rotor)."""
    xp = jets.namespace(t, q, qd, qdd)
    blades = blade_kinematics(structure, data, t, q, qd, qdd)
    generalized, resultant = aerodynamic_forces(structure, data, blades)
    thrust = xp.sum(resultant * blades.system.frames.shaft, axis=-1)
    return xp.stack([thrust, generalized[:, structure.layout_indices.rotor_azimuth]], axis=-1)


def system_energy(structure: SystemResidualStructure, data: SystemResidualData, t, q, qd):
    """(B,): kinetic energy in the inertial frame (blade mass, pylon and hub rigid bodies, qdot^T M qdot / 2) plus
    strain energy (q^T K q / 2 - F q and the blades' nonlinear part) [J]: conserved in vacuo without damping (the
    rotor is free, so nothing does work on the system). NumPy."""
    component = structure.blades
    blades = blade_kinematics(structure, data, t, q, qd, np.zeros_like(q))
    system = blades.system
    energy = component.kinetic_energy(data.blades, blades)
    pylon_velocity = system.motion.pylon_centre[1]
    energy = energy + 0.5 * data.pylon_mass * np.sum(pylon_velocity * pylon_velocity, -1)
    for rotation, inertia in ((system.motion.wing_rotation, data.pylon_inertia),
                              (system.frames.hub_rotation, data.hub_inertia)):
        omega, _ = jets.angular_velocity(rotation)
        body = np.einsum("bji,bj->bi", rotation[0], omega)
        energy = energy + 0.5 * np.einsum("bi,ij,bj->b", body, inertia, body)
    energy = energy + 0.5 * np.einsum("bi,ij,bj->b", qd, data.linear_mass, qd)
    return energy + system_strain_energy(structure, data, q, blades)


def system_strain_energy(structure: SystemResidualStructure, data: SystemResidualData, q, blades=None):
    """(B,): q^T K q / 2 - F q plus the blades' nonlinear strain energy [J] at (B, n) displacements. NumPy."""
    if blades is None:
        zeros = np.zeros_like(q)
        blades = blade_kinematics(structure, data, np.zeros(q.shape[0]), q, zeros, zeros)
    energy = 0.5 * np.einsum("bi,ij,bj->b", q, data.linear_stiffness, q) - q @ data.linear_load
    return energy + structure.blades.strain_energy(data.blades, blades)
