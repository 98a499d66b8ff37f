"""The ``optimal`` guidance: the built-in GNC flies the fuel-optimal descent (``mission.guidance: optimal``).

Up to the start of the descent the vehicle flies the capability guidance, bit for bit (the same
kernel, :func:`ltv_gnc.guidance.guidance_step_of`, on the same state vector).  At the GNC tick where
the capability phase manager, on the **navigated** state, enters the descent, the guidance solves
the minimum-propellant descent (:func:`ltv_gnc.optimal.solve_descent`, :func:`descent_limits`) from
the navigated position, velocity and its own mass estimate to rest on the active target; from then
on it tracks that solution (:func:`ltv_gnc.descent.tracking_acceleration`: the solution's thrust
acceleration as the feed-forward, led by the throttle lag tau_T, plus a PD on the position and
velocity errors) through the attitude and throttle loops of :func:`tracking_step_of`:

* the commanded acceleration, tilted at most ``TILT_MAX_DEG`` from the vertical, is the thrust
  direction; the attitude that points the nose along it (nose up turned about the horizontal axis
  normal to it) is the reference of the attitude terms of eq. (18), with the paper's gains
  k1-k6 (the error quaternion of eq. (17));
* the throttle is the mass estimate times the commanded acceleration along the current nose,
  over T0, within the throttle range;
* the mass estimate integrates eq. (7) with the commanded throttle, as the capability kernel's.

It re-solves every 1 / ``mission.optimal_resolve_hz`` seconds from the navigated state (at the
remaining flight time of the current solution, one convex solve; if that time cannot land, a search
about it; if nothing lands, the current solution is kept), and at once, with a search over the final
time, when the active target changes (a divert, :mod:`ltv_gnc.retarget`).  The descent to the mission's
own target holds ``DIVERT_THRUST_RESERVE`` of the thrust back, which a descent to another target may use:
a fuel-optimal descent at its thrust bound has no authority left to move its landing point in its
last hundred metres.  A target out of reach is flown in the minimum-landing-error mode: the solution
lands on the closest reachable point, which the later re-solves aim at.  No re-solve in the last
``RESOLVE_STOP_S`` of a solution (the problem there shrinks to a point).  If the first solve finds no
landing at all the capability guidance flies on.

Everything is a pure function of the block's inputs and state (the solver is deterministic): the
same bits in every engine.  The batch engine flies ``optimal`` members one by one through the scalar
loop (:func:`ltv_engines.batch.fly_batch`), each solving its own descents.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, replace
from typing import NamedTuple

import numpy as np

from ltv_plant.block import Block
from ltv_plant.dynamics import model_params
from ltv_plant.jit import kernel
from ltv_plant.ops import clip_kernel
from ltv_plant.quaternion import error_quaternion_of, rotation_of

from .descent import DescentError, DescentLimits, DescentSolution, TrackingCommand, tracking_acceleration
from .guidance import (
    G_LAST_THROTTLE,
    G_MASS,
    G_PHASE,
    GP_FULL_THRUST,
    GP_GIMBAL_MAX,
    GP_K1,
    GP_K2,
    GP_K3,
    GP_K4,
    GP_K5,
    GP_K6,
    GP_M_DRY,
    GP_MDOT,
    GP_PERIOD,
    GP_T_MAX,
    GP_T_MIN,
    N_GUIDANCE_OUT,
    NAV_FIELDS,
    O_PHASE,
    Guidance,
    GuidanceInputs,
    GuidanceOutput,
    Phase,
    guidance_step_of,
    params_for_target,
    state_vector,
)
from .guidance_kernels import NAV_POSITION, NAV_Q4, NAV_VELOCITY, NAV_Y, O_VXD, O_VYD
from .optimal import solve_descent

TILT_MAX_DEG = 25.0
"""The thrust direction is kept within this of the vertical: the solution's pointing cone (20 deg) plus
room for the feedback."""
FEEDFORWARD_LEAD_S = 0.25
"""The feed-forward is the solution's thrust acceleration this far ahead [s]: the engine, even with its
lag inverted (``INVERSION_HORIZON_S``), cuts the thrust at the end of the braking at the lag's own rate
(delta_T / tau_T at zero command: 0.4 s from full to hover), and the solution asks for full braking up
to rest."""
POSITION_GAIN_PS2, VELOCITY_GAIN_PS = 1.0, 1.4
"""kp and kd of the tracking (:func:`ltv_gnc.descent.tracking_acceleration`'s defaults)."""
FINAL_DESCENT_VELOCITY_GAIN_PS = 2.5
"""kd of the vertical speed in the final descent at V_y4: it starts 2 m (y_f) above the ground right after
the braking at the planned maximum thrust, and has 2 s to take out the braking's speed error (1.4/s leaves
6 % of it: a touchdown speed of 0.95 +- 0.16 m/s over dispersed members, 2.5/s 0.99 +- 0.10; 4/s, with the
throttle's 0.1 s and the navigation's lag, overshoots)."""
RESOLVE_STOP_S = 8.0
"""No periodic re-solve in the last seconds of a solution: its final braking at the planned maximum thrust.
A re-solve there sits at the edge of what lands (the solvers end inaccurate, and the search over the
final time that follows costs about 15 solves); the tracking flies the braking as well without it (case 1
with 3 s: the same propellant to 0.01 kg, 150 solves a flight instead of 80)."""
NODES = 30
"""Nodes of every solve."""
RETRY_S = 0.2
"""A divert whose search failed (a solver's numerical failure near a bound, e.g. at the speed bound) is
searched again this much later; the current solution is flown meanwhile."""
INVERSION_HORIZON_S = 0.1
"""The throttle command brings the modelled throttle state (the first-order lag tau_T of eq. (25), 0.5 s)
to the wanted throttle within this time, saturated at the throttle range: the thrust follows the
solution about this late instead of tau_T (the solution's final braking lasts 2-6 s)."""
SOLVE_FAILED = "no landing"


class Plan(NamedTuple):
    """The solution being flown."""

    solution: DescentSolution
    solved_at_s: float  # the GNC time of its time 0
    next_solve_s: float  # when the next periodic re-solve is due (inf: never)
    target: tuple  # the active target (x, z) it was made for
    aim: tuple  # the point (x, y, z) it lands on: the target, or the closest reachable point
    retry_s: float = -math.inf  # a divert whose solve failed is solved again from this time on


class OptimalState(NamedTuple):
    """The optimal guidance's state."""

    g: np.ndarray  # the capability kernel's state vector (phase, mass estimate, trim, ...)
    plan: Plan | None  # None before the descent (and when the first solve found no landing)
    log: tuple  # one dict per solve: t_s, why, mode, propellant_kg, tf_s, landing_point_m (or error)
    fallback: bool = False  # the first solve found no landing: the capability guidance flies on
    throttle_state: float = 0.0  # the GNC's model of the throttle actuator's state delta_T (eq. (25))
    tick: int = 0  # the steps done: the guidance's clock is tick x period (the same in every engine)


@kernel(inline=True)
def _hamilton(a0, a1, a2, a3, b0, b1, b2, b3):
    """The Hamilton product a b of quaternions (x, y, z, w)."""
    return (a3 * b0 + a0 * b3 + a1 * b2 - a2 * b1, a3 * b1 - a0 * b2 + a1 * b3 + a2 * b0,
            a3 * b2 + a0 * b1 - a1 * b0 + a2 * b3, a3 * b3 - a0 * b0 - a1 * b1 - a2 * b2)


@kernel
def tracking_step_of(gp, g, nav, accel, tilt_max, phase, lag, out):
    """The commands that realise the thrust acceleration ``accel`` (local frame), in place in ``g``/``out``.

    ``gp`` is the capability guidance's parameter vector (gains, T0, limits, period), ``g`` its state
    vector (the mass estimate and last throttle are updated), ``nav`` the estimate (``NAV_FIELDS``),
    ``phase`` the phase to report; ``lag`` = (the GNC's model of the throttle state delta_T, the
    inversion gain 1 / (1 - exp(-h / tau_T)), the decay 1 - exp(-period / tau_T)): the command that
    brings the modelled throttle state to the wanted throttle within h (saturated), and the model
    stepped over the period with it (eq. (25) for a command held over the period; ``lag[0]`` updated);
    ``out`` receives the fields of :class:`ltv_gnc.guidance.GuidanceOutput` (the references: the thrust
    direction's pitch, the wanted throttle).

    Parameters
    ----------
    gp : numpy.ndarray
        The capability guidance's parameter vector.
    g : numpy.ndarray
        Its state vector, updated in place.
    nav : numpy.ndarray
        The navigation estimate (``NAV_FIELDS``).
    accel : numpy.ndarray
        The thrust acceleration to realise, m/s^2, local frame.
    tilt_max : float
        The largest tilt of the thrust from the vertical, rad.
    phase : int
        The phase to report.
    lag : numpy.ndarray
        The GNC's model of the throttle state, updated in place (see above).
    out : numpy.ndarray
        The command vector, written in place.
    """
    quat = (nav[6], nav[7], nav[8], nav[9])
    ax, ay, az = accel[0], accel[1], accel[2]
    # the thrust direction d: the acceleration, tilted at most tilt_max from the vertical
    h = math.sqrt(ax * ax + az * az)
    if ay <= 0.0:
        dx, dy, dz = 0.0, 1.0, 0.0
    else:
        lim = ay * math.tan(tilt_max)
        hx, hz = ax, az
        if h > lim:
            hx, hz = ax * lim / h, az * lim / h
        n = math.sqrt(hx * hx + ay * ay + hz * hz)
        dx, dy, dz = hx / n, ay / n, hz / n
    # the attitude with the nose along d: nose up (0, 0, sin 45, cos 45) turned about (d_z, 0, -d_x)
    s = math.sqrt(dx * dx + dz * dz)
    kx, kz = (dz / s, -dx / s) if s > 1e-12 else (0.0, 0.0)
    sh, ch = math.sqrt(max(0.0, 0.5 * (1.0 - dy))), math.sqrt(0.5 * (1.0 + dy))
    r2 = math.sqrt(0.5)
    qd = _hamilton(kx * sh, 0.0, kz * sh, ch, 0.0, 0.0, r2, r2)
    qe = error_quaternion_of(qd, quat)  # eq. (17)
    if qe[3] < 0.0:  # shortest rotation
        qe = (-qe[0], -qe[1], -qe[2], -qe[3])
    a = rotation_of(quat[0], quat[1], quat[2], quat[3])  # A_I: its first row is the nose in the local frame
    along = ax * a[0][0] + ay * a[0][1] + az * a[0][2]
    t0 = gp[GP_FULL_THRUST] / gp[GP_T_MAX]
    throttle = g[G_MASS] * along / t0
    state = lag[0]
    throttle_cmd = clip_kernel(state + (throttle - state) * lag[1], gp[GP_T_MIN], gp[GP_T_MAX])
    lag[0] = state + (throttle_cmd - state) * lag[2]
    # the attitude terms of eq. (18)
    u_l = -2.0 * gp[GP_K2] * qe[0] - gp[GP_K1] * nav[10]
    u_m = -2.0 * gp[GP_K6] * qe[1] - gp[GP_K5] * nav[11]
    u_n = -2.0 * gp[GP_K4] * qe[2] - gp[GP_K3] * nav[12]
    gmax = gp[GP_GIMBAL_MAX]
    g[G_MASS] = max(gp[GP_M_DRY], g[G_MASS] - gp[GP_MDOT] * throttle_cmd * gp[GP_PERIOD])  # eq. (7)
    g[G_LAST_THROTTLE] = throttle_cmd
    g[G_PHASE] = phase
    out[0], out[1], out[2], out[3] = throttle_cmd, clip_kernel(u_n, -gmax, gmax), clip_kernel(u_m, -gmax, gmax), u_l
    out[4], out[7], out[8], out[9] = phase, math.atan2(dy, math.sqrt(dx * dx + dz * dz)), throttle, 0.0


THRUST_MARGIN_HIGH = 0.2
"""A solve's thrust is at most T0 (throttle_max - this): the final braking runs at the planned maximum,
and the tracking keeps this much to make up for the lag and the dispersions (0.1, the yardstick's
margin, lands case 2 at 8 m/s)."""
DIVERT_THRUST_RESERVE = 0.05
"""The descent to the mission's own target is planned with a further share of T0 held back, which a
solve to another target (a divert) may use.  A fuel-optimal descent planned at its thrust bound brakes
at that bound from the last hundred metres on and can then move its landing point by a few metres
only (case 1 at 100 m: 23 m); with 0.05 T0 in hand the same descent, 0.6 kg dearer, reaches 190 m
from there (``ltv plan`` on a ``mission.retarget``)."""


def descent_limits(guidance: Guidance, divert: bool = False) -> DescentLimits:
    """The convex descent's limits the guidance plans with: :func:`ltv_gnc.yardstick.descent_limits` of the
    GNC's (nominal) vehicle with the upper thrust bound ``THRUST_MARGIN_HIGH`` below full, and
    ``DIVERT_THRUST_RESERVE`` lower still for the descent to the mission's own target.

    Parameters
    ----------
    guidance : Guidance
        The capability guidance whose vehicle is planned for.
    divert : bool
        The limits of a solve to another target than the mission's (the divert reserve is used).

    Returns
    -------
    DescentLimits
        The limits of the convex descent.
    """
    from .yardstick import descent_limits as limits_of

    lim = limits_of(guidance.model, guidance.mission.propellant_reserve_kg)
    act, t0 = guidance.model.actuators, guidance.model.vehicle.thrust_max_n
    held_back = THRUST_MARGIN_HIGH + (0.0 if divert else DIVERT_THRUST_RESERVE)
    return replace(lim, thrust_max_n=t0 * (act.throttle_max - held_back))


@dataclass(frozen=True)
class OptimalGuidance(Block):
    """The ``optimal`` guidance (module docstring): inputs a NavEstimate or :class:`GuidanceInputs`,
    state :class:`OptimalState`, output :class:`ltv_gnc.guidance.GuidanceOutput`.
    """

    capability: Guidance  # the mission with guidance 'capability': the ascent, the horizontal flight
    limits: DescentLimits  # of the descent to the mission's target
    resolve_period_s: float = 1.0  # 0: no periodic re-solve
    period_s: float = 0.02
    name: str = "guidance"
    divert_limits: DescentLimits | None = None  # of a descent to another target (None: ``limits``)

    @classmethod
    def of(cls, capability: Guidance, resolve_hz: float) -> "OptimalGuidance":
        """The block flying ``capability``'s mission, re-solving ``resolve_hz`` times a second (0: never).

        Parameters
        ----------
        capability : Guidance
            The capability guidance flying the mission up to the descent.
        resolve_hz : float
            Re-solves per second during the descent (0: only at its start and at each retarget).

        Returns
        -------
        OptimalGuidance
            The block.
        """
        return cls(capability, descent_limits(capability), 1.0 / resolve_hz if resolve_hz > 0.0 else 0.0,
                   capability.period_s, divert_limits=descent_limits(capability, divert=True))

    @property
    def model(self):
        """The GNC's (nominal) plant model, as on a :class:`Guidance`."""
        return self.capability.model

    @property
    def mission(self):
        """The mission (its ``guidance`` is ``capability``: the kernel's), as on a :class:`Guidance`."""
        return self.capability.mission

    @property
    def gains(self):
        """The gains k1-k10, as on a :class:`Guidance`."""
        return self.capability.gains

    def prepare(self) -> None:
        """Load the kernels and build the convex problems now (their first solve compiles them), not in flight."""
        self.capability.prepare()
        m = self.model.vehicle.mass_initial_kg
        try:
            solve_descent([0.0, 100.0, 0.0], [0.0, -5.0, 0.0], m, [0.0, 0.0, 0.0], self.limits, nodes=NODES,
                          tf_s=10.0)
        except DescentError:
            pass
        nav = np.zeros(len(NAV_FIELDS))
        nav[NAV_Q4] = 1.0  # the identity attitude
        tracking_step_of(self._gp(None), state_vector(self.capability.initial_state()), nav, np.array([0.0, 9.8, 0.0]),
                         math.radians(TILT_MAX_DEG), 2.0, self._lag(0.5), np.empty(N_GUIDANCE_OUT))

    def initial_state(self, vyd0: float = 0.1) -> OptimalState:
        """The capability guidance's initial state, no plan, the throttle state at the hover trim.

        Parameters
        ----------
        vyd0 : float
            The initial vertical speed reference, m/s.

        Returns
        -------
        OptimalState
            The state before the first step.
        """
        veh = self.model.vehicle  # the engine runs at the hover trim at t = 0 (ltv_plant.plant)
        return OptimalState(state_vector(self.capability.initial_state(vyd0)), None, (),
                            throttle_state=veh.mass_initial_kg * self.model.gravity_mps2 / veh.thrust_max_n)

    def _lag(self, throttle_state: float) -> np.ndarray:
        """The throttle lag's model for :func:`tracking_step_of`: (state, inversion gain, decay per period)."""
        tau = self.model.actuators.tau_throttle_s
        return np.array([throttle_state, 1.0 / -math.expm1(-INVERSION_HORIZON_S / tau),
                         -math.expm1(-self.period_s / tau)])

    def initial_batch_state(self, members: int, vyd0: float = 0.1):
        """Not available: the batch engine flies optimal members one by one.

        Parameters
        ----------
        members : int
            The number of members.
        vyd0 : float
            The initial vertical speed reference, m/s.

        Raises
        ------
        NotImplementedError
            Always.
        """
        raise NotImplementedError("the optimal guidance flies one member at a time (ltv_engines.batch)")

    def _gp(self, target) -> np.ndarray:
        return params_for_target(self.capability, target if target is not None else self.mission.target)

    def _p(self) -> np.ndarray:
        cached = self.__dict__.get("_plant_params")
        if cached is None:
            cached = model_params(self.model)
            object.__setattr__(self, "_plant_params", cached)
        return cached

    def _limits_for(self, target) -> DescentLimits:
        """The limits of a descent to ``target`` (x, z): the divert reserve is used for another target
        than the mission's.
        """
        if self.divert_limits is None or tuple(target) == tuple(self.mission.target):
            return self.limits
        return self.divert_limits

    def _solve(self, t: float, pos, vel, mass: float, aim, target, why: str, tf_s=None, bracket=None, mode="auto"):
        """One solve for the active ``target`` (x, z) to ``aim`` (a log entry and the solution, None if nothing
        lands).
        """
        try:
            sol = solve_descent(pos, vel, mass, aim, self._limits_for(target), nodes=NODES, mode=mode, tf_s=tf_s,
                                tf_bracket_s=bracket)
        except DescentError as exc:
            return {"t_s": t, "why": why, "mode": None, "error": str(exc)}, None
        entry = {"t_s": t, "why": why, "mode": str(sol.mode), "propellant_kg": sol.propellant_kg, "tf_s": sol.tf_s,
                 "final_mass_kg": float(sol.masses_kg[-1]), "landing_point_m": sol.landing_point_m.tolist()}
        return entry, sol

    def _new_plan(self, t, sol: DescentSolution, target) -> Plan:
        nxt = t + self.resolve_period_s if self.resolve_period_s > 0.0 else math.inf
        return Plan(sol, t, nxt, tuple(target), tuple(float(v) for v in sol.landing_point_m))

    def _replan(self, t, st: OptimalState, pos, vel, target) -> tuple[Plan | None, tuple, bool]:
        """The plan to fly at ``t``: solved at the descent's start, after a retarget, or re-solved when due."""
        plan, log = st.plan, st.log
        mass = float(st.g[G_MASS])
        goal = (float(target[0]), self.mission.braking_altitude_m, float(target[1]))
        if plan is None or tuple(target) != plan.target:  # the descent starts, or a divert: the full search
            if plan is not None and t < plan.retry_s:
                return plan, log, False
            entry, sol = self._solve(t, pos, vel, mass, goal, target, "descent" if plan is None else "retarget")
            log = log + (entry,)
            if sol is not None:
                return self._new_plan(t, sol, target), log, False
            if plan is None:
                return None, log, True
            return plan._replace(retry_s=t + RETRY_S), log, False  # the current solution meanwhile
        remaining = plan.solution.tf_s - (t - plan.solved_at_s)
        if t < plan.next_solve_s or remaining <= RESOLVE_STOP_S:
            return plan, log, False
        entry, sol = self._solve(t, pos, vel, mass, plan.aim, plan.target, "resolve", tf_s=remaining, mode="min_fuel")
        if sol is None:  # that time cannot land any more: search about it
            entry, sol = self._solve(t, pos, vel, mass, plan.aim, plan.target, "resolve",
                                     bracket=(0.7 * remaining, 1.4 * remaining), mode="min_fuel")
        log = log + (entry,)
        if sol is None:
            return plan._replace(next_solve_s=plan.next_solve_s + self.resolve_period_s), log, False
        return self._new_plan(t, sol, plan.target)._replace(aim=plan.aim), log, False

    def _command(self, plan: Plan, t: float, pos, vel):
        """The thrust acceleration to fly: the solution tracked, then the final descent (module docstring)."""
        elapsed = t - plan.solved_at_s
        if elapsed < plan.solution.tf_s:
            return tracking_acceleration(plan.solution, elapsed, pos, vel, POSITION_GAIN_PS2, VELOCITY_GAIN_PS,
                                         feedforward_lead_s=FEEDFORWARD_LEAD_S)
        # the final descent at V_y4 from the solution's end above the aim: the vertical speed alone is
        # tracked (the ground, not an altitude, ends it), the horizontal position held over the aim
        aim = np.array(plan.aim)
        v_ref = np.array([0.0, -self.mission.braking_speed_mps, 0.0])
        u_ref = np.array([0.0, self.model.gravity_mps2, 0.0])
        error = POSITION_GAIN_PS2 * (aim - pos)
        error[1] = 0.0
        accel = u_ref + error + VELOCITY_GAIN_PS * (v_ref - vel)
        accel[1] = u_ref[1] + FINAL_DESCENT_VELOCITY_GAIN_PS * (v_ref[1] - vel[1])
        return TrackingCommand(accel, np.array([aim[0], float(pos[1]), aim[2]]), v_ref, u_ref)

    def step(self, t, state: OptimalState, inputs, rng=None) -> tuple[OptimalState, GuidanceOutput]:
        """One guidance update (module docstring).

        Parameters
        ----------
        t : float
            The time of the update [s]; not read: the guidance keeps its own clock, its steps times its
            period (a stamp read from a message may differ from k T in its last bit).
        state : OptimalState
            The state before the update.
        inputs : NavEstimate or GuidanceInputs
            The navigation estimate, alone or with the active landing target (a divert).
        rng : None
            Unused: the guidance draws nothing.

        Returns
        -------
        tuple of (OptimalState, GuidanceOutput)
        """
        nav, target = (inputs.estimate, inputs.target) if isinstance(inputs, GuidanceInputs) else (inputs, None)
        target = tuple(target) if target is not None else tuple(self.mission.target)
        gp = self._gp(target)
        nav_v = np.array((*nav.position, *nav.velocity, *nav.quaternion, *nav.body_rates), dtype=float)
        out = np.empty(N_GUIDANCE_OUT)
        clock, tick = state.tick * self.period_s, state.tick + 1
        if state.plan is None:
            g = state.g.copy()
            guidance_step_of(gp, self._p(), g, nav_v, out)
            if state.fallback or g[G_PHASE] < Phase.DESCENT.value:
                lag = self._lag(state.throttle_state)
                return state._replace(g=g, throttle_state=lag[0] + (g[G_LAST_THROTTLE] - lag[0]) * lag[2],
                                      tick=tick), _output(out)
        pos, vel = nav_v[NAV_POSITION], nav_v[NAV_VELOCITY]
        plan, log, failed = self._replan(clock, state, pos, vel, target)
        if failed:  # no landing from the start of the descent: the capability guidance flies on
            lag = self._lag(state.throttle_state)
            return OptimalState(g, None, log, True, lag[0] + (g[G_LAST_THROTTLE] - lag[0]) * lag[2], tick), _output(out)
        g = state.g.copy()
        cmd = self._command(plan, clock, pos, vel)
        phase = Phase.TOUCHDOWN.value if nav_v[NAV_Y] <= self.mission.touchdown_altitude_m else Phase.DESCENT.value
        lag = self._lag(state.throttle_state)
        tracking_step_of(gp, g, nav_v, cmd.accel_mps2, math.radians(TILT_MAX_DEG), float(phase), lag, out)
        out[O_VXD], out[O_VYD] = cmd.velocity_ref_mps[0], cmd.velocity_ref_mps[1]
        return OptimalState(g, plan, log, False, float(lag[0]), tick), _output(out)

    def report(self, state: OptimalState) -> dict:
        """What the guidance solved (the run summary's ``optimal_guidance``): the first plan, every solve.

        Parameters
        ----------
        state : OptimalState
            The guidance's state at the end of the flight.

        Returns
        -------
        dict
            The first plan and every solve.
        """
        first = next((e for e in state.log if e.get("why") == "descent" and e.get("mode")), None)
        planned = None
        if first is not None:  # the solution, then the final descent from y_f at V_y4 at the hover thrust
            ms = self.mission
            final = (first["final_mass_kg"] * self.model.gravity_mps2 * self.limits.mass_flow_per_thrust_kgpns
                     * ms.braking_altitude_m / ms.braking_speed_mps)
            planned = first["propellant_kg"] + final
        return {"solves": len(state.log), "planned_descent_propellant_kg": planned,
                "first_plan": first, "fallback": state.fallback,
                "retargets": [e for e in state.log if e.get("why") == "retarget"],
                "failed_solves": sum(1 for e in state.log if e.get("mode") is None)}


def _output(out: np.ndarray) -> GuidanceOutput:
    o = out.tolist()
    o[O_PHASE] = int(o[O_PHASE])
    return GuidanceOutput(*o)
