"""The deformed geometry of the system for drawing and recordings: wing, pylon, hub and the blades' lines, in the
inertial frame with its origin at the undeformed wing tip."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from sim.system.system_parts import LayoutIndices, wing_line, wing_planform
from sim.system.system_residual import SystemKinematics


@dataclass(frozen=True, eq=False)
class SceneGeometry:
    """Deformed geometry per sample [m]: wing elastic axis (T, k, 3) root to tip, the wing's leading and trailing
    edges at the same stations (T, k, 3), pylon line (T, 2, 3) tip to hub, hub (T, 3), rotating hub frame (T, 3, 3)
    (columns: hub axes in inertial components, the third along the shaft), blades (T, N_b, k_b, 3)."""

    wing_line: np.ndarray
    wing_leading_edge: np.ndarray
    wing_trailing_edge: np.ndarray
    pylon_line: np.ndarray
    hub: np.ndarray
    hub_frame: np.ndarray
    blade_lines: np.ndarray


def system_scene(parameters, layout_indices: LayoutIndices, displacement: np.ndarray, system: SystemKinematics,
                 blade_lines: np.ndarray, wing_points: int) -> SceneGeometry:
    """The scene at displacements (T, n) with the system's kinematics there and the blade model's blade lines
    (T, N_b, k_b, 3): the wing in its cubic cantilever shapes at ``wing_points`` stations (``wing_line``,
    ``wing_planform``), the pylon from the wing tip to the hub."""
    q = np.atleast_2d(displacement)
    wing = wing_line(parameters, q, layout_indices, wing_points)
    leading, trailing = wing_planform(parameters, q, layout_indices, wing_points)
    hub = system.motion.hub[0]
    return SceneGeometry(wing, leading, trailing, np.stack([q[:, 0:3], hub], axis=1), hub,
                         system.frames.hub_rotation[0], blade_lines)
