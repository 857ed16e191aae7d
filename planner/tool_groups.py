"""Order a pack's fasteners by tool, so that the tool is changed as few times as the facts allow.

Which tool may turn a fastener is a static fact, ``(turns ?t ?f)`` (domain/tool_rack.py); several
tools may turn one fastener (a hand-tight M16 screw: the nut-runner or the high-torque runner).
The pack planner plans one fastener at a time, so the choice is made here, for the pack: first
the fastener the tool is busy with, then those that need no tool (to be handed over), then every
fastener the mounted tool turns, then, again and again, every fastener the tool that turns the
most of those left turns (greedy set cover: one change per group). Each fastener's template is
then planned with its group's tool only.
"""

from __future__ import annotations

import re
from collections.abc import Iterable, Mapping, Set
from dataclasses import dataclass
from functools import lru_cache
from itertools import combinations

from domain.state import Fact, unary
from domain.tool_rack import TOOL_RACK


@dataclass(frozen=True)
class Slot:
    """A fastener's place in the pack's order, the tool it is planned with and why."""

    fastener: str
    tool: str | None  # None: keep every tool that turns it (busy, or handed over without a tool)
    reason: str


def _rack_order(tool: str) -> tuple[int, str]:
    """Return a key that sorts tools in rack order (ties go to the earlier tool), unknown ones last."""
    order = list(TOOL_RACK)
    return (order.index(tool) if tool in order else len(order), tool)


@lru_cache(maxsize=1 << 16)
def natural_key(name: str) -> tuple[int | str, ...]:
    """Return a sort key that puts ``s2`` before ``s10``."""
    return tuple(int(p) if p.isdigit() else p for p in re.split(r"(\d+)", name))


def mounted_tool(facts: Iterable[Fact]) -> str:
    """Return the mounted tool of ``facts`` ('' when none is)."""
    return next((f.args[0] for f in facts if f.predicate == "mounted"), "")


def tool_groups(facts: frozenset[Fact], targets: Iterable[str]) -> list[Slot]:
    """Return the fasteners of ``targets`` in planning order, each with the tool it is planned with."""
    mounted = mounted_tool(facts)
    busy = {f.args[0] for f in facts if f.predicate in ("committed", "holding")}
    turns: dict[str, set[str]] = {}
    for fact in facts:
        if fact.predicate == "turns":
            turns.setdefault(fact.args[1], set()).add(fact.args[0])
    ordered = sorted(targets, key=natural_key)
    slots = [Slot(f, None, f"the tool is busy with {f}: it is finished first") for f in ordered if f in busy]
    toolless = [
        f for f in ordered
        if f not in busy and (not turns.get(f) or unary("needs-person", f) in facts)
    ]
    slots += [Slot(f, None, f"{f} needs a person, not a tool: it is handed over first") for f in toolless]
    left = [f for f in ordered if f not in busy and f not in toolless]
    tool = mounted
    while left:
        group = [f for f in left if tool in turns[f]]
        if not group:
            named = sorted({t for f in left for t in turns[f]}, key=_rack_order)
            tool = max(named, key=lambda t: sum(t in turns[f] for f in left))
            continue
        why = (
            f"the mounted {tool} turns it: what it turns goes before a tool change, in drawing order"
            if tool == mounted
            else f"the {tool} turns the most fasteners left ({len(group)}): one tool change for them"
        )
        slots += [Slot(f, tool, why) for f in group]
        left = [f for f in left if f not in group]
    return slots


def fewest_tool_changes(turns: Mapping[str, Set[str]], mounted: str) -> int:
    """Return the fewest tool changes that serve every fastener of ``turns`` (fastener -> its tools).

    The smallest set of tools that turns every fastener (exact set cover over the rack), counted
    without the mounted tool; fasteners no tool turns need none.
    """
    needed = [tools for tools in turns.values() if tools]
    rack = sorted({t for tools in needed for t in tools})
    for size in range(len(rack) + 1):
        covers = [set(c) for c in combinations(rack, size) if all(tools & set(c) for tools in needed)]
        if covers:
            return min(len(c - {mounted}) for c in covers)
    return 0
