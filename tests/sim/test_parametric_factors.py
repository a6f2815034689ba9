"""The paper's parametric factors work for both analyses with the paper's recipes (paper V.B, eq 39):

- ``rotor.lag_frequency_factor`` f: the rigid model's lag frequency is the table value times f at every collective;
  the elastic blade's bending stiffnesses are multiplied by f^2, so without rotation every bending frequency is
  exactly f times (K f^2 against the same M), and rotating, the lag frequency rises by a little less than f (the
  centrifugal stiffening, which is not scaled, adds a part that stays);
- ``rotor.teeter_frequency_factor`` f: the teeter spring of eq 39, K_beta / (I_beta Omega^2) = f^2 nu_beta^2 - 1, in
  both models (the in-vacuo teeter frequency of both rotors is then f nu_beta per rev).
"""

import math

import numpy as np
import pytest

from sim.config import load_config
from sim.system.models import build_model
from sim.structure.rotating_beam import xv15_frequencies_versus_collective


def _parameters(**rotor):
    return load_config(overrides={"rotor": rotor}).parameters


def test_the_rigid_lag_frequency_is_the_table_times_the_factor():
    for collective_deg in (0.0, 25.0, 55.0):
        base = build_model(_parameters(lag_frequency_factor=1.0), "rigid").with_collective(math.radians(collective_deg))
        raised = build_model(_parameters(lag_frequency_factor=1.6), "rigid").with_collective(
            math.radians(collective_deg))
        assert raised.lag_frequency_per_rev == pytest.approx(1.6 * base.lag_frequency_per_rev, rel=1e-14)


def test_the_elastic_blade_stiffnesses_scale_with_the_square_of_the_factor():
    """Lag and flap frequencies of the cantilevered blade at f = 1 and 1.6: almost without rotation (Omega 1e-4 of
    the rotor's, the centrifugal part 1e-8) exactly 1.6 times (torsion, whose GJ is not scaled, is not); at the rotor speed both
    rise by less than 1.6, the flap frequency least at zero pitch (its centrifugal part is the larger); with pitch the
    principal axes turn and the coupled modes share the two."""
    from dataclasses import replace

    collectives = np.radians([0.0, 30.0])
    tables = {}
    for factor in (1.0, 1.6):
        parameters = _parameters(lag_frequency_factor=factor)
        slow = replace(parameters, rotor=replace(parameters.rotor,
                                                 rotational_speed=1e-4 * parameters.rotor.rotational_speed))
        tables[factor] = (xv15_frequencies_versus_collective(parameters, collectives, 10),
                          xv15_frequencies_versus_collective(slow, collectives, 10))
    rotating = tables[1.6][0].lag_frequency_per_rev / tables[1.0][0].lag_frequency_per_rev
    flap = tables[1.6][0].flap_frequency_per_rev / tables[1.0][0].flap_frequency_per_rev
    for kind in ("lag_frequency_per_rev", "flap_frequency_per_rev"):
        still = getattr(tables[1.6][1], kind) / getattr(tables[1.0][1], kind)
        assert np.allclose(still, 1.6, rtol=1e-6), (kind, still)
    assert rotating[0] > 1.45 and flap[0] < rotating[0], (rotating, flap)
    assert np.all((rotating > 1.0) & (rotating < 1.6) & (flap > 1.0) & (flap < 1.6)), (rotating, flap)


def test_the_teeter_spring_follows_eq_39_in_both_models():
    """In vacuo, the teeter mode of either rotor on a rigid support is a one-DOF oscillator whose frequency is
    f nu_beta per rev with the eq-39 spring (nu_beta = 1 for the baseline, no spring)."""
    from sim.solvers.linearization import jacobians

    for name in ("rigid", "elastic"):
        for factor in (1.0, 1.5, 2.0):
            model = build_model(_parameters(teeter_frequency_factor=factor), name)
            vacuum = type(model)(model.parameters, model.operating_point, vacuum=True)
            teeter = vacuum.layout.index("teeter")
            mass, _, stiffness, _ = jacobians(vacuum, np.array([0.0]), np.zeros(vacuum.dimension))
            spring = stiffness[0, teeter, teeter]
            omega = model.parameters.rotor.rotational_speed
            # the spring's share: K_beta = I (f^2 nu^2 - 1) Omega^2 on top of the centrifugal I Omega^2
            assert spring / (mass[0, teeter, teeter] * omega**2) == pytest.approx(factor**2, rel=2e-3), (name, factor)
