"""Keep bodies that nothing touches asleep so the 100-iteration solver skips their joints.

Parked tools and fasteners far from the tool sleep; the mounted tool, fasteners near it and any
fastener that is turning or carried stay awake. Python-side bookkeeping avoids redundant calls;
``forget`` drops it after a teleport or a state restore, which may wake bodies behind its back.
"""

from __future__ import annotations

from typing import Any

import pybullet as p


class Activation:
    """Sleep/wake bookkeeping for one physics client."""

    def __init__(self, client: Any) -> None:
        self._p = client
        self._awake: dict[int, bool] = {}
        self.stale = True  # bookkeeping was dropped: the next pass must run

    def set(self, body: int, awake: bool) -> None:
        """Wake or put ``body`` to sleep (no call if it is already so)."""
        if self._awake.get(body) is awake:
            return
        if awake:  # and never let bullet deactivate it by itself: motor commands would not wake it
            self._p.changeDynamics(body, -1, activationState=p.ACTIVATION_STATE_DISABLE_SLEEPING)
            self._p.changeDynamics(body, -1, activationState=p.ACTIVATION_STATE_WAKE_UP)
        else:
            self._p.changeDynamics(body, -1, activationState=p.ACTIVATION_STATE_ENABLE_SLEEPING)
            self._p.changeDynamics(body, -1, activationState=p.ACTIVATION_STATE_SLEEP)
        self._awake[body] = awake

    def forget(self, body: int | None = None) -> None:
        """Drop the bookkeeping of ``body`` (or of all bodies)."""
        if body is None:
            self._awake.clear()
        else:
            self._awake.pop(body, None)
        self.stale = True
