"""Reading contract messages straight from their serialized CDR bytes (no ROS import).

Used where deserialising every message would cost too much (the recorder, the
orchestrator's progress line, the Rerun converter).  Little-endian CDR only,
as rmw_fastrtps writes it.
"""
from __future__ import annotations

import struct

_U32 = struct.Struct("<I")


def array_data(raw) -> tuple:
    """The ``data`` of a serialized std_msgs/Float64MultiArray."""
    if raw[1] != 1:  # encapsulation kind 0x0001 = CDR little endian
        raise ValueError("not little-endian CDR")
    b = memoryview(raw)[4:]
    off = 0
    (n_dims,) = _U32.unpack_from(b, off)
    off += 4
    for _ in range(n_dims):
        (n,) = _U32.unpack_from(b, off)  # label length including the terminating NUL
        off = ((off + 4 + n + 3) & ~3) + 8  # label, padding, size, stride
    off += 4  # data_offset
    (n_data,) = _U32.unpack_from(b, off)
    off = (off + 4 + 7) & ~7
    return struct.unpack_from(f"<{n_data}d", b, off)
