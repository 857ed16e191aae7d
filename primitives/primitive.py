"""The template method every skill follows (docs/architecture.md, "One step").

Public :meth:`Primitive.run` checks what the skill declares it needs (the
mounted tool, the number of arguments, the safety limits before it starts),
runs the abstract :meth:`Primitive._run` under a :class:`SafetyGuard`, turns a
limit stop into an ``LIMIT_STOP`` outcome, and stamps the telemetry and the sim
seconds on the outcome. Skills never return a symbolic state, only readings.
"""

from __future__ import annotations

import dataclasses
from abc import ABC, abstractmethod
from dataclasses import dataclass, field
from typing import ClassVar

from domain.errors import ProtectiveStopError, SafetyLimitError
from domain.observation import FastenerKind, FastenerReading, Observation
from domain.outcome import Outcome, OutcomeStatus
from domain.robot_backend import RobotBackend, ToolName
from domain.tool_rack import is_spindle
from primitives.cell_config import CellConfig
from primitives.limit_table import protective_limits
from primitives.motion.transit import back_off
from primitives.recorder import Recorder
from primitives.safety_guard import SafetyGuard
from primitives.skill_memory import SkillMemory
from primitives.skill_models import SkillModels

RECOVERY_BACK_OFF = 0.03  # m
RECOVERY_TRIES = 3  # back-offs after a stop before the tool is left where the controller stopped it


@dataclass
class Context:
    """What one run of a skill works with."""

    backend: RobotBackend
    guard: SafetyGuard
    recorder: Recorder
    observation: Observation
    args: tuple[str, ...]
    config: CellConfig
    memory: SkillMemory = field(default_factory=SkillMemory)
    models: SkillModels = field(default_factory=SkillModels)

    def reading(self, fastener_id: str) -> FastenerReading:
        """Return the latest reading of a fastener (a bare one from the drawing if none yet)."""
        known = self.observation.fasteners.get(fastener_id)
        if known is not None:
            return known
        for prior in self.backend.priors():
            if prior.fastener_id == fastener_id:
                return FastenerReading(
                    fastener_id, FastenerKind(prior.kind), prior.size, expected_torque=prior.expected_torque,
                    pitch_mm=prior.pitch_mm,
                )
        return FastenerReading(fastener_id, FastenerKind.SCREW, "M10")

    def tool_torque(self) -> float:
        """Return the spindle torque limit (N·m) of the mounted tool (its rated torque)."""
        return self.config.limits.torque_of(self.backend.mounted_tool())

    def sample_forces(self) -> None:
        """Record the wrist force, the sleeve force and the spindle state at this instant."""
        wrench = self.backend.wrench()
        spindle = self.backend.spindle()
        self.recorder.sample(
            t=self.backend.time(),
            fx=wrench.force[0],
            fy=wrench.force[1],
            fz=wrench.force[2],
            sleeve=self.backend.sleeve_force(),
            spindle_angle=spindle.angle,
            spindle_torque=spindle.torque,
        )


class Primitive(ABC):
    """A robot skill registered under a PDDL action name."""

    name: ClassVar[str]
    # the end effector the skill needs mounted; ``NUT_RUNNER`` stands for any spindle tool of the rack
    tool: ClassVar[ToolName | None] = None
    arity: ClassVar[int] = 1

    def __init__(
        self,
        backend: RobotBackend,
        config: CellConfig | None = None,
        memory: SkillMemory | None = None,
        models: SkillModels | None = None,
    ) -> None:
        self.backend = backend
        self.config = config or CellConfig()
        self.memory = memory or SkillMemory()
        self.models = models or SkillModels()

    def run(self, args: tuple[str, ...], observation: Observation) -> Outcome:
        """Check the declared needs, run the skill under the safety guard, stamp telemetry and time."""
        start = self.backend.time()
        if len(args) != self.arity:
            return Outcome(
                OutcomeStatus.FAILED, reason=f"{self.name} takes {self.arity} argument(s), got {args}"
            )
        if self.tool is not None and not _fits(self.tool, self.backend.mounted_tool()):
            mounted = self.backend.mounted_tool()
            return Outcome(
                OutcomeStatus.FAILED, reason=f"{self.name} needs the {self.tool}, {mounted} is mounted"
            )
        active = protective_limits(self.name, self.config.limits, self.backend.mounted_tool())
        guard = SafetyGuard(self.backend, self.config.limits, active)
        recorder = Recorder()
        # the limits this run was held to, so that a plot of its forces can draw them
        recorder.sample(limit_force=active.force, limit_torque=active.torque)
        ctx = Context(self.backend, guard, recorder, observation, args, self.config, self.memory, self.models)
        try:
            guard.arm()
            self._start_safe(guard)
            outcome = self._run(ctx)
        except SafetyLimitError as exc:
            if isinstance(exc, ProtectiveStopError):
                record_stop(recorder, exc)
            self._make_safe(guard)
            outcome = Outcome(
                OutcomeStatus.LIMIT_STOP, reason=f"{self.name} stopped: {exc}", readings=self._after_stop(ctx)
            )
        return dataclasses.replace(
            outcome, telemetry=recorder.telemetry(), sim_seconds=self.backend.time() - start
        )

    def _make_safe(self, guard: SafetyGuard) -> None:
        """After a limit stop: stop the spindle and back the tool off the contact along its axis."""
        if is_spindle(self.backend.mounted_tool()):
            self.backend.set_spindle(0.0, self.config.limits.torque_of(self.backend.mounted_tool()))
        guard.phase("recovery")
        for _ in range(RECOVERY_TRIES):
            try:
                back_off(guard, RECOVERY_BACK_OFF)
                return
            except SafetyLimitError:
                continue  # the controller stopped and backed off once more: go on from there

    def _after_stop(self, ctx: Context) -> tuple[FastenerReading, ...]:
        """Return the fastener's reading after a limit stop: the sleeve was backed off, no contact state."""
        known = [a for a in ctx.args if a in ctx.observation.fasteners]
        if not known:
            return ()
        reading = ctx.reading(known[-1])
        return (reading.updated(sleeve_force=self.backend.sleeve_force(), contact_evidence=None),)

    def _start_safe(self, guard: SafetyGuard) -> None:
        """Check the limits before starting; a contact left by an earlier stop is backed off first."""
        try:
            guard.check()
        except SafetyLimitError:
            self._make_safe(guard)
            guard.check()

    @abstractmethod
    def _run(self, ctx: Context) -> Outcome:
        """Do the skill; return its outcome with readings (telemetry is added by :meth:`run`)."""


def _fits(needed: ToolName, mounted: ToolName) -> bool:
    """Return whether ``mounted`` serves a skill that declares ``needed`` (any nut-runner for one)."""
    if needed is ToolName.NUT_RUNNER:
        return is_spindle(mounted)
    return mounted is needed


def record_stop(recorder: Recorder, exc: ProtectiveStopError) -> None:
    """Put a protective stop into the step's telemetry: the curve at control rate, peak, limit, timing."""
    stop = exc.stop
    recorder.sample(stop_peak=stop.peak, stop_limit=stop.limit, stop_ratio=stop.ratio,
                    stop_ms=1000 * stop.seconds_to_stop, stop_breach_t=stop.breach_time,
                    stop_backed_off_mm=stop.backed_off_mm)
    for t, value in zip(stop.curve_t, stop.curve_value, strict=True):
        recorder.sample(stop_t=t, stop_value=value)
