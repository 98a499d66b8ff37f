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

from ltv_plant.dynamics import Controls, PlantModel, loads
from ltv_plant.ops import ARRAY, SCALAR


class Trim(NamedTuple):
    q3: float
    q4: float
    throttle: float  # delta_T = u_T0
    gimbal_n_rad: float  # delta_n = u_n0
    pitch_rad: float
    converged: bool
    iterations: int


def _state(vx, vy, altitude, mass, q3, throttle, gimbal_n, ops=SCALAR):
    q4 = ops.sqrt(ops.maximum(0.0, 1.0 - q3 * q3))
    return (0.0, altitude, 0.0, vx, vy, 0.0, 0.0, 0.0, q3, q4, 0.0, 0.0, 0.0, mass, throttle, gimbal_n, 0.0)


def _ops_of(*values):
    return ARRAY if any(isinstance(v, np.ndarray) and v.ndim > 0 for v in values) else SCALAR


def _residual(model: PlantModel, vx, vy, altitude, mass, unknowns, wind, ops):
    q3, xt, yt = unknowns
    t0 = model.vehicle.thrust_max_n
    throttle = ops.sqrt(xt * xt + yt * yt) / t0  # eq. (42)
    gimbal_n = -ops.atan2(yt, xt)
    s = _state(vx, vy, altitude, mass, q3, throttle, gimbal_n, ops)
    u = Controls(throttle, gimbal_n, 0.0, 0.0, *wind)
    _, _, moment, _, acc, inertia, _, _ = loads(s, u, model, ops)
    return acc[0], acc[1], moment[2] / inertia[2]


def residual(model: PlantModel, vx, vy, altitude, mass, unknowns, wind=(0.0, 0.0, 0.0)):
    """Residual of eqs. (40)-(41) for unknowns (q3, X^T, Y^T), scaled to accelerations."""
    ops = _ops_of(vx, vy, altitude, mass, *unknowns)
    return np.array(_residual(model, vx, vy, altitude, mass, tuple(unknowns), wind, ops))


def _solve3(cols, b, ops=SCALAR):
    """Solve A x = b for a 3x3 A given by its columns (Cramer's rule; floats or (N,) arrays).

    A singular A (det = 0: no thrust, the GNC's mass estimate at the dry mass) gives x = 0,
    i.e. the Newton iteration holds its guess instead of failing."""
    (a00, a10, a20), (a01, a11, a21), (a02, a12, a22) = cols
    b0, b1, b2 = b
    m0 = a11 * a22 - a12 * a21
    m1 = a10 * a22 - a12 * a20
    m2 = a10 * a21 - a11 * a20
    det = a00 * m0 - a01 * m1 + a02 * m2
    regular = det != 0.0
    d = ops.where(regular, det, 1.0)
    x0 = (b0 * m0 - a01 * (b1 * a22 - a12 * b2) + a02 * (b1 * a21 - a11 * b2)) / d
    x1 = (a00 * (b1 * a22 - a12 * b2) - b0 * m1 + a02 * (a10 * b2 - b1 * a20)) / d
    x2 = (a00 * (a11 * b2 - b1 * a21) - a01 * (a10 * b2 - b1 * a20) + b0 * m2) / d
    return ops.where(regular, x0, 0.0), ops.where(regular, x1, 0.0), ops.where(regular, x2, 0.0)


_FD_SCALE = (1e-6, 1e-3, 1e-3)


def solve_trim(model: PlantModel, vx, vy, altitude, mass, guess: Trim | None = None, tol: float = 1e-10,
               max_iter: int = 30) -> Trim:
    """Newton solution of (40)-(41) for flight at (vx, vy) [m/s] at ``altitude`` with ``mass``.

    Works on floats and, for the batch engine, on (N,) arrays (one trim per member;
    ``guess`` then a Trim of arrays): each member iterates until its own residual is
    below ``tol`` and is then held, so it gets the bits of a scalar solve.  The 3x3
    Newton step is solved by Cramer's rule (same arithmetic on floats and arrays).
    """
    g = model.gravity_mps2
    ops = _ops_of(vx, vy, altitude, mass, *(() if guess is None else (guess.q3, guess.throttle)))
    if guess is None:
        z = (math.sqrt(0.5) + 0.0 * mass, mass * g, 0.0 * mass)
    else:
        th = guess.throttle * model.vehicle.thrust_max_n
        z = (guess.q3, th * ops.cos(guess.gimbal_n_rad), -th * ops.sin(guess.gimbal_n_rad))
    wind = (0.0, 0.0, 0.0)
    done = False if not ops.is_batch else np.zeros(np.shape(z[0]), dtype=bool)
    iterations = max_iter
    for it in range(1, max_iter + 1):
        f = _residual(model, vx, vy, altitude, mass, z, wind, ops)
        conv = ops.maximum(ops.maximum(ops.fabs(f[0]), ops.fabs(f[1])), ops.fabs(f[2])) < tol
        iterations = ops.where(ops.land(conv, ops.lnot(done)), it, iterations)
        done = ops.lor(done, conv)
        if ops.all(done):
            break
        cols = []
        for j in range(3):
            dz = _FD_SCALE[j] * ops.maximum(1.0, ops.fabs(z[j]))
            zj = tuple(z[k] + dz if k == j else z[k] for k in range(3))
            fj = _residual(model, vx, vy, altitude, mass, zj, wind, ops)
            cols.append(tuple((fj[i] - f[i]) / dz for i in range(3)))
        step = _solve3(cols, f, ops)
        z = tuple(ops.where(done, z[i], z[i] - step[i]) for i in range(3))
    q3, xt, yt = z
    q4 = ops.sqrt(ops.maximum(0.0, 1.0 - q3 * q3))
    throttle = ops.sqrt(xt * xt + yt * yt) / model.vehicle.thrust_max_n
    gimbal_n = -ops.atan2(yt, xt)
    return Trim(q3, q4, throttle, gimbal_n, 2.0 * ops.atan2(q3, q4), done, iterations)


def horizontal_pitch_closed_form(model: PlantModel, speed: float, altitude: float, mass: float) -> float:
    """MODEL_NOTES check for horizontal flight: tan(theta) = x_T G / (D (x_T - x_F)).

    Obtained from (40)-(41) with the drag D along -X0: the pitch moment balance
    x_T Y^T + x_F Y^A = 0 and the two force balances."""
    from ltv_plant.aero import sphere_cd
    from ltv_plant.atmosphere import density_viscosity
    from ltv_plant.vehicle import mass_properties

    veh = model.vehicle
    rho, mu = density_viscosity(altitude)
    cd = veh.cd_scale * sphere_cd(rho * speed * veh.diameter_m / mu)
    drag = 0.5 * rho * veh.reference_area_m2 * cd * speed * speed
    xcm = mass_properties(veh, mass, SCALAR)[0]
    x_t = xcm - veh.reference_length_m
    return math.atan(x_t * mass * model.gravity_mps2 / (drag * (x_t - veh.focus_offset_m)))
