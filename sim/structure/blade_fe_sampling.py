"""The blade's finite-element structure and its fields sampled along the span (paper II.C).

``blade_beam`` is the 15-DOF rotating-beam FE of one blade (``sim.structure.rotating_beam``, the section table of the XV-15
deck with the elastic-blade data), clamped at the first deck station, collective applied outboard of the pitch
bearing; ``sample_fields`` gives the matrices that read v, v', v'', w, w', w'', phi at any radii from an FE DOF
vector; ``BladeQuadrature`` holds the Gauss points of the blade's mass, of the bending-torsion coupling and of the
aerodynamic stations, with the section data there.
"""

from __future__ import annotations

import functools
from dataclasses import dataclass, replace

import numpy as np

from sim.structure.beam_element import FLAP_DOFS, LAG_DOFS, TORSION_DOFS, SpanwiseSectionProperties, shape_functions
from sim.errors import BeamModelError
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


COLLECTIVE_SAMPLE_COUNT = 5
"""Assemblies that fix a ``CollectiveFamily``: 2 d + 1 for the trigonometric degree d = 2 of the FE in the collective."""

_FAMILY_FIELDS = ("elastic_stiffness", "tension_stiffness", "centrifugal_softening_stiffness",
                  "propeller_moment_stiffness", "mass_centre_offset_stiffness", "tension_centre_offset_stiffness",
                  "mass", "coriolis", "centrifugal_axial_load", "propeller_moment_load", "mass_centre_offset_load",
                  "tension_centre_offset_load")


@dataclass(frozen=True, eq=False)
class CollectiveFamily:
    """``blade_beam(parameters, c, element_count, section)`` for every collective c from a few assemblies.

    The collective enters the FE only through the section pitch theta1 = pretwist + c outboard of the pitch bearing
    (``ControlPitch.at``), and every matrix and load is of degree two in (cos theta1, sin theta1): the principal-axis
    rotation of the bending stiffnesses (cos^2, sin^2, sin cos), the propeller moment (cos 2 theta1, sin cos) and the
    offsets' e cos theta1, e sin theta1 and e^2 cos^2 theta1 (``sim.structure.beam_element``). Each is therefore a
    trigonometric polynomial of degree 2 in c,

        F(c) = A_0 + A_1 cos c + B_1 sin c + A_2 cos 2c + B_2 sin 2c,

    fixed exactly by its values at the ``sample_count`` = 5 collectives c_j = 2 pi j / 5 (the discrete Fourier
    transform resolves harmonics up to 2). A trim rebuilds the blade modes about its deflection at a new collective
    several times per inflow ratio; the family turns each of those assemblies into five weighted sums.
    """

    sample: RotatingBeamModel
    coefficients: tuple  # per field of _FAMILY_FIELDS: (2 h + 1, ...) array of A_0, A_1, B_1, ... A_h, B_h
    harmonics: int

    @classmethod
    def build(cls, parameters: SystemParameters, element_count: int = DEFAULT_ELEMENT_COUNT,
              section: SpanwiseSectionProperties | None = None,
              sample_count: int = COLLECTIVE_SAMPLE_COUNT) -> "CollectiveFamily":
        """The family from ``sample_count`` (odd) assemblies; fewer than 5 leave harmonic 2 out (aliased)."""
        if sample_count < 1 or sample_count % 2 == 0:
            raise BeamModelError(f"a collective family needs an odd number of samples, got {sample_count}")
        harmonics = (sample_count - 1) // 2
        collectives = 2.0 * np.pi * np.arange(sample_count) / sample_count
        beams = [blade_beam(parameters, float(c), element_count, section) for c in collectives]
        basis = _harmonic_basis(collectives, harmonics)  # (samples, 2 h + 1)
        analysis = np.linalg.solve(basis.T @ basis, basis.T)  # exact inverse DFT of equally spaced samples
        coefficients = tuple(np.tensordot(analysis, np.stack([getattr(beam, name) for beam in beams]), axes=1)
                             for name in _FAMILY_FIELDS)
        return cls(beams[0], coefficients, harmonics)

    def at(self, collective: float) -> RotatingBeamModel:
        """The FE of the blade at ``collective`` (at 0.75 R) [rad]."""
        return replace(self.sample, **dict(zip(_FAMILY_FIELDS, self.fields_at(collective, _FAMILY_FIELDS))))

    def fields_at(self, collective: float, names: tuple[str, ...]) -> tuple[np.ndarray, ...]:
        """The FE matrices and loads ``names`` (fields of ``RotatingBeamModel`` that follow the collective) at
        ``collective`` [rad], read-only: the weighted sums of ``at`` for those fields only."""
        weights = _harmonic_basis(np.array([float(collective)]), self.harmonics)[0]
        values = []
        for name in names:
            value = np.tensordot(weights, self.coefficients[_FAMILY_FIELDS.index(name)], axes=1)
            value.flags.writeable = False
            values.append(value)
        return tuple(values)


class BladeBeams:
    """The blade FE of one parameter set at any collective: with the full section data (the modes) and with the
    section inertia about the mass centre (``section_about_mass_centre``: the residual's linear part), either
    assembled on demand or from a ``CollectiveFamily`` each (``families``; identical to rounding)."""

    def __init__(self, parameters: SystemParameters, element_count: int, *, families: bool) -> None:
        full = xv15_section_properties(parameters)
        about = section_about_mass_centre(full)
        self.same_sections = about is full
        """No mass-centre offset: both are the same FE."""
        if families:
            family = CollectiveFamily.build(parameters, element_count, full)
            about_family = family if self.same_sections else CollectiveFamily.build(parameters, element_count, about)
            self._full, self._about = family.at, about_family.at
            self._about_fields = about_family.fields_at
        else:
            self._full = functools.partial(_assembled, parameters, element_count, full)
            self._about = functools.partial(_assembled, parameters, element_count, about)
            self._about_fields = functools.partial(_assembled_fields, self._about)

    @classmethod
    def assembled(cls, parameters: SystemParameters, element_count: int) -> "BladeBeams":
        """Assembled at each collective asked for (a single use)."""
        return cls(parameters, element_count, families=False)

    @classmethod
    def from_families(cls, parameters: SystemParameters, element_count: int) -> "BladeBeams":
        """From ``CollectiveFamily`` s: five assemblies (ten with a mass-centre offset) once, weighted sums after."""
        return cls(parameters, element_count, families=True)

    def full_section(self, collective: float) -> RotatingBeamModel:
        return self._full(collective)

    def about_mass_centre(self, collective: float) -> RotatingBeamModel:
        return self._about(collective)

    def about_mass_centre_fields(self, collective: float, names: tuple[str, ...]) -> tuple[np.ndarray, ...]:
        """Only the fields ``names`` of ``about_mass_centre(collective)`` (from a family: only their sums)."""
        return self._about_fields(collective, names)


def _assembled(parameters, element_count, section, collective):
    return blade_beam(parameters, collective, element_count, section)


def _assembled_fields(assemble, collective, names):
    beam = assemble(collective)
    return tuple(getattr(beam, name) for name in names)


def _harmonic_basis(collectives: np.ndarray, harmonics: int) -> np.ndarray:
    """Rows [1, cos c, sin c, ..., cos h c, sin h c] at each collective c."""
    columns = [np.ones_like(collectives)]
    for order in range(1, harmonics + 1):
        columns += [np.cos(order * collectives), np.sin(order * collectives)]
    return np.stack(columns, axis=1)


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
    the root; phi zero on the elements without torsion, inboard of a pitch bearing held by the control system).

    They depend on the mesh and the points only, not on the beam's properties or pitch, so they are kept per mesh
    and points (the modes about the trim deflection are rebuilt several times per trim on the same mesh); the
    arrays are read-only."""
    radius = np.ascontiguousarray(radius, dtype=float)
    dofs = np.ascontiguousarray(beam.element_dofs)
    has_torsion = np.ascontiguousarray(beam.element_has_torsion, dtype=bool)
    return _sampled_fields(np.ascontiguousarray(beam.node_radius, dtype=float).tobytes(), dofs.tobytes(),
                           dofs.shape, str(dofs.dtype), int(beam.dof_count), has_torsion.tobytes(), radius.tobytes())


@functools.lru_cache(maxsize=64)
def _sampled_fields(nodes_bytes: bytes, dofs_bytes: bytes, dofs_shape: tuple, dofs_dtype: str, dof_count: int,
                    has_torsion_bytes: bytes, radius_bytes: bytes) -> dict[str, np.ndarray]:
    nodes = np.frombuffer(nodes_bytes, dtype=float)
    element_dofs = np.frombuffer(dofs_bytes, dtype=dofs_dtype).reshape(dofs_shape)
    element_has_torsion = np.frombuffer(has_torsion_bytes, dtype=bool)
    radius = np.frombuffer(radius_bytes, dtype=float)
    lengths = np.diff(nodes)
    element = np.clip(np.searchsorted(nodes, radius, side="right") - 1, 0, lengths.size - 1)
    xi = (radius - nodes[element]) / lengths[element]
    shapes = shape_functions(xi, lengths[element])
    inside = (radius >= nodes[0])[:, None]
    names = ("lag", "lag_slope", "lag_curvature", "flap", "flap_slope", "flap_curvature", "torsion")
    out = {name: np.zeros((radius.size, dof_count)) for name in names}
    rows = np.arange(radius.size)[:, None]
    dofs = element_dofs[element]
    out["lag"][rows, dofs[:, LAG_DOFS]] = shapes.bending * inside
    out["lag_slope"][rows, dofs[:, LAG_DOFS]] = shapes.bending_slope * inside
    out["lag_curvature"][rows, dofs[:, LAG_DOFS]] = shapes.bending_curvature * inside
    out["flap_curvature"][rows, dofs[:, FLAP_DOFS]] = shapes.bending_curvature * inside
    out["flap"][rows, dofs[:, FLAP_DOFS]] = shapes.bending * inside
    out["flap_slope"][rows, dofs[:, FLAP_DOFS]] = shapes.bending_slope * inside
    out["torsion"][rows, dofs[:, TORSION_DOFS]] = shapes.torsion * (inside & element_has_torsion[element, None])
    for array in out.values():
        array.setflags(write=False)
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
