"""The nodes' hot paths on serialized bytes (issue 14, raw CDR) against the message-object paths.

Independent truth: rclpy's own serialisation.  Every encoder of the hot path gives the bytes of the
generic codec (which tests/test_cdr.py checks against rclpy), and every bytes reader accepts and
rejects exactly what the message reader does, with the same values and the same reason, over a corpus
of malformed messages (the kinds tests/fixtures/injector.py sends, and more) serialized by rclpy."""
from __future__ import annotations

import math
import struct

import numpy as np
import pytest
from rclpy.serialization import deserialize_message, serialize_message

from ltv_msgs_py import cdr, contract
from ltv_msgs_py.contract import COMMAND, FAULTS, STATUS, THRUSTERS, TRUTH, WIND, MalformedMessage, validate_array
from ltv_msgs_py.ros import (array_bytes, array_message, clock_bytes, clock_message, imu_bytes, imu_message,
                             message_class, pose_bytes, pose_message, read_array, read_array_bytes, read_imu,
                             read_imu_bytes, read_pose, read_pose_bytes)

NAN, INF = math.nan, math.inf
Q_UP = (0.0, 0.0, math.sqrt(0.5), math.sqrt(0.5))
LAYOUTS = (TRUTH, COMMAND, STATUS, THRUSTERS, WIND, FAULTS)
RNG = np.random.default_rng(14)


def outcome(fn, *args):
    """('ok', value) or ('rejected', reason); any other exception fails the test."""
    try:
        return "ok", fn(*args)
    except MalformedMessage as exc:
        return "rejected", str(exc)


def same_outcome(msg_reader, bytes_reader, msg, *args):
    """The message reader on what a subscriber deserialises, the bytes reader on the bytes on the wire."""
    raw = bytes(serialize_message(msg))
    received = deserialize_message(raw, type(msg))
    a = outcome(msg_reader, *args[:1], received, *args[1:])
    b = outcome(bytes_reader, *args[:1], raw, *args[1:])
    assert a == b
    return a


# -- encoders --------------------------------------------------------------------------------
def valid_values(layout):
    """Values inside every element's range (finite bounds or +-1e3)."""
    lo = np.array([max(e.lo, -1e3) for e in layout.elements])
    hi = np.array([min(e.hi, 1e3) for e in layout.elements])
    return tuple(lo + (hi - lo) * RNG.random(layout.size))


@pytest.mark.parametrize("layout", LAYOUTS, ids=lambda x: x.name)
def test_array_bytes_are_the_codecs_and_rclpys_message(layout):
    for _ in range(10):
        v = valid_values(layout)
        raw = array_bytes(layout, v)
        assert raw == cdr.encode_array(layout.label, v)
        assert deserialize_message(raw, message_class(contract.MSG_ARRAY)) == array_message(layout, v)
        assert read_array_bytes(layout, raw) == read_array(layout, array_message(layout, v)) == v
    with pytest.raises(ValueError, match=layout.name):
        array_bytes(layout, (0.0,) * (layout.size + 1))
    with pytest.raises(ValueError, match=layout.name):
        array_message(layout, (0.0,) * (layout.size + 1))


def test_numpy_and_python_numbers_encode_alike():
    v = np.linspace(-1.0, 1.0, WIND.size)
    assert array_bytes(WIND, v) == array_bytes(WIND, tuple(float(x) for x in v)) == cdr.encode_array(WIND.label, v)
    assert array_bytes(THRUSTERS, (0.5, True, False, np.int64(1), 0, np.float64(-0.25))) == \
        array_bytes(THRUSTERS, (0.5, 1.0, 0.0, 1.0, 0.0, -0.25))


def test_imu_pose_clock_bytes_are_the_codecs_and_rclpys_message():
    for t in (0.0, 0.02, 1.0, 88.83915151049631, 1e-9, 4.999999999, 99999.98):
        q, w, f, p = (tuple(RNG.normal(size=n)) for n in (4, 3, 3, 3))
        raw = imu_bytes(t, q, w, f)
        assert raw == cdr.encode_imu(t, contract.FRAME_BODY, q, w, f)
        assert deserialize_message(raw, message_class(contract.MSG_IMU)) == imu_message(t, q, w, f)
        for frame in (contract.FRAME_LOCAL, contract.FRAME_BODY, "map"):
            raw = pose_bytes(t, p, q, frame)
            assert raw == cdr.encode_pose(t, frame, p, q)
            assert deserialize_message(raw, message_class(contract.MSG_POSE)) == pose_message(t, p, q, frame)
        assert clock_bytes(t) == bytes(serialize_message(clock_message(t)))


# -- decoders: the fast shapes against the generic decoders ----------------------------------
def decoded(fn, raw):
    try:
        return fn(raw)
    except ValueError:
        return "ValueError"


def test_shapes_decode_like_the_generic_decoders_whatever_the_padding():
    """rclpy (Fast-CDR) leaves the padding uninitialised: the shapes must not depend on it."""
    shape = cdr.ArrayShape(COMMAND.label, COMMAND.size)
    imu, pose = cdr.ImuShape(contract.FRAME_BODY), cdr.PoseShape(contract.FRAME_LOCAL)
    v = valid_values(COMMAND)
    for raw, fast, generic in ((cdr.encode_array(COMMAND.label, v), shape.decode, cdr.decode_array),
                               (cdr.encode_imu(1.5, contract.FRAME_BODY, Q_UP, (1, 2, 3), (4, 5, 6)), imu.decode,
                                cdr.decode_imu),
                               (cdr.encode_pose(1.5, contract.FRAME_LOCAL, (1, 2, 3), Q_UP), pose.decode,
                                cdr.decode_pose)):
        assert fast(raw) == generic(raw)
        # any one byte changed (padding included: rclpy leaves it uninitialised): the same as the generic decoder
        for i in range(len(raw)):
            dirty = bytearray(raw)
            dirty[i] ^= 0xAB
            assert decoded(fast, bytes(dirty)) == decoded(generic, bytes(dirty)), i
        for cut in (0, 3, 4, 11, len(raw) - 8, len(raw) - 1):
            with pytest.raises(ValueError):
                fast(raw[:cut])
        assert fast(raw + b"\0" * 8) == generic(raw + b"\0" * 8)  # trailing bytes: as the generic decoder


# -- the acceptance rules: bytes readers reject exactly what the message readers reject -----------
def _array(layout, values, label=None, extra=0, dims=1, offset=0, dim_size=None):
    msg = array_message(layout, values)
    if label is not None:
        msg.layout.dim[0].label = label
    if dim_size is not None:
        msg.layout.dim[0].size = msg.layout.dim[0].stride = dim_size
    if extra:
        msg.data = list(msg.data) + [0.0] * extra if extra > 0 else list(msg.data)[:extra]
    if dims == 0:
        msg.layout.dim = []
    if dims == 2:
        dim = message_class("std_msgs/msg/MultiArrayDimension")()
        dim.label, dim.size, dim.stride = "extra", 1, 1
        msg.layout.dim = list(msg.layout.dim) + [dim]
    msg.layout.data_offset = offset
    return msg


def array_corpus(layout, t=1.0):
    good = valid_values(layout)
    good = (t, *good[1:])
    yield _array(layout, good)
    for kw in (dict(label="bogus:layout"), dict(label=layout.label + "|"), dict(label=layout.label[:-1] + "X"),
               dict(label=""), dict(extra=1), dict(extra=-1), dict(dims=0), dict(dims=2), dict(offset=1),
               dict(dim_size=layout.size + 3)):
        yield _array(layout, good, **kw)
    for i, e in enumerate(layout.elements):
        for bad in (NAN, INF, -INF, e.lo, e.hi, math.nextafter(e.lo, -INF), math.nextafter(e.hi, INF), 1e300, -1e300):
            v = list(good)
            v[i] = bad
            yield _array(layout, v)


@pytest.mark.parametrize("layout", LAYOUTS, ids=lambda x: x.name)
def test_array_readers_agree_on_a_corpus_of_malformed_messages(layout):
    kinds = {"ok": 0, "rejected": 0}
    gmax = 0.2
    for msg in array_corpus(layout):
        kinds[same_outcome(read_array, read_array_bytes, msg, layout)[0]] += 1
        if layout is COMMAND:  # the nodes' narrowed gimbal ranges
            ranges = {"gimbal_n_cmd": (-gmax, gmax), "gimbal_m_cmd": (-gmax, gmax)}
            same_outcome(read_array, read_array_bytes, msg, layout, ranges)
    assert kinds["ok"] > 0 and kinds["rejected"] > 10  # the corpus has both


def test_the_narrowed_ranges_reject_in_both_readers():
    ranges = {"gimbal_n_cmd": (-0.2, 0.2), "gimbal_m_cmd": (-0.2, 0.2)}
    msg = array_message(COMMAND, (1.0, 0.5, 0.3, 0.0, 0.0))
    for reader, m in ((read_array, msg), (read_array_bytes, bytes(serialize_message(msg)))):
        assert reader(COMMAND, m) == (1.0, 0.5, 0.3, 0.0, 0.0)
        with pytest.raises(MalformedMessage, match=r"gimbal_n_cmd: 0.3 is outside \[-0.2, 0.2\]"):
            reader(COMMAND, m, ranges)


def imu_corpus(t=1.0):
    w, f = (0.1, 0.2, 0.3), (0.0, 9.81, 0.0)
    for tt, q, ww, ff in ((t, Q_UP, w, f), (t, (0.0, 0.0, 0.0, 2.0), w, f), (t, Q_UP, (NAN, 0.0, 0.0), f),
                          (t, Q_UP, (1e6, 0.0, 0.0), f), (t, Q_UP, w, (0.0, INF, 0.0)), (t, Q_UP, w, (-1e4, 0, 0)),
                          (t, Q_UP, w, (-1e4 - 1, 0, 0)), (t, (NAN, 0, 0, 1), w, f), (t, (0, 0, 0, 1.0005), w, f),
                          (t, (0, 0, 0, 1.002), w, f), (t - 0.02, Q_UP, w, f), (-2.0, Q_UP, w, f), (1e12, Q_UP, w, f),
                          (t + 0.3 * 0.02, Q_UP, w, f)):
        yield imu_message(tt, q, ww, ff)
    for frame in ("map", "", contract.FRAME_LOCAL, contract.FRAME_BODY + " "):
        m = imu_message(t, Q_UP, w, f)
        m.header.frame_id = frame
        yield m
    m = imu_message(t, Q_UP, w, f)  # a stamp that is not normalised: rclpy takes any uint32 nanosec
    m.header.stamp.sec, m.header.stamp.nanosec = 0, 1_020_000_000
    yield m


def pose_corpus(t=1.0):
    for tt, p, q in ((t, (0.0, 2000.0, 0.0), Q_UP), (t, (0.0, 2000.0, NAN), Q_UP), (t, (0.0, 1e9, 0.0), Q_UP),
                     (t, (1e7, -1e7, 0.0), Q_UP), (t, (0.0, 5.0, 0.0), (1, 1, 1, 1)), (t, (0, 0, 0), (0, 0, 0, -INF)),
                     (t - 0.02, (0.0, 2000.0, 0.0), Q_UP), (-1.0, (0.0, 1.0, 0.0), Q_UP)):
        yield pose_message(tt, p, q)
    for frame in (contract.FRAME_BODY, "", "ltv_locall"):
        yield pose_message(t, (0.0, 1.0, 0.0), Q_UP, frame_id=frame)
    m = pose_message(t, (0.0, 1.0, 0.0), Q_UP)
    m.header.stamp.sec, m.header.stamp.nanosec = 1, 4_000_000_000
    yield m


def test_imu_and_pose_readers_agree_on_a_corpus_of_malformed_messages():
    seen = {"ok": 0, "rejected": 0}
    for msg in imu_corpus():
        seen[same_outcome(read_imu, read_imu_bytes, msg)[0]] += 1
    for msg in pose_corpus():
        seen[same_outcome(read_pose, read_pose_bytes, msg)[0]] += 1
    assert seen["ok"] >= 4 and seen["rejected"] >= 15


def test_a_non_normalised_stamp_reads_alike():
    m = imu_message(1.0, Q_UP, (0.0, 0.0, 0.0), (0.0, 0.0, 0.0))
    m.header.stamp.sec, m.header.stamp.nanosec = 0, 1_020_000_000
    t = read_imu_bytes(bytes(serialize_message(m)))[0]
    assert t == read_imu(m)[0] == 0 + 1_020_000_000 * 1e-9


@pytest.mark.parametrize("raw", [b"", b"\x00", b"\x00\x01\x00\x00", b"\x01\x00\x00\x00" + b"\x00" * 400,
                                 b"\x00\x01\x00\x00\xff\xff\xff\xff", b"\x00\x01\x00\x00" + b"\xff" * 400])
def test_bytes_that_are_no_message_are_malformed_not_a_crash(raw):
    for layout in LAYOUTS:
        with pytest.raises(MalformedMessage, match=layout.name):
            read_array_bytes(layout, raw)
    with pytest.raises(MalformedMessage, match="imu"):
        read_imu_bytes(raw)
    with pytest.raises(MalformedMessage, match="pose"):
        read_pose_bytes(raw)


def test_a_message_of_another_type_is_rejected_by_the_bytes_readers():
    imu = imu_bytes(1.0, Q_UP, (0.0, 0.0, 0.0), (0.0, 0.0, 0.0))
    pose = pose_bytes(1.0, (0.0, 0.0, 0.0), Q_UP)
    arr = array_bytes(WIND, (1.0, 0.0, 0.0, 0.0, 0.0))
    for reader, raw in ((read_imu_bytes, pose), (read_imu_bytes, arr), (read_pose_bytes, imu),
                        (read_pose_bytes, arr), (lambda r: read_array_bytes(WIND, r), imu),
                        (lambda r: read_array_bytes(COMMAND, r), arr)):
        with pytest.raises(MalformedMessage):
            reader(raw)


# -- validate_array's fast path (shared by both readers) against the element-by-element rule ------
def reference_validate(layout, data, ranges=None):
    """The rule as docs/interface.md states it, element by element."""
    for e, v in zip(layout.elements, data):
        lo, hi = (ranges or {}).get(e.name, (e.lo, e.hi))
        if not math.isfinite(v) or v < lo or v > hi:
            return False
    return True


@pytest.mark.parametrize("layout", LAYOUTS, ids=lambda x: x.name)
def test_validate_array_accepts_exactly_the_finite_in_range_values(layout):
    specials = [NAN, INF, -INF, 0.0, -0.0, 1e300, -1e300, 5e-324, struct.unpack("<d", b"\xff" * 8)[0]]
    for e in layout.elements:
        specials += [e.lo, e.hi, math.nextafter(e.lo, -INF), math.nextafter(e.hi, INF)]
    ranges_list = [None, {layout.elements[1].name: (-0.1, 0.1)}]
    for _ in range(300):
        v = list(valid_values(layout))
        for i in RNG.choice(layout.size, size=RNG.integers(0, 3), replace=False):
            v[i] = specials[RNG.integers(len(specials))]
        for ranges in ranges_list:
            ok = reference_validate(layout, v, ranges)
            try:
                got = validate_array(layout, layout.label, v, ranges)
            except MalformedMessage:
                assert not ok, v
            else:
                assert ok and got == tuple(v), v
