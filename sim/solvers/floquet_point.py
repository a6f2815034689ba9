"""One analysed inflow ratio in compact form: what the naming, the sweep curves, the parallel workers and the on-disk
cache need of a Floquet analysis, without the model or the full periodic eigenvectors.

Per Floquet unit (one per conjugate pair, each real multiplier on its own; ``FloquetResult.is_representative``):
the multiplier Lambda, the principal exponent ln(Lambda)/T, whether it is real or defective, the participation
fraction of every label group (``sim.solvers.mode_labels``), the frequency of its branch as seen by every label group (the
dominant harmonic of the periodic eigenvector in that group's coordinates, paper IV), and its tracking vector: the
monodromy eigenvector (q, qdot / Omega) mapped to the model's physical tracking coordinates (``tracking_map``), a
representation that means the same at every inflow ratio even where a model's own coordinates change with the trim
(the elastic blade modes about the deflected trim).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ident.floquet import FloquetResult
from sim.caveats import Caveat


@dataclass(frozen=True, eq=False)
class FloquetPoint:
    """Compact Floquet analysis of one inflow ratio (module docstring); arrays over the k units, read-only."""

    inflow_ratio: float
    collective: float  # trim collective at 0.75 R [rad]
    rotational_speed: float  # Omega [rad/s]
    multipliers: np.ndarray  # (k,) complex
    principal_exponents: np.ndarray  # (k,) complex, 1/s
    real_multiplier: np.ndarray  # (k,) bool
    defective: np.ndarray  # (k,) bool
    participation: np.ndarray  # (k, g)
    group_labels: tuple[str, ...]
    group_expected_frequency: np.ndarray  # (g,) rad/s: in-vacuo frequency of a wing group's mode, NaN for the rotor's
    group_frequency: np.ndarray  # (k, g) rad/s: |Im s| on the branch of the group's dominant harmonic
    tracking_vectors: np.ndarray  # (m, k) complex
    floquet_indices: np.ndarray  # (k,) index of each unit in the full ``FloquetResult``
    residual_evaluations: int
    caveats: tuple[Caveat, ...]

    def __post_init__(self) -> None:
        for value in vars(self).values():
            if isinstance(value, np.ndarray):
                value.setflags(write=False)

    @property
    def unit_count(self) -> int:
        return int(self.multipliers.size)

    def group_index(self, label: str) -> int:
        return self.group_labels.index(label)


def group_harmonics(shapes: np.ndarray, weight: np.ndarray) -> np.ndarray:
    """Dominant harmonic j of each periodic eigenvector p(t) (shapes (M, n, k)) seen through a label group's
    coordinates: (k,) int; zeros when the group has no coordinates.

    The Floquet branch is fixed by the dominant harmonic of the periodic eigenvector (paper IV); measuring it in the
    coordinates that name the mode (the wing mode's modal coordinate, or the rotor's multiblade coordinates) makes
    the branch follow the mode's own motion rather than whichever coordinates happen to be largest.
    """
    values, vectors = np.linalg.eigh(weight)
    keep = values > 1e-12 * max(values.max(), 1e-300)
    if not np.any(keep):
        return np.zeros(shapes.shape[2], dtype=int)
    coordinates = np.einsum("tnk,nr->trk", shapes, vectors[:, keep] * np.sqrt(values[keep]))
    energy = np.sum(np.abs(np.fft.fft(coordinates, axis=0)) ** 2, axis=1)  # (M, k)
    harmonics = np.fft.fftfreq(shapes.shape[0], 1.0 / shapes.shape[0]).astype(int)
    preference = 1e-12 * energy.max(axis=0, keepdims=True) * (harmonics >= 0)[:, None]
    return harmonics[np.argmax(energy + preference, axis=0)]


def floquet_point(inflow_ratio: float, collective: float, result: FloquetResult, groups, participation: np.ndarray,
                  tracking_map: np.ndarray, residual_evaluations: int, caveats: tuple[Caveat, ...]) -> FloquetPoint:
    """The compact point of a Floquet ``result`` whose displacement part has ``n = tracking_map.shape[1]`` rows;
    ``participation`` (k, g) of the representative units, ``tracking_map`` (m, n) the model's tracking coordinates."""
    omega = result.angular_frequency
    n = tracking_map.shape[1]
    units = np.flatnonzero(result.is_representative)
    shapes = result.periodic_eigenvectors[:, :n, :]
    frequency = np.zeros((units.size, len(groups)))
    unit_shapes = shapes[:, :, units]
    for column, group in enumerate(groups):
        shift = group_harmonics(unit_shapes, group.weight)
        frequency[:, column] = np.abs(result.exponents[units].imag + shift * omega)
    start = result.periodic_eigenvectors[0][:, units]  # monodromy eigenvectors (x = (q, qdot))
    tracking = np.concatenate([tracking_map @ start[:n], tracking_map @ start[n:] / omega], axis=0)
    return FloquetPoint(
        inflow_ratio=float(inflow_ratio),
        collective=float(collective),
        rotational_speed=float(omega),
        multipliers=np.array(result.multipliers[units]),
        principal_exponents=np.array(result.principal_exponents[units]),
        real_multiplier=np.array(result.is_real_multiplier[units]),
        defective=np.array(result.is_defective[units]),
        participation=np.array(participation),
        group_labels=tuple(g.label for g in groups),
        group_expected_frequency=np.array([np.nan if g.expected_frequency is None else g.expected_frequency
                                           for g in groups]),
        group_frequency=frequency,
        tracking_vectors=tracking,
        floquet_indices=units.astype(int),
        residual_evaluations=int(residual_evaluations),
        caveats=tuple(caveats),
    )
