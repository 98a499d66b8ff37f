"""Fault sweep: per flight phase, the largest fault the built-in GNC survives (``ltv fault-sweep``).

For a scenario, a fault kind and one of its numeric parameters (or ``duration_s``),
every value of a list is flown once per phase of the mission, the fault triggered on
entry of that phase (``trigger: {phase: P}``), with the in-process engine (the same
blocks as every engine).  A flight *survives* when it lands (status ``landed``) at
no more than ``SURVIVAL_SPEED_MPS`` (2 m/s) within ``SURVIVAL_ERROR_M`` (0.5 m) of
the target.  Per phase the result is the largest value v such that every value up
to v survived (``largest_survived``) and the first value that did not
(``first_failure``): the values are assumed ordered by severity.

Outputs in the sweep folder: ``sweep.csv`` (one row per flight: phase, value,
status, touchdown speed, landing error, survived), ``sweep.json`` (the table per
phase) and ``sweep.png`` (landing error against the fault size, one line per phase).
"""
from __future__ import annotations

import copy
import csv
import io
import json
import sys
import time
from pathlib import Path
from typing import Sequence

from ltv_assembly.scenario import ScenarioError, validate
from ltv_plant.faults import KINDS, mission_phases

SURVIVAL_SPEED_MPS = 2.0
SURVIVAL_ERROR_M = 0.5
FIELDS = ("phase", "value", "status", "speed_mps", "landing_error_m", "survived", "touchdown_s", "fault_start_s")


def phases_of(cfg: dict) -> list[str]:
    return mission_phases(cfg["mission"]["kind"])


def fault_config(cfg: dict, kind: str, param: str, value: float, phase: str, base: dict | None = None) -> dict:
    """``cfg`` with one more fault: ``base`` (the other parameters) + ``param = value``, triggered on ``phase``."""
    fault = dict(base or {})
    fault.update({"kind": kind, "trigger": {"phase": phase}})
    pdef = KINDS[kind][1].get(param)
    fault[param] = int(round(value)) if pdef is not None and pdef[1] == "int" else value
    raw = {k: copy.deepcopy(v) for k, v in cfg.items() if k not in ("source",)}
    raw["faults"] = list(cfg.get("faults") or []) + [fault]
    out = validate(raw, str(cfg.get("source") or cfg["name"]))
    out["source"] = cfg.get("source")
    return out


def check(cfg: dict, kind: str, param: str, values: Sequence[float], phases: Sequence[str], base: dict) -> None:
    if kind not in KINDS:
        raise ScenarioError(f"--fault: {kind!r} is not a fault kind; allowed: {', '.join(KINDS)}")
    allowed = [n for n, d in KINDS[kind][1].items() if d[1] in ("float", "int", "opt_float")] + ["duration_s"]
    if param not in allowed:
        raise ScenarioError(f"--param: {param!r} is not a numeric parameter of {kind}; allowed: {', '.join(allowed)}")
    if not values:
        raise ScenarioError("--values: no values")
    for p in phases:
        if p not in phases_of(cfg):
            raise ScenarioError(f"--phases: {p!r} is not a phase of this mission; allowed: {', '.join(phases_of(cfg))}")
    for v in (min(values), max(values)):  # the ends name a bad value before anything flies
        fault_config(cfg, kind, param, v, phases[0], base)


def fly_one(cfg: dict) -> dict:
    from ltv_assembly.build import build
    from ltv_engines.inprocess import fly
    from ltv_engines.summary import summarise

    system, rngs = build(cfg)
    res = fly(system, rngs, record_every=10_000)
    return summarise(cfg, system, res, "inprocess", cfg["run"]["seed"], yardstick=False)


def survived(summary: dict) -> bool:
    td = summary.get("touchdown")
    return (summary["status"] == "landed" and td is not None and td["speed_mps"] <= SURVIVAL_SPEED_MPS
            and summary["landing_error_m"] is not None and summary["landing_error_m"] <= SURVIVAL_ERROR_M)


def run_sweep(cfg: dict, out_dir: Path, kind: str, param: str, values: Sequence[float],
              phases: Sequence[str] | None = None, base: dict | None = None, progress: bool = False,
              stop_at_failure: bool = False) -> dict:
    """Fly the sweep (see the module docstring); ``stop_at_failure`` skips, per phase, the values above
    the first one not survived (they are assumed more severe).
    """
    phases = list(phases or phases_of(cfg))
    base = dict(base or {})
    check(cfg, kind, param, values, phases, base)
    values = sorted(values)
    rows = []
    t0 = time.perf_counter()
    n, i = len(values) * len(phases), 0
    for phase in phases:
        for v in values:
            if stop_at_failure and any(r["phase"] == phase and not r["survived"] for r in rows):
                i += 1
                continue
            s = fly_one(fault_config(cfg, kind, param, v, phase, base))
            td = s.get("touchdown") or {}
            f = s["faults"][-1]
            rows.append({"phase": phase, "value": v, "status": s["status"], "speed_mps": td.get("speed_mps"),
                         "landing_error_m": s.get("landing_error_m"), "survived": survived(s),
                         "touchdown_s": td.get("time_s"), "fault_start_s": f.get("start_s")})
            i += 1
            if progress:
                sys.stderr.write(f"\r  {i}/{n} flights  ({phase}, {param} = {v:g}: {s['status']})      ")
                sys.stderr.flush()
    if progress:
        sys.stderr.write("\n")
    table = {}
    for phase in phases:
        pr = [r for r in rows if r["phase"] == phase]
        best, first_fail = None, None
        for r in pr:
            if r["survived"] and first_fail is None:
                best = r["value"]
            elif not r["survived"] and first_fail is None:
                first_fail = r["value"]
        table[phase] = {"largest_survived": best, "first_failure": first_fail,
                        "survived": [r["value"] for r in pr if r["survived"]]}
    result = {"scenario": cfg["name"], "scenario_file": cfg.get("source"), "fault": kind, "param": param,
              "base": base, "values": list(values), "phases": phases, "table": table,
              "criterion": f"landed at <= {SURVIVAL_SPEED_MPS:g} m/s within {SURVIVAL_ERROR_M:g} m of the target",
              "flights": len(rows), "wall_time_s": time.perf_counter() - t0}
    out_dir.mkdir(parents=True, exist_ok=True)
    buf = io.StringIO()
    w = csv.DictWriter(buf, fieldnames=FIELDS)
    w.writeheader()
    for r in rows:
        w.writerow({k: ("" if r[k] is None else r[k]) for k in FIELDS})
    (out_dir / "sweep.csv").write_text(buf.getvalue())
    (out_dir / "sweep.json").write_text(json.dumps(result, indent=2) + "\n")
    from ltv_tools.figures.fault_sweep import plot_fault_sweep

    plot_fault_sweep(out_dir / "sweep.png", result, rows)
    result["rows"] = rows
    return result


def describe(result: dict) -> str:
    lines = [f"{result['scenario']}: {result['fault']}.{result['param']} ({result['criterion']})",
             "| phase | largest survived | first failure |", "|---|---|---|"]
    for phase, row in result["table"].items():
        lines.append(f"| {phase} | {'-' if row['largest_survived'] is None else format(row['largest_survived'], 'g')} "
                     f"| {'-' if row['first_failure'] is None else format(row['first_failure'], 'g')} |")
    return "\n".join(lines)
