"""Windmill trim in axial flight (paper III.A, III.B).

In axial flight the blade steady state of a rotor on a fixed hub is constant in the rotating frame, so the trim is a
static equilibrium of the same residual used everywhere else:

    R_i(t0, q*, 0, 0; theta_0.75) = 0   for the rotor coordinates i (teeter, coning, lag ...),
    R_psi(t0, q*, 0, 0; theta_0.75) = -Q_aero = 0   (windmill / autorotation: zero rotor torque),

solved by Newton for the rotor coordinates and the collective theta_0.75, with the wing undeformed ("wing motion is
not included in the trim analysis", paper III.A) and the rotor azimuth perturbation zero. The uniform induced
velocity follows momentum theory, T = 2 rho A (V + v_i) v_i, by fixed-point iteration on the trim thrust.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from sim.caveats import Caveat, CaveatKind
from sim.errors import TrimError
from sim.parameters import COLLECTIVE_REFERENCE_RADIUS_FRACTION, InducedInflow
from sim.system.operating_point import OperatingPoint

NEWTON_TOLERANCE = 1e-10  # on the increment of the scaled unknowns
MAX_NEWTON_ITERATIONS = 40


@dataclass(frozen=True, eq=False)
class TrimResult:
    """Windmill trim: the model at its trimmed operating point and the steady state q* (rotating-frame constant)."""

    model: object
    inflow_ratio: float
    collective: float
    induced_velocity: float
    displacement: np.ndarray
    thrust: float
    torque: float
    newton_iterations: int
    residual_norm: float
    caveats: tuple[Caveat, ...] = ()
    """Where the trim is less than a converged solution of its own equations (see ``sim.caveats``)."""

    @property
    def collective_deg(self) -> float:
        return math.degrees(self.collective)


def trim_windmill(model, inflow_ratio: float, *, initial_collective: float | None = None,
                  initial: TrimResult | None = None, deflected_modes: bool = True) -> TrimResult:
    """Trim ``model`` (any blade model exposing the residual contract) in windmill at ``inflow_ratio``.

    Unknowns u = (rotor coordinates, theta_0.75, v_i); equations F(u) = (rotor rows of R, the torque row, momentum
    v_i - f(T)); the thrust is the hub force along the shaft, T = R_x_h at the static state (the wing is undeformed,
    so the x_h row holds only the rotor airload). Newton with a finite-difference Jacobian at the start, then Broyden
    rank-one updates (one residual evaluation per iteration); a fresh Jacobian whenever Broyden stalls. ``initial``
    (the trim of a neighbouring inflow ratio) is the starting point. A model whose blade modes follow the deflected
    trim shape (``about_trim_deflection``, the elastic-blade model) is trimmed again in the modes about the first
    trim's deflection (paper III.B: the stability analysis uses the normal modes about the deflected trim).
    """
    if not math.isfinite(inflow_ratio) or inflow_ratio <= 0.0:
        raise TrimError(f"inflow ratio must be positive for a windmill trim, got {inflow_ratio!r}")
    parameters = model.parameters
    rotor = parameters.rotor
    if model.vacuum:
        # no airloads: no windmill condition; the steady state of the spinning rotor with springs at rest
        # (no precone, centrifugal loads on rigid blades produce no hinge moments) is q = 0 at any collective
        collective = 0.0 if initial_collective is None else initial_collective
        point = model.with_operating_point(OperatingPoint(inflow_ratio, collective, 0.0))
        zeros = np.zeros(model.dimension)
        norm = float(np.linalg.norm(point.residual(0.0, zeros, zeros, zeros)[list(model.trim_coordinates)]))
        return TrimResult(point, inflow_ratio, collective, 0.0, zeros, 0.0, 0.0, 0, norm,
                          tuple(point.operating_point_caveats()))
    speed = parameters.flight_speed(inflow_ratio)
    with_inflow = rotor.induced_inflow is InducedInflow.MOMENTUM
    disk_area = math.pi * rotor.radius**2
    density = parameters.air_density
    unknown_dofs = np.array(model.trim_coordinates)
    equations = np.concatenate([unknown_dofs, [model.layout.index("rotor_azimuth")]])
    thrust_row = model.layout.index("x_h")
    n = model.dimension
    zeros = np.zeros(n)
    count = len(unknown_dofs)
    if initial is not None:
        state, collective, induced = initial.displacement.copy(), initial.collective, initial.induced_velocity
        if (type(initial.model) is type(model) and initial.model.parameters is model.parameters
                and initial.model.vacuum == model.vacuum):
            model = initial.model  # the same system in the coordinates of ``initial.displacement`` (its modes)
    else:
        state = np.zeros(n)
        collective = math.atan2(inflow_ratio, COLLECTIVE_REFERENCE_RADIUS_FRACTION) if initial_collective is None else initial_collective
        induced = 0.0
    unknowns = np.concatenate([state[unknown_dofs], [collective], [induced] if with_inflow else []])
    steps = np.concatenate([np.full(count, 1e-7), [1e-7], [1e-6 * max(speed, 1.0)] if with_inflow else []])

    def point_at(u):
        return model.with_operating_point(OperatingPoint(inflow_ratio, float(u[count]), float(u[count + 1]) if with_inflow else 0.0))

    def states_of(u, rows=1):
        q = np.repeat(state[None], rows, axis=0)
        q[:, unknown_dofs] = u[:count]
        return q

    def equations_of(u, residual_rows):
        values = residual_rows[..., equations]
        if not with_inflow:
            return values
        thrust = residual_rows[..., thrust_row]
        induced_now = u[..., count + 1] if np.ndim(u) > 1 else u[count + 1]
        momentum = induced_now - np.array(
            [_momentum_induced_velocity(float(t), speed, density, disk_area) for t in np.atleast_1d(thrust)]
        ).reshape(np.shape(thrust))
        return np.concatenate([values, np.asarray(momentum)[..., None]], axis=-1)

    def evaluate(u):
        rows = point_at(u).residual(0.0, states_of(u)[0], zeros, zeros)
        return equations_of(u, rows)

    def full_jacobian(u, base):
        perturbed = np.repeat(u[None], count, axis=0)
        perturbed[np.arange(count), np.arange(count)] += steps[:count]
        q = np.repeat(state[None], count, axis=0)
        q[:, unknown_dofs] = perturbed[:, :count]
        rows = point_at(u).residual(0.0, q, np.zeros_like(q), np.zeros_like(q))
        columns = list((equations_of(perturbed, rows) - base) / steps[:count, None])
        for k in range(count, len(u)):
            shifted = u.copy()
            shifted[k] += steps[k]
            columns.append((evaluate(shifted) - base) / steps[k])
        return np.stack(columns, axis=1)

    start = unknowns.copy()
    for broyden in (True, False):  # Newton-Broyden first; full Newton from the same start if it fails
        solved = _solve(start, evaluate, full_jacobian, count, broyden)
        if solved is not None:
            unknowns, iteration, new_norm = solved
            state = states_of(unknowns)[0]
            point = point_at(unknowns)
            loads = point.rotor_loads(0.0, state, zeros, zeros)
            caveats = list(point.operating_point_caveats())
            if with_inflow and _turbulent_wake(loads.thrust, speed, density, disk_area):
                caveats.append(Caveat(
                    CaveatKind.CLAMPED, "induced velocity",
                    "the windmill is in the turbulent-wake state, where momentum theory has no solution; the induced "
                    "velocity is held at its windmill-brake boundary -V/2 (the turbulent wake is not modelled)",
                    inflow_ratio))
            result = TrimResult(point, inflow_ratio, point.operating_point.collective,
                                point.operating_point.induced_velocity, state, loads.thrust, loads.torque, iteration,
                                new_norm, tuple(caveats))
            return _about_trim_deflection(result) if deflected_modes else result
    raise TrimError(
        f"windmill trim at inflow ratio {inflow_ratio:.4g} did not converge in {MAX_NEWTON_ITERATIONS} Newton "
        "iterations; the inflow ratio may be outside the windmill range of this rotor"
    )


DEFLECTED_MODES_TOLERANCE = 1e-3  # relative change of the blade deflection between two passes
DEFLECTED_MODES_PASSES = 4


def _about_trim_deflection(result: TrimResult) -> TrimResult:
    """The trim repeated in the blade modes about the deflected shape of the previous pass (where the model's modes
    follow it: ``about_trim_deflection`` is not None),
    until the blade deflection changes by less than ``DEFLECTED_MODES_TOLERANCE`` (relative): a fixed point that does
    not depend on the modes of the first pass."""
    iterations = result.newton_iterations
    previous = None
    change = math.inf
    for _ in range(DEFLECTED_MODES_PASSES):
        changed = result.model.about_trim_deflection(result.displacement)
        if changed is None:
            return result
        model, displacement = changed
        deflection = model.blade_deflection(displacement)
        if previous is not None:
            change = float(np.linalg.norm(deflection - previous) / max(np.linalg.norm(deflection), 1e-300))
            if change <= DEFLECTED_MODES_TOLERANCE:
                break
        start = TrimResult(model, result.inflow_ratio, result.collective, result.induced_velocity, displacement,
                           result.thrust, result.torque, 0, result.residual_norm)
        result = trim_windmill(model, result.inflow_ratio, initial=start, deflected_modes=False)
        iterations += result.newton_iterations
        previous = result.model.blade_deflection(result.displacement)
    caveats = result.caveats
    if change > DEFLECTED_MODES_TOLERANCE:
        caveats = caveats + (Caveat(
            CaveatKind.NOT_CONVERGED, "modes about the trim deflection",
            f"the blade deflection still changed by {change:.2g} (relative) after {DEFLECTED_MODES_PASSES} passes of "
            f"trim and mode rebuild (tolerance {DEFLECTED_MODES_TOLERANCE:g}); the modes are those of the last pass",
            result.inflow_ratio),)
    return TrimResult(result.model, result.inflow_ratio, result.collective, result.induced_velocity,
                      result.displacement, result.thrust, result.torque, iterations, result.residual_norm, caveats)


def _solve(unknowns, evaluate, full_jacobian, count, broyden):
    """Newton iterations on F(u) = 0 (Broyden rank-one updates between fresh Jacobians when ``broyden``);
    returns (u, iterations, residual norm) or None without convergence."""
    values = evaluate(unknowns)
    jacobian = full_jacobian(unknowns, values)
    fresh = True
    norm = float(np.linalg.norm(values))
    for iteration in range(1, MAX_NEWTON_ITERATIONS + 1):
        try:
            increment = np.linalg.solve(jacobian, -values)
        except np.linalg.LinAlgError:
            return None
        if not np.all(np.isfinite(increment)):
            return None
        # limit the collective step to 5 degrees (robust first iterations far from the solution)
        limit = math.radians(5.0) / max(abs(increment[count]), math.radians(5.0))
        increment = increment * limit
        unknowns = unknowns + increment
        new_values = evaluate(unknowns)
        new_norm = float(np.linalg.norm(new_values))
        if not np.all(np.isfinite(new_values)):
            return None
        if np.max(np.abs(increment[: count + 1])) < NEWTON_TOLERANCE and limit == 1.0:
            return unknowns, iteration, new_norm
        if not broyden or (new_norm > 0.5 * norm and not fresh):
            jacobian = full_jacobian(unknowns, new_values)  # Newton, or Broyden stalled: a fresh Jacobian
            fresh = True
        else:
            jacobian = jacobian + np.outer(new_values - values - jacobian @ increment, increment) / (increment @ increment)
            fresh = False
        values, norm = new_values, new_norm
    return None


def _turbulent_wake(thrust: float, speed: float, density: float, disk_area: float) -> bool:
    """True where windmill-brake momentum theory has no solution (x = V / v_h < 2) and the induced velocity is held."""
    return thrust < 0.0 and 0.25 * speed**2 < -thrust / (2.0 * density * disk_area)


def _momentum_induced_velocity(thrust: float, speed: float, density: float, disk_area: float) -> float:
    """Uniform induced velocity v_i [m/s] (positive speeds up the flow through the disk).

    Propeller (T >= 0): T = 2 rho A (V + v_i) v_i.  Windmill (T < 0, the rotor extracts energy; the analogue of a
    helicopter in descent, x = V / v_h with v_h = sqrt(|T| / (2 rho A))): windmill-brake momentum theory
    |T| = 2 rho A (V - |v_i|) |v_i| for x >= 2. Below x = 2 (turbulent-wake state) momentum theory has no solution;
    v_i is held at its boundary value -V/2, continuous at x = 2 (an assumption: the turbulent wake is not modelled;
    it concerns only the lowest inflow ratios, lambda < ~0.1 on the baseline).
    """
    if thrust >= 0.0:
        return -0.5 * speed + math.sqrt(0.25 * speed**2 + thrust / (2.0 * density * disk_area))
    hover_squared = -thrust / (2.0 * density * disk_area)
    return -(0.5 * speed - math.sqrt(max(0.25 * speed**2 - hover_squared, 0.0)))
