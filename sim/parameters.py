"""System parameters: frozen dataclasses, SI units inside.

Every field carries a ``Spec`` in its metadata: the quantity kind (for unit conversion, ``None`` for pure numbers),
and the physical check applied when loading (positive, non-negative, a fraction ...). ``sim.config`` reads TOML
into these classes; nothing here knows about files.

Sign and frame conventions are in ``sim.system.frames``; the degrees of freedom in ``sim.system.dofs``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, fields
from enum import Enum

import numpy as np


class Check(Enum):
    """Physical admissibility checks applied to a loaded value."""

    ANY = "any finite value"
    POSITIVE = "a positive value"
    NON_NEGATIVE = "a non-negative value"
    FRACTION = "a value in [0, 1)"
    UNIT_INTERVAL = "a value in [0, 1]"


@dataclass(frozen=True)
class Spec:
    """How a field is read: quantity kind for units (None: a plain number), and its check."""

    kind: str | None
    check: Check = Check.ANY
    angle: bool = False


def spec(kind: str | None = None, check: Check = Check.ANY, angle: bool = False):
    return field(metadata={"spec": Spec(kind, check, angle)})


class HubType(Enum):
    """How the blades are attached to the shaft.

    TEETERING: two blades on one teeter hinge, beta_G(m) = beta_T (-1)^m (paper eq 2/21).
    HINGELESS: each blade has its own flap spring (used for rotors with three or more blades, where the equations
    become constant-coefficient in the multiblade frame).
    GIMBALLED: three or more blades on a yoke tilting on a gimbal, beta_G(m) = beta_1c cos psi_m + beta_1s sin psi_m
    (``sim.system.hubs.GimballedHub``).
    """

    TEETERING = "teetering"
    HINGELESS = "hingeless"
    GIMBALLED = "gimballed"


class MachCorrection(Enum):
    """Compressibility correction of the section lift slope (paper II.D: correction factors, no stall)."""

    NONE = "none"
    PRANDTL_GLAUERT = "prandtl_glauert"


COLLECTIVE_REFERENCE_RADIUS_FRACTION = 0.75  # r/R where the collective pitch is measured (both blade models, trim)


class TorsionRestraint(Enum):
    """What holds the elastic blade in torsion (``sim.structure.rotating_beam``).

    YOKE_FROM_ROOT: no control-system flexibility; the elastic torsion is clamped at the blade root (first station of
    the section table) and the yoke inboard of the pitch bearing twists with the table's GJ.
    CONTROL_SYSTEM_AT_PITCH_BEARING: the yoke inboard of the pitch bearing does not pitch (no elastic torsion there);
    the blade's torsion starts at the pitch bearing, tied to the rigid control input by the control-system
    (pitch-link) torsion spring ``elastic_blade.control_system_stiffness``.
    """

    YOKE_FROM_ROOT = "yoke_from_root"
    CONTROL_SYSTEM_AT_PITCH_BEARING = "control_system_at_pitch_bearing"


class InducedInflow(Enum):
    """Induced inflow model: none, or uniform momentum-theory inflow from the trim thrust (frozen in perturbation)."""

    NONE = "none"
    MOMENTUM = "momentum"


@dataclass(frozen=True, eq=False)
class SectionTable:
    """Blade properties at stations along the span (XV-15 deck format), already scaled, SI.

    Attributes are arrays over stations: ``radius_fraction`` r/R, ``mass_per_length`` [kg/m],
    ``flap_bending_stiffness``/``lag_bending_stiffness``/``torsional_stiffness`` [N m^2], ``twist`` [rad],
    ``quarter_chord_aft_of_elastic_axis`` as a fraction of R, of the deck's own blade (not scaled: the elastic-blade
    model scales it with the chord).
    """

    radius_fraction: np.ndarray
    mass_per_length: np.ndarray
    flap_bending_stiffness: np.ndarray
    lag_bending_stiffness: np.ndarray
    torsional_stiffness: np.ndarray
    twist: np.ndarray
    quarter_chord_aft_of_elastic_axis: np.ndarray

    def interpolate(self, name: str, radius_fraction: np.ndarray) -> np.ndarray:
        """Linear interpolation of one property at ``radius_fraction`` (r/R)."""
        return np.interp(radius_fraction, self.radius_fraction, getattr(self, name))


@dataclass(frozen=True)
class RotorParameters:
    """Rotor (paper Table 1) and hub."""

    blade_count: int = spec(None, Check.POSITIVE)
    hub: HubType = spec()
    radius: float = spec("length", Check.POSITIVE)
    rotational_speed: float = spec("angular_speed", Check.POSITIVE)
    tip_speed: float = spec("speed", Check.POSITIVE)
    lock_number: float = spec(None, Check.POSITIVE)
    solidity: float = spec(None, Check.POSITIVE)
    tan_delta3: float = spec()
    precone_deg: float = spec()
    teeter_frequency_per_rev: float = spec(None, Check.POSITIVE)
    teeter_frequency_factor: float = spec(None, Check.POSITIVE)
    lag_frequency_factor: float = spec(None, Check.POSITIVE)
    """f_nu_zeta of the paper's Fig. 13: the rigid-blade lag table times it; the elastic blade's bending stiffnesses
    (flap and lag) times its square ("increasing the blade stiffnesses by a factor of f^2", paper V.B)."""
    teeter_damping_ratio: float = spec(None, Check.NON_NEGATIVE)
    gimbal_frequency_per_rev: float = spec(None, Check.POSITIVE)
    """nu_G: the in-vacuo gimbal frequency in the rotating frame [per rev] (``sim.system.hubs.gimbal_spring``); read
    only where ``hub`` is gimballed."""
    gimbal_damping_ratio: float = spec(None, Check.NON_NEGATIVE)
    hub_polar_inertia: float = spec("inertia", Check.NON_NEGATIVE)
    root_cutout: float = spec(None, Check.FRACTION)
    induced_inflow: InducedInflow = spec()

    @property
    def pitch_flap_coupling(self) -> float:
        """k_beta = -tan(delta3) (paper eq 36): theta -> theta + k_beta beta_G."""
        return -self.tan_delta3

    @property
    def precone(self) -> float:
        return math.radians(self.precone_deg)


@dataclass(frozen=True)
class BladeParameters:
    """Section data shared by both blade models."""

    section_table: SectionTable = spec()
    property_scale: float = spec(None, Check.POSITIVE)
    lift_curve_slope: float = spec(None, Check.POSITIVE)
    drag_coefficient: float = spec(None, Check.NON_NEGATIVE)
    structural_damping_ratio: float = spec(None, Check.NON_NEGATIVE)
    # chordwise offsets from the elastic axis, positive towards the leading edge, uniform along the span; used by the
    # elastic-blade model only (the rigid blades have no torsion)
    mass_centre_forward_of_elastic_axis: float = spec("length")
    tension_centre_forward_of_elastic_axis: float = spec("length")


@dataclass(frozen=True)
class ElasticBladeParameters:
    """Section and root data of the elastic-blade model that the section table does not give.

    ``pitch_bearing_radius_fraction``: r/R of the pitch bearing; the collective (and the pitch-flap coupling) pitch
    the blade outboard of it, the yoke inboard does not pitch. ``mass_radius_of_gyration`` k_m [m]: the chordwise mass
    moment per length about the elastic axis is I_c = m k_m^2. ``thicknesswise_mass_moment_fraction`` I_t / I_c
    (I_t = int zeta^2 dm through the thickness). ``axial_stiffness`` EA [N], uniform. ``section_table_chord`` [m]: the
    chord of the blade the section table describes; its chordwise offsets (the quarter chord) are scaled by
    ``SystemParameters.blade_chord`` / this chord. ``torsion_restraint``: what holds the blade in torsion
    (``TorsionRestraint``); ``control_system_stiffness`` K_c [N m/rad] of the control-system spring at the pitch
    bearing, used with ``TorsionRestraint.CONTROL_SYSTEM_AT_PITCH_BEARING`` only.
    """

    pitch_bearing_radius_fraction: float = spec(None, Check.FRACTION)
    mass_radius_of_gyration: float = spec("length", Check.POSITIVE)
    thicknesswise_mass_moment_fraction: float = spec(None, Check.UNIT_INTERVAL)
    axial_stiffness: float = spec("axial_stiffness", Check.POSITIVE)
    section_table_chord: float = spec("length", Check.POSITIVE)
    torsion_restraint: TorsionRestraint = spec()
    control_system_stiffness: float = spec("rotational_stiffness", Check.POSITIVE)

    @property
    def has_control_system_spring(self) -> bool:
        """True when the control-system spring at the pitch bearing holds the torsion (the yoke does not pitch)."""
        return self.torsion_restraint is TorsionRestraint.CONTROL_SYSTEM_AT_PITCH_BEARING


@dataclass(frozen=True)
class RigidBladeParameters:
    """The rigid-blade model of the paper's Refs. 21-22: hinge springs and a prescribed lag frequency table."""

    hinge_offset: float = spec("length", Check.NON_NEGATIVE)
    coning_frequency_per_rev: float = spec(None, Check.POSITIVE)
    lag_table_collective_deg: tuple[float, ...] = spec()
    lag_table_frequency_per_rev: tuple[float, ...] = spec()
    flap_damping_ratio: float = spec(None, Check.NON_NEGATIVE)
    lag_damping_ratio: float = spec(None, Check.NON_NEGATIVE)


@dataclass(frozen=True)
class WingParameters:
    """Cantilever wing (paper Table 1 for span, chord and stiffnesses; the rest are assumptions)."""

    semispan: float = spec("length", Check.POSITIVE)
    chord: float = spec("length", Check.POSITIVE)
    beam_bending_stiffness: float = spec("bending_stiffness", Check.POSITIVE)
    chord_bending_stiffness: float = spec("bending_stiffness", Check.POSITIVE)
    torsional_stiffness: float = spec("bending_stiffness", Check.POSITIVE)
    axial_stiffness: float = spec("axial_stiffness", Check.POSITIVE)
    beam_stiffness_factor: float = spec(None, Check.POSITIVE)
    chord_stiffness_factor: float = spec(None, Check.POSITIVE)
    torsion_stiffness_factor: float = spec(None, Check.POSITIVE)
    mass_per_length: float = spec("mass_per_length", Check.POSITIVE)
    torsional_inertia_per_length: float = spec("inertia_per_length", Check.POSITIVE)
    structural_loss_factor: float = spec(None, Check.NON_NEGATIVE)
    aerodynamics: bool = spec()
    lift_curve_slope: float = spec(None, Check.POSITIVE)
    aerodynamic_centre_forward_of_elastic_axis: float = spec("length")


@dataclass(frozen=True)
class PylonParameters:
    """Rigid pylon (nacelle) at the wing tip; the hub sits ``mast_height`` ahead of the wing elastic axis."""

    mast_height: float = spec("length", Check.POSITIVE)
    mass: float = spec("mass", Check.POSITIVE)
    centre_of_mass_forward_of_elastic_axis: float = spec("length")
    roll_inertia: float = spec("inertia", Check.POSITIVE)
    pitch_inertia: float = spec("inertia", Check.POSITIVE)
    yaw_inertia: float = spec("inertia", Check.POSITIVE)


@dataclass(frozen=True)
class AirParameters:
    """Free stream: density follows from the Lock number (see ``SystemParameters.air_density``)."""

    speed_of_sound: float = spec("speed", Check.POSITIVE)
    mach_correction: MachCorrection = spec()
    mach_limit: float = spec(None, Check.FRACTION)


@dataclass(frozen=True)
class SystemParameters:
    """The whole proprotor/pylon/wing system."""

    name: str
    rotor: RotorParameters
    blade: BladeParameters
    elastic_blade: ElasticBladeParameters
    rigid_blade: RigidBladeParameters
    wing: WingParameters
    pylon: PylonParameters
    air: AirParameters

    @property
    def blade_chord(self) -> float:
        """c = sigma pi R / N_b [m] (solidity of Table 1)."""
        return self.rotor.solidity * math.pi * self.rotor.radius / self.rotor.blade_count

    @property
    def blade_mass(self) -> float:
        """m_b = integral of m dr over the section table [kg] (scaled)."""
        table = self.blade.section_table
        return float(np.trapezoid(table.mass_per_length, table.radius_fraction * self.rotor.radius))

    @property
    def blade_flap_inertia(self) -> float:
        """I_beta = integral of m r^2 dr from the rotor centre to the tip [kg m^2] (section table, scaled)."""
        table = self.blade.section_table
        radius = table.radius_fraction * self.rotor.radius
        return float(np.trapezoid(table.mass_per_length * radius**2, radius))

    @property
    def air_density(self) -> float:
        """rho = gamma I_beta / (a c R^4) [kg/m^3], so that the Lock number of Table 1 holds exactly."""
        rotor = self.rotor
        return (
            rotor.lock_number
            * self.blade_flap_inertia
            / (self.blade.lift_curve_slope * self.blade_chord * rotor.radius**4)
        )

    def flight_speed(self, inflow_ratio: float) -> float:
        """V = lambda Omega R [m/s]: inflow ratio lambda = V / (Omega R) (paper IV)."""
        return inflow_ratio * self.rotor.rotational_speed * self.rotor.radius


def parameter_fields(cls) -> list:
    """The dataclass fields of a parameter group, in declaration order."""
    return list(fields(cls))
