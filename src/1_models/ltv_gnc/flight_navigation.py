"""Navigation on the flight sensors: the error-state Kalman filter (:mod:`ltv_gnc.eskf`) run over the
IMU samples of a GNC period (``sensors.model: flight``).

A flight computer reads its IMU's samples as they come (a FIFO) and runs its GNC at a lower rate.  At
each GNC tick the navigator is handed the samples since the last tick
(:class:`ltv_plant.flight_sensors.suite.FlightSample`, oldest first, the tick's own last): for each it
steps the filter on the IMU sample, with the GNSS fix delivered at that sample (applied at its time
of validity: the filter's latency handling) and the altimeter's range when valid.  The estimate after
the last sample is the guidance's: position and velocity (local frame), the attitude, and the
bias-corrected body rates.

The filter's models come from the same datasheets the sensors are built from
(:meth:`ltv_gnc.eskf.EskfParams.from_imu_spec`).  The navigation starts from the launch state of the
scenario with the error of its alignment on the pad (:func:`aligned_start`: drawn with the one sigmas
:data:`INITIAL_SIGMA`, which are the filter's initial sigmas too).
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import NamedTuple

import numpy as np

from ltv_plant.block import Block
from ltv_plant.flight_sensors.suite import FlightSensorSpec

from .eskf import EskfBlock, EskfInputs, EskfParams, EskfState, quaternion_exp, quaternion_product
from .navigation import NavEstimate

INITIAL_SIGMA = (0.5, 0.05, math.radians(0.2))
"""One sigma of the initial position [m], velocity [m/s] and attitude [rad] errors the filter assumes."""


def aligned_start(position, velocity, quaternion, rng) -> tuple[tuple, tuple, tuple]:
    """The navigation's start: the true launch state plus the alignment's errors, drawn from ``rng``
    (``standard_normal(9)``: position, velocity, attitude, each scaled by its :data:`INITIAL_SIGMA`).

    The attitude error d_theta is in body axes as the filter's (:mod:`ltv_gnc.eskf`):
    B_I(q_true) = B_I(q_start) Exp(d_theta), so q_start = q_true (x) Exp(-d_theta).

    Parameters
    ----------
    position, velocity : sequence of 3 float
        The true launch position [m] and velocity [m/s] (local frame).
    quaternion : sequence of 4 float
        The true launch attitude.
    rng : numpy.random.Generator
        The alignment's generator.

    Returns
    -------
    tuple of (tuple, tuple, tuple)
        The start position, velocity and quaternion.
    """
    e = rng.standard_normal(9)
    sp, sv, sa = INITIAL_SIGMA
    q = quaternion_product(quaternion, quaternion_exp(-sa * e[6:9]))
    return (tuple(float(a + sp * b) for a, b in zip(position, e[0:3])),
            tuple(float(a + sv * b) for a, b in zip(velocity, e[3:6])), tuple(float(c) for c in q / np.linalg.norm(q)))


class FlightNavState(NamedTuple):
    """The filter's state and its latest estimate (None before the first sample)."""

    filter: EskfState
    estimate: object  # ltv_gnc.eskf.EskfEstimate or None


@dataclass(frozen=True)
class FlightNavigator(Block):
    """The navigation of the flight sensors as the GNC's navigator (:class:`ltv_plant.block.Block`): inputs
    the samples of a GNC period, state :class:`FlightNavState`, output the estimate
    (:class:`ltv_gnc.navigation.NavEstimate`).
    """

    spec: FlightSensorSpec
    gravity_mps2: float
    initial_position: tuple
    initial_velocity: tuple
    initial_quaternion: tuple
    earth_rate_local_radps: tuple = (0.0, 0.0, 0.0)
    name: str = "flight_navigation"
    period_s: float = 0.02  # the GNC's period [s]: each step runs the filter over that period's IMU samples

    def __post_init__(self):
        spec = self.spec
        imu_period = 1.0 / spec.imu.rate_hz
        params = EskfParams.from_imu_spec(
            spec.imu, *INITIAL_SIGMA, gravity_local_mps2=(0.0, -self.gravity_mps2, 0.0),
            earth_rate_local_radps=tuple(self.earth_rate_local_radps),
            altimeter_axis_body=tuple(spec.altimeter.axis_body),
            altimeter_position_body_m=tuple(spec.altimeter.position_body_m),
            history_s=spec.gnss.latency_s + 2.0 * imu_period)
        object.__setattr__(self, "filter", EskfBlock(params, imu_period, tuple(self.initial_position),
                                                     tuple(self.initial_velocity), tuple(self.initial_quaternion)))

    def prepare(self) -> None:
        """Nothing to load: the filter is numpy code."""

    def initial_state(self) -> FlightNavState:
        """The filter at the launch state, no estimate yet."""
        return FlightNavState(self.filter.initial_state(), None)

    def step(self, t, state: FlightNavState, inputs, rng=None) -> tuple[FlightNavState, NavEstimate]:
        """Run the filter over the samples of a GNC period.

        Parameters
        ----------
        t : float
            Time of the GNC tick [s] (that of the last sample).
        state : FlightNavState
            After the last GNC tick.
        inputs : sequence of FlightSample
            The samples since the last GNC tick, oldest first.
        rng : None
            Unused: the navigation draws nothing.

        Returns
        -------
        tuple of (FlightNavState, NavEstimate)
            The filter's state and the estimate after the last sample.
        """
        nav, estimate = state
        for sample in inputs:
            range_m, sigma = None, 0.0
            alt = sample.altimeter
            if alt is not None and alt.valid:
                range_m, sigma = alt.range_m, self.spec.altimeter.range_sigma_m(alt.range_m)
            nav, estimate = self.filter.step(sample.time_s, nav, EskfInputs(
                sample.imu.angular_rate_radps, sample.imu.specific_force_mps2, sample.gnss, range_m, sigma))
        if estimate is None:
            raise ValueError(f"flight navigation at t = {t:g} s: no IMU sample yet")
        return FlightNavState(nav, estimate), NavEstimate(estimate.position, estimate.velocity,
                                                          estimate.quaternion, estimate.body_rates)
