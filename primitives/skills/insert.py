"""insert: descend onto the screw with force feedback and decide the contact state (eq. 7).

From s_0 = init the sleeve comes down turning slowly in small steps until the
sleeve force reaches F*; the force window gives C_c (eq. 8) and C_s (eq. 9),
and the active ±x/±y probe gives the evidence whose probabilities over
success / part / lost ground clamped, part-clamped and lost.
"""

from __future__ import annotations

from domain.errors import ProtectiveStopError
from domain.evidence import ApproachEvidence, ContactEvidence
from domain.observation import ContactState, FastenerReading
from domain.outcome import Outcome, OutcomeStatus
from domain.robot_backend import ToolName
from primitives.contact.contact_model import after_insert
from primitives.contact.sleeve_contact import (
    Geometry,
    active_probe,
    contact_reading,
    descend,
    geometry,
    probe_summary,
    sample_window,
)
from primitives.primitive import Context, Primitive

# m: a rim that came to rest this far above the located head top stood on something lying over the
# head (a part-clamp's rim rests on the top itself, within the located height's ~1 mm)
OVER_HEAD = 0.002


class Insert(Primitive):
    """Force-guided insertion of the socket over the screw head."""

    name = "insert"
    tool = ToolName.NUT_RUNNER

    def _run(self, ctx: Context) -> Outcome:
        reading = ctx.reading(ctx.args[0])
        if reading.pose is None:
            return Outcome(OutcomeStatus.FAILED, reason=f"{reading.fastener_id} is not located")
        geo = geometry(ctx, reading)
        return insert_at(ctx, reading, geo, geo.head_top)


def insert_at(ctx: Context, reading: FastenerReading, geo: Geometry, centre: object) -> Outcome:
    """Descend over ``centre``, classify with eq. 7 and the active probe; return the outcome."""
    import numpy as np

    ctx.memory.of(reading.fastener_id).inserts += 1
    try:
        force = descend(ctx, geo, np.asarray(centre, dtype=np.float64))
        return _classified(ctx, reading, geo, force)
    except ProtectiveStopError:  # the retry turns the socket gently (sleeve_contact.GENTLE_TORQUE)
        ctx.memory.of(reading.fastener_id).insert_stops += 1
        raise


def _classified(ctx: Context, reading: FastenerReading, geo: Geometry, force: float | None) -> Outcome:
    """Classify the contact the descent came to (eq. 7 and the active probe); return the outcome."""
    if force is None:
        missed = reading.updated(sleeve_force=ctx.backend.sleeve_force(), contact_evidence=None)
        return Outcome(
            OutcomeStatus.FAILED, reason="no contact within the sleeve's reach", readings=(missed,)
        )
    window = sample_window(ctx, ctx.config.contact.window)
    state = after_insert(window.c_c, window.c_s, ctx.config.contact, len(window.fz))
    evidence = active_probe(ctx, geo, window)
    ctx.recorder.sample(c_c=window.c_c, c_s=window.c_s, rim_offset_mm=evidence.rim_offset * 1000)
    reason = f"eq. 7: {state}; {probe_summary(evidence)}; C_c={window.c_c:.1f} C_s={window.c_s:.1f}"
    if state is ContactState.INIT and window.mean_fz < 1.0:
        reason += "; force fell off during the window"
    measured = contact_reading(reading, ctx, evidence).updated(approach_evidence=approach(reading, evidence))
    if evidence.rim_offset < OVER_HEAD:
        return Outcome(OutcomeStatus.SUCCEEDED, reason=reason, readings=(measured,))
    # the rim stood on something over the head: name it, as locate names what its crop suspects,
    # so that obstructs can be grounded of it and a push planned (the grounding decides)
    obstacle = f"obstacle-{reading.fastener_id}"
    ctx.memory.obstacles[obstacle] = reading.fastener_id
    named = measured.updated(obstacle_probs={**measured.obstacle_probs, obstacle: 0.97})
    reason += f"; the rim stopped {evidence.rim_offset * 1000:.1f} mm above the located head top"
    seen = tuple(sorted(ctx.memory.obstacles))
    return Outcome(OutcomeStatus.SUCCEEDED, reason=reason, readings=(named,), obstacles=seen)


def approach(reading: FastenerReading, evidence: ContactEvidence) -> ApproachEvidence:
    """Return what the guarded descent told of the space over the head (target-clear by touch)."""
    std = (reading.pose_std_mm or 0.0) / 1000.0
    return ApproachEvidence(evidence.rim_offset, std, evidence.protrusion)
