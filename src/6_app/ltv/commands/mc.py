"""``ltv mc SCENARIO --runs N --seed S``: a Monte Carlo campaign of the trajectory dispersion (section 6.3)."""
from __future__ import annotations

import sys
from pathlib import Path

from ltv_assembly.names import CAMPAIGN_ENGINES, Engine
from ltv_assembly.scenario import ScenarioError

from .common import (
    BAD_INPUT_ROW,
    EXIT_FAILED,
    EXIT_OK,
    INTERRUPTED_ROW,
    REFUSED_ROW,
    SET_HELP,
    choices,
    exit_codes_help,
    load_vehicle_scenario,
)

try:  # the CI gates (ltv/gates.py) are optional
    from ltv_tools.reports.gates import add_gate_arguments, apply_gates
except ImportError:  # pragma: no cover - before gates.py exists
    add_gate_arguments = apply_gates = None


def cmd_mc(args) -> int:
    from ltv_engines.summary import default_run_dir
    from ltv_tools import campaigns as mc

    # Every argument is checked before anything is flown or written (exit 2, no folder).
    cfg = load_vehicle_scenario(args.scenario, args.set, "ltv mc")
    from ltv_assembly.planning import check

    check(cfg, force=args.force)  # a mission beyond the nominal vehicle: exit 3, nothing flown or written
    if args.engine == Engine.ROS or args.only is not None:  # --only flies its member through the graph
        from ltv.api import refuse_unclipped_on_the_graph

        refuse_unclipped_on_the_graph(cfg)
    mc.check_arguments(args.runs, args.seed, args.workers, args.batch_size, args.only, args.engine)
    if args.only is None and apply_gates is not None:  # a typo in a gate costs no campaign
        from ltv_tools.reports.gates import gate_argument_problems

        bad = gate_argument_problems(args, mc.GATE_PATHS)
        if bad:
            raise ScenarioError("; ".join(bad))
    if args.scheduler and args.engine == Engine.ROS:
        raise ScenarioError("--scheduler: the ros engine flies its graphs on this machine; use --engine batch")
    if args.only is not None:
        base = Path(args.out) if args.out else default_run_dir(f"{cfg['name']}-mc-member-{args.only}")
        run_dir = base / f"member-{args.only:06d}-ros" if args.out else base
        from ltv_engines.ros_engine import progress_printer

        summary = mc.fly_only(cfg, args.runs, args.seed, args.only, run_dir,
                              progress=None if args.quiet else progress_printer())
        if not args.quiet:
            sys.stderr.write("\n")
        row = summary["row"]
        print(f"member {args.only} (seed {row['seed']}): {row['status']}: T={_f(row['T_s'])} s  "
              f"V={_f(row['V_mps'])} m/s  X={_f(row['X_m'])} m  Z={_f(row['Z_m'])} m")
        if "matches_campaign" in summary:
            print("touchdown " + ("identical to" if summary["matches_campaign"] else "DIFFERENT from") +
                  f" the campaign's row {args.only} ({run_dir.parent / 'members.csv'})")
        print(f"run folder: {run_dir} (run.mcap)")
        code = EXIT_OK if row["status"] == "landed" else EXIT_FAILED
        if summary.get("matches_campaign") is False:
            code = EXIT_FAILED
        return code
    out_dir = Path(args.out) if args.out else default_run_dir(f"{cfg['name']}-mc")
    from ltv.api import check_out_dir

    check_out_dir(out_dir)
    try:
        summary = mc.run_campaign(cfg, args.runs, args.seed, out_dir, engine=args.engine, workers=args.workers,
                                  batch_size=args.batch_size, scheduler=args.scheduler, progress=not args.quiet,
                                  plots=not args.no_plots)
    except mc.WorkerError as exc:  # nothing written: the campaign folder is removed
        print(f"error: {exc}", file=sys.stderr)
        return EXIT_FAILED
    print(f"campaign folder: {out_dir}")
    code = EXIT_OK
    if apply_gates is not None and (getattr(args, "assertions", None) or getattr(args, "junit", None)):
        code = apply_gates(args, mc.gate_values(summary), suite=cfg["name"], outcome="mc")
    return code


def _f(v) -> str:
    return "-" if v is None else f"{v:.3f}"


def add_parser(sub) -> None:
    p = sub.add_parser("mc", help="Monte Carlo campaign: dispersions and sensor noise (section 6.3, Tables 13-14)",
                       epilog=exit_codes_help(
                           (EXIT_OK, "the campaign is written and every --assert holds (members that did not land "
                                     "are counted in it, they fail only a gate); --only: the member landed"),
                           (EXIT_FAILED, "a failed --assert, a worker that failed (nothing written), --only: the "
                                         "member did not land or differs from its campaign row"),
                           BAD_INPUT_ROW, REFUSED_ROW, INTERRUPTED_ROW))
    p.add_argument("scenario", help="scenario YAML file, e.g. scenarios/case1.yaml")
    p.add_argument("--runs", type=int, default=500, help="members of the campaign (default 500, as the paper)")
    p.add_argument("--seed", type=int, default=0, help="campaign seed S; member i flies with seed S*1000000+i")
    p.add_argument("--out", help="campaign folder (default runs/<scenario>-mc-<timestamp>/)")
    p.add_argument("--engine", default=Engine.BATCH, choices=choices(CAMPAIGN_ENGINES),
                   help="batch: members vectorised together (default); inprocess: one scalar flight after the "
                        "other; ros: every member through the ROS node graph (run.mcap each)")
    p.add_argument("--workers", type=int, default=None,
                   help="worker processes on this machine (batch/inprocess: forked from this one once the kernels "
                        "are loaded) or graphs flown at a time (ros); default 1 (the chunks flown in this process)")
    p.add_argument("--batch-size", type=int, default=None,
                   help="members per chunk (one chunk per task; default: runs/workers, at most 5000, "
                        "chunks of equal size)")
    p.add_argument("--scheduler", metavar="ADDRESS", help="an existing Dask scheduler, e.g. tcp://host:8786")
    p.add_argument("--only", type=int, metavar="I",
                   help="re-fly member I alone (same seed and dispersion) through the ROS graph and record its "
                        "run.mcap; with --out the campaign folder, its touchdown is compared with row I")
    p.add_argument("--set", action="append", metavar="SECTION.KEY=VALUE", help=SET_HELP)
    p.add_argument("--no-plots", action="store_true", help="skip the trajectory-beam figures")
    p.add_argument("--quiet", action="store_true", help="no progress bar")
    p.add_argument("--force", action="store_true", help="fly a mission the planner refuses (ltv plan)")
    if add_gate_arguments is not None:
        add_gate_arguments(p, "'failures==0', 'V.mean<=1.1', 'landing_error_m.max<=0.5' (the paths: "
                              "ltv_tools.campaigns.GATE_PATHS)")
    p.set_defaults(func=cmd_mc)
