"""Reaction control system in roll (paper, section 2.7)."""
from .pwpf import (
    PwpfModulator,
    PwpfOutput,
    PwpfParams,
    PwpfState,
    dead_zone,
    minimum_pulse_width,
    saturation_input,
    schmitt_trigger,
    static_duty_cycle,
    static_off_time,
    static_on_time,
    static_pulse_frequency,
    thruster_mapping,
)

__all__ = [
    "PwpfModulator",
    "PwpfOutput",
    "PwpfParams",
    "PwpfState",
    "dead_zone",
    "minimum_pulse_width",
    "saturation_input",
    "schmitt_trigger",
    "static_duty_cycle",
    "static_off_time",
    "static_on_time",
    "static_pulse_frequency",
    "thruster_mapping",
]
