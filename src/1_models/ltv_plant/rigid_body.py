"""A generic rigid body over an Earth model (:mod:`ltv_plant.earth`): no engine, no RCS.

The body has a mass, a full inertia tensor about its centre of mass (products included), and a
constant aerodynamic model: a drag coefficient C_D and the damping derivatives C_lp, C_mq, C_nr on
the non-dimensional body rates, with a reference area S, span b and chord c:

    drag  D = q S C_D, opposite to the air-relative velocity, q = rho V^2 / 2,
    roll  L = q S b C_lp (p b / 2V),  pitch M = q S c C_mq (q c / 2V),  yaw N = q S b C_nr (r b / 2V),

with V the true airspeed (floored at ``min_airspeed_mps`` inside the non-dimensional rates only,
where V -> 0 at a release from rest) and p, q, r the body rates relative to the air mass, i.e. to
the Earth.  The winds are north/east/down vectors steady or linear in the geodetic altitude
(:class:`Wind`); the air density is that of the U.S. Standard Atmosphere 1976
(:mod:`ltv_plant.us1976`).

Equations and frame.  The state is integrated in the Earth-centred inertial frame (ECI) of the
Earth model, where Newton's and Euler's equations hold as written, with no Coriolis, centrifugal
or transport terms to get wrong:

    r' = v,  v' = g(C_ei r) (in ECI axes) + C_ib F_b / m,
    q' = 1/2 Omega(w) q  (the quaternion of ECI -> body, (q1, q2, q3) vector part, q4 scalar, as
         eq. (16) of the paper),
    J w' = M_b - w x (J w),  w the body rates relative to the inertial frame, in body axes.

The Earth enters only through the gravitation at the Earth-fixed position C_ei(t) r and through
the air, which moves with the Earth: the air-relative velocity is C_ei (v - W x r) minus the
wind.  On the flat Earth, "ECI" is the site's north-east-down frame and the equations are those
of the LTV plant.  The step is the classical RK4 of :mod:`ltv_plant.integrator` at ``period_s``;
the quaternion is renormalised after every step.

Products of inertia are the integrals I_xy = int x y dm (aircraft convention): the tensor is
((Ixx, -Ixy, -Ixz), (-Ixy, Iyy, -Iyz), (-Ixz, -Iyz, Izz)).  Body axes are forward-right-down for
the Euler angles (yaw, pitch, roll: the 3-2-1 sequence from local north-east-down).
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from enum import StrEnum
from typing import NamedTuple

import numpy as np

from . import us1976
from .block import Block
from .earth import Earth, Ellipsoid, LaunchSite
from .integrator import combine, stage
from .quaternion import rotation_local_to_body


class VelocityFrame(StrEnum):
    """What an initial velocity is relative to (in north/east/down axes either way)."""

    EARTH = "earth"
    """The usual north/east/down ground speed."""
    INERTIAL = "inertial"
    """The velocity in the inertial frame (ECI)."""


class RatesFrame(StrEnum):
    """What initial body rates are relative to."""

    INERTIAL = "inertial"
    """The inertial frame (ECI), as the check cases publish them."""
    EARTH = "earth"
    """The Earth (ECEF): the inertial rates less the Earth's rotation."""
    NED = "ned"
    """The local north-east-down frame, which turns with the Earth and with the motion over it."""

BODY_STATE_FIELDS = ("eci_x", "eci_y", "eci_z", "eci_vx", "eci_vy", "eci_vz", "q1", "q2", "q3", "q4", "p", "q", "r")
"""The body's state vector: ECI position [m], ECI velocity [m/s], the quaternion ECI -> body (q4 scalar), the
body rates relative to the inertial frame, body axes [rad/s]."""
N_BODY_STATE = len(BODY_STATE_FIELDS)
ECI_POSITION = slice(BODY_STATE_FIELDS.index("eci_x"), BODY_STATE_FIELDS.index("eci_z") + 1)
"""The ECI position in a body state: ``s[ECI_POSITION]``."""
ECI_VELOCITY = slice(BODY_STATE_FIELDS.index("eci_vx"), BODY_STATE_FIELDS.index("eci_vz") + 1)
"""The ECI velocity in a body state."""
ATTITUDE = slice(BODY_STATE_FIELDS.index("q1"), BODY_STATE_FIELDS.index("q4") + 1)
"""The quaternion ECI -> body (q1, q2, q3, q4) in a body state."""
INERTIAL_RATES = slice(BODY_STATE_FIELDS.index("p"), BODY_STATE_FIELDS.index("r") + 1)
"""The body rates relative to the inertial frame (p, q, r) in a body state."""


def inertia_tensor(moments, products) -> np.ndarray:
    """The inertia tensor of (Ixx, Iyy, Izz) and the products of inertia (Ixy, Ixz, Iyz).

    Parameters
    ----------
    moments : sequence of 3 float
        (Ixx, Iyy, Izz) [kg m^2].
    products : sequence of 3 float
        (Ixy, Ixz, Iyz) [kg m^2], the integrals int x y dm (module docstring).

    Returns
    -------
    numpy.ndarray, shape (3, 3)
    """
    ixx, iyy, izz = moments
    ixy, ixz, iyz = products
    return np.array(((ixx, -ixy, -ixz), (-ixy, iyy, -iyz), (-ixz, -iyz, izz)), dtype=float)


def inertia_problem(tensor: np.ndarray) -> str | None:
    """Why ``tensor`` is not the inertia of a rigid body (None when it is): it must be positive definite,
    and its principal moments must satisfy the triangle inequality I1 + I2 >= I3 (within 1e-9).

    Parameters
    ----------
    tensor : numpy.ndarray, shape (3, 3)
        A symmetric inertia tensor [kg m^2].

    Returns
    -------
    str or None
        The reason, for an error message; None for a valid tensor.
    """
    if not np.all(np.isfinite(tensor)):
        return "not finite"
    eig = np.linalg.eigvalsh(tensor)
    if eig[0] <= 0.0:
        return f"not positive definite (principal moments {', '.join(f'{e:.6g}' for e in eig)} kg m^2)"
    if eig[0] + eig[1] < eig[2] * (1.0 - 1e-9):
        return (f"impossible (principal moments {', '.join(f'{e:.6g}' for e in eig)} kg m^2 break I1 + I2 >= I3: "
                "no mass distribution has them)")
    return None


def euler_321_matrix(yaw: float, pitch: float, roll: float) -> np.ndarray:
    """C_body<-ned of the 3-2-1 Euler angles [rad].

    Parameters
    ----------
    yaw, pitch, roll : float
        The Euler angles from north-east-down to the body [rad].

    Returns
    -------
    numpy.ndarray, shape (3, 3)
    """
    cy, sy, cp, sp = math.cos(yaw), math.sin(yaw), math.cos(pitch), math.sin(pitch)
    cr, sr = math.cos(roll), math.sin(roll)
    return np.array(((cp * cy, cp * sy, -sp),
                     (sr * sp * cy - cr * sy, sr * sp * sy + cr * cy, sr * cp),
                     (cr * sp * cy + sr * sy, cr * sp * sy - sr * cy, cr * cp)))


def euler_321_angles(c: np.ndarray) -> tuple[float, float, float]:
    """(yaw, pitch, roll) [rad] of C_body<-ned.

    Parameters
    ----------
    c : numpy.ndarray, shape (3, 3)
        C_body<-ned.

    Returns
    -------
    yaw, pitch, roll : float
        [rad]; pitch in [-pi/2, pi/2].
    """
    return (math.atan2(c[0, 1], c[0, 0]), math.asin(max(-1.0, min(1.0, -c[0, 2]))), math.atan2(c[1, 2], c[2, 2]))


def dcm(q) -> np.ndarray:
    """C_body<-frame of the quaternion q = (q1, q2, q3, q4): A_I of eq. (3).

    Parameters
    ----------
    q : sequence of 4 float
        The quaternion frame -> body, scalar last.

    Returns
    -------
    numpy.ndarray, shape (3, 3)
    """
    return np.array(rotation_local_to_body(float(q[0]), float(q[1]), float(q[2]), float(q[3])))


def quaternion_of(c: np.ndarray) -> np.ndarray:
    """The quaternion (q1, q2, q3, q4), q4 >= 0, whose :func:`dcm` is the rotation matrix c (Shepperd's method).

    Parameters
    ----------
    c : numpy.ndarray, shape (3, 3)
        A rotation matrix C_body<-frame.

    Returns
    -------
    numpy.ndarray, shape (4,)
    """
    tr = c[0, 0] + c[1, 1] + c[2, 2]
    k = int(np.argmax((c[0, 0], c[1, 1], c[2, 2], tr)))
    if k == 3:
        q4 = 0.5 * math.sqrt(1.0 + tr)
        q = np.array(((c[1, 2] - c[2, 1]) / (4 * q4), (c[2, 0] - c[0, 2]) / (4 * q4),
                      (c[0, 1] - c[1, 0]) / (4 * q4), q4))
    else:
        i, j, m = k, (k + 1) % 3, (k + 2) % 3
        v = np.empty(3)
        v[i] = 0.5 * math.sqrt(1.0 + 2.0 * c[i, i] - tr)
        v[j] = (c[i, j] + c[j, i]) / (4 * v[i])
        v[m] = (c[i, m] + c[m, i]) / (4 * v[i])
        q4 = (c[j, m] - c[m, j]) / (4 * v[i])
        q = np.array((v[0], v[1], v[2], q4))
    return -q if q[3] < 0 else q


@dataclass(frozen=True)
class ConstantAero:
    """Constant coefficients on a reference area and lengths (all zero: no aerodynamics)."""

    reference_area_m2: float = 0.0
    span_m: float = 1.0
    chord_m: float = 1.0
    cd: float = 0.0
    clp: float = 0.0
    cmq: float = 0.0
    cnr: float = 0.0
    min_airspeed_mps: float = 0.1524
    """Floor of V in p b / 2V, q c / 2V, r b / 2V (0.5 ft/s, the check cases' brick model)."""


@dataclass(frozen=True)
class Wind:
    """Wind (the air's velocity relative to the Earth, towards north/east/down) varying linearly with altitude:
    W(h) = ``ned_mps`` + (h - ``altitude_m``) ``shear_ned_per_s``; steady when the shear is zero.
    """

    ned_mps: tuple = (0.0, 0.0, 0.0)
    altitude_m: float = 0.0
    shear_ned_per_s: tuple = (0.0, 0.0, 0.0)

    def at(self, altitude_m: float) -> np.ndarray:
        """The wind at an altitude.

        Parameters
        ----------
        altitude_m : float
            Altitude [m].

        Returns
        -------
        numpy.ndarray, shape (3,)
            W(h), north/east/down [m/s].
        """
        dh = altitude_m - self.altitude_m
        return np.array([w + dh * s for w, s in zip(self.ned_mps, self.shear_ned_per_s)])


@dataclass(frozen=True)
class InitialConditions:
    """Geodetic position, velocity in north/east/down axes, Euler angles from north-east-down, body rates."""

    latitude: float = 0.0
    longitude: float = 0.0
    altitude_m: float = 0.0
    velocity_ned_mps: tuple = (0.0, 0.0, 0.0)
    velocity_relative_to: VelocityFrame = VelocityFrame.EARTH
    yaw: float = 0.0
    pitch: float = 0.0
    roll: float = 0.0
    rates_radps: tuple = (0.0, 0.0, 0.0)
    rates_relative_to: RatesFrame = RatesFrame.INERTIAL


class BodyOutput(NamedTuple):
    """The quantities the check cases publish (and a few more), at one instant."""

    t: float
    latitude_deg: float
    longitude_deg: float
    altitude_m: float
    v_north: float
    v_east: float
    v_down: float
    yaw: float
    pitch: float
    roll: float
    p: float
    q: float
    r: float
    gravity: float
    air_density: float
    true_airspeed: float
    mach: float
    dynamic_pressure: float
    wind_north: float
    wind_east: float
    wind_down: float
    x: float
    y: float
    z: float
    eci_x: float
    eci_y: float
    eci_z: float
    eci_vx: float
    eci_vy: float
    eci_vz: float
    q1: float
    q2: float
    q3: float
    q4: float


OUTPUT_FIELDS = BodyOutput._fields
OUTPUT_UNITS = {
    "t": ("s", "-", "simulated time"),
    "latitude_deg": ("deg", "geodetic", "geodetic latitude"),
    "longitude_deg": ("deg", "geodetic", "longitude"),
    "altitude_m": ("m", "geodetic", "altitude above the ellipsoid (the sphere, the flat ground)"),
    "v_north": ("m/s", "NED", "velocity relative to the Earth, north"),
    "v_east": ("m/s", "NED", "velocity relative to the Earth, east"),
    "v_down": ("m/s", "NED", "velocity relative to the Earth, down"),
    "yaw": ("rad", "NED->body", "Euler angle (3-2-1) relative to local north-east-down"),
    "pitch": ("rad", "NED->body", "Euler angle (3-2-1)"), "roll": ("rad", "NED->body", "Euler angle (3-2-1)"),
    "p": ("rad/s", "body", "body rate about x relative to the inertial frame"),
    "q": ("rad/s", "body", "body rate about y relative to the inertial frame"),
    "r": ("rad/s", "body", "body rate about z relative to the inertial frame"),
    "gravity": ("m/s^2", "-", "local gravitation magnitude (no centrifugal term, as the check cases publish)"),
    "air_density": ("kg/m^3", "-", "U.S. Standard Atmosphere 1976"),
    "true_airspeed": ("m/s", "-", "speed relative to the air mass"),
    "mach": ("1", "-", "true airspeed / speed of sound"),
    "dynamic_pressure": ("Pa", "-", "rho V^2 / 2"),
    "wind_north": ("m/s", "NED", "wind (air velocity relative to the Earth)"), "wind_east": ("m/s", "NED", ""),
    "wind_down": ("m/s", "NED", ""),
    "x": ("m", "ltv_local", "position in the launch frame of the site (X along the azimuth)"),
    "y": ("m", "ltv_local", "position in the launch frame (Y up)"),
    "z": ("m", "ltv_local", "position in the launch frame (Z to the right)"),
    "eci_x": ("m", "ECI", "position in the inertial frame of the integration"), "eci_y": ("m", "ECI", ""),
    "eci_z": ("m", "ECI", ""), "eci_vx": ("m/s", "ECI", "inertial velocity"), "eci_vy": ("m/s", "ECI", ""),
    "eci_vz": ("m/s", "ECI", ""),
    "q1": ("1", "ECI->body", "attitude quaternion, vector part"), "q2": ("1", "ECI->body", ""),
    "q3": ("1", "ECI->body", ""), "q4": ("1", "ECI->body", "scalar part"),
}
"""Unit, frame and meaning of every output (the columns of a body run's history.csv)."""


def cross(a, b) -> np.ndarray:
    """The cross product a x b of two 3-vectors (np.cross costs ten times more on vectors this small).

    Parameters
    ----------
    a, b : sequence of 3 float
        The vectors.

    Returns
    -------
    numpy.ndarray, shape (3,)
    """
    a0, a1, a2, b0, b1, b2 = float(a[0]), float(a[1]), float(a[2]), float(b[0]), float(b[1]), float(b[2])
    return np.array((a1 * b2 - a2 * b1, a2 * b0 - a0 * b2, a0 * b1 - a1 * b0))


def rk4(f, t: float, s: np.ndarray, h: float) -> np.ndarray:
    """One classical RK4 step of ds/dt = f(t, s) from t with step h (the stages of :mod:`ltv_plant.integrator`).

    Parameters
    ----------
    f : callable
        ``f(t, s)``: the derivative, an array like ``s``.
    t : float
        The time at the start of the step [s].
    s : numpy.ndarray
        The state at t.
    h : float
        The step [s].

    Returns
    -------
    numpy.ndarray
        The state at t + h.
    """
    k1 = f(t, s)
    k2 = f(t + 0.5 * h, stage(np.empty_like(s), s, k1, 0.5 * h))
    k3 = f(t + 0.5 * h, stage(np.empty_like(s), s, k2, 0.5 * h))
    k4 = f(t + h, stage(np.empty_like(s), s, k3, h))
    return combine(np.empty_like(s), s, k1, k2, k3, k4, h)


class RigidBody(Block):
    """The rigid body as a block (:mod:`ltv_plant.block`): state = ECI position (3), ECI velocity (3),
    quaternion ECI -> body (4), body rates relative to the inertial frame (3) (``BODY_STATE_FIELDS``); no
    inputs.
    """

    name = "rigid_body"

    def __init__(self, earth: Earth, mass_kg: float, inertia: np.ndarray, aero: ConstantAero = ConstantAero(),
                 wind: Wind = Wind(), initial: InitialConditions = InitialConditions(), period_s: float = 0.01,
                 site: LaunchSite | None = None, atmosphere=us1976.air):
        self.earth = earth
        self.mass_kg = float(mass_kg)
        self.inertia = np.asarray(inertia, dtype=float)
        self.inertia_inv = np.linalg.inv(self.inertia)
        self.aero = aero
        self.wind = wind
        self.initial = initial
        self.period_s = float(period_s)
        self.site = site or LaunchSite(earth, initial.latitude, initial.longitude, 0.0, 0.0)
        self.atmosphere = atmosphere

    # -- initial state ------------------------------------------------------------------------------------
    def initial_state(self) -> np.ndarray:
        """The state at t = 0 from the initial conditions (ECI = ECEF at t = 0), shape (13,)."""
        ic, earth = self.initial, self.earth
        r = earth.ecef(ic.latitude, ic.longitude, ic.altitude_m)  # ECI = ECEF at t = 0
        c_en = earth.ned_axes(ic.latitude, ic.longitude)
        omega = earth.omega
        v = c_en @ np.asarray(ic.velocity_ned_mps, dtype=float)
        if ic.velocity_relative_to == VelocityFrame.EARTH:
            v = v + cross(omega, r)
        c_bn = euler_321_matrix(ic.yaw, ic.pitch, ic.roll)
        c_bi = c_bn @ c_en.T
        w = np.asarray(ic.rates_radps, dtype=float)
        if ic.rates_relative_to == RatesFrame.EARTH:
            w = w + c_bi @ omega
        elif ic.rates_relative_to == RatesFrame.NED:
            v_rel_ned = c_en.T @ (v - cross(omega, r))
            w = w + c_bi @ (omega + c_en @ self.transport_rate_ned(ic.latitude, ic.altitude_m, v_rel_ned))
        return np.concatenate((r, v, quaternion_of(c_bi), w))

    def transport_rate_ned(self, lat: float, alt: float, v_ned: np.ndarray) -> np.ndarray:
        """The rate of the local north-east-down frame relative to the Earth, in NED axes, at a velocity v_ned.

        Parameters
        ----------
        lat : float
            Geodetic latitude [rad].
        alt : float
            Altitude [m].
        v_ned : numpy.ndarray, shape (3,)
            The velocity relative to the Earth, north/east/down [m/s].

        Returns
        -------
        numpy.ndarray, shape (3,)
            [rad/s], NED axes (zero on a flat Earth).
        """
        earth = self.earth
        if not isinstance(earth, Ellipsoid):
            return np.zeros(3)
        a, e2 = earth.semi_major_axis_m, earth.e2
        w2 = 1.0 - e2 * math.sin(lat) ** 2
        rn = a / math.sqrt(w2)
        rm = rn * (1.0 - e2) / w2
        vn, ve = float(v_ned[0]), float(v_ned[1])
        return np.array((ve / (rn + alt), -vn / (rm + alt), -ve * math.tan(lat) / (rn + alt)))

    # -- equations ------------------------------------------------------------------------------------------
    def _environment(self, t: float, s: np.ndarray) -> _Environment:
        """Everything the loads and the outputs need at (t, s)."""
        earth = self.earth
        r_i, v_i = s[ECI_POSITION], s[ECI_VELOCITY]
        c_ei = earth.eci_to_ecef(t)
        r_e = c_ei @ r_i
        lat, lon, alt = earth.geodetic(r_e)
        v_e = c_ei @ (v_i - cross(earth.omega, r_i))
        c_en = earth.ned_axes(lat, lon)
        wind_ned = self.wind.at(alt)
        c_be = dcm(s[ATTITUDE]) @ c_ei.T
        v_air_b = c_be @ (v_e - c_en @ wind_ned)
        return _Environment(r_e, c_ei, lat, lon, alt, v_e, c_en, wind_ned, c_be, v_air_b, self.atmosphere(alt))

    def loads(self, v_air_b: np.ndarray, rates_air_b: np.ndarray, rho: float) -> tuple[np.ndarray, np.ndarray]:
        """Aerodynamic force and moment about the centre of mass [N, N m], body axes.

        Parameters
        ----------
        v_air_b : numpy.ndarray, shape (3,)
            The velocity relative to the air, body axes [m/s].
        rates_air_b : numpy.ndarray, shape (3,)
            The body rates relative to the Earth, body axes [rad/s] (the damping terms).
        rho : float
            Air density [kg/m^3].

        Returns
        -------
        force : numpy.ndarray, shape (3,)
            [N].
        moment : numpy.ndarray, shape (3,)
            [N m].
        """
        a = self.aero
        speed = math.sqrt(float(v_air_b @ v_air_b))
        qs = 0.5 * rho * speed * speed * a.reference_area_m2
        force = -qs * a.cd / speed * v_air_b if speed > 0.0 and a.cd != 0.0 else np.zeros(3)
        v_nd = 2.0 * max(speed, a.min_airspeed_mps)
        moment = qs * np.array((a.span_m * a.clp * rates_air_b[0] * a.span_m / v_nd,
                                a.chord_m * a.cmq * rates_air_b[1] * a.chord_m / v_nd,
                                a.span_m * a.cnr * rates_air_b[2] * a.span_m / v_nd))
        return force, moment

    def derivative(self, t: float, s: np.ndarray) -> np.ndarray:
        """ds/dt: gravitation and the aerodynamic loads in ECI, Euler's equation, the quaternion kinematics.

        Parameters
        ----------
        t : float
            Time [s].
        s : numpy.ndarray, shape (13,)
        The state: ECI position [m], ECI velocity [m/s], quaternion ECI -> body, body rates [rad/s].

        Returns
        -------
        numpy.ndarray, shape (13,)
        """
        env = self._environment(t, s)
        w = s[INERTIAL_RATES]
        force, moment = self.loads(env.v_air_b, w - env.c_be @ self.earth.omega, env.air.density_kgpm3)
        accel = env.c_ei.T @ self.earth.gravitation(env.r_e) + (env.c_be @ env.c_ei).T @ force / self.mass_kg
        jw = self.inertia @ w
        w_dot = self.inertia_inv @ (moment - cross(w, jw))
        q1, q2, q3, q4 = s[ATTITUDE]
        p, q, r = w
        q_dot = 0.5 * np.array((q4 * p - q3 * q + q2 * r, q3 * p + q4 * q - q1 * r,
                                -q2 * p + q1 * q + q4 * r, -q1 * p - q2 * q - q3 * r))
        return np.concatenate((s[ECI_VELOCITY], accel, q_dot, w_dot))

    def step(self, t: float, state: np.ndarray, inputs=None, rng=None) -> tuple[np.ndarray, BodyOutput]:
        """Advance one period from t; return the new state and its outputs (at t + period_s).

        Parameters
        ----------
        t : float
            Time at the start of the period [s].
        state : numpy.ndarray, shape (13,)
            The state at t.
        inputs : None
            The body has no inputs.
        rng : None
            Unused: the body draws nothing.

        Returns
        -------
        state : numpy.ndarray, shape (13,)
            The state at t + period_s (quaternion renormalised).
        output : BodyOutput
        """
        s = rk4(self.derivative, t, np.asarray(state, dtype=float), self.period_s)
        s[ATTITUDE] /= math.sqrt(float(s[ATTITUDE] @ s[ATTITUDE]))
        return s, self.output(t + self.period_s, s)

    def output(self, t: float, s: np.ndarray) -> BodyOutput:
        """The published quantities at (t, s) (units and frames: :data:`OUTPUT_UNITS`).

        Parameters
        ----------
        t : float
            Time [s].
        s : numpy.ndarray, shape (13,)
        The state: ECI position [m], ECI velocity [m/s], quaternion ECI -> body, body rates [rad/s].

        Returns
        -------
        BodyOutput
        """
        env = self._environment(t, s)
        v_ned = env.c_en.T @ env.v_e
        yaw, pitch, roll = euler_321_angles(env.c_be @ env.c_en)
        tas = math.sqrt(float(env.v_air_b @ env.v_air_b))
        g = self.earth.gravitation(env.r_e)
        rho = env.air.density_kgpm3
        return BodyOutput(t, math.degrees(env.lat), math.degrees(env.lon), env.alt, *v_ned, yaw, pitch, roll,
                          *s[INERTIAL_RATES], math.sqrt(float(g @ g)), rho, tas, tas / env.air.speed_of_sound_mps,
                          0.5 * rho * tas * tas, *env.wind_ned, *self.site.to_local(env.r_e), *s[ECI_POSITION],
                          *s[ECI_VELOCITY], *s[ATTITUDE])


class _Environment(NamedTuple):
    r_e: np.ndarray  # Earth-fixed position
    c_ei: np.ndarray  # C_ecef<-eci
    lat: float
    lon: float
    alt: float
    v_e: np.ndarray  # velocity relative to the Earth, ECEF axes
    c_en: np.ndarray  # C_ecef<-ned
    wind_ned: np.ndarray
    c_be: np.ndarray  # C_body<-ecef
    v_air_b: np.ndarray  # air-relative velocity, body axes
    air: us1976.AirProperties
