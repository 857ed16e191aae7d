"""Rotate–release unfastening of a grasped nut (tactile paper, Algorithm 2 steps 5–13).

Each stroke turns the grasped nut by θ = π/3 while the gripper retracts by P/6
(so a travelling nut is not pulled against its thread); still grasped, a small
lift with a low force guard checks whether the nut has left the stud (the
paper's constant +z force); then the fingers release and grasp again (the
paper also turns back by −θ, which the arm's wrist limits need and the stage
does not).

A stroke counts only when the nut turned with the fingers: the finger opening
is read half-way, where fingers sliding round a nut that stays put stand on
its corners (across corners e, not across flats s), and closed fingers holding
nothing fail the skill (grasp again). A stopped stroke is released before the
gripper goes back, so the nut is not turned back against its thread. A lift
counts as free only when it pulled the nut along, not when the fingers slid
up a nut still on its thread (the wrist then still feels the pull at the end
of the lift), and only once the strokes have travelled half the drawing's
engaged length (on slippery flats the fingers slide without pulling, so the
travel checks the lift); a nut the part-presence sensor feels in the fingers is free.

The thread's hand: the drawing gives none, so the right hand is tried first;
strokes that stall before the nut has turned at all are tried in the left
hand, as the screw path does (:func:`primitives.skills.unfasten.cooperated_motion`),
and a nut that stalls at the wrist both ways is seized. A nut whose strokes keep
stopping at the wrist after it has turned is seized; one whose lift keeps failing
over more turns than its thread can have, stripped. Fingers that keep slipping
round the nut (both ways, or after it turned) cannot tell a seized nut from
slippery flats: the unfasten fails with the slip in the reading, and a socket
of the rack takes the nut (domain/tool_rack.py, ``tools_for``).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from enum import Enum

import numpy as np

from domain.frames import compose_poses
from domain.geometry import Pose
from domain.iso_hex import hex_size, thread_pitch
from domain.observation import FastenerReading, Fault
from domain.outcome import Outcome, OutcomeStatus
from domain.robot_backend import WRIST_SPEED
from primitives.motion.approach import axis_of
from primitives.motion.finger_settling import settle_fingers
from primitives.primitive import Context

THETA = math.pi / 3
# rad/s of a stroke's turn: half the wrist's rating. At the full rating one M8 of three in `unfasten
# bench explore` left the 17 N fingers on a stroke's start; at half it none of 21 (M5–M20), and the
# strokes took two thirds of the time they took at the 2 rad/s every other move turns at
STROKE_SPEED = WRIST_SPEED / 2
RIGHT, LEFT = 1.0, -1.0  # stroke direction about the nut's outward axis that loosens each hand
MAX_STUCK = 3  # stalled strokes in a row that mean the nut does not turn this way
LIFT = 0.0015
LIFT_FORCE = 8.0  # N, what a free nut's lift may cost
FREE_PULL = 2.0  # N along the axis still felt at the end of a free lift (a free nut weighs < 1 N)
TURN_FORCE = 60.0  # N at the wrist that stops a turn (a stuck nut)
SLIP_SHARE = 0.5  # of the way from flats (s) to corners (e) that the half-way opening may reach
# m over the flats the fingers open to release between strokes: each finger 1.5 mm off its flat, clear
# of a nut that sits up to a millimetre off the grip's centre, not the 8 mm that clears the corners
RELEASE = 0.003
LOST_WIDTH = 0.0015  # m inside the flats at which the closed fingers hold nothing
MAX_LENGTH_DIAMETERS = 2.5
# share of the engaged length the strokes must have travelled before a free lift is believed: a lift
# of fingers that slid on a nut of low friction (heads at 0.2, the drift of docs/campaigns.md) passed
# after one stroke of an M10's 5 mm; a loose nut (drawn with its full length) turns in the fingers
# until then, or leaves the stud and the part-presence sensor says so
LIFT_TRUSTED_SHARE = 0.5


class Stroke(Enum):
    """What one 60° stroke did."""

    TURNED = "turned"  # the nut turned with the fingers
    STOPPED = "stopped"  # the wrist force guard stopped the turn
    SLIPPED = "slipped"  # the fingers turned round a nut that stayed put
    LOST = "lost"  # the fingers closed on nothing: the nut is not between them
    FREED = "freed"  # the nut left its stud during the stroke: the part-presence sensor feels it


@dataclass(frozen=True)
class _Attempt:
    """How turning one way ended: the outcome, whether the nut had turned at all, and whether slipping."""

    outcome: Outcome
    turned: bool
    slipped: bool = False  # the strokes stalled with the fingers slipping round the nut


def _turned(pose: Pose, angle: float, rise: float, pivot: np.ndarray | None = None) -> Pose:
    """Return ``pose`` turned by ``angle`` about its z axis through ``pivot`` (default: tool point)."""
    half = angle / 2
    step = Pose((0.0, 0.0, rise), (0.0, 0.0, math.sin(half), math.cos(half)))
    turned = compose_poses(pose, step)
    if pivot is None:
        return turned
    axis = axis_of(pose)
    c, s = math.cos(angle), math.sin(angle)
    arm = np.asarray(pose.position, dtype=np.float64) - pivot
    arm = arm - (arm @ axis) * axis
    swung = c * arm + s * np.cross(axis, arm)
    moved = np.asarray(turned.position, dtype=np.float64) - arm + swung
    return Pose((float(moved[0]), float(moved[1]), float(moved[2])), turned.orientation)


def turn_nut(ctx: Context, reading: FastenerReading) -> Outcome:
    """Unscrew the grasped nut right-hand; if it stalls before turning at all, left-hand; else report."""
    if _lost(ctx, reading):
        return _not_held(ctx, reading, 0.0)
    right = _unscrew(ctx, reading, RIGHT)
    if right.turned and right.slipped:
        return _slipping(ctx, reading, "right-hand after it had turned", (right,))
    if right.turned or not _seized(right.outcome):
        return _released(ctx, reading, right.outcome)
    left = _unscrew(ctx, reading, LEFT)  # the last stalled stroke left the nut grasped again
    if left.turned and left.slipped:
        return _slipping(ctx, reading, "left-hand after it had turned", (right, left))
    if left.turned or not _seized(left.outcome):
        return _released(ctx, reading, left.outcome)
    if left.slipped or right.slipped:
        return _slipping(ctx, reading, "either way", (right, left))
    why = f"seized: the grasped nut does not turn either way (stalled at {TURN_FORCE:.0f} N at the wrist)"
    return _released(ctx, reading, _fault(reading, 0.0, Fault.SEIZED, why))


def _slipping(ctx: Context, reading: FastenerReading, how: str, attempts: tuple[_Attempt, ...]) -> Outcome:
    """Fail the unfasten, the fingers open: they slip round the nut, so only a socket can say more.

    Slipping fingers do not tell a seized nut from flats more slippery than the pads' rated
    friction (the grip force is sized for that friction, domain/tool_rack.py FingerGrip), so the
    nut is not called seized: the reading says the fingers slipped, and the grounding of
    ``turns`` then leaves the nut to the tools with a socket, whose breakaway torque says which.
    """
    force = ctx.config.nut_grip_force(reading.size, reading.expected_torque)
    ctx.guard.grip(hex_size(reading.size).s + 0.008, force)
    travel = sum(a.outcome.readings[0].travel_mm or 0.0 for a in attempts if a.outcome.readings)
    why = f"the nut slips in the {force:.0f} N fingers {how}: a socket must turn it"
    slipped = reading.updated(fingers_slipped=True, grasp_prob=0.02, travel_mm=travel)
    return Outcome(OutcomeStatus.FAILED, reason=why, readings=(slipped,))


def _unscrew(ctx: Context, reading: FastenerReading, hand: float) -> _Attempt:
    """Run rotate–release cycles in ``hand`` until the lift test passes, or a fault is seen."""
    length = (reading.engaged_length_mm or MAX_LENGTH_DIAMETERS * float(reading.size[1:])) * 1e-3
    pitch = thread_pitch(reading.size, reading.pitch_mm)
    cycles = math.ceil(length / pitch * 6) + 6
    rise = pitch / 6
    travel = 0.0
    stuck = 0
    turned = 0
    named = "left" if hand == LEFT else "right"
    # every stroke turns about the nut's axis and starts where the last one was commanded to end:
    # taken from the measured tool pose, a stroke's few tenths of a millimetre of give under the
    # fingers' friction add up over the strokes, and the fingers then drag the nut sideways
    # against its stud (an M5's strokes stalled at the wrist limit after some twenty)
    grip = ctx.backend.tool_pose()
    pivot = np.asarray(grip.position, dtype=np.float64)
    for _ in range(cycles):
        stroke = _stroke(ctx, reading, grip, hand, rise, pivot)
        if stroke is Stroke.FREED:
            travel += rise
            return _Attempt(_free(reading, travel, f"free after {turned + 1} strokes {named}-hand"), True)
        if stroke is Stroke.LOST:
            return _Attempt(_not_held(ctx, reading, travel), turned > 0)
        if stroke is not Stroke.TURNED:
            stuck += 1
            _regrip(ctx, reading, grip)
            if stuck >= MAX_STUCK:
                how = "stops at the wrist force limit" if stroke is Stroke.STOPPED else "slips in the fingers"
                why = f"seized: the grasped nut does not turn {named}-hand (it {how})"
                slipped = stroke is Stroke.SLIPPED
                return _Attempt(_fault(reading, travel, Fault.SEIZED, why), turned > 0, slipped)
            continue
        stuck = 0
        turned += 1
        travel += rise
        grip = _turned(grip, hand * THETA, rise, pivot)
        pivot = pivot + rise * axis_of(grip)
        # still grasped: a nut that left its stud comes along. The lift and the travel are two
        # senses of one fact: fingers sliding up a nut whose flats are slippery also lift freely,
        # so a lift is believed once the strokes have travelled a share of the drawing's length
        if travel >= LIFT_TRUSTED_SHARE * length and _lift_test(ctx):
            return _Attempt(_free(reading, travel, f"free after {turned} strokes {named}-hand"), True)
        # release and grasp again where the stroke ended; the paper turns back first because of
        # the arm's wrist limits, the stage has none
        _regrip(ctx, reading, grip)
    why = f"stripped: turned {turned} × 60° {named}-hand without leaving the stud"
    return _Attempt(_fault(reading, 0.0, Fault.STRIPPED, why), turned > 0)


def _stroke(
    ctx: Context, reading: FastenerReading, grip: Pose, hand: float, rise: float, pivot: np.ndarray
) -> Stroke:
    """Turn the grasped nut by θ in two halves, reading the finger opening after each.

    A stopped stroke is not turned back with the nut still in the fingers (that tightens it
    against the thread): the caller releases first, then returns to the stroke's start.
    """
    dims = hex_size(reading.size)
    for share in (0.5, 1.0):
        target = _turned(grip, share * hand * THETA, share * rise, pivot)
        result = ctx.guard.move(target, speed=0.01, force_limit=TURN_FORCE, turn_speed=STROKE_SPEED)
        ctx.sample_forces()
        if ctx.backend.part_present():
            return Stroke.FREED
        if result.stopped_by_force:
            return Stroke.STOPPED
        width = ctx.backend.gripper().width
        ctx.recorder.sample(stroke_width=width)
        if _lost(ctx, reading):
            return Stroke.LOST
        if share < 1.0 and width > dims.s + SLIP_SHARE * (dims.e - dims.s):
            return Stroke.SLIPPED
    return Stroke.TURNED


def _lost(ctx: Context, reading: FastenerReading) -> bool:
    """Return whether the closed fingers stand well inside the flats: nothing is between them."""
    return ctx.backend.gripper().width < hex_size(reading.size).s - LOST_WIDTH


def _not_held(ctx: Context, reading: FastenerReading, travel: float) -> Outcome:
    """Fail the unfasten: the fingers do not hold the nut (grasp it again first)."""
    dims = hex_size(reading.size)
    width = ctx.backend.gripper().width
    why = f"the fingers hold no nut: {width * 1000:.1f} mm apart on {dims.s * 1000:.0f} mm flats"
    lost = reading.updated(grasp_prob=0.02, travel_mm=travel * 1000)
    return Outcome(OutcomeStatus.FAILED, reason=why, readings=(lost,))


def _regrip(ctx: Context, reading: FastenerReading, grip: Pose) -> None:
    """Release, go to ``grip`` and grasp again (Algorithm 2's release step)."""
    force = ctx.config.nut_grip_force(reading.size, reading.expected_torque)
    ctx.guard.grip(hex_size(reading.size).s + RELEASE, force)
    settle_fingers(ctx, 0.15)
    ctx.guard.move(grip, speed=0.02, force_limit=1e4)
    ctx.guard.grip(0.0, force)
    settle_fingers(ctx, 0.25)


def _lift_test(ctx: Context) -> bool:
    """Lift a little with a low force guard: a free nut comes along, a threaded one stops the lift.

    Fingers that slide up a threaded nut also complete the lift; they still pull on it at the end.
    """
    pose = ctx.backend.tool_pose()
    before = ctx.backend.wrench().force[2]  # along the tool axis (the wrench is in the tool frame)
    up = np.asarray(pose.position) + LIFT * axis_of(pose)
    target = Pose((float(up[0]), float(up[1]), float(up[2])), pose.orientation)
    result, _ = ctx.guard.touch(target, LIFT_FORCE, speed=0.02)
    if ctx.backend.part_present():
        return True
    if result.stopped_by_force:
        return False
    ctx.backend.wait(0.05)  # the 100 Hz wrist filter settles
    after = ctx.backend.wrench().force[2]
    ctx.recorder.sample(lift_pull=after - before)
    return abs(after - before) < FREE_PULL


def _free(reading: FastenerReading, travel: float, why: str) -> Outcome:
    """Return the nut off its stud, in the fingers, after ``travel`` (m)."""
    done = reading.updated(travel_mm=travel * 1000, engaged_length_mm=travel * 1000, grasp_prob=None)
    return Outcome(OutcomeStatus.SUCCEEDED, reason=why, readings=(done,))


def _seized(outcome: Outcome) -> bool:
    return bool(outcome.readings) and outcome.readings[0].fault is Fault.SEIZED


def _fault(reading: FastenerReading, travel: float, fault: Fault, why: str) -> Outcome:
    """Return the fault outcome with its reason."""
    faulty = reading.updated(travel_mm=travel * 1000, fault=fault, fault_reason=why, grasp_prob=None)
    return Outcome(OutcomeStatus.FAULT, reason=why, readings=(faulty,))


def _released(ctx: Context, reading: FastenerReading, outcome: Outcome) -> Outcome:
    """Open the fingers after a fault (a free nut stays in the closed fingers for deposit)."""
    if outcome.status is OutcomeStatus.FAULT:
        force = ctx.config.nut_grip_force(reading.size, reading.expected_torque)
        ctx.guard.grip(hex_size(reading.size).s + 0.008, force)
    return outcome
