"""One DIRECT pybullet client per world; every call carries its client id (no module-global client)."""

from __future__ import annotations

import ctypes
import os
import sys
from collections.abc import Iterator
from contextlib import contextmanager
from typing import Any

import pybullet as p
from pybullet_utils.bullet_client import BulletClient


@contextmanager
def _quiet_stdout() -> Iterator[None]:
    """Silence C-level stdout (pybullet prints ``argv[0]=`` on connect, which breaks ``--json``)."""
    sys.stdout.flush()
    libc = ctypes.CDLL(None)
    saved, devnull = os.dup(1), os.open(os.devnull, os.O_WRONLY)
    try:
        os.dup2(devnull, 1)
        yield
    finally:
        libc.fflush(None)
        os.dup2(saved, 1)
        os.close(saved)
        os.close(devnull)


class PhysicsClient(BulletClient):  # type: ignore[misc]
    """``BulletClient`` that caches its id-bound functions (the per-step hot path calls them ~20×)."""

    def __init__(self) -> None:
        with _quiet_stdout():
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
