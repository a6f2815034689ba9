"""A cantilevered rotating blade from N 15-DOF elements: assembly, natural frequencies and modes, and the rotating
lag and flap frequencies versus collective pitch (the structural part of the paper's elastic-blade model, II.C.3).

Global degrees of freedom (9 N + 6 for N elements): node n carries [u, v, v', w, w', phi] at 9 n ... 9 n + 5 (shared
by the two elements that meet there; ``NodalField`` gives the offsets); element e carries its interior axial and
torsion values [u2, u3, phi2] at 9 e + 6 ... 9 e + 8. Root (node 0, at the root radius r0):
- ``RootBoundary.CLAMPED``: u = v = v' = w = w' = phi = 0 (cantilever, hingeless hub);
- ``RootBoundary.HINGED``: u = v = w = phi = 0, slopes free (flap and lag hinges at r0, pitch held).
With a control-system spring (``ControlPitch.control_system_stiffness`` K_c) the torsion is held at the pitch bearing
instead (a node of the mesh): the torsion DOFs inboard of it are removed (the yoke does not pitch; its elements carry
no torsion field), the root boundary holds only u, v, w (and the slopes when clamped), and the spring
U_c = K_c phi_bearing^2 / 2 ties the blade's torsion at the bearing node to the rigid control input (part of
``elastic_stiffness``).

Free vibration about the undeformed blade: K x = omega^2 M x with K, M of ``sim.structure.beam_element`` (the Coriolis u-v
coupling G is assembled but not used in the natural frequencies: these are the conservative, non-gyroscopic
rotating-beam frequencies, as tabulated by Wright et al. 1982 and Hodges & Rutkowski 1981; without section offsets G
couples lag only to the stiff axial motion, an O(m Omega^2 R^2 / EA) effect; a mass-centre offset adds O(e_g)
couplings of lag, flap slope, axial and torsion). K and F include the mass-centre and tension-centre offset terms of
``sim.structure.beam_element``. Each mode is classified by the fractions of its kinetic energy x^T M x in the axial (u), lag
(v), flap (w) and torsion (phi) coordinates (M is block diagonal in these without section offsets; with them the
fractions count only the diagonal blocks and are normalised to their sum).
"""

from __future__ import annotations

import math
import warnings
from dataclasses import dataclass
from enum import Enum

import numpy as np
from scipy.linalg import LinAlgWarning, eigh, solve

from sim.structure.beam_element import (
    AXIAL_DOFS,
    ELEMENT_DOF_COUNT,
    FLAP_DOFS,
    LAG_DOFS,
    TORSION_DOFS,
    DEFAULT_QUADRATURE_POINTS,
    BeamModelError,
    ControlPitch,
    SpanwiseSectionProperties,
    rotating_beam_element_matrices,
)
from sim.parameters import COLLECTIVE_REFERENCE_RADIUS_FRACTION, SystemParameters

NODE_DOF_COUNT = 6
DOFS_PER_ELEMENT_STRIDE = 9  # 6 node DOFs + 3 interior DOFs (u2, u3, phi2) per element

class RootBoundary(Enum):
    """Root condition of the blade at the root radius."""

    CLAMPED = "clamped"
    HINGED = "hinged"


class ModeKind(Enum):
    """Dominant motion of a mode, by kinetic energy fraction."""

    AXIAL = "axial"
    LAG = "lag"
    FLAP = "flap"
    TORSION = "torsion"


class NodalField(Enum):
    """Offset of a nodal value in the 6 DOFs of a node."""

    AXIAL = 0
    LAG = 1
    LAG_SLOPE = 2
    FLAP = 3
    FLAP_SLOPE = 4
    TORSION = 5


_CONSTRAINED_AT_ROOT = {
    RootBoundary.CLAMPED: tuple(NodalField),
    RootBoundary.HINGED: (NodalField.AXIAL, NodalField.LAG, NodalField.FLAP, NodalField.TORSION),
}


def element_dof_map(element_count: int) -> np.ndarray:
    """Global indices of the 15 element DOFs (eq 19 order) of each element: shape (element_count, 15)."""
    if element_count < 1:
        raise BeamModelError(f"a blade needs at least one element, got {element_count}")
    left = DOFS_PER_ELEMENT_STRIDE * np.arange(element_count)[:, None]
    right = left + DOFS_PER_ELEMENT_STRIDE
    interior = left + NODE_DOF_COUNT
    a, v, vs, w, ws, t = (f.value for f in NodalField)
    return np.hstack(
        [
            left + a, interior + 0, interior + 1, right + a,
            left + v, left + vs, right + v, right + vs,
            left + w, left + ws, right + w, right + ws,
            left + t, interior + 2, right + t,
        ]
    )


def blade_mesh(root_radius: float, tip_radius: float, element_count: int,
               interior_nodes: tuple[float, ...] = ()) -> np.ndarray:
    """Node radii [m] of ``element_count`` elements from ``root_radius`` to ``tip_radius``, with a node at each of
    ``interior_nodes`` (e.g. the pitch bearing); elements are shared among the segments in proportion to their
    lengths (at least one each) and are uniform within a segment."""
    if not tip_radius > root_radius >= 0.0:
        raise BeamModelError(
            f"the blade must run outwards from a root radius >= 0: root {root_radius} m, tip {tip_radius} m"
        )
    edges = np.unique(np.concatenate([[root_radius], [r for r in interior_nodes if root_radius < r < tip_radius],
                                      [tip_radius]]))
    segments = edges.size - 1
    if element_count < segments:
        raise BeamModelError(f"{element_count} elements cannot place nodes at {segments - 1} interior stations")
    lengths = np.diff(edges)
    counts = np.maximum(1, np.round(element_count * lengths / lengths.sum()).astype(int))
    while counts.sum() != element_count:
        share = counts / lengths
        if counts.sum() > element_count:
            candidates = np.flatnonzero(counts > 1)
            counts[candidates[np.argmax(share[candidates])]] -= 1
        else:
            counts[np.argmin(share)] += 1
    nodes = [np.linspace(a, b, n + 1)[:-1] for a, b, n in zip(edges[:-1], edges[1:], counts)]
    return np.concatenate(nodes + [[tip_radius]])


@dataclass(frozen=True, eq=False)
class RotatingBeamModel:
    """Assembled linear structural matrices of a rotating blade on all 9 N + 6 DOFs (SI), and its constraints.

    Matrices as in ``sim.structure.beam_element.RotatingBeamElementMatrices``, with the control-system spring (if any) in
    ``elastic_stiffness``; ``free_dofs`` are the unconstrained DOFs; ``element_has_torsion`` False on the elements
    inboard of a pitch bearing held by a control-system spring (their phi is zero).
    """

    node_radius: np.ndarray
    element_dofs: np.ndarray
    free_dofs: np.ndarray
    root_boundary: RootBoundary
    rotational_speed: float
    element_has_torsion: np.ndarray  # (elements,) bool: the element carries the torsion field phi
    elastic_stiffness: np.ndarray
    tension_stiffness: np.ndarray
    centrifugal_softening_stiffness: np.ndarray
    propeller_moment_stiffness: np.ndarray
    mass_centre_offset_stiffness: np.ndarray
    tension_centre_offset_stiffness: np.ndarray
    mass: np.ndarray
    coriolis: np.ndarray
    centrifugal_axial_load: np.ndarray
    propeller_moment_load: np.ndarray
    mass_centre_offset_load: np.ndarray
    tension_centre_offset_load: np.ndarray

    @property
    def dof_count(self) -> int:
        return self.mass.shape[0]

    @property
    def element_count(self) -> int:
        return self.element_dofs.shape[0]

    @property
    def stiffness(self) -> np.ndarray:
        """The total stiffness K: all the stiffness parts, offsets included."""
        return (self.elastic_stiffness + self.tension_stiffness + self.centrifugal_softening_stiffness
                + self.propeller_moment_stiffness + self.mass_centre_offset_stiffness
                + self.tension_centre_offset_stiffness)

    @property
    def load(self) -> np.ndarray:
        """The total steady load F: all the load parts, offsets included."""
        return (self.centrifugal_axial_load + self.propeller_moment_load + self.mass_centre_offset_load
                + self.tension_centre_offset_load)

    def node_dof(self, node: int, field: NodalField) -> int:
        """Global index of ``field`` at ``node`` (0 = root, -1 = tip)."""
        node = range(self.node_radius.size)[node]
        return DOFS_PER_ELEMENT_STRIDE * node + field.value

    def node_values(self, vector: np.ndarray, field: NodalField) -> np.ndarray:
        """Values of ``field`` at every node from a full DOF ``vector`` (root first)."""
        return np.asarray(vector)[DOFS_PER_ELEMENT_STRIDE * np.arange(self.node_radius.size) + field.value]

    def field_dofs(self, kind: ModeKind) -> np.ndarray:
        """All global DOFs of one displacement field (axial, lag, flap or torsion), node and interior values."""
        block = {ModeKind.AXIAL: AXIAL_DOFS, ModeKind.LAG: LAG_DOFS, ModeKind.FLAP: FLAP_DOFS,
                 ModeKind.TORSION: TORSION_DOFS}[kind]
        return np.unique(self.element_dofs[:, block])

    def reduced(self, matrix: np.ndarray) -> np.ndarray:
        """``matrix`` (or vector) restricted to the free DOFs."""
        free = self.free_dofs
        return matrix[np.ix_(free, free)] if matrix.ndim == 2 else matrix[free]

    def expand(self, reduced_vector: np.ndarray) -> np.ndarray:
        """A full DOF vector (zeros at the constrained DOFs) from values on the free DOFs (last axis)."""
        reduced_vector = np.asarray(reduced_vector)
        full = np.zeros(reduced_vector.shape[:-1] + (self.dof_count,), dtype=reduced_vector.dtype)
        full[..., self.free_dofs] = reduced_vector
        return full


def assemble_rotating_beam(
    properties: SpanwiseSectionProperties,
    control_pitch: ControlPitch,
    rotational_speed: float,
    node_radius: np.ndarray,
    root_boundary: RootBoundary,
    quadrature_points: int = DEFAULT_QUADRATURE_POINTS,
) -> RotatingBeamModel:
    """Assemble the elements between consecutive ``node_radius`` [m] (root first) of a blade rotating at
    ``rotational_speed`` [rad/s] with total pitch theta1 = pretwist + ``control_pitch``, constrained at the root; with
    the control-system spring of ``control_pitch`` (a node at the pitch bearing, inboard of the tip), the torsion held
    at the bearing by U_c = K_c phi_bearing^2 / 2 and none inboard of it."""
    node_radius = np.asarray(node_radius, float)
    if node_radius.ndim != 1 or node_radius.size < 2 or np.any(np.diff(node_radius) <= 0.0):
        raise BeamModelError("node radii must be a strictly increasing list of at least two radii [m]")
    if not math.isfinite(rotational_speed) or rotational_speed < 0.0:
        raise BeamModelError(f"rotational speed must be finite and >= 0 rad/s, got {rotational_speed}")
    if abs(node_radius[-1] - properties.tip_radius) > 1e-9 * properties.tip_radius:
        raise BeamModelError(
            f"the last node ({node_radius[-1]:.6g} m) must be the tip of the section data "
            f"({properties.tip_radius:.6g} m): the centrifugal tension vanishes there"
        )
    element_count = node_radius.size - 1
    elements = rotating_beam_element_matrices(
        node_radius[:-1], np.diff(node_radius), properties, control_pitch, rotational_speed, quadrature_points
    )
    dofs = element_dof_map(element_count)
    size = DOFS_PER_ELEMENT_STRIDE * element_count + NODE_DOF_COUNT
    rows = np.repeat(dofs[:, :, None], ELEMENT_DOF_COUNT, axis=2)
    cols = np.repeat(dofs[:, None, :], ELEMENT_DOF_COUNT, axis=1)

    def matrix(element_matrices: np.ndarray) -> np.ndarray:
        full = np.zeros((size, size))
        np.add.at(full, (rows, cols), element_matrices)
        full.flags.writeable = False
        return full

    def vector(element_vectors: np.ndarray) -> np.ndarray:
        full = np.zeros(size)
        np.add.at(full, dofs, element_vectors)
        full.flags.writeable = False
        return full

    has_torsion = control_pitch.element_has_torsion(node_radius[:-1], node_radius[1:])
    elastic_stiffness = matrix(elements.elastic_stiffness)
    constrained = [f.value for f in _CONSTRAINED_AT_ROOT[root_boundary]]
    if control_pitch.has_control_system_spring:
        bearing = control_pitch.pitch_bearing_radius
        at_bearing = np.flatnonzero(np.abs(node_radius[:-1] - bearing) <= 1e-12 * max(1.0, node_radius[-1]))
        if at_bearing.size != 1:
            raise BeamModelError(
                f"the control-system spring sits at the pitch bearing ({bearing:.6g} m), which must be a node of the "
                f"mesh inboard of the tip; nodes at {', '.join(f'{r:.6g}' for r in node_radius)} m"
            )
        inboard_torsion = np.setdiff1d(dofs[~has_torsion][:, TORSION_DOFS], dofs[has_torsion][:, TORSION_DOFS])
        constrained = [d for d in constrained if d != NodalField.TORSION.value] + list(inboard_torsion)
        spring_dof = DOFS_PER_ELEMENT_STRIDE * int(at_bearing[0]) + NodalField.TORSION.value
        elastic_stiffness = elastic_stiffness.copy()
        elastic_stiffness[spring_dof, spring_dof] += control_pitch.control_system_stiffness
        elastic_stiffness.flags.writeable = False
    free = np.setdiff1d(np.arange(size), constrained)
    free.flags.writeable = False
    node_radius = node_radius.copy()
    node_radius.flags.writeable = False
    return RotatingBeamModel(
        node_radius=node_radius,
        element_dofs=dofs,
        free_dofs=free,
        root_boundary=root_boundary,
        rotational_speed=float(rotational_speed),
        element_has_torsion=_frozen_copy(has_torsion),
        elastic_stiffness=elastic_stiffness,
        tension_stiffness=matrix(elements.tension_stiffness),
        centrifugal_softening_stiffness=matrix(elements.centrifugal_softening_stiffness),
        propeller_moment_stiffness=matrix(elements.propeller_moment_stiffness),
        mass_centre_offset_stiffness=matrix(elements.mass_centre_offset_stiffness),
        tension_centre_offset_stiffness=matrix(elements.tension_centre_offset_stiffness),
        mass=matrix(elements.mass),
        coriolis=matrix(elements.coriolis),
        centrifugal_axial_load=vector(elements.centrifugal_axial_load),
        propeller_moment_load=vector(elements.propeller_moment_load),
        mass_centre_offset_load=vector(elements.mass_centre_offset_load),
        tension_centre_offset_load=vector(elements.tension_centre_offset_load),
    )


def _frozen_copy(array: np.ndarray) -> np.ndarray:
    array = np.array(array)
    array.flags.writeable = False
    return array


def static_deflection(model: RotatingBeamModel, load: np.ndarray, stiffness: np.ndarray | None = None) -> np.ndarray:
    """Solve K q = F on the free DOFs for a full-size ``load`` [N, N m]; returns the full DOF vector.

    ``stiffness`` defaults to the total stiffness of the model (pass a part, e.g. ``model.elastic_stiffness``, to
    isolate a term).
    """
    stiffness = model.stiffness if stiffness is None else stiffness
    with warnings.catch_warnings():
        warnings.simplefilter("error", LinAlgWarning)
        try:
            solution = solve(model.reduced(stiffness), model.reduced(np.asarray(load, float)), assume_a="sym")
        except (np.linalg.LinAlgError, LinAlgWarning):
            raise BeamModelError(
                "the blade stiffness matrix is singular: a hinged root leaves the rigid flap and lag rotations "
                "without stiffness (flap at zero rotor speed, lag for hinges on the rotation axis); clamp the root "
                "or move the hinges outboard"
            ) from None
    return model.expand(solution)


_KINDS = (ModeKind.AXIAL, ModeKind.LAG, ModeKind.FLAP, ModeKind.TORSION)


@dataclass(frozen=True, eq=False)
class BladeModes:
    """Lowest natural modes of a rotating blade, ascending.

    ``frequency_squared`` omega^2 [rad^2/s^2] (a negative value is a statically divergent mode); ``frequency``
    sign(omega^2) sqrt|omega^2| [rad/s]; ``shapes`` (modes, DOFs) mass-normalised full DOF vectors;
    ``energy_fractions`` (modes, 4) kinetic energy fractions in axial, lag, flap, torsion; ``kinds`` the dominant one.
    """

    frequency_squared: np.ndarray
    frequency: np.ndarray
    shapes: np.ndarray
    energy_fractions: np.ndarray
    kinds: tuple[ModeKind, ...]
    rotational_speed: float

    @property
    def frequency_per_rev(self) -> np.ndarray:
        """omega / Omega."""
        if self.rotational_speed <= 0.0:
            raise BeamModelError("frequencies per rev are undefined for a non-rotating beam (Omega = 0)")
        return self.frequency / self.rotational_speed

    def indices_of(self, kind: ModeKind) -> np.ndarray:
        """Indices of the modes classified ``kind``, ascending in frequency."""
        return np.array([i for i, k in enumerate(self.kinds) if k is kind], dtype=int)

    def frequencies_of(self, kind: ModeKind) -> np.ndarray:
        """Frequencies [rad/s] of the modes classified ``kind``, ascending."""
        return self.frequency[self.indices_of(kind)]


def _lowest_eigenpairs(
    stiffness: np.ndarray, mass: np.ndarray, count: int, shift: float
) -> tuple[np.ndarray, np.ndarray]:
    """Lowest ``count`` eigenpairs of K x = omega^2 M x, by shift and invert when K + shift M is positive definite.

    The low modes are the largest mu = 1 / (omega^2 + shift) of M x = mu (K + shift M) x. LAPACK's eigh(K, M) gives
    every eigenvalue to an absolute error of about eps |omega^2_max|, which for fine Hermite meshes (stiffness
    condition growing as N^4) spoils the lowest frequencies already at ~1e-8 relative for N = 64; the inverted
    problem gives them to about eps relative to themselves. Falls back to eigh(K, M) when K + shift M is not
    positive definite (a statically divergent blade).
    """
    size = stiffness.shape[0]
    try:
        inverse, vectors = eigh(mass, stiffness + shift * mass, subset_by_index=(size - count, size - 1))
    except np.linalg.LinAlgError:
        return eigh(stiffness, mass, subset_by_index=(0, count - 1))
    if np.any(inverse <= 0.0):
        return eigh(stiffness, mass, subset_by_index=(0, count - 1))
    values = 1.0 / inverse[::-1] - shift
    vectors = vectors[:, ::-1]
    return values, vectors / np.sqrt(np.einsum("im,ij,jm->m", vectors, mass, vectors))


def natural_modes(model: RotatingBeamModel, mode_count: int) -> BladeModes:
    """The lowest ``mode_count`` modes of K x = omega^2 M x on the free DOFs (Coriolis coupling not included).

    Solved by shift and invert (see ``_lowest_eigenpairs``) with the shift Omega^2, which makes K + Omega^2 M
    positive definite for every blade that is not statically divergent, also with a hinged root (rigid lag mode at
    omega = 0); a non-rotating beam is inverted unshifted. Shapes are mass-normalised, x^T M x = 1.
    """
    size = model.free_dofs.size
    if not 1 <= mode_count <= size:
        raise BeamModelError(f"mode_count must be between 1 and {size} for this mesh, got {mode_count}")
    values, vectors = _lowest_eigenpairs(model.reduced(model.stiffness), model.reduced(model.mass), mode_count,
                                         model.rotational_speed**2)
    shapes = model.expand(vectors.T)
    energies = np.stack(
        [np.einsum("mi,ij,mj->m", shapes[:, d], model.mass[np.ix_(d, d)], shapes[:, d])
         for d in (model.field_dofs(kind) for kind in _KINDS)],
        axis=1,
    )
    fractions = energies / energies.sum(axis=1, keepdims=True)
    kinds = tuple(_KINDS[i] for i in np.argmax(fractions, axis=1))
    return BladeModes(
        frequency_squared=values,
        frequency=np.sign(values) * np.sqrt(np.abs(values)),
        shapes=shapes,
        energy_fractions=fractions,
        kinds=kinds,
        rotational_speed=model.rotational_speed,
    )


@dataclass(frozen=True, eq=False)
class CollectiveFrequencyTable:
    """Rotating blade frequencies versus collective pitch (per rev).

    ``collective`` [rad]; ``lag_frequency_per_rev``, ``flap_frequency_per_rev``, ``torsion_frequency_per_rev``: the
    lowest mode of each kind (NaN if none among the computed modes); ``mode_frequency_per_rev`` (collectives, modes)
    and ``mode_kinds`` all computed modes; ``lag_energy_fraction_of_lag_mode`` how much of the "lag" mode is lag.
    """

    collective: np.ndarray
    lag_frequency_per_rev: np.ndarray
    flap_frequency_per_rev: np.ndarray
    torsion_frequency_per_rev: np.ndarray
    mode_frequency_per_rev: np.ndarray
    mode_kinds: tuple[tuple[ModeKind, ...], ...]
    lag_energy_fraction_of_lag_mode: np.ndarray

    @property
    def collective_deg(self) -> np.ndarray:
        return np.degrees(self.collective)


def frequencies_versus_collective(
    properties: SpanwiseSectionProperties,
    collectives: np.ndarray,
    rotational_speed: float,
    node_radius: np.ndarray,
    pitch_bearing_radius: float,
    root_boundary: RootBoundary,
    mode_count: int,
    control_system_stiffness: float | None = None,
) -> CollectiveFrequencyTable:
    """First lag, flap and torsion frequencies per rev for each collective pitch [rad] (applied outboard of
    ``pitch_bearing_radius`` [m]) of the blade ``properties`` on the mesh ``node_radius``; the torsion held through the
    root, or by the control-system spring ``control_system_stiffness`` [N m/rad] at the bearing (``ControlPitch``)."""
    if rotational_speed <= 0.0:
        raise BeamModelError("frequencies per rev need a positive rotational speed")
    collectives = np.atleast_1d(np.asarray(collectives, float))

    def first(modes: BladeModes, kind: ModeKind) -> tuple[float, int]:
        index = modes.indices_of(kind)
        return (modes.frequency_per_rev[index[0]], index[0]) if index.size else (math.nan, -1)

    lag, flap, torsion, fraction, frequencies, kinds = [], [], [], [], [], []
    for collective in collectives:
        model = assemble_rotating_beam(properties, ControlPitch(float(collective), pitch_bearing_radius,
                                                                control_system_stiffness),
                                       rotational_speed, node_radius, root_boundary)
        modes = natural_modes(model, mode_count)
        lag_frequency, lag_index = first(modes, ModeKind.LAG)
        lag.append(lag_frequency)
        flap.append(first(modes, ModeKind.FLAP)[0])
        torsion.append(first(modes, ModeKind.TORSION)[0])
        fraction.append(modes.energy_fractions[lag_index, 1] if lag_index >= 0 else math.nan)
        frequencies.append(modes.frequency_per_rev)
        kinds.append(modes.kinds)
    return CollectiveFrequencyTable(
        collective=collectives,
        lag_frequency_per_rev=np.array(lag),
        flap_frequency_per_rev=np.array(flap),
        torsion_frequency_per_rev=np.array(torsion),
        mode_frequency_per_rev=np.array(frequencies),
        mode_kinds=tuple(kinds),
        lag_energy_fraction_of_lag_mode=np.array(fraction),
    )


def xv15_section_properties(parameters: SystemParameters) -> SpanwiseSectionProperties:
    """Blade section properties of the (scaled) section table of ``parameters`` (``blade.section_table``, XV-15 deck
    format), SI.

    From the table: m, EI_flap, EI_lag, GJ, twist; the bending stiffnesses times the square of
    ``rotor.lag_frequency_factor`` (paper V.B: the elastic blade's lag frequency is raised by "increasing the blade
    stiffnesses by a factor of f^2"; read as the flap and lag bending stiffnesses, which set the coupled lag mode). Pretwist is taken relative to 0.75 R
    (``COLLECTIVE_REFERENCE_RADIUS_FRACTION``) so that the collective is the pitch at 0.75 R (as in
    ``sim.system.rigid_blade_model``). Not in the table, from ``elastic_blade``: I_c = m k_m^2 with k_m =
    ``mass_radius_of_gyration``, I_t = ``thicknesswise_mass_moment_fraction`` I_c, EA = ``axial_stiffness``
    (uniform). The chordwise offset of the quarter chord is not used by the structural matrices. The mass-centre and
    tension-centre offsets are ``blade.mass_centre_forward_of_elastic_axis`` and
    ``blade.tension_centre_forward_of_elastic_axis`` (uniform; zero in the baseline: the deck gives neither).
    """
    table = parameters.blade.section_table
    elastic = parameters.elastic_blade
    radius = table.radius_fraction * parameters.rotor.radius
    reference_twist = float(table.interpolate("twist", np.array([COLLECTIVE_REFERENCE_RADIUS_FRACTION]))[0])
    chordwise = table.mass_per_length * elastic.mass_radius_of_gyration**2
    return SpanwiseSectionProperties(
        radius=radius,
        mass_per_length=table.mass_per_length,
        flap_bending_stiffness=table.flap_bending_stiffness * parameters.rotor.lag_frequency_factor**2,
        lag_bending_stiffness=table.lag_bending_stiffness * parameters.rotor.lag_frequency_factor**2,
        torsional_stiffness=table.torsional_stiffness,
        axial_stiffness=np.full(radius.size, elastic.axial_stiffness),
        chordwise_mass_moment=chordwise,
        thicknesswise_mass_moment=elastic.thicknesswise_mass_moment_fraction * chordwise,
        pretwist=table.twist - reference_twist,
        mass_centre_offset=np.full(radius.size, parameters.blade.mass_centre_forward_of_elastic_axis),
        tension_centre_offset=np.full(radius.size, parameters.blade.tension_centre_forward_of_elastic_axis),
    )


def pitch_bearing_radius(parameters: SystemParameters) -> float:
    """Radius of the pitch bearing [m]: ``elastic_blade.pitch_bearing_radius_fraction`` R."""
    return parameters.elastic_blade.pitch_bearing_radius_fraction * parameters.rotor.radius


def control_system_stiffness(parameters: SystemParameters) -> float | None:
    """K_c [N m/rad] of the control-system spring at the pitch bearing, or None when the blade is held in torsion
    through the yoke from the root (``elastic_blade.torsion_restraint``)."""
    elastic = parameters.elastic_blade
    return elastic.control_system_stiffness if elastic.has_control_system_spring else None


def blade_control_pitch(parameters: SystemParameters, collective: float) -> ControlPitch:
    """The collective ``collective`` [rad] (at 0.75 R) applied at the pitch bearing of ``parameters``, with its
    torsion restraint (``control_system_stiffness``)."""
    return ControlPitch(float(collective), pitch_bearing_radius(parameters), control_system_stiffness(parameters))


def xv15_blade_mesh(parameters: SystemParameters, element_count: int) -> np.ndarray:
    """Node radii [m] for the blade of ``parameters`` clamped at the first section-table station, with a node at the
    pitch bearing."""
    radius = parameters.rotor.radius
    table = parameters.blade.section_table
    return blade_mesh(float(table.radius_fraction[0] * radius), float(table.radius_fraction[-1] * radius),
                      element_count, (pitch_bearing_radius(parameters),))


def xv15_frequencies_versus_collective(
    parameters: SystemParameters, collectives: np.ndarray, element_count: int, mode_count: int = 8
) -> CollectiveFrequencyTable:
    """Rotating (Omega = ``rotor.rotational_speed``) in-vacuo frequencies of the blade of ``parameters``,
    cantilevered at the first section-table station, versus collective at 0.75 R [rad] applied outboard of the pitch
    bearing (``elastic_blade.pitch_bearing_radius_fraction``): the structural flap-lag coupling of eq 13 as the
    principal axes turn with pitch; torsion restrained as ``elastic_blade.torsion_restraint`` says."""
    return frequencies_versus_collective(
        xv15_section_properties(parameters),
        collectives,
        parameters.rotor.rotational_speed,
        xv15_blade_mesh(parameters, element_count),
        pitch_bearing_radius(parameters),
        RootBoundary.CLAMPED,
        mode_count,
        control_system_stiffness(parameters),
    )
