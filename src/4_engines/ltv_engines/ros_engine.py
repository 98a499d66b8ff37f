"""``--engine ros``: fly a scenario through the node graph and summarise it like the in-process engine."""
from __future__ import annotations

import math
import sys

from ltv_assembly.build import build
from ltv_assembly.names import Engine, GncSource, RunMode
from ltv_engines.inprocess import FlightOutcome
from ltv_engines.summary import honest_ending, summarise
from ltv_plant.plant import PlantState, Touchdown

from .orchestrator import GraphResult


def plant_report_to_outcome(node: dict) -> FlightOutcome:
    """The :class:`FlightOutcome` of a graph run, from the plant node's report (``node-plant.json``;
    no time history: the recording holds it).
    """
    import numpy as np

    td = node.get("touchdown")
    fuel = node.get("fuel_out_time_s")
    ps = PlantState(node["t"], tuple(node["x"]), False, True, bool(node["landed"]),
                    math.nan if fuel is None else fuel,
                    None if td is None else Touchdown(td["time_s"], tuple(td["state"])))
    return FlightOutcome(ps, np.zeros((0, 0)), node["max_accel_mps2"], td["time_s"] if td else node["t"],
                        node["wall_time_s"], bool(node.get("interrupted")), faults=node.get("faults"),
                        descent_start=None if node.get("descent_start") is None else tuple(node["descent_start"]),
                        target=None if node.get("target") is None else tuple(node["target"]),
                        retargets=node.get("retargets"))


def summarise_graph(cfg: dict, seed: int, graph: GraphResult, mode: RunMode, gnc: GncSource, disperse: bool) -> dict:
    """The summary.json of a graph run: the in-process fields plus the graph's own."""
    system, _ = build(cfg, seed, disperse=disperse)
    plant = graph.nodes.get("plant")
    if plant is not None:
        result = plant_report_to_outcome(plant)
        result.guidance = (graph.nodes.get("gnc") or {}).get("guidance")  # the built-in GNC's own report
        summary = summarise(cfg, system, result, Engine.ROS, seed)
    else:
        summary = {"scenario": cfg["name"], "scenario_file": cfg.get("source"), "engine": Engine.ROS, "seed": seed,
                   "status": "aborted", "touchdown": None, "landing_error_m": None, "max_accel_mps2": None,
                   "fuel_used_kg": None, "sim_time_s": 0.0, "wall_time_s": graph.wall_time_s}
    if plant is not None and plant.get("failsafe_at_s") is not None:
        summary["status"] = "gnc_timeout"
        summary["failsafe_at_s"] = plant["failsafe_at_s"]
    if graph.failed_node or graph.interrupted or (plant is not None and not plant.get("completed")):
        failure = graph.failure or (plant or {}).get("abort_reason")
        summary["status"] = "interrupted" if graph.interrupted and not graph.failed_node and not failure else "aborted"
    nodes = {n: d for n, d in graph.nodes.items() if d}
    foreign_messages = {n: d.get("foreign", {}) for n, d in nodes.items() if d.get("foreign")}
    foreign_publishers = sorted({p for d in nodes.values() for ps in (d.get("foreign_publishers") or {}).values()
                                 for p in ps})
    intrusion = (plant or {}).get("intrusion")
    allow_foreign = bool((plant or {}).get("allow_foreign"))
    if intrusion is None and foreign_messages and not allow_foreign:
        # a foreigner that came and went between two looks of the plant's monitor: the nodes saw it
        node, counts = next(iter(foreign_messages.items()))
        topic = next(iter(counts))
        from ltv_msgs_py import contract

        intrusion = {"node": ", ".join(foreign_publishers) or "(left the graph)", "topic": contract.TOPIC[topic].name,
                     "t_s": None, "seen_by": node}
    if intrusion is not None:
        summary["status"] = "intrusion"
    summary["intrusion"] = intrusion
    summary.update({
        "mode": mode,
        "gnc": gnc,
        "domain_id": graph.domain,
        "graph_wall_time_s": graph.wall_time_s,
        "failed_node": graph.failed_node,
        "failure": graph.failure or (plant or {}).get("abort_reason"),
        "exit_codes": graph.exit_codes,
        "rejected_messages": {n: d.get("rejected", {}) for n, d in graph.nodes.items() if d},
        "rejected_kinds": {n: d.get("rejected_kinds", {}) for n, d in nodes.items() if d.get("rejected_kinds")},
        "allow_foreign": allow_foreign,
        "foreign_publishers": [{k: e[k] for k in ("node", "topic", "t_s", "at_handshake")}
                               for e in (plant or {}).get("foreign_endpoints", [])],
        "foreign_messages": foreign_messages,
        "extra_subscribers": sorted({f"{e['node']} on {e['topic']}"
                                     for e in (plant or {}).get("extra_subscribers", [])}),
        "endpoints": (plant or {}).get("endpoints"),
        "recorded_messages": (graph.nodes.get("recorder") or {}).get("messages"),
        "recorded_sync_messages": (graph.nodes.get("recorder") or {}).get("sync_messages"),
        "recording": str(graph.run_dir / "run.mcap"),
    })
    timing = {n: d["timing"] for n, d in graph.nodes.items() if d and "timing" in d}
    if timing:
        summary["timing"] = timing
    if plant is not None:
        summary["handshake"] = dict(plant.get("handshake") or {})
        if gnc == GncSource.BUILTIN and "gnc" in summary["handshake"]:
            summary["handshake"]["gnc"] = GncSource.BUILTIN.value
        summary["ready_received"] = plant.get("ready_received")
        summary["end_reason"] = plant.get("end_reason")
    if graph.gnc_exit is not None:
        summary["gnc_exit"] = graph.gnc_exit
    if mode == RunMode.REALTIME and plant is not None:
        rt = dict(plant.get("realtime") or {})
        rt["late_plant_ticks"] = (plant.get("timing") or {}).get("missed_deadlines", 0)
        sensors = graph.nodes.get("sensors") or {}
        ticks = sensors.get("sensor_ticks") or {}
        rt["sensor_ticks_published"] = ticks.get("published")
        rt["sensor_ticks_skipped"] = ticks.get("skipped")
        rt["sensor_ticks_repeated"] = ticks.get("repeated")
        # the built-in GNC answers at a fixed delay after the plant's tick (ltv_nodes.pacing.PhaseLock);
        # ticks whose sensor messages came in only after it were answered late
        phase = (graph.nodes.get("gnc") or {}).get("phase")
        if phase is not None:
            rt["gnc_inputs_late"] = phase.get("late_inputs")
        summary["realtime"] = rt
    return honest_ending(summary)


def progress_printer(stream=None, every_s: float = 10.0):
    """A progress callback for :func:`run_graph`: sim time, phase, altitude, real-time factor.

    On a terminal one line is rewritten in place (a carriage return); otherwise (a log file, a pipe)
    a full line is written every ``every_s`` seconds of simulated time and at every phase
    change, so that ``make run > log`` stays readable.
    """
    from ltv_gnc.guidance import Phase

    stream = sys.stderr if stream is None else stream  # looked up now (it may have been replaced since import)

    try:
        tty = stream.isatty()
    except (AttributeError, ValueError):
        tty = False
    last = {"t": -1e9, "phase": None}

    def show(info: dict | None, message: str | None) -> None:
        if message:
            stream.write(message + "\n")
        elif info:
            phase = Phase(int(info["phase"])).name if info.get("phase") is not None else "-"
            line = (f"  t={info['t']:7.2f} s  phase={phase:<10s} alt={info['y']:8.2f} m  "
                    f"x={info['x']:8.2f} m  rtf={info['rtf']:5.1f}x ")
            if tty:
                stream.write("\r" + line)
            elif info["t"] - last["t"] >= every_s or phase != last["phase"]:
                stream.write(line.rstrip() + "\n")
                last.update(t=info["t"], phase=phase)
        stream.flush()

    return show
