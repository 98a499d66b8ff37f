"""Helpers shared by the ``ltv`` sub-commands."""
from __future__ import annotations

import argparse
import sys

from ltv_assembly.names import ExitCode
from ltv_assembly.scenario import ScenarioError

# the sub-commands' names of the members of ltv_assembly.names.ExitCode
EXIT_OK, EXIT_FAILED, EXIT_BAD_INPUT, EXIT_REFUSED, EXIT_INTERRUPTED = (
    ExitCode.OK, ExitCode.FAILED, ExitCode.BAD_INPUT, ExitCode.REFUSED, ExitCode.INTERRUPTED)


def exit_codes_help(*rows: tuple[int, str]) -> str:
    """The ``exit codes:`` table of a command's --help from its own (code, meaning) rows."""
    import textwrap

    return "exit codes:\n" + "\n".join(textwrap.fill(text, 100, initial_indent=f"  {int(code):<4} ",
                                                       subsequent_indent=" " * 7) for code, text in rows)


BAD_INPUT_ROW = (EXIT_BAD_INPUT, ("bad input: unknown scenario key, value out of range, bad option, missing file "
                                  "(nothing is done, no output folder)"))
REFUSED_ROW = (EXIT_REFUSED, ("the planner refuses the mission: valid input, beyond the vehicle (the message names the "
                              "limiting quantity); nothing is flown, no run folder; --force flies it"))
INTERRUPTED_ROW = (EXIT_INTERRUPTED, "interrupted (Ctrl-C)")
FLIGHT_EXIT_HELP = exit_codes_help(
    (EXIT_OK, "the flight landed; every --assert holds"),
    (EXIT_FAILED, "the flight did not land (crashed, fuel exhausted, timeout, a node died), a generic body's state "
                   "diverged, or a failed --assert"),
    BAD_INPUT_ROW, REFUSED_ROW, (EXIT_INTERRUPTED, "interrupted (Ctrl-C); the recording is closed and complete"))
DONE_EXIT_HELP = exit_codes_help((EXIT_OK, "done"), BAD_INPUT_ROW)
"""The table of a command that flies nothing and judges nothing: it does its work or refuses the input."""
EXIT_CODES_HELP = exit_codes_help(
    (EXIT_OK, "success (ltv run: the flight landed, every --assert holds; ltv plan: the mission is feasible)"),
    (EXIT_FAILED, "a flight that did not land, a failed --assert, a check that failed (each command's --help)"),
    BAD_INPUT_ROW, REFUSED_ROW, INTERRUPTED_ROW)
"""The table of ``ltv --help``: every code, each command's --help says which of them it uses."""

def load_vehicle_scenario(path, set_values: list[str] | None, command: str) -> dict:
    """The scenario of a command that flies or analyses the LTV, validated; a generic body is refused.

    Parameters
    ----------
    path : str or Path
        The scenario file.
    set_values : list of str or None
        The command's ``--set`` items.
    command : str
        The command's name, for the message (e.g. ``"ltv mc"``).

    Returns
    -------
    dict
        The resolved scenario.

    Raises
    ------
    ScenarioError
        A bad scenario, or one that describes a generic rigid body (``body.enabled: true``).
    """
    from ltv.api import refuse_body
    from ltv_assembly.scenario import load

    cfg = load(path, parse_set(set_values))
    refuse_body(cfg, command)
    return cfg


def choices(members) -> list[str]:
    """An argparse ``choices`` list of enum members (``ltv_assembly.names``): their plain values in
    alphabetical order, so that a wrong value's message lists ``'inprocess', 'ros'`` (argparse shows the
    repr of each choice, which for a member is ``<Engine.INPROCESS: 'inprocess'>``).
    """
    return sorted(str(m) for m in members)


SET_HELP = ("override a scenario value, e.g. --set mission.speed_mps=12 (repeatable; "
            "'ltv keys' lists the keys with units and ranges)")
SCENARIO_HELP = "scenario YAML file, e.g. scenarios/case1.yaml"


class HelpFormatter(argparse.RawDescriptionHelpFormatter, argparse.ArgumentDefaultsHelpFormatter):
    """Keeps the line breaks of descriptions and epilogs (the exit-code table)."""

    def _get_help_string(self, action):  # no "(default: None)" noise; most helps state their default
        help_text = action.help or ""
        if "%(default)" in help_text or "default" in help_text or action.default in (None, False, [], "",
                                                                                      argparse.SUPPRESS):
            return help_text
        return help_text + " (default: %(default)s)"


def parse_set(values: list[str]) -> dict:
    """``--set section.key=value`` (value parsed as YAML) into a nested override mapping; a list section
    takes an index, ``--set faults.0.fraction=0.3``.
    """
    import re

    from ltv_assembly.scenario import excerpt, safe_yaml

    out: dict = {}
    for item in values or []:
        if isinstance(item, str) and "=" in item and item.split("=", 1)[0] in ("faults", "fault_draws"):
            key, raw = item.split("=", 1)  # a whole list: --set "faults=[...]"
            out[key] = safe_yaml(raw, f"--set {key}")
            continue
        if not isinstance(item, str) or len(item) > 10_000:
            raise ScenarioError(f"--set {excerpt(item)}: expected section.key=value of at most 10000 characters")
        key = item.split("=", 1)[0].strip()
        if "=" not in item or not re.fullmatch(r"[A-Za-z_][A-Za-z0-9_]*(\.[0-9]{1,4})?\.[A-Za-z_][A-Za-z0-9_]*", key):
            raise ScenarioError(f"--set {excerpt(item)}: expected section.key=value, e.g. --set mission.speed_mps=12")
        raw = item.split("=", 1)[1]
        section, sub = key.split(".", 1)
        value = safe_yaml(raw, f"--set {key}")
        if sub in out.get(section, {}):
            raise ScenarioError(f"--set {key}: given twice; give each key once")
        if isinstance(value, (dict, list)) and any(isinstance(v, (dict, list)) for v in
                                                   (value.values() if isinstance(value, dict) else value)):
            raise ScenarioError(f"--set {key}: {excerpt(value)}: a value is a number, a word or a flat list")
        out.setdefault(section, {})[sub] = value
    return out


def is_tty(stream=None) -> bool:
    stream = stream or sys.stderr
    try:
        return stream.isatty()
    except (AttributeError, ValueError):
        return False
