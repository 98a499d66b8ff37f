"""The guidance's vocabulary: the flight phases (:class:`Phase`), the kinds of guidance
(:class:`GuidanceKind`, described in :mod:`ltv_gnc.guidance`), the flight plan (:class:`Mission`, of
a :class:`~ltv_plant.mission.MissionKind`), the guidance's state and its output.

:mod:`ltv_gnc.guidance` re-exports these names; the kernels of :mod:`ltv_gnc.guidance_kernels` read
the phase and kind numbers.
"""
from __future__ import annotations

from dataclasses import dataclass
from enum import IntEnum, StrEnum
from typing import NamedTuple

from ltv_plant.mission import MissionKind

from .trim import Trim


class Phase(IntEnum):
    """The flight phases of the phase manager (section 5.2), as the status topic numbers them.

    The kernels hold the phase as a float in the state vector and compare it with
    ``Phase.X.value`` (numba does not compare an IntEnum member with a float).
    """

    ASCENT = 0
    HORIZONTAL = 1
    DESCENT = 2
    BRAKING = 3
    TOUCHDOWN = 4


class GuidanceKind(StrEnum):
    """The kinds of guidance a scenario's ``mission.guidance`` names (module docstring)."""

    CAPABILITY = "capability"
    PAPER = "paper"
    SHAPED = "shaped"
    OPTIMAL = "optimal"  # capability up to the descent, then ltv_gnc.optimal_guidance (no kernel of its own)

    @property
    def code(self) -> float:
        """The kind's number in the guidance's parameter vector (``GP_KIND``)."""
        return float(list(GuidanceKind).index(self))


KIND_CAPABILITY, KIND_PAPER, KIND_SHAPED = (GuidanceKind(k).code for k in ("capability", "paper", "shaped"))
"""The kernels' numbers of the kinds (:attr:`GuidanceKind.code`; a kernel cannot read a StrEnum)."""


@dataclass(frozen=True)
class Mission:
    """The scenario's flight plan (section 5.2)."""

    kind: MissionKind = MissionKind.VERTICAL  # scenario 1, or HORIZONTAL: scenario 2
    speed_mps: float = 10.0  # V
    altitude_m: float = 400.0  # y_d
    distance_m: float = 0.0  # x_d (horizontal only)
    lateral_target_m: float = 0.0  # z_d
    braking_altitude_m: float = 2.0  # y_f: where the final descent at V_y4 begins (not given by the paper)
    braking_speed_mps: float = 1.0  # V_y4
    vertical_reference_accel_mps2: float = 0.0  # capability: upper bound of the V_yd ramps (0: none); paper: unused
    horizontal_reference_accel_mps2: float = 1.0
    touchdown_altitude_m: float = 0.05
    position_reference_speed_mps: float = 0.5  # top speed of the x reference toward x_d after the stop
    position_reference_accel_mps2: float = 0.05  # its acceleration limit (no velocity-reference step)
    settle_speed_mps: float = 0.05  # after the stop over x_d, descend once |V_x| is below this
    guidance: str = GuidanceKind.CAPABILITY.value  # a GuidanceKind: capability, paper or shaped
    thrust_margin: float = 0.7  # share of the excess thrust T0/m - g a planned upward ramp may use
    min_thrust_ratio: float = 0.5  # thrust kept >= this x weight while a ramp accelerates downward
    propellant_reserve_kg: float = 2.0  # the planner's reserve (ltv_gnc.planner); not used in flight
    optimal_resolve_hz: float = 1.0  # optimal guidance: re-solves of the descent per second (0: none)

    @property
    def target(self) -> tuple[float, float]:
        """Landing target (x, z) in the local frame."""
        x = self.distance_m if self.kind == MissionKind.HORIZONTAL else 0.0
        return x, self.lateral_target_m


class GuidanceState(NamedTuple):
    """The state of :class:`Guidance`: phase, velocity references [m/s], the stop flag, the last trim,
    the mass estimate [kg], the last throttle and the shaped position references [m, m/s].
    """

    phase: int
    vxd: float
    vyd: float
    stopping: bool
    trim: Trim | None
    mass_estimate: float
    last_throttle: float
    y_ref: float  # shaped altitude reference of the horizontal phase (integral of V_yd)
    x_ref: float  # shaped abscissa reference of the vertical phases (slews to x_d)
    vx_ref: float  # its rate, the velocity feed-forward of eq. (20)
    vyd_plan: float = 0.1  # capability mode: V_yd before the throttle-lag filter (the planned reference)
    z_ref: float = 0.0  # capability mode: lateral position reference, moved from the pad to z_d (eq. (20)-(21) z term)
    vz_ref: float = 0.0  # its rate, the velocity feed-forward


class GuidanceOutput(NamedTuple):
    """The command of one update (throttle, gimbal angles [rad], roll command) and what produced it:
    phase, velocity references [m/s], pitch reference [rad], the trim's throttle and gimbal [rad].
    """

    throttle_cmd: float
    gimbal_n_cmd: float
    gimbal_m_cmd: float
    roll_cmd: float
    phase: int
    vxd: float
    vyd: float
    pitch_ref_rad: float
    throttle_trim: float
    gimbal_n_trim: float
