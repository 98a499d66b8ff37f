"""ROS 2 node of the built-in GNC: a thin adapter around :class:`ltv_gnc.gnc.Gnc`.

It uses only the public contract (docs/interface.md): it reads
``/ltv/sensors/imu`` and ``/ltv/sensors/pose`` and answers each sensor tick
where it is due with ``/ltv/gnc/command`` (and ``/ltv/gnc/status``) carrying
the same stamp.  In ``navigation: truth`` mode it also reads the truth state,
for comparison with the paper's truth-fed GNC.
"""
from __future__ import annotations

import sys

from ltv_nodes.runtime import LOCKSTEP, LtvNode, TimingStats, main_for
from ltv_gnc.navigation import NavEstimate
from ltv_msgs_py.contract import COMMAND, STAMP_INDEX, STATUS, TRUTH, MalformedMessage
from ltv_msgs_py.ros import array_message, checked_tick, read_array, read_imu, read_pose
from ltv_plant.sensors import SensorReadings


class GncNode(LtvNode):
    role = "gnc"

    def __init__(self):
        super().__init__()
        self.gnc = self.system.gnc
        # event driven in real time too (each stamp answered once); timing = wall period between answers
        self.timing = TimingStats(self.gnc.period_s) if self.mode != LOCKSTEP else None
        self.state = self.gnc.initial_state()
        self.n_gnc = self.ticks("gnc_hz")
        self.truth_fed = self.system.truth_fed
        self.pub = {k: self.publisher(k) for k in ("command", "status")}
        self.inbox: dict[str, dict[int, tuple]] = {"imu": {}, "pose": {}, "truth": {}}
        self.subscription("imu", lambda m: self.on_input("imu", m))
        self.subscription("pose", lambda m: self.on_input("pose", m))
        if self.truth_fed:
            self.subscription("truth", lambda m: self.on_input("truth", m))

    def on_input(self, key: str, msg) -> None:
        try:
            if key == "imu":
                t, q, w, f = read_imu(msg)
                value = (q, w, f)
            elif key == "pose":
                t, pos, q = read_pose(msg)
                value = pos
            else:
                v = read_array(TRUTH, msg)
                t, value = v[STAMP_INDEX], NavEstimate(v[TRUTH.span("x", "z")], v[TRUTH.span("vx", "vz")],
                                             v[TRUTH.span("q1", "q4")], v[TRUTH.span("p", "r")])
            k = checked_tick(t, self.base_period, key)
        except MalformedMessage as exc:
            self.reject(key, exc)
            return
        if k % self.n_gnc != 0:
            return
        box = self.inbox[key]
        box[k] = (t, value)
        if self.mode != LOCKSTEP:  # real time: a tick older than the newest one is never answered
            for old in [kk for kk in box if kk < k]:
                del box[old]
        self.try_step(k)  # each complete tick is answered once, in lockstep and in real time

    def ready(self, k: int) -> bool:
        return k in self.inbox["imu"] and k in self.inbox["pose"] and (not self.truth_fed or k in self.inbox["truth"])

    def try_step(self, k: int) -> None:
        if not self.ready(k):
            return
        t, (q, w, f) = self.inbox["imu"].pop(k)
        _, pos = self.inbox["pose"].pop(k)
        truth = self.inbox["truth"].pop(k)[1] if self.truth_fed else None
        self.step(t, SensorReadings(pos, q, w, f), truth)

    def step(self, t: float, readings: SensorReadings, truth) -> None:
        if self.timing is not None:
            self.timing.tick()  # real time: the wall period between the ticks answered
        self.state, out = self.gnc.step(t, self.state, readings, truth=truth)
        c, e = out.command, out.estimate
        self.pub["command"].publish(array_message(COMMAND, (t, c.throttle_cmd, c.gimbal_n_cmd, c.gimbal_m_cmd,
                                                            c.roll_cmd)))
        self.pub["status"].publish(array_message(STATUS, (t, c.phase, c.vxd, c.vyd, c.pitch_ref_rad, c.throttle_trim,
                                                          c.gimbal_n_trim, *e.position, *e.velocity)))



def main(argv=None) -> int:
    return main_for(GncNode, argv)


if __name__ == "__main__":
    sys.exit(main())
