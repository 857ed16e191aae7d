"""RobotExecutor: the :class:`~domain.executor.Executor` that runs PDDL actions as robot skills.

The registry is an explicit dict from PDDL action name to primitive class
(no folder scanning, no metaclass); a test checks it against ``domain/disassembly.pddl`` both ways.
The executor also keeps what only the dispatch history knows: which fastener the
tool is committed to, which one it holds, and the obstacles seen so far.
"""

from __future__ import annotations

from collections.abc import Mapping, Set
from types import MappingProxyType

from domain.errors import lookup
from domain.observation import FastenerKind, FastenerReading, Fault, Observation, ToolReading
from domain.outcome import Outcome, OutcomeStatus
from domain.robot_backend import FastenerPrior, RobotBackend
from domain.tool_rack import beyond_every_tool, tools_for
from primitives.cell_config import CellConfig
from primitives.primitive import Primitive
from primitives.skill_memory import SkillMemory
from primitives.skill_models import SkillModels
from primitives.skills.change_tool import ChangeTool
from primitives.skills.deposit import Deposit
from primitives.skills.explore import Explore
from primitives.skills.fumble import Fumble
from primitives.skills.grasp import Grasp
from primitives.skills.hand_over import HandOver
from primitives.skills.insert import Insert
from primitives.skills.locate import Locate
from primitives.skills.mate import Mate
from primitives.skills.probe import Probe
from primitives.skills.push import Push
from primitives.skills.reinsert import ReInsert
from primitives.skills.release import Release
from primitives.skills.retract import Retract
from primitives.skills.search import Search
from primitives.skills.unfasten import Unfasten
from primitives.skills.withdraw import Withdraw

PRIMITIVES: Mapping[str, type[Primitive]] = MappingProxyType(
    {
        "change-tool": ChangeTool,
        "locate": Locate,
        "push": Push,
        "mate": Mate,
        "insert": Insert,
        "probe": Probe,
        "fumble": Fumble,
        "search": Search,
        "re-insert": ReInsert,
        "explore": Explore,
        "grasp": Grasp,
        "unfasten": Unfasten,
        "deposit": Deposit,
        "retract": Retract,
        "withdraw": Withdraw,
        "release": Release,
        "hand-over": HandOver,
    }
)

COMMITS = frozenset({"mate", "explore"})
RELEASES = frozenset({"deposit", "retract", "withdraw", "release"})


class RobotExecutor:
    """Dispatch PDDL actions to skills on a robot backend, tracking tool commitment and holding."""

    def __init__(
        self,
        backend: RobotBackend,
        config: CellConfig | None = None,
        registry: Mapping[str, type[Primitive]] = PRIMITIVES,
        models: SkillModels | None = None,
    ) -> None:
        self.backend = backend
        self.config = config or CellConfig()
        self.memory = SkillMemory()
        self.models = models or SkillModels()
        self.skills: dict[str, Primitive] = {
            name: cls(backend, self.config, self.memory, self.models) for name, cls in registry.items()
        }
        self.committed: str | None = None
        self.holding: str | None = None
        self.obstacles: tuple[str, ...] = ()

    def action_names(self) -> Set[str]:
        """Return the PDDL actions with a registered skill."""
        return frozenset(self.skills)

    def initial_observation(self) -> Observation:
        """Return the pack drawing's fasteners (nothing located yet) and the mounted tool.

        A fastener whose expected torque no tool of the rack gives needs a person from the start:
        it is handed over before anything is tried on it (domain/tool_rack.py).
        """
        readings = {p.fastener_id: drawing_reading(p) for p in self.backend.priors()}
        return Observation(readings, self._tool(), self.obstacles, self.backend.time())

    def execute(self, action: str, args: tuple[str, ...], observation: Observation) -> Outcome:
        """Run the skill registered under ``action``; raise UnknownNameError for unknown names."""
        skill = lookup(self.skills, action, "action")
        worked_on = self.committed
        outcome = skill.run(args, observation)
        self._track(action, args, outcome)
        readings = self._reconcile_part(worked_on or (args[-1] if args else None), outcome, observation)
        return Outcome(
            status=outcome.status,
            reason=outcome.reason,
            readings=readings,
            tool=self._tool(),
            obstacles=self.obstacles,
            telemetry=outcome.telemetry,
            sim_seconds=outcome.sim_seconds,
        )

    def time(self) -> float:
        """Return the backend clock."""
        return self.backend.time()

    def _track(self, action: str, args: tuple[str, ...], outcome: Outcome) -> None:
        """Update commitment, holding and the obstacle list from what the skill did."""
        fastener = args[-1] if args else None
        if outcome.obstacles is not None:
            self.obstacles = tuple(sorted(set(self.obstacles) | set(outcome.obstacles)))
        if action in COMMITS and outcome.ok:
            self.committed = fastener
        if action == "unfasten" and outcome.ok:
            self.holding = fastener
        if action in RELEASES and outcome.status is not OutcomeStatus.FAILED:
            self.committed = None
            self.holding = None
        if action == "deposit" and outcome.status is OutcomeStatus.FAILED:
            self.holding = None  # the part fell elsewhere: the hand is empty, the fastener is not removed
            self.committed = None

    def _reconcile_part(
        self, worked_on: str | None, outcome: Outcome, observation: Observation
    ) -> tuple[FastenerReading, ...]:
        """Believe the part-presence sensor over the dispatch history; return the outcome's readings.

        A fastener can come off its thread after its skill gave up (a cross-threaded screw freed
        by the last turn of a failed unfasten): the tool then carries it into the next fastener's
        work, and the next deposit would count the wrong part. A part in a tool that should be
        empty is the fastener the tool last worked on (the tool is emptied at every deposit): it
        is held and committed again, with its fault cleared, so the planner deposits it.
        """
        readings = outcome.readings
        if self.holding is not None or worked_on is None or not self.backend.part_present():
            return readings
        self.holding = self.committed = worked_on
        previous = {r.fastener_id: r for r in readings}.get(worked_on) or observation.fasteners.get(worked_on)
        if previous is None:
            return readings
        came_out = previous.updated(
            fault=None, fault_reason="", travel_mm=previous.engaged_length_mm or previous.travel_mm
        )
        return (*[r for r in readings if r.fastener_id != worked_on], came_out)

    def _tool(self) -> ToolReading:
        return ToolReading(self.backend.mounted_tool(), self.holding, 1.0, self.committed)


def drawing_reading(prior: FastenerPrior) -> FastenerReading:
    """Return what the drawing tells of a fastener, with the hand-over reason if no tool turns it."""
    reading = FastenerReading(
        prior.fastener_id, FastenerKind(prior.kind), prior.size, expected_torque=prior.expected_torque,
        pitch_mm=prior.pitch_mm,
    )
    torque = prior.expected_torque
    if torque is not None and not tools_for(prior.kind, prior.size, torque):
        why = beyond_every_tool(prior.kind, prior.size, torque)
        return reading.updated(fault=Fault.BEYOND_TOOLS, fault_reason=why)
    return reading
