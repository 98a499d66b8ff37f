"""A laser or radar altimeter: the range along the sensor axis to flat ground.

The ground is the plane Y = 0 of the local frame (docs/model.md section 2; on a curved Earth the
tangent plane at the pad).  The sensor sits at r (body axes, from the centre of mass) and looks
along the unit axis a (body axes; the default -x, down the tail of the nose-up vehicle).  With
B_I = A_I^T of eq. (5) (body -> local):

    p_s = p + B_I r,   d = B_I a,   cos(tilt) = -d_y,   range = p_s,y / cos(tilt)

the slant range to the ground (altitude / cos(tilt)).  A valid reading is range + (sigma +
fraction range) w, w ~ N(0, 1); a reading is invalid (``valid`` False) and its range follows REP 117
of sensor_msgs/Range: +inf when nothing is detected (the axis at or above the horizon, the tilt
above ``max_tilt_deg``, or the ground beyond ``max_range_m``), -inf when the ground is closer than
``min_range_m``.  Range gates act on the true range: the altimeter reports nothing beyond its range.

Random draws (its own generator): ``standard_normal()`` once per sample, also when the reading is
invalid, so the stream never shifts.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any, NamedTuple

import numpy as np

from ..quaternion import rotation_body_to_local
from . import checks


@dataclass(frozen=True)
class AltimeterSpec:
    """An altimeter (one sigma; SI units but the angles).

    Attributes
    ----------
    rate_hz:
        Sample rate [Hz]; its period a whole multiple of the tick it is stepped at.
    min_range_m, max_range_m:
        Range gates [m].
    noise_sigma_m, noise_fraction:
        Noise: sigma + fraction * range [m].
    max_tilt_deg:
        No return beyond this angle between the axis and the vertical [deg].
    axis_body:
        The sensor axis, body axes (normalised).
    position_body_m:
        The sensor's position from the centre of mass, body axes [m].
    field_of_view_deg:
        The beam's full angle (for sensor_msgs/Range) [deg].
    """

    rate_hz: float = 20.0
    min_range_m: float = 0.05
    max_range_m: float = 50.0
    noise_sigma_m: float = 0.02
    noise_fraction: float = 0.0
    max_tilt_deg: float = 30.0
    axis_body: tuple = (-1.0, 0.0, 0.0)
    position_body_m: tuple = (0.0, 0.0, 0.0)
    field_of_view_deg: float = 2.0

    def range_sigma_m(self, range_m: float) -> float:
        """The one sigma of a reading at a range: ``noise_sigma_m + noise_fraction * range_m`` [m].

        Parameters
        ----------
        range_m : float
            The range [m].

        Returns
        -------
        float
        """
        return self.noise_sigma_m + self.noise_fraction * range_m


def validate_altimeter_spec(spec: AltimeterSpec, tick_s: float | None = None,
                            prefix: str = "altimeter") -> AltimeterSpec:
    """``spec`` when every field is in range, else a ValueError naming ``<prefix>.<field>``.

    Parameters
    ----------
    spec : AltimeterSpec
        The altimeter to check.
    tick_s : float or None
        The tick the block is stepped at [s]: the sample period must be a whole multiple of it.
    prefix : str
        The scenario path of the section, for the error messages.

    Returns
    -------
    AltimeterSpec
        ``spec``.

    Raises
    ------
    ValueError
        Naming the first field out of range and its allowed range.
    """
    checks.positive(f"{prefix}.rate_hz", spec.rate_hz)
    checks.non_negative(f"{prefix}.min_range_m", spec.min_range_m)
    if checks.finite(f"{prefix}.max_range_m", spec.max_range_m) <= spec.min_range_m:
        checks.fail(f"{prefix}.max_range_m", spec.max_range_m, f"> min_range_m ({spec.min_range_m:g} m)")
    checks.non_negative(f"{prefix}.noise_sigma_m", spec.noise_sigma_m)
    checks.in_range(f"{prefix}.noise_fraction", spec.noise_fraction, 0.0, 1.0)
    checks.in_range(f"{prefix}.max_tilt_deg", spec.max_tilt_deg, 0.0, 90.0)
    checks.in_range(f"{prefix}.field_of_view_deg", spec.field_of_view_deg, 0.0, 180.0)
    axis = checks.vector3(f"{prefix}.axis_body", spec.axis_body)
    if math.hypot(*axis) < 1e-9:
        checks.fail(f"{prefix}.axis_body", spec.axis_body, "a non-zero vector")
    checks.vector3(f"{prefix}.position_body_m", spec.position_body_m)
    if tick_s is not None:
        checks.rate_fits_tick(f"{prefix}.rate_hz", spec.rate_hz, tick_s)
    return spec


class AltimeterTruth(NamedTuple):
    """The truth a reading is made of: the vehicle's position and attitude."""

    position_m: Any  # (x, y, z) local frame [m]
    quaternion: Any  # (q1, q2, q3, q4): A_I of eq. (3) maps local -> body


class AltimeterReading(NamedTuple):
    """One reading: the slant range [m] and whether it is a valid return."""

    range_m: float  # the slant range; +inf nothing detected, -inf too close (REP 117)
    valid: bool


def slant_range(spec: AltimeterSpec, truth: AltimeterTruth) -> tuple[float, float]:
    """(true slant range [m], cos(tilt)) of the sensor axis to the ground Y = 0 (module docstring);
    the range is +inf when the axis does not point below the horizon.

    Parameters
    ----------
    spec : AltimeterSpec
        The sensor's axis and position in the body.
    truth : AltimeterTruth
        The vehicle's position [m] and attitude.

    Returns
    -------
    range_m : float
        The distance along the axis from the sensor to the ground [m] (+inf: no intersection).
    cos_tilt : float
        The cosine of the angle between the axis and the downward vertical.
    """
    b_i = np.array(rotation_body_to_local(*(float(c) for c in truth.quaternion)))
    axis = np.asarray(spec.axis_body, dtype=float)
    d = b_i @ (axis / np.linalg.norm(axis))
    height = float(truth.position_m[1]) + float(b_i[1] @ np.asarray(spec.position_body_m, dtype=float))
    cos_tilt = -float(d[1])
    return (height / cos_tilt if cos_tilt > 0.0 else math.inf), cos_tilt


@dataclass(frozen=True)
class AltimeterBlock:
    """The altimeter as a periodic block: inputs :class:`AltimeterTruth`, state None, output
    :class:`AltimeterReading`; ``period_s`` is 1 / ``spec.rate_hz``.
    """

    spec: AltimeterSpec = AltimeterSpec()
    name: str = "altimeter"

    def __post_init__(self):
        validate_altimeter_spec(self.spec)
        object.__setattr__(self, "cos_max_tilt", math.cos(math.radians(self.spec.max_tilt_deg)))

    @property
    def period_s(self) -> float:
        """The sample period [s]: 1 / ``spec.rate_hz``."""
        return 1.0 / self.spec.rate_hz

    def initial_state(self):
        """None: the altimeter has no state."""
        return None

    def step(self, t: float, state, inputs: AltimeterTruth, rng=None) -> tuple[None, AltimeterReading]:
        """One sample: the slant range plus noise, or an invalid reading (REP 117: +inf out of range
        or beyond the tilt limit, -inf closer than ``min_range_m``).

        Parameters
        ----------
        t : float
            Time of the sample [s] (unused: the reading depends on the truth only).
        state : None
            The altimeter has no state.
        inputs : AltimeterTruth
            The vehicle's position and attitude.
        rng : numpy.random.Generator
            The altimeter's generator: one standard normal per sample, drawn whether or not the
            reading is valid.

        Returns
        -------
        state : None
        reading : AltimeterReading
        """
        w = float(rng.standard_normal())
        spec = self.spec
        true_range, cos_tilt = slant_range(spec, inputs)
        if cos_tilt < self.cos_max_tilt or not true_range <= spec.max_range_m:
            return None, AltimeterReading(math.inf, False)
        if true_range < spec.min_range_m:
            return None, AltimeterReading(-math.inf, False)
        return None, AltimeterReading(true_range + spec.range_sigma_m(true_range) * w, True)
