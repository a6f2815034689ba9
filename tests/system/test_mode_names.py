"""Mode names a user can trust: they follow the modes continuously along the sweep and along a study parameter,
through veerings and through the 1/rev split, and every instability is reported whatever its name.

Known behaviour of the baselines (paper sec. IV; this model's own sweeps): the rigid torsion mode splits at
lambda ~ 1.12 into two real multipliers (1/rev), the growing one crossing zero at 1.26; the elastic model's
differential lag mode zeta1 is a stable 1.0-1.6/rev mode with Re(s)/Omega between -0.01 and -0.2 over the range.
"""

import numpy as np
import pytest

from sim.config import load_config
from sim.system.models import build_model
from sim.workflows.parametric import parametric_study
from sim.workflows.sweep import analyze_by_continuation, floquet_sweep


def _continuous(curve, max_frequency_step, max_real_step):
    frequency = curve.frequency_per_rev
    real = curve.real_part_per_rev
    assert np.all(np.isfinite(frequency)) and np.all(np.isfinite(real)), curve.label
    assert np.max(np.abs(np.diff(frequency))) < max_frequency_step, (curve.label, np.diff(frequency))
    assert np.max(np.abs(np.diff(real))) < max_real_step, (curve.label, np.diff(real))


@pytest.fixture(scope="module")
def elastic_high_inflow():
    model = build_model(load_config().parameters, "elastic")
    return floquet_sweep(model, np.round(np.arange(1.30, 1.4501, 0.01), 10))


def test_the_elastic_zeta1_label_stays_on_the_lag_mode_at_high_inflow(elastic_high_inflow):
    """At lambda 1.38-1.42 the zeta1 label used to jump onto a 5.8/rev lag mode with Re(s)/Omega ~ -3.1: it stays on
    the lightly damped differential lag mode, its curves continuous."""
    zeta1 = elastic_high_inflow.curve("zeta1")
    assert np.all(zeta1.real_part_per_rev > -0.5) and np.all(zeta1.frequency_per_rev < 2.0)
    _continuous(zeta1, 0.05, 0.02)
    for label in ("b", "c", "beta1"):
        _continuous(elastic_high_inflow.curve(label), 0.05, 0.02)


def test_the_elastic_torsion_divergence_and_chord_flutter_are_reported_in_a_high_sweep(elastic_high_inflow):
    """Started at 1.30 (named by continuation from low inflow): the chord mode, unstable from 1.217, is reported as
    unstable from the start, and the torsion 1/rev divergence crosses at 1.350 as in the full sweep."""
    chord = elastic_high_inflow.critical_entry("c")
    assert chord.unstable_from_start and chord.kind == "flutter"
    torsion = elastic_high_inflow.critical_entry("t")
    assert torsion.kind == "divergence" and torsion.inflow_ratio == pytest.approx(1.350, abs=0.002)


def test_a_one_point_analysis_names_the_modes_as_the_sweep_does(elastic_high_inflow):
    point = analyze_by_continuation(build_model(load_config().parameters, "elastic"), 1.4)
    index = int(np.argmin(np.abs(elastic_high_inflow.inflow_ratio - 1.4)))
    for label in ("b", "c", "t", "zeta1", "beta1"):
        assert point.mode(label).real_part_per_rev == pytest.approx(
            elastic_high_inflow.curve(label).real_part_per_rev[index], abs=1e-9), label


def test_the_elastic_torsion_label_follows_the_growing_branch_of_its_split():
    """Elastic, wing GJ factor 0.6: the torsion mode splits on the 1/rev axis; the t label holds both branches and
    reports the crossing of the growing one (between 0.9 and 1.1), not a later re-attachment at ~1.5."""
    parameters = load_config(overrides={"wing": {"torsion_stiffness_factor": 0.6}}).parameters
    sweep = floquet_sweep(build_model(parameters, "elastic"), np.round(np.arange(0.8, 1.2001, 0.02), 10))
    torsion = sweep.critical_entry("t")
    assert torsion.kind == "divergence" and 0.9 < torsion.inflow_ratio < 1.1
    curve = sweep.curve("t")
    split = np.isfinite(curve.split_real_part_per_rev)
    assert np.all(curve.real_part_per_rev[split] >= curve.split_real_part_per_rev[split])


def test_the_torsion_divergence_keeps_its_name_along_the_lag_frequency_study():
    """Rigid, nu_zeta factor 1.0 to 1.6: the 1/rev divergence is named t at every value (it used to be t, zeta1,
    zeta1, zeta1, wing_yaw, t ...), so its study curve has no holes."""
    study = parametric_study(load_config().merged_toml, "rotor.lag_frequency_factor", [1.0, 1.2, 1.4, 1.6],
                             np.round(np.arange(1.0, 1.6001, 0.05), 10), model_names=("rigid",)).model("rigid")
    for sweep in study.sweeps:
        divergences = [c for c in sweep.critical if c.unstable and c.kind == "divergence"
                       and abs(c.frequency_per_rev - 1.0) < 1e-9]
        assert [c.label for c in divergences] == ["t"]
    assert np.all(np.isfinite(study.curve("t").critical_inflow_ratio))


def test_every_instability_of_a_study_is_reported():
    """Rigid, nu_beta factor 2.1 and 2.2: whatever modes go unstable (one near lambda 1.26, more critical than the
    beam mode), each sweep's every unstable mode is a curve of the study with its critical value and kind."""
    result = parametric_study(load_config().merged_toml, "rotor.teeter_frequency_factor", [2.1, 2.2],
                              np.round(np.arange(1.0, 1.7001, 0.05), 10), model_names=("rigid",))
    study = result.model("rigid")
    for i, sweep in enumerate(study.sweeps):
        for entry in sweep.critical:
            if entry.unstable:
                curve = study.curve(entry.label)
                assert curve.kind[i] == entry.kind
                assert (curve.unstable_from_start[i] == entry.unstable_from_start)
                if entry.inflow_ratio is not None:
                    assert curve.critical_inflow_ratio[i] == entry.inflow_ratio
    earliest = min(np.nanmin(c.critical_inflow_ratio) for c in study.curves if c.unstable_anywhere)
    assert earliest < 1.3
