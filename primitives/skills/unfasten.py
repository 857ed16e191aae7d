"""unfasten: turn the secured fastener off its thread and report travel, or the fault seen.

Screws use the cooperated motion of the vision paper (§2.3): the spindle turns
at ω while the tool retracts at v_r = ω/360·P, for at most θ_t = L_s/P·360 + θ_s.
The retraction follows the measured spindle angle, a little slower than the
thread, so a screw that travels keeps the sleeve pressed and a stripped one lets
it go. Axial travel is the rim's displacement (tool retraction plus sleeve
compression change). Outcomes: the head comes free (torque and sleeve force
fall together) → unfastened; torque at the limit without rotation → seized;
turning without travel → stripped; travelling at a running torque far above nominal →
cross-threaded. Which of these holds is the cell's thread judge's call
(``ctx.models.thread``, :class:`~domain.thread.ThreadJudge`: the rule of
:mod:`primitives.skills.thread_rule` or a trained model), consulted every control cycle; a verdict
below :data:`DECLARE_CONFIDENCE`, or one the measured axial travel contradicts, keeps the spindle
turning within the hard limits. Nuts in the
fingers use the gripper's rotate–release cycles (tactile paper, Algorithm 2) in
:mod:`primitives.skills.nut_turning`; a torqued nut in a deep socket turns off its stud like a
screw, by the cooperated motion. The spindle's torque limit is the mounted tool's rated torque
(domain/tool_rack.py).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
from numpy.typing import NDArray

from domain.errors import SafetyLimitError
from domain.evidence import ThreadEvidence
from domain.frames import rotation_matrix
from domain.geometry import Pose
from domain.iso_hex import thread_pitch
from domain.observation import FastenerKind, FastenerReading, Fault
from domain.outcome import TRAVEL_OVERRULED, Outcome, OutcomeStatus
from domain.thread import ThreadState
from domain.tool_rack import is_spindle
from primitives.contact.sleeve_contact import slide
from primitives.motion.approach import axis_of
from primitives.motion.transit import back_off
from primitives.primitive import Context, Primitive
from primitives.skills.nut_turning import turn_nut
from primitives.skills.thread_rule import (
    CONTACT_LOST_N,
    SEIZE_ANGLE,
    STALL_TORQUE,
    TICK,
    stall_cycles,
    travel_contradiction,
)

FOLLOW = 0.9  # retract at this fraction of the thread's speed
DECLARE_CONFIDENCE = 0.9  # a verdict below this is "unsure": keep turning (within the hard limits)
HARD_STALL_SECONDS = 2.0  # at the limit without rotation this long is seized, whatever the judge says
MAX_LENGTH_DIAMETERS = 2.5  # longest engaged thread assumed when the drawing gives none
UNCOUPLED_TRAVEL = 0.5  # of a pitch: less rise than this over θ_t means the socket did not turn the head

FloatArray = NDArray[np.float64]


@dataclass
class TurnLog:
    """What the cooperated motion measured."""

    angle: float = 0.0  # rad turned since start
    travel: float = 0.0  # m of axial rim travel
    peak_torque: float = 0.0
    running_torque: float = 0.0


class Unfasten(Primitive):
    """Remove the secured fastener from its thread: a nut-runner's socket, or the fingers on a nut."""

    name = "unfasten"

    def _run(self, ctx: Context) -> Outcome:
        reading = ctx.reading(ctx.args[0])
        if is_spindle(ctx.backend.mounted_tool()):
            return cooperated_motion(ctx, reading)
        if reading.kind is FastenerKind.NUT:
            return turn_nut(ctx, reading)
        return Outcome(OutcomeStatus.FAILED, reason="screws need a nut-runner")

    def _after_stop(self, ctx: Context) -> tuple[FastenerReading, ...]:
        """After a limit stop the head stands as far out of its cover as it travelled: it is there now.

        A sound M24 of a generated pack stopped at 83 N of contact force after rising 11.5 mm; the next
        insert, aimed at the old top, stopped on the risen head and took it for a cable over it.
        """
        readings = super()._after_stop(ctx)
        if not readings or not is_spindle(ctx.backend.mounted_tool()):
            return readings
        notes = ctx.memory.of(readings[0].fastener_id)
        travel, notes.travel = notes.travel, 0.0
        return (risen(ctx, readings[0], travel),)


def risen(ctx: Context, reading: FastenerReading, travel: float) -> FastenerReading:
    """Return the reading with its head top ``travel`` (m) further out along its normal."""
    if reading.pose is None or travel <= 0.0:
        return reading
    normal = rotation_matrix(reading.pose.orientation)[:, 2]
    top = np.asarray(reading.pose.position, dtype=np.float64) + travel * normal
    notes = ctx.memory.of(reading.fastener_id)
    if notes.protrusion is not None:
        notes.protrusion += travel
    return reading.updated(pose=Pose((float(top[0]), float(top[1]), float(top[2])), reading.pose.orientation))


def theta_total(engaged_length: float, pitch: float, theta_safety_deg: float) -> float:
    """Return θ_t = L_s/P·360 + θ_s in degrees (vision paper)."""
    return engaged_length / pitch * 360.0 + theta_safety_deg


def retract_speed(omega_deg: float, pitch: float) -> float:
    """Return v_r = ω/360·P (m/s for ω in deg/s and P in m, vision paper eq. 8)."""
    return omega_deg / 360.0 * pitch


def cooperated_motion(ctx: Context, reading: FastenerReading) -> Outcome:
    """Loosen right-hand first; a stall without rotation is retried left-hand before it counts as seized.

    The drawing does not say the thread's hand; a right-hand screw that is seized stalls both ways.
    """
    outcome = turn_off(ctx, reading, 1.0)
    if (
        outcome.status is OutcomeStatus.FAULT
        and outcome.readings
        and outcome.readings[0].fault is Fault.SEIZED
    ):
        left = turn_off(ctx, reading, -1.0)
        if left.status is not OutcomeStatus.FAULT or left.readings[0].fault is not Fault.SEIZED:
            return left
        verdict = left.reason[left.reason.rfind("(") + 1 : -1] if left.reason.endswith(")") else ""
        why = (
            f"seized: no rotation at the {ctx.tool_torque():.0f} N·m tool limit either way"
            f" (seized, or tighter than the {ctx.backend.mounted_tool()} may turn; {verdict})"
        )
        return Outcome(
            OutcomeStatus.FAULT, reason=why, readings=(left.readings[0].updated(fault_reason=why),)
        )
    return outcome


def turn_off(ctx: Context, reading: FastenerReading, hand: float) -> Outcome:
    """Turn (``hand`` +1 loosens right-hand, −1 left-hand) and retract until free, seized, stripped or θ_t."""
    turning = _Turning.start(ctx, reading, hand)
    while turning.log.angle < turning.theta_t:
        ended = turning.tick()
        if ended is not None:
            return ended
    ctx.guard.spindle(0.0, turning.limit)
    travel = turning.log.travel
    ctx.memory.of(reading.fastener_id).travel = 0.0
    partial = risen(ctx, reading, travel).updated(travel_mm=travel * 1000)
    if travel < UNCOUPLED_TRAVEL * turning.pitch:
        # θ_t turned and the head did not rise: the socket turned without it (a rib over a corner
        # that the probe took for seated). What the probe measured no longer holds: the socket is
        # measured again, or inserted again once it has lifted off the head with the retraction
        why = f"not free after θ_t: the head rose {travel * 1000:.1f} mm, the socket turned without it"
        return Outcome(OutcomeStatus.FAILED, reason=why + turning.overruled,
                       readings=(partial.updated(contact_evidence=None),))
    return Outcome(OutcomeStatus.FAILED, reason="not free after θ_t" + turning.overruled, readings=(partial,))


@dataclass
class _Series:
    """The turn-off's samples so far, one per control cycle (the judge's evidence)."""

    time: list[float] = field(default_factory=list)
    angle: list[float] = field(default_factory=list)
    torque: list[float] = field(default_factory=list)
    speed: list[float] = field(default_factory=list)
    travel: list[float] = field(default_factory=list)
    sleeve_force: list[float] = field(default_factory=list)
    retraction: list[float] = field(default_factory=list)


@dataclass
class _Turning:
    """One cooperated turn-off: where it started, its limits, and what it measured so far."""

    ctx: Context
    reading: FastenerReading
    hand: float
    limit: float  # N·m the spindle may apply
    theta_t: float  # rad, θ_t of the vision paper
    pitch: float  # m
    length: float  # m, the engaged length θ_t was computed from
    origin: FloatArray
    axis: FloatArray
    angle0: float
    x0: float  # m of sleeve compression at the start
    t0: float  # s, backend time at the start
    log: TurnLog = field(default_factory=TurnLog)
    series: _Series = field(default_factory=_Series)
    overruled: str = ""  # the verdict the travel contradicted, since when, and why (said in the outcome)
    overruled_from: float | None = None  # s: when the travel first contradicted the judge

    @classmethod
    def start(cls, ctx: Context, reading: FastenerReading, hand: float) -> _Turning:
        """Start the spindle and record the starting pose, angle and sleeve compression."""
        cfg = ctx.config.nut_runner
        length = (reading.engaged_length_mm or MAX_LENGTH_DIAMETERS * float(reading.size[1:])) * 1e-3
        pitch = thread_pitch(reading.size, reading.pitch_mm)
        theta_t = math.radians(theta_total(length, pitch, ctx.config.theta_safety_deg))
        limit = ctx.guard.spindle(hand * cfg.spin_speed, ctx.tool_torque())
        ctx.recorder.sample(
            theta_t_deg=math.degrees(theta_t), v_r=retract_speed(math.degrees(cfg.spin_speed), pitch)
        )
        ctx.memory.of(reading.fastener_id).travel = 0.0
        start_pose = ctx.backend.tool_pose()
        origin = np.asarray(start_pose.position, dtype=np.float64)
        angle0 = ctx.backend.spindle().angle
        x0 = ctx.backend.sleeve_force() / cfg.sleeve_stiffness
        axis = axis_of(start_pose)
        return cls(ctx, reading, hand, limit, theta_t, pitch, length, origin, axis, angle0, x0,
                   ctx.backend.time())

    def tick(self) -> Outcome | None:
        """Run one control cycle: turn, follow the thread, measure; return the outcome once it ends."""
        ctx, log = self.ctx, self.log
        ctx.backend.wait(TICK)
        spindle = ctx.backend.spindle()
        log.angle = self.hand * (spindle.angle - self.angle0)
        retract = FOLLOW * max(log.angle, 0.0) / (2 * math.pi) * self.pitch
        try:
            slide(ctx, self.origin + retract * self.axis, force_limit=1e4)
        except SafetyLimitError:
            # a wrist-force spike at the instant the head leaves its thread (the socket takes it)
            if ctx.backend.sleeve_force() < CONTACT_LOST_N and log.travel >= 0.5 * self.pitch:
                return _free(ctx, self.reading, log, note="; wrist force spike at release")
            raise
        force = ctx.backend.sleeve_force()
        stiffness = ctx.config.nut_runner.sleeve_stiffness
        moved = float((np.asarray(ctx.backend.tool_pose().position) - self.origin) @ self.axis)
        rim = moved + force / stiffness - self.x0
        torque = abs(spindle.torque)
        log.peak_torque = max(log.peak_torque, torque)
        if force >= CONTACT_LOST_N:
            log.travel = max(log.travel, rim)
            ctx.memory.of(self.reading.fastener_id).travel = log.travel  # kept should a limit stop it
            if torque < STALL_TORQUE * self.limit:
                log.running_torque = 0.9 * log.running_torque + 0.1 * torque
        now = ctx.backend.time()
        ctx.recorder.sample(
            t=now, spindle_angle=log.angle, spindle_torque=torque, sleeve=force, travel_mm=rim * 1000
        )
        self._append(now - self.t0, torque, abs(spindle.velocity), rim, force, retract)
        return self._judge()

    def _append(self, t: float, torque: float, speed: float, rim: float, force: float,
                retract: float) -> None:
        s = self.series
        s.time.append(t)
        s.angle.append(self.log.angle)
        s.torque.append(torque)
        s.speed.append(speed)
        s.travel.append(rim)
        s.sleeve_force.append(force)
        s.retraction.append(retract)

    def evidence(self) -> ThreadEvidence:
        """Return the series so far as the judge's evidence."""
        s = self.series
        return ThreadEvidence(
            tuple(s.time), tuple(s.angle), tuple(s.torque), tuple(s.speed), tuple(s.travel),
            tuple(s.sleeve_force), tuple(s.retraction), self.pitch, self.length, self.limit,
            self.reading.size, self.x0,
        )

    def _judge(self) -> Outcome | None:
        """Ask the cell's thread judge; stop on a confident verdict, keep turning when it is unsure.

        The hard limits hold whatever the judge says: the spindle never exceeds the torque limit,
        the turn ends at θ_t, and a stall at the limit longer than :data:`HARD_STALL_SECONDS`
        without rotation counts as seized. The arm's axial travel is a second sense of the thread
        (:func:`~primitives.skills.thread_rule.travel_contradiction`): a confident "free" of a head
        that did not rise, or "stripped" of one that rises with its thread, is a disagreement, held
        as unsure (the spindle turns on, and the next cycles' evidence decides); the outcome's
        reason names the overruled verdict, from when to when, and the latest reason.
        """
        evidence = self.evidence()
        judge = self.ctx.models.thread
        probs = judge.probabilities(evidence)
        state = max(probs, key=lambda s: probs[s])
        p = probs[state]
        contradiction = travel_contradiction(state, evidence) if p >= DECLARE_CONFIDENCE else None
        if contradiction is not None:
            now = evidence.time[-1]
            since = self.overruled_from = now if self.overruled_from is None else self.overruled_from
            self.overruled = (f"; {TRAVEL_OVERRULED} {judge.name} {state} p={p:.2f} "
                              f"{since:.2f}–{now:.2f} s, last: {contradiction}")
        if state is ThreadState.TURNING or p < DECLARE_CONFIDENCE or contradiction is not None:
            if stall_cycles(evidence) * TICK >= HARD_STALL_SECONDS and self.log.angle < SEIZE_ANGLE:
                held = f"hard limit: {HARD_STALL_SECONDS:.0f} s stalled{self.overruled}"
                why = f"seized: torque at the {self.limit:.0f} N·m limit, no rotation ({held})"
                return _fault(self.ctx, self.reading, self.log, Fault.SEIZED, why)
            return None
        verdict = f"{judge.name} p={p:.2f} at {evidence.time[-1]:.2f} s{self.overruled}"
        log = self.log
        if state is ThreadState.FREE:
            return _free(self.ctx, self.reading, log, note=f" ({verdict})")
        if state is ThreadState.SEIZED:
            why = f"seized: torque at the {self.limit:.0f} N·m limit, no rotation ({verdict})"
            return _fault(self.ctx, self.reading, log, Fault.SEIZED, why)
        turns = log.angle / (2 * math.pi)
        if state is ThreadState.STRIPPED:
            why = f"stripped: turned {turns:.1f} rev with {log.travel * 1000:.1f} mm travel ({verdict})"
            return _fault(self.ctx, self.reading, log, Fault.STRIPPED, why)
        why = (f"cross-threaded: {turns:.1f} rev at {evidence.torque[-1]:.1f} N·m running torque "
               f"({verdict})")
        return _fault(self.ctx, self.reading, log, Fault.CROSS_THREADED, why)


def _free(ctx: Context, reading: FastenerReading, log: TurnLog, note: str = "") -> Outcome:
    """Stop turning, back off with the fastener in the socket and report the travel."""
    ctx.guard.spindle(0.0, ctx.tool_torque())
    back_off(ctx.guard, 0.02)
    travel_mm = log.travel * 1000
    done = reading.updated(
        travel_mm=travel_mm,
        engaged_length_mm=travel_mm,
        contact_evidence=None,
        sleeve_force=0.0,
        aim_error_mm=None,
        grasp_prob=None,
    )
    turns = log.angle / (2 * math.pi)
    reason = f"free after {turns:.1f} rev, {travel_mm:.1f} mm travel, peak {log.peak_torque:.1f} N·m{note}"
    return Outcome(OutcomeStatus.SUCCEEDED, reason=reason, readings=(done,))


def _fault(ctx: Context, reading: FastenerReading, log: TurnLog, fault: Fault, why: str) -> Outcome:
    """Stop turning and report the fault with its reason."""
    ctx.guard.spindle(0.0, ctx.tool_torque())
    faulty = reading.updated(travel_mm=log.travel * 1000, fault=fault, fault_reason=why)
    return Outcome(OutcomeStatus.FAULT, reason=why, readings=(faulty,))
