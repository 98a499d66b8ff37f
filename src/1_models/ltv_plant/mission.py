"""The kinds of mission a scenario's ``mission.kind`` names (:class:`MissionKind`).

The guidance flies them (:class:`ltv_gnc.guidance_types.Mission`); the fault triggers read them
too (a ``horizontal`` phase exists only in a horizontal mission, :mod:`ltv_plant.faults`), and the
GNC's package builds on the plant's, so the vocabulary lives here.
"""
from __future__ import annotations

from enum import StrEnum


class MissionKind(StrEnum):
    """The flight plans of section 5.2: up and down, or up, across and down."""

    VERTICAL = "vertical"
    """Scenario 1: the ascent to y_d, then the descent."""
    HORIZONTAL = "horizontal"
    """Scenario 2: the ascent to y_d, the horizontal flight to x_d (a ``HORIZONTAL`` phase), then the descent."""
