"""The one bench row type and report: status per row and per report, the table and the JSON shape."""

from __future__ import annotations

import json

import pytest
from rich.console import Console

from api.bench.bench_row import BenchRow
from api.bench.report import BenchReport, format_target, format_value, print_report

RTF = BenchRow("real-time factor", "m10_single:s1", 7.65, "×", 5.0, at_least=True, detail="4041 steps")
FRAME = BenchRow("RGB-D frame", "pack16", 60.0, "ms", 50.0)
BUILD = BenchRow("scene build", "pack4", 0.0116, "s")


@pytest.mark.parametrize(
    ("row", "status"),
    [
        (RTF, "ok"),
        (BenchRow("rtf", "x", 4.9, "×", 5.0, at_least=True), "miss"),
        (BenchRow("rtf", "x", 5.0, "×", 5.0, at_least=True), "ok"),  # the bound itself meets it
        (FRAME, "miss"),
        (BenchRow("frame", "x", 50.0, "ms", 50.0), "ok"),
        (BenchRow("errors", "x", 0, "requests", 0.0), "ok"),
        (BUILD, "info"),
    ],
)
def test_row_status_follows_the_target(row: BenchRow, status: str) -> None:
    assert row.status == status
    assert row.as_dict()["status"] == status


def test_row_dict_has_every_field() -> None:
    assert RTF.as_dict() == {
        "metric": "real-time factor",
        "case": "m10_single:s1",
        "value": 7.65,
        "unit": "×",
        "target": 5.0,
        "at_least": True,
        "detail": "4041 steps",
        "status": "ok",
    }


def test_report_misses_when_any_row_misses_and_info_rows_do_not_count() -> None:
    assert BenchReport("sim", "t", (RTF, BUILD)).status == "ok"
    assert BenchReport("sim", "t", (RTF, FRAME, BUILD)).status == "miss"
    assert BenchReport("sim", "t", (BUILD,)).status == "ok"
    assert BenchReport("sim", "t", ()).status == "ok"


def test_json_is_one_object_with_the_shared_shape(capsys: pytest.CaptureFixture[str]) -> None:
    report = BenchReport("locate", "title", (RTF, FRAME), "targets: …", seed=3, trials=120)
    print_report(report, as_json=True)
    out = capsys.readouterr().out
    assert len(out.strip().splitlines()) == 1
    data = json.loads(out)
    assert data == {
        "bench": "locate",
        "status": "miss",
        "seed": 3,
        "trials": 120,
        "rows": [RTF.as_dict(), FRAME.as_dict()],
    }


def test_table_has_title_rows_verdicts_and_targets_line() -> None:
    console = Console(width=150, record=True, color_system=None)
    report = BenchReport("sim", "unfasten bench sim", (RTF, FRAME, BUILD), "targets: RTF ≥ 5")
    print_report(report, console=console)
    text = console.export_text()
    assert "unfasten bench sim" in text
    for header in ("metric", "case", "value", "unit", "target", "detail"):
        assert header in text
    rtf_line = next(line for line in text.splitlines() if "real-time factor" in line)
    assert "7.65" in rtf_line and "≥ 5" in rtf_line and "ok" in rtf_line and "4041 steps" in rtf_line
    frame_line = next(line for line in text.splitlines() if "RGB-D frame" in line)
    assert "60" in frame_line and "≤ 50" in frame_line and "miss" in frame_line
    build_line = next(line for line in text.splitlines() if "scene build" in line)
    assert "0.012" in build_line and "ok" not in build_line and "miss" not in build_line
    assert text.rstrip().endswith("targets: RTF ≥ 5")


def test_values_get_the_decimals_of_their_unit() -> None:
    assert format_value(0.0163, "s") == "0.016"
    assert format_value(72.579, "ms") == "72.58"
    assert format_value(0.3812, "mm") == "0.381"
    assert format_value(0.01734, "rad") == "0.0173"
    assert format_value(7.652, "×") == "7.65"
    assert format_value(81, "actions") == "81"
    assert format_target(RTF) == "≥ 5" and format_target(FRAME) == "≤ 50" and format_target(BUILD) == ""
