"""A service process whose cell is slowed down, so a test can kill it mid-run (run as a script).

Usage: ``python tests/api/slow_server.py PORT`` with ``UNFASTEN_DATABASE_URL`` set. Runs execute
in child processes (the service default), so the kill also tests that they die with the server.
"""

from __future__ import annotations

import sys
import time
from collections.abc import Set
from contextlib import AbstractContextManager, nullcontext

import uvicorn

from api.main import create_app
from api.run_program import Cell, ReplanProgram
from domain.observation import Observation
from domain.outcome import Outcome
from sim.doubles.scripted_cell import ScriptedCell
from sim.scenario import Scenario

DELAY_S = 0.15


class SlowCell:
    """The scripted cell, sleeping before each action."""

    def __init__(self, inner: ScriptedCell) -> None:
        self.inner = inner

    def action_names(self) -> Set[str]:
        return self.inner.action_names()

    def initial_observation(self) -> Observation:
        return self.inner.initial_observation()

    def execute(self, action: str, args: tuple[str, ...], observation: Observation) -> Outcome:
        time.sleep(DELAY_S)
        return self.inner.execute(action, args, observation)

    def time(self) -> float:
        return self.inner.time()


def slow_factory(scenario: Scenario, seed: int, grounding: str) -> AbstractContextManager[Cell]:
    return nullcontext(Cell(SlowCell(ScriptedCell.random_pack(len(scenario.fasteners), seed=seed))))


if __name__ == "__main__":
    # by module name, not __main__: each run's child process imports the factory to unpickle it
    import slow_server

    app = create_app(program=ReplanProgram(slow_server.slow_factory))
    uvicorn.run(app, host="127.0.0.1", port=int(sys.argv[1]), log_level="warning")
