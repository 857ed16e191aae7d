"""Perception judged against the simulator's truth, step by step (api/perception_audit.py)."""

from api.perception_audit import truth_misjudgments
from domain.geometry import Pose
from domain.robot_backend import ToolName
from planner.trace import FactBelief, Trace, TraceStep
from sim.scenario import FaultKind
from sim.thread_model import ThreadState
from sim.truth import FastenerTruth, WorldTruth

HEAD = Pose((0.0, 0.0, 0.1), (0.0, 0.0, 0.0, 1.0))


def truth(over=(), coupled=None, tool=ToolName.NUT_RUNNER):
    s1 = FastenerTruth("s1", "screw", "M10", HEAD, 0.0, 12.0, ThreadState.FASTENED, FaultKind.NONE, over)
    return WorldTruth(0.0, {"s1": s1}, {}, tool, HEAD, "M10", None, (), coupled)


def step(index, *beliefs):
    state = [FactBelief(fact=f, value=v, confidence=0.99, known=k, source=src) for f, v, k, src in beliefs]
    return TraceStep(index=index, sim_time=0.0, state=state, plan=[], plan_changed=False, action="(a s1)")


def test_a_decided_fact_the_truth_contradicts_counts_at_every_step_it_stood():
    clear = ("(target-clear s1)", True, True, "target-clear v2")
    clamped = ("(clamped s1)", True, True, "contact-net v1")
    trace = Trace(steps=[step(0, clear), step(1, clear, clamped), step(2, clear, clamped)])
    world = [truth(over=("cable1",)), truth(over=("cable1",)), truth(coupled="s1")]
    assert truth_misjudgments(trace, world) == [
        (0, "(target-clear s1)"), (1, "(target-clear s1)"), (1, "(clamped s1)"),
    ]


def test_abstentions_plain_readings_and_facts_without_truth_are_not_judged():
    unsure = ("(target-clear s1)", True, False, "target-clear v2")
    plain = ("(located s1)", True, True, "")
    gripped = ("(secured s1)", True, True, "contact-net v1")  # the fingers hold it: no socket to couple
    trace = Trace(steps=[step(0, unsure, plain, gripped)])
    assert truth_misjudgments(trace, [truth(over=("cable1",), tool=ToolName.GRIPPER)]) == []


def test_a_screw_the_socket_holds_after_turning_it_off_is_still_clamped():
    clamped = ("(clamped s1)", True, True, "contact-net v1")
    held = truth()
    held = WorldTruth(0.0, held.fasteners, {}, ToolName.NUT_RUNNER, HEAD, "M10", "s1", (), None)
    assert truth_misjudgments(Trace(steps=[step(0, clamped)]), [held]) == []
