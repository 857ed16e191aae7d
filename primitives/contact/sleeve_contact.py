"""The sleeve's contact mechanics shared by insert, probe, fumble, search and re-insert.

Force-controlled descent with a slow engaging turn (the 12-point socket seats
within 30°), the sliding force window F(n) of eq. 6 with C_c (eq. 8) and C_s
(eq. 9), and the active ±x/±y probe, whose :class:`~domain.evidence.ContactEvidence`
``predicates/contact`` grounds into state probabilities.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from domain.evidence import ContactEvidence
from domain.frames import rotation_matrix, yaw_in_frame
from domain.geometry import Pose
from domain.iso_hex import HexSize
from domain.observation import FastenerReading
from primitives.contact.contact_model import clamp_coefficient, contact_coefficient
from primitives.motion.approach import axis_of, coaxial
from primitives.perception.hex_pose import wrap_periodic
from primitives.primitive import Context

FloatArray = NDArray[np.float64]
SETTLE = 0.01  # s between window samples
TWELVE_POINT = math.pi / 6  # the socket fits the head every 30°
RIGID_MARGIN = 20.0  # N above the expected wrist force that means a rigid contact, not the sleeve
SEAT_ANGLE = math.radians(5.0)  # the slight rotation that seats the socket
TURN_TEST_S = 0.08  # s of the low-torque turn test
TURN_TEST_SHARE = 0.1  # of the drawing's breakaway torque the turn test may apply at most
# N·m of the turns after a protective stop: 27 N of lever on an M6's corners, and still above a
# rubbing rib's friction torque (10 N sleeve force × μ 0.8 × 10 mm = 0.08 N·m), so a rib still slips
GENTLE_TORQUE = 0.15
# the float of a retry's turns: a head on springs of 10 N/mm, yielding at most 0.1 mm per 4 ms tick
# (25 mm/s) once the lateral force passes 3 N (the probe's own lateral readings stay below that)
FLOAT_STIFFNESS = 10_000.0  # N/m
FLOAT_STEP = 0.0001  # m per tick
FLOAT_TICK = 0.004  # s
FLOAT_DEADBAND = 3.0  # N
STALL_ANGLE = math.radians(1.0)  # a coupled socket does not turn at all; a rubbing rib slips


@dataclass(frozen=True)
class ForceWindow:
    """The last n samples of sleeve and lateral wrist force, with C_c and C_s."""

    fz: tuple[float, ...]
    fx: tuple[float, ...]
    fy: tuple[float, ...]
    c_c: float
    c_s: float

    @property
    def mean_fz(self) -> float:
        """Return the mean sleeve force of the window."""
        return float(np.mean(self.fz))


@dataclass(frozen=True)
class Geometry:
    """Where the head is believed to be and the socket's dimensions for it."""

    head_top: FloatArray
    normal: FloatArray
    yaw: float
    dims: HexSize
    protrusion: float
    socket_depth: float
    socket_radius: float  # outer radius of the ribs (r_S of eq. 12)
    head_radius: float  # mean of apothem and corner radius (r_B of eq. 12)
    turn_torque: float = 0.4  # N·m of the probe's turn test: below what the fastener breaks away at
    seat_torque: float = 0.4  # N·m of the seating turn (the engaging torque)
    floating: bool = False  # the socket's turns yield to the lateral force (after a protective stop)


def _deep(ctx: Context) -> bool:
    """Return whether the mounted tool's sockets are deep ones (domain/tool_rack.py)."""
    from domain.tool_rack import TOOL_RACK

    tool = TOOL_RACK.get(ctx.backend.mounted_tool().value)
    return tool is not None and tool.deep


def geometry(ctx: Context, reading: FastenerReading, target: Pose | None = None) -> Geometry:
    """Return the contact geometry of a fastener from its located (or re-estimated) pose."""
    from domain.iso_hex import hex_size

    pose = target or reading.pose
    if pose is None:
        raise ValueError(f"{reading.fastener_id} has no pose")
    dims = hex_size(reading.size)
    cfg = ctx.config.nut_runner
    notes = ctx.memory.of(reading.fastener_id)
    rot = rotation_matrix(pose.orientation)
    yaw = notes.yaw if notes.yaw is not None else 0.0
    ring = (dims.s / 2 + cfg.rib_radius + cfg.socket_clearance) / math.cos(math.radians(15))
    return Geometry(
        head_top=np.asarray(pose.position, dtype=np.float64),
        normal=np.asarray(rot[:, 2], dtype=np.float64),
        yaw=yaw,
        dims=dims,
        protrusion=notes.protrusion if notes.protrusion is not None else dims.height(reading.kind.value),
        # a deep socket takes the nut's whole height, a standard one a screw head's (sim/nut_runner.py)
        socket_depth=(dims.m if _deep(ctx) else dims.k) - cfg.socket_inset,
        socket_radius=ring + cfg.rib_radius,
        head_radius=0.5 * (dims.s / 2 + dims.corner_radius),
        **dataclasses.asdict(turn_limits(cfg.engage_torque, reading.expected_torque, notes.insert_stops)),
    )


@dataclass(frozen=True)
class TurnLimits:
    """How the socket's turns on a fastener go: the turn test's and the seat's torque, and the float."""

    turn_torque: float
    seat_torque: float
    floating: bool = False


def turn_limits(engage: float, expected: float | None, stops: int) -> TurnLimits:
    """Return the seating turn's and the turn test's torque limits for a fastener.

    After a protective stop on the fastener's insert (``stops``), both turn with at most
    ``GENTLE_TORQUE``. A rim come down on the edge of a head, off its centre, is cammed sideways
    by the turning socket against the stage, which does not give: on drifted packs the wrist
    then read 81 N (an M12, in the turn test) and 104 N (an M6, in the seat) against the 80 N
    limit, and each retry from the same estimate stopped in the same place. With the gentle
    limit alone the spindle stalls against the cam sooner: the M12's retry read its contact
    (part) and went on; the M6's seat still stopped (84 N), its spindle turning freely below
    even that torque, so the cam there is the stage's stiffness, not the torque. So the retry's
    turns also float (:func:`hold`): the stage yields to the lateral force as a floating
    nut-runner head does on its springs, and both sockets then dropped over their heads.
    """
    test = turn_torque(engage, expected)
    if stops == 0:
        return TurnLimits(test, engage)
    return TurnLimits(min(test, GENTLE_TORQUE), min(engage, GENTLE_TORQUE), floating=True)


def turn_torque(engage: float, expected: float | None) -> float:
    """Return the turn test's torque limit: the engaging torque, or less on a fastener that gives less.

    A socket over the flats of a head that breaks away below the engaging torque (a hand-tight
    nut, 0.15 N·m) would turn it, and the turn read as a socket not over the flats; the test
    then turns with a share of the drawing's breakaway torque, which a head on its thread holds.
    """
    if expected is None:
        return engage
    return min(engage, TURN_TEST_SHARE * expected)


def aligned_pose(ctx: Context, geo: Geometry, centre: FloatArray, height: float) -> Pose:
    """Return the coaxial tool pose ``height`` above ``centre`` with the socket's ribs between corners."""
    spindle = ctx.backend.spindle().angle
    yaw = wrap_periodic(geo.yaw - spindle, TWELVE_POINT)
    return coaxial(centre, geo.normal, yaw, height)


def rim_height(ctx: Context, geo: Geometry) -> float:
    """Return the sleeve rim's height above the believed head top (m, along the normal)."""
    pose = ctx.backend.tool_pose()
    compression = ctx.backend.sleeve_force() / ctx.config.nut_runner.sleeve_stiffness
    rim = np.asarray(pose.position, dtype=np.float64) + compression * axis_of(pose)
    return float((rim - geo.head_top) @ geo.normal)


def lateral_force(ctx: Context) -> FloatArray:
    """Return the wrist force perpendicular to the tool axis, in the world frame."""
    pose = ctx.backend.tool_pose()
    rot = rotation_matrix(pose.orientation)
    force = rot @ np.asarray(ctx.backend.wrench().force, dtype=np.float64)
    axis = rot[:, 2]
    return np.asarray(force - (force @ axis) * axis, dtype=np.float64)


def sample_window(ctx: Context, n: int) -> ForceWindow:
    """Hold still and record the window F(n) of eq. 6; return it with C_c (eq. 8) and C_s (eq. 9)."""
    th = ctx.config.contact
    fz, fx, fy = [], [], []
    for _ in range(n):
        ctx.backend.wait(SETTLE)
        wrench = ctx.backend.wrench()
        fz.append(ctx.backend.sleeve_force())
        fx.append(wrench.force[0])
        fy.append(wrench.force[1])
        ctx.sample_forces()
    c_c = contact_coefficient(fz, ctx.config.nut_runner.contact_force, th.sigma_z)
    c_s = clamp_coefficient(fx, fy, th.sigma_x, th.sigma_y)
    return ForceWindow(tuple(fz), tuple(fx), tuple(fy), c_c, c_s)


def descend(ctx: Context, geo: Geometry, centre: FloatArray) -> float | None:
    """Come down coaxially over ``centre`` in small steps until the sleeve force reaches F*.

    The spindle holds its angle (socket ribs between the head's corners); at F* the
    socket gets a slight rotation to seat. Returns the sleeve force at the end, or
    None when nothing was touched within reach.
    """
    cfg = ctx.config.nut_runner
    command = aligned_pose(ctx, geo, centre, cfg.approach)
    ctx.guard.move(command, speed=0.05)
    ctx.guard.spindle(0.0, cfg.engage_torque)
    steps = int((cfg.approach + geo.protrusion + 0.8 * cfg.sleeve_travel) / cfg.descent_step)
    position = np.asarray(command.position, dtype=np.float64)
    for _ in range(steps):
        position = position - cfg.descent_step * geo.normal
        target = Pose((float(position[0]), float(position[1]), float(position[2])), command.orientation)
        result, _ = ctx.guard.touch(target, cfg.contact_force + cfg.sleeve_preload + RIGID_MARGIN, speed=0.02)
        if result.stopped_by_force:  # something rigid under the rim: the sleeve cannot come further
            break
        ctx.backend.wait(0.004)
        ctx.sample_forces()
        if ctx.backend.sleeve_force() >= cfg.contact_force:
            break
    else:
        return None
    seat(ctx, geo.seat_torque, geo.floating)
    return ctx.backend.sleeve_force()


def seat(ctx: Context, torque: float, floating: bool = False) -> None:
    """Give the 12-point socket a slight rotation (±SEAT_ANGLE and back) so that it drops over the flats."""
    cfg = ctx.config.nut_runner
    swing = SEAT_ANGLE / cfg.engage_speed
    for direction, seconds in ((1.0, swing), (-1.0, 2 * swing), (1.0, swing)):
        ctx.guard.spindle(direction * cfg.engage_speed, torque)
        hold(ctx, seconds, floating)
    ctx.guard.spindle(0.0, cfg.engage_torque)
    ctx.backend.wait(0.01)


def turn_test(ctx: Context, torque: float, floating: bool = False) -> tuple[float, float]:
    """Turn the socket both ways with at most ``torque``; return the angle it went each way (rad).

    A socket over the flats cannot turn either way; a rib rubbing on a corner slips one way.
    """
    cfg = ctx.config.nut_runner
    angles: list[float] = []
    for direction, seconds in ((1.0, TURN_TEST_S), (-1.0, 2 * TURN_TEST_S)):
        before = ctx.backend.spindle().angle
        ctx.guard.spindle(direction * cfg.engage_speed * 2, torque)
        hold(ctx, seconds, floating)
        angles.append(ctx.backend.spindle().angle - before)
    ctx.guard.spindle(0.0, cfg.engage_torque)
    return angles[0], angles[1]


def hold(ctx: Context, seconds: float, floating: bool) -> None:
    """Wait ``seconds`` while the socket turns; floating, yield to the lateral force meanwhile.

    Floating, every ``FLOAT_TICK`` the tool moves along the lateral force on the sleeve by
    force / ``FLOAT_STIFFNESS`` (at most ``FLOAT_STEP``), as a nut-runner head floating on
    springs would: a rim cammed sideways by its turn on a head's edge is let go that way
    instead of being held against it.
    """
    if not floating:
        ctx.backend.wait(seconds)
        return
    left = seconds
    while left > 1e-9:
        force = lateral_force(ctx)
        size = float(np.linalg.norm(force))
        tick = min(FLOAT_TICK, left)
        if size > FLOAT_DEADBAND:
            pose = ctx.backend.tool_pose()
            shift = min(size / FLOAT_STIFFNESS, FLOAT_STEP) * force / size
            goal = np.asarray(pose.position, dtype=np.float64) + shift
            target = Pose((float(goal[0]), float(goal[1]), float(goal[2])), pose.orientation)
            ctx.guard.move(target, speed=FLOAT_STEP / tick, force_limit=1e4)
        else:
            ctx.backend.wait(tick)
        left -= tick


def align_spindle(ctx: Context, geo: Geometry) -> None:
    """Turn the spindle (not the tool) until the socket's ribs sit between the head's corners."""
    cfg = ctx.config.nut_runner
    pose = ctx.backend.tool_pose()
    tool_yaw = yaw_in_frame(rotation_matrix(pose.orientation)[:, 0], geo.normal)
    delta = wrap_periodic(geo.yaw - tool_yaw - ctx.backend.spindle().angle, TWELVE_POINT)
    if abs(delta) > math.radians(0.5):
        ctx.guard.spindle(math.copysign(cfg.engage_speed, delta), cfg.engage_torque)
        ctx.backend.wait(abs(delta) / cfg.engage_speed)
    ctx.guard.spindle(0.0, cfg.engage_torque)


def active_probe(
    ctx: Context, geo: Geometry, window: ForceWindow | None = None, again: bool = True
) -> ContactEvidence:
    """Make the two-way ±x/±y probe moves and a low-torque turn; return what they measured.

    ``window`` is the force window held before the probe, if the skill held one. The evidence
    describes the socket where the probe leaves it: when a move let the sleeve go of what the rim
    stood on (the force fell by ΔF_v,th and stayed down: a socket cammed onto a head's edge by the
    turn, held there by the stage, slid off as the move let it go), the rim's height and the turn
    measured before no longer hold, and the sleeve is no longer pressed. The socket is then
    pressed back to F* and probed once ``again``.
    """
    cfg = ctx.config.nut_runner
    start = ctx.backend.tool_pose()
    rim = rim_height(ctx, geo)
    held = ctx.backend.sleeve_force()
    turned = turn_test(ctx, geo.turn_torque, geo.floating)
    if ctx.backend.sleeve_force() < held - ctx.config.contact.drop:
        # the socket turned until its ribs met the flats and dropped over the head: the sleeve let
        # go of the rim. Press it back to F* and measure where it stands now, as a fumble would
        press(ctx, geo)
        start = ctx.backend.tool_pose()
        rim = rim_height(ctx, geo)
        turned = turn_test(ctx, geo.turn_torque, geo.floating)
    rot = rotation_matrix(start.orientation)
    base_force = ctx.backend.sleeve_force()
    rises: list[float] = []
    stops: list[bool] = []
    changes: list[float] = []
    for direction in (rot[:, 0], -rot[:, 0], rot[:, 1], -rot[:, 1]):
        target = np.asarray(start.position) + cfg.probe_step * direction
        before = float(np.linalg.norm(lateral_force(ctx)))
        limit = float(np.linalg.norm(ctx.backend.wrench().force)) + 3 * ctx.config.contact.rise
        goal = Pose((float(target[0]), float(target[1]), float(target[2])), start.orientation)
        result, _ = ctx.guard.touch(goal, limit, speed=0.01)
        ctx.backend.wait(0.005)
        rises.append(float(np.linalg.norm(lateral_force(ctx))) - before)
        stops.append(result.stopped_by_force)
        changes.append(ctx.backend.sleeve_force() - base_force)
        ctx.sample_forces()
        ctx.guard.move(start, speed=0.01, force_limit=1e4)
    ctx.backend.wait(0.01)
    if again and ctx.backend.sleeve_force() < base_force - ctx.config.contact.drop:
        press(ctx, geo)
        return active_probe(ctx, geo, window, again=False)
    stalled = all(abs(a) < STALL_ANGLE for a in turned)
    ctx.recorder.sample(probe_rim_mm=rim * 1000, probe_stalled=float(stalled))
    return ContactEvidence(
        rim_offset=rim,
        lateral_rise=(rises[0], rises[1], rises[2], rises[3]),
        stopped=(stops[0], stops[1], stops[2], stops[3]),
        sleeve_change=(changes[0], changes[1], changes[2], changes[3]),
        turn_angles=turned,
        socket_depth=geo.socket_depth,
        protrusion=geo.protrusion,
        window_fz=window.fz if window else (),
        window_fx=window.fx if window else (),
        window_fy=window.fy if window else (),
    )


def probe_summary(evidence: ContactEvidence) -> str:
    """Return what the probe measured in one line (the state itself is the groundings' to decide)."""
    turned = max(abs(a) for a in evidence.turn_angles)
    rises = "/".join(f"{r:+.1f}" for r in evidence.lateral_rise)
    rim = evidence.rim_offset * 1000
    return f"probe: rim {rim:+.1f} mm, turn {math.degrees(turned):.1f}°, lateral {rises} N"


def contact_reading(reading: FastenerReading, ctx: Context, evidence: ContactEvidence) -> FastenerReading:
    """Return the reading after a contact measurement: the sleeve force and the probe's evidence."""
    return reading.updated(sleeve_force=ctx.backend.sleeve_force(), contact_evidence=evidence)


def plane_axes(ctx: Context) -> tuple[FloatArray, FloatArray]:
    """Return the tool's x and y axes (the plane the sleeve slides in), world frame."""
    rot = rotation_matrix(ctx.backend.tool_pose().orientation)
    return np.asarray(rot[:, 0], dtype=np.float64), np.asarray(rot[:, 1], dtype=np.float64)


def slide(ctx: Context, point: FloatArray, force_limit: float | None = None) -> bool:
    """Slide the tool point to ``point`` keeping its orientation; return whether a force guard stopped it."""
    pose = ctx.backend.tool_pose()
    target = Pose((float(point[0]), float(point[1]), float(point[2])), pose.orientation)
    result = ctx.guard.move(target, speed=0.03, force_limit=force_limit)
    return result.stopped_by_force


def press(ctx: Context, geo: Geometry, reach: float = 0.02) -> float:
    """Step down along the axis until the sleeve force is back at F* (after a drop); return the force."""
    cfg = ctx.config.nut_runner
    travelled = 0.0
    force = ctx.backend.sleeve_force()
    orientation = ctx.backend.tool_pose().orientation
    point = np.asarray(ctx.backend.tool_pose().position, dtype=np.float64)
    while force < cfg.contact_force and travelled < reach:
        point = point - cfg.descent_step * geo.normal
        limit = float(np.linalg.norm(ctx.backend.wrench().force)) + 3 * ctx.config.contact.rise
        goal = Pose((float(point[0]), float(point[1]), float(point[2])), orientation)
        result, _ = ctx.guard.touch(goal, limit, speed=0.02)
        if result.stopped_by_force:
            break
        travelled += cfg.descent_step
        ctx.backend.wait(0.004)
        force = ctx.backend.sleeve_force()
    return force


def lift(ctx: Context, geo: Geometry, height: float) -> None:
    """Lift the sleeve off along the normal to ``height`` above the believed head top."""
    pose = ctx.backend.tool_pose()
    position = np.asarray(pose.position, dtype=np.float64)
    above = float((position - geo.head_top) @ geo.normal)
    if above < height:
        slide(ctx, position + (height - above) * geo.normal, force_limit=1e4)
