"""``ltv trim SCENARIO``: the base movement (40)-(42) along a scenario."""
from __future__ import annotations

import json
import math
import sys
import textwrap
from pathlib import Path

from .common import EXIT_OK, SCENARIO_HELP, SET_HELP, load_vehicle_scenario


def cmd_trim(args) -> int:
    from ltv_assembly.build import mission, nominal_model
    from ltv_gnc.trim import solve_trim
    from ltv_plant.mission import MissionKind

    cfg = load_vehicle_scenario(args.scenario, args.set, "ltv trim")
    model, ms = nominal_model(cfg), mission(cfg)
    veh = model.vehicle
    points = [("ascent", 0.0, ms.speed_mps), ("descent", 0.0, -ms.speed_mps), ("braking", 0.0, -ms.braking_speed_mps)]
    if ms.kind == MissionKind.HORIZONTAL:
        points.insert(1, ("horizontal", ms.speed_mps, 0.0))
    masses = [veh.mass_initial_kg - f * veh.propellant_kg for f in (0.0, 0.25, 0.5, 0.75, 1.0)]
    print(f"# base movement (40)-(42) for {cfg['name']}: altitude {ms.altitude_m:g} m")
    print(f"{'evolution':<11s}{'Vx':>6s}{'Vy':>6s}{'mass':>8s}{'q3':>11s}{'theta_deg':>11s}"
          f"{'delta_T=u_T0':>14s}{'delta_n=u_n0_deg':>18s}  status")
    rows = []
    for name, vx, vy in points:
        for m in masses:
            tr = solve_trim(model, vx, vy, ms.altitude_m, m)
            rows.append({"evolution": name, "vx": vx, "vy": vy, "mass_kg": m, "q3": tr.q3,
                         "pitch_deg": math.degrees(tr.pitch_rad), "throttle": tr.throttle,
                         "gimbal_n_deg": math.degrees(tr.gimbal_n_rad), "converged": tr.converged})
            if tr.converged:
                print(f"{name:<11s}{vx:6.1f}{vy:6.1f}{m:8.1f}{tr.q3:11.6f}{math.degrees(tr.pitch_rad):11.4f}"
                      f"{tr.throttle:14.5f}{math.degrees(tr.gimbal_n_rad):18.5f}  ok")
            else:  # no numbers: the last Newton iterate is not an equilibrium
                print(f"{name:<11s}{vx:6.1f}{vy:6.1f}{m:8.1f}{'-':>11s}{'-':>11s}{'-':>14s}{'-':>18s}  NOT CONVERGED")
    bad = [r for r in rows if not r["converged"]]
    if args.json:
        Path(args.json).write_text(json.dumps(rows, indent=2) + "\n")
    if bad:
        dry = veh.mass_initial_kg - veh.propellant_kg
        why = (" (all at the dry mass: the propellant is gone, the engine gives no thrust)"
               if all(abs(r["mass_kg"] - dry) < 1e-9 for r in bad) else "")
        print(f"\n# {len(bad)} of {len(rows)} rows did not converge: no base movement there (the rows marked "
              f"NOT CONVERGED){why}", file=sys.stderr)
    return EXIT_OK




def add_parser(sub) -> None:
    t = sub.add_parser("trim", help="print the base movement (40)-(42) along a scenario",
                       description=textwrap.fill(
                           "The base movement of eqs. (40)-(42) (trim pitch q3, throttle delta_T, gimbal delta_n) "
                           "for each evolution of the scenario at five masses from full to dry.  A row where "
                           "Newton's method did not converge is marked NOT CONVERGED, with no numbers (the last "
                           "iterate is not an equilibrium), and counted on stderr; --json keeps the iterate with "
                           "\"converged\": false.", 78))
    t.add_argument("scenario", help=SCENARIO_HELP)
    t.add_argument("--set", action="append", metavar="SECTION.KEY=VALUE", help=SET_HELP)
    t.add_argument("--json", metavar="FILE", help="also write the table as JSON to FILE")
    t.set_defaults(func=cmd_trim)
