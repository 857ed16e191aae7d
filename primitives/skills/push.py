"""push: move an obstacle off a fastener along a collision-free direction, then look again.

The depth image around the fastener shows where the obstacle lies; the push
direction is the one, among eight in the cover plane, that moves the obstacle's
centre away from the fastener without sweeping over another fastener. Only the
parts of the image that reach the tool footprint count as the obstacle (a taller
neighbour or a stud elsewhere in the view would lift the stroke over it). The tool
comes down on the far side and pushes through the obstacle's extent plus a margin.
Lying on the head, or standing well over it, the obstacle is met over the head at
its middle height. A cable pushed off a small head onto the cover, against the
head's side, is lower than that: a stroke passing over the head would meet it
above its middle, and the contact's upward push lifts the socket on its sleeve
spring over the cable (1 mm per stroke, measured). Such an obstacle is pushed by a
stroke beside the head, on the cover plane, past the head's corners by the tool's
radius (a socket's, or the closed fingers'), below the obstacle's middle; then the
locate view re-grounds target-clear (and refines the pose).
While that view still measures something over the tool footprint, the skill
strokes again from a fresh depth frame (up to STROKES): a foam block's corner
left over the head would make target-clear undecidable for any later look. A
stroke that meets a protective stop (the obstacle wedged against a neighbour or
the tray) is remembered, and the next push of that fastener goes another way.

A nut is taken by the fingers, which come down beside its flats to half its
height: for a nut, what stands in the ring the open fingers come down in, above
their grasp depth, is an obstacle too, though it may lie lower than the nut's top
(a cable against its side, which the fingers' touch found); it is pushed beside
the head in the same way. The gripper's fingers are closed for every stroke:
open, the leading finger would come down on the obstacle.
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np
from numpy.typing import NDArray
from scipy import ndimage

from domain.errors import ProtectiveStopError
from domain.frames import frame_from_normal, rotation_matrix
from domain.iso_hex import hex_size
from domain.observation import FastenerKind, FastenerReading
from domain.outcome import Outcome, OutcomeStatus
from domain.robot_backend import ToolName
from domain.tool_rack import is_spindle
from primitives.motion.approach import coaxial, measured_camera_mount, viewing_pose
from primitives.motion.transit import transit
from primitives.perception.camera_model import calibrated, focal, project, to_world
from primitives.perception.head_measurement import HeadMeasurer
from primitives.perception.plane_fit import deproject
from primitives.primitive import Context, Primitive
from primitives.skills.explore import FINGER_RADIUS, neighbours
from primitives.skills.grasp import OPEN_MARGIN
from primitives.skills.locate import SUSPECTED, Locate, LocateResult

FloatArray = NDArray[np.float64]
MARGIN = 0.03  # m pushed beyond the obstacle's far edge
KEEP_OUT = 0.06  # m: pushed obstacles must not end within a tool reach of another fastener
TOOL_REACH = 0.03  # m a tool needs around a fastener (explore's finger circle, the socket)
CROSSING = 0.002  # m: an obstacle whose centre lies this far behind the head is not pushed over it
STROKES = 3  # pushes of one action at most
BLOCKED_COS = 0.5  # a direction within 60° of one whose stroke was stopped is not taken again
RESIDUE = SUSPECTED  # obstructed fraction of the footprint, measured after a stroke, that calls for another
ABOVE = 0.003  # m over the head top: a depth point this high belongs to something lying there
FOOTPRINT = HeadMeasurer.footprint_radius  # m, where an obstacle would hit the tool
NEAR_FOOTPRINT = FOOTPRINT + 0.005  # m: the obstacle's height is read within this radius of the axis
STUD = 0.4  # × across flats: a nut's stud stands up inside this radius (it is not an obstacle)
OVER_HEAD_CLEARANCE = 0.0015  # m above the head top where a stroke passes over the head
FINGER_FLOOR = 0.0005  # m above the grasp depth that an obstacle in the fingers' ring must stand
SIDE_MARGIN = 0.002  # m kept between a stroke beside the head and the head's corners
OVER_COVER = 0.0015  # m above the cover: the lowest a stroke beside the head goes
RIDE = 0.001  # m below a round obstacle's middle that a stroke meets it (higher, the tool rides over)
NEIGHBOUR_MARGIN = 0.003  # m beyond a neighbour's corners that still belongs to its head in the depth


class StrokePath(NamedTuple):
    """A push stroke: from ``start`` to ``end`` with the tool point ``height`` over them along ``axis``."""

    start: FloatArray
    end: FloatArray
    height: float
    axis: FloatArray


class Push(Primitive):
    """Clear an obstacle off a located fastener (args: obstacle, fastener)."""

    name = "push"
    arity = 2

    def _run(self, ctx: Context) -> Outcome:
        obstacle, fid = ctx.args
        reading = ctx.reading(fid)
        if reading.pose is None:
            return Outcome(OutcomeStatus.FAILED, reason=f"{fid} is not located")
        centre = np.asarray(reading.pose.position, dtype=np.float64)
        normal = rotation_matrix(reading.pose.orientation)[:, 2]
        outcome: Outcome | None = None
        strokes = 0
        nut = reading.kind is FastenerKind.NUT
        stud = STUD * hex_size(reading.size).s if nut else 0.0
        ring = finger_ring(reading) if nut else None
        if ctx.backend.mounted_tool() is ToolName.GRIPPER:  # closed, the fingers are one compact pusher
            ctx.guard.grip(0.0, ctx.config.grip_force)
        for _ in range(STROKES):
            blob = self._obstacle_points(ctx, centre, normal, stud, ring, fid)
            if blob is None or len(blob) < 10:
                break
            _forget(ctx, fid)  # even a stopped stroke moves what the fingers met
            self._stroke(ctx, fid, reading, centre, normal, blob)
            strokes += 1
            result, outcome = self._look(ctx, obstacle, reading)
            if result.obstruction() <= RESIDUE and ring is None:  # the ring only the next frame shows
                break
        if outcome is None:
            # nothing reaches the footprint (nor a nut's finger ring) any more: what the fingers or the
            # socket met has moved away (a stopped stroke moves it too); the look grounds target-clear
            # from a fresh crop, where a guess would leave it undecided and the push planned again
            _forget(ctx, fid)
            _, outcome = self._look(ctx, obstacle, reading)
            done = "nothing over the fastener any more"
        else:
            done = f"pushed {obstacle} ({strokes} stroke{'s' if strokes > 1 else ''})"
        if (
            outcome.readings
            and outcome.readings[0].clear_prob is not None
            and outcome.readings[0].clear_prob < 0.5
        ):
            ctx.memory.obstacles[obstacle] = fid
        # what the socket's descent felt lay where the push has just moved things: it no longer holds
        moved = tuple(r.updated(approach_evidence=None) for r in outcome.readings)
        return Outcome(
            outcome.status, reason=f"{done}; {outcome.reason}", readings=moved,
            obstacles=tuple(sorted(ctx.memory.obstacles)),
        )

    @staticmethod
    def _look(ctx: Context, obstacle: str, reading: FastenerReading) -> tuple[LocateResult, Outcome]:
        """Look at the head again (locate's views and report): the view says what is over it now."""
        ctx.memory.obstacles.pop(obstacle, None)
        look = Locate(ctx.backend, ctx.config, ctx.memory)
        result = look.observe(ctx, reading, ctx.config.locate)
        return result, look.report(ctx, reading, result)

    @classmethod
    def stroke_path(
        cls, reading: FastenerReading, centre: FloatArray, normal: FloatArray, direction: FloatArray,
        blob: FloatArray, protrusion: float, *, tool_radius: float = FINGER_RADIUS,
        cover_normal: FloatArray | None = None,
    ) -> StrokePath:
        """Return the stroke: start and end, the height of the tool point over them, and its axis.

        From ``tool_radius`` plus a margin (at least 15 mm) before the obstacle's near side to
        ``MARGIN`` beyond its far side, along ``direction``. Over the head (start and end on the
        head-top plane, at :meth:`_stroke_height`) when the obstacle lies on the head, or when
        its middle stands high enough over the head top that the tool passing over the head meets
        it ``RIDE`` below its middle. Else (a cable on the cover against the head's side, lower
        than its top or not much higher) beside the head (:func:`_side`), on the cover plane
        (``cover_normal``, the drawing's; the head's axis may lean on it), ``RIDE`` below the
        obstacle's middle over the cover: met higher, a round cable lifts the socket on its
        sleeve spring, or the fingers, and the tool rides over it.
        """
        setback = max(0.015, tool_radius + SIDE_MARGIN)
        middle = 0.5 * (_local_top(centre, normal, blob) - protrusion)  # over the head top
        on_head = _on_head(reading, centre, normal, blob)
        if on_head or middle - RIDE >= OVER_HEAD_CLEARANCE:
            along = (blob - centre) @ direction
            # over the head the tool may pass anywhere across it: beside the head, it goes where
            # the obstacle's part over the footprint lies (on the head's line it passed a block
            # 9 mm to the side and moved it not at all)
            shift = np.zeros(3) if on_head else _lateral(centre, normal, direction, blob)
            start = centre + (float(np.min(along)) - setback) * direction + shift
            end = centre + (float(np.max(along)) + MARGIN) * direction + shift
            return StrokePath(start, end, cls._stroke_height(reading, centre, normal, blob), normal)
        plane = normal if cover_normal is None else np.asarray(cover_normal, dtype=np.float64)
        plane = plane / np.linalg.norm(plane)
        base = centre - protrusion * normal  # where the head stands on the cover
        way = direction - (direction @ plane) * plane
        way = way / np.linalg.norm(way)
        along = (blob - base) @ way
        over = _local_top(base, plane, blob)
        side = _side(reading, base, plane, way, blob, tool_radius)
        return StrokePath(
            base + (float(np.min(along)) - setback) * way + side,
            base + (float(np.max(along)) + MARGIN) * way + side,
            max(0.5 * over - RIDE, OVER_COVER),
            plane,
        )

    @staticmethod
    def _stroke_height(reading: FastenerReading, centre: FloatArray, normal: FloatArray,
                       blob: FloatArray) -> float:
        """Return the height over the head top at which a stroke over the head meets the obstacle.

        The obstacle's top is read where it matters, over the tool footprint (:func:`_local_top`).
        Lying on the head, its middle is half that top over the head top. Lying on the cover
        beside the head, its middle is half its height over the cover, and the stroke meets it
        ``RIDE`` lower, never lower than ``OVER_HEAD_CLEARANCE`` (:meth:`stroke_path` sends an
        obstacle that low beside the head instead).
        """
        top = _local_top(centre, normal, blob)
        dims = hex_size(reading.size)
        if _on_head(reading, centre, normal, blob[_near(centre, normal, blob)]):  # on the head itself
            return max(0.004, 0.5 * top)
        middle = 0.5 * (top - dims.height(reading.kind.value))  # of an obstacle on the cover
        return max(OVER_HEAD_CLEARANCE, middle - RIDE)

    def _stroke(
        self, ctx: Context, fid: str, reading: FastenerReading, centre: FloatArray, normal: FloatArray,
        blob: FloatArray,
    ) -> None:
        """Come down beyond the obstacle's near side and push through it, then lift off.

        The path is :meth:`stroke_path`'s, for the mounted tool's radius and the drawing's cover.
        """
        direction = self._direction(ctx, fid, centre, normal, blob)
        top = float(np.max((blob - centre) @ normal))
        protrusion = ctx.memory.of(fid).protrusion or hex_size(reading.size).height(reading.kind.value)
        drawing = next((p for p in ctx.backend.priors() if p.fastener_id == fid), None)
        cover = None if drawing is None else rotation_matrix(drawing.nominal_pose.orientation)[:, 2]
        radius = tool_radius(ctx.backend.mounted_tool(), reading.size)
        path = self.stroke_path(reading, centre, normal, direction, blob, protrusion,
                                tool_radius=radius, cover_normal=cover)
        start, end, height, axis = path
        base = frame_from_normal(axis)
        yaw = math.atan2(float(direction @ base[:, 1]), float(direction @ base[:, 0]))
        transit(ctx.guard, coaxial(start, axis, yaw, height), approach=top + 0.03)
        try:
            ctx.guard.move(coaxial(end, axis, yaw, height), speed=0.05)
        except ProtectiveStopError:
            x, y, z = (float(c) for c in direction)
            ctx.memory.of(fid).push_blocked.append((x, y, z))
            raise
        ctx.guard.move(coaxial(end, axis, yaw, top + 0.04), speed=0.1)
        ctx.sample_forces()

    def _obstacle_points(
        self, ctx: Context, centre: FloatArray, normal: FloatArray, stud: float = 0.0,
        ring: tuple[float, float, float] | None = None, fid: str = "",
    ) -> FloatArray | None:
        """Return the obstacle's world points above the head top, from one depth frame.

        Only what reaches the tool footprint counts: the connected regions of the image standing
        more than ``ABOVE`` over the head top that come within ``NEAR_FOOTPRINT`` of its axis. A
        neighbour's taller head or a nut's stud elsewhere in the view is another region (it would
        raise the stroke over the obstacle); a nut's own stud (inside ``stud``) is left out. With
        a nut's finger ``ring`` (inner and outer radius, and the height over the head top that
        the fingers come down to), what stands above that height in the ring counts as well, but
        for the heads of the fastener ``fid``'s neighbours (:meth:`_neighbours`), which a ring
        in a dense pack reaches.
        """
        cfg = ctx.config.locate
        mount = measured_camera_mount(ctx.backend)
        transit(ctx.guard, viewing_pose(centre, normal, cfg.standoff + 0.05, mount), approach=0.03)
        frame = calibrated(ctx.backend.camera_frame(*cfg.frame_size), cfg.pixel_offset)
        ctx.recorder.image("push", frame)
        u, v, d = project(frame, centre)
        radius = focal(frame.intrinsics) * 0.06 / d
        h, w = frame.depth.shape
        box = (
            max(0, int(u - radius)),
            max(0, int(v - radius)),
            min(w, int(u + radius)),
            min(h, int(v + radius)),
        )
        points, valid = deproject(frame.depth, frame.intrinsics, box)
        world = np.zeros(points.shape, dtype=np.float64)
        world[valid] = to_world(frame, points[valid])
        rel = world - centre
        height = rel @ normal
        radial = np.linalg.norm(rel - height[..., None] * normal, axis=-1)
        above = valid & (height > ABOVE) & (radial >= stud)
        reach = NEAR_FOOTPRINT
        if ring is not None:
            inner, outer, floor = ring
            beside = valid & (radial >= inner) & (radial <= outer) & (height > floor)
            for place, radius in self._neighbours(ctx, fid):  # a neighbour's head is no obstacle
                rel_n = world - place
                across = rel_n - (rel_n @ normal)[..., None] * normal
                beside &= np.linalg.norm(across, axis=-1) > radius
            above |= beside
            reach = max(reach, outer)
        regions, _ = ndimage.label(above, structure=np.ones((3, 3), dtype=bool))
        touching = np.unique(regions[above & (radial <= reach)])
        keep = np.isin(regions, touching[touching > 0])
        return np.asarray(world[keep], dtype=np.float64)

    @staticmethod
    def _neighbours(ctx: Context, fid: str) -> list[tuple[FloatArray, float]]:
        """Return the other fasteners' head centres still on the pack, with the radius their heads take.

        Where a fastener was located its estimate is used, else the drawing's; the radius is its
        corner radius plus ``NEIGHBOUR_MARGIN`` and the estimate's 1σ. The fingers' ring of a
        nut in a dense pack reaches a neighbour's head (M6 nuts 25 mm apart beside an M10 head),
        which the grasp keeps its fingers from (explore's ``keepouts``) and push must not stroke at.
        """
        return [
            (place, hex_size(prior.size).corner_radius + NEIGHBOUR_MARGIN + std)
            for prior, place, std in neighbours(ctx, fid)
        ]

    def _direction(
        self, ctx: Context, fid: str, centre: FloatArray, normal: FloatArray, blob: FloatArray
    ) -> FloatArray:
        """Return the in-plane push direction: away from the fastener, sweeping over no other fastener.

        A direction that sweeps past another fastener costs less than one that pushes the
        obstacle's centre back across the fastener's own axis: a block lying beside a head,
        pushed towards it, wedges against the head and never leaves the footprint.
        """
        base = frame_from_normal(normal)
        offset = blob.mean(axis=0) - centre
        others = [np.asarray(p.nominal_pose.position) for p in ctx.backend.priors() if p.fastener_id != fid]
        blocked = [np.asarray(b) for b in ctx.memory.of(fid).push_blocked]
        best, best_score = base[:, 0], -math.inf
        for k in range(8):
            angle = k * math.pi / 4
            d = math.cos(angle) * base[:, 0] + math.sin(angle) * base[:, 1]
            along = (blob - centre) @ d
            extent = float(np.max(along)) + MARGIN
            # where the pushed obstacle's far edge ends, plus the reach of a tool working beside it
            far = extent + float(np.max(along) - np.min(along)) + TOOL_REACH
            score = float(offset @ d) * 10 - extent
            score -= 1000.0 * sum(float(b @ d) > BLOCKED_COS for b in blocked)
            if float(offset @ d) < -CROSSING:  # it would push the obstacle over or against the head
                score -= 500.0
            for other in others:
                rel = other - centre
                t = float(rel @ d)
                if -0.02 < t < far and np.linalg.norm(rel - t * d - (rel @ normal) * normal) < KEEP_OUT:
                    score -= 100.0
            if score > best_score:
                best, best_score = d, score
        return np.asarray(best, dtype=np.float64)


def _forget(ctx: Context, fid: str) -> None:
    """Forget where the fingers met something beside the nut ``fid``: a push moves it from there."""
    notes = ctx.memory.of(fid)
    notes.finger_blocked.clear()
    notes.grasp_stops = 0


def finger_ring(reading: FastenerReading) -> tuple[float, float, float]:
    """Return where a nut's open fingers come down: inner and outer radius (m), and the grasp depth.

    The depth is a height over the head top (negative: half the nut's height down), raised by
    ``FINGER_FLOOR`` so that the cover and the nut's own flanks never count.
    """
    dims = hex_size(reading.size)
    inner = (dims.s + OPEN_MARGIN) / 2
    return inner, inner + 2 * FINGER_RADIUS + 0.001, -0.5 * dims.m + FINGER_FLOOR


def _near(centre: FloatArray, normal: FloatArray, blob: FloatArray) -> NDArray[np.bool_]:
    """Return which of the obstacle's points lie within ``NEAR_FOOTPRINT`` of the axis."""
    return np.asarray(_radial(centre, normal, blob) <= NEAR_FOOTPRINT)


def _radial(centre: FloatArray, normal: FloatArray, blob: FloatArray) -> FloatArray:
    """Return each point's distance from the axis through ``centre`` along ``normal``."""
    rel = blob - centre
    return np.asarray(np.linalg.norm(rel - np.outer(rel @ normal, normal), axis=1), dtype=np.float64)


def _local_top(centre: FloatArray, normal: FloatArray, blob: FloatArray) -> float:
    """Return the obstacle's top over ``centre`` along ``normal``, read over the tool footprint.

    The cable that crosses the footprint may climb onto a taller head 5 cm on; that is not
    the height where the tool meets it. With nothing near the axis, the whole obstacle's top.
    """
    heights = (blob - centre) @ normal
    near = _near(centre, normal, blob)
    return float(np.max(heights[near] if near.any() else heights))


def _lateral(centre: FloatArray, normal: FloatArray, direction: FloatArray, blob: FloatArray) -> FloatArray:
    """Return the offset across ``direction`` to the median of the obstacle's part over the footprint."""
    across = np.cross(normal, direction)
    near = _near(centre, normal, blob)
    lateral = (blob[near] if near.any() else blob) - centre
    return np.asarray(float(np.median(lateral @ across)) * across, dtype=np.float64)


def _on_head(reading: FastenerReading, centre: FloatArray, normal: FloatArray, blob: FloatArray) -> bool:
    """Return whether some of the obstacle lies over the head itself (within the flats)."""
    return bool(np.any(_radial(centre, normal, blob) < hex_size(reading.size).s / 2))


def _side(
    reading: FastenerReading, centre: FloatArray, normal: FloatArray, direction: FloatArray, blob: FloatArray,
    tool_radius: float = FINGER_RADIUS,
) -> FloatArray:
    """Return the offset across ``direction`` that takes a tool of ``tool_radius`` past the head's corners.

    Of the two sides, the one where more of what stands over the tool footprint lies: the tool
    pushes that (a block beside the head, off to one side, is missed by a stroke on the other).
    The stroke starts behind the whole obstacle, so it never comes down on it.
    """
    across = np.cross(normal, direction)
    offset = hex_size(reading.size).corner_radius + tool_radius + SIDE_MARGIN
    inside = ((blob - centre) @ across)[_near(centre, normal, blob)]
    sign = 1.0 if int(np.sum(inside > 0)) >= int(np.sum(inside < 0)) else -1.0
    return np.asarray(sign * offset * across, dtype=np.float64)


def tool_radius(tool: ToolName, size: str) -> float:
    """Return the radius (m) of the tool end that leads a stroke: a socket's, or the closed fingers'."""
    return hex_size(size).socket_radius if is_spindle(tool) else FINGER_RADIUS
