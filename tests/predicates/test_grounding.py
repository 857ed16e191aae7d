import pytest

from domain.errors import UnknownNameError
from domain.observation import (
    ContactState,
    FastenerKind,
    FastenerReading,
    Fault,
    Observation,
    ToolReading,
)
from domain.robot_backend import ToolName
from domain.state import Fact
from predicates.grounding import GROUNDING_MODES, SENSED_BY, SOLO, ground, grounder
from sim.doubles.scripted_cell import probe_evidence


def observe(**changes):
    reading = FastenerReading("s1", FastenerKind.SCREW, "M10").updated(**changes)
    return Observation({"s1": reading}, ToolReading(ToolName.NUT_RUNNER), ("o1",))


def test_fresh_fastener_is_not_located_and_its_clearance_unknown():
    state = ground(observe())
    assert state.holds(Fact("is-screw", ("s1",)))
    assert not state.holds(Fact("located", ("s1",)))
    assert Fact("target-clear", ("s1",)) in state.unknown_facts()
    assert state.holds(Fact("tool-idle")) and state.holds(Fact("hand-empty"))
    assert state.holds(Fact("mounted", ("nut-runner",)))


def test_pose_variance_decides_located():
    assert ground(observe(pose_std_mm=0.4)).holds(Fact("located", ("s1",)))
    assert not ground(observe(pose_std_mm=3.0)).holds(Fact("located", ("s1",)))


def test_obstacle_probability_grounds_obstructs_and_clearance():
    state = ground(observe(pose_std_mm=0.4, clear_prob=0.1, obstacle_probs={"o1": 0.9}))
    assert state.holds(Fact("obstructs", ("o1", "s1")))
    assert not state.holds(Fact("target-clear", ("s1",)))
    assert state.confidence(Fact("obstructs", ("o1", "s1"))) == 0.9


def test_contact_evidence_grounds_one_contact_state_or_none():
    part = probe_evidence(ContactState.PART, sure=True)
    sure = ground(observe(sleeve_force=10.0, contact_evidence=part))
    assert sure.holds(Fact("part-clamped", ("s1",))) and sure.holds(Fact("engaged", ("s1",)))
    assert not sure.holds(Fact("clamped", ("s1",)))
    # it turned freely: the turn test agrees
    assert sure.beliefs[Fact("part-clamped", ("s1",))].source == "contact-rule v1 + turn v1"
    unsure = ground(observe(contact_evidence=probe_evidence(ContactState.PART, sure=False)))
    assert {Fact(p, ("s1",)) for p in ("part-clamped", "lost")} <= unsure.unknown_facts()
    assert not unsure.holds(Fact("clamped", ("s1",)))


def test_no_contact_evidence_grounds_no_contact_state():
    state = ground(observe(sleeve_force=0.0))
    assert not {Fact(p, ("s1",)) for p in ("clamped", "part-clamped", "lost", "secured")} & set(state.beliefs)


def test_unknown_grounding_mode_suggests_the_known_ones():
    with pytest.raises(UnknownNameError, match="did you mean 'neural'"):
        grounder("nueral")


def test_fault_grounds_needs_person_and_bin_grounds_removed():
    assert ground(observe(fault=Fault.SEIZED)).holds(Fact("needs-person", ("s1",)))
    state = ground(observe(in_bin=True))
    assert state.holds(Fact("removed", ("s1",))) and state.holds(Fact("done", ("s1",)))


def test_travel_past_engaged_length_grounds_unfastened():
    assert ground(observe(travel_mm=10.1, engaged_length_mm=10.0)).holds(Fact("unfastened", ("s1",)))
    assert not ground(observe(travel_mm=2.0, engaged_length_mm=10.0)).holds(Fact("unfastened", ("s1",)))


def test_clearance_and_obstruction_are_sensed_by_locate():
    assert SENSED_BY == {"target-clear": "located", "obstructs": "located"}


@pytest.mark.parametrize("mode", GROUNDING_MODES)
@pytest.mark.parametrize("state", [ContactState.SUCCESS, ContactState.PART, ContactState.LOST])
def test_the_scripted_cells_unsure_probe_is_unknown_to_every_grounding(mode, state):
    # the planner-loop tests rely on it: an unsure probe makes the loop plan the probe action
    unsure = grounder(mode)(observe(contact_evidence=probe_evidence(state, sure=False)))
    sure = grounder(mode)(observe(contact_evidence=probe_evidence(state, sure=True)))
    clamped, facts = Fact("clamped", ("s1",)), {Fact(p, ("s1",)) for p in ("part-clamped", "lost")}
    assert facts <= unsure.unknown_facts()
    # its socket turned 9° and 18°: where the turn test is heard it rules out a clamp, nothing more
    assert (clamped in unsure.unknown_facts()) == mode.endswith(SOLO)
    assert not (facts | {clamped}) & sure.unknown_facts()


def test_a_model_grounded_fact_carries_what_the_model_said_of_each_class():
    state = grounder("neural")(observe(contact_evidence=probe_evidence(ContactState.PART, sure=False)))
    belief = state.beliefs[Fact("part-clamped", ("s1",))]
    said = dict(belief.probabilities)
    assert set(said) == {"success", "part", "lost"} and abs(sum(said.values()) - 1.0) < 1e-3
    assert belief.confidence == pytest.approx(max(said.values()), abs=1e-4)
