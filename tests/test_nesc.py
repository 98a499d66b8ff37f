"""The generic rigid body against the NESC atmospheric check cases 1 to 10 (NASA/TM-2015-218675).

For every signal of every case our largest deviation from the reference tools' mean must be within
the largest deviation of any reference tool from that mean (tests/data/nesc: the tools' own
trajectories), or be an exception of ``ltv_tools.verification.EXCEPTIONS``, measured and explained
in docs/verification.md, and then within the tools' leave-one-out spread.  The comparison itself is
checked on constructed data, and ``ltv verify`` end to end (exit 0, 1, 2 and its files).
"""
from __future__ import annotations

import csv
import json
from pathlib import Path

import numpy as np
import pytest

from ltv_assembly.scenario import load
from ltv_engines.body import body_from_config, fly_body
from ltv_plant.rigid_body import OUTPUT_FIELDS, OUTPUT_UNITS
from ltv_tools import verification as ver

ROOT = Path(__file__).resolve().parents[1]
REFERENCE = ROOT / "tests" / "data" / "nesc"
CASES = ("01", "02", "03", "04", "05", "06", "07", "08", "09", "10")


@pytest.fixture(scope="module")
def results():
    """Each case flown once (about a second each) and compared with its tools."""
    out = {}
    for n in CASES:
        cfg = load(ROOT / "scenarios" / "verify" / f"nesc_{n}.yaml")
        flight = fly_body(body_from_config(cfg), cfg["body"]["duration_s"], cfg["run"]["record_every"])
        assert flight.status == "completed" and flight.history[-1, 0] == pytest.approx(30.0)
        history = {k: flight.column(k) for k in OUTPUT_FIELDS}
        case = cfg["body"]["check_case"]
        out[n] = ver.compare_case(case, cfg["name"], history, ver.reference_files(REFERENCE, case))
    return out


@pytest.mark.parametrize("n", CASES)
def test_every_signal_is_within_the_reference_tools_spread(results, n):
    r = results[n]
    assert len(r.signals) >= 8  # altitude, longitude, velocities, roll, gravity, density, airspeed at least
    for s in r.signals:
        if s.exception:
            assert s.ours_pct > s.bound_pct, f"{r.case} {s.signal.key}: the exception is not needed any more"
            assert s.ours_pct <= s.leave_one_out_pct, (r.case, s.signal.key, s.ours_pct, s.leave_one_out_pct)
        else:
            assert s.ours_pct <= s.bound_pct, (r.case, s.signal.key, s.ours_pct, s.bound_pct)


def test_the_compared_signals_cover_the_published_quantities(results):
    keys = {s.signal.key for r in results.values() for s in r.signals}
    assert keys == {s.key for s in ver.SIGNALS}  # every published quantity is compared in some case
    left = {k for r in results.values() for k, why in r.left_out.items()}
    # constant where a case moves in one plane or spins steadily: never the altitude, the down velocity or the air
    assert left <= {"lat", "lon", "vN", "vE", "yaw", "pitch", "roll", "p", "q", "r"}
    assert all("constant" in why for r in results.values() for why in r.left_out.values())


def test_exceptions_are_documented_with_their_figures(results):
    doc = (ROOT / "docs" / "verification.md").read_text()
    for (case, key), why in ver.EXCEPTIONS.items():
        assert why in doc
        r = next(r for r in results.values() if r.case == case)
        s = next(s for s in r.signals if s.signal.key == key)
        assert f"ours {ver._pct(s.ours_pct)} %" in why and f"up to {ver._pct(s.bound_pct)} %" in why


def test_docs_table_is_what_ltv_verify_writes(results):
    plots = {r.case: f"img/verification/{r.scenario}.png" for r in results.values()}
    text = ver.markdown_table(list(results.values()), plots, "ltv verify --reference tests/data/nesc")
    assert (ROOT / "docs" / "verification.md").read_text() == text
    for p in plots.values():
        assert (ROOT / "docs" / p).is_file()


# -- the comparison on constructed data --------------------------------------------------------------------------
def tools_of(case="Atmos_02"):
    return {ver.tool_name(f): ver.read_reference(f) for f in ver.reference_files(REFERENCE, case)}


def history_from_tool(tool: dict) -> dict:
    """A tool's trajectory as our history (SI units, our columns)."""
    h = {"t": tool["time"]}
    for s in ver.SIGNALS:
        if s.column in tool:
            v = tool[s.column] / s.scale
            h[s.ours] = np.radians(v) if s.ours_in_radians else v
    return h


def test_a_reference_tool_flown_as_ours_deviates_as_much_as_the_tool():
    tools = tools_of()
    for name in tools:
        hist = history_from_tool(tools[name])
        for sig in (s for s in ver.SIGNALS if s.column in tools[name]):
            r = ver.compare_signal(sig, hist, tools)
            if isinstance(r, str):
                continue
            assert r.ours_pct == pytest.approx(r.tool_pct[name], rel=1e-9, abs=1e-12), (name, sig.key)


def test_an_offset_is_measured_in_percent_of_the_range_and_angles_wrap():
    tools = tools_of()
    hist = history_from_tool(tools["sim_04"])
    alt = next(s for s in ver.SIGNALS if s.key == "alt")
    base = ver.compare_signal(alt, hist, tools)
    shifted = dict(hist, altitude_m=hist["altitude_m"] + 0.01 * base.range * ver.FT_M)  # 1 % of the range
    r = ver.compare_signal(alt, shifted, tools)
    assert abs(r.ours_pct - 1.0) <= base.ours_pct + 1e-9
    yaw = next(s for s in ver.SIGNALS if s.key == "yaw")
    turned = dict(hist, yaw=hist["yaw"] + 2 * np.pi)  # a full turn is no deviation
    assert ver.compare_signal(yaw, turned, tools).ours_pct == pytest.approx(ver.compare_signal(yaw, hist, tools).ours_pct,
                                                                            abs=1e-9)
    assert ver.compare_signal(yaw, dict(hist, yaw=hist["yaw"] + np.pi), tools).ours_pct > 40.0


# -- ltv verify end to end ----------------------------------------------------------------------------------------
def test_ltv_verify_writes_the_run_table_and_plot_and_exits_0(tmp_path, capsys):
    from ltv.cli import main

    code = main(["verify", "scenarios/verify/nesc_01.yaml", "--reference", "tests/data/nesc", "--out",
                 str(tmp_path / "runs"), "--plots", str(tmp_path / "img"), "--table", str(tmp_path / "v.md")])
    printed = capsys.readouterr().out
    assert code == 0 and "alt " in printed and "OUT OF BOUND" not in printed
    run = tmp_path / "runs" / "nesc_01"
    with open(run / "history.csv") as fh:
        header = next(csv.reader(fh))
    assert header == list(OUTPUT_FIELDS)
    sidecar = (run / "history.csv.md").read_text()
    for name in OUTPUT_FIELDS:
        assert f"| {name} | {OUTPUT_UNITS[name][0]} |" in sidecar
    assert json.loads((run / "summary.json").read_text())["status"] == "completed"
    assert (tmp_path / "img" / "nesc_01.png").stat().st_size > 10_000
    assert "## nesc_01 (Atmos_01)" in (tmp_path / "v.md").read_text()


def test_ltv_verify_exits_1_when_a_signal_leaves_the_spread(tmp_path, capsys):
    from ltv.cli import main

    code = main(["verify", "scenarios/verify/nesc_06.yaml", "--out", str(tmp_path), "--plots", "", "--table", "",
                 "--set", "body.cd=0.101"])  # 1 % more drag
    assert code == 1 and "OUT OF BOUND" in capsys.readouterr().out


@pytest.mark.parametrize("args, says", [
    (["scenarios/case1.yaml"], "body.enabled"),
    (["scenarios/verify/nesc_01.yaml", "--reference", "tests"], "tool file"),
    (["scenarios/verify/nesc_01.yaml", "--set", "body.check_case=Atmos_99"], "Atmos_99"),
])
def test_ltv_verify_bad_input_exits_2_with_nothing_written(args, says, tmp_path, capsys):
    from ltv.cli import main

    code = main(["verify", *args, "--out", str(tmp_path / "runs"), "--plots", str(tmp_path / "img"),
                 "--table", str(tmp_path / "v.md")])
    assert code == 2 and says in capsys.readouterr().err
    assert not any(tmp_path.iterdir())


@pytest.mark.parametrize("spoil", ["", "not,a,check,case\n1,2,3,4\n", "time,altitudeMsl_ft\n0.0,1\n0.1,2\n0.1,3\n"])
def test_ltv_verify_an_unreadable_reference_file_exits_2_before_flying(spoil, tmp_path, capsys):
    """An empty tool file, one with no time column, one whose times do not increase: exit 2 naming the file,
    nothing flown or written."""
    import shutil

    from ltv.cli import main

    ref = tmp_path / "ref"
    shutil.copytree(REFERENCE / "Atmos_01_DroppedSphere", ref / "Atmos_01_DroppedSphere")
    bad = ref / "Atmos_01_DroppedSphere" / "Atmos_01_sim_03.csv"
    bad.write_text(spoil)
    out = tmp_path / "out"
    code = main(["verify", "scenarios/verify/nesc_01.yaml", "--reference", str(ref), "--out", str(out),
                 "--plots", str(out / "img"), "--table", str(out / "v.md")])
    err = capsys.readouterr().err
    assert code == 2 and "Atmos_01_sim_03.csv" in err and "Traceback" not in err
    assert not out.exists()


def test_ltv_verify_names_every_case_without_reference_data(tmp_path, capsys):
    import shutil

    from ltv.cli import main

    ref = tmp_path / "ref"
    shutil.copytree(REFERENCE / "Atmos_01_DroppedSphere", ref / "Atmos_01_DroppedSphere")
    code = main(["verify", "scenarios/verify/nesc_01.yaml", "scenarios/verify/nesc_06.yaml",
                 "scenarios/verify/nesc_09.yaml", "--reference", str(ref), "--out", str(tmp_path / "out"),
                 "--plots", "", "--table", ""])
    err = capsys.readouterr().err
    assert code == 2 and "Atmos_06" in err and "Atmos_09" in err and "Atmos_01" not in err
    assert not (tmp_path / "out").exists()


def test_ltv_verify_says_which_signals_pass_as_exceptions(tmp_path, capsys):
    from ltv.cli import main

    code = main(["verify", "scenarios/verify/nesc_10.yaml", "--out", str(tmp_path), "--plots", "", "--table", ""])
    printed = capsys.readouterr().out
    assert code == 0 and "1 of them as measured, explained exceptions" in printed and "Atmos_10 pitch" in printed
