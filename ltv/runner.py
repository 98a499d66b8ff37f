"""In-process engine: the blocks of :mod:`ltv.build`, composed in one loop.

Order within a base tick at time t_k (the ROS graph uses the same order and
rates): the plant's output at t_k -> wind -> sensors -> GNC -> RCS -> the plant
steps from t_k to t_{k+1} with the commands, thruster states and wind held.
A block whose period spans n ticks runs on ticks k = 0, n, 2n, ... and its
outputs are held in between.
"""
from __future__ import annotations

import math
import time
from dataclasses import dataclass, field
from typing import Callable

import numpy as np

from ltv_gnc.navigation import NavEstimate
from ltv_plant.block import ticks_per_period
from ltv_plant.dynamics import IDX, STATE_FIELDS, Controls
from ltv_plant.environment import WindInputs
from ltv_plant.sensors import SensorTruth

from .build import System

HISTORY_FIELDS = (
    "t",
    *STATE_FIELDS,
    "wind_x", "wind_y", "wind_z",
    "meas_x", "meas_y", "meas_z", "meas_q1", "meas_q2", "meas_q3", "meas_q4",
    "est_vx", "est_vy", "est_vz",
    "throttle_cmd", "gimbal_n_cmd", "gimbal_m_cmd", "roll_cmd",
    "thruster_1", "thruster_2", "thruster_3", "thruster_4", "roll_deflection",
    "phase", "vx_ref", "vy_ref", "pitch_ref", "throttle_trim", "gimbal_n_trim",
    "accel_x", "accel_y", "accel_z", "thrust_n",
)


@dataclass
class FlightResult:
    """What a flight produced: the final plant state, the time history and timings."""

    plant_state: object
    history: np.ndarray  # (n, len(HISTORY_FIELDS))
    max_accel_mps2: float
    sim_time_s: float
    wall_time_s: float
    aborted: bool = False
    final_phase: int = 0


def truth_estimate(x) -> NavEstimate:
    return NavEstimate(x[0:3], x[3:6], x[6:10], x[10:13])


def fly(system: System, rngs: dict, progress: Callable | None = None, record_every: int = 1) -> FlightResult:
    """Fly ``system`` to touchdown, timeout or Ctrl-C."""
    plant, wind, sensors, gnc, rcs = system.plant, system.wind, system.sensors, system.gnc, system.rcs
    base = plant.period_s
    n_wind, n_sens = ticks_per_period(wind, base), ticks_per_period(sensors, base)
    n_gnc, n_rcs = ticks_per_period(gnc, base), ticks_per_period(rcs, base)
    truth_fed = system.truth_fed
    rng_sens, rng_wind = rngs["sensors"], rngs["wind"]

    ps = plant.initial_state()
    ws, gs, rs = wind.initial_state(), gnc.initial_state(), rcs.initial_state()
    x0 = ps.x
    controls = Controls(x0[IDX["throttle"]], 0.0, 0.0, 0.0)
    out = plant.output(ps, controls)
    wind_out = readings = cmd = rcs_out = None
    rows = []
    max_acc = 0.0
    k = 0
    wall0 = time.perf_counter()
    aborted = False
    try:
        while True:
            t = k * base
            x = out.x
            if k % n_wind == 0:
                vrx, vry, vrz = x[3] - controls.wind_x, x[4] - controls.wind_y, x[5] - controls.wind_z
                ws, wind_out = wind.step(t, ws, WindInputs(x[1], math.sqrt(vrx * vrx + vry * vry + vrz * vrz)), rng_wind)
            if k % n_sens == 0:
                _, readings = sensors.step(t, None, SensorTruth(x[0:3], x[6:10], x[10:13], out.specific_force_body),
                                           rng_sens)
            if k % n_gnc == 0:
                gs, gnc_out = gnc.step(t, gs, readings, truth=truth_estimate(x) if truth_fed else None)
                cmd, est = gnc_out.command, gnc_out.estimate
            if k % n_rcs == 0:
                rs, rcs_out = rcs.step(t, rs, cmd.roll_cmd)
            w = wind_out.velocity_local_mps
            controls = Controls(cmd.throttle_cmd, cmd.gimbal_n_cmd, cmd.gimbal_m_cmd, rcs_out.roll_deflection,
                                w[0], w[1], w[2])
            acc = out.accel_local
            a = math.sqrt(acc[0] * acc[0] + acc[1] * acc[1] + acc[2] * acc[2])
            if a > max_acc:
                max_acc = a
            if k % record_every == 0 or out.landed:
                rows.append((t, *x, *w, *readings.position_m, *readings.quaternion, *est.velocity,
                             cmd.throttle_cmd, cmd.gimbal_n_cmd, cmd.gimbal_m_cmd, cmd.roll_cmd,
                             *rcs_out.thrusters, rcs_out.roll_deflection,
                             cmd.phase, cmd.vxd, cmd.vyd, cmd.pitch_ref_rad, cmd.throttle_trim, cmd.gimbal_n_trim,
                             *acc, out.thrust_n))
            if progress is not None and k % 250 == 0:
                progress(t, x, cmd.phase, time.perf_counter() - wall0)
            if out.landed or t >= system.timeout_s:
                break
            ps, out = plant.step(t, ps, controls)
            k += 1
    except KeyboardInterrupt:
        aborted = True
    wall = time.perf_counter() - wall0
    hist = np.array(rows, dtype=float) if rows else np.zeros((0, len(HISTORY_FIELDS)))
    sim_t = ps.touchdown.time_s if ps.touchdown is not None else ps.t
    return FlightResult(ps, hist, max_acc, sim_t, wall, aborted, cmd.phase if cmd is not None else 0)
