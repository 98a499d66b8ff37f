"""ROS 2 node of the PWPF RCS driver: a thin adapter around :class:`ltv_rcs.pwpf.PwpfModulator`.

At each tick where it is due (from the stamps of the truth state in lockstep,
its wall timer in real time) it modulates the roll signal of the latest GNC
command -- in lockstep, of the command of that very tick when the GNC is due
too -- and publishes the four thruster states and delta_l.

Exact acceptance (lockstep): the truth stamps must follow one another tick by
tick (anything else is rejected); a command is accepted only for a GNC tick
that the driver has not consumed yet, once, and that the plant can have
reached (at most n_rcs - 1 ticks beyond the last truth seen: before it
publishes tick k, the plant needs the thrusters of the last RCS tick before
k).  A rejected message answers nothing.  The driver does not read /clock.
"""
from __future__ import annotations

import sys
from typing import NamedTuple

from ltv_assembly.names import RunMode
from ltv_assembly.wiring import rcs_inputs
from ltv_msgs_py.contract import COMMAND, STAMP_INDEX, THRUSTERS, TRUTH, MalformedMessage
from ltv_msgs_py.ros import array_bytes, checked_tick, read_array_bytes
from ltv_nodes.entry import main_for
from ltv_nodes.node import LtvNode


class RollCommand(NamedTuple):
    """The part of a GNC command message that the RCS reads (:func:`ltv_assembly.wiring.rcs_inputs`)."""

    roll_cmd: float
    """The roll signal u_l (eq. (29)), +-1 = full RCS moment."""


class RcsNode(LtvNode):
    role = "rcs"

    def __init__(self, stop: dict[str, bool] | None = None):
        super().__init__(stop)
        self.rcs = self.system.rcs
        self.realtime_period_s, self.realtime_t = self.rcs.period_s, 0.0
        self.state = self.rcs.initial_state()
        self.n_rcs, self.n_gnc = self.ticks("rcs_hz"), self.ticks("gnc_hz")
        gmax = self.system.plant.model.actuators.gimbal_max_rad
        self.ranges = {"gimbal_n_cmd": (-gmax, gmax), "gimbal_m_cmd": (-gmax, gmax)}
        self.pub = {"thrusters": self.publisher("thrusters")}
        self.commands: dict[int, RollCommand] = {}
        self.command = RollCommand(0.0)  # the latest command consumed
        self.pending: list[int] = []
        self.next_truth = 0  # the next truth tick expected
        self.next_command = 0  # the first GNC tick whose command is not consumed yet
        if self.mode == RunMode.LOCKSTEP:  # truth first: the wait-set executor serves subscriptions in this order
            self.subscription("truth", self.on_truth, raw=True)
        self.subscription("command", self.on_command, raw=True)

    def on_command(self, raw: bytes) -> None:
        try:
            v = read_array_bytes(COMMAND, raw, self.ranges)
            command = RollCommand(COMMAND.unpack(v, "roll_cmd"))
            k = checked_tick(v[STAMP_INDEX], self.base_period, COMMAND.name)
        except MalformedMessage as exc:
            self.reject("command", exc)
            return
        if self.mode != RunMode.LOCKSTEP:
            self.command = command
            return
        if k % self.n_gnc or k < self.next_command or k in self.commands:
            self.reject("command", f"command for tick {k}: not a GNC tick, or already answered", "duplicate"
                        if (k % self.n_gnc == 0) else "off_tick")
            return
        if k > self.next_truth + self.n_rcs - 1:
            # a stamp the plant cannot have reached: before the truth of tick k the plant needed the
            # thrusters of the last RCS tick before k, so this node has seen the truth up to there.
            # (A command may overtake the truth of its own tick: two writers, no common order.)
            self.reject("command", f"command for tick {k}, beyond the ticks the plant can be at "
                                   f"(truth seen up to tick {self.next_truth - 1})", "off_tick")
            return
        self.commands[k] = command
        self.drain()

    def on_truth(self, raw: bytes) -> None:
        try:
            k = checked_tick(read_array_bytes(TRUTH, raw)[STAMP_INDEX], self.base_period, TRUTH.name)
        except MalformedMessage as exc:
            self.reject("truth", exc)
            return
        if k != self.next_truth:
            self.reject("truth", f"truth for tick {k}, expected tick {self.next_truth}",
                        "duplicate" if k < self.next_truth else "off_tick")
            return
        self.next_truth += 1
        if k % self.n_rcs == 0:
            self.pending.append(k)
            self.drain()

    def drain(self) -> None:
        """Step every pending RCS tick whose GNC commands (every GNC tick up to it) have arrived."""
        while self.pending:
            k = self.pending[0]
            while self.next_command <= k:
                if self.next_command not in self.commands:
                    return
                self.command = self.commands.pop(self.next_command)
                self.next_command += self.n_gnc
            self.pending.pop(0)
            self.modulate(k * self.base_period)

    def modulate(self, t: float) -> None:
        """Step the PWPF modulator on the latest roll command; publish the thruster states."""
        self.state, out = self.rcs.step(t, self.state, rcs_inputs(self.command))
        self.pub["thrusters"].publish(array_bytes(THRUSTERS, (t, *out.thrusters, out.roll_deflection)))

    def on_realtime_tick(self) -> None:
        """Real time: step on the latest roll command, on the RCS's own clock."""
        self.modulate(self.realtime_t)
        self.realtime_t += self.rcs.period_s

    def result(self) -> dict:
        out = super().result()
        out.update({"next_truth_tick": self.next_truth, "next_command_tick": self.next_command})
        return out


def main(argv=None) -> int:
    return main_for(RcsNode, argv)


if __name__ == "__main__":
    sys.exit(main())
