"""Floquet analysis of a periodic linear system x' = A(t) x, A(t + T) = A(t).

Monodromy matrix
    Phi(T), the state transition matrix over one period, is computed with the sixth-order Magnus integrator on
    three Gauss-Legendre nodes per step (Blanes, Casas & Ros, "Improved high order integrators based on the Magnus
    expansion", BIT 40 (2000) 434-450; Blanes, Casas, Oteo & Ros, "The Magnus expansion and some of its applications",
    Phys. Rep. 470 (2009) 151-238, eq. (4.14)): with A_i = A(t_n + c_i h), c = 1/2 - sqrt(15)/10, 1/2,
    1/2 + sqrt(15)/10,

        a1 = h A_2,  a2 = (sqrt(15) h / 3)(A_3 - A_1),  a3 = (10 h / 3)(A_3 - 2 A_2 + A_1),
        C1 = [a1, a2],  C2 = -(1/60) [a1, 2 a3 + C1],
        Omega = a1 + a3 / 12 + (1/240) [-20 a1 - a3 + C1, a2 + C2],    Phi(t_n + h) = exp(Omega) Phi(t_n).

    All the step exponents of a level are formed at once (the node values come from one matrix product when A is a
    :class:`~ident.periodic_matrix.PeriodicMatrix`), exponentiated in batches by a truncated Taylor series with
    scaling and squaring, and multiplied in time order by pairwise (tree) reduction. A constant power-of-two diagonal
    balancing D^-1 A D (Parlett & Reinsch 1969, via ``scipy.linalg.matrix_balance``) is applied first; it is exact in
    floating point and keeps the step exponents' norms, hence the squaring counts, small for second-order structural
    systems whose stiffness block dominates the 1-norm.

    The method is time-symmetric, so the global error has an asymptotic expansion in even powers h^6, h^8, ...
    (Hairer, Norsett & Wanner, "Solving Ordinary Differential Equations I", 2nd ed., Springer 1993, sec. II.8-9, for
    symmetric one-step methods; Magnus integrators: Hairer, Lubich & Wanner, "Geometric Numerical Integration", 2nd
    ed., Springer 2006, sec. IV.7). Adaptive mode (``steps=None``): the step count starts at eigenvector_samples/4
    (raised if h ||A|| would exceed 16) and doubles; the levels form a Romberg table T_{k,j+1} = T_{k,j} + (T_{k,j} -
    T_{k-1,j}) / (2^(6+2j) - 1) (at most 4 columns). Once the level has at least eigenvector_samples steps, the
    returned monodromy is T_{k,k-1} (which never uses the coarsest level) and its error estimate is twice the largest
    multiplier difference between T_{k,k} and T_{k,k-1}, relative to max(1, |Lambda|). The factor 2 covers the
    ratio of true to estimated error, measured between 0.2 and 1.4 on rotor-like, random and Mathieu systems.
    Doubling stops when the estimate is below ``tolerance``, when the monodromy itself has stopped changing (at
    rounding level; this is what happens for defective multipliers, whose perturbation grows like the square root
    of the matrix error), or at ``maximum_steps``; a level that overflows restarts the table. Fixed mode (``steps``
    given): the raw level with that many steps, and the step-halving estimate |Lambda_m - Lambda_(m/2)| / 63.

    Blade passages: where A(t + T/N) = S A(t) S^-1 (an N-bladed rotor in axial flight, S the signed permutation of
    one blade passage; ``passage_symmetry``), only the first passage of each level is integrated: y(t) =
    S^-1 x(t + T/N) solves the same equation, so Phi(t + T/N) = S Phi(t) S^-1 Phi(T/N) and Phi(T) = S^N (S^-1
    Phi(T/N))^N; the later passages' sample propagators are S^k B S^-k. The Romberg table and its estimate act on
    the composed monodromy as on the integrated one (the composition is a smooth function of Phi(T/N)).

    Why this scheme (``bench/bench_floquet.py``, rotor-like system, n = 26): to reach 1e-8 on the multipliers the
    sixth-order scheme with one Richardson step needs 64 steps against 128 for the fourth-order commutator scheme
    (one exponential and one commutator per step instead of three commutators), and at 1e-10 128 against 512; the
    commutator-free fourth-order scheme needs two exponentials per step; a sixth-order step costs 1.4 to 1.7 times a
    fourth-order one. SciPy's ``expm`` costs 3 to 8 times the batched Taylor exponential below on a step exponent.

Exponents and the branch rule
    The multipliers Lambda_k are the eigenvalues of Phi(T); the principal exponent is s0 = ln(Lambda) / T. The
    imaginary part is known only modulo Omega = 2 pi / T. Following the paper's sec. IV (after Peters & Hohenemser,
    J. Am. Helicopter Soc. 16(2) 1971, and Singh & Chopra), the branch is picked from the dominant harmonic of the
    periodic eigenvector: p0(t) = Phi(t) v exp(-s0 t) is T-periodic; its discrete Fourier coefficients c_j over the
    M sample times t_j = j T / M, weighted per state component by ``harmonic_weights`` w_i, give the harmonic energy
    E_j = sum_i w_i |c_ij|^2; with j* = argmax E_j, s = s0 + i j* Omega and p(t) = p0(t) exp(-i j* Omega t), so
    x(t) = exp(s t) p(t). For a real system the complex multipliers come in conjugate pairs: the branch is chosen on
    one member and its partner gets the conjugate exponent and eigenvector; the member with non-negative frequency is
    the representative. A real multiplier (|Im Lambda| <= real_multiplier_tolerance |Lambda|) of a real system has
    s0 = ln|Lambda| / T (Lambda > 0) or ln|Lambda| / T + i Omega / 2 (Lambda < 0) and, since E_j = E_-j (E_j =
    E_-1-j), j* is taken among j >= 0: the frequency is j* Omega or Omega/2 + j* Omega, never negative. Every real
    multiplier is representative, so a pair that has split on the real axis (a "1/rev divergence") reports both real
    branches. Ties are broken towards the smaller |frequency|.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
import scipy.linalg
from scipy.optimize import linear_sum_assignment

from ident.errors import IdentificationError
from ident.periodic_matrix import PeriodicMatrix

MAGNUS_ORDER = 6
"""Order p of the Magnus integrator: the raw monodromy error falls like (T / steps)^6."""

DEFECTIVE_CONDITION_NUMBER = 1.0e6
"""Eigenvalue condition number above which a multiplier is reported as (numerically) defective.

The condition number kappa = ||x|| ||y|| / |y^H x| (right and left eigenvectors x, y) bounds how far a perturbation
E of the monodromy moves the multiplier, |dLambda| <= kappa ||E|| (Wilkinson; Golub & Van Loan, "Matrix
Computations", 4th ed., sec. 7.2.2). A multiplier of a Jordan block computed in double precision has kappa of order
1/sqrt(machine epsilon) ~ 7e7; above 1e6 the multiplier is part of (or very close to) a Jordan block, its
eigenvector is nearly parallel to another one, and its value is only as accurate as kappa times the monodromy error.
"""

_SQRT15 = math.sqrt(15.0)
_GAUSS_NODES = np.array([0.5 - _SQRT15 / 10.0, 0.5, 0.5 + _SQRT15 / 10.0])
# Rows: the linear parts of the sixth-order Magnus exponent, in units of h, as weights of A(t_n + c_i h):
# a1, a2, 2 a3, (-20 a1 - a3) / 240, a1 + a3 / 12.
_A1 = np.array([0.0, 1.0, 0.0])
_A2 = np.array([-_SQRT15 / 3.0, 0.0, _SQRT15 / 3.0])
_A3 = np.array([10.0 / 3.0, -20.0 / 3.0, 10.0 / 3.0])
_NODE_WEIGHTS = np.array([_A1, _A2, 2.0 * _A3, (-20.0 * _A1 - _A3) / 240.0, _A1 + _A3 / 12.0])

_UNIT_ROUNDOFF = 2.0**-53
_ROUNDING_LEVEL = 1.0e3 * np.finfo(float).eps
_ROMBERG_MAXIMUM_COLUMNS = 4
_ERROR_ESTIMATE_SAFETY = 2.0
_MAXIMUM_STEP_NORM = 16.0
_WORKING_SET_ELEMENTS = 16384
_BALANCING_PROBE_TIMES = 8


def _taylor_radius(degree: int) -> float:
    """Largest 1-norm nu with sum_{k > degree} nu^k / k! <= 2^-53 (bound nu^(d+1)/(d+1)! / (1 - nu/(d+2)))."""
    low, high = 0.0, float(degree + 1)
    for _ in range(200):
        middle = 0.5 * (low + high)
        bound = math.exp((degree + 1) * math.log(middle) - math.lgamma(degree + 2)) / (1.0 - middle / (degree + 2))
        low, high = (middle, high) if bound <= _UNIT_ROUNDOFF else (low, middle)
    return low


@dataclass(frozen=True)
class _TaylorPlan:
    """Truncated Taylor series of degree ``degree`` evaluated by Paterson-Stockmeyer blocks of ``block`` powers.

    ``orders[i, p] = i * block + p`` is the power of X that X^p contributes to block i, and ``inverse_factorials``
    the matching Taylor coefficients 1 / order! (zero beyond the degree).
    """

    degree: int
    block: int
    radius: float
    orders: np.ndarray
    inverse_factorials: np.ndarray

    @classmethod
    def build(cls, degree: int, block: int) -> _TaylorPlan:
        block_count = degree // block + 1
        orders = np.arange(block_count)[:, None] * block + np.arange(block)[None, :]
        inverse_factorials = np.array(
            [[1.0 / math.factorial(order) if order <= degree else 0.0 for order in row] for row in orders]
        )
        for array in (orders, inverse_factorials):
            array.setflags(write=False)
        return cls(degree, block, _taylor_radius(degree), orders, inverse_factorials)

    @property
    def block_count(self) -> int:
        return self.degree // self.block + 1

    @property
    def products(self) -> int:
        """Matrix products: block-1 powers plus one Horner product per block (minus one if the top block is c I)."""
        return (self.block - 1) + self.degree // self.block - (1 if self.degree % self.block == 0 else 0)


_TAYLOR_PLANS = tuple(
    _TaylorPlan.build(degree, block) for degree, block in ((6, 3), (9, 3), (12, 4), (16, 4), (20, 5), (25, 5))
)


@dataclass(frozen=True)
class FloquetResult:
    """Floquet multipliers, exponents and periodic eigenvectors of x' = A(t) x.

    Modes are ordered by representative frequency; a conjugate partner directly follows its representative.

    Attributes:
        period: T, s.
        angular_frequency: Omega = 2 pi / T, rad/s.
        monodromy: Phi(T) (n, n), the Romberg-extrapolated state transition matrix over one period.
        multipliers: Lambda_k (n,), eigenvalues of the monodromy.
        principal_exponents: ln(Lambda_k) / T (n,), principal branch (imaginary part in (-Omega/2, Omega/2]), 1/s.
        exponents: s_k (n,): real part ln|Lambda_k| / T, imaginary part on the branch of the dominant harmonic, 1/s.
        dominant_harmonic: j*_k (n,) int: s_k = s0_k + i j*_k Omega, with s0_k the principal exponent (with the
            imaginary part set to 0 or Omega/2 for real multipliers of a real system).
        frequency: Im s_k (n,), rad/s.
        damping_ratio: -Re s_k / |s_k| (n,) (0 where |s_k| = 0).
        is_real_multiplier: |Im Lambda_k| <= real_multiplier_tolerance |Lambda_k| (n,).
        is_representative: (n,) one member of each conjugate pair (the one with non-negative frequency) and every
            real multiplier; for a complex system every mode.
        conjugate_partner: (n,) index of the conjugate partner (the mode itself when it has none).
        multiplier_condition_numbers: eigenvalue condition numbers kappa_k = ||x|| ||y|| / |y^H x| (n,).
        is_defective: kappa_k > DEFECTIVE_CONDITION_NUMBER (n,): numerically part of a Jordan block.
        sample_times: t_j = j T / M (M,), s.
        periodic_eigenvectors: p_k(t_j) (M, n, n), entry [j, :, k]; x_k(t) = exp(s_k t) p_k(t), p_k(0) = v_k of unit
            2-norm with its largest weighted component real and positive (exactly real for real multipliers of a
            real system on the j* = 0 branch).
        steps: Magnus steps per period of the finest level.
        matrix_evaluations: evaluations of A(t) made in total.
        error_estimate: estimated error of the multipliers, max_k |dLambda_k| / max(1, |Lambda_k|).
        monodromy_error_estimate: the same difference for the matrix, ||dPhi||_F / ||Phi||_F.
        converged: error_estimate <= tolerance.
        integrated_passages: N where the monodromy was composed from the first of N symmetric passages
            (``floquet``'s ``passage_symmetry``), 1 where the whole period was integrated.
    """

    period: float
    angular_frequency: float
    monodromy: np.ndarray
    multipliers: np.ndarray
    principal_exponents: np.ndarray
    exponents: np.ndarray
    dominant_harmonic: np.ndarray
    frequency: np.ndarray
    damping_ratio: np.ndarray
    is_real_multiplier: np.ndarray
    is_representative: np.ndarray
    conjugate_partner: np.ndarray
    multiplier_condition_numbers: np.ndarray
    is_defective: np.ndarray
    sample_times: np.ndarray
    periodic_eigenvectors: np.ndarray
    steps: int
    matrix_evaluations: int
    error_estimate: float
    monodromy_error_estimate: float
    converged: bool
    integrated_passages: int = 1

    def __post_init__(self) -> None:
        for value in vars(self).values():
            if isinstance(value, np.ndarray):
                value.setflags(write=False)


class _SystemMatrixSource:
    """Balanced node values of A(t): D^-1 A(t) D with a power-of-two diagonal D, and an evaluation counter."""

    def __init__(self, system_matrix: PeriodicMatrix | Callable[[float], np.ndarray], period: float) -> None:
        self.period = period
        self.evaluations = 0
        if isinstance(system_matrix, PeriodicMatrix):
            self._periodic = system_matrix
            self._callable = None
            self.dimension = system_matrix.dimension
            self.is_real = system_matrix.is_real
            envelope = np.sum(np.abs(system_matrix.cosine_coefficients), axis=0) + np.sum(
                np.abs(system_matrix.sine_coefficients), axis=0
            )
        else:
            self._periodic = None
            self._callable = system_matrix
            first = self._call(0.0, expected_dimension=None)
            self.dimension = first.shape[0]
            probe_times = period * np.arange(1, _BALANCING_PROBE_TIMES) / _BALANCING_PROBE_TIMES
            probes = [first] + [self._call(time, self.dimension) for time in probe_times]
            self.is_real = not any(np.iscomplexobj(probe) for probe in probes)
            envelope = np.sum(np.abs(np.stack(probes)), axis=0) / len(probes)
        _, (scaling, _) = scipy.linalg.matrix_balance(envelope, permute=False, separate=True)
        self.scaling = np.asarray(scaling, dtype=float)
        self._column_over_row = self.scaling[None, :] / self.scaling[:, None]
        self.norm_bound = float(np.max(np.sum(envelope * self._column_over_row, axis=0)))
        """1-norm of the balanced A: a bound of max_t ||A(t)|| for a PeriodicMatrix, the probes' mean otherwise."""
        if self._periodic is not None:
            harmonic_count = self._periodic.highest_harmonic + 1
            stacked = np.concatenate(
                [self._periodic.cosine_coefficients, self._periodic.sine_coefficients]
            ) * self._column_over_row
            self._stacked = stacked.reshape(2 * harmonic_count, self.dimension * self.dimension)
            self._harmonics = np.arange(harmonic_count)

    @property
    def dtype(self) -> np.dtype:
        return np.dtype(float) if self.is_real else np.dtype(complex)

    def _call(self, time: float, expected_dimension: int | None) -> np.ndarray:
        """A(time) from the callable, checked (square, same size as at t = 0, finite numbers)."""
        value = np.asarray(self._callable(float(time)))
        self.evaluations += 1
        if value.ndim != 2 or value.shape[0] != value.shape[1] or value.shape[0] < 1:
            raise IdentificationError(
                f"system_matrix({time!r}) must return a square (n, n) array, got shape {value.shape}"
            )
        if expected_dimension is not None and value.shape[0] != expected_dimension:
            raise IdentificationError(
                f"system_matrix({time!r}) returned shape {value.shape}, expected ({expected_dimension}, "
                f"{expected_dimension}) as at t = 0"
            )
        numeric = any(np.issubdtype(value.dtype, kind) for kind in (np.floating, np.complexfloating, np.integer))
        if not numeric or not np.all(np.isfinite(value)):
            raise IdentificationError(f"system_matrix({time!r}) must return finite real or complex numbers")
        if np.iscomplexobj(value) and not np.any(value.imag):
            value = value.real
        return value

    def value_at(self, time: float) -> np.ndarray:
        """A(time), unbalanced (the PeriodicMatrix evaluated, or the callable called and checked)."""
        if self._periodic is not None:
            return np.asarray(self._periodic(time))
        return self._call(time, self.dimension)

    def write_linear_parts(self, start_times: np.ndarray, step: float, out: np.ndarray) -> None:
        """The five linear parts of the Magnus exponent (``_NODE_WEIGHTS`` rows) per step into out (m, 5, n, n)."""
        count = start_times.shape[0]
        node_times = (start_times[:, None] + _GAUSS_NODES[None, :] * step).ravel()
        weights = _NODE_WEIGHTS * step
        n = self.dimension
        if self._periodic is not None:
            self.evaluations += node_times.shape[0]
            phase = (2.0 * np.pi) * np.remainder(node_times / self.period, 1.0)
            angles = np.multiply.outer(phase, self._harmonics)
            basis = np.concatenate([np.cos(angles), np.sin(angles)], axis=1).reshape(count, 3, -1)
            # One small product per step keeps every BLAS call single-threaded.
            np.matmul(np.matmul(weights, basis), self._stacked, out=out.reshape(count, 5, n * n))
            return
        values = np.stack([self._call(time, n) for time in node_times]).reshape(count, 3, n, n)
        if self.is_real and np.iscomplexobj(values):
            raise IdentificationError(
                "system_matrix returned a complex matrix, but it was real at the balancing probe times t = k T / "
                f"{_BALANCING_PROBE_TIMES}; return a complex array at every time for a complex system"
            )
        np.einsum("ri,mijk->mrjk", weights, values * self._column_over_row, out=out)


class _StepWorkspace:
    """Buffers reused by every chunk of steps of one computation, and the two per-step kernels on them.

    Reusing the buffers avoids a fresh (page-faulting) allocation for every temporary of every chunk; on the
    benchmark machine that halves the time per step at n = 26. A chunk holds about 16384 matrix entries per buffer
    (24 steps at n = 26): larger chunks cost more first-touch page faults per call, smaller ones more Python
    overhead per step.
    """

    def __init__(self, chunk_steps: int, dimension: int, dtype: np.dtype) -> None:
        largest_block = max(plan.block for plan in _TAYLOR_PLANS)
        largest_block_count = max(plan.block_count for plan in _TAYLOR_PLANS)
        shape = (chunk_steps, dimension, dimension)
        self.dimension = dimension
        # The linear parts are dead once the Magnus exponents are formed, and the Taylor blocks live only inside
        # the exponential: they share one buffer.
        shared = np.empty((chunk_steps, max(5, largest_block_count), dimension, dimension), dtype=dtype)
        self.linear = shared[:, :5]
        self.blocks = shared
        # powers[:, 0] = I (set once), powers[:, p] = X^p: the identity enters the block products as a power.
        self.powers = np.empty((chunk_steps, largest_block + 1, dimension, dimension), dtype=dtype)
        self.powers[:, 0] = np.eye(dimension)
        self._ones = np.ones(dimension)
        self.first = np.empty(shape, dtype=dtype)
        self.second = np.empty(shape, dtype=dtype)
        self.third = np.empty(shape, dtype=dtype)
        self.fourth = np.empty(shape, dtype=dtype)
        self.magnitudes = np.empty(shape)

    def exponent_buffer(self, count: int) -> np.ndarray:
        """The (count, n, n) view holding the matrices X that :meth:`exponential` exponentiates."""
        return self.powers[:count, 1]

    def magnus_exponents(self, count: int) -> np.ndarray:
        """Sixth-order Magnus exponents (module docstring) of the first ``count`` linear parts, into the exponent
        buffer."""
        linear = self.linear[:count]
        a1, a2 = linear[:, 0], linear[:, 1]
        commutator_1, scratch = self.first[:count], self.second[:count]
        inner, commutator_2 = self.third[:count], self.fourth[:count]
        np.matmul(a1, a2, out=commutator_1)
        np.matmul(a2, a1, out=scratch)
        commutator_1 -= scratch
        np.add(linear[:, 2], commutator_1, out=inner)
        np.matmul(a1, inner, out=commutator_2)
        np.matmul(inner, a1, out=scratch)
        commutator_2 -= scratch
        commutator_2 *= -1.0 / 60.0
        commutator_2 += a2
        commutator_1 *= 1.0 / 240.0
        commutator_1 += linear[:, 3]
        exponent = self.exponent_buffer(count)
        np.matmul(commutator_1, commutator_2, out=exponent)
        np.matmul(commutator_2, commutator_1, out=scratch)
        exponent -= scratch
        exponent += linear[:, 4]
        return exponent

    def exponential(self, count: int) -> np.ndarray:
        """exp(X) of the exponent buffer X: Taylor polynomial with scaling and squaring, rounding-level truncation.

        The degree d and the number of squarings s minimise the matrix products subject to ||X||_1 / 2^s <= theta_d,
        the radius where the Taylor remainder bound is below 2^-53 (ties go to the higher degree, fewer squarings) (Moler & Van Loan, "Nineteen dubious ways to
        compute the exponential of a matrix, twenty-five years later", SIAM Rev. 45 (2003) 3-49, method 3). The
        polynomial is evaluated by Paterson & Stockmeyer's blocks (SIAM J. Comput. 2 (1973) 60-66), with the scaling
        2^-s folded into its coefficients; one (d, s) serves the whole chunk. The result is a view of a buffer.
        """
        n = self.dimension
        matrices = self.exponent_buffer(count)
        magnitudes = self.magnitudes[:count]
        np.abs(matrices, out=magnitudes)
        norm = float(np.max(self._ones @ magnitudes))
        best_plan, squarings, best_cost = _TAYLOR_PLANS[0], 0, math.inf
        for plan in _TAYLOR_PLANS:
            plan_squarings = max(0, math.ceil(math.log2(norm / plan.radius))) if norm > plan.radius else 0
            if plan.products + plan_squarings <= best_cost:
                best_plan, squarings, best_cost = plan, plan_squarings, plan.products + plan_squarings
        degree, block, block_count = best_plan.degree, best_plan.block, best_plan.block_count
        coefficients = best_plan.inverse_factorials * (0.5**squarings) ** best_plan.orders
        powers = self.powers[:count]
        for power in range(2, block + 1):
            np.matmul(powers[:, power - 1], matrices, out=powers[:, power])
        blocks = self.blocks[:count, :block_count]
        np.matmul(coefficients, powers[:, :block].reshape(count, block, n * n),
                  out=blocks.reshape(count, block_count, n * n))
        horner_variable = powers[:, block]
        result, workspace = self.first[:count], self.second[:count]
        if degree % block == 0:
            np.multiply(horner_variable, coefficients[block_count - 1, 0], out=result)
            result += blocks[:, block_count - 2]
            top = block_count - 3
        else:
            result[...] = blocks[:, block_count - 1]
            top = block_count - 2
        for block_index in range(top, -1, -1):
            np.matmul(result, horner_variable, out=workspace)
            np.add(workspace, blocks[:, block_index], out=result)
        for _ in range(squarings):
            np.matmul(result, result, out=workspace)
            result, workspace = workspace, result
        return result


def _ordered_product(factors: np.ndarray) -> np.ndarray:
    """F_{k-1} ... F_1 F_0 along axis -3 of ``factors`` (..., k, n, n) by pairwise reduction (F_0 first in time)."""
    while factors.shape[-3] > 1:
        count = factors.shape[-3]
        pairs = count // 2
        reduced = np.matmul(factors[..., 1 : 2 * pairs : 2, :, :], factors[..., 0 : 2 * pairs : 2, :, :])
        if count % 2:
            reduced = np.concatenate([reduced, factors[..., count - 1 :, :, :]], axis=-3)
        factors = reduced
    return factors[..., 0, :, :]


def _chunk_steps(dimension: int) -> int:
    """Steps per batch: about _WORKING_SET_ELEMENTS matrix entries per buffer (cache-sized, single-threaded BLAS)."""
    return int(np.clip(_WORKING_SET_ELEMENTS // (dimension * dimension), 2, 64))


def _block_propagators(source: _SystemMatrixSource, workspace: _StepWorkspace, steps: int,
                       block_count: int, computed_blocks: int | None = None) -> np.ndarray:
    """Balanced propagators over ``block_count`` equal consecutive blocks of a ``steps``-step level (b, n, n), or
    over the first ``computed_blocks`` of them only (then (computed_blocks, n, n))."""
    n = source.dimension
    step = source.period / steps
    block_steps = steps // block_count
    chunk_steps = workspace.linear.shape[0]
    block_count = block_count if computed_blocks is None else computed_blocks
    propagators = np.empty((block_count, n, n), dtype=source.dtype)

    def step_exponentials(first_step: int, count: int) -> np.ndarray:
        start_times = (first_step + np.arange(count)) * step
        source.write_linear_parts(start_times, step, workspace.linear[:count])
        workspace.magnus_exponents(count)
        return workspace.exponential(count)

    if block_steps <= chunk_steps:
        blocks_per_chunk = chunk_steps // block_steps
        for first_block in range(0, block_count, blocks_per_chunk):
            last_block = min(block_count, first_block + blocks_per_chunk)
            factors = step_exponentials(first_block * block_steps, (last_block - first_block) * block_steps)
            propagators[first_block:last_block] = _ordered_product(
                factors.reshape(last_block - first_block, block_steps, n, n)
            )
        return propagators
    for block_index in range(block_count):
        accumulated = None
        block_end = (block_index + 1) * block_steps
        for first_step in range(block_index * block_steps, block_end, chunk_steps):
            chunk = _ordered_product(step_exponentials(first_step, min(chunk_steps, block_end - first_step)))
            accumulated = chunk.copy() if accumulated is None else chunk @ accumulated
        propagators[block_index] = accumulated
    return propagators


def _matched_multiplier_difference(first: np.ndarray, second: np.ndarray) -> float:
    """max_k |lambda_k(first) - lambda_pi(k)(second)| / max(1, |lambda_k|), pi the optimal assignment."""
    eigenvalues_first = np.linalg.eigvals(first)
    eigenvalues_second = np.linalg.eigvals(second)
    distance = np.abs(eigenvalues_first[:, None] - eigenvalues_second[None, :])
    rows, columns = linear_sum_assignment(distance)
    return float(np.max(distance[rows, columns] / np.maximum(1.0, np.abs(eigenvalues_first[rows]))))


def _relative_matrix_difference(first: np.ndarray, second: np.ndarray) -> float:
    reference = np.linalg.norm(first)
    return float(np.linalg.norm(first - second) / reference) if reference > 0 else 0.0


def _validated_inputs(system_matrix, period, tolerance, steps, eigenvector_samples, real_multiplier_tolerance,
                      maximum_steps):
    """Checks every argument of :func:`floquet`; returns (period, steps, samples, maximum_steps)."""
    if not (isinstance(system_matrix, PeriodicMatrix) or callable(system_matrix)):
        raise IdentificationError(
            "system_matrix must be a PeriodicMatrix or a callable t -> (n, n) array, "
            f"got {type(system_matrix).__name__}"
        )
    try:
        period_value = float(period)
    except (TypeError, ValueError) as error:
        raise IdentificationError(f"period must be a positive number of seconds, got {period!r}") from error
    if not np.isfinite(period_value) or period_value <= 0.0:
        raise IdentificationError(f"period must be a positive finite number of seconds, got {period!r}")
    if isinstance(system_matrix, PeriodicMatrix) and not math.isclose(
        period_value, system_matrix.period, rel_tol=1e-12
    ):
        raise IdentificationError(
            f"period {period_value!r} s differs from system_matrix.period {system_matrix.period!r} s"
        )
    if not (isinstance(tolerance, (int, float)) and np.isfinite(tolerance) and 0.0 < tolerance < 1.0):
        raise IdentificationError(f"tolerance must be a number in (0, 1), got {tolerance!r}")
    if not (isinstance(real_multiplier_tolerance, (int, float)) and 0.0 <= real_multiplier_tolerance < 1.0):
        raise IdentificationError(
            f"real_multiplier_tolerance must be a number in [0, 1), got {real_multiplier_tolerance!r}"
        )
    if isinstance(eigenvector_samples, bool) or not isinstance(eigenvector_samples, (int, np.integer)) or (
        eigenvector_samples < 8 or eigenvector_samples % 4
    ):
        raise IdentificationError(
            f"eigenvector_samples must be an integer multiple of 4, at least 8, got {eigenvector_samples!r}"
        )
    if steps is not None and (
        isinstance(steps, bool) or not isinstance(steps, (int, np.integer)) or steps < 2 or steps % 2
    ):
        raise IdentificationError(f"steps must be None or an even integer >= 2, got {steps!r}")
    if isinstance(maximum_steps, bool) or not isinstance(maximum_steps, (int, np.integer)) or (
        maximum_steps < eigenvector_samples
    ):
        raise IdentificationError(
            f"maximum_steps must be an integer >= eigenvector_samples ({eigenvector_samples}), got {maximum_steps!r}"
        )
    return period_value, None if steps is None else int(steps), int(eigenvector_samples), int(maximum_steps)


def _validated_weights(harmonic_weights, dimension: int) -> np.ndarray:
    if harmonic_weights is None:
        return np.ones(dimension)
    weights = np.asarray(harmonic_weights, dtype=float)
    if weights.shape != (dimension,):
        raise IdentificationError(f"harmonic_weights must have shape ({dimension},), got {weights.shape}")
    if not np.all(np.isfinite(weights)) or np.any(weights < 0.0) or not np.any(weights > 0.0):
        raise IdentificationError("harmonic_weights must be finite, non-negative and not all zero")
    return weights


_SYMMETRY_TOLERANCE = 1e-9
"""Largest ||A(t + T/N) - S A(t) S^-1||_max / ||A||_max accepted as a passage symmetry (interpolants of symmetric
samples meet it to rounding, ~1e-14)."""


def _validated_symmetry(source: _SystemMatrixSource, symmetry, passages, samples: int,
                        steps: int | None) -> "_PassageSymmetry | None":
    """The checked passage symmetry of :func:`floquet` (None for passages = 1 without a matrix)."""
    if isinstance(passages, bool) or not isinstance(passages, (int, np.integer)) or passages < 1:
        raise IdentificationError(f"passages must be a whole number >= 1, got {passages!r}")
    if symmetry is None:
        if passages != 1:
            raise IdentificationError(f"passages = {passages} needs the passage_symmetry S with A(t + T/N) = "
                                      "S A(t) S^-1")
        return None
    matrix = np.asarray(symmetry, dtype=float)
    n = source.dimension
    if matrix.shape != (n, n) or not np.all(np.isfinite(matrix)):
        raise IdentificationError(f"passage_symmetry must be a finite ({n}, {n}) matrix, got shape {matrix.shape}")
    if passages == 1:
        return None
    if samples % (4 * passages) or (steps is not None and steps % (2 * passages)):
        raise IdentificationError(
            f"with {passages} passages eigenvector_samples must be a multiple of {4 * passages} and steps of "
            f"{2 * passages}, got {samples} and {steps}")
    inverse = np.linalg.inv(matrix)
    times = source.period * (np.arange(passages + 1) + 0.37) / (passages * (passages + 1))
    shift = source.period / passages
    for time in times:
        here, there = source.value_at(time), source.value_at(time + shift)
        scale = max(np.max(np.abs(here)), np.finfo(float).tiny)
        mismatch = np.max(np.abs(there - matrix @ here @ inverse)) / scale
        if mismatch > _SYMMETRY_TOLERANCE:
            raise IdentificationError(
                f"system_matrix does not have the passage symmetry: A(t + T/{passages}) differs from S A(t) S^-1 by "
                f"{mismatch:.2e} of max |A| at t = {time:.6g} s; give the symmetry the system has, or passages = 1")
    return _PassageSymmetry(matrix, int(passages), source.scaling)


class _PassageSymmetry:
    """A(t + T/N) = S A(t) S^-1 (``floquet``'s ``passage_symmetry``), in the balanced coordinates D^-1 S D.

    With y(t) = S^-1 x(t + T/N), y' = A(t) y, so Phi(t + T/N) = S Phi(t) S^-1 Phi(T/N): the propagator over a block of
    the (k+1)-th passage is S^k B S^-k of the block's in the first, and Phi(T) = S^N (S^-1 Phi(T/N))^N."""

    def __init__(self, symmetry: np.ndarray, passages: int, scaling: np.ndarray) -> None:
        self.balanced = symmetry * (scaling[None, :] / scaling[:, None])
        self.inverse = np.linalg.inv(self.balanced)
        self.power = np.linalg.matrix_power(self.balanced, passages)
        self.passages = passages

    def monodromy(self, first_passage: np.ndarray) -> np.ndarray:
        """Phi(T) from Phi(T/N) (balanced)."""
        reduced = self.inverse @ first_passage
        result = reduced
        for _ in range(self.passages - 1):
            result = reduced @ result
        return self.power @ result

    def blocks(self, first_passage_blocks: np.ndarray) -> np.ndarray:
        """The block propagators of the whole period (N k, n, n) from those of the first passage (k, n, n)."""
        parts, current = [first_passage_blocks], first_passage_blocks
        for _ in range(1, self.passages):
            current = self.balanced @ current @ self.inverse
            parts.append(current)
        return np.concatenate(parts)


def _level(source: _SystemMatrixSource, workspace: _StepWorkspace, steps: int, block_count: int,
           symmetry: _PassageSymmetry | None) -> tuple[np.ndarray, np.ndarray]:
    """(monodromy, block propagators) of a ``steps``-step level, balanced; with a passage symmetry only the first
    passage is integrated (at least one block per passage) and the blocks are those of the first passage
    (``_whole_period_blocks`` gives the rest where they are used)."""
    if symmetry is None:
        blocks = _block_propagators(source, workspace, steps, block_count)
        return _ordered_product(blocks), blocks
    block_count = max(block_count, symmetry.passages)
    first = _block_propagators(source, workspace, steps, block_count, block_count // symmetry.passages)
    return symmetry.monodromy(_ordered_product(first)), first


def _whole_period_blocks(blocks: np.ndarray, symmetry: _PassageSymmetry | None) -> np.ndarray:
    """The block propagators of the whole period from those ``_level`` returned."""
    return blocks if symmetry is None else symmetry.blocks(blocks)


@dataclass(frozen=True)
class _Monodromy:
    """Result of the integration: unbalanced monodromy, balanced sample propagators, counters, estimates."""

    monodromy: np.ndarray
    sample_propagators: np.ndarray
    steps: int
    error_estimate: float
    monodromy_error_estimate: float


def _integrate(source: _SystemMatrixSource, steps: int | None, samples: int, tolerance: float,
               maximum_steps: int, symmetry: _PassageSymmetry | None = None) -> _Monodromy:
    """Monodromy by Romberg-extrapolated step doubling (``steps`` None) or with exactly ``steps`` steps; with a
    passage symmetry, from the first passage of each level."""
    workspace = _StepWorkspace(_chunk_steps(source.dimension), source.dimension, source.dtype)
    with np.errstate(over="ignore", invalid="ignore"):
        return _integrate_levels(source, workspace, steps, samples, tolerance, maximum_steps, symmetry)


def _integrate_levels(source: _SystemMatrixSource, workspace: _StepWorkspace, steps: int | None, samples: int,
                      tolerance: float, maximum_steps: int, symmetry: _PassageSymmetry | None) -> _Monodromy:
    """Body of :func:`_integrate` (overflow of a too-coarse level is detected by the finiteness check)."""
    unbalance = source.scaling[:, None] / source.scaling[None, :]
    if steps is not None:
        aligned = steps % samples == 0
        monodromy, finest = _level(source, workspace, steps, samples if aligned else 1, symmetry)
        coarse, _ = _level(source, workspace, steps // 2, 1, symmetry)
        divisor = 2.0**MAGNUS_ORDER - 1.0
        error = _matched_multiplier_difference(monodromy, coarse) / divisor
        matrix_error = _relative_matrix_difference(monodromy, coarse) / divisor
        if not aligned:
            _, finest = _level(source, workspace, samples * math.ceil(steps / samples), samples, symmetry)
        return _Monodromy(monodromy * unbalance, _whole_period_blocks(finest, symmetry), steps, error, matrix_error)
    previous_row: list[np.ndarray] = []
    level_steps = samples // 4
    while level_steps < maximum_steps and source.period * source.norm_bound / level_steps > _MAXIMUM_STEP_NORM:
        level_steps *= 2
    while True:
        monodromy, blocks = _level(source, workspace, level_steps, samples if level_steps >= samples else 1,
                                   symmetry)
        row = [monodromy]
        if not np.all(np.isfinite(row[0])):
            if 2 * level_steps > maximum_steps:
                return _Monodromy(row[0] * unbalance, _whole_period_blocks(blocks, symmetry), level_steps,
                                  math.inf, math.inf)
            previous_row = []
            level_steps *= 2
            continue
        for column, previous in enumerate(previous_row[: _ROMBERG_MAXIMUM_COLUMNS - 1]):
            row.append(row[column] + (row[column] - previous) / (2.0 ** (MAGNUS_ORDER + 2 * column) - 1.0))
        if level_steps >= samples and len(row) >= 2:
            error = _ERROR_ESTIMATE_SAFETY * _matched_multiplier_difference(row[-1], row[-2])
            matrix_error = _ERROR_ESTIMATE_SAFETY * _relative_matrix_difference(row[-1], row[-2])
            if error <= tolerance or matrix_error <= _ROUNDING_LEVEL or 2 * level_steps > maximum_steps:
                return _Monodromy(row[-2] * unbalance, _whole_period_blocks(blocks, symmetry), level_steps, error,
                                  matrix_error)
        elif 2 * level_steps > maximum_steps:
            return _Monodromy(row[0] * unbalance, _whole_period_blocks(blocks, symmetry), level_steps, math.inf,
                              math.inf)
        previous_row = row
        level_steps *= 2


def _sample_states(sample_propagators: np.ndarray, vectors: np.ndarray, scaling: np.ndarray) -> np.ndarray:
    """Phi(t_j) V (M, n, k) from the balanced block propagators B_j: X_(j+1) = B_j X_j, X_0 = D^-1 V, Phi = D X.

    For a real system the real and imaginary parts of V are propagated side by side as one real (n, 2k) array.
    """
    count = sample_propagators.shape[0]
    balanced = vectors / scaling[:, None]
    real_system = not np.iscomplexobj(sample_propagators)
    current = np.concatenate([balanced.real, balanced.imag], axis=1) if real_system else balanced
    states = np.empty((count,) + current.shape, dtype=current.dtype)
    states[0] = current
    for index in range(1, count):
        np.matmul(sample_propagators[index - 1], states[index - 1], out=states[index])
    if real_system:
        width = vectors.shape[1]
        states = states[:, :, :width] + 1j * states[:, :, width:]
    return states * scaling[None, :, None]


def _normalised(vectors: np.ndarray, weights: np.ndarray) -> np.ndarray:
    """Unit 2-norm columns whose largest weighted component (unweighted if all weighted are 0) is real > 0."""
    vectors = vectors / np.linalg.norm(vectors, axis=0)
    weighted = np.abs(vectors) * weights[:, None]
    pivot = np.argmax(weighted, axis=0)
    unweighted = np.argmax(np.abs(vectors), axis=0)
    pivot = np.where(weighted[pivot, np.arange(vectors.shape[1])] > 0.0, pivot, unweighted)
    pivot_values = vectors[pivot, np.arange(vectors.shape[1])]
    return vectors * (np.abs(pivot_values) / pivot_values)[None, :]


def floquet(
    system_matrix: PeriodicMatrix | Callable[[float], np.ndarray],
    period: float,
    *,
    tolerance: float = 1e-10,
    steps: int | None = None,
    harmonic_weights: np.ndarray | None = None,
    eigenvector_samples: int = 64,
    real_multiplier_tolerance: float = 1e-8,
    maximum_steps: int = 2**15,
    passage_symmetry: np.ndarray | None = None,
    passages: int = 1,
) -> FloquetResult:
    """Floquet multipliers, exponents (branch from the dominant harmonic) and periodic eigenvectors of x' = A(t) x.

    Args:
        system_matrix: A(t), 1/s: a :class:`PeriodicMatrix` (its cosine/sine coefficients are combined with the
            Gauss-node basis of a whole batch of steps in one product per step) or any callable t -> (n, n) array
            (evaluated point by point); real or complex.
        period: T, s (must equal ``system_matrix.period`` for a PeriodicMatrix).
        tolerance: target for ``error_estimate`` (multiplier error relative to max(1, |Lambda|)).
        steps: None for adaptive Romberg step doubling; an even integer for exactly that many sixth-order Magnus
            steps without extrapolation (the error estimate then comes from a second run with steps/2).
        harmonic_weights: (n,) non-negative weights of the state components in the harmonic energy of the branch
            rule (e.g. ones on displacements, zeros on velocities); default ones.
        eigenvector_samples: M, the number of equally spaced times of the periodic eigenvectors and of their FFT
            (multiple of 4, >= 8; harmonics up to M/2 - 1 are resolved).
        real_multiplier_tolerance: relative size of Im Lambda below which a multiplier counts as real.
        maximum_steps: cap on the steps per period of the adaptive doubling.
        passage_symmetry, passages: S (n, n) and N > 1 where A(t + T/N) = S A(t) S^-1 (the blade-passage symmetry of
            an N-bladed rotor in axial flight, S a signed permutation of the coordinates): then only the first
            passage T/N of each level is integrated and Phi(T) = S^N (S^-1 Phi(T/N))^N, the sample propagators of the
            later passages S^k B S^-k (same multipliers and eigenvectors to the integration error, 1/N of the
            work). Checked at N + 1 times between the samples; eigenvector_samples and steps must be multiples of
            4 N and 2 N.

    Method, error estimate and branch rule: see the module docstring. Returns a :class:`FloquetResult`.
    """
    period, steps, samples, maximum_steps = _validated_inputs(
        system_matrix, period, tolerance, steps, eigenvector_samples, real_multiplier_tolerance, maximum_steps
    )
    source = _SystemMatrixSource(system_matrix, period)
    weights = _validated_weights(harmonic_weights, source.dimension)
    symmetry = _validated_symmetry(source, passage_symmetry, passages, samples, steps)
    integration = _integrate(source, steps, samples, tolerance, maximum_steps, symmetry)
    monodromy = integration.monodromy
    if not np.all(np.isfinite(monodromy)):
        raise IdentificationError(
            "system_matrix: the monodromy matrix overflowed; the system grows by more than 1e308 in one period"
        )
    eigenvalues, left, right = scipy.linalg.eig(monodromy, left=True, right=True)
    if np.any(eigenvalues == 0.0):
        raise IdentificationError(
            "system_matrix: a multiplier underflowed to zero; a mode decays by more than 1e-308 in one period"
        )
    overlap = np.abs(np.sum(np.conj(left) * right, axis=0))
    with np.errstate(divide="ignore"):
        condition_numbers = np.where(overlap > 0.0, 1.0 / overlap, np.inf)
    return _modal_result(
        integration, source, eigenvalues, right, condition_numbers, weights, samples, real_multiplier_tolerance,
        tolerance, 1 if symmetry is None else symmetry.passages,
    )


def _modal_result(integration, source, eigenvalues, right, condition_numbers, weights, samples,
                  real_multiplier_tolerance, tolerance, passages) -> FloquetResult:
    """Branch rule, conjugate pairing, ordering and packaging (module docstring, 'Exponents and the branch rule')."""
    period = source.period
    angular_frequency = 2.0 * np.pi / period
    n = eigenvalues.shape[0]
    is_real_multiplier = np.abs(eigenvalues.imag) <= real_multiplier_tolerance * np.abs(eigenvalues)
    # "Leaders" are analysed directly; a leader of a conjugate pair carries its partner's index, else -1.
    leaders, partners = [], []
    index = 0
    while index < n:
        pair_follows = bool(
            source.is_real and eigenvalues[index].imag > 0.0 and index + 1 < n
            and eigenvalues[index + 1] == np.conj(eigenvalues[index])
        )
        if pair_follows and not is_real_multiplier[index]:
            leaders.append(index)
            partners.append(index + 1)
            index += 2
        else:
            leaders.append(index)
            partners.append(-1)
            index += 1
    leaders = np.array(leaders)
    partners = np.array(partners)
    leader_count = leaders.shape[0]
    snapped = source.is_real & is_real_multiplier[leaders]
    principal = np.log(eigenvalues) / period
    leader_principal = principal[leaders].copy()
    snapped_multipliers = eigenvalues[leaders][snapped]
    leader_principal[snapped] = np.log(np.abs(snapped_multipliers)) / period + 1j * np.where(
        snapped_multipliers.real > 0.0, 0.0, 0.5 * angular_frequency
    )
    vectors = _normalised(right[:, leaders], weights)
    sample_times = period * np.arange(samples) / samples
    base = _sample_states(integration.sample_propagators, vectors, source.scaling)
    base *= np.exp(-np.multiply.outer(sample_times, leader_principal))[:, None, :]
    power = np.abs(np.fft.fft(base, axis=0))
    power *= power
    energy = weights @ power
    energy = np.where(np.sum(energy, axis=0)[None, :] > 0.0, energy, np.sum(power, axis=1))
    harmonics = np.rint(np.fft.fftfreq(samples, d=1.0 / samples)).astype(int)
    frequencies = leader_principal.imag[None, :] + harmonics[:, None] * angular_frequency
    allowed_energy = np.where((harmonics[:, None] >= 0) | ~snapped[None, :], energy, -np.inf)
    by_frequency = np.argsort(np.abs(frequencies), axis=0, kind="stable")
    best = np.argmax(np.take_along_axis(allowed_energy, by_frequency, axis=0), axis=0)
    chosen = harmonics[by_frequency[best, np.arange(leader_count)]]
    leader_exponents = leader_principal + 1j * chosen * angular_frequency
    base *= np.exp(-1j * angular_frequency * np.multiply.outer(sample_times, chosen))[:, None, :]
    leader_vectors = base
    # Each group is a leader (and its partner); its representative has non-negative frequency.
    has_partner = partners >= 0
    leader_is_representative = ~has_partner | (leader_exponents.imag >= 0.0)
    representative_exponents = np.where(leader_is_representative, leader_exponents, np.conj(leader_exponents))
    group_order = np.lexsort((representative_exponents.real, representative_exponents.imag))
    position, conjugated, partner_index, representative = [], [], np.empty(n, dtype=int), []
    for group in group_order:
        first = len(position)
        if has_partner[group]:
            flip = not leader_is_representative[group]
            position += [group, group]
            conjugated += [flip, not flip]
            representative += [True, False]
            partner_index[first], partner_index[first + 1] = first + 1, first
        else:
            position.append(group)
            conjugated.append(False)
            representative.append(True)
            partner_index[first] = first
    position = np.array(position)
    conjugated = np.array(conjugated)
    original = np.where(conjugated, partners[position], leaders[position])
    exponents = np.where(conjugated, np.conj(leader_exponents[position]), leader_exponents[position])
    periodic_eigenvectors = leader_vectors[:, :, position]
    periodic_eigenvectors[:, :, conjugated] = np.conj(periodic_eigenvectors[:, :, conjugated])
    modulus = np.abs(exponents)
    damping_ratio = np.divide(-exponents.real, modulus, out=np.zeros(n), where=modulus > 0.0)
    return FloquetResult(
        period=period,
        angular_frequency=angular_frequency,
        monodromy=integration.monodromy,
        multipliers=eigenvalues[original],
        principal_exponents=principal[original],
        exponents=exponents,
        dominant_harmonic=np.where(conjugated, -chosen[position], chosen[position]),
        frequency=exponents.imag.copy(),
        damping_ratio=damping_ratio,
        is_real_multiplier=is_real_multiplier[original],
        is_representative=np.array(representative),
        conjugate_partner=partner_index,
        multiplier_condition_numbers=condition_numbers[original],
        is_defective=condition_numbers[original] > DEFECTIVE_CONDITION_NUMBER,
        sample_times=sample_times,
        periodic_eigenvectors=periodic_eigenvectors,
        steps=integration.steps,
        matrix_evaluations=source.evaluations,
        error_estimate=integration.error_estimate,
        monodromy_error_estimate=integration.monodromy_error_estimate,
        converged=bool(integration.error_estimate <= tolerance),
        integrated_passages=passages,
    )
