"""``simulation.npz``: time, q, qdot, qddot, DOF names and the named signals of a simulation (numpy archive)."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from sim.workflows.simulation import SimulationResult
from viz.output_file import PendingOutputFile
from viz.simulation_recording import simulation_signals


def write_simulation_npz(result: SimulationResult, path: Path, *, force: bool = True) -> Path:
    """Arrays: time [s], revolution, displacement/velocity/acceleration (T, n), dof_names, trim_displacement,
    inflow_ratio, collective, forcing, signal_<path with / -> __> for every named signal, stop_reason, complete (False:
    interrupted before its end), config_toml."""
    pending = PendingOutputFile(path, force=force)
    arrays = {
        "time": result.time,
        "revolution": result.revolution,
        "displacement": result.displacement,
        "velocity": result.velocity,
        "acceleration": result.acceleration,
        "dof_names": np.array(result.trim.model.layout.names),
        "trim_displacement": result.trim.displacement,
        "inflow_ratio": result.inflow_ratio,
        "collective": result.collective,
        "forcing": result.forcing,
        "stop_reason": np.array(result.stop_reason.value),
        "complete": np.array(result.complete),
        "config_toml": np.array(result.config_toml),
    }
    for signal in simulation_signals(result):
        arrays["signal_" + signal.path.replace("/", "__")] = signal.values
    try:
        with open(pending.temporary, "wb") as handle:
            np.savez_compressed(handle, **arrays)
    except BaseException:
        pending.discard()
        raise
    return pending.commit()
