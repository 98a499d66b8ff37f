"""ltv_gnc.lqr: LQR synthesis, the Table 9-11 structure, inverse LQR; ``ltv linearize`` traces.

Independent truths:

* the Riccati equation itself (residual) and Hurwitz closed loops;
* the guidance law *as flown* (``ltv_gnc.guidance.Guidance.step``), differentiated
  numerically: its Jacobian must be -K of Tables 9-11 (this checks (65)-(70) and
  the errata on them);
* the error quaternion (17) of ``ltv_plant.quaternion``, differentiated: (55);
* Kalman's return-difference condition in closed form for the roll double
  integrator: k = (k1, k2) is LQR-optimal iff k1^2 R d/A >= 2 k2;
* the LQR of (Q, R) found by the inverse problem must reproduce the gain.
"""
from __future__ import annotations

import argparse
import csv
import math
from collections import defaultdict

import numpy as np
import pytest

from ltv_gnc import linear as L
from ltv_gnc import lqr as Q
from ltv_gnc.gains import Gains
from ltv_gnc.guidance import Guidance, GuidanceState, Mission, Phase
from ltv_gnc.navigation import NavEstimate
from ltv_gnc.trim import solve_trim
from ltv_plant.dynamics import PlantModel
from ltv_plant.quaternion import error_quaternion

MODEL = PlantModel()
PAPER = Gains()  # k1..k9 of section 5.1b, k10 = 0.7
POINTS = {
    "vertical": [(0.0, 10.0, 200.0, 90.0), (0.0, -10.0, 300.0, 60.0), (0.0, -1.0, 10.0, 35.0), (0.0, 7.0, 1.0, 100.0)],
    "horizontal": [(7.0, 0.0, 300.0, 65.0), (7.0, 0.0, 300.0, 45.0), (15.0, 0.0, 100.0, 80.0)],
}
POINTS["lateral"] = POINTS["vertical"] + POINTS["horizontal"]
CASES = [(ch, p) for ch in Q.CHANNELS for p in POINTS[ch]]
CASE_IDS = [f"{ch}-vx{p[0]:g}-vy{p[1]:g}-m{p[3]:g}" for ch, p in CASES]


def trimmed(p):
    return L.BasePoint.trimmed(MODEL, *p)


# ------------------------------------------------------------------ LQR

@pytest.mark.parametrize("channel,p", CASES, ids=CASE_IDS)
def test_lqr_solves_riccati_and_stabilises(channel, p):
    d = Q.design(MODEL, trimmed(p), channel)
    lin = d.model
    assert d.lqr.riccati_residual < 1e-9
    assert np.allclose(d.lqr.K, np.linalg.solve(d.R, lin.B.T @ d.lqr.P))
    assert np.all(np.linalg.eigvalsh(d.lqr.P) > 0)
    assert Q.is_hurwitz(lin.A - lin.B @ d.lqr.K)
    assert not Q.is_hurwitz(lin.A)  # the open loop is unstable everywhere (static instability, Figures 9, 11, 17)


@pytest.mark.parametrize("p", POINTS["vertical"])
def test_vertical_lqr_has_exactly_the_table_9_and_11_structure(p):
    """At (45) the channels decouple (Vy/delta_T, pitch/delta_n; roll/delta_l, yaw/delta_m in error-quaternion
    coordinates), so the LQR gain has the zeros and ties of Tables 9 and 11: the mapping loses nothing."""
    for ch in ("vertical", "lateral"):
        d = Q.design(MODEL, trimmed(p), ch)
        assert d.report_rules.relative_distance < 1e-9
        assert d.report_rules.forced_entries == ()
        assert d.gains_rules == pytest.approx(d.gains_projection, rel=1e-9)


@pytest.mark.parametrize("p", POINTS["horizontal"])
def test_horizontal_lqr_is_close_to_but_not_the_table_10_structure(p):
    """In level flight the LQR also feeds r and q3 to the throttle, which Table 10 (as flown) forces to 0."""
    d = Q.design(MODEL, trimmed(p), "horizontal")
    forced = {(i, s) for i, s, _ in d.report_rules.forced_entries}
    assert ("throttle", "r") in forced and ("throttle", "q3") in forced
    assert 1e-4 < d.report_rules.relative_distance < 0.05
    assert d.report_projection.relative_distance <= d.report_rules.relative_distance + 1e-9
    assert np.max(d.report_rules.structured_eigenvalues.real) < 0.0


# ------------------------------------------------------------------ the structure and its mapping

@pytest.mark.parametrize("channel,p", CASES, ids=CASE_IDS)
def test_mapping_round_trip(channel, p):
    pt = trimmed(p)
    g = Gains(k1=1.1, k2=2.2, k3=3.3, k4=4.4, k5=5.5, k6=6.6, k7=0.77, k8=0.88, k9=0.99, k10=1.5)
    K = Q.structured_gain_matrix(channel, g, pt)
    lin = Q.channel_model(MODEL, pt, channel)
    for got in (Q.gains_by_paper_rules(channel, K, pt), Q.gains_by_projection(channel, K, lin)):
        assert set(got) == set(Q.CHANNEL_GAINS[channel])
        for k, v in got.items():
            assert v == pytest.approx(getattr(g, k), rel=1e-9), k
    assert np.allclose(Q.structured_gain_matrix(channel, Q.gains_with(PAPER, got), pt), K)


def _law_jacobian(pt, phase, states, mission, gains, x0=0.0):
    """-d(command)/d(state) of the guidance law as flown (Guidance.step), rows (throttle, gimbal_n, roll, gimbal_m)."""
    tr = solve_trim(MODEL, pt.vx, pt.vy, pt.altitude_m, pt.mass_kg)
    gd = Guidance(MODEL, mission, gains, 0.02)
    st = GuidanceState(int(phase), pt.vx, pt.vy, False, tr, pt.mass_kg, 0.0, pt.altitude_m, x0, 0.0)
    base = dict(x=x0, y=pt.altitude_m, z=0.0, vx=pt.vx, vy=pt.vy, vz=0.0, q1=0.0, q2=0.0, q3=pt.q3, p=0.0, q=0.0, r=0.0)

    def out(d):
        q1, q2, q3 = d["q1"], d["q2"], d["q3"]
        q4 = math.sqrt(1.0 - q1 * q1 - q2 * q2 - q3 * q3)  # unit norm, eq. (54)
        nav = NavEstimate((d["x"], d["y"], d["z"]), (d["vx"], d["vy"], d["vz"]), (q1, q2, q3, q4),
                          (d["p"], d["q"], d["r"]))
        o = gd.step(0.0, st, nav)[1]
        return np.array([o.throttle_cmd, o.gimbal_n_cmd, o.roll_cmd, o.gimbal_m_cmd])

    cols = []
    for s in states:
        h = 1e-6
        dp, dm = dict(base), dict(base)
        dp[s] += h
        dm[s] -= h
        cols.append(-(out(dp) - out(dm)) / (2 * h))
    return np.array(cols).T


GAINS_K8_NE_K10 = Gains(k8=0.7, k10=0.3)  # distinct, to tell k8 from k10


@pytest.mark.parametrize("p", [(0.0, 10.0, 200.0, 90.0), (0.0, -10.0, 300.0, 60.0)])
def test_flown_law_is_table_9_and_11(p):
    """(65), (69) and Tables 9, 11 (with k5, missing from the printed Table 11) are the law as flown."""
    pt = trimmed(p)
    ms = Mission(kind="vertical", speed_mps=abs(pt.vy), altitude_m=400.0, guidance="paper")  # fixed references
    phase = Phase.ASCENT if pt.vy > 0 else Phase.DESCENT
    j = _law_jacobian(pt, phase, L.VERTICAL_STATES, ms, GAINS_K8_NE_K10)
    assert np.allclose(j[:2], Q.structured_gain_matrix("vertical", GAINS_K8_NE_K10, pt), atol=1e-6)
    j = _law_jacobian(pt, phase, L.LATERAL_STATES, ms, GAINS_K8_NE_K10)
    k_lat = Q.structured_gain_matrix("lateral", GAINS_K8_NE_K10, pt)
    assert np.allclose(j[2:], k_lat, atol=1e-6)
    assert k_lat[1, 2] == GAINS_K8_NE_K10.k5  # the k5 of Table 11


def test_flown_law_is_table_10_corrected():
    """Horizontal: the law (21) as flown has k10 (not the k8 of (62), (67) throttle row, (68)) for the altitude,
    and no Delta q3 term in the throttle (the printed k_T^q3 of (67)-(68))."""
    pt = trimmed((7.0, 0.0, 300.0, 65.0))
    ms = Mission(kind="horizontal", speed_mps=7.0, altitude_m=300.0, distance_m=1000.0, guidance="paper")
    j = _law_jacobian(pt, Phase.HORIZONTAL, L.HORIZONTAL_STATES, ms, GAINS_K8_NE_K10, x0=500.0)
    k_flown = Q.structured_gain_matrix("horizontal", GAINS_K8_NE_K10, pt)
    assert np.allclose(j[:2], k_flown, atol=1e-5)
    c, s = 1 - 2 * pt.q3 ** 2, 2 * pt.q3 * pt.q4
    assert j[0, 4] == pytest.approx(GAINS_K8_NE_K10.k10 * s, rel=1e-6)  # k_T^y = 2 k10 q3 q4, not 2 k8 q3 q4
    assert j[1, 4] == pytest.approx(GAINS_K8_NE_K10.k10 * c, rel=1e-4)  # k_n^y = k10 (1 - 2 q3^2)
    assert abs(j[0, 3]) < 1e-6
    printed = Q.structured_gain_matrix("horizontal", GAINS_K8_NE_K10, pt, paper_q3_term=True)
    assert printed[0, 3] == pytest.approx(-4 * (GAINS_K8_NE_K10.k9 + GAINS_K8_NE_K10.k7) * pt.vx * pt.q3)
    assert abs(printed[0, 3]) > 10.0  # not a small slip: -26 at 7 m/s
    # the lateral law in level flight is still (69)
    j = _law_jacobian(pt, Phase.HORIZONTAL, L.LATERAL_STATES, ms, GAINS_K8_NE_K10, x0=500.0)
    assert np.allclose(j[2:], Q.structured_gain_matrix("lateral", GAINS_K8_NE_K10, pt), atol=1e-5)


@pytest.mark.parametrize("q3", [math.sqrt(0.5), math.sin(math.radians(89.7) / 2), 0.6])
def test_55_delta_q3e_is_dq3_over_q4(q3):
    """(55) prints Dq3e = (1 - 2q3^2)/q4 Dq3; (17) with the unit norm (54) gives Dq3/q4."""
    q4 = math.sqrt(1 - q3 * q3)
    qd = (0.0, 0.0, q3, q4)
    h = 1e-7

    def q3e(dq):
        a = q3 + dq
        return error_quaternion(qd, (0.0, 0.0, a, math.sqrt(1 - a * a)))[2]

    slope = (q3e(h) - q3e(-h)) / (2 * h)
    assert slope == pytest.approx(1.0 / q4, rel=1e-6)
    assert abs(slope - (1 - 2 * q3 * q3) / q4) > 0.5


def test_closed_loop_matrix():
    pt = trimmed((0.0, 10.0, 200.0, 90.0))
    lin = Q.channel_model(MODEL, pt, "vertical")
    sg = Q.StructuredGains("vertical", PAPER, pt)
    acl = Q.closed_loop_matrix(lin.A, lin.B, sg)
    assert np.allclose(acl, lin.A - lin.B @ Q.structured_gain_matrix("vertical", PAPER, pt))
    assert np.allclose(Q.closed_loop_matrix(lin.A, lin.B, sg.matrix()), acl)


@pytest.mark.parametrize("channel,p", CASES, ids=CASE_IDS)
def test_paper_gains_stabilise(channel, p):
    """Figures 10, 12, 18: A - BK with the paper's gains (k10 = 0.7) is Hurwitz, also with the actuator lags."""
    pt = trimmed(p)
    lin = Q.channel_model(MODEL, pt, channel)
    K = Q.structured_gain_matrix(channel, PAPER, pt)
    assert Q.is_hurwitz(Q.closed_loop_matrix(lin.A, lin.B, K), margin=0.3)
    aug = L.with_actuator_lags(lin, L.actuator_time_constants(MODEL))
    assert Q.is_hurwitz(Q.closed_loop_matrix(aug.A, aug.B, np.hstack([K, np.zeros((2, 2))])), margin=0.3)


# ------------------------------------------------------------------ inverse LQR

def test_roll_loop_kalman_condition_closed_form():
    """Roll: p' = beta dl, q1e' = p/2, dl = -(k1 p + 2 k2 q1e): |1 + L(jw)| >= 1 for all w iff k1^2 beta >= 2 k2."""
    k1, k2 = PAPER.k1, PAPER.k2
    beta_edge = 2 * k2 / k1 ** 2
    for factor, optimal in ((0.8, False), (1.25, True)):
        beta = factor * beta_edge
        A = np.array([[0.0, 0.0], [0.5, 0.0]])
        B = np.array([[beta], [0.0]])
        K = np.array([[k1, 2 * k2]])
        assert (Q.return_difference_min(A, B, K) >= 1.0 - 1e-9) == optimal
        inv = Q.inverse_lqr(A, B, K)
        assert inv.feasible == optimal
        if optimal:
            assert inv.gain_error < 1e-6


def test_paper_gains_are_lqr_optimal_where_the_roll_condition_holds():
    """Lateral, k1 = 3.9, k2 = 2.5: optimal iff A <= k1^2 R d/(2 k2) = 9.13 kg m^2, i.e. m <= 91.3 kg."""
    a_edge = PAPER.k1 ** 2 * 5.0 * 0.6 / (2 * PAPER.k2)
    assert a_edge == pytest.approx(9.126, abs=1e-3)
    for mass, optimal in ((100.0, False), (60.0, True)):
        pt = trimmed((0.0, 10.0, 200.0, mass))
        assert (L.geometry(MODEL, mass).inertia_a <= a_edge) == optimal
        lin = Q.channel_model(MODEL, pt, "lateral")
        xm, um = Q.normalisation(lin, "lateral")
        inv = Q.inverse_lqr(lin.A, lin.B, Q.structured_gain_matrix("lateral", PAPER, pt), xm, um)
        assert inv.feasible == optimal


@pytest.mark.parametrize("p", POINTS["vertical"])
def test_paper_vertical_gains_are_lqr_optimal_but_not_for_a_diagonal_q(p):
    """k3, k4, k7, k8, k9 (Table 9) come out of an LQR: a Q >= 0 (with off-diagonal terms) and R exist."""
    pt = trimmed(p)
    lin = Q.channel_model(MODEL, pt, "vertical")
    K = Q.structured_gain_matrix("vertical", PAPER, pt)
    xm, um = Q.normalisation(lin, "vertical")
    inv = Q.inverse_lqr(lin.A, lin.B, K, xm, um)
    assert inv.feasible and inv.margin > 1e-3
    assert inv.gain_error < 1e-6
    assert Q.lqr(lin.A, lin.B, inv.Q, inv.R).K == pytest.approx(K, rel=1e-5, abs=1e-7)


def test_weight_fits():
    """A diagonal Q reproduces the paper's lateral gains exactly, not the vertical ones (k3, k4 != k5, k6)."""
    pt = Q.design_point(MODEL, "lateral")
    fit = Q.fit_weights(MODEL, pt, "lateral")
    assert fit.success and max(abs(v) for v in fit.relative_errors.values()) < 1e-6
    fit = Q.fit_weights(MODEL, Q.design_point(MODEL, "vertical"), "vertical")
    assert not fit.success and 0.01 < max(abs(v) for v in fit.relative_errors.values()) < 0.2


def test_paper_horizontal_gains_need_a_coupled_r():
    """With k10 = 0.7 in level flight no diagonal R works, a full R > 0 does (Q >= 0 found and checked)."""
    pt = Q.design_point(MODEL, "horizontal")
    lin = Q.channel_model(MODEL, pt, "horizontal")
    K = Q.structured_gain_matrix("horizontal", PAPER, pt)
    xm, um = Q.normalisation(lin, "horizontal")
    assert not Q.inverse_lqr(lin.A, lin.B, K, xm, um).feasible
    full = Q.inverse_lqr(lin.A, lin.B, K, xm, um, r_structure="full")
    assert full.feasible and full.gain_error < 1e-6
    assert abs(full.R[0, 1]) > 0


# ------------------------------------------------------------------ traces along the scenarios

@pytest.fixture(scope="module")
def traces(tmp_path_factory):
    from ltv.commands import linearize

    parser = argparse.ArgumentParser()
    linearize.add_parser(parser.add_subparsers(dest="command"))
    out = {}
    for name in ("case1", "case2"):
        d = tmp_path_factory.mktemp(name)
        args = parser.parse_args(["linearize", f"scenarios/{name}.yaml", "--out", str(d), "--step", "10"])
        rc = args.func(args)
        rows = list(csv.DictReader(open(d / "eigenvalues.csv")))
        out[name] = (rc, d, rows)
    return out


def _by(rows):
    groups = defaultdict(list)
    for r in rows:
        ev = complex(float(r["re_per_s"]), float(r["im_rad_per_s"]))
        groups[(r["channel"], r["loop"], float(r["time_s"]))].append(ev)
    return groups


@pytest.mark.parametrize("name", ["case1", "case2"])
def test_traces_written(traces, name):
    rc, d, rows = traces[name]
    assert rc == 0
    channels = {r["channel"] for r in rows}
    assert channels == ({"vertical", "lateral"} if name == "case1" else {"vertical", "horizontal", "lateral"})
    for ch in channels:
        png = d / f"eigenvalues_{ch}.png"
        assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" and png.stat().st_size > 20000
    assert (d / "gains.csv").exists()


@pytest.mark.parametrize("name", ["case1", "case2"])
def test_closed_loops_stable_along_trajectory(traces, name):
    """Figures 10, 12, 18: every real part of A - BK negative at every sample (paper's, LQR, with actuators)."""
    groups = _by(traces[name][2])
    for (ch, loop, t), ev in groups.items():
        if loop != "open":
            assert max(e.real for e in ev) < -0.2, (name, ch, loop, t)


@pytest.mark.parametrize("name", ["case1", "case2"])
def test_open_loop_unstable_pair_along_vertical_flight(traces, name):
    """Figures 9, 11: a complex pair with positive real part whenever the vehicle moves vertically."""
    groups = _by(traces[name][2])
    n = 0
    for (ch, loop, t), ev in groups.items():
        if loop == "open" and ch in ("vertical", "lateral"):
            pair = [e for e in ev if e.real > 0.05 and abs(e.imag) > 0.1]
            if t > 2.0 and not (name == "case2" and 190.0 < t < 200.0):  # case 2: V passes 0 at the stop
                assert len(pair) == 2, (name, ch, t, ev)
                n += 1
    assert n > 10
