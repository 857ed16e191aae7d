"""Collision and visual shapes of one physics client, built once per size and reused."""

from __future__ import annotations

import math
from typing import Any

import pybullet as p

from domain.iso_hex import HexSize

#: Bullet keeps a 1 mm margin around convex hulls; hulls are shrunk by it so contact is at the true surface.
HULL_MARGIN = 0.001
#: Socket rib (capsule) radius and the head–rib clearance, in metres.
RIB_RADIUS = 0.0006
SOCKET_CLEARANCE = 0.0002

Color = tuple[float, float, float, float]


def hex_vertices(apothem: float, z0: float, z1: float) -> list[list[float]]:
    """Vertices of a hexagonal prism with corners at 30° + k·60° (flats face ±x)."""
    radius = apothem / math.cos(math.pi / 6.0)
    ring = [(radius * math.cos(math.radians(30 + 60 * i)), radius * math.sin(math.radians(30 + 60 * i)))
            for i in range(6)]
    return [[x, y, z] for z in (z0, z1) for x, y in ring]


def hex_indices() -> list[int]:
    """Triangles of the prism from :func:`hex_vertices` (outward winding)."""
    tris: list[int] = []
    for i in range(1, 5):
        tris += [0, i + 1, i]  # bottom
        tris += [6, 6 + i, 6 + i + 1]  # top
    for i in range(6):
        j = (i + 1) % 6
        tris += [i, j, 6 + j, i, 6 + j, 6 + i]
    return tris


class ShapeCache:
    """Creates pybullet shapes on one client and returns the cached id for a repeated key."""

    def __init__(self, client: Any) -> None:
        self._p = client
        self._ids: dict[tuple[object, ...], int] = {}

    def _get(self, key: tuple[object, ...], make: Any) -> int:
        if key not in self._ids:
            self._ids[key] = int(make())
        return self._ids[key]

    def hex_collision(self, size: HexSize, height: float) -> int:
        """Convex hull of a hex head or nut of ``height``, bottom at z=0, shrunk by the hull margin."""
        verts = hex_vertices(size.apothem - HULL_MARGIN, HULL_MARGIN, height - HULL_MARGIN)
        return self._get(("hexc", size.name, height),
                         lambda: self._p.createCollisionShape(p.GEOM_MESH, vertices=verts))

    def hex_visual(self, size: HexSize, height: float, color: Color) -> int:
        """Return a rendered hex prism (20 triangles; cheap for the tiny renderer)."""
        verts = hex_vertices(size.apothem, 0.0, height)
        return self._get(("hexv", size.name, height, color), lambda: self._p.createVisualShape(
            p.GEOM_MESH, vertices=verts, indices=hex_indices(), rgbaColor=list(color)))

    def box_collision(self, half: tuple[float, float, float]) -> int:
        """Box collision shape with half extents ``half``."""
        return self._get(("boxc", half), lambda: self._p.createCollisionShape(p.GEOM_BOX, halfExtents=half))

    def box_visual(self, half: tuple[float, float, float], color: Color) -> int:
        """Box visual shape."""
        return self._get(("boxv", half, color), lambda: self._p.createVisualShape(
            p.GEOM_BOX, halfExtents=half, rgbaColor=list(color)))

    def cylinder_visual(self, radius: float, length: float, color: Color, z: float = 0.0) -> int:
        """Cylinder visual along z centred at height ``z``."""
        return self._get(("cylv", radius, length, color, z), lambda: self._p.createVisualShape(
            p.GEOM_CYLINDER, radius=radius, length=length, rgbaColor=list(color),
            visualFramePosition=[0, 0, z]))

    def capsule_collision(self, radius: float, length: float, axis: str = "z") -> int:
        """Capsule of total length ``length`` along ``axis``."""
        orn = {"z": (0, 0, 0, 1), "x": (0, math.sqrt(0.5), 0, math.sqrt(0.5))}[axis]
        return self._get(("capc", radius, length, axis), lambda: self._p.createCollisionShape(
            p.GEOM_CAPSULE, radius=radius, height=max(length - 2 * radius, 1e-4),
            collisionFrameOrientation=orn))

    def capsule_visual(self, radius: float, length: float, color: Color, axis: str = "z") -> int:
        """Capsule visual matching :meth:`capsule_collision`."""
        orn = {"z": (0, 0, 0, 1), "x": (0, math.sqrt(0.5), 0, math.sqrt(0.5))}[axis]
        return self._get(("capv", radius, length, color, axis), lambda: self._p.createVisualShape(
            p.GEOM_CAPSULE, radius=radius, length=max(length - 2 * radius, 1e-4), rgbaColor=list(color),
            visualFrameOrientation=orn))

    def socket_collision(self, size: HexSize, depth: float) -> int:
        """12-point socket: 12 capsule ribs on the double-hex profile plus an end plate at ``depth``.

        Ribs sit at 15° + k·30° so the head enters every 30° with about ±5° play; a corner
        pointing at a rib cannot enter and the socket rests on the head (the 'part' contact).
        """
        ring = (size.apothem + RIB_RADIUS + SOCKET_CLEARANCE) / math.cos(math.radians(15))
        outer = ring + 3 * RIB_RADIUS
        types = [p.GEOM_CAPSULE] * 12 + [p.GEOM_CYLINDER]
        radii = [RIB_RADIUS] * 12 + [outer]
        lengths = [depth - 2 * RIB_RADIUS] * 12 + [0.003]
        positions = [[ring * math.cos(math.radians(15 + 30 * i)), ring * math.sin(math.radians(15 + 30 * i)),
                      depth / 2] for i in range(12)] + [[0.0, 0.0, depth + 0.0015]]
        return self._get(("socket", size.name, depth), lambda: self._p.createCollisionShapeArray(
            shapeTypes=types, radii=radii, lengths=lengths, collisionFramePositions=positions))
