"""Validation shared by the recording contract types (``viz.recording_data``, ``viz.recording_analysis``).

Time is stored by both formats as integer nanoseconds, so the contract checks times after that rounding; arrays are
copied into read-only float64 arrays so that a caller cannot change a recording after handing it over.
"""

from __future__ import annotations

import re

import numpy as np

from viz.errors import RecordingError

SIGNAL_PATH_PATTERN = re.compile(r"[A-Za-z_][A-Za-z0-9_]*(?:/[A-Za-z_][A-Za-z0-9_]*)*")
"""A signal path: ``/``-separated ASCII identifiers (valid Rerun entity path parts and protobuf field names)."""

NANOSECONDS_PER_SECOND = 1_000_000_000


def time_to_nanoseconds(time_seconds: np.ndarray) -> np.ndarray:
    """Simulation times [s] as the integer nanoseconds both formats store (round half to even)."""
    return np.rint(np.asarray(time_seconds, dtype=np.float64) * NANOSECONDS_PER_SECOND).astype(np.int64)


def readonly_float_array(value: object, name: str, shape_text: str, ndim: int) -> np.ndarray:
    """A read-only float64 copy of ``value``; RecordingError naming ``name`` for a wrong type, shape or a
    non-finite entry."""
    array = np.asarray(value)
    if array.dtype.kind not in "fiu":
        raise RecordingError(f"{name} has dtype {array.dtype}: give real numbers as a {shape_text} float array")
    if array.ndim != ndim:
        raise RecordingError(f"{name} has shape {array.shape}: give a {shape_text} array")
    copied = np.array(array, dtype=np.float64, copy=True)
    if not np.all(np.isfinite(copied)):
        bad = np.argwhere(~np.isfinite(copied))[0]
        raise RecordingError(f"{name} is not finite at index {tuple(int(i) for i in bad)}: give finite values only")
    copied.setflags(write=False)
    return copied


def check_text(value: object, name: str, *, ascii_only: bool) -> str:
    """``value`` if it is a non-empty string (printable ASCII with ``ascii_only``); RecordingError otherwise."""
    if not isinstance(value, str) or not value.strip():
        raise RecordingError(f"{name} is {value!r}: give a non-empty string")
    if ascii_only and not (value.isascii() and value.isprintable()):
        raise RecordingError(f"{name} is {value!r}: use printable ASCII characters only")
    return value


def check_signal_path(path: object, what: str) -> str:
    """``path`` if it is a valid signal path (see ``SIGNAL_PATH_PATTERN``); RecordingError naming ``what``."""
    if not isinstance(path, str) or SIGNAL_PATH_PATTERN.fullmatch(path) is None:
        raise RecordingError(
            f"{what} path {path!r} is not valid: use '/'-separated ASCII identifiers such as 'wing_tip/x_h'"
        )
    return path
