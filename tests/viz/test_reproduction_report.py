"""The reproduction report shows every caveat behind its values: a synthetic configuration whose elastic baseline
sweep has a boundary that fell back to a grid value lists it in report.md and report.json, tied to that sweep; the
same configuration without the caveat says it has none."""

import json
from dataclasses import replace

from sim.caveats import Caveat, CaveatKind
from sim.workflows.paper_statements import evaluate_statements
from sim.workflows.reproduction import Configuration, ConfigurationResults, ReproductionPlan
from tests.synthetic_sweeps import RATIOS, synthetic_sweep
from viz.reproduction_report import caveat_lines, report_files

PLAN = ReproductionPlan(baseline_inflow=tuple(RATIOS), study_inflow=(1.0,), studies=(),
                        flap_factor_inflow=tuple(RATIOS))


def test_a_caveat_of_a_sweep_is_in_the_report_and_none_is_said():
    caveat = Caveat(CaveatKind.NOT_REFINED, "critical inflow ratio of c", "the bracket held two crossings", 1.2)
    elastic = replace(synthetic_sweep("elastic", 1.35, 1.217), caveats=(caveat,))
    sweeps = (synthetic_sweep("rigid", 1.26, 1.18), elastic)
    with_caveat = ConfigurationResults(Configuration("synthetic", "synthetic sweeps", ""), sweeps, sweeps, ())
    lines = caveat_lines(with_caveat)
    assert lines == ["elastic-blade baseline: critical inflow ratio of c not refined at inflow ratio 1.2: the bracket "
                     "held two crossings",
                     "elastic-blade nu_beta factor sweep: critical inflow ratio of c not refined at inflow ratio 1.2: "
                     "the bracket held two crossings"]
    files = report_files([with_caveat], [evaluate_statements(with_caveat)], PLAN)
    assert "### Caveats (2)" in files["report.md"] and f"- {lines[0]}" in files["report.md"]
    document = json.loads(files["report.json"])
    assert [(c["sweep"], c["kind"], c["inflow_ratio"]) for c in document["caveats"]] == [
        ("elastic-blade baseline", "not_refined", 1.2), ("elastic-blade nu_beta factor sweep", "not_refined", 1.2)]
    clean_sweeps = (sweeps[0], synthetic_sweep("elastic", 1.35, 1.217))
    clean = ConfigurationResults(Configuration("clean", "no caveats", ""), clean_sweeps, clean_sweeps, ())
    files = report_files([clean], [evaluate_statements(clean)], PLAN)
    assert "### Caveats (0)" in files["report.md"] and "No sweep of this configuration has a caveat" in files[
        "report.md"]
    assert json.loads(files["report.json"])["caveats"] == []
