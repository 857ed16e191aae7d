"""createMultiBody link lists of a fixed-base tool body: carrier links first, then the tool's."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any


@dataclass
class ToolChain:
    """Link lists for ``createMultiBody``; ``tool_link`` is the tool frame, ``carrier_joints`` the servo."""

    masses: list[float]
    collisions: list[int]
    visuals: list[int]
    positions: list[list[float]]
    orientations: list[list[float]]
    inertial: list[list[float]]
    parents: list[int]
    types: list[int]
    axes: list[list[float]]
    tool_link: int
    carrier_joints: tuple[int, ...]
    inertias: list[list[float]] | None = None
    base_position: tuple[float, float, float] = (0.0, 0.0, 0.0)

    def add(self, mass: float, collision: int, joint: int, axis: list[float], *, parent: int | None = None,
            position: tuple[float, float, float] = (0.0, 0.0, 0.0),
            inertial: tuple[float, float, float] = (0.0, 0.0, 0.0)) -> int:
        """Append a tool link hanging from link ``parent`` (default: the tool frame); return its index."""
        self.masses.append(mass)
        self.collisions.append(collision)
        self.visuals.append(-1)
        self.positions.append(list(position))
        self.orientations.append([0.0, 0.0, 0.0, 1.0])
        self.inertial.append(list(inertial))
        self.parents.append((self.tool_link if parent is None else parent) + 1)
        self.types.append(joint)
        self.axes.append(axis)
        return len(self.masses) - 1

    def create(self, client: Any) -> int:
        """Create the fixed-base multibody."""
        n = len(self.masses)
        body = int(client.createMultiBody(
            baseMass=0.0, baseCollisionShapeIndex=-1, baseVisualShapeIndex=-1,
            basePosition=self.base_position,
            linkMasses=self.masses, linkCollisionShapeIndices=self.collisions,
            linkVisualShapeIndices=self.visuals, linkPositions=self.positions,
            linkOrientations=self.orientations, linkInertialFramePositions=self.inertial,
            linkInertialFrameOrientations=[[0, 0, 0, 1]] * n, linkParentIndices=self.parents,
            linkJointTypes=self.types, linkJointAxis=self.axes))
        for link, inertia in enumerate(self.inertias or ()):
            client.changeDynamics(body, link, localInertiaDiagonal=inertia)
        return body
