"""Benchmark of the time integrators: steps per second of wall time and residual work per step.

Systems: a 30-DOF spring-mass chain fixed at one end (linear), and the same chain with cubic springs
(nonlinear, hardening), both with light stiffness-proportional damping and a batched (vectorised numpy) residual.
Solvers: generalized-alpha (rho_inf = 0.8) and classical RK4, same fixed step, chosen as omega_max * h = 0.5
(inside RK4's stability limit 2.83). Each figure is the median of several runs; the spread (min-max) is printed.

Run:  python bench/bench_time_integration.py [--runs 7] [--steps 2000]
"""

from __future__ import annotations

import argparse
import os
import statistics
import time
from dataclasses import dataclass

import numpy as np

from sim.solvers.explicit_runge_kutta import ClassicalRungeKutta4
from sim.solvers.generalized_alpha import GeneralizedAlpha
from sim.solvers.time_integration import NewtonOptions, march


@dataclass(frozen=True)
class SpringChain:
    """n masses in a line, the first tied to the ground; springs k (1 + ε Δ²) between neighbours, damping c = η k.

    R_i = m q̈_i + η k (2 q̇_i − q̇_{i−1} − q̇_{i+1}) + f(q_i − q_{i−1}) − f(q_{i+1} − q_i), f(Δ) = k Δ (1 + ε Δ²),
    with q_0 = 0 and no spring beyond the last mass. Batched over leading dimensions.
    """

    dimension: int = 30
    mass: float = 1.0
    stiffness: float = 1.0e4
    cubic: float = 0.0
    damping_per_stiffness: float = 1.0e-4

    def residual(self, time, displacement, velocity, acceleration):
        zeros = np.zeros(displacement.shape[:-1] + (1,))
        stretch = np.diff(displacement, axis=-1, prepend=zeros)
        stretch_rate = np.diff(velocity, axis=-1, prepend=zeros)
        spring = self.stiffness * (stretch + self.cubic * stretch**3)
        dashpot = self.damping_per_stiffness * self.stiffness * stretch_rate
        tension = spring + dashpot
        beyond = np.concatenate([tension[..., 1:], zeros], axis=-1)
        return self.mass * acceleration + tension - beyond

    @property
    def highest_frequency(self) -> float:
        """ω_max of the linear chain (fixed–free): 2 √(k/m) sin((2n − 1)π / (2(2n + 1)))."""
        n = self.dimension
        return 2.0 * np.sqrt(self.stiffness / self.mass) * np.sin((2 * n - 1) * np.pi / (2 * (2 * n + 1)))


def _measure(system, solver, step, step_count, runs):
    n = system.dimension
    shape = np.sin(np.pi * (np.arange(1, n + 1)) / (2 * n))
    rates = []
    history = None
    for _ in range(runs):
        start = time.perf_counter()
        history = march(
            system, initial_time=0.0, initial_displacement=0.05 * shape, initial_velocity=np.zeros(n),
            step=step, step_count=step_count, solver=solver,
        )
        rates.append(step_count / (time.perf_counter() - start))
    return rates, history


def _residual_call_cost(system, batch, repeats=2000):
    n = system.dimension
    states = np.full((batch, n), 0.01) if batch > 1 else np.full(n, 0.01)
    start = time.perf_counter()
    for _ in range(repeats):
        system.residual(0.0, states, states, states)
    return (time.perf_counter() - start) / repeats


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--runs", type=int, default=7)
    parser.add_argument("--steps", type=int, default=2000)
    arguments = parser.parse_args()

    systems = {
        "linear chain, 30 DOF": SpringChain(cubic=0.0),
        "cubic-spring chain, 30 DOF (eps*stretch^2 ~ 0.3)": SpringChain(cubic=4.0e4),
    }
    solvers = {
        "generalized-alpha rho=0.8": GeneralizedAlpha(spectral_radius_at_infinity=0.8),
        "generalized-alpha rho=0.8, refresh at 0.03": GeneralizedAlpha(
            spectral_radius_at_infinity=0.8, newton=NewtonOptions(refresh_contraction=0.03)
        ),
        "RK4": ClassicalRungeKutta4(),
        "RK4, constant mass": ClassicalRungeKutta4(mass_matrix_is_constant=True),
    }
    print(
        f"runs per figure: {arguments.runs} (median [min-max]), steps per run: {arguments.steps}, "
        f"load average at start: {os.getloadavg()[0]:.1f} on {os.cpu_count()} CPUs"
    )
    for name, system in systems.items():
        step = 0.5 / system.highest_frequency
        print(f"\n{name}: omega_max = {system.highest_frequency:.1f} rad/s, step = {step:.3e} s (omega_max h = 0.5)")
        print(
            "  residual call cost: single state "
            f"{_residual_call_cost(system, 1) * 1e6:.1f} us, batch 31 {_residual_call_cost(system, 31) * 1e6:.1f} us, "
            f"batch 151 {_residual_call_cost(system, 151) * 1e6:.1f} us"
        )
        print(
            f"  {'solver':42s} {'steps/s':>9s} {'[min-max]':>17s} {'calls/step':>10s} {'evals/step':>10s} "
            f"{'Newton/step':>11s} {'Jacobians':>9s}"
        )
        for solver_name, solver in solvers.items():
            rates, history = _measure(system, solver, step, arguments.steps, arguments.runs)
            counters = history.counters
            print(
                f"  {solver_name:42s} {statistics.median(rates):9.0f} [{min(rates):7.0f}-{max(rates):7.0f}] "
                f"{counters.residual_calls_per_step:10.2f} {counters.residual_evaluations_per_step:10.2f} "
                f"{counters.newton_iterations_per_step:11.2f} {counters.jacobian_evaluations:9d}"
            )


if __name__ == "__main__":
    main()
