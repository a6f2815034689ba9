"""The aerodynamic theory is one component (``sim.aerodynamics.section_kinematics``): a blade model hands it the section
kinematics and applies whatever loads it returns, in both blade models, through the compiled residual too.

Known answers: a theory without loads leaves exactly the wing's airloads, K_wa q + C_wa qdot, as the difference from
the in-vacuo residual; a theory that doubles the drag coefficient gives the residual of the configuration with the
doubled blade.drag_coefficient (two routes, equal to rounding), and a theory that does not differs from it; a uniform
pitching moment M per span on rigid blades is a couple along each blade axis, so its generalised force on the rotor
azimuth is N_b M (R - r_cutout) sin(beta_p + beta_0) and on the blade hinges zero (their axes are normal to the blade).
"""

import dataclasses
import math

import numpy as np
import pytest

from sim.aerodynamics.quasi_steady import QuasiSteadyStrip, QuasiSteadyThinAerofoil, SectionAerodynamics
from sim.aerodynamics.section_kinematics import SectionKinematics, SectionLoads
from sim.config import load_config
from sim.system.elastic_blade_model import ElasticBladeModel
from sim.system.operating_point import OperatingPoint
from sim.system.rigid_blade_model import RigidBladeModel

MODELS = {"rigid": (RigidBladeModel, QuasiSteadyStrip), "elastic": (ElasticBladeModel, QuasiSteadyThinAerofoil)}


@dataclasses.dataclass(frozen=True)
class NoLoads(SectionAerodynamics):
    def section_loads(self, section: SectionKinematics) -> SectionLoads:
        zero = 0.0 * section.chordwise_air_velocity
        return SectionLoads(zero, zero, zero)


def doubled_drag(theory):
    @dataclasses.dataclass(frozen=True)
    class DoubledDrag(theory):
        def section_loads(self, section: SectionKinematics) -> SectionLoads:
            return theory.section_loads(dataclasses.replace(self, drag_coefficient=2.0 * self.drag_coefficient),
                                        section)

    return DoubledDrag


@dataclasses.dataclass(frozen=True)
class UniformPitchingMoment(SectionAerodynamics):
    moment_per_span = 150.0  # N m / m

    def section_loads(self, section: SectionKinematics) -> SectionLoads:
        zero = 0.0 * section.chordwise_air_velocity
        return SectionLoads(zero, zero, zero + self.moment_per_span)


def _state(model, seed=3):
    rng = np.random.default_rng(seed)
    n = model.dimension
    return 0.02 * rng.normal(size=(2, n)), rng.normal(size=(2, n)), 10.0 * rng.normal(size=(2, n))


def _scaled(difference, reference):
    return np.max(np.abs(difference) / np.maximum(np.abs(reference), 1.0))


@pytest.mark.parametrize("name", MODELS)
def test_a_theory_without_loads_leaves_only_the_wing_airloads(name):
    cls, _ = MODELS[name]
    parameters = load_config().parameters
    point = OperatingPoint(1.0, 0.8, 0.0)
    silent = cls(parameters, point, aerodynamic_theory=NoLoads)
    vacuum = cls(parameters, point, vacuum=True)
    normal = cls(parameters, point)
    t = np.array([0.01, 0.03])
    q, qd, qdd = _state(silent)
    wing = (q @ (silent.linear_stiffness - vacuum.linear_stiffness).T
            + qd @ (silent.linear_damping - vacuum.linear_damping).T)
    difference = silent.residual(t, q, qd, qdd) - vacuum.residual(t, q, qd, qdd)
    assert np.abs(wing[:, 6:]).max() == 0.0 and np.abs(wing[:, :6]).max() > 1.0  # the wing's airloads, tip only
    assert _scaled(difference - wing, wing) < 1e-9
    rotor_airloads = normal.residual(t, q, qd, qdd) - silent.residual(t, q, qd, qdd)
    assert np.abs(rotor_airloads).max() > 10.0  # the model's own theory does load the rotor


@pytest.mark.parametrize("name", MODELS)
def test_a_theory_and_the_configuration_give_the_same_doubled_drag(name):
    cls, theory = MODELS[name]
    baseline = load_config().parameters
    doubled = load_config(overrides={"blade": {"drag_coefficient": 2.0 * baseline.blade.drag_coefficient}}).parameters
    point = OperatingPoint(1.1, 0.85, 0.0)
    through_theory = cls(baseline, point, aerodynamic_theory=doubled_drag(theory))
    through_configuration = cls(doubled, point)
    t = np.array([0.0, 0.02])
    q, qd, qdd = _state(through_theory, seed=5)
    first = through_theory.residual(t, q, qd, qdd)
    second = through_configuration.residual(t, q, qd, qdd)
    assert _scaled(first - second, second) < 1e-10
    plain = cls(baseline, point).residual(t, q, qd, qdd)
    assert _scaled(plain - second, second) > 1e-3  # the comparison sees a theory that does not double it


def test_a_pitching_moment_on_rigid_blades_is_a_couple_along_the_blade_axes():
    parameters = load_config().parameters
    point = OperatingPoint(1.0, 0.8, 0.0)
    loaded = RigidBladeModel(parameters, point, aerodynamic_theory=UniformPitchingMoment)
    silent = RigidBladeModel(parameters, point, aerodynamic_theory=NoLoads)
    n = loaded.dimension
    q = np.zeros(n)
    coning = 0.05
    q[loaded.layout.index("coning")] = coning
    zeros = np.zeros(n)
    generalized = silent.residual(0.0, q, zeros, zeros) - loaded.residual(0.0, q, zeros, zeros)  # R = ... - Q_aero
    rotor = parameters.rotor
    span = rotor.radius * (1.0 - rotor.root_cutout)
    expected = rotor.blade_count * UniformPitchingMoment.moment_per_span * span * math.sin(rotor.precone + coning)
    assert generalized[loaded.layout.index("rotor_azimuth")] == pytest.approx(expected, rel=1e-12)
    for dof in ("coning", "lag_1", "lag_2", "teeter"):
        assert abs(generalized[loaded.layout.index(dof)]) < 1e-9 * abs(expected), dof
    assert loaded.options != silent.options  # the theory is part of the cache key
