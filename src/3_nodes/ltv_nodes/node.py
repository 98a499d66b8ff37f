"""The base of every node: parameters, the blocks of the scenario, the contract's endpoints, the
rejection counters and the result file.

Each node is a thin adapter: it reads its parameters, builds the *same* blocks as the
in-process engine with :func:`ltv_assembly.build.build`, and moves data between the contract
topics and the blocks' ``step``.

Parameters (``--ros-args -p name:=value``): ``scenario`` (path of a scenario YAML; the
orchestrator passes the resolved copy in the run folder), ``seed`` (int), ``disperse`` (bool),
``mode`` (:class:`ltv_assembly.names.RunMode`: ``lockstep`` or ``realtime``), ``run_dir`` (where
the node writes ``node-<role>.json`` when it stops), ``gnc`` (``builtin`` or ``external``),
``allow_foreign``, ``observers``, ``use_sim_time``.

The life of a node: :meth:`LtvNode.run` waits for its matches and announces readiness
(:meth:`LtvNode.become_ready`, :mod:`ltv_nodes.readiness`); its first input starts the flight
(:meth:`LtvNode.start_flight`); it then spins until stopped, in real time on the wall clock
(:mod:`ltv_nodes.pacing`).  :func:`ltv_nodes.entry.main_for` runs it in its process.
"""
from __future__ import annotations

import json
import os
import time
import traceback
from enum import StrEnum
from pathlib import Path

import rclpy
from rclpy.node import Node

from ltv_assembly.build import build
from ltv_assembly.names import GncSource, RunMode
from ltv_assembly.scenario import load
from ltv_msgs_py import contract
from ltv_msgs_py.ros import qos_profile, topic_class
from ltv_nodes.pacing import run_paced
from ltv_nodes.readiness import Announcer, wait_for_late_readers, wait_until_matched
from ltv_nodes.timing import TimingStats
from ltv_nodes.trust import PublisherTrust


class LtvNode(Node):
    """Base class: parameters, the blocks of the scenario, the contract's endpoints, rejection
    counters, result file.
    """

    role = "node"

    def __init__(self, stop: dict[str, bool] | None = None):
        super().__init__(f"ltv_{self.role}")
        self.declare_parameter("scenario", "")
        self.declare_parameter("seed", 0)
        self.declare_parameter("disperse", False)
        self.declare_parameter("mode", RunMode.LOCKSTEP.value)
        self.declare_parameter("run_dir", "")
        # --allow-foreign: publishers that were not in the graph at the readiness handshake do not stop
        # the run; their messages go through the same exact acceptance and are counted as foreign
        self.declare_parameter("allow_foreign", False)
        # observers that take part in the readiness handshake (comma-separated roles, e.g. the live
        # Rerun bridge): the plant starts the flight only when they have announced themselves too;
        # they read every data topic, so each node counts them among its matched readers
        self.declare_parameter("observers", "")
        self.observers = [r for r in str(self.get_parameter("observers").value).split(",") if r]
        scenario = self.get_parameter("scenario").value
        if not scenario:
            raise SystemExit(f"{self.get_name()}: parameter 'scenario' is required")
        self.cfg = load(scenario)
        self.seed = int(self.get_parameter("seed").value)
        self.mode = self.choice("mode", RunMode)
        self.run_dir = self.get_parameter("run_dir").value
        self.system, self.rngs = build(self.cfg, self.seed, disperse=bool(self.get_parameter("disperse").value))
        self.base_period = self.system.plant.period_s
        self.declare_parameter("gnc", GncSource.BUILTIN.value)
        self.gnc_kind = self.choice("gnc", GncSource)
        self.qos = qos_profile(contract.QOS_LOCKSTEP)
        self._pubs: dict = {}  # key -> (publisher, expected matched subscribers)
        self._subs: list = []  # (key, subscription, expected matched publishers)
        self.announcer: Announcer | None = None  # readiness announcements (every node but the plant)
        self.startup_error: str | None = None  # why the graph did not come up (TimeoutError), if it did not
        self.allow_foreign = bool(self.get_parameter("allow_foreign").value)
        self.rejected: dict[str, int] = {}
        self.rejected_kinds: dict[str, dict[str, int]] = {}  # key -> {malformed|off_tick|duplicate: n}
        self.trust = PublisherTrust(self)  # the publishers of the inputs at the flight start; foreign messages
        self.timing: TimingStats | None = None
        self.done = False
        self.failure: BaseException | None = None  # set by a failing callback; the node then exits non-zero
        self.stop: dict[str, bool] = {"flag": False} if stop is None else stop
        """The process's stop request: set by SIGINT/SIGTERM (:func:`ltv_nodes.entry.main_for` constructs the
        node with the request its signal handlers set; a fresh one without it) or by a failing callback;
        :meth:`run` ends when set."""
        self.busy_s = 0.0  # wall time spent inside this node's callbacks (for the tick-time breakdown)
        self.callbacks = 0

    # -- the node's life: ready, then spin (real time: at wall-clock deadlines) ----
    realtime_period_s: float | None = None
    """Period of :meth:`on_realtime_tick` in real-time mode (None: the node only reacts to messages)."""

    def choice(self, name: str, vocabulary: type[StrEnum]) -> StrEnum:
        """Read the string parameter ``name`` as a member of ``vocabulary``.

        Parameters
        ----------
        name : str
            The declared parameter.
        vocabulary : type[StrEnum]
            Its closed set of values.

        Returns
        -------
        StrEnum
            The member that the parameter names.

        Raises
        ------
        SystemExit
            When the parameter names no member (the message lists the allowed values).
        """
        value = self.get_parameter(name).value
        if value not in tuple(vocabulary):
            allowed = " or ".join(f"'{m}'" for m in vocabulary)
            raise SystemExit(f"{self.get_name()}: parameter {name!r} must be {allowed}, got {value!r}")
        return vocabulary(value)

    def on_realtime_tick(self) -> None:
        """Called every ``realtime_period_s`` of wall time in real-time mode."""

    def run(self, executor, stop) -> None:
        """Announce readiness, then spin until ``stop["flag"]`` (in real time at wall-clock deadlines)."""
        self.become_ready()
        if self.mode != RunMode.LOCKSTEP and self.realtime_period_s is not None:
            self.timing = TimingStats(self.realtime_period_s)

            def on_tick():
                self.timing.tick()
                self.on_realtime_tick()

            run_paced(executor, self.realtime_period_s, on_tick, lambda: stop["flag"])
            return
        while not stop["flag"]:
            executor.spin_once(timeout_sec=0.1)

    def shutdown(self) -> None:
        """Before the result is written: deliver what the node published (reliable writers)."""
        self.flush([p for p, _n in self._pubs.values()])

    def check_stop(self) -> None:
        """Raise KeyboardInterrupt when the node is asked to stop (in the waits before the flight)."""
        if self.stop["flag"]:
            raise KeyboardInterrupt

    # -- readiness and the start of the flight --------------------------------
    def become_ready(self, timeout_s: float = 120.0) -> None:
        """Wait until every publisher and subscription of the node is matched, then (every node but
        the plant) announce readiness until the flight starts (:mod:`ltv_nodes.readiness`).
        """
        if self.role != "plant" and self.announcer is None:
            self.announcer = Announcer(self, self.role)
        pubs = dict(self._pubs)
        if self.announcer is not None:
            pubs["ready"] = (self.announcer.publisher, self.announcer.expected_readers)
        wait_until_matched(self, pubs, self._subs, timeout_s)
        self.get_logger().info("connected")
        if self.announcer is not None:
            self.announcer.start()

    @property
    def announcing(self) -> bool:
        """True while the node announces readiness: the flight has not started yet."""
        return self.announcer is not None and self.announcer.active

    def start_flight(self) -> None:
        """The node's first input has come, so the flight has started: stop announcing, wait for the
        readers that joined late, and trust the publishers matched now.
        """
        self.stop_announcing()
        self.wait_for_late_readers()
        self.trust_current_publishers()

    def stop_announcing(self) -> None:
        """End the readiness announcements."""
        if self.announcer is not None:
            self.announcer.stop()

    def wait_for_late_readers(self, timeout_s: float = contract.LATE_READER_WAIT_S) -> None:
        """Before the first output: every reader that the ROS graph shows on our topics must be
        matched by our writers too (:func:`ltv_nodes.readiness.wait_for_late_readers`).
        """
        wait_for_late_readers(self, self._pubs, timeout_s)

    def trust_current_publishers(self) -> None:
        """Fix the publishers of the node's input topics (:class:`ltv_nodes.trust.PublisherTrust`)."""
        self.trust.fix(self._subs)

    # -- contract endpoints ------------------------------------------------------
    def publisher(self, key: str, expect: int | None = None):
        """A publisher on a contract topic; ``expect`` matched subscribers (default: the contract's list)."""
        pub = self.create_publisher(topic_class(key), contract.TOPIC[key].name, self.qos)
        self._pubs[key] = (pub, len(contract.TOPIC[key].subscribers) if expect is None else expect)
        return pub

    def subscription(self, key: str, callback, expect: int = 1, raw: bool = False, starts_flight: bool = True):
        """A subscription on a contract topic; ``expect`` matched publishers before the node is ready.

        The node's first message on a topic that ``starts_flight`` starts the flight (:meth:`start_flight`;
        False for a topic whose publisher may send before the flight).  Every message goes
        through the foreign-publisher check first (:class:`ltv_nodes.trust.PublisherTrust`; the
        callback still applies the exact acceptance to it); the callback runs as
        :meth:`as_callback` makes it.
        """
        holder: list = []

        def on_message(msg):
            if starts_flight and self.announcing:
                self.start_flight()
            if holder:
                self.trust.check(key, holder[0])
            return callback(msg)

        sub = self.create_subscription(topic_class(key), contract.TOPIC[key].name, self.as_callback(on_message),
                                       self.qos, raw=raw)
        holder.append(sub)
        self._subs.append((key, sub, expect))
        return sub

    # -- callbacks: timed, and a failure ends the node -----------------------------
    def as_callback(self, function):
        """``function`` as a callback of this node: timed (:meth:`timed`), and a failure ends the node
        (:meth:`ending_on_failure`).
        """
        return self.timed(self.ending_on_failure(function))

    def timed(self, function):
        """Wrap ``function`` so that its wall time is added to ``busy_s`` and its calls to ``callbacks``."""
        clock = time.perf_counter

        def wrapper(*args):
            t0 = clock()
            try:
                return function(*args)
            finally:
                self.busy_s += clock() - t0
                self.callbacks += 1

        return wrapper

    def ending_on_failure(self, function):
        """Wrap ``function`` so that an exception it raises is logged, kept in ``failure`` and ends the
        node (the stop request is set; the process exits with ``NodeExit.CALLBACK_FAILED``).
        """

        def wrapper(*args):
            try:
                return function(*args)
            except Exception as exc:  # noqa: BLE001 - a failing callback ends the node, loudly
                self.get_logger().fatal(f"{self.get_name()}: callback failed: {exc!r}\n{traceback.format_exc()}")
                self.failure = exc
                self.stop["flag"] = True
                return None

        return wrapper

    def reject(self, key: str, exc, kind: str = "malformed") -> None:
        """Count (and log, rate-limited) a rejected message; it is never used and answers no tick.

        ``kind``: ``malformed`` (violates the contract), ``off_tick`` (a valid message stamped for
        another tick than the one the node waits for), ``duplicate`` (for a tick already answered).
        """
        n = self.rejected.get(key, 0) + 1
        self.rejected[key] = n
        kinds = self.rejected_kinds.setdefault(key, {})
        kinds[kind] = kinds.get(kind, 0) + 1
        if n <= 3 or n % 1000 == 0:
            self.get_logger().warning(f"rejected message #{n} on {contract.TOPIC[key].name} ({kind}): {exc}")

    def ticks(self, rate_key: str) -> int:
        """Plant ticks per tick of the block whose rate is ``rates.<rate_key>``."""
        hz = self.cfg["rates"][rate_key]
        return int(round(self.cfg["rates"]["plant_hz"] / hz))

    def flush(self, pubs, timeout_s: float = 2.0) -> None:
        """Wait (at most ``timeout_s`` each) until the readers have acknowledged what ``pubs`` sent."""
        for p in pubs:
            try:
                p.wait_for_all_acked(rclpy.duration.Duration(seconds=timeout_s))
            except Exception:  # noqa: BLE001 - best effort at shutdown
                pass

    # -- the result file -------------------------------------------------------------
    def result(self) -> dict:
        """What the node reports in ``node-<role>.json``."""
        out = {"node": self.role, "rejected": dict(self.rejected), "rejected_kinds": self.rejected_kinds,
               "foreign": dict(self.trust.foreign), "foreign_publishers": self.trust.foreign_publishers,
               "busy_s": self.busy_s, "callbacks": self.callbacks,
               "ready_announcements": self.announcer.count if self.announcer is not None else 0,
               "startup_error": self.startup_error}
        if self.timing is not None:
            out["timing"] = self.timing.report()
        return out

    def write_result(self, extra: dict | None = None) -> None:
        """Write ``RUN_DIR/node-<role>.json`` (through a temporary file: a reader never sees half of it)."""
        if not self.run_dir:
            return
        data = self.result()
        if extra:
            data.update(extra)
        path = Path(self.run_dir) / f"node-{self.role}.json"
        tmp = path.with_suffix(".json.tmp")
        tmp.write_text(json.dumps(data, indent=2, allow_nan=True))
        os.replace(tmp, path)
