"""Replay a recorded run: its decisions without physics, or the whole run with physics (docs/replay.md).

Decision replay feeds the recorded outcomes back through the current groundings and planner
(:class:`~planner.run_record.ReplayExecutor`) and compares every step with the recorded trace
(:func:`~planner.trace_diff.first_divergence`). Physics replay runs the recorded scenario and
seed again and compares the world's state hash after every dispatch, then the decisions.
Either way the result names the first divergence, and what in the configuration changed since
the record was made (domain, models, thresholds), which is usually why.
"""

from __future__ import annotations

import time
from collections.abc import Mapping, MutableMapping
from dataclasses import dataclass, field
from typing import Any

from api.run_header import domain_hash, loop_config, shipped_models
from api.run_program import replan_loop, run_scenario
from planner.pack_planner import Signature, Template
from planner.problem_builder import DomainModel
from planner.replan_loop import Grounder
from planner.run_record import ReplayExecutor, RunRecord
from planner.template_store import TemplateStore, store_path
from planner.trace import Trace
from planner.trace_diff import Divergence, first_divergence
from predicates.grounding import DEFAULT_MODE, SOLO
from predicates.grounding import grounder as predicate_grounder
from sim.scenario import Scenario


@dataclass(frozen=True)
class ReplayResult:
    """The replayed trace, the first divergence (None: same decisions), and what changed since."""

    trace: Trace
    divergence: Divergence | None
    seconds: float
    changes: list[str] = field(default_factory=list)  # configuration now vs at recording

    @property
    def same(self) -> bool:
        """Return whether every decision was the same."""
        return self.divergence is None


def configuration_changes(
    header: Mapping[str, Any],
    thresholds: Mapping[str, float],
    false_thresholds: Mapping[str, float] | None = None,
) -> list[str]:
    """Return, as sentences, what differs between a record's configuration and the current one."""
    changes = []
    if header.get("domain_sha256") not in (None, domain_hash()):
        changes.append("the PDDL domain changed since the record was made")
    if str(header.get("grounding") or "").removesuffix(SOLO) == "neural":
        now = shipped_models()
        for name, version in sorted((header.get("models") or {}).items()):
            if now.get(name) != version:
                changes.append(f"model {name}: v{version} recorded, v{now.get(name, '(none)')} now")
    changes += _threshold_changes("threshold", header.get("thresholds") or {}, thresholds)
    if false_thresholds is not None:
        recorded = header.get("false_thresholds") or {}
        changes += _threshold_changes("threshold of false answers", recorded, false_thresholds)
    return changes


def _threshold_changes(label: str, recorded: Mapping[str, float], now: Mapping[str, float]) -> list[str]:
    return [
        f"{label} of {name}: {recorded.get(name)} recorded, {now.get(name)} now"
        for name in sorted(recorded.keys() | now.keys())
        if recorded.get(name) != now.get(name)
    ]


class DecisionReplayer:
    """Replays the decisions of recorded runs; keeps the domain, groundings and solved templates warm.

    The planner's templates do not depend on the run: they come from the persistent template
    store (``planner/template_store.py``), so replaying many traces solves each template at most once.
    """

    def __init__(self) -> None:
        self.model = DomainModel()
        self.grounders: dict[str, Grounder] = {}
        self.templates: dict[str, MutableMapping[Signature, Template]] = {}  # engine → solved templates

    def templates_of(self, engine: str) -> MutableMapping[Signature, Template]:
        """Return the solved templates of ``engine``: the persistent store, opened once."""
        if engine not in self.templates:
            self.templates[engine] = TemplateStore(store_path(self.model.text, engine))
        return self.templates[engine]

    def replay(
        self,
        recorded: Trace,
        record: RunRecord,
        grounder: Grounder | None = None,
        grounding: str | None = None,
    ) -> ReplayResult:
        """Re-decide every recorded step with the current groundings (or ``grounder``) and planner."""
        start = time.perf_counter()
        mode = grounding or str(record.header.get("grounding") or DEFAULT_MODE)
        chosen = grounder or self.grounders.setdefault(mode, predicate_grounder(mode))
        thresholds: dict[str, float] = dict(getattr(chosen, "thresholds", {}))
        config = loop_config(record.header)
        executor = ReplayExecutor(record, self.model.action_names)
        loop = replan_loop(
            executor, config, None, executor.stopped, grounder=chosen, model=self.model,
            templates=self.templates_of(config.engine),
        )
        trace = loop.run()
        divergence = first_divergence(recorded, trace, (record.header.get("thresholds"), thresholds))
        changes = configuration_changes(record.header, thresholds, getattr(chosen, "false_thresholds", None))
        return ReplayResult(trace, divergence, time.perf_counter() - start, changes)


def replay_decisions(
    recorded: Trace, record: RunRecord, grounder: Grounder | None = None, grounding: str | None = None
) -> ReplayResult:
    """Re-decide every recorded step of one run (see :class:`DecisionReplayer` for many)."""
    return DecisionReplayer().replay(recorded, record, grounder, grounding)


def replay_physics(recorded: Trace, record: RunRecord) -> ReplayResult:
    """Run the recorded scenario and seed again; compare state hashes after every dispatch, then decisions."""
    start = time.perf_counter()
    scenario = Scenario.model_validate(record.header["scenario_spec"])
    mode = str(record.header.get("grounding") or DEFAULT_MODE)
    config = loop_config(record.header)
    again = run_scenario(
        scenario, config.seed, grounding=mode, max_steps=config.max_steps, time_limit=config.time_limit
    )
    seconds = time.perf_counter() - start
    now_grounder = predicate_grounder(mode)
    changes = configuration_changes(record.header, now_grounder.thresholds, now_grounder.false_thresholds)
    now = again.record.dispatches if again.record is not None else []
    for k, (old, new) in enumerate(zip(record.dispatches, now, strict=False)):
        if old.state_hash != new.state_hash:
            action = f"({' '.join((old.action, *old.args))})"
            divergence = Divergence(
                _step_of(recorded, k), f"world state hash after dispatch {k} {action}",
                str(old.state_hash), str(new.state_hash),
            )
            return ReplayResult(again.trace, divergence, seconds, changes)
    return ReplayResult(again.trace, first_divergence(recorded, again.trace), seconds, changes)


def _step_of(trace: Trace, dispatch: int) -> int:
    """Return the index of the trace step of the ``dispatch``-th dispatched action."""
    dispatched = [s.index for s in trace.steps if s.action and s.outcome]
    return dispatched[dispatch] if dispatch < len(dispatched) else len(trace.steps)
