"""Cross-validation of target-clear: the camera crop and the touch of the socket's guarded descent."""

import pytest

from domain.evidence import ApproachEvidence
from domain.observation import FastenerKind, FastenerReading, Observation, ToolReading
from domain.robot_backend import ToolName
from domain.state import Belief, Fact, State
from planner.pack_planner import PackPlanner
from planner.problem_builder import DomainModel
from predicates.clearance.clearance_classifier import CachedClearance
from predicates.cross_validation import HELD, Opinion, TouchRule, cross_checked
from predicates.grounding import SENSED_BY, Grounder, contact_classifier, grounder, groundings
from sim.doubles.scripted_cell import clearance_crop

CLEAR, OBSTRUCTS = Fact("target-clear", ("s1",)), Fact("obstructs", ("obstacle-s1", "s1"))
LOCATED = Fact("located", ("s1",))
TOUCH = TouchRule()
WORDS = ("clear", "obstructed")
ON_A_CABLE = ApproachEvidence(rim_offset=0.0095, pose_std=0.0003, protrusion=0.0064)
ON_THE_HEAD = ApproachEvidence(rim_offset=-0.0001, pose_std=0.0003, protrusion=0.0064)


class FakeSureClear:
    """A fake image model that is sure every head is clear (the drift failure the touch catches)."""

    name, version, clear_threshold = "fake-sure-clear", "0", 0.97

    def clear_probability(self, evidence):
        return 0.995


class FakeUndecided(FakeSureClear):
    """A fake image model that leans clear but abstains (0.9 < 0.97), as drifted crops make it."""

    name = "fake-undecided"

    def clear_probability(self, evidence):
        return 0.9


def ground_with(image, touch=TOUCH):
    return Grounder(groundings(contact_classifier("geometric"), CachedClearance(image()), touch))


def observe(approach=None, named=False, tool=None):
    reading = FastenerReading("s1", FastenerKind.SCREW, "M10", pose_std_mm=0.3).updated(
        clearance_evidence=clearance_crop(False), approach_evidence=approach,
        obstacle_probs={"obstacle-s1": 0.97} if named else {},
    )
    tool = tool or ToolReading(ToolName.NUT_RUNNER)
    return Observation({"s1": reading}, tool, ("obstacle-s1",) if named else ())


def opinion(modality, value, confidence, source=""):
    return Opinion(modality, Belief(value, confidence, source))


def test_agreeing_modalities_are_surer_than_either():
    both = cross_checked(opinion("image", True, 0.9), opinion("touch", True, 0.99), 0.97, 0.8, words=WORDS)
    assert both.value and both.confidence > 0.99 and not both.disagreement


def test_a_decided_modality_decides_where_the_other_abstains():
    felt = cross_checked(opinion("image", True, 0.9), opinion("touch", False, 0.99), 0.97, 0.8, words=WORDS)
    assert not felt.value and felt.confidence >= 0.8 and not felt.disagreement


def test_two_decided_modalities_that_disagree_are_held_unknown_and_named():
    held = cross_checked(
        opinion("image", True, 0.9999, "net v2"), opinion("touch", False, 0.99, "touch v1"), 0.97, 0.8,
        words=("clear", "obstructed"),
    )
    assert held.confidence == HELD and not held.value  # the newer (touch) side, however the odds lean
    assert held.disagreement == "image says clear at 1.00 (net v2), touch says obstructed at 0.99 (touch v1)"
    assert dict(held.probabilities) == {"image": 0.9999, "touch": 0.01}


def test_a_silent_second_modality_leaves_the_first():
    first = Belief(True, 0.9, "net v2")
    assert cross_checked(Opinion("image", first), None, 0.97, 0.8, words=WORDS) is first


@pytest.mark.parametrize(
    ("rim_mm", "std_mm", "says"),
    [(-6.0, 0.3, True), (0.0, 0.3, True), (1.5, 0.3, True), (2.0, 0.3, None), (3.5, 0.3, None),
     (3.7, 0.3, False), (9.5, 0.3, False), (4.0, 1.0, None)],
)
def test_touch_reads_where_the_rim_came_to_rest(rim_mm, std_mm, says):
    evidence = ApproachEvidence(rim_mm / 1000, std_mm / 1000, 0.0064)
    belief = TOUCH.clear(evidence)
    assert (belief.value if belief is not None else None) == says


def test_an_image_sure_of_clear_and_a_touch_on_a_cable_disagree():
    state = ground_with(FakeSureClear)(observe(ON_A_CABLE, named=True))
    assert CLEAR in state.unknown_facts() and OBSTRUCTS in state.unknown_facts()
    belief = state.beliefs[CLEAR]
    assert "image says clear at 0.99 (fake-sure-clear v0)" in belief.disagreement
    assert "touch says obstructed at 0.99 (touch v1)" in belief.disagreement
    assert state.beliefs[OBSTRUCTS].value  # leans to the touch: an obstacle to push


def test_an_undecided_image_of_a_head_the_rim_reached_is_clear():
    state = ground_with(FakeUndecided)(observe(ON_THE_HEAD))
    assert state.holds(CLEAR) and state.beliefs[CLEAR].source == "fake-undecided v0 + touch v1"
    alone = ground_with(FakeUndecided)(observe(None))
    assert CLEAR in alone.unknown_facts()


def test_solo_groundings_do_not_hear_the_touch():
    state = ground_with(FakeSureClear, None)(observe(ON_A_CABLE, named=True))
    assert state.holds(CLEAR) and not state.beliefs[CLEAR].disagreement
    assert "insert" not in grounder("geometric-solo").tested_by.values()
    assert grounder("geometric").tested_by == {"obstructs": "push", "target-clear": "insert"}


def committed(state: State) -> State:
    """The state with the socket committed to, aimed at and down on s1."""
    beliefs = {f: b for f, b in state.beliefs.items() if f != Fact("tool-idle")}
    for name in ("committed", "aimed", "engaged"):
        beliefs[Fact(name, ("s1",))] = Belief(True)
    return State(state.fasteners, state.obstacles, beliefs, state.thresholds, state.false_thresholds)


def plan_of(state, ground, exhausted=()):
    planner = PackPlanner(DomainModel(), SENSED_BY, tested_by=ground.tested_by, tested_on=ground.tested_on)
    return [str(a) for a in planner.plan(state, exhausted=set(exhausted)).plan]


def test_a_disagreement_withdraws_the_socket_looks_again_then_pushes():
    ground = ground_with(FakeSureClear)
    state = ground(observe(ON_A_CABLE, named=True))
    assert plan_of(committed(state), ground)[0] == "(withdraw s1)"
    assert plan_of(state, ground)[0] == "(locate s1)"
    assert plan_of(state, ground, {LOCATED})[0] == "(push obstacle-s1 s1)"


def test_an_undecided_image_is_tested_by_the_touch_after_two_looks():
    ground = ground_with(FakeUndecided)
    state = ground(observe(None))
    assert plan_of(state, ground)[0] == "(locate s1)"
    assert plan_of(state, ground, {LOCATED})[:2] == ["(mate nut-runner s1)", "(insert s1)"]
    solo = ground_with(FakeUndecided, None)
    assert plan_of(solo(observe(None)), solo, {LOCATED}) == []  # nothing tests it: hand-over


class FakeLeaningCovered(FakeSureClear):
    """A fake image model that leans to "obstructed" but abstains (0.7 < 0.8)."""

    name = "fake-leaning-covered"

    def clear_probability(self, evidence):
        return 0.3


def test_a_named_obstacle_the_image_leans_to_is_pushed_a_head_it_thinks_clear_is_felt_for():
    ground = ground_with(FakeLeaningCovered)
    state = ground(observe(None, named=True))
    assert {CLEAR, OBSTRUCTS} <= state.unknown_facts()
    assert plan_of(state, ground, {LOCATED})[0] == "(push obstacle-s1 s1)"
    ground = ground_with(FakeUndecided)
    state = ground(observe(None, named=True))
    assert {CLEAR, OBSTRUCTS} <= state.unknown_facts()
    assert plan_of(state, ground, {LOCATED})[:2] == ["(mate nut-runner s1)", "(insert s1)"]


def test_an_undecided_nut_is_tested_by_the_fingers_guarded_descents():
    # the fingers come down beside the flats force-guarded (explore, then grasp), as the socket does
    ground = ground_with(FakeUndecided)
    obs = observe(None)
    nut = obs.fasteners["s1"].updated(kind=FastenerKind.NUT, expected_torque=0.2)
    state = ground(obs.with_readings(nut))
    assert CLEAR in state.unknown_facts() and plan_of(state, ground)[0] == "(locate s1)"
    plan = plan_of(state, ground, {LOCATED})
    assert plan[:3] == ["(change-tool nut-runner gripper)", "(explore s1)", "(grasp s1)"], plan


BESIDE_THE_NUT = ApproachEvidence(rim_offset=0.0011, pose_std=0.0001, protrusion=0.0068, fingers=True)


@pytest.mark.parametrize(("short_mm", "says"), [(0.0, None), (0.5, None), (1.0, False), (5.4, False)])
def test_the_fingers_touch_is_obstructed_by_any_stop_short_of_the_grasp_depth(short_mm, says):
    evidence = ApproachEvidence(short_mm / 1000, 0.0001, 0.0068, fingers=True)
    belief = TOUCH.clear(evidence)
    assert (belief.value if belief is not None else None) == says


def nut_committed(state: State) -> State:
    """The state with the fingers committed to s1 (a nut) after its explore."""
    beliefs = {f: b for f, b in state.beliefs.items() if f != Fact("tool-idle")}
    for name in ("committed", "explored"):
        beliefs[Fact(name, ("s1",))] = Belief(True)
    return State(state.fasteners, state.obstacles, beliefs, state.thresholds, state.false_thresholds)


def test_fingers_stopped_beside_a_nut_the_image_calls_clear_withdraw_look_then_push():
    ground = ground_with(FakeSureClear)
    obs = observe(BESIDE_THE_NUT, named=True, tool=ToolReading(ToolName.GRIPPER))
    nut = obs.fasteners["s1"].updated(kind=FastenerKind.NUT)
    state = ground(obs.with_readings(nut))
    assert "touch says obstructed at 0.99 (touch v1)" in state.beliefs[CLEAR].disagreement
    assert plan_of(nut_committed(state), ground)[0] == "(withdraw s1)"  # no grasp on a doubted nut
    assert plan_of(state, ground)[0] == "(locate s1)"
    assert plan_of(state, ground, {LOCATED})[0] == "(push obstacle-s1 s1)"


class FakeSureCovered(FakeSureClear):
    """A fake image model sure every head is obstructed (0.9995), as it was of a sound M14's crop."""

    name = "fake-sure-covered"

    def clear_probability(self, evidence):
        return 0.0005


def test_an_obstruction_locate_names_no_obstacle_for_is_doubted_and_felt_for_after_two_looks():
    ground = ground_with(FakeSureCovered)
    state = ground(observe(None))
    belief = state.beliefs[CLEAR]
    assert belief.confidence == HELD and "locate sees no obstacle over it" in belief.disagreement
    assert plan_of(state, ground)[0] == "(locate s1)"
    assert plan_of(state, ground, {LOCATED})[:2] == ["(mate nut-runner s1)", "(insert s1)"]
    felt = ground(observe(ON_THE_HEAD)).beliefs[CLEAR]  # the descent reached the head: clear
    assert felt.value and not felt.disagreement


def test_a_sure_obstruction_with_a_named_obstacle_or_without_the_touch_stands():
    for state in (ground_with(FakeSureCovered)(observe(None, named=True)),
                  ground_with(FakeSureCovered, None)(observe(None))):
        assert state.is_known(CLEAR) and CLEAR not in state.true_facts()  # known obstructed
