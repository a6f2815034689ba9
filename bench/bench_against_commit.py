"""Benchmark: this tree against another commit, on the same machine in the same session, interleaved.

    python bench/bench_against_commit.py --reference fd7ed67 [--repeats 3] [--models rigid elastic]

For each tree (this one and a detached git worktree of ``--reference``, made under the system's temporary directory)
a fresh Python process measures, per blade model:
  - the baseline sweep (156 inflow ratios 0.05:1.6:0.01, critical inflow ratios refined, no point cache);
  - one Floquet point at lambda = 1.2 (trim + linearisation + monodromy + labels: ``sim.solvers.stability.analyze_point``),
    median of 21 (elastic 5) after two unmeasured ones;
  - the nonlinear simulation at 64 steps per revolution (generalised-alpha, a tip impulse), revolutions per second of
    wall time after the trim, in a short run (3 revolutions, 1 elastic) and in one of 20 (5 elastic);
after one warm-up of each (its time, including any compilation or loading of compiled code, is printed apart).
Processes of the two trees alternate ``--repeats`` times, so both see the same load on a shared machine; the
figures are the medians over the repeats, the ratios reference / this tree of the medians. The critical inflow
ratios of both trees are printed too (equal to 1e-4 when the change is to speed only). Single core: the script
sets OPENBLAS_NUM_THREADS=1 and XLA's single-thread flags in the child processes.
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]

CHILD = r'''
import json, statistics, sys, time
# the measured tree only (PYTHONPATH): without the editable install's finder, which would serve a module of this
# checkout where the tree lacks it
sys.meta_path[:] = [finder for finder in sys.meta_path
                    if not str(getattr(finder, "__module__", "")).startswith("__editable__")]
from sim.config import load_config
try:  # sim/ in folders by discipline
    from sim.system.models import build_model
    from sim.workflows.simulation import SimulationSettings, TipImpulse, simulate
    from sim.solvers.stability import analyze_point
    from sim.solvers.trim import trim_windmill
    from sim.workflows.sweep import floquet_sweep, parse_inflow_range
except ImportError:  # a tree from before the folders
    from sim.models import build_model
    from sim.simulation import SimulationSettings, TipImpulse, simulate
    from sim.stability import analyze_point
    from sim.trim import trim_windmill
    from sim.sweep import floquet_sweep, parse_inflow_range

name = sys.argv[1]
loaded = load_config()
model = build_model(loaded.parameters, name)
out = {}
start = time.perf_counter()
analyze_point(model, 1.2)
out["warm_up_point"] = time.perf_counter() - start
analyze_point(model, 1.2)  # the first calls after loading compiled code run slower
times = []
for _ in range(21 if name == "rigid" else 5):
    start = time.perf_counter()
    analyze_point(model, 1.2)
    times.append(time.perf_counter() - start)
out["point"] = statistics.median(times)
start = time.perf_counter()
sweep = floquet_sweep(model, parse_inflow_range("0.05:1.6:0.01"))
out["sweep"] = time.perf_counter() - start
out["critical"] = {entry.label: entry.inflow_ratio for entry in sweep.critical if entry.inflow_ratio is not None}
revolutions = 3.0 if name == "rigid" else 1.0
settings = SimulationSettings(revolutions, 64)
start = time.perf_counter()
simulate(model, 1.0, TipImpulse("x_h", 800.0, 0.01), settings, config_toml=loaded.merged_toml)
out["warm_up_simulation"] = time.perf_counter() - start
run_start = time.perf_counter()
run = simulate(model, 1.0, TipImpulse("x_h", 800.0, 0.01), settings, config_toml=loaded.merged_toml)
total = time.perf_counter() - run_start
trim_start = time.perf_counter()
trim_windmill(model, 1.0)
trim = time.perf_counter() - trim_start
out["revolutions_per_second"] = revolutions / max(total - trim, 1e-9)
# a run of the CLI's default length (20 revolutions; 5 for the elastic model): iteration matrices kept per azimuth
# step are evaluated in the first revolution and serve the later ones
long_revolutions = 20.0 if name == "rigid" else 5.0
run_start = time.perf_counter()
simulate(model, 1.0, TipImpulse("x_h", 800.0, 0.01), SimulationSettings(long_revolutions, 64),
         config_toml=loaded.merged_toml)
out["revolutions_per_second_long"] = long_revolutions / max(time.perf_counter() - run_start - trim, 1e-9)
print("RESULT " + json.dumps(out))
'''


def _worktree(reference: str) -> Path:
    path = Path(tempfile.gettempdir()) / f"whirlflutter-bench-{reference}"
    if not path.exists():
        subprocess.run(["git", "-C", str(ROOT), "worktree", "add", "-q", "--detach", str(path), reference], check=True)
    return path


def _measure(tree: Path, name: str) -> dict:
    environment = dict(os.environ, PYTHONPATH=str(tree), OPENBLAS_NUM_THREADS="1", OMP_NUM_THREADS="1",
                       XLA_FLAGS="--xla_cpu_multi_thread_eigen=false intra_op_parallelism_threads=1")
    completed = subprocess.run([sys.executable, "-c", CHILD, name], cwd=tree, env=environment, capture_output=True,
                               text=True)
    if completed.returncode != 0:
        raise SystemExit(f"measurement in {tree} failed:\n{completed.stderr[-3000:]}")
    line = next(x for x in completed.stdout.splitlines() if x.startswith("RESULT "))
    return json.loads(line[len("RESULT "):])


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--reference", required=True, help="commit to compare with (e.g. the commit before a change)")
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--models", nargs="+", choices=("rigid", "elastic"), default=["rigid", "elastic"])
    args = parser.parse_args()
    trees = {"reference": _worktree(args.reference), "this tree": ROOT}
    print(f"load average at start: {os.getloadavg()[0]:.2f}; reference {args.reference} in {trees['reference']}")
    for name in args.models:
        results = {label: [] for label in trees}
        for _ in range(args.repeats):
            for label, tree in trees.items():
                results[label].append(_measure(tree, name))
        print(f"\n{name} blade model (medians of {args.repeats} interleaved processes):")
        medians = {label: {key: statistics.median(r[key] for r in runs) for key in runs[0] if key != "critical"}
                   for label, runs in results.items()}
        rows = (("baseline sweep, 156 points [s]", "sweep"), ("one Floquet point at 1.2 [ms]", "point"),
                ("simulation at 64 steps/rev [rev/s]", "revolutions_per_second"),
                ("the same, 20 revs (elastic 5) [rev/s]", "revolutions_per_second_long"),
                ("first point incl. compile/load [s]", "warm_up_point"),
                ("first simulation incl. compile/load [s]", "warm_up_simulation"))
        for title, key in rows:
            scale = 1e3 if key == "point" else 1.0
            reference, current = medians["reference"][key] * scale, medians["this tree"][key] * scale
            ratio = current / reference if key.startswith("revolutions_per_second") else reference / current
            print(f"  {title:42s} reference {reference:9.3f}   this tree {current:9.3f}   speed-up {ratio:6.2f}x")
        for label, runs in results.items():
            print(f"  critical inflow ratios, {label}: " + ", ".join(f"{k} {v:.5f}" for k, v in
                                                                       sorted(runs[0]["critical"].items())))
        print(f"  load average now: {os.getloadavg()[0]:.2f}")


if __name__ == "__main__":
    main()
