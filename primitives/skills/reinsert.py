"""re-insert: lift, move over the force-based estimate (eq. 12) and insert again with the probe."""

from __future__ import annotations

import numpy as np

from domain.outcome import Outcome, OutcomeStatus
from domain.robot_backend import ToolName
from primitives.contact.sleeve_contact import geometry, lift
from primitives.primitive import Context, Primitive
from primitives.skills.insert import insert_at


class ReInsert(Primitive):
    """Insert at the re-positioned estimate; the estimate is used up (repositioned becomes false)."""

    name = "re-insert"
    tool = ToolName.NUT_RUNNER

    def _run(self, ctx: Context) -> Outcome:
        reading = ctx.reading(ctx.args[0])
        estimate = reading.force_estimate
        if reading.pose is None or estimate is None:
            return Outcome(OutcomeStatus.FAILED, reason=f"{reading.fastener_id} has no force-based estimate")
        geo = geometry(ctx, reading)
        lift(ctx, geo, ctx.config.nut_runner.approach)
        centre = np.asarray(estimate.position, dtype=np.float64)
        outcome = insert_at(ctx, reading.updated(force_estimate=None), geo, centre)
        return outcome
