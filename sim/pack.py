"""The static pack (tray, covers, parts bin) and the pushable obstacles lying over fasteners."""

from __future__ import annotations

import math
from collections.abc import Iterable, Sequence
from typing import Any

from domain import frames
from sim.scenario import Friction, ObstacleSpec, Scenario
from sim.shape_cache import ShapeCache
from sim.thread_model import PRISMATIC, REVOLUTE, ThreadedFastener

TRAY_COLOR = (0.3, 0.3, 0.32, 1.0)
FOAM_COLOR = (0.95, 0.8, 0.2, 1.0)
CABLE_COLOR = (0.9, 0.35, 0.1, 1.0)
BIN_COLOR = (0.2, 0.6, 0.3, 1.0)
COVER_FRICTION = 0.5  # pybullet's default lateral friction: the plates are created without one
OBSTACLE_FRICTION = 0.6


def build_static(client: Any, shapes: ShapeCache, scenario: Scenario) -> tuple[int, dict[str, int]]:
    """Create the fixed tray and cover plates; return the tray id and cover ids by name."""
    tray = scenario.tray
    half = (tray.size[0] / 2, tray.size[1] / 2, tray.height / 2)
    tray_id = int(client.createMultiBody(
        baseMass=0.0, baseCollisionShapeIndex=shapes.box_collision(half),
        baseVisualShapeIndex=shapes.box_visual(half, TRAY_COLOR),
        basePosition=(tray.center[0], tray.center[1], tray.height / 2)))
    covers: dict[str, int] = {}
    for cover in scenario.covers:
        ch = (cover.size[0] / 2, cover.size[1] / 2, cover.thickness / 2)
        n = frames.cover_axes(cover.normal)[2]
        center = tuple(c - k * cover.thickness / 2 for c, k in zip(cover.center, n, strict=True))
        covers[cover.id] = int(client.createMultiBody(
            baseMass=0.0, baseCollisionShapeIndex=shapes.box_collision(ch),
            baseVisualShapeIndex=shapes.box_visual(ch, cover.color), basePosition=center,
            baseOrientation=frames.cover_quat(cover.normal)))
    bin_half = (0.06, 0.06, 0.03)
    client.createMultiBody(baseMass=0.0, baseCollisionShapeIndex=-1,
                           baseVisualShapeIndex=shapes.box_visual(bin_half, BIN_COLOR),
                           basePosition=scenario.bin_position)
    return tray_id, covers


def build_obstacle(
    client: Any, shapes: ShapeCache, spec: ObstacleSpec, under: Sequence[ThreadedFastener]
) -> int:
    """Create a pushable foam block or cable resting on the heads of ``under`` (at their mean)."""
    tops = [f.head_pose()[0] if f.body >= 0 else f.frame[0] for f in under]
    hx, hy = (sum(t[k] for t in tops) / len(tops) for k in (0, 1))
    hz = max(t[2] for t in tops)
    if spec.yaw_deg is not None:
        angle = math.radians(spec.yaw_deg)
    elif spec.kind == "cable" and len(tops) > 1:  # along the line through the first and last head
        angle = math.atan2(tops[-1][1] - tops[0][1], tops[-1][0] - tops[0][0])
    else:
        angle = 0.0
    yaw = frames.quat_axis_angle((0.0, 0.0, 1.0), angle)
    if spec.kind == "foam":
        half = (spec.size[0] / 2, spec.size[1] / 2, spec.size[2] / 2)
        collision, visual, lift = shapes.box_collision(half), shapes.box_visual(half, FOAM_COLOR), half[2]
    else:
        length, radius = spec.size[0], spec.size[1]
        collision = shapes.capsule_collision(radius, length, axis="x")
        visual, lift = shapes.capsule_visual(radius, length, CABLE_COLOR, axis="x"), radius
    body = int(client.createMultiBody(
        baseMass=spec.mass, baseCollisionShapeIndex=collision, baseVisualShapeIndex=visual,
        basePosition=(hx + spec.offset[0], hy + spec.offset[1], hz + lift + 0.0005), baseOrientation=yaw))
    client.changeDynamics(body, -1, lateralFriction=OBSTACLE_FRICTION, rollingFriction=0.001,
                          spinningFriction=0.001)
    return body


def apply_friction(client: Any, friction: Friction, covers: Iterable[int],
                   fasteners: Iterable[ThreadedFastener], obstacles: Iterable[int]) -> None:
    """Give the covers, heads and obstacles the lateral friction a scenario states (only those it does)."""
    if friction.covers is not None:
        for body in covers:
            client.changeDynamics(body, -1, lateralFriction=friction.covers)
    if friction.heads is not None:
        for fastener in fasteners:
            for link in (PRISMATIC, REVOLUTE) if fastener.body >= 0 else ():
                client.changeDynamics(fastener.body, link, lateralFriction=friction.heads)
    if friction.obstacles is not None:
        for body in obstacles:
            client.changeDynamics(body, -1, lateralFriction=friction.obstacles)
