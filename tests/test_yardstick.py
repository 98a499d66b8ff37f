"""The descent yardstick of every run summary (ltv_gnc.yardstick, ltv_engines.summary.descent_figures).

Independent truths: the start of the descent is the tick where the built-in GNC (exact sensors) itself
enters its descent, read from the flight's own history, and a GNC that reports a false phase does not
move it; the propellant is the history's mass at that tick minus the touchdown mass; the optimum is the
ECOS solution of the same problem (a second solver) and below what the capability guidance flies; the
batch engine and the ROS graph give the same figures as the in-process engine.
"""
from __future__ import annotations

import json
import math
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest

from ltv_assembly.build import build
from ltv_assembly.scenario import load
from ltv_engines.inprocess import HISTORY_FIELDS, fly
from ltv_engines.summary import summarise

ROOT = Path(__file__).resolve().parents[1]
CASE1 = ROOT / "scenarios" / "case1.yaml"
CASE2_500 = ROOT / "scenarios" / "case2_500.yaml"
KEYS = ("descent_start_s", "descent_propellant_kg", "optimal_descent_propellant_kg", "descent_propellant_ratio")


def flown(path: Path, overrides: dict | None = None, seed: int = 0, disperse: bool = False):
    cfg = load(path, overrides)
    system, rngs = build(cfg, seed, disperse=disperse)
    result = fly(system, rngs)
    return cfg, system, result, summarise(cfg, system, result, "inprocess", seed)


@pytest.fixture(scope="module")
def case1():
    return flown(CASE1)


def column(result, name):
    return result.history[:, HISTORY_FIELDS.index(name)]


def test_the_descent_starts_where_the_builtin_gnc_enters_its_descent_and_counts_the_propellant_to_touchdown(case1):
    _cfg, _system, result, s = case1
    phase, t = column(result, "phase"), column(result, "t")
    i = int(np.flatnonzero(phase == 2)[0])  # the first tick the GNC (exact sensors: its estimate is the truth) descends
    assert s["descent_start_s"] == t[i]
    assert s["descent_yardstick"]["position_m"][1] == column(result, "y")[i]
    m_td = result.plant_state.touchdown.state[HISTORY_FIELDS.index("mass") - 1]
    assert s["descent_propellant_kg"] == pytest.approx(column(result, "mass")[i] - m_td, rel=1e-12)
    assert 0.0 < s["descent_propellant_kg"] < s["fuel_used_kg"]
    assert s["descent_propellant_ratio"] == s["descent_propellant_kg"] / s["optimal_descent_propellant_kg"]
    assert s["descent_yardstick"]["reason"] is None


def test_the_optimum_is_the_second_solvers_and_lies_below_the_capability_flight(case1):
    from ltv_gnc.optimal import solve_descent
    from ltv_gnc.yardstick import descent_limits

    _cfg, system, _result, s = case1
    y = s["descent_yardstick"]
    ecos = solve_descent(y["position_m"], y["velocity_mps"], y["mass_kg"], y["target_m"],
                         descent_limits(system.plant.model, 2.0), solver="ECOS")
    assert s["optimal_descent_propellant_kg"] == pytest.approx(ecos.propellant_kg, rel=1e-3)
    assert 1.2 < s["descent_propellant_ratio"] < 4.0  # capability flies the descent at 10 m/s, far from the optimum
    traj = y["trajectory"]
    assert traj["t_s"][0] == s["descent_start_s"] and traj["y_m"][-1] == pytest.approx(0.0, abs=1e-6)


def test_a_gnc_that_reports_a_false_phase_does_not_move_the_start_of_the_descent(case1):
    """The start follows the plant's reference phase on the true state, never the GNC's own phase."""
    from ltv_gnc.gnc import Gnc

    cfg, system, _result, s = case1

    class LyingGnc(Gnc):
        def step(self, t, state, inputs, rng=None):
            state, out = super().step(t, state, inputs, rng)
            return state, out._replace(command=out.command._replace(phase=0))  # always "ascent"

    lying = replace(system, gnc=LyingGnc(**{f: getattr(system.gnc, f) for f in system.gnc.__dataclass_fields__}))
    _, rngs = build(cfg, 0)
    result = fly(lying, rngs)
    assert set(column(result, "phase")) == {0.0}
    other = summarise(cfg, lying, result, "inprocess", 0)
    assert {k: other[k] for k in KEYS} == {k: s[k] for k in KEYS}


def test_a_flight_that_never_descends_or_cannot_reach_the_optimum_reports_null_with_the_reason():
    *_, s = flown(CASE1, {"run": {"timeout_s": 20.0}})
    assert s["status"] == "timeout" and all(s[k] is None for k in KEYS)
    assert "never reached the descent" in s["descent_yardstick"]["reason"]
    # a reserve above what is left at the start of the descent: no final time lands
    *_, s = flown(CASE1, {"mission": {"propellant_reserve_kg": 52.5}}, )
    assert s["status"] == "landed" and s["descent_propellant_kg"] > 0.0
    assert s["optimal_descent_propellant_kg"] is None and s["descent_propellant_ratio"] is None
    assert "no optimum" in s["descent_yardstick"]["reason"]


def test_a_batch_member_has_the_bits_of_the_single_flight():
    from ltv_engines.batch import SCALAR_BELOW, build_members, fly_batch

    cfg = load(CASE2_500, {"sensors": {"enabled": True}})
    systems, rngs = build_members(cfg, list(range(SCALAR_BELOW)), disperse=True)
    member = fly_batch(systems, rngs)[3]
    system, r = build(cfg, 3, disperse=True)
    single = fly(system, r)
    assert member.descent_start == single.descent_start
    a = summarise(cfg, systems[3], member.flight_result(), "batch", 3)
    b = summarise(cfg, system, single, "inprocess", 3)
    assert {k: a[k] for k in KEYS} == {k: b[k] for k in KEYS}
    assert a["descent_propellant_ratio"] > 1.0


def test_the_run_gates_know_the_yardstick_and_the_report_draws_the_descent(tmp_path):
    from ltv.cli import main

    out = tmp_path / "run"
    assert main(["run", str(CASE1), "--engine", "inprocess", "--out", str(out), "--quiet",
                 "--assert", "descent_propellant_ratio<=4", "--assert", "optimal_descent_propellant_kg>=5"]) == 0
    s = json.loads((out / "summary.json").read_text())
    assert math.isfinite(s["descent_propellant_ratio"])
    assert main(["run", str(CASE1), "--engine", "inprocess", "--out", str(tmp_path / "r2"), "--quiet",
                 "--assert", "descent_propellant_ratio<=1"]) != 0  # the capability guidance is above the optimum
    assert main(["report", str(out)]) == 0
    page = (out / "report" / "index.html").read_text()
    assert "descent.png" in page and (out / "report" / "descent.png").stat().st_size > 10_000


def test_campaign_statistics_give_the_ratios_distribution(tmp_path):
    from ltv_tools import campaigns as mc

    cfg = load(CASE1, {"run": {"timeout_s": 120.0}})
    summary = mc.run_campaign(cfg, 6, 2, tmp_path / "mc", progress=False, plots=False, print_table=False)
    rows = mc.read_rows(tmp_path / "mc" / "members.csv")
    ratios = np.array([r["descent_propellant_ratio"] for r in rows if r["status"] == "landed"])
    assert ratios.size == 6 and np.all(ratios > 1.0)
    d = summary["descent"]["descent_propellant_ratio"]
    assert d["n"] == 6 and d["mean"] == pytest.approx(ratios.mean())
    assert (d["p5"], d["p50"], d["p95"]) == pytest.approx(tuple(np.percentile(ratios, (5, 50, 95))))
    assert d["p5"] <= d["p50"] <= d["p95"]
    assert "Descent propellant / convex optimum" in mc.table_markdown(summary)


@pytest.mark.slow
def test_the_ros_graph_gives_the_in_process_figures(tmp_path, case1):
    from ltv.cli import main

    _cfg, _system, _result, s = case1
    out = tmp_path / "ros"
    assert main(["run", str(CASE1), "--engine", "ros", "--out", str(out), "--quiet"]) == 0
    ros = json.loads((out / "summary.json").read_text())
    assert {k: ros[k] for k in KEYS} == {k: s[k] for k in KEYS}



SOLVE_PICKLED = """
import pickle, sys
from ltv_gnc.yardstick import descent_yardstick
sys.stdout.buffer.write(pickle.dumps(descent_yardstick(*pickle.loads(sys.stdin.buffer.read()))))
"""


def test_the_optimum_has_the_same_bits_in_a_fresh_process_after_other_solves_and_in_a_forked_worker(case1):
    """The yardstick is a pure function of the start state: solved first thing in a new interpreter (one
    BLAS thread), in this process after other descents re-solved its cached problems, and in a worker
    forked from it (as a campaign's), the optimum, its final time and its nodes are the same bits.
    """
    import multiprocessing
    import os
    import pickle
    import subprocess
    import sys

    from ltv_gnc.yardstick import descent_yardstick

    _cfg, system, result, _s = case1
    model, reserve, target = system.plant.model, system.mission.propellant_reserve_kg, tuple(system.mission.target)
    args = (model, reserve, result.descent_start, target, None)
    env = {**os.environ, "OPENBLAS_NUM_THREADS": "1", "OMP_NUM_THREADS": "1"}
    fresh = pickle.loads(subprocess.run([sys.executable, "-c", SOLVE_PICKLED], input=pickle.dumps(args),
                                        capture_output=True, check=True, env=env).stdout)
    # other descents through the same cached problems first: another start, another reserve, a far target
    other = np.array(result.descent_start, dtype=float)
    other[1:4] += (40.0, 60.0, -25.0)
    for a in ((model, reserve, other, target, None), (model, reserve + 3.0, *args[2:]),
              (model, reserve, other, (target[0] + 500.0, target[1]), None)):
        descent_yardstick(*a)
    here = descent_yardstick(*args)
    with multiprocessing.get_context("fork").Pool(1) as pool:
        forked = pool.apply(descent_yardstick, args)
    assert fresh["optimal_descent_propellant_kg"] is not None and fresh["descent_yardstick"]["trajectory"]["t_s"]
    for got in (here, forked):
        assert got["optimal_descent_propellant_kg"].hex() == fresh["optimal_descent_propellant_kg"].hex()
        assert got["descent_yardstick"]["tf_s"].hex() == fresh["descent_yardstick"]["tf_s"].hex()
        assert got["descent_yardstick"] == fresh["descent_yardstick"]
