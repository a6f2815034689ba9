"""SHA-256 digests over what a .rrd recording stores (the .rrd format has no checksums of its own): the writer puts
them in the recording's integrity property, the reader recomputes them from what it decoded and refuses a file
whose data do not match (``viz.rerun_reader``)."""

from __future__ import annotations

import hashlib

import numpy as np

from viz import rerun_layout as layout
from viz.recording_analysis import AnalysisSpec
from viz.recording_data import SignalSpec

SCALARS_COMPONENT = "Scalars:scalars"
STRIPS_COMPONENT = "LineStrips3D:strips"
TRANSLATION_COMPONENT = "Transform3D:translation"
QUATERNION_COMPONENT = "Transform3D:quaternion"
VERTEX_COMPONENT = "Mesh3D:vertex_positions"
SCENE_DIGEST_ENTITIES = (
    (layout.AIRFRAME_ENTITY, STRIPS_COMPONENT),
    (layout.WING_SURFACE_ENTITY, VERTEX_COMPONENT),
    (layout.BLADES_ENTITY, STRIPS_COMPONENT),
    (layout.HUB_FRAME_ENTITY, TRANSLATION_COMPONENT),
    (layout.HUB_FRAME_ENTITY, QUATERNION_COMPONENT),
)
"""What the scene digest covers, in order: (entity, component): the geometry the simulation gives. The drawing aids
derived from it (nacelle pose, hub trail) are not covered."""


class SceneDigest:
    """SHA-256 over the stored 3-D scene: frame times and float32 positions, entity by entity."""

    def __init__(self) -> None:
        self._times = {part: hashlib.sha256() for part in SCENE_DIGEST_ENTITIES}
        self._values = {part: hashlib.sha256() for part in SCENE_DIGEST_ENTITIES}

    def update(self, part: tuple[str, str], time_nanoseconds: np.ndarray, values: np.ndarray) -> None:
        self._times[part].update(np.ascontiguousarray(time_nanoseconds, dtype="<i8").tobytes())
        self._values[part].update(np.ascontiguousarray(values, dtype="<f4").tobytes())

    def hexdigest(self) -> str:
        total = hashlib.sha256()
        for part in SCENE_DIGEST_ENTITIES:
            total.update("\0".join(part).encode())
            total.update(self._times[part].digest())
            total.update(self._values[part].digest())
        return total.hexdigest()


class SignalDigest:
    """SHA-256 over the stored time axis, revolutions, signal values, config and metadata."""

    def __init__(self, signals: tuple[SignalSpec, ...], config_toml: str) -> None:
        self._specs = signals
        self._config_toml = config_toml
        self._time = hashlib.sha256()
        self._revolution = hashlib.sha256()
        self._signals = [hashlib.sha256() for _ in signals]

    def update(self, time_nanoseconds: np.ndarray, revolution: np.ndarray, signal_values: list[np.ndarray]) -> None:
        self._time.update(np.ascontiguousarray(time_nanoseconds, dtype="<i8").tobytes())
        self._revolution.update(np.ascontiguousarray(revolution, dtype="<f8").tobytes())
        for digest, values in zip(self._signals, signal_values, strict=True):
            digest.update(np.ascontiguousarray(values, dtype="<f8").tobytes())

    def hexdigest(self, metadata: tuple[tuple[str, str], ...]) -> str:
        """The digest with the recording's final ``metadata`` pairs."""
        total = hashlib.sha256(f"{layout.FORMAT_NAME}/{layout.FORMAT_VERSION}\0".encode())
        total.update(self._time.digest())
        total.update(self._revolution.digest())
        for spec, digest in zip(self._specs, self._signals, strict=True):
            total.update(f"{spec.path}\0{spec.unit}\0".encode())
            total.update(digest.digest())
        total.update(self._config_toml.encode())
        for key, value in metadata:
            total.update(f"{key}\0{value}\0".encode())
        return total.hexdigest()


class AnalysisDigest:
    """SHA-256 over the derived series, series by series in declaration order; each series' points are hashed in
    time order (the recorders take them in time order per series)."""

    def __init__(self, specs: tuple[AnalysisSpec, ...]) -> None:
        self._specs = specs
        self._times = {spec.path: hashlib.sha256() for spec in specs}
        self._values = {spec.path: hashlib.sha256() for spec in specs}

    def update(self, path: str, time_nanoseconds: np.ndarray, values: np.ndarray) -> None:
        self._times[path].update(np.ascontiguousarray(time_nanoseconds, dtype="<i8").tobytes())
        self._values[path].update(np.ascontiguousarray(values, dtype="<f8").tobytes())

    def hexdigest(self) -> str:
        total = hashlib.sha256()
        for spec in self._specs:
            total.update(f"{spec.path}\0{spec.unit}\0{spec.label}\0{spec.style.value}\0".encode())
            total.update(self._times[spec.path].digest())
            total.update(self._values[spec.path].digest())
        return total.hexdigest()
