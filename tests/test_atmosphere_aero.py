"""ISA atmosphere, sphere drag coefficient and aerodynamic loads (paper 2.5, MODEL_NOTES).

Truths: the check values tabulated in MODEL_NOTES, the US Standard Atmosphere
1976 tables (geometric altitude), the Morrison (2013) formula typed again here,
the paper's own regression of a(V) in (43), and eqs. (22)-(24) evaluated by hand.
"""
from __future__ import annotations

import math

import numpy as np
import pytest

from ltv_plant.aero import sphere_cd
from ltv_plant.atmosphere import density, density_viscosity, viscosity
from ltv_plant.dynamics import IDX, Controls, PlantModel, derivatives, loads
from ltv_plant.plant import InitialConditions, Plant
from ltv_plant.vehicle import VehicleParams

D = 0.6
S_REF = math.pi * D * D / 4.0
X_F = 0.4


def morrison(re):
    """Morrison (2013), typed from MODEL_NOTES (no clamp)."""
    return (24.0 / re + 2.6 * (re / 5.0) / (1.0 + (re / 5.0) ** 1.52)
            + 0.411 * (re / 263000.0) ** -7.94 / (1.0 + (re / 263000.0) ** -8.0)
            + 0.25 * (re / 1.0e6) / (1.0 + re / 1.0e6))


def b_i_eq5(q1, q2, q3, q4):
    return np.array([
        [q4**2 + q1**2 - q2**2 - q3**2, 2 * (q1 * q2 - q3 * q4), 2 * (q3 * q1 + q2 * q4)],
        [2 * (q1 * q2 + q3 * q4), q4**2 + q2**2 - q3**2 - q1**2, 2 * (q2 * q3 - q4 * q1)],
        [2 * (q3 * q1 - q2 * q4), 2 * (q2 * q3 + q4 * q1), q4**2 + q3**2 - q1**2 - q2**2],
    ])


NOSE_UP = (0.0, 0.0, math.sqrt(0.5), math.sqrt(0.5))


# --------------------------------------------------------------------------- atmosphere

def test_isa_check_values_of_model_notes():
    rho0, mu0 = density_viscosity(0.0)
    assert rho0 == pytest.approx(1.2250, abs=5e-5)
    assert mu0 == pytest.approx(1.7894e-5, abs=5e-10)
    assert density(2500.0) == pytest.approx(0.95695, abs=5e-6)


@pytest.mark.parametrize("h,rho,mu", [
    # US Standard Atmosphere 1976, tabulated against geometric altitude
    (1000.0, 1.1117, 1.7579e-5),
    (2000.0, 1.0066, 1.7260e-5),
    (5000.0, 0.73643, 1.6282e-5),
    (10000.0, 0.41351, 1.4577e-5),
])
def test_isa_against_the_standard_atmosphere_tables(h, rho, mu):
    assert density(h) == pytest.approx(rho, rel=6e-5)
    assert viscosity(h) == pytest.approx(mu, rel=6e-5)


def test_isa_formula_and_clamp_below_the_pad():
    # T = 288.15 - 0.0065 H, p = 101325 (T/288.15)^5.25588, rho = p/(R T), H geopotential
    for h in (0.0, 123.0, 400.0, 2400.0):
        hg = 6356766.0 * h / (6356766.0 + h)
        t = 288.15 - 0.0065 * hg
        rho = 101325.0 * (t / 288.15) ** 5.25588 / (287.05287 * t)
        mu = 1.458e-6 * t ** 1.5 / (t + 110.4)
        assert density_viscosity(h) == pytest.approx((rho, mu), rel=1e-12)
    assert density_viscosity(-50.0) == density_viscosity(0.0)
    # density decreases monotonically with altitude
    rho_a = np.array([density_viscosity(float(h))[0] for h in np.linspace(-10.0, 3000.0, 50)])
    assert np.all(np.diff(rho_a[1:]) < 0.0)


# --------------------------------------------------------------------------- drag coefficient

@pytest.mark.parametrize("re,cd", [(1e5, 0.426), (2e5, 0.416), (3e5, 0.173), (4e5, 0.093), (1e6, 0.130)])
def test_cd_at_the_tabulated_reynolds_numbers(re, cd):
    assert sphere_cd(re) == pytest.approx(cd, abs=5e-4)


def test_cd_is_the_morrison_formula_and_is_clamped():
    for re in np.geomspace(1.0, 1e6, 200):
        assert sphere_cd(float(re)) == pytest.approx(morrison(float(re)), rel=1e-12)
    top = morrison(1e6)
    for re in (1.0000001e6, 2e6, 1e7, 1e9):
        assert sphere_cd(re) == pytest.approx(top, rel=1e-12)
    for re in (0.0, 1e-6, 0.5):
        assert sphere_cd(re) == pytest.approx(morrison(1.0), rel=1e-12)


def test_drag_crisis_slope_matches_the_papers_regression_loosely():
    """(43): a = 1 + V dCd/(Cd dV) ~ 1 - 0.5683 V + 0.06409 V^2 - 0.002332 V^3, so a - 1 = -1.53 at
    5 m/s.  With Re = rho V d / mu at sea level (Re(5 m/s) = 2.05e5) Morrison's curve falls through
    the crisis between 4.5 and 8 m/s: the local log-slope at 5 m/s is negative (-0.72) and the mean
    slope over 4-8 m/s is -1.75 -- same sign and magnitude as the paper's regression."""
    a_paper = lambda v: 1 - 0.5683 * v + 0.6409e-1 * v**2 - 0.2332e-2 * v**3  # noqa: E731
    assert a_paper(5.0) - 1.0 == pytest.approx(-1.53, abs=0.01)
    rho, mu = density_viscosity(0.0)
    cd = lambda v: sphere_cd(rho * v * D / mu)  # noqa: E731
    assert rho * 5.0 * D / mu == pytest.approx(2.05e5, rel=0.01)
    eps = 1e-5
    local = (math.log(cd(5.0 * (1 + eps))) - math.log(cd(5.0 * (1 - eps)))) / math.log((1 + eps) / (1 - eps))
    mean = math.log(cd(8.0) / cd(4.0)) / math.log(2.0)
    print(f"\n  a-1 at 5 m/s: paper {a_paper(5.0) - 1:.3f}, Morrison local {local:.3f}, mean 4-8 m/s {mean:.3f}")
    assert -3.0 < local < -0.3
    assert -2.5 < mean < -1.0
    # below the crisis (2 m/s) the slope is small, above it (20 m/s) Cd rises again
    for v, lo, hi in ((2.0, -0.3, 0.3), (20.0, 0.0, 1.0)):
        s = (math.log(cd(v * (1 + eps))) - math.log(cd(v * (1 - eps)))) / math.log((1 + eps) / (1 - eps))
        assert lo < s < hi, (v, s)


# --------------------------------------------------------------------------- aerodynamic loads

def _state(pos, vel, q, rates=(0.0, 0.0, 0.0), mass=100.0):
    return (*pos, *vel, *q, *rates, mass, 0.0, 0.0, 0.0)


def _random_quat(rng):
    q = rng.normal(size=4)
    return tuple(q / np.linalg.norm(q))


@pytest.mark.parametrize("cd_scale", [1.0, 1.13])
def test_drag_opposes_the_air_relative_velocity(cd_scale):
    model = PlantModel(vehicle=VehicleParams(cd_scale=cd_scale), gravity_mps2=0.0)
    rng = np.random.default_rng(3)
    for _ in range(40):
        y = rng.uniform(0.0, 2500.0)
        v = rng.normal(scale=8.0, size=3)
        w = rng.normal(scale=3.0, size=3)
        q = _random_quat(rng)
        x = _state((1.0, y, -2.0), v, q)
        aero_body, thrust, _, sf, acc, *_ = loads(x, Controls(0.0, 0.0, 0.0, 0.0, *w), model)
        assert thrust == (0.0, 0.0, 0.0)
        vr = v - w
        hg = 6356766.0 * y / (6356766.0 + y)
        t = 288.15 - 0.0065 * hg
        rho = 101325.0 * (t / 288.15) ** 5.25588 / (287.05287 * t)
        mu = 1.458e-6 * t ** 1.5 / (t + 110.4)
        speed = np.linalg.norm(vr)
        re = rho * speed * D / mu
        cd = cd_scale * morrison(min(max(re, 1.0), 1e6))
        f_expect = -0.5 * rho * S_REF * cd * speed * vr  # local frame
        f_local = b_i_eq5(*q) @ np.array(aero_body)
        np.testing.assert_allclose(f_local, f_expect, rtol=1e-11, atol=1e-13)
        # magnitude 0.5 rho S Cd |Vr|^2, direction exactly -Vr
        assert np.linalg.norm(aero_body) == pytest.approx(0.5 * rho * S_REF * cd * speed**2, rel=1e-11)
        assert np.dot(f_local, vr) / (np.linalg.norm(f_local) * speed) == pytest.approx(-1.0, abs=1e-12)
        # no gravity and no thrust: the acceleration is the drag over the mass
        np.testing.assert_allclose(acc, f_expect / 100.0, rtol=1e-11, atol=1e-14)
        np.testing.assert_allclose(np.array(sf), np.array(aero_body) / 100.0, rtol=1e-12, atol=1e-15)


def test_wind_equal_to_the_vehicle_velocity_gives_no_aero_force():
    model = PlantModel()
    rng = np.random.default_rng(11)
    for _ in range(10):
        v = tuple(rng.normal(scale=10.0, size=3))
        x = _state((0.0, 300.0, 0.0), v, _random_quat(rng))
        aero, _, moment, *_ = loads(x, Controls(0.0, 0.0, 0.0, 0.0, *v), model)
        assert aero == (0.0, 0.0, 0.0) and moment == (0.0, 0.0, 0.0)
        d = derivatives(x, Controls(0.0, 0.0, 0.0, 0.0, *v), model)
        assert (d[IDX["vx"]], d[IDX["vy"]], d[IDX["vz"]]) == pytest.approx((0.0, -9.80665, 0.0), abs=1e-15)
    # and the same state in still air does feel a force
    aero, *_ = loads(x, Controls(0.0, 0.0, 0.0, 0.0), model)
    assert np.linalg.norm(aero) > 1.0


def test_aero_moments_follow_eq24():
    """L^A = 0, M^A = -x_F Z^A, N^A = x_F Y^A (focus x_F ahead of the CM)."""
    model = PlantModel()
    rng = np.random.default_rng(5)
    for _ in range(20):
        x = _state((0.0, rng.uniform(0, 2000), 0.0), rng.normal(scale=10.0, size=3), _random_quat(rng))
        (xa, ya, za), _, (l, m, n), *_ = loads(x, Controls(0.0, 0.0, 0.0, 0.0), model)
        assert l == 0.0
        assert m == pytest.approx(-X_F * za, rel=1e-14, abs=1e-15)
        assert n == pytest.approx(X_F * ya, rel=1e-14, abs=1e-15)
        # the moment of a force F applied at r = (x_F, 0, 0): r x F
        np.testing.assert_allclose(np.cross([X_F, 0.0, 0.0], [xa, ya, za]), (l, m, n), atol=1e-13)


def _angle_of_attack(x):
    """Angle between the body x axis and the air-relative velocity (no wind)."""
    nose = b_i_eq5(*x[IDX["q1"]:IDX["q4"] + 1])[:, 0]
    v = np.array(x[IDX["vx"]:IDX["vz"] + 1])
    return math.acos(np.clip(nose @ v / np.linalg.norm(v), -1.0, 1.0))


@pytest.mark.parametrize("focus,unstable", [(X_F, True), (-X_F, False)])
def test_focus_ahead_of_the_cm_is_statically_unstable(focus, unstable):
    """Nose up, flying up at 15 m/s with a 2 deg angle of attack (velocity tilted to +X), no gravity,
    no thrust (so drag never turns the velocity).  In the pitch plane alpha'' = N/C with
    N = x_F Y^A = x_F k V sin(alpha), k = rho S Cd V / 2: alpha = alpha0 cosh(sigma t),
    sigma^2 = x_F k V / C, for the focus ahead of the CM (it grows), and alpha0 cos(sigma t)
    for the focus behind it (it swings back)."""
    v0, a0 = 15.0, math.radians(2.0)
    veh = VehicleParams(focus_offset_m=focus)
    plant = Plant(PlantModel(vehicle=veh, gravity_mps2=0.0),
                  InitialConditions((0.0, 500.0, 0.0), (v0 * math.sin(a0), v0 * math.cos(a0), 0.0), 90.0,
                                    throttle=0.0))
    s = plant.initial_state()
    assert _angle_of_attack(s.x) == pytest.approx(a0, abs=1e-12)
    # initial pitch acceleration: N = x_F Y^A with Y^A = -k v_body, v_body = -V sin(alpha) < 0
    d = derivatives(s.x, Controls(0.0, 0.0, 0.0, 0.0), plant.model)
    assert (d[IDX["r"]] > 0.0) == unstable  # r > 0: nose from +Y towards -X, away from the velocity
    rho, mu = density_viscosity(500.0)
    k = 0.5 * rho * S_REF * morrison(rho * v0 * D / mu) * v0
    sigma2 = focus * k * v0 / 15.0  # C = 15 kg m^2 (Table 12, full)
    assert d[IDX["r"]] == pytest.approx(sigma2 * math.sin(a0), rel=1e-9)
    u = Controls(0.0, 0.0, 0.0, 0.0)
    t_end = 4.0
    while s.t < t_end - 1e-9:
        s, _ = plant.step(s.t, s, u)
    a1 = _angle_of_attack(s.x)
    w = math.sqrt(abs(sigma2)) * t_end
    expect = a0 * (math.cosh(w) if unstable else abs(math.cos(w)))
    assert a1 == pytest.approx(expect, rel=0.03)  # small-angle, constant-speed theory
    assert (a1 > 1.5 * a0) if unstable else (a1 < 0.5 * a0)
