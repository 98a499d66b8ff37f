"""ROS 2 node of the PWPF RCS driver: a thin adapter around :class:`ltv_rcs.pwpf.PwpfModulator`.

At each tick where it is due (from /clock in lockstep, its wall timer in real
time) it modulates the roll signal of the latest GNC command -- in lockstep,
of the command of that very tick when the GNC is due too -- and publishes the
four thruster states and delta_l.
"""
from __future__ import annotations

import sys

from ltv_nodes.runtime import LOCKSTEP, LtvNode, main_for
from ltv_msgs_py.contract import COMMAND, STAMP_INDEX, THRUSTERS, MalformedMessage
from ltv_msgs_py.ros import array_message, checked_tick, from_stamp, read_array, tick_of


class RcsNode(LtvNode):
    role = "rcs"

    def __init__(self):
        super().__init__()
        self.rcs = self.system.rcs
        self.realtime_period_s, self.realtime_t = self.rcs.period_s, 0.0
        self.state = self.rcs.initial_state()
        self.n_rcs, self.n_gnc = self.ticks("rcs_hz"), self.ticks("gnc_hz")
        gmax = self.system.plant.model.actuators.gimbal_max_rad
        self.ranges = {"gimbal_n_cmd": (-gmax, gmax), "gimbal_m_cmd": (-gmax, gmax)}
        self.pub = {"thrusters": self.publisher("thrusters")}
        self.commands: dict[int, float | None] = {}
        self.roll_cmd = 0.0
        self.pending: list[int] = []
        self.subscription("command", self.on_command)
        if self.mode == LOCKSTEP:
            self.subscription("clock", self.on_clock)

    def on_command(self, msg) -> None:
        try:
            v = read_array(COMMAND, msg, self.ranges)
            value = COMMAND.unpack(v, "roll_cmd")
            k = checked_tick(v[STAMP_INDEX], self.base_period, COMMAND.name)
        except MalformedMessage as exc:
            self.reject("command", exc)
            try:  # the tick is answered, the roll signal is held
                k = tick_of(float(msg.data[STAMP_INDEX]), self.base_period)
            except Exception:  # noqa: BLE001
                return
            value = None
        if self.mode != LOCKSTEP:
            if value is not None:
                self.roll_cmd = value
            return
        self.commands[k] = value
        self.drain()

    def on_clock(self, msg) -> None:
        k = tick_of(from_stamp(msg.clock), self.base_period)
        if k % self.n_rcs == 0:
            self.pending.append(k)
            self.drain()

    def drain(self) -> None:
        while self.pending:
            k = self.pending[0]
            if k % self.n_gnc == 0:
                if k not in self.commands:
                    return
                value = self.commands.pop(k)
                if value is not None:
                    self.roll_cmd = value
            self.pending.pop(0)
            self.step(k * self.base_period)

    def step(self, t: float) -> None:
        self.state, out = self.rcs.step(t, self.state, self.roll_cmd)
        self.pub["thrusters"].publish(array_message(THRUSTERS, (t, *out.thrusters, out.roll_deflection)))

    def on_realtime_tick(self) -> None:
        """Real time: step on the latest roll command, on the RCS's own clock."""
        self.step(self.realtime_t)
        self.realtime_t += self.rcs.period_s


def main(argv=None) -> int:
    return main_for(RcsNode, argv)


if __name__ == "__main__":
    sys.exit(main())
