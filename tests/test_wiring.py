"""The connections between the blocks exist once, in ltv_assembly.wiring, and make what their names say.

The engines' tick and the ROS nodes build a block's inputs only through the wiring functions: no
module of src/ but ltv_assembly/wiring.py constructs the input types of the blocks (a scan of the
sources' syntax trees).  The functions themselves are checked against values written by hand.
"""
from __future__ import annotations

import ast
import math
from pathlib import Path

import numpy as np

from ltv_assembly.wiring import (gnc_inputs, initial_controls, plant_controls, rcs_inputs, sensor_generators,
                                 sensor_inputs, wind_inputs)
from ltv_gnc.guidance import GuidanceOutput
from ltv_plant.dynamics import STATE_FIELDS
from ltv_plant.faults import FaultSchedule, parse_faults
from ltv_plant.sensors import SensorGenerators

SRC = Path(__file__).resolve().parents[1] / "src"
WIRING = SRC / "2_contract" / "ltv_assembly" / "wiring.py"
INPUT_TYPES = {"SensorTruth", "SensorInputs", "WindInputs", "Controls", "GncInputs", "FlightTruth",
               "FlightGenerators", "SensorGenerators"}
"""The inputs of the blocks (and the truths inside the sensors' inputs, the generators they draw from)."""


def constructions(source: str, filename: str = "<src>") -> list[tuple[int, str]]:
    """(line, type) of every call of an input type's constructor in ``source`` (``Controls(...)``,
    ``dynamics.Controls(...)``); a class method such as ``Controls.holding(x)`` is not one."""
    found = []
    for node in ast.walk(ast.parse(source, filename)):
        if isinstance(node, ast.Call):
            f = node.func
            name = f.id if isinstance(f, ast.Name) else f.attr if isinstance(f, ast.Attribute) else None
            if name in INPUT_TYPES:
                found.append((node.lineno, name))
    return found


def test_the_scan_finds_a_construction_and_only_a_construction():
    src = ("from ltv_plant import dynamics\n"
           "u = Controls(1.0, 0.0, 0.0, 0.0)\n"
           "w = dynamics.WindInputs(1.0, 2.0)\n"
           "v = Controls.holding(x)\n"
           "class SensorTruth(NamedTuple):\n    pass\n")
    assert constructions(src) == [(2, "Controls"), (3, "WindInputs")]


def test_the_blocks_inputs_are_constructed_in_the_wiring_module_only():
    outside = []
    for path in sorted(SRC.rglob("*.py")):
        if path == WIRING:
            continue
        outside += [(str(path.relative_to(SRC)), line, name)
                    for line, name in constructions(path.read_text(), str(path))]
    assert outside == [], f"block inputs constructed outside ltv_assembly/wiring.py: {outside}"
    made = {name for _, name in constructions(WIRING.read_text())}
    assert made == INPUT_TYPES  # and every one of them is made there


def state(**values) -> tuple:
    """A state vector whose named components are ``values`` (the others 0.0)."""
    return tuple(float(values.get(name, 0.0)) for name in STATE_FIELDS)


def test_the_wind_sees_the_altitude_and_the_speed_relative_to_the_wind_applied():
    # V - W = (3, 4, 12): |V - W| = 13 exactly
    x = state(y=225.0, vx=4.0, vy=-1.0, vz=12.5)
    w = wind_inputs(x, (1.0, -5.0, 0.5), "gust", math.sqrt)
    assert (w.altitude_m, w.airspeed_mps, w.faults) == (225.0, 13.0, "gust")


def test_the_wind_inputs_of_a_batch_are_its_members_bit_for_bit():
    rng = np.random.default_rng(3)
    x = tuple(rng.normal(size=5) * 30.0 for _ in STATE_FIELDS)
    wind = tuple(rng.normal(size=5) for _ in range(3))
    batch = wind_inputs(x, wind, None, np.sqrt)
    for i in range(5):
        one = wind_inputs(tuple(float(v[i]) for v in x), tuple(float(v[i]) for v in wind), None, math.sqrt)
        assert (float(batch.altitude_m[i]), float(batch.airspeed_mps[i])) == (one.altitude_m, one.airspeed_mps)


def test_the_sensors_see_position_attitude_rates_and_specific_force_by_name():
    x = state(x=1.0, y=2.0, z=3.0, vx=-1.0, vy=-2.0, vz=-3.0, q1=0.1, q2=0.2, q3=0.3, q4=0.9, p=0.01, q=0.02, r=0.03,
              mass=90.0, throttle=0.6)
    inputs = sensor_inputs(x, (0.5, 9.5, -0.5), "activity")
    assert inputs.truth.position_m == (1.0, 2.0, 3.0)
    assert inputs.truth.quaternion == (0.1, 0.2, 0.3, 0.9)
    assert inputs.truth.body_rates_radps == (0.01, 0.02, 0.03)
    assert inputs.truth.specific_force_mps2 == (0.5, 9.5, -0.5)
    assert inputs.faults == "activity"


def test_the_gnc_reads_the_true_state_only_when_truth_fed():
    x = state(x=1.0, y=2.0, z=3.0, vx=4.0, vy=5.0, vz=6.0, q4=1.0, p=0.1, q=0.2, r=0.3)
    fed = gnc_inputs("readings", x, True)
    assert fed.readings == "readings"
    assert (fed.truth.position, fed.truth.velocity) == ((1.0, 2.0, 3.0), (4.0, 5.0, 6.0))
    assert (fed.truth.quaternion, fed.truth.body_rates) == ((0.0, 0.0, 0.0, 1.0), (0.1, 0.2, 0.3))
    assert gnc_inputs("readings", None, False).truth is None


def test_the_plant_gets_the_commands_the_roll_deflection_the_wind_and_the_faults():
    command = GuidanceOutput(0.7, 0.01, -0.02, 0.4, 0, 0.0, 10.0, 1.5, 0.69, 0.0)
    assert rcs_inputs(command) == 0.4
    u = plant_controls((command.throttle_cmd, command.gimbal_n_cmd, command.gimbal_m_cmd), -1.0, (0.1, 0.2, 0.3))
    assert u == (0.7, 0.01, -0.02, -1.0, 0.1, 0.2, 0.3, None, None)
    u = plant_controls((0.7, 0.01, -0.02), -1.0, (0.1, 0.2, 0.3), "activity", [1.0, 0.0, 1.0, 0.0])
    assert (u.faults, u.thrusters) == ("activity", (1.0, 0.0, 1.0, 0.0))
    u0 = initial_controls(state(throttle=0.8, gimbal_n=0.0, gimbal_m=0.0))
    assert u0 == (0.8, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, None, None)


def test_the_sensors_get_the_fault_generator_only_with_faults():
    noise, fault_noise = np.random.default_rng(1), np.random.default_rng(2)
    assert sensor_generators(noise, fault_noise, FaultSchedule()) is noise
    faults = FaultSchedule(parse_faults([{"kind": "accel_noise", "trigger": {"time_s": 0.0}, "duration_s": 1.0,
                                          "half_width_mps2": 0.1}]))
    assert sensor_generators(noise, fault_noise, faults) == SensorGenerators(noise, fault_noise)
