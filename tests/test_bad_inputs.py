"""Bad inputs of the ``ltv`` command: each exits 2 naming its cause, with no run folder and no
traceback; a mission the planner refuses exits 3 (ExitCode.REFUSED), told apart from them.

The truths are what the user typed (the key, its line in the file, the option, the program) and
the exit-code table each command's --help prints for itself.
"""
from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
CASE1 = ROOT / "scenarios" / "case1.yaml"
LTV = [sys.executable, "-m", "ltv.cli"]


def ltv(*args, cwd=ROOT):
    return subprocess.run([*LTV, *map(str, args)], cwd=cwd, capture_output=True, text=True, timeout=300)


def refused(p: subprocess.CompletedProcess, out: Path | None = None, code: int = 2) -> str:
    """The process exited ``code`` with one error and no traceback, leaving no run folder; its stderr."""
    assert p.returncode == code, p.stdout + p.stderr
    assert "Traceback" not in p.stderr and "error" in p.stderr
    if out is not None:
        assert not out.exists()
    return p.stderr


# -- the scenario file -----------------------------------------------------------------------------
@pytest.mark.parametrize("text, key, line, first", [
    ("mission:\n  altitude_m: 20\n  speed_mps: 5\n  altitude_m: 30\n", "altitude_m", 4, 2),
    ("run:\n  seed: 1\nmission:\n  speed_mps: 5\nrun:\n  seed: 2\n", "run", 5, 1),
    ("mission: {speed_mps: 3, speed_mps: 4}\n", "speed_mps", 1, 1),  # twice on one line
    ("faults:\n  - {kind: gust, duration_s: 1,\n     duration_s: 2}\n", "duration_s", 3, 2),
])
def test_a_key_given_twice_in_a_scenario_is_refused_naming_it_and_its_line(tmp_path, text, key, line, first):
    scenario = tmp_path / "twice.yaml"
    scenario.write_text(text)
    out = tmp_path / "run"
    err = refused(ltv("run", scenario, "--engine", "inprocess", "--out", out), out)
    assert f"line {line}: duplicate key '{key}' (first given at line {first})" in err
    assert str(scenario) in err


def test_yaml_merge_keys_are_not_duplicates():
    """``<<: *anchor`` then the key itself: YAML's own overriding, not a key given twice."""
    from ltv_assembly.scenario import safe_yaml

    data = safe_yaml("base: &m {a: 1, b: 2}\nuse:\n  <<: *m\n  a: 3\n", "merge")
    assert data["use"] == {"a": 3, "b": 2}
    data = safe_yaml("a: &a {x: 1}\nb: &b {y: 2}\nuse:\n  <<: [*a, *b]\n", "merge")
    assert data["use"] == {"x": 1, "y": 2}


def test_a_merge_key_given_twice_is_refused():
    """Two ``<<`` in one mapping: YAML keeps one of them silently, as with any key given twice."""
    from ltv_assembly.scenario import ScenarioError, safe_yaml

    with pytest.raises(ScenarioError, match=r"line 5: duplicate merge key '<<' \(first given at line 4\)"):
        safe_yaml("a: &a {x: 1}\nb: &b {x: 2}\nuse:\n  <<: *a\n  <<: *b\n", "merge")


@pytest.mark.parametrize("value, near", [("25.00000001", "50, 25, 16.667"), ("24.999999999", "50, 25, 16.667"),
                                         ("16.6667", "25, 16.667, 12.5")])
def test_a_rate_that_is_not_a_whole_number_of_plant_ticks_is_refused_with_the_allowed_values(tmp_path, value, near):
    out = tmp_path / "run"
    err = refused(ltv("run", CASE1, "--engine", "inprocess", "--set", f"rates.gnc_hz={value}", "--out", out), out)
    # named as the user gave it (the option, not the scenario file) and as typed, not rounded to '25'
    assert f"--set rates.gnc_hz: {value} Hz" in err and str(CASE1.name) not in err
    # the allowed values near it (50 Hz / 1, 2, 3, 4) rounded for reading; 50 / 3 also in full, as it is accepted
    assert "plant_hz / n" in err and f"near it: {near} Hz;" in err and "16.666666666666668 for n = 3" in err


def test_a_rate_in_the_scenario_file_is_named_with_the_file(tmp_path):
    scenario = tmp_path / "rates.yaml"
    scenario.write_text("rates:\n  gnc_hz: 16.6667\n")
    out = tmp_path / "run"
    err = refused(ltv("run", scenario, "--engine", "inprocess", "--out", out), out)
    assert f"{scenario}: rates.gnc_hz: 16.6667 Hz" in err and "--set" not in err


def test_a_rate_of_exactly_plant_hz_over_n_is_accepted():
    from ltv_assembly.scenario import load

    for hz in (50.0, 25.0, 50.0 / 3.0, 12.5):
        assert load(CASE1, {"rates": {"gnc_hz": hz, "sensors_hz": hz}})["rates"]["gnc_hz"] == hz


# -- --gnc-cmd ---------------------------------------------------------------------------------------
@pytest.mark.parametrize("cmd, named", [
    ("no_such_gnc_program --quiet", "no_such_gnc_program: command not found"),
    ("exec ./no/such/gnc", "./no/such/gnc: no such file"),
    ("python no_such_gnc.py", "no_such_gnc.py: no such file"),
    ("'unbalanced", "not a shell command line"),
    ("exec", "names no program"),
    ("FOO=1 > /dev/null", "names no program"),
    ("exec python examples/external_gnc/simple_gnc.py (", "not valid /bin/sh syntax"),
    ("if then fi", "not valid /bin/sh syntax"),
    ("exec python examples/external_gnc/simple_gnc.py &&", "not valid /bin/sh syntax"),
    ("./examples", "./examples: a folder, not a program"),
    ("bash no_such_gnc.sh", "no_such_gnc.sh: no such file (the script bash would run)"),
])
def test_a_gnc_command_that_cannot_start_is_refused_before_the_run(tmp_path, cmd, named):
    out = tmp_path / "run"
    err = refused(ltv("run", CASE1, "--gnc-cmd", cmd, "--out", out), out)
    assert "--gnc-cmd" in err and "cannot start" in err and named in err


def test_a_gnc_that_starts_and_exits_before_the_flight_is_named_with_its_code(tmp_path):
    """A GNC that starts but exits before the flight begins: the run fails (exit 1) naming the node, its
    exit code and that no status of it came (the orchestrator reads the flight's time from the GNC's status, so
    without one it says what it cannot tell: not begun, or a GNC that publishes no status)."""
    out = tmp_path / "run"
    p = ltv("run", CASE1, "--gnc-cmd", "sh -c 'exit 3'", "--out", out, "--gnc-wait", "60")
    assert p.returncode == 1, p.stdout + p.stderr
    assert "Traceback" not in p.stderr
    assert ("node 'gnc_external' exited with code 3 before its first /ltv/gnc/status message (the flight had not "
            "begun, or this GNC publishes no status)") in p.stdout + p.stderr


def test_gnc_commands_that_can_start_pass_the_check():
    from ltv.gnc_command import gnc_command_problem

    stub = ROOT / "tests" / "fixtures" / "stub_gnc.py"
    for cmd in (f"{sys.executable} {stub} --throttle 1", f"exec {sys.executable} -u {stub}",
                f"FOO=1 env A=2 nice -n 5 {sys.executable} -W ignore {stub}", "cd examples && python3 whatever.py",
                f"{sys.executable} -m ltv_nodes.gnc", "sh -c 'exit 0'"):
        assert gnc_command_problem(cmd, ROOT) is None, cmd


# -- options ---------------------------------------------------------------------------------------
def test_an_option_prefix_is_not_taken_for_the_option_and_the_error_is_the_commands(tmp_path):
    out = tmp_path / "run"
    err = refused(ltv("run", CASE1, "--engin", "inprocess", "--out", out), out)
    assert "usage: ltv run" in err  # under the command's own usage, not the top level's
    assert "unrecognized option '--engin'" in err and "did you mean '--engine'" in err
    err = refused(ltv("plan", CASE1, "--jsn"))
    assert "usage: ltv plan" in err and "'--json'" in err
    err = refused(ltv("rn", CASE1))
    assert "unknown command 'rn'" in err and "did you mean 'run'" in err


@pytest.mark.parametrize("item, named, hint", [
    ("mission.sped_mps=3", "--set mission.sped_mps: unknown key", "did you mean 'mission.speed_mps'"),
    ("mision.speed_mps=3", "--set mision.speed_mps: unknown section 'mision'", "did you mean 'mission'"),
    ("vehicle.gnc_hz=25", "--set vehicle.gnc_hz: unknown key", "did you mean 'rates.gnc_hz'"),
    ("mission.speed_mps=-4", "--set mission.speed_mps: -4 is out of range", "0.5 to 40 m/s"),
])
def test_a_set_typo_is_reported_as_a_set_error_with_the_closest_key(tmp_path, item, named, hint):
    out = tmp_path / "run"
    err = refused(ltv("run", CASE1, "--engine", "inprocess", "--set", item, "--out", out), out)
    assert named in err and hint in err
    assert "case1.yaml" not in err  # not as if the scenario file held it


def test_a_typo_in_the_scenario_file_names_the_closest_key(tmp_path):
    scenario = tmp_path / "typo.yaml"
    scenario.write_text("mission:\n  sped_mps: 5\n")
    err = refused(ltv("plan", scenario))
    assert "unknown key 'mission.sped_mps'; did you mean 'speed_mps'" in err


# -- exit codes ------------------------------------------------------------------------------------
def _exit_table(command: str) -> dict[int, str]:
    text = ltv(command, "--help").stdout
    assert "exit codes:" in text, command
    rows, code = {}, None
    for line in text.split("exit codes:", 1)[1].splitlines():
        head = line[:7].strip()
        if head.isdigit():
            code = int(head)
            rows[code] = line[7:].strip()
        elif code is not None and line.startswith(" " * 7):
            rows[code] += " " + line.strip()
    return rows


def test_each_command_help_lists_its_own_exit_codes():
    plan, run = _exit_table("plan"), _exit_table("run")
    assert "landed" not in " ".join(plan.values())  # plan flies nothing
    assert set(plan) == {0, 1, 2, 3} and "feasible" in plan[0] and "beyond the vehicle" in plan[3]
    assert "--optimal" in plan[1] and "solver failed" in plan[1]  # plan_optimal's EXIT_FAILED
    assert set(run) == {0, 1, 2, 3, 130} and "landed" in run[0] and "refuses" in run[3]
    assert "bad input" in run[2] and "bad input" in plan[2]
    for command in ("trim", "keys", "report", "figures"):  # a command that flies and judges nothing
        assert set(_exit_table(command)) == {0, 2}, command


def test_a_failed_optimal_solve_exits_as_the_plan_help_says(monkeypatch, capsys):
    """The solver returning neither a solution nor a certificate of infeasibility: ``ltv plan --optimal``
    exits with the code its --help lists for it, naming the failure, and prints no verdict.
    """
    import ltv_gnc.optimal as optimal
    from ltv.cli import main

    def fails(*args, **kwargs):
        raise optimal.DescentSolverError("CLARABEL returned status 'max_iterations'", "max_iterations")

    monkeypatch.setattr(optimal, "solve_descent", fails)
    code = main(["plan", "--optimal", str(CASE1)])
    out = capsys.readouterr()
    assert "solver failed" in _exit_table("plan")[code]  # the row of the code it exited with
    assert "the solver failed: CLARABEL returned status 'max_iterations'" in out.err
    assert "optimal landing" not in out.out


def test_a_refused_mission_and_a_bad_input_have_distinct_codes(tmp_path):
    far = ("--set", "mission.altitude_m=1200", "--set", "mission.speed_mps=3")  # 800 s of flight: 70 kg is short
    out = tmp_path / "run"
    err = refused(ltv("run", CASE1, "--engine", "inprocess", *far, "--out", out), out, code=3)
    assert "refused by the planner" in err and "propellant" in err
    refused(ltv("run", CASE1, "--engine", "inprocess", "--set", "mission.altitude_m=abc", "--out", out), out, code=2)


def test_a_set_key_given_twice_is_refused(tmp_path):
    out = tmp_path / "run"
    err = refused(ltv("run", CASE1, "--engine", "inprocess", "--set", "mission.speed_mps=5", "--set",
                      "mission.speed_mps=6", "--out", out), out)
    assert "--set mission.speed_mps: given twice" in err


def test_keys_names_the_closest_section(capsys):
    from ltv.cli import main

    assert main(["keys", "vehicl"]) == 2
    assert "no section 'vehicl'; did you mean 'vehicle'?" in capsys.readouterr().err
