"""The pack bench: every library scenario through the planner loop; outcomes per fault kind.

A removed fastener is wrongly reported when it is not in the bin or was seized or stripped; a
hand-over is wrongly reported when its reason is false (see :func:`wrong_reason`). Each scenario
also gets a row of its tool changes, against the fewest its drawing allows (the smallest set of
rack tools that turns every fastener, domain/tool_rack.py).
"""

from __future__ import annotations

import time
from collections.abc import Sequence
from dataclasses import dataclass, field

from api.bench.bench_row import BenchRow
from api.bench.report import BenchReport, Progress
from api.run_program import run_scenario
from domain.tool_rack import tools_for
from planner.tool_groups import fewest_tool_changes
from planner.trace import FastenerOutcome, Trace
from predicates.grounding import DEFAULT_MODE
from sim.scenario import FaultKind, Scenario, library, load_scenario

TARGETS = (
    "targets: removable removed, seized/stripped handed over, none wrongly reported, "
    "≤ 1 s wall per screw and ≤ 1.5 s per nut"
)
WALL_PER_SCREW = 1.0  # s
WALL_PER_NUT = 1.5  # s


@dataclass
class _KindTally:
    fasteners: int = 0
    removed: int = 0
    handed_over: int = 0
    pending: int = 0
    wrong: int = 0
    sim: float = 0.0
    wall: float = 0.0
    scenarios: set[str] = field(default_factory=set)


def run_pack_bench(
    scenarios: Sequence[str] = (),
    progress: Progress | None = None,
    groundings: Sequence[str] = (DEFAULT_MODE,),
) -> BenchReport:
    """Run ``scenarios`` (default: the whole library) per grounding mode; count outcomes per fault kind.

    With more than one grounding mode the rows stand side by side, their case naming the mode.
    """
    names = list(scenarios) or list(library())
    rows: list[BenchRow] = []
    for grounding in groundings:
        tallies: dict[str, _KindTally] = {}
        changes: list[BenchRow] = []
        for name in names:
            if progress is not None:
                progress(f"{name} · {grounding}")
            changes.append(_pack_scenario(name, tallies, grounding, len(groundings) > 1))
        for kind, tally in tallies.items():
            rows += _kind_rows(kind if len(groundings) == 1 else f"{kind} · {grounding}", tally)
        rows += changes
    modes = ", ".join(groundings)
    title = f"bench pack · {len(names)} library scenarios through the planner loop · {modes} groundings"
    return BenchReport("pack", title, tuple(rows), TARGETS, trials=len(names) * len(groundings))


def _kind_rows(kind: str, t: _KindTally) -> list[BenchRow]:
    per = max(t.fasteners, 1)
    return [
        BenchRow("fasteners", kind, t.fasteners, "fasteners", detail=", ".join(sorted(t.scenarios))),
        BenchRow("removed", kind, t.removed, "fasteners"),
        BenchRow("handed over", kind, t.handed_over, "fasteners"),
        BenchRow("pending", kind, t.pending, "fasteners"),
        BenchRow("wrongly reported", kind, t.wrong, "fasteners", 0.0),
        BenchRow("sim time per fastener", kind, t.sim / per, "s"),
        BenchRow("wall time per fastener", kind, t.wall / per, "s",
                 WALL_PER_NUT if kind.startswith("nut/") else WALL_PER_SCREW,
                 detail="its own steps' planning and dispatch, and a share of the run's setup"),
    ]


def _pack_scenario(
    name: str, tallies: dict[str, _KindTally], grounding: str = DEFAULT_MODE, named: bool = False
) -> BenchRow:
    """Run one scenario with the groundings of ``grounding``, add its fasteners to the tallies.

    Returns the scenario's tool-change row (its case names the mode when ``named``).
    """
    scenario = load_scenario(name)
    start = time.perf_counter()
    result = run_scenario(scenario, grounding=grounding)
    wall = time.perf_counter() - start
    trace, truth = result.trace, result.truth
    assert truth is not None, "a simulated cell reports its ground truth"
    in_bin = set(truth.in_bin)
    walls = fastener_walls(trace, wall)
    for fastener in trace.fasteners:
        spec = scenario.fastener(fastener.id)
        kind = spec.fault.value if spec.kind == "screw" else f"nut/{spec.fault.value}"
        tally = tallies.setdefault(kind, _KindTally())
        tally.fasteners += 1
        tally.scenarios.add(name)
        tally.sim += fastener.sim_seconds
        tally.wall += walls[fastener.id]
        if fastener.outcome is FastenerOutcome.REMOVED:
            tally.removed += 1
            tally.wrong += fastener.id not in in_bin or spec.fault in (FaultKind.SEIZED, FaultKind.STRIPPED)
        elif fastener.outcome is FastenerOutcome.HANDED_OVER:
            tally.handed_over += 1
            tally.wrong += wrong_reason(spec.fault, fastener.reason)
        else:
            tally.pending += 1
    return _tool_change_row(name if not named else f"{name} · {grounding}", scenario, trace)


def fastener_walls(trace: Trace, wall: float) -> dict[str, float]:
    """Return each fastener's wall seconds: its steps' planning and dispatch, and a share of the rest.

    The rest (building the world, loading models, steps of no one fastener such as a tool change)
    is shared evenly, so the shares add up to the run's ``wall``.
    """
    own = {f.id: 0.0 for f in trace.fasteners}
    for step in trace.steps:
        if step.fastener in own:
            own[step.fastener] += (step.plan_ms + step.dispatch_ms) / 1000
    rest = max(0.0, wall - sum(own.values())) / max(len(own), 1)
    return {fid: seconds + rest for fid, seconds in own.items()}


def _tool_change_row(case: str, scenario: Scenario, trace: Trace) -> BenchRow:
    """Return the run's tool changes against the fewest that the drawing allows."""
    turns = {
        f.id: set(tools_for(f.kind, f.size, f.nominal_breakaway()))
        for f in scenario.fasteners
        if f.fault is not FaultKind.MISSING
    }
    fewest = fewest_tool_changes(turns, scenario.tool.start)
    done = [s.action for s in trace.steps if s.action and s.action.startswith("(change-tool ")]
    used = sorted({a.strip("()").split()[-1] for a in done})
    detail = f"fewest {fewest}; to {', '.join(used)}" if used else f"fewest {fewest}"
    return BenchRow("tool changes", case, len(done), "changes", float(fewest), detail=detail)


def wrong_reason(fault: FaultKind, reason: str) -> bool:
    """Return whether a hand-over reason is false (a fault other than the one the truth has).

    "No rotation at the tool limit" of a sound screw tighter than the limit is true: it counts as
    handed over, not as wrongly reported.
    """
    if reason.startswith(FaultKind.STRIPPED.value):
        return fault is not FaultKind.STRIPPED
    if reason.startswith(FaultKind.SEIZED.value):
        return fault is FaultKind.STRIPPED
    if reason.startswith(FaultKind.CROSS_THREADED.value):
        return fault is not FaultKind.CROSS_THREADED
    return False
