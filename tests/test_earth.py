"""The Earth models, the U.S. 1976 atmosphere and the generic rigid body against independent truths.

* WGS-84 gravity (J2) on the ellipsoid against the WGS-84 normal gravity of Somigliana's formula,
  the difference being the normal field's J4 term (NIMA TR8350.2 constants);
* the eastward deflection of a body dropped on the rotating Earth against its closed form
  x_E = omega g t^3 cos(lat) / 3, and no deflection without rotation;
* geodetic <-> Earth-fixed coordinates and the local frames against pymap3d;
* the U.S. 1976 atmosphere against the ISA of the LTV plant (troposphere) and the published ISA / U.S.
  1976 tables up to 32 km and beyond;
* bad Earth or body specifications exit 2 naming the field, with no run folder.
"""
from __future__ import annotations

import math

import numpy as np
import pymap3d
import pytest

from ltv_plant import us1976
from ltv_plant.atmosphere import density as isa_density
from ltv_plant.earth import LaunchSite, make_earth
from ltv_plant.rigid_body import (OUTPUT_FIELDS, InitialConditions, RigidBody, dcm, euler_321_angles,
                                  euler_321_matrix, quaternion_of)

WGS84 = make_earth("wgs84")


# -- gravity --------------------------------------------------------------------------------------------------
SOMIGLIANA = (9.7803253359, 0.00193185265241)  # gamma_e [m/s^2], k (NIMA TR8350.2)
J4_NORMAL = -2.37091222e-6  # the WGS-84 normal field's J4


def normal_gravity(lat: float) -> float:
    ge, k = SOMIGLIANA
    s2 = math.sin(lat) ** 2
    return ge * (1.0 + k * s2) / math.sqrt(1.0 - WGS84.e2 * s2)


@pytest.mark.parametrize("lat_deg", [0.0, 90.0, -90.0])
def test_j2_gravity_at_the_equator_and_the_poles_is_the_normal_gravity_less_its_j4_term(lat_deg):
    lat = math.radians(lat_deg)
    r = WGS84.ecef(lat, 0.0, 0.0)
    g = WGS84.gravity(r)
    normal = WGS84.ned_axes(lat, 0.0)[:, 2]  # down
    assert np.linalg.norm(np.cross(g, normal)) < 1e-12  # along the normal (symmetry)
    # the normal field also holds J4 (and J6..., below 5e-7 m/s^2): radial 5 mu/r^2 J4 (a/r)^4 P4(sin lat)
    rn = float(np.linalg.norm(r))
    s = math.sin(lat)
    j4 = 5.0 * WGS84.gm_m3ps2 / rn ** 2 * J4_NORMAL * (WGS84.semi_major_axis_m / rn) ** 4 * (35 * s ** 4 - 30 * s ** 2 + 3) / 8
    assert abs(float(g @ normal) - (normal_gravity(lat) + j4)) < 1e-6
    assert abs(float(g @ normal) - normal_gravity(lat)) < 1.5e-4  # J2 alone: within 1.2e-4 m/s^2
    sphere = make_earth("round", radius_m=rn, j2=0.0)  # the check can fail: a sphere is 0.02 m/s^2 off
    assert abs(float(np.linalg.norm(sphere.gravity(r))) - normal_gravity(lat)) > 5e-3


def test_gravitation_is_the_gradient_of_the_j2_potential():
    mu, a, j2 = WGS84.gm_m3ps2, WGS84.semi_major_axis_m, WGS84.j2

    def potential(r):
        rn = np.linalg.norm(r)
        s = r[2] / rn
        return mu / rn * (1.0 - j2 * (a / rn) ** 2 * (3 * s * s - 1) / 2)

    r = np.array((3.1e6, -4.2e6, 3.9e6))
    h = 10.0
    grad = [(potential(r + h * e) - potential(r - h * e)) / (2 * h) for e in np.eye(3)]
    assert np.allclose(WGS84.gravitation(r), grad, rtol=0, atol=1e-8)  # central differences: ~1e-9 m/s^2


# -- Coriolis -------------------------------------------------------------------------------------------------
def drop(earth, lat_deg=45.0, h0=2000.0, t_end=20.0, step=0.02):
    lat = math.radians(lat_deg)
    body = RigidBody(earth, 1.0, np.eye(3), initial=InitialConditions(lat, 0.0, h0), period_s=step)
    site = LaunchSite(earth, lat, 0.0, 0.0, math.radians(90.0))  # X0 east, Z0 south
    s = body.initial_state()
    for k in range(int(round(t_end / step))):
        s, out = body.step(k * step, s)
    c_ei = earth.eci_to_ecef(t_end)
    return site.to_local(c_ei @ s[0:3]), float(np.linalg.norm(earth.gravity(earth.ecef(lat, 0.0, h0))))


def test_a_dropped_body_drifts_east_by_the_closed_form_coriolis_deflection():
    earth = make_earth("round", rotating=True)
    lat, t = math.radians(45.0), 20.0
    x, g = drop(earth, 45.0, t_end=t)
    closed_form = earth.rotation_radps * g * t ** 3 * math.cos(lat) / 3.0  # 1.35 m
    assert x[0] > 0  # east
    assert abs(x[0] - closed_form) < 5e-3 * closed_form
    assert abs(x[1] - (2000.0 - 0.5 * g * t * t)) < 2.0  # it fell as far as the closed form says (within gravity's gradient)
    still, _ = drop(make_earth("round", rotating=False), 45.0, t_end=t)
    assert abs(still[0]) < 1e-6 and abs(still[2]) < 1e-6


def test_earth_fixed_equation_flies_like_the_inertial_one():
    """The Earth-fixed form (gravity with the centrifugal term, Coriolis) that the LTV plant uses, integrated
    with RK4, reaches the point the inertial integration of the rigid body reaches."""
    earth = WGS84
    x_ltv, _ = drop(earth, 30.0, t_end=10.0, step=0.01)
    site = LaunchSite(earth, math.radians(30.0), 0.0, 0.0, math.radians(90.0))
    r, v, h = earth.ecef(math.radians(30.0), 0.0, 2000.0), np.zeros(3), 0.01
    f = np.zeros(3)

    def deriv(s):
        return np.concatenate((s[3:], earth.earth_fixed_acceleration(s[:3], s[3:], f)))

    s = np.concatenate((r, v))
    for _ in range(1000):
        k1 = deriv(s)
        k2 = deriv(s + 0.5 * h * k1)
        k3 = deriv(s + 0.5 * h * k2)
        k4 = deriv(s + h * k3)
        s = s + h / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
    assert np.allclose(site.to_local(s[:3]), x_ltv, atol=1e-6)


# -- geodesy against pymap3d ------------------------------------------------------------------------------------
def test_geodetic_ecef_round_trip_against_pymap3d():
    """Up to 100 km (pymap3d's inverse loses digits above: 7e-8 deg at 1000 km, where ours still returns the
    latitude it was given to 1e-10 deg)."""
    rng = np.random.default_rng(7)
    lats = np.concatenate((rng.uniform(-90, 90, 300), [90.0, -90.0, 0.0, 89.9999, -45.0]))
    lons = np.concatenate((rng.uniform(-180, 180, 300), [0.0, 10.0, 180.0, -179.0, 45.0]))
    alts = np.concatenate((rng.uniform(-5000, 1e5, 300), [0.0, 9144.0, -100.0, 8e4, 1e3]))
    for lat, lon, alt in zip(lats, lons, alts):
        r = WGS84.ecef(math.radians(lat), math.radians(lon), alt)
        assert np.allclose(r, pymap3d.geodetic2ecef(lat, lon, alt), rtol=0, atol=1e-6)
        la, lo, h = WGS84.geodetic(r)
        plat, plon, palt = pymap3d.ecef2geodetic(*r)
        assert abs(math.degrees(la) - plat) < 1e-9 and abs(h - palt) < 1e-6
        assert abs(math.degrees(la) - lat) < 1e-10 and abs(h - alt) < 1e-6
        if abs(lat) < 89.99:
            assert abs(((math.degrees(lo) - plon) + 180) % 360 - 180) < 1e-9


def test_sphere_geodetic_is_geocentric():
    sphere = make_earth("round", radius_m=6.0e6)
    r = sphere.ecef(math.radians(30.0), math.radians(20.0), 1000.0)
    assert abs(np.linalg.norm(r) - 6.001e6) < 1e-6
    lat, lon, alt = sphere.geodetic(r)
    assert math.isclose(math.degrees(lat), 30.0) and math.isclose(math.degrees(lon), 20.0) and abs(alt - 1000) < 1e-6


@pytest.mark.parametrize("azimuth_deg", [0.0, 90.0, 30.0])
def test_launch_frame_is_up_along_azimuth_and_right_against_pymap3d_enu(azimuth_deg):
    lat0, lon0, h0 = 45.5, -73.6, 120.0
    site = LaunchSite(WGS84, math.radians(lat0), math.radians(lon0), h0, math.radians(azimuth_deg))
    a = math.radians(azimuth_deg)
    for lat, lon, alt in ((45.51, -73.6, 150.0), (45.5, -73.58, 100.0), (45.49, -73.61, 2000.0)):
        e, n, u = pymap3d.geodetic2enu(lat, lon, alt, lat0, lon0, h0)
        x = site.to_local(WGS84.ecef(math.radians(lat), math.radians(lon), alt))
        # X0 along the azimuth (clockwise from north), Y0 up, Z0 = X0 x Y0 (to the right)
        expected = (n * math.cos(a) + e * math.sin(a), u, -n * math.sin(a) + e * math.cos(a))
        assert np.allclose(x, expected, atol=1e-6)
        assert np.allclose(site.from_local(x), WGS84.ecef(math.radians(lat), math.radians(lon), alt), atol=1e-6)
    axes = site.axes_ned
    assert np.allclose(np.cross(axes[:, 0], axes[:, 1]), axes[:, 2])  # right-handed


def test_attitude_conversions_are_inverse():
    rng = np.random.default_rng(3)
    for _ in range(50):
        yaw, pitch, roll = rng.uniform(-3.1, 3.1), rng.uniform(-1.5, 1.5), rng.uniform(-3.1, 3.1)
        c = euler_321_matrix(yaw, pitch, roll)
        assert np.allclose(dcm(quaternion_of(c)), c, atol=1e-14)
        assert np.allclose(euler_321_angles(c), (yaw, pitch, roll), atol=1e-12)


# -- the flat Earth: the LTV's gravity, exactly -----------------------------------------------------------------
def test_a_body_on_the_flat_earth_falls_with_g0():
    from ltv_plant.constants import G0

    body = RigidBody(make_earth("flat"), 2.0, np.eye(3), initial=InitialConditions(0.0, 0.0, 500.0), period_s=0.1)
    s = body.initial_state()
    for k in range(50):
        s, out = body.step(k * 0.1, s)
    row = dict(zip(OUTPUT_FIELDS, out))
    assert abs(row["altitude_m"] - (500.0 - 0.5 * G0 * 25.0)) < 1e-9 and abs(row["v_down"] - G0 * 5.0) < 1e-12
    assert row["y"] == pytest.approx(row["altitude_m"], abs=1e-9) and abs(row["v_east"]) < 1e-15


# -- the U.S. 1976 atmosphere -----------------------------------------------------------------------------------
def geometric(h_geopotential):
    return us1976.R0_M * h_geopotential / (us1976.R0_M - h_geopotential)


def test_us1976_is_the_plants_isa_in_the_troposphere():
    for z in np.linspace(0.0, 10999.0, 56):
        assert us1976.density(z) == pytest.approx(isa_density(z), rel=2e-6)  # ISA's exponent 5.25588 is rounded


@pytest.mark.parametrize("h, t_k, p_pa, rho", [  # ISO 2533 / U.S. 1976 tables, geopotential altitude
    (0.0, 288.15, 101325.0, 1.2250),
    (11000.0, 216.65, 22632.06, 0.36392),
    (20000.0, 216.65, 5474.889, 0.088035),
    (25000.0, 221.65, 2511.02, 0.039466),
    (32000.0, 228.65, 868.0187, 0.013225),
    (47000.0, 270.65, 110.9063, 0.0014275),
    (71000.0, 214.65, 3.956420, 6.4211e-5),
])
def test_us1976_matches_the_standard_tables(h, t_k, p_pa, rho):
    air = us1976.air(geometric(h))
    assert air.temperature_k == pytest.approx(t_k, abs=1e-9)
    assert air.pressure_pa == pytest.approx(p_pa, rel=2e-6)
    assert air.density_kgpm3 == pytest.approx(rho, rel=5e-5)


def test_us1976_at_86_km():
    air = us1976.air(86000.0)  # the standard's table: 0.37338 Pa, 6.958e-6 kg/m^3
    assert air.pressure_pa == pytest.approx(0.37338, rel=1e-4)
    assert air.density_kgpm3 == pytest.approx(6.958e-6, rel=2e-4)
    assert us1976.density(90000.0) < air.density_kgpm3


def test_us1976_above_86_km_is_isothermal_and_hydrostatic():
    """Above the standard's top the air is isothermal at the top's temperature: the hydrostatic equation
    dp/dH = -g0' p / (R T) with T constant gives p2 / p1 = exp(-g0' (H2 - H1) / (R T)), and the density
    stays finite and positive to far beyond where a falling temperature would have reached 0 K (183 km)."""
    top = us1976.air(86000.0)
    for z1, z2 in ((86000.0, 120000.0), (150000.0, 400000.0)):
        a, b = us1976.air(z1), us1976.air(z2)
        assert a.temperature_k == b.temperature_k == pytest.approx(top.temperature_k, rel=1e-12)
        dh = us1976.geopotential_altitude(z2) - us1976.geopotential_altitude(z1)
        assert b.pressure_pa / a.pressure_pa == pytest.approx(
            math.exp(-us1976.G0_PRIME * dh / (us1976.R_SPECIFIC * top.temperature_k)), rel=1e-9)
    rho = [us1976.density(z) for z in (183500.0, 500000.0, 2e6)]
    assert all(math.isfinite(r) and r >= 0.0 for r in rho) and rho[0] > rho[1] >= rho[2]


# -- bad specifications -----------------------------------------------------------------------------------------
@pytest.mark.parametrize("override, field", [
    ("earth.radius_m=-6371000", "earth.radius_m"),
    ("earth.model=mars", "earth.model"),
    ("body.latitude_deg=95", "body.latitude_deg"),
    ("site.latitude_deg=-91", "site.latitude_deg"),
    ("body.inertia_products_kgm2=[5,0,0]", "body.inertia"),
    ("body.inertia_kgm2=[1,1,3]", "body.inertia"),
    ("body.euler_deg=[0,95,0]", "body.euler_deg"),
    ("earth.inverse_flattening=1", "earth.inverse_flattening"),  # a polar radius of 0
    ("body.latitude_deg=90", "body.rates_relative_to"),  # with the rates below: NED has no north at a pole
])
def test_bad_earth_or_body_exits_2_naming_the_field_with_no_run_folder(override, field, tmp_path, capsys):
    from ltv.cli import main

    out = tmp_path / "runs"
    code = main(["verify", "scenarios/verify/nesc_06.yaml", "--reference", "tests/data/nesc", "--out", str(out),
                 "--plots", str(tmp_path / "plots"), "--table", str(tmp_path / "v.md"), "--set", override,
                 "--set", "body.rates_relative_to=ned"])
    err = capsys.readouterr().err
    assert code == 2 and field in err and "Traceback" not in err
    assert not out.exists() and not (tmp_path / "plots").exists() and not (tmp_path / "v.md").exists()


def test_keys_lists_the_earth_site_and_body_sections(capsys):
    from ltv.cli import main

    assert main(["keys"]) == 0
    listed = capsys.readouterr().out
    for key in ("earth.model", "earth.radius_m", "earth.j2", "site.azimuth_deg", "body.inertia_products_kgm2",
                "body.clp", "body.wind_shear_ned_per_s", "body.rates_relative_to"):
        assert f"\n{key} " in listed

