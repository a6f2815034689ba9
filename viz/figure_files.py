"""Figures as file contents: a matplotlib figure rendered to PNG bytes, so that a command can stage every file it
writes and rename them together (``viz.cli.outputs``)."""

from __future__ import annotations

import io

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

FIGURE_DPI = 130


def figure_png(figure) -> bytes:
    """The figure as PNG bytes; closes it."""
    buffer = io.BytesIO()
    try:
        figure.savefig(buffer, dpi=FIGURE_DPI, format="png")
    finally:
        plt.close(figure)
    return buffer.getvalue()
