"""Perception against the simulator's truth: every decided fact a grounding got wrong, step by step.

A run's own misjudgment count (planner/replan_loop.py ``misjudgments``) is what a real cell can
know: a decided fact the next step's evidence contradicted. A wrong fact that no later evidence
contradicts — an image that calls a cable-covered head clear, when nothing else looks — is
invisible to it, so that count cannot compare a grounding that cross-checks with one that does
not. In simulation the truth can: after every dispatch the world's truth is read
(:class:`TruthTrail`), and each step's decided facts of the perception predicates below are
compared with the truth of the moment they were grounded. A fact wrong at several steps counts
at each, since the planner relied on it at each (docs/cross-validation.md, Counting).
"""

from __future__ import annotations

from collections.abc import Callable, Sequence, Set

from domain.executor import Executor
from domain.observation import Observation
from domain.outcome import Outcome
from domain.state import Fact
from domain.tool_rack import is_spindle
from planner.trace import Trace
from sim.truth import WorldTruth

TruthOf = Callable[[WorldTruth, tuple[str, ...]], bool | None]


def _clear(truth: WorldTruth, args: tuple[str, ...]) -> bool | None:
    head = truth.fasteners.get(args[-1])
    return None if head is None else not head.obstacles_over


def _covered(truth: WorldTruth, args: tuple[str, ...]) -> bool | None:
    clear = _clear(truth, args)
    return None if clear is None else not clear


def _coupled(truth: WorldTruth, args: tuple[str, ...]) -> bool | None:
    """Return whether the socket turns the head (locked onto it) or holds the screw it turned off."""
    if not is_spindle(truth.tool):
        return None
    return args[-1] in (truth.coupled, truth.holding)


def _uncoupled(truth: WorldTruth, args: tuple[str, ...]) -> bool | None:
    coupled = _coupled(truth, args)
    return None if coupled is None else not coupled


#: the perception predicates the truth can judge, keyed by PDDL name (part and lost are judged only
#: as "not coupled": the truth does not say where an uncoupled rim stands)
TRUTH_OF: dict[str, TruthOf] = {
    "target-clear": _clear,
    "obstructs": _covered,
    "clamped": _coupled,
    "secured": _coupled,
    "part-clamped": _uncoupled,
    "lost": _uncoupled,
}


def truth_misjudgments(trace: Trace, truths: Sequence[WorldTruth]) -> list[tuple[int, str]]:
    """Return (step, fact) for every decided fact of :data:`TRUTH_OF` the truth contradicted.

    ``truths[k]`` is the world when step k was grounded: before the first dispatch, then after
    each one. Only facts a model or rule decided (a source, known) count; abstentions and
    disagreements are not judgements.
    """
    found = []
    for step, truth in zip(trace.steps, truths, strict=False):
        for belief in step.state:
            if not (belief.source and belief.known):
                continue
            fact = Fact.parse(belief.fact)
            judge = TRUTH_OF.get(fact.predicate)
            if judge is None:
                continue
            true = judge(truth, fact.args)
            if true is not None and true != belief.value:
                found.append((step.index, belief.fact))
    return found


class TruthTrail:
    """An executor that reads the world's truth before the first plan and after every dispatch."""

    def __init__(self, inner: Executor, truth: Callable[[], WorldTruth]) -> None:
        self.inner = inner
        self.truth = truth
        self.truths: list[WorldTruth] = []

    def action_names(self) -> Set[str]:
        """Return the wrapped executor's action names."""
        return self.inner.action_names()

    def initial_observation(self) -> Observation:
        """Sense the cell, then read the truth it was sensed in."""
        initial = self.inner.initial_observation()
        self.truths.append(self.truth())
        return initial

    def execute(self, action: str, args: tuple[str, ...], observation: Observation) -> Outcome:
        """Dispatch, then read the truth the next step is grounded in."""
        outcome = self.inner.execute(action, args, observation)
        self.truths.append(self.truth())
        return outcome

    def time(self) -> float:
        """Return the wrapped executor's clock."""
        return self.inner.time()
