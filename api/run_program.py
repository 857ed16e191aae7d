"""The one run program: scenario → cell → replan loop → trace, for the CLI, the service and the benches.

:func:`replan_loop` is the single place the loop is wired to the predicates' grounding.
:func:`run_scenario` runs a parsed scenario on a cell made by a :data:`CellFactory` from
:data:`CELLS`: ``sim`` builds the scenario's PyBullet world behind the primitives' robot
executor (the default) and also returns the world's ground truth at the end; ``scripted`` is the
seeded scripted cell, a test double with the scenario's fastener count. With an observer, every
dispatch announces ``step-started`` before it runs. :class:`ReplanProgram` is the same program
in the form the service's run worker calls (a :class:`RunSpec` in, the trace out).
"""

from __future__ import annotations

import dataclasses
from collections.abc import Callable, Iterator, MutableMapping, Set
from contextlib import AbstractContextManager, contextmanager, nullcontext
from dataclasses import dataclass

from api.perception_audit import TruthTrail
from api.run_header import run_header
from domain.errors import BackendError, check_registry
from domain.executor import Executor
from domain.observation import Observation
from domain.outcome import Outcome
from planner.pack_planner import Signature, Template
from planner.problem_builder import DomainModel
from planner.replan_loop import Grounder, LoopConfig, ReplanLoop, RunObserver
from planner.run_record import RecordingExecutor, RunRecord
from planner.template_store import TemplateStore, store_path
from planner.trace import Trace
from predicates.grounding import DEFAULT_MODE, GROUNDINGS, SENSED_BY, SOLO, TESTED_BY
from predicates.grounding import grounder as predicate_grounder
from primitives.robot_executor import RobotExecutor
from primitives.skill_models import SkillModels
from sim.doubles.scripted_cell import ScriptedCell
from sim.scenario import Scenario, load_scenario, parse_scenario
from sim.truth import WorldTruth
from sim.world import build_backend


@dataclass(frozen=True)
class RunSpec:
    """One run as the service's worker receives it."""

    run_id: str
    scenario_name: str
    scenario_text: str
    seed: int
    max_steps: int = 4000
    time_limit: float | None = None


@dataclass(frozen=True)
class Cell:
    """The executor of one run and, from a simulator, a reader of the world's ground truth."""

    executor: Executor
    truth: Callable[[], WorldTruth] | None = None
    state_hash: Callable[[], str] | None = None  # the world's state hash, from a simulator


@dataclass(frozen=True)
class RunResult:
    """A run's trace and, from a simulated cell, the world's ground truth when the run ended."""

    trace: Trace
    truth: WorldTruth | None = None
    record: RunRecord | None = None  # what the decisions were made from (docs/replay.md)
    truths: tuple[WorldTruth, ...] = ()  # a simulated world's truth at each step (api/perception_audit.py)

    def world_truth(self) -> WorldTruth:
        """Return the simulated world's ground truth; a run on a cell without one has none to give."""
        if self.truth is None:
            raise BackendError(f"run {self.trace.scenario!r} was not simulated: no ground truth")
        return self.truth


CellFactory = Callable[[Scenario, int, str], AbstractContextManager[Cell]]  # scenario, seed, grounding
RunProgram = Callable[[RunSpec, RunObserver, Callable[[], bool]], Trace]


def replan_loop(
    executor: Executor,
    config: LoopConfig,
    observer: RunObserver | None = None,
    should_stop: Callable[[], bool] | None = None,
    *,
    grounding: str = DEFAULT_MODE,
    grounder: Grounder | None = None,
    model: DomainModel | None = None,
    templates: MutableMapping[Signature, Template] | None = None,
) -> ReplanLoop:
    """Return the replan loop over ``executor``, grounded by the predicates of mode ``grounding``.

    ``grounding`` is ``geometric`` (the hand-set rules) or ``neural`` (the shipped torch models);
    ``grounder`` replaces it outright (the planner bench wraps :func:`~predicates.grounding.ground`
    to record every state); ``templates`` is a template cache to share with other loops of the
    same domain and engine (default: the persistent store in the user's cache folder). Raises
    :class:`~domain.errors.RegistryMismatchError` when the groundings or the executor's actions
    do not match the PDDL domain both ways.
    """
    model = model or DomainModel()
    check_registry("grounding", GROUNDINGS, model.predicate_names)
    chosen = grounder or predicate_grounder(grounding)
    if templates is None:  # solved templates persist across processes (planner/template_store.py)
        templates = TemplateStore(store_path(model.text, config.engine))
    return ReplanLoop(
        executor, chosen, SENSED_BY, config, model=model, observer=observer, should_stop=should_stop,
        templates=templates, tested_by=getattr(chosen, "tested_by", TESTED_BY),
        tested_on=getattr(chosen, "tested_on", None),
    )


def pack_drawing(scenario: Scenario) -> dict[str, object]:
    """Return what the viewer's pack map draws: the covers (m, world frame) and the obstacles."""
    return {
        "covers": [
            {"id": c.id, "center": list(c.center), "size": list(c.size),
             "normal": c.normal if isinstance(c.normal, str) else list(c.normal)}
            for c in scenario.covers
        ],
        "obstacles": [
            {"id": o.id, "kind": o.kind, "over": o.over if isinstance(o.over, str) else list(o.over)}
            for o in scenario.obstacles
        ],
    }


def skill_models(mode: str = DEFAULT_MODE) -> SkillModels:
    """Return what the skills judge their sensor data with on the groundings of ``mode``.

    A "-solo" mode's skills are its base mode's: cross-validation is the groundings' business.
    """
    if mode.removesuffix(SOLO) == "neural":
        from predicates.detector.neural_detector import load_fastener_detector  # torch only when asked
        from predicates.thread.thread_net import load_thread_net

        return SkillModels(detector=load_fastener_detector(), thread=load_thread_net())
    return SkillModels()


def scripted_cell(scenario: Scenario, seed: int, grounding: str) -> AbstractContextManager[Cell]:
    """Return the scripted cell (test double) with as many fasteners as the scenario, seeded.

    The scripted cell synthesises its readings and runs no skill: ``grounding`` chooses no models.
    """
    return nullcontext(Cell(ScriptedCell.random_pack(len(scenario.fasteners), seed=seed)))


@contextmanager
def sim_cell(scenario: Scenario, seed: int, grounding: str) -> Iterator[Cell]:
    """Build the scenario's PyBullet world and drive it through the robot executor; close it after.

    The skills judge their sensor data with the :func:`skill_models` of ``grounding``.
    """
    models = skill_models(grounding)
    backend = build_backend(scenario, seed)
    try:
        yield Cell(RobotExecutor(backend, models=models), backend.truth, backend.state_hash)
    finally:
        backend.close()


CELLS: dict[str, CellFactory] = {"sim": sim_cell, "scripted": scripted_cell}


def run_library_scenario(
    name_or_path: str, seed: int | None = None, grounding: str = DEFAULT_MODE
) -> RunResult:
    """Run a library scenario (or a scenario file) on the simulator, with its own seed by default."""
    return run_scenario(load_scenario(name_or_path), seed, grounding=grounding)


def run_scenario(
    scenario: Scenario,
    seed: int | None = None,
    *,
    factory: CellFactory = sim_cell,
    observer: RunObserver | None = None,
    should_stop: Callable[[], bool] | None = None,
    max_steps: int = 4000,
    time_limit: float | None = None,
    grounding: str = DEFAULT_MODE,
) -> RunResult:
    """Run ``scenario`` (its own seed unless ``seed`` is given) on a cell from ``factory``."""
    seed = scenario.seed if seed is None else seed
    config = LoopConfig(
        scenario=scenario.name,
        seed=seed,
        max_steps=max_steps,
        time_limit=time_limit,
        pack=pack_drawing(scenario),
    )
    loop_grounder = predicate_grounder(grounding)  # before the world: a bad mode costs no scene
    header = run_header(
        scenario, grounding, loop_grounder.thresholds, config, loop_grounder.false_thresholds
    )
    with factory(scenario, seed, grounding) as cell:
        if cell.truth is not None:  # a simulator: the viewer draws each head's true place beside the estimate
            start = cell.truth()
            truth = {fid: list(t.pose.position) for fid, t in start.fasteners.items()}
            config = dataclasses.replace(config, pack={**config.pack, "truth": truth})
        recording = RecordingExecutor(cell.executor, header, cell.state_hash)
        trail = None if cell.truth is None else TruthTrail(recording, cell.truth)
        inner: Executor = recording if trail is None else trail
        executor = inner if observer is None else AnnouncingExecutor(inner, observer)
        trace = replan_loop(executor, config, observer, should_stop, grounder=loop_grounder).run()
        truths = () if trail is None else tuple(trail.truths)
        return RunResult(trace, None if cell.truth is None else cell.truth(), recording.record, truths)


class AnnouncingExecutor:
    """An executor that tells the observer when each dispatch starts."""

    def __init__(self, inner: Executor, observer: RunObserver) -> None:
        self.inner = inner
        self.observer = observer
        self.dispatched = 0

    def action_names(self) -> Set[str]:
        """Return the inner executor's actions."""
        return self.inner.action_names()

    def initial_observation(self) -> Observation:
        """Sense the cell before the first plan."""
        return self.inner.initial_observation()

    def execute(self, action: str, args: tuple[str, ...], observation: Observation) -> Outcome:
        """Announce ``step-started``, then dispatch."""
        self.observer.on_event("step-started", {"dispatch": self.dispatched, "action": _text(action, args)})
        self.dispatched += 1
        return self.inner.execute(action, args, observation)

    def time(self) -> float:
        """Return the backend clock."""
        return self.inner.time()


@dataclass(frozen=True)
class ReplanProgram:
    """The run program as the service's worker calls it, with cells from ``factory``."""

    factory: CellFactory = sim_cell

    def __call__(self, spec: RunSpec, observer: RunObserver, should_stop: Callable[[], bool]) -> Trace:
        """Execute one run and return its trace."""
        scenario = parse_scenario(spec.scenario_text, source=spec.scenario_name)
        result = run_scenario(
            scenario,
            spec.seed,
            factory=self.factory,
            observer=observer,
            should_stop=should_stop,
            max_steps=spec.max_steps,
            time_limit=spec.time_limit,
        )
        return result.trace


def _text(action: str, args: tuple[str, ...]) -> str:
    return f"({' '.join((action, *args))})"
