"""Benchmark: nonlinear time simulation speed, against marching the linearised periodic system, and recording cost.

    python bench/bench_simulation.py [--model rigid|elastic] [--repeats 3] [--revolutions 10]

For either blade model at the default resolution (64 steps per revolution, generalised-alpha) and at 32: medians
of revolutions per second of wall time (after the trim), the same march of the linearised periodic system
(sim.solvers.linearization.LinearizedSystem, same solver and step) in the same process, and the time to write the run as .rrd
and .mcap relative to the simulation time.
"""

from __future__ import annotations

import argparse
import statistics
import tempfile
import time
from pathlib import Path

from sim.config import load_config
from sim.solvers.generalized_alpha import GeneralizedAlpha
from sim.solvers.linearization import LinearizedSystem
from sim.system.models import build_model
from sim.workflows.simulation import SimulationSettings, TipImpulse, simulate
from sim.solvers.time_integration import march
from viz.mcap_recording import write_mcap
from viz.rerun_recording import write_rrd
from viz.simulation_recording import recording_data


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--revolutions", type=float, default=10.0)
    parser.add_argument("--model", choices=("rigid", "elastic"), default="rigid")
    args = parser.parse_args()
    loaded = load_config()
    model = build_model(loaded.parameters, args.model)
    for steps in (64, 32):
        settings = SimulationSettings(args.revolutions, steps)
        nonlinear, linear, rrd, mcap = [], [], [], []
        for _ in range(args.repeats):
            start = time.perf_counter()
            run = simulate(model, 1.0, TipImpulse("x_h", 800.0, 0.01), settings, config_toml=loaded.merged_toml)
            nonlinear.append(time.perf_counter() - start)
            system = LinearizedSystem(run.trim.model, run.trim.displacement)
            start = time.perf_counter()
            march(system, initial_time=0.0, initial_displacement=run.displacement[0],
                  initial_velocity=run.velocity[0], step=run.time[1] - run.time[0], step_count=len(run.time) - 1,
                  solver=GeneralizedAlpha(spectral_radius_at_infinity=0.9))
            linear.append(time.perf_counter() - start)
            data = recording_data(run, deflection_scale=20.0, blade_deflection_scale=1.0,
                                  metadata=(("model", args.model),), start_time_unix_nanoseconds=time.time_ns())
            with tempfile.TemporaryDirectory() as directory:
                start = time.perf_counter()
                write_rrd(data, Path(directory) / "run.rrd")
                rrd.append(time.perf_counter() - start)
                start = time.perf_counter()
                write_mcap(data, Path(directory) / "run.mcap")
                mcap.append(time.perf_counter() - start)
        sim_time = statistics.median(nonlinear)
        lin_time = statistics.median(linear)
        print(f"{args.model}, {steps} steps/rev, {args.revolutions:g} revolutions (median of {args.repeats}):")
        print(f"  nonlinear residual: {args.revolutions / sim_time:6.1f} rev/s ({sim_time:.2f} s incl. trim), "
              f"{run.counters.residual_calls / run.counters.steps:.2f} residual calls and "
              f"{run.counters.jacobian_evaluations / run.counters.steps:.2f} Jacobians per step")
        print(f"  linearised periodic system: {args.revolutions / lin_time:6.1f} rev/s; nonlinear / linear time = "
              f"{sim_time / lin_time:.1f}")
        print(f"  recording: rrd {statistics.median(rrd):.3f} s ({100 * statistics.median(rrd) / sim_time:.1f} % of the "
              f"simulation), mcap {statistics.median(mcap):.3f} s ({100 * statistics.median(mcap) / sim_time:.1f} %)")


if __name__ == "__main__":
    main()
