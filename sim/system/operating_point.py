"""The operating point of the system: the flight condition and the control the trim sets."""

from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True)
class OperatingPoint:
    """Flight condition and control: inflow ratio lambda = V/(Omega R), collective at 0.75 R [rad], induced velocity
    [m/s] (uniform, along the shaft, positive speeding up the flow through the disk)."""

    inflow_ratio: float
    collective: float
    induced_velocity: float = 0.0
