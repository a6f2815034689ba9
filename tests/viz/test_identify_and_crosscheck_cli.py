"""whirl identify and whirl crosscheck on real runs: known answers from the Floquet analysis of the same condition."""

import json
import subprocess
import sys

import pytest


def _whirl(*arguments, timeout=600):
    return subprocess.run([sys.executable, "-m", "viz.cli", *arguments], capture_output=True, text=True,
                          timeout=timeout)


@pytest.fixture(scope="module")
def recording(tmp_path_factory):
    out = tmp_path_factory.mktemp("run")
    run = _whirl("simulate", "--inflow", "1.0", "--perturb", "impulse:x_h:800:0.01", "--revs", "30", "--out",
                 str(out), "--mcap")
    assert run.returncode == 0, run.stderr
    return out / "simulation.mcap"


def test_identify_recovers_the_chord_mode_and_shows_the_floquet_prediction(recording):
    """The impulse at the wing tip excites mainly the chord mode (Floquet at lambda = 1: 0.5382/rev, damping ratio
    0.0082); ERA on the wing-tip channels finds it to 0.001 in damping ratio and the command prints both."""
    run = _whirl("identify", str(recording), "--order", "40", "--plot")
    assert run.returncode == 0, run.stderr
    line = next(l for l in run.stdout.splitlines() if l.startswith("c "))
    floquet_frequency, floquet_damping, frequency, damping, difference = (float(v) for v in line.split()[1:6])
    assert abs(difference) < 1e-3 and abs(frequency - floquet_frequency) < 0.01 * floquet_frequency
    from PIL import Image

    for suffix in ("-stabilisation.png", "-fit.png"):
        image = Image.open(recording.with_name(recording.stem + suffix)).convert("L")
        assert image.getextrema()[0] < image.getextrema()[1]  # a drawn figure, not a blank page


def test_identify_rejects_a_missing_file_and_unknown_channels(recording, tmp_path):
    run = _whirl("identify", str(tmp_path / "nothing.mcap"))
    assert run.returncode == 2 and "no such file" in run.stderr
    run = _whirl("identify", str(recording), "--channels", "wing_tip/q_h")
    assert run.returncode == 2 and "wing_tip/q_h" in run.stderr


def test_crosscheck_writes_the_rows_with_the_required_keys(tmp_path):
    run = _whirl("crosscheck", "--inflow", "1.0", "--revs", "24", "--out", str(tmp_path))
    assert run.returncode == 0, run.stderr
    document = json.loads((tmp_path / "crosscheck.json").read_text())
    assert document["complete"] is True and document["model"] == "rigid"
    rows = document["rows"]
    keys = {"model", "inflow_ratio", "label", "method", "floquet_damping_ratio", "identified_damping_ratio",
            "floquet_frequency_per_rev", "identified_frequency_per_rev"}
    assert all(keys <= set(row) for row in rows)
    chord = next(r for r in rows if r["label"] == "c" and r["method"] == "era_once_per_rev")
    assert abs(chord["identified_damping_ratio"] - chord["floquet_damping_ratio"]) < 0.003
    assert (tmp_path / "crosscheck.csv").is_file() and (tmp_path / "crosscheck.png").is_file()


def test_study_writes_the_critical_inflow_ratios_per_value(tmp_path):
    run = _whirl("study", "--parameter", "wing.torsion_stiffness_factor", "--values", "0.8,1.0", "--inflow",
                 "0.8:1.6:0.1", "--out", str(tmp_path))
    assert run.returncode == 0, run.stderr
    document = json.loads((tmp_path / "study.json").read_text())
    index = document["values"].index(1.0)
    rigid = document["models"]["rigid"]
    assert abs(rigid["critical_inflow_ratio"]["t"][index] - 1.26) < 0.005
    assert abs(rigid["critical_inflow_ratio"]["c"][index] - 1.18) < 0.005
    assert rigid["kind"]["t"][index] == "divergence" and rigid["kind"]["c"][index] == "flutter"
    assert (tmp_path / "study.png").is_file()
    bad = _whirl("study", "--parameter", "wing.gj", "--values", "1", "--out", str(tmp_path / "bad"))
    assert bad.returncode == 2 and "wing.gj" in bad.stderr and not (tmp_path / "bad").exists()
