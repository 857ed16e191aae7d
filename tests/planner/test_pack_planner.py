import pytest

from domain.state import Belief, Fact, State, state_from_facts
from domain.tool_rack import DEFAULT_TOOL
from planner.engines import validate
from planner.pack_planner import PackPlanner, signature_of
from planner.problem_builder import DomainModel, done_goal, initial_facts, pack_objects
from predicates.grounding import SENSED_BY, TESTED_BY, THRESHOLDS

TOOLS = ["(mounted nut-runner)", "(hand-empty)", "(tool-idle)"]


@pytest.fixture(scope="module")
def model():
    return DomainModel()


def pack(n, extra=()):
    kinds = {f"f{i}": ("nut" if i % 3 == 2 else "screw") for i in range(n)}
    facts = TOOLS + [f"(is-{k} {f})" for f, k in kinds.items()] + list(extra)
    facts += [f"(turns {DEFAULT_TOOL[k]} {f})" for f, k in kinds.items()]
    obstacles = sorted({Fact.parse(x).args[0] for x in extra if x.startswith("(obstructs")})
    return state_from_facts(kinds, facts, obstacles)


def names(plan):
    return [str(a) for a in plan]


def test_decomposed_plan_is_valid_and_as_short_as_fast_downward_whole_pack(model):
    state = pack(6, ["(obstructs o1 f1)", "(located f1)"])
    decomposed = PackPlanner(model, SENSED_BY, "pyperplan").plan(state)
    whole = PackPlanner(model, SENSED_BY, "fast-downward", monolithic=True).plan(state)
    problem = model.build(initial_facts(state, SENSED_BY), pack_objects(state), done_goal(state.fasteners))
    assert validate(problem, decomposed.plan) == ""
    assert len(decomposed.plan) <= len(whole.plan)
    assert "(push o1 f1)" in names(decomposed.plan)


def test_replanning_the_same_kind_of_state_hits_the_template_cache(model):
    planner = PackPlanner(model, SENSED_BY, "pyperplan")
    first = planner.plan(pack(9))
    again = planner.plan(pack(9))
    assert first.solver_calls >= 1
    assert again.solver_calls == 0 and again.cache_hits == 9
    assert names(first.plan) == names(again.plan)


def test_one_tool_change_per_tool_group(model):
    plan = PackPlanner(model, SENSED_BY).plan(pack(9)).plan
    assert [a.name for a in plan].count("change-tool") == 1


def test_fastener_the_tool_is_committed_to_comes_first(model):
    state = pack(3, ["(located f1)", "(target-clear f1)", "(aimed f1)", "(committed f1)"])
    state = State(state.fasteners, (), {f: b for f, b in state.beliefs.items() if f != Fact("tool-idle")})
    plan = PackPlanner(model, SENSED_BY).plan(state).plan
    assert names(plan)[:3] == ["(insert f1)", "(unfasten f1)", "(deposit f1)"]


def test_unknown_target_clear_plans_locate_again(model):
    base = pack(1, ["(located f0)"])
    beliefs = dict(base.beliefs)
    beliefs[Fact("target-clear", ("f0",))] = Belief(True, 0.6)
    state = State(base.fasteners, (), beliefs, THRESHOLDS)
    plan = PackPlanner(model, SENSED_BY).plan(state).plan
    assert names(plan)[0] == "(locate f0)"


def test_unknown_contact_state_plans_the_probe(model):
    base = pack(1, ["(located f0)", "(target-clear f0)", "(aimed f0)", "(committed f0)", "(engaged f0)"])
    beliefs = {f: b for f, b in base.beliefs.items() if f != Fact("tool-idle")}
    beliefs[Fact("part-clamped", ("f0",))] = Belief(True, 0.55)
    plan = PackPlanner(model, SENSED_BY).plan(State(base.fasteners, (), beliefs, THRESHOLDS)).plan
    assert names(plan)[0] == "(probe f0)"


def test_part_clamped_plans_fumble_and_lost_plans_search_then_reinsert(model):
    common = ["(located f0)", "(target-clear f0)", "(aimed f0)", "(committed f0)", "(engaged f0)"]
    for fact, expected in (
        ("(part-clamped f0)", ["(fumble f0)"]),
        ("(lost f0)", ["(search f0)", "(re-insert f0)"]),
    ):
        base = pack(1, [*common, fact])
        state = State(base.fasteners, (), {f: b for f, b in base.beliefs.items() if f != Fact("tool-idle")})
        plan = names(PackPlanner(model, SENSED_BY).plan(state).plan)
        assert plan[: len(expected)] == expected


def test_needs_person_plans_retract_and_hand_over(model):
    base = pack(1, ["(located f0)", "(aimed f0)", "(committed f0)", "(needs-person f0)"])
    state = State(base.fasteners, (), {f: b for f, b in base.beliefs.items() if f != Fact("tool-idle")})
    assert names(PackPlanner(model, SENSED_BY).plan(state).plan) == ["(retract f0)", "(hand-over f0)"]


def test_unreachable_fastener_is_reported_not_planned(model):
    # a nut with the gripper unavailable: the tool is busy holding another fastener forever
    state = state_from_facts({"f0": "screw"}, ["(is-screw f0)", "(turns nut-runner f0)", "(mounted gripper)"])
    result = PackPlanner(model, SENSED_BY).plan(state)
    assert not result.solved and "f0" in result.unsolvable


def test_signature_renames_fastener_and_obstacles():
    facts = frozenset({Fact("obstructs", ("cable", "s9")), Fact("located", ("s9",)), Fact("tool-idle")})
    (kind, sig), back = signature_of(facts, "s9")
    assert Fact("obstructs", ("o1", "f")) in sig and Fact("tool-idle") in sig
    assert back == {"f": "s9", "o1": "cable"}


def test_a_timed_out_template_is_not_cached(model):
    planner = PackPlanner(model, SENSED_BY, "pyperplan", time_limit=1e-4)
    first = planner.plan(pack(1))
    assert not first.solved and "time limit" in first.unsolvable["f0"]
    assert planner.templates == {}


@pytest.mark.parametrize("seed", [3, 11])
def test_incremental_composition_matches_the_whole_state_check(model, seed):
    """At every replan of a scripted rollout the memoised plan is a fresh planner's plan, and the
    STRIPS model accepts it on the whole grounded state (applicable at every step, goal reached)."""
    from planner.replan_loop import LoopConfig, ReplanLoop
    from predicates.grounding import ground
    from sim.doubles.scripted_cell import ScriptedCell

    states = []

    def recording(obs):
        states.append(ground(obs))
        return states[-1]

    loop = ReplanLoop(ScriptedCell.random_pack(12, seed), recording, SENSED_BY, LoopConfig(seed=seed), model)
    loop.run()
    warm = loop.planner
    assert len(states) > 30
    for state in states:
        again = warm.plan(state)
        fresh = PackPlanner(model, SENSED_BY, templates=warm.templates).plan(state)
        assert names(again.plan) == names(fresh.plan) and again.unsolvable == fresh.unsolvable
        goal = [Fact("done", (f,)) for f in state.fasteners if f not in again.unsolvable]
        model.strips.check(initial_facts(state, SENSED_BY), again.plan, goal)


def test_one_pass_partition_of_the_beliefs_matches_the_per_fact_tests():
    beliefs = {
        Fact("located", ("s1",)): Belief(True, 0.9),
        Fact("located", ("s2",)): Belief(True, 0.6),
        Fact("target-clear", ("s1",)): Belief(False, 0.9),
        Fact("target-clear", ("s2",)): Belief(True, 0.97),
        Fact("clamped", ("s1",)): Belief(False, 0.7),
    }
    state = State({"s1": "screw", "s2": "screw"}, (), beliefs, {"target-clear": 0.99}, {"target-clear": 0.8})
    true, unknown = state.known_and_unknown()
    assert true == state.true_facts() == {Fact("located", ("s1",))}
    assert unknown == state.unknown_facts() == {
        Fact("located", ("s2",)), Fact("target-clear", ("s2",)), Fact("clamped", ("s1",))
    }


def undecided_clearance():
    """f0 located, its clearance and the obstruction of o1 abstained (0.6 either way)."""
    state = pack(1, ["(located f0)"])
    beliefs = dict(state.beliefs)
    beliefs[Fact("target-clear", ("f0",))] = Belief(False, 0.6, "net v1")
    beliefs[Fact("obstructs", ("o1", "f0"))] = Belief(True, 0.6, "net v1")
    return State(state.fasteners, ("o1",), beliefs, THRESHOLDS)


def test_an_unknown_clearance_is_sensed_by_locate_until_its_looks_are_exhausted(model):
    state, located = undecided_clearance(), Fact("located", ("f0",))
    planner = PackPlanner(model, SENSED_BY, "pyperplan", tested_by=TESTED_BY)
    assert located not in planner.initial_facts(state)
    assert names(planner.plan(state).plan)[0] == "(locate f0)"
    facts = planner.initial_facts(state, exhausted={located})
    assert located in facts and Fact("obstructs", ("o1", "f0")) in facts  # assumed: push tests it
    assert Fact("target-clear", ("f0",)) not in facts  # never assumed clear
    plan = names(planner.plan(state, exhausted={located}).plan)
    assert plan[:2] == ["(push o1 f0)", "(mate nut-runner f0)"]


def test_an_exhausted_look_without_a_test_leaves_no_plan(model):
    state, located = undecided_clearance(), Fact("located", ("f0",))
    planner = PackPlanner(model, SENSED_BY, "pyperplan")
    assert located in planner.initial_facts(state, exhausted={located})
    assert planner.plan(state, exhausted={located}).unsolvable.keys() == {"f0"}


def test_tested_predicates_are_preconditions_of_their_test(model):
    for predicate, action in TESTED_BY.items():
        schema = next(a for a in model.base.actions if a.name == action)
        assert predicate in str(schema.preconditions)
