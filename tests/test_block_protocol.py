"""Every block of a flight keeps the block contract of ltv_plant.block.

Each block of ``System.blocks`` (and the navigator and the guidance inside the GNC) declares the
:class:`ltv_plant.block.Block` protocol, steps with ``step(t, state, inputs, rng=None)``, has a
name and a positive period that is a whole number of plant ticks and gives its initial state; and
its step is pure: the same state, inputs and generator twice give the same bits, and the state
passed in is left as it was.  Checked mid-flight (after 3 s of the in-process tick) on scenarios
that exercise the draws (sensor noise, turbulence), the fault states (sensor, wind and plant
faults) and the flight sensors with their navigation (``sensors.model: flight``); the optimal
guidance in its descent (after 50 s: its plan tracked, and a step with a re-solve due), where it
differs from the capability guidance it flies up to the descent.  The reference phase, stepped beside the blocks by the
plant's host, keeps the contract too.
"""
from __future__ import annotations

import copy
import dataclasses
import inspect
import math
from pathlib import Path

import numpy as np
import pytest

from ltv_assembly.build import build
from ltv_assembly.scenario import load
from ltv_assembly.wiring import (
    flight_generators,
    flight_sensor_inputs,
    gnc_inputs,
    initial_controls,
    plant_controls,
    rcs_inputs,
    sensor_generators,
    sensor_inputs,
    wind_inputs,
)
from ltv_engines.tick import Held, Schedule, step_blocks
from ltv_gnc.flight_navigation import FlightNavigator
from ltv_gnc.optimal_guidance import OptimalGuidance
from ltv_plant.block import Block, ticks_per_period
from ltv_plant.dynamics import Y
from ltv_plant.flight_sensors.suite import FlightSensorBlock

SCEN = Path(__file__).resolve().parents[1] / "scenarios"

FAULTS = [
    {"kind": "accel_noise", "trigger": {"time_s": 1.0}, "duration_s": 10.0, "half_width_mps2": 0.05},
    {"kind": "attitude_frozen", "trigger": {"time_s": 2.5}, "duration_s": 1.0},
    {"kind": "gust", "trigger": {"time_s": 2.0}, "duration_s": 2.0, "speed_mps": 2.0},
    {"kind": "gimbal_bias", "trigger": {"time_s": 1.5}, "duration_s": 10.0, "bias_deg": 0.2},
    {"kind": "rcs_stuck", "trigger": {"time_s": 2.0}, "duration_s": 10.0, "thruster": 2, "state": "on"},
]
CASES = {
    "case1 with sensor noise": ("case1", {"sensors": {"enabled": True}}),
    "case2 turbulence, truth-fed": ("case2_turbulence", {"environment": {"turbulence_layer_m": [0.0, 500.0]},
                                                         "navigation": {"mode": "truth"}}),
    "case1 with faults": ("case1", {"sensors": {"enabled": True}, "faults": FAULTS}),
    "case1 on the flight sensors": ("case1", {"sensors": {"enabled": True, "model": "flight"}}),
    # case 1's descent starts about 45 s in: at 50 s the optimal guidance flies its plan
    "case1 optimal guidance, in its descent": ("case1", {"sensors": {"enabled": True},
                                                         "mission": {"guidance": "optimal"}}, 50.0),
}


def same(a, b) -> bool:
    """Equal to the bit (NaN equal to NaN), through tuples, lists, dicts, dataclasses and arrays."""
    if dataclasses.is_dataclass(a) and not isinstance(a, type):
        return type(a) is type(b) and all(same(getattr(a, f.name), getattr(b, f.name))
                                          for f in dataclasses.fields(a))
    if isinstance(a, dict):
        return type(a) is type(b) and list(a) == list(b) and all(same(a[key], b[key]) for key in a)
    if isinstance(a, np.ndarray) or isinstance(b, np.ndarray):
        a, b = np.asarray(a), np.asarray(b)
        return a.shape == b.shape and a.dtype == b.dtype and bool(
            np.array_equal(a, b, equal_nan=a.dtype.kind == "f"))
    if isinstance(a, (tuple, list)):
        return type(a) is type(b) and len(a) == len(b) and all(same(u, v) for u, v in zip(a, b))
    if isinstance(a, float) and isinstance(b, float):
        return a == b or (math.isnan(a) and math.isnan(b))
    return type(a) is type(b) and a == b


def mid_flight(name: str, overrides: dict, seconds: float = 3.0):
    """The system, its generators and, after ``seconds`` of flight, each block's (state, inputs, rng)."""
    cfg = load(SCEN / f"{name}.yaml", overrides)
    system, rngs = build(cfg, 7)
    plant, base = system.plant, system.plant.period_s
    schedule = Schedule.of(system)
    flight = system.flight_sensors
    flight_rngs = flight_generators(rngs) if flight is not None else None
    ps = plant.initial_state()
    held = Held.initial(system)
    controls = initial_controls(ps.x)
    out = plant.output(ps, controls)
    for k in range(round(seconds / base)):
        controls = step_blocks(system, schedule, held, k, k * base, out, controls, rngs["wind"], rngs["sensors"],
                               math.sqrt, rngs.get("faults"), flight_rngs)
        ps, out = plant.step(k * base, ps, controls)
    x, act, cmd = out.x, held.activity, held.command
    assert ps.x[Y] > 1.0 and not ps.landed  # in flight
    gnc = system.gnc
    # what the navigator reads: the paper's readings, or the flight sensors' samples since the last GNC tick
    readings = held.readings if flight is None else held.flight_window
    if flight is not None:
        assert readings  # the samples of a GNC period, a GNC tick not yet due
    g_inputs = gnc_inputs(readings, x, system.truth_fed)
    cases = {
        system.wind.name: (held.wind_state, wind_inputs(x, controls.wind_local_mps, act, math.sqrt), rngs["wind"]),
        system.sensors.name: (held.sensor_state, sensor_inputs(x, out.specific_force_body, act),
                              sensor_generators(rngs["sensors"], rngs.get("faults"), system.faults)),
        gnc.name: (held.gnc_state, g_inputs, None),
        gnc.navigator.name: (held.gnc_state.nav, readings, None),
        gnc.guidance.name: (held.gnc_state.guidance, held.estimate, None),
        system.rcs.name: (held.rcs_state, rcs_inputs(cmd), None),
        plant.name: (ps, plant_controls((cmd.throttle_cmd, cmd.gimbal_n_cmd, cmd.gimbal_m_cmd),
                                        held.rcs_out.roll_deflection, held.wind_out.velocity_local_mps, act,
                                        held.rcs_out.thrusters if system.faults else None), None),
        system.reference_phase.name: (held.phase_state, x, None),
    }
    if flight is not None:
        cases[flight.name] = (held.flight_state, flight_sensor_inputs(x, out.specific_force_body,
                                                                      system.earth_rate_local_radps),
                              flight_generators(rngs))
    return system, cases, k * base, act


@pytest.mark.parametrize("case", sorted(CASES))
def test_every_block_keeps_the_block_contract(case):
    system, cases, t, activity = mid_flight(*CASES[case])
    if system.faults:  # the fault states are exercised: every fault acts
        assert all(activity.active)
    blocks = (*system.blocks, system.gnc.navigator, system.gnc.guidance, system.reference_phase)
    assert {b.name for b in blocks} == set(cases)  # each block once, by its own name
    kinds = {type(b) for b in blocks}
    overrides = CASES[case][1]
    if overrides.get("sensors", {}).get("model") == "flight":  # the flight sensors and their navigation are checked
        assert FlightSensorBlock in kinds and FlightNavigator in kinds
    optimal = overrides.get("mission", {}).get("guidance") == "optimal"
    if optimal:  # the optimal guidance, flying its plan
        assert OptimalGuidance in kinds and cases[system.gnc.guidance.name][0].plan is not None
    for block in blocks:
        assert Block in type(block).__mro__, f"{block.name} does not declare ltv_plant.block.Block"
        params = list(inspect.signature(block.step).parameters.values())
        assert [p.name for p in params] == ["t", "state", "inputs", "rng"], block.name
        assert params[3].default is None, block.name
        assert isinstance(block.name, str) and block.name
        assert isinstance(block.period_s, float) and block.period_s > 0.0, block.name
        assert ticks_per_period(block, system.plant.period_s) >= 1
        block.initial_state()
        assert_pure_step(block, t, *cases[block.name])
    if optimal:  # and a step whose periodic re-solve is due: the convex solve inside the step
        guidance = system.gnc.guidance
        state, inputs, _ = cases[guidance.name]
        due = state._replace(plan=state.plan._replace(next_solve_s=state.tick * guidance.period_s))
        new_state, _ = assert_pure_step(guidance, t, due, inputs, None)
        assert len(new_state.log) == len(due.log) + 1 and new_state.log[-1]["why"] == "resolve"


def assert_pure_step(block, t, state, inputs, rng):
    """Step ``block`` twice on the same arguments: the same bits, the state and inputs left as they were."""
    kept_state, kept_inputs = copy.deepcopy(state), copy.deepcopy(inputs)
    first = block.step(t, state, inputs, copy.deepcopy(rng))
    second = block.step(t, state, inputs, copy.deepcopy(rng))
    assert same(first, second), f"{block.name}: the same step twice gave different results"
    assert same(state, kept_state), f"{block.name}: step changed the state passed in"
    assert same(inputs, kept_inputs), f"{block.name}: step changed its inputs"
    return first


def test_the_purity_check_catches_a_step_that_changes_its_state():
    class Leaky:
        def step(self, t, state, inputs, rng=None):
            state[0] += 1.0
            return state, None

    state = np.zeros(2)
    kept = copy.deepcopy(state)
    Leaky().step(0.0, state, None)
    assert not same(state, kept)
    assert not same((1.0, 2.0), (1.0, 2.0000000000000004)) and same((math.nan,), (math.nan,))
    assert not same({"t_s": np.zeros(2)}, {"t_s": np.ones(2)}) and same({"t_s": np.zeros(2)}, {"t_s": np.zeros(2)})

    @dataclasses.dataclass(frozen=True)
    class Solution:
        times_s: np.ndarray

    assert not same(Solution(np.zeros(2)), Solution(np.array([0.0, 1e-300])))
    assert same(Solution(np.zeros(2)), Solution(np.zeros(2)))
