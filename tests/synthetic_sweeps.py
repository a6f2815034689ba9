"""Synthetic Floquet sweeps with known boundaries, for the tests of what is computed from sweeps (statements,
reasons, reports): each mode's real part is 0.1 (lambda - crossing) through its crossing, or -(0.02 + 0.01 lambda)
for a mode stable over the sweep; t is a real multiplier (the 1/rev divergence), the others complex pairs."""

import numpy as np

from sim.workflows.sweep import CriticalInflow, ModeCurve, SweepResult

RATIOS = np.round(np.arange(0.05, 1.6001, 0.05), 10)


def synthetic_sweep(model: str, torsion: float | None, chord: float | None, beam: float | None = None,
                    ratios: np.ndarray = RATIOS) -> SweepResult:
    """Modes t, c, b, zeta1, beta1; ``torsion``, ``chord``, ``beam``: where t, c, b cross zero (None: stable)."""
    curves, critical = [], []
    for label, crossing, frequency, real in (("t", torsion, 1.0, True), ("c", chord, 0.54, False),
                                             ("b", beam, 0.3, False), ("zeta1", None, 1.2, False),
                                             ("beta1", None, 0.8, False)):
        real_part = np.full(ratios.size, -0.02 - 0.01 * ratios) if crossing is None else 0.1 * (ratios - crossing)
        curves.append(ModeCurve(label, label, np.full(ratios.size, frequency), real_part, -real_part / frequency,
                                np.full(ratios.size, real), np.full(ratios.size, np.nan)))
        critical.append(CriticalInflow(label, crossing, None if crossing is None else frequency, real, True, False,
                                       label))
    return SweepResult(model, ratios, np.zeros(ratios.size), tuple(curves), tuple(critical), True, 0)
