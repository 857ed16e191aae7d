"""A campaign's numbers from its stored rows: the headline, breakdowns, causes, confusion, spreads.

The report's Markdown and HTML page are both drawn from one :class:`CampaignSummary`, so they
never disagree. Throughput is fasteners per minute of wall time during which the campaign ran (the
union of its tasks' run intervals, so the pause between a stopped campaign and its rerun does not
count); the cell's own pace is fasteners per simulated minute.
"""

from __future__ import annotations

from collections import Counter
from collections.abc import Callable, Sequence
from dataclasses import dataclass

from api.campaign.failure_causes import EXPLORE, GRASP, OTHER, UNFASTEN, failure_cause, reported_class
from api.campaign.fastener_facts import FastenerFact
from api.campaign.results_store import DONE, CampaignRows, TaskRecord

PHASES = (EXPLORE, GRASP, UNFASTEN, OTHER)


@dataclass(frozen=True)
class Headline:
    """The campaign in one table."""

    tasks: int
    tasks_failed: int
    fasteners: int
    removed: int
    handed_over: int
    pending: int
    sound_reachable: int
    sound_reachable_removed: int
    false_removals: int
    wall_minutes: float
    sim_minutes: float
    packs_done: int = 0  # tasks whose every sound, reachable fastener was removed, none falsely
    misjudgments: int = 0
    truth_misjudgments: int = 0
    disagreements: int = 0
    sensing_actions: int = 0
    packs: int = 0  # done tasks (the perception figures are per pack of these)

    def per_pack(self, count: int) -> float:
        """Return ``count`` per done task."""
        return count / self.packs if self.packs else 0.0

    @property
    def sound_reachable_removed_pct(self) -> float:
        """Return the share of sound, reachable fasteners that were removed (%)."""
        return 100.0 * self.sound_reachable_removed / self.sound_reachable if self.sound_reachable else 0.0

    @property
    def fasteners_per_minute(self) -> float:
        """Return finished fasteners per minute of campaign wall time."""
        return self.fasteners / self.wall_minutes if self.wall_minutes > 0 else 0.0

    @property
    def fasteners_per_sim_minute(self) -> float:
        """Return fasteners per simulated minute of the cell (its cycle pace)."""
        return self.fasteners / self.sim_minutes if self.sim_minutes > 0 else 0.0

    def rows(self) -> list[tuple[str, str]]:
        """Return the headline as (label, value) rows, in the report's order."""
        return [
            (
                "tasks (scenario × seed)",
                f"{self.tasks}" + (f" ({self.tasks_failed} failed)" if self.tasks_failed else ""),
            ),
            ("fasteners", f"{self.fasteners}"),
            ("removed", f"{self.removed}"),
            ("handed over", f"{self.handed_over}"),
            ("pending (run ended first)", f"{self.pending}"),
            ("sound-and-reachable removed", f"{self.sound_reachable_pct_text()}"),
            ("FALSE REMOVALS (reported removed, not in the bin)", f"{self.false_removals}"),
            ("throughput (campaign wall)", f"{self.fasteners_per_minute:.1f} fasteners/min"),
            ("cell pace (sim time)", f"{self.fasteners_per_sim_minute:.2f} fasteners/min"),
            ("packs done (every sound fastener removed, none falsely)", self.packs_done_text()),
            ("perception misjudgments per pack (the next step's evidence)",
             f"{self.per_pack(self.misjudgments):.2f}"),
            ("misjudged facts per pack (the simulator's truth, per step)",
             f"{self.per_pack(self.truth_misjudgments):.2f}"),
            ("disagreements per pack (two modalities)", f"{self.per_pack(self.disagreements):.2f}"),
            ("sensing actions per fastener", f"{self.sensing_per_fastener:.2f}"),
        ]

    @property
    def sensing_per_fastener(self) -> float:
        """Return locate, probe and explore dispatches per fastener."""
        return self.sensing_actions / self.fasteners if self.fasteners else 0.0

    @property
    def packs_done_pct(self) -> float:
        """Return the share of done tasks that removed every sound fastener and none falsely (%)."""
        return 100.0 * self.packs_done / self.packs if self.packs else 0.0

    def packs_done_text(self) -> str:
        """Return ``95.0 % (19/20)``."""
        return f"{self.packs_done_pct:.1f} % ({self.packs_done}/{self.packs})"

    def sound_reachable_pct_text(self) -> str:
        """Return ``97.5 % (39/40)``."""
        share = f"{self.sound_reachable_removed}/{self.sound_reachable}"
        return f"{self.sound_reachable_removed_pct:.1f} % ({share})"

    def as_dict(self) -> dict[str, float | int]:
        """Return the headline as JSON-ready numbers."""
        return {
            "tasks": self.tasks,
            "tasks_failed": self.tasks_failed,
            "fasteners": self.fasteners,
            "removed": self.removed,
            "handed_over": self.handed_over,
            "pending": self.pending,
            "sound_reachable": self.sound_reachable,
            "sound_reachable_removed": self.sound_reachable_removed,
            "sound_reachable_removed_pct": round(self.sound_reachable_removed_pct, 2),
            "false_removals": self.false_removals,
            "fasteners_per_minute": round(self.fasteners_per_minute, 3),
            "fasteners_per_sim_minute": round(self.fasteners_per_sim_minute, 3),
            "packs": self.packs,
            "packs_done": self.packs_done,
            "misjudgments_per_pack": round(self.per_pack(self.misjudgments), 3),
            "truth_misjudgments_per_pack": round(self.per_pack(self.truth_misjudgments), 3),
            "disagreements_per_pack": round(self.per_pack(self.disagreements), 3),
            "sensing_actions_per_fastener": round(self.sensing_per_fastener, 3),
        }


@dataclass(frozen=True)
class Breakdown:
    """Outcomes per value of one property (size, kind, true fault)."""

    by: str
    rows: tuple[tuple[str, int, int, int, int], ...]  # value, fasteners, removed, handed over, pending


@dataclass(frozen=True)
class CampaignSummary:
    """Everything the report shows."""

    headline: Headline
    breakdowns: tuple[Breakdown, ...]
    causes: tuple[tuple[str, str, int], ...]  # phase, cause, hand-overs
    failures_by_size: tuple[tuple[str, dict[str, int], tuple[str, ...]], ...]  # Table 2's layout
    confusion: dict[tuple[str, str], int]  # (true fault, reported) → fasteners
    facts: tuple[FastenerFact, ...]


def summarise(rows: CampaignRows) -> CampaignSummary:
    """Return the summary of stored campaign rows."""
    facts = rows.fasteners
    return CampaignSummary(
        headline=headline(rows.tasks, facts),
        breakdowns=tuple(
            breakdown(facts, name, key)
            for name, key in (("size", _size), ("kind", _kind), ("true fault", _fault))
        ),
        causes=causes(facts),
        failures_by_size=failures_by_size(facts),
        confusion=dict(Counter((f.true_fault, reported_class(f.outcome, f.reason)) for f in facts)),
        facts=facts,
    )


def headline(tasks: Sequence[TaskRecord], facts: Sequence[FastenerFact]) -> Headline:
    """Return the headline numbers."""
    done = [t for t in tasks if t.status == DONE]
    sound = [f for f in facts if f.sound_reachable]
    facts_of: dict[str, list[FastenerFact]] = {}
    for f in facts:
        facts_of.setdefault(f.task_key, []).append(f)
    return Headline(
        tasks=len(tasks),
        tasks_failed=len(tasks) - len(done),
        fasteners=len(facts),
        removed=sum(f.outcome == "removed" for f in facts),
        handed_over=sum(f.outcome == "handed-over" for f in facts),
        pending=sum(f.outcome == "pending" for f in facts),
        sound_reachable=len(sound),
        sound_reachable_removed=sum(f.outcome == "removed" for f in sound),
        false_removals=sum(f.false_removal for f in facts),
        wall_minutes=busy_seconds(done) / 60.0,
        sim_minutes=sum(t.sim_seconds for t in done) / 60.0,
        packs_done=sum(_pack_done(facts_of[t.key]) for t in done if t.key in facts_of),
        misjudgments=sum(t.perception.misjudgments for t in done),
        truth_misjudgments=sum(t.perception.truth_misjudgments for t in done),
        disagreements=sum(t.perception.disagreements for t in done),
        sensing_actions=sum(t.perception.sensing_actions for t in done),
        packs=len(done),
    )


def _pack_done(facts: Sequence[FastenerFact]) -> bool:
    """Return whether every sound, reachable fastener of one task was removed, and none falsely."""
    return all(f.outcome == "removed" for f in facts if f.sound_reachable) and not any(
        f.false_removal for f in facts
    )


def busy_seconds(tasks: Sequence[TaskRecord]) -> float:
    """Return the length of the union of the tasks' [started, finished] intervals."""
    spans = sorted((t.started_at.timestamp(), t.finished_at.timestamp()) for t in tasks)
    total, end = 0.0, float("-inf")
    for start, stop in spans:
        if stop <= end:
            continue
        total += stop - max(start, end)
        end = stop
    return total


def breakdown(facts: Sequence[FastenerFact], by: str, key: Callable[[FastenerFact], str]) -> Breakdown:
    """Return outcomes per value of ``key``, values in natural order."""
    groups: dict[str, list[FastenerFact]] = {}
    for fact in facts:
        groups.setdefault(key(fact), []).append(fact)
    rows = tuple(
        (value, len(g), _count(g, "removed"), _count(g, "handed-over"), _count(g, "pending"))
        for value, g in sorted(groups.items(), key=lambda item: _natural(item[0]))
    )
    return Breakdown(by, rows)


def _count(facts: Sequence[FastenerFact], outcome: str) -> int:
    return sum(f.outcome == outcome for f in facts)


def causes(facts: Sequence[FastenerFact]) -> tuple[tuple[str, str, int], ...]:
    """Return (phase, cause, count) of every hand-over, phases in loop order, most frequent first."""
    counted = Counter(_cause(f) for f in facts if f.outcome == "handed-over")
    return tuple(
        (phase, cause, n)
        for (phase, cause), n in sorted(
            counted.items(), key=lambda item: (PHASES.index(item[0][0]), -item[1])
        )
    )


def failures_by_size(
    facts: Sequence[FastenerFact],
) -> tuple[tuple[str, dict[str, int], tuple[str, ...]], ...]:
    """Return, per size, hand-overs per phase and their causes: the layout of the tactile paper's Table 2."""
    out = []
    for size in sorted({f.size for f in facts}, key=_natural):
        handed = [f for f in facts if f.size == size and f.outcome == "handed-over"]
        per_phase = {phase: sum(_cause(f)[0] == phase for f in handed) for phase in PHASES}
        out.append((size, per_phase, tuple(sorted({_cause(f)[1] for f in handed}))))
    return tuple(out)


def _cause(fact: FastenerFact) -> tuple[str, str]:
    cause = failure_cause(fact.reason)
    return cause.phase, cause.cause


def _size(fact: FastenerFact) -> str:
    return fact.size


def _kind(fact: FastenerFact) -> str:
    return fact.kind


def _fault(fact: FastenerFact) -> str:
    return fact.true_fault


def _natural(value: str) -> tuple[str, int]:
    """Sort M5 before M10: the letters, then the number."""
    digits = "".join(c for c in value if c.isdigit())
    return value.rstrip("0123456789"), int(digits) if digits else 0
