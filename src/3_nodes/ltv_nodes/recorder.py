"""Recorder node: every contract topic into ``run.mcap`` (ros2 profile, CDR payloads).

Subscriptions are raw (the serialized CDR bytes are written as received, never
re-encoded).  The log time of a message is the simulated time of its stamp, so
a recording replays with the flight's own timing; the publish time is the wall
receive time.  Chunks are flushed as the run goes (see :mod:`ltv_nodes.mcap_log`), so
a killed run keeps what it recorded up to about the last second.  On SIGINT /
SIGTERM the node drains what is still in flight, then closes the file with
its summary section and the rosbag2 metadata.
"""
from __future__ import annotations

import os
import struct
import sys
import time
from pathlib import Path

from ltv_assembly.names import GncSource
from ltv_msgs_py import contract
from ltv_msgs_py.cdr import array_data
from ltv_msgs_py.ros import message_class, qos_profile
from ltv_nodes.entry import main_for
from ltv_nodes.mcap_log import McapRecorder, qos_profiles_yaml
from ltv_nodes.node import LtvNode

_STAMP = struct.Struct("<iI")


def array_element_from_cdr(raw: bytes, index: int) -> float:
    """Element ``index`` of a serialized Float64MultiArray (little-endian CDR), without deserialising."""
    data = array_data(raw)
    if index >= len(data):
        raise ValueError(f"array has {len(data)} elements, no element {index}")
    return data[index]


def stamp_ns_from_cdr(type_name: str, raw: bytes) -> int:
    """Simulated time [ns] carried by a serialized contract message, read from the CDR bytes.

    Clock, Imu and PoseStamped start (after the 4-byte encapsulation header)
    with a builtin_interfaces/Time; a contract Float64MultiArray carries the
    time in data[0] after its layout.  Reading the few bytes directly avoids
    deserialising every message in the recorder.  Little-endian CDR only.
    """
    if raw[1] != 1:  # encapsulation kind 0x0001 = CDR little endian
        raise ValueError("not little-endian CDR")
    if type_name != contract.MSG_ARRAY:
        sec, nsec = _STAMP.unpack_from(raw, 4)
        return sec * 1_000_000_000 + nsec
    return int(round(array_element_from_cdr(raw, contract.STAMP_INDEX) * 1e9))


class RecorderNode(LtvNode):
    """Writes every contract topic it receives into ``run.mcap`` (parameter ``output``; default
    ``RUN_DIR/run.mcap``), and the handshake topics with their own QoS.
    """

    role = "recorder"

    def __init__(self, stop: dict[str, bool] | None = None):
        super().__init__(stop)
        self.declare_parameter("output", "")
        path = self.get_parameter("output").value or str(Path(self.run_dir) / "run.mcap")
        self.path = path
        self.writer = McapRecorder(path)
        q = contract.QOS_LOCKSTEP
        self.counts: dict[str, int] = {}
        self.last_rx = time.monotonic()
        self.bad_stamps: dict[str, int] = {}
        self.write_errors = 0
        with_faults = bool(self.system.faults)
        for topic in contract.data_topics(bool(self.system.retargets), self.system.flight_sensors is not None):
            if topic.only_with_faults and not with_faults:
                continue
            self.writer.add_channel(topic.name, topic.type, qos_profiles_yaml(q.reliability, q.durability,
                                                                              q.history, q.depth))
            cls = message_class(topic.type)
            optional = topic.optional_for_external_gnc and self.gnc_kind != GncSource.BUILTIN
            # only the plant's messages start the flight: in real time the RCS driver ticks on its own
            # clock, and an external GNC may publish, before the plant has heard the announcements
            self.subscription(topic.key, lambda raw, t=topic, c=cls: self.on_raw(t, c, raw),
                              expect=0 if optional else 1, raw=True, starts_flight=topic.publisher == "plant")
        # the handshake (readiness announcements, end of run), each with its own QoS; its publishers
        # come and go, so nothing waits for them
        self.last_log_ns = 0
        self.sync_counts: dict[str, int] = {}
        for topic in contract.SYNC_TOPICS:
            sq = contract.SYNC_QOS[topic.key]
            self.writer.add_channel(topic.name, topic.type, qos_profiles_yaml(sq.reliability, sq.durability,
                                                                              sq.history, sq.depth))
            self.create_subscription(message_class(topic.type), topic.name,
                                     lambda raw, t=topic: self.on_sync(t, raw), qos_profile(sq), raw=True)

    def on_raw(self, topic, cls, raw: bytes) -> None:
        now = time.time_ns()
        try:
            log_ns = stamp_ns_from_cdr(topic.type, raw)
        except Exception:  # noqa: BLE001 - an undecodable message is still recorded, at receive time
            log_ns = now
        if not 0 <= log_ns < 2 ** 63:  # a negative or absurd stamp (-1 s, 1e12 s): recorded at receive time
            log_ns = now
            self.bad_stamps[topic.name] = self.bad_stamps.get(topic.name, 0) + 1
        try:
            self.writer.write(topic.name, bytes(raw), log_ns, now)
        except Exception as exc:  # noqa: BLE001 - one message never stops the recording
            self.write_errors += 1
            if self.write_errors <= 3:
                self.get_logger().error(f"recorder: could not record a message on {topic.name}: {exc!r}")
            return
        self.counts[topic.name] = self.counts.get(topic.name, 0) + 1
        self.last_rx = time.monotonic()
        self.last_log_ns = max(self.last_log_ns, log_ns)

    def on_sync(self, topic, raw: bytes) -> None:
        """A handshake message carries no simulated time: it is logged at the latest simulated time
        recorded so far (0 for the readiness announcements, which come before the flight).
        """
        self.writer.write(topic.name, raw, self.last_log_ns, time.time_ns())
        self.sync_counts[topic.name] = self.sync_counts.get(topic.name, 0) + 1
        self.last_rx = time.monotonic()

    def run(self, executor, stop) -> None:
        super().run(executor, stop)
        # drain: keep receiving until nothing arrived for 0.3 s (at most 5 s)
        end = time.monotonic() + 5.0
        while time.monotonic() < end and time.monotonic() - self.last_rx < 0.3:
            executor.spin_once(timeout_sec=0.05)

    def shutdown(self) -> None:
        self.writer.close()

    def result(self) -> dict:
        out = super().result()
        out.update({"output": self.path, "messages": self.counts, "sync_messages": self.sync_counts,
                    "bad_stamps": self.bad_stamps, "write_errors": self.write_errors,
                    "niceness": os.nice(0)})  # as the orchestrator started it (OBSERVER_NICENESS in real time)
        return out


def main(argv=None) -> int:
    return main_for(RecorderNode, argv)


if __name__ == "__main__":
    sys.exit(main())
