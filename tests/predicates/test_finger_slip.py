"""Fingers that slipped round a nut leave it to a socket: turns grounded from the slip, and the plan."""

from domain.observation import FastenerKind, FastenerReading, Observation, ToolReading
from domain.robot_backend import ToolName
from domain.state import Fact
from planner.pack_planner import PackPlanner
from planner.problem_builder import DomainModel
from predicates.clearance.clearance_classifier import CachedClearance
from predicates.grounding import SENSED_BY, Grounder, contact_classifier, groundings
from sim.doubles.scripted_cell import clearance_crop


class FakeSureClear:
    """A fake image model sure that every head is clear (the clearance is not what is tested here)."""

    name, version, clear_threshold = "fake-sure-clear", "0", 0.97

    def clear_probability(self, evidence):
        return 0.995


def grounder() -> Grounder:
    return Grounder(groundings(contact_classifier("geometric"), CachedClearance(FakeSureClear())))


def observe(slipped: bool) -> Observation:
    """A hand-tight M10 nut, located and explored, the fingers committed to it and open again."""
    reading = FastenerReading(
        "n1", FastenerKind.NUT, "M10", expected_torque=0.15, pose_std_mm=0.3, explored_std_mm=0.05,
        clearance_evidence=clearance_crop(False), fingers_slipped=slipped,
        grasp_prob=0.02 if slipped else None,
    )
    tool = ToolReading(ToolName.GRIPPER, committed_to="n1")
    return Observation({"n1": reading}, tool)


def plan_of(state) -> list[str]:
    ground = grounder()
    planner = PackPlanner(DomainModel(), SENSED_BY, tested_by=ground.tested_by, tested_on=ground.tested_on)
    return [str(a) for a in planner.plan(state).plan]


def test_the_fingers_turn_a_hand_tight_nut_until_they_slip_round_it():
    before = grounder()(observe(slipped=False))
    assert before.holds(Fact("turns", ("gripper", "n1")))
    assert not before.holds(Fact("turns", ("deep-socket-runner", "n1")))
    after = grounder()(observe(slipped=True))
    assert not after.holds(Fact("turns", ("gripper", "n1")))
    assert after.holds(Fact("turns", ("deep-socket-runner", "n1")))


def test_after_a_slip_the_fingers_let_go_and_the_deep_socket_takes_the_nut():
    plan = plan_of(grounder()(observe(slipped=True)))
    assert plan[:4] == [
        "(release n1)",
        "(change-tool gripper deep-socket-runner)",
        "(mate deep-socket-runner n1)",
        "(insert n1)",
    ]
    assert "(grasp n1)" not in plan and "(hand-over n1)" not in plan
    assert plan_of(grounder()(observe(slipped=False)))[0] == "(grasp n1)"
