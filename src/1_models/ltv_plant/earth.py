"""Earth models: the shape, the gravitation and the rotation of the planet, and its frames.

Three models, one interface (:class:`FlatEarth`, :class:`Ellipsoid`):

``flat``
    Today's model of the LTV plant: a flat ground, uniform gravity ``G0`` downward, no
    rotation.  Its "Earth-fixed" frame is the north-east-down frame of the launch site
    (origin on the ground below the site), and it is inertial.
``round``
    A sphere of a given radius with inverse-square gravitation, rotating or not: an
    :class:`Ellipsoid` with flattening 0 and J2 = 0.
``wgs84``
    The WGS-84 ellipsoid (a = 6378137 m, f = 1/298.257223563), rotating at 7.292115e-5 rad/s,
    with J2 gravitation (mu = 3.986004418e14 m^3/s^2, J2 = 1.08262982e-3).

Frames (SI units, angles in radians).

* ECEF: Earth-centred, Earth-fixed; z along the rotation axis (north), x through latitude 0,
  longitude 0.
* ECI: the inertial frame that coincides with ECEF at t = 0; ECEF turns about z at
  ``rotation_radps``: r_ecef = R3(w t) r_eci (:meth:`Ellipsoid.eci_to_ecef`).
* NED: local north, east, down at a point, down along the ellipsoid normal (geodetic).
* The local launch frame of the missions (``ltv_local``, docs/model.md section 2): origin at
  the pad, Y up (the geodetic vertical), X horizontal along the launch azimuth (clockwise from
  north), Z = X x Y (to the right).  :class:`LaunchSite` places it.

Two ways to write the translational equation, both exact for the model:

* in ECI, r'' = g(r) + f, with g the gravitation (:meth:`gravitation`) evaluated at the Earth-
  fixed position, f the specific force of the non-gravitational loads;
* in ECEF (or in a frame fixed to the ground such as the launch frame),
  r'' = g(r) - w x (w x r) - 2 w x v + f (:meth:`earth_fixed_acceleration`): :meth:`gravity`
  is the first two terms (what a plumb line feels), the Coriolis term the third.

The generic rigid body (:mod:`ltv_plant.rigid_body`) integrates the first; the LTV plant, whose
guidance and contract speak the launch frame, integrates the second in the launch frame
(:func:`launch_frame_acceleration`, compiled into :mod:`ltv_plant.dynamics`, on the site's
numbers :meth:`LaunchSite.kernel_params`).  The gravitation is written once,
:func:`gravitation_ecef`, for both.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from enum import StrEnum

import numpy as np

from .constants import G0
from .jit import kernel
from .wgs84 import (
    GM_M3PS2 as WGS84_GM_M3PS2,
    INVERSE_FLATTENING as WGS84_INVERSE_FLATTENING,
    J2 as WGS84_J2,
    MEAN_RADIUS_M,
    ROTATION_RADPS as WGS84_ROTATION_RADPS,
    SEMI_MAJOR_AXIS_M as WGS84_SEMI_MAJOR_AXIS_M,
)


class EarthModel(StrEnum):
    """The Earth models a scenario's ``earth.model`` names (module docstring)."""

    FLAT = "flat"
    ROUND = "round"
    WGS84 = "wgs84"


@kernel(inline=True)
def gravitation_ecef(gm, a, j2, x, y, z):
    """The gravitational acceleration (gx, gy, gz) at ECEF position (x, y, z) [m/s^2]: mu/r^2 with the J2 term.

    g = -mu/|r|^3 (x (1 - k (5 z^2/|r|^2 - 1)), y (same), z (1 - k (5 z^2/|r|^2 - 3))),
    k = 3/2 J2 (a/|r|)^2; ``j2`` 0 gives the inverse-square field.

    Parameters
    ----------
    gm : float
        mu [m^3/s^2].
    a : float
        The equatorial radius [m].
    j2 : float
        J2 [-].
    x, y, z : float
        ECEF position [m].

    Returns
    -------
    tuple of 3 float
        [m/s^2], ECEF axes.
    """
    rr = x * x + y * y + z * z
    rn = math.sqrt(rr)
    m = -gm / (rr * rn)
    if j2 == 0.0:
        return m * x, m * y, m * z
    k = 1.5 * j2 * (a * a) / rr
    zz = 5.0 * z * z / rr
    fxy = 1.0 - k * (zz - 1.0)
    return m * x * fxy, m * y * fxy, m * z * (1.0 - k * (zz - 3.0))


EARTH_PARAM_FIELDS = ("gm_m3ps2", "j2", "semi_major_axis_m", "rotation_radps", "pad_ecef_x", "pad_ecef_y",
                      "pad_ecef_z", "c_xx", "c_xy", "c_xz", "c_yx", "c_yy", "c_yz", "c_zx", "c_zy", "c_zz")
"""The numbers of :func:`launch_frame_acceleration` (:meth:`LaunchSite.kernel_params`): the Earth's
gravitation and rotation, the pad's ECEF position and C_ecef<-local row by row (c_xy: ECEF x of the
local Y axis).
"""
N_EARTH_PARAM = len(EARTH_PARAM_FIELDS)


@kernel(inline=True)
def launch_frame_acceleration(e, x, y, z, vx, vy, vz):
    """The acceleration of the Earth in the launch frame at launch-frame position (x, y, z) and velocity
    (vx, vy, vz): the gravity g(r) - w x (w x r) at r = r_pad + C (x, y, z), minus the Coriolis term
    2 w x v, both in launch-frame axes (w = C^T (0, 0, rotation)).  ``e``: the numbers of
    ``EARTH_PARAM_FIELDS`` from index 0 (a view of the plant's parameter vector).

    Parameters
    ----------
    e : numpy.ndarray, shape (N_EARTH_PARAM,)
        The numbers of :data:`EARTH_PARAM_FIELDS`.
    x, y, z : float
        Launch-frame position [m].
    vx, vy, vz : float
        Launch-frame velocity [m/s].

    Returns
    -------
    tuple of 3 float
        (ax, ay, az) [m/s^2]: with the specific force, the whole dv/dt of the launch frame.
    """
    cxx, cxy, cxz, cyx, cyy, cyz, czx, czy, czz = e[7], e[8], e[9], e[10], e[11], e[12], e[13], e[14], e[15]
    rx = e[4] + (cxx * x + cxy * y + cxz * z)
    ry = e[5] + (cyx * x + cyy * y + cyz * z)
    rz = e[6] + (czx * x + czy * y + czz * z)
    gx, gy, gz = gravitation_ecef(e[0], e[2], e[1], rx, ry, rz)
    w = e[3]
    gx, gy = gx + w * w * rx, gy + w * w * ry  # the centrifugal term -w x (w x r)
    wx, wy, wz = w * czx, w * czy, w * czz  # the Earth's rate in the launch frame
    return (cxx * gx + cyx * gy + czx * gz - 2.0 * (wy * vz - wz * vy),
            cxy * gx + cyy * gy + czy * gz - 2.0 * (wz * vx - wx * vz),
            cxz * gx + cyz * gy + czz * gz - 2.0 * (wx * vy - wy * vx))


@kernel(inline=True)
def earth_rate_local(e):
    """The Earth's angular velocity relative to the inertial frame in launch-frame axes (``e`` as
    :func:`launch_frame_acceleration`) [rad/s].

    Parameters
    ----------
    e : numpy.ndarray, shape (N_EARTH_PARAM,)
        The numbers of :data:`EARTH_PARAM_FIELDS`.

    Returns
    -------
    tuple of 3 float
        [rad/s], launch-frame axes.
    """
    w = e[3]
    return w * e[13], w * e[14], w * e[15]


def ned_axes(lat: float, lon: float) -> np.ndarray:
    """C_ecef<-ned: the columns are the north, east and down unit vectors at (lat, lon), in ECEF.

    Parameters
    ----------
    lat, lon : float
        Geodetic latitude and longitude [rad].

    Returns
    -------
    numpy.ndarray, shape (3, 3)
    """
    sl, cl, so, co = math.sin(lat), math.cos(lat), math.sin(lon), math.cos(lon)
    return np.array(((-sl * co, -so, -cl * co),
                     (-sl * so, co, -cl * so),
                     (cl, 0.0, -sl)))


def rotation_z(angle: float) -> np.ndarray:
    """R3(angle): the components in a frame turned by ``angle`` about z of a vector given in the first.

    Parameters
    ----------
    angle : float
        [rad].

    Returns
    -------
    numpy.ndarray, shape (3, 3)
    """
    c, s = math.cos(angle), math.sin(angle)
    return np.array(((c, s, 0.0), (-s, c, 0.0), (0.0, 0.0, 1.0)))


@dataclass(frozen=True)
class Ellipsoid:
    """An ellipsoid of revolution with zonal (J2) gravitation, rotating at ``rotation_radps``.

    ``flattening`` 0 is a sphere of radius ``semi_major_axis_m``; ``j2`` 0 gives the
    inverse-square field mu r / |r|^3.  Positions and accelerations are ECEF vectors (numpy
    arrays of 3) unless a name says otherwise.
    """

    semi_major_axis_m: float = WGS84_SEMI_MAJOR_AXIS_M
    flattening: float = 1.0 / WGS84_INVERSE_FLATTENING
    gm_m3ps2: float = WGS84_GM_M3PS2
    j2: float = WGS84_J2
    rotation_radps: float = WGS84_ROTATION_RADPS
    name: str = EarthModel.WGS84.value

    @property
    def e2(self) -> float:
        """First eccentricity squared, f (2 - f)."""
        return self.flattening * (2.0 - self.flattening)

    @property
    def semi_minor_axis_m(self) -> float:
        """The polar radius b = a (1 - f) [m]."""
        return self.semi_major_axis_m * (1.0 - self.flattening)

    @property
    def omega(self) -> np.ndarray:
        """The Earth's angular velocity relative to the inertial frame, in ECEF (and ECI) axes."""
        return np.array((0.0, 0.0, self.rotation_radps))

    def eci_to_ecef(self, t: float) -> np.ndarray:
        """C_ecef<-eci at time t (the frames coincide at t = 0).

        Parameters
        ----------
        t : float
            Time [s].

        Returns
        -------
        numpy.ndarray, shape (3, 3)
        """
        return rotation_z(self.rotation_radps * t)

    def gravitation(self, r: np.ndarray) -> np.ndarray:
        """The gravitational acceleration at ECEF position r [m/s^2]: mu/r^2 with the J2 term.

        g = -mu/|r|^3 (x (1 - k (5 z^2/|r|^2 - 1)), y (same), z (1 - k (5 z^2/|r|^2 - 3))),
        k = 3/2 J2 (a/|r|)^2 (:func:`gravitation_ecef`).

        Parameters
        ----------
        r : numpy.ndarray, shape (3,)
            ECEF position [m].

        Returns
        -------
        numpy.ndarray, shape (3,)
            [m/s^2].
        """
        return np.array(gravitation_ecef.py_func(self.gm_m3ps2, self.semi_major_axis_m, self.j2, float(r[0]),
                                                 float(r[1]), float(r[2])))

    def gravity(self, r: np.ndarray) -> np.ndarray:
        """Gravitation plus the centrifugal acceleration -w x (w x r): the plumb-line gravity of the Earth-fixed
        frame.

        Parameters
        ----------
        r : numpy.ndarray, shape (3,)
            ECEF position [m].

        Returns
        -------
        numpy.ndarray, shape (3,)
            [m/s^2].
        """
        g = self.gravitation(r)
        w2 = self.rotation_radps ** 2
        return np.array((g[0] + w2 * float(r[0]), g[1] + w2 * float(r[1]), g[2]))

    def earth_fixed_acceleration(self, r: np.ndarray, v: np.ndarray, specific_force: np.ndarray) -> np.ndarray:
        """dv/dt in ECEF of a body at ECEF position r with ECEF velocity v: gravity - 2 w x v + f.

        Parameters
        ----------
        r : numpy.ndarray, shape (3,)
            ECEF position [m].
        v : numpy.ndarray, shape (3,)
            ECEF velocity [m/s].
        specific_force : numpy.ndarray, shape (3,)
            The specific force of the non-gravitational loads, ECEF axes [m/s^2].

        Returns
        -------
        numpy.ndarray, shape (3,)
            [m/s^2].
        """
        w = self.rotation_radps
        g = self.gravity(r)
        return np.array((g[0] + 2.0 * w * float(v[1]) + specific_force[0],
                         g[1] - 2.0 * w * float(v[0]) + specific_force[1],
                         g[2] + specific_force[2]))

    def ecef(self, lat: float, lon: float, alt: float) -> np.ndarray:
        """ECEF position of geodetic latitude, longitude [rad] and altitude above the ellipsoid [m].

        Parameters
        ----------
        lat, lon : float
            Geodetic latitude and longitude [rad].
        alt : float
            Altitude above the ellipsoid [m].

        Returns
        -------
        numpy.ndarray, shape (3,)
            [m].
        """
        a, e2 = self.semi_major_axis_m, self.e2
        sl, cl = math.sin(lat), math.cos(lat)
        n = a / math.sqrt(1.0 - e2 * sl * sl)
        return np.array(((n + alt) * cl * math.cos(lon), (n + alt) * cl * math.sin(lon), (n * (1.0 - e2) + alt) * sl))

    def geodetic(self, r: np.ndarray) -> tuple[float, float, float]:
        """(latitude, longitude [rad], altitude [m]) of ECEF position r.

        The latitude is iterated on lat = atan2(z, p (1 - e^2 N/(N + h))) from the geocentric
        guess until it moves by less than 1e-15 rad (at most 12 passes; about 5 near the Earth's
        surface), the altitude taken as p cos(lat) + z sin(lat) - a sqrt(1 - e^2 sin^2 lat), which
        stays accurate at the poles.

        Parameters
        ----------
        r : numpy.ndarray, shape (3,)
            ECEF position [m].

        Returns
        -------
        lat, lon : float
            [rad].
        alt : float
            [m].
        """
        x, y, z = float(r[0]), float(r[1]), float(r[2])
        a, e2 = self.semi_major_axis_m, self.e2
        p = math.hypot(x, y)
        lon = math.atan2(y, x)
        if e2 == 0.0:
            return math.atan2(z, p), lon, math.sqrt(p * p + z * z) - a
        lat = math.atan2(z, p * (1.0 - e2))
        for _ in range(12):
            sl, cl = math.sin(lat), math.cos(lat)
            w = math.sqrt(1.0 - e2 * sl * sl)
            h = p * cl + z * sl - a * w
            n = a / w
            new = math.atan2(z, p * (1.0 - e2 * n / (n + h)))
            done = abs(new - lat) < 1e-15
            lat = new
            if done:
                break
        sl, cl = math.sin(lat), math.cos(lat)
        return lat, lon, p * cl + z * sl - a * math.sqrt(1.0 - e2 * sl * sl)

    def ned_axes(self, lat: float, lon: float) -> np.ndarray:
        """C_ecef<-ned at geodetic (lat, lon).

        Parameters
        ----------
        lat, lon : float
            Geodetic latitude and longitude [rad].

        Returns
        -------
        numpy.ndarray, shape (3, 3)
        """
        return ned_axes(lat, lon)


@dataclass(frozen=True)
class FlatEarth:
    """The flat, non-rotating Earth of the LTV plant: uniform gravity ``g0`` downward.

    Its "ECEF" frame is the north-east-down frame of the site at (``latitude0``, ``longitude0``)
    with the origin on the ground (altitude 0) below it; it is inertial (``rotation_radps`` 0).
    Latitude and longitude are the site's plus north/R_M and east/(R_N cos lat0), with the WGS-84
    meridian and normal radii at the site (a tangent-plane map: a flat Earth has no other).
    """

    latitude0: float = 0.0
    longitude0: float = 0.0
    g0: float = G0
    rotation_radps: float = 0.0
    name: str = EarthModel.FLAT.value

    @property
    def omega(self) -> np.ndarray:
        """Zero: the flat Earth does not rotate."""
        return np.zeros(3)

    def _radii(self) -> tuple[float, float]:
        e2 = Ellipsoid().e2
        s2 = math.sin(self.latitude0) ** 2
        w = math.sqrt(1.0 - e2 * s2)
        n = WGS84_SEMI_MAJOR_AXIS_M / w
        return n * (1.0 - e2) / (w * w), n  # meridian, normal

    def eci_to_ecef(self, t: float) -> np.ndarray:
        """The identity: the flat Earth's frame is inertial.

        Parameters
        ----------
        t : float
            Time [s].

        Returns
        -------
        numpy.ndarray, shape (3, 3)
        """
        return np.eye(3)

    def gravitation(self, r: np.ndarray) -> np.ndarray:
        """The uniform gravity: ``g0`` down (NED z), everywhere.

        Parameters
        ----------
        r : numpy.ndarray, shape (3,)
            ECEF position [m].

        Returns
        -------
        numpy.ndarray, shape (3,)
            [m/s^2].
        """
        return np.array((0.0, 0.0, self.g0))

    gravity = gravitation

    def earth_fixed_acceleration(self, r: np.ndarray, v: np.ndarray, specific_force: np.ndarray) -> np.ndarray:
        """dv/dt of a body: gravity plus the specific force (no rotation).

        Parameters
        ----------
        r : numpy.ndarray, shape (3,)
            ECEF position [m].
        v : numpy.ndarray, shape (3,)
            ECEF velocity [m/s].
        specific_force : numpy.ndarray, shape (3,)
            The specific force of the non-gravitational loads, ECEF axes [m/s^2].

        Returns
        -------
        numpy.ndarray, shape (3,)
            [m/s^2].
        """
        return np.array((specific_force[0], specific_force[1], self.g0 + specific_force[2]))

    def ecef(self, lat: float, lon: float, alt: float) -> np.ndarray:
        """The site-frame position (north, east, down) of a latitude, longitude and altitude.

        Parameters
        ----------
        lat, lon : float
            Geodetic latitude and longitude [rad].
        alt : float
            Altitude above the ground [m].

        Returns
        -------
        numpy.ndarray, shape (3,)
            [m].
        """
        rm, rn = self._radii()
        return np.array(((lat - self.latitude0) * rm, (lon - self.longitude0) * rn * math.cos(self.latitude0), -alt))

    def geodetic(self, r: np.ndarray) -> tuple[float, float, float]:
        """Latitude, longitude and altitude of a site-frame position (the inverse of :meth:`ecef`).

        Parameters
        ----------
        r : numpy.ndarray, shape (3,)
            Site-frame position (north, east, down) [m].

        Returns
        -------
        lat, lon : float
            [rad].
        alt : float
            [m].
        """
        rm, rn = self._radii()
        return (self.latitude0 + float(r[0]) / rm, self.longitude0 + float(r[1]) / (rn * math.cos(self.latitude0)),
                -float(r[2]))

    def ned_axes(self, lat: float, lon: float) -> np.ndarray:
        """The identity: the site frame is the north-east-down frame everywhere.

        Parameters
        ----------
        lat, lon : float
            Geodetic latitude and longitude [rad].

        Returns
        -------
        numpy.ndarray, shape (3, 3)
        """
        return np.eye(3)


Earth = Ellipsoid | FlatEarth


def make_earth(model: EarthModel | str, *, radius_m: float = MEAN_RADIUS_M, rotating: bool = True,
               rotation_radps: float = WGS84_ROTATION_RADPS, gm_m3ps2: float = WGS84_GM_M3PS2,
               j2: float = WGS84_J2, semi_major_axis_m: float = WGS84_SEMI_MAJOR_AXIS_M,
               inverse_flattening: float = WGS84_INVERSE_FLATTENING, latitude0: float = 0.0,
               longitude0: float = 0.0) -> Earth:
    """The Earth of a scenario's ``earth`` section (``model`` flat, round or wgs84).

    Parameters
    ----------
    model : EarthModel or str
        An :class:`EarthModel`: ``flat``, ``round`` or ``wgs84``.
    radius_m : float
        The sphere's radius [m] (round).
    rotating : bool
        Whether the round or WGS-84 Earth rotates.
    rotation_radps : float
        Its rotation rate [rad/s].
    gm_m3ps2 : float
        mu [m^3/s^2] (round, wgs84).
    j2 : float
        J2 (wgs84).
    semi_major_axis_m : float
        a [m] (wgs84).
    inverse_flattening : float
        1/f (wgs84).
    latitude0, longitude0 : float
        The site of the flat Earth's map [rad].

    Returns
    -------
    Earth
        A :class:`FlatEarth` or an :class:`Ellipsoid`.

    Raises
    ------
    ValueError
        For an unknown model.
    """
    omega = rotation_radps if rotating else 0.0
    if model == EarthModel.FLAT:
        return FlatEarth(latitude0, longitude0)
    if model == EarthModel.ROUND:
        return Ellipsoid(radius_m, 0.0, gm_m3ps2, 0.0, omega, EarthModel.ROUND.value)
    if model == EarthModel.WGS84:
        return Ellipsoid(semi_major_axis_m, 1.0 / inverse_flattening, gm_m3ps2, j2, omega, EarthModel.WGS84.value)
    allowed = ", ".join(repr(m.value) for m in EarthModel)
    raise ValueError(f"earth.model: {model!r} is not a model; allowed: {allowed}")


@dataclass(frozen=True)
class LaunchSite:
    """The pad: geodetic latitude, longitude [rad], altitude [m] and launch azimuth [rad, from north
    towards east]; it places the local launch frame (Y up, X along the azimuth, Z to the right).
    """

    earth: Earth
    latitude: float = 0.0
    longitude: float = 0.0
    altitude: float = 0.0
    azimuth: float = 0.0

    @property
    def origin_ecef(self) -> np.ndarray:
        """The pad's ECEF position [m]."""
        return self.earth.ecef(self.latitude, self.longitude, self.altitude)

    @property
    def axes_ned(self) -> np.ndarray:
        """C_ned<-local: the columns are X0, Y0, Z0 in the site's north-east-down axes."""
        ca, sa = math.cos(self.azimuth), math.sin(self.azimuth)
        return np.array(((ca, 0.0, -sa), (sa, 0.0, ca), (0.0, -1.0, 0.0)))

    @property
    def axes_ecef(self) -> np.ndarray:
        """C_ecef<-local."""
        return self.earth.ned_axes(self.latitude, self.longitude) @ self.axes_ned

    @property
    def pad_gravity_mps2(self) -> float:
        """The magnitude of the gravity (gravitation and centrifugal) at the pad: what a plumb line feels there."""
        return float(np.linalg.norm(self.earth.gravity(self.origin_ecef)))

    def kernel_params(self) -> tuple:
        """The numbers of ``EARTH_PARAM_FIELDS`` for :func:`launch_frame_acceleration` (an :class:`Ellipsoid`:
        the flat Earth's plant keeps its uniform gravity and has none).
        """
        e = self.earth
        if not isinstance(e, Ellipsoid):
            raise ValueError(f"the {e.name} Earth has no launch-frame acceleration kernel (uniform gravity)")
        return (e.gm_m3ps2, e.j2, e.semi_major_axis_m, e.rotation_radps, *(float(v) for v in self.origin_ecef),
                *(float(v) for v in self.axes_ecef.ravel()))

    def to_local(self, r_ecef: np.ndarray) -> np.ndarray:
        """Launch-frame position of an ECEF position.

        Parameters
        ----------
        r_ecef : numpy.ndarray, shape (3,)
            ECEF position [m].

        Returns
        -------
        numpy.ndarray, shape (3,)
            (x, y, z) in the launch frame [m].
        """
        return self.axes_ecef.T @ (np.asarray(r_ecef, dtype=float) - self.origin_ecef)

    def from_local(self, x_local: np.ndarray) -> np.ndarray:
        """ECEF position of a launch-frame position.

        Parameters
        ----------
        x_local : numpy.ndarray, shape (3,)
            (x, y, z) in the launch frame [m].

        Returns
        -------
        numpy.ndarray, shape (3,)
            ECEF position [m].
        """
        return self.origin_ecef + self.axes_ecef @ np.asarray(x_local, dtype=float)
