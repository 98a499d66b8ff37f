"""Shared plumbing of the ROS 2 nodes: parameters, blocks, matching, counters, timing.

Each node is a thin adapter: it reads its parameters, builds the *same* blocks
as the in-process engine with :func:`ltv_assembly.build.build`, and moves data between
the contract topics and the blocks' ``step``.

Parameters (``--ros-args -p name:=value``):
``scenario`` (path of a scenario YAML; the orchestrator passes the resolved
copy in the run folder), ``seed`` (int), ``disperse`` (bool), ``mode``
(``lockstep`` or ``realtime``), ``run_dir`` (where the node writes
``node-<name>.json`` when it stops), ``use_sim_time``.
"""
from __future__ import annotations

import json
import math
import os
import signal
import time
from pathlib import Path

import rclpy
from rclpy.executors import ExternalShutdownException, SingleThreadedExecutor
from rclpy.node import Node

from ltv_assembly.build import build
from ltv_assembly.scenario import load
from ltv_msgs_py import contract
from ltv_msgs_py.contract import MalformedMessage
from ltv_msgs_py.ros import qos_profile, topic_class

LOCKSTEP, REALTIME = "lockstep", "realtime"
EXIT_STARTUP = 4
"""Exit code of a node whose graph did not come up in time (its result file has ``startup_error``)."""


class TimingStats:
    """Wall-clock periods of a periodic callback: jitter percentiles and missed deadlines."""

    def __init__(self, period_s: float):
        self.period_s = period_s
        self.last: float | None = None
        self.periods: list[float] = []

    def tick(self) -> None:
        now = time.perf_counter()
        if self.last is not None:
            self.periods.append(now - self.last)
        self.last = now

    def report(self) -> dict:
        if not self.periods:
            return {"samples": 0}
        import numpy as np

        p = np.array(self.periods)
        return {
            "samples": int(p.size),
            "period_s": self.period_s,
            **ms_percentiles("jitter", np.abs(p - self.period_s)),
            "missed_deadlines": int(np.sum(p > 1.5 * self.period_s)),
        }


def ms_percentiles(name: str, seconds) -> dict:
    """``{name}_p50_ms``, ``{name}_p99_ms``, ``{name}_max_ms`` of durations given in seconds (not empty)."""
    import numpy as np

    a = np.asarray(seconds, dtype=float)
    return {f"{name}_p50_ms": float(np.percentile(a, 50) * 1e3), f"{name}_p99_ms": float(np.percentile(a, 99) * 1e3),
            f"{name}_max_ms": float(a.max() * 1e3)}


def take_queued(executor, limit_s: float, callbacks, finished=lambda: False, clock=time.perf_counter) -> bool:
    """Run the callbacks whose messages are already queued, without waiting for more (at most ``limit_s``;
    ``callbacks()`` counts the callbacks run).  Returns True when ``finished()`` became true."""
    end = clock() + limit_s
    while clock() < end:
        before = callbacks()
        executor.spin_once(timeout_sec=0.0)
        if finished():
            return True
        if callbacks() == before:
            break
    return False


PACER_MARGIN_S = 0.0008
"""How long before each real-time deadline :func:`run_paced` stops running callbacks and waits
on the clock instead (a callback of the graph takes 0.2-0.7 ms of Python here)."""
WAKE_UP_S = 0.0002
"""How much later than asked ``time.sleep`` returns on these machines (measured: 0.14-0.25 ms, p1-p99);
the pacer's sleep ends this much early so that the tick starts on its deadline.  Busy-waiting the
last fraction instead was measured worse (p99 0.4 ms, max 8 ms: a spinning process loses its core)."""


def wait_until(executor, deadline: float, finished, margin_s: float = PACER_MARGIN_S,
               clock=time.perf_counter, sleep=time.sleep) -> bool:
    """Serve the executor's callbacks until ``margin_s`` before the wall-clock ``deadline``, then sleep
    the rest (ending :data:`WAKE_UP_S` early, so that the caller goes on at the deadline).  Returns True
    as soon as ``finished()`` is true after a callback (the caller stops), else False at the deadline.
    A deadline already past returns at once.  ``clock`` and ``sleep`` as in :func:`run_paced`."""
    t_serve = deadline - margin_s
    while True:
        remaining = t_serve - clock()
        if remaining <= 0.0:
            break
        executor.spin_once(timeout_sec=remaining)
        if finished():
            return True
    spare = deadline - clock() - WAKE_UP_S
    if spare > 0.0:
        sleep(spare)
    return False


def run_paced(executor, period_s: float, tick, finished, idle=None, margin_s: float = PACER_MARGIN_S,
              clock=time.perf_counter, sleep=time.sleep) -> None:
    """Call ``tick()`` at the absolute wall-clock deadlines t0 + k ``period_s`` until ``finished()``
    (or ``tick()`` returns False), servicing the executor's callbacks in between.

    The real-time loop of the plant and the RCS.  An rclpy timer fires when the executor next
    looks, after whatever callback is running, so its period wanders by milliseconds; here the
    callbacks run only until ``margin_s`` before the deadline, the rest is slept (ending
    :data:`WAKE_UP_S` early, :func:`wait_until`), and the tick starts on time.  A late tick is run at once; deadlines
    missed by more than a period are skipped (as an rcl timer skips them): real time is kept and
    ticks are lost (the node's TimingStats count them as missed deadlines).  ``idle()`` (True: stop) runs once
    per period, half a period before the next deadline: after the tick's messages have gone
    round the graph (a graph query right after a publish delays its delivery by milliseconds).
    ``clock`` and ``sleep`` are the wall clock's (a test passes simulated ones)."""
    deadline = clock() + period_s
    while not finished():
        if idle is not None:
            if wait_until(executor, deadline - 0.5 * period_s, finished, 0.0, clock, lambda s: None) or idle():
                return
        if wait_until(executor, deadline, finished, margin_s, clock, sleep):
            return
        if tick() is False:
            return
        deadline += period_s
        late = clock() - deadline
        if late > period_s:  # deadlines missed by more than a period are skipped
            deadline += math.floor(late / period_s) * period_s


class PhaseLock:
    """When an event-driven node answers tick k in real time: at a fixed delay after the plant's
    deadline of tick k, not whenever its inputs happen to come in.

    The plant publishes tick k at its wall-clock deadline d0 + k T (``period_s``: the plant's
    period, T); the inputs of tick k reach this node a chain's latency later, which varies from tick
    to tick with the other processes' scheduling.  ``offset`` is the least of (arrival - k T) over the
    last ``window`` ticks observed (ticks of this node, not plant ticks): the plant's grid plus the
    chain's least latency on the wall clock.  ``due(k)`` = offset + k T + ``margin_s``: the inputs of
    a tick arrive within the margin of their least latency at a quiet hour, so the answers keep the
    plant's period and the variation of the chain before this node does not reach its output.

    An input that arrives after its tick's due time is answered at once, late (:attr:`late`; the
    arrival is when this node takes the message, so its own delays count too).  When the plant skips
    deadlines its grid moves on by whole periods: :data:`RESYNC_TICKS` ticks in a row more than half a
    period after the least latency, and agreeing on the new grid to within half a period, mean a new
    grid, and the window restarts from them (:attr:`resyncs`) instead of answering late until the old
    grid has left the window.  (Ticks that this node takes together after it was held up are behind
    by different whole periods: they are late, not a new grid.)"""

    RESYNC_TICKS = 3

    def __init__(self, period_s: float, margin_s: float, window: int = 50):
        from collections import deque

        self.period_s, self.margin_s = period_s, margin_s
        self.offsets = deque(maxlen=window)
        self.offset: float | None = None
        self.late = 0  # ticks whose inputs were complete only after their due time
        self.resyncs = 0  # times the window restarted on a plant grid moved on by skipped deadlines
        self.spread: list[float] = []  # per tick: how much later than the least latency its inputs came [s]
        self._behind: list[float] = []  # the offsets of the last ticks in a row more than T/2 above the least
        self.lateness: list[float] = []  # per answer: how long after its due time it was made [s]

    def observe(self, k: int, arrival: float) -> None:
        """The inputs of tick k were complete at wall time ``arrival``."""
        due = self.due(k)
        late = due is not None and arrival > due
        x = arrival - k * self.period_s
        if self.offset is not None:
            if x - self.offset > 0.5 * self.period_s:
                # behind the grid: the plant's grid moved on (its ticks agree on the new one), or this node was
                # held up and takes several ticks at once (their offsets differ by whole periods: no new grid)
                if self._behind and abs(x - self._behind[0]) >= 0.5 * self.period_s:
                    self._behind.clear()
                self._behind.append(x)
                if len(self._behind) >= self.RESYNC_TICKS:  # the plant's grid has moved on
                    behind = list(self._behind)
                    self._behind.clear()
                    self.offsets.clear()
                    self.offsets.extend(behind)
                    self.offset = min(behind)
                    self.resyncs += 1
                    # this tick is held to its due time on the new grid (not late); the spread of the ticks that
                    # showed the new grid is measured on it
                    self.spread[len(self.spread) - len(behind) + 1:] = [b - self.offset for b in behind[:-1]]
                    self.spread.append(x - self.offset)
                    return
            else:
                self._behind.clear()
            self.spread.append(max(0.0, x - self.offset))
        if late:
            self.late += 1
        if len(self.offsets) == self.offsets.maxlen and self.offsets[0] == self.offset:
            self.offsets.append(x)
            self.offset = min(self.offsets)  # the least one leaves the window
        else:
            self.offsets.append(x)
            self.offset = x if self.offset is None else min(self.offset, x)

    def report(self) -> dict:
        """The margin, the late ticks, the resyncs, the spread of the inputs' latency above the least (p50,
        p99, max; over ``ticks`` ticks) and how long after their due time the answers were made."""
        out = {"margin_ms": self.margin_s * 1e3, "late_inputs": self.late, "resyncs": self.resyncs,
               "ticks": len(self.spread)}
        for name, values in (("spread", self.spread), ("answer_lateness", self.lateness)):
            if values:
                out.update(ms_percentiles(name, values))
        return out

    def due(self, k: int) -> float | None:
        """Wall time at which to answer tick k (None before any tick was observed: at once)."""
        if self.offset is None:
            return None
        return self.offset + k * self.period_s + self.margin_s


DRAIN_S = 0.0005
"""How long :func:`run_phase_locked` at most takes the messages already queued before it answers."""


def run_phase_locked(executor, lock: PhaseLock, newest, answer, finished, callbacks,
                     clock=time.perf_counter, sleep=time.sleep) -> None:
    """The real-time loop of a node that answers each tick at its due time (:class:`PhaseLock`).

    ``newest()`` is the newest complete tick not answered yet (None: none; the subscriptions' callbacks,
    served by ``executor``, make ticks complete and ``lock.observe`` them); ``answer(k)`` answers it.
    Until a tick's due time the callbacks are served (:func:`wait_until`); at the due time the messages
    already queued are taken first (``callbacks()`` counts the callbacks run; at most :data:`DRAIN_S`),
    so that a node behind answers the newest complete tick, not each tick of its backlog in turn, and a
    newer tick waits for its own due time.  Stops when ``finished()``; a stop during a wait answers
    nothing.  ``clock`` and ``sleep`` as in :func:`run_paced`."""
    waited = due = answered = None
    while not finished():
        k = newest()
        if k is None or k == answered:  # (an answer that did not take the tick: never answered twice)
            executor.spin_once(timeout_sec=0.05)
            continue
        if waited != k:
            waited = k
            due = lock.due(k)
            if due is not None and wait_until(executor, due, finished, clock=clock, sleep=sleep):
                return
        if take_queued(executor, DRAIN_S, callbacks, finished, clock):  # a newer complete tick supersedes k
            return
        if newest() != k:
            continue  # a newer tick: its own due time (at once if past)
        if due is not None:
            lock.lateness.append(clock() - due)  # the answer's delay: waking up, or inputs after the due time
        answered = k
        answer(k)


class LtvNode(Node):
    """Base class: parameters, the blocks of the scenario, rejection counters, result file."""

    role = "node"

    def __init__(self):
        super().__init__(f"ltv_{self.role}")
        self.declare_parameter("scenario", "")
        self.declare_parameter("seed", 0)
        self.declare_parameter("disperse", False)
        self.declare_parameter("mode", LOCKSTEP)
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
        self.mode = self.get_parameter("mode").value
        if self.mode not in (LOCKSTEP, REALTIME):
            raise SystemExit(f"{self.get_name()}: parameter 'mode' must be 'lockstep' or 'realtime', got {self.mode!r}")
        self.run_dir = self.get_parameter("run_dir").value
        self.system, self.rngs = build(self.cfg, self.seed, disperse=bool(self.get_parameter("disperse").value))
        self.base_period = self.system.plant.period_s
        self.declare_parameter("gnc", "builtin")
        self.gnc_kind = self.get_parameter("gnc").value  # 'builtin' or 'external'
        self.qos = qos_profile(contract.QOS_LOCKSTEP)
        self._pubs: dict = {}  # key -> (publisher, expected matched subscribers)
        self._subs: list = []  # (key, subscription, expected matched publishers)
        self._ready_pub = None
        self._ready_timer = None
        self.announcements = 0  # readiness messages this node sent
        self.startup_error: str | None = None  # why the graph did not come up (TimeoutError), if it did not
        self.allow_foreign = bool(self.get_parameter("allow_foreign").value)
        self.rejected: dict[str, int] = {}
        self.rejected_kinds: dict[str, dict[str, int]] = {}  # key -> {malformed|off_tick|duplicate: n}
        # messages that arrived while a publisher the node did not see at the flight start was matched
        # on the topic (rclpy gives no publisher id per message, so these are "seen with a foreigner")
        self.foreign: dict[str, int] = {}
        self.foreign_publishers: dict[str, list[str]] = {}
        self._trusted: dict[str, int] | None = None  # matched publishers per topic at the flight start
        self._foreign_matched: dict[str, int] = {}
        self.timing: TimingStats | None = None
        self.done = False
        self.failure: BaseException | None = None  # set by a failing callback; the node then exits non-zero
        self.busy_s = 0.0  # wall time spent inside this node's callbacks (for the tick-time breakdown)
        self.callbacks = 0

    # -- the node's life: ready, then spin (real time: a wall-clock timer) ------
    realtime_period_s: float | None = None
    """Period of :meth:`on_realtime_tick` in real-time mode (None: the node only reacts to messages)."""

    def on_realtime_tick(self) -> None:
        """Called every ``realtime_period_s`` of wall time in real-time mode."""

    def run(self, executor, stop) -> None:
        """Announce readiness, then spin until stopped (in real time with a wall-clock timer)."""
        self.become_ready()
        if self.mode != LOCKSTEP and self.realtime_period_s is not None:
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

    # -- contract helpers ----------------------------------------------------
    def publisher(self, key: str, expect: int | None = None):
        """A publisher on a contract topic; ``expect`` matched subscribers (default: the contract's list)."""
        pub = self.create_publisher(topic_class(key), contract.TOPIC[key].name, self.qos)
        self._pubs[key] = (pub, len(contract.TOPIC[key].subscribers) if expect is None else expect)
        return pub

    def subscription(self, key: str, callback, expect: int = 1, raw: bool = False):
        """A subscription on a contract topic; ``expect`` matched publishers before the node is ready.

        Every message first goes through the foreign check: when more publishers are matched on the
        topic than at the flight start, the message is counted in ``foreign`` (the callback still
        applies the exact acceptance to it; the plant's graph monitor ends the run)."""
        holder: list = []

        def guarded(msg):
            if self._trusted is not None and holder:
                n = holder[0].get_publisher_count()
                if n > self._trusted.get(key, n):
                    self.note_foreign(key, n)
            return callback(msg)

        sub = self.create_subscription(topic_class(key), contract.TOPIC[key].name, self.timed(guarded), self.qos,
                                       raw=raw)
        holder.append(sub)
        self._subs.append((key, sub, expect))
        return sub

    def trust_current_publishers(self) -> None:
        """Fix the publishers of the node's input topics: called when the flight starts."""
        self._trusted = {k: s.get_publisher_count() for k, s, _n in self._subs}

    def note_foreign(self, key: str, matched: int) -> None:
        self.foreign[key] = self.foreign.get(key, 0) + 1
        if self._foreign_matched.get(key) != matched:  # name the newcomers once per change
            self._foreign_matched[key] = matched
            name = contract.TOPIC[key].name
            try:
                names = sorted({_fqn(i) for i in self.get_publishers_info_by_topic(name)})
            except Exception:  # noqa: BLE001 - a graph query must never kill the node
                names = []
            own = {f"/ltv_{r}" for r in contract.NODES}
            self.foreign_publishers[name] = [n for n in names if n not in own] or ["(unnamed)"]
            self.get_logger().error(f"unexpected publisher(s) on {name}: {self.foreign_publishers[name]}")

    def become_ready(self, timeout_s: float = 120.0) -> None:
        """Wait until every publisher and subscription of the node is matched (DDS discovery, both
        directions), then announce readiness on /ltv/sync/ready every READY_PERIOD_S until the
        first input arrives.  The plant starts the flight only when every node is ready, so no
        first message can be lost to a reader that had not yet discovered its writer."""
        deadline = time.monotonic() + timeout_s
        next_report = time.monotonic() + 5.0
        ready_cls = topic_class("ready")
        if self.role != "plant" and self._ready_pub is None:
            # created before the wait, and matched with all its readers (plant, recorder) like any other
            # publisher, so that the recorder records the announcements too
            self._ready_pub = self.create_publisher(ready_cls, contract.TOPIC["ready"].name,
                                                    qos_profile(contract.QOS_READY))
        pubs = dict(self._pubs)
        if self._ready_pub is not None:
            readers = contract.TOPIC["ready"].subscribers  # the recorder's own reader matches at once: it
            pubs["ready"] = (self._ready_pub, 1 if self.role in readers else len(readers))  # waits for no plant
        while True:
            missing = [f"{contract.TOPIC[k].name} has {p.get_subscription_count()}/{n} subscribers"
                       for k, (p, n) in pubs.items() if p.get_subscription_count() < n]
            missing += [f"{contract.TOPIC[k].name} has {s.get_publisher_count()}/{n} publishers"
                        for k, s, n in self._subs if s.get_publisher_count() < n]
            if not missing:
                break
            if time.monotonic() > deadline:
                raise TimeoutError(f"{self.get_name()}: not connected after {timeout_s:g} s: " + "; ".join(missing))
            self.check_stop()
            if time.monotonic() > next_report:
                next_report += 5.0
                self.get_logger().info("waiting for: " + "; ".join(missing))
            time.sleep(0.002)
        self.get_logger().info("connected")
        if self.role == "plant":
            return
        msg = ready_cls()
        msg.data = self.role

        def announce():
            self._ready_pub.publish(msg)
            self.announcements += 1

        announce()
        self._ready_timer = self.wall_timer(contract.READY_PERIOD_S, announce)

    def wall_timer(self, period_s: float, callback):
        """A timer on the steady (wall) clock, whatever use_sim_time says: readiness and real-time loops."""
        from rclpy.clock import Clock, ClockType

        return self.create_timer(period_s, callback, clock=Clock(clock_type=ClockType.STEADY_TIME))

    def check_stop(self) -> None:
        stop = getattr(self, "stop", None)
        if stop is not None and stop["flag"]:
            raise KeyboardInterrupt

    def wait_for_late_readers(self, timeout_s: float = contract.LATE_READER_WAIT_S) -> None:
        """Before the first output: every reader that the ROS graph shows on our topics (an
        observer such as the live Rerun bridge, or an external GNC, that joined after this node
        announced itself) must be matched by our writers too, or its first messages are lost."""
        deadline = time.monotonic() + timeout_s
        for key, (pub, _n) in self._pubs.items():
            name = contract.TOPIC[key].name
            while pub.get_subscription_count() < self.count_subscribers(name) and time.monotonic() < deadline:
                time.sleep(0.002)

    def stop_announcing(self) -> None:
        if self._ready_timer is not None:
            self._ready_timer.cancel()
            self.destroy_timer(self._ready_timer)
            self._ready_timer = None

    def timed(self, callback):
        """Wrap a callback so that its wall time is added to ``busy_s``."""
        clock = time.perf_counter

        def wrapper(*args):
            t0 = clock()
            if self._ready_timer is not None:
                self.stop_announcing()
                self.wait_for_late_readers()
                self.trust_current_publishers()
            try:
                return callback(*args)
            except Exception as exc:  # noqa: BLE001 - a failing callback ends the node, loudly
                import traceback

                self.get_logger().fatal(f"{self.get_name()}: callback failed: {exc!r}\n{traceback.format_exc()}")
                self.failure = exc
                if getattr(self, "stop", None) is not None:
                    self.stop["flag"] = True
            finally:
                self.busy_s += clock() - t0
                self.callbacks += 1

        return wrapper

    def reject(self, key: str, exc, kind: str = "malformed") -> None:
        """Count (and log, rate-limited) a rejected message; it is never used and answers no tick.

        ``kind``: ``malformed`` (violates the contract), ``off_tick`` (a valid message stamped for
        another tick than the one the node waits for), ``duplicate`` (for a tick already answered)."""
        n = self.rejected.get(key, 0) + 1
        self.rejected[key] = n
        kinds = self.rejected_kinds.setdefault(key, {})
        kinds[kind] = kinds.get(kind, 0) + 1
        if n <= 3 or n % 1000 == 0:
            self.get_logger().warning(f"rejected message #{n} on {contract.TOPIC[key].name} ({kind}): {exc}")

    def ticks(self, rate_key: str) -> int:
        hz = self.cfg["rates"][rate_key]
        return int(round(self.cfg["rates"]["plant_hz"] / hz))

    def flush(self, pubs, timeout_s: float = 2.0) -> None:
        for p in pubs:
            try:
                p.wait_for_all_acked(rclpy.duration.Duration(seconds=timeout_s))
            except Exception:  # noqa: BLE001 - best effort at shutdown
                pass

    def result(self) -> dict:
        out = {"node": self.role, "rejected": dict(self.rejected), "rejected_kinds": self.rejected_kinds,
               "foreign": dict(self.foreign), "foreign_publishers": self.foreign_publishers,
               "busy_s": self.busy_s, "callbacks": self.callbacks, "ready_announcements": self.announcements,
               "startup_error": self.startup_error}
        if self.timing is not None:
            out["timing"] = self.timing.report()
        return out

    def write_result(self, extra: dict | None = None) -> None:
        if not self.run_dir:
            return
        data = self.result()
        if extra:
            data.update(extra)
        path = Path(self.run_dir) / f"node-{self.role}.json"
        tmp = path.with_suffix(".json.tmp")
        tmp.write_text(json.dumps(data, indent=2, allow_nan=True))
        os.replace(tmp, path)


def _fqn(info) -> str:
    ns = info.node_namespace.rstrip("/")
    return f"{ns}/{info.node_name}"


def make_executor():
    """The executor of every node: rclpy's EventsExecutor (Jazzy, C++ event queue) when
    available -- measured several times cheaper per callback than the wait-set based
    SingleThreadedExecutor -- else the SingleThreadedExecutor.  LTV_EXECUTOR=single forces the latter."""
    if os.environ.get("LTV_EXECUTOR", "events") == "events":
        try:
            from rclpy.experimental import EventsExecutor

            return EventsExecutor()
        except ImportError:
            pass
    return SingleThreadedExecutor()


def main_for(node_cls, argv=None, executor_factory=make_executor, init_options: dict | None = None) -> int:
    """Entry point of every node process: init, construct, ``run(executor, stop)`` until
    SIGINT/SIGTERM (or the node ends), ``shutdown()``, ``write_result()``; returns the exit code
    (3 when a callback failed, a SystemExit's code)."""
    rclpy.init(args=argv, **(init_options or {}))
    node = None
    code = 0
    stop = {"flag": False}

    def _stop(signum, frame):  # noqa: ARG001
        stop["flag"] = True

    signal.signal(signal.SIGTERM, _stop)
    signal.signal(signal.SIGINT, _stop)
    try:
        node = node_cls()
        executor = executor_factory()
        executor.add_node(node)
        node.stop = stop
        node.run(executor, stop)
        if getattr(node, "failure", None) is not None:
            code = 3
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    except TimeoutError as exc:  # the graph never came up: one clear line, no traceback (see EXIT_STARTUP)
        code = EXIT_STARTUP
        if node is not None:
            node.startup_error = str(exc)
            node.get_logger().error(str(exc))
        else:
            print(exc, flush=True)
    except SystemExit as exc:
        code = exc.code if isinstance(exc.code, int) else 2
        if not isinstance(exc.code, int):
            print(exc.code, flush=True)
    finally:
        if node is not None:
            try:
                node.shutdown()
            finally:
                node.write_result()
                node.destroy_node()
        if rclpy.ok():
            rclpy.shutdown()
    return code
