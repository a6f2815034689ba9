"""Floquet damping == damping identified from the nonlinear time response, elastic-blade model.

The same cross-check as test_crosscheck_rigid.py (``sim.workflows.crosscheck``): at each inflow ratio the Floquet analysis of
the linearised periodic system against ERA on once-per-revolution samples of the nonlinear RK4 simulation of the same
residual (the monodromy map). Required: damping ratio within 0.003 absolute or 5 % relative, whichever is larger, and
frequency within 1 %, for every mode b, c, t, zeta1 whose damping ratio magnitude is below 0.1; a mode that cannot be
identified must say why (its row's note), and no such mode may silently drop out.

The inflow ratios follow the model: a Floquet sweep of the elastic model (0.4 to 1.6) gives its first critical inflow
ratio lambda_f (the first zero crossing of any mode's real part, refined by the sweep); the
cross-check then takes seven points from 0.4 to lambda_f - 0.04 and two past it, lambda_f + 0.04 and + 0.09.

Slow (about 5.5 minutes on one core: at each of the nine points a perturbed and an unperturbed 32-revolution RK4 run
at 64 steps per revolution, plus the sweep); CI runs it (.ci/run runs every test, slow ones included).
"""

import numpy as np
import pytest

from sim.config import load_config
from sim.workflows.crosscheck import COMPARED_DAMPING_LIMIT, CROSSCHECK_LABELS, crosscheck
from sim.system.models import build_model
from sim.workflows.sweep import floquet_sweep

pytestmark = pytest.mark.slow

SWEEP_INFLOW_RATIOS = np.round(np.arange(0.4, 1.6 + 1e-9, 0.1), 3)
MARGIN_BELOW = 0.04
PAST_CRITICAL = (0.04, 0.09)


def _first_critical(sweep):
    """(label, lambda_f) of the first mode to become unstable (the sweep's critical inflow ratios, refined by
    Brent's method on the full analysis)."""
    found = [(entry.inflow_ratio, entry.label) for entry in sweep.critical if entry.inflow_ratio is not None]
    if not found:
        pytest.fail(f"the elastic model has no instability between inflow ratios {SWEEP_INFLOW_RATIOS[0]} and "
                    f"{SWEEP_INFLOW_RATIOS[-1]}: nothing to cross-check past a first critical inflow ratio")
    critical, label = min(found)
    return label, critical


@pytest.fixture(scope="module")
def checked():
    model = build_model(load_config().parameters, "elastic")
    sweep = floquet_sweep(model, SWEEP_INFLOW_RATIOS)
    label, critical = _first_critical(sweep)
    below = np.linspace(0.4, critical - MARGIN_BELOW, 7)
    ratios = tuple(float(r) for r in np.round(np.concatenate([below, critical + np.array(PAST_CRITICAL)]), 3))
    assert len(set(ratios)) == len(ratios) >= 8 and ratios[0] == 0.4
    result = crosscheck(model, ratios)
    print(f"first critical: mode {label} at inflow ratio {critical:.4f}")
    for r in result.rows:  # shown with -s, or with a failure
        identified = ("-" if r.identified_damping_ratio is None else
                      f"{r.identified_damping_ratio:+.5f} {r.identified_frequency_per_rev:.5f}")
        print(f"{r.method:17s} {r.inflow_ratio:6.3f} {r.label:6s} Floquet {r.floquet_damping_ratio:+.5f} "
              f"{r.floquet_frequency_per_rev:.5f} identified {identified}  {r.note}")
    return label, critical, ratios, result


def _once_per_rev(rows):
    return [r for r in rows if r.method == "era_once_per_rev"]


def test_every_lightly_damped_mode_agrees(checked):
    label, critical, ratios, result = checked
    rows = _once_per_rev(result.rows)
    assert {r.inflow_ratio for r in rows} == set(ratios)
    assert {(r.inflow_ratio, r.label) for r in rows} == {(x, m) for x in ratios for m in CROSSCHECK_LABELS}
    compared = [r for r in rows if abs(r.floquet_damping_ratio) < COMPARED_DAMPING_LIMIT]
    missing = [r for r in compared if r.identified_damping_ratio is None]
    assert not missing, [(r.inflow_ratio, r.label, r.floquet_damping_ratio, r.note) for r in missing]
    failures = [(r.inflow_ratio, r.label, r.floquet_damping_ratio, r.identified_damping_ratio,
                 r.floquet_frequency_per_rev, r.identified_frequency_per_rev, r.note) for r in compared if not r.agrees]
    assert not failures, failures
    # not vacuous: on average at least two of the four modes are lightly damped and compared at every point
    assert len(compared) >= 2 * len(ratios), [(r.inflow_ratio, r.label, r.floquet_damping_ratio) for r in rows]


def test_both_sides_of_the_first_instability_are_covered(checked):
    """The cross-check's own Floquet analyses put the first critical mode stable below lambda_f and unstable past
    it, and the identification sees the same sign at every point where that mode is lightly damped."""
    label, critical, ratios, result = checked
    if label not in CROSSCHECK_LABELS:
        pytest.fail(f"the elastic model's first instability is mode {label!r} at inflow ratio {critical:.3f}, not one "
                    f"of the cross-checked modes {CROSSCHECK_LABELS}: extend the cross-check to it")
    rows = [r for r in _once_per_rev(result.rows) if r.label == label]
    below = [r for r in rows if r.inflow_ratio < critical]
    past = [r for r in rows if r.inflow_ratio > critical]
    assert len(past) == len(PAST_CRITICAL) and all(r.floquet_damping_ratio < 0.0 for r in past), (critical, rows)
    assert below[-1].floquet_damping_ratio > 0.0, (critical, rows)
    light = [r for r in rows if abs(r.floquet_damping_ratio) < COMPARED_DAMPING_LIMIT]
    assert light and all(r.identified_damping_ratio is not None
                         and np.sign(r.identified_damping_ratio) == np.sign(r.floquet_damping_ratio) for r in light), (
        [(r.inflow_ratio, r.floquet_damping_ratio, r.identified_damping_ratio, r.note) for r in light])
