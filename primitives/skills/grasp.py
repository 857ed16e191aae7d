"""grasp: close the gripper fingers on two parallel flats of an explored nut (tactile paper, Algorithm 2).

Of the nut's three pairs of flats the fingers take the one whose open fingers
keep farthest from the neighbouring fasteners and from where fingers met
something that is not the nut before (they come down 3 mm beside each flat, so
the three pairs are equally good on a lone nut). The descent is force-guarded:
fingers that come down on something stop there, and the grasp fails instead of
pressing on; it remembers both finger places, so the next grasp takes other flats.
Fingers that stop again on other flats met something lying beside the nut all
round (a cable against its side): the grasp then says so as touch evidence
(``ApproachEvidence.fingers``, read by ``predicates.cross_validation.TouchRule``)
and names it ``obstacle-<nut>``, so that target-clear is known false for the
fingers and a push is planned, as the socket's descent names what it stood on.
"""

from __future__ import annotations

import math

import numpy as np

from domain.evidence import ApproachEvidence
from domain.frames import frame_from_normal, rotation_matrix
from domain.iso_hex import hex_size
from domain.observation import FastenerReading
from domain.outcome import Outcome, OutcomeStatus
from domain.robot_backend import ToolName
from primitives.motion.approach import coaxial
from primitives.motion.finger_settling import settle_fingers
from primitives.motion.transit import transit
from primitives.primitive import Context, Primitive
from primitives.skills.explore import (
    CONTACT_N,
    FINGER_RADIUS,
    Keepout,
    clearance,
    finger_blocks,
    keepouts,
    note_finger_block,
)

OPEN_MARGIN = 0.006  # m beyond the width across flats: 3 mm each side, over the corners at a 30° yaw error
WIDTH_TOLERANCE = 0.003  # m of finger opening off the flats at which the grasp is surely not on them


class Grasp(Primitive):
    """Orient the fingers normal to two flats, come down open and close with the nut's grip force."""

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
        base = frame_from_normal(normal)
        opening = dims.s + OPEN_MARGIN
        around = keepouts(ctx, reading, top, normal, base) + finger_blocks(ctx, reading, top, normal, base)
        yaw = closing_yaw(side_yaw, opening, around)  # the fingers close along tool x
        force = ctx.config.nut_grip_force(reading.size, reading.expected_torque)
        ctx.guard.grip(opening, force)
        transit(ctx.guard, coaxial(top, normal, yaw, 0.01), approach=0.03)
        settle_fingers(ctx, 0.15)
        down = ctx.guard.move(coaxial(top, normal, yaw, -0.5 * dims.m), speed=0.02, force_limit=CONTACT_N)
        if down.stopped_by_force:
            # either open finger may have met it: keep both places, the next grasp takes other flats
            reach = opening / 2 + FINGER_RADIUS
            closing = math.cos(yaw) * base[:, 0] + math.sin(yaw) * base[:, 1]
            for side in (reach, -reach):
                note_finger_block(ctx, reading.fastener_id, top + side * closing)
            ctx.guard.move(coaxial(top, normal, yaw, 0.01), speed=0.02, force_limit=1e4)
            return _blocked(ctx, reading, top, normal, down.pose.position, down.max_force)
        ctx.guard.grip(0.0, force)
        state = settle_fingers(ctx, 0.3)
        ctx.recorder.sample(grip_width=state.width, grip_force=state.force)
        error = abs(state.width - dims.s)
        prob = float(np.clip(1.0 - error / WIDTH_TOLERANCE, 0.02, 0.98))
        updated = reading.updated(grasp_prob=prob)
        reason = (
            f"fingers {state.width * 1000:.1f} mm apart on {dims.s * 1000:.0f} mm flats, {state.force:.0f} N"
        )
        return Outcome(OutcomeStatus.SUCCEEDED, reason=reason, readings=(updated,))


def _blocked(
    ctx: Context, reading: FastenerReading, top: np.ndarray, normal: np.ndarray,
    stop: tuple[float, float, float], peak: float,
) -> Outcome:
    """Fail the grasp whose open fingers stopped on something; the second time, say so by touch."""
    fid = reading.fastener_id
    notes = ctx.memory.of(fid)
    notes.grasp_stops += 1
    depth = 0.5 * hex_size(reading.size).m
    short = float((np.asarray(stop, dtype=np.float64) - top) @ normal) + depth  # m above the grasp depth
    why = f"the open fingers came down on something above {fid} ({peak:.0f} N, {short * 1000:.1f} mm short)"
    if notes.grasp_stops < 2:  # one pair of flats met it: the next grasp takes other flats
        return Outcome(OutcomeStatus.FAILED, reason=why)
    obstacle = f"obstacle-{fid}"
    ctx.memory.obstacles[obstacle] = fid
    protrusion = notes.protrusion or hex_size(reading.size).m
    felt = ApproachEvidence(short, (reading.pose_std_mm or 0.0) / 1000.0, protrusion, fingers=True)
    named = reading.updated(approach_evidence=felt, obstacle_probs={**reading.obstacle_probs, obstacle: 0.97})
    why += f"; other flats too: something lies beside {fid}"
    seen = tuple(sorted(ctx.memory.obstacles))
    return Outcome(OutcomeStatus.FAILED, reason=why, readings=(named,), obstacles=seen)


def closing_yaw(side_yaw: float, opening: float, around: list[Keepout]) -> float:
    """Return the tool yaw (fingers closing along tool x, normal to two flats) farthest from ``around``."""
    reach = opening / 2 + FINGER_RADIUS  # each open finger's centre from the nut's axis

    def margin(yaw: float) -> float:
        x = np.array([math.cos(yaw), math.sin(yaw)])
        fingers = (reach * x, -reach * x)
        return min((clearance((f, f), k) for f in fingers for k in around), default=math.inf)

    flats = [side_yaw + math.pi / 2 + k * math.pi / 3 for k in range(3)]
    return max(flats, key=margin)
