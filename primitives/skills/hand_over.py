"""hand-over: leave a fastener to a person, with the reason sensing gave."""

from __future__ import annotations

from domain.outcome import Outcome, OutcomeStatus
from primitives.primitive import Context, Primitive


class HandOver(Primitive):
    """Mark the fastener handed over; its fault and reason stay in the reading for the trace."""

    name = "hand-over"

    def _run(self, ctx: Context) -> Outcome:
        reading = ctx.reading(ctx.args[0])
        reason = reading.fault_reason or (reading.fault.value if reading.fault else "needs a person")
        return Outcome(
            OutcomeStatus.SUCCEEDED,
            reason=f"handed over: {reason}",
            readings=(reading.updated(handed_over=True),),
        )
