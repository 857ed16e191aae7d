"""The campaign report: causes as the tactile paper's Table 2, confusion, the false-removal count."""

from __future__ import annotations

from datetime import UTC, datetime
from pathlib import Path

import pytest
from campaign_fakes import fact

from api.campaign.failure_causes import failure_cause, reported_class
from api.campaign.report import markdown, write_report
from api.campaign.results_store import DONE, CampaignRows, TaskRecord
from api.campaign.summary import busy_seconds, summarise


def task(key: str, start: float, stop: float) -> TaskRecord:
    at = datetime.fromtimestamp
    return TaskRecord(
        key,
        "pack",
        0,
        "neural",
        DONE,
        "completed",
        "w:1",
        2,
        stop - start,
        60.0,
        at(start, UTC),
        at(stop, UTC),
    )


def rows(*facts: object) -> CampaignRows:
    return CampaignRows((task("a", 0.0, 60.0),), tuple(facts))  # type: ignore[arg-type]


SEIZED = "seized: no rotation at the 60 N·m tool limit either way (seized; thread-net p=0.95)"


@pytest.mark.parametrize(
    ("reason", "phase", "claimed"),
    [
        (SEIZED, "unfasten", "seized"),
        ("stripped: turned 3.0 rev with 0.1 mm travel (thread-rule)", "unfasten", "stripped"),
        ("s3: no M8 head seen within the drawing's tolerance", "explore", "unreachable"),
        ("mate tried 3 times on s1 without success", "grasp", "budget-exhausted"),
        ("loop: locate on s1 from the same state 3 times", "explore", "budget-exhausted"),
        ("insert stopped: force 80 N above limit", "grasp", "safety-limit"),
        ("deposit: the bin saw no part arrive", "unfasten", "unreachable"),
    ],
)
def test_hand_over_reasons_have_a_phase_and_a_claimed_fault(reason: str, phase: str, claimed: str) -> None:
    cause = failure_cause(reason)
    assert (cause.phase, cause.reported_class) == (phase, claimed)
    assert reported_class("handed-over", reason) == claimed
    assert reported_class("removed", "") == "removed"


def test_summary_counts_false_removals_and_sound_removed_share() -> None:
    summary = summarise(
        rows(
            fact("s1"),
            fact("s2", in_bin=False),  # the second: reported removed, not in the bin
            fact("s3", outcome="handed-over", fault="seized", in_bin=False, reason=SEIZED),
            fact(
                "s4", outcome="handed-over", fault="none", in_bin=False, reason="mate tried 3 times on s4 x"
            ),
        )
    )
    h = summary.headline
    assert (h.fasteners, h.removed, h.handed_over, h.false_removals) == (4, 2, 2, 1)
    assert (h.sound_reachable, h.sound_reachable_removed) == (3, 2)
    assert h.fasteners_per_minute == pytest.approx(4.0)  # 4 fasteners in the task's minute
    assert summary.confusion[("seized", "seized")] == 1
    assert summary.confusion[("none", "budget-exhausted")] == 1
    assert dict(((p, c), n) for p, c, n in summary.causes) == {
        ("grasp", "mate failed 3 times"): 1,
        ("unfasten", "seized thread"): 1,
    }
    ((size, per_phase, causes),) = summary.failures_by_size
    assert (size, per_phase["grasp"], per_phase["unfasten"], per_phase["explore"]) == ("M10", 1, 1, 0)


def test_busy_time_is_the_union_of_task_intervals() -> None:
    spans = [task("a", 0, 10), task("b", 5, 20), task("c", 100, 110)]  # overlap, then a pause
    assert busy_seconds(spans) == pytest.approx(30.0)


def test_report_files_carry_the_plotly_bundle_inline_and_the_false_removal_count(tmp_path: Path) -> None:
    summary = summarise(rows(fact("s1"), fact("s2", in_bin=False)))
    paths = write_report(summary, tmp_path / "report", "test campaign")
    assert sorted(p.name for p in paths) == ["REPORT.md", "index.html", "summary.json"]
    page = (tmp_path / "report" / "index.html").read_text()
    assert "<script src=" not in page and "cdn.plot.ly/plotly" not in page.split("<body>")[0]
    assert "plotly.js" in page and len(page) > 1_000_000  # the bundle itself, inline
    assert "id='false-removals'>false removals: 1</div>" in page
    assert "**False removals: 1**" in markdown(summary)
    assert "| FALSE REMOVALS (reported removed, not in the bin) | 1 |" in markdown(summary)
