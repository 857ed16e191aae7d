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

How the fingers meet the nut follows from the simulated contact (the top of
sim/backend.py: "contact is stiff"): with the fingers side by side across the
probing direction both touch the flank at once and the first contact step
peaked above 100 N at 10 mm/s, over the skill's 80 N limit (docs/safety.md);
one leading finger meeting the flank 2.5 mm below the top face (below the
hull's 1 mm rounded edge and the located height's error) at 3 mm/s stayed
under 35 N. Directions whose fingers would come down on or sweep into a
neighbouring fastener are left out.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from domain.frames import frame_from_normal, pose_at, rotation_matrix
from domain.geometry import Pose
from domain.iso_hex import hex_size
from domain.observation import FastenerReading
from domain.outcome import Outcome, OutcomeStatus
from domain.robot_backend import ToolName
from primitives.motion.approach import coaxial
from primitives.motion.transit import transit
from primitives.perception.nut_contour import ContourFit, fit_hex_contour
from primitives.primitive import Context, Primitive

FloatArray = NDArray[np.float64]
FINGER_RADIUS = 0.005  # m, the gripper's round fingers
CANDIDATES = 18  # probe directions considered, 20° apart
PROBES = 9  # directions probed, 40° apart where free (30° apart would alias the hexagon's 60° phase)
MIN_CONTACTS = 6  # the fit has four parameters; two more to check it
CONTACT_N = 4.0  # N, the force guard of every probe move
PROBE_DEPTH = 0.0025  # m below the located top face (at most half the nut's height)
TOUCH_SPEED = 0.003  # m/s over the last millimetres before the nut
GAP = 0.0015  # m between the leading finger and the nut's corner circle where the slow touch starts
DESCENT = 0.003  # m further out where the fingers come down beside the nut
NEIGHBOUR_MARGIN = 0.001  # m kept from a neighbour's corner circle beyond its position's 1-σ
NEIGHBOUR_DEPTH = 0.02  # m along the normal within which another fastener can be in the fingers' way
CLOSED = 0.0005  # m of finger opening that counts as closed
CLOSE_WAITS = 10  # 0.1 s waits for the fingers to close
MAX_SIZE_ERROR = 0.001  # m of width across flats between the fit and the drawing's size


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
        reading = ctx.reading(ctx.args[0])
        if reading.pose is None:
            return Outcome(OutcomeStatus.FAILED, reason=f"{reading.fastener_id} is not located")
        dims = hex_size(reading.size)
        top = np.asarray(reading.pose.position, dtype=np.float64)
        normal = rotation_matrix(reading.pose.orientation)[:, 2]
        base = frame_from_normal(normal)
        offset = _close_fingers(ctx, reading.size)
        depth = min(PROBE_DEPTH, 0.5 * dims.m)
        probe = _Probe(ctx, top, normal, base, dims.corner_radius, _gap(reading), offset, depth)
        # the finger centres sweep from the leading finger on the nut (never nearer than its corner
        # circle) out to the trailing finger where the fingers come down
        outer = probe.reach() + probe.offset
        angles = probe_directions(dims.corner_radius, outer, keepouts(ctx, reading, top, normal, base))
        points = [p for a in angles if (p := probe.touch(a)) is not None]
        if len(points) < MIN_CONTACTS:
            why = f"only {len(points)} contacts with the nut from {len(angles)} free directions"
            return Outcome(OutcomeStatus.FAILED, reason=why)
        fit = fit_hex_contour(np.asarray(points), FINGER_RADIUS, dims.apothem)
        return _report(ctx, reading, fit, top, normal, base)


def _close_fingers(ctx: Context, size: str) -> float:
    """Close the fingers and wait until they are closed; return each finger centre's offset (m)."""
    ctx.guard.grip(0.0, ctx.config.nut_grip_force(size))
    for _ in range(CLOSE_WAITS):
        ctx.backend.wait(0.1)
        if ctx.backend.gripper().width < CLOSED:
            break
    return FINGER_RADIUS + ctx.backend.gripper().width / 2


def _gap(reading: FastenerReading) -> float:
    """Return the slow-touch gap: the nominal one, or three of the located pose's σ if larger."""
    std = (reading.pose_std_mm or 0.0) * 1e-3
    return max(GAP, 3.0 * std)


@dataclass
class _Probe:
    """One nut's probing geometry: where the closed fingers come down, start touching and stop."""

    ctx: Context
    top: FloatArray
    normal: FloatArray
    base: FloatArray
    corner_radius: float
    gap: float
    offset: float  # m, each closed finger's centre from the tool point
    depth: float  # m below the top face where the fingers touch the flank

    def slow_start(self) -> float:
        """Return the tool point's distance from the centre where the slow touch starts."""
        return self.corner_radius + FINGER_RADIUS + self.gap + self.offset

    def reach(self) -> float:
        """Return the tool point's distance from the centre where the fingers come down."""
        return self.slow_start() + DESCENT

    def touch(self, angle: float) -> FloatArray | None:
        """Probe along ``angle`` (from the centre outward); return the leading finger's centre at contact."""
        guard = self.ctx.guard
        out = math.cos(angle) * self.base[:, 0] + math.sin(angle) * self.base[:, 1]
        offset = self.offset

        def at(distance: float, height: float) -> Pose:
            # tool x along the probe: the fingers lie one behind the other, the inner one leads
            return coaxial(self.top + distance * out, self.normal, angle, height)

        transit(guard, at(self.reach(), 0.01), approach=0.03)
        down = guard.move(at(self.reach(), -self.depth), speed=0.03, force_limit=CONTACT_N)
        point = None
        if not down.stopped_by_force:  # else it came down on something: no probe from here
            early = guard.move(at(self.slow_start(), -self.depth), speed=0.02, force_limit=CONTACT_N)
            result = early
            if not early.stopped_by_force:
                end = offset  # the leading finger's centre on the nut's axis: never reached
                result, _ = guard.touch(at(end, -self.depth), CONTACT_N, speed=TOUCH_SPEED)
            self.ctx.sample_forces()
            if result.stopped_by_force:
                lead = np.asarray(result.pose.position, dtype=np.float64) - offset * out - self.top
                point = np.array([float(lead @ self.base[:, 0]), float(lead @ self.base[:, 1])])
            guard.move(at(self.reach(), -self.depth), speed=0.03, force_limit=1e4)
        guard.move(at(self.reach(), 0.01), speed=0.05, force_limit=1e4)
        return point


def keepouts(
    ctx: Context, reading: FastenerReading, top: FloatArray, normal: FloatArray, base: FloatArray
) -> list[Keepout]:
    """Return the other fasteners near the probe plane, located where seen, else where the drawing says."""
    found = []
    for prior in ctx.backend.priors():
        if prior.fastener_id == reading.fastener_id:
            continue
        seen = ctx.observation.fasteners.get(prior.fastener_id)
        if seen is not None and seen.in_bin:
            continue
        pose = seen.pose if seen is not None and seen.pose is not None else prior.nominal_pose
        std = (
            seen.pose_std_mm * 1e-3
            if seen is not None and seen.pose is not None and seen.pose_std_mm is not None
            else ctx.config.locate.prior_std
        )
        delta = np.asarray(pose.position, dtype=np.float64) - top
        if abs(float(delta @ normal)) > NEIGHBOUR_DEPTH:
            continue
        centre = np.array([float(delta @ base[:, 0]), float(delta @ base[:, 1])])
        radius = hex_size(prior.size).corner_radius + FINGER_RADIUS + NEIGHBOUR_MARGIN + std
        found.append(Keepout(centre, radius))
    return found


def probe_directions(inner: float, outer: float, around: list[Keepout]) -> list[float]:
    """Return up to :data:`PROBES` directions spread round the nut whose fingers keep out of ``around``.

    Along a direction the finger centres sweep the segment from ``inner`` to ``outer`` (m from
    the nut's centre). Every second candidate is taken where free; a blocked one is replaced by a
    free neighbouring candidate 20° to either side.
    """
    candidates = [2 * math.pi * k / CANDIDATES for k in range(CANDIDATES)]

    def sweep(angle: float) -> tuple[FloatArray, FloatArray]:
        out = np.array([math.cos(angle), math.sin(angle)])
        return inner * out, outer * out

    free = [all(clear_of(sweep(a), k) for k in around) for a in candidates]
    chosen: list[float] = []
    for k in range(0, CANDIDATES, CANDIDATES // PROBES):
        for j in (k, k + 1, k - 1):
            j %= CANDIDATES
            if free[j] and candidates[j] not in chosen:
                chosen.append(candidates[j])
                break
    return sorted(chosen)


def clear_of(segment: tuple[FloatArray, FloatArray], keepout: Keepout) -> bool:
    """Return whether the fingers sweeping ``segment`` (their centres) stay out of ``keepout``."""
    return clearance(segment, keepout) >= 0.0


def clearance(segment: tuple[FloatArray, FloatArray], keepout: Keepout) -> float:
    """Return how far (m) finger centres anywhere on ``segment`` stay outside ``keepout`` (< 0: inside)."""
    a, b = segment
    ab = b - a
    length = float(ab @ ab)
    t = float(np.clip((keepout.centre - a) @ ab / length, 0.0, 1.0)) if length > 0 else 0.0
    return float(np.linalg.norm(a + t * ab - keepout.centre)) - keepout.radius


def _report(
    ctx: Context, reading: FastenerReading, fit: ContourFit, top: FloatArray, normal: FloatArray,
    base: FloatArray,
) -> Outcome:
    """Turn the contour fit into a reading; a contour that is no hexagon of the drawing's size fails."""
    dims = hex_size(reading.size)
    width = 2 * fit.apothem
    ctx.recorder.sample(explore_rms_mm=fit.rms * 1000, explore_width_mm=width * 1000)
    summary = (
        f"{fit.inliers}/{fit.contacts} contacts on a {width * 1000:.1f} mm hexagon"
        f" (rms {fit.rms * 1000:.2f} mm)"
    )
    if abs(width - dims.s) > MAX_SIZE_ERROR or not math.isfinite(fit.centre_std):
        why = f"{summary}: not the {dims.s * 1000:.0f} mm flats of an {reading.size} nut"
        return Outcome(OutcomeStatus.FAILED, reason=why)
    world = top + fit.centre[0] * base[:, 0] + fit.centre[1] * base[:, 1]
    # the skills' yaw (locate's) is a side's direction: 90° from the flat's normal the fit gives
    side = (fit.yaw + math.pi / 2 + math.pi / 6) % (math.pi / 3) - math.pi / 6
    ctx.memory.of(reading.fastener_id).yaw = side
    std_mm = fit.centre_std * 1000
    updated = reading.updated(pose=pose_at(world, frame_from_normal(normal, side)), explored_std_mm=std_mm)
    shift = float(np.linalg.norm(fit.centre)) * 1000
    reason = f"{summary}; centre moved {shift:.2f} mm; σ={std_mm:.2f} mm"
    return Outcome(OutcomeStatus.SUCCEEDED, reason=reason, readings=(updated,))
