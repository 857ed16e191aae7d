"""What a contact-state grounding is: evidence in, probabilities over success / part / lost out."""

from __future__ import annotations

from functools import lru_cache
from typing import Protocol

from domain.evidence import ContactEvidence
from domain.observation import ContactState


class ContactClassifier(Protocol):
    """A grounding of the contact state: the geometric rule or a trained model."""

    @property
    def name(self) -> str:
        """Return the grounding's name as the trace shows it."""
        ...

    @property
    def version(self) -> str:
        """Return the version of its parameters (weights, thresholds)."""
        ...

    def probabilities(self, evidence: ContactEvidence) -> dict[ContactState, float]:
        """Return P(state | evidence) over success / part / lost (summing to one)."""
        ...


class CachedContact:
    """A classifier that answers each evidence item once: the loop grounds the same reading often."""

    def __init__(self, inner: ContactClassifier, size: int = 1024) -> None:
        self.inner = inner
        self.name = inner.name
        self.version = inner.version
        self._cached = lru_cache(maxsize=size)(inner.probabilities)

    def probabilities(self, evidence: ContactEvidence) -> dict[ContactState, float]:
        """Return the inner classifier's answer, computed once per evidence item."""
        return dict(self._cached(evidence))
