"""Contact bookkeeping for the physics: who touches whom, and robot-robot collisions begun.

pymunk calls ``begin`` and ``separate`` (``Space.on_collision``) from inside its step; these
only count, so they are cheap and never change the collision's handling.
"""

from __future__ import annotations

import math

import pymunk


class ContactTracker:
    """Which home robots touch another robot or a block, and robot-robot collisions begun.

    A pair that touches again within ``rebound_s`` of separating is the same collision
    (contacts flicker while robots push each other).
    """

    def __init__(self, rebound_s: float = 0.5) -> None:
        self.rebound_s = rebound_s
        self.time_s = 0.0
        self.touching: list[int] = []
        """Per home robot: how many robots or blocks it touches now."""
        self.collisions_home = 0
        self.collisions_opponent = 0
        self._index: dict[pymunk.Shape, int] = {}
        self._other: dict[pymunk.Shape, int] = {}
        self._last_separate_s: dict[tuple[int, int], float] = {}

    def register(self, shape: pymunk.Shape, index: int) -> None:
        self._index[shape] = index
        self.touching.append(0)

    def register_other(self, shape: pymunk.Shape) -> None:
        """An opponent robot or a block: keyed with negative numbers, apart from home robots."""
        self._other[shape] = -1 - len(self._other)

    def _pair(self, arbiter: pymunk.Arbiter) -> tuple[int, int, int | None]:
        """(i, j) for a home robot i touching j (j < 0: opponent or block), or (-1, -1, None)."""
        a, b = arbiter.shapes
        i = self._index.get(a)
        if i is None:  # shapes being freed when the space is deallocated
            return -1, -1, None
        j = self._index.get(b)
        return i, (self._other.get(b, 0) if j is None else j), j

    def begin(self, arbiter: pymunk.Arbiter, space: pymunk.Space, data: object) -> None:
        i, j, home_j = self._pair(arbiter)
        if i < 0:
            return
        both_home = home_j is not None
        self.touching[i] += 1
        if home_j is not None:
            self.touching[home_j] += 1
        key = (min(i, j), max(i, j))
        if self.time_s - self._last_separate_s.get(key, -math.inf) > self.rebound_s:
            if both_home:
                self.collisions_home += 1
            else:
                self.collisions_opponent += 1

    def separate(self, arbiter: pymunk.Arbiter, space: pymunk.Space, data: object) -> None:
        i, j, home_j = self._pair(arbiter)
        if i < 0:
            return
        self.touching[i] = max(self.touching[i] - 1, 0)
        if home_j is not None:
            self.touching[home_j] = max(self.touching[home_j] - 1, 0)
        self._last_separate_s[(min(i, j), max(i, j))] = self.time_s
