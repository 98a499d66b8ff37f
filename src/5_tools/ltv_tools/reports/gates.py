"""Pass/fail gates for CI: ``--assert EXPR`` (repeatable) and ``--junit FILE``.

An assertion is ``PATH OP NUMBER``: ``PATH`` a dotted path into the values
that a command produced (``summary.json`` for ``ltv run``, the campaign
statistics for ``ltv mc``), ``OP`` one of ``<= < >= > == !=``, ``NUMBER`` a
decimal or scientific number (``inf`` allowed, ``nan`` not).  Whitespace
around the parts is ignored::

    ltv run scenarios/case1.yaml --assert "landing_error_m<=0.5" --assert "touchdown.speed_mps <= 2"
    ltv mc scenarios/case1.yaml --runs 100 --assert "X.std<=0.3" --assert "failures==0" --junit mc.xml

Expressions are checked when the arguments are parsed, so a malformed one
stops the command (exit 2) before anything is flown.  After the command,
:func:`apply_gates` evaluates each assertion, prints the failing ones with
their actual value and the passing ones on one compact line, optionally
writes a JUnit XML report (one ``<testcase>`` per assertion, see
:mod:`ltv_tools.reports.junit`), and returns the exit code: 0 all hold, 1 at least one does
not hold or cannot be evaluated (missing path, null or NaN value: a JUnit
``<error>``), 2 a malformed assertion.
"""
from __future__ import annotations

import argparse
import difflib
import json
import math
import operator
import re
import sys
from collections.abc import Iterable, Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from ltv_assembly.names import ExitCode

from .junit import TestCase, TestSuite, write_junit

__all__ = ["Assertion", "GateError", "GateResult", "add_gate_arguments", "apply_gates", "evaluate", "lookup",
           "parse_assertion", "unknown_paths", "gate_argument_problems", "RUN_SUMMARY_PATHS", "MAPPING_PATHS"]

OPS = {"<=": operator.le, "<": operator.lt, ">=": operator.ge, ">": operator.gt, "==": operator.eq,
       "!=": operator.ne}
_EXPR = re.compile(r"^\s*(?P<path>[^\s<>=!]+)\s*(?P<op><=|>=|==|!=|<|>)\s*(?P<num>[^\s<>=!]\S*)\s*$")
_PATH = re.compile(r"^[A-Za-z_][A-Za-z0-9_]*(\.[A-Za-z0-9_]+)*$")

RUN_SUMMARY_PATHS = (
    "scenario", "scenario_file", "engine", "seed", "status",
    "touchdown", "touchdown.time_s", "touchdown.speed_mps", "touchdown.vertical_speed_mps",
    "touchdown.horizontal_speed_mps", "touchdown.x_m", "touchdown.z_m",
    "landing_error_m", "target", "target.x_m", "target.z_m",
    "max_accel_mps2", "fuel_used_kg", "sim_time_s", "wall_time_s", "real_time_factor",
    "max_lateral_deviation_m", "max_lateral_speed_mps",
    "dispersion", "dispersion.cd", "dispersion.focus", "dispersion.mass", "dispersion.inertia",
    # the descent yardstick (ltv_gnc.yardstick)
    "descent_start_s", "descent_propellant_kg", "optimal_descent_propellant_kg", "descent_propellant_ratio",
    "descent_yardstick", "descent_yardstick.*",
    # ros engine
    "mode", "gnc", "domain_id", "graph_wall_time_s", "failed_node", "failure", "failsafe_at_s",
    "exit_codes.*", "rejected_messages.*", "recorded_messages.*", "recording", "timing.*",
    "impact", "impact.time_s", "impact.speed_mps", "impact.vertical_speed_mps", "impact.horizontal_speed_mps",
    "impact.x_m", "impact.z_m", "impact.distance_from_target_m", "intrusion", "intrusion.*",
    "rejected_kinds", "rejected_kinds.*", "foreign_messages", "foreign_messages.*", "allow_foreign",
    "foreign_publishers", "foreign_publishers.*", "extra_subscribers", "extra_subscribers.*", "endpoints",
    "endpoints.*", "faults", "faults.*", "faults_never_acted", "faults_never_acted.*", "faults_never_acted_count",
    "recorded_messages_total",
    # the handshake and the end of the run, real-time counts (docs/interface.md)
    "recorded_sync_messages", "recorded_sync_messages.*", "handshake", "handshake.*", "ready_received",
    "ready_received.*", "end_reason", "gnc_exit",
    "realtime.plant_ticks", "realtime.late_plant_ticks", "realtime.sensor_ticks_published",
    "realtime.sensor_ticks_skipped", "realtime.sensor_ticks_repeated", "realtime.gnc_ticks_without_command",
    "realtime.commands_late", "realtime.gnc_inputs_late", "realtime.command_latency.*",
)
"""The paths of a ``summary.json`` of ``ltv run`` (``.*``: any key below)."""

MAPPING_PATHS = frozenset({
    "touchdown", "target", "dispersion", "descent_yardstick", "impact", "intrusion", "rejected_kinds",
    "foreign_messages", "foreign_publishers", "extra_subscribers", "endpoints", "faults", "faults_never_acted",
    "recorded_sync_messages", "handshake", "ready_received", "exit_codes", "rejected_messages", "recorded_messages",
    "timing", "realtime.command_latency"})
"""Paths of :data:`RUN_SUMMARY_PATHS` that hold a mapping or a list: not a value a gate compares."""


class GateError(ValueError):
    """A malformed assertion."""


@dataclass(frozen=True)
class Assertion:
    """``path op threshold``, parsed from ``text``."""

    path: str
    op: str
    threshold: float
    text: str
    word: str | None = None  # ``status==landed``: == and != also compare with a bare word

    def __str__(self) -> str:
        return f"{self.path} {self.op} {self.number}"

    @property
    def number(self) -> str:
        """The threshold as written (``2`` rather than ``2.0``)."""
        m = _EXPR.match(self.text)
        return m.group("num") if m else f"{self.threshold:g}"

    def holds(self, value) -> bool:
        if self.word is not None:
            return bool(OPS[self.op](str(value), self.word))
        return bool(OPS[self.op](value, self.threshold))


@dataclass(frozen=True)
class GateResult:
    """The outcome of one assertion: ``outcome`` is ``pass``, ``fail`` or ``error``."""

    assertion: Assertion
    outcome: str
    actual: Any
    message: str

    @property
    def passed(self) -> bool:
        return self.outcome == "pass"


def parse_assertion(text: str) -> Assertion:
    """Parse ``PATH OP NUMBER`` (e.g. ``landing_error_m<=0.5``); raise :class:`GateError` when malformed."""
    if not isinstance(text, str) or not text.strip():
        raise GateError("empty assertion; expected PATH OP NUMBER, e.g. landing_error_m<=0.5")
    m = _EXPR.match(text)
    if m is None:
        hint = ""
        if re.search(r"=<|=>", text):
            hint = " (write <= or >=)"
        elif re.search(r"(?<![<>=!])=(?!=)", text):
            hint = " (use == for equality)"
        raise GateError(f"{text!r}: expected PATH OP NUMBER with OP one of {' '.join(OPS)}, "
                        f"e.g. landing_error_m<=0.5{hint}")
    path, op, num = m.group("path"), m.group("op"), m.group("num")
    if not _PATH.match(path):
        raise GateError(f"{text!r}: {path!r} is not a dotted path of names (letters, digits, _), "
                        "e.g. touchdown.speed_mps")
    try:
        value = float(num)
    except ValueError:
        if op in ("==", "!=") and re.fullmatch(r"[A-Za-z_][A-Za-z0-9_]*", num):
            return Assertion(path, op, math.nan, text.strip(), word=num)
        raise GateError(f"{text[:80]!r}: {num[:40]!r} is not a number (== and != also take a word, "
                        "e.g. status==landed)") from None
    if math.isnan(value):
        raise GateError(f"{text!r}: the threshold cannot be NaN")
    return Assertion(path, op, value, text.strip())


def _assertion_arg(text: str) -> Assertion:
    try:
        return parse_assertion(text)
    except GateError as exc:
        raise argparse.ArgumentTypeError(str(exc)) from None


def add_gate_arguments(parser: argparse.ArgumentParser,
                       examples: str = "'landing_error_m<=0.5', 'touchdown.speed_mps<=2'") -> None:
    """Add ``--assert EXPR`` (repeatable; validated at parse time, exit 2) and ``--junit FILE`` to ``parser``;
    ``examples`` are valid assertions of the command, for its help.
    """
    g = parser.add_argument_group("CI gates")
    g.add_argument("--assert", dest="assertions", action="append", type=_assertion_arg, metavar="EXPR",
                   help="fail (exit 1) unless EXPR holds; EXPR is PATH OP NUMBER with OP one of <= < >= > == != "
                        f"and PATH a dotted path into the results, e.g. {examples}; repeatable")
    g.add_argument("--junit", metavar="FILE", help="write a JUnit XML report, one test case per --assert")


# -- evaluation ---------------------------------------------------------------
class _Missing(LookupError):
    pass


def lookup(values: Mapping[str, Any], path: str) -> Any:
    """The value at dotted ``path`` in ``values`` (nested mappings, flat dotted keys or a mix of both;
    a whole-number part indexes a list).  Raise ``LookupError`` with an explanation when absent.
    """
    parts = path.split(".")

    def walk(node: Any, i: int, where: str) -> Any:
        if i == len(parts):
            return node
        if node is None:
            raise _Missing(f"{where} is null")
        if isinstance(node, Mapping):
            first = None
            for j in range(len(parts), i, -1):  # the longest key first: flat dotted keys
                key = ".".join(parts[i:j])
                if key in node:
                    try:
                        return walk(node[key], j, f"{where}.{key}" if where else key)
                    except _Missing as exc:
                        first = first or exc
            if first is not None:
                raise first
            keys = ", ".join(sorted(map(str, node))[:20])
            raise _Missing(f"no {parts[i]!r} in {where or 'the results'} (has: {keys})")
        if isinstance(node, (list, tuple)) and parts[i].isdigit():
            k = int(parts[i])
            if k < len(node):
                return walk(node[k], i + 1, f"{where}.{k}")
            raise _Missing(f"{where} has {len(node)} elements, no index {k}")
        raise _Missing(f"{where} is a {type(node).__name__}, it has no {parts[i]!r}")

    try:
        return walk(values, 0, "")
    except _Missing as exc:
        raise LookupError(str(exc)) from None


def _number(value: Any) -> float | None:
    if isinstance(value, bool):
        return float(value)
    if isinstance(value, (int, float)):
        return float(value)
    return None


def evaluate(assertions: Iterable[Assertion], values: Mapping[str, Any]) -> list[GateResult]:
    out = []
    for a in assertions:
        try:
            v = lookup(values, a.path)
        except LookupError as exc:
            out.append(GateResult(a, "error", None, f"{a.path}: no value ({exc})"))
            continue
        x = _number(v)
        if a.word is not None and v is not None and not isinstance(v, Mapping):
            ok = a.holds(v)
            out.append(GateResult(a, "pass" if ok else "fail", v,
                                  f"{a.path} = {_show(v)}" + ("" if ok else f", expected {a.op} {a.word}")))
            continue
        if v is None:
            out.append(GateResult(a, "error", None, f"{a.path} is null (not produced by this run)"))
        elif x is None:
            what = "a mapping" if isinstance(v, Mapping) else f"not a number ({v!r})"
            out.append(GateResult(a, "error", v, f"{a.path} is {what}"))
        elif math.isnan(x):
            out.append(GateResult(a, "error", v, f"{a.path} is NaN"))
        elif a.holds(x):
            out.append(GateResult(a, "pass", v, f"{a.path} = {_show(v)}"))
        else:
            out.append(GateResult(a, "fail", v, f"{a.path} = {_show(v)}, expected {a.op} {a.number}"))
    return out


def _show(v: Any) -> str:
    if isinstance(v, float):
        return f"{v:.6g}"
    return str(v)


def unknown_paths(assertions: Iterable[Assertion], known: Iterable[str] = RUN_SUMMARY_PATHS) -> list[str]:
    """Error messages for the assertions whose path is not one of ``known`` (``a.*`` matches below ``a``)."""
    known = list(known)
    exact = {k for k in known if not k.endswith(".*")}
    prefixes = [k[:-2] for k in known if k.endswith(".*")]
    bad = []
    for a in assertions:
        if a.path in MAPPING_PATHS and (a.path in exact or a.path in prefixes):
            below = sorted(k for k in exact if k.startswith(a.path + "."))
            bad.append(f"--assert {a.text!r}: {a.path!r} holds a mapping or a list, not a value; assert on one of "
                       f"its fields" + (f", e.g. {', '.join(below[:4])}" if below else f" ({a.path}.NAME)"))
            continue
        if a.path in exact or any(a.path.startswith(p + ".") for p in prefixes):
            continue
        close = difflib.get_close_matches(a.path, sorted(exact), n=3)
        bad.append(f"--assert {a.text!r}: unknown path {a.path!r}"
                   + (f"; did you mean {' or '.join(close)}?" if close else
                      f"; known: {', '.join(sorted(exact)[:12])}, ... ({len(exact)} paths, see the docstring of "
                      "ltv_tools.reports.gates.RUN_SUMMARY_PATHS)"))
    return bad


def gate_argument_problems(args: argparse.Namespace, known: Iterable[str] = RUN_SUMMARY_PATHS) -> list[str]:
    """What is wrong with ``--assert`` and ``--junit`` before anything is flown: paths not in ``known`` or that
    hold a mapping (:func:`unknown_paths`), a ``--junit`` that names a folder.
    """
    bad = unknown_paths(getattr(args, "assertions", None) or [], known)
    junit = _junit_problem(getattr(args, "junit", None))
    return bad + [junit] if junit else bad


def _junit_problem(junit: str | None) -> str | None:
    """Why ``--junit`` cannot be written (it names a folder), or None."""
    if junit and Path(junit).is_dir():
        return f"--junit {junit}: a folder; give a file name (e.g. {Path(junit) / 'report.xml'})"
    return None


# -- the command-line side ----------------------------------------------------
def _suite_name(suite: str, values: Mapping[str, Any]) -> str:
    scenario = values.get("scenario") if isinstance(values, Mapping) else None
    if isinstance(scenario, str) and scenario and not suite.endswith(scenario):
        return f"{suite}.{scenario}"
    return suite


def report_suite(results: list[GateResult], values: Mapping[str, Any], suite: str) -> TestSuite:
    """The JUnit test suite of ``results``: classname = the suite (and scenario), one case per assertion."""
    name = _suite_name(suite, values)
    cases = []
    for r in results:
        c = TestCase(name=str(r.assertion), classname=name)
        detail = f"assertion: {r.assertion.text}\nactual: {_show(r.actual) if r.actual is not None else 'none'}\n"
        if r.outcome == "fail":
            c.failure, c.details = r.message, detail
        elif r.outcome == "error":
            c.error, c.details = r.message, detail
        cases.append(c)
    wall = _number(values.get("wall_time_s")) if isinstance(values, Mapping) else None
    props = {k: values[k] for k in ("scenario", "scenario_file", "engine", "mode", "gnc", "seed", "status",
                                    "recording", "rows_csv")
             if isinstance(values, Mapping) and values.get(k) is not None}
    try:
        out = json.dumps(values, indent=2, default=str)
    except (TypeError, ValueError):
        out = str(values)
    return TestSuite(name=name, cases=cases, time_s=wall if wall is not None and math.isfinite(wall) else 0.0,
                     properties=props, system_out=out)


def outcome_gate(assertions: list[Assertion], values: Mapping[str, Any], outcome: str) -> GateResult | None:
    """The implicit gate of an honest ending: a flight that did not land (``outcome='run'``) or a campaign
    with a member that did not land (``outcome='mc'``) fails every ``--assert`` run, unless one of the
    assertions is on the outcome itself (``status`` for a run; ``failures``, ``landed`` or ``status`` for
    a campaign).  None when the gate holds or the user gates the outcome explicitly.
    """
    paths = {"run": ("status",), "mc": ("failures", "landed", "status")}[outcome]
    if not assertions or any(a.path in paths for a in assertions):
        return None
    if outcome == "run":
        status = values.get("status")
        if status == "landed":
            return None
        a = Assertion("status", "==", math.nan, "status==landed", word="landed")
        return GateResult(a, "fail", status, f"the flight did not land (status {status}); every --assert fails "
                                             "unless one asserts on status explicitly, e.g. --assert status==" +
                          str(status))
    failures = values.get("failures")
    if failures == 0:
        return None
    a = Assertion("failures", "==", 0.0, "failures==0")
    return GateResult(a, "fail", failures, f"{failures} member(s) of the campaign did not land; every --assert "
                                           "fails unless one asserts on failures (or landed) explicitly")


def faults_gate(assertions: list[Assertion], values: Mapping[str, Any]) -> GateResult | None:
    """The implicit gate of a fault scenario: a scenario fault that never acted (``faults_never_acted`` of
    the summary; its trigger never fired) fails every ``--assert`` run, unless one of the assertions is on
    ``faults_never_acted*`` itself.  None when every fault acted or the user gates it explicitly.
    """
    never = values.get("faults_never_acted") or []
    if not assertions or not never or any(a.path.startswith("faults_never_acted") for a in assertions):
        return None
    a = Assertion("faults_never_acted_count", "==", 0.0, "faults_never_acted_count==0")
    which = ", ".join(f"faults[{f['index']}] {f['kind']} (trigger {f['trigger']})" for f in never)
    return GateResult(a, "fail", len(never), f"{len(never)} fault(s) of the scenario never acted: {which}; every "
                                             "--assert fails unless one asserts on faults_never_acted explicitly, "
                                             f"e.g. --assert faults_never_acted_count=={len(never)}")


def apply_gates(args: argparse.Namespace, values: Mapping[str, Any], suite: str,
                outcome: str | None = None) -> ExitCode:
    """Evaluate ``args.assertions`` against ``values``, print them, write ``args.junit``; return the exit code.

    0: every assertion holds (also when there is none); 1: one does not hold
    or cannot be evaluated; 2: one is malformed (only possible when
    ``args`` was not built by a parser with :func:`add_gate_arguments`).
    """
    raw = getattr(args, "assertions", None) or []
    try:
        assertions = [a if isinstance(a, Assertion) else parse_assertion(a) for a in raw]
    except GateError as exc:
        print(f"error: --assert {exc}", file=sys.stderr)
        return ExitCode.BAD_INPUT
    results = evaluate(assertions, values)
    implicit = outcome_gate(assertions, values, outcome) if outcome else None
    if implicit is not None:
        results.append(implicit)
    if outcome == "run" and (unacted := faults_gate(assertions, values)) is not None:
        results.append(unacted)
    passed = [r for r in results if r.passed]
    for r in results:
        if r.outcome == "fail":
            print(f"FAIL   {r.assertion}: {r.message}")
        elif r.outcome == "error":
            print(f"ERROR  {r.assertion}: {r.message}")
    if results:
        shown = "; ".join(f"{r.assertion} ({_show(r.actual)})" for r in passed)
        print(f"gates: {len(passed)}/{len(results)} passed" + (f": {shown}" if shown else ""))
    junit = getattr(args, "junit", None)
    if junit:
        problem = _junit_problem(junit)
        if problem:  # made a folder since the command's check (gate_argument_problems)
            print(f"error: {problem}", file=sys.stderr)
            return ExitCode.BAD_INPUT
        path = write_junit(junit, report_suite(results, values, suite))
        print(f"junit report: {path}")
    return ExitCode.OK if len(passed) == len(results) else ExitCode.FAILED
