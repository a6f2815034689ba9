"""The residual compiled by XLA (JAX on the CPU) and its exact Jacobians.

    R(t, q, qdot, qddot)                      the same source as the NumPy evaluation (``sim.system.jets.namespace``),
    K = dR/dq,  C = dR/dqdot,  M = dR/dqddot  forward-mode automatic differentiation (``jax.jacfwd``): exact to
                                              rounding, no step to choose.

A residual function ``residual(structure, data, t, q, qd, qdd)`` is compiled once per ``structure`` (hashable: the
layout and the options the code branches on) and batch size; ``data`` (a pytree of arrays: every number the residual
reads) is an argument, so another operating point or parameter set reuses the compiled code. Batch sizes are padded
to powers of two, so that a sweep, a linearisation and a time march compile a handful of shapes.

Compilation costs up to a second per shape, most of it tracing the Python source (measured, rigid model: residual
0.2-0.3 s to trace and lower, 0.04-0.08 s to compile or load; its Jacobians 1.0 s and 0.2 s); it is timed and counted
separately from the evaluations (``compile_seconds``, ``compilations``, ``traced``). Both stages are kept on disk
(directory ``$WHIRLFLUTTER_JAX_CACHE``, or ``$XDG_CACHE_HOME/whirlflutter/jax``, default
``~/.cache/whirlflutter/jax``): the traced function in JAX's export format (``exported``, keyed by a hash of the
source, so changed code is traced again) and the XLA code in JAX's persistent compilation cache, so that a second
process loads both (the Jacobians: 0.3 s instead of 1.3 s). JAX computes in double precision here (``jax_enable_x64``, set when
this module is imported: the residual's balance of large inertial and aerodynamic terms needs float64).
"""

from __future__ import annotations

import functools
import hashlib
import math
import os
import time
from dataclasses import fields
from pathlib import Path

import numpy as np

import jax

from sim.aerodynamics.quasi_steady import SectionAerodynamics

jax.config.update("jax_enable_x64", True)


def compilation_cache_directory() -> Path:
    """Where compiled code is kept across runs (module docstring)."""
    explicit = os.environ.get("WHIRLFLUTTER_JAX_CACHE")
    if explicit:
        return Path(explicit)
    base = os.environ.get("XDG_CACHE_HOME") or os.path.join(os.path.expanduser("~"), ".cache")
    return Path(base) / "whirlflutter" / "jax"


# Synchronous dispatch: every call's result is needed at once, and on one core the asynchronous dispatch thread
# only adds context switches (bench/bench_compiled_backends.py: twice the call time at batch 1).
jax.config.update("jax_cpu_enable_async_dispatch", False)
jax.config.update("jax_compilation_cache_dir", str(compilation_cache_directory()))
jax.config.update("jax_persistent_cache_min_compile_time_secs", 0.0)
jax.config.update("jax_persistent_cache_min_entry_size_bytes", 0)

jax.tree_util.register_dataclass(
    SectionAerodynamics,
    data_fields=[f.name for f in fields(SectionAerodynamics) if f.name != "mach_correction"],
    meta_fields=["mach_correction"],
)


def padded_batch(batch: int) -> int:
    """The compiled batch size for ``batch`` rows: the next power of two."""
    return 1 << max(0, math.ceil(math.log2(max(batch, 1))))


class PackedData:
    """A residual's data as one float64 vector and its static layout (the pytree structure and the leaves' shapes):
    one argument to transfer per call instead of a few dozen."""

    def __init__(self, data):
        leaves, treedef = jax.tree_util.tree_flatten(data)
        arrays = [np.asarray(leaf, dtype=float) for leaf in leaves]
        self.layout = (treedef, tuple(a.shape for a in arrays))
        self.vector = np.concatenate([a.ravel() for a in arrays]) if arrays else np.zeros(0)


def _unpacked(layout, vector):
    """The pytree of ``PackedData`` from its vector (static slices: free in compiled code)."""
    treedef, shapes = layout
    leaves, start = [], 0
    for shape in shapes:
        size = math.prod(shape)
        leaves.append(vector[start:start + size].reshape(shape))
        start += size
    return jax.tree_util.tree_unflatten(treedef, leaves)


class CompiledResidual:
    """One residual function compiled for one structure: ``evaluate`` and ``jacobians`` on batches of states.

    ``compile_seconds`` and ``compilations`` count the work of compiling (including loading from the persistent
    cache), apart from the evaluations.
    """

    def __init__(self, residual, structure):
        self._residual = functools.partial(residual, structure)
        self._identity = (residual.__module__, residual.__qualname__, repr(structure))
        self._executables: dict[tuple, object] = {}
        self.compile_seconds = 0.0
        self.compilations = 0
        self.traced = 0  # compilations that traced the Python source (the others loaded its exported form)

    def _executable(self, kind: str, packed: PackedData, arguments):
        key = (kind, packed.layout) + tuple(a.shape for a in arguments)
        executable = self._executables.get(key)
        if executable is None:
            layout, residual = packed.layout, self._residual

            def evaluate(vector, t, q, qd, qdd):
                return residual(_unpacked(layout, vector), t, q, qd, qdd)

            def single(vector, t, q, qd, qdd):
                return evaluate(vector, t[None], q[None], qd[None], qdd[None])[0]

            function = evaluate if kind == "residual" else jax.vmap(jax.jacfwd(single, argnums=(2, 3, 4)),
                                                                    in_axes=(None, 0, 0, 0, 0))
            start = time.perf_counter()
            identity = self._identity + (kind, str(layout[0]), layout[1], tuple(a.shape for a in arguments))
            exported, traced = _exported(function, identity, (packed.vector,) + tuple(arguments))
            self.traced += traced
            if exported is None:
                executable = jax.jit(function).lower(packed.vector, *arguments).compile()
            else:
                executable = jax.jit(exported.call).lower(packed.vector, *arguments).compile()
            self.compile_seconds += time.perf_counter() - start
            self.compilations += 1
            self._executables[key] = executable
        return executable

    def evaluate(self, packed: PackedData, t: np.ndarray, q: np.ndarray, qd: np.ndarray,
                 qdd: np.ndarray) -> np.ndarray:
        """R at (B,) times and (B, n) states (NumPy in, NumPy out)."""
        arguments = _padded(t, q, qd, qdd)
        values = self._executable("residual", packed, arguments)(packed.vector, *arguments)
        return np.asarray(values)[: len(t)]

    def jacobians(self, packed: PackedData, t: np.ndarray, q: np.ndarray, qd: np.ndarray, qdd: np.ndarray):
        """(K, C, M), each (B, n, n): dR/dq, dR/dqdot, dR/dqddot at (B,) times and (B, n) states."""
        arguments = _padded(t, q, qd, qdd)
        stiffness, damping, mass = self._executable("jacobians", packed, arguments)(packed.vector, *arguments)
        count = len(t)
        return np.asarray(stiffness)[:count], np.asarray(damping)[:count], np.asarray(mass)[:count]


def _exported(function, identity: tuple, arguments):
    """(exported, traced): the exported (traced and lowered) form of ``function`` at ``arguments``' shapes from the
    disk cache (``exported_directory``), traced and written there first if absent; None where JAX cannot serialize
    it (no ``flatbuffers``: then the caller traces the function itself). The file name is a hash of the function,
    its structure, the shapes, the JAX version and the source of ``sim`` and ``ident``, so that changed code is never
    loaded from an old file; an unreadable file is replaced."""
    try:
        from jax import export
    except ImportError:
        return None, True
    key = hashlib.sha256(repr((identity, jax.__version__, _source_fingerprint())).encode()).hexdigest()
    path = exported_directory() / f"{key}.jax-exported"
    try:
        return export.deserialize(bytearray(path.read_bytes())), False
    except FileNotFoundError:
        pass
    except Exception:  # a truncated or foreign file: replaced below  # noqa: BLE001
        path.unlink(missing_ok=True)
    try:
        exported = export.export(jax.jit(function))(*arguments)
        payload = exported.serialize()
    except ImportError:  # serialization needs the flatbuffers package
        return None, True
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        partial = path.with_suffix(f".{os.getpid()}.partial")
        partial.write_bytes(payload)
        os.replace(partial, path)
    except OSError:  # a read-only cache directory: used in this process only
        pass
    return exported, True


def exported_directory() -> Path:
    """Where the exported (traced) residual functions are kept: ``exported`` in the compilation cache directory."""
    return compilation_cache_directory() / "exported"


@functools.lru_cache(maxsize=1)
def _source_fingerprint() -> str:
    """SHA-256 of the Python source of ``sim`` and ``ident`` (the code an exported function was traced from)."""
    root = Path(__file__).resolve().parents[2]
    digest = hashlib.sha256()
    for package in ("sim", "ident"):
        for path in sorted((root / package).rglob("*.py")):
            digest.update(path.relative_to(root).as_posix().encode())
            digest.update(path.read_bytes())
    return digest.hexdigest()


def _padded(t, q, qd, qdd) -> tuple[np.ndarray, ...]:
    """The rows padded to the compiled batch size with copies of the first (their results are discarded)."""
    batch = len(t)
    size = padded_batch(batch)
    if size == batch:
        return t, q, qd, qdd
    rows = np.concatenate([np.arange(batch), np.zeros(size - batch, dtype=int)])
    return t[rows], q[rows], qd[rows], qdd[rows]


@functools.lru_cache(maxsize=None)
def compiled_residual(residual, structure) -> CompiledResidual:
    """The compiled form of ``residual`` for ``structure`` (built once per process and structure)."""
    return CompiledResidual(residual, structure)
