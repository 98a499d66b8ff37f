"""The guidance as compiled kernels (:func:`ltv_plant.jit.kernel`): the phase manager, the reference
shaping of the three kinds and the law (17)-(21) on the float vectors ``GUIDANCE_PARAM_FIELDS`` and
``GUIDANCE_STATE_FIELDS``; :mod:`ltv_gnc.guidance` re-exports them and holds the guidance block.
"""
from __future__ import annotations

import math

from ltv_plant.jit import borrowed, kernel
from ltv_plant.ops import clip_kernel
from ltv_plant.quaternion import error_quaternion_of, rotation_of

from .guidance_types import (
    KIND_CAPABILITY,
    KIND_SHAPED,
    GuidanceOutput,
    Phase,
)
from .trim import solve_trim_of

# -- the guidance as compiled kernels (ltv_plant.jit) -------------------------------------------
# The guidance's numbers (mission, gains, the vehicle numbers it uses) are one float vector
# (GUIDANCE_PARAM_FIELDS), its state another (GUIDANCE_STATE_FIELDS); the kernels below are the only
# implementation of the phase manager, the reference shaping and the law (17)-(21), for every
# engine: a single run calls guidance_step_of, the batch engine the member loop
# guidance_step_members, so member i gets the bits of a single run.

GUIDANCE_PARAM_FIELDS = (
    "horizontal", "speed_mps", "altitude_m", "distance_m", "lateral_target_m", "braking_altitude_m",
    "braking_speed_mps", "vertical_reference_accel_mps2", "horizontal_reference_accel_mps2",
    "touchdown_altitude_m", "position_reference_speed_mps", "position_reference_accel_mps2", "settle_speed_mps",
    "target_x_m", "guidance_kind", "thrust_margin", "min_thrust_ratio",
    "k1", "k2", "k3", "k4", "k5", "k6", "k7", "k8", "k9", "k10",
    "period_s", "signal_limit_vertical", "signal_limit_horizontal",
    "full_thrust_n", "gravity_mps2", "tau_throttle_s", "throttle_min", "throttle_max", "throttle_lag_unclipped",
    "gimbal_max_rad", "mass_dry_kg", "mass_flow_max_kgps",
)
"""The guidance's parameter vector: the mission (``horizontal`` 1 for scenario 2; ``target_x_m`` its
landing abscissa, :attr:`Mission.target`; ``guidance_kind`` the :attr:`GuidanceKind.code`), the gains,
the period and signal limits, and the vehicle numbers the guidance uses (``full_thrust_n`` = T0 u_max)."""
(GP_HORIZONTAL, GP_SPEED, GP_ALTITUDE, GP_DISTANCE, GP_LATERAL, GP_BRAKING_ALT, GP_BRAKING_SPEED, GP_V_ACCEL,
 GP_H_ACCEL, GP_TOUCHDOWN_ALT, GP_POS_SPEED, GP_POS_ACCEL, GP_SETTLE, GP_TARGET_X, GP_KIND, GP_MARGIN, GP_MIN_THRUST,
 GP_K1, GP_K2, GP_K3, GP_K4, GP_K5, GP_K6, GP_K7, GP_K8, GP_K9, GP_K10,
 GP_PERIOD, GP_LIM_V, GP_LIM_H, GP_FULL_THRUST, GP_GRAVITY, GP_TAU, GP_T_MIN, GP_T_MAX, GP_LAG_UNCLIPPED,
 GP_GIMBAL_MAX, GP_M_DRY, GP_MDOT) = range(len(GUIDANCE_PARAM_FIELDS))

GUIDANCE_STATE_FIELDS = (
    "phase", "vxd", "vyd", "stopping", "mass_estimate", "last_throttle", "y_ref", "x_ref", "vx_ref", "vyd_plan",
    "z_ref", "vz_ref", "has_trim", "trim_q3", "trim_q4", "trim_throttle", "trim_gimbal_n", "trim_pitch",
    "trim_converged", "trim_iterations",
)
"""The guidance state as a vector: the fields of :class:`GuidanceState` (``stopping`` 0/1), then its
trim (``has_trim`` 0 before the first solve)."""
(G_PHASE, G_VXD, G_VYD, G_STOPPING, G_MASS, G_LAST_THROTTLE, G_Y_REF, G_X_REF, G_VX_REF, G_VYD_PLAN, G_Z_REF,
 G_VZ_REF, G_HAS_TRIM, G_TRIM_Q3, G_TRIM_Q4, G_TRIM_THROTTLE, G_TRIM_GIMBAL_N, G_TRIM_PITCH, G_TRIM_CONVERGED,
 G_TRIM_ITERATIONS) = range(len(GUIDANCE_STATE_FIELDS))
N_GUIDANCE_STATE = len(GUIDANCE_STATE_FIELDS)
N_GUIDANCE_OUT = len(GuidanceOutput._fields)
O_PHASE = GuidanceOutput._fields.index("phase")
"""The phase in the kernel's output vector (a float there, an int in :class:`GuidanceOutput`)."""
NAV_FIELDS = ("x", "y", "z", "vx", "vy", "vz", "q1", "q2", "q3", "q4", "p", "q", "r")
"""The navigation estimate as the guidance kernel reads it: position, velocity, quaternion, body rates."""
NAV_POSITION = slice(NAV_FIELDS.index("x"), NAV_FIELDS.index("z") + 1)
"""The position (x, y, z) in a navigation vector: ``nav[NAV_POSITION]``."""
NAV_VELOCITY = slice(NAV_FIELDS.index("vx"), NAV_FIELDS.index("vz") + 1)
"""The velocity (vx, vy, vz) in a navigation vector."""
NAV_Y, NAV_Q4 = NAV_FIELDS.index("y"), NAV_FIELDS.index("q4")
"""The altitude y and the quaternion's scalar part q4 in a navigation vector."""
O_VXD, O_VYD = GuidanceOutput._fields.index("vxd"), GuidanceOutput._fields.index("vyd")
"""The velocity references V_xd, V_yd in the kernel's output vector."""

A_FLOOR_MPS2 = 0.05
"""Smallest ramp acceleration the capability plan uses (a vehicle that cannot hover gets this, and the
planner refuses its mission: :mod:`ltv_gnc.planner`)."""

HORIZONTAL_LAG_S = 0.6
"""How late V_x follows V_xd [s]: V_x is steered through the attitude (u_x of (21) tilts the vehicle,
the tilt tilts the thrust), whose closed loop answers a 1 m/s^2 V_xd ramp about 0.6 s late in the
full model (case 2, 7 m/s).  The capability guidance starts the stop over x_d V_xd tau_x earlier
(the vehicle is that far behind its reference); the planner models V_x as this first-order lag."""


@kernel(inline=True)
def _min(a, b):
    """min(a, b) as Python's builtin computes it (the first one unless the second is smaller)."""
    return b if b < a else a


@kernel(inline=True)
def _max(a, b):
    """max(a, b) as Python's builtin computes it."""
    return b if b > a else a


@kernel(inline=True)
def _slew(value, target, max_step):
    """Move ``value`` toward ``target`` by at most ``max_step`` (<= 0: jump to the target)."""
    if max_step <= 0.0:
        return target
    up, down = value + max_step, value - max_step
    return up if target > up else (down if target < down else target)


@kernel(inline=True)
def _move_reference(x_ref, v_ref, target, v_max, a_max, t):
    """Move a position reference toward ``target`` with |v| <= v_max and |dv/dt| <= a_max.

    The speed aimed at is the largest that can still stop at the target,
    sqrt(2 a_max |target - x_ref|), so the reference arrives without overshoot;
    the velocity is the feed-forward of eq. (20).  Returns (x_ref, vx_ref).
    """
    gap = target - x_ref
    v_goal = _min(v_max, math.sqrt(2.0 * a_max * abs(gap)))
    if not gap > 0:
        v_goal = -v_goal
    v_new = _slew(v_ref, v_goal, a_max * t)
    x_new = x_ref + 0.5 * (v_ref + v_new) * t
    if (target - x_new) * gap <= 0.0:  # reached
        return target, 0.0
    return x_new, v_new


@kernel(inline=True)
def _stop_distance(speed, accel):
    """Distance to slew ``speed`` to 0 at ``accel`` (0 for a raw step, accel <= 0)."""
    if accel <= 0.0:
        return 0.0
    return speed * speed / (2.0 * accel)


@kernel(inline=True)
def _limit(u, limit):
    """Saturate a linear-coordinate signal to +-limit (limit <= 0: no limit)."""
    return u if limit <= 0.0 else clip_kernel(u, -limit, limit)


@kernel
def ramp_limits(gp, mass):
    """The reference accelerations the capability plan may ask for at the estimated ``mass``.

    Returns ``(a_up, a_dn, a_h)`` [m/s^2]:

    * ``a_up`` (speeding up the ascent, braking the descent): ``thrust_margin`` (0.7) of the excess
      acceleration of full thrust, eta (T0 u_max / m - g).  The other 30 % is the velocity loop's
      authority to absorb the throttle lag (tau_T = 0.5 s: the tracking error of a ramp), the
      dispersion of the true mass (2 % 1 sigma) and the drag of the ascent.
    * ``a_dn`` (slowing the ascent at the apex or the level-off, speeding up the descent): the engine
      is throttled down but kept at ``min_thrust_ratio`` (0.5) of the weight, a_dn = (1 - 0.5) g, so
      that the thrust vector keeps its attitude authority (at zero throttle the gimbal has none).
    * ``a_h`` (V_xd ramps of the horizontal flight): the tilt of the thrust, eta sqrt((T0 u_max / m)^2
      - g^2).
    Each is bounded by the scenario's ``vertical_reference_accel_mps2`` (resp.
    ``horizontal_reference_accel_mps2``) when that is above 0, and floored at ``A_FLOOR_MPS2``.

    Parameters
    ----------
    gp : numpy.ndarray, shape (N_GP,)
        The guidance's parameter vector (:data:`GUIDANCE_PARAM_FIELDS`).
    mass : float
        The estimated mass [kg].

    Returns
    -------
    a_up, a_dn, a_h : float
        [m/s^2].
    """
    g = gp[GP_GRAVITY]
    t_w = gp[GP_FULL_THRUST] / mass  # full-thrust acceleration
    a_up = gp[GP_MARGIN] * (t_w - g)
    a_dn = g * (1.0 - gp[GP_MIN_THRUST]) + 0.0 * mass
    a_h = gp[GP_MARGIN] * math.sqrt(_max(t_w * t_w - g * g, 0.0))
    cap_v, cap_h = gp[GP_V_ACCEL], gp[GP_H_ACCEL]
    if cap_v > 0.0:
        a_up, a_dn = _min(a_up, cap_v), _min(a_dn, cap_v)
    if cap_h > 0.0:
        a_h = _min(a_h, cap_h)
    return _max(a_up, A_FLOOR_MPS2), _max(a_dn, A_FLOOR_MPS2), _max(a_h, A_FLOOR_MPS2)


@kernel
def braking_profile(gp, y, vyd, a_up, lag_s):
    """The descent's velocity reference from the altitude (capability mode), negative down.

    The braking from the descent speed to V_y4 at ``a_up`` must end at y_f (``braking_altitude_m``,
    where the final V_y4 descent begins), so at altitude h above y_f the descent may be at most
    sqrt(V_y4^2 + 2 a_up h) fast.  The altitude used is the one predicted one throttle lag ahead,
    y + V_yd tau_T: the engine answers a command about tau_T late, in which time the vehicle still
    covers |V_yd| tau_T (5 m at 10 m/s; 0.5 m at V_y4, so the final descent starts 0.5 m above y_f).
    Being a function of the altitude and not of the time, the profile re-plans every tick: a
    vehicle that lags behind it meets a reference that asks for more thrust, within the authority
    kept by ``thrust_margin``.

    Parameters
    ----------
    gp : numpy.ndarray, shape (N_GP,)
        The guidance's parameter vector (:data:`GUIDANCE_PARAM_FIELDS`).
    y : float
        Altitude [m].
    vyd : float
        The current vertical velocity reference V_yd [m/s] (negative down).
    a_up : float
        The braking acceleration [m/s^2] (:func:`ramp_limits`).
    lag_s : float
        The look-ahead [s] (tau_T).

    Returns
    -------
    float
        V_yd [m/s], negative: the descent speed at most, V_y4 at y_f.
    """
    h = _max(y + vyd * lag_s - gp[GP_BRAKING_ALT], 0.0)
    v4 = gp[GP_BRAKING_SPEED]
    return -_min(math.sqrt(v4 * v4 + 2.0 * a_up * h), gp[GP_SPEED])


@kernel
def _advance_phase_capability(gp, g, x, y, vx):
    """Phase manager of the capability mode (the default): updates the state vector ``g`` in place."""
    phase = g[G_PHASE]
    a_up, a_dn, a_h = ramp_limits(gp, g[G_MASS])
    # ASCENT -> HORIZONTAL (scenario 2) or DESCENT: the V_yd -> 0 ramp at a_dn ends at y_d.
    # The vehicle follows V_yd, the planned V_yd_plan delayed by the lag filter (tau_T): the ramp of
    # V_yd_plan ends V_yd_plan^2 / (2 a_dn) higher, V_yd's tau_T V_yd later still.
    tau = gp[GP_TAU]
    r = g[G_VYD_PLAN]
    lead_a = (r * r / (2.0 * a_dn) if r > 0.0 else 0.0) + _max(g[G_VYD], 0.0) * tau
    go_a = phase == Phase.ASCENT.value and y >= gp[GP_ALTITUDE] - lead_a
    # HORIZONTAL: stop over x_d (V_xd -> 0 at a_h, started V_xd^2 / (2 a_h) + V_xd tau_x before it:
    # the vehicle is V_xd tau_x behind its reference), then DESCENT once settled.
    in_h = phase == Phase.HORIZONTAL.value
    vxd = g[G_VXD]
    lead_h = vxd * vxd / (2.0 * a_h) + vxd * HORIZONTAL_LAG_S
    stopping = g[G_STOPPING] != 0.0
    stopping = stopping or (in_h and (not stopping) and x >= gp[GP_DISTANCE] - lead_h)
    go_h = in_h and stopping and vxd <= 0.0 and abs(vx) <= gp[GP_SETTLE]
    # DESCENT -> BRAKING once the reference meets the braking profile below V; BRAKING -> TOUCHDOWN.
    prof = braking_profile(gp, y, g[G_VYD], a_up, tau)
    go_d = phase == Phase.DESCENT.value and prof > -gp[GP_SPEED] and r <= prof
    go_b = phase == Phase.BRAKING.value and y <= gp[GP_TOUCHDOWN_ALT]
    _switch_phase(gp, g, x, vx, lead_a, stopping, go_a, go_h, go_d, go_b)


@kernel
def _switch_phase(gp, g, x, vx, lead_a, stopping, go_a, go_h, go_d, go_b):
    """The phase manager's decisions (the conditions of the old phase) applied to ``g``: the altitude
    reference at the end of the ascent, the x reference where the horizontal flight settled, the stop
    flag, the new phase.
    """
    if go_a:
        g[G_Y_REF] = gp[GP_ALTITUDE] - lead_a
    if go_h:
        g[G_X_REF], g[G_VX_REF] = x, vx
    g[G_STOPPING] = 1.0 if stopping else 0.0
    if go_a:
        g[G_PHASE] = Phase.HORIZONTAL.value if gp[GP_HORIZONTAL] != 0.0 else Phase.DESCENT.value
    elif go_h:
        g[G_PHASE] = Phase.DESCENT.value
    elif go_d:
        g[G_PHASE] = Phase.BRAKING.value
    elif go_b:
        g[G_PHASE] = Phase.TOUCHDOWN.value


@kernel
def _phase_targets(gp, g, phase, descent_vy, braking_vy):
    """The phase's velocity targets (V_xd, V_yd): +V up, (V or 0 once stopping, 0) in the horizontal
    flight, the mode's descent and braking targets, -V_y4 on the ground.
    """
    if phase == Phase.HORIZONTAL.value:
        return (0.0 if g[G_STOPPING] != 0.0 else gp[GP_SPEED]), 0.0
    if phase == Phase.ASCENT.value:
        return 0.0, gp[GP_SPEED]
    if phase == Phase.DESCENT.value:
        return 0.0, descent_vy
    if phase == Phase.BRAKING.value:
        return 0.0, braking_vy
    return 0.0, -gp[GP_BRAKING_SPEED]


@kernel
def _references_capability(gp, g, y):
    """Reference shaping of the capability mode: V_xd, V_yd (planned and lag-filtered), the x, y, z
    references, in place in ``g``.
    """
    phase = g[G_PHASE]
    t = gp[GP_PERIOD]
    a_up, a_dn, a_h = ramp_limits(gp, g[G_MASS])
    tau = gp[GP_TAU]
    r = g[G_VYD_PLAN]
    prof = braking_profile(gp, y, g[G_VYD], a_up, tau)
    if phase == Phase.BRAKING.value:
        prof = _max(prof, r)  # braking never speeds the descent up
    vx_t, vy_t = _phase_targets(gp, g, phase, prof, prof)
    r_new = clip_kernel(vy_t, r - a_dn * t, r + a_up * t)
    # Throttle-lag filter: V_yd follows the plan with the engine's time constant, so the reference's
    # acceleration changes no faster than the thrust can (no jerk the actuator cannot follow).
    alpha = 1.0 - math.exp(-t / tau)
    vyd_old = g[G_VYD]
    vyd = vyd_old + alpha * (r_new - vyd_old)
    if abs(r_new - vyd) < 1e-9:
        vyd = r_new  # settled: exactly the plan (steady phases)
    _position_references(gp, g, phase, vyd_old, vyd, t)
    # The lateral target z_d: the z reference moves from the pad at the position reference's speed and
    # acceleration from lift-off on (a raw z_d step in (20) would tilt the vehicle off the pad); the
    # planner refuses a mission too short for it (ltv_gnc.planner.lateral_reference_gap).
    g[G_Z_REF], g[G_VZ_REF] = _move_reference(g[G_Z_REF], g[G_VZ_REF], gp[GP_LATERAL], gp[GP_POS_SPEED],
                                              gp[GP_POS_ACCEL], t)
    g[G_VXD] = _slew(g[G_VXD], vx_t, a_h * t)
    g[G_VYD], g[G_VYD_PLAN] = vyd, r_new


@kernel
def _position_references(gp, g, phase, vyd_old, vyd, t):
    """In the vertical phases after the ascent the x reference slews to the target; in the horizontal
    flight the altitude reference integrates V_yd (trapezoid).
    """
    if phase >= Phase.DESCENT.value:  # DESCENT, BRAKING, TOUCHDOWN
        g[G_X_REF], g[G_VX_REF] = _move_reference(g[G_X_REF], g[G_VX_REF], gp[GP_TARGET_X], gp[GP_POS_SPEED],
                                                  gp[GP_POS_ACCEL], t)
    if phase == Phase.HORIZONTAL.value:
        g[G_Y_REF] = g[G_Y_REF] + 0.5 * (vyd_old + vyd) * t


@kernel
def _advance_phase(gp, g, x, y, vx):
    """Phase manager of the paper and shaped modes, in place in ``g``."""
    phase = g[G_PHASE]
    # shaped: V_yd slewed at vertical_reference_accel_mps2 (0: raw steps); paper: raw V_yd steps
    av = gp[GP_V_ACCEL] if gp[GP_KIND] == KIND_SHAPED else 0.0
    ah = gp[GP_H_ACCEL]
    vyd, vxd = g[G_VYD], g[G_VXD]
    # ASCENT -> HORIZONTAL (scenario 2) or DESCENT, the ramp ending at y_d.
    lead_a = _stop_distance(vyd, av)
    go_a = phase == Phase.ASCENT.value and y >= gp[GP_ALTITUDE] - lead_a
    # HORIZONTAL: stop over x_d, then DESCENT once settled.
    in_h = phase == Phase.HORIZONTAL.value
    stopping = g[G_STOPPING] != 0.0
    stopping = stopping or (in_h and (not stopping) and x >= gp[GP_DISTANCE] - _stop_distance(vxd, ah))
    go_h = in_h and stopping and vxd <= 0.0 and abs(vx) <= gp[GP_SETTLE]
    # DESCENT -> BRAKING at y_f (earlier by the ramp), BRAKING -> TOUCHDOWN.
    lead_d = _stop_distance(vyd, av) - _stop_distance(gp[GP_BRAKING_SPEED], av)
    go_d = phase == Phase.DESCENT.value and y <= gp[GP_BRAKING_ALT] + lead_d
    go_b = phase == Phase.BRAKING.value and y <= gp[GP_TOUCHDOWN_ALT]
    _switch_phase(gp, g, x, vx, lead_a, stopping, go_a, go_h, go_d, go_b)


@kernel
def _references(gp, g):
    """Reference shaping of the paper and shaped modes, in place in ``g``."""
    phase = g[G_PHASE]
    t = gp[GP_PERIOD]
    av = gp[GP_V_ACCEL] if gp[GP_KIND] == KIND_SHAPED else 0.0
    ah = gp[GP_H_ACCEL]
    vx_t, vy_t = _phase_targets(gp, g, phase, -gp[GP_SPEED], -gp[GP_BRAKING_SPEED])
    a_y = ah if phase == Phase.HORIZONTAL.value else av
    vyd_old = g[G_VYD]
    vyd = _slew(vyd_old, vy_t, a_y * t)
    _position_references(gp, g, phase, vyd_old, vyd, t)
    g[G_VXD] = _slew(g[G_VXD], vx_t, ah * t)
    g[G_VYD] = vyd


@kernel
def advance_and_reference(gp, g, x, y, vx):
    """The phase manager then the reference shaping of the guidance kind of ``gp``, in place in ``g``.

    Parameters
    ----------
    gp : numpy.ndarray, shape (N_GP,)
        The guidance's parameter vector (:data:`GUIDANCE_PARAM_FIELDS`).
    g : numpy.ndarray, shape (N_GUIDANCE_STATE,)
        The guidance state vector (:data:`GUIDANCE_STATE_FIELDS`), updated in place.
    x, y : float
        The estimated position [m] (downrange, altitude).
    vx : float
        The estimated downrange velocity [m/s].
    """
    if gp[GP_KIND] == KIND_CAPABILITY:
        _advance_phase_capability(gp, g, x, y, vx)
        _references_capability(gp, g, y)
    else:
        _advance_phase(gp, g, x, y, vx)
        _references(gp, g)


@kernel
def guidance_step_of(gp, p, g, nav, out):
    """One guidance update: the state vector ``g`` is advanced in place and the command written to
    ``out`` (the fields of :class:`GuidanceOutput`).  ``nav`` is the estimate (``NAV_FIELDS``), ``p``
    the plant's parameter vector (the trim is the equilibrium of the simulated vehicle).

    Parameters
    ----------
    gp : numpy.ndarray, shape (N_GP,)
        The guidance's parameter vector (:data:`GUIDANCE_PARAM_FIELDS`).
    p : numpy.ndarray
        The plant's parameter vector (:func:`ltv_plant.dynamics.model_params`).
    g : numpy.ndarray, shape (N_GUIDANCE_STATE,)
        The guidance state vector (:data:`GUIDANCE_STATE_FIELDS`), updated in place.
    nav : numpy.ndarray, shape (13,)
        The navigation estimate (:data:`NAV_FIELDS`).
    out : numpy.ndarray, shape (N_GUIDANCE_OUT,)
        Receives the command.
    """
    x, y, z, vx, vy, vz = nav[0], nav[1], nav[2], nav[3], nav[4], nav[5]
    quat = (nav[6], nav[7], nav[8], nav[9])
    p_rate, q_rate, r_rate = nav[10], nav[11], nav[12]
    advance_and_reference(gp, g, x, y, vx)
    capability = gp[GP_KIND] == KIND_CAPABILITY
    phase = g[G_PHASE]
    horizontal = phase == Phase.HORIZONTAL.value
    vxd, vyd = g[G_VXD], g[G_VYD]
    # z reference: capability mode moves it to z_d (z_ref, vz_ref); the paper's law steps to z_d
    z_d = g[G_Z_REF] if capability else gp[GP_LATERAL]
    vz_d = g[G_VZ_REF] if capability else 0.0
    x_d = g[G_X_REF]  # 0 during the ascent (vertical above the pad), then slewed to the target

    # Base movement (40)-(42) for the reference velocity at the estimated mass.
    q3t, q4t, throttle_trim, gimbal_n_trim, pitch, converged, iterations = solve_trim_of(
        p, vxd if horizontal else 0.0, vyd, _max(y, 0.0), g[G_MASS], g[G_HAS_TRIM] != 0.0,
        g[G_TRIM_Q3], g[G_TRIM_THROTTLE], g[G_TRIM_GIMBAL_N], 1e-9, 4)
    qe = error_quaternion_of((0.0, 0.0, q3t, q4t), quat)  # eq. (17)
    if qe[3] < 0.0:  # shortest rotation
        qe = (-qe[0], -qe[1], -qe[2], -qe[3])
    a = rotation_of(quat[0], quat[1], quat[2], quat[3])  # a_ij of eq. (18)

    # Linear-coordinate signals: eq. (20) ascending/descending, eq. (21) horizontal, saturated.
    lim_v, lim_h = gp[GP_LIM_V], gp[GP_LIM_H]
    k1, k2, k3, k4, k5, k6 = gp[GP_K1], gp[GP_K2], gp[GP_K3], gp[GP_K4], gp[GP_K5], gp[GP_K6]
    k7, k8, k9, k10 = gp[GP_K7], gp[GP_K8], gp[GP_K9], gp[GP_K10]
    if horizontal:
        u_x = _limit(k9 * (vx - vxd), lim_h)
        u_y = _limit(k10 * (y - g[G_Y_REF]) + k9 * (vy - vyd), lim_h)
    else:
        u_x = _limit(k8 * (x - x_d) + k9 * (vx - g[G_VX_REF]), lim_v)
        u_y = _limit(k9 * (vy - vyd), lim_v)
    u_z = k8 * (z - z_d) + k9 * (vz - vz_d)
    u_z = _limit(u_z, lim_h) if horizontal else _limit(u_z, lim_v)
    # Axial velocity signal, eq. (19).
    u_u = k7 * ((vx - vxd) * a[0][0] + (vy - vyd) * a[0][1] + vz * a[0][2])
    # Guidance signals, eq. (18).
    u_l = -2.0 * k2 * qe[0] - k1 * p_rate
    u_m = -2.0 * k6 * qe[1] - k5 * q_rate + u_x * a[2][0] + u_y * a[2][1] + u_z * a[2][2]
    u_n = gimbal_n_trim - 2.0 * k4 * qe[2] - k3 * r_rate - u_x * a[1][0] - u_y * a[1][1] - u_z * a[1][2]
    u_t = throttle_trim - u_u - u_x * a[0][0] - u_y * a[0][1] - u_z * a[0][2]

    throttle_cmd = clip_kernel(u_t, gp[GP_T_MIN], gp[GP_T_MAX])
    throttle_out = u_t if gp[GP_LAG_UNCLIPPED] != 0.0 else throttle_cmd  # paper actuator: the raw u_T
    gmax = gp[GP_GIMBAL_MAX]
    # Mass estimate: integrate eq. (7) with the commanded throttle (the GNC's own model).
    g[G_MASS] = _max(gp[GP_M_DRY], g[G_MASS] - gp[GP_MDOT] * throttle_cmd * gp[GP_PERIOD])
    g[G_LAST_THROTTLE] = throttle_cmd
    g[G_HAS_TRIM], g[G_TRIM_Q3], g[G_TRIM_Q4], g[G_TRIM_THROTTLE] = 1.0, q3t, q4t, throttle_trim
    g[G_TRIM_GIMBAL_N], g[G_TRIM_PITCH] = gimbal_n_trim, pitch
    g[G_TRIM_CONVERGED], g[G_TRIM_ITERATIONS] = 1.0 if converged else 0.0, iterations
    out[0], out[1], out[2], out[3] = throttle_out, clip_kernel(u_n, -gmax, gmax), clip_kernel(u_m, -gmax, gmax), u_l
    out[4], out[5], out[6], out[7], out[8], out[9] = phase, vxd, vyd, pitch, throttle_trim, gimbal_n_trim


@kernel
def guidance_step_members(gps, ps, gs, navs, outs):
    """:func:`guidance_step_of` for every member (row) of the batch (the rows borrowed: no reference
    counts, :func:`ltv_plant.jit.borrowed`).

    Parameters
    ----------
    gps : numpy.ndarray, shape (N, N_GP)
        The members' guidance parameters.
    ps : numpy.ndarray, shape (N, N_P)
        The members' plant parameters.
    gs : numpy.ndarray, shape (N, N_GUIDANCE_STATE)
        The members' guidance states, updated in place.
    navs : numpy.ndarray, shape (N, 13)
        The members' navigation estimates.
    outs : numpy.ndarray, shape (N, N_GUIDANCE_OUT)
        Receive the commands.
    """
    gps, ps, gs, navs, outs = borrowed(gps), borrowed(ps), borrowed(gs), borrowed(navs), borrowed(outs)
    for j in range(gs.shape[0]):
        guidance_step_of(gps[j], ps[j], gs[j], navs[j], outs[j])
