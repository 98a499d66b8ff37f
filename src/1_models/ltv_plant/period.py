"""One plant period, compiled (:func:`ltv_plant.jit.kernel`): ``substeps`` RK4 steps of
:mod:`ltv_plant.motion` with the inputs held, the pad, the burnout split and the touchdown of
:mod:`ltv_plant.plant`; the plant output; both over the members (rows) of a batch.

:mod:`ltv_plant.dynamics` re-exports the kernels and describes the model.
"""
from __future__ import annotations

import math

import numpy as np

from .jit import borrowed, keep_alive, kernel
from .layout import (
    L_ACCEL_X,
    L_ACCEL_Y,
    L_ACCEL_Z,
    L_FORCE_X,
    L_FORCE_Y,
    L_FORCE_Z,
    L_THRUST,
    MASS,
    N_INPUT,
    N_OUTPUT,
    N_STATE,
    P_M_DRY,
    P_M_ON,
    Q1,
    Q2,
    Q3,
    Q4,
    RATE_P,
    RATE_Q,
    RATE_R,
    VX,
    VY,
    VZ,
    X,
    Y,
)
from .motion import derivatives_of, loads_of, rk4_into, unfaulted_inputs, unfaulted_inputs_into
from .quaternion import rotation_of


@kernel
def _hermite(y0, v0, y1, v1, h, s):
    s2, s3 = s * s, s * s * s
    return (2 * s3 - 3 * s2 + 1) * y0 + (s3 - 2 * s2 + s) * h * v0 + (-2 * s3 + 3 * s2) * y1 + (s3 - s2) * h * v1


@kernel
def hermite_root(y0, v0, y1, v1, h):
    """Fraction s in [0, 1] of the step where the cubic Hermite interpolant of y crosses 0 (bisection).

    Parameters
    ----------
    y0, v0 : float
        y [m] and dy/dt [m/s] at the start of the step.
    y1, v1 : float
        y [m] and dy/dt [m/s] at the end of the step.
    h : float
        The step [s].

    Returns
    -------
    float
        s.
    """
    lo, hi = 0.0, 1.0
    for _ in range(60):
        mid = 0.5 * (lo + hi)
        if _hermite(y0, v0, y1, v1, h, mid) > 0.0:
            lo = mid
        else:
            hi = mid
    return 0.5 * (lo + hi)


@kernel
def _interpolate(x0, x1, s, h):
    """State at fraction s of a step: Hermite for positions (with velocities as slopes), linear otherwise."""
    out = x0 + s * (x1 - x0)
    for pos in range(3):
        out[X + pos] = _hermite(x0[X + pos], x0[VX + pos], x1[X + pos], x1[VX + pos], h, s)
    out[Y] = 0.0
    return out


@kernel
def period_step(x, on_pad, armed, fuel_out, t, u, p, period, substeps, arm_altitude):
    """One plant period from time ``t``: ``substeps`` RK4 steps with the inputs ``u`` held, with the
    pad, the burnout split and the touchdown of :mod:`ltv_plant.plant`.

    Parameters
    ----------
    x : numpy.ndarray, shape (N_STATE,)
        The state at ``t`` (not modified).
    on_pad, armed : bool
        Whether the vehicle rests on the pad; whether a touchdown counts (it has risen above
        ``arm_altitude``).
    fuel_out : float
        The burnout time [s], NaN while propellant remains.
    t : float
        Time at the start of the period [s].
    u : numpy.ndarray, shape (N_INPUT,)
        The input vector (:data:`INPUT_FIELDS`).
    p : numpy.ndarray, shape (N_PARAM,)
        The plant's parameter vector (:func:`model_params`).
    period : float
        The plant period [s].
    substeps : int
        RK4 steps per period.
    arm_altitude : float
        The altitude that arms the touchdown [m].

    Returns
    -------
    tuple
        (x, on_pad, armed, landed, fuel_out_time, t_end): a landed vehicle's x is the touchdown
        state and t_end the touchdown instant.
    """
    x_end = x.copy()
    on_pad, armed, landed, fuel_out, t_end = period_step_into(
        x_end, np.empty(N_STATE), np.empty((5, N_STATE)), on_pad, armed, fuel_out, t, u, p, period, substeps,
        arm_altitude)
    return x_end, on_pad, armed, landed, fuel_out, t_end


@kernel
def period_step_into(x, scratch, work, on_pad, armed, fuel_out, t, u, p, period, substeps, arm_altitude):
    """:func:`period_step` in place: the state ``x`` becomes the state at the end of the period (the
    touchdown state of a landed vehicle); ``scratch`` (N_STATE) and ``work`` (5, N_STATE) are scratch
    arrays.

    Parameters
    ----------
    x : numpy.ndarray, shape (N_STATE,)
        The state at ``t``, updated in place.
    scratch : numpy.ndarray, shape (N_STATE,)
        Scratch.
    work : numpy.ndarray, shape (5, N_STATE)
        Scratch.
    on_pad, armed : bool
        Whether the vehicle rests on the pad; whether a touchdown counts (it has risen above
        ``arm_altitude``).
    fuel_out : float
        The burnout time [s], NaN while propellant remains.
    t : float
        Time at the start of the period [s].
    u : numpy.ndarray, shape (N_INPUT,)
        The input vector (:data:`INPUT_FIELDS`).
    p : numpy.ndarray, shape (N_PARAM,)
        The plant's parameter vector (:func:`model_params`).
    period : float
        The plant period [s].
    substeps : int
        RK4 steps per period.
    arm_altitude : float
        The altitude that arms the touchdown [m].

    Returns
    -------
    tuple
        (on_pad, armed, landed, fuel_out_time, t_end).
    """
    h = period / substeps
    tk = t
    m_dry = p[P_M_DRY]
    cur, nxt = x, scratch  # the substeps alternate between the two arrays
    for _ in range(substeps):
        if on_pad:
            on_pad = not (loads_of(cur, u, p)[L_ACCEL_Y] > 0.0)  # lifts off when the net vertical force would lift it
        free = 0.0 if on_pad else 1.0
        rk4_into(nxt, work, cur, u, p, free, -math.inf, h)
        if cur[MASS] > m_dry and m_dry >= nxt[MASS]:
            # Burnout inside this step: the thrust switches off at mass = dry, a discontinuity
            # that RK4 stages cannot straddle (they would burn up to ~mdot*h more propellant
            # than was loaded, and date the burnout to the end of the step).  Split the step
            # at the cut-off instant extrapolated from the mass flow at the start of the step
            # (exact at constant throttle): burn up to it (every stage burning, even the last
            # one that lands on the dry mass), set the mass to dry, coast the rest of the step.
            mdot = -derivatives_of(cur, u, p, free, -math.inf)[MASS]
            frac = min(1.0, (cur[MASS] - m_dry) / (mdot * h)) if mdot > 0.0 else 1.0
            x_b = rk4_into(np.empty(N_STATE), work, cur, u, p, free, p[P_M_ON], frac * h)
            x_b[MASS] = m_dry
            rk4_into(nxt, work, x_b, u, p, free, -math.inf, (1.0 - frac) * h)
            if math.isnan(fuel_out):
                fuel_out = tk + frac * h
        if math.isnan(fuel_out) and nxt[MASS] <= m_dry:
            fuel_out = tk + h
        if nxt[Y] <= 0.0:
            if armed:  # touchdown: the crossing on the cubic Hermite interpolant of y(t)
                frac = hermite_root(cur[Y], cur[VY], nxt[Y], nxt[VY], h)
                x_td = _interpolate(cur, nxt, frac, h)
                for i in range(N_STATE):
                    x[i] = x_td[i]
                return False, True, True, fuel_out, tk + frac * h
            for i in (Y, VX, VY, VZ, RATE_P, RATE_Q, RATE_R):  # sank back onto the pad before arming
                nxt[i] = 0.0
            on_pad = True
        armed = armed or nxt[Y] > arm_altitude
        cur, nxt = nxt, cur
        tk = tk + h
    if substeps % 2 == 1:  # the last substep ended in the scratch array
        for i in range(N_STATE):
            x[i] = cur[i]
    return on_pad, armed, False, fuel_out, t + period


@kernel
def output_of(x, stopped, u, p):
    """The plant output at state ``x``, the flat tuple of ``OUTPUT_FIELDS``: specific force (body),
    local acceleration (zero when ``stopped``: landed or on the pad), thrust.

    Parameters
    ----------
    x : numpy.ndarray, shape (N_STATE,)
        The state.
    stopped : bool
        Landed or on the pad.
    u : numpy.ndarray, shape (N_INPUT,)
        The input vector (:data:`INPUT_FIELDS`).
    p : numpy.ndarray, shape (N_PARAM,)
        The plant's parameter vector (:func:`model_params`).

    Returns
    -------
    tuple of 7 float
        fx, fy, fz [m/s^2] (body), ax, ay, az [m/s^2] (local), thrust [N].
    """
    ld = loads_of(x, u, p)
    fx, fy, fz, thrust = ld[L_FORCE_X], ld[L_FORCE_Y], ld[L_FORCE_Z], ld[L_THRUST]
    ax, ay, az = ld[L_ACCEL_X], ld[L_ACCEL_Y], ld[L_ACCEL_Z]
    if stopped:
        if ay <= 0.0:  # held by the ground: its reaction cancels the acceleration, and an accelerometer senses it
            a_i = rotation_of(x[Q1], x[Q2], x[Q3], x[Q4])  # eq. (3): body = A_I local
            fx = fx - (a_i[0][0] * ax + a_i[0][1] * ay + a_i[0][2] * az)
            fy = fy - (a_i[1][0] * ax + a_i[1][1] * ay + a_i[1][2] * az)
            fz = fz - (a_i[2][0] * ax + a_i[2][1] * ay + a_i[2][2] * az)
        return fx, fy, fz, 0.0 * ax, 0.0 * ay, 0.0 * az, thrust
    return fx, fy, fz, ax, ay, az, thrust


@kernel
def period_step_members(xs, on_pad, armed, landed, fuel_out, t_state, t, cs, ps, period, substeps, arm_altitude,
                        outputs):
    """:func:`period_step` and :func:`output_of` for each member (row) of a batch, in place.

    ``xs`` (N, N_STATE) states, ``cs`` (N, N_CONTROLS) controls, ``ps`` (N, N_PARAM) parameters, one
    C-contiguous row per member; a member already landed keeps its state (its time advances by a
    period).  ``outputs`` (N, N_OUTPUT) receives :func:`output_of` at the new states.

    Parameters
    ----------
    xs : numpy.ndarray, shape (N, N_STATE)
        The members' states.
    on_pad, armed, landed : numpy.ndarray of bool, shape (N,)
        The members' flags, updated in place.
    fuel_out : numpy.ndarray, shape (N,)
        The members' burnout times [s] (NaN while propellant remains).
    t_state : numpy.ndarray, shape (N,)
        The members' times [s] (the touchdown instant of a member that lands in the period).
    t : float
        Time at the start of the period [s].
    cs : numpy.ndarray, shape (N, N_CONTROLS)
        The members' controls (the first :data:`INPUT_FIELDS`).
    ps : numpy.ndarray, shape (N, N_PARAM)
        The members' parameters (:func:`member_params`).
    period : float
        The plant period [s].
    substeps : int
        RK4 steps per period.
    arm_altitude : float
        The altitude that arms the touchdown [m].
    outputs : numpy.ndarray, shape (N, N_OUTPUT)
        Receives the outputs.
    """
    u_owned, scratch_owned, work_owned = np.empty(N_INPUT), np.empty(N_STATE), np.empty((5, N_STATE))
    # scratch shared by the members (no allocation per member); borrowed (no reference counts,
    # ltv_plant.jit.borrowed) like the arguments, the owned arrays kept until the loop ends
    u, scratch, work = borrowed(u_owned), borrowed(scratch_owned), borrowed(work_owned)
    xs, on_pad, armed, landed = borrowed(xs), borrowed(on_pad), borrowed(armed), borrowed(landed)
    fuel_out, t_state = borrowed(fuel_out), borrowed(t_state)
    cs, ps, outputs = borrowed(cs), borrowed(ps), borrowed(outputs)
    for j in range(xs.shape[0]):
        p = ps[j]
        c = cs[j]
        unfaulted_inputs_into(u, p, c[0], c[1], c[2], c[3], c[4], c[5], c[6])
        if landed[j]:
            t_state[j] = t_state[j] + period
        else:
            on_pad[j], armed[j], landed[j], fuel_out[j], t_state[j] = period_step_into(
                xs[j], scratch, work, on_pad[j], armed[j], fuel_out[j], t, u, p, period, substeps, arm_altitude)
        o = output_of(xs[j], landed[j] or on_pad[j], u, p)
        for i in range(N_OUTPUT):
            outputs[j, i] = o[i]
    keep_alive(u_owned, scratch_owned, work_owned)


@kernel
def output_members(xs, stopped, cs, ps, outputs):
    """:func:`output_of` for each member (row) of a batch (arguments as :func:`period_step_members`).

    Parameters
    ----------
    xs : numpy.ndarray, shape (N, N_STATE)
        The members' states.
    stopped : numpy.ndarray of bool, shape (N,)
        Landed or on the pad.
    cs : numpy.ndarray, shape (N, N_CONTROLS)
        The members' controls (the first :data:`INPUT_FIELDS`).
    ps : numpy.ndarray, shape (N, N_PARAM)
        The members' parameters (:func:`member_params`).
    outputs : numpy.ndarray, shape (N, N_OUTPUT)
        Receives the outputs.
    """
    xs, stopped, cs, ps, outputs = borrowed(xs), borrowed(stopped), borrowed(cs), borrowed(ps), borrowed(outputs)
    for j in range(xs.shape[0]):
        c = cs[j]
        o = output_of(xs[j], stopped[j], unfaulted_inputs(ps[j], c[0], c[1], c[2], c[3], c[4], c[5], c[6]), ps[j])
        for i in range(N_OUTPUT):
            outputs[j, i] = o[i]
