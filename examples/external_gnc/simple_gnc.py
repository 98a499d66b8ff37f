#!/usr/bin/env python3
"""A reference *external* GNC for the LTV SIL, written against docs/interface.md only.

It deliberately imports nothing from the project: topic names, layout labels,
ranges, frames and sign conventions are copied from the interface document, as
an outside flight-software team would do.  The controller is its own simple
design (not the paper's law):

* navigation: a position/velocity filter driven by the IMU specific force,
  rotated to the local frame with the measured attitude, plus gravity, and
  corrected by the measured position (second-order complementary filter);
* guidance: vertical mission of the scenario (ascent to ``altitude_m`` at
  ``speed_mps``, descent at ``speed_mps``, braking to ~1 m/s for the last
  ~15 m, touchdown), as a smooth, acceleration-limited vertical velocity
  reference;
* control: throttle = hover estimate (own mass model) + vertical velocity
  feedback (PI); lateral position hold x = z = 0 by a small tilt of the
  desired thrust direction; attitude PD on the thrust-axis error with the two
  gimbal commands; roll PD through the RCS roll signal.

Usage: started by the orchestrator, ``ltv run scenarios/case1.yaml --gnc-cmd
"exec python examples/external_gnc/simple_gnc.py"`` (see README.md); or by hand in the run's
ROS_DOMAIN_ID with ``ltv run ... --gnc external``.
"""
from __future__ import annotations

import math
import os
import sys
import time

import rclpy
from rclpy.executors import ExternalShutdownException
from rclpy.node import Node
from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy

from geometry_msgs.msg import PoseStamped
from sensor_msgs.msg import Imu
from std_msgs.msg import Float64MultiArray, MultiArrayDimension, String

# --------------------------------------------------------------------------
# Contract, copied from docs/interface.md
# --------------------------------------------------------------------------
TOPIC_IMU = "/ltv/sensors/imu"
TOPIC_POSE = "/ltv/sensors/pose"
TOPIC_COMMAND = "/ltv/gnc/command"
TOPIC_STATUS = "/ltv/gnc/status"
TOPIC_READY = "/ltv/sync/ready"
TOPIC_END = "/ltv/sync/end"
READY_ROLE = "gnc"
COMMAND_LABEL = "ltv_gnc_command:stamp_s|throttle_cmd|gimbal_n_cmd|gimbal_m_cmd|roll_cmd"
STATUS_LABEL = ("ltv_gnc_status:stamp_s|phase|vx_ref|vy_ref|pitch_ref|throttle_trim|"
                "gimbal_n_trim|est_x|est_y|est_z|est_vx|est_vy|est_vz")
COMMAND_SUBSCRIBERS = 3          # plant, RCS driver, recorder
READY_SUBSCRIBERS = 2            # plant, recorder
READY_PERIOD_S = 0.2
THROTTLE_RANGE = (0.0, 1.0)
GIMBAL_RANGE = 0.5               # rad, contract range of both gimbal commands
ROLL_RANGE = 10.0
DEFAULT_GNC_HZ = 50.0
DEFAULT_GIMBAL_MAX_DEG = 10.0

QOS = QoSProfile(reliability=ReliabilityPolicy.RELIABLE,
                 durability=DurabilityPolicy.VOLATILE,
                 history=HistoryPolicy.KEEP_ALL)
READY_QOS = QoSProfile(reliability=ReliabilityPolicy.RELIABLE, durability=DurabilityPolicy.VOLATILE,
                       history=HistoryPolicy.KEEP_LAST, depth=10)
END_QOS = QoSProfile(reliability=ReliabilityPolicy.RELIABLE, durability=DurabilityPolicy.TRANSIENT_LOCAL,
                     history=HistoryPolicy.KEEP_LAST, depth=1)

# --------------------------------------------------------------------------
# Our own vehicle model (numbers of the LTV, hard-coded: this GNC's model,
# not read from the simulator)
# --------------------------------------------------------------------------
MASS0_KG = 100.0                 # initial mass
PROPELLANT_KG = 70.0             # propellant mass -> dry mass 30 kg
T0_N = 1200.0                    # maximum thrust (throttle 1)
ISP_S = 230.0
G0 = 9.80665                     # standard gravity, also used as local g
GROUND_Y = 0.0                   # pad height in ltv_local (origin at the pad)

# Mission defaults (case 1); the scenario's `mission` section overrides them.
MISSION = {"altitude_m": 400.0, "speed_mps": 10.0}
LANDING_SPEED = 1.0              # m/s, final descent speed
LANDING_GATE_M = 15.0            # height above the pad where LANDING_SPEED is reached
ACCEL_REF = 1.2                  # m/s^2, shaping of the velocity reference
ACCEL_LIM = 1.5                  # m/s^2, rate limit of the velocity reference (T/W max ~1.2)

# Gains
K_POS_FILTER = 0.10              # position correction per tick (navigation)
K_VEL_FILTER = 0.004             # velocity correction per tick per metre / dt
KV_VERT, KI_VERT = 1.2, 0.25     # vertical velocity PI [1/s], [1/s^2]
KP_LAT, KD_LAT = 0.25, 0.9       # lateral position hold [1/s^2], [1/s]
KI_LAT, I_LAT_MAX = 0.02, 0.3    # lateral integral (steady wind drag) [1/s^3], [m/s^2]
A_LAT_MAX = 1.0                  # m/s^2, lateral acceleration command limit
TILT_MAX = math.radians(5.0)
KP_ATT, KD_ATT = 0.35, 0.18      # gimbal per rad of error, per rad/s of rate (at hover thrust)
KP_ROLL, KD_ROLL = 1.0, 3.0      # roll signal per rad, per rad/s

PH_ASCENT, PH_DESCENT, PH_BRAKING, PH_TOUCHDOWN = 0.0, 2.0, 3.0, 4.0


def clamp(v, lo, hi):
    return lo if v < lo else hi if v > hi else v


def quat_to_matrix(x, y, z, w):
    """Rotation body -> local of the unit quaternion (x, y, z, w)."""
    n = math.sqrt(x * x + y * y + z * z + w * w) or 1.0
    x, y, z, w = x / n, y / n, z / n, w / n
    return ((1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)),
            (2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)),
            (2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)))


def mat_vec(m, v):
    return tuple(m[i][0] * v[0] + m[i][1] * v[1] + m[i][2] * v[2] for i in range(3))


def mat_t_vec(m, v):
    return tuple(m[0][i] * v[0] + m[1][i] * v[1] + m[2][i] * v[2] for i in range(3))


def cross(a, b):
    return (a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0])


def stamp_of(header):
    return header.stamp.sec + header.stamp.nanosec * 1e-9


def load_scenario():
    """The resolved scenario (LTV_SCENARIO), or {} when absent/unreadable."""
    path = os.environ.get("LTV_SCENARIO")
    if not path:
        return {}
    try:
        import yaml
        with open(path, encoding="utf-8") as f:
            return yaml.safe_load(f) or {}
    except Exception as exc:  # noqa: BLE001 - keep flying with the defaults
        print(f"simple_gnc: cannot read {path}: {exc}; using defaults", file=sys.stderr)
        return {}


class SimpleGnc(Node):
    def __init__(self):
        super().__init__("simple_external_gnc")
        scen = load_scenario()
        rates = scen.get("rates") or {}
        act = scen.get("actuators") or {}
        mission = dict(MISSION)
        mission.update({k: v for k, v in (scen.get("mission") or {}).items()
                        if k in MISSION and v is not None})
        self.gnc_hz = float(rates.get("gnc_hz", DEFAULT_GNC_HZ))
        self.dt = 1.0 / self.gnc_hz
        self.gimbal_lim = min(GIMBAL_RANGE, math.radians(
            float(act.get("gimbal_max_deg", DEFAULT_GIMBAL_MAX_DEG)))) * 0.999
        self.h_target = float(mission["altitude_m"])
        self.v_cruise = float(mission["speed_mps"])

        # the ready writer before the command writer (docs/interface.md): the plant then knows, when it
        # sees the command writer, that this GNC will announce itself
        self.pub_ready = self.create_publisher(String, TOPIC_READY, READY_QOS)
        self.pub_cmd = self.create_publisher(Float64MultiArray, TOPIC_COMMAND, QOS)
        self.pub_status = self.create_publisher(Float64MultiArray, TOPIC_STATUS, QOS)
        self.sub_end = self.create_subscription(String, TOPIC_END, self.on_end, END_QOS)
        self.ended = None            # the end-of-run reason, once received
        self.sub_imu = self.create_subscription(Imu, TOPIC_IMU, self.on_imu, QOS)
        self.sub_pose = self.create_subscription(PoseStamped, TOPIC_POSE, self.on_pose, QOS)
        self.ready_timer = self.create_timer(READY_PERIOD_S, self.on_ready_timer)

        self.pending = {}            # stamp_ns -> {"imu": msg, "pose": msg}
        self.flight_started = False
        self.last_tick_wall = None
        self.init_state()
        kind = (scen.get("mission") or {}).get("kind", "vertical")
        if kind != "vertical":
            self.get_logger().warning(
                f"mission kind {kind!r}: this GNC flies only the vertical mission (hold x = z = 0)")
        self.get_logger().info(
            f"simple external GNC: gnc_hz={self.gnc_hz:g}, gimbal limit "
            f"{math.degrees(self.gimbal_lim):.2f} deg, target {self.h_target:g} m at "
            f"{self.v_cruise:g} m/s")

    # ---------------------------------------------------------------- state
    def init_state(self):
        self.t_prev = None
        self.pos = None              # navigation estimate, local frame
        self.vel = [0.0, 0.0, 0.0]
        # The document puts the origin of ltv_local at the pad, and the position is the
        # centre of mass: touchdown is taken at y = 0 (the vehicle starts at y ~ 0.1 m).
        self.ground_y = GROUND_Y
        self.mass = MASS0_KG
        self.throttle_prev = 0.0
        self.phase = PH_ASCENT
        self.vy_ref = 0.0
        self.int_vy = 0.0
        self.int_x = self.int_z = 0.0
        self.ticks = 0

    # ------------------------------------------------------------ handshake
    def matched(self):
        return (self.pub_cmd.get_subscription_count() >= COMMAND_SUBSCRIBERS
                and self.pub_ready.get_subscription_count() >= READY_SUBSCRIBERS
                and self.sub_imu.get_publisher_count() >= 1
                and self.sub_pose.get_publisher_count() >= 1)

    def on_ready_timer(self):
        if self.flight_started:
            self.ready_timer.cancel()
            return
        if self.matched():
            self.pub_ready.publish(String(data=READY_ROLE))

    def on_end(self, msg):
        self.ended = msg.data

    # -------------------------------------------------------------- sensors
    def on_imu(self, msg):
        self.store("imu", msg)

    def on_pose(self, msg):
        self.store("pose", msg)

    def store(self, kind, msg):
        st = msg.header.stamp
        key = st.sec * 1_000_000_000 + st.nanosec
        entry = self.pending.setdefault(key, {})
        entry[kind] = msg
        self.flight_started = True
        self.last_tick_wall = time.monotonic()
        self.process_pending()

    def process_pending(self):
        # Never answer before the command publisher is matched (first command lost otherwise).
        if self.pub_cmd.get_subscription_count() < COMMAND_SUBSCRIBERS:
            return
        complete = [k for k, e in self.pending.items() if "imu" in e and "pose" in e]
        if not complete:
            return
        newest = max(complete)
        for key in sorted(self.pending):
            if key > newest:
                break                # wait for the other half of the newer ticks
            entry = self.pending.pop(key)
            if "imu" not in entry or "pose" not in entry:
                # a newer tick is complete: this half tick will never be completed
                self.get_logger().warning(f"tick {key * 1e-9:.3f} s: only {list(entry)} received, skipped")
                continue
            stamp = key * 1e-9
            if self.is_gnc_tick(stamp):
                self.step(stamp, entry["imu"], entry["pose"])

    def is_gnc_tick(self, stamp):
        n = stamp * self.gnc_hz
        return abs(n - round(n)) < 1e-6 * max(1.0, abs(n))

    # ------------------------------------------------------------- the law
    def step(self, stamp, imu, pose):
        o = imu.orientation
        R = quat_to_matrix(o.x, o.y, o.z, o.w)
        f_b = (imu.linear_acceleration.x, imu.linear_acceleration.y, imu.linear_acceleration.z)
        w_b = (imu.angular_velocity.x, imu.angular_velocity.y, imu.angular_velocity.z)
        p_meas = (pose.pose.position.x, pose.pose.position.y, pose.pose.position.z)

        # ---- navigation
        dt = self.dt if self.t_prev is None else clamp(stamp - self.t_prev, 1e-4, 1.0)
        self.t_prev = stamp
        f_l = mat_vec(R, f_b)
        acc = (f_l[0], f_l[1] - G0, f_l[2])
        if self.pos is None:
            self.pos = list(p_meas)
        else:
            for i in range(3):
                self.pos[i] += self.vel[i] * dt + 0.5 * acc[i] * dt * dt
                self.vel[i] += acc[i] * dt
                r = p_meas[i] - self.pos[i]
                self.pos[i] += K_POS_FILTER * r
                self.vel[i] += K_VEL_FILTER * r / dt
        x, y, z = self.pos
        vx, vy, vz = self.vel
        h = y - self.ground_y

        # own mass model: mass flow of the previously commanded thrust
        self.mass = max(MASS0_KG - PROPELLANT_KG,
                        self.mass - self.throttle_prev * T0_N / (ISP_S * G0) * dt)

        # ---- guidance: vertical velocity reference
        if self.phase == PH_ASCENT:
            v_des = min(self.v_cruise, math.sqrt(2.0 * ACCEL_REF * max(0.0, self.h_target - h)))
            if self.h_target - h < 0.5:
                self.phase = PH_DESCENT
        if self.phase in (PH_DESCENT, PH_BRAKING):
            above_gate = max(0.0, h - LANDING_GATE_M)
            v_down = min(self.v_cruise,
                         math.sqrt(LANDING_SPEED ** 2 + 2.0 * ACCEL_REF * above_gate))
            v_des = -v_down
            if self.phase == PH_DESCENT and v_down < self.v_cruise - 1e-6 and h < 0.5 * self.h_target:
                self.phase = PH_BRAKING
        if self.phase == PH_TOUCHDOWN:
            v_des = -LANDING_SPEED
        # touchdown: the plant ends the run; should it keep ticking, we are standing on
        # the pad, then the engine is cut
        if self.phase == PH_BRAKING and h < 0.02 and abs(vy) < 0.2:
            self.phase = PH_TOUCHDOWN
        prev_ref = self.vy_ref
        self.vy_ref = clamp(v_des, prev_ref - ACCEL_LIM * dt, prev_ref + ACCEL_LIM * dt)
        ff = (self.vy_ref - prev_ref) / dt

        # ---- vertical channel: desired vertical acceleration (PI + feedforward)
        e_vy = self.vy_ref - vy
        ay_cmd = ff + KV_VERT * e_vy + self.int_vy

        # ---- lateral channel: position hold at x = z = 0
        if h > 1.0 and self.phase != PH_TOUCHDOWN:   # no integration on the pad
            self.int_x = clamp(self.int_x - KI_LAT * x * dt, -I_LAT_MAX, I_LAT_MAX)
            self.int_z = clamp(self.int_z - KI_LAT * z * dt, -I_LAT_MAX, I_LAT_MAX)
        ax_cmd = clamp(-KP_LAT * x - KD_LAT * vx + self.int_x, -A_LAT_MAX, A_LAT_MAX)
        az_cmd = clamp(-KP_LAT * z - KD_LAT * vz + self.int_z, -A_LAT_MAX, A_LAT_MAX)

        # desired thrust direction (local), tilt limited
        gy = max(1.0, G0 + ay_cmd)
        hx, hz = ax_cmd / gy, az_cmd / gy
        hn = math.hypot(hx, hz)
        if hn > math.tan(TILT_MAX):
            hx, hz = hx * math.tan(TILT_MAX) / hn, hz * math.tan(TILT_MAX) / hn
        n = math.sqrt(hx * hx + 1.0 + hz * hz)
        d_l = (hx / n, 1.0 / n, hz / n)

        # throttle: thrust along the body axis to produce the vertical acceleration
        nose_l = (R[0][0], R[1][0], R[2][0])       # body x in the local frame
        cos_tilt = max(0.7, nose_l[1])
        thrust = self.mass * (G0 + ay_cmd) / cos_tilt
        throttle = thrust / T0_N
        throttle_sat = clamp(throttle, *THROTTLE_RANGE)
        if self.phase == PH_TOUCHDOWN:
            throttle_sat = 0.0
        # anti-windup: integrate only when not saturated (or when it unwinds)
        if throttle == throttle_sat or (throttle > 1.0) == (e_vy < 0.0):
            if h > 0.2 or self.phase != PH_ASCENT or throttle_sat > 0.5:
                self.int_vy = clamp(self.int_vy + KI_VERT * e_vy * dt, -3.0, 3.0)

        # ---- attitude: PD on the thrust-axis error, with the gimbals
        d_b = mat_t_vec(R, d_l)                    # desired axis in body axes
        # rotation from body x to d: axis e_x x d_b = (0, -d_bz, d_by)
        err_y = -d_b[2]
        err_z = d_b[1]
        hover_throttle = self.mass * G0 / T0_N
        scale = clamp(hover_throttle / max(throttle_sat, 0.05), 0.5, 2.0)
        gimbal_m = scale * (KP_ATT * err_y - KD_ATT * w_b[1])
        gimbal_n = scale * (KP_ATT * err_z - KD_ATT * w_b[2])
        gimbal_m = clamp(gimbal_m, -self.gimbal_lim, self.gimbal_lim)
        gimbal_n = clamp(gimbal_n, -self.gimbal_lim, self.gimbal_lim)

        # ---- roll: keep body z along local Z (the nose-up reference attitude)
        z_b = (R[0][2], R[1][2], R[2][2])
        roll_err = sum(a * b for a, b in zip(nose_l, cross(z_b, (0.0, 0.0, 1.0))))
        roll_cmd = KP_ROLL * roll_err - KD_ROLL * w_b[0]
        if abs(roll_cmd) < 0.02:
            roll_cmd = 0.0
        roll_cmd = clamp(roll_cmd, -1.0, 1.0)

        if self.phase == PH_TOUCHDOWN:
            gimbal_m = gimbal_n = roll_cmd = 0.0
        self.throttle_prev = throttle_sat
        self.ticks += 1

        cmd = (stamp, throttle_sat, gimbal_n, gimbal_m, roll_cmd)
        if not all(math.isfinite(v) for v in cmd):  # never send NaN: hold a safe command
            cmd = (stamp, clamp(hover_throttle, 0.0, 1.0), 0.0, 0.0, 0.0)
        self.pub_cmd.publish(make_array(COMMAND_LABEL, cmd))
        pitch_ref = math.asin(clamp(d_l[1], -1.0, 1.0))
        self.pub_status.publish(make_array(STATUS_LABEL, (
            stamp, self.phase, 0.0, self.vy_ref, pitch_ref, hover_throttle, 0.0,
            x, y, z, vx, vy, vz)))


def make_array(label, values):
    msg = Float64MultiArray()
    n = len(values)
    msg.layout.dim = [MultiArrayDimension(label=label, size=n, stride=n)]
    msg.layout.data_offset = 0
    msg.data = [float(v) for v in values]
    return msg


def main(args=None):
    rclpy.init(args=args)
    node = SimpleGnc()
    idle_exit_s = float(os.environ.get("SIMPLE_GNC_IDLE_EXIT_S", "30"))
    try:
        while rclpy.ok():
            rclpy.spin_once(node, timeout_sec=0.1)
            if node.ended is not None:   # the end-of-run message: leave at once (within 2 s)
                node.get_logger().info(f"end of run ({node.ended}): exiting")
                break
            # leave once the flight has stopped ticking for a while (orchestrator gone)
            if (node.last_tick_wall is not None
                    and time.monotonic() - node.last_tick_wall > idle_exit_s):
                node.get_logger().info("no sensor tick for %.0f s: exiting" % idle_exit_s)
                break
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    finally:
        node.destroy_node()
        if rclpy.ok():
            rclpy.try_shutdown()


if __name__ == "__main__":
    main()
