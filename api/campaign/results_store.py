"""The campaign store: a row per task and per fastener, each task written in one transaction.

A task is written the moment its result arrives, so a worker or driver that dies loses no finished
task, and a rerun asks :meth:`CampaignStore.done_keys` what to skip. The tables are the service
store's (``api/storage/tables.py``, migrated by alembic); SQLite by default, PostgreSQL by URL.
"""

from __future__ import annotations

from collections.abc import Collection
from dataclasses import dataclass
from datetime import UTC, datetime

from sqlalchemy import Engine, delete, select
from sqlalchemy.engine import make_url
from sqlalchemy.exc import ArgumentError, NoSuchModuleError, SQLAlchemyError
from sqlalchemy.orm import Session, sessionmaker

from api.campaign.fastener_facts import FastenerFact, Perception, TaskResult
from api.campaign.tasks import CampaignTask
from api.storage.database import make_engine, upgrade
from api.storage.records import utc
from api.storage.tables import CampaignFastenerRow, CampaignTaskRow
from domain.errors import CampaignError

DONE = "done"  # the run ended with a trace (completed, step limit, …): a rerun skips it
FAILED = "failed"  # the task raised or its worker died: a rerun tries it again
_CHUNK = 500  # keys per IN (…) query, well under SQLite's bound-parameter limit


@dataclass(frozen=True)
class TaskRecord:
    """A stored task, as the report reads it."""

    key: str
    scenario: str
    seed: int
    grounding: str
    status: str
    run_status: str
    worker: str
    fasteners: int
    wall_seconds: float
    sim_seconds: float
    started_at: datetime
    finished_at: datetime
    perception: Perception = Perception()
    campaign: str = ""
    scenario_hash: str = ""
    models: str = ""  # the weights the grounding decided with (api/run_header.py models_fingerprint)

    @property
    def pairing(self) -> tuple[str, int, str]:
        """Return what a before/after comparison pairs runs by: the same pack, seed and grounding."""
        return self.scenario_hash, self.seed, self.grounding


@dataclass(frozen=True)
class CampaignRows:
    """The stored tasks and fastener facts of a campaign."""

    tasks: tuple[TaskRecord, ...]
    fasteners: tuple[FastenerFact, ...]


class CampaignStore:
    """Campaign tasks and fasteners over one SQLAlchemy engine."""

    def __init__(self, engine: Engine) -> None:
        self.engine = engine
        self._session = sessionmaker(engine, expire_on_commit=False)

    def done_keys(self, keys: Collection[str]) -> set[str]:
        """Return those of ``keys`` whose task is stored as done."""
        wanted, found = list(keys), set[str]()
        with self._session() as session:
            for at in range(0, len(wanted), _CHUNK):
                chunk = wanted[at : at + _CHUNK]
                query = select(CampaignTaskRow.key).where(
                    CampaignTaskRow.key.in_(chunk), CampaignTaskRow.status == DONE
                )
                found.update(session.scalars(query))
        return found

    def save(self, campaign: str, task: CampaignTask, result: TaskResult) -> None:
        """Store a finished task and its fasteners in one transaction (replacing an earlier try)."""
        finished = datetime.now(UTC)
        row = _task_row(campaign, task, DONE, result.worker, finished)
        row.run_status, row.message = result.run_status, result.message[:2000]
        row.steps, row.replans, row.fasteners = result.steps, result.replans, len(result.facts)
        row.sim_seconds, row.wall_seconds = result.sim_seconds, result.wall_seconds
        row.started_at = datetime.fromtimestamp(result.started_at, UTC)
        seen = result.perception
        row.misjudgments, row.truth_misjudgments = seen.misjudgments, seen.truth_misjudgments
        row.disagreements, row.sensing_actions = seen.disagreements, seen.sensing_actions
        with self._session.begin() as session:
            _forget(session, task.key)
            session.add(row)
            session.flush()  # the task row before its fasteners (foreign key)
            session.add_all(_fastener_row(task.key, fact) for fact in result.facts)

    def save_failure(self, campaign: str, task: CampaignTask, message: str, worker: str = "") -> None:
        """Store that a task failed (raised, or its worker died); a rerun tries it again."""
        row = _task_row(campaign, task, FAILED, worker, datetime.now(UTC))
        row.message = message[:2000]
        with self._session.begin() as session:
            _forget(session, task.key)
            session.add(row)

    def campaign_names(self) -> list[str]:
        """Return the campaign labels the store holds tasks under."""
        with self._session() as session:
            return sorted(set(session.scalars(select(CampaignTaskRow.campaign))))

    def campaign_keys(self, campaign: str) -> list[str]:
        """Return the keys of the tasks stored under the campaign label ``campaign``."""
        with self._session() as session:
            query = select(CampaignTaskRow.key).where(CampaignTaskRow.campaign == campaign[:100])
            return sorted(session.scalars(query))

    def rows(self, keys: Collection[str] | None = None) -> CampaignRows:
        """Return the stored tasks (of ``keys``, default all) and the fasteners of the done ones."""
        wanted = None if keys is None else set(keys)
        with self._session() as session:
            tasks = [
                _task_record(r)
                for r in session.scalars(select(CampaignTaskRow).order_by(CampaignTaskRow.key))
                if wanted is None or r.key in wanted
            ]
            done = {t.key for t in tasks if t.status == DONE}
            query = select(CampaignFastenerRow).order_by(
                CampaignFastenerRow.task_key, CampaignFastenerRow.fastener_id
            )
            facts = [_fact(r) for r in session.scalars(query) if r.task_key in done]
        return CampaignRows(tuple(tasks), tuple(facts))


def open_store(url: str) -> CampaignStore:
    """Open (and migrate) the store at ``url``; raise :class:`CampaignError` when it cannot be used."""
    try:
        make_url(url)
        engine = make_engine(url)
        upgrade(engine)
    except (ArgumentError, NoSuchModuleError, ValueError) as exc:
        raise CampaignError(f"not a database URL: {url!r} ({exc})") from exc
    except SQLAlchemyError as exc:
        first = str(getattr(exc, "orig", None) or exc).strip().splitlines()[0]
        raise CampaignError(f"cannot open the store {_safe(url)}: {first}") from exc
    return CampaignStore(engine)


def _safe(url: str) -> str:
    """Return the URL with any password hidden."""
    try:
        return make_url(url).render_as_string(hide_password=True)
    except ArgumentError:
        return repr(url)


def _forget(session: Session, key: str) -> None:
    session.execute(delete(CampaignFastenerRow).where(CampaignFastenerRow.task_key == key))
    session.execute(delete(CampaignTaskRow).where(CampaignTaskRow.key == key))


def _task_row(campaign: str, task: CampaignTask, status: str, worker: str, at: datetime) -> CampaignTaskRow:
    return CampaignTaskRow(
        key=task.key,
        campaign=campaign[:100],
        scenario=task.scenario_name[:200],
        scenario_hash=task.scenario_hash,
        seed=task.seed,
        grounding=task.grounding,
        models=task.models,
        status=status,
        run_status="",
        message="",
        worker=worker[:200],
        steps=0,
        replans=0,
        fasteners=0,
        sim_seconds=0.0,
        wall_seconds=0.0,
        started_at=at,
        finished_at=at,
    )


def _fastener_row(key: str, f: FastenerFact) -> CampaignFastenerRow:
    return CampaignFastenerRow(
        task_key=key,
        fastener_id=f.fastener_id,
        kind=f.kind,
        size=f.size,
        plane=f.plane,
        obstacle=f.obstacle,
        true_fault=f.true_fault,
        true_state=f.true_state,
        truly_removed=f.truly_removed,
        in_bin=f.in_bin,
        sound_reachable=f.sound_reachable,
        outcome=f.outcome,
        reason=f.reason,
        false_removal=f.false_removal,
        steps=f.steps,
        replans=f.replans,
        reinserts=f.reinserts,
        sim_seconds=f.sim_seconds,
        cycle_seconds=f.cycle_seconds,
    )


def _task_record(r: CampaignTaskRow) -> TaskRecord:
    return TaskRecord(
        r.key,
        r.scenario,
        r.seed,
        r.grounding,
        r.status,
        r.run_status,
        r.worker,
        r.fasteners,
        r.wall_seconds,
        r.sim_seconds,
        utc(r.started_at) or r.started_at,
        utc(r.finished_at) or r.finished_at,
        Perception(r.misjudgments, r.truth_misjudgments, r.disagreements, r.sensing_actions),
        r.campaign,
        r.scenario_hash,
        r.models,
    )


def _fact(r: CampaignFastenerRow) -> FastenerFact:
    return FastenerFact(
        fastener_id=r.fastener_id,
        kind=r.kind,
        size=r.size,
        plane=r.plane,
        obstacle=r.obstacle,
        true_fault=r.true_fault,
        true_state=r.true_state,
        truly_removed=r.truly_removed,
        in_bin=r.in_bin,
        sound_reachable=r.sound_reachable,
        outcome=r.outcome,
        reason=r.reason,
        steps=r.steps,
        replans=r.replans,
        reinserts=r.reinserts,
        sim_seconds=r.sim_seconds,
        cycle_seconds=r.cycle_seconds,
        task_key=r.task_key,
    )
