"""The rigid-blade model (the paper's comparison model, its Refs. 21-22): the system residual
(``sim.system.system_residual``) with the rigid-blade component (``sim.system.rigid_blades``).

    R(t, q, qdot, qddot) = Q_inertia - Q_aero + K_s q + C_s qdot + (wing structure) = 0

Blades are rigid line masses on flap and lag hinges at the offset e (frames in ``sim.system.frames``). The flap of blade m
is beta_p + beta_0 + (-1)^m beta_T for a teetering hub (coning hinge spring on beta_0, teeter spring of eq 39 on
beta_T; blade differential coning, which coincides kinematically with teeter for hinges at the centre, is not a
separate DOF) or beta_p + beta_m for a hingeless hub. The lag spring gives the prescribed rotating lag frequency
nu_zeta(theta_0.75) of the input table (no torsion, no structural flap-lag coupling, as in Refs. 21-22).
Pitch: theta(r) = theta_0.75 + twist(r) - twist(0.75 R) + k_beta beta_G (eq 36), beta_G the teeter (or flap) angle.

The inertial generalised forces come from the position vector of every mass point (eqs 16-18) through second-order
jets (``sim.system.jets``): Q_i = int (dr/dq_i) . rddot dm, so centrifugal, Coriolis and hub-motion terms are not
written by hand. For a rigid blade r(s) = r_e + s b, so the blade integrals reduce to M_b, S_b = int m s ds,
I_b = int m s^2 ds. The pylon (mass, c.g. ahead of the wing elastic axis, inertia) and the rotating hub (polar
inertia) are the system's rigid bodies on the wing tip; the wing is the condensed cantilever of
``sim.structure.wing``. Airloads: ``sim.aerodynamics.quasi_steady`` at Gauss points between the root cut-out and the
tip, relative wind V along +x plus the frozen induced velocity along the shaft. Gravity is not modelled
(airplane-mode stability about a steady state). This module builds the data (the blade integrals, the hinge and lag
springs, the operating point) and holds the model's contract (``sim.system.models.ProprotorModel``).
"""

from __future__ import annotations

import copy
import functools
import math
from dataclasses import dataclass, replace

import numpy as np

from sim.aerodynamics.quasi_steady import QuasiSteadyStrip, SectionAerodynamics
from sim.aerodynamics.section_kinematics import AerodynamicTheory, theory_name
from sim.caveats import Caveat, CaveatKind
from sim.system.dofs import DofKind, DofLayout, blade_passage_symmetry, rigid_blade_layout, with_wing_nodes
from sim.system.hubs import Hub, build_hub
from sim.system.model_evaluation import ModelEvaluation
from sim.parameters import SystemParameters
from sim.system.rigid_blades import RigidBladeData, RigidBladeKinematics, RigidBlades
from sim.system.system_parts import (
    LayoutIndices,
    WingParts,
    aerodynamic_stations,
    mach_limit_caveat,
    LinearStructure,
    section_aerodynamics,
    wing_and_hub_structure,
    wing_parts,
    with_wing_airloads,
)
from sim.system.operating_point import OperatingPoint
from sim.system.scene import SceneGeometry, system_scene
from sim.system.system_residual import (
    RotorLoads,
    SystemResidualData,
    SystemResidualStructure,
    blade_kinematics,
    system_energy,
    system_residual,
    system_residual_data,
    system_rotor_loads,
)
from sim.structure.wing_finite_elements import WingElementTerms


@dataclass(frozen=True, eq=False)
class RigidBladeProperties:
    """Quantities derived once from the parameters (SI)."""

    blade_mass: float
    blade_first_moment: float
    blade_second_moment: float
    station_span: np.ndarray  # distance from the hinge to the aerodynamic stations [m]
    station_weight: np.ndarray  # quadrature weights [m]
    station_twist: np.ndarray  # twist(r) - twist(0.75 R) [rad]
    coning_stiffness: float
    flap_damping: float
    hub_polar_inertia: float

    @classmethod
    def from_parameters(cls, parameters: SystemParameters) -> "RigidBladeProperties":
        rotor, rigid = parameters.rotor, parameters.rigid_blade
        table = parameters.blade.section_table
        radius = rotor.radius
        offset = rigid.hinge_offset
        # mass integrals from the hinge outwards (trapezoid on the station table, refined)
        r = np.linspace(offset, radius, 2001)
        m = table.interpolate("mass_per_length", r / radius)
        s = r - offset
        blade_mass = float(np.trapezoid(m, r))
        first = float(np.trapezoid(m * s, r))
        second = float(np.trapezoid(m * s * s, r))
        stations = aerodynamic_stations(parameters)
        omega2 = rotor.rotational_speed**2
        centrifugal = offset * first / second
        coning = (rigid.coning_frequency_per_rev**2 - 1.0 - centrifugal) * second * omega2
        flap_damping = 2.0 * rigid.flap_damping_ratio * rigid.coning_frequency_per_rev * rotor.rotational_speed * second
        return cls(
            blade_mass,
            first,
            second,
            stations.radius - offset,
            stations.weight,
            stations.twist,
            coning,
            flap_damping,
            rotor.hub_polar_inertia,
        )


class RigidBladeModel:
    """Residual of the rigid-blade proprotor/pylon/wing system at one operating point (batched, vectorised)."""

    name = "rigid"
    model_aerodynamic_theory = QuasiSteadyStrip
    """The section theory of the paper's comparison model (Refs. 21-22), ``sim.aerodynamics.quasi_steady``."""

    def __init__(self, parameters: SystemParameters, operating_point: OperatingPoint, *, vacuum: bool = False,
                 wing_element_count: int | None = None,
                 aerodynamic_theory: type[SectionAerodynamics] | None = None, _shared=None):
        """``vacuum=True`` removes all airloads (rotor and wing): in-vacuo frequencies, energy checks.
        ``wing_element_count`` N: the wing in N finite elements, its internal nodes' coordinates appended
        (``sim.structure.wing_finite_elements``); None: condensed to its tip (paper III.B).
        ``aerodynamic_theory``: the blade section theory (a class with the interface of
        ``sim.aerodynamics.section_kinematics.AerodynamicTheory``, built from the section data); None: the model's
        own, ``model_aerodynamic_theory``."""
        self.aerodynamic_theory = aerodynamic_theory or self.model_aerodynamic_theory
        self.parameters = parameters
        self.operating_point = operating_point
        self.vacuum = vacuum
        self.wing_element_count = wing_element_count
        rotor = parameters.rotor
        self.blade_count = rotor.blade_count
        self.hub: Hub = build_hub(rotor)
        self.layout: DofLayout = with_wing_nodes(rigid_blade_layout(rotor.blade_count, self.hub.coordinates()),
                                                 wing_element_count)
        self.dimension = self.layout.count
        if _shared is None:
            _shared = _SharedData.build(parameters, self.layout, wing_element_count, self.aerodynamic_theory)
        self._shared = _shared
        props = _shared.properties
        self._structure = SystemResidualStructure(_shared.layout_indices, self.blade_count,
                                                  RigidBlades(tuple(int(i) for i in _shared.lag_indices)),
                                                  self.hub.root_flap(self.layout))
        self._blade_data = RigidBladeData(
            hinge_offset=parameters.rigid_blade.hinge_offset,
            blade_mass=props.blade_mass,
            blade_first_moment=props.blade_first_moment,
            blade_second_moment=props.blade_second_moment,
            station_span=props.station_span,
            station_weight=props.station_weight,
            station_twist=props.station_twist,
            own_flap_map=_shared.own_flap_map,
            own_pitch_flap_map=_shared.own_pitch_flap_map,
        )
        self._apply_operating_point(operating_point)

    def _apply_operating_point(self, operating_point: OperatingPoint) -> None:
        """Set what follows the operating point: the flight speed (wing airloads), the lag frequency of the
        collective (its table) and the residual's data. Everything else is the same at every operating point."""
        parameters, rotor, _shared = self.parameters, self.parameters.rotor, self._shared
        self.operating_point = operating_point
        speed = parameters.flight_speed(operating_point.inflow_ratio)
        self.flight_speed = speed
        props = _shared.properties
        nu_lag = parameters.rotor.lag_frequency_factor * np.interp(
            math.degrees(operating_point.collective),
            parameters.rigid_blade.lag_table_collective_deg,
            parameters.rigid_blade.lag_table_frequency_per_rev,
        )
        omega = rotor.rotational_speed
        centrifugal = parameters.rigid_blade.hinge_offset * props.blade_first_moment / props.blade_second_moment
        self.lag_frequency_per_rev = float(nu_lag)
        lag_stiffness = (nu_lag**2 - centrifugal) * props.blade_second_moment * omega**2
        lag_damping = 2.0 * parameters.rigid_blade.lag_damping_ratio * nu_lag * omega * props.blade_second_moment
        linear = with_wing_airloads(_shared.structure, parameters, _shared.wing, _shared.wing_elements,
                                    _shared.aerodynamics, speed, self.vacuum)
        stiffness, damping = linear.stiffness, linear.damping
        for i in _shared.lag_indices:
            stiffness[i, i] += lag_stiffness
            damping[i, i] += lag_damping
        self.linear_stiffness = stiffness
        self.linear_damping = damping
        self.linear_mass = linear.mass  # the wing structure
        self.linear_load = linear.load
        self._residual_data = system_residual_data(
            parameters, operating_point, _shared.hub_flap_map, _shared.aerodynamics,
            linear._replace(stiffness=stiffness, damping=damping), self._blade_data, vacuum=self.vacuum)
        self.__dict__.pop("evaluation", None)  # the compiled residual's data follow the operating point

    @property
    def wing_structure(self) -> tuple[np.ndarray, np.ndarray]:
        """(mass, stiffness) on the six tip DOFs for the in-vacuo, non-rotating wing modes (rotor as a rigid lump)."""
        return self._shared.wing.lumped_mass, self._shared.wing.wing.stiffness

    @property
    def options(self) -> tuple:
        """The constructor's choices beyond the parameters (they change the analyses: part of a cache key)."""
        return (("vacuum", self.vacuum), ("wing_element_count", self.wing_element_count),
                ("aerodynamic_theory", theory_name(self.aerodynamic_theory)))

    @property
    def analysed_parameters(self) -> SystemParameters:
        """The parameters that enter this model's analyses (part of a cache key): all but the elastic-blade group,
        which no part of the rigid-blade model reads (so configurations differing only there share rigid points)."""
        return replace(self.parameters, elastic_blade=None)

    def tracking_map(self) -> np.ndarray:
        """(n, n) map of a displacement perturbation to the coordinates used to follow modes from point to point
        (``sim.solvers.mode_naming``): every coordinate itself, translations per rotor radius."""
        radius = self.parameters.rotor.radius
        return np.diag([1.0 / radius if dof.unit == "m" else 1.0 for dof in self.layout.dofs])

    def operating_point_caveats(self) -> tuple[Caveat, ...]:
        """Inputs held at the edge of their range at this operating point: the lag-frequency table read beyond its
        collectives (``np.interp`` holds the end value), the Mach correction held at ``air.mach_limit``."""
        caveats = []
        table = self.parameters.rigid_blade.lag_table_collective_deg
        collective_deg = math.degrees(self.operating_point.collective)
        if not table[0] <= collective_deg <= table[-1]:
            caveats.append(Caveat(
                CaveatKind.EXTRAPOLATED, "lag frequency table",
                f"collective {collective_deg:.2f} deg lies outside rigid_blade.lag_table_collective_deg "
                f"[{table[0]:g}, {table[-1]:g}] deg; the lag frequency is held at the table's end value "
                f"{self.lag_frequency_per_rev:.4g}/rev: extend the table", self.operating_point.inflow_ratio))
        if not self.vacuum:
            mach = mach_limit_caveat(self.parameters, self.operating_point.inflow_ratio,
                                     self.operating_point.induced_velocity)
            if mach is not None:
                caveats.append(mach)
        return tuple(caveats)

    @property
    def blade_flap_inertia_about_hinge(self) -> float:
        return self._shared.properties.blade_second_moment

    def blade_passage_symmetry(self) -> np.ndarray:
        """The signed permutation of one blade passage (``sim.system.dofs.blade_passage_symmetry``)."""
        return blade_passage_symmetry(self.layout, self.blade_count)

    def about_trim_deflection(self, displacement: np.ndarray) -> None:
        """None: rigid blades have no modes to recompute about the trim deflection."""
        return None

    def rotor_label_weights(self) -> None:
        """None: the rotor label groups come from the flap and lag coordinates of the layout (``sim.solvers.mode_labels``)."""
        return None

    @property
    def trim_coordinates(self) -> tuple[int, ...]:
        """Coordinates solved for in the windmill trim: the rotor's (hub flap and blade) coordinates."""
        hub = {dof.name for dof in self.hub.coordinates()}
        kinds = (DofKind.CONING, DofKind.BLADE_FLAP, DofKind.BLADE_LAG)
        return tuple(i for i, d in enumerate(self.layout.dofs) if d.name in hub or d.kind in kinds)

    def with_operating_point(self, operating_point: OperatingPoint) -> "RigidBladeModel":
        """The same system at another operating point: a copy of this model with the operating point's parts
        (``_apply_operating_point``) set again, everything else shared."""
        model = copy.copy(self)
        model._apply_operating_point(operating_point)
        return model

    def with_parameters(self, parameters: SystemParameters) -> "RigidBladeModel":
        """The system with other parameters at the same operating point (a what-if change; same coordinates)."""
        return RigidBladeModel(parameters, self.operating_point, vacuum=self.vacuum,
                               wing_element_count=self.wing_element_count, aerodynamic_theory=self.aerodynamic_theory)

    def with_wing_elements(self, wing_element_count: int | None) -> "RigidBladeModel":
        """The same system with the wing in ``wing_element_count`` finite elements (None: condensed)."""
        return RigidBladeModel(self.parameters, self.operating_point, vacuum=self.vacuum,
                               wing_element_count=wing_element_count, aerodynamic_theory=self.aerodynamic_theory)

    def with_collective(self, collective: float) -> "RigidBladeModel":
        return self.with_operating_point(replace(self.operating_point, collective=collective))

    # ------------------------------------------------------------------------------------------------ residual
    def residual(self, time, displacement, velocity, acceleration) -> np.ndarray:
        """R(t, q, qdot, qddot) [N or N m per coordinate]; inputs (n,) or (batch, n), time scalar or (batch,)."""
        return self.evaluation.residual(time, displacement, velocity, acceleration)

    def jacobians(self, time, displacement, velocity, acceleration) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Exact K = dR/dq, C = dR/dqdot, M = dR/dqddot (automatic differentiation of the compiled residual): each
        (n, n) for one state, (batch, n, n) for inputs (batch, n); ``time`` a scalar or (batch,)."""
        return self.evaluation.jacobians(time, displacement, velocity, acceleration)

    @property
    def residual_evaluations_per_jacobian(self) -> int:
        """1: the exact Jacobians at a state cost one (differentiated) evaluation of the compiled residual."""
        return 1

    def numpy_residual(self, time, displacement, velocity, acceleration) -> np.ndarray:
        """The residual evaluated by NumPy from the same source (no compilation): the reference of the compiled
        one, and what one-off evaluations may use."""
        return self.evaluation.numpy_residual(time, displacement, velocity, acceleration)

    @functools.cached_property
    def evaluation(self) -> ModelEvaluation:
        """The residual as a pure function of its structure and data, compiled, with its Jacobians (what a compiled
        solver marches)."""
        return ModelEvaluation(system_residual, self._structure, self._residual_data, reverse_mode=True)

    @property
    def _compiled(self):
        return self.evaluation.compiled

    @property
    def _packed_data(self):
        return self.evaluation.packed

    def _kinematics(self, t, q, qd, qdd) -> RigidBladeKinematics:
        return blade_kinematics(self._structure, self._residual_data, t, q, qd, qdd)

    @property
    def residual_data(self) -> SystemResidualData:
        """The numbers the residual reads at this operating point (``sim.system.system_residual``)."""
        return self._residual_data

    @property
    def residual_structure(self) -> SystemResidualStructure:
        """The residual's structure: what a compiled residual is specialised on (``sim.system.system_residual``)."""
        return self._structure

    # ---------------------------------------------------------------------------------------- energy, geometry
    def mechanical_energy(self, time, displacement, velocity) -> np.ndarray:
        """Kinetic energy in the inertial frame plus strain energy of the springs [J] (batched,
        ``sim.system.system_residual.system_energy``): the blades' T = sum 1/2 (M_b |v_e|^2 + 2 S_b v_e . bdot +
        I_b |bdot|^2), the pylon and hub rigid bodies, the wing's 1/2 qdot^T M_w qdot, and U = 1/2 q^T K_s q (wing,
        hub and hinge springs). Conserved in vacuum without damping (the rotor is free, so nothing does work on the
        system)."""
        q = np.atleast_2d(np.asarray(displacement, dtype=float))
        qd = np.atleast_2d(np.asarray(velocity, dtype=float))
        t = np.broadcast_to(np.asarray(time, dtype=float), (q.shape[0],))
        energy = system_energy(self._structure, self._residual_data, t, q, qd)
        return energy[0] if np.ndim(displacement) == 1 else energy

    def blade_tip_signals(self, time, displacement) -> tuple[tuple[str, str, np.ndarray], ...]:
        """Blade flap and lag angles [rad] per blade (``blade_<m>/flap_angle``: precone, the hub's root flap and the
        blade's own; ``blade_<m>/lag_angle``) at ``time`` (T,) [s] and ``displacement`` (T, n); rigid blades have no
        torsion and no tip deflection of their own."""
        q = np.atleast_2d(np.asarray(displacement, dtype=float))
        t = np.broadcast_to(np.asarray(time, dtype=float), (q.shape[0],))
        zeros = np.zeros_like(q)
        flap = (self._kinematics(t, q, zeros, zeros).system.root_flap[0]
                + q @ self._shared.own_flap_map.T)
        signals = []
        for m in range(self.blade_count):
            signals.append((f"blade_{m + 1}/flap_angle", "rad", flap[:, m]))
            signals.append((f"blade_{m + 1}/lag_angle", "rad", q[:, self.layout.index(f"lag_{m + 1}")]))
        return tuple(signals)

    def scene(self, time, displacement, *, wing_points: int = 11) -> SceneGeometry:
        """Points of the deformed geometry (inertial frame, origin at the undeformed wing tip) at each sample; the
        blades as lines from their hinges to the tip."""
        q = np.atleast_2d(np.asarray(displacement, dtype=float))
        t = np.broadcast_to(np.asarray(time, dtype=float), (q.shape[0],))
        zeros = np.zeros_like(q)
        kin = self._kinematics(t, q, zeros, zeros)
        span = np.array([0.0, self.parameters.rotor.radius - self.parameters.rigid_blade.hinge_offset])
        blades = kin.hinge[0][:, :, None, :] + span[None, None, :, None] * kin.axis[0][:, :, None, :]
        return system_scene(self.parameters, self._shared.layout_indices, q, kin.system, blades, wing_points)

    # ---------------------------------------------------------------------------------------- rotor loads
    def rotor_loads(self, time, displacement, velocity, acceleration) -> RotorLoads:
        """Rotor thrust [N] (along the shaft, forward positive) and aerodynamic torque [N m] (in the direction of
        rotation: positive drives the rotor) at one state (``system_rotor_loads``, compiled)."""
        thrust, torque = self.evaluation.evaluate(system_rotor_loads, float(time),
                                                  np.asarray(displacement, dtype=float), velocity, acceleration)
        return RotorLoads(thrust=float(thrust), torque=float(torque))


@dataclass(frozen=True, eq=False)
class _SharedData:
    """Everything that does not depend on the operating point."""

    properties: RigidBladeProperties
    wing: WingParts
    structure: LinearStructure  # the wing, the hub's springs and the blades' own flap (coning) hinge springs
    hub_flap_map: np.ndarray  # (Nb, n): G of a hub whose root flap is beta_G = G q (``Hub.root_flap_map``)
    own_flap_map: np.ndarray  # (Nb, n): the blades' own flap coordinates
    own_pitch_flap_map: np.ndarray  # (Nb, n): k_beta times the flap of the blades' own hinges where coupled
    lag_indices: np.ndarray
    layout_indices: LayoutIndices
    aerodynamics: AerodynamicTheory
    wing_elements: WingElementTerms | None  # the wing in finite elements, None: condensed

    @classmethod
    def build(cls, parameters: SystemParameters, layout: DofLayout, wing_element_count: int | None,
              aerodynamic_theory: type[SectionAerodynamics]) -> "_SharedData":
        props = RigidBladeProperties.from_parameters(parameters)
        rotor = parameters.rotor
        hub: Hub = build_hub(rotor)
        nb = rotor.blade_count
        # the hub's root flap beta_G (pitch-flap coupled, eq 36) plus the blades' flap hinges: a collective coning
        # where the hub's teeter is the differential flap (not coupled: k_beta acts on beta_G), else one hinge per
        # blade, whose flap is that blade's beta_G (coupled)
        n = layout.count
        own_flap, own_pitch_flap = np.zeros((nb, n)), np.zeros((nb, n))
        stiffness, damping = np.zeros((n, n)), np.zeros((n, n))
        if DofKind.CONING in {dof.kind for dof in layout.dofs}:
            coning = layout.index("coning")
            own_flap[:, coning] = 1.0
            stiffness[coning, coning] = nb * props.coning_stiffness
            damping[coning, coning] = nb * props.flap_damping
        else:
            for m in range(nb):
                i = layout.index(f"flap_{m + 1}")
                own_flap[m, i] = 1.0
                own_pitch_flap[m, i] = rotor.pitch_flap_coupling
                stiffness[i, i] = props.coning_stiffness
                damping[i, i] = props.flap_damping
        rotor_polar = nb * props.blade_second_moment + props.hub_polar_inertia
        parts = wing_parts(parameters, nb * props.blade_mass, rotor_polar)
        wing_elements = None
        if wing_element_count is not None:
            wing_elements = WingElementTerms.build(parameters, parts.lumped_mass, n, wing_element_count)
        structure = wing_and_hub_structure(n, parts, wing_elements, hub.springs(layout, props.blade_second_moment))
        return cls(
            props,
            parts,
            structure._replace(stiffness=structure.stiffness + stiffness, damping=structure.damping + damping),
            hub.root_flap_map(layout),
            own_flap,
            own_pitch_flap,
            np.array(layout.indices(DofKind.BLADE_LAG)),
            LayoutIndices.of(layout),
            section_aerodynamics(parameters, aerodynamic_theory),
            wing_elements,
        )
