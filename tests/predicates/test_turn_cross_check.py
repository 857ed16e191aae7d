"""Cross-validation of clamped: the contact-state model and the probe's low-torque turn."""

import math

import pytest

from domain.evidence import ContactEvidence
from domain.observation import ContactState, FastenerKind, FastenerReading, Observation, ToolReading
from domain.robot_backend import ToolName
from domain.state import Belief, Fact, State
from planner.pack_planner import PackPlanner
from planner.problem_builder import DomainModel
from predicates.clearance.clearance_classifier import CachedClearance
from predicates.contact.contact_classifier import CachedContact
from predicates.cross_validation import HELD, TurnRule, given_not_clamped, turn_checked
from predicates.grounding import SENSED_BY, Grounder, groundings
from sim.doubles.scripted_cell import clearance_crop

TURN = TurnRule()
CLAMPED, LOST, PART = (Fact(name, ("s1",)) for name in ("clamped", "lost", "part-clamped"))
SECURED = Fact("secured", ("s1",))
FREE = (math.radians(13.8), math.radians(-27.4))  # the whole turn both ways: on nothing that holds it
STALLED = (math.radians(0.2), math.radians(-0.3))


def evidence(turns: tuple[float, float], rim: float = -0.0062) -> ContactEvidence:
    """Probe evidence of an M10 (6.4 mm head, 8 mm socket) with the rim at ``rim`` below the top."""
    lateral, sleeve = (0.5, 0.4, 0.3, 0.6), (0.1, 0.0, -0.2, 0.1)
    return ContactEvidence(rim, lateral, (False,) * 4, sleeve, turns, 0.008, 0.0064)


class FakeSureClamped:
    """A fake contact model sure of a clamp, a little more of lost than of part otherwise."""

    name, version = "fake-sure-clamped", "0"

    def probabilities(self, e):
        return {ContactState.SUCCESS: 0.995, ContactState.PART: 0.001, ContactState.LOST: 0.004}


class FakeLeaningPart(FakeSureClamped):
    """A fake contact model that calls the contact part-clamped."""

    name = "fake-leaning-part"

    def probabilities(self, e):
        return {ContactState.SUCCESS: 0.05, ContactState.PART: 0.9, ContactState.LOST: 0.05}


class FakeSureClear:
    name, version, clear_threshold = "fake-sure-clear", "0", 0.97

    def clear_probability(self, evidence):
        return 0.995


def ground_with(model, turn=TURN):
    return Grounder(groundings(CachedContact(model()), CachedClearance(FakeSureClear()), None, turn))


def observe(turns):
    reading = FastenerReading("s1", FastenerKind.SCREW, "M10", pose_std_mm=0.3).updated(
        clearance_evidence=clearance_crop(False), contact_evidence=evidence(turns), sleeve_force=20.0
    )
    return Observation({"s1": reading}, ToolReading(ToolName.NUT_RUNNER))


@pytest.mark.parametrize(
    ("turns_deg", "says"),
    [((13.8, -27.4), False), ((5.0, -5.0), False), ((13.8, -0.4), None), ((0.2, -0.3), None),
     ((4.9, -27.0), None)],
)
def test_the_turn_rules_a_clamp_out_only_when_the_socket_went_freely_both_ways(turns_deg, says):
    belief = TURN.clamped(evidence(tuple(math.radians(a) for a in turns_deg)))
    assert (belief.value if belief is not None else None) == says
    assert TURN.clamped(None) is None


def test_a_ruled_out_clamp_leaves_part_or_lost_by_the_model_or_where_it_was_wrong_by_the_rim():
    sure, leaning = FakeSureClamped().probabilities(None), FakeLeaningPart().probabilities(None)
    assert given_not_clamped(sure) == pytest.approx(
        {ContactState.SUCCESS: 0.0, ContactState.PART: 0.2, ContactState.LOST: 0.8}
    )
    assert turn_checked(sure, evidence(STALLED), TURN) == sure
    assert turn_checked(sure, evidence(FREE), None) == sure
    assert turn_checked(leaning, evidence(FREE), TURN)[ContactState.PART] == pytest.approx(0.9 / 0.95)
    on_top = turn_checked(sure, evidence(FREE, rim=0.0002), TURN)  # the model's odds would say lost
    assert on_top[ContactState.SUCCESS] == 0.0 and on_top[ContactState.PART] > 0.99


def test_a_model_sure_of_a_clamp_and_a_free_turn_disagree():
    state = ground_with(FakeSureClamped)(observe(FREE))
    belief = state.beliefs[CLAMPED]
    assert belief.confidence == HELD and not belief.value and CLAMPED in state.unknown_facts()
    assert belief.disagreement == (
        "contact model says clamped at 0.99 (fake-sure-clamped v0), turn says not clamped at 0.99 (turn v1)"
    )
    assert state.beliefs[SECURED].disagreement == belief.disagreement  # one disagreement, both facts
    # the rim lies 6.2 mm below the top of a 6.4 mm head: on the cover beside it, by the rule's heights
    assert state.holds(LOST) and not state.holds(PART)
    assert state.beliefs[LOST].source == "contact-rule v1 + turn v1"


def test_a_stalled_turn_leaves_the_model_alone_and_so_does_a_solo_grounding():
    assert ground_with(FakeSureClamped)(observe(STALLED)).holds(CLAMPED)
    solo = ground_with(FakeSureClamped, None)(observe(FREE))
    assert solo.holds(CLAMPED) and not solo.beliefs[CLAMPED].disagreement


def test_an_agreeing_turn_makes_the_part_contact_surer():
    state = ground_with(FakeLeaningPart)(observe(FREE))
    assert CLAMPED not in state.beliefs  # known false: 0.05 of the model against the turn's 0.01
    assert state.holds(PART) and state.beliefs[PART].confidence == pytest.approx(0.9 / 0.95)


def committed(state: State) -> State:
    """The state with the socket committed to, aimed at and down on s1."""
    beliefs = {f: b for f, b in state.beliefs.items() if f != Fact("tool-idle")}
    for name in ("committed", "aimed", "engaged"):
        beliefs[Fact(name, ("s1",))] = Belief(True)
    return State(state.fasteners, state.obstacles, beliefs, state.thresholds, state.false_thresholds)


def first_action(ground, turns):
    planner = PackPlanner(DomainModel(), SENSED_BY, tested_by=ground.tested_by, tested_on=ground.tested_on)
    return str(planner.plan(committed(ground(observe(turns)))).plan[0])


def test_a_socket_that_turned_freely_is_searched_for_not_turned():
    assert first_action(ground_with(FakeSureClamped), FREE) == "(search s1)"
    assert first_action(ground_with(FakeSureClamped, None), FREE) == "(unfasten s1)"
    assert first_action(ground_with(FakeSureClamped), STALLED) == "(unfasten s1)"
