"""The 3-D whirl picture of a .rrd recording: what is drawn, and how it is sent (bulk, one call per entity and
block).

Drawn per scene frame (``viz.recording_data.scene_frame_indices``): the wing elastic axis and the pylon (line
strips), the deformed wing surface (a mesh between its leading and trailing edges), the nacelle (a capsule along
the shaft, posed by a transform at the wing tip), the blades (line strips), the rotating hub frame (axes) with the
spinner (an ellipsoid in that frame), and the hub's whirl orbit over the last ``TRAIL_REVOLUTIONS`` revolutions (a
line strip through the hub positions of those frames, ``TRAIL_POINTS_PER_REVOLUTION`` per revolution: the whirl the
flutter mode makes, which a single frame cannot show). Nacelle and spinner are drawings with the XV-15's
proportions to the pylon length (nacelle radius 1.5 ft and 12 ft length for a 4.28 ft mast, the baseline's
assumptions), not data. Positions are float32 (Rerun's storage).
"""

from __future__ import annotations

from collections import deque

import numpy as np
import pyarrow as pa
import rerun as rr
from rerun.components import LineStrip3DBatch

from viz import rerun_layout as layout
from viz.recording_data import (
    SCENE_SLOT_TOLERANCE,
    RecordingBlock,
    RecordingHeader,
    scene_frame_indices,
    time_to_nanoseconds,
)
from viz.recording_digest import SCENE_DIGEST_ENTITIES, SceneDigest

WING_COLOUR = (70, 110, 170)
WING_SURFACE_COLOUR = (150, 175, 215)
PYLON_COLOUR = (110, 110, 110)
NACELLE_COLOUR = (185, 185, 190)
SPINNER_COLOUR = (90, 90, 95)
TRAIL_COLOUR = (220, 30, 60)
BLADE_COLOURS = ((230, 120, 20), (40, 160, 70), (180, 60, 160), (200, 40, 40))
AIRFRAME_RADIUS_UI_POINTS = 4.0
BLADE_RADIUS_UI_POINTS = 3.0
TRAIL_RADIUS_UI_POINTS = 3.0
HUB_AXIS_LENGTH_PER_BLADE_RADIUS = 0.25
TRAIL_REVOLUTIONS = 2.0
"""The hub's orbit is drawn over this many revolutions before each frame (a whirl at 0.5/rev closes in two)."""
TRAIL_POINTS_PER_REVOLUTION = 16
"""The orbit keeps the first frame of every 1/16 revolution (a 1/rev whirl is then a 16-gon), then the frame
itself: half the data of keeping every frame at the default 32 frames per revolution."""
NACELLE_RADIUS_PER_PYLON_LENGTH = 0.35
NACELLE_AFT_LENGTH_PER_PYLON_LENGTH = 1.8
"""The nacelle reaches this far behind the wing tip (12 ft - 4.28 ft of the XV-15's nacelle, per pylon length)."""
NACELLE_FORWARD_FRACTION = 0.8
"""... and this fraction of the pylon length ahead of it, ending at the spinner."""
SPINNER_HALF_SIZES_PER_PYLON_LENGTH = (0.37, 0.37, 0.3)


def shaft_quaternions(start: np.ndarray, end: np.ndarray) -> np.ndarray:
    """Unit quaternions (x, y, z, w), (T, 4), of the shortest rotation taking +z to the direction ``end - start``."""
    direction = end - start
    direction = direction / np.linalg.norm(direction, axis=-1, keepdims=True)
    z = np.array([0.0, 0.0, 1.0])
    axis = np.cross(np.broadcast_to(z, direction.shape), direction)
    w = 1.0 + direction @ z
    quaternion = np.concatenate([axis, w[:, None]], axis=1)
    opposite = w < 1e-9
    quaternion[opposite] = (1.0, 0.0, 0.0, 0.0)
    return quaternion / np.linalg.norm(quaternion, axis=1, keepdims=True)


def line_strips(points: np.ndarray, lengths: np.ndarray) -> pa.Array:
    """Line strips as one Arrow array: ``points`` (M, 3) one strip after the other, ``lengths`` the points of each
    (built directly: rerun converts a list of strips one strip at a time, which dominated the write time)."""
    offsets = np.concatenate([[0], np.cumsum(lengths)]).astype(np.int32)
    inner = pa.FixedSizeListArray.from_arrays(pa.array(np.ascontiguousarray(points, dtype=np.float32).reshape(-1)), 3)
    return pa.ListArray.from_arrays(pa.array(offsets), inner).cast(LineStrip3DBatch._ARROW_DATATYPE)


def wing_surface_triangles(wing_points: int) -> np.ndarray:
    """Triangle indices (2 (k - 1), 3) of the strip between the leading edge (vertices 0..k-1) and the trailing edge
    (k..2k-1)."""
    triangles = []
    for station in range(wing_points - 1):
        lead, trail = station, wing_points + station
        triangles.append((lead, lead + 1, trail))
        triangles.append((lead + 1, trail + 1, trail))
    return np.array(triangles, dtype=np.uint32)


class HubTrail:
    """The hub's recent orbit: the first frame of each 1/``TRAIL_POINTS_PER_REVOLUTION`` revolution over the last
    ``TRAIL_REVOLUTIONS`` revolutions, then the current frame (shared by the .rrd and MCAP scenes)."""

    def __init__(self) -> None:
        self._kept: deque[tuple[float, object]] = deque()
        self._last_slot: int | None = None

    def points(self, frame_revolution: float, point):
        """The orbit's points up to this frame (objects as given: positions, or their encoded bytes)."""
        slot = int(np.floor(frame_revolution * TRAIL_POINTS_PER_REVOLUTION + SCENE_SLOT_TOLERANCE))
        while self._kept and self._kept[0][0] < frame_revolution - TRAIL_REVOLUTIONS:
            self._kept.popleft()
        kept = [item for _, item in self._kept]
        if slot != self._last_slot:
            self._kept.append((frame_revolution, point))
            self._last_slot = slot
            return [*kept, point] if kept else [point, point]
        return [*kept, point]


class RerunSceneWriter:
    """Sends the scene of consecutive blocks to ``stream``; ``indexes(time_ns, revolution, frames)`` gives the
    timeline columns of the frames; the digest covers ``SCENE_DIGEST_ENTITIES``."""

    def __init__(self, stream: rr.RecordingStream, header: RecordingHeader, frames_per_revolution: int | None,
                 indexes) -> None:
        self._stream = stream
        self._header = header
        self._frames_per_revolution = frames_per_revolution
        self._indexes = indexes
        self._last_slot: int | None = None
        self.trail = HubTrail()
        self.digest = SceneDigest()
        self.frame_count = 0

    def log_static(self) -> None:
        """Styles of the line strips and the wing surface's triangles (before any frame)."""
        stream, header = self._stream, self._header
        stream.log(layout.AIRFRAME_ENTITY, rr.LineStrips3D.from_fields(
            colors=[WING_COLOUR, PYLON_COLOUR],
            radii=[rr.Radius.ui_points(AIRFRAME_RADIUS_UI_POINTS)] * 2), static=True)
        stream.log(layout.WING_SURFACE_ENTITY, rr.Mesh3D.from_fields(
            triangle_indices=wing_surface_triangles(header.scene_shape.wing_points),
            albedo_factor=[(*WING_SURFACE_COLOUR, 255)]), static=True)
        blades = range(header.scene_shape.blade_count)
        stream.log(layout.BLADES_ENTITY, rr.LineStrips3D.from_fields(
            colors=[BLADE_COLOURS[blade % len(BLADE_COLOURS)] for blade in blades],
            labels=[f"blade {blade + 1}" for blade in blades],
            radii=[rr.Radius.ui_points(BLADE_RADIUS_UI_POINTS)] * len(blades)), static=True)
        stream.log(layout.HUB_TRAIL_ENTITY, rr.LineStrips3D.from_fields(
            colors=[TRAIL_COLOUR],
            radii=[rr.Radius.ui_points(TRAIL_RADIUS_UI_POINTS)]), static=True)

    def _log_drawings(self, block: RecordingBlock) -> None:
        """Hub axes, spinner and nacelle body, sized from the first frame's blade radius and pylon length."""
        scene = block.scene
        blade_radius = float(np.max(np.linalg.norm(scene.blade_lines[0] - scene.hub[0], axis=-1)))
        pylon = float(np.linalg.norm(scene.pylon_line[0, 1] - scene.pylon_line[0, 0]))
        self._stream.log(layout.HUB_FRAME_ENTITY, rr.TransformAxes3D(
            axis_length=HUB_AXIS_LENGTH_PER_BLADE_RADIUS * blade_radius), static=True)
        self._stream.log(layout.SPINNER_ENTITY, rr.Ellipsoids3D(
            half_sizes=[[size * pylon for size in SPINNER_HALF_SIZES_PER_PYLON_LENGTH]],
            colors=[SPINNER_COLOUR], fill_mode="solid"), static=True)
        aft = NACELLE_AFT_LENGTH_PER_PYLON_LENGTH * pylon
        self._stream.log(layout.NACELLE_BODY_ENTITY, rr.Capsules3D(
            lengths=[aft + NACELLE_FORWARD_FRACTION * pylon], radii=[NACELLE_RADIUS_PER_PYLON_LENGTH * pylon],
            translations=[[0.0, 0.0, -aft]], colors=[NACELLE_COLOUR], fill_mode="solid"), static=True)

    def log_block(self, block: RecordingBlock, first: bool) -> int:
        """Send the block's scene frames (bulk); returns how many."""
        if first:
            self._log_drawings(block)
        frames, self._last_slot = scene_frame_indices(block.revolution, self._frames_per_revolution, self._last_slot)
        if frames.size == 0:
            return 0
        scene = block.scene
        time_nanoseconds = time_to_nanoseconds(block.time)
        indexes = self._indexes(time_nanoseconds[frames], block.revolution[frames], frames)
        stream = self._stream
        count = int(frames.size)
        wing_points = scene.wing_line.shape[1]
        airframe = np.concatenate([scene.wing_line[frames], scene.pylon_line[frames]], axis=1).reshape(-1, 3)
        stream.send_columns(layout.AIRFRAME_ENTITY, indexes=indexes, columns=rr.LineStrips3D.columns(
            strips=line_strips(airframe, np.tile([wing_points, 2], count))).partition(np.full(count, 2)))
        surface = np.concatenate([scene.wing_leading_edge[frames], scene.wing_trailing_edge[frames]], axis=1)
        stream.send_columns(layout.WING_SURFACE_ENTITY, indexes=indexes, columns=rr.Mesh3D.columns(
            vertex_positions=surface.reshape(-1, 3)).partition(np.full(count, surface.shape[1])))
        blade_count = scene.shape.blade_count
        blade_points = scene.blade_lines.shape[2]
        stream.send_columns(layout.BLADES_ENTITY, indexes=indexes, columns=rr.LineStrips3D.columns(
            strips=line_strips(scene.blade_lines[frames].reshape(-1, 3), np.full(count * blade_count, blade_points))
        ).partition(np.full(count, blade_count)))
        stream.send_columns(layout.HUB_FRAME_ENTITY, indexes=indexes, columns=rr.Transform3D.columns(
            translation=scene.hub[frames], quaternion=scene.hub_orientation[frames]))
        tip, hub = scene.pylon_line[frames, 0], scene.pylon_line[frames, 1]
        stream.send_columns(layout.NACELLE_ENTITY, indexes=indexes, columns=rr.Transform3D.columns(
            translation=tip, quaternion=shaft_quaternions(tip, hub)))
        trails = self._trails(block.revolution[frames], scene.hub[frames])
        stream.send_columns(layout.HUB_TRAIL_ENTITY, indexes=indexes, columns=rr.LineStrips3D.columns(
            strips=line_strips(np.concatenate(trails), np.array([len(trail) for trail in trails]))
        ).partition(np.ones(count, dtype=int)))
        frame_times = time_nanoseconds[frames]
        for part, values in zip(SCENE_DIGEST_ENTITIES, (
            np.concatenate([scene.wing_line[frames], scene.pylon_line[frames]], axis=1), surface,
            scene.blade_lines[frames], scene.hub[frames], scene.hub_orientation[frames],
        ), strict=True):
            self.digest.update(part, frame_times, values)
        self.frame_count += count
        return count

    def _trails(self, revolution: np.ndarray, hub: np.ndarray) -> list[np.ndarray]:
        """Per frame, the hub's orbit over the last ``TRAIL_REVOLUTIONS`` revolutions up to the frame."""
        return [np.array(self.trail.points(float(frame_revolution), position))
                for frame_revolution, position in zip(revolution, hub)]
