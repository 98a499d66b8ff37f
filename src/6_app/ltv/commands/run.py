"""``ltv run SCENARIO``: fly one scenario and write its run folder."""
from __future__ import annotations

import sys

from ltv_assembly.names import FLIGHT_ENGINES, Engine, GncSource, RunMode
from ltv_assembly.scenario import ScenarioError, load

from .common import EXIT_BAD_INPUT, EXIT_INTERRUPTED, FLIGHT_EXIT_HELP, SET_HELP, choices, parse_set

REALTIME_P99_WARN_MS = 2.0
"""Real-time mode: a node whose timer jitter p99 exceeds this, or that missed a deadline, is warned about."""


def realtime_warnings(summary: dict, p99_limit_ms: float = REALTIME_P99_WARN_MS) -> list[str]:
    """Console warnings for a degraded real-time run (the numbers are in summary.json ``timing``)."""
    out = []
    for node, t in sorted((summary.get("timing") or {}).items()):
        if not isinstance(t, dict):
            continue
        p99, missed = t.get("jitter_p99_ms"), t.get("missed_deadlines") or 0
        if (p99 is not None and p99 > p99_limit_ms) or missed:
            out.append(f"warning: real time degraded on node {node}: timer jitter p99 {p99:.1f} ms, max "
                       f"{t.get('jitter_max_ms', float('nan')):.1f} ms, {missed} missed deadline(s) "
                       f"(the flight is not the lockstep one; see summary.json 'timing')")
    return out


def _fix_rerun_scenario(args) -> None:
    """``ltv run --rerun scenarios/case1.yaml``: the optional value of --rerun took the scenario."""
    rerun = getattr(args, "rerun", None)
    if args.scenario is None and rerun and rerun.lower().endswith((".yaml", ".yml")):
        args.scenario, args.rerun = rerun, ""
    if args.scenario is None:
        raise ScenarioError("give a scenario file, e.g. ltv run scenarios/case1.yaml")
    if rerun and args.rerun and not args.rerun.lower().endswith(".rrd"):
        raise ScenarioError(f"--rerun {args.rerun!r}: expected an output file ending in .rrd (or nothing)")


def cmd_run(args) -> int:
    from ltv.api import fly
    from ltv_tools.reports.gates import apply_gates, gate_argument_problems

    _fix_rerun_scenario(args)
    assertions = getattr(args, "assertions", None) or []
    bad = gate_argument_problems(args)  # a typo in a gate costs no flight
    if bad:
        for message in bad:
            print(f"error: {message}", file=sys.stderr)
        return EXIT_BAD_INPUT
    from ltv_assembly.planning import check, verdict_line

    cfg = load(args.scenario, parse_set(args.set))
    if cfg["body"]["enabled"]:
        return run_body(args)
    args.engine = args.engine or Engine.ROS
    plan = check(cfg, force=args.force)  # a refused capability mission: exit 3 before anything flies
    if not args.quiet:  # every guidance is planned; capability missions are gated (ltv_assembly.planning)
        print(verdict_line(cfg, plan), file=sys.stderr)
    from ltv_tools.rerun.bridge import rerun_live

    with rerun_live(args) as live:  # --rerun / --serve: a Rerun bridge node joins the graph
        result = fly(args.scenario, gnc_cmd=args.gnc_cmd, seed=args.seed, engine=args.engine, out=args.out,
                     mode=args.mode, overrides=parse_set(args.set), disperse=args.disperse, gnc=args.gnc,
                     gnc_timeout_s=args.gnc_timeout, gnc_wait_s=args.gnc_wait, progress=not args.quiet,
                     allow_foreign=args.allow_foreign, **({"recording": False} if args.no_recording else {}))
    summary, run_dir = result.summary, result.run_dir
    if args.engine == Engine.ROS and summary.get("failure"):
        print(f"error: {summary['failure']} (logs in {run_dir / 'logs'})", file=sys.stderr)
    if summary.get("mode") == RunMode.REALTIME:
        for w in realtime_warnings(summary):
            print(w, file=sys.stderr)
    print(summary_line(summary))
    for line in fault_lines(summary):
        print(line)
    for f in summary.get("faults_never_acted") or []:  # a scenario fault whose trigger never fired
        print(f"warning: fault faults[{f['index']}] {f['kind']} never acted (its trigger {f['trigger']} never "
              "fired during the flight; summary.json 'faults_never_acted')", file=sys.stderr)
    if summary.get("realtime"):
        print(realtime_line(summary["realtime"]))
    print(f"run folder: {run_dir}")
    code = result.exit_code
    if assertions or getattr(args, "junit", None):
        gates = apply_gates(args, summary, "ltv.run", outcome="run")
        if assertions and code != EXIT_INTERRUPTED:
            code = gates
    live.finish(run_dir)  # tells where the .rrd is; with --serve keeps the viewer up until Ctrl-C
    return code


def run_body(args) -> int:
    """A generic rigid body (body.enabled): no plan, no GNC; ltv.api.fly flies it in the body engine."""
    from ltv.api import fly

    extras = [flag for flag, on in (("--rerun", getattr(args, "rerun", None) is not None),
                                    ("--serve", getattr(args, "serve", False)),
                                    ("--assert", getattr(args, "assertions", None)),
                                    ("--junit", getattr(args, "junit", None))) if on]
    if extras:
        raise ScenarioError(f"{', '.join(extras)}: judge or show an LTV flight; a generic rigid body (body.enabled: "
                            "true) has none of its topics or summary paths (ltv verify compares a body)")
    result = fly(args.scenario, gnc_cmd=args.gnc_cmd, seed=args.seed, engine=args.engine, out=args.out,
                 mode=args.mode, overrides=parse_set(args.set), disperse=args.disperse, gnc=args.gnc)
    print(body_line(result.summary))
    print(f"run folder: {result.run_dir}")
    return result.exit_code


def body_line(summary: dict) -> str:
    """The line ``ltv run`` prints about a body's flight (summary.json ``final``)."""
    f = summary["final"]
    end = {"completed": "flew its duration", "ground": "reached the ground (altitude 0)"}.get(
        summary["status"], f"stopped: {summary.get('failure', '')}")
    return (f"{summary['status']}: {end} at t = {summary['sim_time_s']:.2f} s on the {summary['earth']} Earth: "
            f"latitude {f['latitude_deg']:.6f} deg, longitude {f['longitude_deg']:.6f} deg, altitude "
            f"{f['altitude_m']:.2f} m, velocity N/E/D {f['v_north']:.3f}/{f['v_east']:.3f}/{f['v_down']:.3f} m/s, "
            f"true airspeed {f['true_airspeed']:.3f} m/s  ({summary['wall_time_s']:.2f} s wall)")


def summary_line(summary: dict) -> str:
    td = summary["touchdown"]
    impact = summary.get("impact")
    line = f"{summary['status']}: "
    if summary["status"] == "interrupted":
        line += f"by Ctrl-C at t = {summary.get('sim_time_s') or 0.0:.2f} s of flight  "
    if td:
        line += (f"T={td['time_s']:.2f} s  V={td['speed_mps']:.3f} m/s  X={td['x_m']:.3f} m  Z={td['z_m']:.3f} m  "
                 f"landing error {summary['landing_error_m']:.3f} m  ")
    elif impact:
        line += (f"impact at T={impact['time_s']:.2f} s  V={impact['speed_mps']:.3f} m/s  X={impact['x_m']:.3f} m  "
                 f"Z={impact['z_m']:.3f} m (no touchdown, no landing error)  ")
    if not td and not impact and summary.get("failure") and not summary.get("intrusion"):  # e.g. a node that died
        line += f"{summary['failure']}  "
    if summary.get("intrusion"):
        i = summary["intrusion"]
        line += f"INTRUSION: {i['node']} on {i['topic']}  "
    if summary.get("max_accel_mps2") is not None:
        line += f"max accel {summary['max_accel_mps2']:.2f} m/s^2  "
    if summary.get("real_time_factor"):
        line += f"({summary['real_time_factor']:.1f}x real time)"
    return line


FAULT_REPORT_KEYS = ("kind", "trigger", "duration_s", "acted", "start_s", "end_s", "active_at_end")
"""The keys of a summary.json ``faults`` entry that say when it acted; the others are its parameters."""


def _words(items) -> str:
    """``key value, key value`` (numbers as %g, None left out)."""
    return ", ".join(f"{k} {v:g}" if isinstance(v, float) else f"{k} {v}" for k, v in items if v is not None)


def fault_lines(summary: dict) -> list[str]:
    """One line per scenario fault that acted: when it started and ended (summary.json ``faults``)."""
    out = []
    for i, f in enumerate(summary.get("faults") or []):
        if not isinstance(f, dict) or not f.get("acted"):
            continue  # a fault that never acted is warned about on its own
        params = _words((k, v) for k, v in f.items() if k not in FAULT_REPORT_KEYS)
        trigger = _words((f.get("trigger") or {}).items())
        end = ("still acting at the end" if f.get("active_at_end") or f.get("end_s") is None
               else f"until t = {f['end_s']:.2f} s")
        out.append(f"fault faults[{i}] {f['kind']}{f' ({params})' if params else ''}: acted from "
                   f"t = {f['start_s']:.2f} s{f' (trigger: {trigger})' if trigger else ''}, {end}")
    return out


def realtime_line(rt: dict) -> str:
    """What real time cost (docs/interface.md, real time mode)."""
    return (f"real time: {rt.get('plant_ticks')} plant ticks, {rt.get('late_plant_ticks')} late; sensor ticks "
            f"{rt.get('sensor_ticks_published')} published, {rt.get('sensor_ticks_skipped')} skipped, "
            f"{rt.get('sensor_ticks_repeated')} repeated; {rt.get('gnc_ticks_without_command')} GNC ticks stepped "
            f"without their command, {rt.get('commands_late')} commands late"
            + (f"; {rt['gnc_inputs_late']} GNC ticks whose sensor messages came after their due time"
               if rt.get("gnc_inputs_late") is not None else "")
            + (f"; command latency p50 {lat['p50_ms']:.2f} ms, p99 {lat['p99_ms']:.2f} ms, max {lat['max_ms']:.2f} ms "
               f"(deadline {lat['deadline_ms']:g} ms, {lat['late']} late)"
               if (lat := rt.get("command_latency") or {}).get("samples") else ""))


def add_parser(sub) -> None:
    r = sub.add_parser("run", help="fly a scenario", description="Fly one scenario and write its run folder "
                       "(summary.json, scenario.yaml, run.mcap, logs/; history.csv with --engine inprocess).",
                       epilog=FLIGHT_EXIT_HELP)
    r.add_argument("scenario", nargs="?", help="scenario YAML file, e.g. scenarios/case1.yaml")
    r.add_argument("--engine", default=None, choices=choices(FLIGHT_ENGINES),
                   help="ros: every block its own ROS 2 node process (default); inprocess: all blocks in one loop "
                        "(a generic body, body.enabled: in-process only, the default for it)")
    r.add_argument("--mode", default=RunMode.LOCKSTEP, choices=choices(RunMode),
                   help="ros engine: lockstep (deterministic, default) or realtime (wall-clock timers)")
    r.add_argument("--gnc", default=GncSource.BUILTIN, choices=choices(GncSource),
                   help="external: start everything but the GNC and wait for one on the contract topics")
    r.add_argument("--gnc-cmd", metavar="COMMAND", help="launch COMMAND (a shell command line) as the GNC")
    r.add_argument("--gnc-timeout", type=float, default=5.0, metavar="S",
                   help="watchdog: failsafe after S seconds without GNC commands (default 5)")
    r.add_argument("--gnc-wait", type=float, default=60.0, metavar="S",
                   help="how long to wait for an external GNC to appear (default 60)")
    r.add_argument("--allow-foreign", action="store_true",
                   help="ros engine, for test harnesses that inject on purpose: a publisher that was not in the "
                        "graph at the readiness handshake does not stop the run as 'intrusion'; its messages go "
                        "through the exact acceptance and are counted as foreign (docs/trust.md)")
    r.add_argument("--out", help="run folder (default runs/<scenario>-<timestamp>/)")
    r.add_argument("--seed", type=int, help="random seed (default: the scenario's run.seed)")
    r.add_argument("--set", action="append", metavar="SECTION.KEY=VALUE", help=SET_HELP)
    r.add_argument("--disperse", action="store_true", help="draw the section 6.3 parameter dispersion from the seed")
    r.add_argument("--quiet", action="store_true", help="no progress line")
    r.add_argument("--no-recording", action="store_true",
                   help="inprocess engine: skip run.mcap (rebuilt from the history, it costs about twice the flight)")
    r.add_argument("--force", action="store_true",
                   help="fly a mission the planner refuses (ltv plan): by default it exits 3 before flying")
    r.add_argument("--rerun", nargs="?", const="", metavar="OUT.rrd",
                   help="ros engine: record a Rerun visualisation live (default RUN_DIR/run.rrd)")
    r.add_argument("--serve", action="store_true",
                   help="with --rerun: serve Rerun's web viewer on 127.0.0.1 during (and after) the flight")
    r.add_argument("--web-port", type=int, default=0, metavar="PORT",
                   help="web viewer port for --serve (default: a free one)")
    from ltv_tools.reports.gates import add_gate_arguments

    add_gate_arguments(r)
    r.set_defaults(func=cmd_run)
