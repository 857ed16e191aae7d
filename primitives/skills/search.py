"""search: from lost contact, find the head by a lateral bump and re-estimate it (eq. 11, eq. 12).

The sleeve slides on the cover with longer steps along the last sweep reversed
(or arcs of growing radius when no direction is known) until the lateral force
rises suddenly, ΔF_h ≥ ΔF_h,th; each bump gives the head centre
t_S − (r_S + r_B)·t_F (eq. 12). A bump is found with the long steps and then
met again slowly from just short of it, so that the sleeve's position at contact
is known to a fraction of a millimetre. Two more bumps from either side, each
started only once the sleeve stands on the cover beside the head, refine it: the
centre is then the one that puts every recorded sleeve position at rib contact
(primitives/contact/rib_contact.py), with eq. 12 as the start and the fallback.
Then the sleeve lifts off: the fastener is repositioned, no longer engaged.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from domain.evidence import BumpEvidence
from domain.frames import frame_from_normal, pose_at, rotation_matrix, yaw_in_frame
from domain.geometry import Pose, Wrench
from domain.outcome import Outcome, OutcomeStatus
from domain.robot_backend import ToolName
from primitives.cell_config import NutRunnerConfig
from primitives.contact.contact_model import reposition
from primitives.contact.rib_contact import RibContact, SocketProfile, fit_centre, residual
from primitives.contact.sleeve_contact import (
    Geometry,
    geometry,
    lateral_force,
    lift,
    press,
    rim_height,
    slide,
)
from primitives.primitive import Context, Primitive

FloatArray = NDArray[np.float64]
STEP = 0.001  # m, the search's longer step
BUMP_SPEED = 0.005  # m/s: meeting a head's flank at 10 mm/s peaked at 80–100 N within 1 ms
FINE_STEP, FINE_SPEED = 0.0001, 0.003  # m and m/s of the slow second approach to a found bump
FINE_BACK = 0.0015  # m short of the found bump where the slow approach starts
FINE_SETTLE = 4  # slow steps of sliding (friction builds up from rest) before a rise counts
ARC_BEYOND = 0.012  # m: the arcs reach this far past where the sleeve would touch the belief
FREE_STEP, FREE_STEPS = 0.0005, 8  # m per step away from a leaned-on flank, and at most how many
SIDE_ANGLES = (math.radians(60), math.radians(-60))
SIDE_TRIES = 2  # stand points for a side bump, each farther out, before giving that side up
PLAUSIBLE = 0.015  # m in the cover's plane: a bump that puts the head farther from the belief is not it
OPPOSES = 0.3  # cos of the widest angle (~73°) between a bump's force and the slide it stops
FIT_AGREES = 0.006  # m: a rib-contact fit farther than this from eq. 12's mean is not trusted
FIT_RESIDUAL = 0.0005  # m: ... nor one that leaves a contact this far from touching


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
        # slide on the cover, not hanging at the head's height, where a rib would meet its flank
        press(ctx, geo, reach=geo.protrusion + ctx.config.nut_runner.sleeve_travel)
        _free(ctx, geo)
        here = np.asarray(ctx.backend.tool_pose().position, dtype=np.float64)
        direction = self._direction(geo, here, notes.last_sweep)
        first = bump(ctx, geo, here, direction)
        if first is None:  # the line passed the head by: arcs of growing radius about where it began
            guard = float(np.linalg.norm(ctx.backend.wrench().force)) + 3 * ctx.config.contact.rise
            slide(ctx, here, force_limit=guard)
            first = arc_bump(ctx, geo, here)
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
        estimate = combine(bumps, geo, ctx.config.nut_runner)
        # the bumps were felt at the sleeve's height; the head top is where the located one was
        estimate = estimate - float((estimate - geo.head_top) @ geo.normal) * geo.normal
        estimates = bumps
        lift(ctx, geo, ctx.config.nut_runner.approach)
        notes.last_sweep = None
        pose = pose_at(estimate, frame_from_normal(geo.normal, geo.yaw))
        ctx.recorder.sample(bumps=float(len(estimates)))
        offset = float(np.linalg.norm(estimate - geo.head_top))
        felt = BumpEvidence(offset, (reading.pose_std_mm or 0.0) / 1000.0, len(estimates))
        updated = reading.updated(
            force_estimate=pose, bump_evidence=felt, contact_evidence=None,
            sleeve_force=ctx.backend.sleeve_force(),
        )
        reason = f"eq. 12 from {len(estimates)} bump(s): head {offset * 1000:.1f} mm from the located pose"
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
        for k in range(SIDE_TRIES):
            distance = geo.socket_radius + geo.dims.corner_radius + 0.003 + k * geo.socket_radius
            stand = centre + distance * rotated
            lift(ctx, geo, ctx.config.nut_runner.approach * 0.5)
            height = float((np.asarray(ctx.backend.tool_pose().position) - geo.head_top) @ n)
            slide(ctx, stand + height * n - (stand - geo.head_top) @ n * n)
            press(ctx, geo, reach=0.03)
            if rim_height(ctx, geo) < -0.5 * geo.protrusion:  # the rim stands on the cover, not the head
                here = np.asarray(ctx.backend.tool_pose().position, dtype=np.float64)
                return bump(ctx, geo, here, -rotated)
        return None


@dataclass(frozen=True)
class Bump:
    """One lateral contact: the sleeve centre, the unit force direction on it, and eq. 12's estimate."""

    sleeve: FloatArray
    direction: FloatArray
    estimate: FloatArray
    socket_yaw: float = 0.0  # the socket's angle about the normal at contact (tool yaw + spindle)
    rim: float = 0.0  # the rim's height above the believed head top at contact (m)


def _rib_contact(bump: Bump, geo: Geometry, cfg: NutRunnerConfig, plane: FloatArray) -> RibContact:
    """Return a bump as a rib contact in the fastener's plane, with which socket parts were at the head.

    The ribs span the rim to the socket depth above it, the end plate the next plate thickness;
    the head spans its protrusion below the believed top.
    """
    rim, depth = bump.rim, geo.socket_depth
    ribs = rim < 0.0 and rim + depth > -geo.protrusion
    plate = rim + depth < 0.0 and rim + depth + cfg.plate_thickness > -geo.protrusion
    return RibContact((bump.sleeve - geo.head_top) @ plane, bump.socket_yaw, ribs, plate)


def combine(bumps: list[Bump], geo: Geometry, cfg: NutRunnerConfig) -> FloatArray:
    """Return the head centre from the bumps: eq. 12 for one, else the rib-contact fit.

    The fit (primitives/contact/rib_contact.py) starts from the mean of the bumps' eq. 12
    estimates; it is kept only where it agrees with that mean and leaves every contact touching.
    """
    mean = np.asarray(np.mean([b.estimate for b in bumps], axis=0), dtype=np.float64)
    if len(bumps) < 2:
        return mean
    base = frame_from_normal(geo.normal)
    plane = base[:, :2]
    origin = geo.head_top
    ring = geo.socket_radius - cfg.rib_radius
    contacts = [_rib_contact(b, geo, cfg, plane) for b in bumps]
    profile = SocketProfile(ring, cfg.rib_radius, geo.dims.s / 2, geo.yaw, ring + cfg.plate_reach)
    centre = fit_centre(contacts, profile, (mean - origin) @ plane)
    if float(np.linalg.norm(centre - (mean - origin) @ plane)) > FIT_AGREES:
        return mean
    if residual(centre, contacts, profile) > FIT_RESIDUAL:
        return mean
    height = float((mean - origin) @ geo.normal)
    return np.asarray(origin + plane @ centre + height * geo.normal, dtype=np.float64)


def bump(ctx: Context, geo: Geometry, start: FloatArray, direction: FloatArray) -> Bump | None:
    """Slide from ``start`` along ``direction`` until a sudden lateral force; return eq. 12's estimate."""
    reach = 2 * (geo.socket_radius + geo.dims.corner_radius) + 0.01
    points = [start + k * STEP * direction for k in range(1, int(reach / STEP) + 1)]
    return _bump_along(ctx, geo, start, points)


def arc_bump(ctx: Context, geo: Geometry, centre: FloatArray) -> Bump | None:
    """Slide on arcs of growing radius about ``centre`` until the head is bumped (the paper's search).

    Consecutive turns lie one sleeve radius plus a half head width apart: the region where the
    sleeve touches the head is at least twice that wide, so no turn passes it by.
    """
    e1 = frame_from_normal(geo.normal)[:, 0]
    e2 = np.cross(geo.normal, e1)
    pitch = geo.socket_radius + geo.dims.s / 2
    reach = geo.socket_radius + geo.dims.corner_radius + ARC_BEYOND
    points, theta, radius = [], 0.0, STEP
    while radius <= reach:
        points.append(centre + radius * (math.cos(theta) * e1 + math.sin(theta) * e2))
        theta += STEP / radius
        radius = STEP + pitch * theta / (2 * math.pi)
    return _bump_along(ctx, geo, centre, points)


def _bump_along(ctx: Context, geo: Geometry, start: FloatArray, points: list[FloatArray]) -> Bump | None:
    """Slide from ``start`` through ``points`` until a sudden lateral force pushes back; return the bump."""
    th = ctx.config.contact
    baseline: list[FloatArray] = [lateral_force(ctx)]
    orientation = ctx.backend.tool_pose().orientation
    previous = start
    for point in points:
        step = point - previous
        direction = step / max(float(np.linalg.norm(step)), 1e-9)
        limit = float(np.linalg.norm(ctx.backend.wrench().force)) + 3 * th.rise
        goal = Pose((float(point[0]), float(point[1]), float(point[2])), orientation)
        sleeve = np.asarray(ctx.backend.tool_pose().position, dtype=np.float64)
        result, wrench = ctx.guard.touch(goal, limit, speed=BUMP_SPEED)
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
            ahead = sleeve + (geo.socket_radius + geo.head_radius) * direction  # the head met head-on
            # a flank met pushes back against the slide
            if plausible(geo, estimate, ahead) and float(unit @ direction) < -OPPOSES:
                rim = rim_height(ctx, geo)
                met = _meet_again(ctx, previous, direction, orientation)
                return Bump(met if met is not None else sleeve, unit, estimate, _socket_yaw(ctx, geo), rim)
            baseline.clear()  # something else (a neighbour, a cover edge): keep searching
            force = lateral_force(ctx)
        if not result.stopped_by_force:
            previous = point
        baseline.append(force)
    return None


def _meet_again(
    ctx: Context, before: FloatArray, direction: FloatArray, orientation: tuple[float, float, float, float]
) -> FloatArray | None:
    """Approach a found bump again slowly from just short of it; return the sleeve position at contact.

    The long steps only tell in which millimetre the head was met; the slow approach stops
    within a tenth of one (None if it meets nothing within the step and the margin).
    """
    th = ctx.config.contact
    back = before - FINE_BACK * direction
    slide(ctx, back, force_limit=float(np.linalg.norm(ctx.backend.wrench().force)) + 3 * th.rise)
    baseline: list[FloatArray] = []  # while sliding: friction is in it, as in the long steps' baseline
    for k in range(1, int(round((STEP + 2 * FINE_BACK) / FINE_STEP)) + 1):
        point = back + k * FINE_STEP * direction
        limit = float(np.linalg.norm(ctx.backend.wrench().force)) + 3 * th.rise
        goal = Pose((float(point[0]), float(point[1]), float(point[2])), orientation)
        result, _ = ctx.guard.touch(goal, limit, speed=FINE_SPEED)
        met: FloatArray | None = None
        if result.stopped_by_force:
            met = np.asarray(result.pose.position, dtype=np.float64)
        force = lateral_force(ctx)
        if met is None and len(baseline) >= FINE_SETTLE:
            rise = force - np.median(np.asarray(baseline[-5:]), axis=0)
            if float(np.linalg.norm(rise)) >= th.rise:
                met = np.asarray(ctx.backend.tool_pose().position, dtype=np.float64)
        if met is not None:
            # leave the flank before anything lifts or slides: a rib pressed on it drags and jams
            slide(ctx, met - FINE_BACK * direction, force_limit=1e4)
            return met
        baseline.append(force)
    return None


def _free(ctx: Context, geo: Geometry) -> None:
    """Step the sleeve away from whatever it leans on (a flank it slid off) before searching.

    A search that starts against the head cannot feel a bump: its baseline already holds the
    contact. The lateral force on the sleeve points away from what pushes it.
    """
    th = ctx.config.contact
    for _ in range(FREE_STEPS):
        force = lateral_force(ctx)
        size = float(np.linalg.norm(force))
        if size < th.rise:
            return
        away = force - (force @ geo.normal) * geo.normal
        here = np.asarray(ctx.backend.tool_pose().position, dtype=np.float64)
        slide(ctx, here + FREE_STEP * away / max(float(np.linalg.norm(away)), 1e-9), force_limit=1e4)
        ctx.backend.wait(0.01)


def plausible(geo: Geometry, *estimates: FloatArray) -> bool:
    """Return whether any of ``estimates`` puts the head within PLAUSIBLE of the belief.

    Measured in the cover's plane: the sleeve slides on the cover, so a bump's estimate lies
    at the sleeve's height, a whole protrusion and more below the head top (14 mm on an M12).
    """
    offsets = [e - geo.head_top for e in estimates]
    return min(float(np.linalg.norm(d - (d @ geo.normal) * geo.normal)) for d in offsets) <= PLAUSIBLE


def _socket_yaw(ctx: Context, geo: Geometry) -> float:
    """Return the socket's angle about the fastener normal: the tool's yaw plus the spindle angle."""
    pose = ctx.backend.tool_pose()
    return yaw_in_frame(rotation_matrix(pose.orientation)[:, 0], geo.normal) + ctx.backend.spindle().angle


def _lateral(ctx: Context, wrench: Wrench, orientation: tuple[float, float, float, float]) -> FloatArray:
    """Return the lateral part of a tool-frame wrench, in the world frame."""
    rot = rotation_matrix(orientation)
    force = rot @ np.asarray(wrench.force, dtype=np.float64)
    return np.asarray(force - (force @ rot[:, 2]) * rot[:, 2], dtype=np.float64)
