"""search: from lost contact, find the head by a lateral bump and re-estimate it (eq. 11, eq. 12).

The sleeve slides on the cover with longer steps along the last sweep reversed
(or arcs of growing radius when no direction is known) until the lateral force
rises suddenly, ΔF_h ≥ ΔF_h,th; each bump gives the head centre
t_S − (r_S + r_B)·t_F (eq. 12). Two more bumps from either side refine it, then
the sleeve lifts off: the fastener is repositioned, no longer engaged.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from domain.frames import frame_from_normal, pose_at, rotation_matrix
from domain.geometry import Pose, Wrench
from domain.outcome import Outcome, OutcomeStatus
from domain.robot_backend import ToolName
from primitives.contact.contact_model import reposition
from primitives.contact.sleeve_contact import Geometry, geometry, lateral_force, lift, press, slide
from primitives.primitive import Context, Primitive

FloatArray = NDArray[np.float64]
STEP = 0.001  # m, the search's longer step
SIDE_ANGLES = (math.radians(60), math.radians(-60))
PLAUSIBLE = 0.015  # m: a bump that puts the head farther than this from the belief is not the head


class Search(Primitive):
    """Bump into the head from the cover and re-position it by the lateral force direction."""

    name = "search"
    tool = ToolName.NUT_RUNNER

    def _run(self, ctx: Context) -> Outcome:
        reading = ctx.reading(ctx.args[0])
        if reading.pose is None:
            return Outcome(OutcomeStatus.FAILED, reason=f"{reading.fastener_id} is not located")
        geo = geometry(ctx, reading)
        notes = ctx.memory.of(reading.fastener_id)
        here = np.asarray(ctx.backend.tool_pose().position, dtype=np.float64)
        direction = self._direction(geo, here, notes.last_sweep)
        first = bump(ctx, geo, here, direction)
        if first is None:
            lift(ctx, geo, ctx.config.nut_runner.approach)
            cleared = reading.updated(sleeve_force=ctx.backend.sleeve_force(), contact_evidence=None)
            return Outcome(
                OutcomeStatus.FAILED, reason="no lateral contact with the head", readings=(cleared,)
            )
        bumps = [first]
        for angle in SIDE_ANGLES:
            side = self._side_bump(ctx, geo, first.estimate, -direction, angle)
            if side is not None:
                bumps.append(side)
        estimate = combine(bumps, geo)
        estimates = bumps
        lift(ctx, geo, ctx.config.nut_runner.approach)
        notes.last_sweep = None
        pose = pose_at(estimate, frame_from_normal(geo.normal, geo.yaw))
        ctx.recorder.sample(bumps=float(len(estimates)))
        updated = reading.updated(
            force_estimate=pose, contact_evidence=None, sleeve_force=ctx.backend.sleeve_force()
        )
        offset = float(np.linalg.norm(estimate - geo.head_top)) * 1000
        reason = f"eq. 12 from {len(estimates)} bump(s): head {offset:.1f} mm from the located pose"
        return Outcome(OutcomeStatus.SUCCEEDED, reason=reason, readings=(updated,))

    @staticmethod
    def _direction(geo: Geometry, here: FloatArray, last: tuple[float, ...] | None) -> FloatArray:
        """Return the direction to search in: back along the last sweep, else towards the belief."""
        if last is not None and np.linalg.norm(last) > 1e-6:
            d = -np.asarray(last, dtype=np.float64)
        else:
            d = geo.head_top - here
        d = d - (d @ geo.normal) * geo.normal
        norm = float(np.linalg.norm(d))
        if norm < 1e-6:
            d = frame_from_normal(geo.normal)[:, 0]
            norm = 1.0
        return np.asarray(d / norm, dtype=np.float64)

    def _side_bump(
        self, ctx: Context, geo: Geometry, centre: FloatArray, outward: FloatArray, angle: float
    ) -> Bump | None:
        """Go around the head (lifted), land beside it at ``angle`` from ``outward``, bump inwards."""
        n = geo.normal
        rotated = math.cos(angle) * outward + math.sin(angle) * np.cross(n, outward)
        stand = centre + (geo.socket_radius + geo.dims.corner_radius + 0.003) * rotated
        lift(ctx, geo, ctx.config.nut_runner.approach * 0.5)
        height = float((np.asarray(ctx.backend.tool_pose().position) - geo.head_top) @ n)
        slide(ctx, stand + height * n - (stand - geo.head_top) @ n * n)
        press(ctx, geo, reach=0.03)
        return bump(ctx, geo, np.asarray(ctx.backend.tool_pose().position, dtype=np.float64), -rotated)


@dataclass(frozen=True)
class Bump:
    """One lateral contact: the sleeve centre, the unit force direction on it, and eq. 12's estimate."""

    sleeve: FloatArray
    direction: FloatArray
    estimate: FloatArray


def hex_support(geo: Geometry, direction: FloatArray) -> float:
    """Return the hexagon's support h(u) = R·cos(angle to the nearest corner) in direction ``direction``."""
    base = frame_from_normal(geo.normal)
    angle = math.atan2(float(direction @ base[:, 1]), float(direction @ base[:, 0]))
    corner = geo.yaw  # corners lie along the side directions + k·60° (mod 60° the same angle)
    delta = abs((angle - corner + math.pi / 6) % (math.pi / 3) - math.pi / 6)
    return geo.dims.corner_radius * math.cos(delta)


def combine(bumps: list[Bump], geo: Geometry) -> FloatArray:
    """Return the head centre from the bumps: eq. 12 for one, else least squares on the hex support.

    Each bump constrains t·B + δ = t·c − r_S − h(t) (c the sleeve centre, t the force direction,
    h the hexagon's support function with the located yaw, δ a common radial offset).
    """
    if len(bumps) < 3:
        return np.asarray(np.mean([b.estimate for b in bumps], axis=0), dtype=np.float64)
    base = frame_from_normal(geo.normal)
    rows, rhs = [], []
    for b in bumps:
        t = np.array([b.direction @ base[:, 0], b.direction @ base[:, 1]])
        c = np.array([b.sleeve @ base[:, 0], b.sleeve @ base[:, 1]])
        rows.append([t[0], t[1], 1.0])
        rhs.append(float(t @ c) - geo.socket_radius - hex_support(geo, b.direction))
    solution, *_ = np.linalg.lstsq(np.asarray(rows), np.asarray(rhs), rcond=None)
    height = float(bumps[0].estimate @ geo.normal)
    centre = solution[0] * base[:, 0] + solution[1] * base[:, 1] + height * geo.normal
    if float(np.linalg.norm(centre - np.mean([b.estimate for b in bumps], axis=0))) > 0.004:
        return np.asarray(np.mean([b.estimate for b in bumps], axis=0), dtype=np.float64)
    return np.asarray(centre, dtype=np.float64)


def bump(ctx: Context, geo: Geometry, start: FloatArray, direction: FloatArray) -> Bump | None:
    """Slide from ``start`` along ``direction`` until a sudden lateral force; return eq. 12's estimate."""
    th = ctx.config.contact
    reach = 2 * (geo.socket_radius + geo.dims.corner_radius) + 0.01
    baseline: list[FloatArray] = [lateral_force(ctx)]
    travelled = 0.0
    orientation = ctx.backend.tool_pose().orientation
    while travelled < reach:
        travelled += STEP
        limit = float(np.linalg.norm(ctx.backend.wrench().force)) + 3 * th.rise
        point = start + travelled * direction
        goal = Pose((float(point[0]), float(point[1]), float(point[2])), orientation)
        sleeve = np.asarray(ctx.backend.tool_pose().position, dtype=np.float64)
        result, wrench = ctx.guard.touch(goal, limit, speed=0.01)
        if result.stopped_by_force:
            sleeve = np.asarray(result.pose.position, dtype=np.float64)
            force = _lateral(ctx, wrench, orientation)
        else:
            ctx.backend.wait(0.002)
            force = lateral_force(ctx)
        ctx.sample_forces()
        rise = force - np.median(np.asarray(baseline[-5:]), axis=0)
        if result.stopped_by_force or float(np.linalg.norm(rise)) >= th.rise:
            unit = rise / max(float(np.linalg.norm(rise)), 1e-9)
            estimate = reposition(sleeve, rise, geo.socket_radius, geo.head_radius)
            if float(np.linalg.norm(estimate - geo.head_top)) <= PLAUSIBLE:
                return Bump(sleeve, unit, estimate)
            baseline.clear()  # something else (a neighbour, a cover edge): keep searching
            force = lateral_force(ctx)
        baseline.append(force)
    return None


def _lateral(ctx: Context, wrench: Wrench, orientation: tuple[float, float, float, float]) -> FloatArray:
    """Return the lateral part of a tool-frame wrench, in the world frame."""
    rot = rotation_matrix(orientation)
    force = rot @ np.asarray(wrench.force, dtype=np.float64)
    return np.asarray(force - (force @ rot[:, 2]) * rot[:, 2], dtype=np.float64)
