"""Flight envelopes (paper section 6.1, Figures 26-27): maximum altitude and maximum distance.

Procedure (the paper does not give one; this is ours):

* Scenario 1 (vertical): for each speed V of the sweep, the maximum altitude H_max(V)
  is the largest y_d for which the vertical mission (ascent at V, descent at -V,
  braking to 1 m/s below y_f) *lands within the limits of 6.1*: the propellant lasts
  to touchdown, the largest acceleration of the flight is at most a_max = 30 m/s^2,
  and the touchdown speed is at most V_final_max = 2 m/s.
* Scenario 2 (horizontal): for each (V, H) of the sweep, the maximum distance
  D_max(V, H) is the largest x_d for which the horizontal mission (ascent to H,
  horizontal flight at V to x_d, stop, descent, braking) lands within the same limits.
* The search is a parallel k-section search on y_d (resp. x_d): round 1 flies K
  candidates spread over [lower, upper] for every sweep point at once (one batch of
  the batch engine); each next round flies K candidates inside the bracket
  (highest feasible, lowest infeasible) left by the previous one.  After R rounds the
  bracket is (upper - lower) / (K - 1) / (K + 1)^(R - 1) wide; the reported maximum is
  the highest feasible candidate (a lower bound, within the bracket of the true one).
  The bracket is (highest feasible, lowest infeasible above it): a band of infeasible
  values below the highest feasible one does not cap the maximum (it is reported as
  ``low_value_violations``).
  If no candidate above the highest feasible one was infeasible, the upper bound is
  raised (x1.6, at most the schema's limit) and the round repeated.  Feasibility is
  assumed monotone in y_d / x_d above the bracket (more altitude or distance needs
  more propellant).
* The limiting constraint of a sweep point is the one violated by the lowest
  infeasible candidate (several may be violated at once: all are listed).
* Braking altitude y_f (not given by the paper; the point where the final V_y4 descent
  begins).  The capability guidance (``mission.guidance: capability``, ltv_gnc/guidance.py)
  plans the braking itself: from the descent speed, the thrust available at the GNC's mass
  estimate and the throttle lag, so that V_y4 is reached at y_f; the scenario's y_f can
  therefore be kept for every V: that is the default (``--braking fixed``, y_f = the
  scenario's ``mission.braking_altitude_m``, 2 m in case1.yaml, 13 m in case2.yaml).  In paper
  mode (``mission.guidance: paper``, the law as printed with raw V_yd steps) the braking is a
  step at y_f, and a fixed y_f tuned for 10 m/s is too short for higher speeds; the other rules
  raise it: ``scaled`` max(y_f0, 13 m (V / 10 m/s)^2) (the original case 1 braking, 13 m for
  10 m/s, at the same mean deceleration of about 3.8 m/s^2) and ``decel:A``
  max(y_f0, (V^2 - 1) / (2 A)).  ``--braking best`` flies every point with ``BEST_RULES``
  and keeps the rule that reaches furthest (the envelope is a property of the vehicle;
  the braking altitude a free mission parameter).  A higher y_f always costs propellant
  (a longer V_y4 descent), so with the capability guidance ``fixed`` is the best rule.
* The acceleration limit is checked on the flight's largest kinematic acceleration
  |dV/dt| (``max_accel_mps2`` of the run summary, :mod:`ltv_engines.inprocess`), not on the
  specific force an accelerometer would read (|dV/dt - g|); the paper does not say
  which it means.
* Everything else is the scenario's (gains, actuators, reference shaping, no noise,
  no dispersion: the nominal vehicle).
"""
from __future__ import annotations

import copy
import csv
import io
import json
import math
import sys
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Sequence

import numpy as np

from ltv_assembly.scenario import SCHEMA, ScenarioError, validate
from ltv_plant.mission import MissionKind

A_MAX_MPS2 = 30.0
V_FINAL_MAX_MPS = 2.0
BRAKING_REF_ALTITUDE_M = 13.0
BRAKING_REF_SPEED_MPS = 10.0
PAPER = {"altitude": {"peak_m": 2400.0, "speed_mps": 21.0},
         "distance": {"peak_m": 3520.0, "speed_mps": 15.0, "altitude_m": 100.0}}
CONSTRAINTS = ("fuel", "a_max", "V_final", "other")
BEST_RULES = ("fixed", "decel:20", "scaled")
"""``--braking best``: the braking-altitude rules tried at every point; the point keeps the one reaching furthest."""


class EnvelopeError(ScenarioError):
    """Bad envelope arguments (exit 2)."""


def braking_altitude(speed: float, rule: str = "fixed", base_m: float = BRAKING_REF_ALTITUDE_M) -> float:
    """y_f for the speed V: ``fixed`` y_f0 (the scenario's), ``scaled`` max(y_f0, 13 m (V/10)^2),
    ``decel:A`` max(y_f0, (V^2 - 1) / (2 A)) (a braking at the mean deceleration A [m/s^2]).
    """
    if rule == "fixed":
        return base_m
    if rule.startswith("decel:"):
        a = float(rule.split(":", 1)[1])
        return max(base_m, (speed * speed - 1.0) / (2.0 * a))
    return max(base_m, BRAKING_REF_ALTITUDE_M * (speed / BRAKING_REF_SPEED_MPS) ** 2)


def violations(summary: dict) -> list[str]:
    """The 6.1 limits a flight broke (empty: feasible)."""
    out = []
    st = summary["status"]
    if st == "fuel_exhausted":
        out.append("fuel")
    td = summary.get("touchdown") or summary.get("impact")
    if st == "crashed" or (td is not None and td["speed_mps"] > V_FINAL_MAX_MPS and st != "fuel_exhausted"):
        out.append("V_final")
    acc = summary.get("max_accel_mps2")
    if acc is None or not math.isfinite(acc) or acc > A_MAX_MPS2:
        out.append("a_max")
    if st not in ("landed", "crashed", "fuel_exhausted"):
        out.append("other")
    return out


@dataclass
class Point:
    """One sweep point: its fixed parameters and its search bracket."""

    speed: float
    altitude: float | None  # H of scenario 2 (None for scenario 1)
    lower: float
    upper: float
    rule: str = "fixed"  # braking-altitude rule of this point
    yf0: float = BRAKING_REF_ALTITUDE_M  # the scenario's braking altitude

    @property
    def braking_altitude_m(self) -> float:
        return braking_altitude(self.speed, self.rule, self.yf0)
    tested: list = field(default_factory=list)  # (value, violations, summary)
    best: float | None = None  # highest feasible value below every infeasible one
    best_summary: dict | None = None
    bad: float | None = None  # lowest infeasible value
    bad_violations: list = field(default_factory=list)
    low_violations: list = field(default_factory=list)  # limits broken below the lowest feasible value

    @property
    def flights(self) -> int:
        return len(self.tested)

    def update(self) -> None:
        """Best / bad from everything flown: best = the highest feasible value, bad = the lowest
        infeasible value above it.  Infeasible values below best -- e.g. with a short braking
        altitude, flights of medium height where the still heavy vehicle reaches full speed and
        cannot brake in time, while longer flights (lighter at the end) can -- do not cap the
        maximum; the limits they broke are kept in ``low_violations``.
        """
        ok = [(v, s) for v, viol, s in self.tested if not viol]
        infeasible = [(v, viol) for v, viol, _ in self.tested if viol]
        if not ok:
            self.best, self.best_summary = None, None
            self.bad, self.bad_violations = min(infeasible, key=lambda a: a[0]) if infeasible else (None, [])
            self.low_violations = []
            return
        self.best, self.best_summary = max(ok, key=lambda a: a[0])
        above = [(v, viol) for v, viol in infeasible if v > self.best]
        self.bad, self.bad_violations = min(above, key=lambda a: a[0]) if above else (None, [])
        self.low_violations = sorted({c for v, viol in infeasible if v < self.best for c in viol})

    @property
    def bracket(self) -> tuple[float, float]:
        lo = self.best if self.best is not None else self.lower
        hi = self.bad if self.bad is not None else self.upper
        return lo, hi


def _config(cfg: dict, kind: str, point: Point, value: float) -> dict:
    c = copy.deepcopy(cfg)
    m = c["mission"]
    m["speed_mps"] = point.speed
    m["braking_altitude_m"] = point.braking_altitude_m
    if kind == "altitude":
        m["altitude_m"] = value
    else:
        m["altitude_m"] = point.altitude
        m["distance_m"] = value
    c["sensors"]["enabled"] = False
    c["run"]["timeout_s"] = 3000.0
    c["run"]["crash_speed_mps"] = V_FINAL_MAX_MPS
    raw = {k: v for k, v in c.items() if k in SCHEMA}
    out = validate(raw, cfg.get("source") or cfg["name"])
    out["name"] = cfg["name"]
    return out


def fly_configs(configs: Sequence[dict], workers: int = 1, batch_size: int | None = None, client=None,
                progress=None) -> list[dict]:
    """Fly each configuration (nominal, seed 0) with the batch engine; return their run summaries.

    The configurations are split into ``workers`` chunks (at most ``batch_size`` each, default 256),
    flown in this process or, with a Dask ``client``, on its workers.  ``progress(t, active, total)``
    (in this process only) is the batch engine's callback, every 250 ticks.
    """
    if batch_size is None:
        batch_size = max(1, min(256, math.ceil(len(configs) / max(1, workers))))
    chunks = [list(range(a, min(a + batch_size, len(configs)))) for a in range(0, len(configs), batch_size)]
    if client is None:
        out = []
        for ch in chunks:
            out.extend(_fly_chunk([configs[i] for i in ch], progress))
        return out
    futures = [client.submit(_fly_chunk, [configs[i] for i in ch], pure=False) for ch in chunks]
    out = []
    for f in futures:
        out.extend(f.result())
    return out


def _fly_chunk(configs: Sequence[dict], progress=None) -> list[dict]:
    from ltv_engines.batch import build_members, fly_batch
    from ltv_engines.summary import summarise

    systems, rngs = build_members(configs[0], [0] * len(configs), disperse=False, configs=configs)
    results = fly_batch(systems, rngs, progress=progress, trajectories=[False] * len(systems))
    out = []
    for c, s, r in zip(configs, systems, results):
        summ = summarise(c, s, r.flight_result(), "batch", 0, yardstick=False)
        if r.error:
            summ["status"] = "error"
            summ["error"] = r.error
        out.append(summ)
    return out


def search(cfg: dict, kind: str, points: list[Point], candidates: int = 8, rounds: int = 3,
           workers: int = 1, client=None, progress: bool = True,
           upper_limit: float | None = None, log: list | None = None) -> list[Point]:
    """The k-section search of the module docstring on every point at once."""
    limit = upper_limit or (SCHEMA["mission"]["altitude_m"].hi if kind == "altitude"
                            else SCHEMA["mission"]["distance_m"].hi)
    meter = _Progress(kind, rounds, enabled=progress)
    r = 0
    extra = 0
    while r < rounds:
        jobs: list[tuple[Point, float]] = []
        for p in points:
            if r > 0 and p.best is None:
                continue  # infeasible at the lowest value: nothing to refine
            if r == 0 and p.tested and p.bad is not None:
                continue  # a repeated round 1 only for the points whose upper bound was raised
            lo, hi = p.bracket
            if r == 0:
                vals = np.linspace(lo, hi, candidates)
            else:
                vals = np.linspace(lo, hi, candidates + 2)[1:-1]
            jobs += [(p, float(v)) for v in vals]
        if not jobs:
            break
        # flights left after this round (an upper bound: rounds after the first fly only the points
        # with a feasible value, and only until the bracket stops moving)
        later = (rounds - r - 1) * candidates * (len(points) if r == 0 else sum(p.best is not None for p in points))
        meter.round_start(r + 1, len(jobs), later)
        configs = [_config(cfg, kind, p, v) for p, v in jobs]
        summaries = fly_configs(configs, workers, client=client, progress=meter.in_flight)
        meter.round_done(len(jobs))
        for (p, v), s in zip(jobs, summaries):
            viol = violations(s)
            if log is not None:
                log.append({"speed_mps": p.speed, "altitude_m": p.altitude, "value_m": v,
                            "braking_rule": p.rule, "braking_altitude_m": p.braking_altitude_m,
                            "status": s["status"],
                            "feasible": not viol, "violations": "+".join(viol),
                            "T_s": (s.get("touchdown") or s.get("impact") or {}).get("time_s"),
                            "V_mps": (s.get("touchdown") or s.get("impact") or {}).get("speed_mps"),
                            "max_accel_mps2": s.get("max_accel_mps2"), "fuel_used_kg": s.get("fuel_used_kg")})
        redo = False
        for (p, v), s_ in zip(jobs, summaries):
            p.tested.append((v, violations(s_), s_))
        for p in points:
            p.update()
            if p.bad is None and p.best is not None and p.upper < limit and extra < 6:
                p.lower, p.upper = p.best, min(limit, p.upper * 1.6)  # everything flew: raise the upper bound
                redo = True
        if redo and r == 0:
            extra += 1
            continue  # repeat round 1 on the raised bounds
        r += 1
    meter.close()
    return points


class _Progress:
    """The envelope's progress on stderr: the round, the flights of the round still in the air and
    the simulated time they reached, the elapsed time and, once a round is complete, an ETA from
    the wall time per flight measured so far (round 1 flies the longest flights, up to the upper
    bound of every bracket, so the ETA it gives is pessimistic).  On a terminal one line redrawn
    with a carriage return; otherwise one line per round.
    """

    def __init__(self, kind: str, rounds: int, enabled: bool = True, stream=None):
        self.stream = stream or sys.stderr
        self.enabled = enabled
        try:
            self.tty = bool(self.stream.isatty())
        except (AttributeError, ValueError):
            self.tty = False
        self.kind, self.rounds = kind, rounds
        self.t0 = time.perf_counter()
        self.flown = 0  # flights completed in earlier rounds
        self.flown_wall = 0.0
        self.round = 0
        self.jobs = 0
        self.later = 0
        self.round_t0 = self.t0
        self._last = 0.0

    def eta_s(self, left_in_round: int) -> float | None:
        if self.flown == 0:
            return None
        return self.flown_wall / self.flown * (left_in_round + self.later)

    def line(self, in_air: str, left_in_round: int) -> str:
        elapsed = time.perf_counter() - self.t0
        eta = self.eta_s(left_in_round)
        eta_text = f", ETA {eta:.0f} s" if eta is not None else ", ETA after round 1"
        return (f"  envelope {self.kind}: round {self.round}/{self.rounds}, {self.jobs} flights{in_air}, "
                f"elapsed {elapsed:.0f} s{eta_text}")

    def round_start(self, number: int, jobs: int, later: int) -> None:
        self.round, self.jobs, self.later = number, jobs, later
        self.round_t0 = time.perf_counter()
        if self.enabled and self.tty:
            self._write(self.line("", jobs))

    def in_flight(self, t_s: float, active: int, total: int) -> None:
        """fly_batch's callback (every 250 ticks of a batch)."""
        if not (self.enabled and self.tty) or time.perf_counter() - self._last < 0.25:
            return
        self._last = time.perf_counter()
        self._write(self.line(f" ({active} of {total} in the air at t = {t_s:.0f} s)", self.jobs))

    def round_done(self, jobs: int) -> None:
        self.flown += jobs
        self.flown_wall += time.perf_counter() - self.round_t0
        if self.enabled:
            text = self.line(" flown", 0)
            if self.tty:
                self._write(text)
            else:
                self.stream.write(text + "\n")
                self.stream.flush()

    def _write(self, text: str) -> None:
        self.stream.write("\r" + text + "   ")
        self.stream.flush()

    def close(self) -> None:
        if self.enabled and self.tty:
            self.stream.write("\n")
            self.stream.flush()


MAX_POINTS = 200
"""At most this many V (or H) values in one envelope."""


def parse_list(text: str, what: str) -> list[float]:
    """'5,10,15' or 'start:stop:step' (stop included)."""
    shown = repr(text) if len(text) <= 60 else repr(text[:57]) + "..."
    try:
        if len(text) > 10_000:
            raise ValueError
        if ":" in text:
            a, b, c = (float(x) for x in text.split(":"))
            if not all(map(math.isfinite, (a, b, c))) or c <= 0 or b < a:
                raise ValueError
            n = int(math.floor((b - a) / c + 1e-9)) + 1
            if n > MAX_POINTS:
                raise EnvelopeError(f"--{what}: {shown} gives {n} values; at most {MAX_POINTS}")
            return [round(a + i * c, 9) for i in range(n)]
        values = [float(x) for x in text.split(",") if x.strip()]
        if not all(map(math.isfinite, values)) or len(values) > MAX_POINTS:
            raise ValueError
        return values
    except (ValueError, OverflowError):
        raise EnvelopeError(f"--{what}: {shown} is not a list (5,10,15) or a range start:stop:step "
                            f"of finite numbers (at most {MAX_POINTS} values)") from None


def run_envelope(cfg: dict, out_dir: Path, speeds: Sequence[float], altitudes: Sequence[float] | None = None,
                 candidates: int = 8, rounds: int = 3, braking_rule: str = "fixed", workers: int = 1,
                 scheduler: str | None = None, progress: bool = True, lower: float | None = None,
                 upper: float | None = None) -> dict:
    """Sweep, write the folder (CSV, PNG, envelope.json) and return the result dict."""
    kind = "altitude" if cfg["mission"]["kind"] == MissionKind.VERTICAL else "distance"
    _check(cfg, kind, speeds, altitudes, candidates, rounds, workers, braking_rule)
    client = cluster = None
    if scheduler or workers > 1:
        from .campaigns.executors import connect

        client, cluster = connect(scheduler, workers)
    rules = BEST_RULES if braking_rule == "best" else (braking_rule,)
    yf0 = cfg["mission"]["braking_altitude_m"]
    points = []
    for rule in rules:
        for v in speeds:
            if kind == "altitude":
                yf = braking_altitude(v, rule, yf0)
                lo = lower if lower is not None else max(2.0 * yf + 10.0, 30.0)
                hi = upper if upper is not None else min(5000.0, max(lo * 2, 120.0 * v))
                points.append(Point(v, None, lo, hi, rule, yf0))
            else:
                for h in altitudes:
                    lo = lower if lower is not None else 50.0
                    hi = upper if upper is not None else min(10000.0, max(lo * 2, 300.0 * v))
                    points.append(Point(v, h, lo, hi, rule, yf0))
    log: list[dict] = []
    t0 = time.perf_counter()
    try:
        search(cfg, kind, points, candidates, rounds, workers, client, progress, log=log)
    finally:
        if client is not None:
            client.close()
        if cluster is not None:
            cluster.close()
    wall = time.perf_counter() - t0
    result = _result(cfg, kind, points, braking_rule, candidates, rounds, wall)
    _write(out_dir, cfg, kind, result, log)
    return result


def _check(cfg, kind, speeds, altitudes, candidates, rounds, workers, braking_rule):
    if not speeds:
        raise EnvelopeError("--speeds: at least one speed")
    vlo, vhi = SCHEMA["mission"]["speed_mps"].lo, SCHEMA["mission"]["speed_mps"].hi
    for v in speeds:
        if not vlo <= v <= vhi:
            raise EnvelopeError(f"--speeds: {v:g} m/s is out of range; allowed {vlo:g} to {vhi:g} m/s")
    if kind == "distance":
        if not altitudes:
            raise EnvelopeError("--altitudes: the horizontal envelope needs at least one altitude H")
        for h in altitudes:
            if not 5.0 <= h <= 5000.0:
                raise EnvelopeError(f"--altitudes: {h:g} m is out of range; allowed 5 to 5000 m")
    if not 2 <= candidates <= 256 or not 1 <= rounds <= 20:
        raise EnvelopeError(f"--candidates must be 2 to 256 (got {candidates}) and --rounds 1 to 20 (got {rounds})")
    if not 1 <= workers <= 256:
        raise EnvelopeError(f"--workers: {workers} is not allowed; expected a whole number from 1 to 256")
    if len(braking_rule) > 40:
        raise EnvelopeError(f"--braking: {braking_rule[:40]!r}...: expected 'best', 'scaled', 'fixed' or 'decel:A'")
    ok = braking_rule in ("scaled", "fixed", "best")
    if braking_rule.startswith("decel:"):
        try:
            a = float(braking_rule.split(":", 1)[1])
            ok = math.isfinite(a) and 0.0 < a <= 1000.0
        except ValueError:
            ok = False
    if not ok:
        raise EnvelopeError(f"--braking: {braking_rule!r}; expected 'best', 'scaled', 'fixed' or 'decel:A' "
                            "(A > 0 m/s^2)")


def _result(cfg, kind, points, braking_rule, candidates, rounds, wall) -> dict:
    rows = []
    groups: dict = {}
    for p in points:
        groups.setdefault((p.speed, p.altitude), []).append(p)
    chosen = []
    for key, ps in groups.items():  # the braking rule that reaches furthest (ties: the first rule)
        best = max(ps, key=lambda q: -1.0 if q.best is None else q.best)
        chosen.append((best, {q.rule: q.best for q in ps}))
    for p, per_rule in chosen:
        s = p.best_summary or {}
        td = s.get("touchdown") or s.get("impact") or {}
        limiting = "+".join(p.bad_violations) if p.bad is not None else "none found (upper bound of the search)"
        if p.best is None and p.bad is not None:
            limiting = "+".join(p.bad_violations) + " (at every value tried)"
        rows.append({"speed_mps": p.speed, "altitude_m": p.altitude, "braking_rule": p.rule,
                     "braking_altitude_m": p.braking_altitude_m, "max_by_rule_m": per_rule,
                     "max_m": p.best, "first_infeasible_m": p.bad, "limiting": limiting,
                     "low_value_violations": "+".join(p.low_violations),
                     "T_s": td.get("time_s"), "touchdown_speed_mps": td.get("speed_mps"),
                     "max_accel_mps2": s.get("max_accel_mps2"), "fuel_used_kg": s.get("fuel_used_kg"),
                     "flights": p.flights})
    maximum, why = grid_maximum(rows)
    return {"scenario": cfg["name"], "kind": kind, "points": rows, "maximum": maximum,
            "peak": maximum if maximum is not None and not why else None, "not_a_peak_because": why,
            "paper": PAPER[kind],
            "limits": {"a_max_mps2": A_MAX_MPS2, "V_final_max_mps": V_FINAL_MAX_MPS, "fuel": "propellant to touchdown"},
            "braking_rule": braking_rule, "candidates": candidates, "rounds": rounds, "wall_time_s": wall,
            "acceleration": "largest kinematic |dV/dt| of the flight (ltv_engines.inprocess)"}


def grid_maximum(rows: list[dict]) -> tuple[dict | None, list[str]]:
    """The row with the largest maximum, and why it is not a peak of the envelope (empty: it is).

    A peak is a maximum over V with a lower value on each side (the speeds tried next to it, at its
    H) and a closed bracket (an infeasible value was found above it).  A maximum at the lowest or
    highest speed tried, or at the upper bound of the search, only says the peak lies there or
    beyond.
    """
    feasible = [r for r in rows if r["max_m"] is not None]
    if not feasible:
        return None, []
    best = max(feasible, key=lambda r: r["max_m"])
    same_h = sorted((r for r in rows if r["altitude_m"] == best["altitude_m"]), key=lambda r: r["speed_mps"])
    speeds = [r["speed_mps"] for r in same_h]
    why = []
    if len(speeds) == 1:
        why.append(f"only one speed was tried (V = {best['speed_mps']:g} m/s)")
    elif best["speed_mps"] == speeds[-1]:
        why.append(f"it is at the highest speed tried (V = {speeds[-1]:g} m/s): the envelope may rise beyond it")
    elif best["speed_mps"] == speeds[0]:
        why.append(f"it is at the lowest speed tried (V = {speeds[0]:g} m/s): the envelope may rise below it")
    else:
        i = speeds.index(best["speed_mps"])
        if any((same_h[j]["max_m"] or 0.0) >= best["max_m"] for j in (i - 1, i + 1)):
            why.append("a neighbouring speed reaches as far (a plateau, not a peak)")
    if best["first_infeasible_m"] is None:
        why.append("no infeasible value was found above it (the upper bound of the search)")
    return best, why


def _write(out_dir: Path, cfg: dict, kind: str, result: dict, log: list[dict]) -> None:
    from ltv_engines.summary import write_atomic

    out_dir.mkdir(parents=True, exist_ok=True)
    fields = ["speed_mps", "altitude_m", "braking_rule", "braking_altitude_m", "max_m", "first_infeasible_m",
              "limiting", "low_value_violations", "T_s",
              "touchdown_speed_mps", "max_accel_mps2", "fuel_used_kg", "flights"]
    write_atomic(out_dir / f"envelope_{kind}.csv", _csv(result["points"], fields))
    if log:
        write_atomic(out_dir / "envelope_flights.csv", _csv(log, list(log[0].keys())))
    from ltv_tools.figures.envelope import plot_envelope

    png = out_dir / f"envelope_{kind}.png"
    plot_envelope(png, cfg, kind, result)
    result["files"] = [f"envelope_{kind}.csv", "envelope_flights.csv", png.name]
    write_atomic(out_dir / "envelope.json", json.dumps(result, indent=2, default=str) + "\n")


def _csv(rows, fields) -> str:
    buf = io.StringIO()
    w = csv.DictWriter(buf, fieldnames=fields, lineterminator="\n", extrasaction="ignore")
    w.writeheader()
    for r in rows:
        w.writerow({k: ("" if r.get(k) is None else r.get(k)) for k in fields})
    return buf.getvalue()


def _num(v, fmt) -> str:
    return "-" if v is None else format(v, fmt)


def describe(result: dict) -> str:
    kind = result["kind"]
    lines = [f"{'V [m/s]':>8} {'H [m]':>7} {'y_f rule':>9} {'y_f [m]':>7} {'max [m]':>9} {'next [m]':>9}  limiting"]
    for r in result["points"]:
        lines.append(f"{r['speed_mps']:8.2f} {_num(r['altitude_m'], '7.0f'):>7} {r['braking_rule']:>9} "
                     f"{r['braking_altitude_m']:7.1f} {_num(r['max_m'], '9.1f'):>9} "
                     f"{_num(r['first_infeasible_m'], '9.1f'):>9}  {r['limiting']}")
    pk, p = result.get("maximum", result["peak"]), result["paper"]
    what = "altitude" if kind == "altitude" else "distance"
    if pk:
        at = f"V = {pk['speed_mps']:g} m/s" + (f", H = {pk['altitude_m']:g} m" if pk["altitude_m"] is not None else "")
        paper_at = f"V = {p['speed_mps']:g} m/s" + (f", H = {p['altitude_m']:g} m" if "altitude_m" in p else "")
        why = result.get("not_a_peak_because") or []
        head = "peak" if not why else "largest on this grid (not a peak)"
        lines.append(f"{head}: maximum {what} {pk['max_m'] / 1000.0:.3f} km at {at} "
                     f"(paper's peak: {p['peak_m'] / 1000.0:.2f} km at {paper_at})")
        for reason in why:
            lines.append(f"  not a peak: {reason}")
    else:
        lines.append(f"no feasible {what} on this grid")
    return "\n".join(lines)
