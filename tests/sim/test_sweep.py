"""Sweep bookkeeping: the inflow range syntax, and an interrupted sweep keeps what it computed."""

import numpy as np
import pytest

from sim.config import load_config
from sim.errors import WhirlflutterError
from sim.system.models import build_model
from sim.workflows.sweep import AnalysisSettings, PointTask, floquet_sweep, parse_inflow_range


def test_inflow_range_includes_the_stop_value():
    values = parse_inflow_range("0.05:1.6:0.01")
    assert len(values) == 156 and values[0] == 0.05 and values[-1] == 1.6
    assert list(parse_inflow_range("0.4,0.8")) == [0.4, 0.8]


@pytest.mark.parametrize("text", ["1:0.5:0.1", "0.1:1:0", "a:b:c", "0.5,-1", "nan"])
def test_bad_inflow_ranges_are_rejected(text):
    with pytest.raises(WhirlflutterError):
        parse_inflow_range(text)


def test_interrupted_sweep_returns_the_points_computed():
    model = build_model(load_config().parameters, "rigid")
    calls = {"count": 0}

    task = PointTask(model, AnalysisSettings())

    def counted(ratio):  # the continuation from low inflow up to 0.5 is not counted
        calls["count"] += ratio >= 0.5
        if calls["count"] > 3:
            raise KeyboardInterrupt
        return task(ratio)

    result = floquet_sweep(model, [0.5, 0.6, 0.7, 0.8, 0.9], point_task=counted)
    assert not result.complete
    assert np.array_equal(result.inflow_ratio, [0.5, 0.6, 0.7])
    full = floquet_sweep(model, [0.5, 0.6, 0.7])
    assert np.allclose(result.curve("c").real_part_per_rev, full.curve("c").real_part_per_rev, rtol=0, atol=1e-12)


def test_configurations_differing_only_in_the_elastic_blade_data_share_rigid_points_and_no_elastic_ones():
    """The rigid-blade model reads no elastic-blade parameter (invariant): with the control-system torsion restraint
    and another blade radius of gyration its analysis is bit-identical, so its cache key is the same; the
    elastic-blade model's key changes."""
    from dataclasses import replace

    from sim.solvers.stability import analyze_point
    from sim.workflows.sweep import model_fingerprint

    parameters = load_config().parameters
    from sim.parameters import TorsionRestraint

    elastic_blade = parameters.elastic_blade
    changed = replace(parameters, elastic_blade=replace(
        elastic_blade, torsion_restraint=TorsionRestraint.CONTROL_SYSTEM_AT_PITCH_BEARING,
        mass_radius_of_gyration=1.3 * elastic_blade.mass_radius_of_gyration))
    first = analyze_point(build_model(parameters, "rigid"), 1.0).point
    second = analyze_point(build_model(changed, "rigid"), 1.0).point
    np.testing.assert_array_equal(first.multipliers, second.multipliers)
    assert model_fingerprint(build_model(parameters, "rigid")) == model_fingerprint(build_model(changed, "rigid"))
    assert model_fingerprint(build_model(parameters, "elastic")) != model_fingerprint(build_model(changed, "elastic"))
