"""Ground truth of a sim world for tests and benchmarks (``SimControl.truth``; never ``RobotBackend``)."""

from __future__ import annotations

import hashlib
import struct
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from types import MappingProxyType
from typing import TYPE_CHECKING

from domain import frames
from domain.geometry import Pose
from domain.robot_backend import ToolName
from sim.scenario import FaultKind
from sim.thread_model import ThreadedFastener, ThreadState

if TYPE_CHECKING:
    from sim.world import World

_OUT = (ThreadState.FREE, ThreadState.HELD, ThreadState.IN_BIN)


@dataclass(frozen=True)
class FastenerTruth:
    """What is really true of one fastener."""

    fastener_id: str
    kind: str
    size: str
    pose: Pose  # head top centre, z along the outward axis
    travel_mm: float
    engaged_length_mm: float
    state: ThreadState
    fault: FaultKind
    obstacles_over: tuple[str, ...] = ()

    @property
    def removed(self) -> bool:
        """Whether the fastener is out of its thread (free, held or in the bin)."""
        return self.state in (ThreadState.FREE, ThreadState.HELD, ThreadState.IN_BIN)


@dataclass(frozen=True)
class WorldTruth:
    """Every fastener's truth, the obstacles' poses, the tool and what it holds."""

    time: float
    fasteners: Mapping[str, FastenerTruth]
    obstacles: Mapping[str, Pose]
    tool: ToolName
    tool_pose: Pose
    socket_size: str
    holding: str | None
    in_bin: tuple[str, ...] = field(default=())
    coupled: str | None = None  # the fastener the socket is locked onto (its head turns with it)

    def __post_init__(self) -> None:
        object.__setattr__(self, "fasteners", MappingProxyType(dict(self.fasteners)))
        object.__setattr__(self, "obstacles", MappingProxyType(dict(self.obstacles)))


def world_truth(world: World, time: float, tool: ToolName, tool_pose: Pose, socket: str,
                holding: str | None, coupled: str | None = None) -> WorldTruth:
    """Read the truth of every fastener and obstacle from the physics client."""
    client = world.client
    obstacles = {k: Pose(*map(tuple, client.getBasePositionAndOrientation(b)))
                 for k, b in world.obstacles.items()}
    fasteners = {k: _fastener_truth(world, f) for k, f in world.fasteners.items()}
    in_bin = tuple(k for k, f in fasteners.items() if f.state is ThreadState.IN_BIN)
    return WorldTruth(time, fasteners, obstacles, tool, tool_pose, socket, holding, in_bin, coupled)


def _fastener_truth(world: World, f: ThreadedFastener) -> FastenerTruth:
    pos, orn = f.head_pose()
    over = tuple(k for k, b in world.obstacles.items() if _lies_on_head(world, b, f))
    travel = f.spec.engaged_length_mm if f.mem.state in _OUT else f.travel() * 1e3
    return FastenerTruth(f.spec.id, f.spec.kind, f.spec.size, Pose(pos, orn), travel,
                         f.spec.engaged_length_mm, f.mem.state, f.spec.fault, over)


def _lies_on_head(world: World, body: int, f: ThreadedFastener) -> bool:
    """Within 3 mm of the hex and on its top side (along the head's axis), not just beside it."""
    if f.body < 0 or f.mem.state in (ThreadState.HELD, ThreadState.IN_BIN):
        return False
    near = world.client.getClosestPoints(body, f.body, 0.003, -1, 1)
    if not near:  # the usual answer, and the cheap query: the head pose only when something is close
        return False
    top, orn = f.head_pose()
    axis = frames.z_axis(orn)
    return any(sum((b - t) * a for b, t, a in zip(point[6], top, axis, strict=True)) > -0.0015
               for point in near)


def state_hash(world: World, steps: int, extra: float, wrench: Sequence[float]) -> str:
    """Hash every body's pose and joint state, the clock, thread states and the wrist filter."""
    client = world.client
    h = hashlib.sha256(struct.pack("<qd", steps, extra))
    for index in range(client.getNumBodies()):
        uid = client.getBodyUniqueId(index)
        pos, orn = client.getBasePositionAndOrientation(uid)
        h.update(struct.pack("<7d", *pos, *orn))
        joints = client.getNumJoints(uid)
        if joints:
            for q, qd, _, _ in client.getJointStates(uid, range(joints)):
                h.update(struct.pack("<2d", q, qd))
    for f in world.fasteners.values():
        h.update(f.mem.state.value.encode())
    h.update(struct.pack(f"<{len(wrench)}d", *wrench))
    return h.hexdigest()
