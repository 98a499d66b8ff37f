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
