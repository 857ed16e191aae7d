"""change-tool: mount the other end effector on the flange."""

from __future__ import annotations

from typing import ClassVar

from domain.outcome import Outcome, OutcomeStatus
from domain.robot_backend import ToolName
from primitives.primitive import Context, Primitive


class ChangeTool(Primitive):
    """Swap end effectors at the tool changer (args: from, to)."""

    name = "change-tool"
    arity: ClassVar[int] = 2

    def _run(self, ctx: Context) -> Outcome:
        current, wanted = ToolName(ctx.args[0]), ToolName(ctx.args[1])
        if ctx.backend.mounted_tool() is not current:
            return Outcome(OutcomeStatus.FAILED, reason=f"{current} is not mounted")
        ctx.backend.change_tool(wanted)
        mounted = ctx.backend.mounted_tool()
        if mounted is not wanted:
            return Outcome(
                OutcomeStatus.FAILED, reason=f"tool changer reports {mounted} after changing to {wanted}"
            )
        return Outcome(OutcomeStatus.SUCCEEDED)
