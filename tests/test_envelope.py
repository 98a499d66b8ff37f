"""Flight envelope (``ltv envelope``): the search finds a peak and labels the limiting constraints.

A vehicle with little propellant (12 kg instead of 70) keeps the flights short.
"""
from __future__ import annotations

import json
from pathlib import Path

import pytest

from ltv_tools import envelope as env
from ltv.cli import main
from ltv_assembly.scenario import load

ROOT = Path(__file__).resolve().parents[1]
LOW_FUEL = {"vehicle": {"propellant_kg": 12.0}}


def test_braking_altitude_rules():
    assert env.braking_altitude(20.0, "fixed", 5.0) == 5.0
    assert env.braking_altitude(10.0, "scaled", 5.0) == 13.0
    assert env.braking_altitude(5.0, "scaled", 5.0) == 5.0
    assert env.braking_altitude(20.0, "scaled", 5.0) == pytest.approx(52.0)
    assert env.braking_altitude(30.0, "decel:20", 5.0) == pytest.approx(899.0 / 40.0)


def test_violations_name_the_limits():
    ok = {"status": "landed", "touchdown": {"speed_mps": 1.0}, "max_accel_mps2": 12.0}
    assert env.violations(ok) == []
    assert env.violations({**ok, "max_accel_mps2": 31.0}) == ["a_max"]
    assert env.violations({**ok, "status": "crashed", "touchdown": {"speed_mps": 3.0}}) == ["V_final"]
    assert env.violations({**ok, "status": "fuel_exhausted", "touchdown": {"speed_mps": 30.0}}) == ["fuel"]
    assert "other" in env.violations({**ok, "status": "timeout", "touchdown": None})


def test_parse_list():
    assert env.parse_list("5:9:2", "speeds") == [5.0, 7.0, 9.0]
    assert env.parse_list("4,8", "speeds") == [4.0, 8.0]
    with pytest.raises(env.EnvelopeError):
        env.parse_list("a:b", "speeds")


def test_vertical_envelope_on_a_coarse_grid_finds_a_fuel_limited_peak(tmp_path):
    cfg = load(ROOT / "scenarios" / "case1.yaml", LOW_FUEL)
    out = tmp_path / "alt"
    res = env.run_envelope(cfg, out, [4.0, 6.0], candidates=4, rounds=2, braking_rule="scaled", progress=False,
                           lower=20.0, upper=200.0)
    peak = res["peak"]
    assert peak is not None and peak["max_m"] > 20.0
    for p in res["points"]:
        assert p["limiting"].split(" ")[0].split("+")[0] in env.CONSTRAINTS
        if p["max_m"] is not None:
            assert p["first_infeasible_m"] > p["max_m"]
    assert any(p["limiting"].startswith("fuel") for p in res["points"])
    saved = json.loads((out / "envelope.json").read_text())
    assert saved["peak"]["max_m"] == peak["max_m"]
    assert (out / "envelope_altitude.png").exists() and (out / "envelope_altitude.csv").exists()
    assert "limiting" in (out / "envelope_altitude.csv").read_text().splitlines()[0]


def test_fixed_braking_altitude_is_limited_by_the_final_speed(tmp_path):
    """Paper mode (the raw V_yd steps of the law as printed): at 16 m/s a 13 m braking altitude cannot
    shed the speed of the still heavy vehicle: V_final_max."""
    cfg = load(ROOT / "scenarios" / "case1.yaml", {"mission": {"guidance": "paper", "braking_altitude_m": 13.0}})
    res = env.run_envelope(cfg, tmp_path / "fixed", [16.0], candidates=2, rounds=1, braking_rule="fixed",
                           progress=False, lower=150.0, upper=200.0)
    (p,) = res["points"]
    assert p["max_m"] is None and "V_final" in p["limiting"]


def test_horizontal_envelope_cli(tmp_path, capsys):
    out = tmp_path / "dist"
    code = main(["envelope", str(ROOT / "scenarios" / "case2.yaml"), "--speeds", "5", "--altitudes", "20",
                 "--candidates", "3", "--rounds", "1", "--set", "vehicle.propellant_kg=12", "--quiet", "--braking", "fixed",
                 "--out", str(out)])
    text = capsys.readouterr().out
    assert code == 0
    assert "peak: maximum distance" in text or "no feasible distance" in text
    res = json.loads((out / "envelope.json").read_text())
    assert res["kind"] == "distance" and res["points"][0]["altitude_m"] == 20.0


def test_bad_envelope_arguments_exit_2(tmp_path, capsys):
    out = tmp_path / "bad"
    assert main(["envelope", str(ROOT / "scenarios" / "case1.yaml"), "--speeds", "0.1", "--out", str(out)]) == 2
    assert "--speeds" in capsys.readouterr().err
    assert not out.exists()


def test_best_braking_rule_keeps_the_rule_that_reaches_furthest(tmp_path):
    cfg = load(ROOT / "scenarios" / "case1.yaml", LOW_FUEL)
    res = env.run_envelope(cfg, tmp_path / "best", [6.0], candidates=3, rounds=1, braking_rule="best",
                           progress=False, lower=20.0, upper=120.0)
    (p,) = res["points"]
    assert set(p["max_by_rule_m"]) == set(env.BEST_RULES)
    reached = [v for v in p["max_by_rule_m"].values() if v is not None]
    assert p["max_m"] == (max(reached) if reached else None)
    assert p["braking_rule"] in env.BEST_RULES
