"""The members of a campaign: their seeds, the arguments and configuration of a campaign, a member's row.

Member ``i`` of the campaign seeded ``S`` flies with the seed ``member_seed(S, i) = S * 1_000_000 + i``
(so ``runs`` <= 1e6 and S <= 9_223_372_036_853, keeping the seed below 2**63).  That seed gives
the member its own random streams (:func:`ltv_assembly.build.generators`: dispersion, sensors,
wind), so member i is reproducible alone, by any engine: ``ltv run SCENARIO --seed SEED --disperse
--set sensors.enabled=true`` flies it, and ``ltv mc ... --only i`` re-flies it through the ROS graph.
The uncertain parameters are drawn by :meth:`ltv_assembly.build.Dispersion.draw` from the scenario's
``dispersion`` section (normal, 1 sigma: Cd 5 %, x_F 5 %, mass 2 %, inertia 2 %), constant during
the flight; the sensor noise of section 6.3 is on (:func:`campaign_config`).

:func:`fly_chunk` flies consecutive members in the batch or the in-process engine (in whichever
process or worker it runs) and returns each member's row (:data:`ROW_FIELDS`) and decimated
trajectory; :func:`fly_member_ros` flies one member through the ROS node graph.
"""
from __future__ import annotations

import copy
import json
import os
from pathlib import Path
from typing import Callable, Sequence

import numpy as np

from ltv_assembly.names import CAMPAIGN_ENGINES, Engine, GncSource, RunMode
from ltv_assembly.scenario import ScenarioError
from ltv_plant.jit import MEMBER_THREADS_ENV

from .progress import dask_worker_progress

SEED_STRIDE = 1_000_000
MAX_RUNS = SEED_STRIDE
MAX_CAMPAIGN_SEED = (2 ** 63 - 1 - (SEED_STRIDE - 1)) // SEED_STRIDE
TRAJECTORY_EVERY = 10  # ticks between trajectory samples (0.2 s at 50 Hz)
BEAM_MEMBERS = 500  # trajectories kept (trajectories.npz, the beam figures): the first 500 members

ROW_FIELDS = (
    "member", "seed", "status", "T_s", "V_mps", "X_m", "Z_m", "landing_error_m", "max_accel_mps2",
    "vertical_speed_mps", "horizontal_speed_mps", "fuel_used_kg", "sim_time_s",
    "disp_cd", "disp_focus", "disp_mass", "disp_inertia", "faults",
    "descent_propellant_kg", "optimal_descent_propellant_kg", "descent_propellant_ratio",
)
"""Columns of ``members.csv``: T, V, X, Z are the touchdown time, speed, x and z (empty when no touchdown);
the last three are the descent yardstick of the run summary (:mod:`ltv_gnc.yardstick`; empty where null)."""
YARDSTICK_FIELDS = ROW_FIELDS[-3:]


class CampaignError(ScenarioError):
    """Bad campaign arguments (exit code 2, nothing written)."""


# ----------------------------------------------------------------------------- seeds and configuration

def member_seed(campaign_seed: int, member: int) -> int:
    """The seed of member ``member`` of the campaign seeded ``campaign_seed``: S * 1_000_000 + i."""
    return campaign_seed * SEED_STRIDE + member


def check_arguments(runs: int, seed: int, workers: int | None = None, batch_size: int | None = None,
                    only: int | None = None, engine: str = Engine.BATCH) -> None:
    """Raise :class:`CampaignError` (a ScenarioError: exit 2) on a bad campaign argument."""
    if isinstance(runs, bool) or not isinstance(runs, int) or runs < 1:
        raise CampaignError(f"--runs: {runs!r} is not allowed; expected a whole number from 1 to {MAX_RUNS}")
    if runs > MAX_RUNS:
        raise CampaignError(f"--runs: {runs} is out of range; allowed 1 to {MAX_RUNS} (member seeds S*{SEED_STRIDE}+i)")
    if isinstance(seed, bool) or not isinstance(seed, int) or not 0 <= seed <= MAX_CAMPAIGN_SEED:
        raise CampaignError(f"--seed: {seed!r} is out of range; allowed 0 to {MAX_CAMPAIGN_SEED} "
                            f"(member seeds S*{SEED_STRIDE}+i must stay below 2**63)")
    if workers is not None and (isinstance(workers, bool) or not isinstance(workers, int) or not 1 <= workers <= 256):
        raise CampaignError(f"--workers: {workers!r} is not allowed; expected a whole number from 1 to 256")
    if batch_size is not None and (isinstance(batch_size, bool) or not isinstance(batch_size, int) or batch_size < 1):
        raise CampaignError(f"--batch-size: {batch_size!r} is not allowed; expected a whole number >= 1")
    if only is not None and (isinstance(only, bool) or not isinstance(only, int) or not 0 <= only < runs):
        raise CampaignError(f"--only: member {only!r} is out of range; the campaign has members 0 to {runs - 1} "
                            f"(--runs {runs})")
    if engine not in CAMPAIGN_ENGINES:
        raise CampaignError(f"--engine: {engine!r}; expected one of {', '.join(CAMPAIGN_ENGINES)}")


def campaign_config(cfg: dict) -> dict:
    """The scenario as a campaign flies it: sensor noise of section 6.3 on."""
    c = copy.deepcopy(cfg)
    c["sensors"]["enabled"] = True
    return c


def _row(cfg: dict, system, result, seed: int, member: int, engine: str, yardstick: bool = False) -> dict:
    from ltv_engines.summary import summarise

    s = summarise(cfg, system, result, engine, seed, yardstick=yardstick)
    return _row_from_summary(s, member)


def _row_from_summary(s: dict, member: int) -> dict:
    td = s.get("touchdown") or s.get("impact") or {}  # a crashed member's row keeps its impact
    d = s.get("dispersion") or {}

    def num(v):
        return None if v is None else float(v)

    return {
        "member": member, "seed": int(s["seed"]), "status": s["status"],
        "T_s": num(td.get("time_s")), "V_mps": num(td.get("speed_mps")), "X_m": num(td.get("x_m")),
        "Z_m": num(td.get("z_m")), "landing_error_m": num(s.get("landing_error_m")),
        "max_accel_mps2": num(s.get("max_accel_mps2")), "vertical_speed_mps": num(td.get("vertical_speed_mps")),
        "horizontal_speed_mps": num(td.get("horizontal_speed_mps")), "fuel_used_kg": num(s.get("fuel_used_kg")),
        "sim_time_s": num(s.get("sim_time_s")),
        "disp_cd": num(d.get("cd")), "disp_focus": num(d.get("focus")), "disp_mass": num(d.get("mass")),
        "disp_inertia": num(d.get("inertia")),
        **({"faults": fault_cell(s["faults"])} if s.get("faults") else {}),  # only members with faults
        **({k: num(s[k]) for k in YARDSTICK_FIELDS} if "descent_propellant_ratio" in s else {}),  # with the yardstick
    }


def fault_cell(faults: list) -> str:
    """The members.csv cell of a member's faults: ``kind(size)@trigger+start`` joined by ``;``."""
    from ltv_plant.faults import KINDS

    parts = []
    for f in faults:
        size_key = KINDS[f["kind"]][2]
        size = f.get(size_key) if size_key else None
        trig = ",".join(f"{k}={v}" for k, v in f["trigger"].items())
        start = f.get("start_s")
        parts.append(f"{f['kind']}({'' if size is None else size})@{trig}"
                     + (f"+{start:g}s" if start is not None else "(never)"))
    return ";".join(parts)


def _error_row(row: dict, message: str) -> dict:
    """A member whose numbers stopped being finite (the scalar engine raises): status 'error', no touchdown."""
    out = dict(row)
    out["status"] = "error"
    for k in ("T_s", "V_mps", "X_m", "Z_m", "landing_error_m", "vertical_speed_mps", "horizontal_speed_mps",
              "max_accel_mps2", "fuel_used_kg", "sim_time_s"):
        out[k] = None
    for k in YARDSTICK_FIELDS:
        if k in out:
            out[k] = None
    return out


def fly_chunk(cfg: dict, campaign_seed: int, members: Sequence[int], engine: str = Engine.BATCH,
              trajectory_every: int = TRAJECTORY_EVERY, progress: Callable | None = None,
              chunk_id: int = 0, yardstick: bool = False) -> list[tuple[dict, np.ndarray]]:
    """Fly ``members`` of the campaign (``cfg`` already a campaign configuration); return (row, trajectory) each.

    ``yardstick``: the rows have the descent yardstick's columns (:data:`YARDSTICK_FIELDS`: one convex
    solve per member, :func:`ltv_engines.summary.descent_figures`); without, they are left out.

    ``progress(chunk_id, t_sim)`` is called now and then.  Inside a Dask worker, progress
    is published on the ``ltv-mc-progress`` topic instead when ``progress`` is None.
    """
    from ltv_assembly.build import build
    from ltv_engines.batch import build_members, fly_batch
    from ltv_engines.inprocess import HISTORY_FIELDS, fly

    threads = None
    if progress is None:
        progress = dask_worker_progress()
        if progress is not None and MEMBER_THREADS_ENV not in os.environ:
            threads = 1  # a Dask worker: its processes and threads share the machine's cores already
    seeds = [member_seed(campaign_seed, i) for i in members]
    out = []
    if engine == Engine.BATCH:
        systems, rngs = build_members(cfg, seeds, disperse=True)
        cb = None if progress is None else (lambda t, active, total: progress(chunk_id, t))
        results = fly_batch(systems, rngs, trajectory_every=trajectory_every, progress=cb,
                            trajectories=[i < BEAM_MEMBERS for i in members], threads=threads)  # the only ones kept
        for sys_, res, seed, i in zip(systems, results, seeds, members):
            row = _row(cfg, sys_, res.flight_result(), seed, i, Engine.BATCH, yardstick)
            if res.error:
                row = _error_row(row, res.error)
            out.append((row, res.trajectory.astype(np.float32)))
    elif engine == Engine.INPROCESS:
        cols = [HISTORY_FIELDS.index(n) for n in ("t", "x", "y", "z")]
        for seed, i in zip(seeds, members):
            system, rngs = build(cfg, seed, disperse=True)
            cb = None if progress is None else (lambda t, x, phase, wall: progress(chunk_id, t))
            try:
                res = fly(system, rngs, progress=cb, record_every=trajectory_every)
            except (ArithmeticError, ValueError) as exc:  # a diverged flight: report it, fly the others on
                row = _error_row(_row_from_summary({"seed": seed, "status": "error", "dispersion": {
                    "cd": system.dispersion.cd, "focus": system.dispersion.focus, "mass": system.dispersion.mass,
                    "inertia": system.dispersion.inertia}}, i), str(exc))
                out.append((row, np.zeros((0, 4), np.float32)))
                continue
            out.append((_row(cfg, system, res, seed, i, Engine.INPROCESS, yardstick),
                        res.history[:, cols].astype(np.float32)))
    else:
        raise ValueError(f"fly_chunk: engine {engine!r} (the ros engine runs in the campaign process)")
    return out


def fly_member_ros(cfg: dict, campaign_seed: int, member: int, run_dir: Path, progress=None) -> tuple[dict, dict]:
    """Fly one member through the ROS node graph (``run_graph``, disperse=True); return (row, summary)."""
    from ltv_engines.orchestrator import run_graph
    from ltv_engines.ros_engine import summarise_graph
    from ltv_engines.summary import write_atomic

    seed = member_seed(campaign_seed, member)
    graph = run_graph(cfg, run_dir, seed, disperse=True, progress=progress)
    summary = summarise_graph(cfg, seed, graph, RunMode.LOCKSTEP, GncSource.BUILTIN, True)
    summary["campaign"] = {"seed": campaign_seed, "member": member, "seed_rule": SEED_RULE}
    write_atomic(run_dir / "summary.json", json.dumps(summary, indent=2, default=str) + "\n")
    return _row_from_summary(summary, member), summary


SEED_RULE = f"member i flies with seed = S * {SEED_STRIDE} + i (ltv_tools.campaigns.member_seed)"
