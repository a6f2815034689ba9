"""A Floquet point of the two-bladed rotor integrates one blade passage (``sim.solvers.stability.analyze_point``
passes the model's blade-passage symmetry to ``ident.floquet``): its multipliers equal those of the whole
revolution integrated from the same linearisation."""

import numpy as np
import pytest
from scipy.optimize import linear_sum_assignment

from ident.floquet import floquet
from ident.periodic_matrix import PeriodicMatrix
from sim.config import load_config
from sim.solvers.linearization import linearize
from sim.solvers.stability import analyze_point
from sim.system.models import build_model


@pytest.mark.parametrize("name", ["rigid", "elastic"])
def test_the_point_integrates_one_blade_passage_and_agrees_with_the_whole_revolution(name):
    """Both models at lambda 1.1: ``integrated_passages`` 2, and the multipliers of the point equal the whole
    revolution's to 1e-10 relative (the Floquet tolerance), half the evaluations of A."""
    model = build_model(load_config().parameters, name)
    analysis = analyze_point(model, 1.1)
    result = analysis.floquet
    system = linearize(analysis.trim.model, analysis.trim.displacement)
    assert system.passages == 2 and result.integrated_passages == 2
    n = system.mass.shape[1]
    whole = floquet(PeriodicMatrix.from_samples(system.state_matrices, system.period), system.period,
                    harmonic_weights=np.concatenate([np.ones(n), np.zeros(n)]))
    distance = np.abs(result.multipliers[:, None] - whole.multipliers[None, :])
    rows, columns = linear_sum_assignment(distance)
    assert np.max(distance[rows, columns] / np.maximum(1.0, np.abs(whole.multipliers[columns]))) < 1e-10
    assert 2 * result.matrix_evaluations == whole.matrix_evaluations
