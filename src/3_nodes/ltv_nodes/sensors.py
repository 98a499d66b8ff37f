"""ROS 2 node of the sensors and the wind: adapters around SensorBlock and WindBlock.

On each truth message of a tick where the sensors are due (in lockstep and in
real time alike: each stamp is answered once, docs/interface.md), it steps the wind block
(altitude and air-relative speed from the truth, the wind it applied last) and
the sensor block, and publishes the wind (for the plant), the IMU and the
position/attitude measurement (for the GNC).  Random draws come from the
run's seeded generators, in the same order as the in-process engine.
"""
from __future__ import annotations

import math
import sys

from ltv_nodes.runtime import LOCKSTEP, LtvNode, TimingStats, main_for
from ltv_msgs_py import contract
from ltv_msgs_py.contract import TRUTH, WIND, MalformedMessage
from ltv_msgs_py.ros import array_message, imu_message, pose_message, read_array, tick_of
from ltv_plant.environment import WindInputs
from ltv_plant.sensors import SensorTruth

STATE = TRUTH.span("x", "gimbal_m")
SPECIFIC_FORCE = TRUTH.span("specific_force_x", "specific_force_z")
STAMP = TRUTH.index("stamp_s")


class SensorsNode(LtvNode):
    role = "sensors"

    def __init__(self):
        super().__init__()
        self.wind_block, self.sensors = self.system.wind, self.system.sensors
        # event driven in real time too (each stamp answered once); timing = wall period between answers
        self.timing = TimingStats(self.sensors.period_s) if self.mode != LOCKSTEP else None
        self.wind_state = self.wind_block.initial_state()
        self.wind_applied = (0.0, 0.0, 0.0)  # the wind the plant integrates with, held between ticks
        self.n_sens = self.ticks("sensors_hz")
        # an external GNC may not read both sensor topics: count on the recorder only (the GNC's own
        # readiness announcement covers its subscriptions, docs/interface.md)
        gnc_reads = 1 if self.gnc_kind == "builtin" else 0
        self.pub = {"wind": self.publisher("wind")}
        for key in ("imu", "pose"):
            self.pub[key] = self.publisher(key, expect=len(contract.TOPIC[key].subscribers) - 1 + gnc_reads)
        self.subscription("truth", self.on_truth)
        self.last_k: int | None = None
        self.published = self.skipped = self.repeated = 0  # sensor ticks

    def on_truth(self, msg) -> None:
        try:
            values = read_array(TRUTH, msg)
        except MalformedMessage as exc:
            self.reject("truth", exc)
            return
        # Lockstep and real time alike: each truth message of a sensor tick is answered once, with
        # its own stamp (in real time the plant's wall timer paces the truth, docs/interface.md).
        k = tick_of(values[STAMP], self.base_period)
        if self.last_k is not None and k <= self.last_k:
            self.repeated += 1  # a stamp seen before is never published again
            return
        if self.last_k is not None:
            # sensor ticks strictly between the previous truth and this one never reached us
            self.skipped += (k - 1) // self.n_sens - self.last_k // self.n_sens
        self.last_k = k
        if k % self.n_sens == 0:
            if self.timing is not None:
                self.timing.tick()  # real time: the wall period between the sensor ticks answered
            self.sample(values)
            self.published += 1

    def sample(self, values) -> None:
        t = values[STAMP]
        x = values[STATE]
        sf = values[SPECIFIC_FORCE]
        w = self.wind_applied
        vrx, vry, vrz = x[3] - w[0], x[4] - w[1], x[5] - w[2]
        self.wind_state, wind_out = self.wind_block.step(
            t, self.wind_state, WindInputs(x[1], math.sqrt(vrx * vrx + vry * vry + vrz * vrz)), self.rngs["wind"])
        _, readings = self.sensors.step(t, None, SensorTruth(x[0:3], x[6:10], x[10:13], sf), self.rngs["sensors"])
        self.wind_applied = wind_out.velocity_local_mps
        self.pub["wind"].publish(array_message(WIND, (t, *self.wind_applied, 1.0 if wind_out.turbulence_active else 0.0)))
        self.pub["imu"].publish(imu_message(t, readings.quaternion, readings.body_rates_radps,
                                            readings.specific_force_mps2))
        self.pub["pose"].publish(pose_message(t, readings.position_m, readings.quaternion))

    def result(self) -> dict:
        out = super().result()
        out["sensor_ticks"] = {"published": self.published, "skipped": self.skipped, "repeated": self.repeated}
        return out


def main(argv=None) -> int:
    return main_for(SensorsNode, argv)


if __name__ == "__main__":
    sys.exit(main())
