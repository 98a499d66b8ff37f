"""``ltv plan --optimal SCENARIO [--set ...]``: the fuel-optimal landing from the start of the descent.

The start state is the mission planner's (:mod:`ltv_gnc.planner`, the capability guidance's
timeline) at the start of the phase ``--from-phase`` (``descent``, default, or ``braking``):
position, velocity and mass of its reduced model there (the planner flies no lateral channel:
z and V_z are the capability guidance's lateral reference, :func:`ltv_gnc.planner.lateral_reference_gap`,
and its rate).  ``--from-state x,y,z,vx,vy,vz,m`` gives the state instead.  The target is the
mission's (x_d, 0, z_d).  The vehicle's limits are :meth:`ltv_gnc.optimal.DescentLimits.from_vehicle`
with the scenario's propellant reserve.

Prints the flight time, the propellant (beside what the planner's capability guidance needs from
the same point), the limiting constraints and the thrust profile; ``--json`` writes all of it as
JSON on stdout.  Exit 0 when the optimum lands on the target; 2 for bad input (the message names
the option); 3 (as a mission the planner refuses) for a target out of reach (the
minimum-landing-error solution is printed first) or no landing at all; 1 when the solver fails (a
status other than optimal).
"""
from __future__ import annotations

import json
import math
import sys

import numpy as np

from ltv_assembly.scenario import ScenarioError

from .common import EXIT_FAILED, EXIT_OK, EXIT_REFUSED, load_vehicle_scenario

PHASES = ("descent", "braking")
OPTIONS = {  # the solver's parameter -> the option that sets it
    "nodes": "--nodes", "solver": "--solver", "discretisation": "--discretisation",
    "throttle_margin": "--throttle-margin", "mass_kg": "--from-state", "position_m": "--from-state",
    "velocity_mps": "--from-state",
}
TABLE_ROWS = 11  # nodes printed in the thrust table (evenly spread, the first and the last included)


def add_arguments(p) -> None:
    """The options of ``ltv plan`` for the optimal landing."""
    p.add_argument("--optimal", action="store_true",
                   help="the fuel-optimal landing (lossless convexification, ltv_gnc.optimal) from the start of the "
                        "descent instead of the mission plan (exit 1 if the solver fails)")
    p.add_argument("--from-phase", choices=PHASES, default=None,
                   help="with --optimal: start at this phase of the planned mission (default: descent)")
    p.add_argument("--from-state", metavar="X,Y,Z,VX,VY,VZ,M", default=None,
                   help="with --optimal: start from this state (local frame, m, m/s, kg) instead")
    p.add_argument("--nodes", type=int, default=None, help="with --optimal: discretisation nodes, >= 3 (default: 30)")
    p.add_argument("--solver", default=None, help="with --optimal: CLARABEL (default) or ECOS")
    p.add_argument("--discretisation", default=None, help="with --optimal: zoh (default) or foh")
    p.add_argument("--throttle-margin", type=float, default=None,
                   help="with --optimal: share of T0 kept free at each end of the throttle range (default: 0.1)")


def optimal_requested(args) -> bool:
    """True for ``--optimal``; a ScenarioError for its options given without it."""
    given = [flag for flag, value in (("--from-phase", args.from_phase), ("--from-state", args.from_state),
                                      ("--nodes", args.nodes), ("--solver", args.solver),
                                      ("--discretisation", args.discretisation),
                                      ("--throttle-margin", args.throttle_margin)) if value is not None]
    if given and not args.optimal:
        raise ScenarioError(f"{', '.join(given)}: only with --optimal")
    return bool(args.optimal)


def parse_state(text: str) -> tuple[np.ndarray, np.ndarray, float]:
    parts = text.split(",")
    try:
        values = [float(x) for x in parts]
    except ValueError:
        values = []
    if len(values) != 7 or not all(math.isfinite(v) for v in values):
        raise ScenarioError(f"--from-state: {text!r}: expected 7 numbers x,y,z,vx,vy,vz,m (m, m/s, kg)")
    return np.array(values[:3]), np.array(values[3:6]), values[6]


def planned_state(cfg: dict, phase: str) -> dict:
    """The planner's state at the start of ``phase`` and the propellant it needs from there to touchdown."""
    from ltv_assembly.build import build
    from ltv_gnc.planner import lateral_reference_gap, plan_mission

    cfg = {**cfg, "mission": {**cfg["mission"], "guidance": "capability"}}  # the planner models capability
    system, _ = build(cfg, cfg["run"]["seed"], disperse=False)
    guidance = system.gnc.guidance
    ic, run = cfg["initial"], cfg["run"]
    trace: list = []
    plan = plan_mission(guidance, ic["position_m"], ic["velocity_mps"], run["timeout_s"], run["crash_speed_mps"],
                        run["touchdown_arm_altitude_m"], trace=trace)
    event = next((e for e in plan.phases if e.phase == phase.upper()), None)
    if event is None:
        raise ScenarioError(f"{cfg['name']}: the planned mission never reaches the {phase} phase "
                            f"({plan.reason}); --from-state gives a start state")
    veh, ms = guidance.model.vehicle, guidance.mission
    dt = guidance.period_s
    i = next(k for k, row in enumerate(trace) if row[0] >= event.time_s - 1e-9)
    t, x, y, vx, vy, _vyd, _throttle = trace[i]
    burnt = veh.mass_flow_max_kgps * dt * sum(row[6] for row in trace[:i])  # the planner's eq. (7), step by step
    mass = max(veh.mass_dry_kg, veh.mass_initial_kg - burnt)
    z_d = ms.lateral_target_m
    sign = math.copysign(1.0, z_d)

    def z_ref(time_s: float) -> float:
        return z_d - sign * lateral_reference_gap(z_d, ms.position_reference_speed_mps,
                                                  ms.position_reference_accel_mps2, max(time_s, 0.0))

    vz = (z_ref(t + 0.5 * dt) - z_ref(t - 0.5 * dt)) / dt
    return {"phase": event.phase, "time_s": t, "position_m": np.array([x, y, z_ref(t)]),
            "velocity_mps": np.array([vx, vy, vz]), "mass_kg": mass,
            "planned_propellant_kg": (plan.propellant_needed_kg - (veh.mass_initial_kg - mass) if plan.feasible
                                      else None)}


def _node_ranges(nodes) -> str:
    out, start = [], None
    for k, i in enumerate(nodes):
        if start is None:
            start = i
        if k + 1 == len(nodes) or nodes[k + 1] != i + 1:
            out.append(f"{start}" if start == i else f"{start}-{i}")
            start = None
    return ",".join(out)


def _xyz(v) -> str:
    return ", ".join(f"{x + 0.0:.2f}" for x in np.round(v, 2))  # + 0.0: no "-0.00"


def describe(sol, start: dict, limits, thrust_max_n: float) -> str:
    from ltv_gnc.optimal import DescentMode

    reached = sol.mode == DescentMode.MIN_FUEL
    where = (f"from the start of {start['phase']} at t = {start['time_s']:.2f} s" if start.get("phase")
             else "from the given state")
    p, v = start["position_m"], start["velocity_mps"]
    lines = [
        f"optimal landing ({sol.mode}, {sol.nodes} nodes, {sol.discretisation}, {sol.solver}, {sol.solves} solves): "
        + (f"lands on the target in {sol.tf_s:.2f} s with {sol.propellant_kg:.3f} kg of propellant" if reached else
           f"TARGET OUT OF REACH: the closest landing is {sol.landing_error_m:.2f} m from it, in {sol.tf_s:.2f} s "
           f"with {sol.propellant_kg:.3f} kg of propellant"),
        f"  {where}: position ({_xyz(p)}) m, velocity ({_xyz(v)}) m/s, mass {start['mass_kg']:.2f} kg",
        f"  target ({_xyz(sol.target_m)}) m, landing point ({_xyz(sol.landing_point_m)}) m",
        (f"  limits: thrust {limits.thrust_min_n:g}-{limits.thrust_max_n:g} N, thrust acceleration <= "
        f"{limits.accel_max_mps2:g} m/s^2, pointing <= {limits.pointing_max_deg:g} deg from vertical, glide slope >= "
        f"{limits.glide_slope_deg:g} deg, speed <= {limits.speed_max_mps:g} m/s, final mass >= "
        f"{limits.final_mass_min_kg:g} kg; drag neglected"),
        "  limiting: " + ("; ".join(f"{lim} (nodes {_node_ranges(sol.active[lim])})" for lim in sol.limiting)
                          or "none"),
    ]
    planned = start.get("planned_propellant_kg")
    if planned is not None and planned > 0.0:
        lines.append(f"  the capability guidance (ltv plan) needs {planned:.3f} kg from the same point: optimum / "
                     f"capability = {sol.propellant_kg / planned:.3f}")
    if sol.relaxation_gap > 1e-6:
        lines.append(f"  relaxation gap {sol.relaxation_gap:.2g} (at the least thrust in the pointing cone)")
    if sol.discarded:
        lines.append("  final times of the search not solved accurately (not used): "
                     + ", ".join(f"{t:.3f} s ({status})" for t, status in sol.discarded))
    lines.append(f"  {'t [s]':>7} {'x [m]':>8} {'y [m]':>8} {'z [m]':>7} {'V [m/s]':>8} {'mass [kg]':>9} "
                 f"{'thrust [N]':>10} {'throttle':>8} {'tilt [deg]':>10}")
    rows = np.unique(np.linspace(0, sol.nodes - 1, min(TABLE_ROWS, sol.nodes)).round().astype(int))
    for k in rows:
        r, thrust = sol.positions_m[k], sol.thrust_n[k]
        magnitude = float(np.linalg.norm(thrust))
        tilt = math.degrees(math.acos(max(-1.0, min(1.0, thrust[1] / magnitude)))) if magnitude > 0.0 else 0.0
        r = np.round(r, 2) + 0.0
        lines.append(f"  {sol.times_s[k]:7.2f} {r[0]:8.2f} {r[1]:8.2f} {r[2]:7.2f} "
                     f"{np.linalg.norm(sol.velocities_mps[k]):8.2f} {sol.masses_kg[k]:9.3f} {magnitude:10.1f} "
                     f"{magnitude / thrust_max_n:8.3f} {tilt:10.2f}")
    return "\n".join(lines)


def cmd_plan_optimal(args) -> int:
    from ltv_assembly.build import nominal_model
    from ltv_gnc.optimal import (
        DescentError,
        DescentInfeasible,
        DescentLimits,
        DescentMode,
        solve_descent,
    )
    from ltv_plant.mission import MissionKind

    cfg = load_vehicle_scenario(args.scenario, args.set, "ltv plan --optimal")
    model = nominal_model(cfg)
    ms = cfg["mission"]
    target = np.array([ms["distance_m"] if ms["kind"] == MissionKind.HORIZONTAL else 0.0, 0.0, ms["lateral_target_m"]])
    try:
        limits = DescentLimits.from_vehicle(
            model.vehicle, model.actuators,
            throttle_margin=0.1 if args.throttle_margin is None else args.throttle_margin,
            reserve_kg=ms["propellant_reserve_kg"], gravity_mps2=model.gravity_mps2)
        if args.from_state is not None:
            r0, v0, m0 = parse_state(args.from_state)
            start = {"phase": None, "time_s": None, "position_m": r0, "velocity_mps": v0, "mass_kg": m0,
                     "planned_propellant_kg": None}
        else:
            start = planned_state(cfg, args.from_phase or "descent")
        sol = solve_descent(start["position_m"], start["velocity_mps"], start["mass_kg"], target, limits,
                            nodes=30 if args.nodes is None else args.nodes, solver=args.solver or "CLARABEL",
                            discretisation=args.discretisation or "zoh")
    except ScenarioError:
        raise
    except ValueError as exc:  # from the solver's argument checks: name the option
        name = str(exc).split(":", 1)[0]
        raise ScenarioError(f"{OPTIONS.get(name, name)}: {str(exc).split(':', 1)[-1].strip()}") from None
    except DescentInfeasible as exc:
        print(f"error: {cfg['name']}: no landing: {exc}", file=sys.stderr)
        return EXIT_REFUSED
    except DescentError as exc:
        print(f"error: {cfg['name']}: the solver failed: {exc}", file=sys.stderr)
        return EXIT_FAILED
    if args.json:
        out = {"scenario": cfg["name"], "start": {k: (v.tolist() if isinstance(v, np.ndarray) else v)
                                                  for k, v in start.items()},
               "limits": {k: getattr(limits, k) for k in limits.__dataclass_fields__} |
                         {"final_mass_min_kg": limits.final_mass_min_kg},
               "solution": sol.as_dict()}
        print(json.dumps(out, indent=2, default=float))
    else:
        print(describe(sol, start, limits, model.vehicle.thrust_max_n))
    if sol.mode != DescentMode.MIN_FUEL:
        print(f"error: {cfg['name']}: the target is out of reach: the closest landing is {sol.landing_error_m:.2f} m "
              f"from it", file=sys.stderr)
        return EXIT_REFUSED
    return EXIT_OK
