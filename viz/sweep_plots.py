"""Figures of a stability sweep drawn like the paper's Figs. 4-5: frequency and damping versus inflow ratio.

``plot_frequency(result)`` / ``plot_damping(result)`` return matplotlib figures (compute and plot are separate);
Damping is the real part of the Floquet exponent
per rev, Re(s)/Omega (positive = unstable, as in the paper); split (real-multiplier) branches are drawn dashed.
"""

from __future__ import annotations

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from sim.workflows.sweep import SweepResult  # noqa: E402

PAPER_SYMBOLS = {
    "beta0": r"$\beta_0$",
    "beta1": r"$\beta_1$",
    "zeta0": r"$\zeta_0$",
    "zeta1": r"$\zeta_1$",
    "b": "b",
    "c": "c",
    "t": "t",
    "wing_roll": "roll",
    "wing_yaw": "yaw",
    "wing_axial": "axial",
    "rotor_speed": r"$\dot\psi_s$",
    "rotor_azimuth": r"$\psi_s$",
}
_COLOURS = {
    "b": "tab:blue", "c": "tab:red", "t": "tab:green", "beta0": "tab:purple", "beta1": "tab:orange",
    "zeta0": "tab:brown", "zeta1": "tab:pink", "wing_roll": "tab:gray", "wing_yaw": "tab:olive",
    "wing_axial": "tab:cyan", "rotor_speed": "black", "rotor_azimuth": "black",
}
MAIN_LABELS = ("beta0", "beta1", "zeta1", "b", "c", "t")


def _select(result: SweepResult, labels):
    return [c for c in result.modes if labels is None or c.label in labels]


def _inflow_limits(result: SweepResult) -> tuple[float, float]:
    """The sweep's inflow range, widened around a one-point sweep (whose curves are drawn as markers)."""
    first, last = float(result.inflow_ratio[0]), float(result.inflow_ratio[-1])
    return (first, last) if last > first else (first - 0.05, first + 0.05)


def _line_style(result: SweepResult) -> dict:
    return {"marker": "o", "ms": 4} if len(result.inflow_ratio) == 1 else {}


def plot_frequency(result: SweepResult, *, labels=MAIN_LABELS, title: str | None = None):
    """Frequency per rev of each named mode versus inflow ratio V/(Omega R)."""
    figure, axes = plt.subplots(figsize=(7.0, 5.0), constrained_layout=True)
    for curve in _select(result, labels):
        colour = _COLOURS.get(curve.label, None)
        axes.plot(result.inflow_ratio, curve.frequency_per_rev, color=colour, lw=1.6, **_line_style(result))
        finite = np.flatnonzero(np.isfinite(curve.frequency_per_rev))
        if len(finite):
            k = finite[len(finite) // 2]
            axes.annotate(PAPER_SYMBOLS.get(curve.label, curve.label), (result.inflow_ratio[k], curve.frequency_per_rev[k]),
                          textcoords="offset points", xytext=(0, 5), color=colour, fontsize=12, ha="center")
    axes.set_xlabel(r"inflow ratio $V/\Omega R$")
    axes.set_ylabel("frequency, per rev")
    axes.set_title(title or f"Frequency ({result.model}-blade analysis)")
    axes.set_xlim(*_inflow_limits(result))
    axes.set_ylim(bottom=0.0)
    axes.grid(alpha=0.3)
    return figure


def plot_damping(result: SweepResult, *, labels=MAIN_LABELS, title: str | None = None):
    """Real part of the exponent per rev, Re(s)/Omega, versus inflow ratio (positive = unstable)."""
    figure, axes = plt.subplots(figsize=(7.0, 5.0), constrained_layout=True)
    for curve in _select(result, labels):
        colour = _COLOURS.get(curve.label, None)
        symbol = PAPER_SYMBOLS.get(curve.label, curve.label)
        axes.plot(result.inflow_ratio, curve.real_part_per_rev, color=colour, lw=1.6, label=symbol,
                  **_line_style(result))
        if np.any(np.isfinite(curve.split_real_part_per_rev)):
            axes.plot(result.inflow_ratio, curve.split_real_part_per_rev, color=colour, lw=1.2, ls="--",
                      **_line_style(result))
    for entry in result.critical:
        if entry.inflow_ratio is not None and (labels is None or entry.label in labels):
            axes.plot([entry.inflow_ratio], [0.0], "o", color=_COLOURS.get(entry.label, "k"), ms=5)
    axes.axhline(0.0, color="k", lw=0.8)
    main = np.concatenate([c.real_part_per_rev for c in _select(result, labels)])
    main = main[np.isfinite(main)]
    if len(main):
        span = max(main.max() - main.min(), 1e-3)
        axes.set_ylim(main.min() - 0.08 * span, max(main.max(), 0.0) + 0.08 * span)
    axes.set_xlabel(r"inflow ratio $V/\Omega R$")
    axes.set_ylabel(r"damping, Re$(s)/\Omega$ (positive = unstable)")
    axes.set_title(title or f"Damping ({result.model}-blade analysis)")
    axes.set_xlim(*_inflow_limits(result))
    axes.grid(alpha=0.3)
    axes.legend(loc="lower left", ncols=3, fontsize=9)
    return figure
