"""``unfasten bench locate|insert|pack``: the papers' skill experiments, reproduced in simulation.

* locate — Table I of the neurosymbolic paper: random screws, four pipeline configurations.
* insert — §IV.C: insertions from an estimate 2.5–9.5 mm off; re-inserts and the probe's confusion matrix.
* pack — every library scenario through the planner loop; outcomes per fault kind.

Ground truth comes from ``backend.truth()`` (and the socket coupling of the sim) only here.
"""

from __future__ import annotations

import json
import time
from collections import Counter
from dataclasses import dataclass, field
from typing import Annotated, Any

import numpy as np
import typer
from rich.console import Console
from rich.table import Table

from api.commands.run import run_with_truth
from api.commands.skill_trials import (
    LOCATE_CONFIGS,
    InsertTrial,
    LocateTrial,
    insert_trials,
    locate_trials,
)
from domain.observation import ContactState
from planner.trace import FastenerOutcome
from sim.scenario import FaultKind, library, load_scenario

console = Console(width=150)
STATES = (ContactState.SUCCESS, ContactState.PART, ContactState.LOST)


def bench_locate(
    n: Annotated[int, typer.Option("--n", min=1, help="random screws")] = 120,
    seed: Annotated[int, typer.Option(help="seed of the random screws")] = 0,
    as_json: Annotated[bool, typer.Option("--json", help="print JSON")] = False,
) -> None:
    """Table I: mean absolute pose error per pipeline configuration, and the insertion that follows."""
    trials = locate_trials(n, seed)
    rows = [_locate_row(name, [t for t in trials if t.config == name]) for name in LOCATE_CONFIGS]
    if as_json:
        typer.echo(json.dumps({"screws": n, "configurations": rows}))
        return
    table = Table(
        title=f"bench locate · {n} random screws · seed {seed} (paper Table I: full pipeline "
        "0.38 / 0.37 / 0.55 mm, 0.017 rad, 100%)"
    )
    for col in (
        "configuration",
        "insert success",
        "x mm",
        "y mm",
        "z mm",
        "planar mm",
        "orient rad",
        "yaw rad",
        "views",
        "wall s",
    ):
        table.add_column(col, justify="right" if col != "configuration" else "left")
    for r in rows:
        table.add_row(
            r["configuration"],
            f"{r['insert_success'] * 100:.1f}%",
            f"{r['x_mm']:.3f}",
            f"{r['y_mm']:.3f}",
            f"{r['z_mm']:.3f}",
            f"{r['planar_mm']:.3f}",
            f"{r['orientation_rad']:.4f}",
            f"{r['yaw_rad']:.4f}",
            f"{r['views']:.1f}",
            f"{r['wall_s']:.2f}",
        )
    console.print(table)


def _locate_row(name: str, trials: list[LocateTrial]) -> dict[str, Any]:
    err = np.array([t.error_mm for t in trials]) if trials else np.zeros((0, 3))
    return {
        "configuration": name,
        "insert_success": float(np.mean([t.inserted for t in trials])) if trials else 0.0,
        "x_mm": float(np.mean(np.abs(err[:, 0]))) if trials else 0.0,
        "y_mm": float(np.mean(np.abs(err[:, 1]))) if trials else 0.0,
        "z_mm": float(np.mean(np.abs(err[:, 2]))) if trials else 0.0,
        "planar_mm": float(np.mean(np.hypot(err[:, 0], err[:, 1]))) if trials else 0.0,
        "orientation_rad": float(np.mean([t.normal_error for t in trials])) if trials else 0.0,
        "yaw_rad": float(np.mean([t.yaw_error for t in trials])) if trials else 0.0,
        "views": float(np.mean([t.views for t in trials])) if trials else 0.0,
        "wall_s": float(np.mean([t.wall for t in trials])) if trials else 0.0,
        "found": int(sum(t.found for t in trials)),
    }


def bench_insert(
    n: Annotated[int, typer.Option("--n", min=1, help="insertions")] = 200,
    seed: Annotated[int, typer.Option(help="seed of the offsets")] = 0,
    as_json: Annotated[bool, typer.Option("--json", help="print JSON")] = False,
) -> None:
    """§IV.C: insertions from 2.5–9.5 mm off; success, re-inserts, and the probe's confusion matrix."""
    trials = insert_trials(n, seed)
    report = _insert_report(trials)
    if as_json:
        typer.echo(json.dumps(report))
        return
    table = Table(
        title=f"bench insert · {n} insertions 2.5–9.5 mm off · seed {seed} "
        "(paper: 40/40 success, probe accuracy 112/144 = 77.8%)"
    )
    for col in (
        "success",
        "median re-inserts",
        "re-insert histogram",
        "median actions",
        "probe accuracy",
        "sim s",
        "wall s",
    ):
        table.add_column(col, justify="right")
    hist = ", ".join(f"{k}: {v}" for k, v in sorted(report["reinserts_histogram"].items()))
    table.add_row(
        f"{report['succeeded']}/{report['trials']}",
        f"{report['median_reinserts']:.0f}",
        hist,
        f"{report['median_actions']:.0f}",
        f"{report['probe_correct']}/{report['probe_total']} = {report['probe_accuracy'] * 100:.1f}%",
        f"{report['sim_s_per_trial']:.1f}",
        f"{report['wall_s_per_trial']:.2f}",
    )
    console.print(table)
    matrix = Table(title="probe confusion matrix (rows: ground truth, columns: predicted)")
    matrix.add_column("actual")
    for s in STATES:
        matrix.add_column(s.value, justify="right")
    for actual in STATES:
        matrix.add_row(actual.value, *(str(report["confusion"][actual.value][p.value]) for p in STATES))
    console.print(matrix)


def _insert_report(trials: list[InsertTrial]) -> dict[str, Any]:
    confusion = {a.value: {p.value: 0 for p in STATES} for a in STATES}
    for t in trials:
        for actual, predicted in t.decisions:
            confusion[actual.value][predicted.value] += 1
    correct = sum(confusion[s.value][s.value] for s in STATES)
    total = sum(sum(row.values()) for row in confusion.values())
    reinserts = [t.reinserts for t in trials]
    return {
        "trials": len(trials),
        "succeeded": int(sum(t.succeeded for t in trials)),
        "median_reinserts": float(np.median(reinserts)) if trials else 0.0,
        "reinserts_histogram": {str(k): v for k, v in Counter(reinserts).items()},
        "median_actions": float(np.median([t.actions for t in trials])) if trials else 0.0,
        "probe_correct": correct,
        "probe_total": total,
        "probe_accuracy": correct / total if total else 0.0,
        "confusion": confusion,
        "sim_s_per_trial": float(np.mean([t.sim_seconds for t in trials])) if trials else 0.0,
        "wall_s_per_trial": float(np.mean([t.wall for t in trials])) if trials else 0.0,
    }


@dataclass
class _KindRow:
    fasteners: int = 0
    removed: int = 0
    handed_over: int = 0
    pending: int = 0
    wrong: int = 0
    sim: float = 0.0
    wall: float = 0.0
    scenarios: set[str] = field(default_factory=set)


def bench_pack(
    scenarios: Annotated[str, typer.Option(help="comma-separated library names (default: all)")] = "",
    as_json: Annotated[bool, typer.Option("--json", help="print JSON")] = False,
) -> None:
    """Every library scenario through the loop: removed / handed over / wrongly reported per fault kind."""
    names = [s for s in scenarios.split(",") if s] or list(library())
    rows: dict[str, _KindRow] = {}
    for name in names:
        _pack_scenario(name, rows)
    report = {
        kind: {
            "fasteners": r.fasteners,
            "removed": r.removed,
            "handed_over": r.handed_over,
            "pending": r.pending,
            "wrongly_reported": r.wrong,
            "sim_s_per_fastener": r.sim / max(r.fasteners, 1),
            "wall_s_per_fastener": r.wall / max(r.fasteners, 1),
            "scenarios": sorted(r.scenarios),
        }
        for kind, r in rows.items()
    }
    if as_json:
        typer.echo(json.dumps({"scenarios": names, "kinds": report}))
        return
    table = Table(
        title=f"bench pack · {len(names)} library scenarios (target: removable removed, "
        "seized/stripped handed over, none wrongly reported, ≤ 3 s wall per fastener)"
    )
    for col in (
        "fault kind",
        "fasteners",
        "removed",
        "handed over",
        "pending",
        "wrongly reported",
        "sim s/fastener",
        "wall s/fastener",
    ):
        table.add_column(col, justify="right" if col != "fault kind" else "left")
    for kind, r in report.items():
        table.add_row(
            kind,
            str(r["fasteners"]),
            str(r["removed"]),
            str(r["handed_over"]),
            str(r["pending"]),
            str(r["wrongly_reported"]),
            f"{r['sim_s_per_fastener']:.1f}",
            f"{r['wall_s_per_fastener']:.2f}",
        )
    console.print(table)


def _pack_scenario(name: str, rows: dict[str, _KindRow]) -> None:
    """Run one scenario and add its fasteners to the per-kind rows."""
    scenario = load_scenario(name)
    start = time.perf_counter()
    trace, truth = run_with_truth(name)
    wall = time.perf_counter() - start
    in_bin = set(truth.in_bin)
    for result in trace.fasteners:
        spec = scenario.fastener(result.id)
        kind = spec.fault.value if spec.kind == "screw" else f"nut/{spec.fault.value}"
        row = rows.setdefault(kind, _KindRow())
        row.fasteners += 1
        row.scenarios.add(name)
        row.sim += result.sim_seconds
        row.wall += wall / max(len(trace.fasteners), 1)
        if result.outcome is FastenerOutcome.REMOVED:
            row.removed += 1
            row.wrong += result.id not in in_bin or spec.fault in (FaultKind.SEIZED, FaultKind.STRIPPED)
        elif result.outcome is FastenerOutcome.HANDED_OVER:
            row.handed_over += 1
            row.wrong += _wrong_reason(spec.fault, result.reason)
        else:
            row.pending += 1


def _wrong_reason(fault: FaultKind, reason: str) -> bool:
    """Return whether a hand-over reason is false (stripped of a sound screw, seized of a turning one).

    "No rotation at the tool limit" of a sound screw tighter than the limit is true: it counts as
    handed over, not as wrongly reported.
    """
    if reason.startswith(FaultKind.STRIPPED.value):
        return fault is not FaultKind.STRIPPED
    if reason.startswith(FaultKind.SEIZED.value):
        return fault is FaultKind.STRIPPED
    return False


def register(app: typer.Typer, bench: typer.Typer) -> None:
    """Add ``bench locate``, ``bench insert`` and ``bench pack``."""
    del app
    bench.command("locate")(bench_locate)
    bench.command("insert")(bench_insert)
    bench.command("pack")(bench_pack)
