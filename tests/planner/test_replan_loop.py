import dataclasses

import pytest

from domain.observation import Fault
from domain.outcome import Outcome, OutcomeStatus
from planner.replan_loop import LoopConfig, ReplanLoop
from planner.retry_budget import RetryBudget
from planner.trace import FastenerOutcome, RunStatus, Trace
from predicates.clearance.clearance_classifier import CachedClearance
from predicates.grounding import (
    DEFAULT_MODE,
    SENSED_BY,
    TESTED_BY,
    Grounder,
    contact_classifier,
    grounder,
    groundings,
)
from sim.doubles.scripted_cell import ScriptedCell, ScriptedRates, clearance_crop

GROUND = grounder(DEFAULT_MODE)  # the neural groundings: the loop is tested as it runs


def run(cell, **config):
    return ReplanLoop(cell, GROUND, SENSED_BY, LoopConfig(**config)).run()


def actions(trace, fastener=None):
    return [
        s.action.split()[0].strip("(")
        for s in trace.steps
        if s.action and (fastener is None or s.fastener == fastener)
    ]


def outcome(trace, fid):
    return next(f for f in trace.fasteners if f.id == fid)


def test_clean_pack_is_cleared_without_replans():
    rates = ScriptedRates(partial_clamp=0, lost_contact=0, obstacle=0, seized=0, stripped=0, unsure_probe=0)
    trace = run(ScriptedCell.random_pack(4, seed=1, rates=rates))
    assert trace.status is RunStatus.COMPLETED
    assert trace.removed == 4 and trace.handed_over == 0 and trace.replans == 0
    assert actions(trace, "s1") == ["locate", "mate", "insert", "unfasten", "deposit"]
    assert actions(trace, "n4") == ["locate", "explore", "grasp", "unfasten", "deposit"]


def test_partial_clamp_replans_with_fumble():
    rates = ScriptedRates(
        partial_clamp=1.0,
        lost_contact=0,
        obstacle=0,
        seized=0,
        stripped=0,
        unsure_probe=0,
        fumble_success=1.0,
    )
    trace = run(ScriptedCell.random_pack(1, seed=2, rates=rates))
    assert actions(trace, "s1") == ["locate", "mate", "insert", "fumble", "unfasten", "deposit"]
    insert = next(s for s in trace.steps if s.action == "(insert s1)")
    assert "expected (clamped s1) true, observed false" in insert.mismatches
    fumble = next(s for s in trace.steps if s.action == "(fumble s1)")
    assert "clamped s1" in fumble.replan_cause
    assert trace.replans >= 1


def test_lost_contact_replans_with_search_and_reinsert():
    rates = ScriptedRates(
        partial_clamp=0,
        lost_contact=1.0,
        obstacle=0,
        seized=0,
        stripped=0,
        unsure_probe=0,
        reinsert_success=1.0,
    )
    trace = run(ScriptedCell.random_pack(1, seed=3, rates=rates))
    assert actions(trace, "s1") == ["locate", "mate", "insert", "search", "re-insert", "unfasten", "deposit"]


def test_obstacle_is_pushed_after_locate_sees_it():
    rates = ScriptedRates(partial_clamp=0, lost_contact=0, obstacle=1.0, seized=0, stripped=0, unsure_probe=0)
    trace = run(ScriptedCell.random_pack(1, seed=4, rates=rates))
    assert actions(trace, "s1") == ["locate", "push", "mate", "insert", "unfasten", "deposit"]


def test_unsure_probe_plans_the_probe_action():
    rates = ScriptedRates(partial_clamp=0, lost_contact=0, obstacle=0, seized=0, stripped=0, unsure_probe=1.0)
    trace = run(ScriptedCell.random_pack(1, seed=5, rates=rates))
    assert actions(trace, "s1") == ["locate", "mate", "insert", "probe", "unfasten", "deposit"]
    probe = next(s for s in trace.steps if s.action == "(probe s1)")
    assert "below threshold" in probe.why.summary


@pytest.mark.parametrize("fault", [Fault.SEIZED, Fault.STRIPPED])
def test_seized_or_stripped_is_handed_over_with_its_reason_never_removed(fault):
    rates = ScriptedRates(partial_clamp=0, lost_contact=0, obstacle=0, seized=0, stripped=0, unsure_probe=0)
    trace = run(ScriptedCell.random_pack(2, seed=6, rates=rates, faults={"s1": fault}))
    s1 = outcome(trace, "s1")
    assert s1.outcome is FastenerOutcome.HANDED_OVER
    assert fault.value in s1.reason
    assert actions(trace, "s1")[-3:] == ["unfasten", "retract", "hand-over"]
    assert outcome(trace, "s2").outcome is FastenerOutcome.REMOVED
    assert trace.removed == 1 and trace.handed_over == 1


def test_budget_exhaustion_hands_over():
    rates = ScriptedRates(partial_clamp=1.0, lost_contact=0, obstacle=0, seized=0, stripped=0, unsure_probe=0)
    budget = RetryBudget(per_action={"fumble": 3}, per_fastener=40, repeat_limit=10)
    trace = run(ScriptedCell.random_pack(1, seed=7, rates=rates, stubborn={"s1"}), budget=budget)
    s1 = outcome(trace, "s1")
    assert s1.outcome is FastenerOutcome.HANDED_OVER
    assert "fumble tried 3 times" in s1.reason
    assert actions(trace).count("fumble") == 3


def test_loop_detection_hands_over():
    rates = ScriptedRates(partial_clamp=1.0, lost_contact=0, obstacle=0, seized=0, stripped=0, unsure_probe=0)
    budget = RetryBudget(per_action={}, per_fastener=40, repeat_limit=2)
    trace = run(ScriptedCell.random_pack(1, seed=7, rates=rates, stubborn={"s1"}), budget=budget)
    assert "loop: fumble" in outcome(trace, "s1").reason


def test_a_hand_over_the_controller_always_stops_ends_the_run_failed_with_its_reason():
    rates = ScriptedRates(partial_clamp=1.0, lost_contact=0, obstacle=0, seized=0, stripped=0, unsure_probe=0)
    budget = RetryBudget(per_action={"fumble": 3, "hand-over": 3}, per_fastener=40, repeat_limit=10)
    cell = ScriptedCell.random_pack(2, seed=7, rates=rates, stubborn={"s1"})
    why = "hand-over stopped: contact force 174.3 N above limit 80 N"
    stopped = Outcome(OutcomeStatus.LIMIT_STOP, reason=why)
    cell.handlers["hand-over"] = lambda args: stopped
    trace = run(cell, budget=budget)  # a loop that spun on the spent hand-over never returned
    assert trace.status is RunStatus.FAILED
    assert "the run cannot go on: (hand-over s1) cannot be done: hand-over tried" in trace.message
    assert "174.3 N" in trace.message
    assert actions(trace).count("hand-over") == 3
    assert outcome(trace, "s1").outcome is not FastenerOutcome.REMOVED


def test_step_limit_is_an_outcome():
    trace = run(ScriptedCell.random_pack(4, seed=8), max_steps=3)
    assert trace.status is RunStatus.STEP_LIMIT and len(trace.steps) == 3


def _without_timings(trace: Trace) -> list[dict]:
    drop = {"plan_ms", "dispatch_ms", "solver_calls", "cache_hits"}
    return [{k: v for k, v in s.model_dump().items() if k not in drop} for s in trace.steps]


def test_same_seed_same_trace_different_seed_differs():
    a = run(ScriptedCell.random_pack(8, seed=11), seed=11)
    b = run(ScriptedCell.random_pack(8, seed=11), seed=11)
    c = run(ScriptedCell.random_pack(8, seed=12), seed=12)
    assert _without_timings(a) == _without_timings(b)
    assert _without_timings(a) != _without_timings(c)


def test_trace_round_trips_through_json():
    trace = run(ScriptedCell.random_pack(4, seed=9, faults={"s2": Fault.SEIZED}))
    again = Trace.model_validate_json(trace.model_dump_json())
    assert again == trace
    step = again.steps[0]
    assert step.why.preconditions and step.why.serves == ["(done s1)"]
    assert any(c.fact == "(located s1)" and c.expected and c.observed for c in step.expected)


def test_every_step_records_state_with_confidences_and_plan():
    trace = run(ScriptedCell.random_pack(2, seed=10))
    for step in trace.steps[:-1]:
        assert step.plan and step.action == step.plan[0]
        assert all(0.0 <= b.confidence <= 1.0 for b in step.state)
        assert step.engine == "pyperplan"


class Borderline:
    """A clearance grounding that cannot decide a crop with anything over the footprint (P(clear) 0.4)."""

    name, version, clear_threshold = "borderline", "0", 0.965

    def clear_probability(self, evidence):
        return 0.4 if evidence.obstruction > 0 else 0.99


class PartlyCovered(ScriptedCell):
    """A one-screw cell whose camera sees a cable over the edge of s1's footprint (6 % of it).

    locate names the cable (the rule calls 6 % clear, so it says 0.03) and a second look sees the
    same crop; a push moves the cable off unless it is ``wedged``, and then looks again.
    """

    def __init__(self, wedged: bool = False) -> None:
        rates = ScriptedRates(
            partial_clamp=0, lost_contact=0, obstacle=0, seized=0, stripped=0, unsure_probe=0
        )
        cell = ScriptedCell.random_pack(1, seed=1, rates=rates)
        super().__init__(cell.cell.truths, rates, 2)
        self.cell.truths["s1"].obstacle = "obstacle-s1"
        self.wedged = wedged

    def _crop(self):
        covered = self.cell.truths["s1"].obstacle is not None
        return dataclasses.replace(clearance_crop(False), obstruction=0.06 if covered else 0.0)

    def _locate(self, args):
        t = self.cell.truths["s1"]
        named = {t.obstacle: 0.03} if t.obstacle else {}
        return self._update(
            "s1", pose=t.pose, pose_std_mm=0.3, clear_prob=0.5, obstacle_probs=named,
            clearance_evidence=self._crop(),
        )

    def _push(self, args):
        if not self.wedged:
            self.cell.truths["s1"].obstacle = None
        out = self._locate(args)
        return dataclasses.replace(out, obstacles=("obstacle-s1",))


def run_borderline(cell):
    ground = Grounder(groundings(contact_classifier("geometric"), CachedClearance(Borderline())))
    return ReplanLoop(cell, ground, SENSED_BY, LoopConfig(), tested_by=TESTED_BY).run()


def test_an_undecided_clearance_is_tested_by_a_push_after_the_second_look():
    trace = run_borderline(PartlyCovered())
    assert actions(trace, "s1") == ["locate", "locate", "push", "mate", "insert", "unfasten", "deposit"]
    push = next(s for s in trace.steps if s.action == "(push obstacle-s1 s1)")
    assert "tests (obstructs obstacle-s1 s1)" in push.why.summary
    beliefs = {b.fact: b for b in push.state}
    assert not beliefs["(obstructs obstacle-s1 s1)"].known  # tested, never claimed
    assert not beliefs["(target-clear s1)"].known and not beliefs["(target-clear s1)"].value


def test_a_clearance_no_push_decides_is_handed_over_never_mated():
    trace = run_borderline(PartlyCovered(wedged=True))
    s1 = outcome(trace, "s1")
    assert s1.outcome is FastenerOutcome.HANDED_OVER and trace.removed == 0
    assert "mate" not in actions(trace, "s1")
    assert actions(trace, "s1")[:3] == ["locate", "locate", "push"]
    assert "tried" in s1.reason


def test_without_a_test_an_undecided_clearance_is_handed_over_after_the_second_look():
    ground = Grounder(groundings(contact_classifier("geometric"), CachedClearance(Borderline())))
    trace = ReplanLoop(PartlyCovered(), ground, SENSED_BY, LoopConfig()).run()
    assert actions(trace, "s1") == ["locate", "locate", "hand-over"]
    reason = outcome(trace, "s1").reason
    assert reason.startswith("(obstructs obstacle-s1 s1) true abstained at 0.60 by borderline v0, ")
    assert "(target-clear s1) false abstained at 0.60" in reason
    assert reason.endswith("after 2 looks in a row, and nothing to test it by acting")


class Unclear(Borderline):
    """A clearance grounding that leans clear but cannot decide any crop (P(clear) 0.9 < 0.965)."""

    name = "unclear"

    def clear_probability(self, evidence):
        return 0.9


class TouchedCell(ScriptedCell):
    """A one-screw cell whose insert also says where the socket's guarded descent came to rest.

    ``cable`` lies over the head, unnamed, and the camera cannot tell: the rim stops 9 mm over the
    top until a push moves it. The mate's check of what lies there is the touch's business here.
    """

    def __init__(self, cable: bool = False) -> None:
        rates = ScriptedRates(
            partial_clamp=0, lost_contact=0, obstacle=0, seized=0, stripped=0, unsure_probe=0
        )
        cell = ScriptedCell.random_pack(1, seed=1, rates=rates)
        super().__init__(cell.cell.truths, rates, 2)
        self.cable = cable

    def _locate(self, args):
        t = self.cell.truths["s1"]
        return self._update(
            "s1", pose=t.pose, pose_std_mm=0.3, clear_prob=0.5, clearance_evidence=clearance_crop(False)
        )

    def _mate(self, args):
        self.cell.committed = "s1"
        return self._update("s1", aim_error_mm=0.4)

    def _insert(self, args):
        from domain.evidence import ApproachEvidence

        if self.cable:
            felt = ApproachEvidence(0.009, 0.0003, 0.0064)
            out = self._update("s1", approach_evidence=felt, obstacle_probs={"obstacle-s1": 0.97})
            return dataclasses.replace(out, obstacles=("obstacle-s1",))
        out = super()._insert(args)
        return self._update("s1", approach_evidence=ApproachEvidence(-0.004, 0.0003, 0.0064))

    def _push(self, args):
        self.cable = False
        return self._update("s1", approach_evidence=None, obstacle_probs={"obstacle-s1": 0.03})


def run_touched(cell, touch=True):
    from predicates.cross_validation import TouchRule

    ground = Grounder(groundings(contact_classifier("geometric"), CachedClearance(Unclear()),
                                 TouchRule() if touch else None))
    return ReplanLoop(
        cell, ground, SENSED_BY, LoopConfig(), tested_by=ground.tested_by, tested_on=ground.tested_on
    ).run()


def test_an_image_that_cannot_decide_is_tested_by_the_touch_and_the_run_of_looks_lasts_through_mate():
    trace = run_touched(TouchedCell())
    assert actions(trace, "s1") == ["locate", "locate", "mate", "insert", "unfasten", "deposit"]
    insert = next(s for s in trace.steps if s.action == "(insert s1)")
    assert "tests (target-clear s1)" in insert.why.summary or "tests" in next(
        s for s in trace.steps if s.action == "(mate nut-runner s1)").why.summary
    after = {b.fact: b for b in trace.steps[actions(trace, "s1").index("unfasten")].state}
    assert after["(target-clear s1)"].known and after["(target-clear s1)"].source == "unclear v0 + touch v1"
    assert trace.removed == 1


def test_a_touch_on_something_over_the_head_withdraws_the_socket_and_pushes_it_off():
    trace = run_touched(TouchedCell(cable=True))
    assert actions(trace, "s1")[:5] == ["locate", "locate", "mate", "insert", "withdraw"]
    rest = actions(trace, "s1")[5:]
    assert "push" in rest and rest[-2:] == ["unfasten", "deposit"] and trace.removed == 1


def test_without_the_touch_an_image_that_cannot_decide_is_handed_over():
    trace = run_touched(TouchedCell(), touch=False)
    assert actions(trace, "s1") == ["locate", "locate", "hand-over"] and trace.removed == 0
