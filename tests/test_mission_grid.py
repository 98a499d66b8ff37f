"""Issue 10 acceptance: the reference GNC flies every mission the planner admits, and the planner
refuses none the vehicle could fly (src/5_tools/ltv_tools/mission_grid.py).

Batch engine, section 6.3 sensor noise and parameter dispersions on, 3 seeds per mission.  The full
grid of the issue (72 vertical and 80 horizontal missions, 456 flights) is marked slow; the CI
version flies a cross-section of it: both scenarios, the short and heavy corner (10-25 m, fast:
the vehicle is still heavy when it must brake), the long and light one, a low and fast
horizontal hop, and refused missions on both sides of the propellant boundary.

Independent truths: the limits of the paper's section 6.1 (V_final <= 2 m/s, a <= 30 m/s^2), the
landing radius of the issue, and what the flown full model does with a refused mission.
"""
from __future__ import annotations

import pytest

from ltv_tools import mission_grid as mg

CI_GRID = [
    ("case1", {"altitude_m": 10.0, "speed_mps": 30.0}),
    ("case1", {"altitude_m": 25.0, "speed_mps": 6.0}),
    ("case1", {"altitude_m": 60.0, "speed_mps": 22.0}),
    ("case1", {"altitude_m": 2000.0, "speed_mps": 26.0}),
    ("case1", {"altitude_m": 500.0, "speed_mps": 1.0}),  # 1000 s of flight: refused (propellant)
    ("case1", {"altitude_m": 1200.0, "speed_mps": 6.0}),  # near the propellant boundary
    ("case2", {"altitude_m": 20.0, "distance_m": 50.0, "speed_mps": 18.0}),
    ("case2", {"altitude_m": 80.0, "distance_m": 750.0, "speed_mps": 12.0}),
    ("case2", {"altitude_m": 600.0, "distance_m": 3000.0, "speed_mps": 3.0}),  # refused (propellant)
]


QUICK_GRID = [  # short flights: seconds of computing each
    ("case1", {"altitude_m": 10.0, "speed_mps": 30.0}),  # heavy and fast: braking from 30 m/s within 10 m
    ("case1", {"altitude_m": 25.0, "speed_mps": 6.0}),
    ("case2", {"altitude_m": 20.0, "distance_m": 50.0, "speed_mps": 18.0}),  # the stop over x_d from low and fast
    # a vehicle with a small tank: 10 kg does not last 120 m up and down at 10 m/s (refused: propellant)
    ("case1", {"altitude_m": 120.0, "speed_mps": 10.0}, {"vehicle": {"propellant_kg": 10.0}}),
    # and 20 kg does last 60 m at 10 m/s (admitted)
    ("case1", {"altitude_m": 60.0, "speed_mps": 10.0}, {"vehicle": {"propellant_kg": 20.0}}),
]


def _check(missions):
    v = mg.verdicts(missions)
    assert v["admitted"] > 0 and v["refused"] > 0
    assert v["admitted_failures"] == [], v
    assert v["false_refusals"] == [], v
    assert v["mean_touchdown_speed_admitted_mps"] <= mg.V_MEAN_MAX, v
    assert v["max_plan_time_error"] <= mg.PLAN_TOLERANCE, v
    assert v["max_plan_propellant_error"] <= mg.PLAN_TOLERANCE, v
    return v


def test_quick_mission_grid():
    """The CI version: five short missions, two seeds, the same acceptance (a vehicle with a small tank
    gives a refused mission that fails fast)."""
    missions = mg.plan_and_fly(QUICK_GRID, seeds=(0, 1))
    v = _check(missions)
    assert [m.admitted for m in missions] == [True, True, True, False, True], v
    assert missions[3].plan.limiting == "propellant"
    assert all(s["status"] == "fuel_exhausted" for s in missions[3].members), missions[3].members


@pytest.mark.slow  # 27 batch flights with noise: about 5 minutes
def test_mission_grid_cross_section():
    _check(mg.plan_and_fly(CI_GRID, seeds=(0, 1, 2)))


@pytest.mark.slow
def test_full_mission_grid_of_issue_10():
    v = _check(mg.plan_and_fly(mg.full_grid(), seeds=(0, 1, 2)))
    assert v["missions"] == 8 * 9 + 4 * 5 * 4 and v["members"] == 3 * v["missions"]
