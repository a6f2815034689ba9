"""Second-order Taylor jets: exact velocities and accelerations of positions built from rotations.

A jet of a quantity x(t) is the array ``[x, dx/dt, d2x/dt2]`` stacked on a leading axis of length 3. Pushing the
jets of the generalised coordinates, q(t) = q + qdot tau + qddot tau^2 / 2, and of time through the kinematic
chain (sums, products, sines, matrix products) gives the exact velocity and acceleration of every point, so the
rotation, Coriolis and centrifugal terms of the equations of motion come out of the position vector (paper eqs
16-18) instead of being added by hand. With qdot = e_i, qddot = 0 and a constant time jet, the first-order part is
the partial velocity dr/dq_i used to project forces (virtual work).

Every function works on NumPy arrays and on JAX arrays alike (``namespace``), so that the same kinematics serves the
NumPy evaluation and the compiled residual (``sim.system.compiled_residual``): functional (no in-place writes) for
JAX, preallocated writes for NumPy (the elastic-blade model, evaluated by NumPy, spent 7-10 % of a Floquet point in
``np.stack`` with the functional form).
"""

from __future__ import annotations

import numpy as np


def namespace(*arrays):
    """The array module of ``arrays``: ``jax.numpy`` when any of them is a JAX array (or tracer), else NumPy."""
    for array in arrays:
        if type(array).__module__.startswith("jax"):
            import jax.numpy

            return jax.numpy
    return np


def replaced(array: np.ndarray, index, value) -> np.ndarray:
    """A copy of ``array`` with ``array[index] = value`` (the functional form of an indexed assignment)."""
    xp = namespace(array, value)
    if xp is np:
        out = array.copy()
        out[index] = value
        return out
    return array.at[index].set(value)


def constant(value: np.ndarray) -> np.ndarray:
    """Jet of a quantity that does not change in time."""
    xp = namespace(value)
    value = xp.asarray(value, dtype=float)
    return xp.stack([value, xp.zeros_like(value), xp.zeros_like(value)])


def multiply(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Jet of a(t) b(t) (elementwise, broadcasting): Leibniz rule."""
    xp = namespace(a, b)
    first = a[0] * b[0]
    second, third = a[1] * b[0] + a[0] * b[1], a[2] * b[0] + 2.0 * a[1] * b[1] + a[0] * b[2]
    if xp is not np:
        return xp.stack([first, second, third])
    out = np.empty((3,) + first.shape)  # NumPy: one preallocated array (a third of np.stack's cost on small arrays)
    out[0], out[1], out[2] = first, second, third
    return out


def sine_cosine(angle: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Jets of sin(angle(t)) and cos(angle(t))."""
    xp = namespace(angle)
    s, c = xp.sin(angle[0]), xp.cos(angle[0])
    rate, second = angle[1], angle[2]
    rate_squared = rate * rate
    if xp is not np:
        return (xp.stack([s, c * rate, c * second - s * rate_squared]),
                xp.stack([c, -s * rate, -s * second - c * rate_squared]))
    sine, cosine = np.empty_like(angle), np.empty_like(angle)
    sine[0], sine[1], sine[2] = s, c * rate, c * second - s * rate_squared
    cosine[0], cosine[1], cosine[2] = c, -s * rate, -s * second - c * rate_squared
    return sine, cosine


def product(a, b):
    """The matrix product a @ b over the last two axes. Compiled (JAX), as a broadcast product summed over the inner
    axis: XLA fuses it with its neighbours into one loop, where a batched product of 3 x 3 blocks is a library call
    each (``contract``)."""
    if namespace(a, b) is np:
        return a @ b
    return (a[..., :, :, None] * b[..., None, :, :]).sum(axis=-2)


def einsum(subscripts: str, a, b):
    """``numpy.einsum(subscripts, a, b)``, compiled (JAX) as one dot_general: the form for contractions over a few
    dozen elements (blade modes, stations), where ``contract``'s broadcast product would build large temporaries
    (the elastic-blade residual at batch 1 took 1.2 ms per call with ``contract`` and 0.36 ms with this)."""
    if namespace(a, b) is np:
        return np.einsum(subscripts, a, b)
    import jax.numpy as jnp

    return jnp.einsum(subscripts, a, b)


def contract(subscripts: str, a, b):
    """``numpy.einsum(subscripts, a, b)`` for two operands without ellipsis. Compiled (JAX), as a broadcast product
    summed over the contracted indices: XLA fuses it into one loop with its neighbours, where ``einsum`` becomes a
    dot_general library call on arrays of a few elements (the rigid-blade residual at batch 1 took 285 us per call
    with einsum and matrix products, 156 with ``product`` alone)."""
    xp = namespace(a, b)
    if xp is np:
        return np.einsum(subscripts, a, b)
    inputs, output = subscripts.split("->")
    first, second = inputs.split(",")
    letters = sorted(set(first) | set(second))

    def aligned(operand, indices):
        order = sorted(range(len(indices)), key=lambda k: letters.index(indices[k]))
        view = xp.transpose(operand, order)
        present = [indices[k] for k in order]
        shape = [view.shape[present.index(letter)] if letter in present else 1 for letter in letters]
        return view.reshape(shape)

    summed = aligned(a, first) * aligned(b, second)
    reduced = tuple(k for k, letter in enumerate(letters) if letter not in output)
    result = summed.sum(axis=reduced) if reduced else summed
    remaining = [letter for letter in letters if letter in output]
    return xp.transpose(result, [remaining.index(letter) for letter in output])


def matmul(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Jet of the matrix product A(t) B(t) (also matrix-vector with b[..., None])."""
    xp = namespace(a, b)
    if xp is not np:
        return xp.stack([product(a[0], b[0]), product(a[1], b[0]) + product(a[0], b[1]),
                         product(a[2], b[0]) + 2.0 * product(a[1], b[1]) + product(a[0], b[2])])
    first = a[0] @ b[0]
    out = np.empty((3,) + first.shape)
    out[0] = first
    out[1] = a[1] @ b[0] + a[0] @ b[1]
    out[2] = a[2] @ b[0] + 2.0 * (a[1] @ b[1]) + a[0] @ b[2]
    return out


def matvec(a: np.ndarray, v: np.ndarray) -> np.ndarray:
    """Jet of A(t) v(t) for matrices (..., 3, 3) and vectors (..., 3)."""
    return matmul(a, v[..., None])[..., 0]


def apply_to_constant(a: np.ndarray, vector) -> np.ndarray:
    """Jet of A(t) v for a constant vector v (3,)."""
    return a @ np.asarray(vector, dtype=float)


def rotation(axis: int, angle: np.ndarray) -> np.ndarray:
    """Jet of the active rotation matrix about body axis ``axis`` (0=x, 1=y, 2=z) by ``angle`` (right-hand rule).

    The matrix maps components in the rotated frame to components in the parent frame.
    """
    xp = namespace(angle)
    s, c = sine_cosine(angle)
    i, j = [(1, 2), (2, 0), (0, 1)][axis]
    if xp is np:
        matrix = np.zeros(c.shape + (3, 3))
        matrix[0, ..., axis, axis] = 1.0
        matrix[..., i, i] = c
        matrix[..., j, j] = c
        matrix[..., i, j] = -s
        matrix[..., j, i] = s
        return matrix
    one = xp.stack([xp.ones_like(angle[0]), xp.zeros_like(angle[0]), xp.zeros_like(angle[0])])
    zero = xp.zeros_like(c)
    entries = [[zero] * 3 for _ in range(3)]
    entries[axis][axis] = one
    entries[i][i], entries[j][j] = c, c
    entries[i][j], entries[j][i] = -s, s
    return xp.stack([xp.stack(row, axis=-1) for row in entries], axis=-2)


def angular_velocity(rotation_jet: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Angular velocity and acceleration (parent-frame components) of a rotation-matrix jet C(t).

    omega~ = Cdot C^T and d(omega~)/dt = Cddot C^T + Cdot Cdot^T; the axial vectors of their skew parts.
    """
    xp = namespace(rotation_jet)
    c0, c1, c2 = rotation_jet
    c0t = xp.swapaxes(c0, -1, -2)
    omega_matrix = product(c1, c0t)
    alpha_matrix = product(c2, c0t) + product(c1, xp.swapaxes(c1, -1, -2))
    return _axial(omega_matrix), _axial(alpha_matrix)


def _axial(matrix: np.ndarray) -> np.ndarray:
    xp = namespace(matrix)
    if xp is not np:
        return 0.5 * xp.stack([matrix[..., 2, 1] - matrix[..., 1, 2], matrix[..., 0, 2] - matrix[..., 2, 0],
                               matrix[..., 1, 0] - matrix[..., 0, 1]], axis=-1)
    out = np.empty(matrix.shape[:-1])
    out[..., 0] = matrix[..., 2, 1] - matrix[..., 1, 2]
    out[..., 1] = matrix[..., 0, 2] - matrix[..., 2, 0]
    out[..., 2] = matrix[..., 1, 0] - matrix[..., 0, 1]
    return 0.5 * out


def cross(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """a x b over the last axis (3), broadcasting; a lean replacement of numpy.cross for small batches."""
    xp = namespace(a, b)
    a0, a1, a2 = a[..., 0], a[..., 1], a[..., 2]
    b0, b1, b2 = b[..., 0], b[..., 1], b[..., 2]
    first = a1 * b2 - a2 * b1
    if xp is not np:
        return xp.stack([first, a2 * b0 - a0 * b2, a0 * b1 - a1 * b0], axis=-1)
    out = np.empty(first.shape + (3,))
    out[..., 0] = first
    out[..., 1] = a2 * b0 - a0 * b2
    out[..., 2] = a0 * b1 - a1 * b0
    return out
