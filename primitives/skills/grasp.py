"""grasp: close the gripper fingers on two parallel flats of an explored nut (tactile paper, Algorithm 2)."""

from __future__ import annotations

import math

import numpy as np

from domain.frames import rotation_matrix
from domain.iso_hex import hex_size
from domain.outcome import Outcome, OutcomeStatus
from domain.robot_backend import ToolName
from primitives.motion.approach import coaxial
from primitives.motion.transit import transit
from primitives.primitive import Context, Primitive

OPEN_MARGIN = 0.012  # m beyond the width across flats


class Grasp(Primitive):
    """Orient the fingers normal to two flats, come down open and close with the grip force."""

    name = "grasp"
    tool = ToolName.GRIPPER

    def _run(self, ctx: Context) -> Outcome:
        reading = ctx.reading(ctx.args[0])
        if reading.pose is None:
            return Outcome(OutcomeStatus.FAILED, reason=f"{reading.fastener_id} is not located")
        dims = hex_size(reading.size)
        top = np.asarray(reading.pose.position, dtype=np.float64)
        normal = rotation_matrix(reading.pose.orientation)[:, 2]
        side_yaw = ctx.memory.of(reading.fastener_id).yaw or 0.0
        yaw = side_yaw + math.pi / 2  # the fingers close along tool x, normal to a pair of flats
        ctx.guard.grip(dims.s + OPEN_MARGIN, ctx.config.grip_force)
        transit(ctx.guard, coaxial(top, normal, yaw, 0.01), approach=0.03)
        ctx.backend.wait(0.15)
        ctx.guard.move(coaxial(top, normal, yaw, -0.5 * dims.m), speed=0.02)
        ctx.guard.grip(0.0, ctx.config.grip_force)
        ctx.backend.wait(0.3)
        state = ctx.backend.gripper()
        ctx.recorder.sample(grip_width=state.width, grip_force=state.force)
        error = abs(state.width - dims.s)
        prob = float(np.clip(1.0 - error / 0.003, 0.02, 0.98))
        updated = reading.updated(grasp_prob=prob)
        reason = (
            f"fingers {state.width * 1000:.1f} mm apart on {dims.s * 1000:.0f} mm flats, {state.force:.0f} N"
        )
        return Outcome(OutcomeStatus.SUCCEEDED, reason=reason, readings=(updated,))
