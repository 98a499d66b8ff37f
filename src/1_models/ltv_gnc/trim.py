"""Base movement (paper section 3, eqs. (40)-(42)).

Solves the equilibrium of the longitudinal plane for a prescribed velocity
(V_x, V_y) at an altitude and mass: the unknowns are q3 (q1 = q2 = 0, eq. (36))
and the body-frame thrust components X^T, Y^T; the equations are the force
balance (40) and the pitch-moment balance (41).  The equilibrium commands
follow from (42): delta_T = |(X^T, Y^T)| / T0, delta_n = -atan(Y^T / X^T).
The solver is Newton's method with a finite-difference Jacobian, as the paper
proposes; the residual uses the plant's own force and moment functions so that
the trim is the equilibrium of the simulated vehicle.
"""
from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np

from ltv_plant.dynamics import (
    GIMBAL_N,
    L_ACCEL_X,
    L_ACCEL_Y,
    L_INERTIA_C,
    L_MOMENT_N,
    N_STATE,
    P_GRAVITY,
    P_T0,
    Q3,
    Q4,
    THROTTLE,
    U_GIMBAL_N,
    U_THROTTLE,
    U_WIND_X,
    U_WIND_Y,
    U_WIND_Z,
    VX,
    VY,
    PlantModel,
    Y,
    drag_factor,
    loads_at,
    member_params,
    model_params,
    unfaulted_inputs,
)
from ltv_plant.jit import kernel


class Trim(NamedTuple):
    """The equilibrium: attitude (q3, q4), throttle delta_T, gimbal delta_n [rad], pitch theta [rad],
    and whether Newton's iteration converged, after how many iterations.
    """

    q3: float
    q4: float
    throttle: float  # delta_T = u_T0
    gimbal_n_rad: float  # delta_n = u_n0
    pitch_rad: float
    converged: bool
    iterations: int


@kernel(inline=True)
def _residual_of(p, s, u, k_drag, vx, vy, altitude, mass, q3, xt, yt):
    """Residual of eqs. (40)-(41) at unknowns (q3, X^T, Y^T): (ax, ay, N/C) of the plant's loads.

    ``s`` and ``u`` are the state and input vectors to fill (zeros but the entries set here, and
    the wind in ``u``: :func:`_trim_vectors`); ``k_drag`` the drag factor of the plant at this
    altitude and air velocity (:func:`ltv_plant.dynamics.drag_factor`: the same for every unknown).
    """
    throttle = math.sqrt(xt * xt + yt * yt) / p[P_T0]  # eq. (42)
    gimbal_n = -math.atan2(yt, xt)
    s[Y], s[VX], s[VY], s[Q3], s[Q4] = altitude, vx, vy, q3, math.sqrt(max(0.0, 1.0 - q3 * q3))
    s[THROTTLE], s[GIMBAL_N] = throttle, gimbal_n
    u[U_THROTTLE], u[U_GIMBAL_N] = throttle, gimbal_n
    ld = loads_at(s, u, p, mass, k_drag)
    return ld[L_ACCEL_X], ld[L_ACCEL_Y], ld[L_MOMENT_N] / ld[L_INERTIA_C]


@kernel(inline=True)
def _trim_vectors(p, wind_x, wind_y, wind_z):
    """The state and input vectors of :func:`_residual_of` (state on the trim plane, no faults)."""
    return np.zeros(N_STATE), unfaulted_inputs(p, 0.0, 0.0, 0.0, 0.0, wind_x, wind_y, wind_z)


def residual(model: PlantModel, vx, vy, altitude, mass, unknowns, wind=(0.0, 0.0, 0.0)):
    """Residual of eqs. (40)-(41) for unknowns (q3, X^T, Y^T), scaled to accelerations.

    Parameters
    ----------
    model : PlantModel
        The plant's model (vehicle, actuators, gravity).
    vx, vy : float
        The prescribed velocity in the local frame [m/s].
    altitude : float
        Altitude y [m].
    mass : float
        Vehicle mass [kg].
    unknowns : sequence of 3 float
        (q3, X^T [N], Y^T [N]).
    wind : sequence of 3 float
        The wind velocity in the local frame [m/s].

    Returns
    -------
    numpy.ndarray, shape (3,)
        (a_x [m/s^2], a_y [m/s^2], N / C [rad/s^2]): zero at the equilibrium.
    """
    q3, xt, yt = (float(v) for v in unknowns)
    p = model_params(model)
    s, u = _trim_vectors(p, *map(float, wind))
    k_drag = drag_factor(p, float(altitude), float(vx) - u[U_WIND_X], float(vy) - u[U_WIND_Y], 0.0 - u[U_WIND_Z])
    return np.array(_residual_of(p, s, u, k_drag, float(vx), float(vy), float(altitude), float(mass), q3, xt, yt))


@kernel(inline=True)
def _solve3(a00, a10, a20, a01, a11, a21, a02, a12, a22, b0, b1, b2):
    """Solve A x = b for a 3x3 A given by its columns (Cramer's rule).

    A singular A (det = 0: no thrust, the GNC's mass estimate at the dry mass) gives x = 0,
    i.e. the Newton iteration holds its guess instead of failing.
    """
    m0 = a11 * a22 - a12 * a21
    m1 = a10 * a22 - a12 * a20
    m2 = a10 * a21 - a11 * a20
    det = a00 * m0 - a01 * m1 + a02 * m2
    if det == 0.0:
        return 0.0, 0.0, 0.0
    x0 = (b0 * m0 - a01 * (b1 * a22 - a12 * b2) + a02 * (b1 * a21 - a11 * b2)) / det
    x1 = (a00 * (b1 * a22 - a12 * b2) - b0 * m1 + a02 * (a10 * b2 - b1 * a20)) / det
    x2 = (a00 * (a11 * b2 - b1 * a21) - a01 * (a10 * b2 - b1 * a20) + b0 * m2) / det
    return x0, x1, x2


FD_SCALE = (1e-6, 1e-3, 1e-3)
"""Relative finite-difference steps of the Jacobian columns (q3, X^T, Y^T)."""


@kernel
def solve_trim_of(p, vx, vy, altitude, mass, has_guess, guess_q3, guess_throttle, guess_gimbal_n, tol, max_iter):
    """Newton solution of (40)-(41) with a finite-difference Jacobian (compiled; see :func:`solve_trim`).

    Parameters
    ----------
    p : numpy.ndarray
        The plant's parameter vector (:func:`ltv_plant.dynamics.model_params`).
    vx, vy : float
        The prescribed velocity in the local frame [m/s].
    altitude : float
        Altitude y [m].
    mass : float
        Vehicle mass [kg].
    has_guess : bool
        Whether to start from the guess (else from pitch 90 deg and thrust m g).
    guess_q3, guess_throttle, guess_gimbal_n : float
        The starting point (q3, delta_T, delta_n [rad]) when ``has_guess``.
    tol : float
        Convergence when the largest residual is below it [m/s^2, rad/s^2].
    max_iter : int
        Most Newton iterations.

    Returns
    -------
    tuple
        (q3, q4, throttle, gimbal_n [rad], pitch [rad], converged, iterations), the fields of
        :class:`Trim`.
    """
    # the unknowns z = (q3, X^T, Y^T) and the Jacobian's columns a_0, a_1, a_2 are scalars (no arrays to
    # allocate per solve)
    if has_guess:
        th = guess_throttle * p[P_T0]
        z0, z1, z2 = guess_q3, th * math.cos(guess_gimbal_n), -th * math.sin(guess_gimbal_n)
    else:
        z0, z1, z2 = math.sqrt(0.5) + 0.0 * mass, mass * p[P_GRAVITY], 0.0 * mass
    done = False
    iterations = max_iter
    a00 = a10 = a20 = a01 = a11 = a21 = a02 = a12 = a22 = 0.0
    s, u = _trim_vectors(p, 0.0, 0.0, 0.0)
    k_drag = drag_factor(p, altitude, vx, vy, 0.0)  # no wind: the air velocity is (vx, vy, 0)
    for it in range(1, max_iter + 1):
        f0, f1, f2 = _residual_of(p, s, u, k_drag, vx, vy, altitude, mass, z0, z1, z2)
        if max(max(abs(f0), abs(f1)), abs(f2)) < tol:
            iterations = it
            done = True
            break
        for j in range(3):
            dz = FD_SCALE[j] * max(1.0, abs(z0 if j == 0 else (z1 if j == 1 else z2)))
            g0, g1, g2 = _residual_of(p, s, u, k_drag, vx, vy, altitude, mass, z0 + dz if j == 0 else z0,
                                      z1 + dz if j == 1 else z1, z2 + dz if j == 2 else z2)
            c0, c1, c2 = (g0 - f0) / dz, (g1 - f1) / dz, (g2 - f2) / dz
            if j == 0:
                a00, a10, a20 = c0, c1, c2
            elif j == 1:
                a01, a11, a21 = c0, c1, c2
            else:
                a02, a12, a22 = c0, c1, c2
        s0, s1, s2 = _solve3(a00, a10, a20, a01, a11, a21, a02, a12, a22, f0, f1, f2)
        z0, z1, z2 = z0 - s0, z1 - s1, z2 - s2
    q3, xt, yt = z0, z1, z2
    q4 = math.sqrt(max(0.0, 1.0 - q3 * q3))
    throttle = math.sqrt(xt * xt + yt * yt) / p[P_T0]
    gimbal_n = -math.atan2(yt, xt)
    return q3, q4, throttle, gimbal_n, 2.0 * math.atan2(q3, q4), done, iterations


@kernel
def _solve_trim_members(ps, vx, vy, altitude, mass, has_guess, guess_q3, guess_throttle, guess_gimbal_n, tol,
                        max_iter, out):
    """The solves of the members, row i of ``out`` the i-th field of :class:`Trim` (converged 1.0/0.0)."""
    for j in range(vx.shape[0]):
        r = solve_trim_of(ps[j], vx[j], vy[j], altitude[j], mass[j], has_guess, guess_q3[j],
                          guess_throttle[j], guess_gimbal_n[j], tol, max_iter)
        out[0, j], out[1, j], out[2, j], out[3, j], out[4, j] = r[0], r[1], r[2], r[3], r[4]
        out[5, j], out[6, j] = 1.0 if r[5] else 0.0, r[6]


def solve_trim(model: PlantModel, vx, vy, altitude, mass, guess: Trim | None = None, tol: float = 1e-10,
               max_iter: int = 30) -> Trim:
    """Newton solution of (40)-(41) for flight at (vx, vy) [m/s] at ``altitude`` with ``mass``.

    Works on floats and, for the batch engine, on (N,) arrays (one trim per member; ``guess``
    then a Trim of arrays): each member runs the compiled scalar solve (:func:`solve_trim_of`),
    so it gets the bits of a single run.  The 3x3 Newton step is solved by Cramer's rule.

    Parameters
    ----------
    model : PlantModel
        The plant's model (vehicle, actuators, gravity); array vehicle numbers give a batch.
    vx, vy : float or numpy.ndarray
        The prescribed velocity in the local frame [m/s] (floats or (N,) arrays).
    altitude : float or numpy.ndarray
        Altitude y [m].
    mass : float or numpy.ndarray
        Vehicle mass [kg].
    guess : Trim or None
        The starting point (the previous trim), else pitch 90 deg and thrust m g.
    tol : float
        Convergence when the largest residual is below it [m/s^2, rad/s^2].
    max_iter : int
        Most Newton iterations.

    Returns
    -------
    Trim
        Floats, or (N,) arrays in a batch.
    """
    p = model_params(model)
    values = (vx, vy, altitude, mass) + (() if guess is None else (guess.q3, guess.throttle, guess.gimbal_n_rad))
    n = None
    for v in values:
        if type(v) is not float and isinstance(v, np.ndarray) and v.ndim > 0:
            n = v.size
    if n is None and p.ndim == 1:
        g = (0.0, 0.0, 0.0) if guess is None else (float(guess.q3), float(guess.throttle), float(guess.gimbal_n_rad))
        q3, q4, th, gn, pitch, done, its = solve_trim_of(p, float(vx), float(vy), float(altitude), float(mass),
                                                         guess is not None, *g, float(tol), int(max_iter))
        return Trim(q3, q4, th, gn, pitch, done, its)
    n = n if n is not None else p.shape[1]
    ps = member_params(model, n)
    arr = [np.ascontiguousarray(np.broadcast_to(np.asarray(v, dtype=float), (n,))) for v in values[:4]]
    if guess is None:
        g = [np.zeros(n)] * 3
    else:
        g = [np.ascontiguousarray(np.broadcast_to(np.asarray(v, dtype=float), (n,))) for v in values[4:]]
    out = np.empty((len(Trim._fields), n))
    _solve_trim_members(ps, *arr, guess is not None, *g, float(tol), int(max_iter), out)
    trim = Trim._make(out)  # the kernel's rows: one per field of Trim, in its order
    return trim._replace(converged=trim.converged != 0.0, iterations=trim.iterations.astype(np.int64))


def horizontal_pitch_closed_form(model: PlantModel, speed: float, altitude: float, mass: float) -> float:
    """MODEL_NOTES check for horizontal flight: tan(theta) = x_T G / (D (x_T - x_F)).

    Obtained from (40)-(41) with the drag D along -X0: the pitch moment balance
    x_T Y^T + x_F Y^A = 0 and the two force balances.

    Parameters
    ----------
    model : PlantModel
        The plant's model.
    speed : float
        Horizontal speed V_x [m/s].
    altitude : float
        Altitude y [m].
    mass : float
        Vehicle mass [kg].

    Returns
    -------
    float
        theta [rad].
    """
    from ltv_plant.aero import sphere_cd
    from ltv_plant.atmosphere import density_viscosity
    from ltv_plant.dynamics import mass_properties

    veh = model.vehicle
    rho, mu = density_viscosity(float(altitude))
    cd = veh.cd_scale * sphere_cd(rho * speed * veh.diameter_m / mu)
    drag = 0.5 * rho * veh.reference_area_m2 * cd * speed * speed
    xcm = mass_properties(model_params(model), float(mass))[0]
    x_t = xcm - veh.reference_length_m
    return math.atan(x_t * mass * model.gravity_mps2 / (drag * (x_t - veh.focus_offset_m)))
