"""whirl identify's Floquet comparison is formed from two independent quantities and shows a disagreement where the
record's system is not the one the Floquet analysis is computed for.

Known answers: the rigid baseline at lambda = 1.0 has its chord mode at 0.5382/rev with damping ratio 0.0082
(Floquet); with the wing torsional stiffness x 0.8 the chord damping ratio is 0.0134 (0.5339/rev), a difference of
0.005, larger than the agreement criterion (0.003 or 5 %, frequency 1 %; ``sim.workflows.crosscheck``).
"""

import json
import subprocess
import sys

import pytest


def _whirl(*arguments, timeout=600):
    return subprocess.run([sys.executable, "-m", "viz.cli", *arguments], capture_output=True, text=True,
                          timeout=timeout)


def _simulate(out, *extra):
    run = _whirl("simulate", "--inflow", "1.0", "--perturb", "impulse:x_h:800:0.01", "--revs", "30", "--out",
                 str(out), "--mcap", *extra)
    assert run.returncode == 0, run.stderr
    return out / "simulation.mcap"


@pytest.fixture(scope="module")
def baseline_recording(tmp_path_factory):
    return _simulate(tmp_path_factory.mktemp("baseline"))


def _chord_row(path):
    return next(row for row in json.loads(path.read_text())["comparison"] if row["label"] == "c")


def test_the_identified_column_is_the_identified_pole(baseline_recording, tmp_path):
    """The JSON rows hold both sides; the identified damping ratio is that of the ERA pole listed among the
    identified modes (so it is not the Floquet value copied), and the two agree on the baseline record."""
    out = tmp_path / "identify.json"
    run = _whirl("identify", str(baseline_recording), "--order", "40", "--json", str(out))
    assert run.returncode == 0, run.stderr
    document = json.loads(out.read_text())
    chord = _chord_row(out)
    assert set(chord) >= {"label", "floquet_damping_ratio", "identified_damping_ratio", "floquet_frequency_per_rev",
                          "identified_frequency_per_rev"}
    assert chord["floquet_damping_ratio"] == pytest.approx(0.0082, abs=5e-5)
    identified = [m for m in document["identified_modes"]
                  if abs(m["frequency_per_rev"] - chord["identified_frequency_per_rev"]) < 1e-9]
    assert len(identified) == 1 and identified[0]["damping_ratio"] == pytest.approx(
        chord["identified_damping_ratio"], rel=1e-9)
    assert chord["identified_damping_ratio"] != chord["floquet_damping_ratio"]
    assert abs(chord["identified_damping_ratio"] - chord["floquet_damping_ratio"]) < 1e-3 and chord["agrees"]
    assert document["floquet_condition"]["matches_one_condition"] is True


def test_the_comparison_fails_against_another_system(baseline_recording, tmp_path):
    """The same baseline record compared with the Floquet analysis of a wing softer in torsion (GJ x 0.8): the chord
    damping ratios differ by 0.005 and the row says DIFFERS."""
    config = tmp_path / "soft.toml"
    config.write_text("[wing]\ntorsion_stiffness_factor = 0.8\n")
    out = tmp_path / "identify.json"
    run = _whirl("identify", str(baseline_recording), "--order", "40", "--config", str(config), "--json", str(out))
    assert run.returncode == 0, run.stderr
    chord = _chord_row(out)
    assert chord["floquet_damping_ratio"] == pytest.approx(0.0134, abs=2e-4)
    assert chord["identified_damping_ratio"] == pytest.approx(0.0082, abs=1e-3)
    assert chord["agrees"] is False
    assert any(line.startswith("c ") and line.rstrip().endswith("DIFFERS") for line in run.stdout.splitlines())


def test_a_change_at_the_start_is_part_of_the_condition(tmp_path):
    """A record made with --change 0:wing.torsion_stiffness_factor=0.8 holds the softer wing from its start: the
    Floquet prediction is computed for that system (0.0134), and agrees with the record; compared with the
    baseline (--config of the unchanged system) it differs."""
    recording = _simulate(tmp_path / "run", "--change", "0:wing.torsion_stiffness_factor=0.8")
    out = tmp_path / "identify.json"
    run = _whirl("identify", str(recording), "--order", "40", "--json", str(out))
    assert run.returncode == 0, run.stderr
    chord = _chord_row(out)
    assert chord["floquet_damping_ratio"] == pytest.approx(0.0134, abs=2e-4) and chord["agrees"] is True
    assert json.loads(out.read_text())["floquet_condition"]["changes_applied"]
    baseline = tmp_path / "baseline.toml"
    baseline.write_text("[wing]\ntorsion_stiffness_factor = 1.0\n")
    against = tmp_path / "against.json"
    run = _whirl("identify", str(recording), "--order", "40", "--config", str(baseline), "--json", str(against))
    assert run.returncode == 0, run.stderr
    assert _chord_row(against)["agrees"] is False


def test_a_record_of_several_conditions_is_said_to_be_no_check(tmp_path):
    """A change after the start: the record holds two systems; identify warns and marks every row as no check."""
    recording = _simulate(tmp_path / "run", "--change", "10:wing.torsion_stiffness_factor=0.8")
    out = tmp_path / "identify.json"
    run = _whirl("identify", str(recording), "--order", "40", "--json", str(out))
    assert run.returncode == 0, run.stderr
    assert "does not hold one condition" in run.stderr and "changes during the record" in run.stderr
    document = json.loads(out.read_text())
    assert document["floquet_condition"]["matches_one_condition"] is False
    assert all(row["agrees"] is None for row in document["comparison"])
    assert "no check" in run.stdout


def test_a_ramp_record_is_said_to_be_no_check(tmp_path):
    run = _whirl("simulate", "--perturb", "ramp:1.0:1.1", "--revs", "12", "--out", str(tmp_path / "ramp"), "--mcap")
    assert run.returncode == 0, run.stderr
    run = _whirl("identify", str(tmp_path / "ramp" / "simulation.mcap"), "--order", "20")
    assert run.returncode == 0, run.stderr
    assert "does not hold one condition" in run.stderr and "inflow ratio varies" in run.stderr


def test_labels_are_those_of_a_sweep_at_the_same_condition(tmp_path):
    """At lambda = 1.3 (rigid) the sweep from low inflow names the 1/rev divergence t (unstable, real multiplier) and
    the 1.14/rev lag mode zeta1; a one-point analysis by participation alone called the divergence zeta1."""
    from sim.config import load_config
    from sim.system.models import build_model
    from sim.workflows.sweep import analyze_by_continuation, floquet_sweep

    import numpy as np

    model = build_model(load_config().parameters, "rigid")
    sweep = floquet_sweep(model, np.round(np.arange(0.05, 1.3001, 0.01), 10), refine_critical=False)
    point = analyze_by_continuation(model, 1.3)
    for mode in point.modes:
        curve = sweep.curve(mode.label)
        assert mode.real_part_per_rev == pytest.approx(curve.real_part_per_rev[-1], abs=1e-9), mode.label
        assert mode.frequency_per_rev == pytest.approx(curve.frequency_per_rev[-1], abs=1e-9), mode.label
    assert point.mode("t").real_multiplier and point.mode("t").real_part_per_rev > 0.0
    assert point.mode("zeta1").frequency_per_rev == pytest.approx(1.136, abs=2e-3)
