"""On-disk cache of analysed points: an interrupted study resumes where it stopped, a repeated one is instant.

A point (``sim.solvers.floquet_point.FloquetPoint``) is a pure function of the model (its kind, parameters and options), the
inflow ratio, the analysis settings and the code that computes it, so its key is the SHA-256 of all of these: the
model's ``fingerprint()``, the inflow ratio's exact binary value, the settings, and a fingerprint of the source of
``sim`` and ``ident`` (any change of the code that computes points invalidates every entry; the workflow modules of
``READS_POINTS_ONLY``, which only read computed points, are left out, so a changed verdict rule does not recompute a
reproduction). Entries are pickles written under a temporary
name and renamed, so a reader never sees half an entry, and two processes writing the same entry write the same bytes.
An unreadable entry is recomputed and replaced, never trusted.
"""

from __future__ import annotations

import hashlib
import os
import pickle
import secrets
from functools import lru_cache
from pathlib import Path

from sim.errors import WhirlflutterError
from sim.solvers.floquet_point import FloquetPoint

CACHE_FORMAT = 1
READS_POINTS_ONLY = ("sim/workflows/paper_statements.py", "sim/workflows/statement_reasons.py",
                     "sim/workflows/reproduction.py", "sim/workflows/input_sensitivity.py")
"""Modules that judge, explain or orchestrate computed points and are never imported by the point computation
(tested): not part of the code fingerprint."""


@lru_cache(maxsize=1)
def code_fingerprint() -> str:
    """SHA-256 of the source files of the packages ``sim`` and ``ident`` (and the embedded data), but
    ``READS_POINTS_ONLY``."""
    return source_fingerprint(Path(__file__).resolve().parents[2])


def source_fingerprint(root: Path) -> str:
    """The fingerprint of ``code_fingerprint`` for the packages under ``root``."""
    digest = hashlib.sha256()
    for package in ("sim", "ident"):
        for path in sorted((root / package).rglob("*")):
            relative = path.relative_to(root).as_posix()
            if path.is_file() and path.suffix in (".py", ".toml", ".csv") and relative not in READS_POINTS_ONLY:
                digest.update(str(path.relative_to(root)).encode())
                digest.update(path.read_bytes())
    return digest.hexdigest()


def default_cache_directory() -> Path:
    """``$WHIRLFLUTTER_CACHE_DIR``, else ``$XDG_CACHE_HOME/whirlflutter``, else ``~/.cache/whirlflutter``."""
    explicit = os.environ.get("WHIRLFLUTTER_CACHE_DIR")
    if explicit:
        return Path(explicit)
    base = os.environ.get("XDG_CACHE_HOME")
    return (Path(base) if base else Path.home() / ".cache") / "whirlflutter"


class PointCache:
    """Points stored in ``directory`` (created on first use)."""

    def __init__(self, directory: str | os.PathLike[str]) -> None:
        self.directory = Path(directory)
        self.hits = 0
        self.misses = 0

    def key(self, model_fingerprint: str, inflow_ratio: float, settings: tuple) -> str:
        digest = hashlib.sha256()
        for part in (str(CACHE_FORMAT), code_fingerprint(), model_fingerprint, float(inflow_ratio).hex(),
                     repr(settings)):
            digest.update(part.encode())
            digest.update(b"\0")
        return digest.hexdigest()

    def _path(self, key: str) -> Path:
        return self.directory / key[:2] / f"{key}.pickle"

    def get(self, key: str) -> FloquetPoint | None:
        path = self._path(key)
        try:
            with open(path, "rb") as handle:
                point = pickle.load(handle)
        except FileNotFoundError:
            self.misses += 1
            return None
        except (OSError, pickle.UnpicklingError, EOFError, AttributeError, ValueError):
            self.misses += 1
            return None
        if not isinstance(point, FloquetPoint):
            self.misses += 1
            return None
        self.hits += 1
        return point

    def put(self, key: str, point: FloquetPoint) -> None:
        path = self._path(key)
        try:
            path.parent.mkdir(parents=True, exist_ok=True)
            temporary = path.with_name(f".{path.name}.{os.getpid()}-{secrets.token_hex(4)}")
            with open(temporary, "wb") as handle:
                pickle.dump(point, handle, protocol=pickle.HIGHEST_PROTOCOL)
            os.replace(temporary, path)
        except OSError as error:
            raise WhirlflutterError(f"cannot write the point cache in {self.directory} ({error.strerror or error}): "
                                    "give a writable --cache directory or --no-cache") from None
