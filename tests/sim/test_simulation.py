"""Nonlinear time simulation of the residual: convergence order, energy, agreement with the linearised periodic
system at small amplitude, nonlinearity at large amplitude, clean stops."""

import math

import numpy as np
import pytest

from sim.config import load_config
from sim.solvers.generalized_alpha import GeneralizedAlpha
from sim.solvers.linearization import LinearizedSystem
from sim.system.models import build_model
from sim.system.operating_point import OperatingPoint
from sim.system.rigid_blade_model import RigidBladeModel
from sim.workflows.simulation import InflowRamp, ModePerturbation, SimulationSettings, TipImpulse, simulate
from sim.solvers.time_integration import StopReason, march


@pytest.fixture(scope="module")
def model():
    return build_model(load_config().parameters, "rigid")


def test_measured_convergence_order_is_the_schemes(model):
    """Generalised-alpha is second order (Chung & Hulbert 1993): the end-state error against a 512-steps-per-rev
    reference falls by ~4 per halving of the step (order within [1.8, 2.4] on the finest pair)."""
    ends = {}
    for steps in (32, 64, 128, 512):
        run = simulate(model, 0.8, TipImpulse("z_h", 2000.0, 0.02), SimulationSettings(1.0, steps))
        ends[steps] = run.displacement[-1]
    errors = [np.max(np.abs(ends[s] - ends[512])) for s in (32, 64, 128)]
    order = math.log2(errors[1] / errors[2])
    assert 1.8 < order < 2.4, errors


@pytest.mark.parametrize("model_class", ["rigid", "elastic", "rigid_wing_in_two_elements"])
def test_energy_is_conserved_in_vacuum_without_damping(model_class):
    """In vacuum, with all structural damping off and the rotor free, nothing does work: T + U is constant.
    The trapezoidal member of the family (rho_inf = 1) keeps it to O(h^2): the variation relative to the energy of the
    perturbation is below 1.5 % at 128 steps per rev and falls by more than 2.5 when the step halves (both blade
    models, and the rigid one with its wing in two finite elements through the residual: the internal node's
    coordinates are marched and their energy counted)."""
    from sim.system.elastic_blade_model import ElasticBladeModel

    parameters = load_config(overrides={
        "rigid_blade": {"lag_damping_ratio": 0.0, "flap_damping_ratio": 0.0},
        "wing": {"structural_loss_factor": 0.0},
        "rotor": {"teeter_damping_ratio": 0.0},
        "blade": {"structural_damping_ratio": 0.0},
    }).parameters
    cls = ElasticBladeModel if model_class == "elastic" else RigidBladeModel
    wing_elements = {"wing_element_count": 2} if model_class == "rigid_wing_in_two_elements" else {}
    vacuum = cls(parameters, OperatingPoint(0.0, 0.5), vacuum=True, **wing_elements)
    variations = []
    for steps in (64, 128):
        run = simulate(vacuum, 0.5, TipImpulse("z_h", 2000.0, 0.02),
                       SimulationSettings(2.0, steps, spectral_radius_at_infinity=1.0))
        energy = run.trim.model.mechanical_energy(run.time, run.displacement, run.velocity)
        spin = energy[0]  # the pulse has not acted yet at t = 0
        after = run.time > 0.02
        perturbation = energy[after].mean() - spin
        variations.append((energy[after].max() - energy[after].min()) / perturbation)
    assert variations[1] < 0.015
    assert variations[0] / variations[1] > 2.5


def _linear_and_nonlinear(model, amplitude):
    run = simulate(model, 1.0, ModePerturbation("c", amplitude), SimulationSettings(20.0, 32))
    linear = LinearizedSystem(run.trim.model, run.trim.displacement)
    history = march(linear, initial_time=0.0, initial_displacement=run.displacement[0],
                    initial_velocity=run.velocity[0], step=run.time[1] - run.time[0], step_count=len(run.time) - 1,
                    solver=GeneralizedAlpha(spectral_radius_at_infinity=0.9))
    keep = [i for i, name in enumerate(model.layout.names) if name != "rotor_azimuth"]
    scale = np.array([model.parameters.rotor.radius if d.unit == "m" else 1.0 for d in model.layout.dofs])[keep]
    nonlinear_part = (run.displacement - run.trim.displacement)[:, keep] / scale
    linear_part = (history.displacement - run.trim.displacement)[:, keep] / scale
    return np.max(np.abs(nonlinear_part - linear_part)) / np.max(np.abs(linear_part))


@pytest.mark.parametrize("model_name", ["rigid", "elastic"])
def test_small_amplitude_response_matches_the_linearised_periodic_system(model_name):
    """0.1 mm along the chord mode at lambda = 1, 20 revolutions, same scheme and step for both: the nonlinear
    response equals the linearised periodic system's to better than 1 % (coordinates scaled by R for translations),
    for both blade models. The rotor azimuth is left out: it is the neutral rigid-body rotation of the free rotor,
    whose perturbation is orders of magnitude smaller than the others here and integrates tiny torque differences."""
    assert _linear_and_nonlinear(build_model(load_config().parameters, model_name), 1e-4) < 0.01


def test_large_amplitude_response_differs_from_the_linear_one(model):
    """0.3 m along the chord mode: the nonlinearity is really there (more than 10 % apart)."""
    assert _linear_and_nonlinear(model, 0.3) > 0.10


def test_unstable_run_stops_cleanly_at_the_amplitude_limit(model):
    run = simulate(model, 1.45, ModePerturbation("t", 1e-4), SimulationSettings(30.0, 32, rotation_limit=2e-3))
    assert run.stop_reason is StopReason.STOP_CONDITION
    assert "amplitude limit" in run.stop_message
    assert run.revolution[-1] < 30.0
    assert run.events[-1].kind.value == "amplitude_limit"


def test_inflow_ramp_follows_the_windmill_schedule(model):
    """The collective follows the windmill trim along a ramp: at the end it equals the trim at the final ratio."""
    from sim.solvers.trim import trim_windmill

    run = simulate(model, 1.0, InflowRamp(1.0, 1.1), SimulationSettings(2.0, 32))
    assert run.inflow_ratio[0] == pytest.approx(1.0) and run.inflow_ratio[-1] == pytest.approx(1.1)
    assert run.collective[-1] == pytest.approx(trim_windmill(model, 1.1).collective, abs=2e-4)


def test_jacobian_reuse_changes_only_the_newton_matrix_not_the_solution(model):
    """The per-azimuth Jacobian cache (periodic runs) answers most requests after the first revolution, and the
    trajectory equals the one with fresh Jacobians to the Newton tolerance (1e-8 relative)."""
    settings = SimulationSettings(4.0, 32)
    fresh = simulate(model, 1.0, TipImpulse("x_h", 800.0, 0.01),
                     SimulationSettings(4.0, 32, reuse_jacobians=False))
    reused = simulate(model, 1.0, TipImpulse("x_h", 800.0, 0.01), settings)
    assert reused.jacobian_reuse.reused > reused.jacobian_reuse.computed
    response = np.max(np.abs(fresh.displacement - fresh.displacement[0]))
    assert np.max(np.abs(reused.displacement - fresh.displacement)) < 1e-6 * response


def test_what_if_change_acts_from_its_time_on(model):
    """Halving the wing torsional stiffness after two revolutions: the identical history before (both runs without
    the Jacobian cache, which a run with changes does not use), different after, and the change logged at its time."""
    from sim.workflows.simulation import ParameterChange

    settings = SimulationSettings(4.0, 32, reuse_jacobians=False)
    base = simulate(model, 1.0, TipImpulse("alpha_h", 300.0, 0.01), settings)
    change = ParameterChange(2.0, {"wing": {"torsion_stiffness_factor": 0.5}}, "softer wing in torsion")
    changed = simulate(model, 1.0, TipImpulse("alpha_h", 300.0, 0.01), settings, changes=(change,))
    before = changed.revolution <= 2.0 - 1e-9
    assert np.array_equal(changed.displacement[before], base.displacement[before])
    after = changed.revolution > 3.0
    assert np.max(np.abs(changed.displacement[after, 3] - base.displacement[after, 3])) > 0.1 * np.max(
        np.abs(base.displacement[after, 3] - base.displacement[0, 3]))
    event = next(e for e in changed.events if e.kind.value == "parameter_change")
    assert event.time == pytest.approx(2.0 * 2 * math.pi / 48.0) and "softer" in event.text


def test_chirp_excitation_is_the_stated_sweep(model):
    """f(t) = A sin(w0 t + (w1 - w0) t^2 / (2 T)) on the chosen wing-tip DOF, T the run duration."""
    from sim.workflows.simulation import TipChirp

    settings = SimulationSettings(2.0, 32)
    run = simulate(model, 0.8, TipChirp("z_h", 400.0, 0.2, 1.0), settings)
    duration = 2.0 * 2 * math.pi / 48.0
    w0, w1 = 0.2 * 48.0, 1.0 * 48.0
    expected = 400.0 * np.sin(w0 * run.time + 0.5 * (w1 - w0) * run.time**2 / duration)
    assert np.allclose(run.forcing, expected, atol=1e-9)
    assert np.max(np.abs(run.perturbation[:, 2])) > 1e-5
