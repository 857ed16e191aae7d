"""The run record: what a run's decisions were made from, so that they can be replayed without physics.

Beside its trace, a run keeps the initial observation and, per dispatch, the action, the outcome
the executor returned (readings with their evidence: probe windows, camera crops, spindle
series), the backend clock after it and, from a simulator, the world's state hash. Feeding those
outcomes back through the loop (:class:`ReplayExecutor`) re-grounds and re-plans every step with
the current groundings and planner, so a changed threshold, model or domain shows up as a
different decision (docs/replay.md). The header holds the run's configuration.

On disk a record is gzip-compressed JSON lines: the header, the initial observation, then one
line per dispatch (:mod:`domain.record_codec` keeps floats and crops exact).
"""

from __future__ import annotations

import gzip
import json
from collections.abc import Callable, Mapping, Set
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from domain.errors import RecordError
from domain.executor import Executor
from domain.observation import Observation
from domain.outcome import Outcome, OutcomeStatus
from domain.record_codec import decode, encode

RECORD_VERSION = 1
RECORD_SUFFIX = ".record.jsonl.gz"


@dataclass(frozen=True)
class RecordedDispatch:
    """One dispatched action, what it returned and the clock (and world state hash) after it."""

    action: str
    args: tuple[str, ...]
    outcome: Outcome
    time: float
    state_hash: str | None = None


@dataclass
class RunRecord:
    """The header (configuration), the initial observation and every dispatch of a run."""

    header: dict[str, Any]
    initial: Observation
    initial_time: float = 0.0
    dispatches: list[RecordedDispatch] = field(default_factory=list)

    def write(self, path: Path) -> Path:
        """Write the record (gzip JSON lines) and return its path."""
        path.parent.mkdir(parents=True, exist_ok=True)
        lines = [
            {"version": RECORD_VERSION, "header": self.header},
            {"initial": encode(self.initial), "time": self.initial_time},
            *(
                {
                    "action": d.action,
                    "args": list(d.args),
                    "outcome": encode(d.outcome),
                    "time": d.time,
                    "state_hash": d.state_hash,
                }
                for d in self.dispatches
            ),
        ]
        text = "".join(json.dumps(line, separators=(",", ":")) + "\n" for line in lines)
        # mtime=0: the same run gives the same bytes
        path.write_bytes(gzip.compress(text.encode("utf-8"), mtime=0))
        return path

    @classmethod
    def read(cls, path: Path) -> RunRecord:
        """Read a record; a missing, truncated or foreign file raises :class:`RecordError` saying where."""
        try:
            text = gzip.decompress(path.read_bytes()).decode("utf-8")
        except FileNotFoundError as exc:
            raise RecordError(f"{path}: no run record (a trace written before records, or moved?)") from exc
        except (OSError, EOFError, UnicodeDecodeError) as exc:
            raise RecordError(f"{path}: not a gzip-compressed run record ({exc})") from exc
        rows = []
        for number, line in enumerate(text.splitlines(), start=1):
            try:
                rows.append(json.loads(line))
            except json.JSONDecodeError as exc:
                raise RecordError(f"{path}:{number}: not JSON ({exc.msg})") from exc
        if len(rows) < 2 or not isinstance(rows[0], dict) or rows[0].get("version") != RECORD_VERSION:
            raise RecordError(f"{path}:1: not a version-{RECORD_VERSION} run record")
        initial = decode(rows[1].get("initial"), f"{path}:2")
        if not isinstance(initial, Observation):
            raise RecordError(f"{path}:2: the initial observation is missing")
        record = cls(dict(rows[0].get("header") or {}), initial, float(rows[1].get("time", 0.0)))
        for number, row in enumerate(rows[2:], start=3):
            record.dispatches.append(_dispatch(row, f"{path}:{number}"))
        return record


def record_path(trace_path: Path) -> Path:
    """Return where the record of the trace at ``trace_path`` lies (beside it)."""
    name = trace_path.name.removesuffix(".json")
    return trace_path.with_name(name + RECORD_SUFFIX)


def _dispatch(row: Mapping[str, Any], where: str) -> RecordedDispatch:
    try:
        outcome = decode(row["outcome"], where)
        dispatch = RecordedDispatch(
            str(row["action"]),
            tuple(str(a) for a in row["args"]),
            outcome,
            float(row["time"]),
            None if row.get("state_hash") is None else str(row["state_hash"]),
        )
    except (KeyError, TypeError, ValueError) as exc:
        raise RecordError(f"{where}: unreadable dispatch ({exc!r})") from exc
    if not isinstance(outcome, Outcome):
        raise RecordError(f"{where}: a dispatch without an outcome")
    return dispatch


class RecordingExecutor:
    """An executor that records the initial observation and every dispatch of the one it wraps."""

    def __init__(
        self, inner: Executor, header: dict[str, Any], state_hash: Callable[[], str] | None = None
    ) -> None:
        self.inner = inner
        self.header = header
        self.state_hash = state_hash
        self.record: RunRecord | None = None

    def action_names(self) -> Set[str]:
        """Return the wrapped executor's action names."""
        return self.inner.action_names()

    def initial_observation(self) -> Observation:
        """Sense the cell and record what was seen."""
        initial = self.inner.initial_observation()
        self.record = RunRecord(self.header, initial, self.inner.time())
        return initial

    def execute(self, action: str, args: tuple[str, ...], observation: Observation) -> Outcome:
        """Run the action on the wrapped executor and record its outcome."""
        outcome = self.inner.execute(action, args, observation)
        if self.record is not None:
            digest = self.state_hash() if self.state_hash is not None else None
            self.record.dispatches.append(
                RecordedDispatch(action, tuple(args), outcome, self.inner.time(), digest)
            )
        return outcome

    def time(self) -> float:
        """Return the wrapped executor's clock."""
        return self.inner.time()


class ReplayExecutor:
    """An executor that answers each dispatch with the recorded outcome, without a robot or physics.

    It stops giving outcomes once the loop asks for an action the record does not have next
    (:attr:`diverged`); the loop's ``should_stop`` should then be :meth:`stopped`, so the run
    ends right after the divergent step is in its trace.
    """

    def __init__(self, record: RunRecord, action_names: Set[str]) -> None:
        self.record = record
        self.names = action_names
        self.next = 0
        self.clock = record.initial_time
        self.diverged: tuple[str, tuple[str, ...]] | None = None

    def action_names(self) -> Set[str]:
        """Return the domain's action names (a replay can answer any that was recorded)."""
        return self.names

    def initial_observation(self) -> Observation:
        """Return the recorded initial observation."""
        return self.record.initial

    def execute(self, action: str, args: tuple[str, ...], observation: Observation) -> Outcome:
        """Return the recorded outcome of this dispatch, or note the divergence."""
        recorded = self.record.dispatches[self.next] if self.next < len(self.record.dispatches) else None
        if recorded is None or (recorded.action, recorded.args) != (action, tuple(args)):
            self.diverged = (action, tuple(args))
            was = "nothing more" if recorded is None else f"({' '.join((recorded.action, *recorded.args))})"
            return Outcome(OutcomeStatus.FAILED, reason=f"replay: the recorded run dispatched {was} here")
        self.next += 1
        self.clock = recorded.time
        return recorded.outcome

    def time(self) -> float:
        """Return the recorded clock after the last replayed dispatch."""
        return self.clock

    def stopped(self) -> bool:
        """Return whether the replay diverged (the loop should stop)."""
        return self.diverged is not None
