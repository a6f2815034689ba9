"""whirl compare: sweeps overlaid (paper Fig. 6), with known answers.

- Synthetic sweeps whose damping is linear in the inflow ratio, Re(s)/Omega = a (lambda - lambda_f), with the
  critical values stored in the sweep files: the comparison reports exactly the stored values, their differences,
  and the analytic gap between the curves on the common inflow ratios; the figures draw exactly the sweep data.
- A real rigid-blade run reproduces the paper's rigid-blade baseline (Singh & Chopra, sec. IV): wing chord mode
  unstable at V/(Omega R) = 1.18 (Fig. 6 and its text), wing torsion 1/rev divergence at 1.26 (text of Figs. 4-5);
  calibrated on this case, see tests/system/test_rigid_baseline.py.
- Bad input exits 2 with one stderr line naming the problem and writes nothing.
"""

from __future__ import annotations

import json
import math
import subprocess
import sys

import numpy as np
import pytest

from sim.config import load_config
from sim.system.models import build_model
from sim.workflows.sweep import CriticalInflow, ModeCurve, SweepResult, floquet_sweep, parse_inflow_range
from viz.cli import main
from viz.comparison_plots import lines_by_gid, plot_comparison_damping, plot_comparison_frequency
from viz.sweep_comparison import compare_sweeps, read_sweep_file, sweep_from_json
from viz.sweep_files import sweep_to_json

# synthetic sweeps: label -> (slope of Re(s)/Omega, critical inflow ratio or None, frequency per rev, real multiplier)
RIGID = {"c": (0.05, 1.18, 0.55, False), "b": (0.0, None, 0.35, False), "t": (0.4, 1.26, 1.0, True),
         "zeta1": (0.0, None, 1.2, False)}
ELASTIC = {"c": (0.05, 1.38, 0.53, False), "b": (0.0, None, 0.34, False), "t": (0.4, 1.22, 1.0, True),
           "zeta1": (0.0, None, 1.1, False)}
STABLE_LEVEL = {"b": -0.02, "zeta1": -0.1}


def synthetic_sweep(model: str, ratios: np.ndarray, modes: dict) -> SweepResult:
    curves, critical = [], []
    for label, (slope, crossing, frequency, real) in modes.items():
        real_part = slope * (ratios - crossing) if crossing is not None else np.full(len(ratios), STABLE_LEVEL[label])
        split = np.where(ratios > crossing, -real_part, np.nan) if real else np.full(len(ratios), np.nan)
        curves.append(ModeCurve(label, f"mode {label}", np.full(len(ratios), frequency) + 0.01 * ratios, real_part,
                                -real_part / frequency, np.asarray(ratios > (crossing or 9.0)) & real, split))
        critical.append(CriticalInflow(label, crossing, None if crossing is None else frequency, real))
    curves.append(ModeCurve("rotor_azimuth", "rotor azimuth (neutral)", np.zeros(len(ratios)), np.zeros(len(ratios)),
                            np.zeros(len(ratios)), np.zeros(len(ratios), bool), np.full(len(ratios), np.nan)))
    return SweepResult(model, ratios, np.radians(20.0 + 10.0 * ratios), tuple(curves), tuple(critical), True, 0)


@pytest.fixture()
def synthetic_files(tmp_path):
    rigid = synthetic_sweep("rigid", np.round(np.arange(0.8, 1.6001, 0.02), 10), RIGID)
    elastic = synthetic_sweep("elastic", np.round(np.arange(0.9, 1.6001, 0.05), 10), ELASTIC)
    paths = []
    for sweep in (rigid, elastic):
        (tmp_path / sweep.model).mkdir()
        path = tmp_path / sweep.model / "sweep.json"
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_text(sweep_to_json(sweep, ""), encoding="utf-8")
        paths.append(path)
    return rigid, elastic, paths


def _run(capsys, *arguments):
    code = main(["compare", *map(str, arguments)])
    captured = capsys.readouterr()
    return code, captured.out, captured.err


def _table_row(stdout: str, label: str) -> list[str]:
    return next(line.split() for line in stdout.splitlines() if line.split()[:1] == [label])


def test_compare_of_sweep_files_reports_the_stored_critical_values_and_their_differences(synthetic_files, tmp_path,
                                                                                         capsys):
    rigid, elastic, paths = synthetic_files
    out = tmp_path / "compare"
    code, stdout, stderr = _run(capsys, "--sweeps", *paths, "--out", out)
    assert code == 0, stderr
    document = json.loads((out / "compare.json").read_text())
    assert document["reference"] == "rigid" and document["labels"] == ["c", "b", "t", "zeta1"]
    by_name = {s["name"]: s for s in document["sweeps"]}
    for sweep, modes in ((rigid, RIGID), (elastic, ELASTIC)):
        entry = by_name[sweep.model]
        for label, (_, crossing, frequency, real) in modes.items():
            assert entry["critical"][label]["inflow_ratio"] == crossing  # exactly the value stored in the file
            assert entry["critical"][label]["real_multiplier"] is real
            curve = entry["curves"][label]
            assert curve["inflow_ratio"] == sweep.inflow_ratio.tolist()
            assert curve["real_part_per_rev"] == sweep.curve(label).real_part_per_rev.tolist()
            assert curve["frequency_per_rev"] == sweep.curve(label).frequency_per_rev.tolist()
    differences = document["differences"]
    assert differences["c"] == {"rigid": 0.0, "elastic": pytest.approx(1.38 - 1.18, abs=1e-12)}
    assert differences["t"]["elastic"] == pytest.approx(1.22 - 1.26, abs=1e-12)
    assert differences["b"] == {"rigid": None, "elastic": None}
    # aligned on the elastic grid (every rigid 0.02 step that is a 0.05 step): 0.9, 1.0, ..., 1.6
    assert document["common_inflow_ratio"] == pytest.approx(np.arange(0.9, 1.6001, 0.1).tolist(), abs=1e-9)
    # equal slopes: the chord curves are 0.05 * (1.38 - 1.18) = 0.01 apart everywhere; b: 0; zeta1: 0
    assert document["max_real_part_difference"]["c"]["elastic"] == pytest.approx(0.01, abs=1e-12)
    assert document["max_real_part_difference"]["b"]["elastic"] == 0.0
    # the printed table: values side by side, elastic - rigid
    assert _table_row(stdout, "c")[-4:] == ["1.1800", "1.3800", "+0.2000", "0.0100"]
    assert _table_row(stdout, "t")[-4:-1] == ["1.2600*", "1.2200*", "-0.0400"]
    assert _table_row(stdout, "b")[-4:-1] == ["stable", "stable", "-"]
    assert sorted(p.name for p in out.iterdir()) == ["compare-damping.png", "compare-frequency.png", "compare.json"]


def test_the_figures_draw_the_sweep_data(synthetic_files):
    rigid, elastic, paths = synthetic_files
    comparison = compare_sweeps([read_sweep_file(p) for p in paths], ("c", "t"))
    damping = lines_by_gid(plot_comparison_damping(comparison))
    frequency = lines_by_gid(plot_comparison_frequency(comparison))
    for sweep, modes in ((rigid, RIGID), (elastic, ELASTIC)):
        for label in ("c", "t"):
            line = damping[f"{sweep.model}/{label}/real_part"]
            np.testing.assert_array_equal(line.get_xdata(), sweep.inflow_ratio)
            np.testing.assert_array_equal(line.get_ydata(), sweep.curve(label).real_part_per_rev)
            np.testing.assert_array_equal(frequency[f"{sweep.model}/{label}/frequency"].get_ydata(),
                                          sweep.curve(label).frequency_per_rev)
            marker = damping[f"{sweep.model}/{label}/critical"]
            assert list(marker.get_xdata()) == [modes[label][1]] and list(marker.get_ydata()) == [0.0]
        split = damping[f"{sweep.model}/t/split_real_part"]
        np.testing.assert_array_equal(split.get_ydata(), sweep.curve("t").split_real_part_per_rev)
    # one colour per label, one line style per sweep
    assert damping["rigid/c/real_part"].get_color() == damping["elastic/c/real_part"].get_color()
    assert damping["rigid/c/real_part"].get_color() != damping["rigid/t/real_part"].get_color()
    assert damping["rigid/c/real_part"].get_linestyle() != damping["elastic/c/real_part"].get_linestyle()
    assert list(damping["zero"].get_ydata()) == [0.0, 0.0]


def test_sweep_file_round_trip_keeps_every_value_and_missing_points():
    sweep = synthetic_sweep("rigid", np.array([1.0, 1.1, 1.2, 1.3]), RIGID)
    sweep.curve("c").real_part_per_rev[2] = np.nan  # a point where the mode was not found (null in the file)
    back = sweep_from_json(sweep_to_json(sweep, "x = 1"))
    assert back.model == "rigid" and back.complete
    np.testing.assert_allclose(back.collective, sweep.collective, rtol=1e-14)
    for curve in sweep.modes:
        again = back.curve(curve.label)
        for field in ("frequency_per_rev", "real_part_per_rev", "damping_ratio", "split_real_part_per_rev",
                      "real_multiplier"):
            np.testing.assert_array_equal(getattr(again, field), getattr(curve, field))
    assert back.critical == sweep.critical


def test_rigid_compare_reproduces_the_papers_rigid_baseline_and_reuses_its_sweep_file(tmp_path, capsys,
                                                                                       monkeypatch):
    out = tmp_path / "run"
    run = subprocess.run([sys.executable, "-m", "viz.cli", "compare", "--models", "rigid", "--inflow", "1.1:1.3:0.02",
                          "--out", str(out)], capture_output=True, text=True, timeout=300)
    assert run.returncode == 0, run.stderr
    # progress goes to stderr (every line of it is progress), results to stdout
    assert "rigid sweep: 11/11" in run.stderr and "rigid sweep" not in run.stdout.replace("rigid-blade sweep", "")
    assert all(line.startswith("rigid sweep: ") for line in run.stderr.splitlines()), run.stderr
    document = json.loads((out / "compare.json").read_text())
    critical = document["sweeps"][0]["critical"]
    assert critical["c"]["inflow_ratio"] == pytest.approx(1.18, abs=0.005)  # paper sec. IV, Fig. 6
    assert critical["t"]["inflow_ratio"] == pytest.approx(1.26, abs=0.005)  # paper sec. IV, Figs. 4-5
    assert critical["t"]["real_multiplier"] and critical["b"]["inflow_ratio"] is None
    stored = json.loads((out / "rigid" / "sweep.json").read_text())
    assert {k: critical[k]["inflow_ratio"] for k in critical} == {k: stored["critical_inflow_ratio"][k] for k in critical}
    assert float(_table_row(run.stdout, "c")[-1]) == pytest.approx(critical["c"]["inflow_ratio"], abs=5e-5)

    def no_recomputation(*arguments, **keywords):
        raise AssertionError("--sweeps must not recompute")

    monkeypatch.setattr("viz.cli.compare_command.floquet_sweep", no_recomputation)
    again = tmp_path / "again"
    code, stdout, stderr = _run(capsys, "--sweeps", out / "rigid" / "sweep.json", "--out", again)
    assert code == 0, stderr
    assert json.loads((again / "compare.json").read_text())["sweeps"][0]["critical"] == critical


def test_rigid_and_elastic_compare_equals_the_sweeps_of_each_model(tmp_path, capsys):
    """A small elastic run: each model's critical values are those of its own floquet_sweep on the same ratios."""
    ratios = "1.15:1.25:0.05"
    out = tmp_path / "both"
    code, stdout, stderr = _run(capsys, "--models", "rigid,elastic", "--inflow", ratios, "--labels", "c", "--out", out)
    assert code == 0, stderr
    assert "elastic-blade model is not validated" in stderr and "whirl: error" not in stderr
    assert "not validated" not in stdout  # notes go to stderr, results to stdout
    document = json.loads((out / "compare.json").read_text())
    values = {s["name"]: s["critical"]["c"]["inflow_ratio"] for s in document["sweeps"]}
    parameters = load_config().parameters
    for name in ("rigid", "elastic"):
        direct = floquet_sweep(build_model(parameters, name), parse_inflow_range(ratios))
        assert values[name] == direct.critical_inflow_ratio("c")
        assert read_sweep_file(out / name / "sweep.json").critical_inflow_ratio("c") == values[name]
    assert document["differences"]["c"]["elastic"] == pytest.approx(values["elastic"] - values["rigid"], abs=1e-15)


def test_an_interrupted_sweep_keeps_the_computed_sweep_files_and_writes_no_comparison(tmp_path, capsys,
                                                                                        monkeypatch):
    finished = synthetic_sweep("rigid", np.array([1.1, 1.2, 1.3]), RIGID)

    def sweep(model, ratios, *, progress, executor, cache):
        if model.name == "elastic":
            raise KeyboardInterrupt
        return finished

    monkeypatch.setattr("viz.cli.compare_command.floquet_sweep", sweep)
    out = tmp_path / "stopped"
    code, stdout, _ = _run(capsys, "--models", "rigid,elastic", "--inflow", "1.1:1.3:0.1", "--out", out)
    assert code == 130 and "INTERRUPTED" in stdout
    assert sorted(str(p.relative_to(out)) for p in out.rglob("*")) == ["rigid", "rigid/sweep.json"]
    assert read_sweep_file(out / "rigid" / "sweep.json").critical == finished.critical


@pytest.mark.parametrize("arguments, message", [
    (["--models", "rigid,turbine"], "unknown model 'turbine'"),
    (["--models", "rigid,rigid"], "more than once"),
    (["--models", "rigid", "--labels", "c,q9"], "q9 not in the rigid-blade model"),
    (["--models", "rigid", "--labels", "c,,t"], "--labels"),
    (["--models", "rigid", "--inflow", "1.3:1.1:0.1"], "--inflow '1.3:1.1:0.1' is not 'start:stop:step'"),
    (["--sweeps", "missing/sweep.json"], "missing/sweep.json: no such file"),
    (["--sweeps", "{files}/rigid/sweep.json", "--models", "rigid"], "do not give --models"),
    (["--sweeps", "{files}/rigid/sweep.json", "--labels", "c,eta1"], "eta1 not in the rigid sweep"),
    (["--sweeps", "{files}/broken.json"], "broken.json: not a sweep file: invalid JSON"),
    (["--sweeps", "{files}/no-modes.json"], "no-modes.json: not a valid sweep file: missing modes"),
    (["--sweeps", "{files}/short.json"], "short.json: not a valid sweep file: modes[0].real_part_per_rev has 40"),
])
def test_bad_input_exits_2_with_one_line_and_writes_nothing(arguments, message, synthetic_files, tmp_path, capsys,
                                                            monkeypatch):
    rigid, _, paths = synthetic_files
    monkeypatch.chdir(tmp_path)
    document = json.loads(paths[0].read_text())
    (tmp_path / "broken.json").write_text(paths[0].read_text()[:-40])
    (tmp_path / "no-modes.json").write_text(json.dumps({k: v for k, v in document.items() if k != "modes"}))
    document["modes"][0]["real_part_per_rev"] = document["modes"][0]["real_part_per_rev"][:-1]
    (tmp_path / "short.json").write_text(json.dumps(document))
    before = sorted(tmp_path.rglob("*"))
    out = tmp_path / "out"
    code, stdout, stderr = _run(capsys, *[a.format(files=tmp_path) for a in arguments], "--out", out)
    assert code == 2
    assert len(stderr.splitlines()) == 1 and stderr.startswith("whirl: error: ") and message in stderr, stderr
    assert not out.exists() and sorted(tmp_path.rglob("*")) == before


def test_existing_outputs_need_force(synthetic_files, tmp_path, capsys):
    _, _, paths = synthetic_files
    out = tmp_path / "twice"
    assert _run(capsys, "--sweeps", *paths, "--out", out)[0] == 0
    written = {p: p.read_bytes() for p in out.iterdir()}
    code, _, stderr = _run(capsys, "--sweeps", paths[0], "--labels", "c", "--out", out)
    assert code == 2 and len(stderr.splitlines()) == 1
    assert "compare-damping.png" in stderr and "--force" in stderr
    assert {p: p.read_bytes() for p in out.iterdir()} == written  # untouched, no temporary files left
    assert _run(capsys, "--sweeps", paths[0], "--labels", "c", "--out", out, "--force")[0] == 0
    assert json.loads((out / "compare.json").read_text())["labels"] == ["c"]
    assert sorted(p.name for p in out.iterdir()) == sorted(p.name for p in written)


def test_an_out_that_is_a_file_and_two_sweeps_of_one_model_are_handled(synthetic_files, tmp_path, capsys):
    _, _, paths = synthetic_files
    (tmp_path / "file").write_text("x")
    code, _, stderr = _run(capsys, "--sweeps", *paths, "--out", tmp_path / "file")
    assert code == 2 and "is not a directory" in stderr
    comparison = compare_sweeps([read_sweep_file(paths[0]), read_sweep_file(paths[0])], ("c",),
                                sources=[str(paths[0])] * 2)
    assert comparison.names == ("rigid:rigid#1", "rigid:rigid#2")
    assert comparison.row("c").differences == (0.0, 0.0)
    assert math.isclose(comparison.row("c").max_real_part_difference[1], 0.0)


def test_a_label_the_model_has_but_the_sweep_never_found_is_shown_as_missing_not_an_error():
    """With --models the labels are checked against the model before computing ('beta1_2' exists only where a mode was
    left without a label); a label absent from the computed sweep has a NaN curve and no critical value."""
    from viz.sweep_comparison import SweepComparisonError, comparison_table

    sweep = synthetic_sweep("rigid", np.array([1.1, 1.2, 1.3]), RIGID)
    with pytest.raises(SweepComparisonError, match="beta1_2 not in the rigid sweep"):
        compare_sweeps([sweep], ("c", "beta1_2"))
    comparison = compare_sweeps([sweep], ("c", "beta1_2"), allow_missing=True)
    assert comparison.row("beta1_2").entries == (None,) and comparison.row("c").values == (1.18,)
    assert np.all(np.isnan(comparison.curve("rigid", "beta1_2").real_part_per_rev))
    assert next(line for line in comparison_table(comparison) if line.startswith("beta1_2")).split()[-1] == "n/a"
