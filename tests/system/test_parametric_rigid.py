"""Parametric study of the wing torsional stiffness on the rigid-blade baseline (paper V.A, Fig. 9).

Published trend: "as the wing torsion mode frequency reduces, the torsion mode diverges at a lower inflow ratio,
leading to a significant reduction in the critical inflow ratio for the torsion mode". Invariant: at GJ factor 1 the
study reproduces the baseline sweep (1.26, 1.18, paper IV). (Not asserted because this model differs: the paper's
rigid-blade beam mode stays stable for every GJ factor; here it becomes unstable at lambda ~0.99 for GJ factor 0.6.)
"""

import numpy as np
import pytest

from sim.config import load_config
from sim.workflows.parametric import parametric_study


@pytest.fixture(scope="module")
def study():
    grid = np.round(np.arange(0.7, 1.601, 0.05), 10)
    return parametric_study(load_config().merged_toml, "wing.torsion_stiffness_factor", [0.6, 0.8, 1.0], grid,
                            model_names=("rigid",)).model("rigid")


def test_torsion_critical_inflow_ratio_falls_as_the_wing_softens_in_torsion(study):
    torsion = study.curve("t").critical_inflow_ratio
    assert np.all(np.isfinite(torsion))
    assert torsion[0] < torsion[1] < torsion[2]
    assert torsion[0] < 0.9 * torsion[2]  # "a significant reduction"


def test_the_study_reproduces_the_baseline_at_factor_one(study):
    assert study.curve("t").critical_inflow_ratio[2] == pytest.approx(1.26, abs=0.005)
    assert study.curve("c").critical_inflow_ratio[2] == pytest.approx(1.18, abs=0.005)


def _chord(parameter, values):
    grid = np.round(np.arange(0.7, 1.701, 0.05), 10)
    study = parametric_study(load_config().merged_toml, parameter, values, grid, model_names=("rigid",))
    return study.model("rigid").curve("c").critical_inflow_ratio


def test_chord_mode_is_more_stable_with_a_softer_wing_in_chord():
    """Paper V.A, Fig. 8: "As EI_c factor is reduced, the wing chord mode becomes more stable because its frequency
    moves farther away from the beta1 and zeta1 frequencies"."""
    chord = _chord("wing.chord_stiffness_factor", [0.6, 1.0, 1.4])
    assert chord[0] > chord[1] > chord[2]


def test_chord_stability_first_falls_then_rises_with_the_flap_frequency():
    """Paper V.B, Fig. 10: "wing chord mode stability initially reduces and then increases as nu_beta factor is
    increased from its baseline value" (teeter spring of eq 39)."""
    chord = _chord("rotor.teeter_frequency_factor", [1.0, 1.3, 2.0])
    assert chord[1] < chord[0] < chord[2]
