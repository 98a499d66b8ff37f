"""Guidance law (paper section 2.4, eqs. (17)-(21)) and the phase manager.

Phases (section 5.2): ASCENT at V_yd = +V; HORIZONTAL at altitude y_d with
V_xd = V (scenario 2 only), ending with a stop over x_d; DESCENT at V_yd = -V;
BRAKING to V_y4; TOUCHDOWN once on the ground.

Three modes (``Mission.guidance``); the law (17)-(21) and the gains are the same in all:

* ``capability`` (the default): the references and the phase switching are planned from
  what the vehicle can do at the GNC's own mass estimate (:func:`ramp_limits`): V_yd ramps at
  most 70 % of the excess thrust acceleration up and 0.5 g down (thrust kept at half the weight
  for attitude authority), the planned V_yd filtered with the throttle lag tau_T so the
  reference's acceleration never changes faster than the thrust can, the apex / level-off
  started V^2 / (2 a) + V tau_T early, and the braking from the altitude
  (:func:`braking_profile`) so that V_y4 is reached at y_f (``braking_altitude_m``: where the
  final V_y4 descent begins).  ``vertical_reference_accel_mps2`` /
  ``horizontal_reference_accel_mps2`` are upper bounds of the ramps.
* ``paper``: the law as printed -- raw V_yd steps (+V, -V at y_d, -V_y4 at y_f), the
  horizontal V_xd still ramped (the raw horizontal step does not settle with a +-10 deg gimbal).
* ``shaped`` (the guidance of the first sessions, kept for comparison): each V_yd is slewed toward
  its phase target at ``vertical_reference_accel_mps2`` (0: a raw step), each phase change started
  early enough for its ramp to end at the switching point, braking from y_f plus the ramp length.
  Fixed ramps: a heavy vehicle early in a short flight may not follow them (issue 10).

The law has no integrators, so saturation of the actuators needs no anti-windup; the
commands are clamped to the actuator ranges before they are sent (except the throttle with
``ActuatorParams.throttle_lag_unclipped``, the paper-reproduction actuator).
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from enum import IntEnum
from typing import NamedTuple

import numpy as np

from ltv_plant.dynamics import PlantModel
from ltv_plant.ops import SCALAR, ops_for
from ltv_plant.quaternion import error_quaternion, rotation_local_to_body

from .gains import Gains
from .trim import Trim, solve_trim


class Phase(IntEnum):
    ASCENT = 0
    HORIZONTAL = 1
    DESCENT = 2
    BRAKING = 3
    TOUCHDOWN = 4


@dataclass(frozen=True)
class Mission:
    """The scenario's flight plan (section 5.2)."""

    kind: str = "vertical"  # 'vertical' (scenario 1) or 'horizontal' (scenario 2)
    speed_mps: float = 10.0  # V
    altitude_m: float = 400.0  # y_d
    distance_m: float = 0.0  # x_d (horizontal only)
    lateral_target_m: float = 0.0  # z_d
    braking_altitude_m: float = 2.0  # y_f: where the final descent at V_y4 begins (not given by the paper)
    braking_speed_mps: float = 1.0  # V_y4
    vertical_reference_accel_mps2: float = 0.0  # capability mode: upper bound of the V_yd ramps (0: none); paper mode: unused
    horizontal_reference_accel_mps2: float = 1.0
    touchdown_altitude_m: float = 0.05
    position_reference_speed_mps: float = 0.5  # top speed of the x reference toward x_d after the stop
    position_reference_accel_mps2: float = 0.05  # its acceleration limit (no velocity-reference step)
    settle_speed_mps: float = 0.05  # after the stop over x_d, descend once |V_x| is below this
    guidance: str = "capability"  # 'shaped' (fixed-slew ramps), 'capability' (planned from the vehicle) or 'paper'
    thrust_margin: float = 0.7  # share of the excess thrust T0/m - g a planned upward ramp may use
    min_thrust_ratio: float = 0.5  # thrust kept >= this x weight while a ramp accelerates downward
    propellant_reserve_kg: float = 2.0  # the planner's reserve (ltv_gnc.planner); not used in flight

    @property
    def target(self) -> tuple[float, float]:
        """Landing target (x, z) in the local frame."""
        x = self.distance_m if self.kind == "horizontal" else 0.0
        return x, self.lateral_target_m


class GuidanceState(NamedTuple):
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


def _slew(value, target, max_step, ops=SCALAR):
    """Move ``value`` toward ``target`` by at most ``max_step`` (<= 0: jump to the target)."""
    up, down = value + max_step, value - max_step
    slewed = ops.where(target > up, up, ops.where(target < down, down, target))
    return ops.where(max_step <= 0.0, target, slewed)


def _move_reference(x_ref, v_ref, target, v_max, a_max, t, ops=SCALAR):
    """Move a position reference toward ``target`` with |v| <= v_max and |dv/dt| <= a_max.

    The speed aimed at is the largest that can still stop at the target,
    sqrt(2 a_max |target - x_ref|), so the reference arrives without overshoot;
    the velocity is the feed-forward of eq. (20).  Returns (x_ref, vx_ref)."""
    gap = target - x_ref
    v_goal = ops.minimum(v_max, ops.sqrt(2.0 * a_max * ops.fabs(gap)))
    v_goal = ops.where(gap > 0, v_goal, -v_goal)
    v_new = _slew(v_ref, v_goal, a_max * t, ops)
    x_new = x_ref + 0.5 * (v_ref + v_new) * t
    reached = (target - x_new) * gap <= 0.0
    return ops.where(reached, target, x_new), ops.where(reached, 0.0, v_new)


def _stop_distance(speed, accel, ops=SCALAR):
    """Distance to slew ``speed`` to 0 at ``accel`` (0 for a raw step, accel <= 0)."""
    raw = accel <= 0.0
    return ops.where(raw, 0.0, speed * speed / (2.0 * ops.where(raw, 1.0, accel)))


def _limit(u, limit, ops):
    """Saturate a linear-coordinate signal to +-limit (limit <= 0: no limit)."""
    return u if limit <= 0.0 else ops.clip(u, -limit, limit)


ASCENT, HORIZONTAL, DESCENT, BRAKING, TOUCHDOWN = (int(p) for p in Phase)

A_FLOOR_MPS2 = 0.05
"""Smallest ramp acceleration the capability plan uses (a vehicle that cannot hover gets this, and the
planner refuses its mission: :mod:`ltv_gnc.planner`)."""

HORIZONTAL_LAG_S = 0.6
"""How late V_x follows V_xd [s]: V_x is steered through the attitude (u_x of (21) tilts the vehicle,
the tilt tilts the thrust), whose closed loop answers a 1 m/s^2 V_xd ramp about 0.6 s late in the
full model (case 2, 7 m/s).  The capability guidance starts the stop over x_d V_xd tau_x earlier
(the vehicle is that far behind its reference); the planner models V_x as this first-order lag."""


def ramp_limits(model: PlantModel, ms: Mission, mass, ops=SCALAR):
    """The reference accelerations the capability plan may ask for at the estimated ``mass``.

    Returns ``(a_up, a_dn, a_h)`` [m/s^2]:

    * ``a_up`` (speeding up the ascent, braking the descent): ``thrust_margin`` (0.7) of the excess
      acceleration of full thrust, eta (T0 u_max / m - g).  The other 30 % is the velocity loop's
      authority to absorb the throttle lag (tau_T = 0.5 s: the tracking error of a ramp), the
      dispersion of the true mass (2 % 1 sigma) and the drag of the ascent.
    * ``a_dn`` (slowing the ascent at the apex or the level-off, speeding up the descent): the engine
      is throttled down but kept at ``min_thrust_ratio`` (0.5) of the weight, a_dn = (1 - 0.5) g, so
      that the thrust vector keeps its attitude authority (at zero throttle the gimbal has none).
    * ``a_h`` (V_xd ramps of the horizontal flight): the tilt of the thrust, eta sqrt((T0 u_max / m)^2
      - g^2).
    Each is bounded by the scenario's ``vertical_reference_accel_mps2`` (resp.
    ``horizontal_reference_accel_mps2``) when that is above 0, and floored at ``A_FLOOR_MPS2``.
    Works on floats and (N,) arrays."""
    veh, act = model.vehicle, model.actuators
    g = model.gravity_mps2
    t_w = veh.thrust_max_n * act.throttle_max / mass  # full-thrust acceleration
    a_up = ms.thrust_margin * (t_w - g)
    a_dn = g * (1.0 - ms.min_thrust_ratio) + 0.0 * mass
    a_h = ms.thrust_margin * ops.sqrt(ops.maximum(t_w * t_w - g * g, 0.0))
    cap_v, cap_h = ms.vertical_reference_accel_mps2, ms.horizontal_reference_accel_mps2
    a_up = ops.where(cap_v > 0.0, ops.minimum(a_up, cap_v), a_up)
    a_dn = ops.where(cap_v > 0.0, ops.minimum(a_dn, cap_v), a_dn)
    a_h = ops.where(cap_h > 0.0, ops.minimum(a_h, cap_h), a_h)
    return ops.maximum(a_up, A_FLOOR_MPS2), ops.maximum(a_dn, A_FLOOR_MPS2), ops.maximum(a_h, A_FLOOR_MPS2)


def braking_profile(ms: Mission, y, vyd, a_up, lag_s, ops=SCALAR):
    """The descent's velocity reference from the altitude (capability mode), negative down.

    The braking from the descent speed to V_y4 at ``a_up`` must end at y_f (``braking_altitude_m``,
    where the final V_y4 descent begins), so at altitude h above y_f the descent may be at most
    sqrt(V_y4^2 + 2 a_up h) fast.  The altitude used is the one predicted one throttle lag ahead,
    y + V_yd tau_T: the engine answers a command about tau_T late, in which time the vehicle still
    covers |V_yd| tau_T (5 m at 10 m/s; 0.5 m at V_y4, so the final descent starts 0.5 m above y_f).
    Being a function of the altitude and not of the time, the profile re-plans every tick: a
    vehicle that lags behind it meets a reference that asks for more thrust, within the authority
    kept by ``thrust_margin``."""
    h = ops.maximum(y + vyd * lag_s - ms.braking_altitude_m, 0.0)
    v4 = ms.braking_speed_mps
    return -ops.minimum(ops.sqrt(v4 * v4 + 2.0 * a_up * h), ms.speed_mps)


@dataclass(frozen=True)
class Guidance:
    """Phase manager, reference shaping, base movement and the law (18)-(21).

    ``signal_limit_vertical`` / ``signal_limit_horizontal`` (default 0: off, the paper's law)
    optionally saturate the linear-coordinate signals u_x, u_y, u_z of eq. (20) (ascent,
    descent, braking) and eq. (21) (horizontal flight) before eq. (18) projects them on the
    body axes.  Why one may want it: (18) multiplies them by the attitude terms a_ij, so a
    large velocity error -- the raw V_yd steps of scenario 1 (vertical_reference_accel 0)
    give |u_y| = k9 |V_y - V_yd| up to 20 at the apex -- becomes an attitude gain: u_y a_32
    adds 2 q3 u_y (about 1.4 u_y) per unit q2 to the lateral command, up to 3x the k6 term.
    At the 50 Hz GNC rate that destabilises the lightly damped fast TVC mode (about
    20 rad/s): linearised over one tick at t = 1 s of the raw-step case 1 its real part is
    +1.7 1/s without a limit and -0.6 with +-0.5, and any lateral perturbation (0.01 m/s,
    a 0.1 m/s side wind, the 6.3 sensor noise) crashed the vehicle.  With 0.3 / 1.0 a
    500-member raw-step campaign (gimbal slew 60 deg/s) landed 486.  The shaped references
    of the scenarios (vertical_reference_accel 5 m/s^2 in case 1) keep the velocity errors
    small and fly the noise without it, so it is off by default; it is not a scenario key.

    Batch form: every state leaf may be an (N,) array (``phase`` an int array,
    ``stopping`` a bool array, ``trim`` a Trim of arrays) and the mission's numbers
    (speed, altitude, distance, braking altitude, ...) may be (N,) arrays too (the
    envelope sweeps); ``mission.kind`` is common to the batch.  The phase manager and
    the references are written with ``where`` so each member follows its own phase.
    """

    model: PlantModel
    mission: Mission
    gains: Gains = Gains()
    period_s: float = 0.02
    name: str = "guidance"
    signal_limit_vertical: float = 0.0
    signal_limit_horizontal: float = 0.0

    def prepare(self) -> None:
        """Load the compiled trim kernels (:mod:`ltv_plant.jit`) by one solve; nothing changes."""
        solve_trim(self.model, 0.0, 0.0, 0.0, self.model.vehicle.mass_initial_kg)

    def initial_state(self, vyd0: float = 0.1) -> GuidanceState:
        m = self.model.vehicle.mass_initial_kg
        return GuidanceState(ASCENT, 0.0, vyd0, False, None, m, 0.0, 0.0, 0.0, 0.0, vyd0)

    def initial_batch_state(self, members: int, vyd0: float = 0.1) -> GuidanceState:
        """The initial state of ``members`` members, leaves of shape (N,)."""
        m = self.model.vehicle.mass_initial_kg
        z = np.zeros(members)
        return GuidanceState(np.full(members, ASCENT), z, np.full(members, vyd0), np.zeros(members, dtype=bool),
                             None, np.array(np.broadcast_to(np.asarray(m, dtype=float), (members,))),
                             z.copy(), z.copy(), z.copy(), z.copy(), np.full(members, vyd0), z.copy(), z.copy())

    # -- phase manager, capability mode (the default) ------------------------------------------
    def _advance_phase_capability(self, st: GuidanceState, pos, vel, ops) -> GuidanceState:
        ms = self.mission
        where, land, lnot = ops.where, ops.land, ops.lnot
        phase, stopping = st.phase, st.stopping
        x, y = pos[0], pos[1]
        a_up, a_dn, a_h = ramp_limits(self.model, ms, st.mass_estimate, ops)
        # ASCENT -> HORIZONTAL (scenario 2) or DESCENT: the V_yd -> 0 ramp at a_dn ends at y_d.
        # The vehicle follows V_yd, the planned V_yd_plan delayed by the lag filter (tau_T): the ramp of
        # V_yd_plan ends V_yd_plan^2 / (2 a_dn) higher, V_yd's tau_T V_yd later still.
        tau = self.model.actuators.tau_throttle_s
        r = st.vyd_plan
        lead_a = where(r > 0.0, r * r / (2.0 * a_dn), 0.0) + ops.maximum(st.vyd, 0.0) * tau
        go_a = land(phase == ASCENT, y >= ms.altitude_m - lead_a)
        y_ref = where(go_a, ms.altitude_m - lead_a, st.y_ref)
        # HORIZONTAL: stop over x_d (V_xd -> 0 at a_h, started V_xd^2 / (2 a_h) + V_xd tau_x before it:
        # the vehicle is V_xd tau_x behind its reference), then DESCENT once settled.
        in_h = phase == HORIZONTAL
        lead_h = st.vxd * st.vxd / (2.0 * a_h) + st.vxd * HORIZONTAL_LAG_S
        stopping = ops.lor(stopping, land(in_h, land(lnot(stopping), x >= ms.distance_m - lead_h)))
        go_h = land(in_h, land(stopping, land(st.vxd <= 0.0, ops.fabs(vel[0]) <= ms.settle_speed_mps)))
        x_ref, vx_ref = where(go_h, x, st.x_ref), where(go_h, vel[0], st.vx_ref)
        # DESCENT -> BRAKING once the reference meets the braking profile below V; BRAKING -> TOUCHDOWN.
        prof = braking_profile(ms, y, st.vyd, a_up, tau, ops)
        go_d = land(phase == DESCENT, land(prof > -ms.speed_mps, r <= prof))
        go_b = land(phase == BRAKING, y <= ms.touchdown_altitude_m)
        after_ascent = HORIZONTAL if ms.kind == "horizontal" else DESCENT
        phase = where(go_a, after_ascent, where(go_h, DESCENT, where(go_d, BRAKING, where(go_b, TOUCHDOWN, phase))))
        return st._replace(phase=phase, stopping=stopping, y_ref=y_ref, x_ref=x_ref, vx_ref=vx_ref)

    def _references_capability(self, st: GuidanceState, pos, ops) -> GuidanceState:
        ms = self.mission
        where = ops.where
        phase = st.phase
        t = self.period_s
        a_up, a_dn, a_h = ramp_limits(self.model, ms, st.mass_estimate, ops)
        in_h = phase == HORIZONTAL
        vx_t = where(in_h, where(st.stopping, 0.0, ms.speed_mps), 0.0)
        tau = self.model.actuators.tau_throttle_s
        r = st.vyd_plan
        prof = braking_profile(ms, pos[1], st.vyd, a_up, tau, ops)
        prof = where(phase == BRAKING, ops.maximum(prof, r), prof)  # braking never speeds the descent up
        vy_t = where(phase == ASCENT, ms.speed_mps,
                     where(in_h, 0.0, where(phase == TOUCHDOWN, -ms.braking_speed_mps, prof)))
        r_new = ops.clip(vy_t, r - a_dn * t, r + a_up * t)
        # Throttle-lag filter: V_yd follows the plan with the engine's time constant, so the reference's
        # acceleration changes no faster than the thrust can (no jerk the actuator cannot follow).
        alpha = 1.0 - math.exp(-t / tau)
        vyd = st.vyd + alpha * (r_new - st.vyd)
        vyd = where(ops.fabs(r_new - vyd) < 1e-9, r_new, vyd)  # settled: exactly the plan (steady phases)
        down = phase >= DESCENT  # DESCENT, BRAKING, TOUCHDOWN: the x reference slews to the target
        x_mv, v_mv = _move_reference(st.x_ref, st.vx_ref, ms.target[0], ms.position_reference_speed_mps,
                                     ms.position_reference_accel_mps2, t, ops)
        y_ref = where(in_h, st.y_ref + 0.5 * (st.vyd + vyd) * t, st.y_ref)
        # The lateral target z_d: the z reference moves from the pad at the position reference's speed and
        # acceleration from lift-off on (a raw z_d step in (20) would tilt the vehicle off the pad); the
        # planner refuses a mission too short for it (ltv_gnc.planner.lateral_reference_gap).
        z_mv, vz_mv = _move_reference(st.z_ref, st.vz_ref, ms.lateral_target_m, ms.position_reference_speed_mps,
                                      ms.position_reference_accel_mps2, t, ops)
        return st._replace(vxd=_slew(st.vxd, vx_t, a_h * t, ops), vyd=vyd, y_ref=y_ref, vyd_plan=r_new,
                           x_ref=where(down, x_mv, st.x_ref), vx_ref=where(down, v_mv, st.vx_ref),
                           z_ref=z_mv, vz_ref=vz_mv)

    # -- phase manager, paper mode ----------------------------------------------------------------
    def _advance_phase(self, st: GuidanceState, pos, vel, ops) -> GuidanceState:
        ms = self.mission
        where, land, lnot = ops.where, ops.land, ops.lnot
        phase, stopping = st.phase, st.stopping
        x, y = pos[0], pos[1]
        # shaped: V_yd slewed at vertical_reference_accel_mps2 (0: raw steps); paper: raw V_yd steps
        av = ms.vertical_reference_accel_mps2 if ms.guidance == "shaped" else 0.0
        ah = ms.horizontal_reference_accel_mps2
        # ASCENT -> HORIZONTAL (scenario 2) or DESCENT, the ramp ending at y_d.
        lead_a = _stop_distance(st.vyd, av, ops)
        go_a = land(phase == ASCENT, y >= ms.altitude_m - lead_a)
        y_ref = where(go_a, ms.altitude_m - lead_a, st.y_ref)
        # HORIZONTAL: stop over x_d, then DESCENT once settled.
        in_h = phase == HORIZONTAL
        stopping = ops.lor(stopping, land(in_h, land(lnot(stopping),
                                                     x >= ms.distance_m - _stop_distance(st.vxd, ah, ops))))
        go_h = land(in_h, land(stopping, land(st.vxd <= 0.0, ops.fabs(vel[0]) <= ms.settle_speed_mps)))
        x_ref, vx_ref = where(go_h, x, st.x_ref), where(go_h, vel[0], st.vx_ref)
        # DESCENT -> BRAKING at y_f (earlier by the ramp), BRAKING -> TOUCHDOWN.
        lead_d = _stop_distance(st.vyd, av, ops) - _stop_distance(ms.braking_speed_mps, av, ops)
        go_d = land(phase == DESCENT, y <= ms.braking_altitude_m + lead_d)
        go_b = land(phase == BRAKING, y <= ms.touchdown_altitude_m)
        after_ascent = HORIZONTAL if ms.kind == "horizontal" else DESCENT
        phase = where(go_a, after_ascent, where(go_h, DESCENT, where(go_d, BRAKING, where(go_b, TOUCHDOWN, phase))))
        return st._replace(phase=phase, stopping=stopping, y_ref=y_ref, x_ref=x_ref, vx_ref=vx_ref)

    def _references(self, st: GuidanceState, ops) -> GuidanceState:
        ms = self.mission
        where = ops.where
        phase = st.phase
        t = self.period_s
        # shaped: V_yd slewed at vertical_reference_accel_mps2 (0: raw steps); paper: raw V_yd steps
        av = ms.vertical_reference_accel_mps2 if ms.guidance == "shaped" else 0.0
        ah = ms.horizontal_reference_accel_mps2
        in_h = phase == HORIZONTAL
        vx_t = where(in_h, where(st.stopping, 0.0, ms.speed_mps), 0.0)
        vy_t = where(phase == ASCENT, ms.speed_mps,
                     where(in_h, 0.0, where(phase == DESCENT, -ms.speed_mps, -ms.braking_speed_mps)))
        a_y = where(in_h, ah, av)
        vyd = _slew(st.vyd, vy_t, a_y * t, ops)
        down = phase >= DESCENT  # DESCENT, BRAKING, TOUCHDOWN: the x reference slews to the target
        x_mv, v_mv = _move_reference(st.x_ref, st.vx_ref, ms.target[0], ms.position_reference_speed_mps,
                                     ms.position_reference_accel_mps2, t, ops)
        y_ref = where(in_h, st.y_ref + 0.5 * (st.vyd + vyd) * t, st.y_ref)
        return st._replace(vxd=_slew(st.vxd, vx_t, ah * t, ops), vyd=vyd, y_ref=y_ref,
                           x_ref=where(down, x_mv, st.x_ref), vx_ref=where(down, v_mv, st.vx_ref))

    # -- the law -------------------------------------------------------------
    def step(self, t, st: GuidanceState, nav, rng=None) -> tuple[GuidanceState, GuidanceOutput]:
        """One guidance update from the navigation estimate ``nav`` (position, velocity, quaternion, body_rates)."""
        g, ms, model = self.gains, self.mission, self.model
        veh, act = model.vehicle, model.actuators
        pos, vel, quat, rates = nav.position, nav.velocity, nav.quaternion, nav.body_rates
        ops = ops_for(pos[1])
        where = ops.where
        capability = ms.guidance not in ("shaped", "paper")
        if not capability:
            st = self._advance_phase(st, pos, vel, ops)
            st = self._references(st, ops)
        else:
            st = self._advance_phase_capability(st, pos, vel, ops)
            st = self._references_capability(st, pos, ops)
        phase = st.phase
        horizontal = phase == HORIZONTAL
        # z reference: capability mode moves it to z_d (st.z_ref, st.vz_ref); the paper's law steps to z_d
        z_d = st.z_ref if capability else ms.lateral_target_m
        vz_d = st.vz_ref if capability else 0.0
        x_d = st.x_ref  # 0 during the ascent (vertical above the pad), then slewed to the target

        # Base movement (40)-(42) for the reference velocity at the estimated mass.
        trim = solve_trim(model, where(horizontal, st.vxd, 0.0), st.vyd, ops.maximum(pos[1], 0.0), st.mass_estimate,
                          guess=st.trim, tol=1e-9, max_iter=4)
        q_d = (0.0, 0.0, trim.q3, trim.q4)
        qe = error_quaternion(q_d, quat)  # eq. (17)
        flip = qe[3] < 0.0  # shortest rotation
        qe = tuple(where(flip, -c, c) for c in qe)
        a = rotation_local_to_body(*quat)  # a_ij of eq. (18)
        p, q, r = rates
        vx, vy, vz = vel
        x, y, z = pos

        # Linear-coordinate signals: eq. (20) ascending/descending, eq. (21) horizontal, saturated.
        lim_v, lim_h = self.signal_limit_vertical, self.signal_limit_horizontal
        u_x = where(horizontal, _limit(g.k9 * (vx - st.vxd), lim_h, ops),
                    _limit(g.k8 * (x - x_d) + g.k9 * (vx - st.vx_ref), lim_v, ops))
        u_y = where(horizontal, _limit(g.k10 * (y - st.y_ref) + g.k9 * (vy - st.vyd), lim_h, ops),
                    _limit(g.k9 * (vy - st.vyd), lim_v, ops))
        u_z = g.k8 * (z - z_d) + g.k9 * (vz - vz_d)
        u_z = where(horizontal, _limit(u_z, lim_h, ops), _limit(u_z, lim_v, ops))
        # Axial velocity signal, eq. (19).
        u_u = g.k7 * ((vx - st.vxd) * a[0][0] + (vy - st.vyd) * a[0][1] + vz * a[0][2])
        # Guidance signals, eq. (18).
        u_l = -2.0 * g.k2 * qe[0] - g.k1 * p
        u_m = -2.0 * g.k6 * qe[1] - g.k5 * q + u_x * a[2][0] + u_y * a[2][1] + u_z * a[2][2]
        u_n = trim.gimbal_n_rad - 2.0 * g.k4 * qe[2] - g.k3 * r - u_x * a[1][0] - u_y * a[1][1] - u_z * a[1][2]
        u_t = trim.throttle - u_u - u_x * a[0][0] - u_y * a[0][1] - u_z * a[0][2]

        throttle_cmd = ops.clip(u_t, act.throttle_min, act.throttle_max)
        throttle_out = u_t if act.throttle_lag_unclipped else throttle_cmd  # paper actuator: the raw u_T
        gmax = act.gimbal_max_rad
        gimbal_n_cmd = ops.clip(u_n, -gmax, gmax)
        gimbal_m_cmd = ops.clip(u_m, -gmax, gmax)
        # Mass estimate: integrate eq. (7) with the commanded throttle (the GNC's own model).
        m_dry = veh.mass_dry_kg
        mass_est = ops.maximum(m_dry, st.mass_estimate - veh.mass_flow_max_kgps * throttle_cmd * self.period_s)
        st = st._replace(trim=trim, mass_estimate=mass_est, last_throttle=throttle_cmd)
        out = GuidanceOutput(throttle_out, gimbal_n_cmd, gimbal_m_cmd, u_l, phase, st.vxd, st.vyd,
                             trim.pitch_rad, trim.throttle, trim.gimbal_n_rad)
        return st, out
