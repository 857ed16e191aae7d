"""Campaign tasks: keyed by scenario content, seed and grounding; the scenario travels as JSON."""

from __future__ import annotations

from api.campaign.tasks import generated_scenarios, scenario_hash, seed_range, tasks_for
from sim.pack_generator import PackRecipe
from sim.scenario import load_scenario


def test_the_key_follows_content_seed_and_grounding() -> None:
    single = load_scenario("m10_single")
    (a, b), (c,) = tasks_for([single], [0, 1], "neural"), tasks_for([single], [0], "geometric")
    assert len({a.key, b.key, c.key}) == 3
    assert tasks_for([load_scenario("m10_single")], [0], "neural")[0].key == a.key  # same wherever built
    edited = single.model_copy(update={"description": "changed"})
    assert scenario_hash(edited) != scenario_hash(single)


def test_a_generated_pack_survives_the_trip_as_json() -> None:
    (pack,) = generated_scenarios(1, family_seed=3, recipe=PackRecipe(fasteners=(4, 6)))
    (task,) = tasks_for([pack], seed_range(1, first=5), "neural")
    assert (
        task.scenario().model_dump() == pack.model_dump()
        and task.seed == 5
        and task.fasteners == len(pack.fasteners)
    )
