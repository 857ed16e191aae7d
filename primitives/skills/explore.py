"""explore: tactile exploration of a nut with the closed gripper fingers (tactile paper, Algorithm 1).

The closed fingers come down beside the nut and move towards its located
centre from several directions, stopping on contact (the force guard plays the
role of τ > τ_max); each stop is a point of P. The fingers lie along the probing
direction, so one round finger leads and its centre is the point: P is then the
nut's hexagon grown by the finger radius, which keeps the hexagon's orientation.
The contour fit (:func:`~primitives.perception.nut_contour.fit_hex_contour`:
Pratt circle and scaled ICP on the hypotrochoid, Algorithm 2 steps 1–4, refined
on the finger's contact model) gives centre, flat direction and size; the fit's
covariance grounds explored.

No size prior: the drawing's size is only checked against at the end. The first
touch starts outside the corner circle of the largest ISO nut; a stop at d from
the located centre bounds the nut's corner circle by (d − r)·2/√3 (the flank lies
between the apothem and the corner from the centre), so every later touch starts
just outside that bound. Between touches the fingers back off 3.5 mm, go out and
up at once, round the nut just above its top face (the wrist turning them at its
rated speed) and down and in at once, unless a neighbour is in the way; then they
lift and come down again from a transit.

How the fingers meet the nut follows from the simulated contact (the top of
sim/backend.py: "contact is stiff"): with the fingers side by side across the
probing direction both touch the flank at once and the first contact step
peaked above 100 N at 10 mm/s, over the skill's 80 N limit (docs/safety.md);
one leading finger meeting the flank 2.5 mm below the top face (below the
hull's 1 mm rounded edge and the located height's error) at the explore limit's
5 mm/s touch speed stays under it (5 N per mm/s, primitives/limit_table.py).
Directions whose fingers would come down on or sweep into a neighbouring
fastener are left out. Where the first touch's fingers come down on, or run into,
something that is not the nut (a cable lying beside it), that place is kept out of
too and the first touch is made from another direction (up to FIRST_TOUCHES).

Eight directions 45° apart, not seven: the outline's radius as seen from the centre varies with
the hexagon's sixfold symmetry, and sampled at N equally spaced directions that sixth harmonic
shows up as harmonic 6 mod N. At N = 7 it is harmonic −1, exactly what a shift of the centre
does, so turning the hexagon and moving its centre fit seven touches alike: on an M6 (whose
outline grown by the 5 mm finger is nearly round, all sixth harmonic) the flats came out 6–13°
off. At N = 8 it is harmonic 2, which neither the centre nor the size can mimic.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from domain.errors import ProtectiveStopError
from domain.frames import frame_from_normal, pose_at, rotation_matrix
from domain.geometry import Pose
from domain.iso_hex import ISO_SIZES, hex_size
from domain.observation import FastenerReading
from domain.outcome import Outcome, OutcomeStatus
from domain.robot_backend import WRIST_SPEED, FastenerPrior, ToolName
from primitives.motion.approach import coaxial
from primitives.motion.transit import transit
from primitives.perception.nut_contour import ContourFit, fit_hex_contour, identify_nut
from primitives.primitive import Context, Primitive

FloatArray = NDArray[np.float64]
FINGER_RADIUS = 0.005  # m, the gripper's round fingers
CANDIDATES = 24  # probe directions considered, 15° apart
PROBES = 8  # directions probed, 45° apart where free (see below: not 7)
MIN_CONTACTS = 6  # the fit has four parameters; two more to check it
CONTACT_N = 4.0  # N, the force guard of every probe move
PROBE_DEPTH = 0.0025  # m below the located top face (at most half the nut's height)
# m further down for one more first touch after one passed over the nut untouched: a stud proud of a
# small nut can take locate's depth up with it (the ring round an M5's stud is 1.5 mm wide; located
# 2.7 mm above the nut with a stud 4 mm proud), and the fingers then sweep over the nut's top
STUD_ALLOWANCE = 0.003
# m further down, with the top moved down as much, for one more contour after the first read another
# nut's flats than the drawing's, or none: touches just under the top face graze its edge, rounded by
# the contact hull's 1 mm margin (sim/backend.py), and read small. Half the grasp's depth on an M5 (its
# nut 4.7 mm high, ISO 4032) stays on the flank whether the top was located high or not
GRAZE_ALLOWANCE = 0.0015
TOUCH_SPEED = 0.005  # m/s over the last millimetres before the nut: the explore limit's touch speed
RETREAT_SPEED = 0.02  # m/s back off a contact (away from it: the near-work speed, not the touch's)
# m backed off a contact before going round: the next touch starts from where the fingers come down
# (``reach``), so the first touch, which starts outside the largest ISO nut, does not go all the way
# back out; more than the 3 mm within which the backend holds the fingers to the near-work speed
RETREAT = 0.0035
GAP = 0.0008  # m between the leading finger and the corner circle's bound where the slow touch starts
CENTRE_SLACK = 0.0003  # m of the located centre's error allowed for at least (else 3 σ of it)
DESCENT = 0.006  # m further out where the fingers come down and go round: > the 3 mm the backend keeps
ROUND_STEP = math.radians(26.0)  # rad of the way round per straight move (its chord stays clear)
ROUND_HEIGHT = 0.004  # m above the top face where the fingertips go round the nut
ROUND_SPEED = 0.25  # m/s round the nut, in free air over its top face
# m/s of the moves off and back to the flank. The backend holds a move to the near-work speed until it
# can fast-forward ten steps of it and stay 3 mm clear (sim/backend.py, MIN_SKIP): at 0.25 m/s that
# needs 5.5 mm of clearance, at 0.1 m/s 4 mm, and the fingers start 3.5 mm off the flank
LEAVE_SPEED = 0.1
NEIGHBOUR_MARGIN = 0.001  # m kept from a neighbour's corner circle beyond its position's 1-σ
NEIGHBOUR_DEPTH = 0.02  # m along the normal within which another fastener can be in the fingers' way
CLOSED = 0.0005  # m of finger opening that counts as closed
CLOSE_WAITS = 10  # 0.1 s waits for the fingers to close
MAX_SIZE_ERROR = 0.001  # m of width across flats between the fit and the nearest ISO size
FIRST_TOUCHES = 3  # directions tried for the first touch when the fingers meet something else
BLOCKED_MARGIN = 0.008  # m kept from where the fingers met something that is not the nut
STRAY_MARGIN = 0.001  # m beyond the nearest stop's corner circle at which a stop is not on the nut
LARGEST_CORNER = max(size.corner_radius for size in ISO_SIZES.values())  # m: no size prior


@dataclass(frozen=True)
class Keepout:
    """A disc in the probe plane the fingers must stay out of: a neighbour's corner circle and margin."""

    centre: FloatArray  # (2,) m, relative to the located top centre
    radius: float


class Explore(Primitive):
    """Probe the nut's flanks with the closed fingers and fit its contour."""

    name = "explore"
    tool = ToolName.GRIPPER

    def _run(self, ctx: Context) -> Outcome:
        try:
            return self._explore(ctx)
        except ProtectiveStopError:
            # the fingers met something hard going in, round or back out (a neighbour, a cable
            # beside the nut): the next explore keeps out of where they stopped, else it would
            # probe the same directions and stop the same way
            here = np.asarray(ctx.backend.tool_pose().position, dtype=np.float64)
            note_finger_block(ctx, ctx.args[0], here)
            raise

    def _explore(self, ctx: Context) -> Outcome:
        reading = ctx.reading(ctx.args[0])
        if reading.pose is None:
            return Outcome(OutcomeStatus.FAILED, reason=f"{reading.fastener_id} is not located")
        top = np.asarray(reading.pose.position, dtype=np.float64)
        normal = rotation_matrix(reading.pose.orientation)[:, 2]
        base = frame_from_normal(normal)
        ctx.guard.grip(0.0, ctx.config.min_nut_grip)  # the fingers close on the way (no size prior)
        slack = max(CENTRE_SLACK, 3.0 * (reading.pose_std_mm or 0.0) * 1e-3)
        probe = _Probe(ctx, top, normal, base, LARGEST_CORNER, _gap(reading), slack, 0.0, PROBE_DEPTH)
        around = keepouts(ctx, reading, top, normal, base) + finger_blocks(ctx, reading, top, normal, base)
        contour = self._contour(ctx, reading, probe, around)
        if isinstance(contour, Outcome):
            return contour
        fit, lowered, beside = contour
        found = identify_nut(2 * fit.apothem, MAX_SIZE_ERROR)
        if found is None or found.name != reading.size:
            # touches on the top face's rounded edge read a smaller hexagon, or none: a stud proud of a
            # small nut takes locate's depth up with it (an M5 on a wall located 2.3 mm high had its
            # flanks grazed 0.2 mm below the top, and read an M6's, an M10's and an M14's flats)
            read = "no ISO nut" if found is None else f"an {found.name}"
            probe.depth += GRAZE_ALLOWANCE
            probe.corner, probe.down_at, probe.blocked = LARGEST_CORNER, None, None
            again = self._contour(ctx, reading, probe, around)
            if isinstance(again, Outcome):
                return again
            fit, deeper, beside = again
            lowered += GRAZE_ALLOWANCE + deeper
            beside += f"; the contour at the located depth read {read}'s flats"
        if lowered:  # the nut's top face lies lower than located: the grasp goes down from there
            beside += f"; touched {round(lowered * 1000, 1):g} mm lower than located (top moved down as much)"
        return _report(ctx, reading, fit, top - lowered * normal, normal, base, beside)

    def _contour(
        self, ctx: Context, reading: FastenerReading, probe: _Probe, around: list[Keepout]
    ) -> Outcome | tuple[ContourFit, float, str]:
        """Touch the nut from every free direction at the probe's depth and fit its contour.

        Return the fit, how much lower than the probe's depth the touches had to go (a first touch
        that passed over the nut untouched goes once more, ``STUD_ALLOWANCE`` lower) and what was
        left out; or the failed outcome.
        """
        top = probe.top
        points: list[FloatArray] = []
        first = 0.0
        for _ in range(FIRST_TOUCHES):
            free = first_direction(probe, around, ctx.memory.of(reading.fastener_id).yaw)
            if free is None:
                return Outcome(OutcomeStatus.FAILED, reason="no free direction to touch the nut from")
            first = free
            transit(ctx.guard, probe.at(first, probe.reach(), 0.01), approach=0.03)
            probe.offset = _wait_closed(ctx)
            points = [p for p in (probe.touch(first, around),) if p is not None]
            if points or probe.blocked is None:
                break
            # the fingers met something that is not the nut (a cable beside it): keep out of it
            note_finger_block(ctx, reading.fastener_id, probe.blocked)
            around.append(Keepout(in_plane(probe.blocked, top, probe.base), FINGER_RADIUS + BLOCKED_MARGIN))
            probe.blocked, probe.down_at = None, None
        lowered = 0.0
        if not points and probe.blocked is None:  # passed over the nut untouched: try lower once
            probe.depth += STUD_ALLOWANCE
            lowered = STUD_ALLOWANCE
            probe.down_at = None
            points = [p for p in (probe.touch(first, around),) if p is not None]
        if not points:
            probe.lift()
            lower = f" (nor {STUD_ALLOWANCE * 1000:.0f} mm lower)" if lowered else ""
            return Outcome(OutcomeStatus.FAILED, reason=f"the first touch found no nut{lower}")
        angles = probe_directions(probe.corner, probe.outer(), around, first)
        spare = [a for a in free_directions(probe.corner, probe.outer(), around, first) if a not in angles]
        probed = [first]
        for angle in angles[1:]:
            probed.append(angle)
            if (point := probe.touch(angle, around)) is not None:
                points.append(point)
        strays = 0
        for _ in range(FIRST_TOUCHES):
            for angle in spare:
                if len(points) >= MIN_CONTACTS:
                    break
                probed.append(angle)
                if (point := probe.touch(angle, around)) is not None:
                    points.append(point)
            stray = off_nut(np.asarray(points), probe.slack)
            if not stray.any():
                break
            points = _leave_out(ctx, reading.fastener_id, probe, points, stray, around)
            strays += int(stray.sum())
            still = free_directions(probe.corner, probe.outer(), around, first)
            spare = [a for a in still if a not in probed]
        probe.lift()
        beside = f"; {strays} stop(s) on something beside the nut left out" if strays else ""
        if len(points) < MIN_CONTACTS:
            why = f"only {len(points)} contacts with the nut from {len(probed)} free directions{beside}"
            return Outcome(OutcomeStatus.FAILED, reason=why)
        return fit_hex_contour(np.asarray(points), FINGER_RADIUS), lowered, beside


def _leave_out(
    ctx: Context, fid: str, probe: _Probe, points: list[FloatArray], stray: NDArray[np.bool_],
    around: list[Keepout],
) -> list[FloatArray]:
    """Return the stops on the nut; keep the fingers out of the ``stray`` ones from now on.

    A stop farther out than the nut's corner circle met something lying beside it (a cable
    against its flank): it is remembered (skill memory, for the grasp too) and kept out of.
    """
    for point in (p for p, off in zip(points, stray, strict=True) if off):
        world = probe.top + probe.base[:, :2] @ point - probe.depth * probe.normal
        note_finger_block(ctx, fid, world)
        around.append(Keepout(point, FINGER_RADIUS + BLOCKED_MARGIN))
    return [p for p, off in zip(points, stray, strict=True) if not off]


def off_nut(points: FloatArray, slack: float) -> NDArray[np.bool_]:
    """Return which finger-centre stops (m, about the located centre) lie beyond the nut's corner circle.

    A finger on a flank stops between the apothem and the corner circle from the true centre (which
    is within ``slack`` of the located one), grown by the finger's radius; the nearest stop bounds
    the apothem, so no stop on the nut lies farther out than that apothem's corner circle
    (2/√3 of it) plus ``STRAY_MARGIN`` for the contact model and the rounded corners.
    """
    if len(points) == 0:
        return np.zeros(0, dtype=bool)
    radii = np.linalg.norm(points, axis=1)
    apothem = float(radii.min()) + slack - FINGER_RADIUS
    corner = apothem * 2.0 / math.sqrt(3.0) + slack + FINGER_RADIUS + STRAY_MARGIN
    return np.asarray(radii > corner)


def _wait_closed(ctx: Context) -> float:
    """Wait until the fingers are closed; return each finger centre's offset from the tool point (m)."""
    for _ in range(CLOSE_WAITS):
        if ctx.backend.gripper().width < CLOSED:
            break
        ctx.backend.wait(0.1)
    return FINGER_RADIUS + ctx.backend.gripper().width / 2


def _gap(reading: FastenerReading) -> float:
    """Return the slow-touch gap: the nominal one, or three of the located pose's σ if larger."""
    std = (reading.pose_std_mm or 0.0) * 1e-3
    return max(GAP, 3.0 * std)


def _direction(angle: float) -> FloatArray:
    return np.array([math.cos(angle), math.sin(angle)])


@dataclass
class _Probe:
    """One nut's probing geometry: where the closed fingers come down, start touching and stop."""

    ctx: Context
    top: FloatArray
    normal: FloatArray
    base: FloatArray
    corner: float  # m, bound on the nut's corner circle about the located centre (shrinks on contact)
    gap: float
    slack: float  # m, the located centre's error allowed for
    offset: float  # m, each closed finger's centre from the tool point
    depth: float  # m below the top face where the fingers touch the flank
    down_at: float | None = None  # the direction whose slow-touch start the fingers are down at
    blocked: FloatArray | None = None  # world point where the fingers last stopped on something not the nut

    def slow_start(self) -> float:
        """Return the tool point's distance from the centre where the slow touch starts."""
        return self.corner + FINGER_RADIUS + self.gap + self.offset

    def reach(self) -> float:
        """Return the tool point's distance from the centre where the fingers come down."""
        return self.slow_start() + DESCENT

    def outer(self) -> float:
        """Return the outermost finger centre's distance from the centre while probing."""
        return self.reach() + self.offset

    def at(self, angle: float, distance: float, height: float) -> Pose:
        """Return the tool pose ``distance`` out along ``angle``, the fingers along it (the inner leads)."""
        out = math.cos(angle) * self.base[:, 0] + math.sin(angle) * self.base[:, 1]
        return coaxial(self.top + distance * out, self.normal, angle, height)

    def touch(self, angle: float, around: list[Keepout]) -> FloatArray | None:
        """Probe along ``angle`` (from the centre outward); return the leading finger's centre at contact."""
        guard = self.ctx.guard
        if not self._go_round(angle, around):
            self.lift()
            transit(guard, self.at(angle, self.reach(), 0.01), approach=0.03)
            down = guard.move(self.at(angle, self.reach(), -self.depth), speed=0.05, force_limit=CONTACT_N)
            if down.stopped_by_force:  # it came down on something: no probe from here
                self.blocked = np.asarray(down.pose.position, dtype=np.float64)
                self.lift()
                return None
            start = self.at(angle, self.slow_start(), -self.depth)
            early = guard.move(start, speed=0.02, force_limit=CONTACT_N)
            if early.stopped_by_force:  # something nearer than the slow start: not the nut's flank
                self.blocked = np.asarray(early.pose.position, dtype=np.float64)
                self.lift()
                return None
        self.down_at = angle
        end = self.at(angle, self.offset, -self.depth)  # the leading finger on the axis: never reached
        result, _ = guard.touch(
            end, CONTACT_N, speed=TOUCH_SPEED, retreat_speed=RETREAT_SPEED, retreat=RETREAT
        )
        self.ctx.sample_forces()
        if not result.stopped_by_force:
            self.lift()
            return None
        lead = np.asarray(result.pose.position, dtype=np.float64) - self.top
        lead = np.array([float(lead @ self.base[:, 0]), float(lead @ self.base[:, 1])])
        point = lead - self.offset * _direction(angle)
        # the flank lies between the apothem and the corner from the centre: the corner circle is
        # at most (d − r)·2/√3 from the true centre, which is within the slack of the located one
        bound = (float(np.linalg.norm(point)) + self.slack - FINGER_RADIUS) * 2.0 / math.sqrt(3.0)
        self.corner = min(self.corner, bound + self.slack)
        return point

    def _go_round(self, angle: float, around: list[Keepout]) -> bool:
        """Go round the nut, over its top face, to ``angle``'s slow start if the way is clear; say if done."""
        if self.down_at is None:
            return False
        here = np.asarray(self.ctx.backend.tool_pose().position, dtype=np.float64) - self.top
        radius0 = float(np.hypot(here @ self.base[:, 0], here @ self.base[:, 1]))
        turn = (angle - self.down_at + math.pi) % (2 * math.pi) - math.pi
        steps = max(1, math.ceil(abs(turn) / ROUND_STEP))
        # out and up at once to where the fingers came down (clear of the nut by more than the
        # backend's 3 mm) over the top face's height, round, and down and in at once to the slow
        # start: the backend holds the fingers to the near-work speed while they are within 3 mm of
        # the nut or of the cover, and going out and in at the probe depth kept them that near a
        # small nut's cover all the way (an M5's touches took 2.5 s each). Outside the slow start
        # the fingers are outside the nut's corner circle at any height.
        way = [(self.down_at, radius0, -self.depth)]
        way += [(self.down_at + turn * k / steps, self.reach(), ROUND_HEIGHT) for k in range(steps + 1)]
        way += [(angle, self.slow_start(), -self.depth)]
        fingers = [
            [(r + sign * self.offset) * _direction(a) for a, r, _ in way] for sign in (-1.0, 1.0)
        ]
        for path in fingers:
            for p, q in zip(path, path[1:], strict=False):
                if any(clearance((p, q), k) < 0.0 for k in around):
                    return False
        last = len(way) - 1
        for k, (direction, radius, height) in enumerate(way[1:], start=1):
            target = self.at(direction, radius, height)
            # beside the nut (leaving it, coming back) at LEAVE_SPEED; over it, in free air, at
            # ROUND_SPEED with the wrist turning the fingers round at its rated speed
            speed = LEAVE_SPEED if k in (1, last) else ROUND_SPEED
            moved = self.ctx.guard.move(target, speed=speed, force_limit=CONTACT_N, turn_speed=WRIST_SPEED)
            if moved.stopped_by_force:
                return False
        return True

    def lift(self) -> None:
        """Lift the fingers clear of the nut's top, straight up from where they are."""
        if self.down_at is None:
            return
        here = np.asarray(self.ctx.backend.tool_pose().position, dtype=np.float64)
        up = here + (self.depth + 0.01) * self.normal
        pose = self.ctx.backend.tool_pose()
        self.ctx.guard.move(Pose((float(up[0]), float(up[1]), float(up[2])), pose.orientation), speed=0.05,
                            force_limit=1e4)
        self.down_at = None


def keepouts(
    ctx: Context, reading: FastenerReading, top: FloatArray, normal: FloatArray, base: FloatArray
) -> list[Keepout]:
    """Return the other fasteners near the probe plane, located where seen, else where the drawing says."""
    found = []
    for prior, position, std in neighbours(ctx, reading.fastener_id):
        if abs(float((position - top) @ normal)) > NEIGHBOUR_DEPTH:
            continue
        centre = in_plane(position, top, base)
        radius = hex_size(prior.size).corner_radius + FINGER_RADIUS + NEIGHBOUR_MARGIN + std
        found.append(Keepout(centre, radius))
    return found


def neighbours(ctx: Context, fastener_id: str) -> list[tuple[FastenerPrior, FloatArray, float]]:
    """Return the other fasteners still on the pack: their drawing, head centre and its 1σ (m).

    The centre is the located estimate where one was made, else the drawing's pose (with the
    drawing's error as its 1σ).
    """
    found = []
    for prior in ctx.backend.priors():
        seen = ctx.observation.fasteners.get(prior.fastener_id)
        if prior.fastener_id == fastener_id or (seen is not None and seen.in_bin):
            continue
        if seen is not None and seen.pose is not None and seen.pose_std_mm is not None:
            pose, std = seen.pose, seen.pose_std_mm * 1e-3
        else:
            pose, std = prior.nominal_pose, ctx.config.locate.prior_std
        found.append((prior, np.asarray(pose.position, dtype=np.float64), std))
    return found


def _candidates(start: float) -> list[float]:
    """Return the :data:`CANDIDATES` directions round the nut, from ``start`` on."""
    return [start + 2 * math.pi * k / CANDIDATES for k in range(CANDIDATES)]


def _free(inner: float, outer: float, angle: float, around: list[Keepout]) -> bool:
    """Return whether fingers sweeping ``inner``–``outer`` (m from the centre) along ``angle`` stay clear."""
    out = _direction(angle)
    return all(clear_of((inner * out, outer * out), k) for k in around)


def first_direction(probe: _Probe, around: list[Keepout], side_yaw: float | None) -> float | None:
    """Return the free direction farthest from every neighbour for the first touch (None: none free).

    With the hex yaw the camera saw (``side_yaw``, a side's direction), the six flat normals are
    the candidates: a touch square on a flat stops at the apothem, so it bounds the corner circle
    tightly for the touches after it.
    """
    inner, outer = probe.corner, probe.reach() + FINGER_RADIUS + 0.001  # the closed fingers' offset
    if side_yaw is not None:
        flats = [side_yaw + math.pi / 2 + k * math.pi / 3 for k in range(6)]
        free = [a for a in flats if _free(inner, outer, a, around)]
    if side_yaw is None or not free:
        free = [a for a in _candidates(0.0) if _free(inner, outer, a, around)]

    def margin(angle: float) -> float:
        out = _direction(angle)
        return min((clearance((inner * out, outer * out), k) for k in around), default=math.inf)

    return max(free, key=margin) if free else None


def free_directions(inner: float, outer: float, around: list[Keepout], start: float = 0.0) -> list[float]:
    """Return every candidate direction from ``start`` on whose fingers keep out of ``around``."""
    return [a for a in _candidates(start) if _free(inner, outer, a, around)]


def probe_directions(inner: float, outer: float, around: list[Keepout], start: float = 0.0) -> list[float]:
    """Return up to :data:`PROBES` directions spread round the nut whose fingers keep out of ``around``.

    Along a direction the finger centres sweep the segment from ``inner`` to ``outer`` (m from
    the nut's centre). Every third candidate from ``start`` on is taken where free; a blocked one
    is replaced by a free neighbouring candidate 15° to either side. The directions come in order
    round the nut from ``start``.
    """
    candidates = _candidates(start)
    free = [_free(inner, outer, a, around) for a in candidates]
    chosen: list[float] = []
    for k in range(0, CANDIDATES, CANDIDATES // PROBES):
        for j in (k, k + 1, k - 1):
            j %= CANDIDATES
            if free[j] and candidates[j] not in chosen:
                chosen.append(candidates[j])
                break
    return sorted(chosen, key=lambda a: (a - start) % (2 * math.pi))


def clear_of(segment: tuple[FloatArray, FloatArray], keepout: Keepout) -> bool:
    """Return whether the fingers sweeping ``segment`` (their centres) stay out of ``keepout``."""
    return clearance(segment, keepout) >= 0.0


def finger_blocks(
    ctx: Context, reading: FastenerReading, top: FloatArray, normal: FloatArray, base: FloatArray
) -> list[Keepout]:
    """Return where the fingers met something not the nut on earlier tries, as keepouts in the probe plane."""
    found = []
    for point in ctx.memory.of(reading.fastener_id).finger_blocked:
        position = np.asarray(point, dtype=np.float64)
        if abs(float((position - top) @ normal)) > NEIGHBOUR_DEPTH:
            continue
        found.append(Keepout(in_plane(position, top, base), FINGER_RADIUS + BLOCKED_MARGIN))
    return found


def note_finger_block(ctx: Context, fastener_id: str, point: FloatArray) -> None:
    """Remember a world point where the fingers met something that is not the nut (skill memory)."""
    ctx.memory.of(fastener_id).finger_blocked.append((float(point[0]), float(point[1]), float(point[2])))


def in_plane(point: FloatArray, top: FloatArray, base: FloatArray) -> FloatArray:
    """Return a world point's coordinates in the probe plane (m, about the located centre)."""
    delta = point - top
    return np.array([float(delta @ base[:, 0]), float(delta @ base[:, 1])])


def clearance(segment: tuple[FloatArray, FloatArray], keepout: Keepout) -> float:
    """Return how far (m) finger centres anywhere on ``segment`` stay outside ``keepout`` (< 0: inside)."""
    a, b = segment
    ab = b - a
    length = float(ab @ ab)
    t = float(np.clip((keepout.centre - a) @ ab / length, 0.0, 1.0)) if length > 0 else 0.0
    return float(np.linalg.norm(a + t * ab - keepout.centre)) - keepout.radius


def _report(
    ctx: Context, reading: FastenerReading, fit: ContourFit, top: FloatArray, normal: FloatArray,
    base: FloatArray, beside: str = "",
) -> Outcome:
    """Turn the contour fit into a reading; a contour that is no ISO nut, or not the drawing's, fails.

    The size is the ISO size nearest the fitted width across flats (no size prior); the drawing's
    size is only checked against it.
    """
    width = 2 * fit.apothem
    ctx.recorder.sample(explore_rms_mm=fit.rms * 1000, explore_width_mm=width * 1000)
    summary = (
        f"{fit.inliers}/{fit.contacts} contacts on a {width * 1000:.1f} mm hexagon"
        f" (rms {fit.rms * 1000:.2f} mm){beside}"
    )
    found = identify_nut(width, MAX_SIZE_ERROR)
    if found is None or not math.isfinite(fit.centre_std):
        return Outcome(OutcomeStatus.FAILED, reason=f"{summary}: the flats of no ISO nut")
    if found.name != reading.size:
        why = f"{summary}: an {found.name} nut's flats, not the drawing's {reading.size}"
        return Outcome(OutcomeStatus.FAILED, reason=why)
    world = top + fit.centre[0] * base[:, 0] + fit.centre[1] * base[:, 1]
    # the skills' yaw (locate's) is a side's direction: 90° from the flat's normal the fit gives
    side = (fit.yaw + math.pi / 2 + math.pi / 6) % (math.pi / 3) - math.pi / 6
    ctx.memory.of(reading.fastener_id).yaw = side
    std_mm = fit.centre_std * 1000
    updated = reading.updated(pose=pose_at(world, frame_from_normal(normal, side)), explored_std_mm=std_mm)
    shift = float(np.linalg.norm(fit.centre)) * 1000
    reason = f"{summary}, an {found.name} nut; centre moved {shift:.2f} mm; σ={std_mm:.2f} mm"
    return Outcome(OutcomeStatus.SUCCEEDED, reason=reason, readings=(updated,))
