"""The geometric target-clear rule: the obstructed fraction of the tool footprint against a threshold.

This is the hand-set grounding the clearance model replaces (and the ablation it is compared
with): the camera counts the footprint pixels closer than the head top by a margin; at
``obstructed`` (12 % of the footprint) or more something lies over the head, and P(clear) falls
linearly from 0.98 at an empty footprint to 0.02 at the threshold.
"""

from __future__ import annotations

from dataclasses import dataclass

from domain.evidence import ClearanceEvidence

OBSTRUCTED = 0.12  # fraction of the tool footprint above the head that means "something lies over it"


@dataclass(frozen=True)
class ClearanceRule:
    """The obstruction threshold and the clamp of its probability."""

    obstructed: float = OBSTRUCTED
    floor: float = 0.02
    clear_threshold: float = 0.8  # the predicate's own threshold: the rule is not biased

    name: str = "clearance-rule"
    version: str = "1"

    def clear_probability(self, evidence: ClearanceEvidence) -> float:
        """Return P(clear) = 1 − obstruction / threshold, clamped to [floor, 1 − floor]."""
        p = 1.0 - evidence.obstruction / self.obstructed
        return min(1.0 - self.floor, max(self.floor, p))
