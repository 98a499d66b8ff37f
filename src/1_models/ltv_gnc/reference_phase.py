"""The reference phase: the flight phase that phase-triggered faults and the descent yardstick follow.

A fault triggered on a phase ("on entry of the descent", docs/faults.md) must act whichever GNC flies
the vehicle, and whether or not that GNC reports its phase; the propellant of the descent
(``descent_propellant_kg`` of the run summary, :mod:`ltv_gnc.yardstick`) must be counted from the
same instant whichever GNC flies.  So neither reads the GNC under test: the plant's host runs the
built-in capability guidance's phase manager (:mod:`ltv_gnc.guidance`, the scenario's guidance
mode, ``capability`` for an ``optimal`` mission, the same kernels) on the **true** state at every
GNC tick, with its own references and mass estimate, and discards its commands.  The phase it is
in is the reference phase.  With the built-in GNC on exact sensors it is the GNC's own phase to the
tick (its estimate is the truth to rounding); with sensor noise it differs by a few ticks at most
at a switch.

The **start of the descent** is the first GNC tick at which the reference phase is DESCENT or later
(the end of the ascent of a vertical mission, a few metres below its apex; of the horizontal
flight, once settled over x_d); the block's state keeps the time and the true state of that tick
(:attr:`ReferenceState.descent_start`).  Once it has them the block need not run any more, unless
a fault follows the phase (``follows_faults``).
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any, NamedTuple

import numpy as np

from ltv_plant.block import Block
from ltv_plant.dynamics import BODY_RATES, N_STATE, POSITION, QUATERNION, VELOCITY, model_params

from .guidance import G_PHASE, N_GUIDANCE_OUT, Guidance, Phase, guidance_params, guidance_step_of, state_vector
from .navigation import NavEstimate

N_TRUE_STATE = N_STATE
"""The plant's state vector length (:data:`ltv_plant.dynamics.STATE_FIELDS`)."""
N_GUIDED_STATE = BODY_RATES.stop
"""The leading components of the plant's state the guidance kernel reads: position, velocity,
quaternion and body rates."""


class ReferenceState(NamedTuple):
    """The reference phase's state."""

    guidance: Any  # the guidance's state vector (ltv_gnc.guidance.state_vector; a batch: the (N, K) matrix)
    descent_start: Any  # None or (t, *x) at the start of the descent; a batch: (N, 1 + 17), NaN rows before it


@dataclass(frozen=True)
class ReferencePhase(Block):
    """A block at the GNC rate: ``step(t, state, inputs)`` -> (state, phase); its inputs are the true
    state (the plant's state vector: position, velocity, quaternion, body rates first).
    """

    guidance: Guidance
    period_s: float
    name: str = "reference_phase"
    follows_faults: bool = False  # a fault of the run is triggered on a phase: step it to the end

    def initial_state(self) -> ReferenceState:
        """The guidance's state at t = 0 (:meth:`ltv_gnc.guidance.Guidance.initial_state`), no descent yet."""
        return ReferenceState(state_vector(self.guidance.initial_state()), None)

    def initial_batch_state(self, members: int) -> ReferenceState:
        """The initial state of ``members`` members (the batch engine).

        Parameters
        ----------
        members : int
            N, the number of members.

        Returns
        -------
        ReferenceState
            The guidance's (N, K) state matrix, and an (N, 1 + 17) matrix of NaN for the descent starts.
        """
        return ReferenceState(self.guidance.initial_batch_state(members),
                              np.full((members, 1 + N_TRUE_STATE), np.nan))

    @property
    def _plant_params(self) -> np.ndarray:
        cached = self.__dict__.get("_p")
        if cached is None:
            cached = model_params(self.guidance.model)
            object.__setattr__(self, "_p", cached)
        return cached

    def running(self, state: ReferenceState) -> bool:
        """Whether the block must still step: a fault follows the phase, or a descent start is missing.

        Parameters
        ----------
        state : ReferenceState
            The block's state (a single run's or a batch's).

        Returns
        -------
        bool
        """
        if self.follows_faults:
            return True
        start = state.descent_start
        return start is None or (isinstance(start, np.ndarray) and bool(np.isnan(start[:, 0]).any()))

    def step(self, t: float, state: ReferenceState, inputs, rng=None) -> tuple[ReferenceState, Any]:
        """One GNC tick of the phase manager on the true state.

        Parameters
        ----------
        t : float
            Time of the tick [s].
        state : ReferenceState
            The reference guidance's state before the tick.
        inputs : sequence
            The plant's true state vector (position [m], velocity [m/s], quaternion, body rates
            [rad/s] first: :data:`ltv_plant.dynamics.IDX`); floats, or (N,) arrays in a batch.
        rng : None
            Unused: the block draws nothing.

        Returns
        -------
        state : ReferenceState
            The state after the tick (the descent start recorded at the first tick in DESCENT or later).
        phase : int or numpy.ndarray
            The reference phase (a :class:`ltv_gnc.guidance.Phase` value; (N,) in a batch).
        """
        x, start = inputs, state.descent_start
        if isinstance(start, np.ndarray):  # a batch
            truth = NavEstimate(tuple(x[POSITION]), tuple(x[VELOCITY]), tuple(x[QUATERNION]), tuple(x[BODY_RATES]))
            g_state, out = self.guidance.step(t, state.guidance, truth)
            phase = np.asarray(out.phase)
            new = np.isnan(start[:, 0]) & (phase >= Phase.DESCENT.value)
            if new.any():
                start = start.copy()
                start[new, 0] = t
                for i in range(N_TRUE_STATE):
                    start[new, 1 + i] = np.broadcast_to(x[i], new.shape)[new]
            return ReferenceState(g_state, start), phase
        # a single flight: the guidance kernel on the state vector (Guidance.step's bits, without naming
        # the state's fields at every tick)
        g_state = state.guidance.copy()
        guidance_step_of(guidance_params(self.guidance), self._plant_params, g_state,
                         np.array(x[:N_GUIDED_STATE], dtype=float), np.empty(N_GUIDANCE_OUT))
        phase = int(g_state[G_PHASE])
        if start is None and phase >= Phase.DESCENT.value:
            start = (float(t), *(float(v) for v in x[:N_TRUE_STATE]))
        return ReferenceState(g_state, start), phase


def descent_start_of(state: ReferenceState | None, member: int | None = None) -> tuple | None:
    """The (t, *x) of the start of the descent in a reference state (a batch's ``member``), or None.

    Parameters
    ----------
    state : ReferenceState or None
        The block's state (None: no reference phase in the run).
    member : int or None
        The member of a batch state (default the first).

    Returns
    -------
    tuple of float or None
        (t [s], then the 17 components of the true state), None before the descent.
    """
    if state is None:
        return None
    start = state.descent_start
    if isinstance(start, np.ndarray):
        row = start[member if member is not None else 0]
        return None if math.isnan(row[0]) else tuple(float(v) for v in row)
    return start
