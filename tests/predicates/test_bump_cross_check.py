"""Cross-validation of located: the camera's pose and where search's bumps put the head (eq. 12)."""

import pytest

from domain.evidence import BumpEvidence
from domain.geometry import Pose
from domain.observation import FastenerKind, FastenerReading, Observation, ToolReading
from domain.robot_backend import ToolName
from domain.state import Belief, Fact, State
from planner.pack_planner import PackPlanner
from planner.problem_builder import DomainModel
from planner.replan_loop import misjudgments
from planner.trace import FactBelief, TraceStep
from predicates.contact.contact_classifier import CachedContact
from predicates.contact.contact_rule import ContactRule
from predicates.cross_validation import HELD, BumpRule
from predicates.grounding import SENSED_BY, Grounder, grounder, groundings
from sim.doubles.scripted_cell import clearance_crop

BUMPS = BumpRule()
LOCATED = Fact("located", ("s1",))


def felt(offset_mm: float, std_mm: float = 0.3, bumps: int = 3) -> BumpEvidence:
    return BumpEvidence(offset_mm / 1000, std_mm / 1000, bumps)


@pytest.mark.parametrize(
    ("offset_mm", "std_mm", "says"),
    [(0.4, 0.3, True), (1.5, 0.3, True), (1.7, 0.3, None), (3.5, 0.3, None), (3.7, 0.3, False),
     (6.9, 0.3, False), (3.7, 1.0, None), (5.0, 1.0, False)],
)
def test_the_bumps_say_the_head_is_at_the_located_pose_or_elsewhere_with_the_poses_slack(
    offset_mm, std_mm, says
):
    belief = BUMPS.located(felt(offset_mm, std_mm))
    assert (belief.value if belief is not None else None) == says
    assert BUMPS.located(None) is None


def observe(bumped: BumpEvidence | None, committed: bool) -> Observation:
    reading = FastenerReading("s1", FastenerKind.SCREW, "M10", pose=Pose((0.0, 0.0, 0.1)), pose_std_mm=0.3)
    reading = reading.updated(clearance_evidence=clearance_crop(False), bump_evidence=bumped)
    if committed:
        reading = reading.updated(force_estimate=Pose((0.005, 0.0, 0.1)), sleeve_force=0.0)
    tool = ToolReading(ToolName.NUT_RUNNER, committed_to="s1" if committed else None)
    return Observation({"s1": reading}, tool)


def ground_with(bumps: BumpRule | None) -> Grounder:
    return Grounder(groundings(CachedContact(ContactRule()), None, None, None, bumps))


def test_a_pose_the_bumps_put_the_head_far_from_is_a_disagreement_held_unknown():
    state = ground_with(BUMPS)(observe(felt(5.2), committed=False))
    belief = state.beliefs[LOCATED]
    assert belief.confidence == HELD and not belief.value and LOCATED in state.unknown_facts()
    assert belief.disagreement == (
        "camera says the head at the located pose at 1.00 (locate), "
        "force says it elsewhere at 0.99 (eq. 12 v1, 3 bump(s) 5.2 mm off)"
    )


def test_agreeing_bumps_keep_the_pose_and_a_solo_grounding_does_not_ask_them():
    agreeing = ground_with(BUMPS)(observe(felt(0.6), committed=False)).beliefs[LOCATED]
    assert agreeing.value and agreeing.confidence > 0.99 and not agreeing.disagreement
    assert agreeing.source == "locate + eq. 12 v1, 3 bump(s) 0.6 mm off"
    solo = ground_with(None)(observe(felt(5.2), committed=False)).beliefs[LOCATED]
    assert solo == Belief(True, 1.0, "locate")
    # the shipped modes: cross-checked unless solo
    assert grounder("geometric")(observe(felt(5.2), False)).beliefs[LOCATED].disagreement
    assert not grounder("geometric-solo")(observe(felt(5.2), False)).beliefs[LOCATED].disagreement


def first_action(state: State) -> str:
    return str(PackPlanner(DomainModel(), SENSED_BY).plan(state).plan[0])


def test_a_contradicted_pose_is_looked_at_again_before_a_tool_is_aimed_at_it():
    ground = ground_with(BUMPS)
    assert first_action(ground(observe(felt(5.2), committed=False))) == "(locate s1)"
    assert first_action(ground(observe(felt(0.6), committed=False))).startswith("(mate ")
    assert first_action(ground_with(None)(observe(felt(5.2), committed=False))).startswith("(mate ")


def test_a_committed_socket_goes_on_from_the_force_estimate():
    state = ground_with(BUMPS)(observe(felt(5.2), committed=True))
    assert LOCATED in state.unknown_facts() and state.holds(Fact("repositioned", ("s1",)))
    assert first_action(state) == "(re-insert s1)"


def step(index: int, action: str, located: FactBelief) -> TraceStep:
    return TraceStep(
        index=index, sim_time=0.0, state=[located], plan=[action], plan_changed=False, action=action
    )


def test_the_contradicted_camera_pose_counts_as_a_misjudgment():
    seen = FactBelief(fact="(located s1)", value=True, confidence=1.0, known=True, source="locate")
    held = FactBelief(
        fact="(located s1)", value=False, confidence=HELD, known=False, source="locate + eq. 12 v1",
        disagreement="camera says … force says …",
    )
    steps = [step(0, "(search s1)", seen), step(1, "(re-insert s1)", held)]
    assert misjudgments(steps) == [(0, "(located s1)")]
