"""The flight sensors together: the IMU, the GNSS receiver and the altimeter as one block at the IMU's
rate (``sensors.model: flight``).

At every IMU sample (tick j, time t_j = j / ``imu.rate_hz``) the block steps, in this order:

1. the IMU (:class:`ltv_plant.flight_sensors.imu.ImuBlock`): one sample of the specific force and the
   angular rate in the sensor frame; its turn-on errors are drawn at the first sample;
2. the GNSS receiver (:class:`ltv_plant.flight_sensors.gnss.GnssBlock`, stepped at the IMU tick): a
   measurement on its instants, the fix of ``latency_s`` ago delivered;
3. the altimeter (:class:`ltv_plant.flight_sensors.altimeter.AltimeterBlock`) on the ticks of its
   rate (its period a whole multiple of the IMU's).

Each draws from its own generator (:class:`FlightGenerators`), so that one sensor's settings never
shift another's numbers.  The output (:class:`FlightSample`) says also whether a GNSS fix was due at
the tick (``gnss_due``: a delivery instant, ``latency_s`` after a measurement instant), delivered or
lost to an outage: a flight computer hears a receiver's "no fix" as well as its fixes.

The truth (:class:`FlightTruth`) is the plant's state at the tick: position, velocity, attitude, body
rates relative to the local frame, the specific force at the centre of mass, and the Earth's
rotation in local axes (zero on the flat Earth).  The angular acceleration the IMU's lever arm needs
is the backward difference of the body rates over the IMU period (zero at the first sample).

The block is scalar: a batch of members flies one by one (:mod:`ltv_engines.batch`).
"""
from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any, NamedTuple

import numpy as np

from ..block import Block
from . import checks
from .altimeter import AltimeterBlock, AltimeterReading, AltimeterSpec, AltimeterTruth, validate_altimeter_spec
from .gnss import GnssBlock, GnssFix, GnssSpec, GnssState, GnssTruth
from .imu import ImuBlock, ImuReading, ImuSpec, ImuState, ImuTruth

ZERO3 = (0.0, 0.0, 0.0)


@dataclass(frozen=True)
class FlightSensorSpec:
    """The three sensors' datasheets."""

    imu: ImuSpec = field(default_factory=ImuSpec)
    gnss: GnssSpec = field(default_factory=GnssSpec)
    altimeter: AltimeterSpec | None = field(default_factory=AltimeterSpec)  # None: no altimeter


class FlightTruth(NamedTuple):
    """What the sensors sense at a tick (local frame; the quaternion as eq. (3): local -> body)."""

    position_m: Any
    velocity_mps: Any
    quaternion: Any
    body_rates_radps: Any  # relative to the local frame, body axes
    specific_force_body_mps2: Any  # (F + T)/m at the centre of mass, body axes
    earth_rate_local_radps: Any = ZERO3


class FlightGenerators(NamedTuple):
    """The sensors' own random generators."""

    imu: Any
    gnss: Any
    altimeter: Any


class FlightSample(NamedTuple):
    """The output of one tick."""

    time_s: float
    imu: ImuReading
    gnss_due: bool  # a GNSS delivery instant (a fix, or none in an outage)
    gnss: GnssFix | None  # the fix delivered at this tick
    altimeter: AltimeterReading | None  # on the altimeter's ticks


class FlightSensorState(NamedTuple):
    """The IMU's and the receiver's states, the ticks stepped, the last body rates."""

    imu: ImuState
    gnss: GnssState
    tick: int
    last_rates: tuple


@dataclass(frozen=True)
class FlightSensorBlock(Block):
    """The flight sensors as one periodic block (:class:`ltv_plant.block.Block`): inputs :class:`FlightTruth`, state
    :class:`FlightSensorState` (None before the first sample: the IMU's turn-on draws need its
    generator), output :class:`FlightSample`; ``period_s`` is the IMU's.
    """

    spec: FlightSensorSpec
    name: str = "flight_sensors"

    def __post_init__(self):
        imu = ImuBlock(self.spec.imu)
        period = imu.period_s
        object.__setattr__(self, "imu", imu)
        object.__setattr__(self, "gnss", GnssBlock(self.spec.gnss, period_s=period))
        altimeter = self.spec.altimeter
        if altimeter is not None:
            validate_altimeter_spec(altimeter, period, prefix="altimeter")
        object.__setattr__(self, "altimeter", None if altimeter is None else AltimeterBlock(altimeter))
        object.__setattr__(self, "altimeter_every", 0 if altimeter is None else
                           checks.rate_fits_tick("altimeter.rate_hz", altimeter.rate_hz, period))

    @property
    def period_s(self) -> float:
        """The IMU's sample period [s]."""
        return self.imu.period_s

    def initial_state(self):
        """None: the IMU turns on at the first sample (its turn-on errors drawn from its generator)."""
        return None

    def gnss_due(self, tick: int) -> bool:
        """Whether tick ``tick`` is a GNSS delivery instant (``latency_s`` after a measurement instant).

        Parameters
        ----------
        tick : int
            The IMU tick.

        Returns
        -------
        bool
        """
        measured = tick - self.gnss.latency_ticks
        return measured >= 0 and measured % self.gnss.ticks_per_fix == 0

    def altimeter_due(self, tick: int) -> bool:
        """Whether the altimeter samples at tick ``tick``.

        Parameters
        ----------
        tick : int
            The IMU tick.

        Returns
        -------
        bool
        """
        return self.altimeter is not None and tick % self.altimeter_every == 0

    def step(self, t: float, state, inputs: FlightTruth,
             rng: FlightGenerators | None = None) -> tuple[FlightSensorState, FlightSample]:
        """One IMU tick at ``t``.

        Parameters
        ----------
        t : float
            Time of the tick [s].
        state : FlightSensorState or None
            The state after the last tick (None: the first).
        inputs : FlightTruth
            The truth at ``t``.
        rng : FlightGenerators
            The IMU's, the receiver's and the altimeter's generators (required: the sensors draw).

        Returns
        -------
        state : FlightSensorState
        sample : FlightSample

        Raises
        ------
        TypeError
            When ``rng`` is not given.
        """
        if rng is None:
            raise TypeError(f"{self.name}: the flight sensors draw from their generators (FlightGenerators)")
        rates = tuple(float(v) for v in inputs.body_rates_radps)
        if state is None:
            state = FlightSensorState(self.imu.initial_state(rng.imu), self.gnss.initial_state(), 0, rates)
        dt = self.period_s
        angular_accel = tuple((a - b) / dt for a, b in zip(rates, state.last_rates))
        imu_state, reading = self.imu.step(t, state.imu, ImuTruth(
            inputs.specific_force_body_mps2, rates, angular_accel, inputs.quaternion, inputs.position_m,
            inputs.earth_rate_local_radps), rng.imu)
        tick = state.tick
        gnss_state, fix = self.gnss.step(t, state.gnss, GnssTruth(inputs.position_m, inputs.velocity_mps), rng.gnss)
        altimeter = None
        if self.altimeter_due(tick):
            _, altimeter = self.altimeter.step(t, None, AltimeterTruth(inputs.position_m, inputs.quaternion),
                                               rng.altimeter)
        return (FlightSensorState(imu_state, gnss_state, tick + 1, rates),
                FlightSample(t, reading, self.gnss_due(tick), fix, altimeter))


def white_variances(spec: ImuSpec) -> tuple[np.ndarray, np.ndarray]:
    """The per-sample variances of the IMU's white noise, gyros then accelerometers (the covariance
    a sensor_msgs/Imu carries).

    Parameters
    ----------
    spec : ImuSpec
        The IMU's datasheet.

    Returns
    -------
    tuple of (numpy.ndarray, numpy.ndarray)
        (3,) variances [rad^2/s^2] and [m^2/s^4].
    """
    from .imu import ACCEL, GYRO, noise_of

    sigma = noise_of(spec).white_sigma
    return np.full(3, float(sigma[GYRO]) ** 2), np.full(3, float(sigma[ACCEL]) ** 2)
