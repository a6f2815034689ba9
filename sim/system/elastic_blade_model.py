"""The elastic-blade model (paper II.C): two-bladed teetering rotor of elastic blades on the pylon and wing, as one
nonlinear residual with the contract of every model, ``sim.system.models.ProprotorModel``.

Coordinates (``sim.system.dofs.elastic_blade_layout``): the six wing-tip DOFs, ``rotor_azimuth``, ``teeter`` beta_T, then
per blade m its modal coordinates ``mode_<k>_<m>`` eta_k (k = 1 .. mode_count).

Blade structure. Each blade is the 15-DOF rotating-beam FE of ``sim.structure.rotating_beam`` (section table in the XV-15 deck
format with the section data of ``elastic_blade``, ``xv15_section_properties``, ``xv15_blade_mesh``: clamped at the
first table station, which is the rotor centre for the baseline deck; collective applied outboard of the pitch bearing
``elastic_blade.pitch_bearing_radius_fraction``). Torsion restraint (``elastic_blade.torsion_restraint``): through the
yoke from the root, or held at the pitch bearing by the control-system spring K_c, the yoke inboard not pitching
(``ControlPitch``: no torsion field inboard of the bearing, in the FE and in every sampling of phi here; the spring's
strain energy K_c phi_b^2 / 2 is part of the FE's elastic stiffness, so of the modal stiffness ``stiffness_at`` and of
the residual's strain energy). Its modes are computed at a reference
collective ``modal_collective`` from K_s = K_elastic + K_tension + K_propeller (+ the offsets' K) and the mass M,
mass-normalised (Phi^T M Phi = I; their axial DOFs dropped); by default three mainly flap-lag and two mainly torsion
modes (paper IV). They are a Ritz basis: a model at another collective keeps them (``with_operating_point``) with the modal structural stiffness
Phi^T (K_elastic + K_propeller)(theta) Phi of that collective (``BladeModalBasis.stiffness_at``, exact); tension
stiffening, centrifugal softening and Coriolis terms come out of the kinematics (position vector with foreshortening,
and jets).

Sign conventions (checked against ``sim.structure.beam_element``): the FE's lag v is in the rotor plane positive towards the
leading edge (direction of rotation) = blade y axis of ``sim.system.frames``; flap w normal to the rotor plane positive
towards the thrust side = blade z; torsion phi nose up = the section pitch direction (about blade x, +y towards +z).
The axial FE displacement u is dropped (the lowest modes have u = 0: without the Coriolis matrix the linear FE
decouples extension); the foreshortening of the elastic axis is kept in the positions (below).

Kinematics. Mass points at Gauss points along x (4 per part of each element between deck stations, which
integrates m H_i H_j exactly, as the FE mass matrix does): r = r_hub + C_B(psi_m, beta_G(m)) (x, v(x), w(x)),
(v, w) = sum_k (Phi_v,k, Phi_w,k)(x) eta_k, with C_B the hub rotating frame turned by precone + beta_G about -y,
beta_G(m) = beta_T (-1)^m (eq 21). Hub motion, rotation, centrifugal softening -m Omega^2 v and Coriolis come out
of the jets of r. Partial velocities: dr/d eta_k = C_B (0, Phi_v,k, Phi_w,k); teeter: (-1)^m (-y_R) x (r - r_hub);
rotor azimuth: z_H x (r - r_hub); wing tip: the joint-axis formulas of ``sim.system.system_parts``. Q_i = sum m dx
(dr/dq_i) . rddot; the section torsional inertia enters as the linear modal mass Phi^T M_phi Phi (its coupling to the
hub's angular acceleration is neglected). Teeter spring and damper of eq 39 as in the rigid model (I_b = int m x^2 dx
of the elastic blade about the rotor centre); pitch-flap coupling theta += k_beta beta_G (eq 36).

Aerodynamics: ``SectionAerodynamics.section_loads_about_elastic_axis`` at the rigid model's stations (Gauss points
from the root cut-out); section pitch theta_0.75 + twist(r) - twist(0.75 R) + k_beta beta_G + phi(x); the air velocity
relative to the elastic axis is resolved in the deformed section frame, the chord and normal rows of the paper's
T_dc (eq 8, second order in the slopes, exact in the pitch); the pitch rate and acceleration are those of the blade
frame plus
k_beta beta_G' + phi'. Angle of attack at the three-quarter chord, lift at the quarter chord, which lies ahead of the
elastic axis by the deck's offset (``quarter_chord_aft_of_elastic_axis``, scaled with the chord), non-circulatory
lift and moment of thin-aerofoil theory about the elastic axis; the pitching moment is a couple about the deformed
section axis doing work on the torsion and the slopes of the blade modes and on the blade-frame rotations. Inertial
forces of the blade come from the modal inertia integrals (``_blade_inertial_forces``) - the same quadrature as the
mass points, summed once.

Moderate deflections (Hodges & Dowell 1974, eqs 13-15 of the paper): the blade points sit at (x + u, v, w) with the
foreshortening u = -1/2 int_0^x (v'^2 + w'^2) (zero axial strain), so the centrifugal stiffening (tension times
slopes) and the nonlinear Coriolis flap-lag coupling come out of the kinetic energy (``_foreshortening_inertial_loads``,
no tension stiffness is added by hand; at zero deflection it equals the FE's K_tension); the elastic torsion turns the
bending principal axes with the pitch, U_b(theta_1 + phi) (``_nonlinear_strain_energy``), which gives the classical
(EI_lag - EI_flap) bending-torsion terms about a deflected state. Both are verified against Lagrange's equations.

Modes about the deflected trim (paper III.B): ``sim.solvers.trim.trim_windmill`` trims in the undeformed modes, then
recomputes the modes of the tangent stiffness K_s + d2 DeltaU/dx2 about the trim's FE deflection
(``about_trim_deflection``) and trims again in them; ``modes_about_trim_deflection=False`` keeps the undeformed modes.
The foreshortening's own tangent terms (second order in the deflection) are not in that tangent stiffness.

Section offsets (blade.mass_centre_forward_of_elastic_axis e_g, blade.tension_centre_forward_of_elastic_axis e_A;
zero in the baseline, the deck gives neither). The section mass sits at its mass centre, r_g = r_e + C d with
d = e_g times the chord row of eq 8's T_dc (second order in the slopes), th = theta_1 + k_beta beta_G + phi
(``_mass_centre_offsets``):
the offset's inertial, centrifugal and Coriolis terms come out of the kinematics; the linear part keeps the section
inertia about the mass centre (I_c - m e_g^2, ``section_about_mass_centre``). The tension centre adds the strain
energy U_A = -int T e_A (v'' cos th + w'' sin th) with the steady centrifugal tension T (``tension_centre_energy``).
The propeller (tennis-racket) moment: its steady load and stiffness (the linear and quadratic terms of
Omega^2 (I_c cos^2 th + I_t sin^2 th)/2) are in the linear part (``BladeModalBasis.load_at``, ``stiffness_at``).

The aerodynamic stations sit on the foreshortened elastic axis too (their positions, velocities and partial
velocities).

Not modelled: axial blade motion, the trapeze effect, gravity. Blade structural damping: uniform modal
``blade.structural_damping_ratio``.

Mode labels: ``rotor_label_weights`` gives ``sim.solvers.mode_labels`` the rotor groups (first flap mode and teeter: beta0,
beta1; first lag mode: zeta0, zeta1; the higher modes: eta0, eta1).
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np

from sim.system import jets
from sim.structure.beam_element import centrifugal_tension, gauss_legendre_on_interval
from sim.structure.blade_fe_sampling import (
    COUPLING_QUADRATURE_POINTS,
    DEFAULT_ELEMENT_COUNT,
    MASS_QUADRATURE_POINTS,
    BladeQuadrature,
    blade_beam,
    sample_fields,
)
from sim.structure.blade_modal_basis import BladeModalBasis
from sim.structure.blade_strain_energy import bending_torsion_coupling, tension_centre_energy
from sim.caveats import Caveat
from sim.system.dofs import DofKind, DofLayout, blade_passage_symmetry, elastic_blade_layout, with_wing_nodes
from sim.errors import WhirlflutterError
from sim.system.finite_differences import difference_jacobians
from sim.system.frames import hub_rotating
from sim.parameters import HubType, SystemParameters
from sim.system.rigid_blade_model import (
    OperatingPoint,
    RotorLoads,
    SceneGeometry,
)
from sim.structure.rotating_beam import (
    ModeKind,
    pitch_bearing_radius,
    xv15_section_properties,
)
from sim.system.system_parts import (
    LayoutIndices,
    aerodynamic_stations,
    mach_limit_caveat,
    rigid_body_rotation_forces,
    section_aerodynamics,
    teeter_spring,
    wing_line,
    wing_planform,
    wing_parts,
    wing_tip_motion,
)
from sim.structure.wing_finite_elements import WingElementTerms

DEFAULT_MODE_COUNT = 5  # paper IV: five modes, three mainly flap-lag and two mainly torsion
DEFAULT_TORSION_MODE_COUNT = 2


def deformed_section_axes(cos: np.ndarray, sin: np.ndarray, lag_slope: np.ndarray, flap_slope: np.ndarray
                          ) -> tuple[np.ndarray, np.ndarray]:
    """Chord (eta) and normal (zeta) axes of the deformed section in blade-frame components (..., 3): the second and
    third rows of the paper's T_dc (eq 8, second order in the slopes v', w'), with C, S = ``cos``, ``sin`` of the
    total pitch th,
        eta  = (-v' C - w' S,  C (1 - v'^2/2) - v' w' S,  S (1 - w'^2/2)),
        zeta = ( v' S - w' C, -S (1 - v'^2/2) - v' w' C,  C (1 - w'^2/2)) = d eta / d th."""
    v1, w1 = lag_slope, flap_slope
    chord = np.stack([-v1 * cos - w1 * sin, cos * (1.0 - 0.5 * v1 * v1) - v1 * w1 * sin,
                      sin * (1.0 - 0.5 * w1 * w1)], axis=-1)
    normal = np.stack([v1 * sin - w1 * cos, -sin * (1.0 - 0.5 * v1 * v1) - v1 * w1 * cos,
                       cos * (1.0 - 0.5 * w1 * w1)], axis=-1)
    return chord, normal


def _same_blade_structure(first: SystemParameters, second: SystemParameters) -> bool:
    """True when the blade FE of both parameter sets is the same (section table, its offsets and the elastic-blade
    data, the lag frequency factor on its stiffnesses, radius, rotor speed)."""
    a, b = first.blade.section_table, second.blade.section_table
    names = ("radius_fraction", "mass_per_length", "flap_bending_stiffness", "lag_bending_stiffness",
             "torsional_stiffness", "twist")
    offsets = ("mass_centre_forward_of_elastic_axis", "tension_centre_forward_of_elastic_axis")
    return (first.rotor.radius == second.rotor.radius and first.rotor.rotational_speed == second.rotor.rotational_speed
            and first.rotor.lag_frequency_factor == second.rotor.lag_frequency_factor
            and first.elastic_blade == second.elastic_blade
            and all(getattr(first.blade, name) == getattr(second.blade, name) for name in offsets)
            and all(np.array_equal(getattr(a, name), getattr(b, name)) for name in names))


def quadratic_batch(matrices: np.ndarray, a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """a^T M b for batches of matrices (B, Nb, K, K) and vectors (B, Nb, K) -> (B, Nb, 1)."""
    return np.einsum("bmk,bmkl,bml->bm", a, matrices, b)[..., None]


class _SharedData:
    """Everything that does not depend on the operating point or on the blade modes."""

    def __init__(self, parameters: SystemParameters, layout: DofLayout, mode_count: int, torsion_mode_count: int,
                 element_count: int, wing_element_count: int | None):
        rotor = parameters.rotor
        if not 0 <= torsion_mode_count <= mode_count or mode_count < 1:
            raise WhirlflutterError(f"blade modes: {mode_count} in all with {torsion_mode_count} torsion modes is not "
                                    "possible; give at least one mode and at most as many torsion modes as modes")
        self.mode_count = mode_count
        self.torsion_mode_count = torsion_mode_count
        self.element_count = element_count
        self.layout_indices = LayoutIndices.of(layout)
        self.teeter_index = layout.index("teeter")
        nb = rotor.blade_count
        self.mode_indices = np.array(
            [[layout.index(f"mode_{k}_{m}") for k in range(1, mode_count + 1)] for m in range(1, nb + 1)]
        )
        self.teeter_sign = np.array([(-1.0) ** m for m in range(1, nb + 1)])  # beta_G(m) = beta_T (-1)^m
        n = layout.count
        self.flap_map = np.zeros((nb, n))  # rigid flap angle of each blade frame (without precone)
        self.flap_map[:, self.teeter_index] = self.teeter_sign
        # mass points: Gauss points on the parts of every element between deck stations and the pitch bearing
        beam = blade_beam(parameters, 0.0, element_count)
        section = xv15_section_properties(parameters)
        self.node_radius = beam.node_radius
        edges = np.unique(np.concatenate([
            beam.node_radius,
            section.radius[(section.radius > beam.node_radius[0]) & (section.radius < beam.node_radius[-1])],
            [pitch_bearing_radius(parameters)],
        ]))
        points, weights = gauss_legendre_on_interval(edges[:-1], edges[1:], MASS_QUADRATURE_POINTS)
        self.point_radius = points.ravel()
        self.point_mass = (weights * section.interpolate("mass_per_length", points)).ravel()  # m dx [kg]
        self.blade_mass = float(self.point_mass.sum())
        self.blade_first_moment = float(self.point_mass @ self.point_radius)
        self.blade_second_moment = float(self.point_mass @ self.point_radius**2)
        self.point_mass_centre_offset = section.interpolate("mass_centre_offset", points).ravel()
        self.has_mass_centre_offset = bool(np.any(self.point_mass_centre_offset != 0.0))
        # aerodynamic stations as in the rigid model (hinges at the centre)
        stations = aerodynamic_stations(parameters)
        self.station_radius, self.station_weight, self.station_twist = stations.radius, stations.weight, stations.twist
        table = parameters.blade.section_table
        # aerodynamic centre (quarter chord) ahead of the elastic axis: the table's value (a fraction of R of the blade
        # it describes) scaled with the chord of this blade, so the chordwise fraction is the table blade's
        self.station_centre_forward = (-table.interpolate("quarter_chord_aft_of_elastic_axis", self.station_radius / rotor.radius)
                                       * rotor.radius * parameters.blade_chord / parameters.elastic_blade.section_table_chord)
        element_edges = np.unique(np.concatenate([beam.node_radius, [pitch_bearing_radius(parameters)]]))
        coupling, coupling_weights = gauss_legendre_on_interval(element_edges[:-1], element_edges[1:],
                                                                COUPLING_QUADRATURE_POINTS)
        coupling, coupling_weights = coupling.ravel(), coupling_weights.ravel()
        self.quadrature = BladeQuadrature(
            edges, self.point_radius, weights.ravel(), self.point_mass, self.station_radius,
            coupling, coupling_weights,
            section.interpolate("flap_bending_stiffness", coupling),
            section.interpolate("lag_bending_stiffness", coupling),
            section.interpolate("pretwist", coupling),
            centrifugal_tension(section, self.point_radius, rotor.rotational_speed)
            * section.interpolate("tension_centre_offset", self.point_radius) * weights.ravel(),
            section.interpolate("pretwist", points).ravel(),
            (self.point_radius >= pitch_bearing_radius(parameters)).astype(float),
        )
        teeter = teeter_spring(rotor, self.blade_second_moment)
        self.teeter_stiffness, self.teeter_damping = teeter.stiffness, teeter.damping
        self.wing = wing_parts(parameters, nb * self.blade_mass, nb * self.blade_second_moment + rotor.hub_polar_inertia)
        self.wing_elements = (None if wing_element_count is None else
                              WingElementTerms.build(parameters, self.wing.lumped_mass, n, wing_element_count))
        self.aerodynamics = section_aerodynamics(parameters)
        self._parameters = parameters

    def basis_at(self, collective: float) -> BladeModalBasis:
        """The modes of the undeformed blade at ``collective``."""
        return BladeModalBasis.build(self._parameters, collective, self.mode_count, self.torsion_mode_count,
                                     self.element_count, self.quadrature)


class ElasticBladeModel:
    """Residual of the elastic-blade proprotor/pylon/wing system at one operating point (batched, vectorised)."""

    name = "elastic"

    def __init__(self, parameters: SystemParameters, operating_point: OperatingPoint, *, vacuum: bool = False,
                 mode_count: int = DEFAULT_MODE_COUNT, torsion_mode_count: int = DEFAULT_TORSION_MODE_COUNT,
                 element_count: int = DEFAULT_ELEMENT_COUNT,
                 blade_damping_ratio: float | None = None, modes_about_trim_deflection: bool = True,
                 wing_element_count: int | None = None,
                 _shared: _SharedData | None = None, _basis: BladeModalBasis | None = None):
        rotor = parameters.rotor
        self.modes_about_trim_deflection = modes_about_trim_deflection
        if rotor.hub is not HubType.TEETERING or rotor.blade_count != 2:
            raise WhirlflutterError("the elastic-blade model is for the two-bladed teetering rotor only")
        self.parameters = parameters
        self.operating_point = operating_point
        self.vacuum = vacuum
        self.blade_count = rotor.blade_count
        self.teetering = True
        self.mode_count = mode_count
        # modal structural damping of the blade modes: the configuration's blade.structural_damping_ratio unless given;
        # the argument itself is kept, so that a model with other parameters keeps a given value and otherwise follows
        # the configuration
        self._blade_damping_ratio_argument = blade_damping_ratio
        if blade_damping_ratio is None:
            blade_damping_ratio = parameters.blade.structural_damping_ratio
        self.blade_damping_ratio = blade_damping_ratio
        self.wing_element_count = wing_element_count
        self.layout: DofLayout = with_wing_nodes(elastic_blade_layout(rotor.blade_count, mode_count), wing_element_count)
        self.dimension = self.layout.count
        if _shared is None:
            _shared = _SharedData(parameters, self.layout, mode_count, torsion_mode_count, element_count,
                                  wing_element_count)
        self._shared = _shared
        self._basis = _basis if _basis is not None else _shared.basis_at(operating_point.collective)
        speed = parameters.flight_speed(operating_point.inflow_ratio)
        self.flight_speed = speed
        wing = _shared.wing
        aerodynamic_state = (0.0 if vacuum else speed, parameters.air_density,
                             float(_shared.aerodynamics.compressibility_factor(np.array(speed))))
        wing_aero_k, wing_aero_c = wing.wing.aerodynamic_matrices(*aerodynamic_state)
        n = self.dimension
        stiffness, damping, mass = np.zeros((n, n)), np.zeros((n, n)), np.zeros((n, n))
        load = np.zeros(n)
        stiffness[:6, :6] = wing.wing.stiffness + wing_aero_k
        damping[:6, :6] = wing.damping + wing_aero_c
        mass[:6, :6] = wing.wing.mass
        if _shared.wing_elements is not None:
            _shared.wing_elements.add_structure(mass, damping, stiffness)
            _shared.wing_elements.add_aerodynamics(damping, stiffness, *aerodynamic_state)
        teeter = _shared.teeter_index
        stiffness[teeter, teeter] = _shared.teeter_stiffness
        damping[teeter, teeter] = _shared.teeter_damping
        basis = self._basis
        self._coupling_pitch = basis.coupling_pitch_at(operating_point.collective)
        modal_damping = np.diag(2.0 * blade_damping_ratio * basis.frequency)
        for block in _shared.mode_indices:
            stiffness[np.ix_(block, block)] = basis.stiffness_at(operating_point.collective)
            load[block] = basis.load_at(operating_point.collective)
            damping[np.ix_(block, block)] = modal_damping
            mass[np.ix_(block, block)] = basis.torsion_mass
        self.linear_stiffness = stiffness
        self.linear_load = load  # steady propeller moment of the blade modes
        self.linear_damping = damping
        self.linear_mass = mass  # wing structure and the section torsional inertia of the blade modes

    # ------------------------------------------------------------------------------------------------ contract
    @property
    def modal_collective(self) -> float:
        """Collective [rad] at which the blade modes were computed."""
        return self._basis.collective

    @property
    def modal_basis(self) -> BladeModalBasis:
        return self._basis

    @property
    def options(self) -> tuple:
        """The constructor's choices beyond the parameters (they change the analyses: part of a cache key)."""
        return (("vacuum", self.vacuum), ("mode_count", self.mode_count),
                ("torsion_mode_count", self._shared.torsion_mode_count), ("element_count", self._shared.element_count),
                ("blade_damping_ratio", self.blade_damping_ratio),
                ("modes_about_trim_deflection", self.modes_about_trim_deflection),
                ("wing_element_count", self.wing_element_count))

    @property
    def analysed_parameters(self) -> SystemParameters:
        """The parameters that enter this model's analyses (part of a cache key): all of them."""
        return self.parameters

    def tracking_map(self) -> np.ndarray:
        """(m, n) map of a displacement perturbation to coordinates that mean the same at every operating point
        (used to follow modes from point to point, ``sim.solvers.mode_naming``): the wing tip, rotor azimuth and teeter
        coordinates (translations per rotor radius), and per blade its elastic flap and lag deflections (per rotor
        radius) and torsion at the aerodynamic stations, from this model's blade modes (which change with the trim
        deflection, so the modal coordinates themselves would not compare)."""
        n = self.dimension
        radius = self.parameters.rotor.radius
        basis, shared = self._basis, self._shared
        rigid = [i for i in range(n) if i not in set(shared.mode_indices.ravel())]
        rows = []
        for i in rigid:
            row = np.zeros(n)
            row[i] = 1.0 / radius if self.layout.dofs[i].unit == "m" else 1.0
            rows.append(row[None])
        for block in shared.mode_indices:
            for values, scale in ((basis.station_flap, radius), (basis.station_lag, radius), (basis.station_torsion, 1.0)):
                part = np.zeros((values.shape[0], n))
                part[:, block] = values / scale
                rows.append(part)
        return np.concatenate(rows, axis=0)

    def operating_point_caveats(self) -> tuple[Caveat, ...]:
        """Inputs held at the edge of their range at this operating point: the Mach correction at ``air.mach_limit``."""
        if self.vacuum:
            return ()
        mach = mach_limit_caveat(self.parameters, self.operating_point.inflow_ratio,
                                 self.operating_point.induced_velocity)
        return () if mach is None else (mach,)

    @property
    def wing_structure(self) -> tuple[np.ndarray, np.ndarray]:
        return self._shared.wing.lumped_mass, self._shared.wing.wing.stiffness

    @property
    def blade_flap_inertia_about_hinge(self) -> float:
        """int m x^2 dx of one blade about the rotor centre (the teeter axis)."""
        return self._shared.blade_second_moment

    def blade_passage_symmetry(self) -> np.ndarray:
        """The signed permutation of one blade passage (``sim.system.dofs.blade_passage_symmetry``): modal coordinates
        shift by one blade, teeter changes sign."""
        return blade_passage_symmetry(self.layout, self.blade_count)

    @property
    def trim_coordinates(self) -> tuple[int, ...]:
        kinds = (DofKind.TEETER, DofKind.BLADE_MODE)
        return tuple(i for i, d in enumerate(self.layout.dofs) if d.kind in kinds)

    def with_operating_point(self, operating_point: OperatingPoint) -> "ElasticBladeModel":
        """The same system at another operating point, in the same coordinates: the blade modes are kept (a Ritz
        basis) and the modal structural stiffness follows the new collective (``BladeModalBasis.stiffness_at``), so a
        state keeps its meaning when the collective changes (inflow ramps, trim iterations). New modes come only from
        a new model or from ``about_trim_deflection``."""
        basis = self._basis
        return ElasticBladeModel(self.parameters, operating_point, vacuum=self.vacuum, mode_count=self.mode_count,
                                 blade_damping_ratio=self._blade_damping_ratio_argument,
                                 modes_about_trim_deflection=self.modes_about_trim_deflection,
                                 wing_element_count=self.wing_element_count, _shared=self._shared, _basis=basis)

    def with_parameters(self, parameters: SystemParameters) -> "ElasticBladeModel":
        """The system with other parameters (a what-if change mid-run) in the same coordinates: the blade modes of
        this model are kept as a Ritz basis and every matrix is projected on them again with the new data (the
        modes themselves when the blade structure is unchanged), so a state keeps its physical meaning. Every
        constructor choice is kept (in vacuo, mode, torsion-mode and element counts, modes about the trim
        deflection, and a blade damping ratio given to the constructor; without one the damping is the new
        ``blade.structural_damping_ratio``)."""
        shared = _SharedData(parameters, self.layout, self.mode_count, self._shared.torsion_mode_count,
                             self._shared.element_count, self.wing_element_count)
        basis = self._basis
        if not _same_blade_structure(parameters, self.parameters):
            basis = BladeModalBasis.build(parameters, basis.collective, self.mode_count, shared.torsion_mode_count,
                                          shared.element_count, shared.quadrature, shapes=basis.shapes)
        return ElasticBladeModel(parameters, self.operating_point, vacuum=self.vacuum, mode_count=self.mode_count,
                                 blade_damping_ratio=self._blade_damping_ratio_argument,
                                 modes_about_trim_deflection=self.modes_about_trim_deflection,
                                 wing_element_count=self.wing_element_count, _shared=shared, _basis=basis)

    def with_wing_elements(self, wing_element_count: int | None) -> "ElasticBladeModel":
        """The same system with the wing in ``wing_element_count`` finite elements (None: condensed), every other
        constructor choice kept (fresh blade modes, as from the constructor)."""
        return ElasticBladeModel(self.parameters, self.operating_point, vacuum=self.vacuum, mode_count=self.mode_count,
                                 torsion_mode_count=self._shared.torsion_mode_count,
                                 element_count=self._shared.element_count,
                                 blade_damping_ratio=self._blade_damping_ratio_argument,
                                 modes_about_trim_deflection=self.modes_about_trim_deflection,
                                 wing_element_count=wing_element_count)

    def blade_deflection(self, displacement: np.ndarray) -> np.ndarray:
        """FE DOF vector of the blade deflection Phi eta, averaged over the blades (equal in axial trim)."""
        q = np.asarray(displacement, dtype=float)
        return (self._basis.shapes @ q[self._shared.mode_indices].T).mean(axis=1)

    def about_trim_deflection(self, displacement: np.ndarray) -> tuple["ElasticBladeModel", np.ndarray] | None:
        """The model with its blade modes recomputed about the deflected trim shape (paper III.B), and the trim state
        in the new modal coordinates; None when ``modes_about_trim_deflection`` is off or in vacuo.

        The FE deflection is x* = Phi eta*, averaged over the blades (equal in axial flight); the new modes are those of
        the tangent stiffness K_s + d2 DeltaU/dx2 (x*) (``_coupling_tangent_stiffness``) at the same collective, and
        each blade's deflection is carried over by the mass projection eta' = Phi'^T M x (exact when x lies in the new
        modal space, a least-squares fit otherwise)."""
        if not self.modes_about_trim_deflection or self.vacuum:
            return None
        shared, basis = self._shared, self._basis
        q = np.asarray(displacement, dtype=float)
        blade_deflections = basis.shapes @ q[shared.mode_indices].T  # (FE DOFs, Nb)
        deflected = BladeModalBasis.build(self.parameters, self.operating_point.collective, self.mode_count,
                                          shared.torsion_mode_count, shared.element_count, shared.quadrature,
                                          deflection=blade_deflections.mean(axis=1))
        mapped = q.copy()
        mapped[shared.mode_indices] = (deflected.shapes.T @ deflected.beam.mass @ blade_deflections).T
        model = ElasticBladeModel(self.parameters, self.operating_point, vacuum=self.vacuum, mode_count=self.mode_count,
                                  blade_damping_ratio=self._blade_damping_ratio_argument,
                                  modes_about_trim_deflection=True, wing_element_count=self.wing_element_count,
                                  _shared=shared, _basis=deflected)
        return model, mapped

    def with_collective(self, collective: float) -> "ElasticBladeModel":
        return self.with_operating_point(replace(self.operating_point, collective=collective))

    def rotor_label_weights(self) -> list[tuple[str, np.ndarray]]:
        """Kinetic-energy weights of the rotor label groups (``sim.solvers.mode_labels``) from the physical blade motion, not
        from the mode numbers: within the subspace of the two lowest bending modes (first flap and first lag, which
        exchange character where their frequencies veer as the collective turns the principal axes), beta0 / beta1
        weigh the flap kinetic energy int m w^2 dx and zeta0 / zeta1 the lag kinetic energy int m v^2 dx (collective
        / differential multiblade parts; beta1 also holds the teeter, N_b I_b Omega^2); eta0 / eta1 weigh the higher
        blade modes (torsion, second flap and lag ...). The weights are continuous across the veering because that
        subspace is. The teeter and the differential flap modes are not orthogonal coordinates (both hold x beta-like
        motion), so beta1 may name a higher teeter-flap mode; the wing modes are unambiguous."""
        n = self.dimension
        nb = self.blade_count
        omega2 = self.parameters.rotor.rotational_speed**2
        mean = np.full((nb, nb), 1.0 / nb)
        basis = self._basis
        k = self.mode_count
        products = basis.product_moment.reshape(k, k, 3, 3)
        bending = [i for i, kind in enumerate(basis.kinds) if kind is not ModeKind.TORSION][:2]
        higher = [i for i in range(k) if i not in bending]
        low = len(bending)
        # per blade m, z_m = (x-like teeter flap beta_T (-1)^m, eta_m of the two lowest bending modes): flap
        # displacement w_m(x) = x beta_T (-1)^m + Phi_w eta_m, lag v_m(x) = Phi_v eta_m; Gram matrices of int m w^2 dx
        # and int m v^2 dx in z_m (the teeter-flap cross terms make the flap energy physical: a teeter motion undone
        # by the elastic flap is no flap motion)
        flap_gram = np.zeros((low + 1, low + 1))
        flap_gram[0, 0] = self._shared.blade_second_moment
        flap_gram[0, 1:] = flap_gram[1:, 0] = basis.radial_moment[2, bending]
        flap_gram[1:, 1:] = products[np.ix_(bending, bending)][..., 2, 2]
        lag_gram = np.zeros((low + 1, low + 1))
        lag_gram[1:, 1:] = products[np.ix_(bending, bending)][..., 1, 1]
        to_z = np.zeros((nb, low + 1, n))
        for m in range(nb):
            to_z[m, 0, self._shared.teeter_index] = self._shared.teeter_sign[m]
            to_z[m, 1:, self._shared.mode_indices[m, bending]] = np.eye(low)
        to_z = to_z.reshape(nb * (low + 1), n)
        higher_to_q = np.zeros((nb * len(higher), n))
        for m in range(nb):
            for j, mode in enumerate(higher):
                higher_to_q[m * len(higher) + j, self._shared.mode_indices[m, mode]] = 1.0
        groups = []
        for label, gram, block in (
            ("beta0", flap_gram, mean), ("beta1", flap_gram, np.eye(nb) - mean),
            ("zeta0", lag_gram, mean), ("zeta1", lag_gram, np.eye(nb) - mean),
        ):
            groups.append((label, nb * omega2 * to_z.T @ np.kron(block, gram) @ to_z))
        for label, block in (("eta0", mean), ("eta1", np.eye(nb) - mean)):
            groups.append((label, nb * omega2 * higher_to_q.T @ np.kron(block, np.eye(len(higher))) @ higher_to_q))
        return groups

    # ------------------------------------------------------------------------------------------------ residual
    def jacobians(self, time, displacement, velocity, acceleration):
        """K = dR/dq, C = dR/dqdot, M = dR/dqddot by the one finite-difference rule (``sim.system.finite_differences``):
        each (n, n) for one state, (batch, n, n) for inputs (batch, n); ``time`` a scalar or (batch,)."""
        q = np.asarray(displacement, dtype=float)
        single = q.ndim == 1
        q = np.atleast_2d(q)
        t = np.broadcast_to(np.asarray(time, dtype=float), (q.shape[0],))
        scales = np.array([self.parameters.rotor.radius if dof.unit == "m" else 1.0 for dof in self.layout.dofs])
        stiffness, damping, mass, _ = difference_jacobians(
            self.residual, t, q, np.broadcast_to(velocity, q.shape), np.broadcast_to(acceleration, q.shape),
            scales=scales, rate_scales=scales * self.parameters.rotor.rotational_speed)
        return (stiffness[0], damping[0], mass[0]) if single else (stiffness, damping, mass)

    @property
    def residual_evaluations_per_jacobian(self) -> int:
        """5 n + 1 residual rows per state (``sim.system.finite_differences``)."""
        return 5 * self.dimension + 1

    def residual(self, time, displacement, velocity, acceleration) -> np.ndarray:
        """R(t, q, qdot, qddot) [N, N m or N m^(1/2) kg^(-1/2) per coordinate]; inputs (n,) or (batch, n)."""
        q = np.asarray(displacement, dtype=float)
        single = q.ndim == 1
        q = np.atleast_2d(q)
        qd = np.atleast_2d(np.asarray(velocity, dtype=float))
        qdd = np.atleast_2d(np.asarray(acceleration, dtype=float))
        t = np.broadcast_to(np.asarray(time, dtype=float), (q.shape[0],))
        kin = self._kinematics(t, q, qd, qdd)
        result = self._inertial_forces(kin)
        if not self.vacuum:
            result = result - self._aerodynamic_forces(kin)[0]
        result = (result + q @ self.linear_stiffness.T + qd @ self.linear_damping.T + qdd @ self.linear_mass.T
                  - self.linear_load)
        result[:, self._shared.mode_indices] += self._nonlinear_strain_energy(kin.eta[0])[1]
        return result[0] if single else result

    def _nonlinear_strain_energy(self, eta: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """The blade strain energy beyond the linear part, in the modal coordinates eta (B, Nb, K): the
        bending-torsion coupling DeltaU (``bending_torsion_coupling``) plus the tension-centre energy U_A
        (``tension_centre_energy``), both exact in phi; energy (B,) and forces (B, Nb, K)."""
        basis, quadrature = self._basis, self._shared.quadrature
        energy, forces = bending_torsion_coupling(
            eta, basis.coupling_lag_curvature, basis.coupling_flap_curvature, basis.coupling_torsion,
            self._coupling_pitch, quadrature)
        if quadrature.has_tension_centre_offset:
            tension, tension_forces = tension_centre_energy(
                eta, basis.point_lag_curvature, basis.point_flap_curvature, basis.point_torsion,
                quadrature.point_pitch(self.operating_point.collective), quadrature.point_tension_moment)
            energy, forces = energy + tension, forces + tension_forces
        return energy.sum(axis=-1), forces

    def _kinematics(self, t, q, qd, qdd) -> "_Kinematics":
        shared = self._shared
        index = shared.layout_indices
        params = self.parameters
        rotor = params.rotor
        omega = rotor.rotational_speed
        q_jet = np.stack([q, qd, qdd])  # (3, B, n)
        motion = wing_tip_motion(params.pylon.mast_height, params.pylon.centre_of_mass_forward_of_elastic_axis, q_jet,
                                 index)
        blade_phase = 2.0 * np.pi * np.arange(self.blade_count) / self.blade_count
        psi = q_jet[..., index.rotor_azimuth]
        azimuth = np.stack([omega * t + psi[0], omega + psi[1], psi[2]])[..., None] + np.stack(
            [blade_phase, np.zeros_like(blade_phase), np.zeros_like(blade_phase)]
        )[:, None, :]  # (3, B, Nb)
        rotating = hub_rotating(motion.wing_rotation[:, :, None], azimuth)  # (3, B, Nb, 3, 3)
        flap = q_jet[..., shared.teeter_index][..., None] * shared.teeter_sign  # beta_G (3, B, Nb)
        pitch_flap = self.parameters.rotor.pitch_flap_coupling * flap
        flap = flap.copy()
        flap[0] += rotor.precone
        frame = jets.matmul(rotating, jets.rotation(1, -flap))  # blade frame (3, B, Nb, 3, 3)
        eta = q_jet[..., shared.mode_indices]  # (3, B, Nb, K)
        return _Kinematics(motion=motion, rotating=rotating, frame=frame, eta=eta, pitch_flap=pitch_flap)

    def _positions(self, kin, radius, lag, flap, foreshortening=None) -> np.ndarray:
        """Jets (3, B, Nb, P, 3) of points at ``radius`` (P,) with modal lag and flap shapes (P, K) and, if given, the
        foreshortening matrices G (P, K, K) of the points (u = -eta^T G eta / 2)."""
        eta = kin.eta
        local = np.zeros(eta.shape[:3] + (radius.size, 3))
        local[0, ..., 0] = radius
        if foreshortening is not None:
            g0 = np.einsum("pkl,bml->bmpk", foreshortening, eta[0])
            g1 = np.einsum("pkl,bml->bmpk", foreshortening, eta[1])
            local[0, ..., 0] -= 0.5 * np.einsum("bmpk,bmk->bmp", g0, eta[0])
            local[1, ..., 0] = -np.einsum("bmpk,bmk->bmp", g0, eta[1])
            local[2, ..., 0] = -np.einsum("bmpk,bmk->bmp", g1, eta[1]) - np.einsum("bmpk,bmk->bmp", g0, eta[2])
        local[..., 1] = eta @ lag.T
        local[..., 2] = eta @ flap.T
        return kin.motion.hub[:, :, None, None, :] + jets.matvec(kin.frame[:, :, :, None], local)

    def _generalize(self, kin, points, forces, lag, flap, foreshortening=None) -> np.ndarray:
        """sum over points of (dr/dq_i) . f for forces (B, Nb, P, 3) at points (B, Nb, P, 3) (inertial comps) of the
        elastic axis with modal lag and flap shapes (P, K) and, if given, their foreshortening matrices G (P, K, K):
        dr/deta_k then also holds -c (G eta)_k, c = C e_1."""
        shared = self._shared
        index = shared.layout_indices
        motion = kin.motion
        batch = forces.shape[0]
        generalized = np.zeros((batch, self.dimension))
        generalized[:, 0:3] = forces.sum(axis=(1, 2))
        tip_moment = jets.cross(points - motion.tip[0][:, None, None, :], forces).sum(axis=(1, 2))
        generalized += np.einsum("bik,bk->bi", motion.tip_axes, tip_moment)
        hub_moment = jets.cross(points - motion.hub[0][:, None, None, :], forces).sum(axis=2)  # (B, Nb, 3)
        shaft = kin.rotating[0, :, 0, :, 2]
        generalized[:, index.rotor_azimuth] += np.einsum("bk,bk->b", shaft, hub_moment.sum(axis=1))
        flap_axis = -kin.rotating[0][..., :, 1]  # (B, Nb, 3)
        generalized[:, shared.teeter_index] += np.einsum("bmk,bmk,m->b", flap_axis, hub_moment, shared.teeter_sign)
        blade = np.einsum("bmji,bmpj->bmpi", kin.frame[0], forces)  # blade-frame components
        modal = blade[..., 1] @ lag + blade[..., 2] @ flap  # (B, Nb, K)
        if foreshortening is not None:
            shortening = np.einsum("pkl,bml->bmpk", foreshortening, kin.eta[0])
            modal = modal - np.einsum("bmp,bmpk->bmk", blade[..., 0], shortening)
        generalized[:, shared.mode_indices] += modal
        return generalized

    def _blade_inertial_forces(self, kin) -> np.ndarray:
        """Generalised inertial forces of the blade mass points, sum_p m_p (dr_p/dq_i) . rddot_p, from the modal
        inertia integrals (no loop over the mass points; the same quadrature as ``mechanical_energy``).

        With r = r_h + C rho, rho = x e_1 + Phi eta (blade frame C, modal shapes Phi (3, K)):
            F = sum m rddot = m_b rddot_h + (C S)''                      S = S_1 e_1 + A eta,  A = sum m Phi
            H = sum m (C rho) x rddot = (C S) x rddot_h + axial(C P_rr Cddot^T + 2 C P_rv Cdot^T + C P_ra C^T)
            Q_k = sum m Phi_k^T C^T rddot = A_k . C^T rddot_h + B_k . W1 e_1 + sum_l N_kl : (W1 eta_l + W2 etadot_l)
                  + sum_l tr(N_kl) etaddot_l,          W1 = C^T Cddot, W2 = 2 C^T Cdot
        with P_rr = S_2 e_1 e_1^T + e_1 (B eta)^T + (B eta) e_1^T + sum eta_k eta_l N_kl, P_rv and P_ra the same with
        the second factor rhodot = Phi etadot, rhoddot = Phi etaddot; B = sum m x Phi, N_kl = sum m Phi_k Phi_l^T
        (Shabana, Dynamics of Multibody Systems, ch. 5: the inertia shape integrals). H is about the hub.
        """
        shared = self._shared
        basis = self._basis
        eta = kin.eta  # (3, B, Nb, K)
        frame = kin.frame  # (3, B, Nb, 3, 3)
        hub_acceleration = kin.motion.hub[2][:, None, :]  # (B, 1, 3)
        k = self.mode_count
        batch, nb = eta.shape[1:3]
        first = eta @ basis.first_moment.T  # jet of S (3, B, Nb, 3)
        first[0, ..., 0] += shared.blade_first_moment
        rotated_first = jets.matvec(frame, first)
        force = shared.blade_mass * hub_acceleration + rotated_first[2]  # (B, Nb, 3)
        radial = eta @ basis.radial_moment.T  # jets of B eta (3, B, Nb, 3)
        products = [(eta[0][..., :, None] * eta[j][..., None, :]).reshape(batch, nb, k * k) @ basis.product_moment
                    for j in range(3)]
        second = [p.reshape(batch, nb, 3, 3) for p in products]
        second[0][..., 0, 0] += shared.blade_second_moment
        second[0][..., :, 0] += radial[0]
        for j in range(3):  # e_1 x (B eta^(j))^T
            second[j][..., 0, :] += radial[j]
        c0, c1, c2 = frame
        c0t, c1t, c2t = (np.swapaxes(c, -1, -2) for c in frame)
        g = c0 @ second[0] @ c2t + 2.0 * (c0 @ second[1] @ c1t) + c0 @ second[2] @ c0t
        moment = jets.cross(rotated_first[0], np.broadcast_to(hub_acceleration, rotated_first[0].shape))
        moment = moment + np.stack([g[..., 1, 2] - g[..., 2, 1], g[..., 2, 0] - g[..., 0, 2], g[..., 0, 1] - g[..., 1, 0]],
                                   axis=-1)  # (B, Nb, 3) about the hub
        w1 = c0t @ c2
        w2 = 2.0 * (c0t @ c1)
        hub_in_blade = np.einsum("bmji,bmj->bmi", c0, np.broadcast_to(hub_acceleration, force.shape))
        coupling1 = (w1.reshape(batch, nb, 9) @ basis.product_moment.T).reshape(batch, nb, k, k)
        coupling2 = (w2.reshape(batch, nb, 9) @ basis.product_moment.T).reshape(batch, nb, k, k)
        modal = (hub_in_blade @ basis.first_moment + w1[..., :, 0] @ basis.radial_moment
                 + np.einsum("bmkl,bml->bmk", coupling1, eta[0]) + np.einsum("bmkl,bml->bmk", coupling2, eta[1])
                 + eta[2] @ basis.product_trace.T)
        extra_force, extra_moment, extra_modal = self._foreshortening_inertial_loads(kin, w1, w2)
        loads = self._assemble_blade_loads(kin, force + extra_force, moment + extra_moment, modal + extra_modal)
        if shared.has_mass_centre_offset:
            loads = loads + self._mass_centre_offset_loads(kin)
        return loads

    def _mass_centre_offsets(self, kin) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """Jets (3, B, Nb, P, 3) of the offset d of the section mass centres from the elastic axis at the mass points,
        blade-frame components: e_g times the chord (eta) row of the deformed-section transformation T_dc (paper
        eq 8, second order in the slopes, exact in the pitch):
            d = e_g (-(C v' + S w'), C (1 - v'^2/2) - S v' w', S (1 - w'^2/2)),   C, S = cos th, sin th,
            th = theta_1 + k_beta beta_G + phi
        (collective and pitch-flap coupling outboard of the pitch bearing; ``deformed_section_axes``), and the values of
        the partial derivatives dd/dth = e_g zeta, dd/dv', dd/dw' (B, Nb, P, 3)."""
        shared, basis = self._shared, self._basis
        quadrature = shared.quadrature
        eta = kin.eta
        offset = shared.point_mass_centre_offset
        pitch = eta @ basis.point_torsion.T + quadrature.point_outboard * kin.pitch_flap[..., None]
        pitch[0] += quadrature.point_pitch(self.operating_point.collective)
        sin, cos = jets.sine_cosine(pitch)
        lag_slope, flap_slope = eta @ basis.point_lag_slope.T, eta @ basis.point_flap_slope.T
        d = np.empty(pitch.shape + (3,))
        d[..., 0] = -offset * (jets.multiply(cos, lag_slope) + jets.multiply(sin, flap_slope))
        d[..., 1] = offset * (cos - jets.multiply(cos, 0.5 * jets.multiply(lag_slope, lag_slope))
                              - jets.multiply(sin, jets.multiply(lag_slope, flap_slope)))
        d[..., 2] = offset * (sin - jets.multiply(sin, 0.5 * jets.multiply(flap_slope, flap_slope)))
        c, s, v1, w1 = cos[0], sin[0], lag_slope[0], flap_slope[0]
        along_pitch = offset[..., None] * deformed_section_axes(c, s, v1, w1)[1]
        along_lag_slope = offset[..., None] * np.stack([-c, -c * v1 - s * w1, np.zeros_like(c)], axis=-1)
        along_flap_slope = offset[..., None] * np.stack([-s, -s * v1, -s * w1], axis=-1)
        return d, along_pitch, along_lag_slope, along_flap_slope

    def _mass_centre_offset_loads(self, kin) -> np.ndarray:
        """Generalised inertial forces added by the mass-centre offsets: with the section mass at
        r_g = r_e + C d (r_e the elastic-axis point with its foreshortening, d of ``_mass_centre_offsets``),
            Q_i = sum m (dr_g/dq_i) . rddot_g = [sum m (dr_e/dq_i) . rddot_e]  (the modal inertia integrals)
                  + sum m (dr_e/dq_i) . (C d)''  +  sum m (d(C d)/dq_i) . rddot_g,
        where d(C d)/dq_i = omega_i x C d for the rigid coordinates of the blade frame (a couple sum m C d x rddot_g)
        and C dd/dq_i through th (torsion modes, teeter via k_beta) and the slopes (bending modes), summed over the
        mass points (Shabana, Dynamics of Multibody Systems, ch. 5: the same virtual work as the invariants)."""
        shared, basis = self._shared, self._basis
        index = shared.teeter_index
        elastic_axis = self._positions(kin, shared.point_radius, basis.point_lag, basis.point_flap,
                                       basis.foreshortening)
        d, along_pitch, along_lag_slope, along_flap_slope = self._mass_centre_offsets(kin)
        offset = jets.matvec(kin.frame[:, :, :, None], d)
        mass = shared.point_mass[:, None]
        relative = mass * offset[2]  # m (C d)'' at the elastic-axis points
        generalized = self._generalize(kin, elastic_axis[0], relative, basis.point_lag, basis.point_flap,
                                       basis.foreshortening)
        acceleration = mass * (elastic_axis[2] + offset[2])  # m rddot_g
        couple = jets.cross(offset[0], acceleration).sum(axis=2)
        in_blade = np.einsum("bmji,bmpj->bmpi", kin.frame[0], acceleration)  # m C^T rddot_g
        pitch_force = np.einsum("bmpi,bmpi->bmp", along_pitch, in_blade)
        modal = (pitch_force @ basis.point_torsion
                 + np.einsum("bmpi,bmpi->bmp", along_lag_slope, in_blade) @ basis.point_lag_slope
                 + np.einsum("bmpi,bmpi->bmp", along_flap_slope, in_blade) @ basis.point_flap_slope)
        generalized += self._assemble_blade_loads(kin, np.zeros_like(couple), couple, modal)
        pitch_flap = self.parameters.rotor.pitch_flap_coupling
        generalized[:, index] += pitch_flap * np.einsum("bmp,p,m->b", pitch_force, shared.quadrature.point_outboard,
                                                        shared.teeter_sign)
        return generalized

    def _foreshortening_inertial_loads(self, kin, w1, w2):
        """Inertial loads of the axial foreshortening u_p = -eta^T G_p eta / 2 of the mass points (``BladeModalBasis``):
        the position is r_p = r_h + C (x_p + u_p, v_p, w_p), so with c = C e_1 the acceleration gains
        Delta a_p = cddot u_p + 2 cdot udot_p + c uddot_p and the partial velocity of eta_k gains -c (G_p eta)_k.
        Returns the added resultant force, moment about the hub (B, Nb, 3) and modal forces (B, Nb, K), exactly:
            Delta F = cddot U0 + 2 cdot U1 + c U2,  U_j = sum m u^(j)
            Delta H = sum m (C rho_p) x Delta a_p + sum m c u_p x (rddot_p - Delta a_p) + sum m c u_p x Delta a_p
            Delta Q_k = sum m Phi_k . C^T Delta a_p - sum m (G_p eta)_k c . rddot_p
        The sums over the mass points are contractions of the inertia integrals of G (``sim.structure.blade_modal_basis.ForeshorteningIntegrals``).
        The centrifugal stiffening (tension times slopes, eq 13's (v'^2 + w'^2)/2) and the nonlinear Coriolis
        flap-lag coupling come out of these terms; no tension stiffness is added by hand."""
        integrals = self._basis.foreshortening_integrals
        eta, frame = kin.eta, kin.frame
        e0, e1, e2 = eta
        batch, nb, k = e0.shape

        def pair(a, b):
            return (a[..., :, None] * b[..., None, :]).reshape(batch, nb, k * k)

        def quadratic(matrix, a, b):
            return np.einsum("bmk,kl,bml->bm", a, matrix, b)[..., None]

        def third(a, b):  # sum_p m (a^T G_p b) Phi_p (B, Nb, 3, K)
            return (pair(a, b) @ integrals.third).reshape(batch, nb, 3, k)

        def fourth(a, b):  # sum_p m (a^T G_p b) G_p (B, Nb, K, K)
            return (pair(a, b) @ integrals.fourth).reshape(batch, nb, k, k)

        mean, radial = integrals.mean, integrals.radial
        sum_u = (-0.5 * quadratic(mean, e0, e0), -quadratic(mean, e0, e1),
                 -quadratic(mean, e1, e1) - quadratic(mean, e0, e2))
        sum_xu = (-0.5 * quadratic(radial, e0, e0), -quadratic(radial, e0, e1),
                  -quadratic(radial, e1, e1) - quadratic(radial, e0, e2))
        third_00, third_01 = third(e0, e0), third(e0, e1)
        third_u = (-0.5 * third_00, -third_01, -third(e1, e1) - third(e0, e2))  # sum m u^(j) Phi_p
        sum_u_elastic = [np.einsum("bmik,bmk->bmi", t, e0) for t in third_u]  # sum m u^(j) (0, v, w)
        c0, c1, c2 = frame[0][..., :, 0], frame[1][..., :, 0], frame[2][..., :, 0]
        hub_acceleration = np.broadcast_to(kin.motion.hub[2][:, None, :], c0.shape)
        force = c2 * sum_u[0] + 2.0 * c1 * sum_u[1] + c0 * sum_u[2]
        rotate = lambda matrix, vector: np.einsum("bmij,bmj->bmi", matrix, vector)  # noqa: E731
        moment = jets.cross(c0, c2 * sum_xu[0] + 2.0 * c1 * sum_xu[1] + c0 * sum_xu[2])
        moment = moment + jets.cross(rotate(frame[0], sum_u_elastic[0]), c2) \
            + 2.0 * jets.cross(rotate(frame[0], sum_u_elastic[1]), c1) + jets.cross(rotate(frame[0], sum_u_elastic[2]), c0)
        first_lin = sum_u_elastic[0].copy()
        first_lin[..., 0] += sum_xu[0][..., 0]  # sum m u_p rho_lin,p
        u_rate = np.einsum("bmik,bmk->bmi", third_u[0], e1)  # sum m u_p rhodot_lin,p
        u_acc = np.einsum("bmik,bmk->bmi", third_u[0], e2)
        moment = moment + jets.cross(c0, sum_u[0] * hub_acceleration + rotate(frame[2], first_lin)
                                     + 2.0 * rotate(frame[1], u_rate) + rotate(frame[0], u_acc))
        fourth_00 = fourth(e0, e0)
        sum_uu = 0.25 * quadratic_batch(fourth_00, e0, e0)  # sum m u_p^2
        sum_uu1 = 0.5 * quadratic_batch(fourth_00, e0, e1)  # sum m u_p udot_p
        moment = moment + jets.cross(c0, c2) * sum_uu + 2.0 * jets.cross(c0, c1) * sum_uu1
        # modal forces: sum m Phi_k . C^T Delta a_p
        modal = np.einsum("bmik,bmi->bmk", third_u[0], w1[..., :, 0]) + np.einsum("bmik,bmi->bmk", third_u[1], w2[..., :, 0])
        # - sum m (G_p eta)_k c . rddot_p, c . rddot_p = c . a_h + W1[0, :] . rho_lin,p + W2[0, :] . rhodot_lin,p
        #                                                - |cdot|^2 u_p + uddot_p
        g_phi = np.einsum("klij,bml->bmkij", integrals.third.reshape(k, k, 3, k), e0)  # sum m (G_p eta)_k Phi_p
        along = (np.einsum("bmi,bmi->bm", c0, hub_acceleration)[..., None] * (e0 @ mean.T)
                 + w1[..., 0, 0][..., None] * (e0 @ radial.T)
                 + np.einsum("bmkij,bmi,bmj->bmk", g_phi, w1[..., 0, :], e0)
                 + np.einsum("bmkij,bmi,bmj->bmk", g_phi, w2[..., 0, :], e1))
        along = along + np.sum(c1 * c1, axis=-1)[..., None] * 0.5 * np.einsum("bmkl,bml->bmk", fourth_00, e0)
        along = along - np.einsum("bmkl,bml->bmk", fourth(e1, e1) + fourth(e0, e2), e0)
        return force, moment, modal - along

    def _assemble_blade_loads(self, kin, force, hub_moment, modal) -> np.ndarray:
        """Generalised forces (B, n) of per-blade resultants: force (B, Nb, 3) and moment about the hub (B, Nb, 3)
        in inertial components, and the modal forces (B, Nb, K)."""
        shared = self._shared
        index = shared.layout_indices
        motion = kin.motion
        generalized = np.zeros((force.shape[0], self.dimension))
        total = force.sum(axis=1)
        generalized[:, 0:3] = total
        tip_moment = jets.cross(motion.hub[0] - motion.tip[0], total) + hub_moment.sum(axis=1)
        generalized += np.einsum("bik,bk->bi", motion.tip_axes, tip_moment)
        shaft = kin.rotating[0, :, 0, :, 2]
        generalized[:, index.rotor_azimuth] += np.einsum("bk,bk->b", shaft, hub_moment.sum(axis=1))
        flap_axis = -kin.rotating[0][..., :, 1]  # (B, Nb, 3)
        generalized[:, shared.teeter_index] += np.einsum("bmk,bmk,m->b", flap_axis, hub_moment, shared.teeter_sign)
        generalized[:, shared.mode_indices] += modal
        return generalized

    def _inertial_forces(self, kin) -> np.ndarray:
        shared = self._shared
        params = self.parameters
        result = self._blade_inertial_forces(kin)
        motion = kin.motion
        pylon = params.pylon
        pylon_partial = motion.partials(motion.pylon_centre[0])
        result += pylon.mass * np.einsum("bik,bk->bi", pylon_partial, motion.pylon_centre[2])
        result += rigid_body_rotation_forces(
            motion.wing_rotation, motion.tip_axes, np.diag([pylon.roll_inertia, pylon.pitch_inertia, pylon.yaw_inertia])
        )
        j_hub = params.rotor.hub_polar_inertia
        hub_partial = motion.tip_axes.copy()
        hub_partial[:, shared.layout_indices.rotor_azimuth] = kin.rotating[0, :, 0, :, 2]
        result += rigid_body_rotation_forces(kin.rotating[:, :, 0], hub_partial, np.diag([0.5 * j_hub, 0.5 * j_hub, j_hub]))
        return result

    def _aerodynamic_forces(self, kin) -> tuple[np.ndarray, np.ndarray]:
        """Generalised airloads (B, n) and the resultant rotor airload (B, 3) in inertial components."""
        shared = self._shared
        basis = self._basis
        op = self.operating_point
        points = self._positions(kin, shared.station_radius, basis.station_lag, basis.station_flap,
                                 basis.station_foreshortening)
        shaft = kin.rotating[0, :, 0, :, 2]
        air = np.zeros_like(points[1])
        air[..., 0] = self.flight_speed
        air = air - op.induced_velocity * shaft[:, None, None, :]
        relative = air - points[1]
        frame = kin.frame
        frame_t = np.swapaxes(frame[0], -1, -2)
        relative_b = np.einsum("bmij,bmkj->bmki", frame_t, relative)
        # acceleration of the section relative to the air in the blade frame, -d/dt (C^T (air - rdot)) =
        # C^T rddot - Cdot^T (air - rdot): in a steady rotation (coned or bent blade) it vanishes, so the apparent mass
        # carries no steady load (thin-aerofoil theory in the blade's own frame); the inertial acceleration C^T rddot
        # alone would leave a spurious centripetal part
        acceleration_b = (np.einsum("bmij,bmkj->bmki", frame_t, points[2])
                          - np.einsum("bmji,bmkj->bmki", frame[1], relative))
        eta = kin.eta
        lag_slope = eta[0] @ basis.station_lag_slope.T  # (B, Nb, S)
        flap_slope = eta[0] @ basis.station_flap_slope.T
        omega_blade, _ = jets.angular_velocity(frame)
        omega_x = np.einsum("bmi,bmi->bm", frame[0][..., :, 0], omega_blade)
        torsion = eta[0] @ basis.station_torsion.T
        torsion_rate = eta[1] @ basis.station_torsion.T
        pitch = op.collective + shared.station_twist + kin.pitch_flap[0][..., None] + torsion
        pitch_rate = omega_x[..., None] + kin.pitch_flap[1][..., None] + torsion_rate
        cos_p, sin_p = np.cos(pitch), np.sin(pitch)
        v1, w1 = lag_slope, flap_slope
        chord_axis, normal_axis = deformed_section_axes(cos_p, sin_p, v1, w1)
        w_y = np.einsum("bmsi,bmsi->bms", chord_axis, relative_b)
        w_z = np.einsum("bmsi,bmsi->bms", normal_axis, relative_b)
        normal_acc = np.einsum("bmsi,bmsi->bms", normal_axis, acceleration_b)
        relative_rate = kin.pitch_flap[1][..., None] + torsion_rate  # section pitch rate in the blade frame
        relative_acceleration = kin.pitch_flap[2][..., None] + eta[2] @ basis.station_torsion.T
        f_y, f_z, pitching_moment = shared.aerodynamics.section_loads_about_elastic_axis(
            w_y, w_z, normal_acc, pitch_rate, relative_rate, relative_acceleration, shared.station_centre_forward)
        force_b = f_y[..., None] * chord_axis + f_z[..., None] * normal_axis
        force = np.einsum("bmij,bmkj->bmki", frame[0], force_b) * shared.station_weight[:, None]
        generalized = self._generalize(kin, points[0], force, basis.station_lag, basis.station_flap,
                                       basis.station_foreshortening)
        # the pitching moment is a couple about the deformed section axis e_x' = (1, v', w') (first order in the
        # slopes): work on the rotations of the blade frame and on the rotation of the T_dc section frame of the
        # blade modes about e_x', d theta_x' = d phi + w' d v' (eq 8's lag-then-flap sequence), M (phi_k + w' v'_k)
        moment = pitching_moment * shared.station_weight  # (B, Nb, S)
        axis_b = np.stack([np.ones_like(v1), v1, w1], axis=-1)
        couple = np.einsum("bmij,bmsj->bmi", frame[0], moment[..., None] * axis_b)
        modal_moment = moment @ basis.station_torsion + (moment * w1) @ basis.station_lag_slope
        generalized += self._assemble_blade_loads(kin, np.zeros_like(couple), couple, modal_moment)
        return generalized, force.sum(axis=(1, 2))

    # ---------------------------------------------------------------------------------------- energy, geometry
    def mechanical_energy(self, time, displacement, velocity) -> np.ndarray:
        """Kinetic energy (blade mass points, section torsion, pylon and hub bodies, wing) plus strain energy [J]."""
        q = np.atleast_2d(np.asarray(displacement, dtype=float))
        qd = np.atleast_2d(np.asarray(velocity, dtype=float))
        t = np.broadcast_to(np.asarray(time, dtype=float), (q.shape[0],))
        kin = self._kinematics(t, q, qd, np.zeros_like(q))
        shared, basis = self._shared, self._basis
        points = self._positions(kin, shared.point_radius, basis.point_lag, basis.point_flap, basis.foreshortening)
        if shared.has_mass_centre_offset:  # the section mass at its mass centre
            points = points + jets.matvec(kin.frame[:, :, :, None], self._mass_centre_offsets(kin)[0])
        energy = 0.5 * np.einsum("p,bmpk,bmpk->b", shared.point_mass, points[1], points[1])
        pylon = self.parameters.pylon
        v_c = kin.motion.pylon_centre[1]
        energy = energy + 0.5 * pylon.mass * np.sum(v_c * v_c, -1)
        j = self.parameters.rotor.hub_polar_inertia
        for rotation, inertia in (
            (kin.motion.wing_rotation, np.diag([pylon.roll_inertia, pylon.pitch_inertia, pylon.yaw_inertia])),
            (kin.rotating[:, :, 0], np.diag([0.5 * j, 0.5 * j, j])),
        ):
            omega, _ = jets.angular_velocity(rotation)
            body = np.einsum("bji,bj->bi", rotation[0], omega)
            energy = energy + 0.5 * np.einsum("bi,ij,bj->b", body, inertia, body)
        energy = energy + 0.5 * np.einsum("bi,ij,bj->b", qd, self.linear_mass, qd)
        energy = energy + self.strain_energy(q)
        return energy[0] if np.ndim(displacement) == 1 else energy

    def strain_energy(self, displacement) -> np.ndarray:
        """Strain energy [J]: 1/2 q^T K q - F q of the linear structure (wing, teeter spring, blade modes with the
        propeller moment) plus the moderate-deflection bending-torsion part DeltaU and the tension-centre energy U_A
        of the blades (``_nonlinear_strain_energy``)."""
        q = np.atleast_2d(np.asarray(displacement, dtype=float))
        energy = 0.5 * np.einsum("bi,ij,bj->b", q, self.linear_stiffness, q) - q @ self.linear_load
        energy = energy + self._nonlinear_strain_energy(q[:, self._shared.mode_indices])[0]
        return energy[0] if np.ndim(displacement) == 1 else energy

    def scene(self, time, displacement, *, wing_points: int = 11) -> SceneGeometry:
        """Points of the deformed geometry (inertial frame); blade lines through the FE nodes from the rotor centre."""
        q = np.atleast_2d(np.asarray(displacement, dtype=float))
        t = np.broadcast_to(np.asarray(time, dtype=float), (q.shape[0],))
        zeros = np.zeros_like(q)
        kin = self._kinematics(t, q, zeros, zeros)
        radius = np.unique(np.concatenate([[0.0], self._shared.node_radius]))
        sampled = sample_fields(self._basis.beam, radius)
        blades = self._positions(kin, radius, sampled["lag"] @ self._basis.shapes, sampled["flap"] @ self._basis.shapes)[0]
        hub = kin.motion.hub[0]
        wing = wing_line(self.parameters, q, self._shared.layout_indices, wing_points)
        leading, trailing = wing_planform(self.parameters, q, self._shared.layout_indices, wing_points)
        return SceneGeometry(wing, leading, trailing, np.stack([q[:, 0:3], hub], axis=1), hub, kin.rotating[0, :, 0],
                             blades)

    def blade_tip_signals(self, displacement) -> tuple[tuple[str, str, np.ndarray], ...]:
        """Elastic tip deflections per blade in the blade frame: flap w and lag v [m], elastic torsion phi [rad]
        (rows of ``displacement`` (T, n)); teeter and rigid rotations are separate coordinates."""
        q = np.atleast_2d(np.asarray(displacement, dtype=float))
        tip = sample_fields(self._basis.beam, np.array([self.parameters.rotor.radius]))
        values = {name: (tip[name] @ self._basis.shapes)[0] for name in ("flap", "lag", "torsion")}
        signals = []
        for m in range(self.blade_count):
            eta = q[:, self._shared.mode_indices[m]]
            signals.append((f"blade_{m + 1}/tip_flap", "m", eta @ values["flap"]))
            signals.append((f"blade_{m + 1}/tip_lag", "m", eta @ values["lag"]))
            signals.append((f"blade_{m + 1}/tip_torsion", "rad", eta @ values["torsion"]))
        return tuple(signals)

    def rotor_loads(self, time, displacement, velocity, acceleration) -> RotorLoads:
        """Rotor thrust [N] along the shaft and aerodynamic torque [N m] in the direction of rotation."""
        q = np.atleast_2d(np.asarray(displacement, dtype=float))
        kin = self._kinematics(np.atleast_1d(float(time)), q, np.atleast_2d(velocity).astype(float),
                               np.atleast_2d(acceleration).astype(float))
        generalized, resultant = self._aerodynamic_forces(kin)
        shaft = kin.rotating[0, 0, 0, :, 2]
        torque = generalized[0, self._shared.layout_indices.rotor_azimuth]
        return RotorLoads(thrust=float(resultant[0] @ shaft), torque=float(torque))


@dataclass(frozen=True, eq=False)
class _Kinematics:
    motion: object
    rotating: np.ndarray  # (3, B, Nb, 3, 3) hub rotating frames
    frame: np.ndarray  # (3, B, Nb, 3, 3) blade frames (flapped by precone + beta_G)
    eta: np.ndarray  # (3, B, Nb, K) modal coordinate jets
    pitch_flap: np.ndarray  # (3, B, Nb) k_beta beta_G
