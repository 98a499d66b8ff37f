"""CI gates (ltv_tools.reports.gates, ltv_tools.reports.junit): parsing, evaluation, JUnit XML, exit codes of `ltv run` (in-process engine)."""
from __future__ import annotations

import argparse
import json
import math
import subprocess
import sys
import xml.etree.ElementTree as ET
from pathlib import Path

import pytest

from ltv.cli import main
from ltv_tools.reports.gates import (RUN_SUMMARY_PATHS, Assertion, GateError, add_gate_arguments, apply_gates, evaluate,
                                    lookup, parse_assertion, unknown_paths)
from ltv_tools.reports.junit import TestCase, TestSuite, write_junit

ROOT = Path(__file__).resolve().parents[1]
CASE1 = str(ROOT / "scenarios" / "case1.yaml")
CRASH = ["--set", "mission.guidance=shaped", "--set", "mission.altitude_m=30"]  # the fixed-ramp guidance crashes this short hop (issue 10; ~11 s simulated)


# -- parsing --------------------------------------------------------------------
@pytest.mark.parametrize("text, path, op, value", [
    ("landing_error_m<=0.5", "landing_error_m", "<=", 0.5),
    ("  touchdown.speed_mps <= 2 ", "touchdown.speed_mps", "<=", 2.0),
    ("X.std<=0.3", "X.std", "<=", 0.3),
    ("failures==0", "failures", "==", 0.0),
    ("T.mean >= 80", "T.mean", ">=", 80.0),
    ("max_accel_mps2<1e1", "max_accel_mps2", "<", 10.0),
    ("fuel_used_kg > -1.5", "fuel_used_kg", ">", -1.5),
    ("rejected_messages.plant.command != 3", "rejected_messages.plant.command", "!=", 3.0),
    ("sim_time_s<inf", "sim_time_s", "<", math.inf),
    ("exit_codes.plant\t==\t0", "exit_codes.plant", "==", 0.0),
])
def test_parse_valid(text, path, op, value):
    a = parse_assertion(text)
    assert (a.path, a.op, a.threshold) == (path, op, value)
    assert str(a) == f"{path} {op} {a.number}"


@pytest.mark.parametrize("text, hint", [
    ("", "empty"),
    ("   ", "empty"),
    ("landing_error_m", "expected PATH OP NUMBER"),
    ("landing_error_m=0.5", "use =="),
    ("landing_error_m=<0.5", "write <= or >="),
    ("landing_error_m<=", "expected PATH OP NUMBER"),
    ("<=0.5", "expected PATH OP NUMBER"),
    ("landing_error_m<=abc", "not a number"),
    ("landing_error_m<=nan", "NaN"),
    ("landing_error_m<=0.5m", "not a number"),
    ("touchdown..speed<=1", "dotted path"),
    ("1abc<=1", "dotted path"),
    ("a<=1 b<=2", "expected PATH OP NUMBER"),
    ("a<>1", "expected PATH OP NUMBER"),
    ("a<==1", "expected PATH OP NUMBER"),
])
def test_parse_malformed(text, hint):
    with pytest.raises(GateError, match=hint):
        parse_assertion(text)


def test_malformed_is_rejected_at_argument_parsing():
    parser = argparse.ArgumentParser()
    add_gate_arguments(parser)
    args = parser.parse_args(["--assert", "a<=1", "--assert", "b.c > 2", "--junit", "x.xml"])
    assert [a.path for a in args.assertions] == ["a", "b.c"] and args.junit == "x.xml"
    with pytest.raises(SystemExit) as exc:
        parser.parse_args(["--assert", "a=1"])
    assert exc.value.code == 2
    assert parser.parse_args([]).assertions is None


# -- evaluation -------------------------------------------------------------------
VALUES = {
    "status": "crashed",
    "landing_error_m": 0.2,
    "touchdown": {"speed_mps": 2.5, "x_m": 0.1},
    "target": None,
    "X": {"mean": 0.01, "std": 0.25},
    "Z.std": 0.4,  # a flat dotted key
    "failures": 0,
    "nan_value": float("nan"),
    "list": [10, 20],
    "landed": True,
}


def test_lookup_nested_flat_and_lists():
    assert lookup(VALUES, "touchdown.speed_mps") == 2.5
    assert lookup(VALUES, "Z.std") == 0.4
    assert lookup({"a": {"b.c": 1}}, "a.b.c") == 1
    assert lookup({"a.b": {"c": 2}}, "a.b.c") == 2
    assert lookup({"a.b": 1, "a": {"b": {"c": 3}}}, "a.b.c") == 3  # the flat key has no 'c': fall back
    assert lookup(VALUES, "list.1") == 20
    with pytest.raises(LookupError, match="target is null"):
        lookup(VALUES, "target.x_m")
    with pytest.raises(LookupError, match="no 'speed' in touchdown"):
        lookup(VALUES, "touchdown.speed")


def test_evaluate_pass_fail_and_errors():
    texts = ["landing_error_m<=0.5", "touchdown.speed_mps<=2", "X.std<=0.3", "Z.std<=0.3", "failures==0",
             "target.x_m<=1", "missing<=1", "nan_value<1", "status==1", "X<=1", "landed==1", "list.0>5"]
    results = evaluate([parse_assertion(t) for t in texts], VALUES)
    outcomes = {str(r.assertion.text): r.outcome for r in results}
    assert outcomes == {
        "landing_error_m<=0.5": "pass", "touchdown.speed_mps<=2": "fail", "X.std<=0.3": "pass",
        "Z.std<=0.3": "fail", "failures==0": "pass", "target.x_m<=1": "error", "missing<=1": "error",
        "nan_value<1": "error", "status==1": "error", "X<=1": "error", "landed==1": "pass", "list.0>5": "pass",
    }
    fail = next(r for r in results if r.assertion.text == "touchdown.speed_mps<=2")
    assert fail.actual == 2.5 and "2.5" in fail.message and "<= 2" in fail.message


@pytest.mark.parametrize("op, value, holds", [
    ("<=", 1.0, True), ("<", 1.0, False), (">=", 1.0, True), (">", 1.0, False), ("==", 1.0, True),
    ("!=", 1.0, False), ("<", 1.5, True), (">", 0.5, True), ("!=", 2.0, True), ("==", 1.0000001, False),
])
def test_operators(op, value, holds):
    r = evaluate([parse_assertion(f"v {op} {value!r}")], {"v": 1.0})[0]
    assert r.passed is holds


def _args(*assertions, junit=None):
    return argparse.Namespace(assertions=[parse_assertion(a) for a in assertions], junit=junit)


def test_apply_gates_exit_codes_and_output(tmp_path, capsys):
    assert apply_gates(_args("failures==0", "X.std<=0.3"), VALUES, "ltv.mc") == 0
    out = capsys.readouterr().out
    assert "gates: 2/2 passed" in out and "FAIL" not in out
    assert apply_gates(_args("failures==0", "Z.std<=0.3"), VALUES, "ltv.mc") == 1
    out = capsys.readouterr().out
    assert "FAIL   Z.std <= 0.3: Z.std = 0.4, expected <= 0.3" in out and "gates: 1/2 passed" in out
    assert apply_gates(_args("missing<=1"), VALUES, "ltv.mc") == 1
    assert "ERROR  missing <= 1" in capsys.readouterr().out
    # strings (an args object not built by the parser) are parsed here; malformed -> 2
    assert apply_gates(argparse.Namespace(assertions=["failures==0"], junit=None), VALUES, "s") == 0
    assert apply_gates(argparse.Namespace(assertions=["failures=0"], junit=None), VALUES, "s") == 2
    assert apply_gates(argparse.Namespace(), VALUES, "s") == 0  # nothing to check


def test_unknown_paths_catch_typos():
    assert unknown_paths([parse_assertion("landing_error_m<=1"), parse_assertion("exit_codes.plant==0"),
                          parse_assertion("timing.plant.jitter_p99_ms<5")]) == []
    (msg,) = unknown_paths([parse_assertion("landing_eror_m<=1")])
    assert "did you mean landing_error_m" in msg


# -- JUnit ------------------------------------------------------------------------
def check_junit(path: Path) -> ET.Element:
    """Structure of the common JUnit schema; returns the root <testsuites>."""
    root = ET.parse(path).getroot()
    assert root.tag == "testsuites"
    total = {"tests": 0, "failures": 0, "errors": 0}
    for suite in root:
        assert suite.tag == "testsuite"
        for attr in ("name", "tests", "failures", "errors", "time", "timestamp", "hostname"):
            assert attr in suite.attrib, attr
        float(suite.get("time"))
        tags = [c.tag for c in suite]
        assert tags[0] == "properties" and tags[-2:] == ["system-out", "system-err"]
        assert set(tags[1:-2]) <= {"testcase"}
        cases = suite.findall("testcase")
        failures = errors = 0
        for case in cases:
            assert case.get("name") and case.get("classname")
            float(case.get("time"))
            kids = [c.tag for c in case]
            assert len(kids) <= 1 and set(kids) <= {"failure", "error"}
            if kids:
                assert case[0].get("message") and case[0].get("type")
            failures += kids == ["failure"]
            errors += kids == ["error"]
        assert (int(suite.get("tests")), int(suite.get("failures")), int(suite.get("errors"))) == \
            (len(cases), failures, errors)
        total["tests"] += len(cases)
        total["failures"] += failures
        total["errors"] += errors
    assert {k: int(root.get(k)) for k in total} == total
    return root


def test_junit_report(tmp_path):
    path = tmp_path / "sub" / "report.xml"
    args = _args("landing_error_m<=0.5", "touchdown.speed_mps<=2", "missing<=1", "nan_value<1", junit=str(path))
    values = dict(VALUES, scenario="case1", wall_time_s=12.5)
    assert apply_gates(args, values, "ltv.run") == 1
    root = check_junit(path)
    (suite,) = root
    assert suite.get("name") == "ltv.run.case1" and suite.get("time") == "12.500"
    assert (suite.get("tests"), suite.get("failures"), suite.get("errors")) == ("4", "1", "2")
    cases = {c.get("name"): c for c in suite.findall("testcase")}
    assert set(cases) == {"landing_error_m <= 0.5", "touchdown.speed_mps <= 2", "missing <= 1", "nan_value < 1"}
    assert all(c.get("classname") == "ltv.run.case1" for c in cases.values())
    assert len(cases["landing_error_m <= 0.5"]) == 0
    failure = cases["touchdown.speed_mps <= 2"].find("failure")
    assert failure is not None and "2.5" in failure.get("message")
    assert cases["missing <= 1"].find("error") is not None
    assert "NaN" in cases["nan_value < 1"].find("error").get("message")
    props = {p.get("name"): p.get("value") for p in suite.find("properties")}
    assert props["scenario"] == "case1" and props["status"] == "crashed"
    assert json.loads(suite.find("system-out").text)["failures"] == 0


def test_junit_escapes_and_strips_control_characters(tmp_path):
    path = write_junit(tmp_path / "r.xml", TestSuite("s<&>", [TestCase('a "<b>" & c', "k", failure="x\x01 < y")]))
    root = check_junit(path)
    case = root.find("testsuite/testcase")
    assert case.get("name") == 'a "<b>" & c' and case.find("failure").get("message") == "x < y"


# -- through `ltv run` (in-process engine) ---------------------------------------
def ltv(*argv) -> int:
    try:
        return main(["run", *argv])
    except SystemExit as exc:  # argparse errors
        return exc.code


@pytest.fixture(scope="module")
def landed_run(tmp_path_factory):
    out = tmp_path_factory.mktemp("gates") / "case1"
    junit = out.parent / "case1.xml"
    code = ltv(CASE1, "--engine", "inprocess", "--quiet", "--out", str(out), "--assert", "landing_error_m<=0.5",
               "--assert", "touchdown.speed_mps <= 0.5", "--junit", str(junit))
    return code, out, junit


def test_cli_failing_gate_on_a_landed_flight(landed_run, capsys):
    code, out, junit = landed_run
    assert code == 1  # landed, but touchdown.speed_mps <= 0.5 does not hold
    summary = json.loads((out / "summary.json").read_text())
    assert summary["status"] == "landed"
    root = check_junit(junit)
    assert (root.get("tests"), root.get("failures"), root.get("errors")) == ("2", "1", "0")


def test_cli_exit_codes(tmp_path, capsys):
    # 1: not landed (existing behaviour)
    assert ltv(CASE1, "--engine", "inprocess", "--quiet", "--out", str(tmp_path / "a"), *CRASH) == 1
    out = capsys.readouterr().out
    assert out.startswith("crashed: ") and f"run folder: {tmp_path / 'a'}" in out
    # issue 11 (honest endings): a flight that did not land fails every --assert, even those that hold,
    # unless one asserts on status explicitly; the impact is not a touchdown
    assert ltv(CASE1, "--engine", "inprocess", "--quiet", "--out", str(tmp_path / "b"), *CRASH,
               "--assert", "impact.time_s > 0", "--assert", "max_accel_mps2 < 100") == 1
    out = capsys.readouterr().out
    assert "gates: 2/3 passed" in out and "FAIL   status == landed: the flight did not land (status crashed)" in out
    summary = json.loads((tmp_path / "b" / "summary.json").read_text())
    assert summary["touchdown"] is None and summary["landing_error_m"] is None and summary["impact"]["speed_mps"] > 2
    assert ltv(CASE1, "--engine", "inprocess", "--quiet", "--out", str(tmp_path / "b2"), *CRASH,
               "--assert", "status==crashed", "--assert", "impact.speed_mps > 2") == 0
    assert "gates: 2/2 passed" in capsys.readouterr().out
    assert ltv(CASE1, "--engine", "inprocess", "--quiet", "--out", str(tmp_path / "c"), *CRASH,
               "--assert", "touchdown.speed_mps<=2") == 1
    assert "ERROR  touchdown.speed_mps <= 2: touchdown.speed_mps: no value (touchdown is null)" in capsys.readouterr().out
    # --junit alone: the report is written, the exit code stays that of the flight
    assert ltv(CASE1, "--engine", "inprocess", "--quiet", "--out", str(tmp_path / "d"), *CRASH,
               "--junit", str(tmp_path / "d.xml")) == 1
    assert check_junit(tmp_path / "d.xml").get("tests") == "0"


@pytest.mark.parametrize("extra", [
    ["--assert", "landing_error_m=0.5"],  # malformed: argparse, before anything
    ["--assert", "landing_eror_m<=0.5"],  # unknown path: before the flight
    ["--set", "mission.nope=1"],  # bad scenario key
    ["--gnc-cmd", "python gnc.py"],  # needs --engine ros
    ["--assert", "touchdown<=2"],  # a mapping, not a value
    ["--assert", "faults_never_acted>=0"],  # a list
    ["--junit", "."],  # a folder
])
def test_cli_bad_input_flies_nothing(tmp_path, extra, capsys):
    out = tmp_path / "run"
    assert ltv(CASE1, "--engine", "inprocess", "--quiet", "--out", str(out), *extra) == 2
    assert not out.exists()


@pytest.mark.parametrize("extra, said", [
    (["--assert", "landing_eror_m<=0.5"], "did you mean landing_error_m"),
    (["--assert", "landing_error_m<=0.5"], "unknown path 'landing_error_m'"),  # a run's path: mc has its max
    (["--junit", "."], "--junit .: a folder"),
])
def test_mc_gates_are_checked_before_the_campaign(tmp_path, extra, said, capsys):
    out = tmp_path / "mc"
    assert main(["mc", CASE1, "--runs", "2", "--out", str(out), *extra]) == 2
    assert said in capsys.readouterr().err
    assert not out.exists()


def test_the_campaign_gate_paths_are_the_gated_values():
    from ltv_tools.campaigns import GATE_PATHS, gate_values

    stats = {"mean": 1.0, "std": 0.1, "min": 0.5, "max": 1.5}
    summary = {"scenario": "s", "runs": 3, "failures": 0, "landed": 3, "wall_time_s": 1.0, "T": stats, "V": stats,
               "X": stats, "Z": stats, "landing_error_m": stats, "max_accel_mps2": stats}
    assert set(gate_values(summary)) == set(GATE_PATHS)


def test_cli_landed_exit_0(tmp_path, capsys):
    assert ltv(CASE1, "--engine", "inprocess", "--quiet", "--out", str(tmp_path / "r"), "--seed", "3") == 0
    out = capsys.readouterr().out
    assert out.startswith("landed: T=") and "gates" not in out


def test_malformed_assert_exit_code_of_the_process(tmp_path):
    p = subprocess.run([sys.executable, "-m", "ltv.cli", "run", CASE1, "--engine", "inprocess",
                        "--out", str(tmp_path / "r"), "--assert", "touchdown.speed_mps=<2"],
                       capture_output=True, text=True, cwd=ROOT, timeout=60)
    assert p.returncode == 2
    assert "--assert" in p.stderr and "write <= or >=" in p.stderr
    assert not (tmp_path / "r").exists()


def flatten(d: dict, prefix: str = "") -> list[str]:
    out = []
    for k, v in d.items():
        p = f"{prefix}{k}"
        out += flatten(v, p + ".") if isinstance(v, dict) and v else [p]
    return out


def test_known_paths_cover_a_real_summary(landed_run):
    """Every field of a real summary.json passes the pre-flight path check (RUN_SUMMARY_PATHS is up to date)."""
    _, out, _ = landed_run
    summary = json.loads((out / "summary.json").read_text())
    from ltv_tools.reports.gates import MAPPING_PATHS

    paths = [p for p in flatten(summary) if p.replace(".", "").replace("_", "").isalnum()]
    values = [p for p in paths if p not in MAPPING_PATHS]
    assert unknown_paths([Assertion(p, "<=", 0.0, f"{p}<=0") for p in values], RUN_SUMMARY_PATHS) == []
    for p in set(paths) - set(values):  # a list, an empty mapping or none: refused as a gate's value
        assert lookup(summary, p) is None or isinstance(lookup(summary, p), (list, dict)), p
