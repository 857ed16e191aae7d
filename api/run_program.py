"""What a run executes: scenario → executor → replan loop → trace (the composition root of a run).

The executor comes from an :data:`ExecutorFactory` in :data:`EXECUTORS`: ``sim`` builds the
PyBullet world of the scenario behind the primitives' robot executor (the default);
``scripted`` is the seeded scripted cell, a test double with the scenario's fastener count.
The executor is wrapped so that every dispatch announces ``step-started`` before it runs.
"""

from __future__ import annotations

from collections.abc import Callable, Iterator, Set
from contextlib import AbstractContextManager, contextmanager, nullcontext
from dataclasses import dataclass

from domain.executor import Executor
from domain.observation import Observation
from domain.outcome import Outcome
from planner.replan_loop import LoopConfig, ReplanLoop, RunObserver
from planner.trace import Trace
from predicates.grounding import SENSED_BY, ground
from primitives.robot_executor import RobotExecutor
from sim.doubles.scripted_cell import ScriptedCell
from sim.scenario import Scenario, parse_scenario
from sim.world import build_backend


@dataclass(frozen=True)
class RunSpec:
    """One run as the worker receives it."""

    run_id: str
    scenario_name: str
    scenario_text: str
    seed: int
    max_steps: int = 4000
    time_limit: float | None = None


ExecutorFactory = Callable[[Scenario, int], AbstractContextManager[Executor]]
RunProgram = Callable[[RunSpec, RunObserver, Callable[[], bool]], Trace]


def scripted_executor(scenario: Scenario, seed: int) -> AbstractContextManager[Executor]:
    """Return the scripted cell (test double) with as many fasteners as the scenario, seeded."""
    return nullcontext(ScriptedCell.random_pack(len(scenario.fasteners), seed=seed))


@contextmanager
def sim_executor(scenario: Scenario, seed: int) -> Iterator[Executor]:
    """Build the scenario's PyBullet world and drive it through the robot executor; close it after."""
    backend = build_backend(scenario, seed)
    try:
        yield RobotExecutor(backend)
    finally:
        backend.close()


EXECUTORS: dict[str, ExecutorFactory] = {"sim": sim_executor, "scripted": scripted_executor}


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
    """Runs a scenario through the replan loop with executors from ``factory``."""

    factory: ExecutorFactory = sim_executor

    def __call__(self, spec: RunSpec, observer: RunObserver, should_stop: Callable[[], bool]) -> Trace:
        """Execute one run and return its trace."""
        scenario = parse_scenario(spec.scenario_text, source=spec.scenario_name)
        config = LoopConfig(
            scenario=scenario.name, seed=spec.seed, max_steps=spec.max_steps, time_limit=spec.time_limit
        )
        with self.factory(scenario, spec.seed) as executor:
            announcing = AnnouncingExecutor(executor, observer)
            loop = ReplanLoop(
                announcing, ground, SENSED_BY, config, observer=observer, should_stop=should_stop
            )
            return loop.run()


def _text(action: str, args: tuple[str, ...]) -> str:
    return f"({' '.join((action, *args))})"
