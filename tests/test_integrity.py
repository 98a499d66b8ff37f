"""Flight integrity with real processes (issue 11): nothing foreign or malformed changes a flight,
stalls it, or passes a gate.

A short flight (case 1 with y_d = 20 m, about 11 s of simulated time) keeps the number of graph
flights small; several injections share one flight.  The independent truth of "the clean flight"
is the in-process engine, which composes the same blocks in one loop (bit-identical by design;
test_bit_identity checks it for the clean graph).

* garbage (tests/fixtures/injector.py, every 5 ticks from t = 1 s: malformed commands, thrusters,
  wind, Imu, PoseStamped, truth, /clock and status; past, future, off-grid, negative and absurd
  stamps) with --allow-foreign: the touchdown is bit-identical to the clean flight, every node
  exits 0, the recording is complete, the rejections are counted, the injector is named as a
  foreign publisher.
* spoofing (well-formed current-tick command and pose, a burst of 10,000 future commands, 1,000
  thruster messages) without --allow-foreign: stopped as ``intrusion`` naming the injector, the
  recording complete, no node dead.
* watchdog: a GNC that climbs, then sends only invalid commands (throttle 2.0) gets the failsafe
  at its first invalid tick; the fall is an impact, not a touchdown, and
  ``--assert landing_error_m<=0.5`` exits 1 with the reason in the JUnit report.
* a campaign with crashed members fails its gates.
"""
from __future__ import annotations

import json
import subprocess
import sys
import xml.etree.ElementTree as ET
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
CASE1 = ROOT / "scenarios" / "case1.yaml"
LTV = [sys.executable, "-m", "ltv.cli"]
INJECTOR = [sys.executable, str(ROOT / "tests" / "fixtures" / "injector.py")]
STUB = [sys.executable, str(ROOT / "tests" / "fixtures" / "stub_gnc.py")]
SHORT = {"mission": {"altitude_m": 20.0}}

pytestmark = pytest.mark.ros


def ltv(*args, timeout=300):
    return subprocess.run([*LTV, *map(str, args)], cwd=ROOT, capture_output=True, text=True, timeout=timeout)


@pytest.fixture(scope="module")
def clean():
    """The clean short flight, in-process."""
    from ltv.api import fly

    import tempfile

    with tempfile.TemporaryDirectory() as d:
        r = fly(CASE1, engine="inprocess", overrides=SHORT, out=Path(d) / "clean")
        assert r.status == "landed"
        return r.summary


def _graph_flight(tmp_path, kinds: str, allow_foreign: bool, **env):
    """Fly the short scenario through the graph with the injector as an observer node."""
    import os

    from ltv.api import fly
    from ltv_engines.orchestrator import extra_nodes

    os.environ.update({"LTV_INJECT": kinds, "LTV_INJECT_FROM": "1.0", **env})
    try:
        with extra_nodes({"injector": INJECTOR}):
            return fly(CASE1, overrides=SHORT, out=tmp_path / "run", allow_foreign=allow_foreign)
    finally:
        for k in ("LTV_INJECT", "LTV_INJECT_FROM", *env):
            os.environ.pop(k, None)


def _recording_complete(run_dir: Path, summary: dict) -> None:
    from ltv_tools.recordings import open_recording

    rec = open_recording(run_dir / "run.mcap")
    assert rec.describe_damage() is None
    counts: dict[str, int] = {}
    for topic, _t, _m in rec.messages:
        counts[topic] = counts.get(topic, 0) + 1
    rec = json.loads((run_dir / "node-recorder.json").read_text())
    expected = {**summary["recorded_messages"], **(rec.get("sync_messages") or {})}
    assert counts == expected  # the recorder's own counts: nothing lost on close


def test_garbage_from_a_foreign_node_leaves_the_flight_bit_identical(tmp_path, clean):
    r = _graph_flight(tmp_path, "garbage", allow_foreign=True, LTV_INJECT_EVERY="5")
    s = r.summary
    assert s["status"] == "landed", r.describe()
    # bit-identical: every float equal
    assert s["touchdown"] == clean["touchdown"], (s["touchdown"], clean["touchdown"], r.describe())
    assert s["landing_error_m"] == clean["landing_error_m"]
    assert s["max_accel_mps2"] == clean["max_accel_mps2"]
    assert s["failed_node"] is None and set(s["exit_codes"].values()) == {0}, (s["exit_codes"], s["failure"])
    assert s["intrusion"] is None and s["allow_foreign"] is True, s["intrusion"]
    # the injector is known as a foreign publisher on the topics it used, its messages counted
    names = {(e["node"], e["topic"]) for e in s["foreign_publishers"]}
    assert ("/ltv_injector", "/ltv/gnc/command") in names and ("/ltv/clock" not in {t for _n, t in names})
    assert ("/ltv_injector", "/clock") in names
    kinds = s["rejected_kinds"]
    # every topic the nodes read got its rejections (malformed, off-tick and duplicate/past stamps)
    assert kinds["plant"]["command"]["malformed"] > 0 and kinds["plant"]["command"]["off_tick"] > 0
    assert kinds["plant"]["thrusters"]["malformed"] > 0 and kinds["plant"]["wind"]["malformed"] > 0
    assert kinds["rcs"]["command"]["malformed"] > 0 and kinds["rcs"]["truth"]["duplicate"] > 0
    assert kinds["gnc"]["imu"]["malformed"] > 0 and kinds["gnc"]["pose"]["malformed"] > 0
    assert kinds["sensors"]["truth"]["off_tick"] > 0
    assert s["foreign_messages"]["plant"]["command"] > 0
    # the recorder recorded the garbage too (stamps -1 s and 1e12 s included) and closed the file
    rec = json.loads((r.run_dir / "node-recorder.json").read_text())
    assert rec["bad_stamps"].get("/ltv/gnc/command", 0) > 0 and rec["write_errors"] == 0
    _recording_complete(r.run_dir, s)


def test_spoofing_node_is_stopped_as_intrusion_naming_it(tmp_path):
    r = _graph_flight(tmp_path, "spoof", allow_foreign=False)
    s = r.summary
    assert s["status"] == "intrusion", r.describe()
    assert s["intrusion"]["node"] == "/ltv_injector"
    assert s["intrusion"]["topic"] in ("/ltv/gnc/command", "/ltv/sensors/pose", "/ltv/rcs/thrusters")
    assert "intrusion" in s["failure"] and "/ltv_injector" in s["failure"]
    assert s["touchdown"] is None and s["landing_error_m"] is None
    assert 1.0 <= s["sim_time_s"] < 3.0  # stopped at the injection, not flown on
    # no node of the flight died (the injector, stopped mid-burst, is the harness, not a node)
    assert s["failed_node"] is None and {v for n, v in s["exit_codes"].items() if n != "injector"} == {0}, \
        s["exit_codes"]
    _recording_complete(r.run_dir, s)
    assert r.exit_code == 1
    # the extra subscriber of the harness (the injector reads the truth) was there at the handshake;
    # the orchestrator's progress monitor is not started for a quiet API call: nothing extra listed
    assert isinstance(s["extra_subscribers"], list)


def test_watchdog_fires_on_invalid_commands_and_the_gate_fails(tmp_path):
    """A GNC climbing at full throttle for 3 s (150 ticks), then only throttle 2.0 (invalid)."""
    gnc = " ".join([*STUB, "--throttle", "1.0", "--invalid-after", "150"])
    junit = tmp_path / "gates.xml"
    p = ltv("run", CASE1, "--out", tmp_path / "r", "--gnc-cmd", gnc, "--gnc-timeout", "3", "--quiet",
            "--assert", "landing_error_m<=0.5", "--junit", junit)
    s = json.loads((tmp_path / "r" / "summary.json").read_text())
    assert s["status"] == "gnc_timeout", p.stderr
    assert s["failsafe_at_s"] == pytest.approx(150 * 0.02, abs=1e-9)  # at the first invalid tick
    assert s["rejected_kinds"]["plant"]["command"]["malformed"] >= 1
    # honest ending: the fall after the engine cut is an impact, not a touchdown
    assert s["touchdown"] is None and s["landing_error_m"] is None
    assert s["impact"] is not None and s["impact"]["speed_mps"] > 2.0
    assert p.returncode == 1, p.stdout
    assert "did not land (status gnc_timeout)" in p.stdout
    root = ET.parse(junit).getroot()
    suite = root if root.tag == "testsuite" else root.find("testsuite")
    text = ET.tostring(suite, encoding="unicode")
    assert "landing_error_m is null" in text and "did not land" in text
    assert int(suite.get("failures")) + int(suite.get("errors")) == 2


def test_campaign_with_a_crashed_member_fails_its_gates(tmp_path):
    junit = tmp_path / "mc.xml"
    args = ["mc", CASE1, "--runs", "2", "--engine", "batch", "--no-plots", "--quiet", "--set",
            "mission.altitude_m=20", "--set", "run.crash_speed_mps=0.5", "--junit", junit,
            "--force"]  # the planner refuses a 0.5 m/s crash limit (it predicts 1 m/s): fly it anyway
    p = ltv(*args, "--out", tmp_path / "mc", "--assert", "X.std<=1000")
    assert p.returncode == 1, p.stdout + p.stderr
    assert "did not land" in p.stdout and "did not land" in junit.read_text()
    # asserting on the failures explicitly is the user's choice
    p = ltv(*args, "--out", tmp_path / "mc2", "--assert", "failures==2")
    assert p.returncode == 0, p.stdout + p.stderr


def test_built_in_gnc_clips_roll_to_the_contract_range():
    from ltv_gnc.gnc import ROLL_CMD_LIMIT, clip_roll
    from ltv_gnc.guidance import GuidanceOutput
    from ltv_msgs_py.contract import COMMAND

    e = COMMAND.elements[COMMAND.index("roll_cmd")]
    assert (e.lo, e.hi) == (-ROLL_CMD_LIMIT, ROLL_CMD_LIMIT)
    out = GuidanceOutput(0.5, 0.0, 0.0, -10.013, 0, 0.0, 0.0, 0.0, 0.5, 0.0)
    assert clip_roll(out).roll_cmd == -10.0
    assert clip_roll(out._replace(roll_cmd=3.0)).roll_cmd == 3.0


def test_every_contract_value_has_a_physical_range():
    import math

    from ltv_msgs_py import contract

    for layout in (contract.TRUTH, contract.COMMAND, contract.STATUS, contract.THRUSTERS, contract.WIND):
        for e in layout.elements:
            assert math.isfinite(e.lo) and math.isfinite(e.hi), (layout.name, e.name)
        stamp = layout.elements[contract.STAMP_INDEX]
        assert stamp.lo == 0.0
    assert contract.WIND.elements[1].hi <= 1000.0  # no 1e300 wind


def test_checked_tick_rejects_negative_absurd_and_off_grid_stamps():
    import math

    from ltv_msgs_py.contract import MalformedMessage
    from ltv_msgs_py.ros import checked_tick

    assert checked_tick(0.04, 0.02, "x") == 2
    for t in (-1.0, -0.02, 1e12, math.nan, math.inf, 0.0301):
        with pytest.raises(MalformedMessage):
            checked_tick(t, 0.02, "x")
