"""Hub types: how the hub's own coordinates move the blade roots, in one place for every blade model.

A hub has coordinates h of its own (placed after ``rotor_azimuth`` in every layout, ``sim.system.dofs``) and maps
them to the flap angle of each blade root about that blade's flap axis (-y of the blade's hub rotating frame,
``sim.system.frames``), linearly:

    beta_G(m) = sum_j G_mj h_j                                                   (root flap map G, (N_b, n) on q)

The blade model turns its root frame by precone + beta_G(m) about -y and pitches the blade by k_beta beta_G(m)
(pitch-flap coupling, paper eq 36); a generalised force on h_j is the sum over the blades of G_mj times the root
flap moment. The hub carries the springs and dampers on its coordinates.

- ``TeeteringHub`` (two blades on one hinge through the rotor centre): h = (beta_T,), beta_G(m) = beta_T (-1)^m
  (paper eqs 2, 21), the teeter spring and damper of eq 39 (``teeter_spring``). After one blade passage the teeter
  angle changes sign (``sim.system.dofs.blade_passage_symmetry``).
- ``HingelessHub``: no coordinates; the blade roots turn only with the shaft (their flexibility belongs to the blade
  model: hinge springs of the rigid blades, the cantilevered elastic blade).

A gimballed hub (two non-rotating tilt coordinates, beta_G(m) = beta_1c cos psi_m + beta_1s sin psi_m to first order)
would make G depend on the azimuth: it is not built. The system residual (``sim.system.system_residual``) takes G
constant; a gimbal would give it the root-flap partial per state and blade, dbeta_G(m)/dq (with the azimuth column
G'(psi_m) q), where it now reads G.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Protocol

import numpy as np

from sim.errors import WhirlflutterError
from sim.parameters import HubType, RotorParameters
from sim.system.dofs import Dof, DofKind, DofLayout


@dataclass(frozen=True)
class HubSprings:
    """Springs [N m/rad] and dampers [N m s/rad] of the hub on the system coordinates, each (n, n)."""

    stiffness: np.ndarray
    damping: np.ndarray


class Hub(Protocol):
    """One hub type (module docstring): its coordinates, the root flap map G and its springs."""

    hub_type: HubType
    blade_count: int

    def coordinates(self) -> tuple[Dof, ...]:
        """The hub's own generalised coordinates, in layout order."""

    def root_flap_map(self, layout: DofLayout) -> np.ndarray:
        """G (N_b, n): the root flap angle of each blade beta_G(m) = G[m] @ q (without precone)."""

    def springs(self, layout: DofLayout, blade_flap_inertia: float) -> HubSprings:
        """The hub's springs and dampers; ``blade_flap_inertia`` I_b [kg m^2] of one blade about the rotor centre."""


@dataclass(frozen=True)
class TeeterSpring:
    """Teeter hinge spring [N m/rad] and damper [N m s/rad] of the two-bladed rotor."""

    stiffness: float
    damping: float


def teeter_spring(rotor: RotorParameters, blade_second_moment: float) -> TeeterSpring:
    """Paper eq 39: the in-vacuo teeter frequency nu_beta = f_nu_beta x ``teeter_frequency_per_rev`` with the
    teeter inertia N_b I_b (I_b the blade's flap inertia about the rotor centre [kg m^2]) needs the spring
    K_T = N_b (nu_beta^2 - 1) I_b Omega^2 (the centrifugal stiffness supplies the 1/rev); the damper
    C_T = 2 zeta_T nu_beta Omega N_b I_b."""
    omega = rotor.rotational_speed
    nu = rotor.teeter_frequency_factor * rotor.teeter_frequency_per_rev
    return TeeterSpring(rotor.blade_count * (nu**2 - 1.0) * blade_second_moment * omega**2,
                        2.0 * rotor.teeter_damping_ratio * nu * omega * rotor.blade_count * blade_second_moment)


@dataclass(frozen=True)
class TeeteringHub:
    """Two blades on one teeter hinge through the rotor centre: beta_G(m) = beta_T (-1)^m, the spring of eq 39."""

    rotor: RotorParameters
    hub_type: HubType = HubType.TEETERING

    def __post_init__(self):
        if self.rotor.blade_count != 2:
            raise WhirlflutterError(f"a teetering hub carries two blades, not {self.rotor.blade_count}: set "
                                    "rotor.hub = \"hingeless\" or rotor.blade_count = 2")

    @property
    def blade_count(self) -> int:
        return self.rotor.blade_count

    def coordinates(self) -> tuple[Dof, ...]:
        return (Dof("teeter", r"$\beta_T$", "rad", DofKind.TEETER),)

    def teeter_sign(self) -> np.ndarray:
        """(-1)^m for the blades m = 1 .. N_b."""
        return np.array([(-1.0) ** m for m in range(1, self.blade_count + 1)])

    def root_flap_map(self, layout: DofLayout) -> np.ndarray:
        flap_map = np.zeros((self.blade_count, layout.count))
        flap_map[:, layout.index("teeter")] = self.teeter_sign()
        return flap_map

    def springs(self, layout: DofLayout, blade_flap_inertia: float) -> HubSprings:
        n, teeter = layout.count, layout.index("teeter")
        spring = teeter_spring(self.rotor, blade_flap_inertia)
        stiffness, damping = np.zeros((n, n)), np.zeros((n, n))
        stiffness[teeter, teeter] = spring.stiffness
        damping[teeter, teeter] = spring.damping
        return HubSprings(stiffness, damping)


@dataclass(frozen=True)
class HingelessHub:
    """Blade roots fixed to the shaft: no hub coordinates, no hub springs."""

    rotor: RotorParameters
    hub_type: HubType = HubType.HINGELESS

    @property
    def blade_count(self) -> int:
        return self.rotor.blade_count

    def coordinates(self) -> tuple[Dof, ...]:
        return ()

    def root_flap_map(self, layout: DofLayout) -> np.ndarray:
        return np.zeros((self.blade_count, layout.count))

    def springs(self, layout: DofLayout, blade_flap_inertia: float) -> HubSprings:
        n = layout.count
        return HubSprings(np.zeros((n, n)), np.zeros((n, n)))


_HUBS = {HubType.TEETERING: TeeteringHub, HubType.HINGELESS: HingelessHub}


def build_hub(rotor: RotorParameters) -> Hub:
    """The hub of ``rotor.hub``."""
    return _HUBS[rotor.hub](rotor)
