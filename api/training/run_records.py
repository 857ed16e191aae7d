"""The recorded runs a learning round reads: record files found under folders, beside traces, or named.

A source is a run record (``*.record.jsonl.gz``, docs/replay.md), a trace JSON with its record
beside it, or a folder searched recursively for records. A SQL store URL is refused with the
reason: the campaign and service stores keep each fastener's facts and each step's trace, not
the evidence a grounding read, so there is nothing in them to learn a grounding from.
"""

from __future__ import annotations

import hashlib
from collections.abc import Iterable, Sequence
from dataclasses import dataclass
from pathlib import Path

from domain.errors import RecordError
from planner.run_record import RECORD_SUFFIX, RunRecord, record_path

STORE_SCHEMES = ("sqlite:", "postgresql:", "postgresql+psycopg:", "postgres:")


@dataclass(frozen=True)
class RecordedRun:
    """One run record, where it lies and the sha256 of its bytes (a card names its sources by it)."""

    path: Path
    record: RunRecord
    sha256: str

    @property
    def simulated(self) -> bool:
        """Return whether a simulator recorded the run (its dispatches carry world state hashes)."""
        return any(d.state_hash is not None for d in self.record.dispatches)

    def source(self) -> str:
        """Return the run as a card names it: the file name and the sha256 prefix."""
        return f"{self.path.name}@{self.sha256[:12]}"


def record_files(sources: Sequence[str]) -> list[Path]:
    """Return the record files of ``sources`` (folders searched recursively), sorted, each once."""
    found: set[Path] = set()
    for source in sources:
        found.update(_files_of(source))
    if not found:
        raise RecordError(f"no run records ({RECORD_SUFFIX}) in {', '.join(sources) or '(nothing given)'}")
    return sorted(found)


def _files_of(source: str) -> Iterable[Path]:
    if source.startswith(STORE_SCHEMES):
        raise RecordError(
            f"{source}: a store keeps facts and traces, not the evidence a grounding read; "
            "give the folder the runs wrote their traces and records to"
        )
    path = Path(source)
    if path.is_dir():
        return path.rglob(f"*{RECORD_SUFFIX}")
    if path.name.endswith(RECORD_SUFFIX):
        return [path] if path.exists() else _missing(path)
    if path.suffix == ".json":
        beside = record_path(path)
        return [beside] if beside.exists() else _missing(beside)
    raise RecordError(f"{source}: neither a folder, a run record nor a trace with its record beside it")


def _missing(path: Path) -> list[Path]:
    raise RecordError(f"{path}: no run record there")


def read_runs(sources: Sequence[str]) -> list[RecordedRun]:
    """Read every record of ``sources``; an unreadable one raises :class:`RecordError` saying where."""
    runs = []
    for path in record_files(sources):
        data = path.read_bytes()
        runs.append(RecordedRun(path, RunRecord.read(path), hashlib.sha256(data).hexdigest()))
    return runs
