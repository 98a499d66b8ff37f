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
import time

from ltv_assembly.names import GncSource, RunMode
from ltv_assembly.wiring import (
    flight_generators,
    flight_sensor_inputs,
    gnss_message,
    range_as_read,
    sensor_generators,
    sensor_inputs,
    wind_inputs,
)
from ltv_msgs_py import contract
from ltv_msgs_py.contract import FAULTS, TRUTH, WIND, MalformedMessage
from ltv_msgs_py.ros import (
    array_bytes,
    checked_tick,
    imu_bytes,
    navsatfix_bytes,
    pose_bytes,
    range_bytes,
    raw_imu_bytes,
    read_array_bytes,
    tick_of,
    twist_bytes,
)
from ltv_nodes.entry import main_for
from ltv_nodes.node import LtvNode
from ltv_nodes.pacing import take_queued
from ltv_nodes.timing import TimingStats
from ltv_plant.faults import activity_from_values

STATE = TRUTH.span("x", "gimbal_m")
SPECIFIC_FORCE = TRUTH.span("specific_force_x", "specific_force_z")
STAMP = TRUTH.index("stamp_s")
FAULT_SLOTS = slice(FAULTS.index("fault_1_active"), FAULTS.size)


class SensorsNode(LtvNode):
    role = "sensors"

    def __init__(self, stop: dict[str, bool] | None = None):
        super().__init__(stop)
        self.wind_block, self.sensors = self.system.wind, self.system.sensors
        # event driven in real time too (each stamp answered once); timing = wall period between answers
        self.timing = TimingStats(self.sensors.period_s) if self.mode != RunMode.LOCKSTEP else None
        self.wind_state = self.wind_block.initial_state()
        self.wind_applied = (0.0, 0.0, 0.0)  # the wind the plant integrates with, held between ticks
        self.n_sens = self.ticks("sensors_hz")
        # an external GNC may not read both sensor topics: count on the recorder only (the GNC's own
        # readiness announcement covers its subscriptions, docs/interface.md)
        gnc_reads = 1 if self.gnc_kind == GncSource.BUILTIN else 0
        paper_gnc_reads = gnc_reads if self.system.flight_sensors is None else 0  # the flight GNC reads its own
        self.pub = {"wind": self.publisher("wind")}
        for key in ("imu", "pose"):
            self.pub[key] = self.publisher(key, expect=len(contract.TOPIC[key].subscribers) - 1 + paper_gnc_reads)
        # sensors.model: flight: the flight sensors at the IMU's rate, on their own topics
        self.flight = self.system.flight_sensors
        if self.flight is not None:
            from ltv_plant.flight_sensors.suite import white_variances

            for key in ("imu_raw", "gnss_fix", "gnss_velocity", "altimeter"):
                self.pub[key] = self.publisher(key, expect=len(contract.TOPIC[key].subscribers) - 1 + gnc_reads)
            self.n_flight = round(self.flight.period_s / self.base_period)
            self.flight_state = self.flight.initial_state()
            self.flight_rngs = flight_generators(self.rngs)
            self.imu_variances = white_variances(self.flight.spec.imu)
        self.subscription("truth", self.on_truth, raw=True)
        self.last_k: int | None = None
        self.published = self.skipped = self.repeated = 0  # sensor ticks
        self.draining = False  # real time, at the stop: truth still queued is counted, not answered
        # faults (ltv_plant.faults): the plant's faults message of the tick says which act
        self.schedule = self.system.faults
        self.sensor_state = self.sensors.initial_state()
        self.truth_box: dict[int, tuple] = {}
        self.fault_box: dict[int, tuple] = {}
        self.latest_faults = None
        if self.schedule:
            self.subscription("faults", self.on_faults, raw=True)

    GNC_READER_WAIT_S = contract.GNC_READER_WAIT_S
    """How long the first sensor tick waits for an external GNC's reader (the plant's watchdog of the
    first tick counts from the sensors' first message, so not this wait)."""

    def wait_for_late_readers(self, timeout_s: float = contract.LATE_READER_WAIT_S) -> None:
        """Before the first sensor message: with an external GNC, also wait until our IMU or pose
        writer is matched with a reader beyond our own (recorder, observers), i.e. the GNC's.

        The GNC announces itself once *its* readers see our writers; DDS discovery is not
        symmetric, so our writers may not yet see its readers (under load by hundreds of ms), and
        a volatile first message would be lost to it.  A GNC that reads neither topic costs
        GNC_READER_WAIT_S once, with a warning.
        """
        if self.gnc_kind != GncSource.BUILTIN:
            own = {key: self._pubs[key][1] + len(self.observers) for key in ("imu", "pose")}
            deadline = time.monotonic() + self.GNC_READER_WAIT_S
            while not any(self._pubs[key][0].get_subscription_count() > n for key, n in own.items()):
                if time.monotonic() > deadline:
                    self.get_logger().warning(
                        f"sensors: no GNC reader matched on {contract.TOPIC['imu'].name} or "
                        f"{contract.TOPIC['pose'].name} after {self.GNC_READER_WAIT_S:g} s: "
                        "its first messages may be lost (docs/interface.md)")
                    break
                time.sleep(0.002)
        super().wait_for_late_readers(timeout_s)

    def run(self, executor, stop) -> None:
        super().run(executor, stop)
        if self.mode != RunMode.LOCKSTEP and self.failure is None:
            self.count_unanswered(executor)

    def count_unanswered(self, executor, limit_s: float = 1.0) -> None:
        """Real time, at the stop (the plant has stopped first, docs/interface.md): the truth messages
        delivered but not yet read are sensor ticks that will never be answered.  Read them without
        publishing and count them as skipped, so that published + skipped covers every tick the plant
        stepped however far behind this node was when it was stopped.
        """
        self.draining = True
        take_queued(executor, limit_s, lambda: self.callbacks)

    def on_truth(self, raw: bytes) -> None:
        try:
            values = read_array_bytes(TRUTH, raw)
            k = checked_tick(values[STAMP], self.base_period, TRUTH.name)
        except MalformedMessage as exc:
            self.reject("truth", exc)
            return
        if self.mode == RunMode.LOCKSTEP:
            # exact acceptance: the truth stamps follow one another tick by tick; anything else is
            # rejected and answers nothing
            expected = 0 if self.last_k is None else self.last_k + 1
            if k != expected:
                self.reject("truth", f"truth for tick {k}, expected tick {expected}",
                            "duplicate" if k < expected else "off_tick")
                return
        elif self.last_k is not None and k <= self.last_k:
            self.repeated += 1  # real time: a stamp seen before is never published again
            return
        # Lockstep and real time alike: each truth message of a sensor tick is answered once, with
        # its own stamp (in real time the plant's wall timer paces the truth, docs/interface.md).
        if self.last_k is not None:
            # sensor ticks strictly between the previous truth and this one never reached us
            self.skipped += (k - 1) // self.n_sens - self.last_k // self.n_sens
        self.last_k = k
        if self.flight is not None and k % self.n_flight == 0 and not self.draining:
            self.sample_flight(values)
        if k % self.n_sens == 0:
            if self.draining:
                self.skipped += 1  # delivered before the stop, read after it: never answered
                return
            if self.timing is not None:
                self.timing.tick()  # real time: the wall period between the sensor ticks answered
            if self.schedule and self.mode == RunMode.LOCKSTEP:  # wait for the tick's faults message too
                self.truth_box[k] = values
                self.drain(k)
                return
            self.sample(values)
            self.published += 1

    def on_faults(self, raw: bytes) -> None:
        try:
            values = read_array_bytes(FAULTS, raw)
        except MalformedMessage as exc:
            self.reject("faults", exc)
            return
        k = tick_of(values[STAMP], self.base_period)
        if self.mode != RunMode.LOCKSTEP:
            self.latest_faults = (k, values)
        elif k % self.n_sens == 0:
            self.fault_box[k] = values
            self.drain(k)

    def drain(self, k: int) -> None:
        """Sample tick k once both its truth and its faults message are in (lockstep with faults)."""
        if k in self.truth_box and k in self.fault_box:
            self.sample(self.truth_box.pop(k), self.fault_box.pop(k))
            self.published += 1

    def sample(self, values, fault_values=None) -> None:
        t = values[STAMP]
        x = values[STATE]
        sf = values[SPECIFIC_FORCE]
        act = None
        if self.schedule:
            if fault_values is None and self.latest_faults is not None:  # real time: the latest faults message
                fault_values = self.latest_faults[1]
            if fault_values is not None:
                act = activity_from_values(self.schedule, tick_of(t, self.base_period), fault_values[FAULT_SLOTS])
        self.wind_state, wind_out = self.wind_block.step(
            t, self.wind_state, wind_inputs(x, self.wind_applied, act, math.sqrt), self.rngs["wind"])
        self.sensor_state, readings = self.sensors.step(
            t, self.sensor_state, sensor_inputs(x, sf, act),
            sensor_generators(self.rngs["sensors"], self.rngs["faults"], self.schedule))
        self.wind_applied = wind_out.velocity_local_mps
        # the GNC's inputs first: the GNC is next on the tick's chain, the plant needs the wind only
        # once the GNC's command is in
        self.pub["imu"].publish(imu_bytes(t, readings.quaternion, readings.body_rates_radps,
                                          readings.specific_force_mps2))
        if readings.position_m is not None:  # None: a position dropout, the tick has no PoseStamped
            self.pub["pose"].publish(pose_bytes(t, readings.position_m, readings.quaternion))
        self.pub["wind"].publish(array_bytes(WIND, (t, *self.wind_applied, 1.0 if wind_out.turbulence_active else 0.0)))

    def sample_flight(self, values) -> None:
        """Step the flight sensors on the tick's truth and publish what they give (the IMU sample; the GNSS
        fix and velocity, or a no-fix, at a delivery; the range at an altimeter sample).
        """
        t = values[STAMP]
        flight = self.flight
        self.flight_state, sample = flight.step(
            t, self.flight_state, flight_sensor_inputs(values[STATE], values[SPECIFIC_FORCE],
                                                       self.system.earth_rate_local_radps), self.flight_rngs)
        gyro_var, accel_var = self.imu_variances
        self.pub["imu_raw"].publish(raw_imu_bytes(t, sample.imu.angular_rate_radps, sample.imu.specific_force_mps2,
                                                  gyro_var, accel_var))
        msg = gnss_message(self.system.site, sample, flight.spec.gnss.latency_s)
        if msg is not None:
            self.pub["gnss_fix"].publish(navsatfix_bytes(msg.time_of_validity_s, msg.status, msg.latitude_deg,
                                                         msg.longitude_deg, msg.altitude_m, msg.enu_variances_m2))
            if sample.gnss is not None:
                self.pub["gnss_velocity"].publish(twist_bytes(msg.time_of_validity_s, msg.velocity_mps,
                                                              msg.velocity_variances_m2ps2))
        reading = range_as_read(sample.altimeter, flight.spec.altimeter)
        if reading is not None:
            a = flight.spec.altimeter
            sigma = a.range_sigma_m(reading.range_m if reading.valid else 0.0)
            self.pub["altimeter"].publish(range_bytes(t, reading.range_m, a.min_range_m, a.max_range_m,
                                                      math.radians(a.field_of_view_deg), sigma * sigma))

    def result(self) -> dict:
        out = super().result()
        out["sensor_ticks"] = {"published": self.published, "skipped": self.skipped, "repeated": self.repeated}
        return out


def main(argv=None) -> int:
    return main_for(SensorsNode, argv)


if __name__ == "__main__":
    sys.exit(main())
