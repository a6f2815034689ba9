"""Reference frames and sign conventions (paper Figs. 1-3, eqs 3-7), as rotation-matrix jets.

Inertial/wing frame (undeformed wing tip): x aft (the free stream blows along +x relative to the aircraft),
y outboard along the right wing's elastic axis, z up. Airplane-mode (axial) flight: the shaft points forward.

- Wing tip: displacement (x_h, y_h, z_h) and rotation C_w = Rz(zeta_h) Ry(-alpha_h) Rx(-phi_h) (yaw-pitch-roll
  sequence of eq 7; alpha_h nose down, phi_h about the shaft in the direction of rotor rotation, zeta_h nose left).
  Small rotations: wing bending slope w' = -phi_h, chord slope v' = zeta_h, torsion phi = -alpha_h (eqs 25-30).
- Hub frame H: x_H up, y_H outboard, z_H forward along the shaft (thrust direction); C_HW = Ry(-90 deg). The hub lies
  ``mast_height`` ahead of the wing elastic axis: r_hub = r_tip + C_w (-h, 0, 0).
- Hub rotating frame: Rz(psi) about z_H (eq 5); the rotor turns counter-clockwise seen from ahead. psi is measured
  from x_H (up).
- Blade (undeformed) frame: flap by precone + beta about -y (tip toward +z_H, eq 4), then, for rigid blades, lag by
  zeta about the flapped z axis (positive lead, in the direction of rotation). Blade axes: x radial, y lead (towards
  the leading edge), z flap (thrust side).
- Section frame: pitch theta about the blade x axis, nose (leading edge, +y) up towards +z (eq 3).
"""

from __future__ import annotations

import numpy as np

from sim.system import jets

HUB_FROM_WING = np.array([[0.0, 0.0, -1.0], [0.0, 1.0, 0.0], [1.0, 0.0, 0.0]])


def wing_tip_rotation(alpha_h: np.ndarray, phi_h: np.ndarray, zeta_h: np.ndarray) -> np.ndarray:
    """Jet of C_w (wing-tip body components -> inertial components) from jets of the tip rotations."""
    yaw = jets.rotation(2, zeta_h)
    pitch = jets.rotation(1, -alpha_h)
    roll = jets.rotation(0, -phi_h)
    return jets.matmul(jets.matmul(yaw, pitch), roll)


def hub_rotating(wing_rotation: np.ndarray, azimuth: np.ndarray) -> np.ndarray:
    """Jet of the hub rotating frame of a blade at ``azimuth``: C_w C_HW Rz(psi)."""
    hub = jets.product(wing_rotation, HUB_FROM_WING)
    return jets.matmul(hub, jets.rotation(2, azimuth))
