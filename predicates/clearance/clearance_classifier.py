"""What a target-clear grounding is: the camera's clearance evidence in, P(nothing over the head) out."""

from __future__ import annotations

from functools import lru_cache
from typing import Protocol

from domain.evidence import ClearanceEvidence


class ClearanceClassifier(Protocol):
    """A grounding of target-clear: the obstruction threshold rule or a trained model."""

    @property
    def name(self) -> str:
        """Return the grounding's name as the trace shows it."""
        ...

    @property
    def version(self) -> str:
        """Return the version of its parameters (weights, thresholds)."""
        ...

    @property
    def clear_threshold(self) -> float:
        """Return the confidence below which a "clear" answer abstains (a falsely clear head is costly)."""
        ...

    def clear_probability(self, evidence: ClearanceEvidence) -> float:
        """Return P(nothing lies over the head | evidence)."""
        ...


class CachedClearance:
    """A classifier that answers each evidence item once: the loop grounds the same reading often."""

    def __init__(self, inner: ClearanceClassifier, size: int = 1024) -> None:
        self.inner = inner
        self.name = inner.name
        self.version = inner.version
        self.clear_threshold = inner.clear_threshold
        self._cached = lru_cache(maxsize=size)(inner.clear_probability)

    def clear_probability(self, evidence: ClearanceEvidence) -> float:
        """Return the inner classifier's answer, computed once per evidence item."""
        return float(self._cached(evidence))
