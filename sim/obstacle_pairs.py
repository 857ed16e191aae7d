"""Which obstacle–head pairs bullet may collide: those within reach, re-checked as obstacles move.

Bullet unites into one simulation island every pair whose bounding boxes overlap, touching or
not. A cable lying on the cover diagonally has a bounding box that covers a large rectangle of the
pack, so every head in that rectangle joined its island: whenever the tool was near the cable,
all those heads were simulated (a 58-fastener pack with ten obstacles stepped at 0.85 ms with the
nut-runner awake over one head, against 0.05 ms for the pack at rest). A filtered pair never
enters the broadphase's pair cache, so it unites nothing.

So a pair is filtered while the head (or another obstacle) is farther than :data:`REACH` from the
obstacle's surface.
The pairs of an obstacle are checked again every :data:`RECHECK` seconds while the tool is near
it (only the tool moves an obstacle), so a cable pushed across the pack meets every head it comes
within reach of: at the push's 20 mm/s near the work it moves 0.4 mm between checks, a fiftieth of
the reach.
"""

from __future__ import annotations

from collections.abc import Iterable
from typing import Any

from sim.thread_model import LINKS, ThreadedFastener

REACH = 0.02  # m between an obstacle's surface and a head within which the pair may collide
RECHECK = 0.02  # s between checks of the pairs of an obstacle the tool is near


class ObstaclePairs:
    """The obstacle–head collision pairs of one world, enabled within reach and filtered beyond it."""

    def __init__(self, client: Any, obstacles: Iterable[int], fasteners: Iterable[ThreadedFastener]) -> None:
        self._p = client
        self._obstacles = tuple(obstacles)
        self._heads = tuple(f.body for f in fasteners if f.body >= 0)
        self._enabled: set[tuple[int, int]] = {(o, h) for o in self._obstacles for h in self._heads}
        self._enabled |= {(a, b) for a in self._obstacles for b in self._obstacles if a < b}
        self._checked: dict[int, float] = {}

    def check_all(self) -> None:
        """Check every obstacle's pairs (after the world is built, or its state restored)."""
        for obstacle in self._obstacles:
            self._check(obstacle)

    def check_near(self, tool_point: tuple[float, float, float], reach: float, now: float) -> None:
        """Check the pairs of each obstacle whose box is within ``reach`` of the tool point (it may move it).

        An obstacle checked less than :data:`RECHECK` ago is left as it is.
        """
        for obstacle in self._obstacles:
            if now - self._checked.get(obstacle, -RECHECK) < RECHECK:
                continue
            low, high = self._p.getAABB(obstacle)
            gap = sum(max(lo - t, 0.0, t - hi) ** 2 for lo, hi, t in zip(low, high, tool_point, strict=True))
            if gap < reach * reach:
                self._check(obstacle)
                self._checked[obstacle] = now

    def enabled(self, obstacle: int, other: int) -> bool:
        """Return whether ``obstacle`` and ``other`` (a fastener body or another obstacle) may collide now."""
        return self._key(obstacle, other) in self._enabled

    def _key(self, obstacle: int, other: int) -> tuple[int, int]:
        """Return the pair's key: (obstacle, head), or the two obstacles in order."""
        return (min(obstacle, other), max(obstacle, other)) if other in self._obstacles else (obstacle, other)

    def _check(self, obstacle: int) -> None:
        low, high = self._p.getAABB(obstacle)
        box = ([c - REACH for c in low], [c + REACH for c in high])
        candidates = {body for body, _ in self._p.getOverlappingObjects(*box) or ()}
        for other in (*self._heads, *self._obstacles):
            if other == obstacle:
                continue
            near = other in candidates and bool(self._p.getClosestPoints(obstacle, other, REACH))
            if near != self.enabled(obstacle, other):
                self._set(obstacle, other, near)

    def _set(self, obstacle: int, other: int, enabled: bool) -> None:
        links = (-1,) if other in self._obstacles else LINKS
        for link in links:
            self._p.setCollisionFilterPair(obstacle, other, -1, link, int(enabled))
        if enabled:
            self._enabled.add(self._key(obstacle, other))
        else:
            self._enabled.discard(self._key(obstacle, other))
