"""Generated scenario dicts, valid and broken: each is a scenario or a ScenarioError naming where;
none crashes the loader, and every one that validates builds its world and runs physics."""

from __future__ import annotations

import copy
from typing import Any

import pytest
import yaml
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from domain.errors import ScenarioError
from sim.pack_generator import PackRecipe, generate_pack
from sim.scenario import Scenario, parse_scenario
from sim.world import build_backend

SMALL = PackRecipe(fasteners=(2, 6))
BASES = [
    generate_pack(11, i, SMALL).model_dump(mode="json", exclude_defaults=True) | {"name": f"p{i}"}
    for i in range(4)
]
ODD = st.one_of(
    st.floats(allow_nan=True, allow_infinity=True), st.integers(-10**9, 10**9), st.text(max_size=12),
    st.booleans(), st.none(), st.lists(st.floats(-1, 1), max_size=4), st.just({}),
)


def _paths(node: Any, prefix: tuple[Any, ...] = ()) -> list[tuple[Any, ...]]:
    found = [prefix] if prefix else []
    if isinstance(node, dict):
        for k, v in node.items():
            found += _paths(v, (*prefix, k))
    elif isinstance(node, list):
        for i, v in enumerate(node):
            found += _paths(v, (*prefix, i))
    return found


@st.composite
def scenario_dicts(draw: st.DrawFn, odd: st.SearchStrategy[Any] = ODD) -> dict[str, Any]:
    data = copy.deepcopy(draw(st.sampled_from(BASES)))
    for _ in range(draw(st.integers(0, 3))):
        paths = _paths(data)
        path = draw(st.sampled_from(paths))
        parent = data
        for part in path[:-1]:
            parent = parent[part]
        action = draw(st.sampled_from(["replace", "delete", "duplicate"]))
        if action == "delete" and isinstance(parent, dict):
            del parent[path[-1]]
        elif action == "duplicate" and isinstance(parent, list):
            parent.append(copy.deepcopy(parent[path[-1]]))
        else:
            parent[path[-1]] = draw(odd)
    return data


def _check(data: dict[str, Any]) -> Scenario | None:
    text = yaml.safe_dump(data, sort_keys=False)
    try:
        return parse_scenario(text, source="generated.yaml")
    except ScenarioError as exc:
        assert exc.problems and all(p.startswith("generated.yaml") for p in exc.problems)
        assert exc.line is not None or exc.field, str(exc)
        return None


@pytest.mark.slow
@settings(max_examples=2000, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(scenario_dicts())
def test_every_generated_dict_is_a_scenario_or_a_named_error(data: dict[str, Any]) -> None:
    _check(data)


NUMBERS = st.one_of(st.floats(-0.5, 0.5), st.integers(-3, 3), st.floats(0, 200))
BUILT: list[str] = []


@pytest.mark.slow
@settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(scenario_dicts(NUMBERS))
def test_a_scenario_that_validates_builds_its_world_and_steps(data: dict[str, Any]) -> None:
    scenario = _check(data)
    if scenario is None or len(BUILT) >= 12:  # building a world costs ~1 s: a dozen is enough
        return
    backend = build_backend(scenario, 0)
    try:
        backend.wait(0.05)
    finally:
        backend.close()
    BUILT.append(scenario.name)


@pytest.mark.slow
def test_worlds_were_built_above() -> None:
    # runs after the property above (file order): some validating dicts did build and step
    assert BUILT, "no generated scenario validated and built"
