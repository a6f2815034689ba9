"""No silent fallbacks: every clamp, extrapolation, non-converged iteration and failed refinement is a caveat of the
result (``sim.caveats``), carried from the trim and the Floquet analysis up to the sweep and its JSON file.

Known answers: on the rigid baseline the windmill at lambda = 0.05 is in the turbulent-wake state (V / v_h < 2, where
momentum theory has no solution) with a trim collective of -0.95 deg, below the lag table's first collective (0 deg);
at lambda = 1.6 the blade tip runs at Mach 0.95 > air.mach_limit = 0.9; at lambda = 1.0 none of these holds.
"""

import json
import math

import numpy as np
import pytest

import sim.solvers.trim
from sim.caveats import CaveatKind
from sim.config import load_config
from sim.errors import ModeNotFoundError
from sim.system.models import build_model
from sim.solvers.stability import analyze_stability
from sim.workflows.sweep import AnalysisSettings, floquet_sweep
from sim.solvers.trim import trim_windmill
from viz.sweep_comparison import sweep_from_json
from viz.sweep_files import sweep_to_json


@pytest.fixture(scope="module")
def rigid():
    return build_model(load_config().parameters, "rigid")


def _kinds(caveats):
    return {(c.kind, c.quantity) for c in caveats}


def test_clamps_and_extrapolations_of_the_trim_are_reported(rigid):
    low = trim_windmill(rigid, 0.05)
    assert low.collective_deg < 0.0
    assert _kinds(low.caveats) == {(CaveatKind.CLAMPED, "induced velocity"),
                                   (CaveatKind.EXTRAPOLATED, "lag frequency table")}
    high = trim_windmill(rigid, 1.6)
    assert _kinds(high.caveats) == {(CaveatKind.CLAMPED, "Mach correction")}
    tip_mach = math.hypot(rigid.parameters.rotor.tip_speed,
                          rigid.parameters.flight_speed(1.6) + high.induced_velocity) / rigid.parameters.air.speed_of_sound
    assert tip_mach > rigid.parameters.air.mach_limit
    assert f"{tip_mach:.3f}" in next(c.message for c in high.caveats)
    assert trim_windmill(rigid, 1.0).caveats == ()


def test_the_elastic_model_reports_its_clamps_too():
    elastic = build_model(load_config().parameters, "elastic")
    assert (CaveatKind.CLAMPED, "induced velocity") in _kinds(trim_windmill(elastic, 0.05).caveats)
    assert (CaveatKind.CLAMPED, "Mach correction") in _kinds(trim_windmill(elastic, 1.6).caveats)


def test_a_floquet_analysis_short_of_its_tolerance_is_flagged(rigid):
    """The monodromy's error estimate cannot reach 1e-30: the point says NOT_CONVERGED (it used to be dropped)."""
    result = analyze_stability(rigid, 1.0, floquet_tolerance=1e-30)
    assert not result.floquet.converged
    assert (CaveatKind.NOT_CONVERGED, "Floquet monodromy") in _kinds(result.caveats)
    assert analyze_stability(rigid, 1.0).caveats == ()


def test_the_deflected_mode_fixed_point_stopping_at_its_pass_limit_is_flagged(monkeypatch):
    elastic = build_model(load_config().parameters, "elastic")
    converged = trim_windmill(elastic, 1.0)
    assert (CaveatKind.NOT_CONVERGED, "modes about the trim deflection") not in _kinds(converged.caveats)
    monkeypatch.setattr(sim.solvers.trim, "DEFLECTED_MODES_TOLERANCE", 0.0)
    stopped = trim_windmill(elastic, 1.0)
    assert (CaveatKind.NOT_CONVERGED, "modes about the trim deflection") in _kinds(stopped.caveats)


def test_a_refinement_that_falls_back_to_the_grid_is_flagged(rigid):
    """Inside the bracket of the torsion divergence the analysis finds no mode t: the refinement returns the grid
    point, not refined, with the reason; the sweep marks the critical value not refined and carries a NOT_REFINED
    caveat (before, the grid value came back as if refined)."""
    import sim.workflows.sweep

    sweep = floquet_sweep(rigid, [1.25, 1.26, 1.27], refine_critical=False)
    before, after = sweep.points[1], sweep.points[2]
    assert before.mode("t").real_part_per_rev <= 0.0 < after.mode("t").real_part_per_rev

    def lost(ratio):
        raise ModeNotFoundError(f"no mode labelled 't' at inflow ratio {ratio}")

    value, refined, reason = sim.workflows.sweep.RefinementTask(lost, 1e-4, None, ("", ()))(("t", before, after))
    assert value == 1.27 and not refined and "no mode labelled 't'" in reason
    refined_sweep = floquet_sweep(rigid, [1.25, 1.26, 1.27])
    assert refined_sweep.critical_entry("t").refined
    assert refined_sweep.critical_entry("t").inflow_ratio == pytest.approx(1.26, abs=0.005)
    original = sim.workflows.sweep.RefinementTask.__call__
    try:
        sim.workflows.sweep.RefinementTask.__call__ = lambda self, bracket: (bracket[2].inflow_ratio, False,
                                                                            "bracket lost")
        flagged = floquet_sweep(rigid, [1.25, 1.26, 1.27])
    finally:
        sim.workflows.sweep.RefinementTask.__call__ = original
    torsion = flagged.critical_entry("t")
    assert torsion.inflow_ratio == 1.27 and not torsion.refined
    assert (CaveatKind.NOT_REFINED, "critical inflow ratio of t") in _kinds(flagged.caveats)


def test_sweep_json_lists_the_caveats_and_reads_them_back(rigid):
    sweep = floquet_sweep(rigid, [0.05, 0.06])
    document = json.loads(sweep_to_json(sweep, ""))
    kinds = {(c["kind"], c["quantity"]) for c in document["caveats"]}
    assert ("clamped", "induced velocity") in kinds and ("extrapolated", "lag frequency table") in kinds
    assert all(c["inflow_ratio"] in (0.05, 0.06) for c in document["caveats"])
    assert sweep_from_json(json.dumps(document)).caveats == sweep.caveats


def test_a_mode_unstable_from_the_start_is_reported_as_such(rigid):
    """The rigid chord mode is unstable from 1.18: a sweep starting at 1.2 has no crossing, and used to call it
    stable."""
    sweep = floquet_sweep(rigid, [1.2, 1.25])
    chord = sweep.critical_entry("c")
    assert chord.unstable_from_start and chord.unstable and chord.kind == "flutter" and chord.inflow_ratio is None
    assert chord.frequency_per_rev == pytest.approx(0.538, abs=0.002)
    assert not sweep.critical_entry("b").unstable


def test_results_carry_the_model_they_were_computed_with():
    elastic = build_model(load_config().parameters, "elastic")
    assert floquet_sweep(elastic, [1.0], refine_critical=False).model == "elastic"
    from sim.workflows.simulation import ModePerturbation, SimulationSettings, simulate

    run = simulate(elastic, 1.0, ModePerturbation("c", 0.001), SimulationSettings(0.25, 32))
    assert run.model_name == "elastic"


def test_a_missing_label_is_a_message_not_a_bare_key_error(rigid):
    sweep = floquet_sweep(rigid, [1.0], refine_critical=False)
    with pytest.raises(ModeNotFoundError, match="no mode 'q9' in the rigid-blade sweep; modes: beta0"):
        sweep.curve("q9")
    with pytest.raises(ModeNotFoundError, match="'q9'"):
        sweep.critical_inflow_ratio("q9")
    with pytest.raises(ModeNotFoundError, match="no mode labelled 'q9' at inflow ratio 1; modes there: beta0"):
        analyze_stability(rigid, 1.0).mode("q9")
    assert np.isfinite(sweep.curve("c").real_part_per_rev).all()
