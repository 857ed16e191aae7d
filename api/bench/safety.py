"""The safety bench: every protective stop over library and generated packs, and hard contacts.

Each pack runs twice in one process on the same seed: on the guarded cell (the controller's
protective monitor at every physics step, force-limited drives, speeds near the work clamped;
docs/safety.md) and on the same cell unguarded, where only the skills' checks after each move stop
a motion (what the product did before the monitor). After every step the simulator reports the
largest raw contact force the tool took, so an overshoot counts whether or not anything stopped
it. Hard cases drive the bare backend into rigid things at speed: the closed fingers down onto
the cover, the socket sideways into a head, the sleeve down onto a cable, the fingers sideways
into a nut on its stud.
"""

from __future__ import annotations

import functools
from collections import defaultdict
from collections.abc import Callable, Iterator, Sequence
from contextlib import contextmanager
from dataclasses import dataclass, field

from api.bench.bench_row import BenchRow
from api.bench.percentile import percentile
from api.bench.report import BenchReport, Progress
from api.run_program import Cell, run_scenario, skill_models
from domain.errors import ProtectiveStopError
from domain.executor import Executor
from domain.geometry import Pose
from domain.observation import Observation
from domain.outcome import Outcome, OutcomeStatus
from domain.protective_stop import ProtectiveLimits
from domain.robot_backend import ToolName
from primitives.robot_executor import RobotExecutor
from sim.backend import PyBulletBackend
from sim.pack_generator import PackRecipe, generate_pack
from sim.scenario import Scenario, library, load_scenario
from sim.world import build_backend

TARGETS = (
    "targets: peak ≤ 1.1 × the active limit in every stop, breach to stop ≤ 2 ms, "
    "no step above 1.1 × unstopped"
)
PEAK_RATIO = 1.1
STOP_MS = 2.0
MODES = {"guarded": True, "unguarded": False}  # unguarded: the cell before the protective monitor
DOWN = (0.0, 0.0, 0.0, 1.0)  # tool z up: the tool approaches along world −z


@dataclass(frozen=True)
class StepForce:
    """One dispatched skill: the armed limit, the largest raw contact force, and its stop if any."""

    skill: str
    limit: float
    peak: float
    stopped: bool
    stop_peak: float | None = None
    stop_ms: float | None = None


@dataclass
class _Tally:
    steps: list[StepForce] = field(default_factory=list)
    removed: int = 0
    fasteners: int = 0


class PeakRecorder:
    """An executor that notes each step's armed limit, its peak contact force and its stop."""

    def __init__(self, inner: Executor, backend: PyBulletBackend, log: list[StepForce]) -> None:
        self._inner = inner
        self._backend = backend
        self._log = log

    def action_names(self) -> frozenset[str]:
        """Return the inner executor's actions."""
        return frozenset(self._inner.action_names())

    def initial_observation(self) -> Observation:
        """Sense the cell (and forget the peak of building it)."""
        self._backend.take_peak_force()
        return self._inner.initial_observation()

    def execute(self, action: str, args: tuple[str, ...], observation: Observation) -> Outcome:
        """Run the action; log its limit, peak and stop."""
        outcome = self._inner.execute(action, args, observation)
        series = outcome.telemetry.series if outcome.telemetry is not None else {}
        limit = (series.get("limit_force") or (float("nan"),))[0]
        stop_peak = (series.get("stop_peak") or (None,))[0]
        stop_ms = (series.get("stop_ms") or (None,))[0]
        self._log.append(StepForce(action, limit, self._backend.take_peak_force(),
                                   outcome.status is OutcomeStatus.LIMIT_STOP, stop_peak, stop_ms))
        return outcome

    def time(self) -> float:
        """Return the backend clock."""
        return self._inner.time()


@contextmanager
def _recording_cell(
    scenario: Scenario, seed: int, grounding: str, *, guarded: bool, log: list[StepForce]
) -> Iterator[Cell]:
    backend = build_backend(scenario, seed, guarded=guarded)
    try:
        executor = RobotExecutor(backend, models=skill_models(grounding))
        yield Cell(PeakRecorder(executor, backend, log), backend.truth, backend.state_hash)
    finally:
        backend.close()


def run_safety_bench(
    scenarios: Sequence[str] = (),
    generated: int = 4,
    seed: int = 0,
    hard: bool = True,
    progress: Progress | None = None,
) -> BenchReport:
    """Run packs guarded and unguarded on ``seed``, then the hard cases; per-skill stop rows."""
    packs = [load_scenario(n) for n in (scenarios or library())]
    recipe = PackRecipe(fasteners=(4, 8))
    packs += [generate_pack(seed, i, recipe) for i in range(generated)]
    tallies: dict[str, _Tally] = {}
    for mode, guarded in MODES.items():
        tally = tallies.setdefault(mode, _Tally())
        for pack in packs:
            if progress is not None:
                progress(f"{pack.name} · {mode}")
            factory = functools.partial(_recording_cell, guarded=guarded, log=tally.steps)
            result = run_scenario(pack, seed, factory=factory)
            truth = result.truth
            tally.fasteners += len(result.trace.fasteners)
            tally.removed += sum(f.id in (truth.in_bin if truth else ()) for f in result.trace.fasteners)
    rows = [row for mode, tally in tallies.items() for row in _mode_rows(mode, tally)]
    if hard:
        rows += _hard_rows(seed, progress)
    title = (f"bench safety · {len(packs)} packs ({generated} generated) guarded and unguarded on seed {seed}"
             + (" · hard contacts" if hard else ""))
    return BenchReport("safety", title, tuple(rows), TARGETS, seed=seed, trials=len(packs) * len(MODES))


def _mode_rows(mode: str, tally: _Tally) -> list[BenchRow]:
    guarded = MODES[mode]
    rows = [BenchRow("fasteners in the bin", mode, tally.removed, "fasteners",
                     detail=f"of {tally.fasteners}; {len(tally.steps)} steps")]
    by_skill: dict[str, list[StepForce]] = defaultdict(list)
    for step in tally.steps:
        by_skill[step.skill].append(step)
    for skill, steps in sorted(by_skill.items()):
        case = f"{skill} · {mode}"
        stops = [s for s in steps if s.stopped]
        ratios = [_stop_peak(s) / s.limit for s in stops]
        over = [s for s in steps if not s.stopped and s.peak > PEAK_RATIO * s.limit]
        worst = max(steps, key=lambda s: s.peak / s.limit)
        largest = f"{len(steps)} steps; largest peak {worst.peak:.0f} N at a {worst.limit:g} N limit"
        rows.append(BenchRow("stops", case, len(stops), "stops", detail=largest))
        if ratios:
            rows.append(BenchRow("peak / limit in a stop, max", case, max(ratios), "×",
                                 PEAK_RATIO if guarded else None))
            rows.append(BenchRow("peak / limit in a stop, p99", case, percentile(ratios, 0.99), "×"))
        times = [s.stop_ms for s in stops if s.stop_ms is not None]
        if times:
            rows.append(BenchRow("breach to stop, max", case, max(times), "ms", STOP_MS))
        rows.append(BenchRow("steps over 1.1 × the limit, unstopped", case, len(over), "steps",
                             0.0 if guarded else None))
    return rows


def _stop_peak(step: StepForce) -> float:
    """Return the peak of a stop: the controller's record when it stopped, else the step's largest force."""
    return step.stop_peak if step.stop_peak is not None else step.peak


@dataclass(frozen=True)
class HardCase:
    """A scripted contact the skills never plan: a scenario, a tool and the motion into the part."""

    name: str
    scenario: str
    tool: ToolName
    motion: Callable[[PyBulletBackend], tuple[Pose, Pose, float]]  # start, goal, commanded speed
    limits: ProtectiveLimits = ProtectiveLimits(force=80.0, skill="bench", phase="hard contact")


def _socket_onto_cover(backend: PyBulletBackend) -> tuple[Pose, Pose, float]:
    start, goal, _ = _cover_from_above(backend)
    return start, goal, 0.03


def _cover_from_above(backend: PyBulletBackend) -> tuple[Pose, Pose, float]:
    top = backend.world.scenario.cover("top").center[2]
    return Pose((0.12, 0.08, top + 0.03), DOWN), Pose((0.12, 0.08, top - 0.02), DOWN), 0.25


def _head_sideways(backend: PyBulletBackend) -> tuple[Pose, Pose, float]:
    x, y, z = next(iter(backend.world.fasteners.values())).frame[0]
    return Pose((x - 0.04, y, z - 0.002), DOWN), Pose((x + 0.01, y, z - 0.002), DOWN), 0.1


def _onto_cable(backend: PyBulletBackend) -> tuple[Pose, Pose, float]:
    x, y, z = next(iter(backend.world.fasteners.values())).frame[0]
    return Pose((x, y, z + 0.04), DOWN), Pose((x, y, z - 0.01), DOWN), 0.05


HARD_CASES = (
    HardCase("closed fingers down onto the cover at 0.25 m/s", "m10_single", ToolName.GRIPPER,
             _cover_from_above),
    HardCase("socket sideways into a head at 0.1 m/s", "m10_single", ToolName.NUT_RUNNER, _head_sideways),
    HardCase("sleeve pressed onto a cable at 0.05 m/s", "cable_over_m10", ToolName.NUT_RUNNER, _onto_cable),
    HardCase("fingers sideways into a nut on its stud at 0.1 m/s", "nut_m8_single", ToolName.GRIPPER,
             _head_sideways),
    HardCase("arm: socket sideways into a head at 0.1 m/s", "m10_arm", ToolName.NUT_RUNNER, _head_sideways),
    # the drives push with 40 N, past this sleeve limit: a breach the controller must stop
    HardCase("socket pressed on the cover past a 10 N sleeve limit at 30 mm/s", "m10_single",
             ToolName.NUT_RUNNER, _socket_onto_cover,
             ProtectiveLimits(force=80.0, sleeve=10.0, skill="bench", phase="hard contact")),
)


def _hard_rows(seed: int, progress: Progress | None) -> list[BenchRow]:
    rows = []
    for case in HARD_CASES:
        for mode, guarded in MODES.items():
            if progress is not None:
                progress(f"{case.name} · {mode}")
            peak, stop_ms = _hard_contact(case, seed, guarded, case.limits)
            label = f"{case.name} · {mode}"
            limit = min(case.limits.force, case.limits.sleeve)
            detail = f"{peak:.1f} N at {limit:g} N"
            rows.append(BenchRow("hard contact: peak / limit", label, peak / limit, "×",
                                 PEAK_RATIO if guarded else None, detail=detail))
            if stop_ms is not None:
                rows.append(BenchRow("hard contact: breach to stop", label, stop_ms, "ms", STOP_MS))
    return rows


def _hard_contact(
    case: HardCase, seed: int, guarded: bool, limits: ProtectiveLimits
) -> tuple[float, float | None]:
    """Run one hard case; return the peak and the breach-to-stop time (if stopped).

    The peak is the breached reading's when the controller stopped the motion, else the largest raw
    contact force.
    """
    backend = build_backend(load_scenario(case.scenario), seed, guarded=guarded)
    try:
        backend.change_tool(case.tool)
        if case.tool is ToolName.GRIPPER:
            backend.set_gripper(0.0, 20.0)
            backend.wait(0.2)
        start, goal, speed = case.motion(backend)
        backend.move_tool(Pose((start.position[0], start.position[1], start.position[2] + 0.05), DOWN),
                          speed=0.25, force_limit=1e4)
        backend.move_tool(start, speed=0.05, force_limit=1e4)
        backend.set_protective_limits(limits)
        backend.take_peak_force()
        try:
            backend.move_tool(goal, speed=speed, force_limit=1e4)
            backend.wait(0.05)
        except ProtectiveStopError as exc:  # the reading that breached, at its peak
            return exc.stop.peak, 1000 * exc.stop.seconds_to_stop
        return backend.take_peak_force(), None
    finally:
        backend.close()
