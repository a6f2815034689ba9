"""The generalised coordinates: their order, names and units, in one place.

Order (both blade models):

1. the six wing-tip (hub) DOFs of paper Fig. 1: ``x_h`` (aft), ``y_h`` (outboard), ``z_h`` (up) [m], ``alpha_h``
   (pitch, nose down), ``phi_h`` (roll of the wing tip about the shaft, positive in the direction of rotor rotation),
   ``zeta_h`` (yaw, nose left) [rad];
2. ``rotor_azimuth``: the rotor azimuth perturbation psi_s [rad] (the rotor is free: windmill, paper III.B), so the
   azimuth of blade m is psi_m = Omega t + psi_s + 2 pi (m - 1) / N_b;
3. the hub's own coordinates (``sim.system.hubs``): ``teeter`` beta_T for a teetering hub, ``gimbal_cosine``
   and ``gimbal_sine`` beta_1c, beta_1s for a gimballed one, none for a hingeless one; then the rigid blades' flap
   hinges: ``coning`` beta_0 where the hub flaps the blades cyclically (blade m flaps by beta_0 + (-1)^m beta_T, paper eq 2,
   or beta_0 + beta_1c cos psi_m + beta_1s sin psi_m), else ``flap_m`` per blade;
4. per blade, its structural coordinates: rigid model ``lag_m`` [rad]; elastic model: blade modes;
5. with the wing in N finite elements instead of condensed to its tip (``sim.structure.wing_finite_elements``): the six
   coordinates of each internal wing node k = 1 ... N - 1 from root to tip, ordered and signed like the tip's:
   ``wing<k>_x`` ... ``wing<k>_zeta``.

Names generated here are used for plots, recordings and mode labelling.
"""

from __future__ import annotations

from dataclasses import dataclass
from enum import Enum

import numpy as np


class DofKind(Enum):
    WING_TIP = "wing_tip"
    ROTOR_AZIMUTH = "rotor_azimuth"
    TEETER = "teeter"
    GIMBAL = "gimbal"
    CONING = "coning"
    BLADE_FLAP = "blade_flap"
    BLADE_LAG = "blade_lag"
    BLADE_MODE = "blade_mode"
    WING_NODE = "wing_node"


@dataclass(frozen=True)
class Dof:
    """One generalised coordinate: ASCII ``name``, plot ``symbol``, SI ``unit``, ``kind``, ``blade`` (1-based or None)."""

    name: str
    symbol: str
    unit: str
    kind: DofKind
    blade: int | None = None


WING_TIP_DOFS = (
    Dof("x_h", "$x_h$", "m", DofKind.WING_TIP),
    Dof("y_h", "$y_h$", "m", DofKind.WING_TIP),
    Dof("z_h", "$z_h$", "m", DofKind.WING_TIP),
    Dof("alpha_h", r"$\alpha_h$", "rad", DofKind.WING_TIP),
    Dof("phi_h", r"$\phi_h$", "rad", DofKind.WING_TIP),
    Dof("zeta_h", r"$\zeta_h$", "rad", DofKind.WING_TIP),
)


@dataclass(frozen=True)
class DofLayout:
    """The ordered generalised coordinates of a model."""

    dofs: tuple[Dof, ...]

    @property
    def count(self) -> int:
        return len(self.dofs)

    @property
    def names(self) -> tuple[str, ...]:
        return tuple(d.name for d in self.dofs)

    def index(self, name: str) -> int:
        for i, dof in enumerate(self.dofs):
            if dof.name == name:
                return i
        raise KeyError(f"no degree of freedom named {name!r}; the model has {', '.join(self.names)}")

    def indices(self, kind: DofKind) -> tuple[int, ...]:
        return tuple(i for i, d in enumerate(self.dofs) if d.kind is kind)

    @property
    def wing(self) -> slice:
        return slice(0, 6)


def with_wing_nodes(layout: DofLayout, element_count: int | None) -> DofLayout:
    """``layout`` with the internal nodes of a wing in ``element_count`` elements appended (module docstring); the
    layout itself for None (the wing condensed to its tip)."""
    if element_count is None:
        return layout
    nodes = []
    for node in range(1, element_count):
        for tip in WING_TIP_DOFS:
            base = tip.name[:-2]  # x_h -> x
            nodes.append(Dof(f"wing{node}_{base}", tip.symbol.replace("_h", f"_{{w{node}}}"), tip.unit,
                             DofKind.WING_NODE))
    return DofLayout(layout.dofs + tuple(nodes))


def rigid_blade_layout(blade_count: int, hub_coordinates: tuple[Dof, ...]) -> DofLayout:
    """Coordinates of the rigid-blade model (module docstring for the order): after the hub's coordinates
    (``sim.system.hubs``) the blade flap hinges, one collective ``coning`` where the hub's teeter or gimbal already
    flaps the blades cyclically, else ``flap_m`` per blade, then ``lag_m`` per blade."""
    dofs = list(WING_TIP_DOFS)
    dofs.append(Dof("rotor_azimuth", r"$\psi_s$", "rad", DofKind.ROTOR_AZIMUTH))
    dofs.extend(hub_coordinates)
    if any(dof.kind in (DofKind.TEETER, DofKind.GIMBAL) for dof in hub_coordinates):
        dofs.append(Dof("coning", r"$\beta_0$", "rad", DofKind.CONING))
    else:
        dofs.extend(Dof(f"flap_{m}", rf"$\beta_{m}$", "rad", DofKind.BLADE_FLAP, m) for m in range(1, blade_count + 1))
    dofs.extend(Dof(f"lag_{m}", rf"$\zeta_{m}$", "rad", DofKind.BLADE_LAG, m) for m in range(1, blade_count + 1))
    return DofLayout(tuple(dofs))


def elastic_blade_layout(blade_count: int, hub_coordinates: tuple[Dof, ...], mode_count: int) -> DofLayout:
    """Coordinates of the elastic-blade model: wing tip, rotor azimuth, the hub's coordinates (``sim.system.hubs``:
    ``teeter`` for a teetering hub, none for a hingeless one), then per blade m its ``mode_count`` modal coordinates
    ``mode_<k>_<m>`` (mass-normalised blade modes, unit kg^(1/2) m)."""
    dofs = list(WING_TIP_DOFS)
    dofs.append(Dof("rotor_azimuth", r"$\psi_s$", "rad", DofKind.ROTOR_AZIMUTH))
    dofs.extend(hub_coordinates)
    for m in range(1, blade_count + 1):
        dofs.extend(
            Dof(f"mode_{k}_{m}", rf"$\eta_{{{k},{m}}}$", "kg^(1/2) m", DofKind.BLADE_MODE, m)
            for k in range(1, mode_count + 1)
        )
    return DofLayout(tuple(dofs))


def blade_passage_symmetry(layout: DofLayout, blade_count: int) -> np.ndarray:
    """Signed permutation S with R(t + T/N_b, S q, S qdot, S qddot) = S R(t, q, qdot, qddot), T = 2 pi / Omega.

    After one blade passage blade m stands where blade m + 1 stood: per-blade coordinates shift cyclically by one
    blade, and the teeter angle changes sign (beta_G(m) = beta_T (-1)^m). Wing, rotor-azimuth and gimbal-tilt
    coordinates do not change (the tilted disk is the same for the next blade). The linearisation uses it to compute
    one blade passage and fill the revolution.
    """
    n = layout.count
    symmetry = np.zeros((n, n))
    for i, dof in enumerate(layout.dofs):
        if dof.blade is None:
            symmetry[i, i] = -1.0 if dof.kind is DofKind.TEETER else 1.0
        else:
            following = (dof.blade - 2) % blade_count + 1
            j = layout.index(dof.name[: -len(str(dof.blade))] + str(following))
            symmetry[j, i] = 1.0
    return symmetry

