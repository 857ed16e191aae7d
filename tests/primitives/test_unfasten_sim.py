"""The unfasten skill on the PyBullet backend with the rule twin: today's decisions, to the cycle (slow)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from domain.evidence import ThreadEvidence
from domain.observation import Fault
from domain.outcome import Outcome, OutcomeStatus
from domain.thread import ThreadState
from primitives.robot_executor import RobotExecutor
from primitives.skill_models import SkillModels
from primitives.skills.thread_rule import ThreadRule, certain
from sim.scenario import load_scenario
from sim.world import build_backend

pytestmark = pytest.mark.slow


def unfasten_in(scenario: str, models: SkillModels | None = None) -> Outcome:
    """Seat the socket with the real skills on the scenario's one screw, then run unfasten."""
    backend = build_backend(load_scenario(scenario))
    try:
        executor = RobotExecutor(backend, models=models)
        obs = executor.initial_observation()
        fid = next(iter(obs.fasteners))
        for action in ("locate", "mate", "insert"):
            out = executor.execute(action, (fid,), obs)
            assert out.ok, out.reason
            obs = obs.with_readings(*out.readings)
        return executor.execute("unfasten", (fid,), obs)
    finally:
        backend.close()


# what the skill decided before its rules became the ThreadRule judge (same scenarios and seeds);
# the times and the peak torque are those of the guarded cell, whose force-limited drives and
# near-work speeds follow the screw out a little differently (docs/safety.md), and of locate's
# height with the depth camera's shared scale error in its covariance (the socket seats a little
# differently: a stripped thread is told 0.2 rev sooner)
BEFORE = {
    "m10_single": (OutcomeStatus.SUCCEEDED, None, "free after 8.0 rev, 11.9 mm travel, peak 24.0 N·m", 4.442),
    "m10_seized": (OutcomeStatus.FAULT, Fault.SEIZED,
                   "seized: no rotation at the 60 N·m tool limit either way", 1.477),
    "m10_stripped": (OutcomeStatus.FAULT, Fault.STRIPPED,
                     "stripped: turned 5.4 rev with 0.5 mm travel", 2.720),
    "m10_cross_threaded": (OutcomeStatus.SUCCEEDED, None, "free after 8.0 rev", 4.440),
}


@pytest.mark.parametrize("scenario", sorted(BEFORE))
def test_the_rule_twin_reproduces_the_skills_earlier_decisions(scenario: str) -> None:
    status, fault, reason, seconds = BEFORE[scenario]
    out = unfasten_in(scenario)
    assert out.status is status
    assert out.readings[0].fault is fault
    assert out.reason.startswith(reason) and "thread-rule p=1.00" in out.reason
    assert out.sim_seconds == pytest.approx(seconds, abs=0.002)


class FakeEarlyStrippedJudge:
    """A thread judge (a fake) sure of "stripped" through the first 1.5 turns, then the rule's."""

    name = "fake-early-stripped"
    version = "test"

    def __init__(self) -> None:
        self.rule = ThreadRule()

    def probabilities(self, evidence: ThreadEvidence) -> dict[ThreadState, float]:
        if evidence.angle and evidence.angle[-1] < 3 * math.pi:
            return certain(ThreadState.STRIPPED)
        return self.rule.probabilities(evidence)


def test_a_stripped_verdict_on_a_screw_that_rises_with_its_thread_is_overruled_by_the_travel() -> None:
    out = unfasten_in("m10_single", SkillModels(thread=FakeEarlyStrippedJudge()))
    assert out.status is OutcomeStatus.SUCCEEDED and out.readings[0].fault is None
    assert out.reason.startswith("free after 8.0 rev")
    assert "travel overruled fake-early-stripped stripped p=1.00 0.01–" in out.reason
    assert "last: the rim rose 1.4" in out.reason and "a turn while pressed (pitch 1.50 mm)" in out.reason


def test_a_head_that_travelled_before_a_stop_is_believed_where_it_rose_to() -> None:
    from types import SimpleNamespace

    from domain.frames import frame_from_normal, pose_at
    from domain.observation import FastenerKind, FastenerReading
    from primitives.skill_memory import SkillMemory
    from primitives.skills.unfasten import risen

    normal = np.array([0.0, math.sin(0.3), math.cos(0.3)])  # a tilted cover
    pose = pose_at(np.array([0.1, 0.2, 0.3]), frame_from_normal(normal))
    reading = FastenerReading("s4", FastenerKind.SCREW, "M24", pose=pose, pose_std_mm=0.3)
    ctx = SimpleNamespace(memory=SkillMemory())
    ctx.memory.of("s4").protrusion = 0.015
    up = risen(ctx, reading, 0.0115)  # type: ignore[arg-type]
    assert up.pose is not None
    moved = np.asarray(up.pose.position) - np.asarray(pose.position)
    assert np.allclose(moved, 0.0115 * normal) and up.pose.orientation == pose.orientation
    assert ctx.memory.of("s4").protrusion == pytest.approx(0.0265)
    assert risen(ctx, reading, 0.0) is reading  # type: ignore[arg-type]
