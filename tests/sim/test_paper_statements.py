"""The paper's statements are judged from computed values and fail where they should: synthetic sweeps whose
critical inflow ratios are the paper's give "within 5 %", values in the paper's order but not within 5 % give "same
trend", values in the other order "not reproduced" (Singh & Chopra IV: torsion 1/rev divergence 1.22 elastic /
1.26 rigid, chord 1.38 elastic / 1.18 rigid)."""

import numpy as np

from sim.workflows.paper_statements import STATEMENTS, Verdict, evaluate_statements
from sim.workflows.reproduction import Configuration, ConfigurationResults
from tests.synthetic_sweeps import RATIOS, synthetic_sweep



def _results(rigid: tuple[float, float], elastic: tuple[float, float]) -> ConfigurationResults:
    sweeps = (synthetic_sweep("rigid", *rigid), synthetic_sweep("elastic", *elastic))
    return ConfigurationResults(Configuration("synthetic", "synthetic sweeps", ""), sweeps, sweeps, ())


def _verdict(results, identifier):
    return next(s for s in evaluate_statements(results) if s.identifier == identifier)


def test_the_papers_numbers_are_within_5_percent():
    results = _results(rigid=(1.26, 1.18), elastic=(1.22, 1.38))
    for identifier in ("torsion-divergence", "chord-flutter"):
        assert _verdict(results, identifier).verdict is Verdict.WITHIN_5_PERCENT
    assert _verdict(results, "chord-flutter").elastic == "1.380"


def test_the_right_order_without_the_numbers_is_the_same_trend_and_the_wrong_order_is_not_reproduced():
    """This model's baseline: chord 1.180 rigid / 1.217 elastic (the paper's order, not its 1.38) and torsion 1.260 /
    1.350 (elastic later than rigid: the paper's order reversed)."""
    results = _results(rigid=(1.26, 1.18), elastic=(1.350, 1.217))
    assert _verdict(results, "chord-flutter").verdict is Verdict.SAME_TREND
    torsion = _verdict(results, "torsion-divergence")
    assert torsion.verdict is Verdict.NOT_REPRODUCED and torsion.elastic == "1.350" and torsion.rigid == "1.260"


def test_statements_without_their_results_are_not_computed():
    results = _results(rigid=(1.26, 1.18), elastic=(1.22, 1.38))
    evaluated = {s.identifier: s for s in evaluate_statements(results)}
    assert len(evaluated) == len(STATEMENTS)
    for identifier in ("eib-chord", "gj-torsion", "nub-torsion", "precone-torsion"):
        assert evaluated[identifier].verdict is Verdict.NOT_COMPUTED and "no study" in evaluated[identifier].note


def test_the_verdicts_across_configurations_show_what_a_statement_depends_on():
    """Two configurations, one with the paper's boundaries and one with the elastic torsion value beyond the rigid
    one: the cross-configuration table gives each its own verdict and values."""
    from dataclasses import replace

    from viz.reproduction_report import verdict_counts, verdicts_across_configurations

    first = _results(rigid=(1.26, 1.18), elastic=(1.22, 1.38))
    second = _results(rigid=(1.26, 1.18), elastic=(1.350, 1.217))
    second = replace(second, configuration=Configuration("other", "other values", ""))
    first = replace(first, configuration=Configuration("paper", "the paper's values", ""))
    rows = {row["id"]: row for row in verdicts_across_configurations(
        [first, second], [evaluate_statements(first), evaluate_statements(second)])}
    torsion = rows["torsion-divergence"]["configurations"]
    assert torsion["paper"] == {"verdict": "within 5 %", "rigid": "1.260", "elastic": "1.220"}
    assert torsion["other"] == {"verdict": "not reproduced", "rigid": "1.260", "elastic": "1.350"}
    assert rows["chord-flutter"]["configurations"]["other"]["verdict"] == "same trend"
    counts = dict(verdict_counts([first, second], [evaluate_statements(first), evaluate_statements(second)]))
    # the second moves torsion from within 5 % to not reproduced and chord from within 5 % to the same trend
    assert counts["other"][Verdict.WITHIN_5_PERCENT] == counts["paper"][Verdict.WITHIN_5_PERCENT] - 2
    assert counts["other"][Verdict.NOT_REPRODUCED] == counts["paper"][Verdict.NOT_REPRODUCED] + 1
    assert sum(counts["other"].values()) == len(STATEMENTS)


def _gj_study(rigid_failed: bool):
    """A GJ study (0.6, 0.8, 1.0): torsion unstable from the start at 0.6, then 1.1 and 1.26 in both models."""
    from sim.workflows.parametric import ModelStudy, ParametricStudy, StudyCurve, StudyFailure

    values = np.array([0.6, 0.8, 1.0])

    def model(name, failed):
        curve = StudyCurve("t", "t", np.array([np.nan, 1.1, 1.26]), np.array([True, False, False]),
                           (None, "divergence", "divergence"), np.full(3, 1.0))
        failures = (StudyFailure(0.8, "trim did not converge"),) if failed else ()
        sweeps = (None,) * 3 if failed else (synthetic_sweep(name, 1.26, 1.18),) * 3
        return ModelStudy(name, (curve,), failures, sweeps)

    return ParametricStudy("wing.torsion_stiffness_factor", None, values, RATIOS,
                           (model("rigid", rigid_failed), model("elastic", False)), True)


def test_a_study_value_that_failed_makes_its_statements_not_computed_and_unstable_from_start_is_said():
    from dataclasses import replace

    base = _results(rigid=(1.26, 1.18), elastic=(1.22, 1.38))
    computed = _verdict(replace(base, studies=(_gj_study(rigid_failed=False),)), "gj-torsion")
    assert computed.rigid == "t: <start, 1.100, 1.260" and computed.verdict is Verdict.SAME_TREND
    failed = _verdict(replace(base, studies=(_gj_study(rigid_failed=True),)), "gj-torsion")
    assert failed.verdict is Verdict.NOT_COMPUTED and "0.8 (trim did not converge)" in failed.note


def test_a_baseline_grid_without_a_statements_window_leaves_it_not_computed():
    """The chord-damping peak is judged over inflow ratios 0.1-0.4 and the zeta1 damping over 0.3-1.5: sweeps from
    1.55 hold neither, so both statements are not computed (not judged on an empty window)."""
    high = RATIOS[RATIOS >= 1.55]
    sweeps = (synthetic_sweep("rigid", 1.26, 1.18, ratios=high), synthetic_sweep("elastic", 1.22, 1.38, ratios=high))
    evaluated = {s.identifier: s for s in evaluate_statements(
        ConfigurationResults(Configuration("high", "from 1.55", ""), sweeps, sweeps, ()))}
    for identifier in ("chord-peak", "zeta1-damping"):
        assert evaluated[identifier].verdict is Verdict.NOT_COMPUTED
        assert "no inflow ratio in" in evaluated[identifier].note
    assert evaluated["torsion-divergence"].verdict is Verdict.WITHIN_5_PERCENT
