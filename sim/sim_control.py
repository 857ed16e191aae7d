"""What only a simulator offers beyond :class:`~domain.robot_backend.RobotBackend`.

Look-ahead without side effects, stepping physics, ground truth, a state hash
for determinism tests, labelled camera frames and the physics step count. Tests
and benchmarks type against it (or against ``sim.backend.PyBulletBackend``);
primitives never do: a real cell has none of it.
"""

from __future__ import annotations

from contextlib import AbstractContextManager
from typing import Protocol, runtime_checkable

from domain.geometry import CameraFrame
from sim.truth import WorldTruth


@runtime_checkable
class SimControl(Protocol):
    """The simulator's own controls and truth, for tests, benchmarks and scripted references."""

    @property
    def physics_steps(self) -> int:
        """Return the physics steps taken so far (fast-forwarded stretches take none)."""
        ...

    def step(self, seconds: float) -> None:
        """Advance physics by ``seconds`` (whole fixed time steps) with every command held."""
        ...

    def snapshot(self) -> AbstractContextManager[None]:
        """Return a context manager that restores the whole world, clock and noise streams on exit."""
        ...

    def truth(self) -> WorldTruth:
        """Return the ground truth: every fastener's state and pose, the obstacles, what the tool holds."""
        ...

    def take_peak_force(self) -> float:
        """Return the largest raw contact force (N) on the tool since the last call, and start again."""
        ...

    def state_hash(self) -> str:
        """Return a hash of every body's state, the clock, the thread states and the wrist filter."""
        ...

    def segmented_frame(self, width: int = 320, height: int = 240) -> CameraFrame:
        """Capture a camera frame as ``camera_frame`` does, with the body id of every pixel."""
        ...

    def close(self) -> None:
        """Disconnect the physics client (whoever built the world closes it)."""
        ...
