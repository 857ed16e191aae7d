"""The campaign store on SQLite and PostgreSQL: a task per transaction, done keys, failures retried."""

from __future__ import annotations

import pytest
from campaign_fakes import fact, library_tasks, result
from sqlalchemy import Engine

from api.campaign.results_store import DONE, FAILED, CampaignStore, open_store
from domain.errors import CampaignError


@pytest.fixture
def campaign_store(engine: Engine) -> CampaignStore:
    return CampaignStore(engine)


def test_saved_task_is_done_with_its_fasteners(campaign_store: CampaignStore) -> None:
    single, seized = library_tasks("m10_single", "m10_seized")
    campaign_store.save("c", single, result(single, fact()))
    campaign_store.save(
        "c",
        seized,
        result(seized, fact(outcome="handed-over", fault="seized", in_bin=False, reason="seized: x")),
    )
    assert campaign_store.done_keys([single.key, seized.key, "other"]) == {single.key, seized.key}
    rows = campaign_store.rows()
    assert {(t.scenario, t.status, t.fasteners) for t in rows.tasks} == {
        ("m10_single", DONE, 1),
        ("m10_seized", DONE, 1),
    }
    by_fault = {f.true_fault: f for f in rows.fasteners}
    assert by_fault["seized"].outcome == "handed-over" and not by_fault["seized"].in_bin
    assert by_fault["none"].outcome == "removed" and by_fault["none"].in_bin


def test_failure_is_not_done_and_a_later_result_replaces_it(campaign_store: CampaignStore) -> None:
    (task,) = library_tasks("m10_single")
    campaign_store.save_failure("c", task, "worker died")
    assert campaign_store.done_keys([task.key]) == set()
    assert [t.status for t in campaign_store.rows().tasks] == [FAILED]
    campaign_store.save("c", task, result(task, fact("s1"), fact("s2")))
    campaign_store.save("c", task, result(task, fact("s1")))  # saved again: replaced, not doubled
    rows = campaign_store.rows([task.key])
    assert [t.status for t in rows.tasks] == [DONE]
    assert [f.fastener_id for f in rows.fasteners] == ["s1"]


def test_rows_keep_to_the_keys_asked_for(campaign_store: CampaignStore) -> None:
    first, second = library_tasks("m10_single", seeds=2)
    for task in (first, second):
        campaign_store.save("c", task, result(task))
    assert [t.seed for t in campaign_store.rows([second.key]).tasks] == [1]


@pytest.mark.parametrize("url", ["not a url", "nosuchdialect://x/y"])
def test_a_bad_url_is_a_campaign_error(url: str) -> None:
    with pytest.raises(CampaignError, match="not a database URL"):
        open_store(url)


def test_an_unreachable_database_is_a_campaign_error() -> None:
    with pytest.raises(CampaignError, match="cannot open the store"):
        open_store("postgresql+psycopg://nobody@127.0.0.1:1/none?connect_timeout=2")


def test_perception_figures_are_kept_per_task_and_summed(campaign_store: CampaignStore) -> None:
    import dataclasses

    from api.campaign.fastener_facts import Perception
    from api.campaign.summary import summarise

    single, seized = library_tasks("m10_single", "m10_seized")
    seen = Perception(misjudgments=1, truth_misjudgments=4, disagreements=2, sensing_actions=3)
    campaign_store.save("c", single, dataclasses.replace(result(single, fact()), perception=seen))
    missed = fact(outcome="handed-over", in_bin=False, reason="locate tried 4 times")
    campaign_store.save("c", seized, result(seized, missed))
    rows = campaign_store.rows()
    assert {t.scenario: t.perception for t in rows.tasks}["m10_single"] == seen
    assert {f.task_key for f in rows.fasteners} == {single.key, seized.key}
    headline = summarise(rows).headline
    assert (headline.packs, headline.packs_done) == (2, 1)  # the sound screw handed over spoils its pack
    assert headline.per_pack(headline.truth_misjudgments) == 2.0 and headline.sensing_per_fastener == 1.5
    assert dict(headline.rows())["packs done (every sound fastener removed, none falsely)"] == "50.0 % (1/2)"
