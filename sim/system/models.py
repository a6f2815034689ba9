"""The blade models behind one declared interface, ``ProprotorModel``, built by name: ``build_model(parameters,
"rigid")``. Trim, linearisation, mode labels, the time march and the recordings use only what the protocol
declares; a capability a model lacks is a method with its stated default answer (None), never asked for by name.

What a blade model is made of, and where each part lives:
- the hub (``sim.system.hubs``: teetering, hingeless), which gives its coordinates, the blades' root flap and springs;
- the system's kinematics and bodies (``sim.system.rotor_kinematics``: azimuth, hub rotating and root frames, the
  pylon and hub inertia, generalised forces of blade resultants, the stations' motion relative to the air) and the
  wing (``sim.system.system_parts``, ``sim.structure.wing``, ``sim.structure.wing_finite_elements``);
- the section aerodynamics, one theory behind ``sim.aerodynamics.section_kinematics.AerodynamicTheory``;
- the one system residual (``sim.system.system_residual``), which owns the virtual-work sum of all of these;
- the blades, which are what the two models differ in: a component of that residual behind
  ``sim.system.system_residual.BladeComponent`` (rigid hinged blades, ``sim.system.rigid_blades``; the FE blade in
  modes, ``sim.system.elastic_blades`` with ``sim.structure``). A model builds the data of the residual and holds
  this contract.
"""

from __future__ import annotations

from typing import Protocol

import numpy as np

from sim.caveats import Caveat
from sim.system.dofs import DofLayout
from sim.system.hubs import Hub
from sim.system.model_evaluation import ModelEvaluation
from sim.errors import WhirlflutterError
from sim.parameters import SystemParameters
from sim.system.operating_point import OperatingPoint
from sim.system.rigid_blade_model import RigidBladeModel
from sim.system.scene import SceneGeometry
from sim.system.system_residual import RotorLoads


class ProprotorModel(Protocol):
    """The proprotor/pylon/wing system at one operating point, with one residual of its equations of motion.

    ``residual(t, q, qdot, qddot)`` is R = M(t, q) qddot + f(t, q, qdot) - Q_aero [N or N m per generalised
    coordinate of ``layout``], batched: inputs (n,) or (batch, n), ``t`` a scalar or (batch,); its Jacobians are the
    M, C, K of the linearisation and the matrices of the implicit time march. SI units throughout.
    """

    name: str
    parameters: SystemParameters
    operating_point: OperatingPoint
    vacuum: bool
    """No airloads (rotor and wing): in-vacuo frequencies, energy checks."""
    layout: DofLayout
    dimension: int
    blade_count: int
    flight_speed: float
    wing_element_count: int | None
    """The wing in that many finite elements, its internal nodes' coordinates last; None: condensed to its tip."""
    hub: Hub
    """The hub type (``sim.system.hubs``): its coordinates, root flap map and springs."""
    aerodynamic_theory: type
    """The blade section theory (``sim.aerodynamics.section_kinematics.AerodynamicTheory``), part of ``options``."""
    evaluation: ModelEvaluation
    """The residual as a pure function of a structure and data, compiled with its exact Jacobians
    (``sim.system.model_evaluation``): what a compiled solver marches."""

    def residual(self, time, displacement, velocity, acceleration) -> np.ndarray: ...

    def jacobians(self, time, displacement, velocity, acceleration) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(K, C, M) = (dR/dq, dR/dqdot, dR/dqddot), each (n, n) for one state or (batch, n, n); exact where the
        residual is compiled, else the one finite-difference rule (``sim.system.finite_differences``)."""

    @property
    def residual_evaluations_per_jacobian(self) -> int:
        """Residual rows one state's ``jacobians`` costs (1 for exact Jacobians, 5 n + 1 for finite differences)."""

    def rotor_loads(self, time, displacement, velocity, acceleration) -> RotorLoads:
        """Rotor thrust along the shaft and aerodynamic torque at one state."""

    def mechanical_energy(self, time, displacement, velocity) -> np.ndarray:
        """Kinetic plus strain energy [J] (batched), conserved in vacuo without damping."""

    def with_operating_point(self, operating_point: OperatingPoint) -> ProprotorModel: ...

    def with_collective(self, collective: float) -> ProprotorModel: ...

    def with_parameters(self, parameters: SystemParameters) -> ProprotorModel: ...

    def with_wing_elements(self, wing_element_count: int | None) -> ProprotorModel:
        """The same system with the wing in ``wing_element_count`` finite elements (None: condensed)."""

    @property
    def trim_coordinates(self) -> tuple[int, ...]:
        """The coordinates the windmill trim solves for (the rotor's)."""

    @property
    def options(self) -> tuple:
        """The constructor's choices beyond the parameters (part of a cache key)."""

    @property
    def analysed_parameters(self) -> SystemParameters:
        """The parameters the model's analyses read (part of a cache key)."""

    @property
    def wing_structure(self) -> tuple[np.ndarray, np.ndarray]:
        """(mass, stiffness) on the six wing-tip coordinates, rotor as a rigid lump (in-vacuo wing modes)."""

    @property
    def blade_flap_inertia_about_hinge(self) -> float: ...

    def operating_point_caveats(self) -> tuple[Caveat, ...]:
        """Where the operating point lies outside a model input's range (tables read beyond their ends, clamps)."""

    def tracking_map(self) -> np.ndarray:
        """(n, n) map of a displacement to the coordinates modes are followed in (``sim.solvers.mode_naming``)."""

    def blade_passage_symmetry(self) -> np.ndarray:
        """Signed permutation S with R(t + T/N_b, S q, S qdot, S qddot) = S R(t, q, qdot, qddot)."""

    def about_trim_deflection(self, displacement: np.ndarray) -> tuple[ProprotorModel, np.ndarray] | None:
        """The model with its blade modes recomputed about the deflected trim shape and the state in its coordinates
        (then the model also gives ``blade_deflection(displacement)``, the FE deflection the passes compare); None
        where the model has no such modes."""

    def rotor_label_weights(self) -> list[tuple[str, np.ndarray]] | None:
        """The rotor label groups (label, (n, n) weight) of a model with its own rotor coordinates; None: the groups
        come from the layout's flap and lag coordinates."""

    def blade_tip_signals(self, time, displacement) -> tuple[tuple[str, str, np.ndarray], ...]:
        """(name, unit, samples) of the blade motions a recording shows, at ``time`` (T,) [s] and ``displacement``
        (T, n)."""

    def scene(self, time, displacement, *, wing_points: int = 11) -> SceneGeometry:
        """Points of the deformed geometry (inertial frame) at each sample."""

MODEL_NAMES = ("rigid", "elastic")


def build_model(parameters: SystemParameters, name: str, *, wing_element_count: int | None = None) -> ProprotorModel:
    """A model of the system at a neutral initial operating point (lambda = 0, zero collective); the trim sets the real
    one. ``wing_element_count`` N: the wing in N finite elements (``sim.structure.wing_finite_elements``), None: condensed to
    its tip (paper III.B)."""
    if wing_element_count is not None and (isinstance(wing_element_count, bool)
                                           or not isinstance(wing_element_count, int) or wing_element_count < 1):
        raise WhirlflutterError(f"the wing needs a whole number of elements >= 1, got {wing_element_count!r}")
    if name == "rigid":
        return RigidBladeModel(parameters, OperatingPoint(inflow_ratio=0.0, collective=0.0),
                               wing_element_count=wing_element_count)
    if name == "elastic":
        from sim.system.elastic_blade_model import ElasticBladeModel

        return ElasticBladeModel(parameters, OperatingPoint(inflow_ratio=0.0, collective=0.0),
                                 wing_element_count=wing_element_count)
    raise WhirlflutterError(f"unknown model {name!r}; choose one of: {', '.join(MODEL_NAMES)}")
