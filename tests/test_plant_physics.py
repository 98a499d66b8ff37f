"""Physics of the 6DOF plant (paper section 2, Table 12) against independent truths.

Every expected value is computed here, by hand, from the paper's equations or a
conservation law -- never from the plant's own output:

* vacuum fall: the parabola y0 + v0 t - g t^2/2;
* hover: the trim throttle m g / T0 and the rocket equation for the drift as the mass drops;
* torque-free spin: angular momentum (local frame) and rotational energy conserved,
  and the closed-form precession of an axisymmetric body;
* eq. (3)/(5): A_I typed again here and built from axis/angle (eq. 1), B_I = A_I^T;
* eq. (7): mass m0 - T0 delta t / (Isp g0), burnout time and the rocket-equation delta-v;
* eq. (26)-(28): signs and values of the TVC moments;
* terminal velocity of a falling vehicle from Morrison's Cd and the ISA density;
* touchdown time and speed of a vacuum fall; the pad and lift-off.
"""
from __future__ import annotations

import math

import numpy as np
import pytest

from ltv_plant.dynamics import IDX, Controls, PlantModel, derivatives, loads
from ltv_plant.plant import InitialConditions, Plant
from ltv_plant.quaternion import rotation_body_to_local, rotation_local_to_body
from ltv_plant.vehicle import VehicleParams

# The paper's numbers (section 5.1, Table 12) and the constants of MODEL_NOTES, typed here.
G0 = 9.80665
T0 = 1200.0
ISP = 230.0
M0, M_PROP = 100.0, 70.0
M_DRY = M0 - M_PROP
XCM0, XCM1 = 0.666, 0.456
L_REF = 1.0
X_F = 0.4
D = 0.6
S_REF = math.pi * D * D / 4.0
INERTIA_FULL = (10.0, 15.0, 15.0)
INERTIA_DRY = (3.0, 7.0, 7.0)

OFF = Controls(0.0, 0.0, 0.0, 0.0)


# --------------------------------------------------------------------------- helpers

def with_(x, **values):
    """A copy of the state tuple with named components replaced."""
    x = list(x)
    for k, v in values.items():
        x[IDX[k]] = float(v)
    return tuple(x)


def fly(plant: Plant, state, u: Controls, t_end: float, every=None):
    """Step the plant to t_end (or touchdown); optionally record every period."""
    rows = []
    while state.t < t_end - 1e-9 and not state.landed:
        state, _ = plant.step(state.t, state, u)
        if every is not None:
            rows.append((state.t, state))
    return state, rows


def a_i_eq3(q1, q2, q3, q4):
    """Eq. (3) of the paper, typed again."""
    return np.array([
        [q4**2 + q1**2 - q2**2 - q3**2, 2 * (q1 * q2 + q3 * q4), 2 * (q3 * q1 - q2 * q4)],
        [2 * (q1 * q2 - q3 * q4), q4**2 + q2**2 - q3**2 - q1**2, 2 * (q2 * q3 + q4 * q1)],
        [2 * (q3 * q1 + q2 * q4), 2 * (q2 * q3 - q4 * q1), q4**2 + q3**2 - q1**2 - q2**2],
    ])


def b_i_eq5(q1, q2, q3, q4):
    """Eq. (5) of the paper, typed again (not as the transpose of eq. (3))."""
    return np.array([
        [q4**2 + q1**2 - q2**2 - q3**2, 2 * (q1 * q2 - q3 * q4), 2 * (q3 * q1 + q2 * q4)],
        [2 * (q1 * q2 + q3 * q4), q4**2 + q2**2 - q3**2 - q1**2, 2 * (q2 * q3 - q4 * q1)],
        [2 * (q3 * q1 - q2 * q4), 2 * (q2 * q3 + q4 * q1), q4**2 + q3**2 - q1**2 - q2**2],
    ])


def quat(axis, angle):
    """Eq. (1): q = (e sin(sigma/2), cos(sigma/2))."""
    e = np.asarray(axis, float) / np.linalg.norm(axis)
    return (*(e * math.sin(angle / 2.0)), math.cos(angle / 2.0))


NOSE_UP = quat((0, 0, 1), math.pi / 2)  # theta = 90 deg: q3 = q4 = sqrt(2)/2 (MODEL_NOTES)


def isa(h):
    """ISA troposphere at geometric altitude h (via geopotential altitude) and Sutherland's law."""
    hg = 6356766.0 * h / (6356766.0 + h)
    t = 288.15 - 0.0065 * hg
    p = 101325.0 * (t / 288.15) ** 5.25588
    return p / (287.05287 * t), 1.458e-6 * t**1.5 / (t + 110.4)


def morrison(re):
    """Morrison (2013) sphere Cd, clamped to Re in [1, 1e6] as documented by the project."""
    re = min(max(re, 1.0), 1.0e6)
    return (24.0 / re + 2.6 * (re / 5.0) / (1.0 + (re / 5.0) ** 1.52)
            + 0.411 * (re / 263000.0) ** -7.94 / (1.0 + (re / 263000.0) ** -8.0)
            + 0.25 * (re / 1.0e6) / (1.0 + re / 1.0e6))


def drag(v, h, d=D):
    rho, mu = isa(h)
    return 0.5 * rho * (math.pi * d * d / 4.0) * morrison(rho * v * d / mu) * v * v


# --------------------------------------------------------------------------- translation

def test_vacuum_fall_is_the_parabola():
    g = G0
    p0, v0 = (3.0, 500.0, -2.0), (1.5, 4.0, -0.5)
    plant = Plant(PlantModel(aerodynamics=False), InitialConditions(p0, v0, 90.0, throttle=0.0))
    state, rows = fly(plant, plant.initial_state(), OFF, 8.0, every=True)
    assert len(rows) == 400
    for t, s in rows:
        x = s.x
        expect_pos = (p0[0] + v0[0] * t, p0[1] + v0[1] * t - 0.5 * g * t * t, p0[2] + v0[2] * t)
        expect_vel = (v0[0], v0[1] - g * t, v0[2])
        for i in range(3):
            assert x[i] == pytest.approx(expect_pos[i], rel=1e-9, abs=1e-9)
            assert x[3 + i] == pytest.approx(expect_vel[i], rel=1e-9, abs=1e-9)
        assert x[IDX["mass"]] == M0  # engine off: no mass flow at all
        assert x[IDX["q3"]] == pytest.approx(NOSE_UP[2], abs=1e-15)
    assert not state.landed and not state.on_pad


def test_default_initial_throttle_is_the_hover_trim():
    x = Plant().initial_state().x
    assert x[IDX["throttle"]] == pytest.approx(M0 * G0 / T0, rel=1e-15)
    assert x[IDX["mass"]] == M0
    assert x[IDX["y"]] == 0.1 and x[IDX["vy"]] == 0.1  # section 5.2
    assert (x[IDX["q3"]], x[IDX["q4"]]) == pytest.approx((math.sqrt(0.5), math.sqrt(0.5)), abs=1e-15)


@pytest.mark.parametrize("aero", [False, True])
def test_hover_throttle_gives_zero_acceleration(aero):
    hover = M0 * G0 / T0
    x = (0.0, 20.0, 0.0, 0.0, 0.0, 0.0, *NOSE_UP, 0.0, 0.0, 0.0, M0, hover, 0.0, 0.0)
    d = derivatives(x, Controls(hover, 0.0, 0.0, 0.0), PlantModel(aerodynamics=aero))
    for name in ("vx", "vy", "vz", "p", "q", "r", "throttle", "gimbal_n", "gimbal_m"):
        assert abs(d[IDX[name]]) < 1e-12, name
    assert d[IDX["mass"]] == pytest.approx(-hover * T0 / (ISP * G0), rel=1e-14)


def test_hover_drift_follows_the_rocket_equation():
    """Constant hover thrust T = m0 g on a lightening vehicle: vy = c ln(m0/m) - g t, c = Isp g0,
    y = y0 + c (m0 - m + m ln(m/m0)) / mdot - g t^2/2 -- the altitude 'hold' drifts up by that."""
    hover = M0 * G0 / T0
    mdot = hover * T0 / (ISP * G0)
    c = ISP * G0
    y0 = 20.0
    model = PlantModel(aerodynamics=False)
    plant = Plant(model, InitialConditions((0, y0, 0), (0, 0, 0), 90.0, throttle=hover))
    u = Controls(hover, 0.0, 0.0, 0.0)
    _, rows = fly(plant, plant.initial_state(), u, 3.0, every=True)
    for t, s in rows:
        m = M0 - mdot * t
        assert s.x[IDX["mass"]] == pytest.approx(m, abs=1e-10)
        assert s.x[IDX["vy"]] == pytest.approx(c * math.log(M0 / m) - G0 * t, abs=1e-9)
        assert s.x[IDX["y"]] == pytest.approx(y0 + c * (M0 - m + m * math.log(m / M0)) / mdot - 0.5 * G0 * t * t,
                                              abs=1e-9)
    drift = rows[-1][1].x[IDX["y"]] - y0
    assert 0.15 < drift < 0.25  # ~ g mdot t^3 / (6 m0) = 0.19 m after 3 s

    # With drag on, the slow climb (vy <= 0.2 m/s) adds at most a drag deceleration D(0.2)/m:
    # |dy| <= D(vmax)/m * t^2/2, with D from Morrison's Cd (drag grows with V in this range).
    vmax = c * math.log(M0 / (M0 - mdot * 3.0)) - G0 * 3.0
    bound = drag(vmax, y0) / (M0 - mdot * 3.0) * 0.5 * 3.0**2
    plant_aero = Plant(PlantModel(), plant.initial)
    end_aero, _ = fly(plant_aero, plant_aero.initial_state(), u, 3.0)
    end_vac = rows[-1][1]
    dy = end_vac.x[IDX["y"]] - end_aero.x[IDX["y"]]
    assert 0.0 < dy <= bound
    assert bound < 1e-3


# --------------------------------------------------------------------------- rotation

def _h_local_and_energy(x, inertia):
    j = np.diag(inertia)
    w = np.array([x[IDX["p"]], x[IDX["q"]], x[IDX["r"]]])
    b = b_i_eq5(*x[IDX["q1"]:IDX["q4"] + 1])
    return b @ (j @ w), 0.5 * w @ j @ w


def test_torque_free_spin_conserves_momentum_and_energy():
    """No thrust, no aero, no gravity, A != B != C: h = B_I J w and w.J.w/2 are constants."""
    inertia = (10.0, 15.0, 21.0)  # Table 12 has B = C; C is made distinct for a general (tumbling) spin
    veh = VehicleParams(inertia_initial_kgm2=inertia, inertia_final_kgm2=(3.0, 7.0, 9.0))
    plant = Plant(PlantModel(vehicle=veh, gravity_mps2=0.0, aerodynamics=False),
                  InitialConditions((0, 100, 0), (0, 0, 0), 90.0, throttle=0.0))
    q0 = quat((0.3, -0.5, 0.8), 1.1)
    s = plant.initial_state()
    s = s._replace(x=with_(s.x, q1=q0[0], q2=q0[1], q3=q0[2], q4=q0[3], p=0.9, q=-0.35, r=0.5))
    h0, e0 = _h_local_and_energy(s.x, inertia)
    # the rates really tumble: q changes sign (not a steady spin)
    q_signs = set()
    for _ in range(12):  # 12 x 10 s, many nutation periods (2 pi / |w| ~ 6 s)
        s, _ = fly(plant, s, OFF, s.t + 10.0)
        h, e = _h_local_and_energy(s.x, inertia)
        assert np.linalg.norm(h - h0) < 1e-9 * np.linalg.norm(h0)
        assert e == pytest.approx(e0, rel=1e-9)
        qn = math.sqrt(sum(s.x[IDX[k]] ** 2 for k in ("q1", "q2", "q3", "q4")))
        assert abs(qn - 1.0) < 1e-9  # RK4 error vs the norm control (gain 1/s): ~1e-10
        q_signs.add(s.x[IDX["q"]] > 0)
        assert s.x[IDX["mass"]] == M0  # constant mass: A, B, C constant
        assert s.x[:6] == (0.0, 100.0, 0.0, 0.0, 0.0, 0.0)  # no force, CM at rest
    assert q_signs == {True, False}


def test_axisymmetric_spin_precesses_at_the_analytic_rate():
    """Table 12 (A = 10, B = C = 15): p constant, (q, r) rotate at lambda = p (A - C)/C."""
    a, _, c = INERTIA_FULL
    plant = Plant(PlantModel(gravity_mps2=0.0, aerodynamics=False),
                  InitialConditions((0, 100, 0), (0, 0, 0), 90.0, throttle=0.0))
    p0, q0, r0 = 2.0, 0.3, -0.2
    s = plant.initial_state()
    s = s._replace(x=with_(s.x, p=p0, q=q0, r=r0))
    lam = p0 * (a - c) / c
    _, rows = fly(plant, s, OFF, 30.0, every=True)
    for t, st in rows[::50]:
        assert st.x[IDX["p"]] == pytest.approx(p0, abs=1e-12)
        assert st.x[IDX["q"]] == pytest.approx(q0 * math.cos(lam * t) - r0 * math.sin(lam * t), abs=1e-9)
        assert st.x[IDX["r"]] == pytest.approx(r0 * math.cos(lam * t) + q0 * math.sin(lam * t), abs=1e-9)


def test_rotation_matrices_are_eq3_and_eq5():
    rng = np.random.default_rng(7)
    for _ in range(50):
        axis = rng.normal(size=3)
        sigma = rng.uniform(-math.pi, math.pi)
        q = quat(axis, sigma)
        a = np.array(rotation_local_to_body(*q))
        b = np.array(rotation_body_to_local(*q))
        np.testing.assert_allclose(a, a_i_eq3(*q), atol=1e-15)
        np.testing.assert_allclose(b, b_i_eq5(*q), atol=1e-15)
        np.testing.assert_allclose(b, a.T, atol=1e-15)
        np.testing.assert_allclose(a @ a.T, np.eye(3), atol=1e-14)
        assert np.linalg.det(a) == pytest.approx(1.0, abs=1e-14)
        # A_I is the passive rotation by sigma about e (Rodrigues): cos s I + (1 - cos s) e e^T - sin s [e x]
        e = axis / np.linalg.norm(axis)
        ex = np.array([[0, -e[2], e[1]], [e[2], 0, -e[0]], [-e[1], e[0], 0]])
        rod = math.cos(sigma) * np.eye(3) + (1 - math.cos(sigma)) * np.outer(e, e) - math.sin(sigma) * ex
        np.testing.assert_allclose(a, rod, atol=1e-14)
        # the rotation axis is the same vector in both frames
        np.testing.assert_allclose(a @ e, e, atol=1e-14)
    # theta = 90 deg: body x (the nose) points along local Y (up)
    np.testing.assert_allclose(np.array(rotation_body_to_local(*NOSE_UP)) @ [1, 0, 0], [0, 1, 0], atol=1e-15)


def test_quaternion_kinematics_turn_the_body_about_its_rate_axis():
    """Eq. (16): a constant body rate w for time t turns the body by |w| t about w (same axis in
    both frames): q(t) = q0 (x) (e sin(|w|t/2), cos(|w|t/2)), checked through the matrices."""
    plant = Plant(PlantModel(gravity_mps2=0.0, aerodynamics=False, vehicle=VehicleParams(
        inertia_initial_kgm2=(12.0, 12.0, 12.0))), InitialConditions((0, 100, 0), (0, 0, 0), 90.0, throttle=0.0))
    w = np.array([0.4, -0.7, 0.25])  # spherical inertia: no gyroscopic term, w stays constant
    s = plant.initial_state()
    s = s._replace(x=with_(s.x, p=w[0], q=w[1], r=w[2]))
    s, _ = fly(plant, s, OFF, 5.0)
    a0 = a_i_eq3(*NOSE_UP)
    turn = a_i_eq3(*quat(w, np.linalg.norm(w) * 5.0))  # local->body of the body turned about w
    np.testing.assert_allclose(a_i_eq3(*s.x[IDX["q1"]:IDX["q4"] + 1]), turn @ a0, atol=1e-10)


# --------------------------------------------------------------------------- mass, burnout

def test_mass_follows_the_isp_integral():
    delta = 0.6
    plant = Plant(PlantModel(gravity_mps2=0.0, aerodynamics=False),
                  InitialConditions((0, 100, 0), (0, 0, 0), 90.0, throttle=delta))
    _, rows = fly(plant, plant.initial_state(), Controls(delta, 0.0, 0.0, 0.0), 20.0, every=True)
    for t, s in rows:
        assert s.x[IDX["mass"]] == pytest.approx(M0 - T0 * delta * t / (ISP * G0), abs=1e-10)
        assert s.x[IDX["throttle"]] == pytest.approx(delta, abs=1e-15)


def test_burnout_stops_the_thrust_at_the_dry_mass():
    """Full throttle in vacuum without gravity: burnout at t_b = m_p Isp g0 / T0, then the
    mass stays at dry, thrust is 0, and the delta-v is the rocket equation's c ln(m0/m_dry)."""
    t_b = M_PROP * ISP * G0 / T0  # 131.57 s
    plant = Plant(PlantModel(gravity_mps2=0.0, aerodynamics=False),
                  InitialConditions((0, 100, 0), (0, 0, 0), 90.0, throttle=1.0))
    u = Controls(1.0, 0.0, 0.0, 0.0)
    before, _ = fly(plant, plant.initial_state(), u, 131.0)
    assert math.isnan(before.fuel_out_time_s)
    assert loads(before.x, u, plant.model)[7] == pytest.approx(T0)
    s, _ = fly(plant, before, u, 140.0)
    h = plant.dt_s
    assert t_b - 1e-9 <= s.fuel_out_time_s <= t_b + h  # within one substep (the split step gives ~1e-11)
    assert s.fuel_out_time_s == pytest.approx(t_b, abs=1e-6)
    assert s.x[IDX["mass"]] == M_DRY
    out_loads = loads(s.x, u, plant.model)
    assert out_loads[7] == 0.0 and out_loads[1] == (0.0, 0.0, 0.0)
    _, out = plant.step(s.t, s, u)
    assert out.thrust_n == 0.0
    c = ISP * G0
    assert s.x[IDX["vy"]] == pytest.approx(c * math.log(M0 / M_DRY), rel=1e-9)  # 2715 m/s
    later, _ = fly(plant, s, u, 145.0)
    assert later.x[IDX["vy"]] == s.x[IDX["vy"]] and later.x[IDX["mass"]] == M_DRY
    assert later.fuel_out_time_s == s.fuel_out_time_s


def test_mass_properties_are_linear_in_mass_between_table12_rows():
    veh = VehicleParams()
    model = PlantModel(gravity_mps2=0.0, aerodynamics=False)
    for m in (M0, 82.5, 51.0, M_DRY + 1e-6):  # at the dry mass itself the engine is out
        s = (M0 - m) / (M0 - M_DRY)  # 0 full, 1 dry
        xcm = XCM0 + s * (XCM1 - XCM0)
        inertia = [i0 + s * (i1 - i0) for i0, i1 in zip(INERTIA_FULL, INERTIA_DRY)]
        x = (0, 10, 0, 0, 0, 0, *NOSE_UP, 0.0, 0.0, 0.0, m, 1.0, 0.05, 0.0)
        _, _, moment, _, _, (ia, ib, ic), _, _ = loads(x, OFF, model)
        assert (ia, ib, ic) == pytest.approx(inertia, rel=1e-14)
        # x_T = x_cm - l from the thrust moment N = x_T Y^T, Y^T = -T0 sin(0.05)
        assert moment[2] / (-T0 * math.sin(0.05)) == pytest.approx(xcm - L_REF, rel=1e-12)
    assert veh.mass_dry_kg == M_DRY


# --------------------------------------------------------------------------- TVC signs

@pytest.mark.parametrize("mass", [M0, 65.0])
def test_tvc_moment_signs_and_values_follow_eq26_28(mass):
    model = PlantModel(gravity_mps2=0.0, aerodynamics=False)
    s = (M0 - mass) / (M0 - M_DRY)
    x_t = XCM0 + s * (XCM1 - XCM0) - L_REF  # eq. (28)
    assert x_t < 0.0
    b, c = (i0 + s * (i1 - i0) for i0, i1 in zip(INERTIA_FULL[1:], INERTIA_DRY[1:]))
    dt, dn, dm = 0.9, math.radians(3.0), math.radians(-2.0)
    base = (0.0, 50.0, 0.0, 0.0, 0.0, 0.0, *NOSE_UP, 0.0, 0.0, 0.0, mass)

    # positive delta_n alone: Y^T = -T sin(dn) < 0, N = x_T Y^T > 0, r-dot > 0 (pitch up)
    x = (*base, dt, abs(dn), 0.0)
    xa, thrust, (l, m, n), *_ = loads(x, OFF, model)
    yt = -dt * T0 * math.sin(abs(dn))
    assert thrust == pytest.approx((dt * T0 * math.cos(abs(dn)), yt, 0.0), abs=1e-12)
    assert n == pytest.approx(x_t * yt, rel=1e-12) and n > 0.0
    assert l == 0.0 and m == pytest.approx(0.0, abs=1e-12)
    d = derivatives(x, OFF, model)
    assert d[IDX["r"]] == pytest.approx(x_t * yt / c, rel=1e-12) and d[IDX["r"]] > 0.0
    # r > 0 turns the nose from local +Y towards local -X (theta grows past 90 deg): dq3/dt = q4 r / 2 > 0
    # and the thrust pushes the CM towards +X (body -y = local +X at theta = 90 deg)
    assert d[IDX["vx"]] == pytest.approx(-yt / mass, rel=1e-12) and d[IDX["vx"]] > 0.0

    # positive delta_m alone: Z^T = T sin(dm) > 0, M = -x_T Z^T > 0, q-dot > 0
    x = (*base, dt, 0.0, abs(dm))
    _, thrust, (l, m, n), *_ = loads(x, OFF, model)
    zt = dt * T0 * math.sin(abs(dm))
    assert thrust[2] == pytest.approx(zt, rel=1e-12)
    assert m == pytest.approx(-x_t * zt, rel=1e-12) and m > 0.0
    assert n == pytest.approx(0.0, abs=1e-12)
    assert derivatives(x, OFF, model)[IDX["q"]] == pytest.approx(-x_t * zt / b, rel=1e-12)

    # both at once: eq. (26) couples them through cos(dm)
    x = (*base, dt, dn, dm)
    _, thrust, (l, m, n), *_ = loads(x, OFF, model)
    expect = (dt * T0 * math.cos(dm) * math.cos(dn), -dt * T0 * math.cos(dm) * math.sin(dn), dt * T0 * math.sin(dm))
    assert thrust == pytest.approx(expect, rel=1e-12)
    assert (m, n) == pytest.approx((-x_t * expect[2], x_t * expect[1]), rel=1e-12)


def test_roll_moment_is_eq35():
    model = PlantModel(gravity_mps2=0.0, aerodynamics=False)
    x = (0.0, 50.0, 0.0, 0.0, 0.0, 0.0, *NOSE_UP, 0.0, 0.0, 0.0, M0, 0.0, 0.0, 0.0)
    for dl in (-1.0, 0.0, 1.0):
        l = loads(x, Controls(0.0, 0.0, 0.0, dl), model)[2][0]
        assert l == pytest.approx(5.0 * D * dl, abs=1e-15)  # L^T = R d delta_l, R = 5 N
        dp = derivatives(x, Controls(0.0, 0.0, 0.0, dl), model)[IDX["p"]]
        assert dp == pytest.approx(5.0 * D * dl / INERTIA_FULL[0], abs=1e-15)


# --------------------------------------------------------------------------- terminal velocity

def _terminal_velocity(mass, h, d=D, v=50.0):
    """Fixed point V = sqrt(2 m g / (rho S Cd(Re(V)))) at altitude h."""
    rho, mu = isa(h)
    s = math.pi * d * d / 4.0
    for _ in range(500):
        v_new = math.sqrt(2.0 * mass * G0 / (rho * s * morrison(rho * v * d / mu)))
        if abs(v_new - v) < 1e-13 * v:
            return v_new
        v = v_new
    raise AssertionError("no convergence")


def _roots_of_weight_minus_drag(mass, h, d=D):
    """Sign changes of m g - D(V) on a fine V grid: the consistent terminal velocities."""
    vs = np.geomspace(0.01, 400.0, 20000)
    f = np.array([mass * G0 - drag(v, h, d) for v in vs])
    return vs[1:][np.sign(f[1:]) != np.sign(f[:-1])]


def test_dry_vehicle_terminal_velocity_zero_acceleration():
    """Dry vehicle (30 kg), engine off: above the drag crisis (Re > 1e6, Cd clamped at Cd(1e6)).
    There is a single consistent solution; at it the vertical acceleration vanishes."""
    model = PlantModel()
    for h in (500.0, 2000.0, 4000.0):
        roots = _roots_of_weight_minus_drag(M_DRY, h)
        assert len(roots) == 1
        vt = _terminal_velocity(M_DRY, h)
        assert vt == pytest.approx(roots[0], rel=1e-3)
        assert 100.0 < vt < 140.0
        x = (0.0, h, 0.0, 0.0, -vt, 0.0, *NOSE_UP, 0.0, 0.0, 0.0, M_DRY, 0.0, 0.0, 0.0)
        d = derivatives(x, OFF, model)
        assert abs(d[IDX["vy"]]) < 1e-9
        assert abs(d[IDX["vx"]]) < 1e-12 and abs(d[IDX["vz"]]) < 1e-12
        # 1 % slower -> accelerates down, 1 % faster -> decelerates: a stable equilibrium
        assert derivatives(with_(x, vy=-0.99 * vt), OFF, model)[IDX["vy"]] < 0.0
        assert derivatives(with_(x, vy=-1.01 * vt), OFF, model)[IDX["vy"]] > 0.0


def test_dry_vehicle_drop_settles_on_the_quasi_steady_terminal_velocity():
    """Dropped from rest at 9 km.  At constant density v = Vt tanh(g t/Vt): the deficit decays as
    2 Vt exp(-2 g t/Vt).  Here the air thickens as it falls, so Vt(y) drops and the speed lags
    above it by the quasi-steady tau |dVt/dt|, tau = Vt/(2 g).  After 55 s (~8 tau) the speed is
    the hand-computed Vt(y) + lag, within a quarter of the lag plus the residual transient."""
    h0, t_end = 9000.0, 55.0
    plant = Plant(PlantModel(), InitialConditions((0, h0, 0), (0, 0, 0), 90.0, throttle=0.0))
    s = plant.initial_state()
    s = s._replace(x=with_(s.x, mass=M_DRY))
    s, _ = fly(plant, s, OFF, t_end)
    y, v = s.x[IDX["y"]], -s.x[IDX["vy"]]
    assert 1000.0 < y < 4000.0
    vt = _terminal_velocity(M_DRY, y)
    dvt_dy = (_terminal_velocity(M_DRY, y + 1.0) - _terminal_velocity(M_DRY, y - 1.0)) / 2.0
    lag = vt / (2.0 * G0) * dvt_dy * v
    vt0 = _terminal_velocity(M_DRY, h0)  # the slowest decay on the way down
    transient = 2.0 * vt0 * math.exp(-2.0 * G0 * t_end / vt0)
    assert lag / vt > 0.02  # a real effect here, not a rounding
    assert v == pytest.approx(vt + lag, abs=0.25 * lag + transient)  # ~2 % of the speed
    assert abs(v - vt) > 0.5 * lag  # and the lag is visible: not already equal to Vt(y)


def test_light_probe_settles_on_the_subcritical_terminal_velocity():
    """A 0.1 kg, 0.6 m sphere settles at ~3.8 m/s (Re ~ 1.5e5, below the drag crisis, Cd ~ 0.45
    from the unclamped formula); tau = 0.2 s, so after 6 s it is settled and quasi-steady."""
    veh = VehicleParams(mass_initial_kg=0.2, propellant_kg=0.1)
    plant = Plant(PlantModel(vehicle=veh), InitialConditions((0, 1000.0, 0), (0, 0, 0), 90.0, throttle=0.0))
    s = plant.initial_state()
    s = s._replace(x=with_(s.x, mass=0.1))
    roots = _roots_of_weight_minus_drag(0.1, 1000.0)
    assert len(roots) == 1  # single consistent solution
    s, _ = fly(plant, s, OFF, 6.0)
    y, v = s.x[IDX["y"]], -s.x[IDX["vy"]]
    vt = _terminal_velocity(0.1, y, v=1.0)
    rho, mu = isa(y)
    assert 1.2e5 < rho * vt * D / mu < 1.8e5
    assert v == pytest.approx(vt, rel=1e-4)


# --------------------------------------------------------------------------- touchdown, pad

@pytest.mark.parametrize("period,substeps", [(0.02, 2), (0.5, 1), (0.37, 3)])
def test_touchdown_time_and_speed_are_analytic(period, substeps):
    h0, v0, vx = 37.3, 4.2, 1.3
    g = G0
    t_td = (v0 + math.sqrt(v0 * v0 + 2.0 * g * h0)) / g
    v_td = math.sqrt(v0 * v0 + 2.0 * g * h0)
    plant = Plant(PlantModel(aerodynamics=False), InitialConditions((0.0, h0, 0.0), (vx, v0, 0.0), 90.0, throttle=0.0),
                  period_s=period, substeps=substeps)
    s0 = plant.initial_state()
    assert s0.armed
    s, _ = fly(plant, s0, OFF, 100.0)
    assert s.landed and s.touchdown is not None
    td = s.touchdown
    assert td.time_s == pytest.approx(t_td, rel=1e-9)
    assert s.t == td.time_s
    x = td.state
    assert x[IDX["y"]] == 0.0
    assert -x[IDX["vy"]] == pytest.approx(v_td, rel=1e-9)
    assert x[IDX["x"]] == pytest.approx(vx * t_td, rel=1e-9)
    # frozen afterwards
    later, _ = plant.step(s.t, s, OFF)
    assert later.landed and later.x == s.x and later.touchdown == td


def test_vehicle_on_the_pad_with_no_thrust_stays_put():
    model = PlantModel()
    plant = Plant(model, InitialConditions((0.0, 0.0, 0.0), (0.0, 0.0, 0.0), 90.0, throttle=0.0))
    s0 = plant.initial_state()
    assert s0.on_pad and not s0.armed
    s, _ = fly(plant, s0, OFF, 5.0)
    assert s.on_pad and not s.landed
    assert s.x == s0.x
    _, out = plant.step(s.t, s, OFF)
    assert out.accel_local == (0.0, 0.0, 0.0)


def test_tilted_vehicle_on_the_pad_with_thrust_just_below_its_weight_stays_put():
    """Pitch 85 deg, gimbal deflected, thrust 97 % of the weight: the vertical thrust is below
    m g, so the pad holds it -- no translation, no rotation -- while propellant burns."""
    th = math.radians(85.0)
    delta = 0.97 * M0 * G0 / T0
    plant = Plant(PlantModel(), InitialConditions((0.0, 0.0, 0.0), (0.0, 0.0, 0.0), 85.0, throttle=delta))
    s0 = plant.initial_state()
    s0 = s0._replace(x=with_(s0.x, gimbal_n=0.05, gimbal_m=-0.03))
    u = Controls(delta, 0.05, -0.03, 1.0)
    # by hand: the vertical thrust T cos(dm) sin(theta - dn) stays below the weight, also at 3 s
    m_end = M0 - delta * T0 * 3.0 / (ISP * G0)
    assert delta * T0 * math.cos(-0.03) * math.sin(th - 0.05) < m_end * G0
    s, _ = fly(plant, s0, u, 3.0)
    assert s.on_pad
    assert s.x[:13] == s0.x[:13]
    assert s.x[IDX["mass"]] == pytest.approx(m_end, abs=1e-9)


def test_vehicle_below_weight_thrust_sinks_back_to_the_pad():
    """From y0 = 0.1 m, vy0 = 0.1 m/s with the engine off, it falls back (not armed: not a landing)."""
    plant = Plant(PlantModel(), InitialConditions((0.0, 0.1, 0.0), (0.0, 0.1, 0.0), 90.0, throttle=0.0))
    s, _ = fly(plant, plant.initial_state(), OFF, 2.0)
    assert s.on_pad and not s.landed and s.touchdown is None
    assert s.x[IDX["y"]] == 0.0 and s.x[IDX["vy"]] == 0.0


def test_lift_off_when_thrust_exceeds_weight():
    """Throttle from 0 towards 1 with the lag of eq. (25): delta(t) = 1 - exp(-t/tau_T); the mass
    burns on the pad, m(t) = m0 - T0 (t - tau (1 - exp(-t/tau)))/(Isp g0); lift-off when
    T0 delta(t) = m(t) g.  Before it the vehicle does not move; after it, it climbs."""
    tau = 0.5
    delta = lambda t: 1.0 - math.exp(-t / tau)  # noqa: E731
    mass = lambda t: M0 - T0 * (t - tau * (1.0 - math.exp(-t / tau))) / (ISP * G0)  # noqa: E731
    lo, hi = 0.0, 3.0
    for _ in range(100):
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if T0 * delta(mid) < mass(mid) * G0 else (lo, mid)
    t_lo = lo
    assert 0.8 < t_lo < 0.9

    plant = Plant(PlantModel(), InitialConditions((0.0, 0.0, 0.0), (0.0, 0.0, 0.0), 90.0, throttle=0.0))
    u = Controls(1.0, 0.0, 0.0, 0.0)
    s = plant.initial_state()
    first_free = None
    while s.t < 2.0:
        s, _ = plant.step(s.t, s, u)
        assert s.x[IDX["y"]] >= 0.0
        assert s.x[IDX["mass"]] == pytest.approx(mass(s.t), abs=1e-8)
        if s.t < t_lo:
            assert s.on_pad and s.x[IDX["y"]] == 0.0
        elif first_free is None and not s.on_pad:
            first_free = s.t
    # the pad check runs at substep starts: released at the first substep start after t_lo
    assert first_free is not None and t_lo < first_free <= t_lo + plant.period_s + plant.dt_s
    assert not s.on_pad and s.x[IDX["y"]] > 0.1 and s.x[IDX["vy"]] > 0.0


def test_vehicle_defaults_are_the_papers_numbers():
    """Section 5.1 and Table 12, typed at the top of this file; S = 0.283 m^2 as printed."""
    v = VehicleParams()
    assert (v.mass_initial_kg, v.propellant_kg, v.isp_s, v.thrust_max_n, v.rcs_thrust_n) == (M0, M_PROP, ISP, T0, 5.0)
    assert (v.diameter_m, v.reference_length_m, v.focus_offset_m) == (D, L_REF, X_F)
    assert (v.x_cm_initial_m, v.x_cm_final_m) == (XCM0, XCM1)
    assert v.inertia_initial_kgm2 == INERTIA_FULL and v.inertia_final_kgm2 == INERTIA_DRY
    assert v.reference_area_m2 == pytest.approx(S_REF) and round(S_REF, 3) == 0.283
    assert v.mass_flow_max_kgps == pytest.approx(T0 / (ISP * G0), rel=1e-15)


def test_an_accelerometer_on_the_pad_senses_the_pad_reaction():
    """Thrust below the weight, the gimbal deflected: the pad holds the vehicle, so its acceleration is zero
    and an accelerometer on it senses the specific force a - g = (0, g0, 0) in the local frame (1 g up,
    A_I of eq. (3) into the body axes), not the thrust over the mass.  Once the engine lifts it, the
    specific force is the thrust and aerodynamics over the mass again."""
    plant = Plant()
    state = plant.initial_state()  # y = 0.1 m: it settles onto the pad within the first second
    u = Controls(0.5, 0.05, -0.03, 0.0)  # 600 N < 981 N, TVC deflected: a horizontal thrust component
    held = []
    while state.t < 3.0:
        state, out = plant.step(state.t, state, u)
        held.append((state.x[IDX["y"]], out))
    y, out = held[-1]
    assert y == 0.0 and out.accel_local == (0.0, 0.0, 0.0)
    q = [state.x[IDX[k]] for k in ("q1", "q2", "q3", "q4")]
    expected = np.array(a_i_eq3(*q)) @ np.array([0.0, G0, 0.0])
    assert np.asarray(out.specific_force_body) == pytest.approx(expected, abs=1e-8)  # |q| = 1 to 1e-10
    state, out = plant.step(state.t, state, Controls(1.0, 0.0, 0.0, 0.0))  # full thrust: 1200 N lifts it
    while state.x[IDX["y"]] == 0.0:
        state, out = plant.step(state.t, state, Controls(1.0, 0.0, 0.0, 0.0))
    thrust_over_mass = out.thrust_n / state.x[IDX["mass"]]
    assert out.specific_force_body[0] == pytest.approx(thrust_over_mass, rel=0.02)  # no aerodynamics to speak of
