"""The blade's modal basis (paper II.C, IV): the lowest mainly flap-lag and mainly torsion modes of the rotating-beam
FE at a reference collective, mass-normalised, with everything the residual needs of them at the mass points, the
aerodynamic stations and the coupling points (modal stiffness as an exact function of the collective, propeller
moment, inertia integrals, the foreshortening matrices G(x) and their mass integrals); optionally the modes of the
tangent stiffness about a trim deflection.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy.linalg import eigh

from sim.structure.beam_element import gauss_legendre_on_interval
from sim.structure.blade_fe_sampling import BladeBeams, BladeQuadrature, sample_fields
from sim.structure.blade_strain_energy import coupling_tangent_stiffness
from sim.errors import WhirlflutterError
from sim.structure.rotating_beam import (
    ModeKind,
    RotatingBeamModel,
    blade_control_pitch,
    pitch_bearing_radius,
)

_KINDS = (ModeKind.LAG, ModeKind.FLAP, ModeKind.TORSION)
_PITCHED_FIELDS = ("elastic_stiffness", "propeller_moment_stiffness", "propeller_moment_load")
"""The FE terms of the modal stiffness and load that follow the collective (``BladeModalBasis.stiffness_at``)."""


def _quadratic_forms(shapes: np.ndarray, matrix: np.ndarray) -> np.ndarray:
    """phi_m^T A phi_m for every column m of ``shapes`` (DOFs, K)."""
    return np.sum(shapes * (matrix @ shapes), axis=0)


def _field_energies(beam: RotatingBeamModel, shapes: np.ndarray) -> np.ndarray:
    """(K, 3) kinetic-energy measures phi_d^T M_dd phi_d of each mode in the lag, flap and torsion DOFs."""
    return np.stack([_quadratic_forms(shapes[d], beam.mass[np.ix_(d, d)])
                     for d in (beam.field_dofs(kind) for kind in _KINDS)], axis=1)


def _foreshortening_matrices(beam: RotatingBeamModel, shapes: np.ndarray, edges: np.ndarray,
                             radius: np.ndarray) -> np.ndarray:
    """G(x) = int_root^x (Phi_v' Phi_v'^T + Phi_w' Phi_w'^T) dxi at ``radius`` (P, K, K): the axial foreshortening of
    the elastic axis is u(x) = -eta^T G(x) eta / 2 (the nonlinear part of eq 13 with zero axial strain).
    Three Gauss points per part integrate the quartic products of the Hermite slopes exactly."""

    def integral(start: np.ndarray, end: np.ndarray) -> np.ndarray:
        points, weights = gauss_legendre_on_interval(start, end, 3)
        sampled = sample_fields(beam, points.ravel())
        lag = (sampled["lag_slope"] @ shapes).reshape(points.shape + (-1,))
        flap = (sampled["flap_slope"] @ shapes).reshape(points.shape + (-1,))
        slopes = np.concatenate([lag, flap], axis=1)  # (parts, 2 Q, K)
        weighted = slopes * np.concatenate([weights, weights], axis=1)[..., None]
        return np.matmul(weighted.transpose(0, 2, 1), slopes)  # sum over the points of w (v'v'^T + w'w'^T)

    parts = integral(edges[:-1], edges[1:])
    cumulative = np.concatenate([np.zeros((1,) + parts.shape[1:]), np.cumsum(parts, axis=0)])
    part = np.clip(np.searchsorted(edges, radius, side="right") - 1, 0, edges.size - 2)
    return cumulative[part] + integral(edges[part], radius)


@dataclass(frozen=True, eq=False)
class BladeModalBasis:
    """Blade modes at one reference collective and their values at the mass points and aerodynamic stations."""

    collective: float
    beam: RotatingBeamModel
    shapes: np.ndarray  # (FE DOFs, K), mass-normalised
    frequency: np.ndarray  # sqrt of Phi^T K_s Phi [rad/s] (without centrifugal softening)
    kinds: tuple[ModeKind, ...]
    stiffness_terms: np.ndarray  # (3, K, K) Phi^T (A, D_cos, D_sin) Phi: see ``stiffness_at``
    load_terms: np.ndarray  # (3, K) the same decomposition of Phi^T F_propeller: see ``load_at``
    torsion_mass: np.ndarray  # (K, K) Phi^T M_phi Phi, section torsional inertia about the mass centre
    point_lag: np.ndarray  # (P, K)
    point_flap: np.ndarray
    point_lag_slope: np.ndarray  # (P, K) v', w', phi at the mass points (for the mass-centre offset)
    point_flap_slope: np.ndarray
    point_torsion: np.ndarray
    point_lag_curvature: np.ndarray  # (P, K) v'', w'' at the mass points (for the tension-centre energy)
    point_flap_curvature: np.ndarray
    station_lag: np.ndarray  # (S, K)
    station_flap: np.ndarray
    station_lag_slope: np.ndarray
    station_flap_slope: np.ndarray
    station_torsion: np.ndarray
    first_moment: np.ndarray  # (3, K) sum m Phi_k (blade-frame components (0, Phi_v, Phi_w))
    radial_moment: np.ndarray  # (3, K) sum m x Phi_k
    product_moment: np.ndarray  # (K*K, 9) sum m Phi_k Phi_l^T, row k*K + l, column 3 i + j
    product_trace: np.ndarray  # (K, K) sum m Phi_k . Phi_l
    point_shapes: np.ndarray  # (P, 3, K) Phi_k at the mass points, blade-frame components
    foreshortening: np.ndarray  # (P, K, K) G(x_p)
    station_foreshortening: np.ndarray  # (S, K, K) G at the aerodynamic stations
    foreshortening_integrals: ForeshorteningIntegrals
    coupling_lag_curvature: np.ndarray  # (C, K) at the coupling points of ``BladeQuadrature``
    coupling_flap_curvature: np.ndarray  # (C, K)
    coupling_torsion: np.ndarray  # (C, K)
    coupling_pitch: np.ndarray  # (C,) structural pitch theta_1 = pretwist + collective outboard of the bearing [rad]
    about_deflection: bool  # modes of the tangent stiffness about a trim deflection
    coupling_outboard: np.ndarray  # (C,) 1 outboard of the pitch bearing (pitched by the collective), else 0

    def stiffness_at(self, collective: float) -> np.ndarray:
        """Modal structural stiffness Phi^T (K_elastic + K_propeller)(theta) Phi at the collective ``collective``,
        with the modes of this basis kept. Outboard of the pitch bearing the section stiffnesses depend on the
        pitch theta_1 = pretwist + collective only through cos 2 theta_1 and sin 2 theta_1 (EI_vv, EI_ww, EI_vw and
        the propeller moment, ``sim.structure.beam_element``), so K(theta) = A + D_cos cos 2(theta - theta_b) + D_sin
        sin 2(theta - theta_b), exactly, from the FE assembled at theta_b, theta_b + 45 deg and theta_b + 90 deg
        (theta_b = ``collective`` of the basis). The tension stiffening is not in it: it comes from the kinematics."""
        shift = 2.0 * (collective - self.collective)
        mean, cosine, sine = self.stiffness_terms
        return mean + cosine * math.cos(shift) + sine * math.sin(shift)

    def load_at(self, collective: float) -> np.ndarray:
        """Modal steady propeller (tennis-racket) moment Phi^T F_propeller(theta) at the collective ``collective``,
        F_propeller = -Omega^2 int (I_c - I_t) sin theta_1 cos theta_1 N_phi dx (``sim.structure.beam_element``; the section
        inertia about the mass centre, whose offset mass supplies the rest through the kinematics): the linear term of
        the same rotational kinetic energy whose quadratic term is the propeller stiffness in ``stiffness_at``, with
        the same exact cos/sin 2 theta decomposition."""
        shift = 2.0 * (collective - self.collective)
        mean, cosine, sine = self.load_terms
        return mean + cosine * math.cos(shift) + sine * math.sin(shift)

    def coupling_pitch_at(self, collective: float) -> np.ndarray:
        """Structural pitch at the coupling points for the collective ``collective`` [rad]."""
        return self.coupling_pitch + (collective - self.collective) * self.coupling_outboard

    @classmethod
    def build(cls, parameters, collective, mode_count, torsion_mode_count, element_count, quadrature: BladeQuadrature,
              deflection: np.ndarray | None = None, shapes: np.ndarray | None = None,
              beams: BladeBeams | None = None):
        """The lowest ``mode_count - torsion_mode_count`` mainly flap-lag modes and the lowest ``torsion_mode_count``
        mainly torsion modes (classified by the kinetic energy of each field), in ascending frequency; with an FE
        ``deflection`` (the trim shape), the modes of the tangent stiffness about it (the bending-torsion coupling's
        Hessian added to K_s). ``beams``: the FE of ``parameters`` at every collective (``BladeBeams``), instead of
        assembling it here."""
        if beams is None:
            beams = BladeBeams.assembled(parameters, element_count)
        beam = beams.full_section(collective)
        structural = (beam.elastic_stiffness + beam.tension_stiffness + beam.propeller_moment_stiffness
                      + beam.mass_centre_offset_stiffness + beam.tension_centre_offset_stiffness)
        coupling_pitch = quadrature.coupling_pretwist + blade_control_pitch(parameters, collective).at(
            quadrature.coupling_radius)
        if deflection is not None:
            structural = structural + coupling_tangent_stiffness(beam, quadrature, coupling_pitch, deflection,
                                                                  collective)
        if shapes is not None:  # a given Ritz basis (FE DOF vectors): the same coordinates on another structure
            return cls._from_shapes(parameters, collective, beam, structural, shapes, quadrature, coupling_pitch,
                                    deflection is not None, beams)
        reduced_size = beam.reduced(beam.mass).shape[0]
        candidates = min(reduced_size, 4 * mode_count)
        values, vectors = eigh(beam.reduced(structural), beam.reduced(beam.mass), subset_by_index=(0, candidates - 1))
        shapes = beam.expand(vectors.T).T  # (dofs, candidates)
        energies = _field_energies(beam, shapes)
        torsional = np.argmax(energies, axis=1) == _KINDS.index(ModeKind.TORSION)
        chosen = np.sort(np.concatenate([np.flatnonzero(~torsional)[: mode_count - torsion_mode_count],
                                         np.flatnonzero(torsional)[:torsion_mode_count]]))
        if chosen.size < mode_count:
            raise WhirlflutterError(
                f"the blade has fewer than {mode_count - torsion_mode_count} flap-lag and {torsion_mode_count} torsion "
                f"modes among its lowest {candidates}; use more elements or fewer modes")
        values, shapes, energies = values[chosen], shapes[:, chosen], energies[chosen]
        tip = sample_fields(beam, np.array([beam.node_radius[-1]]))
        tip_motion = np.stack([tip["flap"][0] @ shapes, tip["lag"][0] @ shapes,
                               beam.node_radius[-1] * tip["torsion"][0] @ shapes])  # (3, K)
        dominant = np.argmax(np.abs(tip_motion), axis=0)
        shapes = shapes * np.sign(tip_motion[dominant, np.arange(mode_count)])  # sign: the largest tip motion > 0
        return cls._from_shapes(parameters, collective, beam, structural, shapes, quadrature, coupling_pitch,
                                deflection is not None, beams, values)

    @classmethod
    def _from_shapes(cls, parameters, collective, beam, structural, shapes, quadrature, coupling_pitch, about_deflection,
                     beams: BladeBeams, eigenvalues=None):
        """The basis of the FE shapes (DOFs, K) on ``beam``; without ``eigenvalues`` (a Ritz basis carried to another
        structure) the frequencies are the Rayleigh quotients of the shapes. The axial FE DOFs are dropped (set to
        zero): the residual has no axial motion besides the foreshortening, so no part of the linear structure may
        hold the axial strain energy of the shapes (with a mass-centre offset the FE modes have small u components)."""
        mode_count = shapes.shape[1]
        if np.any(shapes[beam.field_dofs(ModeKind.AXIAL)]):
            shapes = shapes.copy()
            shapes[beam.field_dofs(ModeKind.AXIAL)] = 0.0
            eigenvalues = None
        if eigenvalues is None:
            eigenvalues = _quadratic_forms(shapes, structural) / _quadratic_forms(shapes, beam.mass)
        values = eigenvalues
        energies = _field_energies(beam, shapes)
        kinds = tuple(_KINDS[i] for i in np.argmax(energies, axis=1))
        # the residual's linear part: inertia about the mass centre
        remainder = beam if beams.same_sections else beams.about_mass_centre(collective)
        torsion = beam.field_dofs(ModeKind.TORSION)
        torsion_mass = shapes[torsion].T @ remainder.mass[np.ix_(torsion, torsion)] @ shapes[torsion]
        point_radius, point_mass = quadrature.point_radius, quadrature.point_mass
        points = sample_fields(beam, point_radius)
        coupling = sample_fields(beam, quadrature.coupling_radius)
        stations = sample_fields(beam, quadrature.station_radius)
        point_shapes = np.zeros((point_radius.size, 3, mode_count))  # Phi_k at the mass points, blade frame
        point_shapes[:, 1] = points["lag"] @ shapes
        point_shapes[:, 2] = points["flap"] @ shapes
        by_mode = point_shapes.transpose(0, 2, 1).reshape(point_radius.size, 3 * mode_count)  # column 3 k + i
        products = ((by_mode.T * point_mass) @ by_mode).reshape(mode_count, 3, mode_count, 3).transpose(0, 2, 1, 3)
        foreshortening = _foreshortening_matrices(beam, shapes, quadrature.edges, point_radius)
        structure, loads = [], []
        for shift in (0.0, 0.25 * math.pi, 0.5 * math.pi):
            elastic, propeller, propeller_load = (
                (remainder.elastic_stiffness, remainder.propeller_moment_stiffness, remainder.propeller_moment_load)
                if shift == 0.0 else beams.about_mass_centre_fields(collective + shift, _PITCHED_FIELDS))
            structure.append(shapes.T @ (elastic + propeller) @ shapes)
            loads.append(shapes.T @ propeller_load)

        def decomposition(values):  # (A, D_cos, D_sin) of A + D_cos cos 2 dtheta + D_sin sin 2 dtheta
            mean = 0.5 * (values[0] + values[2])
            return np.stack([mean, 0.5 * (values[0] - values[2]), values[1] - mean])

        stiffness_terms, load_terms = decomposition(structure), decomposition(loads)
        outboard = quadrature.coupling_radius >= pitch_bearing_radius(parameters)
        return cls(
            float(collective), beam, shapes, np.sqrt(np.maximum(values, 0.0)), kinds,
            stiffness_terms, load_terms, torsion_mass,
            points["lag"] @ shapes, points["flap"] @ shapes,
            points["lag_slope"] @ shapes, points["flap_slope"] @ shapes, points["torsion"] @ shapes,
            points["lag_curvature"] @ shapes, points["flap_curvature"] @ shapes,
            stations["lag"] @ shapes, stations["flap"] @ shapes,
            stations["lag_slope"] @ shapes, stations["flap_slope"] @ shapes, stations["torsion"] @ shapes,
            np.einsum("p,pik->ik", point_mass, point_shapes),
            np.einsum("p,p,pik->ik", point_mass, point_radius, point_shapes),
            products.reshape(mode_count * mode_count, 9),
            np.einsum("klii->kl", products),
            point_shapes,
            foreshortening,
            _foreshortening_matrices(beam, shapes, quadrature.edges, quadrature.station_radius),
            ForeshorteningIntegrals.of(point_mass, point_radius, foreshortening, point_shapes),
            coupling["lag_curvature"] @ shapes, coupling["flap_curvature"] @ shapes, coupling["torsion"] @ shapes,
            coupling_pitch, about_deflection, outboard.astype(float),
        )


@dataclass(frozen=True, eq=False)
class ForeshorteningIntegrals:
    """Mass integrals of the foreshortening matrices G_p over the mass points (exact sums of the same quadrature):
    mean = sum m G_p, radial = sum m x G_p (K, K); third = sum m G_p (x) Phi_p (K*K, 3*K), row k*K + l, column
    3 K i ... as (i, j); fourth = sum m G_p (x) G_p (K*K, K*K)."""

    mean: np.ndarray
    radial: np.ndarray
    third: np.ndarray
    fourth: np.ndarray

    @classmethod
    def of(cls, point_mass, point_radius, foreshortening, point_shapes) -> "ForeshorteningIntegrals":
        points, k = foreshortening.shape[:2]
        flat = foreshortening.reshape(points, k * k)  # column k K + l
        weighted = flat * point_mass[:, None]
        return cls(
            np.einsum("p,pkl->kl", point_mass, foreshortening),
            np.einsum("p,p,pkl->kl", point_mass, point_radius, foreshortening),
            weighted.T @ point_shapes.reshape(points, 3 * k),
            weighted.T @ flat,
        )
