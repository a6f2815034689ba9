"""Figures of a parametric study drawn like the paper's Figs. 7-10, 13, 14: the critical inflow ratio of each mode
against the studied parameter, the analyses overlaid.

One colour per mode (the colours of ``viz.sweep_plots``), one line style per analysis (rigid solid, elastic dashed,
others dotted), and the kind of instability in the marker: a circle for oscillatory flutter, a square for a
divergence (real multiplier, e.g. the 1/rev torsion divergence); a mode unstable from the first inflow ratio of the
range is drawn as a downward triangle on the bottom of the inflow range (its boundary lies below it). A value where
a mode is stable over the whole range leaves a gap in its curve.
"""

from __future__ import annotations

import math

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
from matplotlib.lines import Line2D  # noqa: E402

from sim.workflows.parametric import ParametricStudy  # noqa: E402
from viz.sweep_plots import _COLOURS, PAPER_SYMBOLS  # noqa: E402

MODEL_STYLES = {"rigid": "-", "elastic": "--"}
_FALLBACK_COLOURS = ("tab:purple", "tab:orange", "tab:brown", "tab:pink", "tab:gray", "tab:olive", "tab:cyan")


def _colour(label: str, index: int) -> str:
    return _COLOURS.get(label) or _FALLBACK_COLOURS[index % len(_FALLBACK_COLOURS)]


def plot_study(study: ParametricStudy, *, title: str | None = None):
    """Critical inflow ratio of every reported mode against the parameter, every analysis of the study overlaid."""
    figure, axes = plt.subplots(figsize=(7.5, 5.2), constrained_layout=True)
    labels = []
    for model in study.models:
        for curve in model.curves:
            if curve.label not in labels:
                labels.append(curve.label)
    bottom = float(study.inflow_ratio[0])
    drawn_labels, drawn_models = set(), set()
    for model in study.models:
        style = MODEL_STYLES.get(model.model, ":")
        for curve in model.curves:
            if not curve.unstable_anywhere:
                continue
            colour = _colour(curve.label, labels.index(curve.label))
            values = study.values
            critical = curve.critical_inflow_ratio
            axes.plot(values, critical, style, color=colour, lw=1.5, gid=f"{model.model}/{curve.label}")
            for i, value in enumerate(values):
                if curve.unstable_from_start[i]:
                    axes.plot([value], [bottom], "v", color=colour, ms=7, mfc="none")
                elif math.isfinite(critical[i]):
                    marker = "s" if curve.kind[i] == "divergence" else "o"
                    axes.plot([value], [critical[i]], marker, color=colour, ms=5,
                              mfc=colour if model.model == "rigid" else "white")
            drawn_labels.add(curve.label)
            drawn_models.add(model.model)
    unit = f" [{study.unit}]" if study.unit else ""
    axes.set_xlabel(study.parameter + unit)
    axes.set_ylabel(r"critical inflow ratio $V_f/\Omega R$")
    names = ", ".join(m.model for m in study.models)
    axes.set_title(title or f"Effect of {study.parameter} ({names}-blade analysis)")
    axes.set_ylim(bottom - 0.03, float(study.inflow_ratio[-1]) + 0.03)
    axes.grid(alpha=0.3)
    if not drawn_labels:
        axes.text(0.5, 0.5, "every mode stable over the inflow range at every value", transform=axes.transAxes,
                  ha="center", va="center")
        return figure
    handles = [Line2D([], [], color=_colour(label, labels.index(label)), lw=2, label=PAPER_SYMBOLS.get(label, label))
               for label in labels if label in drawn_labels]
    handles += [Line2D([], [], color="k", ls=MODEL_STYLES.get(name, ":"), label=f"{name}-blade")
                for name in [m.model for m in study.models] if name in drawn_models]
    handles += [Line2D([], [], color="k", marker="o", ls="", label="flutter"),
                Line2D([], [], color="k", marker="s", ls="", label="divergence"),
                Line2D([], [], color="k", marker="v", ls="", mfc="none", label="unstable from range start")]
    axes.legend(handles=handles, fontsize=8, ncols=2, loc="best")
    return figure
