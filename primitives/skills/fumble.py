"""fumble: from a partial clamp, short-step arcs of growing radius until the sleeve drops (eq. 10).

Like a person fumbling for the head: the sleeve keeps its axial position and
slides along an Archimedean spiral (fine pitch near the start, where the socket
can drop over the head) and then straight out; a sudden fall of the axial force
ΔF_v ≤ −ΔF_v,th ends it, the sleeve is pressed down again, and the active probe
decides between success and lost. A drop (or a step a caught rib blocks) far from
the start is the rim sliding off the head's edge: the sleeve is set down clear of
that flank first, so that neither the probe's turn nor its ±1 mm moves meet it
(ribs and end plate against a flank peaked at 80–110 N), and search can slide back.
The socket's ribs are held between the head's corners as locate saw them; where no
view saw the head's flats, the spiral is swept once per socket angle that together
cover the 12-point period, and only the last one runs straight out.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Iterator

import numpy as np
from numpy.typing import NDArray

from domain.geometry import Pose
from domain.outcome import Outcome, OutcomeStatus
from domain.robot_backend import ToolName
from primitives.contact.contact_model import after_fumble
from primitives.contact.sleeve_contact import (
    Geometry,
    active_probe,
    align_spindle,
    contact_reading,
    geometry,
    lift,
    plane_axes,
    press,
    probe_summary,
    sample_window,
    slide,
)
from primitives.primitive import Context, Primitive

FloatArray = NDArray[np.float64]
# the fine spiral passes within half a pitch of every point: the socket drops over the head only
# within ~0.2 mm of its axis (rib clearance), the coarse estimates are 0.5–2 mm off
SPIRAL_START, SPIRAL_PITCH, SPIRAL_END, SPIRAL_STEP = 0.0001, 0.0002, 0.0022, 0.0002
STEP_OUT = 0.001  # m per step of the straight run out from the spiral's end
LIFT_OVER = 0.002  # m above the head top that a caught rib is lifted to
CLEAR_BEYOND = 0.003  # m from the start beyond which a drop is taken as sliding off the head
# m moved on past the edge before pressing down again: beyond a rib's width and the probe's step,
# so that neither the probe's turn (ribs sweep 2–3 mm of arc) nor its ±1 mm moves meet the flank
CLEAR_STEP = 0.0035
# rad: with the head's yaw unknown (no view saw its flats), the spiral is swept at four socket
# angles 7.5° apart: a 12-point socket enters every 30° with about ±5° play (sim/shape_cache.py),
# so one of them stands within 3.75° of an entry wherever the head's corners are
UNKNOWN_YAW_TURNS = tuple(math.radians(a) for a in (0.0, 7.5, 15.0, 22.5))


def spiral(
    centre: FloatArray, e1: FloatArray, e2: FloatArray, r0: float, pitch: float, r_max: float, step: float
) -> Iterator[FloatArray]:
    """Yield points of an Archimedean spiral r = r0 + pitch·θ/2π, ``step`` apart along the arc."""
    theta = 0.0
    radius = r0
    while radius <= r_max:
        yield centre + radius * (math.cos(theta) * e1 + math.sin(theta) * e2)
        theta += step / max(radius, step)
        radius = r0 + pitch * theta / (2 * math.pi)


class Fumble(Primitive):
    """Arc search with growing radius from a part clamp; ends on a sudden axial force drop."""

    name = "fumble"
    tool = ToolName.NUT_RUNNER

    def _run(self, ctx: Context) -> Outcome:
        reading = ctx.reading(ctx.args[0])
        if reading.pose is None:
            return Outcome(OutcomeStatus.FAILED, reason=f"{reading.fastener_id} is not located")
        geo = geometry(ctx, reading)
        th = ctx.config.contact
        start = np.asarray(ctx.backend.tool_pose().position, dtype=np.float64)
        e1, e2 = plane_axes(ctx)
        # turn the socket's ribs between the head's corners, then hold the spindle there
        ctx.guard.spindle(0.0, ctx.config.nut_runner.engage_torque)
        path = list(spiral(start, e1, e2, SPIRAL_START, SPIRAL_PITCH, SPIRAL_END, SPIRAL_STEP))
        end = path[-1]
        outward = (end - start) / max(float(np.linalg.norm(end - start)), 1e-9)
        reach = geo.socket_radius + geo.dims.corner_radius + 0.004
        outward_points = [end + d * outward for d in np.arange(STEP_OUT, reach, STEP_OUT)]
        known = ctx.memory.of(reading.fastener_id).yaw is not None
        turns = (0.0,) if known else UNKNOWN_YAW_TURNS
        delta = 0.0
        for k, turn in enumerate(turns):
            if k:  # back to where the spiral began, across the head top it stands on
                _back(ctx, start, th.rise)
            align_spindle(ctx, dataclasses.replace(geo, yaw=geo.yaw + turn))
            last = k == len(turns) - 1
            delta, ended = _sweep(ctx, reading.fastener_id, start, path + (outward_points if last else []),
                                  len(path), outward, geo)
            if ended:
                break
        press(ctx, geo, reach=LIFT_OVER + geo.protrusion + ctx.config.nut_runner.sleeve_travel)
        window = sample_window(ctx, th.window)
        state = after_fumble(delta, window.c_s, th, len(window.fz))
        evidence = active_probe(ctx, geo, window)
        reason = f"eq. 10: {state} (ΔF_v={delta:+.1f} N); {probe_summary(evidence)}"
        return Outcome(
            OutcomeStatus.SUCCEEDED, reason=reason, readings=(contact_reading(reading, ctx, evidence),)
        )


def _sweep(
    ctx: Context, fid: str, start: FloatArray, path: list[FloatArray], spiral_points: int,
    outward: FloatArray, geo: Geometry,
) -> tuple[float, bool]:
    """Slide the rim through ``path`` until the axial force falls suddenly; return ΔF_v and whether it ended.

    It ends on a drop (cleared of the flank when far from ``start``) or, past the spiral's
    ``spiral_points``, on a rib caught by the flank; it runs out otherwise.
    """
    th = ctx.config.contact
    orientation = ctx.backend.tool_pose().orientation
    recent: list[float] = []
    delta = 0.0
    previous = start
    for index, point in enumerate(path):
        limit = float(np.linalg.norm(ctx.backend.wrench().force)) + 3 * th.rise
        goal = Pose((float(point[0]), float(point[1]), float(point[2])), orientation)
        result, _ = ctx.guard.touch(goal, limit, speed=0.03)
        ctx.backend.wait(0.002)
        force = ctx.backend.sleeve_force()
        ctx.sample_forces()
        delta = force - max(recent[-5:]) if recent else 0.0
        recent.append(force)
        if delta <= -th.drop:
            step = point - previous
            ctx.memory.of(fid).last_sweep = tuple(float(v) for v in step)
            # clear the head's flank the rim slid off (a coupled socket does not mind the move)
            norm = float(np.linalg.norm(step))
            if norm > 1e-9 and float(np.linalg.norm(point - start)) > CLEAR_BEYOND:
                beyond = point + CLEAR_STEP * step / norm
                clear = Pose((float(beyond[0]), float(beyond[1]), float(beyond[2])), orientation)
                moved, _ = ctx.guard.touch(clear, limit, speed=0.03)
                if moved.stopped_by_force:  # the socket's end plate came down on the head's edge
                    _lift_clear(ctx, geo, step / norm)
            return delta, True
        if result.stopped_by_force and index >= spiral_points:
            # going straight out, a rib that slipped over the edge caught the flank: the rim is
            # off the head; lift over it and set down beyond, where the probe cannot meet it
            ctx.memory.of(fid).last_sweep = tuple(float(v) for v in outward * STEP_OUT)
            _lift_clear(ctx, geo, outward)
            return delta, True
        if not result.stopped_by_force:
            previous = point
    return delta, False


def _back(ctx: Context, start: FloatArray, rise: float) -> None:
    """Slide the rim back to ``start`` with the guard the spiral's steps have."""
    limit = float(np.linalg.norm(ctx.backend.wrench().force)) + 3 * rise
    goal = Pose((float(start[0]), float(start[1]), float(start[2])), ctx.backend.tool_pose().orientation)
    ctx.guard.touch(goal, limit, speed=0.03)


def _lift_clear(ctx: Context, geo: Geometry, direction: FloatArray) -> None:
    """Lift the rim just over the head top and move CLEAR_STEP on along ``direction`` (press follows)."""
    lift(ctx, geo, LIFT_OVER)
    here = np.asarray(ctx.backend.tool_pose().position, dtype=np.float64)
    slide(ctx, here + CLEAR_STEP * direction)
