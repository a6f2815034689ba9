"""The paper's rigid-blade baseline (Singh & Chopra, sec. IV, Figs. 5-6; its Refs. 21-22).

Published: wing torsion "1/rev divergence" (real Floquet multiplier, periodic eigenvector dominated by 1/rev, damping
split) at V/(Omega R) = 1.26; wing chord instability at 1.18; wing beam mode stable at all inflow ratios with its
damping increasing; the differential lag mode zeta_1 stable. The two critical values were CALIBRATED on exactly this
case (pylon pitch inertia and wing loss factor, bench/calibrate_rigid_baseline.py), so this test guards the
calibration and the qualitative behaviour, which was not calibrated.
"""

import numpy as np
import pytest

from sim.config import load_config
from sim.system.models import build_model
from sim.workflows.sweep import floquet_sweep


@pytest.fixture(scope="module")
def sweep():
    model = build_model(load_config().parameters, "rigid")
    return floquet_sweep(model, np.round(np.arange(0.80, 1.601, 0.05), 10))


def test_critical_inflow_ratios_of_the_rigid_baseline(sweep):
    assert sweep.critical_inflow_ratio("t") == pytest.approx(1.26, abs=0.005)
    assert sweep.critical_inflow_ratio("c") == pytest.approx(1.18, abs=0.005)
    assert sweep.critical_inflow_ratio("b") is None
    assert sweep.critical_inflow_ratio("zeta1") is None


def test_torsion_instability_is_a_1_per_rev_divergence_with_a_split(sweep):
    torsion = next(c for c in sweep.critical if c.label == "t")
    assert torsion.real_multiplier and torsion.frequency_per_rev == pytest.approx(1.0, abs=1e-9)
    curve = sweep.curve("t")
    unstable = sweep.inflow_ratio > 1.3
    assert np.all(np.isfinite(curve.split_real_part_per_rev[unstable]))
    assert np.all(curve.split_real_part_per_rev[unstable] < 0.0)
    assert np.all(curve.real_part_per_rev[unstable] > 0.0)


def test_beam_mode_damping_increases_with_inflow(sweep):
    beam = sweep.curve("b").real_part_per_rev
    assert np.all(beam < 0.0)
    assert beam[-1] < beam[0]


def test_labels_hold_over_the_readme_sweep_range():
    """The README's main job (0.05:1.6:0.01 from low inflow, where the chord and zeta1 modes interact near lambda
    ~ 0.27): the labels carried along the whole range by continuity must still name the chord instability 1.18 and
    the torsion divergence 1.26 (paper sec. IV), and nothing else may go unstable."""
    model = build_model(load_config().parameters, "rigid")
    result = floquet_sweep(model, np.round(np.arange(0.05, 1.6001, 0.01), 10))
    found = {c.label: c.inflow_ratio for c in result.critical if c.inflow_ratio is not None}
    assert set(found) == {"c", "t"}
    assert found["c"] == pytest.approx(1.18, abs=0.005)
    assert found["t"] == pytest.approx(1.26, abs=0.005)
