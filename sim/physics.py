"""One DIRECT pybullet client per world; every call carries its client id (no module-global client)."""

from __future__ import annotations

from typing import Any

import pybullet as p
from pybullet_utils.bullet_client import BulletClient


class PhysicsClient(BulletClient):  # type: ignore[misc]
    """``BulletClient`` that caches its id-bound functions (the per-step hot path calls them ~20×)."""

    def __init__(self) -> None:
        super().__init__(connection_mode=p.DIRECT)

    def __getattr__(self, name: str) -> Any:
        attribute = super().__getattr__(name)
        if name != "disconnect" and callable(attribute):
            self.__dict__[name] = attribute
        return attribute

    @property
    def client_id(self) -> int:
        """The pybullet physicsClientId (-1 once disconnected)."""
        return int(self._client)
