"""ROS 2 side of the contract: message classes, QoS profiles, packing and validation.

Everything here follows :mod:`ltv_msgs_py.contract`; nodes (ours and external
ones written in Python) use these functions rather than building messages by
hand.  Importing this module imports rclpy and the message packages.
"""
from __future__ import annotations

import importlib
import math

from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy

from . import contract
from .contract import Layout, MalformedMessage, QosSpec, validate_array

_TYPES: dict[str, type] = {}


def message_class(type_name: str) -> type:
    """The Python class of ``pkg/msg/Name``."""
    cls = _TYPES.get(type_name)
    if cls is None:
        pkg, _, name = type_name.split("/")
        cls = getattr(importlib.import_module(f"{pkg}.msg"), name)
        _TYPES[type_name] = cls
    return cls


def qos_profile(spec: QosSpec = contract.QOS_LOCKSTEP) -> QoSProfile:
    history = HistoryPolicy.KEEP_ALL if spec.history == "keep_all" else HistoryPolicy.KEEP_LAST
    return QoSProfile(
        history=history,
        depth=max(1, spec.depth),
        reliability=ReliabilityPolicy.RELIABLE if spec.reliability == "reliable" else ReliabilityPolicy.BEST_EFFORT,
        durability=DurabilityPolicy.TRANSIENT_LOCAL if spec.durability == "transient_local" else DurabilityPolicy.VOLATILE,
    )


def topic_class(key: str) -> type:
    return message_class(contract.TOPIC[key].type)


# -- time ---------------------------------------------------------------------
def to_stamp(t: float, msg_time) -> None:
    """Write simulated time ``t`` [s] into a builtin_interfaces/Time."""
    ns = int(round(t * 1e9))
    msg_time.sec, msg_time.nanosec = divmod(ns, 1_000_000_000)


def from_stamp(msg_time) -> float:
    return msg_time.sec + msg_time.nanosec * 1e-9


def tick_of(t: float, period_s: float) -> int:
    """Index of the base tick at time ``t`` (stamps are exact to the nanosecond)."""
    return int(round(t / period_s))


def checked_tick(t: float, period_s: float, what: str) -> int:
    """The tick of stamp ``t``; MalformedMessage when ``t`` is more than contract.STAMP_TOLERANCE_S off its tick."""
    k = tick_of(t, period_s)
    if abs(t - k * period_s) > contract.STAMP_TOLERANCE_S or k < 0:
        raise MalformedMessage(f"{what}: stamp {t!r} s is not on a plant tick (period {period_s:g} s)")
    return k


# -- Float64MultiArray --------------------------------------------------------
_LAYOUT_MSGS: dict[str, object] = {}


def array_message(layout: Layout, values) -> object:
    """A Float64MultiArray with the layout's labelled dimension and ``values``."""
    array_cls = message_class(contract.MSG_ARRAY)
    dim_cls = message_class("std_msgs/msg/MultiArrayDimension")
    msg = array_cls()
    dim = dim_cls()
    dim.label = layout.label
    dim.size = layout.size
    dim.stride = layout.size
    msg.layout.dim = [dim]
    msg.layout.data_offset = 0
    if len(values) != layout.size:
        raise ValueError(f"{layout.name}: {len(values)} values, expected {layout.size}")
    msg.data = [float(v) for v in values]
    return msg


def read_array(layout: Layout, msg, ranges: dict | None = None) -> tuple:
    """Validated data of a received Float64MultiArray (raises MalformedMessage)."""
    dims = msg.layout.dim
    if len(dims) != 1:
        raise MalformedMessage(f"{layout.name}: {len(dims)} layout dimensions, expected 1 labelled "
                               f"{layout.label!r}")
    if msg.layout.data_offset != 0:
        raise MalformedMessage(f"{layout.name}: data_offset {msg.layout.data_offset}, expected 0")
    return validate_array(layout, dims[0].label, msg.data, ranges)


# -- sensor messages ----------------------------------------------------------
def imu_message(t: float, quaternion, body_rates, specific_force) -> object:
    msg = message_class(contract.MSG_IMU)()
    msg.header.frame_id = contract.FRAME_BODY
    to_stamp(t, msg.header.stamp)
    o = msg.orientation
    o.x, o.y, o.z, o.w = (float(v) for v in quaternion)
    w = msg.angular_velocity
    w.x, w.y, w.z = (float(v) for v in body_rates)
    a = msg.linear_acceleration
    a.x, a.y, a.z = (float(v) for v in specific_force)
    msg.orientation_covariance[0] = -1.0  # not provided
    msg.angular_velocity_covariance[0] = -1.0
    msg.linear_acceleration_covariance[0] = -1.0
    return msg


def pose_message(t: float, position, quaternion, frame_id: str = contract.FRAME_LOCAL) -> object:
    msg = message_class(contract.MSG_POSE)()
    msg.header.frame_id = frame_id
    to_stamp(t, msg.header.stamp)
    p = msg.pose.position
    p.x, p.y, p.z = (float(v) for v in position)
    o = msg.pose.orientation
    o.x, o.y, o.z, o.w = (float(v) for v in quaternion)
    return msg


def _finite(name: str, values) -> tuple:
    out = tuple(float(v) for v in values)
    for v in out:
        if not math.isfinite(v):
            raise MalformedMessage(f"{name}: {v!r} is not finite")
    return out


def _unit(name: str, q) -> tuple:
    n = math.sqrt(sum(c * c for c in q))
    if abs(n - 1.0) > 1e-3:
        raise MalformedMessage(f"{name}: quaternion norm {n:.6f} is not 1 (tolerance 1e-3)")
    return q


def read_imu(msg) -> tuple[float, tuple, tuple, tuple]:
    """(stamp, quaternion (x,y,z,w), body rates, specific force) of a valid Imu message."""
    if msg.header.frame_id != contract.FRAME_BODY:
        raise MalformedMessage(f"imu: frame_id {msg.header.frame_id!r}, expected {contract.FRAME_BODY!r}")
    o, w, a = msg.orientation, msg.angular_velocity, msg.linear_acceleration
    q = _unit("imu.orientation", _finite("imu.orientation", (o.x, o.y, o.z, o.w)))
    return (from_stamp(msg.header.stamp), q, _finite("imu.angular_velocity", (w.x, w.y, w.z)),
            _finite("imu.linear_acceleration", (a.x, a.y, a.z)))


def read_pose(msg) -> tuple[float, tuple, tuple]:
    """(stamp, position, quaternion) of a valid PoseStamped in ltv_local."""
    if msg.header.frame_id != contract.FRAME_LOCAL:
        raise MalformedMessage(f"pose: frame_id {msg.header.frame_id!r}, expected {contract.FRAME_LOCAL!r}")
    p, o = msg.pose.position, msg.pose.orientation
    return (from_stamp(msg.header.stamp), _finite("pose.position", (p.x, p.y, p.z)),
            _unit("pose.orientation", _finite("pose.orientation", (o.x, o.y, o.z, o.w))))


def clock_message(t: float) -> object:
    msg = message_class(contract.MSG_CLOCK)()
    to_stamp(t, msg.clock)
    return msg
