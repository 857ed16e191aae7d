"""The classical thread judge on synthetic series, and the unfasten skill's use of a judge."""

from __future__ import annotations

import math

import pytest
from fake_backend import FakeBackend

from domain.evidence import ThreadEvidence
from domain.observation import FastenerKind, FastenerReading, Fault, Observation, ToolReading
from domain.outcome import OutcomeStatus
from domain.robot_backend import SpindleState, ToolName
from domain.thread import THREAD_STATES, ThreadState
from primitives.skill_models import SkillModels
from primitives.skills.thread_rule import SEIZE_SECONDS, TICK, ThreadRule, certain, travel_contradiction
from primitives.skills.unfasten import HARD_STALL_SECONDS, Unfasten

PITCH = 0.0015
LIMIT = 60.0
X0 = 0.005  # m of sleeve compression at the start (10 N at 2000 N/m)


def series(
    n: int, *, torque: float = 2.4, speed: float = 12.57, travels: bool = True, force: float = 10.0,
    angle_rate: float = 12.57,
) -> ThreadEvidence:
    """Return ``n`` cycles of a turn-off with constant readings (travel at the thread's rate or none)."""
    time = tuple((k + 1) * TICK for k in range(n))
    angle = tuple(angle_rate * t for t in time)
    travel = tuple(a / (2 * math.pi) * PITCH if travels else 0.0 for a in angle)
    retraction = tuple(0.9 * a / (2 * math.pi) * PITCH for a in angle)
    return ThreadEvidence(time, angle, (torque,) * n, (speed,) * n, travel, (force,) * n, retraction,
                          PITCH, 0.012, LIMIT, "M10", X0)


def with_last(e: ThreadEvidence, *, force: float, torque: float, retraction: float) -> ThreadEvidence:
    """Return ``e`` with its last sample's force, torque and retraction replaced."""
    return ThreadEvidence(e.time, e.angle, (*e.torque[:-1], torque), e.speed, e.travel,
                          (*e.sleeve_force[:-1], force), (*e.retraction[:-1], retraction), e.pitch,
                          e.engaged_length, e.torque_limit, e.size, e.start_compression)


def test_seized_is_declared_after_the_stall_time_and_not_before() -> None:
    cycles = round(SEIZE_SECONDS / TICK)
    stalled = series(cycles, torque=LIMIT, speed=0.0, angle_rate=0.0)
    assert ThreadRule().state(stalled.prefix(cycles - 1)) is ThreadState.TURNING
    assert ThreadRule().state(stalled) is ThreadState.SEIZED


def test_a_stall_after_turning_past_the_seize_angle_is_not_seized() -> None:
    turned = series(80, torque=LIMIT, speed=0.0, angle_rate=1.0)
    assert ThreadRule().state(turned) is ThreadState.TURNING


def test_travelling_in_contact_keeps_turning() -> None:
    assert ThreadRule().state(series(200)) is ThreadState.TURNING


def test_the_sleeve_letting_go_without_travel_is_stripped() -> None:
    e = with_last(series(300, travels=False), force=0.0, torque=2.4, retraction=X0 + 0.003)
    assert ThreadRule().state(e) is ThreadState.STRIPPED


def test_the_sleeve_letting_go_after_travel_with_the_torque_is_free() -> None:
    e = with_last(series(300), force=0.0, torque=0.05, retraction=X0 + 0.003)
    assert ThreadRule().state(e) is ThreadState.FREE


def test_a_let_go_before_the_retraction_passed_the_start_compression_keeps_turning() -> None:
    e = with_last(series(30, travels=False), force=0.0, torque=2.4, retraction=X0)
    assert ThreadRule().state(e) is ThreadState.TURNING


def test_rule_probabilities_are_certain_and_cover_every_state() -> None:
    probs = ThreadRule().probabilities(series(10))
    assert set(probs) == set(THREAD_STATES)
    assert probs[ThreadState.TURNING] == 1.0 and sum(probs.values()) == 1.0


def test_prefix_keeps_the_first_samples_and_the_fastener() -> None:
    e = series(20)
    p = e.prefix(5)
    assert p.time == e.time[:5] and p.travel == e.travel[:5] and p.size == e.size and p.pitch == e.pitch


class StalledSpindle(FakeBackend):
    """A spindle held at its torque limit, not turning, with the sleeve pressed."""

    def sleeve_force(self) -> float:
        return 10.0

    def spindle(self) -> SpindleState:
        return SpindleState(0.0, 0.0, self.spindle_cmd[1])


class FixedJudge:
    """Answers the same probabilities every cycle, and counts the calls."""

    name = "fixed"
    version = "test"

    def __init__(self, probs: dict[ThreadState, float]) -> None:
        self.probs = probs
        self.calls = 0
        self.last = 0

    def probabilities(self, evidence: ThreadEvidence) -> dict[ThreadState, float]:
        self.calls += 1
        # one new sample per control cycle; the left-hand retry starts a new series
        assert len(evidence.time) in (self.last + 1, 1)
        self.last = len(evidence.time)
        return self.probs


def unfasten_with(judge: FixedJudge) -> tuple[OutcomeStatus, FastenerReading | None, str, float]:
    backend = StalledSpindle()
    reading = FastenerReading("s1", FastenerKind.SCREW, "M10", engaged_length_mm=12.0)
    observation = Observation({"s1": reading}, ToolReading(ToolName.NUT_RUNNER))
    outcome = Unfasten(backend, models=SkillModels(thread=judge)).run(("s1",), observation)
    first = outcome.readings[0] if outcome.readings else None
    return outcome.status, first, outcome.reason, backend.clock


@pytest.mark.parametrize(
    ("state", "fault"),
    # stripped needs a turn in contact that did not rise, which a stalled spindle never makes (below)
    [(ThreadState.SEIZED, Fault.SEIZED), (ThreadState.CROSS_THREADED, Fault.CROSS_THREADED)],
)
def test_a_confident_fault_verdict_stops_the_turn_with_the_fault_and_its_probability(
    state: ThreadState, fault: Fault
) -> None:
    probs = {s: 0.95 if s is state else 0.0125 for s in THREAD_STATES}
    status, reading, reason, _ = unfasten_with(FixedJudge(probs))
    assert status is OutcomeStatus.FAULT
    assert reading is not None and reading.fault is fault
    assert reason.startswith(str(state)) and "fixed p=0.95" in reason


def test_an_unsure_judge_keeps_turning_until_the_hard_stall_limit() -> None:
    unsure = {s: 0.0 for s in THREAD_STATES} | {ThreadState.SEIZED: 0.6, ThreadState.TURNING: 0.4}
    judge = FixedJudge(unsure)
    status, reading, reason, clock = unfasten_with(judge)
    assert status is OutcomeStatus.FAULT and reading is not None and reading.fault is Fault.SEIZED
    # both hands turned to the hard limit: a judge that never decides cannot keep the spindle stalled
    assert round(HARD_STALL_SECONDS / TICK) <= judge.calls <= 2 * round(HARD_STALL_SECONDS / TICK) + 2
    assert "either way" in reason and clock > 2 * HARD_STALL_SECONDS


def test_certain_puts_all_mass_on_one_state() -> None:
    assert certain(ThreadState.FREE) == {s: float(s is ThreadState.FREE) for s in THREAD_STATES}


def test_the_travel_denies_free_to_a_head_that_did_not_rise_and_stripped_to_one_that_does() -> None:
    still = with_last(series(300, travels=False), force=0.0, torque=0.05, retraction=X0 + 0.003)
    risen = with_last(series(300), force=0.0, torque=0.05, retraction=X0 + 0.003)
    assert "under half a pitch" in str(travel_contradiction(ThreadState.FREE, still))
    assert travel_contradiction(ThreadState.FREE, risen) is None
    rising = series(100)  # 2.0 rev, pressed, a pitch a turn
    assert "1.50 mm a turn" in str(travel_contradiction(ThreadState.STRIPPED, rising))
    assert travel_contradiction(ThreadState.STRIPPED, series(100, travels=False)) is None
    assert "too little to tell" in str(travel_contradiction(ThreadState.STRIPPED, series(40)))  # 0.8 rev
    assert travel_contradiction(ThreadState.STRIPPED, series(60, travels=False)) is None  # 1.2 rev, no rise
    for state in (ThreadState.SEIZED, ThreadState.CROSS_THREADED, ThreadState.TURNING):
        assert travel_contradiction(state, rising) is None


def test_a_stripped_verdict_before_any_turn_in_contact_is_held_unsure() -> None:
    sure_stripped = {s: 0.95 if s is ThreadState.STRIPPED else 0.0125 for s in THREAD_STATES}
    status, reading, reason, _ = unfasten_with(FixedJudge(sure_stripped))  # a spindle that never turns
    assert status is OutcomeStatus.FAULT and reading is not None and reading.fault is Fault.SEIZED
    assert "travel overruled fixed stripped p=0.95" in reason and "too little to tell" in reason
