"""bench insert names the trials that failed, with the path they took, so a seed can be traced."""

from __future__ import annotations

from api.bench.skill_trials import InsertTrial
from api.bench.skills import _insert_rows
from domain.observation import ContactState


def trial(index: int, succeeded: bool, *path: str) -> InsertTrial:
    decisions = ((ContactState.PART, ContactState.PART),) * path.count("insert")
    return InsertTrial(4.8, succeeded, path.count("re-insert"), len(path), decisions, 30.0, 1.0,
                       trial=index, fastener="r5 M12", path=path)


def test_only_failed_trials_are_named_with_their_run_length_path() -> None:
    rows = _insert_rows([
        trial(0, True, "insert"),
        trial(127, False, "insert", "fumble", "fumble", "search", "re-insert", "fumble"),
    ])
    (failed,) = [r for r in rows if r.metric == "failed trial"]
    assert (failed.case, failed.value) == ("trial 127", 6)
    assert failed.detail == "r5 M12 4.8 mm off: insert fumble×2 search re-insert fumble"
    assert next(r for r in rows if r.metric == "succeeded").value == 1
