"""Each fastener's world truth beside what the loop reported: the row a campaign stores per fastener.

A *false removal* is a fastener reported removed while the simulator says it is not in the bin: the
one error a disassembly cell must never make (docs/campaigns.md). "Sound and reachable" is a
fastener without a fault whose breakaway torque some tool of the rack gives (domain/tool_rack.py);
every other one should be handed over with a true reason.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import TYPE_CHECKING

from domain.tool_rack import capable_tools
from planner.trace import FastenerOutcome, FastenerResult, Trace, TraceStep
from sim.scenario import FaultKind, Scenario

if TYPE_CHECKING:  # the run program loads the simulator: a worker imports it, a report does not
    from api.run_program import RunResult
    from sim.truth import FastenerTruth


@dataclass(frozen=True)
class FastenerFact:
    """One fastener of one run: truth (``true_*``) beside the reported outcome and its cost."""

    fastener_id: str
    kind: str
    size: str
    plane: str  # the cover's outward normal: +z horizontal, ±x/±y vertical, "tilted" any other
    obstacle: bool  # an obstacle lay over it at the start
    true_fault: str
    true_state: str
    truly_removed: bool  # out of its thread (free, held or in the bin)
    in_bin: bool
    sound_reachable: bool
    outcome: str
    reason: str
    steps: int
    replans: int
    reinserts: int
    sim_seconds: float
    cycle_seconds: float
    task_key: str = ""  # the task it belongs to, as the store gives it back

    @property
    def false_removal(self) -> bool:
        """Return whether it was reported removed while the truth says it is not in the bin."""
        return self.outcome == FastenerOutcome.REMOVED.value and not self.in_bin


@dataclass(frozen=True)
class Perception:
    """A run's perception figures (docs/cross-validation.md, Counting)."""

    misjudgments: int = 0  # decided facts the next step's evidence contradicted (every run has these)
    truth_misjudgments: int = 0  # decided facts the simulator's truth contradicted, per step
    disagreements: int = 0  # facts two modalities decided oppositely (each when it began)
    sensing_actions: int = 0  # locate, probe and explore dispatched


@dataclass(frozen=True)
class TaskResult:
    """What a worker hands back for one task: the run's end and every fastener's fact."""

    key: str
    run_status: str
    message: str
    steps: int
    replans: int
    sim_seconds: float
    wall_seconds: float
    worker: str
    started_at: float  # epoch seconds
    facts: tuple[FastenerFact, ...]
    perception: Perception = field(default_factory=lambda: Perception())


def facts_of(scenario: Scenario, result: RunResult) -> tuple[FastenerFact, ...]:
    """Return every fastener's truth beside its reported end, in the trace's order."""
    truth = result.world_truth()
    trace = result.trace
    return tuple(
        _fact(scenario, trace, reported, truth.fasteners[reported.id], reported.id in truth.in_bin)
        for reported in trace.fasteners
    )


def _fact(
    scenario: Scenario, trace: Trace, reported: FastenerResult, truth: FastenerTruth, in_bin: bool
) -> FastenerFact:
    spec = scenario.fastener(reported.id)
    steps = [s for s in trace.steps if s.fastener == reported.id]
    return FastenerFact(
        fastener_id=reported.id,
        kind=spec.kind,
        size=spec.size,
        plane=_plane(scenario.cover(spec.cover).normal),
        obstacle=any(spec.id in o.heads for o in scenario.obstacles),
        true_fault=truth.fault.value,
        true_state=truth.state.value,
        truly_removed=truth.removed,
        in_bin=in_bin,
        sound_reachable=spec.fault is FaultKind.NONE
        and bool(capable_tools(spec.kind, spec.size, spec.breakaway())),
        outcome=reported.outcome.value,
        reason=reported.reason,
        steps=reported.steps,
        replans=sum(s.plan_changed and s.index > 0 for s in steps),
        reinserts=sum((s.action or "").startswith("(re-insert ") for s in steps),
        sim_seconds=reported.sim_seconds,
        cycle_seconds=cycle_seconds(steps),
    )


def cycle_seconds(steps: list[TraceStep]) -> float:
    """Return the sim time from the start of a fastener's first step to the end of its last."""
    if not steps:
        return 0.0
    return steps[-1].sim_time - (steps[0].sim_time - steps[0].sim_seconds)


def _plane(normal: str | tuple[float, float, float]) -> str:
    """Return the report's name of a cover's normal: its own, or "tilted" for a direction."""
    return normal if isinstance(normal, str) else "tilted"
