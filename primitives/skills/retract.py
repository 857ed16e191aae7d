"""retract: back the tool off a fastener that needs a person, leaving it as it is."""

from __future__ import annotations

from domain.outcome import Outcome, OutcomeStatus
from domain.tool_rack import is_spindle
from primitives.motion.transit import back_off
from primitives.primitive import Context, Primitive

CLEARANCE = 0.06  # m, backed off along the tool axis


class Retract(Primitive):
    """Stop the spindle, open the gripper and back off along the tool axis."""

    name = "retract"

    def _run(self, ctx: Context) -> Outcome:
        reading = ctx.reading(ctx.args[0])
        backend = ctx.backend
        if is_spindle(backend.mounted_tool()):
            ctx.guard.spindle(0.0, ctx.tool_torque())
        else:
            ctx.guard.grip(ctx.config.gripper_open, ctx.config.grip_force)
        back_off(ctx.guard, CLEARANCE)
        cleared = reading.updated(
            contact_evidence=None, sleeve_force=0.0, aim_error_mm=None, grasp_prob=None, force_estimate=None
        )
        return Outcome(OutcomeStatus.SUCCEEDED, readings=(cleared,))
