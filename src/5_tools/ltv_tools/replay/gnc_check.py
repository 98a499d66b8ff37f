"""A GNC checked against a recording: the recorded sensor messages fed tick by tick, the commands compared.

The GNC (the built-in node or an external command) answers each recorded tick in lockstep; every
command it answers is compared channel by channel with the recorded one, within a tolerance.
"""
from __future__ import annotations

import math
import os
import signal
import subprocess
import sys
import tempfile
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Callable

from ltv_assembly.names import GncSource, SensorModel
from ltv_gnc.gnc import TRUTH_FED
from ltv_msgs_py import contract
from ltv_tools.recordings import COMMAND_CHANNELS, TOPIC_KEY, Recording, RecordingError, decode, run_summary, stamp_ns

from .session import RosSession, replay_domain


@dataclass
class GncCheckResult:
    ticks: int = 0  # commands compared
    max_abs_diff: dict = field(default_factory=lambda: {c: 0.0 for c in COMMAND_CHANNELS})
    first_exceeding: dict = field(default_factory=dict)  # channel -> (t, recorded, answered)
    missing: list = field(default_factory=list)  # stamps [s] the GNC did not answer
    incomplete: int = 0  # recorded commands whose tick lacks a recorded sensor message (not compared)
    tolerance: float = 1e-9
    domain: int = 0
    wall_time_s: float = 0.0
    gnc: str = GncSource.BUILTIN.value

    @property
    def ok(self) -> bool:
        return not self.missing and self.ticks > 0 and all(v <= self.tolerance for v in self.max_abs_diff.values())

    def report(self) -> str:
        lines = [f"gnc-check ({self.gnc}): {self.ticks} commands compared, tolerance {self.tolerance:g}"]
        for c in COMMAND_CHANNELS:
            d = self.max_abs_diff[c]
            flag = "FAIL" if d > self.tolerance else "ok"
            extra = ""
            if c in self.first_exceeding:
                t, a, b = self.first_exceeding[c]
                extra = f"  (first at t={t:.3f} s: recorded {a:.9g}, answered {b:.9g})"
            lines.append(f"  {c:<13s} max |diff| = {d:.3e}  {flag}{extra}")
        if self.missing:
            lines.append(f"  {len(self.missing)} tick(s) not answered, first at t={self.missing[0]:.3f} s")
        if self.incomplete:
            lines.append(f"  {self.incomplete} recorded command(s) not compared: their sensor messages are missing")
        if self.ticks == 0:
            lines.append("  no command to compare")
        lines.append("result: " + ("identical within tolerance" if self.ok else "DIFFERENT"))
        return "\n".join(lines)


def gnc_check(recording: Recording, scenario: str | os.PathLike | None = None, overrides: dict | None = None,
              gnc_cmd: str | None = None, seed: int | None = None, tolerance: float = 1e-9,
              tick_timeout_s: float = 10.0, ready_timeout_s: float = 60.0, domain: int | None = None,
              log: Callable[[str], None] | None = None) -> GncCheckResult:
    """Feed the recorded sensor messages to a GNC tick by tick and compare its commands with the recorded ones.

    The GNC is the built-in node (``ltv_nodes.gnc``) with the run's
    ``scenario.yaml`` (or ``scenario``, with ``overrides`` applied) and the
    seed of ``summary.json``, or ``gnc_cmd`` (a shell command, started like
    ``ltv run --gnc-cmd``: LTV_SCENARIO and LTV_RUN_DIR in its environment).
    Lockstep: for every recorded sensor tick the recorded ``/clock``,
    ``/ltv/sensors/imu``, ``/ltv/sensors/pose`` (and ``/ltv/truth/state`` when the
    scenario's navigation is truth-fed) are published as recorded; at a tick
    where a command was recorded, the check waits for the GNC's command with
    that stamp before going on.
    """
    from ltv_assembly.scenario import load
    from ltv_engines.orchestrator import NODE_MODULES, dump_scenario
    from ltv_msgs_py.ros import message_class, qos_profile

    log = log or (lambda s: None)
    run_dir = recording.run_dir
    scen_path = Path(scenario) if scenario else run_dir / "scenario.yaml"
    if not scen_path.is_file():
        raise RecordingError(f"{scen_path}: no scenario (give --scenario; the run folder's scenario.yaml is used "
                             "by default)")
    cfg = load(scen_path, overrides or None)
    summary = run_summary(run_dir)
    seed = int(summary.get("seed", cfg["run"]["seed"])) if seed is None else seed
    disperse = any(abs(float(v or 0.0)) > 0.0 for v in (summary.get("dispersion") or {}).values())
    truth_fed = cfg["navigation"]["mode"] in TRUTH_FED  # the GNC waits for the truth of each tick too
    n_gnc = int(round(cfg["rates"]["plant_hz"] / cfg["rates"]["gnc_hz"]))
    period = 1.0 / cfg["rates"]["plant_hz"]
    flight = cfg["sensors"]["model"] == SensorModel.FLIGHT  # the built-in GNC navigates on the flight sensors' topics
    flight_keys = ["imu_raw", "gnss_fix", "gnss_velocity", "altimeter"] if flight else []
    names = {k: contract.TOPIC[k].name for k in ("clock", "imu", "pose", "truth", "command", "status", "ready",
                                                  *flight_keys)}
    feed_keys = ["clock", "imu", "pose"] + (["truth"] if truth_fed else []) + flight_keys
    needed = [k for k in feed_keys if k not in ("clock", "gnss_fix", "gnss_velocity", "altimeter")]
    # a fix is stamped with its time of validity and was delivered gnss.latency_s later: fed at its delivery
    delivery_ns = {k: round(cfg["gnss"]["latency_s"] * 1e9) for k in ("gnss_fix", "gnss_velocity")} if flight else {}
    if names["imu"] not in recording.types or names["pose"] not in recording.types:
        raise RecordingError(f"{recording.path}: no recorded {names['imu']} / {names['pose']} to feed a GNC")

    # the recorded ticks: stamp_ns -> {topic: raw}; recorded commands by stamp
    ticks: dict[int, dict] = {}
    for tp, t, raw in recording.messages:
        key = TOPIC_KEY.get(tp)
        if key in feed_keys:
            ticks.setdefault(t + delivery_ns.get(key, 0), {})[key] = raw
    # an undecodable recorded command is not compared
    recorded_cmd = {stamp_ns(v[0]): v for _tp, _key, v in recording.values(("command",))}

    tmp = Path(tempfile.mkdtemp(prefix="ltv-gnc-check-"))
    run_scen = tmp / "scenario.yaml"
    dump_scenario(cfg, run_scen)
    dom, lease = replay_domain(domain, False)
    source = GncSource.EXTERNAL if gnc_cmd else GncSource.BUILTIN
    result = GncCheckResult(tolerance=tolerance, domain=dom, gnc=source.value)
    proc = None
    session = None
    logf = open(tmp / "gnc.log", "wb")
    t_start = time.monotonic()
    try:
        session = RosSession(dom, "ltv_gnc_check")
        env = dict(session.env)
        env["LTV_SCENARIO"], env["LTV_RUN_DIR"] = str(run_scen), str(tmp)
        qos = qos_profile(contract.QOS_LOCKSTEP)
        node = session.node
        pubs = {k: node.create_publisher(message_class(contract.TOPIC[k].type), names[k], qos) for k in feed_keys}
        answers: dict[int, tuple] = {}

        def on_command(raw):
            try:
                v = decode(names["command"], raw)
            except Exception:  # noqa: BLE001
                return
            answers[stamp_ns(v[0])] = v

        cmd_cls = message_class(contract.MSG_ARRAY)
        # three command readers and a status reader: the GNC waits for plant, RCS driver and recorder
        subs = [node.create_subscription(cmd_cls, names["command"], on_command, qos, raw=True)]
        subs += [node.create_subscription(cmd_cls, names["command"], lambda raw: None, qos, raw=True)
                 for _ in range(len(contract.TOPIC["command"].subscribers) - 1)]
        subs.append(node.create_subscription(cmd_cls, names["status"], lambda raw: None, qos, raw=True))
        ready = set()
        subs.append(node.create_subscription(message_class(contract.MSG_STRING), names["ready"],
                                             lambda m: ready.add(m.data), qos_profile(contract.QOS_READY)))
        # the GNC announces once its ready publisher has all its readers (plant and recorder)
        subs += [node.create_subscription(message_class(contract.MSG_STRING), names["ready"], lambda m: None,
                                          qos_profile(contract.QOS_READY))
                 for _ in range(len(contract.TOPIC["ready"].subscribers) - 1)]
        if gnc_cmd:
            argv, shell = gnc_cmd, True
        else:
            params = {"scenario": str(run_scen), "seed": seed, "disperse": disperse, "mode": "lockstep",
                      "run_dir": str(tmp), "gnc": GncSource.BUILTIN.value, "use_sim_time": False}
            argv = [sys.executable, "-m", NODE_MODULES["gnc"], "--ros-args"]
            for k, v in params.items():
                argv += ["-p", f"{k}:={'true' if v is True else 'false' if v is False else v}"]
            shell = False
        log(f"gnc-check: {'external GNC: ' + gnc_cmd if gnc_cmd else 'built-in GNC'} on ROS_DOMAIN_ID={dom}, "
            f"scenario {scen_path}{' with overrides' if overrides else ''}, seed {seed}")
        proc = subprocess.Popen(argv, env=env, shell=shell, stdout=logf, stderr=subprocess.STDOUT,
                                stdin=subprocess.DEVNULL, start_new_session=True)

        def alive() -> None:
            if proc.poll() is not None:
                tail = (tmp / "gnc.log").read_text(errors="replace")[-2000:]
                raise RuntimeError(f"the GNC exited with code {proc.returncode}:\n{tail}")

        deadline = time.monotonic() + ready_timeout_s
        while "gnc" not in ready:
            alive()
            if time.monotonic() > deadline:
                raise TimeoutError(f"no readiness ('gnc' on {names['ready']}) from the GNC after {ready_timeout_s:g} s")
            session.spin(0.02)
        for t_ns in sorted(ticks):
            msgs = ticks[t_ns]
            for key in feed_keys:
                raw = msgs.get(key)
                if raw is not None:
                    pubs[key].publish(raw)
            k = int(round(t_ns * 1e-9 / period))
            if t_ns not in recorded_cmd or k % n_gnc != 0:
                continue
            if any(key not in msgs for key in needed):
                result.incomplete += 1  # e.g. the last tick of a truncated recording: no answer to wait for
                continue
            end = time.monotonic() + tick_timeout_s
            while t_ns not in answers:
                if time.monotonic() > end:
                    break
                session.spin(0.01)
                if proc.poll() is not None:
                    break
            got = answers.pop(t_ns, None)
            if got is None:
                result.missing.append(t_ns * 1e-9)
                alive()
                break  # the GNC is stuck: no point feeding further ticks
            rec = recorded_cmd[t_ns]
            result.ticks += 1
            for c in COMMAND_CHANNELS:
                i = contract.COMMAND.index(c)
                d = abs(got[i] - rec[i])
                if math.isnan(d):
                    d = math.inf
                if d > result.max_abs_diff[c]:
                    result.max_abs_diff[c] = d
                if d > tolerance and c not in result.first_exceeding:
                    result.first_exceeding[c] = (t_ns * 1e-9, rec[i], got[i])
    finally:
        if proc is not None and proc.poll() is None:
            try:
                os.killpg(proc.pid, signal.SIGINT)
                proc.wait(timeout=10)
            except (ProcessLookupError, subprocess.TimeoutExpired):
                try:
                    os.killpg(proc.pid, signal.SIGKILL)
                except ProcessLookupError:
                    pass
                proc.wait()
        logf.close()
        if session is not None:
            session.close()
        if lease is not None:
            lease.release()
        result.wall_time_s = time.monotonic() - t_start
    return result
