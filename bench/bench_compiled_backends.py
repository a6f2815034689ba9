"""JAX or numba for the compiled residual: one representative kernel measured in numpy, JAX and numba.

The kernel is the quasi-steady blade-section airload of the rigid-blade model projected to generalised forces (the
body of ``RigidBladeModel._aerodynamic_forces`` with ``SectionAerodynamics.airloads``, ``_circulatory`` and
``compressibility_factor``, Prandtl-Glauert on), copied three times: numpy (the reference, as the package writes it),
JAX (vectorised jnp code under ``jax.jit``) and numba (explicit loops under ``@numba.njit(cache=True)``). Its inputs
are plain arrays: the blade frame jets (3, B, Nb, 3, 3), the hinge and blade-axis jets (3, B, Nb, 3), the shaft axis
z_H (B, 3) that orients the induced velocity, the pitch-flap jets (3, B, Nb), the partial velocities of the hinge and
of the axis (B, n, Nb, 3), the station span, weight and twist (K,) and the scalars of the flight condition and of the
section (flight speed, induced velocity, collective, density, chord, lift slope, c_d0, speed of sound, Mach limit).
They are random, physically sized (XV-15 model rotor, inflow ratio 0.5) and seeded: the frames are built from
random angle jets, so they are orthonormal and the blade angular velocity follows from omega~ = Cdot C^T. Nb = 2,
K = 12, n = 22; the output is the generalised airload (B, n) [N or N m].

Measured (medians of ``--repeats`` runs; the process and its subprocesses are pinned to one CPU core, BLAS and XLA
single-threaded; the load average is printed):
  1. agreement of JAX and numba with numpy: max |Q - Q_numpy| / max |Q_numpy| at every batch (asserted <= 1e-12;
     the numpy copy reproduced ``_aerodynamic_forces`` of commit fd7ed67 bit for bit when this bench was written);
  2. time per call at batch B = 1, 8 and 888 (888 = the batched finite-difference Jacobian of the linearisation:
     8 azimuths x (1 + 5 n)) and the ratio numpy / backend. JAX gets its constants (stations and scalars) as device
     arrays made once, and the state arrays either as numpy arrays with the result back as numpy (called from the
     numpy residual) or as device arrays ("device in", a residual written wholly in JAX). JAX runs with
     ``jax_cpu_enable_async_dispatch`` off: on one core the asynchronous dispatch thread only adds context switches
     (a fresh process measures the default, asynchronous, for comparison);
  3. compile costs: JAX first call per batch shape in this process; in fresh subprocesses of this script, numba's
     first call without and with its on-disk cache (NUMBA_CACHE_DIR on a fresh temporary directory, cold then warm)
     and JAX's first calls without and with its persistent compilation cache (cold then warm temporary directory);
  4. exact derivatives at B = 8: the Jacobian of Q with respect to the hinge and axis velocities (the first-order
     parts of their jets, 2 Nb 3 = 12 inputs per sample) by ``jax.jacfwd`` (vmapped, jitted) against central finite
     differences (2 x 12 kernel calls) with numba and with numpy, their times and their agreement.

Run from the repository root (about a minute):

    python bench/bench_compiled_backends.py [--repeats 7]
"""

from __future__ import annotations

import os

os.environ["OPENBLAS_NUM_THREADS"] = "1"
os.environ["OMP_NUM_THREADS"] = "1"
os.environ["MKL_NUM_THREADS"] = "1"
os.environ["NUMBA_NUM_THREADS"] = "1"
os.environ["XLA_FLAGS"] = "--xla_cpu_multi_thread_eigen=false intra_op_parallelism_threads=1"

import argparse
import json
import statistics
import subprocess
import sys
import tempfile
import time
from typing import Callable, NamedTuple

import numpy as np

_import_started = time.perf_counter()
import numba

NUMBA_IMPORT_SECONDS = time.perf_counter() - _import_started

_import_started = time.perf_counter()
import jax
import jax.numpy as jnp

jax.config.update("jax_enable_x64", True)
JAX_IMPORT_SECONDS = time.perf_counter() - _import_started

BLADE_COUNT = 2
STATION_COUNT = 12
COORDINATE_COUNT = 22
BATCHES = (1, 8, 888)  # 888 = 8 azimuths x (1 + 5 n), the batched finite-difference Jacobian of the linearisation
JACOBIAN_BATCH = 8
AGREEMENT_TOLERANCE = 1e-12
FINITE_DIFFERENCE_RELATIVE_STEP = 6e-6  # about eps^(1/3): central differences
SEED = 20240611
MINIMUM_REPEAT_SECONDS = 0.1

# XV-15 model rotor and air (sim/data/xv15-two-blade.toml), inflow ratio 0.5
ROTOR_RADIUS = 3.81  # [m]
ROTATIONAL_SPEED = 48.0  # [rad/s]
HINGE_OFFSET = 0.15  # [m], non-zero so that the hinge jet differs from the hub jet
HUB_FROM_WING = np.array([[0.0, 0.0, -1.0], [0.0, 1.0, 0.0], [1.0, 0.0, 0.0]])  # sim.system.frames.HUB_FROM_WING


class KernelInputs(NamedTuple):
    """Arguments of every kernel version, in call order (SI units, angles in rad)."""

    blade_frame: np.ndarray  # (3, B, Nb, 3, 3) jet of the blade frame (blade -> inertial components)
    hinge: np.ndarray  # (3, B, Nb, 3) jet of the hinge position [m, m/s, m/s^2]
    axis: np.ndarray  # (3, B, Nb, 3) jet of the blade axis unit vector [1, 1/s, 1/s^2]
    shaft: np.ndarray  # (B, 3) shaft axis z_H, inertial components
    pitch_flap: np.ndarray  # (3, B, Nb) jet of the pitch-flap coupling pitch [rad, rad/s, rad/s^2]
    hinge_partial: np.ndarray  # (B, n, Nb, 3) partial velocity of the hinge [m]
    axis_partial: np.ndarray  # (B, n, Nb, 3) partial velocity of the blade axis [1]
    station_span: np.ndarray  # (K,) distance of the stations from the hinge [m]
    station_weight: np.ndarray  # (K,) quadrature weights [m]
    station_twist: np.ndarray  # (K,) twist relative to 0.75 R [rad]
    flight_speed: float  # [m/s]
    induced_velocity: float  # [m/s]
    collective: float  # [rad]
    density: float  # [kg/m^3]
    chord: float  # [m]
    lift_curve_slope: float  # [1/rad]
    drag_coefficient: float  # c_d0
    speed_of_sound: float  # [m/s]
    mach_limit: float


# ------------------------------------------------------------------------------------------------ input generation
def _rotation_jet(axis_index: int, angle: np.ndarray) -> np.ndarray:
    """Jet (3, ..., 3, 3) of the active rotation about body axis ``axis_index`` by the angle jet (3, ...)."""
    sine, cosine = np.sin(angle[0]), np.cos(angle[0])
    rate, second = angle[1], angle[2]
    sine_jet = np.stack([sine, cosine * rate, cosine * second - sine * rate * rate])
    cosine_jet = np.stack([cosine, -sine * rate, -sine * second - cosine * rate * rate])
    i, j = [(1, 2), (2, 0), (0, 1)][axis_index]
    matrix = np.zeros(angle.shape + (3, 3))
    matrix[0, ..., axis_index, axis_index] = 1.0
    matrix[..., i, i] = cosine_jet
    matrix[..., j, j] = cosine_jet
    matrix[..., i, j] = -sine_jet
    matrix[..., j, i] = sine_jet
    return matrix


def _product_jet(first: np.ndarray, second: np.ndarray) -> np.ndarray:
    """Jet of the matrix product A(t) B(t) (Leibniz rule)."""
    return np.stack([
        first[0] @ second[0],
        first[1] @ second[0] + first[0] @ second[1],
        first[2] @ second[0] + 2.0 * (first[1] @ second[1]) + first[0] @ second[2],
    ])


def _angle_jet(generator: np.random.Generator, shape: tuple, value: float, rate: float, acceleration: float):
    """Random angle jet (3, *shape): normal value [rad], rate [rad/s] and acceleration [rad/s^2] of the given sizes."""
    return np.stack([generator.normal(0.0, size, shape) for size in (value, rate, acceleration)])


def make_inputs(batch: int, seed: int = SEED) -> KernelInputs:
    """Physically sized random inputs: wing-tip rotation, hub mounting, azimuth, flap and lag as in the model."""
    generator = np.random.default_rng(seed)
    wing_angles = _angle_jet(generator, (3, batch), 0.02, 0.5, 20.0)
    wing = _product_jet(_product_jet(_rotation_jet(0, wing_angles[:, 0]), _rotation_jet(1, wing_angles[:, 1])),
                        _rotation_jet(2, wing_angles[:, 2]))  # (3, B, 3, 3)
    hub_mounting = wing @ HUB_FROM_WING
    blade_phase = 2.0 * np.pi * np.arange(BLADE_COUNT) / BLADE_COUNT
    azimuth = _angle_jet(generator, (batch, 1), 0.0, 0.5, 5.0)
    azimuth[0] += generator.uniform(0.0, 2.0 * np.pi, (batch, 1))
    azimuth[1] += ROTATIONAL_SPEED
    azimuth = azimuth + np.stack([blade_phase, 0.0 * blade_phase, 0.0 * blade_phase])[:, None, :]  # (3, B, Nb)
    rotating = _product_jet(hub_mounting[:, :, None], _rotation_jet(2, azimuth))  # (3, B, Nb, 3, 3)
    flap = _angle_jet(generator, (batch, BLADE_COUNT), 0.03, 1.5, 70.0)
    lag = _angle_jet(generator, (batch, BLADE_COUNT), 0.01, 0.5, 25.0)
    blade_frame = _product_jet(_product_jet(rotating, _rotation_jet(1, -flap)), _rotation_jet(2, lag))
    hub = np.stack([generator.normal(0.0, size, (batch, 3)) for size in (0.05, 0.5, 20.0)])  # [m, m/s, m/s^2]
    hinge = hub[:, :, None, :] + HINGE_OFFSET * rotating[..., :, 0]
    stations, weights = np.polynomial.legendre.leggauss(STATION_COUNT)
    inner_radius = 0.1 * ROTOR_RADIUS
    radius = inner_radius + 0.5 * (stations + 1.0) * (ROTOR_RADIUS - inner_radius)
    inflow_ratio = 0.5
    return KernelInputs(
        blade_frame=np.ascontiguousarray(blade_frame),
        hinge=np.ascontiguousarray(hinge),
        axis=np.ascontiguousarray(blade_frame[..., :, 0]),
        shaft=np.ascontiguousarray(rotating[0, :, 0, :, 2]),
        pitch_flap=_angle_jet(generator, (batch, BLADE_COUNT), 0.01, 0.5, 25.0),
        hinge_partial=generator.normal(0.0, 1.0, (batch, COORDINATE_COUNT, BLADE_COUNT, 3)),
        axis_partial=generator.normal(0.0, 1.0, (batch, COORDINATE_COUNT, BLADE_COUNT, 3)),
        station_span=radius - HINGE_OFFSET,
        station_weight=0.5 * weights * (ROTOR_RADIUS - inner_radius),
        station_twist=-0.8 * (radius / ROTOR_RADIUS - 0.75),
        flight_speed=inflow_ratio * ROTATIONAL_SPEED * ROTOR_RADIUS,
        induced_velocity=2.0,
        collective=0.65,
        density=1.2488,
        chord=0.5326,
        lift_curve_slope=5.7,
        drag_coefficient=0.01,
        speed_of_sound=340.28,
        mach_limit=0.9,
    )


CONSTANT_FIELDS = ("station_span", "station_weight", "station_twist", "flight_speed", "induced_velocity", "collective",
                   "density", "chord", "lift_curve_slope", "drag_coefficient", "speed_of_sound", "mach_limit")


def batch_slice(inputs: KernelInputs, batch: int) -> KernelInputs:
    """The first ``batch`` samples, C-contiguous (one numba signature for every batch)."""
    jets = {"blade_frame", "hinge", "axis", "pitch_flap"}
    batched = {"shaft", "hinge_partial", "axis_partial"}
    fields = {}
    for name, value in inputs._asdict().items():
        if name in jets:
            value = np.ascontiguousarray(value[:, :batch])
        elif name in batched:
            value = np.ascontiguousarray(value[:batch])
        fields[name] = value
    return KernelInputs(**fields)


# ---------------------------------------------------------------------------------------------------- the kernels
def generalized_airloads_numpy(blade_frame, hinge, axis, shaft, pitch_flap, hinge_partial, axis_partial,
                               station_span, station_weight, station_twist, flight_speed, induced_velocity,
                               collective, density, chord, lift_curve_slope, drag_coefficient, speed_of_sound,
                               mach_limit):
    """Generalised airloads (B, n): the package's numpy code (reference)."""
    s = station_span
    point_velocity = hinge[1][..., None, :] + s[:, None] * axis[1][..., None, :]  # (B, Nb, K, 3)
    point_acceleration = hinge[2][..., None, :] + s[:, None] * axis[2][..., None, :]
    air = np.zeros_like(point_velocity)
    air[..., 0] = flight_speed
    air = air - induced_velocity * shaft[:, None, None, :]
    relative = air - point_velocity
    frame_t = np.swapaxes(blade_frame[0], -1, -2)  # inertial -> blade
    relative_blade = np.einsum("bmij,bmkj->bmki", frame_t, relative)
    acceleration_blade = np.einsum("bmij,bmkj->bmki", frame_t, point_acceleration)
    omega_matrix = blade_frame[1] @ frame_t  # omega~ = Cdot C^T
    omega_blade = np.empty(omega_matrix.shape[:-1])
    omega_blade[..., 0] = omega_matrix[..., 2, 1] - omega_matrix[..., 1, 2]
    omega_blade[..., 1] = omega_matrix[..., 0, 2] - omega_matrix[..., 2, 0]
    omega_blade[..., 2] = omega_matrix[..., 1, 0] - omega_matrix[..., 0, 1]
    omega_blade = 0.5 * omega_blade
    omega_blade_b = np.einsum("bmij,bmj->bmi", frame_t, omega_blade)
    pitch = collective + station_twist + pitch_flap[0][..., None]  # (B, Nb, K)
    pitch_rate = omega_blade_b[..., 0][..., None] + pitch_flap[1][..., None]
    cos_p, sin_p = np.cos(pitch), np.sin(pitch)
    w_y = cos_p * relative_blade[..., 1] + sin_p * relative_blade[..., 2]
    w_z = -sin_p * relative_blade[..., 1] + cos_p * relative_blade[..., 2]
    a_z = -sin_p * acceleration_blade[..., 1] + cos_p * acceleration_blade[..., 2]
    speed = np.sqrt(w_y * w_y + w_z * w_z)
    angle_of_attack = np.arctan2(w_z, -w_y)
    mach = np.minimum(speed / speed_of_sound, mach_limit)
    lift_slope = lift_curve_slope * (1.0 / np.sqrt(1.0 - mach * mach))
    half_rho_u_c = 0.5 * density * speed * chord
    lift_coefficient = lift_slope * angle_of_attack
    f_y = half_rho_u_c * (lift_coefficient * w_z + drag_coefficient * w_y)
    f_z = half_rho_u_c * (-lift_coefficient * w_y + drag_coefficient * w_z)
    semichord = 0.5 * chord
    f_z = f_z + np.pi * density * semichord**2 * (speed * pitch_rate - a_z)
    force_blade = np.stack([np.zeros_like(f_y), cos_p * f_y - sin_p * f_z, sin_p * f_y + cos_p * f_z], axis=-1)
    force = np.einsum("bmij,bmkj->bmki", blade_frame[0], force_blade) * station_weight[:, None]  # (B, Nb, K, 3)
    total_hinge = force.sum(axis=2)  # (B, Nb, 3)
    total_axis = np.einsum("bmkj,k->bmj", force, s)
    return np.einsum("bimk,bmk->bi", hinge_partial, total_hinge) + np.einsum("bimk,bmk->bi", axis_partial, total_axis)


def generalized_airloads_jax(blade_frame, hinge, axis, shaft, pitch_flap, hinge_partial, axis_partial,
                             station_span, station_weight, station_twist, flight_speed, induced_velocity,
                             collective, density, chord, lift_curve_slope, drag_coefficient, speed_of_sound,
                             mach_limit):
    """Generalised airloads (B, n): vectorised jnp code (functional, no in-place writes)."""
    s = station_span
    point_velocity = hinge[1][..., None, :] + s[:, None] * axis[1][..., None, :]  # (B, Nb, K, 3)
    point_acceleration = hinge[2][..., None, :] + s[:, None] * axis[2][..., None, :]
    free_stream = flight_speed * jnp.array([1.0, 0.0, 0.0])
    relative = free_stream - induced_velocity * shaft[:, None, None, :] - point_velocity
    frame_t = jnp.swapaxes(blade_frame[0], -1, -2)
    relative_blade = jnp.einsum("bmij,bmkj->bmki", frame_t, relative)
    acceleration_blade = jnp.einsum("bmij,bmkj->bmki", frame_t, point_acceleration)
    omega_matrix = blade_frame[1] @ frame_t
    omega_blade = 0.5 * jnp.stack([
        omega_matrix[..., 2, 1] - omega_matrix[..., 1, 2],
        omega_matrix[..., 0, 2] - omega_matrix[..., 2, 0],
        omega_matrix[..., 1, 0] - omega_matrix[..., 0, 1],
    ], axis=-1)
    omega_blade_b = jnp.einsum("bmij,bmj->bmi", frame_t, omega_blade)
    pitch = collective + station_twist + pitch_flap[0][..., None]
    pitch_rate = omega_blade_b[..., 0][..., None] + pitch_flap[1][..., None]
    cos_p, sin_p = jnp.cos(pitch), jnp.sin(pitch)
    w_y = cos_p * relative_blade[..., 1] + sin_p * relative_blade[..., 2]
    w_z = -sin_p * relative_blade[..., 1] + cos_p * relative_blade[..., 2]
    a_z = -sin_p * acceleration_blade[..., 1] + cos_p * acceleration_blade[..., 2]
    speed = jnp.sqrt(w_y * w_y + w_z * w_z)
    angle_of_attack = jnp.arctan2(w_z, -w_y)
    mach = jnp.minimum(speed / speed_of_sound, mach_limit)
    lift_slope = lift_curve_slope * (1.0 / jnp.sqrt(1.0 - mach * mach))
    half_rho_u_c = 0.5 * density * speed * chord
    lift_coefficient = lift_slope * angle_of_attack
    f_y = half_rho_u_c * (lift_coefficient * w_z + drag_coefficient * w_y)
    f_z = half_rho_u_c * (-lift_coefficient * w_y + drag_coefficient * w_z)
    semichord = 0.5 * chord
    f_z = f_z + jnp.pi * density * semichord**2 * (speed * pitch_rate - a_z)
    force_blade = jnp.stack([jnp.zeros_like(f_y), cos_p * f_y - sin_p * f_z, sin_p * f_y + cos_p * f_z], axis=-1)
    force = jnp.einsum("bmij,bmkj->bmki", blade_frame[0], force_blade) * station_weight[:, None]
    total_hinge = force.sum(axis=2)
    total_axis = jnp.einsum("bmkj,k->bmj", force, s)
    return (jnp.einsum("bimk,bmk->bi", hinge_partial, total_hinge)
            + jnp.einsum("bimk,bmk->bi", axis_partial, total_axis))


@numba.njit(cache=True)
def generalized_airloads_numba(blade_frame, hinge, axis, shaft, pitch_flap, hinge_partial, axis_partial,
                               station_span, station_weight, station_twist, flight_speed, induced_velocity,
                               collective, density, chord, lift_curve_slope, drag_coefficient, speed_of_sound,
                               mach_limit):
    """Generalised airloads (B, n): explicit loops over samples, blades, stations."""
    batch = blade_frame.shape[1]
    blades = blade_frame.shape[2]
    stations = station_span.shape[0]
    coordinates = hinge_partial.shape[1]
    generalized = np.zeros((batch, coordinates))
    relative = np.empty(3)
    acceleration = np.empty(3)
    total_hinge = np.empty(3)
    total_axis = np.empty(3)
    apparent_mass = np.pi * density * (0.5 * chord) ** 2
    for b in range(batch):
        for m in range(blades):
            frame = blade_frame[0, b, m]
            frame_rate = blade_frame[1, b, m]
            # omega~ = Cdot C^T; only the blade-x (pitch) component of omega enters
            omega_x = 0.0
            omega_y = 0.0
            omega_z = 0.0
            for column in range(3):
                omega_x += frame_rate[2, column] * frame[1, column] - frame_rate[1, column] * frame[2, column]
                omega_y += frame_rate[0, column] * frame[2, column] - frame_rate[2, column] * frame[0, column]
                omega_z += frame_rate[1, column] * frame[0, column] - frame_rate[0, column] * frame[1, column]
            blade_pitch_rate = 0.5 * (frame[0, 0] * omega_x + frame[1, 0] * omega_y + frame[2, 0] * omega_z)
            pitch_rate = blade_pitch_rate + pitch_flap[1, b, m]
            for i in range(3):
                total_hinge[i] = 0.0
                total_axis[i] = 0.0
            for k in range(stations):
                s = station_span[k]
                for i in range(3):
                    free_stream = flight_speed if i == 0 else 0.0
                    velocity = hinge[1, b, m, i] + s * axis[1, b, m, i]
                    relative[i] = (free_stream - induced_velocity * shaft[b, i]) - velocity
                    acceleration[i] = hinge[2, b, m, i] + s * axis[2, b, m, i]
                relative_y = frame[0, 1] * relative[0] + frame[1, 1] * relative[1] + frame[2, 1] * relative[2]
                relative_z = frame[0, 2] * relative[0] + frame[1, 2] * relative[1] + frame[2, 2] * relative[2]
                acceleration_y = (frame[0, 1] * acceleration[0] + frame[1, 1] * acceleration[1]
                                  + frame[2, 1] * acceleration[2])
                acceleration_z = (frame[0, 2] * acceleration[0] + frame[1, 2] * acceleration[1]
                                  + frame[2, 2] * acceleration[2])
                pitch = collective + station_twist[k] + pitch_flap[0, b, m]
                cos_p = np.cos(pitch)
                sin_p = np.sin(pitch)
                w_y = cos_p * relative_y + sin_p * relative_z
                w_z = -sin_p * relative_y + cos_p * relative_z
                a_z = -sin_p * acceleration_y + cos_p * acceleration_z
                speed = np.sqrt(w_y * w_y + w_z * w_z)
                angle_of_attack = np.arctan2(w_z, -w_y)
                mach = min(speed / speed_of_sound, mach_limit)
                lift_slope = lift_curve_slope * (1.0 / np.sqrt(1.0 - mach * mach))
                half_rho_u_c = 0.5 * density * speed * chord
                lift_coefficient = lift_slope * angle_of_attack
                f_y = half_rho_u_c * (lift_coefficient * w_z + drag_coefficient * w_y)
                f_z = half_rho_u_c * (-lift_coefficient * w_y + drag_coefficient * w_z)
                f_z = f_z + apparent_mass * (speed * pitch_rate - a_z)
                force_blade_y = cos_p * f_y - sin_p * f_z
                force_blade_z = sin_p * f_y + cos_p * f_z
                for i in range(3):
                    force = (frame[i, 1] * force_blade_y + frame[i, 2] * force_blade_z) * station_weight[k]
                    total_hinge[i] += force
                    total_axis[i] += force * s
            for coordinate in range(coordinates):
                projected = 0.0
                for i in range(3):
                    projected += (hinge_partial[b, coordinate, m, i] * total_hinge[i]
                                  + axis_partial[b, coordinate, m, i] * total_axis[i])
                generalized[b, coordinate] += projected
    return generalized


generalized_airloads_jit = jax.jit(generalized_airloads_jax)


def velocity_jacobian_jax(blade_frame, hinge, axis, shaft, pitch_flap, hinge_partial, axis_partial, *constants):
    """dQ/d(hinge velocity, axis velocity) (B, n, 2 Nb 3) by forward-mode AD, vmapped over the samples."""

    def one_sample(hinge_velocity, axis_velocity, frame, hinge_jet, axis_jet, shaft_axis, pitch_flap_jet,
                   hinge_partial_velocity, axis_partial_velocity):
        forces = generalized_airloads_jax(
            frame[:, None], hinge_jet.at[1].set(hinge_velocity)[:, None], axis_jet.at[1].set(axis_velocity)[:, None],
            shaft_axis[None], pitch_flap_jet[:, None], hinge_partial_velocity[None], axis_partial_velocity[None],
            *constants,
        )
        return forces[0]

    jacobian = jax.vmap(jax.jacfwd(one_sample, argnums=(0, 1)), in_axes=(0, 0, 1, 1, 1, 0, 1, 0, 0))
    by_hinge, by_axis = jacobian(hinge[1], axis[1], blade_frame, hinge, axis, shaft, pitch_flap, hinge_partial,
                                 axis_partial)
    batch, coordinates = by_hinge.shape[:2]
    return jnp.concatenate([by_hinge.reshape(batch, coordinates, -1), by_axis.reshape(batch, coordinates, -1)], -1)


velocity_jacobian_jit = jax.jit(velocity_jacobian_jax)


def velocity_jacobian_finite_differences(kernel: Callable, inputs: KernelInputs) -> np.ndarray:
    """dQ/d(hinge velocity, axis velocity) (B, n, 2 Nb 3) by central differences: 2 kernel calls per input."""
    columns = []
    for name in ("hinge", "axis"):
        jet = getattr(inputs, name)
        for blade in range(jet.shape[2]):
            for component in range(3):
                velocity = jet[1, :, blade, component]
                step = FINITE_DIFFERENCE_RELATIVE_STEP * max(1.0, float(np.max(np.abs(velocity))))
                plus, minus = jet.copy(), jet.copy()
                plus[1, :, blade, component] += step
                minus[1, :, blade, component] -= step
                taken = plus[1, :, blade, component] - minus[1, :, blade, component]  # (B,), the steps represented
                difference = kernel(*inputs._replace(**{name: plus})) - kernel(*inputs._replace(**{name: minus}))
                columns.append(difference / taken[:, None])
    return np.stack(columns, axis=-1)


def jax_arguments(inputs: KernelInputs, state_on_device: bool) -> KernelInputs:
    """The constants as float64 device arrays (made once per model), the state arrays on the device or as numpy."""
    return KernelInputs(*[
        jax.device_put(np.asarray(value, dtype=float)) if name in CONSTANT_FIELDS or state_on_device else value
        for name, value in inputs._asdict().items()
    ])


# --------------------------------------------------------------------------------------------------- measurement
def relative_difference(value, reference) -> float:
    """max |value - reference| / max |reference|."""
    value, reference = np.asarray(value), np.asarray(reference)
    return float(np.max(np.abs(value - reference)) / np.max(np.abs(reference)))


def median_seconds_per_call(calls: dict, repeats: int) -> dict:
    """Median over ``repeats`` of the mean time per call of each callable, in loops lasting at least
    MINIMUM_REPEAT_SECONDS; the callables take turns within every repeat, so a change of load hits them alike."""
    loops = {}
    for key, call in calls.items():
        call()
        started = time.perf_counter()
        call()
        loops[key] = max(1, int(MINIMUM_REPEAT_SECONDS / max(time.perf_counter() - started, 1e-7)))
    times = {key: [] for key in calls}
    for _ in range(repeats):
        for key, call in calls.items():
            started = time.perf_counter()
            for _ in range(loops[key]):
                call()
            times[key].append((time.perf_counter() - started) / loops[key])
    return {key: statistics.median(values) for key, values in times.items()}


def seconds(call: Callable) -> float:
    started = time.perf_counter()
    call()
    return time.perf_counter() - started


# ------------------------------------------------------------------------------------ fresh-process first calls
def in_fresh_process(backend: str, cache_directory: str, repeats: int) -> dict:
    """Run in a subprocess: first-call times of one backend in a fresh interpreter, or (``jax-async``) the JAX time
    per call with the default asynchronous dispatch."""
    inputs = make_inputs(max(BATCHES))
    if backend == "jax-async":
        host_state = {batch: jax_arguments(batch_slice(inputs, batch), False) for batch in BATCHES}
        device_state = {batch: jax_arguments(batch_slice(inputs, batch), True) for batch in BATCHES}
        calls = {}
        for batch in BATCHES:
            calls[f"jax {batch}"] = lambda batch=batch: np.asarray(generalized_airloads_jit(*host_state[batch]))
            calls[f"jax, device in {batch}"] = (
                lambda batch=batch: generalized_airloads_jit(*device_state[batch]).block_until_ready())
        return median_seconds_per_call(calls, repeats)
    if backend == "numba":
        sample = batch_slice(inputs, JACOBIAN_BATCH)
        first = seconds(lambda: generalized_airloads_numba(*sample))
        second = seconds(lambda: generalized_airloads_numba(*sample))
        return {"import": NUMBA_IMPORT_SECONDS, "first": first, "second": second}
    jax.config.update("jax_compilation_cache_dir", cache_directory)
    jax.config.update("jax_persistent_cache_min_compile_time_secs", 0.0)
    jax.config.update("jax_persistent_cache_min_entry_size_bytes", 0)
    result = {"import": JAX_IMPORT_SECONDS}
    for batch in BATCHES:
        sample = jax_arguments(batch_slice(inputs, batch), False)
        result[f"first {batch}"] = seconds(lambda: np.asarray(generalized_airloads_jit(*sample)))
    sample = jax_arguments(batch_slice(inputs, JACOBIAN_BATCH), False)
    result["jacobian"] = seconds(lambda: np.asarray(velocity_jacobian_jit(*sample)))
    return result


def fresh_process(backend: str, cache_directory: str, repeats: int) -> dict:
    """This script in a new interpreter (``--fresh-process``); numba's cache directory set through the environment."""
    environment = dict(os.environ)
    if backend == "numba":
        environment["NUMBA_CACHE_DIR"] = cache_directory
    completed = subprocess.run(
        [sys.executable, os.path.abspath(__file__), "--fresh-process", backend, "--cache-directory", cache_directory,
         "--repeats", str(repeats)],
        env=environment, capture_output=True, text=True, check=True,
    )
    return json.loads(completed.stdout.strip().splitlines()[-1])


# ----------------------------------------------------------------------------------------------------------- main
def _idle_ticks() -> dict:
    ticks = {}
    with open("/proc/stat") as stat:
        for line in stat:
            fields = line.split()
            if fields[0].startswith("cpu") and fields[0] != "cpu":
                ticks[int(fields[0][3:])] = int(fields[4]) + int(fields[5])  # idle + iowait
    return ticks


def pin_to_one_core() -> int:
    """Restrict this process (and its subprocesses) to the allowed CPU idlest over half a second; returns it."""
    allowed = sorted(os.sched_getaffinity(0))
    before = _idle_ticks()
    time.sleep(0.5)
    after = _idle_ticks()
    core = max(allowed, key=lambda cpu: after.get(cpu, 0) - before.get(cpu, 0))
    os.sched_setaffinity(0, {core})
    return core


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=7, help="timing repeats (medians), at least 7")
    parser.add_argument("--fresh-process", choices=("numba", "jax", "jax-async"), help=argparse.SUPPRESS)
    parser.add_argument("--cache-directory", help=argparse.SUPPRESS)
    arguments = parser.parse_args()
    repeats = max(7, arguments.repeats)
    jax.config.update("jax_cpu_enable_async_dispatch", arguments.fresh_process == "jax-async")
    if arguments.fresh_process:
        print(json.dumps(in_fresh_process(arguments.fresh_process, arguments.cache_directory, repeats)))
        return
    started = time.perf_counter()
    core = pin_to_one_core()
    load = os.getloadavg()
    print(f"load average (1, 5, 15 min): {load[0]:.2f} {load[1]:.2f} {load[2]:.2f}; pinned to CPU {core} of "
          f"{os.cpu_count()}; numpy {np.__version__}, jax {jax.__version__}, numba {numba.__version__}")
    print(f"kernel: Nb = {BLADE_COUNT}, K = {STATION_COUNT}, n = {COORDINATE_COUNT}; medians of {repeats}")
    full = make_inputs(max(BATCHES))
    inputs = {batch: batch_slice(full, batch) for batch in BATCHES}
    host_state = {batch: jax_arguments(inputs[batch], False) for batch in BATCHES}
    device_state = {batch: jax_arguments(inputs[batch], True) for batch in BATCHES}

    first_call_jax = {batch: seconds(lambda: np.asarray(generalized_airloads_jit(*host_state[batch])))
                      for batch in BATCHES}
    first_call_numba_here = seconds(lambda: generalized_airloads_numba(*inputs[1]))

    print(f"\n1. agreement with numpy, max |Q - Q_numpy| / max |Q_numpy| (asserted <= {AGREEMENT_TOLERANCE:g})")
    reference = {batch: generalized_airloads_numpy(*inputs[batch]) for batch in BATCHES}
    assert all(np.all(np.isfinite(forces)) for forces in reference.values())
    for batch in BATCHES:
        jax_difference = relative_difference(generalized_airloads_jit(*host_state[batch]), reference[batch])
        numba_difference = relative_difference(generalized_airloads_numba(*inputs[batch]), reference[batch])
        print(f"   B = {batch:4d}: jax {jax_difference:8.1e}   numba {numba_difference:8.1e}   "
              f"(max |Q| = {np.max(np.abs(reference[batch])):.3g})")
        for name, difference in (("jax", jax_difference), ("numba", numba_difference)):
            assert difference <= AGREEMENT_TOLERANCE, f"{name} differs from numpy by {difference:.2e} at B = {batch}"

    print("\n2. time per call [us] (ratio numpy / backend)")
    calls = {
        "numpy": lambda batch: (lambda: generalized_airloads_numpy(*inputs[batch])),
        "jax": lambda batch: (lambda: np.asarray(generalized_airloads_jit(*host_state[batch]))),
        "jax, device in": lambda batch: (lambda: generalized_airloads_jit(*device_state[batch]).block_until_ready()),
        "numba": lambda batch: (lambda: generalized_airloads_numba(*inputs[batch])),
    }
    medians = median_seconds_per_call(
        {(name, batch): make(batch) for name, make in calls.items() for batch in BATCHES}, repeats)
    per_call = {name: {batch: medians[name, batch] for batch in BATCHES} for name in calls}
    print("   " + f"{'backend':<24}" + "".join(f"{f'B = {batch}':>22}" for batch in BATCHES))
    for name, times in per_call.items():
        cells = "".join(f"{times[batch] * 1e6:12.1f} ({per_call['numpy'][batch] / times[batch]:5.2f} x)"
                        for batch in BATCHES)
        print(f"   {name:<24}{cells}")
    asynchronous = fresh_process("jax-async", "", repeats)
    for name in ("jax", "jax, device in"):
        cells = "".join(f"{asynchronous[f'{name} {batch}'] * 1e6:12.1f} "
                        f"({per_call['numpy'][batch] / asynchronous[f'{name} {batch}']:5.2f} x)" for batch in BATCHES)
        print(f"   {name + ' (async)':<24}{cells}")
    print("   (async: JAX's default asynchronous CPU dispatch, in a fresh process; ratios to the numpy times above)")

    print("\n3. compile costs [s]")
    print("   jax first call in this process (trace + lower + compile + run), per batch shape: "
          + ", ".join(f"B = {batch}: {first_call_jax[batch]:.3f}" for batch in BATCHES))
    numba_source = "loaded from" if sum(generalized_airloads_numba.stats.cache_hits.values()) else "compiled into"
    print(f"   numba first call in this process ({numba_source} {generalized_airloads_numba.stats.cache_path}; one "
          f"compilation serves every B): {first_call_numba_here:.3f}")
    fresh = {}
    for backend in ("numba", "jax"):
        with tempfile.TemporaryDirectory(prefix=f"bench-{backend}-cache-") as cache_directory:
            fresh[backend] = {state: fresh_process(backend, cache_directory, repeats) for state in ("cold", "warm")}
    for state in ("cold", "warm"):
        numba_times = fresh["numba"][state]
        print(f"   fresh process, {state} numba cache: import {numba_times['import']:.3f}, first call (B = 8) "
              f"{numba_times['first']:.3f}, second call {numba_times['second'] * 1e3:.3f} ms")
    for state in ("cold", "warm"):
        jax_times = fresh["jax"][state]
        shapes = ", ".join(f"B = {batch}: {jax_times[f'first {batch}']:.3f}" for batch in BATCHES)
        print(f"   fresh process, {state} jax persistent cache: import {jax_times['import']:.3f}, first calls "
              f"{shapes}; jacfwd (B = 8) {jax_times['jacobian']:.3f}")

    print(f"\n4. Jacobian dQ/d(hinge velocity, axis velocity) at B = {JACOBIAN_BATCH} "
          f"({2 * BLADE_COUNT * 3} inputs per sample, {4 * BLADE_COUNT * 3} kernel calls for central differences)")
    sample = inputs[JACOBIAN_BATCH]
    jax_sample = host_state[JACOBIAN_BATCH]
    jacobian_first = seconds(lambda: np.asarray(velocity_jacobian_jit(*jax_sample)))
    jacobian_jax = np.asarray(velocity_jacobian_jit(*jax_sample))
    jacobian_numba = velocity_jacobian_finite_differences(generalized_airloads_numba, sample)
    jacobian_numpy = velocity_jacobian_finite_differences(generalized_airloads_numpy, sample)
    jacobian_times = median_seconds_per_call({
        "jax jacfwd": lambda: np.asarray(velocity_jacobian_jit(*jax_sample)),
        "numba FD": lambda: velocity_jacobian_finite_differences(generalized_airloads_numba, sample),
        "numpy FD": lambda: velocity_jacobian_finite_differences(generalized_airloads_numpy, sample),
    }, repeats)
    jax_versus_fd = relative_difference(jacobian_jax, jacobian_numpy)
    numba_versus_numpy_fd = relative_difference(jacobian_numba, jacobian_numpy)
    print(f"   shape {jacobian_jax.shape}; jax jacfwd first call (compile) {jacobian_first:.3f} s")
    print("   times [us]: " + ", ".join(f"{name} {value * 1e6:.1f}" for name, value in jacobian_times.items()))
    print(f"   agreement: jax jacfwd vs numpy FD {jax_versus_fd:.1e}, numba FD vs numpy FD {numba_versus_numpy_fd:.1e}")
    assert jax_versus_fd <= 1e-5, f"jacfwd differs from the finite differences by {jax_versus_fd:.2e}"

    print("\nsummary (times per call [us], ratio numpy / backend in brackets; compile [s]: first call at B = 8 in a "
          "fresh process, cold / warm on-disk cache)")
    header = (f"   {'backend':<24}" + "".join(f"{f'B = {batch}':>20}" for batch in BATCHES)
              + f"{'compile cold/warm':>20}{f'Jacobian B = {JACOBIAN_BATCH}':>18}")
    print(header)
    jax_compile = "/".join(f"{fresh['jax'][state]['first 8']:.2f}" for state in ("cold", "warm"))
    numba_compile = "/".join(f"{fresh['numba'][state]['first']:.2f}" for state in ("cold", "warm"))
    summary = {
        "numpy": ("-", jacobian_times["numpy FD"], "FD"),
        "jax": (jax_compile, jacobian_times["jax jacfwd"], "jacfwd"),
        "jax, device in": (jax_compile, None, ""),
        "numba": (numba_compile, jacobian_times["numba FD"], "FD"),
    }
    for name, (compile_cell, jacobian_time, method) in summary.items():
        times = per_call[name]
        cells = "".join(f"{times[batch] * 1e6:11.1f} ({per_call['numpy'][batch] / times[batch]:5.2f})"
                        for batch in BATCHES)
        jacobian_cell = "" if jacobian_time is None else f"{jacobian_time * 1e6:9.1f} {method}"
        print(f"   {name:<24}{cells}{compile_cell:>20}{jacobian_cell:>18}")
    print(f"total run time {time.perf_counter() - started:.0f} s")


if __name__ == "__main__":
    main()
