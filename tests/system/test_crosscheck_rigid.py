"""Floquet damping == damping identified from the nonlinear time response (design.md; issue: cross-validation).

Rigid-blade baseline, nine inflow ratios from 0.4 to past the first critical one (chord 1.18): the Floquet analysis of
the linearised periodic system against ERA on once-per-revolution samples of the nonlinear RK4 simulation of the same
residual (the monodromy map). Required: damping ratio within 0.003 absolute or 5 % relative, whichever is larger, and
frequency within 1 %, for every mode b, c, t, zeta1 whose damping ratio magnitude is below 0.1; a mode that cannot be
identified must say why (its row's note), and no such mode may silently drop out.
"""

import numpy as np
import pytest

from sim.config import load_config
from sim.workflows.crosscheck import crosscheck
from sim.system.models import build_model

INFLOW_RATIOS = (0.4, 0.6, 0.8, 0.9, 1.0, 1.1, 1.15, 1.2, 1.25)


@pytest.fixture(scope="module")
def result():
    model = build_model(load_config().parameters, "rigid")
    return crosscheck(model, INFLOW_RATIOS)


def test_every_lightly_damped_mode_agrees(result):
    rows = [r for r in result.rows if r.method == "era_once_per_rev"]
    assert {r.inflow_ratio for r in rows} == set(INFLOW_RATIOS)
    compared = [r for r in rows if abs(r.floquet_damping_ratio) < 0.1]
    missing = [r for r in compared if r.identified_damping_ratio is None]
    assert not missing, [(r.inflow_ratio, r.label, r.note) for r in missing]
    failures = [(r.inflow_ratio, r.label, r.floquet_damping_ratio, r.identified_damping_ratio,
                 r.floquet_frequency_per_rev, r.identified_frequency_per_rev) for r in compared if not r.agrees]
    assert not failures, failures
    assert len(compared) >= 30
    worst = max(abs(r.damping_difference) for r in compared)
    assert worst < 0.003


def test_both_sides_of_the_chord_instability_are_covered(result):
    chord = [r for r in result.rows if r.method == "era_once_per_rev" and r.label == "c"]
    assert min(r.floquet_damping_ratio for r in chord) < 0.0 < max(r.floquet_damping_ratio for r in chord)
    assert all(np.sign(r.identified_damping_ratio) == np.sign(r.floquet_damping_ratio) for r in chord)
