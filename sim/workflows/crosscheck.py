"""Cross-check of the Floquet damping against identification of the nonlinear time response (design.md).

At each inflow ratio: the Floquet analysis of the linearised periodic system names the modes (``sim.solvers.stability``);
a nonlinear time simulation of the same residual starts from the windmill trim (wing in static equilibrium) with a
small initial displacement along each wing mode (b, c, t) and the differential lag mode (zeta1) at once (each scaled
by its largest coordinate, so that the response stays linear: ``_initial_perturbation``). The perturbation is the
difference from a second run of the same start without it: the start is not a periodic orbit of the nonlinear system
(the statically deflected wing tilts the shaft, which forces the rotor once per revolution), and its own drift to the
orbit, larger than the perturbation on the elastic model and resonant near a 1/rev divergence, would otherwise hide a
real multiplier close to 1 behind the orbit's constant offset. The perturbation response is then identified without
using the Floquet result:

- ``era_once_per_rev`` (the reference method of the cross-check): ERA on the full state sampled once per revolution,
  the monodromy map, whose identified discrete eigenvalues are the Floquet multipliers themselves; each Floquet
  multiplier is matched to the nearest one (order 24, two block rows: the Hankel matrix must keep enough columns
  of a 25-sample record);
- ``era``: ERA on the response at 16 samples per revolution (channels: every coordinate but the free rotor azimuth,
  the translations divided by R; order 60). A two-bladed rotor's Floquet mode appears at s + i k Omega, so each
  Floquet mode is matched to the identified pole of its harmonic family carrying most of the response (frequency
  compared modulo Omega, real part directly: ``ident.periodic_identification.match_to_floquet``). It resolves the
  wing modes; the differential lag mode, spread over many harmonics in these channels, is often matched to a wrong
  family member, which its rows show.

Each identified exponent is put on the Floquet mode's frequency branch before its damping ratio is formed, so both
sides compare like with like: zeta = -Re(s) / |Re(s) + i omega_branch|.
A mode that cannot be identified gets a row with the reason instead of numbers.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ident.era import EraParameters, era
from ident.errors import IdentificationError
from ident.periodic_identification import identify_from_once_per_revolution, match_to_floquet, on_branch
from sim.solvers.linearization import model_scales
from sim.workflows.simulation import (
    InitialState,
    Integrator,
    SimulationSettings,
    simulate,
)
from sim.solvers.stability import StabilityMode, analyze_stability

CROSSCHECK_LABELS = ("b", "c", "t", "zeta1")
DAMPING_TOLERANCE_ABSOLUTE = 0.003
DAMPING_TOLERANCE_RELATIVE = 0.05
FREQUENCY_TOLERANCE_RELATIVE = 0.01
COMPARED_DAMPING_LIMIT = 0.1


@dataclass(frozen=True)
class CrosscheckRow:
    """One mode at one inflow ratio by one identification method (None where it could not be identified)."""

    model: str
    inflow_ratio: float
    label: str
    method: str
    floquet_damping_ratio: float
    identified_damping_ratio: float | None
    floquet_frequency_per_rev: float
    identified_frequency_per_rev: float | None
    floquet_real_part_per_rev: float
    identified_real_part_per_rev: float | None
    note: str

    @property
    def compared(self) -> bool:
        """Whether the agreement criterion applies (|zeta| < 0.1 and the mode was identified)."""
        return self.identified_damping_ratio is not None and abs(self.floquet_damping_ratio) < COMPARED_DAMPING_LIMIT

    @property
    def damping_difference(self) -> float | None:
        if self.identified_damping_ratio is None:
            return None
        return self.identified_damping_ratio - self.floquet_damping_ratio

    @property
    def agrees(self) -> bool:
        """Damping within 0.003 absolute or 5 % relative (the larger) and frequency within 1 %."""
        if self.identified_damping_ratio is None:
            return False
        damping_ok = abs(self.damping_difference) <= max(
            DAMPING_TOLERANCE_ABSOLUTE, DAMPING_TOLERANCE_RELATIVE * abs(self.floquet_damping_ratio)
        )
        frequency_ok = abs(self.identified_frequency_per_rev - self.floquet_frequency_per_rev) <= (
            FREQUENCY_TOLERANCE_RELATIVE * max(abs(self.floquet_frequency_per_rev), 1e-12)
        )
        return damping_ok and frequency_ok


@dataclass(frozen=True)
class CrosscheckResult:
    """The rows of every inflow ratio done; ``complete`` False when interrupted (the rows of the ratios done)."""

    rows: tuple[CrosscheckRow, ...]
    revolutions: float
    steps_per_revolution: int
    complete: bool = True


def crosscheck(
    model,
    inflow_ratios,
    *,
    labels=CROSSCHECK_LABELS,
    revolutions: float = 32.0,
    steps_per_revolution: int = 64,
    amplitude: float = 1e-3,
    progress=None,
) -> CrosscheckResult:
    """Floquet versus identification at each inflow ratio (see the module docstring)."""
    rows: list[CrosscheckRow] = []
    model_name = model.name
    omega = model.parameters.rotor.rotational_speed
    previous = None
    complete = True
    try:
        for k, ratio in enumerate(inflow_ratios):
            # analysed in sequence so that labels stay continuous (through the torsion split in particular)
            analysis = analyze_stability(model, float(ratio), previous=previous)
            previous = analysis
            modes = [analysis.mode(label) for label in labels]
            initial = _initial_perturbation(analysis, modes, amplitude, revolutions)
            settings = SimulationSettings(revolutions, steps_per_revolution, translation_limit=10.0, rotation_limit=3.0,
                                          integrator=Integrator.RUNGE_KUTTA_4)
            run = simulate(model, float(ratio), initial, settings)
            if not run.complete:
                raise KeyboardInterrupt
            # the same start without the modal perturbation: the reference trajectory the perturbation is measured from
            zeros = np.zeros(model.dimension)
            unperturbed = simulate(model, float(ratio), InitialState(zeros, zeros), settings)
            if not unperturbed.complete:
                raise KeyboardInterrupt
            count = min(len(run.time), len(unperturbed.time))
            layout = model.layout
            keep = [i for i, name in enumerate(layout.names) if name != "rotor_azimuth"]
            scale = model_scales(model)
            perturbation = (run.displacement[:count] - unperturbed.displacement[:count]) / scale
            velocity = (run.velocity[:count] - unperturbed.velocity[:count]) / scale / omega
            rows.extend(_full_rate_rows(model_name, ratio, modes, perturbation[:, keep], run.time[:count], omega))
            once = np.concatenate([perturbation, velocity], axis=1)[::steps_per_revolution]
            rows.extend(_once_per_rev_rows(model_name, ratio, modes, once, omega))
            if progress is not None:
                progress(k + 1, len(inflow_ratios), float(ratio))
    except KeyboardInterrupt:  # keep the rows of the inflow ratios done
        complete = False
    return CrosscheckResult(tuple(rows), revolutions, steps_per_revolution, complete)


def _initial_perturbation(analysis, modes: list[StabilityMode], amplitude: float, revolutions: float) -> InitialState:
    """Sum over the modes of Re(a_k p_k(0)), each scaled so that the largest displacement of ANY coordinate over the
    mode's first revolution, max_t,j |a_k p_k,j(t)| / scale_j (translations in units of R, angles in rad, elastic
    blade modal coordinates in kg^1/2 m), is ``amplitude`` times w_k = 1 / sqrt(sum_j |Lambda_k|^(2j)) over the record
    (normalised to max 1): every mode then carries a comparable share of the once-per-revolution record, so
    fast-decaying modes are not lost.

    All coordinates, not only the mode's own label group: a mode may move coordinates outside its group far more than
    its own (elastic model near its 1/rev torsion divergence: the t mode moves the first blade mode ~170 times its
    wing torsion, i.e. 2.3 times the blade's static trim deflection at amplitude 1e-3), and such a start makes the
    response nonlinear (there: 2.9 % away from the linearised system within 0.2 rev, proportional to the amplitude),
    which biased the identified multiplier of the neighbouring zeta1 mode by 1.3 %."""
    model = analysis.trim.model
    n = model.dimension
    scale = model_scales(model)
    state = np.zeros(2 * n)
    samples = np.arange(int(revolutions) + 1)
    weights = np.array([1.0 / np.sqrt(np.sum(np.abs(m.multiplier) ** (2 * samples))) for m in modes])
    weights = weights / weights.max()
    periodic = analysis.floquet.periodic_eigenvectors  # (azimuth samples, 2n, 2n), column k: mode k
    for mode, weight in zip(modes, weights):
        peak = np.max(np.abs(periodic[:, :n, mode.floquet_index] / scale))
        state = state + np.real(periodic[0, :, mode.floquet_index] / peak) * (amplitude * weight)
    return InitialState(state[:n], state[n:])


def comparison_row(model_name: str, ratio: float, mode: StabilityMode, method: str, identified: complex | None,
                   omega: float, note: str) -> CrosscheckRow:
    """The row comparing Floquet ``mode`` with the ``identified`` exponent (1/s, any member of its harmonic family;
    None: not identified, ``note`` says why): the identified exponent is moved onto the Floquet mode's frequency
    branch before its damping ratio is formed, so both sides compare like with like."""
    if identified is None:
        return CrosscheckRow(model_name, float(ratio), mode.label, method, mode.damping_ratio, None,
                             mode.frequency_per_rev, None, mode.real_part_per_rev, None, note)
    exponent = on_branch(identified, mode.exponent.imag, omega)
    magnitude = abs(exponent)
    damping = -exponent.real / magnitude if magnitude > 0 else 0.0
    return CrosscheckRow(model_name, float(ratio), mode.label, method, mode.damping_ratio, float(damping),
                         mode.frequency_per_rev, float(exponent.imag / omega), mode.real_part_per_rev,
                         float(exponent.real / omega), note)


FULL_RATE_SAMPLES_PER_REVOLUTION = 16


def _full_rate_rows(model_name, ratio, modes, signals, times, omega):
    steps_per_revolution = int(round(2.0 * math.pi / omega / float(times[1] - times[0])))
    every = max(1, steps_per_revolution // FULL_RATE_SAMPLES_PER_REVOLUTION)
    dt = float(times[every] - times[0])
    try:
        result = era(signals[::every], dt, EraParameters(order=60, n_block_rows=30))
    except IdentificationError as error:
        return [comparison_row(model_name, ratio, m, "era", None, omega, f"ERA failed: {error}") for m in modes]
    rows = []
    for mode in modes:
        comparison = match_to_floquet(result, [mode.exponent], omega)
        if not comparison.matches:
            rows.append(comparison_row(model_name, ratio, mode, "era", None, omega,
                             "no identified pole within 1 % of Omega of the mode's harmonic family"))
            continue
        match = comparison.matches[0]
        rows.append(comparison_row(model_name, ratio, mode, "era", match.identified_mode.continuous_eigenvalue, omega,
                         f"harmonic {match.harmonic_index}, {match.n_family_members} family member(s), "
                         f"order {result.model_order}"))
    return rows


def _once_per_rev_rows(model_name, ratio, modes, samples, omega):
    try:
        order = min(24, 2 * ((len(samples) - 3) // 2))
        identified = identify_from_once_per_revolution(samples, omega, EraParameters(order=order, n_block_rows=2))
    except IdentificationError as error:
        return [comparison_row(model_name, ratio, m, "era_once_per_rev", None, omega, f"ERA failed: {error}") for m in modes]
    multipliers = np.asarray(identified.floquet_multipliers)
    period = 2.0 * math.pi / omega
    rows = []
    for mode in modes:
        distance = np.abs(multipliers - mode.multiplier)
        nearest = int(np.argmin(distance))
        if distance[nearest] > 0.05 * max(abs(mode.multiplier), 1e-12):
            rows.append(comparison_row(model_name, ratio, mode, "era_once_per_rev", None, omega,
                             f"no identified multiplier within 5 % of {mode.multiplier:.4f}"))
            continue
        exponent = complex(np.log(multipliers[nearest]) / period)
        rows.append(comparison_row(model_name, ratio, mode, "era_once_per_rev", exponent, omega,
                         f"multiplier {multipliers[nearest]:.5f} vs Floquet {mode.multiplier:.5f}"))
    return rows
