"""The state of a thread while it is turned off, and the judge protocol the unfasten skill consults.

The cooperated motion of the vision paper (§2.3) turns and retracts until the fastener is free;
each control cycle a :class:`ThreadJudge` reads the series measured so far
(:class:`~domain.evidence.ThreadEvidence`) and says how likely each :class:`ThreadState` is. The
classical rule lives in ``primitives/``, a learned model in ``predicates/``; the composition root
chooses which one a cell's skills use.
"""

from __future__ import annotations

from enum import StrEnum
from typing import Protocol

from domain.evidence import ThreadEvidence


class ThreadState(StrEnum):
    """What the thread is doing, as far as the spindle and sleeve can tell."""

    TURNING = "turning"  # turning and travelling (or not yet decided): keep going
    SEIZED = "seized"  # no breakaway at the torque limit
    STRIPPED = "stripped"  # turns without travel
    CROSS_THREADED = "cross-threaded"  # travels, but at a running torque far above nominal
    FREE = "free"  # the thread disengaged: the head is out


#: The order of the states in a judge's probability vector (and a model's logits).
THREAD_STATES = tuple(ThreadState)


class ThreadJudge(Protocol):
    """Judges the thread from the turn-off's series: the classical rule or a trained model."""

    @property
    def name(self) -> str:
        """Return the judge's name as outcome reasons show it."""
        ...

    @property
    def version(self) -> str:
        """Return the version of its parameters (weights, thresholds)."""
        ...

    def probabilities(self, evidence: ThreadEvidence) -> dict[ThreadState, float]:
        """Return P(state | evidence so far) over :data:`THREAD_STATES` (summing to one)."""
        ...
