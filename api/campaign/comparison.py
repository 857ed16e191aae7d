"""Before and after: one campaign's headline beside another's, over the runs both made.

A learning round (docs/learning.md) is judged on the packs it was meant for: the same packs, seeds
and groundings run before it and after it. Runs are paired by scenario content, seed and grounding
(:attr:`~api.campaign.results_store.TaskRecord.pairing`); the weights may differ, which is the point.
Where neither side ran a pack and seed under more than one grounding, runs pair by pack and seed
alone, so that two groundings can be compared too (``neural-solo`` before, ``neural`` after: what
cross-validation changes, docs/cross-validation.md).
A run only one side made is left out of both headlines and named. When a round promoted nothing,
the after campaign's tasks are the before campaign's (the same key, so a rerun skips them) and the
table says so instead of reporting a gain of zero as a measurement.
"""

from __future__ import annotations

from collections.abc import Iterable, Sequence
from dataclasses import dataclass

from api.campaign.results_store import CampaignRows, CampaignStore, TaskRecord
from api.campaign.summary import Headline, headline
from domain.errors import UnknownNameError


@dataclass(frozen=True)
class Comparison:
    """Two campaigns' headlines over the runs they share (same pack, seed and grounding)."""

    before_name: str
    after_name: str
    before: Headline
    after: Headline
    pairs: int
    same_runs: int  # pairs whose before and after run is one stored task (the same weights)
    only_before: tuple[str, ...]  # "scenario seed N (grounding)" of runs the after side did not make
    only_after: tuple[str, ...]
    models_before: tuple[str, ...]  # name=sha256-prefix pairs the runs decided with
    models_after: tuple[str, ...]
    groundings_before: tuple[str, ...] = ()
    groundings_after: tuple[str, ...] = ()

    @property
    def models_changed(self) -> tuple[str, ...]:
        """Return ``name: before → after`` for each model whose weights differ between the sides."""
        before, after = _by_model(self.models_before), _by_model(self.models_after)
        return tuple(
            f"{name}: {'/'.join(before.get(name, ('-',)))} → {'/'.join(after.get(name, ('-',)))}"
            for name in sorted(before.keys() | after.keys())
            if before.get(name) != after.get(name)
        )

    def rows(self) -> list[tuple[str, str, str, str]]:
        """Return (label, before, after, change) rows."""
        b, a = self.before, self.after
        return [
            ("paired runs (same pack and seed)", f"{self.pairs}", f"{self.pairs}", ""),
            ("fasteners", f"{b.fasteners}", f"{a.fasteners}", ""),
            ("sound-and-reachable removed", b.sound_reachable_pct_text(), a.sound_reachable_pct_text(),
             _points(b.sound_reachable_removed_pct, a.sound_reachable_removed_pct)),
            ("packs done (task success)", b.packs_done_text(), a.packs_done_text(),
             _points(b.packs_done_pct, a.packs_done_pct)),
            ("FALSE REMOVALS", f"{b.false_removals}", f"{a.false_removals}",
             _difference(b.false_removals, a.false_removals)),
            ("perception misjudgments per pack (next step's evidence)",
             f"{b.per_pack(b.misjudgments):.2f}", f"{a.per_pack(a.misjudgments):.2f}",
             _ratio(b.per_pack(b.misjudgments), a.per_pack(a.misjudgments))),
            ("misjudged facts per pack (simulator's truth)",
             f"{b.per_pack(b.truth_misjudgments):.2f}", f"{a.per_pack(a.truth_misjudgments):.2f}",
             _ratio(b.per_pack(b.truth_misjudgments), a.per_pack(a.truth_misjudgments))),
            ("disagreements per pack", f"{b.per_pack(b.disagreements):.2f}",
             f"{a.per_pack(a.disagreements):.2f}", ""),
            ("sensing actions per fastener", f"{b.sensing_per_fastener:.2f}", f"{a.sensing_per_fastener:.2f}",
             _percent(b.sensing_per_fastener, a.sensing_per_fastener)),
        ]

    def notes(self) -> list[str]:
        """Return what a reader must know beside the table: same runs, unpaired runs, models."""
        out = []
        if self.pairs and self.same_runs == self.pairs:
            out.append(
                f"every paired run is the same stored run: no model the grounding uses changed between "
                f"{self.before_name!r} and {self.after_name!r}, so the after side is not a new measurement"
            )
        elif self.same_runs:
            out.append(f"{self.same_runs} of {self.pairs} paired runs are the same stored run (same weights)")
        if self.groundings_before != self.groundings_after:
            out.append(f"groundings: {', '.join(self.groundings_before)} before, "
                       f"{', '.join(self.groundings_after)} after")
        out += [f"models changed: {change}" for change in self.models_changed]
        for side, runs in (("before", self.only_before), ("after", self.only_after)):
            if runs:
                out.append(f"only {side} (left out of both columns): {', '.join(runs[:8])}"
                           + (f" and {len(runs) - 8} more" if len(runs) > 8 else ""))
        return out

    def as_dict(self) -> dict[str, object]:
        """Return the comparison as JSON-ready data."""
        return {
            "before": {"campaign": self.before_name, **self.before.as_dict()},
            "after": {"campaign": self.after_name, **self.after.as_dict()},
            "pairs": self.pairs,
            "same_runs": self.same_runs,
            "only_before": list(self.only_before),
            "only_after": list(self.only_after),
            "models_changed": list(self.models_changed),
            "groundings": {"before": list(self.groundings_before), "after": list(self.groundings_after)},
        }


def compare(store: CampaignStore, before_name: str, after_keys: Sequence[str], after_name: str) -> Comparison:
    """Compare the tasks stored under campaign ``before_name`` with the tasks ``after_keys``.

    Raises :class:`~domain.errors.UnknownNameError` (with the labels the store holds) when no task
    is stored under ``before_name``.
    """
    before_keys = store.campaign_keys(before_name)
    if not before_keys:
        names = store.campaign_names()
        raise UnknownNameError("campaign", before_name, {n: n for n in names})
    return comparison(store.rows(before_keys), store.rows(after_keys), before_name, after_name)


def comparison(before: CampaignRows, after: CampaignRows, before_name: str, after_name: str) -> Comparison:
    """Return the comparison of two sets of stored rows, over the runs both hold."""
    by_grounding = _several_groundings(before.tasks) or _several_groundings(after.tasks)
    mine = {_pair_key(t, by_grounding): t for t in before.tasks}
    theirs = {_pair_key(t, by_grounding): t for t in after.tasks}
    paired = mine.keys() & theirs.keys()
    keys_before = {mine[p].key for p in paired}
    keys_after = {theirs[p].key for p in paired}
    return Comparison(
        before_name=before_name,
        after_name=after_name,
        before=_headline(before, keys_before),
        after=_headline(after, keys_after),
        pairs=len(paired),
        same_runs=sum(mine[p].key == theirs[p].key for p in paired),
        only_before=_names(mine[p] for p in sorted(mine.keys() - paired)),
        only_after=_names(theirs[p] for p in sorted(theirs.keys() - paired)),
        models_before=_models(mine[p].models for p in paired),
        models_after=_models(theirs[p].models for p in paired),
        groundings_before=tuple(sorted({mine[p].grounding for p in paired})),
        groundings_after=tuple(sorted({theirs[p].grounding for p in paired})),
    )


def _several_groundings(tasks: Sequence[TaskRecord]) -> bool:
    """Return whether some pack and seed was run under more than one grounding."""
    seen: dict[tuple[str, int], set[str]] = {}
    for t in tasks:
        seen.setdefault((t.scenario_hash, t.seed), set()).add(t.grounding)
    return any(len(g) > 1 for g in seen.values())


def _pair_key(task: TaskRecord, by_grounding: bool) -> tuple[str, int, str]:
    return task.pairing if by_grounding else (task.scenario_hash, task.seed, "")


def _headline(rows: CampaignRows, keys: set[str]) -> Headline:
    return headline(
        [t for t in rows.tasks if t.key in keys], [f for f in rows.fasteners if f.task_key in keys]
    )


def _names(tasks: Iterable[TaskRecord]) -> tuple[str, ...]:
    return tuple(f"{t.scenario} seed {t.seed} ({t.grounding})" for t in tasks)


def _models(fingerprints: Iterable[str]) -> tuple[str, ...]:
    return tuple(sorted({m for f in fingerprints for m in f.split(",") if m}))


def _by_model(pairs: Sequence[str]) -> dict[str, tuple[str, ...]]:
    out: dict[str, list[str]] = {}
    for pair in pairs:
        name, _, digest = pair.partition("=")
        out.setdefault(name, []).append(digest[:8])
    return {name: tuple(sorted(digests)) for name, digests in out.items()}


def _points(before: float, after: float) -> str:
    return "same" if abs(after - before) < 0.05 else f"{after - before:+.1f} points"


def _difference(before: int, after: int) -> str:
    return "same" if before == after else f"{after - before:+d}"


def _percent(before: float, after: float) -> str:
    if before == 0:
        return "same" if after == 0 else "from 0"
    change = 100.0 * (after - before) / before
    return "same" if abs(change) < 0.05 else f"{change:+.1f} %"


def _ratio(before: float, after: float) -> str:
    """Return how many times fewer: ``÷3.0``, ``÷∞ (to 0)``, ``×1.5`` (more), ``same``."""
    if before == after:
        return "same"
    if after == 0:
        return "÷∞ (to 0)"
    if before == 0:
        return "from 0"
    return f"÷{before / after:.1f}" if after < before else f"×{after / before:.1f}"

