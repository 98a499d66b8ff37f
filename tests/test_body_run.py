"""``ltv run`` and ``ltv.api.fly`` of a generic rigid body (body.enabled): the body engine, in-process.

The flight is checked against a reference tool of NASA/TM-2015-218675 (tests/data/nesc: check case 1,
the dropped sphere, at t = 30 s), the run folder against what it must hold (history.csv with every
column's unit in history.csv.md, summary.json), and the options a body cannot take and a body that
cannot be (an inertia no mass has, a latitude off the Earth) against exit 2 with no run folder.
"""
from __future__ import annotations

import csv
import json
from pathlib import Path

import pytest

from ltv.api import ScenarioError, fly
from ltv.cli import main

ROOT = Path(__file__).resolve().parents[1]
CASE1 = ROOT / "scenarios" / "verify" / "nesc_01.yaml"
FT = 0.3048


def reference_final(name: str = "Atmos_01_sim_01.csv") -> dict[str, float]:
    """The last row of a reference tool's trajectory of check case 1 (imperial units as published)."""
    with open(ROOT / "tests" / "data" / "nesc" / "Atmos_01_DroppedSphere" / name, newline="") as f:
        rows = list(csv.DictReader(f))
    return {k: float(v) for k, v in rows[-1].items()}


def test_ltv_run_flies_a_body_in_the_body_engine(tmp_path, capsys):
    out = tmp_path / "run"
    assert main(["run", str(CASE1), "--out", str(out)]) == 0  # no --engine: in-process for a body
    line = capsys.readouterr().out
    assert line.startswith("completed: flew its duration at t = 30.00 s on the wgs84 Earth")
    assert sorted(p.name for p in out.iterdir()) == ["history.csv", "history.csv.md", "scenario.yaml", "summary.json"]
    summary = json.loads((out / "summary.json").read_text())
    assert summary["engine"] == "body" and summary["status"] == "completed" and summary["earth"] == "wgs84"
    ref = reference_final()
    assert ref["time"] == 30.0
    final = summary["final"]
    assert final["altitude_m"] == pytest.approx(ref["altitudeMsl_ft"] * FT, abs=0.05)
    assert final["v_down"] == pytest.approx(ref["feVelocity_ft_s_Z"] * FT, abs=0.01)
    assert final["v_east"] == pytest.approx(ref["feVelocity_ft_s_Y"] * FT, abs=0.01)  # the Coriolis drift east
    assert final["longitude_deg"] == pytest.approx(ref["longitude_deg"], rel=1e-3)
    with open(out / "history.csv", newline="") as f:
        rows = list(csv.reader(f))
    header = rows[0]
    assert len(rows) == 1 + 301  # t = 0, 0.1, ..., 30 s: every 5th step of 0.02 s
    assert float(rows[-1][header.index("t")]) == 30.0
    sidecar = (out / "history.csv.md").read_text()
    units = {line.split("|")[1].strip(): line.split("|")[2].strip() for line in sidecar.splitlines()
             if line.startswith("| ") and not line.startswith("| column")}
    assert set(units) == set(header) and all(units.values())
    assert units["altitude_m"] == "m" and units["v_down"] == "m/s" and units["air_density"] == "kg/m^3"


def test_fly_a_body_from_the_api(tmp_path):
    r = fly(CASE1, out=tmp_path / "api", engine="inprocess", overrides={"body.duration_s": 2.0})
    assert r.summary["engine"] == "body" and r.status == "completed" and r.exit_code == 0
    assert r.summary["sim_time_s"] == pytest.approx(2.0)
    assert not r.landed and r.touchdown_time_s is None and r.history == tmp_path / "api" / "history.csv"
    # a body that falls below altitude 0 ends there, still exit 0 (it has no landing to miss)
    r = fly(CASE1, out=tmp_path / "ground", overrides={"body.altitude_m": 20.0})
    assert r.status == "ground" and r.exit_code == 0 and r.summary["sim_time_s"] < 2.1


@pytest.mark.parametrize("argv, said", [
    (["--engine", "ros"], "flies in-process only"),
    (["--gnc-cmd", "python gnc.py"], "--gnc-cmd: a generic rigid body"),
    (["--gnc", "external"], "--gnc external: a generic rigid body"),
    (["--mode", "realtime"], "--mode realtime"),
    (["--disperse"], "--disperse"),
    (["--rerun"], "--rerun"),
    (["--assert", "engine == body"], "--assert"),
])
def test_what_a_body_cannot_take_exits_2_without_a_run_folder(tmp_path, capsys, argv, said):
    out = tmp_path / "run"
    assert main(["run", str(CASE1), "--out", str(out), *argv]) == 2
    err = capsys.readouterr().err
    assert said in err and "body.enabled" in err and "Traceback" not in err
    assert not out.exists()


TENSOR = "body.inertia_kgm2, body.inertia_products_kgm2: the inertia tensor is"


@pytest.mark.parametrize("setting, said", [
    # Ixy = 10 kg m^2 beside moments of 4.88 kg m^2: a principal moment of 4.88 - 10 < 0
    ("body.inertia_products_kgm2=[10, 0, 0]", f"{TENSOR} not positive definite (principal moments -5.11906,"),
    # principal moments 1, 1, 5: no mass distribution has I1 + I2 < I3
    ("body.inertia_kgm2=[1, 1, 5]", f"{TENSOR} impossible"),
    ("body.latitude_deg=95", "body.latitude_deg: 95 is out of range; allowed a number from -90 to 90 deg"),
    ("body.mass_kg=0", "body.mass_kg: 0 is out of range"),
])
def test_a_bad_body_exits_2_naming_the_field_without_a_run_folder(tmp_path, capsys, setting, said):
    out = tmp_path / "run"
    assert main(["run", str(CASE1), "--out", str(out), "--set", setting]) == 2
    err = capsys.readouterr().err
    assert said in err and "allowed" in err and "Traceback" not in err
    assert not out.exists()


def test_the_api_refuses_the_ros_engine_for_a_body(tmp_path):
    with pytest.raises(ScenarioError, match="ROS graph's nodes and contract topics carry the LTV's state"):
        fly(CASE1, engine="ros", out=tmp_path / "ros")
    assert not (tmp_path / "ros").exists()


def test_a_body_whose_state_diverges_stops_with_the_reason_and_exit_1(tmp_path, capsys):
    """A spin far too fast for the step (40,000 deg/s at 0.02 s: 800 deg per step) makes the RK4 state blow up:
    the flight stops as diverged at its last finite step, exit 1, summary.json says why, no traceback."""
    out = tmp_path / "run"
    code = main(["run", str(ROOT / "scenarios" / "verify" / "nesc_02.yaml"), "--out", str(out),
                 "--set", "body.rates_dps=[40000, 4000, -8000]"])
    printed = capsys.readouterr().out
    assert code == 1 and printed.startswith("diverged: stopped: the state is not finite after the step from t =")
    summary = json.loads((out / "summary.json").read_text())
    assert summary["status"] == "diverged" and "body.step_s" in summary["failure"]
    assert summary["sim_time_s"] < 30.0
    with open(out / "history.csv", newline="") as f:
        rows = list(csv.reader(f))[1:]
    assert all(all(v not in ("nan", "inf", "-inf") for v in r) for r in rows)


def test_a_body_that_climbs_out_of_the_atmosphere_flies_on(tmp_path):
    """The sphere with drag, shot straight up at 3 km/s from 80 km over a round Earth that does not turn, passes
    far above the standard atmosphere's 86 km top (where the air is next to nothing) and comes back.  Energy
    v^2 / 2 - mu / r is kept but for the drag, so the apex is at 1 / r = 1 / r0 - v0^2 / (2 mu): to 1 % of the
    climb (the drag between 80 and 90 km takes less)."""
    radius, mu, h0, v0 = 6371000.0, 3.986004418e14, 80000.0, 3000.0
    r = fly(ROOT / "scenarios" / "verify" / "nesc_06.yaml", out=tmp_path / "up", overrides={
        "earth.model": "round", "earth.rotating": False, "earth.radius_m": radius, "earth.gm_m3ps2": mu,
        "body.altitude_m": h0, "body.velocity_ned_mps": [0, 0, -v0], "body.duration_s": 800.0})
    assert r.status in ("completed", "ground") and r.exit_code == 0
    with open(tmp_path / "up" / "history.csv", newline="") as f:
        rows = list(csv.DictReader(f))
    apex = max(float(row["altitude_m"]) for row in rows)
    r0 = radius + h0
    expected = 1.0 / (1.0 / r0 - v0 ** 2 / (2.0 * mu)) - radius
    assert apex == pytest.approx(expected, abs=0.01 * (expected - h0))
    assert apex > 500e3 and all(float(row["air_density"]) >= 0.0 for row in rows)


@pytest.mark.parametrize("argv, has_out", [
    (["mc", "--runs", "2"], True), (["plan"], False), (["trim"], False), (["linearize"], True),
    (["envelope", "--speeds", "5:10:5"], True), (["sensors"], True),
    (["fault-sweep", "--fault", "thrust_loss", "--param", "fraction", "--values", "0:0.2:0.1"], True),
])
def test_commands_of_the_ltv_refuse_a_body_scenario(tmp_path, capsys, argv, has_out):
    out = tmp_path / "out"
    code = main([argv[0], str(CASE1), *argv[1:], *(["--out", str(out)] if has_out else [])])
    err = capsys.readouterr().err
    assert code == 2 and "body.enabled: true" in err and "Traceback" not in err
    assert not out.exists()


def test_a_campaign_of_a_body_is_refused_by_the_api(tmp_path):
    from ltv.api import campaign

    with pytest.raises(ScenarioError, match="body.enabled: true"):
        campaign(CASE1, 2, out=tmp_path / "mc")
    assert not (tmp_path / "mc").exists()
