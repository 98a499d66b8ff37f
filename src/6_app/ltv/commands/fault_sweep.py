"""``ltv fault-sweep SCENARIO --fault KIND --param NAME --values LIST``: per phase, the largest fault survived.

See :mod:`ltv.fault_sweep` for the procedure and the survival criterion (lands at
<= 2 m/s within 0.5 m of the target).
"""
from __future__ import annotations

from pathlib import Path

from ltv_assembly.scenario import ScenarioError

from .common import EXIT_OK, load_vehicle_scenario


def _base(items) -> dict:
    import yaml

    out = {}
    for item in items or []:
        if "=" not in item:
            raise ScenarioError(f"--with {item!r}: expected NAME=VALUE, e.g. --with axis=n")
        k, v = item.split("=", 1)
        out[k] = yaml.safe_load(v)
    return out


def cmd_fault_sweep(args) -> int:
    from ltv_engines.summary import default_run_dir
    from ltv_tools import envelope as env, fault_sweep as fs

    cfg = load_vehicle_scenario(args.scenario, args.set, "ltv fault-sweep")
    values = env.parse_list(args.values, "values")
    phases = [p.strip() for p in args.phases.split(",")] if args.phases else None
    base = _base(args.with_)
    if args.duration is not None:
        base["duration_s"] = args.duration
    fs.check(cfg, args.fault, args.param, values, phases or fs.phases_of(cfg), base)
    out = Path(args.out) if args.out else default_run_dir(f"{cfg['name']}-fault-sweep")
    result = fs.run_sweep(cfg, out, args.fault, args.param, values, phases, base, progress=not args.quiet)
    print(fs.describe(result))
    print(f"sweep folder: {out}")
    return EXIT_OK


def add_parser(sub) -> None:
    p = sub.add_parser("fault-sweep", help="per flight phase, the largest fault the built-in GNC survives")
    p.add_argument("scenario", help="scenario YAML file, e.g. scenarios/case1.yaml")
    p.add_argument("--fault", required=True, metavar="KIND", help="fault kind (docs/faults.md), e.g. thrust_loss")
    p.add_argument("--param", required=True, metavar="NAME",
                   help="the swept parameter of the kind (e.g. fraction, angle_deg) or duration_s")
    p.add_argument("--values", required=True, help="values: list 0.1,0.2 or range start:stop:step")
    p.add_argument("--phases", help="comma-separated phases (default: every phase of the mission)")
    p.add_argument("--with", dest="with_", action="append", metavar="NAME=VALUE",
                   help="another parameter of the fault, fixed (e.g. --with axis=n)")
    p.add_argument("--duration", type=float, metavar="S", help="fault duration (default: permanent)")
    p.add_argument("--out", help="output folder (default runs/<scenario>-fault-sweep-<timestamp>/)")
    p.add_argument("--set", action="append", metavar="SECTION.KEY=VALUE", help="override a scenario value")
    p.add_argument("--quiet", action="store_true", help="no progress line")
    p.set_defaults(func=cmd_fault_sweep)
