"""The PDDL domain is the source of truth: registries must match it both ways."""

import pytest
from unified_planning.io import PDDLReader

import domain
from domain.errors import UnknownNameError, lookup
from predicates.grounding import GROUNDINGS
from sim.doubles.scripted_cell import ScriptedCell

REQUIRED_ACTIONS = {"explore", "grasp", "insert", "fumble", "search", "re-insert", "push", "unfasten"}


@pytest.fixture(scope="module")
def parsed():
    return PDDLReader().parse_problem_string(domain.domain_text())


def test_domain_has_the_required_primitives(parsed):
    names = {a.name for a in parsed.actions}
    assert REQUIRED_ACTIONS <= names
    assert {"locate", "mate", "change-tool", "hand-over", "deposit"} <= names


def test_every_predicate_has_a_grounding_and_nothing_else(parsed):
    assert set(GROUNDINGS) == {f.name for f in parsed.fluents}


def test_scripted_cell_covers_every_action_and_nothing_else(parsed):
    assert set(ScriptedCell.random_pack(1).action_names()) == {a.name for a in parsed.actions}


def test_every_predicate_is_documented_in_the_domain_file():
    lines = domain.domain_text().splitlines()
    for name in GROUNDINGS:
        index = next(
            i
            for i, line in enumerate(lines)
            if line.strip().startswith(f"({name} ") or line.strip() in (f"({name})", f"({name}))")
        )
        assert lines[index - 1].strip().startswith(";"), f"predicate {name} has no comment"


def test_domain_uses_only_strips_typing_negative_preconditions():
    text = domain.domain_text()
    assert "(:requirements :strips :typing :negative-preconditions)" in text


def test_unknown_name_suggests_the_closest():
    with pytest.raises(UnknownNameError) as info:
        lookup(GROUNDINGS, "locatd", "predicate")
    assert "did you mean 'located'" in str(info.value)


def test_robot_primitive_registry_matches_the_domain_both_ways(parsed):
    from primitives.robot_executor import PRIMITIVES

    actions = {a.name for a in parsed.actions}
    assert set(PRIMITIVES) == actions, (
        f"missing primitives: {sorted(actions - set(PRIMITIVES))}, "
        f"not in the domain: {sorted(set(PRIMITIVES) - actions)}"
    )


def test_a_registry_that_misses_or_adds_a_name_is_refused_with_both_lists():
    from domain.errors import RegistryMismatchError, check_registry

    check_registry("grounding", ["a", "b"], ["b", "a"])
    with pytest.raises(RegistryMismatchError) as info:
        check_registry("primitive", ["insert", "wiggle"], ["insert", "fumble"])
    assert (info.value.missing, info.value.extra) == (("fumble",), ("wiggle",))
    assert "fumble" in str(info.value) and "wiggle" in str(info.value)


def test_the_loop_refuses_an_executor_that_does_not_cover_the_domain():
    from domain.errors import RegistryMismatchError
    from planner.replan_loop import ReplanLoop
    from predicates.grounding import SENSED_BY, ground

    class HalfCell:
        def __init__(self) -> None:
            self.inner = ScriptedCell.random_pack(1)

        def action_names(self):
            return self.inner.action_names() - {"fumble"}

        def initial_observation(self):
            return self.inner.initial_observation()

        def execute(self, action, args, observation):
            return self.inner.execute(action, args, observation)

        def time(self):
            return self.inner.time()

    with pytest.raises(RegistryMismatchError, match="fumble"):
        ReplanLoop(HalfCell(), ground, SENSED_BY)
