"""ltv verify [SCENARIO ...] --reference DIR: the NESC check cases, flown and compared.

Each scenario describes a generic rigid body (body.enabled: true; scenarios/verify/ holds
the atmospheric check cases 1 to 10 of NASA/TM-2015-218675).  The body is flown (a run folder per
case under --out: history.csv with its units in history.csv.md), then compared with every reference
tool of its case in DIR (the check cases' CSV files, imperial units, resampled on the reference's
times): for each signal the largest deviation from the tools' mean, in % of the signal's range,
beside the largest deviation of any reference tool from that mean.  A plot per case and the table
docs/verification.md are written.  Exit 1 when a signal is outside the tools' spread.
"""
from __future__ import annotations

import sys
from datetime import datetime, timezone
from pathlib import Path

from ltv_assembly.scenario import ScenarioError, load

from .common import EXIT_FAILED, EXIT_OK, SET_HELP, parse_set

DEFAULT_SCENARIOS = "scenarios/verify/nesc_*.yaml"

EXIT_HELP = """exit codes:
  0    every signal of every case within the reference tools' spread
  1    a signal outside it (the table says which), or a case whose flight diverged (not compared)
  2    bad input: a scenario that is not a valid body scenario, no or unreadable reference data for a case
       (nothing is flown)"""


def cmd_verify(args) -> int:
    from ltv_engines.body import body_from_config, fly_body, write_body_run
    from ltv_tools import verification as ver

    paths = [Path(p) for p in args.scenarios] or sorted(Path().glob(DEFAULT_SCENARIOS))
    if not paths:
        raise ScenarioError(f"no scenario given and none matches {DEFAULT_SCENARIOS}")
    overrides = parse_set(args.set)
    cases, missing = [], []
    for path in paths:  # every input checked before anything is flown, the reference files read too
        cfg = load(path, overrides)
        if not cfg["body"]["enabled"]:
            raise ScenarioError(f"{path}: body.enabled: false; ltv verify flies generic bodies (body.enabled: true)")
        try:
            case = cfg["body"]["check_case"] or ver.case_of(cfg["name"])
            tools = ver.read_tools(ver.reference_files(Path(args.reference), case))
        except ver.ReferenceError as exc:
            missing.append(f"{path}: {exc}")
            continue
        cases.append((cfg, case, tools))
    if missing:
        raise ScenarioError("; ".join(missing))
    stamp = datetime.now(timezone.utc).strftime("%Y%m%dT%H%M%SZ")
    out_root = Path(args.out) if args.out else Path("runs") / f"verify-{stamp}"
    results, plots, diverged = [], {}, []
    for cfg, case, tools in cases:
        flight = fly_body(body_from_config(cfg), cfg["body"]["duration_s"], cfg["run"]["record_every"])
        run_dir = out_root / cfg["name"]
        write_body_run(run_dir, cfg, flight)
        if flight.status == "diverged":
            print(f"# {cfg['name']}: not compared: {flight.failure}; run folder {run_dir}\n")
            diverged.append(cfg["name"])
            continue
        history = {n: flight.column(n) for n in ("t",) + tuple(s.ours for s in ver.SIGNALS)}
        result = ver.compare_tools(case, cfg["name"], history, tools)
        results.append(result)
        print(ver.format_case(result))
        print(f"# flown in {flight.wall_time_s:.2f} s ({flight.status}); run folder {run_dir}\n")
        if args.plots:
            plot = ver.plot_case(result, Path(args.plots) / f"{cfg['name']}.png")
            plots[case] = plot.as_posix()
    if args.table:
        table = Path(args.table)
        rel = {c: _relative(p, table.parent) for c, p in plots.items()}
        table.parent.mkdir(parents=True, exist_ok=True)
        table.write_text(ver.markdown_table(results, rel, "ltv verify --reference " + Path(args.reference).as_posix()))
        print(f"# table: {table}")
    bad = [(r.scenario, s.signal.key) for r in results for s in r.signals if not s.ok]
    if bad or diverged:
        if bad:
            print("out of bound: " + ", ".join(f"{c} {k}" for c, k in bad), file=sys.stderr)
        if diverged:
            print("diverged (not compared): " + ", ".join(diverged), file=sys.stderr)
        return EXIT_FAILED
    excepted = [(r.case, s.signal.key) for r in results for s in r.signals if not s.within_bound]
    line = (f"# all {sum(len(r.signals) for r in results)} signals of {len(results)} case(s) within the reference "
            "tools' spread")
    if excepted:
        line += (f", {len(excepted)} of them as measured, explained exceptions within the tools' leave-one-out "
                 f"spread ({', '.join(f'{c} {k}' for c, k in excepted)}: docs/verification.md)")
    print(line)
    return EXIT_OK


def _relative(path: str, start: Path) -> str:
    import os

    return Path(os.path.relpath(Path(path).resolve(), start.resolve())).as_posix()


def add_parser(sub) -> None:
    v = sub.add_parser("verify", help="fly the NESC check cases and compare them with the reference tools",
                       description=__doc__, epilog=EXIT_HELP)
    v.add_argument("scenarios", nargs="*", metavar="SCENARIO",
                   help=f"body scenarios (default: {DEFAULT_SCENARIOS})")
    v.add_argument("--reference", default="tests/data/nesc", metavar="DIR",
                   help="the check cases' CSV files: DIR/CASE_*/*.csv or DIR/CASE_*.csv, CASE = body.check_case "
                        "(default: tests/data/nesc)")
    v.add_argument("--out", default="", metavar="DIR", help="run folders, one per case (default: runs/verify-STAMP)")
    v.add_argument("--plots", default="docs/img/verification", metavar="DIR",
                   help="one plot per case, CASE.png ('' for none; default: docs/img/verification)")
    v.add_argument("--table", default="docs/verification.md", metavar="FILE",
                   help="the Markdown table of every case ('' for none; default: docs/verification.md)")
    v.add_argument("--set", action="append", metavar="SECTION.KEY=VALUE", help=SET_HELP)
    v.set_defaults(func=cmd_verify)
