"""Replaying a run's recording (``run.mcap``): into Rerun, onto a ROS 2 domain, through a GNC, into a table.

* :func:`to_rerun` converts the recording with :mod:`ltv_tools.viz` (the same
  mapping as the live bridge) into an ``.rrd``; :func:`serve_rrd` serves it
  with Rerun's web viewer on 127.0.0.1 only.
* :func:`replay_ros` republishes the recorded messages -- the raw CDR bytes,
  unchanged -- with their recorded timing (the log time of a message is the
  simulated time of its stamp) at real time or a rate factor, plus ``/clock``.
* :func:`gnc_check` feeds the recorded sensor messages to a GNC in lockstep
  and compares the commands it answers with the recorded ones.
* :func:`history_from_recording` rebuilds the ``history.csv`` table
  (:data:`ltv_engines.inprocess.HISTORY_FIELDS`) from the topics, for the figures and
  ``ltv report`` of a ROS run folder.

A truncated or corrupt recording is read as far as it can be
(``read_messages(..., tolerant=True)``): :class:`Recording` says what is
missing (``damage``) and everything here works on what was readable.
"""
from __future__ import annotations

import json
import math
import os
import shlex
import signal
import socket
import subprocess
import sys
import tempfile
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Callable, Iterable

import numpy as np

from ltv_msgs_py import contract


class RecordingError(ValueError):
    """A file that cannot be replayed at all (missing, empty, not MCAP)."""


@dataclass
class Recording:
    """The readable messages of an MCAP recording, in log-time order, with their raw CDR payloads."""

    path: Path
    messages: list  # (topic, log_time_ns, raw bytes)
    types: dict  # topic -> pkg/msg/Type
    complete: bool
    damage: str | None = None  # why the file is not complete

    @property
    def run_dir(self) -> Path:
        return self.path.parent

    def counts(self) -> dict[str, int]:
        out: dict[str, int] = {}
        for topic, _t, _m in self.messages:
            out[topic] = out.get(topic, 0) + 1
        return out

    def topic(self, name: str) -> list:
        """(log_time_ns, raw) of one topic, in order."""
        return [(t, m) for tp, t, m in self.messages if tp == name]

    def describe_damage(self) -> str | None:
        if self.complete:
            return None
        return (f"{self.path}: recording is incomplete or damaged ({self.damage or 'unknown reason'}); "
                f"using the {len(self.messages)} messages that could be read")


def open_recording(path: str | os.PathLike, topics: Iterable[str] | None = None) -> Recording:
    """Read a recording tolerantly; raises :class:`RecordingError` when nothing can be read."""
    from ltv_nodes.mcap_log import McapReadError, read_messages

    p = Path(path)
    if p.is_dir():
        p = p / "run.mcap"
    try:
        res = read_messages(p, tolerant=True, decode=False, topics=topics)
    except McapReadError as exc:
        raise RecordingError(str(exc)) from None
    schemas = {sid: s.name for sid, s in res.schemas.items()}
    types = {ch.topic: schemas.get(ch.schema_id, "") for ch in res.channels.values()}
    msgs = [(tp, t, bytes(m)) for tp, t, m in res.messages]
    return Recording(p, msgs, types, res.complete, res.error)


def run_summary(run_dir: Path) -> dict:
    path = Path(run_dir) / "summary.json"
    try:
        return json.loads(path.read_text())
    except (OSError, ValueError):
        return {}


# ---------------------------------------------------------------------------
# Rerun


def to_rerun(recording: Recording, rrd_path: str | os.PathLike, geometry=None, grpc_url: str | None = None):
    """Convert ``recording`` into ``rrd_path`` (and stream it to ``grpc_url`` if given); returns the
    :class:`ltv_tools.viz.Converter` with the row counts."""
    import rerun as rr

    from ltv_tools import viz

    geometry = geometry or viz.Geometry.from_run_dir(recording.run_dir)
    rec = viz.new_recording(f"{recording.run_dir.name} (replay of {recording.path.name})")
    bp = viz.blueprint()
    Path(rrd_path).parent.mkdir(parents=True, exist_ok=True)
    if grpc_url:
        rec.set_sinks(rr.FileSink(str(rrd_path)), rr.GrpcSink(grpc_url), default_blueprint=bp)
    else:
        rec.save(str(rrd_path), default_blueprint=bp)
    try:
        conv = viz.convert_messages(((tp, m) for tp, _t, m in recording.messages), rec, geometry)
        damage = recording.describe_damage()
        if damage:
            rec.log(viz.E_EVENTS, rr.TextLog(damage, level="WARN"), static=True)
        rec.flush()
    finally:
        rec.disconnect()
    return conv


def free_port() -> int:
    with socket.socket(socket.AF_INET, socket.SOCK_STREAM) as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def rerun_cli() -> str:
    """The ``rerun`` executable shipped with rerun-sdk (the viewer / server)."""
    try:
        import rerun_cli

        exe = Path(rerun_cli.__file__).with_name("rerun")
        if exe.is_file():
            return str(exe)
    except ImportError:
        pass
    exe = Path(sys.executable).with_name("rerun")
    return str(exe)


def viewer_url(web_port: int, grpc_port: int) -> str:
    from urllib.parse import quote

    return f"http://127.0.0.1:{web_port}/?url=" + quote(f"rerun+http://127.0.0.1:{grpc_port}/proxy", safe="")


@dataclass
class WebViewer:
    """A Rerun web viewer + gRPC server process bound to 127.0.0.1 (``rerun --serve-web --bind 127.0.0.1``)."""

    process: subprocess.Popen
    web_port: int
    grpc_port: int

    @property
    def url(self) -> str:
        return viewer_url(self.web_port, self.grpc_port)

    @property
    def grpc_url(self) -> str:
        return f"rerun+http://127.0.0.1:{self.grpc_port}/proxy"

    def stop(self) -> None:
        if self.process.poll() is None:
            try:
                os.killpg(self.process.pid, signal.SIGTERM)  # the server ignores SIGINT
                self.process.wait(timeout=5)
            except (ProcessLookupError, subprocess.TimeoutExpired):
                try:
                    os.killpg(self.process.pid, signal.SIGKILL)
                except ProcessLookupError:
                    pass
                self.process.wait()


def serve_web(rrd_path: str | os.PathLike | None = None, web_port: int = 0, grpc_port: int = 0,
              log_file=None, timeout_s: float = 20.0) -> WebViewer:
    """Start Rerun's web viewer (and its gRPC server, which loads ``rrd_path`` or, without a file,
    receives live data), both listening on 127.0.0.1 only; returns when the web port answers."""
    web_port = web_port or free_port()
    grpc_port = grpc_port or free_port()
    argv = [rerun_cli(), "--serve-web", "--bind", "127.0.0.1", "--port", str(grpc_port),
            "--web-viewer-port", str(web_port)]
    if rrd_path is not None:
        argv.append(str(rrd_path))
    env = dict(os.environ)
    env["CI"] = env.get("CI") or "1"  # rerun's usage analytics are off on CI: never send anything off the machine
    from ltv_engines.orchestrator import _die_with_parent

    proc = subprocess.Popen(argv, env=env, stdout=log_file or subprocess.DEVNULL, stderr=subprocess.STDOUT,
                            stdin=subprocess.DEVNULL, start_new_session=True, preexec_fn=_die_with_parent)
    viewer = WebViewer(proc, web_port, grpc_port)
    deadline = time.monotonic() + timeout_s
    while True:
        if proc.poll() is not None:
            raise RuntimeError(f"rerun web viewer exited with code {proc.returncode} ({' '.join(argv)})")
        try:
            with socket.create_connection(("127.0.0.1", web_port), timeout=0.5):
                with socket.create_connection(("127.0.0.1", grpc_port), timeout=0.5):
                    return viewer
        except OSError:
            pass
        if time.monotonic() > deadline:
            viewer.stop()
            raise RuntimeError(f"rerun web viewer did not start listening within {timeout_s:g} s")
        time.sleep(0.1)


# ---------------------------------------------------------------------------
# ROS 2 plumbing of the replay tools


class RosSession:
    """An rclpy context + node + executor of this process on ``domain`` (localhost-only discovery)."""

    def __init__(self, domain: int, name: str):
        from ltv_engines.orchestrator import ros_environment

        env = ros_environment(domain)
        for key in ("ROS_AUTOMATIC_DISCOVERY_RANGE", "FASTRTPS_DEFAULT_PROFILES_FILE", "RMW_IMPLEMENTATION"):
            os.environ[key] = env[key]
        os.environ.pop("ROS_STATIC_PEERS", None)
        import rclpy
        from rclpy.context import Context
        from rclpy.executors import SingleThreadedExecutor

        self.env = env
        self.domain = domain
        self.context = Context()
        from rclpy.signals import SignalHandlerOptions

        # no rclpy signal handlers: Ctrl-C raises KeyboardInterrupt and the caller cleans up
        rclpy.init(context=self.context, domain_id=domain, signal_handler_options=SignalHandlerOptions.NO)
        self.node = rclpy.create_node(name, context=self.context)
        self.executor = SingleThreadedExecutor(context=self.context)
        self.executor.add_node(self.node)

    def spin(self, timeout_s: float = 0.0) -> None:
        self.executor.spin_once(timeout_sec=timeout_s)

    def close(self) -> None:
        import rclpy

        try:
            self.executor.shutdown()
            self.node.destroy_node()
        finally:
            rclpy.shutdown(context=self.context)


def _domain(domain: int | None, current: bool):
    """(domain id, lease or None): the current ROS_DOMAIN_ID, a given one, or a fresh lease."""
    from ltv_engines.orchestrator import DomainLease

    if domain is not None:
        return domain, None
    if current:
        return int(os.environ.get("ROS_DOMAIN_ID", "0") or 0), None
    lease = DomainLease()
    return lease.domain, lease


@dataclass
class RosReplayResult:
    domain: int
    published: dict = field(default_factory=dict)  # topic -> messages published
    wall_time_s: float = 0.0
    sim_time_s: float = 0.0


def replay_ros(recording: Recording, rate: float = 1.0, topics: Iterable[str] | None = None,
               domain: int | None = None, current_domain: bool = False, wait_subscribers: int = 0,
               wait_timeout_s: float = 60.0, log: Callable[[str], None] | None = None) -> RosReplayResult:
    """Republish the recorded messages (raw CDR, unchanged) with their recorded timing.

    ``rate`` is the speed factor (1 = real time; 0 or less: as fast as possible).
    ``topics`` limits the replay to those topics; ``/clock`` is always published:
    the recorded clock messages when the recording has them, else a clock
    message at every new log time.  The domain is ``domain``, else the current
    ROS_DOMAIN_ID when ``current_domain``, else a freshly leased one (told through
    ``log`` before anything is published).  With ``wait_subscribers`` > 0 the
    replay starts only once every publisher has that many matched subscribers.
    """
    from ltv_msgs_py.ros import clock_message, message_class, qos_profile

    log = log or (lambda s: None)
    want = set(topics) if topics else None
    if want:
        unknown = sorted(want - set(recording.types))
        if unknown:
            raise RecordingError(f"no topic {', '.join(unknown)} in {recording.path}; "
                                 f"recorded: {', '.join(sorted(recording.types))}")
    clock = contract.TOPIC["clock"].name
    has_clock = clock in recording.types
    sync = {t.name for t in contract.SYNC_TOPICS}  # the recorded handshake is not replayed
    msgs = [m for m in recording.messages if (want is None and m[0] not in sync) or (want and m[0] in want)
            or m[0] == clock]
    dom, lease = _domain(domain, current_domain)
    result = RosReplayResult(dom)
    session = None
    try:
        log(f"replaying {len(msgs)} messages of {recording.path} on ROS_DOMAIN_ID={dom}"
            + (f" at {rate:g}x" if rate > 0 else " as fast as possible"))
        session = RosSession(dom, "ltv_replay")
        qos = qos_profile(contract.QOS_LOCKSTEP)
        pubs = {}
        for topic in sorted({m[0] for m in msgs} | {clock}):
            type_name = recording.types.get(topic) or contract.MSG_CLOCK
            pubs[topic] = session.node.create_publisher(message_class(type_name), topic, qos)
        if wait_subscribers > 0:
            deadline = time.monotonic() + wait_timeout_s
            while any(p.get_subscription_count() < wait_subscribers for p in pubs.values()):
                if time.monotonic() > deadline:
                    missing = [t for t, p in pubs.items() if p.get_subscription_count() < wait_subscribers]
                    raise TimeoutError(f"fewer than {wait_subscribers} subscribers after {wait_timeout_s:g} s on "
                                       + ", ".join(missing))
                time.sleep(0.01)
        t0 = msgs[0][1] if msgs else 0
        wall0 = time.monotonic()
        last_clock = None
        for topic, t_ns, raw in msgs:
            if rate > 0:
                delay = wall0 + (t_ns - t0) * 1e-9 / rate - time.monotonic()
                if delay > 0:
                    time.sleep(delay)
            if not has_clock and t_ns != last_clock:
                pubs[clock].publish(clock_message(t_ns * 1e-9))
                result.published[clock] = result.published.get(clock, 0) + 1
                last_clock = t_ns
            pubs[topic].publish(raw)
            result.published[topic] = result.published.get(topic, 0) + 1
        result.wall_time_s = time.monotonic() - wall0
        from rclpy.duration import Duration

        for p in pubs.values():
            try:
                p.wait_for_all_acked(Duration(seconds=5.0))
            except Exception:  # noqa: BLE001 - best effort
                pass
        result.sim_time_s = (msgs[-1][1] - t0) * 1e-9 if msgs else 0.0
    finally:
        if session is not None:
            session.close()
        if lease is not None:
            lease.release()
    return result


# ---------------------------------------------------------------------------
# GNC check

COMMAND_CHANNELS = ("throttle_cmd", "gimbal_n_cmd", "gimbal_m_cmd", "roll_cmd")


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
    gnc: str = "builtin"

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
    from ltv_tools import viz
    from ltv_engines.orchestrator import NODE_MODULES, dump_scenario
    from ltv_assembly.scenario import load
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
    truth_fed = cfg["navigation"]["mode"] == "truth"
    n_gnc = int(round(cfg["rates"]["plant_hz"] / cfg["rates"]["gnc_hz"]))
    period = 1.0 / cfg["rates"]["plant_hz"]
    names = {k: contract.TOPIC[k].name for k in ("clock", "imu", "pose", "truth", "command", "status", "ready")}
    feed_keys = ["clock", "imu", "pose"] + (["truth"] if truth_fed else [])
    if names["imu"] not in recording.types or names["pose"] not in recording.types:
        raise RecordingError(f"{recording.path}: no recorded {names['imu']} / {names['pose']} to feed a GNC")

    # the recorded ticks: stamp_ns -> {topic: raw}; recorded commands by stamp
    ticks: dict[int, dict] = {}
    for tp, t, raw in recording.messages:
        key = viz.TOPIC_KEY.get(tp)
        if key in feed_keys:
            ticks.setdefault(t, {})[key] = raw
    recorded_cmd: dict[int, tuple] = {}
    for t, raw in recording.topic(names["command"]):
        try:
            recorded_cmd[viz.stamp_ns(viz.decode(names["command"], raw)[0])] = viz.decode(names["command"], raw)
        except Exception:  # noqa: BLE001 - an undecodable recorded command is not compared
            pass

    tmp = Path(tempfile.mkdtemp(prefix="ltv-gnc-check-"))
    run_scen = tmp / "scenario.yaml"
    dump_scenario(cfg, run_scen)
    dom, lease = _domain(domain, False)
    result = GncCheckResult(tolerance=tolerance, domain=dom, gnc="external" if gnc_cmd else "builtin")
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
                v = viz.decode(names["command"], raw)
            except Exception:  # noqa: BLE001
                return
            answers[viz.stamp_ns(v[0])] = v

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
                      "run_dir": str(tmp), "gnc": "builtin", "use_sim_time": False}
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
            if any(key not in msgs for key in feed_keys if key != "clock"):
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


# ---------------------------------------------------------------------------
# The history table from the topics


def history_from_recording(recording: Recording) -> tuple[np.ndarray, dict]:
    """The ``history.csv`` table (columns :data:`ltv_engines.inprocess.HISTORY_FIELDS`) of a recording.

    One row per ``/ltv/truth/state`` message (the plant's ticks).  The other
    columns come from the messages with the same stamp, held from the last one
    when a block runs slower than the plant (as the in-process engine holds
    its outputs); columns whose topic was never recorded (e.g. ``/ltv/gnc/status``
    of an external GNC that does not send it) are NaN.  Returns (table, info)
    with info = {"rows": n, "missing_topics": [...]}.
    """
    from ltv_tools import viz
    from ltv_engines.inprocess import HISTORY_FIELDS
    from ltv_plant.dynamics import STATE_FIELDS

    col = {n: i for i, n in enumerate(HISTORY_FIELDS)}
    T = contract.TRUTH
    # (topic key, [(history column, index in the decoded tuple)])
    sources = {
        "wind": [("wind_x", contract.WIND.index("wind_x")), ("wind_y", contract.WIND.index("wind_y")),
                 ("wind_z", contract.WIND.index("wind_z"))],
        "pose": [("meas_x", 1), ("meas_y", 2), ("meas_z", 3), ("meas_q1", 4), ("meas_q2", 5), ("meas_q3", 6),
                 ("meas_q4", 7)],
        "status": [(n, contract.STATUS.index(n)) for n in ("est_vx", "est_vy", "est_vz", "phase", "vx_ref", "vy_ref",
                                                            "pitch_ref", "throttle_trim", "gimbal_n_trim")],
        "command": [(n, contract.COMMAND.index(n)) for n in COMMAND_CHANNELS],
        "thrusters": [(n, contract.THRUSTERS.index(n)) for n in
                      ("thruster_1", "thruster_2", "thruster_3", "thruster_4", "roll_deflection")],
    }
    truth_cols = [("t", 0)] + [(n, T.index(n)) for n in STATE_FIELDS] + [
        ("accel_x", T.index("accel_x")), ("accel_y", T.index("accel_y")), ("accel_z", T.index("accel_z")),
        ("thrust_n", T.index("thrust"))]
    by_key: dict[str, dict[int, tuple]] = {k: {} for k in sources}
    truth: list[tuple] = []
    for tp, _t, raw in recording.messages:
        key = viz.TOPIC_KEY.get(tp)
        if key != "truth" and key not in sources:
            continue
        try:
            v = viz.decode(tp, raw)
        except Exception:  # noqa: BLE001
            continue
        if key == "truth":
            truth.append(v)
        else:
            by_key[key][viz.stamp_ns(v[0])] = v
    truth.sort(key=lambda v: v[0])
    table = np.full((len(truth), len(HISTORY_FIELDS)), np.nan)
    held: dict[str, tuple | None] = {k: None for k in sources}
    for r, v in enumerate(truth):
        for name, i in truth_cols:
            table[r, col[name]] = v[i]
        t_ns = viz.stamp_ns(v[0])
        for key, cols in sources.items():
            got = by_key[key].get(t_ns)
            if got is not None:
                held[key] = got
            h = held[key]
            if h is not None:
                for name, i in cols:
                    table[r, col[name]] = h[i]
    missing = sorted(contract.TOPIC[k].name for k in ("truth", *sources) if k == "truth" and not truth
                     or k != "truth" and not by_key[k])
    return table, {"rows": len(truth), "missing_topics": missing}


def write_history_csv(table: np.ndarray, path: str | os.PathLike) -> None:
    from ltv_engines.inprocess import HISTORY_FIELDS

    np.savetxt(path, table, delimiter=",", header=",".join(HISTORY_FIELDS), comments="", fmt="%.10g")


def shell_join(argv: list[str]) -> str:
    return " ".join(shlex.quote(a) for a in argv)
