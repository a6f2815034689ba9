"""What a blade model hands an aerodynamic theory, and what it gets back: the one interface between the structure's
kinematics and the section airloads (paper II.D: strip theory in the deformed blade frame).

A blade model resolves the motion of each aerodynamic station in the deformed section frame (chord axis towards the
leading edge, normal axis from the lower surface) and fills a ``SectionKinematics``; an ``AerodynamicTheory`` returns
the ``SectionLoads`` per unit span in the same frame; the blade model turns them into generalised forces by the partial
velocities of the stations. A new theory (unsteady, with stall, with inflow states) is one class with
``section_loads``; the blade models do not change. Arrays of any common shape (stations, blades, batch), NumPy or JAX.
"""

from __future__ import annotations

from typing import NamedTuple, Protocol

import numpy as np


class SectionKinematics(NamedTuple):
    """Motion of a section relative to the air, in the deformed section frame, at its reference axis (the elastic
    axis; the rigid blade's axis is its quarter chord) [m/s, m/s^2, rad/s, rad/s^2, m]."""

    chordwise_air_velocity: np.ndarray
    """w_y: air velocity relative to the section along the chord, towards the leading edge (negative in normal
    operation)."""
    normal_air_velocity: np.ndarray
    """w_z: air velocity relative to the section along the section normal, positive from the lower surface."""
    normal_acceleration: np.ndarray
    """Inertial acceleration of the section along its normal."""
    normal_acceleration_relative_to_air: np.ndarray
    """-d/dt of the section-frame normal component of the relative air velocity: zero in steady rotation of a coned or
    bent blade (the frame in which the air is steady)."""
    pitch_rate: np.ndarray
    """Inertial angular velocity of the section about its spanwise axis (nose up)."""
    pitch_rate_relative_to_blade: np.ndarray
    """The section's pitch rate relative to the blade frame (pitch-flap coupling, elastic torsion)."""
    pitch_acceleration_relative_to_blade: np.ndarray
    """Its derivative."""
    aerodynamic_centre_forward_of_axis: np.ndarray
    """e: the aerodynamic centre (quarter chord) ahead of the reference axis [m]."""


class SectionLoads(NamedTuple):
    """Airloads per unit span in the section frame: forces along the chord (towards the leading edge) and the normal
    [N/m], pitching moment about the reference axis, nose up [N m/m], or None from a theory without one (then the
    blade model spends nothing on it)."""

    chordwise_force: np.ndarray
    normal_force: np.ndarray
    pitching_moment: np.ndarray | None


class AerodynamicTheory(Protocol):
    """A section aerodynamic theory: the loads of one section motion (module docstring)."""

    def section_loads(self, section: SectionKinematics) -> SectionLoads:
        """The section loads per unit span for the motion ``section``."""

    def compressibility_factor(self, speed: np.ndarray) -> np.ndarray:
        """The factor on the lift slope at the section speed ``speed`` [m/s] (1 without a correction)."""


def theory_name(theory: type) -> str:
    """The qualified name of a theory class (module and class): part of a model's cache key."""
    return f"{theory.__module__}.{theory.__qualname__}"
