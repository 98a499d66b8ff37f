"""The body engine: a generic rigid body (:mod:`ltv_plant.rigid_body`) flown alone, in one loop.

A scenario with ``body.enabled: true`` describes a body with no engine, RCS or GNC over the Earth of
its ``earth`` section (docs/model.md, "The Earth and the generic rigid body"); the NESC check cases
(``scenarios/verify/``) are such scenarios.  :func:`body_from_config` builds the block from the
scenario, :func:`fly_body` steps it from t = 0 to ``body.duration_s`` (or until it falls below
altitude 0) and keeps every ``run.record_every``-th step, :func:`write_body_run` writes the run
folder: ``scenario.yaml``, ``history.csv`` (columns :data:`ltv_plant.rigid_body.OUTPUT_FIELDS`),
``history.csv.md`` (their units) and ``summary.json``.
"""
from __future__ import annotations

import io
import json
import math
import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ltv_assembly.build import launch_site
from ltv_assembly.names import Engine
from ltv_plant.jit import interpreted_until_compiled
from ltv_plant.rigid_body import (
    OUTPUT_FIELDS,
    OUTPUT_UNITS,
    ConstantAero,
    InitialConditions,
    RatesFrame,
    RigidBody,
    VelocityFrame,
    Wind,
    inertia_tensor,
)

from .orchestrator import dump_scenario
from .summary import write_atomic


def body_from_config(cfg: dict) -> RigidBody:
    """The rigid body block of a validated scenario (``body``, ``earth`` and ``site`` sections)."""
    b = cfg["body"]
    site = launch_site(cfg)  # ltv_assembly.build: the Earth and the pad, as the LTV plant's
    earth = site.earth
    aero = ConstantAero(b["reference_area_m2"], b["span_m"], b["chord_m"], b["cd"], b["clp"], b["cmq"], b["cnr"])
    wind = Wind(tuple(b["wind_ned_mps"]), b["wind_altitude_m"], tuple(b["wind_shear_ned_per_s"]))
    yaw, pitch, roll = (math.radians(a) for a in b["euler_deg"])
    initial = InitialConditions(math.radians(b["latitude_deg"]), math.radians(b["longitude_deg"]), b["altitude_m"],
                                tuple(b["velocity_ned_mps"]), VelocityFrame(b["velocity_relative_to"]), yaw, pitch,
                                roll, tuple(math.radians(r) for r in b["rates_dps"]),
                                RatesFrame(b["rates_relative_to"]))
    return RigidBody(earth, b["mass_kg"], inertia_tensor(b["inertia_kgm2"], b["inertia_products_kgm2"]), aero, wind,
                     initial, b["step_s"], site)


@dataclass
class BodyFlight:
    """A body's flight: the history (rows of OUTPUT_FIELDS), how it ended, the final state and the wall time."""

    history: np.ndarray
    status: str  # 'completed' (flew the whole duration), 'ground' (fell below altitude 0) or 'diverged'
    final_state: np.ndarray
    wall_time_s: float
    failure: str = ""  # why a 'diverged' flight stopped

    def column(self, name: str) -> np.ndarray:
        return self.history[:, OUTPUT_FIELDS.index(name)]


def fly_body(body: RigidBody, duration_s: float, record_every: int = 1) -> BodyFlight:
    """Step ``body`` from its initial state for ``duration_s`` (a whole number of periods) or until its altitude
    falls below 0 (from at or above it); keep the initial row, every ``record_every``-th step and the last one.

    A step whose state or output is not finite (a spin far too fast for the step, a body flung through a
    planet of a few metres) ends the flight as ``diverged``, its history ending at the last finite step.
    """
    steps = int(round(duration_s / body.period_s))
    alt = OUTPUT_FIELDS.index("altitude_m")
    wall0 = time.perf_counter()
    failure = ""
    with interpreted_until_compiled():  # the RK4 stages: same bits, no compiler to load for a body alone
        s = body.initial_state()
        out = body.output(0.0, s)
        rows = [out]
        status = "completed"
        with np.errstate(all="ignore"):  # a diverging state is caught below, by value
            for k in range(steps):
                before = out[alt]
                t = k * body.period_s
                try:
                    s_next, out_next = body.step(t, s)
                    finite = bool(np.all(np.isfinite(s_next)) and np.all(np.isfinite(out_next)))
                except (ArithmeticError, ValueError) as exc:  # e.g. a square root of a negative rounding error
                    finite, exc_text = False, f" ({exc})"
                else:
                    exc_text = ""
                if not finite:
                    status = "diverged"
                    failure = (f"the state is not finite after the step from t = {t:.6g} s{exc_text}: the body "
                               f"diverged (body.step_s = {body.period_s:g} s too long for its motion?)")
                    if rows[-1] is not out:
                        rows.append(out)
                    break
                s, out = s_next, out_next
                ground = out[alt] < 0.0 <= before
                if (k + 1) % record_every == 0 or k == steps - 1 or ground:
                    rows.append(out)
                if ground:
                    status = "ground"
                    break
    return BodyFlight(np.array(rows, dtype=float), status, s, time.perf_counter() - wall0, failure)


def history_sidecar() -> str:
    """The text of a body run's ``history.csv.md``: unit, frame and meaning of each column."""
    lines = ["# history.csv: columns (generic rigid body)", "",
             "One row per recorded step.  Frames: NED = local north, east, down (down along the ellipsoid normal);",
             "ECI = the inertial frame of the integration (the Earth-fixed frame at t = 0); `ltv_local` = the launch",
             "frame of the scenario's site (Y up, X along the azimuth, Z to the right); body = forward, right, down",
             "(docs/model.md, \"The Earth and the generic rigid body\").", "",
             "| column | unit | frame | meaning |", "|---|---|---|---|"]
    for name in OUTPUT_FIELDS:
        unit, frame, doc = OUTPUT_UNITS[name]
        lines.append(f"| {name} | {unit} | {frame} | {doc} |")
    return "\n".join(lines) + "\n"


def summary_of(cfg: dict, flight: BodyFlight) -> dict:
    last = dict(zip(OUTPUT_FIELDS, (float(v) for v in flight.history[-1])))
    summary = {"scenario": cfg["name"], "scenario_file": cfg.get("source"), "engine": Engine.BODY,
               "status": flight.status, "earth": cfg["earth"]["model"], "sim_time_s": last["t"],
               "wall_time_s": flight.wall_time_s,
               "final": {k: last[k] for k in ("latitude_deg", "longitude_deg", "altitude_m", "v_north", "v_east",
                                              "v_down", "true_airspeed")}}
    if flight.failure:
        summary["failure"] = flight.failure
    return summary


def write_body_run(run_dir: Path, cfg: dict, flight: BodyFlight) -> dict:
    """The run folder of a body flight: scenario.yaml, history.csv, history.csv.md, summary.json (returned)."""
    run_dir = Path(run_dir)
    run_dir.mkdir(parents=True, exist_ok=True)
    dump_scenario(cfg, run_dir / "scenario.yaml")
    buf = io.StringIO()
    np.savetxt(buf, flight.history, delimiter=",", header=",".join(OUTPUT_FIELDS), comments="", fmt="%.17g")
    write_atomic(run_dir / "history.csv", buf.getvalue())
    write_atomic(run_dir / "history.csv.md", history_sidecar())
    summary = summary_of(cfg, flight)
    write_atomic(run_dir / "summary.json", json.dumps(summary, indent=2, allow_nan=False) + "\n")
    return summary
