"""What-if nonlinear time simulations of the full residual, started from the windmill trim.

The same residual R(t, q, qdot, qddot) that the Floquet analysis linearises is marched forward in time by a solver of
``sim.solvers.time_integration`` (generalised-alpha by default: implicit, second order, numerical damping of unresolved stiff
modes controlled by rho_inf; fixed steps per revolution), with the rotor azimuth advancing (psi = Omega t + psi_s,
psi_s free). No linearisation anywhere in the loop.

Perturbations (one per run): an initial displacement along a named Floquet mode (``ModePerturbation``), a force or
moment pulse at the wing tip (``TipImpulse``), a frequency sweep at the wing tip (``TipChirp``), a slow ramp of the
inflow ratio through the flutter boundary with the collective following the windmill trim schedule like a governor
(``InflowRamp``), plus any number of what-if parameter changes at given times (``ParameterChange``). A run stops
cleanly at an amplitude limit and says why; Ctrl-C returns what was computed.
"""

from __future__ import annotations

import math
import time as clock
from dataclasses import dataclass, field, replace
from enum import Enum
from typing import Callable

import numpy as np

from sim.config import load_config, load_config_text
from sim.errors import SimulationError
from sim.solvers.explicit_runge_kutta import ClassicalRungeKutta4
from sim.solvers.compiled_generalized_alpha import CompiledGeneralizedAlpha, CompiledProblem
from sim.solvers.compiled_runge_kutta import CompiledForcedResidual, CompiledRungeKutta4
from sim.solvers.generalized_alpha import GeneralizedAlpha
from sim.solvers.linearization import model_scales
from sim.system.dofs import DofKind
from sim.system.operating_point import OperatingPoint
from sim.workflows.simulation_blocks import DEFAULT_BLOCK_SAMPLES, BlockStream, SimulationBlock
from sim.solvers.time_integration import StopReason, TimeHistory, WorkCounters, march
from sim.solvers.trim import TrimResult, trim_windmill


@dataclass(frozen=True)
class ModePerturbation:
    """Initial state along the Floquet mode ``label`` at the trim inflow ratio: x0 = x* + Re(a p(0)), scaled so that
    the largest displacement of the mode's own coordinates is ``amplitude`` [m for translations, rad for angles]."""

    label: str
    amplitude: float


@dataclass(frozen=True)
class TipImpulse:
    """A half-sine pulse of generalised force on wing-tip DOF ``dof`` with time integral ``impulse`` [N s or N m s]
    lasting ``duration`` [s], starting at t = 0."""

    dof: str
    impulse: float
    duration: float


@dataclass(frozen=True)
class TipChirp:
    """A linear frequency sweep f(t) = amplitude sin(phase(t)) on wing-tip DOF ``dof`` [N or N m], from
    ``start_frequency_per_rev`` to ``end_frequency_per_rev`` over the whole run."""

    dof: str
    amplitude: float
    start_frequency_per_rev: float
    end_frequency_per_rev: float


@dataclass(frozen=True, eq=False)
class InitialState:
    """Any initial perturbation: ``displacement`` (n,) [m, rad] and ``velocity`` (n,) added to the trim state."""

    displacement: np.ndarray
    velocity: np.ndarray


@dataclass(frozen=True)
class InflowRamp:
    """Inflow ratio rising linearly from ``start`` to ``stop`` (the flutter-onset case), over the whole run or, with
    ``ramp_revolutions``, over that many revolutions and then held at ``stop`` for the rest of the run (a dwell past
    the flutter boundary, so that the unstable mode has time to grow at one condition)."""

    start: float
    stop: float
    ramp_revolutions: float | None = None

    def ramp_duration(self, run_duration: float, period: float) -> float:
        """Seconds the inflow ratio takes from ``start`` to ``stop`` in a run of ``run_duration`` seconds."""
        if self.ramp_revolutions is None:
            return run_duration
        return min(self.ramp_revolutions * period, run_duration)

    def inflow_ratio(self, time, ramp_duration: float):
        """lambda(t) [-] at ``time`` [s] (scalar or array): linear from ``start`` to ``stop``, then constant."""
        fraction = np.clip(np.asarray(time, dtype=float) / ramp_duration, 0.0, 1.0)
        return self.start + (self.stop - self.start) * fraction


@dataclass(frozen=True)
class ParameterChange:
    """A what-if change of parameters (same keys as the TOML file) at ``time_revolutions`` into the run."""

    time_revolutions: float
    overrides: dict = field(hash=False)
    description: str = ""


Perturbation = ModePerturbation | TipImpulse | TipChirp | InflowRamp | InitialState


@dataclass(frozen=True)
class Integrator(Enum):
    """The time-marching scheme.

    GENERALIZED_ALPHA: implicit, second order, unconditionally stable, numerical damping of unresolved stiff modes
    (rho_inf); the default for what-if runs, robust at coarse steps (32-64 per revolution).
    RUNGE_KUTTA_4: explicit, fourth order; stable while omega_max h < 2.8, i.e. from ~32 steps per revolution for the
    rigid baseline; used where discretisation error must vanish, e.g. the Floquet cross-check (at 32 steps per
    revolution generalised-alpha moves the beam-mode multiplier by ~1 %, RK4 at 64 by 1e-5).
    """

    GENERALIZED_ALPHA = "generalized_alpha"
    RUNGE_KUTTA_4 = "rk4"


@dataclass(frozen=True)
class SimulationSettings:
    """Numerical settings: ``steps_per_revolution`` fixed steps, ``revolutions`` to march, the ``integrator``,
    generalised-alpha ``spectral_radius_at_infinity``, amplitude limits of the perturbation (translations [m], angles
    [rad]) that stop the run, and ``record_every`` step.

    ``reuse_jacobians``: keep the implicit step's Jacobians per azimuth step where the equations are periodic (a
    constant schedule). ``compiled_march``: march runs of a constant schedule in compiled chunks
    (``sim.solvers.compiled_generalized_alpha``: the same scheme and tests, no line search, with ``reuse_jacobians``;
    ``sim.solvers.compiled_runge_kutta``: the same RK4); a run with a ramp or what-if changes is marched by the Python
    stepper, and says so in an event."""

    revolutions: float
    steps_per_revolution: int
    spectral_radius_at_infinity: float = 0.9
    translation_limit: float = 1.0
    rotation_limit: float = 0.5
    record_every: int = 1
    integrator: Integrator = Integrator.GENERALIZED_ALPHA
    reuse_jacobians: bool = True
    compiled_march: bool = True

    def __post_init__(self) -> None:
        if not (self.revolutions > 0 and math.isfinite(self.revolutions)):
            raise SimulationError(f"revolutions must be positive, got {self.revolutions}")
        if int(self.steps_per_revolution) != self.steps_per_revolution or self.steps_per_revolution < 8:
            raise SimulationError(f"steps per revolution must be an integer >= 8, got {self.steps_per_revolution}")
        if self.translation_limit <= 0 or self.rotation_limit <= 0:
            raise SimulationError("amplitude limits must be positive")


class EventType(Enum):
    TRIM_CONVERGED = "trim_converged"
    DAMPING_ZERO_CROSSING = "damping_zero_crossing"
    AMPLITUDE_LIMIT = "amplitude_limit"
    PARAMETER_CHANGE = "parameter_change"
    INTERRUPTED = "interrupted"
    INFO = "info"


@dataclass(frozen=True)
class SimulationEvent:
    time: float
    kind: EventType
    text: str


@dataclass(frozen=True, eq=False)
class SimulationResult:
    """Time history of a simulation (absolute q; the perturbation is q - trim_displacement)."""

    model_name: str
    time: np.ndarray
    displacement: np.ndarray
    velocity: np.ndarray
    acceleration: np.ndarray
    trim: TrimResult
    inflow_ratio: np.ndarray  # per sample
    collective: np.ndarray  # per sample [rad]
    forcing: np.ndarray  # generalised force of the perturbation per sample [N or N m]
    stop_reason: StopReason
    stop_message: str
    counters: WorkCounters
    jacobian_reuse: JacobianReuse
    solver: str
    events: tuple[SimulationEvent, ...]
    config_toml: str
    settings: SimulationSettings
    compiled_march: bool
    """Marched in compiled chunks (``sim.solvers.compiled_generalized_alpha``, ``compiled_runge_kutta``); False: by a
    Python stepper."""
    march_seconds: float = math.nan
    """Wall time [s] of the march itself (with the streamed recording, without the trim and the start), its
    program's compiling or loading included (``counters.compile_seconds``); not part of the results' numbers."""

    @property
    def perturbation(self) -> np.ndarray:
        return self.displacement - self.trim.displacement

    @property
    def complete(self) -> bool:
        """False when the run was interrupted (SIGINT/SIGTERM) before its end; an amplitude limit is a clean end."""
        return self.stop_reason is not StopReason.INTERRUPTED

    @property
    def revolution(self) -> np.ndarray:
        return self.time * self.trim.model.parameters.rotor.rotational_speed / (2.0 * math.pi)


@dataclass(frozen=True)
class JacobianReuse:
    """Work of the model's Jacobians: computed (each costs ``residual_evaluations_per_jacobian`` residual rows of the
    model: 1 for exact Jacobians, 5n + 1 for finite differences; counted here and not in the solver's counters) and
    requests answered from the per-azimuth cache."""

    computed: int
    reused: int
    residual_evaluations: int


class _ScheduledSystem:
    """The model's residual with the run's schedule: operating point, parameter changes and forcing at time t.

    With a constant schedule the equations are periodic in the azimuth, so the iteration matrix of an implicit step
    changes with the azimuth but repeats every revolution: ``jacobians`` keeps the model's Jacobians (exact or finite
    differences, ``ProprotorModel.jacobians``) per azimuth step and answers a later request at the same azimuth from the cache while the state is
    within ``JACOBIAN_REUSE_DISTANCE`` of the cached one (in the units of ``reuse_scales``, rates per
    Omega); a second request within the same step (the solver found the matrix too poor) always computes a fresh one.
    The residual itself, and hence the solution, is not affected: only the Newton iteration matrix is.
    """

    JACOBIAN_REUSE_DISTANCE = 0.05

    def __init__(self, model, schedule: Callable[[float], OperatingPoint], forcing: Callable[[float], float],
                 forcing_dof: int | None, changes: list[tuple[float, object]], *, periodic_steps: int | None = None,
                 step: float | None = None):
        self.model = model
        self.dimension = model.dimension
        self._schedule = schedule
        self._forcing = forcing
        self._forcing_dof = forcing_dof
        self._changes = changes  # (time, model) sorted
        self._last = (None, None, None)  # (base model, operating point, model at that point)
        self._periodic_steps = periodic_steps
        self._step = step
        self._cache: dict[int, tuple[np.ndarray, np.ndarray, object]] = {}
        self._scale = reuse_scales(model)
        self._rate_scale = self._scale * model.parameters.rotor.rotational_speed
        self.computed = 0
        self.reused = 0
        self._last_request = None

    def reuse_counters(self) -> JacobianReuse:
        return JacobianReuse(self.computed, self.reused, self.computed * self.model.residual_evaluations_per_jacobian)

    def jacobians(self, time, displacement, velocity, acceleration):
        """The model's Jacobians at ``time`` (the forcing does not depend on the state), from the per-azimuth cache
        when the schedule is periodic (class docstring)."""
        from sim.solvers.time_integration import Jacobians

        if self._periodic_steps is None:
            self.computed += 1
            return self.model_at(float(time)).jacobians(float(time), np.asarray(displacement),
                                                        np.asarray(velocity), np.asarray(acceleration))
        phase = int(round(float(time) / self._step)) % self._periodic_steps
        entry = self._cache.get(phase)
        repeated = self._last_request == float(time)
        self._last_request = float(time)
        if entry is not None and not repeated:
            q_cached, qd_cached, matrices = entry
            distance = max(np.max(np.abs(displacement - q_cached) / self._scale),
                           np.max(np.abs(velocity - qd_cached) / self._rate_scale))
            if distance < self.JACOBIAN_REUSE_DISTANCE:
                self.reused += 1
                return matrices.stiffness, matrices.damping, matrices.mass
        stiffness, damping, mass = self.model_at(float(time)).jacobians(
            float(time), np.asarray(displacement), np.asarray(velocity), np.asarray(acceleration))
        matrices = Jacobians(stiffness=stiffness, damping=damping, mass=mass)
        self.computed += 1
        self._cache[phase] = (np.array(displacement, copy=True), np.array(velocity, copy=True), matrices)
        return matrices.stiffness, matrices.damping, matrices.mass

    def model_at(self, time: float):
        current = self.model
        for start, changed in self._changes:
            if time >= start:
                current = changed
        point = self._schedule(time)
        base, last_point, last_model = self._last
        if base is current and last_point == point:
            return last_model
        model = current.with_operating_point(point)
        self._last = (current, point, model)
        return model

    def residual(self, time, displacement, velocity, acceleration):
        times = np.atleast_1d(np.asarray(time, dtype=float))
        unique = np.unique(times)
        if len(unique) == 1:
            return self._residual_at(float(unique[0]), displacement, velocity, acceleration)
        q = np.atleast_2d(displacement)
        out = np.empty_like(q, dtype=float)
        qd, qdd = np.atleast_2d(velocity), np.atleast_2d(acceleration)
        for value in unique:
            rows = times == value
            out[rows] = self._residual_at(float(value), q[rows], qd[rows], qdd[rows])
        return out

    def _residual_at(self, time, q, qd, qdd):
        result = self.model_at(time).residual(time, q, qd, qdd)
        if self._forcing_dof is not None:
            force = self._forcing(time)
            if force != 0.0:
                result = np.array(result, copy=True)
                result[..., self._forcing_dof] -= force
        return result


def reuse_scales(model) -> np.ndarray:
    """The size of each coordinate in the distance that decides whether kept Jacobians serve a state: the rotor
    radius R for translations [m], 1 for angles [rad] (``model_scales``), and R sqrt(m_b) for a mass-normalised blade
    mode [kg^1/2 m] (Phi^T M Phi = I, so eta = R sqrt(m_b) is a deflection of the order of R on a blade of mass
    m_b = integral of m dr)."""
    scale = model_scales(model).astype(float)
    modes = [k for k, dof in enumerate(model.layout.dofs) if dof.kind is DofKind.BLADE_MODE]
    if modes:
        scale[modes] = model.parameters.rotor.radius * math.sqrt(model.parameters.blade_mass)
    return scale


def simulate(
    model,
    inflow_ratio: float,
    perturbation: Perturbation,
    settings: SimulationSettings,
    *,
    changes: tuple[ParameterChange, ...] = (),
    config_toml: str = "",
    progress: Callable[[int, int], None] | None = None,
    critical_inflow_ratios: dict[str, float] | None = None,
    on_block: Callable[[SimulationBlock], None] | None = None,
    block_samples: int = DEFAULT_BLOCK_SAMPLES,
) -> SimulationResult:
    """March ``model`` from its windmill trim at ``inflow_ratio`` with one ``perturbation``.

    ``critical_inflow_ratios`` (label -> Floquet critical inflow ratio, e.g. from a sweep) lets a ramp log the
    moment the tracked mode's damping crosses zero. ``on_block`` receives the run while it marches, in blocks of
    ``block_samples`` samples with their events (``sim.workflows.simulation_blocks``): streaming writers use it.
    """
    omega = model.parameters.rotor.rotational_speed
    period = 2.0 * math.pi / omega
    step = period / settings.steps_per_revolution
    step_count = int(round(settings.revolutions * settings.steps_per_revolution))
    duration = step_count * step
    layout = model.layout
    start_ratio = perturbation.start if isinstance(perturbation, InflowRamp) else inflow_ratio
    trim = trim_windmill(model, start_ratio)
    events = [SimulationEvent(0.0, EventType.TRIM_CONVERGED,
                              f"windmill trim converged at inflow ratio {start_ratio:.4g}: collective "
                              f"{trim.collective_deg:.3f} deg, {trim.newton_iterations} iterations")]
    schedule = _constant_schedule(trim)
    forcing_dof = None
    forcing: Callable[[float], float] = lambda t: 0.0
    q0 = trim.displacement + static_wing_deflection(trim)
    qd0 = np.zeros(model.dimension)
    if isinstance(perturbation, InflowRamp):
        if not (perturbation.start > 0 and perturbation.stop > perturbation.start):
            raise SimulationError(f"inflow ramp {perturbation.start}:{perturbation.stop} must rise from a positive start")
        if perturbation.ramp_revolutions is not None and not perturbation.ramp_revolutions > 0:
            raise SimulationError(f"inflow ramp over {perturbation.ramp_revolutions} revolutions: give a positive "
                                  "number of revolutions (or none to ramp over the whole run)")
        ramp_duration = perturbation.ramp_duration(duration, period)
        schedule = _ramp_schedule(model, perturbation, ramp_duration, trim)
        held = duration - ramp_duration
        events.append(SimulationEvent(0.0, EventType.INFO,
                                      f"inflow ramp {perturbation.start:.4g} -> {perturbation.stop:.4g} over "
                                      f"{ramp_duration / period:g} revolutions"
                                      + (f", then held for {held / period:g} revolutions" if held > 0 else "")
                                      + ", collective on the windmill trim schedule"))
        for label, ratio in sorted((critical_inflow_ratios or {}).items(), key=lambda item: item[1]):
            if perturbation.start < ratio < perturbation.stop:
                crossing = ramp_duration * (ratio - perturbation.start) / (perturbation.stop - perturbation.start)
                events.append(SimulationEvent(crossing, EventType.DAMPING_ZERO_CROSSING,
                                              f"Floquet damping of mode {label} crosses zero at inflow ratio {ratio:.4f}"))
        # a small initial disturbance of the wing tip (1 mm fore-aft and vertical, 1 mrad pitch and yaw) seeds every
        # wing mode so that the onset of the first instability shows
        q0[[layout.index("x_h"), layout.index("z_h")]] += 1e-3
        q0[[layout.index("alpha_h"), layout.index("zeta_h")]] += 1e-3
    elif isinstance(perturbation, ModePerturbation):
        mode_displacement, qd0 = _mode_initial_state(model, trim, perturbation)
        q0 = q0 + (mode_displacement - trim.displacement)
    elif isinstance(perturbation, InitialState):
        q0 = q0 + np.asarray(perturbation.displacement, dtype=float)
        qd0 = np.asarray(perturbation.velocity, dtype=float).copy()
        if q0.shape != (model.dimension,) or qd0.shape != (model.dimension,):
            raise SimulationError(f"an initial state needs displacement and velocity of shape ({model.dimension},)")
    elif isinstance(perturbation, (TipImpulse, TipChirp)):
        if perturbation.dof not in layout.names[:6]:
            raise SimulationError(f"wing-tip DOF {perturbation.dof!r} unknown; choose one of {', '.join(layout.names[:6])}")
        forcing_dof = layout.index(perturbation.dof)
        forcing = _impulse(perturbation) if isinstance(perturbation, TipImpulse) else _chirp(perturbation, duration, omega)
    else:
        raise SimulationError(f"unknown perturbation {perturbation!r}")

    changed_models = []
    for change in changes:
        if not 0.0 <= change.time_revolutions < step_count / settings.steps_per_revolution:
            raise SimulationError(
                f"the what-if change at revolution {change.time_revolutions:g} ({change.description or change.overrides})"
                f" is outside the run of {step_count / settings.steps_per_revolution:g} revolutions: it would never "
                "be applied; change its revolution or run longer")
    for change in sorted(changes, key=lambda c: c.time_revolutions):
        parameters = changed_parameters(config_toml, change.overrides)
        changed = trim.model.with_parameters(parameters)  # same coordinates (the elastic modes are kept)
        changed_models.append((change.time_revolutions * period, changed))
        events.append(SimulationEvent(change.time_revolutions * period, EventType.PARAMETER_CHANGE,
                                      change.description or f"parameters changed: {change.overrides}"))
    # the cache may only feed an iteration matrix (implicit scheme): an explicit scheme takes M^-1 F from the
    # Jacobians directly, and a reused M would change its solution
    constant_schedule = not isinstance(perturbation, InflowRamp) and not changed_models
    periodic = (constant_schedule and settings.reuse_jacobians
                and settings.integrator is Integrator.GENERALIZED_ALPHA)
    system = _ScheduledSystem(trim.model, schedule, forcing, forcing_dof, changed_models,
                              periodic_steps=settings.steps_per_revolution if periodic else None, step=step)
    # limits on the physical coordinates (translations [m], angles [rad]); modal blade coordinates of the elastic model
    # (kg^1/2 m) have no physical size of their own and are not limited
    limits = np.array([settings.translation_limit if d.unit == "m" else settings.rotation_limit if d.unit == "rad"
                       else np.inf for d in layout.dofs])
    azimuth = layout.index("rotor_azimuth")
    reference = trim.displacement

    def stop_condition(time, q, qd):
        deviation = np.abs(q - reference) / limits
        deviation[azimuth] = 0.0
        worst = int(np.argmax(deviation))
        if deviation[worst] > 1.0:
            unit = layout.dofs[worst].unit
            return (f"amplitude limit: {layout.names[worst]} perturbation {abs(q[worst] - reference[worst]):.4g} {unit}"
                    f" > {limits[worst]:.4g} {unit} at t = {time:.4f} s")
        return None

    tangent_reuse = None
    # compiled: a constant schedule (the residual's data fixed); generalised-alpha also keeps its matrices per azimuth
    compiled = settings.compiled_march and (periodic or (constant_schedule
                                                        and settings.integrator is Integrator.RUNGE_KUTTA_4))
    if settings.integrator is Integrator.RUNGE_KUTTA_4:
        solver = ClassicalRungeKutta4()
        if compiled:
            solver = CompiledRungeKutta4(solver, CompiledForcedResidual(
                evaluation=system.model_at(0.0).evaluation, forcing_coordinate=forcing_dof, forcing=forcing))
    else:
        solver = GeneralizedAlpha(spectral_radius_at_infinity=settings.spectral_radius_at_infinity)
        if compiled:
            scale = reuse_scales(trim.model)
            # the kept matrices serve the following blade passages too where the revolution's steps divide into them
            passages = trim.model.blade_count if settings.steps_per_revolution % trim.model.blade_count == 0 else 1
            problem = CompiledProblem(
                evaluation=system.model_at(0.0).evaluation, forcing_coordinate=forcing_dof, forcing=forcing,
                periodic_steps=settings.steps_per_revolution, displacement_scale=scale, velocity_scale=scale * omega,
                reuse_distance=_ScheduledSystem.JACOBIAN_REUSE_DISTANCE,
                passage_symmetry=trim.model.blade_passage_symmetry() if passages > 1 else None, passages=passages)
            tangent_reuse = problem.tangent_reuse
            solver = CompiledGeneralizedAlpha(solver, problem)
    if settings.compiled_march and not compiled:
        why = ("a varying schedule (inflow ramp or what-if change) has no constant compiled data"
               if not constant_schedule else "reuse_jacobians is off")
        events.append(SimulationEvent(0.0, EventType.INFO, f"marched by the Python stepper, not compiled: {why}"))

    def condition(time: float) -> tuple[float, float, float]:
        point = system.model_at(time).operating_point
        return point.inflow_ratio, point.collective, forcing(time)

    stream = None if on_block is None else BlockStream(on_block, block_samples, trim, events, condition)
    residual_compiling = model.evaluation.compiled.compile_seconds
    march_start = clock.perf_counter()
    history: TimeHistory = march(
        system,
        initial_time=0.0,
        initial_displacement=q0,
        initial_velocity=qd0,
        step=step,
        step_count=step_count,
        solver=solver,
        stop_condition=stop_condition,
        progress=progress,
        record_every=settings.record_every,
        sample_observer=None if stream is None else stream.add,
    )
    march_seconds = clock.perf_counter() - march_start
    # the residual's compiling during the march (batch sizes first used by the start or a Python stepper's Jacobians)
    counters = replace(history.counters, compile_seconds=history.counters.compile_seconds
                       + model.evaluation.compiled.compile_seconds - residual_compiling)
    last = float(history.time[-1])
    final_events = []
    if history.stop_reason is StopReason.STOP_CONDITION:
        final_events.append(SimulationEvent(last, EventType.AMPLITUDE_LIMIT, history.stop_message))
    elif history.stop_reason is StopReason.INTERRUPTED:
        final_events.append(SimulationEvent(last, EventType.INTERRUPTED, history.stop_message))
    elif history.stop_reason is not StopReason.COMPLETED:
        final_events.append(SimulationEvent(last, EventType.INFO, f"stopped: {history.stop_message}"))
    events = [e for e in events if e.time <= last + 1e-12]
    if stream is not None:
        # a sample recorded just before an interruption reached the history but not the stream: hand it over too
        for k in range(stream.samples_added, len(history.time)):
            stream.add(history.time[k], history.displacement[k], history.velocity[k], history.acceleration[k])
        stream.finish(final_events)
    events.extend(final_events)
    points = [system.model_at(float(t)).operating_point for t in history.time]
    return SimulationResult(
        model_name=model.name,
        time=np.array(history.time),
        displacement=np.array(history.displacement),
        velocity=np.array(history.velocity),
        acceleration=np.array(history.acceleration),
        trim=trim,
        inflow_ratio=np.array([p.inflow_ratio for p in points]),
        collective=np.array([p.collective for p in points]),
        forcing=np.array([forcing(float(t)) for t in history.time]),
        stop_reason=history.stop_reason,
        stop_message=history.stop_message,
        counters=counters,
        jacobian_reuse=system.reuse_counters() if tangent_reuse is None else JacobianReuse(
            system.computed + tangent_reuse.computed, system.reused + tangent_reuse.reused,
            (system.computed + tangent_reuse.computed) * model.residual_evaluations_per_jacobian),
        solver=history.solver,
        events=tuple(sorted(events, key=lambda e: e.time)),
        config_toml=config_toml,
        settings=settings,
        compiled_march=compiled,
        march_seconds=march_seconds,
    )


def static_wing_deflection(trim: TrimResult) -> np.ndarray:
    """Wing-tip deflection under the steady rotor loads of the trim (the paper's trim leaves the wing undeformed):
    dq_w = -K_ww^-1 R_w(q*), so that a run starts in equilibrium and only its perturbation excites the wing."""
    model = trim.model
    n = model.dimension
    zeros = np.zeros(n)
    loads = model.residual(0.0, trim.displacement, zeros, zeros)[:6]
    deflection = np.zeros(n)
    deflection[:6] = -np.linalg.solve(model.linear_stiffness[:6, :6], loads)
    return deflection


def changed_parameters(config_toml: str, overrides: dict):
    """The run's parameters (its merged TOML; the baseline when empty) with ``overrides`` applied."""
    if not config_toml:
        return load_config(overrides=overrides).parameters
    return load_config_text(config_toml, "<the run's configuration>", overrides=overrides).parameters


def _constant_schedule(trim: TrimResult):
    point = trim.model.operating_point
    return lambda time: point


def _ramp_schedule(model, ramp: InflowRamp, ramp_duration: float, start_trim: TrimResult):
    """lambda(t) linear over ``ramp_duration`` [s], then constant; collective and induced velocity interpolated from
    windmill trims along the ramp."""
    knots = np.linspace(ramp.start, ramp.stop, 17)
    collectives, induced = [], []
    previous = start_trim
    for ratio in knots:
        previous = trim_windmill(model, float(ratio), initial=previous)
        collectives.append(previous.collective)
        induced.append(previous.induced_velocity)
    collectives, induced = np.array(collectives), np.array(induced)

    def schedule(time: float) -> OperatingPoint:
        ratio = float(ramp.inflow_ratio(time, ramp_duration))
        return OperatingPoint(ratio, float(np.interp(ratio, knots, collectives)), float(np.interp(ratio, knots, induced)))

    return schedule


def _impulse(pulse: TipImpulse):
    if not (pulse.duration > 0):
        raise SimulationError(f"impulse duration must be positive, got {pulse.duration}")
    peak = pulse.impulse * math.pi / (2.0 * pulse.duration)  # integral of peak sin(pi t / T) over T = 2 T peak / pi

    def force(time: float) -> float:
        return peak * math.sin(math.pi * time / pulse.duration) if 0.0 <= time <= pulse.duration else 0.0

    return force


def _chirp(chirp: TipChirp, duration: float, omega: float):
    f0 = chirp.start_frequency_per_rev * omega
    f1 = chirp.end_frequency_per_rev * omega

    def force(time: float) -> float:
        phase = f0 * time + 0.5 * (f1 - f0) * time**2 / duration
        return chirp.amplitude * math.sin(phase)

    return force


def modal_state(analysis, label: str, amplitude: float, coordinate_scale: np.ndarray | None = None) -> np.ndarray:
    """The real state (q, qdot) (2n,) of Floquet mode ``label`` at t = 0, Re(a p(0)), scaled so that the largest of
    the mode's own coordinates (its label group), divided by ``coordinate_scale`` (default 1), is ``amplitude``."""
    from sim.solvers.mode_labels import label_groups

    try:
        mode = analysis.mode(label)
    except KeyError:
        labels = ", ".join(m.label for m in analysis.modes)
        raise SimulationError(f"no mode {label!r} at inflow ratio {analysis.inflow_ratio}; modes: {labels}") from None
    model = analysis.trim.model
    n = model.dimension
    scale = np.ones(n) if coordinate_scale is None else np.asarray(coordinate_scale, dtype=float)
    vector = analysis.floquet.periodic_eigenvectors[0, :, mode.floquet_index]
    groups = {g.label: g for g in label_groups(model)}
    group = groups.get(label) or groups[label.rpartition("_")[0]]  # a numbered mode (eta1_2) has its group's
    own = np.abs(np.diag(group.weight)) > 0
    if not np.any(own):
        own = np.ones(n, dtype=bool)
    size = np.max(np.abs(vector[:n][own] / scale[own]))
    return np.real(vector / size * amplitude)


def _mode_initial_state(model, trim: TrimResult, perturbation: ModePerturbation):
    from sim.workflows.sweep import analyze_by_continuation

    state = modal_state(analyze_by_continuation(model, trim.inflow_ratio), perturbation.label, perturbation.amplitude)
    n = model.dimension
    return trim.displacement + state[:n], state[n:]
