"""deposit: drop the fastener the tool holds into the parts bin; the bin sensor decides ``removed``."""

from __future__ import annotations

from primitives.backend import ToolName
from primitives.outcome import Outcome, OutcomeStatus
from primitives.primitive import Context, Primitive


class Deposit(Primitive):
    """Carry the loose fastener to the bin and release it; in_bin is what the bin saw."""

    name = "deposit"

    def _run(self, ctx: Context) -> Outcome:
        reading = ctx.reading(ctx.args[0])
        if ctx.backend.mounted_tool() is ToolName.NUT_RUNNER:
            ctx.guard.spindle(0.0, ctx.config.limits.tool_torque)
        arrived = ctx.backend.deposit()
        ctx.sample_forces()
        cleared = reading.updated(
            in_bin=arrived, contact_probs={}, sleeve_force=0.0, aim_error_mm=None, grasp_prob=None
        )
        if not arrived:
            return Outcome(OutcomeStatus.FAILED, reason="the bin saw no part arrive", readings=(cleared,))
        return Outcome(OutcomeStatus.SUCCEEDED, readings=(cleared,))
