"""The thread-state model: its shipped weights and card, its calls, and a fresh held-out set."""

from __future__ import annotations

import math
import statistics
import time

import pytest
import torch

from domain.evidence import ThreadEvidence
from domain.thread import THREAD_STATES, ThreadState
from predicates.model_card import WEIGHTS_DIR, ModelCard
from predicates.thread.thread_net import NAME, ThreadNetJudge, load_thread_net

PITCH = 0.0015


@pytest.fixture(scope="module")
def net() -> ThreadNetJudge:
    return load_thread_net()


def travelling(n: int, torque: float = 2.4) -> ThreadEvidence:
    """Return ``n`` cycles of an M10 screw turning at 120 rpm and travelling a pitch per turn."""
    time_ = tuple((k + 1) * 0.011 for k in range(n))
    angle = tuple(12.57 * t for t in time_)
    travel = tuple(a / (2 * math.pi) * PITCH for a in angle)
    retraction = tuple(0.9 * x for x in travel)
    force = tuple(11.0 + 200.0 * x for x in travel)
    return ThreadEvidence(time_, angle, (torque,) * n, (12.57,) * n, travel, force, retraction, PITCH,
                          0.025, 60.0, "M10", 0.0055)


def test_the_card_describes_the_shipped_weights(net: ThreadNetJudge) -> None:
    card = ModelCard.read(NAME)
    weights = WEIGHTS_DIR / card.weights_file
    assert card.weights_bytes == weights.stat().st_size
    assert card.parameters == sum(p.numel() for p in net.model.parameters())
    assert card.classes == [s.value for s in THREAD_STATES]
    assert card.version == net.version and card.temperature == net.temperature >= 1.0
    assert sum(p.stat().st_size for p in WEIGHTS_DIR.glob("*.pt")) <= 5 * 1024 * 1024
    for state in ("seized", "stripped", "cross-threaded"):
        assert card.per_class_recall[state] >= 0.99


def test_probabilities_cover_the_states_and_sum_to_one(net: ThreadNetJudge) -> None:
    for n in (1, 5, 120):
        probs = net.probabilities(travelling(n))
        assert set(probs) == set(THREAD_STATES)
        assert sum(probs.values()) == pytest.approx(1.0, abs=1e-5)


def test_a_screw_travelling_at_its_running_torque_is_turning(net: ThreadNetJudge) -> None:
    probs = net.probabilities(travelling(150))
    assert max(probs, key=lambda s: probs[s]) is ThreadState.TURNING


def test_inference_is_deterministic_and_within_three_ms_on_one_thread(net: ThreadNetJudge) -> None:
    evidence = travelling(400)
    threads = torch.get_num_threads()
    torch.set_num_threads(1)
    try:
        first = net.probabilities(evidence)
        times = []
        for _ in range(30):
            start = time.perf_counter()
            again = net.probabilities(evidence)
            times.append(time.perf_counter() - start)
    finally:
        torch.set_num_threads(threads)
    assert again == first == load_thread_net().probabilities(evidence)
    assert statistics.median(times) < 0.003


@pytest.mark.slow
def test_a_fresh_held_out_set_reaches_the_accuracy_floor(net: ThreadNetJudge) -> None:
    from api.training.thread_data import generate
    from api.training.thread_state import metrics, samples_of

    runs = generate(18, seed=4321)  # a seed no training used; three seated screws, six threads each
    samples = samples_of(runs, 4321)
    probs = [[net.probabilities(s.evidence)[state] for state in THREAD_STATES] for s in samples]
    import numpy as np

    scores, recall = metrics(np.asarray(probs), [s.label for s in samples])
    assert len(samples) > 200
    assert scores["accuracy"] >= 0.97
    for state in ("seized", "stripped", "cross-threaded"):
        assert math.isnan(recall[state]) or recall[state] >= 0.95


@pytest.mark.slow
@pytest.mark.parametrize(("scenario", "fault"), [("m10_seized", "seized"), ("m10_stripped", "stripped")])
def test_the_skill_declares_a_faulty_screw_with_the_neural_judge_sooner_than_the_rule(
    net: ThreadNetJudge, scenario: str, fault: str
) -> None:
    from primitives.robot_executor import RobotExecutor
    from primitives.skill_models import SkillModels
    from sim.scenario import load_scenario
    from sim.world import build_backend

    seconds: dict[str, float] = {}
    for name, models in (("neural", SkillModels(thread=net)), ("rule", SkillModels())):
        backend = build_backend(load_scenario(scenario))
        try:
            executor = RobotExecutor(backend, models=models)
            obs = executor.initial_observation()
            fid = next(iter(obs.fasteners))
            for action in ("locate", "mate", "insert"):
                obs = obs.with_readings(*executor.execute(action, (fid,), obs).readings)
            out = executor.execute("unfasten", (fid,), obs)
        finally:
            backend.close()
        assert out.readings[0].fault is not None and out.readings[0].fault.value == fault
        assert out.reason.startswith(fault)
        assert ("thread-net p=" in out.reason) == (name == "neural")
        seconds[name] = out.sim_seconds
    assert seconds["neural"] <= 0.7 * seconds["rule"]


def test_labels_follow_the_simulators_truth_as_far_as_a_prefix_can_know_it() -> None:
    from api.training.thread_data import FREE_GRACE, SEIZED_AFTER, labels
    from sim.scenario import FaultKind

    stalled = ThreadEvidence(tuple((k + 1) * 0.01 for k in range(30)), (0.0,) * 30, (60.0,) * 30,
                             (0.0,) * 30, (0.0,) * 30, (11.0,) * 30, (0.0,) * 30, PITCH, 0.012, 60.0, "M10",
                             0.0055)
    seized = labels(stalled, ("fastened",) * 30, FaultKind.SEIZED, seized=True)
    assert seized[0] is ThreadState.TURNING and None in seized  # the grace band is left out
    onset = seized.index(ThreadState.SEIZED)
    assert stalled.time[onset] - stalled.time[0] == pytest.approx(SEIZED_AFTER, abs=0.011)
    assert set(seized[onset:]) == {ThreadState.SEIZED}
    # the same series of a thread that can still break away is just not turning yet
    assert set(labels(stalled, ("fastened",) * 30, FaultKind.NONE, seized=False)) == {ThreadState.TURNING}

    run = travelling(200)
    states = ("turning",) * 150 + ("held",) * 50
    free = labels(run, states, FaultKind.NONE, seized=False)
    assert set(free[:150]) == {ThreadState.TURNING}
    assert free[150 : 150 + FREE_GRACE] == [None] * FREE_GRACE and free[-1] is ThreadState.FREE
    stripped = labels(run, ("turning",) * 200, FaultKind.STRIPPED, seized=False)
    crossed = labels(run, ("turning",) * 200, FaultKind.CROSS_THREADED, seized=False)
    assert stripped[0] is crossed[0] is ThreadState.TURNING
    assert stripped[-1] is ThreadState.STRIPPED and crossed[-1] is ThreadState.CROSS_THREADED
    assert stripped.index(ThreadState.STRIPPED) > crossed.index(ThreadState.CROSS_THREADED)
