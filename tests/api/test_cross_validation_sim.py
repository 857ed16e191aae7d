"""On the physics: an image sure that a cable-covered head is clear, and the socket's touch that is not."""

import pytest

import api.run_program as run_program
from api.perception_audit import truth_misjudgments
from predicates.clearance.clearance_classifier import CachedClearance
from predicates.cross_validation import TouchRule
from predicates.grounding import Grounder, contact_classifier, groundings
from sim.scenario import load_scenario

pytestmark = pytest.mark.slow  # two physics rollouts of cable_over_m10 (about a minute each)


class FakeSureClear:
    """A fake image model sure that every head is clear (what drifted light can make of a cable)."""

    name, version, clear_threshold = "fake-sure-clear", "0", 0.97

    def clear_probability(self, evidence):
        return 0.995


def run_fooled(monkeypatch, touch):
    ground = Grounder(groundings(contact_classifier("geometric"), CachedClearance(FakeSureClear()), touch))
    monkeypatch.setattr(run_program, "predicate_grounder", lambda mode: ground)
    return run_program.run_scenario(load_scenario("cable_over_m10"), grounding="geometric")


def test_the_touch_finds_the_cable_the_image_missed_and_the_screw_comes_out(monkeypatch):
    result = run_fooled(monkeypatch, TouchRule())
    trace = result.trace
    actions = [s.action.strip("()").split()[0] for s in trace.steps if s.action]
    assert actions[:3] == ["locate", "mate", "insert"]
    assert actions[3] == "withdraw"  # the rim stopped on the cable, ~9 mm over the head top
    held = trace.steps[3].state
    assert any(b.fact == "(target-clear s1)" and b.disagreement and not b.known for b in held)
    assert "push" in actions and trace.removed == 1 and result.world_truth().in_bin == ("s1",)
    assert trace.disagreements == 1 and trace.misjudgments >= 1
    assert len(result.truths) == len(trace.steps)


def test_without_the_touch_the_socket_fumbles_on_the_cable(monkeypatch):
    result = run_fooled(monkeypatch, None)
    trace = result.trace
    actions = [s.action.strip("()").split()[0] for s in trace.steps if s.action]
    assert "withdraw" not in actions and "push" not in actions and "fumble" in actions
    assert trace.removed == 0 and trace.disagreements == 0
    wrong = truth_misjudgments(trace, result.truths)
    assert sum(f == "(target-clear s1)" for _, f in wrong) >= 3  # the image's "clear", relied on at each step
