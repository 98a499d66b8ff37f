"""The ``ltv`` command line.

Each sub-command lives in its own module of :mod:`ltv.commands` with an
``add_parser(subparsers)`` function; ``COMMANDS`` lists them in help order.

Exit codes: 0 success; 1 a flight that did not land (crashed, fuel exhausted,
timeout) or an assertion that failed; 2 bad input (scenario, arguments);
130 interrupted.
"""
from __future__ import annotations

import argparse
import importlib
import sys

from .commands.common import EXIT_BAD_INPUT, EXIT_INTERRUPTED
from ltv_assembly.scenario import ScenarioError

COMMANDS = ("run", "plan", "trim", "linearize", "figures", "replay", "report", "mc", "envelope", "ros-flags")


def build_parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(prog="ltv", description="Launcher Testing Vehicle software-in-the-loop simulator")
    sub = p.add_subparsers(dest="command", required=True)
    for name in COMMANDS:
        importlib.import_module(f"ltv.commands.{name.replace('-', '_')}").add_parser(sub)
    return p


def main(argv: list[str] | None = None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    try:
        return args.func(args)
    except ScenarioError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return EXIT_BAD_INPUT
    except KeyboardInterrupt:
        print("interrupted", file=sys.stderr)
        return EXIT_INTERRUPTED


if __name__ == "__main__":
    sys.exit(main())
