"""``ltv envelope SCENARIO``: flight envelope of section 6.1 (Figures 26-27).

A vertical scenario (scenario 1) gives the maximum altitude as a function of V; a
horizontal one (scenario 2) the maximum distance as a function of V and H.  See
:mod:`ltv_tools.envelope` for the procedure, the limits and the braking-altitude rule.
"""
from __future__ import annotations

from pathlib import Path

from .common import BAD_INPUT_ROW, EXIT_OK, EXIT_REFUSED, SET_HELP, exit_codes_help, load_vehicle_scenario


def cmd_envelope(args) -> int:
    from ltv_engines.summary import default_run_dir
    from ltv_plant.mission import MissionKind
    from ltv_tools import envelope as env

    cfg = load_vehicle_scenario(args.scenario, args.set, "ltv envelope")
    from ltv_assembly.planning import vehicle_check

    vehicle_check(cfg, force=args.force)  # a vehicle that cannot lift off has no envelope: exit 2
    kind = "altitude" if cfg["mission"]["kind"] == MissionKind.VERTICAL else "distance"
    speeds = env.parse_list(args.speeds, "speeds")
    altitudes = env.parse_list(args.altitudes, "altitudes") if kind == "distance" else None
    env._check(cfg, kind, speeds, altitudes, args.candidates, args.rounds, args.workers, args.braking)
    points = len(speeds) * (len(altitudes) if altitudes else 1)
    flights = points * args.candidates * args.rounds * (3 if args.braking == "best" else 1)
    if not args.quiet:
        import sys

        print(f"envelope: {points} point(s) x {args.candidates} candidates x {args.rounds} rounds"
              + (" x 3 braking rules" if args.braking == "best" else "") + f" = up to {flights} flights "
              f"(batch engine; each point's candidates fly together); the ETA appears after round 1, which "
              f"flies the longest flights", file=sys.stderr)
    out = Path(args.out) if args.out else default_run_dir(f"{cfg['name']}-envelope")
    from ltv.api import check_out_dir

    check_out_dir(out)
    result = env.run_envelope(cfg, out, speeds, altitudes, candidates=args.candidates, rounds=args.rounds,
                              braking_rule=args.braking, workers=args.workers, scheduler=args.scheduler,
                              progress=not args.quiet)
    print(env.describe(result))
    print(f"envelope folder: {out}")
    return EXIT_OK


def add_parser(sub) -> None:
    p = sub.add_parser("envelope", help="flight envelope: maximum altitude (vertical) or distance (horizontal), 6.1",
                       epilog=exit_codes_help((EXIT_OK, "the envelope is written"), BAD_INPUT_ROW,
                                              (EXIT_REFUSED, "a vehicle that cannot lift off even with its "
                                                             "propellant burned: it has no envelope "
                                                             "(--force sweeps it)")))
    p.add_argument("scenario", help="scenarios/case1.yaml (altitude vs V) or scenarios/case2.yaml (distance vs V, H)")
    p.add_argument("--speeds", default="5:25:2", help="V values: list 5,10,15 or range start:stop:step "
                                                      "(default 5:25:2)")
    p.add_argument("--altitudes", default="100:500:100",
                   help="H values of the horizontal flight (horizontal scenario; default 100:500:100)")
    p.add_argument("--candidates", type=int, default=8, help="flights per point and round (default 8)")
    p.add_argument("--rounds", type=int, default=3, help="rounds of the k-section search (default 3)")
    p.add_argument("--braking", default="fixed", metavar="RULE",
                   help="braking altitude y_f: fixed = the scenario's (default; the capability guidance plans "
                        "the braking to reach V_y4 there from any speed); scaled = max(y_f0, 13 (V/10)^2) m; "
                        "decel:A = max(y_f0, (V^2 - 1)/(2 A)) m; best = every point with fixed, decel:20 and "
                        "scaled, the best kept")
    p.add_argument("--workers", type=int, default=1, help="Dask worker processes (default 1: in this process)")
    p.add_argument("--scheduler", metavar="ADDRESS", help="an existing Dask scheduler")
    p.add_argument("--out", help="output folder (default runs/<scenario>-envelope-<timestamp>/)")
    p.add_argument("--set", action="append", metavar="SECTION.KEY=VALUE", help=SET_HELP)
    p.add_argument("--quiet", action="store_true", help="no progress line")
    p.add_argument("--force", action="store_true", help="sweep even a vehicle the planner says cannot lift off")
    p.set_defaults(func=cmd_envelope)
