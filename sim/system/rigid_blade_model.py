"""The rigid-blade model (the paper's comparison model, its Refs. 21-22) as one nonlinear residual.

    R(t, q, qdot, qddot) = Q_inertia - Q_aero + K_s q + C_s qdot + (wing structure) = 0

Blades are rigid line masses on flap and lag hinges at the offset e (frames in ``sim.system.frames``). The flap of blade m
is beta_p + beta_0 + (-1)^m beta_T for a teetering hub (coning hinge spring on beta_0, teeter spring of eq 39 on
beta_T; blade differential coning, which coincides kinematically with teeter for hinges at the centre, is not a
separate DOF) or beta_p + beta_m for a hingeless hub. The lag spring gives the prescribed rotating lag frequency
nu_zeta(theta_0.75) of the input table (no torsion, no structural flap-lag coupling, as in Refs. 21-22).
Pitch: theta(r) = theta_0.75 + twist(r) - twist(0.75 R) + k_beta beta_G (eq 36), beta_G the teeter (or flap) angle.

The inertial generalised forces come from the position vector of every mass point (eqs 16-18) through second-order
jets (``sim.system.jets``): Q_i = int (dr/dq_i) . rddot dm, so centrifugal, Coriolis and hub-motion terms are not written by
hand. For a rigid blade r(s) = r_e + s b, so the blade integrals reduce to M_b, S_b = int m s ds, I_b = int m s^2 ds.
The pylon (mass, c.g. ahead of the wing elastic axis, inertia) and the rotating hub (polar inertia) are rigid bodies
on the wing tip; the wing is the condensed cantilever of ``sim.structure.wing``. Airloads: ``sim.aerodynamics.quasi_steady`` at Gauss points
between the root cut-out and the tip, relative wind V along +x plus the frozen induced velocity along the shaft.
Gravity is not modelled (airplane-mode stability about a steady state).
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass, replace
from typing import NamedTuple

import numpy as np

from sim.system import jets
from sim.aerodynamics.quasi_steady import QuasiSteadyStrip, SectionAerodynamics
from sim.aerodynamics.section_kinematics import AerodynamicTheory, SectionKinematics, theory_name
from sim.caveats import Caveat, CaveatKind
from sim.system.dofs import DofKind, DofLayout, blade_passage_symmetry, rigid_blade_layout, with_wing_nodes
from sim.system.hubs import Hub, build_hub
from sim.system.model_evaluation import ModelEvaluation
from sim.parameters import HubType, SystemParameters
from sim.system.rotor_kinematics import (
    RotorFrames,
    flapped_frames,
    pitch_flap,
    pylon_and_hub_inertial_forces,
    root_flap,
    rotor_frames,
    station_air_motion,
)
from sim.system.system_parts import (
    LayoutIndices,
    WingTipMotion,
    aerodynamic_stations,
    mach_limit_caveat,
    section_aerodynamics,
    wing_line,
    wing_planform,
    wing_parts,
    wing_tip_motion,
)
from sim.structure.wing import CondensedWing
from sim.structure.wing_finite_elements import WingElementTerms


@dataclass(frozen=True)
class OperatingPoint:
    """Flight condition and control: inflow ratio lambda = V/(Omega R), collective at 0.75 R [rad], induced velocity."""

    inflow_ratio: float
    collective: float
    induced_velocity: float = 0.0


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
        self.teetering = rotor.hub is HubType.TEETERING
        self.hub: Hub = build_hub(rotor)
        self.layout: DofLayout = with_wing_nodes(rigid_blade_layout(rotor.blade_count, self.hub.coordinates()),
                                                 wing_element_count)
        self.dimension = self.layout.count
        if _shared is None:
            _shared = _SharedData.build(parameters, self.layout, wing_element_count, self.aerodynamic_theory)
        self._shared = _shared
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
        aerodynamic_state = (0.0 if vacuum else speed, parameters.air_density,
                             float(_shared.aerodynamics.compressibility_factor(np.array(speed))))
        wing_aero_k, wing_aero_c = _shared.wing.aerodynamic_matrices(*aerodynamic_state)
        n = self.dimension
        stiffness = _shared.structural_stiffness.copy()
        damping = _shared.structural_damping.copy()
        for i in self.layout.indices(DofKind.BLADE_LAG):
            stiffness[i, i] += lag_stiffness
            damping[i, i] += lag_damping
        stiffness[:6, :6] += wing_aero_k
        damping[:6, :6] += wing_aero_c
        if _shared.wing_elements is not None:
            _shared.wing_elements.add_aerodynamics(damping, stiffness, *aerodynamic_state)
        self.linear_stiffness = stiffness
        self.linear_damping = damping
        assert stiffness.shape == (n, n)
        self._structure = RigidResidualStructure(_shared.layout_indices, self.blade_count,
                                                 tuple(int(i) for i in _shared.lag_indices), vacuum)
        pylon = parameters.pylon
        hub_inertia = props.hub_polar_inertia
        self._residual_data = RigidResidualData(
            rotational_speed=omega,
            precone=rotor.precone,
            hinge_offset=parameters.rigid_blade.hinge_offset,
            mast_height=pylon.mast_height,
            pylon_centre_of_mass_forward=pylon.centre_of_mass_forward_of_elastic_axis,
            pylon_mass=pylon.mass,
            pylon_inertia=np.diag([pylon.roll_inertia, pylon.pitch_inertia, pylon.yaw_inertia]),
            hub_inertia=np.diag([0.5 * hub_inertia, 0.5 * hub_inertia, hub_inertia]),
            blade_mass=props.blade_mass,
            blade_first_moment=props.blade_first_moment,
            blade_second_moment=props.blade_second_moment,
            station_span=props.station_span,
            station_weight=props.station_weight,
            station_twist=props.station_twist,
            flap_map=_shared.flap_map,
            pitch_flap_map=_shared.pitch_flap_map,
            flight_speed=speed,
            induced_velocity=operating_point.induced_velocity,
            collective=operating_point.collective,
            aerodynamics=_shared.aerodynamics,
            linear_stiffness=stiffness,
            linear_damping=damping,
            wing_mass=_shared.wing_mass,
        )

    @property
    def wing_structure(self) -> tuple[np.ndarray, np.ndarray]:
        """(mass, stiffness) on the six tip DOFs for the in-vacuo, non-rotating wing modes (rotor as a rigid lump)."""
        return self._shared.lumped_wing_mass, self._shared.wing.stiffness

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
        kinds = (DofKind.TEETER, DofKind.CONING, DofKind.BLADE_FLAP, DofKind.BLADE_LAG)
        return tuple(i for i, d in enumerate(self.layout.dofs) if d.kind in kinds)

    def with_operating_point(self, operating_point: OperatingPoint) -> "RigidBladeModel":
        """The same system at another operating point (shares the precomputed data)."""
        return RigidBladeModel(self.parameters, operating_point, vacuum=self.vacuum,
                               wing_element_count=self.wing_element_count, aerodynamic_theory=self.aerodynamic_theory,
                               _shared=self._shared)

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
        return ModelEvaluation(rigid_residual, self._structure, self._residual_data)

    @property
    def _compiled(self):
        return self.evaluation.compiled

    @property
    def _packed_data(self):
        return self.evaluation.packed

    def _kinematics(self, t, q, qd, qdd) -> "_Kinematics":
        return _kinematics(self._structure, self.residual_data, t, q, qd, qdd)

    @property
    def residual_data(self) -> "RigidResidualData":
        """The numbers the residual reads at this operating point (``rigid_residual``)."""
        return self._residual_data

    @property
    def residual_structure(self) -> "RigidResidualStructure":
        """The residual's structure: what a compiled residual is specialised on (``rigid_residual``)."""
        return self._structure

    # ---------------------------------------------------------------------------------------- energy, geometry
    def mechanical_energy(self, time, displacement, velocity) -> np.ndarray:
        """Kinetic energy in the inertial frame plus strain energy of the springs [J] (batched).

        T = sum_blades 1/2 (M_b |v_e|^2 + 2 S_b v_e . bdot + I_b |bdot|^2) + pylon and hub rigid bodies + wing
        1/2 qdot^T M_w qdot; U = 1/2 q^T K_s q (wing, hub and lag springs). Conserved in vacuum without damping (the
        rotor is free, so nothing does work on the system).
        """
        q = np.atleast_2d(np.asarray(displacement, dtype=float))
        qd = np.atleast_2d(np.asarray(velocity, dtype=float))
        t = np.broadcast_to(np.asarray(time, dtype=float), (q.shape[0],))
        kin = self._kinematics(t, q, qd, np.zeros_like(q))
        props = self._shared.properties
        v_e, b_dot = kin.hinge[1], kin.axis[1]
        blades = 0.5 * np.sum(
            props.blade_mass * np.sum(v_e * v_e, -1)
            + 2.0 * props.blade_first_moment * np.sum(v_e * b_dot, -1)
            + props.blade_second_moment * np.sum(b_dot * b_dot, -1),
            axis=-1,
        )
        pylon = self.parameters.pylon
        v_c = kin.pylon_centre[1]
        energy = blades + 0.5 * pylon.mass * np.sum(v_c * v_c, -1)
        j = props.hub_polar_inertia
        for rotation, inertia in (
            (kin.wing_rotation, np.diag([pylon.roll_inertia, pylon.pitch_inertia, pylon.yaw_inertia])),
            (kin.hub_rotation, np.diag([0.5 * j, 0.5 * j, j])),
        ):
            omega, _ = jets.angular_velocity(rotation)
            body = np.einsum("bji,bj->bi", rotation[0], omega)
            energy = energy + 0.5 * np.einsum("bi,ij,bj->b", body, inertia, body)
        energy = energy + 0.5 * np.einsum("bi,ij,bj->b", qd, self._shared.wing_mass, qd)
        energy = energy + 0.5 * np.einsum("bi,ij,bj->b", q, self.linear_stiffness, q)
        return energy[0] if np.ndim(displacement) == 1 else energy

    def blade_tip_signals(self, displacement) -> tuple[tuple[str, str, np.ndarray], ...]:
        """Blade flap and lag angles [rad] per blade (``blade_<m>/flap_angle``, ``blade_<m>/lag_angle``; rows of
        ``displacement`` (T, n)); rigid blades have no torsion and no tip deflection of their own."""
        q = np.atleast_2d(np.asarray(displacement, dtype=float))
        flap = q @ self._shared.flap_map.T + self.parameters.rotor.precone
        signals = []
        for m in range(self.blade_count):
            signals.append((f"blade_{m + 1}/flap_angle", "rad", flap[:, m]))
            signals.append((f"blade_{m + 1}/lag_angle", "rad", q[:, self.layout.index(f"lag_{m + 1}")]))
        return tuple(signals)

    def scene(self, time, displacement, *, wing_points: int = 11) -> "SceneGeometry":
        """Points of the deformed geometry (inertial frame, origin at the undeformed wing tip) at each sample."""
        q = np.atleast_2d(np.asarray(displacement, dtype=float))
        t = np.broadcast_to(np.asarray(time, dtype=float), (q.shape[0],))
        zeros = np.zeros_like(q)
        kin = self._kinematics(t, q, zeros, zeros)
        wing = wing_line(self.parameters, q, self._shared.layout_indices, wing_points)
        leading, trailing = wing_planform(self.parameters, q, self._shared.layout_indices, wing_points)
        hub = kin.hub[0]
        pylon = np.stack([q[:, 0:3], hub], axis=1)
        radius = self.parameters.rotor.radius - self.parameters.rigid_blade.hinge_offset
        span = np.array([0.0, radius])
        blades = kin.hinge[0][:, :, None, :] + span[None, None, :, None] * kin.axis[0][:, :, None, :]
        return SceneGeometry(wing, leading, trailing, pylon, hub, kin.hub_rotation[0], blades)

    # ---------------------------------------------------------------------------------------- rotor loads
    def rotor_loads(self, time, displacement, velocity, acceleration) -> "RotorLoads":
        """Rotor thrust [N] (along the shaft, forward positive) and aerodynamic torque [N m] (in the direction of
        rotation: positive drives the rotor) at one state (``rigid_rotor_loads``, compiled)."""
        thrust, torque = self.evaluation.evaluate(rigid_rotor_loads, float(time), np.asarray(displacement, dtype=float),
                                                   velocity, acceleration)
        return RotorLoads(thrust=float(thrust), torque=float(torque))


@dataclass(frozen=True, eq=False)
class SceneGeometry:
    """Deformed geometry per sample [m]: wing elastic axis (T, k, 3) root to tip, the wing's leading and trailing
    edges at the same stations (T, k, 3), pylon line (T, 2, 3) tip to hub, hub (T, 3), rotating hub frame (T, 3, 3)
    (columns: hub axes in inertial components, the third along the shaft), blades (T, N_b, k_b, 3)."""

    wing_line: np.ndarray
    wing_leading_edge: np.ndarray
    wing_trailing_edge: np.ndarray
    pylon_line: np.ndarray
    hub: np.ndarray
    hub_frame: np.ndarray
    blade_lines: np.ndarray


@dataclass(frozen=True)
class RotorLoads:
    thrust: float
    torque: float


@dataclass(frozen=True)
class _Kinematics:
    motion: WingTipMotion
    frames: RotorFrames
    wing_rotation: np.ndarray
    pylon_centre: np.ndarray
    hub: np.ndarray
    hub_rotation: np.ndarray
    hinge: np.ndarray
    blade_frame: np.ndarray
    axis: np.ndarray
    pitch_flap: np.ndarray
    hinge_partial: np.ndarray
    axis_partial: np.ndarray
    blade_angular_partial: np.ndarray  # (B, n, Nb, 3): d omega_blade / d qdot_i

    @property
    def pylon_partial(self) -> np.ndarray:
        """(B, n, 3): dr/dq_i of the pylon's mass centre (the partial velocities its inertial forces use)."""
        return self.motion.partials(self.pylon_centre[0])


@dataclass(frozen=True, eq=False)
class _SharedData:
    """Everything that does not depend on the operating point."""

    properties: RigidBladeProperties
    wing: CondensedWing
    wing_mass: np.ndarray  # (n, n): wing structure mass on the tip DOFs
    structural_stiffness: np.ndarray
    structural_damping: np.ndarray
    flap_map: np.ndarray  # (Nb, n): blade flap angle (without precone) = flap_map @ q
    pitch_flap_map: np.ndarray  # (Nb, n): k_beta beta_G = pitch_flap_map @ q
    lag_indices: np.ndarray
    layout_indices: LayoutIndices
    aerodynamics: AerodynamicTheory
    wing_mode_frequencies: np.ndarray
    lumped_wing_mass: np.ndarray  # (6, 6) wing + pylon + rotor as a rigid lump at the hub (in-vacuo wing modes)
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
        hub_flap = hub.root_flap_map(layout)
        pitch_flap_map = rotor.pitch_flap_coupling * hub_flap
        flap_map = hub_flap.copy()
        springs = hub.springs(layout, props.blade_second_moment)
        stiffness, damping = springs.stiffness.copy(), springs.damping.copy()
        if DofKind.CONING in {dof.kind for dof in layout.dofs}:
            coning = layout.index("coning")
            flap_map[:, coning] = 1.0
            stiffness[coning, coning] = nb * props.coning_stiffness
            damping[coning, coning] = nb * props.flap_damping
        else:
            for m in range(nb):
                i = layout.index(f"flap_{m + 1}")
                flap_map[m, i] = 1.0
                pitch_flap_map[m, i] = rotor.pitch_flap_coupling
                stiffness[i, i] = props.coning_stiffness
                damping[i, i] = props.flap_damping
        rotor_polar = nb * props.blade_second_moment + props.hub_polar_inertia
        parts = wing_parts(parameters, nb * props.blade_mass, rotor_polar)
        wing = parts.wing
        stiffness[:6, :6] += wing.stiffness
        wing_mass = np.zeros((n, n))
        wing_mass[:6, :6] = wing.mass
        damping[:6, :6] += parts.damping
        wing_elements = None
        if wing_element_count is not None:
            wing_elements = WingElementTerms.build(parameters, parts.lumped_mass, n, wing_element_count)
            wing_elements.add_structure(wing_mass, damping, stiffness)
        aerodynamics = section_aerodynamics(parameters, aerodynamic_theory)
        lumped, wing_frequencies = parts.lumped_mass, parts.mode_frequencies
        indices = LayoutIndices.of(layout)
        return cls(
            props,
            wing,
            wing_mass,
            stiffness,
            damping,
            flap_map,
            pitch_flap_map,
            np.array(layout.indices(DofKind.BLADE_LAG)),
            indices,
            aerodynamics,
            wing_frequencies,
            lumped,
            wing_elements,
        )



@dataclass(frozen=True)
class RigidResidualStructure:
    """What the rigid-blade residual is specialised on (hashable; a compiled residual is built once per structure):
    the layout's wing-tip and azimuth indices, the blade count, the lag coordinates, whether airloads act."""

    layout_indices: LayoutIndices
    blade_count: int
    lag_indices: tuple[int, ...]
    vacuum: bool


class RigidResidualData(NamedTuple):
    """Every number the rigid-blade residual reads, SI (a pytree: the compiled residual takes it as an argument, so
    that another operating point or parameter set reuses the compiled code)."""

    rotational_speed: float
    precone: float
    hinge_offset: float
    mast_height: float
    pylon_centre_of_mass_forward: float
    pylon_mass: float
    pylon_inertia: np.ndarray  # (3, 3) body axes
    hub_inertia: np.ndarray  # (3, 3) hub axes
    blade_mass: float
    blade_first_moment: float
    blade_second_moment: float
    station_span: np.ndarray  # (K,) from the hinge [m]
    station_weight: np.ndarray  # (K,) [m]
    station_twist: np.ndarray  # (K,) [rad]
    flap_map: np.ndarray  # (Nb, n)
    pitch_flap_map: np.ndarray  # (Nb, n)
    flight_speed: float
    induced_velocity: float
    collective: float
    aerodynamics: AerodynamicTheory
    linear_stiffness: np.ndarray  # (n, n)
    linear_damping: np.ndarray  # (n, n)
    wing_mass: np.ndarray  # (n, n)


def rigid_residual(structure: RigidResidualStructure, data: RigidResidualData, t, q, qd, qdd):
    """R = Q_inertia - Q_aero + K_s q + C_s qdot + M_w qddot (module docstring) for (B,) times and (B, n) states;
    NumPy or JAX arrays (``sim.system.jets.namespace``)."""
    kin = _kinematics(structure, data, t, q, qd, qdd)
    inertia = _inertial_forces(data, kin, structure.layout_indices)
    aero = 0.0 if structure.vacuum else _aerodynamic_forces(data, kin)[0]
    structural = q @ data.linear_stiffness.T + qd @ data.linear_damping.T + qdd @ data.wing_mass.T
    return inertia - aero + structural


def rigid_rotor_loads(structure: RigidResidualStructure, data: RigidResidualData, t, q, qd, qdd):
    """(B, 2): rotor thrust along the shaft [N] and the aerodynamic torque on the rotor azimuth [N m] (positive drives
    the rotor)."""
    xp = jets.namespace(t, q, qd, qdd)
    kin = _kinematics(structure, data, t, q, qd, qdd)
    generalized, resultant = _aerodynamic_forces(data, kin)
    shaft = kin.hub_rotation[0, :, :, 2]
    thrust = xp.sum(resultant * shaft, axis=-1)
    return xp.stack([thrust, generalized[:, structure.layout_indices.rotor_azimuth]], axis=-1)


def _kinematics(structure: RigidResidualStructure, data: RigidResidualData, t, q, qd, qdd) -> _Kinematics:
    """Jets (value, rate, acceleration) of the actual motion and partial velocities dr/dq_i.

    Partial velocities are geometric: a point p downstream of a rotational joint of world axis a through the
    point o moves by dp/dtheta = a x (p - o); translations move every point by their unit vector.
    """
    xp = jets.namespace(t, q, qd, qdd)
    index = structure.layout_indices
    blade_count = structure.blade_count
    lag_indices = np.array(structure.lag_indices)
    q_jet = xp.stack([q, qd, qdd])  # (3, B, n)
    motion = wing_tip_motion(data.mast_height, data.pylon_centre_of_mass_forward, q_jet, index)
    hub = motion.hub
    frames = rotor_frames(motion, q_jet, t, data.rotational_speed, blade_count, index)
    rotating = frames.rotating  # (3, B, Nb, 3, 3)
    # flap hinges at the offset e: the hub's root flap beta_G and the blade's own flap coordinates (data.flap_map)
    flapped = flapped_frames(frames, root_flap(q_jet, data.flap_map, data.precone))
    blade_frame = jets.matmul(flapped, jets.rotation(2, q_jet[..., lag_indices]))
    axis = blade_frame[..., :, 0]  # (3, B, Nb, 3)
    hinge = hub[:, :, None, :] + data.hinge_offset * rotating[..., :, 0]

    tip_axes = motion.tip_axes  # world rotation axis of each wing-tip rotation DOF (B, n, 3)
    shaft = frames.shaft  # z_H (B, 3)
    hinge_partial = motion.partials(hinge[0])  # (B, n, Nb, 3)
    hinge_partial = jets.replaced(hinge_partial, (slice(None), index.rotor_azimuth),
                                  jets.cross(shaft[:, None, :], hinge[0] - hub[0][:, None, :]))
    # blade axis direction: rotations of every upstream joint
    flap_axis = frames.flap_axes  # (B, Nb, 3)
    lag_axis = flapped[0][..., :, 2]
    joint_axes = tip_axes[:, :, None, :] + np.zeros((1, 1, blade_count, 1))
    joint_axes = jets.replaced(joint_axes, (slice(None), index.rotor_azimuth), shaft[:, None, :])
    joint_axes = joint_axes + data.flap_map.T[None, :, :, None] * flap_axis[:, None]
    joint_axes = jets.replaced(joint_axes, (slice(None), lag_indices, np.arange(blade_count)), lag_axis)
    axis_partial = jets.cross(joint_axes, axis[0][:, None])  # (B, n, Nb, 3)
    return _Kinematics(
        blade_angular_partial=joint_axes,
        motion=motion,
        frames=frames,
        wing_rotation=motion.wing_rotation,
        pylon_centre=motion.pylon_centre,
        hub=hub,
        hub_rotation=frames.hub_rotation,
        hinge=hinge,
        blade_frame=blade_frame,
        axis=axis,
        pitch_flap=pitch_flap(q_jet, data.pitch_flap_map),
        hinge_partial=hinge_partial,
        axis_partial=axis_partial,
    )


def _inertial_forces(data: RigidResidualData, kin: _Kinematics, index: LayoutIndices):
    """Blades: Q_i = dr_e/dq_i . (M a_e + S b'') + db/dq_i . (S a_e + I b''); pylon and hub rigid bodies."""
    hinge_acc = kin.hinge[2]  # (B, Nb, 3)
    axis_acc = kin.axis[2]
    force_hinge = data.blade_mass * hinge_acc + data.blade_first_moment * axis_acc
    force_axis = data.blade_first_moment * hinge_acc + data.blade_second_moment * axis_acc
    q_blades = jets.contract("bimk,bmk->bi", kin.hinge_partial, force_hinge) + jets.contract(
        "bimk,bmk->bi", kin.axis_partial, force_axis
    )
    return q_blades + pylon_and_hub_inertial_forces(kin.motion, kin.frames, index.rotor_azimuth, data.pylon_mass,
                                                    data.pylon_inertia, data.hub_inertia)


def _aerodynamic_forces(data: RigidResidualData, kin: _Kinematics):
    """Generalised airloads (B, n) and the resultant blade airload (B, 3) in inertial components."""
    xp = jets.namespace(kin.hinge)
    s = data.station_span  # (K,)
    frame = kin.blade_frame  # (3, B, Nb, 3, 3)
    hinge = kin.hinge  # (3, B, Nb, 3)
    axis = kin.axis
    point_velocity = hinge[1][..., None, :] + s[:, None] * axis[1][..., None, :]  # (B, Nb, K, 3)
    point_acceleration = hinge[2][..., None, :] + s[:, None] * axis[2][..., None, :]
    motion = station_air_motion(frame, point_velocity, point_acceleration, kin.frames, data.flight_speed,
                                data.induced_velocity)
    relative_blade, acceleration_blade = motion.relative_velocity, motion.acceleration
    acceleration_relative = motion.acceleration_relative_to_air
    frame_t = xp.swapaxes(frame[0], -1, -2)  # inertial -> blade
    omega_blade, _ = jets.angular_velocity(frame)  # inertial comps (B, Nb, 3)
    omega_blade_b = jets.contract("bmij,bmj->bmi", frame_t, omega_blade)
    pitch = data.collective + data.station_twist + kin.pitch_flap[0][..., None]  # (B, Nb, K)
    pitch_rate = omega_blade_b[..., 0][..., None] + kin.pitch_flap[1][..., None]
    cos_p, sin_p = xp.cos(pitch), xp.sin(pitch)
    stations = xp.zeros_like(pitch)
    loads = data.aerodynamics.section_loads(SectionKinematics(
        chordwise_air_velocity=cos_p * relative_blade[..., 1] + sin_p * relative_blade[..., 2],
        normal_air_velocity=-sin_p * relative_blade[..., 1] + cos_p * relative_blade[..., 2],
        normal_acceleration=-sin_p * acceleration_blade[..., 1] + cos_p * acceleration_blade[..., 2],
        normal_acceleration_relative_to_air=-sin_p * acceleration_relative[..., 1] + cos_p * acceleration_relative[..., 2],
        pitch_rate=pitch_rate,
        pitch_rate_relative_to_blade=stations + kin.pitch_flap[1][..., None],
        pitch_acceleration_relative_to_blade=stations + kin.pitch_flap[2][..., None],
        aerodynamic_centre_forward_of_axis=stations,
    ))
    f_y, f_z = loads.chordwise_force, loads.normal_force
    force_blade = xp.stack([xp.zeros_like(f_y), cos_p * f_y - sin_p * f_z, sin_p * f_y + cos_p * f_z], axis=-1)
    force = jets.contract("bmij,bmkj->bmki", frame[0], force_blade) * data.station_weight[:, None]  # (B,Nb,K,3)
    # partial velocities of the stations: dr/dq_i = dr_e/dq_i + s db/dq_i
    total_hinge = force.sum(axis=2)  # (B, Nb, 3)
    total_axis = jets.contract("bmkj,k->bmj", force, s)
    generalized = jets.contract("bimk,bmk->bi", kin.hinge_partial, total_hinge) + jets.contract(
        "bimk,bmk->bi", kin.axis_partial, total_axis
    )
    if loads.pitching_moment is not None:
        # couples about the blade axis, working on the blade's rotations (not on its own flap and lag hinges, whose
        # axes are normal to it)
        couple = jets.contract("bmk,bmj->bmj", loads.pitching_moment * data.station_weight, axis[0])
        generalized = generalized + jets.contract("bimk,bmk->bi", kin.blade_angular_partial, couple)
    return generalized, total_hinge.sum(axis=1)
