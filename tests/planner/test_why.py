from api.run_program import run_scenario, scripted_cell
from planner.trace import Trace
from sim.scenario import load_scenario


def _trace() -> Trace:
    return run_scenario(load_scenario("pack4"), factory=scripted_cell).trace


TRACE = _trace()


def step(action: str):
    return next(s for s in TRACE.steps if s.action == action)


def test_an_action_serves_its_goal_through_the_later_actions_of_the_plan():
    locate = step("(locate s1)")
    assert locate.why.chain[0] == "(locate s1)" and locate.why.chain[-1] == "(deposit s1)"
    assert "(unfasten s1)" in locate.why.chain
    assert locate.why.serves == ["(done s1)"]
    assert "through (" in locate.why.summary


def test_preconditions_name_the_step_that_achieved_them_and_what_was_sensed():
    unfasten = step("(unfasten s1)")
    secured_by = unfasten.why.achieved_by["(secured s1)"]
    assert TRACE.steps[secured_by].action in ("(insert s1)", "(probe s1)", "(fumble s1)", "(re-insert s1)")
    assert any(s.startswith("(secured s1) true known") and "contact-net" in s for s in unfasten.why.sensed)


def test_a_sensing_action_says_which_unknown_fact_it_is_for():
    locate = step("(locate s1)")
    assert locate.why.needed and locate.why.needed[0].startswith("(target-clear s1)")


def test_the_fastener_order_is_explained():
    assert "busy with s1" in step("(unfasten s1)").why.order
    first = step("(locate s1)").why.order
    assert "mounted nut-runner" in first
    nut = next(s for s in TRACE.steps if s.fastener and s.fastener.startswith("n") and s.action)
    assert nut.why.order  # a nut comes after the screws: its tool is not mounted yet, or now it is


def _step(index, beliefs, expected=()):
    from planner.trace import EffectCheck, FactBelief, TraceStep

    state = [FactBelief(fact=f, value=v, confidence=0.97, known=k, source=src) for f, v, k, src in beliefs]
    checks = [EffectCheck(fact=f, expected=True, observed=True, confidence=1.0) for f in expected]
    return TraceStep(index=index, sim_time=0.0, state=state, plan=[], plan_changed=False, action="(a s1)",
                     expected=checks)


def test_a_grounded_fact_the_next_step_contradicts_is_a_misjudgment():
    from planner.replan_loop import misjudgments

    clamped = ("(clamped s1)", True, True, "contact-net v1")
    wrong = [_step(0, [clamped]), _step(1, [("(clamped s1)", False, True, "contact-net v1")])]
    assert misjudgments(wrong) == [(0, "(clamped s1)")]
    gone = [_step(0, [clamped]), _step(1, [])]  # no longer grounded: known false
    assert misjudgments(gone) == [(0, "(clamped s1)")]
    meant = [_step(0, [clamped], expected=["(clamped s1)"]), _step(1, [])]  # the action changed it
    unsure = [_step(0, [clamped]), _step(1, [("(clamped s1)", False, False, "contact-net v1")])]
    plain = [_step(0, [("(located s1)", True, True, "")]), _step(1, [])]  # a plain reading, no grounding
    assert misjudgments(meant) == misjudgments(unsure) == misjudgments(plain) == []
    assert TRACE.misjudgments == len(misjudgments(TRACE.steps))


def test_a_fact_held_in_disagreement_or_changed_by_a_look_is_a_misjudgment_too():
    from planner.replan_loop import disagreements, misjudgments
    from planner.trace import FactBelief

    clear = ("(target-clear s1)", True, True, "target-clear v2")
    held = _step(1, [])
    held = held.model_copy(update={"state": [FactBelief(
        fact="(target-clear s1)", value=False, confidence=0.5, known=False,
        source="target-clear v2 + touch v1",
        disagreement="image says clear at 0.99 (target-clear v2), touch says obstructed at 0.99 (touch v1)",
    )]})
    assert misjudgments([_step(0, [clear]), held]) == [(0, "(target-clear s1)")]
    began = [(1, "(target-clear s1)", held.state[0].disagreement)]
    assert disagreements([_step(0, [clear]), held, held]) == began
    looked = _step(0, [clear], expected=["(target-clear s1)"]).model_copy(update={"action": "(locate s1)"})
    # a look's effect is what it finds out, not a change it makes
    assert misjudgments([looked, _step(1, [])]) == [(0, "(target-clear s1)")]
    done = _step(1, [("(done s1)", True, True, ""), ("(removed s1)", True, True, "")])
    assert misjudgments([_step(0, [("(clamped s1)", True, True, "contact-net v1")]), done]) == []


def test_a_thread_verdict_the_travel_overruled_counts_as_a_disagreement():
    from planner.replan_loop import disagreements

    reason = (
        "free after 8.0 rev (thread-state p=1.00 at 4.04 s; travel overruled thread-state stripped p=1.00 "
        "0.01–0.77 s, last: the rim rose 1.49 mm a turn while pressed (pitch 1.50 mm))"
    )
    turned = _step(2, []).model_copy(
        update={"action": "(unfasten s1)", "fastener": "s1", "outcome_reason": reason}
    )
    plain = turned.model_copy(update={"index": 3, "outcome_reason": "free after 8.0 rev (rule)"})
    # a hand-over repeats the fault's reason: the same disagreement, not another
    handed = turned.model_copy(update={"index": 4, "action": "(hand-over s1)"})
    said = reason[reason.index("travel") :]
    assert disagreements([_step(0, []), turned, plain, handed]) == [(2, "(unfastened s1)", said)]
