"""The command line's output rule: the output place is checked before anything is computed, every command writes
all its files or none under one overwrite rule (--force), and SIGINT/SIGTERM keep what was computed, written as
valid files marked incomplete, with exit code 130/143.
"""

import json
import os
import signal
import subprocess
import sys
import time

import numpy as np
import pytest

import viz.figure_files
from viz.cli import main


def _main(capsys, *arguments):
    code = main([str(a) for a in arguments])
    captured = capsys.readouterr()
    return code, captured.out, captured.err


def _no_computation(*arguments, **keywords):
    raise AssertionError("the output place must be checked before anything is computed")


@pytest.mark.parametrize("command, module, function", [
    (["sweep", "--inflow", "1.0"], "viz.cli.sweep_command", "floquet_sweep"),
    (["simulate", "--inflow", "1.0", "--revs", "1"], "sim.workflows.simulation", "simulate"),
    (["study", "--parameter", "wing.torsion_stiffness_factor", "--values", "1", "--inflow", "1.0"],
     "sim.workflows.parametric", "parametric_study"),
    (["crosscheck", "--inflow", "1.0"], "sim.workflows.crosscheck", "crosscheck"),
    (["compare", "--models", "rigid", "--inflow", "1.0"], "viz.cli.compare_command", "floquet_sweep"),
    (["reproduce", "--quick", "--configurations", "baseline"], "sim.workflows.reproduction", "reproduce"),
])
@pytest.mark.parametrize("place", ["proc", "file", "below_file"])
def test_a_bad_output_place_fails_before_the_computation(command, module, function, place, tmp_path, capsys,
                                                         monkeypatch):
    monkeypatch.setattr(f"{module}.{function}", _no_computation)
    regular = tmp_path / "regular"
    regular.write_text("x")
    out = {"proc": "/proc/whirl-out", "file": regular, "below_file": regular / "sub"}[place]
    code, _, stderr = _main(capsys, *command, "--out", out)
    assert code == 2 and len(stderr.splitlines()) == 1 and stderr.startswith("whirl: error: --out"), stderr
    assert regular.read_text() == "x" and sorted(tmp_path.iterdir()) == [regular]


def test_an_existing_result_is_kept_without_force(tmp_path, capsys):
    out = tmp_path / "run"
    assert _main(capsys, "sweep", "--inflow", "0.05", "--out", out)[0] == 0
    before = {p.name: p.read_bytes() for p in out.iterdir()}
    code, _, stderr = _main(capsys, "sweep", "--inflow", "0.06", "--out", out)
    assert code == 2 and "--force" in stderr and "sweep.json" in stderr
    assert {p.name: p.read_bytes() for p in out.iterdir()} == before
    assert _main(capsys, "sweep", "--inflow", "0.06", "--out", out, "--force")[0] == 0
    assert json.loads((out / "sweep.json").read_text())["inflow_ratio"] == [0.06]
    assert sorted(p.name for p in out.iterdir()) == sorted(before)  # no temporary files left


@pytest.mark.parametrize("command", [
    ["sweep", "--inflow", "0.05"],
    ["study", "--parameter", "wing.torsion_stiffness_factor", "--values", "1", "--inflow", "0.05,0.06"],
])
def test_a_failing_figure_leaves_nothing_behind(command, tmp_path, capsys, monkeypatch):
    def broken(figure):
        raise MemoryError("no memory for the figure")

    monkeypatch.setattr(viz.figure_files, "figure_png", broken)
    out = tmp_path / "run"
    with pytest.raises(MemoryError):
        main([*command, "--out", str(out)])
    assert not out.exists()


def test_a_one_point_sweep_draws_without_warnings(tmp_path):
    run = subprocess.run([sys.executable, "-W", "error::UserWarning", "-m", "viz.cli", "sweep", "--inflow", "1.0",
                          "--out", str(tmp_path / "one")], capture_output=True, text=True, timeout=300)
    assert run.returncode == 0, run.stderr
    assert "Warning" not in run.stderr and (tmp_path / "one" / "damping.png").stat().st_size > 1000


def _start(tmp_path, *arguments):
    process = subprocess.Popen([sys.executable, "-m", "viz.cli", *arguments], stdout=subprocess.PIPE,
                               stderr=subprocess.PIPE, text=True, cwd=tmp_path)
    return process


def _stop_after_progress(process, marker: str, signal_number: int, timeout: float = 300.0):
    """Wait for the first stderr line holding ``marker`` (progress), then send the signal; (code, out, err)."""
    lines = []
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        line = process.stderr.readline()
        if not line:
            break
        lines.append(line)
        if marker in line:
            time.sleep(0.5)
            process.send_signal(signal_number)
            break
    out, err = process.communicate(timeout=timeout)
    return process.returncode, out, "".join(lines) + err


@pytest.mark.parametrize("signal_number, code", [(signal.SIGTERM, 143), (signal.SIGINT, 130)])
def test_an_interrupted_sweep_writes_what_it_computed(signal_number, code, tmp_path):
    process = _start(tmp_path, "sweep", "--inflow", "0.05:1.6:0.01", "--out", "run")
    returned, out, err = _stop_after_progress(process, "sweep: ", signal_number)
    assert returned == code, err
    document = json.loads((tmp_path / "run" / "sweep.json").read_text())
    assert document["complete"] is False and 1 <= len(document["inflow_ratio"]) < 156
    assert "INTERRUPTED" in out and signal.Signals(signal_number).name in err
    assert sorted(p.name for p in (tmp_path / "run").iterdir()) == ["damping.png", "frequency.png", "sweep.csv",
                                                                    "sweep.json"]


def test_an_interrupted_simulation_leaves_valid_recordings(tmp_path):
    from viz.mcap_reader import read_mcap
    from viz.rerun_reader import read_rrd_signals
    from viz.viewer import rerun_executable

    process = _start(tmp_path, "simulate", "--inflow", "1.0", "--revs", "400", "--steps-per-rev", "32", "--rrd",
                     "--mcap", "--out", "run")
    returned, out, err = _stop_after_progress(process, "simulate: step", signal.SIGTERM)
    assert returned == 143, err
    archive = np.load(tmp_path / "run" / "simulation.npz")
    assert not bool(archive["complete"]) and str(archive["stop_reason"]) == "interrupted"
    assert 1 < len(archive["time"]) < 400 * 32
    verify = subprocess.run([str(rerun_executable()), "rrd", "verify", str(tmp_path / "run" / "simulation.rrd")],
                            capture_output=True, text=True, timeout=120)
    assert verify.returncode == 0, verify.stderr
    for recorded in (read_mcap(tmp_path / "run" / "simulation.mcap"),
                     read_rrd_signals(tmp_path / "run" / "simulation.rrd")):
        assert dict(recorded.metadata)["complete"] == "false"
        assert len(recorded.time) == len(archive["time"])
        assert any(e.kind.value == "interrupted" and "SIGTERM" in e.text for e in recorded.events)


def test_an_interrupted_study_keeps_the_values_done(tmp_path):
    process = _start(tmp_path, "study", "--parameter", "wing.torsion_stiffness_factor", "--values", "0.8:1.2:0.1",
                     "--inflow", "1.1:1.4:0.05", "--out", "run")
    returned, out, err = _stop_after_progress(process, "study: 1/5", signal.SIGINT)
    assert returned == 130, err
    document = json.loads((tmp_path / "run" / "study.json").read_text())
    assert document["complete"] is False and 1 <= len(document["values"]) < 5


def test_an_interrupted_crosscheck_keeps_the_rows_done(tmp_path):
    process = _start(tmp_path, "crosscheck", "--inflow", "1.0,1.1", "--revs", "24", "--out", "run")
    returned, out, err = _stop_after_progress(process, "crosscheck: 1/2", signal.SIGTERM)
    assert returned == 143, err
    document = json.loads((tmp_path / "run" / "crosscheck.json").read_text())
    assert document["complete"] is False and {row["inflow_ratio"] for row in document["rows"]} == {1.0}
    assert not (tmp_path / "run" / "crosscheck.png").exists()


def test_reproduce_writes_its_report_and_names_the_statements_it_explains(tmp_path, capsys, monkeypatch):
    """``whirl reproduce`` on a tiny plan (one configuration, no study): exit 0, report.md/html/json written with the
    figures the command announced, and the statements the report explains (not reproduced, or the paper's number
    missed) listed at the command line, the same as report.json's reasons."""
    from sim.workflows.input_sensitivity import AssumedInput
    from sim.workflows.reproduction import ReproductionPlan

    tiny = ReproductionPlan(baseline_inflow=(0.05, 0.1), study_inflow=(0.1,), studies=(), flap_factor_inflow=(0.1,),
                            sensitivity_inputs=(AssumedInput("wing.structural_loss_factor", 1.2, ("rigid", "elastic"),
                                                             "calibrated"),),
                            sensitivity_inflow=(0.05, 0.1))
    monkeypatch.setattr(ReproductionPlan, "quick", classmethod(lambda cls: tiny))
    out = tmp_path / "report"
    code, stdout, _ = _main(capsys, "reproduce", "--quick", "--configurations", "baseline", "--out", out,
                            "--workers", "1", "--no-cache")
    assert code == 0, stdout
    document = json.loads((out / "report.json").read_text())
    explained = [f"{r['id']} ({next(s['verdict'] for s in document['statements'] if s['id'] == r['id'])})"
                 for r in document["reasons"]]
    assert explained and f"baseline: measured reasons in report.md for {', '.join(explained)}" in stdout
    assert (out / "report.html").read_text().startswith("<!DOCTYPE html>")
    assert len(list((out / "figures").iterdir())) == 10
