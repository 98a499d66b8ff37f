"""``ltv plan SCENARIO [--set ...]``: what the planner predicts for a mission, before anything flies.

Prints the phase timeline (start time, altitude, abscissa), the propellant needed against the
propellant available with the reserve, the peak acceleration and throttle, and the verdict
(:mod:`ltv_gnc.planner`) of the guidance the scenario flies (``mission.guidance``: the planner
runs its phase manager and references).  Exit 0 for a mission the vehicle can fly, 3 for one it
cannot (the message names the limiting quantity), 2 for a bad input, 1 when the ``--optimal``
solver fails; ``--json`` writes the plan as JSON on stdout.
"""
from __future__ import annotations

import json
import sys

from ltv_gnc.guidance_types import GuidanceKind

from . import plan_optimal
from .common import BAD_INPUT_ROW, EXIT_FAILED, EXIT_OK, EXIT_REFUSED, exit_codes_help, load_vehicle_scenario


def cmd_plan(args) -> int:
    from ltv_assembly.planning import diverts, gated, plan

    if plan_optimal.optimal_requested(args):
        return plan_optimal.cmd_plan_optimal(args)
    cfg = load_vehicle_scenario(args.scenario, args.set, "ltv plan")
    p = plan(cfg)  # the guidance the scenario flies (capability, paper or shaped; optimal: capability's)
    verdicts = diverts(cfg)  # which of its retargets each guidance flies
    optimal = cfg["mission"]["guidance"] == GuidanceKind.OPTIMAL
    if args.json:
        extra = {"scenario_guidance": cfg["mission"]["guidance"]}
        if optimal:
            extra["optimal_descent"] = OPTIMAL_NOTE
        print(json.dumps({**p.as_dict(), **extra, "checked_before_flying": gated(cfg),
                          "diverts": [v.as_dict() for v in verdicts]}, indent=2))
    else:
        print(p.describe())
        if optimal:
            print(f"  optimal guidance: {OPTIMAL_NOTE}")
        if verdicts:
            print("  diverts (mission.retarget), capability and optimal guidance:")
            for v in verdicts:
                print(v.describe())
        if not gated(cfg):
            print(f"  not checked before flying: ltv run flies a {p.guidance!r} mission whatever this verdict "
                  "(only 'capability' and 'optimal' missions are refused)")
    if not p.feasible:
        print(f"error: {cfg['name']}: mission beyond the vehicle (limiting: {p.limiting}): {p.reason}", file=sys.stderr)
        return EXIT_REFUSED
    return EXIT_OK


OPTIMAL_NOTE = ("this plan is the capability guidance's, which an optimal mission flies up to its descent; the "
                "fuel-optimal descent itself is not in it (it lands sooner, on less propellant): ltv plan --optimal "
                "plans the descent")
"""What ``ltv plan`` says of an ``optimal`` mission's plan."""


def add_parser(sub) -> None:
    p = sub.add_parser("plan",
                       help="predict a mission (timeline, propellant, peak acceleration) and say if it is flyable",
                       epilog=exit_codes_help(
                           (EXIT_OK, "the mission is feasible: the planner predicts a landing (nothing is flown)"),
                           (EXIT_FAILED, "--optimal: the descent solver failed (the message says how); no verdict"),
                           BAD_INPUT_ROW,
                           (EXIT_REFUSED, ("the mission is beyond the vehicle: the planner predicts no landing (the "
                                           "message names the limiting quantity); ltv run and ltv mc refuse a "
                                           "capability or optimal mission so too (a paper or shaped one is "
                                           "planned but flown: not checked before flying); with "
                                           "--optimal: the target is out of reach (the closest landing is printed)"))))
    p.add_argument("scenario", help="scenario YAML file, e.g. scenarios/case1.yaml")
    p.add_argument("--set", action="append", metavar="SECTION.KEY=VALUE", help="override a scenario value")
    p.add_argument("--json", action="store_true", help="the plan as JSON")
    plan_optimal.add_arguments(p)
    p.set_defaults(func=cmd_plan)
