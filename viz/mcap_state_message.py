"""The protobuf message of the ``/state`` MCAP channel, built at run time from the recording's signal paths.

One message per time sample::

    message State {
      double sim_time = 1;     // [s]
      double revolution = 2;   // cumulative rotor revolutions [rev]
      WingTip wing_tip = 3;    // one nested message per path group, e.g. wing_tip { double x_h = 1; ... }
      ...
    }

so that Foxglove plots a signal by its path, e.g. ``/state.wing_tip.x_h`` or ``/state.blade_1.tip_flap``. All
signal fields are ``double`` (exact float64); the units are in the channel metadata (key = signal path). The schema
is stored in the MCAP file as a ``FileDescriptorSet``, so any protobuf-capable reader decodes it without this code.
The descriptor lives in a private ``DescriptorPool`` (no global registration).

Messages are encoded in bulk (``viz.protobuf_batch``): every field is written, zeros too, so all messages of a
recording have one length and numpy fills a block of them at once. The derived series (``/analysis/...`` topics)
use the message ``AnalysisValue { double sim_time = 1; double value = 2; }``.
"""

from __future__ import annotations

import numpy as np
from google.protobuf import descriptor_pb2, descriptor_pool, message_factory

from viz.errors import RecordingError
from viz.protobuf_batch import double_fields, wrap_rows
from viz.recording_data import SignalSpec

STATE_PACKAGE = "whirlflutter.recording"
STATE_MESSAGE_NAME = "State"
STATE_FULL_NAME = f"{STATE_PACKAGE}.{STATE_MESSAGE_NAME}"
STATE_FILE_NAME = "whirlflutter/recording/state.proto"
SIM_TIME_FIELD = "sim_time"
REVOLUTION_FIELD = "revolution"
ANALYSIS_MESSAGE_NAME = "AnalysisValue"
ANALYSIS_FULL_NAME = f"{STATE_PACKAGE}.{ANALYSIS_MESSAGE_NAME}"
ANALYSIS_FILE_NAME = "whirlflutter/recording/analysis_value.proto"
VALUE_FIELD = "value"

_Tree = dict[str, "_Tree | None"]


def _path_tree(signals: tuple[SignalSpec, ...]) -> _Tree:
    tree: _Tree = {}
    for spec in signals:
        *groups, leaf = spec.path.split("/")
        node = tree
        for group in groups:
            child = node.setdefault(group, {})
            assert isinstance(child, dict)
            node = child
        node[leaf] = None
    return tree


def _type_name(group: str) -> str:
    return "".join(part[:1].upper() + part[1:] for part in group.split("_") if part) + "Group"


def _fill_message(message: descriptor_pb2.DescriptorProto, tree: _Tree, first_number: int) -> None:
    double = descriptor_pb2.FieldDescriptorProto.TYPE_DOUBLE
    nested = descriptor_pb2.FieldDescriptorProto.TYPE_MESSAGE
    optional = descriptor_pb2.FieldDescriptorProto.LABEL_OPTIONAL
    used_type_names: set[str] = set()
    for number, (name, child) in enumerate(tree.items(), start=first_number):
        field = message.field.add(name=name, number=number, label=optional)
        if child is None:
            field.type = double
            continue
        type_name = _type_name(name)
        while type_name in used_type_names:
            type_name += "_"
        used_type_names.add(type_name)
        field.type = nested
        field.type_name = type_name
        _fill_message(message.nested_type.add(name=type_name), child, 1)


def state_file_descriptor(signals: tuple[SignalSpec, ...]) -> descriptor_pb2.FileDescriptorProto:
    """The ``.proto`` file (as a descriptor) of the State message for these signals."""
    file_proto = descriptor_pb2.FileDescriptorProto(name=STATE_FILE_NAME, package=STATE_PACKAGE, syntax="proto3")
    state = file_proto.message_type.add(name=STATE_MESSAGE_NAME)
    double = descriptor_pb2.FieldDescriptorProto.TYPE_DOUBLE
    optional = descriptor_pb2.FieldDescriptorProto.LABEL_OPTIONAL
    state.field.add(name=SIM_TIME_FIELD, number=1, label=optional, type=double)
    state.field.add(name=REVOLUTION_FIELD, number=2, label=optional, type=double)
    _fill_message(state, _path_tree(signals), 3)
    return file_proto


def analysis_file_descriptor_set() -> bytes:
    """The serialised ``FileDescriptorSet`` of ``AnalysisValue``."""
    file_proto = descriptor_pb2.FileDescriptorProto(name=ANALYSIS_FILE_NAME, package=STATE_PACKAGE, syntax="proto3")
    message = file_proto.message_type.add(name=ANALYSIS_MESSAGE_NAME)
    double = descriptor_pb2.FieldDescriptorProto.TYPE_DOUBLE
    optional = descriptor_pb2.FieldDescriptorProto.LABEL_OPTIONAL
    message.field.add(name=SIM_TIME_FIELD, number=1, label=optional, type=double)
    message.field.add(name=VALUE_FIELD, number=2, label=optional, type=double)
    return descriptor_pb2.FileDescriptorSet(file=[file_proto]).SerializeToString()


def encode_analysis_values(sim_time: np.ndarray, values: np.ndarray) -> np.ndarray:
    """(K, 18) uint8: one ``AnalysisValue`` per row."""
    return double_fields((1, 2), np.column_stack([sim_time, values]))


def _encode_tree(tree: _Tree, first_number: int, columns: dict[str, int], prefix: str,
                 values: np.ndarray) -> list[np.ndarray]:
    parts = []
    for number, (name, child) in enumerate(tree.items(), start=first_number):
        path = f"{prefix}{name}"
        if child is None:
            parts.append(double_fields((number,), values[:, columns[path]:columns[path] + 1]))
        else:
            nested = np.concatenate(_encode_tree(child, 1, columns, f"{path}/", values), axis=1)
            parts.append(wrap_rows(number, nested))
    return parts


class StateMessageEncoder:
    """Serialises one State message per sample for a fixed set of signals."""

    def __init__(self, signals: tuple[SignalSpec, ...]) -> None:
        self.signals = signals
        file_proto = state_file_descriptor(signals)
        pool = descriptor_pool.DescriptorPool()
        try:
            pool.Add(file_proto)
            self._message_class = message_factory.GetMessageClass(pool.FindMessageTypeByName(STATE_FULL_NAME))
        except (TypeError, KeyError) as error:
            raise RecordingError(
                f"the signal paths {[s.path for s in signals]} do not make a valid protobuf message ({error}): "
                "rename the signals so that no two differ only in case or underscores"
            ) from error
        self.file_descriptor_set = descriptor_pb2.FileDescriptorSet(file=[file_proto]).SerializeToString()
        self._leaf_setters = [self._setter(spec.path) for spec in signals]

    @staticmethod
    def _setter(path: str):
        *groups, leaf = path.split("/")

        def set_value(message, value: float) -> None:
            for group in groups:
                message = getattr(message, group)
            setattr(message, leaf, value)

        return set_value

    def encode_batch(self, sim_time: np.ndarray, revolution: np.ndarray, values: np.ndarray) -> np.ndarray:
        """(N, L) uint8: the serialised State of each sample, every field written (``values`` (N, k) in the order
        of ``signals``)."""
        columns = {spec.path: index for index, spec in enumerate(self.signals)}
        head = double_fields((1, 2), np.column_stack([sim_time, revolution]))
        body = _encode_tree(_path_tree(self.signals), 3, columns, "", np.asarray(values, dtype=np.float64))
        return np.concatenate([head, *body], axis=1)

    def encode(self, sim_time: float, revolution: float, values: list[float]) -> bytes:
        """The serialised State of one sample (``values`` in the order of ``signals``)."""
        message = self._message_class(sim_time=sim_time, revolution=revolution)
        for set_value, value in zip(self._leaf_setters, values, strict=True):
            set_value(message, value)
        return message.SerializeToString(deterministic=True)


def read_signal_field(message: object, path: str) -> float:
    """The value of signal ``path`` in a decoded State message (any protobuf class built from its schema)."""
    for part in path.split("/"):
        message = getattr(message, part)
    return float(message)
