"""ROS 2 node of the built-in GNC: a thin adapter around :class:`ltv_gnc.gnc.Gnc`.

It uses only the public contract (docs/interface.md): it reads
``/ltv/sensors/imu`` and ``/ltv/sensors/pose`` and answers each sensor tick
where it is due with ``/ltv/gnc/command`` (and ``/ltv/gnc/status``) carrying
the same stamp.  In ``navigation: truth`` mode it also reads the truth state,
for comparison with the paper's truth-fed GNC.
"""
from __future__ import annotations

import sys

import time

from ltv_nodes.runtime import LOCKSTEP, LtvNode, PhaseLock, TimingStats, main_for, wait_until
from ltv_gnc.navigation import NavEstimate
from ltv_msgs_py.contract import COMMAND, FAULTS, STAMP_INDEX, STATUS, TRUTH, MalformedMessage
from ltv_msgs_py.ros import array_bytes, checked_tick, read_array_bytes, read_imu_bytes, read_pose_bytes
from ltv_plant.sensors import SensorReadings


class GncNode(LtvNode):
    role = "gnc"

    def __init__(self):
        super().__init__()
        self.gnc = self.system.gnc
        self.gnc.prepare()  # the compiled kernels loaded before the flight, not at its first tick
        # event driven in real time too (each stamp answered once); timing = wall period between answers
        self.timing = TimingStats(self.gnc.period_s) if self.mode != LOCKSTEP else None
        self.state = self.gnc.initial_state()
        self.n_gnc = self.ticks("gnc_hz")
        self.truth_fed = self.system.truth_fed
        self.next_k = 0  # lockstep: the next GNC tick
        self.pub = {k: self.publisher(k) for k in ("command", "status")}
        self.inbox: dict[str, dict[int, tuple]] = {"imu": {}, "pose": {}, "truth": {}, "faults": {}}
        # with faults the plant's faults message of each tick says whether a PoseStamped is coming
        # (docs/interface.md, "Faults: messages that do not come")
        self.with_faults = bool(self.system.faults)
        if self.with_faults:
            self.subscription("faults", lambda m: self.on_input("faults", m), raw=True)
        self.subscription("imu", lambda m: self.on_input("imu", m), raw=True)
        self.subscription("pose", lambda m: self.on_input("pose", m), raw=True)
        if self.truth_fed:
            self.subscription("truth", lambda m: self.on_input("truth", m), raw=True)
        # real time: each complete sensor tick is answered at a fixed delay after the plant's tick
        # (PhaseLock), the newest one when the GNC is behind
        self.phase = PhaseLock(self.base_period, self.REALTIME_INPUT_MARGIN * self.base_period)
        self.rt_ready: int | None = None  # the newest complete GNC tick not answered yet

    REALTIME_INPUT_MARGIN = 0.2
    """Real time: the GNC answers a tick this fraction of the plant's period (4 ms at 50 Hz) after the earliest
    its inputs came in over the last ticks (:class:`PhaseLock`), and its command is in long before the plant's
    next tick.  Measured at a quiet hour (``tools/bench_graph.py --realtime``): the sensors' messages came
    p50 0.6, p99 1.6-2.7 ms later than the least; with 2 ms, 9-35 ticks of 1063 came after their due time."""

    def run(self, executor, stop) -> None:
        """Lockstep: answer each tick when its inputs are in.  Real time: answer the newest complete
        sensor tick at its due time (:class:`PhaseLock`), serving the subscriptions until then."""
        if self.mode == LOCKSTEP:
            super().run(executor, stop)
            return
        self.become_ready()
        finished = lambda: stop["flag"]  # noqa: E731
        answer = self.timed(self.try_step)  # counted in busy_s; a failure ends the node as a callback's does
        waited = None
        while not stop["flag"]:
            k = self.rt_ready
            if k is None:
                executor.spin_once(timeout_sec=0.05)
                continue
            if waited != k:  # wait for its due time, then look again: a newer tick may be complete by then
                waited = k
                due = self.phase.due(k)
                if due is not None and wait_until(executor, due, finished):
                    break
                continue
            self.rt_ready = None
            answer(k)

    def on_input(self, key: str, raw: bytes) -> None:
        try:
            if key == "imu":
                t, q, w, f = read_imu_bytes(raw)
                value = (q, w, f)
            elif key == "pose":
                t, pos, q = read_pose_bytes(raw)
                value = pos
            elif key == "faults":
                v = read_array_bytes(FAULTS, raw)
                t, value = v[STAMP_INDEX], FAULTS.unpack(v, "pose_published") == 1.0
            else:
                v = read_array_bytes(TRUTH, raw)
                t, value = v[STAMP_INDEX], NavEstimate(v[TRUTH.span("x", "z")], v[TRUTH.span("vx", "vz")],
                                             v[TRUTH.span("q1", "q4")], v[TRUTH.span("p", "r")])
            k = checked_tick(t, self.base_period, key)
        except MalformedMessage as exc:
            self.reject(key, exc)
            return
        box = self.inbox[key]
        if self.mode != LOCKSTEP:
            if k % self.n_gnc != 0:
                return
            box[k] = (t, value)
            for old in [kk for kk in box if kk < k]:  # real time: a tick older than the newest is never answered
                del box[old]
            if self.ready(k) and (self.rt_ready is None or k > self.rt_ready) and k >= self.next_k:
                self.rt_ready = k  # answered by run() at its due time
                self.phase.observe(k, time.perf_counter())
            return
        # exact acceptance (lockstep): only the inputs of the next GNC tick, once each; the sensor ticks
        # in between (sensors faster than the GNC) are expected and ignored
        if k == self.next_k:
            if k in box:
                self.reject(key, f"a second message for tick {k}", "duplicate")
                return
            box[k] = (t, value)
            self.try_step(k)
        elif self.next_k - self.n_gnc < k < self.next_k:
            pass
        else:
            self.reject(key, f"stamp for tick {k}, the GNC waits for tick {self.next_k}",
                        "duplicate" if k < self.next_k else "off_tick")

    def pose_coming(self, k: int) -> bool:
        return not self.with_faults or self.inbox["faults"][k][1]

    def ready(self, k: int) -> bool:
        if self.with_faults and k not in self.inbox["faults"]:
            return False
        return (k in self.inbox["imu"] and (k in self.inbox["pose"] or not self.pose_coming(k))
                and (not self.truth_fed or k in self.inbox["truth"]))

    def try_step(self, k: int) -> None:
        if not self.ready(k):
            return
        t, (q, w, f) = self.inbox["imu"].pop(k)
        pos = self.inbox["pose"].pop(k)[1] if self.pose_coming(k) else None
        if self.with_faults:
            self.inbox["faults"].pop(k)
        truth = self.inbox["truth"].pop(k)[1] if self.truth_fed else None
        self.next_k = k + self.n_gnc
        self.step(t, SensorReadings(pos, q, w, f), truth)

    def step(self, t: float, readings: SensorReadings, truth) -> None:
        if self.timing is not None:
            self.timing.tick()  # real time: the wall period between the ticks answered
        self.state, out = self.gnc.step(t, self.state, readings, truth=truth)
        c, e = out.command, out.estimate
        self.pub["command"].publish(array_bytes(COMMAND, (t, c.throttle_cmd, c.gimbal_n_cmd, c.gimbal_m_cmd,
                                                            c.roll_cmd)))
        self.pub["status"].publish(array_bytes(STATUS, (t, c.phase, c.vxd, c.vyd, c.pitch_ref_rad, c.throttle_trim,
                                                        c.gimbal_n_trim, *e.position, *e.velocity)))



    def result(self) -> dict:
        out = super().result()
        if self.mode != LOCKSTEP:
            out["phase"] = self.phase.report()
        return out


def main(argv=None) -> int:
    return main_for(GncNode, argv)


if __name__ == "__main__":
    sys.exit(main())
