"""Retry budgets per fastener and per action kind, and detection of repeating states."""

from __future__ import annotations

from collections import Counter
from collections.abc import Mapping
from dataclasses import dataclass, field

DEFAULT_PER_ACTION: Mapping[str, int] = {
    "locate": 4,
    "push": 3,
    "mate": 4,
    "insert": 4,
    "probe": 4,
    "fumble": 5,
    "search": 4,
    "re-insert": 4,
    "explore": 4,
    "grasp": 4,
    "unfasten": 3,
    "deposit": 3,
    "retract": 3,
    "withdraw": 3,
    "release": 3,
    "hand-over": 3,
    "change-tool": 6,
}

# Actions that finish a fastener that needs a person are bounded by their own count only.
EXEMPT = frozenset({"retract", "hand-over"})


@dataclass(frozen=True)
class RetryBudget:
    """Limits: runs of one action on one fastener, actions per fastener, repeats of a state.

    ``looks`` is how many times in a row a sensing action may look at one fastener before the
    facts it left unknown are no longer sensed by it (a second look that decided nothing says a
    third would not either; the planner tests them by acting, or hands the fastener over).
    """

    per_action: Mapping[str, int] = field(default_factory=lambda: dict(DEFAULT_PER_ACTION))
    per_fastener: int = 40
    repeat_limit: int = 3
    looks: int = 2


class BudgetLedger:
    """Counts what has been spent; says why when a budget is exhausted."""

    def __init__(self, budget: RetryBudget) -> None:
        self.budget = budget
        self.by_action: Counter[tuple[str, str]] = Counter()
        self.by_fastener: Counter[str] = Counter()
        self.repeats: Counter[tuple[str, frozenset[str], str]] = Counter()

    def exhausted(self, fastener: str, action: str, local_state: frozenset[str]) -> str:
        """Return why running ``action`` on ``fastener`` again would exceed a budget ('' if it would not)."""
        limit = self.budget.per_action.get(action, self.budget.per_fastener)
        if self.by_action[(fastener, action)] >= limit:
            return f"{action} tried {limit} times on {fastener} without success"
        if action in EXEMPT:
            return ""
        if self.by_fastener[fastener] >= self.budget.per_fastener:
            return f"{fastener} used its budget of {self.budget.per_fastener} actions"
        if self.repeats[(fastener, local_state, action)] >= self.budget.repeat_limit:
            return f"loop: {action} on {fastener} from the same state {self.budget.repeat_limit} times"
        return ""

    def spend(self, fastener: str, action: str, local_state: frozenset[str]) -> None:
        """Record one dispatch of ``action`` on ``fastener`` from ``local_state``."""
        self.by_action[(fastener, action)] += 1
        self.by_fastener[fastener] += 1
        self.repeats[(fastener, local_state, action)] += 1
