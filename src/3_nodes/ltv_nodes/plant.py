"""ROS 2 node of the 6DOF plant: a thin adapter around :class:`ltv_plant.plant.Plant`.

Lockstep (default): the plant is the master clock.  At tick k it publishes
the truth state (first: the sensors and the RCS wait for it), the truth pose and /clock at t_k,
then waits until every node due at tick k has answered (wind from the sensors node, the GNC command, the
RCS thruster states), and only then integrates to t_{k+1}.  Real time: a wall
timer at the plant rate steps with the latest inputs.

Watchdog and failsafe: when no valid GNC command arrives for ``gnc_timeout_s``
(wall seconds while waiting in lockstep, simulated seconds in real time) the
plant applies the failsafe -- engine throttle 0 (flight termination), gimbals
centred, RCS thrusters off -- keeps integrating (ballistic fall) to touchdown
or the scenario timeout, and the run ends with status ``gnc_timeout``.

Exact acceptance (lockstep): waiting for tick k, the plant accepts only the
first valid message stamped for tick k on each input topic due at k.  Anything
else -- malformed (wrong layout, length, stamp, NaN/inf, out of range), stamped
for another tick, a second message for tick k -- is rejected, counted, and
answers nothing: the plant keeps waiting for the valid message, up to the
watchdog.  So the watchdog fires on the absence of *valid* commands.

Graph integrity monitor: at the readiness handshake the plant fixes the
publishers (node names, endpoint GIDs) of every contract topic; an unexpected
publisher during the flight stops it with status ``intrusion`` naming the node
and the topic (``allow_foreign``: recorded, not stopped).  See docs/trust.md.
"""
from __future__ import annotations

import math
import sys
import time

from ltv_assembly.names import GncSource, RunMode
from ltv_assembly.run_constants import constants_values
from ltv_assembly.wiring import initial_controls, plant_controls, step_faults, step_retargets
from ltv_gnc.reference_phase import descent_start_of
from ltv_msgs_py import contract
from ltv_msgs_py.contract import (
    COMMAND,
    CONSTANTS,
    FAULTS,
    STAMP_INDEX,
    TARGET,
    THRUSTERS,
    TRUTH,
    WIND,
    MalformedMessage,
)
from ltv_msgs_py.ros import (
    array_bytes,
    checked_tick,
    clock_bytes,
    pose_bytes,
    qos_profile,
    read_array_bytes,
    topic_class,
)
from ltv_nodes.entry import main_for
from ltv_nodes.node import LtvNode
from ltv_nodes.pacing import run_paced
from ltv_nodes.timing import TimingStats, ms_percentiles
from ltv_plant.dynamics import POSITION, QUATERNION

INPUT_LAYOUTS = {"wind": WIND, "command": COMMAND, "thrusters": THRUSTERS}
EXTERNAL_GRACE_S = contract.EXTERNAL_GRACE_S
COMMAND_FIELDS = ("throttle_cmd", "gimbal_n_cmd", "gimbal_m_cmd")
WIND_SPAN = WIND.span("wind_x", "wind_z")
THRUSTER_SPAN = THRUSTERS.span("thruster_1", "thruster_4")
FULL_GRAPH_PERIOD_S = 1.0
"""The graph monitor reads the whole graph at least this often (wall seconds), counts or not."""


class PlantNode(LtvNode):
    role = "plant"

    def __init__(self, stop: dict[str, bool] | None = None):
        super().__init__(stop)
        self.declare_parameter("gnc_timeout_s", 5.0)
        self.declare_parameter("stall_timeout_s", 60.0)
        self.declare_parameter("startup_timeout_s", 120.0)
        self.declare_parameter("monitor_period_s", 0.05)
        self.gnc_timeout_s = float(self.get_parameter("gnc_timeout_s").value)
        self.stall_timeout_s = float(self.get_parameter("stall_timeout_s").value)
        self.startup_timeout_s = float(self.get_parameter("startup_timeout_s").value)
        self.monitor_period_s = float(self.get_parameter("monitor_period_s").value)
        for name in ("gnc_timeout_s", "stall_timeout_s", "startup_timeout_s", "monitor_period_s"):
            v = float(self.get_parameter(name).value)
            if not (math.isfinite(v) and 0.0 < v <= 1e6):
                raise SystemExit(f"plant: parameter {name!r} must be a number above 0 and at most 1e6, got {v!r}")
        self.awaiting: set[str] = set()  # the inputs the plant waits for at tick self.k (lockstep)
        self.endpoints: dict | None = None  # the graph fixed at the readiness handshake
        self.intrusion: dict | None = None
        self.foreign_endpoints: list[dict] = []
        self.extra_subscribers: list[dict] = []
        self._next_monitor = 0.0
        self._counts_seen: tuple[int, ...] | None = None  # the endpoint counts when the graph was last read
        self._next_full_graph = 0.0
        self.monitor_s = 0.0  # wall time in the graph monitor's queries
        self.full_graph_queries = 0
        self.plant = self.system.plant
        self.plant.prepare()  # the compiled kernels loaded before the flight, not at its first tick
        gmax = self.plant.model.actuators.gimbal_max_rad
        self.ranges = {"command": {"gimbal_n_cmd": (-gmax, gmax), "gimbal_m_cmd": (-gmax, gmax)}}
        truth_fed = self.system.truth_fed
        self.pub = {"truth_pose": self.publisher("truth_pose")}
        self.pub["clock"] = self.publisher("clock")
        # the RCS driver takes its ticks from the truth stamps in lockstep only
        self.pub["truth"] = self.publisher("truth", expect=len(contract.TOPIC["truth"].subscribers) + truth_fed
                                           - (self.mode != RunMode.LOCKSTEP))
        # faults (ltv_plant.faults): the plant steps the schedule and publishes the activity of each tick
        self.schedule = self.system.faults
        self.inputs = dict(INPUT_LAYOUTS)
        if self.schedule:
            self.pub["faults"] = self.publisher("faults", expect=len(contract.TOPIC["faults"].subscribers)
                                                - (self.gnc_kind != GncSource.BUILTIN))
        self.fs = self.schedule.initial_state() if self.schedule else None
        # retargets (ltv_gnc.retarget): the plant decides them on the truth, publishes the active target
        self.retargets = self.system.retargets
        if self.retargets:
            self.pub["target"] = self.publisher("target", expect=len(contract.TOPIC["target"].subscribers)
                                                - (self.gnc_kind != GncSource.BUILTIN))
        self.retarget_state = self.retargets.initial_state() if self.retargets else None
        self.target = None
        self.act = None
        # phase triggers and the descent yardstick follow the reference phase, stepped here on the truth
        # (never the GNC's status)
        self.reference_phase = self.system.reference_phase
        self.phase_state = self.reference_phase.initial_state()
        # its compiled kernels loaded now (one step, the result dropped), not at the flight's first tick: on a
        # cold cache, compiling them there holds the first tick for seconds
        self.reference_phase.step(0.0, self.phase_state, self.plant.initial_state().x)
        self.phase = 0
        self.inbox: dict[str, dict[int, tuple]] = {k: {} for k in self.inputs}
        self.latest: dict[str, tuple | None] = {k: None for k in self.inputs}
        for key in self.inputs:
            self.subscription(key, lambda raw, key=key: self.on_input(key, raw), raw=True)
        self.ready_nodes: set[str] = set()
        self.ready_received: dict[str, int] = {}  # announcements received, per role
        self.handshake: dict[str, str] = {}  # role -> 'announced' / 'grace' (an external GNC that did not announce)
        self.create_subscription(topic_class("ready"), contract.TOPIC["ready"].name, self.on_ready,
                                 qos_profile(contract.QOS_READY_COUNTING))
        # the end-of-run message (transient local: a GNC that subscribes late still gets it)
        self.end_pub = self.create_publisher(topic_class("end"), contract.TOPIC["end"].name,
                                             qos_profile(contract.QOS_END))
        self.end_reason: str | None = None
        # the run's constants, once, before the handshake (transient local: a GNC that joins later gets them)
        self.constants_pub = self.create_publisher(topic_class("constants"), contract.TOPIC["constants"].name,
                                                   qos_profile(contract.QOS_CONSTANTS))
        self.constants_pub.publish(array_bytes(CONSTANTS, constants_values(
            self.cfg, self.mode != RunMode.LOCKSTEP, self.gnc_timeout_s)))
        self.rt_counts = {"gnc_ticks_without_command": 0, "commands_late": 0}
        self.truth_wall: dict[int, float] = {}  # real time: when the truth of a GNC tick went out
        self.command_latency_s: list[float] = []  # real time: truth out -> the valid command of its tick in
        self.rt_command_k = -1  # real time: tick of the latest valid command
        self.n_sens, self.n_gnc, self.n_rcs = self.ticks("sensors_hz"), self.ticks("gnc_hz"), self.ticks("rcs_hz")
        self.ps = self.plant.initial_state()
        self.controls = initial_controls(self.ps.x)
        self.out = self.plant.output(self.ps, self.controls)
        self.k = 0
        self.max_acc = 0.0
        self.failsafe_at: float | None = None
        self.abort_reason: str | None = None
        self.last_command_t = 0.0
        self.wall0 = None
        self.wall_end = None
        self.interrupted = False
        self.physics_s = 0.0  # plant step (RK4) wall time
        self.publish_s = 0.0  # building and publishing the tick's messages

    # -- inputs --------------------------------------------------------------
    def on_ready(self, msg) -> None:
        self.ready_nodes.add(msg.data)
        self.ready_received[msg.data] = self.ready_received.get(msg.data, 0) + 1

    def on_input(self, key: str, raw: bytes) -> None:
        try:
            values = read_array_bytes(self.inputs[key], raw, self.ranges.get(key))
            k = checked_tick(values[STAMP_INDEX], self.base_period, self.inputs[key].name)
        except MalformedMessage as exc:
            self.reject(key, exc)  # answers nothing: the plant keeps waiting for a valid message
            return
        if self.mode == RunMode.LOCKSTEP:
            if k != self.k or key not in self.awaiting:
                self.reject(key, f"stamp for tick {k}, the plant waits for tick {self.k} "
                                 f"({', '.join(sorted(self.awaiting)) or 'nothing'})", "off_tick")
            elif k in self.inbox[key]:
                self.reject(key, f"a second message for tick {k}", "duplicate")
            else:
                self.inbox[key][k] = values
        else:
            if key == "command":
                if k < self.k:  # real time: the plant has already stepped past the tick it answers
                    self.rt_counts["commands_late"] += 1
                sent = self.truth_wall.pop(k, None)
                if sent is not None:
                    self.command_latency_s.append(time.perf_counter() - sent)
                if k < self.rt_command_k:
                    return  # an older command than the one applied: never goes back in time
                self.rt_command_k = k
                self.last_command_t = self.k * self.base_period
            self.latest[key] = values

    # -- outputs -------------------------------------------------------------
    def publish_tick(self) -> None:
        t = self.k * self.base_period
        out = self.out
        td = out.touchdown
        if self.schedule:
            self.fs, self.act = step_faults(self.schedule, self.k, self.fs, out.x, self.phase)
            due = self.k % self.n_sens == 0
            self.pub["faults"].publish(array_bytes(FAULTS, (
                t, 1.0 if due and self.schedule.pose_published(self.act) else 0.0,
                *self.schedule.values(self.act, t))))
        if self.retargets and self.k % self.n_gnc == 0:  # the target active from this GNC tick on
            self.retarget_state, self.target = step_retargets(self.retargets, t, self.retarget_state, out.x,
                                                              self.phase_state)
            acted = sum(f is not None for f in self.retarget_state.fired)
            self.pub["target"].publish(array_bytes(TARGET, (t, *self.target, float(acted))))
        # The tick's chain starts with the truth (the sensors and the RCS wait for it); a publish costs
        # a good part of a millisecond (docs/performance.md), so what no node waits for goes out after it.
        self.pub["truth"].publish(array_bytes(TRUTH, (
            t, *out.x, *out.specific_force_body, *out.accel_local, out.thrust_n,
            1.0 if out.landed else 0.0, td.time_s if td is not None else -1.0)))
        if self.mode != RunMode.LOCKSTEP and self.k % self.n_gnc == 0:
            self.truth_wall = {k: w for k, w in self.truth_wall.items() if k > self.k - 50 * self.n_gnc}
            self.truth_wall[self.k] = time.perf_counter()
        self.pub["truth_pose"].publish(pose_bytes(t, out.x[POSITION], out.x[QUATERNION]))
        self.pub["clock"].publish(clock_bytes(t))
        if self.k % self.n_gnc == 0 and self.reference_phase.running(self.phase_state):  # the next ticks' triggers
            self.phase_state, self.phase = self.reference_phase.step(t, self.phase_state, out.x)

    def apply_inputs(self, values: dict) -> None:
        for key, v in values.items():
            if v is not None:
                self.latest[key] = v
        cmd, thr, wind = self.latest["command"], self.latest["thrusters"], self.latest["wind"]
        if self.failsafe_at is not None:
            throttle = gn = gm = roll = 0.0
        else:
            throttle, gn, gm = COMMAND.unpack(cmd, *COMMAND_FIELDS) if cmd else (self.controls.throttle_cmd, 0.0, 0.0)
            roll = THRUSTERS.unpack(thr, "roll_deflection") if thr else 0.0
        w = wind[WIND_SPAN] if wind else (0.0, 0.0, 0.0)
        thrusters = None  # with faults, the thruster states behind roll (stuck thrusters)
        if self.schedule:
            thrusters = thr[THRUSTER_SPAN] if thr and self.failsafe_at is None else (0.0, 0.0, 0.0, 0.0)
        self.controls = plant_controls((throttle, gn, gm), roll, w, self.act, thrusters)

    def step_plant(self) -> bool:
        """Advance one tick; False when the flight is over."""
        acc = self.out.accel_local
        a = math.sqrt(acc[0] ** 2 + acc[1] ** 2 + acc[2] ** 2)
        self.max_acc = max(self.max_acc, a)
        t = self.k * self.base_period
        if self.out.landed or t >= self.system.timeout_s:
            return False
        if self.failsafe_at is not None and self.ps.on_pad:  # after the engine cut, at rest on the pad
            return False
        self.ps, self.out = self.plant.step(t, self.ps, self.controls)
        self.k += 1
        return True

    def due(self) -> list[str]:
        need = []
        if self.k % self.n_sens == 0:
            need.append("wind")
        if self.failsafe_at is None:
            if self.k % self.n_gnc == 0:
                need.append("command")
            if self.k % self.n_rcs == 0:
                need.append("thrusters")
        return need

    # -- main loops ----------------------------------------------------------
    def wait_graph(self, executor) -> None:
        """Wait until the plant's own endpoints are matched and every node has announced readiness.

        An external GNC should announce itself on /ltv/sync/ready too; one that does not is
        accepted EXTERNAL_GRACE_S after its command publisher and its sensor subscriptions
        have appeared (docs/interface.md).
        """
        try:
            self.become_ready(self.startup_timeout_s)
        except TimeoutError as exc:
            cmd = contract.TOPIC["command"].name
            if self.gnc_kind != GncSource.BUILTIN and f"{cmd} has 0/" in str(exc):
                raise TimeoutError(f"no GNC appeared within {self.startup_timeout_s:g} s: {cmd} has no publisher "
                                   "(start the GNC with the environment of RUN_DIR/gnc_env.sh; "
                                   "see docs/interface.md)") from None
            raise
        need = {"recorder", "sensors", "rcs"} | ({"gnc"} if self.gnc_kind == GncSource.BUILTIN else set())
        need |= set(self.observers)
        deadline = time.monotonic() + self.startup_timeout_s
        external_seen = None
        announcing = False
        report = time.monotonic() + 5.0
        while True:
            if need <= self.ready_nodes:
                if self.gnc_kind == GncSource.BUILTIN or "gnc" in self.ready_nodes:
                    self.handshake = {r: "announced" for r in sorted(self.ready_nodes)}
                    return
                seen = (self.count_publishers(contract.TOPIC["command"].name) >= 1
                        and max(self.count_subscribers(contract.TOPIC[k].name) for k in ("imu", "pose")) >= 2)
                # a GNC with a writer on the ready topic (one beyond those of the nodes that announced)
                # will announce once *its* side of discovery is done, which under load may take longer
                # than the grace: it is waited for (up to the start-up time), not started without
                announcing = self.count_publishers(contract.TOPIC["ready"].name) > len(need)
                if seen and not announcing:
                    external_seen = external_seen or time.monotonic()
                    if time.monotonic() - external_seen >= EXTERNAL_GRACE_S:
                        self.get_logger().warning("plant: the external GNC did not announce itself on "
                                                  f"{contract.TOPIC['ready'].name}; starting after the grace time")
                        self.handshake = {r: "announced" for r in sorted(self.ready_nodes)}
                        self.handshake["gnc"] = "grace"
                        return
            self.check_stop()
            if time.monotonic() > report:
                report += 5.0
                self.get_logger().info(f"plant: ready so far: {sorted(self.ready_nodes)}")
            if time.monotonic() > deadline:
                missing = sorted(need - self.ready_nodes) + (["gnc"] if "gnc" not in self.ready_nodes else [])
                if missing == ["gnc"] and self.gnc_kind != GncSource.BUILTIN and announcing:
                    raise TimeoutError(f"the external GNC has a writer on {contract.TOPIC['ready'].name} but "
                                       f"announced nothing within {self.startup_timeout_s:g} s "
                                       "(see docs/interface.md)")
                if missing == ["gnc"] and self.gnc_kind != GncSource.BUILTIN:
                    raise TimeoutError(f"no GNC appeared within {self.startup_timeout_s:g} s: no readiness "
                                       f"announcement on {contract.TOPIC['ready'].name} and no publisher on "
                                       f"{contract.TOPIC['command'].name} (see docs/interface.md)")
                raise TimeoutError(f"plant: no readiness from {', '.join(sorted(set(missing)))} after "
                                   f"{self.startup_timeout_s:g} s (is a GNC publishing on "
                                   f"{contract.TOPIC['command'].name}? see docs/interface.md)")
            executor.spin_once(timeout_sec=0.01)

    # -- graph integrity monitor ----------------------------------------------
    OWN_PUBLISHER = {"plant": "/ltv_plant", "sensors": "/ltv_sensors", "rcs": "/ltv_rcs", "gnc": "/ltv_gnc"}

    def graph(self) -> dict:
        """Publishers and subscribers (node, GID) of every contract data topic, from the ROS graph."""
        from ltv_nodes.trust import full_node_name

        out = {}
        for t in contract.data_topics(bool(self.retargets), self.system.flight_sensors is not None):
            out[t.name] = {
                "publishers": {bytes(i.endpoint_gid).hex(): full_node_name(i)
                               for i in self.get_publishers_info_by_topic(t.name)},
                "subscribers": {bytes(i.endpoint_gid).hex(): full_node_name(i)
                                for i in self.get_subscriptions_info_by_topic(t.name)},
            }
        return out

    def fix_endpoints(self) -> None:
        """At the handshake: the graph is fixed; a publisher on a topic of a built-in node that is not
        that node is an intrusion already.
        """
        # node names reach the graph after the endpoints (ros_discovery_info): wait up to 2 s for them
        deadline = time.monotonic() + 2.0
        self.endpoints = self.graph()
        while time.monotonic() < deadline and any(
                "_NODE_NAME_UNKNOWN_" in n for ends in self.endpoints.values() for n in ends["publishers"].values()):
            time.sleep(0.02)
            self.endpoints = self.graph()
        self.trust_current_publishers()
        builtin = {"plant", "sensors", "rcs"} | ({"gnc"} if self.gnc_kind == GncSource.BUILTIN else set())
        for t in contract.data_topics(bool(self.retargets), self.system.flight_sensors is not None):
            if t.publisher not in builtin:
                continue
            for gid, node in self.endpoints[t.name]["publishers"].items():
                if node != self.OWN_PUBLISHER[t.publisher] and "_NODE_NAME_UNKNOWN_" not in node:
                    self.found_foreign(node, t.name, gid, at_handshake=True)

    def found_foreign(self, node: str, topic: str, gid: str, at_handshake: bool = False) -> None:
        if any(e["gid"] == gid for e in self.foreign_endpoints):
            return
        deadline = time.monotonic() + 1.0  # its node name may not have reached the graph yet
        while "_NODE_NAME_UNKNOWN_" in node and time.monotonic() < deadline:
            time.sleep(0.02)
            try:
                node = self.graph()[topic]["publishers"].get(gid, node)
            except Exception:  # noqa: BLE001
                break
        t = self.k * self.base_period
        self.foreign_endpoints.append({"node": node, "topic": topic, "gid": gid, "t_s": t,
                                       "at_handshake": at_handshake})
        if self.allow_foreign:
            self.get_logger().warning(f"plant: foreign publisher {node} on {topic} (allowed by allow_foreign)")
            return
        if self.intrusion is None:
            self.intrusion = {"node": node, "topic": topic, "t_s": t}
            self.abort_reason = f"intrusion: node {node} publishes on {topic} (t = {t:.2f} s)"
            self.get_logger().error("plant: " + self.abort_reason + "; stopping the flight")

    def endpoint_counts(self) -> tuple[int, ...]:
        """How many publishers and subscribers each contract data topic has (a cheap graph query)."""
        return tuple(n for t in contract.data_topics(bool(self.retargets), self.system.flight_sensors is not None)
                     for n in (self.count_publishers(t.name), self.count_subscribers(t.name)))

    def monitor(self, force: bool = False) -> bool:
        """Compare the graph with the endpoints fixed at the handshake (every monitor_period_s of wall
        time); True when the flight must stop (an intrusion).

        Every period the endpoints are counted; the whole graph (every endpoint's node and GID, ~10x
        the cost, and the plant waits while it is read) is read when a count has changed since it was
        last read, and at least every FULL_GRAPH_PERIOD_S (an endpoint replaced by another between two
        periods leaves the counts as they were).
        """
        now = time.monotonic()
        if self.endpoints is None or (not force and now < self._next_monitor):
            return self.intrusion is not None
        self._next_monitor = now + self.monitor_period_s
        try:
            counts = self.endpoint_counts()
        except Exception:  # noqa: BLE001 - then the whole graph is read (and may fail in turn)
            counts = None
        if not force and counts is not None and counts == self._counts_seen and now < self._next_full_graph:
            self.monitor_s += time.monotonic() - now
            return self.intrusion is not None
        try:
            g = self.graph()
        except Exception as exc:  # noqa: BLE001 - the graph query must not kill the plant
            self.get_logger().warning(f"plant: graph query failed: {exc!r}")
            return self.intrusion is not None
        self._counts_seen, self._next_full_graph = counts, now + FULL_GRAPH_PERIOD_S
        self.monitor_s += time.monotonic() - now
        self.full_graph_queries += 1
        for name, ends in g.items():
            known = self.endpoints[name]
            for gid, node in ends["publishers"].items():
                if gid not in known["publishers"]:
                    self.found_foreign(node, name, gid)
            for gid, node in ends["subscribers"].items():
                if gid not in known["subscribers"] and not any(e["gid"] == gid for e in self.extra_subscribers):
                    self.extra_subscribers.append({"node": node, "topic": name, "gid": gid})
        return self.intrusion is not None

    def run(self, executor, stop) -> None:
        self.get_logger().info(f"plant: waiting for the graph ({self.mode})")
        self.wait_graph(executor)
        self.fix_endpoints()
        self.get_logger().info("plant: graph up, flying")
        self.wall0 = time.perf_counter()
        if self.mode == RunMode.LOCKSTEP:
            self.run_lockstep(executor, stop)
        else:
            self.run_realtime(executor, stop)
        self.wall_end = time.perf_counter()
        self.interrupted = bool(stop["flag"])
        self.done = not self.interrupted and self.abort_reason is None
        self.publish_end()
        self.flush([*self.pub.values(), self.end_pub])

    def publish_end(self) -> None:
        """The end-of-run message (docs/interface.md): why the flight is over."""
        if self.interrupted:
            reason = "interrupted"
        elif self.abort_reason is not None:
            reason = "aborted"
        elif self.out.landed:
            reason = "touchdown"
        elif self.failsafe_at is not None and self.ps.on_pad:
            reason = "failsafe"
        else:
            reason = "timeout"
        msg = topic_class("end")()
        msg.data = reason
        self.end_pub.publish(msg)
        self.end_reason = reason
        self.get_logger().info(f"plant: end of run ({reason}) on {contract.TOPIC['end'].name}")

    def run_lockstep(self, executor, stop) -> None:
        self.wait_for_late_readers()
        self.awaiting = set(self.due())
        self.publish_tick()
        # Before their first output the sensors node and the GNC node each wait for late readers (an
        # external GNC's, observers'; up to contract.GNC_READER_WAIT_S + LATE_READER_WAIT_S): on the
        # first tick the watchdog counts from the sensors' first message (the wind of the tick, which
        # they publish with the GNC's inputs) and allows the GNC its own wait.
        k_first = self.k
        while not stop["flag"]:
            need = self.due()
            t_wait = time.monotonic()
            first = self.k == k_first
            t_gnc = None if first and "wind" in need else t_wait  # when the GNC's inputs were out
            budget = self.gnc_timeout_s + (contract.LATE_READER_WAIT_S if first else 0.0)
            while not stop["flag"] and not all(self.k in self.inbox[key] for key in need):
                executor.spin_once(timeout_sec=0.05)
                if self.monitor():
                    return
                now = time.monotonic()
                waited = now - t_wait
                if t_gnc is None and self.k in self.inbox["wind"]:
                    t_gnc = now
                missing = [key for key in need if self.k not in self.inbox[key]]
                if ("command" in missing and self.failsafe_at is None and t_gnc is not None
                        and now - t_gnc > budget):
                    self.trigger_failsafe()
                    need = self.due()
                    self.awaiting = set(need)
                elif missing and waited > self.stall_timeout_s:
                    self.abort_reason = f"no {', '.join(missing)} for tick {self.k} after {self.stall_timeout_s:g} s"
                    self.get_logger().error("plant: " + self.abort_reason)
                    return
            if stop["flag"] or self.monitor():
                return
            t0 = time.perf_counter()
            self.apply_inputs({key: self.inbox[key].pop(self.k) for key in need})
            for key in self.inbox:  # drop anything older (answers after a failsafe)
                for old in [kk for kk in self.inbox[key] if kk <= self.k]:
                    del self.inbox[key][old]
            if not self.step_plant():
                self.monitor(force=True)
                return
            t1 = time.perf_counter()
            self.awaiting = set(self.due())
            self.publish_tick()
            t2 = time.perf_counter()
            self.physics_s += t1 - t0
            self.publish_s += t2 - t1

    def trigger_failsafe(self) -> None:
        self.failsafe_at = self.k * self.base_period
        self.get_logger().error(f"plant: no GNC command for {self.gnc_timeout_s:g} s at t={self.failsafe_at:.2f} s: "
                                "failsafe (engine cut, gimbals centred, RCS off)")

    def run_realtime(self, executor, stop) -> None:
        self.timing = TimingStats(self.base_period)
        finished = {"flag": False}

        def on_timer():
            self.timing.tick()
            if self.failsafe_at is None and self.k * self.base_period - self.last_command_t > self.gnc_timeout_s:
                self.trigger_failsafe()
            if self.failsafe_at is None and self.k % self.n_gnc == 0 and self.rt_command_k != self.k:
                self.rt_counts["gnc_ticks_without_command"] += 1  # stepping with an older command
            self.apply_inputs({})
            if not self.step_plant():
                finished["flag"] = True
                return
            self.publish_tick()

        self.wait_for_late_readers()
        self.publish_tick()
        run_paced(executor, self.base_period, on_timer, lambda: stop["flag"] or finished["flag"], idle=self.monitor)
        self.monitor(force=True)

    def shutdown(self) -> None:
        pass

    def result(self) -> dict:
        out = super().result()
        ps = self.ps
        td = ps.touchdown
        out.update({
            "ticks": self.k,
            "t": ps.t,
            "x": list(ps.x),
            "landed": ps.landed,
            "fuel_out_time_s": None if math.isnan(ps.fuel_out_time_s) else ps.fuel_out_time_s,
            "touchdown": None if td is None else {"time_s": td.time_s, "state": list(td.state)},
            "max_accel_mps2": self.max_acc,
            "faults": self.schedule.report(self.fs.onset, self.k) if self.schedule else None,
            "descent_start": descent_start_of(self.phase_state),
            "target": self.target,
            "retargets": self.retargets.report(self.retarget_state) if self.retargets else None,
            "failsafe_at_s": self.failsafe_at,
            "intrusion": self.intrusion,
            "allow_foreign": self.allow_foreign,
            "foreign_endpoints": self.foreign_endpoints,
            "extra_subscribers": self.extra_subscribers,
            "endpoints": None if self.endpoints is None else {
                name: {k: sorted(set(v.values())) for k, v in ends.items()} for name, ends in self.endpoints.items()},
            "abort_reason": self.abort_reason,
            "completed": self.done,
            "physics_s": self.physics_s,
            "publish_s": self.publish_s,
            "monitor_s": self.monitor_s,
            "full_graph_queries": self.full_graph_queries,
            "interrupted": self.interrupted,
            "wall_time_s": (self.wall_end or time.perf_counter()) - self.wall0 if self.wall0 else 0.0,
            "ready_received": dict(self.ready_received),
            "handshake": dict(self.handshake),
            "end_reason": self.end_reason,
        })
        out.pop("ready_announcements", None)  # the plant announces nothing; it receives (ready_received)
        if self.mode != RunMode.LOCKSTEP:
            out["realtime"] = dict(self.rt_counts, plant_ticks=self.k, command_latency=self.latency_report())
        return out

    def latency_report(self) -> dict:
        """Real time: wall time from a GNC tick's truth going out to the valid command of that tick coming
        in, against the deadline (one plant period: the plant steps with what it has at its next tick).
        """
        lat = self.command_latency_s
        out = {"samples": len(lat), "deadline_ms": self.base_period * 1e3,
               "late": sum(1 for v in lat if v > self.base_period)}
        if lat:
            out.update({k.removeprefix("latency_"): v for k, v in ms_percentiles("latency", lat).items()})
        return out


def main(argv=None) -> int:
    return main_for(PlantNode, argv)


if __name__ == "__main__":
    sys.exit(main())
