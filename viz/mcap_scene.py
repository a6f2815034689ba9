"""The 3-D whirl picture of an MCAP recording as Foxglove messages, encoded in bulk (``viz.protobuf_batch``).

Per scene frame a ``foxglove.SceneUpdate`` on ``/scene`` with entities in frame ``world``: ``wing`` (elastic axis)
and ``pylon`` line strips, ``wing_surface`` (the deformed planform as a triangle list), ``nacelle`` (a cylinder along
the shaft), ``hub`` (the spinner, a sphere scaled along the shaft), ``blade_<n>`` line strips and ``hub_trail`` (the
hub's whirl orbit over the last ``viz.rerun_scene.TRAIL_REVOLUTIONS`` revolutions), the same picture as the .rrd
(``viz.rerun_scene``); and a ``foxglove.FrameTransform`` ``world`` -> ``hub`` on ``/tf``. Points are rounded to
float32 like the .rrd (display data; the rounding also lets zstd compress them). Constant parts of each primitive
(type, thickness, colour, ids) are serialised once by the protobuf runtime; the numbers of every frame are filled
by numpy.
"""

from __future__ import annotations

import numpy as np
from foxglove_schemas_protobuf.Color_pb2 import Color
from foxglove_schemas_protobuf.CylinderPrimitive_pb2 import CylinderPrimitive
from foxglove_schemas_protobuf.FrameTransform_pb2 import FrameTransform
from foxglove_schemas_protobuf.LinePrimitive_pb2 import LinePrimitive
from foxglove_schemas_protobuf.SceneEntity_pb2 import SceneEntity
from foxglove_schemas_protobuf.SpherePrimitive_pb2 import SpherePrimitive
from foxglove_schemas_protobuf.TriangleListPrimitive_pb2 import TriangleListPrimitive
from foxglove_schemas_protobuf.Vector3_pb2 import Vector3

from viz.protobuf_batch import double_fields, length_delimited, repeated_points, timestamp, wrap_rows
from viz.recording_data import RecordingHeader, SceneSeries
from viz.rerun_scene import (
    BLADE_COLOURS,
    NACELLE_AFT_LENGTH_PER_PYLON_LENGTH,
    NACELLE_COLOUR,
    NACELLE_FORWARD_FRACTION,
    NACELLE_RADIUS_PER_PYLON_LENGTH,
    PYLON_COLOUR,
    SPINNER_COLOUR,
    SPINNER_HALF_SIZES_PER_PYLON_LENGTH,
    TRAIL_COLOUR,
    WING_COLOUR,
    WING_SURFACE_COLOUR,
    HubTrail,
    shaft_quaternions,
    wing_surface_triangles,
)

WORLD_FRAME = "world"
HUB_FRAME = "hub"
LINE_THICKNESS_PIXELS = {"wing": 4.0, "pylon": 4.0, "blade": 3.0, "hub_trail": 2.0}

_ENTITY = {name: field.number for name, field in SceneEntity.DESCRIPTOR.fields_by_name.items()}
_LINE_POINTS = LinePrimitive.DESCRIPTOR.fields_by_name["points"].number
_TRIANGLE_POINTS = TriangleListPrimitive.DESCRIPTOR.fields_by_name["points"].number
_POSE = {"cylinder": CylinderPrimitive.DESCRIPTOR.fields_by_name["pose"].number,
         "sphere": SpherePrimitive.DESCRIPTOR.fields_by_name["pose"].number}
_TRANSFORM = {name: field.number for name, field in FrameTransform.DESCRIPTOR.fields_by_name.items()}
_SCENE_ENTITIES = 2
"""``SceneUpdate.entities``."""


def _colour(rgb: tuple[int, int, int]) -> Color:
    return Color(r=rgb[0] / 255.0, g=rgb[1] / 255.0, b=rgb[2] / 255.0, a=1.0)


def _line_constant(thickness: float, rgb: tuple[int, int, int]) -> bytes:
    """Everything of a LinePrimitive but its points (identity pose: the points are in the entity's frame)."""
    from foxglove_schemas_protobuf.Pose_pb2 import Pose
    from foxglove_schemas_protobuf.Quaternion_pb2 import Quaternion

    return LinePrimitive(type=LinePrimitive.Type.LINE_STRIP, pose=Pose(orientation=Quaternion(w=1.0)),
                         thickness=thickness, scale_invariant=True, color=_colour(rgb)).SerializeToString(
        deterministic=True)


def _poses(position: np.ndarray, orientation: np.ndarray) -> np.ndarray:
    """(F, L) uint8 Pose messages (position Vector3 = 1, orientation Quaternion = 2)."""
    return np.concatenate([wrap_rows(1, double_fields((1, 2, 3), position)),
                           wrap_rows(2, double_fields((1, 2, 3, 4), orientation))], axis=1)


def _float32(values: np.ndarray) -> np.ndarray:
    return np.asarray(values, dtype=np.float32).astype(np.float64)


class FoxgloveSceneEncoder:
    """Encodes the scene frames of consecutive blocks (see the module docstring)."""

    def __init__(self, header: RecordingHeader) -> None:
        self._blade_count = header.scene_shape.blade_count
        self._entity_heads = {}
        names = ["wing", "wing_surface", "pylon", "nacelle", "hub", "hub_trail",
                 *(f"blade_{blade + 1}" for blade in range(self._blade_count))]
        for name in names:
            self._entity_heads[name] = SceneEntity(frame_id=WORLD_FRAME, id=name).SerializeToString(
                deterministic=True)
        self._lines = {
            "wing": _line_constant(LINE_THICKNESS_PIXELS["wing"], WING_COLOUR),
            "pylon": _line_constant(LINE_THICKNESS_PIXELS["pylon"], PYLON_COLOUR),
            "hub_trail": _line_constant(LINE_THICKNESS_PIXELS["hub_trail"], TRAIL_COLOUR),
            **{f"blade_{blade + 1}": _line_constant(LINE_THICKNESS_PIXELS["blade"],
                                                    BLADE_COLOURS[blade % len(BLADE_COLOURS)])
               for blade in range(self._blade_count)},
        }
        self._surface = TriangleListPrimitive(
            color=_colour(WING_SURFACE_COLOUR),
            indices=wing_surface_triangles(header.scene_shape.wing_points).reshape(-1).tolist(),
        ).SerializeToString(deterministic=True)
        self._transform_head = FrameTransform(parent_frame_id=WORLD_FRAME, child_frame_id=HUB_FRAME).SerializeToString(
            deterministic=True)
        self._sizes: tuple[bytes, bytes] | None = None
        self._aft_length = 0.0
        self._nacelle_length = 0.0
        self._trail = HubTrail()

    def _constant_sizes(self, scene: SceneSeries) -> None:
        pylon = float(np.linalg.norm(scene.pylon_line[0, 1] - scene.pylon_line[0, 0]))
        diameter = 2.0 * NACELLE_RADIUS_PER_PYLON_LENGTH * pylon
        self._aft_length = NACELLE_AFT_LENGTH_PER_PYLON_LENGTH * pylon
        self._nacelle_length = self._aft_length + NACELLE_FORWARD_FRACTION * pylon
        nacelle = CylinderPrimitive(size=Vector3(x=diameter, y=diameter, z=self._nacelle_length), bottom_scale=1.0,
                                    top_scale=1.0, color=_colour(NACELLE_COLOUR)).SerializeToString(deterministic=True)
        half = [2.0 * size * pylon for size in SPINNER_HALF_SIZES_PER_PYLON_LENGTH]
        spinner = SpherePrimitive(size=Vector3(x=half[0], y=half[1], z=half[2]),
                                  color=_colour(SPINNER_COLOUR)).SerializeToString(deterministic=True)
        self._sizes = (nacelle, spinner)

    def encode(self, scene: SceneSeries, revolution: np.ndarray, frames: np.ndarray,
               log_times: np.ndarray) -> list[tuple[bytes, bytes]]:
        """(SceneUpdate, FrameTransform) bytes of the frames ``frames`` of ``scene``; ``log_times`` [ns] are their
        stamps (the run's wall-clock start plus the simulation time)."""
        if self._sizes is None:
            self._constant_sizes(scene)
        nacelle_constant, spinner_constant = self._sizes
        wing = repeated_points(_LINE_POINTS, _float32(scene.wing_line[frames]))
        pylon = repeated_points(_LINE_POINTS, _float32(scene.pylon_line[frames]))
        surface = repeated_points(_TRIANGLE_POINTS, _float32(np.concatenate(
            [scene.wing_leading_edge[frames], scene.wing_trailing_edge[frames]], axis=1)))
        blades = [repeated_points(_LINE_POINTS, _float32(scene.blade_lines[frames, blade]))
                  for blade in range(self._blade_count)]
        hub = _float32(scene.hub[frames])
        trail_points = repeated_points(_LINE_POINTS, hub[:, None, :])
        tip = scene.pylon_line[frames, 0]
        shaft = shaft_quaternions(tip, scene.pylon_line[frames, 1])
        direction = scene.pylon_line[frames, 1] - tip
        direction = direction / np.linalg.norm(direction, axis=1, keepdims=True)
        centre = tip + (0.5 * self._nacelle_length - self._aft_length) * direction
        nacelle_poses = wrap_rows(_POSE["cylinder"], _poses(_float32(centre), shaft))
        spinner_poses = wrap_rows(_POSE["sphere"], _poses(hub, shaft))
        transforms = np.concatenate([
            wrap_rows(_TRANSFORM["translation"], double_fields((1, 2, 3), hub)),
            wrap_rows(_TRANSFORM["rotation"], double_fields((1, 2, 3, 4), scene.hub_orientation[frames])),
        ], axis=1)
        messages = []
        for row, (frame_revolution, log_time) in enumerate(zip(revolution[frames], log_times)):
            stamp = timestamp(_ENTITY["timestamp"], int(log_time))
            parts = {
                "wing": (_ENTITY["lines"], self._lines["wing"] + wing[row].tobytes()),
                "wing_surface": (_ENTITY["triangles"], self._surface + surface[row].tobytes()),
                "pylon": (_ENTITY["lines"], self._lines["pylon"] + pylon[row].tobytes()),
                "nacelle": (_ENTITY["cylinders"], nacelle_constant + nacelle_poses[row].tobytes()),
                "hub": (_ENTITY["spheres"], spinner_constant + spinner_poses[row].tobytes()),
                "hub_trail": (_ENTITY["lines"], self._lines["hub_trail"] + self._trail_points(
                    float(frame_revolution), trail_points[row].tobytes())),
                **{f"blade_{blade + 1}": (_ENTITY["lines"], self._lines[f"blade_{blade + 1}"] + blades[blade][row]
                                          .tobytes()) for blade in range(self._blade_count)},
            }
            update = b"".join(
                length_delimited(_SCENE_ENTITIES, self._entity_heads[name] + stamp + length_delimited(field, payload))
                for name, (field, payload) in parts.items())
            transform = (self._transform_head + timestamp(_TRANSFORM["timestamp"], int(log_time))
                         + transforms[row].tobytes())
            messages.append((update, transform))
        return messages

    def _trail_points(self, frame_revolution: float, encoded_hub_point: bytes) -> bytes:
        """The encoded points of the hub's orbit up to this frame (each point encoded once)."""
        return b"".join(self._trail.points(frame_revolution, encoded_hub_point))
