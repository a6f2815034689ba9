"""Quasi-steady strip aerodynamics of a section, in the section (deformed) frame (paper II.D).

The air velocity relative to the section is resolved in the section frame: ``chordwise_air_velocity`` w_y (along the
chord towards the leading edge; negative in normal operation, the air flows from leading to trailing edge) and
``normal_air_velocity`` w_z (normal to the chord, positive from the lower surface). Because the velocities are taken
in the deformed section frame, the large inflow angle of high-inflow flight (lambda up to 1.6) never appears: only the
section angle of attack alpha = atan2(w_z, -w_y), which is small, enters. No small-angle approximation is made.

Circulatory (per unit span, section frame), with U^2 = w_y^2 + w_z^2:
    lift  L = 1/2 rho U^2 c a_M alpha, perpendicular to the relative wind,   a_M = a / sqrt(1 - M^2)
    drag  D = 1/2 rho U^2 c c_d0, along the relative wind
    F = 1/2 rho U c [a_M alpha (0, w_z, -w_y) + c_d0 (0, w_y, w_z)]
Non-circulatory (apparent mass and pitch rate, thin-aerofoil theory, e.g. Johnson, Helicopter Theory 10.3):
    F_z += pi rho b^2 (U omega_x - a_z),  b = c / 2
with a_z the normal acceleration of the section (pitch axis at mid-chord) and omega_x its pitch rate.
Mach correction: Prandtl-Glauert on the lift slope with M = U / speed of sound held at ``mach_limit`` above it.
Stall is not modelled (paper).

Two theories with the interface of ``sim.aerodynamics.section_kinematics`` (``section_loads(SectionKinematics)``):

``QuasiSteadyStrip`` (the rigid-blade comparison model of Refs. 21-22): the circulatory loads above from the air
velocity at the reference axis, the non-circulatory normal force with the inertial normal acceleration and pitch rate;
no pitching moment (rigid blades have no torsion). At a coned steady state it carries a small steady apparent-mass
load (tests/sim/test_rotor_thrust_bemt.py, xfail), left as calibrated.

``QuasiSteadyThinAerofoil`` (sections with a torsion degree of freedom, the elastic-blade model): the section
velocities are those of the elastic axis (e.a.), the aerodynamic centre (quarter chord) lies a distance e ahead of it
and the pitch axis is the e.a., at a b from mid-chord (a = (e - c/4) / b, positive aft). Quasi-steady thin-aerofoil
theory (Theodorsen's function C = 1; Bisplinghoff, Ashley & Halfman, Aeroelasticity, 5-6; Johnson, Helicopter Theory
10.3) with alpha the pitch and h the plunge (down):
    circulatory: angle of attack from the normal air velocity at the three-quarter chord, w_z + (c/2 - e) omega_x,
                 the lift (and drag) acting at the quarter chord: moment about the e.a. M = e F_z,circ (c_m,ac = 0)
    non-circulatory: L_nc = pi rho b^2 (hddot + U alphadot - b a alphaddot),
                     M_nc = pi rho b^2 (b a hddot - U b (1/2 - a) alphadot - b^2 (1/8 + a^2) alphaddot)
                     with hddot and alphadot taken in the blade frame (relative to the air, which is steady there in
                     steady rotation), so that a coned or bent blade in steady rotation carries no apparent-mass load.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from sim.aerodynamics.section_kinematics import SectionKinematics, SectionLoads
from sim.system.jets import namespace
from sim.parameters import MachCorrection


@dataclass(frozen=True)
class SectionAerodynamics:
    """Constant section data shared by the quasi-steady theories: density [kg/m^3], chord [m], lift slope [1/rad],
    c_d0, compressibility."""

    density: float
    chord: float
    lift_curve_slope: float
    drag_coefficient: float
    speed_of_sound: float
    mach_correction: MachCorrection
    mach_limit: float

    def compressibility_factor(self, speed: np.ndarray) -> np.ndarray:
        """1 / sqrt(1 - M^2) (Prandtl-Glauert), M limited to ``mach_limit``; 1 without correction."""
        xp = namespace(speed)
        if self.mach_correction is MachCorrection.NONE:
            return xp.ones_like(speed)
        mach = xp.minimum(speed / self.speed_of_sound, self.mach_limit)
        return 1.0 / xp.sqrt(1.0 - mach * mach)

    def _circulatory(self, w_y: np.ndarray, w_z: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Speed U and the circulatory chordwise and normal forces per unit span (lift and drag, module docstring)."""
        xp = namespace(w_y, w_z)
        speed = xp.sqrt(w_y * w_y + w_z * w_z)
        angle_of_attack = xp.arctan2(w_z, -w_y)
        lift_slope = self.lift_curve_slope * self.compressibility_factor(speed)
        half_rho_u_c = 0.5 * self.density * speed * self.chord
        lift_coefficient = lift_slope * angle_of_attack
        force_y = half_rho_u_c * (lift_coefficient * w_z + self.drag_coefficient * w_y)
        force_z = half_rho_u_c * (-lift_coefficient * w_y + self.drag_coefficient * w_z)
        return speed, force_y, force_z


@dataclass(frozen=True)
class QuasiSteadyStrip(SectionAerodynamics):
    """Lift and drag at the reference axis, apparent mass with the inertial normal acceleration and pitch rate, no
    pitching moment (module docstring; the rigid-blade model's theory)."""

    def section_loads(self, section: SectionKinematics) -> SectionLoads:
        speed, force_y, force_z = self._circulatory(section.chordwise_air_velocity, section.normal_air_velocity)
        semichord = 0.5 * self.chord
        force_z = force_z + np.pi * self.density * semichord**2 * (
            speed * section.pitch_rate - section.normal_acceleration)
        return SectionLoads(force_y, force_z, None)


@dataclass(frozen=True)
class QuasiSteadyThinAerofoil(SectionAerodynamics):
    """Quasi-steady thin-aerofoil theory about the elastic axis (module docstring; the elastic-blade model's theory).

    ``pitch_rate`` (inertial) moves the three-quarter chord point; the non-circulatory terms take the plunge
    acceleration relative to the air and the pitch rate and acceleration relative to the blade frame, in which the
    relative air velocity is steady in steady rotation, so that a coned or bent blade in steady rotation carries no
    apparent-mass load."""

    def section_loads(self, section: SectionKinematics) -> SectionLoads:
        offset = section.aerodynamic_centre_forward_of_axis
        semichord = 0.5 * self.chord
        three_quarter_chord = section.normal_air_velocity + (semichord - offset) * section.pitch_rate
        speed, force_y, circulatory_z = self._circulatory(section.chordwise_air_velocity, three_quarter_chord)
        a = (offset - 0.25 * self.chord) / semichord  # pitch axis aft of mid-chord in semichords
        apparent = np.pi * self.density * semichord**2
        plunge_acceleration = -section.normal_acceleration_relative_to_air
        rate, acceleration = section.pitch_rate_relative_to_blade, section.pitch_acceleration_relative_to_blade
        force_z = circulatory_z + apparent * (plunge_acceleration + speed * rate - semichord * a * acceleration)
        moment = offset * circulatory_z + apparent * semichord * (
            a * plunge_acceleration - speed * (0.5 - a) * rate - semichord * (0.125 + a * a) * acceleration
        )
        return SectionLoads(force_y, force_z, moment)
