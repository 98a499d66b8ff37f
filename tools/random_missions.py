#!/usr/bin/env python
"""Missions nobody tuned for: random vehicles and missions, planned and flown (issue 10's check beyond the grid).

    .venv/bin/python tools/random_missions.py SEED COUNT

Each mission draws a vehicle (mass 85-115 kg, propellant 30-75 kg, thrust 1050-1600 N) and a mission
(vertical: altitude 8-2500 m, speed 1-35 m/s; horizontal: altitude 15-700 m, distance 30-3000 m, speed
2-20 m/s, lateral target -50..50 m), is planned by the mission planner and flown whatever the verdict
(``ltv_tools.mission_grid.plan_and_fly``: batch engine, sensor noise and dispersions, seed 0).  Prints one
line per mission (verdict, status, touchdown speed, landing error, propellant used, OK/BAD against the
acceptance of issue 10) and the counts.
"""
import json
import random
import sys

from ltv_tools import mission_grid as mg

rng = random.Random(int(sys.argv[1]))
grid = []
for i in range(int(sys.argv[2])):
    vert = rng.random() < 0.5
    veh = {"mass_initial_kg": round(rng.uniform(85, 115), 1), "propellant_kg": round(rng.uniform(30, 75), 1),
           "thrust_max_n": round(rng.uniform(1050, 1600), 0)}
    veh["propellant_kg"] = min(veh["propellant_kg"], veh["mass_initial_kg"] - 25)
    if vert:
        m = {"altitude_m": round(rng.choice([rng.uniform(8, 60), rng.uniform(60, 2500)]), 1), "speed_mps": round(rng.uniform(1, 35), 1)}
        grid.append(("case1", m, {"vehicle": veh}))
    else:
        m = {"altitude_m": round(rng.uniform(15, 700), 1), "distance_m": round(rng.uniform(30, 3000), 1),
             "speed_mps": round(rng.uniform(2, 20), 1), "lateral_target_m": round(rng.uniform(-50, 50), 1)}
        grid.append(("case2", m, {"vehicle": veh}))
ms = mg.plan_and_fly(grid, seeds=(0,))
v = mg.verdicts(ms)
for m in ms:
    s = m.members[0]
    print(m.scenario, m.mission, m.extra["vehicle"], "ADMIT" if m.admitted else f"REFUSE({m.plan.limiting})", s["status"],
          s["touchdown"] and round(s["touchdown"]["speed_mps"], 2), s["landing_error_m"] and round(s["landing_error_m"], 2),
          round(s["fuel_used_kg"], 1), "OK" if (m.member_ok(s) if m.admitted else m.member_failed_or_short(s)) else "BAD")
print(json.dumps({k: v[k] for k in ("admitted", "refused", "admitted_failures", "false_refusals", "max_plan_time_error", "max_plan_propellant_error")}, default=str))
