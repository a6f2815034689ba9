"""A real simulation written to .rrd and .mcap and read back with independent readers; interrupted runs; the CLI."""

import subprocess
import sys

import numpy as np
import pytest

from sim.config import load_config
from sim.system.models import build_model
from sim.workflows.simulation import SimulationSettings, TipImpulse, simulate
from sim.solvers.time_integration import StopReason
from viz.mcap_reader import read_mcap
from viz.mcap_recording import write_mcap
from viz.rerun_reader import read_rrd_signals
from viz.rerun_recording import write_rrd
from viz.simulation_recording import recording_data, simulation_signals
from viz.viewer import rerun_executable

START = 1_797_501_600_000_000_000
"""The runs' wall-clock start in these tests (2026-12-17T10:00:00Z)."""


@pytest.fixture(scope="module")
def loaded():
    return load_config()


@pytest.fixture(scope="module")
def run(loaded):
    model = build_model(loaded.parameters, "rigid")
    return simulate(model, 1.0, TipImpulse("x_h", 500.0, 0.01), SimulationSettings(2.0, 32),
                    config_toml=loaded.merged_toml)


def _check_round_trip(result, recorded):
    expected = {s.path: s.values for s in simulation_signals(result)}
    assert {s.path for s in recorded.signals} == set(expected)
    for signal in recorded.signals:
        assert np.array_equal(signal.values, expected[signal.path]), signal.path
    assert np.allclose(recorded.time, result.time, atol=1e-9)
    assert recorded.config_toml == result.config_toml


def test_rrd_and_mcap_hold_the_simulated_arrays(run, tmp_path):
    data = recording_data(run, deflection_scale=20.0, blade_deflection_scale=1.0, metadata=(("model", "rigid"),),
                          start_time_unix_nanoseconds=START)
    rrd = write_rrd(data, tmp_path / "simulation.rrd")
    mcap = write_mcap(data, tmp_path / "simulation.mcap")
    _check_round_trip(run, read_rrd_signals(rrd))
    _check_round_trip(run, read_mcap(mcap))
    verify = subprocess.run([str(rerun_executable()), "rrd", "verify", str(rrd)], capture_output=True, text=True,
                            timeout=300)
    assert verify.returncode == 0, verify.stderr
    # the recording carries the run's config, so it can be re-analysed: it loads to the same parameters
    again = tmp_path / "again.toml"
    again.write_text(read_mcap(mcap).config_toml)
    assert load_config(again).parameters.wing == load_config().parameters.wing


def test_interrupted_run_still_gives_a_valid_recording(loaded, tmp_path):
    """Ctrl-C in the middle of marching: the history up to the last step is returned and written."""
    model = build_model(loaded.parameters, "rigid")

    def interrupting(step, total):  # Ctrl-C arriving between steps, where the march reports its progress
        if step >= 50:
            raise KeyboardInterrupt

    result = simulate(model, 1.0, TipImpulse("x_h", 500.0, 0.01), SimulationSettings(5.0, 32),
                      config_toml=loaded.merged_toml, progress=interrupting)
    assert result.stop_reason is StopReason.INTERRUPTED
    assert 1 < len(result.time) < 5 * 32 + 1
    assert result.events[-1].kind.value == "interrupted"
    data = recording_data(result, deflection_scale=20.0, blade_deflection_scale=1.0, metadata=(("model", "rigid"),),
                          start_time_unix_nanoseconds=START)
    _check_round_trip(result, read_mcap(write_mcap(data, tmp_path / "cut.mcap")))
    _check_round_trip(result, read_rrd_signals(write_rrd(data, tmp_path / "cut.rrd")))


def test_cli_simulate_writes_files_and_refuses_to_overwrite(tmp_path):
    out = tmp_path / "run"
    command = [sys.executable, "-m", "viz.cli", "simulate", "--inflow", "0.9", "--perturb", "impulse:z_h:500:0.01",
               "--revs", "1", "--steps-per-rev", "32", "--out", str(out), "--mcap"]
    first = subprocess.run(command, capture_output=True, text=True, timeout=300)
    assert first.returncode == 0, first.stderr
    assert (out / "simulation.npz").is_file() and (out / "simulation.mcap").is_file()
    archive = np.load(out / "simulation.npz")
    recorded = read_mcap(out / "simulation.mcap")
    assert np.array_equal(recorded.signal("wing_tip/z_h").values, archive["signal_wing_tip__z_h"])
    second = subprocess.run(command, capture_output=True, text=True, timeout=300)
    assert second.returncode == 2 and "--force" in second.stderr


@pytest.mark.parametrize("arguments, word", [
    (["--inflow", "0.9", "--perturb", "wobble"], "--perturb"),
    (["--inflow", "0.9", "--perturb", "impulse:q_h:1:0.1"], "q_h"),
    (["--inflow", "-1", "--perturb", "mode:c"], "inflow"),
    (["--inflow", "0.9", "--steps-per-rev", "3"], "steps per revolution"),
    (["--inflow", "0.9", "--change", "2:wing.no_such_key=1"], "wing.no_such_key"),
    (["--inflow", "0.9", "--change", "soon:wing.chord=1"], "--change"),
])
def test_cli_simulate_rejects_bad_arguments_with_exit_code_2(tmp_path, arguments, word):
    out = tmp_path / "bad"
    run = subprocess.run([sys.executable, "-m", "viz.cli", "simulate", *arguments, "--revs", "1", "--out", str(out)],
                         capture_output=True, text=True, timeout=300)
    assert run.returncode == 2
    assert word in run.stderr and run.stderr.count("\n") == 1
    assert not out.exists()


def test_elastic_model_run_records_tip_deflections_and_torsion(tmp_path):
    """The elastic-blade model records its elastic tip flap/lag deflections [m] and elastic torsion [rad] per blade,
    equal to the modal coordinates times the mode shapes at the tip (read back from the MCAP file)."""
    model = build_model(load_config().parameters, "elastic")
    result = simulate(model, 1.0, TipImpulse("x_h", 500.0, 0.01), SimulationSettings(1.0, 32))
    data = recording_data(result, deflection_scale=20.0, blade_deflection_scale=1.0, metadata=(("model", "elastic"),),
                          start_time_unix_nanoseconds=START)
    recorded = read_mcap(write_mcap(data, tmp_path / "elastic.mcap"))
    units = {s.path: s.unit for s in recorded.signals}
    assert units["blade_1/tip_flap"] == "m" and units["blade_2/tip_torsion"] == "rad"
    expected = dict((path, values) for path, _, values in result.trim.model.blade_tip_signals(result.time,
                                                                                         result.displacement))
    assert np.array_equal(recorded.signal("blade_2/tip_lag").values, expected["blade_2/tip_lag"])
    assert np.max(np.abs(expected["blade_1/tip_flap"])) > 0.0
