"""The gimballed hub (``sim.system.hubs.GimballedHub``): a hub type added as one component, checked against the
closed form of the gimballed rotor and against the energy of the same kinematics.

- In vacuo at rest, the tilt beta_1c, beta_1s of N_b >= 3 blades of flap inertia I_b about the rotor centre obeys
  (N_b I_b / 2)(beta_1c'' + 2 Omega beta_1s') + K_G beta_1c = 0, (N_b I_b / 2)(beta_1s'' - 2 Omega beta_1c') +
  K_G beta_1s = 0 with K_G = (N_b / 2)(nu_G^2 - 1) I_b Omega^2 (Johnson, Rotorcraft Aeromechanics, 2013, ch. 16, the
  gimballed rotor; the centrifugal stiffness of the blades cancels the -Omega^2 of the rotating frame): the tilt blocks
  of M, C, K are these, at every azimuth, for both blade models.
- Power balance: with the rotor free, no damping and no air, Lagrange's equations of an autonomous system in the
  absolute azimuth Omega t + psi_s give dE/dt = qdot_abs . R(t, q, qdot, qddot) at any state (qdot_abs = qdot with
  Omega added to the azimuth rate), E = T + U from ``mechanical_energy``. E comes from the kinematics' jets, R from
  the virtual work with the hub's partials dbeta_G(m)/dq: the identity checks the one against the other at a tilted,
  moving state, and fails for a gimbal without the azimuth partial dbeta_G(m)/dpsi_s.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import pytest

from sim.config import ConfigError, load_config
from sim.solvers.linearization import jacobians, model_scales
from sim.system import hubs
from sim.system.elastic_blade_model import ElasticBladeModel
from sim.system.operating_point import OperatingPoint
from sim.system.rigid_blade_model import RigidBladeModel

MODELS = {"rigid": RigidBladeModel, "elastic": ElasticBladeModel}
GIMBAL_FREQUENCY_PER_REV = 1.3
UNDAMPED = {"rigid_blade": {"lag_damping_ratio": 0.0, "flap_damping_ratio": 0.0},
            "wing": {"structural_loss_factor": 0.0}, "blade": {"structural_damping_ratio": 0.0}}


def _parameters(hub: str):
    rotor = {"teeter_damping_ratio": 0.0, "gimbal_damping_ratio": 0.0}
    if hub == "gimballed":
        rotor.update(blade_count=3, hub="gimballed", gimbal_frequency_per_rev=GIMBAL_FREQUENCY_PER_REV)
    return load_config(overrides={**UNDAMPED, "rotor": rotor}).parameters


def _vacuum_model(name: str, hub: str):
    return MODELS[name](_parameters(hub), OperatingPoint(1.0, math.radians(25.0), 0.0), vacuum=True)


@pytest.mark.parametrize("name", list(MODELS))
def test_in_vacuo_tilt_equations_are_the_gimballed_rotors_closed_form(name):
    """M, C, K tilt blocks at q = 0, two azimuths: (N_b I_b / 2) I, N_b I_b Omega [[0, 1], [-1, 0]] and
    K_G I (module docstring), to 1e-12 of the block's scale."""
    model = _vacuum_model(name, "gimballed")
    tilt = [model.layout.index("gimbal_cosine"), model.layout.index("gimbal_sine")]
    omega = model.parameters.rotor.rotational_speed
    half_inertia = 0.5 * model.blade_count * model.blade_flap_inertia_about_hinge
    expected = {
        "mass": half_inertia * np.eye(2),
        "damping": 2.0 * half_inertia * omega * np.array([[0.0, 1.0], [-1.0, 0.0]]),
        "stiffness": (GIMBAL_FREQUENCY_PER_REV**2 - 1.0) * half_inertia * omega**2 * np.eye(2),
    }
    scales = {"mass": half_inertia, "damping": half_inertia * omega, "stiffness": half_inertia * omega**2}
    period = 2.0 * math.pi / omega
    mass, damping, stiffness, _ = jacobians(model, np.array([0.0, 0.37 * period]), np.zeros(model.dimension))
    for key, matrices in (("mass", mass), ("damping", damping), ("stiffness", stiffness)):
        for matrix in matrices:
            assert np.max(np.abs(matrix[np.ix_(tilt, tilt)] - expected[key])) < 1e-12 * scales[key], key


def _power_mismatch(model) -> float:
    """(qdot_abs . R - dE/dt) / sum |qdot_abs,i R_i| at one random state with every coordinate moving (tilt, teeter,
    blade and wing coordinates 0.05 of their scale, rates 0.05 Omega, accelerations 0.05 Omega^2); dE/dt by central
    differences along the state's Taylor path with steps 1e-4 s and 5e-5 s, Richardson-extrapolated (error O(h^4))."""
    rng = np.random.default_rng(3)
    n, scales = model.dimension, model_scales(model)
    omega = model.parameters.rotor.rotational_speed
    q, qd, qdd = (0.05 * omega**k * scales * rng.standard_normal(n) for k in range(3))
    t = 0.013

    def energy_rate(step):
        def energy(s):
            return model.mechanical_energy(np.array([t + s]), (q + s * qd + 0.5 * s * s * qdd)[None],
                                           (qd + s * qdd)[None])[0]
        return (energy(step) - energy(-step)) / (2.0 * step)

    rate = (4.0 * energy_rate(0.5e-4) - energy_rate(1e-4)) / 3.0
    residual = model.residual(np.array([t]), q[None], qd[None], qdd[None])[0]
    absolute_rate = qd.copy()
    absolute_rate[model.layout.index("rotor_azimuth")] += omega
    return float((absolute_rate @ residual - rate) / np.sum(np.abs(absolute_rate * residual)))


@pytest.mark.parametrize("hub", ["teetering", "gimballed"])
@pytest.mark.parametrize("name", list(MODELS))
def test_power_balance_of_the_residual_and_the_energy(name, hub):
    """dE/dt = qdot_abs . R to 1e-11 of the power's terms (measured 4e-14 to 1e-12, the round-off of the difference
    quotient of E): the hub's partials are the derivatives of its root flap, for the teeter and for the gimbal."""
    assert abs(_power_mismatch(_vacuum_model(name, hub))) < 1e-11


@dataclass(frozen=True)
class _GimbalWithoutAzimuthPartial(hubs.GimbalRootFlap):
    """A wrong gimbal: the root flap moves with the azimuth, but its virtual work misses dbeta_G(m)/dpsi_s."""

    def motion(self, flap_map, q_jet, azimuth):
        motion = super().motion(flap_map, q_jet, azimuth)
        keep = np.ones(motion.partial.shape[-1])
        keep[self.azimuth_index] = 0.0
        return hubs.RootFlapMotion(motion.angle, motion.partial * keep)


def test_the_power_balance_fails_for_a_gimbal_without_its_azimuth_partial(monkeypatch):
    """The same check on a gimbal whose generalised forces leave out dbeta_G(m)/dpsi_s: the mismatch (measured
    4.6e-4) is seven orders of magnitude above the tolerance."""
    monkeypatch.setattr(hubs.GimballedHub, "root_flap", lambda self, layout: _GimbalWithoutAzimuthPartial(
        layout.index("gimbal_cosine"), layout.index("gimbal_sine"), layout.index("rotor_azimuth")))
    assert abs(_power_mismatch(_vacuum_model("rigid", "gimballed"))) > 1e-4


def test_a_gimballed_hub_needs_three_blades():
    """Two blades give the disk's tilt about the axis across them no inertia: the configuration is refused, naming
    the keys."""
    with pytest.raises(ConfigError, match=r"gimballed hub \(rotor\.hub\) needs rotor\.blade_count >= 3, not 2"):
        load_config(overrides={"rotor": {"hub": "gimballed"}})
