"""The fault schedule: what fires the triggers and says which faults act at each plant tick.

:class:`FaultSchedule` is stepped once per plant tick, at the start of the tick, on the true altitude
and the reference phase (:mod:`ltv_plant.faults`); its :class:`Activity` is the input of the blocks
that host the faults (:mod:`ltv_plant.faults.effects`).  Everything is counted in whole ticks.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import NamedTuple

from .effects import gust_speed
from .spec import MAX_FAULTS


class TrackerState(NamedTuple):
    """The state of the schedule: each fault's trigger tick, and whether the vehicle has been above
    each altitude trigger.
    """

    onset: tuple  # trigger tick per fault, -1 before
    above: tuple  # altitude 'down' triggers: has the vehicle been above H


class Activity(NamedTuple):
    """Which faults act at tick k: ``active[i]``, and the trigger tick ``onset[i]`` (-1 before)."""

    k: int
    active: tuple
    onset: tuple


@dataclass(frozen=True)
class FaultSchedule:
    """The faults of a scenario and their timing, stepped once per plant tick.

    Not a :class:`ltv_plant.block.Block` of ``System.blocks``: it runs at the plant's period, is stepped
    on the base tick's index ``k`` rather than a time (counting in whole ticks keeps the triggers
    exact), at the start of every tick, by the wiring (:func:`ltv_assembly.wiring.step_faults`), and its
    :class:`Activity` is an input of the blocks that host the faults.
    """

    faults: tuple = ()
    period_s: float = 0.02  # the plant period (base tick)
    name: str = "faults"
    _n_ticks: tuple = field(init=False, repr=False, compare=False)
    _k_time: tuple = field(init=False, repr=False, compare=False)

    def __post_init__(self):
        n = tuple(-1 if math.isinf(f.duration_s) else max(1, round(f.duration_s / self.period_s)) for f in self.faults)
        kt = tuple(max(0, math.ceil(f.trigger.time_s / self.period_s - 1e-9)) for f in self.faults)
        object.__setattr__(self, "_n_ticks", n)
        object.__setattr__(self, "_k_time", kt)

    def __bool__(self) -> bool:
        return bool(self.faults)

    @property
    def needs_phase(self) -> bool:
        """Whether a fault is triggered on a phase (the run then needs the reference phase)."""
        return any(f.trigger.kind == "phase" for f in self.faults)

    def has(self, *kinds: str) -> bool:
        """Whether the scenario has a fault of one of ``kinds``.

        Parameters
        ----------
        *kinds : str
            Fault kinds (:data:`KINDS`).

        Returns
        -------
        bool
        """
        return any(f.kind in kinds for f in self.faults)

    def initial_state(self) -> TrackerState:
        """No fault triggered yet."""
        n = len(self.faults)
        return TrackerState((-1,) * n, (False,) * n)

    def step(self, k: int, state: TrackerState, altitude: float, phase: int) -> tuple[TrackerState, Activity]:
        """Plant tick k: the triggers that fire now, then which faults act.

        Parameters
        ----------
        k : int
            The plant tick (t = k period_s).
        state : TrackerState
            The schedule's state before the tick.
        altitude : float
            The true altitude [m].
        phase : int
            The reference phase (:class:`ltv_gnc.guidance.Phase` value; :mod:`ltv_gnc.reference_phase`).

        Returns
        -------
        state : TrackerState
        activity : Activity
        """
        onset, above = list(state.onset), list(state.above)
        for i, f in enumerate(self.faults):
            tr = f.trigger
            if tr.kind == "altitude" and altitude > tr.altitude_m:
                above[i] = True
            if onset[i] >= 0:
                continue
            if tr.kind == "time":
                fire = k >= self._k_time[i]
            elif tr.kind == "phase":
                fire = int(phase) == tr.phase
            elif tr.crossing == "up":
                fire = altitude >= tr.altitude_m
            else:
                fire = above[i] and altitude <= tr.altitude_m
            if fire:
                onset[i] = k
        new = TrackerState(tuple(onset), tuple(above))
        return new, self.activity(k, new.onset)

    def activity(self, k: int, onset: tuple) -> Activity:
        """Which faults act at tick k, given their trigger ticks (a fault acts for its duration).

        Parameters
        ----------
        k : int
            The plant tick.
        onset : tuple of int
            Each fault's trigger tick, -1 before.

        Returns
        -------
        Activity
        """
        act = tuple(o >= 0 and k >= o and (n < 0 or k - o < n) for o, n in zip(onset, self._n_ticks))
        return Activity(k, act, tuple(onset))

    def end_tick(self, i: int, onset: int) -> int | None:
        """The first tick at which fault i no longer acts.

        Parameters
        ----------
        i : int
            The fault's index.
        onset : int
            Its trigger tick (-1: not triggered).

        Returns
        -------
        int or None
            None for a permanent or untriggered fault.
        """
        n = self._n_ticks[i]
        return None if n < 0 or onset < 0 else onset + n

    def report(self, onset: tuple, last_tick: int) -> list[dict]:
        """The summary's fault list: each fault with when it acted (times in s, None when it never did).

        Parameters
        ----------
        onset : tuple of int
            Each fault's trigger tick, -1 when it never fired.
        last_tick : int
            The flight's last plant tick.

        Returns
        -------
        list of dict
            :meth:`FaultSpec.describe` plus ``acted``, ``start_s``, ``end_s`` (and ``active_at_end``).
        """
        out = []
        for i, f in enumerate(self.faults):
            o = onset[i] if i < len(onset) else -1
            d = f.describe()
            if o < 0:
                d.update({"acted": False, "start_s": None, "end_s": None})
            else:
                end = self.end_tick(i, o)
                stop = last_tick if end is None else min(end, last_tick)
                d.update({"acted": True, "start_s": o * self.period_s,
                          "end_s": None if end is None and stop >= last_tick else stop * self.period_s,
                          "active_at_end": end is None or end > last_tick})
            out.append(d)
        return out

    # -- the values published on the faults topic -------------------------------------------------
    def values(self, act: Activity, t_k: float) -> list[float]:
        """(active, start time or -1, size or current gust speed) per slot, MAX_FAULTS slots.

        Parameters
        ----------
        act : Activity
            Which faults act at this tick.
        t_k : float
            The tick's time [s] (unused: the times come from the ticks).

        Returns
        -------
        list of float
            3 * :data:`MAX_FAULTS` values; an empty slot is (0, -1, 0).
        """
        out = []
        for i in range(MAX_FAULTS):
            if i < len(self.faults):
                f = self.faults[i]
                a = act.active[i]
                size = f.size
                if f.kind == "gust":
                    size = gust_speed(f, (act.k - act.onset[i]) * self.period_s) if a else 0.0
                out += [1.0 if a else 0.0, act.onset[i] * self.period_s if act.onset[i] >= 0 else -1.0,
                        size if math.isfinite(size) else -1.0]
            else:
                out += [0.0, -1.0, 0.0]
        return out

    def pose_published(self, act: Activity | None) -> bool:
        """Whether the position message is published at this tick (no active ``position_dropout``).

        Parameters
        ----------
        act : Activity or None
            Which faults act at this tick (None: none).

        Returns
        -------
        bool
        """
        if act is None:
            return True
        return not any(a and f.kind == "position_dropout" for a, f in zip(act.active, self.faults))


def activity_from_values(schedule: FaultSchedule, k: int, values) -> Activity:
    """Rebuild the Activity of tick k from the faults topic's per-slot values (graph nodes).

    Parameters
    ----------
    schedule : FaultSchedule
        The scenario's faults.
    k : int
        The plant tick.
    values : sequence of float
        The topic's values (:meth:`FaultSchedule.values`).

    Returns
    -------
    Activity
    """
    n = len(schedule.faults)
    onset = []
    for i in range(n):
        start = values[3 * i + 1]
        onset.append(-1 if start < 0 else round(start / schedule.period_s))
    return schedule.activity(k, tuple(onset))

