"""Rerun bridge node: the contract topics into a Rerun recording as the flight goes (``ltv run --rerun``).

A passive observer, started by the orchestrator as an extra node before the
graph (:func:`ltv_engines.orchestrator.run_graph`, ``extra_nodes``): raw
subscriptions on every data topic, each message converted with
:class:`ltv_tools.rerun.mapping.Converter` -- the same mapping as ``ltv replay --rerun`` --
and sent to Rerun (``send_columns``) every ``flush_period_s`` of wall time.

It is not on the critical path: it never announces readiness (the plant does
not wait for it), its subscriptions are reliable but keep-last with a deep
queue (``QUEUE_DEPTH``), so a bridge that falls behind loses its oldest
messages instead of holding back a publisher, and its converting thread runs
at a lower CPU priority (nice +10; the DDS threads keep theirs and acknowledge
at once).  Because nothing waits for it, it could miss the first messages of a
flight if the graph had not discovered it by then; so it subscribes before it
loads anything heavy, is started before the other nodes, and its participant
announces itself every ``ANNOUNCE_PERIOD_S`` (:func:`fast_discovery_profile`).
The exact record stays ``run.mcap``: ``ltv replay run.mcap --rerun`` converts it
completely, with the same mapping.

Parameters: ``scenario`` and ``run_dir`` (as every node), ``output`` (the
.rrd to write; empty: none), ``grpc_url`` (a Rerun gRPC server to stream to,
e.g. the web viewer of ``ltv run --serve``; empty: none), ``flush_period_s``.
"""
from __future__ import annotations

import json
import os
import sys
import time
from pathlib import Path

from ltv_assembly.names import Engine
from ltv_msgs_py import contract

QUEUE_DEPTH = 10000
ALWAYS_PUBLISHED = contract.ALWAYS_PUBLISHED
"""Topics every run has a writer on (the GNC status and the faults topic may have none)."""
PLANT_TOPICS = frozenset(t.name for t in contract.DATA_TOPICS if t.publisher == "plant")
"""The topics the plant publishes: it publishes them only once the flight has started."""


def _node_class():
    """The node class, built after rclpy is imported (kept out of module import: the bridge subscribes
    before anything heavy is loaded, see :class:`RerunBridgeNode`).
    """
    from rclpy.node import Node

    class RerunBridgeNode(Node):
        """Subscribes first (rclpy only), then loads the scenario and rerun: discovery of its readers
        runs meanwhile, and messages that arrive wait in the readers' queues.
        """

        role = "rerun"

        def __init__(self):
            super().__init__("ltv_rerun")
            from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy

            from ltv_msgs_py.ros import message_class

            qos = QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=QUEUE_DEPTH,
                             reliability=ReliabilityPolicy.RELIABLE, durability=DurabilityPolicy.VOLATILE)
            self.last_rx = time.monotonic()
            self.busy_s, self.callbacks, self.flushes = 0.0, 0, 0
            self.from_plant = 0  # messages of the plant's topics: the first one says the flight has started
            self.conv = None
            self.announcements = 0
            self.subs = {}
            for topic in contract.DATA_TOPICS:
                self.subs[topic] = self.create_subscription(
                    message_class(topic.type), topic.name, lambda raw, name=topic.name: self.on_raw(name, raw), qos,
                    raw=True)
            self.get_logger().info("rerun bridge: subscribed")
            for name, default in (("scenario", ""), ("run_dir", ""), ("output", ""), ("grpc_url", ""),
                                  ("flush_period_s", 0.25)):
                self.declare_parameter(name, default)
            self.run_dir = self.get_parameter("run_dir").value
            self.output = self.get_parameter("output").value
            self.grpc_url = self.get_parameter("grpc_url").value
            self.flush_period_s = float(self.get_parameter("flush_period_s").value)
            scenario = self.get_parameter("scenario").value
            import rerun as rr

            from ltv_tools.rerun.mapping import Converter
            from ltv_tools.rerun.scene import Geometry, blueprint, log_static, new_recording

            geometry = Geometry()
            name = Path(self.run_dir).name if self.run_dir else "ltv"
            if scenario:
                from ltv_assembly.scenario import load

                cfg = load(scenario)
                geometry = Geometry.from_scenario(cfg)
                name = Path(self.run_dir).name if self.run_dir else cfg["name"]
            self.rec = new_recording(f"{name} (live)")
            sinks = []
            if self.output:
                Path(self.output).parent.mkdir(parents=True, exist_ok=True)
                sinks.append(rr.FileSink(self.output))
            if self.grpc_url:
                sinks.append(rr.GrpcSink(self.grpc_url))
            if not sinks:
                raise SystemExit("rerun bridge: give 'output' (an .rrd path) or 'grpc_url'")
            self.rec.set_sinks(*sinks, default_blueprint=blueprint(whole_flight=False))
            log_static(self.rec, geometry)
            self.conv = Converter(geometry)

        def on_raw(self, topic: str, raw: bytes) -> None:
            t0 = time.perf_counter()
            self.conv.add(topic, raw)
            self.last_rx = time.monotonic()
            self.busy_s += time.perf_counter() - t0
            self.callbacks += 1
            self.from_plant += topic in PLANT_TOPICS

        def flush(self) -> None:
            if self.conv is not None and self.conv.pending():
                t0 = time.perf_counter()
                self.conv.flush(self.rec)
                self.flushes += 1
                self.busy_s += time.perf_counter() - t0

        def matched(self) -> bool:
            """Every subscription matched to every writer the graph shows on its topic, and at least
            one writer on each topic that a run always has (:data:`ALWAYS_PUBLISHED`).
            """
            for topic, sub in self.subs.items():
                have = sub.get_publisher_count()
                if have < self.count_publishers(topic.name) or (topic.key in ALWAYS_PUBLISHED and have < 1):
                    return False
            return True

        def announce_ready(self, executor, stop, timeout_s: float = 120.0) -> None:
            """Take part in the readiness handshake (docs/interface.md): once matched, announce
            ``rerun`` on /ltv/sync/ready until the first message from the plant arrives (in real time
            the RCS driver's timer publishes before the flight).  The plant, told by the orchestrator
            that a bridge runs, starts the flight only then, so no first message is lost.
            """
            from ltv_msgs_py.ros import qos_profile, topic_class

            cls = topic_class("ready")
            pub = self.create_publisher(cls, contract.TOPIC["ready"].name, qos_profile(contract.QOS_READY))
            msg = cls()
            msg.data = self.role
            deadline = time.monotonic() + timeout_s
            while not self.matched() and not stop["flag"] and time.monotonic() < deadline:
                executor.spin_once(timeout_sec=0.01)
            next_announce = 0.0
            while self.from_plant == 0 and not stop["flag"] and time.monotonic() < deadline:
                if time.monotonic() >= next_announce:
                    pub.publish(msg)
                    self.announcements += 1
                    next_announce = time.monotonic() + contract.READY_PERIOD_S
                executor.spin_once(timeout_sec=0.01)

        def recorded_counts(self) -> dict[str, int] | None:
            """The recorder's message counts (node-recorder.json, written when it stops: the
            orchestrator stops observers after the recorder), or None.
            """
            path = Path(self.run_dir) / "node-recorder.json" if self.run_dir else None
            try:
                return dict(json.loads(path.read_text())["messages"]) if path else None
            except (OSError, ValueError, KeyError, TypeError):
                return None

        def behind(self) -> bool:
            counts = self.recorded_counts()
            if counts is None:
                return time.monotonic() - self.last_rx < 0.3
            have = self.conv.messages if self.conv is not None else {}
            return any(have.get(name, 0) < n for name, n in counts.items())

        def run(self, executor, stop) -> None:
            self.get_logger().info(f"rerun bridge: {self.output or ''} {self.grpc_url or ''}".strip())
            try:
                os.nice(10)  # this (converting) thread only: the DDS threads keep their priority and ack at once
            except OSError:
                pass
            self.announce_ready(executor, stop)
            next_flush = time.monotonic() + self.flush_period_s
            while not stop["flag"]:
                executor.spin_once(timeout_sec=0.05)
                if time.monotonic() >= next_flush:
                    self.flush()
                    next_flush = time.monotonic() + self.flush_period_s
            # drain: until the bridge holds every message the recorder recorded (the writers are
            # reliable and waited for every reader's acknowledgement before they exited), at most 8 s
            end = time.monotonic() + 8.0
            while time.monotonic() < end and self.behind():
                executor.spin_once(timeout_sec=0.05)

        def shutdown(self) -> None:
            if self.conv is None:  # construction failed before the recording existed
                return
            self.flush()
            self.rec.flush()
            self.rec.disconnect()  # writes the .rrd footer

        def write_result(self) -> None:
            if not self.run_dir:
                return
            conv = self.conv
            data = {"node": self.role, "busy_s": self.busy_s, "callbacks": self.callbacks, "output": self.output,
                    "grpc_url": self.grpc_url, "flushes": self.flushes, "ready_announcements": self.announcements,
                    "messages": dict(conv.messages) if conv else {}, "rows": sum(conv.rows.values()) if conv else 0,
                    "decode_errors": conv.errors if conv else 0}
            path = Path(self.run_dir) / f"node-{self.role}.json"
            tmp = path.with_suffix(".json.tmp")
            tmp.write_text(json.dumps(data, indent=2))
            os.replace(tmp, path)

    return RerunBridgeNode


def bridge_argv(run_dir: Path, output: str | os.PathLike | None, grpc_url: str | None = None) -> list[str]:
    """The command line of a bridge for the run folder ``run_dir`` (its scenario.yaml is the run's)."""
    params = {"scenario": str(Path(run_dir) / "scenario.yaml"), "run_dir": str(run_dir),
              "output": str(output or ""), "grpc_url": grpc_url or "", "use_sim_time": "false"}
    argv = [sys.executable, "-m", "ltv_tools.rerun.bridge", "--ros-args"]
    for k, v in params.items():
        if v != "":  # rcl rejects an empty override; the node's default is empty
            argv += ["-p", f"{k}:={v}"]
    return argv


class LiveRerun:
    """``ltv run --rerun [OUT.rrd] [--serve]``: registers the bridge for the run, serves the web viewer.

    ``with rerun_live(args) as live: fly(...)`` starts the bridge with every
    graph flown in the block; ``live.finish(run_dir)`` afterwards tells where
    the recording is and, with ``--serve``, keeps the viewer up until Ctrl-C.
    """

    def __init__(self, rrd: str | None, serve: bool, engine: Engine | str = Engine.ROS, web_port: int = 0):
        self.enabled = rrd is not None or serve
        self.rrd = rrd or None
        self.serve = serve
        self.viewer = None
        self.web_port = web_port
        self._ctx = None
        self.run_dir: Path | None = None
        if self.enabled and engine != Engine.ROS:
            from ltv_assembly.scenario import ScenarioError

            raise ScenarioError("--rerun and --serve need --engine ros (convert an in-process run's "
                                "recording with 'ltv replay')")

    def output_for(self, run_dir: Path) -> Path:
        return Path(self.rrd) if self.rrd else Path(run_dir) / "run.rrd"

    def __enter__(self) -> "LiveRerun":
        if not self.enabled:
            return self
        from ltv_engines.orchestrator import extra_nodes

        if self.serve:
            from ltv_tools.rerun.viewer import serve_web

            self.viewer = serve_web(web_port=self.web_port)
            print(f"Rerun web viewer (live): {self.viewer.url}", flush=True)
        grpc = self.viewer.grpc_url if self.viewer else None

        def spec(run_dir: Path) -> list[str]:
            self.run_dir = Path(run_dir)
            return bridge_argv(run_dir, self.output_for(run_dir), grpc)

        self._ctx = extra_nodes({"rerun": spec})
        self._ctx.__enter__()
        return self

    def __exit__(self, exc_type, exc, tb) -> None:
        if self._ctx is not None:
            self._ctx.__exit__(exc_type, exc, tb)
            self._ctx = None
        if exc_type is not None and self.viewer is not None:
            self.viewer.stop()

    def finish(self, run_dir: Path | None = None) -> None:
        if not self.enabled:
            return
        run_dir = Path(run_dir) if run_dir is not None else self.run_dir
        if run_dir is not None:
            out = self.output_for(run_dir)
            if out.is_file():
                print(f"rerun recording: {out}")
            else:
                print(f"warning: no Rerun recording was written (see {Path(run_dir) / 'logs' / 'rerun.log'})",
                      file=sys.stderr)
        if self.viewer is not None:
            import signal

            print(f"serving the Rerun web viewer at {self.viewer.url} -- Ctrl-C to stop", flush=True)
            # rclpy (the orchestrator's monitor) may have left its own SIGINT handler: Ctrl-C must stop this
            previous = signal.signal(signal.SIGINT, signal.default_int_handler)
            try:
                while self.viewer.process.poll() is None:
                    time.sleep(0.5)
            except KeyboardInterrupt:
                pass
            finally:
                signal.signal(signal.SIGINT, previous if previous is not None else signal.default_int_handler)
                self.viewer.stop()


def rerun_live(args) -> LiveRerun:
    return LiveRerun(getattr(args, "rerun", None), bool(getattr(args, "serve", False)),
                     getattr(args, "engine", Engine.ROS), int(getattr(args, "web_port", 0) or 0))


ANNOUNCE_PERIOD_S = 0.2  # discovery announcements of the bridge's participant (Fast DDS default: 3 s)
INITIAL_ANNOUNCEMENTS = 50  # at 0.1 s: the first 5 s, while the graph starts


def fast_discovery_profile(tmp_dir: str | os.PathLike | None = None) -> str | None:
    """A copy of the Fast DDS profile in effect (FASTRTPS_DEFAULT_PROFILES_FILE) whose default participant
    announces itself often; returns its path (None: no profile in effect, or it could not be read).

    Nothing waits for the bridge, so it must be discovered quickly by nodes started after it: with the
    default announcement period (3 s) a node whose first announcements missed the bridge would
    learn about it only seconds later, possibly after a short flight.  Transports are unchanged.
    """
    import tempfile
    import xml.etree.ElementTree as ET

    src = os.environ.get("FASTRTPS_DEFAULT_PROFILES_FILE")
    if not src or not Path(src).is_file():
        return None
    ns = "http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles"
    q = lambda tag: f"{{{ns}}}{tag}"  # noqa: E731
    try:
        ET.register_namespace("", ns)
        tree = ET.parse(src)
        parts = [p for p in tree.iter(q("participant")) if p.get("is_default_profile") == "true"]
        if not parts:
            return None
        for part in parts:
            rtps = part.find(q("rtps"))
            if rtps is None:
                rtps = ET.SubElement(part, q("rtps"))
            builtin = rtps.find(q("builtin"))
            if builtin is None:
                builtin = ET.SubElement(rtps, q("builtin"))
            disc = builtin.find(q("discovery_config"))
            if disc is None:
                disc = ET.SubElement(builtin, q("discovery_config"))
            for tag in ("leaseAnnouncement", "initialAnnouncements"):
                for old in disc.findall(q(tag)):
                    disc.remove(old)

            def duration(parent, seconds):
                sec, nsec = divmod(int(round(seconds * 1e9)), 1_000_000_000)
                ET.SubElement(parent, q("sec")).text = str(sec)
                ET.SubElement(parent, q("nanosec")).text = str(nsec)

            duration(ET.SubElement(disc, q("leaseAnnouncement")), ANNOUNCE_PERIOD_S)
            initial = ET.SubElement(disc, q("initialAnnouncements"))
            ET.SubElement(initial, q("count")).text = str(INITIAL_ANNOUNCEMENTS)
            duration(ET.SubElement(initial, q("period")), 0.1)
        fd, path = tempfile.mkstemp(prefix="ltv-rerun-fastdds-", suffix=".xml", dir=tmp_dir)
        with os.fdopen(fd, "wb") as fh:
            tree.write(fh, encoding="UTF-8", xml_declaration=True)
        return path
    except (OSError, ET.ParseError):
        return None


def main(argv=None) -> int:
    """The node's process (:func:`ltv_nodes.entry.main_for`), with a discovery profile that
    announces the bridge often; the profile copy is removed at exit.
    """
    from rclpy.executors import SingleThreadedExecutor
    from rclpy.signals import SignalHandlerOptions

    from ltv_nodes.entry import main_for

    profile = fast_discovery_profile()
    if profile:
        os.environ["FASTRTPS_DEFAULT_PROFILES_FILE"] = profile  # read when the participant is created
    try:
        return main_for(_node_class(), argv, executor_factory=SingleThreadedExecutor,
                        init_options={"signal_handler_options": SignalHandlerOptions.NO})
    finally:
        if profile:
            try:
                os.unlink(profile)
            except OSError:
                pass


if __name__ == "__main__":
    sys.exit(main())
