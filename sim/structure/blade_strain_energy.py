"""Strain energies of moderate blade deflections beyond the linear FE (Hodges & Dowell 1974, eqs 13-15 of the paper):
the bending-torsion coupling of the principal axes turned by the elastic torsion, the tension-centre offset's energy,
and their tangent stiffness about a deflected shape (the modes about the trim deflection, paper III.B).
"""

from __future__ import annotations

import numpy as np

from sim.structure.blade_fe_sampling import BladeQuadrature, sample_fields
from sim.structure.rotating_beam import RotatingBeamModel
from sim.system.jets import namespace


def bending_torsion_coupling(coordinates: np.ndarray, lag_curvature: np.ndarray, flap_curvature: np.ndarray,
                             torsion: np.ndarray, pitch: np.ndarray, quadrature: BladeQuadrature
                             ) -> tuple[np.ndarray, np.ndarray]:
    """Moderate-deflection bending-torsion coupling (Hodges & Dowell 1974, eqs 13-15): the elastic torsion phi turns
    the principal axes of bending with the pitch, psi = theta_1 + phi. With
        U_b(psi) = 1/2 int [EI_vv(psi) v''^2 + 2 EI_vw(psi) v'' w'' + EI_ww(psi) w''^2] dx
    (``sim.structure.beam_element``), the linear FE holds U_b(theta_1); the difference DeltaU = U_b(theta_1 + phi) -
    U_b(theta_1), cubic and higher in the deflections, is returned with its generalised forces
        dDeltaU/dq_k = int [M_v v_k'' + M_w w_k'' + (EI_lag - EI_flap) (sin 2psi (w''^2 - v''^2) / 2
                            + cos 2psi v'' w'') phi_k] dx,
    M_v, M_w the bending-moment increments of the changed stiffnesses (the classical (EI_lag - EI_flap) terms of the
    torsion equation). ``coordinates`` (..., D) with the shapes (C, D) of v'', w'', phi at the coupling points of
    ``quadrature`` (D = modal coordinates or FE DOFs) and the structural pitch there (C,). Returns DeltaU (...) and
    the forces (..., D). NumPy or JAX arrays; ``quadrature`` needs the coupling points' weight and stiffnesses only."""
    xp = namespace(coordinates, pitch)
    lag = coordinates @ lag_curvature.T  # v'' (..., C)
    flap = coordinates @ flap_curvature.T
    phi = coordinates @ torsion.T
    flap_stiffness, lag_stiffness = quadrature.coupling_flap_stiffness, quadrature.coupling_lag_stiffness
    difference = lag_stiffness - flap_stiffness

    def stiffnesses(angle):
        cos, sin = xp.cos(angle), xp.sin(angle)
        return (lag_stiffness * cos**2 + flap_stiffness * sin**2, flap_stiffness * cos**2 + lag_stiffness * sin**2,
                difference * sin * cos)

    deformed = pitch + phi
    vv, ww, vw = stiffnesses(deformed)
    vv0, ww0, vw0 = stiffnesses(pitch)
    d_vv, d_ww, d_vw = vv - vv0, ww - ww0, vw - vw0
    weight = quadrature.coupling_weight
    energy = 0.5 * xp.sum((d_vv * lag**2 + 2.0 * d_vw * lag * flap + d_ww * flap**2) * weight, axis=-1)
    moment_lag = (d_vv * lag + d_vw * flap) * weight
    moment_flap = (d_vw * lag + d_ww * flap) * weight
    torsion_moment = difference * (0.5 * xp.sin(2.0 * deformed) * (flap**2 - lag**2)
                                   + xp.cos(2.0 * deformed) * lag * flap) * weight
    forces = moment_lag @ lag_curvature + moment_flap @ flap_curvature + torsion_moment @ torsion
    return energy, forces


def tension_centre_energy(coordinates: np.ndarray, lag_curvature: np.ndarray, flap_curvature: np.ndarray,
                          torsion: np.ndarray, pitch: np.ndarray, tension_moment: np.ndarray
                          ) -> tuple[np.ndarray, np.ndarray]:
    """Strain energy of the tension-centre offset (Hodges & Dowell 1974, NASA TN D-7818: the axial strain
    eps = eps_0 - eta kappa_c integrated with int E eta dA = EA e_A), with the tension EA eps_0 taken as the steady
    centrifugal tension T(x):
        U_A = - int T e_A [v'' cos psi + w'' sin psi] dx,   psi = theta_1 + phi (exact in phi),
        dU_A/dq_k = - int T e_A [v_k'' cos psi + w_k'' sin psi + (w'' cos psi - v'' sin psi) phi_k] dx.
    It bends the blade under its own tension (a steady load) and couples the bending curvatures with the torsion
    (the T e_A terms of Hodges & Dowell). ``coordinates`` (..., D) with the shapes (P, D) of v'', w'', phi at the
    quadrature points, the structural pitch there (P,) and ``tension_moment`` T e_A dx (P,); returns U_A (...) and
    the forces (..., D)."""
    xp = namespace(coordinates, pitch)
    lag = coordinates @ lag_curvature.T
    flap = coordinates @ flap_curvature.T
    deformed = pitch + coordinates @ torsion.T
    cos, sin = xp.cos(deformed), xp.sin(deformed)
    energy = -xp.sum(tension_moment * (lag * cos + flap * sin), axis=-1)
    forces = -((tension_moment * cos) @ lag_curvature + (tension_moment * sin) @ flap_curvature
               + (tension_moment * (flap * cos - lag * sin)) @ torsion)
    return energy, forces


def coupling_tangent_stiffness(beam: RotatingBeamModel, quadrature: BladeQuadrature, pitch: np.ndarray,
                                deflection: np.ndarray, collective: float) -> np.ndarray:
    """Tangent stiffness (FE DOFs) added to the linear FE's at the FE deflection ``deflection``: the Hessian of the
    bending-torsion coupling DeltaU there (structural ``pitch`` at the coupling points) and the change of the
    tension-centre energy's Hessian from the undeformed blade (whose part the FE holds), by central differences of
    the exact gradients, symmetrised."""
    free = beam.free_dofs

    def hessian_at(state: np.ndarray, gradient_of) -> np.ndarray:
        step = 1e-6 * max(1.0, float(np.max(np.abs(state))))
        shifted = np.repeat(state[None], 2 * free.size, axis=0)
        shifted[np.arange(free.size), free] += step
        shifted[free.size + np.arange(free.size), free] -= step
        gradient = gradient_of(shifted)
        hessian = np.zeros((beam.dof_count, beam.dof_count))
        hessian[:, free] = ((gradient[: free.size] - gradient[free.size:]) / (2.0 * step)).T
        return 0.5 * (hessian + hessian.T)

    coupling = sample_fields(beam, quadrature.coupling_radius)
    tangent = hessian_at(deflection, lambda x: bending_torsion_coupling(
        x, coupling["lag_curvature"], coupling["flap_curvature"], coupling["torsion"], pitch, quadrature)[1])
    if quadrature.has_tension_centre_offset:
        points = sample_fields(beam, quadrature.point_radius)
        point_pitch = quadrature.point_pitch(collective)

        def tension(x):
            return tension_centre_energy(x, points["lag_curvature"], points["flap_curvature"], points["torsion"],
                                         point_pitch, quadrature.point_tension_moment)[1]

        tangent = tangent + hessian_at(deflection, tension) - hessian_at(np.zeros_like(deflection), tension)
    return tangent
