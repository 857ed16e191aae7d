"""Build a sim world from a scenario and a seed: one DIRECT physics client per world."""

from __future__ import annotations

import math
from collections.abc import Iterable
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

import numpy as np
import pybullet as p

from domain import frames
from domain.geometry import Pose
from domain.iso_hex import hex_size
from domain.robot_backend import FastenerPrior
from domain.tool_rack import TOOL_RACK
from sim.gripper import Gripper
from sim.nut_runner import NutRunner
from sim.pack import apply_friction, build_obstacle, build_static
from sim.physics import PhysicsClient
from sim.scenario import Scenario
from sim.shape_cache import ShapeCache
from sim.thread_model import LINKS, ThreadedFastener

if TYPE_CHECKING:
    from sim.backend import PyBulletBackend

SETTLE_SECONDS = 0.05
# m between two fasteners' frames within which their collisions are filtered (their bounding boxes,
# an M24's head 42 mm across corners plus bullet's margins, overlap only nearer than this)
SEPARATE_WITHIN = 0.1


@dataclass(frozen=True)
class Streams:
    """Independent seeded generators, one per random source."""

    layout: np.random.Generator
    priors: np.random.Generator
    wrist: np.random.Generator
    camera: np.random.Generator
    spindle: np.random.Generator

    @classmethod
    def from_seed(cls, seed: int) -> Streams:
        """Spawn the generators from one seed."""
        return cls(*(np.random.default_rng(s) for s in np.random.SeedSequence(seed).spawn(5)))

    def all(self) -> tuple[np.random.Generator, ...]:
        """Every generator, in a fixed order."""
        return (self.layout, self.priors, self.wrist, self.camera, self.spindle)


@dataclass
class World:
    """Everything built in one physics client."""

    client: Any
    scenario: Scenario
    seed: int
    streams: Streams
    shapes: ShapeCache
    tray: int
    covers: dict[str, int]
    fasteners: dict[str, ThreadedFastener]
    obstacles: dict[str, int]
    runners: dict[str, NutRunner]  # the nut-runner's sockets, by size
    gripper: Gripper
    priors: tuple[FastenerPrior, ...]
    # every spindle tool of the rack (the nut-runner's ``runners`` too), by tool, then socket size
    rack: dict[str, dict[str, NutRunner]] = field(default_factory=dict)
    separated: int = 0  # pairs of fasteners whose collisions are filtered (separate_fasteners)

    def tool_bodies(self) -> tuple[NutRunner | Gripper, ...]:
        """Every tool body: the nut-runner's sockets, the gripper, the other tools' sockets."""
        others = [r for name, sockets in self.rack.items() if name != "nut-runner" for r in sockets.values()]
        return (*self.runners.values(), self.gripper, *others)


def separate_fasteners(client: Any, fasteners: Iterable[ThreadedFastener]) -> int:
    """Filter the collisions between fasteners within :data:`SEPARATE_WITHIN` of each other; return the pairs.

    Two fasteners on their studs never touch (a generated pack keeps 2.5 head diameters between
    centres; a nut that leaves its stud is carried with its collisions off). But bullet unites into
    one simulation island every pair whose bounding boxes overlap, contact or not: in a dense pack
    the heads' boxes chain the whole pack together, so waking the one head the tool works on woke
    all of them (58 heads stepped at 0.9 ms instead of 0.05 ms). A filtered pair never enters the
    broadphase's pair cache, so it unites nothing.
    """
    bodies = [(f.body, f.frame[0]) for f in fasteners if f.body >= 0]
    pairs = 0
    for k, (a, at) in enumerate(bodies):
        for b, bt in bodies[k + 1:]:
            if math.dist(at, bt) >= SEPARATE_WITHIN:
                continue
            for link_a in LINKS:
                for link_b in LINKS:
                    client.setCollisionFilterPair(a, b, link_a, link_b, 0)
            pairs += 1
    return pairs


def park_pose(index: int) -> frames.Transform:
    """Where an unmounted tool waits, far from the pack."""
    return ((3.0 + 0.3 * index, 3.0, 1.0), frames.IDENTITY)


def build_world(scenario: Scenario, seed: int | None = None) -> World:
    """Create the client, pack, fasteners, obstacles and tools; settle the obstacles."""
    seed = scenario.seed if seed is None else seed
    streams = Streams.from_seed(seed)
    client = PhysicsClient()
    client.setGravity(0, 0, -9.81)
    client.setPhysicsEngineParameter(fixedTimeStep=scenario.physics.time_step,
                                     numSolverIterations=scenario.physics.solver_iterations,
                                     deterministicOverlappingPairs=1)
    shapes = ShapeCache(client)
    tray, covers = build_static(client, shapes, scenario)
    fasteners: dict[str, ThreadedFastener] = {}
    for spec in scenario.fasteners:
        yaw = float(streams.layout.uniform(0, math.pi / 3))
        if spec.yaw_deg is not None:
            yaw = math.radians(spec.yaw_deg)
        fastener = ThreadedFastener(client, shapes, spec, scenario.cover(spec.cover), yaw)
        fasteners[spec.id] = fastener
        if fastener.body >= 0:
            for plate in (*covers.values(), tray):
                client.setCollisionFilterPair(fastener.body, plate, 1, -1, 0)
    separated = separate_fasteners(client, fasteners.values())
    obstacles = {
        o.id: build_obstacle(client, shapes, o, [fasteners[h] for h in o.heads]) for o in scenario.obstacles
    }
    apply_friction(client, scenario.friction, covers.values(), fasteners.values(), obstacles.values())
    home = (scenario.tool.start_position, frames.IDENTITY)
    sizes = sorted({f.size for f in scenario.fasteners}, key=lambda s: hex_size(s).s) or ["M10"]
    kind = scenario.carrier
    runners = {size: NutRunner(client, shapes, hex_size(size), scenario.tool, home, kind) for size in sizes}
    gripper = Gripper(client, shapes, home, kind)
    rack = {"nut-runner": runners}
    for name, tool in TOOL_RACK.items():
        if tool.spindle and name != "nut-runner":
            fitting = {f.size for f in scenario.fasteners if f.kind in tool.kinds and f.size in tool.sizes}
            if not fitting and scenario.tool.start == name:
                fitting = {tool.sizes[0]}
            rack[name] = {size: NutRunner(client, shapes, hex_size(size), scenario.tool, home, kind, tool)
                          for size in sorted(fitting, key=lambda s: hex_size(s).s)}
    world = World(client, scenario, seed, streams, shapes, tray, covers, fasteners, obstacles, runners,
                  gripper, _priors(scenario, fasteners, streams.priors), rack, separated)
    for i, tool_body in enumerate(world.tool_bodies()):
        tool_body.carrier.park(park_pose(i))
    start = scenario.tool.start
    first = gripper.carrier if start == "gripper" else next(iter(rack[start].values())).carrier
    first.teleport(home)
    for _ in range(round(SETTLE_SECONDS / scenario.physics.time_step)) if obstacles else ():
        client.stepSimulation()
    for body in obstacles.values():  # resting contacts cost half a step; contact with the tool wakes them
        client.changeDynamics(body, -1, activationState=p.ACTIVATION_STATE_ENABLE_SLEEPING)
        client.changeDynamics(body, -1, activationState=p.ACTIVATION_STATE_SLEEP)
    return world


def _priors(scenario: Scenario, fasteners: dict[str, ThreadedFastener],
            rng: np.random.Generator) -> tuple[FastenerPrior, ...]:
    """Draw the drawing: nominal head pose = true pose + a seeded in-plane offset, cover orientation."""
    std = scenario.noise.prior_offset_mm * 1e-3
    out = []
    for spec in scenario.fasteners:
        f = fasteners[spec.id]
        u, v, n = frames.cover_axes(scenario.cover(spec.cover).normal)
        du, dv = rng.normal(0.0, std, 2)
        top = frames.compose(f.frame, ((0.0, 0.0, f.height), frames.IDENTITY))[0]
        pos = tuple(t + du * a + dv * b for t, a, b in zip(top, u, v, strict=True))
        del n
        orn = frames.cover_quat(scenario.cover(spec.cover).normal)
        out.append(FastenerPrior(spec.id, spec.kind, spec.size, Pose((pos[0], pos[1], pos[2]), orn),
                                 spec.nominal_breakaway(), spec.pitch_mm))
    return tuple(out)


def build_backend(scenario: Scenario, seed: int | None = None, *, guarded: bool = True) -> PyBulletBackend:
    """Build the world of ``scenario`` with ``seed`` (default: the scenario's) behind both protocols.

    ``guarded=False`` leaves out the controller's protective monitor and force-limited drives
    (docs/safety.md): the baseline ``bench safety`` compares against, never a cell to run.
    """
    from sim.backend import PyBulletBackend

    return PyBulletBackend(build_world(scenario, seed), guarded=guarded)
