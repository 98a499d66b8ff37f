"""A campaign's statistics over its landed members, beside the paper's Tables 13-14, and their table.

Mean and sample standard deviation (ddof = 1) of the touchdown time T, speed V and position X, Z;
the members that did not land are counted and listed, never dropped and never averaged.
"""
from __future__ import annotations

import math
from typing import Any, Sequence

import numpy as np

from ltv_plant.mission import MissionKind

from .members import SEED_RULE
from .rows import columns_of

PAPER = {
    "table13": {"table": "Table 13 (case 1, 500 runs)", "T": (88.28, 0.416), "V": (1.053, 0.128),
                "X": (-0.085, 0.122), "Z": (-0.203, 0.072)},
    "table14": {"table": "Table 14 (case 2, x_d = 500 m, 500 runs)", "T": (151.47, 1.248), "V": (1.01, 0.008),
                "X": (499.97, 0.17), "Z": (-0.02, 0.021)},
}
PAPER_NOTES = {
    "table14": "Table 14's mean T = 151.47 s cannot come from constant-speed phases at V = 7 m/s with y_d = 300 m "
               "and x_d = 500 m (300/7 + 500/7 + 300/7 = 157 s even with no braking); some setting of that "
               "campaign is not reported (docs/model.md, section 7). Our T includes the reference ramps and the "
               "stop over x_d.",
}
STATS_KEYS = ("T", "V", "X", "Z")
ROW_KEY = {"T": "T_s", "V": "V_mps", "X": "X_m", "Z": "Z_m"}


def paper_reference(cfg: dict) -> str | None:
    """'table13' / 'table14' when the scenario is the paper's Monte Carlo case, else None."""
    m = cfg["mission"]
    if m["kind"] == MissionKind.VERTICAL and m["speed_mps"] == 10.0 and m["altitude_m"] == 400.0:
        return "table13"
    if (m["kind"] == MissionKind.HORIZONTAL and m["speed_mps"] == 7.0 and m["altitude_m"] == 300.0
            and m["distance_m"] == 500.0):
        return "table14"
    return None


def _stats(values: Sequence[float]) -> dict:
    v = np.asarray(values, dtype=float)
    if v.size == 0:
        return {"mean": None, "std": None, "min": None, "max": None, "n": 0}
    return {"mean": float(v.mean()), "std": float(v.std(ddof=1)) if v.size > 1 else None,
            "min": float(v.min()), "max": float(v.max()), "n": int(v.size)}


PERCENTILES = (5, 50, 95)


def _distribution(values: Sequence[float]) -> dict:
    """Mean and the 5th, 50th and 95th percentiles (numpy's linear interpolation) of the finite ``values``."""
    v = np.asarray(values, dtype=float)
    v = v[np.isfinite(v)]
    if v.size == 0:
        return {"mean": None, **{f"p{q}": None for q in PERCENTILES}, "min": None, "max": None, "n": 0}
    return {"mean": float(v.mean()), **{f"p{q}": float(np.percentile(v, q)) for q in PERCENTILES},
            "min": float(v.min()), "max": float(v.max()), "n": int(v.size)}


def descent_statistics(cols: dict[str, np.ndarray], landed: np.ndarray) -> dict:
    """The descent yardstick over the landed members (:mod:`ltv_gnc.yardstick`): the distribution of the
    ratio flown / optimal propellant and of both propellant figures; ``n`` counts the members that have it.
    """
    return {k: _distribution(cols[k][landed]) for k in ("descent_propellant_ratio", "descent_propellant_kg",
                                                         "optimal_descent_propellant_kg")}


def summarise_campaign(cfg: dict, rows: Sequence[dict], seed: int, engine: str, workers: int | None = None,
                       batch_size: int | None = None, scheduler: str | None = None,
                       wall_time_s: float | None = None) -> dict:
    """The ``mc_summary.json`` content of a campaign's rows (see :func:`summarise_columns`)."""
    return summarise_columns(cfg, columns_of(rows), seed, engine, workers, batch_size, scheduler, wall_time_s)


def summarise_columns(cfg: dict, cols: dict[str, np.ndarray], seed: int, engine: str, workers: int | None = None,
                      batch_size: int | None = None, scheduler: str | None = None,
                      wall_time_s: float | None = None) -> dict:
    """The ``mc_summary.json`` content from the campaign's columns (:func:`columns_of`, :class:`MemberStream`)."""
    status = cols["status"]
    landed = status == "landed"
    runs = int(status.size)
    statuses: dict[str, int] = {}
    for st in status:
        statuses[str(st)] = statuses.get(str(st), 0) + 1
    from ltv_assembly.build import mission

    target = mission(cfg).target
    ref = paper_reference(cfg)
    summary: dict[str, Any] = {
        "scenario": cfg["name"], "scenario_file": cfg.get("source"), "engine": engine, "runs": runs,
        "seed": seed, "seed_rule": SEED_RULE, "workers": workers, "batch_size": batch_size, "scheduler": scheduler,
        "landed": int(landed.sum()), "failures": runs - int(landed.sum()), "statuses": statuses,
        "failed_members": [{"member": int(m), "seed": int(sd), "status": str(st)}
                           for m, sd, st in zip(cols["member"][~landed], cols["seed"][~landed], status[~landed])],
        "statistics_over": "landed members only (the others are counted in 'failures' and listed in "
                           "'failed_members')",
        "std_definition": "sample standard deviation (ddof = 1)",
    }
    for key in STATS_KEYS:
        summary[key] = _stats(cols[ROW_KEY[key]][landed])
    summary["landing_error_m"] = _stats(cols["landing_error_m"][landed])
    summary["max_accel_mps2"] = _stats(cols["max_accel_mps2"][landed])
    summary["descent"] = descent_statistics(cols, landed)
    summary["target"] = {"x_m": target[0], "z_m": target[1]}
    if landed.any():
        mx, mz = summary["X"]["mean"], summary["Z"]["mean"]
        summary["mean_landing_point"] = {"x_m": mx, "z_m": mz, "offset_from_target_m": math.hypot(mx - target[0],
                                                                                                    mz - target[1])}
    summary["dispersion"] = dict(cfg["dispersion"])
    summary["sensors"] = {k: v for k, v in cfg["sensors"].items() if k != "enabled"}
    summary["paper"] = None
    if ref:
        p = PAPER[ref]
        summary["paper"] = {"table": p["table"], **{k: {"mean": p[k][0], "std": p[k][1]} for k in STATS_KEYS}}
        if ref in PAPER_NOTES:
            summary["paper"]["note"] = PAPER_NOTES[ref]
    summary["wall_time_s"] = wall_time_s
    summary["rows_csv"] = "members.csv"
    return summary


GATE_STATS = ("mean", "std", "min", "max")
"""The statistics of each gated column (:func:`gate_values`)."""
GATE_PATHS = ("scenario", "runs", "failures", "landed", "wall_time_s",
              *(f"{key}.{stat}" for key in (*STATS_KEYS, "landing_error_m", "max_accel_mps2") for stat in GATE_STATS),
              *(f"descent_propellant_ratio.{stat}" for stat in ("mean", *(f"p{q}" for q in PERCENTILES), "max")))
"""The paths ``ltv mc --assert`` may name: the keys of :func:`gate_values`."""


def gate_values(summary: dict) -> dict:
    """The flat statistics the CI gates see (``--assert 'X.std<=0.3'``); their keys are :data:`GATE_PATHS`."""
    v: dict[str, Any] = {"scenario": summary["scenario"], "runs": summary["runs"], "failures": summary["failures"],
                         "landed": summary["landed"], "wall_time_s": summary.get("wall_time_s")}
    for key in (*STATS_KEYS, "landing_error_m", "max_accel_mps2"):
        for stat in GATE_STATS:
            v[f"{key}.{stat}"] = summary[key][stat]
    ratio = (summary.get("descent") or {}).get("descent_propellant_ratio") or {}
    for stat in ("mean", *(f"p{q}" for q in PERCENTILES), "max"):
        v[f"descent_propellant_ratio.{stat}"] = ratio.get(stat)
    return v


def table_markdown(summary: dict) -> str:
    """The statistics in the layout of Tables 13-14, beside the paper's numbers."""
    p = summary.get("paper")
    lines = [f"Landing statistics, {summary['scenario']}: {summary['landed']} of {summary['runs']} members landed "
             f"({summary['failures']} not landed, excluded from the statistics); seed {summary['seed']}, "
             f"engine {summary['engine']}.", ""]
    head = "| | T [s] | V [m/s] | X [m] | Z [m] |"
    lines += [head, "|---|---|---|---|---|"]

    def cells(stat):
        out = []
        for key, d in zip(STATS_KEYS, (2, 3, 3, 3) if stat == "mean" else (3, 3, 3, 3)):
            v = summary[key][stat]
            out.append("-" if v is None else f"{v:.{d}f}")
        return out

    lines.append("| Average (this work) | " + " | ".join(cells("mean")) + " |")
    if p:
        lines.append(f"| Average ({p['table'].split(' (')[0]}) | " +
                     " | ".join(f"{p[k]['mean']}" for k in STATS_KEYS) + " |")
    lines.append("| Standard deviation (this work) | " + " | ".join(cells("std")) + " |")
    if p:
        lines.append(f"| Standard deviation ({p['table'].split(' (')[0]}) | " +
                     " | ".join(f"{p[k]['std']}" for k in STATS_KEYS) + " |")
    lines.append("")
    if "mean_landing_point" in summary:
        m, t = summary["mean_landing_point"], summary["target"]
        lines.append(f"Mean landing point ({m['x_m']:.3f}, {m['z_m']:.3f}) m vs target ({t['x_m']:g}, {t['z_m']:g}) m: "
                     f"{m['offset_from_target_m']:.3f} m off; landing error mean "
                     f"{summary['landing_error_m']['mean']:.3f} m, max {summary['landing_error_m']['max']:.3f} m.")
    ratio = (summary.get("descent") or {}).get("descent_propellant_ratio") or {}
    if ratio.get("n"):
        d = summary["descent"]
        lines.append("")
        lines.append(f"Descent propellant / convex optimum from the same true state ({ratio['n']} landed members): "
                     f"mean {ratio['mean']:.3f}, p5 {ratio['p5']:.3f}, p50 {ratio['p50']:.3f}, p95 {ratio['p95']:.3f}; "
                     f"flown {d['descent_propellant_kg']['mean']:.3f} kg against the optimum's "
                     f"{d['optimal_descent_propellant_kg']['mean']:.3f} kg on average.")
    if p and p.get("note"):
        lines.append("")
        lines.append(f"Note: {p['note']}")
    warn = small_campaign_warning(summary)
    if warn:
        lines.append("")
        lines.append(warn[0].upper() + warn[1:])
    if summary["failed_members"]:
        lines.append("")
        shown = ", ".join(f"{f['member']} ({f['status']})" for f in summary["failed_members"][:20])
        more = len(summary["failed_members"]) - 20
        lines.append(f"Members not landed: {shown}" + (f" and {more} more" if more > 0 else "") + ".")
    return "\n".join(lines) + "\n"


SMALL_CAMPAIGN = 100
"""Below this many landed members a comparison with Tables 13-14 (500 runs) comes with a warning."""


def small_campaign_warning(summary: dict) -> str | None:
    """The warning printed when a campaign of fewer than SMALL_CAMPAIGN landed members is set beside the paper.

    The relative standard error of a sample standard deviation is about 1/sqrt(2 (n - 1)), of a
    mean sigma/sqrt(n): with 20 members a std is known to +-16 %, with 500 to +-3 %.
    """
    n = summary.get("landed") or 0
    if not summary.get("paper") or n >= SMALL_CAMPAIGN:
        return None
    rel = 1.0 / math.sqrt(2.0 * (n - 1)) if n > 1 else float("inf")
    return (f"warning: only {n} landed members: their standard deviations are uncertain by about "
            f"{100 * rel:.0f} % (1/sqrt(2(n-1))) and the means by sigma/sqrt(n); the paper's "
            f"{summary['paper']['table'].split(' (')[0]} used 500 runs. Use --runs 500 before comparing.")
