"""The paper's nominal flights in process (GNC issue acceptance).

Independent truths: the paper's reported results (section 5.3, Table 13 means),
the bounds of the issue, and the base movement (40)-(42) solved separately.
"""
from __future__ import annotations

import math

import numpy as np
import pytest

from ltv_assembly.build import build, mission, nominal_model
from ltv_engines.inprocess import HISTORY_FIELDS, fly
from ltv_assembly.scenario import load
from ltv_engines.summary import summarise
from ltv_gnc.guidance import Phase
from ltv_gnc.trim import solve_trim

COL = {n: i for i, n in enumerate(HISTORY_FIELDS)}


def flight(path, **overrides):
    cfg = load(path, overrides or None)
    system, rngs = build(cfg)
    result = fly(system, rngs)
    return cfg, system, result, summarise(cfg, system, result, "inprocess", cfg["run"]["seed"])


@pytest.fixture(scope="module")
def case1():
    return flight("scenarios/case1.yaml")


@pytest.fixture(scope="module")
def case2():
    return flight("scenarios/case2.yaml")


@pytest.fixture(scope="module")
def case2_500():
    return flight("scenarios/case2_500.yaml")


def col(result, name):
    return result.history[:, COL[name]]


def test_case1_lands_as_the_paper_reports(case1):
    _, _, result, s = case1
    td = s["touchdown"]
    assert s["status"] == "landed"
    assert abs(td["time_s"] - 88.28) <= 0.02 * 88.28
    assert td["speed_mps"] <= 1.2
    assert abs(td["x_m"]) <= 0.1 and abs(td["z_m"]) <= 0.1
    assert s["max_accel_mps2"] <= 30.0
    assert col(result, "y").max() == pytest.approx(400.0, abs=5.0)


def test_case1_lateral_and_roll_channels_stay_at_zero(case1):
    _, _, result, _ = case1
    for name in ("z", "vz", "q1", "q2", "p", "q", "gimbal_m_cmd", "roll_cmd", "thruster_1", "thruster_2",
                 "thruster_3", "thruster_4"):
        assert np.max(np.abs(col(result, name))) < 1e-9, name


@pytest.mark.parametrize("which,x_d", [("case2", 1000.0), ("case2_500", 500.0)])
def test_case2_flies_horizontally_and_lands_on_target(which, x_d, case2, case2_500):
    _, _, result, s = {"case2": case2, "case2_500": case2_500}[which]
    td = s["touchdown"]
    assert s["status"] == "landed"
    assert math.hypot(td["x_m"] - x_d, td["z_m"]) <= 0.5
    assert td["speed_mps"] <= 2.0
    assert s["max_accel_mps2"] <= 30.0
    phase = col(result, "phase")
    steady = (phase == Phase.HORIZONTAL) & (np.abs(col(result, "vx_ref") - 7.0) < 1e-12)
    steady &= col(result, "t") > col(result, "t")[steady][0] + 10.0  # settled after the ramp
    assert steady.sum() > 1000
    assert np.all(np.abs(col(result, "vx")[steady] - 7.0) < 0.1)
    assert np.all(np.abs(col(result, "vy")[steady]) < 0.1)
    assert np.all(np.abs(col(result, "y")[steady] - 300.0) < 0.5)
    pitch = 2 * np.degrees(np.arctan2(col(result, "q3"), col(result, "q4")))
    assert np.all(np.abs(pitch[steady] - 90.0) < 1.0)  # vertical attitude, tip up (Figures 22-23)


def test_case2_500_touchdown_time_beside_the_paper(case2_500):
    """Table 14 reports T = 151.47 s; MODEL_NOTES shows that cannot come from V = 7 m/s phases
    over y_d = 300 m and x_d = 500 m (157 s without any braking).  Ours must be above that bound."""
    s = case2_500[3]
    assert s["touchdown"]["time_s"] > 300 / 7 + 500 / 7 + 300 / 7


def test_the_base_movement_matches_the_flown_q3_and_throttle_in_steady_phases(case1, case2):
    """Figures 8 and 16: equilibrium (40)-(42) solved independently at the flown mass/altitude."""
    for cfg, _, result, _ in (case1, case2):
        model, ms = nominal_model(cfg), mission(cfg)
        h = result.history
        checked = 0
        for i in range(0, len(h), 250):
            row = h[i]
            ph = row[COL["phase"]]
            vx_ref, vy_ref = row[COL["vx_ref"]], row[COL["vy_ref"]]
            steady = (abs(row[COL["vy"]] - vy_ref) < 0.02 and abs(row[COL["vx"]] - vx_ref) < 0.02
                      and abs(vy_ref) in (ms.speed_mps, 0.0) and abs(row[COL["r"]]) < 1e-3 and ph < Phase.BRAKING
                      and math.hypot(row[COL["accel_x"]], row[COL["accel_y"]]) < 0.02)
            if not steady:
                continue
            checked += 1
            trim = solve_trim(model, row[COL["vx"]], row[COL["vy"]], row[COL["y"]], row[COL["mass"]])
            assert row[COL["q3"]] == pytest.approx(trim.q3, abs=2e-3)
            assert row[COL["throttle"]] == pytest.approx(trim.throttle, abs=0.01)
        assert checked >= 10


@pytest.mark.parametrize("scenario,key", [("scenarios/case2_wind.yaml", "wind"),
                                          ("scenarios/case2_turbulence.yaml", "turbulence")])
def test_wind_and_turbulence_are_flown_stably(scenario, key):
    _, _, result, s = flight(scenario)
    assert s["status"] == "landed"
    assert s["landing_error_m"] <= 0.5
    z, vz = col(result, "z"), col(result, "vz")
    # the paper: "lateral deviation in z coordinate and V_z velocity in both cases being insignificant"
    assert np.max(np.abs(z)) < 0.5 and np.max(np.abs(vz)) < 0.5
    assert s["max_lateral_deviation_m"] == pytest.approx(np.max(np.abs(z)))


def test_navigation_estimate_without_noise_flies_like_the_truth_fed_gnc(case1):
    _, _, _, est = case1
    _, _, _, truth = flight("scenarios/case1.yaml", navigation={"mode": "truth"})
    assert est["touchdown"]["time_s"] == pytest.approx(truth["touchdown"]["time_s"], abs=0.05)
    assert est["touchdown"]["speed_mps"] == pytest.approx(truth["touchdown"]["speed_mps"], abs=0.05)
    assert abs(est["touchdown"]["x_m"] - truth["touchdown"]["x_m"]) < 0.01


def test_case1_with_the_papers_sensor_noise_still_lands():
    _, _, _, s = flight("scenarios/case1.yaml", sensors={"enabled": True}, run={"seed": 3})
    assert s["status"] == "landed" and s["landing_error_m"] < 0.5 and s["touchdown"]["speed_mps"] < 2.0


@pytest.mark.parametrize("mission,sensors", [
    ({"altitude_m": 50.0}, False), ({"altitude_m": 100.0}, False), ({"altitude_m": 200.0}, False),
    ({"speed_mps": 15.0}, False), ({"speed_mps": 20.0}, False),
    ({"altitude_m": 800.0, "speed_mps": 20.0}, True),
])
def test_the_missions_of_issue_10_that_crashed_now_land(mission, sensors):
    """Issue 10's table: with ramps and a braking trigger planned without regard to the vehicle's
    thrust these crashed (5.80, 5.34, 2.02, 7.37, 33.7 m/s) or landed at 1.51 m/s with the default
    (shaped) guidance.  The capability guidance (opt-in) flies them within the limits of section 6.1."""
    _, _, result, s = flight("scenarios/case1.yaml", mission={"guidance": "capability", **mission},
                             sensors={"enabled": sensors})
    assert s["status"] == "landed"
    assert s["touchdown"]["speed_mps"] <= 1.2 and s["landing_error_m"] <= 0.5 and s["max_accel_mps2"] <= 30.0
    assert col(result, "y").max() == pytest.approx(mission.get("altitude_m", 400.0), abs=0.02 * mission.get("altitude_m", 400.0) + 1.0)


def test_paper_mode_flies_the_law_as_printed():
    """mission.guidance: paper (raw V_yd steps, braking step at y_f = 13 m): noise-free it lands at
    the paper's time (Table 13: 88.28 s) -- the law's own timing, with no ramp in it."""
    _, _, result, s = flight("scenarios/case1_paper.yaml", navigation={"mode": "estimator"})
    assert s["status"] == "landed"
    assert s["touchdown"]["time_s"] == pytest.approx(88.28, rel=0.005)
    vy_ref = col(result, "vy_ref")
    assert set(np.unique(np.round(vy_ref[col(result, "t") > 0.1], 9))) <= {10.0, -10.0, -1.0}  # raw steps only
