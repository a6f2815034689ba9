"""A rotor with three blades: the multiblade transform makes the axial-flight equations constant (design.md), so the
Floquet multipliers of the periodic system in rotating coordinates must equal exp(lambda T) of the eigenvalues lambda
of the averaged fixed-frame system (Johnson, Rotorcraft Aeromechanics, ch. 15-16: multiblade coordinates give
constant coefficients for N_b >= 3 in axial flight). Both blade models on two hubs: the hub is one component
(``sim.system.hubs``), so the elastic blades on the hingeless hub are the same blade model as on the teeter. On the
gimballed hub the tilt beta_1c, beta_1s already is a fixed-frame coordinate whose root flap
beta_1c cos psi_m + beta_1s sin psi_m depends on the blade azimuth (Johnson, ch. 16, the gimballed rotor): a wrong
azimuth partial of that flap, or a gimbal turning all blades alike, leaves periodic terms in the fixed frame."""

import math

import numpy as np
import pytest

from ident.floquet import floquet
from ident.periodic_matrix import PeriodicMatrix
from sim.config import load_config
from sim.solvers.linearization import linearize
from sim.system.models import build_model
from sim.solvers.trim import trim_windmill


@pytest.fixture(scope="module", params=[("rigid", "hingeless"), ("elastic", "hingeless"), ("rigid", "gimballed"),
                                        ("elastic", "gimballed")], ids=lambda p: "-".join(p))
def three_blade_system(request):
    model_name, hub = request.param
    rotor = {"blade_count": 3, "hub": hub}
    if hub == "gimballed":
        rotor["gimbal_frequency_per_rev"] = 1.3  # a gimbal spring, so the tilt's stiffness enters too
    parameters = load_config(overrides={"rotor": rotor}).parameters
    model = build_model(parameters, model_name)
    trim = trim_windmill(model, 0.9)
    system = linearize(trim.model, trim.displacement, azimuth_samples=16)
    return model, system


def _per_blade_groups(layout):
    """Index tuples of the coordinates that are the same motion of each blade (flap_1, flap_2, flap_3; lag_m;
    mode_k_m), blade 1 first."""
    groups = {}
    for i, dof in enumerate(layout.dofs):
        if dof.blade is not None:
            groups.setdefault(dof.name[: -len(str(dof.blade))], []).append(i)
    return [tuple(indices) for indices in groups.values()]


def _multiblade_transform(model, times):
    """P(t), Pdot(t) with x_rotating = P x_fixed for the state (q, qdot)."""
    n = model.dimension
    omega = model.parameters.rotor.rotational_speed
    transforms, rates, accelerations = [], [], []
    for t in times:
        T = np.eye(n)
        Td = np.zeros((n, n))
        Tdd = np.zeros((n, n))
        for indices in _per_blade_groups(model.layout):
            for m, row in enumerate(indices):
                psi = omega * t + 2 * math.pi * m / len(indices)
                T[row, list(indices)] = [1.0, math.cos(psi), math.sin(psi)]
                Td[row, list(indices)] = [0.0, -omega * math.sin(psi), omega * math.cos(psi)]
                Tdd[row, list(indices)] = [0.0, -omega**2 * math.cos(psi), -omega**2 * math.sin(psi)]
        zero = np.zeros((n, n))
        transforms.append(np.block([[T, zero], [Td, T]]))
        rates.append(np.block([[Td, zero], [Tdd, Td]]))
    return np.array(transforms), np.array(rates)


def test_fixed_frame_system_is_constant_and_its_eigenvalues_are_the_floquet_exponents(three_blade_system):
    model, system = three_blade_system
    P, Pd = _multiblade_transform(model, system.times)
    fixed = np.linalg.solve(P, system.state_matrices @ P - Pd)
    mean = fixed.mean(axis=0)
    variation = np.max(np.abs(fixed - mean)) / np.max(np.abs(mean))
    assert variation < 1e-6  # constant coefficients (finite-difference noise of the linearisation only)
    result = floquet(PeriodicMatrix.from_samples(system.state_matrices, system.period), system.period, tolerance=1e-11)
    expected = np.exp(np.linalg.eigvals(mean) * system.period)
    ours = result.multipliers
    # match each expected multiplier to the nearest Floquet multiplier
    distances = np.abs(expected[:, None] - ours[None, :])
    from scipy.optimize import linear_sum_assignment

    rows, cols = linear_sum_assignment(distances)
    assert np.max(distances[rows, cols]) < 1e-7 * max(1.0, np.max(np.abs(expected)))
