"""Real-time pacing of the nodes: ticks at absolute wall-clock deadlines, answers at a fixed phase.

:func:`run_paced` is the loop of the nodes that tick on the wall clock (the plant, the RCS);
:class:`PhaseLock` and :func:`run_phase_locked` are the loop of a node that answers each tick of
the plant at a fixed delay after it (the built-in GNC).  Both serve the executor's callbacks in
between (:func:`wait_until`, :func:`take_queued`); both take the clock and the sleep as arguments,
so that a test drives them on a simulated clock.
"""
from __future__ import annotations

import math
import time
from collections import deque

from ltv_nodes.timing import ms_percentiles


def take_queued(executor, limit_s: float, callbacks, finished=lambda: False, clock=time.perf_counter) -> bool:
    """Run the callbacks whose messages are already queued, without waiting for more (at most ``limit_s``;
    ``callbacks()`` counts the callbacks run).  Returns True when ``finished()`` became true.
    """
    end = clock() + limit_s
    while clock() < end:
        before = callbacks()
        executor.spin_once(timeout_sec=0.0)
        if finished():
            return True
        if callbacks() == before:
            break
    return False


PACER_MARGIN_S = 0.0008
"""How long before each real-time deadline :func:`run_paced` stops running callbacks and waits
on the clock instead: longer than a callback of the graph takes, so that none overruns the deadline
(docs/performance.md gives the figures)."""
WAKE_UP_S = 0.0002
"""How much later than asked ``time.sleep`` typically returns; the pacer's sleep ends this much early
so that the tick starts on its deadline.  It sleeps rather than busy-waiting the last fraction: a
spinning process loses its core to the others and wakes up later still (docs/performance.md)."""


def wait_until(executor, deadline: float, finished, margin_s: float = PACER_MARGIN_S,
               clock=time.perf_counter, sleep=time.sleep) -> bool:
    """Serve the executor's callbacks until ``margin_s`` before the wall-clock ``deadline``, then sleep
    the rest (ending :data:`WAKE_UP_S` early, so that the caller goes on at the deadline).  Returns True
    as soon as ``finished()`` is true after a callback (the caller stops), else False at the deadline.
    A deadline already past returns at once.  ``clock`` and ``sleep`` as in :func:`run_paced`.
    """
    t_serve = deadline - margin_s
    while True:
        remaining = t_serve - clock()
        if remaining <= 0.0:
            break
        executor.spin_once(timeout_sec=remaining)
        if finished():
            return True
    spare = deadline - clock() - WAKE_UP_S
    if spare > 0.0:
        sleep(spare)
    return False


def run_paced(executor, period_s: float, tick, finished, idle=None, margin_s: float = PACER_MARGIN_S,
              clock=time.perf_counter, sleep=time.sleep) -> None:
    """Call ``tick()`` at the absolute wall-clock deadlines t0 + k ``period_s`` until ``finished()``
    (or ``tick()`` returns False), servicing the executor's callbacks in between.

    The real-time loop of the plant and the RCS.  An rclpy timer fires when the executor next
    looks, after whatever callback is running, so its period wanders by milliseconds; here the
    callbacks run only until ``margin_s`` before the deadline, the rest is slept (ending
    :data:`WAKE_UP_S` early, :func:`wait_until`), and the tick starts on time.  A late tick is run at once; deadlines
    missed by more than a period are skipped (as an rcl timer skips them): real time is kept and
    ticks are lost (the node's TimingStats count them as missed deadlines).  ``idle()`` (True: stop) runs once
    per period, half a period before the next deadline: after the tick's messages have gone
    round the graph (a graph query right after a publish delays its delivery by milliseconds).
    ``clock`` and ``sleep`` are the wall clock's (a test passes simulated ones).
    """
    deadline = clock() + period_s
    while not finished():
        if idle is not None:
            if wait_until(executor, deadline - 0.5 * period_s, finished, 0.0, clock, lambda s: None) or idle():
                return
        if wait_until(executor, deadline, finished, margin_s, clock, sleep):
            return
        if tick() is False:
            return
        deadline += period_s
        late = clock() - deadline
        if late > period_s:  # deadlines missed by more than a period are skipped
            deadline += math.floor(late / period_s) * period_s


class PhaseLock:
    """When an event-driven node answers tick k in real time: at a fixed delay after the plant's
    deadline of tick k, not whenever its inputs happen to come in.

    The plant publishes tick k at its wall-clock deadline d0 + k T (``period_s``: the plant's
    period, T); the inputs of tick k reach this node a chain's latency later, which varies from tick
    to tick with the other processes' scheduling.  ``offset`` is the least of (arrival - k T) over the
    last ``window`` ticks observed (ticks of this node, not plant ticks): the plant's grid plus the
    chain's least latency on the wall clock.  ``due(k)`` = offset + k T + ``margin_s``: the inputs of
    a tick arrive within the margin of their least latency at a quiet hour, so the answers keep the
    plant's period and the variation of the chain before this node does not reach its output.

    An input that arrives after its tick's due time is answered at once, late (:attr:`late`; the
    arrival is when this node takes the message, so its own delays count too).  When the plant skips
    deadlines its grid moves on by whole periods: :data:`RESYNC_TICKS` ticks in a row more than half a
    period after the least latency, and agreeing on the new grid to within half a period, mean a new
    grid, and the window restarts from them (:attr:`resyncs`) instead of answering late until the old
    grid has left the window.  (Ticks that this node takes together after it was held up are behind
    by different whole periods: they are late, not a new grid.)
    """

    RESYNC_TICKS = 3

    def __init__(self, period_s: float, margin_s: float, window: int = 50):
        self.period_s, self.margin_s = period_s, margin_s
        self.offsets = deque(maxlen=window)
        self.offset: float | None = None
        self.late = 0  # ticks whose inputs were complete only after their due time
        self.resyncs = 0  # times the window restarted on a plant grid moved on by skipped deadlines
        self.spread: list[float] = []  # per tick: how much later than the least latency its inputs came [s]
        self._behind: list[float] = []  # the offsets of the last ticks in a row more than T/2 above the least
        self.lateness: list[float] = []  # per answer: how long after its due time it was made [s]

    def observe(self, k: int, arrival: float) -> None:
        """The inputs of tick k were complete at wall time ``arrival``."""
        due = self.due(k)
        late = due is not None and arrival > due
        x = arrival - k * self.period_s
        if self.offset is not None:
            if x - self.offset > 0.5 * self.period_s:
                # behind the grid: the plant's grid moved on (its ticks agree on the new one), or this node was
                # held up and takes several ticks at once (their offsets differ by whole periods: no new grid)
                if self._behind and abs(x - self._behind[0]) >= 0.5 * self.period_s:
                    self._behind.clear()
                self._behind.append(x)
                if len(self._behind) >= self.RESYNC_TICKS:  # the plant's grid has moved on
                    behind = list(self._behind)
                    self._behind.clear()
                    self.offsets.clear()
                    self.offsets.extend(behind)
                    self.offset = min(behind)
                    self.resyncs += 1
                    # this tick is held to its due time on the new grid (not late); the spread of the ticks that
                    # showed the new grid is measured on it
                    self.spread[len(self.spread) - len(behind) + 1:] = [b - self.offset for b in behind[:-1]]
                    self.spread.append(x - self.offset)
                    return
            else:
                self._behind.clear()
            self.spread.append(max(0.0, x - self.offset))
        if late:
            self.late += 1
        if len(self.offsets) == self.offsets.maxlen and self.offsets[0] == self.offset:
            self.offsets.append(x)
            self.offset = min(self.offsets)  # the least one leaves the window
        else:
            self.offsets.append(x)
            self.offset = x if self.offset is None else min(self.offset, x)

    def report(self) -> dict:
        """The margin, the late ticks, the resyncs, the spread of the inputs' latency above the least (p50,
        p99, max; over ``ticks`` ticks) and how long after their due time the answers were made.
        """
        out = {"margin_ms": self.margin_s * 1e3, "late_inputs": self.late, "resyncs": self.resyncs,
               "ticks": len(self.spread)}
        for name, values in (("spread", self.spread), ("answer_lateness", self.lateness)):
            if values:
                out.update(ms_percentiles(name, values))
        return out

    def due(self, k: int) -> float | None:
        """Wall time at which to answer tick k (None before any tick was observed: at once)."""
        if self.offset is None:
            return None
        return self.offset + k * self.period_s + self.margin_s


DRAIN_S = 0.0005
"""How long :func:`run_phase_locked` at most takes the messages already queued before it answers."""


def run_phase_locked(executor, lock: PhaseLock, newest, answer, finished, callbacks,
                     clock=time.perf_counter, sleep=time.sleep) -> None:
    """The real-time loop of a node that answers each tick at its due time (:class:`PhaseLock`).

    ``newest()`` is the newest complete tick not answered yet (None: none; the subscriptions' callbacks,
    served by ``executor``, make ticks complete and ``lock.observe`` them); ``answer(k)`` answers it.
    Until a tick's due time the callbacks are served (:func:`wait_until`); at the due time the messages
    already queued are taken first (``callbacks()`` counts the callbacks run; at most :data:`DRAIN_S`),
    so that a node behind answers the newest complete tick, not each tick of its backlog in turn, and a
    newer tick waits for its own due time.  Stops when ``finished()``; a stop during a wait answers
    nothing.  ``clock`` and ``sleep`` as in :func:`run_paced`.
    """
    waited = due = answered = None
    while not finished():
        k = newest()
        if k is None or k == answered:  # (an answer that did not take the tick: never answered twice)
            executor.spin_once(timeout_sec=0.05)
            continue
        if waited != k:
            waited = k
            due = lock.due(k)
            if due is not None and wait_until(executor, due, finished, clock=clock, sleep=sleep):
                return
        if take_queued(executor, DRAIN_S, callbacks, finished, clock):  # a newer complete tick supersedes k
            return
        if newest() != k:
            continue  # a newer tick: its own due time (at once if past)
        if due is not None:
            lock.lateness.append(clock() - due)  # the answer's delay: waking up, or inputs after the due time
        answered = k
        answer(k)

