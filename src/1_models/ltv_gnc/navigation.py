"""Navigation: position and velocity from the IMU and the position sensor.

The paper's GNC reads the true velocity; its conclusion asks for IMU + GPS
fusion.  This estimator is a steady-state (constant-gain) Kalman filter per
local axis with state (position, velocity):

    predict:  p <- p + v T + a T^2/2,   v <- v + a T,
              a = B_I(q_meas) f_meas + g0        (eq. (4), the accelerometer
                                                 senses f = (F + T)/m)
    update:   p, v <- p, v + L (p_meas - p)

L is the steady-state Kalman gain of the double integrator for a process
(acceleration) noise density ``accel_noise_mps2`` and a measurement noise of
standard deviation ``position_sigma_m`` (uniform noise of half-width a has
sigma a/sqrt(3)).  Attitude and body rates are passed through as measured.
A tick without a position (``readings.position_m`` None: a position dropout,
docs/faults.md) runs the predict step alone.
"""
from __future__ import annotations

import functools
import math
from dataclasses import dataclass, field
from typing import NamedTuple

import numpy as np

from ltv_plant.constants import G0
from ltv_plant.ops import ops_for
from ltv_plant.quaternion import rotation_body_to_local


class NavState(NamedTuple):
    position: tuple
    velocity: tuple
    accel: tuple  # last local acceleration estimate (used to predict the next interval)
    initialised: bool


class NavEstimate(NamedTuple):
    position: tuple
    velocity: tuple
    quaternion: tuple
    body_rates: tuple


@functools.lru_cache(maxsize=64)
def steady_state_gain(period_s: float, accel_sigma: float, position_sigma: float) -> tuple[float, float]:
    """Steady-state Kalman gain (position, velocity) of the discrete double integrator (a pure
    function of its three numbers, solved once per set: every member of a campaign shares it)."""
    from scipy.linalg import solve_discrete_are

    t = period_s
    f = np.array([[1.0, t], [0.0, 1.0]])
    g = np.array([[0.5 * t * t], [t]])
    q = g @ g.T * accel_sigma ** 2
    h = np.array([[1.0, 0.0]])
    r = np.array([[position_sigma ** 2]])
    p = solve_discrete_are(f.T, h.T, q, r)
    k = p @ h.T @ np.linalg.inv(h @ p @ h.T + r)
    return float(k[0, 0]), float(k[1, 0])


@dataclass(frozen=True)
class Navigator:
    period_s: float = 0.02
    accel_sigma_mps2: float = 0.5
    position_sigma_m: float = 0.3 / math.sqrt(3.0)
    initial_velocity: tuple = (0.0, 0.1, 0.0)
    gravity_mps2: float = G0
    name: str = "navigation"
    gain: tuple = field(init=False)

    def __post_init__(self):
        object.__setattr__(self, "gain", steady_state_gain(self.period_s, self.accel_sigma_mps2,
                                                            max(self.position_sigma_m, 1e-4)))

    def initial_state(self) -> NavState:
        return NavState((0.0, 0.0, 0.0), tuple(self.initial_velocity), (0.0, 0.0, 0.0), False)

    def step(self, t, state: NavState, readings, rng=None) -> tuple[NavState, NavEstimate]:
        """One filter update.  Works on floats and, for the batch engine, on (N,) arrays
        (``initialised`` then an (N,) bool array): the same arithmetic in the same order."""
        pm = readings.position_m
        q = readings.quaternion
        f = readings.specific_force_mps2
        b = rotation_body_to_local(*q)
        acc = (
            b[0][0] * f[0] + b[0][1] * f[1] + b[0][2] * f[2],
            b[1][0] * f[0] + b[1][1] * f[1] + b[1][2] * f[2] - self.gravity_mps2,
            b[2][0] * f[0] + b[2][1] * f[1] + b[2][2] * f[2],
        )
        if pm is None:  # no position this tick (a dropout): predict with the IMU only, no update
            return self._predict_only(state, acc, q, readings)
        ops = ops_for(pm[0])
        if not ops.is_batch and not state.initialised:
            pos, vel = tuple(pm), state.velocity
        else:
            t_ = self.period_s
            lp, lv = self.gain
            pos, vel = [], []
            for i in range(3):
                pp = state.position[i] + state.velocity[i] * t_ + 0.5 * state.accel[i] * t_ * t_
                vp = state.velocity[i] + state.accel[i] * t_
                innov = pm[i] - pp
                pos.append(pp + lp * innov)
                vel.append(vp + lv * innov)
            if ops.is_batch:  # members not yet initialised take the measurement, as the scalar branch
                init = state.initialised
                pos = [ops.where(init, a, m) for a, m in zip(pos, pm)]
                vel = [ops.where(init, a, v) for a, v in zip(vel, state.velocity)]
            pos, vel = tuple(pos), tuple(vel)
        initialised = True if not ops.is_batch else np.ones(pm[0].shape, dtype=bool)
        new = NavState(pos, vel, acc, initialised)
        return new, NavEstimate(pos, vel, tuple(q), tuple(readings.body_rates_radps))

    def _predict_only(self, state: NavState, acc, q, readings) -> tuple[NavState, NavEstimate]:
        """The filter's predict step alone (position message missing: docs/interface.md, faults)."""
        t_ = self.period_s
        pos = tuple(state.position[i] + state.velocity[i] * t_ + 0.5 * state.accel[i] * t_ * t_ for i in range(3))
        vel = tuple(state.velocity[i] + state.accel[i] * t_ for i in range(3))
        if not state.initialised:  # nothing to predict from yet: hold the start values
            pos, vel = state.position, state.velocity
        new = NavState(pos, vel, acc, state.initialised)
        return new, NavEstimate(pos, vel, tuple(q), tuple(readings.body_rates_radps))

    def initial_batch_state(self, members: int) -> NavState:
        """The initial state of ``members`` members, leaves of shape (N,)."""
        z = np.zeros(members)
        return NavState((z, z.copy(), z.copy()), tuple(np.full(members, float(v)) for v in self.initial_velocity),
                        (z.copy(), z.copy(), z.copy()), np.zeros(members, dtype=bool))
