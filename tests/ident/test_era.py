"""ERA (Juang & Pappa 1985) on free responses with known modes, EMAC/MPC, stabilisation, and python-control's ERA.

Test signal: four modes in four channels, sampled at 50 Hz for 20 s (1000 samples): 1.0 Hz with damping ratio
-0.02 (growing), a close pair 2.0 Hz / 2.04 Hz (2 % apart) with 0.01 / 0.015, and 3.5 Hz with 0.03; complex shapes
from a fixed seed; white noise per channel at a stated signal-to-noise ratio (mean square of the channel over the
record / noise variance). Tolerances are stated per test with the errors achieved (seeds 0-4).
"""

from __future__ import annotations

import math

import control
import numpy as np
import pytest

from ident.era import EraParameters, StabilisationTolerances, era, stabilisation_diagram
from ident.hankel import OrderSelection

SAMPLING_INTERVAL = 0.02
N_SAMPLES = 1000
#: (frequency Hz, damping ratio, amplitude) of the synthetic modes
TRUE_MODES = ((1.0, -0.02, 0.3), (2.0, 0.01, 1.0), (2.04, 0.015, 1.0), (3.5, 0.03, 1.0))
SEEDS = range(5)


def continuous_eigenvalue(frequency_hz: float, damping_ratio: float) -> complex:
    damped = 2.0 * math.pi * frequency_hz
    undamped = damped / math.sqrt(1.0 - damping_ratio**2)
    return complex(-damping_ratio * undamped, damped)


def true_shapes() -> np.ndarray:
    rng = np.random.default_rng(1)
    return rng.standard_normal((4, 4)) + 0.05j * rng.standard_normal((4, 4))


def modal_sum(times: np.ndarray) -> np.ndarray:
    shapes = true_shapes()
    total = np.zeros((times.size, shapes.shape[1]))
    for (frequency, damping, amplitude), shape, phase in zip(TRUE_MODES, shapes, (0.1, 0.5, 1.0, 2.0)):
        weights = amplitude * np.exp(1j * phase) * shape
        total += (np.exp(continuous_eigenvalue(frequency, damping) * times)[:, None] * weights[None, :]).real
    return total


def synthetic_record(snr_db: float | None, seed: int = 0) -> np.ndarray:
    clean = modal_sum(np.arange(N_SAMPLES) * SAMPLING_INTERVAL)
    if snr_db is None:
        return clean
    rng = np.random.default_rng(seed)
    noise_std = np.sqrt(np.mean(clean**2, axis=0) / 10.0 ** (snr_db / 10.0))
    return clean + rng.standard_normal(clean.shape) * noise_std


def errors_against_truth(result) -> np.ndarray:
    """(relative frequency error, damping-ratio error) of the mode nearest each true mode, shape (4, 2)."""
    rows = []
    for frequency, damping, _ in TRUE_MODES:
        mode = result.nearest_mode(2.0 * math.pi * frequency)
        rows.append((mode.frequency_hz / frequency - 1.0, mode.damping_ratio - damping))
    return np.array(rows)


def test_noise_free_record_gives_the_exact_modes():
    """Noise-free: frequencies and damping to round-off (achieved 6e-15), shapes MAC 1, EMAC 1, exact reconstruction."""
    result = era(synthetic_record(None), SAMPLING_INTERVAL, EraParameters(order=8))
    assert result.model_order == 8 and len(result.modes) == 4
    errors = errors_against_truth(result)
    assert np.max(np.abs(errors)) < 1e-9
    for mode, shape in zip(result.modes, true_shapes()):
        mac = abs(np.vdot(mode.shape, shape)) ** 2 / (np.vdot(shape, shape).real * np.vdot(mode.shape, mode.shape).real)
        assert mac == pytest.approx(1.0, abs=1e-10)
        assert mode.quality.extended_modal_amplitude_coherence == pytest.approx(1.0, abs=1e-6)
    assert result.normalised_reconstruction_error < 1e-10
    growing = result.nearest_mode(2.0 * math.pi * 1.0)
    assert growing.damping_ratio == pytest.approx(-0.02, abs=1e-10) and growing.real_part > 0.0
    assert growing.frequency_per_rev(2.0 * math.pi * 0.5) == pytest.approx(2.0, rel=1e-10)


def test_reconstruction_between_samples_matches_the_analytic_response():
    """The model is continuous in time: at off-grid times it equals the exact modal sum (achieved 1e-13 relative)."""
    result = era(synthetic_record(None), SAMPLING_INTERVAL, EraParameters(order=8))
    times = (np.arange(0, 900, 7) + 0.37) * SAMPLING_INTERVAL
    exact = modal_sum(times)
    assert np.max(np.abs(result.reconstruct(times) - exact)) < 1e-9 * np.max(np.abs(exact))


@pytest.mark.parametrize(
    "snr_db, frequency_tolerance, damping_tolerance",
    [
        # achieved (max over seeds 0-4): relative frequency [3.6e-5, 6.4e-5, 2.6e-4, 3.0e-4],
        # damping [2.3e-5, 5.5e-5, 2.9e-4, 2.0e-4]
        (40.0, (2e-4, 2e-4, 1e-3, 1e-3), (2e-4, 3e-4, 1.5e-3, 1e-3)),
        # achieved: relative frequency [3.7e-4, 3.9e-4, 7.4e-3, 2.3e-3], damping [2.1e-4, 1.9e-3, 8.3e-3, 2.8e-3]
        (20.0, (1e-3, 2e-3, 2e-2, 5e-3), (1e-3, 5e-3, 2e-2, 6e-3)),
    ],
)
def test_noisy_records_recover_frequency_and_damping(snr_db, frequency_tolerance, damping_tolerance):
    """Per-mode tolerances (growing 1 Hz, close pair 2.0/2.04 Hz, 3.5 Hz) at the exact model order 8."""
    worst = np.zeros((4, 2))
    for seed in SEEDS:
        result = era(synthetic_record(snr_db, seed), SAMPLING_INTERVAL, EraParameters(order=8))
        worst = np.maximum(worst, np.abs(errors_against_truth(result)))
    assert np.all(worst[:, 0] < np.array(frequency_tolerance))
    assert np.all(worst[:, 1] < np.array(damping_tolerance))


@pytest.mark.parametrize("snr_db", [None, 40.0])
def test_largest_gap_selects_the_true_order(snr_db):
    """Four modes with every singular value above the noise: the largest singular-value gap is after 8."""
    result = era(synthetic_record(snr_db), SAMPLING_INTERVAL, EraParameters(order_selection=OrderSelection.LARGEST_GAP))
    assert result.model_order == 8


def test_energy_criterion_selects_the_true_order_on_noise_free_data():
    """Noise-free, the Hankel rank is 8: the energy fraction 1 - 1e-12 is reached exactly at order 8."""
    parameters = EraParameters(order_selection=OrderSelection.ENERGY, energy_fraction=1.0 - 1e-12)
    assert era(synthetic_record(None), SAMPLING_INTERVAL, parameters).model_order == 8


def test_consistent_mode_indicator_separates_true_modes_from_noise_poles():
    """Over-specified order 20 at 40 dB: the four modes with the largest CMI = EMAC * MPC are the true ones (within
    0.1 % in frequency, achieved 0.028 %; their CMI 0.89-0.99) and every other pole has CMI below 0.5 (achieved at
    most 0.25) and a fit contribution below 1e-3 (achieved 5e-5). Seeds 0-2."""
    for seed in range(3):
        result = era(synthetic_record(40.0, seed), SAMPLING_INTERVAL, EraParameters(order=20))
        ranked = sorted(result.modes, key=lambda mode: -mode.quality.consistency)
        found = sorted(mode.frequency_hz for mode in ranked[:4])
        assert np.allclose(found, [mode[0] for mode in TRUE_MODES], rtol=1e-3)
        assert all(mode.quality.consistency < 0.5 for mode in ranked[4:])
        assert all(mode.quality.fit_contribution < 1e-3 for mode in ranked[4:])


def test_modal_phase_collinearity_of_a_two_channel_shape_is_cos_squared_of_the_phase():
    """Shape [1, exp(i beta)]: MPC = cos^2(beta) in closed form; a single channel has MPC 1."""
    beta = 0.6
    times = np.arange(600) * SAMPLING_INTERVAL
    pole = continuous_eigenvalue(1.7, 0.02)
    response = np.exp(pole * times)[:, None] * np.array([1.0, np.exp(1j * beta)])[None, :]
    result = era(response.real, SAMPLING_INTERVAL, EraParameters(order=2))
    (mode,) = result.modes
    assert mode.quality.modal_phase_collinearity == pytest.approx(math.cos(beta) ** 2, abs=1e-9)
    single = era(response.real[:, 0], SAMPLING_INTERVAL, EraParameters(order=2))
    assert single.modes[0].quality.modal_phase_collinearity == pytest.approx(1.0, abs=1e-12)


def test_real_pole_is_kept_as_its_own_mode():
    """A decaying exponential exp(-2t) next to an oscillation: one real mode with s = -2 /s, damping ratio 1."""
    times = np.arange(800) * SAMPLING_INTERVAL
    oscillation = np.exp(continuous_eigenvalue(2.5, 0.03) * times).real
    result = era(0.5 * np.exp(-2.0 * times) + oscillation, SAMPLING_INTERVAL, EraParameters(order=3))
    real_modes = [mode for mode in result.modes if mode.is_real_pole]
    assert len(real_modes) == 1 and len(result.modes) == 2
    assert real_modes[0].continuous_eigenvalue == pytest.approx(-2.0, abs=1e-9)
    assert real_modes[0].damping_ratio == pytest.approx(1.0, abs=1e-12)
    assert real_modes[0].amplitude == pytest.approx(0.5, rel=1e-8)


def test_stabilisation_diagram_flags_true_modes_stable_at_every_order_above_the_true_one():
    """40 dB, orders 8-30: from order 10 on, each true mode has a pole flagged stable (1 % frequency, 5 % / 0.005
    damping, MAC 0.98) within 0.1 % and 0.002 of the truth (achieved 0.028 %, 1.9e-4); nothing is flagged at order 8."""
    diagram = stabilisation_diagram(synthetic_record(40.0), SAMPLING_INTERVAL, orders=range(8, 31, 2))
    assert [entry.order for entry in diagram.orders] == list(range(8, 31, 2))
    assert not any(pole.frequency_stable or pole.damping_stable for pole in diagram.orders[0].poles)
    for entry in diagram.orders[1:]:
        for frequency, damping, _ in TRUE_MODES:
            stable = [
                pole.mode
                for pole in entry.poles
                if pole.is_stable
                and abs(pole.mode.frequency_hz / frequency - 1.0) < 1e-3
                and abs(pole.mode.damping_ratio - damping) < 2e-3
            ]
            assert stable, f"order {entry.order}: no stable pole at {frequency} Hz"
    assert diagram.tolerances == StabilisationTolerances()


def test_stabilisation_diagram_equals_era_at_each_order():
    """The diagram reuses one SVD: its poles at an order are exactly those of era() at that order (same Hankel)."""
    record = synthetic_record(20.0, 3)
    diagram = stabilisation_diagram(record, SAMPLING_INTERVAL, orders=(6, 12), parameters=EraParameters(max_order=12))
    for entry in diagram.orders:
        direct = era(record, SAMPLING_INTERVAL, EraParameters(order=entry.order, max_order=12))
        from_diagram = np.sort_complex(np.array([pole.mode.continuous_eigenvalue for pole in entry.poles]))
        direct_poles = np.sort_complex(np.array([mode.continuous_eigenvalue for mode in direct.modes]))
        assert np.allclose(from_diagram, direct_poles, rtol=1e-12, atol=1e-12)


def test_eigenvalues_agree_with_python_control_era_on_the_same_impulse_response():
    """control.era (python-control 0.10.2 ``eigensys_realization(YY, r, m, n, dt)``) realises from YY[:, :, 1:] (it
    keeps sample 0 as D) a Hankel of m block rows and n columns. Passing our ERA the same samples and sizes gives the
    same singular values and the same eigenvalues, which are those of the true system (achieved 1e-15)."""
    rng = np.random.default_rng(3)
    dt = 0.01
    poles = np.exp(np.array([continuous_eigenvalue(1.5, 0.03), continuous_eigenvalue(2.5, 0.03),
                             continuous_eigenvalue(4.0, -0.004)]) * dt)
    state_matrix = np.zeros((6, 6))
    for index, pole in enumerate(poles):
        state_matrix[2 * index : 2 * index + 2, 2 * index : 2 * index + 2] = [[pole.real, -pole.imag],
                                                                            [pole.imag, pole.real]]
    system = control.ss(state_matrix, rng.standard_normal((6, 1)), rng.standard_normal((3, 6)), np.zeros((3, 1)), dt)
    response = control.impulse_response(system, np.arange(400) * dt)
    outputs = np.asarray(response.outputs).reshape(3, 1, 400)
    reference, reference_singular_values = control.era(outputs, 6, 100, 250, dt=dt)
    ours = era(outputs[:, 0, 1:].T, dt, EraParameters(order=6, n_block_rows=100, n_block_columns=250))
    ours_poles = []
    for mode in ours.modes:
        ours_poles += [mode.discrete_eigenvalue, np.conj(mode.discrete_eigenvalue)]
    expected = np.sort_complex(np.linalg.eigvals(reference.A))
    assert np.allclose(np.sort_complex(np.array(ours_poles)), expected, rtol=0.0, atol=1e-12)
    assert np.allclose(expected, np.sort_complex(np.concatenate([poles, np.conj(poles)])), rtol=0.0, atol=1e-12)
    assert np.allclose(ours.singular_values, reference_singular_values, rtol=1e-12)


def test_python_controls_era_through_control_era_finds_known_modes_and_equals_ours():
    """ident.control_era hands a free decay to control.eigensys_realization as Markov parameters; on two modes of
    known damping (one growing: zeta = -0.004) both implementations recover them to 1e-9 and agree with each other."""
    from ident.control_era import ControlEraParameters, control_era

    dt = 0.01
    times = np.arange(900) * dt
    poles = [continuous_eigenvalue(1.5, 0.03), continuous_eigenvalue(4.0, -0.004)]
    signals = np.stack([np.real(np.exp(poles[0] * times) * (1.0 + 0.5j) + np.exp(poles[1] * times) * 0.3),
                        np.real(np.exp(poles[0] * times) * 0.7j + np.exp(poles[1] * times) * (0.2 - 0.4j))], axis=1)
    theirs = control_era(signals, dt, ControlEraParameters(order=4, n_block_rows=80))
    ours = era(signals, dt, EraParameters(order=4, n_block_rows=80))
    for result in (theirs, ours):
        found = sorted((m.continuous_eigenvalue for m in result.modes), key=lambda s: s.imag)
        assert np.allclose(found, sorted(poles, key=lambda s: s.imag), rtol=0.0, atol=1e-9)
    assert [m.damping_ratio for m in theirs.modes] == pytest.approx([0.03, -0.004], abs=1e-9)
    assert theirs.method.value == "python_control_eigensystem_realisation"
