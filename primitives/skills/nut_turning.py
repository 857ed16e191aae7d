"""Rotate–release unfastening of a grasped nut (tactile paper, Algorithm 2 steps 5–13).

Each stroke turns the grasped nut by θ = π/3 while the gripper retracts by P/6
(so a travelling nut is not pulled against its thread); still grasped, a small
lift with a low force guard checks whether the nut has left the stud (the
paper's constant +z force); then the fingers release and grasp again (the
paper also turns back by −θ, which the arm's wrist limits need and the stage
does not). A nut whose strokes keep being stopped is seized; one whose lift
keeps failing over more turns than its thread can have, stripped.
"""

from __future__ import annotations

import math

import numpy as np

from domain.frames import compose_poses
from domain.geometry import Pose
from domain.iso_hex import hex_size
from domain.observation import FastenerReading, Fault
from domain.outcome import Outcome, OutcomeStatus
from primitives.motion.approach import axis_of
from primitives.primitive import Context

THETA = math.pi / 3
LIFT_EVERY = 3  # strokes between lift tests
MAX_STUCK = 3  # stopped strokes in a row that mean seized
LIFT = 0.0015
LIFT_FORCE = 8.0  # N, what a free nut's lift may cost
TURN_FORCE = 60.0  # N at the wrist that stops a turn (a stuck nut)
MAX_LENGTH_DIAMETERS = 2.5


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
    """Run rotate–release cycles until the lift test passes, or a fault is seen."""
    dims = hex_size(reading.size)
    length = (reading.engaged_length_mm or MAX_LENGTH_DIAMETERS * float(reading.size[1:])) * 1e-3
    cycles = math.ceil(length / dims.pitch * 6) + 6
    rise = dims.pitch / 6
    travel = 0.0
    stuck = 0
    for cycle in range(cycles):
        grip = ctx.backend.tool_pose()
        target = _turned(grip, THETA, rise)
        result, _ = ctx.guard.touch(target, TURN_FORCE, speed=0.01)
        ctx.sample_forces()
        if result.stopped_by_force:
            stuck += 1
            _regrip(ctx, reading, grip)
            if stuck >= MAX_STUCK:
                return _fault(ctx, reading, travel, Fault.SEIZED, "seized: the grasped nut does not turn")
            continue
        stuck = 0
        travel += rise
        if _lift_test(ctx):  # still grasped: a nut that left its stud comes along
            done = reading.updated(travel_mm=travel * 1000, engaged_length_mm=travel * 1000, grasp_prob=None)
            why = f"free after {cycle + 1} strokes"
            return Outcome(OutcomeStatus.SUCCEEDED, reason=why, readings=(done,))
        # release and grasp again where the stroke ended (the fingers re-centre the nut); the paper
        # turns back first because of the arm's wrist limits, the stage has none
        _regrip(ctx, reading, target)
    return _fault(
        ctx, reading, 0.0, Fault.STRIPPED, f"stripped: turned {cycles} × 60° without leaving the stud"
    )


def _regrip(ctx: Context, reading: FastenerReading, grip: Pose) -> None:
    """Release, turn back to the stroke's start and grasp again (Algorithm 2's release step)."""
    ctx.guard.grip(hex_size(reading.size).s + 0.008, ctx.config.grip_force)
    ctx.backend.wait(0.15)
    ctx.guard.move(grip, speed=0.02, force_limit=1e4)
    ctx.guard.grip(0.0, ctx.config.grip_force)
    ctx.backend.wait(0.25)


def _lift_test(ctx: Context) -> bool:
    """Lift a little with a low force guard: a free nut comes along, a threaded one stops the lift."""
    pose = ctx.backend.tool_pose()
    up = np.asarray(pose.position) + LIFT * axis_of(pose)
    target = Pose((float(up[0]), float(up[1]), float(up[2])), pose.orientation)
    result, _ = ctx.guard.touch(target, LIFT_FORCE, speed=0.02)
    return not result.stopped_by_force


def _fault(ctx: Context, reading: FastenerReading, travel: float, fault: Fault, why: str) -> Outcome:
    """Release the nut and report the fault."""
    ctx.guard.grip(hex_size(reading.size).s + 0.008, ctx.config.grip_force)
    faulty = reading.updated(travel_mm=travel * 1000, fault=fault, fault_reason=why, grasp_prob=None)
    return Outcome(OutcomeStatus.FAULT, reason=why, readings=(faulty,))
