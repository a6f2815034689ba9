"""Nonlinear time simulation of the elastic-blade residual: measured convergence order of both schemes,
a large-amplitude response that leaves the linearised periodic system while a small one follows it, the clean stop
at an amplitude limit (physical coordinates only) and a what-if change mid-run.

Energy in vacuum and the 20-revolution small-amplitude agreement of the elastic model are in test_simulation.py.
Every test compares the model with itself (two step sizes, the nonlinear residual against its own linearisation, a
run against the same run with a limit or a change), so it holds for any correct elastic model; no number of the
current model is written down here.
"""

import math

import numpy as np
import pytest

from sim.config import load_config
from sim.system.dofs import DofKind
from sim.solvers.explicit_runge_kutta import STABILITY_LIMIT_IMAGINARY_AXIS
from sim.solvers.generalized_alpha import GeneralizedAlpha
from sim.solvers.linearization import LinearizedSystem, jacobians, model_scales
from sim.system.models import build_model
from sim.workflows.simulation import (
    InitialState,
    Integrator,
    ModePerturbation,
    ParameterChange,
    SimulationSettings,
    TipImpulse,
    simulate,
)
from sim.solvers.time_integration import StopReason, march
from sim.solvers.trim import trim_windmill

CONVERGENCE_INFLOW_RATIO = 0.8
CONVERGENCE_REVOLUTIONS = 2.0
# RK4's coarsest step keeps |lambda h| of the fastest mode of the linearised system at most this, with a margin to the
# stability limit on the imaginary axis (2.83); the measured order over the ladder shows whether the coarsest step is
# in the asymptotic h^4 range
RUNGE_KUTTA_COARSEST_LAMBDA_H = 2.0


@pytest.fixture(scope="module")
def model():
    return build_model(load_config().parameters, "elastic")


def _end_state(model, steps_per_revolution: int, integrator: Integrator) -> np.ndarray:
    """End state (q / scale, qdot / (scale Omega)) of 2 revolutions from 5 cm along the wing chord mode at
    lambda = 0.8 (a moderately nonlinear response: it excites the teeter and the blade modes too)."""
    settings = SimulationSettings(CONVERGENCE_REVOLUTIONS, steps_per_revolution, integrator=integrator,
                                  translation_limit=10.0, rotation_limit=3.0)
    run = simulate(model, CONVERGENCE_INFLOW_RATIO, ModePerturbation("c", 0.05), settings)
    assert run.stop_reason is StopReason.COMPLETED, run.stop_message
    scale = model_scales(model)
    omega = model.parameters.rotor.rotational_speed
    return np.concatenate([run.displacement[-1] / scale, run.velocity[-1] / (scale * omega)])


def _observed_order(model, steps: tuple[int, int, int], integrator: Integrator) -> tuple[float, list[float]]:
    """Self-convergence (no exact solution): with e(h) = C h^p, |y_h - y_h/2| / |y_h/2 - y_h/4| = 2^p."""
    ends = [_end_state(model, s, integrator) for s in steps]
    differences = [float(np.max(np.abs(a - b))) for a, b in zip(ends, ends[1:])]
    return math.log2(differences[0] / differences[1]), differences


def test_generalized_alpha_is_second_order_on_the_elastic_model(model):
    """Generalised-alpha (Chung & Hulbert 1993, J. Appl. Mech. 60:371) is second order for any rho_inf: the
    end-state differences over 32/64/128 steps per revolution shrink by 2^p with p within [1.8, 2.4] (the band of
    the rigid-model test)."""
    order, differences = _observed_order(model, (32, 64, 128), Integrator.GENERALIZED_ALPHA)
    assert 1.8 < order < 2.4, (order, differences)


def test_runge_kutta_4_is_fourth_order_on_the_elastic_model(model):
    """Classical RK4 is fourth order (Hairer, Norsett & Wanner, Solving ODEs I, II.1): differences over N/2N/4N
    steps per revolution shrink by 2^p with p within [3.5, 4.5]. N is the smallest power of two from 32 with
    |lambda_max| h <= 2 for the fastest eigenvalue of the linearised system at the trim (read from the model, so
    the test follows blade modes that get stiffer or more numerous)."""
    trim = trim_windmill(model, CONVERGENCE_INFLOW_RATIO)
    mass, damping, stiffness, _ = jacobians(trim.model, np.array([0.0]), trim.displacement)
    n = model.dimension
    state_matrix = np.block([[np.zeros((n, n)), np.eye(n)],
                             [-np.linalg.solve(mass[0], stiffness[0]), -np.linalg.solve(mass[0], damping[0])]])
    fastest = float(np.max(np.abs(np.linalg.eigvals(state_matrix))))  # rad/s
    period = 2.0 * math.pi / model.parameters.rotor.rotational_speed
    coarsest = 32
    while fastest * period / coarsest > RUNGE_KUTTA_COARSEST_LAMBDA_H:
        coarsest *= 2
    assert fastest * period / coarsest < STABILITY_LIMIT_IMAGINARY_AXIS
    order, differences = _observed_order(model, (coarsest, 2 * coarsest, 4 * coarsest), Integrator.RUNGE_KUTTA_4)
    assert 3.5 < order < 4.5, (coarsest, order, differences)


NONLINEARITY_INFLOW_RATIO = 1.0
NONLINEARITY_REVOLUTIONS = 5.0


@pytest.fixture(scope="module")
def teeter_runs(model):
    """Nonlinear runs from an initial teeter angle (blades, wing and rotor at rest in the trim) and the linearised
    periodic system marched from the same state with the same scheme and step: relative difference over the record
    (coordinates scaled by R for translations, the free rotor azimuth left out as in test_simulation.py), for all
    coordinates and for the rotor's own coordinates (teeter and blade modes) alone."""
    layout = model.layout
    keep = [i for i, name in enumerate(layout.names) if name != "rotor_azimuth"]
    rotor = [i for i, d in enumerate(layout.dofs) if d.kind in (DofKind.TEETER, DofKind.BLADE_MODE)]
    scale = model_scales(model)
    linear = None
    differences = {}
    for amplitude in (1e-4, 0.02, 0.04, 0.2):
        displacement = np.zeros(model.dimension)
        displacement[layout.index("teeter")] = amplitude
        run = simulate(model, NONLINEARITY_INFLOW_RATIO, InitialState(displacement, np.zeros(model.dimension)),
                       SimulationSettings(NONLINEARITY_REVOLUTIONS, 32, translation_limit=10.0, rotation_limit=3.0))
        assert run.stop_reason is StopReason.COMPLETED, run.stop_message
        if linear is None:
            linear = LinearizedSystem(run.trim.model, run.trim.displacement)
        history = march(linear, initial_time=0.0, initial_displacement=run.displacement[0],
                        initial_velocity=run.velocity[0], step=run.time[1] - run.time[0],
                        step_count=len(run.time) - 1, solver=GeneralizedAlpha(spectral_radius_at_infinity=0.9))
        nonlinear_part = (run.displacement - run.trim.displacement) / scale
        linear_part = (history.displacement - run.trim.displacement) / scale
        difference = np.abs(nonlinear_part - linear_part)
        differences[amplitude] = tuple(
            float(np.max(difference[:, rows]) / np.max(np.abs(linear_part[:, rows]))) for rows in (keep, rotor))
    return differences


def test_small_teeter_follows_the_linearised_system(teeter_runs):
    """0.1 mrad of teeter: the nonlinear response equals the linearised periodic system's within 1 % over 5 revs."""
    overall, rotor = teeter_runs[1e-4]
    assert overall < 0.01 and rotor < 0.01, teeter_runs


def test_large_teeter_leaves_the_linearised_system(teeter_runs):
    """0.2 rad (11.5 deg) of teeter, a large flapping excursion of a teetering proprotor: the response differs from
    the linear one by more than 5 % overall and in the rotor coordinates (teeter and blade modes) alone, and by more
    than ten times the small-amplitude difference. And the difference is nonlinearity, not an offset of the
    linearisation: in the weakly nonlinear range its relative size grows with the amplitude (0.04 rad against
    0.02 rad: by 2 for a quadratic, 4 for a cubic dominant term; asserted within [1.5, 4.5])."""
    small, large = teeter_runs[1e-4], teeter_runs[0.2]
    assert large[0] > 0.05 and large[1] > 0.05, teeter_runs
    assert large[0] > 10.0 * small[0], teeter_runs
    assert 1.5 < teeter_runs[0.04][0] / teeter_runs[0.02][0] < 4.5, teeter_runs


def test_amplitude_limit_stops_on_physical_coordinates_only(model):
    """A run with a translation limit at half the peak wing-tip translation of the same run without limits stops at
    the first sample beyond it, with the identical history up to there, an amplitude-limit event and a message
    naming the coordinate. The blade modal coordinates (kg^1/2 m, no physical size of their own) are not limited:
    before the stop they exceed the limit's number without stopping the run."""
    layout = model.layout
    displacement = np.zeros(model.dimension)
    displacement[layout.index("teeter")] = 0.05
    start = InitialState(displacement, np.zeros(model.dimension))
    free = simulate(model, 1.0, start, SimulationSettings(2.0, 32, translation_limit=10.0, rotation_limit=3.0))
    translations = [i for i, d in enumerate(layout.dofs) if d.unit == "m"]
    modal = [i for i, d in enumerate(layout.dofs) if d.kind is DofKind.BLADE_MODE]
    assert modal, "the elastic model has blade modal coordinates"
    perturbation = np.abs(free.displacement - free.trim.displacement)
    limit = 0.5 * float(np.max(perturbation[:, translations]))
    limited = simulate(model, 1.0, start, SimulationSettings(2.0, 32, translation_limit=limit, rotation_limit=3.0))
    first = int(np.argmax(np.max(perturbation[:, translations], axis=1) > limit))
    assert limited.stop_reason is StopReason.STOP_CONDITION
    assert len(limited.time) == first + 1
    assert np.array_equal(limited.displacement, free.displacement[: first + 1])
    worst = layout.names[translations[int(np.argmax(perturbation[first, translations]))]]
    assert "amplitude limit" in limited.stop_message and worst in limited.stop_message
    assert limited.events[-1].kind.value == "amplitude_limit"
    assert np.max(perturbation[:first, modal]) > limit


def test_what_if_change_acts_from_its_time_on(model):
    """Halving the wing torsional stiffness after two revolutions (elastic model): the identical history before,
    a different one after (by more than 10 % of the wing-tip pitch response), and the change logged at its time."""
    settings = SimulationSettings(4.0, 32, reuse_jacobians=False)
    pulse = TipImpulse("alpha_h", 300.0, 0.01)
    base = simulate(model, 1.0, pulse, settings)
    change = ParameterChange(2.0, {"wing": {"torsion_stiffness_factor": 0.5}}, "softer wing in torsion")
    changed = simulate(model, 1.0, pulse, settings, changes=(change,))
    pitch = model.layout.index("alpha_h")
    before = changed.revolution <= 2.0 - 1e-9
    assert np.array_equal(changed.displacement[before], base.displacement[before])
    after = changed.revolution > 3.0
    response = np.max(np.abs(base.displacement[:, pitch] - base.displacement[0, pitch]))
    assert np.max(np.abs(changed.displacement[after, pitch] - base.displacement[after, pitch])) > 0.1 * response
    event = next(e for e in changed.events if e.kind.value == "parameter_change")
    period = 2.0 * math.pi / model.parameters.rotor.rotational_speed
    assert event.time == pytest.approx(2.0 * period) and "softer" in event.text


def test_what_if_change_keeps_the_coordinates(model):
    """A what-if change mid-run changes the equations, not the meaning of the state (simulate builds the changed
    system with ``with_parameters``): the elastic model keeps its blade modes as coordinates, so the same q is the
    same blade deflection before and after. A wing change keeps the very basis; a blade change (1.5 -> 2.0 x the
    XV-15 blade's mass and stiffness per length) projects the new blade on the old modes, which scales the modal
    structural stiffness (EI and the propeller moment, both per length) by exactly 2.0 / 1.5."""
    from sim.workflows.simulation import changed_parameters

    config = load_config().merged_toml
    trim = trim_windmill(model, 1.0)
    shapes = trim.model.modal_basis.shapes
    rng = np.random.default_rng(7)
    q = trim.displacement + rng.normal(size=model.dimension) * 0.01
    tip = {name: value for name, _, value in trim.model.blade_tip_signals(np.zeros(1), q[None])}
    wing = trim.model.with_parameters(changed_parameters(config, {"wing": {"torsion_stiffness_factor": 0.5}}))
    assert wing.modal_basis is trim.model.modal_basis
    blade = trim.model.with_parameters(changed_parameters(config, {"blade": {"property_scale": 2.0}}))
    assert np.array_equal(blade.modal_basis.shapes, shapes)
    changed_tip = {name: value for name, _, value in blade.blade_tip_signals(np.zeros(1), q[None])}
    assert changed_tip.keys() == tip.keys()
    for name, value in changed_tip.items():
        np.testing.assert_allclose(value, tip[name], rtol=1e-6, atol=1e-12, err_msg=name)
    ratio = blade.modal_basis.stiffness_terms / trim.model.modal_basis.stiffness_terms
    finite = np.abs(trim.model.modal_basis.stiffness_terms) > 1e-9 * np.abs(trim.model.modal_basis.stiffness_terms).max()
    assert np.allclose(ratio[finite], 2.0 / 1.5, rtol=1e-10)
