"""``ltv report RUN_DIR``: an offline HTML report of a run (summary table and paper-style figures).

Writes ``index.html`` and the figure PNGs into ``--out`` (default
``RUN_DIR/report``) and prints the path of the page.  A ROS run folder with
only ``run.mcap`` (no ``history.csv``) is reported from the recording.
"""
from __future__ import annotations

import sys

from .common import EXIT_BAD_INPUT, EXIT_OK


def cmd_report(args) -> int:
    from ltv_tools.report import ReportError, build_report

    numbers = None
    if args.figures:
        try:
            numbers = [int(v) for v in args.figures.replace(" ", "").split(",") if v]
        except ValueError:
            print(f"error: --figures {args.figures!r}: expected figure numbers separated by commas", file=sys.stderr)
            return EXIT_BAD_INPUT
    try:
        index = build_report(args.run_dir, args.out, numbers)
    except (ReportError, OSError, ValueError) as exc:
        print(f"error: {exc}", file=sys.stderr)
        return EXIT_BAD_INPUT
    print(index)
    return EXIT_OK


def add_parser(sub) -> None:
    r = sub.add_parser("report", help="write an offline HTML report (summary and figures) of a run folder")
    r.add_argument("run_dir", metavar="RUN_DIR", help="run folder written by 'ltv run --out'")
    r.add_argument("--out", help="output folder (default RUN_DIR/report)")
    r.add_argument("--figures", metavar="N[,N...]", help="only these paper figure numbers (default: all that apply)")
    r.set_defaults(func=cmd_report)
