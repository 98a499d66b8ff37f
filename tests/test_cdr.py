"""The raw CDR codec of ltv_msgs_py.cdr against rclpy's own serialisation.

Byte for byte, except the alignment padding: Fast-CDR leaves those bytes uninitialised (they
differ between two serialisations of the same message), ours writes zeros.  Every encoded
message also deserialises with rclpy to the message rclpy would have built."""
from __future__ import annotations

import math

import numpy as np
import pytest
from rclpy.serialization import deserialize_message, serialize_message

from ltv_msgs_py import cdr, contract
from ltv_msgs_py.ros import array_message, clock_message, imu_message, message_class, pose_message

RNG = np.random.default_rng(7)


def same_but_padding(ours: bytes, theirs: bytes, cls) -> None:
    """Equal bytes but where ours has padding: a run of zeros that ends on a 4- or 8-byte boundary."""
    assert len(ours) == len(theirs)
    assert deserialize_message(ours, cls) == deserialize_message(theirs, cls)
    diff = [i for i in range(len(ours)) if ours[i] != theirs[i]]
    for i in diff:
        assert ours[i] == 0, i
        end = i
        while end < len(ours) and ours[end] == 0 and (end - 4) % 4 != 0:
            end += 1
        assert (end - 4) % 4 == 0 and end - i <= 7, (i, end)
TIMES = [0.0, 0.02, 1.0, 88.83915151049631, 1234.56, 1e-9, 4.999999999]


@pytest.mark.parametrize("layout", [contract.COMMAND, contract.TRUTH, contract.WIND, contract.THRUSTERS,
                                    contract.STATUS])
def test_arrays_byte_for_byte(layout):
    for _ in range(20):
        values = tuple(RNG.normal(size=layout.size) * 10.0 ** RNG.integers(-5, 6))
        ours = cdr.encode_array(layout.label, values)
        theirs = bytes(serialize_message(array_message(layout, values)))
        same_but_padding(ours, theirs, message_class(contract.MSG_ARRAY))
        dims, offset, data = cdr.decode_array(theirs)
        assert dims == [(layout.label, layout.size, layout.size)] and offset == 0 and data == values
        assert cdr.array_data(ours) == values


def test_arrays_of_any_shape_decode_like_rclpy():
    cls, dim_cls = message_class(contract.MSG_ARRAY), message_class("std_msgs/msg/MultiArrayDimension")
    for n_dims, n, label in ((0, 0, ""), (2, 3, "a"), (3, 7, "x" * 13), (1, 1, "ünï")):
        msg = cls()
        dims = []
        for i in range(n_dims):
            d = dim_cls()
            d.label, d.size, d.stride = label + str(i), i + 1, 2 * i + 1
            dims.append(d)
        msg.layout.dim, msg.layout.data_offset = dims, 5
        msg.data = [float(v) for v in range(n)]
        got = cdr.decode_array(bytes(serialize_message(msg)))
        assert got == ([(d.label, d.size, d.stride) for d in dims], 5, tuple(msg.data))


def test_imu_pose_clock_byte_for_byte():
    for t in TIMES:
        q = tuple(RNG.normal(size=4))
        w, f, p = tuple(RNG.normal(size=3)), tuple(RNG.normal(size=3)), tuple(RNG.normal(size=3) * 1e3)
        imu = bytes(serialize_message(imu_message(t, q, w, f)))
        same_but_padding(cdr.encode_imu(t, contract.FRAME_BODY, q, w, f), imu, message_class(contract.MSG_IMU))
        assert cdr.decode_imu(imu) == (*cdr.stamp_parts(t), contract.FRAME_BODY, q, w, f)
        pose = bytes(serialize_message(pose_message(t, p, q)))
        same_but_padding(cdr.encode_pose(t, contract.FRAME_LOCAL, p, q), pose, message_class(contract.MSG_POSE))
        assert cdr.decode_pose(pose) == (*cdr.stamp_parts(t), contract.FRAME_LOCAL, p, q)
        clock = bytes(serialize_message(clock_message(t)))
        assert cdr.encode_clock(t) == clock
        msg = deserialize_message(clock, message_class(contract.MSG_CLOCK))
        assert cdr.decode_clock(clock) == (msg.clock.sec, msg.clock.nanosec)
        assert math.isclose(msg.clock.sec + msg.clock.nanosec * 1e-9, t, abs_tol=1e-9)


@pytest.mark.parametrize("raw", [b"", b"\x00\x00\x00\x00\x01\x00\x00\x00", b"\x00\x01\x00\x00",
                                 b"\x00\x01\x00\x00\xff\xff\xff\xff", b"\x00\x01\x00\x00\x01\x00\x00\x00\xff\xff\xff\x7f"])
def test_garbage_raises_value_error(raw):
    for decode in (cdr.decode_array, cdr.decode_imu, cdr.decode_pose, cdr.decode_clock):
        with pytest.raises(ValueError):
            decode(raw)
