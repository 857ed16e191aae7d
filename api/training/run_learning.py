"""What a model needs to learn from recorded runs: the :class:`RunLearner` protocol and its data.

A learner turns recorded runs into labelled samples of its own kind (the evidence each step
stored, labelled by what happened next and, for simulated runs, by the simulator's truth),
makes its synthetic set, trains a candidate on both, scores a model folder on the fixed
held-out set, and builds the grounder a decision replay runs with a model folder's version.
:mod:`api.training.learning_round` runs the round; docs/learning.md tells it.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from enum import StrEnum
from pathlib import Path
from typing import Generic, Protocol, TypeVar

from api.training.run_records import RecordedRun
from api.training.trainer import Progress
from planner.replan_loop import Grounder
from predicates.model_card import ModelCard

S = TypeVar("S")


class Labels(StrEnum):
    """How run samples are labelled."""

    NEXT_EVENT = "next-event"  # by what the following dispatches showed (every cell)
    SIM_TRUTH = "sim-truth"  # by the simulator's truth, the recorded dispatches run again


@dataclass(frozen=True)
class RunSamples(Generic[S]):
    """Labelled samples from runs and what was left unlabelled, and why."""

    samples: tuple[S, ...]
    labels: Mapping[str, int]  # samples per class
    label_sources: Mapping[str, int]  # samples per :class:`Labels` value
    skipped: Mapping[str, int]  # evidence items left unlabelled, per reason
    agreement: Mapping[str, int] = field(default_factory=dict)  # "next-event → truth" pairs, counted
    truth_notes: tuple[str, ...] = ()  # per run, why the truth stopped early (if it did)


@dataclass(frozen=True)
class RoundSpec:
    """What a candidate is trained with: seeds, sizes, its label and parent, where its runs came from."""

    seed: int
    synthetic: int
    label: str  # the version it will be stored as (v2, v3, …)
    parent: str  # the promoted version it is trained beside
    sources: tuple[str, ...]
    command: str
    epochs: int | None = None  # None: the trainer's own
    run_weight: int = 4  # times each run sample is repeated in the training split
    # the parent version's folder to fine-tune from (None: train from scratch, docs/learning.md)
    warm_start: Path | None = None


@dataclass(frozen=True)
class Candidate:
    """A trained candidate: its card and weights, not yet stored."""

    card: ModelCard
    weights: bytes


@dataclass(frozen=True)
class HeldOutScore:
    """A model's score on one held-out condition.

    ``false_sure`` counts the answers that would let the robot act wrongly: confident enough to
    be known, on the side that opens the way to removing (a clamp that is not, a head that is
    not clear).
    """

    accuracy: float
    ece: float
    false_sure: int
    samples: int


class RunLearner(Protocol[S]):
    """One model's side of learning from runs."""

    name: str
    fine_tunes: bool  # whether train() can start from the parent's weights (RoundSpec.warm_start)

    def extract(self, runs: Sequence[RecordedRun], labels: Labels, progress: Progress) -> RunSamples[S]:
        """Return the labelled samples of ``runs``."""
        ...

    def synthetic(self, samples: int, seed: int, progress: Progress) -> Sequence[S]:
        """Return the synthetic set of the recipe (``samples`` of ``seed``)."""
        ...

    def train(self, synthetic: Sequence[S], runs: RunSamples[S], spec: RoundSpec,
              progress: Progress) -> Candidate:
        """Train a candidate on the synthetic set merged with the run samples."""
        ...

    def held_out(self, n: int, progress: Progress) -> Mapping[str, Sequence[S]]:
        """Return the fixed held-out set per condition (the bench's seeds)."""
        ...

    def score(self, model_dir: Path, samples: Sequence[S]) -> HeldOutScore:
        """Score the version in ``model_dir`` on ``samples``."""
        ...

    def grounder(self, model_dir: Path, weights_dir: Path) -> Grounder:
        """Return the neural grounder: this model from ``model_dir``, the others from ``weights_dir``."""
        ...
