"""The elastic-blade model (paper II.C): a rotor of elastic blades on its hub, the pylon and the wing, as one
nonlinear residual with the contract of every model, ``sim.system.models.ProprotorModel``. The paper's rotor is the
two-bladed teetering one; the hub is a component (``sim.system.hubs``), so the same blades sit on a hingeless hub with
any number of blades.

Coordinates (``sim.system.dofs.elastic_blade_layout``): the six wing-tip DOFs, ``rotor_azimuth``, the hub's (``teeter``
beta_T), then per blade m its modal coordinates ``mode_<k>_<m>`` eta_k (k = 1 .. mode_count).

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
rotor azimuth: z_H x (r - r_hub); wing tip: the joint-axis formulas of ``sim.system.system_parts``; the resultants are
turned into generalised forces by ``sim.system.rotor_kinematics.resultant_generalized_forces``. Q_i = sum m dx
(dr/dq_i) . rddot; the section torsional inertia enters as the linear modal mass Phi^T M_phi Phi (its coupling to the
hub's angular acceleration is neglected). Teeter spring and damper of eq 39 as in the rigid model (I_b = int m x^2 dx
of the elastic blade about the rotor centre); pitch-flap coupling theta += k_beta beta_G (eq 36).

Aerodynamics: ``QuasiSteadyThinAerofoil`` (or another theory, ``aerodynamic_theory``) at the rigid model's stations (Gauss points
from the root cut-out); section pitch theta_0.75 + twist(r) - twist(0.75 R) + k_beta beta_G + phi(x); the air velocity
relative to the elastic axis is resolved in the deformed section frame, the chord and normal rows of the paper's
T_dc (eq 8, second order in the slopes, exact in the pitch); the pitch rate and acceleration are those of the blade
frame plus
k_beta beta_G' + phi'. Angle of attack at the three-quarter chord, lift at the quarter chord, which lies ahead of the
elastic axis by the deck's offset (``quarter_chord_aft_of_elastic_axis``, scaled with the chord), non-circulatory
lift and moment of thin-aerofoil theory about the elastic axis; the pitching moment is a couple about the deformed
section axis doing work on the torsion and the slopes of the blade modes and on the blade-frame rotations. Inertial
forces of the blade come from the modal inertia integrals (``sim.system.elastic_blades``) - the same quadrature as the
mass points, summed once.

Moderate deflections (Hodges & Dowell 1974, eqs 13-15 of the paper): the blade points sit at (x + u, v, w) with the
foreshortening u = -1/2 int_0^x (v'^2 + w'^2) (zero axial strain), so the centrifugal stiffening (tension times
slopes) and the nonlinear Coriolis flap-lag coupling come out of the kinetic energy (``elastic_blades.foreshortening_inertial_loads``,
no tension stiffness is added by hand; at zero deflection it equals the FE's K_tension); the elastic torsion turns the
bending principal axes with the pitch, U_b(theta_1 + phi) (``elastic_blades.nonlinear_strain_energy``), which gives the classical
(EI_lag - EI_flap) bending-torsion terms about a deflected state. Both are verified against Lagrange's equations.

Modes about the deflected trim (paper III.B): ``sim.solvers.trim.trim_windmill`` trims in the undeformed modes, then
recomputes the modes of the tangent stiffness K_s + d2 DeltaU/dx2 about the trim's FE deflection
(``about_trim_deflection``) and trims again in them; ``modes_about_trim_deflection=False`` keeps the undeformed modes.
The foreshortening's own tangent terms (second order in the deflection) are not in that tangent stiffness.

Section offsets (blade.mass_centre_forward_of_elastic_axis e_g, blade.tension_centre_forward_of_elastic_axis e_A;
zero in the baseline, the deck gives neither). The section mass sits at its mass centre, r_g = r_e + C d with
d = e_g times the chord row of eq 8's T_dc (second order in the slopes), th = theta_1 + k_beta beta_G + phi
(``elastic_blades.mass_centre_offsets``):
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

import copy
import functools
from dataclasses import replace

import numpy as np

from sim.structure.beam_element import centrifugal_tension, gauss_legendre_on_interval
from sim.structure.blade_fe_sampling import (
    COUPLING_QUADRATURE_POINTS,
    DEFAULT_ELEMENT_COUNT,
    MASS_QUADRATURE_POINTS,
    BladeBeams,
    BladeQuadrature,
    blade_beam,
    sample_fields,
)
from sim.structure.blade_modal_basis import BladeModalBasis
from sim.caveats import Caveat
from sim.system.dofs import DofKind, DofLayout, blade_passage_symmetry, elastic_blade_layout, with_wing_nodes
from sim.errors import WhirlflutterError
from sim.aerodynamics.quasi_steady import QuasiSteadyThinAerofoil, SectionAerodynamics
from sim.aerodynamics.section_kinematics import theory_name
from sim.system.hubs import Hub, build_hub
from sim.system.model_evaluation import ModelEvaluation
from sim.parameters import SystemParameters
from sim.system.operating_point import OperatingPoint
from sim.system.scene import SceneGeometry, system_scene
from sim.structure.rotating_beam import (
    ModeKind,
    pitch_bearing_radius,
    xv15_section_properties,
)
from sim.system.elastic_blades import (
    ElasticBladeData,
    ElasticBlades,
    ElasticKinematics,
    foreshortening_inertial_loads,
    generalized_point_forces,
    nonlinear_strain_energy,
    positions,
)
from sim.system.system_residual import (
    RotorLoads,
    SystemResidualData,
    SystemResidualStructure,
    blade_kinematics,
    system_energy,
    system_residual,
    system_residual_data,
    system_rotor_loads,
    system_strain_energy,
)
from sim.system.system_parts import (
    LayoutIndices,
    aerodynamic_stations,
    mach_limit_caveat,
    section_aerodynamics,
    wing_and_hub_structure,
    wing_parts,
    with_wing_airloads,
)
from sim.structure.wing_finite_elements import WingElementTerms

COMPILED_BATCH_SIZES = (1, 8, 16)
"""Batch sizes the elastic residual is compiled for (about 4 s for the residual and 15 s for its Jacobians each, on a
2-core machine, once per machine and code version): one state (trim, time march) and the azimuth samples of one blade
passage (the linearisation's 8 of 16, or 16); larger batches are evaluated in chunks of 16."""
DEFAULT_MODE_COUNT = 5  # paper IV: five modes, three mainly flap-lag and two mainly torsion
DEFAULT_TORSION_MODE_COUNT = 2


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


class _SharedData:
    """Everything that does not depend on the operating point or on the blade modes."""

    def __init__(self, parameters: SystemParameters, layout: DofLayout, mode_count: int, torsion_mode_count: int,
                 element_count: int, wing_element_count: int | None, aerodynamic_theory: type[SectionAerodynamics]):
        rotor = parameters.rotor
        if not 0 <= torsion_mode_count <= mode_count or mode_count < 1:
            raise WhirlflutterError(f"blade modes: {mode_count} in all with {torsion_mode_count} torsion modes is not "
                                    "possible; give at least one mode and at most as many torsion modes as modes")
        self.mode_count = mode_count
        self.torsion_mode_count = torsion_mode_count
        self.element_count = element_count
        self.layout_indices = LayoutIndices.of(layout)
        nb = rotor.blade_count
        self.mode_indices = np.array(
            [[layout.index(f"mode_{k}_{m}") for k in range(1, mode_count + 1)] for m in range(1, nb + 1)]
        )
        n = layout.count
        self.hub = build_hub(rotor)
        self.flap_map = self.hub.root_flap_map(layout)  # root flap angle beta_G of each blade frame (without precone)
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
        self.hub_springs = self.hub.springs(layout, self.blade_second_moment)
        self.wing = wing_parts(parameters, nb * self.blade_mass, nb * self.blade_second_moment + rotor.hub_polar_inertia)
        self.wing_elements = (None if wing_element_count is None else
                              WingElementTerms.build(parameters, self.wing.lumped_mass, n, wing_element_count))
        self.structure = wing_and_hub_structure(n, self.wing, self.wing_elements, self.hub_springs)
        self.aerodynamics = section_aerodynamics(parameters, aerodynamic_theory)
        self._parameters = parameters

    @functools.cached_property
    def beams(self) -> BladeBeams:
        """The blade FE at any collective (the modes are rebuilt about each trim deflection at its collective)."""
        return BladeBeams.from_families(self._parameters, self.element_count)

    def basis_at(self, collective: float) -> BladeModalBasis:
        """The modes of the undeformed blade at ``collective``."""
        return BladeModalBasis.build(self._parameters, collective, self.mode_count, self.torsion_mode_count,
                                     self.element_count, self.quadrature, beams=self.beams)


class ElasticBladeModel:
    """Residual of the elastic-blade proprotor/pylon/wing system at one operating point (batched, vectorised)."""

    name = "elastic"
    model_aerodynamic_theory = QuasiSteadyThinAerofoil
    """Quasi-steady thin-aerofoil theory about the elastic axis (``sim.aerodynamics.quasi_steady``)."""

    def __init__(self, parameters: SystemParameters, operating_point: OperatingPoint, *, vacuum: bool = False,
                 mode_count: int = DEFAULT_MODE_COUNT, torsion_mode_count: int = DEFAULT_TORSION_MODE_COUNT,
                 element_count: int = DEFAULT_ELEMENT_COUNT,
                 blade_damping_ratio: float | None = None, modes_about_trim_deflection: bool = True,
                 wing_element_count: int | None = None,
                 aerodynamic_theory: type[SectionAerodynamics] | None = None,
                 _shared: _SharedData | None = None, _basis: BladeModalBasis | None = None):
        """``aerodynamic_theory``: the blade section theory (a class with the interface of
        ``sim.aerodynamics.section_kinematics.AerodynamicTheory``, built from the section data); None: the model's
        own, ``model_aerodynamic_theory``. The other choices: module docstring."""
        rotor = parameters.rotor
        self.aerodynamic_theory = aerodynamic_theory or self.model_aerodynamic_theory
        self.modes_about_trim_deflection = modes_about_trim_deflection
        self.parameters = parameters
        self.operating_point = operating_point
        self.vacuum = vacuum
        self.blade_count = rotor.blade_count
        self.hub: Hub = build_hub(rotor)
        self.mode_count = mode_count
        # modal structural damping of the blade modes: the configuration's blade.structural_damping_ratio unless given;
        # the argument itself is kept, so that a model with other parameters keeps a given value and otherwise follows
        # the configuration
        self._blade_damping_ratio_argument = blade_damping_ratio
        if blade_damping_ratio is None:
            blade_damping_ratio = parameters.blade.structural_damping_ratio
        self.blade_damping_ratio = blade_damping_ratio
        self.wing_element_count = wing_element_count
        self.layout: DofLayout = with_wing_nodes(
            elastic_blade_layout(rotor.blade_count, self.hub.coordinates(), mode_count), wing_element_count)
        self.dimension = self.layout.count
        if _shared is None:
            _shared = _SharedData(parameters, self.layout, mode_count, torsion_mode_count, element_count,
                                  wing_element_count, self.aerodynamic_theory)
        self._shared = _shared
        self._basis = _basis if _basis is not None else _shared.basis_at(operating_point.collective)
        basis = self._basis
        quadrature = _shared.quadrature
        self._structure = SystemResidualStructure(
            _shared.layout_indices, self.blade_count,
            ElasticBlades(tuple(tuple(int(i) for i in block) for block in _shared.mode_indices), self.dimension,
                          _shared.has_mass_centre_offset, quadrature.has_tension_centre_offset),
            self.hub.root_flap(self.layout))
        integrals = basis.foreshortening_integrals
        self._blade_data = ElasticBladeData(
            blade_mass=_shared.blade_mass,
            blade_first_moment=_shared.blade_first_moment,
            blade_second_moment=_shared.blade_second_moment,
            first_moment=basis.first_moment,
            radial_moment=basis.radial_moment,
            product_moment=basis.product_moment,
            product_trace=basis.product_trace,
            foreshortening_mean=integrals.mean,
            foreshortening_radial=integrals.radial,
            foreshortening_third=integrals.third,
            foreshortening_fourth=integrals.fourth,
            station_lag=basis.station_lag,
            station_flap=basis.station_flap,
            station_lag_slope=basis.station_lag_slope,
            station_flap_slope=basis.station_flap_slope,
            station_torsion=basis.station_torsion,
            station_foreshortening=basis.station_foreshortening,
            station_radius=_shared.station_radius,
            station_weight=_shared.station_weight,
            station_twist=_shared.station_twist,
            station_centre_forward=_shared.station_centre_forward,
            coupling_lag_curvature=basis.coupling_lag_curvature,
            coupling_flap_curvature=basis.coupling_flap_curvature,
            coupling_torsion=basis.coupling_torsion,
            coupling_pitch=None,  # the pitch terms follow the collective: _apply_operating_point
            coupling_weight=quadrature.coupling_weight,
            coupling_flap_stiffness=quadrature.coupling_flap_stiffness,
            coupling_lag_stiffness=quadrature.coupling_lag_stiffness,
            point_radius=_shared.point_radius,
            point_mass=_shared.point_mass,
            point_mass_centre_offset=_shared.point_mass_centre_offset,
            point_outboard=quadrature.point_outboard,
            point_pitch=None,
            point_tension_moment=quadrature.point_tension_moment,
            point_lag=basis.point_lag,
            point_flap=basis.point_flap,
            point_lag_slope=basis.point_lag_slope,
            point_flap_slope=basis.point_flap_slope,
            point_torsion=basis.point_torsion,
            point_lag_curvature=basis.point_lag_curvature,
            point_flap_curvature=basis.point_flap_curvature,
            point_foreshortening=basis.foreshortening,
        )
        self._apply_operating_point(operating_point)

    def _apply_operating_point(self, operating_point: OperatingPoint) -> None:
        """Set what follows the operating point in these blade modes: the flight speed (wing airloads), the modal
        stiffness and steady load of the collective (``BladeModalBasis.stiffness_at``, ``load_at``), the pitch of the
        blade's principal axes at its quadrature points, and the residual's data. The modes, the structure and the
        other blade data are the same at every operating point."""
        parameters, _shared, basis = self.parameters, self._shared, self._basis
        self.operating_point = operating_point
        speed = parameters.flight_speed(operating_point.inflow_ratio)
        self.flight_speed = speed
        linear = with_wing_airloads(_shared.structure, parameters, _shared.wing, _shared.wing_elements,
                                    _shared.aerodynamics, speed, self.vacuum)
        stiffness, damping, mass, load = linear
        modal_damping = np.diag(2.0 * self.blade_damping_ratio * basis.frequency)
        modal_stiffness = basis.stiffness_at(operating_point.collective)
        modal_load = basis.load_at(operating_point.collective)
        for block in _shared.mode_indices:
            stiffness[np.ix_(block, block)] = modal_stiffness
            load[block] = modal_load
            damping[np.ix_(block, block)] = modal_damping
            mass[np.ix_(block, block)] = basis.torsion_mass
        self.linear_stiffness = stiffness
        self.linear_load = load  # steady propeller moment of the blade modes
        self.linear_damping = damping
        self.linear_mass = mass  # wing structure and the section torsional inertia of the blade modes
        self._coupling_pitch = basis.coupling_pitch_at(operating_point.collective)
        self._blade_data = self._blade_data._replace(
            coupling_pitch=self._coupling_pitch,
            point_pitch=_shared.quadrature.point_pitch(operating_point.collective))
        self._residual_data = system_residual_data(parameters, operating_point, _shared.flap_map,
                                                   _shared.aerodynamics, linear, self._blade_data, vacuum=self.vacuum)
        self.__dict__.pop("evaluation", None)  # the compiled residual's data follow the operating point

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
                ("wing_element_count", self.wing_element_count),
                ("aerodynamic_theory", theory_name(self.aerodynamic_theory)))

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
        hub = {dof.name for dof in self.hub.coordinates()}
        return tuple(i for i, d in enumerate(self.layout.dofs) if d.name in hub or d.kind is DofKind.BLADE_MODE)

    def with_operating_point(self, operating_point: OperatingPoint) -> "ElasticBladeModel":
        """The same system at another operating point, in the same coordinates: the blade modes are kept (a Ritz
        basis) and the modal structural stiffness follows the new collective (``BladeModalBasis.stiffness_at``), so a
        state keeps its meaning when the collective changes (inflow ramps, trim iterations). New modes come only from
        a new model or from ``about_trim_deflection``."""
        model = copy.copy(self)
        model._apply_operating_point(operating_point)
        return model

    def with_parameters(self, parameters: SystemParameters) -> "ElasticBladeModel":
        """The system with other parameters (a what-if change mid-run) in the same coordinates: the blade modes of
        this model are kept as a Ritz basis and every matrix is projected on them again with the new data (the
        modes themselves when the blade structure is unchanged), so a state keeps its physical meaning. Every
        constructor choice is kept (in vacuo, mode, torsion-mode and element counts, modes about the trim
        deflection, and a blade damping ratio given to the constructor; without one the damping is the new
        ``blade.structural_damping_ratio``)."""
        shared = _SharedData(parameters, self.layout, self.mode_count, self._shared.torsion_mode_count,
                             self._shared.element_count, self.wing_element_count, self.aerodynamic_theory)
        basis = self._basis
        if not _same_blade_structure(parameters, self.parameters):
            basis = BladeModalBasis.build(parameters, basis.collective, self.mode_count, shared.torsion_mode_count,
                                          shared.element_count, shared.quadrature, shapes=basis.shapes,
                                          beams=shared.beams)
        return ElasticBladeModel(parameters, self.operating_point, vacuum=self.vacuum, mode_count=self.mode_count,
                                 blade_damping_ratio=self._blade_damping_ratio_argument,
                                 modes_about_trim_deflection=self.modes_about_trim_deflection,
                                 wing_element_count=self.wing_element_count, aerodynamic_theory=self.aerodynamic_theory,
                                 _shared=shared, _basis=basis)

    def with_wing_elements(self, wing_element_count: int | None) -> "ElasticBladeModel":
        """The same system with the wing in ``wing_element_count`` finite elements (None: condensed), every other
        constructor choice kept (fresh blade modes, as from the constructor)."""
        return ElasticBladeModel(self.parameters, self.operating_point, vacuum=self.vacuum, mode_count=self.mode_count,
                                 torsion_mode_count=self._shared.torsion_mode_count,
                                 element_count=self._shared.element_count,
                                 blade_damping_ratio=self._blade_damping_ratio_argument,
                                 modes_about_trim_deflection=self.modes_about_trim_deflection,
                                 wing_element_count=wing_element_count, aerodynamic_theory=self.aerodynamic_theory)

    def blade_deflection(self, displacement: np.ndarray) -> np.ndarray:
        """FE DOF vector of the blade deflection Phi eta, averaged over the blades (equal in axial trim)."""
        q = np.asarray(displacement, dtype=float)
        return (self._basis.shapes @ q[self._shared.mode_indices].T).mean(axis=1)

    def about_trim_deflection(self, displacement: np.ndarray) -> tuple["ElasticBladeModel", np.ndarray] | None:
        """The model with its blade modes recomputed about the deflected trim shape (paper III.B), and the trim state
        in the new modal coordinates; None when ``modes_about_trim_deflection`` is off or in vacuo.

        The FE deflection is x* = Phi eta*, averaged over the blades (equal in axial flight); the new modes are those of
        the tangent stiffness K_s + d2 DeltaU/dx2 (x*) (``sim.structure.blade_strain_energy.coupling_tangent_stiffness``) at the same collective, and
        each blade's deflection is carried over by the mass projection eta' = Phi'^T M x (exact when x lies in the new
        modal space, a least-squares fit otherwise)."""
        if not self.modes_about_trim_deflection or self.vacuum:
            return None
        shared, basis = self._shared, self._basis
        q = np.asarray(displacement, dtype=float)
        blade_deflections = basis.shapes @ q[shared.mode_indices].T  # (FE DOFs, Nb)
        deflected = BladeModalBasis.build(self.parameters, self.operating_point.collective, self.mode_count,
                                          shared.torsion_mode_count, shared.element_count, shared.quadrature,
                                          deflection=blade_deflections.mean(axis=1), beams=shared.beams)
        mapped = q.copy()
        mapped[shared.mode_indices] = (deflected.shapes.T @ deflected.beam.mass @ blade_deflections).T
        model = ElasticBladeModel(self.parameters, self.operating_point, vacuum=self.vacuum, mode_count=self.mode_count,
                                  blade_damping_ratio=self._blade_damping_ratio_argument,
                                  modes_about_trim_deflection=True, wing_element_count=self.wing_element_count,
                                  aerodynamic_theory=self.aerodynamic_theory, _shared=shared, _basis=deflected)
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
            to_z[m, 0] = self._shared.flap_map[m]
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
        # a root flap that the constant map does not hold (a gimbal's beta_1c cos psi_m + beta_1s sin psi_m): its
        # azimuth-averaged Gram (``Hub.root_flap_gram``) joins the differential flap; its cross terms with the blade
        # modes vary with the azimuth and average to zero over a revolution (left out of the weight)
        flap_map = self._shared.flap_map
        cyclic = self.hub.root_flap_gram(self.layout) - flap_map.T @ flap_map
        label, weight = groups[1]
        groups[1] = (label, weight + nb * omega2 * flap_gram[0, 0] * cyclic)
        for label, block in (("eta0", mean), ("eta1", np.eye(nb) - mean)):
            groups.append((label, nb * omega2 * higher_to_q.T @ np.kron(block, np.eye(len(higher))) @ higher_to_q))
        return groups

    # ------------------------------------------------------------------------------------------------ residual
    def residual(self, time, displacement, velocity, acceleration) -> np.ndarray:
        """R(t, q, qdot, qddot) [N, N m or N m^(1/2) kg^(-1/2) per coordinate]; inputs (n,) or (batch, n), time a
        scalar or (batch,) (``sim.system.elastic_blades``, compiled)."""
        return self.evaluation.residual(time, displacement, velocity, acceleration)

    def jacobians(self, time, displacement, velocity, acceleration):
        """Exact K = dR/dq, C = dR/dqdot, M = dR/dqddot (automatic differentiation of the compiled residual): each
        (n, n) for one state, (batch, n, n) for inputs (batch, n); ``time`` a scalar or (batch,)."""
        return self.evaluation.jacobians(time, displacement, velocity, acceleration)

    @property
    def residual_evaluations_per_jacobian(self) -> int:
        """1: the exact Jacobians at a state cost one (differentiated) evaluation of the compiled residual."""
        return 1

    def numpy_residual(self, time, displacement, velocity, acceleration) -> np.ndarray:
        """The residual evaluated by NumPy from the same source (no compilation): the reference of the compiled one."""
        return self.evaluation.numpy_residual(time, displacement, velocity, acceleration)

    @property
    def residual_structure(self) -> SystemResidualStructure:
        """What a compiled residual is specialised on (``sim.system.system_residual``)."""
        return self._structure

    @property
    def residual_data(self) -> SystemResidualData:
        """The numbers the residual reads at this operating point and in these modes."""
        return self._residual_data

    @functools.cached_property
    def evaluation(self) -> ModelEvaluation:
        """The residual as a pure function of its structure and data, compiled, with its Jacobians (what a compiled
        solver marches)."""
        return ModelEvaluation(system_residual, self._structure, self._residual_data,
                               batch_sizes=COMPILED_BATCH_SIZES, reverse_mode=True)

    @property
    def _compiled(self):
        return self.evaluation.compiled

    @property
    def _packed_data(self):
        return self.evaluation.packed

    def _kinematics(self, t, q, qd, qdd) -> ElasticKinematics:
        return blade_kinematics(self._structure, self._residual_data, t, q, qd, qdd)

    def _positions(self, kin, radius, lag, flap, foreshortening=None) -> np.ndarray:
        return positions(kin, radius, lag, flap, foreshortening)

    def _generalize(self, kin, points, forces, lag, flap, foreshortening=None) -> np.ndarray:
        return generalized_point_forces(self._structure.blades, kin, points, forces, lag, flap, foreshortening)

    def _foreshortening_inertial_loads(self, kin, w1, w2):
        return foreshortening_inertial_loads(self._blade_data, kin, w1, w2)

    def _nonlinear_strain_energy(self, eta: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        return nonlinear_strain_energy(self._structure.blades, self._blade_data, eta)

    # ---------------------------------------------------------------------------------------- energy, geometry
    def mechanical_energy(self, time, displacement, velocity) -> np.ndarray:
        """Kinetic energy (blade mass points, section torsion, pylon and hub bodies, wing) plus strain energy [J]
        (``sim.system.system_residual.system_energy``)."""
        q = np.atleast_2d(np.asarray(displacement, dtype=float))
        qd = np.atleast_2d(np.asarray(velocity, dtype=float))
        t = np.broadcast_to(np.asarray(time, dtype=float), (q.shape[0],))
        energy = system_energy(self._structure, self._residual_data, t, q, qd)
        return energy[0] if np.ndim(displacement) == 1 else energy

    def strain_energy(self, displacement) -> np.ndarray:
        """Strain energy [J]: 1/2 q^T K q - F q of the linear structure (wing, teeter spring, blade modes with the
        propeller moment) plus the moderate-deflection bending-torsion part DeltaU and the tension-centre energy U_A
        of the blades (``sim.system.elastic_blades.nonlinear_strain_energy``)."""
        q = np.atleast_2d(np.asarray(displacement, dtype=float))
        energy = system_strain_energy(self._structure, self._residual_data, q)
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
        return system_scene(self.parameters, self._shared.layout_indices, q, kin.system, blades, wing_points)

    def blade_tip_signals(self, time, displacement) -> tuple[tuple[str, str, np.ndarray], ...]:
        """Elastic tip deflections per blade in the blade frame: flap w and lag v [m], elastic torsion phi [rad]
        (rows of ``displacement`` (T, n); they do not depend on ``time``); the hub's flap and the rigid rotations
        are separate coordinates."""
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
        """Rotor thrust [N] along the shaft and aerodynamic torque [N m] in the direction of rotation at one state
        (``sim.system.system_residual.system_rotor_loads``, compiled)."""
        thrust, torque = self.evaluation.evaluate(system_rotor_loads, float(time),
                                                  np.asarray(displacement, dtype=float), velocity, acceleration)
        return RotorLoads(thrust=float(thrust), torque=float(torque))
