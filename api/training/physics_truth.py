"""The simulator's truth at each recorded step, by running the recorded dispatches again (docs/learning.md).

A run record keeps what the skills returned, not what was true (docs/replay.md). For a run the
simulator made, the truth can be had again: build the recorded scenario with the recorded seed,
send the recorded actions in the recorded order to the robot executor (each with the observation
merged the way the loop merges it), and read the truth after each. Since a scenario and a seed
give the same world bit for bit, the world's state hash after each dispatch must equal the
recorded one; where it does not (another simulator, changed skills or skill models), the truth
stops there and the later steps keep the labels of what happened next.
"""

from __future__ import annotations

from collections.abc import Callable, Hashable, Mapping
from dataclasses import dataclass, field

from api.run_program import skill_models
from planner.replan_loop import merge
from planner.run_record import RecordedDispatch, RunRecord
from primitives.robot_executor import RobotExecutor
from sim.backend import PyBulletBackend
from sim.scenario import Scenario
from sim.world import build_backend

# (backend after the dispatch, its executor, the dispatch as recorded) → label per fastener id
TruthReader = Callable[[PyBulletBackend, RobotExecutor, RecordedDispatch], Mapping[str, Hashable]]
Progress = Callable[[str], None]


@dataclass(frozen=True)
class TruthAlong:
    """The truth read after each dispatch, how many dispatches matched the record, and why it stopped."""

    labels: Mapping[tuple[int, str], Hashable] = field(default_factory=dict)  # (dispatch, fastener) → truth
    verified: int = 0  # dispatches whose world state hash equalled the recorded one
    stopped: str = ""  # why the truth ends before the record does ("" if it does not)


def truth_along(record: RunRecord, read: TruthReader, wanted: Callable[[RecordedDispatch], bool],
                progress: Progress = lambda _: None) -> TruthAlong:
    """Run ``record``'s dispatches again on its scenario and seed; read the truth after ``wanted`` ones."""
    if not record.dispatches or any(d.state_hash is None for d in record.dispatches):
        return TruthAlong(stopped="not recorded on a simulator (no world state hashes)")
    if not any(wanted(d) for d in record.dispatches):
        return TruthAlong()
    scenario = Scenario.model_validate(record.header["scenario_spec"])
    seed = int(record.header.get("seed", scenario.seed))
    backend = build_backend(scenario, seed)
    try:
        executor = RobotExecutor(backend, models=skill_models(str(record.header.get("grounding", "neural"))))
        return _along(record, backend, executor, read, wanted, progress)
    finally:
        backend.close()


def _along(record: RunRecord, backend: PyBulletBackend, executor: RobotExecutor, read: TruthReader,
           wanted: Callable[[RecordedDispatch], bool], progress: Progress) -> TruthAlong:
    labels: dict[tuple[int, str], Hashable] = {}
    obs = executor.initial_observation()
    end = 1 + max((k for k, d in enumerate(record.dispatches) if wanted(d)), default=-1)
    for k, dispatch in enumerate(record.dispatches[:end]):  # nothing to read after the last wanted one
        outcome = executor.execute(dispatch.action, dispatch.args, obs)
        if backend.state_hash() != dispatch.state_hash:
            action = f"({' '.join((dispatch.action, *dispatch.args))})"
            return TruthAlong(labels, k, f"world state hash differs after dispatch {k} {action}")
        obs = merge(obs, outcome)
        if wanted(dispatch):
            labels.update({(k, fid): label for fid, label in read(backend, executor, dispatch).items()})
    progress(f"{record.header.get('scenario', '?')}: truth of {len(labels)} evidence items")
    return TruthAlong(labels, end)
