"""Rerun visualisation of LTV runs: contract messages -> Rerun entities, one mapping for live and replay.

:class:`Converter` turns the messages of the contract topics (the serialized
CDR bytes of a raw subscription or of an MCAP recording, or decoded message
objects) into rows of Rerun entities on the ``sim_time`` timeline (the
simulated time of each message's own stamp).  Rows are buffered per entity
and sent with ``send_columns`` by :meth:`Converter.flush`.  The live bridge
(:mod:`ltv_tools.rerun_bridge`) flushes a few times a second, ``ltv replay
--rerun`` once at the end; either way the recording holds the same entities
with the same rows and values (only the chunking differs).

Entities (``/world`` is the local frame ``ltv_local``: X along the launch
direction, Y up, Z to the right -- right-handed, logged as
``ViewCoordinates.RIGHT_HAND_Y_UP`` so the viewer puts Y up; the data are not
re-ordered):

* ``/world/target`` (static): the landing target (x_d, 0, z_d), a point and a
  2 m ring on the ground; ``/world/pad`` (static): the launch pad at the origin.
* ``/world/trajectory/truth`` and ``/world/trajectory/estimate``: one line
  segment per tick (truth from ``/ltv/truth/state``, the navigation estimate
  from ``/ltv/gnc/status``); the default blueprint shows them with a visible
  time range "everything up to the cursor", so they draw the path flown so far.
* ``/world/sensors/position``: the measured position (``/ltv/sensors/pose``).
* ``/world/vehicle``: Transform3D, translation = the true centre of mass
  (``/ltv/truth/pose``); a screen-size marker point so the vehicle can be
  found at any zoom.  ``/world/vehicle/wind``: the wind velocity vector
  (``/ltv/environment/wind``), in local axes, drawn from the centre of mass,
  1 m per m/s (purple).
* ``/world/vehicle/body``: Transform3D, rotation = the true attitude (the
  contract quaternion (x, y, z, w) = (q1, q2, q3, q4), orientation of
  ``ltv_body`` in ``ltv_local``, is exactly Rerun's xyzw quaternion) and the
  body axes (TransformAxes3D; red x = nose, green y, blue z).
  ``/world/vehicle/body/hull`` (static): a cylinder of the vehicle's diameter d
  and length l, nozzle exit at x_T = x_cm - l (full-tank centre of mass).
  ``/world/vehicle/body/thrust``: the engine thrust force (eqs. (26)-(28) with
  the true throttle and gimbal states, from ``/ltv/truth/state``) drawn as a
  push on the nozzle exit: the arrow's tip is at the nozzle, its length is
  ``THRUST_ARROW_M`` at the maximum thrust T0 (orange).
  ``/world/vehicle/body/rcs``: one arrow per RCS thruster that is on
  (``/ltv/rcs/thrusters``), also drawn as a push with the tip at the
  thruster; ``/world/vehicle/body/rcs_nozzles`` (static) labels them.  The
  paper's Figure 3 is not in the text: the blocks are placed in the body y-z
  plane at y = +-d/2, thrusters 2 and 4 pushing +z at +y and -z at -y (positive
  roll moment), 1 and 3 the opposite, so that eq. (32)-(35) hold: y = +1 fires
  2 and 4, L = R d delta_l.
* ``/plots/...``: a Scalars series for every state, command, phase, reference
  and the navigation estimate against truth, grouped as the paper's figures
  (see :data:`SERIES` and :func:`blueprint`); angles in degrees where the
  paper plots degrees.
* ``/events``: a TextLog line at every GNC phase change and at touchdown.

The default blueprint (:func:`blueprint`) shows, left, the whole flight and a
close-up whose origin is ``/world/vehicle`` (a camera that follows the centre
of mass with the local axes), both drawing the trajectories up to the time
cursor; right, three tabs of time series: "Flight" (Figures 13/14, 19-22 and
the phase), "Commands" (Figure 23: throttle, gimbals, roll, RCS, thrust) and
"Navigation, vehicle, wind" (estimate - truth, lateral motion, quaternion,
rates, forces, mass, wind, events).
"""
from __future__ import annotations

import math
import struct
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Iterable

import numpy as np

from ltv_msgs_py import contract
from ltv_msgs_py.cdr import array_data
from ltv_msgs_py.contract import COMMAND, STATUS, THRUSTERS, TRUTH, WIND

TIMELINE = "sim_time"
APPLICATION_ID = "ltv_sil"
THRUST_ARROW_M = 2.0  # arrow length at the maximum thrust T0
RCS_ARROW_M = 0.8
WIND_ARROW_M_PER_MPS = 1.0
TARGET_RING_M = 2.0

TOPIC_KEY = {t.name: t.key for t in contract.TOPICS}

# colours (RGB): truth, estimate, measurement, reference, command, trim
C_TRUTH = (31, 119, 180)
C_EST = (255, 127, 14)
C_MEAS = (150, 150, 150)
C_REF = (44, 160, 44)
C_CMD = (214, 39, 40)
C_TRIM = (148, 103, 189)
C_AXES = ((230, 60, 60), (60, 190, 60), (70, 110, 240))
C_THRUSTERS = ((255, 170, 0), (0, 200, 255), (255, 90, 200), (120, 220, 90))


# ---------------------------------------------------------------------------
# Decoding: CDR bytes (little endian, as rmw_fastrtps writes them) or decoded messages


_U32 = struct.Struct("<I")
_TIME = struct.Struct("<iI")


def _header_doubles(raw, count: int) -> tuple[float, tuple]:
    """(stamp [s], the first ``count`` float64 after the std_msgs/Header) of a serialized message."""
    if raw[1] != 1:
        raise ValueError("not little-endian CDR")
    b = memoryview(raw)[4:]
    sec, nsec = _TIME.unpack_from(b, 0)
    (n,) = _U32.unpack_from(b, 8)
    off = (12 + n + 7) & ~7
    return sec + nsec * 1e-9, struct.unpack_from(f"<{count}d", b, off)


def decode(topic: str, payload) -> tuple:
    """The values of one message of a contract topic, as a flat tuple whose element 0 is the stamp [s].

    Float64MultiArray topics: their ``data``.  ``/ltv/sensors/imu``: (t, qx, qy,
    qz, qw, p, q, r, fx, fy, fz).  PoseStamped topics: (t, x, y, z, qx, qy, qz,
    qw).  ``/clock``: (t,).  ``payload`` is the serialized CDR (bytes) or a
    decoded message (rclpy or mcap_ros2 object).
    """
    key = TOPIC_KEY.get(topic, topic)
    t = contract.TOPIC[key]
    if isinstance(payload, (bytes, bytearray, memoryview)):
        if t.type == contract.MSG_ARRAY:
            return array_data(payload)
        if t.type == contract.MSG_IMU:
            stamp, d = _header_doubles(payload, 37)  # orientation(4) cov(9) angular(3) cov(9) linear(3)
            return (stamp, *d[0:4], *d[13:16], *d[25:28])
        if t.type == contract.MSG_POSE:
            stamp, d = _header_doubles(payload, 7)
            return (stamp, *d)
        if t.type == contract.MSG_CLOCK:
            if payload[1] != 1:
                raise ValueError("not little-endian CDR")
            sec, nsec = _TIME.unpack_from(payload, 4)
            return (sec + nsec * 1e-9,)
        raise ValueError(f"{topic}: no decoder for {t.type}")
    m = payload
    if t.type == contract.MSG_ARRAY:
        return tuple(float(v) for v in m.data)
    if t.type == contract.MSG_IMU:
        o, w, a = m.orientation, m.angular_velocity, m.linear_acceleration
        return (_stamp(m.header.stamp), o.x, o.y, o.z, o.w, w.x, w.y, w.z, a.x, a.y, a.z)
    if t.type == contract.MSG_POSE:
        p, o = m.pose.position, m.pose.orientation
        return (_stamp(m.header.stamp), p.x, p.y, p.z, o.x, o.y, o.z, o.w)
    if t.type == contract.MSG_CLOCK:
        return (_stamp(m.clock),)
    raise ValueError(f"{topic}: no decoder for {t.type}")


def _stamp(s) -> float:
    nsec = getattr(s, "nanosec", None)
    if nsec is None:
        nsec = s.nsec
    return s.sec + nsec * 1e-9


def stamp_ns(t: float) -> int:
    return int(round(t * 1e9))


def pitch_deg(q1, q2, q3, q4) -> float:
    """Pitch of the 3-2-1 sequence local -> body [deg] (ltv_tools.figures.pitch_rad, scalar form)."""
    a00 = q4 * q4 + q1 * q1 - q2 * q2 - q3 * q3
    a01 = 2.0 * (q1 * q2 + q3 * q4)
    return math.degrees(math.atan2(a01, a00))


def thrust_body(thrust_n: float, gimbal_n: float, gimbal_m: float) -> tuple[float, float, float]:
    """The thrust force in body axes: eqs. (26)-(28) as in ltv_plant/dynamics.py."""
    cm, sm, cn, sn = math.cos(gimbal_m), math.sin(gimbal_m), math.cos(gimbal_n), math.sin(gimbal_n)
    return thrust_n * cm * cn, -thrust_n * cm * sn, thrust_n * sm


# ---------------------------------------------------------------------------
# Geometry of the scene


@dataclass(frozen=True)
class Geometry:
    """What the 3D scene needs from the scenario (defaults: the paper's vehicle, target at the pad)."""

    diameter_m: float = 0.6
    length_m: float = 1.0
    x_cm_m: float = 0.666  # centre of mass from the top (full tanks)
    thrust_max_n: float = 1200.0
    target_x_m: float = 0.0
    target_z_m: float = 0.0
    scenario: str = ""

    @classmethod
    def from_scenario(cls, cfg: dict) -> "Geometry":
        from ltv_assembly.build import mission, vehicle_params

        v = vehicle_params(cfg)
        tx, tz = mission(cfg).target
        return cls(v.diameter_m, v.reference_length_m, v.x_cm_initial_m, v.thrust_max_n, tx, tz, cfg.get("name", ""))

    @classmethod
    def from_run_dir(cls, run_dir: str | Path | None) -> "Geometry":
        """From ``RUN_DIR/scenario.yaml`` (as the nodes flew it), else summary.json's target, else defaults."""
        if run_dir is None:
            return cls()
        run_dir = Path(run_dir)
        scen = run_dir / "scenario.yaml"
        if scen.is_file():
            try:
                from ltv_assembly.scenario import load

                return cls.from_scenario(load(scen))
            except Exception:  # noqa: BLE001 - an unreadable scenario: fall back to the summary
                pass
        summ = run_dir / "summary.json"
        if summ.is_file():
            try:
                import json

                s = json.loads(summ.read_text())
                tg = s.get("target") or {}
                return cls(target_x_m=float(tg.get("x_m", 0.0)), target_z_m=float(tg.get("z_m", 0.0)),
                           scenario=str(s.get("scenario", "")))
            except Exception:  # noqa: BLE001
                pass
        return cls()

    @property
    def nozzle_x_m(self) -> float:
        """x_T = x_cm - l: the nozzle exit in body x (negative, behind the centre of mass)."""
        return self.x_cm_m - self.length_m

    def rcs_positions(self) -> np.ndarray:
        r = self.diameter_m / 2.0
        return np.array([(0.0, r, 0.0), (0.0, r, 0.0), (0.0, -r, 0.0), (0.0, -r, 0.0)])

    @staticmethod
    def rcs_directions() -> np.ndarray:
        """Force direction of thrusters 1..4 in body axes (see the module docstring)."""
        return np.array([(0.0, 0.0, -1.0), (0.0, 0.0, 1.0), (0.0, 0.0, 1.0), (0.0, 0.0, -1.0)])


# ---------------------------------------------------------------------------
# Time series

@dataclass(frozen=True)
class Series:
    path: str
    name: str
    color: tuple
    width: float = 1.5


def _s(path, name, color, width=1.5):
    return Series("plots/" + path, name, color, width)


SERIES: tuple[Series, ...] = (
    _s("velocity/vx/truth", "Vx", C_TRUTH), _s("velocity/vx/reference", "Vxd", C_REF),
    _s("velocity/vx/estimate", "Vx est", C_EST, 1.0),
    _s("velocity/vy/truth", "Vy", C_TRUTH), _s("velocity/vy/reference", "Vyd", C_REF),
    _s("velocity/vy/estimate", "Vy est", C_EST, 1.0),
    _s("velocity/vz/truth", "Vz", C_TRUTH), _s("velocity/vz/estimate", "Vz est", C_EST, 1.0),
    _s("position/x/truth", "x", C_TRUTH), _s("position/x/estimate", "x est", C_EST, 1.0),
    _s("position/x/measured", "x meas", C_MEAS, 1.0),
    _s("position/y/truth", "y", C_TRUTH), _s("position/y/estimate", "y est", C_EST, 1.0),
    _s("position/y/measured", "y meas", C_MEAS, 1.0),
    _s("position/z/truth", "z", C_TRUTH), _s("position/z/estimate", "z est", C_EST, 1.0),
    _s("position/z/measured", "z meas", C_MEAS, 1.0),
    _s("navigation/error/x", "x est - x", C_AXES[0]), _s("navigation/error/y", "y est - y", C_AXES[1]),
    _s("navigation/error/z", "z est - z", C_AXES[2]),
    _s("navigation/error/vx", "Vx est - Vx", (255, 150, 150)),
    _s("navigation/error/vy", "Vy est - Vy", (150, 230, 150)),
    _s("navigation/error/vz", "Vz est - Vz", (150, 170, 255)),
    _s("attitude/pitch/truth", "te [deg]", C_TRUTH), _s("attitude/pitch/reference", "ted [deg]", C_REF),
    _s("attitude/pitch/measured", "te meas [deg]", C_MEAS, 1.0),
    _s("attitude/quaternion/q1", "q1", C_AXES[0]), _s("attitude/quaternion/q2", "q2", C_AXES[1]),
    _s("attitude/quaternion/q3", "q3", C_AXES[2]), _s("attitude/quaternion/q4", "q4", (200, 200, 200)),
    _s("attitude/rates/p", "p", C_AXES[0]), _s("attitude/rates/q", "q", C_AXES[1]),
    _s("attitude/rates/r", "r", C_AXES[2]),
    _s("attitude/rates/p_imu", "p IMU", (255, 150, 150), 1.0),
    _s("attitude/rates/q_imu", "q IMU", (150, 230, 150), 1.0),
    _s("attitude/rates/r_imu", "r IMU", (150, 170, 255), 1.0),
    _s("commands/throttle/command", "dT cmd", C_CMD), _s("commands/throttle/state", "dT", C_TRUTH),
    _s("commands/throttle/trim", "dT trim", C_TRIM, 1.0),
    _s("commands/gimbal_n/command", "dn cmd [deg]", C_CMD), _s("commands/gimbal_n/state", "dn [deg]", C_TRUTH),
    _s("commands/gimbal_n/trim", "dn trim [deg]", C_TRIM, 1.0),
    _s("commands/gimbal_m/command", "dm cmd [deg]", C_CMD), _s("commands/gimbal_m/state", "dm [deg]", C_TRUTH),
    _s("commands/roll/command", "roll cmd u_l", C_CMD), _s("commands/roll/deflection", "delta_l", C_TRUTH),
    *(_s(f"commands/rcs/thruster_{i + 1}", f"thruster {i + 1}", C_THRUSTERS[i], 1.0) for i in range(4)),
    _s("phase/phase", "phase (0 ascent, 1 horizontal, 2 descent, 3 braking, 4 touchdown)", (240, 200, 60)),
    _s("vehicle/mass", "mass [kg]", C_TRUTH), _s("engine/thrust", "thrust [N]", C_CMD),
    _s("acceleration/x", "dVx/dt", C_AXES[0]), _s("acceleration/y", "dVy/dt", C_AXES[1]),
    _s("acceleration/z", "dVz/dt", C_AXES[2]),
    _s("specific_force/x", "fx", C_AXES[0]), _s("specific_force/y", "fy", C_AXES[1]),
    _s("specific_force/z", "fz", C_AXES[2]),
    _s("specific_force/x_imu", "fx IMU", (255, 150, 150), 1.0),
    _s("specific_force/y_imu", "fy IMU", (150, 230, 150), 1.0),
    _s("specific_force/z_imu", "fz IMU", (150, 170, 255), 1.0),
    _s("wind/x", "Wx", C_AXES[0]), _s("wind/y", "Wy", C_AXES[1]), _s("wind/z", "Wz", C_AXES[2]),
    _s("wind/turbulence_active", "in turbulence layer", (200, 200, 200), 1.0),
)
SERIES_PATHS = frozenset(s.path for s in SERIES)

_TI = {n: TRUTH.index(n) for n in TRUTH.names()}
_SI = {n: STATUS.index(n) for n in STATUS.names()}
_CI = {n: COMMAND.index(n) for n in COMMAND.names()}
_RI = {n: THRUSTERS.index(n) for n in THRUSTERS.names()}
_WI = {n: WIND.index(n) for n in WIND.names()}
_DEG = 180.0 / math.pi

# topic key -> ((series path, element index, scale), ...): plain element copies
_COPY = {
    "truth": (
        ("velocity/vx/truth", _TI["vx"], 1.0), ("velocity/vy/truth", _TI["vy"], 1.0),
        ("velocity/vz/truth", _TI["vz"], 1.0),
        ("position/x/truth", _TI["x"], 1.0), ("position/y/truth", _TI["y"], 1.0), ("position/z/truth", _TI["z"], 1.0),
        ("attitude/quaternion/q1", _TI["q1"], 1.0), ("attitude/quaternion/q2", _TI["q2"], 1.0),
        ("attitude/quaternion/q3", _TI["q3"], 1.0), ("attitude/quaternion/q4", _TI["q4"], 1.0),
        ("attitude/rates/p", _TI["p"], 1.0), ("attitude/rates/q", _TI["q"], 1.0), ("attitude/rates/r", _TI["r"], 1.0),
        ("commands/throttle/state", _TI["throttle"], 1.0),
        ("commands/gimbal_n/state", _TI["gimbal_n"], _DEG), ("commands/gimbal_m/state", _TI["gimbal_m"], _DEG),
        ("vehicle/mass", _TI["mass"], 1.0), ("engine/thrust", _TI["thrust"], 1.0),
        ("acceleration/x", _TI["accel_x"], 1.0), ("acceleration/y", _TI["accel_y"], 1.0),
        ("acceleration/z", _TI["accel_z"], 1.0),
        ("specific_force/x", _TI["specific_force_x"], 1.0), ("specific_force/y", _TI["specific_force_y"], 1.0),
        ("specific_force/z", _TI["specific_force_z"], 1.0),
    ),
    "status": (
        ("phase/phase", _SI["phase"], 1.0),
        ("velocity/vx/reference", _SI["vx_ref"], 1.0), ("velocity/vy/reference", _SI["vy_ref"], 1.0),
        ("attitude/pitch/reference", _SI["pitch_ref"], _DEG),
        ("commands/throttle/trim", _SI["throttle_trim"], 1.0), ("commands/gimbal_n/trim", _SI["gimbal_n_trim"], _DEG),
        ("position/x/estimate", _SI["est_x"], 1.0), ("position/y/estimate", _SI["est_y"], 1.0),
        ("position/z/estimate", _SI["est_z"], 1.0),
        ("velocity/vx/estimate", _SI["est_vx"], 1.0), ("velocity/vy/estimate", _SI["est_vy"], 1.0),
        ("velocity/vz/estimate", _SI["est_vz"], 1.0),
    ),
    "command": (
        ("commands/throttle/command", _CI["throttle_cmd"], 1.0),
        ("commands/gimbal_n/command", _CI["gimbal_n_cmd"], _DEG),
        ("commands/gimbal_m/command", _CI["gimbal_m_cmd"], _DEG),
        ("commands/roll/command", _CI["roll_cmd"], 1.0),
    ),
    "thrusters": (
        *((f"commands/rcs/thruster_{i}", _RI[f"thruster_{i}"], 1.0) for i in range(1, 5)),
        ("commands/roll/deflection", _RI["roll_deflection"], 1.0),
    ),
    "wind": (
        ("wind/x", _WI["wind_x"], 1.0), ("wind/y", _WI["wind_y"], 1.0), ("wind/z", _WI["wind_z"], 1.0),
        ("wind/turbulence_active", _WI["turbulence_active"], 1.0),
    ),
    "imu": (  # (t, qx, qy, qz, qw, p, q, r, fx, fy, fz)
        ("attitude/rates/p_imu", 5, 1.0), ("attitude/rates/q_imu", 6, 1.0), ("attitude/rates/r_imu", 7, 1.0),
        ("specific_force/x_imu", 8, 1.0), ("specific_force/y_imu", 9, 1.0), ("specific_force/z_imu", 10, 1.0),
    ),
    "pose": (  # (t, x, y, z, qx, qy, qz, qw)
        ("position/x/measured", 1, 1.0), ("position/y/measured", 2, 1.0), ("position/z/measured", 3, 1.0),
    ),
}
_COPY = {k: tuple(("plots/" + p, i, s) for p, i, s in v) for k, v in _COPY.items()}

PHASE_NAMES = {0: "ascent", 1: "horizontal", 2: "descent", 3: "braking", 4: "touchdown"}

# 3D entities with rows (not static)
E_TRAJ_TRUTH = "world/trajectory/truth"
E_TRAJ_EST = "world/trajectory/estimate"
E_MEAS = "world/sensors/position"
E_VEHICLE = "world/vehicle"
E_BODY = "world/vehicle/body"
E_THRUST = "world/vehicle/body/thrust"
E_RCS = "world/vehicle/body/rcs"
E_WIND = "world/vehicle/wind"
E_EVENTS = "events"


class Converter:
    """Contract messages in, Rerun rows out (buffered per entity until :meth:`flush`).

    Feed every message with :meth:`add` (topic name, payload) in the order of
    the flight; the simulated time of a row is the message's own stamp.  The
    only state kept across messages is per topic (the previous point of a
    trajectory, the last phase, touchdown) and a join of truth and estimate by
    stamp for the navigation error, so the rows do not depend on how messages
    of *different* topics interleave.
    """

    def __init__(self, geometry: Geometry | None = None):
        self.geometry = geometry or Geometry()
        self._scalars: dict[str, tuple[list, list]] = {}
        self._rows: dict[str, tuple[list, list]] = {}  # 3D entities and events
        self.rows: dict[str, int] = {}  # rows produced per entity (flushed or not)
        self.messages: dict[str, int] = {}  # messages converted per topic
        self.errors = 0  # messages that could not be decoded
        self._prev: dict[str, tuple] = {}
        self._phase: float | None = None
        self._landed = False
        self._join: dict[int, list] = {}  # stamp_ns -> [truth pos+vel | None, estimate pos+vel | None]

    # -- rows ----------------------------------------------------------------
    def _scalar(self, path: str, t_ns: int, v: float) -> None:
        buf = self._scalars.get(path)
        if buf is None:
            buf = self._scalars[path] = ([], [])
        buf[0].append(t_ns)
        buf[1].append(v)
        self.rows[path] = self.rows.get(path, 0) + 1

    def _row(self, path: str, t_ns: int, value) -> None:
        buf = self._rows.get(path)
        if buf is None:
            buf = self._rows[path] = ([], [])
        buf[0].append(t_ns)
        buf[1].append(value)
        self.rows[path] = self.rows.get(path, 0) + 1

    def _segment(self, path: str, t_ns: int, p: tuple) -> None:
        prev = self._prev.get(path)
        self._prev[path] = p
        if prev is not None:
            self._row(path, t_ns, (prev, p))

    # -- messages ------------------------------------------------------------
    def add(self, topic: str, payload) -> bool:
        """Convert one message; False (and counted in ``errors``) when it cannot be decoded."""
        key = TOPIC_KEY.get(topic)
        if key is None or key == "ready":
            return False
        try:
            v = decode(topic, payload)
        except Exception:  # noqa: BLE001 - a damaged message is skipped, counted
            self.errors += 1
            return False
        self.messages[topic] = self.messages.get(topic, 0) + 1
        t_ns = stamp_ns(v[0])
        for path, i, scale in _COPY.get(key, ()):
            self._scalar(path, t_ns, v[i] * scale)
        handler = getattr(self, "_on_" + key, None)
        if handler is not None:
            handler(t_ns, v)
        return True

    def _on_truth(self, t_ns: int, v: tuple) -> None:
        ti = _TI
        pos = (v[ti["x"]], v[ti["y"]], v[ti["z"]])
        self._segment(E_TRAJ_TRUTH, t_ns, pos)
        self._scalar("plots/attitude/pitch/truth", t_ns,
                     pitch_deg(v[ti["q1"]], v[ti["q2"]], v[ti["q3"]], v[ti["q4"]]))
        g = self.geometry
        f = thrust_body(v[ti["thrust"]], v[ti["gimbal_n"]], v[ti["gimbal_m"]])
        vec = tuple(c / g.thrust_max_n * THRUST_ARROW_M for c in f)
        self._row(E_THRUST, t_ns, ((g.nozzle_x_m - vec[0], -vec[1], -vec[2]), vec))
        self._nav_join(t_ns, 0, (*pos, v[ti["vx"]], v[ti["vy"]], v[ti["vz"]]))
        if v[ti["landed"]] >= 0.5 and not self._landed:
            self._landed = True
            td = v[ti["touchdown_time"]]
            speed = math.sqrt(v[ti["vx"]] ** 2 + v[ti["vy"]] ** 2 + v[ti["vz"]] ** 2)
            self._row(E_EVENTS, t_ns, (f"touchdown at t = {td:.3f} s, x = {pos[0]:.3f} m, z = {pos[2]:.3f} m, "
                                       f"V = {speed:.3f} m/s", "INFO"))

    def _on_truth_pose(self, t_ns: int, v: tuple) -> None:
        self._row(E_VEHICLE, t_ns, ("translation", v[1:4]))
        self._row(E_BODY, t_ns, ("quaternion", v[4:8]))

    def _on_pose(self, t_ns: int, v: tuple) -> None:
        self._row(E_MEAS, t_ns, v[1:4])

    def _on_imu(self, t_ns: int, v: tuple) -> None:
        self._scalar("plots/attitude/pitch/measured", t_ns, pitch_deg(*v[1:5]))

    def _on_status(self, t_ns: int, v: tuple) -> None:
        si = _SI
        est = (v[si["est_x"]], v[si["est_y"]], v[si["est_z"]])
        self._segment(E_TRAJ_EST, t_ns, est)
        self._nav_join(t_ns, 1, (*est, v[si["est_vx"]], v[si["est_vy"]], v[si["est_vz"]]))
        phase = v[si["phase"]]
        if phase != self._phase:
            name = PHASE_NAMES.get(int(phase), str(phase))
            text = (f"phase {name}" if self._phase is None else
                    f"phase {PHASE_NAMES.get(int(self._phase), str(self._phase))} -> {name}")
            self._row(E_EVENTS, t_ns, (f"{text} at t = {t_ns * 1e-9:.2f} s", "INFO"))
            self._phase = phase

    def _on_wind(self, t_ns: int, v: tuple) -> None:
        w = tuple(c * WIND_ARROW_M_PER_MPS for c in v[_WI["wind_x"]:_WI["wind_z"] + 1])
        self._row(E_WIND, t_ns, w)

    def _on_thrusters(self, t_ns: int, v: tuple) -> None:
        on = tuple(i for i in range(4) if v[_RI[f"thruster_{i + 1}"]] >= 0.5)
        self._row(E_RCS, t_ns, on)

    def _nav_join(self, t_ns: int, side: int, value: tuple) -> None:
        """Estimate - truth at the same stamp, whichever of the two arrives first."""
        slot = self._join.get(t_ns)
        if slot is None:
            slot = self._join[t_ns] = [None, None]
            if len(self._join) > 512:  # a side that never comes (e.g. no status): forget the oldest
                for old in sorted(self._join)[:256]:
                    del self._join[old]
        slot[side] = value
        if slot[0] is not None and slot[1] is not None:
            del self._join[t_ns]
            truth, est = slot
            for i, axis in enumerate(("x", "y", "z", "vx", "vy", "vz")):
                self._scalar(f"plots/navigation/error/{axis}", t_ns, est[i] - truth[i])

    # -- output --------------------------------------------------------------
    def pending(self) -> int:
        return sum(len(b[0]) for b in self._scalars.values()) + sum(len(b[0]) for b in self._rows.values())

    def flush(self, rec) -> int:
        """Send the buffered rows to the recording stream ``rec`` (``send_columns``); returns the row count."""
        import rerun as rr

        n = 0
        scalars, rows = self._scalars, self._rows
        self._scalars, self._rows = {}, {}
        for path, (ts, vs) in scalars.items():
            rec.send_columns(path, indexes=[_time_column(ts)], columns=rr.Scalars.columns(scalars=np.asarray(vs)))
            n += len(ts)
        g = self.geometry
        for path, (ts, vs) in rows.items():
            idx = [_time_column(ts)]
            if path in (E_TRAJ_TRUTH, E_TRAJ_EST):
                strips = [np.asarray(seg, dtype=np.float32) for seg in vs]
                cols = rr.LineStrips3D.columns(strips=strips).partition(np.ones(len(vs), int))
            elif path == E_MEAS:
                cols = rr.Points3D.columns(positions=np.asarray(vs, dtype=np.float32))
            elif path == E_VEHICLE:
                cols = rr.Transform3D.columns(translation=np.asarray([x[1] for x in vs]))
            elif path == E_BODY:
                cols = rr.Transform3D.columns(quaternion=np.asarray([x[1] for x in vs]))
            elif path == E_THRUST:
                cols = rr.Arrows3D.columns(origins=np.asarray([x[0] for x in vs]),
                                           vectors=np.asarray([x[1] for x in vs]))
            elif path == E_WIND:
                cols = rr.Arrows3D.columns(origins=np.zeros((len(vs), 3)), vectors=np.asarray(vs))
            elif path == E_RCS:
                lengths = np.array([len(on) for on in vs], dtype=int)
                flat = [i for on in vs for i in on]
                pos, dirs = g.rcs_positions(), g.rcs_directions()
                vec = dirs[flat] * RCS_ARROW_M if flat else np.zeros((0, 3))
                org = pos[flat] - vec if flat else np.zeros((0, 3))
                colors = np.array([C_THRUSTERS[i] for i in flat], dtype=np.uint8).reshape(-1, 3)
                cols = rr.Arrows3D.columns(origins=org, vectors=vec, colors=colors).partition(lengths)
            elif path == E_EVENTS:
                cols = rr.TextLog.columns(text=[x[0] for x in vs], level=[x[1] for x in vs])
            else:  # pragma: no cover - every row kind is listed above
                raise KeyError(path)
            rec.send_columns(path, indexes=idx, columns=cols)
            n += len(ts)
        return n


def _time_column(ts_ns: list):
    import rerun as rr

    return rr.TimeColumn(TIMELINE, duration=np.asarray(ts_ns, dtype=np.int64).astype("timedelta64[ns]"))


# ---------------------------------------------------------------------------
# Static content and the default blueprint


def log_static(rec, geometry: Geometry | None = None) -> None:
    """The static part of the scene: frame convention, hull, target, pad, RCS nozzles, series styles."""
    import rerun as rr

    g = geometry or Geometry()
    rec.log("world", rr.ViewCoordinates.RIGHT_HAND_Y_UP, static=True)  # ltv_local: Y up, right-handed
    rec.log(E_VEHICLE, rr.ViewCoordinates.RIGHT_HAND_Y_UP, static=True)  # the close-up's origin: local axes too
    ring = [(g.target_x_m + TARGET_RING_M * math.cos(a), 0.0, g.target_z_m + TARGET_RING_M * math.sin(a))
            for a in np.linspace(0.0, 2.0 * math.pi, 65)]
    rec.log("world/target", rr.Points3D([(g.target_x_m, 0.0, g.target_z_m)], colors=[(255, 60, 60)],
                                        radii=rr.Radius.ui_points(6.0), labels=["target"]),
            rr.LineStrips3D([ring], colors=[(255, 60, 60)], radii=rr.Radius.ui_points(1.5)), static=True)
    rec.log("world/pad", rr.Points3D([(0.0, 0.0, 0.0)], colors=[(200, 200, 200)], radii=rr.Radius.ui_points(4.0),
                                     labels=["pad"]), static=True)
    rec.log(E_TRAJ_TRUTH, rr.LineStrips3D.from_fields(colors=[(90, 170, 255)], radii=rr.Radius.ui_points(2.0)),
            static=True)
    rec.log(E_TRAJ_EST, rr.LineStrips3D.from_fields(colors=[C_EST], radii=rr.Radius.ui_points(1.0)), static=True)
    rec.log(E_MEAS, rr.Points3D.from_fields(colors=[C_MEAS], radii=rr.Radius.ui_points(3.0)), static=True)
    rec.log(E_VEHICLE + "/marker", rr.Points3D([(0.0, 0.0, 0.0)], colors=[(255, 255, 255)],
                                               radii=rr.Radius.ui_points(5.0), labels=["LTV"]), static=True)
    rec.log(E_BODY, rr.TransformAxes3D(1.0), static=True)
    rec.log(E_BODY + "/hull", rr.Cylinders3D(lengths=[g.length_m], radii=[g.diameter_m / 2.0],
                                             centers=[(g.x_cm_m - g.length_m / 2.0, 0.0, 0.0)],
                                             rotation_axis_angles=[rr.RotationAxisAngle((0.0, 1.0, 0.0), degrees=90.0)],
                                             colors=[(190, 190, 200)], fill_mode="solid"), static=True)
    rec.log(E_THRUST, rr.Arrows3D.from_fields(colors=[(255, 120, 0)], radii=[0.05]), static=True)
    rec.log(E_WIND, rr.Arrows3D.from_fields(colors=[(150, 90, 255)], radii=[0.04]), static=True)
    rec.log(E_BODY + "/rcs_nozzles", rr.Points3D(g.rcs_positions() + np.array([(0.0, 0.0, -0.02), (0.0, 0.0, 0.02),
                                                                               (0.0, 0.0, 0.02), (0.0, 0.0, -0.02)]),
                                                 colors=list(C_THRUSTERS), radii=[0.03] * 4), static=True)
    rec.log(E_RCS, rr.Arrows3D.from_fields(radii=[0.04]), static=True)
    for s in SERIES:
        rec.log(s.path, rr.SeriesLines(names=s.name, colors=[s.color], widths=s.width), static=True)


def blueprint(whole_flight: bool = True):
    """The default viewer layout: the 3D scene (whole flight and a close-up that follows the
    vehicle) on the left, the paper-style time series in tabs on the right.

    The time cursor follows the newest data (live: the vehicle as it flies; a
    file: the end of the flight, with the whole trajectory drawn).  With
    ``whole_flight`` the plots' time axes span the whole recording; else (live)
    they scroll with the data."""
    import rerun as rr
    import rerun.blueprint as rrb

    trail = rrb.VisibleTimeRanges(rrb.VisibleTimeRange(TIMELINE, start=rrb.TimeRangeBoundary.infinite(),
                                                       end=rrb.TimeRangeBoundary.cursor_relative()))
    trail_overrides = {"/" + E_TRAJ_TRUTH: trail, "/" + E_TRAJ_EST: trail}

    axis_x = (rrb.TimeAxis(view_range=rr.TimeRange(start=rrb.TimeRangeBoundary.infinite(),
                                                   end=rrb.TimeRangeBoundary.infinite()))
              if whole_flight else None)

    def ts(origin: str, name: str):
        return rrb.TimeSeriesView(origin="/plots/" + origin, name=name, axis_x=axis_x)

    scene = rrb.Vertical(
        rrb.Spatial3DView(origin="/world", name="Flight (local frame, Y up)", overrides=trail_overrides),
        # the close-up is in the frame of the centre of mass (local axes): a camera that follows the vehicle
        rrb.Spatial3DView(origin="/" + E_VEHICLE, contents=["/world/**"], name="Vehicle close-up (follows the CM)",
                          overrides=trail_overrides,
                          eye_controls=rrb.EyeControls3D(position=(3.0, 1.2, 3.6), look_target=(0.0, 0.0, 0.0))),
        row_shares=[3, 2])
    plots = rrb.Tabs(
        rrb.Grid(ts("velocity/vy", "Vy, Vyd [m/s] (Fig. 13, 20)"), ts("position/y", "altitude y [m] (Fig. 14)"),
                 ts("velocity/vx", "Vx, Vxd [m/s] (Fig. 19)"), ts("position/x", "x [m] (Fig. 21)"),
                 ts("attitude/pitch", "pitch te, ted [deg] (Fig. 22)"), ts("phase", "GNC phase"),
                 name="Flight", grid_columns=2),
        rrb.Grid(ts("commands/throttle", "throttle dT [-] (Fig. 23)"),
                 ts("commands/gimbal_n", "gimbal dn [deg] (Fig. 23)"),
                 ts("commands/gimbal_m", "gimbal dm [deg]"), ts("commands/roll", "roll command, delta_l"),
                 ts("commands/rcs", "RCS thrusters"), ts("engine", "thrust [N]"),
                 name="Commands", grid_columns=2),
        rrb.Grid(ts("navigation", "navigation estimate - truth [m, m/s]"),
                 ts("position/z", "lateral z [m] (Fig. 28/29)"),
                 ts("velocity/vz", "Vz [m/s]"), ts("attitude/quaternion", "quaternion (Fig. 24: q3)"),
                 ts("attitude/rates", "body rates [rad/s]"), ts("specific_force", "specific force [m/s^2]"),
                 ts("acceleration", "acceleration dV/dt [m/s^2]"), ts("vehicle", "mass [kg]"),
                 ts("wind", "wind [m/s]"), rrb.TextLogView(origin="/" + E_EVENTS, name="events"),
                 name="Navigation, vehicle, wind", grid_columns=2),
    )
    return rrb.Blueprint(
        rrb.Horizontal(scene, plots, column_shares=[1, 1]),
        rrb.TimePanel(timeline=TIMELINE, play_state="following"),
        rrb.SelectionPanel(state="collapsed"),
        rrb.BlueprintPanel(state="collapsed"),
        collapse_panels=False,
    )


def new_recording(name: str = "ltv", recording_id: str | None = None):
    import rerun as rr

    rec = rr.RecordingStream(APPLICATION_ID, recording_id=recording_id)
    rec.send_recording_name(name)
    return rec


# ---------------------------------------------------------------------------
# Reading a recording back (tests, ``ltv replay``)


def rrd_row_counts(path: str | Path) -> dict[str, int]:
    """Rows per entity (temporal chunks only) of an .rrd, read through Rerun's own RrdReader."""
    from rerun.chunk import RrdReader

    counts: dict[str, int] = {}
    for chunk in RrdReader(path).stream():
        if chunk.is_static or chunk.is_empty:
            continue
        counts[chunk.entity_path] = counts.get(chunk.entity_path, 0) + chunk.num_rows
    return counts


def rrd_entities(path: str | Path) -> set[str]:
    """Every entity path of an .rrd (static and temporal)."""
    from rerun.chunk import RrdReader

    return {c.entity_path for c in RrdReader(path).stream()}


def convert_messages(messages: Iterable[tuple[str, Any]], rec, geometry: Geometry | None = None,
                     flush_every: int = 20000) -> Converter:
    """Convert (topic, payload) pairs in flight order into ``rec``; returns the converter (counts)."""
    conv = Converter(geometry)
    log_static(rec, conv.geometry)
    n = 0
    for topic, payload in messages:
        conv.add(topic, payload)
        n += 1
        if n % flush_every == 0:
            conv.flush(rec)
    conv.flush(rec)
    return conv
