"""search: from lost contact, find the head by a lateral bump and re-estimate it (eq. 11, eq. 12).

The sleeve slides on the cover with longer steps along the last sweep reversed
(or arcs of growing radius when no direction is known) until the lateral force
rises suddenly, ΔF_h ≥ ΔF_h,th; each bump gives the head centre
t_S − (r_S + r_B)·t_F (eq. 12). Two more bumps from either side refine it, then
the sleeve lifts off: the fastener is repositioned, no longer engaged.
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import NDArray

from primitives.backend import ToolName
from primitives.contact_model import reposition
from primitives.frames import frame_from_normal, pose_at, rotation
from primitives.geometry import Pose, Wrench
from primitives.outcome import Outcome, OutcomeStatus
from primitives.primitive import Context, Primitive
from primitives.sleeve_contact import Geometry, geometry, lateral_force, lift, press, slide

FloatArray = NDArray[np.float64]
STEP = 0.001  # m, the search's longer step
SIDE_ANGLES = (math.radians(60), math.radians(-60))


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
            cleared = reading.updated(sleeve_force=ctx.backend.sleeve_force(), contact_probs={})
            return Outcome(
                OutcomeStatus.FAILED, reason="no lateral contact with the head", readings=(cleared,)
            )
        estimates = [first]
        for angle in SIDE_ANGLES:
            side = self._side_bump(ctx, geo, first, -direction, angle)
            if side is not None:
                estimates.append(side)
        estimate = np.median(np.asarray(estimates), axis=0)
        lift(ctx, geo, ctx.config.nut_runner.approach)
        notes.last_sweep = None
        pose = pose_at(estimate, frame_from_normal(geo.normal, geo.yaw))
        ctx.recorder.sample(bumps=float(len(estimates)))
        updated = reading.updated(
            force_estimate=pose, contact_probs={}, sleeve_force=ctx.backend.sleeve_force()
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
    ) -> FloatArray | None:
        """Go around the head (lifted), land beside it at ``angle`` from ``outward``, bump inwards."""
        n = geo.normal
        rotated = math.cos(angle) * outward + math.sin(angle) * np.cross(n, outward)
        stand = centre + (geo.socket_radius + geo.dims.corner_radius + 0.003) * rotated
        lift(ctx, geo, ctx.config.nut_runner.approach * 0.5)
        height = float((np.asarray(ctx.backend.tool_pose().position) - geo.head_top) @ n)
        slide(ctx, stand + height * n - (stand - geo.head_top) @ n * n)
        press(ctx, geo, reach=0.03)
        return bump(ctx, geo, np.asarray(ctx.backend.tool_pose().position, dtype=np.float64), -rotated)


def bump(ctx: Context, geo: Geometry, start: FloatArray, direction: FloatArray) -> FloatArray | None:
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
            ctx.backend.step(0.002)
            force = lateral_force(ctx)
        ctx.sample_forces()
        rise = force - np.median(np.asarray(baseline[-5:]), axis=0)
        if result.stopped_by_force or float(np.linalg.norm(rise)) >= th.rise:
            return reposition(sleeve, rise, geo.socket_radius, geo.head_radius)
        baseline.append(force)
    return None


def _lateral(ctx: Context, wrench: Wrench, orientation: tuple[float, float, float, float]) -> FloatArray:
    """Return the lateral part of a tool-frame wrench, in the world frame."""
    rot = rotation(orientation)
    force = rot @ np.asarray(wrench.force, dtype=np.float64)
    return np.asarray(force - (force @ rot[:, 2]) * rot[:, 2], dtype=np.float64)
