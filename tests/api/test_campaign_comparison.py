"""Before and after a learning round: tasks keyed by the weights they ran with, paired by pack and seed."""

from __future__ import annotations

import dataclasses
from pathlib import Path

import pytest
from campaign_fakes import fact, library_tasks, result
from sqlalchemy import Engine, text

from api.campaign.comparison import compare
from api.campaign.fastener_facts import FastenerFact, Perception, TaskResult
from api.campaign.results_store import CampaignStore
from api.campaign.task_run import check_models
from api.campaign.tasks import CampaignTask, task_key, tasks_for
from api.run_header import models_fingerprint
from api.storage.database import make_engine, upgrade
from domain.errors import CampaignError, UnknownNameError
from sim.scenario import load_scenario

OLD = "contact-state=aaaaaaaaaaaaaaaa,target-clear=cccccccccccccccc"
NEW = "contact-state=bbbbbbbbbbbbbbbb,target-clear=cccccccccccccccc"


def with_models(task: CampaignTask, models: str) -> CampaignTask:
    return dataclasses.replace(task, models=models)


def test_a_neural_task_names_the_promoted_weights_and_rules_keep_their_old_key() -> None:
    single = load_scenario("m10_single")
    (neural,), (rules,) = tasks_for([single], [0], "neural"), tasks_for([single], [0], "geometric")
    assert neural.models == models_fingerprint("neural")
    assert {pair.partition("=")[0] for pair in neural.models.split(",")} >= {"contact-state", "target-clear"}
    assert rules.models == "" and rules.key == task_key(rules.scenario_hash, 0, "geometric")
    assert with_models(neural, NEW).key != with_models(neural, OLD).key


def test_the_same_pack_and_seed_with_other_weights_is_another_stored_task(engine: Engine) -> None:
    (task,) = library_tasks("m10_single", grounding="neural")
    store = CampaignStore(engine)
    before, after = with_models(task, OLD), with_models(task, NEW)
    store.save("before", before, result(before, fact(outcome="handed-over", in_bin=False, reason="x")))
    store.save("after", after, result(after, fact()))
    assert store.done_keys([before.key, after.key]) == {before.key, after.key}
    assert {t.models for t in store.rows().tasks} == {OLD, NEW}
    assert store.campaign_names() == ["after", "before"]


def perceived(task: CampaignTask, misjudged: int, *facts: FastenerFact) -> TaskResult:
    out = result(task, *facts)
    return dataclasses.replace(out, perception=Perception(misjudged, misjudged, 0, 2 * len(facts)))


def test_the_comparison_pairs_runs_by_pack_seed_and_grounding_and_names_the_rest(engine: Engine) -> None:
    single, seized, pack4 = library_tasks("m10_single", "m10_seized", "pack4", grounding="neural")
    store = CampaignStore(engine)
    for task, facts, misjudged in (
        (single, [fact(outcome="handed-over", in_bin=False, reason="insert tried 4 times")], 3),
        (seized, [fact(fault="seized", outcome="handed-over", in_bin=False, reason="seized")], 3),
        (pack4, [fact()], 0),  # only before: left out of both columns
    ):
        before = with_models(task, OLD)
        store.save("before", before, perceived(before, misjudged, *facts))
    afters = [with_models(t, NEW) for t in (single, seized)]
    seized_again = fact(fault="seized", outcome="handed-over", in_bin=False, reason="seized")
    store.save("after", afters[0], perceived(afters[0], 1, fact()))
    store.save("after", afters[1], perceived(afters[1], 0, seized_again))

    versus = compare(store, "before", [t.key for t in afters], "after")

    rows = {label: (b, a, change) for label, b, a, change in versus.rows()}
    assert versus.pairs == 2 and versus.same_runs == 0
    assert rows["packs done (task success)"] == ("50.0 % (1/2)", "100.0 % (2/2)", "+50.0 points")
    assert rows["sound-and-reachable removed"][2] == "+100.0 points"
    assert rows["perception misjudgments per pack (next step's evidence)"] == ("3.00", "0.50", "÷6.0")
    assert rows["FALSE REMOVALS"] == ("0", "0", "same")
    assert versus.only_before == ("pack4 seed 0 (neural)",)
    assert versus.models_changed == ("contact-state: aaaaaaaa → bbbbbbbb",)
    assert any("only before" in note and "pack4" in note for note in versus.notes())


def test_a_round_that_promoted_nothing_is_said_to_be_no_new_measurement(engine: Engine) -> None:
    (task,) = library_tasks("m10_single", grounding="neural")
    store = CampaignStore(engine)
    store.save("before", task, result(task, fact()))
    versus = compare(store, "before", [task.key], "after")  # a rerun skipped the task: the same row
    assert versus.same_runs == versus.pairs == 1
    assert "not a new measurement" in versus.notes()[0]
    assert all(change in ("", "same") for *_, change in versus.rows())


def test_an_unknown_baseline_names_the_campaigns_the_store_holds(engine: Engine) -> None:
    (task,) = library_tasks("m10_single")
    store = CampaignStore(engine)
    store.save("drift-before", task, result(task, fact()))
    with pytest.raises(UnknownNameError, match="drift-before"):
        compare(store, "drift-befor", [task.key], "after")


def test_a_worker_with_other_weights_refuses_the_task() -> None:
    (task,) = tasks_for([load_scenario("m10_single")], [0], "neural")
    check_models(task)  # this checkout's weights: fine
    with pytest.raises(CampaignError, match="contact-state=aaaaaaaaaaaaaaaa"):
        check_models(with_models(task, OLD))


def test_tasks_stored_before_the_models_column_keep_their_rows(tmp_path: Path) -> None:
    engine = make_engine(f"sqlite:///{tmp_path}/old.db")
    upgrade(engine, "0003")
    with engine.begin() as db:
        db.execute(text(
            "INSERT INTO campaign_tasks (key, campaign, scenario, scenario_hash, seed, grounding, status,"
            " run_status, message, worker, steps, replans, fasteners, sim_seconds, wall_seconds,"
            " started_at, finished_at) VALUES ('k', 'c', 'm10_single', 'h', 0, 'neural', 'done',"
            " 'completed', '', 'w', 1, 0, 1, 1.0, 1.0, '2026-12-24 00:00:00', '2026-12-24 00:00:00')"
        ))
    upgrade(engine)
    (row,) = CampaignStore(engine).rows().tasks
    assert (row.key, row.models) == ("k", "")
    engine.dispose()


def test_two_groundings_of_the_same_packs_pair_by_pack_and_seed(engine: Engine) -> None:
    (solo,), (checked,) = (library_tasks("m10_single", grounding=g) for g in ("neural-solo", "neural"))
    store = CampaignStore(engine)
    store.save("solo", solo, perceived(solo, 3, fact(outcome="handed-over", in_bin=False, reason="x")))
    store.save("checked", checked, perceived(checked, 1, fact()))
    versus = compare(store, "solo", [checked.key], "checked")
    assert versus.pairs == 1 and versus.same_runs == 0 and not versus.only_before
    assert "groundings: neural-solo before, neural after" in versus.notes()
    rows = {label: change for label, _, _, change in versus.rows()}
    assert rows["perception misjudgments per pack (next step's evidence)"] == "÷3.0"


def test_a_side_with_two_groundings_of_one_pack_pairs_by_grounding_too(engine: Engine) -> None:
    (solo,), (checked,) = (library_tasks("m10_single", grounding=g) for g in ("neural-solo", "neural"))
    store = CampaignStore(engine)
    for task in (solo, checked):
        store.save("before", task, result(task, fact()))
    after = with_models(checked, NEW)
    store.save("after", after, result(after, fact()))
    versus = compare(store, "before", [after.key], "after")
    assert versus.pairs == 1 and versus.only_before == ("m10_single seed 0 (neural-solo)",)
