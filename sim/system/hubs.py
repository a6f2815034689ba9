"""Hub types: how the hub's own coordinates move the blade roots, in one place for every blade model.

A hub has coordinates h of its own (placed after ``rotor_azimuth`` in every layout, ``sim.system.dofs``) and turns
the root of each blade m about that blade's flap axis (-y of the blade's hub rotating frame, ``sim.system.frames``)
by the root flap angle beta_G(m)(q, psi_m), psi_m the blade's azimuth (``sim.system.rotor_kinematics``). The blade
model turns its root frame by precone + beta_G(m) about -y and pitches the blade by k_beta beta_G(m) (pitch-flap
coupling, paper eq 36); a generalised force on q_i is the sum over the blades of dbeta_G(m)/dq_i times the root flap
moment (virtual work). The hub carries the springs and dampers on its coordinates. What the system residual reads of
a hub is its ``RootFlap`` component (a frozen dataclass of indices, part of the residual's hashable structure):
the jets of beta_G(m) and the partials dbeta_G(m)/dq (B, N_b, n).

- ``TeeteringHub`` (two blades on one hinge through the rotor centre): h = (beta_T,), beta_G(m) = beta_T (-1)^m
  (paper eqs 2, 21), the teeter spring and damper of eq 39 (``teeter_spring``). After one blade passage the teeter
  angle changes sign (``sim.system.dofs.blade_passage_symmetry``).
- ``HingelessHub``: no coordinates; the blade roots turn only with the shaft (their flexibility belongs to the blade
  model: hinge springs of the rigid blades, the cantilevered elastic blade).
- ``GimballedHub`` (three or more blades on a yoke tilting on a gimbal, e.g. the XV-15's own three-bladed hub):
  h = (beta_1c, beta_1s), the rotor disk's tilt in the non-rotating frame, beta_G(m) = beta_1c cos psi_m +
  beta_1s sin psi_m (to first order in the tilt), and the gimbal spring and damper of ``gimbal_spring``. The flap of
  a blade then depends on its azimuth: dbeta_G(m)/dpsi_s = -beta_1c sin psi_m + beta_1s cos psi_m. After one blade
  passage the tilt is unchanged (blade m + 1 stands where blade m stood, in the same tilted disk).

For the two hubs whose root flap is linear and constant in q, beta_G = G q with G (N_b, n) ``root_flap_map``, the
component is ``ConstantRootFlap`` (G is data); the gimbal's is ``GimbalRootFlap``.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, NamedTuple, Protocol

import numpy as np

from sim.errors import WhirlflutterError
from sim.parameters import HubType, RotorParameters
from sim.system import jets
from sim.system.dofs import Dof, DofKind, DofLayout


@dataclass(frozen=True)
class HubSprings:
    """Springs [N m/rad] and dampers [N m s/rad] of the hub on the system coordinates, each (n, n)."""

    stiffness: np.ndarray
    damping: np.ndarray


class RootFlapMotion(NamedTuple):
    """The hub's root flap of every blade at a batch of states: the jets (3, B, N_b) of beta_G(m) (without precone)
    and its partials dbeta_G(m)/dq (B, N_b, n), the coefficients of the root flap moments in the generalised forces
    and of the flap axes in the blades' partial angular velocities."""

    angle: Any
    partial: Any


class RootFlap(Protocol):
    """How the hub's coordinates turn the blade roots (module docstring): a frozen dataclass of what its code
    branches on, part of the system residual's structure."""

    def motion(self, flap_map, q_jet, azimuth) -> RootFlapMotion:
        """``RootFlapMotion`` from the coordinate jets ``q_jet`` (3, B, n) and the jets of the blade azimuths
        ``azimuth`` (3, B, N_b); ``flap_map`` the data's constant map G (N_b, n)."""


@dataclass(frozen=True)
class ConstantRootFlap:
    """beta_G = G q with a constant map G (N_b, n), the data's ``flap_map``: the teetering and hingeless hubs."""

    def motion(self, flap_map, q_jet, azimuth) -> RootFlapMotion:
        xp = jets.namespace(q_jet)
        partial = xp.broadcast_to(flap_map, (q_jet.shape[1],) + flap_map.shape)
        return RootFlapMotion(jets.contract("obi,mi->obm", q_jet, flap_map), partial)


@dataclass(frozen=True)
class GimbalRootFlap:
    """beta_G(m) = beta_1c cos psi_m + beta_1s sin psi_m (module docstring), the tilt at the layout indices
    ``cosine_index`` and ``sine_index``, the rotor azimuth perturbation at ``azimuth_index``."""

    cosine_index: int
    sine_index: int
    azimuth_index: int

    def motion(self, flap_map, q_jet, azimuth) -> RootFlapMotion:
        xp = jets.namespace(q_jet, azimuth)
        sine, cosine = jets.sine_cosine(azimuth)  # (3, B, Nb)
        tilt_cosine = q_jet[..., self.cosine_index][..., None]  # (3, B, 1)
        tilt_sine = q_jet[..., self.sine_index][..., None]
        angle = jets.multiply(tilt_cosine, cosine) + jets.multiply(tilt_sine, sine)
        n = q_jet.shape[-1]
        columns = np.zeros((3, n))
        columns[0, self.cosine_index] = columns[1, self.sine_index] = columns[2, self.azimuth_index] = 1.0
        slope = -tilt_cosine[0] * sine[0] + tilt_sine[0] * cosine[0]  # dbeta_G(m)/dpsi_m (B, Nb)
        partial = (cosine[0][..., None] * columns[0] + sine[0][..., None] * columns[1]
                   + slope[..., None] * columns[2])
        return RootFlapMotion(angle, xp.asarray(partial))


class Hub(Protocol):
    """One hub type (module docstring): its coordinates, its root flap and its springs."""

    hub_type: HubType
    blade_count: int

    def coordinates(self) -> tuple[Dof, ...]:
        """The hub's own generalised coordinates, in layout order."""

    def root_flap(self, layout: DofLayout) -> RootFlap:
        """The component that gives the blades' root flap (``RootFlap``)."""

    def root_flap_map(self, layout: DofLayout) -> np.ndarray:
        """G (N_b, n) of ``ConstantRootFlap``: beta_G(m) = G[m] @ q (without precone); zeros for a hub whose root
        flap depends on the azimuth (its ``root_flap`` does not read it)."""

    def root_flap_gram(self, layout: DofLayout) -> np.ndarray:
        """W (n, n) with sum_m beta_G(m)^2 = q^T W q averaged over a revolution: the root flap's share of the rotor's
        flap kinetic energy I_b Omega^2 q^T W q, which names the modes (``sim.solvers.mode_labels``)."""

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

    def root_flap(self, layout: DofLayout) -> RootFlap:
        return ConstantRootFlap()

    def root_flap_map(self, layout: DofLayout) -> np.ndarray:
        flap_map = np.zeros((self.blade_count, layout.count))
        flap_map[:, layout.index("teeter")] = self.teeter_sign()
        return flap_map

    def root_flap_gram(self, layout: DofLayout) -> np.ndarray:
        flap_map = self.root_flap_map(layout)
        return flap_map.T @ flap_map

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

    def root_flap(self, layout: DofLayout) -> RootFlap:
        return ConstantRootFlap()

    def root_flap_map(self, layout: DofLayout) -> np.ndarray:
        return np.zeros((self.blade_count, layout.count))

    def root_flap_gram(self, layout: DofLayout) -> np.ndarray:
        return np.zeros((layout.count, layout.count))

    def springs(self, layout: DofLayout, blade_flap_inertia: float) -> HubSprings:
        n = layout.count
        return HubSprings(np.zeros((n, n)), np.zeros((n, n)))


@dataclass(frozen=True)
class GimbalSpring:
    """Gimbal spring [N m/rad] and damper [N m s/rad] on each of the two tilt coordinates."""

    stiffness: float
    damping: float


def gimbal_spring(rotor: RotorParameters, blade_second_moment: float) -> GimbalSpring:
    """The in-vacuo gimbal frequency nu_G = ``gimbal_frequency_per_rev`` in the rotating frame (the tilt of the
    disk as each blade sees it) needs the spring K_G = (N_b / 2) (nu_G^2 - 1) I_b Omega^2 on each tilt coordinate:
    the blades of a disk tilted by beta_1c cos psi + beta_1s sin psi give, summed over N_b >= 3 blades at equal
    spacing, (N_b I_b / 2)(beta_1c'' + 2 Omega beta_1s') + K_G beta_1c = 0 and (N_b I_b / 2)(beta_1s'' - 2 Omega
    beta_1c') + K_G beta_1s = 0 (the centrifugal stiffness of the blades supplies the 1/rev), with the non-rotating
    frequencies (nu_G -/+ 1) Omega; the damper C_G = 2 zeta_G nu_G Omega (N_b / 2) I_b."""
    omega = rotor.rotational_speed
    nu = rotor.gimbal_frequency_per_rev
    inertia = 0.5 * rotor.blade_count * blade_second_moment
    return GimbalSpring((nu**2 - 1.0) * inertia * omega**2, 2.0 * rotor.gimbal_damping_ratio * nu * omega * inertia)


@dataclass(frozen=True)
class GimballedHub:
    """Three or more blades on a yoke tilting on a gimbal: beta_G(m) = beta_1c cos psi_m + beta_1s sin psi_m, the
    spring of ``gimbal_spring`` (module docstring). The yoke's own inertia is neglected (the blades carry the tilt's
    inertia)."""

    rotor: RotorParameters
    hub_type: HubType = HubType.GIMBALLED

    def __post_init__(self):
        if self.rotor.blade_count < 3:
            raise WhirlflutterError(f"a gimballed hub carries three or more blades, not {self.rotor.blade_count}: with "
                                    "two blades the disk's tilt about the axis across the blades has no inertia; set "
                                    "rotor.hub = \"teetering\"")

    @property
    def blade_count(self) -> int:
        return self.rotor.blade_count

    def coordinates(self) -> tuple[Dof, ...]:
        return (Dof("gimbal_cosine", r"$\beta_{1c}$", "rad", DofKind.GIMBAL),
                Dof("gimbal_sine", r"$\beta_{1s}$", "rad", DofKind.GIMBAL))

    def _tilt_indices(self, layout: DofLayout) -> list[int]:
        """Layout indices of beta_1c and beta_1s."""
        return [layout.index(dof.name) for dof in self.coordinates()]

    def root_flap(self, layout: DofLayout) -> RootFlap:
        return GimbalRootFlap(*self._tilt_indices(layout), layout.index("rotor_azimuth"))

    def root_flap_map(self, layout: DofLayout) -> np.ndarray:
        return np.zeros((self.blade_count, layout.count))

    def root_flap_gram(self, layout: DofLayout) -> np.ndarray:
        """sum_m (beta_1c cos psi_m + beta_1s sin psi_m)^2 = (N_b / 2)(beta_1c^2 + beta_1s^2) for N_b >= 3 blades at
        equal spacing, at every azimuth."""
        gram = np.zeros((layout.count, layout.count))
        tilt = self._tilt_indices(layout)
        gram[tilt, tilt] = 0.5 * self.blade_count
        return gram

    def springs(self, layout: DofLayout, blade_flap_inertia: float) -> HubSprings:
        n = layout.count
        spring = gimbal_spring(self.rotor, blade_flap_inertia)
        stiffness, damping = np.zeros((n, n)), np.zeros((n, n))
        tilt = self._tilt_indices(layout)
        stiffness[tilt, tilt] = spring.stiffness
        damping[tilt, tilt] = spring.damping
        return HubSprings(stiffness, damping)


_HUBS = {HubType.TEETERING: TeeteringHub, HubType.HINGELESS: HingelessHub, HubType.GIMBALLED: GimballedHub}


def build_hub(rotor: RotorParameters) -> Hub:
    """The hub of ``rotor.hub``."""
    return _HUBS[rotor.hub](rotor)
