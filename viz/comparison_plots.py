"""Figures of a sweep comparison (``viz.sweep_comparison``) drawn like the paper's Fig. 6: the damping of chosen
modes versus inflow ratio from two or more analyses on one set of axes.

One colour per mode label (the colours of ``viz.sweep_plots``), one line style per sweep; damping is the real part
of the Floquet exponent per rev, Re(s)/Omega (positive = unstable); each critical inflow ratio is marked on the zero
line with the sweep's marker; a split (real-multiplier) branch is drawn thinner in the sweep's style. Every curve has
a gid ``"<sweep>/<label>/<quantity>"`` (quantity real_part, split_real_part, frequency, critical) so its data can
be read back. ``figure_png(figure)`` renders a figure to PNG bytes (and closes it), so that the CLI can write all
outputs at once.
"""

from __future__ import annotations

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from matplotlib.lines import Line2D  # noqa: E402

from viz.sweep_comparison import SweepComparison  # noqa: E402
from viz.sweep_plots import _COLOURS, PAPER_SYMBOLS  # noqa: E402

LINE_STYLES = ("-", "--", "-.", ":")
MARKERS = ("o", "s", "^", "D", "v")
_FALLBACK_COLOURS = ("tab:blue", "tab:red", "tab:green", "tab:purple", "tab:orange", "tab:brown", "tab:pink")


def label_colour(label: str, index: int) -> str:
    """The colour of a mode label (the sweep figures' colour, else one of a fixed cycle)."""
    return _COLOURS.get(label) or _FALLBACK_COLOURS[index % len(_FALLBACK_COLOURS)]


def _style(k: int) -> str:
    return LINE_STYLES[k % len(LINE_STYLES)]


def _legends(axes, comparison: SweepComparison, location: str) -> None:
    modes = [Line2D([], [], color=label_colour(label, j), lw=2.0, label=PAPER_SYMBOLS.get(label, label))
             for j, label in enumerate(comparison.labels)]
    sweeps = [Line2D([], [], color="k", lw=1.4, ls=_style(k), marker=MARKERS[k % len(MARKERS)], ms=5,
                     label=f"{name}-blade analysis" if name in ("rigid", "elastic") else name)
              for k, name in enumerate(comparison.names)]
    first = axes.legend(handles=modes, loc=location, ncols=min(4, len(modes)), fontsize=9, title="mode")
    axes.add_artist(first)
    axes.legend(handles=sweeps, loc="upper left" if location != "upper left" else "lower right", fontsize=9)


def _inflow_limits(comparison: SweepComparison) -> tuple[float, float]:
    return (min(float(s.inflow_ratio[0]) for s in comparison.sweeps),
            max(float(s.inflow_ratio[-1]) for s in comparison.sweeps))


def plot_comparison_damping(comparison: SweepComparison, *, title: str | None = None):
    """Re(s)/Omega of each compared label in each sweep versus V/(Omega R), critical points on the zero line."""
    figure, axes = plt.subplots(figsize=(7.5, 5.2), constrained_layout=True)
    shown = []
    for k, (name, sweep) in enumerate(zip(comparison.names, comparison.sweeps)):
        for j, label in enumerate(comparison.labels):
            curve = sweep.curve(label)
            colour = label_colour(label, j)
            axes.plot(sweep.inflow_ratio, curve.real_part_per_rev, color=colour, ls=_style(k), lw=1.6,
                      gid=f"{name}/{label}/real_part")
            shown.append(curve.real_part_per_rev)
            if np.any(np.isfinite(curve.split_real_part_per_rev)):
                axes.plot(sweep.inflow_ratio, curve.split_real_part_per_rev, color=colour, ls=_style(k), lw=0.9,
                          alpha=0.7, gid=f"{name}/{label}/split_real_part")
    for j, row in enumerate(comparison.critical):
        for k, (name, value) in enumerate(zip(comparison.names, row.values)):
            if value is not None:
                axes.plot([value], [0.0], MARKERS[k % len(MARKERS)], color=label_colour(row.label, j), ms=6,
                          mec="k", mew=0.6, zorder=5, gid=f"{name}/{row.label}/critical")
    axes.axhline(0.0, color="k", lw=0.8, gid="zero")
    values = np.concatenate(shown) if shown else np.zeros(0)
    values = values[np.isfinite(values)]
    if len(values):
        span = max(values.max() - values.min(), 1e-3)
        axes.set_ylim(values.min() - 0.08 * span, max(values.max(), 0.0) + 0.08 * span)
    axes.set_xlim(*_inflow_limits(comparison))
    axes.set_xlabel(r"inflow ratio $V/\Omega R$")
    axes.set_ylabel(r"damping, Re$(s)/\Omega$ (positive = unstable)")
    symbols = ", ".join(PAPER_SYMBOLS.get(label, label) for label in comparison.labels)
    axes.set_title(title or f"Damping of {symbols}: {' vs '.join(comparison.names)}")
    axes.grid(alpha=0.3)
    _legends(axes, comparison, "lower left")
    return figure


def plot_comparison_frequency(comparison: SweepComparison, *, title: str | None = None):
    """Frequency per rev of each compared label in each sweep versus V/(Omega R)."""
    figure, axes = plt.subplots(figsize=(7.5, 5.2), constrained_layout=True)
    for k, (name, sweep) in enumerate(zip(comparison.names, comparison.sweeps)):
        for j, label in enumerate(comparison.labels):
            axes.plot(sweep.inflow_ratio, sweep.curve(label).frequency_per_rev, color=label_colour(label, j),
                      ls=_style(k), lw=1.6, gid=f"{name}/{label}/frequency")
    axes.set_xlim(*_inflow_limits(comparison))
    axes.set_ylim(bottom=0.0)
    axes.set_xlabel(r"inflow ratio $V/\Omega R$")
    axes.set_ylabel("frequency, per rev")
    symbols = ", ".join(PAPER_SYMBOLS.get(label, label) for label in comparison.labels)
    axes.set_title(title or f"Frequency of {symbols}: {' vs '.join(comparison.names)}")
    axes.grid(alpha=0.3)
    _legends(axes, comparison, "upper right")
    return figure


def lines_by_gid(figure) -> dict[str, Line2D]:
    """The drawn curves of a comparison figure by gid (``"<sweep>/<label>/<quantity>"``)."""
    return {line.get_gid(): line for axes in figure.axes for line in axes.get_lines() if line.get_gid()}
