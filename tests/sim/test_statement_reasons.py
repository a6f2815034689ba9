"""The reason of a statement not reproduced is measured: synthetic sensitivity sweeps whose changes are known give
the inputs that move a quantity, the linear factor that would reach the paper's number (closed form), the inputs
below the resolution left out, a mode becoming unstable named first, and the verdicts of the other configurations
(Singh & Chopra IV: elastic torsion 1/rev divergence 1.22)."""

import math
from dataclasses import replace

import numpy as np
import pytest

from sim.workflows.input_sensitivity import AssumedInput, InputSensitivity, JudgedQuantity, Measure, measure
from sim.workflows.paper_statements import Verdict, evaluate_statements
from sim.workflows.parametric import ModelStudy, ParametricStudy
from sim.workflows.reproduction import Configuration, ConfigurationResults
from sim.workflows.statement_reasons import quantity_reason, statement_reasons
from sim.workflows.sweep import CriticalInflow, SweepResult
from tests.synthetic_sweeps import RATIOS, synthetic_sweep



def _study(key: str, rigid: SweepResult | None, elastic: SweepResult) -> ParametricStudy:
    models = [ModelStudy("elastic", (), (), (elastic,))]
    if rigid is not None:
        models.insert(0, ModelStudy("rigid", (), (), (rigid,)))
    return ParametricStudy(key, None, np.array([1.0]), RATIOS, tuple(models), True)


INPUTS = (AssumedInput("pylon.pitch_inertia", 1.2, ("rigid", "elastic"), "synthetic"),
          AssumedInput("wing.structural_loss_factor", 1.2, ("rigid", "elastic"), "synthetic"),
          AssumedInput("elastic_blade.mass_radius_of_gyration", 1.2, ("elastic",), "synthetic"))


def _sensitivity() -> InputSensitivity:
    """Reference: rigid t 1.26 / c 1.18, elastic t 1.35 / c 1.217 (beam stable). The pitch inertia moves elastic t
    by -0.02 and c by +0.12; the loss factor moves elastic t by +0.0004 (below the resolution) and c by +0.009; the
    radius of gyration (elastic only) makes the beam mode unstable at 1.5."""
    reference = _study("pylon.pitch_inertia", synthetic_sweep("rigid", 1.26, 1.18), synthetic_sweep("elastic", 1.35, 1.217))
    perturbed = (
        _study("pylon.pitch_inertia", synthetic_sweep("rigid", 1.24, 1.28), synthetic_sweep("elastic", 1.33, 1.337)),
        _study("wing.structural_loss_factor", synthetic_sweep("rigid", 1.26, 1.19), synthetic_sweep("elastic", 1.3504, 1.226)),
        _study("elastic_blade.mass_radius_of_gyration", None, synthetic_sweep("elastic", 1.35, 1.217, beam=1.5)),
    )
    return InputSensitivity(RATIOS, INPUTS, reference, perturbed)


def test_the_measures_of_a_sweep_are_its_closed_form_values():
    """Stable modes with Re(s)/Omega = -(0.02 + 0.01 lambda): the decay rises with lambda, so it does not fall above
    1 (0), its peak over 0.1-0.4 is 0.024 and its mean over 0.3-1.5 is 0.029; t crosses zero at 1.35."""
    sweep = synthetic_sweep("elastic", 1.35, 1.217)
    assert measure(sweep, "zeta1", Measure.DECAY_FALL_ABOVE_1) == pytest.approx(0.0, abs=1e-15)
    assert measure(sweep, "zeta1", Measure.PEAK_DECAY_LOW_INFLOW) == pytest.approx(0.024)
    assert measure(sweep, "zeta1", Measure.MEAN_DECAY) == pytest.approx(0.029)
    assert measure(sweep, "t", Measure.BOUNDARY) == 1.35
    assert measure(sweep, "b", Measure.BOUNDARY) is None
    assert math.isnan(measure(sweep, "wing_yaw", Measure.BOUNDARY))  # no such mode: not "stable"
    assert math.isnan(measure(sweep, "wing_yaw", Measure.MEAN_DECAY))


def test_a_mode_missing_from_a_perturbed_sweep_is_said_and_ranked_as_a_change_of_status():
    """With the loss factor changed the synthetic elastic sweep has no mode b: the reason says "no such mode" (a
    missing mode read as stable would hide a naming failure) and ranks it first, before the size of any change."""
    sensitivity = _sensitivity()
    beamless = synthetic_sweep("elastic", 1.3504, 1.226)
    beamless = replace(beamless, modes=tuple(m for m in beamless.modes if m.label != "b"),
                       critical=tuple(c for c in beamless.critical if c.label != "b"))
    perturbed = (sensitivity.perturbed[0], _study("wing.structural_loss_factor", synthetic_sweep("rigid", 1.26, 1.19), beamless),
                 sensitivity.perturbed[2])
    reason = quantity_reason(replace(sensitivity, perturbed=perturbed), JudgedQuantity("elastic", "b", Measure.BOUNDARY))
    assert reason.strongest[0].input_key == "wing.structural_loss_factor"
    assert "stable -> no such mode" in reason.text()


def test_the_strongest_input_and_its_linear_factor_to_the_papers_number():
    """Elastic t 1.35 -> 1.33 for x1.2: reaching 1.22 linearly takes 1 + 0.2 (1.22 - 1.35) / (-0.02) = 2.3; the loss
    factor's +0.0004 lies below the resolution and is not named."""
    reason = quantity_reason(_sensitivity(), JudgedQuantity("elastic", "t", Measure.BOUNDARY, 1.22))
    assert [c.input_key for c in reason.strongest] == ["pylon.pitch_inertia"]
    assert reason.factor_to_paper == pytest.approx(2.3)
    assert "pylon.pitch_inertia x2.30" in reason.text() and "extrapolation" in reason.text()
    other_way = quantity_reason(_sensitivity(), JudgedQuantity("elastic", "t", Measure.BOUNDARY, 1.50))
    assert other_way.factor_to_paper == pytest.approx(-0.5)  # 1 + 0.2 (1.50 - 1.35) / (-0.02)
    assert "lies the other way" in other_way.text()


def test_a_quantity_no_input_moves_says_so_and_a_mode_turning_unstable_comes_first():
    sensitivity = _sensitivity()
    unmoved = quantity_reason(sensitivity, JudgedQuantity("rigid", "b", Measure.BOUNDARY))
    assert not unmoved.moved and "moved by no assumed input" in unmoved.text()
    beam = quantity_reason(sensitivity, JudgedQuantity("elastic", "b", Measure.BOUNDARY))
    assert beam.strongest[0].input_key == "elastic_blade.mass_radius_of_gyration"
    assert "stable -> 1.5000" in beam.text()
    rigid_inputs = {c.input_key for c in sensitivity.changes(JudgedQuantity("rigid", "c", Measure.BOUNDARY))}
    assert rigid_inputs == {"pylon.pitch_inertia", "wing.structural_loss_factor"}  # k_m is not in the rigid model
    chord = quantity_reason(sensitivity, JudgedQuantity("elastic", "c", Measure.BOUNDARY, 1.38))
    assert [c.input_key for c in chord.strongest] == ["pylon.pitch_inertia", "wing.structural_loss_factor"]
    assert chord.strongest[0].change == pytest.approx(0.12)


def test_reasons_are_given_for_the_statements_not_reproduced_with_the_other_configurations_verdicts():
    """Configuration 'assumed' has elastic t 1.35 beyond rigid 1.26 (torsion-divergence not reproduced), 'paper' has
    the paper's values (within 5 %): only 'assumed' gets a reason, which names the pitch inertia and says the
    statement is within 5 % in 'paper'."""
    def results(name, elastic):
        sweeps = (synthetic_sweep("rigid", 1.26, 1.18), synthetic_sweep("elastic", *elastic))
        return ConfigurationResults(Configuration(name, name, ""), sweeps, sweeps, (), _sensitivity())

    assumed, paper = results("assumed", (1.35, 1.217)), results("paper", (1.22, 1.38))
    statements = [evaluate_statements(assumed), evaluate_statements(paper)]
    reasons_assumed, reasons_paper = statement_reasons([assumed, paper], statements)
    torsion = next(r for r in reasons_assumed if r.identifier == "torsion-divergence")
    assert "within 5 % in paper" in torsion.text()
    assert "pylon.pitch_inertia" in torsion.text() and "elastic 1.350" in torsion.text()
    assert "torsion-divergence" not in {r.identifier for r in reasons_paper}
    not_reproduced = {s.identifier for s in statements[0] if s.verdict is Verdict.NOT_REPRODUCED}
    # chord-flutter: elastic 1.217 beyond rigid 1.18 as in the paper, its 1.38 missed: the same trend, with a reason
    assert {r.identifier for r in reasons_assumed} == not_reproduced | {"chord-flutter"}
    chord = next(r for r in reasons_assumed if r.identifier == "chord-flutter")
    assert chord.verdict is Verdict.SAME_TREND and "x1.27" in chord.text()  # 1 + 0.2 (1.38 - 1.217) / 0.12
    without = statement_reasons([replace(assumed, sensitivity=None)], [statements[0]])[0]
    assert all("no sensitivity" in r.text() for r in without)
    assert math.isclose(torsion.quantities[1].reference, 1.35)


def test_a_boundary_that_leaves_the_range_while_another_mode_diverges_says_where():
    """The rigid torsion divergence (t at 1.26, a real multiplier) is stable with the pitch inertia changed, while a
    mode named zeta1_2 diverges at 1.27 and the tracking was ambiguous at 1.2 (a split branch renamed, as measured on
    the baseline with pylon.yaw_inertia x1.2): the change says so instead of only "stable"; the chord flutter
    becoming stable with no other flutter says nothing more."""
    from sim.caveats import Caveat, CaveatKind

    sensitivity = _sensitivity()
    renamed = synthetic_sweep("rigid", None, None)
    divergence = CriticalInflow("zeta1_2", 1.27, 1.0, True, True, False, "zeta1")
    caveat = Caveat(CaveatKind.NOT_CONVERGED, "mode tracking", "zeta1_2 appeared", 1.2)
    renamed = replace(renamed, critical=renamed.critical + (divergence,), caveats=(caveat,))
    perturbed = (_study("pylon.pitch_inertia", renamed, synthetic_sweep("elastic", 1.33, 1.337)),) + sensitivity.perturbed[1:]
    changed = replace(sensitivity, perturbed=perturbed)
    (torsion, _) = changed.changes(JudgedQuantity("rigid", "t", Measure.BOUNDARY))
    assert torsion.perturbed is None and torsion.elsewhere == (
        "zeta1_2 divergence at 1.2700", "mode tracking ambiguous at inflow ratio 1.2")
    assert "1.2600 -> stable (unstable there instead: zeta1_2 divergence at 1.2700;" in torsion.describe()
    (chord, _) = changed.changes(JudgedQuantity("rigid", "c", Measure.BOUNDARY))
    assert chord.perturbed is None and chord.elsewhere == ()  # the only other instability is a divergence
