"""Protobuf wire encoding in bulk, for messages whose layout is fixed: numpy fills the numbers of many messages at
once instead of building one protobuf object per message (``viz.mcap_recording``'s /state, /scene and /tf).

The bytes are valid protobuf that any decoder reads as the same message (checked against ``google.protobuf`` in the
tests): every field of a fixed layout is written, also when it is zero (the protobuf runtime would leave a zero out;
decoders read an explicit zero and an absent field alike), and constant fields may come from a message serialised
once by the runtime, concatenated with the encoded ones (protobuf parsers merge concatenated parts of a message).
"""

from __future__ import annotations

import functools

import numpy as np

WIRE_FIXED64 = 1
WIRE_LENGTH_DELIMITED = 2
WIRE_VARINT = 0


@functools.lru_cache(maxsize=4096)
def varint(value: int) -> bytes:
    """Base-128 varint of a non-negative integer."""
    value = int(value)
    if value < 0:
        raise ValueError(f"varint of {value}: only non-negative integers are encoded here")
    out = bytearray()
    while True:
        byte = value & 0x7F
        value >>= 7
        if value:
            out.append(byte | 0x80)
        else:
            out.append(byte)
            return bytes(out)


@functools.lru_cache(maxsize=256)
def key(field_number: int, wire_type: int) -> bytes:
    """The key of a field: varint(field_number << 3 | wire_type)."""
    return varint(field_number << 3 | wire_type)


def length_delimited(field_number: int, payload: bytes) -> bytes:
    """A length-delimited field (nested message, string, packed numbers)."""
    return key(field_number, WIRE_LENGTH_DELIMITED) + varint(len(payload)) + payload


def double_fields(field_numbers: tuple[int, ...], values: np.ndarray) -> np.ndarray:
    """(N, sum of key lengths + 8 per field) uint8: row i holds the double fields ``field_numbers`` with the values
    ``values[i]`` ((N, len(field_numbers)) float64), in that order."""
    values = np.ascontiguousarray(values, dtype="<f8")
    rows = values.shape[0]
    keys = [key(number, WIRE_FIXED64) for number in field_numbers]
    width = sum(len(k) + 8 for k in keys)
    out = np.empty((rows, width), dtype=np.uint8)
    offset = 0
    for column, field_key in enumerate(keys):
        out[:, offset:offset + len(field_key)] = np.frombuffer(field_key, dtype=np.uint8)
        offset += len(field_key)
        out[:, offset:offset + 8] = values[:, column:column + 1].view(np.uint8).reshape(rows, 8)
        offset += 8
    return out


def wrap_rows(field_number: int, rows: np.ndarray) -> np.ndarray:
    """Each row (N, L) uint8, a message of fixed length L, as the length-delimited field ``field_number``."""
    prefix = np.frombuffer(key(field_number, WIRE_LENGTH_DELIMITED) + varint(rows.shape[-1]), dtype=np.uint8)
    return np.concatenate([np.broadcast_to(prefix, (*rows.shape[:-1], prefix.size)), rows], axis=-1)


def repeated_points(field_number: int, points: np.ndarray) -> np.ndarray:
    """(..., k, 3) points as ``k`` repeated Point3/Vector3 fields (x = 1, y = 2, z = 3, doubles): (..., k * 29)."""
    shape = points.shape[:-1]
    flat = double_fields((1, 2, 3), points.reshape(-1, 3))
    wrapped = wrap_rows(field_number, flat)
    return wrapped.reshape(*shape[:-1], shape[-1] * wrapped.shape[-1])


def timestamp(field_number: int, nanoseconds: int) -> bytes:
    """A google.protobuf.Timestamp field (seconds = 1, nanos = 2, varints) of ``nanoseconds`` since the epoch."""
    seconds, nanos = divmod(int(nanoseconds), 1_000_000_000)
    payload = key(1, WIRE_VARINT) + varint(seconds) + key(2, WIRE_VARINT) + varint(nanos)
    return length_delimited(field_number, payload)
