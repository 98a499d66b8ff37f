"""The mission planner (src/1_models/ltv_gnc/planner.py) and its use by the CLI (issue 10).

Independent truths: the rocket equation for a hovering vehicle (the propellant a powered flight
of known duration needs), the flown flights of the full 6DOF model (the planner is a reduced
model: its predictions must agree within 5 %), and the CLI contract (exit 2 naming the
quantity, no run folder, no traceback; --force flies anyway).
"""
from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from ltv_assembly.build import build
from ltv.cli import main
from ltv_assembly.planning import MissionRefused, check, plan
from ltv_assembly.scenario import load
from ltv_engines.inprocess import fly
from ltv_engines.summary import summarise
from ltv_plant.constants import G0

ROOT = Path(__file__).resolve().parents[1]
CASE1, CASE2 = ROOT / "scenarios" / "case1.yaml", ROOT / "scenarios" / "case2.yaml"
CAP = {"guidance": "capability"}  # the planner models (and gates) the capability guidance
FAR = ["--set", "mission.guidance=capability", "--set", "mission.altitude_m=1200", "--set", "mission.speed_mps=3"]  # 800 s of powered flight: 70 kg is not enough


def flown(path, mission):
    cfg = load(path, {"mission": {**CAP, **mission}})
    system, rngs = build(cfg)
    s = summarise(cfg, system, fly(system, rngs, record_every=50), "inprocess", 0)
    return cfg, s


@pytest.mark.parametrize("path,mission", [
    (CASE1, {}),  # the paper's case 1
    (CASE1, {"altitude_m": 60.0, "speed_mps": 26.0}),  # short and fast: the vehicle is heavy at the braking
    (CASE1, {"altitude_m": 1200.0, "speed_mps": 14.0}),
    (CASE2, {"altitude_m": 80.0, "distance_m": 250.0, "speed_mps": 12.0}),
])
def test_planned_time_and_propellant_within_5_percent_of_the_flown(path, mission):
    cfg, s = flown(path, mission)
    p = plan(cfg)
    assert s["status"] == "landed" and p.feasible
    assert p.flight_time_s == pytest.approx(s["touchdown"]["time_s"], rel=0.05)
    assert p.propellant_needed_kg == pytest.approx(s["fuel_used_kg"], rel=0.05)
    assert p.peak_accel_mps2 <= 30.0 and s["max_accel_mps2"] <= 30.0
    assert [e.phase for e in p.phases][:1] == ["ASCENT"] and p.phases[-1].phase == "LANDED"


def test_planned_propellant_agrees_with_the_rocket_equation_for_a_slow_flight():
    """At 1 m/s the flight is a hover (drag and accelerations negligible): the mass falls as
    m(t) = m0 exp(-g t / (Isp g0)) (Tsiolkovsky with the thrust equal to the weight)."""
    cfg = load(CASE1, {"mission": {**CAP, "altitude_m": 25.0, "speed_mps": 1.0, "braking_speed_mps": 1.0}})
    p = plan(cfg)
    v = cfg["vehicle"]
    m_end = v["mass_initial_kg"] * math.exp(-G0 * p.flight_time_s / (v["isp_s"] * G0))
    assert p.propellant_needed_kg == pytest.approx(v["mass_initial_kg"] - m_end, rel=0.02)
    assert p.flight_time_s == pytest.approx(2 * 25.0 / 1.0, rel=0.05)  # up and down at 1 m/s


def test_a_mission_beyond_the_propellant_is_refused_naming_it():
    cfg = load(CASE1, {"mission": {**CAP, "altitude_m": 1200.0, "speed_mps": 3.0}})
    p = plan(cfg)
    assert not p.feasible and p.limiting == "propellant" and "70" in p.reason
    with pytest.raises(MissionRefused, match="propellant"):
        check(cfg)
    assert check(cfg, force=True) is not None


def test_a_vehicle_whose_thrust_cannot_lift_even_its_dry_mass_is_refused():
    v = load(CASE1)["vehicle"]
    dry_weight = (v["mass_initial_kg"] - v["propellant_kg"]) * G0
    p = plan(load(CASE1, {"vehicle": {"thrust_max_n": 0.99 * dry_weight}, "mission": CAP}))
    assert not p.feasible and p.limiting == "lift-off thrust" and "cannot lift off" in p.reason


def _flown_history(cfg):
    from ltv_engines.inprocess import HISTORY_FIELDS

    system, rngs = build(cfg)
    result = fly(system, rngs, record_every=1)
    return summarise(cfg, system, result, "inprocess", 0), result.history, HISTORY_FIELDS


@pytest.mark.parametrize("path, mission", [(CASE1, {}), (CASE2, {}), (CASE1, {"altitude_m": 60.0, "speed_mps": 10.0})])
def test_with_full_thrust_below_the_lift_off_weight_plan_and_flight_agree(path, mission):
    """T0 from 85 % to 100 % of m0 g: the plant holds the vehicle on the pad while the engine burns until
    the weight has fallen below the thrust, then it flies.  The planner plans that pad burn: its verdict
    is the flight's (landed with the reserve left, or not), its lift-off is where the mass reaches T0 / g
    (Newton: the independent truth of when the pad lets go), its flight time and propellant the flown ones."""
    m0 = load(path)["vehicle"]["mass_initial_kg"]
    for fraction in (0.85, 0.9, 0.95, 1.0):
        t0 = fraction * m0 * G0
        cfg = load(path, {"vehicle": {"thrust_max_n": t0}, "mission": {**CAP, **mission}})
        p = plan(cfg)
        s, history, fields = _flown_history(cfg)
        reserve = cfg["mission"]["propellant_reserve_kg"]
        landed_with_reserve = s["status"] == "landed" and cfg["vehicle"]["propellant_kg"] - s["fuel_used_kg"] >= reserve
        assert p.feasible == landed_with_reserve, (fraction, p.reason, s["status"], s["fuel_used_kg"])
        assert p.limiting in (None, "propellant"), p.reason  # never "cannot lift off"
        t, y, mass = (history[:, fields.index(k)] for k in ("t", "y", "mass"))
        rest = np.flatnonzero(y == 0.0)  # on the pad (and at the touchdown, the last sample)
        lift = [e.time_s for e in p.phases if e.phase == "LIFT-OFF"]
        if fraction < 1.0:
            flown_lift = t[rest[0]:][y[rest[0]:] > 0.0][0]  # it sinks back onto the pad first (from y0 = 0.1 m)
            assert p.pad_burn_s > 0.0 and len(lift) == 1 and "on the pad" in p.describe()
            assert lift[0] == pytest.approx(flown_lift, abs=0.1)
            assert mass[t <= flown_lift][-1] == pytest.approx(t0 / G0, abs=0.02)  # lifts off at m = T0 / g
        else:  # the hover trim at t = 0 holds it up: it never rests on the pad
            assert p.pad_burn_s == 0.0 and not lift and rest.tolist() == [len(t) - 1]
        assert p.propellant_needed_kg == pytest.approx(s["fuel_used_kg"], rel=0.01)
        if s["touchdown"] is not None and p.flight_time_s is not None:
            assert p.flight_time_s == pytest.approx(s["touchdown"]["time_s"], rel=0.01)


@pytest.mark.parametrize("path", [CASE1, CASE2])
def test_with_sensor_noise_a_pad_burn_still_flies_as_planned(path):
    """The same pad burns with the paper's sensor noise and its navigation filter: the accelerometer on the
    pad senses the pad's reaction (1 g up, as a real one does), so the filter stays at rest while the engine
    burns and the flight agrees with the planner's verdict for the nominal vehicle (lands, its touchdown
    within 2 % of the planned time)."""
    m0 = load(path)["vehicle"]["mass_initial_kg"]
    for fraction in (0.85, 0.92, 0.97):
        cfg = load(path, {"vehicle": {"thrust_max_n": fraction * m0 * G0}, "mission": dict(CAP),
                          "sensors": {"enabled": True}})
        p = plan(cfg)
        s, _, _ = _flown_history(cfg)
        landed_with_reserve = (s["status"] == "landed"
                               and cfg["vehicle"]["propellant_kg"] - s["fuel_used_kg"] >= cfg["mission"]["propellant_reserve_kg"])
        assert p.feasible == landed_with_reserve, (fraction, p.reason, s["status"], s["fuel_used_kg"])
        if p.feasible:
            assert s["touchdown"]["time_s"] == pytest.approx(p.flight_time_s, rel=0.02)


def test_the_reserve_is_part_of_the_verdict():
    """Needing 32 kg of 70 kg lands with 38 kg left: a reserve of 40 kg refuses the same mission."""
    base = load(CASE1, {"mission": CAP})
    need = plan(base).propellant_needed_kg
    strict = plan(load(CASE1, {"mission": {**CAP, "propellant_reserve_kg": 70.0 - need + 1.0}}))
    assert not strict.feasible and strict.limiting == "propellant" and "reserve" in strict.reason


def test_cli_plan_prints_the_timeline(capsys):
    assert main(["plan", str(CASE1)]) == 0
    out = capsys.readouterr().out
    for word in ("ASCENT", "DESCENT", "BRAKING", "propellant", "peak acceleration", "feasible"):
        assert word in out


@pytest.mark.parametrize("command", [["run", "--engine", "inprocess"], ["mc", "--runs", "2"]])
def test_refused_mission_exits_3_before_flying(command, tmp_path, capsys):
    """A refused mission is told apart from a bad input (2): ExitCode.REFUSED, 3."""
    out = tmp_path / "run"
    code = main([command[0], str(CASE1), *command[1:], *FAR, "--quiet", "--out", str(out)])
    err = capsys.readouterr().err
    assert code == 3
    assert "propellant" in err and "kg" in err and "--force" in err and "Traceback" not in err
    assert not out.exists()


def test_plan_of_a_refused_mission_exits_3_and_a_bad_input_2(capsys):
    assert main(["plan", str(CASE1), *FAR]) == 3
    assert "propellant" in capsys.readouterr().err
    assert main(["plan", str(CASE1), "--set", "mission.speed_mps=-3"]) == 2
    assert "mission.speed_mps" in capsys.readouterr().err


def test_force_flies_a_refused_mission_and_it_fails(tmp_path, capsys):
    out = tmp_path / "forced"
    code = main(["run", str(CASE1), "--engine", "inprocess", *FAR, "--force", "--quiet", "--out", str(out)])
    assert code == 1  # flown, and not landed: the planner was right
    assert (out / "summary.json").exists()
    assert "fuel_exhausted" in capsys.readouterr().out


def test_lateral_reference_gap_is_the_integral_of_its_speed_profile():
    """Independent truth: the rest-to-rest profile integrated step by step (|v| <= v_max, |a| <= a_max)."""
    from ltv_gnc.planner import lateral_reference_gap

    for d, v, a in ((20.0, 0.5, 0.05), (3.0, 0.5, 0.05), (-8.0, 0.5, 0.05), (100.0, 2.0, 0.3)):
        x, vel, dt, t = 0.0, 0.0, 1e-3, 0.0
        total = abs(d)
        for t_check in (1.0, 5.0, 12.0, 40.0, 80.0, 400.0):
            while t < t_check - 1e-12:
                stop = vel * vel / (2 * a)
                acc = -a if total - x <= stop + 1e-12 else (a if vel < v else 0.0)
                vel = min(max(vel + acc * dt, 0.0), v)
                x = min(x + vel * dt, total)
                t += dt
            assert lateral_reference_gap(d, v, a, t_check) == pytest.approx(total - x, abs=0.02), (d, t_check)


@pytest.mark.parametrize("z_d,admitted", [(5.0, True), (-6.5, True), (20.0, False)])
def test_a_lateral_target_is_reached_or_refused_with_the_predicted_offset(tmp_path, capsys, z_d, admitted):
    """A 60 m hop to z_d (noise and dispersion on): admitted lands within 0.5 m of (0, z_d); refused (--force)
    lands as far off as the plan said (the reference still short of z_d at touchdown)."""
    import json
    import re

    out = tmp_path / "run"
    main(["run", str(ROOT / "scenarios" / "case1.yaml"), "--engine", "inprocess", "--no-recording",
          "--set", "mission.altitude_m=60", "--set", f"mission.lateral_target_m={z_d}", "--set", "sensors.enabled=true",
          "--seed", "0", "--disperse", "--force", "--out", str(out)])
    err = capsys.readouterr().err
    s = json.loads((out / "summary.json").read_text())
    assert s["status"] == "landed", err
    if admitted:
        assert "plan: feasible" in err and s["landing_error_m"] <= 0.5, err
    else:
        m = re.search(r"is still ([\d.]+) m away at touchdown", err)
        assert m, err
        assert s["landing_error_m"] == pytest.approx(float(m.group(1)), rel=0.1)


@pytest.mark.parametrize("guidance, speed", [("paper", 20.0), ("shaped", 10.0)])
def test_plan_plans_the_guidance_the_scenario_flies(guidance, speed, tmp_path, capsys):
    """A paper (or shaped) mission that crashes: ltv plan plans that guidance, not the capability one
    (which would land it), and says so on stdout; ltv run says it too and flies it anyway (not gated)."""
    mission = ["--set", f"mission.guidance={guidance}", "--set", f"mission.speed_mps={speed}",
               "--set", "mission.altitude_m=200"]
    assert main(["plan", str(CASE1), *mission]) == 3
    out = capsys.readouterr().out
    assert f"plan ({guidance} guidance): REFUSED: touches down at" in out and "not checked before flying" in out
    run = tmp_path / "run"
    assert main(["run", str(CASE1), "--engine", "inprocess", *mission, "--out", str(run)]) == 1
    captured = capsys.readouterr()
    assert f"plan ({guidance} guidance, not checked before flying): predicts NO landing" in captured.err
    assert captured.out.startswith("crashed:")  # the flown model: the planner was right
    cap = plan(load(CASE1, {"mission": {"guidance": "capability", "speed_mps": speed, "altitude_m": 200.0}}))
    assert cap.feasible  # what the planner said before: the capability guidance's plan


def test_plan_of_the_paper_scenario_predicts_its_flight():
    cfg, s = flown(ROOT / "scenarios" / "case1_paper.yaml", {"guidance": "paper"})
    p = plan(cfg)
    assert p.guidance == "paper" and p.feasible and s["status"] == "landed"
    assert p.flight_time_s == pytest.approx(s["touchdown"]["time_s"], rel=0.02)
