"""How a blade model evaluates its residual: the pure function ``function(structure, data, t, q, qdot, qddot)``
(``sim.system.system_residual.system_residual``), compiled (``sim.system.compiled_residual``) with
its exact Jacobians, and by NumPy from the same source. One place for the shapes of the inputs: a state (n,) or a
batch (B, n), the time a scalar or (B,)."""

from __future__ import annotations

import functools

import numpy as np


def _rows(time, displacement, velocity, acceleration):
    """(single, t (B,), q, qdot, qddot (B, n)) of a state or a batch; velocity and acceleration broadcast to q."""
    q = np.asarray(displacement, dtype=float)
    single = q.ndim == 1
    q = np.atleast_2d(q)
    qd = np.broadcast_to(np.asarray(velocity, dtype=float), q.shape)
    qdd = np.broadcast_to(np.asarray(acceleration, dtype=float), q.shape)
    return single, np.broadcast_to(np.asarray(time, dtype=float), (q.shape[0],)), q, qd, qdd


class ModelEvaluation:
    """The residual R, its Jacobians (K, C, M) and its NumPy evaluation at the data ``data`` of one model.

    ``batch_sizes`` and ``reverse_mode``: ``sim.system.compiled_residual.CompiledResidual``."""

    def __init__(self, function, structure, data, *, batch_sizes: tuple[int, ...] | None = None,
                 reverse_mode: bool = False):
        self.function, self.structure, self.data = function, structure, data
        self._options = (batch_sizes, reverse_mode)

    @property
    def reverse_mode(self) -> bool:
        """The Jacobians by reverse-mode differentiation (``CompiledResidual``)."""
        return self._options[1]

    @property
    def compiled(self):
        """The compiled residual of ``function`` for ``structure`` (shared by every model of that structure)."""
        from sim.system.compiled_residual import compiled_residual

        return compiled_residual(self.function, self.structure, *self._options)

    @functools.cached_property
    def packed(self):
        """The data as the compiled code takes it (``PackedData``)."""
        from sim.system.compiled_residual import PackedData

        return PackedData(self.data)

    def __getstate__(self):
        state = dict(self.__dict__)
        state.pop("packed", None)  # rebuilt on first use (holds the pytree layout)
        return state

    def residual(self, time, displacement, velocity, acceleration) -> np.ndarray:
        """R, (n,) for one state or (B, n) for a batch (compiled)."""
        single, t, q, qd, qdd = _rows(time, displacement, velocity, acceleration)
        result = self.compiled.evaluate(self.packed, t, q, qd, qdd)
        return result[0] if single else result

    def jacobians(self, time, displacement, velocity, acceleration) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Exact (K, C, M) = (dR/dq, dR/dqdot, dR/dqddot) by automatic differentiation of the compiled residual:
        each (n, n) for one state, (B, n, n) for a batch."""
        single, t, q, qd, qdd = _rows(time, displacement, velocity, acceleration)
        stiffness, damping, mass = self.compiled.jacobians(self.packed, t, q, qd, qdd)
        return (stiffness[0], damping[0], mass[0]) if single else (stiffness, damping, mass)

    def numpy_residual(self, time, displacement, velocity, acceleration) -> np.ndarray:
        """R evaluated by NumPy from the same source (no compilation): the reference of the compiled one."""
        single, t, q, qd, qdd = _rows(time, displacement, velocity, acceleration)
        result = self.function(self.structure, self.data, t, q, qd, qdd)
        return result[0] if single else result

    def evaluate(self, function, time, displacement, velocity, acceleration) -> np.ndarray:
        """Another pure function of the same structure and data (rotor loads), compiled for one state at a time;
        its rows for a state or a batch."""
        from sim.system.compiled_residual import compiled_residual

        single, t, q, qd, qdd = _rows(time, displacement, velocity, acceleration)
        result = compiled_residual(function, self.structure, (1,)).evaluate(self.packed, t, q, qd, qdd)
        return result[0] if single else result
