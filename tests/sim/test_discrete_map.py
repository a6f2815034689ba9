"""The once-per-revolution map as a python-control StateSpace: its poles are the Floquet multipliers of the same
point, and its input matrix equals an independent integration of the linearised system over one revolution with a
constant wing-tip force (scipy's DOP853 on x' = A(t) x + B(t) u from x = 0)."""

import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from ident.periodic_matrix import PeriodicMatrix
from sim.config import load_config
from sim.solvers.discrete_map import once_per_revolution_map
from sim.solvers.linearization import linearize
from sim.system.models import build_model
from sim.solvers.stability import analyze_stability


@pytest.fixture(scope="module")
def point():
    model = build_model(load_config().parameters, "rigid")
    return analyze_stability(model, 1.0)


def test_the_poles_are_the_floquet_multipliers(point):
    system = once_per_revolution_map(point.trim)
    period = 2.0 * math.pi / point.trim.model.parameters.rotor.rotational_speed
    assert system.dt == pytest.approx(period, rel=1e-15)
    assert system.ninputs == 6 and system.noutputs == 6 and system.nstates == 2 * point.trim.model.dimension
    poles = np.sort_complex(system.poles())
    multipliers = np.sort_complex(point.floquet.multipliers)
    assert np.max(np.abs(poles - multipliers)) < 1e-8
    chord = point.mode("c").multiplier
    assert np.min(np.abs(system.poles() - chord)) < 1e-9
    assert system.input_labels[0] == "force_x_h" and system.output_labels[3] == "alpha_h"


def test_the_input_matrix_is_the_response_to_a_force_held_over_one_revolution(point):
    model = point.trim.model
    n = model.dimension
    linear = linearize(model, point.trim.displacement)
    state = PeriodicMatrix.from_samples(linear.state_matrices, linear.period)
    mass = PeriodicMatrix.from_samples(linear.mass, linear.period)
    system = once_per_revolution_map(point.trim)
    for column, name in ((0, "x_h"), (3, "alpha_h")):
        force = np.zeros(n)
        force[column] = 1.0

        def rate(t, x):
            return state(t) @ x + np.concatenate([np.zeros(n), np.linalg.solve(mass(t), force)])

        integrated = solve_ivp(rate, (0.0, linear.period), np.zeros(2 * n), method="DOP853", rtol=1e-11,
                               atol=1e-16).y[:, -1]
        gamma = np.asarray(system.B)[:, column]
        assert np.max(np.abs(gamma - integrated)) < 1e-6 * np.max(np.abs(integrated)), name
