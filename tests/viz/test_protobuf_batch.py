"""Bulk protobuf encoding (``viz.protobuf_batch``) gives messages that the protobuf runtime reads as the same
values, zeros and negative numbers included."""

from __future__ import annotations

import numpy as np
from google.protobuf.timestamp_pb2 import Timestamp

from viz.mcap_state_message import StateMessageEncoder, encode_analysis_values
from viz.protobuf_batch import timestamp, varint
from viz.recording_data import SignalSpec

SPECS = (SignalSpec("wing_tip/x_h", "m"), SignalSpec("rotor/teeter", "rad"), SignalSpec("wing_tip/z_h", "m"),
         SignalSpec("flight/inflow_ratio", "1"), SignalSpec("blade_1/flap_angle", "rad"))


def test_bulk_state_messages_decode_to_the_values_written() -> None:
    encoder = StateMessageEncoder(SPECS)
    values = np.array([[0.0, 1.5, -2.0, 3.0, 1e-300], [-0.0, 0.0, 0.0, 1.2, -7.25], [np.pi, -1e9, 2.5e-12, 0.0, 0.0]])
    sim_time, revolution = np.array([0.0, 0.1, 0.2]), np.array([0.0, 0.25, 0.5])
    rows = encoder.encode_batch(sim_time, revolution, values)
    message_class = encoder._message_class
    for row, expected, t, rev in zip(rows, values, sim_time, revolution):
        message = message_class()
        message.ParseFromString(row.tobytes())
        assert (message.sim_time, message.revolution) == (t, rev)
        assert [message.wing_tip.x_h, message.rotor.teeter, message.wing_tip.z_h, message.flight.inflow_ratio,
                message.blade_1.flap_angle] == expected.tolist()
        reference = message_class()
        reference.ParseFromString(encoder.encode(float(t), float(rev), expected.tolist()))
        assert reference == message


def test_varints_timestamps_and_analysis_values_match_the_runtime() -> None:
    assert [varint(v) for v in (0, 1, 127, 128, 300, 2**35)] == [
        b"\x00", b"\x01", b"\x7f", b"\x80\x01", b"\xac\x02", b"\x80\x80\x80\x80\x80\x01"]
    stamp = Timestamp()
    stamp.ParseFromString(timestamp(1, 1_797_501_600_123_456_789)[2:])
    assert (stamp.seconds, stamp.nanos) == (1_797_501_600, 123_456_789)
    rows = encode_analysis_values(np.array([0.5, 1.25]), np.array([-0.0031, 0.0]))
    assert rows.shape == (2, 18)
    assert np.frombuffer(rows[0, 1:9].tobytes(), "<f8")[0] == 0.5
    assert np.frombuffer(rows[0, 10:18].tobytes(), "<f8")[0] == -0.0031
