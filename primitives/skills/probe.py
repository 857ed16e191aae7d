"""probe: the active ±x/±y exploration that decides an unknown contact state (neurosymbolic §III.C)."""

from __future__ import annotations

from domain.outcome import Outcome, OutcomeStatus
from domain.robot_backend import ToolName
from primitives.contact.sleeve_contact import active_probe, contact_reading, geometry, probe_summary
from primitives.primitive import Context, Primitive


class Probe(Primitive):
    """Two adjacent moves in both directions of each horizontal axis; probabilities over the states."""

    name = "probe"
    tool = ToolName.NUT_RUNNER

    def _run(self, ctx: Context) -> Outcome:
        reading = ctx.reading(ctx.args[0])
        if reading.pose is None:
            return Outcome(OutcomeStatus.FAILED, reason=f"{reading.fastener_id} is not located")
        evidence = active_probe(ctx, geometry(ctx, reading))
        reason = probe_summary(evidence)
        return Outcome(
            OutcomeStatus.SUCCEEDED, reason=reason, readings=(contact_reading(reading, ctx, evidence),)
        )
