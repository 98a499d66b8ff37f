"""Guidance law (paper section 2.4, eqs. (17)-(21)) and the phase manager.

Phases (section 5.2, :class:`Phase`): ASCENT at V_yd = +V; HORIZONTAL at altitude y_d with
V_xd = V (scenario 2 only), ending with a stop over x_d; DESCENT at V_yd = -V;
BRAKING to V_y4; TOUCHDOWN once on the ground.

Three kinds of guidance (``Mission.guidance``, :class:`GuidanceKind`); the law (17)-(21) and the
gains are the same in all:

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
* ``shaped`` (fixed ramps, for comparison with the capability plan): each V_yd is slewed toward its
  phase target at ``vertical_reference_accel_mps2`` (0: a raw step), each phase change started
  early enough for its ramp to end at the switching point, braking from y_f plus the ramp length.
  A heavy vehicle early in a short flight may not follow such fixed ramps (docs/guidance.md).

The law has no integrators, so saturation of the actuators needs no anti-windup; the
commands are clamped to the actuator ranges before they are sent (except the throttle with
``ActuatorParams.throttle_lag_unclipped``, the paper-reproduction actuator).

The modules: :mod:`ltv_gnc.guidance_types` (the phases, the kinds, the mission, the state and the
output), :mod:`ltv_gnc.guidance_kernels` (the parameter and state vectors and the compiled phase
manager, references and law) and this one, which re-exports their names and holds the guidance
block and the conversions between the block's numbers and the kernels' vectors.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import NamedTuple

import numpy as np

from ltv_plant.block import Block
from ltv_plant.dynamics import PlantModel, member_params, model_params
from ltv_plant.jit import over_member_chunks

from .gains import Gains
from .guidance_kernels import (  # noqa: F401 -- the vectors and the kernels, re-exported
    A_FLOOR_MPS2,
    G_HAS_TRIM,
    G_LAST_THROTTLE,
    G_MASS,
    G_PHASE,
    G_STOPPING,
    G_TRIM_CONVERGED,
    G_TRIM_GIMBAL_N,
    G_TRIM_ITERATIONS,
    G_TRIM_PITCH,
    G_TRIM_Q3,
    G_TRIM_Q4,
    G_TRIM_THROTTLE,
    G_VX_REF,
    G_VXD,
    G_VYD,
    G_VYD_PLAN,
    G_VZ_REF,
    G_X_REF,
    G_Y_REF,
    G_Z_REF,
    GP_ALTITUDE,
    GP_BRAKING_ALT,
    GP_BRAKING_SPEED,
    GP_DISTANCE,
    GP_FULL_THRUST,
    GP_GIMBAL_MAX,
    GP_GRAVITY,
    GP_H_ACCEL,
    GP_HORIZONTAL,
    GP_K1,
    GP_K2,
    GP_K3,
    GP_K4,
    GP_K5,
    GP_K6,
    GP_K7,
    GP_K8,
    GP_K9,
    GP_K10,
    GP_KIND,
    GP_LAG_UNCLIPPED,
    GP_LATERAL,
    GP_LIM_H,
    GP_LIM_V,
    GP_M_DRY,
    GP_MARGIN,
    GP_MDOT,
    GP_MIN_THRUST,
    GP_PERIOD,
    GP_POS_ACCEL,
    GP_POS_SPEED,
    GP_SETTLE,
    GP_SPEED,
    GP_T_MAX,
    GP_T_MIN,
    GP_TARGET_X,
    GP_TAU,
    GP_TOUCHDOWN_ALT,
    GP_V_ACCEL,
    GUIDANCE_PARAM_FIELDS,
    GUIDANCE_STATE_FIELDS,
    HORIZONTAL_LAG_S,
    N_GUIDANCE_OUT,
    N_GUIDANCE_STATE,
    NAV_FIELDS,
    O_PHASE,
    _advance_phase,
    _advance_phase_capability,
    _limit,
    _max,
    _min,
    _move_reference,
    _phase_targets,
    _position_references,
    _references,
    _references_capability,
    _slew,
    _stop_distance,
    _switch_phase,
    advance_and_reference,
    braking_profile,
    guidance_step_members,
    guidance_step_of,
    ramp_limits,
)
from .guidance_types import (  # noqa: F401 -- the vocabulary, re-exported
    KIND_CAPABILITY,
    KIND_PAPER,
    KIND_SHAPED,
    GuidanceKind,
    GuidanceOutput,
    GuidanceState,
    Mission,
    MissionKind,
    Phase,
)
from .trim import Trim


def guidance_params(guidance: "Guidance") -> np.ndarray:
    """The parameter vector (``GUIDANCE_PARAM_FIELDS``) of ``guidance``: (N_GP,), or (N, N_GP) rows when
    mission or vehicle numbers are per-member (N,) arrays (a stacked batch).  Cached on the block.

    Parameters
    ----------
    guidance : Guidance
        The block.

    Returns
    -------
    numpy.ndarray, shape (N_GP,) or (N, N_GP)
    """
    cached = guidance.__dict__.get("_params")
    if cached is not None:
        return cached
    ms, gn, model = guidance.mission, guidance.gains, guidance.model
    veh, act = model.vehicle, model.actuators
    values = (1.0 if ms.kind == MissionKind.HORIZONTAL else 0.0, ms.speed_mps, ms.altitude_m, ms.distance_m,
              ms.lateral_target_m, ms.braking_altitude_m, ms.braking_speed_mps, ms.vertical_reference_accel_mps2,
              ms.horizontal_reference_accel_mps2, ms.touchdown_altitude_m, ms.position_reference_speed_mps,
              ms.position_reference_accel_mps2, ms.settle_speed_mps, ms.target[0], GuidanceKind(ms.guidance).code,
              ms.thrust_margin, ms.min_thrust_ratio,
              gn.k1, gn.k2, gn.k3, gn.k4, gn.k5, gn.k6, gn.k7, gn.k8, gn.k9, gn.k10,
              guidance.period_s, guidance.signal_limit_vertical, guidance.signal_limit_horizontal,
              veh.thrust_max_n * act.throttle_max, model.gravity_mps2, act.tau_throttle_s, act.throttle_min,
              act.throttle_max, float(act.throttle_lag_unclipped), act.gimbal_max_rad, veh.mass_dry_kg,
              veh.mass_flow_max_kgps)
    n = max((np.size(v) for v in values if isinstance(v, np.ndarray) and np.ndim(v) > 0), default=None)
    if n is None:
        gp = np.array([float(v) for v in values])
    else:
        gp = np.ascontiguousarray(np.stack([np.broadcast_to(np.asarray(v, dtype=float), (n,)) for v in values],
                                           axis=1))
    object.__setattr__(guidance, "_params", gp)
    return gp


class GuidanceInputs(NamedTuple):
    """The guidance's inputs with a landing target other than the mission's (a divert, ltv_gnc.retarget)."""

    estimate: object  # ltv_gnc.navigation.NavEstimate
    target: tuple | None  # the active target (x, z) [m]; None: the mission's


def params_for_target(guidance: "Guidance", target) -> np.ndarray:
    """The parameter vector of ``guidance`` flying to ``target`` (x, z) instead of the mission's target.

    The capability guidance follows a divert with what it has: the x and z position references move
    to the new target at the position reference's speed and acceleration (``target_x_m``,
    ``lateral_target_m``), and a horizontal flight not yet stopped stops over the new x (``distance_m``).
    The mission's own target gives the mission's vector itself (the same bits).

    Parameters
    ----------
    guidance : Guidance
        The guidance whose parameters are copied.
    target : sequence of float
        The new landing target (x, z) in metres, in the launch frame.

    Returns
    -------
    numpy.ndarray
        The guidance parameter vector with the target and its position references moved.
    """
    gp = guidance_params(guidance)
    x, z = float(target[0]), float(target[1])
    if gp.ndim != 1 or (x, z) == tuple(float(v) for v in guidance.mission.target):
        return gp
    cache = guidance.__dict__.setdefault("_target_params", {})
    if (x, z) not in cache:
        moved = gp.copy()
        moved[GP_TARGET_X], moved[GP_LATERAL] = x, z
        if guidance.mission.kind == MissionKind.HORIZONTAL:
            moved[GP_DISTANCE] = x
        cache[(x, z)] = moved
    return cache[(x, z)]


def guidance_member_params(guidance: "Guidance", n: int) -> np.ndarray:
    """The parameters of ``n`` members, one row each (``n``, N_GP), C-contiguous.  Cached on the block.

    Parameters
    ----------
    guidance : Guidance
        The block.
    n : int
        The number of members.

    Returns
    -------
    numpy.ndarray, shape (n, N_GP)

    Raises
    ------
    ValueError
        When the block's parameters are per-member for another number of members.
    """
    cached = guidance.__dict__.get("_member_params")
    if cached is not None and cached.shape[0] == n:
        return cached
    gp = guidance_params(guidance)
    if gp.ndim == 2 and gp.shape[0] != n:
        raise ValueError(f"{guidance.name}: parameters of {gp.shape[0]} members for a batch of {n}")
    rows = gp if gp.ndim == 2 else np.ascontiguousarray(np.broadcast_to(gp, (n, gp.size)))
    object.__setattr__(guidance, "_member_params", rows)
    return rows


def state_vector(st: GuidanceState) -> np.ndarray:
    """The state vector (``GUIDANCE_STATE_FIELDS``) of a single run's :class:`GuidanceState`.

    Parameters
    ----------
    st : GuidanceState
        A single run's state.

    Returns
    -------
    numpy.ndarray, shape (N_GUIDANCE_STATE,)
    """
    tr = st.trim
    head = (float(st.phase), st.vxd, st.vyd, 1.0 if st.stopping else 0.0, st.mass_estimate, st.last_throttle,
            st.y_ref, st.x_ref, st.vx_ref, st.vyd_plan, st.z_ref, st.vz_ref)
    if tr is None:
        return np.array(head + (0.0,) * 8, dtype=float)
    return np.array(head + (1.0, tr.q3, tr.q4, tr.throttle, tr.gimbal_n_rad, tr.pitch_rad,
                            1.0 if tr.converged else 0.0, float(tr.iterations)), dtype=float)


def state_of(g) -> GuidanceState:
    """Name the components of a single run's guidance state vector.

    Parameters
    ----------
    g : numpy.ndarray
        The state vector (``GUIDANCE_STATE_FIELDS``).

    Returns
    -------
    GuidanceState
        Its fields, with the trim (None before the first solve).
    """
    v = g.tolist()
    trim = (Trim(v[G_TRIM_Q3], v[G_TRIM_Q4], v[G_TRIM_THROTTLE], v[G_TRIM_GIMBAL_N], v[G_TRIM_PITCH],
                 v[G_TRIM_CONVERGED] != 0.0, int(v[G_TRIM_ITERATIONS])) if v[G_HAS_TRIM] != 0.0 else None)
    return GuidanceState(int(v[G_PHASE]), v[G_VXD], v[G_VYD], v[G_STOPPING] != 0.0, trim, v[G_MASS],
                         v[G_LAST_THROTTLE], v[G_Y_REF], v[G_X_REF], v[G_VX_REF], v[G_VYD_PLAN], v[G_Z_REF],
                         v[G_VZ_REF])


def batch_state_of(g: np.ndarray) -> GuidanceState:
    """The :class:`GuidanceState` (leaves of shape (N,)) of the batch state matrix ``g``.

    Parameters
    ----------
    g : numpy.ndarray, shape (N, N_GUIDANCE_STATE)
        The members' state vectors.

    Returns
    -------
    GuidanceState
        Columns of ``g`` (views), the trim always given.
    """
    c = g.T
    trim = Trim(c[G_TRIM_Q3], c[G_TRIM_Q4], c[G_TRIM_THROTTLE], c[G_TRIM_GIMBAL_N], c[G_TRIM_PITCH],
                c[G_TRIM_CONVERGED] != 0.0, c[G_TRIM_ITERATIONS].astype(np.int64))
    return GuidanceState(c[G_PHASE].astype(np.int64), c[G_VXD], c[G_VYD], c[G_STOPPING] != 0.0, trim, c[G_MASS],
                         c[G_LAST_THROTTLE], c[G_Y_REF], c[G_X_REF], c[G_VX_REF], c[G_VYD_PLAN], c[G_Z_REF],
                         c[G_VZ_REF])


@dataclass(frozen=True)
class Guidance(Block):
    """Phase manager, reference shaping, base movement and the law (18)-(21): inputs a
    :class:`ltv_gnc.navigation.NavEstimate`, state :class:`GuidanceState`, output :class:`GuidanceOutput`.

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

    The law is the compiled kernel :func:`guidance_step_of` on the vectors of the parameters
    (:func:`guidance_params`) and of the state (:func:`state_vector`).

    Batch form: the state is the (N, N_GUIDANCE_STATE) matrix of the members' state vectors
    (:meth:`initial_batch_state`; :func:`batch_state_of` names its columns), the navigation
    estimate's leaves are (N,) arrays, and the
    mission's numbers (speed, altitude, distance, braking altitude, ...) may be (N,) arrays
    too (the envelope sweeps); ``mission.kind`` is common to the batch.  Each member runs the
    kernel of a single run (:func:`guidance_step_members`), so it follows its own phase.
    """

    model: PlantModel
    mission: Mission
    gains: Gains = Gains()
    period_s: float = 0.02
    name: str = "guidance"
    signal_limit_vertical: float = 0.0
    signal_limit_horizontal: float = 0.0

    def prepare(self) -> None:
        """Load the compiled guidance and trim kernels (:mod:`ltv_plant.jit`) by one step; nothing changes."""
        nav = np.zeros(len(NAV_FIELDS))
        nav[NAV_FIELDS.index("q4")] = 1.0  # the identity attitude
        g = state_vector(self.initial_state())
        gp = guidance_params(self)
        guidance_step_of(gp if gp.ndim == 1 else gp[0], model_params(self.model) if gp.ndim == 1 else
                         member_params(self.model, gp.shape[0])[0], g, nav, np.empty(N_GUIDANCE_OUT))

    def initial_state(self, vyd0: float = 0.1) -> GuidanceState:
        """The state at t = 0: ascent, no trim yet, the mass estimate at the initial mass.

        Parameters
        ----------
        vyd0 : float
            The initial vertical velocity reference [m/s] (the initial vertical velocity).

        Returns
        -------
        GuidanceState
        """
        m = self.model.vehicle.mass_initial_kg
        return GuidanceState(Phase.ASCENT.value, 0.0, vyd0, False, None, m, 0.0, 0.0, 0.0, 0.0, vyd0)

    def initial_batch_state(self, members: int, vyd0: float = 0.1) -> np.ndarray:
        """The initial state of ``members`` members: the (N, N_GUIDANCE_STATE) matrix of their state
        vectors (:func:`state_vector` rows; :func:`batch_state_of` names its columns).

        Parameters
        ----------
        members : int
            N, the number of members.
        vyd0 : float
            The initial vertical velocity reference [m/s].

        Returns
        -------
        numpy.ndarray, shape (N, N_GUIDANCE_STATE)
        """
        g = np.zeros((members, N_GUIDANCE_STATE))  # initial_state's vector: zeros (no trim yet) but these
        g[:, G_PHASE] = Phase.ASCENT.value
        g[:, G_VYD] = g[:, G_VYD_PLAN] = vyd0
        g[:, G_MASS] = self.model.vehicle.mass_initial_kg  # (N,) when the mass is dispersed
        return g

    def advance_and_reference(self, st: GuidanceState, position, velocity) -> GuidanceState:
        """The phase manager and the reference shaping of one tick (single run), as :meth:`step` runs
        them: what the planner (:mod:`ltv_gnc.planner`) predicts with.

        Parameters
        ----------
        st : GuidanceState
            The state before the tick.
        position : sequence of float
            The position (x, y, ...) [m].
        velocity : sequence of float
            The velocity (vx, ...) [m/s].

        Returns
        -------
        GuidanceState
            The state with the new phase and references.
        """
        g = state_vector(st)
        advance_and_reference(guidance_params(self), g, float(position[0]), float(position[1]), float(velocity[0]))
        return state_of(g)

    # -- the law -------------------------------------------------------------
    def step(self, t, state: GuidanceState, inputs, rng=None) -> tuple[GuidanceState, GuidanceOutput]:
        """One guidance update (:func:`guidance_step_of`).

        Parameters
        ----------
        t : float
            The time of the update [s].
        state : GuidanceState or numpy.ndarray
            A single run's state, or a batch's (N, N_GUIDANCE_STATE) matrix.
        inputs : NavEstimate or GuidanceInputs
            The navigation estimate (position, velocity, quaternion, body_rates; (N,) leaves in a batch),
            alone or with the active landing target (:func:`params_for_target`).
        rng : None
            Unused: the guidance draws nothing.

        Returns
        -------
        tuple of (GuidanceState, GuidanceOutput)
            The new state (a new matrix in a batch) and the command.
        """
        st, nav, target = (state, *inputs) if isinstance(inputs, GuidanceInputs) else (state, inputs, None)
        pos = nav.position
        gp = guidance_params(self) if target is None else params_for_target(self, target)
        if not (isinstance(pos[1], np.ndarray) and pos[1].ndim > 0) and gp.ndim == 1:
            g = state_vector(st)
            out = np.empty(N_GUIDANCE_OUT)
            nav_v = np.array((*pos, *nav.velocity, *nav.quaternion, *nav.body_rates), dtype=float)
            guidance_step_of(gp, model_params(self.model), g, nav_v, out)
            o = out.tolist()
            o[O_PHASE] = int(o[O_PHASE])
            return state_of(g), GuidanceOutput(*o)
        g = st.copy()  # a new matrix: the step stays pure
        n = g.shape[0]
        navs = np.empty((n, len(NAV_FIELDS)))
        for i, v in enumerate((*pos, *nav.velocity, *nav.quaternion, *nav.body_rates)):
            navs[:, i] = v
        outs = np.empty((n, N_GUIDANCE_OUT))
        gps, ps = guidance_member_params(self, n), member_params(self.model, n)
        over_member_chunks(lambda a, b: guidance_step_members(gps[a:b], ps[a:b], g[a:b], navs[a:b], outs[a:b]), n)
        c = list(outs.T)
        c[O_PHASE] = c[O_PHASE].astype(np.int64)
        return g, GuidanceOutput(*c)
