"""How a result was obtained, where it is less than it looks: convergence failures, clamps, extrapolations, fallbacks.

A numerical step that does not deliver what its name promises (an iteration stopped at its pass limit, a value held
at the edge of its model's range, a root refinement that fell back to a grid point) never does so silently: it adds
a :class:`Caveat` to the result it returns, result objects carry them up (trim -> stability point -> sweep ->
study), the JSON files list them, and the command line prints one warning line per kind.
"""

from __future__ import annotations

import enum
from dataclasses import dataclass
from typing import Iterable


class CaveatKind(enum.Enum):
    """What kind of shortfall a :class:`Caveat` reports (the names used in the JSON files)."""

    NOT_CONVERGED = "not_converged"
    """An iteration stopped at its limit before meeting its tolerance; the value is the last iterate."""
    DEFECTIVE = "defective"
    """A Floquet multiplier is numerically part of a Jordan block: its eigenvector (and so its label) is unreliable."""
    CLAMPED = "clamped"
    """A model input was held at the edge of the range where the model holds (the value beyond it is not used)."""
    EXTRAPOLATED = "extrapolated"
    """A table was read outside its range (held at its end value)."""
    NOT_REFINED = "not_refined"
    """A root refinement fell back to a grid value (the bracket did not hold one crossing of one mode)."""


@dataclass(frozen=True)
class Caveat:
    """One shortfall of a result: its ``kind``, the ``quantity`` it concerns (``"windmill trim"``, ``"lag frequency
    table"`` ...), a ``message`` a user can act on, and the inflow ratio where it happened (None: not tied to one)."""

    kind: CaveatKind
    quantity: str
    message: str
    inflow_ratio: float | None = None

    def at(self, inflow_ratio: float) -> Caveat:
        """The same caveat tied to ``inflow_ratio``."""
        return Caveat(self.kind, self.quantity, self.message, float(inflow_ratio))

    def to_json(self) -> dict:
        return {"kind": self.kind.value, "quantity": self.quantity, "inflow_ratio": self.inflow_ratio,
                "message": self.message}


def caveat_summary(caveats: Iterable[Caveat]) -> list[str]:
    """One line per (kind, quantity): how often, over which inflow ratios, and the first message."""
    groups: dict[tuple[CaveatKind, str], list[Caveat]] = {}
    for caveat in caveats:
        groups.setdefault((caveat.kind, caveat.quantity), []).append(caveat)
    lines = []
    for (kind, quantity), members in groups.items():
        ratios = sorted(c.inflow_ratio for c in members if c.inflow_ratio is not None)
        where = ""
        if ratios:
            where = (f" at inflow ratio {ratios[0]:.4g}" if len(ratios) == 1 else
                     f" at {len(ratios)} inflow ratios {ratios[0]:.4g}..{ratios[-1]:.4g}")
        lines.append(f"{quantity} {kind.value.replace('_', ' ')}{where}: {members[0].message}")
    return lines
