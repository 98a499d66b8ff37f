"""The 6DOF equations of motion of the LTV (paper section 2), written once.

All functions take plain floats or numpy arrays with a trailing member axis
(see :mod:`ltv_plant.ops`); the same code serves every engine.

State vector (``STATE_FIELDS``), SI units, local frame Y up:
position x, y, z [m]; velocity vx, vy, vz [m/s] (local frame); quaternion
q1..q4 (local -> body, q4 scalar); body rates p, q, r [rad/s]; mass [kg];
actuator states throttle (delta_T, 0..1), gimbal_n (delta_n, rad), gimbal_m
(delta_m, rad).
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import NamedTuple

from .aero import sphere_cd
from .atmosphere import density_viscosity
from .constants import G0
from .quaternion import rotation_local_to_body, transpose
from .vehicle import ActuatorParams, VehicleParams, mass_properties

STATE_FIELDS = (
    "x", "y", "z", "vx", "vy", "vz",
    "q1", "q2", "q3", "q4", "p", "q", "r",
    "mass", "throttle", "gimbal_n", "gimbal_m",
)
IDX = {name: i for i, name in enumerate(STATE_FIELDS)}
N_STATE = len(STATE_FIELDS)


class Controls(NamedTuple):
    """Inputs of the plant held over one step."""

    throttle_cmd: float  # u_T of eq. (18), clamped to the throttle range by the actuator
    gimbal_n_cmd: float  # u_n [rad], pitch-channel deflection command (body z moment)
    gimbal_m_cmd: float  # u_m [rad], yaw-channel deflection command (body y moment)
    roll_deflection: float  # delta_l of eq. (33), from the RCS thruster states
    wind_x: float = 0.0  # wind velocity, local frame [m/s]
    wind_y: float = 0.0
    wind_z: float = 0.0
    faults: object = None  # engine: the fault Activity of the tick (ltv_plant.faults); inside Plant.step:
    #                       the active engine/TVC faults (faults.PlantFaultInputs), None when none acts
    thrusters: tuple | None = None  # the RCS thruster states (d1..d4) behind roll_deflection (rcs_stuck faults)


@dataclass(frozen=True)
class PlantModel:
    vehicle: VehicleParams = VehicleParams()
    actuators: ActuatorParams = ActuatorParams()
    gravity_mps2: float = G0
    quaternion_norm_gain: float = 1.0  # [1/s], norm control added to eq. (16)
    aerodynamics: bool = True


class Loads(NamedTuple):
    """Forces (body frame) and moments at a state; used by the sensors and the log."""

    aero_body: tuple
    thrust_body: tuple
    moment_body: tuple
    specific_force_body: tuple  # (F + T)/m, what an accelerometer senses
    accel_local: tuple  # dV/dt of eq. (4)


def roll_deflection_from_thrusters(d1, d2, d3, d4):
    """Equivalent roll command of eq. (33): delta_l = (d2 + d4 - d1 - d3)/2."""
    return 0.5 * (d2 + d4 - d1 - d3)


def loads(s, u: Controls, model: PlantModel, ops):
    """Forces and moments of eqs. (22)-(28), (35) and the acceleration of eq. (4)."""
    veh = model.vehicle
    x, y, z, vx, vy, vz, q1, q2, q3, q4, p, q, r, mass, d_t, d_n, d_m = s
    a_i = rotation_local_to_body(q1, q2, q3, q4)  # eq. (3)
    b_i = transpose(a_i)  # B_I = A_I^T, eq. (5)
    m_dry = veh.mass_dry_kg
    xcm, inertia_a, inertia_b, inertia_c = mass_properties(veh, mass, ops)

    # Aerodynamics, eqs. (22)-(24), on the air-relative velocity Vr = V - W.
    wx, wy, wz = vx - u.wind_x, vy - u.wind_y, vz - u.wind_z
    ub = a_i[0][0] * wx + a_i[0][1] * wy + a_i[0][2] * wz
    vb = a_i[1][0] * wx + a_i[1][1] * wy + a_i[1][2] * wz
    wb = a_i[2][0] * wx + a_i[2][1] * wy + a_i[2][2] * wz
    if model.aerodynamics:
        rho, mu = density_viscosity(y, ops)
        speed = ops.sqrt(wx * wx + wy * wy + wz * wz)
        cd = veh.cd_scale * sphere_cd(rho * speed * veh.diameter_m / mu, ops)
        k_drag = 0.5 * rho * veh.reference_area_m2 * cd * speed  # S rho V/2 Cd: X^A = -k u, eq. (22)-(23)
        xa, ya, za = -k_drag * ub, -k_drag * vb, -k_drag * wb
    else:
        xa = ya = za = 0.0 * ub
    ma = -veh.focus_offset_m * za  # eq. (24)
    na = veh.focus_offset_m * ya

    # Thrust and TVC, eqs. (26)-(28); no thrust once the propellant is gone.
    burning = ops.where(mass > m_dry, 1.0, 0.0)
    if model.actuators.throttle_lag_unclipped:  # paper reproduction: the lag state may leave [0, 1]
        d_t = ops.clip(d_t, model.actuators.throttle_min, model.actuators.throttle_max)
    thrust = burning * d_t * veh.thrust_max_n
    pf = u.faults
    if pf is not None:  # engine faults (ltv_plant.faults): thrust loss, cut-off
        thrust = thrust * pf.thrust_scale
    cm, sm = ops.cos(d_m), ops.sin(d_m)
    cn, sn = ops.cos(d_n), ops.sin(d_n)
    xt = thrust * cm * cn
    yt = -thrust * cm * sn
    zt = thrust * sm
    x_t = xcm - veh.reference_length_m  # eq. (28), negative
    mt = -x_t * zt  # eq. (27)
    nt = x_t * yt
    lt = veh.rcs_thrust_n * veh.diameter_m * u.roll_deflection  # eq. (35)

    fx, fy, fz = (xa + xt) / mass, (ya + yt) / mass, (za + zt) / mass
    ax = b_i[0][0] * fx + b_i[0][1] * fy + b_i[0][2] * fz  # eq. (4)
    ay = b_i[1][0] * fx + b_i[1][1] * fy + b_i[1][2] * fz - model.gravity_mps2
    az = b_i[2][0] * fx + b_i[2][1] * fy + b_i[2][2] * fz
    return (
        (xa, ya, za), (xt, yt, zt), (lt, ma + mt, na + nt),
        (fx, fy, fz), (ax, ay, az),
        (inertia_a, inertia_b, inertia_c), burning, thrust,
    )


def derivatives(s, u: Controls, model: PlantModel, ops, free=1.0):
    """Time derivative of the state vector.

    ``free`` is 1 in flight and 0 while the vehicle rests on the pad (the pad
    reaction cancels the translational and rotational accelerations).
    """
    veh, act = model.vehicle, model.actuators
    x, y, z, vx, vy, vz, q1, q2, q3, q4, p, q, r, mass, d_t, d_n, d_m = s
    _, _, (l_tot, m_tot, n_tot), _, (ax, ay, az), (ia, ib, ic), burning, thrust = loads(s, u, model, ops)

    # Rotation, eq. (15) (J diagonal, eq. (11)).
    dp = (l_tot + q * r * (ib - ic)) / ia
    dq = (m_tot + r * p * (ic - ia)) / ib
    dr = (n_tot + p * q * (ia - ib)) / ic
    # Quaternion kinematics, eq. (16), with norm control k (1 - |q|^2) q.
    k_norm = model.quaternion_norm_gain * (1.0 - (q1 * q1 + q2 * q2 + q3 * q3 + q4 * q4))
    dq1 = 0.5 * (q4 * p - q3 * q + q2 * r) + k_norm * q1
    dq2 = 0.5 * (q3 * p + q4 * q - q1 * r) + k_norm * q2
    dq3 = 0.5 * (-q2 * p + q1 * q + q4 * r) + k_norm * q3
    dq4 = 0.5 * (-q1 * p - q2 * q - q3 * r) + k_norm * q4
    # Mass flow, eq. (7) with Isp in seconds: |dm/dt| = T / (Isp g0).
    dmass = -thrust / (veh.isp_s * G0)
    # Actuators, eq. (25): first-order lags; throttle command clamped to its range,
    # gimbal commands clamped to +-gimbal_max and slewed at most gimbal_rate_max.
    u_t = u.throttle_cmd if act.throttle_lag_unclipped else ops.clip(u.throttle_cmd, act.throttle_min, act.throttle_max)
    u_n = ops.clip(u.gimbal_n_cmd, -act.gimbal_max_rad, act.gimbal_max_rad)
    u_m = ops.clip(u.gimbal_m_cmd, -act.gimbal_max_rad, act.gimbal_max_rad)
    rate = act.gimbal_rate_max_radps
    pf = u.faults
    if pf is None:
        dd_t = (u_t - d_t) / act.tau_throttle_s
        dd_n = ops.clip((u_n - d_n) / act.tau_gimbal_n_s, -rate, rate)
        dd_m = ops.clip((u_m - d_m) / act.tau_gimbal_m_s, -rate, rate)
    else:  # actuator faults (ltv_plant.faults): stuck, slower throttle, slew-rate loss, bias
        gmax = act.gimbal_max_rad
        bn, bm = pf.gimbal_bias_rad
        if bn != 0.0:
            u_n = ops.clip(u.gimbal_n_cmd + bn, -gmax, gmax)
        if bm != 0.0:
            u_m = ops.clip(u.gimbal_m_cmd + bm, -gmax, gmax)
        rn, rm = (rate if r is None else r for r in pf.gimbal_rate_radps)
        tau_t = act.tau_throttle_s if pf.tau_throttle_s is None else pf.tau_throttle_s
        dd_t = 0.0 * d_t if pf.throttle_hold else (u_t - d_t) / tau_t
        dd_n = 0.0 * d_n if pf.gimbal_hold[0] else ops.clip((u_n - d_n) / act.tau_gimbal_n_s, -rn, rn)
        dd_m = 0.0 * d_m if pf.gimbal_hold[1] else ops.clip((u_m - d_m) / act.tau_gimbal_m_s, -rm, rm)
    return (
        free * vx, free * vy, free * vz,  # eq. (6)
        free * ax, free * ay, free * az,  # eq. (4)
        free * dq1, free * dq2, free * dq3, free * dq4,
        free * dp, free * dq, free * dr,
        dmass, dd_t, dd_n, dd_m,
    )
