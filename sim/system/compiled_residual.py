"""The residual compiled by XLA (JAX on the CPU) and its exact Jacobians.

    R(t, q, qdot, qddot)                      the same source as the NumPy evaluation (``sim.system.jets.namespace``),
    K = dR/dq,  C = dR/dqdot,  M = dR/dqddot  automatic differentiation (``jax.jacrev`` or ``jax.jacfwd``, state
                                              by state in a compiled loop): exact to rounding, no step to choose.

A residual function ``residual(structure, data, t, q, qd, qdd)`` is compiled once per ``structure`` (hashable: the
layout and the options the code branches on) and batch size; ``data`` (a pytree of arrays: every number the residual
reads) is an argument, so another operating point or parameter set reuses the compiled code. Batch sizes are padded
to powers of two, so that a sweep, a linearisation and a time march compile a handful of shapes.

Compilation costs seconds per shape (measured, rigid model, a fresh process: the residual of one state 1.4 s to
trace and compile with JAX's start-up, its reverse-mode Jacobians 5.7 s); it is timed and counted separately from the
evaluations (``compile_seconds``, ``compilations``, ``traced``). Both stages are kept on disk (directory
``$WHIRLFLUTTER_JAX_CACHE``, or ``$XDG_CACHE_HOME/whirlflutter/jax``, default ``~/.cache/whirlflutter/jax``): the
traced function in JAX's export format (``exported``, keyed by a hash of the source, so changed code is traced again)
and the XLA code in JAX's persistent compilation cache, so that a second process loads both (0.15 s and 0.4 s).
JAX computes in double precision here (``jax_enable_x64``, set when this module is imported: the residual's balance
of large inertial and aerodynamic terms needs float64).
"""

from __future__ import annotations

import functools
import hashlib
import inspect
import logging
import math
import os
import time
from dataclasses import fields, is_dataclass
from pathlib import Path

import numpy as np

import jax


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

COMPILE_LOG = logging.getLogger("whirlflutter.compile")
"""Where a compilation that traces the source (seconds to a minute) is announced; the command line shows it."""


def residual_name(residual, structure) -> str:
    """The name of a residual function in a message: ``system_residual`` with the rigid-blade component ->
    ``system residual of rigid blades`` (the structure's ``label`` where it has one, ``SystemResidualStructure``)."""
    from sim.system.system_residual import SystemResidualStructure

    name = residual.__qualname__.replace("_", " ")
    return f"{name} of {structure.label}" if isinstance(structure, SystemResidualStructure) else name


_PYTREE_DATACLASSES: set[type] = set()
"""The dataclasses in residual data known to JAX as pytrees (JAX's own registry is per process, so is this)."""


def _register_dataclasses(data) -> None:
    """Make the frozen dataclasses among the fields of ``data`` (a NamedTuple: the section theory of
    ``sim.aerodynamics``, whichever class it is) pytrees: their numbers are data, anything else (an enum) is static."""
    for value in data:
        kind = type(value)
        if not is_dataclass(value) or kind in _PYTREE_DATACLASSES:
            continue
        numbers = [f.name for f in fields(kind)
                   if isinstance(getattr(value, f.name), (float, int, np.ndarray)) and not isinstance(getattr(value, f.name), bool)]
        jax.tree_util.register_dataclass(kind, data_fields=numbers,
                                         meta_fields=[f.name for f in fields(kind) if f.name not in numbers])
        _PYTREE_DATACLASSES.add(kind)


def padded_batch(batch: int) -> int:
    """The compiled batch size for ``batch`` rows: the next power of two."""
    return 1 << max(0, math.ceil(math.log2(max(batch, 1))))


class PackedData:
    """A residual's data as one float64 vector and its static layout (the pytree structure and the leaves' shapes):
    one argument to transfer per call instead of a few dozen."""

    def __init__(self, data):
        _register_dataclasses(data)
        self.classes = tuple(_class_fingerprint(type(value)) for value in data if is_dataclass(value))
        leaves, treedef = jax.tree_util.tree_flatten(data)
        arrays = [np.asarray(leaf, dtype=float) for leaf in leaves]
        self.layout = (treedef, tuple(a.shape for a in arrays))
        self.vector = np.concatenate([a.ravel() for a in arrays]) if arrays else np.zeros(0)


@functools.lru_cache(maxsize=None)
def _class_fingerprint(kind: type) -> tuple:
    """The qualified names of ``kind`` and its bases and a SHA-256 of their source: a section theory may be defined
    outside ``sim`` (whose source the exported functions' key holds already), and two classes of one name differ.
    None for the digest where a class has no source file (an interactive definition): then nothing is kept on disk."""
    names, digest = [], hashlib.sha256()
    for base in kind.__mro__[:-1]:
        names.append(f"{base.__module__}.{base.__qualname__}")
        try:
            digest.update(inspect.getsource(base).encode())
        except (OSError, TypeError):
            return tuple(names), None
    return tuple(names), digest.hexdigest()


def component_fingerprints(structure) -> tuple:
    """``_class_fingerprint`` of the structure and of every dataclass component in it (the blade component, the
    hub's root flap ...), depth first: part of the key of a compiled program, so that a component defined outside
    ``sim`` (a new hub type or blade model in the user's own module) is never served an exported program traced from
    an earlier version of its source. A digest None (a class without a source file) means: keep nothing on disk."""
    found = []

    def visit(value):
        if is_dataclass(value) and not isinstance(value, type):
            found.append(_class_fingerprint(type(value)))
            for item in fields(value):
                visit(getattr(value, item.name))
        elif isinstance(value, (tuple, list)):
            for item in value:
                visit(item)

    visit(structure)
    return tuple(found)


def persistent(fingerprints) -> bool:
    """True where every class of ``fingerprints`` (``_class_fingerprint`` pairs) has a source digest."""
    return all(digest is not None for _, digest in fingerprints)


def compiled_program(function, identity: tuple, arguments, description: str, structure, data_classes: tuple):
    """``function`` compiled by XLA for ``arguments`` (shapes), its traced form kept on disk (``traced_function``)
    under ``identity`` plus the fingerprints of every class it was traced from (the structure's components,
    ``component_fingerprints``, and the data's, ``PackedData.classes``); traced in this process only where one of
    them has no source file (``persistent``)."""
    classes = component_fingerprints(structure) + tuple(data_classes)
    exported = None
    if persistent(classes):
        exported, _ = traced_function(function, identity + (classes,), arguments, description)
    return jax.jit(function if exported is None else exported.call).lower(*arguments).compile()


def unpacked_data(layout, vector):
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

    def __init__(self, residual, structure, batch_sizes: tuple[int, ...] | None = None, reverse_mode: bool = False):
        """``batch_sizes``: the batch sizes compiled (a batch is padded to the next one, a larger batch is evaluated
        in chunks of the largest); None: every power of two. A residual that is slow to compile names a few.
        ``reverse_mode``: the Jacobians by reverse-mode differentiation (n output cotangents) instead of forward
        mode (3 n input tangents). Measured per state, one thread, the states mapped one after the other: the
        elastic blade (modal integrals, large contractions) 0.55 against 1.5 ms, the rigid blade 0.17 against
        0.23 ms; the march's single-state Jacobians run at the same rate either way."""
        self._residual = functools.partial(residual, structure)
        self._batch_sizes = None if batch_sizes is None else tuple(sorted(batch_sizes))
        self._differentiate = jax.jacrev if reverse_mode else jax.jacfwd
        self._components = component_fingerprints(structure)
        self._identity = (residual.__module__, residual.__qualname__, repr(structure), self._components, reverse_mode)
        self._name = residual_name(residual, structure)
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
                return residual(unpacked_data(layout, vector), t, q, qd, qdd)

            def single(vector, t, q, qd, qdd):
                return evaluate(vector, t[None], q[None], qd[None], qdd[None])[0]

            function = evaluate if kind == "residual" else _state_by_state(
                self._differentiate(single, argnums=(2, 3, 4)))
            start = time.perf_counter()
            identity = self._identity + (kind, str(layout[0]), layout[1], packed.classes,
                                         tuple(a.shape for a in arguments))
            if persistent(packed.classes) and persistent(self._components):
                exported, traced = traced_function(function, identity, (packed.vector,) + tuple(arguments),
                                                   ("the " if kind == "residual" else "the Jacobians of the ")
                                                   + f"{self._name} for batches of {len(arguments[0])}")
            else:
                exported, traced = None, True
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
        return np.concatenate([self._evaluate_chunk(packed, *chunk) for chunk in self._chunks(t, q, qd, qdd)])

    def _evaluate_chunk(self, packed, t, q, qd, qdd):
        arguments = _padded(t, q, qd, qdd, self._padded_size(len(t)))
        values = self._executable("residual", packed, arguments)(packed.vector, *arguments)
        return np.asarray(values)[: len(t)]

    def _padded_size(self, batch: int) -> int:
        if self._batch_sizes is None:
            return padded_batch(batch)
        return next(size for size in self._batch_sizes if size >= batch)

    def _chunks(self, t, q, qd, qdd):
        """The rows in chunks of at most the largest compiled batch size."""
        if self._batch_sizes is None or len(t) <= self._batch_sizes[-1]:
            return [(t, q, qd, qdd)]
        size = self._batch_sizes[-1]
        return [(t[i:i + size], q[i:i + size], qd[i:i + size], qdd[i:i + size]) for i in range(0, len(t), size)]

    def jacobians(self, packed: PackedData, t: np.ndarray, q: np.ndarray, qd: np.ndarray, qdd: np.ndarray):
        """(K, C, M), each (B, n, n): dR/dq, dR/dqdot, dR/dqddot at (B,) times and (B, n) states."""
        parts = [self._jacobians_chunk(packed, *chunk) for chunk in self._chunks(t, q, qd, qdd)]
        return tuple(np.concatenate([part[i] for part in parts]) for i in range(3))

    def _jacobians_chunk(self, packed, t, q, qd, qdd):
        arguments = _padded(t, q, qd, qdd, self._padded_size(len(t)))
        stiffness, damping, mass = self._executable("jacobians", packed, arguments)(packed.vector, *arguments)
        count = len(t)
        return np.asarray(stiffness)[:count], np.asarray(damping)[:count], np.asarray(mass)[:count]


def _state_by_state(jacobian):
    """The per-state ``jacobian(vector, t, q, qd, qdd)`` over a batch, one state after the other in a compiled loop
    (``jax.lax.map``). Vectorised (``jax.vmap``), the 3 n tangents (or n cotangents) of every state are live at once
    and the working set outgrows the cache: measured on the rigid-blade model (11 coordinates, one thread), 8 states
    take 1.0 ms in the loop against 1.8 ms vectorised in reverse mode and 4.0 ms vectorised in forward mode."""

    def over_states(vector, t, q, qd, qdd):
        return jax.lax.map(lambda row: jacobian(vector, *row), (t, q, qd, qdd))

    return over_states


def traced_function(function, identity: tuple, arguments, description: str):
    """(exported, traced): the exported (traced and lowered) form of ``function`` at ``arguments``' shapes from the
    disk cache (``exported_directory``), traced and written there first if absent; None where JAX cannot serialize
    it (no ``flatbuffers``: then the caller traces the function itself). The file name is a hash of the function,
    its structure, the shapes, the JAX version and the source of ``sim`` and ``ident``, so that changed code is never
    loaded from an old file; an unreadable file is replaced. Tracing (the slow first use on a machine or after a
    change of the code) is announced on the ``whirlflutter.compile`` logger with ``description``."""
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
    COMPILE_LOG.info("compiling %s: once per machine and code version, kept in %s", description,
                     compilation_cache_directory())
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


def _padded(t, q, qd, qdd, size: int) -> tuple[np.ndarray, ...]:
    """The rows padded to the compiled batch size with copies of the first (their results are discarded)."""
    batch = len(t)
    if size == batch:
        return t, q, qd, qdd
    rows = np.concatenate([np.arange(batch), np.zeros(size - batch, dtype=int)])
    return t[rows], q[rows], qd[rows], qdd[rows]


def compiled_residual(residual, structure, batch_sizes: tuple[int, ...] | None = None,
                      reverse_mode: bool = False) -> CompiledResidual:
    """The compiled form of ``residual`` for ``structure`` (built once per process, structure and options, however
    they are passed; ``CompiledResidual`` for ``batch_sizes`` and ``reverse_mode``)."""
    return _compiled_residual(residual, structure, None if batch_sizes is None else tuple(batch_sizes),
                              bool(reverse_mode))


@functools.lru_cache(maxsize=None)
def _compiled_residual(residual, structure, batch_sizes, reverse_mode) -> CompiledResidual:
    return CompiledResidual(residual, structure, batch_sizes, reverse_mode)
