"""The closed sets that several layers name: engines, run modes, GNC sources, sensor models, throttle
lags, exit codes.

Each is an enum whose members are also plain values (:class:`enum.StrEnum`,
:class:`enum.IntEnum`), so a scenario, a command line or a ``summary.json`` that
holds ``"ros"`` or ``2`` compares equal to the member and nothing written changes.
"""
from __future__ import annotations

from enum import IntEnum, StrEnum


class Engine(StrEnum):
    """How a flight is flown.

    ``ROS`` and ``INPROCESS`` fly one flight (``ltv run``); a campaign (``ltv mc``)
    may also fly its members in the ``BATCH`` engine (many members at once).
    """

    ROS = "ros"
    INPROCESS = "inprocess"
    BATCH = "batch"
    BODY = "body"
    """A generic rigid body (``body.enabled``) flown alone in one loop (``ltv_engines.body``): what
    ``ltv run`` and ``ltv verify`` fly for a body scenario, written as the engine of its summary."""


FLIGHT_ENGINES = (Engine.ROS, Engine.INPROCESS)
"""The engines of a single flight (``ltv run``, :func:`ltv.api.fly`)."""
CAMPAIGN_ENGINES = (Engine.BATCH, Engine.INPROCESS, Engine.ROS)
"""The engines of a campaign's members (``ltv mc``, :func:`ltv.api.campaign`)."""


class RunMode(StrEnum):
    """How the ROS graph is paced: by the plant's ticks or by the wall clock."""

    LOCKSTEP = "lockstep"
    REALTIME = "realtime"


class GncSource(StrEnum):
    """Where the ROS graph's GNC comes from (``ltv run --gnc``)."""

    BUILTIN = "builtin"
    """The built-in GNC node, started with the graph."""
    EXTERNAL = "external"
    """A GNC started elsewhere (``--gnc-cmd`` or by someone else): the plant waits for it."""


class SensorModel(StrEnum):
    """What the sensors measure (a scenario's ``sensors.model``; docs/sensors.md)."""

    PAPER = "paper"
    """The truth plus the uniform noise of section 6.3 on the IMU and pose topics."""
    FLIGHT = "flight"
    """Also the IMU, GNSS and altimeter of the ``imu``, ``gnss`` and ``altimeter`` sections, on their own
    topics; the built-in GNC navigates on them."""


class ThrottleLag(StrEnum):
    """What the throttle's first-order lag acts on (a scenario's ``actuators.throttle_lag``)."""

    CLIPPED = "clipped"
    """The throttle command limited to [0, 1] before the lag (a real actuator)."""
    UNCLIPPED = "unclipped"
    """The raw u_T, only the lag's output limited (the paper's reproduction; the in-process and batch
    engines only: the contract bounds ``throttle_cmd``)."""


class ExitCode(IntEnum):
    """Exit codes of the ``ltv`` command (each command's ``--help`` says which it uses)."""

    OK = 0
    FAILED = 1
    BAD_INPUT = 2
    REFUSED = 3
    """The input is valid but the planner refuses the mission: beyond the vehicle (nothing flown)."""
    INTERRUPTED = 130
