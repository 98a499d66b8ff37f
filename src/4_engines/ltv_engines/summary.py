"""The run summary (``summary.json``) and the run folder."""
from __future__ import annotations

import json
import math
import os
import tempfile
from datetime import datetime, timezone
from pathlib import Path

import numpy as np

from ltv_plant.dynamics import IDX

from ltv_assembly.build import System
from .inprocess import HISTORY_FIELDS, FlightResult

STATUSES = ("landed", "crashed", "fuel_exhausted", "timeout", "aborted")


def flight_status(system: System, result: FlightResult) -> str:
    ps = result.plant_state
    if result.aborted:
        return "aborted"
    td = ps.touchdown
    if td is None:
        return "fuel_exhausted" if not math.isnan(ps.fuel_out_time_s) else "timeout"
    if not math.isnan(ps.fuel_out_time_s) and ps.fuel_out_time_s < td.time_s:
        return "fuel_exhausted"
    s = td.state
    speed = math.sqrt(s[IDX["vx"]] ** 2 + s[IDX["vy"]] ** 2 + s[IDX["vz"]] ** 2)
    return "landed" if speed <= system.crash_speed_mps else "crashed"


def landing_error(system: System, x: float, z: float) -> float:
    """Horizontal distance of the touchdown point from the scenario's target (x_d, z_d) [m]."""
    xt, zt = system.mission.target
    return math.hypot(x - xt, z - zt)


def summarise(cfg: dict, system: System, result: FlightResult, engine: str, seed: int) -> dict:
    ps = result.plant_state
    td = ps.touchdown
    touchdown = None
    error = None
    if td is not None:
        s = td.state
        vx, vy, vz = s[IDX["vx"]], s[IDX["vy"]], s[IDX["vz"]]
        touchdown = {
            "time_s": td.time_s,
            "speed_mps": math.sqrt(vx * vx + vy * vy + vz * vz),
            "vertical_speed_mps": vy,
            "horizontal_speed_mps": math.hypot(vx, vz),
            "x_m": s[IDX["x"]],
            "z_m": s[IDX["z"]],
        }
        error = landing_error(system, s[IDX["x"]], s[IDX["z"]])
    veh = system.plant.model.vehicle
    lateral = {}
    if result.history.size:
        from .inprocess import HISTORY_FIELDS

        h = result.history
        lateral = {"max_lateral_deviation_m": float(abs(h[:, HISTORY_FIELDS.index("z")]).max()),
                   "max_lateral_speed_mps": float(abs(h[:, HISTORY_FIELDS.index("vz")]).max())}
    return {**lateral, 
        "scenario": cfg["name"],
        "scenario_file": cfg.get("source"),
        "engine": engine,
        "seed": seed,
        "status": flight_status(system, result),
        "touchdown": touchdown,
        "landing_error_m": error,
        "target": {"x_m": system.mission.target[0], "z_m": system.mission.target[1]},
        "max_accel_mps2": result.max_accel_mps2,
        "fuel_used_kg": veh.mass_initial_kg - ps.x[IDX["mass"]],
        "sim_time_s": result.sim_time_s,
        "wall_time_s": result.wall_time_s,
        "real_time_factor": result.sim_time_s / result.wall_time_s if result.wall_time_s > 0 else None,
        "dispersion": {"cd": system.dispersion.cd, "focus": system.dispersion.focus,
                       "mass": system.dispersion.mass, "inertia": system.dispersion.inertia},
    }


def default_run_dir(scenario_name: str, root: str | Path = "runs") -> Path:
    stamp = datetime.now(timezone.utc).strftime("%Y%m%dT%H%M%S%fZ")
    return Path(root) / f"{scenario_name}-{stamp}"


def write_atomic(path: Path, text: str) -> None:
    """Write through a temporary file and rename, so a reader never sees half a file."""
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix="." + path.name + ".")
    try:
        with os.fdopen(fd, "w") as fh:
            fh.write(text)
        os.replace(tmp, path)
    except BaseException:
        if os.path.exists(tmp):
            os.unlink(tmp)
        raise


def write_outputs(run_dir: Path, summary: dict, result: FlightResult) -> None:
    header = ",".join(HISTORY_FIELDS)
    import io

    buf = io.StringIO()
    np.savetxt(buf, result.history, delimiter=",", header=header, comments="", fmt="%.10g")
    write_atomic(run_dir / "history.csv", buf.getvalue())
    write_atomic(run_dir / "summary.json", json.dumps(summary, indent=2, allow_nan=False) + "\n")
