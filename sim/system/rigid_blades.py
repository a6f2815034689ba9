"""Rigid hinged blades as a component of the system residual (``sim.system.system_residual.BladeComponent``): the
blades of the paper's comparison model (its Refs. 21-22).

Each blade is a rigid line mass on flap and lag hinges at the offset e from the rotor centre. Its root frame is the
hub rotating frame turned about -y by precone + beta_G(m) (the hub's root flap) + its own flap coordinate (the
collective coning beta_0 on a teetering hub, where the teeter is the differential flap; the flap hinge beta_m of
each blade on a hingeless hub; ``own_flap_map``), then about z by its lag angle. With the hinge point r_e and the
blade axis b, r(s) = r_e + s b, so the inertial virtual work reduces to the blade integrals M_b, S_b = int m s ds,
I_b = int m s^2 ds from the hinge:

    Q_i = dr_e/dq_i . (M_b rddot_e + S_b bddot) + db/dq_i . (S_b rddot_e + I_b bddot)

Partial velocities are geometric: a point p downstream of a rotational joint of world axis a through the point o
moves by dp/dtheta = a x (p - o); translations move every point by their unit vector. The stations lie on the
blade axis (which is the quarter chord: the aerodynamic centre sits on it), pitched by theta_0.75 + twist(r) -
twist(0.75 R) + k_beta beta_G (eq 36); a pitching-moment couple works on the blade's rotations.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import ClassVar, NamedTuple

import numpy as np

from sim.system import jets
from sim.system.rotor_kinematics import flapped_frames, pitch_flap
from sim.system.system_parts import WingTipMotion
from sim.system.system_residual import BladeStations, SystemKinematics


class RigidBladeData(NamedTuple):
    """The rigid blades' numbers, SI: hinge offset, blade mass and its first and second moments about the hinge,
    the aerodynamic stations (distance from the hinge, weights, twist relative to 0.75 R), and the blades' own flap
    and pitch-flap maps (N_b, n) beyond the hub's."""

    hinge_offset: float
    blade_mass: float
    blade_first_moment: float
    blade_second_moment: float
    station_span: np.ndarray  # (K,) from the hinge [m]
    station_weight: np.ndarray  # (K,) [m]
    station_twist: np.ndarray  # (K,) [rad]
    own_flap_map: np.ndarray  # (Nb, n)
    own_pitch_flap_map: np.ndarray  # (Nb, n)


@dataclass(frozen=True)
class RigidBladeKinematics:
    """Jets (value, rate, acceleration) of the hinge points (3, B, N_b, 3), the blade frames (3, B, N_b, 3, 3) and
    axes (3, B, N_b, 3), the pitch-flap coupling (3, B, N_b), and the partial velocities dr_e/dq_i, db/dq_i
    (B, n, N_b, 3) and blade angular partials d omega_blade / d qdot_i (B, n, N_b, 3)."""

    system: SystemKinematics
    hinge: np.ndarray
    blade_frame: np.ndarray
    axis: np.ndarray
    pitch_flap: np.ndarray
    hinge_partial: np.ndarray
    axis_partial: np.ndarray
    blade_angular_partial: np.ndarray

    @property
    def motion(self) -> WingTipMotion:
        return self.system.motion

    @property
    def hub(self) -> np.ndarray:
        return self.system.motion.hub

    @property
    def pylon_centre(self) -> np.ndarray:
        return self.system.motion.pylon_centre

    @property
    def wing_rotation(self) -> np.ndarray:
        return self.system.motion.wing_rotation

    @property
    def hub_rotation(self) -> np.ndarray:
        return self.system.frames.hub_rotation

    @property
    def pylon_partial(self) -> np.ndarray:
        """(B, n, 3): dr/dq_i of the pylon's mass centre (the partial velocities its inertial forces use)."""
        return self.system.motion.partials(self.system.motion.pylon_centre[0])


@dataclass(frozen=True)
class RigidBlades:
    """The rigid-blade component (module docstring), specialised on the lag coordinates of the blades."""

    label: ClassVar[str] = "rigid blades"

    lag_indices: tuple[int, ...]

    def kinematics(self, data: RigidBladeData, system: SystemKinematics) -> RigidBladeKinematics:
        """Hinge points, blade frames and axes from the hub frames of ``system``, with their partial velocities."""
        q_jet, motion, frames = system.q_jet, system.motion, system.frames
        index = system.layout_indices
        blade_count = frames.rotating.shape[2]
        lag_indices = np.array(self.lag_indices)
        hub = motion.hub
        rotating = frames.rotating  # (3, B, Nb, 3, 3)
        flap = system.root_flap + jets.contract("obi,mi->obm", q_jet, data.own_flap_map)
        flapped = flapped_frames(frames, flap)
        blade_frame = jets.matmul(flapped, jets.rotation(2, q_jet[..., lag_indices]))
        axis = blade_frame[..., :, 0]  # (3, B, Nb, 3)
        hinge = hub[:, :, None, :] + data.hinge_offset * rotating[..., :, 0]
        shaft = frames.shaft  # z_H (B, 3)
        hinge_partial = motion.partials(hinge[0])  # (B, n, Nb, 3)
        hinge_partial = jets.replaced(hinge_partial, (slice(None), index.rotor_azimuth),
                                      jets.cross(shaft[:, None, :], hinge[0] - hub[0][:, None, :]))
        # blade axis direction: rotations of every upstream joint
        lag_axis = flapped[0][..., :, 2]
        joint_axes = motion.tip_axes[:, :, None, :] + np.zeros((1, 1, blade_count, 1))
        joint_axes = jets.replaced(joint_axes, (slice(None), index.rotor_azimuth), shaft[:, None, :])
        flap_partial = system.flap_partial + data.own_flap_map  # dbeta(m)/dq (B, Nb, n), the hub's and the own
        joint_axes = joint_axes + jets.contract("bmi,bmk->bimk", flap_partial, frames.flap_axes)
        joint_axes = jets.replaced(joint_axes, (slice(None), lag_indices, np.arange(blade_count)), lag_axis)
        axis_partial = jets.cross(joint_axes, axis[0][:, None])  # (B, n, Nb, 3)
        return RigidBladeKinematics(
            system=system,
            hinge=hinge,
            blade_frame=blade_frame,
            axis=axis,
            pitch_flap=system.pitch_flap + pitch_flap(q_jet, data.own_pitch_flap_map),
            hinge_partial=hinge_partial,
            axis_partial=axis_partial,
            blade_angular_partial=joint_axes,
        )

    def inertial_forces(self, data: RigidBladeData, blades: RigidBladeKinematics):
        """Q_i = dr_e/dq_i . (M a_e + S b'') + db/dq_i . (S a_e + I b'') (module docstring)."""
        hinge_acc = blades.hinge[2]  # (B, Nb, 3)
        axis_acc = blades.axis[2]
        force_hinge = data.blade_mass * hinge_acc + data.blade_first_moment * axis_acc
        force_axis = data.blade_first_moment * hinge_acc + data.blade_second_moment * axis_acc
        return jets.contract("bimk,bmk->bi", blades.hinge_partial, force_hinge) + jets.contract(
            "bimk,bmk->bi", blades.axis_partial, force_axis)

    def stations(self, data: RigidBladeData, blades: RigidBladeKinematics) -> BladeStations:
        """Stations on the blade axis at ``station_span`` from the hinge; the section pitched by the collective,
        the twist and the pitch-flap coupling; the inertial pitch rate is the blade frame's about its axis plus
        k_beta beta_G'."""
        xp = jets.namespace(blades.hinge)
        s = data.station_span  # (K,)
        frame, hinge, axis = blades.blade_frame, blades.hinge, blades.axis
        velocity = hinge[1][..., None, :] + s[:, None] * axis[1][..., None, :]  # (B, Nb, K, 3)
        acceleration = hinge[2][..., None, :] + s[:, None] * axis[2][..., None, :]
        omega_blade, _ = jets.angular_velocity(frame)  # inertial comps (B, Nb, 3)
        omega_blade_b = jets.contract("bmij,bmj->bmi", xp.swapaxes(frame[0], -1, -2), omega_blade)
        pitch = blades.system.collective + data.station_twist + blades.pitch_flap[0][..., None]  # (B, Nb, K)
        cos_p, sin_p = xp.cos(pitch), xp.sin(pitch)
        zero = xp.zeros_like(pitch)
        return BladeStations(
            frame=frame,
            position=hinge[0][..., None, :] + s[:, None] * axis[0][..., None, :],
            velocity=velocity,
            acceleration=acceleration,
            chord_axis=xp.stack([zero, cos_p, sin_p], axis=-1),
            normal_axis=xp.stack([zero, -sin_p, cos_p], axis=-1),
            pitch_rate=omega_blade_b[..., 0][..., None] + blades.pitch_flap[1][..., None],
            pitch_rate_relative_to_blade=zero + blades.pitch_flap[1][..., None],
            pitch_acceleration_relative_to_blade=zero + blades.pitch_flap[2][..., None],
            aerodynamic_centre_forward_of_axis=zero,
            weight=data.station_weight,
        )

    def station_forces(self, data: RigidBladeData, blades: RigidBladeKinematics, stations: BladeStations, force,
                       couple):
        """dr/dq_i = dr_e/dq_i + s db/dq_i at the stations; couples about the blade axis work on the blade's
        rotations (not on its own flap and lag hinges, whose axes are normal to it)."""
        total_hinge = force.sum(axis=2)  # (B, Nb, 3)
        total_axis = jets.contract("bmkj,k->bmj", force, data.station_span)
        generalized = jets.contract("bimk,bmk->bi", blades.hinge_partial, total_hinge) + jets.contract(
            "bimk,bmk->bi", blades.axis_partial, total_axis)
        if couple is not None:
            moment = jets.contract("bmk,bmj->bmj", couple, blades.axis[0])
            generalized = generalized + jets.contract("bimk,bmk->bi", blades.blade_angular_partial, moment)
        return generalized

    def strain_forces(self, data: RigidBladeData, blades: RigidBladeKinematics):
        """0: the hinge springs are linear (in K)."""
        return 0.0

    def kinetic_energy(self, data: RigidBladeData, blades: RigidBladeKinematics):
        """T = sum_blades 1/2 (M_b |v_e|^2 + 2 S_b v_e . bdot + I_b |bdot|^2)."""
        v_e, b_dot = blades.hinge[1], blades.axis[1]
        return 0.5 * np.sum(data.blade_mass * np.sum(v_e * v_e, -1)
                            + 2.0 * data.blade_first_moment * np.sum(v_e * b_dot, -1)
                            + data.blade_second_moment * np.sum(b_dot * b_dot, -1), axis=-1)

    def strain_energy(self, data: RigidBladeData, blades: RigidBladeKinematics):
        """0: the hinge springs' energy is in q^T K q / 2."""
        return 0.0
