"""Fault injection: specifications, triggers and the pure functions the blocks apply.

A scenario's ``faults:`` list becomes a :class:`FaultSchedule` (one
:class:`FaultSpec` per entry, in scenario order).  The schedule is a small
stateful stepper (not a block: it counts plant ticks), stepped once per plant tick k at the start of the
tick, before the wind (the same place in every engine, hosted by the plant
node in the ROS graph)::

    activity_k = schedule.step(k, tracker_state, altitude y_k, phase)

where ``phase`` is the reference phase of the last GNC tick before tick k (0 at
k = 0): the built-in guidance's phase manager run by the host on the true state
(:mod:`ltv_gnc.reference_phase`), never the phase the GNC under test reports, so
that a phase trigger acts whichever GNC flies.  The activity (which faults are
active, since which tick) is then an input of the blocks that host the faults:

* plant (:mod:`ltv_plant.plant`, through ``Controls.faults``): engine thrust
  loss, throttle stuck, slower throttle lag, cut-off; gimbal stuck, slew-rate
  loss, bias; an RCS thruster stuck on or off; the command link (GNC engine and
  gimbal commands delayed N plant ticks, or lost = the last received command
  held);
* sensors (:mod:`ltv_plant.sensors`): accelerometer / gyro bias, scale error,
  extra noise; attitude frozen; position bias or jump; position dropout; a
  delay of N sensor ticks;
* environment (:mod:`ltv_plant.environment`): a discrete gust, step or
  1-cosine.

Everything is tick-quantised and uses integers for the timing, so the in-process,
batch and ROS engines agree to the bit.  A fault never changes the arithmetic of a
tick where it is inactive: the blocks run their unfaulted code unless a fault is
active (an unfaulted run is bit-identical to one without a ``faults:`` section).

Triggers (first tick where the condition holds; a fault triggers once):

* ``time_s: T``      -- k * period >= T;
* ``phase: NAME``    -- the reference phase is NAME (ascent, horizontal, descent, braking);
* ``altitude_m: H`` with ``crossing: up`` (y_k >= H) or ``down`` (y_k <= H after
  the vehicle has been above H).

Active from the trigger tick k0 for ``duration_s`` (round(duration_s / period)
ticks: active while k0 <= k < k0 + n), or for ever when the duration is omitted.
A gust's duration is its length.

Random draws: only the ``*_noise`` kinds draw, three uniforms U[-1, 1) per active
fault per sensor tick from the run's ``faults`` stream (spawned after the
dispersion, sensor and wind streams, which therefore do not change), in fault
order; nothing is drawn while no noise fault is active.

The package's modules, one role each:

* :mod:`ltv_plant.faults.spec` -- the kinds, the triggers, :class:`FaultSpec` and the parsing;
* :mod:`ltv_plant.faults.schedule` -- :class:`FaultSchedule`, the triggers fired tick by tick;
* :mod:`ltv_plant.faults.effects` -- what the active faults do to the plant, the link, the RCS, the
  environment and the sensors;
* :mod:`ltv_plant.faults.draws` -- the campaigns' random faults (``fault_draws``).
"""
from __future__ import annotations

from .draws import draw_faults, validate_draws
from .effects import (
    LinkState,
    PlantFaultInputs,
    SensorFaultState,
    apply_link,
    apply_rcs,
    apply_sensors,
    gust_speed,
    gust_velocity,
    link_initial_state,
    plant_fault_inputs,
    sensor_initial_state,
)
from .schedule import Activity, FaultSchedule, TrackerState, activity_from_values
from .spec import (
    AXES,
    GUST_SHAPES,
    KINDS,
    MAX_FAULTS,
    PHASES,
    FaultSpec,
    FaultSpecError,
    Trigger,
    mission_phases,
    parse_fault,
    parse_faults,
)

__all__ = [
    "AXES", "GUST_SHAPES", "KINDS", "MAX_FAULTS", "PHASES", "FaultSpec", "FaultSpecError", "Trigger",
    "mission_phases", "parse_fault", "parse_faults",
    "Activity", "FaultSchedule", "TrackerState", "activity_from_values",
    "LinkState", "PlantFaultInputs", "SensorFaultState", "apply_link", "apply_rcs", "apply_sensors",
    "gust_speed", "gust_velocity", "link_initial_state", "plant_fault_inputs", "sensor_initial_state",
    "draw_faults", "validate_draws",
]
