"""Elastic blades in modes as a component of the system residual (``sim.system.system_residual.BladeComponent``):
the blades of the paper's elastic-blade analysis (II.C), whose physics ``sim.system.elastic_blade_model`` documents
(it builds the data and holds the model's contract); this module evaluates their kinematics and loads, for NumPy and
for XLA (``sim.system.compiled_residual``).

``ElasticBlades`` is what the code branches on (the modal coordinates, the coordinate count, whether the sections
have mass-centre or tension-centre offsets); ``ElasticBladeData`` holds every number it reads (another operating
point, trim deflection or parameter set is new data for the same program). Jets (value, rate, acceleration)
throughout (``sim.system.jets``), no in-place writes: a modal force is added to the system coordinates by the
constant selection of ``_to_system``.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import ClassVar, NamedTuple

import numpy as np

from sim.structure.blade_strain_energy import bending_torsion_coupling, tension_centre_energy
from sim.system import jets
from sim.system.rotor_kinematics import RotorFrames, flapped_frames
from sim.system.system_parts import WingTipMotion
from sim.system.system_residual import BladeStations, SystemKinematics


class ElasticBladeData(NamedTuple):
    """Every number the elastic blades read, SI (a pytree). Blade modes Phi (K of them) sampled at the
    aerodynamic stations (S), the coupling points of the bending-torsion energy (C) and the mass points (P); inertia
    integrals of ``sim.structure.blade_modal_basis``."""

    blade_mass: float
    blade_first_moment: float
    blade_second_moment: float
    first_moment: np.ndarray  # (3, K) sum m Phi_k
    radial_moment: np.ndarray  # (3, K) sum m x Phi_k
    product_moment: np.ndarray  # (K*K, 9)
    product_trace: np.ndarray  # (K, K)
    foreshortening_mean: np.ndarray  # (K, K)
    foreshortening_radial: np.ndarray  # (K, K)
    foreshortening_third: np.ndarray  # (K*K, 3 K)
    foreshortening_fourth: np.ndarray  # (K*K, K*K)
    station_lag: np.ndarray  # (S, K)
    station_flap: np.ndarray
    station_lag_slope: np.ndarray
    station_flap_slope: np.ndarray
    station_torsion: np.ndarray
    station_foreshortening: np.ndarray  # (S, K, K)
    station_radius: np.ndarray  # (S,)
    station_weight: np.ndarray  # (S,) [m]
    station_twist: np.ndarray  # (S,) [rad]
    station_centre_forward: np.ndarray  # (S,) aerodynamic centre ahead of the elastic axis [m]
    coupling_lag_curvature: np.ndarray  # (C, K)
    coupling_flap_curvature: np.ndarray
    coupling_torsion: np.ndarray
    coupling_pitch: np.ndarray  # (C,) structural pitch at this collective
    coupling_weight: np.ndarray  # (C,)
    coupling_flap_stiffness: np.ndarray  # (C,)
    coupling_lag_stiffness: np.ndarray  # (C,)
    point_radius: np.ndarray  # (P,)
    point_mass: np.ndarray  # (P,) m dx
    point_mass_centre_offset: np.ndarray  # (P,)
    point_outboard: np.ndarray  # (P,)
    point_pitch: np.ndarray  # (P,) structural pitch at this collective
    point_tension_moment: np.ndarray  # (P,)
    point_lag: np.ndarray  # (P, K)
    point_flap: np.ndarray
    point_lag_slope: np.ndarray
    point_flap_slope: np.ndarray
    point_torsion: np.ndarray
    point_lag_curvature: np.ndarray
    point_flap_curvature: np.ndarray
    point_foreshortening: np.ndarray  # (P, K, K)


class ElasticKinematics(NamedTuple):
    """The system's kinematics, the blade frames (3, B, Nb, 3, 3) (the hub rotating frames flapped by precone +
    beta_G) and the modal coordinates' jets (3, B, Nb, K)."""

    system: SystemKinematics
    frame: np.ndarray
    eta: np.ndarray

    @property
    def motion(self) -> WingTipMotion:
        return self.system.motion

    @property
    def frames(self) -> RotorFrames:
        return self.system.frames

    @property
    def pitch_flap(self) -> np.ndarray:
        """Jets (3, B, Nb) of k_beta beta_G."""
        return self.system.pitch_flap


def _to_system(component: "ElasticBlades", modal):
    """(B, n): modal forces (B, Nb, K) on the blades' modal coordinates of the system."""
    nb, k = len(component.mode_indices), len(component.mode_indices[0])
    selection = np.zeros((nb * k, component.dimension))
    selection[np.arange(nb * k), np.array(component.mode_indices).ravel()] = 1.0
    return modal.reshape(modal.shape[0], nb * k) @ selection


def nonlinear_strain_energy(component: "ElasticBlades", data: ElasticBladeData, eta):
    """The blade strain energy beyond the linear part, in the modal coordinates eta (B, Nb, K): the bending-torsion
    coupling DeltaU (``bending_torsion_coupling``) plus the tension-centre energy U_A (``tension_centre_energy``), both
    exact in phi; energy (B,) and forces (B, Nb, K)."""
    energy, forces = bending_torsion_coupling(eta, data.coupling_lag_curvature, data.coupling_flap_curvature,
                                              data.coupling_torsion, data.coupling_pitch, data)
    if component.has_tension_centre_offset:
        tension, tension_forces = tension_centre_energy(eta, data.point_lag_curvature, data.point_flap_curvature,
                                                        data.point_torsion, data.point_pitch, data.point_tension_moment)
        energy, forces = energy + tension, forces + tension_forces
    return energy.sum(axis=-1), forces


def positions(kin: ElasticKinematics, radius, lag, flap, foreshortening=None):
    """Jets (3, B, Nb, P, 3) of points at ``radius`` (P,) with modal lag and flap shapes (P, K) and, if given, the
    foreshortening matrices G (P, K, K) of the points (u = -eta^T G eta / 2)."""
    eta = kin.eta
    xp = jets.namespace(eta)
    zero = xp.zeros(eta.shape[1:3] + (radius.size,))
    axial = xp.stack([radius + zero, zero, zero])  # x along the undeformed axis (value, rate, acceleration)
    if foreshortening is not None:
        g0 = jets.einsum("pkl,bml->bmpk", foreshortening, eta[0])
        g1 = jets.einsum("pkl,bml->bmpk", foreshortening, eta[1])
        axial = xp.stack([axial[0] - 0.5 * jets.einsum("bmpk,bmk->bmp", g0, eta[0]),
                          -jets.einsum("bmpk,bmk->bmp", g0, eta[1]),
                          -jets.einsum("bmpk,bmk->bmp", g1, eta[1]) - jets.einsum("bmpk,bmk->bmp", g0, eta[2])])
    local = xp.stack([axial, eta @ lag.T, eta @ flap.T], axis=-1)
    return kin.motion.hub[:, :, None, None, :] + jets.matvec(kin.frame[:, :, :, None], local)


def generalized_point_forces(component, kin, points, forces, lag, flap, foreshortening=None):
    """sum over points of (dr/dq_i) . f for forces (B, Nb, P, 3) at points (B, Nb, P, 3) (inertial comps) of the
    elastic axis with modal lag and flap shapes (P, K) and, if given, their foreshortening matrices G (P, K, K):
    dr/deta_k then also holds -c (G eta)_k, c = C e_1."""
    hub_moment = jets.cross(points - kin.motion.hub[0][:, None, None, :], forces).sum(axis=2)  # (B, Nb, 3)
    generalized = kin.system.resultant_forces(forces.sum(axis=2), hub_moment)
    blade = jets.einsum("bmji,bmpj->bmpi", kin.frame[0], forces)  # blade-frame components
    modal = blade[..., 1] @ lag + blade[..., 2] @ flap  # (B, Nb, K)
    if foreshortening is not None:
        shortening = jets.einsum("pkl,bml->bmpk", foreshortening, kin.eta[0])
        modal = modal - jets.einsum("bmp,bmpk->bmk", blade[..., 0], shortening)
    return generalized + _to_system(component, modal)


def _assemble_blade_loads(component, kin, force, hub_moment, modal):
    """Generalised forces (B, n) of per-blade resultants: force (B, Nb, 3) and moment about the hub (B, Nb, 3)
    in inertial components, and the modal forces (B, Nb, K)."""
    return kin.system.resultant_forces(force, hub_moment) + _to_system(component, modal)


def _blade_inertial_forces(component, data, kin):
    """Generalised inertial forces of the blade mass points, sum_p m_p (dr_p/dq_i) . rddot_p, from the modal
    inertia integrals (no loop over the mass points; the same quadrature as the model's ``mechanical_energy``).

    With r = r_h + C rho, rho = x e_1 + Phi eta (blade frame C, modal shapes Phi (3, K)):
        F = sum m rddot = m_b rddot_h + (C S)''                      S = S_1 e_1 + A eta,  A = sum m Phi
        H = sum m (C rho) x rddot = (C S) x rddot_h + axial(C P_rr Cddot^T + 2 C P_rv Cdot^T + C P_ra C^T)
        Q_k = sum m Phi_k^T C^T rddot = A_k . C^T rddot_h + B_k . W1 e_1 + sum_l N_kl : (W1 eta_l + W2 etadot_l)
              + sum_l tr(N_kl) etaddot_l,          W1 = C^T Cddot, W2 = 2 C^T Cdot
    with P_rr = S_2 e_1 e_1^T + e_1 (B eta)^T + (B eta) e_1^T + sum eta_k eta_l N_kl, P_rv and P_ra the same with
    the second factor rhodot = Phi etadot, rhoddot = Phi etaddot; B = sum m x Phi, N_kl = sum m Phi_k Phi_l^T
    (Shabana, Dynamics of Multibody Systems, ch. 5: the inertia shape integrals). H is about the hub.
    """
    xp = jets.namespace(kin.eta)
    eta = kin.eta  # (3, B, Nb, K)
    frame = kin.frame  # (3, B, Nb, 3, 3)
    hub_acceleration = kin.motion.hub[2][:, None, :]  # (B, 1, 3)
    k = eta.shape[-1]
    batch, nb = eta.shape[1:3]
    unit = np.array([1.0, 0.0, 0.0])
    first = eta @ data.first_moment.T  # jet of S (3, B, Nb, 3)
    first = first + xp.stack([data.blade_first_moment * unit, xp.zeros(3), xp.zeros(3)])[:, None, None, :]
    rotated_first = jets.matvec(frame, first)
    force = data.blade_mass * hub_acceleration + rotated_first[2]  # (B, Nb, 3)
    radial = eta @ data.radial_moment.T  # jets of B eta (3, B, Nb, 3)
    second = [((eta[0][..., :, None] * eta[j][..., None, :]).reshape(batch, nb, k * k)
               @ data.product_moment).reshape(batch, nb, 3, 3) for j in range(3)]
    e11 = np.outer(unit, unit)
    second[0] = second[0] + data.blade_second_moment * e11 + radial[0][..., :, None] * unit
    second = [second[j] + unit[:, None] * radial[j][..., None, :] for j in range(3)]  # e_1 (B eta^(j))^T
    c0, c1, c2 = frame[0], frame[1], frame[2]
    c0t, c1t, c2t = (xp.swapaxes(c, -1, -2) for c in (c0, c1, c2))
    g = c0 @ second[0] @ c2t + 2.0 * (c0 @ second[1] @ c1t) + c0 @ second[2] @ c0t
    moment = jets.cross(rotated_first[0], xp.broadcast_to(hub_acceleration, rotated_first[0].shape))
    moment = moment + xp.stack([g[..., 1, 2] - g[..., 2, 1], g[..., 2, 0] - g[..., 0, 2], g[..., 0, 1] - g[..., 1, 0]],
                               axis=-1)  # (B, Nb, 3) about the hub
    w1 = c0t @ c2
    w2 = 2.0 * (c0t @ c1)
    hub_in_blade = jets.einsum("bmji,bmj->bmi", c0, xp.broadcast_to(hub_acceleration, force.shape))
    coupling1 = (w1.reshape(batch, nb, 9) @ data.product_moment.T).reshape(batch, nb, k, k)
    coupling2 = (w2.reshape(batch, nb, 9) @ data.product_moment.T).reshape(batch, nb, k, k)
    modal = (hub_in_blade @ data.first_moment + w1[..., :, 0] @ data.radial_moment
             + jets.einsum("bmkl,bml->bmk", coupling1, eta[0]) + jets.einsum("bmkl,bml->bmk", coupling2, eta[1])
             + eta[2] @ data.product_trace.T)
    extra_force, extra_moment, extra_modal = foreshortening_inertial_loads(data, kin, w1, w2)
    loads = _assemble_blade_loads(component, kin, force + extra_force, moment + extra_moment, modal + extra_modal)
    if component.has_mass_centre_offset:
        loads = loads + _mass_centre_offset_loads(component, data, kin)
    return loads


def deformed_section_axes(cos, sin, lag_slope, flap_slope):
    """Chord (eta) and normal (zeta) axes of the deformed section in blade-frame components (..., 3): the second and
    third rows of the paper's T_dc (eq 8, second order in the slopes v', w'), with C, S = ``cos``, ``sin`` of the
    total pitch th,
        eta  = (-v' C - w' S,  C (1 - v'^2/2) - v' w' S,  S (1 - w'^2/2)),
        zeta = ( v' S - w' C, -S (1 - v'^2/2) - v' w' C,  C (1 - w'^2/2)) = d eta / d th."""
    xp = jets.namespace(cos, sin, lag_slope, flap_slope)
    v1, w1 = lag_slope, flap_slope
    chord = xp.stack([-v1 * cos - w1 * sin, cos * (1.0 - 0.5 * v1 * v1) - v1 * w1 * sin,
                      sin * (1.0 - 0.5 * w1 * w1)], axis=-1)
    normal = xp.stack([v1 * sin - w1 * cos, -sin * (1.0 - 0.5 * v1 * v1) - v1 * w1 * cos,
                       cos * (1.0 - 0.5 * w1 * w1)], axis=-1)
    return chord, normal


def mass_centre_offsets(data: ElasticBladeData, kin: ElasticKinematics):
    """Jets (3, B, Nb, P, 3) of the offset d of the section mass centres from the elastic axis at the mass points,
    blade-frame components: e_g times the chord (eta) row of the deformed-section transformation T_dc (paper
    eq 8, second order in the slopes, exact in the pitch):
        d = e_g (-(C v' + S w'), C (1 - v'^2/2) - S v' w', S (1 - w'^2/2)),   C, S = cos th, sin th,
        th = theta_1 + k_beta beta_G + phi
    (collective and pitch-flap coupling outboard of the pitch bearing; ``deformed_section_axes``), and the values of
    the partial derivatives dd/dth = e_g zeta, dd/dv', dd/dw' (B, Nb, P, 3)."""
    xp = jets.namespace(kin.eta)
    eta = kin.eta
    offset = data.point_mass_centre_offset
    pitch = eta @ data.point_torsion.T + data.point_outboard * kin.pitch_flap[..., None]
    pitch = pitch + xp.stack([data.point_pitch, xp.zeros_like(data.point_pitch), xp.zeros_like(data.point_pitch)]
                             )[:, None, None, :]
    sin, cos = jets.sine_cosine(pitch)
    lag_slope, flap_slope = eta @ data.point_lag_slope.T, eta @ data.point_flap_slope.T
    d = xp.stack([
        -offset * (jets.multiply(cos, lag_slope) + jets.multiply(sin, flap_slope)),
        offset * (cos - jets.multiply(cos, 0.5 * jets.multiply(lag_slope, lag_slope))
                  - jets.multiply(sin, jets.multiply(lag_slope, flap_slope))),
        offset * (sin - jets.multiply(sin, 0.5 * jets.multiply(flap_slope, flap_slope))),
    ], axis=-1)
    c, s, v1, w1 = cos[0], sin[0], lag_slope[0], flap_slope[0]
    along_pitch = offset[..., None] * deformed_section_axes(c, s, v1, w1)[1]
    along_lag_slope = offset[..., None] * xp.stack([-c, -c * v1 - s * w1, xp.zeros_like(c)], axis=-1)
    along_flap_slope = offset[..., None] * xp.stack([-s, -s * v1, -s * w1], axis=-1)
    return d, along_pitch, along_lag_slope, along_flap_slope


def _mass_centre_offset_loads(component, data, kin):
    """Generalised inertial forces added by the mass-centre offsets: with the section mass at
    r_g = r_e + C d (r_e the elastic-axis point with its foreshortening, d of ``mass_centre_offsets``),
        Q_i = sum m (dr_g/dq_i) . rddot_g = [sum m (dr_e/dq_i) . rddot_e]  (the modal inertia integrals)
              + sum m (dr_e/dq_i) . (C d)''  +  sum m (d(C d)/dq_i) . rddot_g,
    where d(C d)/dq_i = omega_i x C d for the rigid coordinates of the blade frame (a couple sum m C d x rddot_g)
    and C dd/dq_i through th (torsion modes, the hub's flap via k_beta) and the slopes (bending modes), summed over the
    mass points (Shabana, Dynamics of Multibody Systems, ch. 5: the same virtual work as the invariants)."""
    xp = jets.namespace(kin.eta)
    elastic_axis = positions(kin, data.point_radius, data.point_lag, data.point_flap, data.point_foreshortening)
    d, along_pitch, along_lag_slope, along_flap_slope = mass_centre_offsets(data, kin)
    offset = jets.matvec(kin.frame[:, :, :, None], d)
    mass = data.point_mass[:, None]
    relative = mass * offset[2]  # m (C d)'' at the elastic-axis points
    generalized = generalized_point_forces(component, kin, elastic_axis[0], relative, data.point_lag, data.point_flap,
                                           data.point_foreshortening)
    acceleration = mass * (elastic_axis[2] + offset[2])  # m rddot_g
    couple = jets.cross(offset[0], acceleration).sum(axis=2)
    in_blade = jets.einsum("bmji,bmpj->bmpi", kin.frame[0], acceleration)  # m C^T rddot_g
    pitch_force = xp.sum(along_pitch * in_blade, axis=-1)
    modal = (pitch_force @ data.point_torsion
             + xp.sum(along_lag_slope * in_blade, axis=-1) @ data.point_lag_slope
             + xp.sum(along_flap_slope * in_blade, axis=-1) @ data.point_flap_slope)
    generalized = generalized + _assemble_blade_loads(component, kin, xp.zeros_like(couple), couple, modal)
    # the hub's flap pitches the blade by k_beta beta_G
    pitch_partial = kin.system.pitch_flap_coupling * kin.system.flap_partial  # d(k_beta beta_G(m))/dq (B, Nb, n)
    return generalized + jets.contract("bm,bmi->bi", pitch_force @ data.point_outboard, pitch_partial)


def foreshortening_inertial_loads(data, kin, w1, w2):
    """Inertial loads of the axial foreshortening u_p = -eta^T G_p eta / 2 of the mass points (``BladeModalBasis``):
    the position is r_p = r_h + C (x_p + u_p, v_p, w_p), so with c = C e_1 the acceleration gains
    Delta a_p = cddot u_p + 2 cdot udot_p + c uddot_p and the partial velocity of eta_k gains -c (G_p eta)_k.
    Returns the added resultant force, moment about the hub (B, Nb, 3) and modal forces (B, Nb, K), exactly:
        Delta F = cddot U0 + 2 cdot U1 + c U2,  U_j = sum m u^(j)
        Delta H = sum m (C rho_p) x Delta a_p + sum m c u_p x (rddot_p - Delta a_p) + sum m c u_p x Delta a_p
        Delta Q_k = sum m Phi_k . C^T Delta a_p - sum m (G_p eta)_k c . rddot_p
    The sums over the mass points are contractions of the inertia integrals of G
    (``sim.structure.blade_modal_basis.ForeshorteningIntegrals``). The centrifugal stiffening (tension times slopes,
    eq 13's (v'^2 + w'^2)/2) and the nonlinear Coriolis flap-lag coupling come out of these terms; no tension
    stiffness is added by hand."""
    xp = jets.namespace(kin.eta)
    eta, frame = kin.eta, kin.frame
    e0, e1, e2 = eta[0], eta[1], eta[2]
    batch, nb, k = e0.shape

    def pair(a, b):
        return (a[..., :, None] * b[..., None, :]).reshape(batch, nb, k * k)

    def quadratic(matrix, a, b):
        return xp.sum((a @ matrix) * b, axis=-1)[..., None]

    def quadratic_batch(matrices, a, b):  # a^T M b for (B, Nb, K, K) matrices
        return xp.sum(jets.einsum("bmk,bmkl->bml", a, matrices) * b, axis=-1)[..., None]

    def third(a, b):  # sum_p m (a^T G_p b) Phi_p (B, Nb, 3, K)
        return (pair(a, b) @ data.foreshortening_third).reshape(batch, nb, 3, k)

    def fourth(a, b):  # sum_p m (a^T G_p b) G_p (B, Nb, K, K)
        return (pair(a, b) @ data.foreshortening_fourth).reshape(batch, nb, k, k)

    mean, radial = data.foreshortening_mean, data.foreshortening_radial
    sum_u = (-0.5 * quadratic(mean, e0, e0), -quadratic(mean, e0, e1),
             -quadratic(mean, e1, e1) - quadratic(mean, e0, e2))
    sum_xu = (-0.5 * quadratic(radial, e0, e0), -quadratic(radial, e0, e1),
              -quadratic(radial, e1, e1) - quadratic(radial, e0, e2))
    third_00, third_01 = third(e0, e0), third(e0, e1)
    third_u = (-0.5 * third_00, -third_01, -third(e1, e1) - third(e0, e2))  # sum m u^(j) Phi_p
    sum_u_elastic = [jets.einsum("bmik,bmk->bmi", t, e0) for t in third_u]  # sum m u^(j) (0, v, w)
    c0, c1, c2 = frame[0][..., :, 0], frame[1][..., :, 0], frame[2][..., :, 0]
    hub_acceleration = xp.broadcast_to(kin.motion.hub[2][:, None, :], c0.shape)
    force = c2 * sum_u[0] + 2.0 * c1 * sum_u[1] + c0 * sum_u[2]

    def rotate(matrix, vector):
        return jets.einsum("bmij,bmj->bmi", matrix, vector)

    moment = jets.cross(c0, c2 * sum_xu[0] + 2.0 * c1 * sum_xu[1] + c0 * sum_xu[2])
    moment = moment + jets.cross(rotate(frame[0], sum_u_elastic[0]), c2) \
        + 2.0 * jets.cross(rotate(frame[0], sum_u_elastic[1]), c1) + jets.cross(rotate(frame[0], sum_u_elastic[2]), c0)
    first_lin = sum_u_elastic[0] + sum_xu[0] * np.array([1.0, 0.0, 0.0])  # sum m u_p rho_lin,p
    u_rate = jets.einsum("bmik,bmk->bmi", third_u[0], e1)  # sum m u_p rhodot_lin,p
    u_acc = jets.einsum("bmik,bmk->bmi", third_u[0], e2)
    moment = moment + jets.cross(c0, sum_u[0] * hub_acceleration + rotate(frame[2], first_lin)
                                 + 2.0 * rotate(frame[1], u_rate) + rotate(frame[0], u_acc))
    fourth_00 = fourth(e0, e0)
    sum_uu = 0.25 * quadratic_batch(fourth_00, e0, e0)  # sum m u_p^2
    sum_uu1 = 0.5 * quadratic_batch(fourth_00, e0, e1)  # sum m u_p udot_p
    moment = moment + jets.cross(c0, c2) * sum_uu + 2.0 * jets.cross(c0, c1) * sum_uu1
    # modal forces: sum m Phi_k . C^T Delta a_p
    modal = (jets.einsum("bmik,bmi->bmk", third_u[0], w1[..., :, 0])
             + jets.einsum("bmik,bmi->bmk", third_u[1], w2[..., :, 0]))
    # - sum m (G_p eta)_k c . rddot_p, c . rddot_p = c . a_h + W1[0, :] . rho_lin,p + W2[0, :] . rhodot_lin,p
    #                                                - |cdot|^2 u_p + uddot_p
    g_phi = jets.einsum("klij,bml->bmkij", data.foreshortening_third.reshape(k, k, 3, k), e0)  # sum m (G eta)_k Phi
    along = (xp.sum(c0 * hub_acceleration, axis=-1)[..., None] * (e0 @ mean.T)
             + w1[..., 0, 0][..., None] * (e0 @ radial.T)
             + jets.einsum("bmkij,bmij->bmk", g_phi, w1[..., 0, :][..., :, None] * e0[..., None, :])
             + jets.einsum("bmkij,bmij->bmk", g_phi, w2[..., 0, :][..., :, None] * e1[..., None, :]))
    along = along + xp.sum(c1 * c1, axis=-1)[..., None] * 0.5 * jets.einsum("bmkl,bml->bmk", fourth_00, e0)
    along = along - jets.einsum("bmkl,bml->bmk", fourth(e1, e1) + fourth(e0, e2), e0)
    return force, moment, modal - along


def _stations(data: ElasticBladeData, kin: ElasticKinematics) -> BladeStations:
    """The aerodynamic stations on the foreshortened elastic axis; section pitch theta_0.75 + twist(r) - twist(0.75 R)
    + k_beta beta_G + phi, its chord and normal axes those of the deformed section (``deformed_section_axes``); the
    pitch rate that of the blade frame about its axis plus k_beta beta_G' + phi'. The apparent mass then takes the
    acceleration relative to the air in the blade frame (``sim.system.rotor_kinematics.station_air_motion``), in
    which steady rotation (coned or bent blade) is steady, so that it carries no steady load (thin-aerofoil theory in
    the blade's own frame); the inertial acceleration C^T rddot alone would leave a spurious centripetal part."""
    xp = jets.namespace(kin.eta)
    points = positions(kin, data.station_radius, data.station_lag, data.station_flap, data.station_foreshortening)
    frame = kin.frame
    eta = kin.eta
    lag_slope = eta[0] @ data.station_lag_slope.T  # (B, Nb, S)
    flap_slope = eta[0] @ data.station_flap_slope.T
    omega_blade, _ = jets.angular_velocity(frame)
    omega_x = xp.sum(frame[0][..., :, 0] * omega_blade, axis=-1)
    torsion = eta[0] @ data.station_torsion.T
    torsion_rate = eta[1] @ data.station_torsion.T
    pitch = kin.system.collective + data.station_twist + kin.pitch_flap[0][..., None] + torsion
    cos_p, sin_p = xp.cos(pitch), xp.sin(pitch)
    chord_axis, normal_axis = deformed_section_axes(cos_p, sin_p, lag_slope, flap_slope)
    return BladeStations(
        frame=frame,
        position=points[0],
        velocity=points[1],
        acceleration=points[2],
        chord_axis=chord_axis,
        normal_axis=normal_axis,
        pitch_rate=omega_x[..., None] + kin.pitch_flap[1][..., None] + torsion_rate,
        pitch_rate_relative_to_blade=kin.pitch_flap[1][..., None] + torsion_rate,
        pitch_acceleration_relative_to_blade=kin.pitch_flap[2][..., None] + eta[2] @ data.station_torsion.T,
        aerodynamic_centre_forward_of_axis=xp.broadcast_to(data.station_centre_forward, pitch.shape),
        weight=data.station_weight,
    )


def _station_forces(component, data: ElasticBladeData, kin: ElasticKinematics, stations: BladeStations, force,
                    couple):
    """The virtual work of station forces (partial velocities of the foreshortened elastic axis) and of couples
    about the deformed section axis e_x' = (1, v', w') (first order in the slopes), which work on the rotations of
    the blade frame and on the rotation of the T_dc section frame of the blade modes about e_x',
    d theta_x' = d phi + w' d v' (eq 8's lag-then-flap sequence): M (phi_k + w' v'_k)."""
    xp = jets.namespace(kin.eta)
    generalized = generalized_point_forces(component, kin, stations.position, force, data.station_lag,
                                           data.station_flap, data.station_foreshortening)
    if couple is None:
        return generalized
    eta = kin.eta
    v1, w1 = eta[0] @ data.station_lag_slope.T, eta[0] @ data.station_flap_slope.T
    axis_b = xp.stack([xp.ones_like(v1), v1, w1], axis=-1)
    moment = jets.einsum("bmij,bmsj->bmi", kin.frame[0], couple[..., None] * axis_b)
    modal_moment = couple @ data.station_torsion + (couple * w1) @ data.station_lag_slope
    return generalized + _assemble_blade_loads(component, kin, xp.zeros_like(moment), moment, modal_moment)


@dataclass(frozen=True)
class ElasticBlades:
    """The elastic-blade component (module docstring): the modal coordinates of each blade (N_b tuples of K
    indices), the coordinate count, and whether the sections have mass-centre or tension-centre offsets (their terms
    are skipped where zero)."""

    label: ClassVar[str] = "elastic blades"

    mode_indices: tuple[tuple[int, ...], ...]
    dimension: int
    has_mass_centre_offset: bool
    has_tension_centre_offset: bool

    def kinematics(self, data: ElasticBladeData, system: SystemKinematics) -> ElasticKinematics:
        """The blade root frames (the hub rotating frames turned by precone + beta_G, the hub's root flap,
        ``sim.system.hubs``) and the modal coordinates' jets."""
        frame = flapped_frames(system.frames, system.root_flap)  # (3, B, Nb, 3, 3)
        return ElasticKinematics(system, frame, system.q_jet[..., np.array(self.mode_indices)])

    def inertial_forces(self, data: ElasticBladeData, blades: ElasticKinematics):
        return _blade_inertial_forces(self, data, blades)

    def stations(self, data: ElasticBladeData, blades: ElasticKinematics) -> BladeStations:
        return _stations(data, blades)

    def station_forces(self, data: ElasticBladeData, blades: ElasticKinematics, stations: BladeStations, force,
                       couple):
        return _station_forces(self, data, blades, stations, force, couple)

    def strain_forces(self, data: ElasticBladeData, blades: ElasticKinematics):
        """The bending-torsion coupling and tension-centre forces (``nonlinear_strain_energy``)."""
        return _to_system(self, nonlinear_strain_energy(self, data, blades.eta[0])[1])

    def kinetic_energy(self, data: ElasticBladeData, blades: ElasticKinematics):
        """1/2 sum m |rdot|^2 over the mass points on the foreshortened elastic axis (at the section mass centres
        where they are offset). NumPy."""
        points = positions(blades, data.point_radius, data.point_lag, data.point_flap, data.point_foreshortening)
        if self.has_mass_centre_offset:
            points = points + jets.matvec(blades.frame[:, :, :, None], mass_centre_offsets(data, blades)[0])
        return 0.5 * np.einsum("p,bmpk,bmpk->b", data.point_mass, points[1], points[1])

    def strain_energy(self, data: ElasticBladeData, blades: ElasticKinematics):
        """DeltaU + U_A (``nonlinear_strain_energy``)."""
        return nonlinear_strain_energy(self, data, blades.eta[0])[0]
