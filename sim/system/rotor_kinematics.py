"""The system's own kinematics and bodies, shared by every blade model: the rotor azimuth, the hub rotating frames on
the moving wing tip, the blade root frames turned by precone and the hub's flap (``sim.system.hubs``), the pitch-flap
coupling, and the inertial forces of the two rigid bodies the system owns (pylon and hub). Jets (value, rate,
acceleration, ``sim.system.jets``) throughout, NumPy or JAX arrays.

Azimuth of blade m: psi_m = Omega t + psi_s + 2 pi (m - 1) / N_b (``sim.system.dofs``), its rate Omega + psi_s' and
acceleration psi_s''. Hub rotating frame C_R(m) = C_wing-tip R_x(...) (``sim.system.frames.hub_rotating``); blade
root frame C_B(m) = C_R(m) R_y(-(beta_p + beta_G(m) + extra flap of the blade model)) (flap up about -y), beta_G(m)
the hub's root flap (``sim.system.hubs.RootFlap``).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from sim.system import jets
from sim.system.frames import hub_rotating
from sim.system.system_parts import LayoutIndices, WingTipMotion, rigid_body_rotation_forces


@dataclass(frozen=True, eq=False)
class RotorFrames:
    """Jets of the hub rotating frame of each blade ``rotating`` (3, B, N_b, 3, 3) (columns: the blade's hub axes in
    inertial components, the third along the shaft), the shaft axis ``shaft`` (B, 3) at the current state, and the
    jets of the blade azimuths psi_m ``azimuth`` (3, B, N_b)."""

    rotating: np.ndarray
    shaft: np.ndarray
    azimuth: np.ndarray

    @property
    def flap_axes(self) -> np.ndarray:
        """(B, N_b, 3): the flap hinge axis -y of each blade's hub rotating frame (flap up is a positive rotation)."""
        return -self.rotating[0][..., :, 1]

    @property
    def hub_rotation(self) -> np.ndarray:
        """Jets (3, B, 3, 3) of the rotating hub body (the frame of blade 1)."""
        return self.rotating[:, :, 0]


def rotor_frames(motion: WingTipMotion, q_jet, time, rotational_speed: float, blade_count: int,
                 index: LayoutIndices) -> RotorFrames:
    """Hub rotating frames on the wing tip of ``motion`` from the coordinate jets ``q_jet`` (3, B, n) at ``time`` (B,)
    [s] (module docstring)."""
    xp = jets.namespace(q_jet, time)
    blade_phase = 2.0 * np.pi * np.arange(blade_count) / blade_count
    psi = q_jet[..., index.rotor_azimuth]
    azimuth = xp.stack([rotational_speed * time + psi[0], rotational_speed + psi[1], psi[2]])[..., None] + np.stack(
        [blade_phase, np.zeros_like(blade_phase), np.zeros_like(blade_phase)]
    )[:, None, :]  # (3, B, Nb)
    rotating = hub_rotating(motion.wing_rotation[:, :, None], azimuth)  # (3, B, Nb, 3, 3)
    return RotorFrames(rotating, rotating[0, :, 0, :, 2], azimuth)


def with_precone(flap, precone: float):
    """Jets (3, B, N_b) of the root flap beta_p + beta_G(m) of each blade from the jets ``flap`` of beta_G(m) (the
    hub's, ``sim.system.hubs.RootFlap``)."""
    return jets.replaced(flap, 0, flap[0] + precone)


def pitch_flap(q_jet, pitch_flap_map: np.ndarray):
    """Jets (3, B, N_b) of a pitch-flap coupling linear in q, k_beta beta(m) = (k_beta G) @ q (paper eq 36): that of
    the blades' own flap hinges (the hub's is k_beta times its ``RootFlapMotion.angle``)."""
    return jets.contract("obi,mi->obm", q_jet, pitch_flap_map)


def flapped_frames(frames: RotorFrames, flap) -> np.ndarray:
    """Jets (3, B, N_b, 3, 3) of the blade frames C_R(m) R_y(-flap_m), ``flap`` the jets (3, B, N_b) of
    ``root_flap``."""
    return jets.matmul(frames.rotating, jets.rotation(1, -flap))


def pylon_and_hub_inertial_forces(motion: WingTipMotion, frames: RotorFrames, azimuth_index: int, pylon_mass: float,
                                  pylon_inertia: np.ndarray, hub_inertia: np.ndarray):
    """Generalised inertial forces (B, n) of the pylon and the rotating hub, the rigid bodies the system owns:
    pylon m_p (dr_c/dq_i) . rddot_c (its mass centre on the wing tip) plus its rotation with the wing tip, and the hub's
    rotation with the wing tip and the rotor azimuth (``rigid_body_rotation_forces``); ``pylon_inertia`` (3, 3) in
    wing-tip axes, ``hub_inertia`` (3, 3) in hub axes [kg m^2]."""
    pylon = pylon_mass * jets.contract("bik,bk->bi", motion.partials(motion.pylon_centre[0]), motion.pylon_centre[2])
    pylon = pylon + rigid_body_rotation_forces(motion.wing_rotation, motion.tip_axes, pylon_inertia)
    hub_partial = jets.replaced(motion.tip_axes, (slice(None), azimuth_index), frames.shaft)
    return pylon + rigid_body_rotation_forces(frames.hub_rotation, hub_partial, hub_inertia)


def resultant_generalized_forces(motion: WingTipMotion, frames: RotorFrames, index: LayoutIndices, flap_partial,
                                 force, hub_moment):
    """Generalised forces (B, n) of per-blade load resultants acting on bodies carried by the blade roots: ``force``
    (B, N_b, 3) and its moment about the rotor centre ``hub_moment`` (B, N_b, 3), inertial components. The wing tip
    takes the total force and its moment about the tip (tip translations and rotation axes), the rotor azimuth the
    shaft component of the total hub moment, and every coordinate q_i the root flap moments
    sum_m (dbeta_G(m)/dq_i) (-y_R(m)) . H_m (``flap_partial`` (B, N_b, n), ``sim.system.hubs.RootFlapMotion``). The
    blade model adds its own coordinates' forces."""
    xp = jets.namespace(force, hub_moment)
    total = force.sum(axis=1)
    tip_moment = jets.cross(motion.hub[0] - motion.tip[0], total) + hub_moment.sum(axis=1)
    generalized = jets.contract("bik,bk->bi", motion.tip_axes, tip_moment)
    batch, n = generalized.shape
    translation = np.zeros((3, n))
    translation[0:3, 0:3] = np.eye(3)
    generalized = generalized + total @ translation
    azimuth = np.zeros(n)
    azimuth[index.rotor_azimuth] = 1.0
    generalized = generalized + xp.sum(frames.shaft * hub_moment.sum(axis=1), axis=-1)[:, None] * azimuth
    root_moment = xp.sum(frames.flap_axes * hub_moment, axis=-1)  # (B, Nb)
    return generalized + jets.contract("bm,bmi->bi", root_moment, flap_partial)


@dataclass(frozen=True, eq=False)
class StationAirMotion:
    """The motion of blade stations relative to the air in blade-frame components (B, N_b, S, 3): the air velocity
    relative to the station ``relative_velocity`` = C^T (air - rdot), the station's inertial acceleration
    ``acceleration`` = C^T rddot and its acceleration relative to the air ``acceleration_relative_to_air`` =
    -d/dt (C^T (air - rdot)) = C^T rddot - Cdot^T (air - rdot) (zero in steady rotation of a coned or bent blade)."""

    relative_velocity: np.ndarray
    acceleration: np.ndarray
    acceleration_relative_to_air: np.ndarray


def station_air_motion(blade_frame, velocity, acceleration, frames: RotorFrames, flight_speed: float,
                       induced_velocity: float) -> StationAirMotion:
    """``StationAirMotion`` of stations with inertial ``velocity`` and ``acceleration`` (B, N_b, S, 3) on blades of
    frame jets ``blade_frame`` (3, B, N_b, 3, 3); the air moves at V along +x (flight) and the induced velocity v_i
    along -z_H (the shaft), paper eqs 31-35."""
    air = flight_speed * np.array([1.0, 0.0, 0.0]) - induced_velocity * frames.shaft[:, None, None, :]
    relative = air - velocity  # air velocity relative to the station, inertial components
    relative_blade = jets.contract("bmji,bmkj->bmki", blade_frame[0], relative)
    acceleration_blade = jets.contract("bmji,bmkj->bmki", blade_frame[0], acceleration)
    return StationAirMotion(relative_blade, acceleration_blade,
                            acceleration_blade - jets.contract("bmji,bmkj->bmki", blade_frame[1], relative))
