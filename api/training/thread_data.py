"""Labelled turn-off series from the simulator: the cooperated motion on screws with randomised threads.

Each world is a random screw layout (:func:`api.bench.skill_trials.random_world`, sizes M5–M20)
with its sleeve stiffness and preload drawn from the recipe seed. Every screw is seated once by
the real skills (locate, mate, insert); then, per variant, inside a snapshot, its thread is
redrawn: fault (none, seized, stripped, cross-threaded), breakaway and running torque (thread
friction), the engaged length left, the spindle's torque limit, and the sensors' torque gain,
bias and noise and the sleeve force's bias and noise. The unfasten skill's cooperated motion
(:func:`primitives.skills.unfasten.turn_off`) then runs with a recording judge: it answers what
today's rule (:class:`~primitives.skills.thread_rule.ThreadRule`) answers, so every series runs
at least until the rule would have stopped, and it records the simulator's thread state after
every control cycle. A cross-threaded screw, which the rule never stops, is cut 1.5 turns after
breakaway.

The labels of a series' prefixes (:func:`labels`) come from that truth, not from the rule, as
far as a prefix can know them: ``free`` from the cycle after the thread let go; ``seized`` once a thread that
cannot break away at the spindle's limit (seized, or tighter than the limit) has held the torque
at the limit for :data:`SEIZED_AFTER` s (every other thread breaks away below 0.85 of the limit:
the limit is drawn at least 1.2 times the torque needed); ``stripped`` and ``cross-threaded``
once the head has turned :data:`STRIPPED_AFTER` turns (and :data:`STRIPPED_MM` of travel went
missing) / :data:`CROSSED_AFTER` turns past its breakaway;
``turning`` before. Prefixes in a grace band before a fault's onset
are left out (``None``): what they show is neither.
"""

from __future__ import annotations

import dataclasses
import hashlib
import json
import math
import time
from collections.abc import Callable, Iterator
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import Any

import numpy as np

from api.bench.skill_trials import random_world
from domain.errors import SafetyLimitError
from domain.evidence import ThreadEvidence
from domain.executor import SafetyLimits
from domain.iso_hex import thread_pitch
from domain.observation import Observation
from domain.robot_backend import SpindleState
from domain.thread import ThreadState
from primitives.cell_config import CellConfig
from primitives.primitive import Context
from primitives.recorder import Recorder
from primitives.robot_executor import RobotExecutor
from primitives.safety_guard import SafetyGuard
from primitives.skill_memory import SkillMemory
from primitives.skill_models import SkillModels
from primitives.skills.thread_rule import STALL_TORQUE, ThreadRule, certain
from primitives.skills.unfasten import turn_off
from sim.backend import PyBulletBackend
from sim.scenario import DEFAULT_BREAKAWAY, FaultKind, Scenario
from sim.thread_model import ThreadedFastener
from sim.thread_model import ThreadState as TruthState
from sim.world import build_world

Progress = Callable[[str], None]
SIZES = ("M5", "M6", "M8", "M10", "M12", "M16", "M20")
FAULTS = (FaultKind.NONE, FaultKind.SEIZED, FaultKind.STRIPPED, FaultKind.CROSS_THREADED)
VARIANTS = 6  # thread variants per seated screw
SEIZED_AFTER = 0.1  # s at the torque limit without breakaway: seized (band from GRACE_SECONDS)
GRACE_SECONDS = 0.03
STRIPPED_AFTER = 0.8  # turns past breakaway without the thread: stripped (band from 0.4 of it) …
STRIPPED_MM = 1.0  # … and at least this much travel missing (fine pitches need more turns)
STRIPPED_GRACE = 0.4
CROSSED_AFTER = 0.4  # turns past breakaway at the high running torque: cross-threaded (band from 0.1)
CROSSED_GRACE = 0.1
CROSSED_CUT = 1.5  # turns past breakaway where a cross-threaded series is cut
MAX_SECONDS = 8.0  # spindle time where any series is cut
FREE_CUT = 30  # cycles after the thread let go where a series is cut
FREE_GRACE = 1  # cycles after the release before it shows (the sleeve unloads on the next cycle)
CACHE_DIR = Path(__file__).resolve().parents[2] / ".cache" / "thread-state"  # gitignored


@dataclass(frozen=True)
class Randomisation:
    """Ranges each world and thread variant is drawn from (uniform)."""

    fault_shares: tuple[float, float, float, float] = (0.4, 0.2, 0.2, 0.2)  # none, seized, stripped, crossed
    breakaway: tuple[float, float] = (0.45, 1.35)  # × the size's nominal breakaway torque
    running: tuple[float, float] = (0.035, 0.13)  # × the nominal breakaway: thread friction
    engaged_turns: tuple[float, float] = (1.5, 5.0)  # turns of thread left before it lets go
    limit_margin: tuple[float, float] = (1.25, 3.0)  # torque limit over the largest torque needed
    cell_limit_share: float = 0.5  # share of variants at the cell's 60 N·m (raised to 1.2 × needed)
    torque_gain: tuple[float, float] = (0.95, 1.05)  # spindle torque sensor gain
    torque_bias: float = 0.2  # N·m, ± constant spindle torque bias
    torque_std: tuple[float, float] = (0.02, 0.3)  # N·m, spindle torque white noise
    force_bias: float = 0.6  # N, ± constant sleeve force bias
    force_std: tuple[float, float] = (0.0, 0.3)  # N, sleeve force white noise
    stiffness: tuple[float, float] = (0.92, 1.08)  # real sleeve stiffness / the cell's 2000 N/m
    preload: tuple[float, float] = (2.5, 3.5)  # N, sleeve preload

    def as_recipe(self) -> dict[str, object]:
        """Return the ranges as JSON-ready values for the model card."""
        return {k: list(v) if isinstance(v, tuple) else v for k, v in asdict(self).items()}


NOMINAL = Randomisation()
# the bench's harder condition: wider friction and breakaway, a noisier, biased, worse-calibrated tool
HARDER = Randomisation(
    breakaway=(0.4, 1.4), running=(0.03, 0.14), torque_gain=(0.94, 1.06), torque_bias=0.3,
    torque_std=(0.05, 0.4), force_bias=0.8, force_std=(0.05, 0.4), stiffness=(0.9, 1.1),
    preload=(2.0, 4.0),
)


@dataclass(frozen=True)
class ThreadRun:
    """One turn-off: its evidence, the simulator's thread state after each cycle, and its recipe."""

    evidence: ThreadEvidence
    states: tuple[str, ...]  # sim ThreadState value after each cycle
    fault: str  # sim FaultKind value
    breakaway: float  # N·m
    running: float  # N·m, including cross-threading's factor
    group: int  # the seated screw it came from (splits keep a screw's variants together)

    @property
    def seized(self) -> bool:
        """Return whether the thread cannot break away at the spindle's torque limit."""
        return self.fault == FaultKind.SEIZED.value or self.breakaway >= self.evidence.torque_limit

    def labels(self) -> list[ThreadState | None]:
        """Return the label of every prefix (``None`` in a grace band)."""
        return labels(self.evidence, self.states, FaultKind(self.fault), self.seized)


def labels(
    evidence: ThreadEvidence, states: tuple[str, ...], fault: FaultKind, seized: bool
) -> list[ThreadState | None]:
    """Return the knowable truth after each cycle of a series (see the module docstring)."""
    out: list[ThreadState | None] = []
    broke: int | None = None
    at_limit: float | None = None  # s when the torque first reached the limit
    released: int | None = None  # cycle the thread let go
    for k, state in enumerate(states):
        if broke is None and state != TruthState.FASTENED.value:
            broke = k
        if at_limit is None and evidence.torque[k] >= STALL_TORQUE * evidence.torque_limit:
            at_limit = evidence.time[k]
        if state not in (TruthState.FASTENED.value, TruthState.TURNING.value):
            released = k if released is None else released
            out.append(ThreadState.FREE if k - released >= FREE_GRACE else None)
        elif broke is None:
            out.append(_fastened(evidence.time[k] - at_limit if seized and at_limit is not None else None))
        else:
            turns = (evidence.angle[k] - evidence.angle[broke]) / (2 * math.pi)
            out.append(_past_breakaway(fault, turns, evidence.pitch))
    return out


def _fastened(stalled: float | None) -> ThreadState | None:
    """Label a cycle before breakaway from how long a seized thread has held the limit (None: not)."""
    if stalled is None or stalled < GRACE_SECONDS:
        return ThreadState.TURNING
    return ThreadState.SEIZED if stalled >= SEIZED_AFTER else None


def _past_breakaway(fault: FaultKind, turns: float, pitch: float) -> ThreadState | None:
    if fault is FaultKind.STRIPPED:
        onset = max(STRIPPED_AFTER, STRIPPED_MM * 1e-3 / pitch)
        onset, grace, state = onset, STRIPPED_GRACE * onset, ThreadState.STRIPPED
    elif fault is FaultKind.CROSS_THREADED:
        onset, grace, state = CROSSED_AFTER, CROSSED_GRACE, ThreadState.CROSS_THREADED
    else:
        return ThreadState.TURNING
    return state if turns >= onset else None if turns >= grace else ThreadState.TURNING


class SensedBackend(PyBulletBackend):
    """The PyBullet backend whose spindle torque and sleeve force read with a gain, bias and noise."""

    def __init__(self, scenario: Scenario, seed: int) -> None:
        super().__init__(build_world(scenario, seed))
        self.torque_gain, self.torque_bias, self.torque_std = 1.0, 0.0, 0.0
        self.force_bias, self.force_std = 0.0, 0.0
        self.noise = np.random.default_rng(seed)

    def spindle(self) -> SpindleState:
        """Return the spindle state with the variant's torque gain, bias and extra noise."""
        s = super().spindle()
        extra = float(self.noise.normal(0.0, self.torque_std)) if self.torque_std else 0.0
        return SpindleState(s.angle, s.velocity, s.torque * self.torque_gain + self.torque_bias + extra)

    def sleeve_force(self) -> float:
        """Return the sleeve force with the variant's bias and noise (0 without contact stays 0)."""
        force = super().sleeve_force()
        if force <= 0.0 or not (self.force_bias or self.force_std):
            return force
        extra = float(self.noise.normal(0.0, self.force_std)) if self.force_std else 0.0
        return max(0.0, force + self.force_bias + extra)

    def nominal_sensors(self) -> None:
        """Drop the variant's sensor errors (seating runs on the nominal sensors)."""
        self.torque_gain, self.torque_bias, self.torque_std = 1.0, 0.0, 0.0
        self.force_bias, self.force_std = 0.0, 0.0


class RecordingJudge:
    """Answers as today's rule does (and cuts cross-threaded runs); records the truth every cycle."""

    name = "thread-data"
    version = "1"

    def __init__(self, fastener: ThreadedFastener) -> None:
        self.fastener = fastener
        self.rule = ThreadRule()
        self.evidence: ThreadEvidence | None = None
        self.states: list[str] = []
        self.broke_at: float | None = None  # spindle angle at breakaway
        self.out = 0  # cycles since the thread let go

    def probabilities(self, evidence: ThreadEvidence) -> dict[ThreadState, float]:
        """Record the evidence and the thread's true state; answer the rule's verdict."""
        if self.evidence is not None and len(evidence.time) <= len(self.evidence.time):
            return certain(ThreadState.SEIZED)  # a second turn (the left-hand retry): end it at once
        self.evidence = evidence
        state = self.fastener.mem.state
        self.states.append(state.value)
        if self.broke_at is None and state is not TruthState.FASTENED:
            self.broke_at = evidence.angle[-1]
        crossed = self.fastener.spec.fault is FaultKind.CROSS_THREADED
        past = evidence.angle[-1] - self.broke_at if self.broke_at is not None else 0.0
        if crossed and past >= CROSSED_CUT * 2 * math.pi:
            return certain(ThreadState.CROSS_THREADED)
        self.out = self.out + 1 if state not in (TruthState.FASTENED, TruthState.TURNING) else 0
        if self.out > FREE_CUT or evidence.time[-1] >= MAX_SECONDS:
            return certain(ThreadState.SEIZED)
        return self.rule.probabilities(evidence)


def generate(
    n: int, seed: int, randomisation: Randomisation = NOMINAL, progress: Progress = lambda _: None
) -> list[ThreadRun]:
    """Return ``n`` labelled turn-off runs made from ``seed`` (the same seed gives the same runs)."""
    rng = np.random.default_rng(seed)
    runs: list[ThreadRun] = []
    start = time.perf_counter()
    for backend in _worlds(rng, seed, randomisation):
        try:
            for fid in sorted(backend.world.fasteners):
                runs.extend(_screw_runs(backend, fid, rng, randomisation))
                if len(runs) >= n:
                    return runs[:n]
        finally:
            backend.close()
        progress(f"{len(runs)}/{n} runs, {time.perf_counter() - start:.0f} s")
    return runs[:n]


def _worlds(rng: np.random.Generator, seed: int, r: Randomisation) -> Iterator[SensedBackend]:
    index = 0
    while True:
        scenario = random_world(rng, seed * 1000 + index)
        sizes = [str(rng.choice(SIZES)) for _ in scenario.fasteners]
        fasteners = tuple(
            f.model_copy(update={"size": s}) for f, s in zip(scenario.fasteners, sizes, strict=True)
        )
        tool = scenario.tool.model_copy(
            update={
                "sleeve_stiffness": 2000.0 * float(rng.uniform(*r.stiffness)),
                "sleeve_preload": float(rng.uniform(*r.preload)),
            }
        )
        world = scenario.model_copy(update={"fasteners": fasteners, "tool": tool})
        yield SensedBackend(world, world.seed)
        index += 1


def _seated(backend: SensedBackend, fid: str) -> Observation | None:
    """Seat the socket on ``fid`` with the real skills; return the observation, None if it failed."""
    executor = RobotExecutor(backend)
    obs = executor.initial_observation()
    for action in ("locate", "mate", "insert"):
        out = executor.execute(action, (fid,), obs)
        obs = obs.with_readings(*out.readings)
        if not out.ok:
            return None
    return obs if backend.socket_coupled(fid) else None


def _screw_runs(
    backend: SensedBackend, fid: str, rng: np.random.Generator, r: Randomisation
) -> list[ThreadRun]:
    backend.nominal_sensors()
    with backend.snapshot():
        obs = _seated(backend, fid)
        if obs is None:
            return []
        group = int(rng.integers(2**31))
        runs: list[ThreadRun] = []
        for _ in range(VARIANTS):
            with backend.snapshot():
                run = _variant(backend, fid, obs, rng, r, group)
            if run is not None:
                runs.append(run)
            backend.nominal_sensors()
    return runs


def _variant(
    backend: SensedBackend, fid: str, obs: Observation, rng: np.random.Generator, r: Randomisation,
    group: int,
) -> ThreadRun | None:
    """Redraw the thread and the sensors, run one turn-off, and restore the thread's spec."""
    f = backend.world.fasteners[fid]
    spec, breakaway0, running0, engaged0 = f.spec, f.breakaway, f.running, f.engaged
    nominal = DEFAULT_BREAKAWAY[spec.size]
    fault = FAULTS[int(rng.choice(len(FAULTS), p=np.asarray(r.fault_shares)))]
    breakaway = nominal * float(rng.uniform(*r.breakaway))
    running = nominal * float(rng.uniform(*r.running))
    drawn = {"fault": fault, "breakaway_torque": breakaway, "running_torque": running}
    f.spec = spec.model_copy(update=drawn)
    f.breakaway, f.running = f.spec.breakaway(), f.spec.running()
    pitch = thread_pitch(spec.size, spec.pitch_mm)
    f.engaged = f.travel() + float(rng.uniform(*r.engaged_turns)) * pitch
    f.apply_memory()
    needed = max(breakaway, f.running)
    cell = SafetyLimits().tool_torque
    margin = float(rng.uniform(*r.limit_margin))
    limit = max(cell, 1.2 * needed) if rng.random() < r.cell_limit_share else needed * margin
    backend.torque_gain = float(rng.uniform(*r.torque_gain))
    backend.torque_bias = float(rng.uniform(-r.torque_bias, r.torque_bias))
    backend.torque_std = float(rng.uniform(*r.torque_std))
    backend.force_bias = float(rng.uniform(-r.force_bias, r.force_bias))
    backend.force_std = float(rng.uniform(*r.force_std))
    judge = RecordingJudge(f)
    base = CellConfig()
    limits = SafetyLimits(limit, base.limits.contact_force, base.limits.grip_force)
    config = dataclasses.replace(base, limits=limits)
    ctx = Context(backend, SafetyGuard(backend, config.limits), Recorder(), obs, (fid,), config,
                  SkillMemory(), SkillModels(thread=judge))
    try:
        turn_off(ctx, ctx.reading(fid), 1.0)
    except SafetyLimitError:
        pass  # a wrist-force spike ended the turn (as a limit stop would): the series so far stands
    finally:
        f.spec, f.breakaway, f.running, f.engaged = spec, breakaway0, running0, engaged0
    if judge.evidence is None:
        return None  # stopped before its first cycle
    return ThreadRun(judge.evidence, tuple(judge.states), fault.value, breakaway,
                     running * (6.0 if fault is FaultKind.CROSS_THREADED else 1.0), group)


@dataclass(frozen=True)
class DataSet:
    """Generated runs and the wall time their generation took (s; None if not recorded)."""

    runs: list[ThreadRun]
    seconds: float | None


def cached(
    n: int, seed: int, randomisation: Randomisation = NOMINAL, progress: Progress = lambda _: None
) -> DataSet:
    """Return :func:`generate`'s runs, read from the gitignored cache when made before."""
    key = json.dumps({"n": n, "seed": seed, "r": randomisation.as_recipe(), "v": 1}, sort_keys=True)
    path = CACHE_DIR / f"{hashlib.sha256(key.encode()).hexdigest()[:16]}.json"
    if path.exists():
        progress(f"cached data set {path.name}")
        stored = json.loads(path.read_text(encoding="utf-8"))
        return DataSet([_run_from(d) for d in stored["runs"]], stored["seconds"])
    start = time.perf_counter()
    runs = generate(n, seed, randomisation, progress)
    seconds = round(time.perf_counter() - start, 1)
    CACHE_DIR.mkdir(parents=True, exist_ok=True)
    payload = {"seconds": seconds, "runs": [_run_to(x) for x in runs]}
    path.write_text(json.dumps(payload), encoding="utf-8")
    return DataSet(runs, seconds)


def _run_to(x: ThreadRun) -> dict[str, object]:
    return {"evidence": asdict(x.evidence), "states": list(x.states), "fault": x.fault,
            "breakaway": x.breakaway, "running": x.running, "group": x.group}


def _run_from(d: dict[str, Any]) -> ThreadRun:
    fields: dict[str, Any] = {k: tuple(v) if isinstance(v, list) else v for k, v in d["evidence"].items()}
    return ThreadRun(ThreadEvidence(**fields), tuple(d["states"]), str(d["fault"]), float(d["breakaway"]),
                     float(d["running"]), int(d["group"]))
