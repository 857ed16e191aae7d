"""explore: tactile exploration of a nut with the closed gripper fingers (tactile paper, Algorithm 1).

The closed fingers come down beside the nut and move towards its located
centre from twelve directions, stopping on contact (the force guard plays the
role of τ > τ_max); each stop is a point of P. The Pratt circle fit gives the
centre and the scaled ICP on the hypotrochoid hexagon the orientation
(Algorithm 2, steps 1–4). The spread of the fit grounds explored.
"""

from __future__ import annotations

import math

import numpy as np

from domain.frames import frame_from_normal, pose_at, rotation_matrix
from domain.iso_hex import hex_size
from domain.outcome import Outcome, OutcomeStatus
from domain.robot_backend import ToolName
from primitives.motion.approach import coaxial
from primitives.motion.transit import transit
from primitives.perception.hex_pose import wrap_periodic
from primitives.perception.nut_contour import hypotrochoid, pratt_circle, scaled_icp
from primitives.primitive import Context, Primitive

FINGER_RADIUS = 0.005
DIRECTIONS = 12
CONTACT_N = 4.0


class Explore(Primitive):
    """Probe the nut's flanks with the closed fingers and fit its contour."""

    name = "explore"
    tool = ToolName.GRIPPER

    def _run(self, ctx: Context) -> Outcome:
        reading = ctx.reading(ctx.args[0])
        if reading.pose is None:
            return Outcome(OutcomeStatus.FAILED, reason=f"{reading.fastener_id} is not located")
        dims = hex_size(reading.size)
        top = np.asarray(reading.pose.position, dtype=np.float64)
        normal = rotation_matrix(reading.pose.orientation)[:, 2]
        base = frame_from_normal(normal)
        ctx.guard.grip(0.0, ctx.config.grip_force)
        ctx.backend.wait(0.2)
        depth = 0.5 * dims.m
        reach = dims.corner_radius + 2 * FINGER_RADIUS + 0.006
        points = []
        for k in range(DIRECTIONS):
            angle = 2 * math.pi * k / DIRECTIONS
            out = math.cos(angle) * base[:, 0] + math.sin(angle) * base[:, 1]
            # approach along the finger pair's narrow side: the probing direction is the tool's y axis
            yaw = angle - math.pi / 2
            transit(ctx.guard, coaxial(top + reach * out, normal, yaw, 0.01), approach=0.03)
            ctx.guard.move(coaxial(top + reach * out, normal, yaw, -depth), speed=0.03)
            result, _ = ctx.guard.touch(coaxial(top, normal, yaw, -depth), CONTACT_N, speed=0.01)
            ctx.sample_forces()
            if result.stopped_by_force:
                p = np.asarray(result.pose.position) - top
                points.append([float(p @ base[:, 0]), float(p @ base[:, 1])])
            ctx.guard.move(coaxial(top + reach * out, normal, yaw, -depth), speed=0.03, force_limit=1e4)
            ctx.guard.move(coaxial(top + reach * out, normal, yaw, 0.01), speed=0.05, force_limit=1e4)
        if len(points) < 6:
            return Outcome(OutcomeStatus.FAILED, reason=f"only {len(points)} contacts with the nut")
        data = np.asarray(points)
        centre, _ = pratt_circle(data)
        angle, _, _ = scaled_icp(data - centre, hypotrochoid(72))
        # the hypotrochoid's lobes are the corners; a side direction is 90° from a corner (mod 60°)
        yaw = wrap_periodic(angle + math.pi / 2)
        residual = np.abs(
            np.linalg.norm(data - centre, axis=1) - np.median(np.linalg.norm(data - centre, axis=1))
        )
        std_mm = float(
            np.std(data - centre, axis=0).mean() * 0 + np.median(residual) * 1000 / math.sqrt(len(data))
        )
        world = top + centre[0] * base[:, 0] + centre[1] * base[:, 1]
        ctx.memory.of(reading.fastener_id).yaw = yaw
        pose = pose_at(world, frame_from_normal(normal, yaw))
        updated = reading.updated(pose=pose, explored_std_mm=std_mm)
        shift = float(np.linalg.norm(centre)) * 1000
        return Outcome(
            OutcomeStatus.SUCCEEDED,
            reason=f"{len(points)} contacts; centre moved {shift:.1f} mm; σ={std_mm:.2f} mm",
            readings=(updated,),
        )
