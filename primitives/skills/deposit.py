"""deposit: drop the fastener the tool holds into the parts bin; the bin sensor decides ``removed``."""

from __future__ import annotations

from domain.observation import Fault
from domain.outcome import Outcome, OutcomeStatus
from domain.tool_rack import is_spindle
from primitives.primitive import Context, Primitive


class Deposit(Primitive):
    """Carry the loose fastener to the bin and release it; in_bin is what the bin saw."""

    name = "deposit"

    def _run(self, ctx: Context) -> Outcome:
        reading = ctx.reading(ctx.args[0])
        if is_spindle(ctx.backend.mounted_tool()):
            ctx.guard.spindle(0.0, ctx.tool_torque())
        arrived = ctx.backend.deposit()
        ctx.sample_forces()
        cleared = reading.updated(
            in_bin=arrived, contact_evidence=None, sleeve_force=0.0, aim_error_mm=None, grasp_prob=None
        )
        if not arrived:
            # the part is not where the tool is: a person has to find it, it is never counted removed
            lost = cleared.updated(
                fault=Fault.UNREACHABLE, fault_reason="deposit: the bin saw no part arrive"
            )
            return Outcome(OutcomeStatus.FAILED, reason=lost.fault_reason, readings=(lost,))
        return Outcome(OutcomeStatus.SUCCEEDED, readings=(cleared,))
