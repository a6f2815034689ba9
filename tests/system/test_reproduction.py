"""``whirl reproduce`` end to end on a small plan: the statements' values are the computed sweeps' and studies' (not
typed in), the report's three documents say the same, and the rigid baseline reproduces the paper's rigid-blade
boundaries (Singh & Chopra IV: torsion 1/rev divergence 1.26, chord 1.18; the calibration targets of the embedded
baseline) within 5 %."""

import base64
import json

import numpy as np
import pytest

from sim.workflows.input_sensitivity import AssumedInput, JudgedQuantity, Measure
from sim.workflows.paper_statements import STATEMENTS, Verdict, evaluate_statements
from sim.workflows.point_cache import PointCache
from sim.workflows.reproduction import ReproductionPlan, StudySpec, reproduce
from viz.cli.reproduce_command import configuration
from viz.reproduction_report import report_files

PLAN = ReproductionPlan(  # the baseline grid holds every continuation point of the study's GJ 1.0 (shared by the cache)
    baseline_inflow=tuple(np.round(np.arange(0.05, 1.6001, 0.05), 10)),
    study_inflow=(1.1, 1.2, 1.3, 1.4),
    studies=(StudySpec("9", "wing.torsion_stiffness_factor", (0.8, 1.0), title="wing torsional stiffness GJ factor"),),
    flap_factor_inflow=(0.05, 0.1, 0.2),
    sensitivity_inputs=(AssumedInput("pylon.pitch_inertia", 1.2, ("rigid", "elastic"), "calibrated"),),
    sensitivity_inflow=(1.1, 1.2, 1.3, 1.4),
)


@pytest.fixture(scope="module")
def reproduction(tmp_path_factory):
    results = reproduce([configuration("baseline")], PLAN, cache=PointCache(tmp_path_factory.mktemp("cache")))
    statements = [evaluate_statements(r) for r in results]
    return results[0], statements[0], report_files(results, statements, PLAN, wall_time=1.0)


def _statement(statements, identifier):
    return next(s for s in statements if s.identifier == identifier)


def test_the_baseline_boundaries_are_the_sweeps_and_the_rigid_ones_are_the_papers(reproduction):
    results, statements, _ = reproduction
    torsion = _statement(statements, "torsion-divergence")
    chord = _statement(statements, "chord-flutter")
    rigid, elastic = results.baseline_sweep("rigid"), results.baseline_sweep("elastic")
    assert torsion.rigid == f"{rigid.critical_inflow_ratio('t'):.3f}"
    assert torsion.elastic == f"{elastic.critical_inflow_ratio('t'):.3f}"
    assert chord.rigid == f"{rigid.critical_inflow_ratio('c'):.3f}"
    assert rigid.critical_inflow_ratio("t") == pytest.approx(1.26, rel=0.05)
    assert rigid.critical_inflow_ratio("c") == pytest.approx(1.18, rel=0.05)
    elastic_t = elastic.critical_inflow_ratio("t")
    expected = Verdict.WITHIN_5_PERCENT if abs(elastic_t - 1.22) <= 0.05 * 1.22 else (
        Verdict.SAME_TREND if elastic_t < rigid.critical_inflow_ratio("t") else Verdict.NOT_REPRODUCED)
    assert torsion.verdict is expected


def test_the_study_statement_reads_the_study(reproduction):
    """GJ factors 0.8 and 1.0: the rigid torsion boundary falls with GJ (paper V.A, Fig. 9)."""
    results, statements, _ = reproduction
    study = results.study("wing.torsion_stiffness_factor")
    rigid_t = study.model("rigid").curve("t").critical_inflow_ratio
    assert rigid_t[0] < rigid_t[1]
    item = _statement(statements, "gj-torsion")
    assert item.rigid == f"t: {rigid_t[0]:.3f}, {rigid_t[1]:.3f}"
    assert _statement(statements, "eib-chord").verdict is Verdict.NOT_COMPUTED


def test_the_report_documents_agree(reproduction):
    results, statements, files = reproduction
    document = json.loads(files["report.json"])
    assert len(document["statements"]) == len(STATEMENTS)
    for row, item in zip(document["statements"], statements):
        assert (row["id"], row["rigid"], row["elastic"], row["verdict"]) == (
            item.identifier, item.rigid, item.elastic, item.verdict.value)
        assert f"| {item.identifier} |" in files["report.md"]
    figures = [name for name in files if name.startswith("figures/")]
    assert figures and all(files[name][:8] == b"\x89PNG\r\n\x1a\n" for name in figures)
    for name in figures:
        assert base64.b64encode(files[name]).decode("ascii") in files["report.html"]
        assert f"]({name})" in files["report.md"]
    calibration = document["calibrations"][0]
    assert calibration["critical_inflow_ratio"]["rigid"]["t"] == results.baseline_sweep("rigid").critical_inflow_ratio(
        "t")


def test_the_elastic_calibration_variant_gives_the_values_its_file_states():
    """sim/data/variants/elastic-calibration.toml states the elastic-blade critical inflow ratios of its values, from
    bench/calibrate_elastic_baseline.py (same grid, 0.9:1.7:0.05, refined): torsion 1.2630, chord 1.4964 and the
    beam mode unstable at 1.322 (paper IV: 1.22, 1.38, beam stable: inside the plausible bounds the two unknowns cannot
    meet both targets)."""
    from sim.config import load_config_text
    from sim.system.models import build_model
    from sim.workflows.sweep import floquet_sweep

    variant = configuration("elastic-calibration")
    model = build_model(load_config_text(variant.config_toml, "<elastic calibration>").parameters, "elastic")
    sweep = floquet_sweep(model, np.round(np.arange(0.9, 1.7001, 0.05), 10))
    assert sweep.critical_inflow_ratio("t") == pytest.approx(1.2630, abs=1e-4)
    assert sweep.critical_inflow_ratio("c") == pytest.approx(1.4964, abs=1e-4)
    assert sweep.critical_inflow_ratio("b") == pytest.approx(1.3222, abs=1e-4)


def test_the_sensitivity_changes_the_input_it_names_and_every_statement_not_reproduced_has_a_reason(reproduction):
    """The sensitivity's pitch-inertia sweep (a configuration override in SI units) against a sweep of the same
    parameters built independently (dataclasses.replace of the loaded baseline): the same rigid boundaries; and
    report.json gives a measured reason for exactly the statements not reproduced (or their numbers missed), with the measured changes."""
    from dataclasses import replace

    from sim.config import load_config
    from sim.system.models import build_model
    from sim.workflows.parametric import STUDY_CRITICAL_TOLERANCE
    from sim.workflows.sweep import floquet_sweep

    results, statements, files = reproduction
    parameters = load_config().parameters
    changed = replace(parameters, pylon=replace(parameters.pylon, pitch_inertia=1.2 * parameters.pylon.pitch_inertia))
    direct = floquet_sweep(build_model(changed, "rigid"), PLAN.sensitivity_inflow,
                           critical_tolerance=STUDY_CRITICAL_TOLERANCE)
    for label in ("t", "c"):
        (change,) = results.sensitivity.changes(JudgedQuantity("rigid", label, Measure.BOUNDARY))
        assert change.perturbed == direct.critical_inflow_ratio(label)
        assert change.reference == results.sensitivity.reference_sweep("rigid").critical_inflow_ratio(label)
        assert change.change is not None and abs(change.change) > 2 * STUDY_CRITICAL_TOLERANCE
    document = json.loads(files["report.json"])
    explained = [s.identifier for s in statements if s.verdict is Verdict.NOT_REPRODUCED or (
        s.verdict is Verdict.SAME_TREND and s.identifier in ("torsion-divergence", "chord-flutter"))]
    assert [r["id"] for r in document["reasons"]] == explained
    for reason in document["reasons"]:
        assert f"- **{reason['id']}**: {reason['text']}" in files["report.md"]
    entry = document["sensitivity"][0]
    assert entry["input"] == "pylon.pitch_inertia"
    rigid_t = next(c for c in entry["changes"] if (c["model"], c["label"], c["measure"]) == (
        "rigid", "t", Measure.BOUNDARY.value))
    assert rigid_t["perturbed"] == direct.critical_inflow_ratio("t")


def test_the_quick_plan_keeps_three_distinct_values_of_every_study_with_its_ends():
    """A quick study repeated the baseline value (nu_beta factors 1, 1, 2.2): three distinct values, the full
    plan's first and last among them, the baseline 1.0 where the full plan has it inside."""
    full, quick = ReproductionPlan.full(), ReproductionPlan.quick()
    for full_spec, quick_spec in zip(full.studies, quick.studies):
        values = quick_spec.values
        assert len(set(values)) == 3 and values[0] == full_spec.values[0] and values[-1] == full_spec.values[-1]
        assert set(values) <= set(full_spec.values)
        if 1.0 in full_spec.values[1:-1]:
            assert 1.0 in values
