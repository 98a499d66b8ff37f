"""Random numbers of many members, drawn ahead in blocks of steps.

A block that draws random numbers (the sensors of section 6.3, the Dryden turbulence of
section 2.5) draws a fixed count of numbers of one distribution at every step from the
generator the caller passes in.  The batch engine flies N members, each with its own
generator; asking each of N generators for a dozen numbers at every tick costs N Python
calls per tick, the largest per-member cost of the batch tick.

A numpy ``Generator`` fills an array number by number from its bit generator, so drawing
``steps * per_step`` numbers at once gives the very numbers, in the same order, that
``steps`` successive draws of ``per_step`` give (``tests/test_draws.py`` checks it for
both distributions the blocks use).  :class:`MemberDraws` therefore draws ``block_steps``
steps ahead for every member and serves them one step at a time: member i sees exactly the
numbers a single run draws step by step from the same generator, and the batch pays N calls
per ``block_steps`` ticks.  The generators end up to ``block_steps - 1`` steps further on
than the numbers used; they must belong to this stream alone (the engine's per-member
generators do: one per block and member, discarded after the flight).
"""
from __future__ import annotations

from typing import Any, Callable, Sequence

import numpy as np

Draw = Callable[[Any, int], np.ndarray]
"""``draw(generator, size)``: ``size`` numbers of the block's distribution, in stream order."""

BLOCK_STEPS = 64
"""Steps drawn ahead per refill (64 steps x 12 numbers x 1,000 members: 6 MB)."""


class MemberDraws:
    """The numbers each of N generators gives, ``per_step`` per step, served as (per_step, N) arrays."""

    def __init__(self, generators: Sequence[Any], per_step: int, draw: Draw, block_steps: int = BLOCK_STEPS):
        if per_step < 1 or block_steps < 1:
            raise ValueError("per_step and block_steps must be >= 1")
        self._generators = list(generators)
        self.per_step = per_step
        self._draw = draw
        self._block_steps = block_steps
        self._block = np.zeros((0, per_step, len(self._generators)))  # (steps, per_step, N)
        self._next = 0

    def __len__(self) -> int:
        return len(self._generators)

    def next(self) -> np.ndarray:
        """This step's numbers: a (per_step, N) array, column i from member i's generator."""
        if self._next == self._block.shape[0]:
            size = self._block_steps * self.per_step
            per_member = [self._draw(g, size).reshape(self._block_steps, self.per_step) for g in self._generators]
            self._block = np.ascontiguousarray(np.stack(per_member, axis=-1))
            self._next = 0
        u = self._block[self._next]
        self._next += 1
        return u

    def take(self, members) -> "MemberDraws":
        """The draws of the members at positions ``members`` (their numbers drawn ahead kept)."""
        idx = np.asarray(members, dtype=int)
        out = MemberDraws([self._generators[i] for i in idx.tolist()], self.per_step, self._draw, self._block_steps)
        out._block = np.ascontiguousarray(self._block[self._next:, :, idx])
        return out
