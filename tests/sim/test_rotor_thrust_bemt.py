"""Rotor thrust and torque of both blade models in hover and axial flight (propeller, windmill) against blade-element
theory and blade-element momentum theory (BEMT) implemented here, independently of ``sim.aerodynamics.quasi_steady``.

The reference reads only the parameters: radius, rotor speed, blade count, chord (solidity), lift slope a, c_d0,
root cut-out, twist table, air density, speed of sound, Mach limit. Section model (the one documented in
``sim.aerodynamics.quasi_steady``; Leishman, Principles of Helicopter Aerodynamics, 2nd ed., ch. 3, with the exact inflow angle):

    U_T = Omega r,  U_P = V + v,  U^2 = U_T^2 + U_P^2,  phi = atan2(U_P, U_T),  alpha = theta(r) - phi
    L' = 1/2 rho U^2 c a_M alpha,  a_M = a / sqrt(1 - M^2) (Prandtl-Glauert, M = U / a_sound held at the limit)
    D' = 1/2 rho U^2 c c_d0
    dT/dr = N_b (L' cos phi - D' sin phi),  dQ_req/dr = N_b r (L' sin phi + D' cos phi)

theta(r) = theta_0.75 + twist(r) - twist(0.75 R). The models' torque is the aerodynamic torque in the direction of
rotation (positive drives the rotor): Q_model = -Q_req. V is the flight speed lambda Omega R, v the induced velocity
(positive speeds up the flow through the disk). Without the Mach correction hover thrust would differ by ~6 %, so
the reference applies it.

Radial quadrature. The models integrate the strip loads with a 12-point Gauss-Legendre rule over [root cut-out, R]
(``AERODYNAMIC_STATIONS``); the deck twist is piecewise linear (kinks every 0.02 R), which that rule integrates with
an error equivalent to a collective offset of ~ -0.04 deg (measured: -0.035 deg hover, -0.042 deg propeller, -0.046
deg windmill), i.e. -0.7 % hover thrust and -33 % of the small windmill thrust. The physics tests below therefore
evaluate the reference on the same rule (so that they isolate the physics), and
``test_strip_integral_equals_the_converged_quadrature`` states the quadrature error against a converged integral
(8 Gauss points on every deck interval); it is an expected failure until the rule is refined.

Windmill quantities are small differences of large blade loads, so differences are also given as an equivalent
collective: delta_theta = delta_T / (dT/dtheta) or delta_Q / (dQ/dtheta).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

import numpy as np
import pytest
from scipy.optimize import brentq

from sim.config import load_config
from sim.system.models import build_model
from sim.system.operating_point import OperatingPoint
from sim.system.system_parts import AERODYNAMIC_STATIONS
from sim.solvers.trim import trim_windmill

MODELS = ("rigid", "elastic")
AZIMUTH_SAMPLES = 8  # loads averaged over one revolution (a two-bladed rotor can carry 2/rev content)


# ------------------------------------------------------------------------------------------ reference theory
@dataclass(frozen=True)
class Rotor:
    """What the reference reads from the parameters (SI)."""

    radius: float
    omega: float
    blades: int
    chord: float
    lift_slope: float
    drag_coefficient: float
    root_cutout: float
    density: float
    speed_of_sound: float
    mach_limit: float
    twist_fraction: np.ndarray  # deck stations r/R
    twist: np.ndarray  # deck twist [rad]

    @classmethod
    def of(cls, parameters) -> "Rotor":
        rotor, table = parameters.rotor, parameters.blade.section_table
        chord = rotor.solidity * math.pi * rotor.radius / rotor.blade_count
        return cls(rotor.radius, rotor.rotational_speed, rotor.blade_count, chord, parameters.blade.lift_curve_slope,
                   parameters.blade.drag_coefficient, rotor.root_cutout, parameters.air_density,
                   parameters.air.speed_of_sound, parameters.air.mach_limit, np.asarray(table.radius_fraction),
                   np.asarray(table.twist))

    @property
    def disk_area(self) -> float:
        return math.pi * self.radius**2

    def speed(self, inflow_ratio: float) -> float:
        return inflow_ratio * self.omega * self.radius


@dataclass(frozen=True)
class Stations:
    radius: np.ndarray  # [m]
    weight: np.ndarray  # [m]
    twist: np.ndarray  # twist(r) - twist(0.75 R) [rad]


def stations(rotor: Rotor, rule: str) -> Stations:
    """Radial quadrature over [cut-out, R]: ``"model"`` the models' rule (Gauss-Legendre, AERODYNAMIC_STATIONS
    points), ``"converged"`` 8 Gauss points on every interval between deck stations (exact for the linear twist)."""
    start = rotor.root_cutout
    if rule == "model":
        points, weights = np.polynomial.legendre.leggauss(AERODYNAMIC_STATIONS)
        x = start + 0.5 * (points + 1.0) * (1.0 - start)
        w = 0.5 * weights * (1.0 - start)
    else:
        inner = rotor.twist_fraction[(rotor.twist_fraction > start) & (rotor.twist_fraction < 1.0)]
        edges = np.unique(np.concatenate([[start], inner, [1.0]]))
        points, weights = np.polynomial.legendre.leggauss(8)
        half = 0.5 * np.diff(edges)[:, None]
        x = (0.5 * (edges[:-1, None] + edges[1:, None]) + half * points).ravel()
        w = (half * weights).ravel()
    twist = np.interp(x, rotor.twist_fraction, rotor.twist) - np.interp(0.75, rotor.twist_fraction, rotor.twist)
    return Stations(x * rotor.radius, w * rotor.radius, twist)


def section_loads(rotor: Rotor, radius, pitch, through_flow, *, small_angle=False, mach=True, drag=True):
    """(dT/dr, dQ_req/dr) of all blades at ``radius`` for the local pitch and through-flow U_P = V + v [m/s]."""
    tangential = rotor.omega * radius
    if small_angle:  # Leishman ch. 3: U ~ U_T, phi ~ U_P / U_T, cos phi ~ 1, sin phi ~ phi
        speed_sq, inflow_angle = tangential**2, through_flow / tangential
        cos_phi, sin_phi = 1.0, inflow_angle
    else:
        speed_sq = tangential**2 + through_flow**2
        inflow_angle = np.arctan2(through_flow, tangential)
        cos_phi, sin_phi = np.cos(inflow_angle), np.sin(inflow_angle)
    slope = rotor.lift_slope
    if mach:
        mach_number = np.minimum(np.sqrt(speed_sq) / rotor.speed_of_sound, rotor.mach_limit)
        slope = slope / np.sqrt(1.0 - mach_number**2)
    lift = 0.5 * rotor.density * speed_sq * rotor.chord * slope * (pitch - inflow_angle)
    profile = 0.5 * rotor.density * speed_sq * rotor.chord * rotor.drag_coefficient if drag else 0.0
    thrust = rotor.blades * (lift * cos_phi - profile * sin_phi)
    torque = rotor.blades * radius * (lift * sin_phi + profile * cos_phi)
    return thrust, torque


def uniform_inflow_loads(rotor: Rotor, st: Stations, collective, speed, induced, elastic_twist=0.0):
    """Blade-element thrust [N] and aerodynamic torque in the direction of rotation [N m] for a uniform inflow."""
    thrust, torque = section_loads(rotor, st.radius, collective + st.twist + elastic_twist, speed + induced)
    return float(st.weight @ thrust), -float(st.weight @ torque)


def profile_power(rotor: Rotor, st: Stations, through_flow) -> float:
    """P_0 = N_b int 1/2 rho U^3 c c_d0 dr [W]."""
    speed = np.sqrt((rotor.omega * st.radius) ** 2 + np.asarray(through_flow) ** 2)
    return float(rotor.blades * st.weight @ (0.5 * rotor.density * speed**3 * rotor.chord * rotor.drag_coefficient))


def momentum_thrust(rotor: Rotor, speed: float, induced: float) -> float:
    """Uniform momentum theory on the whole disk (Leishman, ch. 2): T = 2 rho A (V + v) v, for a propeller (v > 0) and
    in the windmill brake state (-V/2 < v < 0); the uniform inflow solves T_blade(v) = T_momentum(v), a monotone
    equation in v > -V/2."""
    return 2.0 * rotor.density * rotor.disk_area * (speed + induced) * induced


def annular_bemt(rotor: Rotor, st: Stations, collective, speed, *, elastic_twist=0.0, **section_options):
    """Classical annular BEMT without tip loss (Leishman, ch. 3): in every annulus the blade-element thrust equals the
    momentum thrust dT = 4 pi rho r (V + v) v dr; solved by bisection for v(r) in (-V/2, Omega R) (f is monotone).
    Returns thrust [N], aerodynamic torque (direction of rotation) [N m] and v(r) [m/s]."""
    pitch = collective + st.twist + elastic_twist

    def mismatch(v):
        blade, _ = section_loads(rotor, st.radius, pitch, speed + v, **section_options)
        return 4.0 * math.pi * rotor.density * st.radius * (speed + v) * v - blade

    low = np.full_like(st.radius, -0.5 * speed)
    high = np.full_like(st.radius, rotor.omega * rotor.radius)
    f_low = mismatch(low)
    assert np.all(f_low < 0.0) and np.all(mismatch(high) > 0.0), "no momentum solution in some annulus"
    for _ in range(200):
        middle = 0.5 * (low + high)
        f_mid = mismatch(middle)
        left = f_mid < 0.0
        low, high = np.where(left, middle, low), np.where(left, high, middle)
        if np.max(high - low) < 1e-13 * rotor.omega * rotor.radius:
            break
    induced = 0.5 * (low + high)
    thrust, torque = section_loads(rotor, st.radius, pitch, speed + induced, **section_options)
    return float(st.weight @ thrust), -float(st.weight @ torque), induced


def uniform_momentum_reference(rotor: Rotor, st: Stations, collective, speed):
    """Blade-element loads with the uniform momentum inflow (the models' inflow model): (T, Q, v)."""

    def gap(v):
        return uniform_inflow_loads(rotor, st, collective, speed, v)[0] - momentum_thrust(rotor, speed, v)

    induced = brentq(gap, -0.5 * speed, 0.5 * rotor.omega * rotor.radius, xtol=1e-14, rtol=1e-15)
    thrust, torque = uniform_inflow_loads(rotor, st, collective, speed, induced)
    return thrust, torque, induced


# ------------------------------------------------------------------------------------------------ the models
@pytest.fixture(scope="module")
def parameters():
    return load_config().parameters


@pytest.fixture(scope="module")
def rotor(parameters):
    return Rotor.of(parameters)


@pytest.fixture(scope="module")
def models(parameters):
    return {name: build_model(parameters, name) for name in MODELS}


@pytest.fixture(scope="module")
def trims(models):
    return {(name, inflow): trim_windmill(models[name], inflow) for name in MODELS for inflow in (0.5, 0.8)}


def model_loads(model, operating_point: OperatingPoint, displacement=None, samples=AZIMUTH_SAMPLES):
    """Thrust and torque of ``model`` at ``operating_point`` averaged over one revolution (``samples`` azimuths) at a
    steady state (qdot = qddot = 0), and the largest deviation from the average (axisymmetry in axial flight)."""
    n = model.dimension
    point = model.with_operating_point(operating_point)
    zeros = np.zeros(n)
    q = zeros if displacement is None else np.asarray(displacement)
    omega = model.parameters.rotor.rotational_speed
    times = np.arange(samples) * 2.0 * math.pi / (omega * samples)
    loads = np.array([(lambda r: (r.thrust, r.torque))(point.rotor_loads(t, q, zeros, zeros)) for t in times])
    mean = loads.mean(axis=0)
    return float(mean[0]), float(mean[1]), float(np.max(np.abs(loads - mean)))


def model_uniform_momentum(model, rotor: Rotor, collective, speed):
    """The model's loads with its uniform momentum inflow, v = v(T_model) solved here: (T, Q, v). The iterations
    use one azimuth (the loads are axisymmetric in axial flight, checked by the blade-element test), the result the
    revolution average."""
    inflow_ratio = speed / (rotor.omega * rotor.radius)

    def thrust(v):
        return model_loads(model, OperatingPoint(inflow_ratio, collective, v), samples=1)[0]

    def gap(v):
        return thrust(v) - momentum_thrust(rotor, speed, v)

    induced = brentq(gap, -0.5 * speed, 0.5 * rotor.omega * rotor.radius, xtol=1e-13, rtol=1e-15)
    t, q, _ = model_loads(model, OperatingPoint(inflow_ratio, collective, induced))
    return t, q, induced


def collective_slopes(rotor, st, collective, speed, induced):
    """(dT/dtheta, dQ/dtheta) of the uniform-inflow reference [N/rad, N m/rad] (central difference, 1e-5 rad)."""
    h = 1e-5
    plus = uniform_inflow_loads(rotor, st, collective + h, speed, induced)
    minus = uniform_inflow_loads(rotor, st, collective - h, speed, induced)
    return (plus[0] - minus[0]) / (2 * h), (plus[1] - minus[1]) / (2 * h)


# Conditions of the blade-element comparisons: (label, inflow ratio, collective [deg] or the windmill trim)
CONDITIONS = (("hover", 0.0, 10.0), ("propeller", 0.5, 40.0), ("windmill", 0.8, None))


def _condition(rotor, st, trims, name, inflow, collective_deg):
    """Operating point of a condition: momentum inflow of the uniform reference, or the model's windmill trim."""
    speed = rotor.speed(inflow)
    if collective_deg is None:
        trim = trims[(name, inflow)]
        return trim.collective, speed, trim.induced_velocity
    collective = math.radians(collective_deg)
    return collective, speed, uniform_momentum_reference(rotor, st, collective, speed)[2]


# ------------------------------------------------------------------------------------------------------ tests
def test_reference_bemt_reproduces_the_closed_form_inflow(rotor):
    """Check of the reference itself. With small angles, no drag and no Mach correction, annular BEMT has the closed
    form (Leishman, Principles of Helicopter Aerodynamics, 2nd ed., ch. 3, BEMT in hover and climb):
        lambda(r) = sqrt((sigma a / 16 - lambda_c / 2)^2 + sigma a theta r / 8) - (sigma a / 16 - lambda_c / 2),
    lambda = (V + v) / (Omega R), r = y / R, sigma = N_b c / (pi R). The bisection solution equals it to 1e-10."""
    st = stations(rotor, "model")
    tip_speed = rotor.omega * rotor.radius
    sigma_a = rotor.blades * rotor.chord / (math.pi * rotor.radius) * rotor.lift_slope
    for climb_ratio, collective_deg in ((0.0, 10.0), (0.0, 15.0), (0.05, 15.0)):
        speed = climb_ratio * tip_speed
        theta = math.radians(collective_deg) + st.twist
        _, _, induced = annular_bemt(rotor, st, math.radians(collective_deg), speed,
                                     small_angle=True, mach=False, drag=False)
        half = sigma_a / 16.0 - climb_ratio / 2.0
        closed = np.sqrt(half**2 + sigma_a * theta * (st.radius / rotor.radius) / 8.0) - half
        assert np.allclose((speed + induced) / tip_speed, closed, rtol=1e-10, atol=0.0)


@pytest.mark.parametrize("name", MODELS)
@pytest.mark.parametrize("label, inflow, collective_deg", CONDITIONS)
def test_loads_equal_blade_element_theory_with_the_same_uniform_inflow(rotor, models, trims, name, label, inflow,
                                                                       collective_deg):
    """Both models at q = 0 (undeformed blades, wing and teeter at rest) with a uniform inflow v: thrust and torque
    equal blade-element theory with exact inflow angle, Prandtl-Glauert lift slope and profile drag (module
    docstring; Leishman ch. 3) on the same radial stations to 1e-9 (relative to T, to Q_req; windmill: to the
    collective slopes, equivalent collective < 1e-9 rad). Hover 10 deg, propeller lambda = 0.5 at 40 deg (momentum
    inflow of the reference), windmill at the lambda = 0.8 trim's collective and inflow. In axial flight the loads do
    not vary around the revolution (deviation < 1e-9 of the loads)."""
    st = stations(rotor, "model")
    collective, speed, induced = _condition(rotor, st, trims, name, inflow, collective_deg)
    thrust, torque, deviation = model_loads(models[name], OperatingPoint(inflow, collective, induced))
    ref_thrust, ref_torque = uniform_inflow_loads(rotor, st, collective, speed, induced)
    dt_dtheta, dq_dtheta = collective_slopes(rotor, st, collective, speed, induced)
    assert abs(thrust - ref_thrust) < 1e-9 * abs(dt_dtheta)
    assert abs(torque - ref_torque) < 1e-9 * abs(dq_dtheta)
    if label != "windmill":
        assert thrust == pytest.approx(ref_thrust, rel=1e-9) and torque == pytest.approx(ref_torque, rel=1e-9)
    assert deviation < 1e-9 * (abs(dt_dtheta) + abs(dq_dtheta))


@pytest.mark.parametrize("name", MODELS)
@pytest.mark.parametrize("label, inflow, collective_deg", CONDITIONS)
def test_power_is_induced_plus_profile_power(rotor, models, trims, name, label, inflow, collective_deg):
    """Energy balance of the blade elements (exact, element by element, for exact inflow angles): with
    U_T = U cos phi, U_P = U sin phi, Omega dQ_req = U_P dT + D' U dr, so that for a uniform inflow
        P = Omega Q_req = (V + v) T + P_0,   P_0 = N_b int 1/2 rho U^3 c c_d0 dr
    (Leishman ch. 3: induced plus profile power). P_0 integrates smoothly (no twist in it) and is taken from the
    converged quadrature; the models' (V + v) T + P_0 equals their Omega Q_req to 1e-6 of P_0 + |(V + v) T|. This
    holds whatever the radial rule, so it checks the torque against the thrust independently of the twist
    quadrature."""
    st = stations(rotor, "model")
    collective, speed, induced = _condition(rotor, st, trims, name, inflow, collective_deg)
    thrust, torque, _ = model_loads(models[name], OperatingPoint(inflow, collective, induced))
    converged = stations(rotor, "converged")
    p0 = profile_power(rotor, converged, speed + induced)
    power = -rotor.omega * torque
    assert abs(power - ((speed + induced) * thrust + p0)) < 1e-6 * (p0 + abs((speed + induced) * thrust))


@pytest.mark.xfail(strict=True, reason=(
    "models' radial quadrature: 12 Gauss-Legendre points over [0.12 R, R] on the piecewise-linear deck twist "
    "integrate the strip loads with an error equivalent to a collective offset of -0.035 deg (hover, -0.69 % thrust, "
    "+0.57 % torque), -0.042 deg (propeller lambda 0.5, -0.91 % thrust) and -0.046 deg (windmill lambda 0.8: thrust "
    "-1008 N against -755 N converged); correcting it changes the rigid calibration, which is kept for now"))
@pytest.mark.parametrize("name", MODELS)
@pytest.mark.parametrize("label, inflow, collective_deg", CONDITIONS)
def test_strip_integral_equals_the_converged_quadrature(rotor, models, trims, name, label, inflow, collective_deg):
    """The models' strip integral against blade-element theory with the same uniform inflow on a converged
    quadrature (8 Gauss points on every deck interval: exact for the piecewise-linear twist, converged to 1e-6 in
    hover): within 0.5 % of thrust and torque in hover and propeller, and within an equivalent collective of 0.005 deg
    in windmill (where the thrust is a small difference of large blade loads)."""
    st = stations(rotor, "converged")
    collective, speed, induced = _condition(rotor, stations(rotor, "model"), trims, name, inflow, collective_deg)
    thrust, torque, _ = model_loads(models[name], OperatingPoint(inflow, collective, induced))
    ref_thrust, ref_torque = uniform_inflow_loads(rotor, st, collective, speed, induced)
    dt_dtheta, dq_dtheta = collective_slopes(rotor, st, collective, speed, induced)
    if label != "windmill":
        assert thrust == pytest.approx(ref_thrust, rel=5e-3) and torque == pytest.approx(ref_torque, rel=5e-3)
    tolerance = math.radians(0.005)
    assert abs(thrust - ref_thrust) < tolerance * abs(dt_dtheta)
    assert abs(torque - ref_torque) < tolerance * abs(dq_dtheta)


@pytest.mark.parametrize("name", MODELS)
@pytest.mark.parametrize("collective_deg", [10.0, 15.0])
def test_hover_uniform_momentum_inflow_against_annular_bemt(rotor, models, name, collective_deg):
    """Hover, q = 0. The models take one uniform induced velocity from momentum theory on the whole disk,
    T = 2 rho A v^2; classical BEMT (Leishman ch. 3, no tip loss) balances momentum annulus by annulus (v(r), zero
    inboard of the cut-out). Known differences (measured with this reference, XV-15 deck twist):
    - same collective: BEMT thrust +0.47 % (10 deg) / -0.44 % (15 deg) of the uniform one; torque +2.9 % / +0.5 %;
      the thrust bound here is 1 %, the torque bound (kappa - 1) + 1 % (see below);
    - same thrust (the model's collective adjusted): uniform inflow is the distribution of least induced power for a
      given thrust (Leishman ch. 2-3: induced power factor kappa = int v dT / (T v_h) >= 1, v_h = sqrt(T / (2 rho A))),
      and with the energy balance P = int (V + v) dT + P_0 of both, the BEMT power exceeds the model's by
      (kappa - 1) T v_h plus the difference of profile power (0.1-0.2 % of that excess, through U = sqrt(U_T^2 + v^2)):
      equal to 1 %. Measured kappa = 1.029 (10 deg) and 1.012 (15 deg)."""
    st = stations(rotor, "model")
    collective = math.radians(collective_deg)
    model = models[name]
    bemt_thrust, bemt_torque, bemt_induced = annular_bemt(rotor, st, collective, 0.0)
    thrust, torque, _ = model_uniform_momentum(model, rotor, collective, 0.0)
    hover_velocity = math.sqrt(bemt_thrust / (2.0 * rotor.density * rotor.disk_area))
    blade_thrust, _ = section_loads(rotor, st.radius, collective + st.twist, bemt_induced)
    kappa = float(st.weight @ (bemt_induced * blade_thrust)) / (bemt_thrust * hover_velocity)
    assert 1.0 < kappa < 1.05
    assert thrust == pytest.approx(bemt_thrust, rel=0.01)
    assert torque == pytest.approx(bemt_torque, rel=(kappa - 1.0) + 0.01)
    # equal thrust: the model's collective that gives the BEMT thrust with its uniform momentum inflow
    matched = brentq(lambda c: model_uniform_momentum(model, rotor, c, 0.0)[0] - bemt_thrust,
                     collective - math.radians(1.0), collective + math.radians(1.0), xtol=1e-12)
    matched_thrust, matched_torque, _ = model_uniform_momentum(model, rotor, matched, 0.0)
    assert matched_thrust == pytest.approx(bemt_thrust, rel=1e-9)
    excess = rotor.omega * (matched_torque - bemt_torque)  # P_BEMT - P_model [W]
    assert excess == pytest.approx((kappa - 1.0) * bemt_thrust * hover_velocity, rel=0.01)


@pytest.mark.parametrize("name", MODELS)
@pytest.mark.parametrize("inflow", [0.5, 0.8])
def test_windmill_trim_collective_gives_zero_bemt_torque(rotor, trims, name, inflow):
    """Windmill (autorotation) in axial flight: the trim's collective (zero rotor torque with uniform momentum
    inflow, at the trimmed blade state) is the collective at which annular BEMT (windmill brake state, v(r) < 0
    mostly) gives zero torque, and the BEMT thrust at that collective is the trim's thrust. The reference uses the
    undeformed blade with, for the elastic model, the trim's elastic torsion phi(r) added to the pitch (first order
    in the pitch); the bending slopes of the elastic trim and the rigid coning act to second order.
    Known differences, as equivalent collective (measured, lambda 0.5 / 0.8):
    - uniform vs annular inflow at the same blade state: zero-torque collective +0.010 / +0.013 deg; thrust
      +0.038 / +0.026 deg;
    - trimmed blade state vs undeformed blade (uniform inflow): rigid (coning 4e-3 rad) +0.003 / +0.004 deg;
      elastic (bending, tip flap ~0.05 m, tip lag ~ -0.06 m, and the steady non-circulatory load it brings)
      -0.023 / -0.013 deg.
    Bounds: their sums rounded up, 0.04 deg on the zero-torque collective and 0.06 deg on the thrust. Measured in
    total: rigid +0.013 / +0.017 deg (thrust +0.041 / +0.030 deg), elastic -0.013 / +0.001 deg (thrust +0.014 /
    +0.013 deg)."""
    trim = trims[(name, inflow)]
    st = stations(rotor, "model")
    speed = rotor.speed(inflow)
    elastic_twist = 0.0
    if name == "elastic":
        model = trim.model
        count = model.mode_count
        assert np.allclose(model._shared.station_radius, st.radius, rtol=1e-12)  # the same stations
        torsion = model.modal_basis.station_torsion  # (stations, modes)
        per_blade = [trim.displacement[[model.layout.index(f"mode_{k}_{m}") for k in range(1, count + 1)]]
                     for m in (1, 2)]
        elastic_twist = torsion @ per_blade[0]
        assert np.allclose(torsion @ per_blade[1], elastic_twist, atol=1e-12)  # both blades alike (axial flight)
    assert abs(trim.torque) < 1e-6 * abs(trim.thrust) * rotor.radius

    def bemt(c):
        return annular_bemt(rotor, st, c, speed, elastic_twist=elastic_twist)

    zero_torque = brentq(lambda c: bemt(c)[1], trim.collective - math.radians(1.0), trim.collective + math.radians(1.0),
                         xtol=1e-13)
    assert abs(math.degrees(zero_torque - trim.collective)) < 0.04
    h = 1e-5
    dt_dtheta = (bemt(trim.collective + h)[0] - bemt(trim.collective - h)[0]) / (2 * h)
    thrust_gap = (trim.thrust - bemt(trim.collective)[0]) / dt_dtheta
    assert abs(math.degrees(thrust_gap)) < 0.06
    # the windmill brake state: the inflow is slowed through the disk and stays within momentum theory's range
    _, _, induced = bemt(trim.collective)
    assert trim.induced_velocity < 0.0 and np.all(speed + 2.0 * induced > 0.0)


@pytest.mark.xfail(strict=True, reason=(
    "steady non-circulatory load at a coned (or bent) steady state: sim.aerodynamics.quasi_steady adds pi rho b^2 (U omega_x - a_z) "
    "with omega_x = Omega sin(beta) and a_z the centripetal acceleration projected on the section normal; in steady "
    "rotation the normal relative velocity is constant, so the apparent-mass load is zero (the term w_x omega_y of the "
    "spanwise flow is missing); correcting it changes the rigid calibration, which is kept for now"))
@pytest.mark.parametrize("label, inflow, collective_deg", [("hover", 0.0, 10.0), ("propeller", 0.5, 40.0),
                                                           ("windmill", 0.8, 47.46)])
def test_coned_rigid_rotor_steady_loads_are_strip_theory(rotor, models, label, inflow, collective_deg):
    """Rigid model with the coning coordinate beta = 0.05 rad held (steady, qdot = qddot = 0, hinges at the centre):
    in the coned blade frame U_T = Omega s cos(beta), U_P = (V + v) cos(beta) (the radial component (V + v)
    sin(beta) runs along the span and does not enter the strip), thrust N_b int cos(beta) (L' cos phi - D' sin phi) ds,
    torque -N_b int s cos(beta) (L' sin phi + D' cos phi) ds (blade-element theory of a coned blade; Johnson, Helicopter Theory). A steady
    state has no apparent-mass (non-circulatory) load: thin-aerofoil theory gives it from the rate of change of the
    section's normal velocity relative to the air (Theodorsen: h'' + U alpha'; Johnson, Helicopter Theory 10.3, as cited by sim.aerodynamics.quasi_steady), which is zero in steady
    rotation. Same stations as the model: equal to an equivalent collective of 1e-6 deg. (Measured: hover thrust
    +0.12 %, propeller +1.3 %, windmill 0.05 deg of collective.)"""
    st = stations(rotor, "model")
    model = models["rigid"]
    collective, speed = math.radians(collective_deg), rotor.speed(inflow)
    induced = {"hover": 12.0, "propeller": 5.0, "windmill": -0.06}[label]
    beta = 0.05
    q = np.zeros(model.dimension)
    q[model.layout.index("coning")] = beta
    thrust, torque, _ = model_loads(model, OperatingPoint(inflow, collective, induced), q)
    s = st.radius  # span from the hinge (at the centre) along the coned blade
    section_rotor = replace(rotor, omega=rotor.omega * math.cos(beta))  # U_T = Omega s cos(beta)
    blade_thrust, blade_torque = section_loads(section_rotor, s, collective + st.twist, (speed + induced) * math.cos(beta))
    ref_thrust = math.cos(beta) * float(st.weight @ blade_thrust)
    ref_torque = -math.cos(beta) * float(st.weight @ blade_torque)
    dt_dtheta, dq_dtheta = collective_slopes(rotor, st, collective, speed, induced)
    tolerance = math.radians(1e-6)
    assert abs(thrust - ref_thrust) < tolerance * abs(dt_dtheta)
    assert abs(torque - ref_torque) < tolerance * abs(dq_dtheta)
