"""The run store against SQLite and PostgreSQL: each write is durable and runs are recoverable."""

from __future__ import annotations

import threading

import pytest
from alembic.autogenerate import compare_metadata
from alembic.migration import MigrationContext
from sqlalchemy import Engine, inspect

from api.storage.database import downgrade, upgrade
from api.storage.records import EventKind, RunQuery, RunStatus, StepCommit, StepRecord, TelemetryItem
from api.storage.run_store import RunStore
from api.storage.tables import Base
from domain.errors import RunEndedError


def step(index: int, action: str = "(locate s1)") -> StepCommit:
    return StepCommit(
        StepRecord(index, action, "succeeded", {"index": index, "action": action}),
        telemetry=(TelemetryItem(index, "camera", "image/png", b"\x89PNG..."),),
        events=((EventKind.STEP_FINISHED, {"index": index}),),
    )


def test_migrations_create_exactly_the_model_schema(engine: Engine) -> None:
    with engine.connect() as connection:
        diff = compare_metadata(MigrationContext.configure(connection), Base.metadata)
    assert diff == []


def test_migrations_downgrade_to_nothing_and_back(engine: Engine) -> None:
    downgrade(engine)
    assert set(inspect(engine).get_table_names()) <= {"alembic_version"}
    upgrade(engine)
    assert {"runs", "steps", "events", "telemetry"} <= set(inspect(engine).get_table_names())


def test_create_start_commit_finish(store: RunStore) -> None:
    store.create("r1", "pack4", "name: pack4", 7, "me")
    assert store.start("r1", "me")
    assert not store.start("r1", "me")  # no longer queued
    store.commit_step("r1", step(0))
    store.commit_step("r1", step(1, "(mate s1)"))
    assert store.finish("r1", RunStatus.SUCCEEDED, summary={"removed": 1})
    assert not store.finish("r1", RunStatus.FAILED)  # a finished run stays finished
    run = store.get("r1")
    assert run is not None
    assert (run.status, run.steps_done, run.summary) == (RunStatus.SUCCEEDED, 2, {"removed": 1})
    assert run.started_at is not None and run.finished_at is not None and run.finished_at.tzinfo is not None
    assert [s.action for s in store.steps("r1")] == ["(locate s1)", "(mate s1)"]
    kinds = [e.kind for e in store.events_after("r1", -1)]
    assert kinds == ["run-started", "step-finished", "step-finished", "run-finished"]
    assert [e.seq for e in store.events_after("r1", 1)] == [2, 3]
    assert store.scenario_text("r1") == "name: pack4"


def test_telemetry_is_stored_per_step(store: RunStore) -> None:
    store.create("r1", "pack4", "", 1, "me")
    store.start("r1", "me")
    store.commit_step("r1", step(0))
    item = store.telemetry("r1", 0, "camera")
    assert item is not None and item.content == b"\x89PNG..." and item.media_type == "image/png"
    assert store.telemetry("r1", 0, "nothing") is None
    assert [(t.step, t.name) for t in store.telemetry_index("r1")] == [(0, "camera")]


def test_cancel_queued_is_immediate_running_is_flagged(store: RunStore) -> None:
    store.create("q", "pack4", "", 1, "me")
    store.create("r", "pack4", "", 1, "me")
    store.start("r", "me")
    queued = store.request_cancel("q")
    running = store.request_cancel("r")
    assert queued is not None and queued.status is RunStatus.CANCELLED
    assert running is not None and running.status is RunStatus.RUNNING and running.cancel_requested
    assert store.cancel_requested("r") and not store.cancel_requested("q")
    assert store.request_cancel("missing") is None


def test_recover_marks_orphans_interrupted_and_keeps_steps(store: RunStore) -> None:
    store.create("dead", "pack4", "", 1, "gone")
    store.start("dead", "gone")
    store.commit_step("dead", step(0))
    store.create("alive", "pack4", "", 1, "here")
    assert store.recover(lambda run: run.owner == "gone") == ["dead"]
    dead = store.get("dead")
    assert dead is not None and dead.status is RunStatus.INTERRUPTED and "1 steps" in dead.reason
    assert len(store.steps("dead")) == 1
    alive = store.get("alive")
    assert alive is not None and alive.status is RunStatus.QUEUED
    assert store.count_active("here") == 1 and store.count_active("gone") == 0


def test_page_filters_and_orders_newest_first(store: RunStore) -> None:
    for i in range(5):
        store.create(f"r{i}", "pack4" if i % 2 else "pack16", "", i, "me")
    store.start("r3", "me")
    page = store.page(RunQuery(limit=2, offset=1))
    assert page.total == 5 and [r.id for r in page.items] == ["r3", "r2"]
    assert [r.id for r in store.page(RunQuery(scenario="pack4")).items] == ["r3", "r1"]
    assert [r.id for r in store.page(RunQuery(status=RunStatus.RUNNING)).items] == ["r3"]
    assert [r.id for r in store.page(RunQuery(seed=4)).items] == ["r4"]


def test_concurrent_event_writers_get_distinct_numbers(store: RunStore) -> None:
    store.create("r", "pack4", "", 1, "me")

    def write() -> None:
        for _ in range(10):
            store.append_event("r", EventKind.REPLAN, {"cause": "test"})

    threads = [threading.Thread(target=write) for _ in range(4)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    seqs = [e.seq for e in store.events_after("r", -1)]
    assert seqs == list(range(40))


def test_a_run_that_ended_takes_no_more_steps(store: RunStore) -> None:
    store.create("r", "pack4", "", 1, "me")
    store.start("r", "me")
    store.commit_step("r", step(0))
    store.finish("r", RunStatus.INTERRUPTED, "reaped")
    with pytest.raises(RunEndedError):
        store.commit_step("r", step(1))
    run = store.get("r")
    assert run is not None and run.steps_done == 1 and len(store.steps("r")) == 1
    assert store.telemetry("r", 1, "camera") is None
