#!/usr/bin/env python3
"""ROS 2 adapter of the example flight software: the LTV SIL contract around controller.Controller.

Started by the simulator as ``ltv run SCENARIO --gnc-cmd "python gnc.py"``,
which puts this process on the run's DDS domain and passes the resolved
scenario in ``LTV_SCENARIO``.  Written against docs/interface.md only (plain
rclpy and the standard message packages; nothing of the simulator is
imported):

* subscribe to /ltv/sensors/imu (sensor_msgs/Imu) and /ltv/sensors/pose
  (geometry_msgs/PoseStamped), QoS reliable / keep-all / volatile;
* once the command publisher is matched with its three subscribers (plant,
  RCS driver, recorder) and both sensor topics have their publisher, announce
  readiness: std_msgs/String ``gnc`` on /ltv/sync/ready every 0.2 s until the
  first sensor message arrives (the ready publisher matched with its two readers: plant, recorder);
* exit (code 0) on the end-of-run message, std_msgs/String on /ltv/sync/end
  (QoS reliable / transient local / keep-last 1), within 2 s;
* answer every GNC tick (both sensor messages of the tick received) with one
  /ltv/gnc/command whose ``stamp_s`` repeats the sensors' stamp, and a
  /ltv/gnc/status for the logs and the simulator's progress line.
"""
from __future__ import annotations

import math
import os
import sys

import rclpy
import yaml
from geometry_msgs.msg import PoseStamped
from rclpy.executors import ExternalShutdownException
from rclpy.node import Node
from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy
from sensor_msgs.msg import Imu
from std_msgs.msg import Float64MultiArray, MultiArrayDimension, String

from controller import Controller

COMMAND_LABEL = "ltv_gnc_command:stamp_s|throttle_cmd|gimbal_n_cmd|gimbal_m_cmd|roll_cmd"
STATUS_LABEL = ("ltv_gnc_status:stamp_s|phase|vx_ref|vy_ref|pitch_ref|throttle_trim|gimbal_n_trim|"
                "est_x|est_y|est_z|est_vx|est_vy|est_vz")
QOS = QoSProfile(history=HistoryPolicy.KEEP_ALL, depth=1, reliability=ReliabilityPolicy.RELIABLE,
                 durability=DurabilityPolicy.VOLATILE)
READY_QOS = QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=10, reliability=ReliabilityPolicy.RELIABLE,
                       durability=DurabilityPolicy.VOLATILE)
END_QOS = QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=1, reliability=ReliabilityPolicy.RELIABLE,
                     durability=DurabilityPolicy.TRANSIENT_LOCAL)
READY_PERIOD_S = 0.2
COMMAND_SUBSCRIBERS = 3  # plant, RCS driver, recorder
READY_SUBSCRIBERS = 2  # plant, recorder


def array(label: str, values) -> Float64MultiArray:
    """A Float64MultiArray with the contract's single labelled dimension."""
    msg = Float64MultiArray()
    dim = MultiArrayDimension()
    dim.label, dim.size, dim.stride = label, len(values), len(values)
    msg.layout.dim = [dim]
    msg.layout.data_offset = 0
    msg.data = [float(v) for v in values]
    return msg


def stamp_s(header) -> float:
    return header.stamp.sec + header.stamp.nanosec * 1e-9


class FlightSoftware(Node):
    def __init__(self, scenario: dict):
        super().__init__("example_gnc")
        rates = scenario.get("rates", {})
        self.plant_hz = float(rates.get("plant_hz", 50.0))
        self.every = max(1, int(round(self.plant_hz / float(rates.get("gnc_hz", 50.0)))))
        self.controller = Controller(scenario)
        self.ready_pub = self.create_publisher(String, "/ltv/sync/ready", READY_QOS)  # first: docs/interface.md
        self.cmd_pub = self.create_publisher(Float64MultiArray, "/ltv/gnc/command", QOS)
        self.status_pub = self.create_publisher(Float64MultiArray, "/ltv/gnc/status", QOS)
        self.imu_sub = self.create_subscription(Imu, "/ltv/sensors/imu", self.on_imu, QOS)
        self.pose_sub = self.create_subscription(PoseStamped, "/ltv/sensors/pose", self.on_pose, QOS)
        self.end_sub = self.create_subscription(String, "/ltv/sync/end", self.on_end, END_QOS)
        self.ended: str | None = None
        self.imu: dict[int, tuple] = {}
        self.pose: dict[int, tuple] = {}
        self.started = False
        self.phase = None
        self.ticks = 0
        self.timer = self.create_timer(READY_PERIOD_S, self.announce)

    def announce(self) -> None:
        """Announce readiness once every endpoint is matched, until the first sensor tick arrives."""
        if self.started:
            self.timer.cancel()
            return
        if (self.cmd_pub.get_subscription_count() >= COMMAND_SUBSCRIBERS
                and self.ready_pub.get_subscription_count() >= READY_SUBSCRIBERS
                and self.imu_sub.get_publisher_count() >= 1 and self.pose_sub.get_publisher_count() >= 1):
            self.ready_pub.publish(String(data="gnc"))

    def on_end(self, msg: String) -> None:
        self.ended = msg.data

    def tick_of(self, t: float) -> int:
        return int(round(t * self.plant_hz))

    def on_imu(self, msg: Imu) -> None:
        o, w, a = msg.orientation, msg.angular_velocity, msg.linear_acceleration
        t = stamp_s(msg.header)
        self.imu[self.tick_of(t)] = (t, ((o.x, o.y, o.z, o.w), (w.x, w.y, w.z), (a.x, a.y, a.z)))
        self.answer(self.tick_of(t))

    def on_pose(self, msg: PoseStamped) -> None:
        p = msg.pose.position
        t = stamp_s(msg.header)
        self.pose[self.tick_of(t)] = (t, (p.x, p.y, p.z))
        self.answer(self.tick_of(t))

    def answer(self, k: int) -> None:
        self.started = True
        if k not in self.imu or k not in self.pose:
            return
        t, imu = self.imu.pop(k)
        _, pos = self.pose.pop(k)
        for box in (self.imu, self.pose):  # drop anything older than this tick
            for old in [kk for kk in box if kk < k]:
                del box[old]
        if k % self.every != 0:
            return
        c = self.controller.step(t, imu, pos)
        if not all(math.isfinite(v) for v in (c.throttle, c.gimbal_n, c.gimbal_m, c.roll)):
            raise RuntimeError(f"non-finite command at t={t}: {c}")
        self.cmd_pub.publish(array(COMMAND_LABEL, (t, c.throttle, c.gimbal_n, c.gimbal_m, c.roll)))
        est_p, est_v = self.controller.pos, self.controller.vel
        self.status_pub.publish(array(STATUS_LABEL, (t, c.phase, c.vx_ref, c.vy_ref, c.pitch_ref, c.throttle, 0.0,
                                                     *est_p, *est_v)))
        self.ticks += 1
        if c.phase != self.phase:
            self.phase = c.phase
            print(f"t={t:8.2f} s  phase {c.phase}  altitude {est_p[1]:8.2f} m", flush=True)


def main() -> int:
    path = os.environ.get("LTV_SCENARIO")
    scenario = yaml.safe_load(open(path)) if path else {}
    rclpy.init()
    node = FlightSoftware(scenario or {})
    print(f"example GNC up (ROS_DOMAIN_ID={os.environ.get('ROS_DOMAIN_ID')}, scenario {path})", flush=True)
    try:
        while rclpy.ok() and node.ended is None:
            rclpy.spin_once(node, timeout_sec=0.1)
        if node.ended is not None:
            print(f"example GNC: end of run ({node.ended})", flush=True)
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    finally:
        print(f"example GNC: {node.ticks} ticks answered", flush=True)
        node.destroy_node()
        rclpy.try_shutdown()
    return 0


if __name__ == "__main__":
    sys.exit(main())
