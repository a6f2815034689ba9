"""The blade's finite-element structure and its fields sampled along the span (paper II.C).

``blade_beam`` is the 15-DOF rotating-beam FE of one blade (``sim.structure.rotating_beam``, the section table of the XV-15
deck with the elastic-blade data), clamped at the first deck station, collective applied outboard of the pitch
bearing; ``sample_fields`` gives the matrices that read v, v', v'', w, w', w'', phi at any radii from an FE DOF
vector; ``BladeQuadrature`` holds the Gauss points of the blade's mass, of the bending-torsion coupling and of the
aerodynamic stations, with the section data there.
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np

from sim.structure.beam_element import FLAP_DOFS, LAG_DOFS, TORSION_DOFS, SpanwiseSectionProperties, shape_functions
from sim.parameters import SystemParameters
from sim.structure.rotating_beam import (
    RootBoundary,
    RotatingBeamModel,
    assemble_rotating_beam,
    blade_control_pitch,
    xv15_blade_mesh,
    xv15_section_properties,
)

DEFAULT_ELEMENT_COUNT = 10
MASS_QUADRATURE_POINTS = 4
COUPLING_QUADRATURE_POINTS = 3


def blade_beam(parameters: SystemParameters, collective: float, element_count: int = DEFAULT_ELEMENT_COUNT,
               section: SpanwiseSectionProperties | None = None) -> RotatingBeamModel:
    """The rotating-beam FE of one blade at ``collective`` (at 0.75 R) [rad], clamped at the first deck station
    (section data ``xv15_section_properties`` unless ``section`` is given)."""
    return assemble_rotating_beam(
        xv15_section_properties(parameters) if section is None else section,
        blade_control_pitch(parameters, collective),
        parameters.rotor.rotational_speed,
        xv15_blade_mesh(parameters, element_count),
        RootBoundary.CLAMPED,
    )


def section_about_mass_centre(section: SpanwiseSectionProperties) -> SpanwiseSectionProperties:
    """The section data whose linear FE terms the residual adds to its kinematics: the section inertia about the
    mass centre (I_c - m e_g^2; the point mass at the offset mass centre supplies m e_g^2 of the torsional inertia
    and of the propeller moment) and no offsets (their terms come out of the kinematics and of the tension-centre
    energy). Without a mass-centre offset it is ``section`` itself."""
    if not np.any(section.mass_centre_offset):
        return section
    return replace(section,
                   chordwise_mass_moment=section.chordwise_mass_moment
                   - section.mass_per_length * section.mass_centre_offset**2,
                   mass_centre_offset=np.zeros_like(section.radius),
                   tension_centre_offset=np.zeros_like(section.radius))


def sample_fields(beam: RotatingBeamModel, radius: np.ndarray) -> dict[str, np.ndarray]:
    """Matrices (points, FE DOFs) giving v, v', w, w', phi at ``radius`` from a full FE DOF vector (zero inboard of
    the root; phi zero on the elements without torsion, inboard of a pitch bearing held by the control system)."""
    nodes = beam.node_radius
    lengths = np.diff(nodes)
    element = np.clip(np.searchsorted(nodes, radius, side="right") - 1, 0, lengths.size - 1)
    xi = (radius - nodes[element]) / lengths[element]
    shapes = shape_functions(xi, lengths[element])
    inside = (radius >= nodes[0])[:, None]
    names = ("lag", "lag_slope", "lag_curvature", "flap", "flap_slope", "flap_curvature", "torsion")
    out = {name: np.zeros((radius.size, beam.dof_count)) for name in names}
    rows = np.arange(radius.size)[:, None]
    dofs = beam.element_dofs[element]
    out["lag"][rows, dofs[:, LAG_DOFS]] = shapes.bending * inside
    out["lag_slope"][rows, dofs[:, LAG_DOFS]] = shapes.bending_slope * inside
    out["lag_curvature"][rows, dofs[:, LAG_DOFS]] = shapes.bending_curvature * inside
    out["flap_curvature"][rows, dofs[:, FLAP_DOFS]] = shapes.bending_curvature * inside
    out["flap"][rows, dofs[:, FLAP_DOFS]] = shapes.bending * inside
    out["flap_slope"][rows, dofs[:, FLAP_DOFS]] = shapes.bending_slope * inside
    out["torsion"][rows, dofs[:, TORSION_DOFS]] = shapes.torsion * (inside & beam.element_has_torsion[element, None])
    return out


@dataclass(frozen=True, eq=False)
class BladeQuadrature:
    """Gauss points of the blade (4 per part of every element between deck stations and the pitch bearing: exact for
    m H_i H_j and EI H_i'' H_j'' of the piecewise linear deck) and the section data there; aerodynamic stations."""

    edges: np.ndarray  # (E + 1,) part boundaries from the root [m]
    point_radius: np.ndarray  # (P,)
    point_weight: np.ndarray  # (P,) dx [m]
    point_mass: np.ndarray  # (P,) m dx [kg]
    station_radius: np.ndarray  # (S,)
    # coarser points for the bending-torsion coupling DeltaU (3 per part of every element, pitch bearing a boundary)
    coupling_radius: np.ndarray  # (C,)
    coupling_weight: np.ndarray  # (C,) dx [m]
    coupling_flap_stiffness: np.ndarray  # (C,) EI_flap [N m^2]
    coupling_lag_stiffness: np.ndarray  # (C,) EI_lag
    coupling_pretwist: np.ndarray  # (C,) [rad], relative to 0.75 R
    # the tension-centre energy U_A on the mass points (4 per part: exact for T e_A H'' N_phi, degree 6)
    point_tension_moment: np.ndarray  # (P,) T e_A dx: steady centrifugal tension x tension-centre offset [N m^2]
    point_pretwist: np.ndarray  # (P,) [rad], relative to 0.75 R
    point_outboard: np.ndarray  # (P,) 1 outboard of the pitch bearing, else 0

    def point_pitch(self, collective: float) -> np.ndarray:
        """Structural pitch theta_1 at the mass points [rad]: pretwist, plus the collective outboard of the bearing."""
        return self.point_pretwist + collective * self.point_outboard

    @property
    def has_tension_centre_offset(self) -> bool:
        return bool(np.any(self.point_tension_moment))
