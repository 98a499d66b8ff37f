"""The public API (ltv.api) and the pytest plugin (ltv.pytest_plugin)."""
from __future__ import annotations

import importlib.util
import json
import math
import shlex
import sys
import types
from pathlib import Path

import pytest

import ltv
from ltv.api import CampaignResult, FlightResult, ScenarioError, campaign, fly, load_result, nest_overrides

pytest_plugins = ("pytester",)

ROOT = Path(__file__).resolve().parents[1]
CASE1 = ROOT / "scenarios" / "case1.yaml"
EXAMPLE_GNC = ROOT / "examples" / "flight_software_repo" / "gnc.py"
HOP = {"mission": {"altitude_m": 30.0}}  # a short flight (~27 s simulated with the example GNC)


def check_against_summary(r: FlightResult) -> dict:
    summary = json.loads((r.run_dir / "summary.json").read_text())
    td = summary["touchdown"] or {}
    assert r.summary == summary
    assert r.status == summary["status"]
    assert r.landed is (summary["status"] == "landed")
    assert (r.touchdown_time_s, r.touchdown_speed_mps, r.touchdown_vertical_speed_mps,
            r.touchdown_horizontal_speed_mps, r.touchdown_x_m, r.touchdown_z_m) == \
        (td.get("time_s"), td.get("speed_mps"), td.get("vertical_speed_mps"), td.get("horizontal_speed_mps"),
         td.get("x_m"), td.get("z_m"))
    for name in ("landing_error_m", "max_accel_mps2", "fuel_used_kg", "sim_time_s", "wall_time_s"):
        assert getattr(r, name) == summary[name], name
    assert load_result(r.run_dir) == r
    return summary


def test_fly_inprocess_returns_the_summary(tmp_path):
    r = fly(CASE1, engine="inprocess", out=tmp_path / "run")
    summary = check_against_summary(r)
    assert r.landed and r.exit_code == 0
    assert summary["engine"] == "inprocess" and summary["seed"] == 0
    assert r.recording == tmp_path / "run" / "run.mcap" and r.history == tmp_path / "run" / "history.csv"
    assert 85.0 < r.touchdown_time_s < 92.0 and r.touchdown_speed_mps < 2.0
    text = r.describe()
    assert text.splitlines()[0].startswith("case1 (") and text.splitlines()[0].endswith(": landed")
    for part in (f"touchdown      T = {summary['touchdown']['time_s']:.2f} s", "landing error", f"run folder     {tmp_path / 'run'}",
                 f"recording      {tmp_path / 'run' / 'run.mcap'}"):
        assert part in text


def test_landing_error_is_the_horizontal_distance_to_the_target(tmp_path):
    """landing_error_m = sqrt((x - x_d)^2 + (z - z_d)^2) of the touchdown point, by hand."""
    r = fly(CASE1, engine="inprocess", out=tmp_path / "run", seed=1,
            overrides={"mission.altitude_m": 20, "mission.lateral_target_m": 1.5, "sensors.enabled": True})
    assert r.landed and r.touchdown_x_m is not None  # (y_d = 30 m crashes: no touchdown, no landing error)
    assert r.target == (0.0, 1.5) == (r.summary["target"]["x_m"], r.summary["target"]["z_m"])
    by_hand = math.sqrt((r.touchdown_x_m - 0.0) ** 2 + (r.touchdown_z_m - 1.5) ** 2)
    assert r.landing_error_m == pytest.approx(by_hand, rel=1e-12, abs=1e-12)
    assert abs(r.landing_error_m - 1.5) > 0.01  # the touchdown point is neither the pad nor the target
    # the altitude does not enter it, only the horizontal plane
    assert r.landing_error_m != pytest.approx(math.hypot(by_hand, 1.0))


def test_overrides_forms_and_bad_input(tmp_path):
    nested = {"mission": {"speed_mps": 12.0, "altitude_m": 50.0}}
    assert nest_overrides({"mission.speed_mps": 12.0, "mission": {"altitude_m": 50.0}}) == nested
    assert nest_overrides(["mission.speed_mps=12.0", "mission.altitude_m=50.0"]) == nested
    assert nest_overrides(None) == {}
    with pytest.raises(ScenarioError, match="mission: unknown key 'nope'|nope"):
        fly(CASE1, engine="inprocess", out=tmp_path / "a", overrides={"mission.nope": 1})
    with pytest.raises(ScenarioError, match="need --engine ros"):
        fly(CASE1, engine="inprocess", gnc_cmd="python gnc.py", out=tmp_path / "b")
    with pytest.raises(ScenarioError, match="engine"):
        fly(CASE1, engine="warp", out=tmp_path / "c")
    with pytest.raises(ScenarioError, match="seed"):
        fly(CASE1, engine="inprocess", seed=-1, out=tmp_path / "d")
    with pytest.raises(TypeError, match="unexpected option"):
        fly(CASE1, engine="inprocess", out=tmp_path / "e", gnc_timeout=3)
    assert not any((tmp_path / n).exists() for n in "abcde")


def test_fly_accepts_a_scenario_mapping(tmp_path):
    from ltv_assembly.scenario import load

    cfg = load(CASE1, HOP)
    r = fly(cfg, engine="inprocess", out=tmp_path / "run")
    # the built-in GNC does not land this hop (crashed at 7.8 m/s): an impact, not a touchdown
    assert r.summary["scenario"] == "case1" and (r.summary["touchdown"] or r.summary["impact"])["time_s"] < 20.0


@pytest.mark.ros
def test_fly_ros_with_an_external_gnc(tmp_path):
    """The ros engine with a user GNC (the example's), through the API: recording and summary."""
    r = fly(CASE1, gnc_cmd=f"{shlex.quote(sys.executable)} {shlex.quote(str(EXAMPLE_GNC))}", out=tmp_path / "run",
            overrides=HOP)
    summary = check_against_summary(r)
    assert r.landed, r.describe()
    assert summary["gnc"] == "external" and summary["engine"] == "ros"
    assert r.recording == tmp_path / "run" / "run.mcap" and r.recording.stat().st_size > 0
    assert r.landing_error_m < 0.5 and r.touchdown_speed_mps < 2.0
    assert f"recording      {r.recording}" in r.describe()
    # every field of a graph summary passes the pre-flight path check of --assert
    from ltv_tools.reports.gates import MAPPING_PATHS, Assertion, lookup, unknown_paths

    paths = [p for p in flatten(summary) if p.replace(".", "").replace("_", "").isalnum()]
    values = [p for p in paths if p not in MAPPING_PATHS]
    assert unknown_paths([Assertion(p, "<=", 0.0, f"{p}<=0") for p in values]) == []
    for p in set(paths) - set(values):  # a list, an empty mapping or none: refused as a gate's value
        assert lookup(summary, p) is None or isinstance(lookup(summary, p), (list, dict)), p


def flatten(d: dict, prefix: str = "") -> list[str]:
    out = []
    for k, v in d.items():
        p = f"{prefix}{k}"
        out += flatten(v, p + ".") if isinstance(v, dict) and v else [p]
    return out


# -- campaign -----------------------------------------------------------------------
MC_SUMMARY = {"scenario": "case1", "runs": 3, "failures": 1, "T": {"mean": 88.3, "std": 0.2},
              "V": {"mean": 0.98, "std": 0.01}, "X": {"mean": 0.0, "std": 0.1}, "Z": {"mean": 0.0, "std": 0.12},
              "rows_csv": "rows.csv"}


def test_campaign_calls_run_campaign(tmp_path, monkeypatch):
    calls = []

    def run_campaign(cfg, runs, seed, out, engine="batch", workers=None, batch_size=None, scheduler=None,
                     progress=None):
        calls.append((cfg, runs, seed, out, engine, workers, batch_size))
        out.mkdir(parents=True, exist_ok=True)
        (out / "rows.csv").write_text("run,T\n")
        return dict(MC_SUMMARY)

    fake = types.ModuleType("ltv_tools.campaigns")
    fake.run_campaign = run_campaign
    monkeypatch.setitem(sys.modules, "ltv_tools.campaigns", fake)
    import ltv_tools

    monkeypatch.setattr(ltv_tools, "campaigns", fake, raising=False)
    c = campaign(CASE1, 3, seed=7, workers=2, out=tmp_path / "mc", overrides={"mission.speed_mps": 9.0},
                 batch_size=16)
    ((cfg, runs, seed, out, engine, workers, batch_size),) = calls
    assert cfg["mission"]["speed_mps"] == 9.0 and cfg["name"] == "case1"
    assert (runs, seed, out, engine, workers, batch_size) == (3, 7, tmp_path / "mc", "batch", 2, 16)
    assert isinstance(c, CampaignResult)
    assert c.stats == {k: MC_SUMMARY[k] for k in ("T", "V", "X", "Z", "failures", "runs")}
    assert c.runs == 3 and c.failures == 1 and c.out == tmp_path / "mc"
    assert c.rows == tmp_path / "mc" / "rows.csv" and c.rows.exists()
    assert c.summary == MC_SUMMARY
    assert "X  touchdown x" in c.describe() and "std 0.100 m" in c.describe()
    with pytest.raises(ScenarioError, match="runs"):
        campaign(CASE1, 0, out=tmp_path / "none")
    assert len(calls) == 1


@pytest.mark.skipif(importlib.util.find_spec("ltv_tools.campaigns") is None, reason="ltv_tools.campaigns not there yet")
def test_campaign_real(tmp_path):
    c = campaign(CASE1, 2, seed=1, out=tmp_path / "mc", overrides=HOP)
    assert c.runs == 2 and 0 <= c.failures <= 2
    for key in ("T", "V", "X", "Z"):
        assert set(c.stats[key]) >= {"mean", "std"}
    assert c.rows is not None and c.rows.exists()


# -- pytest plugin ------------------------------------------------------------------
def test_plugin_fixture_and_keep_runs(pytester):
    pytester.makepyfile(test_user=f"""
        def test_lands(ltv_fly):
            r = ltv_fly({str(CASE1)!r})
            assert r.landed and r.landing_error_m < 0.5
            assert r.summary["engine"] == "inprocess"
            r2 = ltv_fly({str(CASE1)!r}, overrides={{"mission.altitude_m": 30}})
            assert r2.run_dir != r.run_dir
    """)
    keep = pytester.path / "kept"
    result = pytester.runpytest("--ltv-engine", "inprocess", "--ltv-keep-runs", "kept", "-p", "no:cacheprovider")
    result.assert_outcomes(passed=1)
    runs = sorted(p.parent.name for p in keep.glob("*/*/summary.json"))
    assert runs == ["run-1", "run-2"]
    assert [p.name for p in keep.iterdir()] == ["test_user.py_test_lands"]


def test_plugin_default_folder_is_tmp_path(pytester):
    pytester.makepyfile(test_user=f"""
        def test_tmp(ltv_fly, tmp_path):
            r = ltv_fly({str(CASE1)!r}, engine="inprocess", overrides={{"mission.altitude_m": 30}})
            assert r.run_dir == tmp_path / "ltv-run-1"
            assert (r.run_dir / "summary.json").exists()
    """)
    pytester.runpytest("-p", "no:cacheprovider").assert_outcomes(passed=1)


@pytest.mark.ros
def test_plugin_failure_report_shows_summary_and_mcap(pytester):
    pytester.makepyfile(test_user=f"""
        def test_gnc(ltv_fly):
            r = ltv_fly({str(CASE1)!r}, overrides={{"mission.altitude_m": 20}})  # --ltv-engine ros
            assert r.landing_error_m < 0.0, "deliberately failing"

        def test_passes(ltv_fly):
            pass
    """)
    result = pytester.runpytest_subprocess("--ltv-engine", "ros", "-p", "no:cacheprovider",
                                           f"--junitxml={pytester.path / 'junit.xml'}")
    result.assert_outcomes(failed=1, passed=1)
    out = result.stdout.str()
    assert "ltv flights" in out and "flight 1: case1" in out
    assert "deliberately failing" in out
    for line in ("touchdown      T = ", "landing error", "run folder     ", "recording      "):
        assert line in out, line
    mcap = next(line.split("recording", 1)[1].strip() for line in out.splitlines()
                if line.strip().startswith("recording "))
    assert mcap.endswith("run.mcap") and Path(mcap).exists()
    # the run folder and the recording are test-case properties of pytest's JUnit report
    junit = (pytester.path / "junit.xml").read_text()
    assert 'name="ltv_recording"' in junit and mcap in junit
    assert out.count("ltv flights") == 1  # only the failing test that flew gets the section
